/* gearpi bifurcation: the bifurcation diagram of a case's deterministic response over one
 * swept case key, with the largest Lyapunov exponent of every attractor (bifurcation.h;
 * docs/CHAOS.md §5). The sweep is given as for gearpi sweep ([sweep] or --set sweep.*).
 * Rank 0 follows the branches up and down, the tasks (direction, value, branch) are shared
 * among MPI ranks and OpenMP threads, and rank 0 writes DIR/bifurcation.csv,
 * DIR/lyapunov.csv and the figure DIR/bifurcation.png. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "cli/bifurcation_mpi.h"
#include "cli/cli.h"
#include "cli/commands.h"
#include "cli/figure_out.h"
#include "cli/progress.h"
#include "cli/signals.h"
#include "cli/sweep_read.h"
#include "cli/sweep_mpi.h"
#include "gearpi/bifurcation.h"
#include "gearpi/det_nd.h"
#include "gearpi/plot.h"
#include "gearpi/sweep_case.h"

#define CMD "bifurcation"

static void usage(FILE *out) {
    gp_bif_opts d;
    gp_bif_opts_default(&d);
    gp_sweep_spec s;
    gp_sweep_spec_default(&s);
    fprintf(out,
            "usage: gearpi bifurcation CASE -o DIR [--set SECTION.KEY=VALUE]... [--threads N]\n"
            "                          [--transient N] [--periods N] [--points N] [--qr N]\n"
            "                          [--random [--noise-samples N]] [--figure FILE]\n"
            "                          [--no-plot] [-q]\n"
            "       mpirun -n K gearpi bifurcation CASE -o DIR ...     (K processes)\n"
            "\n"
            "The bifurcation diagram of the noise-free response: how its attractors change as\n"
            "one case key (the sweep's parameter, e.g. model.omega or model.restitution) is\n"
            "varied, and whether each is chaotic. The parameter and its values are given as\n"
            "for gearpi sweep: in the case file's [sweep] section or by\n"
            "  --set sweep.param=model.omega --set sweep.values=0.5:1.5:0.01\n"
            "(FIRST:LAST:STEP or a list 0.5, 0.75, 1; one parameter).\n"
            "\n"
            "Method (docs/CHAOS.md):\n"
            "  1. the attractors are followed in both directions exactly as gearpi sweep follows\n"
            "     its deterministic branches: at the first value an attractor search (a basin\n"
            "     map of sweep.search = %d, %d start states over the box, and a branch from the\n"
            "     [initial] mean, so that a chaotic attractor, which the search for periodic\n"
            "     returns cannot report, is followed too), then each branch is\n"
            "     integrated on from its state at the previous value (sweep.transient = %d\n"
            "     periods, then up to sweep.max_periods = %d more until the states at t = kT\n"
            "     repeat within sweep.det_tol); a branch stays on its attractor until that\n"
            "     disappears and then jumps, so hysteresis shows as different up and down\n"
            "     diagrams; sweep.search_all = 1 searches at every value;\n"
            "  2. from each branch's state, --transient periods more (the tangent vectors\n"
            "     align) and then --periods periods over which the Lyapunov exponents are\n"
            "     averaged (variational equations through every switch, kink, impact and\n"
            "     sticking with their saltation matrices, QR --qr times a period, as gearpi\n"
            "     lyapunov) while the last --points states at t = kT are kept: the diagram's\n"
            "     points. A period-p attractor gives p distinct points, a chaotic one a band.\n"
            "\n"
            "d-dimensional cases (d > 2: type = linear, type = two-stage, [noise] type = ou):\n"
            "no attractor search (step 1 has no d-dimensional basin map): one branch per\n"
            "direction, branch 0, from the [initial] mean of the d coordinates at the first\n"
            "value, continued at each next value from the last stroboscopic state of the\n"
            "value before; step 2 as above on the noise-free flow of the d coordinates\n"
            "(docs/CHAOS.md). bifurcation.csv has x, v: the first mesh's displacement and\n"
            "velocity (x1, v1 for C5), then every coordinate by name (x1,x2,v1,v2; for an OU\n"
            "load eta); panel (a) of the figure draws x. The two directions run on up to two\n"
            "threads (the same bits on 1 and 2); under mpirun rank 0 computes the diagram.\n"
            "--random takes the plane models only.\n"
            "\n"
            "Outputs in DIR (CSV, 17 significant digits, dimensionless: docs/MODELS.md §5):\n"
            "  bifurcation.csv  param,direction,branch,x,v: every kept stroboscopic state\n"
            "                   (direction up or down, branch the sweep's branch number; a\n"
            "                   model with more coordinates adds a column for each, by name)\n"
            "  lyapunov.csv     param,direction,branch,lambda1_per_period,spread_per_period,\n"
            "                   period: the largest exponent times T (> 0: chaos; -inf: the\n"
            "                   response sticks to a wall and forgets its past), its spread\n"
            "                   (half the range of the running estimate over the last half of\n"
            "                   the blocks), and the attractor's period p <= 8: the least p whose\n"
            "                   p-period map has a stable fixed point near the last state\n"
            "                   (Newton, Floquet multipliers inside the unit circle), else\n"
            "                   the period with which the kept states repeat within 1e-6\n"
            "                   (0: none: chaotic, quasi-periodic or still settling)\n"
            "  peaks.csv        (--random) param,kind,count,peak,x,v,density: the peaks of the\n"
            "                   steady density of the noisy response at t = kT (path\n"
            "                   integration as gearpi sweep: the periodic steady state, or\n"
            "                   stepping [time] if that fails), kind joint (local maxima of\n"
            "                   p(x, v) on the [display] grid) or marginal_x (of p(x); v empty),\n"
            "                   count their number at that value, peak 0 the highest; peaks\n"
            "                   below sweep.peak_threshold x the highest are not counted. A\n"
            "                   change of count is a P-bifurcation of the random response\n"
            "  noisy_lyapunov.csv (--random) param,lambda1_per_period,se_per_period,paths:\n"
            "                   the noisy system's largest exponent (mean over the paths) and\n"
            "                   its standard error; a sign change is a D-bifurcation\n"
            "  bifurcation.png  the diagram x(kT) above the exponent (gnuplot; .dat and .gp\n"
            "                   beside it, rerun with cd DIR && gnuplot bifurcation.gp); with\n"
            "                   --random the marginal's peaks over (a) and their numbers in a\n"
            "                   third panel: chaos (lambda1 > 0), coexisting attractors (two\n"
            "                   branches) and a bimodal random density read off one figure\n"
            "\n"
            "options:\n"
            "  -o, --out DIR      output directory (created)\n"
            "      --set S.K=V    override a case key or a sweep key (repeatable)\n"
            "      --threads N    OpenMP threads (default: all); the output does not depend\n"
            "                     on it, nor on the number of MPI processes\n"
            "      --transient N  periods before averaging (default %ld)\n"
            "      --periods N    averaging periods of the exponents (default %ld)\n"
            "      --points N     stroboscopic states kept per attractor and value (default\n"
            "                     %ld; at most periods + 1)\n"
            "      --qr N         QR re-orthonormalisations per period (default %d)\n"
            "      --random       also the random response at each value: the peaks of the\n"
            "                     steady density (the case's [noise], [grid], [time], [pi]; a\n"
            "                     path-integration steady state per value) and the largest\n"
            "                     exponent of the noisy system (as gearpi lyapunov --noise:\n"
            "                     paths from the [initial] mean, 100 periods after 50, 24\n"
            "                     steps a period, seed 1)\n"
            "      --noise-samples N  paths of the noisy exponent (default 16; 0: none)\n"
            "      --figure FILE  the figure there instead (FILE.png, .svg or .pdf; its .dat and\n"
            "                     .gp beside it)\n"
            "      --no-plot      write the CSV files only\n"
            "  -q, --quiet        no summary on stderr\n"
            "  -h, --help         this text\n"
            "\n"
            "Cost: about (transient + periods) periods of the variational flow per attractor\n"
            "and value, plus the branch following (at most transient + max_periods periods of\n"
            "the plain flow each). Under mpirun, rank 0 follows the branches and every rank\n"
            "computes every K-th task; rank 0 writes the files.\n"
            "\n"
            "Example: the rattle model C4 over the restitution\n"
            "  gearpi bifurcation examples/c4.ini -o c4-bif --set sweep.param=model.restitution \\\n"
            "      --set sweep.values=0.5:0.95:0.01\n",
            s.search_nx, s.search_nv, s.transient, s.max_periods, d.lyap.transient,
            d.lyap.periods, d.points, d.lyap.qr_per_period);
    fprintf(out, "\nthis build: MPI %s\n", gp_sweep_mpi_available() ? "enabled" : "disabled");
}

static void put_value(FILE *f, double v) {
    if (isnan(v))
        fputs(",nan", f);
    else if (isinf(v))
        fputs(v < 0 ? ",-inf" : ",inf", f);
    else
        fprintf(f, ",%.17g", v);
}

/* Names of the state's coordinates beyond (x, v): the model's own names. */
static const char *coordinate_name(const gp_model *m, int i) {
    const gp_model_info *info = gp_model_info_at((int)m->type);
    if (i < 2 || !info)
        return i == 0 ? "x" : "v";
    return info->coords[i < 2 ? i : 1];
}

/* The columns of a d-dimensional case: x, v are its first mesh's displacement and velocity
 * (the first coordinate x..., and v... of the same suffix), then every coordinate by name
 * other than x and v themselves. */
static int write_points(const char *dir, const gp_bifurcation *b, const gp_model *m,
                        const gp_det_nd *nd) {
    gp_cli_out_file of;
    if (gp_cli_out_open("gearpi " CMD, &of, dir, "bifurcation.csv"))
        return -1;
    fprintf(of.f, "param,direction,branch,x,v");
    int ix = 0, iv = 1;
    if (nd) {
        for (int a = nd->d - 1; a >= 0; a--)
            if (nd->coord[a][0] == 'x')
                ix = a;
        for (int a = 0; a < nd->d; a++)
            if (nd->coord[a][0] == 'v' && !strcmp(nd->coord[a] + 1, nd->coord[ix] + 1))
                iv = a;
        for (int a = 0; a < nd->d; a++)
            if (strcmp(nd->coord[a], "x") && strcmp(nd->coord[a], "v"))
                fprintf(of.f, ",%s", nd->coord[a]);
    } else {
        for (int i = 2; i < b->dim; i++)
            fprintf(of.f, ",%s", coordinate_name(m, i));
    }
    fputc('\n', of.f);
    for (int dir_ = 0; dir_ < 2; dir_++)
        for (int i = 0; i < b->n_values; i++)
            for (int br = 0; br < GP_SWEEP_MAX_BRANCHES; br++) {
                long t = ((long)dir_ * b->n_values + i) * GP_SWEEP_MAX_BRANCHES + br;
                if (b->state[t] != GP_BIF_DONE)
                    continue;
                const double *s = b->strobe + (size_t)t * b->points * b->dim;
                for (long j = 0; j < b->points; j++) {
                    fprintf(of.f, "%.17g,%s,%d", b->values[i], dir_ ? "down" : "up", br);
                    if (nd) {
                        put_value(of.f, s[j * b->dim + ix]);
                        put_value(of.f, s[j * b->dim + iv]);
                        for (int a = 0; a < nd->d; a++)
                            if (strcmp(nd->coord[a], "x") && strcmp(nd->coord[a], "v"))
                                put_value(of.f, s[j * b->dim + a]);
                    } else {
                        for (int e = 0; e < b->dim; e++)
                            put_value(of.f, s[j * b->dim + e]);
                    }
                    fputc('\n', of.f);
                }
            }
    return gp_cli_out_commit("gearpi " CMD, &of);
}

static int write_lyapunov(const char *dir, const gp_bifurcation *b) {
    gp_cli_out_file of;
    if (gp_cli_out_open("gearpi " CMD, &of, dir, "lyapunov.csv"))
        return -1;
    fprintf(of.f, "param,direction,branch,lambda1_per_period,spread_per_period,period\n");
    for (int dir_ = 0; dir_ < 2; dir_++)
        for (int i = 0; i < b->n_values; i++)
            for (int br = 0; br < GP_SWEEP_MAX_BRANCHES; br++) {
                long t = ((long)dir_ * b->n_values + i) * GP_SWEEP_MAX_BRANCHES + br;
                if (b->state[t] != GP_BIF_DONE)
                    continue;
                fprintf(of.f, "%.17g,%s,%d", b->values[i], dir_ ? "down" : "up", br);
                put_value(of.f, b->lambda[(size_t)t * b->dim]);
                put_value(of.f, b->spread[t]);
                fprintf(of.f, ",%d\n", b->period[t]);
            }
    return gp_cli_out_commit("gearpi " CMD, &of);
}

static int write_peaks(const char *dir, const gp_bifurcation *b) {
    gp_cli_out_file of;
    if (gp_cli_out_open("gearpi " CMD, &of, dir, "peaks.csv"))
        return -1;
    fprintf(of.f, "param,kind,count,peak,x,v,density\n");
    for (int i = 0; b->peaks && i < b->n_values; i++) {
        if (b->peaks_state[i] != GP_BIF_DONE)
            continue;
        const gp_density_peaks *p = &b->peaks[i];
        const int nj = p->n_joint < GP_PEAKS_MAX ? p->n_joint : GP_PEAKS_MAX;
        const int nm = p->n_marginal < GP_PEAKS_MAX ? p->n_marginal : GP_PEAKS_MAX;
        for (int k = 0; k < nj; k++)
            fprintf(of.f, "%.17g,joint,%d,%d,%.17g,%.17g,%.17g\n", b->values[i], p->n_joint, k,
                    p->joint_x[k], p->joint_v[k], p->joint_p[k]);
        for (int k = 0; k < nm; k++)
            fprintf(of.f, "%.17g,marginal_x,%d,%d,%.17g,,%.17g\n", b->values[i], p->n_marginal,
                    k, p->marginal_x[k], p->marginal_p[k]);
    }
    return gp_cli_out_commit("gearpi " CMD, &of);
}

static int write_noisy(const char *dir, const gp_bifurcation *b, long paths) {
    gp_cli_out_file of;
    if (gp_cli_out_open("gearpi " CMD, &of, dir, "noisy_lyapunov.csv"))
        return -1;
    fprintf(of.f, "param,lambda1_per_period,se_per_period,paths\n");
    for (int i = 0; b->noisy && i < b->n_values; i++) {
        if (b->peaks_state[i] != GP_BIF_DONE)
            continue;
        fprintf(of.f, "%.17g", b->values[i]);
        put_value(of.f, b->noisy[2 * i]);
        put_value(of.f, b->noisy[2 * i + 1]);
        fprintf(of.f, ",%ld\n", paths);
    }
    return gp_cli_out_commit("gearpi " CMD, &of);
}

static int draw(const char *dir, const char *figure, const gp_bifurcation *b, const char *param,
                const char *name) {
    char base[4200], path[4300];
    if (!figure) {
        snprintf(path, sizeof path, "%s/bifurcation.png", dir);
        figure = path;
    }
    gp_plot_format fmt;
    if (gp_cli_figure_target(CMD, figure, base, sizeof base, &fmt))
        return 1;
    gp_plot_opts o;
    gp_plot_opts_default(&o);
    o.name = name;
    o.format = fmt;
    gp_error err;
    gp_error_clear(&err);
    if (gp_plot_bifurcation(b, param, &o, base, &err) != GP_OK)
        return gp_cli_fail(CMD, &err);
    return gp_cli_figure_run(CMD, base, fmt);
}

/* Progress on a terminal: tasks done of all. */
typedef struct task_progress {
    int tty;
    double last;
} task_progress;

static int task_progress_fn(void *ctx, long done, long total, double t, double mass) {
    (void)t, (void)mass;
    task_progress *p = ctx;
    double now = gp_cli_wall_time();
    if (p->tty && now - p->last >= 0.2) {
        p->last = now;
        fprintf(stderr, "\r\033[Kgearpi " CMD ": %ld of %ld attractors", done, total);
        fflush(stderr);
    }
    return 0;
}

int gp_cmd_bifurcation(int argc, char **argv) {
    enum { OPT_SET = 256, OPT_THREADS, OPT_TRANSIENT, OPT_PERIODS, OPT_POINTS, OPT_QR,
           OPT_NO_PLOT, OPT_RANDOM, OPT_FIGURE, OPT_NOISE_SAMPLES };
    static const struct option longopts[] = {{"out", required_argument, NULL, 'o'},
                                             {"set", required_argument, NULL, OPT_SET},
                                             {"threads", required_argument, NULL, OPT_THREADS},
                                             {"transient", required_argument, NULL, OPT_TRANSIENT},
                                             {"periods", required_argument, NULL, OPT_PERIODS},
                                             {"points", required_argument, NULL, OPT_POINTS},
                                             {"qr", required_argument, NULL, OPT_QR},
                                             {"no-plot", no_argument, NULL, OPT_NO_PLOT},
                                             {"random", no_argument, NULL, OPT_RANDOM},
                                             {"figure", required_argument, NULL, OPT_FIGURE},
                                             {"noise-samples", required_argument, NULL,
                                              OPT_NOISE_SAMPLES},
                                             {"quiet", no_argument, NULL, 'q'},
                                             {"help", no_argument, NULL, 'h'},
                                             {NULL, 0, NULL, 0}};
    gp_bif_opts bo;
    gp_bif_opts_default(&bo);
    const char *out = NULL, *figure = NULL;
    const char *sweep_sets[GP_CLI_MAX_SET];
    int n_sweep_sets = 0, quiet = 0, plot = 1, points_given = 0, random = 0, c;
    long threads = 0, val, noise_samples = 16;
    gp_cli_sets sets = {0};
    optind = 1;
    while ((c = getopt_long(argc, argv, "o:qh", longopts, NULL)) != -1) {
        switch (c) {
        case 'o': out = optarg; break;
        case 'q': quiet = 1; break;
        case OPT_NO_PLOT: plot = 0; break;
        case OPT_RANDOM: random = 1; break;
        case OPT_FIGURE: figure = optarg; break;
        case OPT_NOISE_SAMPLES:
            if (gp_cli_parse_whole(CMD, "noise-samples", optarg, 0, 100000000, &noise_samples))
                return 2;
            if (noise_samples == 1) {
                fprintf(stderr, "gearpi " CMD ": --noise-samples: 0 (none) or at least 2\n");
                return 2;
            }
            break;
        case OPT_SET:
            if (!strncasecmp(optarg, "sweep.", 6)) {
                if (n_sweep_sets >= GP_CLI_MAX_SET) {
                    fprintf(stderr, "gearpi " CMD ": too many --set sweep.*\n");
                    return 2;
                }
                sweep_sets[n_sweep_sets++] = optarg + 6;
            } else if (gp_cli_add_set(&sets, optarg)) {
                return 2;
            }
            break;
        case OPT_THREADS:
            if (gp_cli_parse_whole(CMD, "threads", optarg, 1, 1024, &threads))
                return 2;
            break;
        case OPT_TRANSIENT:
            if (gp_cli_parse_whole(CMD, "transient", optarg, 0, 100000000, &val))
                return 2;
            bo.lyap.transient = val;
            break;
        case OPT_PERIODS:
            if (gp_cli_parse_whole(CMD, "periods", optarg, 2, 100000000, &val))
                return 2;
            bo.lyap.periods = val;
            break;
        case OPT_POINTS:
            if (gp_cli_parse_whole(CMD, "points", optarg, 1, 100000000, &val))
                return 2;
            bo.points = val;
            points_given = 1;
            break;
        case OPT_QR:
            if (gp_cli_parse_whole(CMD, "qr", optarg, 1, 10000, &val))
                return 2;
            bo.lyap.qr_per_period = (int)val;
            break;
        default:
            return gp_cli_usage_exit(c, usage);
        }
    }
    if (optind != argc - 1 || !out) {
        fprintf(stderr, "gearpi " CMD ": %s\n\n",
                optind > argc - 1 ? "missing CASE"
                                  : (optind < argc - 1 ? "one CASE only" : "missing -o DIR"));
        usage(stderr);
        return 2;
    }
    if (bo.points > bo.lyap.periods + 1) {
        if (points_given) {
            fprintf(stderr, "gearpi " CMD ": --points %ld exceeds --periods %ld + 1\n", bo.points,
                    bo.lyap.periods);
            return 2;
        }
        bo.points = bo.lyap.periods + 1;
    }
    if (bo.lyap.blocks > bo.lyap.periods)
        bo.lyap.blocks = (int)bo.lyap.periods;
    const char *case_path = argv[optind];

    /* the sweep: [sweep] of the file, then the sweep.* overrides (as gearpi sweep) */
    gp_error err;
    gp_error_clear(&err);
    gp_sweep_spec spec;
    char *rest = NULL;
    gp_status st = gp_cli_sweep_read(case_path, sweep_sets, n_sweep_sets, &spec, &rest, &err);
    if (st == GP_OK && spec.n_params != 1)
        st = gp_error_set(&err, GP_ERR_CASE,
                          "a bifurcation diagram sweeps one parameter (sweep.param2 is given)");
    gp_sweep_problem pb = {rest, case_path, sets.n, sets.items, &spec};
    gp_case first;
    memset(&first, 0, sizeof first);
    int have_first = 0;
    if (st == GP_OK) { /* every value's case must load: the first and the last are tried */
        st = gp_sweep_point_case(&pb, 0, &first, &err);
        have_first = st == GP_OK;
        gp_case probe;
        if (st == GP_OK && (st = gp_sweep_point_case(&pb, spec.n_values[0] - 1, &probe, &err)) ==
                               GP_OK)
            gp_case_free(&probe);
    }
    gp_bifurcation b;
    memset(&b, 0, sizeof b);
    if (st == GP_OK)
        st = gp_bifurcation_init(&b, &spec, &bo, &err);
    if (st != GP_OK) {
        if (have_first)
            gp_case_free(&first);
        free(rest);
        gp_sweep_spec_free(&spec);
        return gp_cli_fail(CMD, &err);
    }
    int rank = 0, size = 1;
    if (gp_sweep_mpi_begin(&argc, &argv, &rank, &size)) {
        gp_bifurcation_free(&b);
        gp_case_free(&first);
        free(rest);
        gp_sweep_spec_free(&spec);
        return 1;
    }
    if (rank == 0 && gp_cli_make_dirs(out)) {
        fprintf(stderr, "gearpi " CMD ": cannot create %s: %s\n", out, strerror(errno));
        st = GP_ERR_IO;
        gp_error_set(&err, GP_ERR_IO, "cannot create %s", out);
    }
    gp_cli_signals_install();
    gp_progress none = {NULL, NULL};
    gp_progress stop = gp_cli_progress_stoppable(&none);
    const double t0 = gp_cli_wall_time();
    /* besides the attractor search, a branch from the case's initial mean (as gearpi
       lyapunov starts), which finds a chaotic attractor too */
    const gp_state seed = {first.initial.mean_x, first.initial.mean_v, GP_FREE};
    /* a d-dimensional case: one continued branch per direction from the [initial] mean,
       computed by rank 0 (the values of a direction follow one another) */
    const int nd = gp_case_is_nd(&first);
    static gp_det_nd first_nd;
    if (nd && st == GP_OK)
        st = gp_case_det_nd(&first, &first_nd, &err);
    if (nd && random && st == GP_OK)
        st = gp_error_set(&err, GP_ERR_UNSUPPORTED, "--random takes the plane models only "
                          "(this case has d = %d)", first.nd.d);
    long n_failed_nd = 0;
    if (rank == 0 && st == GP_OK && nd)
        st = gp_bifurcation_nd(&b, &spec, gp_sweep_problem_case, &pb, first.nd.mean, &bo,
                               (int)threads, &stop, &n_failed_nd, &err);
    else if (rank == 0 && st == GP_OK)
        st = gp_bifurcation_branches(&b, &spec, gp_sweep_problem_case, &pb, &seed, 1,
                                     (int)threads, &stop, &err);
    const double t_branches = gp_cli_wall_time() - t0;
    int shared = (int)st;
    if (!nd) /* a d-dimensional diagram is rank 0's alone: no collective call */
        gp_bif_mpi_share_branches(&b, &shared, size);
    long n_failed = n_failed_nd;
    int status = 0;
    if (shared == 0 && !nd) {
        task_progress tp = {rank == 0 && !quiet && gp_cli_stderr_is_tty(), 0};
        gp_progress inner = {task_progress_fn, &tp};
        gp_progress poll = gp_cli_progress_stoppable(&inner);
        st = gp_bifurcation_compute(&b, &spec, gp_sweep_problem_case, &pb, &bo, rank, size,
                                    (int)threads, &poll, &n_failed, &err);
        if (tp.tty)
            fprintf(stderr, "\r\033[K");
        status = (int)st;
        gp_bif_mpi_collect(&b, &n_failed, &status, rank, size);
    }
    long n_failed_random = 0;
    const double t_random0 = gp_cli_wall_time();
    if (shared == 0 && status == 0 && random) {
        gp_noisy_lyap_opts no;
        gp_noisy_lyap_opts_default(&no);
        no.samples = noise_samples;
        no.periods = 100;
        no.steps_per_period = 24;
        int rstatus = (int)gp_bifurcation_random(&b, &spec, gp_sweep_problem_case, &pb,
                                                 noise_samples >= 2 ? &no : NULL, rank, size,
                                                 (int)threads, &stop, &n_failed_random, &err);
        gp_bif_mpi_collect_peaks(&b, &n_failed_random, &rstatus, rank, size);
        status = rstatus;
    }
    const double t_random = gp_cli_wall_time() - t_random0;
    int rc = 0;
    if (rank == 0) {
        if (shared != 0 || status != 0) {
            if (err.status == GP_OK)
                gp_error_set(&err, (gp_status)(status > 0 ? status : GP_ERR_NUMERIC),
                             "a process failed");
            rc = gp_cli_signal_caught() ? 128 + gp_cli_signal_caught() : gp_cli_fail(CMD, &err);
        } else {
            long live = 0, chaotic = 0, stuck = 0;
            for (long t = 0; t < b.n_tasks; t++) {
                if (b.state[t] != GP_BIF_DONE)
                    continue;
                live++;
                double l = b.lambda[(size_t)t * b.dim];
                chaotic += l > 0;
                stuck += isinf(l) && l < 0;
            }
            if (write_points(out, &b, &first.model, nd ? &first_nd : NULL) ||
                write_lyapunov(out, &b) ||
                (random && write_peaks(out, &b)) ||
                (random && noise_samples >= 2 && write_noisy(out, &b, noise_samples)))
                rc = 1;
            if (rc == 0 && plot && draw(out, figure, &b, spec.param[0], first.name))
                rc = 1;
            if (!quiet)
                fprintf(stderr,
                        "gearpi " CMD ": %s over %d values, %ld attractors (both directions): "
                        "%ld with lambda1 > 0, %ld sticking; branches %.2f s, all %.2f s on "
                        "%d process%s\n",
                        spec.param[0], b.n_values, live, chaotic, stuck, t_branches,
                        gp_cli_wall_time() - t0, size, size > 1 ? "es" : "");
            if (random && !quiet)
                fprintf(stderr, "gearpi " CMD ": random response: density peaks at %d values, "
                                "%.2f s\n", b.n_values, t_random);
            if (n_failed_random > 0) {
                fprintf(stderr, "gearpi " CMD ": the density failed at %ld values (left out of "
                                "peaks.csv); the first: %s\n",
                        n_failed_random, err.message);
                rc = 1;
            }
            if (n_failed > 0) {
                fprintf(stderr, "gearpi " CMD ": %ld attractors failed (left out of the files); "
                                "the first: %s\n",
                        n_failed, err.message);
                rc = 1;
            }
            if (rc == 0 && !quiet)
                fprintf(stderr, "gearpi " CMD ": wrote %s/bifurcation.csv, %s/lyapunov.csv%s%s\n",
                        out, out, random ? ", peaks.csv" : "", plot ? " and the figure" : "");
        }
    } else if (gp_cli_signal_caught()) {
        rc = 128 + gp_cli_signal_caught();
    }
    gp_cli_signals_restore();
    gp_sweep_mpi_end();
    gp_bifurcation_free(&b);
    gp_case_free(&first);
    free(rest);
    gp_sweep_spec_free(&spec);
    return rc;
}
