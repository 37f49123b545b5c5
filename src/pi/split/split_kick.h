/* The velocity kick of the split scheme (split_method.c, MODELS.md §3.6) at a fixed
 * displacement, from the model's own acceleration (gp_model_accel), and the model's
 * linear damping. Private to the scheme. */
#ifndef GEARPI_PI_SPLIT_KICK_H
#define GEARPI_PI_SPLIT_KICK_H

#include "gearpi/error.h"
#include "gearpi/model.h"

typedef struct gp_split_kick {
    gp_model model;
    double period; /* T: the quadrature's pieces are at most T / 16 long */
    double c;      /* the damping: accel(t, x, v) = accel(t, x, 0) - c v */
} gp_split_kick;

/* Fill k for model m on displacements [x_lo, x_hi]: the damping c from the acceleration,
 * GP_ERR_UNSUPPORTED if the drift is not of the form F(t, x) - c v with a constant c > 0
 * (checked at sample points to 1e-9). */
gp_status gp_split_kick_init(gp_split_kick *k, const gp_model *m, double x_lo, double x_hi,
                             gp_error *err);

/* int_{t0}^{t1} accel(t, x, 0) dt: the velocity change over [t0, t1] at fixed x without
 * the damping (gp_nd_kick_fn: z[0] is x, ctx a gp_split_kick). 8-point Gauss-Legendre on
 * the pieces between the model's switch times, each cut to at most T / 16: exact to
 * rounding for a square-wave stiffness and a harmonic load (the integrand is smooth on
 * each piece). */
double gp_split_kick_v(const double *z, double t0, double t1, void *ctx);

#endif
