#!/usr/bin/env bash
# gearpi lyapunov: the CSV on stdout (header, one row per exponent, per_period = per_time x
# T), the summary on stderr (sum of exponents -alpha for C3a; the rattle's predicted sum;
# the 0-1 test's K near 0 for C3a and near 1 for C4), --start, --running, --set, --help and
# the rejection of bad input.
set -u
: "${GEARPI:?set GEARPI to the gearpi program}"
: "${GP_SOURCE_DIR:?set GP_SOURCE_DIR to the source tree}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch
ex=$GP_SOURCE_DIR/examples

# C3a: a period-1 response; both exponents near -alpha/2 = -0.05, sum -alpha
"$GEARPI" lyapunov "$ex/c3a.ini" --transient 50 --periods 400 --running "$work/run.csv" \
    >"$work/c3a.csv" 2>"$work/c3a.err" || bad "c3a run failed: $(cat "$work/c3a.err")"
expect "$(head -1 "$work/c3a.csv")" "i,per_time,per_period,spread_per_time,spread_per_period" "header"
expect "$(wc -l <"$work/c3a.csv")" 3 "rows (header + 2 exponents)"
expect "$(cut -d, -f1 "$work/c3a.csv" | tail -2 | tr '\n' ' ')" "1 2 " "exponent numbers"
T=$(awk -F': ' '/^period:/ {print $2}' "$work/c3a.err")
awk_true "($T - 2 * 3.14159265358979 / 0.85)^2 < 1e-20" && ok || bad "period $T"
# a start outside the rattle gap is refused with a message
"$GEARPI" lyapunov "$ex/c4.ini" --start 2,0 >/dev/null 2>"$work/e" && bad "start outside the gap accepted" ||
    { grep -q "outside the gap" "$work/e" && ok || bad "start outside the gap: $(cat "$work/e")"; }
awk -F, -v T="$T" 'NR > 1 { d = $3 - $2 * T; if (d < 0) d = -d; if (d > 1e-12) exit 1 }' \
    "$work/c3a.csv" && ok || bad "per_period = per_time x T"
awk -F, 'NR > 1 { if ($2 > -0.049 || $2 < -0.051) exit 1 }' "$work/c3a.csv" && ok ||
    bad "C3a exponents near -0.05: $(cat "$work/c3a.csv")"
sum=$(awk -F': ' '/^sum of exponents/ {print $2}' "$work/c3a.err")
awk_true "($sum + 0.1)^2 < 1e-12" && ok || bad "C3a sum $sum, expected -alpha = -0.1"
K=$(awk -F': ' '/^0-1 test K/ {print $2}' "$work/c3a.err")
awk_true "$K < 0.1 && $K > -0.1" && ok || bad "C3a K = $K"
expect "$(head -1 "$work/run.csv")" "period,lambda1,lambda2" "running header"
expect "$(wc -l <"$work/run.csv")" 401 "running rows"
last=$(tail -1 "$work/run.csv" | cut -d, -f2)
first=$(sed -n 2p "$work/c3a.csv" | cut -d, -f2)
awk_true "($last - $first)^2 < 1e-24" && ok || bad "last running estimate $last against $first"
expect "$(tail -1 "$work/run.csv" | cut -d, -f1)" 450 "running: period numbers count the transient"

# C4 (rattle, s = 0.9): chaotic, largest exponent > 0, K near 1, sum as predicted
"$GEARPI" lyapunov "$ex/c4.ini" --transient 100 --periods 1000 >"$work/c4.csv" \
    2>"$work/c4.err" || bad "c4 run failed"
l1=$(sed -n 2p "$work/c4.csv" | cut -d, -f2)
awk_true "$l1 > 0.03" && ok || bad "C4 largest exponent $l1"
K=$(awk -F': ' '/^0-1 test K/ {print $2}' "$work/c4.err")
awk_true "$K > 0.9" && ok || bad "C4 K = $K"
sum=$(awk -F': ' '/^sum of exponents/ {print $2}' "$work/c4.err")
pred=$(awk -F': ' '/^predicted sum/ {print $2}' "$work/c4.err")
awk_true "($sum - $pred)^2 < 1e-12" && ok || bad "C4 sum $sum, predicted $pred"

# --set and --start reach the run: s = 0.8 from (0, 0.5) is periodic; the other C3b attractor
"$GEARPI" lyapunov "$ex/c4.ini" --set model.restitution=0.8 --periods 300 --transient 100 \
    >"$work/c4s.csv" 2>"$work/c4s.err" || bad "c4 s = 0.8 failed"
l1=$(sed -n 2p "$work/c4s.csv" | cut -d, -f2)
awk_true "$l1 < 0" && ok || bad "C4 at s = 0.8: largest exponent $l1"
"$GEARPI" lyapunov "$ex/c3b.ini" --start 1.6944,-0.0472 --periods 200 --no-01 \
    >"$work/c3b.csv" 2>"$work/c3b.err" || bad "c3b --start failed"
grep -q "0 kink crossings" "$work/c3b.err" && ok || bad "C3b's contact attractor: $(cat "$work/c3b.err")"
grep -q "^0-1 test" "$work/c3b.err" && bad "--no-01 printed K" || ok

# --noise: C3a with its noise, 8 paths; the sum of the exponents stays -alpha on every path
# (trace of J constant), the standard errors are given, the bits do not depend on --threads
for t in 1 2; do
    "$GEARPI" lyapunov "$ex/c3a.ini" --noise --samples 8 --transient 20 --periods 40 --steps 12 \
        --threads $t >"$work/noise$t.csv" 2>"$work/noise$t.err" || bad "--noise run failed: $(cat "$work/noise$t.err")"
done
expect "$(head -1 "$work/noise1.csv")" "i,per_time,per_period,se_per_time,se_per_period" "--noise header"
cmp -s "$work/noise1.csv" "$work/noise2.csv" && ok || bad "--noise differs between 1 and 2 threads"
sum=$(awk -F': ' '/^sum of exponents/ {print $2}' "$work/noise1.err")
awk_true "($sum + 0.1)^2 < 1e-18" && ok || bad "--noise C3a sum $sum, expected -alpha = -0.1"
awk -F, 'NR > 1 { if (!($4 > 0 && $4 < 0.01)) exit 1 }' "$work/noise1.csv" && ok ||
    bad "--noise standard errors: $(cat "$work/noise1.csv")"
grep -q "^paths: 8, 40 periods each after 20, 12 steps a period, seed 1" "$work/noise1.err" && ok ||
    bad "--noise summary: $(cat "$work/noise1.err")"

# help and bad input
"$GEARPI" lyapunov --help >"$work/help" 2>&1 && ok || bad "--help status"
grep -q "saltation" "$work/help" && grep -q "stdout" "$work/help" && grep -q "0-1 test" \
    "$work/help" && ok || bad "--help text"
for args in "--periods 0 $ex/c3a.ini" "--start 1 $ex/c3a.ini" "--qr x $ex/c3a.ini" \
    "--blocks 50 --periods 10 $ex/c3a.ini" "--noise --samples 1 $ex/c3a.ini" "" "$ex/c3a.ini $ex/c3b.ini" "$work/missing.ini"; do
    # shellcheck disable=SC2086
    "$GEARPI" lyapunov $args >/dev/null 2>"$work/e"
    rc=$?
    if [ $rc -ne 0 ] && [ -s "$work/e" ]; then ok; else bad "lyapunov $args: status $rc"; fi
done

echo "cli_lyapunov: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
