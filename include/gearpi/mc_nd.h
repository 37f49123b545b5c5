/* Monte Carlo of a d-dimensional model (docs/MODELS.md §8; the linear model of §8.3,
 * x'' + C x' + K x = f + xi, E[xi xi^T] = D delta, on the state (x_1..x_N, v_1..v_N)):
 * samples from independent Gaussian starts moved by a weak-order-2 splitting, with the
 * Philox streams of the Monte Carlo engine (mc.h): every variate depends only on the
 * seed, the sample and the step, so the result does not depend on the thread count.
 *
 * The step of length h is the symmetric (BAOAB) composition of exact sub-flows
 * (Leimkuhler & Matthews): a kick v += (h/2) F(x) with the force F(x) = f - K x, a drift
 * x += (h/2) v, the exact Ornstein-Uhlenbeck step of the velocities
 * v -> e^{-C h} v + eta, eta ~ N(0, Sigma_h), Sigma_h = int_0^h e^{-C s} D e^{-C^T s} ds
 * (Van Loan's block exponential), a drift and a kick. The drift is a straight line at
 * fixed velocity and the kick is at fixed positions, so that a force with kinks (a
 * backlash) can locate a crossing exactly within the drift and split the kick there, as
 * the 2-D kernels do. Its stationary error is O(h^2) (the velocity variance of one mode
 * is low by (w h)^2 / 4, docs/NDIM.md §5), the same as the d-dimensional engine's split.
 *
 * Outputs (nd_result.h): the mass in the box, the mean vector and covariance matrix of all
 * samples with standard errors, every 1-D and 2-D histogram on bins of width h[a] centred
 * on the grid points, with standard errors. Numerics only: no I/O. */
#ifndef GEARPI_MC_ND_H
#define GEARPI_MC_ND_H

#include "gearpi/error.h"
#include "gearpi/nd_result.h"
#include "gearpi/run.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

#define GP_MC_ND_MAX_DOF 8

/* A velocity's kick over [t0, t1] (time units) at the frozen state z (all d coordinates;
 * it reads the positions only): int_{t0}^{t1} F_i(z, t) dt, in units of velocity. Called
 * concurrently from several threads: must be pure. */
typedef double (*gp_mc_nd_kick_fn)(const double *z, double t0, double t1, void *ctx);

/* int_{t0}^{t1} of the j-th time function of the mesh forces (below): a stiffness
 * kappa_j(t) for j < n_meshes, the load of velocity j - n_meshes otherwise. Pure. */
typedef double (*gp_mc_nd_integral_fn)(int j, double t0, double t1, void *ctx);

typedef struct gp_mc_nd_problem {
    int dof; /* N: d = 2 N */
    double C[GP_MC_ND_MAX_DOF * GP_MC_ND_MAX_DOF], K[GP_MC_ND_MAX_DOF * GP_MC_ND_MAX_DOF];
    double D[GP_MC_ND_MAX_DOF * GP_MC_ND_MAX_DOF]; /* N x N row-major; D symmetric PSD */
    double f[GP_MC_ND_MAX_DOF];
    double mean0[2 * GP_MC_ND_MAX_DOF], var0[2 * GP_MC_ND_MAX_DOF]; /* the start */
    int n[2 * GP_MC_ND_MAX_DOF];                     /* histogram points per coordinate */
    double lo[2 * GP_MC_ND_MAX_DOF], hi[2 * GP_MC_ND_MAX_DOF];
    char coord[2 * GP_MC_ND_MAX_DOF][8];
    double t0, dt;      /* start, step (time) */
    int n_times;        /* output times, ascending, each a whole number of steps after */
    const double *times; /* t0 (within 1e-6 dt); not owned */
    long samples;
    unsigned long long seed;
    int threads; /* 0: all */
    /* Nonlinear forces (docs/MODELS.md §8.1, §8.2): kick[i] non-NULL replaces velocity i's
     * linear force f_i - (K x)_i (the kick v_i += (h/2) F_i becomes v_i += kick[i](z, t,
     * t + h/2)); K, f may then be zero. Not owned. */
    gp_mc_nd_kick_fn kick[GP_MC_ND_MAX_DOF];
    void *kick_ctx[GP_MC_ND_MAX_DOF];
    /* An Ornstein-Uhlenbeck load (docs/MODELS.md §8.2), ou_lambda > 0: the state gains the
     * coordinate eta after the velocities (d = 2 N + 1), v_1' gains + eta, and
     * d eta = -ou_lambda eta dt + ou_lambda sqrt(ou_D) dW; eta joins the exact OU step.
     * mean0, var0, n, lo, hi, coord then have d entries. */
    double ou_lambda, ou_D;
    /* The meshes (nd_result.h, docs/TRAINS.md), n_meshes > 0: mesh m's deflection is the
     * coordinate mesh[m].x_axis, its rate mesh[m].v_axis, with back contact below
     * -mesh[m].coast. Reliability per mesh: the crossings of x = 1 and x = -coast are counted
     * on every drift of the steps in (t - rate_window, t] before each output t (rounded to
     * whole steps, at least one; cut at the previous output and at a resume), and every
     * frame's mesh_rel is filled. */
    int n_meshes;
    gp_nd_mesh mesh[GP_ND_MAX_MESHES];
    double rate_window;
    /* Mesh forces with backlash (docs/MODELS.md §8.1, §8.2), integral non-NULL (then
     * 1 <= n_meshes <= dof): the force of velocity i is
     * load_i(t) - sum_m mesh_coef[i n_meshes + m] kappa_m(t) g_m(x_{mesh[m].x_axis}) with
     * g_m(x) = x - 1 (x > 1), 0 (-mesh[m].coast <= x <= 1), x + mesh[m].coast below;
     * `integral` (ctx integral_ctx, not owned) gives the integrals of kappa_m and load_i.
     * kick[] is then not used: the integrals are tabulated once per step for all samples,
     * and a step whose drift crosses a kink is cut at the crossing (located on the cubic
     * Hermite interpolant of the deflection, as the 2-D kernels do), the noise of the exact
     * OU step being split by its Gaussian bridge, so that every piece stays in one contact
     * region of every mesh (the sub-flows smooth there: weak order 2). unguarded = 1 skips
     * the location (the plain BAOAB step of the same kicks; for convergence studies). */
    double mesh_coef[GP_MC_ND_MAX_DOF * GP_ND_MAX_MESHES];
    gp_mc_nd_integral_fn integral;
    void *integral_ctx;
    int unguarded;
} gp_mc_nd_problem;

/* The state handed to the checkpoint callback (run.h) and taken back by resume: every
 * sample's state (samples x d, sample-major) after `step` steps, and the result so far. */
typedef struct gp_mc_nd_snapshot {
    long step;
    int frames_done;
    long n_values;        /* samples d */
    const double *states;
    const gp_nd_result *result;
} gp_mc_nd_snapshot;

/* Run pb into *r (allocated here: gp_nd_result_free; method "mc", scheme "baoab").
 * Checkpoints every rc->checkpoint_every steps (0: at stops only). GP_ERR_INVALID for
 * bad sizes, an output time off the step, a noise matrix that is not semidefinite. */
gp_status gp_mc_nd_run(const gp_mc_nd_problem *pb, const gp_run_control *rc, gp_nd_result *r,
                       gp_error *err);

GP_END_DECLS

#endif
