/* Tests of the 0-1 test for chaos (gp_zero_one_test, lyapunov.h): K near 1 for the
 * logistic map at r = 4 and for the stroboscopic series of C4 (rattle, s = 0.9, the
 * largest Lyapunov exponent positive), near 0 for a quasi-periodic series, a period-3
 * series, C3a sampled at an irrational fraction of its period, and the eventually periodic
 * C4 at s = 0.5; exactly 0 for a constant series; the same K for the same seed; bad input. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/lyapunov.h"
#include "gearpi/model.h"
#include "reference_cases.h"
#include "testutil.h"

#define N 2000

static const double pi = 3.14159265358979323846;

static double K_of(const double *x, long n) {
    double K = NAN;
    gp_error err;
    CHECK(gp_zero_one_test(x, n, 100, 7, &K, &err) == GP_OK);
    return K;
}

static void test_synthetic(void) {
    static double x[N];
    x[0] = 0.3;
    for (int j = 1; j < N; j++)
        x[j] = 4.0 * x[j - 1] * (1.0 - x[j - 1]);
    const double k_logistic = K_of(x, N);
    const double g = 0.5 * (sqrt(5.0) - 1.0);
    for (int j = 0; j < N; j++)
        x[j] = sin(2.0 * pi * g * j) + 0.5 * cos(2.0 * pi * sqrt(2.0) * j);
    const double k_quasi = K_of(x, N);
    for (int j = 0; j < N; j++)
        x[j] = (j % 3 == 0) ? 0.2 : (j % 3 == 1) ? 0.7 : -0.4;
    const double k_p3 = K_of(x, N);
    for (int j = 0; j < N; j++)
        x[j] = 1.25;
    const double k_const = K_of(x, N);
    printf("logistic r = 4: K = %.4f; quasi-periodic: %.4f; period 3: %.4f; constant: %.4f\n",
           k_logistic, k_quasi, k_p3, k_const);
    CHECK(k_logistic > 0.9);
    CHECK(fabs(k_quasi) < 0.1);
    CHECK(fabs(k_p3) < 0.1);
    CHECK(k_const == 0.0);
    double K1, K2, K3;
    gp_error err;
    x[0] = 0.3;
    for (int j = 1; j < N; j++)
        x[j] = 4.0 * x[j - 1] * (1.0 - x[j - 1]);
    CHECK(gp_zero_one_test(x, N, 51, 3, &K1, &err) == GP_OK);
    CHECK(gp_zero_one_test(x, N, 51, 3, &K2, &err) == GP_OK);
    CHECK(gp_zero_one_test(x, N, 51, 4, &K3, &err) == GP_OK);
    CHECK(K1 == K2);
    CHECK(K3 > 0.9);
    CHECK(gp_zero_one_test(x, 99, 10, 1, &K1, &err) == GP_ERR_INVALID);
    x[5] = NAN;
    CHECK(gp_zero_one_test(x, N, 10, 1, &K1, &err) == GP_ERR_INVALID);
}

/* States of the model at t_j = (transient + j) dt, j < n (x only). */
static void sample(const gp_model *m, double x0, double v0, double transient, double dt,
                   double *x, long n) {
    gp_state s = {x0, v0, GP_FREE};
    gp_error err;
    CHECK(gp_model_flow(m, NULL, 0.0, transient, &s, NULL, &err) == GP_OK);
    double t = transient;
    for (long j = 0; j < n; j++) {
        CHECK(gp_model_flow(m, NULL, t, transient + (double)(j + 1) * dt, &s, NULL, &err) ==
              GP_OK);
        t = transient + (double)(j + 1) * dt;
        x[j] = s.x;
    }
}

static void test_models(void) {
    static double x[N];
    gp_model c4 = gp_test_rattle_model(0.05, 0.1, 0.3, 0.9);
    const double T4 = gp_model_period(&c4);
    sample(&c4, 0.0, 0.5, 200 * T4, T4, x, N);
    const double k_c4 = K_of(x, N);
    gp_model c4s = gp_test_rattle_model(0.05, 0.1, 0.3, 0.5);
    sample(&c4s, 0.0, 0.5, 200 * T4, T4, x, N);
    const double k_c4s = K_of(x, N);
    gp_model c3a = gp_test_c3_model(0.85);
    const double T3 = gp_model_period(&c3a);
    sample(&c3a, 1.1, 0.0, 200 * T3, T3, x, N);
    const double k_c3a = K_of(x, N);
    sample(&c3a, 1.1, 0.0, 200 * T3, (sqrt(5.0) - 1.0) / 2.0 * T3, x, N);
    const double k_c3a_q = K_of(x, N);
    printf("C4 s = 0.9 stroboscopic: K = %.4f; C4 s = 0.5 (sticking, eventually periodic): "
           "%.4f; C3a stroboscopic: %.4f; C3a every 0.618 T: %.4f\n",
           k_c4, k_c4s, k_c3a, k_c3a_q);
    CHECK(k_c4 > 0.9);
    CHECK(fabs(k_c4s) < 0.1);
    CHECK(fabs(k_c3a) < 0.1);
    CHECK(fabs(k_c3a_q) < 0.1);
}

int main(void) {
    test_synthetic();
    test_models();
    return gp_test_finish("test_zero_one");
}
