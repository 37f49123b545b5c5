/* gearpi lyapunov: the Lyapunov spectrum of a case's deterministic response, by the
 * variational equations through every event with their saltation matrices and QR
 * re-orthonormalisation (Benettin), and the 0-1 test for chaos on the stroboscopic series
 * (docs/CHAOS.md). A client of lyapunov.h. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "cli/commands.h"
#include "cli/figure_out.h"
#include "gearpi/plot.h"
#include "gearpi/case.h"
#include "gearpi/bifurcation.h"
#include "gearpi/det_nd.h"
#include "gearpi/lyapunov.h"

#define CMD "lyapunov"

static void usage(FILE *out) {
    gp_lyap_opts d;
    gp_lyap_opts_default(&d);
    gp_noisy_lyap_opts nd;
    gp_noisy_lyap_opts_default(&nd);
    fprintf(out,
            "usage: gearpi lyapunov CASE [--transient N] [--periods N] [--start X,V]\n"
            "                       [--qr N] [--blocks N] [--running FILE] [--figure FILE]\n"
            "                       [--no-01]\n"
            "                       [--set SECTION.KEY=VALUE]...\n"
            "       gearpi lyapunov CASE --noise [--samples N] [--seed S] [--steps N]\n"
            "                       [--threads N] [--transient N] [--periods N] [--start X,V]\n"
            "\n"
            "The Lyapunov exponents of the noise-free response of the case's model from the\n"
            "[initial] mean (or --start) at [time] start: the average exponential rates at\n"
            "which nearby trajectories separate (> 0) or close in (< 0), one per direction of\n"
            "the state space. A largest exponent above 0 means chaos; a periodic response has\n"
            "all exponents below 0; their sum is the average rate of change of phase-space\n"
            "volume (-alpha for the smooth and piecewise models, -alpha + ln(s^2) times the\n"
            "impact rate for the rattle model).\n"
            "\n"
            "Method: the variational equation dY/dt = J(t, y) Y is integrated with the state\n"
            "(RK 4(5), located events); at each event the tangent vectors are multiplied by\n"
            "the saltation matrix (identity at stiffness switches and at the kinks |u| = 1;\n"
            "[[-s, 0], [(1 + s) F / v-, -s]] at an impact; zero at sticking, which makes every\n"
            "exponent -inf); QR re-orthonormalisation (Benettin) --qr times a period. Then the\n"
            "0-1 test for chaos (Gottwald-Melbourne, correlation method, median over 100\n"
            "random c) on the displacement sampled once a period. docs/CHAOS.md explains it.\n"
            "\n"
            "d-dimensional cases (d > 2: type = linear, type = two-stage, [noise] type = ou):\n"
            "the same method on the noise-free flow of the d coordinates, with d exponents\n"
            "(C5 has 4). The guards are the kinks |x_i| = 1 of each mesh, the pieces lie\n"
            "between each mesh's stiffness switches; every event has the saltation matrix I,\n"
            "so the sum of the exponents is the trace of the constant damping: -trace C\n"
            "(linear), -(2 zeta1 + 2 zeta2 nu) (two-stage), -c - lambda (OU load, whose\n"
            "eta gives the exponent -lambda); stderr prints it as the predicted sum. The\n"
            "start is the [initial] mean of the d coordinates or --start; the 0-1 test runs\n"
            "on the first coordinate (x1, or x). --noise takes the plane models only.\n"
            "\n"
            "options:\n"
            "      --transient N  periods integrated and discarded first (default %ld)\n"
            "      --periods N    periods averaged over (default %ld; the 0-1 test needs 100)\n"
            "      --start X,V    start state (displacement, velocity) instead of the mean;\n"
            "                     a d-dimensional case takes d numbers in its coordinates'\n"
            "                     order (C5: x1,x2,v1,v2; [noise] type = ou: x,v,eta)\n"
            "      --qr N         re-orthonormalisations per period (default %d)\n"
            "      --blocks N     blocks of the averaging periods for the spread (default %d)\n"
            "      --running FILE write the running estimate: header period,lambda1,lambda2\n"
            "                     (per unit time, after each averaging period)\n"
            "      --figure FILE  draw the running estimates against the periods (FILE.png, .svg\n"
            "                     or .pdf; .dat and .gp beside it): the convergence plot\n"
            "      --no-01        skip the 0-1 test (it costs about periods^2 / 10 per c)\n"
            "      --set S.K=V    override a case key (repeatable), e.g. --set model.omega=0.8\n"
            "      --noise        the noisy system (below)\n"
            "      --samples N    --noise: sample paths (>= 2)\n"
            "      --seed S       --noise: the seed of the normals\n"
            "      --steps N      --noise: noise steps a period\n"
            "      --threads N    --noise: OpenMP threads over the paths\n"
            "  -h, --help         this text\n"
            "\n"
            "With --noise: the exponents of the noisy system, with the case's [noise] D (the\n"
            "delta intensity), over --samples sample paths (default %ld) that all start at the\n"
            "start state: each path with its own variational equation, which for additive\n"
            "noise is the deterministic one along the noisy path (the same saltation\n"
            "matrices at its events). A path takes --steps steps a period (default %d): the\n"
            "noise-free flow with its tangents, then the kick v += sqrt(D h) z from the Monte\n"
            "Carlo engine's Philox streams (--seed, default %llu; path k uses the normals of\n"
            "Monte Carlo sample k), then QR. Defaults there: --transient %ld, --periods %ld.\n"
            "A largest exponent that changes sign as D or a parameter moves is a dynamical\n"
            "(D-) bifurcation of the random system (docs/CHAOS.md §6). The bits do not depend\n"
            "on --threads.\n"
            "stdout  CSV, header i,per_time,per_period,se_per_time,se_per_period: the mean of\n"
            "        each exponent over the paths and its standard error (sd / sqrt(N));\n"
            "stderr  D, paths, their sum of exponents, paths that stuck to a wall (their\n"
            "        exponents -inf), impacts per period, for the rattle model the predicted\n"
            "        sum -alpha + ln(s^2) x impact rate.\n"
            "\n"
            "stdout  CSV, header i,per_time,per_period,spread_per_time,spread_per_period:\n"
            "        one row per exponent in the order of the QR columns (largest first\n"
            "        once converged; the two exponents of a complex pair of Floquet\n"
            "        multipliers, as in a period-1 focus, are equal up to the spread): the\n"
            "        exponent per unit (dimensionless) time and per period T, and its\n"
            "        spread: half the range of the running estimate at the ends of the last\n"
            "        half of the blocks (the estimate has converged when the spread is small\n"
            "        against the exponent; for a chaotic response it understates the error,\n"
            "        so compare runs of different length).\n"
            "        -inf when the response sticks to a wall while averaging.\n"
            "stderr  a summary, one 'key: value' per line: period, averaging time, the sum of\n"
            "        the exponents, the standard error of the block means of each exponent,\n"
            "        the events per period (switches, kink crossings, impacts, sticking), for\n"
            "        the rattle model the predicted sum -alpha + ln(s^2) x impact rate, and\n"
            "        the 0-1 test's K (near 0: regular, near 1: chaotic).\n"
            "\n"
            "All quantities are dimensionless (docs/MODELS.md §5). Numbers are written with\n"
            "17 significant digits.\n",
            d.transient, d.periods, d.qr_per_period, d.blocks, nd.samples,
            nd.steps_per_period, nd.seed, nd.transient, nd.periods);
}

static int write_running(const char *path, const gp_lyap_result *r, long first_period) {
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "gearpi " CMD ": cannot write %s: %s\n", path, strerror(errno));
        return -1;
    }
    fprintf(f, "period");
    for (int e = 0; e < r->dim; e++)
        fprintf(f, ",lambda%d", e + 1);
    fprintf(f, "\n");
    for (long i = 0; i < r->periods; i++) {
        fprintf(f, "%ld", first_period + i + 1);
        for (int e = 0; e < r->dim; e++)
            fprintf(f, ",%.17g", r->running[i * r->dim + e]);
        fprintf(f, "\n");
    }
    if (fclose(f) != 0) {
        fprintf(stderr, "gearpi " CMD ": cannot write %s\n", path);
        return -1;
    }
    return 0;
}

/* --noise: the exponents of the noisy system (gp_lyapunov_noisy). */
static int run_noisy(const gp_model *m, double D, const gp_noisy_lyap_opts *o, double t0,
                     const double *x0, gp_error *err) {
    gp_noisy_lyap_result r;
    if (gp_lyapunov_noisy(m, D, o, t0, x0, &r, err) != GP_OK)
        return gp_cli_fail(CMD, err);
    const double T = gp_model_period(m);
    printf("i,per_time,per_period,se_per_time,se_per_period\n");
    double sum = 0.0;
    for (int e = 0; e < r.dim; e++) {
        printf("%d,%.17g,%.17g,%.17g,%.17g\n", e + 1, r.mean[e], r.mean[e] * T, r.se[e],
               r.se[e] * T);
        sum += r.mean[e];
    }
    fflush(stdout);
    fprintf(stderr, "noise intensity D: %.17g\n", D);
    fprintf(stderr, "paths: %ld, %ld periods each after %ld, %d steps a period, seed %llu\n",
            r.samples, o->periods, o->transient, o->steps_per_period, o->seed);
    fprintf(stderr, "period: %.17g\n", T);
    fprintf(stderr, "sum of exponents per unit time: %.17g\n", sum);
    const double rate = (double)r.impacts / ((double)r.samples * r.time);
    if (m->type == GP_MODEL_RATTLE) {
        const double s = m->restitution;
        fprintf(stderr, "impacts per period: %.6g\n", rate * T);
        fprintf(stderr, "predicted sum (-alpha + ln(s^2) x impact rate): %.17g\n",
                -m->alpha + log(s * s) * rate);
    }
    fprintf(stderr, "paths that stuck to a wall: %ld%s\n", r.stuck_paths,
            r.stuck_paths ? " (their exponents are -inf, and so are the means)" : "");
    gp_noisy_lyap_result_free(&r);
    return fflush(stdout) ? 1 : 0;
}

int gp_cmd_lyapunov(int argc, char **argv) {
    enum { OPT_TRANSIENT = 256, OPT_PERIODS, OPT_START, OPT_QR, OPT_BLOCKS, OPT_RUNNING,
           OPT_NO01, OPT_SET, OPT_NOISE, OPT_SAMPLES, OPT_SEED, OPT_STEPS, OPT_THREADS,
           OPT_FIGURE };
    static const struct option longopts[] = {{"transient", required_argument, NULL, OPT_TRANSIENT},
                                             {"periods", required_argument, NULL, OPT_PERIODS},
                                             {"start", required_argument, NULL, OPT_START},
                                             {"qr", required_argument, NULL, OPT_QR},
                                             {"blocks", required_argument, NULL, OPT_BLOCKS},
                                             {"running", required_argument, NULL, OPT_RUNNING},
                                             {"no-01", no_argument, NULL, OPT_NO01},
                                             {"set", required_argument, NULL, OPT_SET},
                                             {"noise", no_argument, NULL, OPT_NOISE},
                                             {"figure", required_argument, NULL, OPT_FIGURE},
                                             {"samples", required_argument, NULL, OPT_SAMPLES},
                                             {"seed", required_argument, NULL, OPT_SEED},
                                             {"steps", required_argument, NULL, OPT_STEPS},
                                             {"threads", required_argument, NULL, OPT_THREADS},
                                             {"help", no_argument, NULL, 'h'},
                                             {NULL, 0, NULL, 0}};
    gp_lyap_opts lo;
    gp_lyap_opts_default(&lo);
    const char *start = NULL, *running = NULL, *figure = NULL;
    int zero_one = 1, noise = 0, transient_given = 0, periods_given = 0;
    gp_noisy_lyap_opts no;
    gp_noisy_lyap_opts_default(&no);
    gp_cli_sets sets = {0};
    int c, status;
    long val;
    optind = 1;
    while ((c = getopt_long(argc, argv, "h", longopts, NULL)) != -1) {
        switch (c) {
        case OPT_TRANSIENT:
            if (gp_cli_parse_whole(CMD, "transient", optarg, 0, 100000000, &val))
                return 2;
            lo.transient = val;
            transient_given = 1;
            break;
        case OPT_PERIODS:
            if (gp_cli_parse_whole(CMD, "periods", optarg, 2, 100000000, &val))
                return 2;
            lo.periods = val;
            periods_given = 1;
            break;
        case OPT_NOISE:
            noise = 1;
            break;
        case OPT_FIGURE:
            figure = optarg;
            break;
        case OPT_SAMPLES:
            if (gp_cli_parse_whole(CMD, "samples", optarg, 2, 100000000, &val))
                return 2;
            no.samples = val;
            break;
        case OPT_SEED:
            if (gp_cli_parse_whole(CMD, "seed", optarg, 0, 0x7fffffffffffffffL, &val))
                return 2;
            no.seed = (unsigned long long)val;
            break;
        case OPT_STEPS:
            if (gp_cli_parse_whole(CMD, "steps", optarg, 1, 1000000, &val))
                return 2;
            no.steps_per_period = (int)val;
            break;
        case OPT_THREADS:
            if (gp_cli_parse_whole(CMD, "threads", optarg, 1, 1024, &val))
                return 2;
            no.threads = (int)val;
            break;
        case OPT_QR:
            if (gp_cli_parse_whole(CMD, "qr", optarg, 1, 10000, &val))
                return 2;
            lo.qr_per_period = (int)val;
            break;
        case OPT_BLOCKS:
            if (gp_cli_parse_whole(CMD, "blocks", optarg, 2, 10000, &val))
                return 2;
            lo.blocks = (int)val;
            break;
        case OPT_START:
            start = optarg;
            break;
        case OPT_RUNNING:
            running = optarg;
            break;
        case OPT_NO01:
            zero_one = 0;
            break;
        default:
            if (gp_cli_set_or_exit(c, OPT_SET, optarg, &sets, usage, &status))
                return status;
        }
    }
    const int bad = gp_cli_operands(CMD, argc - optind, 1, "one case file", usage);
    if (bad)
        return bad;
    if (lo.blocks > lo.periods && !noise) {
        fprintf(stderr, "gearpi " CMD ": --blocks %d exceeds --periods %ld\n", lo.blocks,
                lo.periods);
        return 2;
    }
    gp_case cs;
    if (gp_cli_load_case(CMD, argv[optind], &sets, &cs))
        return 1;
    /* a d-dimensional case (docs/CHAOS.md, "d-dimensional models"): its noise-free flow */
    const int nd = gp_case_is_nd(&cs);
    static gp_det_nd dm;
    gp_error err;
    gp_error_clear(&err);
    if (nd && gp_case_det_nd(&cs, &dm, &err) != GP_OK) {
        gp_case_free(&cs);
        return gp_cli_fail(CMD, &err);
    }
    const int dim = nd ? dm.d : 2;
    if (nd && noise) {
        fprintf(stderr, "gearpi " CMD ": --noise takes the plane models only (this case has "
                        "d = %d)\n", dim);
        gp_case_free(&cs);
        return 2;
    }
    double x0[GP_LYAP_MAX_DIM];
    if (start && (nd ? gp_cli_parse_numbers(start, dim, x0)
                     : gp_cli_parse_state(start, &x0[0], &x0[1]))) {
        if (nd)
            fprintf(stderr, "gearpi " CMD ": --start needs %d numbers (", dim);
        else
            fprintf(stderr, "gearpi " CMD ": --start needs X,V (two numbers), got '%s'\n", start);
        if (nd) {
            for (int a = 0; a < dim; a++)
                fprintf(stderr, "%s%s", a ? "," : "", dm.coord[a]);
            fprintf(stderr, "), got '%s'\n", start);
        }
        gp_case_free(&cs);
        return 2;
    }
    if (!start) {
        if (nd) {
            memcpy(x0, cs.nd.mean, sizeof(double) * (size_t)dim);
        } else {
            x0[0] = cs.initial.mean_x;
            x0[1] = cs.initial.mean_v;
        }
    }
    const gp_model *m = &cs.model;
    const double T = nd ? dm.period : gp_model_period(m);
    if (noise) {
        if (transient_given)
            no.transient = lo.transient;
        if (periods_given)
            no.periods = lo.periods;
        int nrc = run_noisy(m, cs.noise.D, &no, cs.time.start, x0, &err);
        gp_case_free(&cs);
        return nrc;
    }
    gp_lyap_result r;
    int rc = 1;
    if ((nd ? gp_det_nd_lyapunov(&dm, &lo, cs.time.start, x0, &r, &err)
            : gp_lyapunov_spectrum(m, &lo, cs.time.start, x0, &r, &err)) != GP_OK) {
        rc = gp_cli_fail(CMD, &err);
        gp_case_free(&cs);
        return rc;
    }
    printf("i,per_time,per_period,spread_per_time,spread_per_period\n");
    double sum = 0.0;
    for (int e = 0; e < r.dim; e++) {
        printf("%d,%.17g,%.17g,%.17g,%.17g\n", e + 1, r.per_time[e], r.per_period[e],
               r.spread[e], r.spread[e] * T);
        sum += r.per_time[e];
    }
    fflush(stdout);
    const double P = (double)r.periods;
    fprintf(stderr, "period: %.17g\n", T);
    fprintf(stderr, "averaging time: %.17g (%ld periods after %ld)\n", r.time, r.periods,
            lo.transient);
    fprintf(stderr, "sum of exponents per unit time: %.17g\n", sum);
    for (int e = 0; e < r.dim; e++)
        fprintf(stderr, "block standard error %d per unit time: %.3g\n", e + 1, r.block_se[e]);
    fprintf(stderr, "events per period: %.6g switches, %.6g kink crossings, %.6g impacts, "
                    "%.6g sticking\n",
            (double)r.events.switches / P, (double)r.events.crossings / P,
            (double)r.events.impacts / P, (double)r.events.sticks / P);
    if (nd) {
        fprintf(stderr, "coordinates:");
        for (int a = 0; a < dim; a++)
            fprintf(stderr, " %s", dm.coord[a]);
        fprintf(stderr, " (start");
        for (int a = 0; a < dim; a++)
            fprintf(stderr, " %.17g", x0[a]);
        fprintf(stderr, ")\n");
        double trace = 0.0; /* the trace of J is constant and every saltation matrix is I */
        if (dm.kind == GP_DET_ND_TRAIN) {
            trace = -(2.0 * dm.train.zeta1 + 2.0 * dm.train.zeta2 * dm.train.nu);
            fprintf(stderr, "predicted sum (-(2 zeta1 + 2 zeta2 nu)): %.17g\n", trace);
        } else if (dm.kind == GP_DET_ND_LINEAR) {
            for (int a = 0; a < dim; a++)
                trace += dm.A[a * dim + a];
            fprintf(stderr, "predicted sum (-trace C): %.17g\n", trace);
        } else {
            const double c = gp_model_accel(m, 0.0, 0.0, 0.0) - gp_model_accel(m, 0.0, 0.0, 1.0);
            fprintf(stderr, "predicted sum (-c - lambda, the plane's damping and the load's "
                            "rate): %.17g\n", -c - dm.lambda);
        }
    }
    if (!nd && m->type == GP_MODEL_RATTLE) {
        const double s = m->restitution;
        fprintf(stderr, "predicted sum (-alpha + ln(s^2) x impact rate): %.17g\n",
                -m->alpha + log(s * s) * (double)r.events.impacts / r.time);
        if (r.events.sticks > 0)
            fprintf(stderr, "sticking: the response sticks to a wall; every nearby state sticks "
                            "and is released with it, so the exponents are -inf\n");
    }
    if (zero_one) {
        if (r.periods < 100) {
            fprintf(stderr, "0-1 test K: not computed (needs --periods 100 or more)\n");
        } else {
            double *series = malloc((size_t)r.periods * sizeof *series);
            double K = NAN;
            if (!series) {
                fprintf(stderr, "gearpi " CMD ": out of memory\n");
                goto done;
            }
            for (long i = 0; i < r.periods; i++)
                series[i] = r.strobe[(i + 1) * r.dim];
            gp_status st = gp_zero_one_test(series, r.periods, 100, 1, &K, &err);
            free(series);
            if (st != GP_OK) {
                rc = gp_cli_fail(CMD, &err);
                goto done;
            }
            fprintf(stderr, "0-1 test K: %.4f\n", K);
        }
    }
    if (running && write_running(running, &r, lo.transient))
        goto done;
    if (figure) {
        char base[4200];
        gp_plot_format fmt;
        if (gp_cli_figure_target(CMD, figure, base, sizeof base, &fmt))
            goto done;
        gp_plot_opts po;
        gp_plot_opts_default(&po);
        po.format = fmt;
        po.name = cs.name;
        if (gp_plot_lyapunov(&r, lo.transient, &po, base, &err) != GP_OK) {
            rc = gp_cli_fail(CMD, &err);
            goto done;
        }
        if (gp_cli_figure_run(CMD, base, fmt))
            goto done;
    }
    rc = 0;
done:
    gp_lyap_result_free(&r);
    gp_case_free(&cs);
    return rc;
}
