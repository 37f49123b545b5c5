/* The Lyapunov exponents of the noisy system (gp_lyapunov_noisy, docs/CHAOS.md §6):
 *  - linear oscillator x'' + 2 zeta x' + x = f1 cos wt + xi (smooth model, eps = a3 = 0):
 *    the variational equation does not see additive noise, so every path has the
 *    deterministic exponents. Overdamped (zeta = 1.25: roots -0.5 and -2): -0.5 and -2 to
 *    1e-6 on every path. Underdamped (zeta = 0.05): each path's exponents equal those of the
 *    noise-free gp_lyapunov_spectrum with the same transient and periods to 1e-7 (the first
 *    column's growth does not depend on how often QR is done), their sum is -2 zeta to 1e-9,
 *    and both are -zeta to 1e-3 (the complex pair's oscillation, log cond V / t);
 *  - piecewise model C3a with noise (docs/MODELS.md §2.2): the sum of the exponents is -alpha
 *    on every path (trace of J constant, saltation det 1 at kinks and switches), to 1e-9;
 *    and the largest exponent of each path against twin trajectories with the same noise,
 *    1e-7 apart along the first QR column's start, renormalised every period, by the
 *    closed-form flow gp_model_flow (independent code), to 1e-5;
 *  - rattle model C4 with noise (§2.3): the sum is -alpha + ln(s^2) x the paths' impact rate,
 *    to 1e-9 (the impact saltations along noisy paths);
 *  - the same bits with 1 and 2 threads; D = 0 gives equal paths (standard error 0).
 * Cost: about 2 s of CPU. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/bifurcation.h"
#include "mc/normal.h"
#include "testutil.h"

#define TWO_PI 6.28318530717958647692

static gp_model linear(double zeta) {
    gp_model m;
    memset(&m, 0, sizeof m);
    m.type = GP_MODEL_SMOOTH;
    m.zeta = zeta;
    m.omega = 1.0;
    m.a1 = 1.0;
    m.f1 = 0.3;
    return m;
}

static gp_model c3a(void) {
    gp_model m;
    memset(&m, 0, sizeof m);
    m.type = GP_MODEL_PIECEWISE;
    m.omega = 0.85;
    m.alpha = 0.1;
    m.f0 = 0.4;
    m.f1 = 0.1;
    m.kappa1 = 1.2;
    m.kappa2 = 0.8;
    m.duty = 0.5;
    return m;
}

static void test_linear(void) {
    gp_noisy_lyap_opts o;
    gp_noisy_lyap_opts_default(&o);
    o.samples = 4;
    o.periods = 100;
    o.steps_per_period = 20;
    const double start[2] = {0.3, -0.2};
    gp_error err;
    gp_error_clear(&err);
    gp_noisy_lyap_result r;
    /* overdamped: real exponents -0.5, -2 */
    gp_model m = linear(1.25);
    CHECK(gp_lyapunov_noisy(&m, 0.05, &o, 0.0, start, &r, &err) == GP_OK);
    for (long k = 0; k < r.samples; k++) {
        CHECK_CLOSE(r.per_sample[k * 2], -0.5, 1e-6);
        CHECK_CLOSE(r.per_sample[k * 2 + 1], -2.0, 1e-6);
    }
    CHECK(r.se[0] < 1e-8 && r.se[1] < 1e-8);
    gp_noisy_lyap_result_free(&r);
    /* underdamped: the noise-free spectrum with the same periods */
    m = linear(0.05);
    CHECK(gp_lyapunov_noisy(&m, 0.05, &o, 0.0, start, &r, &err) == GP_OK);
    gp_lyap_opts lo;
    gp_lyap_opts_default(&lo);
    lo.transient = o.transient;
    lo.periods = o.periods;
    lo.flow = o.flow;
    gp_lyap_result det;
    CHECK(gp_lyapunov_spectrum(&m, &lo, 0.0, start, &det, &err) == GP_OK);
    for (long k = 0; k < r.samples; k++) {
        CHECK_CLOSE(r.per_sample[k * 2], det.per_time[0], 1e-7);
        CHECK_CLOSE(r.per_sample[k * 2 + 1], det.per_time[1], 1e-7);
        CHECK_CLOSE(r.per_sample[k * 2] + r.per_sample[k * 2 + 1], -0.1, 1e-9);
        CHECK_CLOSE(r.per_sample[k * 2], -0.05, 1e-3);
    }
    printf("linear, zeta 0.05, with noise: %.10f %.10f (noise-free %.10f %.10f)\n", r.mean[0],
           r.mean[1], det.per_time[0], det.per_time[1]);
    gp_lyap_result_free(&det);
    gp_noisy_lyap_result_free(&r);
}

/* lambda1 of path k from twin trajectories with the same kicks, closed-form flow. */
static double twin(const gp_model *m, double D, const gp_noisy_lyap_opts *o, const double *start,
                   long k) {
    const double T = gp_model_period(m), h = T / o->steps_per_period, sigma = sqrt(D * h);
    const double d0 = 1e-7;
    gp_mc_rng rng;
    gp_mc_rng_init(&rng, o->seed);
    gp_state a = {start[0], start[1], GP_FREE};
    /* along the first QR column's start e1: a finite-time estimate depends on the direction
       (it aligns with the most expanding one only gradually: O(1) in the log over the run,
       1e-3 in the rate after 150 periods when started along (1, 1) instead) */
    gp_state b = {start[0] + d0, start[1], GP_FREE};
    gp_error err;
    double sum = 0, z[4];
    unsigned long j = 0;
    for (long i = 0; i < o->transient + o->periods; i++) {
        for (int q = 0; q < o->steps_per_period; q++, j++) {
            const double ta = i * T + q * h, tb = q + 1 == o->steps_per_period ? (i + 1) * T : ta + h;
            if (gp_model_flow(m, NULL, ta, tb, &a, NULL, &err) != GP_OK ||
                gp_model_flow(m, NULL, ta, tb, &b, NULL, &err) != GP_OK)
                return NAN;
            if (j % 4 == 0)
                gp_mc_normal4(&rng, (uint32_t)(j / 4), GP_MC_STREAM_STEP, (uint64_t)k, z);
            a.v += sigma * z[j % 4];
            b.v += sigma * z[j % 4];
        }
        const double dx = b.x - a.x, dv = b.v - a.v, d = hypot(dx, dv);
        if (i >= o->transient)
            sum += log(d / d0);
        b.x = a.x + dx * d0 / d;
        b.v = a.v + dv * d0 / d;
    }
    return sum / (o->periods * T);
}

static void test_piecewise(void) {
    gp_noisy_lyap_opts o;
    gp_noisy_lyap_opts_default(&o);
    o.samples = 4;
    o.periods = 150;
    o.steps_per_period = 24;
    const double start[2] = {1.1, 0.0}, D = 0.0009 * TWO_PI; /* C3a: r = 0.0009, D = 2 pi r */
    gp_model m = c3a();
    gp_error err;
    gp_error_clear(&err);
    gp_noisy_lyap_result r;
    CHECK(gp_lyapunov_noisy(&m, D, &o, 0.0, start, &r, &err) == GP_OK);
    for (long k = 0; k < r.samples; k++) {
        CHECK_CLOSE(r.per_sample[k * 2] + r.per_sample[k * 2 + 1], -0.1, 1e-9);
        const double l_twin = twin(&m, D, &o, start, k);
        printf("C3a with noise, path %ld: lambda1 %.6f, twin trajectories %.6f\n", k,
               r.per_sample[k * 2], l_twin);
        CHECK_CLOSE(r.per_sample[k * 2], l_twin, 1e-5);
    }
    /* the noise moves the largest exponent off the noise-free -alpha/2 */
    printf("C3a with noise: lambda1 %.5f +- %.5f\n", r.mean[0], r.se[0]);
    /* threads: the same bits */
    gp_noisy_lyap_result r1;
    o.threads = 1;
    CHECK(gp_lyapunov_noisy(&m, D, &o, 0.0, start, &r1, &err) == GP_OK);
    o.threads = 2;
    gp_noisy_lyap_result r2;
    CHECK(gp_lyapunov_noisy(&m, D, &o, 0.0, start, &r2, &err) == GP_OK);
    CHECK(memcmp(r1.per_sample, r2.per_sample, (size_t)o.samples * 2 * sizeof(double)) == 0);
    gp_noisy_lyap_result_free(&r1);
    gp_noisy_lyap_result_free(&r2);
    /* D = 0: every path is the deterministic one */
    CHECK(gp_lyapunov_noisy(&m, 0.0, &o, 0.0, start, &r1, &err) == GP_OK);
    CHECK(r1.se[0] == 0 && r1.se[1] == 0);
    gp_noisy_lyap_result_free(&r1);
    gp_noisy_lyap_result_free(&r);
}

static void test_rattle(void) {
    gp_model m;
    memset(&m, 0, sizeof m);
    m.type = GP_MODEL_RATTLE;
    m.omega = 1.0;
    m.alpha = 0.05;
    m.f0 = 0.1;
    m.f1 = 0.3;
    m.restitution = 0.9;
    gp_noisy_lyap_opts o;
    gp_noisy_lyap_opts_default(&o);
    o.samples = 4;
    o.periods = 100;
    o.steps_per_period = 20;
    const double start[2] = {0.0, 0.5};
    gp_error err;
    gp_error_clear(&err);
    gp_noisy_lyap_result r;
    CHECK(gp_lyapunov_noisy(&m, 0.005, &o, 0.0, start, &r, &err) == GP_OK);
    CHECK(r.stuck_paths == 0);
    CHECK(r.impacts > 100);
    const double rate = (double)r.impacts / (r.samples * r.time);
    CHECK_CLOSE(r.mean[0] + r.mean[1], -0.05 + log(0.81) * rate, 1e-9);
    printf("C4 with noise: lambda1 %.4f +- %.4f, %.3f impacts per period\n", r.mean[0], r.se[0],
           rate * TWO_PI);
    gp_noisy_lyap_result_free(&r);
}

int main(void) {
    test_linear();
    test_piecewise();
    test_rattle();
    return gp_test_finish("test_noisy_lyapunov");
}
