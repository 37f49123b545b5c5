#!/usr/bin/env bash
# gearpi pi: help, usage errors, a small C3a run (25 x 18 cells, 2 periods) written as
# HDF5 and read back with gearpi export (mass kept at its initial quadrature value by the
# default normalisation, moments at the two output times), the same file for 1 and 2
# threads, and the refusals (scheme that does not serve the model, T/dt not whole,
# unwritable output leaves nothing).
set -u
: "${GEARPI:?}" "${GP_SOURCE_DIR:?}" "${GP_BUILD_DIR:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_pi.XXXXXX"
tmp=$work
CASE="$GP_SOURCE_DIR/examples/c3a.ini"
SMALL=(--set grid.x=-1.8,3.2,25 --set grid.v=-1.8,1.8,18 --set time.end=2T --set "time.output=T,2T")

out=$("$GEARPI" pi --help) && ok || bad "--help exit status"
echo "$out" | grep -q "closed-form" && echo "$out" | grep -q "truncation" && echo "$out" | grep -q "normalize" &&
  ok || bad "--help teaches the schemes and the [pi] keys"

"$GEARPI" pi "$CASE" 2>/dev/null; [ $? -eq 2 ] && ok || bad "missing -o: exit 2"
"$GEARPI" pi -o "$tmp/x.h5" 2>/dev/null; [ $? -eq 2 ] && ok || bad "missing CASE: exit 2"

"$GEARPI" pi "$CASE" -o "$tmp/a.h5" "${SMALL[@]}" --threads 1 2>"$tmp/a.err" && ok || bad "run failed: $(cat "$tmp/a.err")"
[ -s "$tmp/a.h5" ] && ok || bad "no result file"
ls "$tmp" | grep -q "tmp" && bad "temporary left behind" || ok
grep -q "mass in box" "$tmp/a.err" && grep -q "wall" "$tmp/a.err" && grep -q "mean" "$tmp/a.err" &&
  ok || bad "summary: $(cat "$tmp/a.err")"
grep -q $'\r' "$tmp/a.err" && bad "progress line drawn off a terminal" || ok

mom=$("$GEARPI" export "$tmp/a.h5" --what moments) && ok || bad "export moments"
[ "$(echo "$mom" | wc -l)" = 3 ] && ok || bad "two output times expected: $mom"
# normalised q: the mass stays at the initial quadrature mass (1 to 1e-6 for var 0.04 on
# cells of 0.2 with 2 Gauss points) up to what leaves the box (nothing here)
echo "$mom" | awk -F, 'NR > 1 { if (($2 - 1)^2 > 1e-8 || $5 <= 0 || $7 <= 0) bad = 1 } END { exit bad }' &&
  ok || bad "mass or variances: $mom"
[ "$("$GEARPI" export "$tmp/a.h5" --what joint --time 2T | wc -l)" = $((50 * 36 + 1)) ] && ok ||
  bad "display grid: 50 x 36 bins by default (cells x points)"
[ "$("$GEARPI" export "$tmp/a.h5" --what native --time T | wc -l)" = $((50 * 36 + 1)) ] && ok ||
  bad "native points"

"$GEARPI" pi "$CASE" -o "$tmp/b.h5" "${SMALL[@]}" --threads 2 -q 2>"$tmp/b.err" && ok || bad "run with 2 threads"
[ -s "$tmp/b.err" ] && bad "--quiet printed: $(cat "$tmp/b.err")" || ok
for what in native joint marginal-x; do
  cmp -s <("$GEARPI" export "$tmp/a.h5" --what $what --time 2T) <("$GEARPI" export "$tmp/b.h5" --what $what --time 2T) &&
    ok || bad "1 and 2 threads differ ($what)"
done

"$GEARPI" pi "$CASE" -o "$tmp/c.h5" "${SMALL[@]}" --set pi.scheme=closure 2>"$tmp/c.err"
[ $? -eq 1 ] && grep -q "closure" "$tmp/c.err" && ok || bad "closure on the piecewise model: $(cat "$tmp/c.err")"
[ -e "$tmp/c.h5" ] && bad "file written after an error" || ok
"$GEARPI" pi "$CASE" -o "$tmp/d.h5" "${SMALL[@]}" --set time.dt=T/12.5 --set time.output=2T 2>"$tmp/d.err"
[ $? -eq 1 ] && grep -q "whole number" "$tmp/d.err" && ok || bad "T/dt not whole: $(cat "$tmp/d.err")"
"$GEARPI" pi "$CASE" -o "$tmp/no/such/dir/e.h5" "${SMALL[@]}" 2>"$tmp/e.err"
[ $? -eq 1 ] && [ -s "$tmp/e.err" ] && ok || bad "unwritable output: $(cat "$tmp/e.err")"
[ -z "$(ls "$tmp/no" 2>/dev/null)" ] && ok || bad "something left in an unwritable place"

echo "cli_pi: $checks checks, $fails failed"
[ $fails -eq 0 ]
