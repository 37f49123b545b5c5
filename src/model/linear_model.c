/* The registry entry of the generic linear model of docs/MODELS.md §8.3,
 * x'' + C x' + K x = f + xi with E[xi xi^T] = D delta, on the state (x_1..x_N, v_1..v_N)
 * of dimension d = 2 N (N = dof). It is d-dimensional (gp_model_info.dim): its matrices,
 * its grid and its initial Gaussian are the case's nd description (gp_case_nd, case.h;
 * keys in src/case/case_keys.c), not gp_model's, and it runs on the d-dimensional
 * engine (nd.h) and Monte Carlo (mc_nd.h). It has no excitation: the period T = 2 pi
 * (of the unit natural frequency) only gives case times written in T a meaning. */
#include <stddef.h>

#include "gearpi/model.h"

#define TWO_PI 6.283185307179586476925286766559

static double linear_period(const gp_model *m) {
    (void)m;
    return TWO_PI;
}

static double linear_accel(const gp_model *m, double t, double x, double v) {
    (void)m, (void)t, (void)x, (void)v;
    return 0.0; /* not a plane model: no (x, v) drift */
}

static gp_status linear_check(const gp_model *m, const char **param, gp_error *err) {
    (void)m, (void)err; /* the matrices are checked with the case (gp_case_nd_check) */
    if (param)
        *param = NULL;
    return GP_OK;
}

static gp_status linear_flow(const gp_model *m, const gp_flow_opts *o, double t0, double t1,
                             gp_state *s, gp_flow_record *rec, gp_error *err) {
    (void)m, (void)o, (void)t0, (void)t1, (void)s, (void)rec;
    return gp_error_set(err, GP_ERR_UNSUPPORTED,
                        "the linear model (docs/MODELS.md §8.3) has a state of dimension "
                        "2 dof, not (x, v): its noise-free flow is gearpi/det_nd.h's");
}

const gp_model_info gp_model_linear = {
    .name = "linear",
    .summary = "x'' + C x' + K x = f + xi, E[xi xi^T] = D delta: N dof, state (x_1..x_N, "
               "v_1..v_N)",
    .coords = {"x1", "v1"},
    .period = linear_period,
    .accel = linear_accel,
    .check = linear_check,
    .flow = linear_flow,
    .keys = NULL,
    .n_keys = 0,
    .dim = GP_MODEL_DIM_DOF,
};
