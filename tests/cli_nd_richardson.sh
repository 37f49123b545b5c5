#!/usr/bin/env bash
# gearpi pi with [pi] extrapolate = richardson (docs/NDIM.md §13) on the linear oscillator
# x'' + 0.2 x' + x = xi, D = 0.04 (d = 2, a case of type linear): --steady solves the
# periodic (here stationary) state at h and at 2h and combines them; its variances against
# the exact 0.1 (D / (2 c k), D / (2 c)) fall from the split's O(h^2) error to the grid's
# floor (below 2e-5 at T/16, where the plain run's var v is 4% low); --dry-run names the
# second run and its work; outputs off 2h are refused with a message. About 2 s of CPU.
set -u
: "${GEARPI:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "${TMPDIR:-/tmp}/cli_nd_richardson.XXXXXX"
tmp=$work
cat > "$tmp/osc.ini" <<'CASE'
[model]
type = linear
dof = 1
C = 0.2
K = 1
f = 0
[noise]
D = 0.04
[initial]
mean = 0.6, 0
var = 0.01, 0.01
[grid]
x1 = -1.6, 1.6, 160
v1 = -1.6, 1.6, 160
[time]
dt = T/16
end = 4T
output = 2T, 4T
CASE
var_v() { awk '/^  var / { for (i = 1; i <= NF; i++) if ($i == "v1") print $(i + 1) }'; }

plain=$("$GEARPI" pi "$tmp/osc.ini" --steady --threads 1 -o "$tmp/p.h5" 2>&1 | var_v)
"$GEARPI" pi "$tmp/osc.ini" --steady --set pi.extrapolate=richardson --threads 1 \
  -o "$tmp/r.h5" 2>"$tmp/r.log"
rich=$(var_v < "$tmp/r.log")
awk_true "$plain < 0.098 && $plain > 0.09" && ok || bad "plain steady var v $plain: 4% low"
awk_true "($rich - 0.1)^2 < 2e-5^2" && ok || bad "Richardson steady var v $rich, not 0.1 to 2e-5"
grep -q "with the step 2h" "$tmp/r.log" && ok || bad "the 2h solve is reported"

out=$("$GEARPI" pi "$tmp/osc.ini" --dry-run --set pi.extrapolate=richardson 2>&1)
case "$out" in *"Richardson extrapolation in time"*"work 1.5 times"*) ok ;;
  *) bad "dry run: $out" ;; esac

out=$("$GEARPI" pi "$tmp/osc.ini" --set pi.extrapolate=richardson --set time.output=T/16 \
  -o "$tmp/x.h5" 2>&1) && bad "an output off 2h ran" || ok
case "$out" in *"not a whole number of steps 2h"*) ok ;; *) bad "off 2h: $out" ;; esac

echo "cli_nd_richardson: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
