/* Figures written by a command itself (figure_out.h). */
#include "cli/figure_out.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"

int gp_cli_figure_target(const char *who, const char *path, char *base, size_t n,
                         gp_plot_format *format) {
    if ((size_t)snprintf(base, n, "%s", path) >= n) {
        fprintf(stderr, "gearpi %s: figure path too long: %s\n", who, path);
        return -1;
    }
    *format = GP_PLOT_PNG;
    char *dot = strrchr(base, '.');
    gp_plot_format f;
    if (dot && !strchr(dot, '/') && !gp_plot_format_parse(dot + 1, &f)) {
        *format = f;
        *dot = '\0';
    }
    char dir[4200];
    snprintf(dir, sizeof dir, "%s", base);
    char *slash = strrchr(dir, '/');
    if (slash && slash != dir) {
        *slash = '\0';
        if (gp_cli_make_dirs(dir)) {
            fprintf(stderr, "gearpi %s: cannot create %s: %s\n", who, dir, strerror(errno));
            return -1;
        }
    }
    return 0;
}

int gp_cli_figure_run(const char *who, const char *base, gp_plot_format format) {
    char figure[4300], script[4300], log[8192];
    gp_error err;
    gp_error_clear(&err);
    if (gp_plot_figure_path(base, format, figure, sizeof figure, &err) != GP_OK)
        return gp_cli_fail(who, &err);
    snprintf(script, sizeof script, "%s.gp", base);
    const char *program = getenv("GEARPI_GNUPLOT");
    if (gp_plot_run(program && *program ? program : NULL, script, figure, log, sizeof log,
                    &err) != GP_OK)
        return gp_cli_fail(who, &err);
    for (char *save = NULL, *line = strtok_r(log, "\n", &save); line;
         line = strtok_r(NULL, "\n", &save))
        fprintf(stderr, "gearpi %s: gnuplot: %s\n", who, line);
    return 0;
}
