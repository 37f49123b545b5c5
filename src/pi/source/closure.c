/* Gaussian-closure transition of the smooth (cubic) model (MODELS.md §3.1, the source's
 * chapter 2): the first and second moments m_ij = E[x^i v^j] of
 *     x'' + 2 zeta x' + kap(t) (a1 x + a3 x^3) = F(t) + xi,
 *     kap = 1 + eps cos wt,  F = (f0 - a0) + (f1 - eps a0) cos wt,
 * obey moment equations that involve E[x^3], E[x^4], E[x^3 v]; Gaussian closure replaces
 * those by their values for a Gaussian with the same first two moments. The five
 * equations are integrated over one step from a point start (m20 = x^2, m11 = x v,
 * m02 = v^2) with the Dormand–Prince RK 4(5) of ode.h, and the transition density is the
 * Gaussian with the resulting mean and covariance. For a3 = 0 the closure is exact. */
#include "pi/source/transition.h"

#include "gearpi/ode.h"

#include <math.h>
#include <stddef.h>

/* Local error tolerances of the moment integration. The covariance is a difference
 * (var_x = m20 - m10^2), so it carries the error of m20 multiplied by m20 / var_x; the
 * tight relative tolerance keeps it far below what the path integration can see. */
#define CLOSURE_RTOL 1e-12
#define CLOSURE_ATOL 1e-14

typedef struct closure_params {
    double two_zeta, eps, omega, a1, a3, f0p, f1p, D;
} closure_params;

static int closure_rhs(double t, const double *m, double *dm, void *vp) {
    const closure_params *p = vp;
    double c = cos(p->omega * t);
    double kap = 1.0 + p->eps * c;
    double F = p->f0p + p->f1p * c;
    double m10 = m[0], m01 = m[1], m20 = m[2], m11 = m[3], m02 = m[4];
    double m10_2 = m10 * m10, m10_3 = m10_2 * m10;
    double Ex3 = 3.0 * m10 * m20 - 2.0 * m10_3;          /* E[x^3]   (Gaussian) */
    double Ex4 = 3.0 * m20 * m20 - 2.0 * m10_2 * m10_2;  /* E[x^4]   (Gaussian) */
    double Ex3v = 3.0 * m20 * m11 - 2.0 * m10_3 * m01;   /* E[x^3 v] (Gaussian) */
    dm[0] = m01;
    dm[1] = -p->two_zeta * m01 - kap * (p->a1 * m10 + p->a3 * Ex3) + F;
    dm[2] = 2.0 * m11;
    dm[3] = m02 - p->two_zeta * m11 - kap * (p->a1 * m20 + p->a3 * Ex4) + m10 * F;
    dm[4] = -2.0 * p->two_zeta * m02 - 2.0 * kap * (p->a1 * m11 + p->a3 * Ex3v) + 2.0 * m01 * F +
            p->D;
    for (int i = 0; i < 5; i++)
        if (!isfinite(dm[i]))
            return 1;
    return 0;
}

/* MODELS.md §8.4: kap(t) and F(t) = load(t) - kap(t) a0 of the model, and the restoring
 * law of y = x - e(t). With the moments of y (E[y] = m10 - e, E[y^2] = m20 - 2 e m10 + e^2,
 * E[y v] = m11 - e m01) the closure's Gaussian values E[y^3], E[y^4], E[y^3 v], and
 * E[x y] = E[y^2] + e E[y], E[x y^3] = E[y^4] + e E[y^3] (x = y + e). */
typedef struct excited_params {
    const gp_model *m;
    double D;
} excited_params;

static int excited_rhs(double t, const double *m, double *dm, void *vp) {
    const excited_params *p = vp;
    const gp_model *md = p->m;
    const double kap = gp_model_stiffness(md, t);
    const double F = gp_model_load(md, t) - kap * md->a0;
    const double e = gp_model_te(md, t, NULL);
    const double a1 = md->a1, a3 = md->a3, tz = 2.0 * md->zeta;
    const double m10 = m[0], m01 = m[1], m20 = m[2], m11 = m[3], m02 = m[4];
    const double y1 = m10 - e, y2 = m20 - 2.0 * e * m10 + e * e, yv = m11 - e * m01;
    const double y1_2 = y1 * y1, y1_3 = y1_2 * y1;
    const double Ey3 = 3.0 * y1 * y2 - 2.0 * y1_3;
    const double Ey4 = 3.0 * y2 * y2 - 2.0 * y1_2 * y1_2;
    const double Ey3v = 3.0 * y2 * yv - 2.0 * y1_3 * m01;
    dm[0] = m01;
    dm[1] = -tz * m01 - kap * (a1 * y1 + a3 * Ey3) + F;
    dm[2] = 2.0 * m11;
    dm[3] = m02 - tz * m11 - kap * (a1 * (y2 + e * y1) + a3 * (Ey4 + e * Ey3)) + m10 * F;
    dm[4] = -2.0 * tz * m02 - 2.0 * kap * (a1 * yv + a3 * Ey3v) + 2.0 * m01 * F + p->D;
    for (int i = 0; i < 5; i++)
        if (!isfinite(dm[i]))
            return 1;
    return 0;
}

/* The moments over [t0, t1] cut at the tables' breakpoints (never integrated across a
 * jump or a kink of the excitation). */
static gp_status excited_moments(const gp_model *m, double D, double t0, double t1,
                                 const gp_ode_opts *o, double *mom, gp_error *err) {
    excited_params p = {m, D};
    gp_ode_system sys = {.dim = 5, .rhs = excited_rhs, .n_guards = 0, .guards = NULL,
                         .params = &p};
    double sw[64];
    const int n = gp_model_switch_times(m, t0, t1, sw, 64);
    double a = t0;
    for (int i = 0; i <= n; i++) {
        const double b = (i < n && sw[i] < t1) ? sw[i] : t1;
        if (b > a) {
            gp_status st = gp_ode_integrate(&sys, o, a, b, mom, NULL, NULL, err);
            if (st != GP_OK)
                return st;
        }
        a = b;
    }
    return GP_OK;
}

gp_status gp_closure_transition(const gp_model *m, double D, double t0, double dt, double x,
                                double v, gp_gauss2 *q, gp_error *err) {
    if (!m || !q)
        return gp_error_set(err, GP_ERR_INVALID, "closure transition: NULL argument");
    if (m->type != GP_MODEL_SMOOTH)
        return gp_error_set(err, GP_ERR_INVALID,
                            "closure transition: needs the smooth (cubic) model, got %s",
                            gp_model_type_name(m->type) ? gp_model_type_name(m->type) : "?");
    if (!(D > 0.0) || !isfinite(D) || !(dt > 0.0) || !isfinite(dt) || !isfinite(t0) ||
        !isfinite(x) || !isfinite(v))
        return gp_error_set(err, GP_ERR_INVALID,
                            "closure transition: need D > 0, dt > 0 and finite t0, x, v "
                            "(D = %g, dt = %g, t0 = %g, x = %g, v = %g)",
                            D, dt, t0, x, v);
    closure_params p = {
        .two_zeta = 2.0 * m->zeta,
        .eps = m->eps,
        .omega = m->omega,
        .a1 = m->a1,
        .a3 = m->a3,
        .f0p = m->f0 - m->a0,
        .f1p = m->f1 - m->eps * m->a0,
        .D = D,
    };
    gp_ode_system sys = {.dim = 5, .rhs = closure_rhs, .n_guards = 0, .guards = NULL,
                         .params = &p};
    gp_ode_opts o;
    gp_ode_opts_default(&o);
    o.rtol = CLOSURE_RTOL;
    o.atol = CLOSURE_ATOL;
    double mom[5] = {x, v, x * x, x * v, v * v};
    gp_status st = gp_model_excitation(m)
                       ? excited_moments(m, D, t0, t0 + dt, &o, mom, err)
                       : gp_ode_integrate(&sys, &o, t0, t0 + dt, mom, NULL, NULL, err);
    if (st != GP_OK) {
        if (err)
            gp_error_prefix(err, "closure moments from (x, v) = (%.17g, %.17g) at t = %.17g", x,
                            v, t0);
        return st;
    }
    double var_x = mom[2] - mom[0] * mom[0];
    double cov_xv = mom[3] - mom[0] * mom[1];
    double var_v = mom[4] - mom[1] * mom[1];
    if (!(var_x > 0.0) || !(var_v > 0.0) || !(var_x * var_v - cov_xv * cov_xv > 0.0))
        return gp_error_set(err, GP_ERR_NUMERIC,
                            "closure covariance not positive definite from (x, v) = (%.17g, "
                            "%.17g) at t = %.17g after dt = %.17g: var_x = %.3g, cov_xv = %.3g, "
                            "var_v = %.3g",
                            x, v, t0, dt, var_x, cov_xv, var_v);
    q->mean[0] = mom[0];
    q->mean[1] = mom[1];
    q->cov[0] = var_x;
    q->cov[1] = cov_xv;
    q->cov[2] = var_v;
    return GP_OK;
}
