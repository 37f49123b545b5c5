/* The mean rates per mesh over the window (t - W, t] (gearpi/nd_reliability.h: the
 * trapezoid rule over the PI's steps, as a weighted sum of the (x_i, v_i) marginals; the run
 * loop of nd_run.h), against closed forms and the Monte Carlo's counts:
 *  - a stationary Gaussian: the window mean of the same density at every step is its
 *    instantaneous rate (to rounding, 1e-13 relative);
 *  - the linear oscillator x'' + c x' + x = xi started off-stationary, whose density is a
 *    Gaussian with the mean and covariance of the moment equations (integrated to 1e-12 by
 *    RK4 at a tiny step) at every t, built on the grid at the steps of the window: the
 *    trapezoid mean of Rice's rate against the exact mean of the closed-form rate over the
 *    window (Gauss-Legendre, 1e-13), at h = W/8 and W/16 (the rate rises from 0.10 to
 *    0.94 and falls to 0.43 in the window). The trapezoid's error is
 *    (h^2 / 12) [r'(t) - r'(t - W)] / W + O(h^4): the measured error must be that within 5%
 *    (plus the grid's 1e-6 of the rate; measured: within 0.3%) and fall by 4 (3.6 .. 4.4)
 *    from h to h/2 (measured 3.997);
 *  - C6 (docs/MODELS.md §8.2) on a small grid to 2T, W = T/8 (the rates change several-fold
 *    within it): the run's window rates equal the trapezoid of the instantaneous rates of a
 *    run with outputs at every step of the window (1e-12 relative: the same densities); the
 *    window rates against the Monte Carlo's counts in the same window (4e4 samples, T/128)
 *    within 3 standard errors plus the PI's discretisation error, estimated as the change
 *    from h = T/32 to T/64 plus that from the small grid to one 1.5 times finer; and the
 *    instantaneous rate at t is outside that band (the check can fail).
 * About 2 s of CPU on one thread. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/case.h"
#include "gearpi/case_file.h"
#include "gearpi/mc_nd.h"
#include "gearpi/model.h"
#include "gearpi/nd.h"
#include "gearpi/nd_reliability.h"
#include "gearpi/nd_run.h"
#include "gearpi/quadrature.h"
#include "testutil.h"

#define PI_ 3.141592653589793238462643383279

static double phi(double z) { return exp(-0.5 * z * z) / sqrt(2 * PI_); }
static double Phi(double z) { return 0.5 * erfc(-z / sqrt(2.0)); }

/* ---- the linear oscillator: moments and Rice's rates in closed form ---- */

static const double C_ = 0.1, D_ = 0.02; /* x'' + c x' + x = xi, E xi xi = D delta */

/* d/dt of (mx, mv, sxx, sxv, svv). */
static void moment_rhs(const double y[5], double f[5]) {
    f[0] = y[1];
    f[1] = -y[0] - C_ * y[1];
    f[2] = 2 * y[3];
    f[3] = y[4] - y[2] - C_ * y[3];
    f[4] = -2 * y[3] - 2 * C_ * y[4] + D_;
}

/* The moments at t from y0 at 0 (RK4, steps of at most 1e-3). */
static void moments_at(const double y0[5], double t, double y[5]) {
    memcpy(y, y0, 5 * sizeof *y);
    long n = (long)ceil(t / 1e-3);
    double h = n > 0 ? t / (double)n : 0;
    for (long k = 0; k < n; k++) {
        double k1[5], k2[5], k3[5], k4[5], z[5];
        moment_rhs(y, k1);
        for (int i = 0; i < 5; i++)
            z[i] = y[i] + 0.5 * h * k1[i];
        moment_rhs(z, k2);
        for (int i = 0; i < 5; i++)
            z[i] = y[i] + 0.5 * h * k2[i];
        moment_rhs(z, k3);
        for (int i = 0; i < 5; i++)
            z[i] = y[i] + h * k3[i];
        moment_rhs(z, k4);
        for (int i = 0; i < 5; i++)
            y[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    }
}

/* Rice's up-crossing rate of x = 1 of the Gaussian with moments y (the re-contact rate). */
static double rice_up(const double y[5]) {
    double sx = sqrt(y[2]), sv = sqrt(y[4]), rho = y[3] / (sx * sv);
    double px = phi((1 - y[0]) / sx) / sx;
    double mu = y[1] + rho * sv * (1 - y[0]) / sx, s = sv * sqrt(1 - rho * rho);
    return px * (s * phi(mu / s) + mu * Phi(mu / s));
}

static double rate_at(const double y0[5], double t) {
    double y[5];
    moments_at(y0, t, y);
    return rice_up(y);
}

/* The exact mean of the rate over [t - w, t]: 16 panels of 8-point Gauss-Legendre. */
static double exact_mean(const double y0[5], double t, double w) {
    double x[8], g[8];
    gp_error err;
    CHECK(gp_gauss_legendre(8, x, g, &err) == GP_OK);
    double s = 0, a = t - w, hp = w / 16;
    for (int p = 0; p < 16; p++)
        for (int j = 0; j < 8; j++)
            s += 0.5 * hp * g[j] * rate_at(y0, a + (p + 0.5) * hp + 0.5 * hp * x[j]);
    return s / w;
}

/* A 2-D result on the grid g with the one mesh (x, v). */
static void pair_result(const gp_nd_grid *g, gp_nd_result *r) {
    const char *names[2] = {"x", "v"};
    gp_error err;
    CHECK(gp_nd_result_init(r, 2, g->n, g->lo, g->hi, names, 1, 0, 0, &err) == GP_OK);
    gp_nd_mesh m;
    memset(&m, 0, sizeof m);
    snprintf(m.name, sizeof m.name, "mesh");
    m.x_axis = 0;
    m.v_axis = 1;
    m.coast = 1.0;
    CHECK(gp_nd_result_alloc_meshes(r, 1, &m, &err) == GP_OK);
}

/* The trapezoid mean of the re-contact rate over the n steps of [t - w, t], from Gaussians
 * with the exact moments built on g; into *inst the instantaneous rate at t (Rice on the
 * grid's density). */
static double trapezoid(const gp_nd_grid *g, const double y0[5], double t, double w, long n,
                        double *inst) {
    gp_nd_result r;
    pair_result(g, &r);
    gp_nd_rate_window acc;
    gp_error err;
    CHECK(gp_nd_rate_window_init(&acc, &r, &err) == GP_OK);
    double *p = gp_nd_alloc(g, &err);
    for (long k = 0; k <= n; k++) {
        double y[5];
        moments_at(y0, t - w + (double)k * w / (double)n, y);
        double mean[2] = {y[0], y[1]}, cov[4] = {y[2], y[3], y[3], y[4]};
        CHECK(gp_nd_gaussian(g, mean, cov, p, 1, &err) == GP_OK);
        CHECK(gp_nd_rate_window_add(&acc, g, p, gp_nd_trapezoid_weight(k, n), 1, &err) ==
              GP_OK);
        if (k == n) { /* the instant at t, by the frame's route */
            gp_nd_frame *f = &r.frames[0];
            f->t = t;
            CHECK(gp_nd_marginal1(g, p, 0, f->marginal1 + r.m1_offset[0], 1, &err) == GP_OK);
            CHECK(gp_nd_marginal1(g, p, 1, f->marginal1 + r.m1_offset[1], 1, &err) == GP_OK);
            CHECK(gp_nd_marginal2(g, p, 0, 1, f->marginal2, 1, &err) == GP_OK);
            CHECK(gp_nd_result_reliability(&r, &err) == GP_OK);
            *inst = f->mesh_rel[0].rel.rate_recontact;
        }
    }
    CHECK_CLOSE(acc.weight, 1.0, 1e-14);
    CHECK(gp_nd_rate_window_rates(&acc, &r, &r.frames[0], &err) == GP_OK);
    double out = r.frames[0].mesh_rel[0].win.rate_recontact;
    gp_nd_free(p);
    gp_nd_rate_window_free(&acc);
    gp_nd_result_free(&r);
    return out;
}

static void test_stationary(void) {
    const double s2 = D_ / (2 * C_); /* sigma_x^2 = sigma_v^2 */
    int n[2] = {64, 64};
    double lo[2] = {-8 * sqrt(s2), -8 * sqrt(s2)}, hi[2] = {8 * sqrt(s2), 8 * sqrt(s2)};
    gp_nd_grid g;
    gp_error err;
    CHECK(gp_nd_grid_init(&g, 2, lo, hi, n, &err) == GP_OK);
    const double y0[5] = {0, 0, s2, 0, s2};
    double inst, mean = trapezoid(&g, y0, 5.0, 1.0, 4, &inst);
    printf("stationary: window mean %.15g, instant %.15g, exact %.15g\n", mean, inst,
           rice_up(y0));
    CHECK(inst > 0);
    CHECK_CLOSE(mean, inst, 1e-13 * inst);
    CHECK_CLOSE(inst, rice_up(y0), 1e-5 * inst);
}

static void test_oscillator(void) {
    /* from (1.6, 0), sd 0.3 (the stationary 0.32): the mean swings down and back up
     * through x = 1, the re-contact rate a pulse of width about 1 around t = 5.6 */
    const double y0[5] = {1.6, 0.0, 0.09, 0.0, 0.09};
    const double t = 6.0, w = 1.0; /* the rate rises from 0.10 to 0.94 and falls to 0.43 */
    int n[2] = {120, 120};
    double lo[2] = {-1.0, -1.6}, hi[2] = {2.6, 3.6};
    gp_nd_grid g;
    gp_error err;
    CHECK(gp_nd_grid_init(&g, 2, lo, hi, n, &err) == GP_OK);
    double exact = exact_mean(y0, t, w), inst;
    double e1 = 1e-6; /* the derivative's step */
    double dr = ((rate_at(y0, t + e1) - rate_at(y0, t - e1)) -
                 (rate_at(y0, t - w + e1) - rate_at(y0, t - w - e1))) / (2 * e1);
    double err_h[2];
    for (int q = 0; q < 2; q++) {
        long steps = 8L << q;
        double h = w / (double)steps;
        double tr = trapezoid(&g, y0, t, w, steps, &inst);
        double predicted = (h * h / 12) * dr / w; /* Euler-Maclaurin */
        err_h[q] = tr - exact;
        printf("oscillator: W = %g, h = W/%ld: trapezoid %.9g, exact mean %.9g, error %.4g, "
               "predicted %.4g (%.2g off); the instant at t %.6g\n", w, steps, tr, exact,
               err_h[q], predicted, fabs(err_h[q] / predicted - 1), inst);
        CHECK(fabs(err_h[q] - predicted) < 0.05 * fabs(predicted) + 1e-6 * exact);
        CHECK(fabs(inst - exact) > 20 * fabs(err_h[q])); /* the window mean is not the instant */
    }
    double ratio = err_h[0] / err_h[1];
    printf("  error ratio h / (h/2): %.3f\n", ratio);
    CHECK(ratio > 3.6 && ratio < 4.4);
}

/* ---- C6 on a small grid against the Monte Carlo ---- */

static const char *c6_text(char *buf, size_t n, int fine, const char *dt, const char *outputs) {
    snprintf(buf, n,
             "[model]\ntype = piecewise\nalpha = 0.1\nf0 = 0.4\nf1 = 0.1\nomega = 0.85\n"
             "kappa1 = 1.2\nkappa2 = 0.8\nduty = 0.5\n[noise]\nS0 = 0.0009\ntype = ou\n"
             "lambda = 0.5\n[initial]\nmean = 1.1, 0, 0\nvar = 0.04, 0.04, 0.0014137167\n"
             "[grid]\nx = -1.4, 3.6, %d\nv = -2.3, 2.4, %d\neta = -0.27, 0.27, %d\n[time]\n"
             "dt = %s\nend = 2T\noutput = %s\n[mc]\ndt = T/128\nsamples = 40000\nseed = 5\n"
             "rate_window = T/8\n",
             fine ? 60 : 40, fine ? 72 : 48, fine ? 18 : 12, dt, outputs);
    return buf;
}

static void c6_run(int fine, const char *dt, const char *outputs, gp_nd_result *r) {
    char text[2048];
    gp_case cs;
    gp_error err;
    CHECK(gp_case_parse(c6_text(text, sizeof text, fine, dt, outputs), "c6.ini", 0, NULL, &cs,
                        &err) == GP_OK);
    gp_nd_problem pb;
    CHECK(gp_case_nd_pi_setup(&cs, &pb, &err) == GP_OK);
    pb.threads = 1;
    CHECK(gp_nd_run(&pb, NULL, r, &err) == GP_OK);
    gp_case_free(&cs);
}

static void test_c6(void) {
    gp_nd_result a, steps, b, c, m;
    c6_run(0, "T/64", "2T", &a);
    /* outputs at the 9 steps of the window (1.875T .. 2T at T/64), each with its own window
     * cut at the previous output: instantaneous rates at every step of a's window */
    c6_run(0, "T/64", "1.875T, 1.890625T, 1.90625T, 1.921875T, 1.9375T, 1.953125T, 1.96875T, "
                      "1.984375T, 2T", &steps);
    CHECK(a.n_frames == 1 && steps.n_frames == 9);
    const double T = 2 * PI_ / 0.85; /* omega = 0.85 */
    CHECK_CLOSE(a.rate_window, T / 8, 1e-12 * T);
    double hand = 0;
    for (int k = 0; k < 9; k++)
        hand += gp_nd_trapezoid_weight(k, 8) * steps.frames[k].mesh_rel[0].rel.rate_recontact;
    const gp_nd_mesh_rel *qa = &a.frames[0].mesh_rel[0];
    printf("C6 at 2T, W = T/8: window re-contact %.12g, by hand from the steps %.12g; "
           "instant %.6g\n", qa->win.rate_recontact, hand, qa->rel.rate_recontact);
    CHECK_CLOSE(qa->win.rate_recontact, hand, 1e-12 * hand);
    CHECK(!memcmp(&qa->rel, &steps.frames[8].mesh_rel[0].rel, sizeof qa->rel));
    /* an output's window is cut at the previous output: one step here */
    const gp_nd_mesh_rel *s1 = &steps.frames[1].mesh_rel[0], *s0 = &steps.frames[0].mesh_rel[0];
    CHECK_CLOSE(s1->win.rate_recontact, 0.5 * (s0->rel.rate_recontact + s1->rel.rate_recontact),
                1e-12 * s1->rel.rate_recontact);

    c6_run(0, "T/32", "2T", &b);
    c6_run(1, "T/64", "2T", &c);
    char text[2048];
    gp_case cs;
    gp_error err;
    CHECK(gp_case_parse(c6_text(text, sizeof text, 0, "T/64", "2T"), "c6.ini", 0, NULL, &cs,
                        &err) == GP_OK);
    gp_mc_nd_problem mp;
    CHECK(gp_case_nd_mc_setup(&cs, &mp, &err) == GP_OK);
    mp.threads = 1;
    CHECK(gp_mc_nd_run(&mp, NULL, &m, &err) == GP_OK);
    gp_case_free(&cs);
    CHECK_CLOSE(m.rate_window, T / 8, 1e-12 * T);
    const gp_nd_mesh_rel *qb = &b.frames[0].mesh_rel[0], *qc = &c.frames[0].mesh_rel[0];
    const gp_nd_mesh_rel *qm = &m.frames[0].mesh_rel[0];
    double pi = qa->win.rate_recontact;
    double disc = fabs(pi - qb->win.rate_recontact) + fabs(pi - qc->win.rate_recontact);
    double se = qm->win_se.rate_recontact, tol = 3 * se + disc;
    printf("  PI %.5g (T/32 %.5g, finer grid %.5g: discretisation %.2g) against MC %.5g +- "
           "%.2g: z = %.2f, tolerance %.3g; the instant %.5g is %.1f tolerances off\n", pi,
           qb->win.rate_recontact, qc->win.rate_recontact, disc, qm->win.rate_recontact, se,
           (qm->win.rate_recontact - pi) / se, tol, qa->rel.rate_recontact,
           fabs(qa->rel.rate_recontact - qm->win.rate_recontact) / tol);
    CHECK(se > 0 && qm->win.rate_recontact == qm->rel.rate_recontact);
    CHECK(fabs(qm->win.rate_recontact - pi) < tol);
    CHECK(fabs(qa->rel.rate_recontact - qm->win.rate_recontact) > tol);
    gp_nd_result_free(&a);
    gp_nd_result_free(&steps);
    gp_nd_result_free(&b);
    gp_nd_result_free(&c);
    gp_nd_result_free(&m);
}

int main(void) {
    test_stationary();
    test_oscillator();
    test_c6();
    return gp_test_finish("test_nd_rate_window");
}
