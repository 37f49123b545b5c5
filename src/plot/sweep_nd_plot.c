/* The figure of a sweep of a d-dimensional case (gearpi sweep, docs/SWEEP.md
 * "d-dimensional cases"), e.g. the two-stage train over its input speed: three panels over
 * the swept parameter, one curve per mesh (mesh 1 solid, mesh 2 dashed): (a) the RMS of the
 * mesh deflections x_i about their means (total, and the random part sd_i dotted); (b) the
 * RMS of the dynamic mesh forces; (c) the probabilities of separation |x_i| <= 1 and of
 * back contact x_i < -1 (log scale). The first value of a second parameter only. No
 * deterministic branches yet (the record's branch fields are empty for d > 2). Formatting
 * only. */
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

gp_status gp_plot_sweep_nd(const struct gp_sweep_data *d, const gp_plot_opts *o,
                           const char *base, gp_error *err) {
    const gp_sweep_spec *s = &d->spec;
    gp_plot_file data, script;
    gp_status st = gp_plot_files_open(&data, &script, base, err);
    if (st != GP_OK)
        return st;
    FILE *f = data.f;
    fprintf(f, "# gearpi plot: sweep of %s over %s (d-dimensional); columns %s, then per mesh "
               "i = 1, 2: rms_x_i sd_x_i rms_load_i p_separated_i p_back_i mean_x_i\n",
            d->case_name, s->param[0], s->param[0]);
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
        }
        fputc('\n', f);
        kept++;
    }
    if (!kept)
        fputs("NaN NaN NaN NaN NaN NaN NaN NaN NaN NaN NaN NaN NaN\n", f);

    FILE *g = script.f;
    char what[512], title[1024], xl[256];
    snprintf(what, sizeof what, "random response of both meshes over %s", s->param[0]);
    gp_plot_title(title, sizeof title, o, what);
    gp_plot_sweep_axis_label(xl, sizeof xl, s->param[0]);
    gp_plot_script_head(g, "random response of a d-dimensional case (gearpi sweep)", o, base,
                        900, 1000);
    fputs("set tics out\nset grid lc rgb '#cccccc' lw 0.5 dt 3\n"
          "set key outside right top samplen 2.5 spacing 1.1 font ',10'\n"
          "set lmargin at screen 0.10\nset rmargin at screen 0.70\nset autoscale xfix\n"
          "set offsets graph 0.02, graph 0.02, 0, 0\n", g);
    fputs("set multiplot layout 3,1 title ", g);
    gp_plot_put_string(g, title);
    fputs(" noenhanced font ',14'\n", g);
    const char *unit = o->physical ? " (µm)" : "";
    fprintf(g, "set ylabel 'RMS of {/:Italic x}_i%s'\nunset xlabel\nset format x ''\n"
               "set title '(a) RMS of the mesh deflections about their means (total; random "
               "part dotted)' font ',11'\nplot data using 1:2 with linespoints pt 7 ps 0.5 lw 2 "
               "lc rgb '#1f77b4' title 'mesh 1', data using 1:3 with lines lw 1.2 dt 3 lc rgb "
               "'#1f77b4' notitle, data using 1:8 with linespoints pt 5 ps 0.5 lw 2 dt 2 lc rgb "
               "'#d62728' title 'mesh 2', data using 1:9 with lines lw 1.2 dt 3 lc rgb "
               "'#d62728' notitle\n", unit);
    fprintf(g, "set ylabel 'RMS of the mesh force%s'\nset title '(b) RMS of the dynamic mesh "
               "forces (%s)' font ',11'\nplot data using 1:4 with linespoints pt 7 ps 0.5 lw 2 "
               "lc rgb '#1f77b4' title 'mesh 1', data using 1:10 with linespoints pt 5 ps 0.5 "
               "lw 2 dt 2 lc rgb '#d62728' title 'mesh 2'\n",
            o->physical ? " (N)" : "", o->physical ? "N" : "units of mean(k_i) b");
    fprintf(g, "set xlabel '%s'\nset format x '%% g'\nset ylabel 'probability'\nset logscale y\n"
               "set format y '10^{%%L}'\nset yrange [1e-6:1.5]\nset title '(c) separation "
               "|x_i| <= 1 and back contact x_i < -1 (period averages)' font ',11'\nplot data "
               "using 1:5 with linespoints pt 7 ps 0.5 lw 1.5 lc rgb '#1f77b4' title 'mesh 1 "
               "separated', data using 1:11 with linespoints pt 5 ps 0.5 lw 1.5 dt 2 lc rgb "
               "'#d62728' title 'mesh 2 separated', data using 1:6 with points pt 9 lc rgb "
               "'#1f77b4' title 'mesh 1 back contact', data using 1:12 with points pt 8 lc rgb "
               "'#d62728' title 'mesh 2 back contact'\n", xl);
    fputs("unset multiplot\n", g);
    fprintf(g, "# %ld random points\n", kept);
    return gp_plot_files_commit(&data, &script, err);
}
