#!/usr/bin/env bash
# Tail probabilities down to 1e-5 (docs/RELIABILITY.md): the spline path integration of C3a
# and C3b against long Monte Carlo runs sampled stroboscopically at the output phase.
#
# Monte Carlo: TAILS_SAMPLES independent paths (default 262144) from the case's initial
# density, step T/200, burn-in TAILS_BURN periods (40: the transients decay as
# e^{-alpha t / 2} = 4e-7 by then), then the states at every t = kT for TAILS_PERIODS
# periods (200): N K = 5.2e7 stroboscopic samples. They are correlated along a path, so the
# standard error of a tail probability comes from batch means: the series of the per-output
# estimates P_k (each a mean over the N independent paths) is cut into 20 batches of K/20
# consecutive outputs, se_b = sd(batch means) / sqrt(20). The integrated autocorrelation
# time tau of that series (Sokal's window: the smallest W >= 5 tau(W)) gives a second one,
# se_tau = sqrt(2 tau var / K); the larger is quoted (batch means are too small when a batch
# is not several tau long: C3b's two attractors exchange probability over tens of
# periods). N K / (2 tau) is the effective number of independent samples (1e7 gives 10% at
# 1e-5).
# Path integration: the spline scheme on 100 x 72 cells, step T/12, outputs at the same
# times kT; its tail is averaged over the same outputs, so the comparison holds whether or
# not the density has settled (C3b has two attractors whose weights settle slowly).
# Tails P(x < q) and P(x > q) at the display bin edges (100 bins over [-1.8, 3.2]) where the
# MC tail is nearest 1e-2 .. 1e-5, and the regions x < -1, x > 1.
#
# The long runs are cached under out/tails/ (keyed by samples, periods, burn-in): a second
# call only analyses. Writes out/tails/tails.md and the validation section of
# docs/RELIABILITY.md (between its "tails" markers). Usage: scripts/tails.sh [GEARPI]
# (make tails). Not part of make check.
set -euo pipefail
TIMEFORMAT='%R s wall, %U + %S s CPU' # of the long runs, kept beside them (*.seconds)

SRC=$(cd "$(dirname "$0")/.." && pwd)
GEARPI=${1:-$SRC/build/gearpi}
OUT=${TAILS_OUT:-$SRC/out/tails}
N=${TAILS_SAMPLES:-262144}
K=${TAILS_PERIODS:-200}
BURN=${TAILS_BURN:-40}
DOC=${TAILS_DOC:-$SRC/docs/RELIABILITY.md}
CASES=${TAILS_CASES:-c3a c3b}
NBATCH=20

[ -x "$GEARPI" ] || { echo "tails: no program $GEARPI (make build)" >&2; exit 2; }
mkdir -p "$OUT"
(( K % NBATCH == 0 )) || { echo "tails: TAILS_PERIODS must be a multiple of $NBATCH" >&2; exit 2; }

outputs=$(seq -s, "$BURN" 1 $((BURN + K)) | sed 's/,/T,/g')T
DISPLAY_SET=(--set display.nx=100)
report=$OUT/tails.md
: >"$report.new"

# The marginal of x of every output of RESULT as one line of bin probabilities per output:
# "k p_1 ... p_100" (p_i = density x bin width).
series() {
    local h5=$1 k
    for ((k = BURN; k <= BURN + K; k++)); do
        "$GEARPI" export "$h5" --what marginal-x --time "${k}T" |
            awk -F, -v k="$k" 'NR == 2 { x0 = $1 } NR == 3 { dx = $1 - x0 }
                NR > 1 { p[NR - 1] = $2 } END { printf "%d", k;
                for (i = 1; i <= NR - 1; i++) printf " %.17g", p[i] * dx; printf "\n" }'
    done
}

for c in $CASES; do
    case_file=$SRC/examples/$c.ini
    mc=$OUT/$c-mc-N$N-K$K-B$BURN.h5
    pi=$OUT/$c-pi-K$K-B$BURN.h5
    if [ ! -s "$mc" ]; then
        echo "tails: $c: Monte Carlo, $N paths x $((BURN + K)) periods at T/200 (cached in $mc)" >&2
        { time "$GEARPI" mc "$case_file" -o "$mc.tmp" -q --set mc.samples="$N" --set mc.dt=T/200 \
            --set time.end=$((BURN + K))T --set time.output="$outputs" "${DISPLAY_SET[@]}" \
            --set display.nv=8; } 2>"$mc.seconds.tmp"
        mv "$mc.tmp" "$mc"
        mv "$mc.seconds.tmp" "$mc.seconds"
    fi
    if [ ! -s "$pi" ]; then
        echo "tails: $c: spline path integration to $((BURN + K))T (cached in $pi)" >&2
        { time "$GEARPI" pi "$case_file" -o "$pi.tmp" -q --set pi.scheme=spline \
            --set grid.x=-1.8,3.2,100 --set grid.v=-1.8,1.8,72 --set time.dt=T/12 \
            --set time.end=$((BURN + K))T --set time.output="$outputs" "${DISPLAY_SET[@]}" \
            --set display.nv=72; } 2>"$pi.seconds.tmp"
        mv "$pi.tmp" "$pi"
        mv "$pi.seconds.tmp" "$pi.seconds"
    fi
    echo "tails: $c: analysis" >&2
    series "$mc" >"$OUT/$c-mc.series"
    series "$pi" >"$OUT/$c-pi.series"
    awk -v name="$c" -v N="$N" -v K="$K" -v nbatch="$NBATCH" -v x0=-1.8 -v dx=0.05 \
        -v mc_s="$(cat "$mc.seconds" 2>/dev/null || echo '?')" \
        -v pi_s="$(cat "$pi.seconds" 2>/dev/null || echo '?')" '
    FNR == 1 { file++ }
    file == 1 { t = FNR; nb = NF - 1; for (i = 1; i <= nb; i++) pi[t, i] = $(i + 1); npi = t; next }
    file == 2 { t = FNR; for (i = 1; i <= nb; i++) mc[t, i] = $(i + 1); nt = t; next }
    # tail of output t at edge e (x0 + e dx): lower P(x < edge), upper P(x > edge)
    function tail(a, t, e, upper,   i, s) {
        s = 0
        if (upper) { for (i = e + 1; i <= nb; i++) s += (a == 1 ? pi[t, i] : mc[t, i]) }
        else { for (i = 1; i <= e; i++) s += (a == 1 ? pi[t, i] : mc[t, i]) }
        return s
    }
    function analyse(e, upper, what,   t, y, m, b, bl, bm, v, sb, var, l, rho, tau, W, pm, se, seb, set, z, neff, q) {
        m = 0; pm = 0
        for (t = 1; t <= nt; t++) { y[t] = tail(2, t, e, upper); m += y[t]; pm += tail(1, t, e, upper) }
        m /= nt; pm /= npi
        bl = int(nt / nbatch); sb = 0                  # batch means (the last output left out)
        for (b = 0; b < nbatch; b++) { bm = 0; for (t = b * bl + 1; t <= (b + 1) * bl; t++) bm += y[t]; bm /= bl; sb += (bm - m) ^ 2 }
        seb = sqrt(sb / (nbatch - 1) / nbatch)
        var = 0; for (t = 1; t <= nt; t++) var += (y[t] - m) ^ 2; var /= nt
        tau = 0.5                                       # Sokal: smallest W >= 5 tau(W)
        for (W = 1; W < nt / 4; W++) {
            rho = 0; for (t = 1; t + W <= nt; t++) rho += (y[t] - m) * (y[t + W] - m)
            rho = (var > 0) ? rho / ((nt - W) * var) : 0
            tau += rho; if (W >= 5 * tau) break
        }
        if (tau < 0.5) tau = 0.5
        neff = N * nt / (2 * tau)
        set = sqrt(2 * tau * var / nt)                  # the same from tau
        se = (seb > set) ? seb : set                    # the larger of the two is quoted
        q = x0 + e * dx
        z = (se > 0) ? (pm - m) / se : 0
        printf "| %s | %s %.2f | %.3g | %.3g ± %.2g (%.0f%%) | %.2g / %.2g | %.2f | %.2g | %+.1f |\n", name, what, q, pm, m, se, (m > 0 ? 100 * se / m : 0), seb, set, tau, neff, z
    }
    END {
        printf "%s: %d MC paths x %d outputs (MC %s; PI %s)\n", name, N, nt, mc_s, pi_s > "/dev/stderr"
        # the regions, then the edges whose time-mean MC tail is nearest each decade
        analyse(16, 0, "x <"); analyse(56, 1, "x >")
        for (side = 0; side <= 1; side++)
            for (d = 2; d <= 5; d++) {
                target = 10 ^ -d; best = -1; bestd = 1e9
                for (e = 1; e < nb; e++) {
                    s = 0; for (t = 1; t <= nt; t++) s += tail(2, t, e, side); s /= nt
                    if (s > 0 && (l = (log(s) - log(target)) ^ 2) < bestd) { bestd = l; best = e }
                }
                if (best >= 0 && best != 16 && best != 56 && !((side, best) in seen)) {
                    seen[side, best] = 1; analyse(best, side, side ? "x >" : "x <")
                }
            }
    }' "$OUT/$c-pi.series" "$OUT/$c-mc.series" >>"$report.new"
done

{
    echo "<!-- tails:begin (written by scripts/tails.sh; do not edit by hand) -->"
    echo
    echo "$N Monte Carlo paths per case (step T/200), burn-in ${BURN}T, states at every kT for"
    echo "k = $BURN .. $((BURN + K)); spline path integration on 100 x 72 cells at T/12 with outputs at"
    echo "the same times; both tails averaged over those outputs. MC standard error: the larger of"
    echo "batch means ($NBATCH batches of $((K / NBATCH)) consecutive outputs) and sqrt(2 tau var / K), with tau"
    echo "the integrated autocorrelation time of the per-output MC estimate, in periods (batch"
    echo "means alone are too small when a batch is not several tau long); N_eff = N K / (2 tau);"
    echo "z = (PI - MC) / se."
    echo "Run times of the cached runs (2 cores shared with other work; CPU = user + system):"
    for c in $CASES; do
        echo "$c MC $(cat "$OUT/$c-mc-N$N-K$K-B$BURN.h5.seconds" 2>/dev/null || echo '?'); PI" \
            "$(cat "$OUT/$c-pi-K$K-B$BURN.h5.seconds" 2>/dev/null || echo '?')."
    done
    echo
    echo "| case | tail | PI | MC ± se | se batch / tau | tau | N_eff | z |"
    echo "|---|---|---|---|---|---|---|---|"
    cat "$report.new"
    echo
    echo "<!-- tails:end -->"
} >"$report"
rm -f "$report.new"

if [ -f "$DOC" ] && grep -q '<!-- tails:begin' "$DOC"; then
    awk -v rep="$report" '
        /<!-- tails:begin/ { while ((getline l < rep) > 0) print l; skip = 1; next }
        /<!-- tails:end/ { skip = 0; next }
        !skip { print }' "$DOC" >"$DOC.tmp" && mv "$DOC.tmp" "$DOC"
    echo "tails: wrote $report and the table of $DOC" >&2
else
    echo "tails: wrote $report ($DOC has no tails markers: not changed)" >&2
fi
cat "$report"
