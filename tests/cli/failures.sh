#!/usr/bin/env bash
# failures.sh - failures while running exit 1 (interrupts 130) with one stderr line
# "humpdyn: error: ..." and leave no output file: a diverging state (docs/physics.md §8: never NaN),
# an output that cannot be written (one that cannot be created is refused first, exit 2), an
# interrupted run.
source "$(dirname "$0")/lib.bash"

echo "# a run that diverges (large humps at speed drive the printed damper law unstable)"
for c in simulate poincare phase psp; do
  expect_error_msg 1 "$c diverges" "the state diverged at t = [0-9.e+-]+ s.*no output written" \
    "$c" --height 100 --speed 100 --transient 20 --record 5
  check "$c diverged: no NaN in the message" bash -c "! grep -qi nan '$CASEDIR/stderr'"
done
new_case
rc=0
"$HUMPDYN" simulate --height 100 --speed 100 --transient 20 --record 5 >"$CASEDIR/out" \
  2>"$CASEDIR/err" || rc=$?
check "diverged on stdout: exit 1" test "$rc" -eq 1
check "diverged on stdout: says the output is incomplete" grep -q "incomplete" "$CASEDIR/err"
check "diverged on stdout: no NaN written" no_nan "$CASEDIR/out"

echo "# outputs that cannot be written: refused before the run, exit 2 (tests/cli/honest_errors.sh)"
new_case
expect_error_msg 2 "--out in a missing directory" "--out .*/nodir/x.csv: cannot create" \
  info --out "$CASEDIR/nodir/x.csv"
mkdir -p "$TMPROOT/adir"
expect_error_msg 2 "--out is a directory" "--out .*/adir: is a directory" \
  simulate --transient 1 --record 1 --out "$TMPROOT/adir"
expect_error_msg 2 "--json in a missing directory" "--json .*/nodir/x.json: cannot create" \
  psp --transient 1 --record 1 --json "$TMPROOT/nodir/x.json"
expect_error_msg 2 "--plot in a missing directory" "--plot .*/nodir/x.png: cannot create" \
  psp --transient 1 --record 1 --plot "$TMPROOT/nodir/x.png"
if [ -w /dev/full ]; then
  new_case
  rc=0
  "$HUMPDYN" simulate --transient 2 --record 2 >/dev/full 2>"$CASEDIR/err" || rc=$?
  check "stdout full: exit 1" test "$rc" -eq 1
  check "stdout full: one error line" test "$(wc -l <"$CASEDIR/err")" -eq 1
  check "stdout full: says why" grep -q "^humpdyn: error: --out.*No space left" "$CASEDIR/err"
fi

echo "# an interrupted run leaves no file"
new_case
"$HUMPDYN" psp --transient 10000000 --record 10 --quiet --out "$CASEDIR/x.csv" \
  2>"$CASEDIR/err" &
pid=$!
for _ in 1 2 3 4 5 6 7 8 9 10; do
  [ -n "$(leftovers "$CASEDIR")" ] && break
  sleep 0.1
done
check "while running: only the temporary exists" \
  bash -c "[ ! -e '$CASEDIR/x.csv' ] && ls '$CASEDIR' | grep -q '^x.csv.tmp.'"
kill -INT "$pid"
rc=0
wait "$pid" || rc=$?
check "SIGINT: exit 130 (got $rc)" test "$rc" -eq 130
check "SIGINT: one error line" grep -qx "humpdyn: error: interrupted; no output written" "$CASEDIR/err"
check "SIGINT: no output file, no temporary" test -z "$(leftovers "$CASEDIR")"

finish
