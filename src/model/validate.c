/* Checks of the dimensionless model parameters of MODELS.md §2: finite values, positive
 * damping and frequency, positive stiffness phases, a duty ratio inside (0, 1), a
 * harmonic stiffness that stays positive (|eps| < 1), restitution in (0, 1].
 * The rattle model ignores omega (its period is 2 pi). */
#include "model/validate.h"

#include <math.h>
#include <stddef.h>

typedef struct {
    const char *name;
    double value;
} named;

static gp_status fail(const char **param, const char *name, gp_error *err, const char *why,
                      double value) {
    if (param)
        *param = name;
    return gp_error_set(err, GP_ERR_INVALID, "%s = %.15g: %s", name, value, why);
}

static gp_status check_finite(const named *p, int n, const char **param, gp_error *err) {
    for (int i = 0; i < n; i++)
        if (!isfinite(p[i].value))
            return fail(param, p[i].name, err, "must be a finite number", p[i].value);
    return GP_OK;
}

gp_status gp_model_check(const gp_model *m, const char **param, gp_error *err) {
    if (param)
        *param = NULL;
    if (!m)
        return gp_error_set(err, GP_ERR_INVALID, "no model given");
    gp_status st;
    switch (m->type) {
    case GP_MODEL_SMOOTH: {
        named p[] = {{"zeta", m->zeta}, {"eps", m->eps}, {"omega", m->omega}, {"f0", m->f0},
                     {"f1", m->f1},     {"a0", m->a0},   {"a1", m->a1},       {"a3", m->a3}};
        if ((st = check_finite(p, (int)(sizeof p / sizeof p[0]), param, err)) != GP_OK)
            return st;
        if (!(m->zeta > 0))
            return fail(param, "zeta", err, "damping must be positive", m->zeta);
        if (!(m->omega > 0))
            return fail(param, "omega", err, "frequency must be positive", m->omega);
        if (!(fabs(m->eps) < 1))
            return fail(param, "eps", err,
                        "|eps| must be below 1 (stiffness 1 + eps cos wt must stay positive)",
                        m->eps);
        return GP_OK;
    }
    case GP_MODEL_PIECEWISE: {
        named p[] = {{"alpha", m->alpha},   {"f0", m->f0},         {"f1", m->f1},
                     {"omega", m->omega},   {"kappa1", m->kappa1}, {"kappa2", m->kappa2},
                     {"duty", m->duty}};
        if ((st = check_finite(p, (int)(sizeof p / sizeof p[0]), param, err)) != GP_OK)
            return st;
        if (!(m->alpha > 0))
            return fail(param, "alpha", err, "damping must be positive", m->alpha);
        if (!(m->omega > 0))
            return fail(param, "omega", err, "frequency must be positive", m->omega);
        if (!(m->kappa1 > 0))
            return fail(param, "kappa1", err, "stiffness must be positive", m->kappa1);
        if (!(m->kappa2 > 0))
            return fail(param, "kappa2", err, "stiffness must be positive", m->kappa2);
        if (!(m->duty > 0 && m->duty < 1))
            return fail(param, "duty", err, "duty ratio Th/T must lie in (0, 1)", m->duty);
        return GP_OK;
    }
    case GP_MODEL_RATTLE: {
        named p[] = {{"alpha", m->alpha},
                     {"f0", m->f0},
                     {"f1", m->f1},
                     {"restitution", m->restitution}};
        if ((st = check_finite(p, (int)(sizeof p / sizeof p[0]), param, err)) != GP_OK)
            return st;
        if (!(m->alpha > 0))
            return fail(param, "alpha", err, "damping must be positive", m->alpha);
        if (!(m->restitution > 0 && m->restitution <= 1))
            return fail(param, "restitution", err, "restitution must lie in (0, 1]",
                        m->restitution);
        return GP_OK;
    }
    }
    if (param)
        *param = "type";
    return gp_error_set(err, GP_ERR_INVALID, "unknown model type %d", (int)m->type);
}

gp_status gp_model_validate(const gp_model *m, gp_error *err) {
    return gp_model_check(m, NULL, err);
}
