#!/usr/bin/env bash
# fuzz/run.sh - run the libFuzzer targets built by `make fuzz` (build-fuzz/fuzz/fuzz_*).
#
#   bash fuzz/run.sh [SECONDS [TARGET...]]     (default 60 s each; ini args params)
#   FUZZ_PARALLEL=1 bash fuzz/run.sh ...       all targets at once (CI: one minute in all)
#
# Each target runs from fuzz/corpus/<target> and fuzz/regressions/<target>, with the
# dictionary fuzz/<target>.dict when there is one; the inputs it finds go to
# build-fuzz/corpus/<target> (kept between runs), a crash, leak, timeout or UB report to
# build-fuzz/crashes/<target>-*. Exits 1 if any target failed; its log is
# build-fuzz/logs/<target>.log. Run from anywhere; paths are from the repository root.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(ini args params)
build=${FUZZ_BUILD:-build-fuzz}
mkdir -p "$build/crashes" "$build/logs"

run_one() {
  local t=$1 bin=$build/fuzz/fuzz_$1 log=$build/logs/$1.log dict=()
  mkdir -p "$build/corpus/$t"
  [ -f "fuzz/$t.dict" ] && dict=(-dict="fuzz/$t.dict")
  # -close_fd_mask=3: the CLI's own stdout/stderr are noise here (fuzz_args captures
  # what it checks); libFuzzer's and the sanitizers' reports still come through.
  "$bin" -max_total_time="$seconds" -timeout=5 -rss_limit_mb=2048 -print_final_stats=1 \
    "${dict[@]}" -close_fd_mask=3 -artifact_prefix="$build/crashes/$t-" \
    "$build/corpus/$t" "fuzz/corpus/$t" "fuzz/regressions/$t" >"$log" 2>&1
}

report() {
  local t=$1 rc=$2 log=$build/logs/$1.log
  if [ "$rc" -eq 0 ]; then
    echo "fuzz: $t ok: $(grep -E '^#[0-9]+.*DONE' "$log" | tail -n 1)"
  else
    echo "fuzz: $t FAILED (exit $rc); the report, from $log:" >&2
    grep -vE '^#[0-9]+' "$log" | tail -n 40 >&2
  fi
}

for t in "${targets[@]}"; do
  if [ ! -x "$build/fuzz/fuzz_$t" ]; then
    echo "fuzz: $build/fuzz/fuzz_$t is not built (make fuzz)" >&2
    exit 1
  fi
done
status=0
if [ "${FUZZ_PARALLEL:-0}" = 1 ]; then
  echo "fuzz: ${targets[*]} at once, $seconds s"
  pids=()
  for t in "${targets[@]}"; do
    run_one "$t" &
    pids+=($!)
  done
  for i in "${!targets[@]}"; do
    rc=0
    wait "${pids[$i]}" || rc=$?
    report "${targets[$i]}" "$rc"
    [ "$rc" -eq 0 ] || status=1
  done
else
  for t in "${targets[@]}"; do
    echo "fuzz: $t for $seconds s (log $build/logs/$t.log)"
    rc=0
    run_one "$t" || rc=$?
    report "$t" "$rc"
    [ "$rc" -eq 0 ] || status=1
  done
fi
exit $status
