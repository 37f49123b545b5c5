/* Gauss–Legendre quadrature on the reference interval [-1, 1]: the rules under the grid of
 * the source path-integration schemes (grid.h), the spline's integrals and the Rice-formula
 * integrals of reliability.h. Nodes and weights are tabulated data for k <= GP_GL_TABLE_MAX
 * and computed by Newton iteration on the Legendre polynomial beyond. */
#ifndef GEARPI_QUADRATURE_H
#define GEARPI_QUADRATURE_H

#include "gearpi/error.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

#define GP_GL_TABLE_MAX 10 /* k up to this from tables */
#define GP_GL_MAX 64       /* largest k accepted */

/* Gauss–Legendre rule with k points on [-1, 1] (1 <= k <= GP_GL_MAX): nodes ascending
 * and weights written to caller arrays of k doubles. Exact for polynomials of degree
 * <= 2k - 1. */
gp_status gp_gauss_legendre(int k, double *nodes, double *weights, gp_error *err);

/* The same computed by Newton iteration on P_k (any k in 1..GP_GL_MAX), never from the
 * tables; exposed so that tests can check the tables against it. */
gp_status gp_gauss_legendre_newton(int k, double *nodes, double *weights, gp_error *err);

GP_END_DECLS

#endif
