#!/usr/bin/env bash
# gearpi pi --steady: --help explains it; C3a on a coarse grid (25 x 18 cells, closed-form)
# from its periodic steady state: the table (lambda_1, |lambda_2|, gap, residual,
# applications, stepping estimate), the default outputs 0, T/4, T/2, 3T/4, T, the density at
# T equal to the one at 0 (periodic: that is what it is), the steady density against a long
# stepped run from the initial Gaussian (60 periods: its residual |lambda_2|^60 ~ 1e-11 for
# |lambda_2| ~ 0.62, below the tolerance 1e-7 used, each density divided by its mass as the
# box leaks 1.2e-6 a period), explicit --set time.end/time.output kept, the steady_*
# attributes in the file; a near-period-2 case (the piecewise model in permanent contact,
# one step of half a damped natural period): reported with what it means, and as a warning;
# the case keys steady_tol, steady_gap_min, steady_method, steady_anderson_depth (depth 5
# against 30: more applications, the same density) and steady_anderson_max (Arnoldi takes
# over), bad values refused; Arnoldi alone refused for the spline's continued tail.
set -u
: "${GEARPI:?}" "${GP_SOURCE_DIR:?}" "${GP_BUILD_DIR:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_steady.XXXXXX"
tmp=$work
CASE="$GP_SOURCE_DIR/examples/c3a.ini"
SMALL=(--set grid.x=-1.8,3.2,25 --set grid.v=-1.8,1.8,18 --threads 2)

out=$("$GEARPI" pi --help) && ok || bad "--help exit status"
echo "$out" | grep -q -- "--steady" && echo "$out" | grep -q "eigenvector" && echo "$out" | grep -q "2T" &&
  ok || bad "--help explains --steady"

"$GEARPI" pi "$CASE" -o "$tmp/s.h5" "${SMALL[@]}" --steady 2>"$tmp/s.err" && ok || bad "steady run: $(cat "$tmp/s.err")"
for word in "lambda_1" "|lambda_2|" "gap" "residual" "applications" "stepping"; do
  grep -qF -- "$word" "$tmp/s.err" && ok || bad "table lacks $word: $(cat "$tmp/s.err")"
done
res=$(awk '$1 == "residual" { print $2 }' "$tmp/s.err")
awk -v r="$res" 'BEGIN { exit !(r != "" && r + 0 <= 1e-10) }' && ok || bad "residual $res above 1e-10"
mom=$("$GEARPI" export "$tmp/s.h5" --what moments) && ok || bad "export moments"
[ "$(echo "$mom" | wc -l)" = 6 ] && ok || bad "5 output times expected: $mom"
T=$(awk -F, 'NR == 6 { print $1 }' <<<"$mom")
echo "$mom" | awk -F, -v T="$T" 'NR > 1 { want = (NR - 2) * T / 4; if ((($1 - want) / T)^2 > 1e-20) bad = 1 } END { exit bad }' &&
  ok || bad "outputs not at 0, T/4, T/2, 3T/4, T: $mom"

# L1 distance of two native tables (x,v,w,p), each divided by its mass
l1() {
  paste -d, "$1" "$2" | awk -F, 'NR > 1 { m1 += $3 * $4; m2 += $7 * $8; w[NR] = $3; a[NR] = $4; b[NR] = $8 }
    END { d = 0; for (i in w) { t = a[i] / m1 - b[i] / m2; d += w[i] * (t < 0 ? -t : t) } print d }'
}
"$GEARPI" export "$tmp/s.h5" --what native --time 0 >"$tmp/p0.csv" && ok || bad "export native at 0"
"$GEARPI" export "$tmp/s.h5" --what native --time T >"$tmp/pT.csv" && ok || bad "export native at T"
d=$(l1 "$tmp/p0.csv" "$tmp/pT.csv")
awk -v d="$d" 'BEGIN { exit !(d <= 1e-9) }' && ok || bad "steady density at T differs from that at 0 by $d"

"$GEARPI" pi "$CASE" -o "$tmp/l.h5" "${SMALL[@]}" --set time.end=60T --set time.output=60T -q 2>"$tmp/l.err" &&
  ok || bad "long stepping run: $(cat "$tmp/l.err")"
"$GEARPI" export "$tmp/l.h5" --what native >"$tmp/l.csv" && ok || bad "export long run"
d=$(l1 "$tmp/p0.csv" "$tmp/l.csv")
awk -v d="$d" 'BEGIN { exit !(d <= 1e-7) }' && ok || bad "steady vs 60 stepped periods: L1 $d"
echo "steady vs 60 stepped periods: L1 = $d"

"$GEARPI" pi "$CASE" -o "$tmp/e.h5" "${SMALL[@]}" --steady --set time.end=2T --set "time.output=1.5T,2T" -q 2>/dev/null &&
  ok || bad "steady with explicit times"
[ "$("$GEARPI" export "$tmp/e.h5" --what moments | wc -l)" = 3 ] && ok || bad "explicit output times not kept"
"$GEARPI" export "$tmp/e.h5" --what native --time 2T >"$tmp/e2.csv" && ok || bad "export at 2T"
d=$(l1 "$tmp/p0.csv" "$tmp/e2.csv")
awk -v d="$d" 'BEGIN { exit !(d <= 1e-9) }' && ok || bad "steady density at 2T differs from that at 0 by $d"

for a in steady_lambda1 steady_lambda2_re steady_gap steady_residual steady_applications steady_period2; do
  grep -qa "$a" "$tmp/s.h5" && ok || bad "attribute $a not in the result"
done
grep -qa "steady_lambda1" "$tmp/l.h5" && bad "steady attributes in a run without --steady" || ok

# near period 2: u'' + 0.02 u' + (u - 1) = 3 + xi about u = 4, one step dt = pi / omega_d
cat >"$tmp/p2.ini" <<'EOF'
[model]
type = piecewise
alpha = 0.02
f0 = 3
f1 = 0
omega = 1
kappa1 = 1
kappa2 = 1
[noise]
D = 0.0016
[initial]
mean = 4.3, 0
var = 0.02, 0.02
[grid]
x = 2.6, 5.4, 30
v = -1.4, 1.4, 30
points = 2
[time]
dt = 3.14175
end = 3.14175
[pi]
scheme = closed-form
EOF
"$GEARPI" pi "$tmp/p2.ini" -o "$tmp/p2.h5" --steady --threads 2 2>"$tmp/p2.err" && ok || bad "period-2 run: $(cat "$tmp/p2.err")"
grep -q "period 2T" "$tmp/p2.err" && grep -q "nearly repeats only every 2T" "$tmp/p2.err" &&
  ok || bad "period 2T not reported: $(cat "$tmp/p2.err")"
grep -q "warning: steady state" "$tmp/p2.err" && ok || bad "period 2T not a warning of the result"

# the case keys [pi] steady_tol and steady_gap_min: the target and the fall-back threshold
# the run reports, and a forced fall-back (gap_min above C3a's gap 0.33) that steps instead
"$GEARPI" pi "$CASE" -o "$tmp/k1.h5" --steady "${SMALL[@]}" --set pi.steady_tol=1e-6 \
  2>"$tmp/k1.err" && grep -q "target 1e-06" "$tmp/k1.err" && ok ||
  bad "steady_tol not used: $(cat "$tmp/k1.err")"
"$GEARPI" pi "$CASE" -o "$tmp/k2.h5" --steady "${SMALL[@]}" --set pi.steady_gap_min=0.9 \
  2>"$tmp/k2.err" && grep -q "fell back to stepping" "$tmp/k2.err" && ok ||
  bad "steady_gap_min not used: $(cat "$tmp/k2.err")"
"$GEARPI" pi "$CASE" -o "$tmp/k3.h5" --steady "${SMALL[@]}" --set pi.steady_tol=2 2>"$tmp/k3.err"
[ $? -eq 1 ] && grep -q "steady_tol" "$tmp/k3.err" && [ ! -e "$tmp/k3.h5" ] && ok ||
  bad "steady_tol = 2 accepted: $(cat "$tmp/k3.err")"
# [pi] steady_method: Anderson acceleration by default, ARPACK alone on request, both to the
# same density: each is within residual / gap = 1e-10 / 0.33 of the fixed point, so their
# L1 distance at every output must be below 2e-9 (measured 1e-10)
grep -q "(Anderson acceleration)" "$tmp/k1.err" && ok || bad "default method not Anderson: $(cat "$tmp/k1.err")"
"$GEARPI" pi "$CASE" -o "$tmp/k4.h5" --steady "${SMALL[@]}" --set pi.steady_method=arnoldi \
  2>"$tmp/k4.err" && grep -q "one-period operator P (ARPACK)" "$tmp/k4.err" && ok ||
  bad "steady_method = arnoldi not used: $(cat "$tmp/k4.err")"
"$GEARPI" pi "$CASE" -o "$tmp/k5.h5" --steady "${SMALL[@]}" 2>/dev/null &&
  "$GEARPI" compare "$tmp/k4.h5" "$tmp/k5.h5" --csv > "$tmp/k45.csv" 2>&1 &&
  awk -F, 'NR > 1 { n++; if (!($4 < 2e-9)) bad = 1 } END { exit !(n >= 5 && !bad) }' \
    "$tmp/k45.csv" && ok || bad "the two methods differ: $(cat "$tmp/k45.csv")"
"$GEARPI" pi "$CASE" -o "$tmp/k6.h5" --steady "${SMALL[@]}" --set pi.steady_method=power \
  2>"$tmp/k6.err"
[ $? -eq 1 ] && grep -q "steady_method" "$tmp/k6.err" && [ ! -e "$tmp/k6.h5" ] && ok ||
  bad "steady_method = power accepted: $(cat "$tmp/k6.err")"
# [pi] steady_anderson_depth and steady_anderson_max change the solve: depth 5 needs more
# applications than the default 30 (measured 28 against 22) and reaches the same density
# (each within residual / gap of the fixed point: L1 below 2e-9 at every output, measured
# 1.1e-10); a budget of 2 applications hands over to Arnoldi (said so), residual <= 1e-10
apps() { awk '$1 == "applications" { print $2 }' "$1"; }
"$GEARPI" pi "$CASE" -o "$tmp/k7.h5" --steady "${SMALL[@]}" --set pi.steady_anderson_depth=5 \
  2>"$tmp/k7.err" && ok || bad "steady_anderson_depth = 5: $(cat "$tmp/k7.err")"
"$GEARPI" pi "$CASE" -o "$tmp/k8.h5" --steady "${SMALL[@]}" 2>"$tmp/k8.err" && ok || bad "default"
a7=$(apps "$tmp/k7.err") a8=$(apps "$tmp/k8.err")
[ -n "$a7" ] && [ -n "$a8" ] && [ "$a7" -gt "$a8" ] && ok ||
  bad "depth 5: $a7 applications, depth 30: $a8 (expected more with depth 5)"
"$GEARPI" compare "$tmp/k7.h5" "$tmp/k8.h5" --csv >"$tmp/k78.csv" 2>&1 &&
  awk -F, 'NR > 1 { n++; if (!($4 < 2e-9)) bad = 1 } END { exit !(n >= 5 && !bad) }' \
    "$tmp/k78.csv" && ok || bad "depth 5 and 30 differ: $(cat "$tmp/k78.csv")"
echo "steady_anderson_depth 5: $a7 applications, 30: $a8"
"$GEARPI" pi "$CASE" -o "$tmp/k9.h5" --steady "${SMALL[@]}" --set pi.steady_anderson_max=2 \
  2>"$tmp/k9.err" && grep -q "not converged after 2 applications.*Arnoldi instead" "$tmp/k9.err" &&
  ok || bad "steady_anderson_max = 2 not used: $(cat "$tmp/k9.err")"
res=$(awk '$1 == "residual" { print $2 }' "$tmp/k9.err")
awk -v r="$res" 'BEGIN { exit !(r != "" && r + 0 <= 1e-10) }' && ok ||
  bad "residual $res above 1e-10 after Arnoldi took over"
for bad_set in "pi.steady_anderson_depth=101" "pi.steady_anderson_max=0" \
  "pi.steady_method=arnoldi --set pi.steady_anderson_depth=5"; do
  # shellcheck disable=SC2086
  "$GEARPI" pi "$CASE" -o "$tmp/k10.h5" --steady "${SMALL[@]}" --set $bad_set 2>"$tmp/k10.err"
  [ $? -eq 1 ] && grep -q "steady_anderson" "$tmp/k10.err" && [ ! -e "$tmp/k10.h5" ] && ok ||
    bad "$bad_set accepted: $(cat "$tmp/k10.err")"
done
# the spline's continued tail has no linear steps: Arnoldi alone is refused with the reason
# (the accelerated solve with the tail: test_steady_tail)
"$GEARPI" pi "$CASE" -o "$tmp/k11.h5" --steady "${SMALL[@]}" --set pi.scheme=spline \
  --set pi.spline.outside=tail --set pi.steady_method=arnoldi 2>"$tmp/k11.err"
[ $? -ne 0 ] && grep -q "tail is not linear" "$tmp/k11.err" && grep -q "Anderson" "$tmp/k11.err" &&
  ok || bad "Arnoldi alone with the tail: $(cat "$tmp/k11.err")"

# with an absorbing region: the quasi-stationary density, its survival per period, escape
# rate and mean first passage in the table and the file; the run's own survival after one
# period from it is that survival ratio (S(T)/S(0), 1e-9: the residual target is 1e-10)
FI="$GP_SOURCE_DIR/examples/c3a-first-impact.ini"
"$GEARPI" pi "$FI" -o "$tmp/q.h5" --steady "${SMALL[@]}" --set noise.S0=0.004 2>"$tmp/q.err" &&
  ok || bad "quasi-stationary run: $(cat "$tmp/q.err")"
for word in "quasi-stationary" "escape rate" "first passage  mean time" "periods counting"; do
  grep -qF -- "$word" "$tmp/q.err" && ok || bad "quasi-stationary table lacks $word: $(cat "$tmp/q.err")"
done
ratio=$(awk '$1 == "survival" && $3 == "per" { print $2 }' "$tmp/q.err")
"$GEARPI" export "$tmp/q.h5" --what survival >"$tmp/q.csv" && ok || bad "export survival"
d=$(awk -F, -v r="$ratio" 'NR == 2 { s0 = $2 } NR > 1 { s = $2 } END { d = s / s0 - r; print (d < 0 ? -d : d) }' "$tmp/q.csv")
awk -v d="$d" -v r="$ratio" 'BEGIN { exit !(r > 0.9 && r < 1 && d <= 1e-9) }' && ok ||
  bad "survival over the period from the quasi-stationary density vs ratio $ratio: $d"
for a in quasi_stationary qs_survival_ratio qs_escape_rate qs_mean_first_passage qs_mean_periods; do
  grep -qa "$a" "$tmp/q.h5" && ok || bad "attribute $a missing"
done
"$GEARPI" pi "$FI" -o "$tmp/q0.h5" "${SMALL[@]}" --set time.end=1T --set time.output=1T -q 2>/dev/null &&
  ok || bad "first-passage run without --steady"
grep -qa "qs_escape_rate" "$tmp/q0.h5" && bad "qs attributes without --steady" || ok

echo "cli_steady: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
