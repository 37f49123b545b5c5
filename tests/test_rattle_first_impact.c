/* First impact of the rattle model (MODELS.md §2.3) on a wall: reliability.absorb = x>1 (x<-1) on
 * the rattle model absorbs a path at its first impact on the wall x = +1 (x = -1).
 *
 * Case C4 (alpha 0.05, f0 0.1, f1 0.3, D 0.005, s 0.9, initial (0, 0.5) with variances
 * 0.01): the samples move towards x = +1, where the mean force also pushes, and hit it
 * within about 0.4T; the first impact on x = -1 comes after the rebound, from 0.7T on, in
 * bursts once per period (survival 0.49 at 1T, 0.15 at 3T).
 * (a) Survival of the spline PI (T/100, the first impact located inside its steps by the
 *     backward flows: spline_op.c) on 40 x 60 and 60 x 90 cells against Monte Carlo
 *     (gp_mc_run, 5e4 samples, T/400, the impact located by the event path) at the records
 *     every T/20: |MC - PI(60 x 90)| <= 4 se (at least 3/N) + |PI(60 x 90) - PI(40 x 60)| +
 *     |PI(T/200) - PI(T/100)| (40 x 60) + the scheme's own mass error |mass - 1| of the run
 *     without absorption (40 x 60: C4's spline PI changes its mass by up to 2e-3 by 3T), for
 *     the wall +1 up to 0.5T and the wall -1 up to 2.5T. Measured: largest |MC - PI| /
 *     tolerance 0.49 (+1) and 0.29 (-1); on -1 at 1T and 2.5T, PI 0.49662 and 0.16867
 *     against MC 0.49548 +- 0.00224 and 0.16612 +- 0.00166 (with 1e5 samples and the seed 1:
 *     0.4958, 0.1682). The MC's own step bias is not in the tolerance: S(2.5T) is 0.1692 at
 *     T/200 and 0.1670 at T/1000 (2e5 samples, 1 se 0.0008).
 * (b) The absorbed probability F(t) (the first-passage density integrated; each step's is what
 *     the scheme reports it absorbed, gp_pi_step_absorbed) against the MC's at the same
 *     records, with the tolerance of (a) built from F (4 binomial se of F, at least 3/N, the
 *     grid and step changes of F, the mass error). survival + F falls short of the start by
 *     the other losses of the steps (edges, the spline's mass change at the walls): printed;
 *     measured at most 1.8e-3 (a gain) on 40 x 60 by 2.5T, 6.8e-4 on 60 x 90, 8.4e-3 (a
 *     loss) on 40 x 60 at T/200 (a step too short for that grid); degenerate below 1e-13.
 *     Measured: largest |MC - PI| / tolerance of F 0.32 (+1) and 0.17 (-1), degenerate 0.54
 *     and 0.40.
 * (c) A level beyond a wall is refused by both (GP_ERR_INVALID), and so is a first impact
 *     with a scheme that does not serve the rattle model (closure), and with the degenerate
 *     scheme a step that could travel half the gap (T/4); a level inside the gap is a plain
 *     region.
 * (d) The degenerate scheme (the start points whose deterministic step impacts the wall
 *     absorbed: degenerate.c) against the same MC run, at T/40 (its operator build is
 *     slower than the spline's: 2.2 s of CPU to 1.3T on 40 x 60) on 30 x 45 and
 *     40 x 60 cells: |MC - PI(40 x 60)| <= 4 se + |PI(40 x 60) - PI(30 x 45)| +
 *     |PI(T/20) - PI(T/40)| (30 x 45) + |mass - 1| without absorption (30 x 45), for the
 *     wall +1 up to 0.4T and the wall -1 up to 1.3T (the first burst). Measured: largest
 *     |MC - PI| / tolerance 0.54 (+1) and 0.40 (-1); at 0.3T on +1 PI 0.07549 against MC
 *     0.07956 +- 0.00121, on -1 at 1T and 1.3T 0.49641 and 0.24606 against 0.49548 +-
 *     0.00224 and 0.24224 +- 0.00192. The step error is the largest term on +1 and falls
 *     slowly: at 0.3T on grids fine enough for each step (docs/RELIABILITY.md) 0.0731 /
 *     0.0755 / 0.0760 / 0.0770 at T/20 / T/40 / T/50 / T/100. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gearpi/mc.h"
#include "gearpi/pi.h"
#include "reference_cases.h"
#include "testutil.h"

#define TWO_PI 6.28318530717958647692
#define STEPS 100 /* PI steps per period */
#define RECORDS 20 /* MC records per period */
#define DEG_STEPS 40 /* degenerate PI steps per period */


/* PI survival of `scheme` with `steps` steps per period (a multiple of RECORDS) at the
 * records: S[k], k = 0 .. periods * RECORDS; with the region inactive the mass in box
 * instead (the scheme's own mass error: C4's spline PI gains mass at the walls). */
static int pi_survival(const char *scheme, const gp_absorb *a, int cx, int cv, double periods,
                       int steps, double *S, double *F) {
    gp_pi_problem pb = gp_test_c4_problem(cx, cv);
    gp_pi_opts o;
    gp_pi_opts_default(&o);
    snprintf(o.scheme, sizeof o.scheme, "%s", scheme);
    o.dt = TWO_PI / steps;
    o.absorb = *a;
    double t_end = periods * TWO_PI;
    gp_pi_outputs out = {0.0, t_end, 1, &t_end, 20, 20, {NULL, NULL}};
    gp_result r;
    gp_error err;
    gp_status st = gp_pi_run(&pb, &o, &out, NULL, &r, NULL, &err);
    CHECK(st == GP_OK);
    if (st != GP_OK) {
        fprintf(stderr, "pi: %s\n", err.message);
        return 0;
    }
    int n = (int)lround(periods * steps) + 1, ok = a->active ? r.n_survival == n : r.n_history == n;
    CHECK(ok);
    double absorbed = 0.0, worst = 0.0;
    for (int k = 0; ok && k < n; k++) {
        if (!a->active) {
            if (k % (steps / RECORDS) == 0)
                S[k / (steps / RECORDS)] = r.history_mass[k];
            continue;
        }
        if (k > 0)
            absorbed += r.first_passage[k] * o.dt;
        if (fabs(r.survival[0] - r.survival[k] - absorbed) > fabs(worst))
            worst = r.survival[0] - r.survival[k] - absorbed;
        if (k % (steps / RECORDS) == 0) {
            S[k / (steps / RECORDS)] = r.survival[k];
            F[k / (steps / RECORDS)] = absorbed;
        }
    }
    if (a->active)
        printf("  %s %d x %d at T/%d: other losses (start - survival - absorbed) at most %+.2g\n",
               scheme, cx, cv, steps, worst);
    if (a->active && strcmp(scheme, "degenerate") == 0) /* it loses only through the edges */
        CHECK(fabs(worst) <= 1e-12);
    gp_result_free(&r);
    return ok;
}

/* The MC's absorbed probability by record k (the first-passage density integrated) and 4 of
 * its binomial standard errors, at least 3/N, in *tol4. */
static double mc_absorbed(const gp_result *r, int k, long samples, double *tol4) {
    double F = 0.0;
    for (int i = 1; i <= k; i++)
        F += r->first_passage[i] * (r->survival_t[i] - r->survival_t[i - 1]);
    *tol4 = 4.0 * fmax(sqrt(fmax(F * (1.0 - F), 0.0) / (double)samples), 0.75 / (double)samples);
    return F;
}

/* The degenerate scheme's survival against the MC run r (records every T/RECORDS) up to
 * `periods` (see (d) above); deg_mass: its mass in box without absorption on 30 x 45. */
static void compare_degenerate(const gp_absorb *a, double periods, const gp_result *r,
                               long samples, const double *deg_mass) {
    double coarse[3 * RECORDS + 1], fine[3 * RECORDS + 1], twice[3 * RECORDS + 1];
    double Fc[3 * RECORDS + 1], Ff[3 * RECORDS + 1], Ft[3 * RECORDS + 1];
    if (!pi_survival("degenerate", a, 30, 45, periods, DEG_STEPS, coarse, Fc) ||
        !pi_survival("degenerate", a, 40, 60, periods, DEG_STEPS, fine, Ff) ||
        !pi_survival("degenerate", a, 30, 45, periods, DEG_STEPS / 2, twice, Ft))
        return;
    const int n_rec = (int)lround(periods * RECORDS);
    double worst = 0.0, worst_F = 0.0;
    printf("  degenerate PI at T/%d: t/T, MC survival +- se, PI 40 x 60, 30 x 45, 30 x 45 at "
           "T/%d, |mass - 1| without absorption (30 x 45)\n",
           DEG_STEPS, DEG_STEPS / 2);
    for (int k = 1; k < r->n_survival && k <= n_rec; k++) {
        double tol = 4.0 * fmax(r->survival_se[k], 0.75 / (double)samples) +
                     fabs(fine[k] - coarse[k]) + fabs(twice[k] - coarse[k]) +
                     fabs(deg_mass[k] - 1.0);
        if (k % 2 == 0)
            printf("  %.2f  %.5f +- %.5f  %.5f  %.5f  %.5f  %.2g\n", (double)k / RECORDS,
                   r->survival[k], r->survival_se[k], fine[k], coarse[k], twice[k],
                   fabs(deg_mass[k] - 1.0));
        CHECK_CLOSE(r->survival[k], fine[k], tol);
        if (tol > 0.0)
            worst = fmax(worst, fabs(r->survival[k] - fine[k]) / tol);
        double F = mc_absorbed(r, k, samples, &tol);
        tol += fabs(Ff[k] - Fc[k]) + fabs(Ft[k] - Fc[k]) + fabs(deg_mass[k] - 1.0);
        CHECK_CLOSE(F, Ff[k], tol);
        if (tol > 0.0)
            worst_F = fmax(worst_F, fabs(F - Ff[k]) / tol);
    }
    printf("  largest |MC - degenerate PI| / tolerance: survival %.2f, absorbed %.2f\n", worst,
           worst_F);
}

static void compare(const gp_absorb *a, double periods, double deg_periods,
                    const double *deg_mass) {
    double coarse[3 * RECORDS + 1], fine[3 * RECORDS + 1], half[3 * RECORDS + 1];
    double mass[3 * RECORDS + 1], Fc[3 * RECORDS + 1], Ff[3 * RECORDS + 1];
    double Fh[3 * RECORDS + 1], Fn[3 * RECORDS + 1];
    const gp_absorb none = {0, 0, 0.0};
    if (!pi_survival("spline", a, 40, 60, periods, STEPS, coarse, Fc) ||
        !pi_survival("spline", a, 60, 90, periods, STEPS, fine, Ff) ||
        !pi_survival("spline", a, 40, 60, periods, 2 * STEPS, half, Fh) ||
        !pi_survival("spline", &none, 40, 60, periods, STEPS, mass, Fn))
        return;
    const double t_end = periods * TWO_PI;
    gp_mc_opts o;
    gp_test_c4_mc(&o, 50000, TWO_PI / 400.0, &t_end, 3);
    o.absorb = *a;
    o.record_dt = TWO_PI / RECORDS;
    gp_result r;
    gp_error err;
    gp_status st = gp_mc_run(&o, NULL, &r, NULL, &err);
    CHECK(st == GP_OK);
    if (st != GP_OK) {
        fprintf(stderr, "mc: %s\n", err.message);
        return;
    }
    const int n_rec = (int)lround(periods * RECORDS);
    CHECK(r.n_survival == n_rec + 1);
    double worst = 0.0, worst_F = 0.0;
    printf("first impact on x = %+g (C4, s = 0.9): t/T, MC survival +- se, PI 60 x 90, "
           "40 x 60, 40 x 60 at T/%d, |mass - 1| without absorption (40 x 60)\n",
           a->level, 2 * STEPS);
    for (int k = 1; k < r.n_survival && k <= n_rec; k++) {
        /* 4 se (at least 3/N: none absorbed yet, or all), the grid and the step change, and
         * the scheme's mass error */
        double tol = 4.0 * fmax(r.survival_se[k], 0.75 / (double)o.samples) +
                     fabs(fine[k] - coarse[k]) + fabs(half[k] - coarse[k]) + fabs(mass[k] - 1.0);
        if (k % 2 == 0)
            printf("  %.2f  %.5f +- %.5f  %.5f  %.5f  %.5f  %.2g\n", (double)k / RECORDS,
                   r.survival[k], r.survival_se[k], fine[k], coarse[k], half[k],
                   fabs(mass[k] - 1.0));
        CHECK_CLOSE(r.survival[k], fine[k], tol);
        if (tol > 0.0)
            worst = fmax(worst, fabs(r.survival[k] - fine[k]) / tol);
        double F = mc_absorbed(&r, k, o.samples, &tol);
        tol += fabs(Ff[k] - Fc[k]) + fabs(Fh[k] - Fc[k]) + fabs(mass[k] - 1.0);
        CHECK_CLOSE(F, Ff[k], tol);
        if (tol > 0.0)
            worst_F = fmax(worst_F, fabs(F - Ff[k]) / tol);
    }
    printf("  largest |MC - PI| / tolerance: survival %.2f, absorbed %.2f\n", worst, worst_F);
    compare_degenerate(a, deg_periods, &r, o.samples, deg_mass);
    gp_result_free(&r);
}

static void test_refusals(void) {
    gp_pi_problem pb = gp_test_c4_problem(20, 30);
    gp_pi_opts o;
    gp_pi_opts_default(&o);
    snprintf(o.scheme, sizeof o.scheme, "spline");
    o.dt = TWO_PI / STEPS;
    double t_end = 2 * o.dt;
    gp_pi_outputs out = {0.0, t_end, 1, &t_end, 10, 10, {NULL, NULL}};
    gp_result r;
    gp_error err;
    o.absorb = (gp_absorb){1, 0, 1.5}; /* beyond the wall */
    CHECK(gp_pi_run(&pb, &o, &out, NULL, &r, NULL, &err) == GP_ERR_INVALID);
    CHECK(strstr(err.message, "x>1") != NULL);
    o.absorb = (gp_absorb){1, 1, -1.0};
    snprintf(o.scheme, sizeof o.scheme, "closure"); /* a Gaussian scheme: not for rattle */
    CHECK(gp_pi_run(&pb, &o, &out, NULL, &r, NULL, &err) == GP_ERR_INVALID);
    CHECK(strstr(err.message, "spline and degenerate") != NULL);
    /* the degenerate scheme reads the wall of an impact from the step's start: refused for
     * a step that could travel half the gap (T/4 at |v| <= 1.5: up to 2.4) */
    snprintf(o.scheme, sizeof o.scheme, "degenerate");
    o.dt = TWO_PI / 4;
    t_end = out.t_end = 2 * o.dt;
    CHECK(gp_pi_run(&pb, &o, &out, NULL, &r, NULL, &err) == GP_ERR_INVALID);
    CHECK(strstr(err.message, "half the gap") != NULL);
    o.dt = TWO_PI / STEPS;
    t_end = out.t_end = 2 * o.dt;
    /* two steps: the start density is 10 sd away from x = -1, nothing reaches it */
    CHECK(gp_pi_run(&pb, &o, &out, NULL, &r, NULL, &err) == GP_OK && r.n_survival == 3);
    if (r.n_survival == 3)
        CHECK_CLOSE(r.survival[2], r.survival[0], 1e-9);
    gp_result_free(&r);
    snprintf(o.scheme, sizeof o.scheme, "spline");
    o.absorb = (gp_absorb){1, 0, 0.5}; /* inside the gap: a plain region */
    CHECK(gp_pi_run(&pb, &o, &out, NULL, &r, NULL, &err) == GP_OK && r.n_survival == 3);
    gp_result_free(&r);

    gp_mc_opts m;
    gp_mc_opts_default(&m);
    m.model = gp_test_c4_model();
    m.D = 0.005;
    m.samples = 10;
    m.dt = TWO_PI / 400.0;
    m.n_output = 1;
    m.output = &t_end;
    m.display = (gp_display){20, 30, -1.0, 1.0, -1.5, 1.5};
    m.absorb = (gp_absorb){1, 1, -1.25};
    CHECK(gp_mc_run(&m, NULL, &r, NULL, &err) == GP_ERR_INVALID);
    CHECK(strstr(err.message, "x<-1") != NULL);
}

int main(void) {
    const gp_absorb hi = {1, 0, 1.0}, lo = {1, 1, -1.0}, none = {0, 0, 0.0};
    double deg_mass[3 * RECORDS + 1];
    double unused[3 * RECORDS + 1];
    if (!pi_survival("degenerate", &none, 30, 45, 1.3, DEG_STEPS, deg_mass, unused))
        return gp_test_finish("test_rattle_first_impact");
    compare(&hi, 0.5, 0.4, deg_mass);
    compare(&lo, 2.5, 1.3, deg_mass);
    test_refusals();
    return gp_test_finish("test_rattle_first_impact");
}
