#!/usr/bin/env bash
# design_verdict.sh - how `design` judges and ranks candidates (docs/physics.md §4.9):
#   * every --out row's verdict is the rule applied to its own columns, re-derived here in
#     Python from feasible, control and aw_worst: not_periodic unless feasible; else
#     no_speed_control unless control > 1; else too_harsh if aw_worst exceeds --aw-max;
#     else good;
#   * --shortlist holds exactly the good rows, by objective (largest first), so a design
#     whose control is <= 1 is never listed however small its a_w; the JSON counts each
#     verdict and names the first shortlisted row as the best;
#   * --aw-max turns good rows above the limit into too_harsh, and bad values of it exit 2;
#   * --resume of a finished run with another --aw-max is refused (the limit is part of
#     the run's settings).
# The grid (window 50-70 km/h, 71 km/h above it, H 3 mm) was chosen because it holds
# feasible designs on both sides of control = 1; the test fails if it no longer does.
source "$(dirname "$0")/lib.bash"

PY=/usr/bin/python3
d=$TMPROOT
GRID=(design --width-from 300 --width-to 900 --width-points 3 --duty-from 30 --duty-to 70
  --duty-points 3 --height-from 3 --height-to 3 --height-points 1 --window-from 50
  --window-to 70 --above 71 --window-points 3 --transient 200 --record 20 --quiet)

# judge OUT SHORTLIST JSON AW_MAX: the checks above on one run's files (AW_MAX "inf": none)
judge() {
  "$PY" - "$@" <<'EOF'
import csv, json, math, sys
out, short, js, aw_max = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
rows = list(csv.DictReader(open(out)))
num = lambda s: float(s) if s != "" else math.nan
def rule(r):
    if r["feasible"] != "1":
        return "not_periodic"
    if not num(r["control"]) > 1.0:
        return "no_speed_control"
    if math.isfinite(aw_max) and not num(r["aw_worst"]) <= aw_max:
        return "too_harsh"
    return "good"
bad = [(r["width_mm"], r["duty_pct"], r["verdict"], rule(r)) for r in rows if r["verdict"] != rule(r)]
print("verdicts", "ok" if not bad else "wrong: %s" % bad)
good = sorted((r for r in rows if rule(r) == "good"), key=lambda r: -num(r["objective"]))
listed = list(csv.DictReader(open(short)))
key = lambda r: (r["width_mm"], r["duty_pct"], r["height_mm"])
print("shortlist", "ok" if [key(r) for r in listed] == [key(r) for r in good] else
      "wrong: %s, want %s" % ([key(r) for r in listed], [key(r) for r in good]))
res = json.load(open(js))["results"]
counts = {v: sum(rule(r) == v for r in rows) for v in
          ("good", "no_speed_control", "too_harsh", "not_periodic")}
ok = all(res["n_" + v] == n for v, n in counts.items())
if good:
    ok = ok and res["best_width_mm"] == float(good[0]["width_mm"]) and \
        res["best_duty_pct"] == float(good[0]["duty_pct"])
else:
    ok = ok and res["best_index"] == -1
print("json", "ok" if ok else "wrong: %s vs %s" % (res, counts))
print("counts", " ".join("%s=%d" % kv for kv in counts.items()))
EOF
}

new_case
c=$CASEDIR
rc=0
"$HUMPDYN" "${GRID[@]}" --out "$c/d.csv" --shortlist "$c/s.csv" --json "$c/d.json" || rc=$?
check "design runs (status $rc)" test "$rc" -eq 0
got=$(judge "$c/d.csv" "$c/s.csv" "$c/d.json" inf)
counts=$(sed -n 's/^counts //p' <<<"$got")
check "every verdict is the rule applied to its row ($(sed -n 's/^verdicts //p' <<<"$got"))" \
  grep -qx 'verdicts ok' <<<"$got"
check "the short list is the good rows by objective ($(sed -n 's/^shortlist //p' <<<"$got"))" \
  grep -qx 'shortlist ok' <<<"$got"
check "the JSON counts the verdicts and names the best good row" grep -qx 'json ok' <<<"$got"
check "the grid has good and no_speed_control designs ($counts)" \
  grep -qE 'good=[1-9].*no_speed_control=[1-9]' <<<"$counts"
# the old ranking (feasible first, then objective) put a no_speed_control design above a
# good one on this grid: the new one may not
worst_good=$("$PY" -c "import csv,sys; print(min(float(r['objective']) for r in csv.DictReader(open(sys.argv[1])) if r['verdict']=='good'))" "$c/d.csv")
best_nc=$("$PY" -c "import csv,sys; print(max(float(r['objective']) for r in csv.DictReader(open(sys.argv[1])) if r['verdict']=='no_speed_control'))" "$c/d.csv")
check "a no_speed_control design with a larger objective ($best_nc) than a good one ($worst_good) is still not listed" \
  "$PY" -c "import sys; assert float(sys.argv[1]) > float(sys.argv[2])" "$best_nc" "$worst_good"

# --- an a_w limit -------------------------------------------------------------------------
new_case
c2=$CASEDIR
lim=0.6
rc=0
"$HUMPDYN" "${GRID[@]}" --aw-max $lim --out "$c2/d.csv" --shortlist "$c2/s.csv" \
  --json "$c2/d.json" || rc=$?
check "design --aw-max $lim runs (status $rc)" test "$rc" -eq 0
got=$(judge "$c2/d.csv" "$c2/s.csv" "$c2/d.json" $lim)
check "--aw-max $lim: every verdict is the rule ($(sed -n 's/^verdicts //p' <<<"$got"))" \
  grep -qx 'verdicts ok' <<<"$got"
check "--aw-max $lim: the short list is the good rows ($(sed -n 's/^shortlist //p' <<<"$got"))" \
  grep -qx 'shortlist ok' <<<"$got"
check "--aw-max $lim: the JSON agrees" grep -qx 'json ok' <<<"$got"
check "--aw-max $lim makes some designs too_harsh ($(sed -n 's/^counts //p' <<<"$got"))" \
  grep -qE 'too_harsh=[1-9]' <<<"$got"
check "--aw-max changes no number, only verdicts" \
  cmp -s <(cut -d, -f1-17 "$c/d.csv") <(cut -d, -f1-17 "$c2/d.csv")

for v in 0 -1 nan inf abc 1e9; do
  expect_error 2 "design --aw-max $v" design --aw-max "$v"
done

# --- --resume of the finished run with another limit --------------------------------------
rc=0
"$HUMPDYN" "${GRID[@]}" --aw-max 0.5 --out "$c2/d.csv" --resume 2>"$c2/err" || rc=$?
check "--resume of the finished run with another --aw-max: exit 2 (got $rc)" test "$rc" -eq 2
check "... says the settings differ" grep -q 'other settings' "$c2/err"

finish
