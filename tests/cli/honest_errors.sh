#!/usr/bin/env bash
# honest_errors.sh - what a user sees is as exact as what the program knows:
#   * an output refused before the run (a directory, a directory that does not exist or is
#     not one, two outputs on one regular file, two outputs on stdout) exits 2 with one line and
#     writes nothing; a write that fails while running still exits 1;
#   * a rule between two options is stated as that rule (design's ranges and --above);
#   * a single-point command leaves no journal, whatever the outcome;
#   * a key set twice in one INI file is an error naming both lines (two files: the later
#     one wins, as documented);
#   * --resume of a finished run says so and touches nothing; with other settings it is
#     refused;
#   * no CSV on a terminal when only a figure was asked for (a pipe still gets it);
#   * JSON booleans are JSON true/false and numbers JSON numbers (checked with Python's json).
# The expectations are the rules of docs/cli.md §2, §3, §6, §10 and docs/robustness.md.
source "$(dirname "$0")/lib.bash"

PY=/usr/bin/python3
QUICK=(--transient 2 --record 2 --quiet)

# snapshot DIR: names, sizes, modification times (ns) and checksums of everything in DIR.
snapshot() {
  (cd "$1" && find . -mindepth 1 -printf '%p %s %T@\n' | sort && find . -type f -exec md5sum {} + | sort)
}

# refused CODE DESC PATTERN DIR CMD ARGS...: run humpdyn CMD ARGS... inside DIR: exit CODE,
# one stderr line "humpdyn: error: ..." matching PATTERN (grep -E), nothing on stdout, and
# DIR exactly as before (nothing written, nothing removed, nothing touched).
refused() {
  local code=$1 desc=$2 pattern=$3 dir=$4
  shift 4
  local before after rc=0 log=$TMPROOT/log.$RANDOM$RANDOM
  mkdir -p "$log"
  before=$(snapshot "$dir")
  (cd "$dir" && timeout 120 "$HUMPDYN" "$@" >"$log/stdout" 2>"$log/stderr") || rc=$?
  after=$(snapshot "$dir")
  if [ "$rc" -ne "$code" ]; then
    fail "$desc: exit $rc, want $code" "stderr: $(head -c 400 "$log/stderr")"
  elif [ "$(wc -l <"$log/stderr")" -ne 1 ] || ! grep -qE -- "^humpdyn: error: .*$pattern" "$log/stderr"; then
    fail "$desc: stderr is not one line matching /$pattern/" "stderr: $(cat "$log/stderr")"
  elif [ -s "$log/stdout" ]; then
    fail "$desc: wrote to stdout" "stdout: $(head -c 200 "$log/stdout")"
  elif [ "$before" != "$after" ]; then
    fail "$desc: the directory changed" "before: $before" "after: $after"
  else
    pass "$desc -> exit $code: $(sed 's/^humpdyn: error: //' "$log/stderr")"
  fi
}

echo "# 1. outputs refused before the run: exit 2, nothing written"
new_case
d=$CASEDIR
mkdir "$d/adir"
echo keep >"$d/kept.csv"
for c in "poincare ${QUICK[*]}" "bifurcation --points 2 ${QUICK[*]}" "map --points 2 --points2 2 --transient 2 --record 20 --quiet" "info"; do
  # shellcheck disable=SC2086
  set -- $c
  refused 2 "$1: --out in a directory that does not exist" \
    "--out nodir/x.csv: cannot create: the directory 'nodir' does not exist" "$d" "$@" --out nodir/x.csv
  refused 2 "$1: --out under a regular file (fails for root too)" \
    "--out /etc/passwd/x.csv: cannot create: '/etc/passwd' is not a directory" "$d" "$@" \
    --out /etc/passwd/x.csv
  refused 2 "$1: --out is a directory" "--out adir: is a directory" "$d" "$@" --out adir
  refused 2 "$1: --json under a regular file" \
    "--json kept.csv/x.json: cannot create: 'kept.csv' is not a directory" "$d" "$@" \
    --out x.csv --json kept.csv/x.json
done
refused 2 "bifurcation: --summary is a directory" "--summary adir: is a directory" "$d" \
  bifurcation --points 2 "${QUICK[@]}" --out x.csv --summary adir
refused 2 "design: --shortlist in a directory that does not exist" \
  "--shortlist nodir/s.csv: cannot create: the directory 'nodir' does not exist" "$d" \
  design --width-points 1 --duty-points 1 --height-points 1 --out x.csv --shortlist nodir/s.csv
refused 2 "psp: --plot in a directory that does not exist" \
  "--plot nodir/p.png: cannot create: the directory 'nodir' does not exist" "$d" \
  psp "${QUICK[@]}" --out x.csv --plot nodir/p.png
if [ -w /dev/full ]; then
  new_case
  rc=0
  "$HUMPDYN" bifurcation --points 2 "${QUICK[@]}" --out /dev/full 2>"$CASEDIR/err" || rc=$?
  check "a write that fails while running still exits 1 (got $rc)" test "$rc" -eq 1
  check "... with its reason" grep -q "^humpdyn: error: --out /dev/full: write failed: No space left" \
    "$CASEDIR/err"
fi

echo "# 2. two outputs that name one file: exit 2, nothing written"
new_case
d=$CASEDIR
mkdir "$d/sub"
echo old >"$d/a.csv"
ln "$d/a.csv" "$d/hard.csv"
ln -s a.csv "$d/soft.csv"
refused 2 "bifurcation --out x --summary x" "--out and --summary name the same file 'x'" "$d" \
  bifurcation --points 2 "${QUICK[@]}" --out x --summary x
refused 2 "poincare --out x --json ./x" "--out and --json name the same file \('x' and './x'\)" \
  "$d" poincare "${QUICK[@]}" --out x --json ./x
refused 2 "poincare --json f.png --plot sub/../f.png" \
  "--json and --plot name the same file \('f.png' and 'sub/../f.png'\)" "$d" \
  poincare "${QUICK[@]}" --out x.csv --json f.png --plot sub/../f.png
refused 2 "bifurcation --out and --summary hard links of one file" \
  "--out and --summary name the same file \('a.csv' and 'hard.csv'\)" "$d" \
  bifurcation --points 2 "${QUICK[@]}" --out a.csv --summary hard.csv
refused 2 "simulate --out a symbolic link to --json" \
  "--out and --json name the same file \('soft.csv' and 'a.csv'\)" "$d" \
  simulate "${QUICK[@]}" --out soft.csv --json a.csv
refused 2 "design --out x --shortlist ./x" "--out and --shortlist name the same file" "$d" \
  design --width-points 1 --duty-points 1 --height-points 1 --out x --shortlist ./x
check "the file behind the links kept its bytes" test "$(cat "$d/a.csv")" = old
# a device is no file to clash over: MPI workers write every output to /dev/null
rc=0
"$HUMPDYN" bifurcation --points 2 "${QUICK[@]}" --out /dev/null --summary /dev/null \
  --json /dev/null 2>"$d/null.err" || rc=$?
check "bifurcation with --out, --summary and --json all /dev/null: exit 0 (got $rc), no error" \
  test "$rc" -eq 0 -a -z "$(grep -v '^humpdyn: warning: ' "$d/null.err")"

echo "# 8. stdout carries one stream"
new_case
d=$CASEDIR
refused 2 "poincare --json - without --out" \
  "--json -: stdout already takes --out; give --out FILE or --json FILE" "$d" \
  poincare "${QUICK[@]}" --json -
refused 2 "classify --json - with --out -" "--json -: stdout already takes --out" "$d" \
  classify --transient 2 --record 20 --out - --json -
refused 2 "bifurcation --summary - without --out" "--summary -: stdout already takes --out" "$d" \
  bifurcation --points 2 "${QUICK[@]}" --summary -
rc=0
(cd "$d" && "$HUMPDYN" poincare "${QUICK[@]}" --out p.csv --json - >"$TMPROOT/json.out") || rc=$?
check "--json - with --out FILE: exit 0 (got $rc)" test "$rc" -eq 0
check "... stdout is one JSON document and nothing else" \
  "$PY" -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['command']=='poincare'" \
  "$TMPROOT/json.out"
check "... the CSV went to the file" test "$(head -n 1 "$d/p.csv")" = "k,t,x_s,v_s,x_u,v_u"
# only a figure asked for, stdout a terminal (a pseudo-terminal from util-linux's script):
# no CSV scrolls past; a pipe still gets it, and --out - asks for it on the terminal
# (transient 6, record 2: past the initial bounce, whose tire tension (z > 0) would put
# the physical-range warning on the terminal; inside the range for all three commands,
# the bifurcation's 40, 55 and 70 km/h included)
if command -v script >/dev/null 2>&1; then
  INSIDE=(--transient 6 --record 2 --quiet)
  for c in "simulate ${INSIDE[*]} --samples-per-period 50" "poincare ${INSIDE[*]}" \
    "bifurcation --points 3 ${INSIDE[*]}"; do
    name=${c%% *}
    rm -f "$d/$name.png"
    script -qec "cd '$d' && '$HUMPDYN' $c --quiet --plot $name.png" /dev/null >"$TMPROOT/tty.out" 2>&1
    check "$name --plot on a terminal, no --out: the figure, no CSV ($(wc -c <"$TMPROOT/tty.out") bytes shown)" \
      test -s "$d/$name.png" -a ! -s "$TMPROOT/tty.out"
  done
  script -qec "cd '$d' && '$HUMPDYN' poincare ${QUICK[*]} --plot p.png --out -" /dev/null >"$TMPROOT/tty.out" 2>&1
  check "poincare --plot --out - on a terminal: the CSV is shown" grep -q '^k,t,x_s' "$TMPROOT/tty.out"
  n=$(cd "$d" && "$HUMPDYN" poincare "${QUICK[@]}" --plot p.png | grep -c .)
  check "poincare --plot into a pipe: the CSV, header and 2 rows (got $n lines)" test "$n" -eq 3
else
  echo "skip - no script(1) for a pseudo-terminal"
fi

echo "# 3. rules between two options are stated as such"
new_case
d=$CASEDIR
DES=(design --width-points 1 --duty-points 1 --height-points 1)
refused 2 "design --window-from 50 --window-to 30" "--window-from 50 must not be above --window-to 30$" \
  "$d" "${DES[@]}" --window-from 50 --window-to 30
refused 2 "design --width-from 900 --width-to 300" "--width-from 900 must not be above --width-to 300$" \
  "$d" "${DES[@]}" --width-from 900 --width-to 300
refused 2 "design --duty-from 60 --duty-to 40" "--duty-from 60 must not be above --duty-to 40$" \
  "$d" "${DES[@]}" --duty-from 60 --duty-to 40
refused 2 "design --height-from 12 --height-to 4" "--height-from 12 must not be above --height-to 4$" \
  "$d" "${DES[@]}" --height-from 12 --height-to 4
refused 2 "design --above 40 (below the window)" "--above 40 must be above --window-to 70$" \
  "$d" "${DES[@]}" --above 40
refused 2 "design --window-to 395 (the default --above would be 405)" \
  "--above defaults to --window-to \+ 10 = 405 km/h.*give --above in \(395, 400\]" \
  "$d" "${DES[@]}" --window-to 395
refused 2 "design --window-from 500 (one value out of its own range)" \
  "--window-from 500: must be in \[0.001, 400\]$" "$d" "${DES[@]}" --window-from 500

echo "# 4. a single-point command leaves no journal"
new_case
d=$CASEDIR
rc=0
# 30 mm at 40 km/h blows up (the damper law leaves its dissipative range, w grows without
# bound and the state passes its velocity bound): the run fails
(cd "$d" && "$HUMPDYN" comfort --speed 40 --height 30 --out f.csv 2>err) || rc=$?
check "comfort diverged at one point: exit 1 (got $rc)" test "$rc" -eq 1
check "... says it diverged" grep -q "^humpdyn: error: the state diverged" "$d/err"
check "... and leaves nothing but its stderr (no f.csv, no journal, no temporary)" \
  test "$(ls -A "$d")" = err
rm -f "$d/err"
rc=0
(cd "$d" && "$HUMPDYN" comfort "${QUICK[@]}" --out g.csv) || rc=$?
check "comfort at one point: exit 0 (got $rc), only g.csv" \
  bash -c "[ $rc -eq 0 ] && [ \"\$(ls -A '$d')\" = g.csv ]"
refused 2 "comfort --resume at one point (no journal to resume)" \
  "--resume: comfort at one point keeps no journal" "$d" comfort "${QUICK[@]}" --out g.csv --resume

echo "# 5. a key set twice in one INI file"
new_case
d=$CASEDIR
printf '[road]\nheight_mm = 5\nheight_mm = 6\n' >"$d/dup.ini"
refused 2 "duplicate key in one file" \
  "dup.ini:3: duplicate key road.height_mm \(first set on line 2\)$" "$d" info --config dup.ini
printf '[road]\nheight_mm = 5\n[vehicle]\nms = 300\n[road]\nheight_mm = 6\n' >"$d/dup2.ini"
refused 2 "duplicate key in a section opened twice" \
  "dup2.ini:6: duplicate key road.height_mm \(first set on line 2\)$" "$d" info --config dup2.ini
printf '[road]\nheight_mm = 5\n  height_mm = 6\n' >"$d/cont.ini"
refused 2 "an indented line (inih continues the key above)" \
  "cont.ini:3: duplicate key road.height_mm \(first set on line 2\); an indented line continues" \
  "$d" info --config cont.ini
printf '[road]\nheight_mm = 5\n' >"$d/a.ini"
printf '[road]\nheight_mm = 6\n' >"$d/b.ini"
rc=0
(cd "$d" && "$HUMPDYN" info --config a.ini --config b.ini --out info.csv) || rc=$?
check "the same key in two --config files: exit 0 (got $rc), the later wins" \
  bash -c "[ $rc -eq 0 ] && [ \"\$(awk -F, '\$1 == \"road.height_mm\" { print \$2 }' '$d/info.csv')\" = 6 ]"

echo "# 6. --resume of a finished run"
new_case
d=$CASEDIR
BIF=(bifurcation --points 3 "${QUICK[@]}" --out b.csv --summary s.csv --json b.json)
(cd "$d" && "$HUMPDYN" "${BIF[@]}")
if ! "$PY" -c "import os,sys; os.getxattr(sys.argv[1], 'user.humpdyn.run')" "$d/b.csv" 2>/dev/null; then
  echo "skip - this file system keeps no user extended attributes: a finished run is not marked"
else
  before=$(snapshot "$d")
  rc=0
  (cd "$d" && "$HUMPDYN" "${BIF[@]}" --resume >"$TMPROOT/res.out" 2>"$TMPROOT/res.err") || rc=$?
  check "bifurcation --resume of a finished run: exit 0 (got $rc)" test "$rc" -eq 0
  check "... says so on stderr, one line" bash -c "[ \$(wc -l <'$TMPROOT/res.err') -eq 1 ] &&
    grep -q '^humpdyn: --resume: --out b.csv is complete: nothing to do$' '$TMPROOT/res.err'"
  check "... nothing on stdout" test ! -s "$TMPROOT/res.out"
  check "... every file as it was (bytes, mtimes; no journal)" test "$before" = "$(snapshot "$d")"
  refused 2 "bifurcation --resume with other settings (--points 4)" \
    "--resume: --out b.csv is complete, but was written with other settings" "$d" \
    bifurcation --points 4 "${QUICK[@]}" --out b.csv --summary s.csv --json b.json --resume
  refused 2 "... with another command's settings (map onto a bifurcation's --out)" \
    "--resume: --out b.csv is complete, but was written with other settings" "$d" \
    map --points 2 --points2 2 --transient 2 --record 20 --quiet --out b.csv --resume
  mv "$d/s.csv" "$d/s.saved"
  refused 2 "... with its --summary gone (not complete: no journal to resume)" \
    "--resume: no journal b.csv.journal" "$d" "${BIF[@]}" --resume
  mv "$d/s.saved" "$d/s.csv"
  DES=(design --width-points 1 --duty-points 1 --height-points 1 --window-points 2 --transient 20
    --record 20 --quiet --out d.csv --shortlist sl.csv)
  (cd "$d" && "$HUMPDYN" "${DES[@]}")
  before=$(snapshot "$d")
  rc=0
  (cd "$d" && "$HUMPDYN" "${DES[@]}" --resume 2>"$TMPROOT/des.err") || rc=$?
  check "design --resume of a finished run: exit 0 (got $rc), nothing to do, nothing touched" \
    bash -c "[ $rc -eq 0 ] && grep -q 'd.csv is complete: nothing to do' '$TMPROOT/des.err'"
  check "... every file as it was" test "$before" = "$(snapshot "$d")"
  refused 2 "design --resume with another window" \
    "--resume: --out d.csv is complete, but was written with other settings" "$d" \
    "${DES[@]}" --window-to 60 --resume
fi

echo "# 7. JSON booleans and numbers"
new_case
d=$CASEDIR
# json_types FILE: every value that reads as a boolean or a number is a JSON boolean or
# number, not a string, anywhere in the document.
json_types() {
  "$PY" - "$1" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
bad = []
def walk(v, path):
    if isinstance(v, dict):
        for k, x in v.items():
            walk(x, path + "." + k)
    elif isinstance(v, list):
        for i, x in enumerate(v):
            walk(x, "%s[%d]" % (path, i))
    elif isinstance(v, str):
        if v in ("true", "false"):
            bad.append(path)
        else:
            try:
                float(v)
                if path != ".version":
                    bad.append(path)
            except ValueError:
                pass
walk(d, "")
if bad:
    sys.exit("strings where booleans or numbers belong: " + " ".join(bad))
EOF
}
(cd "$d" && "$HUMPDYN" classify --transient 100 --record 50 --quiet --out c.csv --json c.json)
check "classify --json: converged, lambda_agree, settled, k01_degenerate, valid are JSON booleans" \
  "$PY" -c "import json,sys; r=json.load(open(sys.argv[1]))['results']
assert all(r[k] is True or r[k] is False for k in ('converged', 'lambda_agree', 'settled', 'k01_degenerate', 'valid')), r" \
  "$d/c.json"
check "classify --json: the CSV says the same, as text" "$PY" -c "
import csv, json, sys
r = json.load(open(sys.argv[1]))['results']
rows = dict(csv.reader(open(sys.argv[2])))
for k in ('converged', 'lambda_agree', 'settled', 'valid'):
    assert rows[k] == ('true' if r[k] else 'false'), (k, rows[k], r[k])
for k in ('valid_reason', 'outside_from_s', 'transient_outside'):
    assert (rows[k] == '') == (r[k] is None), (k, rows[k], r[k])
assert float(rows['outside_fraction']) == r['outside_fraction']
assert float(rows['lyapunov']) == r['lyapunov'] and int(rows['period']) == r['period']" \
  "$d/c.json" "$d/c.csv"
check "classify --json: no boolean or number written as a string" json_types "$d/c.json"
(cd "$d" && "$HUMPDYN" classify --speed 40 --height 30 --transient 100 --record 50 --quiet \
  --out dv.csv --json dv.json)
check "classify a diverged point: lambda_agree and settled are null (no value), converged a boolean" \
  "$PY" -c "import json,sys; r=json.load(open(sys.argv[1]))['results']
assert r['motion'] == 'diverged' and r['lambda_agree'] is None and r['settled'] is None, r
assert r['converged'] is True or r['converged'] is False or r['converged'] is None, r" "$d/dv.json"
check "classify, diverged: no boolean or number written as a string" json_types "$d/dv.json"
(cd "$d" && "$HUMPDYN" poincare "${QUICK[@]}" --out p.csv --json p.json)
check "poincare --json: no boolean or number written as a string" json_types "$d/p.json"
# transient 2: the record holds the initial bounce, where the tire would pull (z > 0)
check "poincare --transient 2 --json: valid false, tire_tension, a fraction in (0, 1], a time" \
  "$PY" -c "import json,sys; r=json.load(open(sys.argv[1]))['results']
assert r['valid'] is False and r['valid_reason'] == 'tire_tension', r
assert 0 < r['outside_fraction'] <= 1 and r['outside_from_s'] >= 0, r" "$d/p.json"
(cd "$d" && "$HUMPDYN" comfort "${QUICK[@]}" --out co.csv --json co.json)
check "comfort --json: no boolean or number written as a string" json_types "$d/co.json"
(cd "$d" && "$HUMPDYN" bifurcation --points 2 "${QUICK[@]}" --out bi.csv --json bi.json)
check "bifurcation --json: no boolean or number written as a string" json_types "$d/bi.json"
(cd "$d" && "$HUMPDYN" lyapunov --transient 30 --record 20 --quiet --out ly.csv --json ly.json)
check "lyapunov --json: no boolean or number written as a string" json_types "$d/ly.json"


echo "# 9. a divergence says what would bring the model back, and the advice works"
new_case
d=$CASEDIR
# 30 mm at 40 km/h: the printed damper law c1 w + c2 w^2 leaves its dissipative range,
# pumps energy in there and w blows up in finite time (the state passes its velocity
# bound); c1 w + c2 w|w| resists every w, and with it the same run is bounded
for c in simulate lyapunov comfort; do
  rc=0
  "$HUMPDYN" $c --height 30 --speed 40 --transient 5 --record 2 --quiet --out "$d/$c.csv" \
    2>"$d/$c.err" || rc=$?
  check "$c at 30 mm, 40 km/h diverges (exit $rc) and suggests the symmetric damper" \
    bash -c "[ $rc -eq 1 ] && grep -q 'try --set vehicle.symmetric_damper=true' '$d/$c.err'"
  rc=0
  "$HUMPDYN" $c --height 30 --speed 40 --transient 5 --record 2 --quiet --out "$d/$c.csv" \
    --set vehicle.symmetric_damper=true 2>"$d/$c.err2" || rc=$?
  check "... and with --set vehicle.symmetric_damper=true it runs (exit $rc)" test "$rc" -eq 0
done
# with the symmetric damper already on (and c2 < 0, so that it too stops resisting), the
# advice is the hump or the speed only
rc=0
"$HUMPDYN" simulate --height 30 --speed 40 --transient 5 --record 2 --quiet --out /dev/null \
  --set vehicle.symmetric_damper=true --set vehicle.c2=-2000 2>"$d/big.err" || rc=$?
check "simulate with the symmetric damper and c2 = -2000 diverges (exit $rc), advice without it" \
  bash -c "[ $rc -eq 1 ] && grep -q 'try a lower --height or a lower --speed' '$d/big.err' && ! grep -q symmetric_damper=true '$d/big.err'"

finish
