/* Monte Carlo against path integration under the excitation of docs/MODELS.md §8.4
 * (docs/EXCITATION.md; the evaluation, the flows and the reproduction of C2 and C3a are in
 * test_excitation.c).
 *
 * (a) MC against PI on the piecewise model with a three-harmonic stiffness and a two-harmonic
 *     transmission error (C3a's load and noise, from C3a's start), moments at 3T: 1e5 MC
 *     samples (its standard errors: mean x 1.7e-3, var x 1.4e-3), spline PI on 50 x 36 cells
 *     at T/24. Tolerance 3 MC standard errors plus the PI's own error, estimated by its change
 *     from T/12 to T/24 (time step) — the PI part is below 1e-3 of the MC's here.
 * (b) The asymmetric backlash: C3a with gap.coast = 1.5, started in the gap moving towards
 *     the back flank (mean (-0.5, -1.1)): the back-contact probability at 3T and the
 *     back-impact rate over (2T, 3T], MC (1e5 samples at T/240) against the spline PI on a box
 *     wide enough that no probability leaves it (x in [-2.8, 3.4], v in [-2.6, 2.2]: the
 *     paths that reach the far back flank are fast); same tolerance rule with 4 standard
 *     errors, as test_reliability_mc.
 * Cost: about 8 s on one core (two spline PI runs and one MC run for each of (a) and (b)).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gearpi/mc.h"
#include "gearpi/pi.h"
#include "testutil.h"

static const double two_pi = 6.28318530717958647692;

/* PI of pb with scheme to t_end (one output): the display density into *r. */
static int run_pi(const gp_pi_problem *pb, const char *scheme, double dt, double t_end,
                  gp_result *r) {
    gp_pi_opts po;
    gp_pi_opts_default(&po);
    snprintf(po.scheme, sizeof po.scheme, "%s", scheme);
    po.dt = dt;
    gp_pi_outputs out = {.t0 = 0.0, .t_end = t_end, .n_times = 1, .times = &t_end,
                         .display_nx = 50, .display_nv = 36};
    gp_error err;
    if (gp_pi_run(pb, &po, &out, NULL, r, NULL, &err) != GP_OK) {
        fprintf(stderr, "pi %s: %s\n", scheme, err.message);
        return 0;
    }
    return 1;
}

/* ---- (e) MC against PI: three-harmonic stiffness and transmission error ------------------- */

static gp_model exc_model(void) {
    gp_model m = {.type = GP_MODEL_PIECEWISE, .omega = 0.85, .alpha = 0.1, .f0 = 0.4, .f1 = 0.1};
    m.stiffness_kind = GP_STIFFNESS_FOURIER;
    m.stiffness_mean = 1.0;
    m.stiffness_harm = (gp_harmonics){.n = 3, .cos = {0.2, 0.05, 0.0}, .sin = {0.0, 0.0, 0.03}};
    m.te_harm = (gp_harmonics){.n = 2, .cos = {0.08, 0.0}, .sin = {0.0, 0.02}};
    return m;
}

static void test_mc_pi(void) {
    const gp_model m = exc_model();
    const double T = gp_model_period(&m), D = two_pi * 0.0009;
    gp_pi_problem pb = {.model = m, .D = D, .x_lo = -1.8, .x_hi = 3.2, .v_lo = -1.8,
                        .v_hi = 1.8, .cells_x = 50, .cells_v = 36, .points = 2,
                        .mean_x = 1.1, .mean_v = 0.0, .var_x = 0.04, .var_v = 0.04};
    gp_result p24, p12;
    if (!run_pi(&pb, "spline", T / 24, 3 * T, &p24)) {
        CHECK(0);
        return;
    }
    if (!run_pi(&pb, "spline", T / 12, 3 * T, &p12)) {
        CHECK(0);
        gp_result_free(&p24);
        return;
    }
    gp_mc_opts o;
    gp_mc_opts_default(&o);
    o.model = m;
    o.D = D;
    o.mean[0] = 1.1;
    o.var[0] = o.var[1] = 0.04;
    o.display = (gp_display){50, 36, -1.8, 3.2, -1.8, 1.8};
    o.dt = T / 240;
    o.samples = 100000;
    const double out = 3 * T;
    o.output = &out;
    o.n_output = 1;
    gp_result r;
    gp_error err;
    if (gp_mc_run(&o, NULL, &r, NULL, &err) != GP_OK) {
        fprintf(stderr, "mc: %s\n", err.message);
        CHECK(0);
    } else {
        const gp_frame *f = &r.frames[0], *a = &p24.frames[0], *b = &p12.frames[0];
        const double mc[5] = {f->mean[0], f->mean[1], f->cov[0], f->cov[1], f->cov[2]};
        const double se[5] = {f->mean_se[0], f->mean_se[1], f->cov_se[0], f->cov_se[1],
                              f->cov_se[2]};
        const double pa[5] = {a->mean[0], a->mean[1], a->cov[0], a->cov[1], a->cov[2]};
        const double pc[5] = {b->mean[0], b->mean[1], b->cov[0], b->cov[1], b->cov[2]};
        static const char *const names[5] = {"mean x", "mean v", "var x", "cov xv", "var v"};
        printf("  3 stiffness + 2 te harmonics, 3T: MC 1e5 samples at T/240, spline PI 50 x 36:\n");
        for (int k = 0; k < 5; k++) {
            const double tol = 3.0 * se[k] + fabs(pa[k] - pc[k]);
            printf("    %-6s MC %.6g +- %.2g, PI %.6g (T/24) %.6g (T/12): diff %.2g, tol %.2g\n",
                   names[k], mc[k], se[k], pa[k], pc[k], mc[k] - pa[k], tol);
            CHECK_CLOSE(mc[k], pa[k], tol);
            CHECK(se[k] > 0.0);
        }
        gp_result_free(&r);
    }
    gp_result_free(&p24);
    gp_result_free(&p12);
}

/* ---- (f) asymmetric backlash --------------------------------------------------------------- */

/* Spline PI of C3a with gap.coast = 1.5 from (-0.3, -0.9) at step T/M: the back-contact
 * probability at 3T and the trapezoidal mean back-impact rate over (2T, 3T]. */
static int pi_coast(int M, double *back, double *rate) {
    gp_model m = {.type = GP_MODEL_PIECEWISE, .omega = 0.85, .f0 = 0.4, .f1 = 0.1, .alpha = 0.1,
                  .kappa1 = 1.2, .kappa2 = 0.8, .duty = 0.5};
    m.gap_coast = 1.5;
    const double T = gp_model_period(&m);
    gp_pi_problem pb = {.model = m, .D = two_pi * 0.0009, .x_lo = -2.8, .x_hi = 3.4,
                        .v_lo = -2.6, .v_hi = 2.2, .cells_x = 74, .cells_v = 64, .points = 2,
                        .mean_x = -0.5, .mean_v = -1.1, .var_x = 0.04, .var_v = 0.04};
    gp_pi_opts po;
    gp_pi_opts_default(&po);
    snprintf(po.scheme, sizeof po.scheme, "spline");
    po.dt = T / M;
    double times[64];
    for (int i = 0; i <= M; i++)
        times[i] = 2.0 * T + i * T / M;
    gp_pi_outputs out = {.t0 = 0.0, .t_end = 3.0 * T, .n_times = M + 1, .times = times,
                         .display_nx = 62, .display_nv = 48};
    gp_result r;
    gp_error err;
    if (gp_pi_run(&pb, &po, &out, NULL, &r, NULL, &err) != GP_OK) {
        fprintf(stderr, "pi: %s\n", err.message);
        return 0;
    }
    *rate = 0.0;
    for (int i = 0; i <= M; i++)
        *rate += ((i == 0 || i == M) ? 0.5 : 1.0) / M * r.frames[i].reliability.rate_back_impact;
    *back = r.frames[M].region[GP_REGION_BACK];
    gp_result_free(&r);
    return 1;
}

static void test_coast(void) {
    double b24, r24, b12, r12;
    if (!pi_coast(24, &b24, &r24) || !pi_coast(12, &b12, &r12)) {
        CHECK(0);
        return;
    }
    gp_mc_opts o;
    gp_mc_opts_default(&o);
    o.model = (gp_model){.type = GP_MODEL_PIECEWISE, .omega = 0.85, .f0 = 0.4, .f1 = 0.1,
                         .alpha = 0.1, .kappa1 = 1.2, .kappa2 = 0.8, .duty = 0.5};
    o.model.gap_coast = 1.5;
    const double T = gp_model_period(&o.model);
    o.D = two_pi * 0.0009;
    o.mean[0] = -0.5;
    o.mean[1] = -1.1;
    o.var[0] = o.var[1] = 0.04;
    o.display = (gp_display){62, 48, -2.8, 3.4, -2.6, 2.2};
    o.dt = T / 240;
    o.samples = 100000;
    const double out = 3 * T;
    o.output = &out;
    o.n_output = 1;
    o.reliability = 1;
    o.rate_window = T;
    gp_result r;
    gp_error err;
    if (gp_mc_run(&o, NULL, &r, NULL, &err) != GP_OK) {
        fprintf(stderr, "mc: %s\n", err.message);
        CHECK(0);
        return;
    }
    const gp_frame *f = &r.frames[0];
    const double tb = 4.0 * f->region_se[GP_REGION_BACK] + fabs(b24 - b12);
    const double tr = 4.0 * f->reliability_se.rate_back_impact + fabs(r24 - r12);
    printf("  gap.coast = 1.5: back contact at 3T MC %.5g +- %.2g, PI %.5g (T/24) %.5g (T/12), "
           "tol %.2g\n",
           f->region[GP_REGION_BACK], f->region_se[GP_REGION_BACK], b24, b12, tb);
    printf("  gap.coast = 1.5: back impact rate over (2T, 3T] MC %.5g +- %.2g, PI %.5g (T/24) "
           "%.5g (T/12), tol %.2g\n",
           f->reliability.rate_back_impact, f->reliability_se.rate_back_impact, r24, r12, tr);
    CHECK_CLOSE(f->region[GP_REGION_BACK], b24, tb);
    CHECK_CLOSE(f->reliability.rate_back_impact, r24, tr);
    CHECK(f->region[GP_REGION_BACK] > 0.003 && f->reliability.rate_back_impact > 1e-4);
    gp_result_free(&r);
}

int main(void) {
    test_mc_pi();
    test_coast();
    return gp_test_finish("test_excitation_mc");
}
