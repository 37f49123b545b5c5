#!/usr/bin/env bash
# gearpi bifurcation on a d-dimensional case (docs/CHAOS.md, "d-dimensional models"): C5 over
# mu1 = 0, 0.3, 0.6, one branch per direction: bifurcation.csv with x, v (the first mesh's
# x1, v1) and every coordinate by name, lyapunov.csv; the same bits on 1 and 2 threads; at
# mu1 = 0.3 the largest exponent per period equals ln |mu1| of the Floquet multiplier that
# gearpi det finds by Newton, and the period is 1. About 3 s.
set -u
: "${GEARPI:?set GEARPI to the gearpi program}"
: "${GP_SOURCE_DIR:?set GP_SOURCE_DIR to the source tree}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch
ex=$GP_SOURCE_DIR/examples
args=(--set sweep.param=model.mu1 --set sweep.values=0:0.6:0.3 --transient 100 --periods 60
      --points 10 --no-plot)
for t in 1 2; do
    "$GEARPI" bifurcation "$ex/c5.ini" -o "$work/b$t" "${args[@]}" --threads $t 2>"$work/e$t" ||
        bad "bifurcation failed: $(cat "$work/e$t")"
done
expect "$(head -1 "$work/b1/bifurcation.csv")" "param,direction,branch,x,v,x1,x2,v1,v2" "header"
expect "$(wc -l <"$work/b1/bifurcation.csv")" 61 "rows: 2 directions x 3 values x 10 points"
expect "$(wc -l <"$work/b1/lyapunov.csv")" 7 "lyapunov.csv rows"
awk -F, 'NR > 1 { if ($4 != $6 || $5 != $8) exit 1 }' "$work/b1/bifurcation.csv" && ok ||
    bad "x, v are x1, v1"
cmp -s "$work/b1/bifurcation.csv" "$work/b2/bifurcation.csv" &&
    cmp -s "$work/b1/lyapunov.csv" "$work/b2/lyapunov.csv" && ok || bad "1 and 2 threads differ"
awk -F, 'NR > 1 { if ($6 != 1) exit 1 }' "$work/b1/lyapunov.csv" && ok || bad "period 1: $(cat "$work/b1/lyapunov.csv")"
"$GEARPI" det "$ex/c5.ini" -o "$work/det" --samples 4 --end 60T 2>/dev/null || bad "det failed"
m=$(awk -F, 'NR == 2 { print sqrt($6 * $6 + $7 * $7) }' "$work/det/periodic.csv")
l=$(awk -F, '$1 == 0.29999999999999999 && $2 == "up" { print $4 }' "$work/b1/lyapunov.csv")
s=$(awk -F, '$1 == 0.29999999999999999 && $2 == "up" { print $5 }' "$work/b1/lyapunov.csv")
awk_true "(($l) - log($m))^2 < (3 * $s + 1e-3)^2" && ok || bad "lambda1 T $l against ln|mu1| = ln $m (spread $s)"
"$GEARPI" bifurcation --help | grep -q "d-dimensional cases" && ok || bad "--help on d > 2"
"$GEARPI" bifurcation "$ex/c5.ini" -o "$work/r" "${args[@]}" --random >/dev/null 2>"$work/e" &&
    bad "--random accepted for d = 4" || ok
echo "cli_bifurcation_nd: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
