/* Small dense matrices of the d-dimensional engine (see dense.h). */
#include "nd/dense.h"

#include <math.h>
#include <string.h>

#include "gearpi/nd.h"

#define NMAX (2 * GP_ND_MAX_DIM)

void gp_nd_matmul(int n, const double *a, const double *b, double *c) {
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            double s = 0.0;
            for (int k = 0; k < n; k++)
                s += a[i * n + k] * b[k * n + j];
            c[i * n + j] = s;
        }
}

int gp_nd_cholesky(int n, const double *a, double *l) {
    memset(l, 0, sizeof(double) * (size_t)(n * n));
    for (int j = 0; j < n; j++) {
        double s = a[j * n + j];
        for (int k = 0; k < j; k++)
            s -= l[j * n + k] * l[j * n + k];
        if (!(s > 0.0))
            return -1;
        double d = sqrt(s);
        l[j * n + j] = d;
        for (int i = j + 1; i < n; i++) {
            double t = a[i * n + j];
            for (int k = 0; k < j; k++)
                t -= l[i * n + k] * l[j * n + k];
            l[i * n + j] = t / d;
        }
    }
    return 0;
}

int gp_nd_ldl(int n, const double *a, double tol, double *l, double *dv) {
    double big = 0.0;
    for (int i = 0; i < n; i++)
        big = fmax(big, fabs(a[i * n + i]));
    memset(l, 0, sizeof(double) * (size_t)(n * n));
    for (int j = 0; j < n; j++) {
        l[j * n + j] = 1.0;
        double s = a[j * n + j];
        for (int k = 0; k < j; k++)
            s -= l[j * n + k] * l[j * n + k] * dv[k];
        if (s < -tol * big)
            return -1;
        if (s <= tol * big) {
            dv[j] = 0.0;
            continue; /* column j of L stays zero below the diagonal */
        }
        dv[j] = s;
        for (int i = j + 1; i < n; i++) {
            double t = a[i * n + j];
            for (int k = 0; k < j; k++)
                t -= l[i * n + k] * l[j * n + k] * dv[k];
            l[i * n + j] = t / s;
        }
    }
    return 0;
}

int gp_nd_lu(int n, const double *a, double *l, double *u) {
    memcpy(u, a, sizeof(double) * (size_t)(n * n));
    memset(l, 0, sizeof(double) * (size_t)(n * n));
    for (int j = 0; j < n; j++) {
        l[j * n + j] = 1.0;
        double piv = u[j * n + j];
        if (piv == 0.0 || !isfinite(piv))
            return -1;
        for (int i = j + 1; i < n; i++) {
            double m = u[i * n + j] / piv;
            l[i * n + j] = m;
            for (int k = j; k < n; k++)
                u[i * n + k] -= m * u[j * n + k];
            u[i * n + j] = 0.0;
        }
    }
    return 0;
}

void gp_nd_unit_lower_inverse(int n, const double *l, double *li) {
    memset(li, 0, sizeof(double) * (size_t)(n * n));
    for (int j = 0; j < n; j++) {
        li[j * n + j] = 1.0;
        for (int i = j + 1; i < n; i++) {
            double s = 0.0;
            for (int k = j; k < i; k++)
                s -= l[i * n + k] * li[k * n + j];
            li[i * n + j] = s;
        }
    }
}

void gp_nd_expm(int n, const double *a, double *e) {
    double norm = 0.0;
    for (int i = 0; i < n; i++) {
        double row = 0.0;
        for (int j = 0; j < n; j++)
            row += fabs(a[i * n + j]);
        norm = fmax(norm, row);
    }
    int sq = 0;
    while (norm > 0.125 && sq < 60) {
        norm *= 0.5;
        sq++;
    }
    double scale = ldexp(1.0, -sq), x[NMAX * NMAX], term[NMAX * NMAX], tmp[NMAX * NMAX];
    for (int i = 0; i < n * n; i++)
        x[i] = a[i] * scale;
    memset(e, 0, sizeof(double) * (size_t)(n * n));
    memset(term, 0, sizeof(double) * (size_t)(n * n));
    for (int i = 0; i < n; i++)
        e[i * n + i] = term[i * n + i] = 1.0;
    for (int k = 1; k <= 18; k++) {
        gp_nd_matmul(n, term, x, tmp);
        for (int i = 0; i < n * n; i++) {
            term[i] = tmp[i] / k;
            e[i] += term[i];
        }
    }
    for (int s = 0; s < sq; s++) {
        gp_nd_matmul(n, e, e, tmp);
        memcpy(e, tmp, sizeof(double) * (size_t)(n * n));
    }
}
