/* The naive baseline of docs/PERFORMANCE.md (target 3): path integration of the piecewise model
 * with the closed-form Gaussian transition (MODELS.md §3.2) done the way the source describes it,
 *     p_n(X_i) = sum_j q(X_i | X_j) w_j p_{n-1}(X_j)   over every pair of grid points,
 * with q's mean (the flow of the step) and covariance recomputed for every source point at
 * every step, nothing kept from one step or period to the next, no truncation and no
 * normalisation. It exists only to be timed against the real engine (src/pi) and to check
 * that both compute the same densities; it is not part of the library. */
#ifndef GEARPI_BENCH_NAIVE_PI_H
#define GEARPI_BENCH_NAIVE_PI_H

#include "gearpi/error.h"
#include "gearpi/grid.h"
#include "gearpi/model.h"

/* Advance p (g->n values on g's Gauss points, point i = iv * nx + ix) by `steps` steps of
 * dt from time t0 for the piecewise model m with noise intensity D, the means from
 * gp_model_flow with tolerances flow. work holds g->n doubles of scratch. Cost per step:
 * g->n flows and g->n^2 Gaussian evaluations. */
gp_status naive_pi_steps(const gp_model *m, double D, const gp_grid *g, const gp_flow_opts *flow,
                         double t0, double dt, long steps, double *p, double *work,
                         gp_error *err);

#endif
