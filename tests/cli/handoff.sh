#!/usr/bin/env bash
# gravel handoff end to end: a synthetic SPH impact -> a snapshot with no overlaps, the JSON report's keys,
# the report as snapshot attributes, and bad input refused with one sentence and no output file.
GRAVEL=$1
source "$(dirname "$0")/lib.sh"
small_handoff_scene
"$GRAVEL" handoff handoff.toml -o ic.h5 --json --shape-out core.off > report.json || fail "gravel handoff failed"
$PY - report.json ic.h5 <<'PY' || fail "report / snapshot check"
import json, sys
import h5py, numpy as np
r = json.load(open(sys.argv[1]))
keys = ["n_sph", "n_core_sph", "n_ejecta_sph", "n_core", "n_fragment", "n_spray", "n_ejecta", "n_out",
        "n_overlaps", "min_gap", "mass_rel_error", "material_mass_rel_error", "momentum_rel_error", "com_shift",
        "angular_momentum_com_rel_error", "angular_momentum_rel_error", "ks_speed", "max_density_ratio",
        "spectrum_top10_rel_error", "split_s", "shape_s", "aggregate_s", "remap_s", "ejecta_s", "total_s"]
missing = [k for k in keys if k not in r]
assert not missing, missing
assert r["n_overlaps"] == 0, r["n_overlaps"]
assert r["n_sph"] == 20000 and r["n_core_sph"] + r["n_ejecta_sph"] == 20000, r
assert r["n_core"] + r["n_ejecta"] == r["n_out"] and r["n_fragment"] + r["n_spray"] == r["n_ejecta"], r
assert r["mass_rel_error"] < 1e-12 and r["momentum_rel_error"] < 1e-10 and r["angular_momentum_rel_error"] < 1e-10, r
assert r["com_shift"] < 1e-10 and r["angular_momentum_com_rel_error"] < 1e-10 and r["material_mass_rel_error"] < 1e-10, r
with h5py.File(sys.argv[2], "r") as f:
    n = f["id"].shape[0]
    assert n == r["n_out"], (n, r["n_out"])
    assert sorted(f["id"][()]) == list(range(n))
    assert f.attrs["handoff_n_overlaps"] == 0 and f.attrs["handoff_n_out"] == n
    m, x, v = f["mass"][()], f["position"][()], f["velocity"][()]
    colour, origin = f["color"][()], f["origin"][()]
with h5py.File("sph.h5", "r") as s:  # the miluphcuda layout: /m, /x, /v
    M, X, V, mat = s["m"][()], s["x"][()], s["v"][()], s["material_type"][()]
# colour is the SPH material; origin names an SPH row of that material's group
assert set(np.unique(colour)) <= set(np.unique(mat)), (np.unique(colour), np.unique(mat))
assert origin.min() >= 0 and origin.max() < len(M), (origin.min(), origin.max())
assert abs(m.sum() - M.sum()) < 1e-11 * M.sum()
P, p = (M[:, None] * V).sum(0), (m[:, None] * v).sum(0)
assert np.linalg.norm(p - P) < 1e-9 * np.linalg.norm(P), (p, P)
print("report + snapshot ok:", {k: r[k] for k in ("n_out", "n_overlaps", "ks_speed", "total_s")})
PY
# The independent check (scripts/check_handoff.py reads sph.h5 and ic.h5 itself): every acceptance number.
$PY "$(dirname "$0")/../../scripts/check_handoff.py" handoff.toml ic.h5 > check.txt ||
  { cat check.txt; fail "scripts/check_handoff.py finds a check that fails"; }
grep -q "PASS  KS of the speeds, all" check.txt || { cat check.txt; fail "check_handoff.py printed no KS line"; }
[ -s core.off ] || fail "no shape file"
head -1 core.off | grep -q OFF || fail "core.off is not an OFF file"
# The text report has the same values, aligned.
"$GRAVEL" handoff handoff.toml -o text.h5 > report.txt || fail "text report"
grep -q "n_overlaps *0" report.txt || fail "text report lacks n_overlaps 0"

# Bad input: one sentence naming the key or file, exit status non-zero, nothing written.
sed 's/^n_out = 3000/n_outt = 3000/' handoff.toml > typo.toml
expect_error typo_key "handoff.aggregate" "$GRAVEL" handoff typo.toml -o bad.h5
sed 's/^input = "sph.h5"/input = "missing.h5"/' handoff.toml > missing.toml
expect_error missing_input "missing.h5" "$GRAVEL" handoff missing.toml -o bad.h5
sed 's/^n_out = 3000/n_out = 1/' handoff.toml > few.toml
expect_error n_out_too_small "handoff.aggregate.n_out" "$GRAVEL" handoff few.toml -o bad.h5 --shape-out bad.off
expect_error no_output "-o" "$GRAVEL" handoff handoff.toml
for f in bad.h5 bad.xmf .bad.h5.tmp bad.off; do [ ! -e "$f" ] || fail "$f was written for bad input"; done
"$GRAVEL" handoff --help | grep -q "usage: gravel handoff" || fail "--help"

# gravel run with [initial] kind = "handoff": the stage runs before step 0 (on rank 0 of 2), and step 0's
# snapshot is the particles gravel handoff wrote for the same [handoff] section.
cat > run.toml <<'TOML'
[run]
name = "from_handoff"
n_steps = 5
dt = "auto"
[initial]
kind = "handoff"
[gravity]
solver = "tree"
[contacts]
model = "ssdem"
[contacts.ssdem]
max_speed = "2 m/s"
eps_n = 0.5
mu_s = 0.5
[output]
dir = "run_out"
snapshot_every = 5
TOML
sed -n '/^\[handoff\]/,$p' handoff.toml >> run.toml
"${MPIRUN[@]}" -np 2 "$GRAVEL" run run.toml > run.log 2>&1 || { cat run.log; fail "gravel run with kind = handoff"; }
grep -q "handoff sph.h5: 20000 SPH particles -> " run.log || fail "the log does not report the handoff"
$PY - ic.h5 run_out/snapshot_000000000.h5 <<'PY' || fail "step 0 differs from gravel handoff's output"
import sys
import h5py, numpy as np
with h5py.File(sys.argv[1], "r") as a, h5py.File(sys.argv[2], "r") as b:
    ia, ib = np.argsort(a["id"][()]), np.argsort(b["id"][()])
    assert len(ia) == len(ib), (len(ia), len(ib))
    for field in ("mass", "radius", "position", "velocity"):
        assert np.array_equal(a[field][()][ia], b[field][()][ib]), field
print("gravel run from the handoff: step 0 equals gravel handoff's", len(ia), "particles")
PY
[ -s run_out/snapshot_000000005.h5 ] || fail "no snapshot after 5 steps"
sed '/^\[handoff\]/,$d' run.toml > nohandoff.toml
expect_error run_without_handoff "needs a [handoff] section" "$GRAVEL" run nohandoff.toml

# A path with a quote and a backslash stays valid JSON in the report.
mkdir -p 'odd"dir\x' && cp sph.h5 'odd"dir\x/sph.h5'
cat > odd.toml <<'TOML'
[handoff]
input = 'odd"dir\x/sph.h5'
[handoff.aggregate]
n_out = 3000
TOML
"$GRAVEL" handoff odd.toml -o odd.h5 --json > odd.json || fail "gravel handoff on a quoted path failed"
$PY - odd.json <<'PY' || fail "the report of a quoted path is not JSON"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["input"] == 'odd"dir\\x/sph.h5', r["input"]
print("a quoted input path round-trips through the JSON report:", r["input"])
PY
finish
