#!/usr/bin/env bash
# Physical units (docs/UNITS.md, docs/MODELS.md §5): C3a from gear data
# (examples/c3a-physical.ini, coarse and short) run by PI and MC, then exported with
# --units physical. Every column is checked against the dimensionless export times the
# scales computed here, in awk, from the [physical] numbers of the case file by the
# formulas of §5 (not by the program); the densities in physical units integrate to the
# same mass; `--units dimensionless` is the plain export byte for byte; `gearpi convert
# --units` prints the same scales; the errors name what is missing. About 2 s.
set -u
: "${GEARPI:?}" "${GP_SOURCE_DIR:?}" "${GP_BUILD_DIR:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_units.XXXXXX"
tmp=$work
case_file="$GP_SOURCE_DIR/examples/c3a-physical.ini"
small=(--set grid.x=-1.8,3.2,25 --set grid.v=-1.8,1.8,18 --set time.end=2T
       --set time.output=1.25T,2T --set physical.z1=25)

# The scales by hand (MODELS.md §5) from the case file's [physical] section.
read -r B W0 KM K1 FU <<<"$(awk -F'=' '
  /^\[/ { sec = $0 } sec == "[physical]" && NF == 2 { gsub(/ /, "", $1); gsub(/ /, "", $2); v[$1] = $2 }
  END { m = v["J1"] * v["J2"] / (v["J1"] * v["r2"]^2 + v["J2"] * v["r1"]^2)
        km = v["duty"] * v["k1"] + (1 - v["duty"]) * v["k2"]
        printf "%.17g %.17g %.17g %.17g %.17g\n", v["b"], sqrt(km / m), km, v["k1"], km * v["b"] }' \
  "$case_file")"
awk_true "$B == 50e-6 && $W0 > 13416 && $W0 < 13417 && $FU == 10000" && ok ||
  bad "hand scales: b $B w0 $W0 force unit $FU"

"$GEARPI" pi "$case_file" "${small[@]}" -o "$tmp/pi.h5" -q 2>/dev/null || bad "pi failed"
"$GEARPI" mc "$case_file" "${small[@]}" --set mc.samples=2000 -o "$tmp/mc.h5" -q 2>/dev/null ||
  bad "mc failed"

# dimensionless export (A) and physical export (B) side by side: paste A,B
both() { # both FILE ARGS...
  local f=$1
  shift
  "$GEARPI" export "$f" "$@" > "$tmp/a.csv" || return 1
  "$GEARPI" export "$f" "$@" --units physical > "$tmp/b.csv" || return 1
  paste -d, "$tmp/a.csv" "$tmp/b.csv"
}
# rel: the relative difference of two numbers (0 for two zeros; huge when either is NaN, so
# that no NaN passes a check)
REL='function rel(a, b) { if (a != a || b != b || a "" == "nan" || b "" == "nan") return 1e300
                        return (a == b) ? 0 : (a - b < 0 ? b - a : a - b) / ((b < 0 ? -b : b) + 1e-300) }'
L=$(awk "BEGIN { printf \"%.17g\", $B * 1e6 }")       # um per unit of x
V=$(awk "BEGIN { printf \"%.17g\", $B * $W0 }")       # m/s per unit of v

out=$(both "$tmp/pi.h5" --what moments) || bad "export moments"
expect "$(head -1 "$tmp/b.csv")" "t_s,mass,mean_x_um,mean_v_m_s,var_x_um2,cov_xv_um_m_s,var_v_m2_s2" \
  "moments header"
echo "$out" | awk -F, -v w0="$W0" -v L="$L" -v V="$V" "$REL"'
  NR > 1 { e = rel($8, $1 / w0) + rel($9, $2) + rel($10, $3 * L) + rel($11, $4 * V)
           e += rel($12, $5 * L * L) + rel($13, $6 * L * V) + rel($14, $7 * V * V)
           if (!(e <= 1e-12)) bad = 1; n++ }
  END { exit bad || n != 2 }' && ok || bad "moments in physical units"

# marginal-x at 1.25T (phase 1/4: stiffness k1), with the mesh force k1 b g(x)
out=$(both "$tmp/pi.h5" --what marginal-x --time 1.25T) || bad "export marginal-x"
expect "$(head -1 "$tmp/b.csv")" "x_um,F_N,p_per_um" "marginal-x header"
echo "$out" | awk -F, -v L="$L" -v b="$B" -v k1="$K1" "$REL"'
  function g(x) { return x > 1 ? x - 1 : (x < -1 ? x + 1 : 0) }
  NR > 1 { if (rel($3, $1 * L) > 1e-12 || rel($5, $2 / L) > 1e-12) bad = 1
           F = k1 * b * g($1); if ((F == 0) ? $4 != 0 : rel($4, F) > 1e-12) badF = 1
           if (NR == 2) x0 = $3; if (NR == 3) dx = $3 - x0
           ma += $2; mb += $5 }
  END { # the same mass: sum p dx with dx = 0.1 (dimensionless) and 5 um
        if (rel(mb * 5, ma * 0.1) > 1e-12 || rel(dx, 5) > 1e-12) exit 3
        exit bad ? 1 : (badF ? 2 : 0) }' && ok || bad "marginal-x in physical units ($?)"

out=$(both "$tmp/pi.h5" --what joint --time 2T) || bad "export joint"
expect "$(head -1 "$tmp/b.csv")" "x_um,v_m_s,F_N,p_per_um_m_s" "joint header"
# at 2T the stiffness switches: the force takes the mean of both sides (k_m b g(x))
echo "$out" | awk -F, -v L="$L" -v V="$V" -v b="$B" -v km="$KM" "$REL"'
  function g(x) { return x > 1 ? x - 1 : (x < -1 ? x + 1 : 0) }
  NR > 1 { if (rel($4, $1 * L) > 1e-12 || rel($5, $2 * V) > 1e-12 ||
               rel($7, $3 / (L * V)) > 1e-12) bad = 1
           F = km * b * g($1); if ((F == 0) ? $6 != 0 : rel($6, F) > 1e-12) bad = 2
           ma += $3 * 0.1 * 0.1; mb += $7 * (0.1 * L) * (0.1 * V) }
  END { if (rel(mb, ma) > 1e-12 || ma < 0.9) exit 3; exit bad }' && ok ||
  bad "joint in physical units ($?)"

out=$(both "$tmp/pi.h5" --what marginal-v --time 2T) || bad "export marginal-v"
expect "$(head -1 "$tmp/b.csv")" "v_m_s,p_per_m_s" "marginal-v header"
echo "$out" | awk -F, -v V="$V" "$REL"'
  NR > 1 { if (rel($3, $1 * V) > 1e-12 || rel($4, $2 / V) > 1e-12) bad = 1 }
  END { exit bad }' && ok || bad "marginal-v in physical units"

out=$(both "$tmp/pi.h5" --what reliability) || bad "export reliability"
expect "$(head -1 "$tmp/b.csv" | cut -d, -f1-5)" "t_s,back_contact,separated,drive_contact,rate_separation_per_s" \
  "reliability header"
echo "$out" | awk -F, -v w0="$W0" -v V="$V" "$REL"'
  NR > 1 { e = rel($13, $1 / w0) + rel($14, $2) + rel($17, $5 * w0) + rel($18, $6 * w0)
           e += rel($19, $7 * w0) + rel($20, $8 * V)
           if (!(e <= 1e-12)) bad = 1; if ($7 <= 0) zero = 1 }
  END { exit bad || zero }' && ok || bad "reliability in physical units"

# Monte Carlo: standard errors carry the unit too
out=$(both "$tmp/mc.h5" --what marginal-x --time 2T --se) || bad "export mc marginal-x --se"
expect "$(head -1 "$tmp/b.csv")" "x_um,F_N,p_per_um,p_se_per_um" "mc marginal-x --se header"
echo "$out" | awk -F, -v L="$L" "$REL"'
  NR > 1 { if (rel($4, $1 * L) > 1e-12 || rel($6, $2 / L) > 1e-12 || rel($7, $3 / L) > 1e-12) bad = 1 }
  END { exit bad }' && ok || bad "mc marginal-x --se in physical units"
"$GEARPI" export "$tmp/mc.h5" --what moments --se --units physical | head -1 | grep -q "mean_x_se_um" &&
  ok || bad "mc moments --se header"

# --units dimensionless is the plain export, byte for byte, for every table
for w in joint marginal-x marginal-v moments regions native reliability reliability-period impact-speed; do
  for f in pi mc; do
    [ $f = mc ] && [ $w = native ] && continue
    a=$("$GEARPI" export "$tmp/$f.h5" --what $w --time 2T 2>&1 | md5sum)
    b=$("$GEARPI" export "$tmp/$f.h5" --what $w --time 2T --units dimensionless 2>&1 | md5sum)
    expect "$b" "$a" "$f $w: --units dimensionless"
  done
done

# gearpi convert --units: the same scales (printed with 10 digits)
conv=$("$GEARPI" convert "$case_file" --set physical.z1=25 --units) || bad "convert --units"
echo "$conv" | awk -v b="$B" -v w0="$W0" -v fu="$FU" -v V="$V" '
  function rel(a, c) { if (a != a || a "" == "nan" || a "" == "") return 1e300
                       return (a > c ? a - c : c - a) / c }
  $1 == "length" { if (rel($3, b) > 1e-9) bad = 1; n++ }
  $1 == "time" { if (rel($3, 1 / w0) > 1e-9) bad = 2; n++ }
  $1 == "velocity" { if (rel($4, V) > 1e-9) bad = 3; n++ }
  $1 == "force" && $2 == "unit" { if (rel($5, fu) > 1e-9) bad = 4; n++ }
  $1 == "omega" { if (rel($6, 11403.95) > 1e-9) bad = 5; n++ }
  /input speed/ && /rpm$/ { split($0, a, "input speed "); split(a[2], c, " ")
                          if (rel(c[1], 60 * 11403.95 / (2 * atan2(0, -1) * 25)) > 1e-9) bad = 6; n++ }
  END { exit bad ? bad : (n != 6 ? 9 : 0) }' && ok || bad "convert --units scales ($?)"
echo "$conv" | grep -q "physical -> dimensionless" && echo "$conv" | grep -q "dimensionless -> physical" &&
  ok || bad "convert --units: both ways"

# the sweep's table: each point's mesh frequency and input speed from its wm; the records
# times the scales (which do not depend on wm)
"$GEARPI" sweep "$case_file" "${small[@]:0:4}" --set physical.z1=25 --set sweep.param=physical.wm \
  --set sweep.values=10000,11403.95 --set sweep.steady_tol=1e-6 -o "$tmp/s.h5" -q 2>/dev/null ||
  bad "sweep failed"
"$GEARPI" sweep --table "$tmp/s.h5" --no-cost > "$tmp/a.csv" &&
  "$GEARPI" sweep --table "$tmp/s.h5" --no-cost --units physical > "$tmp/b.csv" || bad "sweep --table"
expect "$(head -1 "$tmp/b.csv" | cut -d, -f1-4,9)" "index,physical.wm,mesh_frequency_Hz,input_speed_rpm,mean_x_um" \
  "sweep --table --units physical header"
na=$(head -1 "$tmp/a.csv" | awk -F, '{ print NF }')
paste -d, "$tmp/a.csv" "$tmp/b.csv" | awk -F, -v na="$na" -v L="$L" -v V="$V" -v w0="$W0" -v fu="$FU" "$REL"'
  function B(j) { return $(na + j) } # b: index,wm,Hz,rpm,done,...: a with two more after wm
  NR > 1 { pi2 = 2 * atan2(0, -1)
           e = rel(B(3), $2 / pi2) + rel(B(4), 60 * $2 / (pi2 * 25)) + rel(B(8), $6)
           e += rel(B(9), $7 * L) + rel(B(12), $10 * V) + rel(B(14), $12 * fu)
           e += rel(B(19), $17 * w0) + rel(B(21), $19 * w0) + rel(B(16), $14)
           if (!(e <= 1e-12) || $7 <= 0 || $17 <= 0) bad = 1; rows++ }
  END { exit bad || rows != 2 }' && ok || bad "sweep table in physical units"

# the sweep figure: displacements in um, the contact lines at +-b = +-50 um
"$GEARPI" plot "$tmp/s.h5" --units physical --no-run -o "$tmp/sw" >/dev/null || bad "plot sweep --units physical"
grep -q "displacement {/:Italic x} (µm)" "$tmp/sw.gp" && grep -q "using 1:(50) with lines" "$tmp/sw.gp" &&
  ok || bad "sweep figure labels and contact lines"
paste -d' ' <(grep -v '^#' "$tmp/sw.dat" | head -2) <(sed -n 2,3p "$tmp/a.csv" | tr , ' ') |
  awk -v L="$L" '{ d = $2 - $18 * L; if (!(d < 1e-8 * L && -d < 1e-8 * L)) bad = 1; n++ }
                 END { exit bad || n != 2 }' && ok || bad "sweep figure data in um"

# pi's reliability table in physical units
msg=$("$GEARPI" pi "$case_file" "${small[@]}" -o "$tmp/p2.h5" --units physical 2>&1) || bad "pi --units physical"
case "$msg" in *"rates per second"*) ok ;; *) bad "pi --units physical table: $msg" ;; esac

# figures: axis labels with the units, the data in um (--no-run: the script and data only)
"$GEARPI" plot "$tmp/pi.h5" --kind marginal-x --units physical --no-run -o "$tmp/fp" >/dev/null &&
  "$GEARPI" plot "$tmp/pi.h5" --kind marginal-x --no-run -o "$tmp/fd" >/dev/null || bad "plot --no-run"
grep -q "set xlabel '{/:Italic x} (µm)'" "$tmp/fp.gp" && grep -q "(1/µm)" "$tmp/fp.gp" && ok ||
  bad "plot --units physical labels"
grep -q "(µm)" "$tmp/fd.gp" && bad "dimensionless plot with units" || ok
paste -d' ' <(grep -v '^#' "$tmp/fd.dat" | head -20) <(grep -v '^#' "$tmp/fp.dat" | head -20) |
  awk -v L="$L" '$1 != "" { if (!($3 - $1 * L < 1e-6 * L && $1 * L - $3 < 1e-6 * L)) bad = 1; n++ }
                 END { exit bad || n < 10 }' && ok || bad "plot data in um"

# errors: no [physical], a bad --units
"$GEARPI" pi "$GP_SOURCE_DIR/examples/c3a.ini" "${small[@]:0:8}" -o "$tmp/d.h5" -q 2>/dev/null ||
  bad "pi c3a failed"
msg=$("$GEARPI" export "$tmp/d.h5" --what moments --units physical 2>&1)
[ $? -eq 1 ] && ok || bad "export --units physical of a dimensionless result: exit status"
case "$msg" in *"[physical]"*) ok ;; *) bad "no-scales message: $msg" ;; esac
"$GEARPI" plot "$tmp/d.h5" --units physical --no-run -o "$tmp/fx" >/dev/null 2>&1
expect "$?" "1" "plot --units physical of a dimensionless result"
"$GEARPI" pi "$GP_SOURCE_DIR/examples/c3a.ini" --units physical -o "$tmp/e.h5" 2>/dev/null
expect "$?" "2" "pi --units physical without [physical]"
"$GEARPI" convert "$GP_SOURCE_DIR/examples/c3a.ini" --units >/dev/null 2>&1
expect "$?" "1" "convert --units without [physical]"
"$GEARPI" export "$tmp/pi.h5" --what moments --units furlongs >/dev/null 2>&1
expect "$?" "2" "export --units furlongs"

echo "cli_units: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
