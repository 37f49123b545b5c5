/* gearpi: command-line front end. main only dispatches to a subcommand. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <omp.h>

#include "cli/commands.h"

static const struct {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} commands[] = {
    {"fit", gp_cmd_fit, "least-squares cubic fit of the backlash law (docs/MODELS.md §2.1)"},
    {"convert", gp_cmd_convert, "print the dimensionless case implied by [physical] gear data"},
    {"case", gp_cmd_case, "the case keys (--keys), or a case's canonical text after --set"},
    {"det", gp_cmd_det, "deterministic response: time history, Poincare section, states"},
    {"basin", gp_cmd_basin, "domains of attraction of the periodic solutions over the box"},
    {"pi", gp_cmd_pi, "evolve the probability density by path integration"},
    {"mc", gp_cmd_mc, "Monte Carlo simulation of the stochastic model"},
    {"export", gp_cmd_export, "print a result (HDF5) as CSV"},
    {"compare", gp_cmd_compare, "distances between two results (PI or MC)"},
    {"plot", gp_cmd_plot, "figures of results, deterministic responses and basins (gnuplot)"},
    {"sweep", gp_cmd_sweep, "random frequency response: a case over parameter values (MPI)"},
    {"lyapunov", gp_cmd_lyapunov, "Lyapunov spectrum and 0-1 test of the deterministic response"},
    {"bifurcation", gp_cmd_bifurcation, "bifurcation diagram and largest Lyapunov exponent (MPI)"},
};

static void usage(FILE *out) {
    fprintf(out, "gearpi %s: random response of a spur gear pair by path integration\n\n"
                 "usage: gearpi COMMAND [options]   (gearpi COMMAND --help for more)\n\n"
                 "commands:\n",
            GP_VERSION);
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(out, "  %-11s %s\n", commands[i].name, commands[i].summary);
    fprintf(out, "\nA case file (INI) describes the model, noise, initial density, grid and times;\n"
                 "any key can be overridden with --set section.key=value. See examples/,\n"
                 "docs/CASEFILE.md (the keys) and docs/MODELS.md (the models and methods).\n");
}

/* OpenMP threads that wait by spinning take the processor from a thread that another
 * process has preempted: on a shared machine a two-thread run then takes 2-7 times as long
 * (docs/PERFORMANCE.md, "OpenMP waiting"). libgomp reads its wait policy once, when it is
 * loaded, so unless the user chose one (OMP_WAIT_POLICY or GOMP_SPINCOUNT), a subcommand
 * starts the program again with OMP_WAIT_POLICY=passive (not the top-level help, the
 * version or a one-thread run). If that cannot be done it runs on as it is. */
static void prefer_passive_waiting(char **argv) {
    if (getenv("OMP_WAIT_POLICY") || getenv("GOMP_SPINCOUNT") || omp_get_max_threads() < 2)
        return;
    if (setenv("OMP_WAIT_POLICY", "passive", 1) != 0)
        return;
    execv("/proc/self/exe", argv);
    /* still here: no re-start; the variable set now no longer matters to libgomp */
}

int main(int argc, char **argv) {
    if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") ||
        !strcmp(argv[1], "help")) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    if (!strcmp(argv[1], "--version")) {
        printf("gearpi %s\n", GP_VERSION);
        return 0;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (!strcmp(argv[1], commands[i].name)) {
            prefer_passive_waiting(argv);
            return commands[i].run(argc - 1, argv + 1);
        }
    fprintf(stderr, "gearpi: unknown command '%s'\n\n", argv[1]);
    usage(stderr);
    return 2;
}
