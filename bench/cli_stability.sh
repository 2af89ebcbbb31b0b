#!/usr/bin/env bash
# cli_stability.sh - the stability commands as a user runs them, against the brute-force
# sweep that would answer the same question, whole processes, in the same run.
#
#   bash bench/cli_stability.sh [HUMPDYN]      (make bench runs it with build/humpdyn)
#
# 1. The paper's period-1 branch over 40-70 km/h with its multipliers (`continue`) against
#    `floquet` run once per 0.1 km/h (301 processes' worth of orbits, timed as 31 and
#    scaled by 10, said so).
# 2. The first period doubling of the symmetric damper with lift-off over 80 mm humps:
#    `continue` over 15-18 km/h locates it (to 1e-6 of the range, 3e-6 km/h) against a
#    brute-force `bifurcation --summary` over the same range at 0.01 km/h (301 points,
#    fresh from the paper's initial condition, classified), which brackets the change of
#    period to 0.01 km/h.
# 3. Where that period doubling lies in speed x height, 15-18 km/h x 60-100 mm: the locus
#    by `continue --locus pd` against a `map` of the same box at 0.1 km/h x 2 mm (31 x 21
#    points, classified from the paper's initial condition), whose change of period
#    brackets it to a cell. Prints a markdown table: median wall time of 3 runs each (the
#    map: one run), the ratio, and what each found.
set -euo pipefail
H=${1:-build/humpdyn}
[ -x "$H" ] || { echo "cli_stability.sh: $H is not an executable (build first)" >&2; exit 2; }
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
THREADS=${THREADS:-2}
PD=(--height 80 --set vehicle.symmetric_damper=true --set vehicle.tire_liftoff=true)

source "$(dirname "$0")/lib.bash"
sec() { awk -v m="$1" 'BEGIN { printf "%.2f", m / 1000 }'; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.0f", b / a }'; }

# 1. the paper's branch
c1=$(median3 "$(run_ms "$H" continue --from 40 --to 70 --out "$T/b.csv")" \
             "$(run_ms "$H" continue --from 40 --to 70 --out "$T/b.csv")" \
             "$(run_ms "$H" continue --from 40 --to 70 --out "$T/b.csv")")
nb=$(($(wc -l < "$T/b.csv") - 1))
f0=$(now_ms)
for v in $(seq 40 1 70); do "$H" floquet --speed "$v" --out "$T/f_$v.csv" 2>/dev/null; done
f1=$(now_ms)
f10=$(( (f1 - f0) * 10 ))
# 2. the first period doubling
c2=$(median3 "$(run_ms "$H" continue --from 15 --to 18 "${PD[@]}" --out "$T/pd.csv")" \
             "$(run_ms "$H" continue --from 15 --to 18 "${PD[@]}" --out "$T/pd.csv")" \
             "$(run_ms "$H" continue --from 15 --to 18 "${PD[@]}" --out "$T/pd.csv")")
pd=$(awk -F, '$11 == "pd" { print $1 }' "$T/pd.csv")
b2=$(run_ms "$H" bifurcation --param speed --from 15 --to 18 --points 301 "${PD[@]}" \
       --threads "$THREADS" --summary "$T/s.csv" --out "$T/bif.csv")
# the sweep's class (motion, period) against speed: how often it changes, and where near pd
nchange=$(awk -F, 'NR > 1 { c = $2 "/" $3; if (prev != "" && c != prev) n++; prev = c } END { print n + 0 }' "$T/s.csv")
near=$(awk -F, -v p="$pd" 'NR > 1 { c = $2 "/" $3; if (prev != "" && c != prev && $1 > p - 0.05 && pv < p + 0.05) printf "%s %s-%s %s; ", prev, pv, $1, c; prev = c; pv = $1 }' "$T/s.csv")

# 3. the locus of the period doubling
c3=$(median3 "$(run_ms "$H" continue --from 15 --to 18 "${PD[@]}" --locus pd --param2 height --from2 60 --to2 100 --out "$T/lo.csv")" \
             "$(run_ms "$H" continue --from 15 --to 18 "${PD[@]}" --locus pd --param2 height --from2 60 --to2 100 --out "$T/lo.csv")" \
             "$(run_ms "$H" continue --from 15 --to 18 "${PD[@]}" --locus pd --param2 height --from2 60 --to2 100 --out "$T/lo.csv")")
nl=$(($(wc -l < "$T/lo.csv") - 1))
vmin=$(awk -F, 'NR > 1 && (m == "" || $1 < m) { m = $1; h = $2 } END { printf "%.4f km/h at %.2f mm", m, h }' "$T/lo.csv")
m3=$(run_ms "$H" map --param speed --from 15 --to 18 --points 31 --param2 height --from2 60 \
       --to2 100 --points2 21 "${PD[@]}" --threads "$THREADS" --out "$T/map.csv")

echo "| question | continuation s | brute force s | × | found |"
echo "|---|---:|---:|---:|---|"
echo "| period-1 branch 40-70 km/h with multipliers | $(sec "$c1") ($nb orbits) | $(sec "$f10") (floquet per 0.1 km/h: 31 timed × 10) | $(ratio "$c1" "$f10") | |"
echo "| first period doubling, 15-18 km/h | $(sec "$c2") | $(sec "$b2") (bifurcation --summary, 301 points, $THREADS threads) | $(ratio "$c2" "$b2") | continue: pd at $pd km/h; the sweep's class changes $nchange times, within 0.05 km/h of it: ${near:-none} |"
echo "| where that period doubling lies, 15-18 km/h × 60-100 mm | $(sec "$c3") ($nl locus points) | $(sec "$m3") (map 31 × 21, $THREADS threads) | $(ratio "$c3" "$m3") | the locus's smallest speed: $vmin |"
