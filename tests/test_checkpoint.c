/* Checkpoint and resume (docs/ROBUSTNESS.md): a run stopped by its progress callback hands
 * its state to the snapshot function; that state, written to a checkpoint file and read
 * back, continues the run to a result that is bit for bit the result of a run never
 * stopped. Checked for path integration (closed-form scheme on the piecewise model, whose
 * 12 phase operators are re-planned after the resume; the spline scheme on the rattle
 * model) at several stopping steps (before the first output, between outputs, on an output
 * step, twice in a row), and for Monte Carlo (stopped after some blocks with 2 threads,
 * resumed with 1 and with 2). Also: the file keeps every bit of a snapshot; a checkpoint of
 * another kind, version or case is refused with a message naming what differs; damaged
 * and foreign files are refused; a snapshot that does not fit the run is refused; a
 * failed write keeps the previous checkpoint. */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

#include "gearpi/checkpoint.h"
#include "gearpi/h5.h"
#include "gearpi/mc.h"
#include "gearpi/pi.h"
#include "reference_cases.h"
#include "testutil.h"

static const double two_pi = 6.28318530717958647692;
static char dir[64];

static void path_in_dir(char *buf, size_t n, const char *name) {
    snprintf(buf, n, "%s/%s", dir, name);
}

/* ---- bitwise comparison of results ------------------------------------------------- */

static int same_bits(const double *a, const double *b, size_t n) {
    if (!a || !b)
        return a == b;
    return memcmp(a, b, n * sizeof *a) == 0;
}

static int same_result(const gp_result *a, const gp_result *b) {
    const gp_display *d = &a->display;
    size_t nj = (size_t)d->nx * (size_t)d->nv;
    int ok = !strcmp(a->method, b->method) && !strcmp(a->scheme, b->scheme) &&
             a->n_native == b->n_native && a->n_frames == b->n_frames &&
             a->n_history == b->n_history && d->nx == b->display.nx && d->nv == b->display.nv &&
             a->normalized == b->normalized && a->renormalized == b->renormalized &&
             same_bits(&a->truncation_loss, &b->truncation_loss, 1) && a->samples == b->samples &&
             a->seed == b->seed && same_bits(&a->D, &b->D, 1) && same_bits(&a->dt, &b->dt, 1);
    ok = ok && !strcmp(a->warnings ? a->warnings : "", b->warnings ? b->warnings : "");
    if (!ok)
        return 0;
    ok = same_bits(a->native_x, b->native_x, (size_t)a->n_native) &&
         same_bits(a->native_w, b->native_w, (size_t)a->n_native) &&
         same_bits(a->history_t, b->history_t, (size_t)a->n_history) &&
         same_bits(a->history_mass, b->history_mass, (size_t)a->n_history);
    for (int i = 0; ok && i < a->n_frames; i++) {
        const gp_frame *f = &a->frames[i], *g = &b->frames[i];
        ok = same_bits(&f->t, &g->t, 1) && same_bits(&f->mass, &g->mass, 1) &&
             same_bits(f->mean, g->mean, 2) && same_bits(f->cov, g->cov, 3) &&
             same_bits(f->region, g->region, 3) && same_bits(f->joint, g->joint, nj) &&
             same_bits(f->marginal_x, g->marginal_x, (size_t)d->nx) &&
             same_bits(f->marginal_v, g->marginal_v, (size_t)d->nv) &&
             same_bits(f->native, g->native, (size_t)a->n_native) &&
             same_bits(&f->mass_se, &g->mass_se, 1) && same_bits(f->mean_se, g->mean_se, 2) &&
             same_bits(f->cov_se, g->cov_se, 3) && same_bits(f->joint_se, g->joint_se, nj);
        if (!ok)
            fprintf(stderr, "frame %d differs\n", i);
    }
    return ok;
}

/* ---- path integration ------------------------------------------------------------ */

typedef struct pi_case {
    gp_pi_problem pb;
    gp_pi_opts o;
    gp_pi_outputs out;
    double times[3];
} pi_case;

/* C3a (MODELS.md §2.2) on a coarse grid, closed-form scheme, dt = T/12, 3 periods. */
static void c3a(pi_case *c) {
    memset(c, 0, sizeof *c);
    c->pb = gp_test_c3_problem(0.85, 0.0009, 25, 18);
    gp_pi_opts_default(&c->o);
    strcpy(c->o.scheme, "closed-form");
    double T = two_pi / 0.85;
    c->o.dt = T / 12;
    c->o.threads = 2;
    c->times[0] = T, c->times[1] = 2 * T, c->times[2] = 3 * T;
    c->out.t0 = 0.0, c->out.t_end = 3 * T;
    c->out.n_times = 3, c->out.times = c->times;
    c->out.display_nx = 30, c->out.display_nv = 20;
}

/* C4 (MODELS.md §2.3, s = 0.9) on a coarse grid, spline scheme, dt = T/20, 1.5 periods. */
static void c4(pi_case *c) {
    memset(c, 0, sizeof *c);
    c->pb.model = gp_test_rattle_model(0.05, 0.1, 0.3, 0.9);
    c->pb.D = 0.005;
    c->pb.x_lo = -1, c->pb.x_hi = 1, c->pb.cells_x = 16;
    c->pb.v_lo = -1.5, c->pb.v_hi = 1.5, c->pb.cells_v = 24;
    c->pb.points = 2;
    c->pb.mean_v = 0.5, c->pb.var_x = 0.01, c->pb.var_v = 0.01;
    gp_pi_opts_default(&c->o);
    strcpy(c->o.scheme, "spline");
    c->o.dt = two_pi / 20;
    c->o.threads = 2;
    c->times[0] = 0.5 * two_pi, c->times[1] = two_pi, c->times[2] = 1.5 * two_pi;
    c->out.t0 = 0.0, c->out.t_end = 1.5 * two_pi;
    c->out.n_times = 3, c->out.times = c->times;
    c->out.display_nx = 16, c->out.display_nv = 24;
}

typedef struct stopper {
    long at; /* stop after this step or block */
} stopper;

static int stop_at(void *ctx, long done, long total, double t, double mass) {
    (void)total, (void)t, (void)mass;
    const stopper *s = ctx;
    return done >= s->at;
}

/* The snapshot function of the tests: writes the state to a checkpoint file. */
typedef struct saver {
    const char *path;
    const char *case_text;
    int calls;
    long last; /* steps (PI) or blocks (MC) of the last snapshot */
} saver;

/* Write ck (kind and state set) with this version and v's case text; last: its steps or
 * blocks. */
static gp_status save_checkpoint(saver *v, gp_checkpoint *ck, long last, gp_error *err) {
    strcpy(ck->version, GP_VERSION);
    ck->case_text = (char *)v->case_text;
    v->calls++;
    v->last = last;
    return gp_checkpoint_write(v->path, ck, err);
}

static gp_status save_pi(void *ctx, const void *state, gp_error *err) {
    const gp_pi_snapshot *s = state;
    gp_checkpoint ck;
    memset(&ck, 0, sizeof ck);
    strcpy(ck.kind, "pi");
    ck.pi = *s;
    return save_checkpoint(ctx, &ck, s->steps, err);
}

/* Run c stopped after step `at` (snapshots every `every` steps), then resume from the file,
 * possibly stopping again after step `again` (0: no), and compare with the run never
 * stopped. */
static void pi_resume_case(const pi_case *c, long at, long every, long again, const char *what) {
    char path[128];
    path_in_dir(path, sizeof path, "pi.ckpt");
    unlink(path);
    const char *text = "[model]\ntype = test\n";
    gp_error err;
    gp_result full, part, done;
    gp_pi_stats fs, ds;
    CHECK(gp_pi_run(&c->pb, &c->o, &c->out, NULL, &full, &fs, &err) == GP_OK);

    pi_case s = *c;
    stopper st = {at};
    saver sv = {path, text, 0, -1};
    gp_run_control ck = {{stop_at, &st}, NULL, save_pi, &sv, every, NULL};
    gp_status rc = gp_pi_run(&s.pb, &s.o, &s.out, &ck, &part, NULL, &err);
    CHECK(rc == GP_ERR_INTERRUPTED);
    CHECK(part.n_frames == 0 && part.frames == NULL); /* nothing returned */
    CHECK(sv.last == at);                             /* the state at the stop */
    CHECK(sv.calls == (int)(every > 0 ? (at - 1) / every + 1 : 1));

    long stops = 1;
    if (again > 0) { /* stop the resumed run once more */
        gp_checkpoint f;
        CHECK(gp_checkpoint_read(path, &f, &err) == GP_OK);
        stopper st2 = {again};
        ck.progress.ctx = &st2;
        ck.resume = &f.pi;
        rc = gp_pi_run(&s.pb, &s.o, &s.out, &ck, &part, NULL, &err);
        CHECK(rc == GP_ERR_INTERRUPTED && sv.last == again);
        gp_checkpoint_free(&f);
        stops++;
    }
    gp_checkpoint f;
    CHECK(gp_checkpoint_read(path, &f, &err) == GP_OK);
    CHECK(gp_checkpoint_check(&f, path, "pi", GP_VERSION, text, &err) == GP_OK);
    CHECK(f.pi.steps == (again > 0 ? again : at));
    pi_case r = *c;
    r.o.threads = 1; /* the result does not depend on the threads */
    gp_run_control ck2 = {{NULL, NULL}, NULL, NULL, NULL, 0, &f.pi};
    CHECK(gp_pi_run(&r.pb, &r.o, &r.out, &ck2, &done, &ds, &err) == GP_OK);
    /* the accumulated statistics are carried over as well */
    int same = same_result(&full, &done) && ds.steps == fs.steps &&
               same_bits(&ds.step_loss_max, &fs.step_loss_max, 1) &&
               same_bits(&ds.step_loss_sum, &fs.step_loss_sum, 1) &&
               same_bits(&ds.step_loss_net, &fs.step_loss_net, 1) &&
               same_bits(&ds.renorm_kept, &fs.renorm_kept, 1) && ds.normalized == fs.normalized;
    CHECK(same);
    printf("  %s: stopped %ld time%s (last at step %ld of %ld), resumed: %s\n", what, stops,
           stops > 1 ? "s" : "", f.pi.steps, (long)(full.n_history - 1),
           same ? "bit-identical" : "DIFFERENT");
    gp_checkpoint_free(&f);
    gp_result_free(&full);
    gp_result_free(&done);
    unlink(path);
}

static void test_pi_resume(void) {
    pi_case c;
    c3a(&c); /* 36 steps, outputs after steps 12, 24, 36 */
    pi_resume_case(&c, 5, 0, 0, "closed-form, before the first output");
    pi_resume_case(&c, 12, 4, 0, "closed-form, on an output step, snapshots every 4");
    pi_resume_case(&c, 17, 10, 30, "closed-form, stopped twice");
    c3a(&c);
    c.o.renormalize = 1; /* the renormalisation product is carried over */
    pi_resume_case(&c, 20, 0, 0, "closed-form renormalised");
    c4(&c); /* 30 steps */
    pi_resume_case(&c, 13, 5, 0, "spline on the rattle model");
}

/* A snapshot that does not belong to the run is refused before any step. */
static void test_pi_resume_mismatch(void) {
    pi_case c;
    c3a(&c);
    char path[128];
    path_in_dir(path, sizeof path, "pi.ckpt");
    stopper st = {6};
    pi_case s = c;
    saver sv = {path, "x", 0, -1};
    gp_run_control ck = {{stop_at, &st}, NULL, save_pi, &sv, 0, NULL};
    gp_result r;
    gp_error err;
    CHECK(gp_pi_run(&s.pb, &s.o, &s.out, &ck, &r, NULL, &err) ==
          GP_ERR_INTERRUPTED);
    gp_checkpoint f;
    CHECK(gp_checkpoint_read(path, &f, &err) == GP_OK);
    gp_run_control ck2 = {{NULL, NULL}, NULL, NULL, NULL, 0, &f.pi};
    pi_case other = c;
    other.pb.cells_x = 26; /* another grid */
    CHECK(gp_pi_run(&other.pb, &other.o, &other.out, &ck2, &r, NULL, &err) ==
          GP_ERR_INVALID);
    CHECK(strstr(err.message, "cannot resume") != NULL);
    other = c;
    other.out.display_nx = 31; /* another display grid */
    CHECK(gp_pi_run(&other.pb, &other.o, &other.out, &ck2, &r, NULL, &err) ==
          GP_ERR_INVALID);
    other = c;
    other.times[0] = c.times[0] / 3.0; /* an output already passed that the state lacks */
    other.out.times = other.times;
    CHECK(gp_pi_run(&other.pb, &other.o, &other.out, &ck2, &r, NULL, &err) ==
          GP_ERR_INVALID);
    CHECK(strstr(err.message, "frames") != NULL);
    CHECK(r.n_frames == 0);
    gp_checkpoint_free(&f);
    unlink(path);
}

/* ---- Monte Carlo ----------------------------------------------------------------- */

static void mc_c3a(gp_mc_opts *o, double *out) {
    gp_mc_opts_default(o);
    o->model = gp_test_c3_model(0.85);
    o->D = two_pi * 0.0009;
    o->mean[0] = 1.1, o->var[0] = 0.04, o->var[1] = 0.04;
    o->samples = 20 * GP_MC_BLOCK + 77; /* 21 blocks, the last one short */
    double T = two_pi / 0.85;
    o->dt = T / 100;
    out[0] = T, out[1] = 2 * T;
    o->n_output = 2;
    o->output = out;
    o->display = (gp_display){20, 16, -1.8, 3.2, -1.8, 1.8};
    o->seed = 42;
    o->threads = 2;
}

static gp_status save_mc(void *ctx, const void *state, gp_error *err) {
    const gp_mc_snapshot *s = state;
    gp_checkpoint ck;
    memset(&ck, 0, sizeof ck);
    strcpy(ck.kind, "mc");
    ck.mc = *s;
    return save_checkpoint(ctx, &ck, s->blocks_done, err);
}

/* Run o stopped after block 7 (snapshots every 3 blocks into path, case text "mc case"):
 * part gets what the stopped run returns, f the checkpoint it left; returns the record of
 * its snapshots. */
static saver stop_mc(const gp_mc_opts *o, const char *path, gp_result *part, gp_checkpoint *f) {
    stopper st = {7};
    saver sv = {path, "mc case", 0, -1};
    gp_run_control rc = {{stop_at, &st}, NULL, save_mc, &sv, 3, NULL};
    gp_error err;
    CHECK(gp_mc_run(o, &rc, part, NULL, &err) == GP_ERR_INTERRUPTED);
    CHECK(gp_checkpoint_read(path, f, &err) == GP_OK);
    return sv;
}

static void test_mc_resume(void) {
    char path[128];
    path_in_dir(path, sizeof path, "mc.ckpt");
    double out[2];
    gp_mc_opts o;
    mc_c3a(&o, out);
    gp_error err;
    gp_result full, part, done;
    gp_mc_stats fs, ds;
    CHECK(gp_mc_run(&o, NULL, &full, &fs, &err) == GP_OK);
    for (int threads = 1; threads <= 2; threads++) {
        gp_checkpoint f;
        saver sv = stop_mc(&o, path, &part, &f);
        CHECK(part.n_frames == 0);
        CHECK(sv.calls >= 2 && sv.last >= 7 && sv.last < 21);
        CHECK(gp_checkpoint_check(&f, path, "mc", GP_VERSION, "mc case", &err) == GP_OK);
        long stopped = f.mc.blocks_done;
        gp_mc_opts r = o;
        r.threads = threads;
        gp_run_control from = {{NULL, NULL}, NULL, NULL, NULL, 0, &f.mc};
        CHECK(gp_mc_run(&r, &from, &done, &ds, &err) == GP_OK);
        int same = same_result(&full, &done);
        CHECK(same);
        /* event counts carried over as well */
        CHECK(ds.crossings == fs.crossings && ds.switches == fs.switches &&
              ds.event_steps == fs.event_steps);
        printf("  mc: stopped after %ld of 21 blocks (2 threads), resumed on %d: %s\n", stopped,
               threads, same ? "bit-identical" : "DIFFERENT");
        gp_result_free(&done);
        /* the snapshot must be of this run */
        gp_mc_opts other = o;
        other.samples += GP_MC_BLOCK;
        CHECK(gp_mc_run(&other, &from, &done, NULL, &err) == GP_ERR_INVALID);
        CHECK(strstr(err.message, "cannot resume") != NULL);
        gp_checkpoint_free(&f);
    }
    gp_result_free(&full);
    unlink(path);
}

/* Reliability counts and first passage carried by the checkpoint: a run stopped and resumed
 * gives the same counts, rates, speed densities, period averages, survival and first-passage
 * density, bit for bit (memcmp), as one never stopped; a checkpoint without the counts is
 * refused by a run that counts. The absorbing region x < 0.5 lies in the gap, so that many
 * samples are absorbed (after a separation) within the 2T of the run. */
static int same_reliability(const gp_result *a, const gp_result *b) {
    int same = a->n_frames == b->n_frames && a->has_reliability && b->has_reliability &&
               a->has_period_reliability == b->has_period_reliability &&
               a->n_survival == b->n_survival && a->n_survival > 0;
    for (int i = 0; same && i < a->n_frames; i++) {
        const gp_frame *f = &a->frames[i], *g = &b->frames[i];
        same = !memcmp(&f->reliability, &g->reliability, sizeof f->reliability) &&
               !memcmp(&f->reliability_se, &g->reliability_se, sizeof f->reliability_se) &&
               f->impact_speed && g->impact_speed &&
               !memcmp(f->impact_speed, g->impact_speed, GP_IMPACT_BINS * sizeof(double)) &&
               !memcmp(f->impact_speed_hi, g->impact_speed_hi, GP_IMPACT_BINS * sizeof(double));
    }
    size_t ns = (size_t)a->n_survival * sizeof(double);
    return same &&
           !memcmp(&a->period_reliability, &b->period_reliability,
                   sizeof a->period_reliability) &&
           !memcmp(&a->period_reliability_se, &b->period_reliability_se,
                   sizeof a->period_reliability_se) &&
           !memcmp(a->survival, b->survival, ns) && !memcmp(a->survival_se, b->survival_se, ns) &&
           !memcmp(a->first_passage, b->first_passage, ns) &&
           !memcmp(a->first_passage_se, b->first_passage_se, ns);
}

static void test_mc_resume_reliability(void) {
    char path[128];
    path_in_dir(path, sizeof path, "mcrel.ckpt");
    double out[2];
    gp_mc_opts o;
    mc_c3a(&o, out);
    o.reliability = 1;
    o.absorb = (gp_absorb){1, 1, 0.5};
    o.record_dt = out[0] / 10;
    gp_error err;
    gp_result full, part, done;
    CHECK(gp_mc_run(&o, NULL, &full, NULL, &err) == GP_OK);
    double absorbed = full.n_survival > 0 ? 1.0 - full.survival[full.n_survival - 1] : 0.0;
    CHECK(absorbed > 0.05 && full.period_reliability.rate_separation > 0.0);
    gp_checkpoint f;
    stop_mc(&o, path, &part, &f);
    CHECK(f.mc.n_tally_sums > 0 && f.mc.n_tally_counts > 0);
    gp_mc_opts r = o;
    r.threads = 1;
    gp_run_control from = {{NULL, NULL}, NULL, NULL, NULL, 0, &f.mc};
    CHECK(gp_mc_run(&r, &from, &done, NULL, &err) == GP_OK);
    int same = same_reliability(&full, &done);
    CHECK(same);
    printf("  mc reliability and survival: stopped after %ld of 21 blocks, resumed: %s "
           "(absorbed %.4f by 2T, separations %.4g per unit time over the last period)\n",
           f.mc.blocks_done, same ? "bit-identical" : "DIFFERENT", absorbed,
           full.period_reliability.rate_separation);
    gp_result_free(&done);
    /* a checkpoint without the counts does not resume a run that counts */
    long keep = f.mc.n_tally_sums;
    f.mc.n_tally_sums = 0;
    CHECK(gp_mc_run(&r, &from, &done, NULL, &err) == GP_ERR_INVALID);
    CHECK(strstr(err.message, "reliability counts") != NULL);
    f.mc.n_tally_sums = keep;
    /* nor one with counts a run without them */
    gp_mc_opts plain = o;
    plain.reliability = 0;
    plain.absorb.active = 0;
    CHECK(gp_mc_run(&plain, &from, &done, NULL, &err) == GP_ERR_INVALID);
    gp_checkpoint_free(&f);
    gp_result_free(&full);
    unlink(path);
}

/* ---- the file ------------------------------------------------------------------------ */

static void test_file_round_trip(void) {
    char path[128];
    path_in_dir(path, sizeof path, "rt.ckpt");
    /* MC snapshot with every kind of value */
    long next[3] = {1, 5, 9};
    unsigned long long hist[2 * 2 * 3];
    double sums[2 * 3 * GP_MC_SNAPSHOT_RECORD];
    for (size_t i = 0; i < sizeof hist / sizeof hist[0]; i++)
        hist[i] = (7919ULL * i * i) % 123457ULL; /* counts up to the 123456 samples */
    for (size_t i = 0; i < sizeof sums / sizeof sums[0]; i++)
        sums[i] = (i % 3 == 0) ? -0.0 : 1.0 / (double)(i + 3) * (i % 2 ? 1e300 : 1e-300);
    gp_checkpoint ck;
    memset(&ck, 0, sizeof ck);
    strcpy(ck.kind, "mc");
    strcpy(ck.version, "9.9.9-test");
    ck.case_text = "[model]\nline two\n";
    ck.mc = (gp_mc_snapshot){123456, 2, 3, 3, 2, 8, next, hist, sums,
                             {1, 2, 3, 4, 5, 6, 7, 9000000000L}, 0, NULL, 0, NULL};
    gp_error err;
    CHECK(gp_checkpoint_write(path, &ck, &err) == GP_OK);
    gp_checkpoint b;
    if (gp_checkpoint_read(path, &b, &err) != GP_OK) {
        fprintf(stderr, "%s\n", err.message);
        CHECK(0);
        return;
    }
    CHECK(!strcmp(b.kind, "mc") && !strcmp(b.version, "9.9.9-test") &&
          !strcmp(b.case_text, ck.case_text));
    CHECK(b.mc.samples == 123456 && b.mc.n_output == 2 && b.mc.n_chunks == 3 && b.mc.nx == 3 &&
          b.mc.nv == 2 && b.mc.blocks_done == 8);
    CHECK(memcmp(b.mc.next_block, next, sizeof next) == 0);
    CHECK(memcmp(b.mc.hist, hist, sizeof hist) == 0);
    CHECK(memcmp(b.mc.sums, sums, sizeof sums) == 0); /* every bit, -0.0 included */
    CHECK(memcmp(b.mc.counts, ck.mc.counts, sizeof ck.mc.counts) == 0);

    /* refusals: kind, version, case (the differing line is quoted) */
    CHECK(gp_checkpoint_check(&b, path, "pi", "9.9.9-test", ck.case_text, &err) ==
          GP_ERR_INVALID);
    CHECK(strstr(err.message, "Monte Carlo") && strstr(err.message, "not of path integration"));
    CHECK(gp_checkpoint_check(&b, path, "mc", GP_VERSION, ck.case_text, &err) == GP_ERR_INVALID);
    CHECK(strstr(err.message, "9.9.9-test") && strstr(err.message, GP_VERSION));
    CHECK(gp_checkpoint_check(&b, path, "mc", "9.9.9-test", "[model]\nline 2\n", &err) ==
          GP_ERR_INVALID);
    CHECK(strstr(err.message, "another case") && strstr(err.message, "line 2") &&
          strstr(err.message, "'line two' there"));
    CHECK(gp_checkpoint_check(&b, path, "mc", "9.9.9-test", ck.case_text, &err) == GP_OK);
    gp_checkpoint_free(&b);

    /* a damaged file (cut in half), a file that is not HDF5, a result file, a missing file */
    FILE *f = fopen(path, "rb");
    char buf[1 << 16];
    size_t n = f ? fread(buf, 1, sizeof buf, f) : 0;
    if (f)
        fclose(f);
    CHECK(n > 100 && n < sizeof buf);
    char cut[128];
    path_in_dir(cut, sizeof cut, "cut.ckpt");
    f = fopen(cut, "wb");
    if (f) {
        fwrite(buf, 1, n / 2, f);
        fclose(f);
    }
    CHECK(gp_checkpoint_read(cut, &b, &err) == GP_ERR_IO);
    CHECK(strstr(err.message, cut) != NULL);
    f = fopen(cut, "wb");
    if (f) {
        fputs("[model]\ntype = smooth\n", f);
        fclose(f);
    }
    CHECK(gp_checkpoint_read(cut, &b, &err) == GP_ERR_IO && strstr(err.message, "not an HDF5"));
    gp_result r;
    gp_display d = {2, 2, 0, 1, 0, 1};
    CHECK(gp_result_alloc(&r, &d, 0, 0, 0, &err) == GP_OK);
    strcpy(r.method, "pi");
    r.period = 1.0;
    CHECK(gp_result_write_h5(&r, cut, &err) == GP_OK);
    gp_result_free(&r);
    CHECK(gp_checkpoint_read(cut, &b, &err) == GP_ERR_IO);
    CHECK(strstr(err.message, "format") != NULL);
    unlink(cut);
    CHECK(gp_checkpoint_read(cut, &b, &err) == GP_ERR_IO && strstr(err.message, "No such file"));

    /* a write that fails half-way (file-size limit) keeps the previous checkpoint */
    struct rlimit old;
    getrlimit(RLIMIT_FSIZE, &old);
    signal(SIGXFSZ, SIG_IGN);
    struct rlimit lim = {1024, old.rlim_max};
    CHECK(setrlimit(RLIMIT_FSIZE, &lim) == 0);
    CHECK(gp_checkpoint_write(path, &ck, &err) == GP_ERR_IO);
    setrlimit(RLIMIT_FSIZE, &old);
    CHECK(gp_checkpoint_read(path, &b, &err) == GP_OK && b.mc.blocks_done == 8);
    gp_checkpoint_free(&b);
    char nodir[128];
    path_in_dir(nodir, sizeof nodir, "no/such/dir/x.ckpt");
    CHECK(gp_checkpoint_write(nodir, &ck, &err) == GP_ERR_IO);
    /* an inconsistent snapshot is refused before anything is written */
    ck.mc.next_block = NULL;
    CHECK(gp_checkpoint_write(path, &ck, &err) == GP_ERR_INVALID);
    unlink(path);
    /* no temporaries left behind */
    char cmd[160];
    snprintf(cmd, sizeof cmd, "ls %s | grep -q tmp", dir);
    CHECK(system(cmd) != 0);
}

int main(void) {
    snprintf(dir, sizeof dir, "/tmp/gp_test_checkpoint.XXXXXX");
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        return 1;
    }
    test_pi_resume();
    test_pi_resume_mismatch();
    test_mc_resume();
    test_mc_resume_reliability();
    test_file_round_trip();
    rmdir(dir);
    return gp_test_finish("test_checkpoint");
}
