#!/usr/bin/env bash
# comfort.sh - `humpdyn comfort`: the VDV for an exposure (--humps, --exposure, [comfort]) and
# the ISO 2631-1 Annex C comfort category, at one point and in a sweep, and their bad input.
#
# Compares (each with an independent computation here, in awk):
#  - exposure_s with N (S + S0) / V, the time to pass N humps (default N = 100), and
#    exposure_humps with N;
#  - vdv_exposure with vdv (exposure_s / duration_s)^(1/4), the scaling docs/physics.md §4.6
#    states, and with the measured vdv of a record as long as the exposure: at the default
#    point (50 km/h, period-1 motion, so every recorded period adds the same fourth-power
#    dose) the VDV for 400 humps from a 20-period record must match the VDV measured over a
#    400-period record within 1e-6 (relative); 1e-6 leaves room for the filter's settle
#    level (1e-9) and the solver's tolerance, far below the 4.5x growth of the dose from 20
#    to 400 periods that the test would otherwise see;
#  - vdv_exposure does not depend on --record (same 1e-6 reason);
#  - comfort_category with the Annex C words for a_w, the boundaries computed here: 0.315,
#    then the geometric means sqrt(0.5*0.63), sqrt(0.8*1), sqrt(1.25*1.6), sqrt(2*2.5);
#  - the sweep's new columns row by row with the same formulas, JSON results;
#  - bad values of --exposure/--humps and both given: exit 2, one line, nothing written.
source "$(dirname "$0")/lib.bash"

d=$TMPROOT/work
mkdir -p "$d"
png_ok() { [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ]; }
rel_close() { # a b tol: |a - b| <= tol |b|
  awk -v a="$1" -v b="$2" -v r="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; m = b < 0 ? -b : b;
    exit !(a != "" && b != "" && d <= r * m) }'
}
# The category of a_w by the documented rule, independently of the program.
category_of() {
  awk -v a="$1" 'BEGIN {
    b[1] = 0.315; b[2] = sqrt(0.5 * 0.63); b[3] = sqrt(0.8 * 1.0); b[4] = sqrt(1.25 * 1.6);
    b[5] = sqrt(2.0 * 2.5);
    w[0] = "not uncomfortable"; w[1] = "a little uncomfortable"; w[2] = "fairly uncomfortable";
    w[3] = "uncomfortable"; w[4] = "very uncomfortable"; w[5] = "extremely uncomfortable";
    c = 0; for (i = 1; i <= 5; i++) if (a >= b[i]) c = i; print w[c] }'
}
fourth_root_scale() { # vdv t_rec t_exp -> vdv (t_exp / t_rec)^(1/4)
  awk -v v="$1" -v tr="$2" -v te="$3" 'BEGIN { printf "%.17g\n", v * (te / tr) ^ 0.25 }'
}

echo "# one point, the default exposure: 100 humps"
"$HUMPDYN" comfort --transient 100 --record 20 --out "$d/p.csv" --json "$d/p.json"
check "one point: the old rows first, unchanged order" \
  test "$(head -n 11 "$d/p.csv" | cut -d, -f1 | tr '\n' ' ')" = \
  "key a_rms vs_db a_w vdv crest peak_w a_mean fs_hz samples duration_s "
check "one point: exposure_s exposure_humps vdv_exposure comfort_category, then the validity keys, last" \
  test "$(tail -n 9 "$d/p.csv" | cut -d, -f1 | tr '\n' ' ')" = \
  "exposure_s exposure_humps vdv_exposure comfort_category valid valid_reason outside_fraction outside_from_s transient_outside "
# 50 km/h over the paper's 5 mm humps after 100 periods: the record is inside the range
check "one point: valid true, no reason, outside_fraction 0, no outside_from_s" \
  test "$(csv_value "$d/p.csv" valid)/$(csv_value "$d/p.csv" valid_reason)/$(csv_value "$d/p.csv" outside_fraction)/$(csv_value "$d/p.csv" outside_from_s)" = "true//0/"
check "exposure_s = 100 (S + S0) / V = 100 * 1 m / (50 / 3.6 m/s) = 7.2 s" \
  rel_close "$(csv_value "$d/p.csv" exposure_s)" 7.2 1e-12
check "exposure_humps = 100" rel_close "$(csv_value "$d/p.csv" exposure_humps)" 100 1e-12
check "duration_s = 20 periods = 1.44 s" rel_close "$(csv_value "$d/p.csv" duration_s)" 1.44 1e-12
check "vdv_exposure = vdv (exposure_s / duration_s)^(1/4)" \
  rel_close "$(csv_value "$d/p.csv" vdv_exposure)" \
  "$(fourth_root_scale "$(csv_value "$d/p.csv" vdv)" 1.44 7.2)" 1e-12
check "comfort_category = the Annex C words for a_w (rule computed here)" \
  test "$(csv_value "$d/p.csv" comfort_category)" = "$(category_of "$(csv_value "$d/p.csv" a_w)")"
check "JSON: results carry vdv_exposure, exposure_s, exposure_humps, exposure_from, comfort_category" \
  /usr/bin/python3 -c '
import json, sys
r = json.load(open(sys.argv[1]))["results"]
kv = dict(l.rstrip("\n").split(",", 1) for l in open(sys.argv[2]) if not l.startswith("key,"))
assert r["exposure_from"] == "humps" and r["exposure_humps"] == 100.0, r
assert r["comfort_category"] == kv["comfort_category"], r
assert r["valid"] is True and kv["valid"] == "true", r
assert r["valid_reason"] is None and r["outside_from_s"] is None, r
assert r["outside_fraction"] == 0.0 == float(kv["outside_fraction"]), r
assert r["transient_outside"] == (kv["transient_outside"] or None), r
for k in ("vdv_exposure", "exposure_s", "vdv", "a_w", "duration_s"):
    assert r[k] == float(kv[k]), (k, r[k], kv[k])
' "$d/p.json" "$d/p.csv"

echo "# the VDV for an exposure against a record as long as the exposure"
# the default transient (500 periods): the motion has settled on its period-1 orbit
"$HUMPDYN" comfort --record 20 --humps 400 --out "$d/s400.csv"
"$HUMPDYN" comfort --record 400 --out "$d/r400.csv"
short=$(csv_value "$d/s400.csv" vdv_exposure)
long=$(csv_value "$d/r400.csv" vdv)
echo "# 20-period record scaled to 400 humps: $short; measured over 400 periods: $long"
check "VDV for 400 humps from 20 periods = VDV measured over 400 periods (1e-6)" \
  rel_close "$short" "$long" 1e-6
check "... and not the measured VDV of 20 periods (the dose grows: 20^(1/4) = 2.1 x)" \
  sh -c "! awk -v a=$short -v b=$(csv_value "$d/s400.csv" vdv) 'BEGIN { exit !(a < 1.5 * b) }'"
check "exposure_s of 400 humps = 28.8 s" rel_close "$(csv_value "$d/s400.csv" exposure_s)" 28.8 1e-12
"$HUMPDYN" comfort --record 20 --out "$d/r20.csv"
"$HUMPDYN" comfort --record 100 --out "$d/r100.csv"
check "vdv_exposure (100 humps) does not depend on --record (20 vs 100, 1e-6)" \
  rel_close "$(csv_value "$d/r20.csv" vdv_exposure)" "$(csv_value "$d/r100.csv" vdv_exposure)" 1e-6
check "--record 100 = the default 100 humps: vdv_exposure = vdv" \
  rel_close "$(csv_value "$d/r100.csv" vdv_exposure)" "$(csv_value "$d/r100.csv" vdv)" 1e-12
check "the old numbers do not depend on the exposure (a_rms, vdv with --humps 400 = default)" \
  test "$(head -n 11 "$d/s400.csv")" = "$(head -n 11 "$d/r20.csv")"

echo "# --exposure SECONDS, the [comfort] section, --set"
"$HUMPDYN" comfort --transient 100 --record 20 --exposure 60 --out "$d/e60.csv" --json "$d/e60.json"
check "--exposure 60: exposure_s = 60" test "$(csv_value "$d/e60.csv" exposure_s)" = 60
check "--exposure 60: exposure_humps = 60 V / (S + S0) = 833.33" \
  rel_close "$(csv_value "$d/e60.csv" exposure_humps)" "$(awk 'BEGIN { printf "%.17g", 60 * 50 / 3.6 }')" 1e-12
check "--exposure 60: vdv_exposure = vdv (60 / 1.44)^(1/4)" \
  rel_close "$(csv_value "$d/e60.csv" vdv_exposure)" \
  "$(fourth_root_scale "$(csv_value "$d/e60.csv" vdv)" 1.44 60)" 1e-12
check "--exposure: JSON exposure_from = exposure_s" grep -qF '"exposure_from": "exposure_s"' "$d/e60.json"
printf '[comfort]\nhumps = 400\n' >"$d/h.ini"
"$HUMPDYN" comfort --record 20 --config "$d/h.ini" --out "$d/ini.csv"
check "[comfort] humps = 400 = --humps 400" cmp -s "$d/ini.csv" "$d/s400.csv"
"$HUMPDYN" comfort --transient 100 --record 20 --set comfort.exposure_s=60 --out "$d/set.csv"
check "--set comfort.exposure_s=60 = --exposure 60" cmp -s "$d/set.csv" "$d/e60.csv"
check "info lists comfort.exposure_s and comfort.humps" \
  sh -c "'$HUMPDYN' info | grep -qx 'comfort.humps,100' && '$HUMPDYN' info | grep -q '^comfort.exposure_s,'"

echo "# sweep: the new columns, row by row"
"$HUMPDYN" comfort --param speed --from 30 --to 70 --points 9 --transient 100 --record 20 \
  --out "$d/sw.csv" --json "$d/sw.json" --plot "$d/sw.png" --quiet
check "sweep header" test "$(head -n 1 "$d/sw.csv")" = \
  "value,a_rms,vs_db,a_w,vdv,crest,vdv_exposure,exposure_s,comfort_category,valid,valid_reason,outside_fraction"
check "sweep: 9 rows" test "$(($(wc -l <"$d/sw.csv") - 1))" -eq 9
bad=0
while IFS=, read -r v a_rms vs_db a_w vdv crest vexp texp cat valid vreason vfrac; do
  want_t=$(awk -v v="$v" 'BEGIN { printf "%.17g", 100 * 1.0 / (v / 3.6) }')
  rel_close "$texp" "$want_t" 1e-12 || { bad=1; echo "# row $v: exposure_s $texp, want $want_t"; }
  rel_close "$vexp" "$(fourth_root_scale "$vdv" 1 5)" 1e-12 || { bad=1; echo "# row $v: vdv_exposure $vexp"; }
  [ "$cat" = "$(category_of "$a_w")" ] || { bad=1; echo "# row $v: category '$cat' for a_w $a_w"; }
  # the paper's 5 mm humps after 100 periods: every record inside the physical range
  [ "$valid/$vreason/$vfrac" = "true//0" ] || { bad=1; echo "# row $v: valid '$valid/$vreason/$vfrac'"; }
done < <(tail -n +2 "$d/sw.csv")
check "sweep rows: exposure_s = 100 (S+S0)/V, vdv_exposure = vdv (100/20)^(1/4), category of a_w, valid" \
  test "$bad" -eq 0
check "sweep: at least two categories over 30..70 km/h (the figure has bands to show)" \
  test "$(tail -n +2 "$d/sw.csv" | cut -d, -f9 | sort -u | wc -l)" -ge 2
worst=$(/usr/bin/python3 -c '
import sys
order = ["not uncomfortable", "a little uncomfortable", "fairly uncomfortable", "uncomfortable",
         "very uncomfortable", "extremely uncomfortable"]
cats = [l.rstrip("\n").split(",")[8] for l in open(sys.argv[1])][1:]
print(max(cats, key=order.index))' "$d/sw.csv")
check "sweep JSON: comfort_category_worst = the highest row category ($worst)" \
  grep -qF "\"comfort_category_worst\": \"$worst\"" "$d/sw.json"
check "sweep JSON: exposure_humps 100" grep -qF '"exposure_humps": 100' "$d/sw.json"
check "sweep JSON: outside_points 0 = the rows with valid false" \
  test "$(grep -c '"outside_points": 0,' "$d/sw.json") $(awk -F, 'NR > 1 && $10 != "true"' "$d/sw.csv" | wc -l)" = "1 0"
check "sweep --plot: a PNG" png_ok "$d/sw.png"
echo "# bad input: exit 2, one error line, no output file"
for v in -1 nan inf abc 1e10 ''; do
  expect_error_msg 2 "--exposure '$v'" "--exposure" comfort --exposure "$v"
done
for v in 0 -3 2.5 nan abc 1e10 ''; do
  expect_error_msg 2 "--humps '$v'" "--humps" comfort --humps "$v"
done
expect_error_msg 2 "--exposure and --humps both" "give at most one of them" \
  comfort --exposure 10 --humps 5
expect_error_msg 2 "[comfort] humps in a config and --exposure" "give at most one of them" \
  comfort --config "$d/h.ini" --exposure 10
expect_error_msg 2 "--exposure and --humps in a sweep" "give at most one of them" \
  comfort --param speed --from 40 --to 50 --points 2 --exposure 10 --humps 5
# 0 is the key's "not set" (its default, so that a settings dump reads back): the exposure
# is then comfort.humps, and nothing changes
rc=0
a=$("$HUMPDYN" comfort --transient 5 --record 2 --quiet --set comfort.exposure_s=0 --out - 2>&1) || rc=$?
b=$("$HUMPDYN" comfort --transient 5 --record 2 --quiet --out - 2>&1)
check "--set comfort.exposure_s=0 is the default (not set): exit $rc, same output" \
  test "$rc" -eq 0 -a "$a" = "$b"
rc=0
"$HUMPDYN" comfort --transient 5 --record 2 --quiet --exposure 0 --humps 5 --out /dev/null 2>/dev/null || rc=$?
check "--exposure 0 with --humps: not both set (exit $rc)" test "$rc" -eq 0
printf '[comfort]\nhumps = 0\n' >"$d/h0.ini"
expect_error_msg 2 "[comfort] humps = 0" "h0.ini:2: \[comfort\] humps" comfort --config "$d/h0.ini"
printf '[comfort]\nminutes = 3\n' >"$d/hk.ini"
expect_error_msg 2 "[comfort] unknown key" "unknown key 'minutes' in section \[comfort\] \(keys: exposure_s humps\)" \
  comfort --config "$d/hk.ini"
expect_error_msg 2 "--exposure on simulate" "not available for 'simulate'" simulate --exposure 5

finish
