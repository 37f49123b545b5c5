/* Flow of the smoothed-backlash model (MODELS.md §2.1):
 * x'' + 2 zeta x' + (1 + eps cos wt)(a0 + a1 x + a3 x^3) = f0 + f1 cos wt,
 * a smooth ODE integrated by the adaptive Dormand–Prince 5(4) pair without events; the
 * forcing's cos(w t) of the stages by the addition theorem from one base instant. */
#include "gearpi/model.h"
#include "model/flow_impl.h"
#include "model/model_keys.h"
#include "model/trig_small.h"
#include "model/validate.h"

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

/* With the excitation of MODELS.md §8.4: kappa(t) g_c(x - e(t)) = F(t) - 2 zeta v - x''. */
static double excited_accel(const gp_model *m, double t, double x, double v) {
    const double y = x - gp_model_te(m, t, NULL);
    const double g = m->a0 + y * (m->a1 + m->a3 * y * y);
    return gp_model_load(m, t) - 2.0 * m->zeta * v - gp_model_stiffness(m, t) * g;
}

static int excited_rhs(double t, const double *y, double *dydt, void *params) {
    const gp_model *m = params;
    dydt[0] = y[1];
    dydt[1] = excited_accel(m, t, y[0], y[1]);
    return isfinite(dydt[1]) ? 0 : -1;
}

/* The excited flow: the integrator between the tables' breakpoints (where the vector field
 * has a kink or a jump), never across one. */
static gp_status flow_excited(const gp_model *m, const gp_flow_opts *o, double t0, double t1,
                              gp_state *s, gp_flow_record *rec, gp_error *err) {
    gp_ode_system sys = {.dim = 2, .rhs = excited_rhs, .params = (void *)m};
    const int dir = (t1 >= t0) ? 1 : -1;
    double t = t0;
    long steps = 0;
    while (t != t1) {
        const double ts = gp_next_switch(m, t, dir);
        const int at_switch = (dir > 0) ? (ts < t1) : (ts > t1);
        const double te = at_switch ? ts : t1;
        gp_state next = *s;
        gp_status st = gp_flow_integrate(m, &sys, o, t, te, &next, rec, err);
        steps += rec->steps;
        if (st != GP_OK)
            return st;
        *s = next;
        t = te;
        if (at_switch)
            rec->switches++;
    }
    rec->steps = steps;
    return GP_OK;
}

gp_status gp_flow_smooth(const gp_model *m, const gp_flow_opts *o, double t0, double t1,
                         gp_state *s, gp_flow_record *rec, gp_error *err) {
    if (gp_model_excitation(m))
        return flow_excited(m, o, t0, t1, s, rec, err);
    smooth_params p = {.m = m, .forced = (m->f1 != 0.0 || m->eps != 0.0), .have_base = 0};
    gp_ode_system sys = {.dim = 2, .rhs = smooth_rhs, .params = &p};
    return gp_flow_integrate(m, &sys, o, t0, t1, s, rec, err);
}

/* ---- the model's entry (model.h, src/model/models.def) ------------------------------ */

static const double two_pi = 6.283185307179586476925286766559;

static double smooth_period(const gp_model *m) {
    return m->load_base > 1 ? gp_model_case_period(m) : two_pi / m->omega;
}

static double smooth_stiffness(const gp_model *m, double t) {
    if (m->stiffness_kind != GP_STIFFNESS_OWN)
        return gp_excited_stiffness(m, t);
    return 1.0 + m->eps * cos(m->omega * t);
}

static double smooth_accel(const gp_model *m, double t, double x, double v) {
    if (gp_model_excitation(m))
        return excited_accel(m, t, x, v);
    const double c = cos(m->omega * t);
    const double g = m->a0 + x * (m->a1 + m->a3 * x * x);
    return m->f0 + m->f1 * c - 2.0 * m->zeta * v - (1.0 + m->eps * c) * g;
}

/* Finite values, damping and frequency > 0, a stiffness that stays positive. */
static gp_status smooth_check(const gp_model *m, const char **param, gp_error *err) {
    gp_model_named p[] = {{"zeta", m->zeta}, {"eps", m->eps}, {"omega", m->omega},
                          {"f0", m->f0},     {"f1", m->f1},   {"a0", m->a0},
                          {"a1", m->a1},     {"a3", m->a3}};
    gp_status st = gp_model_check_finite(p, (int)(sizeof p / sizeof p[0]), param, err);
    if (st != GP_OK)
        return st;
    if (!(m->zeta > 0))
        return gp_model_fail(param, "zeta", err, "damping must be positive", m->zeta);
    if (!(m->omega > 0))
        return gp_model_fail(param, "omega", err, "frequency must be positive", m->omega);
    if (m->stiffness_kind == GP_STIFFNESS_OWN && !(fabs(m->eps) < 1))
        return gp_model_fail(param, "eps", err,
                             "|eps| must be below 1 (stiffness 1 + eps cos wt must stay positive)",
                             m->eps);
    return gp_excitation_check(m, param, err);
}

/* a0 a1 a3 are read by hand: given, or computed by [fit] */
static const gp_case_key smooth_keys[] = {
    GP_MODEL_KEY("a0", GP_CASE_KEY_CUSTOM, a0,
                 "cubic backlash law a0 + a1 x + a3 x^3; or a [fit] section"),
    GP_MODEL_KEY("a1", GP_CASE_KEY_CUSTOM, a1, "cubic backlash coefficient of x; or a [fit] section"),
    GP_MODEL_KEY("a3", GP_CASE_KEY_CUSTOM, a3,
                 "cubic backlash coefficient of x^3; or a [fit] section"),
    GP_MODEL_KEY("eps", 0, eps, "relative amplitude of the harmonic mesh stiffness, |eps| < 1"),
    GP_MODEL_KEY("f0", GP_CASE_KEY_FROM_PHYSICAL, f0, "static load (smooth: before subtracting a0)"),
    GP_MODEL_KEY("f1", GP_CASE_KEY_FROM_PHYSICAL, f1, "harmonic load (rattle: excitation amplitude)"),
    GP_EXCITATION_LOAD_KEYS,
    GP_MODEL_KEY("omega", GP_CASE_KEY_FROM_PHYSICAL, omega,
                 "excitation frequency over natural frequency, > 0"),
    GP_EXCITATION_STIFFNESS_KEYS,
    GP_EXCITATION_TE_KEYS,
    GP_MODEL_KEY("zeta", GP_CASE_KEY_FROM_PHYSICAL, zeta, "damping ratio, > 0"),
};

const gp_model_info gp_model_smooth = {
    .name = "smooth",
    .summary = "x'' + 2 zeta x' + (1 + eps cos wt)(a0 + a1 x + a3 x^3) = f0 + f1 cos wt + xi",
    .coords = {"x", "v"},
    .period = smooth_period,
    .stiffness = smooth_stiffness,
    .accel = smooth_accel,
    .switch_times = gp_square_wave_switch_times, /* the tables' breakpoints, if any */
    .impact = GP_MODEL_CONTACT,
    .check = smooth_check,
    .flow = gp_flow_smooth,
    .keys = smooth_keys,
    .n_keys = GP_MODEL_N_KEYS(smooth_keys),
};
