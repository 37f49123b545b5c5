#!/usr/bin/env bash
# gearpi pi --steady stopped and resumed: the checkpoint carries what the steady-state solve
# found (docs/FORMAT.md, "Checkpoints"), so the resumed result has the same steady_* and
# quasi-stationary qs_* attributes (values to the last bit) and the same tables as a run
# never stopped, and its summary prints the solve's figures as found before the resume.
# C4 with the first impact on x = -1 (examples/c4-first-impact.ini) on 20 x 30 cells: the
# quasi-stationary start. A checkpoint of a run without --steady (a file without those
# attributes, as older checkpoints are) still resumes, to a result without them.
# The attributes are read by tests/steady_attrs.c (HDF5 C API), built here.
set -u
: "${GEARPI:?}" "${GP_SOURCE_DIR:?}" "${GP_BUILD_DIR:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_steady_resume.XXXXXX"
tmp=$work
CASE="$GP_SOURCE_DIR/examples/c4-first-impact.ini"

# shellcheck disable=SC2046
"${CC:-cc}" -std=c11 -O2 -Wall -Wextra -Werror -o "$tmp/steady_attrs" \
  "$GP_SOURCE_DIR/tests/steady_attrs.c" $(pkg-config --cflags --libs hdf5) ||
  { echo "cannot build steady_attrs" >&2; exit 1; }

same_tables() {
  local a=$1 b=$2
  shift 2
  for t in "$@"; do
    for what in joint native; do
      cmp -s <("$GEARPI" export "$a" --what $what --time "$t") \
        <("$GEARPI" export "$b" --what $what --time "$t") || { echo "$what at $t"; return 1; }
    done
  done
  for what in moments regions survival reliability; do
    cmp -s <("$GEARPI" export "$a" --what $what) <("$GEARPI" export "$b" --what $what) ||
      { echo "$what"; return 1; }
  done
  return 0
}

# stopped_run TAG [OPTION...]: gearpi pi on C4 (20 x 30 cells) with OPTIONs for 20, 80 or 320
# periods until SIGINT at its first checkpoint $tmp/TAG.ckpt stops it (a run that ends first
# is made longer); leaves its arguments in RUN and its exit status in rc, stderr in
# $tmp/TAG.int.err.
stopped_run() {
  local tag=$1
  shift
  rc=finished
  for periods in 20 80 320; do
    RUN=(--set grid.x=-1,1,20 --set grid.v=-1.5,1.5,30 --set "time.end=${periods}T"
         --set "time.output=T,${periods}T" "$@" --threads 2)
    rm -f "$tmp/$tag.ckpt" "$tmp/$tag.h5"
    rc=$(gp_interrupt "$tmp/$tag.ckpt" INT "$GEARPI" pi "$CASE" -o "$tmp/$tag.h5" "${RUN[@]}" -q \
      --checkpoint "$tmp/$tag.ckpt" --checkpoint-every 1 2>"$tmp/$tag.int.err")
    [ "$rc" = 0 ] || break
  done
}

# ---- a --steady run, stopped after its first checkpoint, resumed -----------------------
stopped_run s --steady
ARGS=("${RUN[@]}")
[ "$rc" = 130 ] && ok || bad "--steady run stopped by SIGINT: exit $rc (want 130): $(cat "$tmp/s.int.err")"
[ -s "$tmp/s.ckpt" ] && ok || bad "no checkpoint after SIGINT"
grep -qa "qs_survival_ratio" "$tmp/s.ckpt" && ok || bad "the checkpoint lacks the steady state's figures"

"$GEARPI" pi "$CASE" -o "$tmp/r.h5" "${ARGS[@]}" --resume "$tmp/s.ckpt" 2>"$tmp/resume.err" &&
  ok || bad "resume failed: $(cat "$tmp/resume.err")"
"$GEARPI" pi "$CASE" -o "$tmp/full.h5" "${ARGS[@]}" 2>"$tmp/full.err" && ok ||
  bad "reference run: $(cat "$tmp/full.err")"
"$tmp/steady_attrs" "$tmp/full.h5" >"$tmp/full.attrs" && ok || bad "reading the reference's attributes"
"$tmp/steady_attrs" "$tmp/r.h5" >"$tmp/r.attrs" && ok || bad "reading the resumed result's attributes"
for a in steady steady_lambda1 steady_lambda2_re steady_gap steady_residual steady_applications \
  quasi_stationary qs_survival_ratio qs_escape_rate qs_mean_first_passage qs_mean_periods; do
  grep -q "^$a " "$tmp/full.attrs" && ok || bad "the reference lacks $a: $(cat "$tmp/full.attrs")"
done
cmp -s "$tmp/full.attrs" "$tmp/r.attrs" && ok ||
  bad "steady attributes differ after the resume: $(diff "$tmp/full.attrs" "$tmp/r.attrs")"
diff=$(same_tables "$tmp/full.h5" "$tmp/r.h5" T "${periods}T") && ok ||
  bad "the resumed result's tables differ ($diff)"
grep -q "found before the resume" "$tmp/resume.err" && ok ||
  bad "the resumed summary does not say where its steady state came from: $(cat "$tmp/resume.err")"
for word in lambda_1 survival residual applications; do
  a=$(awk -v w="$word" '$1 == w { print $2; exit }' "$tmp/full.err")
  b=$(awk -v w="$word" '$1 == w { print $2; exit }' "$tmp/resume.err")
  [ -n "$a" ] && [ "$a" = "$b" ] && ok || bad "$word: $a in the reference, $b after the resume"
done

# ---- a fall-back (gap_min = 1): the result's warning is the same after a resume --------
stopped_run f --set pi.steady_gap_min=1 --steady
FB=("${RUN[@]}")
[ "$rc" = 130 ] && ok || bad "fall-back run stopped by SIGINT: exit $rc: $(cat "$tmp/f.int.err")"
"$GEARPI" pi "$CASE" -o "$tmp/f.h5" "${FB[@]}" --resume "$tmp/f.ckpt" -q 2>"$tmp/fresume.err" &&
  ok || bad "fall-back resume failed: $(cat "$tmp/fresume.err")"
"$GEARPI" pi "$CASE" -o "$tmp/ffull.h5" "${FB[@]}" -q 2>"$tmp/ffull.err" && ok ||
  bad "fall-back reference run: $(cat "$tmp/ffull.err")"
wa=$(grep "warning: steady" "$tmp/ffull.err")
wb=$(grep "warning: steady" "$tmp/fresume.err")
[ -n "$wa" ] && ok || bad "no steady-state warning for a fall-back: $(cat "$tmp/ffull.err")"
[ "$wa" = "$wb" ] && ok || bad "the warnings differ after the resume: '$wa' against '$wb'"

# ---- a checkpoint without the steady figures (a run without --steady) ------------------
stopped_run p
PLAIN=("${RUN[@]}")
[ "$rc" = 130 ] && ok || bad "plain run stopped by SIGINT: exit $rc: $(cat "$tmp/p.int.err")"
grep -qa "steady_lambda1" "$tmp/p.ckpt" && bad "steady figures in a plain run's checkpoint" || ok
"$GEARPI" pi "$CASE" -o "$tmp/p.h5" "${PLAIN[@]}" --resume "$tmp/p.ckpt" -q 2>"$tmp/presume.err" &&
  ok || bad "plain resume failed: $(cat "$tmp/presume.err")"
[ -z "$("$tmp/steady_attrs" "$tmp/p.h5")" ] && ok || bad "steady attributes in a plain resumed run"

echo "cli_steady_resume: $checks checks, $fails failed"
[ $fails -eq 0 ]
