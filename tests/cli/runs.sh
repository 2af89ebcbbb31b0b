#!/usr/bin/env bash
# runs.sh - the trajectory commands: simulate, poincare, phase, psp.
#
# Grid convention (documented in `humpdyn simulate --help`): simulate samples every
# T / samples-per-period from t = 0 to the end inclusive, (transient + record) * spp + 1
# rows; phase samples the recorded window inclusive, record * spp + 1 rows (spp 200 by
# default); poincare and psp give one row per recorded period.
source "$(dirname "$0")/lib.bash"

d=$TMPROOT
rows() { echo $(($(wc -l <"$1") - 1)); }
T=0.072 # the excitation period at the defaults, s

echo "# simulate"
rc=0
# transient 4: the record starts past the initial bounce from the static deflection, in
# which the tire would pull (z > 0) and a warning would go to stderr (checked below)
"$HUMPDYN" simulate --transient 4 --record 2 --out "$d/sim.csv" --json "$d/sim.json" \
  >"$d/stdout" 2>"$d/err" || rc=$?
check "simulate exits 0" test "$rc" -eq 0
check "simulate: nothing on stderr (no TTY: no progress bar)" test ! -s "$d/err"
check "simulate: header" test "$(head -n 1 "$d/sim.csv")" = "t,x_s,v_s,x_u,v_u,x_r,a_s"
check "simulate --transient 4 --record 2: (4+2)*50+1 = 301 rows, got $(rows "$d/sim.csv")" \
  test "$(rows "$d/sim.csv")" -eq 301
check "simulate: no nan/inf" no_nan "$d/sim.csv"
check "simulate: 7 fields on every row" awk -F, 'NF != 7 { exit 1 }' "$d/sim.csv"
check "simulate: first row at t = 0, the initial state [-delta_s, 0, -delta_u, 0]" \
  awk -F, 'NR == 2 { exit !($1 == 0 && $2 + 0.0800438 < 1e-6 && $2 + 0.0800438 > -1e-6 && $3 == 0 && $5 == 0) }' "$d/sim.csv"
check "simulate: last row at t = 6 T" \
  awk -F, -v T=$T 'END { d = $1 - 6 * T; exit !(d < 1e-12 && d > -1e-12) }' "$d/sim.csv"
check "simulate: times increase by T/50" \
  awk -F, -v h=0.00144 'NR > 2 { d = $1 - p - h; if (d > 1e-12 || d < -1e-12) exit 1 } NR > 1 { p = $1 }' "$d/sim.csv"
check "simulate: x_r is 0 or H" awk -F, 'NR > 1 && $6 != 0 && $6 != 0.0050000000000000001 { exit 1 }' "$d/sim.csv"
check "simulate: --json valid" json_ok "$d/sim.json"
check "simulate: --json status ok" grep -qF '"status": "ok"' "$d/sim.json"
check "simulate: --json solver stats" grep -qF '"rhs_evaluations"' "$d/sim.json"
check "simulate: --json rows 301" grep -qF '"rows": 301' "$d/sim.json"
check "simulate: --json the record inside the physical range (valid true, no reason, fraction 0)" \
  /usr/bin/python3 -c 'import json, sys; r = json.load(open(sys.argv[1]))["results"]
assert r["valid"] is True and r["valid_reason"] is None and r["outside_fraction"] == 0.0, r
assert r["outside_from_s"] is None, r' "$d/sim.json"
# transient 2: the record holds the initial bounce: one warning line naming tire_tension
rc=0
"$HUMPDYN" simulate --transient 2 --record 2 --out "$d/sim2.csv" 2>"$d/err2" || rc=$?
check "simulate --transient 2 --record 2: exit 0, one stderr line, the tire_tension warning" \
  bash -c "[ $rc -eq 0 ] && [ \$(wc -l <'$d/err2') -eq 1 ] && grep -q \"^humpdyn: warning: the motion left the model's physical range (tire_tension) for \" '$d/err2'"
"$HUMPDYN" simulate --transient 1 --record 1 --samples-per-period 10 >"$d/sim10.csv"
check "simulate to stdout, --samples-per-period 10: 21 rows" test "$(rows "$d/sim10.csv")" -eq 21
for m in rk4 dopri5 dop853; do
  rc=0
  "$HUMPDYN" simulate --method $m --transient 1 --record 1 --out "$d/m.csv" || rc=$?
  check "simulate --method $m" test "$rc" -eq 0 -a "$(rows "$d/m.csv")" -eq 101
done
"$HUMPDYN" simulate --method rk4 --steps-per-period 400 --transient 1 --record 1 --xr-rate ignore \
  --out "$d/m.csv"
check "simulate rk4 --steps-per-period --xr-rate ignore, no nan" no_nan "$d/m.csv"

echo "# poincare"
"$HUMPDYN" poincare --transient 20 --record 7 --phase 0.25 --out "$d/p.csv"
check "poincare: header" test "$(head -n 1 "$d/p.csv")" = "k,t,x_s,v_s,x_u,v_u"
check "poincare: one row per recorded period" test "$(rows "$d/p.csv")" -eq 7
check "poincare: k = 0..6" awk -F, 'NR > 1 && $1 != NR - 2 { exit 1 }' "$d/p.csv"
check "poincare: t_k = (20 + k + 0.25) T" \
  awk -F, -v T=$T 'NR > 1 { d = $2 - (20 + $1 + 0.25) * T; if (d > 1e-9 || d < -1e-9) exit 1 }' "$d/p.csv"
check "poincare: no nan" no_nan "$d/p.csv"

echo "# phase"
"$HUMPDYN" phase --transient 10 --record 2 --out "$d/ph.csv"
check "phase: header" test "$(head -n 1 "$d/ph.csv")" = "t,x_s,v_s,x_u,v_u"
check "phase: record*200+1 = 401 rows" test "$(rows "$d/ph.csv")" -eq 401
check "phase: starts at the record, t = 10 T" \
  awk -F, -v T=$T 'NR == 2 { d = $1 - 10 * T; exit !(d < 1e-12 && d > -1e-12) }' "$d/ph.csv"
"$HUMPDYN" phase --transient 10 --record 2 --samples-per-period 20 --out "$d/ph.csv"
check "phase --samples-per-period 20: 41 rows" test "$(rows "$d/ph.csv")" -eq 41

echo "# psp"
"$HUMPDYN" psp --transient 30 --record 6 --out "$d/psp.csv" --json "$d/psp.json"
check "psp: header" test "$(head -n 1 "$d/psp.csv")" = "k,psp"
check "psp: one row per recorded period" test "$(rows "$d/psp.csv")" -eq 6
check "psp: values positive and below 0.1 m" awk -F, 'NR > 1 && !($2 > 0 && $2 < 0.1) { exit 1 }' "$d/psp.csv"
check "psp: --json psp_mean_m" grep -qF '"psp_mean_m"' "$d/psp.json"
# PSP_k from the dense solution bounds the peak-to-peak of a fine grid over the same period.
"$HUMPDYN" phase --transient 30 --record 1 --samples-per-period 2000 --out "$d/fine.csv"
grid_pp=$(awk -F, 'NR > 1 && NR < 2002 { if (n == 0 || $2 < lo) lo = $2; if (n == 0 || $2 > hi) hi = $2; n++ }
  END { printf "%.17g", hi - lo }' "$d/fine.csv")
psp0=$(awk -F, 'NR == 2 { print $2 }' "$d/psp.csv")
check "psp_0 ($psp0) >= grid peak-to-peak ($grid_pp) and close to it" \
  awk -v a="$psp0" -v b="$grid_pp" 'BEGIN { exit !(a >= b * (1 - 1e-9) && a <= b * 1.001) }'

echo "# --plot"
for c in simulate poincare phase psp; do
  for ext in png svg pdf; do
    rc=0
    "$HUMPDYN" $c --transient 3 --record 3 --out "$d/f.csv" --plot "$d/$c.$ext" 2>"$d/err" || rc=$?
    check "$c --plot .$ext" test "$rc" -eq 0 -a -s "$d/$c.$ext"
  done
done
check "png is a PNG" bash -c "head -c 8 '$d/simulate.png' | grep -q PNG"
check "pdf is a PDF" bash -c "head -c 5 '$d/psp.pdf' | grep -q '%PDF'"
check "no temporary left" bash -c "! ls '$d' | grep -q '\.tmp\.'"

echo "# --threads is accepted (single runs are single-threaded)"
"$HUMPDYN" psp --transient 5 --record 3 --threads 1 >"$d/t1.csv"
"$HUMPDYN" psp --transient 5 --record 3 --threads 8 >"$d/t8.csv"
check "--threads 1 and 8 give identical output" cmp -s "$d/t1.csv" "$d/t8.csv"

echo "# CSV doubles round-trip (%.17g)"
check "17 significant digits" grep -qE '^[0-9.e-]+,-?0\.[0-9]{15,}' "$d/sim.csv"

finish
