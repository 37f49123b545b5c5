#!/usr/bin/env bash
# gearpi export on synthetic results written by test_h5_sample (a Gaussian density
# with sx = 0.3, sv = 0.5, rho = 0.3 at 0, 39.25T and 40T, T = 2 pi / 0.85, mean_x =
# MX + 0.1 k): CSV headers, row counts and order, values against the Gaussian
# computed here, --time selection, and the error messages.
set -u
: "${GEARPI:?}" "${GP_BUILD_DIR:?}"
SAMPLE="$GP_BUILD_DIR/test_h5_sample"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_export.XXXXXX"
tmp=$work

"$SAMPLE" --write "$tmp/pi.h5" --method pi --mean-x 0.3 || { echo "cannot write sample" >&2; exit 1; }
"$SAMPLE" --write "$tmp/mc.h5" --method mc --mean-x 0.3 || exit 1

# moments: every output time
out=$("$GEARPI" export "$tmp/pi.h5" --what moments) || bad "export moments failed"
expect "$(echo "$out" | head -1)" "t,mass,mean_x,mean_v,var_x,cov_xv,var_v" "moments header"
expect "$(echo "$out" | wc -l)" "4" "moments rows"
echo "$out" | awk -F, -v pi="$(awk 'BEGIN{printf "%.17g", atan2(0,-1)}')" '
  NR > 1 { k = NR - 2; T = 2 * pi / 0.85; tt = (k == 0 ? 0 : (k == 1 ? 39.25 : 40)) * T
           if (($1 - tt)^2 > (1e-12 * T)^2 || ($3 - (0.3 + 0.1 * k))^2 > 1e-28 || $4 != 0 ||
               ($5 - 0.09)^2 > 1e-28 || ($6 - 0.045)^2 > 1e-28 || ($7 - 0.25)^2 > 1e-28) bad = 1 }
  END { exit bad }' && ok || bad "moments values"

# one time, in periods
out=$("$GEARPI" export "$tmp/pi.h5" --what moments --time 39.25T) || bad "export --time 39.25T failed"
expect "$(echo "$out" | wc -l)" "2" "moments at one time"
awk_true "$(echo "$out" | tail -1 | cut -d, -f3) == 0.4" && ok || bad "mean_x at 39.25T"

# joint at 40T: x,v,p with x fastest; the density against the Gaussian; the peak at the mean
out=$("$GEARPI" export "$tmp/pi.h5" --what joint --time 40T) || bad "export joint failed"
expect "$(echo "$out" | head -1)" "x,v,p" "joint header"
expect "$(echo "$out" | wc -l)" "$((120 * 100 + 1))" "joint rows"
echo "$out" | awk -F, '
  function pdf(x, v,   zx, zv, q) { zx = (x - 0.5) / 0.3; zv = v / 0.5
      q = (zx * zx - 0.6 * zx * zv + zv * zv) / 0.91
      return exp(-q / 2) / (2 * atan2(0, -1) * 0.15 * sqrt(0.91)) }
  NR == 2 { x0 = $1; v0 = $2 }
  NR == 3 { if (!($2 == v0 && $1 > x0)) order = 1 }
  NR > 1 { d = $3 - pdf($1, $2); if (d * d > (1e-12 * pdf($1, $2) + 1e-300)^2) wrong++
           s += $3 * 0.05 * 0.05; if ($3 > pmax) { pmax = $3; xm = $1; vm = $2 } }
  END { if (order || wrong) exit 1
        # the box holds all but 2 Phi(-5) = 5.7e-7 of the mass (v range 5 sv)
        if ((s - 1)^2 > (1e-6)^2) exit 2
        if ((xm - 0.5)^2 > 0.025^2 || vm^2 > 0.025^2) exit 3 }' && ok || bad "joint values, order or peak ($?)"

out=$("$GEARPI" export "$tmp/pi.h5" --what marginal-x --time 0) || bad "marginal-x failed"
expect "$(echo "$out" | head -1)" "x,p" "marginal-x header"
expect "$(echo "$out" | wc -l)" "121" "marginal-x rows"
echo "$out" | awk -F, 'NR > 1 { z = ($1 - 0.3) / 0.3; e = exp(-z * z / 2) / (0.3 * sqrt(2 * atan2(0, -1)))
  if (($2 - e)^2 > (1e-12 * e)^2) bad = 1 } END { exit bad }' && ok || bad "marginal-x values"
out=$("$GEARPI" export "$tmp/pi.h5" --what marginal-v --time 0) || bad "marginal-v failed"
expect "$(echo "$out" | head -1)" "v,p" "marginal-v header"
expect "$(echo "$out" | wc -l)" "101" "marginal-v rows"

out=$("$GEARPI" export "$tmp/pi.h5" --what regions) || bad "regions failed"
expect "$(echo "$out" | head -1)" "t,back_contact,separated,drive_contact" "regions header"
expect "$(echo "$out" | wc -l)" "4" "regions rows"
echo "$out" | awk -F, 'NR > 1 { s = $2 + $3 + $4; if ((s - 1)^2 > 1e-28) bad = 1 } END { exit bad }' \
  && ok || bad "regions add up to 1"

# standard errors: Monte Carlo only
out=$("$GEARPI" export "$tmp/mc.h5" --what regions --se) || bad "regions --se failed"
expect "$(echo "$out" | head -1)" "t,back_contact,separated,drive_contact,back_contact_se,separated_se,drive_contact_se" "regions --se header"
out=$("$GEARPI" export "$tmp/mc.h5" --what joint --time 40T --se | head -1)
expect "$out" "x,v,p,p_se" "joint --se header"
out=$("$GEARPI" export "$tmp/mc.h5" --what moments --se | head -1)
expect "$out" "t,mass,mean_x,mean_v,var_x,cov_xv,var_v,mass_se,mean_x_se,mean_v_se,var_x_se,cov_xv_se,var_v_se" "moments --se header"
if msg=$("$GEARPI" export "$tmp/pi.h5" --what moments --se 2>&1); then bad "--se on PI succeeded"; else
  case "$msg" in *"standard errors"*) ok ;; *) bad "--se on PI: $msg" ;; esac; fi

# native points: path integration only
out=$("$GEARPI" export "$tmp/pi.h5" --what native --time 40T) || bad "native failed"
expect "$(echo "$out" | head -1)" "x,v,w,p" "native header"
expect "$(echo "$out" | wc -l)" "81" "native rows"
if "$GEARPI" export "$tmp/mc.h5" --what native --time 0 2>/dev/null; then bad "native on MC succeeded"; else ok; fi

# errors
if msg=$("$GEARPI" export "$tmp/pi.h5" --what joint --time 39T 2>&1); then bad "--time 39T succeeded"; else
  case "$msg" in *"no output time"*"39.25T"*) ok ;; *) bad "--time 39T message: $msg" ;; esac; fi
if msg=$("$GEARPI" export "$tmp/pi.h5" --what joint 2>&1); then bad "joint without --time succeeded"; else
  case "$msg" in *"needs --time"*) ok ;; *) bad "joint without --time: $msg" ;; esac; fi
"$GEARPI" export "$tmp/pi.h5" --what nonsense >/dev/null 2>&1; expect "$?" "2" "unknown table exit status"
"$GEARPI" export "$tmp/pi.h5" >/dev/null 2>&1; expect "$?" "2" "missing --what exit status"
if msg=$("$GEARPI" export "$tmp/none.h5" --what moments 2>&1); then bad "missing file succeeded"; else
  case "$msg" in *"$tmp/none.h5"*) ok ;; *) bad "missing file message: $msg" ;; esac; fi
echo "x,p" > "$tmp/text.h5"
if msg=$("$GEARPI" export "$tmp/text.h5" --what moments 2>&1); then bad "text file succeeded"; else
  case "$msg" in *"not an HDF5 file"*) ok ;; *) bad "text file message: $msg" ;; esac; fi
"$GEARPI" export --help | grep -q "marginal-x" && ok || bad "--help"

echo "cli_export: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
