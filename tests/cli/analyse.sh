#!/usr/bin/env bash
# gravel analyse on snapshots built here (h5py). (1) A lattice ball of touching spheres turning rigidly with
# a period of 5 h, and three singles at rest far away: with --join none four aggregates, the ball's share
# of the mass and its period as built, the size list as long; by default the singles, bound and falling
# straight in, are joined (one aggregate, three joins). (2) A ball with a moon on a Kepler orbit (a = 60 m,
# e = 0.3) and five singles leaving: one satellite with that a and e, the singles' mass escaping at the
# speeds at infinity of their two-body orbits; the same JSON on 3 ranks as on 1 (to 1e-12), the same answers from a
# pkdgrav .ss copy; --plot draws the PNGs. (3) Escapers retired to escapers.h5 count in the whole mass.
# Bad options and files are one sentence.
GRAVEL=$1
source "$(dirname "$0")/lib.sh"

"$PY" - <<'PY'
import h5py, numpy as np, struct
r, d = 1.0, 2.0 * (1 + 1e-9)
g = np.arange(-8, 9) * d
x = np.array([(a, b, c) for a in g for b in g for c in g if a * a + b * b + c * c <= 64.0])  # cubic: touching
w = 2 * np.pi / (5 * 3600.0) * np.array([0.0, 0.6, 0.8])
v = np.cross(w, x)
singles = np.array([[100.0, 0, 0], [0, 100.0, 0], [0, 0, 100.0]])
pos = np.vstack([x, singles]); vel = np.vstack([v, np.zeros((3, 3))])
n = len(pos)
with h5py.File("scene.h5", "w") as f:
    f["id"] = np.arange(n, dtype=np.uint64)
    f["mass"] = np.full(n, 1e4)
    f["radius"] = np.full(n, r)
    f["position"] = pos
    f["velocity"] = vel
    f["spin"] = np.vstack([np.tile(w, (len(x), 1)), np.zeros((3, 3))])

# (2) the moon's orbit and the escapers, G = gravel's 6.674e-11
G, m = 6.674e-11, 1e4
ball = lambda R: np.array([(a, b, c) for a in g for b in g for c in g if a * a + b * b + c * c <= R * R])
primary, moon = ball(8.0), ball(4.0)
primary, moon = primary - primary.mean(0), moon - moon.mean(0)
m1, m2 = m * len(primary), m * len(moon)
mu, a, e, nu = G * (m1 + m2), 60.0, 0.3, 2.0
p = a * (1 - e * e); rr = p / (1 + e * np.cos(nu)); k = np.sqrt(mu / p)
rad, along = np.array([np.cos(nu), np.sin(nu), 0]), np.array([-np.sin(nu), np.cos(nu), 0])
rel_x, rel_v = rr * rad, k * e * np.sin(nu) * rad + k * (1 + e * np.cos(nu)) * along
M = m1 + m2
xs = [primary - m2 / M * rel_x, moon + m1 / M * rel_x]
vs = [np.tile(-m2 / M * rel_v, (len(primary), 1)), np.tile(m1 / M * rel_v, (len(moon), 1))]
lr_x, lr_v = -m2 / M * rel_x, -m2 / M * rel_v
esc_x = np.array([[500.0, 0, 0], [0, -600.0, 0], [0, 0, 700.0], [-400.0, 300, 0], [0, 450, -450]])
esc_v = np.array([[0.01, 0.002, 0], [0, -0.02, 0.001], [0, 0.003, 0.015], [-0.012, 0, 0], [0, 0.008, -0.009]])
xs.append(esc_x); vs.append(esc_v)
pos, vel = np.vstack(xs), np.vstack(vs)
n = len(pos)
dx, dv = esc_x - lr_x, esc_v - lr_v
v_inf = np.sqrt((dv ** 2).sum(1) - 2 * G * (m1 + m) / np.sqrt((dx ** 2).sum(1)))
np.savetxt("expected_v_inf.txt", v_inf, fmt="%.17g")
mass, radius, spin = np.full(n, m), np.full(n, r), np.zeros((n, 3))
with h5py.File("moon.h5", "w") as f:
    f["id"] = np.arange(n, dtype=np.uint64)
    f["mass"], f["radius"], f["position"], f["velocity"], f["spin"] = mass, radius, pos, vel, spin
# the same as a pkdgrav .ss (XDR): G = 1 in units of au, M_sun and T = sqrt(au^3 / (G M_sun))
au, msun = 1.495978707e11, 1.98847e30
T = np.sqrt(au ** 3 / (G * msun))
with open("moon.ss", "wb") as f:
    f.write(struct.pack(">dii", 0.0, n, -1))
    for i in range(n):
        f.write(struct.pack(">11dii", mass[i] / msun, radius[i] / au, *(pos[i] / au), *(vel[i] / (au / T)),
                            *(spin[i] * T), 3, i))
PY

"$GRAVEL" analyse scene.h5 --json --join none > analyse.json || fail "gravel analyse --join none failed"
"$GRAVEL" analyse scene.h5 --json > joined.json || fail "gravel analyse failed"
if ! report=$("$PY" - analyse.json joined.json <<'PY'
import json, sys
d, j = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
n_ball = d["n_particles"] - 3
errors = []
if d["n_aggregates"] != 4: errors.append(f"{d['n_aggregates']} aggregates, not 4")
if abs(d["largest_fraction"] - n_ball / d["n_particles"]) > 1e-12: errors.append(f"largest {d['largest_fraction']}")
if abs(d["spin_period_s"] / (5 * 3600.0) - 1) > 1e-9: errors.append(f"period {d['spin_period_s']} s, not 18000")
if len(d["sizes_m"]) != 4 or abs(d["sizes_m"][0] - 2 * n_ball ** (1 / 3)) > 1e-9: errors.append(f"sizes {d['sizes_m']}")
if d["join"] != "none" or j["join"] != "bound": errors.append(f"join {d['join']}, {j['join']}")
if j["n_aggregates"] != 1 or j["n_joined"] != 3 or j["largest_fraction"] != 1.0:
    errors.append(f"joined: {j['n_aggregates']} aggregates, {j['n_joined']} joins, largest {j['largest_fraction']}")
if d["bulk_density_method"] != "convex_hull" or not 0 < d["porosity"] < 1: errors.append(f"porosity {d['porosity']}")
print("; ".join(errors) or f"4 aggregates; largest {d['largest_fraction']:.6f} of the mass ({n_ball} spheres), "
      f"spin period {d['spin_period_s'] / 3600:.9f} h (built 5 h), b/a {d['b_over_a']:.4f}, porosity "
      f"{d['porosity']:.4f}; joined: 1 aggregate after {j['n_joined']} joins")
sys.exit(1 if errors else 0)
PY
); then fail "$report"; else echo "ok   $report"; fi

"$GRAVEL" analyse moon.h5 --json > moon1.json || fail "gravel analyse moon.h5 failed"
"${MPIRUN[@]}" -np 3 "$GRAVEL" analyse moon.h5 --json > moon3.json || fail "gravel analyse on 3 ranks failed"
# The same keys, counts and lists on 3 ranks as on 1; numbers to 1e-12 (the moments' partial sums are
# grouped by rank, so the last bits may differ).
if ! report=$("$PY" - moon1.json moon3.json <<'PY'
import json, math, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
worst, errors = 0.0, []
def same(x, y, where):
    global worst
    if isinstance(x, dict):
        if x.keys() != y.keys(): errors.append(f"{where}: keys differ")
        for k in x: same(x[k], y.get(k), f"{where}.{k}")
    elif isinstance(x, list):
        if not isinstance(y, list) or len(x) != len(y): errors.append(f"{where}: lengths differ"); return
        for i, (u, w) in enumerate(zip(x, y)): same(u, w, f"{where}[{i}]")
    elif isinstance(x, float) and isinstance(y, (int, float)) and not isinstance(y, bool):
        r = abs(x - y) / max(abs(x), abs(y), 1e-300)
        worst = max(worst, r)
        if r > 1e-12: errors.append(f"{where}: {x} vs {y}")
    elif x != y: errors.append(f"{where}: {x!r} vs {y!r}")
same(a, b, "json")
print("; ".join(errors[:5]) or f"the same JSON on 3 ranks as on 1 (numbers within {worst:.1e})")
sys.exit(1 if errors else 0)
PY
); then fail "3 ranks differ from 1: $report"; else echo "ok   $report"; fi
"$GRAVEL" analyse moon.ss --json > moon_ss.json || fail "gravel analyse moon.ss failed"
if ! report=$("$PY" - moon1.json moon_ss.json expected_v_inf.txt <<'PY'
import json, sys
import numpy as np
d, s = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
v_inf = np.sort(np.loadtxt(sys.argv[3]))
errors = []
if d["n_aggregates"] != 7 or d["n_satellites"] != 1 or d["n_joined"] != 0:
    errors.append(f"{d['n_aggregates']} aggregates, {d['n_satellites']} satellites, {d['n_joined']} joins")
else:
    sat = d["satellites"][0]
    if abs(sat["semi_major_axis_m"] / 60 - 1) > 0.01 or abs(sat["eccentricity"] / 0.3 - 1) > 0.01:
        errors.append(f"satellite a {sat['semi_major_axis_m']}, e {sat['eccentricity']}")
if abs(d["escaping_fraction"] - 5 / d["n_particles"]) > 1e-12: errors.append(f"escaping {d['escaping_fraction']}")
speeds = np.sort(d["escaping_speeds_m_s"])
if len(speeds) != 5 or np.max(np.abs(speeds / v_inf - 1)) > 1e-6: errors.append(f"speeds {speeds}, not {v_inf}")
if len(d["escaping_masses_kg"]) != 5: errors.append("escaping masses")
def same(a, b, path="."):
    if isinstance(a, dict): return all(same(a[k], b[k], path + k + ".") for k in a) and a.keys() == b.keys()
    if isinstance(a, list): return len(a) == len(b) and all(same(x, y, path) for x, y in zip(a, b))
    if isinstance(a, float): return abs(a - b) <= 1e-9 * max(abs(a), abs(b), 1e-300)
    return a == b
if not same(d, s): errors.append(".ss answers differ from the .h5's")
sat = d["satellites"][0] if d["satellites"] else {}
print("; ".join(errors) or f"satellite a {sat['semi_major_axis_m'] / 60:.6f} x set, e {sat['eccentricity']:.6f} (0.3); "
      f"escaping {d['escaping_fraction']:.6f}, v_inf within {np.max(np.abs(speeds / v_inf - 1)):.1e} of the orbits'; "
      ".ss agrees with .h5 to 1e-9")
sys.exit(1 if errors else 0)
PY
); then fail "$report"; else echo "ok   $report"; fi

"$GRAVEL" analyse moon.h5 --plot plots > plot.log 2> plot.err || { fail "gravel analyse --plot failed"; cat plot.err >&2; }
for png in analyse_sfd.png analyse_escapers.png; do
  if [ "$(head -c 4 "plots/$png" 2> /dev/null | tail -c 3)" = "PNG" ]; then echo "ok   plots/$png"; else fail "no plots/$png"; fi
done

# (3) Escapers retired by a run: a run folder holding a snapshot at step 100 (the ball and its three
# singles) and escapers.h5 with three spheres retired at steps 40, 100 and 150. The first two left before
# the snapshot was written, so they count in the whole mass; the third is still in it (not counted). Every
# share is then that of the whole mass: with --escapers none the shares are of the snapshot's mass alone.
"$PY" - <<'PY'
import h5py, numpy as np, os, shutil
os.makedirs("run/checkpoints")
with h5py.File("scene.h5") as s, h5py.File("run/snapshot_000000100.h5", "w") as f:
    for k in s: f[k] = s[k][()]
    f.attrs["step"], f.attrs["time"] = np.int64(100), 1000.0
shutil.copy("run/snapshot_000000100.h5", "run/checkpoints/checkpoint_000000100.h5")
with h5py.File("run/escapers.h5", "w") as f:
    f["id"] = np.array([900, 901, 902], dtype=np.uint64)
    f["mass"], f["radius"] = np.full(3, 2e4), np.full(3, 1.5)
    f["position"] = np.array([[3e3, 0, 0], [0, 3e3, 0], [0, 0, 3e3]])
    f["velocity"], f["spin"] = np.full((3, 3), 1.0), np.zeros((3, 3))
    f["escape_time"], f["escape_step"] = np.array([400.0, 1000.0, 1500.0]), np.array([40, 100, 150], dtype=np.int64)
    f.attrs["step"], f.attrs["time"] = np.int64(150), 1500.0
PY
"$GRAVEL" analyse run/snapshot_000000100.h5 --json --join none > retired.json || fail "analyse with escapers.h5 failed"
"$GRAVEL" analyse run/checkpoints/checkpoint_000000100.h5 --json --join none > retired_ckpt.json ||
  fail "analyse of a checkpoint with escapers.h5 failed"
"$GRAVEL" analyse run/snapshot_000000100.h5 --json --join none --escapers none > kept.json ||
  fail "analyse --escapers none failed"
if ! report=$("$PY" - retired.json retired_ckpt.json kept.json <<'PY'
import json, sys
r, c, k = (json.load(open(p)) for p in sys.argv[1:4])
m_snap = k["n_particles"] * 1e4
whole = m_snap + 2 * 2e4  # the two retired at or before step 100
scale = m_snap / whole
errors = []
if r["n_retired"] != 2 or k["n_retired"] != 0: errors.append(f"retired {r['n_retired']} and {k['n_retired']}, not 2 and 0")
if abs(r["retired_fraction"] - 4e4 / whole) > 1e-12: errors.append(f"retired fraction {r['retired_fraction']}")
for key in ("largest_fraction", "body_fraction"):
    if abs(r[key] - k[key] * scale) > 1e-12: errors.append(f"{key} {r[key]}, not {k[key]} x {scale}")
# the second largest body: a retired escaper of 2e4 kg outweighs the snapshot's singles of 1e4 kg
if abs(r["second_fraction"] - max(k["second_fraction"] * scale, 2e4 / whole)) > 1e-12:
    errors.append(f"second_fraction {r['second_fraction']}, not the retired 2e4 kg of {whole}")
if abs(r["escaping_fraction"] - (k["escaping_fraction"] * scale + 4e4 / whole)) > 1e-12:
    errors.append(f"escaping {r['escaping_fraction']}")
if len(r["sizes_m"]) != r["n_aggregates"] + 2 or r["sizes_m"].count(3.0) != 2: errors.append(f"sizes {r['sizes_m']}")
if not r["escapers_file"].endswith("run/escapers.h5") or k["escapers_file"] is not None:
    errors.append(f"escapers_file {r['escapers_file']}, {k['escapers_file']}")
def close(a, b):  # the hull's last bits vary from call to call on lattice faces (CGAL)
    if isinstance(a, list): return len(a) == len(b) and all(close(x, y) for x, y in zip(a, b))
    if isinstance(a, float): return abs(a - b) <= 1e-12 * max(abs(a), abs(b), 1e-300)
    return a == b
if c.keys() != r.keys() or not all(close(r[x], c[x]) for x in r if x != "escapers_file"):
    errors.append("the checkpoint's answers differ from the snapshot's")
print("; ".join(errors) or f"2 of 3 escapers retired by step 100 counted: largest {r['largest_fraction']:.6f} of the "
      f"whole mass ({k['largest_fraction']:.6f} of the snapshot's), retired {r['retired_fraction']:.6f}; "
      "the checkpoint finds ../escapers.h5")
sys.exit(1 if errors else 0)
PY
); then fail "$report"; else echo "ok   $report"; fi
expect_error escapers_missing "--escapers nowhere.h5 does not exist" \
  "$GRAVEL" analyse run/snapshot_000000100.h5 --escapers nowhere.h5
expect_error escapers_ss "--escapers needs a gravel snapshot" "$GRAVEL" analyse moon.ss --escapers run/escapers.h5

echo "not a snapshot" > junk.txt
expect_error gap "--gap must be a number >= 0" "$GRAVEL" analyse scene.h5 --gap -1
expect_error join "--join must be bound or none" "$GRAVEL" analyse scene.h5 --join maybe
expect_error missing "nothing.h5 does not exist" "$GRAVEL" analyse nothing.h5
expect_error junk "junk.txt" "$GRAVEL" analyse junk.txt
# on 3 ranks the same sentence, once (mpirun adds its own lines after it)
if "${MPIRUN[@]}" -np 3 "$GRAVEL" analyse junk.txt > junk3.out 2> junk3.err; then fail "junk.txt on 3 ranks: exit 0"
elif [ "$(grep -c "junk.txt" junk3.err)" -ne 1 ]; then fail "junk.txt on 3 ranks: not one error line"; cat junk3.err >&2
else echo "ok   junk.txt on 3 ranks: one error line"; fi
finish
