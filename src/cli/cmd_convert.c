/* gearpi convert: print the dimensionless case a case file implies, after --set overrides,
 * [fit] and [physical] (MODELS.md §5) have been applied: the canonical case text, a case file
 * that runs as it is. A client of case.h. */
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"
#include "cli/commands.h"
#include "gearpi/case.h"

#define CMD "convert"

static void usage(FILE *out) {
    fprintf(out,
            "usage: gearpi convert CASE [--set SECTION.KEY=VALUE]... [-o FILE] [--units]\n"
            "\n"
            "Reads CASE, applies the overrides, checks everything, and prints the case it\n"
            "means in dimensionless form: every key with its effective value (defaults\n"
            "included), sections and keys sorted. The output is itself a case file; running\n"
            "it gives the same results as running CASE with the same overrides.\n"
            "\n"
            "What gets converted:\n"
            "  [physical]  gear data in SI units (docs/MODELS.md §5) become the dimensionless\n"
            "              [model] parameters; the data and the scales (equivalent mass,\n"
            "              natural frequency w0, length b, time 1/w0) are kept as comments.\n"
            "              Keys:\n"
            "                smooth:    J1 J2 r1 r2 k0 c b T1 T2 wm F1\n"
            "                piecewise: J1 J2 r1 r2 k1 k2 duty c b T1 T2 wm F1\n"
            "                rattle:    I1 d1 T1 r1 b a w\n"
            "              (docs/CASEFILE.md gives their meaning and units)\n"
            "  [fit]       lo hi contact points become a0 a1 a3 (docs/MODELS.md §2.1)\n"
            "  times       T/12, 40T, ... become numbers, with T = 2 pi / omega\n"
            "  noise       S0 stays S0 (D = 2 pi S0 is shown as a comment)\n"
            "\n"
            "options:\n"
            "      --set S.K=V    override a case key (repeatable), e.g. --set noise.D=0.01;\n"
            "                     an empty value (--set model.a0=) removes the key\n"
            "  -o, --out FILE     write the case to FILE instead of stdout\n"
            "      --units        instead of the case, show it in both unit systems (a case\n"
            "                     with [physical]; docs/UNITS.md): the scales (b in m, 1/w0\n"
            "                     in s, b w0 in m/s, the force unit m b w0^2 in N, ...), each\n"
            "                     model parameter from the gear data with its formula and the\n"
            "                     gear value it converts back to, and the dimensionless times,\n"
            "                     initial density, box and noise in s, um, m/s and N^2 s\n"
            "  -h, --help         this text\n"
            "\n"
            "examples:\n"
            "    gearpi convert examples/c3a-physical.ini\n"
            "    gearpi convert examples/c3a-physical.ini --units\n"
            "    gearpi convert examples/c2.ini --set time.dt=T/8 -o c2-fine.ini\n");
}

int gp_cmd_convert(int argc, char **argv) {
    static const struct option longopts[] = {{"set", required_argument, NULL, 's'},
                                             {"out", required_argument, NULL, 'o'},
                                             {"units", no_argument, NULL, 'u'},
                                             {"help", no_argument, NULL, 'h'},
                                             {NULL, 0, NULL, 0}};
    gp_cli_sets sets = {0};
    const char *out = NULL;
    int opt, units = 0;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "ho:", longopts, NULL)) != -1) {
        switch (opt) {
        case 's':
            if (gp_cli_add_set(&sets, optarg))
                return 2;
            break;
        case 'o':
            out = optarg;
            break;
        case 'u':
            units = 1;
            break;
        case 'h':
            usage(stdout);
            return 0;
        default:
            usage(stderr);
            return 2;
        }
    }
    if (argc - optind != 1) {
        fprintf(stderr, "gearpi %s: expected one case file\n", CMD);
        usage(stderr);
        return 2;
    }
    gp_case c;
    if (gp_cli_load_case(CMD, argv[optind], &sets, &c))
        return 1;
    int rc = 0;
    if (units && !c.physical.given) {
        fprintf(stderr, "gearpi %s: --units: %s has no [physical] section, so no scales to "
                        "convert with (docs/UNITS.md)\n", CMD, argv[optind]);
        gp_case_free(&c);
        return 1;
    }
    if (units) {
        gp_cli_print_units(stdout, &c);
        if (fflush(stdout) != 0)
            rc = 1;
    } else if (out) { /* write FILE.tmp, then rename: FILE is never left half written */
        char tmp[4096];
        snprintf(tmp, sizeof tmp, "%s.tmp", out);
        FILE *f = fopen(tmp, "w");
        if (!f) {
            fprintf(stderr, "gearpi %s: %s: %s\n", CMD, tmp, strerror(errno));
            rc = 1;
        } else {
            int bad = fputs(c.text, f) < 0;
            bad |= fclose(f) != 0;
            if (bad || rename(tmp, out) != 0) {
                fprintf(stderr, "gearpi %s: cannot write %s: %s\n", CMD, out, strerror(errno));
                remove(tmp);
                rc = 1;
            }
        }
    } else {
        fputs(c.text, stdout);
        if (fflush(stdout) != 0)
            rc = 1;
    }
    gp_case_free(&c);
    return rc;
}
