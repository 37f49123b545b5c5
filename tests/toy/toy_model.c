/* A toy model for the registry test (test_model_plugin.c): the linear oscillator
 * x'' + 2 zeta x' + x = f0 + f1 cos(omega t) + xi, compiled in by this file and one line of
 * tests/toy/toy_models.def, nothing else. It reuses gp_model's zeta, omega, f0 and f1. */
#include <math.h>
#include <stddef.h>

#include "gearpi/model.h"
#include "model/flow_impl.h"
#include "model/model_keys.h"
#include "model/validate.h"

static double linear_period(const gp_model *m) {
    return 6.283185307179586476925286766559 / m->omega;
}

static double linear_accel(const gp_model *m, double t, double x, double v) {
    return m->f0 + m->f1 * cos(m->omega * t) - 2.0 * m->zeta * v - x;
}

static gp_status linear_check(const gp_model *m, const char **param, gp_error *err) {
    gp_model_named p[] = {{"zeta", m->zeta}, {"omega", m->omega}, {"f0", m->f0}, {"f1", m->f1}};
    gp_status st = gp_model_check_finite(p, 4, param, err);
    if (st != GP_OK)
        return st;
    if (!(m->zeta > 0))
        return gp_model_fail(param, "zeta", err, "damping must be positive", m->zeta);
    if (!(m->omega > 0))
        return gp_model_fail(param, "omega", err, "frequency must be positive", m->omega);
    return GP_OK;
}

static const gp_case_key linear_keys[] = { /* sorted by key */
    GP_MODEL_KEY("f0", 0, f0, "static load"),
    GP_MODEL_KEY("f1", 0, f1, "harmonic load"),
    GP_MODEL_KEY("omega", 0, omega, "excitation frequency over natural frequency, > 0"),
    GP_MODEL_KEY("zeta", 0, zeta, "damping ratio, > 0"),
};

const gp_model_info gp_model_toy_linear = {
    .name = "toy",
    .summary = "x'' + 2 zeta x' + x = f0 + f1 cos(omega t) + xi",
    .coords = {"x", "v"},
    .period = linear_period,
    .accel = linear_accel,
    .check = linear_check,
    .flow = gp_flow_free,
    .keys = linear_keys,
    .n_keys = GP_MODEL_N_KEYS(linear_keys),
};
