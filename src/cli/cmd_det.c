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

#define CMD "det"
#define DEFAULT_SAMPLES 100
#define MAX_TIMES 4096

static void usage(FILE *out) {
    fprintf(out,
            "usage: gearpi det CASE -o OUTDIR [--from X,V] [--end TIME] [--samples N]\n"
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
    gp_state s0 = {0, 0, GP_FREE};
    if (from && gp_cli_parse_state(from, &s0.x, &s0.v)) {
        fprintf(stderr, "gearpi " CMD ": --from needs X,V (two numbers), got '%s'\n", from);
        return 2;
    }

    gp_case cs;
    if (gp_cli_load_case(CMD, argv[optind], &sets, &cs))
        return 1;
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
