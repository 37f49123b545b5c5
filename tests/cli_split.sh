#!/usr/bin/env bash
# gearpi pi with pi.scheme = split (docs/MODELS.md §3.6) behind the result interface of every
# scheme: C3a on 100 x 72 cells to 2T at T/48 writes its HDF5 result (scheme split, mass kept
# within 1e-5), export (moments, regions, reliability, joint), compare against the spline's
# run at T/12 (L1 of the joint density 0.013, below 0.02: split's splitting error at T/48
# and its interpolations' on this grid, docs/NDIM.md §11.3), plot (a map and the marginals), the periodic steady state on 50 x 36
# cells (--steady: Anderson acceleration on split's steps, residual within the target
# 1e-10); the rattle model is refused by the case reader, naming the schemes that serve it.
# About 4 s of CPU (the spline's 12 planned phases take most of it).
set -u
: "${GEARPI:?}" "${GP_SOURCE_DIR:?}" "${GP_BUILD_DIR:?}"
. "$GP_SOURCE_DIR/tests/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_split.XXXXXX"
tmp=$work
CASE="$GP_SOURCE_DIR/examples/c3a.ini"
GRID=(--set grid.x=-1.8,3.2,100 --set grid.v=-1.8,1.8,72 --set time.end=2T
  --set time.output=1T,2T --threads 2)

"$GEARPI" pi "$CASE" -o "$tmp/split.h5" "${GRID[@]}" --set time.dt=T/48 --set pi.scheme=split -q \
  2>"$tmp/err" && ok || bad "split run: $(cat "$tmp/err")"
"$GEARPI" pi "$CASE" -o "$tmp/spline.h5" "${GRID[@]}" --set time.dt=T/12 --set pi.scheme=spline -q \
  2>"$tmp/err" && ok || bad "spline run: $(cat "$tmp/err")"
strings "$tmp/split.h5" | grep -qx "split" && ok || bad "the result does not name its scheme"
mom=$("$GEARPI" export "$tmp/split.h5" --what moments) && ok || bad "export moments"
echo "$mom" | awk -F, 'NR > 1 { if (($2 - 1)^2 > 1e-10) bad = 1 } END { exit bad }' &&
  ok || bad "mass not kept within 1e-5: $mom"
for what in regions reliability joint; do
  "$GEARPI" export "$tmp/split.h5" --what $what --time 2T >/dev/null 2>"$tmp/err" &&
    ok || bad "export $what: $(cat "$tmp/err")"
done
cmp=$("$GEARPI" compare "$tmp/spline.h5" "$tmp/split.h5" --time 2T --csv) && ok || bad "compare"
l1=$(echo "$cmp" | awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "l1_joint") c = i }
                            NR == 2 { print $c }')
awk_true "$l1 != \"\" && $l1 < 0.02" && ok || bad "L1(spline, split) = $l1 at 2T"
if command -v gnuplot >/dev/null; then
  figs=$("$GEARPI" plot "$tmp/split.h5" --kind map,marginals -o "$tmp/fig" --time 2T 2>"$tmp/err") &&
    ok || bad "plot: $(cat "$tmp/err")"
  [ "$(echo "$figs" | wc -l)" -ge 2 ] && ok || bad "plot printed no figures: $figs"
  for f in $figs; do [ -s "$f" ] && ok || bad "figure $f missing or empty"; done
fi
"$GEARPI" pi "$CASE" -o "$tmp/steady.h5" --set grid.x=-1.8,3.2,50 --set grid.v=-1.8,1.8,36 \
  --set time.dt=T/24 --set pi.scheme=split --steady 2>"$tmp/steady.err" &&
  ok || bad "split --steady: $(cat "$tmp/steady.err")"
res=$(awk '$1 == "residual" { print $2 }' "$tmp/steady.err")
awk_true "\"$res\" != \"\" && $res + 0 <= 1e-10" && ok || bad "steady residual $res above 1e-10"
grep -q "Anderson" "$tmp/steady.err" && ok || bad "steady state not by Anderson acceleration"
# The excitation of docs/MODELS.md §8.4 (gap.coast 1.5, a transmission error, a load
# harmonic) on 60 x 44 cells to 2T: split's back-contact mass P(x < -1.5) against the
# spline's. The two differ by their grid and step errors in this tail (13% measured); the
# level x < -1 holds 29 times as much (measured), so a 30% bound tells the level apart.
EXC=(--set model.gap.coast=1.5 --set model.te.cos=0.1,0.05 --set model.load.cos=0.05
  --set grid.x=-2.2,3.2,60 --set grid.v=-1.8,1.8,44 --set time.end=2T --set time.output=2T -q)
"$GEARPI" pi "$CASE" -o "$tmp/exc-split.h5" "${EXC[@]}" --set pi.scheme=split \
  --set time.dt=T/48 2>"$tmp/err" && ok || bad "split with excitation: $(cat "$tmp/err")"
"$GEARPI" pi "$CASE" -o "$tmp/exc-spline.h5" "${EXC[@]}" --set pi.scheme=spline \
  --set time.dt=T/12 2>"$tmp/err" && ok || bad "spline with excitation: $(cat "$tmp/err")"
b_split=$("$GEARPI" export "$tmp/exc-split.h5" --what regions | awk -F, 'END { print $2 }')
b_spline=$("$GEARPI" export "$tmp/exc-spline.h5" --what regions | awk -F, 'END { print $2 }')
awk_true "\"$b_split\" != \"\" && $b_spline > 0 && ($b_split / $b_spline - 1)^2 < 0.09" &&
  ok || bad "back contact with gap.coast 1.5: split $b_split, spline $b_spline"
"$GEARPI" pi "$GP_SOURCE_DIR/examples/c4.ini" -o "$tmp/r.h5" --set pi.scheme=split -q \
  2>"$tmp/err" && bad "rattle with split accepted" || ok
grep -q "spline" "$tmp/err" && grep -q "degenerate" "$tmp/err" &&
  ok || bad "the refusal does not name the schemes that serve rattle: $(cat "$tmp/err")"
# --dry-run: the work is the passes over the nodes, with a step timed on the spot
# (C3a, 51 x 37 nodes, T/12 to its end: 480 steps x 4 passes x 1887 nodes)
"$GEARPI" pi "$CASE" --set pi.scheme=split --dry-run 2>"$tmp/err" && ok || bad "split dry run"
grep -q "work: 480 steps x 4 passes x 1887 nodes = 3.62e+06 node-passes" "$tmp/err" &&
  ok || bad "split dry run work: $(cat "$tmp/err")"
awk '/node-passes/ { for (i = 1; i <= NF; i++) if ($i == "us") t = $(i - 1) }
  END { exit !(t > 0 && t < 1e6) }' "$tmp/err" && ok || bad "split dry run time: $(cat "$tmp/err")"
echo "cli_split: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
