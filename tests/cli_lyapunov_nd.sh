#!/usr/bin/env bash
# gearpi lyapunov on the d-dimensional cases (docs/CHAOS.md, "d-dimensional models"): C5
# (two-stage, d = 4) has 4 exponents whose sum is the predicted trace -(2 zeta1 + 2 zeta2 nu);
# C6 (OU load, d = 3) has the exponent -lambda; C7 (linear) the sum -trace C; --start takes d
# numbers; the 0-1 test runs; --noise and a start of the wrong length are refused. About 2 s.
set -u
: "${GEARPI:?set GEARPI to the gearpi program}"
: "${GP_SOURCE_DIR:?set GP_SOURCE_DIR to the source tree}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch
ex=$GP_SOURCE_DIR/examples

"$GEARPI" lyapunov "$ex/c5.ini" --transient 400 --periods 200 --running "$work/run.csv" \
    >"$work/c5.csv" 2>"$work/c5.err" || bad "c5 run failed: $(cat "$work/c5.err")"
expect "$(wc -l <"$work/c5.csv")" 5 "C5 rows (header + 4 exponents)"
expect "$(head -1 "$work/run.csv")" "period,lambda1,lambda2,lambda3,lambda4" "C5 running header"
sum=$(awk -F': ' '/^sum of exponents/ {print $2}' "$work/c5.err")
pred=$(awk -F': ' '/^predicted sum/ {print $2}' "$work/c5.err")
awk_true "($sum - $pred)^2 < 1e-18 && ($pred + 0.18)^2 < 1e-24" && ok || bad "C5 sum $sum, predicted $pred"
grep -q "^coordinates: x1 x2 v1 v2" "$work/c5.err" && ok || bad "C5 coordinates: $(cat "$work/c5.err")"
K=$(awk -F': ' '/^0-1 test K/ {print $2}' "$work/c5.err")
awk_true "$K < 0.1 && $K > -0.1" && ok || bad "C5 K = $K"
awk -F, 'NR > 1 { if (!($2 < 0)) exit 1 }' "$work/c5.csv" && ok || bad "C5 exponents: $(cat "$work/c5.csv")"

# --start with d numbers reaches the run (a start on the orbit gives the same exponents)
"$GEARPI" lyapunov "$ex/c5.ini" --transient 50 --periods 200 --no-01 \
    --start 1.2883754921,1.6147980777,0.2082495795,0.1693920890 >"$work/c5s.csv" 2>"$work/c5s.err" ||
    bad "c5 --start failed: $(cat "$work/c5s.err")"
grep -q "start 1.28837549[0-9]* 1.61479807" "$work/c5s.err" && ok || bad "C5 --start: $(cat "$work/c5s.err")"
a=$(sed -n 2p "$work/c5.csv" | cut -d, -f2); b=$(sed -n 2p "$work/c5s.csv" | cut -d, -f2)
awk_true "($a - $b)^2 < 1e-6" && ok || bad "C5 lambda1 $a against $b from the orbit"

# C6: (x, v, eta), the load's exponent -lambda = -0.5
"$GEARPI" lyapunov "$ex/c6.ini" --transient 20 --periods 100 >"$work/c6.csv" 2>"$work/c6.err" ||
    bad "c6 run failed: $(cat "$work/c6.err")"
expect "$(wc -l <"$work/c6.csv")" 4 "C6 rows"
l3=$(sed -n 4p "$work/c6.csv" | cut -d, -f2)
awk_true "($l3 + 0.5)^2 < 1e-12" && ok || bad "C6 lambda3 $l3"

# C7: the sum is -trace C = -0.18
"$GEARPI" lyapunov "$ex/c7.ini" --transient 20 --periods 100 --no-01 >"$work/c7.csv" 2>"$work/c7.err" ||
    bad "c7 run failed: $(cat "$work/c7.err")"
sum=$(awk -F': ' '/^sum of exponents/ {print $2}' "$work/c7.err")
awk_true "($sum + 0.18)^2 < 1e-18" && ok || bad "C7 sum $sum"

"$GEARPI" lyapunov --help >"$work/help" 2>&1 && grep -q "d-dimensional cases" "$work/help" && ok ||
    bad "--help on d > 2"
for args in "--start 1,0 $ex/c5.ini" "--start 1,0,0,0,0 $ex/c5.ini" "--noise $ex/c5.ini"; do
    # shellcheck disable=SC2086
    "$GEARPI" lyapunov $args >/dev/null 2>"$work/e"
    rc=$?
    if [ $rc -ne 0 ] && [ -s "$work/e" ]; then ok; else bad "lyapunov $args: status $rc"; fi
done

echo "cli_lyapunov_nd: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
