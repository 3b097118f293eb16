#!/usr/bin/env bash
# configs/suites/rubble_piles.toml whole (label long, about 9 minutes on 2 cores): six runs done, a summary
# row each, the two plots, and the physics a reader of the table expects: at each angle the largest
# remnant shrinks as the speed grows, and at each speed the oblique impact loses less than the near
# head-on one; Q*_RD fitted and printed.
GRAVEL=$1
source "$(dirname "$0")/lib.sh"
root=$(cd "$(dirname "$0")/../.." && pwd)
mkdir suites && cp "$root"/configs/suites/rubble_pil*.toml suites/
sed -i 's|^dir = .*|dir = "runs"|' suites/rubble_piles.toml
"$GRAVEL" suite suites/rubble_piles.toml > suite.log 2>&1 || { cat suite.log >&2; fail "the suite failed"; finish; }
"$GRAVEL" suite suites/rubble_piles.toml --summary > summary.log 2>&1 || { cat summary.log >&2; fail "--summary failed"; }
for png in summary_qstar.png summary_sfd.png; do [ -s "runs/$png" ] || fail "no runs/$png"; done
if ! report=$("$PY" - runs/summary.csv <<'PY'
import csv, sys
rows = {(r["initial.speed"], int(r["initial.angle"])): float(r["largest_fraction"]) for r in csv.DictReader(open(sys.argv[1]))}
errors = [] if len(rows) == 6 else [f"{len(rows)} rows"]
for angle in (15, 45):
    f = [rows[(v, angle)] for v in ("3 m/s", "5 m/s", "8 m/s")]
    if not f[0] > f[1] > f[2]: errors.append(f"{angle} degrees: M_lr/M_tot {f} does not fall with speed")
for v in ("5 m/s", "8 m/s"):
    if not rows[(v, 45)] > rows[(v, 15)]: errors.append(f"{v}: 45 degrees not gentler than 15")
print("; ".join(errors) or "M_lr/M_tot " + ", ".join(f"{k[0]} {k[1]} deg {x:.3f}" for k, x in sorted(rows.items())))
sys.exit(1 if errors else 0)
PY
); then fail "$report"; else echo "ok   $report"; fi
grep -q "Q\*_RD = " summary.log && echo "ok   $(grep 'Q\*_RD' summary.log)" || fail "no Q*_RD in: $(cat summary.log)"
finish
