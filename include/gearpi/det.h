/* The deterministic (noise-free) response of MODELS.md §4: states at chosen instants,
 * time histories sampled uniformly, stroboscopic Poincaré sections at t = kT, and
 * basin-of-attraction maps that classify start states by the periodic solution they
 * settle on. Everything is built on the hybrid flow gp_model_flow (model.h).
 * All quantities are dimensionless (MODELS.md §5); T is gp_model_period. */
#ifndef GEARPI_DET_H
#define GEARPI_DET_H

#include "gearpi/error.h"
#include "gearpi/model.h"
#include "gearpi/progress.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

/* Largest period (in multiples of T) that the cycle detection looks for. */
#define GP_DET_MAX_ORDER 8

/* ---- trajectories ---------------------------------------------------------------- */

/* States at the instants times[0..n-1] of the trajectory that is `start` at time t0.
 * times must be non-decreasing and >= t0 (a time below t0 by rounding only, at most
 * 1e-12 (1 + |t0|), counts as t0). Caller owns times and out (n states). */
gp_status gp_det_states_at(const gp_model *m, const gp_flow_opts *o, double t0, gp_state start,
                           long n, const double *times, gp_state *out, gp_error *err);

/* Time history: n >= 2 samples at t_i = t0 + i (t1 - t0) / (n - 1), t1 > t0. The caller owns
 * t (n times; may be NULL) and out (n states). */
gp_status gp_det_trajectory(const gp_model *m, const gp_flow_opts *o, double t0, double t1,
                            gp_state start, long n, double *t, gp_state *out, gp_error *err);

/* The stroboscopic instants kT within [t0, t1] (rounding slack 1e-12 periods): returns
 * their number and sets *k_first to the first k (period T > 0). */
long gp_det_poincare_range(double period, double t0, double t1, long *k_first);

/* Poincaré section: out[i] is the state at t = (k_first + i) T, i < n, of the trajectory
 * that is `start` at t0 (k_first T >= t0, e.g. from gp_det_poincare_range). The caller
 * owns t (n times; may be NULL) and out (n states). */
gp_status gp_det_poincare(const gp_model *m, const gp_flow_opts *o, double t0, gp_state start,
                          long k_first, long n, double *t, gp_state *out, gp_error *err);

/* Euclidean distance of two states in the (x, v) plane. */
double gp_det_distance(const gp_state *a, const gp_state *b);

/* Smallest p in 1..max_order (max_order <= GP_DET_MAX_ORDER) such that the sequence of
 * stroboscopic states pts[0..n-1] repeats with period p over a whole cycle at its end:
 * distance(pts[n-1-j], pts[n-1-j-p]) < tol for j = 0..p-1. Returns 0 if there is none
 * (also if n < 2p). */
int gp_det_cycle_period(const gp_state *pts, long n, int max_order, double tol);

/* ---- basins of attraction --------------------------------------------------------- */

/* Defaults of gp_basin_opts_default (and of the case keys of [basin]). */
#define GP_BASIN_NX_DEFAULT 100
#define GP_BASIN_NV_DEFAULT 72
#define GP_BASIN_MAX_PERIODS_DEFAULT 300
#define GP_BASIN_TOL_DEFAULT 1e-6

typedef struct gp_basin_opts {
    int nx, nv;        /* start states per axis: the cell centres of the box */
    double x_lo, x_hi; /* box of start states (displacement) */
    double v_lo, v_hi; /* (velocity) */
    double t0;         /* start time of every start state (its phase), usually 0 */
    int transient;     /* periods integrated before returns are looked for */
    int max_periods;   /* give up ("unsettled") after this many periods */
    int max_order;     /* largest period p looked for, 1..GP_DET_MAX_ORDER */
    double tol;        /* return tolerance of the stroboscopic states */
    double match_tol;  /* two orbits are the same attractor if all their points
                          lie this close (some phase); 0: max(1e-3, 100 tol) */
    double escape;     /* a stroboscopic state with |x| or |v| above this has
                          escaped (0: no check) */
    int threads;       /* OpenMP threads (0: the OpenMP default) */
    gp_flow_opts flow; /* integrator tolerances */
} gp_basin_opts;

/* Defaults: 100 x 72 over [-1, 1]^2, t0 = 0, transient 50, max_periods 300, max_order 8,
 * tol 1e-6, match_tol 0 (automatic), escape 1e3, threads 0, flow rtol 1e-9, atol 1e-11. */
void gp_basin_opts_default(gp_basin_opts *o);

typedef struct gp_attractor {
    int id;                           /* 1, 2, ... by first appearance (grid order) */
    int period;                       /* p: the orbit repeats after p T */
    gp_state point;                   /* representative stroboscopic state (least x of
                                         the cycle), the state at t = t0 + kT */
    gp_state cycle[GP_DET_MAX_ORDER]; /* the p stroboscopic states in time order, from
                                         point */
    long count;                       /* start states it attracts */
    double fraction;                  /* count / (nx nv) */
} gp_attractor;

/* A basin map. Start state (ix, iv) is (x[ix], v[iv]); grid order is iv-major, ix-minor,
 * from the lowest v and x. All arrays are owned by the basin (gp_basin_free). */
typedef struct gp_basin {
    int nx, nv;
    double *x, *v; /* cell centres: nx and nv coordinates */
    int *map;      /* map[iv * nx + ix]: attractor id, 0 = none */
    int n_attractors;
    gp_attractor *attractors;
    double t0, period;                  /* phase of the stroboscopic sampling, T */
    long unsettled;                     /* no return within max_periods (map 0) */
    long escaped;                       /* left the escape box (map 0) */
    long failed;                        /* the integration failed (map 0); see failure */
    char failure[GP_ERROR_MESSAGE_MAX]; /* message of the first failure in grid order */
    double mean_periods;                /* periods integrated per start state, on average */
    /* a slice of a d-dimensional state (gp_det_nd_basin, det_nd.h): x and v are the two
     * axes of the slice, the attractors' point and cycle their projections on it */
    int dim;           /* d; 0 for the plane models */
    double *point_nd;  /* n_attractors x dim: each attractor's representative state */
} gp_basin;

/* Compute the basin map of m over the box of o, in parallel over the start states; the
 * result does not depend on the number of threads. Progress reports one unit per finished
 * start state (t: its final time, mass NaN); a nonzero answer stops the computation with
 * GP_ERR_INTERRUPTED. On success b is filled (free with gp_basin_free); on error b is
 * left empty. p may be NULL. */
gp_status gp_basin_compute(const gp_model *m, const gp_basin_opts *o, const gp_progress *p,
                           gp_basin *b, gp_error *err);

/* Release what b owns (b may be NULL); b is left empty. */
void gp_basin_free(gp_basin *b);

GP_END_DECLS

#endif
