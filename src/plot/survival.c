/* The first-passage figure of results with an absorbing region (reliability.absorb): the
 * survival probability S(t) above the first-passage-time density f(t) (the absorbed
 * probability per unit time, each value the mean over the interval ending at t), time in
 * periods, several results overlaid (PI as lines, MC as steps with its standard errors as
 * error bars on S). Data BASE.dat: one gnuplot data set per result, columns t/T, S, f and,
 * for Monte Carlo, their standard errors. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gearpi/reliability.h"
#include "plot/plot_impl.h"

static int has_se(const gp_result *r) { return r->survival_se && r->first_passage_se; }

static gp_status check_inputs(const gp_result *const *results, int n, gp_error *err) {
    if (n < 1 || n > GP_PLOT_MAX_INPUTS || !results)
        return gp_error_set(err, GP_ERR_INVALID,
                            "plot: 1 to %d results in a survival figure (got %d)",
                            GP_PLOT_MAX_INPUTS, n);
    for (int i = 0; i < n; i++) {
        const gp_result *r = results[i];
        if (!r || !r->absorb.active || r->n_survival < 1 || !r->survival_t || !r->survival ||
            !r->first_passage)
            return gp_error_set(err, GP_ERR_INVALID,
                                "plot: result %d has no survival (a run with reliability.absorb "
                                "has one)",
                                i + 1);
    }
    return GP_OK;
}

static void write_data(FILE *f, const gp_result *const *results, int n, const gp_plot_opts *o) {
    fputs("# gearpi plot: survival S and first-passage-time density f (per unit time).\n", f);
    for (int i = 0; i < n; i++) {
        const gp_result *r = results[i];
        char label[160], region[64];
        gp_plot_input_label(o, i, r, label, sizeof label);
        gp_absorb_format(&r->absorb, region, sizeof region);
        fprintf(f, "# data set %d: %s, absorbing %s, columns t/T S f%s\n", i, label, region,
                has_se(r) ? " S_se f_se" : "");
    }
    for (int i = 0; i < n; i++) {
        const gp_result *r = results[i];
        double T = r->period > 0 ? r->period : 1.0;
        if (i > 0)
            fputs("\n\n", f);
        for (int k = 0; k < r->n_survival; k++) {
            fprintf(f, "%.10g %.10g %.10g", r->survival_t[k] / T, r->survival[k],
                    r->first_passage[k]);
            if (has_se(r))
                fprintf(f, " %.6g %.6g", r->survival_se[k], r->first_passage_se[k]);
            fputc('\n', f);
        }
    }
}

static void write_panel(FILE *f, const gp_result *const *results, int n, const gp_plot_opts *o,
                        int density) {
    double top = 0.0, bottom = 1.0;
    for (int i = 0; i < n; i++)
        for (int k = 0; k < results[i]->n_survival; k++) {
            double y = density ? results[i]->first_passage[k] : results[i]->survival[k];
            if (isfinite(y)) {
                top = fmax(top, y);
                bottom = fmin(bottom, y);
            }
        }
    fputs("set xlabel '{/:Italic t} / {/:Italic T}'\n", f);
    if (density) {
        fprintf(f, "set ylabel '%s'\nset title 'first-passage-time density (absorbed "
                   "probability per unit time)'\n",
                gp_plot_axis_label(o, 'f').s);
        fprintf(f, "set yrange [0:%.10g]\n", top > 0 ? 1.15 * top : 1.0);
    } else {
        fputs("set ylabel 'survival {/:Italic S}({/:Italic t})'\nset title 'survival "
              "probability (not absorbed, in the box)'\n",
              f);
        double span = top - bottom > 0 ? top - bottom : 0.1;
        fprintf(f, "set yrange [%.10g:%.10g]\n", fmax(0.0, bottom - 0.05 * span),
                top + 0.25 * span);
    }
    fputs("plot", f);
    for (int i = 0; i < n; i++) {
        const gp_result *r = results[i];
        char label[256];
        gp_plot_input_label(o, i, r, label, sizeof label);
        const char *sep = i ? ", \\\n    " : " ";
        int col = density ? 3 : 2;
        if (has_se(r)) {
            fprintf(f, "%sdata index %d using 1:%d with steps lw 1.5 lc rgb '%s' title ", sep, i,
                    col, gp_plot_colour(i));
            gp_plot_put_string(f, label);
            fprintf(f, " noenhanced, \\\n    data index %d using 1:%d:%d every %d with yerrorbars "
                       "pt 0 lc rgb '%s' notitle",
                    i, col, col + 2, r->n_survival > 40 ? r->n_survival / 40 : 1,
                    gp_plot_colour(i));
        } else {
            fprintf(f, "%sdata index %d using 1:%d with lines lw 2.5 lc rgb '%s' title ", sep, i,
                    col, gp_plot_colour(i));
            gp_plot_put_string(f, label);
            fputs(" noenhanced", f);
        }
    }
    fputc('\n', f);
}

gp_status gp_plot_survival(const gp_result *const *results, int n, const gp_plot_opts *o,
                           const char *base, gp_error *err) {
    gp_status st = check_inputs(results, n, err);
    if (st != GP_OK)
        return st;
    gp_plot_file data, script;
    st = gp_plot_files_open(&data, &script, base, err);
    if (st != GP_OK)
        return st;
    write_data(data.f, results, n, o);
    FILE *f = script.f;
    char region[64], what[512], title[1024], label[160];
    gp_absorb_format(&results[0]->absorb, region, sizeof region);
    if (n == 1) {
        gp_plot_input_label(o, 0, results[0], label, sizeof label);
        snprintf(what, sizeof what, "first passage into %s, %s", region, label);
    } else {
        snprintf(what, sizeof what, "first passage into %s", region);
    }
    gp_plot_title(title, sizeof title, o, what);
    gp_plot_script_head(f, "survival and first-passage-time density", o, base, 900, 900);
    fputs("set key top right samplen 2.5\nset tics out\n"
          "set grid lc rgb '#cccccc' lw 0.5 dt 3\nset mxtics\n"
          "set multiplot layout 2,1 title ",
          f);
    gp_plot_put_string(f, title);
    fputs(" noenhanced font ',14'\n", f);
    write_panel(f, results, n, o, 0);
    write_panel(f, results, n, o, 1);
    fputs("unset multiplot\n", f);
    return gp_plot_files_commit(&data, &script, err);
}
