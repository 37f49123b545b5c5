/* gearpi export of a d-dimensional result (docs/MODELS.md §8.5): the moments table
 * (t, mass, mean_<c>..., var_<c>..., cov_<a>_<b>... for a before b) and the 1-D or 2-D
 * marginal of the coordinates named by --axes, the reliability table per mesh and the
 * impact-speed densities, as CSV on stdout; with --units physical (a result of a
 * [physical] case, docs/UNITS.md) the moments and marginals in s, um, m/s (and N for
 * the load eta), each column name ending in its unit and the densities per those units. */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"
#include "cli/nd_commands.h"

#define CMD "export"
#define TIME_TOL_PERIODS 1e-6
#define UM 1e-6 /* displacements in micrometres, as the 2-D tables */

/* The unit of each column: a coordinate's SI factor and name (x: um, v: m/s, eta: N),
 * the time's; all 1 and "" in dimensionless units. */
typedef struct {
    int physical;
    double t, f[GP_ND_RESULT_MAX_DIM];
    char name[GP_ND_RESULT_MAX_DIM][8];
} units;

static void units_of(const gp_nd_result *r, int physical, units *u) {
    memset(u, 0, sizeof *u);
    u->physical = physical;
    u->t = physical ? r->physical.time : 1;
    for (int a = 0; a < r->d; a++) {
        const char *c = r->coord[a];
        u->f[a] = 1;
        if (!physical)
            continue;
        if (c[0] == 'x')
            u->f[a] = r->physical.length / UM, snprintf(u->name[a], 8, "um");
        else if (c[0] == 'v')
            u->f[a] = r->physical.velocity, snprintf(u->name[a], 8, "m_s");
        else
            u->f[a] = r->physical.force_unit, snprintf(u->name[a], 8, "N");
    }
}

/* "_um", "_um2" (a squared), "_um_m_s" (a product), or "" in dimensionless units. */
static const char *unit1(const units *u, int a, char *buf) {
    snprintf(buf, 24, "%s%s", u->physical ? "_" : "", u->name[a]);
    return buf;
}

static const char *unit2(const units *u, int a, int b, char *buf) {
    if (!u->physical)
        buf[0] = '\0';
    else if (!strcmp(u->name[a], u->name[b])) /* um2, m2_s2 (m_s squared), N2 */
        snprintf(buf, 24, "_%s", !strcmp(u->name[a], "m_s") ? "m2_s2"
                                 : !strcmp(u->name[a], "um") ? "um2" : "N2");
    else
        snprintf(buf, 24, "_%s_%s", u->name[a], u->name[b]);
    return buf;
}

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
            "               output time; rates per unit time (PI: Rice's formula at t; MC:\n"
            "               counted over the window before t; --se: the _se columns after\n"
            "               them), then rate_separation_window, rate_recontact_window,\n"
            "               rate_back_impact_window, mean_back_speed_window (and their _se):\n"
            "               the means over (t - W, t], W = [mc] rate_window or T/100 in whole\n"
            "               steps (PI: the trapezoid rule over its steps; MC: its counts)\n"
            "  impact-speed mesh,t,u,back,recontact   the densities of the back-side impact\n"
            "               speed and of the re-contact speed at the bin centres u\n"
            "  steady       periods,residual,lambda1,depth,fell_back,stepped_periods   what\n"
            "               the steady-state solve found (gearpi pi --steady): periods of\n"
            "               the period map applied (the fall-back's stepped_periods among\n"
            "               them), the residual, the mass ratio lambda1 of a period, the\n"
            "               acceleration's depth, 1 if it fell back to stepping; one row\n"
            "  --units physical (a case with [physical]): t_s, x in um, v in m/s, the load\n"
            "               eta in N, the names ending in the unit (mean_x1_um, var_v1_m2_s2,\n"
            "               cov_x1_v1_um_m_s, x1_um,p_per_um); docs/UNITS.md\n"
            "  e.g. gearpi export c7.h5 --what marginal --axes x1,v2 --time 50\n"
            "       gearpi export c5.h5 --what reliability\n");
}

static void usage(FILE *out) {
    fprintf(out, "usage: gearpi export RESULT.h5 --what moments|marginal|reliability|impact-speed|steady "
                 "[--axes A[,B]] "
                 "[--time TIME] [--se] [--units dimensionless|physical]\n");
    gp_cli_nd_export_usage(out);
}

static void moments(const gp_nd_result *r, int se, const units *u, FILE *out) {
    int d = r->d;
    char b1[24], b2[24];
    fprintf(out, "t%s,mass", u->physical ? "_s" : "");
    for (int a = 0; a < d; a++)
        fprintf(out, ",mean_%s%s", r->coord[a], unit1(u, a, b1));
    for (int a = 0; a < d; a++)
        fprintf(out, ",var_%s%s", r->coord[a], unit2(u, a, a, b2));
    for (int a = 0; a < d; a++)
        for (int b = a + 1; b < d; b++)
            fprintf(out, ",cov_%s_%s%s", r->coord[a], r->coord[b], unit2(u, a, b, b2));
    if (se) {
        fprintf(out, ",mass_se");
        for (int a = 0; a < d; a++)
            fprintf(out, ",mean_%s_se%s", r->coord[a], unit1(u, a, b1));
        for (int a = 0; a < d; a++)
            fprintf(out, ",var_%s_se%s", r->coord[a], unit2(u, a, a, b2));
        for (int a = 0; a < d; a++)
            for (int b = a + 1; b < d; b++)
                fprintf(out, ",cov_%s_%s_se%s", r->coord[a], r->coord[b], unit2(u, a, b, b2));
    }
    fprintf(out, "\n");
    const double *f1 = u->f;
    for (int k = 0; k < r->n_frames; k++) {
        const gp_nd_frame *f = &r->frames[k];
        fprintf(out, "%.17g,%.17g", f->t * u->t, f->mass);
        for (int a = 0; a < d; a++)
            fprintf(out, ",%.17g", f->mean[a] * f1[a]);
        for (int a = 0; a < d; a++)
            fprintf(out, ",%.17g", f->cov[a * d + a] * f1[a] * f1[a]);
        for (int a = 0; a < d; a++)
            for (int b = a + 1; b < d; b++)
                fprintf(out, ",%.17g", f->cov[a * d + b] * f1[a] * f1[b]);
        if (se) {
            fprintf(out, ",%.17g", f->mass_se);
            for (int a = 0; a < d; a++)
                fprintf(out, ",%.17g", f->mean_se ? f->mean_se[a] * f1[a] : 0.0);
            for (int a = 0; a < d; a++)
                fprintf(out, ",%.17g", f->cov_se ? f->cov_se[a * d + a] * f1[a] * f1[a] : 0.0);
            for (int a = 0; a < d; a++)
                for (int b = a + 1; b < d; b++)
                    fprintf(out, ",%.17g",
                            f->cov_se ? f->cov_se[a * d + b] * f1[a] * f1[b] : 0.0);
        }
        fprintf(out, "\n");
    }
}

/* The marginal of axes ax[0] (and ax[1] if n == 2) of frame k. */
static void marginal(const gp_nd_result *r, int k, const int *ax, int n, int se,
                     const units *u, FILE *out) {
    const gp_nd_frame *f = &r->frames[k];
    char b1[24], b2[24], pu[32];
    se = se && f->marginal1_se;
    if (n == 1) {
        int a = ax[0];
        const double *p = f->marginal1 + r->m1_offset[a];
        const double *s = se ? f->marginal1_se + r->m1_offset[a] : NULL;
        double pf = 1 / u->f[a]; /* a density per the coordinate's unit */
        snprintf(pu, sizeof pu, "%s%s", u->physical ? "_per" : "", unit1(u, a, b1));
        fprintf(out, "%s%s,p%s", r->coord[a], unit1(u, a, b1), pu); /* p_se_per_UNIT too */
        fprintf(out, "%s%s\n", se ? ",p_se" : "", se ? pu : "");
        for (int i = 0; i < r->n[a]; i++) {
            fprintf(out, "%.17g,%.17g", gp_nd_result_point(r, a, i) * u->f[a], p[i] * pf);
            if (s)
                fprintf(out, ",%.17g", s[i] * pf);
            fprintf(out, "\n");
        }
        return;
    }
    int a = ax[0], b = ax[1], swap = a > b;
    int lo = swap ? b : a, pi = gp_nd_pair_index(r->d, a, b);
    const double *p = f->marginal2 + r->m2_offset[pi];
    const double *s = se ? f->marginal2_se + r->m2_offset[pi] : NULL;
    double pf = 1 / (u->f[a] * u->f[b]);
    snprintf(pu, sizeof pu, "%s%s", u->physical ? "_per" : "", unit2(u, a, b, b2));
    fprintf(out, "%s%s,", r->coord[a], unit1(u, a, b1));
    fprintf(out, "%s%s,p%s", r->coord[b], unit1(u, b, b1), pu);
    fprintf(out, "%s%s\n", se ? ",p_se" : "", se ? pu : "");
    for (int j = 0; j < r->n[b]; j++) /* a fastest, as asked */
        for (int i = 0; i < r->n[a]; i++) {
            long il = swap ? j : i, ih = swap ? i : j; /* indices along lo and hi */
            long at = il + (long)r->n[lo] * ih;
            fprintf(out, "%.17g,%.17g,%.17g", gp_nd_result_point(r, a, i) * u->f[a],
                    gp_nd_result_point(r, b, j) * u->f[b], p[at] * pf);
            if (s)
                fprintf(out, ",%.17g", s[at] * pf);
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
        for (int e = 0; e <= se; e++) /* the window's rates after all of those */
            for (int c = 0; c < GP_ND_REL_WINDOW_COLUMNS; c++)
                fprintf(out, ",%s%s", gp_nd_rel_window_column_name(c), e ? "_se" : "");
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
            for (int e = 0; e <= se; e++) {
                double wv[GP_ND_REL_WINDOW_COLUMNS];
                gp_nd_rel_window_columns(q, e, wv);
                for (int c = 0; c < GP_ND_REL_WINDOW_COLUMNS; c++)
                    fprintf(out, ",%.17g", wv[c]);
            }
            fprintf(out, "\n");
        }
    }
}

int gp_cmd_export_nd(int argc, char **argv) {
    static const struct option longopts[] = {
        {"what", required_argument, NULL, 'w'}, {"time", required_argument, NULL, 't'},
        {"axes", required_argument, NULL, 'a'}, {"se", no_argument, NULL, 'e'},
        {"units", required_argument, NULL, 'u'}, {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0}};
    const char *what = NULL, *time_text = NULL, *axes = NULL;
    int se = 0, physical = 0, opt;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "w:t:a:u:h", longopts, NULL)) != -1) {
        switch (opt) {
        case 'u':
            if ((physical = gp_cli_parse_units(CMD, optarg)) < 0)
                return 2;
            break;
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
    int is_steady = what && !strcmp(what, "steady");
    if (!is_moments && !is_marginal && !is_rel && !is_speed && !is_steady) {
        fprintf(stderr, "gearpi " CMD ": a d-dimensional result has the tables moments, "
                "marginal (--axes A or A,B), reliability, impact-speed and steady; %s%s\n",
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
    if (physical && !r.has_physical) {
        fprintf(stderr, "gearpi " CMD ": %s: --units physical: the result has no physical "
                "scales (its case had no [physical] section: give the gear data there, "
                "docs/UNITS.md)\n", path);
        gp_nd_result_free(&r);
        return 1;
    }
    units u;
    units_of(&r, physical, &u);
    if (is_moments) {
        moments(&r, se, &u, stdout);
    } else if (is_steady) {
        if (!r.steady.on) {
            fprintf(stderr, "gearpi " CMD ": %s: the run did not start from the periodic "
                    "steady state (gearpi pi --steady)\n", path);
            status = 1;
        } else
            printf("periods,residual,lambda1,depth,fell_back,stepped_periods\n%ld,%.17g,%.17g,"
                   "%d,%d,%ld\n", r.steady.applications, r.steady.residual, r.steady.lambda1,
                   r.steady.depth, r.steady.fell_back, r.steady_stepped_periods);
    } else if (is_rel || is_speed) {
        if (r.n_meshes <= 0) {
            fprintf(stderr, "gearpi " CMD ": %s has no reliability per mesh (model %s: the "
                    "two-stage train and the pairs under an OU load have meshes)\n", path,
                    r.model);
            status = 1;
        } else if (physical) {
            fprintf(stderr, "gearpi " CMD ": %s: --units physical: the reliability table of a "
                    "d-dimensional result is written dimensionless only (docs/TRAINS.md)\n",
                    path);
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
            marginal(&r, k, ax, n, se, &u, stdout);
    }
    gp_nd_result_free(&r);
    if (!status && (fflush(stdout) != 0 || ferror(stdout))) {
        fprintf(stderr, "gearpi " CMD ": writing the output failed\n");
        status = 1;
    }
    return status;
}
