/* Private helpers of the figure writers (src/plot): output files written under a
 * temporary name and renamed when complete, gnuplot string literals, the terminal
 * lines of a script, titles and labels. */
#ifndef GEARPI_PLOT_IMPL_H
#define GEARPI_PLOT_IMPL_H

#include <stdio.h>

#include "gearpi/plot.h"

#define GP_PLOT_PATH_MAX 4096

/* A file BASE.ext written as BASE.ext.tmp, renamed onto BASE.ext by commit. */
typedef struct gp_plot_file {
    FILE *f;
    char path[GP_PLOT_PATH_MAX];
    char tmp[GP_PLOT_PATH_MAX + 8];
} gp_plot_file;

gp_status gp_plot_file_open(gp_plot_file *pf, const char *base, const char *ext, gp_error *err);
/* Close and rename; on failure the temporary is removed. */
gp_status gp_plot_file_commit(gp_plot_file *pf, gp_error *err);
/* Close and remove the temporary (pf may be unopened). */
void gp_plot_file_abandon(gp_plot_file *pf);

/* Open BASE.dat and BASE.gp; on error neither is left open. */
gp_status gp_plot_files_open(gp_plot_file *data, gp_plot_file *script, const char *base,
                             gp_error *err);
/* Commit both (data first); on error both temporaries are removed. */
gp_status gp_plot_files_commit(gp_plot_file *data, gp_plot_file *script, gp_error *err);

/* The part of path after its last '/'. */
const char *gp_plot_basename(const char *path);

/* Write s as a gnuplot single-quoted string literal (quotes doubled, newlines as
 * spaces). */
void gp_plot_put_string(FILE *f, const char *s);

/* The script's opening comment and its terminal and output lines, for a figure of
 * width x height pixels (o->width, o->height override them). what describes the
 * figure in one line. */
void gp_plot_script_head(FILE *f, const char *what, const gp_plot_opts *o, const char *base,
                         int width, int height);

/* A time as a multiple of the period ("25.25T", "0") when period > 0, else "%.6g". */
void gp_plot_time_text(char *buf, size_t n, double t, double period);

/* "PI (closed-form)" or "MC (euler, 1e6 samples)" for a result. */
void gp_plot_result_label(const gp_result *r, char *buf, size_t n);

/* The name of axis 0 (x) or 1 (v) of the densities: o's axis_x, axis_v, or "x", "v". */
const char *gp_plot_axis(const gp_plot_opts *o, int axis);
/* The label of input i: o->labels[i] if given, else the built one. */
void gp_plot_input_label(const gp_plot_opts *o, int i, const gp_result *r, char *buf, size_t n);

/* An axis label, returned by value (use .s within the same expression). */
typedef struct gp_plot_label {
    char s[160];
} gp_plot_label;

/* Axis labels of results, with the axes' names (gp_plot_axis) and, when o->physical, the
 * unit (docs/UNITS.md): which = 'x' (displacement), 'v' (velocity), 'X' (the density
 * p(x)), 'V' (p(v)), 'J' (p(x, v)), 'f' (the first-passage-time density); gnuplot
 * enhanced text. */
gp_plot_label gp_plot_axis_label(const gp_plot_opts *o, char which);

/* The title: o->title if given, else "NAME: what" (or what alone without a name). */
void gp_plot_title(char *buf, size_t n, const gp_plot_opts *o, const char *what);

/* Colour number i (0-based) of the qualitative list used for series and attractors,
 * as "#rrggbb". */
const char *gp_plot_colour(int i);

/* The data file's name as the script refers to it (BASE.dat without directory), the
 * figure's likewise. */
void gp_plot_script_names(const char *base, const gp_plot_opts *o, char *data, size_t nd,
                          char *figure, size_t nf);

/* One curve of a panel of 1-D marginal densities: output frame of result r, its marginal
 * of x (which 0) or v (which 1) on the display bins, drawn in the colour and with the
 * label of input `input`, from the gnuplot data set `set`. */
typedef struct gp_plot_marginal_curve {
    const gp_result *r;
    int frame, which, input, set;
} gp_plot_marginal_curve;

/* One panel of 1-D marginal densities (marginal.c, marginal_panels.c): the x range of the
 * curves' boxes, the axis labels gp_plot_axis_label(o, axis) and its capital (axis 'x' or
 * 'v'), the p range (linear, or logarithmic with o->log_scale), the title, then one line
 * per curve (Monte Carlo as histeps), the time in its label where it is not time0. */
void gp_plot_marginal_panel(FILE *f, const gp_plot_marginal_curve *c, int n, char axis,
                            const gp_plot_opts *o, const char *title, const char *time0);

/* The sweep figure's label of the swept key (sweep_plot.c). */
void gp_plot_sweep_axis_label(char *buf, size_t n, const char *key);

struct gp_sweep_data;
/* The sweep figure of a d-dimensional case (sweep_nd_plot.c): both meshes' RMS, mesh force
 * RMS and region probabilities over the swept parameter; d has a finished point. */
gp_status gp_plot_sweep_nd(const struct gp_sweep_data *d, const gp_plot_opts *o,
                           const char *base, gp_error *err);

#endif
