/* The matrix-free d-dimensional path-integration engine (docs/NDIM.md): a density on a
 * tensor grid of d axes, moved by split one-dimensional passes (quintic B-spline
 * interpolation along grid lines, Gaussian convolution along grid lines), with no
 * stored transition operator. Numerics only: no I/O.
 *
 * Grid: axis a has n[a] >= 2 equally spaced nodes from lo[a] to hi[a] (both included),
 * spacing h[a] = (hi[a] - lo[a]) / (n[a] - 1). Node (i_0, ..., i_{d-1}) has the flat
 * index sum_a i_a stride[a], stride[0] = 1, stride[a] = stride[a-1] n[a-1] (axis 0
 * fastest). d is at most GP_ND_MAX_DIM, a bound of the fixed arrays only: no code
 * assumes a smaller d.
 *
 * Density: p[flat] is the probability density (per unit of d-volume in the model's
 * coordinates) at the node; integrals over the box are node sums times the cell volume
 * prod_a h[a]. Outside the box the density is taken to be zero. The engine stores p
 * once (8 bytes per node) and per thread a few fiber-block buffers (O(n[a]) each).
 *
 * Threads: every function taking `threads` runs OpenMP over fixed blocks of fibers or
 * fixed slabs; its results are bit-identical for every thread count. threads <= 0
 * means omp_get_max_threads(). */
#ifndef GEARPI_ND_H
#define GEARPI_ND_H

#include "gearpi/error.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

#define GP_ND_MAX_DIM 16

typedef struct gp_nd_grid {
    int d;
    int n[GP_ND_MAX_DIM];
    double lo[GP_ND_MAX_DIM], hi[GP_ND_MAX_DIM], h[GP_ND_MAX_DIM];
    long stride[GP_ND_MAX_DIM];
    long size; /* prod n[a]: nodes */
} gp_nd_grid;

/* Fill g for d axes, axis a from lo[a] to hi[a] with n[a] nodes (n >= 8, lo < hi).
 * Plain value: nothing to free. */
gp_status gp_nd_grid_init(gp_nd_grid *g, int d, const double *lo, const double *hi,
                          const int *n, gp_error *err);

/* Coordinate of node i along axis a. */
static inline double gp_nd_coord(const gp_nd_grid *g, int a, long i) {
    return g->lo[a] + (double)i * g->h[a];
}

/* Cell volume prod_a h[a] (units of the d-volume). */
double gp_nd_cell_volume(const gp_nd_grid *g);

/* Allocate a zeroed density of g->size doubles (64-byte aligned; caller frees it with
 * gp_nd_free). NULL and an error in err if out of memory. */
double *gp_nd_alloc(const gp_nd_grid *g, gp_error *err);
void gp_nd_free(double *p);

/* Set p to the Gaussian density N(mean, cov) (cov d x d row-major, positive definite)
 * at every node. */
gp_status gp_nd_gaussian(const gp_nd_grid *g, const double *mean, const double *cov,
                         double *p, int threads, gp_error *err);

/* ---- one-dimensional passes (the engine's building blocks) ---- */

/* Departure offset of one fiber: z holds the coordinates of the fiber (z[axis] is 0 and
 * must not be used); returns beta, in units of the axis's coordinate. Called once per
 * fiber, concurrently from several threads: must be pure. */
typedef double (*gp_nd_offset_fn)(const double *z, void *ctx);

/* The push-forward of p by a map along one axis: for every fiber along `axis`,
 * p_new(z) = gain * P(alpha z + beta(fiber)), where P is the quintic B-spline
 * interpolant of the fiber's nodes (zero outside the box) and beta = offset(z, ctx)
 * (offset NULL: beta = 0). alpha = 1 is a pure shift (a shift or a kick of the split,
 * departure z - flow); a scaling z -> a z has alpha = 1/a, gain = 1/|a| (the Jacobian).
 * With alpha != 1, a fiber whose departures from both ends of the box cover the box (no
 * mass leaves) keeps its node sum exactly (a factor 1 + O(interpolation error)). In place. */
gp_status gp_nd_pass_map(const gp_nd_grid *g, double *p, int axis, double alpha, double gain,
                         gp_nd_offset_fn offset, void *ctx, int threads, gp_error *err);

/* Convolution of p along `axis` with the Gaussian of standard deviation sigma (units of
 * the axis's coordinate): p_new(z) = int P(z - y) phi_sigma(y) dy, exact for the spline
 * interpolant P. In place. sigma = 0 leaves p unchanged. */
gp_status gp_nd_pass_gauss(const gp_nd_grid *g, double *p, int axis, double sigma, int threads,
                           gp_error *err);

/* ---- the linear model z' = A z + b + xi, E[xi xi^T] = B delta (docs/MODELS.md §8.3) ---- */

typedef struct gp_nd_linear {
    int d;
    double A[GP_ND_MAX_DIM * GP_ND_MAX_DIM]; /* d x d row-major, 1/time */
    double b[GP_ND_MAX_DIM];                  /* units of z per time */
    double B[GP_ND_MAX_DIM * GP_ND_MAX_DIM]; /* noise intensity, d x d symmetric PSD */
    /* ou[i] = 1: coordinate i belongs to the Ornstein-Uhlenbeck block, advanced exactly
     * with its own couplings A[ou, ou] and its noise. Every coordinate with noise must be
     * in it. The other terms of the drift are split by rows: each row i is one exact
     * 1-D flow along axis i (z_i' = A_ii z_i + sum_j A_ij z_j + b_i, A_ii = 0 for ou
     * rows, the other coordinates frozen). */
    int ou[GP_ND_MAX_DIM];
    /* The symmetric composition of a step of length h:
     *   R_{order[0]}(h/2) ... R_{order[m-1]}(h/2) O(h) R_{order[m-1]}(h/2) ... R_{order[0]}(h/2)
     * where R_i is row i's flow; order lists each row with a nonzero drift once (m
     * entries, m = n_order). For x'' + C x' + K x = f the kicks of the velocities first,
     * then the shifts of the positions gives BAOAB (Leimkuhler & Matthews). */
    int order[GP_ND_MAX_DIM];
    int n_order;
} gp_nd_linear;

/* The N-DOF model x'' + C x' + K x = f + xi, E[xi xi^T] = D delta (docs/MODELS.md §8.3),
 * N x N row-major C, K, D and f of N values, as a gp_nd_linear on the state
 * (x_1..x_N, v_1..v_N) (axis i is x_{i+1}, axis N + i is v_{i+1}): velocities in the OU
 * block, order kicks (velocities) then shifts (positions): BAOAB. 2N <= GP_ND_MAX_DIM. */
gp_status gp_nd_linear_dof(gp_nd_linear *m, int N, const double *C, const double *K,
                           const double *f, const double *D, gp_error *err);

/* One pass of a planned step (internal detail, see src/nd/linear.c). */
typedef struct gp_nd_pass gp_nd_pass;

/* A planned step of length h (units of time) of model m on grid g: every pass's
 * parameters computed once (copies of g and m are kept; the caller's may go). Between
 * two steps of one run the half flows of the leading group of mutually commuting rows
 * merge into one pass each (per_step counts the passes of such a step). Free with
 * gp_nd_step_free. */
typedef struct gp_nd_step {
    gp_nd_grid grid;
    gp_nd_linear model;
    double h;
    int n_pass;       /* passes planned: join, head, body, tail */
    int n_join, n_body;
    int per_step;     /* passes per step in a run of several steps */
    gp_nd_pass *pass; /* owned */
} gp_nd_step;

/* Plan s (GP_ERR_INVALID for a noisy coordinate outside the OU block, a row listed
 * twice or a row with a drift outside the block left out of the order, d or h out of
 * range; GP_ERR_NUMERIC if the OU block's map has a zero pivot). On error s is zeroed. */
gp_status gp_nd_step_plan(gp_nd_step *s, const gp_nd_grid *g, const gp_nd_linear *m, double h,
                          gp_error *err);
/* Release what s owns and zero it (s may be NULL). */
void gp_nd_step_free(gp_nd_step *s);

/* Advance the density p (g->size doubles, caller's) in place by `steps` steps of s:
 * time advances by steps h. */
gp_status gp_nd_step_run(const gp_nd_step *s, double *p, long steps, int threads,
                         gp_error *err);

/* ---- outputs: reductions over the density ---- */

/* mass = int p; mean[d] = int z p / mass; cov[d x d] = int (z - mean)(z - mean)^T p / mass.
 * mean and cov may be NULL. */
gp_status gp_nd_moments(const gp_nd_grid *g, const double *p, double *mass, double *mean,
                        double *cov, int threads, gp_error *err);

/* The 1-D marginal density along axis a: out[n[a]] (integrates to the mass with h[a]). */
gp_status gp_nd_marginal1(const gp_nd_grid *g, const double *p, int a, double *out, int threads,
                          gp_error *err);

/* The 2-D marginal density of axes a != b: out[i_a + n[a] i_b] (n[a] n[b] values,
 * a fastest; integrates to the mass with h[a] h[b]). */
gp_status gp_nd_marginal2(const gp_nd_grid *g, const double *p, int a, int b, double *out,
                          int threads, gp_error *err);

GP_END_DECLS

#endif
