#!/usr/bin/env bash
# The two-stage train from gear data (examples/c5-physical.ini, docs/TRAINS.md "Physical
# units"), coarse and short: `gearpi case` shows the converted model near C5's numbers;
# the d-dimensional PI and MC results carry /physical, and `gearpi export --units
# physical` gives the moments and marginals in s, um, m/s with the densities per those
# units, every column checked against the dimensionless export times the scales computed
# here in awk from the case file's numbers (docs/MODELS.md §8.1: m1, mean k1, w1); the
# dimensionless export is unchanged by --units dimensionless; a dimensionless C5 result
# refuses --units physical; `gearpi convert --units` gives the gear data back. About 2 s.
set -u
: "${GEARPI:?}" "${GP_SOURCE_DIR:?}" "${GP_BUILD_DIR:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_train_units.XXXXXX"
tmp=$work
case_file="$GP_SOURCE_DIR/examples/c5-physical.ini"
small=(--set grid.x1=-1,2.8,9 --set grid.x2=-1.2,3.5,9 --set grid.v1=-0.9,1.2,7
       --set grid.v2=-1.5,1.5,7 --set time.end=1T --set time.output=0.5T,1T)

# the scales by hand from [physical]: b, w1 = sqrt(mean k1 / m1)
read -r B W1 <<<"$(awk -F'=' '
  /^\[/ { sec = $0 } sec == "[physical]" && NF == 2 { gsub(/ /, "", $1); gsub(/ /, "", $2); v[$1] = $2 }
  END { m1 = 1 / (v["r1"]^2 / v["J1"] + v["r2"]^2 / v["J23"])
        k1 = v["duty1"] * v["k1_hi"] + (1 - v["duty1"]) * v["k1_lo"]
        printf "%.17g %.17g\n", v["b"], sqrt(k1 / m1) }' "$case_file")"
awk_true "$B == 15e-6 && $W1 > 13173 && $W1 < 13175" && ok || bad "hand scales: b $B w1 $W1"

# the converted model: C5's numbers up to the rounding of the gear data
"$GEARPI" case "$case_file" > "$tmp/case.txt" || bad "gearpi case"
awk -F' = ' '
  { v[$1] = $2 }
  END { c["zeta1"] = 0.05; c["zeta2"] = 0.05; c["nu"] = 0.8; c["mu1"] = 0.3; c["mu2"] = 0.4
        c["f1"] = 0.2; c["f2"] = 0.2; c["omega1"] = 1.6; c["omega2"] = 0.8
        c["kappa1_hi"] = 1.2; c["kappa2_lo"] = 0.8
        for (k in c) { d = v[k] - c[k]; if (d < 0) d = -d; if (!(d <= 2e-4 * c[k])) exit 1 } }' \
  "$tmp/case.txt" && ok || bad "converted model not near C5"
grep -q '^D = 0.00399969' "$tmp/case.txt" && grep -q '; scales: m1 = 5.76204 kg' "$tmp/case.txt" &&
  ok || bad "noise or scales in gearpi case"

# gearpi convert --units: each converted parameter comes back to its gear datum
"$GEARPI" convert "$case_file" --units > "$tmp/conv.txt" 2>&1 || bad "convert --units"
for want in 'c1 = 7590.8 N s/m' 'c2 = 4554.7 N s/m' 'k2_lo = 384000000 N/m' \
            'input speed 10064 rpm' 'grid x2 hi = 3.5 +-> 52.5 um'; do
  grep -Eq "$want" "$tmp/conv.txt" && ok || bad "convert --units lacks '$want'"
done

"$GEARPI" pi "$case_file" "${small[@]}" -o "$tmp/pi.h5" -q 2>/dev/null || bad "pi failed"
"$GEARPI" mc "$case_file" "${small[@]}" --set mc.samples=2000 -o "$tmp/mc.h5" -q 2>/dev/null ||
  bad "mc failed"
REL='function rel(a, b) { if (a != a || b != b || a "" == "nan" || b "" == "nan") return 1e300
                        return (a == b) ? 0 : (a - b < 0 ? b - a : a - b) / ((b < 0 ? -b : b) + 1e-300) }'
L=$(awk "BEGIN { printf \"%.17g\", $B * 1e6 }") # um per unit of x
V=$(awk "BEGIN { printf \"%.17g\", $B * $W1 }") # m/s per unit of v
for f in pi mc; do
  "$GEARPI" export "$tmp/$f.h5" --what moments --se > "$tmp/a.csv" || bad "export $f"
  "$GEARPI" export "$tmp/$f.h5" --what moments --se --units dimensionless > "$tmp/d.csv"
  cmp -s "$tmp/a.csv" "$tmp/d.csv" && ok || bad "$f: --units dimensionless changed the table"
  "$GEARPI" export "$tmp/$f.h5" --what moments --se --units physical > "$tmp/b.csv" ||
    bad "export $f physical"
  expect "$(head -1 "$tmp/b.csv" | cut -d, -f1-7,10,12,16,18)" \
    "t_s,mass,mean_x1_um,mean_x2_um,mean_v1_m_s,mean_v2_m_s,var_x1_um2,var_v2_m2_s2,cov_x1_v1_um_m_s,cov_v1_v2_m2_s2,mean_x1_se_um" \
    "$f: moments header"
  # columns: 1 t, 2 mass, 3-6 means, 7-10 variances, 11-16 covariances (x1x2 x1v1 x1v2
  # x2v1 x2v2 v1v2), then the standard errors in the same order
  paste -d, "$tmp/a.csv" "$tmp/b.csv" | awk -F, -v w1="$W1" -v L="$L" -v V="$V" "$REL"'
    function u(i) { return (i == 3 || i == 4) ? L : V }
    NR > 1 { n = 31; e = rel($(n + 1), $1 / w1) + rel($(n + 2), $2)
             for (i = 3; i <= 6; i++) e += rel($(n + i), $i * u(i)) + rel($(n + 15 + i), $(15 + i) * u(i))
             for (i = 7; i <= 10; i++) e += rel($(n + i), $i * u(i - 4)^2)
             e += rel($(n + 11), $11 * L * L) + rel($(n + 12), $12 * L * V) + rel($(n + 16), $16 * V * V)
             if (!(e <= 1e-12)) bad = 1; rows++ }
    END { exit bad || rows != 2 }' && ok || bad "$f: moments in physical units"
  # the 2-D marginal (x1, v2) at 1T: per um m/s, the same mass over the bins
  "$GEARPI" export "$tmp/$f.h5" --what marginal --axes x1,v2 --time 1T > "$tmp/a.csv"
  "$GEARPI" export "$tmp/$f.h5" --what marginal --axes x1,v2 --time 1T --units physical \
    > "$tmp/b.csv" || bad "$f: marginal physical"
  expect "$(head -1 "$tmp/b.csv")" "x1_um,v2_m_s,p_per_um_m_s" "$f: marginal header"
  paste -d, "$tmp/a.csv" "$tmp/b.csv" | awk -F, -v L="$L" -v V="$V" "$REL"'
    NR > 1 { if (rel($4, $1 * L) > 1e-12 || rel($5, $2 * V) > 1e-12 ||
                 rel($6, $3 / (L * V)) > 1e-12) bad = 1 }
    END { exit bad || NR != 1 + 10 * 8 }' && ok || bad "$f: marginal in physical units"
done
"$GEARPI" export "$tmp/mc.h5" --what marginal --axes x2 --time 0.5T --se --units physical |
  head -1 | grep -qx 'x2_um,p_per_um,p_se_per_um' && ok || bad "1-D marginal header with --se"

# a dimensionless C5 result has no scales
"$GEARPI" mc "$GP_SOURCE_DIR/examples/c5.ini" "${small[@]}" --set mc.samples=200 \
  -o "$tmp/plain.h5" -q 2>/dev/null || bad "plain mc"
msg=$("$GEARPI" export "$tmp/plain.h5" --what moments --units physical 2>&1 >/dev/null)
[ $? -eq 1 ] && echo "$msg" | grep -q 'has no physical scales' && ok ||
  bad "dimensionless result with --units physical: $msg"

echo "cli_train_units: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
