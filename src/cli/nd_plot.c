/* gearpi plot of d-dimensional results: the 2-D marginal of a pair of coordinates as a map
 * or a surface (one or two results side by side), the 1-D marginals of the pair's two
 * coordinates, and the 1-D marginals of every coordinate (one panel each), PI as lines and
 * MC as histogram steps, overlaid. Each result's pair is seen as a 2-D result on bins
 * centred on its grid points and drawn by plot.h with the coordinates' names on the axes.
 * 2-D results (x, v) may be given beside them (a model under white noise beside the same
 * model under coloured noise): their x and v stand for the coordinates of those names. */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "cli/nd_commands.h"
#include "gearpi/h5.h"
#include "gearpi/nd_h5.h"
#include "gearpi/plot.h"

#define CMD "plot"
#define TIME_TOL_PERIODS 1e-6

static void usage(FILE *out) {
    fprintf(out,
            "usage: gearpi plot RESULT.h5 [OTHER.h5]... [-o BASE[.EXT]] [--kind KIND[,KIND]...]\n"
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
            "  marginals-all  p(c) for every coordinate c of the first result, one panel each,\n"
            "             all results overlaid (--log: logarithmic p axis, the tails)\n"
            "default: map and marginals; with several kinds the figures are BASE-KIND.EXT.\n"
            "A 2-D result (x, v) may stand beside d-dimensional ones: its x and v are the\n"
            "coordinates of those names (--axes x,v for map and marginals; marginals-all\n"
            "draws it in the panels x and v), e.g. a case under white noise beside the same\n"
            "case under an Ornstein-Uhlenbeck load (docs/MODELS.md §8.2).\n"
            "Examples: gearpi plot c7-pi.h5 c7-mc.h5 --axes x1,v2 --time 50 -o c7\n"
            "          gearpi plot c5-pi.h5 c5-mc.h5 -k marginals-all --log --time 20T -o c5\n"
            "          gearpi plot c6-pi.h5 c3a-pi.h5 --axes x,v --time 40T -k map -o c6-c3a\n");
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

#define N_VIEWS (GP_ND_RESULT_MAX_DIM + 1)
#define VIEW(i, c) ((size_t)(i) * N_VIEWS + (size_t)(c))

/* One input: a d-dimensional result or a 2-D one (x, v). */
typedef struct input {
    int nd;
    gp_nd_result r;
    gp_result g;
} input;

/* Coordinate of the name of a 2-D result: 0 (x), 1 (v) or -1. */
static int flat_axis(const char *name) { return !strcmp(name, "x") ? 0 : !strcmp(name, "v") ? 1 : -1; }

static void input_free(input *in) {
    if (in->nd)
        gp_nd_result_free(&in->r);
    else
        gp_result_free(&in->g);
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
    int n_legend = 0, no_run = 0, format_given = 0, opt;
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
            format_given = 1;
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
    input *in = calloc((size_t)n, sizeof *in);
    /* the views of input i as 2-D results: VIEW(i, 0) the pair --axes, VIEW(i, c + 1) its
       coordinate c as x */
    gp_result *views = calloc((size_t)n * N_VIEWS, sizeof *views);
    char *viewed = calloc((size_t)n * N_VIEWS, 1);
    gp_plot_panel *panels = calloc(GP_ND_RESULT_MAX_DIM, sizeof *panels);
    const gp_result *vp[GP_PLOT_MAX_INPUTS];
    int frames[GP_PLOT_MAX_INPUTS] = {0}, loaded = 0, rc = 1;
    gp_error err;
    gp_error_clear(&err);
    if (!in || !views || !viewed || !panels) {
        fprintf(stderr, "gearpi " CMD ": out of memory\n");
        goto done;
    }
    for (; loaded < n; loaded++) {
        const char *path = argv[optind + loaded];
        in[loaded].nd = gp_nd_result_probe_h5(path);
        gp_status st = in[loaded].nd ? gp_nd_result_read_h5(path, &in[loaded].r, &err)
                                     : gp_result_read_h5(path, &in[loaded].g, &err);
        if (st != GP_OK) {
            gp_cli_fail(CMD, &err);
            goto done;
        }
    }
    int i0 = 0; /* the first d-dimensional input names the coordinates */
    while (i0 < n && !in[i0].nd)
        i0++;
    if (i0 == n) {
        fprintf(stderr, "gearpi " CMD ": no d-dimensional result among the inputs\n");
        goto done;
    }
    const gp_nd_result *r0 = &in[i0].r;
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
                    argv[optind + i0]);
            goto done;
        }
    }
    double t = r0->frames[r0->n_frames - 1].t;
    if (time_text && gp_parse_time(time_text, r0->period, &t, &err) != GP_OK) {
        gp_cli_fail(CMD, &err);
        goto done;
    }
    double tol = TIME_TOL_PERIODS * r0->period;
    int pair_ok = 1; /* every input has the pair (a, b) */
    for (int i = 0; i < n; i++) {
        const char *path = argv[optind + i];
        if (!in[i].nd) {
            frames[i] = gp_result_find_frame(&in[i].g, t, tol);
            if (frames[i] < 0) {
                fprintf(stderr, "gearpi " CMD ": %s: no output time at t = %.10g\n", path, t);
                goto done;
            }
            vp[i] = &in[i].g;
            if (flat_axis(r0->coord[a]) != 0 || flat_axis(r0->coord[b]) != 1)
                pair_ok = 0;
            continue;
        }
        const gp_nd_result *r = &in[i].r;
        int k = gp_nd_result_find_frame(r, t, tol);
        if (k < 0) {
            fprintf(stderr, "gearpi " CMD ": %s: no output time at t = %.10g\n", path, t);
            goto done;
        }
        int ia = gp_nd_result_axis(r, r0->coord[a]), ib = gp_nd_result_axis(r, r0->coord[b]);
        if (ia >= 0 && ib >= 0) {
            if (pair_view(r, k, ia, ib, &views[VIEW(i, 0)], &err) != GP_OK) {
                gp_cli_fail(CMD, &err);
                goto done;
            }
            viewed[VIEW(i, 0)] = 1;
        } else {
            pair_ok = 0;
        }
        for (int c = 0; c < r0->d; c++) { /* view c + 1: coordinate c as x */
            int ca = gp_nd_result_axis(r, r0->coord[c]);
            if (ca < 0 || r->d < 2)
                continue;
            if (pair_view(r, k, ca, ca == 0 ? 1 : 0, &views[VIEW(i, c + 1)], &err) != GP_OK) {
                gp_cli_fail(CMD, &err);
                goto done;
            }
            viewed[VIEW(i, c + 1)] = 1;
        }
        vp[i] = &views[VIEW(i, 0)];
        frames[i] = 0;
    }
    /* the panels of marginals-all: coordinate c of the first d-dimensional input */
    for (int c = 0; c < r0->d; c++) {
        gp_plot_panel *p = &panels[c];
        p->axis = r0->coord[c];
        for (int i = 0; i < n; i++) {
            if (!in[i].nd) {
                int w = flat_axis(r0->coord[c]);
                if (w >= 0) {
                    p->results[i] = &in[i].g;
                    p->frames[i] = frames[i];
                    p->which[i] = w;
                }
            } else if (viewed[VIEW(i, c + 1)]) {
                p->results[i] = &views[VIEW(i, c + 1)];
            }
        }
    }
    o.axis_x = r0->coord[a];
    o.axis_v = r0->coord[b];
    o.labels = n_legend ? legend : NULL;
    char base[4096];
    if (out) { /* an extension .png, .svg or .pdf is taken off and sets the format */
        snprintf(base, sizeof base, "%s", out);
        char *dot = strrchr(base, '.');
        gp_plot_format f;
        if (dot && !strchr(dot, '/') && !gp_plot_format_parse(dot + 1, &f)) {
            if (format_given && f != o.format) {
                fprintf(stderr, "gearpi " CMD ": -o %s does not match --format %s\n", out,
                        gp_plot_format_name(o.format));
                goto done;
            }
            *dot = '\0';
            o.format = f;
        }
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
        gp_plot_kind kind = GP_PLOT_MARGINALS;
        int all = !strcmp(k, "marginals-all");
        if (!all && (gp_plot_kind_parse(k, &kind) ||
                     (kind != GP_PLOT_MAP && kind != GP_PLOT_SURFACE && kind != GP_PLOT_MARGINALS))) {
            fprintf(stderr, "gearpi " CMD ": kind '%s': a d-dimensional result has map, surface, "
                    "marginals and marginals-all\n", k);
            goto done;
        }
        if (!all && !pair_ok) {
            fprintf(stderr, "gearpi " CMD ": kind '%s': not every input has the coordinates %s "
                    "and %s (a 2-D result has x and v)\n", k, r0->coord[a], r0->coord[b]);
            goto done;
        }
        char kb[4200];
        if (n_kinds == 1)
            snprintf(kb, sizeof kb, "%s", base);
        else
            snprintf(kb, sizeof kb, "%s-%s", base, k);
        gp_status st;
        if (all) {
            st = gp_plot_marginal_panels(panels, r0->d, n, &o, kb, &err);
        } else if (kind == GP_PLOT_MARGINALS) {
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
    if (views && viewed)
        for (int i = 0; i < n * N_VIEWS; i++)
            if (viewed[i])
                gp_result_free(&views[i]);
    for (int i = 0; i < loaded; i++)
        input_free(&in[i]);
    free(in);
    free(views);
    free(viewed);
    free(panels);
    return rc;
}
