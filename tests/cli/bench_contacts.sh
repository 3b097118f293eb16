#!/usr/bin/env bash
# gravel bench contacts end to end on a small scene: one JSON object with the keys the issue names, the
# numbers physical (the scene's overlaps stay near the 1 % its k_n is derived for; touching pairs counted),
# and --ranks R on one machine giving each rank its share of the cores rather than all of them. Speed
# itself is measured, not asserted.
GRAVEL=$1
source "$(dirname "$0")/lib.sh"
"$GRAVEL" bench contacts --n 400 --steps 5 --warmup 2 --json > one.json
"$GRAVEL" bench contacts --n 400 --steps 5 --warmup 2 --ranks 2 --json > two.json
"$PY" - "$(nproc)" <<'PY' || fail "bench contacts JSON"
import json, sys
cores = int(sys.argv[1])
keys = ["n", "ranks", "threads", "s_per_step", "particle_steps_per_s", "contacts_per_particle",
        "ns_per_contact_step", "broad_phase_fraction", "peak_rss_bytes", "max_overlap"]
bad = []
for name, ranks in (("one.json", 1), ("two.json", 2)):
    d = json.load(open(name))
    bad += [f"{name}: no {k}" for k in keys if k not in d]
    if bad: continue
    if d["ranks"] != ranks: bad.append(f"{name}: ranks {d['ranks']}, expected {ranks}")
    if abs(d["n"] - 400) > 40: bad.append(f"{name}: n {d['n']}, expected about 400")
    if not d["contacts_per_particle"] > 0.5: bad.append(f"{name}: {d['contacts_per_particle']} contacts per particle in a close packing")
    if not 0 < d["max_overlap"] < 0.03: bad.append(f"{name}: largest overlap {d['max_overlap']} of a radius, expected about 0.01")
    for k in ("s_per_step", "particle_steps_per_s", "ns_per_contact_step", "peak_rss_bytes"):
        if not d[k] > 0: bad.append(f"{name}: {k} = {d[k]}")
    expected_threads = max(1, cores // ranks)
    if d["threads"] != expected_threads: bad.append(f"{name}: {d['threads']} threads per rank, expected {expected_threads} on {cores} cores")
for b in bad: print(b, file=sys.stderr)
sys.exit(1 if bad else 0)
PY
echo "ok   bench contacts: $(cat two.json)"
finish
