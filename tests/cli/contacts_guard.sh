#!/usr/bin/env bash
# The SSDEM guard rails from the command line (PHYSICS.md §2.7, §2.8): a run.dt above the contact duration /
# steps_per_contact is refused before anything is written, with the largest allowed dt in its one sentence
# (checked against the damped contact time of §2.8 computed here); run.dt = "auto" runs with exactly that
# step; and a sphere fired at 1 km/s with the step of 1 m/s stops the run with a message naming the pair.
GRAVEL=$1
source "$(dirname "$0")/lib.sh"

# The pile: equal spheres of radius 5 cm and density 2000 kg/m^3, no gravity.
radius=0.05 density=2000 k_n=2e5 eps_n=0.4 steps=40
default_initial="kind = \"sphere_cloud\"
n = 64
radius = \"$radius m\"
density = \"$density kg/m^3\"
packing_fraction = 0.3
velocity_dispersion = \"0.1 m/s\""
default_contacts="k_n = \"$k_n N/m\"
eps_n = $eps_n
steps_per_contact = $steps"
write_config() {  # write_config FILE NAME DT [CONTACT_KEYS] [INITIAL]
  cat > "$1" <<TOML
[run]
name = "$2"
n_steps = ${N_STEPS:-20}
dt = $3

[initial]
${5:-$default_initial}

[gravity]
solver = "none"

[contacts]
model = "ssdem"

[contacts.ssdem]
${4:-$default_contacts}

[diagnostics]
every = 5

[output]
dir = "${OUT:-out}"
TOML
}

# PHYSICS.md §2.8 for the lightest pair (mu = m / 2, m = 4/3 pi R^3 rho), no friction (no tangential spring):
# C_n = -2 ln(eps) sqrt(k mu / (pi^2 + ln^2 eps)), t_c = pi / sqrt(k / mu - (C_n / 2 mu)^2), dt <= t_c / steps.
max_dt=$($PY -c "
import math
m = 4.0 / 3.0 * math.pi * $radius**3 * $density
mu, k, l = m / 2, $k_n, math.log($eps_n)
c = -2 * l * math.sqrt(k * mu / (math.pi**2 + l * l))
print(repr(math.pi / math.sqrt(k / mu - (c / (2 * mu))**2) / $steps))")
too_large=$($PY -c "print(repr(1.5 * $max_dt))")

# 1. dt too large: refused, one sentence naming the allowed dt, nothing written.
write_config big.toml guard "\"$too_large s\""
expect_error dt-too-large "is too large for the contacts" "$GRAVEL" run big.toml
if [ -s dt-too-large.err ]; then
  $PY - dt-too-large.err "$max_dt" <<'PY' || fail "dt-too-large: the allowed dt in the message is not t_c / steps_per_contact"
import re, sys
text = open(sys.argv[1]).read().strip()
expected = float(sys.argv[2])
m = re.search(r"allows at most dt = ([0-9.eE+-]+) (yr|d|h|min|s|ms|us)\b", text)
assert m, "no 'allows at most dt = <time>' in: " + text
scale = {"yr": 365.25 * 86400, "d": 86400, "h": 3600, "min": 60, "s": 1, "ms": 1e-3, "us": 1e-6}[m.group(2)]
stated = float(m.group(1)) * scale
assert abs(stated / expected - 1) < 1e-3, (stated, expected)   # printed to 4 significant digits
assert text.endswith("."), "not a sentence: " + text
print("ok   dt-too-large: the message allows %.6g s; t_c / steps_per_contact = %.6g s" % (stated, expected))
PY
fi
if [ -e out ] && [ -n "$(ls -A out)" ]; then fail "the refused run left files in out/: $(ls -R out)"; fi

# 2. The same config with dt = "auto" runs, with dt = t_c / steps_per_contact.
write_config auto.toml guard '"auto"'
if "$GRAVEL" run auto.toml > auto.log 2> auto.err; then
  $PY - out/diagnostics.csv "$max_dt" <<'PY' || fail "auto: the step is not t_c / steps_per_contact"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
expected = float(sys.argv[2])
assert rows and int(rows[-1]["step"]) == 20, rows[-1:]
for r in rows:
    assert abs(float(r["dt_s"]) / expected - 1) < 1e-12, (r["dt_s"], expected)
print("ok   auto: ran 20 steps with dt = %.6g s = t_c / steps_per_contact (%.6g s); energy error %s" %
      (float(rows[-1]["dt_s"]), expected, rows[-1]["energy_error"]))
PY
else
  fail "auto: dt = \"auto\" did not run:"; cat auto.err >&2
fi

# 3. A sphere at 1 km/s with the step of 1 m/s: the outermost sphere of a cloud, moved 2 R further out and
# fired back at the centre. k_n (and so dt) derived from max_speed = 1 m/s: the projectile moves ~0.7 R a step.
"$GRAVEL" ic sphere_cloud n=100 radius="$radius m" density="$density kg/m^3" packing_fraction=0.5 -o pile.h5 > /dev/null
projectile=$($PY - pile.h5 "$radius" <<'PY'
import sys, h5py, numpy as np
with h5py.File(sys.argv[1], "r+") as f:
    x = f["position"][()]
    k = int(np.argmax(np.linalg.norm(x, axis=1)))
    u = x[k] / np.linalg.norm(x[k])
    x[k] = u * (np.linalg.norm(x[k]) + 2 * float(sys.argv[2]))
    v = f["velocity"][()]
    v[:] = 0.0
    v[k] = -1000.0 * u
    f["position"][...] = x
    f["velocity"][...] = v
    print(int(f["id"][k]))
PY
)
OUT=shot N_STEPS=200 write_config shot.toml shot '"auto"' 'max_speed = "1 m/s"
eps_n = 0.5' 'kind = "snapshot"
file = "pile.h5"'
expect_error projectile-guard "particle $projectile" "$GRAVEL" run shot.toml
if [ ! -s shot/log.txt ]; then fail "projectile-guard: the run did not start (no shot/log.txt)"; fi
if [ -s projectile-guard.err ] && ! grep -qE "particle [0-9]+ and particle [0-9]+ approach each other" projectile-guard.err; then
  fail "projectile-guard: the message does not name a pair that approaches: $(cat projectile-guard.err)"
fi

finish
