#!/usr/bin/env bash
# gearpi pi, mc, export, compare and --dry-run on the d-dimensional linear model of
# docs/MODELS.md §8.3 (examples/c7.ini, d = 4) on a 16^4 grid over t <= 1.92 (24 steps):
# the moments and marginal tables (§8.5), the comparison of PI and MC, the estimate, the
# same bits on 1 and 2 threads, a run stopped by SIGINT and resumed, bit for bit, the case
# errors of the linear model, and the plane commands' refusal. About 5 s of CPU.
set -u
: "${GEARPI:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "${TMPDIR:-/tmp}/cli_nd.XXXXXX"
tmp=$work
CASE="$(dirname "$0")/../examples/c7.ini"
G=(--set grid.x1=-0.8,1.4,15 --set grid.x2=-1.05,1.65,15 --set grid.v1=-1.1,1.1,15
   --set grid.v2=-1.05,1.05,15 --set time.end=1.92 --set time.output=0,0.96,1.92)
M=(--set mc.samples=4000 --set mc.dt=0.08)

"$GEARPI" pi "$CASE" "${G[@]}" -o "$tmp/pi1.h5" -q --threads 1 || bad "pi failed"
"$GEARPI" pi "$CASE" "${G[@]}" -o "$tmp/pi2.h5" -q --threads 2 || bad "pi on 2 threads failed"
"$GEARPI" mc "$CASE" "${G[@]}" "${M[@]}" -o "$tmp/mc1.h5" -q --threads 1 || bad "mc failed"
"$GEARPI" mc "$CASE" "${G[@]}" "${M[@]}" -o "$tmp/mc2.h5" -q --threads 2 || bad "mc 2 failed"

# moments: t, mass, 4 means, 4 variances, 6 covariances; 3 output times
out=$("$GEARPI" export "$tmp/pi1.h5" --what moments) || bad "export moments failed"
expect "$(echo "$out" | head -1)" \
  "t,mass,mean_x1,mean_x2,mean_v1,mean_v2,var_x1,var_x2,var_v1,var_v2,cov_x1_x2,cov_x1_v1,cov_x1_v2,cov_x2_v1,cov_x2_v2,cov_v1_v2" \
  "moments header"
expect "$(echo "$out" | wc -l)" "4" "moments rows"
# the start: the case's independent Gaussians (mean 0.5, 0, 0, 0.1; var 0.02 .. 0.016)
echo "$out" | awk -F, 'NR == 2 { if (($3 - 0.5)^2 > 1e-12 || ($6 - 0.1)^2 > 1e-12 ||
  ($7 - 0.02)^2 > 1e-10 || ($10 - 0.016)^2 > 1e-10 || $11^2 > 1e-12) exit 1 }' && ok ||
  bad "moments at the start"
out=$("$GEARPI" export "$tmp/mc1.h5" --what moments --se) || bad "export mc moments --se"
expect "$(echo "$out" | head -1 | tr , '\n' | wc -l)" "31" "moments --se columns"
expect "$(echo "$out" | head -1 | cut -d, -f17-18)" "mass_se,mean_x1_se" "se columns"

# marginals: --axes x1 (16 rows), --axes x1,v2 (256 rows, x1 fastest) and v2,x1 the same
out=$("$GEARPI" export "$tmp/pi1.h5" --what marginal --axes x1 --time 1.92) || bad "marginal x1"
expect "$(echo "$out" | head -1)" "x1,p" "marginal header"
expect "$(echo "$out" | wc -l)" "17" "marginal rows"
# it integrates to the mass (spacing 2.2/15)
m=$("$GEARPI" export "$tmp/pi1.h5" --what moments | awk -F, 'NR == 4 { print $2 }')
echo "$out" | awk -F, -v m="$m" 'NR > 1 { s += $2 * 2.2 / 15 } END { exit (s - m)^2 > 1e-20 }' &&
  ok || bad "x1 marginal integrates to the mass"
a=$("$GEARPI" export "$tmp/pi1.h5" --what marginal --axes x1,v2 --time 1.92) || bad "marginal x1,v2"
expect "$(echo "$a" | head -1)" "x1,v2,p" "pair header"
expect "$(echo "$a" | wc -l)" "257" "pair rows"
b=$("$GEARPI" export "$tmp/pi1.h5" --what marginal --axes v2,x1 --time 1.92 | tail -n +2 |
    awk -F, '{ print $2 "," $1 "," $3 }' | sort)
expect "$(echo "$a" | tail -n +2 | sort | md5sum)" "$(echo "$b" | md5sum)" "the pair either way"
out=$("$GEARPI" export "$tmp/mc1.h5" --what marginal --axes v1 --time 0.96 --se) || bad "mc marginal"
expect "$(echo "$out" | head -1)" "v1,p,p_se" "mc marginal --se header"
"$GEARPI" export "$tmp/pi1.h5" --what marginal --axes x3 --time 0.96 2>/dev/null && bad "x3 accepted" || ok
"$GEARPI" export "$tmp/pi1.h5" --what marginal --axes x1 2>/dev/null && bad "no --time accepted" || ok
"$GEARPI" export "$tmp/pi1.h5" --what joint 2>/dev/null && bad "joint accepted" || ok

# [pi] density = marginals: the same moments and marginals, no full density
"$GEARPI" pi "$CASE" "${G[@]}" --set pi.density=marginals -o "$tmp/pim.h5" -q || bad "marginals only"
expect "$("$GEARPI" export "$tmp/pim.h5" --what moments | md5sum)" \
       "$("$GEARPI" export "$tmp/pi1.h5" --what moments | md5sum)" "moments without the density"
awk_true "$(stat -c %s "$tmp/pim.h5") < $(stat -c %s "$tmp/pi1.h5") / 2" && ok ||
  bad "a result without the density is smaller"

# threads: the same bits
for w in moments; do
  expect "$("$GEARPI" export "$tmp/pi1.h5" --what $w | md5sum)" \
         "$("$GEARPI" export "$tmp/pi2.h5" --what $w | md5sum)" "pi on 1 and 2 threads"
  expect "$("$GEARPI" export "$tmp/mc1.h5" --what $w --se | md5sum)" \
         "$("$GEARPI" export "$tmp/mc2.h5" --what $w --se | md5sum)" "mc on 1 and 2 threads"
done
expect "$("$GEARPI" export "$tmp/pi1.h5" --what marginal --axes x2,v1 --time 1.92 | md5sum)" \
       "$("$GEARPI" export "$tmp/pi2.h5" --what marginal --axes x2,v1 --time 1.92 | md5sum)" \
       "pi pair marginal on 1 and 2 threads"

# compare: every marginal, the noise floor of MC, PI against itself 0
out=$("$GEARPI" compare "$tmp/pi1.h5" "$tmp/mc1.h5" --time 1.92) || bad "compare failed"
expect "$(echo "$out" | grep -c '^x1,v2 ')" "1" "compare lists the pair x1,v2"
echo "$out" | awk '$1 == "v1" { if (!($3 > 0 && $2 > 0)) exit 1; f = 1 } END { exit !f }' && ok ||
  bad "compare: L1 and the noise floor of v1"
out=$("$GEARPI" compare "$tmp/pi1.h5" "$tmp/pi2.h5" --csv) || bad "compare --csv failed"
expect "$(echo "$out" | wc -l)" "31" "csv rows: 3 times x 10 marginals + header"
echo "$out" | awk -F, 'NR > 1 && $3 != 0 { exit 1 }' && ok || bad "PI against its own bits"

# plot: the scripts of a pair map (PI beside MC) and of the marginals, axes named
out=$("$GEARPI" plot "$tmp/pi1.h5" "$tmp/mc1.h5" --axes x2,v1 --time 1.92 -o "$tmp/fig" --no-run) ||
  bad "plot failed"
expect "$out" "$tmp/fig-map.gp
$tmp/fig-marginals.gp" "plot scripts"
grep -q "set xlabel '{/:Italic x2}'" "$tmp/fig-map.gp" && ok || bad "map axis names"
grep -q "p}({/:Italic v1})" "$tmp/fig-marginals.gp" && ok || bad "marginal axis names"
"$GEARPI" plot "$tmp/pi1.h5" --axes x2,x2 --no-run -o "$tmp/f2" 2>/dev/null && bad "x2,x2 accepted" || ok

# dry run: nodes, passes, a measured cost
out=$("$GEARPI" pi "$CASE" "${G[@]}" --dry-run 2>&1) || bad "dry run failed"
echo "$out" | grep -q "65536 nodes; 24 steps of h = 0.08; 11 passes per step" && ok ||
  bad "dry run: $out"
echo "$out" | grep -q "density 512 KiB" && ok || bad "dry run memory: $out"
echo "$out" | grep -q "ns per node and pass here" && ok || bad "dry run cost: $out"

# stopped by SIGINT once the first checkpoint exists, then resumed: the same bits
L=(--set time.end=9.6 --set time.output=4.8,9.6)
"$GEARPI" pi "$CASE" "${G[@]}" "${L[@]}" -o "$tmp/full.h5" -q || bad "long pi failed"
rc=$(gp_interrupt "$tmp/pi.ckpt" INT "$GEARPI" pi "$CASE" "${G[@]}" "${L[@]}" -o "$tmp/cut.h5" \
     -q --checkpoint "$tmp/pi.ckpt" --checkpoint-every 16 2>/dev/null)
if [ "$rc" = 130 ]; then
  "$GEARPI" pi "$CASE" "${G[@]}" "${L[@]}" -o "$tmp/cut.h5" -q --resume "$tmp/pi.ckpt" ||
    bad "resume failed"
  expect "$("$GEARPI" export "$tmp/cut.h5" --what marginal --axes x1,v1 --time 9.6 | md5sum)" \
         "$("$GEARPI" export "$tmp/full.h5" --what marginal --axes x1,v1 --time 9.6 | md5sum)" \
         "resumed run's bits"
  [ ! -e "$tmp/pi.ckpt" ] && ok || bad "checkpoint not removed after the result"
else
  echo "note: the run ended (status $rc) before the interrupt; resume not checked"
fi
# a checkpoint of another case is refused
"$GEARPI" pi "$CASE" "${G[@]}" "${L[@]}" -o "$tmp/x.h5" -q --checkpoint "$tmp/o.ckpt" \
  --checkpoint-every 16 --set time.end=4.8 --set time.output=4.8 2>/dev/null
rc=$(gp_interrupt "$tmp/o.ckpt" INT "$GEARPI" pi "$CASE" "${G[@]}" "${L[@]}" -o "$tmp/o.h5" -q \
     --checkpoint "$tmp/o.ckpt" --checkpoint-every 16 2>/dev/null)
if [ -e "$tmp/o.ckpt" ]; then
  "$GEARPI" pi "$CASE" "${G[@]}" -o "$tmp/o.h5" -q --resume "$tmp/o.ckpt" 2>"$tmp/err" &&
    bad "foreign checkpoint accepted" || ok
  grep -q "belongs to another case" "$tmp/err" && ok || bad "message: $(cat "$tmp/err")"
fi

# case errors of the linear model and the plane commands
e=$("$GEARPI" pi "$CASE" --set noise.D=0.004,0.001,0.002,0.002 -o "$tmp/e.h5" 2>&1) &&
  bad "asymmetric D accepted" || ok
echo "$e" | grep -q "D must be symmetric" && ok || bad "message: $e"
e=$("$GEARPI" pi "$CASE" --set model.K=1,2 -o "$tmp/e.h5" 2>&1) && bad "short K accepted" || ok
echo "$e" | grep -q "model.K: expected 4 numbers" && ok || bad "message: $e"
e=$("$GEARPI" pi "$CASE" --set grid.x3=0,1,10 -o "$tmp/e.h5" 2>&1) && bad "x3 accepted" || ok
echo "$e" | grep -q "grid.x3: is not used by this case" && ok || bad "message: $e"
e=$("$GEARPI" pi "$CASE" --set pi.scheme=spline -o "$tmp/e.h5" 2>&1) && bad "spline accepted" || ok
# the deterministic response runs in d dimensions (docs/CHAOS.md §8); the noisy exponents do not
e=$("$GEARPI" det "$CASE" -o "$tmp/det" --end 2T 2>&1) &&
  [ "$(head -1 "$tmp/det/history.csv")" = "t,x1,x2,v1,v2" ] && ok || bad "det on d = 4: $e"
e=$("$GEARPI" lyapunov "$CASE" --noise 2>&1) && bad "lyapunov --noise accepted" || ok
echo "$e" | grep -q "plane models only" && ok || bad "message: $e"
# the canonical text reads back as the same case
"$GEARPI" case "$CASE" > "$tmp/c.ini" && "$GEARPI" case "$tmp/c.ini" | tail -n +2 > "$tmp/c2" &&
  tail -n +2 "$tmp/c.ini" | cmp -s - "$tmp/c2" && ok || bad "canonical text round trip"

echo "cli_nd: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
