#!/usr/bin/env bash
# The guards that watch a run (PHYSICS.md §2.7): two spheres meet head-on at 3, 12 and 40 times the
# max_speed that k_n was derived from. At 3x the contact starts at 3 m/s, which the warning names with
# the pair, and the overlap passes pkdgrav's 3 % level (undamped, 3 x max_overlap / sqrt(2) = 6.4 %);
# at 12x it passes 15 % (25 %) and the warning says so; at 40x (85 %) the 50 % stop still stops the run.
# diagnostics.csv carries the largest overlap and approach speed; the log's last lines sum up the run.
GRAVEL=$1
source "$(dirname "$0")/lib.sh"

# Two spheres of radius 1 m, 2000 kg/m^3, 2.5 m apart (a gap of 0.5 m), approaching at v_rel.
scene() {  # scene FILE V_REL
  "$PY" - "$1" "$2" <<'PY'
import h5py, numpy as np, sys
v = float(sys.argv[2]) / 2
with h5py.File(sys.argv[1], "w") as f:
    f["id"] = np.array([0, 1], dtype=np.uint64)
    f["mass"] = np.full(2, 4.0 / 3.0 * np.pi * 2000.0)
    f["radius"] = np.ones(2)
    f["position"] = np.array([[-1.25, 0, 0], [1.25, 0, 0]])
    f["velocity"] = np.array([[v, 0, 0], [-v, 0, 0]])
    f["spin"] = np.zeros((2, 3))
PY
}
config() {  # config FILE SCENE T_END
  cat > "$1" <<TOML
[run]
t_end = "$3"
dt = "auto"
[initial]
kind = "snapshot"
file = "$2"
[gravity]
solver = "none"
[contacts]
model = "ssdem"
[contacts.ssdem]
max_speed = "1 m/s"
max_overlap = 0.03
eps_n = 0.9
[diagnostics]
every = 10
progress = "off"
[output]
dir = "out_${1%.toml}"
TOML
}

for v in 3 12; do
  scene "v$v.h5" "$v"
  config "v$v.toml" "v$v.h5" "$("$PY" -c "print(f'{1.0 / $v:.6g} s')")"
  "$GRAVEL" run "v$v.toml" > "v$v.log" 2>&1 || { cat "v$v.log" >&2; fail "the ${v}x run failed"; continue; }
done
if ! report=$("$PY" - <<'PY'
import csv, re
errors, said = [], []
for v, level, other in ((3, "above 3 %", "above 15 %"), (12, "above 15 %", None)):
    log = open(f"v{v}.log").read()
    rows = list(csv.DictReader(open(f"out_v{v}/diagnostics.csv")))
    overlap = max(float(r["largest_overlap"]) for r in rows)
    speed = max(float(r["largest_approach_m_s"]) for r in rows)
    started = re.search(r"particle 0 and particle 1 began a contact at ([0-9.]+) m/s along their line of centres, "
                        r"([0-9.]+) x the max_speed", log)
    if not started: errors.append(f"{v}x: no warning of the contact's speed naming the pair")
    elif abs(float(started.group(1)) - v) > 0.02 * v: errors.append(f"{v}x: the warning says {started.group(1)} m/s")
    if abs(speed - v) > 0.02 * v: errors.append(f"{v}x: largest_approach_m_s {speed}")
    if not re.search(r"particle 0 and particle 1 overlapped by [0-9.e+-]+ m, [0-9.]+ % of the smaller radius \(" + level, log):
        errors.append(f"{v}x: no '{level}' warning naming the pair")
    if other and other in log: errors.append(f"{v}x: warned '{other}' at an overlap of {overlap:.3f}")
    if "contact guards over the run: largest overlap" not in log: errors.append(f"{v}x: no summary line")
    said.append(f"{v}x: contact start {speed:.3f} m/s, largest overlap {100 * overlap:.1f} %")
print("; ".join(errors) or "; ".join(said))
raise SystemExit(1 if errors else 0)
PY
); then fail "$report"; else echo "ok   $report"; fi

scene v40.h5 40
config v40.toml v40.h5 "0.05 s"
# The warnings come first (stderr too); the run must end with the one-sentence stop.
if "$GRAVEL" run v40.toml > v40.log 2> v40.err; then
  fail "the 40x run did not stop"
elif ! tail -1 v40.err | grep -q "^error: step .*particle 0 and particle 1 overlap by .* (the limit is 50 %)"; then
  fail "the 40x run stopped without the 50 % message: $(tail -1 v40.err)"
else
  echo "ok   40x: $(tail -1 v40.err | cut -c1-120)..."
fi
finish
