/* The periodic steady state (steady.h): the fixed point of the one-period operator (by
 * Anderson acceleration of the scheme's period, the default, or by ARPACK), against
 * independent answers.
 *
 * (a) Autonomous linear oscillator x'' + 2 zeta x' + x = xi (smooth model, eps = a3 = f1 =
 *     a0 = f0 = 0), E[xi xi'] = D delta. Its stationary density is the Gaussian with
 *     var_v = D / (4 zeta), var_x = var_v, cov_xv = 0 (the stationary Lyapunov equation
 *     A P + P A^T + B B^T = 0: the (2,2) entry gives -4 zeta P22 - 2 P12 + D = 0, the (1,1)
 *     entry P12 = 0, the (1,2) entry P22 - P11 - 2 zeta P12 = 0). The spline scheme's Strang
 *     splitting has the discrete stationary covariance C = M (M C M^T + Q) M^T, with
 *     M = exp(A dt/2) and Q = diag(0, D dt) (the fixed point of one step of the split scheme
 *     on Gaussians, exact for a linear system): it differs from the SDE's at O(dt^2). The
 *     steady density must match the Gaussian of the discrete covariance to interpolation
 *     accuracy, and the exact one within the discrete-vs-exact distance plus that.
 * (b) C3a (piecewise model of MODELS.md §2.2, Omega = 0.85, S0 = 0.0009) with the closed-form
 *     scheme (linear: no clipping) on a coarse grid: the steady density against long
 *     stepping from the case's initial density, stopped when its period residual r_K is
 *     below 1e-11. The distance of the stepped density to the fixed point is then at most
 *     about r_K / (1 - |lambda_2|) (the slowest mode decays by |lambda_2| per period); the
 *     test allows 10 times that plus 1e-9. Residual of the steady density <= 1e-10, checked
 *     again here by gp_pi_apply_period. The accelerated solve's lambda_2 (a Ritz value from
 *     the iteration's differences) against ARPACK's on the same operator (Arnoldi alone,
 *     anderson_depth 0), within 1e-3, and the two densities within the bound above. The
 *     spline scheme likewise against long stepping by its own (clipping) steps. (The spline
 *     with the continued outside tail, whose steps have no linear form: test_steady_tail.)
 * (c) the fall-back (gap_min = 1): the stepping answer, with the message; and an
 *     acceleration stopped before it converges (anderson_max = 3): Arnoldi takes over.
 * (d) a near-period-2 operator: the linear oscillator with one step dt = pi / omega_d, half a
 *     damped natural period, so that the mean rotates by pi each step and the first modes
 *     have eigenvalue -exp(-zeta dt) (period2 reported); the decision logic also on lists
 *     of eigenvalues.
 * (e) repeatable: the same solve twice in one process, with an ARPACK run between them that
 *     draws on ARPACK's own random start (info = 0), gives the same bits (eigenvalues and
 *     density), by acceleration (whose Ritz values ARPACK computes) and by Arnoldi alone:
 *     a result may not depend on what ran before in the process (a sweep point on a rank). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <unistd.h>

#include "gearpi/h5.h"
#include "gearpi/steady.h"
#include "pi/steady/arpack.h"
#include "steady_cases.h"
#include "testutil.h"

#define TWO_PI 6.28318530717958647692

/* ---- linear oscillator oracles ---------------------------------------------------- */

/* exp(A tau) for A = [[0, 1], [-1, -2 z]] (underdamped, z < 1), in closed form:
 * e^{-z t} [cos wd t + z/wd sin wd t, sin/wd; -sin/wd, cos - z/wd sin]. */
static void expm(double z, double tau, double M[2][2]) {
    double wd = sqrt(1.0 - z * z), e = exp(-z * tau), c = cos(wd * tau), s = sin(wd * tau);
    M[0][0] = e * (c + z / wd * s);
    M[0][1] = e * s / wd;
    M[1][0] = -e * s / wd;
    M[1][1] = e * (c - z / wd * s);
}

/* C <- M C M^T */
static void congruence(double M[2][2], double C[3]) {
    double a = C[0], b = C[1], d = C[2];
    double t00 = M[0][0] * a + M[0][1] * b, t01 = M[0][0] * b + M[0][1] * d;
    double t10 = M[1][0] * a + M[1][1] * b, t11 = M[1][0] * b + M[1][1] * d;
    C[0] = t00 * M[0][0] + t01 * M[0][1];
    C[1] = t00 * M[1][0] + t01 * M[1][1];
    C[2] = t10 * M[1][0] + t11 * M[1][1];
}

/* Fixed point of C <- M (M C M^T + Q) M^T by iteration (a contraction: |M|^4 < 1). */
static void split_stationary(double z, double D, double dt, double C[3]) {
    double M[2][2];
    expm(z, 0.5 * dt, M);
    C[0] = C[2] = D / (4 * z), C[1] = 0.0;
    for (int it = 0; it < 200000; it++) {
        double old[3] = {C[0], C[1], C[2]};
        congruence(M, C);
        C[2] += D * dt;
        congruence(M, C);
        if (fabs(C[0] - old[0]) + fabs(C[1] - old[1]) + fabs(C[2] - old[2]) < 1e-17)
            break;
    }
}

static double gauss2(double x, double v, const double C[3]) {
    double det = C[0] * C[2] - C[1] * C[1];
    double q = (C[2] * x * x - 2 * C[1] * x * v + C[0] * v * v) / det;
    return exp(-0.5 * q) / (TWO_PI * sqrt(det));
}

static double l1_to(const gp_pi *pi, const double *p, const double C[3]) {
    int n = gp_pi_n_points(pi);
    const double *x = gp_pi_points_x(pi), *v = gp_pi_points_v(pi), *w = gp_pi_points_w(pi);
    double s = 0.0;
    for (int i = 0; i < n; i++)
        s += w[i] * fabs(p[i] - gauss2(x[i], v[i], C));
    return s;
}

static double l1_between(const gp_pi *pi, const double *a, const double *b) {
    int n = gp_pi_n_points(pi);
    const double *w = gp_pi_points_w(pi);
    double s = 0.0;
    for (int i = 0; i < n; i++)
        s += w[i] * fabs(a[i] - b[i]);
    return s;
}

static gp_pi_problem oscillator(double zeta, double D, double half_width, int cells) {
    gp_pi_problem pb;
    memset(&pb, 0, sizeof pb);
    pb.model.type = GP_MODEL_SMOOTH;
    pb.model.omega = 1.0;
    pb.model.zeta = zeta;
    pb.model.a1 = 1.0;
    pb.D = D;
    pb.x_lo = pb.v_lo = -half_width;
    pb.x_hi = pb.v_hi = half_width;
    pb.cells_x = pb.cells_v = cells;
    pb.points = 2;
    pb.mean_x = 0.3, pb.mean_v = 0.0; /* off the stationary mean: a real transient */
    pb.var_x = pb.var_v = 0.02;
    return pb;
}

static void test_linear_oscillator(void) {
    const double zeta = 0.25, D = 0.04, dt = 0.25; /* var = D / (4 zeta) = 0.04 */
    gp_pi_problem pb = oscillator(zeta, D, 1.4, 56); /* +-7 sd, 4 nodes per sd */
    gp_pi_opts o;
    gp_pi_opts_default(&o);
    snprintf(o.scheme, sizeof o.scheme, "spline");
    o.dt = dt;
    o.threads = 1;
    gp_error err;
    gp_error_clear(&err);
    gp_pi *pi = NULL;
    CHECK(gp_pi_create(&pi, &pb, &o, 0.0, &err) == GP_OK);
    if (!pi) {
        fprintf(stderr, "%s\n", err.message);
        return;
    }
    gp_steady_opts so;
    gp_steady_opts_default(&so);
    gp_steady_info info;
    gp_status st = gp_pi_steady(pi, &so, &info, &err);
    CHECK(st == GP_OK);
    if (st != GP_OK)
        fprintf(stderr, "%s\n", err.message);
    double exact[3] = {D / (4 * zeta), 0.0, D / (4 * zeta)}, split[3];
    split_stationary(zeta, D, dt, split);
    const double *p = gp_pi_density(pi);
    double l1_split = l1_to(pi, p, split), l1_exact = l1_to(pi, p, exact);
    /* the two oracles' own distance, by the same quadrature */
    int n = gp_pi_n_points(pi);
    double *g = malloc((size_t)n * sizeof *g);
    for (int i = 0; i < n; i++)
        g[i] = gauss2(gp_pi_points_x(pi)[i], gp_pi_points_v(pi)[i], split);
    double l1_oracles = l1_to(pi, g, exact);
    free(g);
    double mass, mean[2], cov[3], region[3];
    gp_pi_moments(pi, &mass, mean, cov, region);
    printf("(a) oscillator: lambda_1 %.15f lambda_2 %.6f%+.6fi gap %.4g residual %.3g, %ld "
           "applications, %.2f s; L1 to split-scheme Gaussian %.3g, to exact %.3g (oracles "
           "apart %.3g); var_x %.8f var_v %.8f (split %.8f %.8f, exact %.8f); clipped %.3g\n",
           info.lambda_re[0], info.lambda_re[1], info.lambda_im[1], info.gap, info.residual,
           info.applications, info.seconds, l1_split, l1_exact, l1_oracles, cov[0], cov[2],
           split[0], split[2], exact[0], info.clipped);
    CHECK(!info.fell_back);
    CHECK(info.residual <= 1e-10);
    CHECK_CLOSE(info.lambda_re[0], 1.0, 1e-9);
    CHECK_CLOSE(mass, 1.0, 1e-12);
    /* interpolation level on 4 nodes per sd (quintic): a few 1e-6 (docs/SPLINE.md: 1.4e-6
     * at 96 x 96 cells over a wider box); the test allows 1e-4 */
    CHECK(l1_split <= 1e-4);
    CHECK(l1_exact <= l1_oracles + 1e-4);
    CHECK(l1_oracles > 1e-4); /* dt is coarse enough that the two oracles differ visibly */
    CHECK_CLOSE(cov[2], split[2], 1e-6);
    CHECK_CLOSE(cov[0], split[0], 1e-6);
    CHECK_CLOSE(mean[0], 0.0, 1e-8);
    CHECK(!info.period2);
    gp_pi_free(pi);
}

/* ---- C3a on a coarse grid ----------------------------------------------------------- */

/* fallback: 0 none, 1 gap_min = 1 (the gap test), 2 anderson_max = 3 (not converged) */
static void test_c3a(const char *scheme, int fallback) {
    gp_pi_problem pb = c3a_problem(25, 18);
    gp_pi_opts o;
    gp_pi_opts_default(&o);
    snprintf(o.scheme, sizeof o.scheme, "%s", scheme);
    int force_fallback = fallback == 1;
    double T = gp_model_period(&pb.model);
    int M = 12;
    o.dt = T / M;
    gp_error err;
    gp_error_clear(&err);
    gp_pi *a = NULL, *b = NULL;
    CHECK(gp_pi_create(&a, &pb, &o, 0.0, &err) == GP_OK);
    CHECK(gp_pi_create(&b, &pb, &o, 0.0, &err) == GP_OK);
    if (!a || !b) {
        fprintf(stderr, "%s\n", err.message);
        gp_pi_free(a);
        gp_pi_free(b);
        return;
    }
    gp_steady_opts so;
    gp_steady_opts_default(&so);
    if (force_fallback)
        so.gap_min = 1.0;
    if (fallback == 2)
        so.anderson_max = 3;
    gp_steady_info info;
    gp_status st = gp_pi_steady(a, &so, &info, &err);
    CHECK(st == GP_OK);
    if (st != GP_OK)
        fprintf(stderr, "%s\n", err.message);
    CHECK(gp_pi_steps(a) == 0);
    int periods = 0;
    double mass_ratio = NAN;
    double r_k = step_until(b, 1e-11, 2000, M, &periods, &mass_ratio);
    int n = gp_pi_n_points(a);
    /* the stepped density to mass 1, as the steady one */
    double *q = malloc((size_t)n * sizeof *q), mq = 0.0;
    for (int i = 0; i < n; i++)
        mq += gp_pi_points_w(b)[i] * gp_pi_density(b)[i];
    for (int i = 0; i < n; i++)
        q[i] = gp_pi_density(b)[i] / mq;
    double dist = l1_between(a, gp_pi_density(a), q);
    double a2 = info.n_lambda >= 2 ? hypot(info.lambda_re[1], info.lambda_im[1]) : NAN;
    double bound = 10.0 * r_k / (1.0 - a2) + 1e-9;
    /* the residual again, independently of gp_pi_steady's own measurement: by the linear
     * period operator (the closed-form scheme is linear), and by one period of the engine's
     * own steps (clipping included: the spline scheme's fixed point), lambda the mass ratio */
    int linear = strcmp(scheme, "closed-form") == 0;
    const double *w = gp_pi_points_w(a);
    double *y = malloc((size_t)n * sizeof *y), *work = malloc(2 * (size_t)n * sizeof *work);
    double *p = malloc((size_t)n * sizeof *p);
    memcpy(p, gp_pi_density(a), (size_t)n * sizeof *p);
    CHECK(gp_pi_apply_period(a, p, y, work, &err) == GP_OK);
    double d = 0.0, l = 0.0, my = 0.0, mp = 0.0;
    for (int i = 0; i < n; i++)
        my += w[i] * y[i], mp += w[i] * p[i];
    for (int i = 0; i < n; i++)
        d += w[i] * fabs(y[i] - my / mp * p[i]), l += w[i] * fabs(p[i]);
    double res_linear = d / l;
    for (int k = 0; k < M; k++)
        CHECK(gp_pi_step(a, &err) == GP_OK);
    d = 0.0, my = 0.0;
    for (int i = 0; i < n; i++)
        my += w[i] * gp_pi_density(a)[i];
    for (int i = 0; i < n; i++)
        d += w[i] * fabs(gp_pi_density(a)[i] - my / mp * p[i]);
    double res_step = d / l;
    printf("(%c) C3a 25 x 18 %s%s: lambda_1 %.15f lambda_2 %.6f%+.6fi |l2| %.6f gap "
           "%.4g residual %.3g (again: linear %.3g, stepped %.3g), start residual %.3g, %ld applications, %.2f s, "
           "stepping would need %.1f periods; long stepping: %d periods to %.3g; L1 apart %.3g "
           "(bound %.3g); message: %s\n",
           fallback ? 'c' : 'b', scheme,
           fallback == 1 ? " (gap_min = 1)" : fallback == 2 ? " (anderson_max = 3)" : "",
           info.lambda_re[0],
           info.lambda_re[1], info.lambda_im[1], a2, info.gap, info.residual, res_linear, res_step,
           info.start_residual, info.applications, info.seconds, info.stepping_periods, periods,
           r_k, dist, bound, info.message);
    CHECK(r_k <= 1e-11);
    CHECK(dist <= bound);
    CHECK(res_step <= 1e-10);
    if (linear)
        CHECK(res_linear <= 1e-10);
    CHECK(info.residual <= 1e-10);
    CHECK(info.fell_back == force_fallback);
    if (force_fallback) {
        CHECK(strstr(info.message, "fell back to stepping") != NULL);
        CHECK(strstr(info.message, "gap_min") != NULL);
    } else if (fallback == 2) {
        /* the acceleration stopped after 3 applications: Arnoldi takes over */
        CHECK(!info.accelerated);
        CHECK(strstr(info.message, "not converged after 3 applications") != NULL);
        CHECK(strstr(info.message, "Arnoldi instead") != NULL);
    } else {
        /* lambda_1 is the mass the stepped density keeps per period at convergence (for
         * the spline: of the scheme's own clipping steps, which the acceleration iterates) */
        CHECK_CLOSE(info.lambda_re[0], mass_ratio, 1e-9);
        CHECK(info.accelerated);
        CHECK(a2 < 1.0 && info.gap > 1e-3);
        CHECK(info.applications < periods); /* the point of the method */
    }
    if (linear && !fallback) {
        /* Arnoldi alone (ARPACK on the same operator): its lambda_2 against the Ritz value
         * of the accelerated solve, and its density against the accelerated one */
        gp_pi *c = NULL;
        CHECK(gp_pi_create(&c, &pb, &o, 0.0, &err) == GP_OK);
        gp_steady_opts sa = so;
        sa.anderson_depth = 0;
        gp_steady_info ia;
        CHECK(c && gp_pi_steady(c, &sa, &ia, &err) == GP_OK);
        if (c) {
            double dl = hypot(ia.lambda_re[1] - info.lambda_re[1],
                              ia.lambda_im[1] - info.lambda_im[1]);
            double dd = l1_between(a, gp_pi_density(c), p);
            printf("    Arnoldi alone: lambda_2 %.6f%+.6fi (Ritz value of the acceleration "
                   "%.2g apart), %ld applications, density L1 %.3g from the accelerated one "
                   "(bound %.3g)\n",
                   ia.lambda_re[1], ia.lambda_im[1], dl, ia.applications, dd, bound);
            CHECK(!ia.accelerated && ia.n_lambda >= 2);
            CHECK(dl <= 1e-3); /* measured 1.5e-6 */
            CHECK(dd <= bound);
        }
        gp_pi_free(c);
    }
    free(q);
    free(p);
    free(y);
    free(work);
    gp_pi_free(a);
    gp_pi_free(b);
}

/* ---- near period 2 ------------------------------------------------------------------ */

static void test_period2_operator(void) {
    /* the piecewise model in drive-side contact throughout (u >= 1 over the box: u'' +
     * alpha u' + u - 1 = f0 + xi, a linear oscillator about u = 1 + f0), autonomous
     * (kappa1 = kappa2 = 1, f1 = 0), by the closed-form scheme, whose Gaussian q is exact
     * here and whose operator is nonnegative; var_v = D / (2 alpha) = 0.04 */
    const double alpha = 0.02, D = 0.0016, f0 = 3.0;
    double wd = sqrt(1.0 - 0.25 * alpha * alpha), dt = 3.14159265358979323846 / wd;
    gp_pi_problem pb;
    memset(&pb, 0, sizeof pb);
    pb.model.type = GP_MODEL_PIECEWISE;
    pb.model.alpha = alpha, pb.model.f0 = f0, pb.model.omega = 1.0;
    pb.model.kappa1 = pb.model.kappa2 = 1.0, pb.model.duty = 0.5;
    pb.D = D;
    pb.x_lo = 1.0 + f0 - 1.4, pb.x_hi = 1.0 + f0 + 1.4, pb.v_lo = -1.4, pb.v_hi = 1.4;
    pb.cells_x = pb.cells_v = 30;
    pb.points = 2;
    pb.mean_x = 1.0 + f0 + 0.3, pb.mean_v = 0.0, pb.var_x = pb.var_v = 0.02;
    gp_pi_opts o;
    gp_pi_opts_default(&o);
    snprintf(o.scheme, sizeof o.scheme, "closed-form");
    o.dt = dt;
    o.threads = 1;
    gp_error err;
    gp_error_clear(&err);
    gp_pi *pi = NULL;
    CHECK(gp_pi_create(&pi, &pb, &o, 0.0, &err) == GP_OK);
    if (!pi) {
        fprintf(stderr, "%s\n", err.message);
        return;
    }
    gp_steady_opts so;
    gp_steady_opts_default(&so);
    gp_steady_info info;
    gp_status st = gp_pi_steady(pi, &so, &info, &err);
    CHECK(st == GP_OK);
    if (st != GP_OK)
        fprintf(stderr, "%s\n", err.message);
    double expect = -exp(-0.5 * alpha * dt);
    printf("(d) half-period step: lambda:");
    for (int i = 0; i < info.n_lambda; i++)
        printf(" %.6f%+.6fi", info.lambda_re[i], info.lambda_im[i]);
    printf(" (expected lambda_2 = %.6f); gap %.3g, period2 %d, residual %.3g, %ld applications, "
           "%.2f s; message: %s\n",
           expect, info.gap, info.period2, info.residual, info.applications, info.seconds,
           info.message);
    CHECK(info.period2 == 1);
    CHECK(!info.fell_back);
    CHECK(info.n_lambda >= 2);
    CHECK_CLOSE(info.lambda_re[1], expect, 1e-3); /* measured 1.5e-4 on 30 x 30 cells */
    CHECK(strstr(info.message, "period 2T") != NULL);
    gp_pi_free(pi);
}

static void test_classify(void) {
    gp_steady_opts o;
    gp_steady_opts_default(&o);
    double gap;
    int p2, fb;
    double re1[] = {1.0, -0.97, 0.5}, im1[] = {0.0, 0.0, 0.0};
    gp_steady_classify(re1, im1, 3, &o, &gap, &p2, &fb);
    CHECK_CLOSE(gap, 0.03, 1e-12);
    CHECK(p2 == 1 && fb == 0);
    double re2[] = {1.0, 0.9995}, im2[] = {0.0, 0.0}; /* nearly coexisting: fall back */
    gp_steady_classify(re2, im2, 2, &o, &gap, &p2, &fb);
    CHECK(p2 == 0 && fb == 1);
    double re3[] = {1.0, 0.0, 0.0}, im3[] = {0.0, 0.9, -0.9}; /* rotation by 90 degrees */
    gp_steady_classify(re3, im3, 3, &o, &gap, &p2, &fb);
    CHECK(p2 == 0 && fb == 0);
    CHECK_CLOSE(gap, 0.1, 1e-12);
    double re4[] = {1.0, -0.9999}, im4[] = {0.0, 0.0}; /* period 2 beats a small gap */
    gp_steady_classify(re4, im4, 2, &o, &gap, &p2, &fb);
    CHECK(p2 == 1 && fb == 0);
    o.period2_detect = 0;
    gp_steady_classify(re4, im4, 2, &o, &gap, &p2, &fb);
    CHECK(p2 == 0 && fb == 1);
    o.period2_detect = 1;
    double re5[] = {1.0, -0.90}, im5[] = {0.0, 0.0}; /* negative but not near -1 */
    gp_steady_classify(re5, im5, 2, &o, &gap, &p2, &fb);
    CHECK(p2 == 0 && fb == 0);
}

/* ---- the driver from the steady state, and the result's record ------------------------ */

static gp_status prepare_steady(void *ctx, gp_pi *pi, gp_error *err) {
    return gp_pi_steady(pi, ctx, NULL, err);
}

static void test_run_prepared(void) {
    gp_pi_problem pb = c3a_problem(25, 18);
    gp_pi_opts o;
    gp_pi_opts_default(&o);
    snprintf(o.scheme, sizeof o.scheme, "closed-form");
    double T = gp_model_period(&pb.model);
    o.dt = T / 12;
    double times[3] = {0.0, 0.5 * T, T};
    gp_pi_outputs out;
    memset(&out, 0, sizeof out);
    out.t_end = T, out.n_times = 3, out.times = times, out.display_nx = 20, out.display_nv = 20;
    gp_steady_opts so;
    gp_steady_opts_default(&so);
    gp_result r;
    gp_pi_stats stats;
    gp_error err;
    gp_error_clear(&err);
    out.start = (gp_pi_start){prepare_steady, &so};
    gp_status st = gp_pi_run(&pb, &o, &out, NULL, &r, &stats, &err);
    CHECK(st == GP_OK);
    if (st != GP_OK) {
        fprintf(stderr, "%s\n", err.message);
        return;
    }
    /* periodic: the frame at T is the one at 0; mass 1 at the start (scaled), and the
     * start's frame is not the initial Gaussian's (whose mean is 1.1) */
    double d = 0.0;
    for (int i = 0; i < r.n_native; i++)
        d += r.native_w[i] * fabs(r.frames[2].native[i] / r.frames[2].mass -
                                  r.frames[0].native[i] / r.frames[0].mass);
    printf("(e) run from the steady state: L1(frame T, frame 0) %.3g, mass %.12f -> %.12f, mean "
           "x %.6f; %ld steps\n",
           d, r.frames[0].mass, r.frames[2].mass, r.frames[0].mean[0], stats.steps);
    CHECK(d <= 1e-10);
    CHECK_CLOSE(r.frames[0].mass, 1.0, 1e-12);
    CHECK(fabs(r.frames[0].mean[0] - 1.1) > 0.05);
    CHECK(stats.steps == 12);
    /* written and read back */
    r.steady.on = 1;
    r.steady.lambda1 = 0.75, r.steady.lambda2_re = -0.5, r.steady.lambda2_im = 0.25;
    r.steady.gap = 0.125, r.steady.residual = 3e-12, r.steady.applications = 41;
    r.steady.period2 = 1, r.steady.fell_back = 0;
    snprintf(r.version, sizeof r.version, "test");
    char path[] = "/tmp/test_steady_XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    if (fd >= 0)
        close(fd);
    CHECK(gp_result_write_h5(&r, path, &err) == GP_OK);
    gp_result b;
    memset(&b, 0, sizeof b);
    CHECK(gp_result_read_h5(path, &b, &err) == GP_OK);
    CHECK(b.steady.on == 1 && b.steady.lambda1 == 0.75 && b.steady.lambda2_re == -0.5 &&
          b.steady.lambda2_im == 0.25 && b.steady.gap == 0.125 && b.steady.residual == 3e-12 &&
          b.steady.applications == 41 && b.steady.period2 == 1 && b.steady.fell_back == 0);
    gp_result_free(&b);
    r.steady.on = 0; /* a run without it: nothing written, nothing read */
    CHECK(gp_result_write_h5(&r, path, &err) == GP_OK);
    CHECK(gp_result_read_h5(path, &b, &err) == GP_OK);
    CHECK(b.steady.on == 0 && b.steady.applications == 0);
    gp_result_free(&b);
    remove(path);
    gp_result_free(&r);
}

/* An ARPACK run with its own random start vector (info = 0) on diag(1..n): it advances the
 * random state that dnaupd keeps between calls. Returns 1 if it converged. */
static int arpack_own_start(void) {
    enum { N = 40, NCV = 12 };
    gp_fint n = N, nev = 2, ncv = NCV, ldv = N, lworkl = 3 * NCV * NCV + 6 * NCV, ido = 0,
            info = 0;
    gp_fint iparam[11] = {0}, ipntr[14] = {0};
    double tol = 0.0, resid[N], v[N * NCV], workd[3 * N], workl[3 * NCV * NCV + 6 * NCV];
    iparam[0] = 1, iparam[2] = 300, iparam[6] = 1;
    for (;;) {
        dnaupd_(&ido, "I", &n, "LM", &nev, &tol, resid, &ncv, v, &ldv, iparam, ipntr, workd,
                workl, &lworkl, &info, 1, 2);
        if (ido != -1 && ido != 1)
            break;
        const double *x = workd + ipntr[0] - 1;
        double *y = workd + ipntr[1] - 1;
        for (int i = 0; i < N; i++)
            y[i] = (i + 1.0) * x[i];
    }
    return info == 0;
}

typedef struct solved {
    gp_steady_info info;
    double *p;
    int n;
} solved;

static void solve_c3a(int anderson, solved *out) {
    memset(out, 0, sizeof *out);
    gp_pi_problem pb = c3a_problem(25, 18);
    gp_pi_opts o;
    gp_pi_opts_default(&o);
    snprintf(o.scheme, sizeof o.scheme, "closed-form");
    o.dt = gp_model_period(&pb.model) / 12;
    gp_error err;
    gp_error_clear(&err);
    gp_pi *pi = NULL;
    CHECK(gp_pi_create(&pi, &pb, &o, 0.0, &err) == GP_OK);
    gp_steady_opts so;
    gp_steady_opts_default(&so);
    if (!anderson)
        so.anderson_depth = 0;
    gp_status st = pi ? gp_pi_steady(pi, &so, &out->info, &err) : GP_ERR_INVALID;
    CHECK(st == GP_OK);
    if (st != GP_OK)
        fprintf(stderr, "repeatable: %s\n", err.message);
    else {
        out->n = gp_pi_n_points(pi);
        out->p = malloc((size_t)out->n * sizeof *out->p);
        if (out->p)
            memcpy(out->p, gp_pi_density(pi), (size_t)out->n * sizeof *out->p);
    }
    gp_pi_free(pi);
}

static void test_repeatable(void) {
    for (int anderson = 1; anderson >= 0; anderson--) {
        solved a, b;
        solve_c3a(anderson, &a);
        CHECK(arpack_own_start());
        solve_c3a(anderson, &b);
        CHECK(a.info.accelerated == anderson && b.info.accelerated == anderson);
        CHECK(a.info.n_lambda >= 2 && a.info.n_lambda == b.info.n_lambda);
        int same = a.info.n_lambda == b.info.n_lambda;
        for (int k = 0; same && k < a.info.n_lambda; k++)
            same = !memcmp(&a.info.lambda_re[k], &b.info.lambda_re[k], sizeof(double)) &&
                   !memcmp(&a.info.lambda_im[k], &b.info.lambda_im[k], sizeof(double));
        CHECK(same);
        if (!same)
            fprintf(stderr, "repeatable (%s): lambda_2 %.17g, then %.17g\n",
                    anderson ? "accelerated" : "Arnoldi", a.info.lambda_re[1],
                    b.info.lambda_re[1]);
        CHECK(a.p && b.p && a.n == b.n && !memcmp(a.p, b.p, (size_t)a.n * sizeof *a.p));
        free(a.p);
        free(b.p);
    }
}

int main(void) {
    test_repeatable();
    test_classify();
    test_linear_oscillator();
    test_c3a("closed-form", 0);
    test_c3a("closed-form", 1);
    test_c3a("closed-form", 2);
    test_c3a("spline", 0);
    test_period2_operator();
    test_run_prepared();
    return gp_test_finish("test_steady");
}
