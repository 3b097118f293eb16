#!/usr/bin/env bash
# gravel suite refuses a bad suite file before writing anything: one sentence on stderr naming the suite file
# (with the line) and the culprit, a non-zero exit, and no run folder left behind.
GRAVEL=$1
source "$(dirname "$0")/lib.sh"

cat > base.toml <<'TOML'
[run]
n_steps = 10
dt = "10 s"
[initial]
kind = "sphere_cloud"
n = 50
radius = "20 m"
density = "2500 kg/m^3"
[gravity]
solver = "direct"
TOML
mkdir -p sph && touch sph/a.h5 sph/b.h5

# bad NAME EXPECTED LINES...: a suite file of the lines; gravel suite --dry-run must refuse it with EXPECTED.
bad() {
  local name=$1 expected=$2
  shift 2
  printf '%s\n' "$@" > "$name.toml"
  expect_error "$name" "$expected" "$GRAVEL" suite "$name.toml" --dry-run
  [ ! -e "out/suites/$name" ] || fail "$name: out/suites/$name was written"
}

bad unknown_axis 'unknown_axis.toml:4: axis initial.radiuss="1 m": initial.radiuss is not a known key' \
  '[suite]' 'base = "base.toml"' '[grid]' '"initial.radiuss" = ["1 m"]'
bad wrong_unit 'wrong_unit.toml:4: axis initial.radius="2 kg"' \
  '[suite]' 'base = "base.toml"' '[grid]' '"initial.radius" = ["1 m", "2 kg"]'
bad wrong_type 'wrong_type.toml:4: axis gravity.solver=5' \
  '[suite]' 'base = "base.toml"' '[grid]' '"gravity.solver" = [5]'
bad empty_axis 'empty_axis.toml:4: axis run.seed is empty' \
  '[suite]' 'base = "base.toml"' '[grid]' '"run.seed" = []'
bad twice 'twice.toml:5: axis run.seed is set twice (also at line 4)' \
  '[suite]' 'base = "base.toml"' '[grid]' '"run.seed" = [1, 2]' 'run.seed = [3]'
bad grid_and_list 'grid_and_list.toml:6: axis run.seed is set twice (also at line 4)' \
  '[suite]' 'base = "base.toml"' '[grid]' '"run.seed" = [1, 2]' '[[list]]' '"run . seed" = 3'
bad list_rows 'this [[list]] row does not set initial.n' \
  '[suite]' 'base = "base.toml"' '[[list]]' '"run.seed" = 3' '"initial.n" = 20' '[[list]]' '"run.seed" = 4'
bad no_glob 'no_glob.toml:4: axis initial.file: the glob "sph/*.hdf5" matches no file' \
  '[suite]' 'base = "base.toml"' '[grid]' '"initial.file" = { glob = "sph/*.hdf5" }'
bad no_base 'no_base.toml:1: the base config "nothere.toml"' \
  '[suite]' 'base = "nothere.toml"' '[grid]' '"run.seed" = [1]'
bad suite_key 'suite_key.toml:3: [suite] has no key "job" (did you mean jobs?)' \
  '[suite]' 'base = "base.toml"' 'job = 2' '[grid]' '"run.seed" = [1]'
bad no_axes 'no_axes.toml:1: the suite has no axes' '[suite]' 'base = "base.toml"'
bad top_table 'top_table.toml:3: "grids" is not a part of a suite file' \
  '[suite]' 'base = "base.toml"' '[grids]' '"run.seed" = [1]'
bad output_dir 'output_dir.toml:4: axis output.dir' \
  '[suite]' 'base = "base.toml"' '[grid]' '"output.dir" = ["a", "b"]'
bad syntax 'syntax.toml:5: TOML syntax error' '[suite]' 'base = "base.toml"' '[grid]' '"run.seed" = [1'
expect_error missing_suite 'nosuch.toml: the suite file does not exist' "$GRAVEL" suite nosuch.toml
# Under mpirun (whose own lines join stderr): refused, naming why.
if "${MPIRUN[@]}" -np 2 "$GRAVEL" suite no_axes.toml > mpi.out 2> mpi.err; then fail "accepted under mpirun -np 2"
elif ! grep -q "start it without mpirun" mpi.err; then fail "under mpirun: $(head -1 mpi.err)"
else echo "ok   under_mpirun: $(grep 'without mpirun' mpi.err)"; fi
finish
