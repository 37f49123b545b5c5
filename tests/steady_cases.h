/* What the steady-state tests (test_steady, test_steady_tail) share: C3a's PI problem
 * (MODELS.md §2.2, Omega = 0.85, S0 = 0.0009, the box of examples/c3a.ini) on a chosen grid,
 * and the reference they compare with, long stepping until the period residual is small. */
#ifndef GEARPI_TESTS_STEADY_CASES_H
#define GEARPI_TESTS_STEADY_CASES_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/pi.h"
#include "reference_cases.h"

/* C3a's PI problem (reference_cases.h: Omega = 0.85, S0 = 0.0009) on cx x cv cells. */
static inline gp_pi_problem c3a_problem(int cx, int cv) {
    return gp_test_c3_problem(0.85, 0.0009, cx, cv);
}

/* Step pi period by period (M steps) until ||P p - lambda p||_1 / ||p||_1 <= tol (lambda
 * the period's mass ratio) or max_periods have passed; returns the last residual (NaN if a
 * step failed), *periods the periods stepped and *ratio the last mass ratio. */
static inline double step_until(gp_pi *pi, double tol, int max_periods, int M, int *periods,
                                double *ratio) {
    int n = gp_pi_n_points(pi);
    const double *w = gp_pi_points_w(pi);
    double *prev = malloc((size_t)n * sizeof *prev), res = INFINITY;
    gp_error err;
    int k;
    for (k = 0; k < max_periods && res > tol; k++) {
        memcpy(prev, gp_pi_density(pi), (size_t)n * sizeof *prev);
        for (int s = 0; s < M; s++)
            if (gp_pi_step(pi, &err) != GP_OK) {
                fprintf(stderr, "%s\n", err.message);
                free(prev);
                return NAN;
            }
        const double *p = gp_pi_density(pi);
        double m0 = 0.0, m1 = 0.0, d = 0.0, l = 0.0;
        for (int i = 0; i < n; i++)
            m0 += w[i] * prev[i], m1 += w[i] * p[i];
        for (int i = 0; i < n; i++)
            d += w[i] * fabs(p[i] - m1 / m0 * prev[i]), l += w[i] * fabs(prev[i]);
        res = d / l;
        *ratio = m1 / m0;
    }
    free(prev);
    *periods = k;
    return res;
}

#endif
