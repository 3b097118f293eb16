#!/usr/bin/env bash
# Resting contact of hard spheres (PHYSICS.md §3): a cold cloud of 1000 spheres at packing fraction 0.3
# collapses under its own tree gravity into a pile and sits there, bouncing only (eps_n = 0.5), for 10^4
# steps of 2 s (about 23 free-fall times of the pile). Without elastic_below the pile collapses
# inelastically within a few hundred steps (a sphere bounces without end in one step); with the default
# (eps_n = 1 below the pair's escape speed) it must settle and never sink:
#  - every step: no two spheres overlap by more than 1e-10 of their contact distance at the start of a
#    step (the default overlap = "error" stops the run otherwise), so the run must finish;
#  - every 2500 steps, measured here from the snapshots: the largest overlap <= 1e-6 of a radius, a pile
#    (at least 5 neighbours per sphere within 1e-3 of contact) whose 90 % radius changes by < 1 % over
#    the last 5000 steps.
GRAVEL=$1
source "$(dirname "$0")/lib.sh"

cat > pile.toml <<'TOML'
[run]
name = "hard_pile"
n_steps = 10000
dt = "2 s"
[initial]
kind = "sphere_cloud"
n = 1000
radius = "1 m"
density = "2500 kg/m^3"
packing_fraction = 0.3
[gravity]
solver = "tree"
[contacts]
model = "hard_sphere"
[contacts.hard_sphere]
outcomes = "bounce"
eps_n = 0.5
eps_t = 0.8
[output]
snapshot_every = 2500
[checkpoint]
at_end = false
[diagnostics]
every = 500
progress = "off"
TOML

start=$SECONDS
"$GRAVEL" run pile.toml --set output.dir=\"pile\" > pile.log 2> pile.err || fail "the pile run stopped: $(cat pile.err)"
echo "10^4 steps in $((SECONDS - start)) s: $(grep -o 'dE/E *[-0-9.e+]*' pile.log | tail -1), $(grep -o 'bounces [0-9]*' pile.log | tail -1)"

if ! report=$("$PY" - pile <<'PY'
import glob, sys
import h5py, numpy as np
from scipy.spatial import cKDTree
errors, lines, r90 = [], [], {}
for path in sorted(glob.glob(sys.argv[1] + "/snapshot_*.h5"))[1:]:
    with h5py.File(path) as f:
        x, r, step = f["position"][:], f["radius"][:], int(path[-12:-3])
    pairs = cKDTree(x).query_pairs(2.0 * r.max() * 1.001, output_type="ndarray")
    d = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
    contact = r[pairs[:, 0]] + r[pairs[:, 1]]
    overlap = np.max((contact - d) / np.minimum(r[pairs[:, 0]], r[pairs[:, 1]]))
    neighbours = 2.0 * np.count_nonzero(d < contact * (1 + 1e-3)) / len(x)
    r90[step] = np.percentile(np.linalg.norm(x - x.mean(axis=0), axis=1), 90)
    lines.append(f"step {step}: overlap {max(overlap, 0):.1e} R, {neighbours:.2f} neighbours, r90 {r90[step]:.4f} m")
    if overlap > 1e-6: errors.append(f"step {step}: spheres overlap by {overlap:.2e} R")
    if neighbours < 5: errors.append(f"step {step}: {neighbours:.2f} neighbours per sphere, not a pile")
drift = abs(r90[10000] / r90[5000] - 1)
if drift > 0.01: errors.append(f"r90 changed by {drift:.2%} from step 5000 to 10000")
print("; ".join(errors or lines))
sys.exit(1 if errors else 0)
PY
); then fail "$report"; else echo "ok   $report"; fi
finish
