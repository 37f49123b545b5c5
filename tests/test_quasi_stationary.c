/* Quasi-stationary first passage (steady.h with an absorbing region): the leading eigenvalue
 * of the one-period operator with the back flank absorbing, against an independent Monte
 * Carlo estimate of the escape rate.
 *
 * Case: C3a's model (MODELS.md §2.2, Omega = 0.85) with more noise, S0 = 0.004 (D = 2 pi S0), and
 * the back-side contact region x < -1 absorbing: a first back-side impact comes within
 * about 22 periods from the settled state, so that the survival's long-time slope is seen
 * in 35 periods.
 * (a) Monte Carlo (gp_mc_run with o.absorb, absorption located inside the steps as the
 *     spline PI does) records the survival at whole periods. Once settled (from 15T on, when
 *     the transient has decayed like |lambda_2/lambda_1|^15 ~ 2e-4) every survivor of period
 *     k survives period k + 1 with the same probability lambda: the maximum-likelihood
 *     estimate over the periods 15..35 is lambda = sum S(k+1) / sum S(k) (k = 15..34), with
 *     standard error sqrt(lambda (1 - lambda) / (N sum S(k))) (the per-period survivals of
 *     the samples are the Bernoulli trials of a geometric law: the log-likelihood is a sum
 *     over them). The PI's survival ratio (the scheme's own period on the quasi-stationary
 *     density) on 50 x 36 and 100 x 72 cells must match it within 4 standard errors plus the
 *     change between the two grids, plus the probability the PI loses per period through
 *     the box edges (the PI loses it for good, the MC counts a sample outside the box as not
 *     alive only while it is outside), measured from a run of one period.
 * (b) The mean displacement and velocity of the survivors at 35T (MC: of the samples alive
 *     in the box) against the quasi-stationary density's at the same phase, within 4 MC
 *     standard errors plus the grid change.
 * (c) Consistency (the same operator, not a validation): gp_pi_run stepping from the case's
 *     initial Gaussian with the region absorbing; its survival ratio S(40T)/S(39T) must tend
 *     to the quasi-stationary ratio, the transient decaying like (|lambda_2|/lambda_1)^k,
 *     tolerance 10 start_residual (|lambda_2|/lambda_1)^39 + 1e-8. A run started from the
 *     quasi-stationary density (gp_pi_run_prepared) has S(kT) = ratio^k to k times its
 *     residual, and one application of gp_pi_apply_period leaves the region empty.
 * (d) The rattle model's first impact (C4, s = 0.9, x < -1: the first impact on the wall
 *     x = -1, absorbed inside the spline's steps, no point beyond the wall): the survival
 *     per period decays fast (lambda_1 = 0.596) and the transient slowly in comparison
 *     (|lambda_2| / lambda_1 = 0.44), so the survivors are not settled before the MC has
 *     few left: the same maximum-likelihood estimate over the periods 3..8 is made of the
 *     MC survival (5e4 samples, T/200) and of the spline PI's survival stepped from the
 *     initial density (40 x 60 and 60 x 90 cells, T/100), tolerance 4 se + the grid change +
 *     the scheme's mass change per period without absorption (C4's spline PI does not
 *     conserve mass exactly at the walls); and the PI's stepped S(8T)/S(7T) must approach
 *     the quasi-stationary survival per period within 10 r_0 (|lambda_2|/lambda_1)^7. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <unistd.h>

#include "gearpi/h5.h"
#include "gearpi/mc.h"
#include "gearpi/steady.h"
#include "reference_cases.h"
#include "testutil.h"

#define TWO_PI 6.28318530717958647692
#define STEPS 12       /* T/12, as C3 */
#define FIT_FROM 15    /* periods */
#define FIT_TO 35

static gp_model model(void) { return gp_test_c3_model(0.85); } /* C3a's */

static const double S0 = 0.004;
static const gp_absorb back = {1, 1, -1.0}; /* x < -1 */

static gp_pi_problem problem(int cx, int cv) { return gp_test_c3_problem(0.85, S0, cx, cv); }

static gp_pi_opts pi_opts(void) {
    gp_pi_opts o;
    gp_pi_opts_default(&o);
    snprintf(o.scheme, sizeof o.scheme, "spline");
    o.dt = TWO_PI / 0.85 / STEPS;
    o.absorb = back;
    return o;
}

typedef struct qs {
    gp_steady_info info;
    double mean[2];   /* of the quasi-stationary density */
    double edge;      /* probability lost through the box edges in one period from it */
} qs;

/* The quasi-stationary state on cx x cv cells; the edge loss from one stepped period
 * (survival decrease less the absorbed probability). */
static void solve_qs(int cx, int cv, qs *q) {
    gp_pi_problem pb = problem(cx, cv);
    gp_pi_opts o = pi_opts();
    gp_pi *pi = NULL;
    gp_error err;
    memset(q, 0, sizeof *q);
    if (gp_pi_create(&pi, &pb, &o, 0.0, &err) != GP_OK) {
        fprintf(stderr, "create: %s\n", err.message);
        CHECK(0);
        return;
    }
    gp_steady_opts so;
    gp_steady_opts_default(&so);
    gp_status st = gp_pi_steady(pi, &so, &q->info, &err);
    CHECK(st == GP_OK);
    if (st != GP_OK) {
        fprintf(stderr, "steady: %s\n", err.message);
        gp_pi_free(pi);
        return;
    }
    double mass, cov[3], region[3];
    gp_pi_moments(pi, &mass, q->mean, cov, region);
    /* the region is empty, the density has mass 1 */
    const gp_absorb *a = gp_pi_absorbing(pi);
    CHECK(a->active && a->below && a->level == -1.0);
    const double *p = gp_pi_density(pi), *x = gp_pi_points_x(pi), *w = gp_pi_points_w(pi);
    int n = gp_pi_n_points(pi), empty = 1;
    double m = 0.0;
    for (int i = 0; i < n; i++) {
        m += w[i] * p[i];
        empty &= !(x[i] < -1.0 - 1e-9) || p[i] == 0.0;
    }
    CHECK(empty);
    CHECK_CLOSE(m, 1.0, 1e-12);
    /* one period of the run's steps: absorbed + edge loss = 1 - survival */
    double absorbed = 0.0, gone = 0.0;
    for (int k = 0; k < STEPS; k++) {
        if (gp_pi_step(pi, &err) != GP_OK || gp_pi_absorb(pi, &back, &gone, &err) != GP_OK) {
            CHECK(0);
            break;
        }
        absorbed += gone;
    }
    m = 0.0;
    for (int i = 0; i < n; i++)
        m += w[i] * gp_pi_density(pi)[i];
    q->edge = 1.0 - m - absorbed;
    CHECK_CLOSE(m, q->info.survival_ratio, 1e-8); /* the same steps as the ratio's */
    printf("PI %3d x %2d cells: lambda_1 %.9f (linear), survival ratio %.9f, |lambda_2| %.4f, "
           "residual %.2g, %ld applications, %.2f s; escape rate %.6g, mean first passage "
           "%.4g = %.3fT (%.3f periods); mean (%.4f, %.4f); edge loss per period %.2g\n",
           cx, cv, q->info.lambda_re[0], q->info.survival_ratio,
           hypot(q->info.lambda_re[1], q->info.lambda_im[1]), q->info.residual,
           q->info.applications, q->info.seconds, q->info.escape_rate,
           q->info.mean_first_passage, q->info.mean_first_passage * 0.85 / TWO_PI,
           q->info.mean_periods, q->mean[0], q->mean[1], q->edge);
    CHECK(q->info.absorbing);
    CHECK(q->info.residual <= so.tol);
    CHECK(q->info.survival_ratio > 0.0 && q->info.survival_ratio < 1.0);
    const double T = TWO_PI / 0.85;
    CHECK_CLOSE(q->info.escape_rate, -log(q->info.survival_ratio) / T, 1e-15);
    /* E tau lies between T lambda / (1 - lambda) and T / (1 - lambda) */
    CHECK(q->info.mean_first_passage >= T * q->info.survival_ratio * q->info.mean_periods &&
          q->info.mean_first_passage <= T * q->info.mean_periods);
    CHECK_CLOSE(q->info.mean_periods * (1.0 - q->info.survival_ratio), 1.0, 1e-12);
    gp_pi_free(pi);
}

static void test_against_mc(const qs *coarse, const qs *fine) {
    const double T = TWO_PI / 0.85;
    gp_mc_opts o;
    gp_mc_opts_default(&o);
    o.model = model();
    o.D = TWO_PI * S0;
    o.mean[0] = 1.1, o.mean[1] = 0.0, o.var[0] = o.var[1] = 0.04;
    o.samples = 40000;
    o.dt = T / 60.0;
    double t_out = FIT_TO * T;
    o.n_output = 1;
    o.output = &t_out;
    o.display = (gp_display){50, 36, -1.8, 3.2, -1.8, 1.8};
    o.seed = 7;
    o.absorb = back;
    o.record_dt = T;
    gp_result r;
    gp_error err;
    gp_status st = gp_mc_run(&o, NULL, &r, NULL, &err);
    CHECK(st == GP_OK);
    if (st != GP_OK) {
        fprintf(stderr, "mc: %s\n", err.message);
        return;
    }
    CHECK(r.n_survival == FIT_TO + 1);
    double num = 0.0, den = 0.0;
    for (int k = FIT_FROM; k < FIT_TO && k + 1 < r.n_survival; k++) {
        CHECK_CLOSE(r.survival_t[k], k * T, 1e-9 * T);
        num += r.survival[k + 1];
        den += r.survival[k];
    }
    double lam = num / den, se = sqrt(lam * (1.0 - lam) / ((double)o.samples * den));
    double grid = fabs(fine->info.survival_ratio - coarse->info.survival_ratio);
    double edge = fmax(fabs(fine->edge), fabs(coarse->edge));
    double tol = 4.0 * se + grid + edge;
    printf("MC %ld samples, dt T/60: survival %.4f at %dT, %.4f at %dT; lambda %.6f +- %.6f "
           "(escape rate %.6g +- %.2g); PI %.6f (100 x 72), %.6f (50 x 36); tolerance %.3g "
           "(4 se %.3g, grids %.3g, edge %.2g); |MC - PI| = %.3g = %.2f se\n",
           o.samples, r.survival[FIT_FROM], FIT_FROM, r.survival[FIT_TO], FIT_TO, lam, se,
           -log(lam) / T, se / (lam * T), fine->info.survival_ratio, coarse->info.survival_ratio,
           tol, 4.0 * se, grid, edge, fabs(lam - fine->info.survival_ratio),
           fabs(lam - fine->info.survival_ratio) / se);
    CHECK_CLOSE(lam, fine->info.survival_ratio, tol);
    /* the settled survivors' means at the phase 0 */
    const gp_frame *f = &r.frames[0];
    for (int i = 0; i < 2; i++) {
        double g = fabs(fine->mean[i] - coarse->mean[i]);
        printf("  mean %s: MC %.5f +- %.5f, PI %.5f (100 x 72), %.5f (50 x 36)\n",
               i ? "v" : "x", f->mean[i], f->mean_se[i], fine->mean[i], coarse->mean[i]);
        CHECK_CLOSE(f->mean[i], fine->mean[i], 4.0 * f->mean_se[i] + g);
    }
    gp_result_free(&r);
}

/* ---- (c) consistency of stepping --------------------------------------------------- */

static gp_status prepare_qs(void *ctx, gp_pi *pi, gp_error *err) {
    gp_steady_opts so;
    gp_steady_opts_default(&so);
    return gp_pi_steady(pi, &so, ctx, err);
}

static void test_stepping(const qs *coarse) {
    const double T = TWO_PI / 0.85;
    gp_pi_problem pb = problem(50, 36);
    gp_pi_opts o = pi_opts();
    double times[1] = {40 * T};
    gp_pi_outputs out = {0.0, 40 * T, 1, times, 20, 20, {NULL, NULL}};
    gp_result r;
    gp_error err;
    gp_status st = gp_pi_run(&pb, &o, &out, NULL, &r, NULL, &err);
    CHECK(st == GP_OK && r.n_survival == 40 * STEPS + 1);
    if (st == GP_OK && r.n_survival == 40 * STEPS + 1) {
        double ratio = r.survival[40 * STEPS] / r.survival[39 * STEPS];
        double q = hypot(coarse->info.lambda_re[1], coarse->info.lambda_im[1]) /
                   coarse->info.lambda_re[0];
        double tol = 10.0 * coarse->info.start_residual * pow(q, 39) + 1e-8;
        printf("stepping from the initial density: S(40T)/S(39T) = %.10f, quasi-stationary "
               "%.10f, |diff| %.2g (tolerance %.2g)\n",
               ratio, coarse->info.survival_ratio, fabs(ratio - coarse->info.survival_ratio), tol);
        CHECK_CLOSE(ratio, coarse->info.survival_ratio, tol);
        gp_result_free(&r);
    }
    /* from the quasi-stationary density: S(kT) = ratio^k */
    gp_steady_info info;
    out.t_end = 5 * T;
    times[0] = 5 * T;
    out.start = (gp_pi_start){prepare_qs, &info};
    st = gp_pi_run(&pb, &o, &out, NULL, &r, NULL, &err);
    CHECK(st == GP_OK && r.n_survival == 5 * STEPS + 1);
    if (st == GP_OK && r.n_survival == 5 * STEPS + 1) {
        double worst = 0.0;
        for (int k = 1; k <= 5; k++) {
            double want = pow(info.survival_ratio, k);
            worst = fmax(worst, fabs(r.survival[k * STEPS] - want));
            CHECK_CLOSE(r.survival[k * STEPS], want, 2.0 * k * info.residual + 1e-12);
        }
        printf("stepping from the quasi-stationary density: |S(kT) - ratio^k| <= %.2g over 5 "
               "periods (residual %.2g)\n",
               worst, info.residual);
        /* the mean first-passage time against the run's survival integrated over 5 periods,
         * the rest from 5T on being ratio^5 times the same */
        double integral = 0.0;
        for (int k = 1; k <= 5 * STEPS; k++)
            integral += 0.5 * (r.survival[k - 1] + r.survival[k]) * o.dt;
        double mean = integral / (1.0 - pow(info.survival_ratio, 5));
        printf("  mean first passage %.6f (gp_pi_steady) against %.6f from the run's survival; "
               "1/escape rate %.6f\n",
               info.mean_first_passage, mean, 1.0 / info.escape_rate);
        CHECK_CLOSE(info.mean_first_passage, mean, 1e-8 * mean);
        /* the result file keeps the quasi-stationary numbers (as gearpi pi --steady records
         * them) */
        r.steady.on = 1;
        r.steady.lambda1 = info.lambda_re[0];
        r.steady.lambda2_re = info.lambda_re[1], r.steady.lambda2_im = info.lambda_im[1];
        r.steady.gap = info.gap, r.steady.residual = info.residual;
        r.steady.absorbing = 1;
        r.steady.survival_ratio = info.survival_ratio;
        r.steady.escape_rate = info.escape_rate;
        r.steady.mean_first_passage = info.mean_first_passage;
        r.steady.mean_periods = info.mean_periods;
        char path[] = "test_quasi_stationary.XXXXXX";
        int fd = mkstemp(path);
        CHECK(fd >= 0);
        if (fd >= 0) {
            close(fd);
            gp_result back_r;
            CHECK(gp_result_write_h5(&r, path, &err) == GP_OK);
            CHECK(gp_result_read_h5(path, &back_r, &err) == GP_OK);
            CHECK(back_r.steady.on && back_r.steady.absorbing);
            CHECK(back_r.steady.survival_ratio == info.survival_ratio);
            CHECK(back_r.steady.escape_rate == info.escape_rate);
            CHECK(back_r.steady.mean_first_passage == info.mean_first_passage);
            CHECK(back_r.steady.mean_periods == info.mean_periods);
            gp_result_free(&back_r);
            remove(path);
        }
        gp_result_free(&r);
    }
    /* gp_pi_apply_period keeps the region empty */
    gp_pi *pi = NULL;
    if (gp_pi_create(&pi, &pb, &o, 0.0, &err) != GP_OK) {
        CHECK(0);
        return;
    }
    int n = gp_pi_n_points(pi);
    double *y = malloc((size_t)n * sizeof *y), *work = malloc(2 * (size_t)n * sizeof *work);
    CHECK(y && work && gp_pi_apply_period(pi, gp_pi_density(pi), y, work, &err) == GP_OK);
    int empty = 1;
    for (int i = 0; y && i < n; i++)
        empty &= !(gp_pi_points_x(pi)[i] < -1.0 - 1e-9) || y[i] == 0.0;
    CHECK(empty);
    free(y);
    free(work);
    gp_pi_free(pi);
}

/* ---- (d) the rattle model ----------------------------------------------------------- */


static gp_pi_opts c4_opts(int absorbing) {
    gp_pi_opts o;
    gp_pi_opts_default(&o);
    snprintf(o.scheme, sizeof o.scheme, "spline");
    o.dt = TWO_PI / 100;
    o.absorb = absorbing ? back : (gp_absorb){0, 0, 0.0};
    return o;
}

#define C4_PERIODS 8
#define C4_FROM 3

/* The survival (absorbing) or the mass in box at the whole periods 0 .. C4_PERIODS of a
 * run from the initial density. */
static int c4_run(int cx, int cv, int absorbing, double *S) {
    gp_pi_problem pb = gp_test_c4_problem(cx, cv);
    gp_pi_opts o = c4_opts(absorbing);
    double t_end = C4_PERIODS * TWO_PI;
    gp_pi_outputs out = {0.0, t_end, 1, &t_end, 20, 20, {NULL, NULL}};
    gp_result r;
    gp_error err;
    if (gp_pi_run(&pb, &o, &out, NULL, &r, NULL, &err) != GP_OK)
        return 0;
    for (int k = 0; k <= C4_PERIODS; k++)
        S[k] = absorbing ? r.survival[100 * k] : r.history_mass[100 * k];
    gp_result_free(&r);
    return 1;
}

/* The maximum-likelihood survival per period over the periods C4_FROM .. C4_PERIODS. */
static double mle(const double *S, double *at_risk) {
    double num = 0.0, den = 0.0;
    for (int k = C4_FROM; k < C4_PERIODS; k++)
        num += S[k + 1], den += S[k];
    *at_risk = den;
    return num / den;
}

static void test_rattle(void) {
    gp_pi_problem pb = gp_test_c4_problem(40, 60);
    gp_pi_opts po = c4_opts(1);
    gp_pi *pi = NULL;
    gp_error err;
    gp_steady_info info;
    gp_steady_opts so;
    gp_steady_opts_default(&so);
    CHECK(gp_pi_create(&pi, &pb, &po, 0.0, &err) == GP_OK &&
          gp_pi_steady(pi, &so, &info, &err) == GP_OK);
    gp_pi_free(pi);
    CHECK(info.absorbing && info.residual <= so.tol);
    double Sc[C4_PERIODS + 1], Sf[C4_PERIODS + 1], M[C4_PERIODS + 1];
    if (!c4_run(40, 60, 1, Sc) || !c4_run(60, 90, 1, Sf) || !c4_run(40, 60, 0, M)) {
        CHECK(0);
        return;
    }
    const double t_out = C4_PERIODS * TWO_PI;
    gp_mc_opts o;
    gp_test_c4_mc(&o, 50000, TWO_PI / 200.0, &t_out, 11);
    o.absorb = back;
    o.record_dt = TWO_PI;
    gp_result r;
    gp_status st = gp_mc_run(&o, NULL, &r, NULL, &err);
    CHECK(st == GP_OK && r.n_survival == C4_PERIODS + 1);
    if (st != GP_OK || r.n_survival != C4_PERIODS + 1) {
        if (st == GP_OK)
            gp_result_free(&r);
        return;
    }
    double risk, rc, rf, lam = mle(r.survival, &risk);
    double se = sqrt(lam * (1.0 - lam) / ((double)o.samples * risk));
    double pc = mle(Sc, &rc), pf = mle(Sf, &rf);
    double mass = fabs(M[C4_PERIODS] / M[C4_FROM] - 1.0) / (C4_PERIODS - C4_FROM);
    double tol = 4.0 * se + fabs(pf - pc) + mass;
    printf("C4, first impact on x = -1: survival per period over %dT..%dT, MC %.5f +- %.5f, PI "
           "%.5f (60 x 90) %.5f (40 x 60); tolerance %.3g (mass change per period without "
           "absorption %.2g); |MC - PI| = %.2f se\n",
           C4_FROM, C4_PERIODS, lam, se, pf, pc, tol, mass, fabs(lam - pf) / se);
    CHECK_CLOSE(lam, pf, tol);
    /* stepping tends to the quasi-stationary ratio: S(8T)/S(7T) against it, the transient
     * decaying like (|lambda_2|/lambda_1)^k from the start residual */
    double q = hypot(info.lambda_re[1], info.lambda_im[1]) / info.lambda_re[0];
    double ratio = Sc[C4_PERIODS] / Sc[C4_PERIODS - 1];
    double t2 = 10.0 * info.start_residual * pow(q, C4_PERIODS - 1) + 1e-8;
    printf("  quasi-stationary survival per period %.6f (40 x 60, |lambda_2|/lambda_1 %.3f), "
           "stepped S(8T)/S(7T) %.6f (tolerance %.2g); escape rate %.5g, mean first passage "
           "%.4gT\n",
           info.survival_ratio, q, ratio, t2, info.escape_rate,
           info.mean_first_passage / TWO_PI);
    CHECK_CLOSE(ratio, info.survival_ratio, t2);
    gp_result_free(&r);
}

int main(void) {
    qs coarse, fine;
    solve_qs(50, 36, &coarse);
    solve_qs(100, 72, &fine);
    test_against_mc(&coarse, &fine);
    test_stepping(&coarse);
    test_rattle();
    return gp_test_finish("test_quasi_stationary");
}
