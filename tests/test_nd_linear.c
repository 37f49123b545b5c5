/* The split step of the d-dimensional engine on linear models (docs/MODELS.md §8.3)
 * against exact Gaussians:
 *  - d = 2: the linear oscillator x'' + 0.1 x' + x = xi, D = 0.0036 (exact stationary
 *    variances 0.018) on C3a's box of 100 x 72 cells, steps T/12 and T/48: the engine
 *    against the exact moments of its own split (interpolation error only) and against
 *    the exact continuous variances (the splitting error, about -9.5% and -0.6% in var_v);
 *  - d = 3: the oscillator under Ornstein-Uhlenbeck load (x, v, eta), from a Gaussian
 *    start, at t = 20 against the exact Gaussian and against the split's own moments;
 *  - the L1 distance to the exact Gaussian density, and bits on 1 and 2 threads. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/nd.h"
#include "nd_exact.h"
#include "testutil.h"

static const double two_pi = 6.28318530717958647692;

/* L1 distance between p and N(mean, cov) on the grid */
static double l1_gauss(const gp_nd_grid *g, const double *p, const double *mean,
                       const double *cov) {
    double *q = gp_nd_alloc(g, NULL), s = 0.0;
    gp_nd_gaussian(g, mean, cov, q, 0, NULL);
    for (long i = 0; i < g->size; i++)
        s += fabs(p[i] - q[i]);
    gp_nd_free(q);
    return s * gp_nd_cell_volume(g);
}

/* d = 2 oscillator to t = 300 (decay e^{-0.05 t}: 3e-7) with step T/k */
static void oscillator(int k, double proto_v, double *var_x, double *var_v) {
    gp_error err;
    double C = 0.1, K = 1.0, f = 0.0, D = 0.0036;
    gp_nd_linear md;
    CHECK(gp_nd_linear_dof(&md, 1, &C, &K, &f, &D, &err) == GP_OK);
    gp_nd_grid g;
    double lo[2] = {-1.8, -1.8}, hi[2] = {3.2, 1.8};
    int n[2] = {101, 73};
    CHECK(gp_nd_grid_init(&g, 2, lo, hi, n, &err) == GP_OK);
    double h = two_pi / k;
    long steps = (long)ceil(300.0 / h);
    gp_nd_step s;
    CHECK(gp_nd_step_plan(&s, &g, &md, h, &err) == GP_OK);
    double mean[2] = {0.3, 0.0}, cov[4] = {0.01, 0.0, 0.0, 0.01};
    double *p = gp_nd_alloc(&g, &err);
    gp_nd_gaussian(&g, mean, cov, p, 0, &err);
    CHECK(gp_nd_step_run(&s, p, steps, 0, &err) == GP_OK);
    double mass, mm[2], cc[4];
    gp_nd_moments(&g, p, &mass, mm, cc, 0, &err);
    /* the split's own moments */
    double sm[2] = {0.3, 0.0}, sP[4] = {0.01, 0.0, 0.0, 0.01};
    ndx_split(&md, h, steps, sm, sP);
    /* BAOAB on a harmonic oscillator: var_x exact, var_v = var (1 - omega^2 h^2 / 4) */
    double want_v = 0.018 * (1.0 - h * h / 4.0);
    printf("oscillator T/%d (%d passes/step): var_x %.5f var_v %.5f (split exactly: %.5f %.5f; "
           "0.018 (1 - w^2 h^2/4) = %.5f; a numpy prototype: var_v %.5f), mass - 1 %.2e, "
           "|mean| %.1e\n",
           k, s.per_step, cc[0], cc[3], sP[0], sP[3], want_v, proto_v, mass - 1.0,
           fabs(mm[0]) + fabs(mm[1]));
    /* mass: the scaling passes' node sums are quadratures of the interpolant at 2.7 cells
     * per sd: 7e-8 per step at T/12 */
    CHECK_CLOSE(mass, 1.0, 1e-4);
    CHECK_CLOSE(mm[0], 0.0, 1e-5);
    CHECK_CLOSE(mm[1], 0.0, 1e-5);
    /* the engine reproduces its split to interpolation accuracy */
    CHECK(fabs(cc[0] / sP[0] - 1.0) < 2e-4);
    CHECK(fabs(cc[3] / sP[3] - 1.0) < 2e-4);
    CHECK(fabs(cc[1]) < 1e-6);
    /* BAOAB: x exact in the stationary state, v biased by the splitting */
    CHECK(fabs(cc[0] / 0.018 - 1.0) < 1e-3);
    CHECK(fabs(cc[3] / want_v - 1.0) < 2e-4);
    CHECK(fabs(sP[3] / want_v - 1.0) < 1e-6);
    *var_x = cc[0];
    *var_v = cc[3];
    gp_nd_free(p);
    gp_nd_step_free(&s);
}

/* d = 3: x'' + 0.1 x' + x = eta, d eta = -lambda eta dt + lambda sqrt(D) dW (C6's noise,
 * docs/MODELS.md §8.2, on a linear oscillator) */
static void ou_oscillator(int threads, double h, int nx, int check, double *l1, double **keep) {
    gp_error err;
    double lam = 0.5, D = two_pi * 0.0009;
    gp_nd_linear md;
    memset(&md, 0, sizeof md);
    md.d = 3;
    double A[9] = {0, 1, 0, -1, -0.1, 1, 0, 0, -lam};
    memcpy(md.A, A, sizeof A);
    md.B[8] = lam * lam * D;
    md.ou[1] = md.ou[2] = 1;
    md.order[0] = 1; /* kick v by -x */
    md.order[1] = 0; /* shift x by v */
    md.n_order = 2;
    gp_nd_grid g;
    double lo[3] = {-0.55, -0.5, -0.2}, hi[3] = {0.65, 0.5, 0.2};
    int n[3] = {nx, nx * 5 / 6, nx / 2};
    CHECK(gp_nd_grid_init(&g, 3, lo, hi, n, &err) == GP_OK);
    gp_nd_step s;
    CHECK(gp_nd_step_plan(&s, &g, &md, h, &err) == GP_OK);
    double m0[3] = {0.2, 0.0, 0.0}, P0[9] = {0.003, 0, 0, 0, 0.003, 0, 0, 0, lam * D / 2};
    double *p = gp_nd_alloc(&g, &err);
    gp_nd_gaussian(&g, m0, P0, p, threads, &err);
    double t = 20.0;
    long steps = (long)llround(t / h);
    CHECK(gp_nd_step_run(&s, p, steps, threads, &err) == GP_OK);
    double mass, mm[3], cc[9];
    gp_nd_moments(&g, p, &mass, mm, cc, threads, &err);
    double em[3], eP[9], sm[3], sP[9];
    memcpy(em, m0, sizeof em);
    memcpy(eP, P0, sizeof eP);
    memcpy(sm, m0, sizeof sm);
    memcpy(sP, P0, sizeof sP);
    ndx_rk4(3, md.A, md.b, md.B, NULL, em, eP, t, 20000);
    ndx_split(&md, h, steps, sm, sP);
    double worst_exact = 0.0, worst_split = 0.0, worst_mean = 0.0;
    for (int i = 0; i < 3; i++) {
        worst_mean = fmax(worst_mean, fabs(mm[i] - em[i]));
        for (int j = 0; j < 3; j++) {
            double scale = sqrt(eP[i * 3 + i] * eP[j * 3 + j]);
            worst_exact = fmax(worst_exact, fabs(cc[i * 3 + j] - eP[i * 3 + j]) / scale);
            worst_split = fmax(worst_split, fabs(cc[i * 3 + j] - sP[i * 3 + j]) / scale);
        }
    }
    *l1 = l1_gauss(&g, p, em, eP);
    printf("OU oscillator d=3, %d x %d x %d, h %.4f, t = 20: mass %.8f, mean error %.2e, "
           "cov error (of sd_i sd_j) %.2e vs exact, %.2e vs split; var x v eta %.5f %.5f "
           "%.6f (exact %.5f %.5f %.6f); L1 %.3e\n",
           n[0], n[1], n[2], h, mass, worst_mean, worst_exact, worst_split, cc[0], cc[4], cc[8],
           eP[0], eP[4], eP[8], *l1);
    double smean = 0.0;
    for (int i = 0; i < 3; i++)
        smean = fmax(smean, fabs(mm[i] - sm[i]));
    printf("   mean error vs split %.2e\n", smean);
    CHECK_CLOSE(mass, 1.0, 1e-4);
    if (check) {
        CHECK(smean < 1e-4);
        CHECK(worst_mean < 2e-3);
        CHECK(worst_split < 2e-4);
        CHECK(worst_exact < 1e-2);
    }
    if (keep)
        *keep = p;
    else
        gp_nd_free(p);
    gp_nd_step_free(&s);
}

int main(void) {
    double vx12, vv12, vx48, vv48;
    oscillator(12, 0.01629, &vx12, &vv12);
    oscillator(48, 0.01789, &vx48, &vv48);
    /* the velocity bias falls as h^2: 16 x from T/12 to T/48 (within 20%) */
    double r = (0.018 - vv12) / (0.018 - vv48);
    printf("velocity bias ratio T/12 : T/48 = %.2f (h^2: 16)\n", r);
    CHECK(r > 12.0 && r < 20.0);

    /* a row with a drift left out of the order is refused, not dropped */
    {
        double C = 0.1, K = 1.0, f = 0.0, D = 0.0036;
        gp_nd_linear md;
        gp_nd_linear_dof(&md, 1, &C, &K, &f, &D, NULL);
        md.n_order = 1; /* the kick only */
        gp_nd_grid g;
        double lo[2] = {-1, -1}, hi[2] = {1, 1};
        int n[2] = {16, 16};
        gp_nd_grid_init(&g, 2, lo, hi, n, NULL);
        gp_nd_step s;
        gp_error err;
        CHECK(gp_nd_step_plan(&s, &g, &md, 0.1, &err) == GP_ERR_INVALID);
        md.n_order = 2;
        md.B[0] = 0.1; /* noise on x, outside the OU block */
        CHECK(gp_nd_step_plan(&s, &g, &md, 0.1, &err) == GP_ERR_INVALID);
    }
    double l1a, l1b, l1c, *p1, *p2;
    ou_oscillator(1, 0.25, 36, 0, &l1a, NULL);
    ou_oscillator(1, 0.125, 48, 1, &l1b, &p1);
    ou_oscillator(2, 0.125, 48, 1, &l1c, &p2);
    CHECK(l1b < 0.5 * l1a);
    CHECK(l1b == l1c);
    CHECK(memcmp(p1, p2, sizeof(double) * 48 * 40 * 24) == 0);
    gp_nd_free(p1);
    gp_nd_free(p2);
    return gp_test_finish("test_nd_linear");
}
