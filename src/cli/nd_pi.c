/* gearpi pi for a d-dimensional model (docs/NDIM.md): the case's problem for the
 * d-dimensional engine (gp_case_nd_pi_setup), --dry-run's memory and work estimate with a
 * measured cost per node and pass, checkpoints and resume, the result file (nd_h5.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/nd_commands.h"
#include "cli/resources.h"
#include "gearpi/nd_run.h"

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

int gp_cli_nd_pi(const gp_cli_run_args *a, gp_case *cs) {
    gp_error err;
    gp_error_clear(&err);
    gp_nd_problem pb;
    if (gp_case_nd_pi_setup(cs, &pb, &err) != GP_OK)
        return gp_cli_fail(CMD, &err);
    pb.threads = (int)a->threads;
    gp_nd_estimate est;
    if (gp_nd_run_estimate(&pb, &est, &err) != GP_OK)
        return gp_cli_fail(CMD, &err);
    char what[128];
    double limit = gp_cli_memory_limit(a->max_memory, what, sizeof what);
    if (a->dry) {
        double cost = NAN;
        if (gp_nd_measure_pass_cost(&pb, &cost, &err) != GP_OK)
            return gp_cli_fail(CMD, &err);
        print_estimate(cs, &pb, &est, cost, limit, what);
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
    gp_cli_nd_ckpt cctx;
    double period = gp_cli_nd_checkpoints(&cctx, &rc, CMD, a, cs, pb.h, write_checkpoint);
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
        fprintf(stderr, "\n  wrote %s\n", a->outpath);
    }
    gp_nd_result_free(&r);
    return written;
}
