/* Cell averages of the quintic B-spline interpolant of node values (the d-dimensional
 * engine's interpolant, docs/NDIM.md §3: the data continued by zeros beyond the box, the
 * coefficients those of the whole line), over the cells [x_i - h/2, x_i + h/2] centred on
 * the nodes: the bins of a Monte Carlo histogram on the same points. Internal.
 *
 * With s(x) = sum_k c_k B5(x/h - k) (B5 the centred quintic B-spline, c the prefiltered
 * coefficients) the average over cell i is
 *
 *     (1/h) int_{x_i - h/2}^{x_i + h/2} s = sum_k c_k A(i - k),   A(m) = int_{m-1/2}^{m+1/2} B5,
 *
 * and A(m) = B6(m), the centred degree-6 B-spline at the integers (B_{n+1} is B_n convolved
 * with the unit box): A(0) = 23548/46080, A(+-1) = 10543/46080, A(+-2) = 722/46080,
 * A(+-3) = 1/46080 (sum 1: the mass is kept). A 7-tap stencil on the coefficients; a 2-D
 * marginal takes its tensor product. Since the interpolant reproduces polynomials of degree
 * up to 5, so do these averages (tests/test_nd_compare.c checks both by quadrature). */
#ifndef GEARPI_CORE_CELL_AVERAGE_H
#define GEARPI_CORE_CELL_AVERAGE_H

#include "gearpi/error.h"

/* The engine's quintic prefilter on one line: the interpolation coefficients of n values
 * (stride s in data) continued by zeros, for the nodes -pad .. n + pad - 1 into
 * c[k cs], k = 0 .. n + 2 pad - 1 (node k - pad). */
void gp_quintic_coeffs(const double *data, long n, long s, long pad, double *c, long cs);

/* The stencil A(m), m = -3 .. 3, at gp_cell_stencil[m + 3]. */
extern const double gp_cell_stencil[7];

/* Cell averages of n >= 1 node values p (any spacing: the averages are in p's units) into
 * out (n values; out may be p). GP_ERR_NOMEM without scratch memory. */
gp_status gp_cell_averages_line(const double *p, long n, double *out, gp_error *err);

/* The same for na x nb node values (a fastest, p[i + na j]) with the tensor-product
 * stencil: the averages over the cells of both axes. out may be p. */
gp_status gp_cell_averages_pair(const double *p, long na, long nb, double *out, gp_error *err);

/* One axis: n nodes at lo + i h (the source), or n bins of width h centred there (the
 * destination). */
typedef struct {
    long n;
    double lo, h;
} gp_cell_axis;

/* Averages of src's interpolant (node values p) over the bins of another axis dst (any n,
 * lo, h: the integral of each B5 piece in closed form, zero data beyond src's box) into out
 * (dst.n values). With dst = src it equals gp_cell_averages_line. */
gp_status gp_cell_averages_onto_line(const double *p, gp_cell_axis src, gp_cell_axis dst,
                                     double *out, gp_error *err);

/* The same for a pair (src_a.n x src_b.n node values, a fastest) onto dst_a x dst_b bins
 * (out: dst_a.n x dst_b.n, a fastest). */
gp_status gp_cell_averages_onto_pair(const double *p, gp_cell_axis src_a, gp_cell_axis src_b,
                                     gp_cell_axis dst_a, gp_cell_axis dst_b, double *out,
                                     gp_error *err);

#endif
