#!/usr/bin/env bash
# gearpi det on the d-dimensional cases (docs/CHAOS.md, "d-dimensional models"): C5's time
# history and stroboscopic section with columns named by coordinate, the last section state
# equal to the history's at the same instant, its period-1 solution by Newton (periodic.csv:
# stable, the product of the multipliers e^{-(2 zeta1 + 2 zeta2 nu) T}), --from with d
# numbers, --times, C6's three coordinates, gearpi plot of both meshes. About 2 s.
set -u
: "${GEARPI:?set GEARPI to the gearpi program}"
: "${GP_SOURCE_DIR:?set GP_SOURCE_DIR to the source tree}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch
ex=$GP_SOURCE_DIR/examples

"$GEARPI" det "$ex/c5.ini" -o "$work/c5" --samples 16 2>"$work/c5.err" || bad "c5 det failed: $(cat "$work/c5.err")"
expect "$(head -1 "$work/c5/history.csv")" "t,x1,x2,v1,v2" "C5 history header"
expect "$(head -1 "$work/c5/poincare.csv")" "k,t,x1,x2,v1,v2" "C5 section header"
expect "$(wc -l <"$work/c5/history.csv")" 482 "C5 history rows (30 periods x 16 + 1, header)"
expect "$(wc -l <"$work/c5/poincare.csv")" 32 "C5 section rows"
h=$(tail -1 "$work/c5/history.csv" | cut -d, -f2-5); p=$(tail -1 "$work/c5/poincare.csv" | cut -d, -f3-6)
awk -v a="$h" -v b="$p" 'BEGIN { split(a, x, ","); split(b, y, ","); for (i = 1; i <= 4; i++) { d = x[i] - y[i]; if (d * d > 1e-20) exit 1 } }' &&
    ok || bad "last section state $p against the history's $h"
expect "$(head -1 "$work/c5/periodic.csv" | cut -d, -f1-5)" "period,x1,x2,v1,v2" "periodic.csv header"
expect "$(sed -n 2p "$work/c5/periodic.csv" | cut -d, -f1)" 1 "C5 period 1"
expect "$(sed -n 2p "$work/c5/periodic.csv" | awk -F, '{print $NF}')" 1 "C5 stable"
# the product of the four multipliers (two complex pairs: |mu1|^2 |mu3|^2) is e^{tr T}
awk -F, 'NR == 2 { m1 = $6 * $6 + $7 * $7; m3 = $10 * $10 + $11 * $11; p = m1 * m3;
    e = exp(-0.18 * 2 * 3.14159265358979 / 0.8); d = p - e; if (d * d > 1e-18) exit 1 }' \
    "$work/c5/periodic.csv" && ok || bad "C5 multipliers' product: $(cat "$work/c5/periodic.csv")"
grep -q "^periodic solution: period 1T" "$work/c5.err" && ok || bad "C5 summary: $(cat "$work/c5.err")"

# --from with d numbers and --times in the order given
"$GEARPI" det "$ex/c5.ini" --from 1.3,1.5,0,0 --times 2T,0,T >"$work/times.csv" 2>"$work/e" ||
    bad "--times failed: $(cat "$work/e")"
expect "$(head -1 "$work/times.csv")" "t,x1,x2,v1,v2" "--times header"
expect "$(sed -n 3p "$work/times.csv")" "0,1.3,1.5,0,0" "--times: the start in the given order"
a=$(sed -n 4p "$work/times.csv" | cut -d, -f2-); b=$(sed -n 3p "$work/c5/poincare.csv" | cut -d, -f3-)
expect "$a" "$b" "--times T against the section"
for args in "--from 1,0 -o $work/x $ex/c5.ini" "--from 1,0,0 --times 0 $ex/c5.ini"; do
    # shellcheck disable=SC2086
    "$GEARPI" det $args >/dev/null 2>"$work/e" && bad "det $args accepted" || ok
done

"$GEARPI" det "$ex/c6.ini" -o "$work/c6" --samples 8 --end 20T 2>"$work/c6.err" || bad "c6 det failed"
expect "$(head -1 "$work/c6/history.csv")" "t,x,v,eta" "C6 history header"

if command -v gnuplot >/dev/null 2>&1; then
    "$GEARPI" plot "$work/c5" --kind history,poincare -o "$work/fig" 2>"$work/e" ||
        bad "plot failed: $(cat "$work/e")"
    [ -s "$work/fig-history.png" ] && [ -s "$work/fig-poincare.png" ] && ok || bad "plot files"
    grep -q "(x1, v1)" "$work/fig-poincare.gp" && grep -q "(x2, v2)" "$work/fig-poincare.gp" &&
        ok || bad "the figure names both meshes"
else
    echo "cli_det_nd: no gnuplot: the figures are not checked"
fi
"$GEARPI" det --help | grep -q "d-dimensional cases" && ok || bad "--help on d > 2"

echo "cli_det_nd: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
