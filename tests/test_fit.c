/* Tests of the least-squares cubic backlash fit (MODELS.md §2.1, fit.h).
 * The fit (Householder QR) is checked against an independent solution of the same
 * problem (the 3x3 normal equations in long double, solved by Cramer's rule, on the
 * unscaled columns), against the optimality conditions (the residual is orthogonal to
 * the columns 1, x, x^3; moving any coefficient increases the sum of squares), against
 * exact cases (a contact law that is linear or zero on the whole interval is fitted
 * exactly), and against the values MODELS.md §2.1 states for C2's problem. */
#include <math.h>
#include <stdio.h>

#include "gearpi/fit.h"
#include "testutil.h"

static double point(double lo, double hi, int n, int i) {
    return i == n - 1 ? hi : lo + (hi - lo) * i / (n - 1);
}

/* Sum of squared residuals of coefficients (a0, a1, a3), in long double. */
static long double ssr(double lo, double hi, double xc, int n, double a0, double a1, double a3) {
    long double s = 0;
    for (int i = 0; i < n; i++) {
        long double x = point(lo, hi, n, i);
        long double r = a0 + a1 * x + a3 * x * x * x - gp_fit_contact_law((double)x, xc);
        s += r * r;
    }
    return s;
}

static long double det3(long double m[3][3]) {
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
           m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

/* The normal equations (A^T A) c = A^T g with columns 1, x, x^3, by Cramer's rule. */
static void normal_equations(double lo, double hi, double xc, int n, long double c[3]) {
    long double s[7] = {0}, t[4] = {0}; /* s[k] = sum x^k, t[k] = sum x^k g */
    for (int i = 0; i < n; i++) {
        long double x = point(lo, hi, n, i), g = gp_fit_contact_law((double)x, xc), p = 1;
        for (int k = 0; k <= 6; k++) {
            s[k] += p;
            if (k <= 3)
                t[k] += p * g;
            p *= x;
        }
    }
    int e[3] = {0, 1, 3};
    long double m[3][3], b[3];
    for (int i = 0; i < 3; i++) {
        b[i] = t[e[i]];
        for (int j = 0; j < 3; j++)
            m[i][j] = s[e[i] + e[j]];
    }
    long double d = det3(m);
    for (int k = 0; k < 3; k++) {
        long double mk[3][3];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                mk[i][j] = j == k ? b[i] : m[i][j];
        c[k] = det3(mk) / d;
    }
}

static void check_problem(double lo, double hi, double xc, int n) {
    gp_fit f;
    gp_error err;
    CHECK(gp_fit_backlash(lo, hi, xc, n, &f, &err) == GP_OK);

    /* 1. the independent solution */
    long double c[3];
    normal_equations(lo, hi, xc, n, c);
    CHECK_CLOSE(f.a0, (double)c[0], 1e-10);
    CHECK_CLOSE(f.a1, (double)c[1], 1e-10);
    CHECK_CLOSE(f.a3, (double)c[2], 1e-10);

    /* 2. the residual is orthogonal to each column, relative to the column and residual norms */
    long double dot[3] = {0}, norm[3] = {0}, rr = 0;
    for (int i = 0; i < n; i++) {
        long double x = point(lo, hi, n, i);
        long double r = gp_fit_eval(&f, (double)x) - gp_fit_contact_law((double)x, xc);
        long double col[3] = {1, x, x * x * x};
        for (int j = 0; j < 3; j++) {
            dot[j] += col[j] * r;
            norm[j] += col[j] * col[j];
        }
        rr += r * r;
    }
    for (int j = 0; j < 3; j++)
        CHECK(fabsl(dot[j]) <= 1e-12 * sqrtl(norm[j] * rr));

    /* 3. the reported residual is the RMS of the residuals */
    CHECK_CLOSE(f.residual, sqrt((double)(rr / n)), 1e-13 * fmax(f.residual, 1e-300));

    /* 4. moving any coefficient either way increases the sum of squares */
    long double s0 = ssr(lo, hi, xc, n, f.a0, f.a1, f.a3);
    for (int j = 0; j < 3; j++) {
        for (int sign = -1; sign <= 1; sign += 2) {
            double d[3] = {0, 0, 0};
            d[j] = sign * 1e-4;
            long double s1 = ssr(lo, hi, xc, n, f.a0 + d[0], f.a1 + d[1], f.a3 + d[2]);
            CHECK(s1 > s0);
        }
    }
}

int main(void) {
    /* C2's stated problem (MODELS.md §2.1): about 0.903, 1.087, -0.209 */
    gp_fit f;
    CHECK(gp_fit_backlash(-1.7, 0.9, -0.9, 261, &f, NULL) == GP_OK);
    printf("C2 fit: a0 = %.6f, a1 = %.6f, a3 = %.6f, rms residual = %.6f\n", f.a0, f.a1, f.a3,
           f.residual);
    CHECK_CLOSE(f.a0, 0.903, 5e-4); /* MODELS.md §2.1's values are rounded to three decimals */
    CHECK_CLOSE(f.a1, 1.087, 5e-4);
    CHECK_CLOSE(f.a3, -0.209, 5e-4);
    check_problem(-1.7, 0.9, -0.9, 261);
    check_problem(-1.7, 0.9, -0.9, 4); /* the fewest points that leave a residual */
    check_problem(-3, 5, 0.7, 1001);
    check_problem(10, 12, 11, 57); /* far from the origin: the columns are nearly parallel */

    /* three points: the cubic interpolates them */
    CHECK(gp_fit_backlash(-1.7, 0.9, -0.9, 3, &f, NULL) == GP_OK);
    for (int i = 0; i < 3; i++) {
        double x = point(-1.7, 0.9, 3, i);
        CHECK_CLOSE(gp_fit_eval(&f, x), gp_fit_contact_law(x, -0.9), 1e-14);
    }
    CHECK(f.residual < 1e-14);

    /* exact cases: the law is linear (contact below lo) or zero (contact above hi) */
    CHECK(gp_fit_backlash(-1, 1, -2, 50, &f, NULL) == GP_OK);
    CHECK_CLOSE(f.a0, 2, 1e-13);
    CHECK_CLOSE(f.a1, 1, 1e-13);
    CHECK_CLOSE(f.a3, 0, 1e-13);
    CHECK(f.residual < 1e-13);
    CHECK(gp_fit_backlash(-1, 1, 3, 50, &f, NULL) == GP_OK);
    CHECK(fabs(f.a0) < 1e-15 && fabs(f.a1) < 1e-15 && fabs(f.a3) < 1e-15 && f.residual < 1e-15);

    /* the contact law itself */
    CHECK(gp_fit_contact_law(-1.0, -0.9) == 0);
    CHECK(gp_fit_contact_law(-0.9, -0.9) == 0);
    CHECK_CLOSE(gp_fit_contact_law(0.1, -0.9), 1.0, 1e-15);

    /* bad input */
    gp_error err;
    CHECK(gp_fit_backlash(1, 1, 0, 10, &f, &err) == GP_ERR_INVALID);
    CHECK(gp_fit_backlash(1, 0, 0, 10, &f, &err) == GP_ERR_INVALID);
    CHECK(gp_fit_backlash(0, 1, 0.5, 2, &f, &err) == GP_ERR_INVALID);
    CHECK(gp_fit_backlash(0, 1, NAN, 10, &f, &err) == GP_ERR_INVALID);
    CHECK(gp_fit_backlash(-INFINITY, 1, 0, 10, &f, &err) == GP_ERR_INVALID);
    return gp_test_finish("test_fit");
}
