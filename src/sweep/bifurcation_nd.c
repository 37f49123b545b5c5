/* The bifurcation diagram of a d-dimensional case (bifurcation.h, gp_bifurcation_nd): one
 * branch per direction, continued from value to value by the Lyapunov run of det_nd.h
 * (the variational flow through the kinks and switches of every mesh), whose stroboscopic
 * states are the points. */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/bifurcation.h"
#include "gearpi/det_nd.h"
#include "sweep/sweep_impl.h"

#define B GP_SWEEP_MAX_BRANCHES
#define NEWTON_NEAR 0.05 /* as the plane diagrams (bifurcation.c) */

static double distance(const double *a, const double *b, int d) {
    double s = 0.0;
    for (int i = 0; i < d; i++)
        s += (a[i] - b[i]) * (a[i] - b[i]);
    return sqrt(s);
}

/* The least p whose states repeat after p over a whole cycle at the end (as
 * gp_det_cycle_period, in d dimensions); 0 if none. */
static int return_period(const double *pts, long n, int d, double tol) {
    for (int p = 1; p <= GP_DET_MAX_ORDER; p++) {
        if (n < 2L * p)
            break;
        int ok = 1;
        for (int j = 0; j < p && ok; j++)
            ok = distance(pts + (n - 1 - j) * d, pts + (n - 1 - j - p) * d, d) < tol;
        if (ok)
            return p;
    }
    return 0;
}

int gp_bif_nd_newton_period(const gp_det_nd *m, const gp_flow_opts *flow, const double *y,
                            int fallback, double *orbit, double *modulus) {
    for (int p = 1; p <= GP_DET_MAX_ORDER; p++) {
        double o[GP_LYAP_MAX_DIM], re[GP_LYAP_MAX_DIM], im[GP_LYAP_MAX_DIM];
        gp_error e;
        gp_error_clear(&e);
        if (gp_det_nd_periodic_orbit(m, flow, 0.0, p, y, 1e-11, o, re, im, &e) != GP_OK)
            continue;
        if (distance(o, y, m->d) > NEWTON_NEAR)
            continue;
        if (hypot(re[0], im[0]) < 1.0) { /* the largest modulus first */
            if (orbit)
                memcpy(orbit, o, sizeof(double) * (size_t)m->d);
            if (modulus)
                *modulus = hypot(re[0], im[0]);
            return p;
        }
    }
    return fallback;
}

/* One direction: the values in order, each from the last state of the one before. */
static void run_direction(gp_bifurcation *b, const gp_det_nd *models, const double *seed,
                          const gp_bif_opts *o, int direction, const gp_progress *progress,
                          long *done, long *failed, int *stop, gp_error *first_err) {
    const int n = b->n_values, d = b->dim;
    double y[GP_LYAP_MAX_DIM];
    memcpy(y, seed, sizeof(double) * (size_t)d);
    for (int k = 0; k < n; k++) {
        int halt;
#pragma omp atomic read
        halt = *stop;
        if (halt)
            return;
        const int i = direction ? n - 1 - k : k;
        const long t = ((long)direction * n + i) * B;
        const gp_det_nd *m = &models[i];
        gp_lyap_result r;
        gp_error e;
        gp_error_clear(&e);
        if (gp_det_nd_lyapunov(m, &o->lyap, 0.0, y, &r, &e) != GP_OK) {
            b->state[t] = GP_BIF_FAILED;
#pragma omp critical(gp_bif_nd_fail)
            {
                if (*failed == 0 && first_err)
                    *first_err = e;
                (*failed)++;
            }
        } else {
            for (int a = 0; a < d; a++)
                b->lambda[(size_t)t * d + a] = r.per_period[a];
            b->spread[t] = r.spread[0] * m->period;
            const long first = r.periods + 1 - b->points;
            double *kept = b->strobe + (size_t)t * b->points * d;
            memcpy(kept, r.strobe + (size_t)first * d, (size_t)b->points * d * sizeof *kept);
            memcpy(y, r.strobe + (size_t)r.periods * d, sizeof(double) * (size_t)d);
            gp_lyap_result_free(&r);
            const long n_last = b->points < 2 * GP_DET_MAX_ORDER ? b->points : 2 * GP_DET_MAX_ORDER;
            const double *tail = kept + (b->points - n_last) * d;
            int p = return_period(tail, n_last, d, o->return_tol);
            const double l1 = b->lambda[(size_t)t * d];
            if (l1 < 0 && isfinite(l1))
                p = gp_bif_nd_newton_period(m, &o->lyap.flow, tail + (n_last - 1) * d, p, NULL,
                                            NULL);
            b->period[t] = p;
            b->state[t] = GP_BIF_DONE;
        }
#pragma omp critical(gp_bif_nd_progress)
        {
            (*done)++;
            if (gp_progress_report(progress, *done, 2L * n, NAN, NAN))
#pragma omp atomic write
                *stop = 1;
        }
    }
}

gp_status gp_bifurcation_nd(gp_bifurcation *b, const gp_sweep_spec *spec,
                            gp_sweep_case_fn point_case, void *ctx, const double *seed,
                            const gp_bif_opts *o, int threads, const gp_progress *progress,
                            long *n_failed, gp_error *err) {
    if (n_failed)
        *n_failed = 0;
    if (!b || !spec || !seed || !o || spec->n_params != 1 || spec->n_values[0] != b->n_values)
        return gp_error_set(err, GP_ERR_INVALID, "bifurcation: a spec of other values");
    const int n = b->n_values;
    gp_det_nd *models = malloc((size_t)n * sizeof *models);
    if (!models)
        return gp_error_set(err, GP_ERR_NOMEM, "bifurcation: out of memory");
    gp_status st = GP_OK;
    for (int i = 0; i < n && st == GP_OK; i++) {
        gp_case c;
        st = point_case(ctx, i, &c, err);
        if (st != GP_OK)
            break;
        st = gp_case_det_nd(&c, &models[i], err);
        gp_case_free(&c);
        if (st == GP_OK && i > 0 && models[i].d != models[0].d)
            st = gp_error_set(err, GP_ERR_INVALID, "bifurcation: the dimension changes along "
                              "the sweep");
    }
    if (st != GP_OK) {
        free(models);
        return gp_error_prefix(err, "bifurcation");
    }
    const int d = models[0].d;
    double *lambda = malloc((size_t)b->n_tasks * d * sizeof *lambda);
    double *strobe = malloc((size_t)b->n_tasks * b->points * d * sizeof *strobe);
    if (!lambda || !strobe) {
        free(lambda);
        free(strobe);
        free(models);
        return gp_error_set(err, GP_ERR_NOMEM, "bifurcation: out of memory");
    }
    for (long i = 0; i < b->n_tasks * d; i++)
        lambda[i] = NAN;
    for (long i = 0; i < b->n_tasks * b->points * d; i++)
        strobe[i] = NAN;
    free(b->lambda);
    free(b->strobe);
    b->lambda = lambda;
    b->strobe = strobe;
    b->dim = d;
    long done = 0, failed = 0;
    int stop = 0;
    gp_error first;
    gp_error_clear(&first);
    const int nt = threads > 0 ? (threads < 2 ? threads : 2) : 2;
#pragma omp parallel for num_threads(nt) schedule(static, 1)
    for (int direction = 0; direction < 2; direction++)
        run_direction(b, models, seed, o, direction, progress, &done, &failed, &stop, &first);
    free(models);
    if (n_failed)
        *n_failed = failed;
    if (failed > 0 && err)
        *err = first;
    if (stop)
        return gp_error_set(err, GP_ERR_INTERRUPTED, "bifurcation: interrupted");
    return GP_OK;
}
