/* Figures of the joint density p(x, v) at one output time: a heat map (gnuplot
 * "with image", one pixel per display bin) with contour lines (gnuplot's contouring
 * written to a datablock with "set table") and the deterministic states marked "+",
 * or a pm3d surface. One or two results (PI beside MC) on one colour scale. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "plot/plot_impl.h"

/* Colour scale: white at zero through blues and purple to red and yellow at the
 * largest density, so that both the low tails and the peaks stand out and a black
 * "+" with a white rim is visible on every colour. */
static const char palette[] = "set palette defined (0 '#ffffff', 0.06 '#deebf7', 0.2 '#9ecae1', "
                              "0.38 '#4292c6', 0.55 '#2b4a9e', 0.7 '#6a3d9a', 0.83 '#c2185b', "
                              "0.93 '#f46d43', 1 '#fee08b')\n";

#define N_LINEAR_LEVELS 5
static const double linear_levels[N_LINEAR_LEVELS] = {0.1, 0.3, 0.5, 0.7, 0.9};
/* colour by log10 p over this many decades below the largest density */
#define LOG_DECADES 6

static gp_status check_inputs(gp_plot_kind kind, const gp_result *const *results,
                              const int *frames, int n, const gp_plot_mark *marks, int n_marks,
                              gp_error *err) {
    if (kind != GP_PLOT_MAP && kind != GP_PLOT_SURFACE)
        return gp_error_set(err, GP_ERR_INVALID, "plot: kind '%s' is not a joint density",
                            gp_plot_kind_name(kind) ? gp_plot_kind_name(kind) : "?");
    if (n < 1 || n > 2 || !results || !frames)
        return gp_error_set(err, GP_ERR_INVALID,
                            "plot: a density figure shows one or two results (got %d)", n);
    if (n_marks < 0 || n_marks > GP_PLOT_MAX_MARKS || (n_marks > 0 && !marks))
        return gp_error_set(err, GP_ERR_INVALID, "plot: %d marks (at most %d)", n_marks,
                            GP_PLOT_MAX_MARKS);
    for (int i = 0; i < n; i++) {
        const gp_result *r = results[i];
        if (!r || frames[i] < 0 || frames[i] >= r->n_frames)
            return gp_error_set(err, GP_ERR_INVALID, "plot: result %d has no output %d", i + 1,
                                frames[i]);
        if (r->display.nx < 2 || r->display.nv < 2 || !r->frames[frames[i]].joint)
            return gp_error_set(err, GP_ERR_INVALID,
                                "plot: result %d has no joint density of at least 2 x 2 bins",
                                i + 1);
    }
    for (int k = 0; k < n_marks; k++)
        if (!isfinite(marks[k].x) || !isfinite(marks[k].v))
            return gp_error_set(err, GP_ERR_INVALID, "plot: mark %d is not finite", k + 1);
    return GP_OK;
}

/* Largest finite density of the figure (1 if there is none above zero). */
static double largest(const gp_result *const *results, const int *frames, int n) {
    double pmax = 0;
    for (int i = 0; i < n; i++) {
        const gp_display *d = &results[i]->display;
        const double *p = results[i]->frames[frames[i]].joint;
        for (long j = 0; j < (long)d->nx * d->nv; j++)
            if (isfinite(p[j]) && p[j] > pmax)
                pmax = p[j];
    }
    return pmax > 0 ? pmax : 1.0;
}

static void write_data(FILE *f, const gp_result *const *results, const int *frames, int n,
                       const gp_plot_mark *marks, int n_marks, const gp_plot_opts *o) {
    fprintf(f, "# gearpi plot: joint density p(x, v) on the display grid (bin centres).\n");
    for (int i = 0; i < n; i++) {
        const gp_result *r = results[i];
        char label[160], tt[64];
        gp_plot_input_label(o, i, r, label, sizeof label);
        gp_plot_time_text(tt, sizeof tt, r->frames[frames[i]].t, r->period);
        fprintf(f, "# data set %d (gnuplot index %d): %s at t = %s (%.10g), %d x %d bins;\n"
                   "#   columns x v p, one block per v (x fastest)\n",
                i, i, label, tt, r->frames[frames[i]].t, r->display.nx, r->display.nv);
    }
    if (n_marks > 0)
        fprintf(f, "# data set %d (gnuplot index %d): marks, columns x v (%s)\n", n, n,
                o->mark_label ? o->mark_label : "deterministic state");
    for (int i = 0; i < n; i++) {
        const gp_result *r = results[i];
        const gp_display *d = &r->display;
        const double *p = r->frames[frames[i]].joint;
        if (i > 0)
            fputs("\n\n", f);
        for (int iv = 0; iv < d->nv; iv++) {
            double v = gp_display_v(d, iv);
            for (int ix = 0; ix < d->nx; ix++)
                fprintf(f, "%.10g %.10g %.10g\n", gp_display_x(d, ix), v,
                        p[(long)iv * d->nx + ix]);
            fputc('\n', f);
        }
    }
    if (n_marks > 0) {
        fputs("\n\n", f);
        for (int k = 0; k < n_marks; k++)
            fprintf(f, "%.12g %.12g\n", marks[k].x, marks[k].v);
    }
}

/* The "using" expression of the colour value. */
static const char *value_expr(const gp_plot_opts *o) {
    return o->log_scale ? "($3 > 0 ? log10($3) : NaN)" : "3";
}

static void write_scale(FILE *f, const gp_plot_opts *o, double pmax) {
    fprintf(f, "pmax = %.10g  # largest density in the figure\n", pmax);
    fputs(palette, f);
    if (o->log_scale) {
        fprintf(f, "lmax = log10(pmax); lmin = lmax - %d\n", LOG_DECADES);
        fprintf(f, "set cbrange [lmin:lmax]\nset cblabel 'log_{10} %s'\n",
                gp_plot_axis_label(o, 'J').s);
    } else {
        fprintf(f, "set cbrange [0:pmax]  # negative values (interpolation undershoot) show as "
                   "0\nset cblabel '%s'\n",
                gp_plot_axis_label(o, 'J').s);
    }
}

/* Contour lines of data set i into the datablock $contour<i>. */
static void write_contours(FILE *f, const gp_plot_opts *o, int i) {
    fputs("set contour base\nunset surface\nset view map\n", f);
    if (o->log_scale) {
        fputs("set cntrparam levels discrete ", f);
        for (int k = 1; k < LOG_DECADES; k++)
            fprintf(f, "%slmax - %d", k > 1 ? ", " : "", k);
        fprintf(f, "\nset table $contour%d\n"
                   "splot data index %d using 1:2:($3 > 10**lmin ? log10($3) : lmin) "
                   "with lines notitle\n",
                i, i);
    } else {
        fputs("set cntrparam levels discrete ", f);
        for (int k = 0; k < N_LINEAR_LEVELS; k++)
            fprintf(f, "%s%g * pmax", k ? ", " : "", linear_levels[k]);
        fprintf(f, "\nset table $contour%d\nsplot data index %d using 1:2:3 with lines notitle\n",
                i, i);
    }
    fputs("unset table\nunset contour\nset surface\n", f);
}

static void contour_title(char *buf, size_t n, const gp_plot_opts *o) {
    if (o->log_scale) {
        snprintf(buf, n, "contours: 10^{-1} ... 10^{-%d} of max p", LOG_DECADES - 1);
    } else {
        int m = snprintf(buf, n, "contours: ");
        for (int k = 0; k < N_LINEAR_LEVELS && m > 0 && (size_t)m < n; k++)
            m += snprintf(buf + m, n - (size_t)m, "%s%g", k ? ", " : "", linear_levels[k]);
        if (m > 0 && (size_t)m < n)
            snprintf(buf + m, n - (size_t)m, " of max p");
    }
}

/* The marks: on a map a black "+" with a white rim (visible on every colour of the
 * palette); on a surface (ztop non-NULL) a vertical line from the base plane up to
 * ztop with the "+" on top. */
static void write_marks_plot(FILE *f, const gp_plot_opts *o, int index, const char *zbase,
                             const char *ztop) {
    const char *label = o->mark_label ? o->mark_label : "deterministic state";
    if (ztop) {
        fprintf(f, ", \\\n      data index %d using 1:2:(%s):(0):(0):(%s - %s) with vectors "
                   "nohead lw 2.5 lc rgb 'black' notitle",
                index, zbase, ztop, zbase);
        fprintf(f, ", \\\n      data index %d using 1:2:(%s) with points pt 1 ps 3 lw 2.5 "
                   "lc rgb 'black' title ",
                index, ztop);
    } else {
        fprintf(f, ", \\\n      data index %d using 1:2 with points pt 1 ps 3.4 lw 6 "
                   "lc rgb 'white' notitle",
                index);
        fprintf(f, ", \\\n      data index %d using 1:2 with points pt 1 ps 3.2 lw 2.5 "
                   "lc rgb 'black' title ",
                index);
    }
    gp_plot_put_string(f, label);
    fputs(" noenhanced", f);
}

static void write_map_script(FILE *f, const gp_result *const *results, const int *frames, int n,
                             int n_marks, const gp_plot_opts *o, const char *base, double pmax) {
    const gp_result *r0 = results[0];
    char tt[64], label[160], what[512], title[1024], ctitle[128];
    gp_plot_time_text(tt, sizeof tt, r0->frames[frames[0]].t, r0->period);
    gp_plot_input_label(o, 0, r0, label, sizeof label);
    if (n == 1)
        snprintf(what, sizeof what, "joint density, %s, t = %s", label, tt);
    else
        snprintf(what, sizeof what, "joint density at t = %s", tt);
    gp_plot_title(title, sizeof title, o, what);
    gp_plot_script_head(f, "joint density p(x, v): heat map with contours and marks", o, base,
                        n == 1 ? 820 : 1500, 720);
    write_scale(f, o, pmax);
    for (int i = 0; i < n; i++)
        write_contours(f, o, i);
    fprintf(f, "set xlabel '%s'\nset ylabel '%s'\n", gp_plot_axis_label(o, 'x').s,
            gp_plot_axis_label(o, 'v').s);
    fputs("set bmargin at screen 0.16\n"
          "set tics out\nset grid front lc rgb '#bbbbbb' lw 0.5 dt 3\n",
          f);
    contour_title(ctitle, sizeof ctitle, o);
    const char *key = "set key at screen 0.5,0.012 center bottom horizontal maxcols 2 width 1 "
                      "samplen 1.5\n";
    if (n == 2) {
        /* two panels of equal size on one colour scale: the colour box only on the right,
         * the legend once */
        fputs("set multiplot title ", f);
        gp_plot_put_string(f, title);
        fputs(" noenhanced font ',14'\nset tmargin at screen 0.9\n", f);
    } else {
        fputs(key, f);
    }
    for (int i = 0; i < n; i++) {
        const gp_result *r = results[i];
        const gp_display *d = &r->display;
        if (n == 2)
            fprintf(f, "set lmargin at screen %.3f\nset rmargin at screen %.3f\n%s%s",
                    0.055 + 0.46 * i, 0.415 + 0.46 * i, i == 0 ? "unset colorbox\n" : "set colorbox\n",
                    i == 0 ? "unset key\n" : key);
        fprintf(f, "set xrange [%.10g:%.10g]\nset yrange [%.10g:%.10g]\n", d->x_lo, d->x_hi,
                d->v_lo, d->v_hi);
        fputs("set title ", f);
        if (n == 1) {
            gp_plot_put_string(f, title);
        } else {
            char panel[256], pt[64];
            gp_plot_input_label(o, i, r, label, sizeof label);
            gp_plot_time_text(pt, sizeof pt, r->frames[frames[i]].t, r->period);
            if (strcmp(pt, tt))
                snprintf(panel, sizeof panel, "%s, t = %s", label, pt);
            else
                snprintf(panel, sizeof panel, "%s", label);
            gp_plot_put_string(f, panel);
        }
        fputs(" noenhanced\n", f);
        fprintf(f, "plot data index %d using 1:2:%s with image notitle", i, value_expr(o));
        fprintf(f, ", \\\n      $contour%d using 1:2 with lines lc rgb '#202020' lw 0.8 title ",
                i);
        gp_plot_put_string(f, ctitle);
        if (n_marks > 0)
            write_marks_plot(f, o, n, NULL, NULL);
        fputc('\n', f);
    }
    if (n == 2)
        fputs("unset multiplot\n", f);
}

static void write_surface_script(FILE *f, const gp_result *const *results, const int *frames,
                                 int n, int n_marks, const gp_plot_opts *o, const char *base,
                                 double pmax) {
    const gp_result *r0 = results[0];
    char tt[64], label[160], what[512], title[1024];
    gp_plot_time_text(tt, sizeof tt, r0->frames[frames[0]].t, r0->period);
    gp_plot_input_label(o, 0, r0, label, sizeof label);
    if (n == 1)
        snprintf(what, sizeof what, "joint density, %s, t = %s", label, tt);
    else
        snprintf(what, sizeof what, "joint density at t = %s", tt);
    gp_plot_title(title, sizeof title, o, what);
    gp_plot_script_head(f, "joint density p(x, v) as a surface", o, base, n == 1 ? 900 : 1600,
                        720);
    write_scale(f, o, pmax);
    fputs("set view 58, 32\nset xyplane at 0\nset pm3d at s depthorder border lw 0.3 "
          "lc rgb '#00000030'\n",
          f);
    fprintf(f, "set xlabel '%s'\nset ylabel '%s'\n", gp_plot_axis_label(o, 'x').s,
            gp_plot_axis_label(o, 'v').s);
    fputs("set key top right samplen 2\n", f);
    const char *zunit = o->physical ? " (1/(µm m/s))" : "";
    if (o->log_scale)
        fprintf(f, "set zlabel 'log_{10} {/:Italic p}%s' rotate parallel\nset zrange [lmin:lmax]\n",
                zunit);
    else
        fprintf(f, "set zlabel '{/:Italic p}%s' rotate parallel\nset zrange [0:pmax]\n", zunit);
    if (n == 2) {
        fputs("set multiplot layout 1,2 title ", f);
        gp_plot_put_string(f, title);
        fputs(" noenhanced font ',14'\n", f);
    }
    for (int i = 0; i < n; i++) {
        const gp_display *d = &results[i]->display;
        fprintf(f, "set xrange [%.10g:%.10g]\nset yrange [%.10g:%.10g]\n", d->x_lo, d->x_hi,
                d->v_lo, d->v_hi);
        fputs("set title ", f);
        if (n == 1) {
            gp_plot_put_string(f, title);
        } else {
            gp_plot_input_label(o, i, results[i], label, sizeof label);
            gp_plot_put_string(f, label);
        }
        fputs(" noenhanced\n", f);
        if (o->log_scale)
            fprintf(f, "splot data index %d using 1:2:($3 > 10**lmin ? log10($3) : lmin) "
                       "with pm3d notitle",
                    i);
        else
            fprintf(f, "splot data index %d using 1:2:3 with pm3d notitle", i);
        if (n_marks > 0)
            write_marks_plot(f, o, n, o->log_scale ? "lmin" : "0", o->log_scale ? "lmax" : "pmax");
        fputc('\n', f);
    }
    if (n == 2)
        fputs("unset multiplot\n", f);
}

gp_status gp_plot_density(gp_plot_kind kind, const gp_result *const *results, const int *frames,
                          int n, const gp_plot_mark *marks, int n_marks, const gp_plot_opts *o,
                          const char *base, gp_error *err) {
    gp_status st = check_inputs(kind, results, frames, n, marks, n_marks, err);
    if (st != GP_OK)
        return st;
    gp_plot_file data, script;
    st = gp_plot_files_open(&data, &script, base, err);
    if (st != GP_OK)
        return st;
    double pmax = largest(results, frames, n);
    write_data(data.f, results, frames, n, marks, n_marks, o);
    if (kind == GP_PLOT_MAP)
        write_map_script(script.f, results, frames, n, n_marks, o, base, pmax);
    else
        write_surface_script(script.f, results, frames, n, n_marks, o, base, pmax);
    return gp_plot_files_commit(&data, &script, err);
}
