#!/usr/bin/env bash
# gearpi pi --steady for a d-dimensional model (the engine of docs/NDIM.md), stopped by
# SIGINT and resumed (docs/TRAINS.md, "Periodic steady state"): the linear oscillator
# x'' + 0.2 x' + x = xi (type = linear, dof 1, D = 0.144; d = 2 on the d-dimensional engine,
# 48 x 48 nodes, h = T/32) from an off-centre start.
#  - stopped during the solve (its checkpoint after a period, with the Anderson history):
#    the resumed run has the same periods, residual and tables, bit for bit, as a run never
#    stopped, and its summary says it resumed;
#  - stopped during the run after the solve (a checkpoint of the run, kind pi): the resumed
#    result carries the solve's figures (export --what steady) and the same tables;
#  - the figures (periods, residual, lambda1, depth, fell_back) are in the result file;
#  - a checkpoint of the solve is refused without --steady, one of a run without --steady
#    is refused with it.
# About 1 s of CPU.
set -u
: "${GEARPI:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "${TMPDIR:-/tmp}/cli_nd_steady_resume.XXXXXX"
tmp=$work
CASE=$tmp/osc.ini
cat >"$CASE" <<'EOF'
[model]
type = linear
dof  = 1
C = 0.2
K = 1.0
f = 0.0
[noise]
D = 0.144
[initial]
mean = 0.8, -0.3
var  = 0.1, 0.2
[grid]
x1 = -4.2, 4.2, 47
v1 = -4.2, 4.2, 47
[time]
dt  = T/32
end = 2T
output = 2T
EOF

same_tables() { # same_tables A B TIME...: moments, steady and the marginals at the times
  local a=$1 b=$2
  shift 2
  for what in moments steady; do
    cmp -s <("$GEARPI" export "$a" --what $what) <("$GEARPI" export "$b" --what $what) ||
      { echo "$what"; return 1; }
  done
  for t in "$@"; do
    for ax in x1 v1 x1,v1; do
      cmp -s <("$GEARPI" export "$a" --what marginal --axes $ax --time "$t") \
        <("$GEARPI" export "$b" --what marginal --axes $ax --time "$t") ||
        { echo "marginal $ax at $t"; return 1; }
    done
  done
  return 0
}

# ---- the reference: a solve never stopped -----------------------------------------------
"$GEARPI" pi "$CASE" --steady -o "$tmp/ref.h5" --threads 2 2>"$tmp/ref.err" && ok ||
  bad "reference run: $(cat "$tmp/ref.err")"
"$GEARPI" export "$tmp/ref.h5" --what steady >"$tmp/ref.steady" && ok ||
  bad "export --what steady: $(cat "$tmp/ref.steady")"
expect "$(head -1 "$tmp/ref.steady")" "periods,residual,lambda1,depth,fell_back,stepped_periods" \
  "the steady table's header"
IFS=, read -r periods residual lambda1 depth fell_back stepped < <(tail -1 "$tmp/ref.steady")
awk_true "$residual <= 1e-10 && $residual > 0" && ok || bad "residual $residual above 1e-10"
awk_true "$periods >= 5 && $periods < 40" && ok || bad "$periods periods"
expect "$depth,$fell_back,$stepped" "30,0,0" "depth, fell_back, stepped periods"
awk_true "$lambda1 > 0.999999 && $lambda1 <= 1" && ok || bad "lambda1 $lambda1"
grep -q "applications   $periods periods" "$tmp/ref.err" && ok ||
  bad "the summary's periods differ from the file's: $(cat "$tmp/ref.err")"

# ---- stopped during the solve, resumed ---------------------------------------------------
rc=$(gp_interrupt "$tmp/s.ckpt" INT "$GEARPI" pi "$CASE" --steady -o "$tmp/s.h5" --threads 2 \
  --checkpoint "$tmp/s.ckpt" 2>"$tmp/s.int.err")
expect "$rc" 130 "the solve stopped by SIGINT"
grep -q "steady-state solve's checkpoint after period" "$tmp/s.int.err" && ok ||
  bad "the stop message: $(cat "$tmp/s.int.err")"
grep -qa accel_periods "$tmp/s.ckpt" && ok || bad "the checkpoint has no solve state"
cp "$tmp/s.ckpt" "$tmp/s-copy.ckpt"
"$GEARPI" pi "$CASE" -o "$tmp/s.h5" --threads 2 --resume "$tmp/s-copy.ckpt" 2>"$tmp/s.noflag.err" &&
  bad "a solve's checkpoint resumed without --steady" || ok
grep -q "resume it with --steady" "$tmp/s.noflag.err" && ok ||
  bad "the refusal without --steady: $(cat "$tmp/s.noflag.err")"
"$GEARPI" pi "$CASE" --steady -o "$tmp/s.h5" --threads 2 --checkpoint "$tmp/s.ckpt" \
  --resume "$tmp/s.ckpt" 2>"$tmp/s.resume.err" && ok ||
  bad "resume of the solve: $(cat "$tmp/s.resume.err")"
grep -q "resumed        from the checkpoint after period" "$tmp/s.resume.err" && ok ||
  bad "the resumed summary does not say so: $(cat "$tmp/s.resume.err")"
[ ! -e "$tmp/s.ckpt" ] && ok || bad "the checkpoint is left after the run completed"
diff=$(same_tables "$tmp/ref.h5" "$tmp/s.h5" 0 T) && ok ||
  bad "the resumed solve's result differs ($diff)"

# ---- stopped during the run after the solve, resumed --------------------------------------
LONG=(--set time.end=100T --set time.output=T,100T --threads 2)
"$GEARPI" pi "$CASE" --steady -o "$tmp/lref.h5" "${LONG[@]}" -q 2>"$tmp/lref.err" && ok ||
  bad "long reference: $(cat "$tmp/lref.err")"
rm -f "$tmp/l.ckpt"
"$GEARPI" pi "$CASE" --steady -o "$tmp/l.h5" "${LONG[@]}" -q --checkpoint "$tmp/l.ckpt" \
  --checkpoint-every 32 2>"$tmp/l.int.err" &
pid=$!
while kill -0 $pid 2>/dev/null; do # the first checkpoint of the run: no solve state in it
  if [ -e "$tmp/l.ckpt" ] && ! grep -qa accel_periods "$tmp/l.ckpt"; then
    kill -s INT $pid 2>/dev/null
    break
  fi
  sleep 0.02
done
wait $pid
rc=$?
expect "$rc" 130 "the run after the solve stopped by SIGINT ($(cat "$tmp/l.int.err"))"
grep -qa steady_lambda1 "$tmp/l.ckpt" && ok || bad "the run's checkpoint lacks the solve's figures"
"$GEARPI" pi "$CASE" --steady -o "$tmp/l.h5" "${LONG[@]}" --resume "$tmp/l.ckpt" \
  2>"$tmp/l.resume.err" && ok || bad "resume of the run: $(cat "$tmp/l.resume.err")"
grep -q "found before the resume" "$tmp/l.resume.err" && ok ||
  bad "the resumed summary does not show the carried figures: $(cat "$tmp/l.resume.err")"
diff=$(same_tables "$tmp/lref.h5" "$tmp/l.h5" T 100T) && ok ||
  bad "the resumed run's result differs ($diff)"

# ---- a checkpoint of a run without --steady is refused with it ----------------------------
rc=$(gp_interrupt "$tmp/p.ckpt" INT "$GEARPI" pi "$CASE" -o "$tmp/p.h5" "${LONG[@]}" -q \
  --checkpoint "$tmp/p.ckpt" --checkpoint-every 32 2>"$tmp/p.int.err")
expect "$rc" 130 "the plain run stopped by SIGINT"
"$GEARPI" pi "$CASE" --steady -o "$tmp/p.h5" "${LONG[@]}" --resume "$tmp/p.ckpt" \
  2>"$tmp/p.resume.err" && bad "a plain run's checkpoint resumed with --steady" || ok
grep -q "resume it without --steady" "$tmp/p.resume.err" && ok ||
  bad "the refusal with --steady: $(cat "$tmp/p.resume.err")"
"$GEARPI" export "$tmp/lref.h5" --what steady >/dev/null && ok || bad "steady table of lref"
"$GEARPI" pi "$CASE" -o "$tmp/plain.h5" -q --threads 2 && ok || bad "plain run"
"$GEARPI" export "$tmp/plain.h5" --what steady 2>/dev/null && bad "a steady table without --steady" || ok

echo "cli_nd_steady_resume: $checks checks, $fails failed"
[ $fails -eq 0 ]
