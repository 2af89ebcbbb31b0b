#!/usr/bin/env bash
# mpi_scaling.sh - how humpdyn's MPI distribution (cli/runner/mpi_run.h) scales, by hand (not run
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
#  6. `design`: strong (1, 2, 3 ranks) and weak (2, 3, 5, 9 ranks) scaling of a search
#     whose candidates go out over the ranks (DESIGN_WORKLOAD, --width-points varied);
# and from 1 and 4 estimates 64 and 1024 ranks: the rate the workers produce, the
# messages and bytes per second rank 0 must absorb, and where rank 0 becomes the
# bottleneck. Everything is printed as markdown. Settings (environment):
#   STRONG_S (30)  WEAK_S (5)  EST_THREADS (32: threads per rank of the second estimate)
#   CAL_POINTS (640: points of the calibration run)
#   DESIGN_WORKLOAD  default "design --duty-points 2 --height-points 2" (4 candidates per
#                  --width-points)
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
CAL_POINTS=${CAL_POINTS:-640}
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

# 1. calibration (enough points to fill the batched engine's blocks of 64 lanes)
run 1 "$CAL_POINTS"
TP=$(calc "$WALL / $CAL_POINTS")
echo "Calibration: $(show "$TP * 1000") ms per point on one core ($CAL_POINTS points, $(show "$WALL") s)."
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

# 4. rank 0's cost per point and the message sizes, for the workload (with --transient 1:
# the same output per point, computed faster) and for a map row (one class per point)
echo "### Rank 0"
echo
echo "Rank 0 receives, decodes, journals and writes every result; its CPU time per point while"
echo "it handles messages (HUMPDYN_MPI_STATS; not the time it waits), with -np 2. A result's bytes"
echo "in a chunk message: hd_result_encode (the --record Poincare samples and PSP values, the"
echo "final state, the summary) and a 4-byte length; a chunk carries about 1 s of one"
echo "worker's work (CLI_MPI_TARGET_S), at least 64 points per thread, at most 8 MiB."
echo
echo "| workload | ms per point (1 core) | points | chunks | bytes per point | rank 0 CPU us per point | of it in the callback + journal | rank 0 absorbs points/s |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- |"
# rank0 NAME TP NP_POINTS ARGS...: one -np 2 run; sets R0_US R0_BPP
rank0() {
  local name=$1 tp=$2 pts=$3
  shift 3
  local saved=("${WL[@]}")
  WL=("$@")
  run 2 "$pts"
  WL=("${saved[@]}")
  R0_BPP=$(stat_of bytes_per_point)
  R0_US=$(stat_of busy_cpu_us_per_point)
  echo "| $name | $(show "$tp * 1000") | $(stat_of points) | $(stat_of chunks) | $(show "$R0_BPP") |" \
    "$(show "$R0_US") | $(show "$(stat_of emit_cpu_us_per_point)") | $(show "1e6 / $R0_US") |"
}
rank0 "\`${WL[0]}\` --record as above" "$TP" 1000 "${WL[@]}" --transient 1
BIF_US=$R0_US BIF_BPP=$R0_BPP
read -r -a MAPWL <<<"${MAP_WORKLOAD:-map --points2 1}"
saved=("${WL[@]}")
WL=("${MAPWL[@]}")
run 1 8
WL=("${saved[@]}")
TPM=$(calc "$WALL / 8")
rank0 "\`${MAPWL[*]}\` (defaults: --record 500, classification)" "$TPM" 48 "${MAPWL[@]}"
MAP_US=$R0_US MAP_BPP=$R0_BPP
echo

# 5. estimates
echo "### Estimates for 64 and 1024 ranks"
echo
echo "| workload | ranks | threads per rank | points/s the workers produce | chunk points | messages/s to rank 0 | MB/s to rank 0 | rank 0 load | speedup over 1 core | efficiency per core |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
# estimate NAME TP US BPP
estimate() {
  local name=$1 tp=$2 us=$3 bpp=$4 n t w rate chunk cap got sp
  for n in 64 1024; do
    for t in 1 "$EST_THREADS"; do
      w=$((n - 1))
      rate=$(calc "$w * $t / $tp")
      # the steady-state chunk of mpi_run.c: 1 s of work, within 8 MiB, >= 64 per thread
      chunk=$(awk -v t="$t" -v tp="$tp" -v b="$bpp" 'BEGIN { lo = 64 * t; c = t / tp
        if (c < lo) c = lo; m = 8388608 / b; if (c > m) c = m; c = int(c)
        if (c > lo) c -= c % lo; print c < 1 ? 1 : c }')
      cap=$(calc "1e6 / $us")
      got=$(calc "$rate < $cap ? $rate : $cap")
      sp=$(calc "$got * $tp")
      echo "| $name | $n | $t | $(show "$rate") | $chunk | $(show "$rate / $chunk") |" \
        "$(show "$rate * $bpp / 1e6") | $(show "100 * $rate / $cap")% | $(show "$sp") |" \
        "$(show "$sp / ($n * $t)") |"
    done
  done
}
estimate "${WL[0]}" "$TP" "$BIF_US" "$BIF_BPP"
estimate "${MAPWL[0]}" "$TPM" "$MAP_US" "$MAP_BPP"
echo
echo "Rank 0 becomes the bottleneck at about $(show "1e6 / $BIF_US * $TP") worker cores for the"
echo "${WL[0]} and $(show "1e6 / $MAP_US * $TPM") for the ${MAPWL[0]} (worker cores at which rank 0"
echo "saturates = rank 0's points/s x the time of one point on"
echo "one core; beyond that more ranks add no speed (a load above 100 % means the run goes at"
echo "rank 0's pace). The estimates take the costs measured here and assume no network limit"
echo "and rank 0 alone on its core; a map distributes row by row (one call per --param2 value,"
echo "each ending when its slowest chunk is back), so its rows should be long against"
echo "workers x chunk points."

# 6. design: candidates over the ranks
read -r -a DWL <<<"${DESIGN_WORKLOAD:-design --duty-points 2 --height-points 2}"
# drun NP WIDTH_POINTS: one design run; wall seconds in $WALL
drun() {
  local np=$1 wp=$2 t0 t1
  rm -f "$TMP/d.csv"
  t0=$(now)
  if [ "$np" -eq 1 ]; then
    "$HUMPDYN" "${DWL[@]}" --width-points "$wp" --threads 1 --quiet --out "$TMP/d.csv" 2>"$TMP/err"
  else
    HUMPDYN_MPI_STATS=1 "${MPI[@]}" -np "$np" "$HUMPDYN" "${DWL[@]}" --width-points "$wp" \
      --threads 1 --quiet --out "$TMP/d.csv" >/dev/null 2>"$TMP/err"
  fi
  t1=$(now)
  WALL=$(calc "$t1 - $t0")
}
drun 1 2
PER_W=$(( $(wc -l <"$TMP/d.csv") / 2 )) # candidates per --width-points (the CSV has a header)
TD=$(calc "$WALL / (2 * $PER_W)")
echo "### design: \`humpdyn ${DWL[*]} --width-points N --threads 1\`"
echo
echo "Calibration: $(show "$TD") s per candidate on one core ($((2 * PER_W)) candidates, $(show "$WALL") s)."
echo
WPS=$(calc "int($STRONG_S / $TD / $PER_W) < 4 ? 4 : int($STRONG_S / $TD / $PER_W)")
echo "Strong scaling, $((WPS * PER_W)) candidates:"
echo
echo "| ranks | workers | wall s | candidates/s | speedup | efficiency per rank | per worker | chunks |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- |"
T1=
for np in 1 2 3; do
  drun "$np" "$WPS"
  [ -z "$T1" ] && T1=$WALL
  w=$((np > 1 ? np - 1 : 1))
  s=$(calc "$T1 / $WALL")
  echo "| $np$([ "$np" -eq 1 ] && echo " (no mpirun)") | $w | $(show "$WALL") |" \
    "$(show "$WPS * $PER_W / $WALL") | $(show "$s") | $(show "$s / $np") | $(show "$s / $w") |" \
    "$([ "$np" -gt 1 ] && stat_of chunks || echo -) |"
done
echo
WPW=$(calc "int($WEAK_S / $TD / $PER_W) < 1 ? 1 : int($WEAK_S / $TD / $PER_W)")
echo "Weak scaling by oversubscription, $((WPW * PER_W)) candidates per worker on $ncpu CPUs:"
echo
echo "| ranks | workers | candidates | wall s | ideal wall s | efficiency | chunks | chunk candidates min-max | bytes per candidate |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for np in 2 3 5 9; do
  w=$((np - 1))
  run_w=$((WPW * w))
  drun "$np" "$run_w"
  cores=$((w < ncpu ? w : ncpu))
  ideal=$(calc "$run_w * $PER_W * $TD / $cores")
  echo "| $np | $w | $((run_w * PER_W)) | $(show "$WALL") | $(show "$ideal") |" \
    "$(show "$ideal / $WALL") | $(stat_of chunks) | $(stat_of chunk_min)-$(stat_of chunk_max) |" \
    "$(show "$(stat_of bytes_per_point)") |"
done
echo
D_US=$(stat_of busy_cpu_us_per_point)
echo "A candidate is about $(show "$TD") s of one core's work and $(stat_of bytes_per_point) bytes"
echo "on the wire (one CSV row and a journal record at rank 0, which spends $(show "$D_US") us of CPU"
echo "per candidate in the last run: it saturates at about $(show "1e6 / $D_US * $TD") worker cores)."
echo "The limit of a design search is its number of candidates: a chunk is at least one"
echo "candidate, so with fewer candidates than worker ranks, ranks idle."
