#!/usr/bin/env bash
# floquet.sh - `humpdyn floquet`: the period-N orbit and its multipliers
# (docs/physics.md §9.1, docs/cli.md §7.8a).
#
# The checks compare with what this script computes from other outputs, not with the
# program's own verdict:
#  * lambda1 against the `lyapunov` command on the same point (a different computation:
#    2000 renormalised periods from the paper's initial condition), within its stated
#    uncertainty;
#  * lambda1 = ln(mu1_abs) / (N T) and stable = (every |mu| < 1), from the rows;
#  * the period-2 multipliers against the squares of the period-1 ones;
# then the refusals and a Newton that cannot converge (exit 1, nothing written).
source "$(dirname "$0")/lib.bash"

PY=/usr/bin/python3
d=$TMPROOT
kv() { awk -F, -v k="$2" '$1 == k { print $2 }' "$1"; }

"$HUMPDYN" floquet --speed 58.6 --out "$d/f1.csv" --json "$d/f1.json"
"$HUMPDYN" floquet --speed 58.6 --period 2 --out "$d/f2.csv"
"$HUMPDYN" lyapunov --speed 58.6 --record 2000 --out "$d/ly.csv"
check "floquet writes its rows" test "$(kv "$d/f1.csv" period)" = 1
check "lambda1 agrees with the lyapunov command within its uncertainty" \
  "$PY" -c "
import sys
f, l, u = float('$(kv "$d/f1.csv" lambda1)'), float('$(kv "$d/ly.csv" lyapunov_per_s)'), float('$(kv "$d/ly.csv" uncertainty_per_s)')
print(f'floquet {f:.6f}, lyapunov {l:.6f} +- {u:.6f} 1/s')
sys.exit(0 if abs(f - l) <= max(u, 1e-3) else 1)"
check "lambda1 = ln|mu1| / (N T) and stable = all |mu| < 1" "$PY" - "$d/f1.csv" <<'PYEOF'
import csv, math, sys
r = {row['key']: row['value'] for row in csv.DictReader(open(sys.argv[1]))}
mus = [float(r[f'mu{i}_abs']) for i in range(1, 5)]
lam = math.log(mus[0]) / (int(r['period']) * float(r['T_s']))
ok = abs(lam - float(r['lambda1'])) <= 1e-12 * abs(lam) and mus == sorted(mus, reverse=True)
ok = ok and (r['stable'] == 'true') == (max(mus) < 1)
sys.exit(0 if ok else 1)
PYEOF
check "the period-2 multipliers are the squares of the period-1 ones" "$PY" - "$d/f1.csv" "$d/f2.csv" <<'PYEOF'
import csv, sys
a = {row['key']: row['value'] for row in csv.DictReader(open(sys.argv[1]))}
b = {row['key']: row['value'] for row in csv.DictReader(open(sys.argv[2]))}
ok = all(abs(float(a[f'mu{i}_abs']) ** 2 - float(b[f'mu{i}_abs'])) <= 1e-7 for i in range(1, 5))
sys.exit(0 if ok and b['period'] == '2' else 1)
PYEOF
check "the JSON says stable as a boolean" grep -q '"stable": *true' "$d/f1.json"

"$HUMPDYN" floquet --speed 58.6 --plot "$d/f.png" --out "$d/fp.csv"
check "--plot draws the multipliers" test -s "$d/f.png"
check "--plot leaves the rows as they are" cmp -s "$d/f1.csv" "$d/fp.csv"

expect_error_msg 2 "--period 0" "period 0: must be in \[1, 64\]" floquet --period 0
expect_error_msg 2 "--period 65" "period 65: must be in \[1, 64\]" floquet --period 65
expect_error_msg 2 "--period text" "period" floquet --period two
expect_error_msg 2 "newton_tol 0" "newton_tol" floquet --set stability.newton_tol=0
expect_error_msg 1 "Newton that cannot converge, with its residual" \
  "did not converge in 1 iterations: residual [0-9.e+-]+ \(tolerance 1e-14\)" \
  floquet --transient 0 --set stability.newton_max_iter=1 --set stability.newton_tol=1e-14
expect_error_msg 1 "a blow-up" "diverged" floquet --speed 50 --height 30

finish
