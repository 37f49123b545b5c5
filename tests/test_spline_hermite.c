/* Tests of the Gauss–Hermite rule for the standard normal law (src/pi/spline/spline_hermite.c):
 * the closed forms for 1, 2 and 3 nodes, exactness for the moments E Z^(2m) = (2m-1)!!
 * up to degree 2n - 1 (and, at degree 2n, the known defect n! = E He_n(Z)^2), symmetry and positivity, and argument errors. */
#include <math.h>
#include <string.h>

#include "pi/spline/spline_hermite.h"
#include "testutil.h"

static void test_small(void) {
    double z[3], g[3];
    CHECK(gp_hermite_rule(1, z, g, NULL) == GP_OK);
    CHECK_CLOSE(z[0], 0.0, 0.0);
    CHECK_CLOSE(g[0], 1.0, 1e-15);
    CHECK(gp_hermite_rule(2, z, g, NULL) == GP_OK);
    CHECK_CLOSE(z[0], -1.0, 1e-15);
    CHECK_CLOSE(z[1], 1.0, 1e-15);
    CHECK_CLOSE(g[0], 0.5, 1e-15);
    CHECK(gp_hermite_rule(3, z, g, NULL) == GP_OK);
    CHECK_CLOSE(z[0], -sqrt(3.0), 4e-15);
    CHECK_CLOSE(z[1], 0.0, 1e-15);
    CHECK_CLOSE(g[1], 2.0 / 3.0, 1e-15);
    CHECK_CLOSE(g[2], 1.0 / 6.0, 1e-15);
}

static void test_moments(void) {
    double z[GP_HERMITE_MAX], g[GP_HERMITE_MAX];
    for (int n = 1; n <= 40; n++) {
        CHECK(gp_hermite_rule(n, z, g, NULL) == GP_OK);
        for (int j = 0; j < n; j++) {
            CHECK(g[j] > 0.0);
            CHECK(z[j] == -z[n - 1 - j]);
            if (j > 0)
                CHECK(z[j] > z[j - 1]);
        }
        /* E Z^(2m) = (2m - 1)!!, relative accuracy; exact for 2m <= 2n - 1 */
        double dfact = 1.0;
        for (int m = 1; 2 * m <= 2 * n; m++) {
            dfact *= 2 * m - 1;
            double s = 0.0;
            for (int j = 0; j < n; j++)
                s += g[j] * pow(z[j], 2 * m);
            if (2 * m <= 2 * n - 1 && m <= 12)
                CHECK_CLOSE(s / dfact, 1.0, 1e-12);
            if (2 * m == 2 * n && n <= 12) { /* degree 2n: the rule misses exactly n! */
                double nfact = tgamma(n + 1.0);
                CHECK_CLOSE(s / dfact, 1.0 - nfact / dfact, 1e-12);
            }
        }
        double odd = 0.0;
        for (int j = 0; j < n; j++)
            odd += g[j] * pow(z[j], 3);
        CHECK_CLOSE(odd, 0.0, 1e-13);
    }
}

static void test_errors(void) {
    double z[2], g[2];
    gp_error err;
    CHECK(gp_hermite_rule(0, z, g, &err) == GP_ERR_INVALID);
    CHECK(gp_hermite_rule(GP_HERMITE_MAX + 1, z, g, &err) == GP_ERR_INVALID);
    CHECK(strstr(err.message, "nodes") != NULL);
}

int main(void) {
    test_small();
    test_moments();
    test_errors();
    return gp_test_finish("test_spline_hermite");
}
