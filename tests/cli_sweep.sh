#!/usr/bin/env bash
# gearpi sweep (docs/SWEEP.md) on a tiny sweep: C3b on 25 x 18 cells (closed-form scheme), three
# values of Omega, stepping 10 periods. Checks, with the evaluation counter of the file
# (/points/evaluations: how many times each point was computed) as the timing-free
# evidence:
#  - --max-points 2 stops after two points (exit 0, "run the same command to continue");
#    the same command then computes only the third: every point computed exactly once,
#    and the table equals that of an uninterrupted run byte for byte (records printed
#    with %.17g, so bit for bit);
#  - SIGINT stops a longer sweep with 130 after a point has been stored; running it again
#    finishes it with every point computed once;
#  - a complete sweep run again computes nothing; a file of another sweep is refused
#    (and left alone), --restart replaces it;
#  - the deterministic branches are there in both directions, two coexisting solutions
#    at Omega = 0.75 (docs/MODELS.md §2.2);
#  - gearpi plot SWEEP.h5 draws a PNG that is not blank, its data holding every point;
#  - a point that fails (C3b with D = r on 25 x 18 cells loses all its probability) is
#    recorded as failed with its message, the others are computed, the exit status is 1
#    with a summary line, --table shows each point's status; a resumed run does not redo it;
#  - bad specs are refused with a reason: no parameter, a malformed range, an unknown
#    sweep key, a key the case does not have, a [sweep] line of the case file.
set -u
: "${GEARPI:?}" "${GP_SOURCE_DIR:?}" "${GP_BUILD_DIR:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_sweep.XXXXXX"
tmp=$work
# check DESCRIPTION COMMAND...: counted in $checks and $fails like ok and bad
check() { local what=$1; shift; if "$@"; then ok; else bad "$what"; fi; }
CASE="$GP_SOURCE_DIR/examples/c3b.ini"
SMALL=(--set grid.x=-1.8,3.2,25 --set grid.v=-1.8,1.8,18 --set time.end=10T
       --set time.output=10T --set sweep.param=model.omega --set sweep.method=stepping
       --set sweep.search=8,6 --set sweep.transient=60 --set sweep.max_periods=200
       --threads 2)
THREE=(--set sweep.values=0.7:0.8:0.05)

# column number of a header name in a CSV table
col() { head -1 "$1" | tr ',' '\n' | grep -nx "$2" | cut -d: -f1; }
# values of column $2 of table $1 (without the header), one per line
column() { local c; c=$(col "$1" "$2"); tail -n +2 "$1" | cut -d, -f"$c"; }

# ---- interrupted by --max-points, resumed ------------------------------------------------
"$GEARPI" sweep "$CASE" -o "$tmp/a.h5" "${SMALL[@]}" "${THREE[@]}" --max-points 2 -q \
  2>"$tmp/a.err"
check "--max-points run exits 0 (got $?)" [ $? -eq 0 ]
"$GEARPI" sweep "$CASE" -o "$tmp/a.h5" "${SMALL[@]}" "${THREE[@]}" --max-points 2 \
  2>"$tmp/a.err" >/dev/null || true
"$GEARPI" sweep --table "$tmp/a.h5" > "$tmp/a1.csv"
check "table has 3 points" [ "$(tail -n +2 "$tmp/a1.csv" | wc -l)" -eq 3 ]
done_after=$(column "$tmp/a1.csv" done | tr '\n' ' ')
# the first call stored points 0 and 1, the second (not quiet) call resumed and stored 2
check "second --max-points call resumed (said so)" grep -q "resuming .*2 of 3 points done" "$tmp/a.err"
check "all points done after the two calls: $done_after" [ "$done_after" = "1 1 1 " ]
check "every point computed once: $(column "$tmp/a1.csv" evaluations | tr '\n' ' ')" \
  [ "$(column "$tmp/a1.csv" evaluations | tr '\n' ' ')" = "1 1 1 " ]

# uninterrupted run: the same table, byte for byte (without rank and wall time)
"$GEARPI" sweep "$CASE" -o "$tmp/b.h5" "${SMALL[@]}" "${THREE[@]}" 2>"$tmp/b.err"
check "uninterrupted run exits 0" [ $? -eq 0 ]
"$GEARPI" sweep --table "$tmp/a.h5" --no-cost > "$tmp/a.csv"
"$GEARPI" sweep --table "$tmp/b.h5" --no-cost > "$tmp/b.csv"
check "resumed sweep equals the uninterrupted one" cmp -s "$tmp/a.csv" "$tmp/b.csv"
"$GEARPI" sweep --branches "$tmp/a.h5" > "$tmp/a-br.csv"
"$GEARPI" sweep --branches "$tmp/b.h5" > "$tmp/b-br.csv"
check "resumed branches equal the uninterrupted ones" cmp -s "$tmp/a-br.csv" "$tmp/b-br.csv"

# the records make sense: probabilities add to 1, mass in (0.9, 1], the mean mesh force is
# near f0 = 0.4 (in a periodic steady state the period average of kappa g(x) is f0; after
# 10 periods the transient has decayed by exp(-alpha 10 T / 2) < 0.02)
awk -F, -v m="$(col "$tmp/b.csv" mass)" -v b="$(col "$tmp/b.csv" p_back)" \
  -v s="$(col "$tmp/b.csv" p_separated)" -v d="$(col "$tmp/b.csv" p_drive)" \
  -v l="$(col "$tmp/b.csv" mean_load)" -v pk="$(col "$tmp/b.csv" peaks)" '
  NR > 1 { sum = $b + $s + $d
           if (sum < 1 - 1e-9 || sum > 1 + 1e-9) { print "regions sum " sum; bad = 1 }
           if ($m <= 0.9 || $m > 1 + 1e-9) { print "mass " $m; bad = 1 }
           if ($l < 0.4 * 0.97 || $l > 0.4 * 1.03) { print "mean load " $l; bad = 1 }
           if ($pk < 1) { print "peaks " $pk; bad = 1 } }
  END { exit bad }' "$tmp/b.csv" > "$tmp/sense.txt"
check "records make sense: $(tr '\n' ' ' < "$tmp/sense.txt")" [ ! -s "$tmp/sense.txt" ]

# branches: both directions, two periodic solutions at Omega = 0.75 each way
for dir in up down; do
  n=$(awk -F, -v d=$dir 'NR > 1 && $1 == d && $3 == 0.75 && $5 == 1' "$tmp/b-br.csv" | wc -l)
  check "$dir: two periodic branches at Omega = 0.75 (got $n)" [ "$n" -eq 2 ]
done

# --write-every: the file is written at the end even when no rewrite was due
"$GEARPI" sweep "$CASE" -o "$tmp/w.h5" "${SMALL[@]}" "${THREE[@]}" --max-points 2 \
  --write-every 1000 -q 2>"$tmp/w.err"
"$GEARPI" sweep --table "$tmp/w.h5" > "$tmp/w.csv"
check "--write-every 1000: the two points are in the file" \
  [ "$(column "$tmp/w.csv" done | tr '\n' ' ')" = "1 1 0 " ]

# ---- the figure ------------------------------------------------------------------------
"${CC:-cc}" -std=c11 -O2 -Wall -Wextra -Werror -o "$tmp/png_check" "$GP_SOURCE_DIR/tests/png_check.c" -lz \
  || bad "cannot build png_check"
fig=$("$GEARPI" plot "$tmp/b.h5" -o "$tmp/fig/sweep.png" 2>"$tmp/p.err")
check "gearpi plot SWEEP.h5 exits 0 and names the figure ($(cat "$tmp/p.err"))" \
  [ "$fig" = "$tmp/fig/sweep.png" ]
png_ok() { "$tmp/png_check" "$1" --min-colours 8 --min-ink 0.02 > /dev/null; }
check "the figure is a PNG that is not blank" png_ok "$tmp/fig/sweep.png"
# the data file holds the three random points and the branch points of both directions
n_random=$(awk '/^#/ { next } /^$/ { blank++; next } { if (blank >= 2) set++; blank = 0 }
  set == 0 && $1 != "NaN" { n++ } END { print n + 0 }' "$tmp/fig/sweep.dat")
check "figure data: 3 random points (got $n_random)" [ "$n_random" -eq 3 ]
n_branch=$(awk '/^#/ { next } /^$/ { blank++; next } { if (blank >= 2) set++; blank = 0 }
  set >= 1 && $1 != "NaN" { n++ } END { print n + 0 }' "$tmp/fig/sweep.dat")
n_rows=$(( $(wc -l < "$tmp/b-br.csv") - 1 ))
check "figure data: every branch point ($n_branch of $n_rows)" [ "$n_branch" -eq "$n_rows" ]

# ---- a complete sweep again: nothing computed ---------------------------------------------
"$GEARPI" sweep "$CASE" -o "$tmp/b.h5" "${SMALL[@]}" "${THREE[@]}" 2>"$tmp/c.err" >/dev/null
check "complete sweep again exits 0" [ $? -eq 0 ]
check "complete sweep again computes nothing" grep -q "^gearpi sweep: 0 points computed" "$tmp/c.err"
"$GEARPI" sweep --table "$tmp/b.h5" > "$tmp/b2.csv"
check "evaluations still 1" [ "$(column "$tmp/b2.csv" evaluations | tr '\n' ' ')" = "1 1 1 " ]

# ---- another sweep into the same file: refused, --restart replaces -------------------------
cp "$tmp/b.h5" "$tmp/b-before.h5"
"$GEARPI" sweep "$CASE" -o "$tmp/b.h5" "${SMALL[@]}" --set sweep.values=0.7,0.8 2>"$tmp/d.err"
check "another sweep is refused with 1 (got $?)" [ $? -eq 1 ]
check "refusal names the difference" grep -q "holds another sweep (the parameter values differ)" "$tmp/d.err"
check "refused file unchanged" cmp -s "$tmp/b.h5" "$tmp/b-before.h5"
"$GEARPI" sweep "$CASE" -o "$tmp/b.h5" "${SMALL[@]}" --set sweep.values=0.7,0.8 --restart 2>"$tmp/d.err"
check "--restart exits 0" [ $? -eq 0 ]
"$GEARPI" sweep --table "$tmp/b.h5" > "$tmp/b3.csv"
check "--restart replaced the sweep (2 points)" [ "$(tail -n +2 "$tmp/b3.csv" | wc -l)" -eq 2 ]

# ---- SIGINT ------------------------------------------------------------------------------
# Six points; the signal is sent once the file shows a finished point. A sweep that ended
# before the signal is tried again with more points.
rc=finished
for values in 0.6:0.85:0.05 0.6:0.9:0.02 0.55:0.95:0.01; do
  rm -f "$tmp/s.h5"
  "$GEARPI" sweep "$CASE" -o "$tmp/s.h5" "${SMALL[@]}" --set "sweep.values=$values" \
    2>"$tmp/s.err" &
  pid=$!
  while kill -0 $pid 2>/dev/null; do
    if [ -e "$tmp/s.h5" ] && "$GEARPI" sweep --table "$tmp/s.h5" 2>/dev/null |
        awk -F, 'NR > 1 && $3 == 1 { found = 1 } END { exit !found }'; then
      break
    fi
    sleep 0.05
  done
  kill -INT $pid 2>/dev/null
  wait $pid
  rc=$?
  [ $rc -ne 0 ] && break
  rc=finished
done
check "SIGINT exits 130 (got $rc)" [ "$rc" = 130 ]
check "SIGINT message says how to continue" grep -q "stopped by SIGINT .*run the same command" "$tmp/s.err"
"$GEARPI" sweep --table "$tmp/s.h5" > "$tmp/s1.csv"
n_done=$(column "$tmp/s1.csv" done | grep -c 1)
n_all=$(tail -n +2 "$tmp/s1.csv" | wc -l)
check "interrupted sweep kept some points but not all ($n_done of $n_all)" \
  [ "$n_done" -ge 1 -a "$n_done" -lt "$n_all" ]
"$GEARPI" sweep "$CASE" -o "$tmp/s.h5" "${SMALL[@]}" --set "sweep.values=$values" 2>"$tmp/s2.err"
check "resumed after SIGINT exits 0" [ $? -eq 0 ]
"$GEARPI" sweep --table "$tmp/s.h5" > "$tmp/s2.csv"
check "after SIGINT and resume every point computed once" \
  [ -z "$(column "$tmp/s2.csv" evaluations | grep -vx 1)" ]
check "after resume all done" [ -z "$(column "$tmp/s2.csv" done | grep -vx 1)" ]

# ---- failed points: recorded, the sweep goes on ------------------------------------------
# C3b with D = r on 25 x 18 cells: the closed-form transition is narrower than a cell and the
# steady solve's period loses all the probability ("no probability left in the box") at
# every Omega of 0.7:0.9:0.05; with D = 0.0025 or 0.003 it does not. So a sweep of
# noise.D over 0.0025, 0.0004, 0.003 fails at its middle point only.
DCASE="$GP_SOURCE_DIR/examples/c3b-D.ini"
FAILS=(--set grid.x=-1.8,3.2,25 --set grid.v=-1.8,1.8,18 --set sweep.search=8,6 --threads 2)
"$GEARPI" sweep "$DCASE" -o "$tmp/f5.h5" "${FAILS[@]}" --set sweep.param=model.omega \
  --set sweep.values=0.7:0.9:0.05 2>"$tmp/f5.err"
check "every point failing: exit 1 (got $?)" [ $? -eq 1 ]
check "every point failing: the summary says 5 of 5 ($(tail -1 "$tmp/f5.err"))" \
  grep -q "^gearpi sweep: 5 of 5 points failed (the first: point 0, model.omega = 0.7: .*no probability left in the box" "$tmp/f5.err"
check "every point failing: each is told, and the sweep goes on" \
  [ "$(grep -c "FAILED (numerical failure).*the sweep goes on" "$tmp/f5.err")" -eq 5 ]
"$GEARPI" sweep --table "$tmp/f5.h5" > "$tmp/f5.csv"
check "every point failing: all done and failed in the table" \
  [ "$(column "$tmp/f5.csv" status | tr '\n' ' ')" = "failed failed failed failed failed " -a \
    "$(column "$tmp/f5.csv" done | tr '\n' ' ')" = "1 1 1 1 1 " ]
MIXED=("${FAILS[@]}" --set sweep.param=noise.D --set sweep.values=0.0025,0.0004,0.003)
"$GEARPI" sweep "$DCASE" -o "$tmp/f.h5" "${MIXED[@]}" 2>"$tmp/f.err"
check "a failed point: exit 1 (got $?)" [ $? -eq 1 ]
check "a failed point: summary line ($(tail -1 "$tmp/f.err"))" \
  grep -q "^gearpi sweep: 1 of 3 points failed (the first: point 1, noise.d = 0.0004: .*no probability left in the box.*--table" "$tmp/f.err"
"$GEARPI" sweep --table "$tmp/f.h5" --no-cost > "$tmp/f.csv"
check "a failed point: status ok failed ok" \
  [ "$(column "$tmp/f.csv" status | tr '\n' ' ')" = "ok failed ok " ]
check "a failed point: its message in the last column, the others empty" \
  [ "$(tail -n +2 "$tmp/f.csv" | awk -F, '{ print ($NF ~ /^"sweep: no probability left in the box at t = [0-9.]+"$/) ? "m" : ($NF == "" ? "-" : "?") }' | tr -d '\n')" = "-m-" ]
awk -F, -v m="$(col "$tmp/f.csv" mass)" -v r="$(col "$tmp/f.csv" rms_x)" \
  'NR > 1 { print ($m == "nan" && $r == "nan") ? "nan" : ($m > 0.9 && $r > 0) ? "num" : "?" }' \
  "$tmp/f.csv" > "$tmp/f-rec.txt"
check "a failed point: its record NaN, the others computed ($(tr '\n' ' ' < "$tmp/f-rec.txt"))" \
  [ "$(tr '\n' ' ' < "$tmp/f-rec.txt")" = "num nan num " ]
# resumed: a failed point is done, not redone; the result is that of the whole run
"$GEARPI" sweep "$DCASE" -o "$tmp/g.h5" "${MIXED[@]}" --max-points 2 -q 2>"$tmp/g.err"
check "--max-points 2 over the failed point: exit 1 (got $?)" [ $? -eq 1 ]
"$GEARPI" sweep "$DCASE" -o "$tmp/g.h5" "${MIXED[@]}" 2>"$tmp/g2.err"
check "resumed with a failed point: exit 1 (got $?)" [ $? -eq 1 ]
check "resumed with a failed point: 1 point computed" grep -q "^gearpi sweep: 1 points computed" "$tmp/g2.err"
"$GEARPI" sweep --table "$tmp/g.h5" --no-cost > "$tmp/g.csv"
check "resumed with a failed point: every point computed once" \
  [ "$(column "$tmp/g.csv" evaluations | tr '\n' ' ')" = "1 1 1 " ]
check "resumed with a failed point: the table of the uninterrupted run" cmp -s "$tmp/f.csv" "$tmp/g.csv"
"$GEARPI" sweep "$DCASE" -o "$tmp/g.h5" "${MIXED[@]}" 2>"$tmp/g3.err"
check "complete sweep with a failed point again: exit 1, nothing computed, the summary" \
  [ $? -eq 1 -a -n "$(grep "^gearpi sweep: 0 points computed" "$tmp/g3.err")" -a \
    -n "$(grep "^gearpi sweep: 1 of 3 points failed" "$tmp/g3.err")" ]
fig=$("$GEARPI" plot "$tmp/f.h5" -o "$tmp/fig/failed.png" 2>"$tmp/pf.err")
check "gearpi plot of a sweep with a failed point ($(cat "$tmp/pf.err"))" [ "$fig" = "$tmp/fig/failed.png" ]
n_random=$(awk '/^#/ { next } /^$/ { blank++; next } { if (blank >= 2) set++; blank = 0 }
  set == 0 && $1 != "NaN" { n++ } END { print n + 0 }' "$tmp/fig/failed.dat")
check "figure data: the 2 computed points, not the failed one (got $n_random)" [ "$n_random" -eq 2 ]

# ---- bad specs ---------------------------------------------------------------------------
expect_error() { # message, then the arguments
  local msg=$1
  shift
  "$GEARPI" sweep "$@" 2>"$tmp/e.err" >/dev/null
  local st=$?
  if [ $st -ne 0 ] && grep -q -- "$msg" "$tmp/e.err"; then ok; else
    bad "expected an error with '$msg' from: $* (status $st: $(cat "$tmp/e.err"))"; fi
}
G=(--set grid.x=-1.8,3.2,25 --set grid.v=-1.8,1.8,18)
expect_error "no sweep parameter" "$CASE" -o "$tmp/e.h5" "${G[@]}"
expect_error "expected FIRST:LAST:STEP" "$CASE" -o "$tmp/e.h5" --set sweep.param=model.omega --set sweep.values=1:2
expect_error "the step must be nonzero" "$CASE" -o "$tmp/e.h5" --set sweep.param=model.omega --set sweep.values=1:2:-0.1
expect_error "unknown sweep key" "$CASE" -o "$tmp/e.h5" --set sweep.param=model.omega --set sweep.values=1 --set sweep.colour=red
expect_error "no values given" "$CASE" -o "$tmp/e.h5" --set sweep.param=model.omega
expect_error "model.zeta: does not apply" "$CASE" -o "$tmp/e.h5" --set sweep.param=model.zeta --set sweep.values=0.1
expect_error "expected a case key" "$CASE" -o "$tmp/e.h5" --set sweep.param=omega --set sweep.values=0.1
expect_error "missing -o" "$CASE" --set sweep.param=model.omega --set sweep.values=0.1
printf '[model]\ntype = piecewise\n[sweep]\nparam = model.omega\nvalues = 0.5:1\n' > "$tmp/bad.ini"
expect_error "bad.ini:5" "$tmp/bad.ini" -o "$tmp/e.h5"
check "no file left by the refused sweeps" [ ! -e "$tmp/e.h5" ]
"$GEARPI" sweep --help | grep -q "FIRST:LAST:STEP"
check "--help explains the values" [ $? -eq 0 ]

echo "cli_sweep: $checks checks, $fails failed"
[ $fails -eq 0 ]
