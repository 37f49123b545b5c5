/* The periodic steady state of the d-dimensional engine (gearpi/nd_steady.h):
 *  - the linear oscillator x'' + 0.2 x' + x = xi (D = 0.144) on the engine (d = 2, 64 x 64
 *    nodes over +-7 sd, h = T/32, T = 2 pi) from an off-centre start: the acceleration
 *    reaches the residual 1e-10, in fewer periods than stepping needs (|lambda_2| = e^{-0.1
 *    T} per period); its moments equal those of 150 periods of stepping (the same discrete
 *    fixed point) to 1e-8 and the exact stationary Gaussian (sigma_x = sigma_v = 0.6, mean
 *    0) within the split's O(h^2) bias ((w h)^2 / 4 = 1% in var v) plus the grid's;
 *  - C6 (docs/MODELS.md §8.2) on examples/c6.ini's grid (81 x 73 x 21 nodes, h = T/48)
 *    from its case text: the steady density at phase 0 against 70 periods of stepping
 *    (the stepping residual falls by about 0.7 a period: 1e-11 of the start left), moments
 *    to 1e-6 of the sds and the reliability per mesh of a one-period run from each to 1e-6.
 *    (On 41 x 41 x 13 nodes at T/32 the period map keeps 1.0009 of the mass and neither the
 *    acceleration nor 2000 periods of stepping settle below 3e-4: a grid too coarse for
 *    the engine, not a steady state to find);
 *  - stepping only (depth 0) reaches the same density; a period off the step is refused.
 * About 10 s of CPU, one thread (label slow; 93 s wall on a loaded 2-core machine). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/case.h"
#include "gearpi/case_file.h"
#include "gearpi/nd_steady.h"
#include "testutil.h"

#define PI_ 3.141592653589793238462643383279
#define STEPPED_PERIODS 70

static void moments(const gp_nd_grid *g, const double *p, double *mass, double *mean, double *cov) {
    gp_error err;
    CHECK(gp_nd_moments(g, p, mass, mean, cov, 0, &err) == GP_OK);
}

static void test_oscillator(void) {
    const double c = 0.2, k = 1.0, D = 0.144, s = 0.6, T = 2 * PI_, h = T / 32;
    gp_nd_problem pb;
    memset(&pb, 0, sizeof pb);
    gp_error err;
    CHECK(gp_nd_linear_dof(&pb.model, 1, &c, &k, (double[]){0.0}, &D, &err) == GP_OK);
    double lo[2] = {-7 * s, -7 * s}, hi[2] = {7 * s, 7 * s};
    int n[2] = {64, 64};
    CHECK(gp_nd_grid_init(&pb.grid, 2, lo, hi, n, &err) == GP_OK);
    pb.mean0[0] = 0.8;
    pb.mean0[1] = -0.3;
    pb.cov0[0] = 0.1;
    pb.cov0[3] = 0.2;
    pb.h = h;
    pb.threads = 1;
    gp_steady_opts o;
    gp_steady_opts_default(&o);
    double *p = NULL;
    gp_nd_steady_info si;
    CHECK(gp_nd_steady_start(&pb, T, &o, 0, &p, &si, &err) == GP_OK);
    printf("oscillator: %ld periods, residual %.3g (start %.3g), depth %d, lambda %.12f, %s\n",
           si.applications, si.residual, si.start_residual, si.depth, si.mass_ratio, si.message);
    CHECK(si.converged && si.accelerated && si.residual <= 1e-10);
    /* stepping would need log(tol / start) / log|lambda_2| periods, lambda_2 = e^{-c T / 2} */
    double need = log(1e-10 / si.start_residual) / (-0.5 * c * T);
    CHECK(si.applications < need);
    double *q = gp_nd_alloc(&pb.grid, &err);
    CHECK(gp_nd_gaussian(&pb.grid, pb.mean0, pb.cov0, q, 0, &err) == GP_OK);
    gp_nd_stepper *st;
    CHECK(gp_nd_stepper_make(&pb, 32, &st, &err) == GP_OK);
    CHECK(gp_nd_stepper_run(st, q, 0, 150 * 32, &err) == GP_OK);
    gp_nd_stepper_free(st);
    double ma, mb, ea[2], eb[2], ca[4], cb[4];
    moments(&pb.grid, p, &ma, ea, ca);
    moments(&pb.grid, q, &mb, eb, cb);
    printf("  steady var x %.12g var v %.12g cov %.3g; stepped %.12g %.12g; exact %.6g\n", ca[0],
           ca[3], ca[1], cb[0], cb[3], s * s);
    for (int i = 0; i < 4; i++)
        CHECK_CLOSE(ca[i], cb[i], 1e-8 * s * s);
    for (int i = 0; i < 2; i++)
        CHECK_CLOSE(ea[i], eb[i], 1e-8 * s);
    double bias = (h * h) / 4.0; /* (w h)^2 / 4, w = 1 */
    CHECK_CLOSE(ca[0] / (s * s), 1.0, 1.5 * bias);
    CHECK_CLOSE(ca[3] / (s * s), 1.0, 1.5 * bias);
    CHECK_CLOSE(ea[0], 0.0, 1e-6);
    /* stepping only */
    memcpy(q, p, 0);
    CHECK(gp_nd_gaussian(&pb.grid, pb.mean0, pb.cov0, q, 0, &err) == GP_OK);
    gp_nd_steady_info s0;
    CHECK(gp_nd_steady(&pb, T, &o, 0, q, &s0, &err) == GP_OK);
    CHECK(s0.converged && !s0.accelerated && !s0.fell_back && s0.stepped_periods > si.applications);
    moments(&pb.grid, q, &mb, eb, cb);
    CHECK_CLOSE(cb[3], ca[3], 1e-8 * s * s);
    CHECK(gp_nd_steady(&pb, T * 1.01, &o, 4, q, &s0, &err) == GP_ERR_INVALID);
    gp_nd_free(p);
    gp_nd_free(q);
}

static void test_c6(void) {
    const char *text =
        "[model]\ntype = piecewise\nalpha = 0.1\nf0 = 0.4\nf1 = 0.1\nomega = 0.85\n"
        "kappa1 = 1.2\nkappa2 = 0.8\nduty = 0.5\n[noise]\nS0 = 0.0009\ntype = ou\n"
        "lambda = 0.5\n[initial]\nmean = 1.1, 0, 0\nvar = 0.04, 0.04, 0.0014137167\n[grid]\n"
        "x = -1.8, 3.2, 80\nv = -1.8, 1.8, 72\neta = -0.27, 0.27, 20\n[time]\n"
        "dt = T/48\nend = 1T\noutput = 0.5T, 1T\n";
    gp_case cs;
    gp_error err;
    CHECK(gp_case_parse(text, "c6.ini", 0, NULL, &cs, &err) == GP_OK);
    gp_nd_problem pb;
    CHECK(gp_case_nd_pi_setup(&cs, &pb, &err) == GP_OK);
    pb.threads = 1; /* the bits do not depend on it; one thread keeps a loaded machine's
                       barriers out of the test's time */
    double T = gp_model_period(&cs.model);
    gp_steady_opts o;
    gp_case_steady_opts(&cs, &o);
    double *p = NULL;
    gp_nd_steady_info si;
    CHECK(gp_nd_steady_start(&pb, T, &o, 0, &p, &si, &err) == GP_OK);
    printf("C6: %ld periods, residual %.3g (start %.3g), lambda %.12f, %.2f s\n",
           si.applications, si.residual, si.start_residual, si.mass_ratio, si.seconds);
    CHECK(si.converged && si.accelerated);
    double *q = gp_nd_alloc(&pb.grid, &err);
    CHECK(gp_nd_gaussian(&pb.grid, pb.mean0, pb.cov0, q, 0, &err) == GP_OK);
    gp_nd_stepper *st;
    CHECK(gp_nd_stepper_make(&pb, 48, &st, &err) == GP_OK);
    CHECK(gp_nd_stepper_run(st, q, 0, STEPPED_PERIODS * 48, &err) == GP_OK);
    gp_nd_stepper_free(st);
    double ma, mb, ea[3], eb[3], ca[9], cb[9];
    moments(&pb.grid, p, &ma, ea, ca);
    moments(&pb.grid, q, &mb, eb, cb);
    double worst = 0;
    for (int i = 0; i < 3; i++) {
        worst = fmax(worst, fabs(ea[i] - eb[i]) / sqrt(ca[i * 3 + i]));
        for (int j = 0; j < 3; j++)
            worst = fmax(worst, fabs(ca[i * 3 + j] - cb[i * 3 + j]) /
                                    sqrt(ca[i * 3 + i] * ca[j * 3 + j]));
    }
    printf("  moments against %d periods of stepping: %.3g of the sds\n", STEPPED_PERIODS, worst);
    CHECK(worst < 1e-6);
    /* a run from each: the reliability per mesh at 0.5T and 1T */
    gp_nd_result a, b;
    double mq = 0;
    moments(&pb.grid, q, &mq, eb, cb);
    for (long i = 0; i < pb.grid.size; i++)
        q[i] /= mq;
    pb.start_density = p;
    CHECK(gp_nd_run(&pb, NULL, &a, &err) == GP_OK);
    pb.start_density = q;
    CHECK(gp_nd_run(&pb, NULL, &b, &err) == GP_OK);
    CHECK(a.n_meshes == 1 && b.n_meshes == 1);
    for (int k = 0; a.n_meshes == 1 && k < 2; k++) {
        double va[GP_ND_REL_COLUMNS], vb[GP_ND_REL_COLUMNS];
        gp_nd_rel_columns(&a.frames[k].mesh_rel[0], 0, va);
        gp_nd_rel_columns(&b.frames[k].mesh_rel[0], 0, vb);
        for (int c = 0; c < GP_ND_REL_COLUMNS; c++)
            CHECK_CLOSE(va[c], vb[c], 1e-6 * fmax(1.0, fabs(vb[c])));
        if (k == 0)
            printf("  at 0.5T: P(drive) %.6f, separation rate %.6f, force mean %.6f\n", va[0],
                   va[3], va[7]);
    }
    gp_nd_result_free(&a);
    gp_nd_result_free(&b);
    gp_nd_free(p);
    gp_nd_free(q);
    gp_case_free(&cs);
}

int main(void) {
    test_oscillator();
    test_c6();
    return gp_test_finish("test_nd_steady");
}
