/* The Lyapunov spectrum by Benettin's method (Benettin, Galgani, Giorgilli & Strelcyn,
 * Meccanica 15, 1980): the tangent vectors are carried by the variational flow
 * (lyapunov_flow.c) and re-orthonormalised by QR (modified Gram-Schmidt, twice) qr_per_period
 * times per period; the logarithms of the diagonal of R summed over the averaging periods
 * and divided by the time are the exponents. The transient periods are run the same way
 * (so the vectors align with the Oseledets directions) and discarded. */
#include "gearpi/lyapunov.h"
#include "det/det_impl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void gp_lyap_opts_default(gp_lyap_opts *o) {
    o->transient = 200;
    o->periods = 2000;
    o->qr_per_period = 4;
    o->blocks = 10;
    gp_flow_opts_default(&o->flow);
    o->flow.rtol = 1e-11;
    o->flow.atol = 1e-13;
}

void gp_lyap_result_free(gp_lyap_result *r) {
    if (!r)
        return;
    free(r->running);
    free(r->strobe);
    r->running = NULL;
    r->strobe = NULL;
}

static double euclidean_norm(const double *q, int d) {
    double sum = 0.0;
    for (int i = 0; i < d; i++)
        sum += q[i] * q[i];
    return sqrt(sum);
}

/* Column j of the tangent matrix of s minus its projections on the columns before it
 * (modified Gram-Schmidt, twice); returns the Euclidean norm of what is left. */
static double orthogonalise(gp_var_state *s, int j) {
    const int d = s->dim;
    double *q = s->tangent + j * d;
    for (int pass = 0; pass < 2; pass++)
        for (int p = 0; p < j; p++) {
            const double *qp = s->tangent + p * d;
            double dot = 0.0;
            for (int i = 0; i < d; i++)
                dot += qp[i] * q[i];
            for (int i = 0; i < d; i++)
                q[i] -= dot * qp[i];
        }
    return euclidean_norm(q, d);
}

/* QR of the tangent matrix (columns of s): the columns become orthonormal, logr[j] =
 * log R_jj (-INFINITY for a column that vanished, which is replaced by a unit vector
 * orthogonal to the ones before). */
void gp_lyap_qr_step(gp_var_state *s, double *logr) {
    const int d = s->dim;
    for (int j = 0; j < s->k; j++) {
        double *q = s->tangent + j * d;
        const double norm0 = euclidean_norm(q, d);
        const double norm = orthogonalise(s, j);
        if (norm > 1e-300 * (1.0 + norm0) && isfinite(norm)) {
            logr[j] = log(norm);
            for (int i = 0; i < d; i++)
                q[i] /= norm;
            continue;
        }
        logr[j] = -INFINITY;
        /* a unit vector orthogonal to the columns before: the first e_i that survives */
        for (int e = 0; e < d; e++) {
            for (int i = 0; i < d; i++)
                q[i] = (i == e) ? 1.0 : 0.0;
            const double nn = orthogonalise(s, j);
            if (nn > 0.5) {
                for (int i = 0; i < d; i++)
                    q[i] /= nn;
                break;
            }
        }
    }
}

static void add_record(gp_var_record *to, const gp_var_record *r) {
    to->switches += r->switches;
    to->crossings += r->crossings;
    to->impacts += r->impacts;
    to->sticks += r->sticks;
    to->steps += r->steps;
}

static gp_status plane_flow(const void *ctx, const gp_flow_opts *o, double t0, double t1,
                            gp_var_state *s, gp_var_record *rec, gp_error *err) {
    return gp_var_flow(ctx, o, t0, t1, s, rec, err);
}

static gp_status check_opts(const gp_lyap_opts *o, const void *start, gp_error *err) {
    if (!start || o->periods < 1 || o->transient < 0 || o->qr_per_period < 1 ||
        o->blocks < 2 || o->blocks > o->periods)
        return gp_error_set(err, GP_ERR_INVALID,
                            "Lyapunov spectrum: need a model, a start, periods >= 1, "
                            "transient >= 0, qr_per_period >= 1, 2 <= blocks <= periods");
    return GP_OK;
}

gp_status gp_lyapunov_spectrum(const gp_model *m, const gp_lyap_opts *o, double t0,
                               const double *start, gp_lyap_result *r, gp_error *err) {
    memset(r, 0, sizeof *r);
    gp_lyap_opts opts;
    if (o)
        opts = *o;
    else
        gp_lyap_opts_default(&opts);
    if (!m)
        return check_opts(&opts, NULL, err);
    gp_status vs = check_opts(&opts, start, err);
    if (vs != GP_OK)
        return vs;
    vs = gp_model_validate(m, err);
    if (vs != GP_OK)
        return vs;
    gp_var_state s;
    gp_var_state_init(&s, start, 2);
    return gp_lyap_run(plane_flow, m, &s, gp_model_period(m), &opts, t0, r, err);
}

gp_status gp_lyap_run(gp_var_flow_fn flow, const void *ctx, const gp_var_state *s0, double T,
                      const gp_lyap_opts *o, double t0, gp_lyap_result *r, gp_error *err) {
    memset(r, 0, sizeof *r);
    const gp_lyap_opts opts = *o;
    gp_status cs = check_opts(&opts, s0, err);
    if (cs != GP_OK)
        return cs;
    const int d = s0->dim;
    gp_var_state s = *s0;
    r->dim = d;
    r->periods = opts.periods;
    r->running = malloc((size_t)opts.periods * d * sizeof *r->running);
    r->strobe = malloc((size_t)(opts.periods + 1) * d * sizeof *r->strobe);
    double *block = malloc((size_t)opts.blocks * d * sizeof *block);
    if (!r->running || !r->strobe || !block) {
        free(block);
        gp_lyap_result_free(r);
        return gp_error_set(err, GP_ERR_NOMEM, "Lyapunov spectrum: out of memory");
    }
    double sum[GP_LYAP_MAX_DIM] = {0}, block_sum[GP_LYAP_MAX_DIM] = {0};
    const long total = opts.transient + opts.periods;
    const int q = opts.qr_per_period;
    long block_start = 0;
    int b = 0;
    for (long i = 0; i < total; i++) {
        const int averaging = (i >= opts.transient);
        const long ia = i - opts.transient;
        if (averaging && ia == 0)
            memcpy(r->strobe, s.y, (size_t)d * sizeof *s.y);
        for (int j = 0; j < q; j++) {
            const double ta = t0 + (double)i * T + (double)j * T / q;
            const double tb = (j + 1 == q) ? t0 + (double)(i + 1) * T
                                           : t0 + (double)i * T + (double)(j + 1) * T / q;
            gp_var_record rec;
            gp_status st = flow(ctx, &opts.flow, ta, tb, &s, &rec, err);
            if (st != GP_OK) {
                free(block);
                gp_lyap_result_free(r);
                return gp_error_prefix(err, "Lyapunov spectrum, period %ld", i);
            }
            double logr[GP_LYAP_MAX_DIM];
            gp_lyap_qr_step(&s, logr);
            if (averaging) {
                add_record(&r->events, &rec);
                for (int e = 0; e < d; e++) {
                    sum[e] += logr[e];
                    block_sum[e] += logr[e];
                }
            }
        }
        if (!averaging)
            continue;
        memcpy(r->strobe + (ia + 1) * d, s.y, (size_t)d * sizeof *s.y);
        const double elapsed = (double)(ia + 1) * T;
        for (int e = 0; e < d; e++)
            r->running[ia * d + e] = sum[e] / elapsed;
        /* block b ends after period floor((b + 1) P / B) */
        if (ia + 1 == (long)((double)(b + 1) * opts.periods / opts.blocks)) {
            const double bt = (double)(ia + 1 - block_start) * T;
            for (int e = 0; e < d; e++) {
                block[b * d + e] = block_sum[e] / bt;
                block_sum[e] = 0.0;
            }
            block_start = ia + 1;
            b++;
        }
    }
    r->time = (double)opts.periods * T;
    const int B = opts.blocks;
    const int half = B - B / 2; /* the last half of the blocks (rounded up) */
    for (int e = 0; e < d; e++) {
        r->per_time[e] = sum[e] / r->time;
        r->per_period[e] = r->per_time[e] * T;
        if (!isfinite(r->per_time[e])) {
            r->spread[e] = NAN;
            r->block_se[e] = NAN;
            continue;
        }
        double lo = INFINITY, hi = -INFINITY;
        for (int bb = B - half; bb < B; bb++) {
            const long end = (long)((double)(bb + 1) * opts.periods / B);
            const double run = r->running[(end - 1) * d + e];
            lo = fmin(lo, run);
            hi = fmax(hi, run);
        }
        r->spread[e] = 0.5 * (hi - lo);
        double mean = 0.0, var = 0.0;
        for (int bb = 0; bb < B; bb++)
            mean += block[bb * d + e];
        mean /= B;
        for (int bb = 0; bb < B; bb++)
            var += (block[bb * d + e] - mean) * (block[bb * d + e] - mean);
        r->block_se[e] = sqrt(var / (B - 1) / B);
    }
    free(block);
    return GP_OK;
}
