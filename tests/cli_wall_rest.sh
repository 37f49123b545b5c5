#!/usr/bin/env bash
# The case key pi.spline.wall_rest reaches the spline scheme, and the run's mass warning gives
# the advice of docs/SPLINE.md ("Low restitution"). C4's set-up at restitution s = 0.5
# (40 x 60 cells, T/100) to 5T: with the wall node at rest by its point value the scheme is
# unstable there and the mass in box grows past any probability (measured 1.31 at 5T; the
# test asks > 1.1); with the default (the mean of its wall neighbours) it stays bounded and
# falls instead (measured 0.7625, peak 1.028; asked: below 1.05 throughout, and at 5T
# within 0.005 of the 0.763 that docs/SPLINE.md states), and the
# "mass lost" warning names the degenerate scheme, which conserves mass there (asked: its mass
# at 5T within 1e-3 of 1 and no mass warning; measured 0.9999995 at 10T).
set -u
: "${GEARPI:?}" "${GP_SOURCE_DIR:?}" "${GP_BUILD_DIR:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_wall_rest.XXXXXX"
CASE="$GP_SOURCE_DIR/examples/c4.ini"
ARGS=(--set model.restitution=0.5 --set time.end=5T --set time.output=5T --threads 2)

final_mass() { awk '/mass in box at t =/ { print $NF }' "$1"; }

"$GEARPI" pi "$CASE" "${ARGS[@]}" --set pi.scheme=spline --set pi.spline.wall_rest=point \
  -o "$work/point.h5" 2>"$work/point.err" && ok || bad "point run: $(cat "$work/point.err")"
"$GEARPI" pi "$CASE" "${ARGS[@]}" --set pi.scheme=spline -o "$work/mean.h5" 2>"$work/mean.err" &&
  ok || bad "default run: $(cat "$work/mean.err")"
"$GEARPI" pi "$CASE" "${ARGS[@]}" --set pi.scheme=degenerate -o "$work/deg.h5" 2>"$work/deg.err" &&
  ok || bad "degenerate run: $(cat "$work/deg.err")"
mp=$(final_mass "$work/point.err")
mm=$(final_mass "$work/mean.err")
md=$(final_mass "$work/deg.err")
awk_true "$mp > 1.1" && ok || bad "point value: mass $mp at 5T, expected the blow-up (> 1.1)"
# the loss is bounded by what docs/SPLINE.md ("Low restitution") states for this set-up
# (s = 0.5, 40 x 60, T/100: mass 0.763 at 5T): within 0.005 of it, so that the document
# stays right to two digits (a larger loss, or a fix of it, must update the document)
awk_true "$mm < 1.0" && ok || bad "default: mass $mm at 5T, expected below 1"
awk_true "$mm >= 0.763 - 0.005 && $mm <= 0.763 + 0.005" && ok ||
  bad "default: mass $mm at 5T, docs/SPLINE.md states 0.763 (asked within 0.005)"
rose=$(sed -n 's/.*mass in box rose to \([0-9.e+-]*\).*/\1/p' "$work/mean.err")
[ -z "$rose" ] || awk_true "$rose < 1.05" && ok || bad "default: mass rose to $rose (asked below 1.05)"
grep -q "mass lost.*pi.scheme = degenerate conserves it" "$work/mean.err" && ok ||
  bad "the mass warning does not name the degenerate scheme: $(cat "$work/mean.err")"
awk_true "$md > 0.999 && $md < 1.001" && ok || bad "degenerate: mass $md at 5T"
grep -q "mass lost" "$work/deg.err" && bad "degenerate run warns of a mass loss" || ok

echo "cli_wall_rest: $checks checks, $fails failed"
[ $fails -eq 0 ]
