/* Mass bookkeeping, determinism and argument checks of the path-integration engine on the
 * source case C3a (piecewise model, closed-form scheme, 50 x 36 cells, dt = T/12) over a
 * few periods, where the density stays well inside the box:
 *  - without normalisation the mass changes by exactly the measured truncation/quadrature
 *    loss of the steps (net), hence by at most the sum of their absolute values;
 *  - with normalisation (the default) it stays at its initial value up to what leaves the
 *    box (< 1e-9 here);
 *  - the result (native densities, display densities, mass history) is bit-identical for
 *    1 and 2 threads;
 *  - operators rebuilt every step agree with the planned phases reused every period;
 *  - misuse is refused with a message (T/dt not whole, scheme/model mismatch, unknown
 *    scheme, output time off the step grid). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gearpi/pi.h"
#include "reference_cases.h"
#include "testutil.h"

static const double two_pi = 6.28318530717958647692;

static void c3a(gp_pi_problem *pb, gp_pi_opts *o) {
    *pb = gp_test_c3_problem(0.85, 0.0009, 50, 36);
    gp_pi_opts_default(o);
    strcpy(o->scheme, "closed-form");
    o->dt = two_pi / 0.85 / 12;
}

static void run_steps(gp_pi *pi, int n) {
    gp_error err;
    for (int s = 0; s < n; s++)
        if (gp_pi_step(pi, &err) != GP_OK) {
            fprintf(stderr, "step: %s\n", err.message);
            CHECK(0);
            return;
        }
}

static void test_mass(void) {
    gp_pi_problem pb;
    gp_pi_opts o;
    for (int normalize = 0; normalize <= 1; normalize++) {
        c3a(&pb, &o);
        o.normalize = normalize;
        gp_pi *pi = NULL;
        CHECK(gp_pi_create(&pi, &pb, &o, 0.0, NULL) == GP_OK);
        if (!pi)
            return;
        double m0, m, mean[2], cov[3], reg[3];
        gp_pi_moments(pi, &m0, mean, cov, reg);
        run_steps(pi, 36); /* 3 periods */
        gp_pi_moments(pi, &m, mean, cov, reg);
        gp_pi_stats st;
        gp_pi_get_stats(pi, &st);
        printf("normalize %d: mass %.12f -> %.12f; measured loss net %.3e, sum |.| %.3e, largest "
               "per step %.3e, per source point %.3e; regions %.4f %.4f %.4f\n",
               normalize, m0, m, st.step_loss_net, st.step_loss_sum, st.step_loss_max,
               st.source_loss_max, reg[0], reg[1], reg[2]);
        CHECK(st.normalized == normalize);
        CHECK(st.phases == 12 && st.planned == 12 && st.steps == 36);
        CHECK(st.step_loss_max > 0.0 && st.step_loss_max <= st.step_loss_sum);
        if (!normalize) {
            /* nothing leaves the box: the change is the measured loss (to box exit, < 1e-9) */
            CHECK_CLOSE(m0 - m, st.step_loss_net, 1e-9);
            CHECK(fabs(m - m0) <= st.step_loss_sum + 1e-9);
        } else {
            CHECK_CLOSE(m, m0, 1e-9);
        }
        CHECK_CLOSE(reg[0] + reg[1] + reg[2], m, 1e-12);
        gp_pi_free(pi);
    }
}

static int same(const double *a, const double *b, size_t n) { return !memcmp(a, b, n * sizeof *a); }

static void test_threads(void) {
    gp_pi_problem pb;
    gp_pi_opts o;
    c3a(&pb, &o);
    double T = two_pi / 0.85;
    double times[3] = {0.0, T, 2.5 * T};
    gp_pi_outputs out = {0.0, 3.0 * T, 3, times, 40, 30, {NULL, NULL}};
    gp_result r1, r2;
    gp_pi_stats s1, s2;
    gp_error err;
    o.threads = 1;
    CHECK(gp_pi_run(&pb, &o, &out, NULL, &r1, &s1, &err) == GP_OK);
    o.threads = 2;
    CHECK(gp_pi_run(&pb, &o, &out, NULL, &r2, &s2, &err) == GP_OK);
    CHECK(r1.n_frames == 3 && r2.n_frames == 3);
    CHECK(r1.n_history == 37 && r2.n_history == 37);
    CHECK(r1.n_native == 100 * 72);
    if (r1.n_frames != 3 || r2.n_frames != 3 || r1.n_history != 37 || r2.n_history != 37)
        return;
    CHECK(same(r1.history_mass, r2.history_mass, 37));
    for (int f = 0; f < 3; f++) {
        CHECK(same(r1.frames[f].native, r2.frames[f].native, (size_t)r1.n_native));
        CHECK(same(r1.frames[f].joint, r2.frames[f].joint, 40 * 30));
        CHECK(r1.frames[f].mass == r2.frames[f].mass);
        CHECK_CLOSE(r1.frames[f].t, times[f], 1e-9);
        CHECK(r1.frames[f].mass == r1.history_mass[f == 0 ? 0 : (f == 1 ? 12 : 30)]);
        /* the display marginal integrates to the display density's mass, which differs from
         * the quadrature mass by the interpolation error (a few per cent for this narrow q) */
        double sx = 0.0;
        for (int i = 0; i < 40; i++)
            sx += r1.frames[f].marginal_x[i] * (5.0 / 40);
        CHECK_CLOSE(sx, r1.frames[f].mass, 5e-2);
    }
    CHECK(!strcmp(r1.method, "pi") && !strcmp(r1.scheme, "closed-form"));
    CHECK(r1.normalized == 1 && r1.renormalized == 0);
    CHECK(r1.truncation_loss == s1.step_loss_max && r1.truncation_loss > 0.0);
    CHECK_CLOSE(r1.period, T, 1e-12);
    gp_result_free(&r1);
    gp_result_free(&r2);
}

static void test_per_step(void) {
    gp_pi_problem pb;
    gp_pi_opts o;
    c3a(&pb, &o);
    pb.cells_x = 25, pb.cells_v = 18;
    gp_pi *a = NULL, *b = NULL;
    CHECK(gp_pi_create(&a, &pb, &o, 0.0, NULL) == GP_OK);
    o.per_step = 1;
    CHECK(gp_pi_create(&b, &pb, &o, 0.0, NULL) == GP_OK);
    if (!a || !b) {
        gp_pi_free(a);
        gp_pi_free(b);
        return;
    }
    run_steps(a, 24);
    run_steps(b, 24);
    gp_pi_stats sa, sb;
    gp_pi_get_stats(a, &sa);
    gp_pi_get_stats(b, &sb);
    CHECK(sa.planned == 12 && sb.planned == 24);
    /* the start times differ by rounding (t0 + k dt vs t0 + (k + 12) dt), so do the flows:
     * agreement to the flow tolerance */
    const double *pa = gp_pi_density(a), *pb_ = gp_pi_density(b);
    double worst = 0.0, top = 0.0;
    for (int i = 0; i < gp_pi_n_points(a); i++) {
        worst = fmax(worst, fabs(pa[i] - pb_[i]));
        top = fmax(top, fabs(pa[i]));
    }
    printf("planned phases vs per-step operators: max |difference| %.2e of max density %.3f\n",
           worst, top);
    CHECK(worst <= 1e-6 * top);
    gp_pi_free(a);
    gp_pi_free(b);
}

static void test_misuse(void) {
    gp_pi_problem pb;
    gp_pi_opts o;
    gp_pi *pi = NULL;
    gp_error err;
    c3a(&pb, &o);
    o.dt = two_pi / 0.85 / 12.5;
    CHECK(gp_pi_create(&pi, &pb, &o, 0.0, &err) == GP_ERR_INVALID && !pi);
    CHECK(strstr(err.message, "whole number") != NULL);
    c3a(&pb, &o);
    strcpy(o.scheme, "closure");
    CHECK(gp_pi_create(&pi, &pb, &o, 0.0, &err) == GP_ERR_UNSUPPORTED && !pi);
    strcpy(o.scheme, "no-such-scheme");
    CHECK(gp_pi_create(&pi, &pb, &o, 0.0, &err) == GP_ERR_INVALID && !pi);
    CHECK(strstr(err.message, "no-such-scheme") != NULL);
    c3a(&pb, &o);
    pb.D = 0.0;
    CHECK(gp_pi_create(&pi, &pb, &o, 0.0, &err) == GP_ERR_INVALID && !pi);
    c3a(&pb, &o);
    pb.var_x = 0.0;
    CHECK(gp_pi_create(&pi, &pb, &o, 0.0, &err) == GP_ERR_INVALID && !pi);
    c3a(&pb, &o);
    double T = two_pi / 0.85;
    double times[1] = {T / 24};
    gp_pi_outputs out = {0.0, T, 1, times, 10, 10, {NULL, NULL}};
    gp_result r;
    CHECK(gp_pi_run(&pb, &o, &out, NULL, &r, NULL, &err) == GP_ERR_INVALID);
    CHECK(strstr(err.message, "step grid") != NULL);
    out.n_times = 0;
    out.t_end = T * 1.01;
    CHECK(gp_pi_run(&pb, &o, &out, NULL, &r, NULL, &err) == GP_ERR_INVALID);
}

int main(void) {
    test_mass();
    test_threads();
    test_per_step();
    test_misuse();
    return gp_test_finish("test_pi_mass");
}
