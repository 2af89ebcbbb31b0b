#!/usr/bin/env bash
# outfile.sh - outputs that are not plain new files: a FIFO is written in place (renaming
# a temporary onto it would replace the node, as it would /dev/null), a symbolic link is
# followed (its target gets the data, the link stays). And the sweeps (bifurcation, map,
# design) against resources that fail: --out a directory, in a directory that cannot be
# written, a full device (/dev/full), a file size limit (ulimit -f), a small file system
# (tmpfs, when this user may mount one): exit 2 for an output refused before the work, exit
# 1 for a failure while writing, with one "humpdyn: error:" line, never a partial --out or a temporary; a run stopped by
# a full disk resumes (--resume) once there is room, byte-identical.
source "$(dirname "$0")/lib.bash"

MOUNTS=()
cleanup() {
  for m in "${MOUNTS[@]}"; do umount "$m" 2>/dev/null; done
  rm -rf "$TMPROOT"
}
trap cleanup EXIT

d=$TMPROOT
mkfifo "$d/fifo"
cat "$d/fifo" >"$d/fifo.out" &
reader=$!
rc=0
"$HUMPDYN" info --out "$d/fifo" || rc=$?
wait "$reader"
check "--out FIFO: exit 0" test "$rc" -eq 0
check "--out FIFO: still a FIFO" test -p "$d/fifo"
check "--out FIFO: the rows went through it" test "$(head -n 1 "$d/fifo.out")" = "key,value"
check "--out FIFO: no temporary left" test -z "$(ls -A "$d" | grep '\.tmp\.' || true)"

echo old >"$d/target.csv"
ln -s target.csv "$d/link.csv"
"$HUMPDYN" info --out "$d/link.csv"
check "--out symlink: still a link" test -L "$d/link.csv"
check "--out symlink: the target holds the rows" test "$(head -n 1 "$d/target.csv")" = "key,value"
check "--out symlink: no temporary left" test -z "$(ls -A "$d" | grep '\.tmp\.' || true)"

echo "# sweeps against resources that fail"
BIF=(bifurcation --points 8 --transient 20 --record 50 --threads 2 --quiet)
MAP=(map --points 6 --points2 3 --transient 20 --record 20 --threads 2 --quiet)
DES=(design --width-points 2 --duty-points 2 --height-points 1 --window-points 2 --transient 20
  --record 20 --threads 2 --quiet)
# the same with a transient of a million periods: minutes of work, so a failure within the
# timeout shows that the run stopped before the work
SLOW=(--transient 1000000)

# limited N: a humpdyn under a file size limit of N KiB (ulimit -f N), its path.
limited() {
  local w=$TMPROOT/humpdyn-ulimit-f-$1
  printf '#!/usr/bin/env bash\nulimit -f %s || exit 99\nexec "%s" "$@"\n' "$1" "$HUMPDYN" >"$w"
  chmod +x "$w"
  echo "$w"
}
# per command, a run that writes more than the limit: bifurcation 8 points x 50 rows (40 kB
# of --out) under 10 KiB; map 40 x 3 points (a 2 kB --out, a 20 kB journal) under 10 KiB;
# design 16 candidates (6 kB of --out, 4.8 kB of journal) under 4 KiB
BIG_bif=("${BIF[@]}")
BIG_map=("${MAP[@]}" --points 40)
BIG_des=(design --width-points 4 --duty-points 4 --height-points 1 --window-points 2
  --transient 20 --record 20 --threads 2 --quiet)
LIM_bif=$(limited 10)
LIM_map=$LIM_bif
LIM_des=$(limited 4)

# fails_cleanly CODE DESC PATTERN DIR BIN ARGS...: run BIN ARGS (a 60 s timeout) with DIR
# holding the outputs: exit CODE, one stderr line "humpdyn: error: ..." matching PATTERN
# (beside it only "humpdyn: warning: ..." lines about the points computed), nothing on stdout, no --out (DIR/x.csv) and no temporary in DIR; the leftovers
# (a journal) are in $LEFT.
fails_cleanly() {
  local code=$1 desc=$2 pattern=$3 dir=$4 bin=$5
  shift 5
  local log=$TMPROOT/log.$ncase.$RANDOM rc=0
  mkdir -p "$log"
  timeout 60 "$bin" "$@" >"$log/stdout" 2>"$log/stderr" || rc=$?
  LEFT=$(ls -A "$dir" 2>/dev/null | tr '\n' ' ')
  if [ "$rc" -ne "$code" ]; then
    fail "$desc: exit $rc, want $code" "stderr: $(head -c 300 "$log/stderr")"
  elif [ "$(grep -cv '^humpdyn: warning: ' "$log/stderr")" -ne 1 ] ||
    ! grep -qE -- "^humpdyn: error: .*$pattern" "$log/stderr"; then
    fail "$desc: stderr is not one line matching /$pattern/" "stderr: $(cat "$log/stderr")"
  elif [ -s "$log/stdout" ]; then
    fail "$desc: wrote to stdout"
  elif [ -e "$dir/x.csv" ] || ls -A "$dir" 2>/dev/null | grep -q '\.tmp'; then
    fail "$desc: left a partial --out or a temporary: $LEFT"
  else
    pass "$desc -> exit $code: $(head -c 200 "$log/stderr")"
  fi
}

# reference NAME ARGS...: an uninterrupted run of ARGS into $TMPROOT/ref-NAME/x.csv
reference() {
  local name=$1
  shift
  mkdir -p "$TMPROOT/ref-$name"
  check "reference $name" "$HUMPDYN" "$@" --out "$TMPROOT/ref-$name/x.csv"
}
reference bif "${BIF[@]}"
reference map "${MAP[@]}"
reference des "${DES[@]}"
reference bigmap "${BIG_map[@]}"
reference bigdes "${BIG_des[@]}"

# a directory nobody may create files in: a read-only tmpfs (root), else chmod 555
RO=$TMPROOT/readonly
mkdir -p "$RO"
ro_ok=0
if [ "$(id -u)" -eq 0 ]; then
  if mount -t tmpfs -o ro,size=64k tmpfs "$RO" 2>/dev/null; then
    MOUNTS+=("$RO")
    ro_ok=1
  fi
else
  chmod 555 "$RO" && ro_ok=1
fi

for name in bif map des; do
  case $name in
  bif) args=("${BIF[@]}") ;;
  map) args=("${MAP[@]}") ;;
  des) args=("${DES[@]}") ;;
  esac
  cmd=${args[0]}
  new_case
  d=$CASEDIR
  mkdir "$d/adir"
  fails_cleanly 2 "$cmd: --out is a directory, refused before the work" "--out .*adir: is a directory" \
    "$d" "$HUMPDYN" "${args[@]}" "${SLOW[@]}" --out "$d/adir"
  check "$cmd: ... and no journal beside it" test ! -e "$d/adir.journal"
  if [ "$ro_ok" -eq 1 ]; then
    fails_cleanly 2 "$cmd: --out in a directory that cannot be written, refused before the work" \
      "--out .*/readonly/x.csv: cannot create in '[^']*readonly': (Read-only file system|Permission denied)" \
      "$RO" "$HUMPDYN" "${args[@]}" "${SLOW[@]}" --out "$RO/x.csv"
  else
    echo "skip - $cmd: no unwritable directory here (cannot mount, cannot chmod)"
  fi
  if [ -w /dev/full ]; then
    fails_cleanly 1 "$cmd: --out /dev/full (a full disk)" \
      "--out /dev/full: write failed: No space left on device" "$d" "$HUMPDYN" "${args[@]}" \
      --out /dev/full
  fi
  # a file size limit: known before the run from the estimate (exit 2) ...
  big=BIG_$name[@]
  big=("${!big}")
  lim=LIM_$name
  lim=${!lim}
  kib=${lim##*-}
  if [ "$cmd" != map ]; then # (map writes one short row per point: its --out is under it)
    fails_cleanly 2 "$cmd: over the file size limit, refused before the work" \
      "more than the file size limit \(ulimit -f\) of $(awk -v k="$kib" 'BEGIN { printf "%.3g", k * 1.024 }') kB" \
      "$d" "$lim" "${big[@]}" "${SLOW[@]}" --out "$d/x.csv"
    check "$cmd: ... and no journal" test ! -e "$d/x.csv.journal"
  fi
  # ... or, with --force (or when the estimate was low), when a write fails: exit 1; the
  # journal keeps what was done and --resume finishes it once the limit is gone
  fails_cleanly 1 "$cmd: a write over the file size limit (--force)" "File too large" "$d" \
    "$lim" "${big[@]}" --force --out "$d/x.csv"
  check "$cmd: ... the journal kept ($LEFT)" test -s "$d/x.csv.journal"
  rc=0
  "$HUMPDYN" "${big[@]}" --out "$d/x.csv" --resume 2>"$d/err" || rc=$?
  check "$cmd: --resume after the limit is lifted: exit 0 (got $rc: $(cat "$d/err"))" \
    test "$rc" -eq 0
  ref=$name
  [ "$name" = bif ] || ref=big$name
  check "$cmd: ... byte-identical to an uninterrupted run" cmp "$d/x.csv" "$TMPROOT/ref-$ref/x.csv"
done

echo "# a small file system (tmpfs)"
SMALL=$TMPROOT/small
mkdir -p "$SMALL"
if [ "$(id -u)" -eq 0 ] && mount -t tmpfs -o size=16k tmpfs "$SMALL" 2>/dev/null; then
  MOUNTS+=("$SMALL")
  fails_cleanly 2 "bifurcation larger than the free space, refused before the work" \
    "bifurcation would write about .* to --out and the journal, more than the 16.4 kB free in .*/small" \
    "$SMALL" "$HUMPDYN" "${BIF[@]}" "${SLOW[@]}" --out "$SMALL/x.csv"
  check "... and no journal" test ! -e "$SMALL/x.csv.journal"
  fails_cleanly 1 "bifurcation filling the disk (--force)" "No space left on device" "$SMALL" \
    "$HUMPDYN" "${BIF[@]}" --force --out "$SMALL/x.csv"
  if mount -o remount,size=1m "$SMALL" 2>/dev/null; then
    rc=0
    "$HUMPDYN" "${BIF[@]}" --out "$SMALL/x.csv" --resume 2>"$TMPROOT/err.small" || rc=$?
    check "bifurcation: --resume once there is room: exit 0 (got $rc: $(cat "$TMPROOT/err.small"))" \
      test "$rc" -eq 0
    check "... byte-identical to an uninterrupted run" cmp "$SMALL/x.csv" "$TMPROOT/ref-bif/x.csv"
    check "... journal and temporaries gone" test -z "$(ls -A "$SMALL" | grep -v '^x\.csv$')"
    rm -f "$SMALL/x.csv"
    mount -o remount,size=4k "$SMALL"
  fi
  fails_cleanly 2 "design larger than the free space, refused before the work" \
    "design would write about .* to --out and the journal, more than the 4.1 kB free" \
    "$SMALL" "$HUMPDYN" "${DES[@]}" "${SLOW[@]}" --out "$SMALL/x.csv"
  fails_cleanly 1 "design filling the disk (--force)" "No space left on device" "$SMALL" \
    "$HUMPDYN" "${DES[@]}" --force --out "$SMALL/x.csv"
  if mount -o remount,size=1m "$SMALL" 2>/dev/null; then
    rc=0
    "$HUMPDYN" "${DES[@]}" --out "$SMALL/x.csv" --resume 2>"$TMPROOT/err.small" || rc=$?
    check "design: --resume once there is room: exit 0 (got $rc: $(cat "$TMPROOT/err.small"))" \
      test "$rc" -eq 0
    check "... byte-identical to an uninterrupted run" cmp "$SMALL/x.csv" "$TMPROOT/ref-des/x.csv"
  fi
else
  echo "skip - small file system: cannot mount a tmpfs here"
fi

finish
