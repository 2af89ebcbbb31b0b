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
"$HUMPDYN" classify --speed 50.6 --height 12 --record 100 --out "$d/cd.csv"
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
check "regions: header from,to,motion,period" test "$(head -n 1 "$d/r.csv")" = "from,to,motion,period"
check "regions: intervals in order covering [57, 60], gaps at most the resolution 0.05" \
  awk -F, 'NR == 2 && $1 != 57 { exit 1 } NR > 2 && !($1 > prev && $1 - prev <= 0.05) { exit 1 } NR > 1 { if (!($2 >= $1)) exit 1; prev = $2 } END { exit !(prev == 60) }' "$d/r.csv"
check "regions: motion names valid" \
  awk -F, 'NR > 1 && $3 !~ /^(periodic|quasiperiodic|chaotic|unsettled|diverged)$/ { exit 1 }' "$d/r.csv"
check "regions: neighbouring intervals differ in class" \
  awk -F, 'NR > 2 && $3 == m && $4 == p { exit 1 } { m = $3; p = $4 }' "$d/r.csv"
# A boundary: the model diverges above about 10.3 mm at 50.6 km/h.
"$HUMPDYN" regions --param height --from 9 --to 12 --points 4 --speed 50.6 --record 100 \
  --resolution 0.05 --out "$d/rh.csv" --plot "$d/r.png"
check "regions over height: two intervals, periodic then diverged" \
  test "$(awk -F, 'NR > 1 { printf "%s ", $3 }' "$d/rh.csv")" = "periodic diverged "
# the boundary's bracket is [row 1's to, row 2's from]; its middle is the single value
check "regions over height: the bracket [to, from] of the boundary is at most 0.05 wide" \
  awk -F, 'NR == 2 { lo = $2 } NR == 3 { exit !($1 > lo && $1 - lo <= 0.05) }' "$d/rh.csv"
b=$(awk -F, 'NR == 2 { lo = $2 } NR == 3 { printf "%.9g", (lo + $1) / 2 }' "$d/rh.csv")
lo=$(awk -v b="$b" 'BEGIN { printf "%.6f", b - 0.03 }')
hi=$(awk -v b="$b" 'BEGIN { printf "%.6f", b + 0.03 }')
check "regions: boundary $b mm located to 0.05: periodic at $lo, diverged at $hi" \
  test "$("$HUMPDYN" classify --height "$lo" --speed 50.6 --record 100 | csv_value /dev/stdin motion) $("$HUMPDYN" classify --height "$hi" --speed 50.6 --record 100 | csv_value /dev/stdin motion)" = "periodic diverged"
check "regions --plot: a PNG" png_ok "$d/r.png"
# a bisection value is classified as a grid value would be: the bracket's ends as a grid
blo=$(awk -F, 'NR == 2 { print $2 }' "$d/rh.csv")
bhi=$(awk -F, 'NR == 3 { print $1 }' "$d/rh.csv")
"$HUMPDYN" regions --param height --from "$blo" --to "$bhi" --points 2 --speed 50.6 --record 100 \
  --resolution 1 --out "$d/rb.csv"
check "regions: the bracket's ends $blo, $bhi as a grid: the same classes (periodic, diverged)" \
  test "$(awk -F, 'NR > 1 { printf "%s-%s:%s ", $1, $2, $3 }' "$d/rb.csv")" = "$blo-$blo:periodic $bhi-$bhi:diverged "
"$HUMPDYN" regions --param height --from 9 --to 12 --points 4 --speed 50.6 --record 100 --threads 1 \
  --out "$d/rh1.csv"
check "regions: the same with --threads 1" cmp -s "$d/rh.csv" "$d/rh1.csv"

echo "# map"
rc=0
"$HUMPDYN" map --points 3 --from 45 --to 65 --points2 3 --from2 4 --to2 12 --record 100 \
  --transient 300 --out "$d/m.csv" --plot "$d/m.png" --json "$d/m.json" || rc=$?
check "map exits 0" test "$rc" -eq 0
check "map: header value1,value2,motion,period,lyapunov" \
  test "$(head -n 1 "$d/m.csv")" = "value1,value2,motion,period,lyapunov"
check "map: 3 x 3 rows, value1 fastest" \
  test "$(awk -F, 'NR > 1 { printf "%s/%s ", $1, $2 }' "$d/m.csv")" = "45/4 55/4 65/4 45/8 55/8 65/8 45/12 55/12 65/12 "
check "map: motion names valid, no nan" \
  sh -c "awk -F, 'NR > 1 && \$3 !~ /^(periodic|quasiperiodic|chaotic|unsettled|diverged)\$/ { exit 1 }' '$d/m.csv' && ! grep -qi nan '$d/m.csv'"
check "map: a diverged point has an empty lyapunov" \
  awk -F, 'NR > 1 && $3 == "diverged" && $5 != "" { exit 1 }' "$d/m.csv"
check "map: the point (55 km/h, 8 mm) agrees with classify" \
  test "$(awk -F, '$1 == 55 && $2 == 8 { print $3 "/" $4 }' "$d/m.csv")" = \
  "$("$HUMPDYN" classify --speed 55 --height 8 --record 100 --transient 300 | awk -F, '$1 == "motion" { m = $2 } $1 == "period" { p = $2 } END { print m "/" p }')"
check "map --plot: a PNG" png_ok "$d/m.png"
"$HUMPDYN" map --points 3 --from 45 --to 65 --points2 3 --from2 4 --to2 12 --record 100 \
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
