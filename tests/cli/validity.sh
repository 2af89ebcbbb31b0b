#!/usr/bin/env bash
# validity.sh - outside the model's physical range versus diverged (docs/physics.md §8).
#
# Every expected value here is computed by this script from the run's own time series
# (the phase CSV of the record, 4000 samples per period), not taken from the program's
# verdict:
#  * the fraction of the recorded window in which the tire pulls in tension,
#    z = x_u - x_r - delta_u > 0 (delta_u from `info`), against outside_fraction;
#  * whether the damper velocity w = v_s - v_u left the dissipative range w > -c1/c2
#    anywhere in the record, against the reason damper_not_dissipative;
#  * the fraction with |x_s - x_u| > travel_max, against outside_fraction with
#    --set vehicle.travel_max.
# Then: a bounded motion that leaves the damper's range is a verdict, not "diverged"
# (the issue's case, 50 mm at 79 km/h); --stop-outside stops there (motion outside, or
# exit 1 for a trajectory command, nothing written); a genuine blow-up (30 mm at 40 km/h)
# is diverged; bad values of the new key are refused.
source "$(dirname "$0")/lib.bash"

PY=/usr/bin/python3
d=$TMPROOT
kv() { awk -F, -v k="$2" '$1 == k { print $2 }' "$1"; }

"$HUMPDYN" info --out "$d/info.csv"
du=$(kv "$d/info.csv" delta_u_m)

# frac CSV V_KMH H_MM WHAT [LIMIT]: from the `phase` samples of the record (t, x_s, v_s,
# x_u, v_u; the last row closes the window and is left out) the fraction of samples where
# WHAT holds: "tension" z = x_u - x_r - delta_u > 0, with the road x_r = H on the first
# half of each period (the paper's rows: S = S0, a hump from t = k T on), "damper"
# w = v_s - v_u <= -c1/c2 (the paper's c1, c2), "travel" |x_s - x_u| > LIMIT; then the
# first such time, or "none".
frac() {
  "$PY" - "$@" "$du" <<'EOF'
import csv, math, sys
path, v, h, what = sys.argv[1], float(sys.argv[2]) / 3.6, float(sys.argv[3]) / 1e3, sys.argv[4]
lim = float(sys.argv[5]) if what == 'travel' else 0.0
du = float(sys.argv[-1])
T = 1.0 / v  # road period L = S + S0 = 1 m
rows = list(csv.DictReader(open(path)))[:-1]
def out(r):
    t, xs, vs, xu, vu = (float(r[k]) for k in ('t', 'x_s', 'v_s', 'x_u', 'v_u'))
    ph = t / T - math.floor(t / T)
    xr = h if ph < 0.5 else 0.0
    if what == 'tension': return xu - xr - du > 0
    if what == 'damper': return vs - vu <= -1385.4 / 524.28
    return abs(xs - xu) > lim
hits = [float(r['t']) for r in rows if out(r)]
print('%.6f %s' % (len(hits) / len(rows), ('%.9g' % hits[0]) if hits else 'none'))
EOF
}
jget() { "$PY" -c "import json,sys; v=json.load(open(sys.argv[1]))['results'][sys.argv[2]]; print('null' if v is None else v)" "$1" "$2"; }
near() { awk -v a="$1" -v b="$2" -v e="$3" 'BEGIN { exit !((a - b) <= e && (b - a) <= e) }'; }

echo "# tire tension: 15 mm at 70 km/h, the fraction from the samples"
PH=(phase --transient 500 --record 20 --samples-per-period 4000)
"$HUMPDYN" "${PH[@]}" --speed 70 --height 15 --out "$d/s.csv" --json "$d/s.json" 2>"$d/s.err"
read -r f t1 <<<"$(frac "$d/s.csv" 70 15 tension)"
check "phase warns once that the record left the physical range" \
  test "$(grep -c "^humpdyn: warning: the motion left the model's physical range (tire_tension)" "$d/s.err")" -eq 1
check "valid false, valid_reason tire_tension" \
  test "$(jget "$d/s.json" valid)" = False -a "$(jget "$d/s.json" valid_reason)" = tire_tension
# The solver's fraction weighs each of the five points it checks per step by a fifth of
# the step (about T/26 here): near each entry and exit the count is off by up to a
# fifth of a step, two crossings per period, so 0.015 of the time.
check "outside_fraction $(jget "$d/s.json" outside_fraction) = the samples' $f (within 0.015)" \
  near "$(jget "$d/s.json" outside_fraction)" "$f" 0.015
check "... and the samples' fraction is in (0.1, 0.4)" awk -v f="$f" 'BEGIN { exit !(f > 0.1 && f < 0.4) }'
check "outside_from_s $(jget "$d/s.json" outside_from_s) = the first sample in tension $t1 (within 4 samples)" \
  near "$(jget "$d/s.json" outside_from_s)" "$t1" "$(awk 'BEGIN { print 4 / 4000 / (70 / 3.6) }')"

echo "# the damper's range: 50 mm at 79 km/h (a bounded, quasi-periodic motion)"
"$HUMPDYN" "${PH[@]}" --speed 79 --height 50 --out "$d/w.csv" --json "$d/w.json" 2>/dev/null
read -r fw tw <<<"$(frac "$d/w.csv" 79 50 damper)"
check "w <= -c1/c2 in the samples ($fw of them) and damper_not_dissipative named: $(jget "$d/w.json" valid_reason)" \
  test "$tw" != none -a -n "$(jget "$d/w.json" valid_reason | grep damper_not_dissipative)"
"$HUMPDYN" "${PH[@]}" --speed 50 --height 5 --out "$d/v.csv" --json "$d/v.json" 2>"$d/v.err"
read -r fv tv <<<"$(frac "$d/v.csv" 50 5 damper)"
read -r fz tz <<<"$(frac "$d/v.csv" 50 5 tension)"
check "5 mm at 50 km/h (the paper's humps): w and z inside throughout the record's samples" \
  test "$tv" = none -a "$tz" = none
check "... valid true, valid_reason null, outside_fraction 0, no warning" \
  test "$(jget "$d/v.json" valid)" = True -a "$(jget "$d/v.json" valid_reason)" = null \
  -a "$(jget "$d/v.json" outside_fraction)" = 0.0 -a ! -s "$d/v.err"

echo "# a travel limit: --set vehicle.travel_max"
"$HUMPDYN" "${PH[@]}" --speed 60 --height 5 --set vehicle.travel_max=0.002 --out "$d/t.csv" \
  --json "$d/t.json" 2>/dev/null
read -r ft tt <<<"$(frac "$d/t.csv" 60 5 travel 0.002)"
check "travel_limit named: $(jget "$d/t.json" valid_reason)" test "$(jget "$d/t.json" valid_reason)" = travel_limit
check "outside_fraction $(jget "$d/t.json" outside_fraction) = the samples' |x_s - x_u| > 2 mm $ft (within 0.015)" \
  near "$(jget "$d/t.json" outside_fraction)" "$ft" 0.015
expect_error 2 "travel_max < 0 is refused" classify --set vehicle.travel_max=-0.01
expect_error 2 "travel_max nan is refused" classify --set vehicle.travel_max=nan

echo "# a bounded motion outside the damper's range is a verdict, not a divergence"
"$HUMPDYN" classify --speed 79 --height 50 --out "$d/c.csv" --json "$d/c.json" 2>/dev/null
m=$(kv "$d/c.csv" motion)
check "classify 79 km/h, 50 mm: motion '$m', not diverged, with a finite lyapunov" \
  test "$m" != diverged -a -n "$(kv "$d/c.csv" lyapunov)"
check "... the JSON's valid is a boolean and transient_outside names the damper" \
  "$PY" -c "import json,sys; r=json.load(open(sys.argv[1]))['results']; assert isinstance(r['valid'], bool); assert 'damper_not_dissipative' in r['transient_outside'], r['transient_outside']" "$d/c.json"
check "... the key,value rows end with the five validity keys" \
  test "$(tail -n 5 "$d/c.csv" | cut -d, -f1 | tr '\n' ' ')" = "valid valid_reason outside_fraction outside_from_s transient_outside "

echo "# --stop-outside"
"$HUMPDYN" classify --speed 70 --height 15 --stop-outside --out "$d/o.csv" 2>/dev/null
rc=$?
check "classify --stop-outside: exit 0, motion outside, valid false, tire_tension" \
  test "$rc" -eq 0 -a "$(kv "$d/o.csv" motion)" = outside -a "$(kv "$d/o.csv" valid)" = false \
  -a "$(kv "$d/o.csv" valid_reason)" = tire_tension
"$HUMPDYN" classify --speed 70 --height 15 --set run.stop_outside=true --out "$d/o2.csv" 2>/dev/null
check "... the same as --set run.stop_outside=true" cmp -s "$d/o.csv" "$d/o2.csv"
"$HUMPDYN" classify --speed 70 --height 15 --out "$d/g.csv" 2>/dev/null
check "... which stops at the first time outside of the run that goes on" \
  "$PY" -c "
import sys
def kv(p): return dict(l.rstrip('\n').split(',', 1) for l in open(p) if ',' in l)
a, b = kv(sys.argv[1]), kv(sys.argv[2])
assert a['outside_from_s'] == b['outside_from_s'], (a['outside_from_s'], b['outside_from_s'])
assert b['motion'] == 'periodic' and b['valid'] == 'false'" "$d/o.csv" "$d/g.csv"
rc=0
"$HUMPDYN" simulate --speed 70 --height 15 --stop-outside --out "$d/so.csv" 2>"$d/so.err" || rc=$?
check "simulate --stop-outside: exit 1, one error line naming tire_tension, no output" \
  test "$rc" -eq 1 -a "$(wc -l <"$d/so.err")" -eq 1 -a ! -e "$d/so.csv"
check "... the line says where" grep -q "tire_tension.*--stop-outside stopped it there" "$d/so.err"

echo "# a genuine blow-up"
rc=0
"$HUMPDYN" simulate --speed 40 --height 30 --transient 20 --record 2 --out "$d/b.csv" \
  2>"$d/b.err" || rc=$?
check "30 mm at 40 km/h diverges (exit 1) past the velocity bound, and suggests the symmetric damper" \
  test "$rc" -eq 1 -a ! -e "$d/b.csv"
check "... the message names v_bound and the advice" \
  grep -q "v_bound.*symmetric_damper=true" "$d/b.err"

echo "# a sweep marks its points"
"$HUMPDYN" bifurcation --param height --from 5 --to 20 --points 7 --speed 70 --transient 300 \
  --record 20 --summary "$d/bs.csv" --out "$d/bo.csv" --json "$d/bs.json" 2>"$d/bs.err"
check "bifurcation --summary: the columns valid,valid_reason,outside_fraction after vs_rms" \
  test "$(head -n 1 "$d/bs.csv")" = "value,motion,period,lyapunov,psp_mean,vs_rms,valid,valid_reason,outside_fraction"
check "... each row's valid agrees with classify at that height (15 mm: false; 5 mm: true)" \
  "$PY" - "$d/bs.csv" "$d/bs.json" "$d/bs.err" <<'EOF'
import csv, json, sys
rows = {float(r['value']): r for r in csv.DictReader(open(sys.argv[1]))}
assert rows[5.0]['valid'] == 'true' and rows[5.0]['valid_reason'] == '', rows[5.0]
assert rows[15.0]['valid'] == 'false' and 'tire_tension' in rows[15.0]['valid_reason'], rows[15.0]
n = sum(1 for r in rows.values() if r['valid'] == 'false')
j = json.load(open(sys.argv[2]))['results']
assert j['outside_points'] == n, (j['outside_points'], n)
err = open(sys.argv[3]).read()
assert ('%d of 7 points left the model' % n) in err, err
EOF

finish
