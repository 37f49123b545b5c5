#!/usr/bin/env bash
# The accuracy study of docs/ACCURACY.md: each path-integration scheme against a
# high-sample Monte Carlo reference on C3a (40T), C3b (30T) and C4 (30T) as the grid is
# refined, beside each run's wall and CPU time and its mass history; writes
# docs/ACCURACY.md. The distances are those of `gearpi compare` (L1 of the joint
# density, Kolmogorov-Smirnov of the marginals, the MC noise floor), the region masses
# those of the results (docs/MODELS.md §3.5) with the MC standard errors.
#
#   scripts/accuracy.sh [GEARPI]                    (make accuracy)
#
# Environment:
#   ACCURACY_SAMPLES=N    samples of the MC reference (default 1e7, the study's target)
#   ACCURACY_SAMPLES2=N   samples of the second reference, other seed, that measures the
#                         noise floor independently (default N/4)
#   ACCURACY_MC_THREADS   threads of the MC runs (default 2; the result does not depend
#                         on it); path integration runs on 1 thread (comparable times)
#   ACCURACY_CASES        the cases to run (default "c3a c3b c4"); the report shows every
#                         case that has results in ACCURACY_OUT, each with its own date,
#                         commit and sample count
#   ACCURACY_OUT=DIR      results (default out/accuracy, one directory per case); MC
#                         references are cached in DIR/mcref: one that exists is not
#                         recomputed (delete it after a change of the MC code)
#   ACCURACY_DOC=FILE     the report (default docs/ACCURACY.md)
#   ACCURACY_REPORT_ONLY=1  rewrite the report from the results in ACCURACY_OUT without
#                         running anything
#   ACCURACY_QUICK=1      a reduced variant for the tests: short runs, small grids, few
#                         samples with a coarse MC step (its numbers mean nothing)
# The MC step is T/200, not the case files' T/1000: tests/test_mc_convergence.c shows that
# halving T/200 moves the moments by at most 0.05 and the region masses by 0.26 of their
# standard errors at 20000 samples (C3a, 6T), and T/200 costs a fifth of T/1000.
# Exit status 0 if every run succeeded, 1 otherwise (the report lists what failed).
set -uo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
gearpi=${1:-$root/build/gearpi}
case "$gearpi" in /*) ;; *) gearpi="$PWD/$gearpi" ;; esac
[ -x "$gearpi" ] || { echo "accuracy: no program at $gearpi (make build first)" >&2; exit 2; }
quick=${ACCURACY_QUICK:-0}
report_only=${ACCURACY_REPORT_ONLY:-0}
read -r -a cases <<< "${ACCURACY_CASES:-c3a c3b c4}"
for c in "${cases[@]}"; do
  case "$c" in c3a|c3b|c4) ;; *) echo "accuracy: unknown case '$c' in ACCURACY_CASES (c3a, c3b, c4)" >&2; exit 2 ;; esac
done
out=${ACCURACY_OUT:-$root/out/accuracy}
doc=${ACCURACY_DOC:-$root/docs/ACCURACY.md}
mc_threads=${ACCURACY_MC_THREADS:-2}
ex="$root/examples"

# Sample counts as whole numbers (the case reader takes 1e7, the file names want digits).
whole() { awk -v n="$1" 'BEGIN { if (n + 0 < 1 || n != n + 0) exit 1; printf "%d", n + 0.5 }'; }
if [ "$quick" = 1 ]; then samples_default=3000; else samples_default=1e7; fi
N=$(whole "${ACCURACY_SAMPLES:-$samples_default}") || { echo "accuracy: ACCURACY_SAMPLES must be a number >= 1" >&2; exit 2; }
N2=$(whole "${ACCURACY_SAMPLES2:-$((N / 4 > 1 ? N / 4 : 1))}") || { echo "accuracy: ACCURACY_SAMPLES2 must be a number >= 1" >&2; exit 2; }
if [ "$quick" = 1 ]; then mc_div=50; else mc_div=200; fi
mkdir -p "$out/mcref" || exit 2

# ---- the study: cases, grids, schemes ------------------------------------------------------
# A run is "SCHEME CELLS_X CELLS_V STEP_DIVISOR" (dt = T / STEP_DIVISOR). The source schemes
# put 2 x 2 Gauss-Legendre points in each cell, the spline scheme one node on each cell
# corner: a spline run on twice the cells per axis has about as many points as a source
# run (the equal-points pairs of the report). The finest spline run of a case is the
# noise-free yardstick of grid convergence.
declare -A ini time_end box_x box_v disp_x disp_v runs finest
ini[c3a]=$ex/c3a.ini; ini[c3b]=$ex/c3b.ini; ini[c4]=$ex/c4.ini
box_x[c3a]=-1.8,3.2; box_v[c3a]=-1.8,1.8; box_x[c3b]=-1.8,3.2; box_v[c3b]=-1.8,1.8
box_x[c4]=-1,1;      box_v[c4]=-1.5,1.5
# display bins (where every distance is measured): 0.05 x 0.05 in every case
disp_x[c3a]=100; disp_v[c3a]=72; disp_x[c3b]=100; disp_v[c3b]=72; disp_x[c4]=40; disp_v[c4]=60
if [ "$quick" = 1 ]; then
  time_end[c3a]=4; time_end[c3b]=3; time_end[c4]=2
  runs[c3a]="closed-form 10 8 12;closed-form 20 16 12;spline 10 8 12;spline 20 16 12;spline 40 32 12;spline 20 16 24"
  runs[c3b]=${runs[c3a]}
  runs[c4]="degenerate 8 12 40;degenerate 16 24 40;spline 8 12 40;spline 16 24 40;spline 32 24 40;spline 32 48 40"
  finest[c3a]="spline 40 32 12"; finest[c3b]=${finest[c3a]}; finest[c4]="spline 32 24 40"
else
  time_end[c3a]=40; time_end[c3b]=30; time_end[c4]=30
  runs[c3a]="closed-form 25 18 12;closed-form 50 36 12;closed-form 100 72 12"
  runs[c3a]+=";spline 25 18 12;spline 50 36 12;spline 100 72 12;spline 200 144 12;spline 100 72 24"
  runs[c3b]=${runs[c3a]}
  runs[c4]="degenerate 20 30 100;degenerate 40 60 100;degenerate 80 120 100"
  runs[c4]+=";spline 20 30 100;spline 40 60 100;spline 80 60 100;spline 80 120 100;spline 160 120 100"
  runs[c4]+=";spline 160 240 100;spline 80 60 200"
  finest[c3a]="spline 200 144 12"; finest[c3b]=${finest[c3a]}; finest[c4]="spline 160 240 100"
fi

# ---- helpers -------------------------------------------------------------------------------
# timed OUTFILE TIMEFILE COMMAND...: run COMMAND, its messages to OUTFILE and the case's log,
# its wall, user and system seconds to TIMEFILE.
timed() {
  local o=$1 tf=$2
  shift 2
  printf '\n$ %s\n' "$*" >> "$log"
  local TIMEFORMAT='%R %U %S' rc
  { time "$@" > "$o" 2>&1; } 2> "$tf"
  rc=$?
  cat "$o" >> "$log"
  return $rc
}
fail() { echo "accuracy: FAILED: $1 (see $log)" >&2; printf '%s\n' "$1" >> "$dir/failed.txt"; }
label_of() { set -- $1; printf '%s-%sx%s-T%s' "$1" "$2" "$3" "$4"; }
sum() { awk -v a="$1" -v b="$2" 'BEGIN { print a + b }'; }

# mcref CASE SEED SAMPLES: the path of the case's MC reference, computed unless cached.
mcref() {
  local c=$1 seed=$2 n=$3
  local f="$out/mcref/$c-n$n-seed$seed-T$mc_div-${disp_x[$c]}x${disp_v[$c]}-end${time_end[$c]}T.h5"
  if [ -s "$f" ] && [ -s "${f%.h5}.time" ]; then
    printf '\n(cached: %s)\n' "$f" >> "$log"
  else
    echo "  MC reference $c, $n samples, seed $seed, dt = T/$mc_div" >&2
    timed "${f%.h5}.log" "${f%.h5}.time" "$gearpi" mc "${ini[$c]}" -o "$f" \
      --set mc.samples="$n" --set mc.seed="$seed" --set mc.dt=T/"$mc_div" \
      --set time.end="${time_end[$c]}T" --set time.output="${time_end[$c]}T" \
      --set display.nx="${disp_x[$c]}" --set display.nv="${disp_v[$c]}" \
      --threads "$mc_threads" || { fail "MC $c seed $seed"; rm -f "$f"; return 1; }
  fi
  printf '%s' "$f"
}

# compare_kv A B CASE: gearpi compare at the case's time, as NAME=VALUE lines; kv KV NAME.
compare_kv() {
  local csv
  printf '\n$ %s compare %s %s --time %sT --csv\n' "$gearpi" "$1" "$2" "${time_end[$3]}" >> "$log"
  csv=$("$gearpi" compare "$1" "$2" --time "${time_end[$3]}T" --csv 2>> "$log") || return 1
  printf '%s\n' "$csv" >> "$log"
  printf '%s\n' "$csv" | awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) h[i] = $i; next }
                                  NR == 2 { for (i = 1; i <= NF; i++) print h[i] "=" $i }'
}
kv() { awk -F= -v k="$2" '$1 == k { print $2; f = 1 } END { if (!f) print "nan" }' <<< "$1"; }

# wall_layers RESULT TIME BIN_WIDTH: probability in x < -0.9 and in x > 0.9 (the wall layers
# of the rattle model) from the marginal of x on the display bins (edges fall on +-0.9).
wall_layers() {
  "$gearpi" export "$1" --what marginal-x --time "$2" 2>> "$log" |
    awk -F, -v h="$3" 'NR > 1 { if ($1 < -0.9) lo += $2 * h; else if ($1 > 0.9) hi += $2 * h }
                       END { printf "%.10g %.10g", lo, hi }'
}

# ---- the runs: one directory per case ------------------------------------------------------
# DIR/CASE/rows.tsv (a line per PI run), ref.tsv (the reference and its noise), mass.tsv
# (mass in box after every period, per run), info (when and from what), log.txt, failed.txt
run_case() {
  local c=$1
  dir="$out/$c"; log="$dir/log.txt"
  mkdir -p "$dir" || return 1
  rm -f "$dir"/*.h5 "$dir"/*.log "$dir"/*.time
  : > "$log"; : > "$dir/failed.txt"
  local started=$(date +%s)
  {
    echo "date=$(date -u '+%Y-%m-%d %H:%M UTC')"
    echo "commit=$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)"
    echo "dirty=$(git -C "$root" status --porcelain --untracked-files=no 2>/dev/null | grep -c . || true)"
    echo "load_start=$(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo '?')"
    echo "quick=$quick"
    echo "mc_div=$mc_div"
  } > "$dir/info"
  local rows="$dir/rows.tsv" ref_tsv="$dir/ref.tsv" hist="$dir/mass.tsv"
  printf 'case\tlabel\tscheme\tcx\tcv\tdiv\tpoints\tl1\tfloor\tl1x\tl1v\tksx\tksv\tr1\tr2\tr3\tmass_end\tmass_min\tmass_max\twall\tplan\tcpu\tl1_fine\n' > "$rows"
  printf 'case\tn\tn2\tr1\tr2\tr3\tse1\tse2\tse3\tmass\tl1_seeds\tfloor_seeds\tks_seeds_x\tks_seeds_v\twall\tcpu\twall2\tcpu2\n' > "$ref_tsv"
  printf 'case\tlabel\tperiod\tmass\n' > "$hist"

  echo "== $c (${time_end[$c]}T)" >&2
  local T_end=${time_end[$c]}
  local hx
  hx=$(awk -v b="${box_x[$c]}" -v n="${disp_x[$c]}" 'BEGIN { split(b, a, ","); printf "%.17g", (a[2] - a[1]) / n }')
  local ref ref2 kvr kv2 r1 r2 r3 w1 u1 s1 w2=nan u2=nan s2=0 l1s=nan fls=nan kss_x=nan kss_v=nan
  ref=$(mcref "$c" 1 "$N") || return 1
  ref2=$(mcref "$c" 2 "$N2") || ref2=""
  # the reference's mass, region masses and standard errors (compared with itself)
  read -r w1 u1 s1 < "${ref%.h5}.time"
  kvr=$(compare_kv "$ref" "$ref" "$c") || { fail "compare $c reference"; return 1; }
  local se=()
  if [ "$c" = c4 ]; then
    read -r r1 r3 <<< "$(wall_layers "$ref" "${T_end}T" "$hx")"
    r2=$(awk -v a="$r1" -v b="$r3" -v m="$(kv "$kvr" mass_a)" 'BEGIN { printf "%.10g", m - a - b }')
    for p in "$r1" "$r2" "$r3"; do se+=("$(awk -v p="$p" -v n="$N" 'BEGIN { printf "%.4g", sqrt(p * (1 - p) / n) }')"); done
  else
    r1=$(kv "$kvr" back_contact_a); r2=$(kv "$kvr" separated_a); r3=$(kv "$kvr" drive_contact_a)
    se=("$(kv "$kvr" back_contact_se_a)" "$(kv "$kvr" separated_se_a)" "$(kv "$kvr" drive_contact_se_a)")
  fi
  # its noise, measured: the second reference (another seed) against it
  if [ -n "$ref2" ] && kv2=$(compare_kv "$ref" "$ref2" "$c"); then
    l1s=$(kv "$kv2" l1_joint); fls=$(kv "$kv2" l1_noise_joint); kss_x=$(kv "$kv2" ks_x); kss_v=$(kv "$kv2" ks_v)
    read -r w2 u2 s2 < "${ref2%.h5}.time"
  fi
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$c" "$N" "$N2" "$r1" "$r2" "$r3" \
    "${se[0]}" "${se[1]}" "${se[2]}" "$(kv "$kvr" mass_a)" "$l1s" "$fls" "$kss_x" "$kss_v" \
    "$w1" "$(sum "$u1" "$s1")" "$w2" "$(sum "$u2" "$s2")" >> "$ref_tsv"

  local outputs fine_label r list ordered scheme cx cv div label res wall u s cpu plan points kvp kvf p1 p2 p3 l1f mm
  outputs=$(seq -s, 1 "$T_end" | sed 's/\([0-9][0-9]*\)/\1T/g')
  fine_label=$(label_of "${finest[$c]}")
  IFS=';' read -r -a list <<< "${runs[$c]}"
  # the finest spline run first: every other run is also compared with it
  ordered=("${finest[$c]}")
  for r in "${list[@]}"; do [ "$r" = "${finest[$c]}" ] || ordered+=("$r"); done
  for r in "${ordered[@]}"; do
    read -r scheme cx cv div <<< "$r"
    label=$(label_of "$r")
    res="$dir/$label.h5"
    echo "  PI $c $label" >&2
    if ! timed "$dir/$label.log" "$dir/$label.time" "$gearpi" pi "${ini[$c]}" -o "$res" \
        --set pi.scheme="$scheme" --set grid.x="${box_x[$c]},$cx" --set grid.v="${box_v[$c]},$cv" \
        --set time.dt=T/"$div" --set time.end="${T_end}T" --set time.output="$outputs" \
        --set display.nx="${disp_x[$c]}" --set display.nv="${disp_v[$c]}" --threads 1; then
      fail "PI $c $label"
      continue
    fi
    read -r wall u s < "$dir/$label.time"
    cpu=$(sum "$u" "$s")
    plan=$(sed -n 's/.*(planning [^:]*: \([0-9.eE+-]*\) s.*/\1/p' "$dir/$label.log" | head -1)
    points=$(sed -n 's/.*, \([0-9][0-9]*\) native points.*/\1/p' "$dir/$label.log" | head -1)
    kvp=$(compare_kv "$ref" "$res" "$c") || { fail "compare $c $label"; continue; }
    if [ "$c" = c4 ]; then
      read -r p1 p3 <<< "$(wall_layers "$res" "${T_end}T" "$hx")"
      p2=$(awk -v a="$p1" -v b="$p3" -v m="$(kv "$kvp" mass_b)" 'BEGIN { printf "%.10g", m - a - b }')
    else
      p1=$(kv "$kvp" back_contact_b); p2=$(kv "$kvp" separated_b); p3=$(kv "$kvp" drive_contact_b)
    fi
    l1f=nan
    if [ "$label" != "$fine_label" ] && [ -s "$dir/$fine_label.h5" ]; then
      kvf=$(compare_kv "$dir/$fine_label.h5" "$res" "$c") && l1f=$(kv "$kvf" l1_joint)
    fi
    "$gearpi" export "$res" --what moments 2>> "$log" |
      awk -F, -v c="$c" -v l="$label" -v T="$(awk -v t="$(kv "$kvp" t)" -v n="$T_end" 'BEGIN { printf "%.17g", t / n }')" \
        'NR > 1 { printf "%s\t%s\t%d\t%.10g\n", c, l, int($1 / T + 0.5), $2 }' >> "$hist"
    mm=$(awk -F'\t' -v l="$label" '$2 == l { if (n++ == 0 || $4 < lo) lo = $4; if ($4 > hi) hi = $4 }
                                   END { printf "%.10g\t%.10g", lo, hi }' "$hist")
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' \
      "$c" "$label" "$scheme" "$cx" "$cv" "$div" "${points:-nan}" \
      "$(kv "$kvp" l1_joint)" "$(kv "$kvp" l1_noise_joint)" "$(kv "$kvp" l1_x)" "$(kv "$kvp" l1_v)" \
      "$(kv "$kvp" ks_x)" "$(kv "$kvp" ks_v)" "$p1" "$p2" "$p3" "$(kv "$kvp" mass_b)" \
      "$mm" "$wall" "${plan:-nan}" "$cpu" "$l1f" >> "$rows"
  done
  {
    echo "elapsed=$(( $(date +%s) - started ))"
    echo "load_end=$(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo '?')"
  } >> "$dir/info"
  [ ! -s "$dir/failed.txt" ]
}

status=0
if [ "$report_only" != 1 ]; then
  for c in "${cases[@]}"; do run_case "$c" || status=1; done
fi

# ---- the report: every case with results ---------------------------------------------------
have=()
for c in c3a c3b c4; do [ -s "$out/$c/rows.tsv" ] && [ -s "$out/$c/info" ] && have+=("$c"); done
[ ${#have[@]} -gt 0 ] || { echo "accuracy: no results in $out to report" >&2; exit 2; }
get() { sed -n "s/^$2=//p" "$out/$1/info" | tail -1; }
files() { local c; for c in "${have[@]}"; do printf '%s\n' "$out/$c/$1"; done; }
pairs_md="$out/pairs.md.tmp"; verdicts="$out/verdicts.tsv.tmp"
: > "$verdicts"
awk -F'\t' -v vf="$verdicts" '
function f(x, d) { if (x == "nan" || x == "") return "-"; return sprintf("%." d "g", x) }
function ks(i) { return (K[i, 12] + 0 > K[i, 13] + 0) ? K[i, 12] : K[i, 13] }
function verdict(s, p,   l, k, lu, ku, e) {
  l = (K[s, 8] + 0 < K[p, 8] + 0); k = (ks(s) + 0 < ks(p) + 0)
  lu = (K[s, 8] + 0 < 1.1 * K[s, 9] && K[p, 8] + 0 < 1.1 * K[p, 9])
  e = 2 * 0.87 / sqrt(NS[K[s, 1]]); ku = (ks(s) + 0 < e && ks(p) + 0 < e)
  if (lu && ku) return "not resolved (L1 and KS within the MC noise)"
  if (lu) return (k ? "spline" : "source") " closer in KS (L1 unresolved)"
  if (ku) return (l ? "spline" : "source") " closer in L1 (KS unresolved)"
  if (l && k) return "**spline closer**"
  if (!l && !k) return "**source closer**"
  return "mixed (" (l ? "spline" : "source") " in L1, " (k ? "spline" : "source") " in KS)"
}
FNR == 1 { next }
FILENAME ~ /ref.tsv$/ { NS[$1] = $2; next }
{ key = $1 SUBSEP $3 SUBSEP $4 SUBSEP $5 SUBSEP $6; id[key] = ++nr; for (j = 1; j <= NF; j++) K[nr, j] = $j
  if ($3 != "spline") { src[++ns] = nr } }
END {
  for (mode = 1; mode <= 2; mode++) {
    if (mode == 1) printf "\n### Equal cells\n\n"; else printf "\n### Equal number of points (spline on twice the cells per axis)\n\n"
    printf "| case | source run | points | L1 | max KS | CPU s | spline run | points | L1 | max KS | CPU s | verdict |\n"
    printf "|---|---|---|---|---|---|---|---|---|---|---|---|\n"
    for (q = 1; q <= ns; q++) {
      p = src[q]
      key = K[p, 1] SUBSEP "spline" SUBSEP (K[p, 4] * mode) SUBSEP (K[p, 5] * mode) SUBSEP K[p, 6]
      if (!(key in id)) continue
      s = id[key]
      v = verdict(s, p)
      printf "| %s | %s %s x %s | %s | %s | %s | %s | spline %s x %s | %s | %s | %s | %s | %s |\n", K[p, 1], K[p, 3], K[p, 4], K[p, 5], \
        K[p, 7], f(K[p, 8], 3), f(ks(p), 2), f(K[p, 22], 3), K[s, 4], K[s, 5], K[s, 7], f(K[s, 8], 3), f(ks(s), 2), \
        f(K[s, 22], 3), v
      gsub(/\*/, "", v)
      printf "%s\t%d\t%s %s x %s vs spline %s x %s\t%s\n", K[p, 1], mode, K[p, 3], K[p, 4], K[p, 5], K[s, 4], K[s, 5], v > vf
    }
  }
}' $(files ref.tsv) $(files rows.tsv) > "$pairs_md"
tmpdoc=$(mktemp "$doc.XXXXXX") || exit 2
{
cat <<EOF
# Accuracy of the path-integration schemes against Monte Carlo

Written by \`scripts/accuracy.sh\` (\`make accuracy\`); do not edit by hand, rerun it. The
runs ($(nproc 2>/dev/null || echo '?') cores, shared with other jobs; load averages at the start and end):
EOF
for c in "${have[@]}"; do
  d=$(get "$c" dirty)
  printf -- '- %s: %s, tree at commit %s%s, %s MC samples, load %s to %s; the case took %s s (with the MC references it computed; cached ones cost nothing).\n' "$c" "$(get "$c" date)" "$(get "$c" commit)" \
    "$([ "${d:-0}" -gt 0 ] && echo " (and $d uncommitted changes)")" "$(awk -F'\t' 'NR == 2 { print $2 }' "$out/$c/ref.tsv")" \
    "$(get "$c" load_start)" "$(get "$c" load_end)" "$(get "$c" elapsed)"
done
for c in "${have[@]}"; do
  [ "$(get "$c" quick)" = 1 ] && { printf '\n**Quick variant (ACCURACY_QUICK=1): short runs on tiny grids; the numbers mean nothing.**\n'; break; }
done
if [ "$N" -ge 10000000 ]; then samples_note=" (these have $N); rerun"; else samples_note="; rerun at 1e7"; fi
cat <<EOF

## Summary (computed from the tables below)

For each case: the verdicts of the spline/source pairs at equal cells and at an equal
number of points (section "Spline against the source scheme"), and the cheapest run
(CPU seconds, one thread) of each scheme that is as close to the reference as it can
tell: joint L1 within 1.25 times the MC noise floor and the larger KS within twice the
reference's KS noise.
EOF
awk -F'\t' -v cases="${have[*]}" '
FNR == 1 && FILENAME !~ /verdicts/ { next }
FILENAME ~ /ref.tsv$/ { NS[$1] = $2; next }
FILENAME ~ /verdicts/ { V[$1, $2] = V[$1, $2] (V[$1, $2] == "" ? "" : "; ") $3 ": " $4; next }
{ ks = ($12 + 0 > $13 + 0) ? $12 : $13; s = ($3 == "spline") ? "spline" : "source"; nm[$1, s] = $3
  if ($8 + 0 <= 1.25 * $9 && ks + 0 <= 2 * 0.87 / sqrt(NS[$1]) && (!(($1, s) in B) || $22 + 0 < B[$1, s] + 0)) {
    B[$1, s] = $22; G[$1, s] = $4 " x " $5 " T/" $6 } }
END {
  nc = split(cases, cs, " ")
  for (k = 1; k <= nc; k++) {
    c = cs[k]
    printf "\n- **%s.** Equal cells: %s. Equal points: %s. At the MC noise:", c, V[c, 1], V[c, 2]
    for (m = 1; m <= 2; m++) {
      s = (m == 1) ? "source" : "spline"
      printf " %s %s%s", nm[c, s], ((c, s) in B) ? sprintf("%.3g s (%s)", B[c, s], G[c, s]) : "no run", (m == 1) ? ";" : ".\n"
    }
  }
}' $(files ref.tsv) "$verdicts" $(files rows.tsv)
cat <<EOF

Where a spline run is not the closer one: on the coarsest grids it has about a quarter
of the source scheme's points (cell corners against 2 x 2 Gauss points per cell; the
equal-points table compares like with like); "mixed" verdicts (spline closer in L1,
farther in KS) come from the spline run's change of mass, which shows in the KS of the
marginals (a deficit or gain d gives KS >= d; column "mass end"). C4's spline runs
keep their mass at the pressed walls through end-cell rows (docs/SPLINE.md, "Walls of the
rattle model", pressed walls); without them they gained 2-14% by 30T, the more the finer
h_v was against h_x.
EOF
cat <<EOF

**Monte Carlo reference.** Per case, \`gearpi mc\` with the sample count above (seed 1)
and \`mc.dt = T/$(get "${have[0]}" mc_div)\`; a second reference (by default a quarter
of the samples; seed 2) measures the noise. The study asks for at least 1e7 samples$samples_note
(about an hour on this shared machine: 8e7 sample-steps per second on two threads;
the references are then cached in \`out/accuracy/mcref/\`) with

    make accuracy                   # ACCURACY_SAMPLES defaults to 1e7
    ACCURACY_SAMPLES=1e7 bash scripts/accuracy.sh build/gearpi
    ACCURACY_SAMPLES=1e7 ACCURACY_CASES=c4 bash scripts/accuracy.sh build/gearpi   # one case

The MC step T/200, not the case files' T/1000, costs a fifth. Its error:
\`tests/test_mc_convergence.c\` (C3a at 6T, 20000 samples, runs that share one Wiener
path, so that their difference is the step's effect alone) finds that halving T/200
moves the mean and covariance by at most 0.053 of their standard errors and the region
masses by 0.26 (T/100: 0.17; T/12.5: 3.3). If that were all bias, it would be 0.05 x
sqrt(N / 20000) standard errors of the moments of an N-sample reference (0.75 at 4e6,
1.2 at 1e7) and an absolute 9e-4 on the region masses (3.7 standard errors at 4e6, 5.8
at 1e7): region-mass differences of that size are not resolved by the reference. The
test covers the piecewise model; C4's impacts are located by the same event code.

**What is measured.** Every PI run starts from the case's initial Gaussian and runs to
the case's comparison time with the case's step (C3: T/12, C4: T/100; one row per case
with half the step), on one thread, with output at every period. All densities are
compared on the same display bins, 0.05 x 0.05 (C3: 100 x 72 bins, C4: 40 x 60), as bin
averages (the MC histogram; the PI density's display frame). Columns:

- **L1**: integral of |p_PI - p_MC| over the joint density, as stored: mass lost from
  the box counts. **floor**: the L1 that the MC standard errors alone give between equal
  densities (\`gearpi compare\`'s "L1 noise floor"). **L1/floor** near 1: the PI error is
  hidden by the MC noise (not resolved).
- **KS x, KS v**: largest difference of the marginal distribution functions. Its MC
  noise is of order 1/sqrt(N), so KS resolves much smaller errors than the joint L1; a
  mass deficit d at the end shows as KS >= d.
- **regions (z)**: C3: PI mass in back contact x < -1, separation |x| < 1, drive
  contact x > 1, and in brackets (PI - MC) / se(MC). C4 has all its mass in |x| <= 1, so
  its regions are the wall layers x < -0.9 and x > 0.9 (from the marginals of x; se
  sqrt(P (1 - P) / N)).
- **mass end [min, max]**: probability in the box at the end, and the least and greatest
  over the outputs at every period (the mass histories are below). The MC samples all
  stay in the box (mass 1).
- **wall, CPU**: seconds of the whole \`gearpi pi\` run on one thread, planning of the
  operators included (**plan**: its wall seconds). The machine was shared: CPU seconds
  are the better guide to cost.
- **L1 fine**: L1 distance to the finest spline run of the case. No MC noise: grid convergence at the same step, not accuracy.
- **points**: the density's points: 4 Gauss points per cell (source schemes) or the
  (cells_x + 1)(cells_v + 1) cell corners (spline).
EOF

awk -F'\t' -v cases="${have[*]}" '
function f(x, d) { if (x == "nan" || x == "") return "-"; return sprintf("%." d "g", x) }
function fx(x, d) { if (x == "nan" || x == "") return "-"; return sprintf("%." d "f", x) }
function z(p, m, s) { if (s == "nan" || s + 0 == 0 || p == "nan") return ""; return sprintf(" (%+.1f)", (p - m) / s) }
FNR == 1 { next }
FILENAME ~ /ref.tsv$/ { R[$1] = $0; next }
FILENAME ~ /rows.tsv$/ { n[$1]++; row[$1, n[$1]] = $0; next }
END {
  nc = split(cases, cs, " ")
  title["c3a"] = "C3a (piecewise backlash, Omega = 0.85, at 40T)"
  title["c3b"] = "C3b (piecewise backlash, Omega = 0.75, two attractors, at 30T)"
  title["c4"]  = "C4 (rattling gear, s = 0.9, at 30T)"
  for (k = 1; k <= nc; k++) {
    c = cs[k]
    printf "\n## %s\n\n", title[c]
    if (!(c in R) || !(c in n)) { printf "No results: the MC reference or every PI run failed.\n"; continue }
    split(R[c], r, "\t")
    split(row[c, 1], a, "\t")
    printf "MC reference: %d samples, wall %s s, CPU %s s; mass in box %s. Regions", r[2], f(r[15], 3), f(r[16], 3), f(r[10], 6)
    if (c == "c4") printf " x < -0.9, |x| <= 0.9, x > 0.9"; else printf " x < -1, |x| < 1, x > 1"
    printf ": %s +- %s, %s +- %s, %s +- %s.\n", f(r[4], 4), f(r[7], 2), f(r[5], 4), f(r[8], 2), f(r[6], 4), f(r[9], 2)
    printf "Noise floor of the joint L1: %s. Second reference (%d samples, seed 2): L1 between the two %s, ", f(a[9], 3), r[3], f(r[11], 3)
    printf "their combined floor %s (ratio %s); KS between them %s (x), %s (v), where 0.87 sqrt(1/N1 + 1/N2) = %s is expected ", \
      f(r[12], 3), (r[12] + 0 > 0) ? sprintf("%.2f", r[11] / r[12]) : "-", f(r[13], 2), f(r[14], 2), f(0.87 * sqrt(1 / r[2] + 1 / r[3]), 2)
    printf "(0.87: the mean of the Kolmogorov distribution). KS noise of this reference alone: 0.87 / sqrt(N) = %s.\n\n", f(0.87 / sqrt(r[2]), 2)
    printf "| scheme | cells | dt | points | L1 | floor | L1/floor | KS x | KS v | regions (z) | mass end [min, max] | wall | plan | CPU | L1 fine |\n"
    printf "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n"
    for (i = 1; i <= n[c]; i++) {
      split(row[c, i], a, "\t")
      reg = f(a[14], 3) z(a[14], r[4], r[7]) ", " f(a[15], 3) z(a[15], r[5], r[8]) ", " f(a[16], 3) z(a[16], r[6], r[9])
      printf "| %s | %s x %s | T/%s | %s | %s | %s | %s | %s | %s | %s | %s [%s, %s] | %s | %s | %s | %s |\n", \
        a[3], a[4], a[5], a[6], a[7], f(a[8], 3), f(a[9], 2), (a[9] + 0 > 0) ? fx(a[8] / a[9], 2) : "-", f(a[12], 2), f(a[13], 2), \
        reg, fx(a[17], 4), fx(a[18], 4), fx(a[19], 4), f(a[20], 3), f(a[21], 3), f(a[22], 3), f(a[23], 2)
    }
    # runs whose mass is off: probability the scheme lost or created inside the box
    m = ""
    for (i = 1; i <= n[c]; i++) {
      split(row[c, i], a, "\t")
      d = a[17] - r[10]
      if (d > 0.01 || d < -0.01) {
        h = (c == "c4") ? sprintf(", h_x/h_v = %.2g", (2 / a[4]) / (3 / a[5])) : ""
        m = m sprintf("%s%s %s x %s T/%s%s: %.4f", (m == "" ? "" : "; "), a[3], a[4], a[5], a[6], h, a[17])
      }
    }
    if (m != "") printf "\nMass at the end more than 0.01 away from the MC mass: %s.\n", m
  }
}' $(files ref.tsv) $(files rows.tsv)

cat <<EOF

## Spline against the source scheme

Pairs of runs with the case's step. "Closer" needs the joint L1 and the larger of the two
KS to agree. A measure is unresolved for a pair when both runs lie within the MC noise:
both L1 below 1.1 times the floor, or both KS below twice the reference's KS noise
0.87 / sqrt(N); then the other measure decides, or neither.
EOF
cat "$pairs_md"

cat <<EOF

## Which scheme reaches an accuracy fastest

For each target, the least CPU time (seconds, one thread) of a run of the scheme that
meets it, with the run's cells; "-": no run of the study meets it. Targets on the joint
L1 are capped below by the MC noise: "L1 <= 1.25 floor" means "as close as this
reference can tell".
EOF
awk -F'\t' -v cases="${have[*]}" '
function best(c, s, t, cpu, cells) { if (!((c, s, t) in B) || cpu + 0 < B[c, s, t] + 0) { B[c, s, t] = cpu; G[c, s, t] = cells } }
FNR == 1 { next }
{ c = $1; s = ($3 == "spline") ? "spline" : "source"; ks = ($12 + 0 > $13 + 0) ? $12 : $13; cells = $4 " x " $5
  nt = split("0.5 0.2 0.1 0.05 0.02", L, " "); nk = split("0.03 0.01 0.003 0.001", KS, " ")
  for (i = 1; i <= nt; i++) if ($8 + 0 <= L[i]) best(c, s, "L1 <= " L[i], $22, cells)
  if ($8 + 0 <= 1.25 * $9) best(c, s, "L1 <= 1.25 floor", $22, cells)
  for (i = 1; i <= nk; i++) if (ks + 0 <= KS[i]) best(c, s, "max KS <= " KS[i], $22, cells)
  name[c, s] = $3 }
END {
  nt = split("L1 <= 0.5;L1 <= 0.2;L1 <= 0.1;L1 <= 0.05;L1 <= 0.02;L1 <= 1.25 floor;max KS <= 0.03;max KS <= 0.01;max KS <= 0.003;max KS <= 0.001", T, ";")
  nc = split(cases, cs, " ")
  printf "\n| target |"
  for (k = 1; k <= nc; k++) printf " %s %s | %s spline |", cs[k], name[cs[k], "source"], cs[k]
  printf "\n|---|"; for (k = 1; k <= nc; k++) printf "---|---|"; printf "\n"
  for (i = 1; i <= nt; i++) {
    printf "| %s |", T[i]
    for (k = 1; k <= nc; k++) for (m = 1; m <= 2; m++) {
      s = (m == 1) ? "source" : "spline"
      if ((cs[k], s, T[i]) in B) printf " %.3g s (%s) |", B[cs[k], s, T[i]], G[cs[k], s, T[i]]; else printf " - |"
    }
    printf "\n"
  }
}' $(files rows.tsv)

cat <<EOF

## Mass histories

Probability in the box after every fifth period (every period for short runs) and at
the end, from the output at every period (\`gearpi export RESULT --what moments\`).
EOF
awk -F'\t' '
FNR == 1 { next }
{ k = $1 SUBSEP $2; if (!(k in seen)) { seen[k] = 1; ord[++n] = k; cas[n] = $1; lab[n] = $2 }
  m[k, $3] = $4; if ($3 + 0 > last[$1] + 0) last[$1] = $3 }
function cols(cc, step,   p, s) { s = ""; for (p = step; p <= last[cc]; p += step) s = s " " p; if (last[cc] % step) s = s " " last[cc]; return s }
END {
  for (c = 1; c <= n; c++) if (c == 1 || cas[c] != cas[c - 1]) {
    cc = cas[c]; step = (last[cc] >= 10) ? 5 : 1; np = split(cols(cc, step), P, " ")
    printf "\n%s:\n\n| run |", cc
    for (j = 1; j <= np; j++) printf " %dT |", P[j]
    printf "\n|---|"; for (j = 1; j <= np; j++) printf "---|"; printf "\n"
    for (d = c; d <= n && cas[d] == cc; d++) {
      printf "| %s |", lab[d]
      for (j = 1; j <= np; j++) printf " %s |", ((ord[d], P[j]) in m) ? sprintf("%.4f", m[ord[d], P[j]]) : "-"
      printf "\n"
    }
  }
}' $(files mass.tsv)

if cat $(files failed.txt) 2>/dev/null | grep -q .; then
  printf '\n## Failed steps\n\n'
  for c in "${have[@]}"; do sed "s/^/- $c: /" "$out/$c/failed.txt" 2>/dev/null; done
fi
cat <<EOF

## Files

Per case, \`out/accuracy/CASE/\` holds the PI results, their messages and times, the
commands with their output (\`log.txt\`) and the tables as TSV (\`rows.tsv\`, \`ref.tsv\`,
\`mass.tsv\`). The MC references in \`out/accuracy/mcref/\` are reused by later runs with
the same samples, seed, step, bins and end time (delete them after a change of the MC
code). \`ACCURACY_REPORT_ONLY=1\` rewrites this report from those files.
EOF
} > "$tmpdoc"
mv "$tmpdoc" "$doc"
rm -f "$pairs_md" "$verdicts"
echo "accuracy: wrote $doc" >&2
exit $status
