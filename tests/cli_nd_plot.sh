#!/usr/bin/env bash
# gearpi plot of d-dimensional results: the marginals of every coordinate (kind
# marginals-all, one panel each) and a 2-D result beside a d-dimensional one, on C6
# (examples/c6.ini, d = 3) and C3a (examples/c3a.ini, the same pair under white noise) on
# coarse grids to 2T. The data drawn are checked against `gearpi export` (the marginal of
# every coordinate, value for value), the panels and legends of the script, and the refusals
# (a 2-D result beside a pair it lacks). Scripts only (--no-run: no gnuplot needed). About 1 s
# of CPU.
set -u
: "${GEARPI:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "${TMPDIR:-/tmp}/cli_nd_plot.XXXXXX"
tmp=$work
ex="$(dirname "$0")/../examples"
G=(--set grid.x=-1.8,3.2,25 --set grid.v=-1.8,1.8,20 --set grid.eta=-0.27,0.27,8
   --set time.dt=T/24 --set time.end=2T --set time.output=1T,2T)
"$GEARPI" pi "$ex/c6.ini" "${G[@]}" -q -o "$tmp/c6.h5" 2>/dev/null || bad "C6 pi failed"
"$GEARPI" mc "$ex/c6.ini" "${G[@]}" --set mc.samples=1000 --set mc.dt=T/24 -q -o "$tmp/c6-mc.h5" ||
  bad "C6 mc failed"
"$GEARPI" pi "$ex/c3a.ini" --set pi.scheme=split --set grid.x=-1.8,3.2,25 --set grid.v=-1.8,1.8,20 \
  --set time.dt=T/24 --set time.end=2T --set time.output=1T,2T -q -o "$tmp/c3a.h5" 2>/dev/null ||
  bad "C3a pi failed"

# marginals-all: one data set per coordinate and input, the values of gearpi export
out=$("$GEARPI" plot "$tmp/c6.h5" "$tmp/c6-mc.h5" -k marginals-all --time 2T -o "$tmp/all" --no-run) ||
  bad "marginals-all failed"
expect "$out" "$tmp/all.gp" "marginals-all script"
expect "$(grep -c '^# data set' "$tmp/all.dat")" "6" "3 coordinates x 2 inputs"
grep -q "set multiplot layout 1,3" "$tmp/all.gp" && ok || bad "three panels in a row"
for c in x v eta; do
  grep -q "p}({/:Italic $c})" "$tmp/all.gp" && ok || bad "panel $c labelled"
done
# data set k: coordinate k / 2 of input k % 2 (PI, MC); compare with export (the figure's
# data have 10 significant digits: points within 1e-9 of the spacing 0.2 ... 0.02, values
# within 1e-9 relative)
set_of() { # FILE INDEX: the rows of gnuplot data set INDEX
  awk -v k="$2" 'BEGIN { s = 0 } /^#/ { next } /^$/ { b++; next } { if (b >= 2) s++; b = 0 }
                 s == k { print $1, $2 }' "$1"
}
same() { # GOT WANTED WHAT: the same rows of (point, value) to 10 digits
  paste -d' ' <(echo "$1") <(echo "$2") | awk -v want_rows="$(echo "$2" | wc -l)" '
    { n++; if (NF != 4 || ($1 - $3) ^ 2 > 1e-24 || ($2 - $4) ^ 2 > 1e-18 * $4 ^ 2) bad = 1 }
    END { exit bad || n != want_rows || n < 5 }' && ok || bad "$3: $(echo "$1" | head -3) vs $(echo "$2" | head -3)"
}
k=0
for c in x v eta; do
  for r in c6 c6-mc; do
    want=$("$GEARPI" export "$tmp/$r.h5" --what marginal --axes $c --time 2T | tail -n +2 | tr , ' ')
    same "$(set_of "$tmp/all.dat" $k)" "$want" "marginals-all data set $k is p($c) of $r"
    k=$((k + 1))
  done
done
# log scale; legends in every panel (3 panels x 2 inputs)
"$GEARPI" plot "$tmp/c6.h5" "$tmp/c6-mc.h5" -k marginals-all --log --time 1T -o "$tmp/log" --no-run \
  --legend "path integration" --legend "Monte Carlo" > /dev/null || bad "marginals-all --log failed"
expect "$(grep -c 'set logscale y' "$tmp/log.gp")" "3" "log axis in every panel"
expect "$(grep -o "title 'Monte Carlo'" "$tmp/log.gp" | wc -l)" "3" "legend in every panel"
grep -q "histeps" "$tmp/log.gp" && ok || bad "MC as histogram steps"

# -o BASE.svg: the extension sets the format and is taken off the base
out=$("$GEARPI" plot "$tmp/c6.h5" -k marginals-all -o "$tmp/ext.svg" --no-run) || bad "-o BASE.svg failed"
expect "$out" "$tmp/ext.gp" "-o BASE.svg: the script BASE.gp"
grep -q "set terminal svg" "$tmp/ext.gp" && grep -q "ext.svg" "$tmp/ext.gp" && ok || bad "svg terminal"

# a 2-D result beside: map x,v (PI beside PI), marginals of x and v, and marginals-all (it
# has no eta: 5 data sets)
out=$("$GEARPI" plot "$tmp/c6.h5" "$tmp/c3a.h5" -k map --axes x,v --time 2T -o "$tmp/cc" --no-run \
  --legend "C6" --legend "C3a") || bad "C6 beside C3a map failed"
expect "$out" "$tmp/cc.gp" "map script"
grep -q "'C3a'" "$tmp/cc.gp" && ok || bad "C3a panel titled"
"$GEARPI" plot "$tmp/c6.h5" "$tmp/c6-mc.h5" "$tmp/c3a.h5" -k marginals --axes x,v --time 2T \
  -o "$tmp/ccm" --no-run > /dev/null || bad "C6 beside C3a marginals failed"
# the C3a sets (index 4, 5) are its own marginals of x and v
for w in x:4 v:5; do
  want=$("$GEARPI" export "$tmp/c3a.h5" --what marginal-${w%%:*} --time 2T | tail -n +2 | tr , ' ')
  same "$(set_of "$tmp/ccm.dat" ${w##*:})" "$want" "C3a's marginal of ${w%%:*} beside C6's"
done
"$GEARPI" plot "$tmp/c6.h5" "$tmp/c3a.h5" -k marginals-all --time 1T -o "$tmp/cca" --no-run \
  > /dev/null || bad "marginals-all with a 2-D result failed"
expect "$(grep -c '^# data set' "$tmp/cca.dat")" "5" "the 2-D result in the panels x and v only"
# refusals: the pair v,eta is not in C3a; no d-dimensional input; an unknown kind
"$GEARPI" plot "$tmp/c6.h5" "$tmp/c3a.h5" -k map --axes v,eta --time 2T -o "$tmp/no" --no-run \
  2>/dev/null && bad "v,eta beside a 2-D result accepted" || ok
"$GEARPI" plot "$tmp/c6.h5" "$tmp/c6-mc.h5" -k phase -o "$tmp/no" --no-run 2>/dev/null &&
  bad "kind phase accepted" || ok
[ -e "$tmp/no.gp" ] && bad "a refused figure left a script" || ok

echo "cli_nd_plot: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
