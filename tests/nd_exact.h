/* Exact Gaussian oracles for the d-dimensional engine's tests (header only, test code):
 *  - the moments of z' = A z + b + xi, E[xi xi^T] = B delta, from fine RK4 of
 *    m' = A m + b, P' = A P + P A^T + B;
 *  - the stationary moments (A m + b = 0, the Lyapunov equation A P + P A^T + B = 0) by
 *    Gaussian elimination on the Kronecker system;
 *  - the moments after n steps of the split itself (each sub-flow of gp_nd_linear's
 *    composition applied to the Gaussian exactly: the row flows as affine maps, the OU
 *    block by RK4 of its own moment equations), which separates the engine's
 *    interpolation error from the splitting error.
 * None of it calls the engine's own matrix code. */
#ifndef GEARPI_TEST_ND_EXACT_H
#define GEARPI_TEST_ND_EXACT_H

#include <math.h>
#include <string.h>

#include "gearpi/nd.h"

#define NDX (GP_ND_MAX_DIM)

/* dm = A m + b, dP = A P + P A^T + B restricted to the coordinates with mask[i] (mask
 * NULL: all); the other rows and columns of dm and dP are zero */
static inline void ndx_rhs(int d, const double *A, const double *b, const double *B, const int *mask,
                    const double *m, const double *P, double *dm, double *dP) {
    for (int i = 0; i < d; i++) {
        dm[i] = 0.0;
        if (mask && !mask[i])
            continue;
        double s = b ? b[i] : 0.0;
        for (int k = 0; k < d; k++)
            if (!mask || mask[k])
                s += A[i * d + k] * m[k];
        dm[i] = s;
    }
    for (int i = 0; i < d; i++)
        for (int j = 0; j < d; j++) {
            dP[i * d + j] = 0.0;
            if (mask && (!mask[i] || !mask[j]))
                continue;
            double s = B[i * d + j];
            for (int k = 0; k < d; k++)
                if (!mask || mask[k])
                    s += A[i * d + k] * P[k * d + j] + P[i * d + k] * A[j * d + k];
            dP[i * d + j] = s;
        }
}

/* Advance (m, P) over time t by `steps` RK4 steps (restricted to mask, see ndx_rhs). */
static inline void ndx_rk4(int d, const double *A, const double *b, const double *B, const int *mask,
                    double *m, double *P, double t, long steps) {
    double h = t / steps;
    double k1m[NDX], k2m[NDX], k3m[NDX], k4m[NDX], tm[NDX];
    static double k1P[NDX * NDX], k2P[NDX * NDX], k3P[NDX * NDX], k4P[NDX * NDX], tP[NDX * NDX];
    int dd = d * d;
    for (long s = 0; s < steps; s++) {
        ndx_rhs(d, A, b, B, mask, m, P, k1m, k1P);
        for (int i = 0; i < d; i++)
            tm[i] = m[i] + 0.5 * h * k1m[i];
        for (int i = 0; i < dd; i++)
            tP[i] = P[i] + 0.5 * h * k1P[i];
        ndx_rhs(d, A, b, B, mask, tm, tP, k2m, k2P);
        for (int i = 0; i < d; i++)
            tm[i] = m[i] + 0.5 * h * k2m[i];
        for (int i = 0; i < dd; i++)
            tP[i] = P[i] + 0.5 * h * k2P[i];
        ndx_rhs(d, A, b, B, mask, tm, tP, k3m, k3P);
        for (int i = 0; i < d; i++)
            tm[i] = m[i] + h * k3m[i];
        for (int i = 0; i < dd; i++)
            tP[i] = P[i] + h * k3P[i];
        ndx_rhs(d, A, b, B, mask, tm, tP, k4m, k4P);
        for (int i = 0; i < d; i++)
            m[i] += h / 6.0 * (k1m[i] + 2 * k2m[i] + 2 * k3m[i] + k4m[i]);
        for (int i = 0; i < dd; i++)
            P[i] += h / 6.0 * (k1P[i] + 2 * k2P[i] + 2 * k3P[i] + k4P[i]);
    }
}

/* Solve M x = r (n unknowns, M overwritten) by elimination with partial pivoting. */
static inline void ndx_solve(int n, double *M, double *r) {
    for (int c = 0; c < n; c++) {
        int piv = c;
        for (int i = c + 1; i < n; i++)
            if (fabs(M[i * n + c]) > fabs(M[piv * n + c]))
                piv = i;
        for (int k = 0; k < n; k++) {
            double t = M[c * n + k];
            M[c * n + k] = M[piv * n + k];
            M[piv * n + k] = t;
        }
        double t = r[c];
        r[c] = r[piv];
        r[piv] = t;
        for (int i = c + 1; i < n; i++) {
            double f = M[i * n + c] / M[c * n + c];
            for (int k = c; k < n; k++)
                M[i * n + k] -= f * M[c * n + k];
            r[i] -= f * r[c];
        }
    }
    for (int i = n - 1; i >= 0; i--) {
        double s = r[i];
        for (int k = i + 1; k < n; k++)
            s -= M[i * n + k] * r[k];
        r[i] = s / M[i * n + i];
    }
}

/* Stationary mean and covariance (d <= 6: the Kronecker system has d^2 unknowns). */
static inline void ndx_stationary(int d, const double *A, const double *b, const double *B, double *m,
                           double *P) {
    static double M[36 * 36];
    double Am[NDX * NDX], r[36];
    memcpy(Am, A, sizeof(double) * (size_t)(d * d));
    for (int i = 0; i < d; i++)
        m[i] = -b[i];
    ndx_solve(d, Am, m);
    int n = d * d;
    memset(M, 0, sizeof(double) * (size_t)(n * n));
    for (int i = 0; i < d; i++)
        for (int j = 0; j < d; j++) {
            int row = i * d + j;
            for (int k = 0; k < d; k++) {
                M[row * n + k * d + j] += A[i * d + k];
                M[row * n + i * d + k] += A[j * d + k];
            }
            r[row] = -B[i * d + j];
        }
    ndx_solve(n, M, r);
    for (int i = 0; i < n; i++)
        P[i] = r[i];
}

/* Row i's flow over tau applied to (m, P) exactly: z_i -> e^{a tau} z_i + phi (g0 + gc.z). */
static inline void ndx_row(const gp_nd_linear *md, int i, double tau, double *m, double *P) {
    int d = md->d;
    double a = md->ou[i] ? 0.0 : md->A[i * d + i], row[NDX] = {0}, c0;
    double phi = a != 0.0 ? (exp(a * tau) - 1.0) / a : tau;
    for (int j = 0; j < d; j++)
        if (j != i && !(md->ou[i] && md->ou[j]))
            row[j] = phi * md->A[i * d + j];
    row[i] = exp(a * tau);
    c0 = phi * md->b[i];
    /* z_i' = row . z + c0, the other coordinates unchanged */
    double mi = c0, Pi[NDX];
    for (int j = 0; j < d; j++)
        mi += row[j] * m[j];
    for (int c = 0; c < d; c++) {
        double s = 0.0;
        for (int k = 0; k < d; k++)
            s += row[k] * P[k * d + c];
        Pi[c] = s;
    }
    double pii = 0.0;
    for (int k = 0; k < d; k++)
        pii += Pi[k] * row[k];
    for (int c = 0; c < d; c++)
        P[i * d + c] = P[c * d + i] = Pi[c];
    P[i * d + i] = pii;
    m[i] = mi;
}

/* The OU block's flow over h on (m, P): the block's own linear SDE, with the cross
 * covariances to the frozen coordinates carried along: RK4 on the full (m, P) with A and B
 * restricted to the block (the frozen rows have zero drift). */
static inline void ndx_ou(const gp_nd_linear *md, double h, double *m, double *P) {
    int d = md->d;
    double A[NDX * NDX] = {0};
    for (int i = 0; i < d; i++)
        for (int j = 0; j < d; j++)
            if (md->ou[i] && md->ou[j])
                A[i * d + j] = md->A[i * d + j];
    ndx_rk4(d, A, NULL, md->B, NULL, m, P, h, 64);
}

/* `steps` steps of the split composition of gp_nd_linear on (m, P). */
static inline void ndx_split(const gp_nd_linear *md, double h, long steps, double *m, double *P) {
    for (long s = 0; s < steps; s++) {
        for (int k = 0; k < md->n_order; k++)
            ndx_row(md, md->order[k], 0.5 * h, m, P);
        ndx_ou(md, h, m, P);
        for (int k = md->n_order - 1; k >= 0; k--)
            ndx_row(md, md->order[k], 0.5 * h, m, P);
    }
}

#endif
