#!/usr/bin/env bash
# Perfect merging at scale (PHYSICS.md §3.3): a cold cloud of 10^4 equal spheres (20 m, packing fraction
# 0.05) collapses under its own gravity and merges, every collision, into one body within 1.6 h (the
# free-fall time is 1.42 h); 3 h of 20 s steps.
#  1. Tree gravity with domain.reproducible on 1, 2 and 4 ranks: the same bits in mid-collapse (step 240,
#     about 2400 bodies left) and at the end, and the same merges.csv; the mass kept to 1e-14.
#  2. Direct summation on 1 rank, whose forces are pairwise opposite: the momentum kept to 1e-12 of
#     sqrt(2 M K_max) through 9999 merges, and the energy ledger (kinetic + potential + dissipated, the
#     merges' share counted as merge_ledger.hpp says) closed to 1e-6 once one body is left. Before the
#     merges begin it is within 1e-5 and while they go on within 1e-4: the leapfrog's own error in the
#     crowding, ~dt^2, which goes with the pairs (measured: 5.3e-7 after, 1.1e-6 before, 4.0e-5 during;
#     at 10 s 1.4e-7, 2.8e-7, 1.0e-5; at 5 s 3.6e-8, 6.9e-8, 2.8e-6). At step 240, in mid-merging, the
#     ledger less the leapfrog's h^2 H2 term (from the snapshots) is the ledger of the modified energy the
#     leapfrog conserves: within 1e-6 (measured 1e-8).
GRAVEL=$1
source "$(dirname "$0")/lib.sh"

cat > cloud.toml <<'TOML'
[run]
name = "cloud"
t_end = "3 h"
dt = "20 s"
[initial]
kind = "sphere_cloud"
n = 10000
radius = "20 m"
density = "2500 kg/m^3"
packing_fraction = 0.05
[gravity]
solver = "tree"
[domain]
reproducible = true
[contacts]
model = "hard_sphere"
[contacts.hard_sphere]
outcomes = "merge"
[output]
snapshot_every = 240
[checkpoint]
at_end = false
[diagnostics]
every = 10
progress = "off"
TOML

for n in 1 2 4; do
  start=$SECONDS
  "${MPIRUN[@]}" -np $n "$GRAVEL" run cloud.toml --set output.dir=\"np$n\" > np$n.log || fail "$n ranks: the run failed"
  echo "$n rank(s): $((SECONDS - start)) s"
done
for n in 2 4; do
  for step in 000000240 000000480; do
    if ! "$GRAVEL" compare np1/snapshot_$step.h5 np$n/snapshot_$step.h5 --tolerance 0 > np$n.$step.cmp; then
      fail "$n ranks, step $step: not the bits of 1 rank: $(tail -1 np$n.$step.cmp)"
    fi
  done
  cmp -s np1/merges.csv np$n/merges.csv || fail "$n ranks: merges.csv differs from 1 rank's"
done
echo "ok   2 and 4 ranks at step 240: $(tail -1 np4.000000240.cmp); at 480 too; merges.csv the same"

"$GRAVEL" run cloud.toml --set output.dir=\"direct\" --set gravity.solver=\"direct\" \
  --set domain.reproducible=false --set "output.snapshot_interval=\"4800 s\"" > direct.log ||
  fail "direct summation: the run failed"
if ! report=$("$PY" - np1 direct <<'PY'
import csv, sys
import h5py, numpy as np
tree, direct = sys.argv[1], sys.argv[2]
errors = []
with h5py.File(tree + "/snapshot_000000000.h5") as f0, h5py.File(tree + "/snapshot_000000240.h5") as f1:
    m0, m1, left = f0["mass"][:].sum(), f1["mass"][:].sum(), len(f1["id"])
mass = abs(m1 - m0) / m0
if mass > 1e-14: errors.append(f"mass changed by {mass:.1e}")
rows = list(csv.DictReader(open(direct + "/diagnostics.csv")))
merges = [int(r["merges"]) for r in rows]
scale = np.sqrt(2 * m0 * max(float(r["kinetic_J"]) for r in rows))
momentum = max(np.linalg.norm([float(r[f"momentum_{a}"]) for a in "xyz"]) for r in rows) / scale
e0 = float(rows[0]["total_J"])
error = [abs(float(r["total_J"]) - e0) / abs(e0) for r in rows]
before = max(e for e, m in zip(error, merges) if m == 0)
if momentum > 1e-12: errors.append(f"momentum off by {momentum:.1e}")
if before > 1e-5: errors.append(f"ledger off by {before:.1e} before the merges")
# Once one body is left the leapfrog's energy is its conserved modified energy again: the ledger's
# closure. While the spheres crowd in, the leapfrog's own error (~dt^2) shows: worst, not closure.
after = error[-1]
if after > 1e-6: errors.append(f"ledger off by {after:.1e} after the merges")
if max(error) > 1e-4: errors.append(f"ledger off by {max(error):.1e} during the merges")
if merges[-1] != 9999: errors.append(f"{merges[-1]} merges, not 9999 (one body)")
# In mid-merging (step 240) that worst is the leapfrog's energy less the modified energy it conserves,
# -h^2 (H2(t) - H2(0)) with H2 = sum_pairs u.U''.u / 12 - sum m |a|^2 / 24 (direct sums over the snapshots):
# the ledger of the modified energy, the merges' share included, must close.
G, h = 6.674e-11, 20.0
def h2(path):
    with h5py.File(path) as f:
        x, v, m = f["position"][:], f["velocity"][:], f["mass"][:]
    hessian, force = 0.0, 0.0
    for i0 in range(0, len(m), 500):
        r = x[None, :, :] - x[i0:i0 + 500, None, :]
        u = v[None, :, :] - v[i0:i0 + 500, None, :]
        d = np.linalg.norm(r, axis=2)
        d[np.arange(len(r)), np.arange(i0, i0 + len(r))] = np.inf
        a = G * np.einsum("j,ijk->ik", m, r / d[:, :, None] ** 3)
        force += np.sum(m[i0:i0 + 500] * np.sum(a * a, axis=1))
        q = (3 * (np.einsum("ijk,ijk->ij", u, r) / d) ** 2 - np.einsum("ijk,ijk->ij", u, u)) / d ** 3
        hessian -= 0.5 * G * np.einsum("i,j,ij->", m[i0:i0 + 500], m, q)
    return hessian / 12 - force / 24
mid = next(r for r in rows if r["step"] == "240")
offset = -h * h * (h2(direct + "/snapshot_000000240.h5") - h2(direct + "/snapshot_000000000.h5")) / abs(e0)
ledger_mid = (float(mid["total_J"]) - e0) / abs(e0)
modified = abs(ledger_mid - offset)
if modified > 1e-6: errors.append(f"modified-energy ledger off by {modified:.1e} at step 240")
print("; ".join(errors) or f"mass kept to {mass:.1e} ({left} bodies at step 240); direct summation: "
      f"{merges[-1]} merges, momentum to {momentum:.1e}, ledger to {before:.1e} before the merges, "
      f"{after:.1e} after them ({max(error):.1e} at worst during them; at step 240 {ledger_mid:.3e}, "
      f"the leapfrog's own h^2 H2 {offset:.3e}: the modified energy's ledger to {modified:.1e})")
sys.exit(1 if errors else 0)
PY
); then fail "$report"; else echo "ok   $report"; fi
finish
