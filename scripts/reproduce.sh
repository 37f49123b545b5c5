#!/usr/bin/env bash
# Reproduce every reference experiment of docs/MODELS.md §2 and write the
# figures with a plain page out/reproduce/index.html: each figure with a one-line
# caption naming its experiment, and the table of PI-MC distances (gearpi compare).
#
#   scripts/reproduce.sh [GEARPI]          (make reproduce)
#
#   C2   smoothed backlash (docs/MODELS.md §2.1): deterministic x(t), v(t); densities at 0, 5T, 15T,
#        25T; at 25.25T ... 26T with the deterministic states marked; three noise levels
#        r = 0.03, 0.06, 0.09 (D = r^2) at 25T
#   C3   piecewise backlash, square-wave stiffness (docs/MODELS.md §2.2): the two periodic solutions
#        at Omega = 0.75 and their basins (C3c); PI against MC, joint and marginals, for
#        C3a at 40T and C3b at 30T; densities at 39.25T ... 40T with marks (C3d, on C3a)
#   C4   rattling (docs/MODELS.md §2.3): deterministic time histories, phase plot and Poincare
#        section; PI against MC at 30T; densities at 39.25T ... 40T for s = 0.9 and
#        s = 0.8; D = 0.0025 and 0.0075 at 40T
#   C3 sweep  the random frequency response over Omega = 0.5 ... 1.5 (gearpi sweep of
#        examples/c3_sweep.ini, docs/SWEEP.md)
#   chaos  (docs/CHAOS.md) the bifurcation diagram over the largest Lyapunov exponent and
#        the peaks of the random response of C3 over Omega = 0.5 ... 1.5, that of C4 over
#        the restitution s = 0.5 ... 0.95, and the convergence of the Lyapunov exponents
#        of C4 at s = 0.9
#   spur   (docs/EXCITATION.md) the ISO 6336 spur pair of examples/spur-iso.ini at three
#        speeds around the mesh resonance, PI beside MC, in physical units
#   C5, C6 (docs/MODELS.md §8.1, §8.2, docs/TRAINS.md) the two-stage train and the pair under
#        an OU load on the d-dimensional engine: 2-D marginals PI beside MC, every 1-D
#        marginal, C6 beside C3a (the colour of the noise), C5 coupled against its stages
# Path integration uses the source's scheme of each chapter (closure, closed-form,
# degenerate) and, where the program has it, the default scheme (spline) beside it.
# A scheme the program does not have is reported and its figures left out.
#
# Environment:
#   REPRODUCE_QUICK=1        reduced variant for the tests: coarse grids (C4 with
#                            dt = T/60), 10000 MC samples with dt = T/100, a 20 x 16
#                            basin, a short Poincare section
#   REPRODUCE_OUT=DIR        output directory (default out/reproduce)
#   REPRODUCE_MC_SAMPLES=N   Monte Carlo samples (default: the case's, 1e6; quick 20000)
# Everything a figure needs sits beside it (FIGURE.dat, FIGURE.gp); the results and the
# deterministic runs are in DIR/data, the commands and their messages in DIR/log.txt.
# Exit status 0 if every experiment ran, 1 otherwise (the page lists what failed).
set -uo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
gearpi=${1:-$root/build/gearpi}
case "$gearpi" in /*) ;; *) gearpi="$PWD/$gearpi" ;; esac
[ -x "$gearpi" ] || { echo "reproduce: no program at $gearpi (make build first)" >&2; exit 2; }
out=${REPRODUCE_OUT:-out/reproduce}
quick=${REPRODUCE_QUICK:-0}
ex="$root/examples"
data="$out/data"
mkdir -p "$data" || exit 2
log="$out/log.txt"
: > "$log"
: > "$out/figures.txt"
: > "$out/failed.txt"
: > "$out/distances.csv"
: > "$out/skipped.txt"
start_time=$(date +%s)

# ---- sizes -----------------------------------------------------------------------------
if [ "$quick" = 1 ]; then
  c2_grid=(--set grid.x=-1.8,0.29,12 --set grid.v=-1.2,1.4,14)
  c3_grid=(--set grid.x=-1.8,3.2,20 --set grid.v=-1.8,1.8,15)
  c4_grid=(--set grid.x=-1,1,12 --set grid.v=-1.5,1.5,20 --set time.dt=T/60)
  mc_opts=(--set mc.samples="${REPRODUCE_MC_SAMPLES:-10000}" --set mc.dt=T/100)
  basin_opts=(--set basin.nx=20 --set basin.nv=16 --set basin.max_periods=120)
  section_end=150T; section_after=20T
else
  c2_grid=(); c3_grid=(); c4_grid=()
  mc_opts=()
  [ -n "${REPRODUCE_MC_SAMPLES:-}" ] && mc_opts=(--set mc.samples="$REPRODUCE_MC_SAMPLES")
  basin_opts=()
  section_end=2000T; section_after=100T
fi

# ---- bookkeeping -----------------------------------------------------------------------
# run WHAT COMMAND...: run one step, its messages to the log; records a failure.
run() {
  local what=$1
  shift
  printf '\n$ %s\n' "$*" >> "$log"
  local t0=$SECONDS
  if "$@" >> "$log" 2>&1; then
    printf '(%s: %d s)\n' "$what" $((SECONDS - t0)) >> "$log"
    return 0
  fi
  echo "reproduce: FAILED: $what (see $log)" >&2
  printf '%s\n' "$what" >> "$out/failed.txt"
  return 1
}

# figure NAME CAPTION PLOT-ARGS...: draw $out/NAME.png with gearpi plot and list it.
figure() {
  local name=$1 caption=$2
  shift 2
  if run "figure $name" "$gearpi" plot "$@" -o "$out/$name.png"; then
    printf '%s.png\t%s\n' "$name" "$caption" >> "$out/figures.txt"
    echo "  $out/$name.png"
  fi
}

section() { printf 'S\t%s\n' "$1" >> "$out/figures.txt"; echo "== $1"; }

# Is the path-integration scheme available in this program? A one-step run on a tiny
# grid: only "unknown scheme" means no.
has_scheme() { # CASE SCHEME
  local err
  err=$("$gearpi" pi "$1" --set pi.scheme="$2" --set grid.x=-1,1,4 --set grid.v=-1,1,4 \
        --set time.end=T/100 --set time.dt=T/100 --set time.output=T/100 -q \
        -o "$data/probe.h5" 2>&1 >/dev/null)
  local rc=$?
  rm -f "$data/probe.h5"
  if [ $rc -ne 0 ] && printf '%s' "$err" | grep -q "unknown scheme"; then
    return 1
  fi
  return 0
}

# The PI schemes to run for a case: the source's, then spline if available.
schemes_for() { # CASE SOURCE-SCHEME
  local list=()
  if has_scheme "$1" "$2"; then list+=("$2"); else
    echo "  scheme $2 is not available in $gearpi: its figures are left out" >&2
    printf '%s: scheme %s not available\n' "$(basename "$1" .ini)" "$2" >> "$out/skipped.txt"
  fi
  if has_scheme "$1" spline; then list+=(spline); else
    printf '%s: scheme spline not available\n' "$(basename "$1" .ini)" >> "$out/skipped.txt"
  fi
  echo "${list[@]:-}"
}

# distance ROWNAME A.h5 B.h5 TIME: one row of the PI-MC table from gearpi compare --csv.
distance() {
  local row=$1 a=$2 b=$3 t=$4 csv
  printf '\n$ %s compare %s %s --time %s --csv\n' "$gearpi" "$a" "$b" "$t" >> "$log"
  if csv=$("$gearpi" compare "$a" "$b" --time "$t" --csv 2>> "$log"); then
    printf '%s\n' "$csv" >> "$log"
    printf '%s\n' "$csv" | awk -F, -v row="$row" -v t="$t" '
      NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
      NR == 2 { printf "%s,%s,%s,%s,%s,%s,%s,%s,%s,%s\n", row, t, $c["l1_joint"], $c["l1_noise_joint"],
                $c["hellinger_joint"], $c["l1_x"], $c["l1_v"], $c["ks_x"], $c["ks_v"], $c["mass_a"] }' \
      >> "$out/distances.csv"
  else
    echo "reproduce: FAILED: compare $row" >&2
    printf 'compare %s\n' "$row" >> "$out/failed.txt"
  fi
}

# What a marginal figure of N results shows, MC being the last if its path is non-empty.
versus() { # N MC
  if [ -z "$2" ]; then echo "PI only (the MC run failed)"
  elif [ "$1" -eq 1 ]; then echo "MC only (no PI scheme ran)"
  else echo "PI against MC"; fi
}

mc_samples_note() { if [ "$quick" = 1 ]; then echo "quick variant"; else echo "full"; fi; }
echo "reproduce: $gearpi -> $out ($(mc_samples_note))"

# ==== C2 ==================================================================================
c2="$ex/c2.ini"
section "C2: smoothed backlash, harmonic mesh stiffness (docs/MODELS.md §2.1)"
if run "C2 det" "$gearpi" det "$c2" -o "$data/c2-det"; then
  figure c2-det-history "C2: deterministic response x(t), v(t) from the initial mean (-0.9, 0), 0 ... 26T" \
    "$data/c2-det" -k history --case "$c2" --name C2
  figure c2-det-phase "C2: deterministic phase plot, 0 ... 26T" "$data/c2-det" -k phase --case "$c2" --name C2
fi
for s in $(schemes_for "$c2" closure); do
  r="$data/c2-$s.h5"
  run "C2 PI $s" "$gearpi" pi "$c2" "${c2_grid[@]}" --set pi.scheme="$s" -q -o "$r" || continue
  for t in 0 5T 15T 25T; do
    figure "c2-$s-$t" "C2: joint density at t = $t, PI ($s), r = 0.06" "$r" -k map --time "$t" --name C2
  done
  for t in 25.25T 25.5T 25.75T 26T; do
    figure "c2-$s-$t" "C2: joint density at t = $t, PI ($s), + the deterministic state" \
      "$r" -k map --time "$t" --det "$c2" --name C2
  done
  noise=("$r")
  for D in 0.0009 0.0081; do
    rn="$data/c2-$s-D$D.h5"
    run "C2 PI $s D = $D" "$gearpi" pi "$c2" "${c2_grid[@]}" --set pi.scheme="$s" --set noise.D="$D" \
      --set time.end=25T --set time.output=25T -q -o "$rn" && noise+=("$rn")
  done
  if [ ${#noise[@]} -eq 3 ]; then
    figure "c2-$s-noise-r0.03" "C2: joint density at 25T, r = 0.03 (D = 0.0009), PI ($s)" \
      "${noise[1]}" -k map --time 25T --det "$c2" --name "C2, r = 0.03"
    figure "c2-$s-noise-r0.06" "C2: joint density at 25T, r = 0.06 (D = 0.0036), PI ($s)" \
      "${noise[0]}" -k map --time 25T --det "$c2" --name "C2, r = 0.06"
    figure "c2-$s-noise-r0.09" "C2: joint density at 25T, r = 0.09 (D = 0.0081), PI ($s)" \
      "${noise[2]}" -k map --time 25T --det "$c2" --name "C2, r = 0.09"
    figure "c2-$s-noise-marginals" "C2: marginal densities at 25T for r = 0.03, 0.06, 0.09, PI ($s)" \
      "${noise[1]}" "${noise[0]}" "${noise[2]}" -k marginals --time 25T --name C2 \
      --legend "r = 0.03" --legend "r = 0.06" --legend "r = 0.09"
  fi
done

# ==== C3c: the two periodic solutions at Omega = 0.75 and their basins ====================
c3c="$ex/c3-basin.ini"
section "C3: piecewise-linear backlash, square-wave mesh stiffness (docs/MODELS.md §2.2)"
marks_c3b=()
if run "C3c basin" "$gearpi" basin "$c3c" "${c3_grid[@]}" "${basin_opts[@]}" -o "$data/c3c-basin"; then
  figure c3c-basin "C3c: domains of attraction of the periodic solutions at Omega = 0.75, + their states at t = kT" \
    "$data/c3c-basin" --case "$c3c" --name C3c
  dirs=(); legends=()
  while IFS=, read -r id period x v fraction; do
    [ "$id" = id ] && continue
    if run "C3c solution $id" "$gearpi" det "$c3c" --from "$x,$v" --end 3T -o "$data/c3c-solution$id"; then
      dirs+=("$data/c3c-solution$id")
      legends+=(--legend "solution $id (period $period T, basin $(awk -v f="$fraction" 'BEGIN { printf "%.0f", 100 * f }') %)")
    fi
    marks_c3b+=(--mark "$x,$v")
  done < "$data/c3c-basin/attractors.csv"
  if [ ${#dirs[@]} -gt 0 ]; then
    figure c3c-history "C3c: the coexisting periodic solutions at Omega = 0.75, x(t) and v(t)" \
      "${dirs[@]}" -k history --case "$c3c" --name C3c "${legends[@]}"
    figure c3c-phase "C3c: the coexisting periodic solutions at Omega = 0.75, phase plot" \
      "${dirs[@]}" -k phase --case "$c3c" --name C3c "${legends[@]}"
  fi
fi

# ==== C3a, C3b: PI against MC; C3d ========================================================
for c in c3a c3b; do
  file="$ex/$c.ini"
  if [ $c = c3a ]; then t=40T; name=C3a; else t=30T; name=C3b; fi
  mc="$data/$c-mc.h5"
  run "$name MC" "$gearpi" mc "$file" "${c3_grid[@]}" "${mc_opts[@]}" --set time.end=$t \
    --set time.output=$t -q -o "$mc" || mc=""
  # marks: C3a the deterministic state from the initial mean; C3b both periodic solutions
  if [ $c = c3a ]; then marks=(--det "$file"); mlabel="deterministic state"
  else marks=("${marks_c3b[@]}"); mlabel="periodic solutions at t = kT"; fi
  results=(); labels=()
  for s in $(schemes_for "$file" closed-form); do
    r="$data/$c-$s.h5"
    run "$name PI $s" "$gearpi" pi "$file" "${c3_grid[@]}" --set pi.scheme="$s" -q -o "$r" || continue
    results+=("$r")
    if [ -n "$mc" ]; then
      figure "$c-$s-$t-map" "$name: joint density at $t, PI ($s) beside MC, + $mlabel" \
        "$r" "$mc" -k map --time $t "${marks[@]}" --mark-label "$mlabel" --name $name
      distance "$name PI ($s) - MC" "$r" "$mc" $t
    fi
    figure "$c-$s-$t-surface" "$name: joint density at $t, PI ($s), surface" \
      "$r" -k surface --time $t "${marks[@]}" --mark-label "$mlabel" --name $name
    if [ $c = c3a ]; then
      for td in 39.25T 39.5T 39.75T 40T; do
        figure "c3d-$s-$td" "C3d: C3a joint density at $td, PI ($s), + the deterministic state" \
          "$r" -k map --time $td --det "$file" --name C3d
      done
    fi
  done
  [ -n "$mc" ] && results+=("$mc")
  if [ ${#results[@]} -gt 0 ]; then
    what=$(versus ${#results[@]} "$mc")
    figure "$c-$t-marginals" "$name: marginal densities at $t, $what" \
      "${results[@]}" -k marginals --time $t --name $name
    figure "$c-$t-marginals-log" "$name: marginal densities at $t, $what, log scale (tails)" \
      "${results[@]}" -k marginals --time $t --log --name $name
  fi
done

# ==== C4 ==================================================================================
section "C4: rattling gear, rigid impacts with restitution (docs/MODELS.md §2.3)"
c4="$ex/c4.ini"
c4b="$ex/c4-s08.ini"
if run "C4 det" "$gearpi" det "$c4" -o "$data/c4-det"; then
  figure c4-det-history "C4: deterministic response from (0, 0.5), x(t) and v(t), 0 ... 40T" \
    "$data/c4-det" -k history --case "$c4" --name "C4 (s = 0.9)"
  figure c4-det-phase "C4: deterministic phase plot from (0, 0.5), 0 ... 40T" \
    "$data/c4-det" -k phase --case "$c4" --name "C4 (s = 0.9)"
fi
if run "C4 Poincare section" "$gearpi" det "$c4" --end $section_end --samples 4 -o "$data/c4-section"; then
  figure c4-det-poincare "C4: Poincare section of the aperiodic deterministic response, t = kT after $section_after" \
    "$data/c4-section" -k poincare --after $section_after --case "$c4" --name "C4 (s = 0.9)"
fi
mc="$data/c4-mc.h5"
run "C4 MC" "$gearpi" mc "$c4" "${c4_grid[@]}" "${mc_opts[@]}" --set time.end=30T --set time.output=30T \
  -q -o "$mc" || mc=""
results=()
for s in $(schemes_for "$c4" degenerate); do
  r="$data/c4-$s.h5"
  run "C4 PI $s" "$gearpi" pi "$c4" "${c4_grid[@]}" --set pi.scheme="$s" -q -o "$r" || continue
  results+=("$r")
  if [ -n "$mc" ]; then
    figure "c4-$s-30T-map" "C4: joint density at 30T (t = 188.496), PI ($s) beside MC, + the deterministic state" \
      "$r" "$mc" -k map --time 30T --det "$c4" --name "C4 (s = 0.9)"
    distance "C4 PI ($s) - MC" "$r" "$mc" 30T
  fi
  for td in 39.25T 39.5T 39.75T 40T; do
    figure "c4-$s-$td" "C4, s = 0.9: joint density at $td, PI ($s), + the deterministic state" \
      "$r" -k map --time $td --det "$c4" --name "C4 (s = 0.9)"
  done
  r8="$data/c4-s08-$s.h5"
  if run "C4 s = 0.8 PI $s" "$gearpi" pi "$c4b" "${c4_grid[@]}" --set pi.scheme="$s" -q -o "$r8"; then
    for td in 39.25T 39.5T 39.75T 40T; do
      figure "c4-s08-$s-$td" "C4, s = 0.8: joint density at $td, PI ($s), + the deterministic state" \
        "$r8" -k map --time $td --det "$c4b" --name "C4 (s = 0.8)"
    done
  fi
  for D in 0.0025 0.0075; do
    rn="$data/c4-$s-D$D.h5"
    if run "C4 PI $s D = $D" "$gearpi" pi "$c4" "${c4_grid[@]}" --set pi.scheme="$s" --set noise.D=$D \
         --set time.output=40T -q -o "$rn"; then
      figure "c4-$s-D$D" "C4, s = 0.9: joint density at 40T for D = r = $D, PI ($s)" \
        "$rn" -k map --time 40T --det "$c4" --name "C4 (s = 0.9, D = $D)"
    fi
  done
done
[ -n "$mc" ] && results+=("$mc")
if [ ${#results[@]} -gt 0 ]; then
  what=$(versus ${#results[@]} "$mc")
  figure c4-30T-marginals "C4: marginal densities at 30T, $what" \
    "${results[@]}" -k marginals --time 30T --name "C4 (s = 0.9)"
  figure c4-30T-marginals-log "C4: marginal densities at 30T, $what, log scale (tails)" \
    "${results[@]}" -k marginals --time 30T --log --name "C4 (s = 0.9)"
fi

# ==== C3 swept over Omega: the random frequency response (docs/SWEEP.md) ====================
# gearpi sweep of examples/c3_sweep.ini: 21 values of Omega on 50 x 36 cells, steady state
# at each, branches swept up and down (about 4 s of processor time). The quick variant runs
# 5 of the values (on the same grid: on coarser ones the spline operator is no longer close
# to a Markov operator, its steady state falls back to thousands of stepped periods) and
# lists its figure like the others.
section "C3: the random frequency response, Omega swept over 0.5 ... 1.5 (gearpi sweep)"
if [ "$quick" = 1 ]; then
  sweep_opts=(--set sweep.values=0.6:1.0:0.1 --set sweep.search=6,4)
else
  sweep_opts=()
fi
rm -f "$data/c3-sweep.h5"
if run "C3 sweep" "$gearpi" sweep "$ex/c3_sweep.ini" "${sweep_opts[@]}" -q -o "$data/c3-sweep.h5"; then
  figure c3-sweep "C3: random frequency response over Omega at the C3b noise level (S0 = 0.0004): mean +- RMS over the periodic solutions swept up and down, RMS, region probabilities and density peaks" \
    "$data/c3-sweep.h5"
fi

# ==== chaos: bifurcation diagrams and Lyapunov exponents (docs/CHAOS.md) =====================
# C3 over Omega (gearpi bifurcation --random: 101 values, a steady density each, about a
# minute of processor time), C4 over the restitution (91 values, about 5 s) and the
# running Lyapunov estimates of C4 at s = 0.9 over 10000 periods (2 s). The quick variant
# takes 5 and 4 values and short averages.
section "Chaos: bifurcation diagrams, Lyapunov exponents and the peaks of the random response"
if [ "$quick" = 1 ]; then
  bif_c3=(--set sweep.values=0.6:1.0:0.1 --set sweep.search=6,4 --transient 20 --periods 60 --points 30)
  bif_c4=(--set sweep.values=0.8:0.95:0.05 --set sweep.search=6,4 --transient 20 --periods 100 --points 30)
  lyap_c4=(--periods 500)
else
  bif_c3=(--set sweep.values=0.5:1.5:0.01)
  bif_c4=(--set sweep.values=0.5:0.95:0.005)
  lyap_c4=(--periods 10000)
fi
if run "C3 bifurcation" "$gearpi" bifurcation "$ex/c3_sweep.ini" "${bif_c3[@]}" --random -q \
    -o "$data/c3-bifurcation" --figure "$out/c3-bifurcation.png"; then
  printf '%s\t%s\n' c3-bifurcation.png "C3: bifurcation diagram over Omega (stroboscopic states of the attractors swept up and down), the largest Lyapunov exponent per period, and the peaks of the steady random density (S0 = 0.0004): coexisting solutions, chaos and a bimodal density on one figure" >> "$out/figures.txt"
  echo "  $out/c3-bifurcation.png"
fi
if run "C4 bifurcation" "$gearpi" bifurcation "$ex/c4.ini" --set sweep.param=model.restitution \
    "${bif_c4[@]}" -q -o "$data/c4-bifurcation" --figure "$out/c4-bifurcation.png"; then
  printf '%s\t%s\n' c4-bifurcation.png "C4: bifurcation diagram over the restitution s (stroboscopic states swept up and down) and the largest Lyapunov exponent per period (> 0: chaos; x: the response sticks to a wall)" >> "$out/figures.txt"
  echo "  $out/c4-bifurcation.png"
fi
if run "C4 Lyapunov convergence" "$gearpi" lyapunov "$ex/c4.ini" "${lyap_c4[@]}" --no-01 \
    --figure "$out/c4-lyapunov.png"; then
  printf '%s\t%s\n' c4-lyapunov.png "C4: running Lyapunov estimates at s = 0.9 from (0, 0.5) against the averaging periods, their final values and their sum (-alpha + ln(s^2) x impact rate)" >> "$out/figures.txt"
  echo "  $out/c4-lyapunov.png"
fi

# ==== a spur pair from gear data (docs/EXCITATION.md) =========================================
# examples/spur-iso.ini: ISO 6336 single/double contact stiffness, a three-harmonic
# transmission error and a shaft-order run-out, at 8,500, 9,400 and 10,500 rpm around the
# mesh resonance, in physical units. PI with the split scheme at T/1200 (48 steps per mesh
# period; under a second per speed: the spline's 300 planned phases take minutes), MC with
# 2e4 samples (or REPRODUCE_MC_SAMPLES). The quick variant: a 30 x 24 grid and 2000 samples.
section "A spur pair from gear data: ISO 6336 stiffness, transmission error, run-out, in physical units"
if [ "$quick" = 1 ]; then
  spur_pi=(--set grid.x=-2,3,30 --set grid.v=-2,2,24 --set time.dt=T/600)
  spur_mc=(--set mc.samples="${REPRODUCE_MC_SAMPLES:-2000}")
else
  spur_pi=(--set time.dt=T/1200)
  spur_mc=(--set mc.samples="${REPRODUCE_MC_SAMPLES:-20000}")
fi
for sp in 8500:22253 9400:24609 10500:27489; do
  rpm=${sp%%:*}; wm=${sp##*:}
  r="$data/spur-$rpm.h5"; m="$data/spur-$rpm-mc.h5"
  if run "spur $rpm rpm PI" "$gearpi" pi "$ex/spur-iso.ini" --set physical.wm="$wm" \
      --set pi.scheme=split "${spur_pi[@]}" -q -o "$r" &&
     run "spur $rpm rpm MC" "$gearpi" mc "$ex/spur-iso.ini" --set physical.wm="$wm" \
      "${spur_mc[@]}" -q -o "$m"; then
    figure "spur-$rpm-map" "Spur pair at $rpm rpm: joint density of the dynamic transmission error (um) and its rate (m/s) at 2T (two pinion revolutions), PI (split) beside MC" \
      "$r" "$m" -k map --time 2T --units physical --name "spur, $rpm rpm"
    figure "spur-$rpm-marginals" "Spur pair at $rpm rpm: marginal densities of the dynamic transmission error (um) and its rate (m/s) at 2T, $(versus 2 "$m")" \
      "$r" "$m" -k marginals --time 2T --units physical --name "spur, $rpm rpm"
  fi
done

# ==== C5, C6: the two-stage train and the pair under an OU load (docs/MODELS.md §8.1, §8.2) ===
# On the d-dimensional engine (docs/NDIM.md §12, docs/TRAINS.md). The full variant runs
# examples/c5.ini and c6.ini as they are (their grids, steps and MC samples), to the last
# output time; the quick one coarse grids, short runs and a few thousand samples. Figures:
# 2-D marginals PI beside MC (one colour scale), the 1-D marginal of every coordinate (linear
# and log), C6 beside C3a (the same pair under white noise of the same zero-frequency
# intensity, §8.2; C3a on the 2-D split scheme at C6's step) at C6's output times, and C5
# coupled against its two stages run as independent pairs (mu1 = mu2 = 0: docs/TRAINS.md,
# "The coupling").
# Then the time histories of both meshes of C5 over 0 ... 4T (`gearpi det` from the initial
# mean: x1(t), v1(t) and x2(t), v2(t), with the PI mean and mean +- sd over time of a run
# with outputs every T/16 on a coarser grid, docs/TRAINS.md "Deterministic response") and C5's response over the input
# speed (`gearpi sweep` of examples/c5-physical.ini: both meshes' random RMS with the
# periodic solutions swept up and down, docs/TRAINS.md "Sweep over the input speed"; the
# full variant on the grid and step of its convergence study, the quick one on a coarse
# grid at four speeds).
section "C5, C6: two-stage gear train and the gear pair under an OU load (docs/MODELS.md §8.1, §8.2)"
c5="$ex/c5.ini"; c6="$ex/c6.ini"
if [ "$quick" = 1 ]; then
  c5_opts=(--set grid.x1=-1,2.8,15 --set grid.x2=-1.2,3.5,17 --set grid.v1=-0.9,1.2,12
           --set grid.v2=-1.5,1.5,14 --set time.dt=T/16 --set time.end=10T --set time.output=10T)
  c5_mc=(--set mc.samples="${REPRODUCE_MC_SAMPLES:-3000}" --set mc.dt=T/16)
  c6_opts=(--set grid.x=-1.8,3.2,30 --set grid.v=-1.8,1.8,30 --set grid.eta=-0.27,0.27,12
           --set time.dt=T/24 --set time.end=10T --set time.output=10T)
  c6_mc=(--set mc.samples="${REPRODUCE_MC_SAMPLES:-3000}" --set mc.dt=T/24)
  c3a_split=("${c3_grid[@]}" --set time.dt=T/24 --set time.end=10T --set time.output=10T)
  t5=10T; c6_times=(10T)
  c5_hist=(--set grid.x1=-0.7,2.9,20 --set grid.x2=-1.1,3.8,22 --set grid.v1=-1.4,1.3,16
           --set grid.v2=-1.7,1.7,18 --set time.dt=T/16 --set pi.extrapolate=none)
  c5_speed=(--set grid.x1=-1.2,3.2,18 --set grid.x2=-2.5,4.7,20 --set grid.v1=-1.9,1.7,16
            --set grid.v2=-2.1,2.2,17 --set initial.var=0.04,0.04,0.04,0.04 --set time.dt=T/16 --set time.end=3T --set time.output=3T
            --set sweep.values=8000,9500,11000,12000 --set sweep.method=stepping
            --set sweep.transient=40 --set sweep.max_periods=40)
else
  c5_opts=(); c6_opts=(); c5_mc=(); c6_mc=()
  [ -n "${REPRODUCE_MC_SAMPLES:-}" ] && c5_mc=(--set mc.samples="$REPRODUCE_MC_SAMPLES") &&
    c6_mc=(--set mc.samples="$REPRODUCE_MC_SAMPLES")
  # the cases' own [time] (the first dt, end and output of each file): C5 and C6 at their
  # last output, C3a at C6's step, end and outputs
  key() { awk -F= -v k="$2" '$1 ~ "^" k " *$" { sub(/;.*/, "", $2); gsub(/ /, "", $2); print $2; exit }' "$1"; }
  c3a_split=(--set time.dt="$(key "$c6" dt)" --set time.end="$(key "$c6" end)"
             --set time.output="$(key "$c6" output)")
  t5=$(key "$c5" output); t5=${t5##*,}
  IFS=, read -r -a c6_times <<< "$(key "$c6" output)"
  # the time history on c5.ini's box with half its cells (every output keeps the density)
  c5_hist=(--set grid.x1=-0.7,2.9,24 --set grid.x2=-1.1,3.8,25 --set grid.v1=-1.4,1.3,23
           --set grid.v2=-1.7,1.7,23)
  # the converged speed sweep (docs/TRAINS.md, "Sweep over the input speed")
  c5_speed=(--set grid.x1=-1.2,3.2,35 --set grid.x2=-2.5,4.7,36 --set grid.v1=-1.9,1.7,35
            --set grid.v2=-2.1,2.2,36 --set initial.var=0.04,0.04,0.04,0.04
            --set time.dt=T/32 --set time.end=20T --set time.output=20T)
fi
r5="$data/c5-pi.h5"; m5="$data/c5-mc.h5"; u5="$data/c5-uncoupled-pi.h5"
run "C5 PI" "$gearpi" pi "$c5" "${c5_opts[@]}" -q -o "$r5" || r5=""
run "C5 MC" "$gearpi" mc "$c5" "${c5_opts[@]}" "${c5_mc[@]}" -q -o "$m5" || m5=""
if [ -n "$r5" ] && [ -n "$m5" ]; then
  for ax in x1,v1 x2,v2 x1,x2; do
    figure "c5-$t5-${ax/,/-}-map" "C5: 2-D marginal p(${ax/,/, }) at $t5, PI (split) beside MC" \
      "$r5" "$m5" -k map --axes "$ax" --time "$t5" --name C5
  done
  run "C5 compare" "$gearpi" compare "$r5" "$m5" --time "$t5"
fi
c5_results=(); [ -n "$r5" ] && c5_results+=("$r5"); [ -n "$m5" ] && c5_results+=("$m5")
if [ ${#c5_results[@]} -gt 0 ]; then
  what=$(versus ${#c5_results[@]} "$m5")
  figure "c5-$t5-marginals" "C5: 1-D marginals of x1, x2, v1, v2 at $t5, $what" \
    "${c5_results[@]}" -k marginals-all --time "$t5" --name C5
  figure "c5-$t5-marginals-log" "C5: 1-D marginals of x1, x2, v1, v2 at $t5, $what, log scale (tails)" \
    "${c5_results[@]}" -k marginals-all --log --time "$t5" --name C5
fi
# the two stages as independent pairs: C5 with mu1 = mu2 = 0 (docs/TRAINS.md, "The coupling")
um5="$data/c5-uncoupled-mc.h5"
run "C5 uncoupled PI" "$gearpi" pi "$c5" "${c5_opts[@]}" --set model.mu1=0 --set model.mu2=0 \
  -q -o "$u5" || u5=""
run "C5 uncoupled MC" "$gearpi" mc "$c5" "${c5_opts[@]}" "${c5_mc[@]}" --set model.mu1=0 \
  --set model.mu2=0 -q -o "$um5" || um5=""
if [ -n "$r5" ] && [ -n "$u5" ]; then
  cpl=("$r5"); lc=(--legend "coupled (mu1 = 0.3, mu2 = 0.4), PI")
  [ -n "$m5" ] && cpl+=("$m5") && lc+=(--legend "coupled, MC")
  cpl+=("$u5"); lc+=(--legend "independent stages (mu1 = mu2 = 0), PI")
  [ -n "$um5" ] && cpl+=("$um5") && lc+=(--legend "independent stages, MC")
  figure "c5-$t5-coupling" "C5: 1-D marginals at $t5, coupled (mu1 = 0.3, mu2 = 0.4) against the two stages as independent pairs (mu1 = mu2 = 0)" \
    "${cpl[@]}" -k marginals-all --time "$t5" --name C5 "${lc[@]}"
fi
# C5's time histories over 0 ... 4T: the noise-free response from the initial mean, and the
# PI mean and mean +- sd of each coordinate over time (a run with outputs every T/16 on a
# coarser grid), drawn as three more responses of the same figure
d5="$data/c5-det"; h5="$data/c5-pi-history.h5"
if run "C5 det" "$gearpi" det "$c5" --end 4T -o "$d5"; then
  hist=("$d5"); hl=(--legend "deterministic")
  outs=$(awk 'BEGIN { for (k = 1; k <= 64; k++) printf "%s%gT", (k > 1 ? "," : ""), k / 16 }')
  if run "C5 PI over time" "$gearpi" pi "$c5" "${c5_hist[@]}" --set time.end=4T \
       --set time.output="$outs" -q -o "$h5"; then
    for w in mean plus minus; do mkdir -p "$data/c5-pi-$w"; done
    if "$gearpi" export "$h5" --what moments 2>> "$log" | awk -F, -v dir="$data/c5-pi" '
         NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; h = "t,x1,x2,v1,v2"
                   print h > (dir "-mean/history.csv"); print h > (dir "-plus/history.csv")
                   print h > (dir "-minus/history.csv"); next }
         { n = split("x1 x2 v1 v2", k, " "); m = $1; p = $1; q = $1
           for (j = 1; j <= n; j++) { a = $c["mean_" k[j]]; s = sqrt($c["var_" k[j]])
             m = m "," a; p = p "," (a + s); q = q "," (a - s) }
           print m > (dir "-mean/history.csv"); print p > (dir "-plus/history.csv")
           print q > (dir "-minus/history.csv") }'; then
      hist+=("$data/c5-pi-mean" "$data/c5-pi-plus" "$data/c5-pi-minus")
      hl+=(--legend "PI mean" --legend "PI mean + sd" --legend "PI mean - sd")
    fi
  fi
  figure c5-det-history "C5: time histories of both meshes, x1(t), v1(t) and x2(t), v2(t), 0 ... 4T: the noise-free response from the initial mean (1.3, 1.5, 0, 0) and the PI mean +- sd (outputs every T/16)" \
    "${hist[@]}" -k history --name C5 "${hl[@]}"
fi
# C5 over the input speed (examples/c5-physical.ini's [sweep], 8000 ... 12000 rpm)
s5="$data/c5-speed.h5"
if run "C5 speed sweep" "$gearpi" sweep "$ex/c5-physical.ini" "${c5_speed[@]}" -q --restart \
     -o "$s5"; then
  run "C5 speed sweep table" "$gearpi" sweep --table "$s5" --units physical
  figure c5-speed-sweep "C5: response of both meshes over the input speed, random (PI, mean +- RMS, RMS, mesh-force RMS, separation) with the periodic solution swept up and down, in um and N" \
    "$s5" --units physical --name "C5 over the input speed"
fi

r6="$data/c6-pi.h5"; m6="$data/c6-mc.h5"; w6="$data/c3a-split.h5"
run "C6 PI" "$gearpi" pi "$c6" "${c6_opts[@]}" -q -o "$r6" || r6=""
run "C6 MC" "$gearpi" mc "$c6" "${c6_opts[@]}" "${c6_mc[@]}" -q -o "$m6" || m6=""
run "C3a PI split, at C6's step" "$gearpi" pi "$ex/c3a.ini" --set pi.scheme=split "${c3a_split[@]}" \
  -q -o "$w6" || w6=""
t6=${c6_times[${#c6_times[@]}-1]}
if [ -n "$r6" ] && [ -n "$m6" ]; then
  for ax in x,v v,eta; do
    figure "c6-$t6-${ax/,/-}-map" "C6: 2-D marginal p(${ax/,/, }) at $t6, PI (split) beside MC" \
      "$r6" "$m6" -k map --axes "$ax" --time "$t6" --name C6
  done
  run "C6 compare" "$gearpi" compare "$r6" "$m6" --time "$t6"
fi
c6_results=(); [ -n "$r6" ] && c6_results+=("$r6"); [ -n "$m6" ] && c6_results+=("$m6")
if [ ${#c6_results[@]} -gt 0 ]; then
  what=$(versus ${#c6_results[@]} "$m6")
  figure "c6-$t6-marginals" "C6: 1-D marginals of x, v, eta at $t6, $what" \
    "${c6_results[@]}" -k marginals-all --time "$t6" --name C6
  figure "c6-$t6-marginals-log" "C6: 1-D marginals of x, v, eta at $t6, $what, log scale (tails)" \
    "${c6_results[@]}" -k marginals-all --log --time "$t6" --name C6
fi
if [ -n "$r6" ] && [ -n "$w6" ]; then
  for t in "${c6_times[@]}"; do
    figure "c6-c3a-$t-map" "C6 beside C3a: p(x, v) at $t under the OU load (lambda = 0.5) and under white noise of the same zero-frequency intensity, PI (split)" \
      "$r6" "$w6" -k map --axes x,v --time "$t" --name "C6 vs C3a" \
      --legend "C6: OU load, lambda = 0.5" --legend "C3a: white noise"
    c6w=("$r6"); lw=(--legend "C6: OU load, PI (split)")
    [ -n "$m6" ] && c6w+=("$m6") && lw+=(--legend "C6: OU load, MC")
    figure "c6-c3a-$t-marginals" "C6 beside C3a: p(x) and p(v) at $t, OU load against white noise of the same zero-frequency intensity (the effect of the colour)" \
      "${c6w[@]}" "$w6" -k marginals --axes x,v --time "$t" --name "C6 vs C3a" \
      "${lw[@]}" --legend "C3a: white noise, PI (split)"
  done
fi

# ==== the page ============================================================================
elapsed=$(( $(date +%s) - start_time ))
html="$out/index.html"
esc() { sed -e 's/&/\&amp;/g' -e 's/</\&lt;/g' -e 's/>/\&gt;/g'; }
{
  echo '<!DOCTYPE html>'
  echo '<html><head><meta charset="utf-8"><title>gearpi: the reference experiments</title>'
  echo '<style>body{font-family:sans-serif;max-width:1400px;margin:1em auto;padding:0 1em}'
  echo 'figure{display:inline-block;vertical-align:top;margin:0.5em;width:46%}'
  echo 'figure img{width:100%;border:1px solid #ddd}figcaption{font-size:0.9em}'
  echo 'table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:0.2em 0.6em;text-align:right}'
  echo 'td:first-child{text-align:left}</style></head><body>'
  echo '<h1>gearpi: the reference experiments of docs/MODELS.md §2</h1>'
  printf '<p>%s, %s variant, %s s. Program: <code>%s</code> (%s). Commands and messages: <a href="log.txt">log.txt</a>.</p>\n' \
    "$(date -u '+%Y-%m-%d %H:%M UTC')" "$(mc_samples_note)" "$elapsed" "$(printf '%s' "$gearpi" | esc)" \
    "$("$gearpi" --version 2>/dev/null | esc)"
  if [ -s "$out/failed.txt" ]; then
    echo '<p><strong>Failed steps:</strong></p><ul>'
    esc < "$out/failed.txt" | sed 's|.*|<li>&</li>|'
    echo '</ul>'
  fi
  if [ -s "$out/skipped.txt" ]; then
    echo '<p>Not run (the program lacks the scheme):</p><ul>'
    esc < "$out/skipped.txt" | sed 's|.*|<li>&</li>|'
    echo '</ul>'
  fi
  echo '<h2>PI against MC</h2>'
  echo '<p>Distances of the densities (gearpi compare): L1 = &int;|p<sub>PI</sub> &minus; p<sub>MC</sub>| (0 &hellip; 2),'
  echo 'its noise floor = the L1 the MC standard errors alone would give, Hellinger (0 &hellip; 1),'
  echo 'KS = max |F<sub>PI</sub> &minus; F<sub>MC</sub>| of the marginals; mass = probability PI keeps in the box.</p>'
  echo '<table><tr><th>experiment</th><th>t</th><th>L1 joint</th><th>L1 noise floor</th><th>Hellinger joint</th>'
  echo '<th>L1 x</th><th>L1 v</th><th>KS x</th><th>KS v</th><th>PI mass</th></tr>'
  awk -F, '{ printf "<tr><td>%s</td><td>%s</td>", $1, $2
             for (i = 3; i <= 9; i++) printf "<td>%.4g</td>", $i
             printf "<td>%.6f</td>", $10
             print "</tr>" }' "$out/distances.csv"
  echo '</table>'
  while IFS=$'\t' read -r file caption; do
    if [ "$file" = S ]; then
      printf '<h2>%s</h2>\n' "$(printf '%s' "$caption" | esc)"
    else
      printf '<figure><a href="%s"><img src="%s" alt="%s"></a><figcaption>%s</figcaption></figure>\n' \
        "$file" "$file" "$(printf '%s' "$caption" | esc)" "$(printf '%s' "$caption" | esc)"
    fi
  done < "$out/figures.txt"
  echo '</body></html>'
} > "$html.tmp" && mv "$html.tmp" "$html"

n_fig=$(grep -vc '^S	' "$out/figures.txt")
echo "reproduce: $n_fig figures, $(wc -l < "$out/distances.csv") PI-MC comparisons in ${elapsed} s: $html"
if [ -s "$out/failed.txt" ]; then
  echo "reproduce: $(wc -l < "$out/failed.txt") steps failed:" >&2
  sed 's/^/  /' "$out/failed.txt" >&2
  exit 1
fi
exit 0
