#!/usr/bin/env bash
# gearpi basin on a 2-D slice of a d-dimensional state (docs/CHAOS.md, "d-dimensional
# models"): the OU-loaded pair at Omega = 0.75 on the slice (x, v) with eta = 0 (eta stays 0,
# so the slice is the plane model's state space) against the plane basin of C3b: the same
# map and the same two attractors; C5 on (x1, v1) with the other coordinates on the
# attractor: one period-1 attractor, the periodic solution of gearpi det; --axes x2,v2; the
# same bits on 1 and 2 threads; bad --axes and --fix refused. About 3 s.
set -u
: "${GEARPI:?set GEARPI to the gearpi program}"
: "${GP_SOURCE_DIR:?set GP_SOURCE_DIR to the source tree}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch
ex=$GP_SOURCE_DIR/examples

grid=(--set basin.nx=16 --set basin.nv=12)
"$GEARPI" basin "$ex/c6.ini" -o "$work/ou" "${grid[@]}" --set model.omega=0.75 \
    --set grid.x=-1.8,3.2,50 --set grid.v=-1.8,1.8,36 --fix 0,0,0 >"$work/ou.txt" 2>"$work/e" ||
    bad "OU basin failed: $(cat "$work/e")"
"$GEARPI" basin "$ex/c3b.ini" -o "$work/plane" "${grid[@]}" >/dev/null 2>"$work/e" ||
    bad "plane basin failed: $(cat "$work/e")"
cmp -s "$work/ou/map.csv" "$work/plane/map.csv" && ok || bad "the OU slice's map differs from C3b's"
expect "$(head -1 "$work/ou/attractors.csv")" "id,period,x,v,eta,fraction" "OU attractors header"
expect "$(sed -n 2p "$work/ou/axes.csv" | cut -d, -f1)" "x" "OU axes names"
paste -d, "$work/ou/attractors.csv" "$work/plane/attractors.csv" | awk -F, 'NR > 1 {
    if ((($3 - $9)^2 + ($4 - $10)^2) > 1e-10 || $5 != 0 || $6 != $11) exit 1 }' && ok ||
    bad "OU attractors against C3b's: $(cat "$work/ou/attractors.csv" "$work/plane/attractors.csv")"

for t in 1 2; do
    "$GEARPI" basin "$ex/c5.ini" -o "$work/c5-$t" --set basin.nx=8 --set basin.nv=6 \
        --box 0.5,2.5,-0.8,1.0 --fix attractor --threads $t >"$work/c5-$t.txt" 2>"$work/e" ||
        bad "C5 basin failed: $(cat "$work/e")"
done
cmp -s "$work/c5-1/map.csv" "$work/c5-2/map.csv" && cmp -s "$work/c5-1/attractors.csv" \
    "$work/c5-2/attractors.csv" && ok || bad "C5 basin: 1 and 2 threads differ"
expect "$(head -1 "$work/c5-1/attractors.csv")" "id,period,x1,x2,v1,v2,fraction" "C5 header"
expect "$(wc -l <"$work/c5-1/attractors.csv")" 2 "C5: one attractor"
"$GEARPI" det "$ex/c5.ini" -o "$work/det" --samples 4 --end 60T 2>/dev/null || bad "det failed"
paste -d, "$work/c5-1/attractors.csv" "$work/det/periodic.csv" | awk -F, 'NR == 2 {
    d = 0; for (i = 0; i < 4; i++) d += ($(3 + i) - $(9 + i))^2; if (d > 1e-8 || $2 != 1) exit 1 }' &&
    ok || bad "C5 attractor against det's periodic solution"
"$GEARPI" basin "$ex/c5.ini" -o "$work/c5b" --set basin.nx=4 --set basin.nv=3 --axes x2,v2 \
    >/dev/null 2>"$work/e" && expect "$(sed -n 2p "$work/c5b/axes.csv" | cut -d, -f1)" x2 "--axes x2,v2" ||
    bad "--axes x2,v2: $(cat "$work/e")"
for args in "--axes x1,x9" "--axes x1,x1" "--fix 1,2" "--box 1,0,0,1"; do
    # shellcheck disable=SC2086
    "$GEARPI" basin "$ex/c5.ini" -o "$work/bad" $args >/dev/null 2>"$work/e" &&
        bad "basin $args accepted" || ok
done
"$GEARPI" basin "$ex/c3b.ini" -o "$work/bad" --axes x,v >/dev/null 2>&1 && bad "--axes on a plane case" || ok
"$GEARPI" basin --help | grep -q "d-dimensional cases" && ok || bad "--help on d > 2"
echo "cli_basin_nd: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
