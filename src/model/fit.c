/* Least-squares fit of the cubic backlash approximation (MODELS.md §2.1).
 * Method: Householder QR of the n x 3 design matrix [1, x/h, (x/h)^3] (h = max(|lo|, |hi|),
 * a column scaling that keeps the entries of order one), applied to the right-hand side,
 * then back-substitution; the residual is the norm of the last n - 3 entries of Q^T b.
 * (Golub & Van Loan, Matrix Computations, 4th ed., 5.1-5.3.) */
#include "gearpi/fit.h"

#include <math.h>
#include <stdlib.h>

double gp_fit_contact_law(double x, double contact) { return x > contact ? x - contact : 0.0; }

double gp_fit_eval(const gp_fit *f, double x) { return f->a0 + x * (f->a1 + x * x * f->a3); }

gp_status gp_fit_backlash(double lo, double hi, double contact, int n, gp_fit *out,
                          gp_error *err) {
    if (!isfinite(lo) || !isfinite(hi) || !isfinite(contact))
        return gp_error_set(err, GP_ERR_INVALID, "fit: lo, hi and contact must be finite");
    if (!(lo < hi))
        return gp_error_set(err, GP_ERR_INVALID, "fit: lo = %g must be below hi = %g", lo, hi);
    if (n < 3)
        return gp_error_set(err, GP_ERR_INVALID, "fit: needs at least 3 points (got %d)", n);

    /* Columns 1, x/h, (x/h)^3 with h = max(|lo|, |hi|): entries of order one. */
    double h = fmax(fabs(lo), fabs(hi));
    double *a = malloc(sizeof(double) * 4 * (size_t)n); /* column-major: 3 columns + rhs */
    if (!a)
        return gp_error_set(err, GP_ERR_NOMEM, "fit: out of memory for %d points", n);
    double *col[4] = {a, a + n, a + 2 * (size_t)n, a + 3 * (size_t)n};
    for (int i = 0; i < n; i++) {
        double x = (i == n - 1) ? hi : lo + (hi - lo) * i / (n - 1);
        double s = x / h;
        col[0][i] = 1.0;
        col[1][i] = s;
        col[2][i] = s * s * s;
        col[3][i] = gp_fit_contact_law(x, contact);
    }

    /* Householder QR, applied to the right-hand side as well. */
    double r[3][3] = {{0}};
    for (int j = 0; j < 3; j++) {
        double norm = 0;
        for (int i = j; i < n; i++)
            norm = hypot(norm, col[j][i]);
        if (norm == 0) {
            free(a);
            return gp_error_set(err, GP_ERR_NUMERIC, "fit: design matrix is rank deficient");
        }
        double alpha = col[j][j] > 0 ? -norm : norm; /* avoid cancellation in v_j */
        /* v = x - alpha e_j, stored in place of column j below the diagonal */
        col[j][j] -= alpha;
        double vv = 0;
        for (int i = j; i < n; i++)
            vv += col[j][i] * col[j][i];
        for (int k = j + 1; k < 4; k++) {
            double dot = 0;
            for (int i = j; i < n; i++)
                dot += col[j][i] * col[k][i];
            double f = 2 * dot / vv;
            for (int i = j; i < n; i++)
                col[k][i] -= f * col[j][i];
        }
        r[j][j] = alpha;
        for (int k = j + 1; k < 3; k++)
            r[j][k] = col[k][j];
    }
    double qtb[3] = {col[3][0], col[3][1], col[3][2]};
    /* The rest of Q^T b is the residual vector in the rotated basis. */
    double ssr = 0;
    for (int i = 3; i < n; i++)
        ssr += col[3][i] * col[3][i];
    free(a);

    /* Condition check: a tiny diagonal of R relative to the largest means rank deficiency. */
    double rmax = fmax(fabs(r[0][0]), fmax(fabs(r[1][1]), fabs(r[2][2])));
    for (int j = 0; j < 3; j++)
        if (fabs(r[j][j]) <= 1e-13 * rmax)
            return gp_error_set(err, GP_ERR_NUMERIC, "fit: design matrix is rank deficient");

    double c[3];
    for (int j = 2; j >= 0; j--) {
        double s = qtb[j];
        for (int k = j + 1; k < 3; k++)
            s -= r[j][k] * c[k];
        c[j] = s / r[j][j];
    }
    out->a0 = c[0];
    out->a1 = c[1] / h;
    out->a3 = c[2] / (h * h * h);
    out->residual = sqrt(ssr / n);
    return GP_OK;
}
