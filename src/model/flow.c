/* gp_model_flow: checks the call, clears the record and dispatches to the flow of the
 * model's registry entry (smooth.c, piecewise.c, rattle.c); helpers shared by those
 * flows, and the plain flow of a smooth vector field (gp_flow_free). */
#include "gearpi/model.h"
#include "model/flow_impl.h"

#include <math.h>
#include <string.h>

void gp_flow_ode_opts(const gp_flow_opts *o, long budget, double h_init, gp_ode_opts *out) {
    gp_ode_opts_default(out);
    out->rtol = o->rtol;
    out->atol = o->atol;
    out->h_max = o->h_max;
    out->h_init = h_init;
    out->max_steps = budget;
}

gp_status gp_flow_budget_error(const char *what, long max_steps, double t, double x, double v,
                               gp_error *err) {
    return gp_error_set(err, GP_ERR_STEP,
                        "%s: step budget of %ld used up at t = %.17g, (x, v) = (%.17g, %.17g)",
                        what, max_steps, t, x, v);
}

gp_status gp_model_flow(const gp_model *m, const gp_flow_opts *o, double t0, double t1,
                        gp_state *s, gp_flow_record *rec, gp_error *err) {
    gp_flow_record local;
    if (!rec)
        rec = &local;
    memset(rec, 0, sizeof *rec);
    if (!m || !s)
        return gp_error_set(err, GP_ERR_INVALID, "model flow: no model or no state given");
    gp_flow_opts opts;
    gp_flow_opts_resolve(o, &opts);
    if (!(opts.rtol >= 0.0 && opts.atol >= 0.0 && opts.rtol + opts.atol > 0.0) ||
        !(opts.h_max >= 0.0) || !(opts.chatter_time >= 0.0))
        return gp_error_set(err, GP_ERR_INVALID, "model flow: invalid tolerances or limits");
    if (!isfinite(t0) || !isfinite(t1) || !isfinite(s->x) || !isfinite(s->v))
        return gp_error_set(err, GP_ERR_INVALID,
                            "model flow: non-finite time or state (t0 = %g, t1 = %g, "
                            "x = %g, v = %g)",
                            t0, t1, s->x, s->v);
    const gp_model_info *info = gp_model_info_at((int)m->type);
    if (!info || !info->flow)
        return gp_error_set(err, GP_ERR_INVALID, "model flow: unknown model type %d",
                            (int)m->type);
    return info->flow(m, &opts, t0, t1, s, rec, err);
}

static int free_rhs(double t, const double *y, double *dydt, void *params) {
    const gp_model *m = params;
    dydt[0] = y[1];
    dydt[1] = gp_model_accel(m, t, y[0], y[1]);
    return isfinite(dydt[1]) ? 0 : -1;
}

gp_status gp_flow_integrate(const gp_model *m, const gp_ode_system *sys, const gp_flow_opts *o,
                            double t0, double t1, gp_state *s, gp_flow_record *rec,
                            gp_error *err) {
    gp_ode_opts oo;
    gp_flow_ode_opts(o, o->max_steps, 0.0, &oo);
    double y[2] = {s->x, s->v};
    gp_ode_stats stats;
    gp_status st = gp_ode_integrate(sys, &oo, t0, t1, y, NULL, &stats, err);
    rec->steps = stats.steps;
    if (st != GP_OK)
        return gp_error_prefix(err, "%s model flow from t = %.17g, (x, v) = (%.17g, %.17g)",
                               gp_model_type_name(m->type), t0, s->x, s->v);
    s->x = y[0];
    s->v = y[1];
    s->stuck = GP_FREE;
    return GP_OK;
}

gp_status gp_flow_free(const gp_model *m, const gp_flow_opts *o, double t0, double t1,
                       gp_state *s, gp_flow_record *rec, gp_error *err) {
    gp_ode_system sys = {.dim = 2, .rhs = free_rhs, .params = (void *)m};
    return gp_flow_integrate(m, &sys, o, t0, t1, s, rec, err);
}
