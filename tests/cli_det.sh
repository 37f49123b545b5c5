#!/usr/bin/env bash
# gearpi det: the --times output (header, format, values against the exact solution of a
# linear forced oscillator), the files written by -o (names, headers, row counts, sample
# and section times), --from, and the rejection of bad input.
set -u
: "${GEARPI:?set GEARPI to the gearpi program}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch

# x'' + 2 zeta x' + k x = f0 + f1 cos(w t): the smooth model with eps = a0 = a3 = 0.
cat >"$work/linear.ini" <<'INI'
[model]
type  = smooth
zeta  = 0.05
eps   = 0
omega = 1.1
f0    = 0.15
f1    = 0.3
a0    = 0
a1    = 1.2
a3    = 0
[noise]
D = 0.001
[initial]
mean = -0.9, 0.4
var  = 0.01, 0.01
[grid]
x = -3, 3, 20
v = -3, 3, 20
[time]
dt  = T/4
end = 4T
output = 4T
INI

# exact solution at t from (x0, v0) at 0; prints "x v"
exact() {
    awk -v t="$1" 'BEGIN {
        z = 0.05; k = 1.2; F0 = 0.15; F1 = 0.3; w = 1.1; x0 = -0.9; v0 = 0.4
        d = k - w * w; c = 2 * z * w; den = d * d + c * c; A = F1 * d / den; B = F1 * c / den
        wd = sqrt(k - z * z); C1 = x0 - F0 / k - A; C2 = (v0 - w * B + z * C1) / wd
        e = exp(-z * t); co = cos(wd * t); si = sin(wd * t)
        x = F0 / k + A * cos(w * t) + B * sin(w * t) + e * (C1 * co + C2 * si)
        v = -A * w * sin(w * t) + B * w * cos(w * t) + e * ((-z * C1 + wd * C2) * co + (-z * C2 - wd * C1) * si)
        printf "%.17g %.17g\n", x, v }'
}

out=$("$GEARPI" det "$work/linear.ini" --times 25.25T,25.5T,7,26T)
check "--times exits 0" test $? -eq 0
check "--times header is t,x,v" test "$(printf '%s\n' "$out" | head -1)" = "t,x,v"
check "--times prints one line per instant" test "$(printf '%s\n' "$out" | wc -l)" -eq 5
check "--times lines have three fields, x and v with 14 to 17 significant digits (%.17g)" \
    test "$(printf '%s\n' "$out" | tail -n +2 | awk -F, 'NF != 3 { bad++ }
        { for (i = 2; i <= 3; i++) { m = $i; sub(/^-/, "", m); sub(/e.*/, "", m); gsub(/[.]/, "", m);
          sub(/^0+/, "", m); if (length(m) > 17 || length(m) < 14) bad++ } } END { print bad + 0 }')" -eq 0
T=$(awk 'BEGIN { printf "%.17g", 2 * atan2(0, -1) / 1.1 }')
# instants in the order given, each state within 1e-7 of the exact solution (rtol 1e-10)
i=0
for spec in 25.25 25.5 "" 26; do
    i=$((i + 1))
    line=$(printf '%s\n' "$out" | sed -n "$((i + 1))p")
    if [ -n "$spec" ]; then t=$(awk -v s="$spec" -v T="$T" 'BEGIN { printf "%.17g", s * T }'); else t=7; fi
    read -r xe ve <<<"$(exact "$t")"
    check "--times line $i at t = $t matches the exact solution" \
        awk -F, -v t="$t" -v xe="$xe" -v ve="$ve" 'BEGIN { getline; }
            { d = ($1 - t); if (d < 0) d = -d; if (d > 1e-12 * t) exit 1
              d = $2 - xe; if (d < 0) d = -d; if (d > 1e-7) exit 1
              d = $3 - ve; if (d < 0) d = -d; if (d > 1e-7) exit 1 }' <<<"x
$line"
done

# files: -o writes exactly history.csv and poincare.csv
"$GEARPI" det "$work/linear.ini" -o "$work/out/sub" --samples 10 >"$work/stdout"
check "-o exits 0" test $? -eq 0
check "-o writes nothing on stdout" test ! -s "$work/stdout"
check "-o creates OUTDIR with exactly history.csv and poincare.csv" \
    test "$(ls "$work/out/sub" | tr '\n' ' ')" = "history.csv poincare.csv "
check "history.csv header" test "$(head -1 "$work/out/sub/history.csv")" = "t,x,v"
check "history.csv has 10 samples per period over 4T, both ends" \
    test "$(tail -n +2 "$work/out/sub/history.csv" | wc -l)" -eq 41
check "history.csv times are uniform from 0 to 4T" \
    awk -F, -v T="$T" 'NR > 1 { t = (NR - 2) * 4 * T / 40; d = $1 - t; if (d < 0) d = -d; if (d > 1e-12) exit 1 }' \
    "$work/out/sub/history.csv"
check "history.csv starts at the initial mean" test "$(sed -n 2p "$work/out/sub/history.csv")" = "0,-0.90000000000000002,0.40000000000000002"
read -r xe ve <<<"$(exact "$(awk -v T="$T" 'BEGIN { printf "%.17g", 4 * T }')")"
check "history.csv ends at the exact state at 4T" \
    awk -F, -v xe="$xe" -v ve="$ve" 'END { d = $2 - xe; e = $3 - ve; if (d*d + e*e > 1e-14) exit 1 }' \
    "$work/out/sub/history.csv"
check "poincare.csv header" test "$(head -1 "$work/out/sub/poincare.csv")" = "k,t,x,v"
check "poincare.csv has k = 0..4 at t = kT" \
    awk -F, -v T="$T" 'NR > 1 { if ($1 != NR - 2) exit 1; d = $2 - $1 * T; if (d < 0) d = -d; if (d > 1e-12) exit 1 }
        END { if (NR != 6) exit 1 }' "$work/out/sub/poincare.csv"
# the two files come from separate integrations (different step sequences): agree to 1e-8
check "poincare.csv rows agree with history.csv rows at t = kT" \
    awk -F, 'NR == FNR { if (FNR > 1 && (FNR - 2) % 10 == 0) { x[(FNR - 2) / 10] = $2; v[(FNR - 2) / 10] = $3 }; next }
        FNR > 1 { d = $3 - x[$1]; e = $4 - v[$1]; if (d*d + e*e > 1e-16) exit 1; n++ } END { if (n != 5) exit 1 }' \
    "$work/out/sub/history.csv" "$work/out/sub/poincare.csv"

# --from and --end
"$GEARPI" det "$work/linear.ini" -o "$work/from" --from 0.25,-0.5 --end 2.5T --samples 4
check "--from/--end exit 0" test $? -eq 0
check "--from sets the first state" test "$(sed -n 2p "$work/from/history.csv")" = "0,0.25,-0.5"
check "--end 2.5T gives 11 samples and sections k = 0, 1, 2" \
    test "$(tail -n +2 "$work/from/history.csv" | wc -l) $(tail -n +2 "$work/from/poincare.csv" | cut -d, -f1 | tr '\n' ' ')" = "11 0 1 2 "

# bad input
"$GEARPI" det "$work/linear.ini" >/dev/null 2>&1
check "no -o and no --times is a usage error (2)" test $? -eq 2
"$GEARPI" det "$work/linear.ini" -o "$work/bad" --from 1 >/dev/null 2>&1
check "--from with one number is a usage error (2)" test $? -eq 2
"$GEARPI" det "$work/linear.ini" --times 1,-1 >/dev/null 2>"$work/err"
check "--times before the start fails" test $? -ne 0
check "... with a message" grep -q "before the start" "$work/err"
"$GEARPI" det "$work/linear.ini" --times 2Q >/dev/null 2>&1
check "a malformed time is rejected" test $? -ne 0
"$GEARPI" det "$work/missing.ini" --times 1 >/dev/null 2>&1
check "a missing case file fails" test $? -ne 0
"$GEARPI" det --help | grep -q "poincare.csv"
check "--help describes the files" test $? -eq 0

exit $fail
