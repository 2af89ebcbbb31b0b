#!/usr/bin/env bash
# run_example.sh - run one example under ctest and check what it writes.
#
#   run_example.sh EXAMPLE.ini          $HUMPDYN simulate --config EXAMPLE.ini --quiet --out TMP
#   run_example.sh PROGRAM [EXPECTED]   an example program; its stdout is the output
#
# Two checks, each made when its file exists (at least one should):
#
# 1. Against an answer file: EXAMPLE's directory/<stem>.expected.csv for an INI file,
#    EXPECTED for a program. The output must have the same rows and fields; numeric fields
#    agree when |out - exp| <= atol + rtol |exp| (rtol $HD_RTOL, default 1e-6; atol
#    $HD_ATOL, default 1e-12), every other field must match exactly.
#
# 2. Against the CLI (programs only): the sidecar <stem>.cli beside EXPECTED (EXPECTED
#    with .expected.csv replaced by .cli; or EXPECTED itself when it ends in .cli) says
#    how to run the program and which CLI command must print the same thing:
#        # comment lines and blank lines are skipped
#        args: WORD...        the program's arguments (optional; none without it)
#        cli: WORD...         arguments of $HUMPDYN; what it prints on stdout is the answer
#        columns: A,B,...     optional: compare with these columns of the CLI's CSV only,
#                             picked by header name, in this order (plain CSV, no quoting)
#    Words are split on blanks, with no quoting or expansion. The program's stdout must
#    equal the CLI's (or the picked columns) character for character, header included:
#    both print numbers round-trip exact (%.17g), so equal doubles give equal text and
#    there is no tolerance.
#
# With neither file the example must exit 0 and write something.
set -euo pipefail

die() { printf 'run_example: %s\n' "$*" >&2; exit 1; }

[ $# -ge 1 ] || die "usage: run_example.sh EXAMPLE.ini | PROGRAM [EXPECTED]"
example=$1
rtol=${HD_RTOL:-1e-6}
atol=${HD_ATOL:-1e-12}

tmp=$(mktemp -d "${TMPDIR:-/tmp}/humpdyn-example.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
out=$tmp/out.csv
sidecar=
args=()
cli_args=()
columns=

# read_sidecar FILE: fill args, cli_args and columns from a .cli file.
read_sidecar() {
  local file=$1 line key val n=0 seen=" "
  while IFS= read -r line || [ -n "$line" ]; do
    n=$((n + 1))
    line=${line%$'\r'}
    case $line in '' | '#'*) continue ;; esac
    key=${line%%:*}
    val=${line#*:}
    [ "$key" != "$line" ] || die "$file:$n: expected 'KEY: VALUE', got '$line'"
    case $seen in *" $key "*) die "$file:$n: '$key' given twice" ;; esac
    seen="$seen$key "
    case $key in
      args) read -r -a args <<<"$val" ;;
      cli) read -r -a cli_args <<<"$val" ;;
      columns) read -r columns <<<"$val" ;;
      *) die "$file:$n: unknown key '$key' (args, cli, columns)" ;;
    esac
  done <"$file"
  [ ${#cli_args[@]} -gt 0 ] || die "$file: no 'cli:' line (the CLI command to compare with)"
  case $columns in *[[:space:]]*) die "$file: columns: no blanks, e.g. 'columns: a,b'" ;; esac
}

# compare_with_cli: run the sidecar's CLI command; its stdout (or the picked columns) must
# equal the example's output exactly.
compare_with_cli() {
  : "${HUMPDYN:?HUMPDYN must name the humpdyn binary}"
  local answer=$tmp/cli.csv what="humpdyn ${cli_args[*]}"
  "$HUMPDYN" "${cli_args[@]}" >"$tmp/cli.raw" || die "$what: exited with status $?"
  [ -s "$tmp/cli.raw" ] || die "$what: wrote nothing on stdout"
  if [ -z "$columns" ]; then
    cp "$tmp/cli.raw" "$answer"
  else
    what="$what, columns $columns"
    awk -F, -v want="$columns" '
      NR == 1 {
        sub(/\r$/, "")
        for (i = 1; i <= NF; i++) col[$i] = i
        n = split(want, w, ",")
        for (j = 1; j <= n; j++)
          if (!(w[j] in col)) { printf "no column %s in: %s\n", w[j], $0 > "/dev/stderr"; exit 3 }
      }
      {
        sub(/\r$/, "")
        line = ""
        for (j = 1; j <= n; j++) line = line (j > 1 ? "," : "") $(col[w[j]])
        print line
      }' "$tmp/cli.raw" >"$answer" || die "$what: cannot pick the columns"
  fi
  if ! cmp -s "$out" "$answer"; then
    printf 'run_example: %s differs from %s (< example, > CLI):\n' "$example" "$what" >&2
    diff "$out" "$answer" | head -n 20 >&2 || true
    die "$example: output is not the CLI's"
  fi
  echo "run_example: ok, $(wc -l <"$out") lines of $example equal $what"
}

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
    case $expected in
      *.cli)
        sidecar=$expected expected=
        [ -f "$sidecar" ] || die "no such file: $sidecar"
        ;;
      *.expected.csv)
        sidecar=${expected%.expected.csv}.cli
        [ -f "$sidecar" ] || sidecar=
        ;;
    esac
    [ -z "$sidecar" ] || read_sidecar "$sidecar"
    "$example" ${args[@]+"${args[@]}"} >"$out" ||
      die "$example${args[*]+ ${args[*]}}: exited with status $?"
    ;;
esac

[ -s "$out" ] || die "$example wrote no output"

checked=
if [ -n "$sidecar" ]; then
  compare_with_cli
  checked=1
fi

if [ -z "$expected" ] || [ ! -f "$expected" ]; then
  if [ -z "$checked" ]; then
    echo "run_example: $example: ok (exit 0, $(wc -l <"$out") lines; no answer file)"
  fi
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
