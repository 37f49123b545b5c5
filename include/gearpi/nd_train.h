/* The two-stage gear train of docs/MODELS.md §8.1 (C5) as a nonlinear split model of the
 * d-dimensional engine (gearpi/nd_split.h), state z = (x1, x2, v1, v2), d = 4:
 *   x1'' + 2 zeta1 x1' + kappa1(t) g(x1)
 *        = f1 + mu1 [2 zeta2 nu x2' + nu^2 kappa2(t) g(x2)] + xi1(t)
 *   x2'' + 2 zeta2 nu x2' + nu^2 kappa2(t) g(x2)
 *        = f2 + mu2 [2 zeta1 x1' + kappa1(t) g(x1)] + xi2(t)
 * with the backlash g(x) = x - 1 (x > 1), 0 (|x| <= 1), x + 1 (x < -1), square-wave
 * stiffnesses kappa_i(t) (hi during the first duty_i of each period 2 pi / omega_i, lo for
 * the rest) and white noises E[xi_i xi_j] = D_ij delta. The split: the shifts
 * x_i += v_i h/2, the kicks of v1 and v2 at fixed (x1, x2) (the mesh forces and the loads,
 * integrated in time exactly: the square waves' integrals in closed form), and the exact
 * OU step of (v1, v2) with the coupled damping and the noise D. ABOBA order. Numerics only. */
#ifndef GEARPI_ND_TRAIN_H
#define GEARPI_ND_TRAIN_H

#include "gearpi/error.h"
#include "gearpi/export.h"
#include "gearpi/nd_split.h"

GP_BEGIN_DECLS

/* The dimensionless parameters of §8.1. Plain value. */
typedef struct gp_nd_train {
    double zeta1, zeta2, nu, mu1, mu2, f1, f2, omega1, omega2;
    double kappa1_hi, kappa1_lo, duty1, kappa2_hi, kappa2_lo, duty2;
    double D11, D22, D12;
} gp_nd_train;

/* The backlash function g of §8.1 (half gap 1). */
double gp_nd_train_g(double x);

/* int_{t0}^{t1} kappa_i(t) dt of mesh i (1 or 2) in closed form. */
double gp_nd_train_kappa_integral(const gp_nd_train *p, int mesh, double t0, double t1);

/* kappa_i(t) of mesh i (1 or 2): hi or lo, the mean of the two within 1e-9 of a period of a
 * switch (as the plane models' mesh force, gp_model_mesh_force). */
double gp_nd_train_kappa(const gp_nd_train *p, int mesh, double t);

/* The dynamic mesh force kappa_i(t) g(x) of mesh i (1 or 2) at deflection x (ctx: a
 * gp_nd_train; a gp_nd_mesh_force_fn, nd_result.h), in units of mesh i's own mean stiffness
 * times the half gap; without the mesh damping (as gp_model_mesh_force). */
double gp_nd_train_mesh_force(const void *ctx, int mesh, double t, double x);

/* The kicks of v1 and v2 over [t0, t1] at the frozen positions z[0] = x1, z[1] = x2
 * (ctx a gp_nd_train): exact. */
double gp_nd_train_kick_v1(const double *z, double t0, double t1, void *ctx);
double gp_nd_train_kick_v2(const double *z, double t0, double t1, void *ctx);

/* The kicks' time functions integrated over [t0, t1] (ctx a gp_nd_train): int kappa1 and
 * int kappa2 (j = 0, 1), f1 (t1 - t0) and f2 (t1 - t0) (j = 2, 3). The kick of v1 is
 * I2 - I0 g(x1) + mu1 nu^2 I1 g(x2), of v2 I3 - nu^2 I1 g(x2) + mu2 I0 g(x1). */
double gp_nd_train_integral(int j, double t0, double t1, void *ctx);

/* The least common period of the two meshes, 2 pi q / omega2 with omega1 / omega2 = p / q
 * in lowest terms (q <= 1000); 0 if the ratio is not rational to 1e-9. */
double gp_nd_train_period(const gp_nd_train *p);

/* Fill *m for p (the kick contexts point at p: the caller's, it must outlive every plan
 * made from m). The damping matrix C on (v1, v2) is written to C (2 x 2 row-major, may be
 * NULL): v' = -C v + ... GP_ERR_INVALID for a negative noise variance or |D12| beyond
 * sqrt(D11 D22), omega_i <= 0, a duty outside [0, 1]. */
gp_status gp_nd_train_model(gp_nd_split_model *m, double C[4], const gp_nd_train *p,
                            gp_error *err);

GP_END_DECLS

#endif
