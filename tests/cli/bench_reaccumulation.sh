#!/usr/bin/env bash
# gravel bench reaccumulation end to end on a small scene (1000 spheres from 10^4 SPH particles, a
# minute of model time): one JSON object with the keys the issue names, for both rates; the two runs take
# the same contact steps (the same dt), the multi-rate one evaluates gravity every ~20 of them, and the
# outcome and energy error agree (the same scene, the same seed). Speed itself is measured, not asserted.
GRAVEL=$1
source "$(dirname "$0")/lib.sh"
"$GRAVEL" bench reaccumulation --n 1000 --cap "1 min" --ranks 2 --json > out.json 2> log.txt ||
  fail "bench reaccumulation failed: $(tail -3 log.txt)"
"$PY" - <<'PY' || fail "bench reaccumulation JSON"
import json, sys
d = json.load(open("out.json"))
bad = []
for rate in ("single", "multi"):
    keys = ["wall_s", "model_s", "steps", "substeps", "wall_s_per_model_hour", "largest_fraction",
            "energy_error", "steady", "escaped", "phase_integrate_s", "phase_domain_s"]
    bad += [f"no {rate}_{k}" for k in keys if f"{rate}_{k}" not in d]
if not bad:
    if abs(d["single_model_s"] - 60) > 0.1: bad.append(f"model time {d['single_model_s']} s, cap 60 s")
    if d["single_steps"] != d["multi_steps"]: bad.append(f"steps {d['single_steps']} vs {d['multi_steps']}")
    if d["single_substeps"] != 1: bad.append(f"single-rate substeps {d['single_substeps']}")
    if not 10 < d["multi_substeps"] <= 20: bad.append(f"multi-rate substeps {d['multi_substeps']}, cap 20")
    if "multi_phase_gravity_s" not in d or "single_phase_forces_s" not in d: bad.append("no gravity / forces phase")
    a, b = d["single_largest_fraction"], d["multi_largest_fraction"]
    if not 0.3 < a < 1 or abs(a - b) > 0.01 * a: bad.append(f"M_lr/M_tot {a} (single) vs {b} (multi)")
    e1, e2 = abs(d["single_energy_error"]), abs(d["multi_energy_error"])
    if not e1 < 1e-4 or e2 > 2 * e1 + 1e-9: bad.append(f"energy error {e1} (single) vs {e2} (multi)")
for b in bad: print(b, file=sys.stderr)
sys.exit(1 if bad else 0)
PY
echo "ok   bench reaccumulation: $(cat out.json)"
finish
