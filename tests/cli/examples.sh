#!/usr/bin/env bash
# examples.sh - the C examples beyond their own tests (example_<name>, tests/run_example.sh,
# which compare each example's output with the CLI's):
#  - README.md's C example is examples/readme_c.c verbatim (the file from its first
#    #include on is the README's ```c block);
#  - README.md's in-tree compile line, run as written (with build/ standing for the build
#    directory of $HUMPDYN), builds a program whose output equals `humpdyn psp --out -`;
#  - bad arguments to the example programs: exit 2, one line on stderr naming the problem,
#    nothing on stdout.
# The example programs are found beside the CLI: $(dirname $HUMPDYN)/examples/example_<name>.
# $HD_README names another file holding the README's C section (default README.md).
source "$(dirname "$0")/lib.bash"

root=$(cd "$(dirname "$0")/../.." && pwd)
bindir=$(cd "$(dirname "$HUMPDYN")" && pwd)
readme=${HD_README:-$root/README.md}
d=$TMPROOT

# --- the README's C block is examples/readme_c.c ------------------------------------------
awk '/^```c$/ { on = 1; next } on && /^```$/ { exit } on' "$readme" >"$d/readme_block.c"
sed -n '/^#include/,$p' "$root/examples/readme_c.c" >"$d/readme_file.c"
if [ ! -s "$d/readme_block.c" ]; then
  fail "$readme has a \`\`\`c block (the C example)"
elif cmp -s "$d/readme_block.c" "$d/readme_file.c"; then
  pass "$readme's C example is examples/readme_c.c ($(wc -l <"$d/readme_file.c") lines)"
else
  fail "$readme's C example differs from examples/readme_c.c" \
    "$(diff "$d/readme_block.c" "$d/readme_file.c" | head -n 10)"
fi

# --- the README's in-tree compile line ----------------------------------------------------
line=$(grep -E '^cc .*examples/readme_c\.c.*# in the tree' "$readme" | head -n 1 || true)
line=${line%%#*}
if [ -z "$line" ]; then
  fail "$readme has the in-tree compile line (cc ... examples/readme_c.c ... # in the tree)"
else
  # build/ is the build directory: here that of the CLI under test. A sanitized library
  # needs its runtime at link time.
  flags=
  if nm "$bindir/libhumpdyn.a" 2>/dev/null | grep -q ' U __asan_'; then flags+=" -fsanitize=address"; fi
  if nm "$bindir/libhumpdyn.a" 2>/dev/null | grep -q ' U __ubsan_'; then flags+=" -fsanitize=undefined"; fi
  cmd=${line//build\//$bindir/}
  cmd=${cmd/-o readme_c/-o $d/readme_c}$flags
  rc=0
  (cd "$root" && eval "$cmd") >"$d/cc.out" 2>&1 || rc=$?
  if [ "$rc" -ne 0 ]; then
    fail "README's in-tree compile line builds readme_c: $cmd" "$(head -n 5 "$d/cc.out")"
  else
    pass "README's in-tree compile line builds readme_c"
    rc=0
    "$d/readme_c" >"$d/readme_c.csv" || rc=$?
    "$HUMPDYN" psp --out - --quiet >"$d/psp.csv"
    check "readme_c built by it exits 0 (status $rc)" test "$rc" -eq 0
    check "readme_c built by it prints what humpdyn psp --out - prints" \
      cmp -s "$d/readme_c.csv" "$d/psp.csv"
  fi
fi

# --- bad arguments ------------------------------------------------------------------------
# expect_usage NAME PATTERN ARGS...: example_NAME ARGS exits 2 with one stderr line matching
# the grep -E PATTERN and writes nothing on stdout.
expect_usage() {
  local name=$1 pattern=$2 prog=$bindir/examples/example_$1 rc=0
  shift 2
  new_case
  if [ ! -x "$prog" ]; then
    fail "$name $*: no program $prog"
    return
  fi
  "$prog" "$@" >"$CASEDIR/stdout" 2>"$CASEDIR/stderr" || rc=$?
  if [ "$rc" -ne 2 ]; then
    fail "$name $*: exit $rc, want 2" "stderr: $(cat "$CASEDIR/stderr")"
  elif [ "$(wc -l <"$CASEDIR/stderr")" -ne 1 ]; then
    fail "$name $*: want one stderr line" "stderr: $(cat "$CASEDIR/stderr")"
  elif ! grep -qE -- "$pattern" "$CASEDIR/stderr"; then
    fail "$name $*: stderr does not match /$pattern/" "stderr: $(cat "$CASEDIR/stderr")"
  elif [ -s "$CASEDIR/stdout" ]; then
    fail "$name $*: wrote to stdout" "stdout: $(head -c 200 "$CASEDIR/stdout")"
  else
    pass "$name $* -> exit 2: $(cat "$CASEDIR/stderr")"
  fi
}

expect_usage poincare_map 'SPEED_KMH: not a number' abc
expect_usage poincare_map 'road\.speed = 0 m/s: must be finite and > 0' 0
expect_usage poincare_map 'road\.speed = nan' nan
expect_usage poincare_map 'TRANSIENT must be an integer in \[0, 10000000\]' 58.6 -1
expect_usage poincare_map 'RECORD must be an integer in \[1, 10000000\]' 58.6 10 0
expect_usage poincare_map '^usage: ' 58.6 10 5 1
expect_usage custom_sweep 'TO_KMH: not a finite number' 50 nan 3
expect_usage custom_sweep 'POINTS must be a positive integer' 50 60 0
expect_usage custom_sweep '^usage: ' 50 60

# A sweep whose points are partly invalid is a result, not a failure: rows for the valid
# ones, one stderr line per invalid point and a count.
new_case
rc=0
"$bindir/examples/example_custom_sweep" 0 10 2 >"$CASEDIR/out" 2>"$CASEDIR/err" || rc=$?
check "custom_sweep 0 10 2 exits 0 (status $rc)" test "$rc" -eq 0
check "custom_sweep 0 10 2: header and the 10 km/h row only" \
  test "$(cut -d, -f1 "$CASEDIR/out" | tr '\n' ' ')" = "value 10 "
check "custom_sweep 0 10 2: names the invalid 0 km/h point" grep -q '^custom_sweep: 0 km/h: ' "$CASEDIR/err"
check "custom_sweep 0 10 2: no nan in the rows" no_nan "$CASEDIR/out"

finish
