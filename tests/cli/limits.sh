#!/usr/bin/env bash
# limits.sh - input limits give one clear error (exit 2) and no output file: INI line
# length, config size, NUL bytes, --set and --config counts, the estimated --out size of
# simulate and phase (refused above 2 GiB unless --force); and error lines stay one line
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
# --force lets the size pass: the run then starts (and is stopped at once here by a bad
# --out directory, exit 1, so that nothing big is ever written).
new_case
rc=0
"$HUMPDYN" simulate --transient 1e7 --record 1e7 --samples-per-period 1e5 --force --quiet \
  --out "$CASEDIR/no/such/dir/x.csv" >"$CASEDIR/out" 2>"$CASEDIR/err" || rc=$?
check "--force passes the size check (then fails on --out, exit 1)" test "$rc" -eq 1
check "... with an --out message" grep -q -- "--out" "$CASEDIR/err"
new_case
check "a normal simulate is under the limit" \
  "$HUMPDYN" simulate --transient 2 --record 1 --samples-per-period 10 --quiet --out "$CASEDIR/x.csv"
check "--force in simulate --help" bash -c "'$HUMPDYN' simulate --help | grep -q -- '--force'"
check "--force in info --help" bash -c "'$HUMPDYN' info --help | grep -q -- '--force'"
expect_error_msg 2 "--force takes no value" "--force takes no value" info --force=1

echo "# a newline inside a value still gives one error line"
expect_error_msg 2 "newline in --set value" "vehicle.ms=3\\\\n4" info --set $'vehicle.ms=3\n4'
expect_error_msg 2 "newline in --speed" "--speed: '4\\\\r\\\\n0' is not a number" info --speed $'4\r\n0'
expect_error 2 "newline in a --config path" info --config $'no\nsuch.ini'

finish
