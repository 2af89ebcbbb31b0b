#!/usr/bin/env bash
# mpi_scaling.sh - how humpdyn's MPI distribution (cli/mpi_run.h) scales, by hand (not run
# by ctest or `make bench`; docs/cluster.md shows its numbers):
#
#   bash bench/mpi_scaling.sh [HUMPDYN_BINARY]        (default: build/humpdyn)
#
# It measures, on one machine, with --threads 1 per rank:
#  1. the cost of one point of the workload (a single-process calibration run);
#  2. strong scaling: a fixed sweep (about STRONG_S seconds on one process) with no mpirun,
#     then mpirun -np 2 and -np 3 (rank 0 only hands out and writes: -np 2 is 1 worker);
#  3. weak scaling simulated by oversubscription: WEAK_S seconds of work per worker,
#     -np 2, 3, 5, 9 on however many cores there are (beyond the core count the ideal is
#     the core count: what this shows is the overhead, not more speed);
#  4. rank 0's cost per point (receive, decode, journal, CSV) on cheap points (--transient
#     1: the worker outruns rank 0), and the message size per point (hd_result_encode),
#     from HUMPDYN_MPI_STATS;
# and from 1 and 4 estimates 64 and 1024 ranks: the rate the workers produce, the
# messages and bytes per second rank 0 must absorb, and where rank 0 becomes the
# bottleneck. Everything is printed as markdown. Settings (environment):
#   STRONG_S (30)  WEAK_S (5)  EST_THREADS (32: threads per rank of the second estimate)
#   WORKLOAD       the sweep, default a speed bifurcation with --transient 500 --record 100
#   MPIRUN         default "mpirun --oversubscribe" (+ --allow-run-as-root as root)
set -euo pipefail

HUMPDYN=${1:-build/humpdyn}
[ -x "$HUMPDYN" ] || { echo "mpi_scaling.sh: $HUMPDYN is not an executable (build first)" >&2; exit 2; }
command -v mpirun >/dev/null || { echo "mpi_scaling.sh: mpirun not found" >&2; exit 2; }
ldd "$HUMPDYN" | grep -q libmpi || { echo "mpi_scaling.sh: $HUMPDYN was built without MPI" >&2; exit 2; }

STRONG_S=${STRONG_S:-30}
WEAK_S=${WEAK_S:-5}
EST_THREADS=${EST_THREADS:-32}
read -r -a WL <<<"${WORKLOAD:-bifurcation --param speed --from 40 --to 70 --transient 500 --record 100}"
if [ -n "${MPIRUN:-}" ]; then
  read -r -a MPI <<<"$MPIRUN"
else
  MPI=(mpirun --oversubscribe)
  [ "$(id -u)" = 0 ] && MPI+=(--allow-run-as-root)
fi
export OMPI_MCA_btl_vader_single_copy_mechanism=none
TMP=$(mktemp -d "${TMPDIR:-/tmp}/humpdyn-mpibench.XXXXXX")
trap 'rm -rf "$TMP"' EXIT

now() { date +%s.%N; }
calc() { awk "BEGIN { printf \"%.10g\", $1 }"; }
# show EXPR: for the tables, 3 significant digits (integers from 100 on)
show() {
  awk "BEGIN { x = $1; a = x < 0 ? -x : x
    if (a >= 100) printf \"%.0f\", x; else if (a >= 10) printf \"%.1f\", x; else printf \"%.3g\", x }"
}
# stat_of KEY: a field of the last HUMPDYN_MPI_STATS line in $TMP/err
stat_of() {
  grep '^humpdyn: mpi stats:' "$TMP/err" | tail -n 1 | tr ' ' '\n' | awk -F= -v k="$1" '$1 == k { print $2 }'
}

# run NP POINTS [EXTRA...]: one run (NP 1: no mpirun); wall seconds in $WALL
run() {
  local np=$1 pts=$2
  shift 2
  local t0 t1
  rm -f "$TMP/x.csv"
  t0=$(now)
  if [ "$np" -eq 1 ]; then
    "$HUMPDYN" "${WL[@]}" --points "$pts" --threads 1 --quiet --out "$TMP/x.csv" "$@" 2>"$TMP/err"
  else
    HUMPDYN_MPI_STATS=1 "${MPI[@]}" -np "$np" "$HUMPDYN" "${WL[@]}" --points "$pts" --threads 1 \
      --quiet --out "$TMP/x.csv" "$@" >/dev/null 2>"$TMP/err"
  fi
  t1=$(now)
  WALL=$(calc "$t1 - $t0")
}

cpu=$(awk -F': ' '/^model name/ { print $2; exit }' /proc/cpuinfo 2>/dev/null || echo unknown)
ncpu=$(nproc)
echo "## MPI scaling of humpdyn $("$HUMPDYN" --version | awk '{ print $2 }')"
echo
echo "Machine: $cpu, $ncpu logical CPUs, load average before the runs: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "($(mpirun --version 2>&1 | head -n 1)). Workload: \`humpdyn ${WL[*]} --threads 1\`."
echo

# 1. calibration
run 1 24
TP=$(calc "$WALL / 24")
echo "Calibration: $(show "$TP * 1000") ms per point on one core (24 points, $(show "$WALL") s)."
echo

# 2. strong scaling
P=$(calc "int($STRONG_S / $TP) < 48 ? 48 : int($STRONG_S / $TP)")
echo "### Strong scaling: $P points"
echo
echo "| ranks | workers | wall s | points/s | speedup | efficiency per rank | per worker |"
echo "| --- | --- | --- | --- | --- | --- | --- |"
T1=
for np in 1 2 3; do
  run "$np" "$P"
  [ -z "$T1" ] && T1=$WALL
  w=$((np > 1 ? np - 1 : 1))
  s=$(calc "$T1 / $WALL")
  echo "| $np$([ "$np" -eq 1 ] && echo " (no mpirun)") | $w | $(show "$WALL") | $(show "$P / $WALL") |" \
    "$(show "$s") | $(show "$s / $np") | $(show "$s / $w") |"
done
echo

# 3. weak scaling
PW=$(calc "int($WEAK_S / $TP) < 16 ? 16 : int($WEAK_S / $TP)")
echo "### Weak scaling by oversubscription: $PW points per worker on $ncpu CPUs"
echo
echo "| ranks | workers | points | wall s | points/s | ideal wall s | efficiency | chunks | chunk points min-max |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for np in 2 3 5 9; do
  w=$((np - 1))
  pts=$((PW * w))
  run "$np" "$pts"
  cores=$((w < ncpu ? w : ncpu))
  ideal=$(calc "$pts * $TP / $cores")
  echo "| $np | $w | $pts | $(show "$WALL") | $(show "$pts / $WALL") | $(show "$ideal") |" \
    "$(show "$ideal / $WALL") | $(stat_of chunks) | $(stat_of chunk_min)-$(stat_of chunk_max) |"
done
echo
echo "(ideal: the single-process cost per point over min(workers, CPUs) cores)"
echo

# 4. rank 0's cost per point, message sizes
run 2 4000 --transient 1
BPP=$(stat_of bytes_per_point)
EMIT=$(stat_of emit_us_per_point)
BUSY=$(stat_of master_busy_s)
NPTS=$(stat_of points)
CH=$(stat_of chunks)
MUS=$(calc "1e6 * $BUSY / $NPTS")
echo "### Rank 0"
echo
echo "Cheap points (--transient 1, -np 2, $NPTS points in $CH chunks, $(show "$WALL") s): rank 0 spent"
echo "$(show "$MUS") us per point busy (receive, bookkeeping, decode, journal, CSV), $EMIT us of it in"
echo "the command's callback and the journal. A result takes $BPP bytes of a chunk message"
echo "(hd_result_encode: the --record Poincare samples and PSP values, the final state, the"
echo "summary; and a 4-byte length); a chunk carries about 1 s of one worker's work"
echo "(CLI_MPI_TARGET_S), at most 8 MiB."
echo "Rank 0 can absorb about $(show "1e6 / $MUS") points/s."
echo

# 5. estimates
echo "### Estimates"
echo
echo "| ranks | threads per rank | workers | points/s produced | chunk points | messages/s to rank 0 | MB/s to rank 0 | rank 0 load | speedup over 1 core | efficiency per core |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for n in 64 1024; do
  for t in 1 "$EST_THREADS"; do
    w=$((n - 1))
    rate=$(calc "$w * $t / $TP")
    # the steady-state chunk of mpi_run.c: 1 s of work, within 8 MiB, at least 64 per thread
    chunk=$(awk -v t="$t" -v tp="$TP" -v b="$BPP" 'BEGIN { c = t / tp; m = 8388608 / b
      if (c > m) c = m; lo = 64 * t; if (c > lo) c -= c % lo; c = int(c); print c < 1 ? 1 : c }')
    cap=$(calc "1e6 / $MUS")
    load=$(calc "$rate / $cap")
    got=$(calc "$rate < $cap ? $rate : $cap")
    sp=$(calc "$got * $TP")
    echo "| $n | $t | $w | $(show "$rate") | $chunk | $(show "$rate / $chunk") |" \
      "$(show "$rate * $BPP / 1e6") | $(show "100 * $load")% |" \
      "$(show "$sp") | $(show "$sp / ($n * $t)") |"
  done
done
echo
echo "Rank 0 becomes the bottleneck at about $(show "1e6 / $MUS * $TP") worker cores"
echo "(= rank 0's points/s x the time of one point on one core); beyond that more ranks add no"
echo "speed. Estimates assume the cost per point measured here, no network limit and"
echo "rank 0 alone on its core."
