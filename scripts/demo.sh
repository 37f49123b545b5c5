#!/usr/bin/env bash
# The main job a newcomer sees: C3b (docs/MODELS.md §2.2, Omega = 0.75, two coexisting periodic
# solutions) by path integration with the default scheme and by Monte Carlo with 1e6
# samples, the comparison table, and the joint and marginal figures with the two
# deterministic attractors marked.
set -euo pipefail
gearpi=${1:-build/gearpi}
out=out/demo
mkdir -p "$out"
case=examples/c3b.ini
start=$(date +%s)

echo "== gearpi demo: C3b (docs/MODELS.md §2.2), Omega = 0.75, two coexisting periodic solutions"
echo "-- deterministic attractors and their basins (50 x 36 start states)"
"$gearpi" basin "$case" --set basin.nx=50 --set basin.nv=36 -o "$out/basin"
# The path integration on 100 x 72 cells (101 x 73 nodes, the Monte Carlo histogram's bins):
# on the case file's 50 x 36 cells the spline scheme loses 0.8% of the mass by 30T and is
# visibly off (docs/ACCURACY.md); on 100 x 72 every moment and region is within 1.3 standard
# errors of the Monte Carlo, in about half a second.
echo "-- path integration, default scheme (spline), 100 x 72 cells, to 30T"
"$gearpi" pi "$case" --set pi.scheme=spline --set grid.x=-1.8,3.2,100 --set grid.v=-1.8,1.8,72 \
  --set display.nx=100 --set display.nv=72 -o "$out/c3b-pi.h5"
echo "-- Monte Carlo, 1e6 samples, to 30T"
"$gearpi" mc "$case" --set mc.samples=1000000 -o "$out/c3b-mc.h5"
echo "-- path integration against Monte Carlo at 30T"
"$gearpi" compare "$out/c3b-pi.h5" "$out/c3b-mc.h5" --time 30T

# The attractors' stroboscopic states (t = kT, and 30T is such an instant) as marks.
marks=()
while IFS=, read -r id period x v fraction; do
  [ "$id" = id ] && continue
  marks+=(--mark "$x,$v")
done < "$out/basin/attractors.csv"
echo "-- figures"
"$gearpi" plot "$out/c3b-pi.h5" "$out/c3b-mc.h5" --case "$case" --time 30T \
  --kind map,marginals "${marks[@]}" --mark-label "deterministic attractors" \
  --legend "PI (spline)" --legend "MC (1e6)" -o "$out/c3b" > "$out/figures.txt"
"$gearpi" plot "$out/basin" --case "$case" -o "$out/basin-map" >> "$out/figures.txt"

echo
echo "demo finished in $(( $(date +%s) - start )) s; figures:"
sed 's/^/  /' "$out/figures.txt"
echo "results: $out/c3b-pi.h5 (path integration), $out/c3b-mc.h5 (Monte Carlo); basins in $out/basin/"
