#!/usr/bin/env bash
# gravel analyse on a snapshot built here (h5py): a lattice ball of touching spheres turning rigidly with a
# period of 5 h, and three singles far away. Four aggregates; the ball's share of the mass and its period
# as built; the size list as many as the aggregates, the ball's equivalent diameter first. A bad --gap is
# one sentence.
GRAVEL=$1
source "$(dirname "$0")/lib.sh"

"$PY" - <<'PY'
import h5py, numpy as np
r, d = 1.0, 2.0 * (1 + 1e-9)
g = np.arange(-8, 9) * d
x = np.array([(a, b, c) for a in g for b in g for c in g if a * a + b * b + c * c <= 64.0])  # cubic: touching
w = 2 * np.pi / (5 * 3600.0) * np.array([0.0, 0.6, 0.8])
v = np.cross(w, x)
singles = np.array([[100.0, 0, 0], [0, 100.0, 0], [0, 0, 100.0]])
pos = np.vstack([x, singles]); vel = np.vstack([v, np.zeros((3, 3))])
n = len(pos)
with h5py.File("scene.h5", "w") as f:
    f["id"] = np.arange(n, dtype=np.uint64)
    f["mass"] = np.full(n, 1e4)
    f["radius"] = np.full(n, r)
    f["position"] = pos
    f["velocity"] = vel
    f["spin"] = np.vstack([np.tile(w, (len(x), 1)), np.zeros((3, 3))])
PY
"$GRAVEL" analyse scene.h5 --json > analyse.json || fail "gravel analyse failed"
if ! report=$("$PY" - analyse.json <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
n_ball = d["n_particles"] - 3
errors = []
if d["n_aggregates"] != 4: errors.append(f"{d['n_aggregates']} aggregates, not 4")
if abs(d["largest_fraction"] - n_ball / d["n_particles"]) > 1e-12: errors.append(f"largest {d['largest_fraction']}")
if abs(d["spin_period_s"] / (5 * 3600.0) - 1) > 1e-9: errors.append(f"period {d['spin_period_s']} s, not 18000")
if len(d["sizes_m"]) != 4 or abs(d["sizes_m"][0] - 2 * n_ball ** (1 / 3)) > 1e-9: errors.append(f"sizes {d['sizes_m']}")
print("; ".join(errors) or f"4 aggregates; largest {d['largest_fraction']:.6f} of the mass ({n_ball} spheres), "
      f"spin period {d['spin_period_s'] / 3600:.9f} h (built 5 h), b/a {d['b_over_a']:.4f}")
sys.exit(1 if errors else 0)
PY
); then fail "$report"; else echo "ok   $report"; fi
expect_error gap "--gap must be a number >= 0" "$GRAVEL" analyse scene.h5 --gap -1
finish
