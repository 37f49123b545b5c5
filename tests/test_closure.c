/* Gaussian-closure transition (MODELS.md §3.1) against independent computations.
 *
 * 1. a3 = 0 (linear): the closure is exact. With constant stiffness (eps = 0) the mean is
 *    the analytic forced-oscillator solution and the covariance the closed form of MODELS.md §3.2
 *    (kappa = a1, alpha = 2 zeta), itself tested against the Lyapunov equation. With
 *    eps != 0 both come from a fixed-step RK4 of the mean and Lyapunov equations of the
 *    time-varying linear system, written here. Tolerance: the closure integrates the raw
 *    moments with local tolerance 1e-12; the variances are differences (m20 - m10^2), which
 *    multiplies the error by m20 / var_x <= 3e3 at these points: 1e-7 relative is safe, and
 *    any wrong term of the moment equations (an O(1) or O(a1) change) fails it.
 * 2. D -> 0: the closure mean is the deterministic step of the cubic model (gp_model_flow),
 *    to O(D) (here D = 1e-12) plus the two integrators' tolerances: 1e-8.
 * 3. a3 != 0 (C2 parameters, step T/4) from four start points against a Monte Carlo of the
 *    cubic SDE written here: Heun's predictor-corrector for additive noise (weak order 2,
 *    Kloeden & Platen 1992, 15.1) with 200 substeps, 1e5 paths, xoshiro256** with a fixed
 *    seed and Box–Muller normals. The same Monte Carlo is first checked against the exact
 *    linear (a3 = 0) moments, which bounds its own discretisation bias. Tolerance: 4
 *    standard errors of each estimate plus the closure's own bias. Gaussian closure is
 *    exact for Gaussian densities; the transition from a point is Gaussian up to a third
 *    cumulant kappa3 = O(D^2) made by the cubic term, so the mean is off by O(a3 D^2) and the
 *    second moments by O(a3 D^2), i.e. the variances by O(D) relative. The allowance is D^2
 *    for means and D (0.36 %) relative for second moments. A development run with 1e7 paths
 *    at the same points and phases measured relative differences <= 1.7e-3 for the cubic
 *    model and 1.2e-3 for the linear one, where the closure is exact (same random numbers):
 *    the closure's own bias is below what 1e7 paths resolve, and below the allowance.
 *    The allowance is small beside 4 standard errors (1.8 % for a
 *    variance at 1e5 paths), so a closure that drops the variance terms of E[x^3]
 *    (an error of order 3 a3 m10 var_x dt^2 ~ 1e-3 in the mean, 7 standard errors) fails. */
#include "pi/source/transition.h"
#include "testutil.h"

#include "gearpi/model.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

static const double PI = 3.14159265358979323846;

static gp_model c2_model(void) {
    gp_model m;
    memset(&m, 0, sizeof m);
    m.type = GP_MODEL_SMOOTH;
    m.zeta = 0.05;
    m.eps = 0.065;
    m.omega = 1.1;
    m.f0 = 0.15;
    m.f1 = 0.1;
    m.a0 = 0.9076;
    m.a1 = 1.096;
    m.a3 = -0.2035;
    return m;
}

static double forcing(const gp_model *m, double t) {
    return (m->f0 - m->a0) + (m->f1 - m->eps * m->a0) * cos(m->omega * t);
}

/* ---- linear, constant stiffness: analytic mean ---- */
static void linear_mean(const gp_model *m, double t0, double dt, double x0, double v0,
                        double out[2]) {
    double w = m->omega, k = m->a1, z = m->zeta;
    double F0 = m->f0 - m->a0, F1 = m->f1 - m->eps * m->a0;
    double den = (k - w * w) * (k - w * w) + 4 * z * z * w * w;
    double A = F1 * (k - w * w) / den, B = F1 * 2 * z * w / den;
    double xp0 = F0 / k + A * cos(w * t0) + B * sin(w * t0);
    double vp0 = -A * w * sin(w * t0) + B * w * cos(w * t0);
    double t1 = t0 + dt;
    double xp1 = F0 / k + A * cos(w * t1) + B * sin(w * t1);
    double vp1 = -A * w * sin(w * t1) + B * w * cos(w * t1);
    double y0 = x0 - xp0, yd0 = v0 - vp0, wd = sqrt(k - z * z), e = exp(-z * dt);
    double c = cos(wd * dt), s = sin(wd * dt);
    out[0] = xp1 + e * (y0 * c + (yd0 + z * y0) * s / wd);
    out[1] = vp1 + e * (yd0 * c - (z * yd0 + k * y0) * s / wd);
}

/* ---- linear, time-varying stiffness: RK4 of mean and Lyapunov equations ---- */
static void linear_rhs(const gp_model *m, double D, double t, const double y[5], double d[5]) {
    double kap = (1 + m->eps * cos(m->omega * t)) * m->a1, a = 2 * m->zeta;
    d[0] = y[1];
    d[1] = -a * y[1] - kap * y[0] + forcing(m, t);
    d[2] = 2 * y[3];                             /* P11 */
    d[3] = y[4] - kap * y[2] - a * y[3];         /* P12 */
    d[4] = -2 * kap * y[3] - 2 * a * y[4] + D;   /* P22 */
}

static void linear_rk4(const gp_model *m, double D, double t0, double dt, double x0, double v0,
                       long n, double out[5]) {
    double y[5] = {x0, v0, 0, 0, 0}, k1[5], k2[5], k3[5], k4[5], q[5], h = dt / n;
    for (long i = 0; i < n; i++) {
        double t = t0 + i * h;
        linear_rhs(m, D, t, y, k1);
        for (int j = 0; j < 5; j++)
            q[j] = y[j] + h / 2 * k1[j];
        linear_rhs(m, D, t + h / 2, q, k2);
        for (int j = 0; j < 5; j++)
            q[j] = y[j] + h / 2 * k2[j];
        linear_rhs(m, D, t + h / 2, q, k3);
        for (int j = 0; j < 5; j++)
            q[j] = y[j] + h * k3[j];
        linear_rhs(m, D, t + h, q, k4);
        for (int j = 0; j < 5; j++)
            y[j] += h / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
    }
    memcpy(out, y, sizeof y);
}

/* ---- Monte Carlo of the cubic SDE ---- */
typedef struct {
    uint64_t s[4];
} xoshiro;

static uint64_t rotl(uint64_t x, int k) {
    return (x << k) | (x >> (64 - k));
}

static uint64_t xoshiro_next(xoshiro *r) {
    uint64_t *s = r->s, out = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return out;
}

static void xoshiro_seed(xoshiro *r, uint64_t seed) {
    for (int i = 0; i < 4; i++) { /* splitmix64 */
        uint64_t z = (seed += 0x9E3779B97F4A7C15u);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
        r->s[i] = z ^ (z >> 31);
    }
}

static double open01(xoshiro *r) {
    return ((double)(xoshiro_next(r) >> 11) + 0.5) * 0x1.0p-53;
}

static double accel(const gp_model *m, double t, double x, double v) {
    double c = cos(m->omega * t);
    return -2 * m->zeta * v - (1 + m->eps * c) * (m->a1 * x + m->a3 * x * x * x) +
           (m->f0 - m->a0) + (m->f1 - m->eps * m->a0) * c;
}

typedef struct {
    double mean[2], cov[3];  /* sample moments */
    double se_mean[2], se_cov[3]; /* their standard errors (Gaussian approximation) */
} mc_moments;

static void monte_carlo(const gp_model *m, double D, double t0, double dt, double x0, double v0,
                        long paths, int sub, uint64_t seed, mc_moments *out) {
    xoshiro r;
    xoshiro_seed(&r, seed);
    double h = dt / sub, sq = sqrt(D * h);
    double s[5] = {0, 0, 0, 0, 0};
    for (long p = 0; p < paths; p += 2) {
        double X[2] = {x0, x0}, V[2] = {v0, v0};
        for (int k = 0; k < sub; k++) {
            double t = t0 + k * h;
            double u1 = open01(&r), u2 = open01(&r), R = sqrt(-2 * log(u1));
            double z[2] = {R * cos(2 * PI * u2), R * sin(2 * PI * u2)};
            for (int j = 0; j < 2; j++) {
                double dW = sq * z[j];
                double a0 = accel(m, t, X[j], V[j]);
                double xb = X[j] + V[j] * h, vb = V[j] + a0 * h + dW;
                double a1 = accel(m, t + h, xb, vb);
                X[j] += 0.5 * (V[j] + vb) * h;
                V[j] += 0.5 * (a0 + a1) * h + dW;
            }
        }
        for (int j = 0; j < 2; j++) {
            s[0] += X[j];
            s[1] += V[j];
            s[2] += X[j] * X[j];
            s[3] += X[j] * V[j];
            s[4] += V[j] * V[j];
        }
    }
    double n = (double)paths;
    double mx = s[0] / n, mv = s[1] / n;
    double vx = s[2] / n - mx * mx, cxv = s[3] / n - mx * mv, vv = s[4] / n - mv * mv;
    out->mean[0] = mx;
    out->mean[1] = mv;
    out->cov[0] = vx;
    out->cov[1] = cxv;
    out->cov[2] = vv;
    out->se_mean[0] = sqrt(vx / n);
    out->se_mean[1] = sqrt(vv / n);
    out->se_cov[0] = vx * sqrt(2 / n);
    out->se_cov[1] = sqrt((vx * vv + cxv * cxv) / n);
    out->se_cov[2] = vv * sqrt(2 / n);
}

/* |mc - q| <= 4 se + bias for all five moments. */
static void check_against_mc(const mc_moments *mc, const gp_gauss2 *q, double bias_mean,
                             double bias_rel, const char *what) {
    int ok = 1;
    for (int j = 0; j < 2; j++)
        ok &= fabs(mc->mean[j] - q->mean[j]) <= 4 * mc->se_mean[j] + bias_mean;
    double scale[3] = {q->cov[0], sqrt(q->cov[0] * q->cov[2]), q->cov[2]};
    for (int j = 0; j < 3; j++)
        ok &= fabs(mc->cov[j] - q->cov[j]) <= 4 * mc->se_cov[j] + bias_rel * scale[j];
    CHECK(ok);
    fprintf(ok ? stdout : stderr, "  %s: (MC - closure) / SE = %.2f %.2f | %.2f %.2f %.2f\n", what,
            (mc->mean[0] - q->mean[0]) / mc->se_mean[0],
            (mc->mean[1] - q->mean[1]) / mc->se_mean[1],
            (mc->cov[0] - q->cov[0]) / mc->se_cov[0], (mc->cov[1] - q->cov[1]) / mc->se_cov[1],
            (mc->cov[2] - q->cov[2]) / mc->se_cov[2]);
}

static void check_rel(const double *got, const double *ref, int n, double rtol) {
    for (int j = 0; j < n; j++)
        CHECK_CLOSE(got[j], ref[j], rtol * fabs(ref[j]));
}

int main(void) {
    gp_error err;
    const double D = 0.0036;
    gp_model m = c2_model();
    const double T = 2 * PI / m.omega, dt = T / 4;
    const double starts[4][2] = {{-0.9, 0.0}, {-1.5, 0.3}, {0.2, -0.4}, {-1.2, -0.5}};

    /* 1a. Linear, constant stiffness: analytic mean and closed-form covariance. */
    {
        gp_model lin = m;
        lin.a3 = 0;
        lin.eps = 0;
        for (int i = 0; i < 4; i++) {
            for (int phase = 0; phase < 4; phase++) {
                double t0 = phase * dt, x0 = starts[i][0], v0 = starts[i][1];
                gp_gauss2 q;
                gp_status st = gp_closure_transition(&lin, D, t0, dt, x0, v0, &q, &err);
                CHECK(st == GP_OK);
                double mean[2], cov[3];
                linear_mean(&lin, t0, dt, x0, v0, mean);
                gp_cf_covariance_contact(lin.a1, 2 * lin.zeta, D, dt, cov);
                CHECK_CLOSE(q.mean[0], mean[0], 1e-9);
                CHECK_CLOSE(q.mean[1], mean[1], 1e-9);
                check_rel(q.cov, cov, 3, 1e-7);
            }
        }
    }
    /* 1b. Linear, time-varying stiffness (eps = 0.065): RK4 of the mean and Lyapunov
     * equations, 20000 steps (h ~ 7e-5: RK4 error ~ h^4 ~ 1e-17). */
    {
        gp_model lin = m;
        lin.a3 = 0;
        for (int i = 0; i < 4; i++) {
            double t0 = (0.3 + i) * dt, x0 = starts[i][0], v0 = starts[i][1];
            gp_gauss2 q;
            CHECK(gp_closure_transition(&lin, D, t0, dt, x0, v0, &q, &err) == GP_OK);
            double ref[5];
            linear_rk4(&lin, D, t0, dt, x0, v0, 20000, ref);
            CHECK_CLOSE(q.mean[0], ref[0], 1e-9);
            CHECK_CLOSE(q.mean[1], ref[1], 1e-9);
            check_rel(q.cov, ref + 2, 3, 1e-7);
        }
    }
    /* 2. D -> 0: the mean is the deterministic step of the cubic model. */
    {
        gp_flow_opts fo;
        gp_flow_opts_default(&fo);
        for (int i = 0; i < 4; i++) {
            gp_gauss2 q;
            CHECK(gp_closure_transition(&m, 1e-12, 0.5, dt, starts[i][0], starts[i][1], &q,
                                        &err) == GP_OK);
            gp_state s = {starts[i][0], starts[i][1], GP_FREE};
            CHECK(gp_model_flow(&m, &fo, 0.5, 0.5 + dt, &s, NULL, &err) == GP_OK);
            CHECK_CLOSE(q.mean[0], s.x, 1e-8);
            CHECK_CLOSE(q.mean[1], s.v, 1e-8);
        }
    }
    /* 3. Monte Carlo: first the linear model (exact moments known), then the cubic one. */
    {
        const long paths = 100000;
        const int sub = 200;
        gp_model lin = m;
        lin.a3 = 0;
        gp_gauss2 q;
        mc_moments mc;
        CHECK(gp_closure_transition(&lin, D, 0.0, dt, -0.9, 0.0, &q, &err) == GP_OK);
        monte_carlo(&lin, D, 0.0, dt, -0.9, 0.0, paths, sub, 7, &mc);
        check_against_mc(&mc, &q, 0.0, 0.0, "linear (-0.9, 0)");
        for (int i = 0; i < 4; i++) {
            double t0 = i * dt; /* different phases of the period */
            CHECK(gp_closure_transition(&m, D, t0, dt, starts[i][0], starts[i][1], &q, &err) ==
                  GP_OK);
            monte_carlo(&m, D, t0, dt, starts[i][0], starts[i][1], paths, sub, 100 + i, &mc);
            char what[64];
            snprintf(what, sizeof what, "cubic (%g, %g) at t0 = %.3f", starts[i][0],
                     starts[i][1], t0);
            check_against_mc(&mc, &q, D * D, D, what);
        }
    }
    /* 4. Errors: wrong model, bad arguments, and the positive-definiteness contract. */
    {
        gp_gauss2 q;
        gp_model pw = m;
        pw.type = GP_MODEL_PIECEWISE;
        CHECK(gp_closure_transition(&pw, D, 0, dt, 0, 0, &q, &err) == GP_ERR_INVALID);
        CHECK(gp_closure_transition(&m, 0.0, 0, dt, 0, 0, &q, &err) == GP_ERR_INVALID);
        CHECK(gp_closure_transition(&m, D, 0, -dt, 0, 0, &q, NULL) == GP_ERR_INVALID);
        CHECK(gp_closure_transition(&m, D, 0, dt, NAN, 0, &q, &err) == GP_ERR_INVALID);
        /* A step of 1e-9: var_x ~ D dt^3 / 3 ~ 1e-30 is far below the rounding of
         * m20 - m10^2, so the covariance is noise: it must be reported, or be valid. */
        gp_status st = gp_closure_transition(&m, D, 0, 1e-9, -0.9, 0.3, &q, &err);
        if (st == GP_OK)
            CHECK(q.cov[0] > 0 && q.cov[2] > 0 && q.cov[0] * q.cov[2] > q.cov[1] * q.cov[1]);
        else
            CHECK(st == GP_ERR_NUMERIC && strstr(err.message, "not positive definite") &&
                  strstr(err.message, "(x, v) = (-0.9"));
        /* Far beyond the saddle the softening cubic diverges in finite time: the
         * integration fails and the message names the start point. */
        st = gp_closure_transition(&m, D, 0, 50 * T, -3.0, -2.0, &q, &err);
        CHECK(st != GP_OK);
        CHECK(strstr(err.message, "(x, v) = (-3") != NULL);
    }
    return gp_test_finish("test_closure");
}
