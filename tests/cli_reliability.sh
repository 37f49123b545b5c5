#!/usr/bin/env bash
# Reliability quantities through the program: the table after `gearpi pi`, the /reliability
# and /first_passage datasets through `gearpi export` (reliability, reliability-period,
# impact-speed, survival), the survival figure of `gearpi plot`, the case key
# reliability.absorb and its errors.
# The case is the linear oscillator x'' + 2 zeta x' + x = xi (smooth model, eps = a3 = f1 = 0)
# started at its stationary density (var x = var v = D / (4 zeta) = 0.25): its up- and
# down-crossing rates of x = +-1 are (1/2 pi) exp(-1 / (2 * 0.25)) = 0.021539 (Rice); the
# spline scheme with dt = T/32 is 0.3% above it (tests/test_reliability.c measures the time
# step's share against the split-scheme oracle), so 1% is the tolerance here.
set -u
: "${GEARPI:?}" "${GP_BUILD_DIR:?}" "${GP_SOURCE_DIR:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_reliability.XXXXXX"
tmp=$work

cat > "$tmp/osc.ini" <<'EOF'
; linear oscillator at its stationary density (cli_reliability.sh)
[model]
type = smooth
zeta = 0.25
eps = 0
omega = 1
f0 = 0
f1 = 0
a0 = 0
a1 = 1
a3 = 0
[noise]
D = 0.25
[initial]
mean = 0, 0
var = 0.25, 0.25
[grid]
x = -3.5, 3.5, 56
v = -3.5, 3.5, 56
[time]
dt = T/32
end = 4T
output = 2T, 4T
[pi]
scheme = spline
[display]
nx = 28
nv = 28
EOF
NU=0.021539279

# --- the table -------------------------------------------------------------------------
"$GEARPI" pi "$tmp/osc.ini" -o "$tmp/r.h5" --threads 1 2>"$tmp/r.err" && ok || bad "pi run"
grep -q "reliability (Rice's formula" "$tmp/r.err" && ok || bad "table title"
grep -q "P(drive) *P(separated) *P(back) *separation *back impact *back speed" "$tmp/r.err" &&
  ok || bad "table header"
row=$(grep -E '^  4T ' "$tmp/r.err")
[ -n "$row" ] && ok || bad "row of 4T"
period=$(grep -E '^  \[3T,4T\] ' "$tmp/r.err")
[ -n "$period" ] && ok || bad "row of the period average [3T,4T]"
# columns: label, P(drive), P(separated), P(back), separation, back impact, back speed
set -- $row
awk_true "($5 - $NU)^2 < (0.01 * $NU)^2 && ($6 - $NU)^2 < (0.01 * $NU)^2" && ok ||
  bad "rates in the table ($5, $6) against Rice's $NU"
# P(x > 1) = Phi(-2) = 0.02275 (the stationary density; grid and step errors far below 1%)
awk_true "($2 - 0.02275)^2 < (0.01 * 0.02275)^2 && ($4 - 0.02275)^2 < (0.01 * 0.02275)^2" && ok ||
  bad "region probabilities in the table ($2, $4)"
# mean back-impact speed: the Rayleigh mean sigma_v sqrt(pi/2) = 0.62666
awk_true "($7 - 0.626657)^2 < (0.01 * 0.626657)^2" && ok || bad "mean back speed $7"
grep -q "first passage" "$tmp/r.err" && bad "survival line without an absorbing region" || ok

# --- export: the datasets ------------------------------------------------------------
out=$("$GEARPI" export "$tmp/r.h5" --what reliability) && ok || bad "export reliability"
expect "$(echo "$out" | head -1)" \
  "t,back_contact,separated,drive_contact,rate_separation,rate_recontact,rate_back_impact,mean_back_speed,rate_wall_lo,rate_wall_hi,mean_wall_speed_lo,mean_wall_speed_hi" \
  "reliability header"
expect "$(echo "$out" | wc -l)" "3" "reliability rows"
last=$(echo "$out" | tail -1)
IFS=, read -r t back sep drive rsep rrec rback speed wlo whi slo shi <<<"$last"
awk_true "($t - 8 * atan2(0, -1))^2 < 1e-20" && ok || bad "reliability time $t (4T)"
awk_true "($back + $sep + $drive - 1)^2 < 1e-12" && ok || bad "regions sum to the mass"
# the table prints 4 digits of the same numbers
awk_true "($rback - $6)^2 <= (1e-3 * $rback)^2" && ok || bad "export $rback vs table $6"
awk_true "$wlo == 0 && $whi == 0 && $slo == 0 && $shi == 0" && ok || bad "wall columns of a backlash model"
# up- and down-crossings of x = 1 balance in a stationary density: to the time step's error,
# since the split scheme's stationary density at the step times has cov(x, v) = O(dt^2)
# (0.8% apart with dt = T/32, as its oracle in tests/test_reliability.c)
awk_true "($rsep - $rrec)^2 < (0.01 * $rrec)^2" && ok || bad "separation $rsep vs re-contact $rrec"

out=$("$GEARPI" export "$tmp/r.h5" --what reliability-period) && ok || bad "export reliability-period"
expect "$(echo "$out" | wc -l)" "2" "reliability-period rows"
IFS=, read -r t0 t1 rest <<<"$(echo "$out" | tail -1)"
awk_true "($t0 - 6 * atan2(0, -1))^2 < 1e-18 && ($t1 - 8 * atan2(0, -1))^2 < 1e-18" && ok ||
  bad "period [$t0, $t1], expected [3T, 4T]"

out=$("$GEARPI" export "$tmp/r.h5" --what impact-speed --time 4T) && ok || bad "export impact-speed"
expect "$(echo "$out" | head -1)" "speed,p_back,p_high" "impact-speed header"
expect "$(echo "$out" | wc -l)" "65" "impact-speed rows"
# both densities integrate to 1 over the 64 bins of width 3.5/64; the Rayleigh density
# (u / s^2) exp(-u^2 / 2 s^2), s = 0.5, peaks at u = s
echo "$out" | awk -F, 'NR > 1 { a += $2 * 3.5 / 64; b += $3 * 3.5 / 64; if ($2 > m) { m = $2; u = $1 } }
  END { if ((a - 1)^2 > 1e-20 || (b - 1)^2 > 1e-20) exit 1; if ((u - 0.5)^2 > 0.06^2) exit 2 }' &&
  ok || bad "impact-speed densities ($?)"

"$GEARPI" export "$tmp/r.h5" --what survival >/dev/null 2>"$tmp/e.err" && bad "survival without absorb" ||
  grep -q "no survival" "$tmp/e.err" && ok || bad "survival refusal message"

# --- first passage -----------------------------------------------------------------
"$GEARPI" pi "$tmp/osc.ini" -o "$tmp/a.h5" --threads 1 --set 'reliability.absorb=x > 1' \
  2>"$tmp/a.err" && ok || bad "absorbing run"
line=$(grep "first passage into x>1: survival" "$tmp/a.err")
[ -n "$line" ] && ok || bad "survival line"
grep -q "warning: mass lost" "$tmp/a.err" && bad "absorbed mass reported as lost" || ok
out=$("$GEARPI" export "$tmp/a.h5" --what survival) && ok || bad "export survival"
expect "$(echo "$out" | head -1)" "t,survival,first_passage" "survival header"
expect "$(echo "$out" | wc -l)" "$((4 * 32 + 2))" "survival rows (start + 128 steps)"
echo "$out" | awk -F, -v dt="$(awk 'BEGIN { printf "%.17g", 2 * atan2(0, -1) / 32 }')" '
  NR == 2 { s0 = $2; if ($3 != 0) bad = 1 }
  NR > 2 { if ($2 > prev * (1 + 1e-12)) bad = 2; if ($3 < 0) bad = 3; a += $3 * dt }
  NR > 1 { prev = $2; last = $2 }
  END { if (bad) exit bad
        # survival + absorbed = the starting survival (nothing leaves the box)
        if ((last + a - s0)^2 > (1e-5)^2) exit 4
        if (!(a > 0.1 && s0 < 0.99)) exit 5 }' && ok || bad "survival and first passage ($?)"
S=$(echo "$out" | tail -1 | cut -d, -f2)
echo "$line" | grep -q "survival $(awk -v s="$S" 'BEGIN { printf "%.6g", s }')" && ok ||
  bad "table survival vs export $S: $line"
# the canonical case in the result keeps the region
"$GEARPI" convert "$tmp/osc.ini" --set reliability.absorb=u\<-1 | grep -q '^absorb = x<-1$' && ok ||
  bad "canonical text of reliability.absorb"

# --- the survival figure -------------------------------------------------------------
"$GEARPI" plot "$tmp/a.h5" --kind survival -o "$tmp/fig/surv" --no-run >/dev/null 2>"$tmp/p.err" &&
  ok || bad "plot --kind survival --no-run: $(cat "$tmp/p.err")"
# the data: one row per entry of /first_passage, the survival of the export
expect "$(grep -vc '^#' "$tmp/fig/surv.dat")" "$((4 * 32 + 1))" "survival figure data rows"
awk_true "($(grep -v '^#' "$tmp/fig/surv.dat" | tail -1 | awk '{ print $2 }') - $S)^2 < 1e-18" && ok ||
  bad "survival figure data against the export"
"$GEARPI" plot "$tmp/r.h5" --kind survival -o "$tmp/fig/none" --no-run >/dev/null 2>"$tmp/p.err" &&
  bad "survival figure of a run without absorb" || grep -q "no survival" "$tmp/p.err" && ok ||
  bad "survival figure refusal: $(cat "$tmp/p.err")"
# by default an absorbing result gets the figure beside the densities
if command -v gnuplot >/dev/null 2>&1; then
  figs=$("$GEARPI" plot "$tmp/a.h5" -o "$tmp/fig/all" 2>"$tmp/p.err") && ok || bad "plot: $(cat "$tmp/p.err")"
  echo "$figs" | grep -q "all-survival.png$" && [ -s "$tmp/fig/all-survival.png" ] && ok ||
    bad "default figures of an absorbing result: $figs"
fi

# --- errors -------------------------------------------------------------------------
"$GEARPI" pi "$tmp/osc.ini" -o "$tmp/x.h5" --set 'reliability.absorb=x<=1' 2>"$tmp/b.err"
expect "$?" "1" "bad absorb exit status"
grep -q "reliability.absorb" "$tmp/b.err" && grep -q "open" "$tmp/b.err" && ok ||
  bad "bad absorb message: $(cat "$tmp/b.err")"
[ -e "$tmp/x.h5" ] && bad "a result written for a bad case" || ok
"$GEARPI" pi "$tmp/osc.ini" -o "$tmp/x.h5" --set 'reliability.level=1' 2>"$tmp/c.err"
expect "$?" "1" "unknown key exit status"

# --- rattle: wall rates -----------------------------------------------------------
"$GEARPI" pi "$GP_SOURCE_DIR/examples/c4.ini" -o "$tmp/c4.h5" --threads 1 --set pi.scheme=spline \
  --set grid.x=-1,1,20 --set grid.v=-1.5,1.5,30 --set time.dt=T/50 --set time.end=2T \
  --set time.output=2T 2>"$tmp/c4.err" && ok || bad "rattle run"
grep -q "rate x=-1 *speed x=-1 *rate x=+1 *speed x=+1" "$tmp/c4.err" && ok || bad "rattle table header"
out=$("$GEARPI" export "$tmp/c4.h5" --what reliability) && ok || bad "export rattle reliability"
IFS=, read -r t back sep drive rsep rrec rback speed wlo whi slo shi <<<"$(echo "$out" | tail -1)"
awk_true "$rsep == 0 && $rback == 0 && $wlo > 0 && $whi > 0 && $slo > 0 && $shi > 0" && ok ||
  bad "rattle wall columns ($wlo $whi $slo $shi) and empty backlash columns"

echo "cli_reliability: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
