#!/usr/bin/env bash
# warnings.sh - the warning of a classifying sweep whose points did not settle, and what
# the figures and --json of the sweeps say about the engine and the --compare settings.
#
#  * unsettled points: the warning line "N of M points did not settle ..." appears exactly
#    once when more than a tenth of the points are unsettled and not at all otherwise; N
#    and M are counted here from the CSV the run wrote (the rule 10 N > M applied to those
#    counts, not to the program's own numbers); under --quiet too (docs/cli.md §2).
#    Both sides of the rule are constructed: a map whose unsettled share is above a tenth,
#    and one at exactly a tenth (2 of 20).
#  * the figure's subtitle (results.figure_subtitle) names the engine that ran, once:
#    "batched dp8, N steps/period" for the default engine, "dop853, rtol 1e-10, atol
#    1e-12" for --engine scalar; the JSON solver section has no rtol beside the batched
#    engine (its fallback's tolerances are fallback_rtol, fallback_atol).
#  * --compare: every legend entry carries its own value of what differs (width and the
#    duty cycle derived from it), and the subtitle does not claim the base run's value.
#  * --json data: results.data (and results.summary) equal the CSV rows, value for value,
#    parsed here with Python from both files; past 10000 rows, data_file names the CSV.
source "$(dirname "$0")/lib.bash"

PY=/usr/bin/python3
d=$TMPROOT
warn_re='^humpdyn: warning: [0-9]+ of [0-9]+ points did not settle within the transient'

# expect_unsettled_rule DESC CSV COL ERRFILE: count the rows of CSV whose column COL is
# "unsettled" (N) and all rows (M); the warning must be in ERRFILE once iff 10 N > M, and
# then say "N of M".
expect_unsettled_rule() {
  local desc=$1 csv=$2 col=$3 err=$4
  local n m k
  n=$(awk -F, -v c="$col" 'NR > 1 && $c == "unsettled"' "$csv" | wc -l)
  m=$(($(wc -l <"$csv") - 1))
  k=$(grep -cE "$warn_re" "$err")
  if [ $((10 * n)) -gt "$m" ]; then
    check "$desc: $n of $m unsettled (> 1/10): the warning once (got $k)" test "$k" -eq 1
    check "$desc: the warning says $n of $m and what to give" \
      grep -qE "warning: $n of $m points did not settle within the transient \([0-9]+ periods\): give --transient auto or a larger --transient$" "$err"
  else
    check "$desc: $n of $m unsettled (<= 1/10): no warning (got $k)" test "$k" -eq 0
  fi
  LAST_N=$n
  LAST_M=$m
}

echo "# map: above a tenth (transient 270) and at a tenth (transient 290)"
grid=(--points 10 --from 40 --to 70 --points2 2 --from2 4 --to2 6)
"$HUMPDYN" map "${grid[@]}" --transient 270 --out "$d/a.csv" 2>"$d/a.err"
expect_unsettled_rule "map --transient 270" "$d/a.csv" 3 "$d/a.err"
check "map --transient 270 is a case above a tenth ($LAST_N of $LAST_M)" \
  test $((10 * LAST_N)) -gt "$LAST_M"
"$HUMPDYN" map "${grid[@]}" --transient 290 --out "$d/b.csv" 2>"$d/b.err"
expect_unsettled_rule "map --transient 290" "$d/b.csv" 3 "$d/b.err"
check "map --transient 290 is a case with unsettled points, at most a tenth ($LAST_N of $LAST_M)" \
  test "$LAST_N" -gt 0 -a $((10 * LAST_N)) -le "$LAST_M"
check "map --transient 290: nothing on stderr" test ! -s "$d/b.err"
"$HUMPDYN" map "${grid[@]}" --transient 270 --quiet --out "$d/q.csv" 2>"$d/q.err"
check "map --quiet: the warning still once" test "$(grep -cE "$warn_re" "$d/q.err")" -eq 1
check "map --quiet: the same rows" cmp -s "$d/a.csv" "$d/q.csv"

echo "# bifurcation --summary and regions"
"$HUMPDYN" bifurcation --points 5 --from 50 --to 60 --transient 100 --record 5 \
  --summary "$d/bs.csv" --out "$d/bo.csv" 2>"$d/bs.err"
expect_unsettled_rule "bifurcation --summary --transient 100" "$d/bs.csv" 2 "$d/bs.err"
"$HUMPDYN" bifurcation --points 5 --from 50 --to 60 --transient 100 --record 5 \
  --out "$d/bn.csv" 2>"$d/bn.err"
check "bifurcation without --summary classifies nothing: no warning" test ! -s "$d/bn.err"
# regions: its rows are intervals; the classified values are counted from --json below
"$HUMPDYN" regions --points 5 --from 50 --to 60 --resolution 1 --transient 100 \
  --out "$d/r.csv" --json "$d/r.json" 2>"$d/r.err"
read -r rn rm < <($PY -c "
import json, sys
r = json.load(open(sys.argv[1]))['results']
print(r['unsettled_points'], r['classified_points'])" "$d/r.json")
unsettled_rows=$(awk -F, 'NR > 1 && $3 == "unsettled"' "$d/r.csv" | wc -l)
check "regions --transient 100: an unsettled interval exists ($unsettled_rows)" test "$unsettled_rows" -gt 0
if [ $((10 * rn)) -gt "$rm" ]; then
  check "regions: $rn of $rm unsettled: the warning once, saying so" \
    test "$(grep -cE "warning: $rn of $rm points did not settle" "$d/r.err")" -eq 1
else
  check "regions: $rn of $rm unsettled: no warning" test "$(grep -cE "$warn_re" "$d/r.err")" -eq 0
fi
"$HUMPDYN" regions --points 3 --from 58 --to 60 --resolution 5 --transient auto \
  --out "$d/ra.csv" 2>"$d/ra.err"
check "regions --transient auto: settled, no warning" test ! -s "$d/ra.err"

echo "# the engine in the figure's subtitle and in --json"
"$HUMPDYN" map "${grid[@]}" --transient 300 --out "$d/mb.csv" --plot "$d/mb.png" \
  --json "$d/mb.json" 2>/dev/null
"$HUMPDYN" map "${grid[@]}" --transient 300 --engine scalar --out /dev/null \
  --plot "$d/ms.png" --json "$d/ms.json" 2>/dev/null
json() { $PY -c "import json, sys; print(eval(sys.argv[2], {'j': json.load(open(sys.argv[1]))}))" "$@"; }
sub_b=$(json "$d/mb.json" "j['results']['figure_subtitle']")
sub_s=$(json "$d/ms.json" "j['results']['figure_subtitle']")
check "batched: subtitle names 'batched dp8, N steps/period' ($sub_b)" \
  bash -c "[[ '$sub_b' =~ batched\ dp8,\ [0-9]+(-[0-9]+)?\ steps/period ]]"
check "batched: subtitle says no rtol and dop853 nowhere" \
  bash -c "[[ '$sub_b' != *rtol* && '$sub_b' != *dop853* ]]"
check "batched: the engine once in the subtitle" test "$(grep -o batched <<<"$sub_b" | wc -l)" -eq 1
check "scalar: subtitle names 'dop853, rtol 1e-10, atol 1e-12' ($sub_s)" \
  bash -c "[[ '$sub_s' == *'dop853, rtol 1e-10, atol 1e-12'* && '$sub_s' != *batched* ]]"
check "batched --json: solver engine batch, method dp8, no rtol/atol, fallback_rtol" \
  test "$(json "$d/mb.json" "(j['solver']['engine'], j['solver']['method'], 'rtol' in j['solver'], 'atol' in j['solver'], j['solver']['fallback_rtol'])")" = "('batch', 'dp8', False, False, 1e-10)"
check "scalar --json: solver engine scalar, method dop853, rtol 1e-10, no fallback" \
  test "$(json "$d/ms.json" "(j['solver']['engine'], j['solver']['method'], j['solver']['rtol'], 'fallback_rtol' in j['solver'])")" = "('scalar', 'dop853', 1e-10, False)"
# the steps a lane takes: max(8, ceil(5.3 T / T_u)) (docs/performance.md); at 40 km/h and a
# 1 m period T = 0.09 s: with T_u from the linearised wheel-hop mode it is 8 at every speed
# of this grid (batch.h: "N_lane = 8 up to T = 1.5 T_u")
check "batched at 40-70 km/h over 1 m periods: 8 steps/period" bash -c "[[ '$sub_b' == *'batched dp8, 8 steps/period'* ]]"

echo "# --compare: each legend entry says its own settings"
"$HUMPDYN" bifurcation --points 3 --from 50 --to 60 --transient 30 --record 3 \
  --compare width=800 --compare method=rk4 --out "$d/c.csv" --plot "$d/c.png" \
  --json "$d/c.json" 2>/dev/null
leg=$(json "$d/c.json" "' | '.join(j['results']['figure_legend'])")
csub=$(json "$d/c.json" "j['results']['figure_subtitle']")
echo "   legend: $leg"
echo "   subtitle: $csub"
check "--compare: three legend entries" test "$(json "$d/c.json" "len(j['results']['figure_legend'])")" -eq 3
check "--compare: entries differ from each other" \
  test "$(json "$d/c.json" "len(set(j['results']['figure_legend']))")" -eq 3
# S = 800 mm with S0 = 500 mm: phi = 800 / 1300 = 61.54 %; the base: 500 / 1000 = 50 %
check "--compare width=800: its entry says width 800 mm and phi 61.54 %" \
  bash -c "[[ '$leg' == *'width 800 mm, #gf = 61.54 %'* ]]"
check "--compare: the base entry says width 500 mm and phi 50 %" \
  bash -c "[[ '$leg' == 'width 500 mm, #gf = 50 %'* ]]"
check "--compare method=rk4: its entry names rk4, the others the batched engine" \
  test "$(json "$d/c.json" "[('rk4, 200 steps/period' in e, 'batched dp8' in e) for e in j['results']['figure_legend']]")" = "[(False, True), (False, True), (True, False)]"
check "--compare: the subtitle claims no width, duty or engine of one configuration" \
  bash -c "[[ '$csub' != *'S = '* && '$csub' != *'#gf'* && '$csub' != *batched* && '$csub' != *rk4* && '$csub' == *'H = 5 mm'* ]]"
check "--compare --plot: a PNG" test "$(head -c 8 "$d/c.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a

echo "# --json data = the CSV rows"
# compare_rows JSON KEY CSV: results.KEY (objects) equals the CSV rows: the same columns in
# order (KEY_columns = the header), the same count, every value equal (numbers as doubles,
# an empty field as null, a JSON boolean as true/false, text as text).
compare_rows() {
  $PY - "$@" <<'EOF'
import csv, json, sys
j = json.load(open(sys.argv[1]))['results']
key, rows = sys.argv[2], list(csv.reader(open(sys.argv[3])))
head, body = rows[0], rows[1:]
assert j[key + '_columns'] == head, (j[key + '_columns'], head)
assert j[key + '_rows'] == len(body), (j[key + '_rows'], len(body))
data = j[key]
assert len(data) == len(body), (len(data), len(body))
for n, (obj, row) in enumerate(zip(data, body)):
    assert list(obj) == head, (n, list(obj))
    for c, text in zip(head, row):
        v = obj[c]
        if text == '':
            assert v is None, (n, c, v)
        elif isinstance(v, bool):
            assert text == ('true' if v else 'false'), (n, c, v, text)
        elif isinstance(v, str):
            assert v == text, (n, c, v, text)
        else:
            assert float(text) == float(v), (n, c, v, text)
EOF
}
"$HUMPDYN" bifurcation --mode follow --direction both --points 4 --from 50 --to 56 \
  --transient 30 --record 3 --compare height=6 --out "$d/f.csv" --summary "$d/fs.csv" \
  --json "$d/f.json" 2>/dev/null
check "bifurcation: data = --out rows (follow both, --compare)" compare_rows "$d/f.json" data "$d/f.csv"
check "bifurcation: summary = --summary rows" compare_rows "$d/f.json" summary "$d/fs.csv"
check "map: data = --out rows" compare_rows "$d/mb.json" data "$d/mb.csv"
check "regions: data = --out rows" compare_rows "$d/r.json" data "$d/r.csv"
check "map, regions, bifurcation --summary --json: valid is a JSON boolean in every row" \
  $PY -c "import json, sys
for f, key in zip(sys.argv[1::2], sys.argv[2::2]):
    rows = json.load(open(f))['results'][key]
    assert rows and all(r['valid'] is True or r['valid'] is False for r in rows), (f, key)" \
  "$d/mb.json" data "$d/r.json" data "$d/f.json" summary
check "bifurcation: unsettled_points = the unsettled rows of --summary" \
  test "$(json "$d/f.json" "j['results']['unsettled_points']")" -eq "$(awk -F, 'NR > 1 && $2 == "unsettled"' "$d/fs.csv" | wc -l)"
# past 10000 rows: the file instead (101 points x 100 records = 10100 rows)
"$HUMPDYN" bifurcation --points 101 --from 50 --to 60 --transient 20 --record 100 \
  --out "$d/big.csv" --json "$d/big.json" 2>/dev/null
check "bifurcation of 10100 rows: data_file names --out, data_rows 10100, no inline data" \
  test "$(json "$d/big.json" "(j['results']['data_file'], j['results']['data_rows'], 'data' in j['results'])")" = "('$d/big.csv', 10100, False)"
check "bifurcation of 10100 rows: the file has them" test "$(($(wc -l <"$d/big.csv") - 1))" -eq 10100


echo "# diverged points are marked on the figure, over the whole swept range"
# 2-30 mm at 50 km/h: on the higher humps the printed damper law c1 w + c2 w^2 leaves its
# dissipative range, pumps energy in and w blows up in finite time (the state passes its
# velocity bound: the points diverge); the figure shades them and says how many, the
# count of the CSV's summary
"$HUMPDYN" bifurcation --param height --from 2 --to 30 --points 40 --speed 50 --transient 200 \
  --record 10 --quiet --out "$d/dv.csv" --summary "$d/dv.sum" --plot "$d/dv.png" \
  --json "$d/dv.json" 2>/dev/null
ndiv=$(awk -F, 'NR > 1 && $2 == "diverged"' "$d/dv.sum" | wc -l)
# the points outside the physical range (valid false) and the union of their reasons, in
# the documented order, from the summary
nout=$(awk -F, 'NR > 1 && $7 == "false"' "$d/dv.sum" | wc -l)
why=$(awk -F, 'NR > 1 && $7 == "false" { n = split($8, r, "+"); for (i = 1; i <= n; i++) s[r[i]] = 1 }
  END { o = ""; split("damper_not_dissipative tire_tension travel_limit", k, " ")
        for (i = 1; i <= 3; i++) if (k[i] in s) o = o (o == "" ? "" : "+") k[i]; print o }' "$d/dv.sum")
want="grey: $ndiv of 40 points diverged (no samples)"
[ "$nout" -eq 0 ] || want="$want; hatched: $nout of 40 points outside the model ($why)"
note=$(json "$d/dv.json" "j['results'].get('figure_note', '')")
check "the summary has diverged points ($ndiv) and the figure exists" test "$ndiv" -gt 0 -a -s "$d/dv.png"
check "figure note: '$note' names $ndiv of 40 diverged (and the $nout outside the model)" \
  test "$note" = "$want"
check "the JSON's outside_points = the summary's valid-false rows ($nout)" \
  test "$(json "$d/dv.json" "j['results']['outside_points']")" -eq "$nout"
"$HUMPDYN" bifurcation --param height --from 2 --to 6 --points 5 --speed 50 --transient 50 \
  --record 5 --quiet --out /dev/null --plot "$d/ok.png" --json "$d/ok.json" 2>/dev/null
check "no diverged point: no figure note" \
  test "$(json "$d/ok.json" "'figure_note' in j['results']")" = False

finish
