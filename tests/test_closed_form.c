/* Closed-form transition covariances (MODELS.md §3.2) against an independent computation:
 * the Lyapunov equation P' = A P + P A^T + B B^T, P(0) = 0, A = [[0, 1], [-kappa, -alpha]],
 * B = (0, sqrt D), integrated with a classical RK4 of fixed small steps (long double).
 *
 * Tolerance. The formulas are exact for the linear system, so the difference is the
 * evaluation error (a few ulp, about one digit lost at worst by the second differences
 * of closed_form.c) plus the reference's error. RK4 with |lambda| h <= 1e-3 has a global
 * error ~ (|lambda| h)^4 |lambda| t / 120 < 1e-12 relative for |lambda| t <= 60, and each
 * reference is checked by step doubling (the estimated error must be below 1e-12 of the
 * scale). A tolerance of 1e-9 relative therefore leaves a wide margin for rounding while
 * any wrong branch, sign or factor (an O(1) error) or a cancelling formula (which loses
 * about log10(1/(alpha kappa dt^3)) digits, all of them at alpha dt = 1e-8) fails.
 * The covariance cov_xv is compared relative to sqrt(var_x var_v): it passes through zero
 * (g(dt) = 0) where a relative test of it alone would be meaningless. */
#include "pi/source/transition.h"
#include "testutil.h"

#include <math.h>
#include <stdint.h>

static const double PI = 3.14159265358979323846;

typedef long double ld;

static void lyapunov_rhs(ld kappa, ld alpha, ld D, const ld p[3], ld d[3]) {
    d[0] = 2 * p[1];
    d[1] = p[2] - kappa * p[0] - alpha * p[1];
    d[2] = -2 * kappa * p[1] - 2 * alpha * p[2] + D;
}

static void rk4_lyapunov(double kappa, double alpha, double D, double dt, long n, ld p[3]) {
    ld h = (ld)dt / n, k1[3], k2[3], k3[3], k4[3], q[3];
    p[0] = p[1] = p[2] = 0;
    for (long i = 0; i < n; i++) {
        lyapunov_rhs(kappa, alpha, D, p, k1);
        for (int j = 0; j < 3; j++)
            q[j] = p[j] + h / 2 * k1[j];
        lyapunov_rhs(kappa, alpha, D, q, k2);
        for (int j = 0; j < 3; j++)
            q[j] = p[j] + h / 2 * k2[j];
        lyapunov_rhs(kappa, alpha, D, q, k3);
        for (int j = 0; j < 3; j++)
            q[j] = p[j] + h * k3[j];
        lyapunov_rhs(kappa, alpha, D, q, k4);
        for (int j = 0; j < 3; j++)
            p[j] += h / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
    }
}

/* Reference covariance with |lambda| h <= 1e-3 (lambda: the larger root magnitude, at least
 * 1/dt); checks its own accuracy by step doubling. */
static void reference(double kappa, double alpha, double D, double dt, double ref[3]) {
    double lam = fmax(fmax(alpha, sqrt(kappa)), 1.0 / dt) * dt;
    long n = (long)(1000.0 * lam) + 1000;
    ld p1[3], p2[3];
    rk4_lyapunov(kappa, alpha, D, dt, n, p1);
    rk4_lyapunov(kappa, alpha, D, dt, 2 * n, p2);
    double scale[3] = {(double)p2[0], sqrtl(p2[0] * p2[2]), (double)p2[2]};
    for (int j = 0; j < 3; j++) {
        CHECK(fabsl(p2[j] - p1[j]) / 15 <= 1e-12 * scale[j]); /* Richardson error estimate */
        ref[j] = (double)p2[j];
    }
}

static int compare(const double got[3], const double ref[3], double rtol) {
    double scale[3] = {ref[0], sqrt(ref[0] * ref[2]), ref[2]};
    int ok = 1;
    for (int j = 0; j < 3; j++)
        ok &= fabs(got[j] - ref[j]) <= rtol * scale[j];
    return ok;
}

static void check_contact(double kappa, double alpha, double dt, const char *what) {
    const double D = 0.37;
    double cov[3], ref[3];
    gp_cf_covariance_contact(kappa, alpha, D, dt, cov);
    reference(kappa, alpha, D, dt, ref);
    int ok = compare(cov, ref, 1e-9);
    CHECK(ok);
    if (!ok)
        fprintf(stderr, "  contact %s: kappa %.17g alpha %.17g dt %.17g\n"
                        "    got (%.17g, %.17g, %.17g)\n    ref (%.17g, %.17g, %.17g)\n",
                what, kappa, alpha, dt, cov[0], cov[1], cov[2], ref[0], ref[1], ref[2]);
    CHECK(cov[0] > 0 && cov[2] > 0 && cov[0] * cov[2] - cov[1] * cov[1] > 0);
}

static void check_free(double alpha, double dt, const char *what) {
    const double D = 0.0036;
    double cov[3], ref[3];
    gp_cf_covariance_free(alpha, D, dt, cov);
    reference(0.0, alpha, D, dt, ref);
    int ok = compare(cov, ref, 1e-9);
    CHECK(ok);
    if (!ok)
        fprintf(stderr, "  free %s: alpha %.17g dt %.17g\n    got (%.17g, %.17g, %.17g)\n"
                        "    ref (%.17g, %.17g, %.17g)\n",
                what, alpha, dt, cov[0], cov[1], cov[2], ref[0], ref[1], ref[2]);
}

/* The source's under-damped formulas as printed (MODELS.md §3.2), for a well-conditioned step. */
static void source_formula(double kappa, double alpha, double G0, double dt, double cov[3]) {
    double w0 = sqrt(kappa), z = alpha / (2 * w0), wd = w0 * sqrt(1 - z * z);
    double ex = exp(-2 * z * w0 * dt), s2 = sin(2 * wd * dt), c2 = cos(2 * wd * dt);
    cov[0] = G0 / (4 * z * w0 * w0 * w0) *
             (1 - ex * (w0 * w0 / (wd * wd) + z * w0 / wd * s2 - z * z * w0 * w0 / (wd * wd) * c2));
    cov[2] = G0 / (4 * z * w0) *
             (1 - ex * (w0 * w0 / (wd * wd) - z * w0 / wd * s2 - z * z * w0 * w0 / (wd * wd) * c2));
    double s = sin(wd * dt);
    cov[1] = G0 / (2 * wd * wd) * ex * s * s;
}

/* A small generator for the parameter sweep (splitmix64). */
static double uniform01(uint64_t *s) {
    uint64_t z = (*s += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    z ^= z >> 31;
    return (double)(z >> 11) * 0x1.0p-53;
}

int main(void) {
    const double T3 = 2 * PI / 0.85; /* C3a period */

    /* Under-damped (C3 contact stiffnesses and damping, steps T/12 and longer). */
    check_contact(1.2, 0.1, T3 / 12, "C3 kappa1, T/12");
    check_contact(0.8, 0.1, T3 / 12, "C3 kappa2, T/12");
    check_contact(1.0, 0.1, 2.0, "z = 0.05, dt = 2");
    check_contact(1.0, 0.1, 20.0, "z = 0.05, dt = 20");
    check_contact(4.0, 0.5, 7.3, "z = 0.125, several periods");
    /* Critically damped, exactly and within 1e-9. */
    check_contact(1.0, 2.0, 0.5, "z = 1");
    check_contact(1.0, 2.0, 5.0, "z = 1, long");
    check_contact(1.0, 2.0 * (1 + 1e-9), 0.5, "z = 1 + 1e-9");
    check_contact(1.0, 2.0 * (1 - 1e-9), 0.5, "z = 1 - 1e-9");
    check_contact(1.0, 2.0 * (1 + 1e-9), 8.0, "z = 1 + 1e-9, long");
    check_contact(1.0, 2.0 * (1 - 1e-9), 8.0, "z = 1 - 1e-9, long");
    check_contact(1e-4, 0.02, 1.0, "z = 1, small kappa");
    /* Over-damped, including the small equivalent stiffness of a regime-changing step. */
    check_contact(0.01, 1.0, 0.5, "z = 5");
    check_contact(0.01, 1.0, 5.0, "z = 5, long");
    check_contact(0.01, 1.0, 50.0, "z = 5, very long");
    check_contact(1e-3, 0.1, T3 / 12, "kappa_e small (z = 1.58)");
    check_contact(1e-8, 0.1, T3 / 12, "kappa_e tiny (z = 500)");
    check_contact(1e-8, 0.1, 500.0, "kappa_e tiny, alpha dt = 50");
    /* Tiny damping over the step: alpha dt = 1e-8 (the printed formula loses all digits). */
    check_contact(1.0, 1e-8, 1.0, "alpha dt = 1e-8");
    check_contact(1.0, 1e-8, 10.0, "alpha dt = 1e-7, several radians");
    check_contact(1e-6, 1e-8, 1.0, "alpha dt = 1e-8, kappa dt^2 = 1e-6");

    /* The printed formula agrees where it is well conditioned (same physics, same D). */
    {
        double a[3], b[3];
        gp_cf_covariance_contact(1.2, 0.1, 0.5, T3 / 12, a);
        source_formula(1.2, 0.1, 0.5, T3 / 12, b);
        /* printed form cancels by about 1/(alpha kappa dt^3) ~ 50: 1e-12 is ample */
        CHECK(compare(a, b, 1e-12));
    }

    /* Zero stiffness. */
    check_free(0.1, T3 / 12, "C3 separation, T/12");
    check_free(0.05, 2 * PI / 100, "C4, T/100");
    check_free(5.0, 3.0, "alpha dt = 15");
    check_free(1.0, 1.0, "alpha dt = 1 (series / closed switch)");
    check_free(1e-8, 1.0, "alpha dt = 1e-8");
    check_free(0.3, 1e-3, "short step");
    {
        /* alpha -> 0: the pure Wiener limits D dt^3/3, D dt^2/2, D dt (corrections O(alpha dt)). */
        double cov[3], D = 0.01, dt = 0.7;
        gp_cf_covariance_free(1e-13, D, dt, cov);
        CHECK_CLOSE(cov[0], D * dt * dt * dt / 3, 1e-11 * cov[0]);
        CHECK_CLOSE(cov[1], D * dt * dt / 2, 1e-11 * cov[1]);
        CHECK_CLOSE(cov[2], D * dt, 1e-11 * cov[2]);
        gp_cf_covariance_free(0.0, D, dt, cov);
        CHECK_CLOSE(cov[0], D * dt * dt * dt / 3, 1e-15 * cov[0]);
        gp_cf_covariance_contact(0.0, 0.0, D, dt, cov);
        CHECK_CLOSE(cov[0], D * dt * dt * dt / 3, 1e-15 * cov[0]);
        CHECK_CLOSE(cov[2], D * dt, 1e-15 * cov[2]);
        /* Long times: stationary values D/(2 alpha kappa), 0, D/(2 alpha). */
        gp_cf_covariance_contact(0.5, 0.4, D, 400.0, cov);
        CHECK_CLOSE(cov[0], D / (2 * 0.4 * 0.5), 1e-13 * cov[0]);
        CHECK_CLOSE(cov[1], 0.0, 1e-30);
        CHECK_CLOSE(cov[2], D / (2 * 0.4), 1e-13 * cov[2]);
    }

    /* A sweep across the regimes (fixed seed): alpha dt in [1e-9, 50], kappa dt^2 in
     * [1e-10, 1e3] or near critical, dt in [1e-3, 10], |lambda| dt <= 50. */
    {
        uint64_t s = 12345;
        int done = 0;
        while (done < 120) {
            double dt = pow(10.0, -3.0 + 4.0 * uniform01(&s));
            double alpha = pow(10.0, -9.0 + 10.7 * uniform01(&s)) / dt;
            double r = uniform01(&s), kappa;
            if (r < 0.25)
                kappa = 0.25 * alpha * alpha * (1 + (uniform01(&s) - 0.5) * pow(10.0, -11 + 10 * uniform01(&s)));
            else
                kappa = pow(10.0, -10.0 + 13.0 * uniform01(&s)) / (dt * dt);
            if (fmax(alpha, sqrt(kappa)) * dt > 50)
                continue;
            check_contact(kappa, alpha, dt, "sweep");
            done++;
        }
    }

    /* Edge values: dt = 0 gives zero; arguments out of range give NaN. */
    {
        double cov[3];
        gp_cf_covariance_contact(1.0, 0.1, 1.0, 0.0, cov);
        CHECK(cov[0] == 0 && cov[1] == 0 && cov[2] == 0);
        gp_cf_covariance_contact(-1.0, 0.1, 1.0, 1.0, cov);
        CHECK(isnan(cov[0]) && isnan(cov[1]) && isnan(cov[2]));
        gp_cf_covariance_free(0.1, 1.0, -1.0, cov);
        CHECK(isnan(cov[0]));
        gp_cf_covariance_free(NAN, 1.0, 1.0, cov);
        CHECK(isnan(cov[2]));
    }
    return gp_test_finish("test_closed_form");
}
