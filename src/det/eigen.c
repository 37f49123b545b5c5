/* Eigenvalues of a small real matrix (det_nd.h, gp_det_eigenvalues): reduction to upper
 * Hessenberg form by stabilised elementary similarity transformations, then the shifted
 * QR algorithm with Francis double shifts (Wilkinson & Reinsch, Handbook for Automatic
 * Computation II, Springer 1971, procedures elmhes and hqr). For the Floquet multipliers
 * of the d-dimensional models, d <= GP_LYAP_MAX_DIM. Arrays are indexed from 1 as in the
 * procedures. */
#include <math.h>
#include <string.h>

#include "gearpi/det_nd.h"

#define N_MAX GP_LYAP_MAX_DIM

static double sign_of(double a, double b) { return b >= 0.0 ? fabs(a) : -fabs(a); }

static void hessenberg(double a[N_MAX + 1][N_MAX + 1], int n) {
    for (int m = 2; m < n; m++) {
        double x = 0.0;
        int i = m;
        for (int j = m; j <= n; j++)
            if (fabs(a[j][m - 1]) > fabs(x)) {
                x = a[j][m - 1];
                i = j;
            }
        if (i != m) {
            for (int j = m - 1; j <= n; j++) {
                const double tmp = a[i][j];
                a[i][j] = a[m][j];
                a[m][j] = tmp;
            }
            for (int j = 1; j <= n; j++) {
                const double tmp = a[j][i];
                a[j][i] = a[j][m];
                a[j][m] = tmp;
            }
        }
        if (x != 0.0)
            for (i = m + 1; i <= n; i++) {
                double y = a[i][m - 1];
                if (y != 0.0) {
                    y /= x;
                    a[i][m - 1] = y;
                    for (int j = m; j <= n; j++)
                        a[i][j] -= y * a[m][j];
                    for (int j = 1; j <= n; j++)
                        a[j][m] += y * a[j][i];
                }
            }
    }
    for (int i = 3; i <= n; i++) /* the multipliers stored below the subdiagonal */
        for (int j = 1; j < i - 1; j++)
            a[i][j] = 0.0;
}

/* hqr: the eigenvalues of the upper Hessenberg a (destroyed) into wr, wi (1-based). */
static int hqr(double a[N_MAX + 1][N_MAX + 1], int n, double *wr, double *wi) {
    int nn, m, l, k, j, its, i, mmin;
    double z = 0, y, x, w, v, u, t, s, r = 0, q = 0, p = 0, anorm = 0.0;
    for (i = 1; i <= n; i++)
        for (j = (i > 1 ? i - 1 : 1); j <= n; j++)
            anorm += fabs(a[i][j]);
    nn = n;
    t = 0.0;
    while (nn >= 1) {
        its = 0;
        do {
            for (l = nn; l >= 2; l--) {
                s = fabs(a[l - 1][l - 1]) + fabs(a[l][l]);
                if (s == 0.0)
                    s = anorm;
                if (fabs(a[l][l - 1]) + s == s) {
                    a[l][l - 1] = 0.0;
                    break;
                }
            }
            x = a[nn][nn];
            if (l == nn) {
                wr[nn] = x + t;
                wi[nn--] = 0.0;
            } else {
                y = a[nn - 1][nn - 1];
                w = a[nn][nn - 1] * a[nn - 1][nn];
                if (l == nn - 1) {
                    p = 0.5 * (y - x);
                    q = p * p + w;
                    z = sqrt(fabs(q));
                    x += t;
                    if (q >= 0.0) {
                        z = p + sign_of(z, p);
                        wr[nn - 1] = wr[nn] = x + z;
                        if (z != 0.0)
                            wr[nn] = x - w / z;
                        wi[nn - 1] = wi[nn] = 0.0;
                    } else {
                        wr[nn - 1] = wr[nn] = x + p;
                        wi[nn - 1] = -(wi[nn] = z);
                    }
                    nn -= 2;
                } else {
                    if (its == 60)
                        return 1;
                    if (its == 10 || its == 20) { /* exceptional shift */
                        t += x;
                        for (i = 1; i <= nn; i++)
                            a[i][i] -= x;
                        s = fabs(a[nn][nn - 1]) + fabs(a[nn - 1][nn - 2]);
                        y = x = 0.75 * s;
                        w = -0.4375 * s * s;
                    }
                    ++its;
                    for (m = nn - 2; m >= l; m--) {
                        z = a[m][m];
                        r = x - z;
                        s = y - z;
                        p = (r * s - w) / a[m + 1][m] + a[m][m + 1];
                        q = a[m + 1][m + 1] - z - r - s;
                        r = a[m + 2][m + 1];
                        s = fabs(p) + fabs(q) + fabs(r);
                        p /= s;
                        q /= s;
                        r /= s;
                        if (m == l)
                            break;
                        u = fabs(a[m][m - 1]) * (fabs(q) + fabs(r));
                        v = fabs(p) * (fabs(a[m - 1][m - 1]) + fabs(z) + fabs(a[m + 1][m + 1]));
                        if (u + v == v)
                            break;
                    }
                    for (i = m + 2; i <= nn; i++) {
                        a[i][i - 2] = 0.0;
                        if (i != m + 2)
                            a[i][i - 3] = 0.0;
                    }
                    for (k = m; k <= nn - 1; k++) {
                        if (k != m) {
                            p = a[k][k - 1];
                            q = a[k + 1][k - 1];
                            r = 0.0;
                            if (k != nn - 1)
                                r = a[k + 2][k - 1];
                            if ((x = fabs(p) + fabs(q) + fabs(r)) != 0.0) {
                                p /= x;
                                q /= x;
                                r /= x;
                            }
                        }
                        if ((s = sign_of(sqrt(p * p + q * q + r * r), p)) != 0.0) {
                            if (k == m) {
                                if (l != m)
                                    a[k][k - 1] = -a[k][k - 1];
                            } else {
                                a[k][k - 1] = -s * x;
                            }
                            p += s;
                            x = p / s;
                            y = q / s;
                            z = r / s;
                            q /= p;
                            r /= p;
                            for (j = k; j <= nn; j++) {
                                p = a[k][j] + q * a[k + 1][j];
                                if (k != nn - 1) {
                                    p += r * a[k + 2][j];
                                    a[k + 2][j] -= p * z;
                                }
                                a[k + 1][j] -= p * y;
                                a[k][j] -= p * x;
                            }
                            mmin = nn < k + 3 ? nn : k + 3;
                            for (i = l; i <= mmin; i++) {
                                p = x * a[i][k] + y * a[i][k + 1];
                                if (k != nn - 1) {
                                    p += z * a[i][k + 2];
                                    a[i][k + 2] -= p * r;
                                }
                                a[i][k + 1] -= p * q;
                                a[i][k] -= p;
                            }
                        }
                    }
                }
            }
        } while (l < nn - 1);
    }
    return 0;
}

gp_status gp_det_eigenvalues(int n, const double *A, double *re, double *im, gp_error *err) {
    if (n < 1 || n > N_MAX || !A || !re || !im)
        return gp_error_set(err, GP_ERR_INVALID, "eigenvalues: n = %d outside 1 .. %d", n,
                            N_MAX);
    double a[N_MAX + 1][N_MAX + 1], wr[N_MAX + 1], wi[N_MAX + 1];
    memset(a, 0, sizeof a);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            if (!isfinite(A[i * n + j]))
                return gp_error_set(err, GP_ERR_NUMERIC, "eigenvalues: a non-finite entry");
            a[i + 1][j + 1] = A[i * n + j];
        }
    hessenberg(a, n);
    if (hqr(a, n, wr, wi))
        return gp_error_set(err, GP_ERR_NUMERIC, "eigenvalues: the QR iteration did not converge");
    for (int i = 0; i < n; i++) {
        re[i] = wr[i + 1];
        im[i] = wi[i + 1];
    }
    /* larger modulus first; of a conjugate pair the positive imaginary part first */
    for (int i = 1; i < n; i++)
        for (int j = i; j > 0; j--) {
            const double mj = hypot(re[j], im[j]), mp = hypot(re[j - 1], im[j - 1]);
            if (mj > mp || (mj == mp && im[j] > im[j - 1])) {
                double tr = re[j], ti = im[j];
                re[j] = re[j - 1];
                im[j] = im[j - 1];
                re[j - 1] = tr;
                im[j - 1] = ti;
            } else {
                break;
            }
        }
    return GP_OK;
}
