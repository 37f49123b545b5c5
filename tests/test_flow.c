/* Tests of the hybrid flows of the three gear models (src/model): closed-form solutions of
 * the linear pieces (damped oscillator, zero-stiffness flight), analytic event times, an
 * independent piecewise closed-form integration of the square-wave/backlash model with
 * double-sided impacts, forward-backward round trips, the impact law, chatter ending in
 * sticking with bounded work and release at the analytic instant, and case C4. */
#include "gearpi/model.h"
#include "reference_cases.h"
#include "testutil.h"

#include <complex.h>
#include <math.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ---- closed form of a linear piece ----------------------------------------------------
 * u'' + alpha u' + kappa u = c0 + fc cos(W t) + fs sin(W t), from (t0, u0, v0); kappa >= 0,
 * alpha > 0, alpha^2 != 4 kappa. Particular part: c0 / kappa (kappa > 0) or c0 t / alpha
 * (kappa = 0), plus A cos + B sin; homogeneous part: two exponentials with the (complex)
 * roots of l^2 + alpha l + kappa = 0. */
typedef struct {
    double alpha, kappa, c0, fc, fs, W, t0;
    double A, B;
    double complex l1, l2, C1, C2;
} linsol;

static void lin_particular(const linsol *s, double t, double *u, double *v) {
    double pu, pv;
    if (s->kappa > 0.0) {
        pu = s->c0 / s->kappa;
        pv = 0.0;
    } else {
        pu = s->c0 * t / s->alpha;
        pv = s->c0 / s->alpha;
    }
    *u = pu + s->A * cos(s->W * t) + s->B * sin(s->W * t);
    *v = pv - s->A * s->W * sin(s->W * t) + s->B * s->W * cos(s->W * t);
}

static linsol lin_make(double alpha, double kappa, double c0, double fc, double fs, double W,
                       double t0, double u0, double v0) {
    linsol s = {.alpha = alpha, .kappa = kappa, .c0 = c0, .fc = fc, .fs = fs, .W = W, .t0 = t0};
    const double p = kappa - W * W, q = alpha * W, det = p * p + q * q;
    /* p A + q B = fc, -q A + p B = fs */
    s.A = (p * fc - q * fs) / det;
    s.B = (q * fc + p * fs) / det;
    const double complex disc = csqrt((double complex)(alpha * alpha - 4.0 * kappa));
    s.l1 = (-alpha + disc) / 2.0;
    s.l2 = (-alpha - disc) / 2.0;
    double pu, pv;
    lin_particular(&s, t0, &pu, &pv);
    const double d0 = u0 - pu, d1 = v0 - pv;
    s.C2 = (s.l1 * d0 - d1) / (s.l1 - s.l2);
    s.C1 = d0 - s.C2;
    return s;
}

static void lin_eval(const linsol *s, double t, double *u, double *v) {
    double pu, pv;
    lin_particular(s, t, &pu, &pv);
    const double complex e1 = cexp(s->l1 * (t - s->t0)), e2 = cexp(s->l2 * (t - s->t0));
    *u = pu + creal(s->C1 * e1 + s->C2 * e2);
    *v = pv + creal(s->l1 * s->C1 * e1 + s->l2 * s->C2 * e2);
}

/* First time in (ta, tb] where u - level crosses zero in direction dir (+1: rising, -1:
 * falling, 0: either), scanning by dt and bisecting to machine precision; tb + 1 if none. */
static double lin_cross(const linsol *s, double level, int dir, double ta, double tb, double dt) {
    double u, v;
    lin_eval(s, ta, &u, &v);
    double ga = u - level, a = ta;
    while (a < tb) {
        const double b = fmin(a + dt, tb);
        lin_eval(s, b, &u, &v);
        const double gb = u - level;
        const int rising = ga < 0.0 && gb >= 0.0, falling = ga > 0.0 && gb <= 0.0;
        if ((rising && dir >= 0) || (falling && dir <= 0)) {
            double lo = a, hi = b;
            for (int i = 0; i < 200; i++) {
                const double mid = 0.5 * (lo + hi);
                if (mid <= lo || mid >= hi)
                    break;
                lin_eval(s, mid, &u, &v);
                if (((u - level) < 0.0) == (ga < 0.0) && u != level)
                    lo = mid;
                else
                    hi = mid;
            }
            return hi;
        }
        a = b;
        ga = gb;
    }
    return tb + 1.0;
}

/* ---- model utilities ------------------------------------------------------------------ */

static void test_utilities(void) {
    gp_model_type ty;
    CHECK(gp_model_type_parse("piecewise", &ty) == 0 && ty == GP_MODEL_PIECEWISE);
    CHECK(gp_model_type_parse("rattle", &ty) == 0 && ty == GP_MODEL_RATTLE);
    CHECK(gp_model_type_parse("smooth", &ty) == 0 && ty == GP_MODEL_SMOOTH);
    CHECK(gp_model_type_parse("cubic", &ty) == -1);
    CHECK(strcmp(gp_model_type_name(GP_MODEL_RATTLE), "rattle") == 0);
    CHECK(gp_model_type_name((gp_model_type)42) == NULL);

    gp_model m = gp_test_piecewise_model(0.1, 0.4, 0.1, 0.85, 1.2, 0.8, 0.5);
    const double T = 2.0 * M_PI / 0.85;
    CHECK_CLOSE(gp_model_period(&m), T, 1e-15);
    gp_model r = gp_test_rattle_model(0.05, 0.1, 0.3, 0.9);
    r.omega = 3.0; /* ignored by the rattle model */
    CHECK_CLOSE(gp_model_period(&r), 2.0 * M_PI, 1e-15);
    /* Square wave: kappa1 on [kT, kT + T/2), kappa2 on [kT + T/2, (k+1)T); at a switch the
     * new phase. */
    CHECK(gp_model_stiffness(&m, 0.0) == 1.2);
    CHECK(gp_model_stiffness(&m, 0.25 * T) == 1.2);
    CHECK(gp_model_stiffness(&m, 0.75 * T) == 0.8);
    CHECK(gp_model_stiffness(&m, -0.25 * T) == 0.8);
    double sw[16];
    const int n = gp_model_switch_times(&m, 0.0, 3.0 * T, sw, 16);
    CHECK(n == 6); /* T/2, T, 3T/2, 2T, 5T/2, 3T: (0, 3T] */
    for (int i = 0; i < n && i < 16; i++) {
        CHECK_CLOSE(sw[i], 0.5 * T * (i + 1), 1e-12);
        if (i > 0)
            CHECK(sw[i] > sw[i - 1]);
        /* The stiffness at the switch instant is the one of the phase that starts there,
         * and just before it the other one. */
        const double after = (i % 2 == 0) ? 0.8 : 1.2;
        CHECK(gp_model_stiffness(&m, sw[i]) == after);
        CHECK(gp_model_stiffness(&m, sw[i] - 1e-9) != after);
    }
    CHECK(gp_model_switch_times(&m, 0.0, 3.0 * T, sw, 2) == 2);

    /* The options a flow runs with: the defaults for NULL; the caller's, with a missing
     * step budget (0 or negative) taken from the defaults. */
    gp_flow_opts def, given, run;
    gp_flow_opts_default(&def);
    gp_flow_opts_resolve(NULL, &run);
    CHECK(run.rtol == def.rtol && run.atol == def.atol && run.max_steps == def.max_steps &&
          run.chatter_time == def.chatter_time && run.method == def.method);
    given = def;
    given.rtol = 1e-6;
    given.max_steps = 0;
    gp_flow_opts_resolve(&given, &run);
    CHECK(run.rtol == 1e-6 && run.max_steps == def.max_steps && def.max_steps > 0);
    given.max_steps = 17;
    gp_flow_opts_resolve(&given, &run);
    CHECK(run.max_steps == 17 && run.rtol == 1e-6);
    gp_model sm = {.type = GP_MODEL_SMOOTH, .omega = 1.1, .eps = 0.065, .zeta = 0.05};
    CHECK(gp_model_switch_times(&sm, 0.0, 100.0, sw, 16) == 0);
    CHECK(gp_model_switch_times(&r, 0.0, 100.0, sw, 16) == 0);
    CHECK_CLOSE(gp_model_stiffness(&sm, 2.0), 1.0 + 0.065 * cos(2.2), 1e-15);
    CHECK(gp_model_stiffness(&r, 1.0) == 0.0);
    /* Accelerations as written in MODELS.md §2. */
    CHECK_CLOSE(gp_model_accel(&m, 0.1, 1.5, 0.2), 0.4 + 0.1 * cos(0.085) - 0.02 - 1.2 * 0.5,
                1e-15);
    CHECK_CLOSE(gp_model_accel(&m, 0.1, 0.5, 0.2), 0.4 + 0.1 * cos(0.085) - 0.02, 1e-15);
    CHECK_CLOSE(gp_model_accel(&m, 0.1, -1.5, 0.2), 0.4 + 0.1 * cos(0.085) - 0.02 + 1.2 * 0.5,
                1e-15);
    CHECK_CLOSE(gp_model_accel(&r, 0.7, 0.3, -0.4),
                0.1 + 0.3 * (sin(0.7) - 0.05 * cos(0.7)) + 0.05 * 0.4, 1e-15);
    sm.a0 = 0.9076;
    sm.a1 = 1.096;
    sm.a3 = -0.2035;
    sm.f0 = 0.15;
    sm.f1 = 0.1;
    const double c = cos(1.1 * 0.3);
    CHECK_CLOSE(gp_model_accel(&sm, 0.3, -0.9, 0.1),
                (0.15 - 0.9076) + (0.1 - 0.065 * 0.9076) * c - 0.01 -
                    (1.0 + 0.065 * c) * (1.096 * -0.9 - 0.2035 * -0.729),
                1e-14);
    CHECK(gp_model_region(1.5) == 1 && gp_model_region(-1.5) == -1 && gp_model_region(0.3) == 0);
}

/* ---- smooth model ---------------------------------------------------------------------- */

/* Classic RK4 with fixed steps on the smooth model, written here independently. */
static void smooth_rk4(const gp_model *m, double t0, double t1, int n, double *x, double *v) {
    const double h = (t1 - t0) / n;
    for (int i = 0; i < n; i++) {
        const double t = t0 + i * h;
        double k1x = *v, k1v = gp_model_accel(m, t, *x, *v);
        double k2x = *v + 0.5 * h * k1v, k2v = gp_model_accel(m, t + 0.5 * h, *x + 0.5 * h * k1x, k2x);
        double k3x = *v + 0.5 * h * k2v, k3v = gp_model_accel(m, t + 0.5 * h, *x + 0.5 * h * k2x, k3x);
        double k4x = *v + h * k3v, k4v = gp_model_accel(m, t + h, *x + h * k3x, k4x);
        *x += h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
        *v += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
}

static void test_smooth(void) {
    gp_flow_opts o;
    gp_flow_opts_default(&o);
    gp_error err;
    /* eps = 0, a3 = 0: x'' + 2 zeta x' + a1 x = (f0 - a0) + f1 cos wt, a damped linear
     * oscillator under harmonic forcing. */
    gp_model m = {.type = GP_MODEL_SMOOTH, .zeta = 0.05, .eps = 0.0, .omega = 1.1, .f0 = 0.15,
                  .f1 = 0.1, .a0 = 0.9076, .a1 = 1.096, .a3 = 0.0};
    linsol ls = lin_make(0.1, 1.096, 0.15 - 0.9076, 0.1, 0.0, 1.1, 0.0, -0.9, 0.2);
    gp_state s = {.x = -0.9, .v = 0.2};
    double worst = 0.0, t = 0.0;
    for (int i = 1; i <= 8; i++) {
        const double ti = 7.3 * i;
        gp_flow_record rec;
        CHECK(gp_model_flow(&m, &o, t, ti, &s, &rec, &err) == GP_OK);
        t = ti;
        double u, v;
        lin_eval(&ls, ti, &u, &v);
        CHECK_CLOSE(s.x, u, 1e-9);
        CHECK_CLOSE(s.v, v, 1e-9);
        worst = fmax(worst, fmax(fabs(s.x - u), fabs(s.v - v)));
        CHECK(rec.steps > 0 && rec.time_in_contact == 0.0 && rec.impacts == 0);
    }
    printf("smooth linear: worst error vs closed form %.3g\n", worst);

    /* The nonlinear C2 model against an independent fixed-step RK4 (h = 1e-3: its global
     * error is ~1e-12 here), then backwards to the start. */
    m.eps = 0.065;
    m.a3 = -0.2035;
    gp_state s2 = {.x = -0.9, .v = 0.0};
    CHECK(gp_model_flow(&m, &o, 0.0, 20.0, &s2, NULL, &err) == GP_OK);
    double xr = -0.9, vr = 0.0;
    smooth_rk4(&m, 0.0, 20.0, 20000, &xr, &vr);
    CHECK_CLOSE(s2.x, xr, 1e-9);
    CHECK_CLOSE(s2.v, vr, 1e-9);
    printf("smooth C2: |x - x_rk4| = %.3g, |v - v_rk4| = %.3g\n", fabs(s2.x - xr), fabs(s2.v - vr));
    CHECK(gp_model_flow(&m, &o, 20.0, 0.0, &s2, NULL, &err) == GP_OK);
    CHECK_CLOSE(s2.x, -0.9, 1e-8);
    CHECK_CLOSE(s2.v, 0.0, 1e-8);
}

/* ---- piecewise model ------------------------------------------------------------------- */

/* Independent integration of the piecewise model: on each stiffness segment (instants
 * computed here as k T / 2 for duty 1/2) and contact region the equation is linear with
 * constant coefficients and solved in closed form; crossings of u = +-1 are found on the
 * closed form by scanning (dt = 1e-3) and bisection. */
typedef struct {
    double x, v, contact_time;
    int crossings, switches, visited_high, visited_low;
} pw_ref;

static pw_ref piecewise_reference(const gp_model *m, double t0, double t1, double x0, double v0) {
    pw_ref r = {.x = x0, .v = v0};
    const double T = 2.0 * M_PI / m->omega, half = 0.5 * T;
    int region = (x0 > 1.0) ? 1 : (x0 < -1.0) ? -1 : 0;
    double t = t0;
    while (t < t1) {
        const double kk = floor(t / half + 1e-12);
        double te = (kk + 1.0) * half;
        if (te <= t)
            te += half;
        const int is_switch = te <= t1;
        if (!is_switch)
            te = t1;
        const long phase = (long)kk;
        const double kappa = (phase % 2 == 0) ? m->kappa1 : m->kappa2;
        while (t < te) {
            const double kap = (region == 0) ? 0.0 : kappa;
            const double c0 = m->f0 + (region > 0 ? kappa : region < 0 ? -kappa : 0.0);
            linsol ls = lin_make(m->alpha, kap, c0, m->f1, 0.0, m->omega, t, r.x, r.v);
            double tc = te + 1.0;
            int next = region;
            if (region == 0) {
                const double th = lin_cross(&ls, 1.0, +1, t, te, 1e-3);
                const double tl = lin_cross(&ls, -1.0, -1, t, te, 1e-3);
                if (th <= te && th <= tl) {
                    tc = th;
                    next = 1;
                } else if (tl <= te) {
                    tc = tl;
                    next = -1;
                }
            } else {
                tc = lin_cross(&ls, region > 0 ? 1.0 : -1.0, -region, t, te, 1e-3);
                next = 0;
            }
            const double tend = (tc <= te) ? tc : te;
            lin_eval(&ls, tend, &r.x, &r.v);
            if (region != 0)
                r.contact_time += tend - t;
            if (region > 0)
                r.visited_high = 1;
            if (region < 0)
                r.visited_low = 1;
            if (tc <= te) {
                region = next;
                r.crossings++;
            }
            t = tend;
        }
        if (is_switch)
            r.switches++;
    }
    return r;
}

static void test_piecewise(void) {
    gp_flow_opts o;
    gp_flow_opts_default(&o);
    gp_error err;

    /* Zero-stiffness flight: from u = -0.8 moving up slowly the teeth stay separated for a
     * while; compare with u'' + alpha u' = f0 + f1 cos(W t) before the first contact. */
    {
        gp_model m = gp_test_piecewise_model(0.1, 0.4, 0.1, 0.85, 1.2, 0.8, 0.5);
        linsol ls = lin_make(0.1, 0.0, 0.4, 0.1, 0.0, 0.85, 0.0, -0.8, 0.0);
        const double tc = lin_cross(&ls, 1.0, +1, 0.0, 50.0, 1e-3);
        CHECK(tc > 2.0 && tc < 50.0);
        double worst = 0.0;
        for (int i = 1; i <= 5; i++) {
            const double ti = tc * i / 5.5;
            gp_state s = {.x = -0.8, .v = 0.0};
            gp_flow_record rec;
            CHECK(gp_model_flow(&m, &o, 0.0, ti, &s, &rec, &err) == GP_OK);
            double u, v;
            lin_eval(&ls, ti, &u, &v);
            CHECK_CLOSE(s.x, u, 1e-9);
            CHECK_CLOSE(s.v, v, 1e-9);
            CHECK(rec.contact_crossings == 0 && rec.time_in_contact == 0.0);
            worst = fmax(worst, fmax(fabs(s.x - u), fabs(s.v - v)));
        }
        printf("piecewise free flight: worst error vs closed form %.3g (contact at t = %.6f)\n",
               worst, tc);
        /* The contact instant itself: flowing to just after it, the time in contact is the
         * distance past the analytic crossing. */
        gp_state s = {.x = -0.8, .v = 0.0};
        gp_flow_record rec;
        CHECK(gp_model_flow(&m, &o, 0.0, tc + 0.01, &s, &rec, &err) == GP_OK);
        CHECK(rec.contact_crossings == 1);
        CHECK_CLOSE(rec.time_in_contact, 0.01, 1e-10);
        printf("piecewise contact time: |error| = %.3g\n", fabs(rec.time_in_contact - 0.01));
    }

    /* Double-sided impacts: a strongly forced pair, against the independent closed-form
     * integration, then back to the start. */
    {
        gp_model m = gp_test_piecewise_model(0.1, 0.1, 0.5, 0.8, 1.2, 0.8, 0.5);
        const double T = gp_model_period(&m);
        const double t1 = 6.0 * T;
        pw_ref ref = piecewise_reference(&m, 0.0, t1, 0.0, 1.0);
        CHECK(ref.visited_high && ref.visited_low);
        gp_state s = {.x = 0.0, .v = 1.0};
        gp_flow_record rec;
        CHECK(gp_model_flow(&m, &o, 0.0, t1, &s, &rec, &err) == GP_OK);
        CHECK_CLOSE(s.x, ref.x, 1e-8);
        CHECK_CLOSE(s.v, ref.v, 1e-8);
        CHECK_CLOSE(rec.time_in_contact, ref.contact_time, 1e-8);
        CHECK(rec.contact_crossings == ref.crossings);
        CHECK(rec.switches == ref.switches);
        CHECK(rec.switches == 12);
        printf("piecewise double-sided: %d crossings, %d switches, %ld steps; |dx| = %.3g, "
               "|dv| = %.3g, |d contact time| = %.3g\n",
               rec.contact_crossings, rec.switches, rec.steps, fabs(s.x - ref.x),
               fabs(s.v - ref.v), fabs(rec.time_in_contact - ref.contact_time));
        /* Round trip over 2T (with contact on both sides): backwards, the damping makes
         * errors grow by up to e^(alpha t) ~ 4.8 in flight (and e^(alpha t / 2) in contact),
         * so the forward error (~1e-9) comes back as a few 1e-9. */
        const double t2 = 2.0 * T;
        pw_ref ref2 = piecewise_reference(&m, 0.0, t2, 0.0, 1.0);
        CHECK(ref2.visited_high && ref2.visited_low);
        gp_state s2 = {.x = 0.0, .v = 1.0};
        CHECK(gp_model_flow(&m, &o, 0.0, t2, &s2, &rec, &err) == GP_OK);
        CHECK(gp_model_flow(&m, &o, t2, 0.0, &s2, &rec, &err) == GP_OK);
        CHECK_CLOSE(s2.x, 0.0, 1e-8);
        CHECK_CLOSE(s2.v, 1.0, 1e-8);
        CHECK(rec.contact_crossings == ref2.crossings);
        CHECK(rec.switches == 4);
        CHECK_CLOSE(rec.time_in_contact, ref2.contact_time, 1e-8);
        printf("piecewise round trip over 2T (%d crossings): |dx| = %.3g, |dv| = %.3g\n",
               ref2.crossings, fabs(s2.x), fabs(s2.v - 1.0));
    }

    /* C3 (single-sided regime), from an off-grid start and phase, against the reference. */
    {
        gp_model m = gp_test_piecewise_model(0.1, 0.4, 0.1, 0.85, 1.2, 0.8, 0.5);
        const double T = gp_model_period(&m);
        pw_ref ref = piecewise_reference(&m, 0.3, 10.0 * T, 1.1, 0.0);
        gp_state s = {.x = 1.1, .v = 0.0};
        CHECK(gp_model_flow(&m, &o, 0.3, 10.0 * T, &s, NULL, &err) == GP_OK);
        CHECK_CLOSE(s.x, ref.x, 1e-8);
        CHECK_CLOSE(s.v, ref.v, 1e-8);
    }

    /* Step budget: GP_ERR_STEP naming t and the state. */
    {
        gp_model m = gp_test_piecewise_model(0.1, 0.4, 0.1, 0.85, 1.2, 0.8, 0.5);
        gp_flow_opts few = o;
        few.max_steps = 10;
        gp_state s = {.x = 1.1, .v = 0.0};
        gp_error_clear(&err);
        CHECK(gp_model_flow(&m, &few, 0.0, 100.0, &s, NULL, &err) == GP_ERR_STEP);
        CHECK(strstr(err.message, "t =") != NULL);
        CHECK(strstr(err.message, "(x, v)") != NULL);
        printf("budget error: %s\n", err.message);
    }
}

/* ---- rattle model ---------------------------------------------------------------------- */

/* Free flight x'' + alpha x' = f0 + f1 (sin t - alpha cos t) from (t0, x0, v0). */
static linsol rattle_flight(const gp_model *m, double t0, double x0, double v0) {
    return lin_make(m->alpha, 0.0, m->f0, -m->alpha * m->f1, m->f1, 1.0, t0, x0, v0);
}

static void test_rattle(void) {
    gp_flow_opts o;
    gp_flow_opts_default(&o);
    gp_error err;

    /* Free flight and the first impact of C4 (s = 0.9) from (0, 0.5). */
    {
        gp_model m = gp_test_rattle_model(0.05, 0.1, 0.3, 0.9);
        linsol ls = rattle_flight(&m, 0.0, 0.0, 0.5);
        /* The closed form also satisfies x = -f1 sin t + f0 t / alpha + c1 + c2 e^{-alpha t}
         * (checked at one instant as a guard against a wrong particular solution). */
        {
            const double c2 = -(0.5 - m.f0 / m.alpha + m.f1) / m.alpha, c1 = -c2;
            double u, v;
            lin_eval(&ls, 1.7, &u, &v);
            CHECK_CLOSE(u, c1 + c2 * exp(-m.alpha * 1.7) + m.f0 * 1.7 / m.alpha - m.f1 * sin(1.7),
                        1e-13);
        }
        const double ti = lin_cross(&ls, 1.0, +1, 0.0, 20.0, 1e-3);
        CHECK(ti > 0.5 && ti < 20.0);
        double worst = 0.0;
        for (int i = 1; i <= 4; i++) {
            const double t = ti * i / 4.5;
            gp_state s = {.x = 0.0, .v = 0.5};
            CHECK(gp_model_flow(&m, &o, 0.0, t, &s, NULL, &err) == GP_OK);
            double u, v;
            lin_eval(&ls, t, &u, &v);
            CHECK_CLOSE(s.x, u, 1e-9);
            CHECK_CLOSE(s.v, v, 1e-9);
            worst = fmax(worst, fmax(fabs(s.x - u), fabs(s.v - v)));
        }
        printf("rattle free flight: worst error vs closed form %.3g (impact at t = %.9f)\n",
               worst, ti);
        /* Across the impact: the state a little later, traced back to the wall by the
         * closed form, gives the impact instant and v+; v+^2 / v-^2 = s^2. */
        double xm, vm;
        lin_eval(&ls, ti, &xm, &vm);
        CHECK(vm > 0.0);
        const double dt = 0.05;
        gp_state s = {.x = 0.0, .v = 0.5};
        gp_flow_record rec;
        CHECK(gp_model_flow(&m, &o, 0.0, ti + dt, &s, &rec, &err) == GP_OK);
        CHECK(rec.impacts == 1);
        CHECK(s.x < 1.0);
        linsol back = rattle_flight(&m, ti + dt, s.x, s.v);
        /* Where the traced-back flight meets the wall (it is inside the gap after ti). */
        double lo = ti - 0.01, hi = ti + 0.5 * dt;
        for (int k = 0; k < 200; k++) {
            const double mid = 0.5 * (lo + hi);
            double u, v;
            lin_eval(&back, mid, &u, &v);
            if (u > 1.0)
                lo = mid;
            else
                hi = mid;
        }
        double xw, vp;
        lin_eval(&back, hi, &xw, &vp);
        CHECK_CLOSE(hi, ti, 1e-10);
        const double ratio = (vp * vp) / (vm * vm);
        CHECK_CLOSE(ratio, 0.81, 1e-9);
        CHECK(vp < 0.0);
        printf("rattle impact: |t - t_exact| = %.3g, KE ratio %.12f (s^2 = 0.81)\n",
               fabs(hi - ti), ratio);

        /* Backwards with the impact inverted: back to the start. */
        CHECK(gp_model_flow(&m, &o, ti + dt, 0.0, &s, &rec, &err) == GP_OK);
        CHECK(rec.impacts == 1);
        CHECK_CLOSE(s.x, 0.0, 1e-9);
        CHECK_CLOSE(s.v, 0.5, 1e-9);
    }

    /* Chatter under a constant force a into the upper wall (f1 = 0, f0 = a), s = 0.8, from
     * rest at x = 0.5. With v- the first impact speed (closed form), the k-th flight starts
     * with speed s^k v- and (damping aside) lasts tau_k = 2 s^k v- / a and leaves the wall by
     * d_k = (s^k v-)^2 / (2 a). The flow sticks at the first k with tau_k / (1 - s) <=
     * chatter_time or d_k <= atol, i.e. once s^k v- <= v* = max(chatter_time a (1 - s) / 2,
     * sqrt(2 a atol)): K = ceil(log(v* / v-) / log s) impacts; damping takes a little more
     * speed per flight, so a few fewer (total chatter time ~ 2 v- / (a (1 - s)) ~ 5, and
     * e^(-alpha 5) ~ 0.78 ~ one factor s). Work: each flight starts with h = tau / 4 and the
     * controller may grow a step tenfold, so a flight that the 5th-order pair integrates
     * almost exactly (a parabola with weak damping) needs 2 accepted steps; allow 4. The stuck
     * phase samples the force with steps of at most T/16. */
    {
        const double a = 0.5, s_ = 0.8, alpha = 0.05;
        gp_model m = gp_test_rattle_model(alpha, a, 0.0, s_);
        linsol fl = lin_make(alpha, 0.0, a, 0.0, 0.0, 1.0, 0.0, 0.5, 0.0);
        const double t_imp = lin_cross(&fl, 1.0, +1, 0.0, 10.0, 1e-3);
        double xi, vi;
        lin_eval(&fl, t_imp, &xi, &vi);
        const double vstar = fmax(o.chatter_time * a * (1.0 - s_) / 2.0, sqrt(2.0 * a * o.atol));
        const int K = (int)ceil(log(vstar / vi) / log(s_));
        gp_state s = {.x = 0.5, .v = 0.0};
        gp_flow_record rec;
        const double t_a = t_imp - 1e-3, t_end = 20.0;
        CHECK(gp_model_flow(&m, &o, 0.0, t_a, &s, &rec, &err) == GP_OK);
        CHECK(rec.impacts == 0);
        CHECK(gp_model_flow(&m, &o, t_a, t_end, &s, &rec, &err) == GP_OK);
        CHECK(s.stuck == GP_STUCK_HIGH && s.x == 1.0 && s.v == 0.0);
        CHECK(rec.stick_events == 1);
        CHECK(rec.impacts <= K && rec.impacts >= K - 3);
        const long bound = 4L * rec.impacts + (long)ceil((t_end - t_a) / (2.0 * M_PI / 16.0)) + 10;
        CHECK(rec.steps <= bound);
        printf("chatter: %d impacts (predicted %d without damping), %ld steps (bound %ld)\n",
               rec.impacts, K, rec.steps, bound);
        /* Stuck states stay stuck under a force that never reverses, and cannot go back. */
        gp_flow_record rec2;
        CHECK(gp_model_flow(&m, &o, 20.0, 40.0, &s, &rec2, &err) == GP_OK);
        CHECK(s.stuck == GP_STUCK_HIGH && rec2.impacts == 0);
        gp_error_clear(&err);
        CHECK(gp_model_flow(&m, &o, 40.0, 30.0, &s, NULL, &err) == GP_ERR_UNSUPPORTED);
        CHECK(strlen(err.message) > 0);
        /* The mirror image: a force into the lower wall sticks there. */
        gp_model ml = gp_test_rattle_model(alpha, -a, 0.0, s_);
        gp_state sl = {.x = -0.5, .v = 0.0};
        CHECK(gp_model_flow(&ml, &o, 0.0, t_end, &sl, &rec2, &err) == GP_OK);
        CHECK(sl.stuck == GP_STUCK_LOW && sl.x == -1.0 && sl.v == 0.0);
        CHECK(rec2.impacts == rec.impacts && rec2.stick_events == 1);
        /* A stuck state whose force already points into the gap is released at once. */
        gp_state st = {.x = 1.0, .v = 0.0, .stuck = GP_STUCK_HIGH};
        CHECK(gp_model_flow(&ml, &o, 0.0, 1.0, &st, &rec2, &err) == GP_OK);
        CHECK(st.stuck == GP_FREE && st.x < 1.0);
        linsol fr = lin_make(alpha, 0.0, -a, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0);
        double ur, vr;
        lin_eval(&fr, 1.0, &ur, &vr);
        CHECK_CLOSE(st.x, ur, 1e-10);
        CHECK_CLOSE(st.v, vr, 1e-10);
    }

    /* Release: F(t) = f0 + f1 (sin t - alpha cos t) = f0 + f1 R sin(t - phi), R^2 = 1 + alpha^2,
     * phi = atan(alpha). From rest near the wall at t = phi the force presses the pair onto
     * x = +1 (chatter, s = 0.8, then sticking), and first points back into the gap at
     * t_r = phi + pi + asin(f0 / (f1 R)). */
    {
        const double alpha = 0.05, f0 = 0.5, f1 = 1.0;
        gp_model m = gp_test_rattle_model(alpha, f0, f1, 0.8);
        const double R = sqrt(1.0 + alpha * alpha), phi = atan(alpha);
        const double tr = phi + M_PI + asin(f0 / (f1 * R));
        gp_state s = {.x = 0.95, .v = 0.0};
        gp_flow_record rec;
        CHECK(gp_model_flow(&m, &o, phi, tr - 1e-3, &s, &rec, &err) == GP_OK);
        CHECK(s.stuck == GP_STUCK_HIGH && rec.stick_events == 1 && rec.impacts > 5);
        /* Still stuck 5e-9 before the analytic release, free 5e-9 after it. */
        gp_state before = s, after = s;
        CHECK(gp_model_flow(&m, &o, tr - 1e-3, tr - 5e-9, &before, &rec, &err) == GP_OK);
        CHECK(before.stuck == GP_STUCK_HIGH);
        CHECK(gp_model_flow(&m, &o, tr - 1e-3, tr + 5e-9, &after, &rec, &err) == GP_OK);
        CHECK(after.stuck == GP_FREE && after.x <= 1.0);
        /* After the release the flight is the closed form from (1, 0) at t_r. */
        const double dt = 0.3;
        CHECK(gp_model_flow(&m, &o, tr + 5e-9, tr + dt, &after, &rec, &err) == GP_OK);
        CHECK(after.stuck == GP_FREE && after.x < 1.0 && after.v < 0.0 && rec.impacts == 0);
        linsol f = rattle_flight(&m, tr, 1.0, 0.0);
        double u, v;
        lin_eval(&f, tr + dt, &u, &v);
        CHECK_CLOSE(after.x, u, 1e-9);
        CHECK_CLOSE(after.v, v, 1e-9);
        printf("release: within 5e-9 of t_r = %.12f; after %.1f |dx| = %.3g, |dv| = %.3g\n", tr,
               dt, fabs(after.x - u), fabs(after.v - v));
    }

    /* C4 to t = 300 for s = 0.9 and 0.8: no error, the state stays in the gap (its speed is
     * measured by bench_mc, not asserted here). */
    for (int k = 0; k < 2; k++) {
        const double s_ = k == 0 ? 0.9 : 0.8;
        gp_model m = gp_test_rattle_model(0.05, 0.1, 0.3, s_);
        gp_state s = {.x = 0.0, .v = 0.5};
        long steps = 0;
        int impacts = 0, sticks = 0, inside = 1;
        gp_status st = GP_OK;
        for (int i = 0; i < 3000 && st == GP_OK; i++) {
            gp_flow_record rec;
            st = gp_model_flow(&m, &o, 0.1 * i, 0.1 * (i + 1), &s, &rec, &err);
            steps += rec.steps;
            impacts += rec.impacts;
            sticks += rec.stick_events;
            if (!(fabs(s.x) <= 1.0) || !isfinite(s.v))
                inside = 0;
        }
        CHECK(st == GP_OK);
        CHECK(inside);
        CHECK(impacts > 10);
        printf("C4 s = %.1f: t = 300, %ld steps, %d impacts, %d stick events, "
               "final (%.6f, %.6f)\n",
               s_, steps, impacts, sticks, s.x, s.v);
    }

    /* Round trip with impacts (s = 0.9, no sticking): forward 15, back to the start. */
    {
        gp_model m = gp_test_rattle_model(0.05, 0.1, 0.3, 0.9);
        gp_state s = {.x = 0.0, .v = 0.5};
        gp_flow_record rec, rec_b;
        CHECK(gp_model_flow(&m, &o, 0.0, 15.0, &s, &rec, &err) == GP_OK);
        CHECK(rec.impacts >= 2 && rec.stick_events == 0);
        CHECK(gp_model_flow(&m, &o, 15.0, 0.0, &s, &rec_b, &err) == GP_OK);
        CHECK(rec_b.impacts == rec.impacts);
        CHECK_CLOSE(s.x, 0.0, 1e-8);
        CHECK_CLOSE(s.v, 0.5, 1e-8);
        printf("rattle round trip (%d impacts): |dx| = %.3g, |dv| = %.3g\n", rec.impacts,
               fabs(s.x), fabs(s.v - 0.5));
    }

    /* States outside the gap are refused; a state on the wall moving outward impacts at once. */
    {
        gp_model m = gp_test_rattle_model(0.05, 0.1, 0.3, 0.9);
        gp_state s = {.x = 1.5, .v = 0.0};
        CHECK(gp_model_flow(&m, &o, 0.0, 1.0, &s, NULL, &err) == GP_ERR_INVALID);
        gp_state w = {.x = -1.0, .v = -0.4};
        gp_flow_record rec;
        CHECK(gp_model_flow(&m, &o, 0.0, 0.1, &w, &rec, &err) == GP_OK);
        CHECK(rec.impacts == 1 && w.x > -1.0);
        linsol fl = rattle_flight(&m, 0.0, -1.0, 0.36);
        double u, v;
        lin_eval(&fl, 0.1, &u, &v);
        CHECK_CLOSE(w.x, u, 1e-10);
        CHECK_CLOSE(w.v, v, 1e-10);
    }
}

/* Fault injection: a NaN parameter, a blow-up, a tiny step budget; the state is unchanged. */
static void test_faults(void) {
    gp_flow_opts o;
    gp_flow_opts_default(&o);
    gp_error err;
    gp_model m = gp_test_piecewise_model(0.1, NAN, 0.1, 0.85, 1.2, 0.8, 0.5);
    gp_state s = {.x = 0.3, .v = 0.2};
    gp_error_clear(&err);
    CHECK(gp_model_flow(&m, &o, 0.0, 1.0, &s, NULL, &err) == GP_ERR_NUMERIC);
    CHECK(s.x == 0.3 && s.v == 0.2);
    CHECK(strstr(err.message, "t =") != NULL);
    /* Softening cubic far beyond its saddle: x'' = 5 x^3 escapes in finite time. */
    gp_model sm = {.type = GP_MODEL_SMOOTH, .zeta = 0.05, .omega = 1.0, .a1 = 0.0, .a3 = -5.0};
    gp_state b = {.x = 2.0, .v = 0.0};
    gp_error_clear(&err);
    const gp_status st = gp_model_flow(&sm, &o, 0.0, 10.0, &b, NULL, &err);
    CHECK(st == GP_ERR_STEP || st == GP_ERR_NUMERIC);
    CHECK(b.x == 2.0 && b.v == 0.0);
    CHECK(strstr(err.message, "t =") != NULL);
    printf("blow-up: %s\n", err.message);
    gp_model r = gp_test_rattle_model(0.05, 0.1, 0.3, 0.9);
    o.max_steps = 20;
    gp_state rs = {.x = 0.0, .v = 0.5};
    CHECK(gp_model_flow(&r, &o, 0.0, 100.0, &rs, NULL, &err) == GP_ERR_STEP);
    CHECK(rs.x == 0.0 && rs.v == 0.5);
    CHECK(strstr(err.message, "t =") != NULL);
    CHECK(gp_model_flow(NULL, &o, 0.0, 1.0, &rs, NULL, &err) == GP_ERR_INVALID);
}

/* Calls that start or end a few ulp from a stiffness switch (uniform sample times hit
 * this all the time) must succeed and agree with a call from the switch itself. */
static void test_near_switch(void) {
    gp_model m = {.type = GP_MODEL_PIECEWISE, .omega = 0.75, .f0 = 0.4, .f1 = 0.1, .alpha = 0.1,
                  .kappa1 = 1.2, .kappa2 = 0.8, .duty = 0.5};
    gp_flow_opts o;
    gp_flow_opts_default(&o);
    const double T = gp_model_period(&m);
    const double ts = 1.5 * T, t1 = ts + T / 12;
    gp_state ref = {.x = 1.1, .v = 0.0};
    gp_error err;
    CHECK(gp_model_flow(&m, &o, ts, t1, &ref, NULL, &err) == GP_OK);
    double t0 = ts;
    for (int k = 1; k <= 4; k++) {
        t0 = nextafter(t0, 0.0);
        gp_state s = {.x = 1.1, .v = 0.0};
        gp_error_clear(&err);
        CHECK(gp_model_flow(&m, &o, t0, t1, &s, NULL, &err) == GP_OK);
        /* k ulp of time change the state by about k ulp times |x'|: far below 1e-12 */
        CHECK_CLOSE(s.x, ref.x, 1e-12);
        CHECK_CLOSE(s.v, ref.v, 1e-12);
        gp_state b = {.x = 1.1, .v = 0.0};
        CHECK(gp_model_flow(&m, &o, ts - T / 12, t0, &b, NULL, &err) == GP_OK);
    }
}

int main(void) {
    test_near_switch();
    test_utilities();
    test_faults();
    test_smooth();
    test_piecewise();
    test_rattle();
    return gp_test_finish("test_flow");
}
