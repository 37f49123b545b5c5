/* The split scheme (MODELS.md §3.6, docs/NDIM.md §11) against exact solutions and the
 * spline scheme:
 *  - the kick at fixed x against its closed form, across the stiffness switches of the
 *    piecewise model and for the harmonic stiffness and load of the smooth model;
 *  - the linear oscillator x'' + 0.1 x' + x = xi, D = 0.0036 (stationary variances
 *    0.018) on C3a's box with 101 x 73 nodes: the stationary var_x of the ABOBA split is
 *    exact and var_v = 0.018 / (1 - w^2 h^2 / 4) (the split's own stationary covariance,
 *    docs/NDIM.md §11), at T/48 (bias +0.43%), held to 1e-4 relative (interpolation);
 *  - the double-well Duffing benchmark of docs/SPLINE.md at 81 x 81 nodes to t = 22.5 at
 *    the recommended step dt = 0.01125: L1 <= 4e-5, mass within 1e-4; at twice the step L1
 *    grows by 4 (second order);
 *  - C3a (MODELS.md §2.2, D = 2 pi r, 100 x 72 cells) at 10T: moments of split at T/96
 *    against the spline's at T/12 (each within 0.2% of its own step limit, docs/NDIM.md
 *    §11): means within 1e-3, (co)variances within 0.5%; the periodic steady state by
 *    Anderson acceleration on split's own steps against 40 periods of stepping (1e-5);
 *  - the bits do not depend on the thread count;
 *  - the rattle model is refused with a message naming the schemes that serve it.
 * About 5 s of CPU (the spline's 12 planned phases take half of it). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/grid.h"
#include "gearpi/nd_ou.h"
#include "gearpi/pi.h"
#include "gearpi/steady.h"
#include "pi/split/split_engine.h"
#include "pi/split/split_spline.h"
#include "testutil.h"

static const double two_pi = 6.283185307179586476925286766559;

static void test_kick(void) {
    gp_model m = {0};
    m.type = GP_MODEL_PIECEWISE;
    m.alpha = 0.1, m.f0 = 0.4, m.f1 = 0.1, m.omega = 0.85;
    m.kappa1 = 1.2, m.kappa2 = 0.8, m.duty = 0.5;
    gp_nd_pair_kick k;
    gp_error err;
    CHECK(gp_nd_pair_kick_init(&k, &m, -1.8, 3.2, &err) == GP_OK);
    CHECK_CLOSE(k.c, 0.1, 1e-15);
    double T = two_pi / m.omega, sw = 0.5 * T; /* the switch kappa1 -> kappa2 */
    double xs[3] = {1.7, 0.3, -1.4};          /* drive contact, gap, back contact */
    for (int i = 0; i < 3; i++) {
        double x = xs[i], g = x > 1.0 ? x - 1.0 : (x < -1.0 ? x + 1.0 : 0.0);
        double t0 = sw - 0.03, t1 = sw + 0.05, z[1] = {x};
        double exact = m.f0 * (t1 - t0) + m.f1 * (sin(m.omega * t1) - sin(m.omega * t0)) / m.omega -
                       g * (m.kappa1 * (sw - t0) + m.kappa2 * (t1 - sw));
        CHECK_CLOSE(gp_nd_pair_kick_v(z, t0, t1, &k), exact, 1e-15);
    }
    gp_model s = {0};
    s.type = GP_MODEL_SMOOTH;
    s.omega = 1.3, s.zeta = 0.05, s.eps = 0.2, s.a0 = 0.1, s.a1 = 1.0, s.a3 = 0.3;
    s.f0 = 0.2, s.f1 = 0.15;
    CHECK(gp_nd_pair_kick_init(&k, &s, -2.0, 2.0, &err) == GP_OK);
    CHECK_CLOSE(k.c, 0.1, 1e-15);
    double x = 0.7, z[1] = {x}, g = s.a0 + s.a1 * x + s.a3 * x * x * x, t0 = 0.4, t1 = 0.65;
    double sn = (sin(s.omega * t1) - sin(s.omega * t0)) / s.omega;
    CHECK_CLOSE(gp_nd_pair_kick_v(z, t0, t1, &k), s.f0 * (t1 - t0) + s.f1 * sn - g * (t1 - t0 + s.eps * sn),
                1e-15);
}

static gp_pi *engine(const gp_pi_problem *pb, const char *scheme, double dt, int threads) {
    gp_pi_opts o;
    gp_pi_opts_default(&o);
    snprintf(o.scheme, sizeof o.scheme, "%s", scheme);
    o.dt = dt;
    o.threads = threads;
    gp_pi *pi = NULL;
    gp_error err;
    if (gp_pi_create(&pi, pb, &o, 0.0, &err) != GP_OK) {
        fprintf(stderr, "%s\n", err.message);
        return NULL;
    }
    return pi;
}

static int steps(gp_pi *pi, long n) {
    gp_error err;
    for (long k = 0; k < n; k++)
        if (gp_pi_step(pi, &err) != GP_OK) {
            fprintf(stderr, "%s\n", err.message);
            return 0;
        }
    return 1;
}

static void test_oscillator(void) {
    gp_pi_problem pb;
    memset(&pb, 0, sizeof pb);
    pb.model.type = GP_MODEL_SMOOTH;
    pb.model.omega = 1.0, pb.model.zeta = 0.05, pb.model.a1 = 1.0;
    pb.D = 0.0036;
    pb.x_lo = -1.8, pb.x_hi = 3.2, pb.cells_x = 100;
    pb.v_lo = -1.8, pb.v_hi = 1.8, pb.cells_v = 72;
    pb.var_x = 0.01, pb.var_v = 0.03;
    double h = two_pi / 48.0;
    gp_pi *pi = engine(&pb, "split", h, 1);
    CHECK(pi != NULL);
    if (!pi)
        return;
    CHECK(gp_split_passes_of(pi) == 4);
    CHECK(steps(pi, lround(200.0 / h)));
    double mass, mean[2], cov[3], region[3];
    gp_pi_moments(pi, &mass, mean, cov, region);
    double vv = 0.018 / (1.0 - h * h / 4.0);
    printf("oscillator T/48: mass - 1 = %.2e, mean (%.2e, %.2e), var_x %.6f (0.018), var_v %.6f "
           "(%.6f)\n",
           mass - 1.0, mean[0], mean[1], cov[0], cov[2], vv);
    CHECK_CLOSE(mass, 1.0, 1e-8);
    CHECK_CLOSE(mean[0], 0.0, 1e-6);
    CHECK_CLOSE(mean[1], 0.0, 1e-6);
    CHECK_CLOSE(cov[0], 0.018, 1e-4 * 0.018);
    CHECK_CLOSE(cov[2], vv, 1e-4 * vv);
    CHECK(fabs(cov[2] - 0.018) > 30e-4 * 0.018); /* the split's bias is seen */
    CHECK_CLOSE(cov[1], 0.0, 1e-6);
    gp_pi_free(pi);
}

static double duffing_exact(double x, double v) {
    return exp(-2.0 * (0.5 * v * v - 0.5 * x * x + x * x * x * x / 16.0));
}

/* L1 of the split's stationary Duffing density (81 x 81, t = 22.5) at step dt; *mass: its
 * mass at the end relative to the start's, *worst the largest deviation over the run. */
static double duffing_l1(double dt, int threads, double *mass, double *worst, double **keep) {
    gp_pi_problem pb;
    memset(&pb, 0, sizeof pb);
    pb.model.type = GP_MODEL_SMOOTH;
    pb.model.omega = 1.0, pb.model.zeta = 0.5, pb.model.a1 = -1.0, pb.model.a3 = 0.25;
    pb.D = 1.0;
    pb.x_lo = pb.v_lo = -4.0, pb.x_hi = pb.v_hi = 4.0, pb.cells_x = pb.cells_v = 80;
    pb.var_x = 1.0, pb.var_v = 0.5;
    gp_pi *pi = engine(&pb, "split", dt, threads);
    if (!pi)
        return NAN;
    int n = gp_pi_n_points(pi);
    const double *w = gp_pi_points_w(pi);
    double m0 = 0.0;
    for (int i = 0; i < n; i++)
        m0 += w[i] * gp_pi_density(pi)[i];
    *worst = 0.0;
    long ns = lround(22.5 / dt);
    for (long k = 0; k < ns; k++) {
        if (!steps(pi, 1))
            return NAN;
        double m = 0.0;
        for (int i = 0; i < n; i++)
            m += w[i] * gp_pi_density(pi)[i];
        *worst = fmax(*worst, fabs(m / m0 - 1.0));
        *mass = m / m0;
    }
    const gp_nd_grid *g = gp_split_grid_of(pi);
    double *c = malloc(sizeof(double) * (size_t)gp_split_coefficient_count(g));
    gp_split_coefficients(g, gp_pi_density(pi), c);
    double gx[10], gw[10], Z = 0.0;
    gp_gauss_legendre(10, gx, gw, NULL);
    for (int i = 0; i < 400; i++)
        for (int a = 0; a < 10; a++) {
            double x = -4.0 + (i + 0.5) * 0.02 + 0.01 * gx[a];
            Z += 0.01 * gw[a] * exp(x * x - x * x * x * x / 8.0);
        }
    Z *= sqrt(3.14159265358979323846) * erf(4.0);
    double mass_box = *mass * m0, g4[4], w4[4], hc = 0.1, l1 = 0.0;
    gp_gauss_legendre(4, g4, w4, NULL);
    for (int i = 0; i < 80; i++)
        for (int a = 0; a < 4; a++)
            for (int j = 0; j < 80; j++)
                for (int b = 0; b < 4; b++) {
                    double x = -4.0 + (i + 0.5) * hc + 0.5 * hc * g4[a];
                    double v = -4.0 + (j + 0.5) * hc + 0.5 * hc * g4[b];
                    l1 += 0.25 * hc * hc * w4[a] * w4[b] *
                          fabs(gp_split_value(g, c, x, v) / mass_box - duffing_exact(x, v) / Z);
                }
    free(c);
    if (keep) {
        *keep = malloc(sizeof(double) * (size_t)n);
        memcpy(*keep, gp_pi_density(pi), sizeof(double) * (size_t)n);
    }
    gp_pi_free(pi);
    return l1;
}

static void test_duffing(void) {
    double mass, worst, mass2, worst2;
    double l1 = duffing_l1(0.01125, 1, &mass, &worst, NULL);
    double l2 = duffing_l1(0.0225, 1, &mass2, &worst2, NULL);
    printf("Duffing 81 x 81, t = 22.5: dt 0.01125: L1 %.3e, mass - 1 %.2e (worst %.2e); dt 0.0225: "
           "L1 %.3e (ratio %.2f)\n",
           l1, mass - 1.0, worst, l2, l2 / l1);
    CHECK(l1 <= 4e-5);
    CHECK(worst <= 1e-4);
    CHECK(l2 / l1 > 3.5 && l2 / l1 < 4.5);
}

static void test_threads(void) {
    double mass, worst, *p1 = NULL, *p2 = NULL;
    duffing_l1(0.45, 1, &mass, &worst, &p1);
    duffing_l1(0.45, 2, &mass, &worst, &p2);
    CHECK(p1 && p2 && memcmp(p1, p2, sizeof(double) * 81 * 81) == 0);
    free(p1);
    free(p2);
}

static gp_pi_problem c3a(void) {
    gp_pi_problem pb;
    memset(&pb, 0, sizeof pb);
    gp_model *m = &pb.model;
    m->type = GP_MODEL_PIECEWISE;
    m->alpha = 0.1, m->f0 = 0.4, m->f1 = 0.1, m->omega = 0.85;
    m->kappa1 = 1.2, m->kappa2 = 0.8, m->duty = 0.5;
    pb.D = two_pi * 0.0009;
    pb.x_lo = -1.8, pb.x_hi = 3.2, pb.cells_x = 100;
    pb.v_lo = -1.8, pb.v_hi = 1.8, pb.cells_v = 72;
    pb.mean_x = 1.1, pb.var_x = 0.04, pb.var_v = 0.04;
    return pb;
}

static void test_c3a(void) {
    gp_pi_problem pb = c3a();
    double T = two_pi / pb.model.omega;
    gp_pi *a = engine(&pb, "split", T / 96.0, 0), *b = engine(&pb, "spline", T / 12.0, 0);
    CHECK(a && b);
    if (!a || !b)
        return;
    CHECK(steps(a, 960) && steps(b, 120));
    double ma, mb, ea[2], eb[2], ca[3], cb[3], ra[3], rb[3];
    gp_pi_moments(a, &ma, ea, ca, ra);
    gp_pi_moments(b, &mb, eb, cb, rb);
    printf("C3a 10T: split T/96 mass %.9f mean (%.5f, %.5f) cov (%.5f, %.5f, %.5f); spline T/12 "
           "mass %.9f mean (%.5f, %.5f) cov (%.5f, %.5f, %.5f)\n",
           ma, ea[0], ea[1], ca[0], ca[1], ca[2], mb, eb[0], eb[1], cb[0], cb[1], cb[2]);
    CHECK_CLOSE(ma, 1.0, 1e-5); /* the box edge at x = 3.2 is 4.2 sd from the mean */
    CHECK_CLOSE(ea[0], eb[0], 1e-3);
    CHECK_CLOSE(ea[1], eb[1], 1e-3);
    for (int k = 0; k < 3; k++)
        CHECK_CLOSE(ca[k], cb[k], 5e-3 * fabs(cb[k]));
    gp_pi_free(b);
    /* the periodic steady state (Anderson acceleration on split's steps) against 40T */
    gp_pi *s = engine(&pb, "split", T / 24.0, 0);
    gp_steady_opts so;
    gp_steady_opts_default(&so);
    gp_steady_info info;
    gp_error err;
    CHECK(gp_pi_steady(s, &so, &info, &err) == GP_OK);
    CHECK(info.accelerated == 1);
    gp_pi *r = engine(&pb, "split", T / 24.0, 0);
    CHECK(steps(r, 40 * 24));
    double ms, es[2], cs[3], mr, er[2], cr[3];
    gp_pi_moments(s, &ms, es, cs, ra);
    gp_pi_moments(r, &mr, er, cr, rb);
    printf("C3a steady (%ld applications): var_x %.7f, var_v %.7f; 40T: %.7f, %.7f\n",
           info.applications, cs[0], cs[2], cr[0], cr[2]);
    CHECK_CLOSE(es[0], er[0], 1e-5);
    CHECK_CLOSE(cs[0], cr[0], 1e-5 * cr[0]);
    CHECK_CLOSE(cs[2], cr[2], 1e-5 * cr[2]);
    gp_pi_free(s);
    gp_pi_free(r);
    gp_pi_free(a);
}

static void test_rattle(void) {
    gp_pi_problem pb;
    memset(&pb, 0, sizeof pb);
    pb.model.type = GP_MODEL_RATTLE;
    pb.model.omega = 1.0, pb.model.alpha = 0.05, pb.model.f0 = 0.1, pb.model.f1 = 0.3;
    pb.model.restitution = 0.9;
    pb.D = 0.005;
    pb.x_lo = -1.0, pb.x_hi = 1.0, pb.cells_x = 40;
    pb.v_lo = -1.5, pb.v_hi = 1.5, pb.cells_v = 60;
    pb.mean_v = 0.5, pb.var_x = 0.01, pb.var_v = 0.01;
    gp_pi_opts o;
    gp_pi_opts_default(&o);
    snprintf(o.scheme, sizeof o.scheme, "split");
    o.dt = two_pi / 100.0;
    gp_pi *pi = NULL;
    gp_error err;
    CHECK(gp_pi_create(&pi, &pb, &o, 0.0, &err) == GP_ERR_UNSUPPORTED);
    printf("rattle: %s\n", err.message);
    CHECK(strstr(err.message, "walls") && strstr(err.message, "spline") &&
          strstr(err.message, "degenerate"));
    CHECK(pi == NULL);
}

int main(void) {
    test_kick();
    test_oscillator();
    test_duffing();
    test_threads();
    test_c3a();
    test_rattle();
    return gp_test_finish("test_split");
}
