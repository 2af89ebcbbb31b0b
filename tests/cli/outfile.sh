#!/usr/bin/env bash
# outfile.sh - outputs that are not plain new files: a FIFO is written in place (renaming
# a temporary onto it would replace the node, as it would /dev/null), a symbolic link is
# followed (its target gets the data, the link stays).
source "$(dirname "$0")/lib.bash"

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

finish
