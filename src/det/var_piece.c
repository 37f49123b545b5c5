/* The pieces of a variational flow between its events (det_impl.h), shared by the plane
 * models' flow (lyapunov_flow.c) and the d-dimensional one (det_nd.c): the state and its
 * tangent vectors integrated together, Y' = J(t, y) Y, by the event-located RK 4(5)
 * integrator of ode.h within one mode, the call's step budget and step hint carried from
 * piece to piece. */
#include <math.h>
#include <string.h>

#include "gearpi/lyapunov.h"
#include "gearpi/ode.h"
#include "det/det_impl.h"

int gp_var_tangent_rhs(int d, int k, const double *J, const double *y, double *dydt) {
    for (int j = 0; j < k; j++) {
        const double *Y = y + d + j * d;
        double *dY = dydt + d + j * d;
        for (int r = 0; r < d; r++) {
            double acc = 0.0;
            for (int q = 0; q < d; q++)
                acc += J[r * d + q] * Y[q];
            dY[r] = acc;
        }
    }
    for (int i = 0; i < d * (1 + k); i++)
        if (!isfinite(dydt[i]))
            return 1;
    return 0;
}

gp_status gp_var_piece(gp_var_pieces *p, gp_ode_system *sys, double *t, double te,
                       gp_var_state *s, int *fired, const char *what, int plane,
                       gp_error *err) {
    const int d = s->dim;
    sys->dim = d * (1 + s->k);
    double y[GP_ODE_MAX_DIM];
    memcpy(y, s->y, (size_t)d * sizeof *y);
    memcpy(y + d, s->tangent, (size_t)(d * s->k) * sizeof *y);
    gp_ode_opts oo;
    gp_ode_opts_default(&oo);
    oo.rtol = p->o->rtol;
    oo.atol = p->o->atol;
    oo.h_max = p->o->h_max;
    oo.h_init = p->h_hint;
    oo.max_steps = p->o->max_steps - p->used;
    if (oo.max_steps <= 0)
        return gp_error_set(err, GP_ERR_STEP, "%s: step budget of %ld used up at t = %.17g",
                            what, p->o->max_steps, *t);
    gp_ode_event ev;
    gp_ode_stats stats;
    gp_status st = gp_ode_integrate(sys, &oo, *t, te, y, &ev, &stats, err);
    p->used += stats.steps + stats.rejected;
    p->rec->steps += stats.steps;
    if (st != GP_OK)
        return plane ? gp_error_prefix(err, "%s from t = %.17g, (x, v) = (%.17g, %.17g)", what,
                                       *t, s->y[0], s->y[1])
                     : gp_error_prefix(err, "%s from t = %.17g", what, *t);
    if (stats.h_last > 0.0)
        p->h_hint = stats.h_last;
    memcpy(s->y, y, (size_t)d * sizeof *y);
    memcpy(s->tangent, y + d, (size_t)(d * s->k) * sizeof *y);
    *fired = ev.guard;
    *t = (ev.guard >= 0) ? ev.t : te;
    return GP_OK;
}
