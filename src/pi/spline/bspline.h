/* Interpolating B-splines of odd degree k (1, 3, 5, 7) on a uniform 1-D node grid
 * x_i = lo + i h, i = 0 .. n-1, with knots at the nodes and "not-a-knot" end conditions
 * (the k-th derivative is continuous at the first and last (k-1)/2 interior knots), so
 * that the interpolation error is O(h^(k+1)) up to the ends of the grid. The spline is
 * s(x) = sum_a c[a] B_a(x) over m = n + k - 1 coefficients; B_a is the centred cardinal
 * B-spline of degree k on knot a - (k-1)/2. The coefficients come from one banded linear
 * system (interpolation rows + end rows), factored once by Gaussian elimination with
 * partial pivoting and then solved in O(m k) per line. Outside [lo, hi] the spline is 0.
 *
 * References: C. de Boor, A Practical Guide to Splines (rev. ed. 2001), ch. IX (B-splines,
 * recurrence) and XIII (not-a-knot); M. Unser, "Splines: a perfect fit for signal and image
 * processing", IEEE Signal Processing Magazine 16(6), 1999 (uniform B-splines).
 * Private to the path-integration engine. */
#ifndef GEARPI_PI_BSPLINE_H
#define GEARPI_PI_BSPLINE_H

#include <stddef.h>

#include "gearpi/error.h"

#define GP_BSPLINE_MAX_DEGREE 7

typedef struct gp_bspline {
    int degree;   /* k: 1, 3, 5 or 7 */
    int n;        /* nodes */
    int m;        /* coefficients: n + k - 1 */
    double lo, h; /* first node and node spacing (same units as x) */
    int kl, ku;   /* band of the system matrix */
    int width;    /* stored band width per row: 2 kl + ku + 1 */
    double *lu;   /* banded LU factors, m rows of `width` (owned) */
    int *piv;     /* row interchanges of the elimination (owned) */
} gp_bspline;

/* Factor the interpolation system of degree `degree` on n nodes spanning [lo, hi]
 * (n >= degree + 3, hi > lo). On error b is left zeroed. Free with gp_bspline_free. */
gp_status gp_bspline_create(gp_bspline *b, int degree, int n, double lo, double hi,
                            gp_error *err);

/* Release what b owns and zero it (b may be NULL). */
void gp_bspline_free(gp_bspline *b);

/* Coefficients c[a * cs], a < m, of the spline through f[i * fs], i < n. */
void gp_bspline_coefficients(const gp_bspline *b, const double *f, ptrdiff_t fs, double *c,
                             ptrdiff_t cs);

/* The same for `count` interleaved lines at once: value i of line l is f[i * fs + l] and
 * coefficient a of line l goes to c[a * cs + l] (lines contiguous, as the columns of a
 * row-major 2-D array). f and c must not overlap. */
void gp_bspline_coefficients_lines(const gp_bspline *b, int count, const double *f,
                                   ptrdiff_t fs, double *c, ptrdiff_t cs);

/* The solve behind both: count interleaved right-hand sides already laid out as
 * coefficients, entry r < m of line l at y[r * ys + l], with f_i in row (k-1)/2 + i and the
 * end rows zero; overwritten by the coefficients (in place, no other memory). */
void gp_bspline_solve_lines(const gp_bspline *b, int count, double *y, ptrdiff_t ys);

/* Weights w[0..k] of the k+1 cardinal B-splines of degree k that are nonzero on a knot
 * interval, at local coordinate t in [0, 1]; w[s] belongs to the s-th coefficient from
 * the interval's first one. They sum to 1. */
void gp_bspline_weights(int degree, double t, double *w);

/* Derivatives d/dt of those weights at t (multiply by 1/h for d/dx). */
void gp_bspline_derivative_weights(int degree, double t, double *w);

/* The basis at x: writes the k+1 weights and returns the index of the first coefficient
 * they belong to, or -1 if x lies outside [lo, hi] (by more than 1e-9 h). */
int gp_bspline_basis(const gp_bspline *b, double x, double *w);

/* s(x) for coefficients c (stride 1); 0 outside [lo, hi]. */
double gp_bspline_eval(const gp_bspline *b, const double *c, double x);

/* Adds to out[a] (a < m) the integral of x^p B_a(x) over [x0, x1] intersected with
 * [lo, hi], p = 0, 1 or 2 (exact: Gauss–Legendre on each knot interval). */
void gp_bspline_integrals(const gp_bspline *b, double x0, double x1, int p, double *out);

/* Quadrature weights of the nodes: w[i] (i < n) such that sum_i w[i] f[i] is the integral
 * over [lo, hi] of the spline through f. */
gp_status gp_bspline_node_weights(const gp_bspline *b, double *w, gp_error *err);

#endif
