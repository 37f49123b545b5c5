/* A figure of several 1-D marginals, one panel per coordinate (the marginals of every
 * coordinate of a d-dimensional result), several inputs overlaid in each: path integration
 * as lines through its bin values, Monte Carlo as the histogram it is (gnuplot "histeps");
 * linear or logarithmic p axis. An input that lacks a panel's coordinate is left out of that
 * panel and keeps its colour in the others. */
#include <stdio.h>
#include <string.h>

#include "plot/plot_impl.h"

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

/* Panel pn: the inputs present in it, from the data set first_set on (marginal.c). */
static void write_panel(FILE *f, const gp_plot_panel *pn, int n, int first_set,
                        const gp_plot_opts *o0, const char *time0) {
    gp_plot_opts o = *o0;
    o.axis_x = pn->axis;
    gp_plot_marginal_curve c[GP_PLOT_MAX_INPUTS] = {{0}};
    int present = 0;
    for (int i = 0; i < n; i++)
        if (pn->results[i]) {
            c[present] = (gp_plot_marginal_curve){pn->results[i], pn->frames[i], pn->which[i],
                                                  i, first_set + present};
            present++;
        }
    gp_plot_marginal_panel(f, c, present, 'x', &o, pn->axis ? pn->axis : "", time0);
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
