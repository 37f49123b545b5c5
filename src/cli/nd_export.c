/* gearpi export of a d-dimensional result (docs/MODELS.md §8.5): the moments table
 * (t, mass, mean_<c>..., var_<c>..., cov_<a>_<b>... for a before b) and the 1-D or 2-D
 * marginal of the coordinates named by --axes, the reliability table per mesh and the
 * impact-speed densities, as CSV on stdout. */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"
#include "cli/nd_commands.h"

#define CMD "export"
#define TIME_TOL_PERIODS 1e-6

void gp_cli_nd_export_usage(FILE *out) {
    fprintf(out,
            "\n"
            "d-dimensional results (a model of docs/MODELS.md §8, e.g. type = linear):\n"
            "  moments      t,mass,mean_C...,var_C...,cov_A_B...   every coordinate C in order,\n"
            "               every pair A before B (--se: mass_se, mean_C_se, var_C_se,\n"
            "               cov_A_B_se after them)\n"
            "  marginal     --axes C: C,p   the 1-D marginal of coordinate C (PI: at the grid\n"
            "               nodes; MC: bins centred on them)\n"
            "               --axes A,B: A,B,p   the 2-D marginal of a pair (A fastest)\n"
            "  reliability  mesh,t,p_drive,p_separated,p_back,rate_separation,rate_recontact,\n"
            "               rate_back_impact,mean_back_speed,force_mean,force_rms   per mesh of\n"
            "               the model (C5: mesh1, mesh2; a pair under an OU load: mesh), every\n"
            "               output time; rates per unit time (PI: Rice's formula; MC: counted\n"
            "               over the window before t; --se: the _se columns after them)\n"
            "  impact-speed mesh,t,u,back,recontact   the densities of the back-side impact\n"
            "               speed and of the re-contact speed at the bin centres u\n"
            "  e.g. gearpi export c7.h5 --what marginal --axes x1,v2 --time 50\n"
            "       gearpi export c5.h5 --what reliability\n");
}

static void usage(FILE *out) {
    fprintf(out, "usage: gearpi export RESULT.h5 --what moments|marginal|reliability|impact-speed "
                 "[--axes A[,B]] "
                 "[--time TIME] [--se]\n");
    gp_cli_nd_export_usage(out);
}

static void moments(const gp_nd_result *r, int se, FILE *out) {
    int d = r->d;
    fprintf(out, "t,mass");
    for (int a = 0; a < d; a++)
        fprintf(out, ",mean_%s", r->coord[a]);
    for (int a = 0; a < d; a++)
        fprintf(out, ",var_%s", r->coord[a]);
    for (int a = 0; a < d; a++)
        for (int b = a + 1; b < d; b++)
            fprintf(out, ",cov_%s_%s", r->coord[a], r->coord[b]);
    if (se) {
        fprintf(out, ",mass_se");
        for (int a = 0; a < d; a++)
            fprintf(out, ",mean_%s_se", r->coord[a]);
        for (int a = 0; a < d; a++)
            fprintf(out, ",var_%s_se", r->coord[a]);
        for (int a = 0; a < d; a++)
            for (int b = a + 1; b < d; b++)
                fprintf(out, ",cov_%s_%s_se", r->coord[a], r->coord[b]);
    }
    fprintf(out, "\n");
    for (int k = 0; k < r->n_frames; k++) {
        const gp_nd_frame *f = &r->frames[k];
        fprintf(out, "%.17g,%.17g", f->t, f->mass);
        for (int a = 0; a < d; a++)
            fprintf(out, ",%.17g", f->mean[a]);
        for (int a = 0; a < d; a++)
            fprintf(out, ",%.17g", f->cov[a * d + a]);
        for (int a = 0; a < d; a++)
            for (int b = a + 1; b < d; b++)
                fprintf(out, ",%.17g", f->cov[a * d + b]);
        if (se) {
            fprintf(out, ",%.17g", f->mass_se);
            for (int a = 0; a < d; a++)
                fprintf(out, ",%.17g", f->mean_se ? f->mean_se[a] : 0.0);
            for (int a = 0; a < d; a++)
                fprintf(out, ",%.17g", f->cov_se ? f->cov_se[a * d + a] : 0.0);
            for (int a = 0; a < d; a++)
                for (int b = a + 1; b < d; b++)
                    fprintf(out, ",%.17g", f->cov_se ? f->cov_se[a * d + b] : 0.0);
        }
        fprintf(out, "\n");
    }
}

/* The marginal of axes ax[0] (and ax[1] if n == 2) of frame k. */
static void marginal(const gp_nd_result *r, int k, const int *ax, int n, int se, FILE *out) {
    const gp_nd_frame *f = &r->frames[k];
    se = se && f->marginal1_se;
    if (n == 1) {
        int a = ax[0];
        const double *p = f->marginal1 + r->m1_offset[a];
        const double *s = se ? f->marginal1_se + r->m1_offset[a] : NULL;
        fprintf(out, "%s,p%s\n", r->coord[a], se ? ",p_se" : "");
        for (int i = 0; i < r->n[a]; i++) {
            fprintf(out, "%.17g,%.17g", gp_nd_result_point(r, a, i), p[i]);
            if (s)
                fprintf(out, ",%.17g", s[i]);
            fprintf(out, "\n");
        }
        return;
    }
    int a = ax[0], b = ax[1], swap = a > b;
    int lo = swap ? b : a, hi = swap ? a : b, pi = gp_nd_pair_index(r->d, a, b);
    const double *p = f->marginal2 + r->m2_offset[pi];
    const double *s = se ? f->marginal2_se + r->m2_offset[pi] : NULL;
    fprintf(out, "%s,%s,p%s\n", r->coord[a], r->coord[b], se ? ",p_se" : "");
    for (int j = 0; j < r->n[b]; j++) /* a fastest, as asked */
        for (int i = 0; i < r->n[a]; i++) {
            long il = swap ? j : i, ih = swap ? i : j; /* indices along lo and hi */
            long at = il + (long)r->n[lo] * ih;
            (void)hi;
            fprintf(out, "%.17g,%.17g,%.17g", gp_nd_result_point(r, a, i),
                    gp_nd_result_point(r, b, j), p[at]);
            if (s)
                fprintf(out, ",%.17g", s[at]);
            fprintf(out, "\n");
        }
}

/* "x1" or "x1,v2" into axis indices; returns the count, or -1 after the message. */
static int parse_axes(const gp_nd_result *r, const char *path, const char *text, int *ax) {
    char buf[64];
    snprintf(buf, sizeof buf, "%s", text);
    int n = 0;
    for (char *tok = strtok(buf, ","); tok; tok = strtok(NULL, ",")) {
        if (n == 2) {
            fprintf(stderr, "gearpi " CMD ": --axes names one or two coordinates\n");
            return -1;
        }
        int a = gp_nd_result_axis(r, tok);
        if (a < 0) {
            fprintf(stderr, "gearpi " CMD ": %s: no coordinate '%s' (it has", path, tok);
            for (int i = 0; i < r->d; i++)
                fprintf(stderr, " %s", r->coord[i]);
            fprintf(stderr, ")\n");
            return -1;
        }
        ax[n++] = a;
    }
    if (n == 2 && ax[0] == ax[1]) {
        fprintf(stderr, "gearpi " CMD ": --axes %s names one coordinate twice\n", text);
        return -1;
    }
    if (n == 0)
        fprintf(stderr, "gearpi " CMD ": --axes needs one or two coordinates\n");
    return n ? n : -1;
}

/* The reliability table per mesh (reliability) or the impact-speed densities (speeds). */
static void reliability(const gp_nd_result *r, int se, int speeds, FILE *out) {
    if (speeds)
        fprintf(out, "mesh,t,u,back,recontact\n");
    else {
        fprintf(out, "mesh,t");
        for (int c = 0; c < GP_ND_REL_COLUMNS; c++)
            fprintf(out, ",%s", gp_nd_rel_column_name(c));
        for (int c = 0; se && c < GP_ND_REL_COLUMNS; c++)
            fprintf(out, ",%s_se", gp_nd_rel_column_name(c));
        fprintf(out, "\n");
    }
    for (int i = 0; i < r->n_meshes; i++) {
        int av = r->mesh[i].v_axis;
        double du = fmax(fabs(r->lo[av]), fabs(r->hi[av])) / GP_IMPACT_BINS;
        for (int k = 0; k < r->n_frames; k++) {
            const gp_nd_mesh_rel *q = &r->frames[k].mesh_rel[i];
            if (speeds) {
                for (int b = 0; b < GP_IMPACT_BINS; b++)
                    fprintf(out, "%s,%.17g,%.17g,%.17g,%.17g\n", r->mesh[i].name, r->frames[k].t,
                            (b + 0.5) * du, q->back_speed[b], q->recontact_speed[b]);
                continue;
            }
            double v[GP_ND_REL_COLUMNS];
            fprintf(out, "%s,%.17g", r->mesh[i].name, r->frames[k].t);
            for (int e = 0; e <= se; e++) {
                gp_nd_rel_columns(q, e, v);
                for (int c = 0; c < GP_ND_REL_COLUMNS; c++)
                    fprintf(out, ",%.17g", v[c]);
            }
            fprintf(out, "\n");
        }
    }
}

int gp_cmd_export_nd(int argc, char **argv) {
    static const struct option longopts[] = {
        {"what", required_argument, NULL, 'w'}, {"time", required_argument, NULL, 't'},
        {"axes", required_argument, NULL, 'a'}, {"se", no_argument, NULL, 'e'},
        {"help", no_argument, NULL, 'h'},       {NULL, 0, NULL, 0}};
    const char *what = NULL, *time_text = NULL, *axes = NULL;
    int se = 0, opt;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "w:t:a:h", longopts, NULL)) != -1) {
        switch (opt) {
        case 'w':
            what = optarg;
            break;
        case 't':
            time_text = optarg;
            break;
        case 'a':
            axes = optarg;
            break;
        case 'e':
            se = 1;
            break;
        default:
            return gp_cli_usage_exit(opt, usage);
        }
    }
    if (gp_cli_operands(CMD, argc - optind, 1, "one result file", usage))
        return 2;
    int is_moments = what && !strcmp(what, "moments"), is_marginal = what && !strcmp(what, "marginal");
    int is_rel = what && !strcmp(what, "reliability"), is_speed = what && !strcmp(what, "impact-speed");
    if (!is_moments && !is_marginal && !is_rel && !is_speed) {
        fprintf(stderr, "gearpi " CMD ": a d-dimensional result has the tables moments, "
                "marginal (--axes A or A,B), reliability and impact-speed; %s%s\n",
                what ? "not " : "no --what given", what ? what : "");
        return 2;
    }
    if (is_marginal && !axes) {
        fprintf(stderr, "gearpi " CMD ": --what marginal needs --axes A or --axes A,B\n");
        return 2;
    }
    const char *path = argv[optind];
    gp_nd_result r;
    gp_error err;
    gp_error_clear(&err);
    if (gp_nd_result_read_h5(path, &r, &err) != GP_OK)
        return gp_cli_fail(CMD, &err);
    int status = 0;
    if (is_moments) {
        moments(&r, se, stdout);
    } else if (is_rel || is_speed) {
        if (r.n_meshes <= 0) {
            fprintf(stderr, "gearpi " CMD ": %s has no reliability per mesh (model %s: the "
                    "two-stage train and the pairs under an OU load have meshes)\n", path,
                    r.model);
            status = 1;
        } else
            reliability(&r, se && r.has_se, is_speed, stdout);
    } else {
        int ax[2], n = parse_axes(&r, path, axes, ax), k = -1;
        if (n < 0)
            status = 2;
        if (!status && time_text) {
            double t;
            if (gp_parse_time(time_text, r.period, &t, &err) != GP_OK)
                status = gp_cli_fail(CMD, &err);
            else if ((k = gp_nd_result_find_frame(&r, t, TIME_TOL_PERIODS * r.period)) < 0) {
                fprintf(stderr, "gearpi " CMD ": %s: no output time at %s; it has", path,
                        time_text);
                for (int i = 0; i < r.n_frames; i++)
                    fprintf(stderr, " %.10g", r.frames[i].t);
                fprintf(stderr, "\n");
                status = 1;
            }
        } else if (!status) {
            if (r.n_frames == 1)
                k = 0;
            else {
                fprintf(stderr, "gearpi " CMD ": %s: --what marginal needs --time (%d output "
                        "times)\n", path, r.n_frames);
                status = 2;
            }
        }
        if (!status)
            marginal(&r, k, ax, n, se, stdout);
    }
    gp_nd_result_free(&r);
    if (!status && (fflush(stdout) != 0 || ferror(stdout))) {
        fprintf(stderr, "gearpi " CMD ": writing the output failed\n");
        status = 1;
    }
    return status;
}
