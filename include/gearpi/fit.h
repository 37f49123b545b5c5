/* Least-squares cubic for the smoothed backlash of MODELS.md §2.1: g_c(x) = a0 + a1 x + a3 x^3
 * fitted on n evenly spaced points of [lo, hi] to the one-sided contact law
 * g(x) = 0 for x <= x_c, g(x) = x - x_c for x > x_c. */
#ifndef GEARPI_FIT_H
#define GEARPI_FIT_H

#include "gearpi/error.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

#define GP_FIT_POINTS_DEFAULT 261 /* the source's fit of C2 (the case's [fit] points) */

typedef struct gp_fit {
    double a0, a1, a3; /* coefficients of g_c (dimensionless, like x) */
    double residual;   /* root-mean-square of g_c(x_i) - g(x_i) over the n points */
} gp_fit;

/* The contact law g(x) of MODELS.md §2.1 with contact point x_c. */
double gp_fit_contact_law(double x, double contact);

/* The fitted cubic g_c(x). */
double gp_fit_eval(const gp_fit *f, double x);

/* Fit on the points x_i = lo + i (hi - lo) / (n - 1), i = 0 .. n-1 (Householder QR of the
 * n x 3 design matrix). Needs finite lo < hi, finite contact, n >= 3; else GP_ERR_INVALID. */
gp_status gp_fit_backlash(double lo, double hi, double contact, int n, gp_fit *out,
                          gp_error *err);

GP_END_DECLS

#endif
