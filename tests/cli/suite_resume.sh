#!/usr/bin/env bash
# An interrupted suite resumes: started, its whole process group killed (SIGKILL: no checkpoint at the
# signal, the runs die between their step checkpoints), then run again. The runs finish from their latest
# checkpoints, and their last snapshots and analysis.json are the same bits as those of the same suite run
# without interruption in another folder (same rank count: restarts continue bit for bit). --status says
# interrupted in between. Then once more, stopped by SIGTERM to the suite alone (exit 75), and resumed.
GRAVEL=$1
source "$(dirname "$0")/lib.sh"

cat > base.toml <<'TOML'
[run]
name = "cloud"
n_steps = 1000
dt = "20 s"
[initial]
kind = "sphere_cloud"
n = 400
radius = "20 m"
density = "2500 kg/m^3"
packing_fraction = 0.05
[gravity]
solver = "direct"
[output]
snapshot_every = 500
[checkpoint]
every = 50
[diagnostics]
every = 50
progress = "off"
TOML
for d in killed whole; do
  printf '[suite]\nbase = "base.toml"\ndir = "out/%s"\nranks = 2\n[grid]\n"run.seed" = [1, 2]\n' $d > $d.toml
done
names="seed-1 seed-2"

"$GRAVEL" suite whole.toml --jobs 1 > whole.txt || fail "the uninterrupted suite failed: $(cat whole.txt)"

setsid "$GRAVEL" suite killed.toml --jobs 1 > killed1.txt 2>&1 &
suite_pid=$!
# Kill once the first run has written two checkpoints (step 100), a tenth of the way through its 1000 steps.
for _ in $(seq 600); do
  [ "$(ls out/killed/seed-1/checkpoints 2> /dev/null | grep -c '^checkpoint_.*\.h5$')" -ge 2 ] && break
  sleep 0.05
done
kill -KILL -- -"$suite_pid" 2> /dev/null || true
wait "$suite_pid" 2> /dev/null || true
# mpirun puts its ranks in process groups of their own: they outlive the kill until they notice that their
# mpirun is gone (a fraction of a second). Wait for them (pgrep only looks).
for _ in $(seq 200); do pgrep -f "gravel run out/killed/" > /dev/null || break; sleep 0.05; done
pgrep -f "gravel run out/killed/" > /dev/null && fail "ranks of the killed suite still run after 10 s"
[ ! -e out/killed/seed-1/done ] || fail "seed-1 finished before the kill (make the runs longer)"
last=$(ls out/killed/seed-1/checkpoints | tail -1)
"$GRAVEL" suite killed.toml --status > status_killed.txt
grep -q '^seed-1 *interrupted' status_killed.txt || fail "--status after the kill: $(cat status_killed.txt)"
grep -q '^seed-2 *pending' status_killed.txt || fail "--status: seed-2 not pending: $(cat status_killed.txt)"
echo "ok   killed with $last written: $(grep '^seed-1' status_killed.txt)"

# Again, and stopped by SIGTERM to the suite alone: it passes the signal on, the run writes a checkpoint at
# the signal, the suite exits 75.
"$GRAVEL" suite killed.toml --jobs 1 > killed2.txt 2> killed2.err &
suite_pid=$!
# (Once seed-2, the fresh one, has a checkpoint: where seed-1 resumes depends on how far the ranks got.)
for _ in $(seq 600); do compgen -G "out/killed/seed-2/checkpoints/checkpoint_*.h5" > /dev/null && break; sleep 0.05; done
kill -TERM "$suite_pid"
status=0
wait "$suite_pid" || status=$?
[ "$status" -eq 75 ] || fail "the suite stopped by SIGTERM exited with $status: $(cat killed2.err)"
grep -q "start seed-1: continued from its latest checkpoint" killed2.txt || fail "seed-1 did not continue: $(cat killed2.txt)"
grep -q "(stop signal)" out/killed/seed-2/run.out || fail "seed-2 wrote no checkpoint at the stop signal"
echo "ok   SIGTERM to the suite: exit 75, $(grep -h '(stop signal)' out/killed/seed-2/run.out)"

"$GRAVEL" suite killed.toml --jobs 1 > killed3.txt || fail "the resumed suite failed: $(cat killed3.txt)"
grep -q "all 2 runs done" killed3.txt || fail "the resumed suite did not finish: $(cat killed3.txt)"
grep -q "start seed-2: continued from its latest checkpoint" killed3.txt || fail "seed-2 did not continue: $(cat killed3.txt)"
grep -q "restarted from" out/killed/seed-1/run.out || fail "seed-1's run.out shows no restart"
for n in $names; do
  "$GRAVEL" compare out/whole/$n/snapshot_000001000.h5 out/killed/$n/snapshot_000001000.h5 --tolerance 0 \
    > compare_$n.txt || fail "$n: the resumed run differs: $(tail -1 compare_$n.txt)"
  cmp -s out/whole/$n/analysis.json out/killed/$n/analysis.json || fail "$n: analysis.json differs"
done
echo "ok   resumed runs bit-identical to the uninterrupted ones: $(tail -1 compare_seed-1.txt)"
finish
