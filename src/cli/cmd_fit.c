/* gearpi fit: the least-squares cubic of the smoothed backlash (MODELS.md §2.1) for a
 * fitting problem given by options, by a case's [fit] section, or C2's stated problem.
 * A client of fit.h and case.h. */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "cli/cli.h"
#include "cli/commands.h"
#include "gearpi/case.h"
#include "gearpi/fit.h"

#define CMD "fit"
/* C2's stated problem (MODELS.md §2.1) */
#define DEFAULT_LO -1.7
#define DEFAULT_HI 0.9
#define DEFAULT_CONTACT -0.9
#define DEFAULT_POINTS 261

static void usage(FILE *out) {
    fprintf(out,
            "usage: gearpi fit [CASE] [--lo X] [--hi X] [--contact XC] [--points N]\n"
            "                  [--set SECTION.KEY=VALUE]...\n"
            "\n"
            "The smooth gear model (docs/MODELS.md §2.1) replaces the one-sided contact law\n"
            "    g(x) = 0 for x <= XC,   g(x) = x - XC for x > XC\n"
            "by the cubic g_c(x) = a0 + a1 x + a3 x^3, fitted by least squares on N evenly\n"
            "spaced points of [X_lo, X_hi] (both ends included). This command solves that\n"
            "problem (Householder QR) and prints a0, a1, a3 as a [model] fragment to paste\n"
            "into a case, with the root-mean-square residual of the fit.\n"
            "\n"
            "The problem comes from the options; what they leave out comes from the [fit]\n"
            "section of CASE if there is one, else from C2's stated problem\n"
            "(lo = %g, hi = %g, contact = %g, points = %d, which gives about\n"
            "0.903, 1.087, -0.209; the source's own values 0.9076, 1.096, -0.2035 differ).\n"
            "If CASE gives a0 a1 a3 directly, they are printed as comments for comparison.\n"
            "A case can instead carry the problem itself:\n"
            "    [fit]\n    lo = -1.7\n    hi = 0.9\n    contact = -0.9\n    points = 261\n"
            "and the coefficients are then computed whenever the case is read.\n"
            "\n"
            "options:\n"
            "      --lo X         left end of the fitting interval (dimensionless x)\n"
            "      --hi X         right end of the fitting interval\n"
            "      --contact XC   contact point x_c of the law\n"
            "      --points N     number of fitting points (at least 3)\n"
            "      --set S.K=V    override a key of CASE (repeatable)\n"
            "  -h, --help         this text\n"
            "\n"
            "examples:\n"
            "    gearpi fit                          C2's stated problem\n"
            "    gearpi fit --contact -1 --points 500\n"
            "    gearpi fit examples/c2.ini          compare with the source's coefficients\n",
            DEFAULT_LO, DEFAULT_HI, DEFAULT_CONTACT, DEFAULT_POINTS);
}

static int parse_real(const char *opt, const char *s, double *x) {
    char *end;
    double v = strtod(s, &end);
    if (end == s || *end || !isfinite(v)) {
        fprintf(stderr, "gearpi %s: %s '%s': expected a finite number\n", CMD, opt, s);
        return -1;
    }
    *x = v;
    return 0;
}

/* The shortest of %.15g .. %.17g that reads back as x (negative zero printed as 0). */
static const char *num(double x, char buf[40]) {
    x += 0.0;
    for (int digits = 15; digits <= 17; digits++) {
        snprintf(buf, 40, "%.*g", digits, x);
        if (strtod(buf, NULL) == x)
            break;
    }
    return buf;
}

int gp_cmd_fit(int argc, char **argv) {
    static const struct option longopts[] = {
        {"lo", required_argument, NULL, 'l'},     {"hi", required_argument, NULL, 'u'},
        {"contact", required_argument, NULL, 'c'}, {"points", required_argument, NULL, 'n'},
        {"set", required_argument, NULL, 's'},    {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0}};
    double lo = NAN, hi = NAN, contact = NAN, points = NAN;
    gp_cli_sets sets = {0};
    int opt, status;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "h", longopts, NULL)) != -1) {
        switch (opt) {
        case 'l':
            if (parse_real("--lo", optarg, &lo))
                return 2;
            break;
        case 'u':
            if (parse_real("--hi", optarg, &hi))
                return 2;
            break;
        case 'c':
            if (parse_real("--contact", optarg, &contact))
                return 2;
            break;
        case 'n':
            if (parse_real("--points", optarg, &points))
                return 2;
            if (points != floor(points) || points < 3 || points > 1e8) {
                fprintf(stderr, "gearpi %s: --points '%s': expected a whole number >= 3\n", CMD,
                        optarg);
                return 2;
            }
            break;
        default:
            if (gp_cli_set_or_exit(opt, 's', optarg, &sets, usage, &status))
                return status;
        }
    }
    if (argc - optind > 1) {
        fprintf(stderr, "gearpi %s: at most one case file (got %d arguments)\n", CMD,
                argc - optind);
        usage(stderr);
        return 2;
    }
    if (sets.n && optind == argc) {
        fprintf(stderr, "gearpi %s: --set needs a case file\n", CMD);
        return 2;
    }

    double dlo = DEFAULT_LO, dhi = DEFAULT_HI, dcontact = DEFAULT_CONTACT;
    int dpoints = DEFAULT_POINTS;
    int compare = 0;
    double given[3] = {0};
    if (optind < argc) {
        gp_case c;
        if (gp_cli_load_case(CMD, argv[optind], &sets, &c))
            return 1;
        int smooth = c.model.type == GP_MODEL_SMOOTH;
        if (smooth && c.fit.given) {
            dlo = c.fit.lo;
            dhi = c.fit.hi;
            dcontact = c.fit.contact;
            dpoints = c.fit.points;
        } else if (smooth) {
            compare = 1;
            given[0] = c.model.a0;
            given[1] = c.model.a1;
            given[2] = c.model.a3;
        }
        gp_case_free(&c);
        if (!smooth) {
            fprintf(stderr,
                    "gearpi %s: %s: the fit belongs to the smooth model (model.type = smooth); "
                    "this case is of another type\n",
                    CMD, argv[optind]);
            return 1;
        }
    }
    if (isnan(lo))
        lo = dlo;
    if (isnan(hi))
        hi = dhi;
    if (isnan(contact))
        contact = dcontact;
    int n = isnan(points) ? dpoints : (int)points;

    gp_fit f;
    gp_error err;
    gp_error_clear(&err);
    if (gp_fit_backlash(lo, hi, contact, n, &f, &err) != GP_OK)
        return gp_cli_fail(CMD, &err);
    char b1[40], b2[40], b3[40];
    printf("; least-squares fit of g(x) = max(0, x - x_c), x_c = %s, on %d points of [%s, %s]\n",
           num(contact, b1), n, num(lo, b2), num(hi, b3));
    printf("; root-mean-square residual = %s\n", num(f.residual, b1));
    if (compare)
        printf("; the case gives a0 = %s, a1 = %s, a3 = %s\n", num(given[0], b1),
               num(given[1], b2), num(given[2], b3));
    printf("[model]\na0 = %s\n", num(f.a0, b1));
    printf("a1 = %s\n", num(f.a1, b1));
    printf("a3 = %s\n", num(f.a3, b1));
    return 0;
}
