/* Short-time transition densities of the source schemes (MODELS.md §3.1, 3.2): Gaussian
 * parameters of q(. | X_{n-1}) over one step. Private to the path-integration engine. */
#ifndef GEARPI_PI_TRANSITION_H
#define GEARPI_PI_TRANSITION_H

#include "gearpi/error.h"
#include "gearpi/model.h"

/* A bivariate Gaussian: mean (x, v) and covariance (var_x, cov_xv, var_v). */
typedef struct gp_gauss2 {
    double mean[2];
    double cov[3];
} gp_gauss2;

/* MODELS.md §3.2, contact: covariance after dt of x'' + alpha x' + kappa x = xi (E xi xi = D delta)
 * from a point start; kappa >= 0, alpha >= 0, any damping ratio (under-, critically and
 * over-damped by analytic continuation), accurate to about 1e-14 relative for any alpha dt
 * and kappa dt^2. Writes cov[3] = (var_x, cov_xv, var_v) in units of D * time^3, D * time^2,
 * D * time; zeros for dt = 0, NaN for a negative or non-finite argument. */
void gp_cf_covariance_contact(double kappa, double alpha, double D, double dt, double cov[3]);

/* MODELS.md §3.2, separated: the same with kappa = 0 (alpha >= 0), accurate for small alpha dt. */
void gp_cf_covariance_free(double alpha, double D, double dt, double cov[3]);

/* MODELS.md §3.1: Gaussian-closure moments of the smooth (cubic) model after dt > 0 from the point
 * (x, v) at time t0 (D > 0), integrated with the adaptive RK 4(5) of ode.h; writes q's mean
 * and covariance. GP_ERR_INVALID for another model or bad arguments, the integrator's status
 * if it fails, GP_ERR_NUMERIC if the covariance is not positive definite (messages name the
 * start point and time). */
gp_status gp_closure_transition(const gp_model *m, double D, double t0, double dt, double x,
                                double v, gp_gauss2 *q, gp_error *err);

/* MODELS.md §3.3, the degenerate transition of the rattle model, is a source scheme
 * (gp_source_scheme_degenerate, declared in source_scheme.h, defined in degenerate.c). */

#endif
