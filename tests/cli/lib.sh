# Shared helpers of the command-line tests. Sourced with GRAVEL (the binary) set.
set -euo pipefail
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
MPIRUN=(mpirun --oversubscribe --allow-run-as-root)
PY=/usr/bin/python3   # Debian's python3 has h5py
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
failures=0

fail() {
  echo "FAIL: $*" >&2
  failures=$((failures + 1))
}

# expect_error NAME EXPECTED_SUBSTRING COMMAND...: the command must exit non-zero with exactly one line on
# stderr containing EXPECTED_SUBSTRING.
expect_error() {
  local name=$1 expected=$2
  shift 2
  local status=0
  "$@" > "$name.out" 2> "$name.err" || status=$?
  if [ "$status" -eq 0 ]; then fail "$name: exit status 0, expected an error"; return; fi
  local lines
  lines=$(wc -l < "$name.err")
  if [ "$lines" -ne 1 ]; then fail "$name: $lines lines on stderr, expected 1:"; cat "$name.err" >&2; return; fi
  if ! grep -qF -- "$expected" "$name.err"; then
    fail "$name: stderr does not contain '$expected':"; cat "$name.err" >&2; return
  fi
  echo "ok   $name: $(cat "$name.err")"
}

finish() {
  if [ "$failures" -ne 0 ]; then echo "$failures failure(s)" >&2; exit 1; fi
  echo "all passed"
}

# small_handoff_scene: sph.h5, a synthetic SPH impact of 20,000 particles, and handoff.toml, a [handoff]
# config that turns it into 3,000 spheres (the shared start of the handoff tests).
small_handoff_scene() {
  "$GRAVEL" ic sph-impact --n 20000 --seed 5 -o sph.h5 > ic.log
  cat > handoff.toml <<'TOML'
[handoff]
input = "sph.h5"
[handoff.aggregate]
n_out = 3000
[handoff.remap]
interpolation = "linear"
spins = "curl"
TOML
}
