/* Numerical faults and resources (docs/ROBUSTNESS.md), by fault injection:
 *  - a density set to NaN through gp_pi_set_density is refused, naming the point;
 *  - densities that overflow or whose total mass is negative stop the next step with an
 *    error naming the step, the time and the point, and leave the engine where it was;
 *  - a flow that blows up (a softening cubic a3 = -1e100) stops planning with GP_ERR_STEP
 *    naming the step and the start point, for the closure and the spline schemes;
 *  - a Gaussian-closure covariance that is not positive definite (a linear oscillator far
 *    from the origin, where var = E x^2 - (E x)^2 cancels to rounding noise) is an error
 *    naming the step and the point;
 *  - gp_pi_run returns no result on any of these;
 *  - Monte Carlo: samples whose state stops being finite (a3 = -1e100) are an error naming
 *    the lowest such sample, the step and the state before it (checked against the known
 *    start state of a zero-variance initial density), with any thread count;
 *  - warnings: mass lost beyond the threshold (reported at the first step of the history
 *    where it is exceeded, found independently here; kept in the result file), on either
 *    side of the threshold; a
 *    renormalised run's loss; a step too long for the stiffness, the damping or the
 *    excitation, just above and just below each limit;
 *  - resources: gp_pi_estimate's operator entries within a factor of 2 of those built by
 *    the four schemes, its point count and steps exact; gp_mc_estimate's work exact, its
 *    memory at least what the histograms hold; both refuse what the runs refuse. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "gearpi/h5.h"
#include "gearpi/mc.h"
#include "gearpi/pi.h"
#include "testutil.h"

static const double two_pi = 6.28318530717958647692;

static void c3a(gp_pi_problem *pb, gp_pi_opts *o) {
    memset(pb, 0, sizeof *pb);
    gp_model *m = &pb->model;
    m->type = GP_MODEL_PIECEWISE;
    m->alpha = 0.1, m->f0 = 0.4, m->f1 = 0.1, m->omega = 0.85;
    m->kappa1 = 1.2, m->kappa2 = 0.8, m->duty = 0.5;
    pb->D = two_pi * 0.0009;
    pb->x_lo = -1.8, pb->x_hi = 3.2, pb->cells_x = 25;
    pb->v_lo = -1.8, pb->v_hi = 1.8, pb->cells_v = 18;
    pb->points = 2;
    pb->mean_x = 1.1, pb->var_x = 0.04, pb->var_v = 0.04;
    gp_pi_opts_default(o);
    strcpy(o->scheme, "closed-form");
    o->dt = two_pi / 0.85 / 12;
}

/* C2 (MODELS.md §2.1) with the source's coefficients, closure scheme, dt = T/4. */
static void c2(gp_pi_problem *pb, gp_pi_opts *o) {
    memset(pb, 0, sizeof *pb);
    gp_model *m = &pb->model;
    m->type = GP_MODEL_SMOOTH;
    m->zeta = 0.05, m->eps = 0.065, m->omega = 1.1, m->f0 = 0.15, m->f1 = 0.1;
    m->a0 = 0.9076, m->a1 = 1.096, m->a3 = -0.2035;
    pb->D = 0.0036;
    pb->x_lo = -1.8, pb->x_hi = 0.29, pb->cells_x = 12;
    pb->v_lo = -1.2, pb->v_hi = 1.4, pb->cells_v = 12;
    pb->points = 2;
    pb->mean_x = -0.9, pb->var_x = 0.02, pb->var_v = 0.02;
    gp_pi_opts_default(o);
    strcpy(o->scheme, "closure");
    o->dt = two_pi / 1.1 / 4;
}

static int has(const char *s, const char *part) { return s && strstr(s, part) != NULL; }

/* ---- densities ------------------------------------------------------------------------ */

static void test_density_faults(void) {
    gp_pi_problem pb;
    gp_pi_opts o;
    c3a(&pb, &o);
    gp_pi *pi = NULL;
    gp_error err;
    CHECK(gp_pi_create(&pi, &pb, &o, 0.0, &err) == GP_OK);
    if (!pi)
        return;
    int n = gp_pi_n_points(pi);
    double *p = malloc((size_t)n * sizeof *p);
    memcpy(p, gp_pi_density(pi), (size_t)n * sizeof *p);

    /* NaN through set_density: refused, naming the point and its coordinates */
    double keep = p[37];
    p[37] = NAN;
    CHECK(gp_pi_set_density(pi, p, &err) == GP_ERR_INVALID);
    char want[96];
    snprintf(want, sizeof want, "density value 37 (x = %.10g, v = %.10g)", gp_pi_points_x(pi)[37],
             gp_pi_points_v(pi)[37]);
    CHECK(has(err.message, want));
    p[37] = INFINITY;
    CHECK(gp_pi_set_density(pi, p, &err) == GP_ERR_INVALID);
    p[37] = keep;
    CHECK(gp_pi_density(pi)[37] == keep); /* the refused density was not taken */

    /* values so large that the step overflows */
    for (int i = 0; i < n; i++)
        p[i] = DBL_MAX;
    CHECK(gp_pi_set_density(pi, p, &err) == GP_OK);
    CHECK(gp_pi_step(pi, &err) == GP_ERR_NUMERIC);
    CHECK(has(err.message, "step 1 (t = 0 ->") && has(err.message, "at point") &&
          (has(err.message, "infinite") || has(err.message, "overflows")));
    printf("  overflow: %s\n", err.message);
    CHECK(gp_pi_steps(pi) == 0); /* the failed step was not taken */

    /* a total mass that is negative */
    for (int i = 0; i < n; i++)
        p[i] = -1.0;
    CHECK(gp_pi_set_density(pi, p, &err) == GP_OK);
    CHECK(gp_pi_step(pi, &err) == GP_ERR_NUMERIC);
    CHECK(has(err.message, "step 1") && has(err.message, "negative") &&
          has(err.message, "at point"));
    printf("  negative mass: %s\n", err.message);
    /* a new engine steps; a fault after some steps names that step and its time */
    gp_pi_free(pi);
    CHECK(gp_pi_create(&pi, &pb, &o, 0.0, &err) == GP_OK);
    CHECK(gp_pi_step(pi, &err) == GP_OK && gp_pi_steps(pi) == 1);
    CHECK(gp_pi_step(pi, &err) == GP_OK);
    CHECK(gp_pi_set_density(pi, p, &err) == GP_OK);
    CHECK(gp_pi_step(pi, &err) == GP_ERR_NUMERIC);
    snprintf(want, sizeof want, "step 3 (t = %.10g -> %.10g)", 2 * o.dt, 3 * o.dt);
    CHECK(has(err.message, want));
    gp_pi_free(pi);
    free(p);
}

/* A run that fails leaves no result. */
static void expect_run_fails(const gp_pi_problem *pb, const gp_pi_opts *o, gp_status want,
                             const char *const *parts, const char *what) {
    double T = gp_model_period(&pb->model), times[1] = {T};
    gp_pi_outputs out = {0.0, T, 1, times, 8, 8, {NULL, NULL}};
    gp_result r;
    gp_error err;
    gp_error_clear(&err);
    gp_status st = gp_pi_run(pb, o, &out, NULL, &r, NULL, &err);
    CHECK(st == want);
    CHECK(r.n_frames == 0 && r.frames == NULL && r.n_history == 0);
    for (int i = 0; parts[i]; i++)
        if (!has(err.message, parts[i])) {
            fprintf(stderr, "%s: '%s' not in: %s\n", what, parts[i], err.message);
            CHECK(0);
        }
    printf("  %s: %s\n", what, err.message);
}

static void test_transition_faults(void) {
    gp_pi_problem pb;
    gp_pi_opts o;
    /* a flow that blows up in finite time: the integrator cannot complete the step */
    c2(&pb, &o);
    pb.model.a3 = -1e100;
    const char *closure[] = {"step 1 (t = 0 ->", "planning", "from (x, v) = (", NULL};
    expect_run_fails(&pb, &o, GP_ERR_STEP, closure, "closure, blow-up");
    strcpy(o.scheme, "spline");
    const char *spline[] = {"step 1 (t = 0 ->", "planning", "node (", NULL};
    expect_run_fails(&pb, &o, GP_ERR_STEP, spline, "spline, blow-up");

    /* a covariance that is not positive definite: E x^2 - (E x)^2 at x ~ 1e7 */
    c2(&pb, &o);
    pb.model.a0 = 0.0, pb.model.a3 = 0.0, pb.model.eps = 0.0;
    pb.x_lo = 1e7 - 1.0, pb.x_hi = 1e7 + 1.0, pb.cells_x = 8;
    pb.v_lo = -1.0, pb.v_hi = 1.0, pb.cells_v = 8;
    pb.mean_x = 1e7;
    const char *pd[] = {"step 1 (t = 0 ->", "not positive definite", "from (x, v) = (", NULL};
    expect_run_fails(&pb, &o, GP_ERR_NUMERIC, pd, "closure, covariance");
}

/* ---- Monte Carlo ---------------------------------------------------------------------- */

static void test_mc_faults(void) {
    gp_mc_opts o;
    gp_mc_opts_default(&o);
    o.model.type = GP_MODEL_SMOOTH;
    o.model.zeta = 0.05, o.model.omega = 1.1, o.model.a1 = 1.0, o.model.a3 = -1e100;
    o.D = 0.0036;
    o.mean[0] = 0.5, o.mean[1] = 0.0; /* zero variances: every sample starts at (0.5, 0) */
    o.samples = 3000;
    double T = two_pi / 1.1, out[1] = {T};
    o.dt = T / 100;
    o.n_output = 1, o.output = out;
    o.display = (gp_display){8, 8, -2, 2, -2, 2};
    for (int threads = 1; threads <= 2; threads++) {
        o.threads = threads;
        gp_result r;
        gp_error err;
        gp_status st = gp_mc_run(&o, NULL, &r, NULL, &err);
        CHECK(st == GP_ERR_NUMERIC);
        CHECK(r.n_frames == 0 && r.frames == NULL);
        CHECK(has(err.message, "not finite after step 1 (t = 0 ->"));
        CHECK(has(err.message, "from (0.5, 0)"));
        if (threads == 1)
            CHECK(has(err.message, "sample 0 "));
        printf("  mc, %d thread%s: %s\n", threads, threads > 1 ? "s" : "", err.message);
    }
    /* the same model with a3 = -0.2 runs */
    o.model.a3 = -0.2;
    o.samples = 500;
    gp_result r;
    gp_error err;
    CHECK(gp_mc_run(&o, NULL, &r, NULL, &err) == GP_OK);
    gp_result_free(&r);
}

/* ---- warnings ------------------------------------------------------------------------- */

static gp_status run(const gp_pi_problem *pb, const gp_pi_opts *o, int periods, gp_result *r,
                     gp_pi_stats *st) {
    double T = gp_model_period(&pb->model), times[1] = {periods * T};
    gp_pi_outputs out = {0.0, periods * T, 1, times, 8, 8, {NULL, NULL}};
    gp_error err;
    gp_status s = gp_pi_run(pb, o, &out, NULL, r, st, &err);
    if (s != GP_OK)
        fprintf(stderr, "run: %s\n", err.message);
    return s;
}

static void test_mass_warning(void) {
    gp_pi_problem pb;
    gp_pi_opts o;
    c3a(&pb, &o);
    pb.x_hi = 1.6, pb.cells_x = 17; /* the density swings beyond x = 1.6: mass leaves */
    gp_result r;
    CHECK(run(&pb, &o, 2, &r, NULL) == GP_OK);
    /* the loss and its first exceedance, from the history itself */
    double m0 = r.history_mass[0], lost = 0.0, thr = 0.01;
    int first = -1;
    for (int i = 0; i < r.n_history; i++) {
        lost = fmax(lost, m0 - r.history_mass[i]);
        if (first < 0 && m0 - r.history_mass[i] > thr)
            first = i;
    }
    CHECK(lost > 0.05 && first > 0);
    printf("  mass lost from the box %.3g, exceeds %.2g first at step %d (t = %.6g)\n", lost, thr,
           first, r.history_t[first]);
    double first_loss = m0 - r.history_mass[first], first_t = r.history_t[first];
    gp_result_free(&r);
    o.mass_warning = thr;
    CHECK(run(&pb, &o, 2, &r, NULL) == GP_OK);
    char want[160];
    snprintf(want, sizeof want, "fell by %.3g (from %.9f to %.9f) by t = %.6g", first_loss, m0,
             m0 - first_loss, first_t);
    CHECK(has(r.warnings, "mass lost") && has(r.warnings, want));
    if (!has(r.warnings, want))
        fprintf(stderr, "want '%s' in: %s\n", want, r.warnings ? r.warnings : "(none)");
    /* the warnings are kept in the result file (attribute "warnings") */
    char path[] = "/tmp/gp_test_faults_XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    if (fd >= 0)
        close(fd);
    gp_error err;
    gp_result back;
    CHECK(gp_result_write_h5(&r, path, &err) == GP_OK);
    CHECK(gp_result_read_h5(path, &back, &err) == GP_OK);
    CHECK(back.warnings && r.warnings && !strcmp(back.warnings, r.warnings));
    gp_result_free(&back);
    unlink(path);
    gp_result_free(&r);
    o.mass_warning = lost * 1.001; /* just above the largest loss: no warning */
    CHECK(run(&pb, &o, 2, &r, NULL) == GP_OK);
    CHECK(!has(r.warnings, "mass lost"));
    gp_result_free(&r);
    o.mass_warning = lost * 0.999; /* just below it */
    CHECK(run(&pb, &o, 2, &r, NULL) == GP_OK);
    CHECK(has(r.warnings, "mass lost"));
    gp_result_free(&r);

    /* renormalised: the history stays at 1, the loss is in the product of the steps */
    o.renormalize = 1;
    o.mass_warning = thr;
    gp_pi_stats st;
    CHECK(run(&pb, &o, 2, &r, &st) == GP_OK);
    CHECK(fabs(r.history_mass[r.n_history - 1] - 1.0) < 1e-12);
    CHECK(st.renorm_kept < 1.0 - thr);
    CHECK(has(r.warnings, "renormalisation"));
    printf("  renormalised: kept %.6f\n", st.renorm_kept);
    gp_result_free(&r);

    /* the same case in a box that holds the density: no warning */
    c3a(&pb, &o);
    CHECK(run(&pb, &o, 2, &r, NULL) == GP_OK);
    CHECK(!has(r.warnings, "mass"));
    gp_result_free(&r);
}

static void test_step_warning(void) {
    gp_pi_problem pb;
    gp_pi_opts o;
    c3a(&pb, &o);
    /* omega_n = sqrt(1.2); dt = T/M with M steps: omega_n dt = sqrt(1.2) T / M */
    double T = two_pi / 0.85, wn = sqrt(1.2);
    int m_above = (int)floor(wn * T), m_below = m_above + 1; /* 8 and 9 */
    CHECK(wn * T / m_above > 1.0 && wn * T / m_below < 1.0);
    gp_result r;
    o.dt = T / m_above;
    CHECK(run(&pb, &o, 1, &r, NULL) == GP_OK);
    CHECK(has(r.warnings, "step too long") && has(r.warnings, "natural oscillation"));
    gp_result_free(&r);
    o.dt = T / m_below;
    CHECK(run(&pb, &o, 1, &r, NULL) == GP_OK);
    CHECK(!has(r.warnings, "step too long"));
    gp_result_free(&r);
    /* damping: alpha dt > 1 */
    pb.model.alpha = 1.05 * m_below / T;
    CHECK(run(&pb, &o, 1, &r, NULL) == GP_OK);
    CHECK(has(r.warnings, "damping"));
    gp_result_free(&r);
    pb.model.alpha = 0.95 * m_below / T;
    CHECK(run(&pb, &o, 1, &r, NULL) == GP_OK);
    CHECK(!has(r.warnings, "damping"));
    gp_result_free(&r);
    /* excitation: fewer than 2 pi steps a period; the rattle model has no stiffness and
     * little damping, so only this limit applies: T/6 is above it, T/7 below */
    memset(&pb, 0, sizeof pb);
    pb.model.type = GP_MODEL_RATTLE;
    pb.model.alpha = 0.05, pb.model.f0 = 0.1, pb.model.f1 = 0.3, pb.model.omega = 1.0;
    pb.model.restitution = 0.9;
    pb.D = 0.005;
    pb.x_lo = -1, pb.x_hi = 1, pb.cells_x = 10;
    pb.v_lo = -1.5, pb.v_hi = 1.5, pb.cells_v = 15;
    pb.points = 2;
    pb.mean_v = 0.5, pb.var_x = 0.01, pb.var_v = 0.01;
    gp_pi_opts_default(&o);
    strcpy(o.scheme, "spline");
    o.dt = two_pi / 6;
    CHECK(run(&pb, &o, 1, &r, NULL) == GP_OK);
    CHECK(has(r.warnings, "6 steps per excitation period"));
    CHECK(!has(r.warnings, "natural") && !has(r.warnings, "damping"));
    gp_result_free(&r);
    o.dt = two_pi / 7;
    CHECK(run(&pb, &o, 1, &r, NULL) == GP_OK);
    CHECK(!has(r.warnings, "step too long"));
    gp_result_free(&r);
    /* C2's step T/4 is 1.54 radians of its fastest oscillation (sqrt((1 + eps) a1)) */
    c2(&pb, &o);
    CHECK(run(&pb, &o, 1, &r, NULL) == GP_OK);
    CHECK(has(r.warnings, "1.54 radians") && has(r.warnings, "4 steps per excitation period"));
    printf("  C2: %s\n", r.warnings ? r.warnings : "(no warnings)");
    gp_result_free(&r);
}

/* ---- resources ------------------------------------------------------------------------ */

static void estimate_vs_built(const gp_pi_problem *pb, const gp_pi_opts *o, const char *what) {
    double T = gp_model_period(&pb->model), times[1] = {o->dt};
    gp_pi_outputs out = {0.0, o->dt, 1, times, 8, 8, {NULL, NULL}};
    gp_pi_resources e;
    gp_error err;
    CHECK(gp_pi_estimate(pb, o, &out, &e, &err) == GP_OK);
    gp_result r;
    gp_pi_stats st;
    CHECK(gp_pi_run(pb, o, &out, NULL, &r, &st, &err) == GP_OK);
    CHECK(e.points == r.n_native && e.steps == 1);
    CHECK(st.planned == 1);
    double ratio = e.nnz_phase / (double)st.nnz;
    CHECK(ratio > 0.5 && ratio < 2.0);
    CHECK(e.phases == (int)llround(T / o->dt));
    printf("  %s: estimated %.4g entries a phase, built %ld (ratio %.2f)\n", what, e.nnz_phase,
           st.nnz, ratio);
    gp_result_free(&r);
}

static void test_estimates(void) {
    gp_pi_problem pb;
    gp_pi_opts o;
    c3a(&pb, &o);
    pb.cells_x = 50, pb.cells_v = 36;
    estimate_vs_built(&pb, &o, "closed-form, C3a 50 x 36");
    strcpy(o.scheme, "spline");
    estimate_vs_built(&pb, &o, "spline, C3a 50 x 36");
    pb.D = 0.0009; /* the D = r reading: a narrower q */
    estimate_vs_built(&pb, &o, "spline, C3a with D = r");
    strcpy(o.scheme, "closed-form");
    estimate_vs_built(&pb, &o, "closed-form, C3a with D = r");
    c2(&pb, &o);
    pb.cells_x = 32, pb.cells_v = 35;
    estimate_vs_built(&pb, &o, "closure, C2 32 x 35");
    strcpy(o.scheme, "spline");
    estimate_vs_built(&pb, &o, "spline, C2 32 x 35");
    /* C4 (rattle), degenerate and spline */
    memset(&pb, 0, sizeof pb);
    pb.model.type = GP_MODEL_RATTLE;
    pb.model.alpha = 0.05, pb.model.f0 = 0.1, pb.model.f1 = 0.3, pb.model.omega = 1.0;
    pb.model.restitution = 0.9;
    pb.D = 0.005;
    pb.x_lo = -1, pb.x_hi = 1, pb.cells_x = 40;
    pb.v_lo = -1.5, pb.v_hi = 1.5, pb.cells_v = 60;
    pb.points = 2;
    pb.mean_v = 0.5, pb.var_x = 0.01, pb.var_v = 0.01;
    gp_pi_opts_default(&o);
    strcpy(o.scheme, "degenerate");
    o.dt = two_pi / 50;
    estimate_vs_built(&pb, &o, "degenerate, C4 40 x 60");
    strcpy(o.scheme, "spline");
    estimate_vs_built(&pb, &o, "spline, C4 40 x 60");

    /* what the run refuses, the estimate refuses */
    c3a(&pb, &o);
    double T = two_pi / 0.85, times[1] = {T};
    gp_pi_outputs out = {0.0, T, 1, times, 8, 8, {NULL, NULL}};
    gp_pi_resources e;
    gp_error err;
    o.dt = T / 12.5;
    CHECK(gp_pi_estimate(&pb, &o, &out, &e, &err) == GP_ERR_INVALID && has(err.message, "whole"));
    o.dt = T / 12;
    times[0] = T / 24; /* off the step grid */
    CHECK(gp_pi_estimate(&pb, &o, &out, &e, &err) == GP_ERR_INVALID && has(err.message, "grid"));
    times[0] = T;
    strcpy(o.scheme, "nonesuch");
    CHECK(gp_pi_estimate(&pb, &o, &out, &e, &err) == GP_ERR_INVALID);
    /* a grid far too large for any machine is estimated, not allocated */
    c3a(&pb, &o);
    strcpy(o.scheme, "spline");
    pb.cells_x = pb.cells_v = 40000;
    CHECK(gp_pi_estimate(&pb, &o, &out, &e, &err) == GP_OK);
    CHECK(e.points == 40001L * 40001L && e.bytes > 1e12);
    printf("  40000 x 40000 cells, spline: %.3g bytes estimated\n", e.bytes);

    /* Monte Carlo: the work exactly, the memory at least the histograms */
    gp_mc_opts mo;
    gp_mc_opts_default(&mo);
    mo.model = pb.model;
    mo.D = 0.005;
    mo.samples = 5 * GP_MC_BLOCK + 1;
    double mt[3] = {T, 2 * T, 3 * T};
    mo.dt = T / 100;
    mo.n_output = 3, mo.output = mt;
    mo.display = (gp_display){100, 72, -1.8, 3.2, -1.8, 1.8};
    mo.coarsen = 2;
    mo.threads = 1;
    gp_mc_resources me;
    CHECK(gp_mc_estimate(&mo, NULL, &me, &err) == GP_OK);
    CHECK(me.blocks == 6 && me.chunks == 6 && me.threads == 1 && me.steps == 300);
    CHECK(me.sample_steps == (double)mo.samples * 300.0 && me.normals == 4.0 * me.sample_steps);
    CHECK(me.bytes >= 3.0 * 100 * 72 * 8 * 3); /* counts, joint and its errors of 3 outputs */
    mo.dt = 0.0;
    CHECK(gp_mc_estimate(&mo, NULL, &me, &err) == GP_ERR_INVALID);
}

int main(void) {
    test_density_faults();
    test_transition_faults();
    test_mc_faults();
    test_mass_warning();
    test_step_warning();
    test_estimates();
    return gp_test_finish("test_faults");
}
