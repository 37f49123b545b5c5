/* Tests of the closed-form flows (model/linear_piece.c and the piecewise model's default
 * flow): the closed-form motion and the step propagator of the Monte Carlo kernels against an
 * independent matrix exponential of the system augmented by its forcing (Taylor series with
 * scaling and squaring, written here), for all four kinds of pieces and both signs of time;
 * exits located to 1e-14; the piecewise flow against the event-located Dormand–Prince flow at
 * rtol 1e-12 on many random starts, forward and backward, across crossings and stiffness
 * switches, with equal records; grazing excursions of depth 1e-6 to 1e-12 found, and maxima
 * that stay below the wall not counted. */
#include "gearpi/model.h"
#include "model/linear_piece.h"
#include "reference_cases.h"
#include "testutil.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ---- independent reference: exponential of the augmented 5 x 5 system -------------------
 * z = (x, v, u1, u2, u3): x' = v, v' = -k x - c v + u1 + u2, u1' = 0, u2' = -W u3,
 * u3' = W u2, so u1 = c0 and u2 = cc cos(W s) + cs sin(W s) for u2(0) = cc, u3(0) = -cs. */
/* In long double (64-bit significand on x86-64): the squarings' rounding stays near 1e-17. */
static void mat5_mul(long double a[5][5], long double b[5][5], long double out[5][5]) {
    long double r[5][5];
    for (int i = 0; i < 5; i++)
        for (int j = 0; j < 5; j++) {
            long double acc = 0.0L;
            for (int l = 0; l < 5; l++)
                acc += a[i][l] * b[l][j];
            r[i][j] = acc;
        }
    memcpy(out, r, sizeof r);
}

static void aug_exp(double k, double c, double W, double s, double E[5][5]) {
    long double A[5][5] = {{0}};
    A[0][1] = 1.0L;
    A[1][0] = -k;
    A[1][1] = -c;
    A[1][2] = 1.0L;
    A[1][3] = 1.0L;
    A[3][4] = -W;
    A[4][3] = W;
    long double norm = 0.0L;
    for (int i = 0; i < 5; i++) {
        long double r = 0.0L;
        for (int j = 0; j < 5; j++)
            r += fabsl(A[i][j] * s);
        norm = fmaxl(norm, r);
    }
    int sq = 0;
    while (norm > 0.125L) {
        norm *= 0.5L;
        sq++;
    }
    const long double scale = ldexpl(s, -sq);
    /* Taylor series of exp(A scale) to degree 24 (|A scale| <= 1/8: remainder < 1e-40) */
    long double term[5][5] = {{0}}, sum[5][5] = {{0}}, As[5][5];
    for (int i = 0; i < 5; i++)
        term[i][i] = sum[i][i] = 1.0L;
    for (int i = 0; i < 5; i++)
        for (int j = 0; j < 5; j++)
            As[i][j] = A[i][j] * scale;
    for (int n = 1; n <= 24; n++) {
        mat5_mul(term, As, term);
        for (int i = 0; i < 5; i++)
            for (int j = 0; j < 5; j++) {
                term[i][j] /= n;
                sum[i][j] += term[i][j];
            }
    }
    for (int q = 0; q < sq; q++)
        mat5_mul(sum, sum, sum);
    for (int i = 0; i < 5; i++)
        for (int j = 0; j < 5; j++)
            E[i][j] = (double)sum[i][j];
}

/* Reference state at s of the motion from (x0, v0) under c0 + cc cos(W s) + cs sin(W s). */
static void ref_motion(double k, double c, double W, double c0, double cc, double cs, double x0,
                       double v0, double s, double *x, double *v) {
    double E[5][5];
    aug_exp(k, c, W, s, E);
    const double z[5] = {x0, v0, c0, cc, -cs};
    double r[2] = {0.0, 0.0};
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 5; j++)
            r[i] += E[i][j] * z[j];
    *x = r[0];
    *v = r[1];
}

/* ---- random numbers (splitmix64), reproducible ------------------------------------------ */
static uint64_t rng_state = 0x9e3779b97f4a7c15ull;
static double uniform(double lo, double hi) {
    uint64_t z = (rng_state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return lo + (hi - lo) * (double)(z >> 11) / 9007199254740992.0;
}

/* ---- closed-form motion and propagator ---------------------------------------------------- */

static void test_motion(void) {
    const double c = 0.1, W = 0.85;
    /* k: oscillatory (contact kappa2, kappa1), separated (k = 0), double root (a^2), two real
     * roots, and a stiff overdamped piece */
    const double ks[] = {0.8, 1.2, 0.0, 0.00390625, 0.0016, 0.01};
    const double cs_[] = {0.1, 0.1, 0.1, 0.125, 0.1, 1.0};
    int kinds[3] = {0, 0, 0};
    double worst = 0.0;
    for (size_t i = 0; i < sizeof ks / sizeof ks[0]; i++) {
        gp_lin_piece L;
        CHECK(gp_lin_piece_init(&L, ks[i], cs_[i], W) == 0);
        kinds[L.kind + 1]++;
        for (int r = 0; r < 40; r++) {
            const double c0 = uniform(-1.5, 1.5), cc = uniform(-0.5, 0.5), csn = uniform(-0.5, 0.5);
            const double x0 = uniform(-2.0, 2.0), v0 = uniform(-2.0, 2.0);
            const double s = uniform(-8.0, 8.0);
            gp_lin_motion M;
            gp_lin_motion_init(&M, &L, c0, cc, csn, x0, v0);
            double x, v, acc, xr, vr;
            gp_lin_motion_eval(&M, s, &x, &v, &acc);
            ref_motion(ks[i], cs_[i], W, c0, cc, csn, x0, v0, s, &xr, &vr);
            /* Size of the terms: the particular solution (c0 / k up to 1/0.0016 here, or
             * c0 s / c) and the free motion, grown by e^{a |s|}; rounding of each ~1e-16. */
            const double scale = (fabs(c0) / fmax(ks[i], cs_[i] / (1.0 + fabs(s))) + 4.0) *
                                     exp(0.5 * cs_[i] * fabs(s) + 1.0) +
                                 fabs(xr) + fabs(vr);
            CHECK_CLOSE(x, xr, 4e-15 * scale);
            CHECK_CLOSE(v, vr, 4e-15 * scale);
            worst = fmax(worst, fmax(fabs(x - xr), fabs(v - vr)) / scale);
            /* the acceleration is the equation's right-hand side at (x, v) */
            CHECK_CLOSE(acc, c0 + cc * cos(W * s) + csn * sin(W * s) - cs_[i] * v - ks[i] * x,
                        1e-14 * scale);
            /* at s = 0 the start itself */
            gp_lin_motion_eval(&M, 0.0, &x, &v, NULL);
            CHECK_CLOSE(x, x0, 1e-15 * scale);
            CHECK_CLOSE(v, v0, 1e-15 * scale);
        }
    }
    CHECK(kinds[0] >= 2 && kinds[1] == 1 && kinds[2] == 2); /* every kind was tested */
    printf("closed-form motion vs augmented exponential: worst error / scale %.3g\n", worst);

    /* The Monte Carlo step propagator at T/1000, T/12 and T: absolute error below 1e-15
     * times the particular solution's size (1/k, or h/c for k = 0) of the responses. */
    const double T = 2.0 * M_PI / W;
    const double hs[] = {T / 1000.0, T / 12.0, T};
    double worst_p = 0.0;
    for (size_t i = 0; i < 3; i++)
        for (size_t j = 0; j < 3; j++) {
            const double k = ks[i], h = hs[j];
            gp_lin_piece L;
            CHECK(gp_lin_piece_init(&L, k, c, W) == 0);
            double P[2][2], g0[2], gc[2], gs[2], E[5][5];
            gp_lin_piece_propagator(&L, h, P, g0, gc, gs);
            aug_exp(k, c, W, h, E);
            const double size = fmax((k > 0.0) ? 1.0 / k : 1.0 + h / c,
                                     1.0 / hypot(k - W * W, c * W));
            for (int r = 0; r < 2; r++) {
                /* a few ulp of the entries (and of the terms e^{-a h} C, e^{-a h} S) */
                CHECK_CLOSE(P[r][0], E[r][0], 2e-15 * fmax(1.0, fabs(E[r][0])));
                CHECK_CLOSE(P[r][1], E[r][1], 2e-15 * fmax(1.0, fabs(E[r][1])));
                CHECK_CLOSE(g0[r], E[r][2], 1e-15 * size);
                CHECK_CLOSE(gc[r], E[r][3], 1e-15 * size);
                CHECK_CLOSE(gs[r], -E[r][4], 1e-15 * size);
                worst_p = fmax(worst_p, fabs(g0[r] - E[r][2]) / size);
                worst_p = fmax(worst_p, fabs(gc[r] - E[r][3]) / size);
                worst_p = fmax(worst_p, fabs(gs[r] + E[r][4]) / size);
            }
        }
    printf("step propagator vs augmented exponential: worst response error / size %.3g\n",
           worst_p);

    /* Pieces the closed form refuses: no damping, a stiffness too small for c0 / k. */
    gp_lin_piece L;
    CHECK(gp_lin_piece_init(&L, 1.0, 0.0, W) != 0);
    CHECK(gp_lin_piece_init(&L, 1e-9, 0.1, W) != 0);
    CHECK(gp_lin_piece_init(&L, NAN, 0.1, W) != 0);
}

/* Exits: the state at the located crossing is outside the wall by at most |v| 1e-14 plus
 * rounding, and no earlier sample of the motion (scanned here by 1e-3) is outside. */
static void test_exit(void) {
    gp_lin_piece L;
    CHECK(gp_lin_piece_init(&L, 0.0, 0.1, 0.85) == 0);
    int found = 0;
    double worst = 0.0;
    for (int r = 0; r < 200; r++) {
        gp_lin_motion M;
        const double x0 = uniform(-0.99, 0.99), v0 = uniform(-1.0, 1.0);
        gp_lin_motion_init(&M, &L, uniform(-0.5, 0.5), uniform(-0.5, 0.5), uniform(-0.5, 0.5),
                           x0, v0);
        const int dir = (r % 2) ? 1 : -1;
        const gp_lin_wall walls[2] = {{.level = 1.0, .side = -1}, {.level = -1.0, .side = +1}};
        double s_exit, y[2];
        long evals = 0;
        const int hit = gp_lin_motion_exit(&M, dir, 6.0, 2, walls, &s_exit, y, &evals);
        /* independent scan */
        double s_scan = INFINITY;
        int hit_scan = -1;
        for (double sg = 1e-3; sg <= 6.0 + 1e-12; sg += 1e-3) {
            double x, v;
            gp_lin_motion_eval(&M, dir * sg, &x, &v, NULL);
            if (fabs(x) >= 1.0) {
                s_scan = sg;
                hit_scan = (x > 0.0) ? 0 : 1;
                break;
            }
        }
        CHECK(hit == hit_scan);
        if (hit < 0 || hit_scan < 0)
            continue;
        found++;
        CHECK(dir * s_exit > 0.0 && dir * s_exit <= s_scan);
        CHECK(dir * s_exit > s_scan - 1e-3 - 1e-12);
        const double level = walls[hit].level;
        CHECK(walls[hit].side * (y[0] - level) < 0.0); /* strictly outside */
        /* the bracket (1e-14 in time) and the rounding band of x (8 ulp of its terms, grown
         * by at most e^{a span} = e^{0.3}) */
        const double terms = 1.0 + fabs(M.p1) * 6.0 + fabs(M.A) + fabs(M.B) +
                             (fabs(M.dx) + 6.0 * fabs(M.dv)) * exp(0.3);
        CHECK(fabs(y[0] - level) <= 1e-14 * fabs(y[1]) + 16.0 * 2.3e-16 * terms);
        worst = fmax(worst, fabs(y[0] - level));
        double x, v;
        gp_lin_motion_eval(&M, s_exit, &x, &v, NULL);
        CHECK(x == y[0] && v == y[1]);
    }
    CHECK(found > 50);
    printf("exits: %d located, worst |x - wall| %.3g\n", found, worst);
}

/* ---- the piecewise flow: closed form against Dormand–Prince -------------------------------- */

/* The flow options compared: the default (closed form) and Dormand–Prince at rtol 1e-12,
 * atol 1e-14 (the reference). */
static void closed_and_dopri(gp_flow_opts *closed, gp_flow_opts *dopri) {
    gp_flow_opts_default(closed);
    *dopri = *closed;
    dopri->method = GP_FLOW_DOPRI5;
    dopri->rtol = 1e-12;
    dopri->atol = 1e-14;
}

static void test_against_dopri(void) {
    const gp_model models[3] = {
        gp_test_piecewise_model(0.1, 0.4, 0.1, 0.85, 1.2, 0.8, 0.5), /* C3a */
        gp_test_piecewise_model(0.1, 0.1, 0.5, 0.8, 1.2, 0.8, 0.5),  /* double-sided impacts */
        gp_test_piecewise_model(0.3, 0.2, 0.6, 1.7, 2.0, 0.0, 0.3),  /* zero stiffness phase, duty 0.3 */
    };
    gp_flow_opts closed, dopri;
    closed_and_dopri(&closed, &dopri);
    int n = 0, with_crossings = 0, equal_records = 0, mismatches = 0;
    long crossings = 0, switches = 0, steps_closed = 0, steps_dopri = 0;
    double worst = 0.0, worst_contact = 0.0;
    for (int mi = 0; mi < 3; mi++) {
        const gp_model *m = &models[mi];
        const double T = gp_model_period(m);
        for (int r = 0; r < 400; r++) {
            const double t0 = uniform(-3.0 * T, 3.0 * T);
            const double len = (r % 4 == 0) ? T / 12.0 : uniform(0.01, 3.0) * T;
            const double t1 = (r % 2) ? t0 + len : t0 - len;
            const gp_state s0 = {.x = uniform(-1.8, 3.2), .v = uniform(-1.8, 1.8)};
            gp_state a = s0, b = s0;
            gp_flow_record ra, rb;
            gp_error err;
            const gp_status sa = gp_model_flow(m, &closed, t0, t1, &a, &ra, &err);
            const gp_status sb = gp_model_flow(m, &dopri, t0, t1, &b, &rb, &err);
            CHECK(sa == GP_OK && sb == GP_OK);
            if (sa != GP_OK || sb != GP_OK)
                continue;
            n++;
            /* DOPRI's global error at rtol 1e-12 over up to 3T (backwards: grown by up to
             * e^{alpha 3T / 2}) stays below 1e-10; the crossings are located to 1e-13. */
            const double tol = 1e-9 * fmax(1.0, fmax(fabs(b.x), fabs(b.v)));
            CHECK_CLOSE(a.x, b.x, tol);
            CHECK_CLOSE(a.v, b.v, tol);
            CHECK_CLOSE(ra.time_in_contact, rb.time_in_contact, 1e-9);
            const int same = ra.contact_crossings == rb.contact_crossings &&
                             ra.switches == rb.switches;
            CHECK(same);
            if (!same) {
                mismatches++;
                fprintf(stderr, "model %d: t %.17g -> %.17g from (%.17g, %.17g): crossings %d vs %d\n",
                        mi, t0, t1, s0.x, s0.v, ra.contact_crossings, rb.contact_crossings);
            }
            equal_records += same;
            with_crossings += ra.contact_crossings > 0;
            crossings += ra.contact_crossings;
            switches += ra.switches;
            steps_closed += ra.steps;
            steps_dopri += rb.steps;
            worst = fmax(worst, fmax(fabs(a.x - b.x), fabs(a.v - b.v)));
            worst_contact = fmax(worst_contact, fabs(ra.time_in_contact - rb.time_in_contact));
        }
    }
    CHECK(with_crossings > n / 2);
    printf("closed form vs DOPRI5 (rtol 1e-12): %d flows (%d with crossings; %ld crossings, %ld "
           "switches), records equal in %d, worst |d state| %.3g, |d contact time| %.3g; "
           "sampling steps %.1f per flow against %.1f DOPRI5 steps\n",
           n, with_crossings, crossings, switches, equal_records, worst, worst_contact,
           (double)steps_closed / n, (double)steps_dopri / n);
    (void)mismatches;
}

/* ---- grazing ---------------------------------------------------------------------------- */

/* The free flight of the double-sided model has maxima below x = 1 (f0 < f1). A maximum of
 * the flight at t* with height 1 + d: started 0.4 before it (the state there from the
 * reference exponential of the separated law, exact until the first crossing, which lies
 * sqrt(2 d / |a|) before t*), the flow must see 2 crossings for d > 0 and none for d < 0;
 * the contact law acts only during the excursion, for a time ~ sqrt(d), so the final state
 * differs from the separated law by O(kappa d^2). */
static void test_grazing(void) {
    const gp_model m = gp_test_piecewise_model(0.1, 0.1, 0.5, 0.8, 1.2, 0.8, 0.5);
    const double T = gp_model_period(&m);
    gp_flow_opts o;
    gp_flow_opts_default(&o);
    gp_flow_opts pi_like = o; /* the tolerances the PI engines use, with the integrator */
    pi_like.method = GP_FLOW_DOPRI5;
    pi_like.rtol = 1e-8;
    pi_like.atol = 1e-10;
    /* an instant where the force at rest is negative: f0 + f1 cos(W t*) < 0 */
    const double ts = 0.6 * T; /* the flights below meet no switch (0.5 T, T) */
    CHECK(m.f0 + m.f1 * cos(m.omega * ts) < 0.0);
    const double depths[] = {1e-4, 1e-6, 1e-9, 1e-12, -1e-12, -1e-9, -1e-6};
    int seen_closed = 0, seen_dopri = 0, excursions = 0;
    for (size_t i = 0; i < sizeof depths / sizeof depths[0]; i++) {
        const double d = depths[i];
        /* apex (1 + d, 0) at ts; the state 0.4 before it under the separated law */
        const double cc = m.f1 * cos(m.omega * ts), csn = -m.f1 * sin(m.omega * ts);
        double x0, v0;
        ref_motion(0.0, m.alpha, m.omega, m.f0, cc, csn, 1.0 + d, 0.0, -0.4, &x0, &v0);
        CHECK(x0 < 1.0 && v0 > 0.0);
        for (int dirn = 0; dirn < 2; dirn++) {
            /* forward from ts - 0.4 to ts + 0.4, and backward from ts + 0.4 to ts - 0.4 */
            double xa, va;
            ref_motion(0.0, m.alpha, m.omega, m.f0, cc, csn, 1.0 + d, 0.0, 0.4, &xa, &va);
            const double tstart = dirn ? ts + 0.4 : ts - 0.4, tend = dirn ? ts - 0.4 : ts + 0.4;
            const gp_state s0 = dirn ? (gp_state){.x = xa, .v = va} : (gp_state){.x = x0, .v = v0};
            const double xe = dirn ? x0 : xa, ve = dirn ? v0 : va;
            gp_state s = s0, q = s0;
            gp_flow_record rec, rq;
            gp_error err;
            CHECK(gp_model_flow(&m, &o, tstart, tend, &s, &rec, &err) == GP_OK);
            CHECK(gp_model_flow(&m, &pi_like, tstart, tend, &q, &rq, &err) == GP_OK);
            const int expect = (d > 0.0) ? 2 : 0;
            CHECK(rec.contact_crossings == expect);
            CHECK(rec.switches == 0);
            /* excursion of depth d for ~2 sqrt(2 d / |a|): contact force kappa d at most */
            const double dev = 1.2 * fmax(d, 0.0) * 1.0 + 1e-13;
            CHECK_CLOSE(s.x, xe, dev);
            CHECK_CLOSE(s.v, ve, dev);
            if (d > 0.0) {
                excursions++;
                seen_closed += rec.contact_crossings == 2;
                seen_dopri += rq.contact_crossings == 2;
                const double a_top = m.f0 + m.f1 * cos(m.omega * ts);
                CHECK_CLOSE(rec.time_in_contact, 2.0 * sqrt(2.0 * d / -a_top),
                            0.05 * 2.0 * sqrt(2.0 * d / -a_top) + 1e-12);
            } else {
                CHECK(rq.contact_crossings == 0); /* no phantom crossing either way */
            }
            printf("grazing depth %+.0e (%s): closed form %d crossings (contact %.3g), "
                   "DOPRI5 at rtol 1e-8 %d\n",
                   d, dirn ? "backward" : "forward", rec.contact_crossings, rec.time_in_contact,
                   rq.contact_crossings);
        }
    }
    /* no worse than the integrator: it finds every excursion the integrator finds */
    CHECK(seen_closed == excursions && seen_closed >= seen_dopri);
    printf("grazing excursions found: closed form %d of %d, DOPRI5 at rtol 1e-8 %d\n",
           seen_closed, excursions, seen_dopri);
}

/* The rattling model's free flights in closed form against the integrator at rtol 1e-12:
 * C4 (s = 0.9) and a chattering variant (s = 0.5, a force pressing into the upper wall),
 * random starts in the gap, forward and backward over up to 2 periods. Impacts turn an error
 * of the impact time into one of the velocity (times the acceleration) and backwards the
 * inverted law divides by s: the states agree to 1e-7 and the records exactly. */
static void test_rattle_vs_dopri(void) {
    gp_model models[2];
    memset(models, 0, sizeof models);
    models[0] = (gp_model){.type = GP_MODEL_RATTLE, .omega = 1.0, .alpha = 0.05, .f0 = 0.1,
                           .f1 = 0.3, .restitution = 0.9};
    models[1] = (gp_model){.type = GP_MODEL_RATTLE, .omega = 1.0, .alpha = 0.1, .f0 = 0.4,
                           .f1 = 0.2, .restitution = 0.5};
    gp_flow_opts closed, dopri;
    closed_and_dopri(&closed, &dopri);
    closed.atol = 1e-14; /* the same sticking thresholds */
    int n = 0, refused = 0, same_status = 0, impacts = 0, sticks = 0, chatter_diff = 0;
    double worst = 0.0;
    for (int mi = 0; mi < 2; mi++)
        for (int r = 0; r < 300; r++) {
            const gp_model *m = &models[mi];
            const double T = gp_model_period(m);
            const double t0 = uniform(0.0, T), len = uniform(0.05, 2.0) * T;
            const int back = (r % 3 == 0);
            const double t1 = back ? t0 - len : t0 + len;
            const gp_state s0 = {.x = uniform(-0.99, 0.99), .v = uniform(-1.0, 1.0)};
            gp_state a = s0, b = s0;
            gp_flow_record ra, rb;
            gp_error err;
            const gp_status sa = gp_model_flow(m, &closed, t0, t1, &a, &ra, &err);
            const gp_status sb = gp_model_flow(m, &dopri, t0, t1, &b, &rb, &err);
            same_status += (sa == sb);
            CHECK(sa == sb);
            if (sa != GP_OK || sb != GP_OK) {
                refused += (sa == GP_ERR_UNSUPPORTED);
                continue;
            }
            n++;
            /* A chatter sequence ends in sticking once a flight would leave the wall by less
             * than atol (1e-14); the integrator resolves x only to rtol |x| = 1e-12, so the
             * flights of depth between the two (speeds within a factor 10, at most
             * ceil(log 10 / log(1/s)) impacts) are not resolved by it: there the counts may
             * differ. Everywhere else they must agree. */
            const int tail = (int)ceil(log(10.0) / log(1.0 / m->restitution));
            if (a.stuck != GP_FREE && b.stuck != GP_FREE && ra.stick_events == rb.stick_events) {
                CHECK(abs(ra.impacts - rb.impacts) <= tail);
                chatter_diff += ra.impacts != rb.impacts;
            } else {
                CHECK(ra.impacts == rb.impacts);
            }
            CHECK(ra.stick_events == rb.stick_events);
            CHECK(a.stuck == b.stuck);
            const double tol = 1e-7 * (1.0 + fabs(b.v));
            CHECK_CLOSE(a.x, b.x, tol);
            CHECK_CLOSE(a.v, b.v, tol);
            if (fabs(a.v - b.v) > tol)
                fprintf(stderr, "rattle %d: t %.17g -> %.17g from (%.17g, %.17g): impacts %d vs %d\n",
                        mi, t0, t1, s0.x, s0.v, ra.impacts, rb.impacts);
            worst = fmax(worst, fmax(fabs(a.x - b.x), fabs(a.v - b.v)));
            impacts += ra.impacts;
            sticks += ra.stick_events;
        }
    CHECK(n > 400 && impacts > n && sticks > 10);

    /* A slow impact then a flight of 6e-3 inside one sampling interval of 0.75, in a call
     * that continues for a long time (the flow once sampled past the flight's return). */
    {
        const gp_model m = {.type = GP_MODEL_RATTLE, .omega = 1.0, .alpha = 0.05, .f0 = 0.25,
                            .f1 = 0.3, .restitution = 0.5};
        gp_flow_opts o, d;
        gp_flow_opts_default(&o);
        d = o;
        d.method = GP_FLOW_DOPRI5;
        const double t0 = 9.4247779607693793, t1 = 10.995574287564276;
        gp_state a = {.x = 0.99499186316925003, .v = 0.0004783960071252866}, b = a;
        gp_flow_record ra, rb;
        gp_error err;
        CHECK(gp_model_flow(&m, &o, t0, t1, &a, &ra, &err) == GP_OK);
        CHECK(gp_model_flow(&m, &d, t0, t1, &b, &rb, &err) == GP_OK);
        CHECK(ra.stick_events == 1 && rb.stick_events == 1);
        CHECK(abs(ra.impacts - rb.impacts) <= 4 && ra.impacts > 10);
        CHECK_CLOSE(a.x, b.x, 1e-7);
        CHECK_CLOSE(a.v, b.v, 1e-7);
    }
    printf("rattle closed-form flights vs DOPRI5 (rtol 1e-12): %d flows (%d refused backwards by "
           "both), %d impacts, %d stick events, worst |d state| %.3g; impact counts differ in "
           "%d chatter tails\n",
           n, refused, impacts, sticks, worst, chatter_diff);
}

/* A start on the wall at rest, on both sides of the switch, and a budget error. */
static void test_edges(void) {
    const gp_model m = gp_test_piecewise_model(0.1, 0.4, 0.1, 0.85, 1.2, 0.8, 0.5);
    gp_flow_opts o, d;
    gp_flow_opts_default(&o);
    d = o;
    d.method = GP_FLOW_DOPRI5;
    d.rtol = 1e-12;
    d.atol = 1e-14;
    const double T = gp_model_period(&m);
    const double starts[][2] = {{1.0, 0.0}, {-1.0, 0.0}, {1.0, 0.3}, {1.0, -0.3}, {-1.0, 0.2}};
    for (size_t i = 0; i < sizeof starts / sizeof starts[0]; i++)
        for (int dir = -1; dir <= 1; dir += 2) {
            gp_state a = {.x = starts[i][0], .v = starts[i][1]}, b = a;
            gp_flow_record ra, rb;
            gp_error err;
            CHECK(gp_model_flow(&m, &o, 0.5 * T, 0.5 * T + dir * T, &a, &ra, &err) == GP_OK);
            CHECK(gp_model_flow(&m, &d, 0.5 * T, 0.5 * T + dir * T, &b, &rb, &err) == GP_OK);
            CHECK_CLOSE(a.x, b.x, 1e-9);
            CHECK_CLOSE(a.v, b.v, 1e-9);
            CHECK(ra.contact_crossings == rb.contact_crossings);
            CHECK(ra.switches == rb.switches && ra.switches == 2);
        }
    gp_flow_opts few = o;
    few.max_steps = 5;
    gp_state s = {.x = 1.1, .v = 0.0};
    gp_error err;
    gp_error_clear(&err);
    CHECK(gp_model_flow(&m, &few, 0.0, 20.0 * T, &s, NULL, &err) == GP_ERR_STEP);
    CHECK(s.x == 1.1 && s.v == 0.0);
    /* a non-finite parameter falls back to the integrator and is reported as before */
    gp_model bad = m;
    bad.f1 = NAN;
    gp_error_clear(&err);
    CHECK(gp_model_flow(&bad, &o, 0.0, 1.0, &s, NULL, &err) == GP_ERR_NUMERIC);
}

int main(void) {
    test_motion();
    test_exit();
    test_against_dopri();
    test_grazing();
    test_rattle_vs_dopri();
    test_edges();
    return gp_test_finish("test_flow_closed");
}
