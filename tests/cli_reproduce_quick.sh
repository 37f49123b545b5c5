#!/usr/bin/env bash
# The reduced variant of scripts/reproduce.sh (REPRODUCE_QUICK=1: coarse grids, 20000
# MC samples): it must finish without a failed step, and every figure of the list below
# (the experiments of docs/MODELS.md §2) must exist beside its data and
# script, be a valid PNG that is not blank (decoded by tests/png_check.c: several
# colours, a least fraction of non-background pixels), and appear on index.html with
# its caption; the PI-MC table must have one row per comparison with distances in
# their ranges. The marks of two figures are checked against independent sources: the
# C3b marks are the attractors of the basin run, the C3d mark is the state that
# `gearpi det --times` gives. A path-integration scheme the program does not have
# (its `gearpi pi` says "unknown scheme") leaves its figures out and is reported.
set -u
: "${GEARPI:?}" "${GP_BUILD_DIR:?}" "${GP_SOURCE_DIR:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_reproduce_quick.XXXXXX"
tmp=$work

"${CC:-cc}" -std=c11 -O2 -Wall -Wextra -Werror -o "$tmp/png_check" "$GP_SOURCE_DIR/tests/png_check.c" -lz \
  || { echo "cannot build png_check" >&2; exit 1; }
ex="$GP_SOURCE_DIR/examples"

# which schemes does the program have? (independently of the script)
has() { # CASE SCHEME
  local err
  err=$("$GEARPI" pi "$ex/$1.ini" --set pi.scheme="$2" --set grid.x=-1,1,4 --set grid.v=-1,1,4 \
        --set time.end=T/100 --set time.dt=T/100 --set time.output=T/100 -q -o "$tmp/probe.h5" 2>&1 >/dev/null)
  ! { [ $? -ne 0 ] && printf '%s' "$err" | grep -q "unknown scheme"; }
}
schemes() { # CASE SOURCE-SCHEME
  local s list=""
  for s in "$2" spline; do
    if has "$1" "$s"; then list="$list $s"; else echo "note: $1: scheme $s not available, its figures not expected"; fi
  done
  echo "$list" > "$tmp/schemes-$1"
}
schemes c2 closure; schemes c3a closed-form; schemes c3b closed-form; schemes c4 degenerate
S2=$(cat "$tmp/schemes-c2"); S3a=$(cat "$tmp/schemes-c3a"); S3b=$(cat "$tmp/schemes-c3b"); S4=$(cat "$tmp/schemes-c4")

start=$(date +%s)
REPRODUCE_QUICK=1 REPRODUCE_OUT="$tmp/out" bash "$GP_SOURCE_DIR/scripts/reproduce.sh" "$GEARPI" \
  > "$tmp/stdout" 2> "$tmp/stderr"
rc=$?
elapsed=$(( $(date +%s) - start ))
out="$tmp/out"
if [ $rc -eq 0 ]; then ok; else bad "reproduce.sh exit $rc: $(cat "$tmp/stderr")"; fi
[ -s "$out/failed.txt" ] && bad "failed steps: $(tr '\n' ';' < "$out/failed.txt")" || ok
echo "reproduce quick: ${elapsed} s"

# the expected figures: MAPS (densities: many colours) and LINES (curves, basin)
maps=(); lines=()
lines+=(c2-det-history c2-det-phase)
for s in $S2; do
  for t in 0 5T 15T 25T 25.25T 25.5T 25.75T 26T; do maps+=("c2-$s-$t"); done
  maps+=("c2-$s-noise-r0.03" "c2-$s-noise-r0.06" "c2-$s-noise-r0.09"); lines+=("c2-$s-noise-marginals")
done
lines+=(c3c-basin c3c-history c3c-phase)
for s in $S3a; do
  maps+=("c3a-$s-40T-map" "c3a-$s-40T-surface")
  for t in 39.25T 39.5T 39.75T 40T; do maps+=("c3d-$s-$t"); done
done
lines+=(c3a-40T-marginals c3a-40T-marginals-log)
for s in $S3b; do maps+=("c3b-$s-30T-map" "c3b-$s-30T-surface"); done
lines+=(c3b-30T-marginals c3b-30T-marginals-log)
lines+=(c4-det-history c4-det-phase c4-det-poincare c4-30T-marginals c4-30T-marginals-log)
lines+=(c3-sweep c3-bifurcation c4-bifurcation c4-lyapunov)
for rpm in 8500 9400 10500; do maps+=("spur-$rpm-map"); lines+=("spur-$rpm-marginals"); done
# C5, C6 (docs/MODELS.md §8.1, §8.2) at 10T in the quick variant
for ax in x1-v1 x2-v2 x1-x2; do maps+=("c5-10T-$ax-map"); done
lines+=(c5-10T-marginals c5-10T-marginals-log c5-10T-coupling c5-det-history c5-speed-sweep)
for ax in x-v v-eta; do maps+=("c6-10T-$ax-map"); done
maps+=(c6-c3a-10T-map)
lines+=(c6-10T-marginals c6-10T-marginals-log c6-c3a-10T-marginals)
for s in $S4; do
  maps+=("c4-$s-30T-map" "c4-$s-D0.0025" "c4-$s-D0.0075")
  for t in 39.25T 39.5T 39.75T 40T; do maps+=("c4-$s-$t" "c4-s08-$s-$t"); done
done

check_figure() { # NAME MIN_COLOURS MIN_INK
  local f="$out/$1.png"
  if [ ! -s "$f" ]; then bad "$1.png missing"; return; fi
  "$tmp/png_check" "$f" --min-colours "$2" --min-ink "$3" > /dev/null && ok || bad "$1.png invalid or blank"
  [ -s "$out/$1.dat" ] && [ -s "$out/$1.gp" ] && ok || bad "$1: data or script missing"
  # the data hold numbers, not only placeholders
  [ "$(grep -cE '^ *-?[0-9]' "$out/$1.dat")" -ge 10 ] && ok || bad "$1.dat: fewer than 10 data rows"
  grep -qF "<img src=\"$1.png\"" "$out/index.html" && ok || bad "$1.png not on index.html"
}
for f in "${maps[@]}"; do check_figure "$f" 50 0.03; done
for f in "${lines[@]}"; do check_figure "$f" 5 0.01; done
n_expected=$(( ${#maps[@]} + ${#lines[@]} ))
n_listed=$(grep -vc '^S	' "$out/figures.txt")
[ "$n_listed" -eq "$n_expected" ] && ok || bad "$n_listed figures listed, $n_expected expected"
# every listed figure has a caption naming its experiment
awk -F'\t' '$1 != "S" && $2 !~ /^(C[2-6][abcd]?[:,]|C6 beside C3a:|Spur pair at [0-9]+ rpm:)/ { bad = 1; print } END { exit bad }' "$out/figures.txt" \
  && ok || bad "figures without an experiment in the caption"

# the PI-MC table: one row per PI scheme for C3a, C3b and C4
n_rows=0
for s in $S3a; do n_rows=$((n_rows + 1)); done
for s in $S3b; do n_rows=$((n_rows + 1)); done
for s in $S4; do n_rows=$((n_rows + 1)); done
[ "$(wc -l < "$out/distances.csv")" -eq "$n_rows" ] && ok || bad "distance rows: $(wc -l < "$out/distances.csv"), expected $n_rows"
# (up to rounding: 1e-12)
awk -F, '{ e = 1e-12; if (!($3 >= 0 && $3 <= 2 + e && $5 >= 0 && $5 <= 1 + e && $8 >= 0 && $8 <= 1 + e && $9 >= 0 && $9 <= 1 + e)) bad = 1 }
         END { exit bad }' "$out/distances.csv" && ok || bad "distances out of range: $(cat "$out/distances.csv")"
[ "$(grep -c '<tr><td>' "$out/index.html")" -eq "$n_rows" ] && ok || bad "distance table rows on index.html"

# C3b: the marks are the attractors of the basin run (their states at t = kT; 30T is one)
for s in $S3b; do
  awk -F, 'NR > 1 { print $3, $4 }' "$out/data/c3c-basin/attractors.csv" | sort -g > "$tmp/attr"
  awk 'BEGIN { set = 0 } /^#/ { next } /^$/ { blank++; next } { if (blank >= 2) set++; blank = 0 }
       set == 2 { print $1, $2 }' "$out/c3b-$s-30T-map.dat" | sort -g > "$tmp/marks"
  # the marks are written with 12 digits
  paste -d' ' "$tmp/attr" "$tmp/marks" | awk '{ n++; if (NF != 4 || ($1 - $3) ^ 2 + ($2 - $4) ^ 2 > 1e-20) bad = 1 }
    END { exit !(n >= 2 && !bad) }' && [ "$(wc -l < "$tmp/attr")" -eq "$(wc -l < "$tmp/marks")" ] && ok \
    || bad "C3b marks are not the attractors: $(tr '\n' ';' < "$tmp/marks") vs $(tr '\n' ';' < "$tmp/attr")"
done
# C3d: the mark at 40T is the deterministic state of C3a from its initial mean
for s in $S3a; do
  state=$("$GEARPI" det "$ex/c3a.ini" --times 40T | awk -F, 'NR == 2 { print $2, $3 }')
  awk -v s="$state" 'BEGIN { set = 0; split(s, d, " ") } /^#/ { next } /^$/ { blank++; next }
       { if (blank >= 2) set++; blank = 0 }
       set == 1 { n++; e = ($1 - d[1]) ^ 2 + ($2 - d[2]) ^ 2 }
       END { exit !(n == 1 && e < 1e-16) }' "$out/c3d-$s-40T.dat" && ok || bad "C3d mark is not the det state $state"
done

# Speed is measured by benchmarks, not asserted here: the processor time is only reported.
times > "$tmp/times"
cpu=$(awk 'NR == 2 { n = split($0, a, /[ms ]+/); printf "%.0f", a[1] * 60 + a[2] + a[3] * 60 + a[4] }' "$tmp/times")
echo "reproduce quick: ${cpu} s of processor time"

echo "cli_reproduce_quick: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
