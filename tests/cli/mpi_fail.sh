#!/usr/bin/env bash
# mpi_fail.sh - a distributed run that loses a rank (cli/runner/mpi_run.h, "Failures"): a worker
# killed with SIGKILL under mpirun -np 3 (mpirun then ends every rank), rank 0 killed, rank
# 0 stopped by SIGTERM (as mpirun or a batch system does), a worker that hangs (SIGSTOP)
# and one killed where the launcher lets the others run on (orte_enable_recovery: rank 0's
# own timeout notices it); a design search's worker killed and its rank 0 stopped. Each time the run must stop within a time limit with a non-zero
# status, leave no --out or --summary and a journal with records, and `--resume` with
# -np 2, -np 3 or no mpirun at all must give outputs byte-identical to an uninterrupted
# single-process run. Rank 0's error line and the removal of its temporaries are checked
# strictly where rank 0 is not under a deadline (SIGTERM to rank 0, the timeouts). Where a
# worker dies, mpirun gives rank 0 1 s after its SIGTERM before SIGKILL: on a loaded
# machine rank 0 may not get through it, so either rank 0's line is there (it comes after
# the temporaries are removed: none may be left) or mpirun's report of the dead rank is,
# and a temporary of rank 0 may be left (removed by --resume where this build does so:
# its --resume help says "stale temporaries"). Also: a bad HUMPDYN_MPI_TIMEOUT or
# HUMPDYN_MPI_INIT is refused (exit 2), and a long sweep goes out in chunks of at least 64
# points (HUMPDYN_MPI_STATS).
# Skipped when mpirun is missing or the binary was built without MPI.
source "$(dirname "$0")/lib.bash"

if ! command -v mpirun >/dev/null 2>&1; then
  echo "SKIP: mpirun not found (install openmpi-bin to run this test)"
  finish
fi
if ! ldd "$HUMPDYN" 2>/dev/null | grep -q libmpi; then
  echo "SKIP: $HUMPDYN was built without MPI (HUMPDYN_MPI=OFF)"
  finish
fi
if [ ! -r /proc/self/environ ]; then
  echo "SKIP: no /proc (the test finds a rank's process by its OMPI_COMM_WORLD_RANK)"
  finish
fi
export OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
MPIRUN=(mpirun --allow-run-as-root --oversubscribe)
LIMIT=120 # seconds any one run may take
# Rank 0's limit for a worker that keeps its chunk (HUMPDYN_MPI_TIMEOUT), s: healthy chunks
# take about 1 s on an idle machine (a few s under load), so 15 s cannot catch a healthy one.
HANG=15
# Whether --resume removes the temporaries a killed run left (main's outfile code).
STALE_RESUME=0
"$HUMPDYN" bifurcation --help 2>/dev/null | grep -q "stale temporaries" && STALE_RESUME=1

# About 60 x 50 ms of work (one call), and a map of 6 rows (6 calls, 12 points each), on the
# scalar engine: slow enough on 2 CPUs for a kill to land part-way (the batched default
# would finish first; the failure handling sits above the engine, and mpi.sh compares the
# default engine's outputs across rank counts).
BIF=(bifurcation --param speed --from 40 --to 70 --points 60 --transient 2000 --record 10
  --threads 1 --quiet --engine scalar)
MAP=(map --points 12 --points2 6 --transient 2000 --record 50 --threads 1 --quiet --engine scalar)
# 8 design candidates of about 1 s each on the scalar engine (the candidates over the ranks).
DESIGN=(design --width-points 2 --duty-points 2 --height-points 2 --window-points 5 --threads 1
  --quiet --engine scalar)

# rank_pid LAUNCHER_PID RANK: the pid of MPI rank RANK among the launcher's children and
# grandchildren (timeout -> mpirun -> ranks), by the OMPI_COMM_WORLD_RANK of its
# environment; empty when not found.
rank_pid() {
  local p c
  for p in $(pgrep -P "$1") $(for c in $(pgrep -P "$1"); do pgrep -P "$c"; done); do
    if tr '\0' '\n' <"/proc/$p/environ" 2>/dev/null | grep -qx "OMPI_COMM_WORLD_RANK=$2"; then
      echo "$p"
      return
    fi
  done
}

# failed_run SIG RANK DIR ENV... -- ARGS...: start `mpirun -np 3 humpdyn ARGS` (under
# timeout $LIMIT, with the environment ENV...), wait until rank 0's journal DIR/x.csv.journal
# holds a record past its header, send SIG to rank RANK; the exit status in $RUN_RC and
# the victim's pid in $VICTIM. $SENT is 1 when the signal went out while the run was on.
failed_run() {
  local sig=$1 rank=$2 dir=$3
  shift 3
  local envs=()
  while [ "$1" != -- ]; do
    envs+=("$1")
    shift
  done
  shift
  env "${envs[@]}" timeout "$LIMIT" "${MPIRUN[@]}" "$@" >"$dir/stdout" 2>"$dir/err" &
  local launcher=$! first=0 now
  SENT=0
  VICTIM=
  for _ in $(seq 1200); do
    now=$(file_size "$dir/x.csv.journal")
    if [ "$first" -eq 0 ] && [ "$now" -gt 0 ]; then first=$now; fi
    [ "$first" -gt 0 ] && [ "$now" -gt "$first" ] && break
    kill -0 "$launcher" 2>/dev/null || break
    sleep 0.05
  done
  VICTIM=$(rank_pid "$launcher" "$rank")
  if [ -n "$VICTIM" ] && kill -"$sig" "$VICTIM" 2>/dev/null; then
    SENT=1
  fi
  RUN_RC=0
  wait "$launcher" || RUN_RC=$?
}

# gone PID: the process has ended (or is a zombie waiting to be reaped), within 10 s.
gone() {
  for _ in $(seq 200); do
    [ -e "/proc/$1" ] || return 0
    [ "$(awk '{ print $3 }' "/proc/$1/stat" 2>/dev/null)" = Z ] && return 0
    sleep 0.05
  done
  return 1
}

# no_leftovers DIR: no --out, --summary or temporaries of the atomic writer in DIR.
no_leftovers() {
  ! ls -A "$1" | grep -qE '^x\.(csv|sum)$|\.tmp\.'
}

# no_outputs DIR: no --out or --summary in DIR (temporaries may be there).
no_outputs() {
  ! ls -A "$1" | grep -qE '^x\.(csv|sum)$'
}

# no_temporaries DIR: no temporary of the atomic writer in DIR.
no_temporaries() {
  ! ls -A "$1" | grep -q '\.tmp\.'
}

# rank0_said DIR PATTERN: rank 0's error line (a whole line matching the grep pattern)
# is in DIR/err, anywhere among mpirun's own output.
rank0_said() {
  grep -qx "humpdyn: error: $2" "$1/err"
}

# check_err DESC DIR COMMAND...: check, showing the run's stderr (DIR/err) on a failure.
check_err() {
  local desc=$1 dir=$2
  shift 2
  if "$@"; then
    pass "$desc"
  else
    fail "$desc" "stderr: $(tr '\n' '|' <"$dir/err" | head -c 2000)"
  fi
}

# worker_killed DESC DIR RANK PATTERN: the checks of a run whose worker RANK was
# SIGKILLed: mpirun reports it; either rank 0's line (PATTERN) is there and no temporary
# is left (rank 0 removes them before it writes the line), or rank 0 was SIGKILLed by
# mpirun before it got to the line (1 s after SIGTERM; a loaded machine) and only --out and
# --summary must be absent.
worker_killed() {
  local desc=$1 dir=$2 rank=$3 pattern=$4
  check_err "$desc: mpirun names rank $rank, killed" "$dir" \
    grep -qE "process rank $rank .*signal 9" "$dir/err"
  if rank0_said "$dir" "$pattern"; then
    pass "$desc: rank 0 says the run was stopped and how to go on"
    check "$desc: no --out, --summary or temporaries left" no_leftovers "$dir"
  else
    pass "$desc: rank 0 was ended by mpirun before its line (mpirun's report stands for it; left: $(ls -A "$dir" | tr '\n' ' '))"
    check "$desc: no --out or --summary left ($(ls -A "$dir" | tr '\n' ' '))" no_outputs "$dir"
  fi
}

# reaped PID: the process is gone, zombie included, within 10 s.
reaped() {
  for _ in $(seq 200); do
    [ -e "/proc/$1" ] || return 0
    sleep 0.05
  done
  return 1
}

# resumed DESC DIR HOW ARGS...: resume (HOW: "plain" or an -np count) and compare with the
# reference in $REF (x.csv, and x.sum: a bifurcation's --summary, a design's --shortlist).
resumed() {
  local desc=$1 dir=$2 how=$3 f
  shift 3
  local extra=() rc=0
  # A rank 0 that mpirun SIGKILLed can stay a zombie for a moment after mpirun exits (it
  # is reparented to init), and --resume leaves the temporaries of a pid that exists: wait
  # until the writer of a leftover temporary is reaped, as a later resume by hand would.
  for f in "$dir"/*.tmp.*; do
    [ -e "$f" ] && ! reaped "${f##*.}" && echo "note: pid ${f##*.} of $f not reaped in 10 s"
  done
  [ "$1" = bifurcation ] && extra=(--summary "$dir/x.sum")
  [ "$1" = design ] && extra=(--shortlist "$dir/x.sum")
  if [ "$how" = plain ]; then
    timeout "$LIMIT" "$HUMPDYN" "$@" --out "$dir/x.csv" "${extra[@]}" --resume \
      >"$dir/stdout2" 2>"$dir/err2" || rc=$?
  else
    timeout "$LIMIT" "${MPIRUN[@]}" -np "$how" "$HUMPDYN" "$@" --out "$dir/x.csv" "${extra[@]}" \
      --resume >"$dir/stdout2" 2>"$dir/err2" || rc=$?
  fi
  check "$desc: --resume ($how) exits 0 (got $rc: $(head -c 300 "$dir/err2"))" test "$rc" -eq 0
  check "$desc: --resume ($how) --out byte-identical" cmp "$dir/x.csv" "$REF/x.csv"
  if [ "${#extra[@]}" -gt 0 ]; then
    check "$desc: --resume ($how) ${extra[0]} byte-identical" cmp "$dir/x.sum" "$REF/x.sum"
  fi
  check "$desc: journal removed after the resume" test ! -e "$dir/x.csv.journal"
  if [ "$STALE_RESUME" -eq 1 ]; then
    check "$desc: no temporaries left after the resume" no_temporaries "$dir"
  fi
}

# common checks of a failed run
stopped() {
  local desc=$1 dir=$2
  check "$desc: the signal reached the rank while the run was on" test "$SENT" -eq 1
  check "$desc: stopped within ${LIMIT}s with a failure status (got $RUN_RC)" \
    bash -c "[ $RUN_RC -ne 0 ] && [ $RUN_RC -ne 124 ]"
  check "$desc: journal kept, with records" test -s "$dir/x.csv.journal"
}

reference() {
  new_case
  REF=$CASEDIR
  local extra=() rc=0
  [ "$1" = bifurcation ] && extra=(--summary "$REF/x.sum")
  [ "$1" = design ] && extra=(--shortlist "$REF/x.sum")
  "$HUMPDYN" "$@" --out "$REF/x.csv" "${extra[@]}" 2>"$REF/err" || rc=$?
  check "reference $1 exit 0" test "$rc" -eq 0
}

KEPT="the journal keeps the finished points: rerun with --resume"

# rank0_sigterm DESC KEPT ARGS...: rank 0 of `mpirun -np 3 humpdyn ARGS` gets SIGTERM (no
# deadline: mpirun ends the workers after rank 0 exits), so its checks are strict: its one
# error line ending in KEPT, no outputs or temporaries left; then a resume without mpirun
# must match $REF.
rank0_sigterm() {
  local desc=$1 kept=$2
  shift 2
  new_case
  local d=$CASEDIR extra=()
  [ "$1" = bifurcation ] && extra=(--summary "$d/x.sum")
  [ "$1" = design ] && extra=(--shortlist "$d/x.sum")
  failed_run TERM 0 "$d" -- -np 3 "$HUMPDYN" "$@" --out "$d/x.csv" "${extra[@]}"
  stopped "$desc" "$d"
  check_err "$desc: rank 0 says the run was stopped and how to go on" "$d" \
    rank0_said "$d" "the MPI run was stopped by SIGTERM (.*); $kept"
  check "$desc: one error line" test "$(grep -c '^humpdyn: error:' "$d/err")" -eq 1
  check "$desc: no --out, ${extra[0]:-second output} or temporaries left" no_leftovers "$d"
  resumed "$desc" "$d" plain "$@"
}

echo "# bifurcation: a worker killed (mpirun ends the job)"
reference "${BIF[@]}"
BIFREF=$REF
new_case
d=$CASEDIR
failed_run KILL 1 "$d" -- -np 3 "$HUMPDYN" "${BIF[@]}" --out "$d/x.csv" --summary "$d/x.sum"
stopped "worker SIGKILL" "$d"
worker_killed "worker SIGKILL" "$d" 1 "the MPI run was stopped by SIGTERM (.*); $KEPT"
cp "$d/x.csv.journal" "$d/keep.journal"
resumed "worker SIGKILL" "$d" 2 "${BIF[@]}"
cp "$d/keep.journal" "$d/x.csv.journal"
resumed "worker SIGKILL" "$d" plain "${BIF[@]}"

echo "# map: a worker killed in a later row, resumed without mpirun"
reference "${MAP[@]}"
MAPREF=$REF
new_case
d=$CASEDIR
failed_run KILL 2 "$d" -- -np 3 "$HUMPDYN" "${MAP[@]}" --out "$d/x.csv"
stopped "map, worker SIGKILL" "$d"
worker_killed "map, worker SIGKILL" "$d" 2 "the MPI run was stopped by SIGTERM (.*); $KEPT"
resumed "map, worker SIGKILL" "$d" plain "${MAP[@]}"

echo "# design: a worker killed, resumed with -np 2; rank 0 stopped by SIGTERM, resumed plain"
reference "${DESIGN[@]}"
new_case
d=$CASEDIR
failed_run KILL 1 "$d" -- -np 3 "$HUMPDYN" "${DESIGN[@]}" --out "$d/x.csv" --shortlist "$d/x.sum"
stopped "design, worker SIGKILL" "$d"
worker_killed "design, worker SIGKILL" "$d" 1 \
  "the MPI run was stopped by SIGTERM (.*); the journal keeps the finished candidates: rerun with --resume"
resumed "design, worker SIGKILL" "$d" 2 "${DESIGN[@]}"
rank0_sigterm "design, rank 0 SIGTERM" \
  "the journal keeps the finished candidates: rerun with --resume" "${DESIGN[@]}"

echo "# rank 0 killed"
REF=$BIFREF
new_case
d=$CASEDIR
failed_run KILL 0 "$d" -- -np 3 "$HUMPDYN" "${BIF[@]}" --out "$d/x.csv" --summary "$d/x.sum"
stopped "rank 0 SIGKILL" "$d"
check "rank 0 SIGKILL: no --out or --summary" bash -c "[ ! -e '$d/x.csv' ] && [ ! -e '$d/x.sum' ]"
resumed "rank 0 SIGKILL" "$d" 3 "${BIF[@]}"

echo "# rank 0 stopped by SIGTERM (no deadline: mpirun ends the workers after rank 0 exits)"
rank0_sigterm "rank 0 SIGTERM" "$KEPT" "${BIF[@]}"

echo "# a worker that hangs: rank 0's timeout (HUMPDYN_MPI_TIMEOUT)"
new_case
d=$CASEDIR
failed_run STOP 2 "$d" HUMPDYN_MPI_TIMEOUT=$HANG -- -np 3 "$HUMPDYN" "${BIF[@]}" --out "$d/x.csv" \
  --summary "$d/x.sum"
stopped "worker SIGSTOP" "$d"
check "worker SIGSTOP: exit 1 (got $RUN_RC)" test "$RUN_RC" -eq 1
check_err "worker SIGSTOP: rank 0 names rank 2" "$d" \
  rank0_said "$d" "MPI rank 2 stopped answering: no result for its chunk .*; $KEPT"
check "worker SIGSTOP: one error line" test "$(grep -c '^humpdyn: error:' "$d/err")" -eq 1
check "worker SIGSTOP: no --out, --summary or temporaries left" no_leftovers "$d"
if [ -n "$VICTIM" ] && ! gone "$VICTIM"; then
  fail "worker SIGSTOP: the stopped rank was not ended"
  kill -KILL "$VICTIM" 2>/dev/null
else
  pass "worker SIGSTOP: the job was aborted, the stopped rank with it"
fi
resumed "worker SIGSTOP" "$d" plain "${BIF[@]}"

echo "# a worker killed where the launcher does not end the job"
if ompi_info --all 2>/dev/null | grep -q orte_enable_recovery; then
  new_case
  d=$CASEDIR
  failed_run KILL 1 "$d" HUMPDYN_MPI_TIMEOUT=$HANG -- --mca orte_enable_recovery 1 -np 3 "$HUMPDYN" \
    "${BIF[@]}" --out "$d/x.csv" --summary "$d/x.sum"
  # (mpirun's own status is 0 here: with recovery on it ignores rank 0's MPI_Abort code)
  check "worker SIGKILL, recovery on: the signal reached the rank" test "$SENT" -eq 1
  check "worker SIGKILL, recovery on: stopped within ${LIMIT}s (got $RUN_RC)" test "$RUN_RC" -ne 124
  check_err "worker SIGKILL, recovery on: rank 0 names rank 1" "$d" \
    rank0_said "$d" "MPI rank 1 stopped answering: .*; $KEPT"
  check "worker SIGKILL, recovery on: no --out, --summary or temporaries left" no_leftovers "$d"
  check "worker SIGKILL, recovery on: journal kept" test -s "$d/x.csv.journal"
  resumed "worker SIGKILL, recovery on" "$d" 2 "${BIF[@]}"
else
  echo "(skipped: this mpirun has no orte_enable_recovery)"
fi

echo "# HUMPDYN_MPI_TIMEOUT and HUMPDYN_MPI_INIT checked; chunks of a long sweep"
new_case
d=$CASEDIR
rc=0
HUMPDYN_MPI_TIMEOUT=soon timeout "$LIMIT" "${MPIRUN[@]}" -np 2 "$HUMPDYN" "${BIF[@]}" \
  --out "$d/x.csv" >"$d/stdout" 2>"$d/err" || rc=$?
check "HUMPDYN_MPI_TIMEOUT=soon: exit 2 (got $rc)" test "$rc" -eq 2
check "HUMPDYN_MPI_TIMEOUT=soon: one error line naming it" \
  bash -c "[ \$(grep -c '^humpdyn: error:' '$d/err') -eq 1 ] &&
    grep -q '^humpdyn: error: HUMPDYN_MPI_TIMEOUT=soon: not a number of seconds' '$d/err'"
check "HUMPDYN_MPI_TIMEOUT=soon: nothing written" no_leftovers "$d"

rc=0
HUMPDYN_MPI_INIT=maybe "$HUMPDYN" "${BIF[@]}" --out "$d/x.csv" >"$d/stdout" 2>"$d/err" || rc=$?
check "HUMPDYN_MPI_INIT=maybe: exit 2, one line naming it (got $rc: $(cat "$d/err"))" \
  bash -c "[ $rc -eq 2 ] && [ \$(wc -l <'$d/err') -eq 1 ] &&
    grep -q '^humpdyn: error: HUMPDYN_MPI_INIT=maybe: must be 1' '$d/err'"

LONG=(bifurcation --param speed --from 40 --to 70 --points 2000 --transient 1 --record 1
  --threads 1 --quiet)
rc=0
"$HUMPDYN" "${LONG[@]}" --out "$d/ref.csv" 2>"$d/err" || rc=$?
check "long sweep: single process exit 0" test "$rc" -eq 0
rc=0
HUMPDYN_MPI_STATS=1 timeout "$LIMIT" "${MPIRUN[@]}" -np 3 "$HUMPDYN" "${LONG[@]}" \
  --out "$d/np3.csv" >"$d/stdout" 2>"$d/err" || rc=$?
check "long sweep: -np 3 exit 0 (got $rc)" test "$rc" -eq 0
check "long sweep: -np 3 --out byte-identical" cmp "$d/np3.csv" "$d/ref.csv"
stats=$(grep '^humpdyn: mpi stats:' "$d/err")
stat_of() { echo "$stats" | tr ' ' '\n' | awk -F= -v k="$1" '$1 == k { print $2 }'; }
check "long sweep: stats line ($stats)" test -n "$stats"
check "long sweep: all 2000 points came back in chunks" test "$(stat_of points)" = 2000
check "long sweep: chunks of at least 64 points but the last ($(stat_of chunk_max) max)" \
  bash -c "[ '$(stat_of chunk_max)' -ge 64 ] && [ '$(stat_of chunks)' -le $((2000 / 64 + 1)) ]"

finish
