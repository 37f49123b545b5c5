/* The block helpers of the one-dimensional passes (pass.c), for files that plan their own
 * sequences of passes (split_run.c): blocks of GP_ND_LANES fibers gathered into a buffer
 * laid out [j][lane] with pad zeros at both ends, the quintic prefilter across the lanes,
 * the evaluation of one lane's map, the write-back, the Gaussian kernel of the spline.
 * Internal to the engine; docs/NDIM.md §3 describes the layout. */
#ifndef GEARPI_ND_PASS_IMPL_H
#define GEARPI_ND_PASS_IMPL_H

#include "gearpi/nd.h"
#include "nd/quintic.h"

#define GP_ND_LANES 32 /* fibers per block: 4 AVX-512 vectors of independent recursions */
#define GP_ND_PAD 6    /* coefficients kept beyond each end: |z1|^6 = 6e-3 of the edge values */

/* The prefilter's gain, prod over the poles of (1 - z)(1 - 1/z): the gather's scale. */
#define GP_ND_PREFILTER_GAIN                                                               \
    ((1.0 - GP_ND_Z1) * (1.0 - 1.0 / GP_ND_Z1) * (1.0 - GP_ND_Z2) * (1.0 - 1.0 / GP_ND_Z2))

/* Blocks of a pass along one axis. Axis 0 (stride 1): GP_ND_LANES consecutive rows. Other
 * axes: per outer index, chunks of GP_ND_LANES consecutive fibers (the last chunk of an
 * outer index may be narrower), so that element j of the block is contiguous in memory. */
typedef struct gp_nd_fibers {
    long n;      /* nodes per fiber */
    long stride; /* between a fiber's elements */
    long inner;  /* fibers per outer index (= stride) */
    long count;  /* fibers */
    long chunks; /* blocks per outer index (axes > 0) */
    long blocks;
    int rows;    /* axis 0 */
} gp_nd_fibers;

gp_nd_fibers gp_nd_fibers_of(const gp_nd_grid *g, int axis);

/* Gather block blk into buf[(j + pad) * GP_ND_LANES + b] times scale (zeros in the pads and
 * unused lanes); base[] gets the lanes' flat base indices; returns the lanes in use. */
int gp_nd_gather(const gp_nd_fibers *f, const double *p, long blk, int pad, double scale,
                 double *buf, long *base);

/* Quintic interpolation coefficients of np points per lane, in place on c[k][lane] (the
 * data gathered with scale GP_ND_PREFILTER_GAIN). */
void gp_nd_prefilter(double *c, long np);

/* dst[c ds + r] = src[r ss + c] for r < rows, c < cols (an exact copy, 8 x 8 tiles). */
void gp_nd_transpose(const double *src, long ss, double *dst, long ds, long rows, long cols);

/* Write out[j][lane] (jb = 1) or out[lane][j] (jb = 0) back to the block's nb fibers. */
void gp_nd_scatter(const gp_nd_fibers *f, double *p, const long *base, int nb, const double *out,
                   int jb);

/* The factor that sets a fiber's node sum back to its input's si after a map that keeps
 * its mass in the box (sm, sa: the output's node sum and the sum of its absolute values),
 * 1 when the fiber's sum is not a measure of its mass: a fiber whose negative values make
 * up more than a quarter of its absolute sum (sa > 2 sm), e.g. the far field's tiny
 * values of both signs, whose near-zero sum would make si / sm anything. Without that
 * guard the map was not additive: those fibers' factors jumped with the data, and the
 * periodic steady state's Anderson acceleration stalled on the jumps (docs/TRAINS.md,
 * "Periodic steady state"). With it |factor - 1| <= 2 |si - sm| / sa: the factor changes
 * the fiber's absolute sum by at most 2 |si - sm|, the pass's quadrature error, also where
 * si is near zero, and a fiber that crosses the guard jumps by no more than that. */
static inline double gp_nd_sum_factor(double si, double sm, double sa) {
    return sm > 0.0 && si > 0.0 && sa <= 2.0 * sm ? si / sm : 1.0;
}

/* out[j] = gain P(alpha j + beta) for j < n (node units), c the lane's n + 2 GP_ND_PAD
 * coefficients (coefficient k of the fiber at c[k + GP_ND_PAD]). */
void gp_nd_eval_lane(const double *c, long n, double alpha, double beta, double gain,
                     double *out);

/* G[m + K] = int beta5(m - y) phi_sigma(y) dy for |m| <= K (sigma in node units),
 * normalised to sum 1. */
void gp_nd_gauss_kernel(double sigma, int K, double *G);

#endif
