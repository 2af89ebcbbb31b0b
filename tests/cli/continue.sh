#!/usr/bin/env bash
# continue.sh - `humpdyn continue`: a branch of periodic orbits and its events
# (docs/physics.md §9.2, docs/cli.md §7.8b).
#
# Checked against other outputs, not the program's verdict:
#  * points of the paper's branch against `floquet` run on its own at the same speed;
#  * the period-doubling row: mu1 = -1 there, stable changes across it, and `floquet` just
#    below and above it says unstable and stable; a supercritical one (86 mm) against
#    brute-force `classify` either side;
#  * the columns, the ends at --from and --to, the JSON counts;
# then the refusals.
source "$(dirname "$0")/lib.bash"

PY=/usr/bin/python3
d=$TMPROOT
kv() { awk -F, -v k="$2" '$1 == k { print $2 }' "$1"; }
PD=(--height 80 --set vehicle.symmetric_damper=true --set vehicle.tire_liftoff=true)

"$HUMPDYN" continue --param speed --from 40 --to 70 --out "$d/b.csv" --json "$d/b.json"
check "the header" test "$(head -1 "$d/b.csv")" = \
  "value,period,stable,mu1_abs,mu1_arg,lambda1,x_s,v_s,x_u,v_u,event,valid,valid_reason,outside_fraction"
check "the branch runs from --from to --to" "$PY" - "$d/b.csv" <<'PYEOF'
import csv, sys
r = list(csv.DictReader(open(sys.argv[1])))
v = [float(x['value']) for x in r]
sys.exit(0 if v[0] == 40 and v[-1] == 70 and v == sorted(v) and len(r) > 20 else 1)
PYEOF
# three points of the branch against floquet alone
"$PY" - "$d/b.csv" > "$d/picks" <<'PYEOF'
import csv, sys
r = list(csv.DictReader(open(sys.argv[1])))
for x in (r[5], r[len(r) // 2], r[-6]):
    print(x['value'], x['x_s'], x['v_u'], x['mu1_abs'])
PYEOF
while read -r v xs vu mu; do
  "$HUMPDYN" floquet --speed "$v" --out "$d/f.csv"
  check "the branch at $v km/h is floquet's orbit there" "$PY" -c "
import sys
ok = abs($xs - $(kv "$d/f.csv" x_s)) <= 1e-11 and abs($vu - $(kv "$d/f.csv" v_u)) <= 1e-9
ok = ok and abs($mu - $(kv "$d/f.csv" mu1_abs)) <= 1e-8
sys.exit(0 if ok else 1)"
done < "$d/picks"
check "JSON: points and no events on the paper's branch" \
  "$PY" -c "
import json, sys
j = json.load(open('$d/b.json'))['results']
sys.exit(0 if j['events'] == 0 and j['complete'] is True and j['points'] > 20 else 1)"

"$HUMPDYN" continue --from 15 --to 18 "${PD[@]}" --out "$d/pd.csv"
pd=$(awk -F, '$11 == "pd" { print $1 }' "$d/pd.csv")
check "one period doubling between 15 and 18 km/h (at $pd)" test -n "$pd"
check "mu1 = -1 at the pd row, stable false before and true after" "$PY" - "$d/pd.csv" <<'PYEOF'
import csv, math, sys
r = list(csv.DictReader(open(sys.argv[1])))
i = [k for k, x in enumerate(r) if x['event'] == 'pd'][0]
ok = abs(float(r[i]['mu1_abs']) - 1) < 1e-5 and abs(float(r[i]['mu1_arg']) - math.pi) < 1e-12
ok = ok and r[i - 1]['stable'] == 'false' and r[i + 1]['stable'] == 'true'
sys.exit(0 if ok else 1)
PYEOF
lo=$("$PY" -c "print($pd - 0.01)")
hi=$("$PY" -c "print($pd + 0.01)")
"$HUMPDYN" floquet --speed "$lo" "${PD[@]}" --out "$d/lo.csv"
"$HUMPDYN" floquet --speed "$hi" "${PD[@]}" --out "$d/hi.csv"
check "floquet alone: unstable 0.01 km/h below the pd, stable above" \
  test "$(kv "$d/lo.csv" stable),$(kv "$d/hi.csv" stable)" = "false,true"

"$HUMPDYN" continue --from 15 --to 18 "${PD[@]}" --plot "$d/pd.png" --out "$d/pd2.csv"
check "--plot writes the branch's figure" test -s "$d/pd.png"
check "--plot leaves the rows as they are" cmp -s "$d/pd.csv" "$d/pd2.csv"

"$HUMPDYN" continue --from 15 --to 18 "${PD[@]}" --switch-pd --out "$d/sw.csv" --json "$d/sw.json"
check "--switch-pd follows the period-2 branch born at the pd, to its fold" "$PY" - "$d/sw.csv" <<'PYEOF'
import csv, sys
r = list(csv.DictReader(open(sys.argv[1])))
p1 = [x for x in r if x['period'] == '1']
p2 = [x for x in r if x['period'] == '2']
folds = [float(x['value']) for x in p2 if x['event'] == 'fold']
ok = len(p2) > 5 and len(folds) == 1 and float(p1[-1]['value']) == 18
ok = ok and any(x['stable'] == 'true' for x in p2) and any(x['stable'] == 'false' for x in p2)
print('period-2 fold at', folds)
sys.exit(0 if ok else 1)
PYEOF
check "... and counts the switch in its JSON" grep -q '"branch_switches": *1' "$d/sw.json"
check "... and its cascade: the one doubling, at the pd row's speed, no ratio" \
  "$PY" - "$d/sw.json" "$pd" <<'PYEOF'
import json, sys
j = json.load(open(sys.argv[1]))['results']
c = j['cascade']
ok = len(c) == 1 and c[0]['period'] == 1 and abs(c[0]['value'] - float(sys.argv[2])) < 1e-9
sys.exit(0 if ok and c[0]['delta'] is None and j['located_to'] > 0 else 1)
PYEOF
"$HUMPDYN" continue --from 15 --to 18 "${PD[@]}" --switch-pd --out "$d/sw2.csv" \
  --plot "$d/sw.png" --diagram 31
check "--diagram draws a sweep's samples behind the branch" test -s "$d/sw.png"
check "--diagram and --plot leave the rows as they are" cmp -s "$d/sw.csv" "$d/sw2.csv"
expect_error_msg 2 "--diagram without --plot" "no --plot given" continue --diagram 31
expect_error_msg 2 "--diagram 0.5" "--diagram" continue --diagram 0.5 --plot "$d/x.png"

# a supercritical doubling (86 mm): the period-1 branch's pd against brute-force classify
# from the paper's initial condition 0.03 km/h either side (a long transient: near the
# doubling the approach is slow)
P86=(--height 86 --set vehicle.symmetric_damper=true --set vehicle.tire_liftoff=true)
"$HUMPDYN" continue --from 17 --to 18.5 "${P86[@]}" --out "$d/p86.csv"
pd86=$(awk -F, '$11 == "pd" { print $1 }' "$d/p86.csv")
"$HUMPDYN" classify --speed "$("$PY" -c "print($pd86 - 0.03)")" "${P86[@]}" --transient 5000 \
  --out "$d/c1.csv"
"$HUMPDYN" classify --speed "$("$PY" -c "print($pd86 + 0.03)")" "${P86[@]}" --transient 5000 \
  --out "$d/c2.csv"
check "86 mm: pd at $pd86 km/h; classify says period 2 below and period 1 above" test \
  "$(kv "$d/c1.csv" motion)/$(kv "$d/c1.csv" period),$(kv "$d/c2.csv" motion)/$(kv "$d/c2.csv" period)" \
  = "periodic/2,periodic/1"

# --locus: the locus of that period doubling in speed x height; a point of it far from the
# base height against the one-parameter continuation run at that height alone
"$HUMPDYN" continue --from 15 --to 18 "${PD[@]}" --locus pd --param2 height --from2 70 --to2 90 \
  --out "$d/lo.csv" --json "$d/lo.json" --plot "$d/lo.png"
check "--locus: the header has value2" test "$(head -1 "$d/lo.csv" | cut -d, -f1-3)" = \
  "value,value2,period"
check "--locus: the figure" test -s "$d/lo.png"
check "--locus: JSON names the locus" grep -q '"locus": *"pd"' "$d/lo.json"
read -r lv lh < <("$PY" - "$d/lo.csv" <<'PYEOF'
import csv, sys
r = list(csv.DictReader(open(sys.argv[1])))
x = min(r, key=lambda x: abs(float(x['value2']) - 74))
print(x['value'], x['value2'])
PYEOF
)
"$HUMPDYN" continue --from 15 --to 18 --height "$lh" --set vehicle.symmetric_damper=true \
  --set vehicle.tire_liftoff=true --out "$d/at.csv"
one=$(awk -F, '$11 == "pd" { print $1 }' "$d/at.csv")
check "--locus at $lh mm: $lv km/h, the one-parameter pd there $one (within 2e-5)" \
  "$PY" -c "import sys; sys.exit(0 if abs($lv - $one) <= 2e-5 else 1)"
expect_error_msg 1 "--locus on a branch without a pd" "no pd on the period-1 branch" \
  continue --locus pd --param2 height --from2 3 --to2 15
expect_error_msg 2 "--locus with the base outside --from2..--to2" "outside --from2" \
  continue --locus pd --param2 height --from2 10 --to2 20
expect_error_msg 2 "--locus in one parameter twice" "differ from the first" \
  continue --locus pd --param2 speed --from2 40 --to2 70
expect_error_msg 2 "--locus with --switch-pd" "exclude each other" \
  continue --locus pd --switch-pd --param2 height --from2 3 --to2 15
expect_error_msg 2 "--locus of an unknown event" "--locus" continue --locus ns
expect_error_msg 2 "--points2 is not an option of continue" "--points2" continue --points2 3

expect_error_msg 2 "a parameter that cannot be continued (k1 < 0 at --from)" \
  "the model at --from -5 is invalid: vehicle.k1 = -5" continue --param k1 --from -5 --to 100
expect_error_msg 2 "an unknown parameter" "--param bogus" continue --param bogus
rc=0
"$HUMPDYN" continue --param k1 --from 12394 --to -5000 --out "$d/k1.csv" 2>"$d/k1.err" || rc=$?
check "a branch that runs out of the model's range: exit 0, rows kept ($(wc -l <"$d/k1.csv") lines)" \
  test "$rc" -eq 0 -a "$(wc -l <"$d/k1.csv")" -gt 5
check "... and its warning names the key and its range" \
  grep -q "warning: continue: the branch could not be continued past k1 = .*vehicle.k1 = .*> 0" \
  "$d/k1.err"
expect_error_msg 2 "--from equal to --to" "need two different ends" continue --from 50 --to 50
expect_error_msg 2 "--points 1" "at least 2 points" continue --points 1
expect_error_msg 2 "--period 0" "period 0" continue --period 0
expect_error_msg 1 "no orbit at --from" "no period-1 orbit at --from 40" \
  continue --transient 0 --set stability.newton_tol=1e-15

finish
