/* Bifurcation diagrams (bifurcation.h): the branches of both sweep directions by
 * gp_sweep_det_row (natural-parameter continuation by integration, src/sweep/branches.c),
 * then at each value, for each branch with an attractor, one Lyapunov run from the branch's
 * stroboscopic state (lyapunov.h: Benettin's QR on the variational flow through every
 * event), whose stroboscopic states are the diagram's points and whose largest exponent
 * says whether the attractor is chaotic. The tasks are independent, so they run in
 * parallel over OpenMP threads (and over MPI ranks by the caller: part, n_parts). */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/bifurcation.h"
#include "sweep/sweep_impl.h"

#define B GP_SWEEP_MAX_BRANCHES
#define C GP_SWEEP_DET_COUNT

void gp_bif_opts_default(gp_bif_opts *o) {
    gp_lyap_opts_default(&o->lyap);
    o->lyap.transient = 50;
    o->lyap.periods = 400;
    o->lyap.flow.rtol = 1e-10;
    o->lyap.flow.atol = 1e-12;
    o->points = 100;
    o->return_tol = 1e-6;
}

void gp_bifurcation_free(gp_bifurcation *b) {
    if (!b)
        return;
    free(b->values);
    free(b->det);
    free(b->state);
    free(b->lambda);
    free(b->spread);
    free(b->period);
    free(b->strobe);
    free(b->peaks);
    free(b->peaks_state);
    free(b->noisy);
    memset(b, 0, sizeof *b);
}

gp_status gp_bifurcation_init(gp_bifurcation *b, const gp_sweep_spec *spec, const gp_bif_opts *o,
                              gp_error *err) {
    memset(b, 0, sizeof *b);
    if (!spec || !o || spec->n_params != 1 || spec->n_values[0] < 1 || !spec->values[0])
        return gp_error_set(err, GP_ERR_INVALID,
                            "bifurcation: one swept parameter with at least one value");
    if (o->points < 1 || o->points > o->lyap.periods + 1)
        return gp_error_set(err, GP_ERR_INVALID,
                            "bifurcation: points %ld must lie in 1 .. periods + 1 = %ld",
                            o->points, o->lyap.periods + 1);
    const int n = spec->n_values[0], d = 2;
    b->n_values = n;
    b->dim = d;
    b->points = o->points;
    b->n_tasks = 2L * n * B;
    b->values = malloc((size_t)n * sizeof *b->values);
    b->det = calloc((size_t)2 * n * B * C, sizeof *b->det);
    b->state = calloc((size_t)b->n_tasks, sizeof *b->state);
    b->lambda = malloc((size_t)b->n_tasks * d * sizeof *b->lambda);
    b->spread = malloc((size_t)b->n_tasks * sizeof *b->spread);
    b->period = calloc((size_t)b->n_tasks, sizeof *b->period);
    b->strobe = malloc((size_t)b->n_tasks * o->points * d * sizeof *b->strobe);
    if (!b->values || !b->det || !b->state || !b->lambda || !b->spread || !b->period || !b->strobe) {
        gp_bifurcation_free(b);
        return gp_error_set(err, GP_ERR_NOMEM, "bifurcation: out of memory");
    }
    memcpy(b->values, spec->values[0], (size_t)n * sizeof *b->values);
    for (long i = 0; i < b->n_tasks * d; i++)
        b->lambda[i] = NAN;
    for (long i = 0; i < b->n_tasks; i++)
        b->spread[i] = NAN;
    for (long i = 0; i < b->n_tasks * o->points * d; i++)
        b->strobe[i] = NAN;
    return GP_OK;
}

gp_status gp_bifurcation_branches(gp_bifurcation *b, const gp_sweep_spec *spec,
                                  gp_sweep_case_fn point_case, void *ctx, const gp_state *seeds,
                                  int n_seeds, int threads, const gp_progress *progress,
                                  gp_error *err) {
    const size_t dir_size = (size_t)b->n_values * B * C;
    gp_status st = gp_sweep_det_row_seeded(spec, point_case, ctx, 0, +1, threads, progress,
                                           seeds, n_seeds, b->det, err);
    if (st == GP_OK)
        st = gp_sweep_det_row_seeded(spec, point_case, ctx, 0, -1, threads, progress, seeds,
                                     n_seeds, b->det + dir_size, err);
    if (st != GP_OK && err)
        gp_error_prefix(err, "bifurcation: branches");
    return st;
}

int gp_bifurcation_task_live(const gp_bifurcation *b, long t) {
    if (!b || t < 0 || t >= b->n_tasks)
        return 0;
    const double *r = b->det + (size_t)t * C;
    const double s = r[GP_SWEEP_DET_STATUS];
    /* a branch that merged here lies on an earlier branch's attractor: not drawn twice */
    return (s == 1 || s == -1) && r[GP_SWEEP_DET_MERGED] < 0;
}

/* The period of a regular attractor through its last kept state y: the least p whose
 * p-period map has a fixed point (Newton, gp_periodic_orbit) within NEWTON_NEAR of y with
 * every Floquet multiplier inside the unit circle. A return test alone misreads an orbit
 * that settles slowly (a multiplier near -1 makes the states alternate about the fixed point
 * for many periods); an unstable orbit of lower period (the period-1 orbit after its period
 * doubling) is not the attractor. fallback (the return test's period) if none is found. */
#define NEWTON_NEAR 0.05
static int newton_period(const gp_model *m, const gp_bif_opts *o, const double *y, int fallback) {
    for (int p = 1; p <= GP_DET_MAX_ORDER; p++) {
        double orbit[2], re[2], im[2];
        gp_error e;
        gp_error_clear(&e);
        if (gp_periodic_orbit(m, &o->lyap.flow, 0.0, p, y, 1e-11, orbit, re, im, &e) != GP_OK)
            continue;
        if (hypot(orbit[0] - y[0], orbit[1] - y[1]) > NEWTON_NEAR)
            continue;
        if (hypot(re[0], im[0]) < 1.0 && hypot(re[1], im[1]) < 1.0)
            return p;
    }
    return fallback;
}

gp_status gp_bifurcation_task(gp_bifurcation *b, long t, const gp_model *m, const gp_bif_opts *o,
                              gp_error *err) {
    if (!gp_bifurcation_task_live(b, t)) {
        b->state[t] = GP_BIF_NONE;
        return GP_OK;
    }
    const double *rec = b->det + (size_t)t * C;
    const double start[2] = {rec[GP_SWEEP_DET_X], rec[GP_SWEEP_DET_V]};
    const int d = b->dim;
    gp_lyap_result r;
    gp_status st = gp_lyapunov_spectrum(m, &o->lyap, 0.0, start, &r, err);
    if (st != GP_OK) {
        b->state[t] = GP_BIF_FAILED;
        return st;
    }
    for (int e = 0; e < d; e++)
        b->lambda[(size_t)t * d + e] = r.per_period[e];
    b->spread[t] = r.spread[0] * gp_model_period(m);
    /* r.strobe holds periods + 1 states; keep the last `points` */
    const long first = r.periods + 1 - b->points;
    memcpy(b->strobe + (size_t)t * b->points * d, r.strobe + (size_t)first * d,
           (size_t)b->points * d * sizeof *r.strobe);
    gp_lyap_result_free(&r);
    b->period[t] = 0;
    gp_state last[2 * GP_DET_MAX_ORDER];
    const long n_last = b->points < 2 * GP_DET_MAX_ORDER ? b->points : 2 * GP_DET_MAX_ORDER;
    const double *kept = b->strobe + ((size_t)t * b->points + (b->points - n_last)) * d;
    for (long j = 0; j < n_last; j++) {
        last[j].x = kept[j * d];
        last[j].v = kept[j * d + 1];
        last[j].stuck = GP_FREE;
    }
    b->period[t] = gp_det_cycle_period(last, n_last, GP_DET_MAX_ORDER, o->return_tol);
    if (b->lambda[(size_t)t * d] < 0 && isfinite(b->lambda[(size_t)t * d]))
        b->period[t] = newton_period(m, o, kept + (n_last - 1) * d, b->period[t]);
    b->state[t] = GP_BIF_DONE;
    return GP_OK;
}

gp_status gp_bifurcation_compute(gp_bifurcation *b, const gp_sweep_spec *spec,
                                 gp_sweep_case_fn point_case, void *ctx, const gp_bif_opts *o,
                                 int part, int n_parts, int threads, const gp_progress *progress,
                                 long *n_failed, gp_error *err) {
    if (n_failed)
        *n_failed = 0;
    if (n_parts < 1 || part < 0 || part >= n_parts || !spec || spec->n_params != 1 ||
        spec->n_values[0] != b->n_values)
        return gp_error_set(err, GP_ERR_INVALID,
                            "bifurcation: part %d of %d, or a spec of other values", part,
                            n_parts);
    const int n = b->n_values;
    /* the cases stay alive while their models are in use (a model may refer to data its
       case owns) */
    gp_case *cases = calloc((size_t)n, sizeof *cases);
    long *todo = malloc((size_t)b->n_tasks * sizeof *todo);
    if (!cases || !todo) {
        free(cases);
        free(todo);
        return gp_error_set(err, GP_ERR_NOMEM, "bifurcation: out of memory");
    }
    gp_status st = GP_OK;
    int n_cases = 0;
    for (int i = 0; i < n && st == GP_OK; i++) {
        st = point_case(ctx, i, &cases[i], err);
        if (st == GP_OK)
            n_cases++;
    }
    long n_todo = 0;
    for (long t = 0; t < b->n_tasks; t++)
        if (t % n_parts == part && gp_bifurcation_task_live(b, t))
            todo[n_todo++] = t;
    long done = 0, failed = 0;
    int stop = 0;
    if (st == GP_OK) {
        const int nt = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 1) num_threads(nt)
        for (long k = 0; k < n_todo; k++) {
            int skip;
#pragma omp atomic read
            skip = stop;
            if (skip)
                continue;
            const long t = todo[k];
            const int i = (int)((t / B) % n);
            gp_error e;
            gp_error_clear(&e);
            gp_status ts = gp_bifurcation_task(b, t, &cases[i].model, o, &e);
#pragma omp critical(gp_bifurcation_progress)
            {
                if (ts != GP_OK) {
                    if (failed++ == 0 && err)
                        *err = e;
                }
                done++;
                if (gp_progress_report(progress, done, n_todo, NAN, NAN)) {
#pragma omp atomic write
                    stop = 1;
                }
            }
        }
        if (stop)
            st = gp_error_set(err, GP_ERR_INTERRUPTED, "bifurcation: interrupted");
    }
    if (n_failed)
        *n_failed = failed;
    for (int i = 0; i < n_cases; i++)
        gp_case_free(&cases[i]);
    free(cases);
    free(todo);
    return st;
}

gp_status gp_bifurcation_random(gp_bifurcation *b, const gp_sweep_spec *spec,
                                gp_sweep_case_fn point_case, void *ctx,
                                const gp_noisy_lyap_opts *noisy, int part, int n_parts,
                                int threads, const gp_progress *progress, long *n_failed,
                                gp_error *err) {
    if (n_failed)
        *n_failed = 0;
    if (n_parts < 1 || part < 0 || part >= n_parts || !spec || spec->n_values[0] != b->n_values)
        return gp_error_set(err, GP_ERR_INVALID, "bifurcation: part %d of %d, or other values",
                            part, n_parts);
    const int n = b->n_values;
    if (!b->peaks) {
        b->peaks = calloc((size_t)n, sizeof *b->peaks);
        b->peaks_state = calloc((size_t)n, sizeof *b->peaks_state);
        b->noisy = malloc((size_t)n * 2 * sizeof *b->noisy);
        if (!b->peaks || !b->peaks_state || !b->noisy) {
            free(b->peaks);
            free(b->peaks_state);
            free(b->noisy);
            b->peaks = NULL;
            b->peaks_state = NULL;
            b->noisy = NULL;
            return gp_error_set(err, GP_ERR_NOMEM, "bifurcation: out of memory");
        }
        for (int i = 0; i < 2 * n; i++)
            b->noisy[i] = NAN;
    }
    long failed = 0, done = 0, mine = 0;
    for (int i = part; i < n; i += n_parts)
        mine++;
    for (int i = part; i < n; i += n_parts) {
        gp_case c;
        gp_status st = point_case(ctx, i, &c, err);
        if (st != GP_OK)
            return st;
        gp_error e;
        gp_error_clear(&e);
        st = gp_density_peaks_compute(&c, spec, threads, NULL, &b->peaks[i], &e);
        if (st == GP_OK && noisy) {
            gp_noisy_lyap_opts no = *noisy;
            no.threads = threads;
            const double start[2] = {c.initial.mean_x, c.initial.mean_v};
            gp_noisy_lyap_result nr;
            st = gp_lyapunov_noisy(&c.model, c.noise.D, &no, 0.0, start, &nr, &e);
            if (st == GP_OK) {
                const double T = gp_model_period(&c.model);
                b->noisy[2 * i] = nr.mean[0] * T;
                b->noisy[2 * i + 1] = nr.se[0] * T;
                gp_noisy_lyap_result_free(&nr);
            }
        }
        gp_case_free(&c);
        if (st == GP_ERR_INTERRUPTED)
            return gp_error_set(err, st, "bifurcation: interrupted");
        if (st != GP_OK) {
            b->peaks_state[i] = GP_BIF_FAILED;
            if (failed++ == 0 && err)
                *err = e;
        } else {
            b->peaks_state[i] = GP_BIF_DONE;
        }
        if (gp_progress_report(progress, ++done, mine, NAN, NAN))
            return gp_error_set(err, GP_ERR_INTERRUPTED, "bifurcation: interrupted");
    }
    if (n_failed)
        *n_failed = failed;
    return GP_OK;
}
