/* Reproducibility and bookkeeping of the Monte Carlo engine: the same seed gives a
 * bit-identical result with 1, 2 and 3 threads (piecewise, rattle and smooth models, with
 * events, sticking and escapes); another seed gives another result; the statistics of a
 * run agree with those computed here, independently, from the sample states of
 * gp_mc_paths (histogram counts exactly, moments and their standard errors to roundoff);
 * progress reporting and interruption; option checking. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/mc.h"
#include "reference_cases.h"
#include "testutil.h"

static int same_doubles(const double *a, const double *b, size_t n) {
    return (n == 0) || (a && b && memcmp(a, b, n * sizeof *a) == 0);
}

static int same_result(const gp_result *a, const gp_result *b) {
    if (a->n_frames != b->n_frames || a->n_history != b->n_history)
        return 0;
    const size_t nj = (size_t)a->display.nx * (size_t)a->display.nv;
    for (int i = 0; i < a->n_frames; i++) {
        const gp_frame *f = &a->frames[i], *g = &b->frames[i];
        if (memcmp(&f->t, &g->t, sizeof f->t) || memcmp(&f->mass, &g->mass, sizeof f->mass) ||
            memcmp(f->mean, g->mean, sizeof f->mean) || memcmp(f->cov, g->cov, sizeof f->cov) ||
            memcmp(f->region, g->region, sizeof f->region) ||
            memcmp(&f->mass_se, &g->mass_se, sizeof f->mass_se) ||
            memcmp(f->mean_se, g->mean_se, sizeof f->mean_se) ||
            memcmp(f->cov_se, g->cov_se, sizeof f->cov_se) ||
            memcmp(f->region_se, g->region_se, sizeof f->region_se))
            return 0;
        if (!same_doubles(f->joint, g->joint, nj) || !same_doubles(f->joint_se, g->joint_se, nj) ||
            !same_doubles(f->marginal_x, g->marginal_x, (size_t)a->display.nx) ||
            !same_doubles(f->marginal_v, g->marginal_v, (size_t)a->display.nv) ||
            !same_doubles(f->marginal_x_se, g->marginal_x_se, (size_t)a->display.nx) ||
            !same_doubles(f->marginal_v_se, g->marginal_v_se, (size_t)a->display.nv))
            return 0;
    }
    return same_doubles(a->history_mass, b->history_mass, (size_t)a->n_history);
}

static void c3a(gp_mc_opts *o) {
    gp_mc_opts_default(o);
    o->model = gp_test_c3_model(0.85);
    o->D = 2.0 * 3.14159265358979323846 * 0.0009;
    o->mean[0] = 1.1;
    o->var[0] = 0.04;
    o->var[1] = 0.04;
    o->display = (gp_display){50, 36, -1.8, 3.2, -1.8, 1.8};
    o->dt = gp_model_period(&o->model) / 1000.0;
}

static void c4(gp_mc_opts *o) {
    gp_mc_opts_default(o);
    /* f0 0.25 presses on the upper wall most of the time (D = 0: sticking) */
    o->model = gp_test_rattle_model(0.05, 0.25, 0.3, 0.5);
    o->D = 0.005;
    o->mean[1] = 0.5;
    o->var[0] = 0.01;
    o->var[1] = 0.01;
    o->display = (gp_display){40, 30, -1.0, 1.0, -1.5, 1.5};
    o->dt = gp_model_period(&o->model) / 500.0;
}

static void c2(gp_mc_opts *o) {
    gp_mc_opts_default(o);
    o->model.type = GP_MODEL_SMOOTH;
    o->model.zeta = 0.05;
    o->model.eps = 0.065;
    o->model.omega = 1.1;
    o->model.f0 = 0.15;
    o->model.f1 = 0.1;
    o->model.a0 = 0.9076;
    o->model.a1 = 1.096;
    o->model.a3 = -0.2035;
    o->D = 0.09 * 0.09; /* stronger than C2: samples escape over the saddle */
    o->mean[0] = -0.9;
    o->var[0] = 0.02;
    o->var[1] = 0.02;
    o->display = (gp_display){32, 35, -1.8, 0.29, -1.2, 1.4};
    o->dt = gp_model_period(&o->model) / 500.0;
}

static void check_threads(const char *label, gp_mc_opts *o, double t1, double t2) {
    double out[3] = {0.0, t1, t2};
    o->output = out;
    o->n_output = 3;
    gp_result r[3];
    gp_mc_stats st[3];
    gp_error err;
    for (int k = 0; k < 3; k++) {
        o->threads = k + 1;
        gp_status s = gp_mc_run(o, NULL, &r[k], &st[k], &err);
        CHECK(s == GP_OK);
        if (s != GP_OK) {
            fprintf(stderr, "%s: %s\n", label, err.message);
            return;
        }
    }
    printf("%s: %ld samples, threads used %d %d %d; event steps %ld, crossings %ld, impacts %ld, "
           "sticks %ld, escaped %ld; mass at the end %.6f\n",
           label, o->samples, st[0].threads, st[1].threads, st[2].threads, st[0].event_steps,
           st[0].crossings, st[0].impacts, st[0].sticks, st[0].escaped, r[0].frames[2].mass);
    CHECK(st[1].threads == 2 && st[2].threads == 3);
    CHECK(same_result(&r[0], &r[1]));
    CHECK(same_result(&r[0], &r[2]));
    CHECK(st[0].event_steps == st[1].event_steps && st[0].impacts == st[2].impacts &&
          st[0].crossings == st[2].crossings && st[0].escaped == st[1].escaped);
    /* another seed: another sample of the same distribution */
    o->seed += 1;
    o->threads = 2;
    gp_result other;
    gp_status s = gp_mc_run(o, NULL, &other, NULL, &err);
    CHECK(s == GP_OK);
    if (s == GP_OK) {
        CHECK(!same_result(&r[0], &other));
        gp_result_free(&other);
    }
    o->seed -= 1;
    for (int k = 0; k < 3; k++)
        gp_result_free(&r[k]);
}

/* The statistics of a run against those of the states of every sample. */
static void check_against_paths(gp_mc_opts *o, double t1) {
    double out[2] = {0.5 * t1, t1};
    o->output = out;
    o->n_output = 2;
    o->threads = 2;
    const long N = o->samples;
    gp_state *s = malloc((size_t)N * 2 * sizeof *s);
    gp_result r;
    gp_error err;
    CHECK(s != NULL);
    if (!s)
        return;
    gp_status st1 = gp_mc_run(o, NULL, &r, NULL, &err);
    gp_status st2 = gp_mc_paths(o, 0, N, s, NULL, &err);
    CHECK(st1 == GP_OK && st2 == GP_OK);
    if (st1 != GP_OK || st2 != GP_OK) {
        free(s);
        return;
    }
    const gp_display *d = &o->display;
    const double hx = (d->x_hi - d->x_lo) / d->nx, hv = (d->v_hi - d->v_lo) / d->nv;
    long *count = calloc((size_t)d->nx * d->nv, sizeof *count);
    for (int k = 0; k < 2; k++) {
        const gp_frame *f = &r.frames[k];
        memset(count, 0, (size_t)d->nx * d->nv * sizeof *count);
        long n = 0, reg[3] = {0, 0, 0};
        long double sx = 0, sv = 0;
        for (long i = 0; i < N; i++) {
            const double x = s[i * 2 + k].x, v = s[i * 2 + k].v;
            if (!(x >= d->x_lo && x <= d->x_hi && v >= d->v_lo && v <= d->v_hi))
                continue;
            n++;
            reg[x < -1.0 ? 0 : (x > 1.0 ? 2 : 1)]++;
            int ix = (int)floor((x - d->x_lo) / hx), iv = (int)floor((v - d->v_lo) / hv);
            ix = ix < d->nx ? ix : d->nx - 1;
            iv = iv < d->nv ? iv : d->nv - 1;
            count[iv * d->nx + ix]++;
            sx += x;
            sv += v;
        }
        const long double mx = sx / n, mv = sv / n;
        long double cxx = 0, cxv = 0, cvv = 0, m4x = 0, m22 = 0, m4v = 0;
        for (long i = 0; i < N; i++) {
            const double x = s[i * 2 + k].x, v = s[i * 2 + k].v;
            if (!(x >= d->x_lo && x <= d->x_hi && v >= d->v_lo && v <= d->v_hi))
                continue;
            const long double dx = x - mx, dv = v - mv;
            cxx += dx * dx;
            cxv += dx * dv;
            cvv += dv * dv;
            m4x += dx * dx * dx * dx;
            m22 += dx * dx * dv * dv;
            m4v += dv * dv * dv * dv;
        }
        long bad_bins = 0;
        for (int b = 0; b < d->nx * d->nv; b++)
            if (llround(f->joint[b] * hx * hv * N) != count[b])
                bad_bins++;
        CHECK(bad_bins == 0);
        CHECK(f->mass == (double)n / N);
        for (int q = 0; q < 3; q++)
            CHECK(f->region[q] == (double)reg[q] / N);
        const double rel = 1e-11;
        CHECK_CLOSE(f->mean[0], (double)mx, rel * fabs((double)mx) + 1e-14);
        CHECK_CLOSE(f->mean[1], (double)mv, rel * fabs((double)mv) + 1e-14);
        CHECK_CLOSE(f->cov[0], (double)(cxx / (n - 1)), rel * (double)(cxx / n));
        CHECK_CLOSE(f->cov[1], (double)(cxv / (n - 1)), rel * sqrt((double)(cxx * cvv)) / n);
        CHECK_CLOSE(f->cov[2], (double)(cvv / (n - 1)), rel * (double)(cvv / n));
        const double se_x = sqrt((double)(cxx / n) / n);
        CHECK_CLOSE(f->mean_se[0], se_x, 1e-9 * se_x);
        const double m2x = (double)(cxx / n), m2v = (double)(cvv / n), m11 = (double)(cxv / n);
        const double se_cxx = sqrt(((double)(m4x / n) - m2x * m2x) / n);
        const double se_cxv = sqrt(((double)(m22 / n) - m11 * m11) / n);
        const double se_cvv = sqrt(((double)(m4v / n) - m2v * m2v) / n);
        CHECK_CLOSE(f->cov_se[0], se_cxx, 1e-8 * se_cxx);
        CHECK_CLOSE(f->cov_se[1], se_cxv, 1e-8 * se_cxv);
        CHECK_CLOSE(f->cov_se[2], se_cvv, 1e-8 * se_cvv);
        printf("t = %.3f: run and paths agree: mass %.5f, %d bins, mean (%.6f, %.6f), var x %.6f\n",
               f->t, f->mass, d->nx * d->nv, f->mean[0], f->mean[1], f->cov[0]);
    }
    free(count);
    free(s);
    gp_result_free(&r);
}

typedef struct {
    long calls, last_done, last_total, stop_at;
    int monotone;
} progress_log;

static int on_progress(void *ctx, long done, long total, double t, double mass) {
    (void)t;
    (void)mass;
    progress_log *p = ctx;
    if (done < p->last_done)
        p->monotone = 0;
    p->calls++;
    p->last_done = done;
    p->last_total = total;
    return p->stop_at > 0 && done >= p->stop_at;
}

static void check_progress_and_interrupt(void) {
    gp_mc_opts o;
    c3a(&o);
    o.samples = 8 * GP_MC_BLOCK;
    double out[1] = {gp_model_period(&o.model) / 4.0};
    out[0] = 250 * o.dt;
    o.output = out;
    o.n_output = 1;
    o.threads = 1;
    progress_log log = {0, 0, 0, 0, 1};
    gp_run_control rc = {{on_progress, &log}, NULL, NULL, NULL, 0, NULL};
    gp_result r;
    gp_error err;
    CHECK(gp_mc_run(&o, &rc, &r, NULL, &err) == GP_OK);
    CHECK(log.calls >= 8 && log.monotone && log.last_done == 8 && log.last_total == 8);
    gp_result_free(&r);
    progress_log stop = {0, 0, 0, 3, 1};
    rc.progress = (gp_progress){on_progress, &stop};
    gp_status s = gp_mc_run(&o, &rc, &r, NULL, &err);
    CHECK(s == GP_ERR_INTERRUPTED);
    CHECK(r.frames == NULL && r.n_frames == 0);
    CHECK(stop.last_done == 3);
    /* the interrupt flag stops the run as progress does, after the block that saw it */
    volatile sig_atomic_t flag = 1;
    progress_log flagged = {0, 0, 0, 0, 1};
    gp_run_control ic = {{on_progress, &flagged}, &flag, NULL, NULL, 0, NULL};
    CHECK(gp_mc_run(&o, &ic, &r, NULL, &err) == GP_ERR_INTERRUPTED);
    CHECK(flagged.last_done == 1 && r.n_frames == 0);
    printf("progress: %ld calls; interrupted after %ld blocks: %s\n", log.calls, stop.last_done,
           err.message);
}

static void expect_invalid(const char *what, const gp_mc_opts *o) {
    gp_result r;
    gp_error err;
    gp_error_clear(&err);
    gp_status s = gp_mc_run(o, NULL, &r, NULL, &err);
    CHECK(s == GP_ERR_INVALID);
    CHECK(err.message[0] != '\0');
    CHECK(r.frames == NULL);
    printf("refused (%s): %s\n", what, err.message);
}

static void check_invalid(void) {
    gp_mc_opts o;
    c3a(&o);
    o.samples = 100;
    double out[2] = {10 * o.dt, 20 * o.dt};
    o.output = out;
    o.n_output = 2;
    gp_result r;
    gp_error err;
    CHECK(gp_mc_run(&o, NULL, &r, NULL, &err) == GP_OK);
    gp_result_free(&r);
    gp_mc_opts b = o;
    double off[2] = {10 * o.dt, 20.5 * o.dt};
    b.output = off;
    expect_invalid("output off the step grid", &b);
    double desc[2] = {20 * o.dt, 10 * o.dt};
    b = o;
    b.output = desc;
    expect_invalid("outputs not ascending", &b);
    b = o;
    b.D = -1.0;
    expect_invalid("negative D", &b);
    b = o;
    b.samples = 0;
    expect_invalid("no samples", &b);
    b = o;
    b.dt = 0.6 * gp_model_period(&o.model);
    double one[1] = {b.dt};
    b.output = one;
    b.n_output = 1;
    expect_invalid("step longer than a stiffness phase", &b);
    b = o;
    b.escape = 2.0;
    expect_invalid("escape bound inside the box", &b);
    b = o;
    b.model.alpha = -0.1;
    expect_invalid("negative damping", &b);
    gp_mc_opts c;
    c4(&c);
    c.mean[0] = 1.5;
    double o4[1] = {10 * c.dt};
    c.output = o4;
    c.n_output = 1;
    expect_invalid("rattle mean outside the gap", &c);
}

int main(void) {
    gp_mc_opts o;
    c3a(&o);
    o.samples = 5 * GP_MC_BLOCK + 77;
    const double T3 = gp_model_period(&o.model);
    check_threads("piecewise C3a", &o, 1.5 * T3, 3.0 * T3);
    check_against_paths(&o, 2.0 * T3);

    c4(&o);
    o.samples = 4 * GP_MC_BLOCK + 5;
    const double T4 = gp_model_period(&o.model);
    check_threads("rattle pressed on a wall", &o, 1.0 * T4, 2.0 * T4);
    check_against_paths(&o, 2.0 * T4);

    c2(&o);
    o.samples = 3 * GP_MC_BLOCK + 1;
    const double T2 = gp_model_period(&o.model);
    check_threads("smooth C2 with escapes", &o, 5.0 * T2, 10.0 * T2);

    check_progress_and_interrupt();
    check_invalid();
    return gp_test_finish("test_mc_determinism");
}
