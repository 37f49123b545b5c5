#!/usr/bin/env bash
# gearpi mc: help, usage errors, a small C3a run (3000 samples, 2 periods) written as HDF5
# and read back with gearpi export (mass in box, positive variances with standard errors,
# densities on the display grid), the same file for 1 and 2 threads and a different one
# for another seed, a small C4 run that stays in the gap, and the refusals (output time off
# the step grid, unwritable output) leaving nothing behind.
set -u
: "${GEARPI:?}" "${GP_SOURCE_DIR:?}" "${GP_BUILD_DIR:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_mc.XXXXXX"
tmp=$work
CASE="$GP_SOURCE_DIR/examples/c3a.ini"
SMALL=(--set grid.x=-1.8,3.2,25 --set grid.v=-1.8,1.8,18 --set time.end=2T --set "time.output=T,2T"
       --set mc.samples=3000)

out=$("$GEARPI" mc --help) && ok || bad "--help exit status"
for word in samples seed dt Philox bridge "v+ = -s v-" threads; do
  echo "$out" | grep -q -- "$word" && ok || bad "--help does not mention $word"
done

"$GEARPI" mc "$CASE" 2>/dev/null; [ $? -eq 2 ] && ok || bad "missing -o: exit 2"
"$GEARPI" mc -o "$tmp/x.h5" 2>/dev/null; [ $? -eq 2 ] && ok || bad "missing CASE: exit 2"
"$GEARPI" mc "$CASE" -o "$tmp/x.h5" --threads 0 2>/dev/null; [ $? -eq 2 ] && ok || bad "--threads 0: exit 2"

"$GEARPI" mc "$CASE" -o "$tmp/a.h5" "${SMALL[@]}" --threads 1 2>"$tmp/a.err" && ok ||
  bad "run failed: $(cat "$tmp/a.err")"
[ -s "$tmp/a.h5" ] && ok || bad "no result file"
ls "$tmp" | grep -q "tmp" && bad "temporary left behind" || ok
for word in "3000 samples" "sample-steps/s" "contact crossings" "mass in box" "var_x" "regions"; do
  grep -q -- "$word" "$tmp/a.err" && ok || bad "summary lacks '$word': $(cat "$tmp/a.err")"
done
grep -q $'\r' "$tmp/a.err" && bad "progress line drawn off a terminal" || ok

mom=$("$GEARPI" export "$tmp/a.h5" --what moments --se) && ok || bad "export moments"
[ "$(echo "$mom" | wc -l)" = 3 ] && ok || bad "two output times expected: $mom"
# columns t,mass,mean_x,mean_v,var_x,cov_xv,var_v, then the standard errors
echo "$mom" | awk -F, 'NR > 1 { if ($2 != 1 || $5 <= 0 || $7 <= 0 || $9 <= 0 || $11 <= 0 || $13 <= 0) bad = 1 }
                       END { exit bad }' && ok || bad "mass, variances or standard errors: $mom"
[ "$("$GEARPI" export "$tmp/a.h5" --what joint --time 2T | wc -l)" = $((50 * 36 + 1)) ] && ok ||
  bad "display grid: 50 x 36 bins"
# the marginal density integrates to the mass in box: sum p * (5 / 50) = 1
"$GEARPI" export "$tmp/a.h5" --what marginal-x --time T |
  awk -F, 'NR > 1 { s += $2 * 0.1 } END { exit !(s > 1 - 1e-9 && s < 1 + 1e-9) }' && ok ||
  bad "marginal-x does not integrate to 1"

"$GEARPI" mc "$CASE" -o "$tmp/b.h5" "${SMALL[@]}" --threads 2 -q 2>"$tmp/b.err" && ok ||
  bad "run with 2 threads"
[ -s "$tmp/b.err" ] && bad "--quiet printed: $(cat "$tmp/b.err")" || ok
for what in joint marginal-v; do
  cmp -s <("$GEARPI" export "$tmp/a.h5" --what $what --time 2T --se) \
         <("$GEARPI" export "$tmp/b.h5" --what $what --time 2T --se) && ok || bad "1 and 2 threads differ ($what)"
done
cmp -s <("$GEARPI" export "$tmp/a.h5" --what moments --se) <("$GEARPI" export "$tmp/b.h5" --what moments --se) &&
  ok || bad "1 and 2 threads differ (moments)"
"$GEARPI" mc "$CASE" -o "$tmp/c.h5" "${SMALL[@]}" --set mc.seed=2 -q && ok || bad "run with seed 2"
cmp -s <("$GEARPI" export "$tmp/a.h5" --what moments) <("$GEARPI" export "$tmp/c.h5" --what moments) &&
  bad "seed 2 gives the same moments as seed 1" || ok

"$GEARPI" mc "$GP_SOURCE_DIR/examples/c4.ini" -o "$tmp/r.h5" --set time.end=2T --set time.output=2T \
  --set mc.samples=2000 -q 2>"$tmp/r.err" && ok || bad "C4 run: $(cat "$tmp/r.err")"
"$GEARPI" export "$tmp/r.h5" --what regions |
  awk -F, 'NR > 1 { if ($2 != 0 || $3 != 1 || $4 != 0) bad = 1 } END { exit bad }' && ok ||
  bad "C4 samples left the gap: $("$GEARPI" export "$tmp/r.h5" --what regions)"

"$GEARPI" mc "$CASE" -o "$tmp/d.h5" "${SMALL[@]}" --set mc.dt=T/7 --set time.output=T/2 2>"$tmp/d.err"
[ $? -eq 1 ] && grep -q "step grid" "$tmp/d.err" && ok || bad "output off the step grid: $(cat "$tmp/d.err")"
[ -e "$tmp/d.h5" ] && bad "file written after an error" || ok
"$GEARPI" mc "$CASE" -o "$tmp/no/such/dir/e.h5" "${SMALL[@]}" 2>"$tmp/e.err"
[ $? -eq 1 ] && [ -s "$tmp/e.err" ] && ok || bad "unwritable output: $(cat "$tmp/e.err")"
[ -z "$(ls "$tmp/no" 2>/dev/null)" ] && ok || bad "something left in an unwritable place"

echo "cli_mc: $checks checks, $fails failed"
[ $fails -eq 0 ]
