/* C7 (docs/MODELS.md §8.3) in 4-D on the d-dimensional engine: x'' + C x' + K x = f + xi
 * from a Gaussian start, state (x1, x2, v1, v2), against
 *  - the exact mean and covariance (fine RK4 of m' = A m + b, P' = A P + P A^T + B) at
 *    t = 10 and 50, and the stationary ones (the Lyapunov equation) at t = 400;
 *  - the exact moments of the split itself (interpolation error alone);
 *  - the L1 distance of the 4-D density and of each 2-D marginal to the exact Gaussian.
 * The targets: means within 1e-3 of exact, every covariance entry within 2%
 * (entries smaller than a tenth of sd_i sd_j: within 2% of a tenth of sd_i sd_j). The
 * test runs a coarse grid (docs/NDIM.md gives the convergence study that sets its
 * tolerances); GP_ND_C7_N (nodes per axis) and GP_ND_C7_H (step) replace it for that
 * study, GP_ND_C7_TIMES = 1, 2, 3 giving the outputs (t = 10, 50, 400) to reach, or
 * GP_ND_C7_STATIONARY = 1 the stationary run alone. */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/nd.h"
#include "nd_exact.h"
#include "testutil.h"

static const double pi = 3.14159265358979323846;
static const char *names[4] = {"x1", "x2", "v1", "v2"};

/* L1 of the 2-D marginal (a, b) against the exact Gaussian marginal */
static double l1_marginal2(const gp_nd_grid *g, const double *p, int a, int b, const double *m,
                           const double *P) {
    int na = g->n[a], nb = g->n[b];
    double *mg = malloc(sizeof(double) * (size_t)(na * nb)), s = 0.0;
    gp_nd_marginal2(g, p, a, b, mg, 0, NULL);
    double saa = P[a * 4 + a], sbb = P[b * 4 + b], sab = P[a * 4 + b], det = saa * sbb - sab * sab;
    for (int j = 0; j < nb; j++)
        for (int i = 0; i < na; i++) {
            double x = gp_nd_coord(g, a, i) - m[a], y = gp_nd_coord(g, b, j) - m[b];
            double q = (sbb * x * x - 2 * sab * x * y + saa * y * y) / det;
            s += fabs(mg[i + na * j] - exp(-0.5 * q) / (2 * pi * sqrt(det)));
        }
    free(mg);
    return s * g->h[a] * g->h[b];
}

static double l1_density(const gp_nd_grid *g, const double *p, const double *m, const double *P) {
    double *q = gp_nd_alloc(g, NULL), s = 0.0;
    gp_nd_gaussian(g, m, P, q, 0, NULL);
    for (long i = 0; i < g->size; i++)
        s += fabs(p[i] - q[i]);
    gp_nd_free(q);
    return s * gp_nd_cell_volume(g);
}

/* worst covariance error by the target's rule, as a fraction (pass: <= 0.02) */
static double cov_score(const double *c, const double *P) {
    double worst = 0.0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double scale = fmax(fabs(P[i * 4 + j]), 0.1 * sqrt(P[i * 4 + i] * P[j * 4 + j]));
            worst = fmax(worst, fabs(c[i * 4 + j] - P[i * 4 + j]) / scale);
        }
    return worst;
}

/* Run C7 on n^4 nodes with step h from the Gaussian start to each time of ts[] (the
 * last may be the stationary t = 400) and check the targets. */
typedef struct c7_start {
    double lo[4], hi[4], m0[4], P0[16];
} c7_start;

/* the transient: a start away from equilibrium, the box holds 6 sd around the means'
 * whole path */
static const c7_start c7_transient = {
    {-0.8, -1.05, -1.1, -1.05}, {1.4, 1.65, 1.1, 1.05}, {0.5, 0.0, 0.0, 0.1},
    {0.02, 0.005, 0, 0, 0.005, 0.03, 0, 0, 0, 0, 0.017, 0, 0, 0, 0, 0.016}};
/* the stationary density: a start near equilibrium, the box 6 sd around the stationary
 * mean (K^-1 f, 0) = (0.2873, 0.2909, 0, 0) */
static const c7_start c7_stationary = {
    {-0.55, -0.74, -0.79, -0.77}, {1.13, 1.32, 0.79, 0.77}, {0.35, 0.25, 0.0, 0.05},
    {0.015, 0.003, 0, 0, 0.003, 0.025, 0, 0, 0, 0, 0.014, 0, 0, 0, 0, 0.013}};

static void run_c7(const c7_start *c7, int n, double h, const double *ts, int nt,
                   double tol_marg, double tol_mass) {
    gp_error err;
    double C[4] = {0.1, 0.02, 0.02, 0.08}, K[4] = {1.0, -0.3, -0.3, 0.64}, f[2] = {0.2, 0.1};
    double D[4] = {0.004, 0.001, 0.001, 0.002};
    gp_nd_linear md;
    CHECK(gp_nd_linear_dof(&md, 2, C, K, f, D, &err) == GP_OK);
    int nn[4] = {n, n, n, n};
    gp_nd_grid g;
    CHECK(gp_nd_grid_init(&g, 4, c7->lo, c7->hi, nn, &err) == GP_OK);
    gp_nd_step s;
    CHECK(gp_nd_step_plan(&s, &g, &md, h, &err) == GP_OK);
    const double *m0 = c7->m0, *P0 = c7->P0;
    double *p = gp_nd_alloc(&g, &err);
    CHECK(p != NULL);
    gp_nd_gaussian(&g, m0, P0, p, 0, &err);
    printf("C7 4-D: %d^4 nodes (%.2e), h %.4f, %d passes per step, %.1f MiB density\n", n,
           (double)g.size, h, s.per_step, 8.0 * g.size / 1048576.0);
    double t = 0.0;
    double sm[4], sP[16];
    memcpy(sm, m0, sizeof sm);
    memcpy(sP, P0, sizeof sP);
    for (int k = 0; k < nt; k++) {
        long steps = (long)llround((ts[k] - t) / h);
        double w0 = omp_get_wtime();
        CHECK(gp_nd_step_run(&s, p, steps, 0, &err) == GP_OK);
        double wall = omp_get_wtime() - w0;
        ndx_split(&md, h, steps, sm, sP);
        t += steps * h; /* ts[k] to within h/2: the exact answer is taken at t */
        double em[4], eP[16];
        if (t < 399.0) {
            memcpy(em, m0, sizeof em);
            memcpy(eP, P0, sizeof eP);
            ndx_rk4(4, md.A, md.b, md.B, NULL, em, eP, t, (long)(t * 400));
        } else {
            ndx_stationary(4, md.A, md.b, md.B, em, eP);
        }
        double mass, mm[4], cc[16];
        gp_nd_moments(&g, p, &mass, mm, cc, 0, &err);
        double mean_err = 0.0, mean_split = 0.0;
        for (int i = 0; i < 4; i++) {
            mean_err = fmax(mean_err, fabs(mm[i] - em[i]));
            mean_split = fmax(mean_split, fabs(mm[i] - sm[i]));
        }
        double ce = cov_score(cc, eP), cs = cov_score(cc, sP), split_vs_exact = cov_score(sP, eP);
        printf("t = %5.0f (%ld steps, %.2f s): mass - 1 %.2e; mean error %.2e (vs split %.2e); "
               "cov error %.2f%% (vs split %.3f%%; the split itself %.2f%%)\n",
               t, steps, wall, mass - 1.0, mean_err, mean_split, 100 * ce, 100 * cs,
               100 * split_vs_exact);
        printf("  var:");
        for (int i = 0; i < 4; i++)
            printf(" %s %.6f (exact %.6f)", names[i], cc[i * 5], eP[i * 5]);
        printf("\n  L1 4-D %.3e (to the split's own Gaussian %.3e); 2-D marginals:",
               l1_density(&g, p, em, eP), l1_density(&g, p, sm, sP));
        double worst2 = 0.0;
        for (int a = 0; a < 4; a++)
            for (int b = a + 1; b < 4; b++) {
                double l = l1_marginal2(&g, p, a, b, em, eP);
                worst2 = fmax(worst2, l);
                printf(" %s-%s %.2e (%.2e)", names[a], names[b], l,
                       l1_marginal2(&g, p, a, b, sm, sP));
            }
        printf("\n");
        CHECK_CLOSE(mass, 1.0, tol_mass);
        /* the engine against its own split: the interpolation error */
        CHECK(mean_split < 2e-4);
        CHECK(cs < 0.01);
        /* against the exact answer: the targets */
        CHECK(mean_err < 1e-3);
        CHECK(ce < 0.02);
        CHECK(worst2 < tol_marg);
    }
    gp_nd_free(p);
    gp_nd_step_free(&s);
}

int main(void) {
    int n = getenv("GP_ND_C7_N") ? atoi(getenv("GP_ND_C7_N")) : 0;
    double h = getenv("GP_ND_C7_H") ? atof(getenv("GP_ND_C7_H")) : 0.0;
    if (n > 0 && h > 0.0) { /* the convergence study of docs/NDIM.md */
        double ts[3] = {10.0, 50.0, 400.0};
        int nt = getenv("GP_ND_C7_TIMES") ? atoi(getenv("GP_ND_C7_TIMES")) : 2;
        nt = nt < 1 ? 1 : (nt > 3 ? 3 : nt);
        int stat = getenv("GP_ND_C7_STATIONARY") && atoi(getenv("GP_ND_C7_STATIONARY"));
        if (stat) {
            double t400 = 400.0;
            run_c7(&c7_stationary, n, h, &t400, 1, 1.0, 1.0);
        } else {
            run_c7(&c7_transient, n, h, ts, nt, 1.0, 1.0);
        }
        return gp_test_finish("test_nd_c7");
    }
    /* the transient: the step rule h <= 0.09 (means within 1e-3, docs/NDIM.md) */
    double tr[2] = {10.0, 50.0};
    run_c7(&c7_transient, 24, 0.08, tr, 2, 0.02, 1e-4);
    /* the stationary density: the mean is exact at any step, the covariance of the split
     * within 2% for h <= 0.15 (1.1% at h = 0.12) */
    double st[1] = {400.0};
    /* mass: +3.7e-8 per step at 1.2 nodes per sd (the spline's ringing reaches the box's
     * edges, docs/NDIM.md), 1.2e-4 over the 3333 steps */
    run_c7(&c7_stationary, 20, 0.12, st, 1, 0.02, 3e-4);
    return gp_test_finish("test_nd_c7");
}
