/* A gear pair under an Ornstein-Uhlenbeck load (docs/MODELS.md §8.2) as a nonlinear split
 * model of the d-dimensional engine (gearpi/nd_split.h):
 *     x'' + c x' + F(t, x) = eta,   d eta = -lambda eta dt + lambda sqrt(D) dW,
 * state (x, v, eta), d = 3, where x'' + c x' + F(t, x) = 0 is a plane model's drift
 * (gp_model_accel(m, t, x, v) = -F(t, x) - c v with a constant c > 0: the smooth and the
 * piecewise models). The split: the shift x += v h/2 (row x), the kick
 * v += -int F(t, x) dt at fixed x (row v, exact across the switches of a square-wave
 * stiffness), and the exact OU step of the block (v, eta): v' = -c v + eta,
 * eta' = -lambda eta + noise of intensity lambda^2 D. ABOBA order. Numerics only. */
#ifndef GEARPI_ND_OU_H
#define GEARPI_ND_OU_H

#include "gearpi/error.h"
#include "gearpi/export.h"
#include "gearpi/model.h"
#include "gearpi/nd_split.h"

GP_BEGIN_DECLS

/* The velocity kick of a plane model (smooth or piecewise, MODELS.md §2) at a fixed
 * displacement: the model, its period and its damping c. Plain value; the split scheme of
 * the 2-D models (MODELS.md §3.6) and the OU load below share it. */
typedef struct gp_nd_pair_kick {
    gp_model model;
    double period; /* T: quadrature pieces of at most T / 16 */
    double c;      /* the damping: accel(t, x, v) = accel(t, x, 0) - c v */
} gp_nd_pair_kick;

/* Fill k for the plane model pm on displacements [x_lo, x_hi]: the damping c from the
 * acceleration; GP_ERR_UNSUPPORTED if the drift is not of the form F(t, x) - c v with a
 * constant c > 0 (checked at sample points to 1e-9). */
gp_status gp_nd_pair_kick_init(gp_nd_pair_kick *k, const gp_model *pm, double x_lo,
                               double x_hi, gp_error *err);

/* int_{t0}^{t1} accel(t, x, 0) dt: the velocity change over [t0, t1] at fixed x = z[0]
 * without the damping (a gp_nd_kick_fn; ctx is a gp_nd_pair_kick). 8-point Gauss-Legendre
 * on the pieces between the model's switch times, each cut to at most T / 16: exact to
 * rounding for a square-wave stiffness and a harmonic load. */
double gp_nd_pair_kick_v(const double *z, double t0, double t1, void *ctx);

/* The piecewise model's force without a transmission error factors as
 * load(t) - kappa(t) g(x) (g the backlash of MODELS.md §2.2 with its coast-side gap):
 * nonzero when k's model is of that kind. */
int gp_nd_pair_has_meshes(const gp_nd_pair_kick *k);

/* int_{t0}^{t1} kappa(t) dt (j = 0) or int_{t0}^{t1} load(t) dt (j = 1) of k's model (ctx
 * a gp_nd_pair_kick): in closed form for the model's own excitation of MODELS.md §2 (a
 * square wave between its switches, f0 t + f1 sin(omega t) / omega), else by the rule of
 * gp_nd_pair_kick_v. With the above, the kick is int load - (int kappa) g(x), the same for
 * every sample of a step. */
double gp_nd_pair_integral(int j, double t0, double t1, void *ctx);

/* The OU load's kick context: the plane model's kick, lambda and D. Plain value. */
typedef struct gp_nd_ou_load {
    gp_nd_pair_kick kick;
    double lambda; /* 1/time */
    double D;      /* zero-frequency intensity of the load (white-noise D) */
} gp_nd_ou_load;

/* Fill *m for the plane model pm under OU load (lambda > 0, D >= 0), with *ctx the kick's
 * context (the caller's; it must outlive every plan made from m). GP_ERR_UNSUPPORTED if
 * pm's drift is not F(t, x) + c v with a constant c > 0 (checked at sample points on
 * [x_lo, x_hi]), GP_ERR_INVALID for lambda <= 0 or D < 0. */
gp_status gp_nd_ou_load_model(gp_nd_split_model *m, gp_nd_ou_load *ctx, const gp_model *pm,
                              double x_lo, double x_hi, double lambda, double D, gp_error *err);


GP_END_DECLS

#endif
