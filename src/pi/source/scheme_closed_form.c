/* The closed-form Gaussian scheme of the piecewise-linear model (MODELS.md §3.2, source chapter 3):
 * q(. | X_j) is Gaussian with the mean = the deterministic state after one step
 * (gp_model_flow: event-located RK 4(5), contact crossings and stiffness switches exact) and
 * the covariance of the damped linear oscillator of the step's regime (transition.h):
 * in contact throughout: stiffness kappa; separated throughout: zero stiffness; a step that
 * crosses |x| = 1: the contact formula with kappa_e = (dt_e / dt) kappa, dt_e the time the
 * mean trajectory spends in contact. kappa is the step's mean stiffness
 * (1/dt) * integral of kappa(t) over the step: the square wave's own value when no switch
 * falls inside the step (dt a divisor of duty*T and of (1 - duty)*T, as in the source),
 * and a time average when one does. */
#include <math.h>
#include <stdlib.h>

#include "pi/source/gauss_column.h"
#include "pi/source/source_scheme.h"

typedef struct cf_state {
    double kappa; /* mean stiffness over the step */
} cf_state;

static gp_status cf_prepare(const gp_source_step *s, void **state, gp_error *err) {
    cf_state *c = malloc(sizeof *c);
    if (!c)
        return gp_error_set(err, GP_ERR_NOMEM, "closed-form scheme: out of memory");
    double sw[64];
    double t1 = s->t0 + s->dt;
    int n = gp_model_switch_times(s->model, s->t0, t1, sw, 64);
    if (n > 64)
        n = 64;
    double sum = 0.0, a = s->t0;
    for (int i = 0; i <= n; i++) {
        double b = i < n ? sw[i] : t1;
        if (b > a)
            sum += (b - a) * gp_model_stiffness(s->model, 0.5 * (a + b));
        a = b;
    }
    c->kappa = sum / s->dt;
    *state = c;
    return GP_OK;
}

static long cf_items(const gp_source_step *s, const void *state) {
    (void)state;
    return s->grid->n;
}

static gp_status cf_item(const gp_source_step *s, const void *state, long item, gp_op_sink *sink,
                         gp_error *err) {
    const cf_state *c = state;
    const gp_grid *g = s->grid;
    int j = (int)item;
    gp_state st = {g->x[j % g->nx], g->v[j / g->nx], GP_FREE};
    gp_flow_record rec;
    gp_status status = gp_model_flow(s->model, s->flow, s->t0, s->t0 + s->dt, &st, &rec, err);
    if (status != GP_OK)
        return gp_error_prefix(err, "closed-form transition from (%g, %g) at t = %g",
                               g->x[j % g->nx], g->v[j / g->nx], s->t0);
    gp_gauss2 q = {{st.x, st.v}, {0, 0, 0}};
    double alpha = s->model->alpha;
    double tc = rec.time_in_contact;
    if (rec.contact_crossings == 0) {
        const double u = g->x[j % g->nx] - gp_model_te(s->model, s->t0, NULL);
        if (u >= 1.0 || u <= -gp_model_coast(s->model)) /* MODELS.md §8.4: u = x - e(t) */
            gp_cf_covariance_contact(c->kappa, alpha, s->D, s->dt, q.cov);
        else
            gp_cf_covariance_free(alpha, s->D, s->dt, q.cov);
    } else if (tc > 1e-12 * s->dt) {
        double frac = tc < s->dt ? tc / s->dt : 1.0;
        gp_cf_covariance_contact(frac * c->kappa, alpha, s->D, s->dt, q.cov);
    } else {
        gp_cf_covariance_free(alpha, s->D, s->dt, q.cov);
    }
    return gp_gauss_column(s, j, &q, sink, err);
}

const gp_source_scheme gp_source_scheme_closed_form = {
    .info = {.name = "closed-form",
             .summary = "piecewise model: Gaussian q, mean from the event-located flow, "
                        "closed-form covariance by contact regime (MODELS.md 3.2)",
             .models = 1u << GP_MODEL_PIECEWISE,
             .normalize_default = 1,
             /* regime covariances of a stiffness constant over the step (MODELS.md §3.2):
              * a step table, the transmission error (a shift of the linear pieces), load
              * harmonics (the mean is the flow's) and the coast clearance hold; a stiffness
              * that varies within a step (Fourier, linear table) does not */
             .excitation = GP_EXCITATION_TABLE_STEP | GP_EXCITATION_TE | GP_EXCITATION_LOAD |
                           GP_EXCITATION_COAST},
    .prepare = cf_prepare,
    .n_items = cf_items,
    .item = cf_item,
    .release = free,
};
