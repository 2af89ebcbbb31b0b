#!/usr/bin/env bash
# figures.sh - the single-point commands' figures (simulate, phase, poincare, psp) through
# the one figure back-end (src/io/figure.c), as docs/cli.md §3 and §7.2-7.5 describe them.
#
# Compares:
#  - every figure in every format with its format's signature (PNG: the 8-byte signature;
#    SVG: an <svg root closed by </svg>; PDF: %PDF- at the start, %%EOF at the end);
#  - the CSV of each command with --plot (and simulate's with --plot-transient) with the
#    CSV of the same run without a figure, byte for byte (a figure never changes the CSV);
#  - --plot-transient without --plot, and on a command that has no transient to draw, with
#    the exit 2 and one error line of the honest-error rule (docs/cli.md §2).
# What the figures show (the axis floor, the period label, the window) is tested on the
# functions that decide it, in tests/test_figure.c.
source "$(dirname "$0")/lib.bash"

d=$TMPROOT

is_png() { [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ]; }
is_svg() { grep -q "<svg" "$1" && tail -c 20 "$1" | grep -q "</svg>"; }
is_pdf() { [ "$(head -c 5 "$1")" = "%PDF-" ] && tail -c 8 "$1" | grep -q "%%EOF"; }

run_case() { # NAME CMD ARGS...: the CSV without a figure, then with one in each format
  local name=$1 cmd=$2
  shift 2
  local rc=0
  "$HUMPDYN" "$cmd" --quiet "$@" --out "$d/$name.csv" 2>"$d/$name.err" || rc=$?
  check "$name: exits 0 without a figure" test "$rc" -eq 0
  for ext in png svg pdf; do
    rc=0
    "$HUMPDYN" "$cmd" --quiet "$@" --out "$d/$name.$ext.csv" --plot "$d/$name.$ext" \
      2>"$d/$name.$ext.err" || rc=$?
    check "$name --plot .$ext: exits 0, nothing on stderr" \
      test "$rc" -eq 0 -a ! -s "$d/$name.$ext.err"
    check "$name --plot .$ext: a $ext file" "is_$ext" "$d/$name.$ext"
    check "$name --plot .$ext: the CSV byte-identical to the run without a figure" \
      cmp -s "$d/$name.csv" "$d/$name.$ext.csv"
  done
}

echo "# the four single-point figures, PNG, SVG and PDF"
run_case poincare poincare --speed 60 --height 7
run_case psp psp --speed 60 --height 7
run_case simulate simulate --transient 20 --record 10
run_case phase phase --transient 20 --record 5

echo "# simulate --plot-transient"
rc=0
"$HUMPDYN" simulate --quiet --transient 20 --record 10 --plot-transient --plot "$d/st.png" \
  --out "$d/st.csv" 2>"$d/st.err" || rc=$?
check "simulate --plot-transient: exits 0" test "$rc" -eq 0
check "simulate --plot-transient: a PNG file" is_png "$d/st.png"
check "simulate --plot-transient: the CSV byte-identical to the run without a figure" \
  cmp -s "$d/simulate.csv" "$d/st.csv"
expect_error_msg 2 "simulate --plot-transient without --plot" \
  "--plot-transient: no figure to draw it in; give --plot FILE" simulate --plot-transient \
  --transient 2 --record 2
expect_error_msg 2 "phase --plot-transient (phase records no transient)" \
  "option '--plot-transient' is not available for 'phase'" phase --plot-transient \
  --transient 2 --record 2 --plot "$TMPROOT/never.png"

finish
