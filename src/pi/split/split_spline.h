/* The interpolant of the split scheme's density (split_method.c): the 2-D tensor quintic
 * B-spline of the node values on an nd grid, continued by zeros beyond the box, exactly as
 * the engine's passes see it. Private to the scheme (and its tests). */
#ifndef GEARPI_PI_SPLIT_SPLINE_H
#define GEARPI_PI_SPLIT_SPLINE_H

#include "gearpi/nd.h"

#define GP_SPLIT_PAD 6 /* coefficients kept beyond each end, as the passes (pass_impl.h) */

/* Coefficients of a 2-D grid: (n0 + 2 PAD)(n1 + 2 PAD). */
long gp_split_coefficient_count(const gp_nd_grid *g);

/* The coefficients of p (node values, axis 0 fastest) into coef[(i1 + PAD) m0 + i0 + PAD],
 * m0 = n0 + 2 PAD (gp_split_coefficient_count doubles, caller's). */
void gp_split_coefficients(const gp_nd_grid *g, const double *p, double *coef);

/* The interpolant at (x, v) from the coefficients; 0 outside the box. */
double gp_split_value(const gp_nd_grid *g, const double *coef, double x, double v);

/* Quintic coefficients of one line of n values (stride), continued by zeros, into
 * c[0 .. n + 2 PAD) (coefficient k of the line at c[k + PAD]). */
void gp_split_line_coefficients(const double *src, long stride, int n, double *c);

/* The integral over [a, b] (axis units; infinite ends allowed) of the line's spline, c
 * from gp_split_line_coefficients, nodes lo + i h. */
double gp_split_line_integral(const double *c, int n, double lo, double h, double a, double b);

#endif
