/* Figures of the deterministic response (MODELS.md §4) from `gearpi det` outputs: time
 * histories x(t) above v(t), the phase plot v against x with the stroboscopic points,
 * and the Poincare section x(kT), v(kT); several responses overlaid (for example the
 * two coexisting periodic solutions of C3 at Omega = 0.75). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "plot/plot_impl.h"

static long write_block(FILE *f, long n, const double *t, const double *x, const double *v,
                        double after, double *t_lo, double *t_hi) {
    long kept = 0;
    if (isfinite(after))
        after -= 1e-12 * (1 + fabs(after)); /* t = kT computed as k T, after as a parsed kT */
    for (long i = 0; i < n; i++) {
        if (!(t[i] >= after))
            continue;
        fprintf(f, "%.12g %.12g %.12g\n", t[i], x[i], v[i]);
        if (t[i] < *t_lo)
            *t_lo = t[i];
        if (t[i] > *t_hi)
            *t_hi = t[i];
        kept++;
    }
    if (kept == 0)
        fputs("NaN NaN NaN\n", f); /* an empty data set still has its index */
    return kept;
}

static void plot_series(FILE *f, const gp_plot_series *series, int n, int index_offset,
                        const char *using, const char *style, int titled) {
    fputs("plot", f);
    for (int i = 0; i < n; i++) {
        fprintf(f, "%s data index %d using %s %s lc rgb '%s' ", i ? ", \\\n    " : "",
                2 * i + index_offset, using, style, gp_plot_colour(i));
        if (titled) {
            fputs("title ", f);
            gp_plot_put_string(f, series[i].label);
            fputs(" noenhanced", f);
        } else {
            fputs("notitle", f);
        }
    }
}

gp_status gp_plot_det(gp_plot_kind kind, const gp_plot_series *series, int n,
                      const gp_plot_opts *o, const char *base, gp_error *err) {
    if (kind != GP_PLOT_HISTORY && kind != GP_PLOT_PHASE && kind != GP_PLOT_POINCARE)
        return gp_error_set(err, GP_ERR_INVALID, "plot: kind '%s' is not a deterministic figure",
                            gp_plot_kind_name(kind) ? gp_plot_kind_name(kind) : "?");
    if (n < 1 || n > GP_PLOT_MAX_INPUTS || !series)
        return gp_error_set(err, GP_ERR_INVALID, "plot: 1 to %d responses in a figure (got %d)",
                            GP_PLOT_MAX_INPUTS, n);
    long total_h = 0, total_s = 0;
    for (int i = 0; i < n; i++) {
        total_h += series[i].n;
        total_s += series[i].n_section;
    }
    if (kind == GP_PLOT_POINCARE ? total_s == 0 : total_h == 0)
        return gp_error_set(err, GP_ERR_INVALID, "plot: no %s to draw",
                            kind == GP_PLOT_POINCARE ? "Poincare states (poincare.csv)"
                                                     : "time history (history.csv)");
    double period = o->period > 0 ? o->period : series[0].period;
    gp_plot_file data, script;
    gp_status st = gp_plot_files_open(&data, &script, base, err);
    if (st != GP_OK)
        return st;

    FILE *d = data.f;
    fputs("# gearpi plot: deterministic response (gearpi det)\n", d);
    for (int i = 0; i < n; i++)
        fprintf(d, "# data set %d: %s, time history, columns t x v\n"
                   "# data set %d: the same, Poincare states at t = kT, columns t x v\n",
                2 * i, series[i].label, 2 * i + 1);
    double h_lo = INFINITY, h_hi = -INFINITY, s_lo = INFINITY, s_hi = -INFINITY;
    long kept_h = 0, kept_s = 0;
    for (int i = 0; i < n; i++) {
        if (i > 0)
            fputs("\n\n", d);
        kept_h += write_block(d, series[i].n, series[i].t, series[i].x, series[i].v, o->after,
                              &h_lo, &h_hi);
        fputs("\n\n", d);
        kept_s += write_block(d, series[i].n_section, series[i].section_t, series[i].section_x,
                              series[i].section_v, o->after, &s_lo, &s_hi);
    }
    if (kind == GP_PLOT_POINCARE ? kept_s == 0 : kept_h == 0) {
        gp_plot_file_abandon(&data);
        gp_plot_file_abandon(&script);
        return gp_error_set(err, GP_ERR_INVALID, "plot: nothing to draw after t = %g", o->after);
    }

    FILE *f = script.f;
    char a[64], b[64], what[512], title[1024];
    double lo = kind == GP_PLOT_POINCARE ? s_lo : h_lo, hi = kind == GP_PLOT_POINCARE ? s_hi : h_hi;
    gp_plot_time_text(a, sizeof a, lo, period);
    gp_plot_time_text(b, sizeof b, hi, period);
    const char *noun = kind == GP_PLOT_HISTORY ? "deterministic response"
                       : kind == GP_PLOT_PHASE ? "deterministic response, phase plot"
                                               : "Poincare section";
    if (kind == GP_PLOT_POINCARE)
        snprintf(what, sizeof what, "%s, %ld states t = kT from %s to %s", noun, kept_s, a, b);
    else
        snprintf(what, sizeof what, "%s, t = %s ... %s", noun, a, b);
    gp_plot_title(title, sizeof title, o, what);
    int titled = n > 1;
    gp_plot_script_head(f, noun, o, base, kind == GP_PLOT_HISTORY ? 1000 : 760,
                        kind == GP_PLOT_HISTORY ? 760 : 680);
    fputs("set tics out\nset grid lc rgb '#cccccc' lw 0.5 dt 3\n"
          "set key top right samplen 2.5 opaque\n",
          f);
    if (kind == GP_PLOT_HISTORY) {
        const char *tx = period > 0 ? "($1/T)" : "1";
        if (period > 0)
            fprintf(f, "T = %.12g  # period of the excitation\n", period);
        fputs("set autoscale xfix\nset multiplot layout 2,1 title ", f);
        gp_plot_put_string(f, title);
        fprintf(f, " noenhanced font ',14'\nset xlabel '%s'\n",
                period > 0 ? "{/:Italic t}/{/:Italic T}" : "{/:Italic t}");
        char using[64];
        snprintf(using, sizeof using, "%s:2", tx);
        fputs("set ylabel '{/:Italic x}'\n", f);
        plot_series(f, series, n, 0, using, "with lines lw 1.5", titled);
        snprintf(using, sizeof using, "%s:3", tx);
        fputs("\nset ylabel '{/:Italic v}'\n", f);
        plot_series(f, series, n, 0, using, "with lines lw 1.5", titled);
        fputs("\nunset multiplot\n", f);
    } else if (kind == GP_PLOT_PHASE) {
        fputs("set title ", f);
        gp_plot_put_string(f, title);
        fputs(" noenhanced\nset xlabel '{/:Italic x}'\nset ylabel '{/:Italic v}'\n", f);
        plot_series(f, series, n, 0, "2:3", "with lines lw 1.2", titled);
        if (kept_s > 0) {
            for (int i = 0; i < n; i++)
                fprintf(f, ", \\\n    data index %d using 2:3 with points pt 7 ps 1.1 "
                           "lc rgb '%s' %s",
                        2 * i + 1, gp_plot_colour(i),
                        i == 0 ? "title 'states at t = kT'" : "notitle");
        }
        fputc('\n', f);
    } else {
        fputs("set title ", f);
        gp_plot_put_string(f, title);
        fputs(" noenhanced\nset xlabel '{/:Italic x}({/:Italic kT})'\n"
              "set ylabel '{/:Italic v}({/:Italic kT})'\n",
              f);
        plot_series(f, series, n, 1, "2:3",
                    kept_s > 3000 ? "with points pt 7 ps 0.2" : kept_s > 200 ? "with points pt 7 ps 0.35"
                                                               : "with points pt 7 ps 1",
                    titled);
        fputc('\n', f);
    }
    return gp_plot_files_commit(&data, &script, err);
}
