/* The periodic steady state of the d-dimensional engine (gearpi/nd_steady.h): the Anderson
 * acceleration of steady_anderson.c on the engine's period map (gp_steady_solve's map),
 * the fall-back by stepping, the memory rule for the depth. */
#include <math.h>
#include <omp.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/nd_steady.h"
#include "pi/steady/steady_impl.h"

#define EXTRA_VECTORS 9 /* x, y, the start, the weights, the acceleration's f, fp, gp, df, sqrt w */

int gp_nd_steady_depth(long nodes, int want, double budget, double *bytes) {
    int m = want < 0 ? 0 : want;
    if (m > 0 && budget > 0) {
        double fit = floor((budget / (8.0 * (double)nodes) - EXTRA_VECTORS) / 2.0);
        if (fit < m)
            m = fit < 2 ? 2 : (int)fit;
    }
    if (bytes)
        *bytes = 8.0 * (double)nodes * (2.0 * m + EXTRA_VECTORS);
    return m;
}

typedef struct {
    gp_nd_stepper *st;
    long M;       /* steps per period */
    int n;
    const double *w;
    long calls;
    double first_residual;
} period_ctx;

/* y = P x: one period of steps from the phase. */
static gp_status period_map(void *vctx, const double *x, double *y, gp_error *err) {
    period_ctx *c = vctx;
    memcpy(y, x, (size_t)c->n * sizeof *y);
    gp_status st = gp_nd_stepper_run(c->st, y, 0, c->M, err);
    if (st == GP_OK && c->calls++ == 0) {
        double mi = gp_steady_mass_of(c->w, x, c->n), mo = gp_steady_mass_of(c->w, y, c->n);
        c->first_residual = mi > 0 && mo > 0 ? gp_steady_residual_of(c->w, y, x, mo / mi, c->n)
                                             : INFINITY;
    }
    return st;
}

static void say(gp_nd_steady_info *info, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void say(gp_nd_steady_info *info, const char *fmt, ...) {
    size_t len = strlen(info->message);
    if (len > 0 && len + 2 < sizeof info->message) {
        strcpy(info->message + len, "; ");
        len += 2;
    }
    if (len + 1 >= sizeof info->message)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(info->message + len, sizeof info->message - len, fmt, ap);
    va_end(ap);
}

gp_status gp_nd_steady(const gp_nd_problem *pb, double period, const gp_steady_opts *o,
                       int depth, double *p, gp_nd_steady_info *info, gp_error *err) {
    gp_nd_steady_info dummy;
    if (!info)
        info = &dummy;
    memset(info, 0, sizeof *info);
    double w0 = omp_get_wtime();
    double ratio_steps = period / pb->h;
    long M = (long)llround(ratio_steps);
    if (!(period > 0) || M < 1 || fabs(ratio_steps - (double)M) > 1e-6)
        return gp_error_set(err, GP_ERR_INVALID, "nd steady state: the period %.15g is not a "
                            "whole number of steps h = %.15g", period, pb->h);
    if (pb->grid.size > 0x7fffffffL)
        return gp_error_set(err, GP_ERR_INVALID, "nd steady state: %ld nodes (at most 2^31 - 1)",
                            pb->grid.size);
    const int n = (int)pb->grid.size;
    gp_nd_stepper *stp = NULL;
    gp_status st = gp_nd_stepper_make(pb, M, &stp, err);
    if (st != GP_OK)
        return st;
    double *w = malloc((size_t)n * sizeof *w), *y = malloc((size_t)n * sizeof *y);
    double *x0 = malloc((size_t)n * sizeof *x0);
    if (!w || !y || !x0) {
        st = gp_error_set(err, GP_ERR_NOMEM, "nd steady state: out of memory (%d nodes)", n);
        goto done;
    }
    double cell = gp_nd_cell_volume(&pb->grid);
    for (int i = 0; i < n; i++)
        w[i] = cell;
    double m0 = gp_steady_mass_of(w, p, n);
    if (!(m0 > 0) || !isfinite(m0)) {
        st = gp_error_set(err, GP_ERR_INVALID, "nd steady state: the start has mass %g", m0);
        goto done;
    }
    for (int i = 0; i < n; i++)
        x0[i] = p[i] /= m0;
    gp_steady_info gi;
    memset(&gi, 0, sizeof gi);
    period_ctx pc = {stp, M, n, w, 0, INFINITY};
    gp_steady_solve s = {.pi = NULL, .o = o, .info = &gi, .n = n, .M = (int)M, .w = w,
                         .map = period_map, .map_ctx = &pc, .map_time = pb->t0};
    info->depth = depth;
    gp_nd_steady_depth(pb->grid.size, depth, 0, &info->bytes);
    double ratio = NAN, res = INFINITY;
    if (depth > 0) {
        long apps = 0;
        st = gp_steady_anderson(&s, p, y, depth, o->anderson_max, &ratio, &res, &apps, 0, NULL,
                                NULL, NULL, err);
        if (st != GP_OK)
            goto done;
        info->accelerated = res <= o->tol;
        if (!info->accelerated) {
            say(info, "the Anderson acceleration (depth %d) did not reach the residual %.3g in "
                "%ld periods (%.3g): stepping", depth, o->tol, apps, res);
            if (!(res < pc.first_residual)) /* step from the better of the two */
                memcpy(p, x0, (size_t)n * sizeof *p);
        }
    }
    info->start_residual = pc.first_residual;
    if (!info->accelerated) {
        info->fell_back = depth > 0;
        if ((st = gp_steady_step_to_steady(&s, p, y, o->fallback_periods,
                                           &info->stepped_periods, &ratio, err)) != GP_OK)
            goto done;
        res = gi.residual;
        if (res > o->tol)
            say(info, "stepping did not reach the residual %.3g in %ld periods either (%.3g)",
                o->tol, info->stepped_periods, res);
    }
    /* the iterate at mass 1 (the acceleration's x is scaled to mass 1; the stepped one too) */
    double mp = gp_steady_mass_of(w, p, n);
    if (mp > 0)
        for (int i = 0; i < n; i++)
            p[i] /= mp;
    info->residual = res;
    info->mass_ratio = ratio;
    info->converged = res <= o->tol;
    info->applications = gi.applications;
    if (isfinite(ratio) && 1.0 - ratio > 1e-9)
        say(info, "the box loses %.3g of the mass per period: the density is the quasi-"
            "stationary one", 1.0 - ratio);
done:
    info->seconds = omp_get_wtime() - w0;
    free(w);
    free(y);
    free(x0);
    gp_nd_stepper_free(stp);
    return st;
}

gp_status gp_nd_steady_start(const gp_nd_problem *pb, double period, const gp_steady_opts *o,
                             double budget, double **out, gp_nd_steady_info *info,
                             gp_error *err) {
    *out = NULL;
    double *p = gp_nd_alloc(&pb->grid, err);
    if (!p)
        return GP_ERR_NOMEM;
    gp_status st = pb->start_density
                       ? (memcpy(p, pb->start_density, (size_t)pb->grid.size * sizeof *p), GP_OK)
                       : gp_nd_gaussian(&pb->grid, pb->mean0, pb->cov0, p, pb->threads, err);
    int depth = gp_nd_steady_depth(pb->grid.size, o->anderson_depth, budget, NULL);
    if (st == GP_OK)
        st = gp_nd_steady(pb, period, o, depth, p, info, err);
    if (st != GP_OK) {
        gp_nd_free(p);
        return st;
    }
    *out = p;
    return GP_OK;
}
