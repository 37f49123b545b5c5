#!/usr/bin/env bash
# Numerical faults and resources at the command line (docs/ROBUSTNESS.md):
#  - a flow that blows up (pi, closure and spline), a Gaussian-closure covariance that is
#    not positive definite, and Monte Carlo samples that stop being finite: exit 1, one
#    message naming the step and the point or sample, no result file;
#  - mass leaving a box too small for the density: a warning with the amount and the time
#    on stderr and in the result file (its text stored in the 'warnings' attribute; the
#    file stays a valid result), none with pi.mass_warning = 1; a negative one refused;
#  - C2's step T/4: the step-too-long warning;
#  - --dry-run: the estimate (points, entries, multiply-adds; samples, sample-steps) on
#    stderr, exit 0, nothing written even with -o;
#  - a run whose estimate exceeds --max-memory, or the available memory (40000 x 40000
#    cells), is refused before it starts, with the estimate and a suggestion.
set -u
: "${GEARPI:?}" "${GP_SOURCE_DIR:?}" "${GP_BUILD_DIR:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_faults.XXXXXX"
tmp=$work
E="$GP_SOURCE_DIR/examples"
ONE=(--set time.end=T --set time.output=T)

# expect_fault NAME PATTERN... -- COMMAND...: exit 1, one line on stderr with every pattern,
# no result file
expect_fault() {
  local name=$1
  shift
  local pats=()
  while [ "$1" != "--" ]; do pats+=("$1"); shift; done
  shift
  rm -f "$tmp/out.h5"
  "$@" -o "$tmp/out.h5" 2>"$tmp/err"
  local rc=$?
  [ $rc -eq 1 ] && ok || bad "$name: exit $rc (want 1): $(cat "$tmp/err")"
  [ "$(wc -l <"$tmp/err")" -eq 1 ] && ok || bad "$name: not one line: $(cat "$tmp/err")"
  for p in "${pats[@]}"; do
    grep -q -- "$p" "$tmp/err" && ok || bad "$name: '$p' missing in: $(cat "$tmp/err")"
  done
  [ -e "$tmp/out.h5" ] && bad "$name: result written" || ok
  ls "$tmp" | grep -q "tmp\." && bad "$name: temporary left" || ok
}

expect_fault "closure blow-up" "step 1 (t = 0" "from (x, v) = (" "step size underflow" -- \
  "$GEARPI" pi "$E/c2.ini" "${ONE[@]}" --set model.a3=-1e100 --set grid.x=-1.8,0.29,8 \
  --set grid.v=-1.2,1.4,8
expect_fault "spline blow-up" "step 1 (t = 0" "node (" -- \
  "$GEARPI" pi "$E/c2.ini" "${ONE[@]}" --set model.a3=-1e100 --set pi.scheme=spline \
  --set grid.x=-1.8,0.29,8 --set grid.v=-1.2,1.4,8
expect_fault "closure covariance" "step 1 (t = 0" "not positive definite" "from (x, v) = (" -- \
  "$GEARPI" pi "$E/c2.ini" "${ONE[@]}" --set model.a3=0 --set model.a0=0 --set model.eps=0 \
  --set grid.x=9999999,10000001,8 --set grid.v=-1,1,8 --set initial.mean=1e7,0
expect_fault "mc not finite" "sample 0 " "after step 1 (t = 0" "from (0.5, " -- \
  "$GEARPI" mc "$E/c2.ini" "${ONE[@]}" --set model.a3=-1e100 --set mc.samples=2000 \
  --set initial.mean=0.5,0 --set initial.var=1e-300,1e-300 --threads 1

# ---- warnings -----------------------------------------------------------------------------
SMALLBOX=(--set grid.x=-1.8,1.6,17 --set grid.v=-1.8,1.8,18 --set time.end=2T --set time.output=2T)
"$GEARPI" pi "$E/c3a.ini" -o "$tmp/w.h5" "${SMALLBOX[@]}" -q 2>"$tmp/w.err" && ok ||
  bad "small box run: $(cat "$tmp/w.err")"
grep -q "warning: mass lost: the mass in box fell by .* by t = .*T), more than mass_warning = 0.001" \
  "$tmp/w.err" && ok || bad "mass warning: $(cat "$tmp/w.err")"
[ -s "$tmp/w.h5" ] && "$GEARPI" export "$tmp/w.h5" --what moments >/dev/null && ok ||
  bad "a result with warnings is a valid result"
grep -aq "mass lost: the mass in box fell by" "$tmp/w.h5" && ok || bad "the warning is not in the result file"
"$GEARPI" pi "$E/c3a.ini" -o "$tmp/w1.h5" "${SMALLBOX[@]}" --set pi.mass_warning=1 -q \
  2>"$tmp/w1.err" && ok || bad "small box run with mass_warning = 1"
grep -q "mass lost" "$tmp/w1.err" && bad "warned with pi.mass_warning = 1: $(cat "$tmp/w1.err")" || ok
"$GEARPI" pi "$E/c3a.ini" -o "$tmp/w2.h5" "${SMALLBOX[@]}" --set pi.mass_warning=-1 2>/dev/null
[ $? -eq 1 ] && ok || bad "pi.mass_warning = -1 accepted"
"$GEARPI" pi "$E/c2.ini" -o "$tmp/c2.h5" "${ONE[@]}" --set grid.x=-1.8,0.29,8 \
  --set grid.v=-1.2,1.4,8 -q 2>"$tmp/c2.err" && ok || bad "c2 run"
grep -q "warning: step too long: dt = 1.428 is 1.54 radians" "$tmp/c2.err" && ok ||
  bad "C2 step warning: $(cat "$tmp/c2.err")"

# ---- dry run ------------------------------------------------------------------------------
"$GEARPI" pi "$E/c3a.ini" --dry-run -o "$tmp/d.h5" 2>"$tmp/d.err" >"$tmp/d.out"
[ $? -eq 0 ] && ok || bad "pi --dry-run exit status: $(cat "$tmp/d.err")"
grep -q "native points" "$tmp/d.err" && grep -q "entries" "$tmp/d.err" &&
  grep -q "multiply-adds" "$tmp/d.err" && grep -q "memory: about" "$tmp/d.err" && ok ||
  bad "pi --dry-run output: $(cat "$tmp/d.err")"
[ -e "$tmp/d.h5" ] || [ -s "$tmp/d.out" ] && bad "pi --dry-run wrote something" || ok
"$GEARPI" mc "$E/c3a.ini" --dry-run 2>"$tmp/m.err"
[ $? -eq 0 ] && grep -q "sample-steps" "$tmp/m.err" && grep -q "1000000 samples" "$tmp/m.err" &&
  ok || bad "mc --dry-run: $(cat "$tmp/m.err")"
# the dry run still checks the case
"$GEARPI" pi "$E/c3a.ini" --dry-run --set time.dt=T/12.5 2>"$tmp/dd.err"
[ $? -eq 1 ] && grep -q "whole number" "$tmp/dd.err" && ok || bad "dry run of a bad case: $(cat "$tmp/dd.err")"

# ---- memory -------------------------------------------------------------------------------
"$GEARPI" pi "$E/c3a.ini" -o "$tmp/big.h5" --max-memory 1M 2>"$tmp/mm.err"
[ $? -eq 1 ] && grep -q "needs about" "$tmp/mm.err" && grep -q "more than the 1 MiB of --max-memory" \
  "$tmp/mm.err" && grep -q "fewer cells" "$tmp/mm.err" && ok || bad "--max-memory 1M: $(cat "$tmp/mm.err")"
[ -e "$tmp/big.h5" ] && bad "refused run wrote a result" || ok
"$GEARPI" mc "$E/c3a.ini" -o "$tmp/big.h5" --max-memory 100K 2>"$tmp/mm.err"
[ $? -eq 1 ] && grep -q "needs about" "$tmp/mm.err" && ok || bad "mc --max-memory: $(cat "$tmp/mm.err")"
HUGE=(--set grid.x=-1.8,3.2,40000 --set grid.v=-1.8,1.8,40000 --set pi.scheme=spline)
"$GEARPI" pi "$E/c3a.ini" -o "$tmp/big.h5" "${HUGE[@]}" 2>"$tmp/huge.err"
[ $? -eq 1 ] && grep -q "needs about .* TiB" "$tmp/huge.err" && grep -q "MemAvailable" "$tmp/huge.err" &&
  ok || bad "40000 x 40000 cells: $(cat "$tmp/huge.err")"
"$GEARPI" pi "$E/c3a.ini" --dry-run "${HUGE[@]}" 2>"$tmp/huge.err"
[ $? -eq 0 ] && grep -q "would be refused" "$tmp/huge.err" && ok || bad "dry run of a huge grid: $(cat "$tmp/huge.err")"
"$GEARPI" pi "$E/c3a.ini" -o "$tmp/big.h5" --max-memory 12Q 2>/dev/null
[ $? -eq 2 ] && ok || bad "--max-memory 12Q: exit 2"

echo "cli_faults: $checks checks, $fails failed"
[ $fails -eq 0 ]
