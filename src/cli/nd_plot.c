/* gearpi plot of d-dimensional results: the 2-D marginal of a pair of coordinates as a map
 * or a surface (one or two results side by side) and the 1-D marginals of the pair's two
 * coordinates with PI as lines and MC as histogram steps, overlaid. Each result's pair is
 * seen as a 2-D result on bins centred on its grid points and drawn by plot.h with the
 * coordinates' names on the axes. */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "cli/nd_commands.h"
#include "gearpi/plot.h"

#define CMD "plot"
#define TIME_TOL_PERIODS 1e-6

static void usage(FILE *out) {
    fprintf(out,
            "usage: gearpi plot RESULT.h5 [OTHER.h5]... [-o BASE] [--kind KIND[,KIND]...]\n"
            "                   [--axes A,B] [--time TIME] [--log] [--format png|svg|pdf]\n"
            "                   [--legend TEXT]... [--name NAME] [--title TEXT] [--no-run]\n"
            "   (d-dimensional results of docs/MODELS.md §8)\n"
            "\n"
            "Draws the 2-D marginal p(A, B) of the pair of coordinates --axes A,B (default: the\n"
            "first displacement and the first velocity, x1,v1) and the 1-D marginals p(A) and\n"
            "p(B) with gnuplot, as for 2-D results (BASE.dat, BASE.gp beside the figure):\n"
            "  map        p(A, B) as a heat map with contours (one or two results side by side)\n"
            "  surface    p(A, B) as a surface\n"
            "  marginals  p(A) and p(B), all results overlaid: PI as lines, MC as histogram\n"
            "             steps (bins centred on the grid points)\n"
            "default: map and marginals; with several kinds the figures are BASE-KIND.EXT.\n"
            "Example: gearpi plot c7-pi.h5 c7-mc.h5 --axes x1,v2 --time 50 -o c7\n");
}

/* Result r's pair (a, b) at frame k as a one-frame 2-D result in g (display: bins centred on
 * the points; joint x = a fastest; marginals of a and b; moments of the pair). */
static gp_status pair_view(const gp_nd_result *r, int k, int a, int b, gp_result *g,
                           gp_error *err) {
    double ha = (r->hi[a] - r->lo[a]) / (r->n[a] - 1), hb = (r->hi[b] - r->lo[b]) / (r->n[b] - 1);
    gp_display d = {r->n[a], r->n[b], r->lo[a] - ha / 2, r->hi[a] + ha / 2, r->lo[b] - hb / 2,
                    r->hi[b] + hb / 2};
    gp_status st = gp_result_alloc(g, &d, 1, 0, r->has_se, err);
    if (st != GP_OK)
        return st;
    memcpy(g->method, r->method, sizeof g->method);
    g->method[sizeof g->method - 1] = 0;
    snprintf(g->scheme, sizeof g->scheme, "%s", r->scheme);
    snprintf(g->noise_given, sizeof g->noise_given, "D");
    g->period = r->period;
    g->dt = r->dt;
    g->samples = r->samples;
    g->seed = r->seed;
    const gp_nd_frame *f = &r->frames[k];
    gp_frame *o = &g->frames[0];
    o->t = f->t;
    o->mass = f->mass;
    int dd = r->d;
    o->mean[0] = f->mean[a];
    o->mean[1] = f->mean[b];
    o->cov[0] = f->cov[a * dd + a];
    o->cov[1] = f->cov[a * dd + b];
    o->cov[2] = f->cov[b * dd + b];
    int p = gp_nd_pair_index(dd, a, b), swap = a > b;
    const double *m2 = f->marginal2 + r->m2_offset[p];
    const double *s2 = f->marginal2_se ? f->marginal2_se + r->m2_offset[p] : NULL;
    int nlo = r->n[swap ? b : a];
    for (int j = 0; j < r->n[b]; j++)
        for (int i = 0; i < r->n[a]; i++) {
            long at = swap ? j + (long)nlo * i : i + (long)nlo * j;
            o->joint[(size_t)j * r->n[a] + i] = m2[at];
            if (s2 && o->joint_se)
                o->joint_se[(size_t)j * r->n[a] + i] = s2[at];
        }
    memcpy(o->marginal_x, f->marginal1 + r->m1_offset[a], sizeof(double) * r->n[a]);
    memcpy(o->marginal_v, f->marginal1 + r->m1_offset[b], sizeof(double) * r->n[b]);
    if (f->marginal1_se && o->marginal_x_se) {
        memcpy(o->marginal_x_se, f->marginal1_se + r->m1_offset[a], sizeof(double) * r->n[a]);
        memcpy(o->marginal_v_se, f->marginal1_se + r->m1_offset[b], sizeof(double) * r->n[b]);
    }
    return GP_OK;
}

static int draw(const char *base, gp_plot_format fmt, int no_run) {
    char figure[4200], script[4300], log[8192];
    gp_error err;
    gp_error_clear(&err);
    if (gp_plot_figure_path(base, fmt, figure, sizeof figure, &err))
        return gp_cli_fail(CMD, &err);
    snprintf(script, sizeof script, "%s.gp", base);
    if (no_run) {
        printf("%s\n", script);
        return 0;
    }
    const char *program = getenv("GEARPI_GNUPLOT");
    if (gp_plot_run(program && *program ? program : NULL, script, figure, log, sizeof log,
                    &err) != GP_OK)
        return gp_cli_fail(CMD, &err);
    printf("%s\n", figure);
    return 0;
}

int gp_cmd_plot_nd(int argc, char **argv) {
    static const struct option longopts[] = {
        {"out", required_argument, NULL, 'o'},    {"kind", required_argument, NULL, 'k'},
        {"axes", required_argument, NULL, 'a'},   {"time", required_argument, NULL, 't'},
        {"log", no_argument, NULL, 'l'},          {"format", required_argument, NULL, 'f'},
        {"legend", required_argument, NULL, 'g'}, {"name", required_argument, NULL, 'n'},
        {"title", required_argument, NULL, 'T'},  {"no-run", no_argument, NULL, 'r'},
        {"help", no_argument, NULL, 'h'},         {NULL, 0, NULL, 0}};
    const char *out = NULL, *kinds = "map,marginals", *axes = NULL, *time_text = NULL;
    const char *legend[GP_PLOT_MAX_INPUTS] = {NULL};
    int n_legend = 0, no_run = 0, opt;
    gp_plot_opts o;
    gp_plot_opts_default(&o);
    optind = 1;
    while ((opt = getopt_long(argc, argv, "o:k:a:t:f:h", longopts, NULL)) != -1) {
        switch (opt) {
        case 'o': out = optarg; break;
        case 'k': kinds = optarg; break;
        case 'a': axes = optarg; break;
        case 't': time_text = optarg; break;
        case 'l': o.log_scale = 1; break;
        case 'r': no_run = 1; break;
        case 'n': o.name = optarg; break;
        case 'T': o.title = optarg; break;
        case 'g':
            if (n_legend < GP_PLOT_MAX_INPUTS)
                legend[n_legend++] = optarg;
            break;
        case 'f':
            if (gp_plot_format_parse(optarg, &o.format)) {
                fprintf(stderr, "gearpi " CMD ": unknown format '%s' (png, svg or pdf)\n", optarg);
                return 2;
            }
            break;
        default:
            return gp_cli_usage_exit(opt, usage);
        }
    }
    int n = argc - optind;
    if (n < 1 || n > GP_PLOT_MAX_INPUTS) {
        fprintf(stderr, "gearpi " CMD ": one to %d results\n", GP_PLOT_MAX_INPUTS);
        return 2;
    }
    gp_nd_result res[GP_PLOT_MAX_INPUTS];
    gp_result views[GP_PLOT_MAX_INPUTS];
    const gp_result *vp[GP_PLOT_MAX_INPUTS];
    int frames[GP_PLOT_MAX_INPUTS] = {0}, loaded = 0, viewed = 0, rc = 1;
    memset(res, 0, sizeof res);
    memset(views, 0, sizeof views);
    gp_error err;
    gp_error_clear(&err);
    for (; loaded < n; loaded++)
        if (gp_nd_result_read_h5(argv[optind + loaded], &res[loaded], &err) != GP_OK) {
            gp_cli_fail(CMD, &err);
            goto done;
        }
    const gp_nd_result *r0 = &res[0];
    int a = 0, b = r0->d > 1 ? r0->d / 2 : 0; /* x1, v1 */
    if (axes) {
        char buf[64], *comma;
        snprintf(buf, sizeof buf, "%s", axes);
        comma = strchr(buf, ',');
        if (comma)
            *comma = '\0';
        a = gp_nd_result_axis(r0, buf);
        b = comma ? gp_nd_result_axis(r0, comma + 1) : -1;
        if (a < 0 || b < 0 || a == b) {
            fprintf(stderr, "gearpi " CMD ": --axes %s: two different coordinates of %s\n", axes,
                    argv[optind]);
            goto done;
        }
    }
    double t = r0->frames[r0->n_frames - 1].t;
    if (time_text && gp_parse_time(time_text, r0->period, &t, &err) != GP_OK) {
        gp_cli_fail(CMD, &err);
        goto done;
    }
    for (int i = 0; i < n; i++) {
        if (res[i].d != r0->d || gp_nd_result_axis(&res[i], r0->coord[a]) != a ||
            gp_nd_result_axis(&res[i], r0->coord[b]) != b) {
            fprintf(stderr, "gearpi " CMD ": %s has other coordinates than %s\n",
                    argv[optind + i], argv[optind]);
            goto done;
        }
        frames[i] = gp_nd_result_find_frame(&res[i], t, TIME_TOL_PERIODS * r0->period);
        if (frames[i] < 0) {
            fprintf(stderr, "gearpi " CMD ": %s: no output time at t = %.10g\n",
                    argv[optind + i], t);
            goto done;
        }
        if (pair_view(&res[i], frames[i], a, b, &views[i], &err) != GP_OK) {
            gp_cli_fail(CMD, &err);
            goto done;
        }
        viewed++;
        vp[i] = &views[i];
        frames[i] = 0;
    }
    o.axis_x = r0->coord[a];
    o.axis_v = r0->coord[b];
    o.labels = n_legend ? legend : NULL;
    char base[4096];
    if (out) {
        snprintf(base, sizeof base, "%s", out);
    } else {
        snprintf(base, sizeof base, "%s", argv[optind]);
        char *dot = strrchr(base, '.');
        if (dot && !strcmp(dot, ".h5"))
            *dot = '\0';
    }
    char list[256];
    snprintf(list, sizeof list, "%s", kinds);
    int n_kinds = 1;
    for (const char *c = list; *c; c++)
        n_kinds += *c == ',';
    for (char *save = NULL, *k = strtok_r(list, ",", &save); k; k = strtok_r(NULL, ",", &save)) {
        gp_plot_kind kind;
        if (gp_plot_kind_parse(k, &kind) ||
            (kind != GP_PLOT_MAP && kind != GP_PLOT_SURFACE && kind != GP_PLOT_MARGINALS)) {
            fprintf(stderr, "gearpi " CMD ": kind '%s': a d-dimensional result has map, surface "
                    "and marginals\n", k);
            goto done;
        }
        char kb[4200];
        if (n_kinds == 1)
            snprintf(kb, sizeof kb, "%s", base);
        else
            snprintf(kb, sizeof kb, "%s-%s", base, k);
        gp_status st;
        if (kind == GP_PLOT_MARGINALS) {
            st = gp_plot_marginals(kind, vp, frames, n, &o, kb, &err);
        } else {
            if (n > 2) {
                fprintf(stderr, "gearpi " CMD ": a %s shows one or two results\n", k);
                goto done;
            }
            st = gp_plot_density(kind, vp, frames, n, NULL, 0, &o, kb, &err);
        }
        if (st != GP_OK) {
            gp_cli_fail(CMD, &err);
            goto done;
        }
        if (draw(kb, o.format, no_run))
            goto done;
    }
    rc = 0;
done:
    for (int i = 0; i < viewed; i++)
        gp_result_free(&views[i]);
    for (int i = 0; i < loaded; i++)
        gp_nd_result_free(&res[i]);
    return rc;
}
