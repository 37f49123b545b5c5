#!/usr/bin/env bash
# Checkpoints of gearpi pi and mc (docs/ROBUSTNESS.md). A run started in the background with
# --checkpoint is stopped by SIGINT (pi) or SIGTERM (mc) once its first checkpoint has
# appeared: it exits with 128 + the signal, says where the checkpoint is, and writes no
# result. Before the resume, a checkpoint of another case (one --set differs) or given to
# the other command is refused, naming the difference, and the checkpoint is kept. The
# resumed run writes a result whose exported tables (densities, marginals, moments,
# regions, with the MC standard errors) are byte for byte those of a run never stopped,
# and removes the checkpoint. Usage errors: --checkpoint-every without --checkpoint, a
# missing --resume file.
set -u
: "${GEARPI:?}" "${GP_SOURCE_DIR:?}" "${GP_BUILD_DIR:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_checkpoint.XXXXXX"
tmp=$work
CASE="$GP_SOURCE_DIR/examples/c3a.ini"

# Compare the tables of two results byte for byte.
same_tables() {
  local a=$1 b=$2 se=$3
  shift 3
  for t in "$@"; do
    for what in joint marginal-x marginal-v; do
      cmp -s <("$GEARPI" export "$a" --what $what --time "$t" $se) \
        <("$GEARPI" export "$b" --what $what --time "$t" $se) || { echo "$what at $t"; return 1; }
    done
  done
  for what in moments regions; do
    cmp -s <("$GEARPI" export "$a" --what $what $se) <("$GEARPI" export "$b" --what $what $se) ||
      { echo "$what"; return 1; }
  done
  return 0
}

# ---- path integration, SIGINT -----------------------------------------------------------
# 25 x 18 cells, closed-form scheme, dt = T/12: about 25 microseconds a step; the run is
# made longer (more periods) until it is still running at its first checkpoint.
rc=finished
for periods in 400 1600 6400; do
  PI=(--set grid.x=-1.8,3.2,25 --set grid.v=-1.8,1.8,18 --set "time.end=${periods}T"
      --set "time.output=T,$((periods / 2))T,${periods}T")
  rm -f "$tmp/pi.ckpt" "$tmp/r.h5"
  rc=$(gp_interrupt "$tmp/pi.ckpt" INT "$GEARPI" pi "$CASE" -o "$tmp/r.h5" "${PI[@]}" -q \
    --threads 2 --checkpoint "$tmp/pi.ckpt" --checkpoint-every 100 2>"$tmp/int.err")
  [ "$rc" = 0 ] || break
done
[ "$rc" = 130 ] && ok || bad "pi stopped by SIGINT: exit $rc (want 130): $(cat "$tmp/int.err")"
[ -e "$tmp/r.h5" ] && bad "pi wrote a result when stopped" || ok
[ -s "$tmp/pi.ckpt" ] && ok || bad "pi: no checkpoint after SIGINT"
grep -q "SIGINT" "$tmp/int.err" && grep -q -- "--resume $tmp/pi.ckpt" "$tmp/int.err" && ok ||
  bad "pi: the message does not say how to resume: $(cat "$tmp/int.err")"
ls "$tmp" | grep -q "tmp\." && bad "temporary left behind: $(ls "$tmp")" || ok

# refusals, and the checkpoint stays
"$GEARPI" pi "$CASE" -o "$tmp/x.h5" "${PI[@]}" --set noise.S0=0.001 --resume "$tmp/pi.ckpt" \
  -q 2>"$tmp/case.err"
[ $? -eq 1 ] && grep -q "another case" "$tmp/case.err" && grep -q "S0" "$tmp/case.err" && ok ||
  bad "pi: checkpoint of another case: $(cat "$tmp/case.err")"
"$GEARPI" mc "$CASE" -o "$tmp/x.h5" "${PI[@]}" --resume "$tmp/pi.ckpt" -q 2>"$tmp/kind.err"
[ $? -eq 1 ] && grep -q "path integration" "$tmp/kind.err" && ok ||
  bad "mc given a pi checkpoint: $(cat "$tmp/kind.err")"
[ -e "$tmp/x.h5" ] && bad "a refused resume wrote a result" || ok
[ -s "$tmp/pi.ckpt" ] && ok || bad "a refused resume removed the checkpoint"

# resume (1 thread: the result does not depend on it) and compare with a run never stopped
"$GEARPI" pi "$CASE" -o "$tmp/r.h5" "${PI[@]}" --threads 1 --resume "$tmp/pi.ckpt" -q \
  2>"$tmp/resume.err" && ok || bad "pi resume failed: $(cat "$tmp/resume.err")"
[ -e "$tmp/pi.ckpt" ] && bad "pi: checkpoint left after the run completed" || ok
"$GEARPI" pi "$CASE" -o "$tmp/full.h5" "${PI[@]}" -q 2>/dev/null && ok || bad "pi reference run"
diff=$(same_tables "$tmp/full.h5" "$tmp/r.h5" "" T "$((periods / 2))T" "${periods}T") && ok ||
  bad "pi: resumed result differs from the uninterrupted one ($diff)"
cmp -s <("$GEARPI" export "$tmp/full.h5" --what native --time "${periods}T") \
  <("$GEARPI" export "$tmp/r.h5" --what native --time "${periods}T") && ok ||
  bad "pi: native densities differ"
"$GEARPI" compare "$tmp/full.h5" "$tmp/r.h5" >"$tmp/cmp.out" 2>&1 && ok || bad "compare failed"
awk '$1 == "L1" && ($2 != 0 || $3 != 0 || $4 != 0) { bad = 1 } END { exit bad }' "$tmp/cmp.out" &&
  ok || bad "pi: compare finds a distance: $(cat "$tmp/cmp.out")"

# ---- Monte Carlo, SIGTERM ---------------------------------------------------------------
rc=finished
for blocks in 200 800 3200; do
  MC=(--set mc.samples=$((blocks * 1024)) --set time.end=2T --set "time.output=T,2T"
      --set mc.dt=T/100)
  rm -f "$tmp/mc.ckpt" "$tmp/m.h5"
  rc=$(gp_interrupt "$tmp/mc.ckpt" TERM "$GEARPI" mc "$CASE" -o "$tmp/m.h5" "${MC[@]}" -q \
    --threads 2 --checkpoint "$tmp/mc.ckpt" --checkpoint-every 10 2>"$tmp/term.err")
  [ "$rc" = 0 ] || break
done
[ "$rc" = 143 ] && ok || bad "mc stopped by SIGTERM: exit $rc (want 143): $(cat "$tmp/term.err")"
[ -e "$tmp/m.h5" ] && bad "mc wrote a result when stopped" || ok
grep -q "SIGTERM" "$tmp/term.err" && grep -q "blocks written" "$tmp/term.err" && ok ||
  bad "mc: message: $(cat "$tmp/term.err")"
"$GEARPI" mc "$CASE" -o "$tmp/x.h5" "${MC[@]}" --set mc.seed=2 --resume "$tmp/mc.ckpt" -q \
  2>"$tmp/case.err"
[ $? -eq 1 ] && grep -q "another case" "$tmp/case.err" && grep -q "seed" "$tmp/case.err" && ok ||
  bad "mc: checkpoint of another seed: $(cat "$tmp/case.err")"
"$GEARPI" pi "$CASE" -o "$tmp/x.h5" "${MC[@]}" --resume "$tmp/mc.ckpt" -q 2>"$tmp/kind.err"
[ $? -eq 1 ] && grep -q "Monte Carlo" "$tmp/kind.err" && ok ||
  bad "pi given an mc checkpoint: $(cat "$tmp/kind.err")"
"$GEARPI" mc "$CASE" -o "$tmp/m.h5" "${MC[@]}" --threads 1 --resume "$tmp/mc.ckpt" -q \
  2>"$tmp/resume.err" && ok || bad "mc resume failed: $(cat "$tmp/resume.err")"
[ -e "$tmp/mc.ckpt" ] && bad "mc: checkpoint left after the run completed" || ok
"$GEARPI" mc "$CASE" -o "$tmp/mfull.h5" "${MC[@]}" -q 2>/dev/null && ok || bad "mc reference run"
diff=$(same_tables "$tmp/mfull.h5" "$tmp/m.h5" --se T 2T) && ok ||
  bad "mc: resumed result differs from the uninterrupted one ($diff)"

# ---- usage ------------------------------------------------------------------------------
"$GEARPI" pi "$CASE" -o "$tmp/x.h5" --checkpoint-every 5 2>/dev/null
[ $? -eq 2 ] && ok || bad "--checkpoint-every without --checkpoint: exit 2"
"$GEARPI" mc "$CASE" -o "$tmp/x.h5" --checkpoint-every 0 --checkpoint "$tmp/c" 2>/dev/null
[ $? -eq 2 ] && ok || bad "--checkpoint-every 0: exit 2"
"$GEARPI" pi "$CASE" -o "$tmp/x.h5" "${PI[@]}" --resume "$tmp/none.ckpt" 2>"$tmp/none.err"
[ $? -eq 1 ] && grep -q "none.ckpt" "$tmp/none.err" && ok || bad "missing --resume file: $(cat "$tmp/none.err")"
[ -e "$tmp/x.h5" ] && bad "a failed resume wrote a result" || ok

echo "cli_checkpoint: $checks checks, $fails failed"
[ $fails -eq 0 ]
