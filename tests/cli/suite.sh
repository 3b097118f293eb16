#!/usr/bin/env bash
# gravel suite: a 2x2 grid over a small cloud under direct gravity. The folders get the names built from the
# values and config.toml files holding them (read back with Python's tomllib) and output.dir; --dry-run runs
# nothing; --status says pending, then done at the last step; --slurm writes a script that bash accepts and
# that names every run; --summary writes one row per run and the plots, and fits Q*_RD to fake impacts
# built for a known Q*.
GRAVEL=$1
source "$(dirname "$0")/lib.sh"

cat > base.toml <<'TOML'
[run]
name = "cloud"
n_steps = 60
dt = "20 s"
[initial]
kind = "sphere_cloud"
n = 100
radius = "20 m"
density = "2500 kg/m^3"
packing_fraction = 0.05
[gravity]
solver = "direct"
[output]
snapshot_every = 30
[checkpoint]
every = 20
[diagnostics]
every = 10
progress = "off"
TOML
mkdir -p suites
cat > suites/grid.toml <<'TOML'
[suite]
base = "../base.toml"
dir = "out/grid"
jobs = 2
[grid]
"run.seed" = [1, 2]
"initial.velocity_dispersion" = ["0 m/s", "0.01 m/s"]
TOML

"$GRAVEL" suite suites/grid.toml --dry-run > dry.txt
names="seed-1_velocity_dispersion-0m_s seed-1_velocity_dispersion-0.01m_s seed-2_velocity_dispersion-0m_s
seed-2_velocity_dispersion-0.01m_s"
[ "$(ls out/grid | grep -v runs.csv | sort)" = "$(echo $names | tr ' ' '\n' | sort)" ] ||
  fail "the run folders are $(ls out/grid | tr '\n' ' ')"
[ "$(grep -c "^pending  out/grid/" dry.txt)" -eq 4 ] || fail "--dry-run does not list 4 pending runs: $(cat dry.txt)"
for n in $names; do [ ! -e "out/grid/$n/diagnostics.csv" ] || fail "--dry-run ran $n"; done
cat > check_configs.py <<'PY'
import sys, tomllib
for seed in (1, 2):
    for label, sigma in (("0m_s", "0 m/s"), ("0.01m_s", "0.01 m/s")):
        name = f"seed-{seed}_velocity_dispersion-{label}"
        with open(f"out/grid/{name}/config.toml", "rb") as f:
            c = tomllib.load(f)
        got = (c["run"]["seed"], c["initial"]["velocity_dispersion"], c["output"]["dir"], c["initial"]["n"])
        want = (seed, sigma, f"out/grid/{name}", 100)
        if got != want:
            sys.exit(f"{name}: config.toml has {got}, expected {want}")
print("ok   4 config.toml files hold their seed, velocity_dispersion and output.dir")
PY
$PY check_configs.py || fail "config.toml values"
grep -q 'seed = 2' out/grid/seed-2_velocity_dispersion-0.01m_s/resolved.toml || fail "resolved.toml lacks seed = 2"
# A run's config.toml runs alone (and here: the same as in the suite).
"$GRAVEL" check out/grid/seed-2_velocity_dispersion-0.01m_s/config.toml > check.txt || fail "gravel check of config.toml"

"$GRAVEL" suite suites/grid.toml --status > status_before.txt
[ "$(grep -c ' pending ' status_before.txt)" -eq 4 ] || fail "--status before: $(cat status_before.txt)"
"$GRAVEL" suite suites/grid.toml > run.txt || fail "the suite failed: $(cat run.txt)"
"$GRAVEL" suite suites/grid.toml --status > status_after.txt
[ "$(grep -c ' done .* 60/60 ' status_after.txt)" -eq 4 ] || fail "--status after: $(cat status_after.txt)"
echo "ok   --status: $(sed -n 2p status_after.txt)"
for n in $names; do
  [ -e "out/grid/$n/done" ] && [ -e "out/grid/$n/snapshot_000000060.h5" ] || fail "$n: not done at step 60"
  $PY -c "import json,sys; a=json.load(open(sys.argv[1])); assert a['n_particles'] == 100, a" \
    "out/grid/$n/analysis.json" || fail "$n: analysis.json"
done
# Run again: everything done, nothing run.
"$GRAVEL" suite suites/grid.toml > again.txt
grep -q "4 done, 0 to run" again.txt || fail "a second call ran again: $(head -1 again.txt)"

"$GRAVEL" suite suites/grid.toml --slurm > slurm.txt
bash -n out/grid/suite.slurm || fail "suite.slurm is not valid bash"
grep -q '^#SBATCH --array=0-3$' out/grid/suite.slurm || fail "suite.slurm: no --array=0-3"
grep -q '^#SBATCH --requeue$' out/grid/suite.slurm || fail "suite.slurm: no --requeue"
for n in $names; do grep -q "'out/grid/$n'" out/grid/suite.slurm || fail "suite.slurm does not name $n"; done
grep -q "^cd '$PWD'" out/grid/suite.slurm || fail "suite.slurm does not cd to $PWD"
echo "ok   --slurm: $(cat slurm.txt)"

# Fake impacts for Q* = 2000 J/kg: Q_R = 2 Q* (1 - f) * (1 +- 2 %), so least squares gives Q* within ~2 %.
cat > fake_impacts.py <<'PY'
import json
qstar = 2000.0
runs = ["seed-1_velocity_dispersion-0m_s", "seed-1_velocity_dispersion-0.01m_s",
        "seed-2_velocity_dispersion-0m_s", "seed-2_velocity_dispersion-0.01m_s"]
for name, f, wobble in zip(runs, (0.8, 0.6, 0.4, 0.05), (1.02, 0.98, 1.01, 1.0)):
    path = f"out/grid/{name}/analysis.json"
    a = json.load(open(path))
    a["largest_fraction"] = f
    a.pop("b_over_a")  # a key a run may lack: an empty cell
    json.dump(a, open(path, "w"))
    q = 2 * qstar * (1 - f) * wobble
    mt, mi = 1e12, 1e10
    mu = mt * mi / (mt + mi)
    v = (2 * q * (mt + mi) / mu) ** 0.5
    json.dump({"target_mass_kg": mt, "impactor_mass_kg": mi, "speed_m_s": v, "angle_deg": 45,
               "reduced_mass_kg": mu, "specific_energy_J_kg": q}, open(f"out/grid/{name}/impact.json", "w"))
PY
$PY fake_impacts.py
"$GRAVEL" suite suites/grid.toml --summary > summary.txt || fail "--summary failed: $(cat summary.txt)"
cat summary.txt
[ "$(tail -n +2 out/grid/summary.csv | wc -l)" -eq 4 ] || fail "summary.csv has not 4 rows"
head -1 out/grid/summary.csv | grep -q '^name,run.seed,initial.velocity_dispersion,largest_fraction,' ||
  fail "summary.csv header: $(head -1 out/grid/summary.csv)"
[ -s out/grid/summary_qstar.png ] && [ -s out/grid/summary_sfd.png ] || fail "the plots are missing"
qstar=$(sed -n 's/^Q\*_RD = \([0-9.e+]*\) J\/kg.*/\1/p' summary.txt)
$PY -c "import sys; q = float(sys.argv[1]); sys.exit(abs(q / 2000 - 1) > 0.03)" "${qstar:-0}" ||
  fail "fitted Q*_RD = $qstar J/kg, constructed 2000"
echo "ok   --summary: Q*_RD = $qstar J/kg fitted, 2000 constructed (runs with 0.1 < f < 0.9)"

# A run that fails (its initial snapshot is missing) is one line on stderr; the other run finishes; exit 1.
cp out/grid/seed-1_velocity_dispersion-0m_s/snapshot_000000060.h5 start.h5
cat > from_snapshot.toml <<'TOML'
[run]
n_steps = 20
dt = "20 s"
[initial]
kind = "snapshot"
file = "start.h5"
[diagnostics]
progress = "off"
TOML
printf '[suite]\nbase = "from_snapshot.toml"\n[grid]\n"initial.file" = ["start.h5", "missing.h5"]\n' > fails.toml
status=0
"$GRAVEL" suite fails.toml > fails.out 2> fails.err || status=$?
[ "$status" -eq 1 ] || fail "a suite with a failed run exited with $status"
[ "$(grep -c '^failed file-missing.h5: gravel run exited with status 1' fails.err)" -eq 1 ] ||
  fail "the failed run is not reported in one line: $(cat fails.err)"
[ -e out/suites/fails/file-start.h5/done ] || fail "the run beside the failed one did not finish"
"$GRAVEL" suite fails.toml --status > fails_status.txt
grep -q '^file-missing.h5 *failed' fails_status.txt && grep -q '^file-start.h5 *done *20/20' fails_status.txt ||
  fail "--status of the failed suite: $(cat fails_status.txt)"
echo "ok   a failed run: $(head -1 fails.err)"

# A glob axis crossed with [[list]] rows; two axes ending in "every" are named by two parts of their keys.
mkdir -p starts && cp start.h5 starts/b.h5 && cp start.h5 starts/a.h5
cat > cross.toml <<'TOML'
[suite]
base = "from_snapshot.toml"
[grid]
"initial.file" = { glob = "starts/*.h5" }
[[list]]
"checkpoint.every" = 5
diagnostics.every = 2
[[list]]
"checkpoint.every" = 10
diagnostics.every = 4
TOML
"$GRAVEL" suite cross.toml --dry-run > cross.txt || fail "the crossed suite: $(cat cross.txt)"
want="file-a_checkpoint.every-5_diagnostics.every-2 file-a_checkpoint.every-10_diagnostics.every-4
file-b_checkpoint.every-5_diagnostics.every-2 file-b_checkpoint.every-10_diagnostics.every-4"
got=$(sed -n 's|^pending  out/suites/cross/\([^/]*\)/config.toml .*|\1|p' cross.txt | tr '\n' ' ')
[ "$got" = "$(echo $want) " ] || fail "the crossed suite's runs: $got"
grep -q '^file = "starts/b.h5"$' out/suites/cross/file-b_checkpoint.every-10_diagnostics.every-4/config.toml ||
  fail "the glob's value is not in config.toml"
echo "ok   glob x [[list]]: $got"
finish
