/* gearpi det: the deterministic (noise-free) response of a case (MODELS.md §4): a time
 * history and the stroboscopic Poincaré section written as CSV, and the state at chosen
 * instants printed on stdout. A client of det.h. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli/cli.h"
#include "cli/commands.h"
#include "gearpi/case.h"
#include "gearpi/det.h"
#include "gearpi/det_nd.h"

#define CMD "det"
#define DEFAULT_SAMPLES 100
#define MAX_TIMES 4096

static void usage(FILE *out) {
    fprintf(out,
            "usage: gearpi det CASE -o OUTDIR [--from X,V|Y1,..,Yd] [--end TIME] [--samples N]\n"
            "                  [--times LIST] [--set SECTION.KEY=VALUE]...\n"
            "\n"
            "Integrates the noise-free equation of the case's model (adaptive RK 4(5) with\n"
            "located contacts, stiffness switches and impacts) from the [initial] mean, or\n"
            "from --from, at time [time] start until [time] end, or --end.\n"
            "\n"
            "options:\n"
            "  -o, --out DIR      write DIR/history.csv and DIR/poincare.csv (DIR is created;\n"
            "                     nothing else is written there)\n"
            "      --from X,V     start state (displacement, velocity) instead of the mean\n"
            "      --end TIME     end time instead of [time] end\n"
            "      --samples N    samples per period T in history.csv (default %d)\n"
            "      --times LIST   print the state at these instants (comma-separated, each\n"
            "                     >= the start time) on stdout; -o is then optional\n"
            "      --set S.K=V    override a case key (repeatable), e.g. --set model.omega=0.8\n"
            "  -h, --help         this text\n"
            "\n"
            "Times are numbers or multiples of the period T = 2 pi / omega: 40T, 25.25T, T/4.\n"
            "\n"
            "d-dimensional cases (d > 2: type = linear, type = two-stage, [noise] type = ou):\n"
            "the noise-free flow of the d coordinates (guards at the kinks |x_i| = 1 of each\n"
            "mesh, pieces between each mesh's stiffness switches; docs/CHAOS.md). --from\n"
            "takes d numbers in the coordinates' order; the columns are named by coordinate:\n"
            "history.csv t,x1,x2,v1,v2 (C5; t,x,v,eta for an OU load), poincare.csv\n"
            "k,t,x1,x2,v1,v2, and --times t,x1,x2,v1,v2. Also periodic.csv: the periodic\n"
            "solution through the last stroboscopic state, by Newton on the p-period map\n"
            "(the least p <= 8 with a fixed point within 0.05 of it), header\n"
            "period,x1,..,v2,mult1_re,mult1_im,..,max_modulus,stable: its stroboscopic state\n"
            "and its Floquet multipliers, larger modulus first (header only if none).\n"
            "gearpi plot DIR draws each mesh's (x_i, v_i) overlaid.\n"
            "\n"
            "history.csv   header t,x,v: time, displacement, velocity at uniform times from\n"
            "              start to end, N per period (exactly N when end - start is a whole\n"
            "              number of periods; both ends included)\n"
            "poincare.csv  header k,t,x,v: the stroboscopic (Poincare) section, the states at\n"
            "              t = kT for every whole k with start <= kT <= end\n"
            "--times       stdout: header t,x,v, then one line per instant in the order given\n"
            "\n"
            "All quantities are dimensionless (docs/MODELS.md §5: displacement in units of the\n"
            "half backlash, time in units of the inverse natural frequency). Numbers are\n"
            "written with 17 significant digits.\n",
            DEFAULT_SAMPLES);
}

typedef struct instant {
    double t;
    long index;
} instant;

static int by_time(const void *a, const void *b) {
    double ta = ((const instant *)a)->t, tb = ((const instant *)b)->t;
    return (ta > tb) - (ta < tb);
}

/* Parse the comma-separated --times list into instants; returns the count or -1. */
static long parse_times(const char *list, double period, instant *out, long max) {
    char buf[65536];
    if (strlen(list) >= sizeof buf) {
        fprintf(stderr, "gearpi " CMD ": --times list too long\n");
        return -1;
    }
    strcpy(buf, list);
    long n = 0;
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        while (*tok == ' ')
            tok++;
        if (n >= max) {
            fprintf(stderr, "gearpi " CMD ": at most %ld --times\n", max);
            return -1;
        }
        gp_error err;
        gp_error_clear(&err);
        if (gp_parse_time(tok, period, &out[n].t, &err) != GP_OK) {
            fprintf(stderr, "gearpi " CMD ": --times: %s\n", err.message);
            return -1;
        }
        out[n].index = n;
        n++;
    }
    if (n == 0)
        fprintf(stderr, "gearpi " CMD ": --times needs at least one time\n");
    return n > 0 ? n : -1;
}

/* Print the states at the instants, in the order given. */
static int print_times(const gp_model *m, const gp_flow_opts *fo, double t0, gp_state s0,
                       instant *inst, long n) {
    double *times = malloc((size_t)n * sizeof *times);
    gp_state *sorted = malloc((size_t)n * sizeof *sorted);
    gp_state *given = malloc((size_t)n * sizeof *given);
    int rc = 1;
    if (!times || !sorted || !given) {
        fprintf(stderr, "gearpi " CMD ": out of memory\n");
        goto done;
    }
    qsort(inst, (size_t)n, sizeof *inst, by_time);
    for (long i = 0; i < n; i++)
        times[i] = inst[i].t;
    gp_error err;
    gp_error_clear(&err);
    if (gp_det_states_at(m, fo, t0, s0, n, times, sorted, &err) != GP_OK) {
        rc = gp_cli_fail(CMD, &err);
        goto done;
    }
    for (long i = 0; i < n; i++)
        given[inst[i].index] = sorted[i];
    double *t_given = times; /* reuse: times in the order given */
    for (long i = 0; i < n; i++)
        t_given[inst[i].index] = inst[i].t;
    printf("t,x,v\n");
    for (long i = 0; i < n; i++)
        printf("%.17g,%.17g,%.17g\n", t_given[i], given[i].x, given[i].v);
    rc = fflush(stdout) != 0;
done:
    free(times);
    free(sorted);
    free(given);
    return rc;
}

/* The trajectory from s0 at t0 as n states into dir/history.csv (section 0: samples over
 * [t0, t1], columns t,x,v) or dir/poincare.csv (section 1: the section points k0 .. k0 + n - 1,
 * columns k,t,x,v). Returns the exit status. */
static int write_states(const gp_model *m, const gp_flow_opts *fo, double t0, double t1,
                        gp_state s0, long n, long k0, int section, const char *dir) {
    double *t = malloc((size_t)(n > 0 ? n : 1) * sizeof *t);
    gp_state *s = malloc((size_t)(n > 0 ? n : 1) * sizeof *s);
    int rc = 1;
    gp_cli_out_file of = {0};
    if (!t || !s) {
        fprintf(stderr, "gearpi " CMD ": out of memory for %ld %s\n", n,
                section ? "section points" : "samples");
        goto done;
    }
    gp_error err;
    gp_error_clear(&err);
    gp_status st = section ? gp_det_poincare(m, fo, t0, s0, k0, n, t, s, &err)
                           : gp_det_trajectory(m, fo, t0, t1, s0, n, t, s, &err);
    if (st != GP_OK) {
        rc = gp_cli_fail(CMD, &err);
        goto done;
    }
    if (gp_cli_out_open("gearpi " CMD, &of, dir, section ? "poincare.csv" : "history.csv"))
        goto done;
    fprintf(of.f, section ? "k,t,x,v\n" : "t,x,v\n");
    for (long i = 0; i < n; i++) {
        if (section)
            fprintf(of.f, "%ld,", k0 + i);
        fprintf(of.f, "%.17g,%.17g,%.17g\n", t[i], s[i].x, s[i].v);
    }
    rc = gp_cli_out_commit("gearpi " CMD, &of) != 0;
done:
    gp_cli_out_abandon(&of);
    free(t);
    free(s);
    return rc;
}

static int write_history(const gp_model *m, const gp_flow_opts *fo, double t0, double t1,
                         gp_state s0, long samples, const char *dir) {
    double T = gp_model_period(m);
    double per = (t1 - t0) / T * (double)samples;
    if (!(per < 1e8)) {
        fprintf(stderr, "gearpi " CMD ": %.3g samples are too many\n", per);
        return 1;
    }
    long n = (long)llround(per) + 1;
    return write_states(m, fo, t0, t1, s0, n < 2 ? 2 : n, 0, 0, dir);
}

static int write_poincare(const gp_model *m, const gp_flow_opts *fo, double t0, double t1,
                          gp_state s0, const char *dir) {
    long k0;
    long n = gp_det_poincare_range(gp_model_period(m), t0, t1, &k0);
    return write_states(m, fo, t0, t1, s0, n, k0, 1, dir);
}

/* ---- d-dimensional cases (det_nd.h) ---------------------------------------------------- */

static void nd_header(FILE *f, const gp_det_nd *m, const char *first) {
    fprintf(f, "%s", first);
    for (int a = 0; a < m->d; a++)
        fprintf(f, ",%s", m->coord[a]);
}

static void nd_row(FILE *f, const double *y, int d) {
    for (int a = 0; a < d; a++)
        fprintf(f, ",%.17g", y[a]);
    fprintf(f, "\n");
}

/* The states at n instants t[] into dir/name (header first,coords; k0 >= 0: a k column). */
static int nd_write(const gp_det_nd *m, const gp_flow_opts *fo, double t0, const double *y0,
                    long n, const double *t, long k0, const char *dir, const char *name,
                    double *last) {
    const int d = m->d;
    double *out = malloc((size_t)(n > 0 ? n : 1) * d * sizeof *out);
    int rc = 1;
    gp_cli_out_file of = {0};
    gp_error err;
    gp_error_clear(&err);
    if (!out) {
        fprintf(stderr, "gearpi " CMD ": out of memory for %ld states\n", n);
        goto done;
    }
    if (gp_det_nd_states_at(m, fo, t0, y0, n, t, out, &err) != GP_OK) {
        rc = gp_cli_fail(CMD, &err);
        goto done;
    }
    if (gp_cli_out_open("gearpi " CMD, &of, dir, name))
        goto done;
    nd_header(of.f, m, k0 >= 0 ? "k,t" : "t");
    fprintf(of.f, "\n");
    for (long i = 0; i < n; i++) {
        if (k0 >= 0)
            fprintf(of.f, "%ld,", k0 + i);
        fprintf(of.f, "%.17g", t[i]);
        nd_row(of.f, out + i * d, d);
    }
    if (last && n > 0)
        memcpy(last, out + (n - 1) * d, sizeof(double) * (size_t)d);
    rc = gp_cli_out_commit("gearpi " CMD, &of) != 0;
done:
    gp_cli_out_abandon(&of);
    free(out);
    return rc;
}

/* The periodic solution through the last stroboscopic state: the least p <= 8 whose
 * p-period map has a fixed point (Newton) within 0.05 of it, with its Floquet multipliers,
 * into dir/periodic.csv (header only if there is none). */
static int nd_periodic(const gp_det_nd *m, double tk, const double *guess, const char *dir) {
    const int d = m->d;
    gp_cli_out_file of = {0};
    if (gp_cli_out_open("gearpi " CMD, &of, dir, "periodic.csv"))
        return 1;
    fprintf(of.f, "period");
    for (int a = 0; a < d; a++)
        fprintf(of.f, ",%s", m->coord[a]);
    for (int a = 0; a < d; a++)
        fprintf(of.f, ",mult%d_re,mult%d_im", a + 1, a + 1);
    fprintf(of.f, ",max_modulus,stable\n");
    int found = 0;
    for (int p = 1; p <= GP_DET_MAX_ORDER && !found; p++) {
        double orbit[GP_LYAP_MAX_DIM], re[GP_LYAP_MAX_DIM], im[GP_LYAP_MAX_DIM];
        gp_error err;
        gp_error_clear(&err);
        if (gp_det_nd_periodic_orbit(m, NULL, tk, p, guess, 0, orbit, re, im, &err) != GP_OK)
            continue;
        double dist = 0.0;
        for (int a = 0; a < d; a++)
            dist += (orbit[a] - guess[a]) * (orbit[a] - guess[a]);
        if (!(sqrt(dist) < 0.05))
            continue;
        const double big = hypot(re[0], im[0]);
        fprintf(of.f, "%d", p);
        for (int a = 0; a < d; a++)
            fprintf(of.f, ",%.17g", orbit[a]);
        for (int a = 0; a < d; a++)
            fprintf(of.f, ",%.17g,%.17g", re[a], im[a]);
        fprintf(of.f, ",%.17g,%d\n", big, big < 1.0);
        fprintf(stderr, "periodic solution: period %dT at t = %.17g, (", p, tk);
        for (int a = 0; a < d; a++)
            fprintf(stderr, "%s%s = %.10g", a ? ", " : "", m->coord[a], orbit[a]);
        fprintf(stderr, "), largest |multiplier| %.10g (%s)\n", big, big < 1 ? "stable" : "unstable");
        found = 1;
    }
    if (!found)
        fprintf(stderr, "periodic solution: none of period <= %dT within 0.05 of the last "
                        "stroboscopic state (not settled, or not periodic)\n", GP_DET_MAX_ORDER);
    return gp_cli_out_commit("gearpi " CMD, &of) != 0;
}

static int run_nd(gp_case *cs, const char *from, const char *end_text, long samples,
                  const char *outdir, const char *times_text) {
    static gp_det_nd m;
    gp_error err;
    gp_error_clear(&err);
    if (gp_case_det_nd(cs, &m, &err) != GP_OK)
        return gp_cli_fail(CMD, &err);
    const int d = m.d;
    double y0[GP_LYAP_MAX_DIM];
    if (from) {
        if (gp_cli_parse_numbers(from, d, y0)) {
            fprintf(stderr, "gearpi " CMD ": --from needs %d numbers (", d);
            for (int a = 0; a < d; a++)
                fprintf(stderr, "%s%s", a ? "," : "", m.coord[a]);
            fprintf(stderr, "), got '%s'\n", from);
            return 2;
        }
    } else {
        memcpy(y0, cs->nd.mean, sizeof(double) * (size_t)d);
    }
    const double T = m.period, t0 = cs->time.start;
    double t1 = cs->time.end;
    if (end_text && gp_parse_time(end_text, T, &t1, &err) != GP_OK) {
        gp_error_prefix(&err, "--end");
        return gp_cli_fail(CMD, &err);
    }
    gp_flow_opts fo;
    gp_flow_opts_default(&fo);
    if (times_text) {
        instant *inst = malloc(MAX_TIMES * sizeof *inst);
        double *times = malloc(MAX_TIMES * sizeof *times);
        double *out = malloc((size_t)MAX_TIMES * d * sizeof *out);
        int rc = 1;
        long n = inst && times && out ? parse_times(times_text, T, inst, MAX_TIMES) : -2;
        if (n == -2)
            fprintf(stderr, "gearpi " CMD ": out of memory\n");
        if (n > 0) {
            qsort(inst, (size_t)n, sizeof *inst, by_time);
            for (long i = 0; i < n; i++)
                times[i] = inst[i].t;
            if (gp_det_nd_states_at(&m, &fo, t0, y0, n, times, out, &err) != GP_OK) {
                gp_cli_fail(CMD, &err);
            } else {
                nd_header(stdout, &m, "t");
                printf("\n");
                for (long g = 0; g < n; g++) /* in the order given */
                    for (long i = 0; i < n; i++)
                        if (inst[i].index == g) {
                            printf("%.17g", inst[i].t);
                            nd_row(stdout, out + i * d, d);
                        }
                rc = fflush(stdout) != 0;
            }
        } else if (n == -1) {
            rc = 2;
        }
        free(inst);
        free(times);
        free(out);
        if (rc)
            return rc;
    }
    if (!outdir)
        return 0;
    if (!(t1 > t0)) {
        fprintf(stderr, "gearpi " CMD ": the end time %.17g must lie after the start %.17g\n", t1,
                t0);
        return 1;
    }
    if (gp_cli_make_dirs(outdir)) {
        fprintf(stderr, "gearpi " CMD ": cannot create %s: %s\n", outdir, strerror(errno));
        return 1;
    }
    const double per = (t1 - t0) / T * (double)samples;
    if (!(per < 1e8)) {
        fprintf(stderr, "gearpi " CMD ": %.3g samples are too many\n", per);
        return 1;
    }
    long n = (long)llround(per) + 1, k0;
    if (n < 2)
        n = 2;
    const long ns = gp_det_poincare_range(T, t0, t1, &k0);
    double *t = malloc((size_t)(n > ns ? n : ns + 1) * sizeof *t);
    if (!t) {
        fprintf(stderr, "gearpi " CMD ": out of memory\n");
        return 1;
    }
    for (long i = 0; i < n; i++)
        t[i] = (i == n - 1) ? t1 : t0 + (double)i * (t1 - t0) / (double)(n - 1);
    double last[GP_LYAP_MAX_DIM];
    int rc = nd_write(&m, &fo, t0, y0, n, t, -1, outdir, "history.csv", NULL);
    for (long i = 0; i < ns; i++)
        t[i] = (double)(k0 + i) * T;
    if (!rc)
        rc = nd_write(&m, &fo, t0, y0, ns, t, k0, outdir, "poincare.csv", last);
    if (!rc && ns > 0)
        rc = nd_periodic(&m, (double)(k0 + ns - 1) * T, last, outdir);
    free(t);
    return rc;
}

int gp_cmd_det(int argc, char **argv) {
    enum { OPT_FROM = 256, OPT_END, OPT_SAMPLES, OPT_TIMES, OPT_SET };
    static const struct option longopts[] = {{"out", required_argument, NULL, 'o'},
                                             {"from", required_argument, NULL, OPT_FROM},
                                             {"end", required_argument, NULL, OPT_END},
                                             {"samples", required_argument, NULL, OPT_SAMPLES},
                                             {"times", required_argument, NULL, OPT_TIMES},
                                             {"set", required_argument, NULL, OPT_SET},
                                             {"help", no_argument, NULL, 'h'},
                                             {NULL, 0, NULL, 0}};
    const char *outdir = NULL, *from = NULL, *end_text = NULL, *times_text = NULL;
    long samples = DEFAULT_SAMPLES;
    gp_cli_sets sets = {0};
    int c, status;
    optind = 1;
    while ((c = getopt_long(argc, argv, "o:h", longopts, NULL)) != -1) {
        switch (c) {
        case 'o':
            outdir = optarg;
            break;
        case OPT_FROM:
            from = optarg;
            break;
        case OPT_END:
            end_text = optarg;
            break;
        case OPT_TIMES:
            times_text = optarg;
            break;
        case OPT_SAMPLES: {
            char *e;
            errno = 0;
            samples = strtol(optarg, &e, 10);
            if (e == optarg || *e || errno || samples < 1 || samples > 1000000) {
                fprintf(stderr, "gearpi " CMD ": --samples must be an integer in 1..1000000\n");
                return 2;
            }
            break;
        }
        default:
            if (gp_cli_set_or_exit(c, OPT_SET, optarg, &sets, usage, &status))
                return status;
        }
    }
    if (optind != argc - 1) {
        fprintf(stderr, "gearpi " CMD ": expected one case file\n\n");
        usage(stderr);
        return 2;
    }
    if (!outdir && !times_text) {
        fprintf(stderr, "gearpi " CMD ": give -o OUTDIR (or --times)\n\n");
        usage(stderr);
        return 2;
    }
    gp_case cs;
    if (gp_cli_load_case(CMD, argv[optind], &sets, &cs))
        return 1;
    if (gp_case_is_nd(&cs)) { /* d > 2: the coordinates by name (det_nd.h) */
        int nrc = run_nd(&cs, from, end_text, samples, outdir, times_text);
        gp_case_free(&cs);
        return nrc;
    }
    gp_state s0 = {0, 0, GP_FREE};
    if (from && gp_cli_parse_state(from, &s0.x, &s0.v)) {
        fprintf(stderr, "gearpi " CMD ": --from needs X,V (two numbers), got '%s'\n", from);
        gp_case_free(&cs);
        return 2;
    }
    int rc = 1;
    instant *inst = NULL;
    const gp_model *m = &cs.model;
    const double T = gp_model_period(m);
    const double t0 = cs.time.start;
    double t1 = cs.time.end;
    gp_error err;
    gp_error_clear(&err);
    if (!from) {
        s0.x = cs.initial.mean_x;
        s0.v = cs.initial.mean_v;
    }
    if (end_text && gp_parse_time(end_text, T, &t1, &err) != GP_OK) {
        gp_error_prefix(&err, "--end");
        rc = gp_cli_fail(CMD, &err);
        goto done;
    }
    gp_flow_opts fo;
    gp_flow_opts_default(&fo);

    if (times_text) {
        inst = malloc(MAX_TIMES * sizeof *inst);
        if (!inst) {
            fprintf(stderr, "gearpi " CMD ": out of memory\n");
            goto done;
        }
        long n = parse_times(times_text, T, inst, MAX_TIMES);
        if (n < 0) {
            rc = 2;
            goto done;
        }
        if (print_times(m, &fo, t0, s0, inst, n))
            goto done;
    }
    if (outdir) {
        if (!(t1 > t0)) {
            fprintf(stderr, "gearpi " CMD ": the end time %.17g must lie after the start %.17g\n",
                    t1, t0);
            goto done;
        }
        if (gp_cli_make_dirs(outdir)) {
            fprintf(stderr, "gearpi " CMD ": cannot create %s: %s\n", outdir, strerror(errno));
            goto done;
        }
        if (write_history(m, &fo, t0, t1, s0, samples, outdir) ||
            write_poincare(m, &fo, t0, t1, s0, outdir))
            goto done;
    }
    rc = 0;
done:
    free(inst);
    gp_case_free(&cs);
    return rc;
}
