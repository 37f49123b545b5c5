/* Checks of the dimensionless model parameters of docs/MODELS.md §2: each model's own
 * check (gp_model_info.check, in its file) with the helpers here. */
#include "model/validate.h"

#include <math.h>
#include <stddef.h>

gp_status gp_model_fail(const char **param, const char *name, gp_error *err, const char *why,
                        double value) {
    if (param)
        *param = name;
    return gp_error_set(err, GP_ERR_INVALID, "%s = %.15g: %s", name, value, why);
}

gp_status gp_model_check_finite(const gp_model_named *p, int n, const char **param,
                                gp_error *err) {
    for (int i = 0; i < n; i++)
        if (!isfinite(p[i].value))
            return gp_model_fail(param, p[i].name, err, "must be a finite number", p[i].value);
    return GP_OK;
}

gp_status gp_model_check(const gp_model *m, const char **param, gp_error *err) {
    if (param)
        *param = NULL;
    if (!m)
        return gp_error_set(err, GP_ERR_INVALID, "no model given");
    const gp_model_info *info = gp_model_info_at((int)m->type);
    if (!info || !info->check) {
        if (param)
            *param = "type";
        return gp_error_set(err, GP_ERR_INVALID, "unknown model type %d", (int)m->type);
    }
    return info->check(m, param, err);
}

gp_status gp_model_validate(const gp_model *m, gp_error *err) {
    return gp_model_check(m, NULL, err);
}
