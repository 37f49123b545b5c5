/* A figure of several 1-D marginals, one panel per coordinate (the marginals of every
 * coordinate of a d-dimensional result), several inputs overlaid in each: path integration
 * as lines through its bin values, Monte Carlo as the histogram it is (gnuplot "histeps");
 * linear or logarithmic p axis. An input that lacks a panel's coordinate is left out of that
 * panel and keeps its colour in the others. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "plot/plot_impl.h"

#define LOG_RANGE 1e-10 /* on a log axis, down to this fraction of the largest value at most */
#define MAX_PANELS 16

static const double *values(const gp_plot_panel *p, int i, int *m, const gp_display **d) {
    const gp_result *r = p->results[i];
    const gp_frame *fr = &r->frames[p->frames[i]];
    *d = &r->display;
    *m = p->which[i] ? r->display.nv : r->display.nx;
    return p->which[i] ? fr->marginal_v : fr->marginal_x;
}

static double centre(const gp_display *d, int which, int k) {
    return which ? gp_display_v(d, k) : gp_display_x(d, k);
}

static gp_status check(const gp_plot_panel *panels, int n_panels, int n, gp_error *err) {
    if (!panels || n_panels < 1 || n_panels > MAX_PANELS || n < 1 || n > GP_PLOT_MAX_INPUTS)
        return gp_error_set(err, GP_ERR_INVALID,
                            "plot: 1 to %d panels of 1 to %d inputs (got %d of %d)", MAX_PANELS,
                            GP_PLOT_MAX_INPUTS, n_panels, n);
    for (int k = 0; k < n_panels; k++) {
        int any = 0;
        for (int i = 0; i < n; i++) {
            const gp_result *r = panels[k].results[i];
            if (!r)
                continue;
            int f = panels[k].frames[i];
            if (f < 0 || f >= r->n_frames || !r->frames[f].marginal_x || !r->frames[f].marginal_v)
                return gp_error_set(err, GP_ERR_INVALID,
                                    "plot: panel %d: input %d has no marginals at output %d",
                                    k + 1, i + 1, f);
            any = 1;
        }
        if (!any)
            return gp_error_set(err, GP_ERR_INVALID, "plot: panel %d (%s) has no input", k + 1,
                                panels[k].axis ? panels[k].axis : "?");
    }
    return GP_OK;
}

static const gp_result *first_input(const gp_plot_panel *panels, int n_panels, int n, int *frame,
                                    int *at) {
    for (int i = 0; i < n; i++)
        for (int k = 0; k < n_panels; k++)
            if (panels[k].results[i]) {
                *frame = panels[k].frames[i];
                *at = i;
                return panels[k].results[i];
            }
    return NULL;
}

static void write_data(FILE *f, const gp_plot_panel *panels, int n_panels, int n,
                       const gp_plot_opts *o) {
    fputs("# gearpi plot: 1-D marginal densities on the bins (bin centres), one data set per\n"
          "# panel and input present in it:\n",
          f);
    int set = 0;
    for (int k = 0; k < n_panels; k++)
        for (int i = 0; i < n; i++) {
            const gp_result *r = panels[k].results[i];
            if (!r)
                continue;
            char label[160], tt[64];
            gp_plot_input_label(o, i, r, label, sizeof label);
            gp_plot_time_text(tt, sizeof tt, r->frames[panels[k].frames[i]].t, r->period);
            fprintf(f, "# data set %d (gnuplot index %d): p(%s) of %s at t = %s, columns %s p\n",
                    set, set, panels[k].axis ? panels[k].axis : "?", label, tt,
                    panels[k].axis ? panels[k].axis : "?");
            set++;
        }
    set = 0;
    for (int k = 0; k < n_panels; k++)
        for (int i = 0; i < n; i++) {
            if (!panels[k].results[i])
                continue;
            if (set++)
                fputs("\n\n", f);
            int m;
            const gp_display *d;
            const double *p = values(&panels[k], i, &m, &d);
            for (int j = 0; j < m; j++)
                fprintf(f, "%.10g %.10g\n", centre(d, panels[k].which[i], j), p[j]);
        }
}

static void write_panel(FILE *f, const gp_plot_panel *pn, int n, int first_set,
                        const gp_plot_opts *o0, const char *time0) {
    gp_plot_opts o = *o0;
    o.axis_x = pn->axis;
    double max = 0, min = 0, min_positive = INFINITY, lo = INFINITY, hi = -INFINITY;
    int present = 0;
    for (int i = 0; i < n; i++) {
        if (!pn->results[i])
            continue;
        present++;
        int m;
        const gp_display *d;
        const double *p = values(pn, i, &m, &d);
        for (int j = 0; j < m; j++) {
            if (!isfinite(p[j]))
                continue;
            max = p[j] > max ? p[j] : max;
            min = p[j] < min ? p[j] : min;
            if (p[j] > 0 && p[j] < min_positive)
                min_positive = p[j];
        }
        double a = pn->which[i] ? d->v_lo : d->x_lo, b = pn->which[i] ? d->v_hi : d->x_hi;
        lo = a < lo ? a : lo;
        hi = b > hi ? b : hi;
    }
    fprintf(f, "\nset xrange [%.10g:%.10g]\n", lo, hi);
    fprintf(f, "set xlabel '%s'\nset ylabel '%s'\n", gp_plot_axis_label(&o, 'x').s,
            gp_plot_axis_label(&o, 'X').s);
    double top = max > 0 ? max : 1;
    if (o.log_scale) {
        double bottom = min_positive;
        if (!(bottom >= LOG_RANGE * top))
            bottom = LOG_RANGE * top;
        bottom = pow(10, floor(log10(bottom)));
        fprintf(f, "set logscale y\nset format y '10^{%%L}'\nset yrange [%.6g:%.6g]\n", bottom,
                100 * pow(10, ceil(log10(top * 1.05))));
    } else {
        double room = 1.12 + 0.07 * (present < 4 ? present : 4);
        fprintf(f, "unset logscale y\nset format y '%%g'\nset yrange [%.10g:%.10g]\n",
                min < 0 ? 1.05 * min : 0.0, room * top);
    }
    fputs("set title ", f);
    gp_plot_put_string(f, pn->axis ? pn->axis : "");
    fputs(" noenhanced\nplot", f);
    const char *yexpr = o.log_scale ? "($2 > 0 ? $2 : NaN)" : "2";
    int set = first_set, drawn = 0;
    for (int i = 0; i < n; i++) {
        const gp_result *r = pn->results[i];
        if (!r)
            continue;
        char label[256], tt[64];
        gp_plot_input_label(&o, i, r, label, sizeof label);
        gp_plot_time_text(tt, sizeof tt, r->frames[pn->frames[i]].t, r->period);
        if (strcmp(tt, time0)) {
            size_t m = strlen(label);
            snprintf(label + m, sizeof label - m, ", t = %s", tt);
        }
        fprintf(f, "%s data index %d using 1:%s ", drawn++ ? ", \\\n    " : "", set++, yexpr);
        if (!strcmp(r->method, "mc"))
            fprintf(f, "with histeps lw 1.5 lc rgb '%s' title ", gp_plot_colour(i));
        else
            fprintf(f, "with lines lw 2.5 lc rgb '%s' title ", gp_plot_colour(i));
        gp_plot_put_string(f, label);
        fputs(" noenhanced", f);
    }
    fputc('\n', f);
}

gp_status gp_plot_marginal_panels(const gp_plot_panel *panels, int n_panels, int n,
                                  const gp_plot_opts *o, const char *base, gp_error *err) {
    gp_status st = check(panels, n_panels, n, err);
    if (st != GP_OK)
        return st;
    gp_plot_file data, script;
    st = gp_plot_files_open(&data, &script, base, err);
    if (st != GP_OK)
        return st;
    write_data(data.f, panels, n_panels, n, o);

    FILE *f = script.f;
    int frame0 = 0, at = 0;
    const gp_result *r0 = first_input(panels, n_panels, n, &frame0, &at);
    char tt[64], label[160], what[512], title[1024];
    gp_plot_time_text(tt, sizeof tt, r0->frames[frame0].t, r0->period);
    if (n == 1) {
        gp_plot_input_label(o, at, r0, label, sizeof label);
        snprintf(what, sizeof what, "marginal densities, %s, t = %s", label, tt);
    } else {
        snprintf(what, sizeof what, "marginal densities at t = %s", tt);
    }
    gp_plot_title(title, sizeof title, o, what);
    /* up to 3 panels in a row; 4 as 2 x 2 */
    int cols = n_panels <= 3 ? n_panels : n_panels == 4 ? 2 : 3;
    int rows = (n_panels + cols - 1) / cols;
    gp_plot_script_head(f, "1-D marginal densities, one panel per coordinate", o, base,
                        cols * 640 + 120, rows * 500 + 60);
    fputs("set key top right samplen 2.5\nset tics out\n"
          "set grid lc rgb '#cccccc' lw 0.5 dt 3\nset mxtics\n",
          f);
    fprintf(f, "set multiplot layout %d,%d title ", rows, cols);
    gp_plot_put_string(f, title);
    fputs(" noenhanced font ',14'\n", f);
    int set = 0;
    for (int k = 0; k < n_panels; k++) {
        write_panel(f, &panels[k], n, set, o, tt);
        for (int i = 0; i < n; i++)
            set += panels[k].results[i] != NULL;
    }
    fputs("unset multiplot\n", f);
    return gp_plot_files_commit(&data, &script, err);
}
