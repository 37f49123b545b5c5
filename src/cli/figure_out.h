/* A figure written by a command itself (gearpi bifurcation, gearpi lyapunov --figure): the
 * target path BASE.png, BASE.svg or BASE.pdf (no extension: PNG), its directory created, and
 * gnuplot run on BASE.gp (plot.h) with its warnings passed on (figure_out.c). */
#ifndef GEARPI_CLI_FIGURE_OUT_H
#define GEARPI_CLI_FIGURE_OUT_H

#include <stddef.h>

#include "gearpi/plot.h"

/* Split path into base (n bytes) and format, create the directory; 0, or -1 with a message
 * "gearpi WHO: ..." on stderr. */
int gp_cli_figure_target(const char *who, const char *path, char *base, size_t n,
                         gp_plot_format *format);

/* Run gnuplot (GEARPI_GNUPLOT or gnuplot on PATH) on BASE.gp; 0, or 1 with a message. */
int gp_cli_figure_run(const char *who, const char *base, gp_plot_format format);

#endif
