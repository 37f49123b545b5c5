/* gearpi mc: Monte Carlo simulation of a case (MODELS.md §4), written as HDF5
 * (docs/FORMAT.md). A client of mc.h: maps the case to the engine's plain options, checks
 * the estimated memory against the host's before starting (--dry-run prints the estimate
 * and stops), writes checkpoints of the finished blocks (--checkpoint, and on SIGINT or
 * SIGTERM) and continues from them (--resume), shows a progress line on a terminal, prints
 * a summary. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli/checkpointer.h"
#include "cli/cli.h"
#include "cli/commands.h"
#include "cli/nd_commands.h"
#include "cli/progress.h"
#include "cli/resources.h"
#include "cli/run_command.h"
#include "gearpi/case.h"
#include "gearpi/checkpoint.h"
#include "gearpi/h5.h"
#include "gearpi/mc.h"

#define CMD "mc"

static void usage(FILE *out) {
    fprintf(out,
            "usage: gearpi mc CASE -o RESULT.h5 [--set SECTION.KEY=VALUE]... [--threads N]\n"
            "                 [--checkpoint FILE [--checkpoint-every K]] [--resume FILE]\n"
            "                 [--max-memory SIZE] [--dry-run] [--units U]\n"
            "\n"
            "Simulates [mc] samples independent sample paths of the case's stochastic model\n"
            "from the [initial] Gaussian (truncated to the gap for the rattle model) with the\n"
            "step [mc] dt, and writes at each [time] output the histogram of the samples as a\n"
            "density on the display grid over the [grid] box, its marginals, the mean and\n"
            "covariance of the samples in the box, the masses in the box and in the regions\n"
            "x < -1, |x| <= 1, x > 1 -- each with its standard error -- to RESULT.h5\n"
            "(written atomically: a temporary, then renamed), with the samples, seed and dt.\n"
            "\n"
            "The scheme: the simplified order-2 weak Taylor scheme for additive noise with\n"
            "one Gaussian increment per step; its deterministic part is exact on the linear\n"
            "pieces (piecewise, rattle) and RK4 for the cubic model. Contact crossings\n"
            "(|x| = 1) and impacts are located inside the step on the Hermite interpolant,\n"
            "the Wiener increment being split there by the Brownian bridge; impacts reverse\n"
            "the velocity, v+ = -s v-; chatter sticks to the wall until the force at rest\n"
            "points into the gap; stiffness switches between steps are split at the switch.\n"
            "Output times must lie on the step grid [time] start + k dt (e.g. dt = T/1000).\n"
            "\n"
            "Reliability: the crossings of x = +1 (separations, re-contacts), of x = -1\n"
            "(back-side impacts) and the wall impacts (rattle) are counted per sample in the\n"
            "window (t - W, t] of every output t, W = [mc] rate_window (default T/100, short\n"
            "enough to give the instantaneous rate), and over the last whole period: rates, mean impact speeds and speed\n"
            "densities with per-sample standard errors (docs/RELIABILITY.md). With\n"
            "[reliability] absorb (e.g. x<-1) a sample entering the region is absorbed: the\n"
            "survival and the first-passage density every [time] dt. A checkpoint holds the\n"
            "counts: a resumed run gives the same numbers as one never stopped.\n"
            "\n"
            "Random numbers: Philox4x32-10 keyed by [mc] seed with counter (step, sample):\n"
            "the same seed gives the same result, bit for bit, with any number of threads.\n"
            "\n"
            "options:\n"
            "  -o, --out FILE   the result (HDF5)\n"
            "      --set S.K=V  override a case key (repeatable), e.g. --set mc.samples=100000\n"
            "                   --set mc.seed=2 --set mc.dt=T/2000 --set noise.D=0.01\n"
            "      --threads N  OpenMP threads (default: all); the result does not depend on it\n"
            "      --checkpoint FILE\n"
            "                   write the statistics of the finished blocks to FILE every K\n"
            "                   blocks and when stopped by SIGINT or SIGTERM; FILE is removed\n"
            "                   when the result has been written\n"
            "      --checkpoint-every K\n"
            "                   blocks of %d samples between checkpoints (default 16)\n"
            GP_CLI_RUN_RESUME_HELP
            GP_CLI_RUN_UNITS_HELP
            "      --dry-run    print the estimated memory and work (samples, steps,\n"
            "                   sample-steps) and exit without computing or writing\n"
            "  -q, --quiet      no summary\n"
            "  -h, --help       this text\n"
            "\n"
            "On a terminal a progress line shows the blocks of %d samples done and the time\n"
            "left. The summary (stderr) gives the wall time and the speed, the events met\n"
            "(contact crossings, impacts, sticking), and at the last output the mass in box,\n"
            "the mean and covariance with their standard errors and the region masses.\n"
            "A sample whose state stops being finite ends the run with an error naming the\n"
            "sample, the step and its state; nothing is written. Exit status: 0, 1 on an\n"
            "error, 2 on bad usage, 128 + the signal when stopped by SIGINT or SIGTERM.\n"
            "Example: gearpi mc examples/c3a.ini -o c3a-mc.h5 --set mc.samples=100000\n",
            GP_MC_BLOCK, GP_MC_BLOCK);
    gp_cli_nd_usage(out, "mc");
}

static void summary(const gp_case *cs, const gp_mc_opts *o, const gp_result *r,
                    const gp_mc_stats *s, const char *outpath, int physical) {
    const double T = r->period;
    fprintf(stderr,
            "gearpi " CMD ": %s, %s model, %ld samples, %ld steps of dt = %.6g (T/%.6g), "
            "seed %llu, D = %.6g (%s = %.6g given)\n",
            cs->name, gp_model_type_name(o->model.type), o->samples,
            (long)llround(s->sample_steps / (double)o->samples), o->dt, T / o->dt,
            (unsigned long long)o->seed, r->D, r->noise_given, r->noise_given_value);
    fprintf(stderr, "  wall %.2f s on %d thread%s: %.3g sample-steps/s; event steps %.3g%%\n",
            r->wall_seconds, s->threads, s->threads == 1 ? "" : "s",
            r->wall_seconds > 0 ? s->sample_steps / r->wall_seconds : NAN,
            s->sample_steps > 0 ? 100.0 * (double)s->event_steps / s->sample_steps : 0.0);
    if (gp_model_info_at((int)o->model.type)->switch_times) /* contact and switches */
        fprintf(stderr, "  contact crossings %ld, steps split at a stiffness switch %ld\n",
                s->crossings, s->switches);
    if (gp_model_impact(&o->model) & GP_MODEL_WALLS)
        fprintf(stderr, "  impacts %ld, chatter ended by sticking %ld, releases %ld\n", s->impacts,
                s->sticks, s->releases);
    if (s->capped)
        fprintf(stderr, "  steps with more than %d events (capped) %ld\n", GP_MC_EVENT_CAP,
                s->capped);
    if (s->escaped)
        fprintf(stderr, "  samples escaped (|x| or |v| > %.3g) %ld (%.3g%%)\n", o->escape,
                s->escaped, 100.0 * (double)s->escaped / (double)o->samples);
    if (r->n_frames > 0) {
        const gp_frame *f = &r->frames[r->n_frames - 1];
        fprintf(stderr, "  at t = %.6gT: mass in box %.6f +- %.2g\n", f->t / T, f->mass,
                f->mass_se);
        fprintf(stderr, "    mean  x %.6g +- %.2g   v %.6g +- %.2g\n", f->mean[0], f->mean_se[0],
                f->mean[1], f->mean_se[1]);
        fprintf(stderr, "    cov   var_x %.6g +- %.2g   cov_xv %.6g +- %.2g   var_v %.6g +- %.2g\n",
                f->cov[0], f->cov_se[0], f->cov[1], f->cov_se[1], f->cov[2], f->cov_se[2]);
        fprintf(stderr, "    regions  x < -1 %.6f   |x| <= 1 %.6f   x > 1 %.6f\n",
                f->region[GP_REGION_BACK], f->region[GP_REGION_SEPARATED],
                f->region[GP_REGION_DRIVE]);
    }
    gp_cli_print_reliability(stderr, r, cs->model.type, physical);
    fprintf(stderr, "  wrote %s\n", outpath);
}

/* The checkpoint writer handed to the run (run.h; ctx: a gp_cli_checkpointer, state: a
 * gp_mc_snapshot). */
static gp_status write_checkpoint(void *ctx, const void *state, gp_error *err) {
    (void)err;
    const gp_mc_snapshot *s = state;
    gp_checkpoint ck;
    memset(&ck, 0, sizeof ck);
    snprintf(ck.kind, sizeof ck.kind, "mc");
    ck.mc = *s;
    return gp_cli_checkpointer_write(ctx, &ck, s->blocks_done);
}

static void print_estimate(const gp_case *cs, const gp_mc_opts *o, const gp_mc_resources *e,
                           double limit, const char *what) {
    char a[32], b[32], c[32], d[32];
    fprintf(stderr,
            "gearpi " CMD ": dry run of %s: %ld samples in %ld blocks of %d (%d chunks, %d "
            "thread%s), %ld steps of dt = %.6g (T/%.6g)\n",
            cs->name, o->samples, e->blocks, GP_MC_BLOCK, e->chunks, e->threads,
            e->threads == 1 ? "" : "s", e->steps, o->dt, gp_model_period(&o->model) / o->dt);
    fprintf(stderr, "  work: %.3g sample-steps, %.3g normal variates\n", e->sample_steps,
            e->normals);
    fprintf(stderr,
            "  memory: histograms %s, threads %s, frames %s: about %s; limit %s: %s\n",
            gp_cli_bytes(e->histogram_bytes, a, sizeof a),
            gp_cli_bytes(e->thread_bytes, b, sizeof b), gp_cli_bytes(e->result_bytes, c, sizeof c),
            gp_cli_bytes(e->bytes, d, sizeof d), what,
            limit > 0 && e->bytes > limit ? "would be refused" : "fits");
}

int gp_cmd_mc(int argc, char **argv) {
    gp_cli_run_args a = {0};
    gp_case cs;
    int started = gp_cli_run_start(CMD, argc, argv, usage, NULL, NULL, &a, &cs);
    if (started >= 0)
        return started;
    if (gp_case_is_nd(&cs)) { /* a d-dimensional model (nd_mc.c) */
        int status = gp_cli_nd_mc(&a, &cs);
        gp_case_free(&cs);
        return status;
    }
    const char *outpath = a.outpath, *ckpath = a.ckpath, *resume = a.resume;
    gp_mc_opts o;
    gp_case_mc_setup(&cs, &o);
    o.threads = (int)a.threads;
    const double period = gp_model_period(&cs.model);
    gp_error err;
    gp_error_clear(&err);
    gp_cli_checkpointer cp;
    gp_cli_checkpointer_init(&cp, CMD, ckpath, cs.text);
    gp_run_control rc;
    memset(&rc, 0, sizeof rc);
    if (ckpath) { /* the checkpoint holds the reliability counts and survival too (mc.h) */
        rc.checkpoint = write_checkpoint;
        rc.checkpoint_ctx = &cp;
        rc.checkpoint_every = a.every ? a.every : 16;
    }

    gp_mc_resources est;
    if (gp_mc_estimate(&o, &rc, &est, &err) != GP_OK) {
        gp_case_free(&cs);
        return gp_cli_fail(CMD, &err);
    }
    char what[128];
    double limit = gp_cli_memory_limit(a.max_memory, what, sizeof what);
    if (a.dry) {
        print_estimate(&cs, &o, &est, limit, what);
        gp_case_free(&cs);
        return 0;
    }
    if (limit > 0 && est.bytes > limit) {
        char a[32], b[32];
        fprintf(stderr,
                "gearpi " CMD ": the run needs about %s (histograms of %d outputs x %d x %d bins: "
                "%s), more than %s; use fewer output times or a smaller display grid "
                "([display] nx, nv) (--dry-run shows the estimate)\n",
                gp_cli_bytes(est.bytes, a, sizeof a), o.n_output, o.display.nx, o.display.nv,
                gp_cli_bytes(est.histogram_bytes + est.result_bytes, b, sizeof b), what);
        gp_case_free(&cs);
        return 1;
    }

    gp_checkpoint ck;
    if (gp_cli_run_resume(CMD, resume, "mc", cs.text, &ck)) {
        gp_case_free(&cs);
        return 1;
    }
    if (resume)
        rc.resume = &ck.mc;

    gp_cli_progress prog;
    gp_cli_run_begin(&prog, CMD, period, &rc);
    gp_result r;
    gp_mc_stats stats;
    gp_status st = gp_mc_run(&o, &rc, &r, &stats, &err);
    gp_checkpoint_free(&ck);
    int ended =
        gp_cli_run_end(&prog, &cp, "checkpoint of %ld blocks", st, &err, &r.wall_seconds);
    if (ended) {
        gp_case_free(&cs);
        return ended;
    }
    if (gp_cli_write_result(CMD, &r, &cs, outpath, ckpath)) {
        gp_result_free(&r);
        gp_case_free(&cs);
        return 1;
    }
    if (!a.quiet)
        summary(&cs, &o, &r, &stats, outpath, a.physical);
    gp_result_free(&r);
    gp_case_free(&cs);
    return 0;
}
