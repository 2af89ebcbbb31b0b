#!/usr/bin/env bash
# limits.sh - input limits give one clear error (exit 2) and no output file: INI line
# length, config size, NUL bytes, --set and --config counts, the estimated --out size of
# simulate and phase (refused above 2 GiB unless --force), the sizes of the sweeps
# (bifurcation, map, comfort, regions, design: the 2 GiB cap, the file size limit, the
# memory; counts at the largest settings do not overflow); and error lines stay one line
# when a value holds a newline.
source "$(dirname "$0")/lib.bash"

cfg=$TMPROOT/cfg
mkdir -p "$cfg"

echo "# INI files: line length, size, NUL bytes"
{ printf '[vehicle]\nms = 300 ; '; head -c 5000 /dev/zero | tr '\0' x; printf '\n'; } >"$cfg/long.ini"
expect_error_msg 2 "INI line over 4096 characters" "long.ini:2: line longer than 4096 characters" \
  info --config "$cfg/long.ini"
# A comment that crosses inih's 200-character buffer must not leak into the next "line":
# 'mu = 7' sits right after the cut, and used to set mu.
{ printf '[vehicle]\nms = 300 ;'; head -c 189 /dev/zero | tr '\0' x; printf 'mu = 7\n'; } >"$cfg/split.ini"
new_case
"$HUMPDYN" info --config "$cfg/split.ini" --out "$CASEDIR/x.csv" 2>"$CASEDIR/err"
check "a long comment is only a comment (exit 0)" test -s "$CASEDIR/x.csv"
check "a long comment does not set mu" test "$(csv_value "$CASEDIR/x.csv" vehicle.mu)" = 30
check "... and ms is still read" test "$(csv_value "$CASEDIR/x.csv" vehicle.ms)" = 300
{ printf '[vehicle]\nms = 3'; head -c 300 /dev/zero | tr '\0' 0; printf '\n'; } >"$cfg/longval.ini"
expect_error_msg 2 "a value too long for the INI reader" "longval.ini:2: line of 306 characters" \
  info --config "$cfg/longval.ini"
{ printf '[run]\nspeed_kmh = 40\n'; for i in $(seq 1 40000); do printf '; padding line %05d ..........\n' "$i"; done; } >"$cfg/big.ini"
expect_error_msg 2 "config file over 1 MiB" "big.ini: larger than 1048576 bytes" info --config "$cfg/big.ini"
printf '[vehicle]\nms = 3\0000\n' >"$cfg/nul.ini"
expect_error_msg 2 "a NUL byte in the config" "nul.ini:2: a NUL byte" info --config "$cfg/nul.ini"
expect_error_msg 2 "--config /dev/zero" "/dev/zero:1: (a NUL byte|line longer)" info --config /dev/zero
# Line numbers count physical lines, long ones too.
{ printf '[vehicle]\n; '; head -c 300 /dev/zero | tr '\0' x; printf '\nms = -1\n'; } >"$cfg/lineno.ini"
expect_error_msg 2 "line number after a long comment" "lineno.ini:3: \[vehicle\] ms = -1" \
  info --config "$cfg/lineno.ini"

echo "# repeated options"
sets=()
for i in $(seq 1 257); do sets+=(--set vehicle.ms=300); done
expect_error_msg 2 "--set 257 times" "--set given 257 times: at most 256" info "${sets[@]}"
new_case
check "--set 256 times is fine" "$HUMPDYN" info "${sets[@]:2}" --out "$CASEDIR/x.csv"
printf '[run]\nrecord = 5\n' >"$cfg/ok.ini"
configs=()
for i in $(seq 1 65); do configs+=(--config "$cfg/ok.ini"); done
expect_error_msg 2 "--config 65 times" "--config given 65 times: at most 64" info "${configs[@]}"

echo "# run sizes: the --out estimate, before anything runs"
expect_error_msg 2 "simulate over 2 GiB" \
  "simulate would write about .* GB to --out .*more than the limit of 2 GiB.*--force" \
  simulate --transient 1e7 --record 1e7 --samples-per-period 1e5
expect_error_msg 2 "simulate just over 2 GiB" "simulate would write" \
  simulate --transient 0 --record 200000 --samples-per-period 100
expect_error_msg 2 "phase over 2 GiB" "phase would write about .* GB" \
  phase --record 1e7 --samples-per-period 1e4
expect_error_msg 2 "the size check comes from a config too" "simulate would write" \
  simulate --set run.record=1e7 --set run.samples_per_period=1e5
# --force lets the size pass: the output paths are checked next (and a bad --out directory
# is refused here, exit 2 naming --out, so that nothing big is ever written).
new_case
rc=0
"$HUMPDYN" simulate --transient 1e7 --record 1e7 --samples-per-period 1e5 --force --quiet \
  --out "$CASEDIR/no/such/dir/x.csv" >"$CASEDIR/out" 2>"$CASEDIR/err" || rc=$?
check "--force passes the size check (then fails on --out, exit 2)" test "$rc" -eq 2
check "... with an --out message" grep -q -- "--out .*cannot create" "$CASEDIR/err"
new_case
check "a normal simulate is under the limit" \
  "$HUMPDYN" simulate --transient 2 --record 1 --samples-per-period 10 --quiet --out "$CASEDIR/x.csv"
check "--force in simulate --help" bash -c "'$HUMPDYN' simulate --help | grep -q -- '--force'"
check "--force in info --help" bash -c "'$HUMPDYN' info --help | grep -q -- '--force'"
expect_error_msg 2 "--force takes no value" "--force takes no value" info --force=1

echo "# sweep sizes: --out, --summary, the journal and the memory, estimated before the run"
# bifurcation writes points x record rows: 1e4 x 1e4 = 1e8 rows of 6 columns, 13.2 GB
expect_error_msg 2 "bifurcation over 2 GiB" \
  "bifurcation would write about 13.2 GB to --out \(100000000 rows of 6 columns\), more than the limit of 2 GiB: lower --points or --record, or give --force" \
  bifurcation --points 1e4 --record 1e4
# the largest sweep the settings allow: its counts must not wrap (1e14 rows, 1e12 points)
expect_error_msg 2 "bifurcation at the largest sizes: no overflow" \
  "about 1.32e\+07 GB to --out \(100000000000000 rows of 6 columns\)" \
  bifurcation --points 1e7 --record 1e7
# a map row: value1,value2,motion,period,lyapunov,valid,valid_reason,outside_fraction, 8
# columns of 22 bytes each: 1e12 rows x 8 x 22 B = 1.76e14 B, 2e7 rows 3.52 GB
expect_error_msg 2 "map at the largest sizes: no overflow" \
  "map would write about 1.76e\+05 GB to --out \(1000000000000 rows of 8 columns\)" \
  map --points 1e7 --points2 1e5
expect_error_msg 2 "map over 2 GiB" "map would write about 3.52 GB to --out \(20000000 rows of 8 columns\)" \
  map --points 2e4 --points2 1000
# 500 points x 1e4 periods is 0.66 GB; follow both and one --compare make it 4 x, 8 columns
expect_error_msg 2 "bifurcation: directions and --compare multiply the rows" \
  "about 3.52 GB to --out \(20000000 rows of 8 columns\)" \
  bifurcation --points 500 --record 1e4 --mode follow --direction both --compare height=6
new_case
rc=0
"$HUMPDYN" bifurcation --points 500 --record 1e4 --quiet --out "$CASEDIR/no/such/dir/x.csv" \
  >"$CASEDIR/out" 2>"$CASEDIR/err" || rc=$?
check "... while the same sweep one way, one configuration, passes (then fails on --out, exit 2)" \
  bash -c "[ $rc -eq 2 ] && grep -q -- '--out .*cannot create' '$CASEDIR/err'"
# a comfort sweep row: value,a_rms,vs_db,a_w,vdv,crest,vdv_exposure,exposure_s,
# comfort_category,valid,valid_reason,outside_fraction and direction, 13 columns; both
# directions over 1e7 points are 2e7 rows: 2e7 x 13 x 22 B = 5.72 GB
expect_error_msg 2 "comfort sweep over 2 GiB" \
  "comfort would write about 5.72 GB to --out \(20000000 rows of 13 columns\)" \
  comfort --param speed --from 40 --to 70 --points 1e7 --record 1 --mode follow --direction both
# memory: results and comfort windows of 1e7 periods on 64 workers
expect_error_msg 2 "comfort sweep that would not fit in memory" \
  "comfort would hold about .* GB in memory \(.* workers with comfort windows\), more than the .* of memory of this machine: lower --record or --threads, or give --force" \
  comfort --param speed --from 1 --to 2 --points 2 --record 1e7 --threads 64 --out -
# The largest --record (R = 1e7) and --threads (1024): 1026 workers (the threads and the two
# follow chains), each classifying R periods, counted by hand from the buffers chaos.h
# documents: samples 4 R, series R, settling window 4 R (max(R, 2 x 64 + 8)), the 0-1
# test's p and q 2 (R + 1) and its 100 frequencies, 8 bytes each, plus the 64 KiB the
# estimate allows a worker for its solvers; the 4098 results of one period (a few hundred
# bytes each) and the workspace structs add under 3 MB, below the third digit. Skipped on a
# machine that has that much memory.
mem_gb=$(awk 'BEGIN { R = 1e7; w = 1024 + 2
  printf "%.3g", w * (8 * (4 * R + R + 4 * R + 2 * (R + 1) + 100) + 65536) / 1e9 }')
mem_kb=$(awk '/^MemTotal:/ { print $2 }' /proc/meminfo 2>/dev/null || echo 0)
if awk -v kb="${mem_kb:-0}" -v gb="$mem_gb" 'BEGIN { exit !(kb * 1024 < gb * 1e9) }'; then
  expect_error_msg 2 "regions that would not fit in memory (${mem_gb} GB by hand)" \
    "regions would hold about $mem_gb GB in memory" \
    regions --param speed --from 40 --to 70 --points 4 --record 1e7 --threads 1024 --out -
  expect_error_msg 2 "map that would not fit in memory (${mem_gb} GB by hand)" \
    "map would hold about $mem_gb GB in memory" \
    map --points 2 --points2 2 --record 1e7 --threads 1024 --out -
fi
# --force skips the estimates (the bad --out is then refused, exit 2, before any work)
new_case
rc=0
"$HUMPDYN" bifurcation --points 1e4 --record 1e4 --force --quiet \
  --out "$CASEDIR/no/such/dir/x.csv" >"$CASEDIR/out" 2>"$CASEDIR/err" || rc=$?
check "bifurcation --force passes the size check (then fails on --out, exit 2)" test "$rc" -eq 2
check "... with an --out message" grep -q -- "--out .*cannot create" "$CASEDIR/err"

# a humpdyn under a file size limit of 2 KiB (ulimit -f counts 1024-byte blocks)
LIMITED=$TMPROOT/humpdyn-ulimit-f-2
printf '#!/usr/bin/env bash\nulimit -f 2 || exit 99\nexec "%s" "$@"\n' "$HUMPDYN" >"$LIMITED"
chmod +x "$LIMITED"
HUMPDYN=$LIMITED expect_error_msg 2 "bifurcation under a file size limit" \
  "bifurcation would write about 1.32 MB to --out, more than the file size limit \(ulimit -f\) of 2.05 kB" \
  bifurcation --points 100 --record 100 --transient 1e6
echo "# design sizes"
# design has no --json: run it by hand (design_refused DESC PATTERN ARGS...; $DESIGN_BIN
# runs instead of $HUMPDYN when set)
design_refused() {
  local desc=$1 pattern=$2
  shift 2
  new_case
  local rc=0
  "${DESIGN_BIN:-$HUMPDYN}" design "$@" --out "$CASEDIR/x.csv" >"$CASEDIR/out" 2>"$CASEDIR/err" ||
    rc=$?
  check "$desc: exit 2 (got $rc)" test "$rc" -eq 2
  check "$desc: one line matching /$pattern/ ($(head -c 300 "$CASEDIR/err"))" \
    bash -c "[ \$(wc -l <'$CASEDIR/err') -eq 1 ] && grep -qE -- '^humpdyn: error: $pattern' '$CASEDIR/err'"
  check "$desc: no file left" test -z "$(ls -A "$CASEDIR" | grep -vx 'out\|err')"
}
design_refused "design over 1e6 candidates" "design: 1030301 candidates: at most 1000000" \
  --width-points 101 --duty-points 101 --height-points 101
design_refused "design that would not fit in memory" \
  "design would hold about .* GB in memory \(1 candidates, .* results of 10000000 periods" \
  --width-points 1 --duty-points 1 --height-points 1 --window-points 1000 --record 1e7
# (the refusal comes before any candidate is computed: 1000 of them would take minutes)
DESIGN_BIN=$LIMITED design_refused "design under a file size limit" \
  "design would write about 374 kB to --out, more than the file size limit \(ulimit -f\) of 2.05 kB" \
  --width-points 10 --duty-points 10 --height-points 10

echo "# a newline inside a value still gives one error line"
expect_error_msg 2 "newline in --set value" "vehicle.ms=3\\\\n4" info --set $'vehicle.ms=3\n4'
expect_error_msg 2 "newline in --speed" "--speed: '4\\\\r\\\\n0' is not a number" info --speed $'4\r\n0'
expect_error 2 "newline in a --config path" info --config $'no\nsuch.ini'

finish
