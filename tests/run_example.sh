#!/usr/bin/env bash
# run_example.sh - run one example under ctest and check what it writes.
#
#   run_example.sh EXAMPLE.ini          $HUMPDYN simulate --config EXAMPLE.ini --quiet --out TMP
#   run_example.sh PROGRAM [EXPECTED]   an example program; its stdout is the output
#
# The answer file is EXAMPLE's directory/<stem>.expected.csv for an INI file, EXPECTED for a
# program. When it exists, the output must have the same rows and fields; numeric fields
# agree when |out - exp| <= atol + rtol |exp| (rtol $HD_RTOL, default 1e-6; atol $HD_ATOL,
# default 1e-12), every other field must match exactly. Without an answer file the example
# must exit 0 and write something.
set -euo pipefail

die() { printf 'run_example: %s\n' "$*" >&2; exit 1; }

[ $# -ge 1 ] || die "usage: run_example.sh EXAMPLE.ini | PROGRAM [EXPECTED]"
example=$1
rtol=${HD_RTOL:-1e-6}
atol=${HD_ATOL:-1e-12}

tmp=$(mktemp -d "${TMPDIR:-/tmp}/humpdyn-example.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
out=$tmp/out.csv

case $example in
  *.ini)
    : "${HUMPDYN:?HUMPDYN must name the humpdyn binary}"
    [ -f "$example" ] || die "no such file: $example"
    stem=$(basename "$example" .ini)
    expected=$(dirname "$example")/$stem.expected.csv
    "$HUMPDYN" simulate --config "$example" --quiet --out "$out" ||
      die "$example: humpdyn simulate exited with status $?"
    ;;
  *)
    [ -x "$example" ] || die "not an executable: $example"
    expected=${2:-}
    "$example" >"$out" || die "$example exited with status $?"
    ;;
esac

[ -s "$out" ] || die "$example wrote no output"

if [ -z "$expected" ] || [ ! -f "$expected" ]; then
  echo "run_example: $example: ok (exit 0, $(wc -l <"$out") lines; no answer file)"
  exit 0
fi

[ -s "$expected" ] || die "empty answer file: $expected"

# Field-by-field comparison. POSIX awk (Debian's default is mawk): no gawk extensions.
awk -F, -v rtol="$rtol" -v atol="$atol" -v expfile="$expected" '
  function isnum(s) { return s ~ /^[ \t]*[-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?[ \t]*$/ }
  function abs(x) { return x < 0 ? -x : x }
  function report(msg) {
    bad++
    if (bad <= 10) printf "run_example: %s\n", msg > "/dev/stderr"
  }
  FNR == NR { sub(/\r$/, ""); exp_line[FNR] = $0; nexp = FNR; next }
  {
    sub(/\r$/, "")
    nout = FNR
    if (FNR > nexp) next
    ne = split(exp_line[FNR], e, ",")
    no = split($0, o, ",")
    if (ne != no) { report("line " FNR ": " no " fields, expected " ne); next }
    for (i = 1; i <= ne; i++) {
      if (isnum(e[i]) && isnum(o[i])) {
        d = abs(o[i] - e[i]); lim = atol + rtol * abs(e[i] + 0)
        if (d > lim) {
          report(sprintf("line %d field %d: %s, expected %s (|diff| %.3g > %.3g)",
                         FNR, i, o[i], e[i], d, lim))
        } else if (d > worst) worst = d
      } else if (o[i] != e[i]) {
        report("line " FNR " field " i ": \"" o[i] "\", expected \"" e[i] "\"")
      }
    }
  }
  END {
    if (nout != nexp) report(nout " lines, expected " nexp " (" expfile ")")
    if (bad) { printf "run_example: %d mismatches against %s\n", bad, expfile > "/dev/stderr"; exit 1 }
    printf "run_example: ok, %d lines match %s (largest |diff| %.3g)\n", nout, expfile, worst
  }
' "$expected" "$out"
