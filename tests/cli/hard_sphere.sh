#!/usr/bin/env bash
# Hard spheres from the command line (PHYSICS.md §3): a cold cloud of 2000 spheres collapsing under tree
# gravity with merge-or-bounce. gravel check names the model; the mass is kept through the merges;
# merges.csv lists one row per merge, its absorbed ids gone from the last snapshot (on 1 rank, and on 2 in
# the default, not reproducible, mode); a restart from a step with merges behind and ahead continues
# bit-identically, merges.csv included; with domain.reproducible 1, 2 and 4 ranks give the same bits, and
# so does a 2-rank checkpoint continued on 3; a misplaced section is refused in one sentence.
GRAVEL=$1
source "$(dirname "$0")/lib.sh"

cat > run.toml <<'TOML'
[run]
name = "hard"
n_steps = 240
dt = "20 s"
[initial]
kind = "sphere_cloud"
n = 2000
radius = "20 m"
density = "2500 kg/m^3"
packing_fraction = 0.05
[gravity]
solver = "tree"
[contacts]
model = "hard_sphere"
[contacts.hard_sphere]
outcomes = "merge_or_bounce"
eps_n = 0.5
[output]
snapshot_every = 120
[checkpoint]
every = 120
[diagnostics]
every = 20
progress = "off"
TOML

"$GRAVEL" check run.toml > check.txt
grep -q "collisions: hard spheres, found within each drift; merge at <= 1.0 x the escape speed" check.txt ||
  fail "gravel check does not name the hard-sphere model: $(grep collisions check.txt)"

"$GRAVEL" run run.toml --set output.dir=\"full\" > full.log
"$GRAVEL" run run.toml --set output.dir=\"split\" --set run.n_steps=120 > first.log
"$GRAVEL" run run.toml --set output.dir=\"split\" --restart latest > second.log
"$GRAVEL" compare full/snapshot_000000240.h5 split/snapshot_000000240.h5 --tolerance 0 > compare.txt ||
  fail "the restart is not bit-identical: $(tail -1 compare.txt)"
cmp -s full/merges.csv split/merges.csv || fail "merges.csv differs after the restart"
echo "ok   restart at step 120: $(tail -1 compare.txt); merges.csv the same"

# The ledger of a run's particles against its merges.csv: the mass kept, one row per merge, the absorbed
# ids gone. On 1 rank, and on 2 without domain.reproducible (the default mode: each rank's gravity differs
# in round-off, the collisions are still resolved by every rank alike).
"${MPIRUN[@]}" -np 2 "$GRAVEL" run run.toml --set output.dir=\"two\" > two.log || fail "2 ranks: the run failed"
cat > merges_check.py <<'PY'
import csv, sys, h5py
d = sys.argv[1]
with h5py.File(d + "/snapshot_000000000.h5") as f0, h5py.File(d + "/snapshot_000000240.h5") as f1:
    m0, m1 = f0["mass"][:].sum(), f1["mass"][:].sum()
    n0, n1 = len(f0["id"]), len(f1["id"])
    ids = set(int(i) for i in f1["id"][:])
rows = list(csv.DictReader(open(d + "/merges.csv")))
errors = []
if abs(m1 - m0) > 1e-14 * m0: errors.append(f"mass {m0} -> {m1}")
if n0 - n1 != len(rows): errors.append(f"{n0} -> {n1} particles but {len(rows)} merges listed")
if len(rows) < 10: errors.append(f"only {len(rows)} merges: the scene does not test merging")
gone = [r["absorbed_id"] for r in rows if int(r["absorbed_id"]) in ids]
if gone: errors.append(f"absorbed ids still present: {gone[:5]}")
if errors: print("; ".join(errors)); sys.exit(1)
print(f"{n0} -> {n1} particles, {len(rows)} merges, mass kept to {abs(m1 - m0) / m0:.1e}")
PY
for run in full two; do
  if ! report=$("$PY" merges_check.py $run); then fail "$run: $report"; else echo "ok   $run: $report"; fi
done

# Several ranks, domain.reproducible: every rank resolves all collisions in id order, so 1, 2 and 4 ranks
# give the same bits (snapshots and merges.csv), and the 2-rank run's checkpoint at step 120 (merges
# behind and ahead) continues on 3 ranks to the same bits again.
REPRO=(--set domain.reproducible=true)
"$GRAVEL" run run.toml "${REPRO[@]}" --set output.dir=\"np1\" > np1.log
for n in 2 4; do
  "${MPIRUN[@]}" -np $n "$GRAVEL" run run.toml "${REPRO[@]}" --set output.dir=\"np$n\" > np$n.log
done
"${MPIRUN[@]}" -np 3 "$GRAVEL" run run.toml "${REPRO[@]}" --set output.dir=\"np2to3\" \
  --restart np2/checkpoints/checkpoint_000000120.h5 > np2to3.log
awk -F, 'NR == 1 || $1 > 120' np1/merges.csv > np1_after_120.csv  # what the continuation writes
for run in np2 np4 np2to3; do
  expected=np1/merges.csv
  [ $run = np2to3 ] && expected=np1_after_120.csv
  if ! "$GRAVEL" compare np1/snapshot_000000240.h5 $run/snapshot_000000240.h5 --tolerance 0 > $run.cmp; then
    fail "$run: not the bits of 1 rank: $(tail -1 $run.cmp)"
  elif ! cmp -s $expected $run/merges.csv; then
    fail "$run: merges.csv differs from 1 rank's"
  else
    echo "ok   $run: $(tail -1 $run.cmp); merges.csv the same"
  fi
done
# gravel bench collisions: its JSON keys, and collisions found.
"$GRAVEL" bench collisions --n 3000 --steps 2 --warmup 1 --json > bench.json
if ! bench=$("$PY" - bench.json <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
keys = ["n", "steps", "collisions_per_step", "search_s", "resolve_s", "ledger_s", "s_per_step",
        "peak_rss_bytes"]
missing = [k for k in keys if k not in d]
if missing or d["collisions_per_step"] <= 0: print(f"missing {missing} or no collisions: {d}"); sys.exit(1)
print(f"{d['collisions_per_step']} collisions per step at n = {d['n']}")
PY
); then fail "bench collisions: $bench"; else echo "ok   bench collisions: $bench"; fi

expect_error section "contacts.hard_sphere is given but contacts.model = \"ssdem\"" \
  "$GRAVEL" check run.toml --set contacts.model=\"ssdem\"

# Spheres that overlap at the start (the cloud's radii grown by 80 %): an error naming a pair by default;
# pushed apart with overlap = "push_apart" (the centre of mass kept: merge_unit), after which no pair
# overlaps at step 1, the mass is what it was, and stderr says how many pairs were pushed.
"$PY" - full/snapshot_000000000.h5 fat.h5 <<'PY'
import shutil, sys, h5py
shutil.copy(sys.argv[1], sys.argv[2])
with h5py.File(sys.argv[2], "r+") as f:
    f["radius"][...] = 1.8 * f["radius"][:]
PY
sed -e '/^\[initial\]/,/^\[gravity\]/c\[initial]\nkind = "snapshot"\nfile = "fat.h5"\n[gravity]' \
  -e 's/^n_steps = .*/n_steps = 2/' -e 's/^outcomes = .*/outcomes = "bounce"/' run.toml > fat.toml

expect_error overlap "overlap at the start of a step" \
  "$GRAVEL" run fat.toml --set output.dir=\"fat_error\"
"$GRAVEL" run fat.toml --set contacts.hard_sphere.overlap=\"push_apart\" \
  --set output.dir=\"fat\" --set output.snapshot_every=1 > fat.log 2> fat.err || fail "push_apart: the run failed"
if ! pushed=$("$PY" - fat.h5 fat/snapshot_000000001.h5 fat.err <<'PY'
import sys, h5py, numpy as np
from scipy.spatial import cKDTree
with h5py.File(sys.argv[1]) as f0, h5py.File(sys.argv[2]) as f1:
    m0, x0, r = f0["mass"][:], f0["position"][:], f0["radius"][:]
    m1, x1 = f1["mass"][:], f1["position"][:]
pairs = cKDTree(x0).query_pairs(2.5 * r.max())
overlapping0 = sum(np.linalg.norm(x0[i] - x0[j]) < r[i] + r[j] for i, j in pairs)
# At step 1 the spheres have drifted one step from touching: none may overlap.
pairs = cKDTree(x1).query_pairs(2.5 * r.max())
deepest = max(0.0, max((r[i] + r[j] - np.linalg.norm(x1[i] - x1[j])) / (r[i] + r[j]) for i, j in pairs))
said = open(sys.argv[3]).read().strip().splitlines()
errors = []
if overlapping0 < 100: errors.append(f"only {overlapping0} pairs overlapped at the start")
if deepest > 1e-9: errors.append(f"a pair overlaps by {deepest:.1e} of contact at step 1")
if m1.sum() != m0.sum(): errors.append("the mass changed")
if not said or "pushed apart" not in said[0]: errors.append(f"stderr does not say so: {said[:1]}")
print("; ".join(errors) or f"{overlapping0} pairs overlapped at the start, none at step 1 (deepest "
      f"{deepest:.1e}); {said[0]}")
sys.exit(1 if errors else 0)
PY
); then fail "push_apart: $pushed"; else echo "ok   push_apart: $pushed"; fi
finish
