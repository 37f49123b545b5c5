/* gearpi plot: figures of results (HDF5), deterministic responses (gearpi det
 * directories) and basin maps (gearpi basin directories) with gnuplot. A client of
 * plot.h: it reads the inputs, picks the output time, computes the deterministic mark
 * for --det with gp_model_flow, has the library write BASE.dat and BASE.gp, and runs
 * gnuplot on them (gp_plot_run). */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli/cli.h"
#include "cli/commands.h"
#include "cli/nd_commands.h"
#include "gearpi/case.h"
#include "gearpi/h5.h"
#include "gearpi/model.h"
#include "gearpi/plot.h"
#include "gearpi/sweep.h"

#define CMD "plot"
#define TIME_TOL_PERIODS 1e-6
#define MAX_KINDS GP_PLOT_KIND_COUNT

static void usage(FILE *out) {
    fprintf(out,
            "usage: gearpi plot INPUT [OTHER]... [-o BASE] [--kind KIND[,KIND]...] [--time TIME]\n"
            "                   [--log] [--format png|svg|pdf] [--mark X,V]... [--det CASE]\n"
            "                   [--case CASE] [--name NAME] [--title TEXT] [--size W,H]\n"
            "                   [--after TIME] [--legend TEXT]... [--set S.K=V]... [--no-run]\n"
            "                   [--units dimensionless|physical]\n"
            "\n"
            "Draws figures with gnuplot (cairo terminals). For every figure BASE.EXT it writes\n"
            "the data BASE.dat and the script BASE.gp beside it, then runs gnuplot on the\n"
            "script in that directory, so the figure can be restyled and redrawn with\n"
            "  cd DIR && gnuplot BASE.gp\n"
            "The paths of the figures are printed on stdout.\n"
            "\n"
            "INPUT is one of\n"
            "  RESULT.h5  a result of gearpi pi or gearpi mc; OTHER results are overlaid or\n"
            "             drawn beside it (PI against MC). Kinds:\n"
            "               map         joint density p(x, v) as a heat map with contours and\n"
            "                           the marks \"+\" (one or two results side by side)\n"
            "               surface     joint density as a surface (one or two results)\n"
            "               marginals   p(x) and p(v), all results overlaid (PI as lines, MC\n"
            "                           as histogram steps); marginal-x, marginal-v: one of them\n"
            "               survival    survival probability above the first-passage-time\n"
            "                           density, results with reliability.absorb overlaid\n"
            "             default: map, surface and marginals, and survival when INPUT has an\n"
            "             absorbing region\n"
            "  DIR        written by gearpi det -o DIR (history.csv, poincare.csv); OTHER\n"
            "             directories are overlaid. Kinds: history (x(t) above v(t)), phase\n"
            "             (v against x, states at t = kT as dots), poincare (x(kT), v(kT));\n"
            "             default: all three\n"
            "  DIR        written by gearpi basin -o DIR (map.csv, ...). Kind: basin (start\n"
            "             states coloured by attractor, attractors marked)\n"
            "  SWEEP.h5   written by gearpi sweep: the random frequency response over the\n"
            "             deterministic branches swept up and down (one figure)\n"
            "\n"
            "options:\n"
            "  -o, --out BASE     figure name without extension (an extension .png/.svg/.pdf is\n"
            "                     taken off and sets the format); with one --kind the figure is\n"
            "                     BASE.EXT, otherwise BASE-KIND.EXT for each kind. Default: the\n"
            "                     result's name without .h5, or DIR/plot\n"
            "  -k, --kind LIST    comma-separated kinds (see above)\n"
            "  -t, --time TIME    output time of the results (a number or a multiple of the\n"
            "                     period: 30T, 39.25T); default: the last one of INPUT. Every\n"
            "                     result needs an output time within 1e-6 T of it\n"
            "      --log          marginals: logarithmic p axis (tails); map, surface: colour\n"
            "                     by log10 p over 6 decades\n"
            "  -f, --format F     png (default), svg or pdf\n"
            "      --mark X,V     mark the state (X, V) with \"+\" on the density (repeatable)\n"
            "      --det CASE     mark the deterministic state at the output time: the noise-\n"
            "                     free flow of CASE from its [initial] mean at [time] start\n"
            "      --mark-label TEXT  legend of the marks (default \"deterministic state\")\n"
            "      --case CASE    take the case name and the period T from CASE (for titles;\n"
            "                     det and basin directories do not record them)\n"
            "      --set S.K=V    override a key of the --det and --case files (repeatable)\n"
            "      --name NAME    case name at the head of the titles (default: from --case or\n"
            "                     from INPUT's file name)\n"
            "      --title TEXT   the whole title instead\n"
            "      --size W,H     figure size in pixels (PDF: W/96 by H/96 inches)\n"
            "      --after TIME   det kinds: draw only t >= TIME (leave out the transient)\n"
            "      --legend TEXT  legend (and panel title) of the next input, in order\n"
            "                     (repeatable; default: \"PI (scheme)\", \"MC (...)\", or the\n"
            "                     det directory)\n"
            "      --units U      dimensionless (default) or physical, for results and sweeps of\n"
            "                     a case with [physical] (docs/UNITS.md): x in um, v in m/s,\n"
            "                     the densities per those units, the first-passage density per\n"
            "                     second, axis labels with the units (--mark X,V and --det stay\n"
            "                     dimensionless and are converted); times stay in periods T;\n"
            "                     a sweep figure's displacements in um\n"
            "      --no-run       write BASE.dat and BASE.gp only; do not run gnuplot\n"
            "  -h, --help         this text\n"
            "\n"
            "Titles carry the case name, the method and scheme, and the time in periods T.\n"
            "The program run is gnuplot from PATH, or $GEARPI_GNUPLOT if set.\n"
            "Example: gearpi plot c3b-pi.h5 c3b-mc.h5 --time 30T --det examples/c3b.ini -o c3b\n");
    gp_cli_nd_usage(out, "plot");
}

typedef enum { IN_RESULT = 0, IN_DET, IN_BASIN } input_type;

static const char *const type_names[] = {"result", "det directory", "basin directory"};

static int file_exists(const char *dir, const char *name) {
    char path[4200];
    struct stat sb;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return stat(path, &sb) == 0 && S_ISREG(sb.st_mode);
}

/* Classify an input path; -1 (with a message) if it is none of the three. */
static int classify(const char *path, input_type *t) {
    struct stat sb;
    if (stat(path, &sb) != 0) {
        fprintf(stderr, "gearpi " CMD ": %s: %s\n", path, strerror(errno));
        return -1;
    }
    if (S_ISDIR(sb.st_mode)) {
        if (file_exists(path, "map.csv")) {
            *t = IN_BASIN;
            return 0;
        }
        if (file_exists(path, "history.csv") || file_exists(path, "poincare.csv")) {
            *t = IN_DET;
            return 0;
        }
        fprintf(stderr,
                "gearpi " CMD ": %s: a directory without map.csv (gearpi basin) or history.csv "
                "(gearpi det)\n",
                path);
        return -1;
    }
    *t = IN_RESULT;
    return 0;
}

static int kind_fits(gp_plot_kind k, input_type t) {
    switch (t) {
    case IN_RESULT:
        return k <= GP_PLOT_MARGINAL_V || k == GP_PLOT_SURVIVAL;
    case IN_DET:
        return k == GP_PLOT_HISTORY || k == GP_PLOT_PHASE || k == GP_PLOT_POINCARE;
    default:
        return k == GP_PLOT_BASIN;
    }
}

static int parse_kinds(const char *list, gp_plot_kind *kinds) {
    char buf[512];
    if (strlen(list) >= sizeof buf)
        return -1;
    strcpy(buf, list);
    int n = 0;
    for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok;
         tok = strtok_r(NULL, ",", &save)) {
        gp_plot_kind k;
        if (gp_plot_kind_parse(tok, &k) || n >= MAX_KINDS) {
            fprintf(stderr,
                    "gearpi " CMD ": unknown kind '%s' (map, surface, marginals, marginal-x, "
                    "marginal-v, history, phase, poincare, basin)\n",
                    tok);
            return -1;
        }
        kinds[n++] = k;
    }
    return n;
}

static int parse_pair(const char *text, double *a, double *b) {
    char *end;
    errno = 0;
    *a = strtod(text, &end);
    if (end == text || *end != ',' || errno)
        return -1;
    const char *second = end + 1;
    *b = strtod(second, &end);
    if (end == second || *end || errno || !isfinite(*a) || !isfinite(*b))
        return -1;
    return 0;
}

/* BASE without a figure extension; sets *fmt from it if found. */
static void strip_extension(char *base, gp_plot_format *fmt, int *found) {
    *found = 0;
    char *dot = strrchr(base, '.');
    if (!dot || strchr(dot, '/'))
        return;
    gp_plot_format f;
    if (!gp_plot_format_parse(dot + 1, &f)) {
        *dot = '\0';
        *fmt = f;
        *found = 1;
    }
}

/* The input's name for titles: the file or directory name without ".h5". */
static void name_of(const char *path, char *out, size_t n) {
    char buf[4096];
    snprintf(buf, sizeof buf, "%s", path);
    size_t len = strlen(buf);
    while (len > 1 && buf[len - 1] == '/')
        buf[--len] = '\0';
    const char *b = strrchr(buf, '/');
    b = b ? b + 1 : buf;
    snprintf(out, n, "%s", b);
    len = strlen(out);
    if (len > 3 && !strcmp(out + len - 3, ".h5"))
        out[len - 3] = '\0';
}

/* Create the directories above the file path base (mkdir -p of its directory). Returns 0,
 * or -1 with a message. */
static int make_parent(const char *base) {
    char path[4096];
    snprintf(path, sizeof path, "%s", base);
    char *slash = strrchr(path, '/');
    if (!slash || slash == path)
        return 0;
    *slash = '\0';
    for (char *p = path + 1;; p++) {
        if (*p == '/' || *p == '\0') {
            char c = *p;
            *p = '\0';
            if (mkdir(path, 0777) != 0 && errno != EEXIST) {
                fprintf(stderr, "gearpi " CMD ": cannot create %s: %s\n", path, strerror(errno));
                return -1;
            }
            *p = c;
            if (!c)
                break;
        }
    }
    return 0;
}

typedef struct plot_args {
    const char *out, *kinds, *time, *det_case, *info_case, *name, *title, *mark_label, *after;
    const char *legend[GP_PLOT_MAX_INPUTS];
    int n_legend;
    gp_plot_mark marks[GP_PLOT_MAX_MARKS];
    int n_marks;
    int log_scale, no_run, format_given, width, height;
    int physical; /* --units physical */
    gp_plot_format format;
    gp_cli_sets sets;
} plot_args;

/* Run gnuplot on BASE.gp and print the figure's path; 0 on success. */
static int draw(const plot_args *a, const char *base) {
    char figure[4200], script[4200], log[8192];
    gp_error err;
    gp_error_clear(&err);
    if (gp_plot_figure_path(base, a->format, figure, sizeof figure, &err))
        return gp_cli_fail(CMD, &err);
    snprintf(script, sizeof script, "%s.gp", base);
    if (a->no_run) {
        printf("%s\n", script);
        return 0;
    }
    const char *program = getenv("GEARPI_GNUPLOT");
    gp_status st = gp_plot_run(program && *program ? program : NULL, script, figure, log,
                               sizeof log, &err);
    if (log[0] && st == GP_OK) {
        /* gnuplot's warnings, one per line */
        for (char *save = NULL, *line = strtok_r(log, "\n", &save); line;
             line = strtok_r(NULL, "\n", &save))
            fprintf(stderr, "gearpi " CMD ": gnuplot: %s\n", line);
    }
    if (st != GP_OK)
        return gp_cli_fail(CMD, &err);
    printf("%s\n", figure);
    return 0;
}

/* The end of one figure: st, the status of writing its data and script (err), printed if a
 * failure, else the figure drawn (draw). 0 on success. */
static int finish_figure(const plot_args *a, gp_status st, const gp_error *err,
                         const char *base) {
    if (st != GP_OK) {
        gp_cli_fail(CMD, err);
        return 1;
    }
    return draw(a, base);
}

static void kind_base(const plot_args *a, const char *base, int n_kinds, gp_plot_kind k,
                      char *out, size_t n) {
    (void)a;
    if (n_kinds == 1)
        snprintf(out, n, "%s", base);
    else
        snprintf(out, n, "%s-%s", base, gp_plot_kind_name(k));
}

/* Index of the frame of r at time t (within TIME_TOL_PERIODS of r's period), or -1. */
static int frame_at(const gp_result *r, double t) {
    return gp_result_find_frame(r, t, TIME_TOL_PERIODS * (r->period > 0 ? r->period : 1));
}

static void list_times(const char *path, const gp_result *r) {
    fprintf(stderr, "  %s has:", path);
    for (int i = 0; i < r->n_frames; i++)
        fprintf(stderr, "%s %.10gT", i ? "," : "", r->frames[i].t / r->period);
    fprintf(stderr, "%s\n", r->n_frames ? "" : " no output times");
}

static int plot_results(plot_args *a, int n, char **paths, const gp_plot_kind *kinds,
                        int n_kinds, const char *base, gp_plot_opts *o) {
    gp_result res[GP_PLOT_MAX_INPUTS];
    const gp_result *rp[GP_PLOT_MAX_INPUTS];
    int frames[GP_PLOT_MAX_INPUTS];
    memset(res, 0, sizeof res);
    int rc = 1, loaded = 0;
    gp_error err;
    gp_error_clear(&err);
    for (int i = 0; i < n; i++, loaded++) {
        if (gp_result_read_h5(paths[i], &res[i], &err)) {
            gp_cli_fail(CMD, &err);
            goto done;
        }
        rp[i] = &res[i];
    }
    if (res[0].n_frames < 1) {
        fprintf(stderr, "gearpi " CMD ": %s has no output times\n", paths[0]);
        goto done;
    }
    gp_plot_kind with_survival[MAX_KINDS]; /* default kinds: + survival for absorbing runs */
    if (!a->kinds && res[0].absorb.active && n_kinds < MAX_KINDS) {
        memcpy(with_survival, kinds, (size_t)n_kinds * sizeof *kinds);
        with_survival[n_kinds++] = GP_PLOT_SURVIVAL;
        kinds = with_survival;
    }
    double t = res[0].frames[res[0].n_frames - 1].t;
    if (a->time) {
        if (gp_parse_time(a->time, res[0].period, &t, &err)) {
            gp_cli_fail(CMD, &err);
            goto done;
        }
    }
    for (int i = 0; i < n; i++) {
        frames[i] = frame_at(&res[i], t);
        if (frames[i] < 0) {
            fprintf(stderr, "gearpi " CMD ": %s: no output time at t = %.10g (%.10gT)\n",
                    paths[i], t, t / res[0].period);
            list_times(paths[i], &res[i]);
            goto done;
        }
    }
    if (a->det_case) {
        gp_case c;
        if (gp_cli_load_case(CMD, a->det_case, &a->sets, &c))
            goto done;
        gp_state s = {c.initial.mean_x, c.initial.mean_v, GP_FREE};
        double t_mark = res[0].frames[frames[0]].t;
        gp_status st = GP_OK;
        if (t_mark < c.time.start)
            st = gp_error_set(&err, GP_ERR_INVALID, "--det: t = %g is before the start of %s",
                              t_mark, a->det_case);
        else
            st = gp_model_flow(&c.model, NULL, c.time.start, t_mark, &s, NULL, &err);
        gp_case_free(&c);
        if (st != GP_OK) {
            gp_cli_fail(CMD, &err);
            goto done;
        }
        if (a->n_marks >= GP_PLOT_MAX_MARKS) {
            fprintf(stderr, "gearpi " CMD ": at most %d marks\n", GP_PLOT_MAX_MARKS);
            goto done;
        }
        a->marks[a->n_marks].x = s.x;
        a->marks[a->n_marks].v = s.v;
        a->n_marks++;
        fprintf(stderr, "gearpi " CMD ": deterministic state at t = %.10g: x = %.10g, v = %.10g\n",
                t_mark, s.x, s.v);
    }
    if (a->physical) { /* the results and the marks in physical units (docs/UNITS.md) */
        for (int i = 0; i < n; i++)
            if (gp_result_to_physical(&res[i], &err) != GP_OK) {
                gp_error_prefix(&err, "%s: --units physical", paths[i]);
                gp_cli_fail(CMD, &err);
                goto done;
            }
        for (int k = 0; k < a->n_marks; k++) {
            a->marks[k].x *= res[0].physical.length * 1e6;
            a->marks[k].v *= res[0].physical.velocity;
        }
        o->physical = 1;
    }
    for (int k = 0; k < n_kinds; k++) {
        char kb[4200];
        kind_base(a, base, n_kinds, kinds[k], kb, sizeof kb);
        gp_status st;
        if (kinds[k] == GP_PLOT_MAP || kinds[k] == GP_PLOT_SURFACE) {
            if (n > 2) {
                fprintf(stderr, "gearpi " CMD ": a %s shows one or two results (got %d)\n",
                        gp_plot_kind_name(kinds[k]), n);
                goto done;
            }
            st = gp_plot_density(kinds[k], rp, frames, n, a->marks, a->n_marks, o, kb, &err);
        } else if (kinds[k] == GP_PLOT_SURVIVAL) {
            st = gp_plot_survival(rp, n, o, kb, &err);
        } else {
            st = gp_plot_marginals(kinds[k], rp, frames, n, o, kb, &err);
        }
        if (finish_figure(a, st, &err, kb))
            goto done;
    }
    rc = 0;
done:
    for (int i = 0; i < loaded; i++)
        gp_result_free(&res[i]);
    return rc;
}

static int plot_det(plot_args *a, int n, char **paths, const gp_plot_kind *kinds, int n_kinds,
                    const char *base, gp_plot_opts *o) {
    gp_plot_series s[GP_PLOT_MAX_INPUTS];
    memset(s, 0, sizeof s);
    int rc = 1, loaded = 0;
    gp_error err;
    gp_error_clear(&err);
    for (int i = 0; i < n; i++) {
        int got = 0;
        if (gp_plot_read_det_pairs(paths[i], &s[loaded], GP_PLOT_MAX_INPUTS - loaded, &got,
                                   &err)) {
            gp_cli_fail(CMD, &err);
            goto done;
        }
        /* a d-dimensional response gives a series per mesh (x_i, v_i), named after it */
        char pair[256];
        for (int j = loaded; j < loaded + got; j++) {
            snprintf(pair, sizeof pair, "%s", s[j].label);
            if (i < a->n_legend)
                snprintf(s[j].label, sizeof s[j].label, "%s", a->legend[i]);
            else
                name_of(paths[i], s[j].label, sizeof s[j].label);
            if (strcmp(pair, paths[i])) {
                const size_t len = strlen(s[j].label);
                snprintf(s[j].label + len, sizeof s[j].label - len, " (%.200s)", pair);
            }
        }
        loaded += got;
    }
    n = loaded;
    if (a->after) {
        double T = o->period > 0 ? o->period : s[0].period;
        if (gp_parse_time(a->after, T > 0 ? T : NAN, &o->after, &err)) {
            gp_cli_fail(CMD, &err);
            goto done;
        }
    }
    for (int k = 0; k < n_kinds; k++) {
        char kb[4200];
        kind_base(a, base, n_kinds, kinds[k], kb, sizeof kb);
        if (finish_figure(a, gp_plot_det(kinds[k], s, n, o, kb, &err), &err, kb))
            goto done;
    }
    rc = 0;
done:
    for (int i = 0; i < loaded; i++)
        gp_plot_series_free(&s[i]);
    return rc;
}

static int plot_basin(plot_args *a, const char *path, const char *base, gp_plot_opts *o) {
    gp_basin b;
    gp_error err;
    gp_error_clear(&err);
    if (gp_plot_read_basin(path, &b, &err))
        return gp_cli_fail(CMD, &err);
    int rc = 0;
    if (gp_plot_basin(&b, o, base, &err))
        rc = gp_cli_fail(CMD, &err);
    else
        rc = draw(a, base);
    gp_basin_free(&b);
    return rc;
}

int gp_cmd_plot(int argc, char **argv) {
    if (gp_cli_nd_operand(argc, argv)) /* d-dimensional results (nd_plot.c) */
        return gp_cmd_plot_nd(argc, argv);
    enum {
        OPT_LOG = 256, OPT_MARK, OPT_DET, OPT_CASE, OPT_SET, OPT_NAME, OPT_TITLE, OPT_SIZE,
        OPT_AFTER, OPT_LEGEND, OPT_NO_RUN, OPT_MARK_LABEL, OPT_UNITS
    };
    static const struct option longopts[] = {
        {"out", required_argument, NULL, 'o'},     {"kind", required_argument, NULL, 'k'},
        {"time", required_argument, NULL, 't'},    {"format", required_argument, NULL, 'f'},
        {"log", no_argument, NULL, OPT_LOG},       {"mark", required_argument, NULL, OPT_MARK},
        {"det", required_argument, NULL, OPT_DET}, {"case", required_argument, NULL, OPT_CASE},
        {"set", required_argument, NULL, OPT_SET}, {"name", required_argument, NULL, OPT_NAME},
        {"title", required_argument, NULL, OPT_TITLE},
        {"size", required_argument, NULL, OPT_SIZE},
        {"after", required_argument, NULL, OPT_AFTER},
        {"legend", required_argument, NULL, OPT_LEGEND},
        {"mark-label", required_argument, NULL, OPT_MARK_LABEL},
        {"no-run", no_argument, NULL, OPT_NO_RUN}, {"units", required_argument, NULL, OPT_UNITS},
        {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0}};
    plot_args a;
    memset(&a, 0, sizeof a);
    a.format = GP_PLOT_PNG;
    int c;
    optind = 1;
    while ((c = getopt_long(argc, argv, "o:k:t:f:h", longopts, NULL)) != -1) {
        switch (c) {
        case 'o':
            a.out = optarg;
            break;
        case 'k':
            a.kinds = optarg;
            break;
        case 't':
            a.time = optarg;
            break;
        case 'f':
            if (gp_plot_format_parse(optarg, &a.format)) {
                fprintf(stderr, "gearpi " CMD ": --format is png, svg or pdf (got '%s')\n", optarg);
                return 2;
            }
            a.format_given = 1;
            break;
        case OPT_LOG:
            a.log_scale = 1;
            break;
        case OPT_MARK:
            if (a.n_marks >= GP_PLOT_MAX_MARKS ||
                parse_pair(optarg, &a.marks[a.n_marks].x, &a.marks[a.n_marks].v)) {
                fprintf(stderr, "gearpi " CMD ": --mark X,V: two numbers (at most %d marks)\n",
                        GP_PLOT_MAX_MARKS);
                return 2;
            }
            a.n_marks++;
            break;
        case OPT_DET:
            a.det_case = optarg;
            break;
        case OPT_CASE:
            a.info_case = optarg;
            break;
        case OPT_SET:
            if (gp_cli_add_set(&a.sets, optarg))
                return 2;
            break;
        case OPT_NAME:
            a.name = optarg;
            break;
        case OPT_TITLE:
            a.title = optarg;
            break;
        case OPT_MARK_LABEL:
            a.mark_label = optarg;
            break;
        case OPT_SIZE: {
            double w, h;
            if (parse_pair(optarg, &w, &h) || w < 100 || h < 100 || w > 20000 || h > 20000 ||
                w != floor(w) || h != floor(h)) {
                fprintf(stderr, "gearpi " CMD ": --size W,H: whole pixels, 100 .. 20000\n");
                return 2;
            }
            a.width = (int)w;
            a.height = (int)h;
            break;
        }
        case OPT_AFTER:
            a.after = optarg;
            break;
        case OPT_LEGEND:
            if (a.n_legend >= GP_PLOT_MAX_INPUTS) {
                fprintf(stderr, "gearpi " CMD ": at most %d --legend\n", GP_PLOT_MAX_INPUTS);
                return 2;
            }
            a.legend[a.n_legend++] = optarg;
            break;
        case OPT_NO_RUN:
            a.no_run = 1;
            break;
        case OPT_UNITS:
            if ((a.physical = gp_cli_parse_units(CMD, optarg)) < 0)
                return 2;
            break;
        default:
            return gp_cli_usage_exit(c, usage);
        }
    }
    int n = argc - optind;
    char **inputs = argv + optind;
    if (n == 1 && gp_sweep_is_h5(inputs[0])) /* a gearpi sweep file (sweep.h) */
        return gp_cli_plot_sweep(inputs[0], a.out, a.format, a.format_given, a.width,
                                 a.height, a.title, a.name, a.no_run, a.physical);
    if (n < 1 || n > GP_PLOT_MAX_INPUTS) {
        fprintf(stderr, "gearpi " CMD ": expected 1 to %d inputs (got %d)\n\n", GP_PLOT_MAX_INPUTS,
                n);
        usage(stderr);
        return 2;
    }
    input_type type = IN_RESULT;
    for (int i = 0; i < n; i++) {
        input_type t;
        if (classify(inputs[i], &t))
            return 1;
        if (i == 0)
            type = t;
        else if (t != type) {
            fprintf(stderr, "gearpi " CMD ": %s is a %s, %s a %s: inputs must be alike\n",
                    inputs[i], type_names[t], inputs[0], type_names[type]);
            return 2;
        }
    }
    if (type == IN_BASIN && n > 1) {
        fprintf(stderr, "gearpi " CMD ": one basin directory at a time\n");
        return 2;
    }

    gp_plot_kind kinds[MAX_KINDS];
    int n_kinds;
    if (a.kinds) {
        n_kinds = parse_kinds(a.kinds, kinds);
        if (n_kinds < 1)
            return 2;
        for (int k = 0; k < n_kinds; k++)
            if (!kind_fits(kinds[k], type)) {
                fprintf(stderr, "gearpi " CMD ": kind '%s' does not apply to a %s\n",
                        gp_plot_kind_name(kinds[k]), type_names[type]);
                return 2;
            }
    } else if (type == IN_RESULT) {
        kinds[0] = GP_PLOT_MAP;
        kinds[1] = GP_PLOT_SURFACE;
        kinds[2] = GP_PLOT_MARGINALS;
        n_kinds = 3;
    } else if (type == IN_DET) {
        kinds[0] = GP_PLOT_HISTORY;
        kinds[1] = GP_PLOT_PHASE;
        kinds[2] = GP_PLOT_POINCARE;
        n_kinds = 3;
    } else {
        kinds[0] = GP_PLOT_BASIN;
        n_kinds = 1;
    }

    char base[4096];
    if (a.out) {
        if (strlen(a.out) >= sizeof base - 32) {
            fprintf(stderr, "gearpi " CMD ": -o: name too long\n");
            return 2;
        }
        strcpy(base, a.out);
        gp_plot_format f = a.format;
        int found;
        strip_extension(base, &f, &found);
        if (found && a.format_given && f != a.format) {
            fprintf(stderr, "gearpi " CMD ": -o %s does not match --format %s\n", a.out,
                    gp_plot_format_name(a.format));
            return 2;
        }
        a.format = f;
    } else if (type == IN_RESULT) {
        snprintf(base, sizeof base, "%s", inputs[0]);
        size_t len = strlen(base);
        if (len > 3 && !strcmp(base + len - 3, ".h5"))
            base[len - 3] = '\0';
    } else {
        snprintf(base, sizeof base, "%s/plot", inputs[0]);
    }
    if (!base[0] || base[strlen(base) - 1] == '/') {
        fprintf(stderr, "gearpi " CMD ": -o needs a file name, not a directory\n");
        return 2;
    }

    gp_plot_opts o;
    gp_plot_opts_default(&o);
    o.format = a.format;
    o.width = a.width;
    o.height = a.height;
    o.log_scale = a.log_scale;
    o.title = a.title;
    o.mark_label = a.mark_label;
    char name[512];
    name_of(inputs[0], name, sizeof name);
    if (a.info_case) {
        gp_case cs;
        if (gp_cli_load_case(CMD, a.info_case, &a.sets, &cs))
            return 1;
        snprintf(name, sizeof name, "%s", cs.name);
        o.period = gp_model_period(&cs.model);
        gp_case_free(&cs);
    }
    if (a.name)
        snprintf(name, sizeof name, "%s", a.name);
    o.name = name;

    if ((a.n_marks > 0 || a.det_case || a.time) && type != IN_RESULT) {
        fprintf(stderr, "gearpi " CMD ": --mark, --det and --time apply to results only\n");
        return 2;
    }
    if (a.physical && type != IN_RESULT) {
        fprintf(stderr, "gearpi " CMD ": --units physical applies to results and sweeps only "
                        "(det and basin directories carry no scales)\n");
        return 2;
    }
    if (a.after && type != IN_DET) {
        fprintf(stderr, "gearpi " CMD ": --after applies to det directories only\n");
        return 2;
    }
    if (a.n_legend > n) {
        fprintf(stderr, "gearpi " CMD ": %d --legend for %d inputs\n", a.n_legend, n);
        return 2;
    }
    const char *labels[GP_PLOT_MAX_INPUTS] = {NULL};
    for (int i = 0; i < a.n_legend; i++)
        labels[i] = a.legend[i];
    o.labels = labels;
    if (make_parent(base))
        return 1;
    int rc;
    if (type == IN_RESULT)
        rc = plot_results(&a, n, inputs, kinds, n_kinds, base, &o);
    else if (type == IN_DET)
        rc = plot_det(&a, n, inputs, kinds, n_kinds, base, &o);
    else
        rc = plot_basin(&a, inputs[0], base, &o);
    if (fflush(stdout) != 0)
        rc = 1;
    return rc;
}
