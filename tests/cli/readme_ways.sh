#!/usr/bin/env bash
# readme_ways.sh - README.md's examples of the ways in, run as written:
#   * the tour of the CLI (the ```sh block under "A short tour of the CLI"): every line exits
#     0, and the files it names (sim.csv, psp.png, bif.png) are written;
#   * the Python and Octave examples (the ```python and ```matlab blocks) print what the CLI
#     computes for the same settings:
#       "<rows> rows of psp"        the number of data rows of `humpdyn psp --speed 58.6`
#       "<motion> <lyapunov>"       the motion and lyapunov rows of `humpdyn classify
#                                   --speed 58.6`, the exponent to all 17 digits
# The expected lines are built from the CLI's output here, not written in the test.
# The bindings are found in the build directory of $HUMPDYN (python/, octave/); a build
# without one (no python3-numpy, no mkoctfile, a sanitizer build) says so and skips it.
# The C example is checked by examples.sh.
source "$(dirname "$0")/lib.bash"

root=$(cd "$(dirname "$0")/../.." && pwd)
bindir=$(cd "$(dirname "$HUMPDYN")" && pwd)
readme=${HD_README:-$root/README.md}
d=$TMPROOT

# block LANG [HEADING]: the first ```LANG block of the README (after the line HEADING)
block() {
  awk -v lang="$1" -v head="${2:-}" 'head != "" && !seen { seen = ($0 == head); next }
    $0 == "```" lang { on = 1; next } on && /^```$/ { exit } on' "$readme"
}

rows=$("$HUMPDYN" psp --speed 58.6 --out - --quiet | tail -n +2 | wc -l)
cls=$("$HUMPDYN" classify --speed 58.6 --out - --quiet)
motion=$(printf '%s\n' "$cls" | awk -F, '$1 == "motion" { print $2 }')
lyap=$(printf '%s\n' "$cls" | awk -F, '$1 == "lyapunov" { print $2 }')
printf '%s rows of psp\n%s %s\n' "$rows" "$motion" "$lyap" >"$d/want"
check "the CLI gives a psp table and a classify verdict (${rows} rows, ${motion} ${lyap})" \
  test "$rows" -gt 0 -a -n "$motion" -a -n "$lyap"

# --- the tour of the CLI: the README's first ```sh block, each line run as written ------
tour=$d/tour
mkdir -p "$tour"
ntour=0
while IFS= read -r line; do
  line=${line%%#*}
  [ -n "${line// /}" ] || continue
  case $line in humpdyn\ *) ;; *) continue ;; esac
  read -r -a words <<<"${line#humpdyn }"
  rc=0
  (cd "$tour" && "$HUMPDYN" "${words[@]}") >"$tour/stdout" 2>"$tour/stderr" || rc=$?
  check "README tour: humpdyn ${words[*]} exits 0 (status $rc)" test "$rc" -eq 0
  ntour=$((ntour + 1))
done < <(block sh "## A short tour of the CLI")
check "README tour has commands (${ntour})" test "$ntour" -ge 3
for f in sim.csv psp.png bif.png; do
  if grep -q -- " $f" < <(block sh "## A short tour of the CLI"); then
    check "README tour wrote $f" test -s "$tour/$f"
  fi
done

sanitized=0
if nm "$bindir/libhumpdyn.a" 2>/dev/null | grep -q ' U __\(asan\|ubsan\)_'; then sanitized=1; fi

# run_block LANG DESC CMD...: run the README's LANG block with CMD (the block on stdin or as
# the file $d/block.LANG), in the source tree with build/ standing for the build directory
run_block() {
  local lang=$1 desc=$2
  shift 2
  block "$lang" | sed "s#build/#$bindir/#g" >"$d/block.$lang"
  if [ ! -s "$d/block.$lang" ]; then
    fail "$readme has a \`\`\`$lang block ($desc)"
    return
  fi
  local rc=0
  (cd "$root" && "$@" "$d/block.$lang") >"$d/got.$lang" 2>"$d/err.$lang" || rc=$?
  if [ "$rc" -ne 0 ]; then
    fail "README's $desc example runs (status $rc)" "$(head -n 5 "$d/err.$lang")"
  elif cmp -s "$d/got.$lang" "$d/want"; then
    pass "README's $desc example prints the CLI's numbers: $(tr '\n' '|' <"$d/got.$lang")"
  else
    fail "README's $desc example prints the CLI's numbers" \
      "got:  $(tr '\n' '|' <"$d/got.$lang")" "want: $(tr '\n' '|' <"$d/want")"
  fi
}

if [ "$sanitized" -eq 1 ]; then
  echo "skip - sanitizer build: the bindings' README examples run in the default build"
else
  if [ -d "$bindir/python/humpdyn" ]; then
    PYTHONPATH="$bindir/python" run_block python Python /usr/bin/python3
  else
    echo "skip - $bindir/python/humpdyn is not built (make python): the Python example"
  fi
  if [ -f "$bindir/octave/humpdyn.mex" ] && command -v octave >/dev/null; then
    run_block matlab Octave octave --no-gui --no-window-system --quiet --no-history \
      --no-init-file
  else
    echo "skip - $bindir/octave/humpdyn.mex or octave is missing (make octave): the Octave example"
  fi
fi

finish
