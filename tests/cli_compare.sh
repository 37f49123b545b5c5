#!/usr/bin/env bash
# gearpi compare on synthetic results written by test_h5_sample: Gaussians with
# sx = 0.3, sv = 0.5, rho = 0.3, the means of A and B 0.45 apart in x, i.e. a
# Mahalanobis distance delta = 0.45 / (0.3 sqrt(1 - 0.09)). Closed forms:
# L1 = 2 (2 Phi(delta/2) - 1), Hellinger^2 = 1 - exp(-delta^2 / 8), and for the x
# marginals (shift 1.5 sx) L1 = 2 (2 Phi(0.75) - 1), KS = 2 Phi(0.75) - 1.
# Tolerances: the midpoint-rule bounds of test_compare.c for these grids (120 x 100
# bins of 0.05; computed below), plus the bilinear-interpolation bound when B is
# resampled; Phi here is Abramowitz-Stegun 7.1.26 (error < 1.5e-7).
set -u
: "${GEARPI:?}" "${GP_BUILD_DIR:?}"
SAMPLE="$GP_BUILD_DIR/test_h5_sample"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_compare.XXXXXX"
tmp=$work

"$SAMPLE" --write "$tmp/a.h5" --method pi --mean-x 0 || { echo "cannot write sample" >&2; exit 1; }
"$SAMPLE" --write "$tmp/b.h5" --method mc --mean-x 0.45 || exit 1
"$SAMPLE" --write "$tmp/c.h5" --method mc --mean-x 0.45 --nx 97 --nv 83 --box -3.4 3.3 -2.7 2.6 || exit 1

# Column NAME of a CSV (header in line 1) at data row ROW.
col() { awk -F, -v name="$1" -v row="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == name) c = i }
  NR == row + 1 { print $c }'; }

AWKLIB='
function erf(x,   t, s, q) { s = x < 0 ? -1 : 1; x = x < 0 ? -x : x; t = 1 / (1 + 0.3275911 * x)
  q = t * (-1.453152027 + t * 1.061405429); q = t * (1.421413741 + q); q = t * (-0.284496736 + q)
  return s * (1 - t * (0.254829592 + q) * exp(-x * x)) }
function Phi(z) { return 0.5 * (1 + erf(z / sqrt(2))) }
function phi(z) { return exp(-z * z / 2) / sqrt(2 * atan2(0, -1)) }
# test_compare.c: 2 (smooth + kink) for a shift dx along x, bins hx x hv
function bound2d(dx, hx, hv,   sx, sv, r, det, i11, i12, i22, wx, wv, wn, tx, tv, d, sm, k) {
  sx = 0.3; sv = 0.5; r = 0.3; det = sx * sx * sv * sv * (1 - r * r)
  i11 = sv * sv / det; i22 = sx * sx / det; i12 = -r * sx * sv / det
  wx = i11 * dx; wv = i12 * dx; wn = sqrt(wx * wx + wv * wv); tx = -wv / wn; tv = wx / wn
  d = sqrt(dx * dx * i11); sm = 2 * 0.9679 * (hx * hx * i11 + hv * hv * i22) / 24
  k = 0.25 * (abs(wx) * hx + abs(wv) * hv) * (abs(tx) * hv + abs(tv) * hx) * wn * phi(d / 2) / d
  return 2 * (sm + k) }
function abs(x) { return x < 0 ? -x : x }
function near(a, b, tol) { return abs(a - b) <= tol }
'
delta=$(awk 'BEGIN { printf "%.17g", 0.45 / (0.3 * sqrt(0.91)) }')

# PI vs MC, same grid, every shared time
out=$("$GEARPI" compare "$tmp/a.h5" "$tmp/b.h5" --csv) || bad "compare --csv failed"
expect "$(echo "$out" | head -1 | cut -d, -f1-11)" "t,t_b,resampled,l1_joint,l1_x,l1_v,hellinger_joint,hellinger_x,hellinger_v,ks_x,ks_v" "csv header"
expect "$(echo "$out" | wc -l)" "4" "one row per shared time"
for row in 1 2 3; do
  l1=$(echo "$out" | col l1_joint $row); h=$(echo "$out" | col hellinger_joint $row)
  l1x=$(echo "$out" | col l1_x $row); ksx=$(echo "$out" | col ks_x $row)
  l1v=$(echo "$out" | col l1_v $row); rs=$(echo "$out" | col resampled $row)
  awk "$AWKLIB"' BEGIN { d = '"$delta"'; hx = 0.05 / 0.3
    if (!near('"$l1"', 2 * (2 * Phi(d / 2) - 1), bound2d(0.45, 0.05, 0.05) + 1e-6)) exit 1
    # H^2: spectrally accurate; the box cuts 2 Phi(-5) = 5.7e-7 of each mass
    if (!near('"$h"' ^ 2, 1 - exp(-d * d / 8), 2e-6)) exit 2
    if (!near('"$l1x"', 2 * (2 * Phi(0.75) - 1), hx * hx * (2 * 0.9679 / 24 + 0.24197) + 1e-6)) exit 3
    if (!near('"$ksx"', 2 * Phi(0.75) - 1, hx * hx * (2 * 0.9679 / 24 + 0.24197 / 4) + 1e-6)) exit 4
    if ('"$l1v"' > 1e-12 || '"$rs"' != 0) exit 5 }' && ok || bad "row $row distances ($?)"
done
mx_a=$(echo "$out" | col mean_x_a 3); mx_b=$(echo "$out" | col mean_x_b 3)
se_b=$(echo "$out" | col mean_x_se_b 3); se_a=$(echo "$out" | col mean_x_se_a 3)
awk "BEGIN { exit !($mx_a == 0.2 && $mx_b == 0.65 && $se_b == 2e-4 && $se_a == 0) }" && ok \
  || bad "means side by side: $mx_a $mx_b $se_a $se_b"
nf=$(echo "$out" | col l1_noise_joint 1)
awk "BEGIN { exit !($nf > 0) }" && ok || bad "MC noise floor $nf"

# the readable table
out=$("$GEARPI" compare "$tmp/a.h5" "$tmp/b.h5" --time 40T) || bad "compare --time 40T failed"
echo "$out" | grep -q "^t = 40T" && ok || bad "table: time line"
echo "$out" | grep -q "^L1 " && echo "$out" | grep -q "^Hellinger " && echo "$out" | grep -q "^KS " \
  && ok || bad "table: distance rows"
echo "$out" | grep -Eq "^mean_x +0\.2 +0\.65 " && ok || bad "table: mean_x row"
echo "$out" | grep -q "resampled" && bad "table: says resampled on equal grids" || ok
expect "$(echo "$out" | grep -c '^t = ')" "1" "--time gives one time"

# B on another grid: resampled onto A's bins, and said so
out=$("$GEARPI" compare "$tmp/a.h5" "$tmp/c.h5") || bad "compare resampled failed"
echo "$out" | grep -q "resampled onto A's 120 x 100 bins by bilinear interpolation" && ok \
  || bad "table: resampling not reported"
out=$("$GEARPI" compare "$tmp/a.h5" "$tmp/c.h5" --csv --time 0)
l1=$(echo "$out" | col l1_joint 1); rs=$(echo "$out" | col resampled 1)
# bilinear interpolation adds at most (hxB^2 / sx^2 + hvB^2 / sv^2) 2 * 0.9679 / (8 (1 - rho^2))
# to L1 (integral |p_xx| = 0.9679 (Sigma^-1)_xx for a Gaussian, safety factor 2)
awk "$AWKLIB"' BEGIN { d = '"$delta"'; hxb = 6.7 / 97; hvb = 5.3 / 83
  tol = bound2d(0.45, 0.05, 0.05) + 2 * 0.9679 * (hxb^2 / 0.09 + hvb^2 / 0.25) / (8 * 0.91)
  exit !(near('"$l1"', 2 * (2 * Phi(d / 2) - 1), tol) && '"$rs"' == 1) }' && ok || bad "resampled L1 $l1"

# a result against itself: every distance exactly zero
out=$("$GEARPI" compare "$tmp/a.h5" "$tmp/a.h5" --csv) || bad "self compare failed"
echo "$out" | awk -F, 'NR > 1 { for (i = 4; i <= 14; i++) if ($i != 0) bad = 1 } END { exit bad }' \
  && ok || bad "self distances not zero"
# MC vs MC
"$GEARPI" compare "$tmp/b.h5" "$tmp/c.h5" --time 39.25T >/dev/null && ok || bad "MC vs MC failed"

# errors
if msg=$("$GEARPI" compare "$tmp/a.h5" "$tmp/b.h5" --time 39T 2>&1); then bad "--time 39T succeeded"; else
  case "$msg" in *"no output time"*) ok ;; *) bad "--time 39T message: $msg" ;; esac; fi
if msg=$("$GEARPI" compare "$tmp/a.h5" "$tmp/none.h5" 2>&1); then bad "missing B succeeded"; else
  case "$msg" in *"$tmp/none.h5"*) ok ;; *) bad "missing B message: $msg" ;; esac; fi
"$GEARPI" compare "$tmp/a.h5" >/dev/null 2>&1; expect "$?" "2" "one file: exit status"

echo "cli_compare: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
