# lib.bash - helpers sourced by the bench/*.sh scripts (not a benchmark itself).
#   now_ms            the wall clock, milliseconds
#   run_ms CMD...     the wall milliseconds of one run of CMD (its output discarded)
#   median3 A B C     the median of three numbers
now_ms() { date +%s%3N; }
run_ms() {
  local t0 t1
  t0=$(now_ms)
  "$@" >/dev/null 2>&1
  t1=$(now_ms)
  echo $((t1 - t0))
}
median3() { printf '%s\n' "$@" | sort -n | sed -n 2p; }
