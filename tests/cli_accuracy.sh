#!/usr/bin/env bash
# The reduced variant of scripts/accuracy.sh (ACCURACY_QUICK=1: short runs, tiny grids,
# a few thousand MC samples): it must finish without a failed step and write a report
# with one row per run of the study. Checked against independent computations: the point
# counts of the rows from the cell counts (4 Gauss points per cell, or the cell corners),
# one joint L1 from the exported densities of the two results (integral of |pA - pB| by
# awk), a mass at the end from `gearpi export --what moments`, the pairing of the
# equal-cells and equal-points tables; the second MC reference (another seed) lies at a
# distance comparable to the combined noise floor. A second run of one case reuses its
# cached MC references (files untouched) and leaves the other cases' sections as they
# were, and ACCURACY_REPORT_ONLY=1 rewrites the same report without running anything.
set -u
: "${GEARPI:?}" "${GP_BUILD_DIR:?}" "${GP_SOURCE_DIR:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_accuracy.XXXXXX"
tmp=$work
out="$tmp/out"
doc="$tmp/ACCURACY.md"
script="$GP_SOURCE_DIR/scripts/accuracy.sh"

start=$(date +%s)
ACCURACY_QUICK=1 ACCURACY_OUT="$out" ACCURACY_DOC="$doc" bash "$script" "$GEARPI" > "$tmp/stdout" 2> "$tmp/stderr"
rc=$?
echo "accuracy quick: $(( $(date +%s) - start )) s"
if [ $rc -eq 0 ]; then ok; else bad "accuracy.sh exit $rc: $(tail -5 "$tmp/stderr")"; fi
[ -s "$out/failed.txt" ] && bad "failed steps: $(tr '\n' ';' < "$out/failed.txt")" || ok
[ -s "$doc" ] && ok || { bad "no report"; exit 1; }

# every run of the quick study has its row (6 per case) in its case's table
rows=$(grep -cE '^\| (closed-form|degenerate|spline) \| [0-9]+ x [0-9]+ \| T/' "$doc")
[ "$rows" -eq 18 ] && ok || bad "report has $rows run rows, expected 18"
for h in '## Summary' '## C3a' '## C3b' '## C4' '### Equal cells' '### Equal number of points' \
         '## Which scheme reaches an accuracy fastest' '## Mass histories'; do
  grep -q "^$h" "$doc" && ok || bad "report lacks the section '$h'"
done

# points from the cell counts; distances not negative, L1/floor that quotient (to the
# rounding of the shown numbers). No upper bounds: a source scheme's display density can
# be negative between its Gauss points, and the mass can exceed 1 on a bad grid.
while IFS='|' read -r _ scheme cells dt points l1 floor ratio ksx ksv regions mass _; do
  scheme=$(echo $scheme); read -r cx _ cv <<< "$cells"
  if [ "$scheme" = spline ]; then want=$(( (cx + 1) * (cv + 1) )); else want=$(( 4 * cx * cv )); fi
  [ "$(echo $points)" -eq "$want" ] && ok || bad "$scheme $cells: $points points, expected $want"
  m=$(echo "$mass" | awk '{ print $1 }')
  awk -v l="$l1" -v f="$floor" -v r="$ratio" -v a="$ksx" -v b="$ksv" -v m="$m" 'BEGIN {
      exit !(l >= 0 && f > 0 && a >= 0 && b >= 0 && m >= 0 && (r - l / f) ^ 2 < (0.05 * r + 0.01) ^ 2) }' && ok ||
    bad "$scheme $cells: out of range: L1 $l1 floor $floor ratio $ratio KS $ksx $ksv mass $m"
done < <(grep -E '^\| (closed-form|degenerate|spline) \| [0-9]+ x [0-9]+ \| T/' "$doc")

# one joint L1 recomputed from the exported densities (same display bins: dx dv = 0.05^2)
res="$out/c3a/closed-form-20x16-T12.h5"
ref=$(ls "$out"/mcref/c3a-n*-seed1-*.h5 2>/dev/null | head -1)
if [ -s "$res" ] && [ -n "$ref" ]; then
  "$GEARPI" export "$ref" --what joint --time 4T > "$tmp/a.csv" && "$GEARPI" export "$res" --what joint --time 4T > "$tmp/b.csv"
  mine=$(paste -d, "$tmp/a.csv" "$tmp/b.csv" | awk -F, 'NR > 1 { if ($1 != $4 || $2 != $5) bad = 1; d = $3 - $6; s += (d < 0 ? -d : d) }
                                                      END { if (bad || NR != 7201) print "nan"; else printf "%.17g", s * 0.05 * 0.05 }')
  theirs=$(awk -F'\t' '$2 == "closed-form-20x16-T12" { print $8 }' "$out/c3a/rows.tsv")
  awk -v a="$mine" -v b="$theirs" 'BEGIN { d = a - b; exit !(a == a + 0 && b > 0 && (d < 0 ? -d : d) <= 1e-9 * b) }' && ok ||
    bad "joint L1 of c3a closed-form 20 x 16: report $theirs, from the exported densities $mine"
  shown=$(grep -E '^\| closed-form \| 20 x 16 \|' "$doc" | head -1 | awk -F'|' '{ print $6 }')
  [ "$(echo $shown)" = "$(awk -v b="$theirs" 'BEGIN { printf "%.3g", b }')" ] && ok || bad "L1 shown as $shown, is $theirs"
  # the mass at the end against the result's own moments (first C3a table: 4 decimals)
  m_res=$("$GEARPI" export "$res" --what moments | tail -1 | awk -F, '{ printf "%.4f", $2 }')
  m_doc=$(grep -E '^\| closed-form \| 20 x 16 \|' "$doc" | head -1 | awk -F'|' '{ split($12, a, " "); print a[1] }')
  [ "$m_res" = "$m_doc" ] && ok || bad "mass at the end: report $m_doc, result $m_res"
else
  bad "missing result $res or reference"
fi

# the second reference: its L1 to the first is of the size of their combined floor
while IFS=$'\t' read -r c _ _ _ _ _ _ _ _ _ l1s fls _; do
  [ "$c" = case ] && continue
  awk -v l="$l1s" -v f="$fls" 'BEGIN { exit !(f > 0 && l > 0.6 * f && l < 1.6 * f) }' && ok ||
    bad "$c: L1 between the two references $l1s, combined floor $fls"
done < <(cat "$out"/c3a/ref.tsv "$out"/c3b/ref.tsv "$out"/c4/ref.tsv)

# pairs: equal cells, then spline on twice the cells per axis
for mode in 1 2; do
  if [ $mode = 1 ]; then hdr='### Equal cells'; else hdr='### Equal number of points'; fi
  pairs=$(awk -v h="$hdr" 'index($0, h) == 1 { on = 1; next } on && /^###|^## / { on = 0 } on && /^\| c[34]/' "$doc")
  [ "$(printf '%s\n' "$pairs" | grep -c .)" -eq 6 ] && ok || bad "$hdr: $(printf '%s\n' "$pairs" | grep -c .) pairs, expected 6"
  printf '%s\n' "$pairs" | awk -F'|' -v m=$mode '{ split($3, s, " "); split($8, p, " ")
      if (!(p[2] == m * s[2] && p[4] == m * s[4] && p[1] == "spline")) { print; bad = 1 } } END { exit bad }' > "$tmp/badpairs" && ok ||
    bad "$hdr: mismatched pairs: $(cat "$tmp/badpairs")"
done

# a second run of C4 alone: the cached references are reused untouched
cp "$doc" "$tmp/doc1"
sums=$(cd "$out/mcref" && md5sum c4-*.h5 && stat -c '%Y %n' c4-*.h5)
ACCURACY_QUICK=1 ACCURACY_CASES=c4 ACCURACY_OUT="$out" ACCURACY_DOC="$doc" bash "$script" "$GEARPI" > "$tmp/stdout2" 2> "$tmp/stderr2"
rc=$?
[ $rc -eq 0 ] && ok || bad "second run exit $rc: $(tail -5 "$tmp/stderr2")"
[ "$sums" = "$(cd "$out/mcref" && md5sum c4-*.h5 && stat -c '%Y %n' c4-*.h5)" ] && ok || bad "C4 references changed on the second run"
[ "$(grep -c '^(cached: ' "$out/c4/log.txt")" -eq 2 ] && ok || bad "the second run did not report 2 cached references"
grep -q 'MC reference' "$tmp/stderr2" && bad "the second run computed a reference again" || ok
# the report keeps the cases that were not rerun, unchanged
[ "$(grep -cE '^\| (closed-form|degenerate|spline) \| [0-9]+ x [0-9]+ \| T/' "$doc")" -eq 18 ] && ok || bad "report after the C4 run: wrong row count"
section() { awk -v h="$1" 'index($0, h) == 1 { on = 1; print; next } on && /^## / { on = 0 } on' "$2"; }
[ -n "$(section '## C3a' "$doc")" ] && [ "$(section '## C3a' "$doc")" = "$(section '## C3a' "$tmp/doc1")" ] && ok ||
  bad "the C3a section changed on a run of C4 alone"
cp "$doc" "$tmp/doc2"
ACCURACY_QUICK=1 ACCURACY_CASES=c4 ACCURACY_REPORT_ONLY=1 ACCURACY_OUT="$out" ACCURACY_DOC="$doc" bash "$script" "$GEARPI" \
  > /dev/null 2> "$tmp/stderr3" && ok || bad "report-only run failed: $(cat "$tmp/stderr3")"
cmp -s "$doc" "$tmp/doc2" && ok || bad "ACCURACY_REPORT_ONLY=1 wrote a different report"
ACCURACY_CASES=c5 ACCURACY_OUT="$out" ACCURACY_DOC="$doc" bash "$script" "$GEARPI" > /dev/null 2>&1
[ $? -eq 2 ] && ok || bad "an unknown case is not refused with status 2"

echo "cli_accuracy: $checks checks, $fails failed"
[ $fails -eq 0 ]
