#!/usr/bin/env bash
# paper.sh - `humpdyn paper` at reduced resolution: every figure (PNG and SVG), every CSV
# and both reports exist and are valid, the report names every claim C1..C11 with a
# verdict, the HTML embeds its figures, and bad options are refused.
source "$(dirname "$0")/lib.bash"

out=$TMPROOT/paper
rc=0
"$HUMPDYN" paper --out-dir "$out" --points 7 --transient 30 --record 8 --design-points 2 \
  --resolution 3 --quiet >"$TMPROOT/paper.stdout" 2>"$TMPROOT/paper.stderr" || rc=$?
check "paper --quick-like run exits 0" test "$rc" -eq 0
if [ "$rc" -ne 0 ]; then cat "$TMPROOT/paper.stderr"; fi

figs="fig03_bifurcation fig03_ignore fig04_50.60_phase fig04_50.60_poincare fig04_50.60_psp
fig05_58.60_phase fig05_58.60_poincare fig05_58.60_psp fig06_66.98_phase fig06_66.98_poincare
fig06_66.98_psp fig07_width650 fig08a_duty42.4_keepwidth fig08b_duty42.4_keepperiod fig09_psp
fig10_vs figS1_short_transient figS2_loose_tolerance design_H3 design_H9 design_H15"
for f in $figs; do
  png=$out/$f.png
  svg=$out/$f.svg
  # PNG: the 8-byte signature and a real size
  sig=$(head -c 8 "$png" 2>/dev/null | od -An -tx1 | tr -d ' \n')
  check "$f.png is a PNG" test "$sig" = "89504e470d0a1a0a"
  check "$f.png is not trivial" test "$(stat -c %s "$png" 2>/dev/null || echo 0)" -gt 5000
  check "$f.svg is an SVG" grep -q "<svg" "$svg"
  check "$f.svg is complete" grep -q "</svg>" "$svg"
done
for c in fig03_bifurcation fig03_bifurcation_summary fig07_width650_summary \
  fig08a_duty42.4_keepwidth_summary fig08b_duty42.4_keepperiod_summary design; do
  check "$c.csv exists with rows" test "$(wc -l <"$out/$c.csv" 2>/dev/null || echo 0)" -gt 2
  check "$c.csv has no nan/inf" bash -c "! grep -qiE '(^|,)-?(nan|inf)' '$out/$c.csv'"
done
check "summary header" grep -q "^value,motion,period,lyapunov,psp_mean,vs_rms" \
  "$out/fig03_bifurcation_summary.csv"
check "bifurcation rows: 7 speeds x 8 periods + header" \
  test "$(wc -l <"$out/fig03_bifurcation.csv")" -eq 57
for c in C1 C2 C3 C4 C5 C6a C6b C7 C8 C9 C10 C11; do
  check "report.md names claim $c with a verdict" \
    grep -qE "^\| $c \(.*\| (confirmed|not confirmed|depends on a choice the paper does not state) \|$" \
    "$out/report.md"
  check "report.html names claim $c" grep -q "<td>$c (" "$out/report.html"
done
check "report.html embeds its figures" \
  test "$(grep -o 'data:image/png;base64,' "$out/report.html" | wc -l)" -ge 21
check "report.html is complete" grep -q "</html>" "$out/report.html"
check "no temporaries left" bash -c "! ls -A '$out' | grep -q '\.tmp\.'"

# bad options: one error line, exit 2
for args in "--points 1" "--points x" "--resolution 0" "--design-points 99" "--out-dir" \
  "--bogus" "--speed -5"; do
  rc=0
  # shellcheck disable=SC2086
  "$HUMPDYN" paper --out-dir "$TMPROOT/bad" $args >/dev/null 2>"$TMPROOT/err" || rc=$?
  check "paper $args exits 2" test "$rc" -eq 2
  check "paper $args: one error line" test "$(wc -l <"$TMPROOT/err")" -eq 1
  check "paper $args: writes nothing" test ! -e "$TMPROOT/bad/report.md"
done
finish
