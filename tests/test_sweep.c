/* Tests of the sweep library (sweep.h):
 *  - spec parsing: ranges and lists give the values a + i step exactly, bad specs are
 *    refused with a reason; the [sweep] section is split off a case text without moving
 *    the other lines; the case of a point has the value applied (and times in periods
 *    follow the swept period);
 *  - peaks: a mixture of two equal Gaussians (sd s) at distance d is bimodal if and only if
 *    d > 2 s (a classical property of the normal mixture), so d = 3 s gives 2 peaks and
 *    d = 1.6 s gives 1; a plateau counts once; the threshold leaves out a small peak;
 *  - mass near: an isotropic Gaussian has 1 - exp(-r^2 / 2 s^2) within r of its centre;
 *    the midpoint sum on a grid of spacing h errs by at most the probability of the
 *    annulus r +- h / sqrt 2 (the cells the circle cuts), which is the tolerance;
 *  - mesh force: the dead zone and the square-wave stiffness, the mean at a switch;
 *  - the record of one point against the exact periodic steady state of a linear
 *    oscillator x'' + 2 zeta x' + x = f0 + f1 cos wt + xi (smooth model with a1 = 1,
 *    a0 = a3 = eps = 0): E x = f0 + A cos(w t - phi), Var x = D / (4 zeta),
 *    Var v = D / (4 zeta), cov = 0 (Lyapunov equation), hence the period averages, the
 *    region probabilities (normal tails) and Rice's up-crossing rate of x = 1,
 *    nu+ = phi_x(1) E[v+] with v ~ N(m', Var v); both by stepping and by the steady state
 *    (whose |lambda_2| is exp(-zeta T));
 *  - the deterministic branches of C3 around Omega = 0.75 (MODELS.md §2.2: two coexisting
 *    periodic solutions): every periodic branch state returns onto itself after p T under
 *    the flow (an independent integration), and both directions see both solutions;
 *  - the sweep file: write, read back bit for bit, identity check. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "gearpi/sweep.h"
#include "gearpi/sweep_case.h"
#include "testutil.h"

#define TWO_PI 6.28318530717958647692

static void test_values(void) {
    gp_error err;
    double *v = NULL;
    int n = 0;
    CHECK(gp_sweep_parse_values("0.5:1.5:0.25", &v, &n, &err) == GP_OK);
    CHECK(n == 5);
    for (int i = 0; i < n && v; i++)
        CHECK(v[i] == 0.5 + i * 0.25);
    free(v);
    CHECK(gp_sweep_parse_values("0.5:1.5:0.01", &v, &n, &err) == GP_OK);
    CHECK(n == 101); /* the end is kept despite rounding of (b - a) / step */
    CHECK(v && v[100] == 0.5 + 100 * 0.01);
    free(v);
    CHECK(gp_sweep_parse_values("1:0:-0.5", &v, &n, &err) == GP_OK);
    CHECK(n == 3 && v && v[2] == 0.0);
    free(v);
    CHECK(gp_sweep_parse_values(" 0.5, 0.75 ,1e0", &v, &n, &err) == GP_OK);
    CHECK(n == 3 && v && v[0] == 0.5 && v[1] == 0.75 && v[2] == 1.0);
    free(v);
    const char *bad[] = {"1:2", "1:2:0", "1:2:-1", "0.5,x", "", "1:2:3:4", "0.5,,1", "nan"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        v = NULL;
        gp_error_clear(&err);
        gp_status st = gp_sweep_parse_values(bad[i], &v, &n, &err);
        CHECK(st == GP_ERR_CASE);
        CHECK(err.message[0] != '\0');
        CHECK(v == NULL);
    }
}

static void test_spec(void) {
    gp_sweep_spec s;
    gp_sweep_spec_default(&s);
    gp_error err;
    CHECK(gp_sweep_spec_check(&s, &err) == GP_ERR_CASE); /* no parameter */
    CHECK(gp_sweep_spec_set(&s, "param", "omega", &err) == GP_ERR_CASE);
    CHECK(gp_sweep_spec_set(&s, "param", "sweep.values", &err) == GP_ERR_CASE);
    CHECK(gp_sweep_spec_set(&s, "colour", "red", &err) == GP_ERR_CASE);
    CHECK(strstr(err.message, "unknown") != NULL);
    CHECK(gp_sweep_spec_set(&s, "method", "guess", &err) == GP_ERR_CASE);
    CHECK(gp_sweep_spec_set(&s, "search", "10", &err) == GP_ERR_CASE);
    CHECK(gp_sweep_spec_set(&s, "PARAM", "Model.Omega", &err) == GP_OK);
    CHECK(!strcmp(s.param[0], "model.omega"));
    CHECK(gp_sweep_spec_check(&s, &err) == GP_ERR_CASE); /* no values */
    CHECK(gp_sweep_spec_set(&s, "values", "0.6, 0.7", &err) == GP_OK);
    CHECK(gp_sweep_spec_check(&s, &err) == GP_OK);
    CHECK(gp_sweep_spec_set(&s, "param2", "model.omega", &err) == GP_OK);
    CHECK(gp_sweep_spec_set(&s, "values2", "0.1:0.3:0.1", &err) == GP_OK);
    CHECK(gp_sweep_spec_check(&s, &err) == GP_ERR_CASE); /* the same key twice */
    CHECK(gp_sweep_spec_set(&s, "param2", "noise.s0", &err) == GP_OK);
    CHECK(gp_sweep_spec_check(&s, &err) == GP_OK);
    CHECK(gp_sweep_n_points(&s) == 6);
    double v[2];
    gp_sweep_point_values(&s, 4, v); /* index = i2 * n1 + i1: i1 = 0, i2 = 2 */
    CHECK(v[0] == 0.6 && v[1] == 0.1 + 2 * 0.1);
    /* the canonical options read back into the same text */
    char *t = gp_sweep_spec_format(&s);
    CHECK(t && strstr(t, "param2 = noise.s0\n"));
    free(t);
    gp_sweep_spec_free(&s);
}

static const char *case_text =
    "; a test case\n"
    "[model]\ntype = piecewise\nalpha = 0.1\nf0 = 0.4\nf1 = 0.1\nomega = 0.75\n"
    "kappa1 = 1.2\nkappa2 = 0.8\nduty = 0.5\n"
    "[sweep]\nparam = model.omega ; the mesh frequency\nvalues = 0.7:0.8:0.05\n# comment\n"
    "[noise]\nS0 = 0.0004\n[initial]\nmean = 1.1, 0\nvar = 0.04, 0.04\n"
    "[grid]\nx = -1.8, 3.2, 25\nv = -1.8, 1.8, 18\npoints = 2\n"
    "[time]\ndt = T/12\nend = 30T\noutput = 30T\n[pi]\nscheme = closed-form\n";

static int count_lines(const char *s) {
    int n = 0;
    for (; *s; s++)
        n += *s == '\n';
    return n;
}

static void test_split_and_case(void) {
    gp_sweep_spec s;
    gp_sweep_spec_default(&s);
    gp_error err;
    gp_error_clear(&err);
    char *rest = NULL;
    CHECK(gp_sweep_split_text(case_text, "t.ini", &s, &rest, &err) == GP_OK);
    if (!rest)
        return;
    CHECK(count_lines(rest) == count_lines(case_text));
    CHECK(strstr(rest, "[sweep]") == NULL && strstr(rest, "values") == NULL);
    CHECK(strstr(rest, "[noise]\nS0 = 0.0004\n") != NULL);
    CHECK(!strcmp(s.param[0], "model.omega") && s.n_values[0] == 3);
    CHECK(gp_sweep_spec_check(&s, &err) == GP_OK);
    gp_sweep_problem pb = {rest, "t.ini", 0, NULL, &s};
    gp_case c;
    CHECK(gp_sweep_point_case(&pb, 2, &c, &err) == GP_OK);
    CHECK(c.model.omega == 0.7 + 2 * 0.05);
    CHECK_CLOSE(c.time.dt, TWO_PI / (0.7 + 2 * 0.05) / 12, 1e-15); /* T/12 of this Omega */
    CHECK_CLOSE(c.time.end, 30 * TWO_PI / (0.7 + 2 * 0.05), 1e-12);
    gp_case_free(&c);
    CHECK(gp_sweep_point_case(&pb, 3, &c, &err) == GP_ERR_INVALID);
    /* a key the case reader refuses is named with the point */
    CHECK(gp_sweep_spec_set(&s, "param", "model.zeta", &err) == GP_OK);
    gp_error_clear(&err);
    CHECK(gp_sweep_point_case(&pb, 0, &c, &err) == GP_ERR_CASE);
    CHECK(strstr(err.message, "sweep point 0") && strstr(err.message, "zeta"));
    free(rest);
    /* bad [sweep] lines name the file and the line */
    const char *bad = "[model]\ntype = rattle\n[sweep]\nparam = model.f0\nvalues = 1:2\n";
    CHECK(gp_sweep_split_text(bad, "b.ini", &s, &rest, &err) == GP_ERR_CASE);
    CHECK(strstr(err.message, "b.ini:5") != NULL);
    gp_sweep_spec_free(&s);
}

/* Two isotropic Gaussians (sd s) at (-d/2, 0) and (d/2, 0) with weights 1 and w, on bins. */
static void mixture(double *p, int nx, int nv, double L, double d, double s, double w) {
    double h = 2 * L / nx, k = 2 * L / nv;
    for (int iv = 0; iv < nv; iv++)
        for (int ix = 0; ix < nx; ix++) {
            double x = -L + (ix + 0.5) * h, v = -L + (iv + 0.5) * k;
            double a = (x + d / 2) * (x + d / 2) + v * v, b = (x - d / 2) * (x - d / 2) + v * v;
            p[iv * nx + ix] = exp(-a / (2 * s * s)) + w * exp(-b / (2 * s * s));
        }
}

static void test_peaks(void) {
    enum { NX = 201, NV = 101 };
    static double p[NX * NV];
    const double s = 0.3, L = 3.0;
    mixture(p, NX, NV, L, 3.0 * s, s, 1.0);
    CHECK(gp_sweep_count_peaks(p, NX, NV, 0.05) == 2);
    mixture(p, NX, NV, L, 1.6 * s, s, 1.0);
    CHECK(gp_sweep_count_peaks(p, NX, NV, 0.05) == 1);
    mixture(p, NX, NV, L, 8.0 * s, s, 0.02); /* a small second peak */
    CHECK(gp_sweep_count_peaks(p, NX, NV, 0.01) == 2);
    CHECK(gp_sweep_count_peaks(p, NX, NV, 0.05) == 1);
    for (int i = 0; i < NX * NV; i++)
        p[i] = 1.0;
    CHECK(gp_sweep_count_peaks(p, NX, NV, 0.05) == 1); /* a plateau counts once */
    for (int i = 0; i < NX * NV; i++)
        p[i] = 0.0;
    CHECK(gp_sweep_count_peaks(p, NX, NV, 0.05) == 0);
}

static void test_mass_near(void) {
    const double s = 0.2, r = 0.25, h = 0.002, L = 1.6;
    const int n1 = (int)(2 * L / h + 0.5), n = n1 * n1;
    double *x = malloc((size_t)n * sizeof *x), *v = malloc((size_t)n * sizeof *v);
    double *w = malloc((size_t)n * sizeof *w), *p = malloc((size_t)n * sizeof *p);
    if (!x || !v || !w || !p) {
        CHECK(0);
        free(x), free(v), free(w), free(p);
        return;
    }
    const double cx = 0.3, cv = -0.1;
    for (int i = 0; i < n1; i++)
        for (int j = 0; j < n1; j++) {
            int k = i * n1 + j;
            x[k] = -L + (j + 0.5) * h;
            v[k] = -L + (i + 0.5) * h;
            w[k] = h * h;
            double q = (x[k] - cx) * (x[k] - cx) + (v[k] - cv) * (v[k] - cv);
            p[k] = exp(-q / (2 * s * s)) / (TWO_PI * s * s);
        }
    gp_state c[2] = {{cx, cv, 0}, {cx, cv, 0}};
    double exact = 1 - exp(-r * r / (2 * s * s));
    /* probability of the annulus of the cells the circle cuts */
    double a = r - h / sqrt(2.0), b = r + h / sqrt(2.0);
    double tol = exp(-a * a / (2 * s * s)) - exp(-b * b / (2 * s * s));
    double got = gp_sweep_mass_near(n, x, v, w, p, c, 1, r);
    CHECK_CLOSE(got, exact, tol);
    CHECK(gp_sweep_mass_near(n, x, v, w, p, c, 2, r) == got); /* counted once */
    /* a disc far away adds at most the probability beyond its nearest distance d = 1.75,
     * exp(-d^2 / 2 s^2) = 2.6e-17 */
    gp_state far[2] = {{cx, cv, 0}, {cx - 2.0, cv, 0}};
    double two = gp_sweep_mass_near(n, x, v, w, p, far, 2, r);
    CHECK(two >= got && two - got <= exp(-1.75 * 1.75 / (2 * s * s)));
    /* two discs that overlap count their union once: less than the sum */
    gp_state pair[2] = {{cx, cv, 0}, {cx + r, cv, 0}};
    double both = gp_sweep_mass_near(n, x, v, w, p, pair, 2, r);
    double alone = gp_sweep_mass_near(n, x, v, w, p, pair + 1, 1, r);
    CHECK(both > got && both < got + alone);
    free(x), free(v), free(w), free(p);
}

static void test_mesh_force(void) {
    gp_model m = {0};
    m.type = GP_MODEL_PIECEWISE;
    m.omega = 0.75;
    m.alpha = 0.1;
    m.kappa1 = 1.2;
    m.kappa2 = 0.8;
    m.duty = 0.5;
    double T = TWO_PI / m.omega;
    CHECK(gp_sweep_mesh_force(&m, 0.1 * T, 0.5) == 0.0);
    CHECK_CLOSE(gp_sweep_mesh_force(&m, 0.1 * T, 1.5), 1.2 * 0.5, 1e-15);
    CHECK_CLOSE(gp_sweep_mesh_force(&m, 0.7 * T, -1.5), 0.8 * -0.5, 1e-15);
    CHECK_CLOSE(gp_sweep_mesh_force(&m, 0.5 * T, 2.0), 1.0 * 1.0, 1e-15); /* the switch */
    CHECK_CLOSE(gp_sweep_mesh_force(&m, 3.0 * T, 2.0), 1.0 * 1.0, 1e-15);
    gp_model sm = {0};
    sm.type = GP_MODEL_SMOOTH;
    sm.omega = 1.1;
    sm.eps = 0.065;
    sm.a0 = 0.9, sm.a1 = 1.1, sm.a3 = -0.2;
    double t = 0.3, x = -0.7;
    CHECK_CLOSE(gp_sweep_mesh_force(&sm, t, x),
                (1 + 0.065 * cos(1.1 * t)) * (0.9 + 1.1 * x - 0.2 * x * x * x), 1e-14);
    gp_model ra = {0};
    ra.type = GP_MODEL_RATTLE;
    CHECK(isnan(gp_sweep_mesh_force(&ra, 0.0, 0.0)));
}

static double phi(double z) { return exp(-0.5 * z * z) / sqrt(TWO_PI); }
static double Phi(double z) { return 0.5 * erfc(-z / sqrt(2.0)); }

/* The record of a linear oscillator's periodic steady state against its exact values. */
static void test_linear_point(void) {
    const double zeta = 0.1, w = 0.5, f0 = 0.2, f1 = 0.3, D = 0.02;
    char text[2048];
    snprintf(text, sizeof text,
             "[model]\ntype = smooth\nzeta = %.17g\neps = 0\nomega = %.17g\nf0 = %.17g\n"
             "f1 = %.17g\na0 = 0\na1 = 1\na3 = 0\n[noise]\nD = %.17g\n"
             "[initial]\nmean = 0.2, 0\nvar = 0.05, 0.05\n"
             "[grid]\nx = -2, 2.4, 48\nv = -1.8, 1.8, 40\npoints = 2\n"
             "[time]\ndt = T/16\nend = 12T\noutput = 12T\n[pi]\nscheme = spline\n",
             zeta, w, f0, f1, D);
    gp_sweep_spec s;
    gp_sweep_spec_default(&s);
    gp_error err;
    gp_error_clear(&err);
    CHECK(gp_sweep_spec_set(&s, "param", "model.f0", &err) == GP_OK);
    CHECK(gp_sweep_spec_set(&s, "values", "0.2", &err) == GP_OK);
    CHECK(gp_sweep_spec_set(&s, "method", "stepping", &err) == GP_OK);
    gp_sweep_problem pb = {text, "linear", 0, NULL, &s};
    gp_case c;
    if (gp_sweep_point_case(&pb, 0, &c, &err) != GP_OK) {
        fprintf(stderr, "linear case: %s\n", err.message);
        CHECK(0);
        gp_sweep_spec_free(&s);
        return;
    }
    gp_sweep_attractors att = {0};
    double rec[GP_SWEEP_REC_COUNT];
    gp_status st = gp_sweep_eval(&c, &s, &att, 0, NULL, rec, NULL, 0, &err);
    CHECK(st == GP_OK);
    if (st != GP_OK)
        fprintf(stderr, "linear point: %s\n", err.message);
    /* exact periodic steady state */
    double A = f1 / hypot(1 - w * w, 2 * zeta * w), ph = atan2(2 * zeta * w, 1 - w * w);
    double var = D / (4 * zeta), sd = sqrt(var), T = TWO_PI / w;
    const int M = 16;
    double p_drive = 0, p_back = 0, up = 0;
    for (int k = 1; k <= M; k++) {
        double t = k * T / M, m = f0 + A * cos(w * t - ph), mv = -A * w * sin(w * t - ph);
        p_drive += 0.5 * erfc((1 - m) / (sqrt(2.0) * sd)) / M;
        p_back += 0.5 * erfc((1 + m) / (sqrt(2.0) * sd)) / M;
        double ev_plus = mv * Phi(mv / sd) + sd * phi(mv / sd); /* E[v+], v ~ N(mv, var) */
        up += phi((1 - m) / sd) / sd * ev_plus / M;
    }
    double rms_x = sqrt(var + 0.5 * A * A), rms_v = sqrt(var + 0.5 * A * A * w * w);
    printf("linear steady state: mean_x %.9g (exact %.9g), rms_x %.9g (%.9g), sd_x %.9g (%.9g), "
           "rms_v %.9g (%.9g)\n  mean_load %.9g (%.9g), rms_load %.9g (%.9g), p_drive %.6g "
           "(%.6g), p_back %.6g (%.6g), rate_recontact %.6g (%.6g), mass %.9f, peaks %g\n",
           rec[GP_SWEEP_MEAN_X], f0, rec[GP_SWEEP_RMS_X], rms_x, rec[GP_SWEEP_SD_X], sd,
           rec[GP_SWEEP_RMS_V], rms_v, rec[GP_SWEEP_MEAN_LOAD], f0, rec[GP_SWEEP_RMS_LOAD],
           rms_x, rec[GP_SWEEP_P_DRIVE], p_drive, rec[GP_SWEEP_P_BACK], p_back,
           rec[GP_SWEEP_RATE_RECONTACT], up, rec[GP_SWEEP_MASS], rec[GP_SWEEP_PEAKS]);
    /* Tolerances: the spline scheme's covariance is that of the Strang-split time
     * discretisation, which differs from the SDE's at second order in dt, and the tails
     * carry the interpolation error of the node grid (48 x 40 cells: spacing 0.41 sd).
     * Measured at dt = T/16: mean 4e-9, sd_x 1.2e-4 and rms_v 1.6e-3 relative, p_drive
     * 6e-4 and p_back 2e-3 relative, the up-crossing rate 2.5 % (the density at x = 1,
     * 3.6 sd out, from the interpolant). Tolerances: 3e-3 on the means, 1e-2 relative on
     * the second moments, 5 % on the tail probabilities, 6 % on the rate. */
    CHECK_CLOSE(rec[GP_SWEEP_MEAN_X], f0, 3e-3);
    CHECK_CLOSE(rec[GP_SWEEP_MEAN_V], 0.0, 3e-3);
    CHECK_CLOSE(rec[GP_SWEEP_SD_X], sd, 1e-2 * sd);
    CHECK_CLOSE(rec[GP_SWEEP_RMS_X], rms_x, 1e-2 * rms_x);
    CHECK_CLOSE(rec[GP_SWEEP_RMS_V], rms_v, 1e-2 * rms_v);
    CHECK_CLOSE(rec[GP_SWEEP_MEAN_LOAD], f0, 3e-3); /* load = a1 x */
    CHECK_CLOSE(rec[GP_SWEEP_RMS_LOAD], rec[GP_SWEEP_RMS_X], 1e-12);
    CHECK_CLOSE(rec[GP_SWEEP_P_DRIVE], p_drive, 0.05 * p_drive);
    CHECK_CLOSE(rec[GP_SWEEP_P_BACK], p_back, 0.05 * p_back + 1e-6);
    CHECK_CLOSE(rec[GP_SWEEP_P_BACK] + rec[GP_SWEEP_P_SEPARATED] + rec[GP_SWEEP_P_DRIVE], 1.0,
                1e-12);
    CHECK_CLOSE(rec[GP_SWEEP_RATE_RECONTACT], up, 0.06 * up);
    CHECK_CLOSE(rec[GP_SWEEP_MASS], 1.0, 1e-4);
    CHECK(rec[GP_SWEEP_PEAKS] == 1);
    CHECK(rec[GP_SWEEP_STEPPED] == 1 && rec[GP_SWEEP_PERIODS] == 12);
    CHECK(rec[GP_SWEEP_N_ATTRACTORS] == 0 && isnan(rec[GP_SWEEP_NEAR]));
    /* the default method: the steady state by Arnoldi (steady.h) gives the same record
     * within the same tolerances, without stepping the transient */
    s.steady = 1;
    /* with the noise-free periodic orbit as the attractor: the probability within 3 sd of
     * its phase-0 state is that of a 2-D Gaussian disc, 1 - exp(-9/2) */
    gp_sweep_attractors one = {1, {{1, {{f0 + A * cos(-ph), -A * w * sin(-ph), 0}}}}};
    s.radius = 3 * sd;
    st = gp_sweep_eval(&c, &s, &one, 0, NULL, rec, NULL, 0, &err);
    CHECK(st == GP_OK);
    printf("  steady state: rms_x %.9g, sd_x %.9g, p_drive %.6g, residual %.3g, |lambda_2| "
           "%.6g (exp(-zeta T) = %.6g), stepped %g\n", rec[GP_SWEEP_RMS_X], rec[GP_SWEEP_SD_X],
           rec[GP_SWEEP_P_DRIVE], rec[GP_SWEEP_RESIDUAL], rec[GP_SWEEP_LAMBDA2],
           exp(-zeta * T), rec[GP_SWEEP_STEPPED]);
    CHECK(rec[GP_SWEEP_STEPPED] == 0);
    CHECK(rec[GP_SWEEP_RESIDUAL] <= 1e-6);
    /* the second eigenvalue of the one-period operator of a linear oscillator: the drift's
     * eigenvalues -zeta +- i w_d over one period, |lambda_2| = exp(-zeta T) (measured to
     * 1e-6 on this grid) */
    CHECK_CLOSE(rec[GP_SWEEP_LAMBDA2], exp(-zeta * T), 1e-3);
    CHECK_CLOSE(rec[GP_SWEEP_MEAN_X], f0, 3e-3);
    CHECK_CLOSE(rec[GP_SWEEP_SD_X], sd, 1e-2 * sd);
    CHECK_CLOSE(rec[GP_SWEEP_RMS_X], rms_x, 1e-2 * rms_x);
    CHECK_CLOSE(rec[GP_SWEEP_P_DRIVE], p_drive, 0.05 * p_drive);
    CHECK_CLOSE(rec[GP_SWEEP_RATE_RECONTACT], up, 0.06 * up);
    printf("  near the orbit: %.6g (exact %.6g)\n", rec[GP_SWEEP_NEAR], 1 - exp(-4.5));
    CHECK(rec[GP_SWEEP_N_ATTRACTORS] == 1);
    CHECK_CLOSE(rec[GP_SWEEP_NEAR], 1 - exp(-4.5), 0.01);
    gp_case_free(&c);
    gp_sweep_spec_free(&s);
}

static void test_branches(void) {
    gp_sweep_spec s;
    gp_sweep_spec_default(&s);
    gp_error err;
    gp_error_clear(&err);
    char *rest = NULL;
    CHECK(gp_sweep_split_text(case_text, "t.ini", &s, &rest, &err) == GP_OK);
    if (!rest)
        return;
    gp_sweep_problem pb = {rest, "t.ini", 0, NULL, &s};
    const int n1 = s.n_values[0], B = GP_SWEEP_MAX_BRANCHES, C = GP_SWEEP_DET_COUNT;
    double *up = calloc((size_t)n1 * B * C, sizeof *up), *down = calloc((size_t)n1 * B * C, sizeof *down);
    CHECK(up && down);
    if (!up || !down) {
        free(up), free(down), free(rest);
        return;
    }
    CHECK(gp_sweep_det_row(&s, gp_sweep_problem_case, &pb, 0, +1, 0, NULL, up, &err) == GP_OK);
    CHECK(gp_sweep_det_row(&s, gp_sweep_problem_case, &pb, 0, -1, 0, NULL, down, &err) == GP_OK);
    int periodic = 0;
    for (int dir = 0; dir < 2; dir++)
        for (int i1 = 0; i1 < n1; i1++) {
            gp_case c;
            CHECK(gp_sweep_point_case(&pb, i1, &c, &err) == GP_OK);
            double T = gp_model_period(&c.model);
            for (int b = 0; b < B; b++) {
                const double *r = (dir ? down : up) + ((size_t)i1 * B + b) * C;
                if (r[GP_SWEEP_DET_STATUS] != 1)
                    continue;
                periodic++;
                int p = (int)r[GP_SWEEP_DET_PERIOD];
                gp_state st = {r[GP_SWEEP_DET_X], r[GP_SWEEP_DET_V], 0};
                CHECK(gp_model_flow(&c.model, NULL, 0.0, p * T, &st, NULL, &err) == GP_OK);
                CHECK(hypot(st.x - r[GP_SWEEP_DET_X], st.v - r[GP_SWEEP_DET_V]) < 1e-5);
                CHECK(r[GP_SWEEP_DET_X_MIN] <= r[GP_SWEEP_DET_X] &&
                      r[GP_SWEEP_DET_X] <= r[GP_SWEEP_DET_X_MAX]);
            }
            gp_case_free(&c);
        }
    CHECK(periodic >= 2 * n1);
    /* at Omega = 0.75 both directions hold the two coexisting solutions */
    gp_sweep_attractors a;
    gp_sweep_attractors_of(up + (size_t)1 * B * C, NULL, 1e-3, &a);
    CHECK(a.n == 2);
    gp_sweep_attractors_of(down + (size_t)1 * B * C, NULL, 1e-3, &a);
    CHECK(a.n == 2);
    gp_sweep_attractors_of(up + (size_t)1 * B * C, down + (size_t)1 * B * C, 1e-3, &a);
    CHECK(a.n == 2); /* the same two, not four */
    free(up), free(down), free(rest);
    gp_sweep_spec_free(&s);
}

static void test_file(void) {
    gp_sweep_spec s;
    gp_sweep_spec_default(&s);
    gp_error err;
    gp_error_clear(&err);
    CHECK(gp_sweep_spec_set(&s, "param", "model.omega", &err) == GP_OK);
    CHECK(gp_sweep_spec_set(&s, "values", "0.5:0.9:0.1", &err) == GP_OK);
    CHECK(gp_sweep_spec_set(&s, "param2", "noise.s0", &err) == GP_OK);
    CHECK(gp_sweep_spec_set(&s, "values2", "1e-4, 2e-4", &err) == GP_OK);
    CHECK(gp_sweep_spec_set(&s, "radius", "0.3", &err) == GP_OK);
    gp_sweep_data d, e;
    CHECK(gp_sweep_data_init(&d, &s, "9.9", "c3", "[model]\ntype = piecewise\n", "a.b=1\n",
                             &err) == GP_OK);
    CHECK(d.n_points == 10 && d.n_rows == 2);
    for (long i = 0; i < d.n_points * GP_SWEEP_REC_COUNT; i++)
        d.record[i] = i % 7 == 0 ? NAN : 1.0 / (double)(i + 3);
    d.done[3] = 1, d.evaluations[3] = 1, d.rank[3] = 1, d.cost[3] = 0.25;
    /* two failed points, the longer message second */
    CHECK(gp_sweep_data_fail(&d, 7, GP_ERR_NUMERIC, "no probability \"left\"", &err) == GP_OK);
    CHECK(gp_sweep_data_fail(&d, 5, GP_ERR_CASE, "a much longer message, with a comma", &err) ==
          GP_OK);
    CHECK(gp_sweep_data_fail(&d, 10, GP_ERR_NUMERIC, "x", &err) == GP_ERR_INVALID);
    CHECK(gp_sweep_data_fail(&d, 2, GP_OK, "x", &err) == GP_ERR_INVALID);
    CHECK(d.done[7] == 1 && d.status[7] == GP_ERR_NUMERIC && isnan(d.record[7 * GP_SWEEP_REC_COUNT + 1]));
    long first = 0;
    CHECK(gp_sweep_data_failed(&d, &first) == 2 && first == 5);
    d.det_done[1] = 1;
    size_t det = (size_t)2 * 5 * GP_SWEEP_MAX_BRANCHES * GP_SWEEP_DET_COUNT;
    for (size_t i = 0; i < det; i++)
        d.det_up[i] = (double)i / 3.0, d.det_down[i] = -(double)i / 7.0;
    char path[64];
    snprintf(path, sizeof path, "/tmp/test_sweep_%ld.h5", (long)getpid());
    CHECK(gp_sweep_write_h5(&d, path, &err) == GP_OK);
    CHECK(gp_sweep_is_h5(path));
    CHECK(!gp_sweep_is_h5("/nonexistent/x.h5"));
    CHECK(gp_sweep_read_h5(path, &e, &err) == GP_OK);
    if (e.record) {
        CHECK(gp_sweep_data_same(&d, &e, NULL, 0));
        CHECK(e.n_points == d.n_points && e.spec.radius == 0.3);
        CHECK(!memcmp(e.record, d.record, (size_t)d.n_points * GP_SWEEP_REC_COUNT * sizeof(double)));
        CHECK(!memcmp(e.det_up, d.det_up, det * sizeof(double)));
        CHECK(!memcmp(e.det_down, d.det_down, det * sizeof(double)));
        CHECK(e.done[3] == 1 && e.done[2] == 0 && e.rank[3] == 1 && e.cost[3] == 0.25);
        CHECK(e.status[3] == GP_OK && e.status[5] == GP_ERR_CASE && e.status[7] == GP_ERR_NUMERIC);
        CHECK(e.message[3] == NULL && e.message[5] && e.message[7]);
        CHECK(e.message[5] && !strcmp(e.message[5], "a much longer message, with a comma"));
        CHECK(e.message[7] && !strcmp(e.message[7], "no probability \"left\""));
        CHECK(gp_sweep_data_failed(&e, &first) == 2 && first == 5);
        CHECK(e.det_done[1] == 1 && e.det_done[0] == 0);
        CHECK(!strcmp(e.sets, "a.b=1\n") && !strcmp(e.case_name, "c3"));
        e.spec.values[1][1] = 3e-4; /* another sweep */
        char why[128];
        CHECK(!gp_sweep_data_same(&d, &e, why, sizeof why));
        CHECK(strstr(why, "values") != NULL);
        gp_sweep_data_free(&e);
    }
    unlink(path);
    gp_sweep_data_free(&d);
    gp_sweep_spec_free(&s);
}

int main(void) {
    test_values();
    test_spec();
    test_split_and_case();
    test_peaks();
    test_mass_near();
    test_mesh_force();
    test_file();
    test_branches();
    test_linear_point();
    return gp_test_finish("test_sweep");
}
