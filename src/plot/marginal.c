/* Figures of the marginal densities p(x) and p(v) at one output time, several
 * results overlaid: path integration as lines through its display-bin values, Monte
 * Carlo as the histogram it is (gnuplot "histeps"); linear or logarithmic p axis
 * (for the tails). The panel itself, gp_plot_marginal_panel, serves marginal_panels.c
 * too. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "plot/plot_impl.h"

/* On a log axis the range goes down to this fraction of the largest value at most. */
#define LOG_RANGE 1e-10

static gp_status check_inputs(gp_plot_kind kind, const gp_result *const *results,
                              const int *frames, int n, gp_error *err) {
    if (kind != GP_PLOT_MARGINALS && kind != GP_PLOT_MARGINAL_X && kind != GP_PLOT_MARGINAL_V)
        return gp_error_set(err, GP_ERR_INVALID, "plot: kind '%s' is not a marginal density",
                            gp_plot_kind_name(kind) ? gp_plot_kind_name(kind) : "?");
    if (n < 1 || n > GP_PLOT_MAX_INPUTS || !results || !frames)
        return gp_error_set(err, GP_ERR_INVALID, "plot: 1 to %d results in a marginal figure (got %d)",
                            GP_PLOT_MAX_INPUTS, n);
    for (int i = 0; i < n; i++) {
        const gp_result *r = results[i];
        if (!r || frames[i] < 0 || frames[i] >= r->n_frames)
            return gp_error_set(err, GP_ERR_INVALID, "plot: result %d has no output %d", i + 1,
                                frames[i]);
        const gp_frame *fr = &r->frames[frames[i]];
        if (r->display.nx < 1 || r->display.nv < 1 || !fr->marginal_x || !fr->marginal_v)
            return gp_error_set(err, GP_ERR_INVALID, "plot: result %d has no marginal densities",
                                i + 1);
    }
    return GP_OK;
}

static int is_mc(const gp_result *r) { return !strcmp(r->method, "mc"); }

static void write_data(FILE *f, const gp_result *const *results, const int *frames, int n,
                       const gp_plot_opts *o) {
    fputs("# gearpi plot: marginal densities on the display bins (bin centres).\n", f);
    for (int i = 0; i < n; i++) {
        const gp_result *r = results[i];
        char label[160], tt[64];
        gp_plot_input_label(o, i, r, label, sizeof label);
        gp_plot_time_text(tt, sizeof tt, r->frames[frames[i]].t, r->period);
        const char *se = r->frames[frames[i]].marginal_x_se ? " p_se" : "";
        fprintf(f, "# data set %d (gnuplot index %d): %s at t = %s, columns x p%s\n", 2 * i, 2 * i,
                label, tt, se);
        fprintf(f, "# data set %d (gnuplot index %d): the same, columns v p%s\n", 2 * i + 1,
                2 * i + 1, se);
    }
    for (int i = 0; i < n; i++) {
        const gp_result *r = results[i];
        const gp_display *d = &r->display;
        const gp_frame *fr = &r->frames[frames[i]];
        for (int axis = 0; axis < 2; axis++) {
            if (i > 0 || axis > 0)
                fputs("\n\n", f);
            int m = axis ? d->nv : d->nx;
            const double *p = axis ? fr->marginal_v : fr->marginal_x;
            const double *se = axis ? fr->marginal_v_se : fr->marginal_x_se;
            for (int k = 0; k < m; k++) {
                double c = axis ? gp_display_v(d, k) : gp_display_x(d, k);
                if (se)
                    fprintf(f, "%.10g %.10g %.10g\n", c, p[k], se[k]);
                else
                    fprintf(f, "%.10g %.10g\n", c, p[k]);
            }
        }
    }
}

/* The density of curve c, its bin count and its box along the axis. */
static const double *curve_values(const gp_plot_marginal_curve *c, int *m, double *lo,
                                  double *hi) {
    const gp_display *d = &c->r->display;
    const gp_frame *fr = &c->r->frames[c->frame];
    *m = c->which ? d->nv : d->nx;
    *lo = c->which ? d->v_lo : d->x_lo;
    *hi = c->which ? d->v_hi : d->x_hi;
    return c->which ? fr->marginal_v : fr->marginal_x;
}

void gp_plot_marginal_panel(FILE *f, const gp_plot_marginal_curve *c, int n, char axis,
                            const gp_plot_opts *o, const char *title, const char *time0) {
    double max = 0, min = 0, min_positive = INFINITY, lo = INFINITY, hi = -INFINITY;
    for (int k = 0; k < n; k++) {
        int m;
        double a, b;
        const double *p = curve_values(&c[k], &m, &a, &b);
        for (int j = 0; j < m; j++) {
            if (!isfinite(p[j]))
                continue;
            max = p[j] > max ? p[j] : max;
            min = p[j] < min ? p[j] : min;
            if (p[j] > 0 && p[j] < min_positive)
                min_positive = p[j];
        }
        lo = a < lo ? a : lo;
        hi = b > hi ? b : hi;
    }
    fprintf(f, "\nset xrange [%.10g:%.10g]\n", lo, hi);
    fprintf(f, "set xlabel '%s'\nset ylabel '%s'\n", gp_plot_axis_label(o, axis).s,
            gp_plot_axis_label(o, axis == 'v' ? 'V' : 'X').s);
    double top = max > 0 ? max : 1;
    if (o->log_scale) {
        double bottom = min_positive;
        if (!(bottom >= LOG_RANGE * top))
            bottom = LOG_RANGE * top;
        bottom = pow(10, floor(log10(bottom)));
        /* two empty decades above the data hold the legend */
        fprintf(f, "set logscale y\nset format y '10^{%%L}'\nset yrange [%.6g:%.6g]\n", bottom,
                100 * pow(10, ceil(log10(top * 1.05))));
    } else {
        /* room above the data for the legend (up to 4 lines) */
        double room = 1.12 + 0.07 * (n < 4 ? n : 4);
        fprintf(f, "unset logscale y\nset format y '%%g'\nset yrange [%.10g:%.10g]\n",
                min < 0 ? 1.05 * min : 0.0, room * top);
    }
    fputs("set title ", f);
    gp_plot_put_string(f, title);
    fputs(" noenhanced\nplot", f);
    const char *yexpr = o->log_scale ? "($2 > 0 ? $2 : NaN)" : "2";
    for (int k = 0; k < n; k++) {
        const gp_result *r = c[k].r;
        char label[256], tt[64];
        gp_plot_input_label(o, c[k].input, r, label, sizeof label);
        gp_plot_time_text(tt, sizeof tt, r->frames[c[k].frame].t, r->period);
        if (strcmp(tt, time0)) {
            size_t m = strlen(label);
            snprintf(label + m, sizeof label - m, ", t = %s", tt);
        }
        fprintf(f, "%s data index %d using 1:%s ", k ? ", \\\n    " : "", c[k].set, yexpr);
        if (is_mc(r))
            fprintf(f, "with histeps lw 1.5 lc rgb '%s' title ", gp_plot_colour(c[k].input));
        else
            fprintf(f, "with lines lw 2.5 lc rgb '%s' title ", gp_plot_colour(c[k].input));
        gp_plot_put_string(f, label);
        fputs(" noenhanced", f);
    }
    fputc('\n', f);
}

/* The panel of axis 0 (x) or 1 (v) of all n results. */
static void write_panel(FILE *f, const gp_result *const *results, const int *frames, int n,
                        int axis, const gp_plot_opts *o, const char *panel_title,
                        const char *time0) {
    gp_plot_marginal_curve c[GP_PLOT_MAX_INPUTS] = {{0}};
    for (int i = 0; i < n; i++)
        c[i] = (gp_plot_marginal_curve){results[i], frames[i], axis, i, 2 * i + axis};
    gp_plot_marginal_panel(f, c, n, axis ? 'v' : 'x', o, panel_title, time0);
}

gp_status gp_plot_marginals(gp_plot_kind kind, const gp_result *const *results,
                            const int *frames, int n, const gp_plot_opts *o, const char *base,
                            gp_error *err) {
    gp_status st = check_inputs(kind, results, frames, n, err);
    if (st != GP_OK)
        return st;
    gp_plot_file data, script;
    st = gp_plot_files_open(&data, &script, base, err);
    if (st != GP_OK)
        return st;
    write_data(data.f, results, frames, n, o);

    FILE *f = script.f;
    const gp_result *r0 = results[0];
    char tt[64], label[160], what[512], title[1024];
    gp_plot_time_text(tt, sizeof tt, r0->frames[frames[0]].t, r0->period);
    const char *noun = kind == GP_PLOT_MARGINALS ? "marginal densities"
                       : kind == GP_PLOT_MARGINAL_X ? "marginal density of x"
                                                    : "marginal density of v";
    if (n == 1) {
        gp_plot_input_label(o, 0, r0, label, sizeof label);
        snprintf(what, sizeof what, "%s, %s, t = %s", noun, label, tt);
    } else {
        snprintf(what, sizeof what, "%s at t = %s", noun, tt);
    }
    gp_plot_title(title, sizeof title, o, what);
    int both = kind == GP_PLOT_MARGINALS;
    gp_plot_script_head(f, "marginal densities p(x) and p(v)", o, base, both ? 1400 : 820, 600);
    fputs("set key top right samplen 2.5\nset tics out\n"
          "set grid lc rgb '#cccccc' lw 0.5 dt 3\nset mxtics\n",
          f);
    if (both) {
        fputs("set multiplot layout 1,2 title ", f);
        gp_plot_put_string(f, title);
        fputs(" noenhanced font ',14'\n", f);
        write_panel(f, results, frames, n, 0, o, o->axis_x ? o->axis_x : "displacement", tt);
        write_panel(f, results, frames, n, 1, o, o->axis_v ? o->axis_v : "velocity", tt);
        fputs("unset multiplot\n", f);
    } else {
        write_panel(f, results, frames, n, kind == GP_PLOT_MARGINAL_V, o, title, tt);
    }
    return gp_plot_files_commit(&data, &script, err);
}
