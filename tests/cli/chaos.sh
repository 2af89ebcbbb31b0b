#!/usr/bin/env bash
# chaos.sh - the classifying commands: classify, lyapunov, regions, map. Checks the key
# sets, the convergence flag, the spectrum's Liouville check, that regions are ordered
# and cover the range, their gaps (the boundaries' brackets) at most --resolution wide and
# the boundaries located to it, thread independence, figures and bad inputs.
source "$(dirname "$0")/lib.bash"

d=$TMPROOT
rows() { echo $(($(wc -l <"$1") - 1)); }
png_ok() { [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ]; }
motion_ok() { [[ "$1" =~ ^(periodic|quasiperiodic|chaotic|unsettled|diverged)$ ]]; }

echo "# classify"
rc=0
"$HUMPDYN" classify --speed 58.6 --out "$d/c.csv" --json "$d/c.json" 2>"$d/err" || rc=$?
check "classify exits 0, nothing on stderr" test "$rc" -eq 0 -a ! -s "$d/err"
check "classify: key,value rows motion, period, lyapunov, k01, converged first" \
  test "$(head -n 6 "$d/c.csv" | cut -d, -f1 | tr '\n' ' ')" = "key motion period lyapunov k01 converged "
m=$(csv_value "$d/c.csv" motion)
check "classify 58.6 km/h: a motion name ($m)" motion_ok "$m"
check "classify 58.6 km/h: converged true" test "$(csv_value "$d/c.csv" converged)" = true
for k in lambda1_benettin lambda1_unc settled transient_used record reason refined_motion; do
  check "classify: evidence key $k" grep -q "^$k," "$d/c.csv"
done
check "classify: record 500 by default" test "$(csv_value "$d/c.csv" record)" = 500
check "classify: no nan/inf" no_nan "$d/c.csv"
check "classify: --json valid, with the evidence" \
  sh -c "grep -qF '\"motion\": \"$m\"' '$d/c.json' && grep -qF '\"lambda1_benettin\"' '$d/c.json'"
if [ "$m" = periodic ]; then
  check "classify: periodic with period >= 1 and lyapunov < 0" \
    awk -F, '$1 == "period" { p = $2 } $1 == "lyapunov" { l = $2 } END { exit !(p >= 1 && l < 0) }' "$d/c.csv"
fi
"$HUMPDYN" classify --speed 50.6 --transient auto --record 200 --out "$d/ca.csv"
check "classify --transient auto: a motion" motion_ok "$(csv_value "$d/ca.csv" motion)"
check "classify --transient auto: transient_used >= 500" \
  test "$(csv_value "$d/ca.csv" transient_used)" -ge 500
# 30 mm at 50 km/h: the printed damper law c1 w + c2 w^2 pumps energy in outside its
# dissipative range, w blows up in finite time and the state passes its velocity bound
"$HUMPDYN" classify --speed 50 --height 30 --record 100 --out "$d/cd.csv"
check "classify at a diverging point: motion diverged, empty lyapunov" \
  test "$(csv_value "$d/cd.csv" motion)" = diverged -a -z "$(csv_value "$d/cd.csv" lyapunov)"

echo "# lyapunov"
"$HUMPDYN" lyapunov --speed 58.6 --record 200 --out "$d/l.csv"
check "lyapunov: lyapunov_per_s, lyapunov_per_period first" \
  test "$(sed -n 2,3p "$d/l.csv" | cut -d, -f1 | tr '\n' ' ')" = "lyapunov_per_s lyapunov_per_period "
check "lyapunov: per_period = per_s x T" \
  awk -F, '{ v[$1] = $2 } END { d = v["lyapunov_per_period"] - v["lyapunov_per_s"] * v["T_s"]; exit !(d < 1e-12 && d > -1e-12) }' "$d/l.csv"
check "lyapunov: the same exponent as classify's (same record, same window)" \
  sh -c "'$HUMPDYN' classify --speed 58.6 --record 200 | awk -F, -v l=\$(awk -F, '\$1 == \"lyapunov_per_s\" { print \$2 }' '$d/l.csv') '\$1 == \"lyapunov\" { d = \$2 - l; exit !(d < 1e-9 && d > -1e-9) }'"
"$HUMPDYN" lyapunov --speed 58.6 --record 100 --spectrum --out "$d/ls.csv"
check "lyapunov --spectrum: lambda_1..lambda_4 in order" \
  awk -F, '{ v[$1] = $2 } END { exit !(v["lambda_1"] >= v["lambda_2"] && v["lambda_2"] >= v["lambda_3"] && v["lambda_3"] >= v["lambda_4"]) }' "$d/ls.csv"
check "lyapunov --spectrum: sum = time-averaged divergence (Liouville, 1e-6)" \
  awk -F, '{ v[$1] = $2 } END { d = v["sum"] - v["trace_avg"]; if (d < 0) d = -d; exit !(d <= 1e-6 * (v["sum"] < 0 ? -v["sum"] : v["sum"])) }' "$d/ls.csv"

echo "# regions"
rc=0
"$HUMPDYN" regions --from 57 --to 60 --points 4 --record 200 --out "$d/r.csv" --json "$d/r.json" || rc=$?
check "regions exits 0" test "$rc" -eq 0
check "regions: header from,to,motion,period,valid" test "$(head -n 1 "$d/r.csv")" = "from,to,motion,period,valid"
check "regions: intervals in order covering [57, 60], gaps at most the resolution 0.05" \
  awk -F, 'NR == 2 && $1 != 57 { exit 1 } NR > 2 && !($1 > prev && $1 - prev <= 0.05) { exit 1 } NR > 1 { if (!($2 >= $1)) exit 1; prev = $2 } END { exit !(prev == 60) }' "$d/r.csv"
check "regions: motion names valid" \
  awk -F, 'NR > 1 && $3 !~ /^(periodic|quasiperiodic|chaotic|unsettled|diverged)$/ { exit 1 }' "$d/r.csv"
check "regions: valid is true or false" \
  awk -F, 'NR > 1 && $5 !~ /^(true|false)$/ { exit 1 }' "$d/r.csv"
# a class is the motion, its period and whether it left the physical range
check "regions: neighbouring intervals differ in class" \
  awk -F, 'NR > 2 && $3 == m && $4 == p && $5 == v { exit 1 } { m = $3; p = $4; v = $5 }' "$d/r.csv"
# Boundaries: at 40 km/h the motion is periodic up to about 23 mm; above, the printed
# damper law c1 w + c2 w^2 leaves its dissipative range, pumps energy in and w blows up in
# finite time (the state passes its velocity bound): diverged. From about 20 mm the
# periodic orbit already lifts the wheel for a moment each period (the tire would pull,
# z > 0: tire_tension), so the periodic range splits into an inside and an outside
# interval (docs/physics.md §8.1): three intervals, periodic (valid), periodic (outside),
# diverged. The scalar engine (dop853, the engine of classify) judges the range at every
# step; the batched one judges it at its 8 steps a period and sees these brief lift-offs
# only from about 22.4 mm.
RH=(regions --param height --from 16 --to 26 --points 4 --speed 40 --record 100 --engine scalar)
"$HUMPDYN" "${RH[@]}" --resolution 0.05 --out "$d/rh.csv" --plot "$d/r.png" 2>/dev/null
check "regions over height: three intervals, periodic inside, periodic outside, diverged" \
  test "$(awk -F, 'NR > 1 { printf "%s/%s ", $3, $5 }' "$d/rh.csv")" = "periodic/true periodic/false diverged/true "
# each boundary's bracket is [one row's to, the next row's from]; its middle is the single value
check "regions over height: the brackets [to, from] of both boundaries are at most 0.05 wide" \
  awk -F, 'NR > 2 && !($1 > lo && $1 - lo <= 0.05) { exit 1 } NR > 1 { lo = $2 } END { exit !(NR == 4) }' "$d/rh.csv"
mv_at() { # HEIGHT -> motion/valid of classify at 40 km/h
  "$HUMPDYN" classify --height "$1" --speed 40 --record 100 2>/dev/null |
    awk -F, '$1 == "motion" { m = $2 } $1 == "valid" { v = $2 } END { print m "/" v }'
}
# the boundary of the physical range (rows 1 and 2): classify says inside below, outside above
bv=$(awk -F, 'NR == 2 { lo = $2 } NR == 3 { printf "%.9g", (lo + $1) / 2 }' "$d/rh.csv")
lo=$(awk -v b="$bv" 'BEGIN { printf "%.6f", b - 0.03 }')
hi=$(awk -v b="$bv" 'BEGIN { printf "%.6f", b + 0.03 }')
check "regions: boundary $bv mm of the physical range located to 0.05: periodic/true at $lo, periodic/false at $hi" \
  test "$(mv_at "$lo") $(mv_at "$hi")" = "periodic/true periodic/false"
# the divergence boundary (rows 2 and 3)
b=$(awk -F, 'NR == 3 { lo = $2 } NR == 4 { printf "%.9g", (lo + $1) / 2 }' "$d/rh.csv")
lo=$(awk -v b="$b" 'BEGIN { printf "%.6f", b - 0.03 }')
hi=$(awk -v b="$b" 'BEGIN { printf "%.6f", b + 0.03 }')
check "regions: boundary $b mm located to 0.05: periodic at $lo, diverged at $hi" \
  test "$(mv_at "$lo" | cut -d/ -f1) $(mv_at "$hi" | cut -d/ -f1)" = "periodic diverged"
check "regions --plot: a PNG" png_ok "$d/r.png"
# a bisection value is classified as a grid value would be: the bracket's ends as a grid
blo=$(awk -F, 'NR == 3 { print $2 }' "$d/rh.csv")
bhi=$(awk -F, 'NR == 4 { print $1 }' "$d/rh.csv")
"$HUMPDYN" regions --param height --from "$blo" --to "$bhi" --points 2 --speed 40 --record 100 \
  --engine scalar --resolution 1 --out "$d/rb.csv" 2>/dev/null
check "regions: the bracket's ends $blo, $bhi as a grid: the same classes (periodic outside, diverged)" \
  test "$(awk -F, 'NR > 1 { printf "%s-%s:%s/%s ", $1, $2, $3, $5 }' "$d/rb.csv")" = "$blo-$blo:periodic/false $bhi-$bhi:diverged/true "
"$HUMPDYN" "${RH[@]}" --resolution 0.05 --threads 1 --out "$d/rh1.csv" 2>/dev/null
check "regions: the same with --threads 1" cmp -s "$d/rh.csv" "$d/rh1.csv"

echo "# map"
# up to 24 mm: the highest row diverges at the lower speeds (the damper law leaves its
# dissipative range and the state blows up), so the map holds diverged points
rc=0
"$HUMPDYN" map --points 3 --from 45 --to 65 --points2 3 --from2 4 --to2 24 --record 100 \
  --transient 300 --out "$d/m.csv" --plot "$d/m.png" --json "$d/m.json" || rc=$?
check "map exits 0" test "$rc" -eq 0
check "map: header value1,value2,motion,period,lyapunov,valid,valid_reason,outside_fraction" \
  test "$(head -n 1 "$d/m.csv")" = "value1,value2,motion,period,lyapunov,valid,valid_reason,outside_fraction"
check "map: valid true with an empty reason and fraction 0, or false with reasons and a fraction in (0, 1]" \
  awk -F, 'NR > 1 && !(($6 == "true" && $7 == "" && $8 == 0) || ($6 == "false" && $7 ~ /^(damper_not_dissipative|tire_tension|travel_limit)(\+(tire_tension|travel_limit))*$/ && $8 > 0 && $8 <= 1)) { exit 1 }' "$d/m.csv"
check "map: 3 x 3 rows, value1 fastest" \
  test "$(awk -F, 'NR > 1 { printf "%s/%s ", $1, $2 }' "$d/m.csv")" = "45/4 55/4 65/4 45/14 55/14 65/14 45/24 55/24 65/24 "
check "map: motion names valid, no nan" \
  sh -c "awk -F, 'NR > 1 && \$3 !~ /^(periodic|quasiperiodic|chaotic|unsettled|diverged)\$/ { exit 1 }' '$d/m.csv' && ! grep -qi nan '$d/m.csv'"
check "map: some points diverged and some did not" \
  awk -F, 'NR > 1 { if ($3 == "diverged") n++; else o++ } END { exit !(n > 0 && o > 0) }' "$d/m.csv"
check "map: a diverged point has an empty lyapunov" \
  awk -F, 'NR > 1 && $3 == "diverged" && $5 != "" { exit 1 }' "$d/m.csv"
check "map: the point (45 km/h, 14 mm) agrees with classify (motion, period, valid)" \
  test "$(awk -F, '$1 == 45 && $2 == 14 { print $3 "/" $4 "/" $6 }' "$d/m.csv")" = \
  "$("$HUMPDYN" classify --speed 45 --height 14 --record 100 --transient 300 | awk -F, '$1 == "motion" { m = $2 } $1 == "period" { p = $2 } $1 == "valid" { v = $2 } END { print m "/" p "/" v }')"
check "map --plot: a PNG" png_ok "$d/m.png"
"$HUMPDYN" map --points 3 --from 45 --to 65 --points2 3 --from2 4 --to2 24 --record 100 \
  --transient 300 --threads 1 --out "$d/m1.csv"
check "map: the same with --threads 1" cmp -s "$d/m.csv" "$d/m1.csv"

echo "# bad input"
expect_error_msg 2 "classify --record 10" "at least 20" classify --record 10
expect_error_msg 2 "classify --max-period 0" "max-period 0" classify --max-period 0
expect_error_msg 2 "regions --points 1" "at least 2 points" regions --points 1
expect_error_msg 2 "regions --resolution 0" "resolution 0" regions --resolution 0
expect_error_msg 2 "map with the same parameter twice" "two different" map --param2 speed --from2 40 --to2 50
expect_error_msg 2 "map width x duty" "duty cycle" map --param width --from 400 --to 600 --param2 duty --from2 30 --to2 60
expect_error_msg 2 "map --param2 gap without --from2/--to2" "give --from2 and --to2" map --param2 gap
expect_error_msg 2 "map --from2 out of range" "range of --param2 height" map --from2 0
expect_error 2 "lyapunov --mode (not a sweep)" lyapunov --mode follow
expect_error 2 "regions --mode follow (fresh only)" regions --mode follow

finish
