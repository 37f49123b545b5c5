/* Gauss–Hermite quadrature for the standard normal law: nodes z_j and weights g_j with
 * sum_j g_j f(z_j) ~ E f(Z), Z ~ N(0, 1), exact for polynomials of degree <= 2n - 1.
 * Used by the spline scheme (MODELS.md §3.4) for the Gaussian convolution in v over a step.
 * Nodes are the roots of the orthonormal (probabilists') Hermite polynomial of degree n,
 * bracketed by a scan and refined by Newton's method; g_j = 1 / sum_i phi_i(z_j)^2
 * (Christoffel numbers). Reference: Gautschi, Orthogonal Polynomials: Computation and
 * Approximation (2004), §1.4 and §3.1. Private to the path-integration engine. */
#ifndef GEARPI_PI_SPLINE_HERMITE_H
#define GEARPI_PI_SPLINE_HERMITE_H

#include "gearpi/error.h"

#define GP_HERMITE_MAX 64

/* The n-point rule (1 <= n <= GP_HERMITE_MAX) into caller arrays of n doubles: nodes
 * ascending (symmetric about 0), weights positive and summing to 1. */
gp_status gp_hermite_rule(int n, double *z, double *g, gp_error *err);

#endif
