/* Private to the library: parameter checks of a dimensionless model that also say
 * which parameter failed, so that the case reader can name the key and its line; and the
 * helpers the models' own checks (gp_model_info.check) share. */
#ifndef GEARPI_MODEL_VALIDATE_H
#define GEARPI_MODEL_VALIDATE_H

#include "gearpi/model.h"

/* As gp_model_validate; on failure *param (if param is non-NULL) is the name of the
 * offending parameter as spelled in the case file ("zeta", "restitution", ...), a static
 * string. On success *param is NULL. */
gp_status gp_model_check(const gp_model *m, const char **param, gp_error *err);

/* A parameter by its case key and value. */
typedef struct gp_model_named {
    const char *name;
    double value;
} gp_model_named;

/* GP_ERR_INVALID "name = value: why", *param = name (param may be NULL). */
gp_status gp_model_fail(const char **param, const char *name, gp_error *err, const char *why,
                        double value);

/* The first of the n parameters that is not finite fails ("must be a finite number"). */
gp_status gp_model_check_finite(const gp_model_named *p, int n, const char **param,
                                gp_error *err);

#endif
