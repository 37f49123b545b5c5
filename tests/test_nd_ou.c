/* The gear pair under an Ornstein-Uhlenbeck load (docs/MODELS.md §8.2, C6; gearpi/nd_ou.h)
 * on the d-dimensional engine's nonlinear split and in the d-dimensional Monte Carlo:
 *  - C6 (lambda = 0.5) to t = 1.5T on a small grid (101 x 81 x 17, h = T/64): path
 *    integration against Monte Carlo (2e4 samples) at the same step (the same exact
 *    sub-flows, ABOBA and BAOAB: both weak order 2), means and covariances within 3
 *    standard errors;
 *  - lambda large: the OU load of intensity D tends to white noise of intensity D (its
 *    spectrum is D lambda^2 / (lambda^2 + w^2) / 2 pi), so the (x, v) moments tend to those
 *    of C3a on the 2-D split; near the natural frequency w_n = 1 (mean stiffness 1) the
 *    response's variance lacks a share of about w_n^2 / lambda^2: the bound is
 *    3 / lambda^2 relative, plus the interpolation floor of both grids (1e-3), at t = 2T for
 *    lambda = 4 and 8 (lambda h = 0.3), and the error at 8 is below that at 4;
 *  - the bits of the path integration and the Monte Carlo do not depend on the thread count;
 *  - a case text with [noise] type = ou sets up the same problems, bit for bit.
 * About 8 s of CPU. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/case.h"
#include "gearpi/case_file.h"
#include "gearpi/mc_nd.h"
#include "gearpi/nd_ou.h"
#include "gearpi/nd_run.h"
#include "testutil.h"

static const char *c3a_text =
    "[model]\ntype = piecewise\nalpha = 0.1\nf0 = 0.4\nf1 = 0.1\nomega = 0.85\nkappa1 = 1.2\n"
    "kappa2 = 0.8\nduty = 0.5\n[noise]\nS0 = 0.0009\n[initial]\nmean = 1.1, 0\n"
    "var = 0.04, 0.04\n[grid]\nx = -1.8, 3.2, 50\nv = -1.8, 1.8, 36\n[time]\ndt = T/64\n"
    "end = 4T\noutput = 4T\n";

static gp_case c3a;

/* The C6 problem for lambda on (nx, nv, ne) nodes, h = T/steps_per_T, to t = periods T. */
static void c6_problem(gp_nd_problem *pb, gp_nd_split_model *m, gp_nd_ou_load *k, double lambda,
                       const int *n, double h, const double *times, int n_times, int threads) {
    gp_error err;
    memset(pb, 0, sizeof *pb);
    double D = c3a.noise.D, se = sqrt(lambda * D / 2.0);
    CHECK(gp_nd_ou_load_model(m, k, &c3a.model, -1.8, 3.2, lambda, D, &err) == GP_OK);
    double lo[3] = {-1.8, -1.8, -7.0 * se}, hi[3] = {3.2, 1.8, 7.0 * se};
    CHECK(gp_nd_grid_init(&pb->grid, 3, lo, hi, n, &err) == GP_OK);
    strcpy(pb->coord[0], "x");
    strcpy(pb->coord[1], "v");
    strcpy(pb->coord[2], "eta");
    pb->mean0[0] = 1.1;
    pb->cov0[0] = 0.04;
    pb->cov0[4] = 0.04;
    pb->cov0[8] = se * se;
    pb->h = h;
    pb->times = times;
    pb->n_times = n_times;
    pb->threads = threads;
    pb->nonlinear = 1;
    pb->split = *m;
}

static void c6_mc(gp_mc_nd_problem *mp, gp_nd_ou_load *k, double lambda, double dt,
                  const double *times, int n_times, long samples, int threads) {
    memset(mp, 0, sizeof *mp);
    double D = c3a.noise.D, se = sqrt(lambda * D / 2.0);
    mp->dof = 1;
    mp->C[0] = k->kick.c;
    mp->kick[0] = gp_nd_pair_kick_v;
    mp->kick_ctx[0] = &k->kick;
    mp->ou_lambda = lambda;
    mp->ou_D = D;
    /* the mesh force load(t) - kappa(t) g(x): kicks tabulated per step, steps cut at |x| = 1 */
    mp->n_meshes = 1; /* the mesh x, v */
    mp->mesh[0].v_axis = 1;
    mp->mesh[0].coast = 1.0;
    mp->mesh_coef[0] = 1.0;
    mp->integral = gp_nd_pair_integral;
    mp->integral_ctx = &k->kick;
    double mean[3] = {1.1, 0, 0}, var[3] = {0.04, 0.04, se * se};
    double lo[3] = {-1.8, -1.8, -7.0 * se}, hi[3] = {3.2, 1.8, 7.0 * se};
    const char *nm[3] = {"x", "v", "eta"};
    for (int a = 0; a < 3; a++) {
        mp->mean0[a] = mean[a];
        mp->var0[a] = var[a];
        mp->lo[a] = lo[a];
        mp->hi[a] = hi[a];
        mp->n[a] = 21;
        strcpy(mp->coord[a], nm[a]);
    }
    mp->dt = dt;
    mp->times = times;
    mp->n_times = n_times;
    mp->samples = samples;
    mp->seed = 11;
    mp->threads = threads;
}

static void test_pi_against_mc(void) {
    double T = gp_model_period(&c3a.model), h = T / 64, times[2] = {0.0, 1.5 * T};
    gp_nd_problem pb;
    gp_nd_split_model m;
    gp_nd_ou_load k;
    int n[3] = {101, 81, 17}; /* 3.3 nodes per sd of x at 1T; at 1.7 the mean is 4e-3 off */
    c6_problem(&pb, &m, &k, 0.5, n, h, times, 2, 0);
    gp_nd_result r, q;
    gp_error err;
    CHECK(gp_nd_run(&pb, NULL, &r, &err) == GP_OK);
    gp_mc_nd_problem mp;
    c6_mc(&mp, &k, 0.5, h, times, 2, 20000, 0);
    gp_status st = gp_mc_nd_run(&mp, NULL, &q, &err);
    if (st != GP_OK)
        fprintf(stderr, "%s\n", err.message);
    CHECK(st == GP_OK);
    const gp_nd_frame *a = &r.frames[1], *b = &q.frames[1];
    double zmax = 0.0;
    for (int i = 0; i < 3; i++) {
        double z = fabs(a->mean[i] - b->mean[i]) / b->mean_se[i];
        printf("C6 1.5T mean[%d]: PI %.6f MC %.6f +- %.6f (z %.2f)\n", i, a->mean[i], b->mean[i],
               b->mean_se[i], z);
        zmax = fmax(zmax, z);
        for (int j = i; j < 3; j++) {
            double zc = fabs(a->cov[i * 3 + j] - b->cov[i * 3 + j]) / b->cov_se[i * 3 + j];
            printf("C6 1.5T cov[%d%d]: PI %.6g MC %.6g +- %.2g (z %.2f)\n", i, j, a->cov[i * 3 + j],
                   b->cov[i * 3 + j], b->cov_se[i * 3 + j], zc);
            zmax = fmax(zmax, zc);
        }
    }
    printf("C6 PI mass %.8f, wall PI %.2f s MC %.2f s, max z %.2f\n", a->mass, r.wall_seconds,
           q.wall_seconds, zmax);
    CHECK(zmax < 3.0);
    /* the scaling passes keep the node sum to the interpolation error, here along the
     * coarse eta axis (0.88 sd between nodes): 1.3e-4 measured, below the program's mass
     * warning (1e-3) */
    printf("C6 PI node-sum mass at 0: %.8f, at 1.5T: %.8f\n", r.frames[0].mass, a->mass);
    CHECK(fabs(a->mass / r.frames[0].mass - 1.0) < 1e-3);
    /* the bits do not depend on the thread count */
    gp_nd_result r1, q1;
    pb.threads = 1;
    mp.threads = 1;
    mp.samples = 5000;
    CHECK(gp_nd_run(&pb, NULL, &r1, &err) == GP_OK);
    CHECK(memcmp(r1.frames[1].mean, a->mean, 3 * sizeof(double)) == 0);
    CHECK(memcmp(r1.frames[1].cov, a->cov, 9 * sizeof(double)) == 0);
    gp_nd_result q2;
    CHECK(gp_mc_nd_run(&mp, NULL, &q1, &err) == GP_OK);
    mp.threads = 2;
    CHECK(gp_mc_nd_run(&mp, NULL, &q2, &err) == GP_OK);
    CHECK(memcmp(q1.frames[1].cov, q2.frames[1].cov, 9 * sizeof(double)) == 0);
    CHECK(memcmp(q1.frames[1].mean, q2.frames[1].mean, 3 * sizeof(double)) == 0);
    gp_nd_result_free(&r);
    gp_nd_result_free(&q);
    gp_nd_result_free(&r1);
    gp_nd_result_free(&q1);
    gp_nd_result_free(&q2);
}

/* C3a on the 2-D split: x' = v, v' = -c v + F + xi (the split scheme's model). */
static void c3a_2d(const gp_nd_ou_load *k, double h, const double *times, gp_nd_result *r) {
    gp_nd_split_model m;
    memset(&m, 0, sizeof m);
    m.lin.d = 2;
    m.lin.A[1] = 1.0;
    m.lin.A[3] = -k->kick.c;
    m.lin.B[3] = c3a.noise.D;
    m.lin.ou[1] = 1;
    m.lin.order[0] = 0;
    m.lin.order[1] = 1;
    m.lin.n_order = 2;
    m.kick[1] = gp_nd_pair_kick_v;
    m.kick_ctx[1] = (void *)&k->kick;
    m.kick_reads[1] = 1u;
    gp_nd_problem pb;
    memset(&pb, 0, sizeof pb);
    double lo[2] = {-1.8, -1.8}, hi[2] = {3.2, 1.8};
    int n[2] = {51, 81};
    gp_error err;
    CHECK(gp_nd_grid_init(&pb.grid, 2, lo, hi, n, &err) == GP_OK);
    strcpy(pb.coord[0], "x");
    strcpy(pb.coord[1], "v");
    pb.mean0[0] = 1.1;
    pb.cov0[0] = 0.04;
    pb.cov0[3] = 0.04;
    pb.h = h;
    pb.times = times;
    pb.n_times = 1;
    pb.nonlinear = 1;
    pb.split = m;
    CHECK(gp_nd_run(&pb, NULL, r, &err) == GP_OK);
}

static void test_white_limit(void) {
    /* The shift x += v h/2 sees v at one time of the step, while v follows eta on the time
     * scale 1/lambda: the split's error grows like (lambda h)^2, so h = 0.3/lambda or less
     * (at lambda h = 1.2 the variance of v is 16% off) */
    double T = gp_model_period(&c3a.model), times[1] = {2 * T};
    const double lambdas[2] = {4.0, 8.0};
    const int steps_per_T[2] = {98, 196}; /* lambda h = 0.30 */
    double h = T / steps_per_T[1];
    double worst[2] = {0, 0};
    gp_nd_result w;
    gp_nd_ou_load k0;
    gp_nd_split_model m0;
    gp_error err;
    CHECK(gp_nd_ou_load_model(&m0, &k0, &c3a.model, -1.8, 3.2, 1.0, c3a.noise.D, &err) == GP_OK);
    c3a_2d(&k0, h, times, &w);
    const double *mw = w.frames[0].mean, *cw = w.frames[0].cov;
    for (int l = 0; l < 2; l++) {
        double lambda = lambdas[l];
        gp_nd_problem pb;
        gp_nd_split_model m;
        gp_nd_ou_load k;
        int n[3] = {51, 81, 25};
        c6_problem(&pb, &m, &k, lambda, n, T / steps_per_T[l], times, 1, 0);
        gp_nd_result r;
        CHECK(gp_nd_run(&pb, NULL, &r, &err) == GP_OK);
        const double *mr = r.frames[0].mean, *cr = r.frames[0].cov;
        double sx = sqrt(cw[0]), sv = sqrt(cw[3]), bound = 3.0 / (lambda * lambda) + 1e-3;
        double e[5] = {fabs(mr[0] - mw[0]) / sx, fabs(mr[1] - mw[1]) / sv,
                       fabs(cr[0] / cw[0] - 1.0), fabs(cr[4] / cw[3] - 1.0),
                       fabs(cr[1] - cw[1]) / (sx * sv)};
        printf("lambda %g: mean x %.6f (white %.6f), mean v %.6f (%.6f), var x %.6g (%.6g), "
               "var v %.6g (%.6g); relative errors %.2e %.2e %.2e %.2e %.2e, bound %.2e\n",
               lambda, mr[0], mw[0], mr[1], mw[1], cr[0], cw[0], cr[4], cw[3], e[0], e[1], e[2],
               e[3], e[4], bound);
        for (int i = 0; i < 5; i++) {
            CHECK(e[i] <= bound);
            worst[l] = fmax(worst[l], e[i]);
        }
        gp_nd_result_free(&r);
    }
    CHECK(worst[1] < worst[0]); /* tends to the white-noise limit */
    gp_nd_result_free(&w);
}

/* The case file's path (examples/c6.ini's keys; [noise] type = ou) gives the problem built
 * here by hand, bit for bit, for PI and MC. */
static void test_case_path(void) {
    double T = gp_model_period(&c3a.model), lambda = 0.5, D = c3a.noise.D;
    double se = sqrt(lambda * D / 2.0);
    char text[2048];
    snprintf(text, sizeof text,
             "[model]\ntype = piecewise\nalpha = 0.1\nf0 = 0.4\nf1 = 0.1\nomega = 0.85\n"
             "kappa1 = 1.2\nkappa2 = 0.8\nduty = 0.5\n[noise]\nS0 = 0.0009\ntype = ou\n"
             "lambda = 0.5\n[initial]\nmean = 1.1, 0, 0\nvar = 0.04, 0.04, %.17g\n[grid]\n"
             "x = -1.8, 3.2, 40\nv = -1.8, 1.8, 40\neta = %.17g, %.17g, 12\n[time]\n"
             "dt = T/32\nend = 1T\noutput = 1T\n[mc]\nsamples = 3000\ndt = T/32\nseed = 11\n",
             se * se, -7.0 * se, 7.0 * se);
    gp_case c;
    gp_error err;
    gp_status st = gp_case_parse(text, "c6.ini", 0, NULL, &c, &err);
    if (st != GP_OK)
        fprintf(stderr, "%s\n", err.message);
    CHECK(st == GP_OK);
    CHECK(gp_case_is_nd(&c) && c.nd.d == 3);
    gp_nd_problem pc, pd;
    CHECK(gp_case_nd_pi_setup(&c, &pc, &err) == GP_OK);
    gp_nd_split_model m;
    gp_nd_ou_load k;
    int n[3] = {41, 41, 13};
    double times[1] = {T};
    c6_problem(&pd, &m, &k, lambda, n, T / 32, times, 1, 0);
    gp_nd_result a, b;
    CHECK(gp_nd_run(&pc, NULL, &a, &err) == GP_OK);
    CHECK(gp_nd_run(&pd, NULL, &b, &err) == GP_OK);
    CHECK(memcmp(a.frames[0].marginal2, b.frames[0].marginal2,
                 (size_t)a.m2_size * sizeof(double)) == 0);
    gp_mc_nd_problem mc, md;
    CHECK(gp_case_nd_mc_setup(&c, &mc, &err) == GP_OK);
    c6_mc(&md, &k, lambda, T / 32, times, 1, 3000, 0);
    for (int i = 0; i < 3; i++)
        md.n[i] = n[i];
    gp_nd_result q, w;
    CHECK(gp_mc_nd_run(&mc, NULL, &q, &err) == GP_OK);
    CHECK(gp_mc_nd_run(&md, NULL, &w, &err) == GP_OK);
    CHECK(memcmp(q.frames[0].cov, w.frames[0].cov, 9 * sizeof(double)) == 0);
    CHECK(memcmp(q.frames[0].marginal1, w.frames[0].marginal1,
                 (size_t)q.m1_size * sizeof(double)) == 0);
    gp_nd_result_free(&a);
    gp_nd_result_free(&b);
    gp_nd_result_free(&q);
    gp_nd_result_free(&w);
    gp_case_free(&c);
}

int main(void) {
    gp_error err;
    gp_status st = gp_case_parse(c3a_text, "c3a.ini", 0, NULL, &c3a, &err);
    if (st != GP_OK)
        fprintf(stderr, "%s\n", err.message);
    CHECK(st == GP_OK);
    test_pi_against_mc();
    test_white_limit();
    test_case_path();
    gp_case_free(&c3a);
    return 0;
}
