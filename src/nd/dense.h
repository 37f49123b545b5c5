/* Small dense matrices of the d-dimensional engine (row-major, n <= 2 GP_ND_MAX_DIM):
 * products, Cholesky, LDL^T, LU without pivoting, the exponential. Internal. */
#ifndef GEARPI_ND_DENSE_H
#define GEARPI_ND_DENSE_H

/* c = a b (n x n); c may not alias a or b. */
void gp_nd_matmul(int n, const double *a, const double *b, double *c);

/* Lower Cholesky factor L (a = L L^T) in l; returns 0, or -1 if a is not positive
 * definite. */
int gp_nd_cholesky(int n, const double *a, double *l);

/* a = L diag(dv) L^T, L unit lower (in l), for a symmetric positive semidefinite a;
 * pivots below tol * max diagonal are set to 0 with their column of L. Returns 0, or -1
 * on a negative pivot beyond the tolerance. */
int gp_nd_ldl(int n, const double *a, double tol, double *l, double *dv);

/* a = L U without pivoting (L unit lower in l, U upper in u); returns 0, or -1 on a
 * zero pivot. */
int gp_nd_lu(int n, const double *a, double *l, double *u);

/* Inverse of a unit lower triangular l in li. */
void gp_nd_unit_lower_inverse(int n, const double *l, double *li);

/* e = exp(a) (n x n) by scaling and squaring with a degree-18 Taylor polynomial. */
void gp_nd_expm(int n, const double *a, double *e);

#endif
