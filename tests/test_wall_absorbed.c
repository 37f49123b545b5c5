/* The absorbed probability of a step with the first impact on a rattle wall
 * (reliability.absorb = x<-1 on the rattle model): the scheme reports what it absorbed inside
 * the step (gp_pi_step_absorbed, method.h), apart from what leaves the box through its
 * velocity edges, what the spline drops or gains where the flow sticks, and truncation.
 *
 * Case C4 (MODELS.md §2.3: alpha 0.05, f0 0.1, f1 0.3, D 0.005, initial (0, 0.5), variances 0.01),
 * first impact on x = -1 (the first impacts from 0.7T on, after the rebound from x = +1).
 * (a) Degenerate scheme, normalised form, on a narrow velocity box |v| <= 1 (30 x 30 cells,
 *     T/40, to 1.25T), where 4% of the probability leaves through the velocity edges before
 *     any impact on x = -1: per step, start mass = survivors + absorbed + edge loss, to
 *     rounding (1e-13), with the edge loss measured independently as the mass that the same
 *     step takes beyond |v| = 1 on a box twice as tall (the same cells inside, the density
 *     continued by zeros: the normalised form's shares in v run over the same continued
 *     pattern, so the two steps agree point by point inside); the taller box's step reports
 *     the same absorbed probability. The form gives its stuck states to the wall points and
 *     its columns total 1, so nothing is dropped or truncated. Measured: 3.4e-15 per step;
 *     survival 0.24651 + absorbed 0.71049 + edges 0.04300; the old rule (the step's whole
 *     loss) gave 0.75349.
 * (b) Degenerate scheme, literal form (pi.normalize = 0), 30 x 30, T/40, to 1.1T: per step,
 *     the mass after the same step without absorption less the mass after the absorbing step
 *     is the absorbed probability, to rounding (the left-out entries are exactly the
 *     absorbed ones). Measured 6.7e-16; absorbed 0.5047.
 * (c) Spline scheme on the same narrow box (40 x 40 cells, T/100): to 0.3T, before the density
 *     comes near x = -1, the absorbing step loses what the free step loses from the same
 *     density (to rounding) and reports nothing absorbed (1e-12), while 4.7% leaves through
 *     the edges; to 1.25T survival, absorbed and other losses are printed (their sum is the
 *     start by construction: other = each step's loss less its absorbed part). Measured:
 *     3.6e-15 and 0 to 0.3T (the first step reporting more than 1e-12: 38); survival 0.23692 +
 *     absorbed 0.71752 + other 0.04556; the old rule gave 0.76308.
 * (d) Spline scheme with restitution s = 0.5 on C4's box, where the slow impacts on x = +1
 *     chatter and stick and the spline gains 3-5% of mass by 1.25T without any absorption.
 *     The absorbed probability F(t) (the first-passage density integrated) on 50 x 75 at
 *     T/100 against Monte Carlo (gp_mc_run, 4e4 samples, T/400, the impact on x = -1 located
 *     by the event path) every T/20 to 1.25T: |F_MC - F_PI| <= 4 binomial se (at least 3/N)
 *     + |F(50 x 75) - F(40 x 60)|; and the old rule's F = 1 - S outside that tolerance
 *     somewhere. No step allowance: at T/200 the 40 x 60 grid is too coarse for the step
 *     (docs/RELIABILITY.md: the step and the grid are refined together). Measured: largest
 *     |MC - PI| / tolerance 0.22 (at 1.25T MC 0.02028 +- 0.00070, PI 0.01941 / 0.02054), the
 *     old rule's 121 (-0.0071 at 0.65T, where nothing has reached x = -1).
 * (b) also: the literal form's truncation loss (summed over the steps) is the same with the
 *     wall absorbing as without, to 1e-12 (the absorbed fraction is not a truncation loss;
 *     counting it as one doubled the loss per step on 20 x 30 cells).
 * Numbers measured are printed and quoted in docs/RELIABILITY.md. */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/mc.h"
#include "gearpi/pi.h"
#include "reference_cases.h"
#include "testutil.h"

#define TWO_PI 6.28318530717958647692

static double mass_of(const gp_pi *pi, double v_limit, int beyond) {
    int n = gp_pi_n_points(pi);
    const double *p = gp_pi_density(pi), *w = gp_pi_points_w(pi), *v = gp_pi_points_v(pi);
    double m = 0.0;
    for (int i = 0; i < n; i++)
        if (!beyond || fabs(v[i]) > v_limit + 1e-9)
            m += w[i] * p[i];
    return m;
}

/* The density of `from` on the points of `to` (a box with the same cells and more of them
 * in v): equal where the points coincide, 0 elsewhere. */
static void continue_by_zeros(const gp_pi *from, const gp_pi *to, double *pad) {
    int n = gp_pi_n_points(from), ne = gp_pi_n_points(to);
    const double *x = gp_pi_points_x(from), *v = gp_pi_points_v(from), *p = gp_pi_density(from);
    const double *xe = gp_pi_points_x(to), *ve = gp_pi_points_v(to);
    for (int j = 0; j < ne; j++) {
        pad[j] = 0.0;
        for (int i = 0; i < n; i++)
            if (fabs(x[i] - xe[j]) < 1e-9 && fabs(v[i] - ve[j]) < 1e-9) {
                pad[j] = p[i];
                break;
            }
    }
}

static gp_pi *engine(const gp_pi_problem *pb, const char *scheme, int normalize, double dt,
                     const gp_absorb *a) {
    gp_pi_opts o;
    gp_pi_opts_default(&o);
    snprintf(o.scheme, sizeof o.scheme, "%s", scheme);
    o.normalize = normalize;
    o.dt = dt;
    o.absorb = *a;
    gp_pi *pi = NULL;
    gp_error err;
    if (gp_pi_create(&pi, pb, &o, 0.0, &err) != GP_OK) {
        fprintf(stderr, "pi: %s\n", err.message);
        CHECK(0);
        return NULL;
    }
    return pi;
}

static const gp_absorb wall_lo = {1, 1, -1.0}, none = {0, 0, 0.0};

/* (a) */
static void test_degenerate_edges(void) {
    gp_pi_problem pb = gp_test_c4_problem(30, 30), tall;
    pb.v_lo = -1.0, pb.v_hi = 1.0;
    tall = pb;
    tall.v_lo = -2.0, tall.v_hi = 2.0, tall.cells_v = 2 * pb.cells_v;
    const double dt = TWO_PI / 40;
    gp_pi *pi = engine(&pb, "degenerate", -1, dt, &wall_lo);
    gp_pi *pt = engine(&tall, "degenerate", -1, dt, &wall_lo);
    double *pad = pt ? malloc((size_t)gp_pi_n_points(pt) * sizeof *pad) : NULL;
    if (!pi || !pt || !pad) {
        CHECK(0);
        goto done;
    }
    double worst = 0.0, worst_abs = 0.0, edges = 0.0, absorbed = 0.0, start = mass_of(pi, 0, 0);
    gp_error err;
    for (int k = 1; k <= 50; k++) {
        continue_by_zeros(pi, pt, pad);
        CHECK(gp_pi_set_density(pt, pad, &err) == GP_OK);
        double before = mass_of(pi, 0, 0);
        CHECK_CLOSE(mass_of(pt, 0, 0), before, 1e-14);
        if (gp_pi_step(pi, &err) != GP_OK || gp_pi_step(pt, &err) != GP_OK) {
            fprintf(stderr, "step: %s\n", err.message);
            CHECK(0);
            break;
        }
        double after = mass_of(pi, 0, 0), a = gp_pi_step_absorbed(pi);
        double edge = mass_of(pt, 1.0, 1);
        worst = fmax(worst, fabs(before - after - a - edge));
        worst_abs = fmax(worst_abs, fabs(gp_pi_step_absorbed(pt) - a));
        edges += edge;
        absorbed += a;
        double gone;
        CHECK(gp_pi_absorb(pi, &wall_lo, &gone, &err) == GP_OK);
        CHECK_CLOSE(gone, a, 1e-15 + 1e-12 * a); /* no point beyond the wall */
    }
    double survival = mass_of(pi, 0, 0);
    printf("(a) degenerate, |v| <= 1, 30 x 30, T/40, to 1.25T: survival %.6f + absorbed %.6f + "
           "edge loss %.6f = %.15f (start %.15f); per step |start - survivors - absorbed - "
           "edge| <= %.2g, |absorbed - tall box's| <= %.2g; the old rule's absorbed %.6f\n",
           survival, absorbed, edges, survival + absorbed + edges, start, worst, worst_abs,
           start - survival);
    CHECK(worst < 1e-13);
    CHECK(worst_abs < 1e-13);
    CHECK(edges > 0.03);   /* a real test: the edges take a good part */
    CHECK(absorbed > 0.5); /* and so does the wall */
done:
    free(pad);
    gp_pi_free(pi);
    gp_pi_free(pt);
}

/* (b) */
static void test_degenerate_literal(void) {
    gp_pi_problem pb = gp_test_c4_problem(30, 30);
    const double dt = TWO_PI / 40;
    gp_pi *pi = engine(&pb, "degenerate", 0, dt, &wall_lo);
    gp_pi *pf = engine(&pb, "degenerate", 0, dt, &none);
    if (!pi || !pf) {
        CHECK(0);
        gp_pi_free(pi);
        gp_pi_free(pf);
        return;
    }
    double worst = 0.0, absorbed = 0.0, largest = 0.0;
    gp_error err;
    for (int k = 1; k <= 44; k++) {
        CHECK(gp_pi_restore(pf, k - 1, gp_pi_density(pi), NULL, &err) == GP_OK);
        if (gp_pi_step(pi, &err) != GP_OK || gp_pi_step(pf, &err) != GP_OK) {
            fprintf(stderr, "step: %s\n", err.message);
            CHECK(0);
            break;
        }
        double a = gp_pi_step_absorbed(pi);
        worst = fmax(worst, fabs(mass_of(pf, 0, 0) - mass_of(pi, 0, 0) - a));
        CHECK(gp_pi_step_absorbed(pf) == 0.0);
        absorbed += a;
        largest = fmax(largest, a);
        double gone;
        CHECK(gp_pi_absorb(pi, &wall_lo, &gone, &err) == GP_OK);
    }
    /* the truncation loss of a source point is what its column loses besides the absorbed
     * fraction: the same with the wall absorbing as without */
    gp_pi_stats sa, sf;
    gp_pi_get_stats(pi, &sa);
    gp_pi_get_stats(pf, &sf);
    printf("(b) degenerate literal form, 30 x 30, T/40, to 1.1T: absorbed %.6f (largest step "
           "%.4f); per step |free mass - absorbing mass - absorbed| <= %.2g; truncation loss "
           "summed over the steps (both engines step the same densities) %.15g (free %.15g)\n",
           absorbed, largest, worst, sa.step_loss_net, sf.step_loss_net);
    CHECK(worst < 1e-13);
    CHECK(absorbed > 0.3);
    CHECK(fabs(sf.step_loss_net) > 1e-3);
    CHECK_CLOSE(sa.step_loss_net, sf.step_loss_net, 1e-12);
    gp_pi_free(pi);
    gp_pi_free(pf);
}

/* (c) */
static void test_spline_edges(void) {
    gp_pi_problem pb = gp_test_c4_problem(40, 40);
    pb.v_lo = -1.0, pb.v_hi = 1.0;
    const double dt = TWO_PI / 100;
    gp_pi *pi = engine(&pb, "spline", -1, dt, &wall_lo);
    gp_pi *pf = engine(&pb, "spline", -1, dt, &none);
    if (!pi || !pf) {
        CHECK(0);
        gp_pi_free(pi);
        gp_pi_free(pf);
        return;
    }
    double worst_free = 0.0, worst_zero = 0.0, lost = 0.0, absorbed = 0.0, other = 0.0;
    int first = -1; /* the first step that reports an absorbed probability */
    double start = mass_of(pi, 0, 0);
    gp_error err;
    for (int k = 1; k <= 125; k++) {
        double before = mass_of(pi, 0, 0);
        const int early = k <= 30; /* to 0.3T: the density is far from x = -1 */
        if (early)
            CHECK(gp_pi_restore(pf, k - 1, gp_pi_density(pi), NULL, &err) == GP_OK);
        if (gp_pi_step(pi, &err) != GP_OK || (early && gp_pi_step(pf, &err) != GP_OK)) {
            fprintf(stderr, "step: %s\n", err.message);
            CHECK(0);
            break;
        }
        double after = mass_of(pi, 0, 0), a = gp_pi_step_absorbed(pi);
        if (first < 0 && fabs(a) > 1e-12)
            first = k;
        if (early) {
            worst_free = fmax(worst_free, fabs((before - after) - (before - mass_of(pf, 0, 0))));
            worst_zero = fmax(worst_zero, fabs(a));
            lost += before - after;
        }
        absorbed += a;
        other += before - after - a;
        double gone;
        CHECK(gp_pi_absorb(pi, &wall_lo, &gone, &err) == GP_OK);
    }
    double survival = mass_of(pi, 0, 0);
    printf("(c) spline, |v| <= 1, 40 x 40, T/100: to 0.3T lost %.5f through the edges, "
           "absorbed per step <= %.2g, |loss - free step's loss| <= %.2g (the first step "
           "reporting an absorbed probability: %d); to 1.25T survival %.6f + absorbed %.6f + "
           "other losses %.6f = %.12f (start %.12f); the old rule's absorbed %.6f\n",
           lost, worst_zero, worst_free, first, survival, absorbed, other,
           survival + absorbed + other, start, start - survival);
    CHECK(lost > 0.03);
    CHECK(worst_zero < 1e-12);
    CHECK(worst_free < 1e-12);
    gp_pi_free(pi);
    gp_pi_free(pf);
}

/* F(t) = integral of the first-passage density, at the records every T/20 to `periods`:
 * the PI's (new: reported) and 1 - S (old rule); returns 0 on failure. */
static int pi_absorbed(int cx, int cv, int steps, double periods, double s, double *F,
                       double *F_old) {
    gp_pi_problem pb = gp_test_c4_problem(cx, cv);
    pb.model.restitution = s;
    gp_pi_opts o;
    gp_pi_opts_default(&o);
    snprintf(o.scheme, sizeof o.scheme, "spline");
    o.dt = TWO_PI / steps;
    o.absorb = wall_lo;
    o.mass_warning = 2.0;
    double t_end = periods * TWO_PI;
    gp_pi_outputs out = {0.0, t_end, 1, &t_end, 10, 10, {NULL, NULL}};
    gp_result r;
    gp_error err;
    if (gp_pi_run(&pb, &o, &out, NULL, &r, NULL, &err) != GP_OK) {
        fprintf(stderr, "pi: %s\n", err.message);
        CHECK(0);
        return 0;
    }
    double cum = 0.0;
    for (int k = 0; k < r.n_survival; k++) {
        if (k > 0)
            cum += r.first_passage[k] * o.dt;
        if (k % (steps / 20) == 0) {
            F[k / (steps / 20)] = cum;
            F_old[k / (steps / 20)] = r.survival[0] - r.survival[k];
        }
    }
    gp_result_free(&r);
    return 1;
}

/* (d) */
static void test_mc_agreement(void) {
    const double s = 0.5, periods = 1.25;
    const int n_rec = 25;
    double F[26], Fo[26], Ff[26], Ffo[26];
    if (!pi_absorbed(40, 60, 100, periods, s, F, Fo) ||
        !pi_absorbed(50, 75, 100, periods, s, Ff, Ffo))
        return;
    double t_end = periods * TWO_PI;
    gp_mc_opts o;
    gp_test_c4_mc(&o, 40000, TWO_PI / 400.0, &t_end, 5);
    o.model.restitution = s;
    o.absorb = wall_lo;
    o.record_dt = TWO_PI / 20; /* records every T/20 */
    gp_result r;
    gp_error err;
    if (gp_mc_run(&o, NULL, &r, NULL, &err) != GP_OK) {
        fprintf(stderr, "mc: %s\n", err.message);
        CHECK(0);
        return;
    }
    CHECK(r.n_survival == n_rec + 1);
    double cum = 0.0, worst = 0.0, old_out = 0.0;
    printf("(d) spline, s = %.1f, first impact on x = -1: t/T, MC F +- se, PI F (40 x 60), "
           "(50 x 75), old rule 1 - S (50 x 75), tolerance\n", s);
    for (int k = 1; k <= n_rec && k < r.n_survival; k++) {
        double dtk = r.survival_t[k] - r.survival_t[k - 1];
        cum += r.first_passage[k] * dtk;
        double se = sqrt(fmax(cum * (1.0 - cum), 0.0) / (double)o.samples);
        double tol = 4.0 * fmax(se, 0.75 / (double)o.samples) + fabs(Ff[k] - F[k]);
        if (k % 2 == 1 || k == n_rec)
            printf("  %.2f  %.5f +- %.5f  %.5f  %.5f  %+.5f  %.2g\n", (double)k / 20, cum, se,
                   F[k], Ff[k], Ffo[k], tol);
        CHECK_CLOSE(Ff[k], cum, tol);
        worst = fmax(worst, fabs(Ff[k] - cum) / tol);
        old_out = fmax(old_out, fabs(Ffo[k] - cum) / tol);
    }
    printf("  largest |MC - PI| / tolerance %.2f; the old rule's %.2f\n", worst, old_out);
    /* the case shows the old accounting's error: it rests on the spline's mass change at
     * s = 0.5 (not its absorption); should the scheme come to conserve mass there, choose
     * another case for this check rather than drop it */
    CHECK(old_out > 1.0);
    gp_result_free(&r);
}

int main(void) {
    void (*part[4])(void) = {test_degenerate_edges, test_degenerate_literal, test_spline_edges,
                             test_mc_agreement};
    for (int i = 0; i < 4; i++) {
        double w0 = omp_get_wtime();
        part[i]();
        printf("    (%.1f s)\n", omp_get_wtime() - w0);
    }
    return gp_test_finish("test_wall_absorbed");
}
