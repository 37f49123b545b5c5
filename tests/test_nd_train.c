/* The two-stage gear train of docs/MODELS.md §8.1 (C5; gearpi/nd_train.h) on the
 * d-dimensional engine's nonlinear split and in the d-dimensional Monte Carlo:
 *  - the square waves' integrals in closed form against a fine midpoint sum, and the
 *    least common period of the meshes;
 *  - C5's parameters from a wider start (variances 0.04) to t = T/2 on 24..32 nodes per
 *    axis, h = T/64: PI against 2e4 MC samples at the same step, means and covariances
 *    within 3 standard errors (PI's interpolation floor at 2.4 nodes per sd, a few 1e-4 of
 *    sd_i sd_j, is below the MC noise);
 *  - with mu1 = mu2 = 0 and D12 = 0 the stages decouple: the (x1, v1) marginal of the 4-D
 *    run, normalised to its mass, equals the 2-D run of stage 1 alone on the same (x1, v1)
 *    grid: the passes along x2 and v2 keep each (x1, v1) node's sum over them to rounding
 *    and the interpolation of the other axes (measured 3e-9 in L1; bound 1e-6); and the
 *    (x2, v2) marginal equals stage 2 alone rescaled to the 2-D model's form in its own
 *    time s = nu t (docs/TRAINS.md, "The coupling"), the same way;
 *  - a case text of type two-stage sets up the same problem, bit for bit.
 * About 4 s of CPU. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/case.h"
#include "gearpi/case_file.h"
#include "gearpi/mc_nd.h"
#include "gearpi/nd_run.h"
#include "gearpi/nd_train.h"
#include "testutil.h"

#define PI_ 3.141592653589793238462643383279

static gp_nd_train c5(void) {
    gp_nd_train p = {.zeta1 = 0.05, .zeta2 = 0.05, .nu = 0.8, .mu1 = 0.3, .mu2 = 0.4,
                     .f1 = 0.2, .f2 = 0.2, .omega1 = 1.6, .omega2 = 0.8,
                     .kappa1_hi = 1.2, .kappa1_lo = 0.8, .duty1 = 0.5, .kappa2_hi = 1.2,
                     .kappa2_lo = 0.8, .duty2 = 0.5, .D11 = 0.004, .D22 = 0.002, .D12 = 0};
    return p;
}

static double kappa_at(const gp_nd_train *p, int mesh, double t) {
    double w = mesh == 1 ? p->omega1 : p->omega2, P = 2 * PI_ / w;
    double ph = t / P - floor(t / P), duty = mesh == 1 ? p->duty1 : p->duty2;
    return ph < duty ? (mesh == 1 ? p->kappa1_hi : p->kappa2_hi)
                     : (mesh == 1 ? p->kappa1_lo : p->kappa2_lo);
}

static void test_integrals(void) {
    gp_nd_train p = c5();
    CHECK_CLOSE(gp_nd_train_period(&p), 2 * PI_ / 0.8, 1e-12);
    const double spans[3][2] = {{0.1, 0.35}, {1.7, 9.9}, {3.0, 3.05}};
    for (int mesh = 1; mesh <= 2; mesh++)
        for (int s = 0; s < 3; s++) {
            double a = spans[s][0], b = spans[s][1], sum = 0;
            long n = 2000000;
            for (long i = 0; i < n; i++)
                sum += kappa_at(&p, mesh, a + (i + 0.5) * (b - a) / n);
            sum *= (b - a) / n;
            /* the midpoint sum of a step function errs by at most one cell per switch */
            CHECK(fabs(gp_nd_train_kappa_integral(&p, mesh, a, b) - sum) <=
                  0.4 * 4 * (b - a) / n * 4);
        }
}

static void grid_of(gp_nd_grid *g, const int *n, const double *lo, const double *hi) {
    gp_error err;
    CHECK(gp_nd_grid_init(g, 4, lo, hi, n, &err) == GP_OK);
}

static const char *names[4] = {"x1", "x2", "v1", "v2"};

static void test_pi_against_mc(void) {
    gp_nd_train p = c5();
    double T = gp_nd_train_period(&p), h = T / 64, times[1] = {0.5 * T};
    const double mean0[4] = {1.3, 1.5, 0, 0}, var0[4] = {0.04, 0.04, 0.04, 0.04};
    const double lo[4] = {0.3, 0.2, -0.8, -1.0}, hi[4] = {2.5, 2.6, 0.9, 0.9};
    const int n[4] = {32, 32, 24, 24};
    gp_nd_problem pb;
    memset(&pb, 0, sizeof pb);
    grid_of(&pb.grid, n, lo, hi);
    double C[4];
    gp_error err;
    CHECK(gp_nd_train_model(&pb.split, C, &p, &err) == GP_OK);
    pb.nonlinear = 1;
    for (int a = 0; a < 4; a++) {
        strcpy(pb.coord[a], names[a]);
        pb.mean0[a] = mean0[a];
        pb.cov0[a * 4 + a] = var0[a];
    }
    pb.h = h;
    pb.times = times;
    pb.n_times = 1;
    gp_nd_result r, q;
    CHECK(gp_nd_run(&pb, NULL, &r, &err) == GP_OK);
    gp_mc_nd_problem mp;
    memset(&mp, 0, sizeof mp);
    mp.dof = 2;
    memcpy(mp.C, C, sizeof C);
    mp.D[0] = p.D11, mp.D[1] = mp.D[2] = p.D12, mp.D[3] = p.D22;
    mp.kick[0] = gp_nd_train_kick_v1;
    mp.kick[1] = gp_nd_train_kick_v2;
    mp.kick_ctx[0] = mp.kick_ctx[1] = &p;
    /* the mesh forces of gp_nd_train_integral on the meshes x1, x2 (back contact at -1):
     * kicks tabulated per step, cuts at |x_i| = 1 */
    mp.n_meshes = 2;
    for (int i = 0; i < 2; i++) {
        mp.mesh[i].x_axis = i;
        mp.mesh[i].v_axis = 2 + i;
        mp.mesh[i].coast = 1.0;
    }
    mp.mesh_coef[0] = 1.0;
    mp.mesh_coef[1] = -p.mu1 * p.nu * p.nu;
    mp.mesh_coef[2] = -p.mu2;
    mp.mesh_coef[3] = p.nu * p.nu;
    mp.integral = gp_nd_train_integral;
    mp.integral_ctx = &p;
    for (int a = 0; a < 4; a++) {
        mp.mean0[a] = mean0[a];
        mp.var0[a] = var0[a];
        mp.n[a] = n[a];
        mp.lo[a] = lo[a];
        mp.hi[a] = hi[a];
        strcpy(mp.coord[a], names[a]);
    }
    mp.dt = h;
    mp.times = times;
    mp.n_times = 1;
    mp.samples = 20000;
    mp.seed = 3;
    CHECK(gp_mc_nd_run(&mp, NULL, &q, &err) == GP_OK);
    const gp_nd_frame *a = &r.frames[0], *b = &q.frames[0];
    double zmax = 0;
    for (int i = 0; i < 4; i++) {
        double z = fabs(a->mean[i] - b->mean[i]) / b->mean_se[i];
        printf("C5 T/2 mean %s: PI %.6f MC %.6f +- %.6f (z %.2f)\n", names[i], a->mean[i],
               b->mean[i], b->mean_se[i], z);
        zmax = fmax(zmax, z);
        for (int j = i; j < 4; j++) {
            double zc = fabs(a->cov[i * 4 + j] - b->cov[i * 4 + j]) / b->cov_se[i * 4 + j];
            printf("C5 T/2 cov %s %s: PI %.6g MC %.6g +- %.2g (z %.2f)\n", names[i], names[j],
                   a->cov[i * 4 + j], b->cov[i * 4 + j], b->cov_se[i * 4 + j], zc);
            zmax = fmax(zmax, zc);
        }
    }
    printf("C5 PI mass %.6f (MC in the box %.6f), wall PI %.2f s MC %.2f s, max z %.2f\n",
           a->mass, b->mass, r.wall_seconds, q.wall_seconds, zmax);
    CHECK(zmax < 3.0);
    gp_nd_result_free(&r);
    gp_nd_result_free(&q);
}

static void test_decoupled(void) {
    gp_nd_train p = c5();
    p.mu1 = p.mu2 = 0.0;
    double T = gp_nd_train_period(&p), h = T / 64, times[1] = {0.5 * T};
    const double mean0[4] = {1.3, 1.5, 0, 0}, var0[4] = {0.04, 0.04, 0.04, 0.04};
    const double lo[4] = {0.3, 0.2, -0.8, -1.0}, hi[4] = {2.5, 2.6, 0.9, 0.9};
    const int n[4] = {32, 20, 24, 16};
    gp_nd_problem pb;
    memset(&pb, 0, sizeof pb);
    grid_of(&pb.grid, n, lo, hi);
    gp_error err;
    CHECK(gp_nd_train_model(&pb.split, NULL, &p, &err) == GP_OK);
    pb.nonlinear = 1;
    for (int a = 0; a < 4; a++) {
        strcpy(pb.coord[a], names[a]);
        pb.mean0[a] = mean0[a];
        pb.cov0[a * 4 + a] = var0[a];
    }
    pb.h = h;
    pb.times = times;
    pb.n_times = 1;
    gp_nd_result r, s2;
    CHECK(gp_nd_run(&pb, NULL, &r, &err) == GP_OK);
    /* stage 1 alone: x1'' + 2 zeta1 x1' + kappa1 g(x1) = f1 + xi1 on (x1, v1) */
    gp_nd_problem p2;
    memset(&p2, 0, sizeof p2);
    double lo2[2] = {lo[0], lo[2]}, hi2[2] = {hi[0], hi[2]};
    int n2[2] = {n[0], n[2]};
    CHECK(gp_nd_grid_init(&p2.grid, 2, lo2, hi2, n2, &err) == GP_OK);
    gp_nd_split_model *m = &p2.split;
    m->lin.d = 2;
    m->lin.A[1] = 1.0;
    m->lin.A[3] = -2 * p.zeta1;
    m->lin.B[3] = p.D11;
    m->lin.ou[1] = 1;
    m->lin.order[0] = 0;
    m->lin.order[1] = 1;
    m->lin.n_order = 2;
    m->kick[1] = gp_nd_train_kick_v1; /* reads z[0] = x1; z[1] (here v1) is frozen at 0 */
    m->kick_ctx[1] = &p;
    m->kick_reads[1] = 1u;
    p2.nonlinear = 1;
    strcpy(p2.coord[0], "x1");
    strcpy(p2.coord[1], "v1");
    p2.mean0[0] = mean0[0];
    p2.cov0[0] = var0[0];
    p2.cov0[3] = var0[2];
    p2.h = h;
    p2.times = times;
    p2.n_times = 1;
    p2.keep_density = 1;
    CHECK(gp_nd_run(&p2, NULL, &s2, &err) == GP_OK);
    const double *m4 = r.frames[0].marginal2 + r.m2_offset[gp_nd_pair_index(4, 0, 2)];
    const double *d2 = s2.frames[0].density;
    /* each normalised to its mass: stage 2's mass that leaves its box is no part of it */
    double l1 = 0.0, cell = pb.grid.h[0] * pb.grid.h[2];
    double w4 = 1.0 / r.frames[0].mass, w2 = 1.0 / s2.frames[0].mass;
    for (long i = 0; i < (long)n[0] * n[2]; i++)
        l1 += fabs(m4[i] * w4 - d2[i] * w2) * cell;
    printf("decoupled: L1 of the (x1, v1) marginal against stage 1 alone %.3g (masses %.6f, "
           "%.6f); mean x1 %.8f and %.8f\n", l1, r.frames[0].mass, s2.frames[0].mass,
           r.frames[0].mean[0], s2.frames[0].mean[0]);
    CHECK(l1 < 1e-6);
    CHECK(fabs(r.frames[0].mean[0] - s2.frames[0].mean[0]) < 1e-4);

    /* stage 2 alone, x2'' + 2 zeta2 nu x2' + nu^2 kappa2(t) g(x2) = f2 + xi2, in the time
     * s = nu t of its own natural frequency: x'' + 2 zeta2 x' + kappa2(s / nu) g(x) =
     * f2 / nu^2 + xi, E[xi xi] = (D22 / nu^3) delta(s), the velocity dx/ds = v2 / nu. As the
     * stage-1 model (mesh 1 of a train without coupling) with zeta2, kappa2, omega2 / nu,
     * f2 / nu^2 and D22 / nu^3, on the (x2, v2 / nu) grid, step nu h, output at nu t. */
    gp_nd_train q = p;
    q.zeta1 = p.zeta2;
    q.f1 = p.f2 / (p.nu * p.nu);
    q.omega1 = q.omega2 = p.omega2 / p.nu;
    q.kappa1_hi = p.kappa2_hi;
    q.kappa1_lo = p.kappa2_lo;
    q.duty1 = p.duty2;
    q.D11 = p.D22 / (p.nu * p.nu * p.nu);
    q.D22 = 0.0;
    gp_nd_problem p3;
    memset(&p3, 0, sizeof p3);
    double lo3[2] = {lo[1], lo[3] / p.nu}, hi3[2] = {hi[1], hi[3] / p.nu}, s_times[1];
    int n3[2] = {n[1], n[3]};
    CHECK(gp_nd_grid_init(&p3.grid, 2, lo3, hi3, n3, &err) == GP_OK);
    m = &p3.split;
    m->lin.d = 2;
    m->lin.A[1] = 1.0;
    m->lin.A[3] = -2 * q.zeta1;
    m->lin.B[3] = q.D11;
    m->lin.ou[1] = 1;
    m->lin.order[0] = 0;
    m->lin.order[1] = 1;
    m->lin.n_order = 2;
    m->kick[1] = gp_nd_train_kick_v1;
    m->kick_ctx[1] = &q;
    m->kick_reads[1] = 1u;
    p3.nonlinear = 1;
    strcpy(p3.coord[0], "x2");
    strcpy(p3.coord[1], "v2s");
    p3.mean0[0] = mean0[1];
    p3.cov0[0] = var0[1];
    p3.cov0[3] = var0[3] / (p.nu * p.nu);
    s_times[0] = p.nu * times[0];
    p3.h = p.nu * h;
    p3.times = s_times;
    p3.n_times = 1;
    p3.keep_density = 1;
    gp_nd_result s3;
    CHECK(gp_nd_run(&p3, NULL, &s3, &err) == GP_OK);
    const double *m4b = r.frames[0].marginal2 + r.m2_offset[gp_nd_pair_index(4, 1, 3)];
    const double *d3 = s3.frames[0].density;
    /* each as the probabilities of its nodes (p dx2 dv2 and p dx2 dv2/nu agree node by node) */
    double sum4 = 0.0, sum2 = 0.0;
    for (long i = 0; i < (long)n[1] * n[3]; i++) {
        sum4 += m4b[i];
        sum2 += d3[i];
    }
    double l1b = 0.0;
    for (long i = 0; i < (long)n[1] * n[3]; i++)
        l1b += fabs(m4b[i] / sum4 - d3[i] / sum2);
    printf("decoupled: L1 of the (x2, v2) marginal against stage 2 alone in its own time %.3g "
           "(masses %.6f, %.6f); mean x2 %.8f and %.8f; var v2 %.8g and nu^2 var %.8g\n", l1b,
           r.frames[0].mass, s3.frames[0].mass, r.frames[0].mean[1], s3.frames[0].mean[0],
           r.frames[0].cov[3 * 4 + 3], p.nu * p.nu * s3.frames[0].cov[3]);
    CHECK(l1b < 1e-6);
    CHECK(fabs(r.frames[0].mean[1] - s3.frames[0].mean[0]) < 1e-4);
    CHECK(fabs(r.frames[0].cov[3 * 4 + 3] - p.nu * p.nu * s3.frames[0].cov[3]) <
          1e-4 * r.frames[0].cov[3 * 4 + 3]);
    gp_nd_result_free(&r);
    gp_nd_result_free(&s2);
    gp_nd_result_free(&s3);
}

/* A case text of type two-stage (examples/c5.ini's keys) sets up the problem built here by
 * hand, bit for bit. */
static void test_case_path(void) {
    const char *text =
        "[model]\ntype = two-stage\nzeta1 = 0.05\nzeta2 = 0.05\nnu = 0.8\nmu1 = 0.3\n"
        "mu2 = 0.4\nf1 = 0.2\nf2 = 0.2\nomega1 = 1.6\nomega2 = 0.8\nkappa1_hi = 1.2\n"
        "kappa1_lo = 0.8\nduty1 = 0.5\nkappa2_hi = 1.2\nkappa2_lo = 0.8\nduty2 = 0.5\n"
        "[noise]\nD = 0.004, 0, 0, 0.002\n[initial]\nmean = 1.3, 1.5, 0, 0\n"
        "var = 0.04, 0.04, 0.04, 0.04\n[grid]\nx1 = 0.3, 2.5, 15\nx2 = 0.2, 2.6, 15\n"
        "v1 = -0.8, 0.9, 11\nv2 = -1.0, 0.9, 11\n[time]\ndt = T/16\nend = 0.25T\n"
        "output = 0.25T\n[mc]\nsamples = 2000\ndt = T/16\nseed = 3\n";
    gp_case c;
    gp_error err;
    gp_status st = gp_case_parse(text, "c5.ini", 0, NULL, &c, &err);
    if (st != GP_OK)
        fprintf(stderr, "%s\n", err.message);
    CHECK(st == GP_OK);
    CHECK(gp_case_is_nd(&c) && c.nd.d == 4);
    gp_nd_train p = c5();
    double T = gp_nd_train_period(&p);
    CHECK_CLOSE(gp_model_period(&c.model), T, 1e-12);
    gp_nd_problem pc, pd;
    CHECK(gp_case_nd_pi_setup(&c, &pc, &err) == GP_OK);
    memset(&pd, 0, sizeof pd);
    const double lo[4] = {0.3, 0.2, -0.8, -1.0}, hi[4] = {2.5, 2.6, 0.9, 0.9};
    const int n[4] = {16, 16, 12, 12};
    grid_of(&pd.grid, n, lo, hi);
    CHECK(gp_nd_train_model(&pd.split, NULL, &p, &err) == GP_OK);
    pd.nonlinear = 1;
    double times[1] = {0.25 * T};
    for (int a = 0; a < 4; a++) {
        strcpy(pd.coord[a], names[a]);
        pd.mean0[a] = a == 0 ? 1.3 : a == 1 ? 1.5 : 0.0;
        pd.cov0[a * 4 + a] = 0.04;
        CHECK(!strcmp(pc.coord[a], names[a]));
    }
    pd.h = T / 16;
    pd.times = times;
    pd.n_times = 1;
    gp_nd_result a, b;
    CHECK(gp_nd_run(&pc, NULL, &a, &err) == GP_OK);
    CHECK(gp_nd_run(&pd, NULL, &b, &err) == GP_OK);
    CHECK(memcmp(a.frames[0].marginal2, b.frames[0].marginal2,
                 (size_t)a.m2_size * sizeof(double)) == 0);
    gp_mc_nd_problem mc;
    CHECK(gp_case_nd_mc_setup(&c, &mc, &err) == GP_OK);
    gp_nd_result q;
    CHECK(gp_mc_nd_run(&mc, NULL, &q, &err) == GP_OK);
    CHECK(fabs(q.frames[0].mean[0] - a.frames[0].mean[0]) < 4 * q.frames[0].mean_se[0] + 1e-3);
    gp_nd_result_free(&a);
    gp_nd_result_free(&b);
    gp_nd_result_free(&q);
    gp_case_free(&c);
}

int main(void) {
    test_integrals();
    test_pi_against_mc();
    test_decoupled();
    test_case_path();
    return 0;
}
