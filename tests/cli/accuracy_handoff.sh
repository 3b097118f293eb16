#!/usr/bin/env bash
# gravel accuracy handoff end to end: on a small synthetic SPH impact, every row of the table has no
# overlaps, M, P, L kept, about the requested count, and the very numbers of a separate `gravel handoff`
# run with the same kind and n_out (the table is the stage itself); bad options refused in one sentence.
GRAVEL=$1
source "$(dirname "$0")/lib.sh"
small_handoff_scene
"$GRAVEL" accuracy handoff handoff.toml --n-out 2000,4000 --json > table.json || fail "the table failed"
for kind in hcp random; do
  for n in 2000 4000; do
    "$GRAVEL" handoff handoff.toml -o "${kind}_$n.h5" --json --set handoff.aggregate.n_out=$n \
      --set handoff.aggregate.kind=$kind > "${kind}_$n.json" || fail "gravel handoff $kind $n failed"
  done
done
$PY - table.json <<'PY' || fail "table check"
import json, sys
t = json.load(open(sys.argv[1]))
rows = t["rows"]
assert t["skipped"] == [], t["skipped"]
assert t["n_sph"] == 20000 and t["n_core_sph"] + t["n_ejecta_sph"] == 20000, t
order = [(r["kind"], r["n_out_requested"]) for r in rows]
assert order == [("hcp", 2000), ("hcp", 4000), ("random", 2000), ("random", 4000)], order
stages = ["split_s", "shape_s", "aggregate_s", "remap_s", "ejecta_s", "verify_s"]
for r in rows:
    tag = (r["kind"], r["n_out_requested"])
    assert r["n_overlaps"] == 0 and r["min_gap"] >= 0, (tag, r["n_overlaps"], r["min_gap"])
    assert r["mass_rel_error"] <= 1e-12, (tag, r["mass_rel_error"])
    assert r["momentum_rel_error"] <= 1e-10 and r["angular_momentum_rel_error"] <= 1e-10, tag
    assert abs(r["n_out"] - r["n_out_requested"]) <= 0.03 * r["n_out_requested"], (tag, r["n_out"])
    assert r["n_core"] + r["n_ejecta"] == r["n_out"], tag
    V, V_sph = r["shape_volume"], r["sph_core_volume"]
    assert abs(r["shape_volume_rel_error"] - abs(V - V_sph) / V_sph) <= 1e-12, tag
    # The stages are timed inside the total.
    assert 0 < sum(r[s] for s in stages) <= r["total_s"] * (1 + 1e-9) + 1e-6, (tag, r["total_s"])
    # Same config, same kind and n_out: `gravel handoff` reports the same figures, bit for bit.
    single = json.load(open("%s_%d.json" % tag))
    shared = [k for k in r if k in single and not k.endswith("_s")]
    assert len(shared) >= 18, shared
    differ = [(k, r[k], single[k]) for k in shared if r[k] != single[k]]
    assert not differ, (tag, differ)
    assert single["n_sph"] == t["n_sph"] and single["n_core_sph"] == t["n_core_sph"], tag
print("table ok:", [(r["kind"], r["n_out_requested"], r["n_out"], r["ks_speed"], r["total_s"]) for r in rows])
PY

# The text table: a header and one line per row with its kind and count.
"$GRAVEL" accuracy handoff handoff.toml --n-out 2000 --kinds random > table.txt || fail "text table"
grep -q "20000 SPH particles" table.txt || fail "text table lacks the input line"
grep -q "KS all" table.txt || fail "text table lacks its header"
[ "$(grep -cE '^ +2000 +[0-9]+ random ' table.txt)" -eq 1 ] || { cat table.txt; fail "no random 2000 row"; }

# A row the stage refuses (fewer particles than ejecta spheres) is skipped, said once on stderr and under
# "skipped"; the others run.
"$GRAVEL" accuracy handoff handoff.toml --n-out 1,2000 --kinds hcp --json > skip.json 2> skip.err ||
  fail "skip table"
[ "$(wc -l < skip.err)" -eq 1 ] && grep -q "kind hcp, n_out 1 skipped: handoff.aggregate.n_out" skip.err ||
  { cat skip.err; fail "skip line"; }
$PY - skip.json <<'PY' || fail "skip check"
import json, sys
t = json.load(open(sys.argv[1]))
assert [(r["kind"], r["n_out_requested"]) for r in t["rows"]] == [("hcp", 2000)], t["rows"]
assert len(t["skipped"]) == 1 and t["skipped"][0]["n_out_requested"] == 1, t["skipped"]
assert "handoff.aggregate.n_out" in t["skipped"][0]["reason"], t["skipped"]
PY

# Bad input: one sentence naming the option or file, non-zero exit.
expect_error unknown_kind "--kinds" "$GRAVEL" accuracy handoff handoff.toml --kinds hcp,cubic
expect_error zero_n_out "--n-out" "$GRAVEL" accuracy handoff handoff.toml --n-out 2000,0
expect_error empty_item "--n-out" "$GRAVEL" accuracy handoff handoff.toml --n-out 2000,,4000
expect_error missing_config "nothere.toml" "$GRAVEL" accuracy handoff nothere.toml
expect_error no_row_left "handoff.aggregate.n_out" "$GRAVEL" accuracy handoff handoff.toml --n-out 1 --kinds hcp
"$GRAVEL" accuracy handoff --help | grep -q "usage: gravel accuracy handoff" || fail "--help"
"$GRAVEL" help | grep -q "accuracy handoff" || fail "top-level help lacks accuracy handoff"
finish
