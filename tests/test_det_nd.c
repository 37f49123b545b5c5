/* The noise-free flow of the d-dimensional models and its chaos indicators (det_nd.h;
 * docs/CHAOS.md, "d-dimensional models"):
 *  - the vector fields against the d-dimensional engine's definitions: the linear model's
 *    A and b against gp_nd_linear_dof, the two-stage train's velocity rows against the
 *    kicks of nd_train.h over a short span at fixed positions plus the engine's damping
 *    block, the OU-loaded pair's against the kick of nd_ou.h;
 *  - the linear model (C7) against its exact solution y* + e^{At} (y0 - y*), the tangent
 *    matrix against e^{At} (the exponential by a Taylor series with scaling and squaring);
 *  - the train with mu1 = mu2 = 0 against two plane piecewise runs of gp_model_flow (the
 *    closed-form flow), with the same kink crossings;
 *  - exponents: the linear model's equal the real parts of its eigenvalues (the roots of
 *    det(mu^2 I + mu C + K) = 0, checked on the polynomial); the train's sum equals the
 *    trace -(2 zeta1 + 2 zeta2 nu) at two couplings; its largest against two nearby
 *    trajectories; the OU-loaded pair's: the plane's two and -lambda;
 *  - periodic orbits: the linear fixed point (K^-1 f, 0) with multipliers e^{mu T}; C5's
 *    period-1 orbit with multipliers whose log |mu| / T are its exponents and whose product
 *    is e^{tr T}, and the monodromy matrix against central differences of the flow.
 * About 3 s of CPU. */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gearpi/det_nd.h"
#include "gearpi/nd.h"
#include "gearpi/nd_ou.h"
#include "gearpi/nd_train.h"
#include "testutil.h"

#define PI_ 3.141592653589793238462643383279

static gp_nd_train c5(void) {
    gp_nd_train p = {.zeta1 = 0.05, .zeta2 = 0.05, .nu = 0.8, .mu1 = 0.3, .mu2 = 0.4,
                     .f1 = 0.2, .f2 = 0.2, .omega1 = 1.6, .omega2 = 0.8,
                     .kappa1_hi = 1.2, .kappa1_lo = 0.8, .duty1 = 0.5, .kappa2_hi = 1.2,
                     .kappa2_lo = 0.8, .duty2 = 0.5};
    return p;
}

static const double C7_C[4] = {0.1, 0.02, 0.02, 0.08}, C7_K[4] = {1.0, -0.3, -0.3, 0.64},
                    C7_f[2] = {0.2, 0.1};

static gp_model c3a(void) {
    static gp_model m;
    memset(&m, 0, sizeof m);
    m.type = GP_MODEL_PIECEWISE;
    m.alpha = 0.1;
    m.f0 = 0.4;
    m.f1 = 0.1;
    m.omega = 0.85;
    m.kappa1 = 1.2;
    m.kappa2 = 0.8;
    m.duty = 0.5;
    return m;
}

static double urand(unsigned *s) {
    *s = *s * 1103515245u + 12345u;
    return ((*s >> 8) & 0xffffff) / 16777216.0;
}

/* ---- vector fields against the engine's definitions ------------------------------------ */

static void test_fields(void) {
    gp_error err;
    gp_det_nd m;
    gp_nd_linear lin;
    const double D0[4] = {0};
    CHECK(gp_det_nd_linear(&m, 2, C7_C, C7_K, C7_f, &err) == GP_OK);
    CHECK(gp_nd_linear_dof(&lin, 2, C7_C, C7_K, C7_f, D0, &err) == GP_OK);
    for (int i = 0; i < 4; i++) {
        CHECK(m.b[i] == lin.b[i]);
        for (int j = 0; j < 4; j++)
            CHECK(m.A[i * 4 + j] == lin.A[i * 4 + j]);
    }
    /* the train: the velocity rows are the kicks' rates plus the engine's damping */
    gp_nd_train p = c5();
    p.mu1 = 0.45;
    p.f2 = -0.1;
    CHECK(gp_det_nd_train(&m, &p, &err) == GP_OK);
    gp_nd_split_model sm;
    double Cv[4];
    CHECK(gp_nd_train_model(&sm, Cv, &p, &err) == GP_OK);
    unsigned seed = 7;
    double worst = 0.0;
    for (int n = 0; n < 200; n++) {
        double y[4] = {-2.5 + 5 * urand(&seed), -2.5 + 5 * urand(&seed), -1 + 2 * urand(&seed),
                       -1 + 2 * urand(&seed)};
        double t = 40 * urand(&seed), f[4], J[16];
        const double eps = 1e-7;
        /* no switch within eps of t (the kicks are exact integrals of the square waves) */
        const double P1 = 2 * PI_ / p.omega1, P2 = 2 * PI_ / p.omega2;
        double r1 = fmod(t, P1 * 0.5), r2 = fmod(t, P2 * 0.5);
        if (r1 < 1e-5 || r1 > P1 * 0.5 - 1e-5 || r2 < 1e-5 || r2 > P2 * 0.5 - 1e-5)
            continue;
        gp_det_nd_field(&m, t, y, f, J);
        const double k1 = gp_nd_train_kick_v1(y, t - eps, t + eps, &p) / (2 * eps);
        const double k2 = gp_nd_train_kick_v2(y, t - eps, t + eps, &p) / (2 * eps);
        const double e1 = f[2] - (k1 + sm.lin.A[2 * 4 + 2] * y[2] + sm.lin.A[2 * 4 + 3] * y[3]);
        const double e2 = f[3] - (k2 + sm.lin.A[3 * 4 + 2] * y[2] + sm.lin.A[3 * 4 + 3] * y[3]);
        worst = fmax(worst, fmax(fabs(e1), fabs(e2)));
        CHECK(f[0] == y[2] && f[1] == y[3]);
        /* the Jacobian's velocity block is the engine's A there */
        for (int a = 2; a < 4; a++)
            for (int b = 2; b < 4; b++)
                CHECK(J[a * 4 + b] == sm.lin.A[a * 4 + b]);
        /* its position block: d f / d x by central differences away from the kinks */
        if (fabs(fabs(y[0]) - 1) > 1e-3 && fabs(fabs(y[1]) - 1) > 1e-3)
            for (int b = 0; b < 2; b++) {
                double yp[4], ym[4], fp[4], fm[4];
                memcpy(yp, y, sizeof yp);
                memcpy(ym, y, sizeof ym);
                yp[b] += 1e-6;
                ym[b] -= 1e-6;
                gp_det_nd_field(&m, t, yp, fp, NULL);
                gp_det_nd_field(&m, t, ym, fm, NULL);
                for (int a = 2; a < 4; a++)
                    CHECK_CLOSE(J[a * 4 + b], (fp[a] - fm[a]) / 2e-6, 1e-8);
            }
    }
    CHECK(worst < 1e-7);
    printf("train field against the kicks of nd_train.h: %.2g\n", worst);
    /* the OU-loaded pair: v' = kick rate - c v + eta */
    gp_model pm = c3a();
    CHECK(gp_det_nd_ou(&m, &pm, 0.5, &err) == GP_OK);
    gp_nd_pair_kick kick;
    CHECK(gp_nd_pair_kick_init(&kick, &pm, -3, 3, &err) == GP_OK);
    worst = 0.0;
    for (int n = 0; n < 100; n++) {
        double y[3] = {-2.5 + 5 * urand(&seed), -1 + 2 * urand(&seed), -0.2 + 0.4 * urand(&seed)};
        double t = 40 * urand(&seed), f[3];
        const double T = 2 * PI_ / pm.omega, r = fmod(t, 0.5 * T);
        if (r < 1e-5 || r > 0.5 * T - 1e-5)
            continue;
        gp_det_nd_field(&m, t, y, f, NULL);
        const double eps = 1e-7;
        const double kv = gp_nd_pair_kick_v(y, t - eps, t + eps, &kick) / (2 * eps);
        worst = fmax(worst, fabs(f[1] - (kv - kick.c * y[1] + y[2])));
        CHECK(f[0] == y[1]);
        CHECK(f[2] == -0.5 * y[2]);
    }
    CHECK(worst < 1e-7);
    printf("OU field against the kick of nd_ou.h: %.2g\n", worst);
}

/* ---- the linear model against its exact solution --------------------------------------- */

static void matmul(int n, const double *a, const double *b, double *c) {
    double t[36];
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            double s = 0;
            for (int k = 0; k < n; k++)
                s += a[i * n + k] * b[k * n + j];
            t[i * n + j] = s;
        }
    memcpy(c, t, sizeof(double) * (size_t)(n * n));
}

/* e^{A t}: Taylor series of A t / 2^s (norm below 1/2), then s squarings. */
static void expm(int n, const double *A, double t, double *E) {
    double norm = 0;
    for (int i = 0; i < n * n; i++)
        norm = fmax(norm, fabs(A[i] * t));
    int s = 0;
    while (norm * n > 0.5) {
        norm /= 2;
        s++;
    }
    double X[36], term[36];
    for (int i = 0; i < n * n; i++)
        X[i] = A[i] * t / ldexp(1.0, s);
    memset(E, 0, sizeof(double) * (size_t)(n * n));
    memset(term, 0, sizeof term);
    for (int i = 0; i < n; i++)
        E[i * n + i] = term[i * n + i] = 1.0;
    for (int k = 1; k < 30; k++) {
        matmul(n, term, X, term);
        for (int i = 0; i < n * n; i++) {
            term[i] /= k;
            E[i] += term[i];
        }
    }
    for (int q = 0; q < s; q++)
        matmul(n, E, E, E);
}

static void test_linear_exact(void) {
    gp_error err;
    gp_det_nd m;
    CHECK(gp_det_nd_linear(&m, 2, C7_C, C7_K, C7_f, &err) == GP_OK);
    /* y* = (K^-1 f, 0) */
    const double det = C7_K[0] * C7_K[3] - C7_K[1] * C7_K[2];
    const double ys[4] = {(C7_K[3] * C7_f[0] - C7_K[1] * C7_f[1]) / det,
                          (C7_K[0] * C7_f[1] - C7_K[2] * C7_f[0]) / det, 0, 0};
    const double y0[4] = {0.5, 0, 0, 0.1};
    gp_var_state s;
    gp_det_nd_state_init(&m, &s, y0, 4);
    gp_flow_opts o;
    gp_flow_opts_default(&o);
    o.rtol = 1e-12;
    o.atol = 1e-14;
    gp_var_record rec;
    const double t1 = 10.0;
    CHECK(gp_det_nd_flow(&m, &o, 0.0, t1, &s, &rec, &err) == GP_OK);
    double E[16];
    expm(4, m.A, t1, E);
    double worst = 0, worst_t = 0;
    for (int i = 0; i < 4; i++) {
        double y = ys[i];
        for (int j = 0; j < 4; j++)
            y += E[i * 4 + j] * (y0[j] - ys[j]);
        worst = fmax(worst, fabs(s.y[i] - y));
        for (int j = 0; j < 4; j++) /* column j of the tangents is dy(t)/dy0_j */
            worst_t = fmax(worst_t, fabs(s.tangent[j * 4 + i] - E[i * 4 + j]));
    }
    CHECK(worst < 1e-9);
    CHECK(worst_t < 1e-9);
    CHECK(rec.crossings == 0 && rec.switches == 0);
    printf("linear at t = 10 against e^{At}: state %.2g, tangents %.2g\n", worst, worst_t);
}

/* ---- the train with mu = 0 against two plane runs -------------------------------------- */

static void test_train_decoupled(void) {
    gp_error err;
    gp_nd_train p = c5();
    p.mu1 = p.mu2 = 0;
    p.f1 = 0.05; /* so that stage 1 separates */
    gp_det_nd m;
    CHECK(gp_det_nd_train(&m, &p, &err) == GP_OK);
    static gp_model s1, s2;
    memset(&s1, 0, sizeof s1);
    s1.type = GP_MODEL_PIECEWISE;
    s1.alpha = 2 * p.zeta1;
    s1.kappa1 = p.kappa1_hi;
    s1.kappa2 = p.kappa1_lo;
    s1.duty = p.duty1;
    s1.omega = p.omega1;
    s1.f0 = p.f1;
    s2 = s1;
    s2.alpha = 2 * p.zeta2 * p.nu;
    s2.kappa1 = p.nu * p.nu * p.kappa2_hi;
    s2.kappa2 = p.nu * p.nu * p.kappa2_lo;
    s2.duty = p.duty2;
    s2.omega = p.omega2;
    s2.f0 = p.f2;
    const double y0[4] = {1.3, 1.5, 0.4, 0};
    gp_var_state s;
    gp_det_nd_state_init(&m, &s, y0, 0);
    gp_flow_opts o;
    gp_flow_opts_default(&o);
    o.rtol = 1e-12;
    o.atol = 1e-14;
    gp_var_record rec;
    const double t1 = 10 * m.period;
    CHECK(gp_det_nd_flow(&m, &o, 0.0, t1, &s, &rec, &err) == GP_OK);
    gp_state a = {.x = y0[0], .v = y0[2]}, b = {.x = y0[1], .v = y0[3]};
    gp_flow_record ra, rb;
    CHECK(gp_model_flow(&s1, NULL, 0.0, t1, &a, &ra, &err) == GP_OK);
    CHECK(gp_model_flow(&s2, NULL, 0.0, t1, &b, &rb, &err) == GP_OK);
    const double e = fmax(fmax(fabs(s.y[0] - a.x), fabs(s.y[2] - a.v)),
                          fmax(fabs(s.y[1] - b.x), fabs(s.y[3] - b.v)));
    CHECK(e < 1e-8);
    CHECK(rec.crossings == ra.contact_crossings + rb.contact_crossings);
    CHECK(ra.contact_crossings > 0);
    printf("train, mu = 0, 10 periods against two plane runs: %.2g; crossings %ld = %d + %d\n",
           e, rec.crossings, ra.contact_crossings, rb.contact_crossings);
}

/* ---- exponents ------------------------------------------------------------------------- */

static void test_linear_exponents(void) {
    gp_error err;
    gp_det_nd m;
    /* an overdamped pair (real multipliers: converged from the first period) and C7 */
    const double Co[4] = {3.0, 0.5, 0.5, 2.5}, Ko[4] = {1.0, -0.2, -0.2, 0.8};
    const double *Cs[2] = {Co, C7_C}, *Ks[2] = {Ko, C7_K};
    const long periods[2] = {200, 4000};
    for (int c = 0; c < 2; c++) {
        CHECK(gp_det_nd_linear(&m, 2, Cs[c], Ks[c], C7_f, &err) == GP_OK);
        double re[4], im[4];
        CHECK(gp_det_eigenvalues(4, m.A, re, im, &err) == GP_OK);
        /* each is a root of det(mu^2 I + mu C + K) */
        const double *C = Cs[c], *K = Ks[c];
        for (int i = 0; i < 4; i++) {
            double complex mu = re[i] + I * im[i];
            double complex p = (mu * mu + C[0] * mu + K[0]) * (mu * mu + C[3] * mu + K[3]) -
                               (C[1] * mu + K[1]) * (C[2] * mu + K[2]);
            CHECK(cabs(p) < 1e-12);
        }
        /* descending real parts: the exponents' order once converged */
        double want[4];
        memcpy(want, re, sizeof want);
        for (int i = 0; i < 4; i++)
            for (int j = i + 1; j < 4; j++)
                if (want[j] > want[i]) {
                    double tmp = want[i];
                    want[i] = want[j];
                    want[j] = tmp;
                }
        gp_lyap_opts lo;
        gp_lyap_opts_default(&lo);
        /* the transient aligns the vectors: C7's two pairs part at e^{-0.012 t} */
        lo.transient = c ? 600 : 20;
        lo.periods = periods[c];
        lo.flow.rtol = 1e-12;
        lo.flow.atol = 1e-14;
        const double y0[4] = {0.5, 0, 0, 0.1};
        gp_lyap_result r;
        CHECK(gp_det_nd_lyapunov(&m, &lo, 0.0, y0, &r, &err) == GP_OK);
        CHECK(r.dim == 4);
        /* real multipliers: each exponent converged from the first period; a complex pair
         * (C7): the two oscillate about the real part with amplitude of order
         * log(cond V) / t (docs/CHAOS.md §1), their mean converges much faster */
        for (int i = 0; i < 4; i++)
            CHECK_CLOSE(r.per_time[i], want[i], c ? 3 * r.spread[i] + 1e-6 : 1e-8);
        double pair_err = 0;
        for (int i = 0; i < 4; i += 2)
            pair_err = fmax(pair_err, fabs(0.5 * (r.per_time[i] + r.per_time[i + 1]) - want[i]));
        CHECK(c == 0 || pair_err < 1e-6);
        printf("linear %s: exponents %.9f %.9f %.9f %.9f, real parts %.9f %.9f %.9f %.9f; "
               "pairs' means off by %.2g\n",
               c ? "C7" : "overdamped", r.per_time[0], r.per_time[1], r.per_time[2],
               r.per_time[3], want[0], want[1], want[2], want[3], pair_err);
        gp_lyap_result_free(&r);
        /* the fixed point (K^-1 f, 0) with multipliers e^{mu T} */
        double orbit[4], mr[4], mi[4];
        const double guess[4] = {0.3, 0.2, 0.1, -0.1};
        CHECK(gp_det_nd_periodic_orbit(&m, NULL, 0.0, 1, guess, 0, orbit, mr, mi, &err) ==
              GP_OK);
        const double det = K[0] * K[3] - K[1] * K[2];
        CHECK_CLOSE(orbit[0], (K[3] * C7_f[0] - K[1] * C7_f[1]) / det, 1e-10);
        CHECK_CLOSE(orbit[1], (K[0] * C7_f[1] - K[2] * C7_f[0]) / det, 1e-10);
        CHECK_CLOSE(orbit[2], 0, 1e-10);
        for (int i = 0; i < 4; i++) /* a multiplier e^{-19} carries the integrator's atol */
            CHECK_CLOSE(log(hypot(mr[i], mi[i])) / m.period, want[i],
                        hypot(mr[i], mi[i]) > 1e-6 ? 1e-9 : 1e-6);
    }
}

/* Two trajectories 1e-7 apart, renormalised every period: the largest exponent. */
static double twin_exponent(const gp_det_nd *m, const double *y0, long transient,
                            long periods, gp_error *err) {
    const int d = m->d;
    gp_var_state a, b;
    gp_det_nd_state_init(m, &a, y0, 0);
    gp_flow_opts o;
    gp_flow_opts_default(&o);
    o.rtol = 1e-12;
    o.atol = 1e-14;
    const double T = m->period, delta = 1e-7;
    for (long i = 0; i < transient; i++)
        if (gp_det_nd_flow(m, &o, i * T, (i + 1) * T, &a, NULL, err) != GP_OK)
            return NAN;
    b = a;
    for (int i = 0; i < d; i++)
        b.y[i] += delta / sqrt((double)d);
    double sum = 0;
    for (long i = transient; i < transient + periods; i++) {
        if (gp_det_nd_flow(m, &o, i * T, (i + 1) * T, &a, NULL, err) != GP_OK ||
            gp_det_nd_flow(m, &o, i * T, (i + 1) * T, &b, NULL, err) != GP_OK)
            return NAN;
        double dist = 0;
        for (int j = 0; j < d; j++)
            dist += (b.y[j] - a.y[j]) * (b.y[j] - a.y[j]);
        dist = sqrt(dist);
        sum += log(dist / delta);
        for (int j = 0; j < d; j++)
            b.y[j] = a.y[j] + (b.y[j] - a.y[j]) * delta / dist;
    }
    return sum / (periods * T);
}

static void test_train_exponents(void) {
    gp_error err;
    const double mus[2][2] = {{0.3, 0.4}, {0.6, 0.2}};
    for (int c = 0; c < 2; c++) {
        gp_nd_train p = c5();
        p.mu1 = mus[c][0];
        p.mu2 = mus[c][1];
        if (c == 1) { /* a stronger modulation, a stage that separates */
            p.kappa1_hi = 1.6;
            p.kappa1_lo = 0.4;
            p.f1 = 0.1;
        }
        gp_det_nd m;
        CHECK(gp_det_nd_train(&m, &p, &err) == GP_OK);
        gp_lyap_opts lo;
        gp_lyap_opts_default(&lo);
        lo.transient = 50;
        lo.periods = 300;
        const double y0[4] = {1.3, 1.5, 0, 0};
        gp_lyap_result r;
        CHECK(gp_det_nd_lyapunov(&m, &lo, 0.0, y0, &r, &err) == GP_OK);
        const double trace = -(2 * p.zeta1 + 2 * p.zeta2 * p.nu);
        double sum = 0;
        for (int i = 0; i < 4; i++)
            sum += r.per_time[i];
        CHECK_CLOSE(sum, trace, 1e-6);
        CHECK(r.events.switches > 0);
        const double twin = twin_exponent(&m, y0, 50, 300, &err);
        const double band = 3 * fmax(r.spread[0], r.block_se[0]) + 1e-4;
        CHECK(fabs(twin - r.per_time[0]) <= band);
        printf("train mu (%.1f, %.1f): exponents %.6f %.6f %.6f %.6f, sum - trace %.2g, "
               "%.3g crossings and %.3g switches a period; lambda1 %.6f, twins %.6f\n",
               p.mu1, p.mu2, r.per_time[0], r.per_time[1], r.per_time[2], r.per_time[3],
               sum - trace, (double)r.events.crossings / r.periods,
               (double)r.events.switches / r.periods, r.per_time[0], twin);
        gp_lyap_result_free(&r);
    }
}

static void test_ou_exponents(void) {
    gp_error err;
    gp_model pm = c3a();
    gp_det_nd m;
    CHECK(gp_det_nd_ou(&m, &pm, 0.5, &err) == GP_OK);
    gp_lyap_opts lo;
    gp_lyap_opts_default(&lo);
    lo.transient = 50;
    lo.periods = 300;
    const double y0[3] = {1.1, 0, 0};
    gp_lyap_result r, r2;
    CHECK(gp_det_nd_lyapunov(&m, &lo, 0.0, y0, &r, &err) == GP_OK);
    CHECK(gp_lyapunov_spectrum(&pm, &lo, 0.0, y0, &r2, &err) == GP_OK);
    CHECK(r.dim == 3);
    /* eta = 0 stays 0 and (x, v, 0) is invariant under J: the plane's two, then -lambda */
    CHECK_CLOSE(r.per_time[0], r2.per_time[0], 1e-6);
    CHECK_CLOSE(r.per_time[1], r2.per_time[1], 1e-6);
    CHECK_CLOSE(r.per_time[2], -0.5, 1e-6);
    printf("OU pair: %.9f %.9f %.9f; the plane's %.9f %.9f\n", r.per_time[0], r.per_time[1],
           r.per_time[2], r2.per_time[0], r2.per_time[1]);
    gp_lyap_result_free(&r);
    gp_lyap_result_free(&r2);
    /* from eta != 0 the same exponents (the load decays) */
    const double y1[3] = {1.1, 0, 0.1};
    CHECK(gp_det_nd_lyapunov(&m, &lo, 0.0, y1, &r, &err) == GP_OK);
    double sum = r.per_time[0] + r.per_time[1] + r.per_time[2];
    CHECK_CLOSE(sum, -pm.alpha - 0.5, 1e-9);
    CHECK_CLOSE(r.per_time[2], -0.5, 1e-6);
    gp_lyap_result_free(&r);
}

static void test_train_orbit(void) {
    gp_error err;
    gp_nd_train p = c5();
    gp_det_nd m;
    CHECK(gp_det_nd_train(&m, &p, &err) == GP_OK);
    gp_var_state s;
    const double y0[4] = {1.3, 1.5, 0, 0};
    gp_det_nd_state_init(&m, &s, y0, 0);
    CHECK(gp_det_nd_flow(&m, NULL, 0.0, 100 * m.period, &s, NULL, &err) == GP_OK);
    double orbit[4], mr[4], mi[4];
    CHECK(gp_det_nd_periodic_orbit(&m, NULL, 0.0, 1, s.y, 0, orbit, mr, mi, &err) == GP_OK);
    const double trace = -(2 * p.zeta1 + 2 * p.zeta2 * p.nu);
    /* the product of the multipliers is det M = e^{tr T} (Liouville, saltation det 1) */
    double complex prod = 1;
    for (int i = 0; i < 4; i++)
        prod *= mr[i] + I * mi[i];
    CHECK_CLOSE(creal(prod), exp(trace * m.period), 1e-9);
    CHECK_CLOSE(cimag(prod), 0, 1e-9);
    /* the monodromy matrix against central differences of the flow */
    gp_var_state v;
    gp_det_nd_state_init(&m, &v, orbit, 4);
    gp_flow_opts o;
    gp_lyap_opts lo;
    gp_lyap_opts_default(&lo);
    o = lo.flow;
    CHECK(gp_det_nd_flow(&m, &o, 0.0, m.period, &v, NULL, &err) == GP_OK);
    for (int i = 0; i < 4; i++)
        CHECK_CLOSE(v.y[i], orbit[i], 1e-9);
    double worst = 0;
    for (int j = 0; j < 4; j++) {
        gp_var_state a, b;
        double ya[4], yb[4];
        memcpy(ya, orbit, sizeof ya);
        memcpy(yb, orbit, sizeof yb);
        ya[j] += 1e-6;
        yb[j] -= 1e-6;
        gp_det_nd_state_init(&m, &a, ya, 0);
        gp_det_nd_state_init(&m, &b, yb, 0);
        CHECK(gp_det_nd_flow(&m, &o, 0.0, m.period, &a, NULL, &err) == GP_OK);
        CHECK(gp_det_nd_flow(&m, &o, 0.0, m.period, &b, NULL, &err) == GP_OK);
        for (int i = 0; i < 4; i++)
            worst = fmax(worst, fabs(v.tangent[j * 4 + i] - (a.y[i] - b.y[i]) / 2e-6));
    }
    CHECK(worst < 1e-6);
    /* the exponents of the orbit are log |mu| / T */
    lo.transient = 20;
    lo.periods = 400;
    gp_lyap_result r;
    CHECK(gp_det_nd_lyapunov(&m, &lo, 0.0, orbit, &r, &err) == GP_OK);
    double want[4];
    for (int i = 0; i < 4; i++)
        want[i] = log(hypot(mr[i], mi[i])) / m.period;
    /* two complex pairs: each exponent oscillates about log |mu| / T with an amplitude of
     * order log(cond V) / t, the mean of each pair converges */
    for (int i = 0; i < 4; i++)
        CHECK_CLOSE(r.per_time[i], want[i], 1e-3);
    for (int i = 0; i < 4; i += 2)
        CHECK_CLOSE(0.5 * (r.per_time[i] + r.per_time[i + 1]), want[i], 1e-6);
    printf("C5 period-1 orbit (%.10f, %.10f, %.10f, %.10f)\n", orbit[0], orbit[1], orbit[2],
           orbit[3]);
    for (int i = 0; i < 4; i++)
        printf("  multiplier %.10f %+.10fi |mu| %.10f: log|mu|/T %.8f, exponent %.8f "
               "(spread %.1g)\n",
               mr[i], mi[i], hypot(mr[i], mi[i]), want[i], r.per_time[i], r.spread[i]);
    printf("  product %.12f against e^{tr T} %.12f; monodromy against differences %.2g\n",
           creal(prod), exp(trace * m.period), worst);
    gp_lyap_result_free(&r);
}

int main(void) {
    test_fields();
    test_linear_exact();
    test_train_decoupled();
    test_linear_exponents();
    test_train_exponents();
    test_ou_exponents();
    test_train_orbit();
    return gp_test_finish("test_det_nd");
}
