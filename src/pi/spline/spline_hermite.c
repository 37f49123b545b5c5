/* Gauss–Hermite rule for the standard normal law (see spline_hermite.h). The orthonormal
 * polynomials phi_0 = 1, phi_1 = z, phi_{k+1} = (z phi_k - sqrt(k) phi_{k-1}) / sqrt(k+1)
 * satisfy phi_n' = sqrt(n) phi_{n-1}; their n roots lie in |z| < sqrt(4n + 2) and are
 * simple, so a fine scan finds one sign change per root and Newton's method (guarded by
 * the bracket) converges to machine precision. */
#include "pi/spline/spline_hermite.h"
#include "pi/spline/spline.h"

#include <math.h>
#include <stddef.h>

/* phi_n(z) and phi_{n-1}(z); sum of phi_k(z)^2 for k < n in *sq (may be NULL). */
static void hermite(int n, double z, double *pn, double *pn1, double *sq) {
    double a = 1.0, b = 0.0, s = 0.0; /* a = phi_k, b = phi_{k-1} */
    for (int k = 0; k < n; k++) {
        s += a * a;
        double next = (z * a - sqrt((double)k) * b) / sqrt(k + 1.0);
        b = a;
        a = next;
    }
    *pn = a;
    *pn1 = b;
    if (sq)
        *sq = s;
}

static double refine(int n, double lo, double hi) {
    double flo, f1, fhi;
    hermite(n, lo, &flo, &f1, NULL);
    hermite(n, hi, &fhi, &f1, NULL);
    double z = 0.5 * (lo + hi);
    for (int it = 0; it < 200; it++) {
        double f, fm1;
        hermite(n, z, &f, &fm1, NULL);
        if (f == 0.0)
            return z;
        if ((f < 0.0) == (flo < 0.0))
            lo = z;
        else
            hi = z;
        double d = sqrt((double)n) * fm1, step = (d != 0.0) ? f / d : 0.0;
        double next = z - step;
        if (!(next > lo && next < hi)) /* Newton left the bracket: bisect */
            next = 0.5 * (lo + hi);
        if (fabs(next - z) <= 1e-15 * (1.0 + fabs(z))) {
            z = next;
            break;
        }
        z = next;
    }
    return z;
}

gp_status gp_hermite_rule(int n, double *z, double *g, gp_error *err) {
    if (n < 1 || n > GP_HERMITE_MAX)
        return gp_error_set(err, GP_ERR_INVALID, "Gauss-Hermite: %d nodes (1 .. %d)", n,
                            GP_HERMITE_MAX);
    double L = sqrt(4.0 * n + 2.0);
    int scan = 200 * n; /* root spacing ~ pi / sqrt(n) >> 2 L / scan */
    int found = 0;
    double prev_z = -L, prev_f, tmp;
    hermite(n, prev_z, &prev_f, &tmp, NULL);
    for (int s = 1; s <= scan && found < n; s++) {
        double zz = -L + 2.0 * L * s / scan, f;
        hermite(n, zz, &f, &tmp, NULL);
        if (f == 0.0 || (f < 0.0) != (prev_f < 0.0)) {
            z[found++] = (f == 0.0) ? zz : refine(n, prev_z, zz);
            if (f == 0.0) { /* step past an exact root */
                s++;
                zz = -L + 2.0 * L * s / scan;
                hermite(n, zz, &f, &tmp, NULL);
            }
        }
        prev_z = zz;
        prev_f = f;
    }
    if (found != n)
        return gp_error_set(err, GP_ERR_NUMERIC, "Gauss-Hermite: found %d of %d roots", found, n);
    double total = 0.0;
    for (int j = 0; j < n; j++) {
        double pn, pn1, sq;
        hermite(n, z[j], &pn, &pn1, &sq);
        g[j] = 1.0 / sq;
        total += g[j];
    }
    /* symmetrise (the rule is exactly symmetric) and remove the last rounding of the sum */
    for (int j = 0; j < n / 2; j++) {
        double zz = 0.5 * (z[n - 1 - j] - z[j]), gg = 0.5 * (g[j] + g[n - 1 - j]);
        z[j] = -zz;
        z[n - 1 - j] = zz;
        g[j] = g[n - 1 - j] = gg;
    }
    if (n % 2)
        z[n / 2] = 0.0;
    total = 0.0;
    for (int j = 0; j < n; j++)
        total += g[j];
    for (int j = 0; j < n; j++)
        g[j] /= total;
    return GP_OK;
}

/* The automatic rule of the spline scheme (spline.h; docs/SPLINE.md, "Noise quadrature").
 * The integrand of a row is, in z, the spline of p_{n-1} (a piecewise polynomial of degree
 * k on pieces of width h_v / sigma in z) along a nearly affine backward map, times the
 * Gaussian. Six nodes integrate a polynomial of degree up to 11 against the Gaussian
 * exactly, so a Gaussian within one or two pieces of a quintic is integrated to rounding;
 * the knots between pieces are kinks whose size is that of the interpolation error (the
 * k-th derivative of the spline jumps by O(h) times p's (k+1)-th), so they need no node
 * each: one more node per h_v in sigma keeps the nodes' spacing at the centre below the
 * pieces' there. An impact of the rattle model is a jump of the backward map, hence of
 * the integrand, where Gauss rules lose their order: there the first rule,
 * 8 + ceil(2 r), is kept (C4 at 40T moved by an L1 distance of 1e-2 with 7 nodes instead
 * of 9). The convergence study of docs/SPLINE.md fixed the constants. */
int gp_spline_hermite_nodes(const gp_model *m, double D, double dt, double h_v) {
    double r = sqrt(D * dt) / h_v;
    if (!(r <= 100.0)) /* both rules give more than 48; also NaN */
        return 48;
    int n = m->type == GP_MODEL_RATTLE ? 8 + (int)ceil(2.0 * r) : 6 + (int)ceil(r);
    return n > 48 ? 48 : n;
}
