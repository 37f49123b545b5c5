/* The figure of a sweep of a d-dimensional case (gearpi sweep, docs/SWEEP.md
 * "d-dimensional cases"), e.g. the two-stage train over its input speed: four panels over
 * the swept parameter, one colour per mesh: (a) the random mean of each mesh deflection x_i
 * with a band of +- its RMS, and the range [x_min, x_max] of the periodic solution of the
 * noise-free flow swept up (solid) and down (dashed); (b) the RMS of x_i about its mean
 * (total, and the random part sd_i dotted) against the periodic solutions' (up: filled,
 * down: open marks); (c) the RMS of the dynamic mesh forces, the same way; (d) the
 * probabilities of separation |x_i| <= 1 and of back contact x_i < -1 (log scale). The
 * first value of a second parameter only. Formatting only. */
#include <math.h>
#include <stdio.h>

#include "gearpi/sweep.h"
#include "plot/plot_impl.h"

static void put(FILE *f, double v) {
    if (isfinite(v))
        fprintf(f, " %.10g", v);
    else
        fputs(" NaN", f);
}

/* Branch 0 of one direction of the first row: the swept value, then per mesh x_min x_max
 * x_rms load_rms (a gap where it is not periodic or unsettled); the rows written. */
static long write_branches(FILE *f, const gp_sweep_data *d, const double *det) {
    const int n1 = d->spec.n_values[0];
    long kept = 0;
    int any = 0;
    for (int i1 = 0; d->det_done && d->det_done[0] && i1 < n1; i1++) {
        const double *r = det + (size_t)i1 * GP_SWEEP_MAX_BRANCHES * GP_SWEEP_DET_COUNT;
        double s = r[GP_SWEEP_DET_ND_STATUS];
        if (s != 1 && s != -1) {
            if (any)
                fputc('\n', f);
            any = 0;
            continue;
        }
        put(f, d->spec.values[0][i1]);
        for (int m = 0; m < GP_SWEEP_ND_MESHES; m++) {
            const double *c = r + GP_SWEEP_DET_ND_MESH + m * GP_SWEEP_DET_ND_PER_MESH;
            put(f, c[GP_SWEEP_DET_ND_X_MIN]);
            put(f, c[GP_SWEEP_DET_ND_X_MAX]);
            put(f, c[GP_SWEEP_DET_ND_X_RMS]);
            put(f, c[GP_SWEEP_DET_ND_LOAD_RMS]);
        }
        fputc('\n', f);
        any = 1;
        kept++;
    }
    if (!kept)
        fputs("NaN NaN NaN NaN NaN NaN NaN NaN NaN\n", f);
    return kept;
}

gp_status gp_plot_sweep_nd(const struct gp_sweep_data *d, const gp_plot_opts *o,
                           const char *base, gp_error *err) {
    const gp_sweep_spec *s = &d->spec;
    gp_plot_file data, script;
    gp_status st = gp_plot_files_open(&data, &script, base, err);
    if (st != GP_OK)
        return st;
    FILE *f = data.f;
    fprintf(f, "# gearpi plot: sweep of %s over %s (d-dimensional)\n# data set 0: the random "
               "response, columns %s, then per mesh i = 1, 2: rms_x_i sd_x_i rms_load_i "
               "p_separated_i p_back_i mean_x_i mean_x_i-rms_x_i mean_x_i+rms_x_i\n# data "
               "sets 1, 2: the periodic solution swept up, down: %s, then per mesh x_min x_max "
               "x_rms load_rms\n",
            d->case_name, s->param[0], s->param[0], s->param[0]);
    const int n1 = s->n_values[0];
    long kept = 0;
    for (int i1 = 0; i1 < n1; i1++) { /* the first row */
        if (!d->done[i1] || (d->status && d->status[i1] != GP_OK))
            continue;
        const double *r = d->record + (long)i1 * GP_SWEEP_REC_COUNT;
        put(f, s->values[0][i1]);
        for (int m = 0; m < GP_SWEEP_ND_MESHES; m++) {
            const double *c = r + GP_SWEEP_ND_MESH + m * GP_SWEEP_ND_PER_MESH;
            put(f, c[GP_SWEEP_ND_RMS_X]);
            put(f, c[GP_SWEEP_ND_SD_X]);
            put(f, c[GP_SWEEP_ND_RMS_LOAD]);
            put(f, c[GP_SWEEP_ND_P_SEPARATED] > 0 ? c[GP_SWEEP_ND_P_SEPARATED] : NAN);
            put(f, c[GP_SWEEP_ND_P_BACK] > 0 ? c[GP_SWEEP_ND_P_BACK] : NAN);
            put(f, c[GP_SWEEP_ND_MEAN_X]);
            put(f, c[GP_SWEEP_ND_MEAN_X] - c[GP_SWEEP_ND_RMS_X]);
            put(f, c[GP_SWEEP_ND_MEAN_X] + c[GP_SWEEP_ND_RMS_X]);
        }
        fputc('\n', f);
        kept++;
    }
    if (!kept)
        fputs("NaN NaN NaN NaN NaN NaN NaN NaN NaN NaN NaN NaN NaN NaN NaN NaN NaN\n", f);
    long n_det = 0;
    for (int dir = 0; dir < 2; dir++) { /* data sets 1 and 2: the branches up and down */
        fputs("\n\n", f);
        n_det += write_branches(f, d, dir ? d->det_down : d->det_up);
    }

    FILE *g = script.f;
    char what[512], title[1024], xl[256];
    snprintf(what, sizeof what, "random response of both meshes over %s", s->param[0]);
    gp_plot_title(title, sizeof title, o, what);
    gp_plot_sweep_axis_label(xl, sizeof xl, s->param[0]);
    gp_plot_script_head(g, "random response of a d-dimensional case (gearpi sweep)", o, base,
                        900, 1300);
    fputs("set tics out\nset grid lc rgb '#cccccc' lw 0.5 dt 3\n"
          "set key outside right top samplen 2.5 spacing 1.1 font ',10'\n"
          "set lmargin at screen 0.10\nset rmargin at screen 0.70\nset autoscale xfix\n"
          "set offsets graph 0.02, graph 0.02, 0, 0\n", g);
    fputs("set multiplot layout 4,1 title ", g);
    gp_plot_put_string(g, title);
    fputs(" noenhanced font ',14'\n", g);
    const char *unit = o->physical ? " (µm)" : "";
    /* random: mesh 1 columns 2..9, mesh 2 columns 10..17; branches: 2..5 and 6..9 */
    fprintf(g, "set ylabel 'deflection {/:Italic x}_i%s'\nunset xlabel\nset format x ''\n"
               "set title '(a) random mean ± RMS and the range of the periodic solution (up "
               "solid, down dashed)' font ',11'\nplot data index 0 using 1:8:9 with "
               "filledcurves fs transparent solid 0.2 noborder lc rgb '#1f77b4' title "
               "'mesh 1: mean ± RMS', data index 0 using 1:7 with linespoints pt 7 ps 0.5 lw 2 "
               "lc rgb '#1f77b4' notitle, data index 0 using 1:16:17 with filledcurves fs "
               "transparent solid 0.2 noborder lc rgb '#d62728' title 'mesh 2: mean ± RMS', "
               "data index 0 using 1:15 with linespoints pt 5 ps 0.5 lw 2 lc rgb '#d62728' "
               "notitle, data index 1 using 1:2 with lines lw 1.2 lc rgb '#0b3c5d' title "
               "'periodic, up: min, max', data index 1 using 1:3 with lines lw 1.2 lc rgb "
               "'#0b3c5d' notitle, data index 1 using 1:6 with lines lw 1.2 lc rgb '#7f1416' "
               "notitle, data index 1 using 1:7 with lines lw 1.2 lc rgb '#7f1416' notitle, "
               "data index 2 using 1:2 with lines lw 1.2 dt 2 lc rgb '#0b3c5d' title "
               "'periodic, down', data index 2 using 1:3 with lines lw 1.2 dt 2 lc rgb "
               "'#0b3c5d' notitle, data index 2 using 1:6 with lines lw 1.2 dt 2 lc rgb "
               "'#7f1416' notitle, data index 2 using 1:7 with lines lw 1.2 dt 2 lc rgb "
               "'#7f1416' notitle\n", unit);
    fprintf(g, "set ylabel 'RMS of {/:Italic x}_i%s'\n"
               "set title '(b) RMS of the mesh deflections about their means: random (total; "
               "random part dotted) and periodic' font ',11'\nplot data index 0 using 1:2 with "
               "linespoints pt 7 ps 0.5 lw 2 lc rgb '#1f77b4' title 'mesh 1', data index 0 "
               "using 1:3 with lines lw 1.2 dt 3 lc rgb '#1f77b4' notitle, data index 0 using "
               "1:10 with linespoints pt 5 ps 0.5 lw 2 dt 2 lc rgb '#d62728' title 'mesh 2', "
               "data index 0 using 1:11 with lines lw 1.2 dt 3 lc rgb '#d62728' notitle, data "
               "index 1 using 1:4 with points pt 7 ps 0.8 lc rgb '#0b3c5d' title 'periodic, "
               "up', data index 2 using 1:4 with points pt 6 ps 1.2 lc rgb '#0b3c5d' title "
               "'periodic, down', data index 1 using 1:8 with points pt 5 ps 0.8 lc rgb "
               "'#7f1416' notitle, data index 2 using 1:8 with points pt 4 ps 1.2 lc rgb "
               "'#7f1416' notitle\n", unit);
    fprintf(g, "set ylabel 'RMS of the mesh force%s'\nset title '(c) RMS of the dynamic mesh "
               "forces (%s): random and periodic' font ',11'\nplot data index 0 using 1:4 with "
               "linespoints pt 7 ps 0.5 lw 2 lc rgb '#1f77b4' title 'mesh 1', data index 0 "
               "using 1:12 with linespoints pt 5 ps 0.5 lw 2 dt 2 lc rgb '#d62728' title "
               "'mesh 2', data index 1 using 1:5 with points pt 7 ps 0.8 lc rgb '#0b3c5d' "
               "title 'periodic, up', data index 2 using 1:5 with points pt 6 ps 1.2 lc rgb "
               "'#0b3c5d' title 'periodic, down', data index 1 using 1:9 with points pt 5 ps "
               "0.8 lc rgb '#7f1416' notitle, data index 2 using 1:9 with points pt 4 ps 1.2 "
               "lc rgb '#7f1416' notitle\n",
            o->physical ? " (N)" : "", o->physical ? "N" : "units of mean(k_i) b");
    fprintf(g, "set xlabel '%s'\nset format x '%% g'\nset ylabel 'probability'\nset logscale y\n"
               "set format y '10^{%%L}'\nset yrange [1e-6:1.5]\nset title '(d) separation "
               "|x_i| <= 1 and back contact x_i < -1 (period averages)' font ',11'\nplot data "
               "index 0 using 1:5 with linespoints pt 7 ps 0.5 lw 1.5 lc rgb '#1f77b4' title "
               "'mesh 1 separated', data index 0 using 1:13 with linespoints pt 5 ps 0.5 lw "
               "1.5 dt 2 lc rgb '#d62728' title 'mesh 2 separated', data index 0 using 1:6 "
               "with points pt 9 lc rgb '#1f77b4' title 'mesh 1 back contact', data index 0 "
               "using 1:14 with points pt 8 lc rgb '#d62728' title 'mesh 2 back contact'\n",
            xl);
    fputs("unset multiplot\n", g);
    fprintf(g, "# %ld random points, %ld deterministic branch points\n", kept, n_det);
    return gp_plot_files_commit(&data, &script, err);
}
