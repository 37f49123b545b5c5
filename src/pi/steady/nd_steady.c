/* The periodic steady state of the d-dimensional engine (gearpi/nd_steady.h): the Anderson
 * acceleration of steady_anderson.c on the engine's period map (gp_steady_solve's map),
 * the fall-back by stepping, the memory rule for the depth. */
#include <math.h>
#include <omp.h>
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

#define say(info, ...) gp_steady_say((info)->message, sizeof (info)->message, __VA_ARGS__)

void gp_nd_steady_state_free(gp_nd_steady_state *s) {
    if (!s)
        return;
    free(s->x);
    free(s->fp);
    free(s->gp);
    free(s->Q);
    free(s->dG);
    free(s->R);
    memset(s, 0, sizeof *s);
}

/* The checkpoints of one solve: when the next is due, and the state handed over. */
typedef struct {
    const gp_nd_steady_control *ctl;
    gp_steady_info *gi;     /* its applications: the periods applied */
    long last;              /* applications at the last checkpoint */
    long n;
    int depth;
    const double *start_residual; /* the start's residual, once the first period is made */
} ckpt_ctx;

static int ckpt_due(ckpt_ctx *c) {
    if (!c->ctl || !c->ctl->checkpoint)
        return 0;
    long every = c->ctl->every < 1 ? 1 : c->ctl->every;
    return c->gi->applications - c->last >= every;
}

static int keep_history(const ckpt_ctx *c, int m) {
    double h = c->ctl->history_bytes;
    return h < 0 || (h > 0 && 8.0 * (double)c->n * (2.0 * m + 2.0) <= h);
}

static gp_status ckpt_write(ckpt_ctx *c, gp_nd_steady_state *st, gp_error *err) {
    c->last = c->gi->applications;
    st->applications = c->gi->applications;
    st->start_residual = *c->start_residual;
    st->depth = c->depth;
    st->n = c->n;
    return c->ctl->checkpoint(c->ctl->ctx, st, err);
}

/* the acceleration's hook: a checkpoint when due */
static gp_status anderson_ckpt(void *vctx, const gp_steady_anderson_state *a, gp_error *err) {
    ckpt_ctx *c = vctx;
    if (!ckpt_due(c))
        return GP_OK;
    gp_nd_steady_state st;
    memset(&st, 0, sizeof st);
    st.stage = 1;
    st.accel_periods = a->k;
    st.x = (double *)a->x;
    if (a->have_prev && keep_history(c, a->m)) {
        st.have_prev = 1;
        st.m = a->m;
        st.fp = (double *)a->fp;
        st.gp = (double *)a->gp;
        st.Q = (double *)a->Q;
        st.dG = (double *)a->dG;
        st.R = (double *)a->R;
    }
    return ckpt_write(c, &st, err);
}

gp_status gp_nd_steady(const gp_nd_problem *pb, double period, const gp_steady_opts *o,
                       int depth, double *p, gp_nd_steady_info *info, gp_error *err) {
    return gp_nd_steady_resumable(pb, period, o, depth, NULL, p, info, err);
}

gp_status gp_nd_steady_resumable(const gp_nd_problem *pb, double period, const gp_steady_opts *o,
                                 int depth, const gp_nd_steady_control *ctl, double *p,
                                 gp_nd_steady_info *info, gp_error *err) {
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
    const gp_nd_steady_state *rs = ctl ? ctl->resume : NULL;
    if (rs && (rs->n != n || !rs->x || (rs->stage != 1 && rs->stage != 2) ||
               rs->applications < 0 || rs->stepped_periods < 0 || rs->accel_periods < 0))
        return gp_error_set(err, GP_ERR_INVALID, "nd steady state: the state to resume from "
                            "has %ld values (stage %d), the grid %d nodes", rs->n, rs->stage, n);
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
    ckpt_ctx cc = {ctl, &gi, 0, n, depth, &pc.first_residual};
    gp_steady_anderson_state ra;
    if (rs) { /* go on from the state: its iterate, its counts, its start residual */
        memcpy(p, rs->x, (size_t)n * sizeof *p);
        gi.applications = rs->applications;
        pc.calls = 1;
        pc.first_residual = rs->start_residual;
        cc.last = rs->applications;
        info->resumed = 1;
        info->resumed_at = rs->applications;
    }
    if (ctl && ctl->checkpoint) {
        s.anderson_hook = anderson_ckpt;
        s.anderson_hook_ctx = &cc;
    }
    info->depth = depth;
    gp_nd_steady_depth(pb->grid.size, depth, 0, &info->bytes);
    double ratio = NAN, res = INFINITY, accel_res = INFINITY;
    long accel_apps = 0;
    if (depth > 0 && (!rs || rs->stage == 1)) {
        if (rs) {
            ra = (gp_steady_anderson_state){rs->accel_periods, 0, depth, n, p, NULL, NULL,
                                            NULL, NULL, NULL, 0};
            if (rs->have_prev && rs->depth == depth && rs->fp && rs->gp &&
                (rs->m == 0 || (rs->Q && rs->dG && rs->R)) && rs->m <= depth)
                ra = (gp_steady_anderson_state){rs->accel_periods, rs->m, depth, n, p, rs->fp,
                                                rs->gp, rs->Q, rs->dG, rs->R, 1};
            s.anderson_resume = &ra;
        }
        st = gp_steady_anderson(&s, p, y, depth, o->anderson_max, &ratio, &res, &accel_apps, 0,
                                NULL, NULL, NULL, err);
        if (st != GP_OK)
            goto done;
        accel_res = res;
        info->accelerated = res <= o->tol;
        if (!info->accelerated && !(res < pc.first_residual)) /* step from the better of the two */
            memcpy(p, x0, (size_t)n * sizeof *p);
    } else if (rs && rs->stage == 2) {
        accel_res = rs->accel_residual;
        accel_apps = rs->accel_periods;
        info->stepped_periods = rs->stepped_periods;
        res = INFINITY;
    }
    if (depth > 0 && !info->accelerated)
        say(info, "the Anderson acceleration (depth %d) did not reach the residual %.3g in "
            "%ld periods (%.3g): stepping", depth, o->tol, accel_apps, accel_res);
    if (!info->accelerated) {
        info->fell_back = depth > 0;
        s.expected = gi.applications + o->fallback_periods - info->stepped_periods;
        for (long k = info->stepped_periods; k < o->fallback_periods; k++) {
            gp_steady_measure m;
            if ((st = gp_steady_measured_period(&s, p, NAN, y, 0, &m, err)) != GP_OK)
                goto done;
            if (!m.ok) {
                st = gp_error_set(err, GP_ERR_NUMERIC, "nd steady state: stepping: the mass after "
                                  "period %ld is %g", k + 1, m.mass_out);
                goto done;
            }
            info->stepped_periods++;
            ratio = m.ratio;
            res = m.residual;
            for (int i = 0; i < n; i++)
                p[i] = y[i] / m.mass_out;
            if (res <= o->tol)
                break;
            if (ckpt_due(&cc)) {
                gp_nd_steady_state cs;
                memset(&cs, 0, sizeof cs);
                cs.stage = 2;
                cs.accel_periods = accel_apps;
                cs.accel_residual = accel_res;
                cs.stepped_periods = info->stepped_periods;
                cs.x = p;
                if ((st = ckpt_write(&cc, &cs, err)) != GP_OK)
                    goto done;
            }
        }
        if (res > o->tol)
            say(info, "stepping did not reach the residual %.3g in %ld periods either (%.3g)",
                o->tol, info->stepped_periods, res);
    }
    info->start_residual = pc.first_residual; /* after the stepping: depth 0 steps first */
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
