#!/usr/bin/env bash
# sweeps.sh - the sweep commands: bifurcation (rows, --summary, follow, --compare), comfort
# (one point and a sweep), agreement with `poincare`, thread independence, bad inputs,
# figures, interrupts. Short transients keep it quick.
source "$(dirname "$0")/lib.bash"

d=$TMPROOT
rows() { echo $(($(wc -l <"$1") - 1)); }
png_ok() { [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ]; }
motions_ok() { # column $2 of $1 holds only motion names
  awk -F, -v c="$2" 'NR > 1 && $c !~ /^(periodic|quasiperiodic|chaotic|unsettled|diverged)$/ { exit 1 }' "$1"
}
# max_absdiff A B COL: the largest |A[COL] - B[COL]| over the data rows (same row count).
max_absdiff() {
  paste -d, "$1" "$2" | awk -F, -v c="$3" -v n="$(head -n 1 "$1" | tr ',' '\n' | wc -l)" \
    'NR > 1 { e = $c - $(c + n); if (e < 0) e = -e; if (e > m) m = e } END { printf "%.3g\n", m + 0 }'
}

echo "# bifurcation: 31 speeds, transient 100, record 10"
rc=0
"$HUMPDYN" bifurcation --points 31 --from 40 --to 70 --transient 100 --record 10 \
  --out "$d/b.csv" --json "$d/b.json" 2>"$d/err" || rc=$?
check "bifurcation exits 0" test "$rc" -eq 0
check "bifurcation: nothing on stderr" test ! -s "$d/err"
check "bifurcation: header value,k,x_s,v_s,x_u,v_u" test "$(head -n 1 "$d/b.csv")" = "value,k,x_s,v_s,x_u,v_u"
check "bifurcation: 31 x 10 rows, got $(rows "$d/b.csv")" test "$(rows "$d/b.csv")" -eq 310
check "bifurcation: values 40, 41, ..., 70 (km/h), k = 0..9" \
  awk -F, 'NR > 1 { i = int((NR - 2) / 10); if ($1 != 40 + i || $2 != (NR - 2) % 10) exit 1 }' "$d/b.csv"
check "bifurcation: no nan/inf" no_nan "$d/b.csv"
check "bifurcation: --json valid, 31 points" sh -c "grep -qF '\"points\": 31' '$d/b.json'"
# the default engine is the batched one; --engine scalar is the dop853 of `poincare`
"$HUMPDYN" bifurcation --points 31 --from 40 --to 70 --transient 100 --record 10 \
  --engine scalar --out "$d/bs.csv" --json "$d/bs.json"
check "bifurcation: --json names engine batch, method dp8" \
  sh -c "grep -qF '\"engine\": \"batch\"' '$d/b.json' && grep -qF '\"method\": \"dp8\"' '$d/b.json'"
check "bifurcation --engine scalar: --json names engine scalar, method dop853" \
  sh -c "grep -qF '\"engine\": \"scalar\"' '$d/bs.json' && grep -qF '\"method\": \"dop853\"' '$d/bs.json'"
worst=0
worst_batch=0
for v in $(seq 40 70); do
  "$HUMPDYN" poincare --speed "$v" --transient 100 --record 10 --out "$d/p.csv"
  for f in bs b; do
    e=$(awk -F, -v v="$v" 'NR == FNR { if (FNR > 1) x[$1] = $3; next }
        FNR > 1 && $1 == v { d = $3 - x[$2]; if (d < 0) d = -d; if (d > m) m = d; n++ }
        END { if (n != 10) print "rows"; else printf "%.3g\n", m + 0 }' "$d/p.csv" "$d/$f.csv")
    tol=1e-12
    [ "$f" = b ] && tol=1e-8
    if [ "$e" = rows ] || ! awk -v e="$e" -v t="$tol" 'BEGIN { exit !(e <= t) }'; then
      if [ "$f" = b ]; then worst_batch="$v:$e"; else worst="$v:$e"; fi
    fi
  done
done
check "bifurcation --engine scalar x_s = poincare x_s at every speed to 1e-12 (same engine)" test "$worst" = 0
check "bifurcation (batched) x_s = poincare x_s (dop853, rtol 1e-10) at every speed to 1e-8" test "$worst_batch" = 0
"$HUMPDYN" bifurcation --points 31 --from 40 --to 70 --transient 100 --record 10 --rtol 1e-12 \
  --atol 1e-14 --out "$d/bt.csv"
e=$(max_absdiff "$d/b.csv" "$d/bt.csv" 3)
check "bifurcation at rtol/100: x_s agrees to 1e-8 (max diff $e m)" \
  awk -v e="$e" 'BEGIN { exit !(e <= 1e-8) }'

echo "# bit-identical for any --threads"
for t in 1 2 8; do
  "$HUMPDYN" bifurcation --points 13 --from 45 --to 69 --transient 60 --record 5 --threads $t \
    --out "$d/t$t.csv" --summary "$d/ts$t.csv"
done
check "--threads 1, 2, 8: the same --out bytes" sh -c "cmp -s '$d/t1.csv' '$d/t2.csv' && cmp -s '$d/t1.csv' '$d/t8.csv'"
check "--threads 1, 2, 8: the same --summary bytes" sh -c "cmp -s '$d/ts1.csv' '$d/ts2.csv' && cmp -s '$d/ts1.csv' '$d/ts8.csv'"

echo "# bifurcation with the defaults (transient 500, record 100) and --summary, --plot"
rc=0
"$HUMPDYN" bifurcation --points 31 --from 40 --to 70 --out "$d/bd.csv" --summary "$d/bs.csv" \
  --plot "$d/b.png" || rc=$?
check "defaults: exit 0, 3100 rows" test "$rc" -eq 0 -a "$(rows "$d/bd.csv")" -eq 3100
check "--summary header" test "$(head -n 1 "$d/bs.csv")" = "value,motion,period,lyapunov,psp_mean,vs_rms,valid,valid_reason,outside_fraction"
check "--summary: one row per point" test "$(rows "$d/bs.csv")" -eq 31
check "--summary: motion names valid" motions_ok "$d/bs.csv" 2
check "--summary: no nan/inf text" no_nan "$d/bs.csv"
check "--summary: period an integer, psp_mean and vs_rms > 0" \
  awk -F, 'NR > 1 && ($3 !~ /^[0-9]+$/ || !($5 > 0) || !($6 > 0)) { exit 1 }' "$d/bs.csv"
check "--summary: periodic points have a negative exponent" \
  awk -F, 'NR > 1 && $2 == "periodic" && !($4 < 0) { exit 1 }' "$d/bs.csv"
# the paper's 5 mm humps after 500 periods: the wheel stays on the road and the damper in
# its dissipative range at every speed (docs/physics.md §8)
check "--summary: every point inside the physical range (valid true, no reason, fraction 0)" \
  awk -F, 'NR > 1 && !($7 == "true" && $8 == "" && $9 == 0 && NF == 9) { exit 1 }' "$d/bs.csv"
check "--plot: a PNG" png_ok "$d/b.png"

echo "# follow mode, --compare"
"$HUMPDYN" bifurcation --mode follow --direction both --points 4 --from 50 --to 56 --transient 30 \
  --record 3 --out "$d/f.csv" --summary "$d/fs.csv"
check "follow both: direction column" test "$(head -n 1 "$d/f.csv")" = "value,k,x_s,v_s,x_u,v_u,direction"
check "follow both: 2 x 4 x 3 rows" test "$(rows "$d/f.csv")" -eq 24
check "follow both: up 50..56 then down 56..50" \
  sh -c "awk -F, 'NR > 1 && \$2 == 0 { printf \"%s%s \", \$1, \$7 }' '$d/f.csv' | grep -qx '50up 52up 54up 56up 56down 54down 52down 50down '"
check "follow both: --summary has the direction column" \
  test "$(head -n 1 "$d/fs.csv")" = "value,motion,period,lyapunov,psp_mean,vs_rms,valid,valid_reason,outside_fraction,direction"
check "follow both: --summary valid true/false, then the direction last" \
  awk -F, 'NR > 1 && !($7 ~ /^(true|false)$/ && $10 ~ /^(up|down)$/ && NF == 10) { exit 1 }' "$d/fs.csv"
"$HUMPDYN" bifurcation --points 3 --from 50 --to 60 --transient 30 --record 2 --compare width=650 \
  --compare "duty=42.4,height=6" --out "$d/c.csv" --plot "$d/c.png" --json "$d/c.json"
check "--compare: config column, 3 configurations x 3 x 2 rows" \
  test "$(head -n 1 "$d/c.csv")" = "value,k,x_s,v_s,x_u,v_u,config" -a "$(rows "$d/c.csv")" -eq 18
check "--compare: config 0, 1, 2 in order" \
  sh -c "awk -F, 'NR > 1 { print \$7 }' '$d/c.csv' | uniq | tr '\n' ' ' | grep -qx '0 1 2 '"
"$HUMPDYN" bifurcation --points 3 --from 50 --to 60 --transient 30 --record 2 >"$d/plain.csv"
awk -F, 'NR == 1 { print "value,k,x_s,v_s,x_u,v_u" } NR > 1 && $7 == 0' "$d/c.csv" | cut -d, -f1-6 >"$d/c0.csv"
check "--compare: config 0 is the plain run" cmp -s "$d/plain.csv" "$d/c0.csv"
check "--compare: specs in --json" grep -qF '"config_2": "duty=42.4,height=6"' "$d/c.json"
check "--compare --plot: a PNG" png_ok "$d/c.png"

echo "# comfort"
"$HUMPDYN" comfort --speed 58.6 --transient 50 --record 20 --out "$d/k.csv"
check "comfort: key,value with a_rms vs_db a_w vdv crest" \
  sh -c "[ \"\$(head -n 6 '$d/k.csv' | cut -d, -f1 | tr '\n' ' ')\" = 'key a_rms vs_db a_w vdv crest ' ]"
check "comfort: vs_db = 20 log10(a_rms / 1e-6)" \
  awk -F, '$1 == "a_rms" { a = $2 } $1 == "vs_db" { v = $2 } END { d = v - 20 * log(a / 1e-6) / log(10); exit !(d < 1e-9 && d > -1e-9) }' "$d/k.csv"
"$HUMPDYN" comfort --points 3 --from 58.6 --to 60.6 --transient 50 --record 20 --out "$d/ks.csv" \
  --plot "$d/k.png" --compare gap=650
check "comfort sweep: header" test "$(head -n 1 "$d/ks.csv")" = "value,a_rms,vs_db,a_w,vdv,crest,vdv_exposure,exposure_s,comfort_category,valid,valid_reason,outside_fraction,config"
check "comfort sweep: valid true with no reason and fraction 0, or false with a reason" \
  awk -F, 'NR > 1 && !(($10 == "true" && $11 == "" && $12 == 0) || ($10 == "false" && $11 != "" && $12 > 0)) { exit 1 }' "$d/ks.csv"
check "comfort sweep: 2 configurations x 3 rows" test "$(rows "$d/ks.csv")" -eq 6
check "comfort sweep at 58.6 = comfort --speed 58.6 (same bits)" \
  test "$(awk -F, 'NR == 2 { print $2 }' "$d/ks.csv")" = "$(csv_value "$d/k.csv" a_rms)"
check "comfort sweep at 58.6: valid as comfort --speed 58.6 says" \
  test "$(awk -F, 'NR == 2 { print $10 }' "$d/ks.csv")" = "$(csv_value "$d/k.csv" valid)"
check "comfort --plot: a PNG" png_ok "$d/k.png"

echo "# bad input: exit 2, one error line, no output file"
expect_error_msg 2 "unknown --param" "speed, height, width, gap, duty, ms" bifurcation --param bogus
expect_error_msg 2 "--points 0" "--points 0" bifurcation --points 0
expect_error_msg 2 "--points 1e8" "10000000" bifurcation --points 1e8
expect_error_msg 2 "--from nan" "not a finite number" bifurcation --from nan
expect_error_msg 2 "--to inf" "not a finite number" bifurcation --to inf
expect_error_msg 2 "--from out of the parameter's range" "range of --param speed" bifurcation --from 500
expect_error_msg 2 "--param height without --from/--to" "give --from and --to" bifurcation --param height
expect_error_msg 2 "--mode bogus" "fresh, follow" bifurcation --mode bogus
expect_error_msg 2 "--direction down in fresh mode" "only with --mode follow" bifurcation --direction down
expect_error_msg 2 "--compare without =" "NAME=VALUE" bifurcation --compare width
expect_error_msg 2 "--compare with an empty item" "NAME=VALUE" bifurcation --compare "width=650,"
expect_error_msg 2 "--compare unknown name" "not a parameter option" bifurcation --compare bogus=3
expect_error_msg 2 "--compare of the swept parameter" "swept parameter" bifurcation --compare speed=60
expect_error_msg 2 "--compare bad value" "width_mm" bifurcation --compare width=-3
expect_error_msg 2 "--compare sweep key" "not a parameter option" bifurcation --compare points=3
expect_error_msg 2 "--compare given 9 times" "more than 8" bifurcation $(for i in 1 2 3 4 5 6 7 8 9; do echo --compare height=$i; done)
expect_error_msg 2 "--summary - with --out on stdout" "stdout" bifurcation --summary - --out -
expect_error_msg 2 "--transient auto outside classification" "only for the commands" poincare --transient auto
expect_error 2 "--resume on poincare" poincare --resume
expect_error_msg 2 "comfort --compare without a sweep" "only with a sweep" comfort --compare width=600
expect_error_msg 2 "comfort --plot without a sweep" "give a sweep" comfort --plot "$d/no.png"
expect_error 2 "--plot bad extension" bifurcation --plot "$d/x.gif"
check "no --plot file left by the errors" test ! -e "$d/no.png"

echo "# design --json: the counts and the best candidate agree with --out and --shortlist"
new_case
d=$CASEDIR
rc=0
"$HUMPDYN" design --width-points 2 --duty-points 1 --height-points 2 --threads 1 --quiet \
  --out "$d/x.csv" --shortlist "$d/x.sl" --json "$d/x.json" 2>"$d/err" || rc=$?
check "design --json: exit 0 (got $rc)" test "$rc" -eq 0
check "design --json: valid JSON" json_ok "$d/x.json"
# json_key KEY: the value of "KEY": in the summary (one per line, as it is written)
json_key() { sed -n "s/^ *\"$1\": \(.*\),\{0,1\}\$/\1/p" "$d/x.json" | sed 's/,$//' | head -n 1; }
rows=$(($(wc -l <"$d/x.csv") - 1))
nfeas=$(awk -F, 'NR > 1 && $5 == 1' "$d/x.csv" | wc -l)
check "design --json: candidates = the rows of --out ($(json_key candidates) vs $rows)" \
  test "$(json_key candidates)" = "$rows"
check "design --json: feasible = the feasible rows ($(json_key feasible) vs $nfeas)" \
  test "$(json_key feasible)" = "$nfeas"
check "design --json: names the engine" test "$(json_key engine)" = '"batch"'
if [ "$nfeas" -gt 0 ]; then
  best=$(sed -n 2p "$d/x.sl")
  check "design --json: the best is the first row of --shortlist" \
    bash -c "[ '$(json_key best_width_mm)' = '$(echo "$best" | cut -d, -f1)' ] ||
      [ '$(json_key best_width_mm)' = '$(echo "$best" | cut -d, -f1).0' ]"
  check "design --json: its objective, to the digit" \
    test "$(json_key best_objective)" = "$(echo "$best" | cut -d, -f16)"
fi
rc=0
"$HUMPDYN" design --width-points 1 --duty-points 1 --height-from 14 --height-to 15 \
  --height-points 1 --window-points 3 --threads 1 --quiet --out "$d/n.csv" --json "$d/n.json" \
  2>"$d/err" || rc=$?
if [ "$rc" -eq 0 ] && [ "$(awk -F, 'NR > 1 && $5 == 1' "$d/n.csv" | wc -l)" -eq 0 ]; then
  check "design --json with no feasible candidate: best_index -1, no best_*" \
    bash -c "grep -q '\"best_index\": -1' '$d/n.json' && ! grep -q best_width '$d/n.json'"
fi

echo "# interrupts: no output, exit 128 + signal"
new_case
rc=0
"$HUMPDYN" bifurcation --points 400 --transient 3000 --record 10 --threads 1 --out "$CASEDIR/x.csv" \
  --summary "$CASEDIR/s.csv" 2>"$CASEDIR/err" &
pid=$!
sleep 1
kill -TERM "$pid"
wait "$pid" || rc=$?
check "SIGTERM: exit 143 (got $rc)" test "$rc" -eq 143
check "SIGTERM: one error line" test "$(wc -l <"$CASEDIR/err")" -eq 1
check "SIGTERM: no --out, --summary or temporaries left (only the --resume journal)" \
  test -z "$(ls -A "$CASEDIR" | grep -v -e '^err$' -e '^x\.csv\.journal$')"

finish
