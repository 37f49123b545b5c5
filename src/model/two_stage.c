/* The registry entry of the two-stage gear train of docs/MODELS.md §8.1 (C5), state
 * (x1, x2, v1, v2), d = 4. It is d-dimensional (gp_model_info.dim): its parameters are
 * [model] keys in gp_model.train, its noise (the 2 x 2 D), grid and initial Gaussian the
 * case's nd description (gp_case_nd), and it runs on the d-dimensional engine through
 * gearpi/nd_train.h and the d-dimensional Monte Carlo. The period is the least common
 * period of the two meshes, 2 pi / omega_i, whose ratio must be rational. */
#include <math.h>
#include <stddef.h>

#include "gearpi/model.h"
#include "model/model_keys.h"

#define TWO_PI 6.283185307179586476925286766559

static double ts_period(const gp_model *m) {
    double ratio = m->train.omega1 / m->train.omega2;
    for (int q = 1; q <= 1000; q++) {
        double a = ratio * q;
        if (fabs(a - nearbyint(a)) <= 1e-9 * fmax(1.0, a) && nearbyint(a) >= 1.0)
            return TWO_PI * q / m->train.omega2;
    }
    return 0.0;
}

static double ts_accel(const gp_model *m, double t, double x, double v) {
    (void)m, (void)t, (void)x, (void)v;
    return 0.0; /* not a plane model: no (x, v) drift */
}

static gp_status ts_check(const gp_model *m, const char **param, gp_error *err) {
    const struct { const char *name; double v; int positive; } p[] = {
        {"zeta1", m->train.zeta1, 1}, {"zeta2", m->train.zeta2, 1}, {"nu", m->train.nu, 1},
        {"omega1", m->train.omega1, 1}, {"omega2", m->train.omega2, 1},
        {"kappa1_hi", m->train.kappa1_hi, 1}, {"kappa1_lo", m->train.kappa1_lo, 1},
        {"kappa2_hi", m->train.kappa2_hi, 1}, {"kappa2_lo", m->train.kappa2_lo, 1},
        {"mu1", m->train.mu1, 0}, {"mu2", m->train.mu2, 0}, {"f1", m->train.f1, 0},
        {"f2", m->train.f2, 0}};
    if (param)
        *param = NULL;
    for (size_t i = 0; i < sizeof p / sizeof p[0]; i++)
        if (!isfinite(p[i].v) || (p[i].positive && !(p[i].v > 0))) {
            if (param)
                *param = p[i].name;
            return gp_error_set(err, GP_ERR_INVALID, "%s = %g: must be %s", p[i].name, p[i].v,
                                p[i].positive ? "positive" : "finite");
        }
    const double duty[2] = {m->train.duty1, m->train.duty2};
    for (int i = 0; i < 2; i++)
        if (!(duty[i] > 0 && duty[i] < 1)) {
            if (param)
                *param = i ? "duty2" : "duty1";
            return gp_error_set(err, GP_ERR_INVALID, "duty%d = %g: must be in (0, 1)", i + 1,
                                duty[i]);
        }
    if (!(ts_period(m) > 0)) {
        if (param)
            *param = "omega2";
        return gp_error_set(err, GP_ERR_INVALID, "omega1 / omega2 = %.15g: the mesh "
                            "frequencies must be in a rational ratio p/q (q <= 1000)",
                            m->train.omega1 / m->train.omega2);
    }
    return GP_OK;
}

static gp_status ts_flow(const gp_model *m, const gp_flow_opts *o, double t0, double t1,
                         gp_state *s, gp_flow_record *rec, gp_error *err) {
    (void)m, (void)o, (void)t0, (void)t1, (void)s, (void)rec;
    return gp_error_set(err, GP_ERR_UNSUPPORTED,
                        "the two-stage train (docs/MODELS.md §8.1) has the state (x1, x2, v1, "
                        "v2), not (x, v): its noise-free flow is gearpi/det_nd.h's");
}

static const gp_case_key ts_keys[] = {
    GP_MODEL_KEY("duty1", GP_CASE_KEY_FROM_PHYSICAL, train.duty1, "mesh 1 duty fraction, in (0, 1)"),
    GP_MODEL_KEY("duty2", GP_CASE_KEY_FROM_PHYSICAL, train.duty2, "mesh 2 duty fraction, in (0, 1)"),
    GP_MODEL_KEY("f1", GP_CASE_KEY_FROM_PHYSICAL, train.f1, "stage 1 load r1 T_in / (J1 w1^2 b)"),
    GP_MODEL_KEY("f2", GP_CASE_KEY_FROM_PHYSICAL, train.f2, "stage 2 load r4 T_out / (J4 w1^2 b)"),
    GP_MODEL_KEY("kappa1_hi", GP_CASE_KEY_FROM_PHYSICAL, train.kappa1_hi, "mesh 1 stiffness in the first duty1"),
    GP_MODEL_KEY("kappa1_lo", GP_CASE_KEY_FROM_PHYSICAL, train.kappa1_lo, "mesh 1 stiffness for the rest"),
    GP_MODEL_KEY("kappa2_hi", GP_CASE_KEY_FROM_PHYSICAL, train.kappa2_hi, "mesh 2 stiffness in the first duty2"),
    GP_MODEL_KEY("kappa2_lo", GP_CASE_KEY_FROM_PHYSICAL, train.kappa2_lo, "mesh 2 stiffness for the rest"),
    GP_MODEL_KEY("mu1", GP_CASE_KEY_FROM_PHYSICAL, train.mu1, "m2 / m12: stage 2's force on stage 1"),
    GP_MODEL_KEY("mu2", GP_CASE_KEY_FROM_PHYSICAL, train.mu2, "m1 / m12: stage 1's force on stage 2"),
    GP_MODEL_KEY("nu", GP_CASE_KEY_FROM_PHYSICAL, train.nu, "w2 / w1: stage 2's natural frequency over stage 1's"),
    GP_MODEL_KEY("omega1", GP_CASE_KEY_FROM_PHYSICAL, train.omega1, "mesh 1 frequency (time scaled by w1)"),
    GP_MODEL_KEY("omega2", GP_CASE_KEY_FROM_PHYSICAL, train.omega2, "mesh 2 frequency, omega1 z3 / z2 (rational ratio)"),
    GP_MODEL_KEY("zeta1", GP_CASE_KEY_FROM_PHYSICAL, train.zeta1, "stage 1 damping ratio, > 0"),
    GP_MODEL_KEY("zeta2", GP_CASE_KEY_FROM_PHYSICAL, train.zeta2, "stage 2 damping ratio, > 0"),
};

const gp_model_info gp_model_two_stage = {
    .name = "two-stage",
    .summary = "two-stage gear train, docs/MODELS.md §8.1: state (x1, x2, v1, v2)",
    .coords = {"x1", "v1"},
    .period = ts_period,
    .accel = ts_accel,
    .check = ts_check,
    .flow = ts_flow,
    .keys = ts_keys,
    .n_keys = GP_MODEL_N_KEYS(ts_keys),
    .dim = 4,
};
