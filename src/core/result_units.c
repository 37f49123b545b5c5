/* A result in physical units (see gp_result_to_physical in gearpi/result.h, docs/UNITS.md):
 * every number with a unit multiplied by its scale, the densities divided by the Jacobian
 * of the change of variables so that they integrate to the same probabilities. */
#include "gearpi/result.h"

#include <math.h>
#include <stddef.h>

#define UM_PER_M 1e6

static void scale(double *p, size_t n, double f) {
    if (!p)
        return;
    for (size_t i = 0; i < n; i++)
        p[i] *= f;
}

/* Rates (per unit time) and mean speeds of a reliability record. */
static void reliability(gp_reliability *a, double rate, double vel) {
    a->rate_separation *= rate;
    a->rate_recontact *= rate;
    a->rate_back_impact *= rate;
    a->mean_back_speed *= vel;
    for (int k = 0; k < 2; k++) {
        a->rate_wall[k] *= rate;
        a->mean_wall_speed[k] *= vel;
    }
}

gp_status gp_result_to_physical(gp_result *r, gp_error *err) {
    if (!r->has_physical)
        return gp_error_set(err, GP_ERR_INVALID,
                            "the result has no physical scales (its case had no [physical] "
                            "section: give the gear data there, docs/UNITS.md)");
    if (r->in_physical)
        return gp_error_set(err, GP_ERR_INVALID, "the result is in physical units already");
    const gp_physical_scales *s = &r->physical;
    double L = s->length * UM_PER_M, V = s->velocity, T = s->time, R = s->w0;
    if (!(L > 0 && V > 0 && T > 0 && R > 0) || !isfinite(L * V * T * R))
        return gp_error_set(err, GP_ERR_INVALID,
                            "the result's physical scales are not positive (length %g m, "
                            "velocity %g m/s, time %g s)",
                            s->length, V, T);
    double per_area = 1 / (L * V), per_L = 1 / L, per_V = 1 / V;
    r->period *= T;
    r->dt *= T;
    r->rate_window *= T;
    r->display.x_lo *= L;
    r->display.x_hi *= L;
    r->display.v_lo *= V;
    r->display.v_hi *= V;
    size_t nn = (size_t)r->n_native, nj = (size_t)r->display.nx * (size_t)r->display.nv;
    scale(r->native_x, nn, L);
    scale(r->native_v, nn, V);
    scale(r->native_w, nn, L * V);
    for (int i = 0; i < r->n_frames; i++) {
        gp_frame *f = &r->frames[i];
        f->t *= T;
        f->mean[0] *= L;
        f->mean[1] *= V;
        f->mean_se[0] *= L;
        f->mean_se[1] *= V;
        double cf[3] = {L * L, L * V, V * V};
        for (int k = 0; k < 3; k++) {
            f->cov[k] *= cf[k];
            f->cov_se[k] *= cf[k];
        }
        scale(f->joint, nj, per_area);
        scale(f->joint_se, nj, per_area);
        scale(f->marginal_x, (size_t)r->display.nx, per_L);
        scale(f->marginal_x_se, (size_t)r->display.nx, per_L);
        scale(f->marginal_v, (size_t)r->display.nv, per_V);
        scale(f->marginal_v_se, (size_t)r->display.nv, per_V);
        scale(f->native, nn, per_area);
        reliability(&f->reliability, R, V);
        reliability(&f->reliability_se, R, V);
        scale(f->impact_speed, GP_IMPACT_BINS, per_V);
        scale(f->impact_speed_hi, GP_IMPACT_BINS, per_V);
    }
    scale(r->history_t, (size_t)r->n_history, T);
    r->period_t0 *= T;
    r->period_t1 *= T;
    reliability(&r->period_reliability, R, V);
    reliability(&r->period_reliability_se, R, V);
    r->absorb.level *= L;
    size_t ns = (size_t)r->n_survival;
    scale(r->survival_t, ns, T);
    scale(r->first_passage, ns, R);
    scale(r->first_passage_se, ns, R);
    r->steady.escape_rate *= R;
    r->steady.mean_first_passage *= T;
    r->in_physical = 1;
    return GP_OK;
}
