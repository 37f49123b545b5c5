/* Plans of the spline scheme (spline.h): the step operators of the phases of the step
 * grid t0 + n dt, each built once on first use and reused every period (FFTW's
 * plan/execute). A system whose vector field does not depend on time has one phase; a
 * periodic one has M = T/dt phases when T/dt is a whole number (to 1e-9), and otherwise
 * gets a new operator every step. */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "pi/spline/spline_impl.h"

struct gp_spline_plan {
    const gp_spline *s;
    double t0, dt;
    long n;               /* steps taken */
    int phases;           /* M; 0: a new operator every step */
    gp_spline_op *ops;    /* M slots (1 when phases == 0); row_ptr NULL until built */
    double *work, *next;  /* prefilter scratch and the next density */
    gp_spline_stats stats;
};

static int autonomous(const gp_model *m) {
    switch (m->type) {
    case GP_MODEL_SMOOTH:
        return m->eps == 0.0 && m->f1 == 0.0;
    case GP_MODEL_PIECEWISE:
        return m->kappa1 == m->kappa2 && m->f1 == 0.0;
    case GP_MODEL_RATTLE:
        return m->f1 == 0.0;
    }
    return 0;
}

void gp_spline_plan_free(gp_spline_plan *pl) {
    if (!pl)
        return;
    int slots = pl->phases > 0 ? pl->phases : 1;
    for (int k = 0; pl->ops && k < slots; k++)
        gp_spline_op_free(&pl->ops[k]);
    free(pl->ops);
    free(pl->work);
    free(pl->next);
    free(pl);
}

gp_status gp_spline_plan_create(gp_spline_plan **out, const gp_spline *s, double t0, double dt,
                                gp_error *err) {
    *out = NULL;
    if (!(dt > 0.0) || !isfinite(dt) || !isfinite(t0))
        return gp_error_set(err, GP_ERR_INVALID, "spline plan: start %g, step %g (need dt > 0)",
                            t0, dt);
    int phases = 1;
    if (!autonomous(&s->model)) {
        double ratio = gp_model_period(&s->model) / dt, M = nearbyint(ratio);
        phases = (M >= 1.0 && M <= 1e6 && fabs(ratio - M) <= 1e-9 * ratio) ? (int)M : 0;
    }
    gp_spline_plan *pl = calloc(1, sizeof *pl);
    if (!pl)
        return gp_error_set(err, GP_ERR_NOMEM, "spline plan: out of memory");
    pl->s = s;
    pl->t0 = t0;
    pl->dt = dt;
    pl->phases = phases;
    pl->ops = calloc(phases > 0 ? (size_t)phases : 1, sizeof *pl->ops);
    pl->work = malloc((size_t)gp_spline_work_size(s) * sizeof *pl->work);
    pl->next = malloc((size_t)s->n * sizeof *pl->next);
    if (!pl->ops || !pl->work || !pl->next) {
        gp_spline_plan_free(pl);
        return gp_error_set(err, GP_ERR_NOMEM, "spline plan: out of memory");
    }
    pl->stats.phases = phases;
    pl->stats.hermite = s->opts.hermite > 0 ? s->opts.hermite : gp_spline_hermite_auto(s, dt);
    *out = pl;
    return GP_OK;
}

/* The operator of step n, built if needed. */
static gp_status op_for(gp_spline_plan *pl, long n, gp_spline_op **op, gp_error *err) {
    int k = pl->phases > 0 ? (int)(n % pl->phases) : 0;
    gp_spline_op *o = &pl->ops[k];
    double t_start = pl->t0 + (double)(pl->phases > 0 ? k : n) * pl->dt;
    if (o->row_ptr && (pl->phases > 0 || o->t0 == t_start)) {
        *op = o;
        return GP_OK;
    }
    if (o->row_ptr) { /* a per-step operator of an earlier step */
        pl->stats.nnz -= o->nnz;
        gp_spline_op_free(o);
    }
    gp_status st = gp_spline_op_build(pl->s, t_start, pl->dt, o, err);
    if (st != GP_OK)
        return st;
    pl->stats.built++;
    pl->stats.nnz += o->nnz;
    pl->stats.plan_seconds += o->seconds;
    pl->stats.outside += o->outside;
    pl->stats.dropped += o->dropped;
    *op = o;
    return GP_OK;
}

gp_status gp_spline_plan_prepare(gp_spline_plan *pl, gp_error *err) {
    if (pl->phases == 0)
        return GP_OK;
    for (long k = 0; k < pl->phases; k++) {
        gp_spline_op *op;
        gp_status st = op_for(pl, k, &op, err);
        if (st != GP_OK)
            return st;
    }
    return GP_OK;
}

gp_status gp_spline_plan_step(gp_spline_plan *pl, double *p, gp_error *err) {
    gp_spline_op *op;
    gp_status st = op_for(pl, pl->n, &op, err);
    if (st != GP_OK)
        return st;
    double w0 = omp_get_wtime();
    gp_spline_apply_info info;
    gp_spline_apply(pl->s, op, p, pl->next, pl->work, &info);
    memcpy(p, pl->next, (size_t)pl->s->n * sizeof *p);
    pl->n++;
    pl->stats.steps = pl->n;
    pl->stats.clipped_sum += info.clipped;
    pl->stats.inflow_sum += info.inflow;
    if (info.clipped > pl->stats.clipped_max)
        pl->stats.clipped_max = info.clipped;
    if (info.min_value < pl->stats.min_value)
        pl->stats.min_value = info.min_value;
    pl->stats.step_seconds += omp_get_wtime() - w0;
    return GP_OK;
}

double gp_spline_plan_time(const gp_spline_plan *pl) { return pl->t0 + (double)pl->n * pl->dt; }

void gp_spline_plan_stats(const gp_spline_plan *pl, gp_spline_stats *st) { *st = pl->stats; }
