/* The naive baseline (naive_pi.h): dense path integration with the closed-form transition
 * of MODELS.md §3.2, everything recomputed at every step. The covariance follows the rule of
 * MODELS.md §3.2 (contact, separated, or contact with the equivalent stiffness
 * kappa_e = (dt_e / dt) kappa for a step that changes regime), kappa being the mean
 * stiffness over the step; the formulas themselves are the library's (transition.h), as
 * this baseline differs from the engine in the algorithm, not in the model. */
#include "naive_pi.h"

#include <math.h>
#include <string.h>

#include "pi/source/transition.h"

static const double two_pi = 6.28318530717958647692;

/* Mean stiffness (1/dt) * integral of kappa(t) over [t0, t0 + dt]. */
static double mean_stiffness(const gp_model *m, double t0, double dt) {
    double sw[64], t1 = t0 + dt, sum = 0.0, a = t0;
    int n = gp_model_switch_times(m, t0, t1, sw, 64);
    if (n > 64)
        n = 64;
    for (int i = 0; i <= n; i++) {
        double b = i < n ? sw[i] : t1;
        if (b > a)
            sum += (b - a) * gp_model_stiffness(m, 0.5 * (a + b));
        a = b;
    }
    return sum / dt;
}

gp_status naive_pi_steps(const gp_model *m, double D, const gp_grid *g, const gp_flow_opts *flow,
                         double t0, double dt, long steps, double *p, double *work,
                         gp_error *err) {
    int n = g->n;
    for (long s = 0; s < steps; s++) {
        double t = t0 + (double)s * dt;
        double kappa = mean_stiffness(m, t, dt);
        memset(work, 0, (size_t)n * sizeof *work);
        for (int j = 0; j < n; j++) { /* source point X_j */
            double xj = g->x[j % g->nx], vj = g->v[j / g->nx];
            gp_state st = {xj, vj, GP_FREE};
            gp_flow_record rec;
            gp_status status = gp_model_flow(m, flow, t, t + dt, &st, &rec, err);
            if (status != GP_OK)
                return status;
            double cov[3];
            double tc = rec.time_in_contact;
            if (rec.contact_crossings == 0) {
                if (fabs(xj) >= 1.0)
                    gp_cf_covariance_contact(kappa, m->alpha, D, dt, cov);
                else
                    gp_cf_covariance_free(m->alpha, D, dt, cov);
            } else if (tc > 1e-12 * dt) {
                gp_cf_covariance_contact((tc < dt ? tc / dt : 1.0) * kappa, m->alpha, D, dt, cov);
            } else {
                gp_cf_covariance_free(m->alpha, D, dt, cov);
            }
            double det = cov[0] * cov[2] - cov[1] * cov[1];
            if (!(det > 0.0))
                return gp_error_set(err, GP_ERR_NUMERIC, "naive PI: covariance not positive");
            double ia = cov[2] / det, ib = -cov[1] / det, ic = cov[0] / det;
            double c = g->w[j] * p[j] / (two_pi * sqrt(det));
            for (int i = 0; i < n; i++) { /* every target point X_i */
                double dx = g->x[i % g->nx] - st.x, dv = g->v[i / g->nx] - st.v;
                work[i] += c * exp(-0.5 * (ia * dx * dx + 2.0 * ib * dx * dv + ic * dv * dv));
            }
        }
        memcpy(p, work, (size_t)n * sizeof *p);
    }
    return GP_OK;
}
