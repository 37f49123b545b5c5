#!/usr/bin/env bash
# gearpi plot, every kind of figure on synthetic input:
# - results written by test_h5_sample: correlated Gaussians (sx = 0.3, sv = 0.5,
#   rho = 0.3) tabulated on 120 x 100 bins of [-3, 3] x [-2.5, 2.5], mean_x = MX + 0.1 k
#   at the outputs k = 0, 1, 2 (t = 0, 39.25T, 40T with T = 2 pi / 0.85);
# - a rattle case whose noise-free motion is known in closed form: alpha = 0.05, f0 = 0,
#   f1 = 0.3 from (0.2, -0.3): x = 0.2 - 0.3 sin t, v = -0.3 cos t (it solves
#   x'' + alpha x' = f1 (sin t - alpha cos t) and stays inside the gap |x| < 1);
# - a basin directory written here by hand.
# Checks: the data files hold what the inputs hold (bin centres, densities, marks,
# masses by the midpoint rule), the marks and the deterministic state sit where the
# closed form puts them, the scripts rerun on their own, and every figure is a valid
# PNG (SVG, PDF) that is not blank: decoded by tests/png_check.c (zlib), with more than
# one colour and some ink. Errors: missing gnuplot, failing gnuplot, bad kinds, times
# and inputs.
set -u
: "${GEARPI:?}" "${GP_BUILD_DIR:?}" "${GP_SOURCE_DIR:?}"
SAMPLE="$GP_BUILD_DIR/test_h5_sample"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_plot.XXXXXX"
tmp=$work
holds() { awk_true "$1"; } # awk condition over nothing: exit status 0 if true

"${CC:-cc}" -std=c11 -O2 -Wall -Wextra -Werror -o "$tmp/png_check" "$GP_SOURCE_DIR/tests/png_check.c" -lz \
  || { echo "cannot build png_check" >&2; exit 1; }
PNG="$tmp/png_check"

# png_check itself: a white image has one colour; a left half filled red has ink 0.5
# (up to the anti-aliased edge column: 1/200); a cut file is rejected.
gnuplot -e "set term pngcairo size 200,100; set output '$tmp/white.png'; unset border; unset tics; unset key; plot [0:1][0:1] 2" \
  && ! "$PNG" "$tmp/white.png" >/dev/null 2>&1 && ok || bad "png_check accepts a white image"
gnuplot -e "set term pngcairo size 200,100; set output '$tmp/half.png'; set margins 0,0,0,0; unset border; unset tics; unset key; set style fill solid noborder; plot [0:1][0:1] '+' using (0.25):(0.5):(0.25):(0.5) with boxxy fc rgb '#ff0000'" \
  || bad "gnuplot cannot draw the half-red image"
out=$("$PNG" "$tmp/half.png") && set -- $out && expect "$1x$2" "200x100" "png_check size" \
  && { holds "$4 > 0.49 && $4 < 0.51" && ok || bad "half-red ink $4, expected 0.5 +- 0.01"; } \
  || bad "png_check rejects the half-red image"
head -c $(($(wc -c < "$tmp/half.png") / 2)) "$tmp/half.png" > "$tmp/cut.png"
"$PNG" "$tmp/cut.png" >/dev/null 2>&1 && bad "png_check accepts a truncated PNG" || ok
printf 'not a png at all, just some text to fill the minimum size of a PNG ...' > "$tmp/text.png"
"$PNG" "$tmp/text.png" >/dev/null 2>&1 && bad "png_check accepts text" || ok

# figure: valid, not blank; MIN_INK the least fraction of non-background pixels
figure_ok() { # FILE MIN_COLOURS MIN_INK WHAT
  if [ ! -s "$1" ]; then bad "$4: $1 missing"; return; fi
  if "$PNG" "$1" --min-colours "$2" --min-ink "$3" >/dev/null; then ok; else bad "$4: $1 blank or invalid"; fi
}

"$SAMPLE" --write "$tmp/pi.h5" --method pi --mean-x 0 || { echo "cannot write sample" >&2; exit 1; }
"$SAMPLE" --write "$tmp/mc.h5" --method mc --mean-x 0.45 || exit 1

cat > "$tmp/rattle.ini" <<'EOF'
[model]
type = rattle
alpha = 0.05
f0 = 0
f1 = 0.3
restitution = 0.9
[noise]
D = 0.005
[initial]
mean = 0.2, -0.3
var = 0.01, 0.01
[grid]
x = -1, 1, 20
v = -1.5, 1.5, 30
[time]
dt = T/50
end = 6T
output = 6T
EOF

# ---- joint density: map with marks, default output time (the last: 40T) ----------------
T=$(awk 'BEGIN { printf "%.17g", 2 * atan2(0, -1) / 0.85 }')
out=$("$GEARPI" plot "$tmp/pi.h5" -k map -o "$tmp/map" --mark 0.2,0 --det "$tmp/rattle.ini" \
      --name gauss 2> "$tmp/err") || bad "plot map failed: $(cat "$tmp/err")"
expect "$out" "$tmp/map.png" "map: the figure's path on stdout"
figure_ok "$tmp/map.png" 50 0.05 "map"
[ -s "$tmp/map.dat" ] && [ -s "$tmp/map.gp" ] && ok || bad "map: data and script beside the figure"
# data set 0: 120 x 100 rows x v p in blocks of constant v, bin centres, p the Gaussian of
# mean (0.2, 0); data set 1: the marks
awk -v T="$T" '
  BEGIN { set = 0 }
  function pdf(x, v,   zx, zv) { zx = (x - 0.2) / 0.3; zv = v / 0.5
    return exp(-0.5 * (zx * zx - 0.6 * zx * zv + zv * zv) / 0.91) / (2 * atan2(0, -1) * 0.15 * sqrt(0.91)) }
  /^#/ { next }
  /^$/ { blank++; next }
  { if (blank >= 2) { set++; blank = 0 } else if (blank == 1) { blocks[set]++; blank = 0 } }
  set == 0 { n0++; i = n0 - 1; ix = i % 120; iv = int(i / 120)
    x = -3 + (ix + 0.5) * 0.05; v = -2.5 + (iv + 0.5) * 0.05
    if (($1 - x) ^ 2 > 1e-18 || ($2 - v) ^ 2 > 1e-18) bad_xy++
    d = $3 - pdf(x, v); if (d < 0) d = -d; if (d > 1e-9 * (1 + pdf(x, v))) bad_p++
    mass += $3 * 0.05 * 0.05; if ($3 > pmax) pmax = $3 }
  set == 1 { marks[++nm] = $1 " " $2 }
  END {
    if (n0 != 12000) { print "map.dat: " n0 " density rows, expected 12000"; exit 1 }
    if (blocks[0] + 1 != 100) { print "map.dat: " blocks[0] + 1 " blocks, expected 100"; exit 1 }
    if (bad_xy || bad_p) { print "map.dat: " bad_xy " coordinates and " bad_p " densities differ"; exit 1 }
    # the box holds all but 2 Phi(-5) (v) and 2 Phi(-10.7) (x): the midpoint rule on a
    # Gaussian is spectrally accurate
    if ((mass - 1) ^ 2 > 1e-12) { print "map.dat: mass " mass; exit 1 }
    if (nm != 2) { print "map.dat: " nm " marks, expected 2"; exit 1 }
    # the first mark is --mark 0.2,0; the second the closed form at t = 40T
    t = 40 * T; x = 0.2 - 0.3 * sin(t); v = -0.3 * cos(t)
    split(marks[1], a, " "); split(marks[2], b, " ")
    if (a[1] != 0.2 || a[2] != 0) { print "map.dat: mark 1 is " marks[1]; exit 1 }
    if ((b[1] - x) ^ 2 + (b[2] - v) ^ 2 > 1e-14) { print "map.dat: det mark " marks[2] ", closed form " x " " v; exit 1 }
    printf "%.10g\n", pmax > "/dev/stderr"
  }' "$tmp/map.dat" 2> "$tmp/pmax" && ok || bad "map data: $(cat "$tmp/pmax")"
# the script's colour scale is the data's largest value; title names case, method, time
grep -q "^pmax = $(tail -1 "$tmp/pmax") " "$tmp/map.gp" && ok || bad "map.gp: pmax is not the largest density"
grep -q "set title 'gauss: joint density, PI (sample-pi), t = 40T'" "$tmp/map.gp" && ok || bad "map title"
grep -q "set xlabel '{/:Italic x}'" "$tmp/map.gp" && grep -q "set ylabel '{/:Italic v}'" "$tmp/map.gp" \
  && ok || bad "map axis labels"
# the deterministic state is reported as well
grep -q "deterministic state at t = " "$tmp/err" && ok || bad "map: --det state not reported"

# the script reruns on its own in its directory and redraws the same kind of figure
rm -f "$tmp/map.png"
(cd "$tmp" && gnuplot map.gp) && figure_ok "$tmp/map.png" 50 0.05 "map redrawn by its script" \
  || bad "map.gp does not rerun"

# --time picks the output; an absent time fails and lists the times there are
"$GEARPI" plot "$tmp/pi.h5" -k map --time 39.25T -o "$tmp/map2" > /dev/null || bad "plot --time 39.25T"
grep -q "t = 39.25T" "$tmp/map2.gp" && ok || bad "map at 39.25T: title"
awk '/^#/ || /^$/ { next } { if ($3 > m) { m = $3; x = $1; v = $2 } } END { exit !((x - 0.125) ^ 2 < 1e-12 && (v - 0.025) ^ 2 < 1e-12 || (x - 0.075) ^ 2 < 1e-12 && (v + 0.025) ^ 2 < 1e-12) }' "$tmp/map2.dat" \
  && ok || bad "map at 39.25T: the largest bin is not next to the mean (0.1, 0)"
"$GEARPI" plot "$tmp/pi.h5" -k map --time 12T -o "$tmp/none" > /dev/null 2> "$tmp/err" \
  && bad "plot at an absent time succeeded" || { grep -q "39.25T" "$tmp/err" && ok || bad "absent time: times not listed"; }

# ---- two results side by side, log colour scale; surface; svg and pdf -----------------
"$GEARPI" plot "$tmp/pi.h5" "$tmp/mc.h5" -k map --log -o "$tmp/map-log" >/dev/null 2>"$tmp/err" \
  || bad "map of two results: $(cat "$tmp/err")"
figure_ok "$tmp/map-log.png" 50 0.1 "two-panel log map"
grep -q "set multiplot" "$tmp/map-log.gp" && [ "$(grep -c "^plot data index" "$tmp/map-log.gp")" -eq 2 ] && grep -q "log10" "$tmp/map-log.gp" \
  && ok || bad "two-panel log map script"
grep -q "MC (sample-mc, 1e6 samples)" "$tmp/map-log.gp" && ok || bad "MC panel title"
"$GEARPI" plot "$tmp/pi.h5" -k surface --det "$tmp/rattle.ini" -o "$tmp/surface" >/dev/null 2>&1 \
  || bad "surface failed"
figure_ok "$tmp/surface.png" 50 0.05 "surface"
"$GEARPI" plot "$tmp/pi.h5" -k map -o "$tmp/vector.svg" >/dev/null || bad "svg failed"
head -c 200 "$tmp/vector.svg" | grep -q "<svg" && ok || bad "svg: not an SVG"
"$GEARPI" plot "$tmp/pi.h5" -k marginals --format pdf -o "$tmp/paper" >/dev/null || bad "pdf failed"
[ "$(head -c 4 "$tmp/paper.pdf")" = "%PDF" ] && ok || bad "pdf: not a PDF"

# ---- marginals: PI and MC overlaid, linear and log --------------------------------------
"$GEARPI" plot "$tmp/pi.h5" "$tmp/mc.h5" -k marginals -o "$tmp/marg" --time 40T >/dev/null \
  || bad "marginals failed"
figure_ok "$tmp/marg.png" 20 0.01 "marginals"
# data sets: 0 PI x (2 columns), 1 PI v, 2 MC x (3 columns: p, se), 3 MC v; the x marginal
# of N(0.2, 0.3^2) resp. N(0.65, 0.3^2) integrates to 1 - 2 Phi(-9) by the midpoint rule
awk 'BEGIN { set = 0 } /^#/ { next } /^$/ { blank++; next } { if (blank >= 2) set++; blank = 0
       n[set]++; cols[set] = NF; mass[set] += $2 * 0.05; if (set == 2) mean += $1 * $2 * 0.05 }
     END { if (n[0] != 120 || n[1] != 100 || n[2] != 120 || n[3] != 100) { print "rows " n[0] " " n[1] " " n[2] " " n[3]; exit 1 }
           if (cols[0] != 2 || cols[2] != 3) { print "columns " cols[0] " " cols[2]; exit 1 }
           for (s = 0; s < 4; s++) if ((mass[s] - 1) ^ 2 > 1e-12) { print "mass " s " " mass[s]; exit 1 }
           if ((mean - 0.65) ^ 2 > 1e-12) { print "MC mean " mean; exit 1 } }' "$tmp/marg.dat" > "$tmp/why" \
  && ok || bad "marginal data: $(cat "$tmp/why")"
grep -q "with histeps" "$tmp/marg.gp" && grep -q "with lines" "$tmp/marg.gp" && ok \
  || bad "marginals: MC as histogram steps, PI as lines"
"$GEARPI" plot "$tmp/pi.h5" "$tmp/mc.h5" -k marginal-v --log -o "$tmp/margv" >/dev/null || bad "log marginal failed"
figure_ok "$tmp/margv.png" 20 0.01 "log marginal"
grep -q "set logscale y" "$tmp/margv.gp" && ok || bad "log marginal: no log axis"
# legends of results, and an output directory that does not exist yet
"$GEARPI" plot "$tmp/pi.h5" "$tmp/mc.h5" "$tmp/pi.h5" -k marginal-x --legend "r = 0.03" --legend "r = 0.06" \
  -o "$tmp/new/dir/legends" >/dev/null || bad "marginals with legends"
grep -q "title 'r = 0.03'" "$tmp/new/dir/legends.gp" && grep -q "title 'r = 0.06'" "$tmp/new/dir/legends.gp" \
  && grep -q "title 'PI (sample-pi)'" "$tmp/new/dir/legends.gp" && ok || bad "result legends"
figure_ok "$tmp/new/dir/legends.png" 10 0.01 "marginals with legends"
# default kinds: map, surface, marginals with suffixes
out=$("$GEARPI" plot "$tmp/pi.h5" "$tmp/mc.h5" -o "$tmp/all" | tr '\n' ' ')
expect "$out" "$tmp/all-map.png $tmp/all-surface.png $tmp/all-marginals.png " "default kinds"

# ---- deterministic response ---------------------------------------------------------------
"$GEARPI" det "$tmp/rattle.ini" -o "$tmp/det" >/dev/null || bad "det failed"
out=$("$GEARPI" plot "$tmp/det" -o "$tmp/det-fig" --case "$tmp/rattle.ini" --after 2T | tr '\n' ' ') \
  || bad "det plot failed"
expect "$out" "$tmp/det-fig-history.png $tmp/det-fig-phase.png $tmp/det-fig-poincare.png " "det kinds"
figure_ok "$tmp/det-fig-history.png" 10 0.01 "history"
figure_ok "$tmp/det-fig-phase.png" 10 0.005 "phase"
figure_ok "$tmp/det-fig-poincare.png" 5 0.002 "poincare"
# the history data: t >= 2T only, and on the closed form; the section at t = kT, k = 2..6
awk -v P="$(awk 'BEGIN { printf "%.17g", 2 * atan2(0, -1) }')" '
  BEGIN { set = 0 } /^#/ { next } /^$/ { blank++; next } { if (blank >= 2) set++; blank = 0 }
  set == 0 { n++; if ($1 < 2 * P - 1e-9) early++
    e = ($2 - (0.2 - 0.3 * sin($1))) ^ 2 + ($3 + 0.3 * cos($1)) ^ 2; if (e > err) err = e }
  set == 1 { ns++; k = $1 / P; if ((k - int(k + 0.5)) ^ 2 > 1e-18) offgrid++ }
  END { if (early || offgrid || ns != 5 || n < 400 || err > 1e-14) {
          print n " rows, " early " before 2T, " ns " section states, " offgrid " off kT, err^2 " err; exit 1 } }' \
  "$tmp/det-fig-history.dat" > "$tmp/why" && ok || bad "det data: $(cat "$tmp/why")"
grep -q "^T = 6.2831853071" "$tmp/det-fig-history.gp" && ok || bad "history: period from --case"
grep -q "rattle: deterministic response, t = 2T ... 6T" "$tmp/det-fig-history.gp" && ok || bad "history title"
# without --case the period comes from the Poincare states (k, t = kT), the name from the directory
"$GEARPI" plot "$tmp/det" -k history -o "$tmp/det-nocase" >/dev/null || bad "det plot without --case"
grep -q "^T = 6.2831853071" "$tmp/det-nocase.gp" && grep -q "title 'det: deterministic response, t = 0 ... 6T'" \
  "$tmp/det-nocase.gp" && ok || bad "history without --case: period or title"
# two responses overlaid, with legends
"$GEARPI" det "$tmp/rattle.ini" --from 0,-0.3 -o "$tmp/det2" >/dev/null || bad "det 2 failed"
"$GEARPI" plot "$tmp/det" "$tmp/det2" -k phase --legend one --legend two -o "$tmp/phase2" >/dev/null \
  || bad "two det responses"
grep -q "title 'one'" "$tmp/phase2.gp" && grep -q "title 'two'" "$tmp/phase2.gp" && ok || bad "det legends"
figure_ok "$tmp/phase2.png" 10 0.005 "two phase plots"

# ---- basin map ------------------------------------------------------------------------------
mkdir -p "$tmp/basin"
printf '1,1,2,2\n1,0,2,2\n1,1,1,2\n' > "$tmp/basin/map.csv"
printf 'axis,index,value\nx,0,-0.75\nx,1,-0.25\nx,2,0.25\nx,3,0.75\nv,0,-0.5\nv,1,0\nv,2,0.5\n' > "$tmp/basin/axes.csv"
printf 'id,period,x,v,fraction\n1,1,-0.5,0.1,0.5\n2,2,0.5,-0.1,0.41666666666666669\n' > "$tmp/basin/attractors.csv"
out=$("$GEARPI" plot "$tmp/basin" -o "$tmp/basin-fig" --name b) || bad "basin plot failed"
expect "$out" "$tmp/basin-fig.png" "basin figure path"
figure_ok "$tmp/basin-fig.png" 3 0.3 "basin"
# 12 start states; the same colour for the same attractor, another for each other and for none
awk 'BEGIN { set = 0 } /^#/ { next } /^$/ { blank++; next } { if (blank >= 2) set++; blank = 0 }
     set == 0 { n++; c[$3] = c[$3] == "" ? $4 " " $5 " " $6 : c[$3]; if (c[$3] != $4 " " $5 " " $6) mixed++ }
     set == 1 { na++ }
     END { if (n != 12 || na != 2 || mixed || c[0] == c[1] || c[1] == c[2] || c[0] == c[2]) exit 1 }' \
  "$tmp/basin-fig.dat" && ok || bad "basin data"
grep -q "1: period 1, 50.0 %" "$tmp/basin-fig.gp" && grep -q "2: period 2, 41.7 %" "$tmp/basin-fig.gp" \
  && grep -q "none: 8.3 %" "$tmp/basin-fig.gp" && ok || bad "basin legend"
printf '1,1,2,2\n1,0,2,2\n' > "$tmp/basin/map.csv"
"$GEARPI" plot "$tmp/basin" -o "$tmp/basin-bad" 2> "$tmp/err" && bad "short map.csv accepted" \
  || { grep -q "map.csv has 2 lines" "$tmp/err" && ok || bad "short map.csv: $(cat "$tmp/err")"; }

# ---- errors ---------------------------------------------------------------------------------
GEARPI_GNUPLOT=/nonexistent/gnuplot "$GEARPI" plot "$tmp/pi.h5" -k map -o "$tmp/nognu" >/dev/null 2> "$tmp/err"
rc=$?
expect "$rc" 1 "missing gnuplot: exit status"
grep -q "not found" "$tmp/err" && [ -s "$tmp/nognu.gp" ] && [ -s "$tmp/nognu.dat" ] && [ ! -e "$tmp/nognu.png" ] \
  && ok || bad "missing gnuplot: message, or script and data not kept: $(cat "$tmp/err")"
GEARPI_GNUPLOT=false "$GEARPI" plot "$tmp/pi.h5" -k map -o "$tmp/gnufail" >/dev/null 2> "$tmp/err"
expect "$?" 1 "failing gnuplot: exit status"
grep -q "failed" "$tmp/err" && ok || bad "failing gnuplot: $(cat "$tmp/err")"
"$GEARPI" plot "$tmp/pi.h5" -k map --no-run -o "$tmp/norun" > "$tmp/out" || bad "--no-run"
[ -s "$tmp/norun.gp" ] && [ ! -e "$tmp/norun.png" ] && ok || bad "--no-run drew a figure"
"$GEARPI" plot "$tmp/pi.h5" -k contour -o "$tmp/x" >/dev/null 2>&1; expect "$?" 2 "unknown kind"
"$GEARPI" plot "$tmp/pi.h5" -k history -o "$tmp/x" >/dev/null 2>&1; expect "$?" 2 "kind of another input"
"$GEARPI" plot "$tmp/pi.h5" "$tmp/det" -o "$tmp/x" >/dev/null 2>&1; expect "$?" 2 "mixed inputs"
"$GEARPI" plot "$tmp/nothing.h5" -o "$tmp/x" >/dev/null 2>&1; expect "$?" 1 "missing input"
"$GEARPI" plot "$tmp/rattle.ini" -o "$tmp/x" >/dev/null 2>&1; expect "$?" 1 "not a result"
"$GEARPI" plot "$tmp/pi.h5" -o "$tmp/x.png" --format svg >/dev/null 2>&1; expect "$?" 2 "-o extension against --format"

echo "cli_plot: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
