/* gearpi sweep: the random frequency response of a case over one or two parameters
 * (sweep.h; docs/SWEEP.md). Reads the case and its [sweep] section (or sweep.* --set
 * keys), follows the deterministic branches in both directions on rank 0, computes every
 * point's record (on one process or shared among MPI ranks: sweep_mpi.c), and keeps one
 * HDF5 file for the whole sweep, rewritten atomically after every point: a sweep that is
 * stopped (Ctrl-C, SIGTERM, --max-points, a crash) continues where it was when the same
 * command is run again, without recomputing finished points. --table prints a sweep file
 * as CSV. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "cli/cli.h"
#include "cli/commands.h"
#include "cli/progress.h"
#include "cli/signals.h"
#include "cli/sweep_read.h"
#include "cli/sweep_mpi.h"
#include "gearpi/plot.h"
#include "gearpi/sweep.h"
#include "gearpi/sweep_case.h"

#define CMD "sweep"
/* Up to this many processes rank 0 computes points too; beyond, it only serves. */
#define MASTER_COMPUTES_MAX 4

static void usage(FILE *out) {
    fprintf(out,
            "usage: gearpi sweep CASE -o SWEEP.h5 [--set SECTION.KEY=VALUE]... [--threads N]\n"
            "                    [--restart] [--max-points K] [-q]\n"
            "       mpirun -n K gearpi sweep CASE -o SWEEP.h5 ...    (K processes)\n"
            "       gearpi sweep --table SWEEP.h5 [--no-cost] [--units U]   (the records as CSV)\n"
            "       gearpi sweep --branches SWEEP.h5               (the deterministic branches)\n"
            "\n"
            "The random frequency response: the case is run at every value of one parameter\n"
            "(or every pair of values of two), each a numeric case key such as model.omega,\n"
            "noise.s0, model.f0. At each value:\n"
            "  - the deterministic attractors, followed in both sweep directions: at the first\n"
            "    value an attractor search (a basin map of sweep.search start states over the\n"
            "    box), then each branch is integrated on from its state at the previous value,\n"
            "    so a branch stays on its solution until that disappears and then jumps (the\n"
            "    hysteresis of the frequency response shows as different up and down curves);\n"
            "  - the periodic steady density p(x, v) by path integration at phase t = kT\n"
            "    (gp_pi_steady: the eigenvector of the one-period operator; if that fails, the\n"
            "    case's [time] is stepped from its [initial] density), and one more period of\n"
            "    steps with the period averages of: mean and RMS of x and v, of the dynamic\n"
            "    load (the mesh force kappa(t) g(x); smooth: kappa(t)(a0 + a1 x + a3 x^3)), the\n"
            "    region probabilities (back contact x < -1, separated, drive contact x > 1),\n"
            "    the Rice rates of tooth separation, recontact and back-side impact (rattle:\n"
            "    wall impacts); the number of density peaks; the probability within\n"
            "    sweep.radius of each deterministic attractor.\n"
            "\n"
            "The sweep is given in the case file's [sweep] section or by --set sweep.KEY=V:\n"
            "  param = model.omega        the parameter (any numeric case key)\n"
            "  values = 0.5:1.5:0.01      FIRST:LAST:STEP, or a list 0.5, 0.75, 1\n"
            "  param2, values2            a second parameter (points = all pairs; the\n"
            "                             branches are followed along param for each value2)\n"
            "  method = steady            steady (default) or stepping (the case's [time])\n"
            "  steady_tol = 1e-9          residual asked of the steady state\n"
            "  peak_threshold = 0.05      peaks count above this fraction of the maximum\n"
            "  radius = 0.25              mass near an attractor: within this (x, v) distance\n"
            "  search = 16, 12            start states of the attractor search\n"
            "  search_all = 0             1: search at every value (new branches may start)\n"
            "  transient = 100            periods before returns are looked for\n"
            "  max_periods = 400          then give up (unsettled: chaotic or long transient)\n"
            "  det_tol = 1e-7             return tolerance of the stroboscopic states\n"
            "  rice_points = 64           velocity quadrature points of the Rice rates\n"
            "\n"
            "SWEEP.h5 holds the whole sweep (docs/SWEEP.md) and is rewritten after every point\n"
            "(atomically). Run the same command again after an interruption and it goes on\n"
            "with the points not yet done; a file of another sweep is refused (--restart\n"
            "starts it over). Under mpirun, rank 0 hands out the points one at a time to the\n"
            "ranks that ask (points differ in cost), computes points itself and writes the\n"
            "file (with more than 4 processes rank 0 only hands out and writes); the records are\n"
            "the same bits whatever the number of processes or threads.\n"
            "\n"
            "options:\n"
            "  -o, --out FILE     the sweep file (HDF5)\n"
            "      --set S.K=V    override a case key or a sweep key (repeatable)\n"
            "      --threads N    OpenMP threads per process (default: all)\n"
            "      --restart      discard the points of an existing FILE and start over\n"
            "      --max-points K compute at most K points in this run, then stop (resumable)\n"
            "      --write-every S  rewrite the file at most every S seconds (default 0: after\n"
            "                     every point; large sweeps on many processes: e.g. 30, so\n"
            "                     that rank 0 is not busy writing; the file is always\n"
            "                     written at the end and when stopped by a signal)\n"
            "      --table FILE   print the records of a sweep file as CSV (one row per point,\n"
            "                     undone points too, with done = 0; status ok, failed or\n"
            "                     todo; the message of a failed point last); --no-cost leaves\n"
            "                     out the rank and wall-time columns (which differ from run to\n"
            "                     run)\n"
            "      --units U      with --table: dimensionless (default) or physical, for a\n"
            "                     case with [physical] (docs/UNITS.md): each point's mesh\n"
            "                     frequency in Hz (and the input speed in rpm with\n"
            "                     physical.z1) after the parameters; lengths in um,\n"
            "                     velocities in m/s, the mesh force in N, rates per second,\n"
            "                     by the scales of each point's case (column names with the\n"
            "                     unit: mean_x_um, rate_back_impact_per_s, ...)\n"
            "      --branches FILE  print the deterministic branches as CSV\n"
            "  -q, --quiet        no line per point\n"
            "  -h, --help         this text\n"
            "\n"
            "A d-dimensional case (docs/MODELS.md §8: type = two-stage, linear, or noise.type =\n"
            "ou) is swept too: at each value the engine steps the case's [initial] density to\n"
            "the first t = kT at or after its [time] end and one period more, and the record\n"
            "holds, per mesh i = 1, 2 (the first two degrees of freedom), the period averages\n"
            "of the mean, RMS and random part of x_i and v_i, of the dynamic mesh force with\n"
            "its damping (units of mean(k_i) b: N with --units physical) and the probabilities\n"
            "of x_i < -1, |x_i| <= 1, x_i > 1 (columns mean_x1 .. p_drive2, stepped, periods,\n"
            "phases, mass_ratio); with method = steady (the default) the density is the\n"
            "periodic steady state of the engine's period map (stepped = 0, its residual),\n"
            "unless it is not reached or the grid lets the period map gain mass (then the\n"
            "[time] is stepped from [initial], stepped = 1, with a note). The deterministic\n"
            "branches: one per direction from the [initial] mean, the periodic solution of\n"
            "the noise-free flow continued from value to value (as gearpi bifurcation) and\n"
            "made exact by Newton on the period map (--branches: its state, each mesh's\n"
            "range, mean, RMS and force RMS, lambda1, the largest multiplier). For the\n"
            "two-stage train, model.omega1 swept moves model.omega2 at the case's ratio (and\n"
            "the other way round); a case in gear data sweeps physical.speed (rpm).\n"
            "  e.g. gearpi sweep examples/c5-physical.ini -o c5-speed.h5 \\\n"
            "         --set sweep.param=physical.speed --set sweep.values=8000:12000:500\n"
            "\n"
            "A point that fails (e.g. no probability left in the box) is recorded as failed\n"
            "with its message (status and message columns of --table; its record NaN) and the\n"
            "sweep goes on with the other points; a resumed run does not redo it (--restart\n"
            "does).\n"
            "\n"
            "Exit status: 0 (also when --max-points stopped the sweep early: the summary says\n"
            "how many points are left), 1 on an error or when a point of the file failed (a\n"
            "summary line names the first), 2 on bad usage, 128 + the signal when stopped by\n"
            "SIGINT or SIGTERM. Figure: gearpi plot SWEEP.h5.\n"
            "Example: gearpi sweep examples/c3_sweep.ini -o c3-sweep.h5\n"
            "         gearpi sweep examples/c3b.ini -o s.h5 --set sweep.param=model.omega \\\n"
            "                --set sweep.values=0.6:0.9:0.05 --set time.dt=T/12\n");
    fprintf(out, "\nthis build: MPI %s\n",
            gp_sweep_mpi_available() ? "enabled (run under mpirun to share the points)"
                                     : "disabled (every point runs in this process)");
}

/* ---- --table and --branches ---------------------------------------------------------- */

static void put_value(double v) {
    if (isnan(v))
        printf(",nan");
    else
        printf(",%.17g", v);
}

/* text as one quoted CSV field (RFC 4180): quotes doubled, line breaks as spaces. */
static void put_quoted(const char *text) {
    putchar('"');
    for (const char *c = text; *c; c++) {
        if (*c == '"')
            putchar('"');
        putchar(*c == '\n' || *c == '\r' ? ' ' : *c);
    }
    putchar('"');
}

/* Read the sweep file path into d; on failure print "gearpi WHO: message" and return 1. */
static int read_sweep(const char *who, const char *path, gp_sweep_data *d) {
    gp_error err;
    gp_error_clear(&err);
    if (gp_sweep_read_h5(path, d, &err) != GP_OK)
        return gp_cli_fail(who, &err);
    return 0;
}

/* The unit of each record column in physical units (docs/UNITS.md): its quantity and the
 * suffix of its name; lengths in um. */
static void record_unit(int k, gp_quantity *q, const char **suffix) {
    *q = GP_QUANTITY_NUMBER;
    *suffix = "";
    switch (k) {
    case GP_SWEEP_MEAN_X: case GP_SWEEP_RMS_X: case GP_SWEEP_SD_X:
        *q = GP_QUANTITY_LENGTH, *suffix = "_um";
        break;
    case GP_SWEEP_MEAN_V: case GP_SWEEP_RMS_V:
        *q = GP_QUANTITY_VELOCITY, *suffix = "_m_s";
        break;
    case GP_SWEEP_MEAN_LOAD: case GP_SWEEP_RMS_LOAD:
        *q = GP_QUANTITY_FORCE, *suffix = "_N";
        break;
    case GP_SWEEP_RATE_SEPARATION: case GP_SWEEP_RATE_RECONTACT: case GP_SWEEP_RATE_BACK_IMPACT:
    case GP_SWEEP_RATE_WALL_LO: case GP_SWEEP_RATE_WALL_HI:
        *q = GP_QUANTITY_RATE, *suffix = "_per_s";
        break;
    default:
        break;
    }
}

/* The unit of column k of a d-dimensional record (gp_sweep_nd_record_names): *mesh is the
 * mesh (0, 1) of a force, whose unit is that stage's, else -1. */
static void nd_record_unit(int k, gp_quantity *q, const char **suffix, int *mesh) {
    *q = GP_QUANTITY_NUMBER, *suffix = "", *mesh = -1;
    int off = k - GP_SWEEP_ND_MESH;
    if (off < 0 || off >= GP_SWEEP_ND_MESHES * GP_SWEEP_ND_PER_MESH)
        return;
    switch (off % GP_SWEEP_ND_PER_MESH) {
    case GP_SWEEP_ND_MEAN_X: case GP_SWEEP_ND_RMS_X: case GP_SWEEP_ND_SD_X:
        *q = GP_QUANTITY_LENGTH, *suffix = "_um";
        break;
    case GP_SWEEP_ND_MEAN_V: case GP_SWEEP_ND_RMS_V: case GP_SWEEP_ND_SD_V:
        *q = GP_QUANTITY_VELOCITY, *suffix = "_m_s";
        break;
    case GP_SWEEP_ND_MEAN_LOAD: case GP_SWEEP_ND_RMS_LOAD:
        *q = GP_QUANTITY_FORCE, *suffix = "_N", *mesh = off / GP_SWEEP_ND_PER_MESH;
        break;
    default:
        break;
    }
}

/* The scales and the mesh frequency (dimensionless omega) of point i of d, from its case
 * (the case text, the --set overrides and the point's values). Returns 0, or 1 after the
 * message. */
static int point_scales(const gp_sweep_data *d, long i, gp_physical_scales *sc, double *omega,
                        gp_physical_scales *sc2) {
    const char *set[GP_CLI_MAX_SET];
    char *sets = strdup(d->sets ? d->sets : "");
    int n = 0;
    for (char *line = sets ? strtok(sets, "\n") : NULL; line && n < GP_CLI_MAX_SET;
         line = strtok(NULL, "\n"))
        set[n++] = line;
    gp_sweep_problem pb = {d->case_text, d->case_name, n, set, &d->spec};
    gp_case c;
    gp_error err;
    gp_error_clear(&err);
    int rc = 0;
    if (!sets) {
        fprintf(stderr, "gearpi " CMD ": out of memory\n");
        rc = 1;
    } else if (gp_sweep_point_case(&pb, i, &c, &err) != GP_OK) {
        rc = gp_cli_fail(CMD, &err);
    } else {
        if (!c.physical.given) {
            fprintf(stderr, "gearpi " CMD ": --units physical: the sweep's case has no "
                            "[physical] section, so no scales (docs/UNITS.md)\n");
            rc = 1;
        }
        *sc = c.physical.scales;
        *omega = gp_case_is_nd(&c) && (int)c.model.type == (int)GP_MODEL_TWO_STAGE
                     ? c.model.train.omega1 /* mesh 1's */
                     : c.model.omega;
        if (sc2) /* a two-stage train's stage 2 (its force unit mean(k2) b) */
            *sc2 = c.physical.scales2.length > 0 ? c.physical.scales2 : c.physical.scales;
        gp_case_free(&c);
    }
    free(sets);
    return rc;
}

static int print_table(const char *path, int no_cost, int physical) {
    gp_sweep_data d;
    if (read_sweep(CMD, path, &d))
        return 1;
    const gp_sweep_spec *s = &d.spec;
    gp_physical_scales sc, sc2;
    double omega = 0;
    memset(&sc, 0, sizeof sc);
    memset(&sc2, 0, sizeof sc2);
    const int n_rec = d.nd ? GP_SWEEP_ND_REC_COUNT : GP_SWEEP_REC_COUNT;
    if (physical && d.n_points > 0 && point_scales(&d, 0, &sc, &omega, &sc2)) {
        gp_sweep_data_free(&d);
        return 1;
    }
    int rpm = physical && sc.teeth > 0;
    printf("index,%s", s->param[0]);
    if (s->n_params > 1)
        printf(",%s", s->param[1]);
    if (physical)
        printf(",mesh_frequency_Hz%s", rpm ? ",input_speed_rpm" : "");
    printf(",done,status,evaluations");
    if (!no_cost)
        printf(",rank,cost_seconds");
    for (int k = 0; k < n_rec; k++) {
        gp_quantity q;
        const char *suffix;
        int mesh;
        if (d.nd)
            nd_record_unit(k, &q, &suffix, &mesh);
        else
            record_unit(k, &q, &suffix);
        printf(",%s%s", d.nd ? gp_sweep_nd_record_names[k] : gp_sweep_record_names[k],
               physical ? suffix : "");
    }
    printf(",message\n");
    for (long i = 0; i < d.n_points; i++) {
        double v[2];
        gp_sweep_point_values(s, i, v);
        if (physical && i > 0 && point_scales(&d, i, &sc, &omega, &sc2)) {
            gp_sweep_data_free(&d);
            return 1;
        }
        printf("%ld", i);
        put_value(v[0]);
        if (s->n_params > 1)
            put_value(v[1]);
        if (physical) {
            double f[2] = {omega, omega};
            gp_units_from_dimensionless(&sc, "Hz", &f[0], 1, NULL);
            put_value(f[0]);
            if (rpm && gp_units_from_dimensionless(&sc, "rpm", &f[1], 1, NULL) == GP_OK)
                put_value(f[1]);
        }
        int failed = d.done[i] && d.status[i] != GP_OK;
        printf(",%d,%s,%d", d.done[i], !d.done[i] ? "todo" : failed ? "failed" : "ok",
               d.evaluations[i]);
        if (!no_cost)
            printf(",%d,%.6g", d.rank[i], d.cost[i]);
        for (int k = 0; k < n_rec; k++) {
            double x = d.record[i * GP_SWEEP_REC_COUNT + k];
            if (physical) {
                gp_quantity q;
                const char *suffix;
                int mesh = -1;
                if (d.nd)
                    nd_record_unit(k, &q, &suffix, &mesh);
                else
                    record_unit(k, &q, &suffix);
                x *= gp_physical_scale(mesh == 1 ? &sc2 : &sc, q) *
                     (q == GP_QUANTITY_LENGTH ? 1e6 : 1);
            }
            put_value(x);
        }
        printf(",");
        if (failed) /* one CSV field: quoted, inner quotes doubled, on one line */
            put_quoted(d.message[i] ? d.message[i] : "");
        printf("\n");
    }
    gp_sweep_data_free(&d);
    return fflush(stdout) ? 1 : 0;
}

static int print_branches(const char *path) {
    gp_sweep_data d;
    if (read_sweep(CMD, path, &d))
        return 1;
    const gp_sweep_spec *s = &d.spec;
    const int n1 = s->n_values[0], B = GP_SWEEP_MAX_BRANCHES, C = GP_SWEEP_DET_COUNT;
    char nd_names[GP_SWEEP_DET_COUNT][GP_SWEEP_DET_NAME_MAX];
    int n_col = C; /* a d-dimensional sweep: its named columns, without the unused tail */
    if (d.nd) {
        gp_sweep_det_nd_names(d.det_dim, (const char(*)[8])d.det_coord, nd_names);
        n_col = GP_SWEEP_DET_ND_USED;
    }
    printf("direction,row,%s", s->param[0]);
    if (s->n_params > 1)
        printf(",%s", s->param[1]);
    printf(",branch");
    for (int k = 0; k < n_col; k++)
        if (!d.nd || strcmp(nd_names[k], "unused"))
            printf(",%s", d.nd ? nd_names[k] : gp_sweep_det_names[k]);
    printf("\n");
    for (int dir = 0; dir < 2; dir++)
        for (int row = 0; row < d.n_rows; row++) {
            if (!d.det_done[row])
                continue;
            const double *base = (dir ? d.det_down : d.det_up) + (size_t)row * n1 * B * C;
            for (int i1 = 0; i1 < n1; i1++)
                for (int b = 0; b < B; b++) {
                    const double *r = base + ((size_t)i1 * B + b) * C;
                    if (r[GP_SWEEP_DET_STATUS] == 0)
                        continue;
                    printf("%s,%d", dir ? "down" : "up", row);
                    put_value(s->values[0][i1]);
                    if (s->n_params > 1)
                        put_value(s->values[1][row]);
                    printf(",%d", b);
                    for (int k = 0; k < n_col; k++)
                        if (!d.nd || strcmp(nd_names[k], "unused"))
                            put_value(r[k]);
                    printf("\n");
                }
        }
    gp_sweep_data_free(&d);
    return fflush(stdout) ? 1 : 0;
}

/* ---- gearpi plot SWEEP.h5 ------------------------------------------------------------ */

/* The records and branches of d in physical units (um, N) for the figure; the scales must
 * be the same at every point (not so when a gear datum that sets them is swept). Returns 0,
 * or 1 after the message; *contact_um gets b in um (the contact displacement). */
static int sweep_to_physical(gp_sweep_data *d, double *contact_um) {
    gp_physical_scales sc, first, sc2, first2;
    double omega;
    for (long i = 0; i < d->n_points; i++) {
        if (point_scales(d, i, &sc, &omega, &sc2))
            return 1;
        if (i == 0)
            first = sc, first2 = sc2;
        else if (sc.length != first.length || sc.force_unit != first.force_unit ||
                 sc2.force_unit != first2.force_unit) {
            fprintf(stderr, "gearpi plot: --units physical: the scales differ between the "
                            "points of the sweep (gearpi sweep --table --units physical gives "
                            "each point's numbers)\n");
            return 1;
        }
    }
    if (d->n_points < 1)
        return 0;
    double L = first.length * 1e6, F = first.force_unit;
    *contact_um = L;
    if (d->nd) { /* per mesh: x in um, the force by its stage's unit; v stays (not drawn) */
        for (long i = 0; i < d->n_points; i++)
            for (int m = 0; m < GP_SWEEP_ND_MESHES; m++) {
                double *c = d->record + i * GP_SWEEP_REC_COUNT + GP_SWEEP_ND_MESH +
                            m * GP_SWEEP_ND_PER_MESH;
                double Fm = m ? first2.force_unit : F;
                c[GP_SWEEP_ND_MEAN_X] *= L, c[GP_SWEEP_ND_RMS_X] *= L, c[GP_SWEEP_ND_SD_X] *= L;
                c[GP_SWEEP_ND_MEAN_LOAD] *= Fm, c[GP_SWEEP_ND_RMS_LOAD] *= Fm;
            }
        size_t nb = (size_t)d->n_rows * (size_t)d->spec.n_values[0] * GP_SWEEP_MAX_BRANCHES;
        for (int dir = 0; dir < 2; dir++) { /* the branches' ranges, RMS and forces */
            double *det = dir ? d->det_down : d->det_up;
            for (size_t k = 0; det && k < nb; k++)
                for (int m = 0; m < GP_SWEEP_ND_MESHES; m++) {
                    double *b = det + k * GP_SWEEP_DET_COUNT + GP_SWEEP_DET_ND_MESH +
                                m * GP_SWEEP_DET_ND_PER_MESH;
                    b[GP_SWEEP_DET_ND_X_MIN] *= L, b[GP_SWEEP_DET_ND_X_MAX] *= L;
                    b[GP_SWEEP_DET_ND_X_MEAN] *= L, b[GP_SWEEP_DET_ND_X_RMS] *= L;
                    b[GP_SWEEP_DET_ND_LOAD_RMS] *= m ? first2.force_unit : F;
                }
        }
        return 0;
    }
    for (long i = 0; i < d->n_points; i++) {
        double *r = d->record + i * GP_SWEEP_REC_COUNT;
        r[GP_SWEEP_MEAN_X] *= L, r[GP_SWEEP_RMS_X] *= L, r[GP_SWEEP_SD_X] *= L;
        r[GP_SWEEP_MEAN_LOAD] *= F, r[GP_SWEEP_RMS_LOAD] *= F;
    }
    size_t n = (size_t)d->n_rows * (size_t)d->spec.n_values[0] * GP_SWEEP_MAX_BRANCHES;
    for (int dir = 0; dir < 2; dir++) {
        double *det = dir ? d->det_down : d->det_up;
        for (size_t k = 0; det && k < n; k++) {
            double *b = det + k * GP_SWEEP_DET_COUNT;
            b[GP_SWEEP_DET_X] *= L, b[GP_SWEEP_DET_X_MIN] *= L, b[GP_SWEEP_DET_X_MAX] *= L;
            b[GP_SWEEP_DET_X_MEAN] *= L, b[GP_SWEEP_DET_X_RMS] *= L;
            b[GP_SWEEP_DET_LOAD_RMS] *= F;
        }
    }
    return 0;
}

int gp_cli_plot_sweep(const char *path, const char *out, int format, int format_given,
                      int width, int height, const char *title, const char *name, int no_run,
                      int physical) {
    char base[4096];
    gp_plot_format fmt = (gp_plot_format)format;
    snprintf(base, sizeof base, "%s", out ? out : path);
    char *dot = strrchr(base, '.');
    if (dot && !strchr(dot, '/')) {
        gp_plot_format f;
        if (!out && !strcmp(dot, ".h5")) {
            *dot = '\0';
        } else if (out && !gp_plot_format_parse(dot + 1, &f)) {
            if (format_given && f != fmt) {
                fprintf(stderr, "gearpi plot: -o %s does not match --format %s\n", out,
                        gp_plot_format_name(fmt));
                return 2;
            }
            fmt = f;
            *dot = '\0';
        }
    }
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", base);
    char *slash = strrchr(dir, '/');
    if (slash && slash != dir) {
        *slash = '\0';
        if (gp_cli_make_dirs(dir)) {
            fprintf(stderr, "gearpi plot: cannot create %s: %s\n", dir, strerror(errno));
            return 1;
        }
    }
    gp_error err;
    gp_error_clear(&err);
    gp_sweep_data d;
    if (gp_sweep_read_h5(path, &d, &err) != GP_OK)
        return gp_cli_fail("plot", &err);
    gp_plot_opts o;
    gp_plot_opts_default(&o);
    o.format = fmt;
    o.width = width;
    o.height = height;
    o.title = title;
    o.name = name ? name : d.case_name;
    if (physical) {
        double contact = 1;
        if (sweep_to_physical(&d, &contact)) {
            gp_sweep_data_free(&d);
            return 1;
        }
        o.physical = 1;
        o.contact = contact;
    }
    gp_status st = gp_plot_sweep(&d, &o, base, &err);
    gp_sweep_data_free(&d);
    if (st != GP_OK)
        return gp_cli_fail("plot", &err);
    char figure[4200], script[4200], log[8192];
    snprintf(script, sizeof script, "%s.gp", base);
    if (no_run) {
        printf("%s\n", script);
        return fflush(stdout) ? 1 : 0;
    }
    if (gp_plot_figure_path(base, fmt, figure, sizeof figure, &err) != GP_OK)
        return gp_cli_fail("plot", &err);
    const char *program = getenv("GEARPI_GNUPLOT");
    st = gp_plot_run(program && *program ? program : NULL, script, figure, log, sizeof log, &err);
    if (st != GP_OK)
        return gp_cli_fail("plot", &err);
    for (char *save = NULL, *line = strtok_r(log, "\n", &save); line;
         line = strtok_r(NULL, "\n", &save))
        fprintf(stderr, "gearpi plot: gnuplot: %s\n", line);
    printf("%s\n", figure);
    return fflush(stdout) ? 1 : 0;
}

/* ---- the run -------------------------------------------------------------------------- */

typedef struct run {
    gp_sweep_problem pb;
    gp_sweep_data *d; /* rank 0 */
    const char *out;
    int threads, quiet, rank;
    int nd; /* the case is d-dimensional: gp_sweep_nd_eval, gp_sweep_det_nd_row */
    long total, done_before, stored;
    double start;
    double write_every; /* seconds between rewrites of the file (0: after every point) */
    double last_write;  /* wall time of the last rewrite */
    int dirty;          /* points stored since the last rewrite */
} run;

/* Rewrite the sweep file (rank 0). */
static gp_status flush_file(run *r, gp_error *err) {
    gp_status st = gp_sweep_write_h5(r->d, r->out, err);
    if (st == GP_OK) {
        r->dirty = 0;
        r->last_write = gp_cli_wall_time();
    }
    return st;
}

static int run_stop(void *ctx) {
    (void)ctx;
    return gp_cli_signal_caught() != 0;
}

/* The progress of one point: the runner's poll, and on a terminal (rank 0) a line with
 * the periods applied so far. */
typedef struct point_progress {
    const gp_progress *poll;
    long index, total;
    int tty;
    double last;
} point_progress;

static int point_progress_fn(void *ctx, long done, long total, double t, double mass) {
    point_progress *p = ctx;
    int stop = gp_progress_report(p->poll, done, total, t, mass);
    double now = gp_cli_wall_time();
    if (p->tty && now - p->last >= 0.2) {
        p->last = now;
        fprintf(stderr, "\r\033[Kgearpi " CMD ": point %ld of %ld: %ld periods", p->index + 1,
                p->total, done);
        fflush(stderr);
    }
    return stop;
}

static gp_status run_compute(void *ctx, long index, const gp_sweep_attractors *att,
                             const gp_progress *poll, double *record, double *cost,
                             gp_error *err) {
    run *r = ctx;
    double t0 = gp_cli_wall_time();
    point_progress pp = {poll, index, r->total, r->rank == 0 && !r->quiet && gp_cli_stderr_is_tty(),
                         t0};
    gp_progress progress = {point_progress_fn, &pp};
    gp_case c;
    gp_status st = gp_sweep_point_case(&r->pb, index, &c, err);
    if (st != GP_OK)
        return st;
    char note[512];
    st = r->nd ? gp_sweep_nd_eval(&c, r->pb.spec, r->threads, &progress, record, note,
                                  sizeof note, err)
               : gp_sweep_eval(&c, r->pb.spec, att, r->threads, &progress, record, note,
                               sizeof note, err);
    gp_case_free(&c);
    if (pp.tty)
        fprintf(stderr, "\r\033[K");
    if (st == GP_OK && note[0] && !r->quiet)
        fprintf(stderr, "gearpi " CMD ": point %ld: %s\n", index, note);
    *cost = gp_cli_wall_time() - t0;
    return st;
}

static void run_attractors(void *ctx, long index, gp_sweep_attractors *att) {
    run *r = ctx;
    const gp_sweep_spec *s = r->pb.spec;
    if (r->nd) { /* no deterministic branches of d > 2 yet */
        memset(att, 0, sizeof *att);
        return;
    }
    long n1 = s->n_values[0], row = index / n1, i1 = index % n1;
    size_t off = ((size_t)row * (size_t)n1 + (size_t)i1) * GP_SWEEP_MAX_BRANCHES * GP_SWEEP_DET_COUNT;
    double tol = fmax(1e-3, 100.0 * s->det_tol);
    gp_sweep_attractors_of(r->d->det_up + off, r->d->det_down + off, tol, att);
}

static gp_status run_store(void *ctx, long index, gp_status status, const char *message,
                           const double *record, double cost, int rank, gp_error *err) {
    run *r = ctx;
    gp_sweep_data *d = r->d;
    if (status == GP_OK) {
        memcpy(d->record + index * GP_SWEEP_REC_COUNT, record,
               GP_SWEEP_REC_COUNT * sizeof *record);
        d->done[index] = 1;
    } else {
        gp_status st = gp_sweep_data_fail(d, index, status, message, err);
        if (st != GP_OK)
            return st;
    }
    d->evaluations[index]++;
    d->rank[index] = rank;
    d->cost[index] = cost;
    r->dirty = 1;
    if (gp_cli_wall_time() - r->last_write >= r->write_every) {
        gp_status st = flush_file(r, err);
        if (st != GP_OK)
            return st;
    }
    r->stored++;
    if (!r->quiet || status != GP_OK) { /* a failure is told even with -q */
        double v[2];
        gp_sweep_point_values(&d->spec, index, v);
        double el = gp_cli_wall_time() - r->start;
        long done = r->done_before + r->stored, left = r->total - done;
        fprintf(stderr,
                "gearpi " CMD ": [%ld/%ld] point %ld %s = %.6g", done, r->total, index,
                d->spec.param[0], v[0]);
        if (d->spec.n_params > 1)
            fprintf(stderr, ", %s = %.6g", d->spec.param[1], v[1]);
        if (status != GP_OK)
            fprintf(stderr, ": FAILED (%s): %s (rank %d, %.2f s); the sweep goes on\n",
                    gp_status_string(status), message, rank, cost);
        else if (r->nd) {
            const double *m1 = record + GP_SWEEP_ND_MESH;
            const double *m2 = m1 + GP_SWEEP_ND_PER_MESH;
            fprintf(stderr,
                    ": rms x1 %.4g, x2 %.4g, p(sep) %.3g, %.3g (rank %d, %.2f s; %.0f s so "
                    "far, about %.0f s left)\n",
                    m1[GP_SWEEP_ND_RMS_X], m2[GP_SWEEP_ND_RMS_X], m1[GP_SWEEP_ND_P_SEPARATED],
                    m2[GP_SWEEP_ND_P_SEPARATED], rank, cost, el,
                    r->stored > 0 ? el / (double)r->stored * (double)left : NAN);
        } else
            fprintf(stderr,
                    ": mean x %.4g, rms x %.4g, p(sep) %.3g, p(back) %.3g, peaks %.0f (rank "
                    "%d, %.2f s; %.0f s so far, about %.0f s left)\n",
                    record[GP_SWEEP_MEAN_X], record[GP_SWEEP_RMS_X],
                    record[GP_SWEEP_P_SEPARATED], record[GP_SWEEP_P_BACK],
                    record[GP_SWEEP_PEAKS], rank, cost, el,
                    r->stored > 0 ? el / (double)r->stored * (double)left : NAN);
    }
    return GP_OK;
}

/* Deterministic branches of the rows not yet done (rank 0), the file written after each. */
static gp_status run_branches(run *r, gp_error *err) {
    gp_sweep_data *d = r->d;
    const int n1 = d->spec.n_values[0];
    size_t row_size = (size_t)n1 * GP_SWEEP_MAX_BRANCHES * GP_SWEEP_DET_COUNT;
    gp_progress none = {NULL, NULL};
    gp_progress stop = gp_cli_progress_stoppable(&none);
    for (int row = 0; row < d->n_rows; row++) {
        if (d->det_done[row])
            continue;
        double t0 = gp_cli_wall_time();
        gp_status st;
        if (r->nd) { /* one branch per direction from the [initial] mean of the row's first
                        point (as gearpi bifurcation) */
            gp_case first;
            st = gp_sweep_point_case(&r->pb, (long)row * n1, &first, err);
            if (st == GP_OK) {
                double seed[GP_SWEEP_DET_ND_MAX_DIM] = {0};
                for (int a = 0; a < first.nd.d && a < GP_SWEEP_DET_ND_MAX_DIM; a++)
                    seed[a] = first.nd.mean[a];
                gp_case_free(&first);
                st = gp_sweep_det_nd_row(r->pb.spec, gp_sweep_problem_case, &r->pb, row, seed,
                                         r->threads, &stop, d->det_up + row * row_size,
                                         d->det_down + row * row_size, d->det_coord,
                                         &d->det_dim, err);
            }
        } else {
            st = gp_sweep_det_row(r->pb.spec, gp_sweep_problem_case, &r->pb, row, +1,
                                  r->threads, &stop, d->det_up + row * row_size, err);
            if (st == GP_OK)
                st = gp_sweep_det_row(r->pb.spec, gp_sweep_problem_case, &r->pb, row, -1,
                                      r->threads, &stop, d->det_down + row * row_size, err);
        }
        if (st != GP_OK)
            return st;
        d->det_done[row] = 1;
        if ((st = flush_file(r, err)) != GP_OK)
            return st;
        if (!r->quiet)
            fprintf(stderr, "gearpi " CMD ": deterministic branches (row %d of %d): up and down "
                    "over %d values, %.2f s\n", row + 1, d->n_rows, n1, gp_cli_wall_time() - t0);
    }
    return GP_OK;
}

int gp_cmd_sweep(int argc, char **argv) {
    enum { OPT_SET = 256, OPT_THREADS, OPT_RESTART, OPT_MAX, OPT_TABLE, OPT_NOCOST, OPT_BRANCHES,
           OPT_WRITE_EVERY, OPT_UNITS };
    static const struct option longopts[] = {
        {"out", required_argument, NULL, 'o'},
        {"set", required_argument, NULL, OPT_SET},
        {"threads", required_argument, NULL, OPT_THREADS},
        {"restart", no_argument, NULL, OPT_RESTART},
        {"max-points", required_argument, NULL, OPT_MAX},
        {"table", required_argument, NULL, OPT_TABLE},
        {"no-cost", no_argument, NULL, OPT_NOCOST},
        {"branches", required_argument, NULL, OPT_BRANCHES},
        {"write-every", required_argument, NULL, OPT_WRITE_EVERY},
        {"units", required_argument, NULL, OPT_UNITS},
        {"quiet", no_argument, NULL, 'q'},
        {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0}};
    const char *out = NULL, *table = NULL, *branches = NULL;
    const char *sweep_sets[GP_CLI_MAX_SET];
    int n_sweep_sets = 0, restart = 0, quiet = 0, no_cost = 0, physical = 0, c;
    long threads = 0, max_points = 0;
    double write_every = 0;
    gp_cli_sets sets = {0};
    optind = 1;
    while ((c = getopt_long(argc, argv, "o:qh", longopts, NULL)) != -1) {
        switch (c) {
        case 'o': out = optarg; break;
        case 'q': quiet = 1; break;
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
        case OPT_MAX:
            if (gp_cli_parse_whole(CMD, "max-points", optarg, 1, GP_SWEEP_MAX_POINTS,
                                   &max_points))
                return 2;
            break;
        case OPT_RESTART: restart = 1; break;
        case OPT_TABLE: table = optarg; break;
        case OPT_NOCOST: no_cost = 1; break;
        case OPT_BRANCHES: branches = optarg; break;
        case OPT_UNITS:
            if ((physical = gp_cli_parse_units(CMD, optarg)) < 0)
                return 2;
            break;
        case OPT_WRITE_EVERY: {
            char *e;
            errno = 0;
            write_every = strtod(optarg, &e);
            if (e == optarg || *e || errno || !(write_every >= 0 && write_every <= 86400)) {
                fprintf(stderr, "gearpi " CMD ": --write-every %s: seconds, 0 .. 86400\n", optarg);
                return 2;
            }
            break;
        }
        default:
            return gp_cli_usage_exit(c, usage);
        }
    }
    if (table || branches) {
        if (optind != argc || (table && branches)) {
            fprintf(stderr, "gearpi " CMD ": --table or --branches takes one sweep file and no CASE\n");
            return 2;
        }
        if (physical && !table) {
            fprintf(stderr, "gearpi " CMD ": --units physical serves --table\n");
            return 2;
        }
        return table ? print_table(table, no_cost, physical) : print_branches(branches);
    }
    if (optind != argc - 1 || !out) {
        fprintf(stderr, "gearpi " CMD ": %s\n\n",
                optind > argc - 1 ? "missing CASE"
                                  : (optind < argc - 1 ? "one CASE only" : "missing -o SWEEP.h5"));
        usage(stderr);
        return 2;
    }
    const char *case_path = argv[optind];

    /* the sweep: [sweep] of the file, then the sweep.* overrides */
    gp_error err;
    gp_error_clear(&err);
    gp_sweep_spec spec;
    char *rest = NULL;
    gp_status st = gp_cli_sweep_read(case_path, sweep_sets, n_sweep_sets, &spec, &rest, &err);
    if (st != GP_OK) {
        free(rest);
        gp_sweep_spec_free(&spec);
        return gp_cli_fail(CMD, &err);
    }
    run r;
    memset(&r, 0, sizeof r);
    r.pb.case_text = rest;
    r.pb.case_name = case_path;
    r.pb.n_set = sets.n;
    r.pb.set = sets.items;
    r.pb.spec = &spec;
    r.out = out;
    r.threads = (int)threads;
    r.quiet = quiet;
    r.total = gp_sweep_n_points(&spec);
    r.write_every = write_every;
    /* every point's case must load: try the first and the last */
    gp_case probe;
    for (int k = 0; k < 2 && st == GP_OK; k++) {
        st = gp_sweep_point_case(&r.pb, k ? r.total - 1 : 0, &probe, &err);
        if (st != GP_OK)
            break;
        if (k == 0)
            r.nd = gp_case_is_nd(&probe);
        else if (r.nd != gp_case_is_nd(&probe))
            st = gp_error_set(&err, GP_ERR_INVALID, "the first and the last point differ in "
                              "the dimension of their state");
        gp_case_free(&probe);
    }
    if (st != GP_OK) {
        free(rest);
        gp_sweep_spec_free(&spec);
        return gp_cli_fail(CMD, &err);
    }

    int rank = 0, size = 1;
    if (gp_sweep_mpi_begin(&argc, &argv, &rank, &size)) {
        free(rest);
        gp_sweep_spec_free(&spec);
        return 1;
    }
    r.rank = rank;
    if (rank != 0)
        r.quiet = 1;
    gp_sweep_runner runner = {&r, run_compute, run_attractors, run_store, run_stop};
    gp_cli_signals_install();
    int rc = 0;
    gp_sweep_data d;
    memset(&d, 0, sizeof d);
    long *todo = NULL, n_todo = 0;
    if (rank == 0) {
        /* the identity of this sweep, and the file: new, resumed or refused */
        size_t len = 1;
        for (int i = 0; i < sets.n; i++)
            len += strlen(sets.items[i]) + 1;
        char *joined = malloc(len);
        if (joined) {
            joined[0] = '\0';
            for (int i = 0; i < sets.n; i++) {
                strcat(joined, sets.items[i]);
                strcat(joined, "\n");
            }
        }
        const char *base = strrchr(case_path, '/');
        st = joined ? gp_sweep_data_init(&d, &spec, GP_VERSION, base ? base + 1 : case_path,
                                         rest, joined, &err)
                    : gp_error_set(&err, GP_ERR_NOMEM, "out of memory");
        free(joined);
        d.nd = r.nd;
        if (st == GP_OK && !restart && access(out, F_OK) == 0) {
            gp_sweep_data old;
            char why[256];
            if (gp_sweep_read_h5(out, &old, &err) != GP_OK) {
                gp_error_prefix(&err, "cannot resume (--restart starts over)");
                st = err.status;
            } else if (!gp_sweep_data_same(&old, &d, why, sizeof why)) {
                st = gp_error_set(&err, GP_ERR_INVALID,
                                  "%s holds another sweep (%s): give another -o, or --restart to "
                                  "replace it",
                                  out, why);
                gp_sweep_data_free(&old);
            } else {
                gp_sweep_data_free(&d);
                d = old;
                long done = 0;
                for (long i = 0; i < d.n_points; i++)
                    done += d.done[i];
                if (!quiet)
                    fprintf(stderr, "gearpi " CMD ": resuming %s: %ld of %ld points done\n", out,
                            done, d.n_points);
            }
        }
        r.d = &d;
        r.start = gp_cli_wall_time();
        if (st == GP_OK && (st = flush_file(&r, &err)) == GP_OK)
            st = run_branches(&r, &err);
        if (st == GP_OK) {
            todo = malloc((size_t)(d.n_points > 0 ? d.n_points : 1) * sizeof *todo);
            if (!todo)
                st = gp_error_set(&err, GP_ERR_NOMEM, "out of memory");
            for (long i = 0; todo && i < d.n_points; i++) {
                if (d.done[i])
                    r.done_before++;
                else
                    todo[n_todo++] = i;
            }
        }
        if (st != GP_OK)
            n_todo = 0; /* the other ranks are told to stop */
        if (st == GP_OK && !quiet)
            fprintf(stderr, "gearpi " CMD ": %ld points to compute (%ld done) on %d process%s\n",
                    n_todo, r.done_before, size, size > 1 ? "es" : "");
    }
    gp_status setup = st;
    long computed = 0;
    gp_error run_err;
    gp_error_clear(&run_err);
    st = gp_sweep_mpi_run(&runner, todo, n_todo, max_points, size <= MASTER_COMPUTES_MAX,
                          rank, size, &computed, &run_err);
    if (rank == 0 && setup == GP_OK && r.dirty) { /* the points stored since the last write */
        gp_error werr;
        gp_error_clear(&werr);
        if (flush_file(&r, &werr) != GP_OK && st == GP_OK) {
            st = werr.status;
            run_err = werr;
        }
    }
    int sig = gp_cli_signal_caught();
    gp_cli_signals_restore();
    if (rank == 0) {
        if (setup == GP_ERR_INTERRUPTED && sig) {
            fprintf(stderr, "gearpi " CMD ": stopped by %s during the deterministic branches; "
                    "%s keeps the rows done: run the same command to continue\n",
                    sig == SIGINT ? "SIGINT" : "SIGTERM", out);
            rc = 128 + sig;
        } else if (setup != GP_OK) {
            rc = gp_cli_fail(CMD, &err);
        } else if (st == GP_ERR_INTERRUPTED && sig) {
            fprintf(stderr, "gearpi " CMD ": stopped by %s after %ld points; %s keeps %ld of %ld: "
                    "run the same command to continue\n",
                    sig == SIGINT ? "SIGINT" : "SIGTERM", computed, out,
                    r.done_before + computed, r.total);
            rc = 128 + sig;
        } else if (st != GP_OK) {
            rc = gp_cli_fail(CMD, &run_err);
        } else {
            long left = n_todo - computed, first = -1;
            long n_failed = gp_sweep_data_failed(&d, &first);
            if (!quiet)
                fprintf(stderr, "gearpi " CMD ": %ld points computed in %.2f s on %d process%s; "
                        "%s: %ld of %ld done%s\n",
                        computed, gp_cli_wall_time() - r.start, size, size > 1 ? "es" : "", out,
                        r.done_before + computed, r.total,
                        left > 0 ? " (--max-points: run the same command to continue)" : "");
            if (n_failed > 0) {
                /* the failed points are done: a resumed run does not redo them */
                double v[2];
                gp_sweep_point_values(&d.spec, first, v);
                fprintf(stderr, "gearpi " CMD ": %ld of %ld points failed (the first: point %ld, "
                        "%s = %.10g: %s); gearpi sweep --table %s shows each point's status\n",
                        n_failed, r.total, first, d.spec.param[0], v[0],
                        d.message[first] ? d.message[first] : "", out);
                rc = 1;
            }
        }
    } else if (st == GP_ERR_INTERRUPTED && sig) {
        rc = 128 + sig;
    }
    gp_sweep_mpi_end();
    free(todo);
    gp_sweep_data_free(&d);
    free(rest);
    gp_sweep_spec_free(&spec);
    return rc;
}
