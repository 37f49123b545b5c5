/* Flow of the smoothed-backlash model (MODELS.md §2.1):
 * x'' + 2 zeta x' + (1 + eps cos wt)(a0 + a1 x + a3 x^3) = f0 + f1 cos wt,
 * a smooth ODE integrated by the adaptive Dormand–Prince 5(4) pair without events; the
 * forcing's cos(w t) of the stages by the addition theorem from one base instant. */
#include "gearpi/model.h"
#include "model/flow_impl.h"
#include "model/trig_small.h"

#include <math.h>
#include <stddef.h>

/* cos(w t) near a base instant tb of the same flow: cos(w tb) cos(d) - sin(w tb) sin(d),
 * d = w (t - tb), |d| <= 1/2, with cos d and sin d by their Taylor series to d^16 and d^17
 * (remainder below 1e-21): the stages of a step then need one libm cos and sin between
 * them instead of one cos each. */
typedef struct {
    const gp_model *m;
    int forced;        /* f1 or eps nonzero: the right-hand side needs cos(w t) */
    int have_base;
    double tb, cb, sb; /* base instant, cos(w tb), sin(w tb) */
} smooth_params;

static double cos_wt(smooth_params *p, double t) {
    const double w = p->m->omega;
    const double d = w * (t - p->tb);
    if (!p->have_base || !(fabs(d) <= 0.5)) {
        p->tb = t;
        p->cb = cos(w * t);
        p->sb = sin(w * t);
        p->have_base = 1;
        return p->cb;
    }
    double cd, sd;
    gp_taylor_cos_sin(d, &cd, &sd);
    return p->cb * cd - p->sb * sd;
}

/* The acceleration of gp_model_accel (MODELS.md §2.1). */
static int smooth_rhs(double t, const double *y, double *dydt, void *params) {
    smooth_params *p = params;
    const gp_model *m = p->m;
    const double x = y[0], v = y[1];
    const double g = m->a0 + x * (m->a1 + m->a3 * x * x);
    double a = m->f0 - 2.0 * m->zeta * v - g;
    if (p->forced) {
        const double c = cos_wt(p, t);
        a += m->f1 * c - m->eps * c * g;
    }
    dydt[0] = v;
    dydt[1] = a;
    return 0;
}

gp_status gp_flow_smooth(const gp_model *m, const gp_flow_opts *o, double t0, double t1,
                         gp_state *s, gp_flow_record *rec, gp_error *err) {
    smooth_params p = {.m = m, .forced = (m->f1 != 0.0 || m->eps != 0.0), .have_base = 0};
    gp_ode_system sys = {.dim = 2, .rhs = smooth_rhs, .params = &p};
    gp_ode_opts oo;
    gp_flow_ode_opts(o, o->max_steps, 0.0, &oo);
    double y[2] = {s->x, s->v};
    gp_ode_stats stats;
    gp_status st = gp_ode_integrate(&sys, &oo, t0, t1, y, NULL, &stats, err);
    rec->steps = stats.steps;
    if (st != GP_OK)
        return gp_error_prefix(err, "smooth model flow from t = %.17g, (x, v) = (%.17g, %.17g)",
                               t0, s->x, s->v);
    s->x = y[0];
    s->v = y[1];
    s->stuck = GP_FREE;
    return GP_OK;
}
