/* The excitation vocabulary of MODELS.md §8.4 for the smooth and piecewise models
 * (docs/EXCITATION.md): mesh stiffness as a Fourier series or a table over one mesh period,
 * the static transmission error e(t), load harmonics of omega / k, the asymmetric backlash.
 * Evaluation of each as a function of time, the breakpoints of the tables (the switch
 * times of the vector field) and the feature mask that the PI schemes are checked against.
 * A table's breakpoints are k Tm + phase_i Tm (Tm the mesh period), always by that one
 * expression, so that the stiffness and the switch list agree (as the square wave's,
 * model.c); a table with interp = step whose points are 0 and duty is the square wave. */
#include "gearpi/model.h"
#include "model/flow_impl.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const double two_pi = 6.283185307179586476925286766559;

double gp_model_coast(const gp_model *m) {
    return (m->gap_coast > 0.0) ? m->gap_coast : 1.0;
}

double gp_model_mesh_period(const gp_model *m) {
    if (m->type == GP_MODEL_RATTLE)
        return two_pi;
    return two_pi / m->omega;
}

double gp_model_case_period(const gp_model *m) {
    const double Tm = two_pi / m->omega;
    return (m->load_base > 1) ? (double)m->load_base * Tm : Tm;
}

/* A series with a nonzero coefficient (zero harmonics are no excitation: bit for bit the
 * model's own). */
static int nonzero(const gp_harmonics *h) {
    for (int k = 0; k < h->n && k < GP_HARMONICS_MAX; k++)
        if (h->cos[k] != 0.0 || h->sin[k] != 0.0)
            return 1;
    return 0;
}

unsigned gp_model_excitation(const gp_model *m) {
    if (!m || (m->type != GP_MODEL_SMOOTH && m->type != GP_MODEL_PIECEWISE))
        return 0u;
    unsigned f = 0u;
    if (m->stiffness_kind == GP_STIFFNESS_FOURIER)
        f |= GP_EXCITATION_FOURIER;
    if (m->stiffness_kind == GP_STIFFNESS_TABLE)
        f |= (m->stiffness_table.interp == GP_INTERP_STEP) ? GP_EXCITATION_TABLE_STEP
                                                            : GP_EXCITATION_TABLE_LINEAR;
    if (nonzero(&m->te_harm) || m->te_table.n > 0)
        f |= GP_EXCITATION_TE;
    if (nonzero(&m->load_harm) || m->load_base > 1)
        f |= GP_EXCITATION_LOAD;
    if (m->type == GP_MODEL_PIECEWISE && m->gap_coast > 0.0 && m->gap_coast != 1.0)
        f |= GP_EXCITATION_COAST;
    return f;
}

const char *gp_excitation_names(unsigned mask, char *buf, size_t size) {
    static const char *const names[] = {"Fourier stiffness",   "step stiffness table",
                                        "linear stiffness table", "transmission error",
                                        "load harmonics",      "asymmetric backlash"};
    size_t used = 0;
    if (size)
        buf[0] = '\0';
    for (int i = 0; i < 6 && used < size; i++)
        if (mask & (1u << i)) {
            int n = snprintf(buf + used, size - used, "%s%s", used ? ", " : "", names[i]);
            if (n < 0)
                break;
            used += (size_t)n;
        }
    return buf;
}

/* sum_k c_k cos(k th) + s_k sin(k th), and (rate) sum_k k (s_k cos - c_k sin): the cos and
 * sin of k th by the addition theorem from those of th (error a few k ulp for k <= 64). */
static double series(const gp_harmonics *h, double th, double *rate) {
    const double c1 = cos(th), s1 = sin(th);
    double ck = c1, sk = s1, sum = 0.0, d = 0.0;
    for (int k = 0; k < h->n; k++) {
        sum += h->cos[k] * ck + h->sin[k] * sk;
        d += (double)(k + 1) * (h->sin[k] * ck - h->cos[k] * sk);
        const double cn = ck * c1 - sk * s1;
        sk = sk * c1 + ck * s1;
        ck = cn;
    }
    if (rate)
        *rate = d;
    return sum;
}

/* The breakpoint k Tm + phase[i] Tm of table tb. */
static inline double breakpoint(const gp_mesh_table *tb, double Tm, long k, int i) {
    return (double)k * Tm + tb->phase[i] * Tm;
}

/* The interval of t: period k and the last point i with breakpoint(k, i) <= t (i = -1:
 * t lies before the first point of period k, i.e. in the last interval of period k - 1). */
static void locate(const gp_mesh_table *tb, double Tm, double t, long *k, int *i) {
    *k = gp_period_index(t, Tm);
    int lo = -1, hi = tb->n; /* breakpoint(lo) <= t < breakpoint(hi) */
    while (hi - lo > 1) {
        const int mid = (lo + hi) / 2;
        if (breakpoint(tb, Tm, *k, mid) <= t)
            lo = mid;
        else
            hi = mid;
    }
    *i = lo;
}

/* The table's value at t and its slope (per unit time; 0 for steps). */
static double table_eval(const gp_mesh_table *tb, double Tm, double t, double *rate) {
    if (rate)
        *rate = 0.0;
    if (tb->n == 1)
        return tb->value[0];
    long k;
    int i;
    locate(tb, Tm, t, &k, &i);
    if (i < 0) {
        k -= 1;
        i = tb->n - 1;
    }
    if (tb->interp == GP_INTERP_STEP)
        return tb->value[i];
    const int j = (i + 1 < tb->n) ? i + 1 : 0;
    const double ta = breakpoint(tb, Tm, k, i);
    const double tb1 = (j > 0) ? breakpoint(tb, Tm, k, j) : breakpoint(tb, Tm, k + 1, 0);
    const double slope = (tb->value[j] - tb->value[i]) / (tb1 - ta);
    if (rate)
        *rate = slope;
    return tb->value[i] + slope * (t - ta);
}

double gp_excited_stiffness(const gp_model *m, double t) {
    if (m->stiffness_kind == GP_STIFFNESS_FOURIER)
        return m->stiffness_mean + series(&m->stiffness_harm, m->omega * t, NULL);
    return table_eval(&m->stiffness_table, two_pi / m->omega, t, NULL);
}

double gp_model_te(const gp_model *m, double t, double *rate) {
    if (rate)
        *rate = 0.0;
    if (m->type != GP_MODEL_SMOOTH && m->type != GP_MODEL_PIECEWISE)
        return 0.0;
    if (m->te_table.n > 0)
        return table_eval(&m->te_table, two_pi / m->omega, t, rate);
    if (m->te_harm.n > 0) {
        double d = 0.0;
        const double e = series(&m->te_harm, m->omega * t, &d);
        if (rate)
            *rate = d * m->omega;
        return e;
    }
    return 0.0;
}

double gp_model_load(const gp_model *m, double t) {
    double f = m->f0 + m->f1 * cos(m->omega * t);
    if (m->load_harm.n > 0 && (m->type == GP_MODEL_SMOOTH || m->type == GP_MODEL_PIECEWISE)) {
        const double base = (m->load_base > 1) ? m->omega / (double)m->load_base : m->omega;
        f += series(&m->load_harm, base * t, NULL);
    }
    return f;
}

int gp_excited_has_breaks(const gp_model *m) {
    return m->stiffness_kind == GP_STIFFNESS_TABLE || m->te_table.n > 1;
}

/* The first breakpoint of tb strictly after t (dir > 0) or before t (dir < 0). */
static double table_next(const gp_mesh_table *tb, double Tm, double t, int dir) {
    long k;
    int i;
    locate(tb, Tm, t, &k, &i);
    if (dir > 0) {
        for (long kk = k, ii = i + 1;; kk++, ii = 0)
            for (; ii < tb->n; ii++) {
                const double s = breakpoint(tb, Tm, kk, (int)ii);
                if (s > t)
                    return s;
            }
    }
    for (long kk = k, ii = i;; kk--, ii = tb->n - 1)
        for (; ii >= 0; ii--) {
            const double s = breakpoint(tb, Tm, kk, (int)ii);
            if (s < t)
                return s;
        }
}

double gp_excited_next_break(const gp_model *m, double t, int dir) {
    const double Tm = two_pi / m->omega;
    double best = dir > 0 ? INFINITY : -INFINITY;
    const gp_mesh_table *tabs[2] = {
        m->stiffness_kind == GP_STIFFNESS_TABLE ? &m->stiffness_table : NULL,
        m->te_table.n > 1 ? &m->te_table : NULL};
    for (int i = 0; i < 2; i++) {
        if (!tabs[i] || (tabs[i]->n == 1 && tabs[i] == &m->stiffness_table))
            continue;
        const double s = table_next(tabs[i], Tm, t, dir);
        best = dir > 0 ? fmin(best, s) : fmax(best, s);
    }
    return best;
}

/* Checks shared by the smooth and piecewise models' own checks: the tables and series
 * well formed, the stiffness positive over a fine sampling of the mesh period. */
gp_status gp_excitation_check(const gp_model *m, const char **param, gp_error *err) {
    const gp_harmonics *hs[3] = {&m->stiffness_harm, &m->te_harm, &m->load_harm};
    static const char *const hname[3] = {"stiffness.cos", "te.cos", "load.cos"};
    for (int h = 0; h < 3; h++) {
        if (hs[h]->n < 0 || hs[h]->n > GP_HARMONICS_MAX) {
            if (param)
                *param = hname[h];
            return gp_error_set(err, GP_ERR_INVALID, "%s: %d harmonics (at most %d)", hname[h],
                                hs[h]->n, GP_HARMONICS_MAX);
        }
        for (int k = 0; k < hs[h]->n; k++)
            if (!isfinite(hs[h]->cos[k]) || !isfinite(hs[h]->sin[k])) {
                if (param)
                    *param = hname[h];
                return gp_error_set(err, GP_ERR_INVALID, "%s: harmonic %d is not finite",
                                    hname[h], k + 1);
            }
    }
    const gp_mesh_table *ts[2] = {&m->stiffness_table, &m->te_table};
    static const char *const tname[2] = {"stiffness.table", "te.table"};
    for (int j = 0; j < 2; j++) {
        const gp_mesh_table *tb = ts[j];
        if (tb->n < 0 || tb->n > GP_TABLE_POINTS_MAX ||
            (j == 0 && m->stiffness_kind == GP_STIFFNESS_TABLE && tb->n < 1)) {
            if (param)
                *param = tname[j];
            return gp_error_set(err, GP_ERR_INVALID, "%s: %d points (need 1 .. %d)", tname[j],
                                tb->n, GP_TABLE_POINTS_MAX);
        }
        for (int i = 0; i < tb->n; i++)
            if (!isfinite(tb->value[i]) || !(tb->phase[i] >= 0.0 && tb->phase[i] < 1.0) ||
                (i > 0 && !(tb->phase[i] > tb->phase[i - 1]))) {
                if (param)
                    *param = tname[j];
                return gp_error_set(err, GP_ERR_INVALID,
                                    "%s: point %d (phase %.15g, value %.15g): phases must "
                                    "increase within [0, 1) and values be finite",
                                    tname[j], i + 1, tb->phase[i], tb->value[i]);
            }
    }
    if (m->te_harm.n > 0 && m->te_table.n > 0) {
        if (param)
            *param = "te.table";
        return gp_error_set(err, GP_ERR_INVALID,
                            "te.table: give the transmission error as harmonics or as a "
                            "table, not both");
    }
    if (m->load_base < 0 || m->load_base > 1000) {
        if (param)
            *param = "load.base";
        return gp_error_set(err, GP_ERR_INVALID, "load.base = %d: must lie in 1 .. 1000",
                            m->load_base);
    }
    if (m->gap_coast < 0.0 || !isfinite(m->gap_coast)) {
        if (param)
            *param = "gap.coast";
        return gp_error_set(err, GP_ERR_INVALID, "gap.coast = %.15g: must be positive",
                            m->gap_coast);
    }
    if (m->stiffness_kind == GP_STIFFNESS_FOURIER || m->stiffness_kind == GP_STIFFNESS_TABLE) {
        const char *key = m->stiffness_kind == GP_STIFFNESS_FOURIER ? "stiffness.mean"
                                                                    : "stiffness.table";
        if (!isfinite(m->stiffness_mean)) {
            if (param)
                *param = key;
            return gp_error_set(err, GP_ERR_INVALID, "stiffness.mean is not finite");
        }
        /* positive: sampled on 4096 points of the period (a table: at its points, which
         * bound it) */
        const double Tm = two_pi / m->omega;
        double lo = INFINITY;
        if (m->stiffness_kind == GP_STIFFNESS_TABLE)
            for (int i = 0; i < m->stiffness_table.n; i++)
                lo = fmin(lo, m->stiffness_table.value[i]);
        else
            for (int i = 0; i < 4096; i++)
                lo = fmin(lo, gp_excited_stiffness(m, Tm * i / 4096.0));
        if (!(lo > 0.0)) {
            if (param)
                *param = key;
            return gp_error_set(err, GP_ERR_INVALID,
                                "%s: the stiffness must stay positive over the mesh period "
                                "(its least value is %.6g)",
                                key, lo);
        }
    } else if (m->stiffness_kind != GP_STIFFNESS_OWN) {
        if (param)
            *param = "stiffness";
        return gp_error_set(err, GP_ERR_INVALID, "stiffness: unknown kind %d",
                            m->stiffness_kind);
    }
    return GP_OK;
}
