/* The figure of a parameter sweep (gearpi sweep): the random frequency-response curve over
 * the deterministic branches, in the style of the frequency-response plots of gear
 * dynamics (Kahraman & Singh, J. Sound Vib. 142 (1990), figs. of the RMS of the dynamic
 * transmission error against the mesh frequency, swept up and down). Three panels over
 * the swept parameter: (a) the displacement: the random mean with a band of +- its RMS,
 * and the range [x_min, x_max] of each deterministic periodic solution, Omega swept up
 * (solid) and down (dashed), so jumps and coexisting solutions show; (b) the RMS of x:
 * random (total and its random part sd_x) against the deterministic branches; (c) the
 * region probabilities (log scale) and the number of density peaks. Formatting only. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>

#include "gearpi/sweep.h"
#include "plot/plot_impl.h"

#define MAX_ROWS 8 /* curves of a two-parameter sweep drawn (one per value of param2) */

static void put(FILE *f, double v) {
    if (isfinite(v))
        fprintf(f, " %.10g", v);
    else
        fputs(" NaN", f);
}

static void put_positive(FILE *f, double v) { put(f, v > 0 ? v : NAN); }

/* The random response of row r: returns the points written. */
static long write_random(FILE *f, const gp_sweep_data *d, int row) {
    const int n1 = d->spec.n_values[0];
    long kept = 0;
    for (int i1 = 0; i1 < n1; i1++) {
        long i = (long)row * n1 + i1;
        if (!d->done[i] || (d->status && d->status[i] != GP_OK)) /* not done, or failed */
            continue;
        const double *r = d->record + i * GP_SWEEP_REC_COUNT;
        put(f, d->spec.values[0][i1]);
        put(f, r[GP_SWEEP_MEAN_X]);
        put(f, r[GP_SWEEP_MEAN_X] - r[GP_SWEEP_RMS_X]);
        put(f, r[GP_SWEEP_MEAN_X] + r[GP_SWEEP_RMS_X]);
        put(f, r[GP_SWEEP_RMS_X]);
        put(f, r[GP_SWEEP_SD_X]);
        put_positive(f, r[GP_SWEEP_P_BACK]);
        put_positive(f, r[GP_SWEEP_P_SEPARATED]);
        put_positive(f, r[GP_SWEEP_P_DRIVE]);
        put(f, r[GP_SWEEP_PEAKS]);
        put(f, r[GP_SWEEP_RMS_LOAD]);
        fputc('\n', f);
        kept++;
    }
    if (!kept)
        fputs("NaN NaN NaN NaN NaN NaN NaN NaN NaN NaN NaN\n", f);
    return kept;
}

/* The branches of one direction of row 0, one block per branch (a gap where it is absent). */
static long write_branches(FILE *f, const gp_sweep_data *d, const double *det) {
    const int n1 = d->spec.n_values[0], B = GP_SWEEP_MAX_BRANCHES, C = GP_SWEEP_DET_COUNT;
    long kept = 0;
    for (int b = 0; b < B; b++) {
        int any = 0;
        for (int i1 = 0; i1 < n1; i1++) {
            const double *r = det + ((size_t)i1 * B + b) * C;
            double s = r[GP_SWEEP_DET_STATUS];
            if (s == 1 || s == -1) {
                put(f, d->spec.values[0][i1]);
                put(f, r[GP_SWEEP_DET_X_MIN]);
                put(f, r[GP_SWEEP_DET_X_MAX]);
                put(f, r[GP_SWEEP_DET_X_RMS]);
                put(f, s);
                put(f, r[GP_SWEEP_DET_PERIOD]);
                fputc('\n', f);
                any = 1;
                kept++;
            } else if (any) {
                fputc('\n', f); /* a gap: the branch ended (merged or failed) */
                any = 0;
            }
        }
        if (any)
            fputc('\n', f);
    }
    if (!kept)
        fputs("NaN NaN NaN NaN NaN NaN\n", f);
    return kept;
}

/* A gnuplot label for a case key: "model.omega" -> "{/:Italic Ω}" for the usual ones. */
void gp_plot_sweep_axis_label(char *buf, size_t n, const char *key) {
    if (!strcasecmp(key, "model.omega1"))
        snprintf(buf, n, "mesh 1 frequency {/:Italic ω}_1 (model.omega1; {/:Italic ω}_2 "
                 "follows)");
    else if (!strcasecmp(key, "physical.speed"))
        snprintf(buf, n, "input speed, rpm (physical.speed)");
    else if (!strcmp(key, "model.omega"))
        snprintf(buf, n, "mesh frequency {/:Italic Ω} (model.omega)");
    else if (!strcmp(key, "noise.s0"))
        snprintf(buf, n, "noise spectral density {/:Italic S}_0 (noise.s0)");
    else if (!strcmp(key, "noise.d"))
        snprintf(buf, n, "noise intensity {/:Italic D} (noise.d)");
    else if (!strcmp(key, "model.f0"))
        snprintf(buf, n, "static load {/:Italic f}_0 (model.f0)");
    else
        snprintf(buf, n, "%s", key);
}

gp_status gp_plot_sweep(const struct gp_sweep_data *d, const gp_plot_opts *o, const char *base,
                        gp_error *err) {
    if (!d || !d->done || d->n_points < 1)
        return gp_error_set(err, GP_ERR_INVALID, "plot: no sweep to draw");
    long done = 0;
    for (long i = 0; i < d->n_points; i++)
        done += d->done[i] && (!d->status || d->status[i] == GP_OK);
    if (done == 0)
        return gp_error_set(err, GP_ERR_INVALID,
                            "plot: the sweep has no finished point yet (gearpi sweep goes on "
                            "with it when run again)");
    if (d->nd) /* a d-dimensional case: both meshes' records (sweep_nd_plot.c) */
        return gp_plot_sweep_nd(d, o, base, err);
    const gp_sweep_spec *s = &d->spec;
    int rows = d->n_rows < MAX_ROWS ? d->n_rows : MAX_ROWS;
    gp_plot_file data, script;
    gp_status st = gp_plot_files_open(&data, &script, base, err);
    if (st != GP_OK)
        return st;
    FILE *f = data.f;
    fprintf(f, "# gearpi plot: sweep of %s over %s (%ld of %ld points done)\n", d->case_name,
            s->param[0], done, d->n_points);
    for (int r = 0; r < rows; r++) {
        fprintf(f, "# data set %d: random response", r);
        if (s->n_params > 1)
            fprintf(f, " at %s = %.10g", s->param[1], s->values[1][r]);
        fprintf(f, ", columns %s mean_x mean_x-rms_x mean_x+rms_x rms_x sd_x p_back "
                   "p_separated p_drive peaks rms_load\n", s->param[0]);
    }
    fprintf(f, "# data set %d: deterministic branches, %s swept up (one block per branch), "
               "columns %s x_min x_max x_rms status period\n# data set %d: the same, swept "
               "down\n", rows, s->param[0], s->param[0], rows + 1);
    for (int r = 0; r < rows; r++) {
        if (r)
            fputs("\n\n", f);
        write_random(f, d, r);
    }
    long n_up = 0, n_down = 0;
    fputs("\n\n", f);
    if (d->det_done[0])
        n_up = write_branches(f, d, d->det_up);
    else
        fputs("NaN NaN NaN NaN NaN NaN\n", f);
    fputs("\n\n", f);
    if (d->det_done[0])
        n_down = write_branches(f, d, d->det_down);
    else
        fputs("NaN NaN NaN NaN NaN NaN\n", f);

    FILE *g = script.f;
    double contact = o->contact > 0 ? o->contact : 1;
    char what[512], title[1024], xl[256];
    snprintf(what, sizeof what, "random frequency response over %s", s->param[0]);
    gp_plot_title(title, sizeof title, o, what);
    gp_plot_sweep_axis_label(xl, sizeof xl, s->param[0]);
    gp_plot_script_head(g, "random frequency response (gearpi sweep)", o, base, 900, 1100);
    fputs("set tics out\nset grid lc rgb '#cccccc' lw 0.5 dt 3\n"
          "set key outside right top samplen 2.5 spacing 1.1 font ',10'\n"
          "set lmargin at screen 0.10\nset rmargin at screen 0.70\nset autoscale xfix\n"
          "set offsets graph 0.02, graph 0.02, 0, 0\n",
          g);
    fputs("set multiplot layout 3,1 title ", g);
    gp_plot_put_string(g, title);
    fputs(" noenhanced font ',14'\n", g);
    /* (a) displacement */
    fprintf(g, "set ylabel 'displacement {/:Italic x}%s'\n", o->physical ? " (µm)" : "");
    fputs("unset xlabel\nset format x ''\n"
          "set title '(a) random mean ± RMS over the range of the periodic solutions' "
          "font ',11'\nplot",
          g);
    for (int r = 0; r < rows; r++) {
        const char *c = r == 0 ? "#1f77b4" : gp_plot_colour(r);
        char lab[160];
        if (s->n_params > 1)
            snprintf(lab, sizeof lab, "%s = %.4g", s->param[1], s->values[1][r]);
        else
            snprintf(lab, sizeof lab, "random: mean ± RMS");
        fprintf(g, "%s data index %d using 1:3:4 with filledcurves fs transparent solid 0.22 "
                   "noborder lc rgb '%s' title '%s', \\\n    data index %d using 1:2 with "
                   "linespoints pt 7 ps 0.5 lw 2 lc rgb '%s' %s",
                r ? ", \\\n   " : "", r, c, lab, r, c,
                s->n_params > 1 ? "notitle" : "title 'random: mean'");
    }
    fprintf(g, ", \\\n    data index %d using 1:2 with lines lw 1.5 lc rgb 'black' "
               "title 'periodic, swept up: min, max', \\\n    data index %d using 1:3 with "
               "lines lw 1.5 lc rgb 'black' notitle, \\\n    data index %d using 1:2 with "
               "lines lw 1.5 dt 2 lc rgb '#d62728' title 'periodic, swept down', \\\n    data "
               "index %d using 1:3 with lines lw 1.5 dt 2 lc rgb '#d62728' notitle, \\\n"
               "    data index 0 using 1:(%.10g) with lines lw 0.8 dt 3 lc rgb '#888888' "
               "title 'contact |x| = %s', \\\n    data index 0 using 1:(%.10g) with lines lw 0.8 "
               "dt 3 lc rgb '#888888' notitle\n",
            rows, rows, rows + 1, rows + 1, contact, o->physical ? "b" : "1", -contact);
    /* (b) RMS */
    fprintf(g, "set ylabel 'RMS of {/:Italic x}%s'\n", o->physical ? " (µm)" : "");
    fputs("set title '(b) RMS about the mean: random "
          "(total and random part) and periodic' font ',11'\nplot",
          g);
    for (int r = 0; r < rows; r++) {
        const char *c = r == 0 ? "#1f77b4" : gp_plot_colour(r);
        fprintf(g, "%s data index %d using 1:5 with linespoints pt 7 ps 0.5 lw 2 lc rgb '%s' "
                   "title '%s', \\\n    data index %d using 1:6 with lines lw 1.2 dt 3 lc rgb "
                   "'%s' title '%s'",
                r ? ", \\\n   " : "", r, c, r ? "" : "random: RMS", r, c,
                r ? "" : "random part (sd)");
    }
    fprintf(g, ", \\\n    data index %d using 1:4 with points pt 7 ps 0.7 lc rgb 'black' "
               "title 'periodic, up', \\\n    data index %d using 1:4 with points pt 6 ps 1.1 "
               "lc rgb '#d62728' title 'periodic, down'\n",
            rows, rows + 1);
    /* (c) probabilities and peaks */
    fprintf(g, "set xlabel '%s'\nset format x '%% g'\nset ylabel 'probability'\nset logscale y\n"
               "set format y '10^{%%L}'\nset yrange [1e-6:1.5]\nset y2label 'density peaks'\n"
               "set y2tics nomirror\nset format y2 '%%g'\nset y2range [0:*]\nset ytics nomirror\n"
               "set title '(c) region probabilities (period averages) and peaks of the "
               "density at t = kT' font ',11'\nplot",
            xl);
    for (int r = 0; r < rows; r++)
        fprintf(g, "%s data index %d using 1:9 with linespoints pt 5 ps 0.5 lw 1.5 lc rgb "
                   "'#2ca02c' %s, \\\n    data index %d using 1:8 with linespoints pt 7 ps 0.5 "
                   "lw 1.5 lc rgb '#ff7f0e' %s, \\\n    data index %d using 1:7 with linespoints "
                   "pt 9 ps 0.6 lw 1.5 lc rgb '#9467bd' %s, \\\n    data index %d using 1:10 "
                   "axes x1y2 with steps lw 1 dt 2 lc rgb '#555555' %s",
                r ? ", \\\n   " : "", r, r ? "notitle" : "title 'drive contact x > 1'", r,
                r ? "notitle" : "title 'separated |x| < 1'", r,
                r ? "notitle" : "title 'back contact x < -1'", r,
                r ? "notitle" : "title 'peaks (right axis)'");
    fputs("\nunset multiplot\n", g);
    fprintf(g, "# %ld random points, %ld + %ld deterministic branch points\n", done, n_up, n_down);
    return gp_plot_files_commit(&data, &script, err);
}
