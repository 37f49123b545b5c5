/* The accuracy targets of docs/SPLINE.md for the spline scheme (MODELS.md §3.4) on the double-well
 * Duffing oscillator x'' + 2 zeta x' - x + 0.25 x^3 = xi, zeta = 0.5, D = 1, box
 * [-4, 4]^2 (smooth model: a1 = -1, a3 = 0.25, eps = f0 = f1 = 0), whose stationary density
 * is exact: p ∝ exp(-(4 zeta / D)(v^2/2 - x^2/2 + x^4/16)).
 *
 * From a Gaussian start the scheme steps until stationary (L1 change of the normalised
 * density over 1.25 time units below 3e-7; the slowest symmetric mode contracts by ~3 per 1.25, so the distance
 * to the fixed point is then below 2e-7), and its density (normalised by its own mass:
 * the shape is compared) is measured against the exact one:
 *  - L1 = int |s - p| over the box (Gauss–Legendre, 4 x 4 points per cell): target 1e-4
 *    on 81 x 81 nodes, 2e-5 on 121 x 121 (PathIntegrationMethod.jl: 1.59e-4, 3.62e-5);
 *  - the largest relative error at the nodes where p exceeds 1e-6 of its peak: target 5%.
 * The steps come from the convergence study of docs/SPLINE.md: the error is the O(dt^2)
 * of Strang splitting (L1 on 121 x 121: 2.6e-4, 6.5e-5, 1.6e-5 for dt = 0.05, 0.025,
 * 0.0125), so 81 x 81 uses dt = 0.025 and 121 x 121 dt = 0.0125.
 * 81 x 81 runs from the Gaussian with zero beyond the box (the default), then with the
 * tail continuation (GP_SPLINE_OUTSIDE_TAIL) from that density, and 121 x 121 (tail) from
 * the spline of the second (the fixed point does not depend on the start; this one is
 * close to it). The 1e-6 contour reaches to 0.1 .. 0.3 of the box edges. With zero beyond
 * the box the tails miss 5%: 15.9% on 81 x 81 (overestimates 0.7 from the edge x = 4: the
 * not-a-knot spline's end intervals reproduce the steep tail badly and the error is
 * carried inwards; a box two cells wider gives 0.9%) and 6.4% on 121 x 121 (the absorbing
 * box depletes what comes from beyond). The tail continuation, which replaces the spline
 * by a least-squares log-parabola beyond the box and in its last two cells, gives 3.2%
 * and 0.07% (docs/SPLINE.md, "The box edges"); the 5% target is asserted with it on both
 * grids, and that the absorbing box misses it on 81 x 81. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "gearpi/grid.h"
#include "pi/spline/spline.h"
#include "spline_run.h"
#include "testutil.h"

static double exact_unnormalised(double x, double v) {
    return exp(-2.0 * (0.5 * v * v - 0.5 * x * x + x * x * x * x / 16.0));
}

/* Integral of the unnormalised exact density over the box: erf in v, Gauss–Legendre in x. */
static double exact_mass(void) {
    double gx[10], gw[10], sx = 0.0;
    gp_gauss_legendre(10, gx, gw, NULL);
    int cells = 400;
    double h = 8.0 / cells;
    for (int i = 0; i < cells; i++)
        for (int a = 0; a < 10; a++) {
            double x = -4.0 + (i + 0.5) * h + 0.5 * h * gx[a];
            sx += 0.5 * h * gw[a] * exp(x * x - x * x * x * x / 8.0);
        }
    return sx * sqrt(3.14159265358979323846) * erf(4.0);
}

typedef struct measured {
    double l1, rel_all, rel_inner, t, mass;
} measured;

/* Step to stationarity on cells x cells; the start is the Gaussian (1, 0.5) if from is
 * NULL, else the spline of the previous grid's stationary density *from (freed here). */
typedef struct density {
    gp_pi *pi; /* its spline and density: gp_spline_of, gp_pi_density */
} density;

static int stationary(int cells, double dt, gp_spline_outside outside, density *from,
                      measured *out, density *keep) {
    gp_model m = {0};
    m.type = GP_MODEL_SMOOTH;
    m.omega = 1.0;
    m.zeta = 0.5;
    m.a1 = -1.0;
    m.a3 = 0.25;
    gp_pi_opts o;
    gp_test_spline_opts(&o, dt, 1);
    o.spline_outside = outside == GP_SPLINE_OUTSIDE_TAIL;
    gp_spline_box box = {-4, 4, -4, 4, cells, cells};
    gp_error err;
    gp_pi *pi = gp_test_spline_engine(&m, 1.0, box, &o, 0.0, 0.0, 0.0, 1.0, 0.5);
    if (!pi)
        return 0;
    const gp_spline *s = gp_spline_of(pi);
    int n = gp_spline_n_nodes(s);
    double *prev = malloc((size_t)n * sizeof *prev);
    double *work = malloc((size_t)gp_spline_work_size(s) * sizeof *work);
    const double *X = gp_spline_nodes_x(s), *V = gp_spline_nodes_v(s), *W = gp_spline_nodes_w(s);
    if (from) {
        const gp_spline *s2 = gp_spline_of(from->pi);
        double *w2 = malloc((size_t)gp_spline_work_size(s2) * sizeof *w2);
        const double *c2 = gp_spline_coefficients(s2, gp_pi_density(from->pi), w2);
        double *q = malloc((size_t)n * sizeof *q);
        for (int i = 0; i < n; i++)
            q[i] = gp_spline_value(s2, c2, X[i], V[i]);
        CHECK(gp_pi_set_density(pi, q, &err) == GP_OK);
        free(q);
        free(w2);
        gp_pi_free(from->pi);
    }
    const double *p = gp_pi_density(pi);
    long chunk = lround(1.25 / dt), k = 0;
    double change = 1.0;
    while (change > 3e-7 && k * dt < 40.0) {
        double m0 = gp_spline_mass(s, p);
        for (int i = 0; i < n; i++)
            prev[i] = p[i] / m0;
        for (long j = 0; j < chunk; j++, k++)
            if (gp_pi_step(pi, &err) != GP_OK) {
                fprintf(stderr, "%s\n", err.message);
                return 0;
            }
        p = gp_pi_density(pi);
        double m1 = gp_spline_mass(s, p); /* the shape: an absorbing box leaks */
        change = 0.0;
        for (int i = 0; i < n; i++)
            change += W[i] * fabs(p[i] / m1 - prev[i]);
    }
    CHECK(change <= 3e-7); /* stationary within 40 time units */
    double Z = exact_mass(), mass = gp_spline_mass(s, p), peak = exact_unnormalised(2.0, 0.0) / Z;
    const double *c = gp_spline_coefficients(s, p, work);
    double gx[4], gw[4], h = 8.0 / cells, l1 = 0.0;
    gp_gauss_legendre(4, gx, gw, NULL);
    for (int i = 0; i < cells; i++)
        for (int a = 0; a < 4; a++) {
            double x = -4.0 + (i + 0.5) * h + 0.5 * h * gx[a];
            for (int j = 0; j < cells; j++)
                for (int b = 0; b < 4; b++) {
                    double v = -4.0 + (j + 0.5) * h + 0.5 * h * gx[b];
                    l1 += 0.25 * h * h * gw[a] * gw[b] *
                          fabs(gp_spline_value(s, c, x, v) / mass - exact_unnormalised(x, v) / Z);
                }
        }
    double rel_all = 0.0, rel_inner = 0.0;
    for (int i = 0; i < n; i++) {
        double e = exact_unnormalised(X[i], V[i]) / Z;
        if (e <= 1e-6 * peak)
            continue;
        double r = fabs(p[i] / mass / e - 1.0);
        rel_all = fmax(rel_all, r);
        if (fabs(X[i]) <= 3.5 && fabs(V[i]) <= 3.5)
            rel_inner = fmax(rel_inner, r);
    }
    gp_spline_stats st;
    gp_spline_engine_stats(pi, &st);
    *out = (measured){l1, rel_all, rel_inner, k * dt, mass};
    printf("%d x %d nodes, dt %g, outside %s: stationary at t = %.2f, mass %.8f, L1 %.3e, "
           "relative error (p > 1e-6 peak) %.2f%%, >= 0.5 from the edges %.2f%%, clipped %.1e, "
           "%.2f ms/step, %ld entries\n",
           cells + 1, cells + 1, dt, outside == GP_SPLINE_OUTSIDE_TAIL ? "tail" : "zero",
           k * dt, mass, l1, 100 * rel_all, 100 * rel_inner, st.clipped_sum,
           1e3 * st.step_seconds / st.steps, st.nnz);
    free(prev);
    free(work);
    if (keep)
        keep->pi = pi;
    else
        gp_pi_free(pi);
    return 1;
}

int main(void) {
    measured a, b;
    density d;
    CHECK(stationary(80, 0.025, GP_SPLINE_OUTSIDE_ZERO, NULL, &a, &d));
    CHECK(a.l1 <= 1e-4);
#if !defined(__OPTIMIZE__) || defined(__SANITIZE_ADDRESS__)
    /* unoptimised or sanitised build: the 121 x 121 stage would take minutes */
    printf("121 x 121 stage skipped in this (unoptimised or sanitised) build\n");
    gp_pi_free(d.pi);
    (void)b;
    return gp_test_finish("test_spline_duffing");
#endif
    /* 81 x 81 with the tail continuation, from the absorbing box's stationary density */
    measured t;
    density d2;
    CHECK(stationary(80, 0.025, GP_SPLINE_OUTSIDE_TAIL, &d, &t, &d2));
    CHECK(t.l1 <= 1e-4);
    CHECK(t.rel_all <= 0.05);
    CHECK(a.rel_all > 0.05); /* the absorbing box does not reach it (the reason for the tail) */
    /* 121 x 121 from the 81 x 81 stationary density (near its own fixed point: fewer steps) */
    CHECK(stationary(120, 0.0125, GP_SPLINE_OUTSIDE_TAIL, &d2, &b, NULL));
    CHECK(b.l1 <= 2e-5);
    CHECK(b.rel_all <= 0.05);
    return gp_test_finish("test_spline_duffing");
}
