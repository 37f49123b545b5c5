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
#include "cli/progress.h"
#include "cli/resources.h"
#include "cli/signals.h"
#include "gearpi/nd_run.h"
#include "gearpi/nd_steady.h"

#define CMD "pi"

static gp_status write_checkpoint(void *ctx, const void *state, gp_error *err) {
    (void)err;
    const gp_nd_snapshot *s = state;
    const gp_cli_nd_ckpt *c = ctx; /* Richardson: the h and the 2h runs' densities */
    long values = s->result->size * (c->cs->pi.extrapolate ? 2 : 1);
    return gp_cli_nd_checkpoint(ctx, s->result, s->frames_done, "pi", s->step, values,
                                s->density);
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
    fprintf(stderr, "  memory: %s %s, pass buffers %s, frames %s (%d outputs%s): about %s; "
            "limit %s: %s\n",
            pb->extrapolate ? "densities" : "density",
            gp_cli_bytes(e->density_bytes, a, sizeof a), gp_cli_bytes(e->buffer_bytes, b, sizeof b),
            gp_cli_bytes(e->frames_bytes, c, sizeof c), pb->n_times,
            pb->keep_density ? ", full densities kept" : ", marginals only",
            gp_cli_bytes(e->bytes, t, sizeof t), what,
            limit > 0 && e->bytes > limit ? "would be refused" : "fits");
    if (pb->extrapolate)
        fprintf(stderr, "  Richardson extrapolation in time: a run with 2h = %.6g beside the one "
                "with h (%ld steps more), each output from (4 p_h - p_2h) / 3; %s; work 1.5 "
                "times the h run's\n", 2.0 * pb->h, e->steps / 2,
                pb->keep_density ? "2 densities (h, 2h; the frames keep the combination)"
                                 : "3 densities (h, 2h, the combination)");
    fprintf(stderr, "  work: %.3g node-passes; measured %.3g ns per node and pass here: about "
            "%.3g s\n", e->node_passes, cost * 1e9, e->node_passes * cost);
}

/* --steady: the solve's memory budget when --max-memory is not given */
#define STEADY_BUDGET_DEFAULT (1024.0 * 1024.0 * 1024.0)

static int stop_on_signal(void *ctx, long done, long total, double t, double mass) {
    (void)ctx, (void)done, (void)total, (void)t, (void)mass;
    return gp_cli_signal_caught() != 0;
}

/* --steady's progress on a terminal: the periods applied and the wall time, redrawn at
 * most once a second (a C5 period takes seconds); a caught signal stops the solve. */
typedef struct {
    int tty;
    double start, last;
    const char *what;
} steady_progress;

static int steady_progress_draw(void *ctx, long done, long total, double t, double mass) {
    (void)t, (void)mass;
    steady_progress *sp = ctx;
    if (sp->tty) {
        double now = gp_cli_wall_time();
        if (now - sp->last >= 1.0) {
            sp->last = now;
            fprintf(stderr, "\r\033[Kgearpi " CMD " --steady%s: period %ld (this stage plans %ld), %.0f s",
                    sp->what, done, total, now - sp->start);
            fflush(stderr);
        }
    }
    return gp_cli_signal_caught() != 0;
}

static void steady_progress_end(steady_progress *sp) {
    if (sp->tty && sp->last > sp->start)
        fprintf(stderr, "\r\033[K");
}

/* --steady: one period from the start with outputs at 0, T/4, T/2, 3T/4 and T after it
 * (on the step grid) unless --set gave the times. */
static void steady_times(const gp_cli_run_args *a, gp_nd_problem *pb, double period,
                         double *times) {
    if (gp_cli_steady_times_given(&a->sets))
        return;
    double h = pb->extrapolate ? 2.0 * pb->h : pb->h; /* Richardson: on the 2h run's steps */
    long m = llround(period / h);
    for (int i = 0; i < GP_STEADY_START_PHASES; i++)
        times[i] = pb->t0 + (double)llround((double)i * m / (GP_STEADY_START_PHASES - 1)) * h;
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
                 "%.1f s%s\n", si->applications, si->stepped_periods, si->depth,
            gp_cli_bytes(si->bytes, b, sizeof b), si->seconds,
            si->resumed ? " since the resume" : "");
    if (si->resumed)
        fprintf(out, "    resumed        from the checkpoint after period %ld\n", si->resumed_at);
    if (si->message[0])
        fprintf(out, "    note           %s\n", si->message);
}

/* the figures of a solve made before the resume, from the checkpoint */
static void print_carried(const gp_result_steady *q, long stepped, double tol, double period,
                          double t0, FILE *out) {
    double phase = fmod(t0, period);
    fprintf(out, "  periodic steady state at the phase t0 mod T = %.6g (%.4gT), found before the "
                 "resume%s (from the checkpoint):\n", phase, phase / period,
            q->fell_back ? " by stepping (fall-back)" : "");
    fprintf(out, "    lambda_1       %.12f  (the mass one period keeps)\n", q->lambda1);
    fprintf(out, "    residual       %.3g  (target %.3g%s)\n", q->residual, tol,
            q->residual <= tol ? "" : ", NOT reached");
    fprintf(out, "    applications   %ld periods (%ld of them stepped); depth %d\n",
            q->applications, stepped, q->depth);
}

/* The checkpoints of the solve (kind "steady"): the case's grid with no frames, the state. */
typedef struct {
    gp_cli_nd_ckpt ck;
    gp_nd_result skel;
} solve_ckpt;

static gp_status solve_checkpoint(void *ctx, const gp_nd_steady_state *q, gp_error *err) {
    (void)err;
    solve_ckpt *c = ctx;
    gp_nd_state s;
    memset(&s, 0, sizeof s);
    snprintf(s.kind, sizeof s.kind, "steady");
    s.step = q->applications;
    s.n_values = q->n;
    s.values = q->x;
    s.steady = *q;
    return gp_cli_nd_checkpoint_state(&c->ck, &c->skel, &s);
}

static gp_status solve_skeleton(solve_ckpt *c, const gp_nd_problem *pb, const gp_case *cs,
                                const char *path, gp_error *err) {
    memset(c, 0, sizeof *c);
    gp_cli_checkpointer_init(&c->ck.cp, CMD, path, cs->text);
    c->ck.cs = cs;
    const char *names[GP_ND_MAX_DIM];
    for (int a = 0; a < pb->grid.d; a++)
        names[a] = pb->coord[a];
    gp_status st = gp_nd_result_init(&c->skel, pb->grid.d, pb->grid.n, pb->grid.lo, pb->grid.hi,
                                     names, 0, 0, 0, err);
    if (st == GP_OK) {
        snprintf(c->skel.method, sizeof c->skel.method, "pi");
        snprintf(c->skel.scheme, sizeof c->skel.scheme, "split");
        snprintf(c->skel.model, sizeof c->skel.model, "%s", gp_model_type_name(cs->model.type));
        c->skel.period = gp_model_period(&cs->model);
        c->skel.dt = pb->h;
    }
    return st;
}

static void figures_of(const gp_nd_steady_info *si, gp_result_steady *q) {
    memset(q, 0, sizeof *q);
    q->on = 1;
    q->lambda1 = si->mass_ratio;
    q->lambda2_re = q->lambda2_im = q->gap = NAN;
    q->residual = si->residual;
    q->applications = si->applications;
    q->fell_back = si->fell_back;
    q->depth = si->depth;
    q->survival_ratio = q->escape_rate = q->mean_first_passage = q->mean_periods = NAN;
}

/* --steady: the steady density into *out (from the start, or from the checkpointed solve
 * resumed), its figures into *fig; checkpoints of the solve at period boundaries with
 * --checkpoint, and one when it is done (stage 3: the density the run starts from).
 * Returns -1 on success, else the exit status. */
static int steady_solve(const gp_cli_run_args *a, const gp_case *cs, gp_nd_problem *pb,
                        double period, gp_steady_opts *so, int depth,
                        const gp_nd_steady_state *resume, const gp_nd_result *carried,
                        double **out, gp_result_steady *fig, long *stepped) {
    gp_error err;
    gp_error_clear(&err);
    *out = gp_nd_alloc(&pb->grid, &err);
    if (!*out)
        return gp_cli_fail(CMD, &err);
    if (resume && resume->stage == 3) { /* solved before the stop: the density as it was */
        memcpy(*out, resume->x, (size_t)pb->grid.size * sizeof **out);
        *fig = carried->steady;
        *stepped = carried->steady_stepped_periods;
        if (!a->quiet)
            print_carried(fig, *stepped, so->tol, period, pb->t0, stderr);
        return -1;
    }
    solve_ckpt sc;
    if (solve_skeleton(&sc, pb, cs, a->ckpath, &err) != GP_OK)
        return gp_cli_fail(CMD, &err);
    steady_progress sp = {!a->quiet && gp_cli_stderr_is_tty(), gp_cli_wall_time(), 0, ""};
    sp.last = sp.start;
    so->progress.fn = steady_progress_draw;
    so->progress.ctx = &sp;
    gp_nd_steady_control ctl;
    memset(&ctl, 0, sizeof ctl);
    long M = llround(period / pb->h);
    if (a->ckpath) {
        ctl.checkpoint = solve_checkpoint;
        ctl.ctx = &sc;
        ctl.every = a->every > 0 && M > 0 ? (a->every + M - 1) / M : 1;
        ctl.history_bytes = GP_ND_STEADY_HISTORY_BYTES;
    }
    ctl.resume = resume;
    if (resume && resume->stage == 1 && resume->depth > 0)
        depth = resume->depth; /* the depth of the solve stopped, for its history */
    gp_nd_steady_info si;
    gp_status sst = gp_nd_gaussian(&pb->grid, pb->mean0, pb->cov0, *out, pb->threads, &err);
    gp_cli_signals_install();
    if (sst == GP_OK)
        sst = gp_nd_steady_resumable(pb, period, so, depth, &ctl, *out, &si, &err);
    int sig = gp_cli_signal_caught();
    gp_cli_signals_restore();
    steady_progress_end(&sp);
    so->progress.fn = stop_on_signal; /* sp is gone after this call */
    so->progress.ctx = NULL;
    int status = -1;
    if (sst == GP_ERR_INTERRUPTED && sig) {
        gp_cli_checkpointer_report_stop(&sc.ck.cp, sig, err.message,
                                        "the steady-state solve's checkpoint after period %ld");
        status = 128 + sig;
    } else if (sst != GP_OK) {
        status = gp_cli_fail(CMD, &err);
    } else {
        figures_of(&si, fig);
        *stepped = si.stepped_periods;
        if (!a->quiet)
            print_steady(&si, so->tol, period, pb->t0, stderr);
        if (a->ckpath) { /* done: a stop before the run's first checkpoint keeps the solve */
            gp_nd_steady_state done;
            memset(&done, 0, sizeof done);
            done.stage = 3;
            done.applications = si.applications;
            done.stepped_periods = si.stepped_periods;
            done.start_residual = si.start_residual;
            done.depth = si.depth;
            done.n = pb->grid.size;
            done.x = *out;
            sc.ck.steady = fig;
            sc.ck.steady_stepped = *stepped;
            solve_checkpoint(&sc, &done, &err);
        }
    }
    gp_nd_result_free(&sc.skel);
    if (status >= 0) {
        gp_nd_free(*out);
        *out = NULL;
    }
    return status;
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
    if (steady)
        steady_times(a, &pb, period, steady_times_buf);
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
            if (pb.extrapolate)
                fprintf(stderr, "  --steady with Richardson extrapolation: the steady state is "
                        "solved at h, then at 2h from it (a period of %ld steps), and the run "
                        "steps both\n", m / 2);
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
    int solve_resumed = 0; /* the checkpoint is of the --steady solve (kind "steady") */
    if (a->resume) {
        if (gp_cli_nd_resume(CMD, a->resume, "pi|steady", cs, &ckr, &cks))
            return 1;
        solve_resumed = !strcmp(cks.kind, "steady");
        const char *why = NULL;
        long expect = solve_resumed ? pb.grid.size : gp_nd_state_values(&pb);
        if (cks.n_values != expect)
            why = pb.extrapolate && !solve_resumed
                      ? "its state is not the grid's two densities with h and 2h (Richardson)"
                      : "its density has another number of values than the grid";
        else if (solve_resumed && !steady)
            why = "it is a checkpoint of the --steady solve: resume it with --steady";
        else if (!solve_resumed && steady && !ckr.steady.on)
            why = "it is a checkpoint of a run without --steady: resume it without --steady";
        else if (!solve_resumed && !steady && ckr.steady.on)
            why = "it is a checkpoint of a run started with --steady: resume it with --steady";
        if (why) {
            fprintf(stderr, "gearpi " CMD ": cannot resume from %s: %s (%ld values, the run "
                    "%ld)\n", a->resume, why, cks.n_values, expect);
            gp_nd_result_free(&ckr);
            gp_nd_state_free(&cks);
            return 1;
        }
        if (!solve_resumed) {
            snap = (gp_nd_snapshot){cks.step, cks.frames_done, cks.values, &ckr};
            rc.resume = &snap;
        }
    }
    double *steady_p = NULL, *steady_p2 = NULL;
    gp_result_steady fig;
    memset(&fig, 0, sizeof fig);
    long fig_stepped = 0;
    if (steady && !rc.resume) {
        int status = steady_solve(a, cs, &pb, period, &so, depth,
                                  solve_resumed ? &cks.steady : NULL, &ckr, &steady_p, &fig,
                                  &fig_stepped);
        if (status >= 0) {
            gp_nd_result_free(&ckr);
            gp_nd_state_free(&cks);
            return status;
        }
        pb.start_density = steady_p;
        if (pb.extrapolate) { /* Richardson: the 2h steady state, solved from h's */
            gp_nd_problem pb2 = pb;
            pb2.h = 2.0 * pb.h;
            pb2.extrapolate = GP_ND_EXTRAPOLATE_NONE;
            gp_nd_steady_info si2;
            gp_status sst = (steady_p2 = gp_nd_alloc(&pb.grid, &err)) ? GP_OK : GP_ERR_NOMEM;
            if (sst == GP_OK) {
                memcpy(steady_p2, steady_p, (size_t)pb.grid.size * sizeof *steady_p2);
                steady_progress sp = {!a->quiet && gp_cli_stderr_is_tty(), gp_cli_wall_time(), 0,
                                      " at 2h"};
                sp.last = sp.start;
                so.progress.fn = steady_progress_draw;
                so.progress.ctx = &sp;
                gp_cli_signals_install();
                sst = gp_nd_steady(&pb2, period, &so, depth, steady_p2, &si2, &err);
                gp_cli_signals_restore();
                steady_progress_end(&sp);
                so.progress.fn = stop_on_signal;
                so.progress.ctx = NULL;
            }
            if (sst != GP_OK) {
                gp_nd_free(steady_p);
                gp_nd_free(steady_p2);
                gp_nd_result_free(&ckr);
                gp_nd_state_free(&cks);
                return gp_cli_fail(CMD, &err);
            }
            pb.start_density_2h = steady_p2;
            if (!a->quiet) {
                fprintf(stderr, "  with the step 2h = %.6g (Richardson extrapolation; this "
                        "solve is not checkpointed):\n", 2.0 * pb.h);
                print_steady(&si2, so.tol, period, pb.t0, stderr);
            }
        }
    } else if (steady) { /* the run resumed: the solve's figures came with the checkpoint */
        fig = ckr.steady;
        fig_stepped = ckr.steady_stepped_periods;
        if (!a->quiet)
            print_carried(&fig, fig_stepped, so.tol, period, pb.t0, stderr);
    }
    gp_cli_nd_ckpt cctx;
    period = gp_cli_nd_checkpoints(&cctx, &rc, CMD, a, cs, pb.h, write_checkpoint);
    if (steady) {
        cctx.steady = &fig;
        cctx.steady_stepped = fig_stepped;
    }
    gp_cli_progress prog;
    gp_cli_run_begin(&prog, CMD, period, &rc);
    gp_nd_result r;
    gp_status st = gp_nd_run(&pb, &rc, &r, &err);
    if (st == GP_OK && steady) {
        r.steady = fig;
        r.steady_stepped_periods = fig_stepped;
    }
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
    gp_nd_free(steady_p2);
    return written;
}
