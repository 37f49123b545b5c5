#!/usr/bin/env bash
# The excitation keys of docs/MODELS.md §8.4 end to end (docs/EXCITATION.md): the spur
# example's stiffness table read in N/m from its CSV file (the units of its header) into the
# dimensionless kappa of its canonical text, and that text read back to the same case; a
# path-integration scheme that does not take the excitation refuses at the start of the run
# and names the scheme that does; the deterministic response and Monte Carlo run it.
set -u
: "${GEARPI:?set GEARPI to the gearpi program}"
: "${GP_SOURCE_DIR:?set GP_SOURCE_DIR to the source tree}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch

ex=$GP_SOURCE_DIR/examples/spur-iso.ini
"$GEARPI" case "$ex" >"$work/canon.ini" 2>"$work/err" || bad "gearpi case spur-iso: $(cat "$work/err")"
# k_m = 0.6 x 5.32e8 + 0.4 x 2.8e8 = 4.312e8: kappa 5.32e8 / 4.312e8 and 2.8e8 / 4.312e8
awk_line=$(grep '^stiffness.points' "$work/canon.ini")
awk -v l="$awk_line" 'BEGIN { n = split(l, a, /[=,]/); d = a[3] - 5.32e8 / 4.312e8; s = a[7] - 2.8e8 / 4.312e8
    exit !(n >= 7 && d * d < 1e-24 && s * s < 1e-24) }' && ok || bad "stiffness.points: $awk_line"
grep -q '^load.base = 25$' "$work/canon.ini" && ok || bad "load.base not in the canonical text"
grep -q '^te.cos = 0.02, 0.0028, -0.0021$' "$work/canon.ini" && ok || bad "te.cos not in the canonical text"
"$GEARPI" case "$work/canon.ini" | grep -v '^;' >"$work/again.ini"
grep -v '^;' "$work/canon.ini" | diff - "$work/again.ini" >/dev/null && ok || bad "canonical text does not read back"

# closed-form takes no linear stiffness table: refused, naming spline
if "$GEARPI" pi "$ex" --set pi.scheme=closed-form --set time.end=0.01T --set time.output=0.01T \
    -o "$work/r.h5" >"$work/out" 2>&1; then
    bad "closed-form ran a linear stiffness table"
else
    grep -q 'does not take the linear stiffness table' "$work/out" && grep -q 'use spline' "$work/out" \
        && ok || bad "closed-form's refusal: $(cat "$work/out")"
fi
# the deterministic response and a short Monte Carlo run
"$GEARPI" det "$ex" --times 0.5T >"$work/det" 2>&1 && [ "$(wc -l <"$work/det")" = 2 ] && ok \
    || bad "det: $(cat "$work/det")"
"$GEARPI" mc "$ex" --set mc.samples=2000 --set time.end=0.2T --set time.output=0.2T \
    -o "$work/m.h5" >"$work/mc" 2>&1 && ok || bad "mc: $(cat "$work/mc")"
"$GEARPI" export "$work/m.h5" --what moments | awk -F, 'NR == 2 { exit !($2 > 0.99) }' && ok \
    || bad "mc moments"
echo "cli_excitation: $checks checks, $fails failed"
[ "$fails" = 0 ]
