#!/usr/bin/env bash
# gearpi sweep of a d-dimensional case (docs/SWEEP.md, "d-dimensional cases"): a small C5
# (examples/c5.ini on a coarse grid, dt = T/16, to 2T) over model.omega1 = 1.4, 1.6 with
# omega2 following at the case's ratio 1/2. The records with 1 and 2 threads are the same
# bytes; each point equals a single `gearpi pi` run of the case at that value
# (model.omega1 and model.omega2 = omega1 / 2 set by hand, outputs at the 16 steps of the
# period after 2T): the period averages of the mass, the means, RMS and random parts of
# x1, x2, v1, v2 recomputed in awk from that run's moments are the record's bit for bit;
# the region probabilities add to 1; the deterministic branches (one per direction): at
# each value the branch's state is `gearpi det`'s periodic solution there (Newton,
# periodic.csv) to 1e-8, up equals down (one solution) to 1e-8, the same bytes on 1 and 2
# threads; the figure and the table in physical units (examples/c5-physical.ini over
# physical.speed: x in um as 15 um times x, mesh 2's force unit mean(k2) b = 7200 N);
# method = steady on the coarse grid is refused by the mass guard (the period gains mass),
# with its note, and stepped. About 8 s.
set -u
: "${GEARPI:?}" "${GP_SOURCE_DIR:?}" "${GP_BUILD_DIR:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_sweep_nd.XXXXXX"
tmp=$work
export OMP_WAIT_POLICY=passive
c5="$GP_SOURCE_DIR/examples/c5.ini"
small=(--set pi.extrapolate=none --set grid.x1=-1,2.8,22 --set grid.x2=-1.2,3.5,26 --set grid.v1=-0.9,1.2,13
       --set grid.v2=-1.5,1.5,17 --set time.dt=T/16 --set time.end=2T --set time.output=2T)
sweep=(--set sweep.param=model.omega1 --set sweep.values=1.4,1.6 --set sweep.method=stepping)

"$GEARPI" sweep "$c5" "${small[@]}" "${sweep[@]}" -o "$tmp/s1.h5" -q --threads 1 ||
  bad "sweep, 1 thread"
"$GEARPI" sweep "$c5" "${small[@]}" "${sweep[@]}" -o "$tmp/s2.h5" -q --threads 2 ||
  bad "sweep, 2 threads"
"$GEARPI" sweep --table "$tmp/s1.h5" --no-cost > "$tmp/t1.csv" || bad "table 1"
"$GEARPI" sweep --table "$tmp/s2.h5" --no-cost > "$tmp/t2.csv" || bad "table 2"
cmp -s "$tmp/t1.csv" "$tmp/t2.csv" && ok || bad "1 and 2 threads differ"
expect "$(head -1 "$tmp/t1.csv" | cut -d, -f1-9,31-)" \
  "index,model.omega1,done,status,evaluations,mass,mean_x1,rms_x1,sd_x1,stepped,periods,phases,mass_ratio,message" \
  "table header"
[ "$(wc -l < "$tmp/t1.csv")" -eq 3 ] && ok || bad "two rows"

# column of a name in the sweep table
col() { head -1 "$tmp/t1.csv" | tr , '\n' | grep -nx "$1" | cut -d: -f1; }
outs=$(awk 'BEGIN { for (k = 1; k <= 16; k++) printf "%s%.17gT", (k > 1 ? "," : ""), 2 + k / 16 }')
for i in 0 1; do
  v=$(awk -F, -v i=$i 'NR == i + 2 { print $2 }' "$tmp/t1.csv")
  w2=$(awk -v v="$v" 'BEGIN { printf "%.17g", v * 0.5 }')
  "$GEARPI" pi "$c5" "${small[@]}" --set model.omega1="$v" --set model.omega2="$w2" \
    --set time.end=3T --set time.output="$outs" -o "$tmp/p$i.h5" -q 2>/dev/null ||
    bad "single run $i"
  "$GEARPI" export "$tmp/p$i.h5" --what moments > "$tmp/m$i.csv" || bad "export $i"
  # moments columns: 2 mass, 3..6 mean x1 x2 v1 v2, 7..10 their variances
  awk -F, 'NR > 1 { M++; mass += $2; for (j = 3; j <= 10; j++) c[M, j] = $j }
    END { printf "%.17g", mass / M
          for (a = 3; a <= 6; a++) {
            m = 0; for (k = 1; k <= M; k++) m += c[k, a]; m /= M
            r = 0; s = 0
            for (k = 1; k <= M; k++) { d = c[k, a] - m; r += c[k, a + 4] + d * d; s += c[k, a + 4] }
            printf ",%.17g,%.17g,%.17g", m, sqrt(r / M), sqrt(s / M) } printf "\n" }' \
    "$tmp/m$i.csv" > "$tmp/want$i"
  got=$(awk -F, -v i=$i -v c0="$(col mass)" -v a="$(col mean_x1)" -v b="$(col mean_x2)" \
    -v e="$(col mean_v1)" -v f="$(col mean_v2)" 'NR == i + 2 {
      printf "%s", $c0
      n = split(a " " b " " e " " f, k, " ")
      for (j = 1; j <= n; j++) printf ",%s,%s,%s", $(k[j]), $(k[j] + 1), $(k[j] + 2)
      printf "\n" }' "$tmp/t1.csv")
  expect "$got" "$(cat "$tmp/want$i")" "point $i against the single run"
  awk -F, -v i=$i -v a="$(col p_back1)" -v b="$(col p_back2)" 'NR == i + 2 {
      s1 = $a + $(a + 1) + $(a + 2); s2 = $b + $(b + 1) + $(b + 2)
      exit !(s1 > 1 - 1e-12 && s1 < 1 + 1e-12 && s2 > 1 - 1e-12 && s2 < 1 + 1e-12) }' \
    "$tmp/t1.csv" && ok || bad "point $i: region probabilities do not add to 1"
done
# the deterministic branches: 2 values x 2 directions, named columns, 1 and 2 threads alike
"$GEARPI" sweep --branches "$tmp/s1.h5" > "$tmp/b1.csv" || bad "branches 1"
"$GEARPI" sweep --branches "$tmp/s2.h5" > "$tmp/b2.csv" || bad "branches 2"
cmp -s "$tmp/b1.csv" "$tmp/b2.csv" && ok || bad "branches: 1 and 2 threads differ"
expect "$(head -1 "$tmp/b1.csv" | cut -d, -f1-10,21-)" \
  "direction,row,model.omega1,branch,status,period,x1,x2,v1,v2,merged,lambda1,multiplier" \
  "branches header"
[ "$(wc -l < "$tmp/b1.csv")" -eq 5 ] && ok || bad "branches: 4 rows"
for v in 1.4 1.6; do
  w2=$(awk -v v="$v" 'BEGIN { printf "%.17g", v * 0.5 }')
  "$GEARPI" det "$c5" --set model.omega1="$v" --set model.omega2="$w2" -o "$tmp/det$v" \
    2> /dev/null || bad "det at $v"
  want=$(sed -n 2p "$tmp/det$v/periodic.csv" | cut -d, -f1-5)
  for dir in up down; do
    got=$(awk -F, -v dir=$dir -v v=$v '$1 == dir && ($3 - v) ^ 2 < 1e-20 { print $6 "," $7 "," $8 "," $9 "," $10 }' "$tmp/b1.csv")
    awk -v a="$got" -v b="$want" 'BEGIN { n = split(a, x, ","); split(b, y, ",")
        if (n != 5 || x[1] != y[1]) exit 1
        for (i = 2; i <= 5; i++) { d = x[i] - y[i]; if (d * d > 1e-16) exit 1 } }' &&
      ok || bad "branch $dir at $v: $got, gearpi det: $want"
  done
  # status 1 (periodic), stable (the largest multiplier inside the unit circle)
  awk -F, -v v=$v '($3 - v) ^ 2 < 1e-20 && !($5 == 1 && $NF > 0 && $NF < 1) { bad = 1 } END { exit bad }' \
    "$tmp/b1.csv" && ok || bad "branch status at $v"
done

# the figure (gnuplot data of both meshes)
"$GEARPI" plot "$tmp/s1.h5" -o "$tmp/fig.png" --no-run > /dev/null 2>&1 &&
  grep -q 'mesh 2' "$tmp/fig.gp" && grep -q 'periodic, down' "$tmp/fig.gp" &&
  [ "$(grep -c '^ *[0-9]' "$tmp/fig.dat")" -eq 6 ] && ok ||
  bad "sweep figure (2 random points and 2 + 2 branch points)"

# method = steady on this coarse grid: the stepped period gains mass, so no steady state
"$GEARPI" sweep "$c5" "${small[@]}" --set sweep.param=model.omega1 --set sweep.values=1.6 \
  -o "$tmp/st.h5" --threads 1 2> "$tmp/st.err" || bad "steady sweep"
grep -q "steady state not used: the last stepped period kept 1\.[0-9]* of the mass" "$tmp/st.err" &&
  ok || bad "mass guard message: $(cat "$tmp/st.err")"
"$GEARPI" sweep --table "$tmp/st.h5" --no-cost | awk -F, -v s="$(col stepped)" 'NR == 2 { exit !($s == 1) }' &&
  ok || bad "steady refused: stepped = 1"

# gear data over the input speed: omega1 and omega2 follow from the teeth
cp="$GP_SOURCE_DIR/examples/c5-physical.ini"
"$GEARPI" sweep "$cp" "${small[@]}" --set sweep.param=physical.speed \
  --set sweep.values=9000,10064 --set sweep.method=stepping -o "$tmp/sp.h5" -q --threads 2 ||
  bad "physical sweep"
"$GEARPI" sweep --table "$tmp/sp.h5" --no-cost > "$tmp/a.csv" || bad "table a"
"$GEARPI" sweep --table "$tmp/sp.h5" --no-cost --units physical > "$tmp/b.csv" || bad "table b"
# dimensionless columns: 7 mean_x1, 24 mean_load2; physical: two more (Hz, rpm) before
o=$(head -1 "$tmp/a.csv" | tr , '\n' | wc -l)
paste -d, "$tmp/a.csv" "$tmp/b.csv" | awk -F, -v o="$o" '
  NR == 1 { if ($(o + 3) != "mesh_frequency_Hz" || $(o + 9) != "mean_x1_um" ||
                $(o + 26) != "mean_load2_N") bad = 1; next }
  { d = $7 * 15 - $(o + 9); if (d < 0) d = -d; if (!(d <= 1e-12 * $7 * 15)) bad = 2
    d = $24 * 7200 - $(o + 26); if (d < 0) d = -d; if (!(d <= 1e-9 * $24 * 7200)) bad = 3
    hz = $(o + 3); if (NR == 2 && !(hz > 2999.999 && hz < 3000.001)) bad = 4 }
  END { exit bad }' && ok || bad "physical sweep table ($?)"

echo "cli_sweep_nd: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
