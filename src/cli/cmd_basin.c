/* gearpi basin: domains of attraction of the periodic solutions of a case's
 * deterministic model over its state-space box (MODELS.md §4, C3c), written as CSV, with
 * the table of attractors on stdout. A client of gp_basin_compute (det.h). */
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli/cli.h"
#include "cli/commands.h"
#include "cli/progress.h"
#include "gearpi/case.h"
#include "gearpi/det.h"
#include "gearpi/det_nd.h"

#define CMD "basin"

static void usage(FILE *out) {
    fprintf(out,
            "usage: gearpi basin CASE -o OUTDIR [--set SECTION.KEY=VALUE]... [--transient N]\n"
            "                    [--threads N] [--axes A,B] [--box ALO,AHI,BLO,BHI]\n"
            "                    [--fix Y1,..,Yd | --fix attractor]\n"
            "\n"
            "Classifies start states by the periodic solution of the noise-free model that\n"
            "they settle on. The start states are the centres of basin.nx x basin.nv cells\n"
            "over the case's box ([grid] x and v), all at time [time] start = t0. Each is\n"
            "integrated one period T at a time; after the transient (default 50 periods, at\n"
            "most half of basin.max_periods) its states at t0 + kT are checked for a return:\n"
            "it has settled on a period-p orbit (p = 1..8) when each of its last p\n"
            "stroboscopic states lies within basin.tol of the state p periods before. A\n"
            "start state that has not settled after basin.max_periods periods is unsettled.\n"
            "Two orbits are the same attractor when all their stroboscopic points agree\n"
            "within max(1e-3, 100 basin.tol) for some phase of the cycle. Attractors are\n"
            "numbered from 1 in order of first appearance in the grid (row by row from the\n"
            "lowest v, each row from the lowest x); the result does not depend on the\n"
            "number of threads.\n"
            "\n"
            "options:\n"
            "  -o, --out DIR      write DIR/map.csv, DIR/axes.csv, DIR/attractors.csv (DIR is\n"
            "                     created; nothing else is written there)\n"
            "      --set S.K=V    override a case key (repeatable): basin.nx=100, basin.nv=72,\n"
            "                     basin.max_periods, basin.tol, grid.x=lo,hi,cells, ...\n"
            "      --transient N  periods integrated before returns are looked for\n"
            "      --threads N    OpenMP threads (default: OMP_NUM_THREADS or all cores)\n"
            "  -h, --help         this text\n"
            "\n"
            "map.csv         nv lines of nx comma-separated attractor numbers, no header;\n"
            "                line 1 is the lowest v, column 1 the lowest x; 0 = no attractor\n"
            "                (unsettled, escaped beyond |x| or |v| = 1e3, or failed)\n"
            "axes.csv        header axis,index,value: the start-state coordinates, x rows\n"
            "                (index 0..nx-1) then v rows (index 0..nv-1)\n"
            "attractors.csv  header id,period,x,v,fraction: attractor number, period in\n"
            "                multiples of T, one of its stroboscopic states (the one with\n"
            "                least x: the state at t = t0 + kT, a start for `gearpi det\n"
            "                --from x,v`), and the fraction of all start states it attracts\n"
            "\n"
            "d-dimensional cases (d > 2: type = linear, type = two-stage, [noise] type = ou):\n"
            "a 2-D slice through the d-dimensional state. --axes A,B names its two\n"
            "coordinates (default the first mesh's x and v: x1,v1 for C5, x,v for an OU\n"
            "load), --box their ranges (default their [grid] axes); the other coordinates\n"
            "are fixed at the [initial] mean, at --fix Y1,..,Yd (d numbers; the entries of\n"
            "A and B are replaced), or with --fix attractor on the stroboscopic state of\n"
            "the periodic solution that the mean settles on (Newton on the p-period map).\n"
            "Returns are tested on all d coordinates. axes.csv names the axes (A,index,value\n"
            "then B rows) and attractors.csv has id,period,<every coordinate>,fraction: the\n"
            "whole stroboscopic state (a start for gearpi det --from).\n"
            "\n"
            "All quantities are dimensionless (docs/MODELS.md §5). The same table is printed\n"
            "on stdout, with the counts of start states that did not settle.\n");
}

static int write_map(const gp_basin *b, const char *dir) {
    gp_cli_out_file of;
    if (gp_cli_out_open("gearpi " CMD, &of, dir, "map.csv"))
        return -1;
    for (int iv = 0; iv < b->nv; iv++)
        for (int ix = 0; ix < b->nx; ix++)
            fprintf(of.f, "%d%c", b->map[(long)iv * b->nx + ix], ix + 1 < b->nx ? ',' : '\n');
    return gp_cli_out_commit("gearpi " CMD, &of);
}

static int write_axes(const gp_basin *b, const char *dir) {
    gp_cli_out_file of;
    if (gp_cli_out_open("gearpi " CMD, &of, dir, "axes.csv"))
        return -1;
    fprintf(of.f, "axis,index,value\n");
    for (int i = 0; i < b->nx; i++)
        fprintf(of.f, "x,%d,%.17g\n", i, b->x[i]);
    for (int i = 0; i < b->nv; i++)
        fprintf(of.f, "v,%d,%.17g\n", i, b->v[i]);
    return gp_cli_out_commit("gearpi " CMD, &of);
}

static int write_attractors(const gp_basin *b, const char *dir) {
    gp_cli_out_file of;
    if (gp_cli_out_open("gearpi " CMD, &of, dir, "attractors.csv"))
        return -1;
    fprintf(of.f, "id,period,x,v,fraction\n");
    for (int a = 0; a < b->n_attractors; a++) {
        const gp_attractor *at = &b->attractors[a];
        fprintf(of.f, "%d,%d,%.17g,%.17g,%.17g\n", at->id, at->period, at->point.x, at->point.v,
                at->fraction);
    }
    return gp_cli_out_commit("gearpi " CMD, &of);
}

static void print_table(const gp_case *c, const gp_basin_opts *o, const gp_basin *b, double wall) {
    long n = (long)b->nx * b->nv;
    printf("basin of %s: %d x %d start states over [%g, %g] x [%g, %g], t0 = %g, T = %.10g\n",
           c->name, b->nx, b->nv, o->x_lo, o->x_hi, o->v_lo, o->v_hi, b->t0, b->period);
    printf("%4s %6s %22s %22s %10s\n", "id", "period", "x", "v", "fraction");
    for (int a = 0; a < b->n_attractors; a++) {
        const gp_attractor *at = &b->attractors[a];
        printf("%4d %6d %22.15g %22.15g %10.6f\n", at->id, at->period, at->point.x, at->point.v,
               at->fraction);
    }
    printf("unsettled %ld, escaped %ld, failed %ld of %ld; %.1f periods per start state; "
           "%.2f s\n",
           b->unsettled, b->escaped, b->failed, n, b->mean_periods, wall);
}

static int parse_count(const char *opt, const char *text, int lo, int hi, int *out) {
    char *e;
    errno = 0;
    long v = strtol(text, &e, 10);
    if (e == text || *e || errno || v < lo || v > hi) {
        fprintf(stderr, "gearpi " CMD ": %s must be an integer in %d..%d\n", opt, lo, hi);
        return -1;
    }
    *out = (int)v;
    return 0;
}

/* ---- a 2-D slice of a d-dimensional case (det_nd.h) ---------------------------------- */

static int coord_index(const gp_det_nd *m, const char *name, size_t len) {
    for (int a = 0; a < m->d; a++)
        if (strlen(m->coord[a]) == len && !strncmp(m->coord[a], name, len))
            return a;
    return -1;
}

/* The stroboscopic state of the periodic solution that the [initial] mean settles on
 * (transient periods, then Newton on the p-period map, the least p <= 8), into y. */
static int attractor_state(const gp_det_nd *m, const gp_basin_opts *o, const double *mean,
                           double *y) {
    gp_var_state s;
    gp_det_nd_state_init(m, &s, mean, 0);
    gp_error err;
    gp_error_clear(&err);
    const int periods = o->transient > 100 ? o->transient : 100;
    if (gp_det_nd_flow(m, &o->flow, o->t0, o->t0 + periods * m->period, &s, NULL, &err) != GP_OK)
        return gp_cli_fail(CMD, &err);
    for (int p = 1; p <= GP_DET_MAX_ORDER; p++) {
        double re[GP_LYAP_MAX_DIM], im[GP_LYAP_MAX_DIM];
        if (gp_det_nd_periodic_orbit(m, NULL, o->t0, p, s.y, 0, y, re, im, &err) == GP_OK)
            return 0;
    }
    fprintf(stderr, "gearpi " CMD ": --fix attractor: no periodic solution of period <= %dT "
                    "from the [initial] mean\n", GP_DET_MAX_ORDER);
    return 1;
}

static int run_nd(gp_case *cs, const char *outdir, const char *axes, const char *box,
                  const char *fix, int transient, int threads) {
    static gp_det_nd m;
    gp_error err;
    gp_error_clear(&err);
    if (gp_case_det_nd(cs, &m, &err) != GP_OK)
        return gp_cli_fail(CMD, &err);
    const int d = m.d;
    int ax = 0, av = -1;
    if (axes) {
        const char *comma = strchr(axes, ',');
        ax = comma ? coord_index(&m, axes, (size_t)(comma - axes)) : -1;
        av = comma ? coord_index(&m, comma + 1, strlen(comma + 1)) : -1;
        if (ax < 0 || av < 0 || ax == av) {
            fprintf(stderr, "gearpi " CMD ": --axes A,B: two different coordinates of");
            for (int a = 0; a < d; a++)
                fprintf(stderr, " %s", m.coord[a]);
            fprintf(stderr, " (got '%s')\n", axes);
            return 2;
        }
    } else { /* the first mesh's x and v */
        for (int a = 0; a < d; a++)
            if (m.coord[a][0] == 'v' && !strcmp(m.coord[a] + 1, m.coord[0] + 1))
                av = a;
        if (av < 0)
            av = 1;
    }
    gp_basin_opts o;
    gp_case_basin_setup(cs, &o);
    o.threads = threads;
    if (transient >= 0)
        o.transient = transient;
    const gp_axis *A = gp_case_nd_axis(cs, ax), *V = gp_case_nd_axis(cs, av);
    o.x_lo = A->lo;
    o.x_hi = A->hi;
    o.v_lo = V->lo;
    o.v_hi = V->hi;
    if (box) {
        double bx[4];
        if (gp_cli_parse_numbers(box, 4, bx) || !(bx[0] < bx[1]) || !(bx[2] < bx[3])) {
            fprintf(stderr, "gearpi " CMD ": --box needs ALO,AHI,BLO,BHI (lo < hi), got '%s'\n",
                    box);
            return 2;
        }
        o.x_lo = bx[0];
        o.x_hi = bx[1];
        o.v_lo = bx[2];
        o.v_hi = bx[3];
    }
    double base[GP_LYAP_MAX_DIM];
    memcpy(base, cs->nd.mean, sizeof(double) * (size_t)d);
    if (fix && !strcmp(fix, "attractor")) {
        if (attractor_state(&m, &o, cs->nd.mean, base))
            return 1;
    } else if (fix && gp_cli_parse_numbers(fix, d, base)) {
        fprintf(stderr, "gearpi " CMD ": --fix needs %d numbers or 'attractor', got '%s'\n", d,
                fix);
        return 2;
    }
    gp_cli_progress pr;
    gp_progress prog = gp_cli_progress_start(&pr, CMD, m.period);
    gp_basin b = {0};
    gp_status st = gp_det_nd_basin(&m, &o, ax, av, base, &prog, &b, &err);
    double wall = gp_cli_progress_finish(&pr);
    if (st != GP_OK)
        return gp_cli_fail(CMD, &err);
    int rc = 1;
    gp_cli_out_file of = {0};
    if (gp_cli_make_dirs(outdir)) {
        fprintf(stderr, "gearpi " CMD ": cannot create %s: %s\n", outdir, strerror(errno));
        goto done;
    }
    if (write_map(&b, outdir))
        goto done;
    if (gp_cli_out_open("gearpi " CMD, &of, outdir, "axes.csv"))
        goto done;
    fprintf(of.f, "axis,index,value\n");
    for (int i = 0; i < b.nx; i++)
        fprintf(of.f, "%s,%d,%.17g\n", m.coord[ax], i, b.x[i]);
    for (int i = 0; i < b.nv; i++)
        fprintf(of.f, "%s,%d,%.17g\n", m.coord[av], i, b.v[i]);
    if (gp_cli_out_commit("gearpi " CMD, &of))
        goto done;
    if (gp_cli_out_open("gearpi " CMD, &of, outdir, "attractors.csv"))
        goto done;
    fprintf(of.f, "id,period");
    for (int a = 0; a < d; a++)
        fprintf(of.f, ",%s", m.coord[a]);
    fprintf(of.f, ",fraction\n");
    for (int a = 0; a < b.n_attractors; a++) {
        fprintf(of.f, "%d,%d", b.attractors[a].id, b.attractors[a].period);
        for (int q = 0; q < d; q++)
            fprintf(of.f, ",%.17g", b.point_nd[(size_t)a * d + q]);
        fprintf(of.f, ",%.17g\n", b.attractors[a].fraction);
    }
    if (gp_cli_out_commit("gearpi " CMD, &of))
        goto done;
    printf("basin of %s: %d x %d start states over %s in [%g, %g] x %s in [%g, %g], the other "
           "coordinates at (", cs->name, b.nx, b.nv, m.coord[ax], o.x_lo, o.x_hi, m.coord[av],
           o.v_lo, o.v_hi);
    for (int a = 0; a < d; a++)
        printf("%s%s = %.10g", a ? ", " : "", m.coord[a], base[a]);
    printf("), t0 = %g, T = %.10g\n", b.t0, b.period);
    for (int a = 0; a < b.n_attractors; a++) {
        printf("%4d %6d", b.attractors[a].id, b.attractors[a].period);
        for (int q = 0; q < d; q++)
            printf(" %s = %.12g", m.coord[q], b.point_nd[(size_t)a * d + q]);
        printf("  fraction %.6f\n", b.attractors[a].fraction);
    }
    printf("unsettled %ld, escaped %ld, failed %ld of %ld; %.1f periods per start state; %.2f s\n",
           b.unsettled, b.escaped, b.failed, (long)b.nx * b.nv, b.mean_periods, wall);
    rc = fflush(stdout) != 0;
done:
    gp_cli_out_abandon(&of);
    gp_basin_free(&b);
    return rc;
}

int gp_cmd_basin(int argc, char **argv) {
    enum { OPT_SET = 256, OPT_TRANSIENT, OPT_THREADS, OPT_AXES, OPT_BOX, OPT_FIX };
    static const struct option longopts[] = {{"out", required_argument, NULL, 'o'},
                                             {"set", required_argument, NULL, OPT_SET},
                                             {"transient", required_argument, NULL, OPT_TRANSIENT},
                                             {"threads", required_argument, NULL, OPT_THREADS},
                                             {"axes", required_argument, NULL, OPT_AXES},
                                             {"box", required_argument, NULL, OPT_BOX},
                                             {"fix", required_argument, NULL, OPT_FIX},
                                             {"help", no_argument, NULL, 'h'},
                                             {NULL, 0, NULL, 0}};
    const char *outdir = NULL, *axes = NULL, *box = NULL, *fix = NULL;
    int transient = -1, threads = 0;
    gp_cli_sets sets = {0};
    int c;
    optind = 1;
    while ((c = getopt_long(argc, argv, "o:h", longopts, NULL)) != -1) {
        switch (c) {
        case 'o':
            outdir = optarg;
            break;
        case OPT_SET:
            if (gp_cli_add_set(&sets, optarg))
                return 2;
            break;
        case OPT_TRANSIENT:
            if (parse_count("--transient", optarg, 0, 100000000, &transient))
                return 2;
            break;
        case OPT_THREADS:
            if (parse_count("--threads", optarg, 0, 4096, &threads))
                return 2;
            break;
        case OPT_AXES:
            axes = optarg;
            break;
        case OPT_BOX:
            box = optarg;
            break;
        case OPT_FIX:
            fix = optarg;
            break;
        default:
            return gp_cli_usage_exit(c, usage);
        }
    }
    if (optind != argc - 1 || !outdir) {
        fprintf(stderr, "gearpi " CMD ": expected a case file and -o OUTDIR\n\n");
        usage(stderr);
        return 2;
    }
    gp_case cs;
    if (gp_cli_load_case(CMD, argv[optind], &sets, &cs))
        return 1;
    if (gp_case_is_nd(&cs)) { /* a 2-D slice of the d-dimensional state */
        int nrc = run_nd(&cs, outdir, axes, box, fix, transient, threads);
        gp_case_free(&cs);
        return nrc;
    }
    if (axes || box || fix) {
        fprintf(stderr, "gearpi " CMD ": --axes, --box and --fix take d-dimensional cases\n");
        gp_case_free(&cs);
        return 2;
    }
    int rc = 1;
    gp_basin b = {0};
    gp_basin_opts o;
    gp_case_basin_setup(&cs, &o);
    o.threads = threads;
    if (transient >= 0)
        o.transient = transient;

    gp_cli_progress pr;
    gp_progress prog = gp_cli_progress_start(&pr, CMD, gp_model_period(&cs.model));
    gp_error err;
    gp_error_clear(&err);
    gp_status st = gp_basin_compute(&cs.model, &o, &prog, &b, &err);
    double wall = gp_cli_progress_finish(&pr);
    if (st != GP_OK) {
        rc = gp_cli_fail(CMD, &err);
        goto done;
    }
    if (gp_cli_make_dirs(outdir)) {
        fprintf(stderr, "gearpi " CMD ": cannot create %s: %s\n", outdir, strerror(errno));
        goto done;
    }
    if (write_map(&b, outdir) || write_axes(&b, outdir) || write_attractors(&b, outdir))
        goto done;
    print_table(&cs, &o, &b, wall);
    if (b.failed)
        fprintf(stderr,
                "gearpi " CMD ": warning: the integration failed for %ld start states; "
                "first: %s\n",
                b.failed, b.failure);
    rc = fflush(stdout) != 0;
done:
    gp_basin_free(&b);
    gp_case_free(&cs);
    return rc;
}
