#!/usr/bin/env bash
# gearpi bifurcation (docs/CHAOS.md §5) on a short sweep of C4 over the restitution
# (s = 0.8, 0.85, 0.9, 0.95; 30 + 150 periods per attractor, about 1 s of CPU):
#  - the two files with their headers; every (direction, value, branch) of lyapunov.csv has
#    exactly --points rows in bifurcation.csv;
#  - s = 0.8 is a stable period-1 response (docs/CHAOS.md §3: multipliers -0.912, -0.328):
#    its kept states coincide (period 1), its exponent is ln 0.912 = -0.0921 per period and
#    equals the one gearpi lyapunov gives from the same state (a separate run);
#  - s = 0.95 is chaotic: lambda1 > 0.3 per period, period 0, the states spread over the gap;
#  - the same bits with 1 and 2 threads, and (if mpirun and an MPI build exist) with
#    mpirun -n 2;
#  - the figure is a valid, not blank PNG (tests/png_check.c), the points are in its data;
#  - two parameters, --points beyond --periods + 1 and a missing -o are refused.
set -u
: "${GEARPI:?set GEARPI to the gearpi program}"
: "${GP_SOURCE_DIR:?set GP_SOURCE_DIR to the source tree}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "${GP_BUILD_DIR:-/tmp}/cli_bifurcation.XXXXXX"
ex=$GP_SOURCE_DIR/examples
ARGS=("$ex/c4.ini" --set sweep.param=model.restitution --set sweep.values=0.8:0.95:0.05
      --set sweep.search=6,4 --transient 30 --periods 150 --points 40)

"$GEARPI" bifurcation "${ARGS[@]}" -o "$work/a" --threads 1 2>"$work/a.err" ||
    bad "run failed: $(cat "$work/a.err")"
expect "$(head -1 "$work/a/bifurcation.csv")" "param,direction,branch,x,v" "bifurcation.csv header"
expect "$(head -1 "$work/a/lyapunov.csv")" \
    "param,direction,branch,lambda1_per_period,spread_per_period,period" "lyapunov.csv header"
# every attractor of lyapunov.csv has 40 rows of points
awk -F, 'FNR == 1 { next } NR == FNR { n[$1 "," $2 "," $3]++; next }
         { if (n[$1 "," $2 "," $3] != 40) bad = 1; seen++ }
         END { exit bad || seen < 8 }' "$work/a/bifurcation.csv" "$work/a/lyapunov.csv" &&
    ok || bad "40 points per attractor, both directions, 4 values"
# s = 0.8: period 1, lambda1 = ln 0.9119851887 per period (Floquet multiplier of docs/CHAOS.md)
row=$(awk -F, '($1 - 0.8)^2 < 1e-18 && $2 == "up"' "$work/a/lyapunov.csv" | head -1)
l1=$(echo "$row" | cut -d, -f4)
expect "$(echo "$row" | cut -d, -f6)" 1 "s = 0.8 period"
awk_true "($l1 - log(0.9119851887))^2 < 1e-10" && ok || bad "s = 0.8 lambda1 $l1 per period"
awk -F, '($1 - 0.8)^2 < 1e-18 && $2 == "up" { if (NR > 1 && !init) { x = $4; v = $5; init = 1 }
         d = ($4 - x)^2 + ($5 - v)^2; if (d > 1e-16) bad = 1 } END { exit bad || !init }' \
    "$work/a/bifurcation.csv" && ok || bad "s = 0.8: the kept states coincide"
# the same exponent from gearpi lyapunov started at the first kept state minus its periods:
# its start (the branch's state) is a point of the orbit, so a run from any kept state
# gives the same multipliers
start=$(awk -F, '($1 - 0.8)^2 < 1e-18 && $2 == "up" { print $4 "," $5; exit }' "$work/a/bifurcation.csv")
"$GEARPI" lyapunov "$ex/c4.ini" --set model.restitution=0.8 --start "$start" --transient 30 \
    --periods 150 --no-01 >"$work/l.csv" 2>/dev/null || bad "gearpi lyapunov failed"
l1b=$(sed -n 2p "$work/l.csv" | cut -d, -f3)
awk_true "($l1 - $l1b)^2 < 1e-12" && ok || bad "lyapunov from the kept state $l1b against $l1"
# s = 0.95: chaotic
awk -F, '($1 - 0.95)^2 < 1e-18 { n++; if (!($4 > 0.3) || $6 != 0) bad = 1 } END { exit bad || n < 2 }' \
    "$work/a/lyapunov.csv" && ok || bad "s = 0.95 chaotic in both directions: $(grep ^0.95 "$work/a/lyapunov.csv")"
awk -F, '($1 - 0.95)^2 < 1e-18 && $2 == "up" { if ($4 < lo || !n) lo = $4; if ($4 > hi || !n) hi = $4; n++ }
         END { exit !(n == 40 && hi - lo > 0.5 && lo >= -1 && hi <= 1) }' "$work/a/bifurcation.csv" &&
    ok || bad "s = 0.95: the states spread over the gap"

# threads and processes do not change a bit
"$GEARPI" bifurcation "${ARGS[@]}" -o "$work/b" --threads 2 --no-plot -q 2>"$work/b.err" ||
    bad "2 threads failed: $(cat "$work/b.err")"
for f in bifurcation.csv lyapunov.csv; do
    cmp -s "$work/a/$f" "$work/b/$f" && ok || bad "$f differs between 1 and 2 threads"
done
[ -e "$work/b/bifurcation.png" ] && bad "--no-plot drew the figure" || ok
if command -v mpirun >/dev/null 2>&1 && "$GEARPI" bifurcation --help | grep -q "MPI enabled"; then
    [ "$(id -u)" -eq 0 ] && export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
    export OMPI_MCA_rmaps_base_oversubscribe=1
    export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
    OMP_NUM_THREADS=1 mpirun -n 2 "$GEARPI" bifurcation "${ARGS[@]}" -o "$work/m" --no-plot -q \
        2>"$work/m.err" || bad "mpirun -n 2 failed: $(cat "$work/m.err")"
    for f in bifurcation.csv lyapunov.csv; do
        cmp -s "$work/a/$f" "$work/m/$f" && ok || bad "$f differs under mpirun -n 2"
    done
else
    echo "cli_bifurcation: no mpirun or no MPI build: the MPI comparison is skipped"
fi

# the figure
if command -v gnuplot >/dev/null 2>&1; then
    "${CC:-cc}" -std=c11 -O2 -Wall -Wextra -o "$work/png_check" "$GP_SOURCE_DIR/tests/png_check.c" -lz ||
        bad "cannot build png_check"
    "$work/png_check" "$work/a/bifurcation.png" --min-colours 3 --min-ink 0.02 >/dev/null && ok ||
        bad "bifurcation.png blank or invalid"
    n_dat=$(awk '/^$/ { blank++ } !/^#/ && NF == 2 && blank < 2 && $1 != "NaN" { n++ } END { print n + 0 }' \
        "$work/a/bifurcation.dat")
    n_csv=$(awk -F, '$2 == "up"' "$work/a/bifurcation.csv" | wc -l)
    expect "$n_dat" "$n_csv" "points swept up in the figure's data"
else
    echo "cli_bifurcation: no gnuplot: the figure is not checked"
fi

# --random: the peaks of the steady density; C3 at Omega = 0.7, 0.75 on a coarse grid
RARGS=("$ex/c3_sweep.ini" --set sweep.values=0.7,0.75 --set grid.x=-1.8,3.2,25
       --set grid.v=-1.8,1.8,18 --transient 20 --periods 40 --points 10 --random -q)
"$GEARPI" bifurcation "${RARGS[@]}" -o "$work/r" --no-plot 2>"$work/r.err" ||
    bad "--random failed: $(cat "$work/r.err")"
expect "$(head -1 "$work/r/peaks.csv")" "param,kind,count,peak,x,v,density" "peaks.csv header"
awk -F, 'NR > 1 { n[$1 "," $2]++; c[$1 "," $2] = $3 }
         END { for (k in n) if (n[k] != (c[k] < 16 ? c[k] : 16)) exit 1; exit length(n) != 4 }' \
    "$work/r/peaks.csv" && ok || bad "peaks.csv: count rows per value and kind"
expect "$(head -1 "$work/r/noisy_lyapunov.csv")" "param,lambda1_per_period,se_per_period,paths" \
    "noisy_lyapunov.csv header"
awk -F, 'NR > 1 { n++; if (!($2 < 0 && $3 > 0 && $3 < 0.1 && $4 == 16)) bad = 1 } END { exit bad || n != 2 }' \
    "$work/r/noisy_lyapunov.csv" && ok || bad "noisy exponents: $(cat "$work/r/noisy_lyapunov.csv")"
if command -v mpirun >/dev/null 2>&1 && "$GEARPI" bifurcation --help | grep -q "MPI enabled"; then
    OMP_NUM_THREADS=1 mpirun -n 2 "$GEARPI" bifurcation "${RARGS[@]}" -o "$work/rm" --no-plot \
        2>"$work/rm.err" || bad "--random under mpirun failed: $(cat "$work/rm.err")"
    for f in peaks.csv noisy_lyapunov.csv; do
        cmp -s "$work/r/$f" "$work/rm/$f" && ok || bad "$f differs under mpirun -n 2"
    done
fi

# bad input
"$GEARPI" bifurcation "${ARGS[@]}" -o "$work/c" --set sweep.param2=model.f0 \
    --set sweep.values2=0.1,0.2 2>"$work/e" && bad "two parameters accepted" ||
    { grep -q "one parameter" "$work/e" && ok || bad "two parameters: $(cat "$work/e")"; }
"$GEARPI" bifurcation "${ARGS[@]}" -o "$work/c" --points 152 2>"$work/e" &&
    bad "--points > periods + 1 accepted" || ok
"$GEARPI" bifurcation "$ex/c4.ini" 2>/dev/null; expect $? 2 "missing -o: usage error"
"$GEARPI" bifurcation --help | grep -q "bifurcation.csv" && ok || bad "--help names the outputs"

echo "cli_bifurcation: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
