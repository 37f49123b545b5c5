/* gearpi mc for a d-dimensional model (mc_nd.h): the case's problem, --dry-run's memory
 * and work, checkpoints (every sample's state) and resume, the result file (nd_h5.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "cli/nd_commands.h"
#include "cli/resources.h"
#include "gearpi/mc_nd.h"

#define CMD "mc"

static gp_status write_checkpoint(void *ctx, const void *state, gp_error *err) {
    (void)err;
    const gp_mc_nd_snapshot *s = state;
    return gp_cli_nd_checkpoint(ctx, s->result, s->frames_done, "mc", s->step, s->n_values,
                                s->states);
}

int gp_cli_nd_mc(const gp_cli_run_args *a, gp_case *cs) {
    gp_error err;
    gp_error_clear(&err);
    gp_mc_nd_problem pb;
    if (gp_case_nd_mc_setup(cs, &pb, &err) != GP_OK)
        return gp_cli_fail(CMD, &err);
    pb.threads = (int)a->threads;
    gp_cli_nd_window_note(CMD, cs);
    int d = 2 * pb.dof;
    double m1 = 0, m2 = 0;
    for (int i = 0; i < d; i++) {
        m1 += pb.n[i];
        for (int j = i + 1; j < d; j++)
            m2 += (double)pb.n[i] * pb.n[j];
    }
    double steps = llround((pb.times[pb.n_times - 1] - pb.t0) / pb.dt);
    double bytes = 8.0 * (double)pb.samples * d + pb.n_times * 16.0 * (m1 + m2) +
                   8.0 * (m1 + m2) * (a->threads > 0 ? (double)a->threads : 2.0);
    char what[128], b[32];
    double limit = gp_cli_memory_limit(a->max_memory, what, sizeof what);
    if (a->dry) {
        fprintf(stderr, "gearpi " CMD ": dry run of %s: model %s, d = %d, %ld samples, %.0f "
                "steps of dt = %.6g (BAOAB)\n  memory: about %s (states 8 d bytes a sample, "
                "histograms); limit %s: %s\n  work: %.3g sample-steps\n", cs->name,
                gp_model_type_name(cs->model.type), d, pb.samples, steps, pb.dt,
                gp_cli_bytes(bytes, b, sizeof b), what,
                limit > 0 && bytes > limit ? "would be refused" : "fits",
                steps * (double)pb.samples);
        return 0;
    }
    if (limit > 0 && bytes > limit) {
        fprintf(stderr, "gearpi " CMD ": the run needs about %s, more than %s; use fewer "
                "samples\n", gp_cli_bytes(bytes, b, sizeof b), what);
        return 1;
    }
    gp_nd_result ckr;
    gp_nd_state cks;
    memset(&ckr, 0, sizeof ckr);
    memset(&cks, 0, sizeof cks);
    gp_mc_nd_snapshot snap;
    gp_run_control rc;
    memset(&rc, 0, sizeof rc);
    if (a->resume) {
        if (gp_cli_nd_resume(CMD, a->resume, "mc", cs, &ckr, &cks))
            return 1;
        snap = (gp_mc_nd_snapshot){cks.step, cks.frames_done, cks.n_values, cks.values, &ckr};
        rc.resume = &snap;
    }
    gp_cli_nd_ckpt cctx;
    double period = gp_cli_nd_checkpoints(&cctx, &rc, CMD, a, cs, pb.dt, write_checkpoint);
    gp_cli_progress prog;
    gp_cli_run_begin(&prog, CMD, period, &rc);
    gp_nd_result r;
    gp_status st = gp_mc_nd_run(&pb, &rc, &r, &err);
    double wall;
    int written = gp_cli_nd_finish(CMD, &prog, &cctx, st, &err, &r, a, cs, &ckr, &cks, &wall);
    if (!written && !a->quiet) {
        const gp_nd_frame *f = &r.frames[r.n_frames - 1];
        fprintf(stderr, "gearpi " CMD ": %s, model %s, d = %d, %ld samples, dt = %.6g (BAOAB), "
                "seed %llu, wall %.2f s%s\n  at t = %.6g: mass in box %.6f\n  mean", cs->name,
                r.model, d, r.samples, pb.dt, r.seed, wall, a->resume ? " since the resume" : "",
                f->t, f->mass);
        for (int i = 0; i < d; i++)
            fprintf(stderr, " %s %.6g +- %.2g", r.coord[i], f->mean[i], f->mean_se[i]);
        fprintf(stderr, "\n");
        gp_cli_print_nd_reliability(stderr, &r);
        fprintf(stderr, "  wrote %s\n", a->outpath);
    }
    gp_nd_result_free(&r);
    return written;
}
