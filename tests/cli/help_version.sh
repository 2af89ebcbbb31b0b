#!/usr/bin/env bash
# help_version.sh - `humpdyn --help`, `humpdyn CMD --help` for every command and
# `humpdyn --version` exit 0, print to stdout only, and say what they should.
source "$(dirname "$0")/lib.bash"

d=$TMPROOT
commands=(info simulate poincare phase psp)

rc=0
"$HUMPDYN" --version >"$d/out" 2>"$d/err" || rc=$?
check "--version exits 0" test "$rc" -eq 0
check "--version prints 'humpdyn X.Y.Z'" grep -qE '^humpdyn [0-9]+\.[0-9]+\.[0-9]+$' "$d/out"
check "--version writes nothing to stderr" test ! -s "$d/err"

rc=0
"$HUMPDYN" --help >"$d/out" 2>"$d/err" || rc=$?
check "--help exits 0" test "$rc" -eq 0
check "--help writes nothing to stderr" test ! -s "$d/err"
for c in "${commands[@]}"; do
  check "--help lists '$c'" grep -qE "^  $c " "$d/out"
done

for c in "${commands[@]}"; do
  for h in --help -h; do
    rc=0
    "$HUMPDYN" "$c" "$h" >"$d/out" 2>"$d/err" || rc=$?
    check "$c $h exits 0" test "$rc" -eq 0
  done
  check "$c --help: usage line" grep -qx "usage: humpdyn $c \[OPTIONS\]" "$d/out"
  check "$c --help: nothing on stderr" test ! -s "$d/err"
  for o in --speed --height --width --gap --duty --keep --xr-rate --config --set --method \
           --rtol --atol --steps-per-period --transient --record --phase --threads --out \
           --json --quiet; do
    check "$c --help lists $o" grep -qE -- "^  $o( |\$)" "$d/out"
  done
  check "$c --help shows defaults" grep -qE -- "--speed KMH .*km/h \(default 50\)" "$d/out"
  check "$c --help lists config keys" grep -qE "^  vehicle\.ms " "$d/out"
  # --help wins over other arguments, even bad ones
  rc=0
  "$HUMPDYN" "$c" --speed -3 --help >/dev/null 2>&1 || rc=$?
  check "$c --speed -3 --help exits 0" test "$rc" -eq 0
done

"$HUMPDYN" simulate --help >"$d/out"
check "simulate --help: columns" grep -q "t,x_s,v_s,x_u,v_u,x_r,a_s" "$d/out"
check "simulate --help: samples default 50" grep -qE -- "--samples-per-period N .*\(default 50\)" "$d/out"
check "simulate --help: --plot" grep -qE -- "^  --plot FILE" "$d/out"
"$HUMPDYN" phase --help >"$d/out"
check "phase --help: samples default 200" grep -qE -- "--samples-per-period N .*\(default 200\)" "$d/out"
"$HUMPDYN" poincare --help >"$d/out"
check "poincare --help: columns" grep -q "k,t,x_s,v_s,x_u,v_u" "$d/out"
check "poincare --help: no --samples-per-period" bash -c "! grep -q -- --samples-per-period '$d/out'"
"$HUMPDYN" psp --help >"$d/out"
check "psp --help: columns" grep -q "k,psp" "$d/out"
"$HUMPDYN" info --help >"$d/out"
check "info --help: columns" grep -q "key,value" "$d/out"
check "info --help: no --plot" bash -c "! grep -q -- '--plot' '$d/out'"

finish
