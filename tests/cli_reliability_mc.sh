#!/usr/bin/env bash
# gearpi mc, reliability counts and first passage through the command line (the numbers
# themselves are checked in test_reliability_mc.c): a small C3-like run from the gap
# (20000 samples, 3T at T/240) exports per-output rates with standard errors; the default
# counting window is T/100 (the same rates as mc.rate_window = T/100, others with T/6); with [reliability] absorb = x<-1 the survival has one row per PI step,
# starts at 1, never rises, adds up with the first-passage density to 1, no sample is left
# in x < -1 at the outputs, and the survival is the same for 1 and 2 threads; a
# checkpointed run counts and absorbs as one without checkpoints (the stop and resume
# itself: cli_checkpoint_reliability.sh).
set -u
: "${GEARPI:?}" "${GP_SOURCE_DIR:?}" "${GP_BUILD_DIR:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_reliability_mc.XXXXXX"
tmp=$work
CASE="$GP_SOURCE_DIR/examples/c3a.ini"
SMALL=(--set grid.x=-1.8,3.2,25 --set grid.v=-1.8,1.8,18 --set time.end=3T --set "time.output=2T,3T"
       --set mc.samples=20000 --set mc.dt=T/240 --set "initial.mean=0,-0.6")

"$GEARPI" mc --help | grep -q "rate_window" && ok || bad "--help does not mention rate_window"

"$GEARPI" mc "$CASE" -o "$tmp/a.h5" "${SMALL[@]}" -q 2>"$tmp/a.err" && ok || bad "run: $(cat "$tmp/a.err")"
rel=$("$GEARPI" export "$tmp/a.h5" --what reliability --se 2>&1) && ok || bad "export reliability: $rel"
[ "$(echo "$rel" | wc -l)" = 3 ] && ok || bad "two output times expected: $rel"
# t, 3 regions, sep, recontact, back, mean back speed, walls ..., then the standard errors
echo "$rel" | head -1 | grep -q "rate_separation" && ok || bad "header: $(echo "$rel" | head -1)"
echo "$rel" | awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i }
  NR > 1 { if (!($(c["rate_separation"]) >= 0 && $(c["rate_recontact"]) > 0 &&
                 $(c["rate_recontact_se"]) > 0 && $(c["rate_wall_lo"]) == 0)) bad = 1 }
  END { exit bad }' && ok || bad "rates not positive with errors: $rel"
per=$("$GEARPI" export "$tmp/a.h5" --what reliability-period 2>&1) && ok || bad "period: $per"

"$GEARPI" mc "$CASE" -o "$tmp/w12.h5" "${SMALL[@]}" --set mc.rate_window=T/100 2>/dev/null && ok ||
  bad "run with rate_window"
"$GEARPI" mc "$CASE" -o "$tmp/w6.h5" "${SMALL[@]}" --set mc.rate_window=T/6 2>/dev/null && ok ||
  bad "run with rate_window T/6"
[ "$rel" = "$("$GEARPI" export "$tmp/w12.h5" --what reliability --se)" ] && ok ||
  bad "the default window is not T/100"
[ "$rel" != "$("$GEARPI" export "$tmp/w6.h5" --what reliability --se)" ] && ok ||
  bad "a window of T/6 gives the same rates"
"$GEARPI" mc "$CASE" -o "$tmp/x.h5" "${SMALL[@]}" --set mc.rate_window=-1 2>"$tmp/w.err"
[ $? -eq 1 ] && grep -q "rate_window" "$tmp/w.err" && ok || bad "negative window: $(cat "$tmp/w.err")"

ABS=(--set "reliability.absorb=x<-1")
for th in 1 2; do
  "$GEARPI" mc "$CASE" -o "$tmp/s$th.h5" "${SMALL[@]}" "${ABS[@]}" --threads $th 2>"$tmp/s.err" &&
    ok || bad "absorbing run: $(cat "$tmp/s.err")"
done
surv=$("$GEARPI" export "$tmp/s1.h5" --what survival 2>&1) && ok || bad "export survival: $surv"
[ "$(echo "$surv" | wc -l)" = 38 ] && ok || bad "37 records (every T/12 over 3T) expected"
echo "$surv" | awk -F, 'NR == 2 { s0 = $2; prev = $2; t = $1; if ($2 < 0.999999) bad = 1 }
  NR > 2 { cum += $3 * ($1 - t); t = $1; if ($2 > prev || $3 < 0) bad = 1; prev = $2
           if ((prev + cum - s0) ^ 2 > 1e-6) bad = 1 }
  END { if (!(prev < 0.999)) bad = 1; exit bad }' && ok ||
  bad "survival not from 1, rising, not adding up with the density, or nothing absorbed: $surv"
[ "$surv" = "$("$GEARPI" export "$tmp/s2.h5" --what survival)" ] && ok ||
  bad "survival differs between 1 and 2 threads"
"$GEARPI" export "$tmp/s1.h5" --what regions | awk -F, 'NR > 1 && $2 != 0 { bad = 1 } END { exit bad }' &&
  ok || bad "samples left in the absorbing region at the outputs"

"$GEARPI" mc "$CASE" -o "$tmp/c.h5" "${SMALL[@]}" --checkpoint "$tmp/c.ckpt" 2>"$tmp/c.err" && ok ||
  bad "checkpointed run: $(cat "$tmp/c.err")"
grep -q "no reliability counts" "$tmp/c.err" && bad "checkpointed run without counts" || ok
"$GEARPI" mc "$CASE" -o "$tmp/d.h5" "${SMALL[@]}" "${ABS[@]}" --checkpoint "$tmp/d.ckpt" 2>"$tmp/d.err" &&
  ok || bad "absorbing with a checkpoint: $(cat "$tmp/d.err")"
cmp -s <("$GEARPI" export "$tmp/s1.h5" --what survival --se) \
  <("$GEARPI" export "$tmp/d.h5" --what survival --se) && ok ||
  bad "survival of the checkpointed run differs"

echo "cli_reliability_mc: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
