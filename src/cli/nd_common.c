/* The parts the d-dimensional runs share (nd_commands.h): checkpoints, resume, writing
 * the result, and the test of an operand for a d-dimensional result file. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli/nd_commands.h"
#include "gearpi/model.h"

int gp_cli_nd_operand(int argc, char **argv) {
    for (int i = 1; i < argc; i++)
        if (argv[i][0] != '-' && gp_nd_result_probe_h5(argv[i]))
            return i;
    return 0;
}

int gp_cli_nd_finish(const char *cmd, gp_cli_progress *prog, gp_cli_nd_ckpt *c, gp_status st,
                     gp_error *err, gp_nd_result *r, const gp_cli_run_args *a,
                     const gp_case *cs, gp_nd_result *ckr, gp_nd_state *cks, double *wall) {
    gp_nd_result_free(ckr);
    gp_nd_state_free(cks);
    int ended = gp_cli_run_end(prog, &c->cp, "checkpoint of step %ld", st, err, wall);
    if (ended)
        return ended;
    r->wall_seconds = *wall;
    return gp_cli_nd_write(cmd, r, cs, a->outpath, a->ckpath);
}

double gp_cli_nd_checkpoints(gp_cli_nd_ckpt *c, gp_run_control *rc, const char *cmd,
                             const gp_cli_run_args *a, const gp_case *cs, double dt,
                             gp_run_checkpoint_fn fn) {
    gp_cli_checkpointer_init(&c->cp, cmd, a->ckpath, cs->text);
    c->cs = cs;
    c->steady = NULL;
    c->steady_stepped = 0;
    const double period = gp_model_period(&cs->model);
    if (a->ckpath) {
        rc->checkpoint = fn;
        rc->checkpoint_ctx = c;
        long per_period = (long)llround(period / dt);
        rc->checkpoint_every = a->every ? a->every : (per_period >= 1 ? per_period : 1);
    }
    return period;
}

gp_status gp_cli_nd_checkpoint(gp_cli_nd_ckpt *c, const gp_nd_result *r, int frames_done,
                               const char *kind, long step, long n_values,
                               const double *values) {
    gp_nd_state s;
    memset(&s, 0, sizeof s);
    snprintf(s.kind, sizeof s.kind, "%s", kind);
    s.step = step;
    s.frames_done = frames_done;
    s.n_values = n_values;
    s.values = (double *)values; /* read only */
    return gp_cli_nd_checkpoint_state(c, r, &s);
}

gp_status gp_cli_nd_checkpoint_state(gp_cli_nd_ckpt *c, const gp_nd_result *r,
                                     const gp_nd_state *state) {
    gp_nd_state s = *state;
    long step = s.step;
    gp_nd_result part = *r; /* shallow: the frames done, with the case and the version */
    part.n_frames = s.frames_done;
    part.case_text = c->cs->text;
    snprintf(part.version, sizeof part.version, "%s", GP_VERSION);
    part.warnings = NULL;
    if (c->steady) { /* the --steady solve's figures go along (a resumed run writes them) */
        part.steady = *c->steady;
        part.steady_stepped_periods = c->steady_stepped;
    }
    gp_error e;
    gp_error_clear(&e);
    if (gp_nd_checkpoint_write(c->cp.path, &part, &s, &e) != GP_OK) {
        if (c->cp.failures++ == 0)
            fprintf(stderr, "gearpi %s: warning: %s; the run goes on without it\n", c->cp.cmd,
                    e.message);
        c->cp.last_failed = 1;
        return GP_OK;
    }
    c->cp.last_failed = 0;
    c->cp.written = step;
    return GP_OK;
}

/* The first line where two texts differ, for the message. */
static void first_difference(const char *a, const char *b, char *out, size_t n) {
    while (*a && *b) {
        size_t la = strcspn(a, "\n"), lb = strcspn(b, "\n");
        if (la != lb || strncmp(a, b, la)) {
            snprintf(out, n, "'%.*s' here, '%.*s' in the checkpoint", (int)lb, b, (int)la, a);
            return;
        }
        a += la + (a[la] == '\n');
        b += lb + (b[lb] == '\n');
    }
    snprintf(out, n, "one text is longer");
}

/* is kind one of the names of list ("pi" or "pi|steady")? */
static int kind_listed(const char *list, const char *kind) {
    size_t n = strlen(kind);
    for (const char *p = list; p && *p;) {
        size_t len = strcspn(p, "|");
        if (len == n && !strncmp(p, kind, n))
            return 1;
        p += len + (p[len] == '|');
    }
    return 0;
}

int gp_cli_nd_resume(const char *cmd, const char *path, const char *kind, const gp_case *cs,
                     gp_nd_result *r, gp_nd_state *s) {
    gp_error err;
    gp_error_clear(&err);
    if (gp_nd_checkpoint_read(path, r, s, &err) != GP_OK)
        return gp_cli_fail(cmd, &err);
    const char *why = NULL;
    char diff[600] = "";
    if (!kind_listed(kind, s->kind))
        why = "it is a checkpoint of another command";
    else if (strcmp(r->version, GP_VERSION))
        why = "it was written by another program version";
    else if (!r->case_text || !cs->text || strcmp(r->case_text, cs->text)) {
        why = "it belongs to another case (or other --set options)";
        if (r->case_text && cs->text)
            first_difference(r->case_text, cs->text, diff, sizeof diff);
    }
    if (why) {
        fprintf(stderr, "gearpi %s: cannot resume from %s: %s%s%s\n", cmd, path, why,
                diff[0] ? ": " : "", diff);
        gp_nd_result_free(r);
        gp_nd_state_free(s);
        return 1;
    }
    return 0;
}

int gp_cli_nd_write(const char *cmd, gp_nd_result *r, const gp_case *cs, const char *path,
                    const char *ckpath) {
    gp_error err;
    gp_error_clear(&err);
    snprintf(r->version, sizeof r->version, "%s", GP_VERSION);
    snprintf(r->model, sizeof r->model, "%s", gp_model_type_name(cs->model.type));
    r->period = gp_model_period(&cs->model);
    r->has_physical = cs->physical.given; /* the scales travel with the result */
    if (cs->physical.given)
        r->physical = cs->physical.scales;
    free(r->case_text);
    r->case_text = cs->text ? strdup(cs->text) : NULL;
    if (cs->text && !r->case_text) {
        gp_error_set(&err, GP_ERR_NOMEM, "out of memory");
        return gp_cli_fail(cmd, &err);
    }
    if (gp_nd_result_write_h5(r, path, &err) != GP_OK)
        return gp_cli_fail(cmd, &err);
    if (ckpath && access(ckpath, F_OK) == 0 && unlink(ckpath) != 0)
        fprintf(stderr, "gearpi %s: warning: cannot remove the checkpoint %s: %s\n", cmd, ckpath,
                strerror(errno));
    return 0;
}

void gp_cli_nd_usage(FILE *out, const char *cmd) {
    if (!strcmp(cmd, "pi"))
        fprintf(out,
                "\nd-dimensional models (docs/MODELS.md §8; type = linear, any dof: §8.3) run on\n"
                "the d-dimensional engine of split one-dimensional passes (docs/NDIM.md): [grid]\n"
                "x1 .. xN, v1 .. vN (lo, hi, cells: cells + 1 nodes), [time] dt the step h. The\n"
                "result (docs/FORMAT.md) holds the moments, every 1-D and 2-D marginal and, unless\n"
                "[pi] density = marginals, the full density (chunked, compressed). --dry-run gives\n"
                "the nodes, the bytes, the passes per step and the time from a cost per node and\n"
                "pass measured on a small grid; checkpoints and --resume as above, bit for bit.\n"
                "Example: gearpi pi examples/c7.ini -o c7.h5\n");
    else if (!strcmp(cmd, "mc"))
        fprintf(out,
                "\nd-dimensional models (docs/MODELS.md §8): BAOAB steps of [mc] dt with an exact\n"
                "Ornstein-Uhlenbeck step of the velocities (weak order 2), the same Philox\n"
                "streams; histograms on bins centred on the [grid] nodes, every 1-D and 2-D\n"
                "marginal, the mean vector and covariance matrix with standard errors.\n"
                "Example: gearpi mc examples/c7.ini -o c7-mc.h5\n");
    else if (!strcmp(cmd, "compare"))
        fprintf(out,
                "\nd-dimensional results (docs/MODELS.md §8.5): the same distances and noise floors\n"
                "for every 1-D and every 2-D marginal, moments side by side (gearpi compare\n"
                "A.h5 B.h5 --help with such files for the details).\n");
    else if (!strcmp(cmd, "plot"))
        fprintf(out,
                "\nd-dimensional results (docs/MODELS.md §8.5): --axes A,B picks the pair (default\n"
                "x1,v1); kinds map, surface (its 2-D marginal), marginals (p(A), p(B); PI as\n"
                "lines, MC as steps) and marginals-all (p(c) of every coordinate c, one panel\n"
                "each; --log for the tails). A 2-D result may stand beside them: its x and v are\n"
                "the coordinates of those names (C3a under white noise beside C6, §8.2).\n"
                "Examples: gearpi plot c7.h5 c7-mc.h5 --axes x1,v2 -o c7\n"
                "          gearpi plot c6.h5 c3a.h5 --axes x,v --time 40T -k map -o c6-c3a\n");
}

/* The window W in whole steps of dt, at least one (nd_run.c's and nd_mc.c's rule). */
static double whole_steps(double w, double dt) {
    double n = (double)llround(w / dt);
    return (n < 1 ? 1 : n) * dt;
}

void gp_cli_nd_window_note(const char *cmd, const gp_case *cs) {
    gp_nd_mesh m[GP_ND_MAX_MESHES];
    if (gp_case_nd_meshes(cs, m) <= 0 || !(cs->time.dt > 0) || !(cs->mc.dt > 0))
        return;
    double w = gp_case_nd_rate_window(cs), T = gp_model_period(&cs->model);
    double wp = whole_steps(w, cs->time.dt), wm = whole_steps(w, cs->mc.dt);
    if (fabs(wp - wm) > 1e-9 * w)
        fprintf(stderr, "gearpi %s: note: the rate window W = %.6gT is %.6gT in the PI's steps "
                "(dt = %.6gT) and %.6gT in the MC's (mc.dt = %.6gT): their windowed rates "
                "average over different windows; set mc.rate_window to a whole number of "
                "both steps to compare them\n", cmd, w / T, wp / T, cs->time.dt / T, wm / T,
                cs->mc.dt / T);
}
