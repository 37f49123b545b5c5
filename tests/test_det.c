/* Tests of the deterministic response (det.h): time histories and Poincaré sections
 * of a linear forced oscillator against its exact solution, the stroboscopic index
 * range, the cycle detection on constructed sequences, and the aperiodic response of
 * the rattling model C4 (MODELS.md §2.3). */
#include <math.h>
#include <stdlib.h>

#include "det/det_impl.h"
#include "gearpi/det.h"
#include "reference_cases.h"
#include "testutil.h"

static const double PI = 3.14159265358979323846;

/* x'' + 2 zeta x' + k x = F0 + F1 cos(w t) as the smooth model with eps = a0 = a3 = 0. */
typedef struct linear {
    double zeta, k, F0, F1, w;
} linear;

static gp_model linear_model(const linear *l) {
    gp_model m = {0};
    m.type = GP_MODEL_SMOOTH;
    m.omega = l->w;
    m.zeta = l->zeta;
    m.eps = 0.0;
    m.a0 = 0.0;
    m.a1 = l->k;
    m.a3 = 0.0;
    m.f0 = l->F0;
    m.f1 = l->F1;
    return m;
}

/* Amplitudes of the periodic solution F0/k + A cos wt + B sin wt. */
static void periodic_amplitudes(const linear *l, double *A, double *B) {
    double d = l->k - l->w * l->w, c = 2.0 * l->zeta * l->w;
    double den = d * d + c * c;
    *A = l->F1 * d / den;
    *B = l->F1 * c / den;
}

/* Exact solution from (x0, v0) at t = 0 (under-damped homogeneous part); also the
 * envelope C = sqrt(C1^2 + C2^2) of the transient. */
static void linear_exact(const linear *l, double x0, double v0, double t, double *x, double *v,
                         double *C) {
    double A, B;
    periodic_amplitudes(l, &A, &B);
    double wd = sqrt(l->k - l->zeta * l->zeta);
    double C1 = x0 - l->F0 / l->k - A;
    double C2 = (v0 - l->w * B + l->zeta * C1) / wd;
    double e = exp(-l->zeta * t), c = cos(wd * t), s = sin(wd * t);
    *x = l->F0 / l->k + A * cos(l->w * t) + B * sin(l->w * t) + e * (C1 * c + C2 * s);
    *v = -A * l->w * sin(l->w * t) + B * l->w * cos(l->w * t) +
         e * ((-l->zeta * C1 + wd * C2) * c + (-l->zeta * C2 - wd * C1) * s);
    if (C)
        *C = hypot(C1, C2);
}

/* Global error of the default flow (rtol 1e-10, atol 1e-12 per step) for this damped
 * linear system: local errors do not grow; measured 4.5e-10 over the 60T section and
 * 1.5e-10 over the 10T history, so 1e-8 leaves a margin of 20. */
#define FLOW_TOL 1e-8

static void test_linear_poincare(void) {
    linear l = {0.05, 1.2, 0.15, 0.3, 1.1};
    gp_model m = linear_model(&l);
    gp_flow_opts fo;
    gp_flow_opts_default(&fo);
    const double T = gp_model_period(&m);
    CHECK_CLOSE(T, 2 * PI / 1.1, 1e-15);
    gp_state s0 = {-0.9, 0.4, GP_FREE};
    long k0;
    long n = gp_det_poincare_range(T, 0.0, 60.0 * T, &k0);
    CHECK(n == 61 && k0 == 0);
    double *t = malloc((size_t)n * sizeof *t);
    gp_state *s = malloc((size_t)n * sizeof *s);
    gp_error err;
    gp_error_clear(&err);
    CHECK(gp_det_poincare(&m, &fo, 0.0, s0, k0, n, t, s, &err) == GP_OK);
    double A, B;
    periodic_amplitudes(&l, &A, &B);
    const double xs = l.F0 / l.k + A, vs = l.w * B; /* the periodic state at t = kT */
    const double wd = sqrt(l.k - l.zeta * l.zeta);
    double worst = 0.0;
    int within_envelope = 1;
    for (long i = 0; i < n; i++) {
        double x, v, C;
        linear_exact(&l, s0.x, s0.v, t[i], &x, &v, &C);
        worst = fmax(worst, fmax(fabs(s[i].x - x), fabs(s[i].v - v)));
        /* distance to the periodic state is bounded by the transient's envelope */
        double env = exp(-l.zeta * t[i]) * C;
        if (fabs(s[i].x - xs) > env + FLOW_TOL ||
            fabs(s[i].v - vs) > env * hypot(l.zeta, wd) + FLOW_TOL)
            within_envelope = 0;
        if (fabs(t[i] - (double)i * T) > 1e-12 * (double)i * T)
            within_envelope = 0;
    }
    printf("linear oscillator: Poincare section vs exact, largest error %.3g over 60T\n", worst);
    CHECK(worst < FLOW_TOL);
    CHECK(within_envelope);
    /* converged to the analytic periodic state */
    double dist = hypot(s[n - 1].x - xs, s[n - 1].v - vs);
    printf("linear oscillator: distance to the periodic state at 60T %.3g\n", dist);
    CHECK(dist < 1e-6);
    CHECK(hypot(s[0].x - xs, s[0].v - vs) > 0.1); /* it did start far from it */
    free(t);
    free(s);
}

static void test_linear_trajectory(void) {
    linear l = {0.05, 1.2, 0.15, 0.3, 1.1};
    gp_model m = linear_model(&l);
    gp_flow_opts fo;
    gp_flow_opts_default(&fo);
    const double T = gp_model_period(&m);
    const long n = 401;
    double t[401];
    gp_state s[401];
    gp_state s0 = {0.3, -0.2, GP_FREE};
    gp_error err;
    gp_error_clear(&err);
    CHECK(gp_det_trajectory(&m, &fo, 0.0, 10.0 * T, s0, n, t, s, &err) == GP_OK);
    double worst = 0.0, worst_t = 0.0;
    for (long i = 0; i < n; i++) {
        double x, v;
        linear_exact(&l, s0.x, s0.v, t[i], &x, &v, NULL);
        worst = fmax(worst, fmax(fabs(s[i].x - x), fabs(s[i].v - v)));
        worst_t = fmax(worst_t, fabs(t[i] - (double)i * 10.0 * T / (double)(n - 1)));
    }
    printf("linear oscillator: time history vs exact, largest error %.3g\n", worst);
    CHECK(worst < FLOW_TOL);
    CHECK(worst_t < 1e-12);
    CHECK(t[0] == 0.0 && t[n - 1] == 10.0 * T);
    CHECK(s[0].x == s0.x && s[0].v == s0.v);

    /* states at chosen instants: the same trajectory, repeated instants allowed */
    double times[5] = {0.25 * T, 0.25 * T, 7.5, 3.0 * T, 10.0 * T};
    gp_state at[5];
    CHECK(gp_det_states_at(&m, &fo, 0.0, s0, 5, times, at, &err) == GP_OK);
    for (int i = 0; i < 5; i++) {
        double x, v;
        linear_exact(&l, s0.x, s0.v, times[i], &x, &v, NULL);
        CHECK_CLOSE(at[i].x, x, FLOW_TOL);
        CHECK_CLOSE(at[i].v, v, FLOW_TOL);
    }
    CHECK(at[0].x == at[1].x && at[0].v == at[1].v);
    /* a start time that is not 0: the phase of the excitation is absolute (MODELS.md §1) */
    double t2[1] = {T + 1.0};
    gp_state from_T, direct;
    gp_state sT = s[40]; /* the state at t = T */
    CHECK(gp_det_states_at(&m, &fo, T, sT, 1, t2, &from_T, &err) == GP_OK);
    double x, v;
    linear_exact(&l, s0.x, s0.v, T + 1.0, &x, &v, NULL);
    direct.x = x;
    direct.v = v;
    CHECK_CLOSE(from_T.x, direct.x, FLOW_TOL);
    CHECK_CLOSE(from_T.v, direct.v, FLOW_TOL);

    /* rejected input */
    double bad_order[2] = {2.0, 1.0};
    CHECK(gp_det_states_at(&m, &fo, 0.0, s0, 2, bad_order, at, &err) == GP_ERR_INVALID);
    double before[1] = {-0.5};
    CHECK(gp_det_states_at(&m, &fo, 0.0, s0, 1, before, at, &err) == GP_ERR_INVALID);
    double rounding[1] = {5.0 - 1e-15};
    CHECK(gp_det_states_at(&m, &fo, 5.0, s0, 1, rounding, at, &err) == GP_OK);
    CHECK(at[0].x == s0.x && at[0].v == s0.v);
    CHECK(gp_det_trajectory(&m, &fo, 1.0, 1.0, s0, 3, t, s, &err) == GP_ERR_INVALID);
    CHECK(gp_det_trajectory(&m, &fo, 0.0, 1.0, s0, 1, t, s, &err) == GP_ERR_INVALID);
    gp_state nan_start = {NAN, 0.0, GP_FREE};
    CHECK(gp_det_states_at(&m, &fo, 0.0, nan_start, 1, times, at, &err) == GP_ERR_INVALID);
}

static void test_poincare_range(void) {
    long k0 = -1;
    CHECK(gp_det_poincare_range(2 * PI, 0.0, 300.0, &k0) == 48 && k0 == 0);
    CHECK(gp_det_poincare_range(2 * PI, 0.5 * 2 * PI, 0.9 * 2 * PI, &k0) == 0);
    CHECK(gp_det_poincare_range(2 * PI, 1.0, 300.0, &k0) == 47 && k0 == 1);
    CHECK(gp_det_poincare_range(0.0, 0.0, 1.0, &k0) == 0);
    CHECK(gp_det_poincare_range(1.0, 2.0, 1.0, &k0) == 0);
    /* whole periods computed in floating point must count both ends */
    int all = 1;
    const double T = 2 * PI / 0.75;
    for (int k = 0; k <= 2000; k++) {
        long n = gp_det_poincare_range(T, (double)k * T, (double)(k + 3) * T, &k0);
        if (n != 4 || k0 != k)
            all = 0;
        n = gp_det_poincare_range(T, 0.1 * k * T, 0.1 * k * T + 2.5 * T, &k0);
        if (n < 2 || n > 3)
            all = 0;
    }
    CHECK(all);
}

static void test_cycle_period(void) {
    gp_state pts[20];
    for (int i = 0; i < 20; i++)
        pts[i] = (gp_state){1.0, 2.0, GP_FREE};
    CHECK(gp_det_cycle_period(pts, 20, 8, 1e-9) == 1);
    CHECK(gp_det_cycle_period(pts, 1, 8, 1e-9) == 0);
    for (int i = 0; i < 20; i++) /* period 3 */
        pts[i] = (gp_state){(double)(i % 3), 0.5 * (double)(i % 3), GP_FREE};
    CHECK(gp_det_cycle_period(pts, 20, 8, 1e-9) == 3);
    CHECK(gp_det_cycle_period(pts, 20, 2, 1e-9) == 0); /* not looked for */
    CHECK(gp_det_cycle_period(pts, 5, 8, 1e-9) == 0);  /* needs two whole cycles */
    for (int i = 0; i < 20; i++)                       /* period 8 */
        pts[i] = (gp_state){sin((double)(i % 8)), cos((double)(i % 8)), GP_FREE};
    CHECK(gp_det_cycle_period(pts, 16, 8, 1e-9) == 8);
    CHECK(gp_det_cycle_period(pts, 15, 8, 1e-9) == 0);
    CHECK(gp_det_cycle_period(pts, 16, 7, 1e-9) == 0);
    /* period 2 with points closer than tol counts as period 1 only if they are */
    for (int i = 0; i < 20; i++)
        pts[i] = (gp_state){i % 2 ? 1e-8 : 0.0, 0.0, GP_FREE};
    CHECK(gp_det_cycle_period(pts, 20, 8, 1e-6) == 1);
    CHECK(gp_det_cycle_period(pts, 20, 8, 1e-9) == 2);
    /* one close return is not a cycle: 5, 0, 1, 0 returns once with p = 2 */
    gp_state once[4] = {{5, 0, 0}, {0, 0, 0}, {1, 0, 0}, {0, 0, 0}};
    CHECK(gp_det_cycle_period(once, 4, 8, 1e-6) == 0);
    /* a geometric approach settles when successive states differ by less than tol */
    for (int i = 0; i < 20; i++)
        pts[i] = (gp_state){pow(0.5, i), 0.0, GP_FREE};
    CHECK(gp_det_cycle_period(pts, 20, 8, 1e-5) == 1); /* |0.5^19 - 0.5^18| = 1.9e-6 */
    CHECK(gp_det_cycle_period(pts, 20, 8, 1e-6) == 0);
    gp_state a = {0, 0, 0}, b = {3, 4, 0};
    CHECK_CLOSE(gp_det_distance(&a, &b), 5.0, 1e-15);
}

/* C4 (MODELS.md §2.3): the response from (0, 0.5) is aperiodic; its section at t = kT up to
 * t = 300 is not a finite set, and the trajectory stays in the gap |x| <= 1. */
static void test_rattle_aperiodic(double s) {
    gp_model m = gp_test_rattle_model(0.05, 0.1, 0.3, s);
    gp_flow_opts fo;
    gp_flow_opts_default(&fo);
    gp_error err;
    gp_error_clear(&err);
    const double T = gp_model_period(&m);
    CHECK_CLOSE(T, 2 * PI, 1e-15);
    long k0;
    long n = gp_det_poincare_range(T, 0.0, 300.0, &k0);
    CHECK(n == 48);
    gp_state pts[48];
    gp_state s0 = {0.0, 0.5, GP_FREE};
    gp_status st = gp_det_poincare(&m, &fo, 0.0, s0, k0, n, NULL, pts, &err);
    CHECK(st == GP_OK);
    if (st != GP_OK) {
        fprintf(stderr, "C4 s = %g: %s\n", s, err.message);
        return;
    }
    /* distinct points (more than 1e-3 apart from all others) after 8 periods */
    int distinct = 0, periodic = 0;
    for (long i = 8; i < n; i++) {
        int alone = 1;
        for (long j = 8; j < n && alone; j++)
            if (j != i && gp_det_distance(&pts[i], &pts[j]) < 1e-3)
                alone = 0;
        distinct += alone;
    }
    for (long len = 16; len <= n - 8; len++)
        if (gp_det_cycle_period(pts + 8, len, 8, 1e-3))
            periodic = 1;
    printf("C4 s = %g: %d of %ld section points after 8T are isolated (1e-3)\n", s, distinct,
           n - 8);
    CHECK(distinct >= 30);
    CHECK(!periodic);

    long nh = 4801;
    gp_state *h = malloc((size_t)nh * sizeof *h);
    CHECK(gp_det_trajectory(&m, &fo, 0.0, 300.0, s0, nh, NULL, h, &err) == GP_OK);
    double xmax = 0.0;
    for (long i = 0; i < nh; i++)
        xmax = fmax(xmax, fabs(h[i].x));
    CHECK(xmax <= 1.0 + 1e-9);
    CHECK(xmax > 0.9); /* it does reach the walls */
    free(h);
}

/* C3 (MODELS.md §2.2): a time history with 100 samples per period passes the stiffness switches
 * at kT and kT + T/2 with sample times i * 40T / 4000 that miss them by rounding only;
 * its samples at t = kT agree with the Poincare section (a separate integration). A
 * convergence study of the section against rtol 1e-14 gives a global error of about
 * 190 rtol over 40T (1.9e-8 at the default rtol 1e-10, 1.6e-11 at 1e-13), so two
 * integrations agree within 2 x 2e-8 plus a margin: 5e-8. */
static void test_piecewise_history(void) {
    gp_model m = gp_test_c3_model(0.75);
    const double T = gp_model_period(&m);
    /* a switch time off by a few ulp is put on the switch; others are left alone */
    double half = 1.5 * T;
    CHECK(gp_det_snap_time(&m, nextafter(half, 0.0)) == half);
    CHECK(gp_det_snap_time(&m, nextafter(nextafter(half, 100.0), 100.0)) == half);
    CHECK(gp_det_snap_time(&m, half + 1e-6) == half + 1e-6);
    CHECK(gp_det_snap_time(&m, 0.3 * T) == 0.3 * T);
    gp_flow_opts fo;
    gp_flow_opts_default(&fo);
    gp_error err;
    gp_error_clear(&err);
    const long n = 4001;
    gp_state *h = malloc((size_t)n * sizeof *h);
    double *t = malloc((size_t)n * sizeof *t);
    gp_state s0 = {1.1, 0.0, GP_FREE}, sec[41];
    gp_status st = gp_det_trajectory(&m, &fo, 0.0, 40.0 * T, s0, n, t, h, &err);
    CHECK(st == GP_OK);
    if (st != GP_OK)
        fprintf(stderr, "C3 history: %s\n", err.message);
    CHECK(gp_det_poincare(&m, &fo, 0.0, s0, 0, 41, NULL, sec, &err) == GP_OK);
    double worst = 0.0;
    for (int k = 0; k <= 40 && st == GP_OK; k++)
        worst = fmax(worst, gp_det_distance(&h[100 * k], &sec[k]));
    printf("C3 history vs Poincare section at kT: largest difference %.3g\n", worst);
    CHECK(st == GP_OK && worst < 5e-8);
    free(h);
    free(t);
}

int main(void) {
    test_cycle_period();
    test_poincare_range();
    test_linear_poincare();
    test_linear_trajectory();
    test_piecewise_history();
    test_rattle_aperiodic(0.9);
    test_rattle_aperiodic(0.8);
    return gp_test_finish("test_det");
}
