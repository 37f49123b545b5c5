/* gearpi pi for a d-dimensional model (docs/NDIM.md): the case's problem for the
 * d-dimensional engine (gp_case_nd_pi_setup), --dry-run's memory and work estimate with a
 * measured cost per node and pass, checkpoints and resume, the result file (nd_h5.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "cli/nd_commands.h"
#include "cli/pi_steady.h"
#include "cli/resources.h"
#include "cli/signals.h"
#include "gearpi/nd_run.h"
#include "gearpi/nd_steady.h"

#define CMD "pi"

static gp_status write_checkpoint(void *ctx, const void *state, gp_error *err) {
    (void)err;
    const gp_nd_snapshot *s = state;
    return gp_cli_nd_checkpoint(ctx, s->result, s->frames_done, "pi", s->step,
                                s->result->size, s->density);
}

static void print_estimate(const gp_case *cs, const gp_nd_problem *pb, const gp_nd_estimate *e,
                           double cost, double limit, const char *what) {
    char a[32], b[32], c[32], t[32];
    const gp_nd_grid *g = &pb->grid;
    fprintf(stderr, "gearpi " CMD ": dry run of %s: model %s, d = %d, the d-dimensional "
            "engine's split passes (docs/NDIM.md)\n  grid:", cs->name,
            gp_model_type_name(cs->model.type), g->d);
    for (int a2 = 0; a2 < g->d; a2++)
        fprintf(stderr, "%s %s %d", a2 ? " x" : "", pb->coord[a2], g->n[a2]);
    fprintf(stderr, " = %ld nodes; %ld steps of h = %.6g; %d passes per step\n", e->nodes,
            e->steps, pb->h, e->passes_per_step);
    fprintf(stderr, "  memory: density %s, pass buffers %s, frames %s (%d outputs%s): about %s; "
            "limit %s: %s\n",
            gp_cli_bytes(e->density_bytes, a, sizeof a), gp_cli_bytes(e->buffer_bytes, b, sizeof b),
            gp_cli_bytes(e->frames_bytes, c, sizeof c), pb->n_times,
            pb->keep_density ? ", full densities kept" : ", marginals only",
            gp_cli_bytes(e->bytes, t, sizeof t), what,
            limit > 0 && e->bytes > limit ? "would be refused" : "fits");
    fprintf(stderr, "  work: %.3g node-passes; measured %.3g ns per node and pass here: about "
            "%.3g s\n", e->node_passes, cost * 1e9, e->node_passes * cost);
}

/* --steady: the solve's memory budget when --max-memory is not given */
#define STEADY_BUDGET_DEFAULT (1024.0 * 1024.0 * 1024.0)

static int stop_on_signal(void *ctx, long done, long total, double t, double mass) {
    (void)ctx, (void)done, (void)total, (void)t, (void)mass;
    return gp_cli_signal_caught() != 0;
}

/* --steady: one period from the start with outputs at 0, T/4, T/2, 3T/4 and T after it
 * (on the step grid) unless --set gave the times. */
static void steady_times(const gp_cli_run_args *a, gp_nd_problem *pb, double period,
                         double *times) {
    if (gp_cli_steady_times_given(&a->sets))
        return;
    long m = llround(period / pb->h);
    for (int i = 0; i < GP_STEADY_START_PHASES; i++)
        times[i] = pb->t0 + (double)llround((double)i * m / (GP_STEADY_START_PHASES - 1)) * pb->h;
    pb->times = times;
    pb->n_times = GP_STEADY_START_PHASES;
}

static void print_steady(const gp_nd_steady_info *si, double tol, double period, double t0,
                         FILE *out) {
    char b[32];
    double phase = fmod(t0, period);
    fprintf(out, "  periodic steady state at the phase t0 mod T = %.6g (%.4gT) by %s:\n", phase,
            phase / period, si->accelerated ? "Anderson acceleration of the period map"
                                            : si->depth > 0 ? "stepping (fall-back)" : "stepping");
    fprintf(out, "    lambda_1       %.12f  (the mass one period keeps)\n", si->mass_ratio);
    fprintf(out, "    residual       %.3g  (target %.3g%s); start %.3g\n", si->residual, tol,
            si->converged ? "" : ", NOT reached", si->start_residual);
    fprintf(out, "    applications   %ld periods (%ld of them stepped); depth %d, memory %s; "
                 "%.1f s\n", si->applications, si->stepped_periods, si->depth,
            gp_cli_bytes(si->bytes, b, sizeof b), si->seconds);
    if (si->message[0])
        fprintf(out, "    note           %s\n", si->message);
}

int gp_cli_nd_pi(const gp_cli_run_args *a, gp_case *cs, int steady) {
    gp_error err;
    gp_error_clear(&err);
    gp_nd_problem pb;
    if (gp_case_nd_pi_setup(cs, &pb, &err) != GP_OK)
        return gp_cli_fail(CMD, &err);
    pb.threads = (int)a->threads;
    gp_cli_nd_window_note(CMD, cs);
    double period = gp_model_period(&cs->model), steady_times_buf[GP_STEADY_START_PHASES];
    gp_steady_opts so;
    gp_case_steady_opts(cs, &so);
    if (steady) {
        if (a->resume) {
            fprintf(stderr, "gearpi " CMD ": --steady with --resume: not for d-dimensional "
                    "models (resume the run without --steady)\n");
            return 2;
        }
        steady_times(a, &pb, period, steady_times_buf);
    }
    gp_nd_estimate est;
    if (gp_nd_run_estimate(&pb, &est, &err) != GP_OK)
        return gp_cli_fail(CMD, &err);
    char what[128];
    double limit = gp_cli_memory_limit(a->max_memory, what, sizeof what);
    double steady_bytes = 0;
    int depth = 0;
    if (steady) {
        double budget = limit > 0 ? limit - est.bytes : STEADY_BUDGET_DEFAULT;
        depth = gp_nd_steady_depth(pb.grid.size, so.anderson_depth, budget, &steady_bytes);
    }
    if (a->dry) {
        double cost = NAN;
        if (gp_nd_measure_pass_cost(&pb, &cost, &err) != GP_OK)
            return gp_cli_fail(CMD, &err);
        print_estimate(cs, &pb, &est, cost, limit, what);
        if (steady) {
            char b[32];
            long m = llround(period / pb.h);
            fprintf(stderr, "  --steady: Anderson acceleration of the period map (%ld steps), "
                    "depth %d (the case asks %d; cut to the budget %s), memory %s = (2 x %d + "
                    "9) densities; at most %ld periods, then stepping (at most %ld): each "
                    "period about %.3g s\n", m, depth, so.anderson_depth,
                    gp_cli_bytes(limit > 0 ? limit - est.bytes : STEADY_BUDGET_DEFAULT, b,
                                 sizeof b),
                    gp_cli_bytes(steady_bytes, what, sizeof what), depth, so.anderson_max,
                    so.fallback_periods, (double)pb.grid.size * est.passes_per_step * m * cost);
        }
        return 0;
    }
    if (limit > 0 && est.bytes > limit) {
        char b[32];
        fprintf(stderr, "gearpi " CMD ": the run needs about %s, more than %s; use fewer nodes, "
                "fewer outputs or [pi] density = marginals (--dry-run shows the estimate)\n",
                gp_cli_bytes(est.bytes, b, sizeof b), what);
        return 1;
    }
    gp_nd_result ckr;
    gp_nd_state cks;
    memset(&ckr, 0, sizeof ckr);
    memset(&cks, 0, sizeof cks);
    gp_nd_snapshot snap;
    gp_run_control rc;
    memset(&rc, 0, sizeof rc);
    if (a->resume) {
        if (gp_cli_nd_resume(CMD, a->resume, "pi", cs, &ckr, &cks))
            return 1;
        if (cks.n_values != pb.grid.size) {
            fprintf(stderr, "gearpi " CMD ": cannot resume from %s: its density has %ld values, "
                    "the grid %ld\n", a->resume, cks.n_values, pb.grid.size);
            gp_nd_result_free(&ckr);
            free(cks.values);
            return 1;
        }
        snap = (gp_nd_snapshot){cks.step, cks.frames_done, cks.values, &ckr};
        rc.resume = &snap;
    }
    gp_nd_steady_info si;
    double *steady_p = NULL;
    if (steady) {
        so.progress.fn = stop_on_signal;
        so.progress.ctx = NULL;
        steady_p = gp_nd_alloc(&pb.grid, &err);
        gp_status sst = steady_p ? gp_nd_gaussian(&pb.grid, pb.mean0, pb.cov0, steady_p,
                                                  pb.threads, &err)
                                 : GP_ERR_NOMEM;
        gp_cli_signals_install();
        if (sst == GP_OK)
            sst = gp_nd_steady(&pb, period, &so, depth, steady_p, &si, &err);
        gp_cli_signals_restore();
        if (sst != GP_OK) {
            gp_nd_free(steady_p);
            return gp_cli_fail(CMD, &err);
        }
        pb.start_density = steady_p;
        if (!a->quiet)
            print_steady(&si, so.tol, period, pb.t0, stderr);
    }
    gp_cli_nd_ckpt cctx;
    period = gp_cli_nd_checkpoints(&cctx, &rc, CMD, a, cs, pb.h, write_checkpoint);
    gp_cli_progress prog;
    gp_cli_run_begin(&prog, CMD, period, &rc);
    gp_nd_result r;
    gp_status st = gp_nd_run(&pb, &rc, &r, &err);
    double wall;
    int written = gp_cli_nd_finish(CMD, &prog, &cctx, st, &err, &r, a, cs, &ckr, &cks, &wall);
    if (!written && !a->quiet) {
        const gp_nd_frame *f = &r.frames[r.n_frames - 1];
        int d = r.d;
        fprintf(stderr, "gearpi " CMD ": %s, model %s, d = %d, %ld nodes, step h = %.6g, wall "
                "%.2f s%s\n", cs->name, r.model, d, r.size, pb.h, wall,
                a->resume ? " since the resume" : "");
        fprintf(stderr, "  at t = %.6g: mass %.9f\n  mean", f->t, f->mass);
        for (int i = 0; i < d; i++)
            fprintf(stderr, " %s %.6g", r.coord[i], f->mean[i]);
        fprintf(stderr, "\n  var ");
        for (int i = 0; i < d; i++)
            fprintf(stderr, " %s %.6g", r.coord[i], f->cov[i * d + i]);
        fprintf(stderr, "\n");
        gp_cli_print_nd_reliability(stderr, &r);
        fprintf(stderr, "  wrote %s\n", a->outpath);
    }
    gp_nd_result_free(&r);
    gp_nd_free(steady_p);
    return written;
}
