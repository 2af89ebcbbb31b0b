#!/usr/bin/env bash
# readme_ways.sh - README.md's Python and Octave examples (its ```python and ```matlab
# blocks), run as written, print what the CLI computes for the same settings:
#   "<rows> rows of psp"            the number of data rows of `humpdyn psp --speed 58.6`
#   "<motion> <lyapunov>"           the motion and lyapunov rows of `humpdyn classify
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

# block LANG: the first ```LANG block of the README
block() {
  awk -v lang="$1" '$0 == "```" lang { on = 1; next } on && /^```$/ { exit } on' "$readme"
}

rows=$("$HUMPDYN" psp --speed 58.6 --out - --quiet | tail -n +2 | wc -l)
cls=$("$HUMPDYN" classify --speed 58.6 --out - --quiet)
motion=$(printf '%s\n' "$cls" | awk -F, '$1 == "motion" { print $2 }')
lyap=$(printf '%s\n' "$cls" | awk -F, '$1 == "lyapunov" { print $2 }')
printf '%s rows of psp\n%s %s\n' "$rows" "$motion" "$lyap" >"$d/want"
check "the CLI gives a psp table and a classify verdict (${rows} rows, ${motion} ${lyap})" \
  test "$rows" -gt 0 -a -n "$motion" -a -n "$lyap"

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
