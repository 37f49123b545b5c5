/* Tests of the interpolating B-splines (src/pi/spline/bspline.c): the basis against the closed
 * forms of the cubic B-spline, exact reproduction of polynomials of degree <= k (which
 * not-a-knot interpolation guarantees), the derivative weights against differences, the order of convergence h^(k+1) measured by
 * halving h, exact integrals of polynomials through the integrals and the node weights,
 * the multi-line solve against the single-line one, and argument errors. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pi/spline/bspline.h"
#include "testutil.h"

static double poly(int deg, double x) { /* a fixed polynomial of exact degree deg */
    double p = 0.0;
    for (int j = deg; j >= 0; j--)
        p = p * x + (1.0 + 0.5 * j) * ((j & 1) ? -1.0 : 1.0);
    return p;
}

/* Exact integral of poly(deg, x) * x^q over [a, b]. */
static double poly_integral(int deg, int q, double a, double b) {
    double s = 0.0;
    for (int j = 0; j <= deg; j++) {
        double cj = (1.0 + 0.5 * j) * ((j & 1) ? -1.0 : 1.0);
        int e = j + q + 1;
        s += cj * (pow(b, e) - pow(a, e)) / e;
    }
    return s;
}

static void test_cubic_weights(void) {
    for (int i = 0; i <= 10; i++) {
        double t = i / 10.0, w[4];
        gp_bspline_weights(3, t, w);
        double u = 1.0 - t;
        CHECK_CLOSE(w[0], u * u * u / 6.0, 1e-15);
        CHECK_CLOSE(w[1], (3 * t * t * t - 6 * t * t + 4) / 6.0, 1e-15);
        CHECK_CLOSE(w[2], (3 * u * u * u - 6 * u * u + 4) / 6.0, 1e-15);
        CHECK_CLOSE(w[3], t * t * t / 6.0, 1e-15);
    }
    for (int k = 1; k <= GP_BSPLINE_MAX_DEGREE; k += 2)
        for (int i = 0; i <= 7; i++) {
            double w[GP_BSPLINE_MAX_DEGREE + 1], s = 0.0;
            gp_bspline_weights(k, i / 7.0, w);
            for (int q = 0; q <= k; q++) {
                s += w[q];
                CHECK(w[q] >= 0.0);
            }
            CHECK_CLOSE(s, 1.0, 1e-14);
        }
}

/* d/dt of the weights against central differences of the weights themselves. */
static void test_derivative_weights(void) {
    for (int k = 1; k <= GP_BSPLINE_MAX_DEGREE; k += 2)
        for (int i = 1; i < 10; i++) {
            double t = i / 10.0, h = 1e-5, w[GP_BSPLINE_MAX_DEGREE + 1], wp[GP_BSPLINE_MAX_DEGREE + 1],
                   wm[GP_BSPLINE_MAX_DEGREE + 1], sum = 0.0;
            gp_bspline_derivative_weights(k, t, w);
            gp_bspline_weights(k, t + h, wp);
            gp_bspline_weights(k, t - h, wm);
            for (int q = 0; q <= k; q++) {
                CHECK_CLOSE(w[q], (wp[q] - wm[q]) / (2 * h), 1e-8);
                sum += w[q];
            }
            CHECK_CLOSE(sum, 0.0, 1e-14); /* the weights sum to 1 for every t */
        }
}

static void test_polynomials(void) {
    for (int k = 1; k <= GP_BSPLINE_MAX_DEGREE; k += 2) {
        int n = 13;
        double lo = -1.3, hi = 2.1;
        gp_bspline b;
        gp_error err;
        CHECK(gp_bspline_create(&b, k, n, lo, hi, &err) == GP_OK);
        double f[13], *c = calloc((size_t)b.m, sizeof *c);
        for (int i = 0; i < n; i++)
            f[i] = poly(k, lo + i * b.h);
        gp_bspline_coefficients(&b, f, 1, c, 1);
        double worst = 0.0;
        for (int j = 0; j <= 400; j++) {
            double x = lo + (hi - lo) * j / 400.0;
            double e = fabs(gp_bspline_eval(&b, c, x) - poly(k, x));
            worst = e > worst ? e : worst;
        }
        CHECK(worst < 1e-11);
        CHECK(gp_bspline_eval(&b, c, hi + 0.01) == 0.0);
        CHECK(gp_bspline_eval(&b, c, lo - 0.01) == 0.0);
        /* integrals of x^q s(x), q = 0..2, over the whole grid and over a part */
        double *in = calloc((size_t)b.m, sizeof *in);
        for (int q = 0; q <= 2; q++) {
            for (int part = 0; part < 2; part++) {
                double a = part ? -0.77 : lo - 1.0, e = part ? 1.234 : hi + 1.0;
                memset(in, 0, (size_t)b.m * sizeof *in);
                gp_bspline_integrals(&b, a, e, q, in);
                double s = 0.0;
                for (int i = 0; i < b.m; i++)
                    s += in[i] * c[i];
                double ea = a < lo ? lo : a, ee = e > hi ? hi : e;
                CHECK_CLOSE(s, poly_integral(k, q, ea, ee), 1e-11);
            }
        }
        double *w = calloc((size_t)n, sizeof *w), s = 0.0;
        CHECK(gp_bspline_node_weights(&b, w, &err) == GP_OK);
        for (int i = 0; i < n; i++)
            s += w[i] * f[i];
        CHECK_CLOSE(s, poly_integral(k, 0, lo, hi), 1e-11);
        free(w);
        free(in);
        free(c);
        gp_bspline_free(&b);
    }
}

/* Largest interpolation error of a smooth function on n nodes, sampled densely. */
static double interp_error(int k, int n) {
    gp_bspline b;
    if (gp_bspline_create(&b, k, n, -3.0, 2.0, NULL) != GP_OK)
        return NAN;
    double *f = malloc((size_t)n * sizeof *f), *c = malloc((size_t)b.m * sizeof *c);
    for (int i = 0; i < n; i++) {
        double x = -3.0 + i * b.h;
        f[i] = exp(-0.5 * x * x) * cos(2.0 * x);
    }
    gp_bspline_coefficients(&b, f, 1, c, 1);
    double worst = 0.0;
    for (int j = 0; j <= 5000; j++) {
        double x = -3.0 + 5.0 * j / 5000.0;
        double e = fabs(gp_bspline_eval(&b, c, x) - exp(-0.5 * x * x) * cos(2.0 * x));
        worst = e > worst ? e : worst;
    }
    free(f);
    free(c);
    gp_bspline_free(&b);
    return worst;
}

static void test_order(void) {
    for (int k = 1; k <= 5; k += 2) {
        int n1 = k == 5 ? 161 : 81; /* quintic: asymptotic from ~160 nodes (measured) */
        double e1 = interp_error(k, n1), e2 = interp_error(k, 2 * n1 - 1);
        double order = log2(e1 / e2);
        printf("degree %d: error %.3g (%d nodes), %.3g (%d nodes), order %.2f\n", k, e1, n1, e2,
               2 * n1 - 1, order);
        CHECK(order > k + 1 - 0.3 && order < k + 1 + 0.3);
    }
}

static void test_lines(void) {
    int n = 17, count = 5;
    gp_bspline b;
    CHECK(gp_bspline_create(&b, 5, n, 0.0, 1.0, NULL) == GP_OK);
    double f[17 * 5], *c = calloc((size_t)b.m * count, sizeof *c),
                      *c1 = calloc((size_t)b.m, sizeof *c1);
    for (int i = 0; i < n; i++)
        for (int l = 0; l < count; l++)
            f[i * count + l] = sin(0.3 * i + l) + 0.1 * l;
    gp_bspline_coefficients_lines(&b, count, f, count, c, count);
    for (int l = 0; l < count; l++) {
        gp_bspline_coefficients(&b, f + l, count, c1, 1);
        for (int a = 0; a < b.m; a++)
            CHECK(c1[a] == c[a * count + l]);
    }
    free(c);
    free(c1);
    gp_bspline_free(&b);
}

static void test_errors(void) {
    gp_bspline b;
    gp_error err;
    CHECK(gp_bspline_create(&b, 4, 20, 0, 1, &err) == GP_ERR_INVALID);
    CHECK(gp_bspline_create(&b, 3, 5, 0, 1, &err) == GP_ERR_INVALID);
    CHECK(strstr(err.message, "nodes") != NULL);
    CHECK(gp_bspline_create(&b, 3, 20, 1, 1, &err) == GP_ERR_INVALID);
    CHECK(b.lu == NULL);
    gp_bspline_free(NULL);
}

int main(void) {
    test_cubic_weights();
    test_derivative_weights();
    test_polynomials();
    test_order();
    test_lines();
    test_errors();
    return gp_test_finish("test_bspline");
}
