/* gearpi pi: evolve the probability density of a case by path integration (MODELS.md §3) and
 * write the result as HDF5 (docs/FORMAT.md). A client of pi.h: maps the case to the
 * engine's plain options, checks the estimated memory against the host's before starting
 * (--dry-run prints the estimate and stops), writes checkpoints (--checkpoint, and on
 * SIGINT/SIGTERM) and continues from them (--resume), shows a progress line on a
 * terminal, prints the run's warnings and a summary. */
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/checkpointer.h"
#include "cli/cli.h"
#include "cli/commands.h"
#include "cli/nd_commands.h"
#include "cli/pi_steady.h"
#include "cli/progress.h"
#include "cli/resources.h"
#include "cli/run_command.h"
#include "gearpi/case.h"
#include "gearpi/checkpoint.h"
#include "gearpi/h5.h"
#include "gearpi/pi.h"

#define CMD "pi"

/* The registered schemes, name and summary wrapped after column 80 (pi.h's registry). */
static void print_schemes(FILE *out) {
    enum { INDENT = 15, WIDTH = 84 };
    for (int i = 0; i < gp_pi_scheme_count(); i++) {
        const gp_pi_scheme_info *s = gp_pi_scheme_at(i);
        int col = fprintf(out, "  %-*s", INDENT - 3, s->name);
        col += fprintf(out, " ");
        for (const char *w = s->summary; *w;) {
            size_t len = strcspn(w, " ");
            if (col > INDENT && col + (int)len > WIDTH) {
                col = fprintf(out, "\n%*s", INDENT, "") - 1;
            } else if (col > INDENT) {
                col += fprintf(out, " ");
            }
            col += fprintf(out, "%.*s", (int)len, w);
            w += len;
            w += strspn(w, " ");
        }
        fprintf(out, "\n");
    }
}

static void usage(FILE *out) {
    fprintf(out,
            "usage: gearpi pi CASE -o RESULT.h5 [--set SECTION.KEY=VALUE]... [--threads N]\n"
            "                 [--checkpoint FILE [--checkpoint-every K]] [--resume FILE]\n"
            "                 [--max-memory SIZE] [--dry-run] [--steady] [--units U]\n"
            "\n"
            "Evolves the joint density p(x, v, t) of the case's model from the [initial]\n"
            "Gaussian by path integration, p_n(X) = sum_j q(X | X_j) w_j p_{n-1}(X_j), over the\n"
            "[grid] box, from [time] start to end in steps of dt, and writes the density at\n"
            "each [time] output to RESULT.h5 (written atomically: a temporary, then renamed).\n"
            "\n"
            "schemes ([pi] scheme):\n");
    print_schemes(out);
    fprintf(out,
            "The source schemes (MODELS.md 3.1-3.3) keep the density on [grid] points x points\n"
            "Gauss-Legendre points per cell.\n"
            "For a periodic model T/dt must be a whole number: one operator is built per\n"
            "phase of the period and reused every period.\n"
            "\n"
            "[pi] keys: normalize = 1 (default for the source schemes) rescales q(. | X_j) so\n"
            "that its quadrature mass on the grid pattern is 1 (the degenerate scheme: its\n"
            "conservative form; mass that leaves the box is still lost); truncation = 6 keeps q within 6 standard deviations; renormalize = 1\n"
            "rescales the density to mass 1 after every step (off by default). All three are\n"
            "recorded in the result, with the mass in box after every step and the largest\n"
            "mass one step of the unnormalised q drops (truncation_loss). mass_warning = 1e-3:\n"
            "warn when the mass in box has fallen by more than this since the start.\n"
            "\n"
            "Reliability (docs/RELIABILITY.md): every output time gets the probabilities of\n"
            "drive contact, separation and back contact, the rates of separation, re-contact\n"
            "and back impact by Rice's formula (rattle: the impacts at each wall) with the mean\n"
            "impact speed and its density, and the same averaged over the last period; the\n"
            "summary prints them as a table. [reliability] absorb = x<-1 (or x>LEVEL) makes\n"
            "that region absorbing: the result then holds the survival probability and the\n"
            "first-passage-time density after every step (gearpi export --what survival).\n"
            "\n"
            "Faults stop the run with an error naming the step, the time and the point (a\n"
            "density that is not finite, a negative total mass, a transition that cannot be\n"
            "computed); nothing is written. Warnings (mass lost beyond mass_warning, mass\n"
            "above 1, a step dt longer than 1 radian of the fastest natural oscillation, than\n"
            "the damping time or than T/(2 pi)) go to stderr and into the result's 'warnings'.\n"
            "\n"
            "options:\n"
            "  -o, --out FILE   the result (HDF5)\n"
            "      --set S.K=V  override a case key (repeatable), e.g. --set grid.x=-1.8,3.2,100\n"
            "      --threads N  OpenMP threads (default: all); the result does not depend on it\n"
            "      --checkpoint FILE\n"
            "                   write the state (density, step, frames done, mass history) to\n"
            "                   FILE every K steps and when stopped by SIGINT or SIGTERM; FILE\n"
            "                   is removed when the result has been written\n"
            "      --checkpoint-every K\n"
            "                   steps between checkpoints (default: one period, T/dt steps)\n"
            GP_CLI_RUN_RESUME_HELP
            GP_CLI_RUN_UNITS_HELP
            "      --dry-run    print the estimated memory and work (points, steps, operator\n"
            "                   entries, multiply-adds) and exit without computing or writing\n"
            "      --steady     start from the periodic steady state instead of the [initial]\n"
            "                   Gaussian: the density that repeats every period T, at the phase\n"
            "                   of [time] start, as the eigenvector for the largest eigenvalue\n"
            "                   lambda_1 (1 less what leaves the box) of the one-period operator\n"
            "                   P: Anderson acceleration of the scheme's own periods (a Krylov\n"
            "                   method; ARPACK for the spectrum and as the fall-back;\n"
            "                   docs/STEADY.md); the frames are then steady densities at their\n"
            "                   phases. Without --set time.end or time.output the run covers\n"
            "                   one period from the start, with\n"
            "                   outputs at 0, T/4, T/2, 3T/4 and T after it. Prints lambda_1,\n"
            "                   |lambda_2|, the gap 1 - |lambda_2|/|lambda_1| (stepping converges\n"
            "                   like |lambda_2|^k), the residual ||P p - lambda_1 p||_1 and what\n"
            "                   stepping would need; falls back to stepping when the gap is below\n"
            "                   1e-3 (a nearly coexisting solution); lambda_2 near -1 means a\n"
            "                   response that nearly repeats only every 2T. The result records\n"
            "                   it (attributes steady_*). d > 2 (C5, C6): Anderson acceleration\n"
            "                   of the d-dimensional engine's period map, then stepping; prints\n"
            "                   the periods, the residual, the depth, the memory and the time\n"
            "                   (docs/TRAINS.md, \"Periodic steady state\"). gearpi export\n"
            "                   --what steady prints what the solve found. With --checkpoint\n"
            "                   the run after the solve is checkpointed as any run, and with\n"
            "                   d > 2 the solve too: every period (--checkpoint-every K: every\n"
            "                   K steps, rounded up to whole periods) the iterate, the period\n"
            "                   counts and the Anderson history if its 2 depth + 2 densities fit\n"
            "                   in 256 MiB (examples/c6.ini at depth 30: 233 MiB, kept; C5: 604\n"
            "                   MiB, dropped); --resume with --steady goes on from either.\n"
            "                   Resumed with the history the solve\n"
            "                   repeats the bits of one never stopped; without it the\n"
            "                   acceleration starts afresh from the iterate (a few more periods,\n"
            "                   the same target residual). The 2-D solve (seconds) is not\n"
            "                   checkpointed: a stop during it keeps nothing\n"
            "  -q, --quiet      no summary (warnings are still printed)\n"
            "  -h, --help       this text\n"
            "\n"
            "On a terminal a progress line shows the step, the time in periods, the mass in\n"
            "the box and the time left. The summary (stderr) gives the wall time, the final\n"
            "mass, and the mean and covariance at the last output time. Exit status: 0, 1 on\n"
            "an error, 2 on bad usage, 128 + the signal when stopped by SIGINT or SIGTERM.\n"
            "Example: gearpi pi examples/c3a.ini -o c3a.h5 --set grid.x=-1.8,3.2,100\n"
            "         --checkpoint c3a.ckpt      (after Ctrl-C: the same with --resume c3a.ckpt)\n");
    gp_cli_nd_usage(out, "pi");
}

/* Fill the engine's inputs from a case. */
static void from_case(const gp_case *c, gp_pi_problem *pb, gp_pi_opts *o, gp_pi_outputs *out) {
    gp_case_pi_setup(c, pb, o);
    gp_case_pi_outputs(c, out);
}

/* What the checkpoint writer needs: the writer, and the steady-state solve (NULL without
 * --steady), whose findings go into the checkpoint so that a resumed run carries them. */
typedef struct checkpoint_ctx {
    gp_cli_checkpointer *cp;
    const gp_cli_steady *steady;
} checkpoint_ctx;

/* The checkpoint writer handed to the run (run.h; ctx: a checkpoint_ctx, state: a
 * gp_pi_snapshot). */
static gp_status write_checkpoint(void *ctx, const void *state, gp_error *err) {
    (void)err;
    const checkpoint_ctx *c = ctx;
    const gp_pi_snapshot *s = state;
    gp_checkpoint ck;
    memset(&ck, 0, sizeof ck);
    snprintf(ck.kind, sizeof ck.kind, "pi");
    ck.pi = *s;
    if (c->steady && c->steady->ran)
        gp_steady_start_fill(c->steady, &ck.pi.result.steady);
    return gp_cli_checkpointer_write(c->cp, &ck, s->steps);
}

/* Wall seconds per step of the scheme itself, measured now on this machine: the best
 * of up to 32 steps (at most about 0.2 s) after one that plans its phase; NAN if the engine
 * cannot be made. For the schemes with no stored operator, whose work is in the steps. */
static double step_cost(const gp_pi_problem *pb, const gp_pi_opts *o) {
    gp_pi *pi = NULL;
    gp_error err;
    if (gp_pi_create(&pi, pb, o, 0.0, &err) != GP_OK || gp_pi_step(pi, &err) != GP_OK) {
        gp_pi_free(pi);
        return NAN;
    }
    double best = INFINITY, start = gp_cli_wall_time();
    for (int k = 0; k < 32 && gp_cli_wall_time() - start < 0.2; k++) {
        double w0 = gp_cli_wall_time();
        if (gp_pi_step(pi, &err) != GP_OK)
            break;
        double w = gp_cli_wall_time() - w0;
        best = w < best ? w : best;
    }
    gp_pi_free(pi);
    return isfinite(best) ? best : NAN;
}

static void print_estimate(const gp_case *cs, const gp_pi_problem *pb, const gp_pi_opts *o,
                           const gp_pi_resources *e, double limit, const char *what) {
    char a[32], b[32], c[32];
    const double period = gp_model_period(&cs->model);
    fprintf(stderr,
            "gearpi " CMD ": dry run of %s: scheme %s, %ld native points (%d x %d cells), %ld "
            "steps of dt = %.6g (T/%.6g)\n",
            cs->name, o->scheme, e->points, pb->cells_x, pb->cells_v, e->steps, o->dt,
            period / o->dt);
    fprintf(stderr,
            "  operators: %d kept x %.3g entries (estimated) = %.3g entries: %s\n"
            "  frames and mass history: %s\n",
            e->phases, e->nnz_phase, e->nnz, gp_cli_bytes(e->operator_bytes, a, sizeof a),
            gp_cli_bytes(e->result_bytes, b, sizeof b));
    fprintf(stderr, "  memory: about %s; limit %s: %s\n", gp_cli_bytes(e->bytes, c, sizeof c),
            what, limit > 0 && e->bytes > limit ? "would be refused" : "fits");
    if (e->node_passes > 0) { /* no stored operator: passes over the nodes */
        double step = step_cost(pb, o);
        fprintf(stderr, "  work: %ld steps x %.3g passes x %ld nodes = %.3g node-passes; "
                "measured %.3g us per step (%.3g ns per node and pass) here: about %.3g s\n",
                e->steps, e->passes_per_step, e->points, e->node_passes, step * 1e6,
                step / (e->passes_per_step * (double)e->points) * 1e9, step * (double)e->steps);
        return;
    }
    fprintf(stderr, "  work: %ld steps x %.3g entries = %.3g multiply-adds, after planning %d "
            "operators\n", e->steps, e->nnz_phase, e->multiply_adds, e->phases);
}

/* Refuse a run that does not fit; returns nonzero (after the message) if refused. */
static int refuse_memory(const gp_pi_problem *pb, const gp_pi_resources *e, double limit,
                         const char *what) {
    if (!(limit > 0) || e->bytes <= limit)
        return 0;
    char a[32], b[32], c[32];
    fprintf(stderr,
            "gearpi " CMD ": the run needs about %s (operators %s: %d x %.3g entries; frames "
            "%s), more than %s; ",
            gp_cli_bytes(e->bytes, a, sizeof a), gp_cli_bytes(e->operator_bytes, b, sizeof b),
            e->phases, e->nnz_phase, gp_cli_bytes(e->result_bytes, c, sizeof c), what);
    if (e->operator_bytes >= e->result_bytes)
        fprintf(stderr,
                "use fewer cells (now %d x %d: the entries grow with their square), a smaller "
                "truncation, per-step operators (one kept instead of %d), or run on a larger "
                "machine (--dry-run shows the estimate)\n",
                pb->cells_x, pb->cells_v, e->phases);
    else
        fprintf(stderr, "use fewer output times or a smaller display grid ([display] nx, nv), "
                        "or fewer cells (--dry-run shows the estimate)\n");
    return 1;
}

int gp_cmd_pi(int argc, char **argv) {
    gp_cli_run_args a = {0};
    int steady = 0;
    gp_case cs;
    int started = gp_cli_run_start(CMD, argc, argv, usage, "steady", &steady, &a, &cs);
    if (started >= 0)
        return started;
    if (gp_case_is_nd(&cs)) { /* the d-dimensional engine (nd_pi.c) */
        int status = gp_cli_nd_pi(&a, &cs, steady);
        gp_case_free(&cs);
        return status;
    }
    const char *outpath = a.outpath, *ckpath = a.ckpath, *resume = a.resume;
    gp_pi_problem pb;
    gp_pi_opts o;
    gp_pi_outputs out;
    from_case(&cs, &pb, &o, &out);
    gp_cli_steady sd; /* --steady (pi_steady.c) */
    if (steady && gp_cli_steady_setup(&sd, &cs, &a.sets, &out)) {
        gp_case_free(&cs);
        return 1;
    }
    o.threads = (int)a.threads;
    double period = gp_model_period(&cs.model);
    gp_error err;
    gp_error_clear(&err);

    gp_pi_resources est;
    if (gp_pi_estimate(&pb, &o, &out, &est, &err) != GP_OK) {
        gp_case_free(&cs);
        return gp_cli_fail(CMD, &err);
    }
    char what[128];
    double limit = gp_cli_memory_limit(a.max_memory, what, sizeof what);
    if (a.dry) {
        print_estimate(&cs, &pb, &o, &est, limit, what);
        gp_case_free(&cs);
        return 0;
    }
    if (refuse_memory(&pb, &est, limit, what)) {
        gp_case_free(&cs);
        return 1;
    }

    gp_checkpoint ck;
    if (gp_cli_run_resume(CMD, resume, "pi", cs.text, &ck)) {
        gp_case_free(&cs);
        return 1;
    }
    gp_run_control rc;
    memset(&rc, 0, sizeof rc);
    if (resume)
        rc.resume = &ck.pi;
    gp_cli_checkpointer cp;
    gp_cli_checkpointer_init(&cp, CMD, ckpath, cs.text);
    checkpoint_ctx cctx = {&cp, steady ? &sd : NULL};
    if (ckpath) {
        rc.checkpoint = write_checkpoint;
        rc.checkpoint_ctx = &cctx;
        long per_period = (long)llround(period / o.dt);
        rc.checkpoint_every = a.every ? a.every : (per_period >= 1 ? per_period : 1);
    }

    gp_cli_progress prog;
    gp_cli_run_begin(&prog, CMD, period, &rc);
    gp_result r;
    gp_pi_stats stats;
    gp_status st = gp_pi_run(&pb, &o, &out, &rc, &r, &stats, &err);
    gp_checkpoint_free(&ck);
    int ended =
        gp_cli_run_end(&prog, &cp, "checkpoint of step %ld", st, &err, &r.wall_seconds);
    if (ended) {
        gp_case_free(&cs);
        return ended;
    }
    if (steady && gp_steady_start_record(&sd, &r, &err) != GP_OK) {
        gp_result_free(&r);
        gp_case_free(&cs);
        return gp_cli_fail(CMD, &err);
    }
    snprintf(r.version, sizeof r.version, "%s", GP_VERSION);
    int written = gp_cli_write_result(CMD, &r, &cs, outpath, ckpath);
    if (written) {
        gp_result_free(&r);
        gp_case_free(&cs);
        return written;
    }
    for (const char *w = r.warnings; w && *w;) {
        size_t len = strcspn(w, "\n");
        fprintf(stderr, "gearpi " CMD ": warning: %.*s\n", (int)len, w);
        w += len + (w[len] == '\n');
    }
    if (!a.quiet) {
        double final_mass = r.n_history > 0 ? r.history_mass[r.n_history - 1] : NAN;
        fprintf(stderr,
                "gearpi " CMD ": %s, scheme %s, %d native points (%d x %d cells), %ld steps of "
                "dt = %.6g (T/%.6g), D = %.6g (%s = %.6g given)\n",
                cs.name, o.scheme, r.n_native, pb.cells_x, pb.cells_v, stats.steps, o.dt,
                period / o.dt, pb.D, r.noise_given, r.noise_given_value);
        fprintf(stderr,
                "  wall %.2f s (planning %d operators: %.2f s, %ld entries; stepping %.2f s)%s\n",
                r.wall_seconds, (int)stats.planned, stats.plan_seconds, stats.nnz,
                stats.step_seconds,
                resume ? " since the resume" : "");
        fprintf(stderr, "  q normalised per source point: %s; renormalised each step: %s",
                stats.normalized ? "yes" : "no", o.renormalize ? "yes" : "no");
        if (stats.source_loss_max > 0.0 || stats.step_loss_max > 0.0)
            fprintf(stderr, "; q truncated at %.3g sd: largest loss per source point %.3g, per "
                    "step %.3g", o.truncation, stats.source_loss_max, stats.step_loss_max);
        fprintf(stderr, "\n");
        fprintf(stderr, "  mass in box at t = %.6gT: %.9f\n",
                r.n_history > 0 ? r.history_t[r.n_history - 1] / period : NAN, final_mass);
        if (r.n_frames > 0) {
            const gp_frame *f = &r.frames[r.n_frames - 1];
            fprintf(stderr,
                    "  at t = %.6gT: mass %.9f  mean (%.6g, %.6g)  cov (var_x %.6g, cov_xv %.6g, "
                    "var_v %.6g)\n",
                    f->t / period, f->mass, f->mean[0], f->mean[1], f->cov[0], f->cov[1], f->cov[2]);
        }
        if (steady)
            gp_cli_steady_print(&sd, &r, stderr);
        gp_cli_print_reliability(stderr, &r, cs.model.type, a.physical);
        fprintf(stderr, "  wrote %s\n", outpath);
    }
    gp_result_free(&r);
    gp_case_free(&cs);
    return 0;
}
