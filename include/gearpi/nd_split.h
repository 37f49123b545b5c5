/* The split step of a nonlinear model on the d-dimensional engine (gearpi/nd.h,
 * docs/NDIM.md §10-11): z' = A z + b + k(z, t) + xi, the linear part and the noise of a
 * gp_nd_linear plus nonlinear kicks. Row i's kick k_i(z, t) reads only the coordinates of
 * its mask (never z_i; never the Ornstein-Uhlenbeck block's when row i is in the block),
 * so that with those coordinates frozen its flow over [t0, t1] is the exact shift
 * z_i += int_{t0}^{t1} k_i(z, t) dt: a mesh force at fixed positions, integrated in time
 * exactly across the switches of a stiffness. The step is the symmetric composition of
 * gp_nd_linear (rows in `order`, then the exact OU step, then the rows in reverse), the
 * rows before the OU step over [t0, t0 + h/2] and those after it over [t0 + h/2, t0 + h]
 * (the Strang split of the system with time as a coordinate): second order.
 * Neighbouring passes along one axis are composed into one pass where they commute with
 * what lies between (docs/NDIM.md §11): for x'' + c x' + F(x, t) = xi in the order
 * shift, kick (ABOBA) the kicks, the damping and the noise along v become one affine pass
 * and one convolution, 4 passes per step. Numerics only; bit-identical for every thread
 * count. */
#ifndef GEARPI_ND_SPLIT_H
#define GEARPI_ND_SPLIT_H

#include "gearpi/error.h"
#include "gearpi/export.h"
#include "gearpi/nd.h"

GP_BEGIN_DECLS

/* The displacement of row i over [t0, t1] at the frozen coordinates z (z[a] set for the
 * coordinates of the row's mask, 0 for the others): int_{t0}^{t1} k_i(z, t) dt, in units
 * of z_i. Called when a phase is made (gp_nd_split_phase_make), once per node of the
 * mask's coordinates, possibly from several threads: must be pure. */
typedef double (*gp_nd_kick_fn)(const double *z, double t0, double t1, void *ctx);

typedef struct gp_nd_split_model {
    gp_nd_linear lin;                   /* A, b, B, the OU block, the order of the rows */
    gp_nd_kick_fn kick[GP_ND_MAX_DIM];  /* row i's nonlinear term (NULL: none); its row must
                                           have A_ii = 0 outside the OU block */
    void *kick_ctx[GP_ND_MAX_DIM];
    unsigned kick_reads[GP_ND_MAX_DIM]; /* bit a set: kick i reads z_a */
} gp_nd_split_model;

typedef struct gp_nd_split gp_nd_split;             /* a planned step (opaque) */
typedef struct gp_nd_split_phase gp_nd_split_phase; /* the kick tables of one step */

/* Plan the step of length h (time units) of model m on grid g, for `threads` threads
 * (<= 0: omp_get_max_threads()); copies of g and m are kept. GP_ERR_INVALID for a kick
 * that reads its own row or the OU block from inside it, a row with a drift left out of
 * the order, noise outside the OU block, h <= 0; GP_ERR_NUMERIC if the OU block's map has
 * a zero pivot. *out is the caller's: free with gp_nd_split_free. */
gp_status gp_nd_split_plan(gp_nd_split **out, const gp_nd_grid *g, const gp_nd_split_model *m,
                           double h, int threads, gp_error *err);
void gp_nd_split_free(gp_nd_split *s);

/* The passes of one step (after composing neighbours), and how many are convolutions. */
int gp_nd_split_passes(const gp_nd_split *s, int *gauss);

/* The kicks of the step from t0 tabulated on the nodes of each kick's coordinates
 * (prod of n[a] over its mask per kick and half step). *out is the caller's: free with
 * gp_nd_split_phase_free. A phase may serve every step that starts at the same phase of
 * a periodic excitation. */
gp_status gp_nd_split_phase_make(const gp_nd_split *s, double t0, gp_nd_split_phase **out,
                                 gp_error *err);
void gp_nd_split_phase_free(gp_nd_split_phase *ph);

/* One step of s with the kicks of ph, on the density p (g->size doubles) in place.
 * One step at a time per plan (the plan holds the threads' fiber buffers). */
gp_status gp_nd_split_step(const gp_nd_split *s, const gp_nd_split_phase *ph, double *p,
                           gp_error *err);

GP_END_DECLS

#endif
