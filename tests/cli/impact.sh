#!/usr/bin/env bash
# An impact scene run end to end: an HCP target and a spinning random-packing impactor, set on their two-body
# orbit 1.3 sums of the radii apart, held together by hard-sphere bounces under direct gravity. The first
# contact of two of their spheres is found from the snapshots (the drift of each step, as the code drifts:
# x + (v + a dt/2) t) and the relative speed and angle of the centres of mass there must be the ones asked
# for: within 0.5 % and 0.5 degrees (straight-line kinematics from the start would be 3 % off in speed).
# The start's masses follow the bulk densities; analysis.csv has a row every 50 steps, two aggregates (the
# bodies, unbound at 2.3 v_esc) and the target's share of the mass until they come within the linking gap; with
# run.stop_when = "largest_remnant_steady" over 100 s the run stops at step 100. Bad [initial] tables are
# one sentence each.
GRAVEL=$1
source "$(dirname "$0")/lib.sh"

cat > impact.toml <<'TOML'
[run]
name = "impact"
t_end = "380 s"
dt = "1 s"

[initial]
kind = "impact"
speed = "0.2 m/s"
angle = 40
separation = 1.3

[initial.target]
kind = "hcp"
n = 1000
radius = "100 m"
bulk_density = "2 g/cm^3"

[initial.impactor]
kind = "random"
n = 150
radius = "45 m"
bulk_density = "2 g/cm^3"
spin_period = "3 h"

[gravity]
solver = "direct"

[contacts]
model = "hard_sphere"

[contacts.hard_sphere]
outcomes = "bounce"

[analysis]
every = 50

[output]
dir = "out"
snapshot_every = 1
TOML
"$GRAVEL" run impact.toml --quiet > run.log 2>&1 || { cat run.log >&2; fail "the impact run failed"; finish; }

if ! report=$("$PY" - out 1.0 <<'PY'
import glob, json, math, sys
import h5py, numpy as np
out, dt = sys.argv[1], float(sys.argv[2])
imp = json.load(open(f"{out}/impact.json"))
errors = []
first = True
for f in sorted(glob.glob(f"{out}/snapshot_*.h5")):
    with h5py.File(f) as h:
        s = {k: h[k][...] for k in ("position", "velocity", "acceleration", "mass", "radius", "color")}
        time = float(h.attrs["time"])
    t, i = s["color"] == 0, s["color"] == 1
    if first:  # the bodies as built: their masses from the bulk densities, the centre of mass at rest
        first = False
        for sel, radius, name in ((t, 100.0, "target"), (i, 45.0, "impactor")):
            want = 2000.0 * 4 / 3 * math.pi * radius ** 3
            if abs(s["mass"][sel].sum() / want - 1) > 1e-12: errors.append(f"{name} mass {s['mass'][sel].sum()}")
        p = (s["mass"][:, None] * s["velocity"]).sum(0)
        if np.linalg.norm(p) > 1e-12 * (s["mass"] * np.linalg.norm(s["velocity"], axis=1)).sum():
            errors.append(f"momentum {p}")
    vh = s["velocity"] + 0.5 * dt * s["acceleration"]
    dx = s["position"][t][:, None, :] - s["position"][i][None, :, :]
    dv = vh[t][:, None, :] - vh[i][None, :, :]
    R = s["radius"][t][:, None] + s["radius"][i][None, :]
    a, b, c = (dv ** 2).sum(-1), 2 * (dx * dv).sum(-1), (dx ** 2).sum(-1) - R ** 2
    disc = b * b - 4 * a * c
    tau = np.where(disc >= 0, (-b - np.sqrt(np.maximum(disc, 0))) / (2 * a), np.inf)
    tau = np.where(tau >= -1e-9 * dt, tau, np.inf).min()
    if tau <= dt: break
else:
    print("the bodies never touched"); sys.exit(1)
m = s["mass"]
com = lambda sel, x: (m[sel][:, None] * x[sel]).sum(0) / m[sel].sum()
v = com(i, vh) - com(t, vh)
p = com(i, s["position"]) - com(t, s["position"]) + tau * v
speed = np.linalg.norm(v)
angle = math.degrees(math.acos(-p.dot(v) / (np.linalg.norm(p) * speed)))
if abs(speed / 0.2 - 1) > 5e-3: errors.append(f"speed {speed} m/s at first contact, asked 0.2")
if abs(angle - 40) > 0.5: errors.append(f"angle {angle} degrees at first contact, asked 40")
if abs(time + tau - imp["time_to_contact_s"]) > 0.05 * imp["time_to_contact_s"]: errors.append("contact time")
print("; ".join(errors) or f"first contact at t = {time + tau:.1f} s (aimed {imp['time_to_contact_s']:.1f} s): "
      f"speed {speed:.6f} m/s ({speed / 0.2 - 1:+.1e}), angle {angle:.3f} degrees ({angle - 40:+.3f})")
sys.exit(1 if errors else 0)
PY
); then fail "$report"; else echo "ok   $report"; fi

if ! report=$("$PY" - out/analysis.csv out/impact.json <<'PY'
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
imp = json.load(open(sys.argv[2]))
share = imp["target_mass_kg"] / (imp["target_mass_kg"] + imp["impactor_mass_kg"])
errors = []
if [int(r["step"]) for r in rows] != list(range(0, 351, 50)): errors.append(f"steps {[r['step'] for r in rows]}")
for r in rows[:-1]:  # the last, at 350 s, is within the linking gap of the contact (at ~355 s)
    if int(r["n_aggregates"]) != 2: errors.append(f"step {r['step']}: {r['n_aggregates']} aggregates")
    if abs(float(r["largest_fraction"]) / share - 1) > 1e-12: errors.append(f"step {r['step']}: {r['largest_fraction']}")
    if abs(float(r["escaping_fraction"]) - (1 - share)) > 1e-12: errors.append(f"step {r['step']}: escaping")
print("; ".join(errors) or f"analysis.csv: {len(rows)} rows, 2 aggregates to 300 s, the target's share {share:.6f}")
sys.exit(1 if errors else 0)
PY
); then fail "$report"; else echo "ok   $report"; fi

sed 's/^dir = "out"/dir = "steady"/; s/^snapshot_every = 1/snapshot_every = 0/; s/^dt = "1 s"/dt = "1 s"\nstop_when = "largest_remnant_steady"\nsteady_window = "100 s"/' \
  impact.toml > steady.toml
"$GRAVEL" run steady.toml > steady.log 2>&1 || { cat steady.log >&2; fail "the steady run failed"; }
if grep -q "steady: M_lr / M_tot changed by less than 0.001 over the last 1.667 min" steady/log.txt &&
  [ -e steady/snapshot_000000100.h5 ] && [ ! -e steady/snapshot_000000101.h5 ]; then
  echo "ok   stop_when = \"largest_remnant_steady\": stopped at step 100 (the window of 100 s covered)"
else
  fail "stop_when: $(tail -3 steady/log.txt)"; ls steady >&2
fi

# Bodies from files: a snapshot target and a pkdgrav .ss impactor (gravel ic writes both), their masses kept.
"$GRAVEL" ic sphere_cloud n=300 radius="8 m" density="2.5 g/cm^3" packing_fraction=0.5 -o target.h5 > ic.log
"$GRAVEL" ic sphere_cloud n=40 radius="6 m" density="2.5 g/cm^3" packing_fraction=0.5 -o impactor.ss >> ic.log
cat > files.toml <<'TOML'
[run]
n_steps = 1
dt = "1 s"
[initial]
kind = "impact"
speed = "0.3 m/s"
impact_parameter = 0.5
frame = "target"
[initial.target]
kind = "snapshot"
file = "target.h5"
[initial.impactor]
kind = "ss"
file = "impactor.ss"
[gravity]
solver = "direct"
[output]
dir = "files"
TOML
if "$GRAVEL" run files.toml --quiet > files.log 2>&1 &&
  "$PY" - <<'PY'
import json, sys, h5py, numpy as np
imp = json.load(open("files/impact.json"))
with h5py.File("target.h5") as f: m_t = f["mass"][...].sum()
with h5py.File("files/snapshot_000000000.h5") as f:
    c, m, v = f["color"][...], f["mass"][...], f["velocity"][...]
ok = (c == 0).sum() == 300 and (c == 1).sum() == 40 and abs(m[c == 0].sum() / m_t - 1) < 1e-12
ok &= abs(imp["target_mass_kg"] / m_t - 1) < 1e-12 and abs(imp["impact_parameter"] - 0.5) < 1e-12
ok &= np.abs((m[c == 0, None] * v[c == 0]).sum(0)).max() < 1e-9 * m_t  # the target at rest (frame "target")
sys.exit(0 if ok else 1)
PY
then echo "ok   bodies from a snapshot and a .ss file: 300 + 40 particles, their masses, the target at rest"
else fail "bodies from files: $(tail -2 files.log)"; fi

# A file body with a spray sphere far out (a handoff output's kind): the aim, its radius and its first
# touch are those of its body of touching spheres, not of a ball reaching the spray.
"$PY" - <<'PY'
import h5py, numpy as np
g = np.arange(-4, 5) * 2.0 * (1 + 1e-9)
x = np.array([(a, b, c) for a in g for b in g for c in g if a * a + b * b + c * c <= 64.0] + [[400.0, 0, 0]])
with h5py.File("spray.h5", "w") as f:
    f["id"] = np.arange(len(x), dtype=np.uint64); f["mass"] = np.full(len(x), 1e4); f["radius"] = np.ones(len(x))
    f["position"] = x; f["velocity"] = np.zeros_like(x)
PY
sed 's/^file = "target.h5"/file = "spray.h5"/; s/^dir = "files"/dir = "spray"/' files.toml > spray.toml
if "$GRAVEL" run spray.toml --quiet > spray.log 2>&1 &&
  r=$("$PY" -c 'import json; print(json.load(open("spray/impact.json"))["target_radius_m"])') &&
  "$PY" -c "import sys; sys.exit(0 if 8.0 < $r < 10.0 else 1)"; then
  echo "ok   a target with spray 400 m out is aimed by its body: radius $r m (the body's 9 m)"
else fail "spray: $(tail -2 spray.log) radius ${r:-?}"; fi

bad() {  # bad NAME EXPECTED SED-EXPRESSION: the impact config edited by sed must fail with that one line
  sed "$3" impact.toml > "$1.toml"
  expect_error "$1" "$2" "$GRAVEL" check "$1.toml"
}
bad both_angles "contradicts initial.angle" 's/^angle = 40/angle = 40\nimpact_parameter = 0.5/'
bad no_angle "initial.angle is required" '/^angle = 40/d'
bad no_target "initial.target.kind is required" 's/^\[initial.target\]/[initial.other]/'
bad file_for_a_pile "rubble pile is generated" 's/^kind = "hcp"/kind = "hcp"\nfile = "x.h5"/'
bad grazing "initial.angle" 's/^angle = 40/angle = 90/'
sed 's/^kind = "random"/kind = "settled"/; s/^n = 150/n = 50/; s/^dir = .*/dir = "few_out"/' impact.toml > few.toml
expect_error settled_few "initial.impactor.n = 50 is too few spheres to settle" "$GRAVEL" run few.toml --quiet
sed 's/^separation = 1.3/separation = 5/; s/^speed = .*/speed = "0.05 m\/s"/' impact.toml > bound.toml
expect_error bound_check "initial.separation = 5" "$GRAVEL" check bound.toml
sed -i "s/^dir = .*/dir = \"bound_out\"/" bound.toml
expect_error bound "initial.separation = 5" "$GRAVEL" run bound.toml --quiet
[ -e bound_out ] && fail "bound: the refused run left bound_out behind"
finish
