/* Reliability per mesh of d-dimensional results (gearpi/nd_reliability.h, the Monte Carlo
 * counts of gearpi/mc_nd.h), against closed forms:
 *  - a hand-built correlated Gaussian on a 4-D grid (x1, x2, v1, v2) with a velocity mean
 *    and a position-velocity correlation: for mesh i the density of v_i given x_i = a is
 *    N(mu_a, s^2), mu_a = m_v + rho s_v (a - m_x) / s_x, s = s_v sqrt(1 - rho^2), so the
 *    down- and up-crossing rates of x_i = a are phi_x(a) [s phi(mu/s) -+ mu Phi(-+mu/s)]
 *    (Rice; with mu = 0: s_v / (2 pi s_x) exp(-(a - m_x)^2 / 2 s_x^2)), the mean back-impact
 *    speed and the speed density in closed form too, the regions Phi's, and E g(x), E g^2 of
 *    the backlash g. On two grids (24 and 47 nodes over +-7 sd: 1.6 and 3.3 nodes per sd):
 *    the finer within 1e-4 relative (measured 6e-6 on mesh 1, 2e-5 on mesh 2, whose back
 *    level lies 4.7 sd out), the coarse error at least 8 times larger for the rates (the
 *    quintic interpolant's error falls like h^6: measured ratios 72 and 460);
 *  - the HDF5 round trip of a result with meshes, bit for bit;
 *  - the Monte Carlo counts on the stationary linear oscillator x'' + c x' + x = xi
 *    (sigma_x^2 = D / 2c, sigma_v^2 = D / 2c, independent), 20000 samples, window 20
 *    time units: the rates of x = +1 down and up and of x = -1 down against Rice within
 *    4 standard errors plus the BAOAB step's stationary bias ((w h)^2 / 4 in sigma_v^2, a
 *    relative 3e-4 at h = 0.05: below 0.1 se), the mean back speed against
 *    sigma_v sqrt(pi / 2), the regions against Phi; the counts do not depend on the thread
 *    count and leave the moments' bits unchanged.
 * About 2 s of CPU. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/mc_nd.h"
#include "gearpi/nd.h"
#include "gearpi/nd_h5.h"
#include "gearpi/nd_reliability.h"
#include "testutil.h"

#define PI_ 3.141592653589793238462643383279

static double phi(double z) { return exp(-0.5 * z * z) / sqrt(2 * PI_); }
static double Phi(double z) { return 0.5 * erfc(-z / sqrt(2.0)); }

static double backlash(const void *ctx, int which, double t, double x) {
    (void)ctx, (void)which, (void)t;
    return x > 1.0 ? x - 1.0 : (x < -1.0 ? x + 1.0 : 0.0);
}

typedef struct {
    double mx, sx, mv, sv, rho;
} pair_law;

/* Rates down and up at x = a, the mean down speed, E g, E g^2. */
static void exact(const pair_law *q, double a, double *down, double *up, double *speed) {
    double px = phi((a - q->mx) / q->sx) / q->sx;
    double mu = q->mv + q->rho * q->sv * (a - q->mx) / q->sx, s = q->sv * sqrt(1 - q->rho * q->rho);
    *down = px * (s * phi(mu / s) - mu * Phi(-mu / s));
    *up = px * (s * phi(mu / s) + mu * Phi(mu / s));
    double m2 = px * ((mu * mu + s * s) * Phi(-mu / s) - mu * s * phi(mu / s));
    *speed = m2 / *down;
}

static void exact_force(const pair_law *q, double *eg, double *eg2) {
    double m = q->mx, s = q->sx, z = (1 - m) / s, c = 1 - m; /* upper tail, a = 1 */
    double up1 = s * phi(z) - c * (1 - Phi(z)), up2 = (s * s + c * c) * (1 - Phi(z)) - c * s * phi(z);
    double cb = -1 - m, zb = cb / s; /* lower tail, b = -1 */
    double lo1 = -s * phi(zb) - cb * Phi(zb), lo2 = (s * s + cb * cb) * Phi(zb) + cb * s * phi(zb);
    *eg = up1 + lo1;
    *eg2 = up2 + lo2;
}

/* The Gaussian's frame on n nodes per sd-box axis; errors of mesh 1 (x1, v1) and mesh 2. */
static void gaussian_case(int nodes, double err_rates[2], double err_rest[2], int check_io) {
    const double mean[4] = {0.6, 1.1, 0.15, -0.1};
    const double sd[4] = {0.5, 0.45, 0.4, 0.35};
    const double corr_xv[2] = {0.3, -0.2}; /* corr(x1, v1), corr(x2, v2) */
    double cov[16] = {0};
    for (int a = 0; a < 4; a++)
        cov[a * 4 + a] = sd[a] * sd[a];
    for (int i = 0; i < 2; i++)
        cov[i * 4 + 2 + i] = cov[(2 + i) * 4 + i] = corr_xv[i] * sd[i] * sd[2 + i];
    cov[0 * 4 + 1] = cov[1 * 4 + 0] = 0.25 * sd[0] * sd[1]; /* x1, x2 correlated too */
    double lo[4], hi[4];
    int n[4];
    for (int a = 0; a < 4; a++) {
        lo[a] = mean[a] - 7 * sd[a];
        hi[a] = mean[a] + 7 * sd[a];
        n[a] = nodes;
    }
    gp_error err;
    gp_nd_grid g;
    CHECK(gp_nd_grid_init(&g, 4, lo, hi, n, &err) == GP_OK);
    double *p = gp_nd_alloc(&g, &err);
    CHECK(p && gp_nd_gaussian(&g, mean, cov, p, 0, &err) == GP_OK);
    const char *names[4] = {"x1", "x2", "v1", "v2"};
    gp_nd_result r;
    CHECK(gp_nd_result_init(&r, 4, n, lo, hi, names, 1, 0, 0, &err) == GP_OK);
    gp_nd_frame *f = &r.frames[0];
    f->t = 1.0;
    CHECK(gp_nd_moments(&g, p, &f->mass, f->mean, f->cov, 0, &err) == GP_OK);
    for (int a = 0; a < 4; a++)
        CHECK(gp_nd_marginal1(&g, p, a, f->marginal1 + r.m1_offset[a], 0, &err) == GP_OK);
    for (int a = 0; a < 4; a++)
        for (int b = a + 1; b < 4; b++)
            CHECK(gp_nd_marginal2(&g, p, a, b, f->marginal2 + r.m2_offset[gp_nd_pair_index(4, a, b)],
                                  0, &err) == GP_OK);
    gp_nd_mesh m[2];
    memset(m, 0, sizeof m);
    for (int i = 0; i < 2; i++) {
        snprintf(m[i].name, sizeof m[i].name, "mesh%d", i + 1);
        m[i].x_axis = i;
        m[i].v_axis = 2 + i;
        m[i].coast = 1.0;
        m[i].force = backlash;
    }
    CHECK(gp_nd_result_alloc_meshes(&r, 2, m, &err) == GP_OK);
    CHECK(gp_nd_result_reliability(&r, &err) == GP_OK);
    for (int i = 0; i < 2; i++) {
        pair_law q = {mean[i], sd[i], mean[2 + i], sd[2 + i], corr_xv[i]};
        double d1, u1, s1, d2, u2, s2, eg, eg2;
        exact(&q, 1.0, &d1, &u1, &s1);
        exact(&q, -1.0, &d2, &u2, &s2);
        exact_force(&q, &eg, &eg2);
        const gp_nd_mesh_rel *o = &f->mesh_rel[i];
        double er = 0, ex = 0;
        er = fmax(er, fabs(o->rel.rate_separation / d1 - 1));
        er = fmax(er, fabs(o->rel.rate_recontact / u1 - 1));
        er = fmax(er, fabs(o->rel.rate_back_impact / d2 - 1));
        ex = fmax(ex, fabs(o->rel.mean_back_speed / s2 - 1));
        ex = fmax(ex, fabs(o->rel.region[GP_REGION_DRIVE] - (1 - Phi((1 - q.mx) / q.sx))));
        ex = fmax(ex, fabs(o->rel.region[GP_REGION_BACK] - Phi((-1 - q.mx) / q.sx)));
        ex = fmax(ex, fabs(o->rel.region[GP_REGION_SEPARATED] -
                           (Phi((1 - q.mx) / q.sx) - Phi((-1 - q.mx) / q.sx))));
        ex = fmax(ex, fabs(o->force_mean / eg - 1));
        ex = fmax(ex, fabs(o->force_rms / sqrt(eg2) - 1));
        /* the back-impact speed density: bin averages of u p(-1, -u) / rate */
        double mu = q.mv + q.rho * q.sv * (-1 - q.mx) / q.sx, s = q.sv * sqrt(1 - q.rho * q.rho);
        double umax = fmax(fabs(lo[2 + i]), fabs(hi[2 + i])), du = umax / GP_IMPACT_BINS, l1 = 0;
        double px = phi((-1 - q.mx) / q.sx) / q.sx;
        for (int b = 0; b < GP_IMPACT_BINS; b++) {
            /* int_{u0}^{u1} u N(-u; mu, s) du, w = -u from -u1 to -u0 */
            double w0 = -(b + 1) * du, w1 = -b * du;
            double nw0 = phi((w0 - mu) / s) / s, nw1 = phi((w1 - mu) / s) / s;
            double iw = mu * (Phi((w1 - mu) / s) - Phi((w0 - mu) / s)) - s * s * (nw1 - nw0);
            double dens = -iw * px / (d2 * du);
            l1 += fabs(o->back_speed[b] - dens) * du;
        }
        ex = fmax(ex, l1);
        err_rates[i] = er;
        err_rest[i] = ex;
    }
    if (check_io) {
        const char *path = "test_nd_reliability.h5";
        gp_nd_result back;
        CHECK(gp_nd_result_write_h5(&r, path, &err) == GP_OK);
        CHECK(gp_nd_result_read_h5(path, &back, &err) == GP_OK);
        CHECK(back.n_meshes == 2 && !strcmp(back.mesh[1].name, "mesh2") &&
              back.mesh[1].x_axis == 1 && back.mesh[1].v_axis == 3);
        CHECK(back.n_meshes == 2 &&
              !memcmp(back.frames[0].mesh_rel, f->mesh_rel, 2 * sizeof *f->mesh_rel));
        gp_nd_result_free(&back);
        remove(path);
    }
    gp_nd_result_free(&r);
    gp_nd_free(p);
}

/* The stationary linear oscillator in the Monte Carlo, with x as a mesh. */
static void mc_oscillator(int threads, gp_nd_result *r) {
    static const double times[1] = {20.0};
    gp_mc_nd_problem pb;
    memset(&pb, 0, sizeof pb);
    const double c = 0.2, D = 0.144, var = D / (2 * c); /* sigma_x = sigma_v = 0.6 */
    pb.dof = 1;
    pb.C[0] = c;
    pb.K[0] = 1.0;
    pb.D[0] = D;
    pb.var0[0] = pb.var0[1] = var;
    for (int a = 0; a < 2; a++) {
        pb.n[a] = 41;
        pb.lo[a] = -4.8;
        pb.hi[a] = 4.8;
    }
    snprintf(pb.coord[0], 8, "x");
    snprintf(pb.coord[1], 8, "v");
    pb.t0 = 0;
    pb.dt = 0.05;
    pb.n_times = 1;
    pb.times = times;
    pb.samples = 20000;
    pb.seed = 7;
    pb.threads = threads;
    pb.n_meshes = 1;
    snprintf(pb.mesh[0].name, 16, "mesh");
    pb.mesh[0].x_axis = 0;
    pb.mesh[0].v_axis = 1;
    pb.mesh[0].coast = 1.0;
    pb.mesh[0].force = backlash;
    pb.rate_window = 20.0;
    gp_error err;
    CHECK(gp_mc_nd_run(&pb, NULL, r, &err) == GP_OK);
}

int main(void) {
    double er_c[2], ex_c[2], er_f[2], ex_f[2];
    gaussian_case(24, er_c, ex_c, 0);
    gaussian_case(47, er_f, ex_f, 1);
    for (int i = 0; i < 2; i++) {
        printf("mesh %d: rates rel. error %.3g (24 nodes) %.3g (47 nodes); regions, speed, "
               "force %.3g, %.3g\n", i + 1, er_c[i], er_f[i], ex_c[i], ex_f[i]);
        CHECK(er_f[i] < 1e-4);
        CHECK(ex_f[i] < 1e-4);
        CHECK(er_c[i] > 8 * er_f[i]);
    }

    gp_nd_result a, b;
    mc_oscillator(1, &a);
    mc_oscillator(3, &b);
    CHECK(a.n_meshes == 1 && b.n_meshes == 1);
    if (a.n_meshes == 1 && b.n_meshes == 1) {
        const gp_nd_mesh_rel *o = &a.frames[0].mesh_rel[0];
        CHECK(!memcmp(o, b.frames[0].mesh_rel, sizeof *o));
        CHECK(!memcmp(a.frames[0].cov, b.frames[0].cov, 4 * sizeof(double)));
        const double s = 0.6, rice = s / (2 * PI_ * s) * exp(-1 / (2 * s * s));
        printf("MC: rates %.6g +- %.2g, %.6g +- %.2g, %.6g +- %.2g against Rice %.6g; "
               "back speed %.4f +- %.4f against %.4f; P(back) %.5f +- %.5f against %.5f; "
               "window %g\n", o->rel.rate_separation, o->se.rate_separation,
               o->rel.rate_recontact, o->se.rate_recontact, o->rel.rate_back_impact,
               o->se.rate_back_impact, rice, o->rel.mean_back_speed, o->se.mean_back_speed,
               s * sqrt(PI_ / 2), o->rel.region[GP_REGION_BACK], o->se.region[GP_REGION_BACK],
               Phi(-1 / s), a.rate_window);
        CHECK_CLOSE(a.rate_window, 20.0, 1e-9);
        CHECK_CLOSE(o->rel.rate_separation, rice, 4 * o->se.rate_separation);
        CHECK_CLOSE(o->rel.rate_recontact, rice, 4 * o->se.rate_recontact);
        CHECK_CLOSE(o->rel.rate_back_impact, rice, 4 * o->se.rate_back_impact);
        CHECK_CLOSE(o->rel.mean_back_speed, s * sqrt(PI_ / 2), 4 * o->se.mean_back_speed);
        CHECK_CLOSE(o->rel.region[GP_REGION_BACK], Phi(-1 / s), 4 * o->se.region[GP_REGION_BACK]);
        CHECK_CLOSE(o->rel.region[GP_REGION_DRIVE], Phi(-1 / s),
                    4 * o->se.region[GP_REGION_DRIVE]);
        double sum = 0;
        for (int k = 0; k < GP_IMPACT_BINS; k++)
            sum += o->back_speed[k] * 4.8 / GP_IMPACT_BINS;
        CHECK_CLOSE(sum, 1.0, 1e-12);
    }
    gp_nd_result_free(&a);
    gp_nd_result_free(&b);
    return gp_test_finish("test_nd_reliability");
}
