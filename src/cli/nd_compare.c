/* gearpi compare of two d-dimensional results (PI vs MC, MC vs MC, PI vs PI): at every
 * shared output time the distances of every 1-D and 2-D marginal (compare.h's L1,
 * Hellinger, KS and the Monte Carlo noise floor, through gp_nd_compare_frames: PI node
 * values as cell averages against MC bins), and the means, variances and covariances side
 * by side with the standard error of B - A. */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "cli/nd_commands.h"

#define CMD "compare"
#define TIME_TOL_PERIODS 1e-6

static void usage(FILE *out) {
    fprintf(out,
            "usage: gearpi compare A.h5 B.h5 [--time TIME] [--csv]   (d-dimensional results)\n"
            "\n"
            "Compares two d-dimensional results (docs/MODELS.md §8.5) at every output time they\n"
            "share, or at TIME: for every 1-D marginal and every 2-D marginal of a pair, L1,\n"
            "Hellinger and (1-D) KS, as for the 2-D results, on A's points (B resampled onto\n"
            "them if its grid differs); for Monte Carlo the L1 noise floor of the standard\n"
            "errors. A PI marginal holds the density at the points, an MC histogram its\n"
            "averages over bins of width h centred on them: against MC, the PI's marginals\n"
            "enter as the cell averages of its interpolant (the engine's quintic spline) over\n"
            "those bins, and the output says so. Then the mass, means, variances and\n"
            "covariances side by side with B - A, its standard error and z.\n"
            "  --csv   one row per time and marginal: t,marginal,l1,l1_noise,hellinger,ks\n");
}

static void quantity(const char *name, double a, double b, double sa, double sb, int se) {
    double d = b - a, s = hypot(sa, sb);
    printf("%-22s %14.8g %14.8g %14.4g", name, a, b, d);
    if (se && s > 0)
        printf(" %12.4g %8.2f", s, d / s);
    printf("\n");
}

static void table(const gp_nd_result *a, const gp_nd_result *b, int ia, int ib,
                  const gp_distances *d1, const gp_distances *d2, int resampled) {
    const gp_nd_frame *fa = &a->frames[ia], *fb = &b->frames[ib];
    int d = a->d, se = a->has_se || b->has_se;
    printf("\nt = %.10g%s\n%-22s %12s %12s %12s %12s\n", fa->t,
           resampled ? " (B resampled onto A's points)" : "", "marginal", "L1", "L1 floor",
           "Hellinger", "KS");
    for (int i = 0; i < d; i++)
        printf("%-22s %12.6g %12.6g %12.6g %12.6g\n", a->coord[i], d1[i].l1, d1[i].l1_noise,
               d1[i].hellinger, d1[i].ks);
    for (int i = 0; i < d; i++)
        for (int j = i + 1; j < d; j++) {
            char name[32];
            int p = gp_nd_pair_index(d, i, j);
            snprintf(name, sizeof name, "%s,%s", a->coord[i], a->coord[j]);
            printf("%-22s %12.6g %12.6g %12.6g %12s\n", name, d2[p].l1, d2[p].l1_noise,
                   d2[p].hellinger, "-");
        }
    printf("\n%-22s %14s %14s %14s", "", "A", "B", "B - A");
    if (se)
        printf(" %12s %8s", "se(B - A)", "z");
    printf("\n");
    quantity("mass", fa->mass, fb->mass, fa->mass_se, fb->mass_se, se);
    char name[40];
    for (int i = 0; i < d; i++) {
        snprintf(name, sizeof name, "mean_%s", a->coord[i]);
        quantity(name, fa->mean[i], fb->mean[i], fa->mean_se ? fa->mean_se[i] : 0,
                 fb->mean_se ? fb->mean_se[i] : 0, se);
    }
    for (int i = 0; i < d; i++)
        for (int j = i; j < d; j++) {
            if (i == j)
                snprintf(name, sizeof name, "var_%s", a->coord[i]);
            else
                snprintf(name, sizeof name, "cov_%s_%s", a->coord[i], a->coord[j]);
            int k = i * d + j;
            quantity(name, fa->cov[k], fb->cov[k], fa->cov_se ? fa->cov_se[k] : 0,
                     fb->cov_se ? fb->cov_se[k] : 0, se);
        }
}

static void csv_rows(const gp_nd_result *a, double t, const gp_distances *d1,
                     const gp_distances *d2) {
    int d = a->d;
    for (int i = 0; i < d; i++)
        printf("%.17g,%s,%.17g,%.17g,%.17g,%.17g\n", t, a->coord[i], d1[i].l1, d1[i].l1_noise,
               d1[i].hellinger, d1[i].ks);
    for (int i = 0; i < d; i++)
        for (int j = i + 1; j < d; j++) {
            int p = gp_nd_pair_index(d, i, j);
            printf("%.17g,%s_%s,%.17g,%.17g,%.17g,nan\n", t, a->coord[i], a->coord[j], d2[p].l1,
                   d2[p].l1_noise, d2[p].hellinger);
        }
}

int gp_cmd_compare_nd(int argc, char **argv) {
    static const struct option longopts[] = {{"time", required_argument, NULL, 't'},
                                             {"csv", no_argument, NULL, 'c'},
                                             {"help", no_argument, NULL, 'h'},
                                             {NULL, 0, NULL, 0}};
    const char *time_text = NULL;
    int csv = 0, opt;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "t:h", longopts, NULL)) != -1) {
        if (opt == 't')
            time_text = optarg;
        else if (opt == 'c')
            csv = 1;
        else
            return gp_cli_usage_exit(opt, usage);
    }
    if (gp_cli_operands(CMD, argc - optind, 2, "two result files", usage))
        return 2;
    const char *pa = argv[optind], *pb = argv[optind + 1];
    gp_nd_result a, b;
    gp_error err;
    gp_error_clear(&err);
    if (gp_nd_result_read_h5(pa, &a, &err) != GP_OK)
        return gp_cli_fail(CMD, &err);
    if (gp_nd_result_read_h5(pb, &b, &err) != GP_OK) {
        gp_nd_result_free(&a);
        return gp_cli_fail(CMD, &err);
    }
    int status = 0, shared = 0;
    double t_only = 0, tol = TIME_TOL_PERIODS * a.period;
    if (time_text && gp_parse_time(time_text, a.period, &t_only, &err) != GP_OK)
        status = gp_cli_fail(CMD, &err);
    if (!status && !csv)
        printf("A: %s: %s (%s), d = %d, %ld points\nB: %s: %s (%s), d = %d, %ld points\n", pa,
               a.method, a.scheme, a.d, a.size, pb, b.method, b.scheme, b.d, b.size);
    int conv = gp_nd_compare_cell_averaged(&a, &b);
    if (!status && !csv && conv)
        printf("%s's node values compared as cell averages of its quintic spline over %s's "
               "bins\n", conv == 1 ? "A" : "B", conv == 1 ? "B" : "A");
    if (!status && csv)
        printf("t,marginal,l1,l1_noise,hellinger,ks\n");
    for (int i = 0; !status && i < a.n_frames; i++) {
        if (time_text && fabs(a.frames[i].t - t_only) > tol)
            continue;
        int j = gp_nd_result_find_frame(&b, a.frames[i].t, tol);
        if (j < 0)
            continue;
        gp_distances d1[GP_ND_RESULT_MAX_DIM], d2[GP_ND_RESULT_MAX_PAIRS];
        int resampled = 0;
        if (gp_nd_compare_frames(&a, i, &b, j, d1, d2, &resampled, &err) != GP_OK) {
            status = gp_cli_fail(CMD, &err);
            break;
        }
        shared++;
        if (csv)
            csv_rows(&a, a.frames[i].t, d1, d2);
        else
            table(&a, &b, i, j, d1, d2, resampled);
    }
    if (!status && !shared) {
        fprintf(stderr, "gearpi " CMD ": %s and %s share no output time%s%s\n", pa, pb,
                time_text ? " at " : "", time_text ? time_text : "");
        status = 1;
    }
    gp_nd_result_free(&a);
    gp_nd_result_free(&b);
    if (!status && (fflush(stdout) != 0 || ferror(stdout))) {
        fprintf(stderr, "gearpi " CMD ": writing the output failed\n");
        status = 1;
    }
    return status;
}
