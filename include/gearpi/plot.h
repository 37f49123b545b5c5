/* Figures with gnuplot: for each kind of figure the library writes a data file
 * (BASE.dat, gnuplot's text format: blocks separated by blank lines, data sets by
 * two, described in the file's header) and a gnuplot script (BASE.gp) that draws
 * BASE.png, BASE.svg or BASE.pdf with a cairo terminal; gp_plot_run then runs
 * gnuplot on the script. The script names its files without a directory, so it runs
 * in its own directory (`cd DIR && gnuplot BASE.gp`), and can be restyled and rerun.
 * Formatting only: no numerics happen here (the densities, marginals and
 * deterministic states come from results, det and basin outputs). This is the I/O
 * layer: it writes files; it never prints. */
#ifndef GEARPI_PLOT_H
#define GEARPI_PLOT_H

#include <stddef.h>

#include "gearpi/det.h"
#include "gearpi/error.h"
#include "gearpi/result.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

typedef enum { GP_PLOT_PNG = 0, GP_PLOT_SVG, GP_PLOT_PDF } gp_plot_format;

/* "png" | "svg" | "pdf" (also the file extension); parse returns 0, or -1 if unknown. */
const char *gp_plot_format_name(gp_plot_format f);
int gp_plot_format_parse(const char *name, gp_plot_format *f);

/* The kinds of figure:
 *   map        joint density p(x, v) as a heat map with contours and marks "+"
 *   surface    joint density as a surface over the (x, v) plane
 *   marginals  p(x) and p(v) side by side, one or two results overlaid
 *   marginal-x, marginal-v   one of them
 *   history    x(t) and v(t) of one or more deterministic responses
 *   phase      v against x of the same, with the Poincare points
 *   poincare   the stroboscopic section x(kT), v(kT)
 *   basin      basins of attraction coloured by attractor, attractors marked
 *   survival   survival probability and first-passage-time density of results with an
 *              absorbing region (reliability.absorb), overlaid */
typedef enum {
    GP_PLOT_MAP = 0,
    GP_PLOT_SURFACE,
    GP_PLOT_MARGINALS,
    GP_PLOT_MARGINAL_X,
    GP_PLOT_MARGINAL_V,
    GP_PLOT_HISTORY,
    GP_PLOT_PHASE,
    GP_PLOT_POINCARE,
    GP_PLOT_BASIN,
    GP_PLOT_SURVIVAL, /* results with an absorbing region: survival above first passage */
    GP_PLOT_KIND_COUNT
} gp_plot_kind;

/* Name of a kind (as in the list above); parse returns 0, or -1 if unknown. */
const char *gp_plot_kind_name(gp_plot_kind k);
int gp_plot_kind_parse(const char *name, gp_plot_kind *k);

/* Largest number of results (densities), deterministic series or marks in one figure. */
#define GP_PLOT_MAX_INPUTS 8
#define GP_PLOT_MAX_MARKS 16

typedef struct gp_plot_opts {
    gp_plot_format format;
    int width, height;      /* figure size in pixels (PDF: 1/96 inch); 0: default of the kind */
    int log_scale;          /* marginals: logarithmic p axis; map: colour by log10 p */
    const char *name;       /* case name at the head of titles (NULL: none) */
    const char *title;      /* the whole title instead of the built one (NULL: built) */
    const char *mark_label; /* legend of the marks (NULL: "deterministic state") */
    double period;          /* det, basin: T for times in periods (0: unknown, plain t) */
    double after;           /* history, phase, poincare: only t >= after (-inf: all) */
    const char *const *labels; /* results: legend and panel title of input i instead of the
                                  built "PI (scheme)" (NULL, or a NULL entry: built); as many
                                  entries as inputs */
    const char *axis_x, *axis_v; /* names of the two axes of the densities and marginals
                                    (NULL: "x" and "v"): a pair of a d-dimensional result */
    int physical;           /* results: converted to physical units (gp_result_to_physical,
                               result.h): the axis labels carry the units (x in um, v in m/s,
                               p per those, first-passage density per s); 0: dimensionless */
    double contact;         /* sweep figure: the contact displacement |x| = 1 in the figure's
                               units (physical: b in um); 0: 1 */
} gp_plot_opts;

/* Defaults: PNG, default size, linear scale, no name, built title and labels, plain t, all
 * times. */
void gp_plot_opts_default(gp_plot_opts *o);

/* A state (x, v) marked "+" on a density map. */
typedef struct gp_plot_mark {
    double x, v;
} gp_plot_mark;

/* Path of the figure BASE.ext for format f into out (size bytes); GP_ERR_INVALID if it
 * does not fit. */
gp_status gp_plot_figure_path(const char *base, gp_plot_format f, char *out, size_t size,
                              gp_error *err);

/* Joint density (kind GP_PLOT_MAP or GP_PLOT_SURFACE) of frame frames[i] of results[i],
 * i < n (1 <= n <= 2: two results are drawn side by side on one colour scale), with
 * marks[0..n_marks-1] ("+", map only; the surface has them on its base plane). Writes
 * BASE.dat and BASE.gp. The inputs are only read. */
gp_status gp_plot_density(gp_plot_kind kind, const gp_result *const *results, const int *frames,
                          int n, const gp_plot_mark *marks, int n_marks, const gp_plot_opts *o,
                          const char *base, gp_error *err);

/* Marginal densities (GP_PLOT_MARGINALS, _MARGINAL_X or _MARGINAL_V) of frame frames[i]
 * of results[i], i < n (1 <= n <= GP_PLOT_MAX_INPUTS), overlaid: path integration as
 * lines, Monte Carlo as histogram steps. Writes BASE.dat and BASE.gp. */
gp_status gp_plot_marginals(gp_plot_kind kind, const gp_result *const *results,
                            const int *frames, int n, const gp_plot_opts *o, const char *base,
                            gp_error *err);

/* One panel of a figure of several 1-D marginals (gp_plot_marginal_panels): the coordinate
 * axis (its name labels the axis, "p(NAME)" the density) and, for input i < n, the marginal
 * of frame frames[i] of results[i] (which[i] = 0: its marginal_x, 1: its marginal_v, on the
 * display bins), or results[i] NULL: input i has no such coordinate. Only read. */
typedef struct gp_plot_panel {
    const char *axis;
    const gp_result *results[GP_PLOT_MAX_INPUTS];
    int frames[GP_PLOT_MAX_INPUTS];
    int which[GP_PLOT_MAX_INPUTS];
} gp_plot_panel;

/* 1-D marginals of n inputs (1 <= n <= GP_PLOT_MAX_INPUTS) in n_panels panels (1 to 16, one
 * per coordinate of a d-dimensional result), each panel as gp_plot_marginals draws one (path
 * integration as lines, Monte Carlo as histogram steps; o->log_scale: logarithmic p axis);
 * input i has colour i and legend o->labels[i] (or its built label) in every panel. Writes
 * BASE.dat and BASE.gp (src/plot/marginal_panels.c). */
gp_status gp_plot_marginal_panels(const gp_plot_panel *panels, int n_panels, int n,
                                  const gp_plot_opts *o, const char *base, gp_error *err);

/* A deterministic response as written by `gearpi det -o DIR`: a time history and its
 * Poincare (stroboscopic) states. Arrays owned by the series (gp_plot_series_free). */
typedef struct gp_plot_series {
    char label[256];            /* legend text (the directory, unless changed) */
    long n;                     /* history samples */
    double *t, *x, *v;
    long n_section;             /* Poincare states, at t = k T */
    double *section_t, *section_x, *section_v;
    double period;              /* T from the section's (k, t) (0 if it cannot tell) */
} gp_plot_series;

/* Read DIR/history.csv (header t,x,v) and DIR/poincare.csv (header k,t,x,v); a missing
 * file gives an empty part, both missing is GP_ERR_IO. On error s is left empty and err
 * names the file and line. */
gp_status gp_plot_read_det(const char *dir, gp_plot_series *s, gp_error *err);
/* Release what s owns (s may be NULL); s is left empty. */
void gp_plot_series_free(gp_plot_series *s);

/* A response of `gearpi det -o DIR` of any dimension: for the plane models (header t,x,v)
 * one series as gp_plot_read_det; for a d-dimensional case (headers t,x1,x2,v1,v2, ...) one
 * series per coordinate pair (x_i, v_i) named alike, labelled "x1, v1" (at most max
 * series into s[]; *n gets their number). On error nothing is left in s. */
gp_status gp_plot_read_det_pairs(const char *dir, gp_plot_series *s, int max, int *n,
                                 gp_error *err);

/* History (x(t) above v(t)), phase plot or Poincare section (GP_PLOT_HISTORY, _PHASE,
 * _POINCARE) of series[0..n-1] (1 <= n <= GP_PLOT_MAX_INPUTS) overlaid. Times are shown
 * in periods when o->period > 0. Writes BASE.dat and BASE.gp. */
gp_status gp_plot_det(gp_plot_kind kind, const gp_plot_series *series, int n,
                      const gp_plot_opts *o, const char *base, gp_error *err);

/* Read a basin map written by `gearpi basin -o DIR` (map.csv, axes.csv, attractors.csv)
 * into b (free with gp_basin_free): nx, nv, x, v, map and the attractors' id, period,
 * point and fraction (count = fraction nx nv, rounded; t0 and period are 0: unknown). */
gp_status gp_plot_read_basin(const char *dir, gp_basin *b, gp_error *err);

/* Basin map (GP_PLOT_BASIN): each start state coloured by its attractor (grey: none),
 * each attractor's stroboscopic states marked "+" with its number. Writes BASE.dat and
 * BASE.gp. */
gp_status gp_plot_basin(const gp_basin *b, const gp_plot_opts *o, const char *base,
                        gp_error *err);

/* The random frequency response of a parameter sweep (sweep.h, a gearpi sweep file read
 * with gp_sweep_read_h5): three panels over the swept parameter (displacement mean +- RMS
 * over the deterministic branches' ranges swept up and down, RMS, region probabilities and
 * density peaks). Writes BASE.dat and BASE.gp (src/plot/sweep_plot.c). */
struct gp_sweep_data;
gp_status gp_plot_sweep(const struct gp_sweep_data *d, const gp_plot_opts *o, const char *base,
                        gp_error *err);

/* The bifurcation diagram over the largest Lyapunov exponent (bifurcation.h, src/plot/
 * bifurcation_plot.c): above, the stroboscopic displacements x(kT) of every attractor
 * against the swept parameter (key param), swept up and down in two colours; below, the
 * largest exponent per period of each, with the line 0 (chaos above it) and the values
 * where the response sticks (exponent -inf) marked at the foot. Writes BASE.dat, BASE.gp. */
struct gp_bifurcation;
gp_status gp_plot_bifurcation(const struct gp_bifurcation *b, const char *param,
                              const gp_plot_opts *o, const char *base, gp_error *err);

/* The convergence of a Lyapunov spectrum (lyapunov.h, src/plot/lyapunov_plot.c): the running
 * estimate of each exponent (per unit time, after each averaging period of r, which followed
 * first_period transient periods) against the periods on a logarithmic axis, with their
 * final values and their sum. Writes BASE.dat and BASE.gp. */
struct gp_lyap_result;
gp_status gp_plot_lyapunov(const struct gp_lyap_result *r, long first_period, const gp_plot_opts *o,
                           const char *base, gp_error *err);

/* Survival and first-passage figure (GP_PLOT_SURVIVAL, src/plot/survival.c) of n results
 * that all have an absorbing region: writes BASE.dat and BASE.gp. */
gp_status gp_plot_survival(const gp_result *const *results, int n, const gp_plot_opts *o,
                           const char *base, gp_error *err);

/* Run `program script` (program NULL: "gnuplot", looked up on PATH) in the script's
 * directory and wait for it. What gnuplot writes on stderr (warnings) is copied into
 * log (log_size bytes, NUL-terminated; log may be NULL). GP_ERR_IO if the program is
 * missing or fails (err holds its first message), or if it did not write `figure`
 * (a path as seen from the caller; NULL: not checked). */
gp_status gp_plot_run(const char *program, const char *script, const char *figure, char *log,
                      size_t log_size, gp_error *err);

GP_END_DECLS

#endif
