/* gearpi compare: distances between the densities of two results (PI vs MC, MC vs
 * MC, PI vs PI) at the output times they share, with moments and region masses side
 * by side. A client of h5.h (reading), compare.h (the numbers) and case.h (times). */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "cli/commands.h"
#include "cli/nd_commands.h"
#include "gearpi/case.h"
#include "gearpi/compare.h"
#include "gearpi/h5.h"
#include "gearpi/result.h"

#define CMD "compare"
/* Two output times are the same if they lie within this many periods (of A). */
#define TIME_TOL_PERIODS 1e-6

static void usage(FILE *out) {
    fprintf(out,
            "usage: gearpi compare A.h5 B.h5 [--time TIME] [--csv]\n"
            "\n"
            "Compare two results (gearpi pi or gearpi mc, in any combination) at every\n"
            "output time they share, or at TIME. For the joint density and both marginals:\n"
            "  L1         integral |pA - pB|                          (0 .. 2)\n"
            "  Hellinger  sqrt(1/2 integral (sqrt pA - sqrt pB)^2)     (0 .. 1; for densities\n"
            "             of unit mass H^2 = 1 - integral sqrt(pA pB))\n"
            "  KS         max |F_A - F_B| of the marginal distribution functions\n"
            "The densities are used as stored, not renormalised: mass lost from the box\n"
            "counts. If the display grids differ, B is resampled onto A's bins by bilinear\n"
            "interpolation (zero outside B's box), and the output says so. For Monte Carlo\n"
            "results the 'noise floor' is the L1 distance that the standard errors alone\n"
            "would give between equal densities; means, covariances, mass and region\n"
            "masses are shown side by side with the standard error of B - A.\n"
            "\n"
            "options:\n"
            "  -t, --time TIME   one output time: a number or a multiple of the period (40T);\n"
            "                    both results need an output time within 1e-6 T of it\n"
            "      --csv         one CSV row per time instead of the table\n"
            "  -h, --help        this text\n");
    gp_cli_nd_usage(out, "compare");
}

static void list_times(const char *path, const gp_result *r) {
    fprintf(stderr, "%s has:", path);
    for (int i = 0; i < r->n_frames; i++)
        fprintf(stderr, "%s %.10gT", i ? "," : "", r->frames[i].t / r->period);
    fprintf(stderr, "%s\n", r->n_frames ? "" : " no output times");
}

static void describe(const char *label, const char *path, const gp_result *r) {
    const gp_display *d = &r->display;
    printf("%s: %s: %s (%s), D = %.6g", label, path, r->method, r->scheme, r->D);
    if (!strcmp(r->noise_given, "S0"))
        printf(" (S0 = %.6g given)", r->noise_given_value);
    printf(", dt = %.6g (T/%.6g)", r->dt, r->dt > 0 ? r->period / r->dt : 0.0);
    if (r->samples > 0)
        printf(", %ld samples, seed %llu", r->samples, r->seed);
    printf(",\n   %d x %d display bins on [%g, %g] x [%g, %g]\n", d->nx, d->nv, d->x_lo, d->x_hi,
           d->v_lo, d->v_hi);
}

static void print_table(const gp_result *a, const gp_comparison *c) {
    printf("\nt = %.10gT (%.10g)", c->t_a / a->period, c->t_a);
    if (c->t_b != c->t_a)
        printf(", B at %.10g", c->t_b);
    printf("\n%-22s %12s %12s %12s\n", "", "joint", "marginal x", "marginal v");
    printf("%-22s %12.6g %12.6g %12.6g\n", "L1", c->joint.l1, c->x.l1, c->v.l1);
    if (c->has_se_a || c->has_se_b)
        printf("%-22s %12.6g %12.6g %12.6g\n", "L1 noise floor (MC)", c->joint.l1_noise,
               c->x.l1_noise, c->v.l1_noise);
    printf("%-22s %12.6g %12.6g %12.6g\n", "Hellinger", c->joint.hellinger, c->x.hellinger,
           c->v.hellinger);
    printf("%-22s %12s %12.6g %12.6g\n", "KS", "-", c->x.ks, c->v.ks);
    int se = c->has_se_a || c->has_se_b;
    printf("\n%-22s %14s %14s %14s", "", "A", "B", "B - A");
    if (se)
        printf(" %12s %8s", "se(B - A)", "z");
    printf("\n");
    for (int q = 0; q < GP_N_QUANTITIES; q++) {
        double d = c->b[q] - c->a[q], s = hypot(c->se_a[q], c->se_b[q]);
        printf("%-22s %14.8g %14.8g %14.4g", gp_quantity_name(q), c->a[q], c->b[q], d);
        if (se && s > 0)
            printf(" %12.4g %8.2f", s, d / s);
        printf("\n");
    }
}

static void print_csv_header(void) {
    printf("t,t_b,resampled,l1_joint,l1_x,l1_v,hellinger_joint,hellinger_x,hellinger_v,ks_x,ks_v,"
           "l1_noise_joint,l1_noise_x,l1_noise_v");
    for (int q = 0; q < GP_N_QUANTITIES; q++) {
        const char *n = gp_quantity_name(q);
        printf(",%s_a,%s_b,%s_se_a,%s_se_b", n, n, n, n);
    }
    printf("\n");
}

static void print_csv_row(const gp_comparison *c) {
    printf("%.17g,%.17g,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g",
           c->t_a, c->t_b, c->resampled, c->joint.l1, c->x.l1, c->v.l1, c->joint.hellinger,
           c->x.hellinger, c->v.hellinger, c->x.ks, c->v.ks, c->joint.l1_noise, c->x.l1_noise,
           c->v.l1_noise);
    for (int q = 0; q < GP_N_QUANTITIES; q++)
        printf(",%.17g,%.17g,%.17g,%.17g", c->a[q], c->b[q], c->se_a[q], c->se_b[q]);
    printf("\n");
}

/* Pairs of frame indices to compare (at most a->n_frames); returns how many, or -1
 * after printing an error. */
static int pick_pairs(const char *pa, const gp_result *a, const char *pb, const gp_result *b,
                      const char *time_text, int *ia, int *ib) {
    double tol = TIME_TOL_PERIODS * a->period;
    if (time_text) {
        double t;
        gp_error err;
        gp_error_clear(&err);
        if (gp_parse_time(time_text, a->period, &t, &err) != GP_OK) {
            gp_cli_fail(CMD, &err);
            return -1;
        }
        ia[0] = gp_result_find_frame(a, t, tol);
        ib[0] = gp_result_find_frame(b, t, tol);
        if (ia[0] < 0 || ib[0] < 0) {
            fprintf(stderr, "gearpi %s: %s: no output time at %s (t = %.10g, within %g T); ", CMD,
                    ia[0] < 0 ? pa : pb, time_text, t, TIME_TOL_PERIODS);
            list_times(ia[0] < 0 ? pa : pb, ia[0] < 0 ? a : b);
            return -1;
        }
        return 1;
    }
    int n = 0;
    for (int i = 0; i < a->n_frames; i++) {
        int j = gp_result_find_frame(b, a->frames[i].t, tol);
        if (j >= 0) {
            ia[n] = i;
            ib[n] = j;
            n++;
        }
    }
    if (n == 0) {
        fprintf(stderr, "gearpi %s: the results share no output time; ", CMD);
        list_times(pa, a);
        fprintf(stderr, "  and ");
        list_times(pb, b);
        return -1;
    }
    return n;
}

int gp_cmd_compare(int argc, char **argv) {
    if (gp_cli_nd_operand(argc, argv)) /* d-dimensional results (nd_compare.c) */
        return gp_cmd_compare_nd(argc, argv);
    static const struct option longopts[] = {{"time", required_argument, NULL, 't'},
                                             {"csv", no_argument, NULL, 'c'},
                                             {"help", no_argument, NULL, 'h'},
                                             {NULL, 0, NULL, 0}};
    const char *time_text = NULL;
    int csv = 0, opt;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "t:h", longopts, NULL)) != -1) {
        switch (opt) {
        case 't':
            time_text = optarg;
            break;
        case 'c':
            csv = 1;
            break;
        default:
            return gp_cli_usage_exit(opt, usage);
        }
    }
    if (gp_cli_operands(CMD, argc - optind, 2, "two result files", usage))
        return 2;
    const char *pa = argv[optind], *pb = argv[optind + 1];
    gp_result a, b;
    gp_error err;
    gp_error_clear(&err);
    if (gp_result_read_h5(pa, &a, &err) != GP_OK)
        return gp_cli_fail(CMD, &err);
    if (gp_result_read_h5(pb, &b, &err) != GP_OK) {
        gp_result_free(&a);
        return gp_cli_fail(CMD, &err);
    }
    int status = 0;
    size_t n_alloc = a.n_frames > 0 ? (size_t)a.n_frames : 1;
    int *pairs_a = calloc(n_alloc, sizeof *pairs_a), *pairs_b = calloc(n_alloc, sizeof *pairs_b);
    int n = -1;
    if (!pairs_a || !pairs_b)
        fprintf(stderr, "gearpi %s: out of memory\n", CMD);
    else
        n = pick_pairs(pa, &a, pb, &b, time_text, pairs_a, pairs_b);
    if (n < 0)
        status = 1;
    if (!status && !csv) {
        describe("A", pa, &a);
        describe("B", pb, &b);
        if (fabs(a.period - b.period) > 1e-12 * a.period)
            printf("note: the periods differ (A: %.10g, B: %.10g); times are matched in A's\n",
                   a.period, b.period);
        if (!gp_display_same(&a.display, &b.display))
            printf("B's display grid differs from A's: B is resampled onto A's %d x %d bins by "
                   "bilinear interpolation.\n",
                   a.display.nx, a.display.nv);
    }
    if (!status && csv)
        print_csv_header();
    for (int k = 0; !status && k < n; k++) {
        gp_comparison c;
        if (gp_compare_frames(&a, pairs_a[k], &b, pairs_b[k], &c, &err) != GP_OK) {
            status = gp_cli_fail(CMD, &err);
            break;
        }
        if (csv)
            print_csv_row(&c);
        else
            print_table(&a, &c);
    }
    free(pairs_a);
    free(pairs_b);
    gp_result_free(&a);
    gp_result_free(&b);
    if (!status && (fflush(stdout) != 0 || ferror(stdout))) {
        fprintf(stderr, "gearpi %s: writing the output failed\n", CMD);
        status = 1;
    }
    return status;
}
