#!/usr/bin/env bash
# gearpi basin on the unforced double-well oscillator x'' + 0.2 x' - x + x^3 = 0 (smooth
# model, eps = f0 = f1 = 0): two stable equilibria (+-1, 0) whose basins are mirror
# images under (x, v) -> (-x, -v), so each attracts half of a symmetric grid. Checks the
# files written (names, headers, shapes, axes), the table on stdout and bad input.
set -u
: "${GEARPI:?set GEARPI to the gearpi program}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch

cat >"$work/well.ini" <<'INI'
[model]
type  = smooth
zeta  = 0.1
eps   = 0
omega = 1
f0    = 0
f1    = 0
a0    = 0
a1    = -1
a3    = 1
[noise]
D = 0.001
[initial]
mean = 1, 0
var  = 0.01, 0.01
[grid]
x = -2, 2, 20
v = -1.5, 1.5, 20
[time]
dt  = T/4
end = 4T
output = 4T
[basin]
nx = 10
nv = 6
max_periods = 300
tol = 1e-6
INI

"$GEARPI" basin "$work/well.ini" -o "$work/out" --set basin.nx=12 >"$work/stdout" 2>"$work/stderr"
check "basin exits 0" test $? -eq 0
check "OUTDIR holds exactly attractors.csv, axes.csv, map.csv" \
    test "$(ls "$work/out" | tr '\n' ' ')" = "attractors.csv axes.csv map.csv "
check "attractors.csv header" test "$(head -1 "$work/out/attractors.csv")" = "id,period,x,v,fraction"
check "two period-1 attractors at (+-1, 0), each attracting half" \
    awk -F, 'NR > 1 { n++; if ($1 != n || $2 != 1) exit 1
        ax = $3 < 0 ? -$3 : $3; if ((ax - 1)^2 + $4^2 > 1e-10) exit 1
        if ($5 != 0.5) exit 1; s += $3 } END { if (n != 2 || s * s > 1e-10) exit 1 }' "$work/out/attractors.csv"
check "map.csv: nv = 6 lines of nx = 12 fields" \
    test "$(awk -F, '{ print NF }' "$work/out/map.csv" | sort -u | tr '\n' ' ')$(wc -l <"$work/out/map.csv")" = "12 6"
check "map.csv: only attractor numbers 1 and 2, mirror-symmetric" \
    awk -F, '{ for (i = 1; i <= NF; i++) { if ($i != 1 && $i != 2) exit 1; m[NR, i] = $i } }
        END { for (r = 1; r <= NR; r++) for (i = 1; i <= 12; i++) if (m[r, i] + m[NR + 1 - r, 13 - i] != 3) exit 1 }' \
    "$work/out/map.csv"
check "axes.csv: header, 12 x rows then 6 v rows of cell centres" \
    awk -F, 'NR == 1 { if ($0 != "axis,index,value") exit 1; next }
        NR <= 13 { if ($1 != "x" || $2 != NR - 2) exit 1; c = -2 + (NR - 2 + 0.5) * 4 / 12; if (($3 - c)^2 > 1e-24) exit 1; next }
        { if ($1 != "v" || $2 != NR - 14) exit 1; c = -1.5 + (NR - 14 + 0.5) * 3 / 6; if (($3 - c)^2 > 1e-24) exit 1 }
        END { if (NR != 19) exit 1 }' "$work/out/axes.csv"
# cell (ix 9, iv 2) = (1.1667, -0.25) has energy v^2/2 - x^2/2 + x^4/4 = -0.186, below the
# saddle's (0): it can never leave the right-hand well
check "a start state below the saddle energy is in its own well" \
    test "$(awk -F, 'NR == 3 { print $10 }' "$work/out/map.csv")" = \
    "$(awk -F, 'NR > 1 && $3 > 0 { print $1 }' "$work/out/attractors.csv")"
check "stdout: the attractor table" \
    test "$(awk '$1 ~ /^[12]$/ && $2 == 1 { n++ } END { print n + 0 }' "$work/stdout")" -eq 2
check "stdout: counts of unsettled start states" grep -q "unsettled 0, escaped 0, failed 0 of 72" "$work/stdout"

# thread count does not change the result
"$GEARPI" basin "$work/well.ini" -o "$work/one" --set basin.nx=12 --threads 1 >/dev/null 2>&1
"$GEARPI" basin "$work/well.ini" -o "$work/two" --set basin.nx=12 --threads 2 >/dev/null 2>&1
check "1 and 2 threads write identical files" \
    cmp -s "$work/one/map.csv" "$work/two/map.csv"
check "... and identical attractors" cmp -s "$work/one/attractors.csv" "$work/two/attractors.csv"

# C3c (docs/MODELS.md §2.2) on a reduced grid: two coexisting stable period-1 solutions, the
# no-impact one (always in drive-side contact, x > 1) and the single-sided impact one
if [ -n "${GP_SOURCE_DIR:-}" ] && [ -f "$GP_SOURCE_DIR/examples/c3-basin.ini" ]; then
    "$GEARPI" basin "$GP_SOURCE_DIR/examples/c3-basin.ini" -o "$work/c3" --set basin.nx=20 \
        --set basin.nv=16 >/dev/null 2>&1
    check "C3 at Omega 0.75: exit 0" test $? -eq 0
    check "C3 at Omega 0.75: two period-1 attractors, one stroboscopic state in contact (x > 1), one separated" \
        awk -F, 'NR > 1 { n++; if ($2 != 1 || $5 < 0.02) exit 1; if ($3 > 1) c++ }
            END { if (n != 2 || c != 1) exit 1 }' "$work/c3/attractors.csv"
else
    echo "FAIL: examples/c3-basin.ini not found (GP_SOURCE_DIR unset?)"
    fail=1
fi

# bad input
"$GEARPI" basin "$work/well.ini" >/dev/null 2>&1
check "no -o is a usage error (2)" test $? -eq 2
"$GEARPI" basin "$work/well.ini" -o "$work/bad" --set basin.nx=0 >/dev/null 2>&1
check "basin.nx = 0 is rejected" test $? -ne 0
check "... and writes nothing" test ! -e "$work/bad"
"$GEARPI" basin "$work/well.ini" -o "$work/bad" --set basin.max_periods=1 >/dev/null 2>&1
check "max_periods = 1 is rejected" test $? -ne 0
"$GEARPI" basin --help | grep -q "attractors.csv"
check "--help describes the files" test $? -eq 0

exit $fail
