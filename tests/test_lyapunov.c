/* Tests of the Lyapunov spectrum (lyapunov.h, docs/CHAOS.md):
 * - the variational flow's state against gp_model_flow for the three models;
 * - the linear oscillator (smooth model with eps = a3 = 0; piecewise model so deep in
 *   contact that it never separates): both exponents -alpha/2, to 1e-6;
 * - the piecewise model (C3a and other stiffness pairs): the sum of the exponents is
 *   -alpha to 1e-6 (the saltation matrices at kinks and switches have determinant 1);
 * - the rattle impact: the flow's Jacobian across one impact by central differences of
 *   gp_model_flow, its determinant against s^2 exp(-alpha dt) and the tangent vectors of
 *   the variational flow against it; the sum of the exponents against -alpha + ln(s^2) x
 *   the impact rate of the same trajectory;
 * - C4 at s = 0.8 (period 1): each exponent against log |mu| / T of the Floquet multipliers
 *   by central differences of gp_model_flow;
 * - the largest exponent against the divergence of two nearby trajectories of gp_model_flow
 *   with renormalisation every period (C3a, C4 at s = 0.8 and 0.9);
 * - the excitation of docs/MODELS.md §8.4 (stiffness tables and series, transmission error,
 *   load harmonics, gap.coast): state, sum of the exponents and largest exponent as above;
 * - sticking (C4 at s = 0.5): the tangent vectors collapse, the exponents are -inf. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gearpi/lyapunov.h"
#include "gearpi/model.h"
#include "reference_cases.h"
#include "testutil.h"

static gp_flow_opts tight_flow(void) {
    gp_flow_opts o;
    gp_flow_opts_default(&o);
    o.rtol = 1e-12;
    o.atol = 1e-14;
    return o;
}

/* The state of gp_var_flow against gp_model_flow (closed form where it applies) over a few
 * periods. */
static void check_state(const char *name, const gp_model *m, double x0, double v0,
                        double periods, double tol) {
    const double T = gp_model_period(m);
    gp_flow_opts fo = tight_flow();
    gp_state s = {x0, v0, GP_FREE};
    gp_var_state vs;
    const double y0[2] = {x0, v0};
    gp_var_state_init(&vs, y0, 2);
    gp_error err;
    gp_flow_record rec;
    gp_var_record vrec;
    CHECK(gp_model_flow(m, &fo, 0.0, periods * T, &s, &rec, &err) == GP_OK);
    CHECK(gp_var_flow(m, &fo, 0.0, periods * T, &vs, &vrec, &err) == GP_OK);
    printf("%s: state after %g T: flow (%.12f, %.12f), variational (%.12f, %.12f); events "
           "%ld switches, %ld kinks, %ld impacts (flow: %d, %d, %d)\n",
           name, periods, s.x, s.v, vs.y[0], vs.y[1], vrec.switches, vrec.crossings,
           vrec.impacts, rec.switches, rec.contact_crossings, rec.impacts);
    CHECK_CLOSE(vs.y[0], s.x, tol);
    CHECK_CLOSE(vs.y[1], s.v, tol);
    CHECK(vrec.switches == rec.switches);
    CHECK(vrec.crossings == rec.contact_crossings);
    CHECK(vrec.impacts == rec.impacts);
}

static void test_states(void) {
    gp_model sm;
    memset(&sm, 0, sizeof sm);
    sm.type = GP_MODEL_SMOOTH;
    sm.zeta = 0.05, sm.omega = 1.1, sm.f0 = 0.15, sm.f1 = 0.3, sm.eps = 0.2;
    sm.a0 = 0.1, sm.a1 = 1.0, sm.a3 = 0.3;
    check_state("smooth", &sm, -0.9, 0.4, 10.0, 1e-8);
    gp_model c3a = gp_test_c3_model(0.85);
    check_state("C3a", &c3a, 1.1, 0.0, 10.0, 1e-8);
    gp_model c4 = gp_test_rattle_model(0.05, 0.1, 0.3, 0.9);
    check_state("C4", &c4, 0.0, 0.5, 5.0, 1e-6);
}

static gp_lyap_result spectrum(const gp_model *m, double x0, double v0, long transient,
                               long periods) {
    gp_lyap_opts o;
    gp_lyap_opts_default(&o);
    o.transient = transient;
    o.periods = periods;
    const double y0[2] = {x0, v0};
    gp_lyap_result r;
    gp_error err;
    gp_error_clear(&err);
    const gp_status st = gp_lyapunov_spectrum(m, &o, 0.0, y0, &r, &err);
    if (st != GP_OK)
        fprintf(stderr, "spectrum: %s\n", err.message);
    CHECK(st == GP_OK);
    return r;
}

/* Linear oscillator: both exponents -alpha/2 (underdamped), to 1e-6. The QR estimate of one
 * exponent differs from the real part by up to log(cond V) / t (V the real eigenvector
 * basis; log cond V is about alpha / 2 for unit stiffness), so stiffness 1 and an averaging
 * time near 2e5. */
static void test_linear(void) {
    gp_model sm;
    memset(&sm, 0, sizeof sm);
    sm.type = GP_MODEL_SMOOTH;
    sm.zeta = 0.05, sm.omega = 1.1, sm.f0 = 0.15, sm.f1 = 0.3, sm.eps = 0.0;
    sm.a0 = 0.0, sm.a1 = 1.0, sm.a3 = 0.0;
    gp_lyap_result r = spectrum(&sm, -0.9, 0.4, 10, 30000);
    printf("linear (smooth, eps = a3 = 0): %.10f %.10f (expected %.10f), spread %.2e\n",
           r.per_time[0], r.per_time[1], -sm.zeta, r.spread[0]);
    CHECK_CLOSE(r.per_time[0], -sm.zeta, 1e-6);
    CHECK_CLOSE(r.per_time[1], -sm.zeta, 1e-6);
    gp_lyap_result_free(&r);

    /* piecewise, f0 = 20: the equilibrium u = 21 lies so deep in drive-side contact that the
     * motion (amplitude about 0.1) never separates; equal stiffness in both phases */
    gp_model pw = gp_test_piecewise_model(0.1, 20.0, 0.1, 0.9, 1.0, 1.0, 0.5);
    r = spectrum(&pw, 21.0, 0.0, 10, 30000);
    printf("linear (piecewise in contact): %.10f %.10f (expected %.10f), %ld crossings\n",
           r.per_time[0], r.per_time[1], -0.5 * pw.alpha, r.events.crossings);
    CHECK(r.events.crossings == 0);
    CHECK(r.events.switches == 2 * r.periods);
    CHECK_CLOSE(r.per_time[0], -0.5 * pw.alpha, 1e-6);
    CHECK_CLOSE(r.per_time[1], -0.5 * pw.alpha, 1e-6);
    gp_lyap_result_free(&r);
}

/* Piecewise model: trace J = -alpha in every piece, saltation det 1 at kinks and switches,
 * so the sum of the exponents is -alpha for any stiffness (pairs that average to 1,
 * docs/MODELS.md §2.2). */
static void test_piecewise_sum(void) {
    static const double pairs[][3] = {{1.2, 0.8, 0.85}, {1.2, 0.8, 0.75}, {1.6, 0.4, 0.85},
                                      {0.3, 1.7, 1.3}, {1.9, 0.1, 0.6}};
    for (size_t i = 0; i < sizeof pairs / sizeof pairs[0]; i++) {
        gp_model m = gp_test_piecewise_model(0.1, 0.4, 0.1, pairs[i][2], pairs[i][0],
                                             pairs[i][1], 0.5);
        gp_lyap_result r = spectrum(&m, 1.1, 0.0, 50, 1000);
        const double sum = r.per_time[0] + r.per_time[1];
        printf("piecewise kappa %.1f/%.1f omega %.2f: exponents %.6f %.6f, sum + alpha = %.2e, "
               "%.3g kinks and %.3g switches per period\n",
               pairs[i][0], pairs[i][1], pairs[i][2], r.per_time[0], r.per_time[1],
               sum + m.alpha, (double)r.events.crossings / r.periods,
               (double)r.events.switches / r.periods);
        CHECK(r.events.crossings > 0);
        CHECK(r.events.switches == 2 * r.periods);
        CHECK_CLOSE(sum, -m.alpha, 1e-6);
        /* largest first, up to the convergence error of a complex pair */
        CHECK(r.per_time[0] >= r.per_time[1] - 1e-3);
        gp_lyap_result_free(&r);
    }
}

/* The rattle impact: the Jacobian of gp_model_flow across one impact by central
 * differences; its determinant is s^2 exp(-alpha (t1 - t0)) (trace -alpha in flight, det
 * s^2 at the impact); gp_var_flow's tangent vectors equal it. */
static void test_impact_saltation(void) {
    const double s = 0.9;
    gp_model m = gp_test_rattle_model(0.05, 0.1, 0.3, s);
    gp_flow_opts fo = tight_flow();
    gp_error err;
    /* find an interval with exactly one impact, about 1 long, from the C4 trajectory */
    gp_state a = {0.0, 0.5, GP_FREE};
    double t = 0.0, ta = -1.0;
    gp_flow_record rec;
    for (int i = 0; i < 400 && ta < 0.0; i++) {
        gp_state b = a;
        CHECK(gp_model_flow(&m, &fo, t, t + 1.0, &b, &rec, &err) == GP_OK);
        gp_state c = a; /* the impact should lie inside, not near an end */
        gp_flow_record r1, r2;
        gp_model_flow(&m, &fo, t, t + 0.2, &c, &r1, &err);
        gp_state e = a;
        gp_model_flow(&m, &fo, t, t + 0.8, &e, &r2, &err);
        if (rec.impacts == 1 && r1.impacts == 0 && r2.impacts == 1 && fabs(a.x) < 0.99)
            ta = t;
        else {
            a = b;
            t += 1.0;
        }
    }
    CHECK(ta >= 0.0);
    const double tb = ta + 1.0, h = 1e-6;
    double J[4];
    for (int j = 0; j < 2; j++) {
        gp_state p = a, q = a;
        if (j == 0)
            p.x += h, q.x -= h;
        else
            p.v += h, q.v -= h;
        gp_flow_record rp, rq;
        CHECK(gp_model_flow(&m, &fo, ta, tb, &p, &rp, &err) == GP_OK);
        CHECK(gp_model_flow(&m, &fo, ta, tb, &q, &rq, &err) == GP_OK);
        CHECK(rp.impacts == 1 && rq.impacts == 1);
        J[0 * 2 + j] = (p.x - q.x) / (2 * h);
        J[1 * 2 + j] = (p.v - q.v) / (2 * h);
    }
    const double det = J[0] * J[3] - J[1] * J[2];
    const double expect = s * s * exp(-m.alpha * (tb - ta));
    gp_var_state vs;
    const double y0[2] = {a.x, a.v};
    gp_var_state_init(&vs, y0, 2);
    gp_var_record vrec;
    CHECK(gp_var_flow(&m, &fo, ta, tb, &vs, &vrec, &err) == GP_OK);
    CHECK(vrec.impacts == 1);
    printf("impact at t in (%.3f, %.3f) from (%.6f, %.6f): finite differences J = [[%.8f, "
           "%.8f], [%.8f, %.8f]], det %.10f, s^2 exp(-alpha dt) %.10f; variational [[%.8f, "
           "%.8f], [%.8f, %.8f]]\n",
           ta, tb, a.x, a.v, J[0], J[1], J[2], J[3], det, expect, vs.tangent[0],
           vs.tangent[2], vs.tangent[1], vs.tangent[3]);
    CHECK_CLOSE(det, expect, 1e-6);
    CHECK_CLOSE(vs.tangent[0], J[0], 1e-6); /* column 0: d(x, v)/dx */
    CHECK_CLOSE(vs.tangent[1], J[2], 1e-6);
    CHECK_CLOSE(vs.tangent[2], J[1], 1e-6); /* column 1: d(x, v)/dv */
    CHECK_CLOSE(vs.tangent[3], J[3], 1e-6);
    /* the saltation matrix itself: det s^2; a reflection alone (R = diag(1, -s)) would give
     * the determinant -s, and the Jacobian would differ in its first column */
    double S[4];
    const double xm[2] = {1.0, 0.7};
    CHECK(gp_rattle_impact_saltation(&m, 1.0, xm, S, &err) == GP_OK);
    CHECK_CLOSE(S[0] * S[3] - S[1] * S[2], s * s, 1e-15);
    const double xz[2] = {1.0, 0.0};
    CHECK(gp_rattle_impact_saltation(&m, 1.0, xz, S, &err) == GP_ERR_INVALID);
}

/* Rattle: sum of the exponents = -alpha + ln(s^2) x the impact rate of the trajectory. */
static void test_rattle_sum(void) {
    static const double restitution[] = {0.9, 0.8, 0.95};
    for (size_t i = 0; i < 3; i++) {
        const double s = restitution[i];
        gp_model m = gp_test_rattle_model(0.05, 0.1, 0.3, s);
        gp_lyap_result r = spectrum(&m, 0.0, 0.5, 100, 1000);
        const double rate = (double)r.events.impacts / r.time;
        const double predicted = -m.alpha + log(s * s) * rate;
        const double sum = r.per_time[0] + r.per_time[1];
        printf("rattle s = %.2f: exponents %.6f %.6f (spread %.1e), %.4f impacts per unit "
               "time, sum %.12f, -alpha + ln(s^2) rate %.12f\n",
               s, r.per_time[0], r.per_time[1], r.spread[0], rate, sum, predicted);
        CHECK(r.events.impacts > 0 && r.events.sticks == 0);
        CHECK_CLOSE(sum, predicted, 1e-6);
        /* the impacts take volume: the sum lies below -alpha by a measurable amount */
        CHECK(sum < -m.alpha - 0.01);
        gp_lyap_result_free(&r);
    }
}

/* C4 at s = 0.8 settles on a period-1 orbit with two impacts per period: its exponents per
 * period are log |mu| of the Floquet multipliers, the eigenvalues of the one-period map's
 * Jacobian, here by central differences of gp_model_flow at the orbit's stroboscopic point. */
static void test_floquet(void) {
    gp_model m = gp_test_rattle_model(0.05, 0.1, 0.3, 0.8);
    const double T = gp_model_period(&m);
    gp_flow_opts fo = tight_flow();
    gp_error err;
    gp_state p = {0.0, 0.5, GP_FREE};
    CHECK(gp_model_flow(&m, &fo, 0.0, 300.0 * T, &p, NULL, &err) == GP_OK);
    gp_state q = p;
    CHECK(gp_model_flow(&m, &fo, 300.0 * T, 301.0 * T, &q, NULL, &err) == GP_OK);
    CHECK_CLOSE(q.x, p.x, 1e-9); /* period 1 */
    CHECK_CLOSE(q.v, p.v, 1e-9);
    const double h = 1e-6;
    double J[4];
    for (int j = 0; j < 2; j++) {
        gp_state a = p, b = p;
        if (j == 0)
            a.x += h, b.x -= h;
        else
            a.v += h, b.v -= h;
        CHECK(gp_model_flow(&m, &fo, 300.0 * T, 301.0 * T, &a, NULL, &err) == GP_OK);
        CHECK(gp_model_flow(&m, &fo, 300.0 * T, 301.0 * T, &b, NULL, &err) == GP_OK);
        J[j] = (a.x - b.x) / (2 * h);
        J[2 + j] = (a.v - b.v) / (2 * h);
    }
    const double tr = J[0] + J[3], det = J[0] * J[3] - J[1] * J[2], disc = tr * tr - 4 * det;
    CHECK(disc > 0.0); /* real multipliers */
    const double mu1 = 0.5 * (tr + (tr > 0 ? 1 : -1) * sqrt(disc)), mu2 = det / mu1;
    const double l1 = log(fmax(fabs(mu1), fabs(mu2))) / T, l2 = log(fmin(fabs(mu1), fabs(mu2))) / T;
    gp_lyap_result r = spectrum(&m, 0.0, 0.5, 300, 500);
    printf("C4 s = 0.8: Floquet multipliers %.10f %.10f -> %.8f %.8f per unit time; "
           "spectrum %.8f %.8f\n",
           mu1, mu2, l1, l2, r.per_time[0], r.per_time[1]);
    CHECK_CLOSE(r.per_time[0], l1, 1e-6);
    CHECK_CLOSE(r.per_time[1], l2, 1e-6);
    gp_lyap_result_free(&r);
}

/* Largest exponent from two trajectories of gp_model_flow d0 apart, renormalised to d0
 * every period (Benettin's two-trajectory form), against the variational one. */
static double divergence_exponent(const gp_model *m, double x0, double v0, long transient,
                                  long periods) {
    const double T = gp_model_period(m);
    gp_flow_opts fo = tight_flow();
    gp_error err;
    gp_state a = {x0, v0, GP_FREE};
    CHECK(gp_model_flow(m, &fo, 0.0, (double)transient * T, &a, NULL, &err) == GP_OK);
    const double d0 = 1e-7;
    gp_state b = {a.x + d0 / sqrt(2.0), a.v + d0 / sqrt(2.0), GP_FREE};
    double sum = 0.0;
    for (long i = transient; i < transient + periods; i++) {
        const double t0 = (double)i * T, t1 = (double)(i + 1) * T;
        if (gp_model_flow(m, &fo, t0, t1, &a, NULL, &err) != GP_OK ||
            gp_model_flow(m, &fo, t0, t1, &b, NULL, &err) != GP_OK) {
            CHECK(0);
            return NAN;
        }
        const double dx = b.x - a.x, dv = b.v - a.v, d = sqrt(dx * dx + dv * dv);
        sum += log(d / d0);
        b.x = a.x + d0 * dx / d;
        b.v = a.v + d0 * dv / d;
        b.stuck = GP_FREE;
        if (fabs(b.x) > 1.0 && m->type == GP_MODEL_RATTLE)
            b.x = (b.x > 0.0) ? 1.0 : -1.0;
    }
    return sum / ((double)periods * T);
}

static void test_divergence(void) {
    struct {
        const char *name;
        gp_model m;
        double x0, v0;
    } cases[] = {{"C3a", gp_test_c3_model(0.85), 1.1, 0.0},
                 {"C4 s = 0.8", gp_test_rattle_model(0.05, 0.1, 0.3, 0.8), 0.0, 0.5},
                 {"C4 s = 0.9", gp_test_rattle_model(0.05, 0.1, 0.3, 0.9), 0.0, 0.5}};
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const long transient = 100, periods = 2000;
        gp_lyap_result r = spectrum(&cases[i].m, cases[i].x0, cases[i].v0, transient, periods);
        const double fd =
            divergence_exponent(&cases[i].m, cases[i].x0, cases[i].v0, transient, periods);
        const double tol = 3.0 * fmax(r.spread[0], r.block_se[0]) + 1e-4;
        printf("%s: lambda1 variational %.6f (spread %.2e, block se %.2e), two trajectories "
               "%.6f, |diff| %.2e <= %.2e\n",
               cases[i].name, r.per_time[0], r.spread[0], r.block_se[0], fd,
               fabs(fd - r.per_time[0]), tol);
        CHECK_CLOSE(fd, r.per_time[0], tol);
        gp_lyap_result_free(&r);
    }
}

/* The excitation of docs/MODELS.md §8.4. A piecewise model (C3a) with a linear stiffness
 * table, a two-harmonic transmission error, a load harmonic and gap.coast 1.5, and a smooth
 * model with a Fourier stiffness and a transmission error: the variational flow's state
 * against gp_model_flow (the excitation's own event-located RK path), the sum of the
 * exponents against the trace of the Jacobian (-alpha, -2 zeta: the kinks now lie on
 * surfaces u = x - e(t) = 1, -coast that move with t and the tables' breakpoints are
 * switches, all with saltation I), and the largest exponent against two trajectories of
 * gp_model_flow. */
static void test_excited(void) {
    gp_model pw = gp_test_c3_model(0.85);
    pw.stiffness_kind = GP_STIFFNESS_TABLE;
    pw.stiffness_table.n = 4;
    pw.stiffness_table.interp = GP_INTERP_LINEAR;
    const double phase[4] = {0.0, 0.25, 0.5, 0.75}, kappa[4] = {1.2, 1.2, 0.8, 0.8};
    memcpy(pw.stiffness_table.phase, phase, sizeof phase);
    memcpy(pw.stiffness_table.value, kappa, sizeof kappa);
    pw.te_harm.n = 2;
    pw.te_harm.cos[0] = 0.1, pw.te_harm.cos[1] = 0.05, pw.te_harm.sin[1] = 0.02;
    pw.load_harm.n = 1;
    pw.load_harm.cos[0] = 0.05;
    pw.gap_coast = 1.5;
    gp_model sm;
    memset(&sm, 0, sizeof sm);
    sm.type = GP_MODEL_SMOOTH;
    sm.zeta = 0.05, sm.omega = 1.1, sm.f0 = 0.15, sm.f1 = 0.3;
    sm.a0 = 0.1, sm.a1 = 1.0, sm.a3 = 0.3;
    sm.stiffness_kind = GP_STIFFNESS_FOURIER;
    sm.stiffness_mean = 1.0;
    sm.stiffness_harm.n = 2;
    sm.stiffness_harm.cos[0] = 0.2, sm.stiffness_harm.cos[1] = 0.05;
    sm.te_harm.n = 1;
    sm.te_harm.cos[0] = 0.05;
    struct {
        const char *name;
        const gp_model *m;
        double x0, v0, trace;
    } cases[] = {{"C3a excited", &pw, 1.1, 0.0, -pw.alpha},
                 {"smooth excited", &sm, -0.9, 0.4, -2.0 * sm.zeta}};
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const gp_model *m = cases[i].m;
        CHECK(gp_model_excitation(m) != 0);
        check_state(cases[i].name, m, cases[i].x0, cases[i].v0, 10.0, 1e-8);
        const long transient = 50, periods = 500;
        gp_lyap_result r = spectrum(m, cases[i].x0, cases[i].v0, transient, periods);
        const double sum = r.per_time[0] + r.per_time[1];
        const double fd = divergence_exponent(m, cases[i].x0, cases[i].v0, transient, periods);
        const double tol = 3.0 * fmax(r.spread[0], r.block_se[0]) + 1e-4;
        printf("%s: exponents %.6f %.6f, sum - trace = %.2e, %.3g kinks and %.3g switches per "
               "period; two trajectories %.6f, |diff| %.2e <= %.2e\n",
               cases[i].name, r.per_time[0], r.per_time[1], sum - cases[i].trace,
               (double)r.events.crossings / r.periods, (double)r.events.switches / r.periods,
               fd, fabs(fd - r.per_time[0]), tol);
        CHECK_CLOSE(sum, cases[i].trace, 1e-6);
        CHECK_CLOSE(fd, r.per_time[0], tol);
        if (m == &pw)
            CHECK(r.events.crossings > 0 && r.events.switches > 0);
        gp_lyap_result_free(&r);
    }
}

/* C4 at s = 0.5 sticks: the tangent vectors collapse, the exponents are -inf. */
static void test_sticking(void) {
    gp_model m = gp_test_rattle_model(0.05, 0.1, 0.3, 0.5);
    gp_lyap_result r = spectrum(&m, 0.0, 0.5, 50, 200);
    printf("C4 s = 0.5: %ld sticking events in %ld periods, exponents %g %g\n", r.events.sticks,
           r.periods, r.per_time[0], r.per_time[1]);
    CHECK(r.events.sticks > 0);
    CHECK(isinf(r.per_time[0]) && r.per_time[0] < 0.0);
    CHECK(isinf(r.per_time[1]) && r.per_time[1] < 0.0);
    gp_lyap_result_free(&r);
    /* the trajectory sticks in this interval: afterwards every tangent entry is 0 */
    gp_flow_opts fo;
    gp_flow_opts_default(&fo);
    gp_var_state vs;
    const double y0[2] = {0.0, 0.5};
    gp_var_state_init(&vs, y0, 2);
    gp_var_record rec;
    gp_error err;
    CHECK(gp_var_flow(&m, &fo, 0.0, 200.0 * gp_model_period(&m), &vs, &rec, &err) == GP_OK);
    CHECK(rec.sticks > 0);
    double amax = 0.0;
    for (int i = 0; i < 4; i++)
        amax = fmax(amax, fabs(vs.tangent[i]));
    CHECK(amax == 0.0 || rec.sticks == 0);
}

static void test_invalid(void) {
    gp_model m = gp_test_c3_model(0.85);
    gp_lyap_opts o;
    gp_lyap_opts_default(&o);
    o.periods = 0;
    const double y0[2] = {1.1, 0.0};
    gp_lyap_result r;
    gp_error err;
    CHECK(gp_lyapunov_spectrum(&m, &o, 0.0, y0, &r, &err) == GP_ERR_INVALID);
    gp_var_state vs;
    gp_var_state_init(&vs, y0, 2);
    CHECK(gp_var_flow(&m, NULL, 1.0, 0.0, &vs, NULL, &err) == GP_ERR_INVALID);
    vs.dim = 5;
    CHECK(gp_var_flow(&m, NULL, 0.0, 1.0, &vs, NULL, &err) == GP_ERR_UNSUPPORTED);
}

int main(void) {
    test_states();
    test_linear();
    test_piecewise_sum();
    test_impact_saltation();
    test_rattle_sum();
    test_floquet();
    test_divergence();
    test_excited();
    test_sticking();
    test_invalid();
    return gp_test_finish("test_lyapunov");
}
