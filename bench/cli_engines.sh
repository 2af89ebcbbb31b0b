#!/usr/bin/env bash
# cli_engines.sh - the sweep commands as a user runs them: the default engine (batched)
# against --engine scalar (dop853, rtol 1e-10), whole processes, in the same run.
#
#   bash bench/cli_engines.sh [HUMPDYN]      (make bench runs it with build/humpdyn)
#
# Each row: the command with the default engine (median wall time of 3 runs), the same
# with --engine scalar (1 run; where the scalar run would take minutes it runs on a
# tenth of the points and is scaled by 10, said so), the ratio, and the largest
# difference of the outputs over the points both computed: Poincare samples (m) for
# bifurcation, classes and lambda1 for map and --summary. Prints a markdown table.
set -euo pipefail
H=${1:-build/humpdyn}
[ -x "$H" ] || { echo "cli_engines.sh: $H is not an executable (build first)" >&2; exit 2; }
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
THREADS=${THREADS:-2}

source "$(dirname "$0")/lib.bash"

# max |a - b| of numeric column C (1-based) between two CSVs with the same rows
maxdiff() {
  paste -d, "$1" "$2" | awk -F, -v c="$3" -v n="$(head -n 1 "$1" | tr ',' '\n' | wc -l)" \
    'NR > 1 && $c != "" && $(c + n) != "" { e = $c - $(c + n); if (e < 0) e = -e; if (e > m) m = e }
     END { printf "%.2g", m + 0 }'
}
# rows whose columns C1,C2 (class) differ
classdiff() {
  paste -d, "$1" "$2" | awk -F, -v a="$3" -v b="$4" -v n="$(head -n 1 "$1" | tr ',' '\n' | wc -l)" \
    'NR > 1 && ($a != $(a + n) || $b != $(b + n)) { k++ } END { print k + 0 }'
}

echo "# $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), $(nproc) CPUs, load $(cut -d' ' -f1 /proc/loadavg), --threads $THREADS"
echo
echo "| command | default engine s | --engine scalar s | × | agreement |"
echo "|---|---:|---:|---:|---|"

# W2 through the CLI: 1000 speeds, 500 + 100 periods
BIF=(bifurcation --from 40 --to 70 --transient 500 --record 100 --threads "$THREADS" --quiet)
a=()
for _ in 1 2 3; do a+=("$(run_ms "$H" "${BIF[@]}" --points 1000 --out "$T/b.csv")")
done
ms=$(median3 "${a[@]}")
# the scalar engine on every 10th speed (101 points: 40, 40.3, ...), scaled by 10
s=$(run_ms "$H" "${BIF[@]}" --points 101 --engine scalar --out "$T/bs.csv")
"$H" "${BIF[@]}" --points 101 --out "$T/b101.csv"
d=$(maxdiff "$T/b101.csv" "$T/bs.csv" 3)
du=$(maxdiff "$T/b101.csv" "$T/bs.csv" 5)
awk -v a="$ms" -v s="$s" -v d="$d" -v du="$du" 'BEGIN { printf "| bifurcation, 1000 speeds (W2) | %.2f | %.1f (101 speeds × 10) | %.0f | x_s %s m, x_u %s m |\n", a / 1000, s * 10 / 1000, s * 10 / a, d, du }'

# bifurcation --summary: classification and comfort per point
a=()
for _ in 1 2 3; do a+=("$(run_ms "$H" "${BIF[@]}" --points 101 --out "$T/c.csv" --summary "$T/c.sum")")
done
ms=$(median3 "${a[@]}")
s=$(run_ms "$H" "${BIF[@]}" --points 101 --engine scalar --out "$T/cs.csv" --summary "$T/cs.sum")
k=$(classdiff "$T/c.sum" "$T/cs.sum" 2 3)
dl=$(maxdiff "$T/c.sum" "$T/cs.sum" 4)
dv=$(maxdiff "$T/c.sum" "$T/cs.sum" 6)
awk -v a="$ms" -v s="$s" -v k="$k" -v dl="$dl" -v dv="$dv" 'BEGIN { printf "| bifurcation --summary, 101 speeds | %.2f | %.1f | %.1f | classes differ at %d; lambda1 %s 1/s; vs_rms %s m/s² |\n", a / 1000, s / 1000, s / a, k, dl, dv }'

# map 40 x 13 (speed x height 3..15 mm), 500 + 500 periods
MAP=(map --points 40 --points2 13 --threads "$THREADS" --quiet)
a=()
for _ in 1 2 3; do a+=("$(run_ms "$H" "${MAP[@]}" --out "$T/m.csv")")
done
ms=$(median3 "${a[@]}")
s=$(run_ms "$H" "${MAP[@]}" --engine scalar --out "$T/ms.csv")
k=$(classdiff "$T/m.csv" "$T/ms.csv" 3 4)
dl=$(maxdiff "$T/m.csv" "$T/ms.csv" 5)
awk -v a="$ms" -v s="$s" -v k="$k" -v dl="$dl" 'BEGIN { printf "| map 40 speeds × 13 heights | %.2f | %.1f | %.0f | classes differ at %d of 520; lambda1 %s 1/s |\n", a / 1000, s / 1000, s / a, k, dl }'

# regions over speed, 61 points
REG=(regions --from 40 --to 70 --points 61 --resolution 0.05 --threads "$THREADS" --quiet)
a=()
for _ in 1 2 3; do a+=("$(run_ms "$H" "${REG[@]}" --out "$T/r.csv")")
done
ms=$(median3 "${a[@]}")
s=$(run_ms "$H" "${REG[@]}" --engine scalar --out "$T/rs.csv")
same=no
cmp -s "$T/r.csv" "$T/rs.csv" && same=yes
awk -v a="$ms" -v s="$s" -v y="$same" 'BEGIN { printf "| regions, 61 speeds | %.2f | %.1f | %.0f | intervals identical: %s |\n", a / 1000, s / 1000, s / a, y }'

# design: 3 x 3 x 2 candidates, 11 window speeds each
DES=(design --width-points 3 --duty-points 3 --height-points 2 --threads "$THREADS" --quiet)
ms=$(run_ms "$H" "${DES[@]}" --out "$T/d.csv")
s=$(run_ms "$H" "${DES[@]}" --engine scalar --out "$T/ds.csv")
k=$(classdiff "$T/d.csv" "$T/ds.csv" 5 6)
da=$(maxdiff "$T/d.csv" "$T/ds.csv" 12)
awk -v a="$ms" -v s="$s" -v k="$k" -v da="$da" 'BEGIN { printf "| design, 18 candidates | %.2f | %.1f | %.1f | feasibility differs at %d; aw_worst %s m/s² |\n", a / 1000, s / 1000, s / a, k, da }'
