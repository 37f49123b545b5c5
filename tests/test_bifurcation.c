/* The first period doubling of a forced Duffing oscillator, located three ways
 * (docs/CHAOS.md §5, "Known result"):
 *
 *     x'' + delta x' - x + x^3 = gamma cos(omega t),   delta = 0.3, omega = 1.2,
 *
 * the double-well forced Duffing oscillator (Guckenheimer & Holmes, Nonlinear Oscillations,
 * Dynamical Systems and Bifurcations of Vector Fields, Springer 1983, §2.2, study this
 * equation), whose in-well period-1 orbit doubles on its way to chaos as gamma grows
 * (docs/CHAOS.md §5 has the diagram: period 1 up to 0.26, 2 at 0.27, 4 at 0.29, chaos).
 * It is the smooth model of docs/MODELS.md §2.1 with eps = 0, a0 = f0 = 0, a1 = -1, a3 = 1,
 * zeta = delta / 2, f1 = gamma.
 *
 *  1. Reference, independent of the program's integrator and variational flow: the
 *     periodic orbit by harmonic balance (Fourier collocation with K = 24 harmonics, Newton,
 *     continued in gamma from the linearised in-well response), its monodromy matrix M by a
 *     classical fixed-step RK4 of the variational equation along the Fourier series
 *     (4000 steps a period), and the period doubling where a Floquet multiplier is -1:
 *     1 + tr M + det M = (1 + mu1)(1 + mu2) = 0, by bisection. det M = exp(-delta T)
 *     (Liouville) checks M to 1e-10.
 *  2. The library: gp_periodic_orbit (Newton on the period map with the monodromy matrix of
 *     gp_var_flow) from the reference orbit's state, the same bisection on its
 *     multipliers: agrees with the reference to 1e-6 (the requirement is 1e-3), and at
 *     gamma = 0.24 both give the same orbit and multipliers.
 *  3. The bifurcation diagram (gp_bifurcation_*) at gamma_pd -+ 1e-3: both wells' branches
 *     are period 1 below and period 2 above, the period-2 states are at least 1e-3 apart,
 *     and the largest exponent per period is the log of the largest multiplier modulus
 *     below (to 0.02: 200 averaging periods) and near 0 on both sides (|lambda1| < 0.1).
 * Cost: about 3 s of CPU (the diagram near the bifurcation settles slowly: |mu| ~ 0.97). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/bifurcation.h"
#include "gearpi/sweep_case.h"
#include "testutil.h"

#define DELTA 0.3
#define OMEGA 1.2
#define K 24
#define N (2 * K + 1)
#define RK_STEPS 4000
#define TWO_PI 6.28318530717958647692

/* ---- 1. harmonic balance and RK4 monodromy --------------------------------------------- */

/* basis function k at t: 1, cos wt, sin wt, cos 2wt, ... and its first two derivatives */
static void basis(int k, double t, double *f, double *f1, double *f2) {
    if (k == 0) {
        *f = 1, *f1 = 0, *f2 = 0;
        return;
    }
    const int h = (k + 1) / 2;
    const double w = h * OMEGA, c = cos(w * t), s = sin(w * t);
    if (k % 2) { /* cos */
        *f = c, *f1 = -w * s, *f2 = -w * w * c;
    } else {
        *f = s, *f1 = w * c, *f2 = -w * w * s;
    }
}

static void series(const double *c, double t, double *x, double *v) {
    double sx = 0, sv = 0;
    for (int k = 0; k < N; k++) {
        double f, f1, f2;
        basis(k, t, &f, &f1, &f2);
        sx += c[k] * f;
        sv += c[k] * f1;
    }
    *x = sx;
    if (v)
        *v = sv;
}

/* Solve A y = r (n x n, row-major, destroyed) by Gaussian elimination, partial pivoting. */
static int solve(double *A, double *r, int n) {
    for (int p = 0; p < n; p++) {
        int best = p;
        for (int i = p + 1; i < n; i++)
            if (fabs(A[i * n + p]) > fabs(A[best * n + p]))
                best = i;
        if (fabs(A[best * n + p]) < 1e-300)
            return -1;
        if (best != p) {
            for (int j = 0; j < n; j++) {
                double tmp = A[p * n + j];
                A[p * n + j] = A[best * n + j];
                A[best * n + j] = tmp;
            }
            double tmp = r[p];
            r[p] = r[best];
            r[best] = tmp;
        }
        for (int i = p + 1; i < n; i++) {
            double f = A[i * n + p] / A[p * n + p];
            for (int j = p; j < n; j++)
                A[i * n + j] -= f * A[p * n + j];
            r[i] -= f * r[p];
        }
    }
    for (int i = n - 1; i >= 0; i--) {
        for (int j = i + 1; j < n; j++)
            r[i] -= A[i * n + j] * r[j];
        r[i] /= A[i * n + i];
    }
    return 0;
}

/* Newton on the collocation residual x'' + delta x' - x + x^3 - gamma cos wt at N points. */
static int harmonic_balance(double gamma, double *c) {
    static double A[N * N];
    double r[N];
    const double T = TWO_PI / OMEGA;
    for (int it = 0; it < 50; it++) {
        double worst = 0;
        for (int j = 0; j < N; j++) {
            const double t = j * T / N;
            double x = 0, v = 0, a = 0;
            for (int k = 0; k < N; k++) {
                double f, f1, f2;
                basis(k, t, &f, &f1, &f2);
                x += c[k] * f, v += c[k] * f1, a += c[k] * f2;
            }
            r[j] = -(a + DELTA * v - x + x * x * x - gamma * cos(OMEGA * t));
            worst = fmax(worst, fabs(r[j]));
            for (int k = 0; k < N; k++) {
                double f, f1, f2;
                basis(k, t, &f, &f1, &f2);
                A[j * N + k] = f2 + DELTA * f1 + (-1.0 + 3.0 * x * x) * f;
            }
        }
        if (worst < 1e-13)
            return 0;
        if (solve(A, r, N))
            return -1;
        for (int k = 0; k < N; k++)
            c[k] += r[k];
    }
    return -1;
}

/* Monodromy matrix (row-major) of the variational equation along the orbit c, by RK4. */
static void monodromy(const double *c, double *M) {
    const double T = TWO_PI / OMEGA, h = T / RK_STEPS;
    for (int col = 0; col < 2; col++) {
        double y[2] = {col == 0, col == 1};
        for (int s = 0; s < RK_STEPS; s++) {
            const double t = s * h;
            double k[4][2], ts[4] = {t, t + h / 2, t + h / 2, t + h};
            double yy[2] = {y[0], y[1]};
            for (int q = 0; q < 4; q++) {
                if (q > 0) {
                    const double w = q == 3 ? h : h / 2;
                    yy[0] = y[0] + w * k[q - 1][0];
                    yy[1] = y[1] + w * k[q - 1][1];
                }
                double x;
                series(c, ts[q], &x, NULL);
                k[q][0] = yy[1];
                k[q][1] = -(-1.0 + 3.0 * x * x) * yy[0] - DELTA * yy[1];
            }
            for (int i = 0; i < 2; i++)
                y[i] += h / 6 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
        }
        M[0 * 2 + col] = y[0];
        M[1 * 2 + col] = y[1];
    }
}

/* (1 + mu1)(1 + mu2) = 1 + tr M + det M of the reference orbit at gamma (c: start guess,
 * updated). */
static double reference_g(double gamma, double *c, double *det) {
    if (harmonic_balance(gamma, c))
        return NAN;
    double M[4];
    monodromy(c, M);
    *det = M[0] * M[3] - M[1] * M[2];
    return 1.0 + M[0] + M[3] + *det;
}

/* ---- 2. the library ---------------------------------------------------------------------- */

static gp_model duffing(double gamma) {
    gp_model m;
    memset(&m, 0, sizeof m);
    m.type = GP_MODEL_SMOOTH;
    m.zeta = DELTA / 2;
    m.omega = OMEGA;
    m.a1 = -1.0;
    m.a3 = 1.0;
    m.f1 = gamma;
    return m;
}

static double library_g(double gamma, const double *guess, double *orbit, double *re,
                        double *im) {
    gp_model m = duffing(gamma);
    gp_error err;
    gp_error_clear(&err);
    if (gp_periodic_orbit(&m, NULL, 0.0, 1, guess, 1e-12, orbit, re, im, &err) != GP_OK) {
        fprintf(stderr, "gp_periodic_orbit at gamma %.10g: %s\n", gamma, err.message);
        return NAN;
    }
    const double tr = re[0] + re[1], det = re[0] * re[1] - im[0] * im[1];
    return 1.0 + tr + det;
}

/* ---- 3. the diagram ------------------------------------------------------------------------ */

static const char *case_text =
    "[model]\ntype = smooth\nzeta = 0.15\neps = 0\nomega = 1.2\nf0 = 0\nf1 = 0.2\n"
    "a0 = 0\na1 = -1\na3 = 1\n[noise]\nD = 0.001\n[initial]\nmean = 1, 0\n"
    "var = 0.01, 0.01\n[grid]\nx = -2, 2, 20\nv = -2, 2, 20\npoints = 2\n"
    "[time]\ndt = T/50\nend = 10T\n";

static void test_diagram(double gamma_pd, const double *mu_below) {
    gp_sweep_spec s;
    gp_sweep_spec_default(&s);
    gp_error err;
    gp_error_clear(&err);
    char values[128];
    snprintf(values, sizeof values, "%.17g, %.17g", gamma_pd - 1e-3, gamma_pd + 1e-3);
    CHECK(gp_sweep_spec_set(&s, "param", "model.f1", &err) == GP_OK);
    CHECK(gp_sweep_spec_set(&s, "values", values, &err) == GP_OK);
    CHECK(gp_sweep_spec_set(&s, "search", "8, 6", &err) == GP_OK);
    CHECK(gp_sweep_spec_set(&s, "transient", "100", &err) == GP_OK);
    CHECK(gp_sweep_spec_set(&s, "max_periods", "4000", &err) == GP_OK);
    CHECK(gp_sweep_spec_set(&s, "det_tol", "1e-9", &err) == GP_OK);
    CHECK(gp_sweep_spec_check(&s, &err) == GP_OK);
    gp_sweep_problem pb = {case_text, "duffing", 0, NULL, &s};
    (void)mu_below;
    gp_bif_opts o;
    gp_bif_opts_default(&o);
    o.lyap.transient = 300;
    o.lyap.periods = 200;
    o.points = 16;
    gp_bifurcation b;
    CHECK(gp_bifurcation_init(&b, &s, &o, &err) == GP_OK);
    CHECK(gp_bifurcation_branches(&b, &s, gp_sweep_problem_case, &pb, NULL, 0, 0, NULL, &err) ==
          GP_OK);
    long failed = -1;
    CHECK(gp_bifurcation_compute(&b, &s, gp_sweep_problem_case, &pb, &o, 0, 1, 0, NULL, &failed,
                                 &err) == GP_OK);
    CHECK(failed == 0);
    /* each branch that is period 1 at the lower value and period 2 at the upper one (same
       branch number: followed, up or down); other attractors (a period-3 orbit coexists
       there, found by the search at the first value swept down) are not this route */
    int doubled[2][2] = {{0}}; /* [direction][well: sign of x] */
    const int n = b.n_values, BR = GP_SWEEP_MAX_BRANCHES;
    for (int dir = 0; dir < 2; dir++)
        for (int br = 0; br < BR; br++) {
            const long t0 = ((long)dir * n + 0) * BR + br, t1 = ((long)dir * n + 1) * BR + br;
            if (b.state[t0] != GP_BIF_DONE || b.state[t1] != GP_BIF_DONE)
                continue;
            if (b.period[t1] > 2) /* another attractor at the upper value */
                continue;
            CHECK(b.period[t0] == 1);
            CHECK(b.period[t1] == 2);
            const double *p0 = b.strobe + (size_t)t0 * b.points * b.dim;
            const double *p1 = b.strobe + (size_t)t1 * b.points * b.dim;
            const long m = b.points;
            /* the two states of the period-2 orbit are apart; they straddle the period-1 one */
            const double split = hypot(p1[(m - 1) * 2] - p1[(m - 2) * 2],
                                       p1[(m - 1) * 2 + 1] - p1[(m - 2) * 2 + 1]);
            CHECK(split > 1e-3);
            CHECK(split < 0.5);
            const double l0 = b.lambda[(size_t)t0 * b.dim], l1 = b.lambda[(size_t)t1 * b.dim];
            CHECK_CLOSE(l0, log(mu_below[0]), 0.02);
            CHECK(fabs(l0) < 0.1 && fabs(l1) < 0.1);
            CHECK(l0 < 0 && l1 < 0);
            printf("%s, branch %d (well x %s 0): period 1 -> 2, lambda1 T %.4f -> %.4f (ln|mu1| "
                   "%.4f), period-2 states %.4f apart\n",
                   dir ? "down" : "up", br, p0[0] > 0 ? ">" : "<", l0, l1, log(mu_below[0]),
                   split);
            doubled[dir][p0[0] > 0]++;
        }
    /* both wells (the orbits around x = +1 and x = -1, images under x -> -x, t -> t + T/2) in
       both directions */
    for (int dir = 0; dir < 2; dir++)
        for (int w = 0; w < 2; w++)
            CHECK(doubled[dir][w] == 1);
    gp_bifurcation_free(&b);
    gp_sweep_spec_free(&s);
}

/* gp_periodic_orbit through impacts: C4 at s = 0.8 (docs/MODELS.md §2.3) is period 1 with two
 * impacts; its multipliers are those of the central-difference Jacobian of the period map
 * of gp_model_flow (docs/CHAOS.md §2: -0.9119851887, -0.3280457952), and their product is
 * s^4 e^{-alpha T} (two impact saltations of det s^2, Liouville between them). */
static void test_rattle_orbit(void) {
    gp_model m;
    memset(&m, 0, sizeof m);
    m.type = GP_MODEL_RATTLE;
    m.omega = 1.0;
    m.alpha = 0.05;
    m.f0 = 0.1;
    m.f1 = 0.3;
    m.restitution = 0.8;
    const double guess[2] = {-0.51, 0.52}; /* near the orbit's state at t = 0 */
    double orbit[2], re[2], im[2];
    gp_error err;
    gp_error_clear(&err);
    CHECK(gp_periodic_orbit(&m, NULL, 0.0, 1, guess, 1e-12, orbit, re, im, &err) == GP_OK);
    CHECK_CLOSE(re[0], -0.9119851887, 1e-6);
    CHECK_CLOSE(re[1], -0.3280457952, 1e-6);
    CHECK(im[0] == 0 && im[1] == 0);
    CHECK_CLOSE(re[0] * re[1], pow(0.8, 4) * exp(-0.05 * TWO_PI), 1e-9);
    /* a fixed point: one more period returns onto it */
    gp_state s = {orbit[0], orbit[1], GP_FREE};
    CHECK(gp_model_flow(&m, NULL, 0.0, TWO_PI, &s, NULL, &err) == GP_OK);
    CHECK_CLOSE(s.x, orbit[0], 1e-8);
    CHECK_CLOSE(s.v, orbit[1], 1e-8);
}

/* The peaks of the steady density (gp_density_peaks_compute):
 *  - linear oscillator x'' + 2 zeta x' + x = f0 + f1 cos wt + xi: the steady density at t = kT
 *    is one Gaussian about the periodic response's state (f0 + A cos phi, A w sin phi),
 *    A = f1 / |1 - w^2 + 2 i zeta w|, tan phi = 2 zeta w / (1 - w^2): one joint and one
 *    marginal peak, in the display bin of that state (to one bin);
 *  - C3 at Omega = 0.75 (docs/MODELS.md §2.2, C3b): two periodic solutions coexist, at
 *    (0.6002, 0.8300) and (1.6944, -0.0472) at t = kT (docs/CHAOS.md §3), and the density has
 *    a peak at each (within 1.5 bins: the noise shifts the peaks a little). */
static void test_peaks(void) {
    const double zeta = 0.1, w = 0.8, f0 = 0.2, f1 = 0.3;
    char text[1024];
    snprintf(text, sizeof text,
             "[model]\ntype = smooth\nzeta = %.17g\neps = 0\nomega = %.17g\nf0 = %.17g\n"
             "f1 = %.17g\na0 = 0\na1 = 1\na3 = 0\n[noise]\nD = 0.02\n"
             "[initial]\nmean = 0.2, 0\nvar = 0.05, 0.05\n"
             "[grid]\nx = -2, 2.4, 44\nv = -1.8, 1.8, 36\npoints = 2\n"
             "[time]\ndt = T/16\nend = 12T\noutput = 12T\n[pi]\nscheme = spline\n",
             zeta, w, f0, f1);
    gp_sweep_spec s;
    gp_sweep_spec_default(&s);
    gp_error err;
    gp_error_clear(&err);
    CHECK(gp_sweep_spec_set(&s, "param", "model.f0", &err) == GP_OK);
    CHECK(gp_sweep_spec_set(&s, "values", "0.2", &err) == GP_OK);
    gp_sweep_problem pb = {text, "linear", 0, NULL, &s};
    gp_case c;
    CHECK(gp_sweep_point_case(&pb, 0, &c, &err) == GP_OK);
    gp_density_peaks pk;
    CHECK(gp_density_peaks_compute(&c, &s, 0, NULL, &pk, &err) == GP_OK);
    const double A = f1 / hypot(1 - w * w, 2 * zeta * w), ph = atan2(2 * zeta * w, 1 - w * w);
    const double mx = f0 + A * cos(ph), mv = A * w * sin(ph);
    const double hx = 4.4 / c.display.nx, hv = 3.6 / c.display.nv;
    CHECK(pk.n_joint == 1 && pk.n_marginal == 1);
    CHECK(fabs(pk.joint_x[0] - mx) <= hx && fabs(pk.joint_v[0] - mv) <= hv);
    CHECK(fabs(pk.marginal_x[0] - mx) <= hx);
    printf("linear: peak (%.4f, %.4f), marginal %.4f, exact state (%.4f, %.4f), bins %.3f x %.3f\n",
           pk.joint_x[0], pk.joint_v[0], pk.marginal_x[0], mx, mv, hx, hv);
    gp_case_free(&c);
    gp_sweep_spec_free(&s);

    const char *c3b = "[model]\ntype = piecewise\nalpha = 0.1\nf0 = 0.4\nf1 = 0.1\nomega = 0.75\n"
                      "kappa1 = 1.2\nkappa2 = 0.8\nduty = 0.5\n[noise]\nS0 = 0.0004\n"
                      "[initial]\nmean = 1.1, 0\nvar = 0.04, 0.04\n"
                      "[grid]\nx = -1.8, 3.2, 50\nv = -1.8, 1.8, 36\npoints = 2\n"
                      "[time]\ndt = T/12\nend = 300T\noutput = 300T\n[pi]\nscheme = spline\n";
    gp_sweep_spec_default(&s);
    CHECK(gp_sweep_spec_set(&s, "param", "model.omega", &err) == GP_OK);
    CHECK(gp_sweep_spec_set(&s, "values", "0.75", &err) == GP_OK);
    CHECK(gp_sweep_spec_set(&s, "steady_tol", "1e-6", &err) == GP_OK);
    gp_sweep_problem pb3 = {c3b, "c3b", 0, NULL, &s};
    CHECK(gp_sweep_point_case(&pb3, 0, &c, &err) == GP_OK);
    CHECK(gp_density_peaks_compute(&c, &s, 0, NULL, &pk, &err) == GP_OK);
    const double att[2][2] = {{0.6002, 0.8300}, {1.6944, -0.0472}};
    const double bx = 5.0 / c.display.nx, bv = 3.6 / c.display.nv;
    CHECK(pk.n_joint >= 2);
    for (int a = 0; a < 2; a++) {
        int near = 0;
        for (int k = 0; k < pk.n_joint && k < GP_PEAKS_MAX; k++)
            near |= fabs(pk.joint_x[k] - att[a][0]) <= 1.5 * bx &&
                    fabs(pk.joint_v[k] - att[a][1]) <= 1.5 * bv;
        CHECK(near);
    }
    printf("C3b: %d joint peaks, the highest (%.3f, %.3f) %.3g; %d marginal\n", pk.n_joint,
           pk.joint_x[0], pk.joint_v[0], pk.joint_p[0], pk.n_marginal);
    gp_case_free(&c);
    gp_sweep_spec_free(&s);
}

int main(void) {
    test_peaks();
    test_rattle_orbit();
    /* 1. the reference: continue the in-well orbit around x = +1 from gamma = 0.1, where the
       linearisation about x = 1 (stiffness 2) is close: x = 1 + A cos(wt - phi) */
    double c[N] = {0};
    {
        const double g0 = 0.1, k2 = 2.0 - OMEGA * OMEGA, dw = DELTA * OMEGA;
        const double den = k2 * k2 + dw * dw;
        c[0] = 1.0;
        c[1] = g0 * k2 / den; /* cos */
        c[2] = g0 * dw / den; /* sin */
    }
    double gamma = 0.1, det = 0, g_prev = NAN, gamma_prev = NAN;
    const double T = TWO_PI / OMEGA;
    double c_prev[N];
    for (; gamma < 0.4; gamma += 0.005) {
        memcpy(c_prev, c, sizeof c);
        const double g = reference_g(gamma, c, &det);
        CHECK(isfinite(g));
        if (!isfinite(g))
            break;
        CHECK_CLOSE(det, exp(-DELTA * T), 1e-10);
        if (g < 0)
            break;
        g_prev = g;
        gamma_prev = gamma;
    }
    CHECK(isfinite(g_prev) && gamma < 0.4);
    /* bisection between gamma_prev (g > 0) and gamma (g < 0) */
    double lo = gamma_prev, hi = gamma;
    memcpy(c, c_prev, sizeof c);
    for (int it = 0; it < 45; it++) {
        const double mid = 0.5 * (lo + hi);
        double cm[N];
        memcpy(cm, c, sizeof c);
        const double g = reference_g(mid, cm, &det);
        if (g > 0) {
            lo = mid;
            memcpy(c, cm, sizeof c);
        } else {
            hi = mid;
        }
    }
    const double gamma_ref = 0.5 * (lo + hi);
    printf("reference (harmonic balance + RK4 Floquet): first period doubling at gamma = %.10f\n",
           gamma_ref);
    CHECK(gamma_ref > 0.2 && gamma_ref < 0.3); /* a sanity bracket only */

    /* 2. the library at gamma = 0.24: the same orbit and multipliers */
    double c24[N];
    memcpy(c24, c, sizeof c);
    CHECK(harmonic_balance(0.24, c24) == 0);
    double x0[2], orbit[2], re[2], im[2];
    series(c24, 0.0, &x0[0], &x0[1]);
    double M[4];
    monodromy(c24, M);
    const double g24 = 1.0 + M[0] + M[3] + (M[0] * M[3] - M[1] * M[2]);
    const double x0p[2] = {x0[0] + 0.01, x0[1] - 0.01}; /* Newton from a perturbed guess */
    const double g24lib = library_g(0.24, x0p, orbit, re, im);
    CHECK_CLOSE(orbit[0], x0[0], 1e-9);
    CHECK_CLOSE(orbit[1], x0[1], 1e-9);
    CHECK_CLOSE(g24lib, g24, 1e-8);
    CHECK_CLOSE(re[0] * re[1] - im[0] * im[1], exp(-DELTA * T), 1e-9);
    /* the library's bisection, Newton started from the reference orbit at each gamma */
    double llo = gamma_prev, lhi = gamma;
    double cg[N];
    memcpy(cg, c, sizeof c);
    for (int it = 0; it < 45; it++) {
        const double mid = 0.5 * (llo + lhi);
        double cm[N];
        memcpy(cm, cg, sizeof cg);
        CHECK(harmonic_balance(mid, cm) == 0);
        series(cm, 0.0, &x0[0], &x0[1]);
        const double g = library_g(mid, x0, orbit, re, im);
        CHECK(isfinite(g));
        if (g > 0)
            llo = mid;
        else
            lhi = mid;
    }
    const double gamma_lib = 0.5 * (llo + lhi);
    printf("library (Newton on the period map, gp_var_flow): gamma = %.10f, |difference| = %.2e\n",
           gamma_lib, fabs(gamma_lib - gamma_ref));
    CHECK_CLOSE(gamma_lib, gamma_ref, 1e-6);

    /* 3. the diagram at gamma_ref -+ 1e-3; the multipliers below from the library */
    memcpy(cg, c, sizeof c);
    CHECK(harmonic_balance(gamma_ref - 1e-3, cg) == 0);
    series(cg, 0.0, &x0[0], &x0[1]);
    (void)library_g(gamma_ref - 1e-3, x0, orbit, re, im);
    printf("multipliers at gamma_pd - 1e-3: %.6f%+.6fi, %.6f%+.6fi\n", re[0], im[0], re[1], im[1]);
    const double mu_below[2] = {hypot(re[0], im[0]), hypot(re[1], im[1])};
    test_diagram(gamma_ref, mu_below);
    return gp_test_finish("test_bifurcation");
}
