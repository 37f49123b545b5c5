#!/usr/bin/env bash
# gearpi mc --checkpoint keeps the reliability counts and the first passage: a run of C3a with
# [reliability] absorb = u<0.5 (a region in the gap, entered after a separation: many
# samples absorbed within 2T), stopped by SIGTERM at its first checkpoint and resumed, writes
# the same reliability table (rates, speeds, standard errors), period average, impact-speed
# densities and survival as a run never stopped, byte for byte (exported with 17 digits).
set -u
: "${GEARPI:?}" "${GP_SOURCE_DIR:?}" "${GP_BUILD_DIR:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_checkpoint_reliability.XXXXXX"
tmp=$work
CASE="$GP_SOURCE_DIR/examples/c3a.ini"

rc=finished
for blocks in 200 800 3200; do
  MC=(--set mc.samples=$((blocks * 1024)) --set time.end=2T --set "time.output=T,2T"
      --set mc.dt=T/100 --set "reliability.absorb=u<0.5")
  rm -f "$tmp/mc.ckpt" "$tmp/m.h5"
  rc=$(gp_interrupt "$tmp/mc.ckpt" TERM "$GEARPI" mc "$CASE" -o "$tmp/m.h5" "${MC[@]}" -q \
    --threads 2 --checkpoint "$tmp/mc.ckpt" --checkpoint-every 10 2>"$tmp/term.err")
  [ "$rc" = 0 ] || break
done
[ "$rc" = 143 ] && ok || bad "mc stopped by SIGTERM: exit $rc (want 143): $(cat "$tmp/term.err")"
"$GEARPI" mc "$CASE" -o "$tmp/m.h5" "${MC[@]}" --threads 1 --resume "$tmp/mc.ckpt" 2>"$tmp/resume.err" &&
  ok || bad "mc resume failed: $(cat "$tmp/resume.err")"
grep -q "no reliability" "$tmp/resume.err" && bad "the resumed run says it has no counts" || ok
grep -q "back impact" "$tmp/resume.err" && grep -q "first passage into x<0.5" "$tmp/resume.err" &&
  ok || bad "the resumed run's summary lacks the counts: $(cat "$tmp/resume.err")"
"$GEARPI" mc "$CASE" -o "$tmp/full.h5" "${MC[@]}" -q 2>/dev/null && ok || bad "mc reference run"
for what in reliability reliability-period survival; do
  cmp -s <("$GEARPI" export "$tmp/full.h5" --what $what --se) \
    <("$GEARPI" export "$tmp/m.h5" --what $what --se) && ok || bad "$what differs after the resume"
done
for t in T 2T; do
  cmp -s <("$GEARPI" export "$tmp/full.h5" --what impact-speed --time $t) \
    <("$GEARPI" export "$tmp/m.h5" --what impact-speed --time $t) && ok ||
    bad "impact-speed at $t differs after the resume"
done
s=$("$GEARPI" export "$tmp/full.h5" --what survival | tail -1 | cut -d, -f2)
awk -v s="$s" 'BEGIN { exit !(s > 0 && s < 0.95) }' && ok || bad "survival at 2T is $s: no absorption to compare"

echo "cli_checkpoint_reliability: $checks checks, $fails failed"
[ $fails -eq 0 ]
