#!/usr/bin/env bash
# SSDEM contacts over MPI ranks, end to end. One settling scene — a cold cloud of 1000 equal spheres
# collapsing under tree gravity onto soft-sphere contacts — run on 1, 2 and 4 ranks:
#  1. the same statistics of the final, settled pile on every rank count: packing fraction and settled
#     radius within 1 % of 1 rank, the contact count within 2 % (all defined in the Python below). The
#     runs differ in round-off only (other essential trees, other pair orders), which the granular flow
#     amplifies, so only statistics can agree. The contact count of a jammed pile of 1000 spheres is the
#     noisiest of the three: at rest (step 10000 on), three round-off realisations (1, 2 and 4 ranks)
#     held 1609, 1627 and 1596 contacts, 1.1 % above and 0.8 % below 1 rank, while their
#     packing fractions and radii agreed to 0.06 %; 1 % would fail on chance alone (part 3 is the
#     rank-count-independent answer). A larger pile does not help: 4000 spheres
#     (max_speed 0.244 m/s, 24000 steps, at rest from step 20000) held 6285, 6318 and 6385 contacts on 1, 2
#     and 4 ranks, a spread of 1.6 %, with packing fractions and radii within 0.07 %;
#  2. a restart on the same rank count continues bit for bit: each run writes a checkpoint half way, in
#     the middle of the settling (about 1500 contacts with tangential, rolling and twisting springs in
#     their histories); continuing from it must reproduce the final positions, velocities and spins of
#     the uninterrupted run exactly (1 and 2 ranks).
#  3. with domain.reproducible = true the three rank counts give the same bits (hence the same
#     statistics, contact count included, to 0 %), and a checkpoint continues bit for bit on another rank
#     count: the 2-rank run's half-way checkpoint on 4 ranks and on 1.
GRAVEL=$1
source "$(dirname "$0")/lib.sh"
STEPS=${CONTACTS_RANKS_STEPS:-12000}
HALF=$((STEPS / 2))
# The physics of tests/validation/ssdem_rubble_pile_test.cpp (strong damping and friction: the pile is at
# rest, its contacts no longer changing, from about step 10000: 1607-1609 contacts on 1 rank from there to
# step 16000, while at step 8000 they were still 1 % short of that), except max_speed: the free fall of the
# cloud's surface to a random close packing (0.154 m/s for 1000 spheres of 50 m at packing fraction 0.5)
# rather than that test's escape speed (0.527 m/s) — 3.4 times fewer steps, at the price of overlaps up to
# ~1.1 % of a radius in the collapse (the guard warns only from 3 %).
cat > pile.toml <<TOML
[run]
name = "pile"
n_steps = $STEPS
dt = "auto"
[initial]
kind = "sphere_cloud"
n = 1000
radius = "50 m"
density = "2500 kg/m^3"
packing_fraction = 0.5
[gravity]
solver = "tree"
[contacts]
model = "ssdem"
[contacts.ssdem]
max_overlap = 0.01
max_speed = "0.154 m/s"
eps_n = 0.2
eps_t = 0.2
mu_s = 1.0
mu_r = 3.0
mu_t = 3.0
beta = 1.0
[output]
initial_snapshot = false
[checkpoint]
every = $HALF
at_end = false
wall_interval = 0
keep = 5
[diagnostics]
every = 500
progress = "off"
TOML
final=$(printf 'snapshot_%09d.h5' "$STEPS")
half=$(printf 'checkpoints/checkpoint_%09d.h5' "$HALF")

for np in 1 2 4; do
  start=$SECONDS
  OMP_NUM_THREADS=$((np == 1 ? 2 : 1)) "${MPIRUN[@]}" -np $np "$GRAVEL" run pile.toml \
    --set output.dir=\"ranks$np\" > ranks$np.log || fail "$np ranks: run failed (ranks$np.log)"
  echo "$np rank(s): $STEPS steps in $((SECONDS - start)) s"
done

# Statistics of a snapshot (rows in any order; equal or unequal spheres):
#  contacts: pairs with |x_i - x_j| < R_i + R_j;
#  settled radius r_50: the half-mass radius about the centre of mass;
#  packing fraction: the fraction of the ball of radius r_50 about the centre of mass that lies inside
#    spheres, by Monte Carlo with 400,000 points of a fixed seed (statistical error ~0.1 %).
cat > stats.py <<'PY'
import sys
import h5py, numpy as np
from scipy.spatial import cKDTree
def stats(path):
    with h5py.File(path, "r") as f:
        x, r, m = f["position"][()], f["radius"][()], f["mass"][()]
    tree = cKDTree(x)
    pairs = tree.query_pairs(2.0 * r.max(), output_type="ndarray")
    d = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
    contacts = int(np.count_nonzero(d < r[pairs[:, 0]] + r[pairs[:, 1]]))
    com = (m[:, None] * x).sum(0) / m.sum()
    dist = np.linalg.norm(x - com, axis=1)
    order = np.argsort(dist)
    r50 = dist[order][np.searchsorted(np.cumsum(m[order]), 0.5 * m.sum())]
    rng = np.random.default_rng(12345)
    u = rng.normal(size=(400000, 3))
    points = com + u / np.linalg.norm(u, axis=1)[:, None] * (r50 * rng.random(400000) ** (1 / 3))[:, None]
    near, which = tree.query(points)
    phi = float(np.mean(near < r[which]))  # equal spheres: the nearest centre decides
    if r.min() != r.max():
        hits = tree.query_ball_point(points, r.max())
        phi = float(np.mean([any(np.linalg.norm(x[j] - p) < r[j] for j in h) for p, h in zip(points, hits)]))
    return contacts, phi, r50
import os
names = ("contacts", "packing fraction", "settled radius [m]")
tolerance = {"contacts": float(os.environ.get("CONTACTS_TOLERANCE", "0.02")), "packing fraction": 0.01,
             "settled radius [m]": 0.01}
ref = stats(sys.argv[1])
bad = 0
for path in sys.argv[1:]:
    s = stats(path)
    line = "  ".join(f"{n} {v:.6g} ({100 * (v / r - 1):+.2f} %)" for n, v, r in zip(names, s, ref))
    print(f"{path}: {line}")
    for n, v, r in zip(names, s, ref):
        if abs(v / r - 1) > tolerance[n]:
            print(f"  {n} differs from 1 rank by more than {100 * tolerance[n]:.0f} %", file=sys.stderr)
            bad += 1
sys.exit(1 if bad else 0)
PY
$PY stats.py ranks1/$final ranks2/$final ranks4/$final || fail "statistics differ between rank counts by more than their tolerances"

# Whether snapshots hold the same bits (rows in any order): the first against each of the others.
cat > same.py <<'PY'
import sys
import h5py, numpy as np
def rows(path):
    with h5py.File(path, "r") as f:
        order = np.argsort(f["id"][()])
        return {k: f[k][()][order] for k in ("id", "position", "velocity", "spin")}
a = rows(sys.argv[1])
all_same = True
for path in sys.argv[2:]:
    b = rows(path)
    same = True
    for k in a:
        if not (a[k].shape == b[k].shape and np.array_equal(a[k].view(np.uint8), b[k].view(np.uint8))):
            worst = np.max(np.abs(a[k] - b[k])) / np.max(np.abs(a[k]))
            print(f"  {path}: {k} differs, largest difference {worst:.3e} of the largest value", file=sys.stderr)
            same = False
    print(("bit-identical to " if same else "NOT bit-identical to ") + sys.argv[1] + ": " + path)
    all_same = all_same and same
sys.exit(0 if all_same else 1)
PY

# Restart from the half-way checkpoint on the same rank count, into a fresh folder.
for np in 1 2; do
  $PY - ranks$np/$half <<'PY' || fail "$np ranks: the half-way checkpoint holds no contacts"
import sys
import h5py, numpy as np
from scipy.spatial import cKDTree
with h5py.File(sys.argv[1], "r") as f:
    x, r = f["position"][()], f["radius"][()]
pairs = cKDTree(x).query_pairs(2.0 * r.max(), output_type="ndarray")
d = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
n = int(np.count_nonzero(d < r[pairs[:, 0]] + r[pairs[:, 1]]))
print(f"{sys.argv[1]}: {n} contacts")
sys.exit(0 if n >= 100 else 1)
PY
  start=$SECONDS
  OMP_NUM_THREADS=$((np == 1 ? 2 : 1)) "${MPIRUN[@]}" -np $np "$GRAVEL" run pile.toml \
    --set output.dir=\"restart$np\" --restart ranks$np/$half > restart$np.log || fail "$np ranks: restart failed"
  echo "$np rank(s): restart from step $HALF, $((STEPS - HALF)) steps in $((SECONDS - start)) s"
  grep -q "restarted from ranks$np/$half" restart$np.log || fail "$np ranks: did not restart from $half"
  $PY same.py ranks$np/$final restart$np/$final || fail "$np ranks: the restart is not bit-identical"
done

# domain.reproducible: the same bits on every rank count, and across rank counts through a checkpoint.
for np in 1 2 4; do
  start=$SECONDS
  OMP_NUM_THREADS=$((np == 1 ? 2 : 1)) "${MPIRUN[@]}" -np $np "$GRAVEL" run pile.toml --set domain.reproducible=true \
    --set output.dir=\"same$np\" > same$np.log || fail "$np ranks, reproducible: run failed (same$np.log)"
  echo "$np rank(s), reproducible: $STEPS steps in $((SECONDS - start)) s"
done
$PY same.py same1/$final same2/$final same4/$final || fail "reproducible: the rank counts' results differ"
CONTACTS_TOLERANCE=0.01 $PY stats.py same1/$final same2/$final same4/$final ||
  fail "reproducible: statistics differ between rank counts by more than 1 %"
for np in 4 1; do
  OMP_NUM_THREADS=1 "${MPIRUN[@]}" -np $np "$GRAVEL" run pile.toml --set domain.reproducible=true \
    --set output.dir=\"across$np\" --restart same2/$half > across$np.log || fail "reproducible: restart on $np ranks failed"
  grep -q "restarted from same2/$half" across$np.log || fail "reproducible: did not restart from same2/$half"
  $PY same.py same2/$final across$np/$final || fail "reproducible: the 2-rank checkpoint continued on $np ranks differs"
done
finish
