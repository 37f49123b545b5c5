/* The d-dimensional Monte Carlo with mesh forces (gearpi/mc_nd.h, integral set): C5 and C6
 * (docs/MODELS.md §8.1, §8.2) from case texts.
 *  - the kicks from the per-step table of the stiffness and load integrals (unguarded)
 *    against the kick callbacks of every sample (no integral): the same BAOAB step, so the
 *    moments agree to the rounding of the integrals (C5's closed forms; C6's Gauss-Legendre
 *    rule, the same on both sides): 1e-11 of sd_i sd_j;
 *  - the steps cut at the kinks: the bits do not depend on the thread count, and the cuts
 *    change the moments at the coarse step (the unguarded step is a different scheme);
 *  - the weak order of the cut steps: at h = T/8, T/16 against T/64 for C6 at 2T with
 *    common random numbers (the same starts; the paths' normals differ with h), the error
 *    of var x falls by more than 2^1.3 when h halves (order 2 gives 4; measured 17.7% and
 *    4.9%: order 1.85). The differences carry the noise of the paths after the common
 *    start, about 1.5% of the variance at 4e4 samples (docs/TRAINS.md §2), so the bound
 *    leaves room for it and still fails for an order-1 scheme.
 * About 2.6 s of CPU. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/case.h"
#include "gearpi/case_file.h"
#include "gearpi/mc_nd.h"
#include "testutil.h"

static const char *c6_text =
    "[model]\ntype = piecewise\nalpha = 0.1\nf0 = 0.4\nf1 = 0.1\nomega = 0.85\nkappa1 = 1.2\n"
    "kappa2 = 0.8\nduty = 0.5\n[noise]\nS0 = 0.0009\ntype = ou\nlambda = 0.5\n[initial]\n"
    "mean = 1.1, 0, 0\nvar = 0.04, 0.04, 0.0014137167\n[grid]\nx = -1.8, 3.2, 40\n"
    "v = -1.8, 1.8, 36\neta = -0.27, 0.27, 12\n[time]\ndt = T/16\nend = 2T\noutput = 2T\n"
    "[mc]\nsamples = 4000\ndt = T/16\nseed = 5\n";

static const char *c5_text =
    "[model]\ntype = two-stage\nzeta1 = 0.05\nzeta2 = 0.05\nnu = 0.8\nmu1 = 0.3\nmu2 = 0.4\n"
    "f1 = 0.2\nf2 = 0.2\nomega1 = 1.6\nomega2 = 0.8\nkappa1_hi = 1.2\nkappa1_lo = 0.8\n"
    "duty1 = 0.5\nkappa2_hi = 1.2\nkappa2_lo = 0.8\nduty2 = 0.5\n[noise]\n"
    "D = 0.004, 0, 0, 0.002\n[initial]\nmean = 1.3, 1.5, 0, 0\nvar = 0.01, 0.01, 0.01, 0.01\n"
    "[grid]\nx1 = -1.0, 2.8, 19\nx2 = -1.2, 3.5, 23\nv1 = -0.9, 1.2, 10\nv2 = -1.5, 1.5, 15\n"
    "[time]\ndt = T/16\nend = 2T\noutput = 2T\n[mc]\nsamples = 4000\ndt = T/16\nseed = 5\n";

static void setup(const char *text, gp_case *c, gp_mc_nd_problem *pb) {
    gp_error err;
    gp_status st = gp_case_parse(text, "case.ini", 0, NULL, c, &err);
    if (st != GP_OK)
        fprintf(stderr, "%s\n", err.message);
    CHECK(st == GP_OK);
    CHECK(gp_case_nd_mc_setup(c, pb, &err) == GP_OK);
    CHECK(pb->n_meshes > 0 && pb->integral);
}

static void run(const gp_mc_nd_problem *pb, gp_nd_result *r) {
    gp_error err;
    gp_status st = gp_mc_nd_run(pb, NULL, r, &err);
    if (st != GP_OK)
        fprintf(stderr, "%s\n", err.message);
    CHECK(st == GP_OK);
}

/* max over i <= j of |cov_a - cov_b| / (sd_i sd_j) and |mean_a - mean_b| / sd_i. */
static double moment_gap(const gp_nd_frame *a, const gp_nd_frame *b, int d) {
    double gap = 0.0;
    for (int i = 0; i < d; i++) {
        double si = sqrt(b->cov[i * d + i]);
        gap = fmax(gap, fabs(a->mean[i] - b->mean[i]) / si);
        for (int j = i; j < d; j++)
            gap = fmax(gap, fabs(a->cov[i * d + j] - b->cov[i * d + j]) /
                                (si * sqrt(b->cov[j * d + j])));
    }
    return gap;
}

static void test_table_against_callbacks(const char *name, const char *text) {
    gp_case c;
    gp_mc_nd_problem pb;
    setup(text, &c, &pb);
    gp_mc_nd_problem old = pb;
    old.integral = NULL; /* the kick callbacks of every sample */
    pb.unguarded = 1;
    gp_nd_result a, b;
    run(&pb, &a);
    run(&old, &b);
    double gap = moment_gap(&a.frames[0], &b.frames[0], a.d);
    printf("%s: tabulated kicks against the callbacks: %.3g of sd_i sd_j\n", name, gap);
    CHECK(gap < 1e-11);
    gp_nd_result_free(&a);
    gp_nd_result_free(&b);
    gp_case_free(&c);
}

static void test_threads_and_cuts(const char *name, const char *text) {
    gp_case c;
    gp_mc_nd_problem pb;
    setup(text, &c, &pb);
    gp_nd_result a, b, u;
    pb.threads = 1;
    run(&pb, &a);
    pb.threads = 2;
    run(&pb, &b);
    CHECK(memcmp(a.frames[0].cov, b.frames[0].cov, (size_t)(a.d * a.d) * sizeof(double)) == 0);
    CHECK(memcmp(a.frames[0].marginal2, b.frames[0].marginal2,
                 (size_t)a.m2_size * sizeof(double)) == 0);
    pb.unguarded = 1;
    run(&pb, &u);
    double gap = moment_gap(&a.frames[0], &u.frames[0], a.d);
    printf("%s: cut steps against plain steps at T/16: %.3g of sd_i sd_j\n", name, gap);
    CHECK(gap > 1e-4); /* the cuts are taken (the plain step is another scheme) */
    gp_nd_result_free(&a);
    gp_nd_result_free(&b);
    gp_nd_result_free(&u);
    gp_case_free(&c);
}

static void test_weak_order(void) {
    gp_case c;
    gp_mc_nd_problem pb;
    setup(c6_text, &c, &pb);
    const double T = c.time.output[0] / 2.0;
    const int steps[3] = {8, 16, 64};
    double var[3];
    pb.samples = 40000;
    for (int k = 0; k < 3; k++) {
        gp_nd_result r;
        pb.dt = T / steps[k];
        run(&pb, &r);
        var[k] = r.frames[0].cov[0];
        gp_nd_result_free(&r);
    }
    double e8 = fabs(var[0] - var[2]) / var[2], e16 = fabs(var[1] - var[2]) / var[2];
    printf("C6 2T var x: T/8 %.6f, T/16 %.6f, T/64 %.6f: errors %.4f %.4f, order %.2f\n",
           var[0], var[1], var[2], e8, e16, log2(e8 / e16));
    CHECK(e8 > 2.46 * e16);
    gp_case_free(&c);
}

int main(void) {
    test_table_against_callbacks("C6", c6_text);
    test_table_against_callbacks("C5", c5_text);
    test_threads_and_cuts("C6", c6_text);
    test_threads_and_cuts("C5", c5_text);
    test_weak_order();
    return gp_test_finish("test_nd_mc_mesh");
}
