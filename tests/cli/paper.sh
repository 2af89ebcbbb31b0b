#!/usr/bin/env bash
# paper.sh - `humpdyn paper` at reduced resolution: every figure (PNG and SVG), every CSV
# and both reports exist and are valid, the report names every claim C1..C11 with a
# verdict, the HTML embeds its figures, and bad options are refused. `--quick` opens the
# report with a banner saying it cannot decide the claims; a run without it has none.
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
check "a run without --quick: no quick-run banner in report.md" bash -c "! grep -q '^> \*\*Quick run' '$out/report.md'"
check "a run without --quick: no banner in report.html" bash -c "! grep -q 'class=\"banner\"' '$out/report.html'"
check "a run without --quick: no verdict undecided" bash -c "! grep -q 'undecided (quick run' '$out/report.md'"
check "report.html embeds its figures" \
  test "$(grep -o 'data:image/png;base64,' "$out/report.html" | wc -l)" -ge 21
check "report.html is complete" grep -q "</html>" "$out/report.html"
check "no temporaries left" bash -c "! ls -A '$out' | grep -q '\.tmp\.'"

# --quick: the report opens with a banner that says it cannot decide the claims, with the
# number of unsettled points counted here from the five classified *_summary.csv files, and
# says how to run the full report; a claim judged "not confirmed" on evidence with
# unsettled points is "undecided (quick run ...)" instead, its count that of the evidence's
# window (C1: Fig. 3 at 40-70 km/h, C6b: Fig. 7 at 70-80 km/h, from the CSV).
q=$TMPROOT/quick
rc=0
"$HUMPDYN" paper --quick --out-dir "$q" --quiet >/dev/null 2>"$TMPROOT/quick.err" || rc=$?
check "paper --quick exits 0" test "$rc" -eq 0
sums="fig03_bifurcation fig03_ignore fig07_width650 fig08a_duty42.4_keepwidth fig08b_duty42.4_keepperiod"
nu=0
nt=0
for f in $sums; do
  nu=$((nu + $(awk -F, 'NR > 1 && $2 == "unsettled"' "$q/${f}_summary.csv" | wc -l)))
  nt=$((nt + $(($(wc -l <"$q/${f}_summary.csv") - 1))))
done
check "--quick: the classified sweeps have unsettled points ($nu of $nt)" test "$nu" -gt 0
check "--quick: report.md opens with the banner (the line after the title)" \
  bash -c "sed -n 3p '$q/report.md' | grep -q '^> \*\*Quick run (--quick): this report cannot decide the paper.s claims\. $nu of $nt classified sweep points'"
check "--quick: the banner says how to run the full report" \
  grep -q "For the verdicts run the full report: humpdyn paper (301 speeds per sweep" "$q/report.md"
check "--quick: report.html shows the banner before the first section" \
  bash -c "grep -o '<div class=\"banner\" role=\"note\"><strong>Quick run (--quick): this report cannot decide.*' '$q/report.html' | grep -q '$nu of $nt classified' &&
    [ \$(grep -n 'class=\"banner\"' '$q/report.html' | cut -d: -f1) -lt \$(grep -n '<h2>' '$q/report.html' | head -n 1 | cut -d: -f1) ]"
check "--quick: one warning line on stderr with the counts" \
  test "$(grep -c "^humpdyn: warning: $nu of $nt points did not settle .*the quick run cannot decide" "$TMPROOT/quick.err")" -eq 1
c1=$(awk -F, 'NR > 1 && $1 >= 40 && $1 <= 70 && $2 == "unsettled"' "$q/fig03_bifurcation_summary.csv" | wc -l)
c6b=$(awk -F, 'NR > 1 && $1 >= 70 - 1e-9 && $1 <= 80 + 1e-9 && $2 == "unsettled"' "$q/fig07_width650_summary.csv" | wc -l)
for pair in "C1:$c1" "C6b:$c6b"; do
  c=${pair%%:*}
  n=${pair#*:}
  if [ "$n" -gt 0 ]; then
    check "--quick: $c rests on $n unsettled points: undecided, or confirmed" \
      grep -qE "^\| $c \(.*\| (undecided \(quick run: $n unsettled classifications? in its evidence\)|confirmed) \|\$" "$q/report.md"
  fi
done
check "--quick: no claim left 'not confirmed' on unsettled evidence" \
  bash -c "! grep -E '^\| C' '$q/report.md' | grep -E '\| not confirmed \|\$' | grep -qE '[1-9][0-9]* unsettled'"

# the loci beyond the paper (computed in full by --quick too): the period-2 fold's locus
# turns back where it meets the period doubling's locus (the doubling turns supercritical
# there); checked from the two CSV files, by interpolating the doubling's locus at the
# fold locus's highest point
check "--quick: the period-2 fold locus meets the period-doubling locus where it turns" \
  /usr/bin/python3 - "$q/stability_pd_locus.csv" "$q/stability_fold_locus.csv" <<'PYEOF'
import csv, sys
pd = [(float(r['value']), float(r['value2'])) for r in csv.DictReader(open(sys.argv[1]))]
fo = [(float(r['value']), float(r['value2'])) for r in csv.DictReader(open(sys.argv[2]))]
vt, ht = max(fo, key=lambda p: p[1])
vp = None
for (v0, h0), (v1, h1) in zip(pd, pd[1:]):
    if (h0 - ht) * (h1 - ht) <= 0 and h1 != h0:
        vp = v0 + (v1 - v0) * (ht - h0) / (h1 - h0)
print('fold locus turns at %.4f km/h, %.2f mm; the doubling there at %s km/h' % (vt, ht, vp))
sys.exit(0 if vp is not None and abs(vp - vt) < 2e-3 and 80 < ht < 90 else 1)
PYEOF
check "--quick: the loci's figure" test -s "$q/stability_loci.png"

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
