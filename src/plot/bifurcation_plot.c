/* The figure of gearpi bifurcation: the bifurcation diagram over the largest Lyapunov
 * exponent, in the usual two-panel form (e.g. Kahraman & Singh, J. Sound Vib. 142 (1990),
 * and the Duffing diagrams of Guckenheimer & Holmes 1983): (a) the stroboscopic
 * displacements x(kT) of each attractor against the parameter, swept up (blue dots) and
 * down (red circles), so period doublings, chaotic bands, jumps and coexisting attractors
 * show; (b) the largest exponent per period of each branch, both directions, with the line
 * 0: above it the attractor is chaotic. An exponent of -inf (the response sticks to a wall,
 * docs/CHAOS.md) is marked at the foot of panel (b). Formatting only. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gearpi/bifurcation.h"
#include "plot/plot_impl.h"

#define B GP_SWEEP_MAX_BRANCHES

static void axis_label(char *buf, size_t n, const char *key) {
    if (!strcmp(key, "model.omega"))
        snprintf(buf, n, "mesh frequency {/:Italic Ω} (model.omega)");
    else if (!strcmp(key, "model.restitution"))
        snprintf(buf, n, "restitution {/:Italic s} (model.restitution)");
    else if (!strcmp(key, "model.f1"))
        snprintf(buf, n, "harmonic load {/:Italic f}_1 (model.f1)");
    else if (!strcmp(key, "model.f0"))
        snprintf(buf, n, "static load {/:Italic f}_0 (model.f0)");
    else
        snprintf(buf, n, "%s", key);
}

/* The stroboscopic displacements of one direction: returns the points written. */
static long write_points(FILE *f, const gp_bifurcation *b, int dir) {
    long kept = 0;
    for (int i = 0; i < b->n_values; i++)
        for (int br = 0; br < B; br++) {
            long t = ((long)dir * b->n_values + i) * B + br;
            if (b->state[t] != GP_BIF_DONE)
                continue;
            const double *s = b->strobe + (size_t)t * b->points * b->dim;
            for (long j = 0; j < b->points; j++)
                if (isfinite(s[j * b->dim])) {
                    fprintf(f, "%.10g %.10g\n", b->values[i], s[j * b->dim]);
                    kept++;
                }
        }
    if (!kept)
        fputs("NaN NaN\n", f);
    return kept;
}

/* The largest exponent of one direction, one block per branch (a gap where it is absent). */
static long write_lambda(FILE *f, const gp_bifurcation *b, int dir) {
    long kept = 0;
    for (int br = 0; br < B; br++) {
        int any = 0;
        for (int i = 0; i < b->n_values; i++) {
            long t = ((long)dir * b->n_values + i) * B + br;
            double l = b->state[t] == GP_BIF_DONE ? b->lambda[(size_t)t * b->dim] : NAN;
            if (isfinite(l)) {
                fprintf(f, "%.10g %.10g\n", b->values[i], l);
                any = 1;
                kept++;
            } else if (any) {
                fputc('\n', f);
                any = 0;
            }
        }
        if (any)
            fputc('\n', f);
    }
    if (!kept)
        fputs("NaN NaN\n", f);
    return kept;
}

gp_status gp_plot_bifurcation(const struct gp_bifurcation *b, const char *param,
                              const gp_plot_opts *o, const char *base, gp_error *err) {
    if (!b || !b->state || b->n_values < 1)
        return gp_error_set(err, GP_ERR_INVALID, "plot: no bifurcation diagram to draw");
    double lo = INFINITY, hi = -INFINITY;
    long done = 0, stuck = 0;
    for (long t = 0; t < b->n_tasks; t++) {
        if (b->state[t] != GP_BIF_DONE)
            continue;
        done++;
        double l = b->lambda[(size_t)t * b->dim];
        if (isfinite(l)) {
            lo = fmin(lo, l);
            hi = fmax(hi, l);
        } else if (l < 0) {
            stuck++;
        }
    }
    if (done == 0)
        return gp_error_set(err, GP_ERR_INVALID, "plot: the diagram has no attractor to draw");
    for (int i = 0; b->noisy && b->peaks_state && i < b->n_values; i++)
        if (b->peaks_state[i] == GP_BIF_DONE && isfinite(b->noisy[2 * i])) {
            lo = fmin(lo, b->noisy[2 * i] - 2 * b->noisy[2 * i + 1]);
            hi = fmax(hi, b->noisy[2 * i] + 2 * b->noisy[2 * i + 1]);
        }
    if (!(lo <= hi)) { /* every exponent -inf */
        lo = -1.0;
        hi = 0.0;
    }
    lo = fmin(lo, 0.0);
    hi = fmax(hi, 0.0);
    const double pad = 0.08 * (hi - lo) + 1e-3;
    const double foot = lo - pad; /* where -inf is marked */

    gp_plot_file data, script;
    gp_status st = gp_plot_files_open(&data, &script, base, err);
    if (st != GP_OK)
        return st;
    FILE *f = data.f;
    fprintf(f, "# gearpi plot: bifurcation diagram over %s, %ld stroboscopic states per "
               "attractor\n"
               "# data set 0: x(kT) swept up, columns %s x\n"
               "# data set 1: x(kT) swept down, columns %s x\n"
               "# data set 2: largest Lyapunov exponent per period swept up (one block per "
               "branch), columns %s lambda1\n"
               "# data set 3: the same, swept down\n"
               "# data set 4: values where a branch sticks (exponent -inf), columns %s foot\n"
               "# data set 5 (random response): peaks of the steady p(x) at t = kT, columns %s x\n"
               "# data set 6 (random response): numbers of peaks, columns %s joint marginal_x\n"
               "# data set 7 (random response): the noisy system's largest exponent per period, "
               "columns %s mean se\n",
            param, b->points, param, param, param, param, param, param, param);
    long n_up = write_points(f, b, 0);
    fputs("\n\n", f);
    long n_down = write_points(f, b, 1);
    fputs("\n\n", f);
    write_lambda(f, b, 0);
    fputs("\n\n", f);
    write_lambda(f, b, 1);
    fputs("\n\n", f);
    long marks = 0;
    for (long t = 0; t < b->n_tasks; t++) {
        double l = b->state[t] == GP_BIF_DONE ? b->lambda[(size_t)t * b->dim] : NAN;
        if (isinf(l) && l < 0) {
            fprintf(f, "%.10g %.10g\n", b->values[(t / B) % b->n_values], foot + 0.3 * pad);
            marks++;
        }
    }
    if (!marks)
        fputs("NaN NaN\n", f);
    /* the random response: the marginal's peaks (data set 5) and the numbers (data set 6) */
    long n_peaks = 0;
    const int random = b->peaks != NULL;
    if (random) {
        fputs("\n\n", f);
        for (int i = 0; i < b->n_values; i++) {
            if (b->peaks_state[i] != GP_BIF_DONE)
                continue;
            const gp_density_peaks *p = &b->peaks[i];
            const int nm = p->n_marginal < GP_PEAKS_MAX ? p->n_marginal : GP_PEAKS_MAX;
            for (int k = 0; k < nm; k++, n_peaks++)
                fprintf(f, "%.10g %.10g\n", b->values[i], p->marginal_x[k]);
        }
        if (!n_peaks)
            fputs("NaN NaN\n", f);
        fputs("\n\n", f);
        long rows = 0;
        for (int i = 0; i < b->n_values; i++)
            if (b->peaks_state[i] == GP_BIF_DONE) {
                fprintf(f, "%.10g %d %d\n", b->values[i], b->peaks[i].n_joint,
                        b->peaks[i].n_marginal);
                rows++;
            }
        if (!rows)
            fputs("NaN NaN NaN\n", f);
        /* data set 7: the noisy system's largest exponent */
        fputs("\n\n", f);
        long nn = 0;
        for (int i = 0; b->noisy && i < b->n_values; i++)
            if (b->peaks_state[i] == GP_BIF_DONE && isfinite(b->noisy[2 * i])) {
                fprintf(f, "%.10g %.10g %.10g\n", b->values[i], b->noisy[2 * i],
                        b->noisy[2 * i + 1]);
                nn++;
            }
        if (!nn)
            fputs("NaN NaN NaN\n", f);
    }

    FILE *g = script.f;
    char what[512], title[1024], xl[256];
    snprintf(what, sizeof what, "bifurcation diagram and largest Lyapunov exponent over %s",
             param);
    gp_plot_title(title, sizeof title, o, what);
    axis_label(xl, sizeof xl, param);
    const long total = n_up + n_down;
    const char *ps_up = total > 40000 ? "0.12" : total > 5000 ? "0.2" : "0.35";
    const char *ps_down = total > 40000 ? "0.2" : total > 5000 ? "0.3" : "0.5";
    gp_plot_script_head(g, "bifurcation diagram (gearpi bifurcation)", o, base, 1000,
                        b->peaks ? 1150 : 900);
    fputs("set tics out\nset grid lc rgb '#cccccc' lw 0.5 dt 3\n"
          "set key outside right top samplen 2 spacing 1.1 font ',10'\n"
          "set lmargin at screen 0.10\nset rmargin at screen 0.76\nset autoscale xfix\n"
          "set offsets graph 0.01, graph 0.01, 0, 0\n",
          g);
    fputs("set multiplot title ", g);
    gp_plot_put_string(g, title);
    fputs(" noenhanced font ',14'\n", g);
    /* panel layout: (a) and (b), and (c) with the random response */
    const double a_top = 0.92, a_bot = random ? 0.50 : 0.40, b_top = random ? 0.45 : 0.33,
                 b_bot = random ? 0.29 : 0.08;
    fprintf(g, "set tmargin at screen %.2f\nset bmargin at screen %.2f\nunset xlabel\n"
               "set format x ''\nset ylabel 'displacement {/:Italic x}({/:Italic kT})'\n"
               "set title '(a) stroboscopic states of each attractor%s' font ',11'\n"
               "plot data index 0 using 1:2 with points pt 7 ps %s lc rgb '#1f4e9c' "
               "title 'swept up', \\\n    data index 1 using 1:2 with points pt 6 ps %s "
               "lc rgb '#d62728' title 'swept down'",
            a_top, a_bot, random ? "; peaks of the random response p(x)" : "", ps_up, ps_down);
    if (random)
        fputs(", \\\n    data index 5 using 1:2 with points pt 13 ps 1.1 lc rgb '#2ca02c' "
              "title 'random: peaks of p(x)'",
              g);
    fputc('\n', g);
    fprintf(g, "set tmargin at screen %.2f\nset bmargin at screen %.2f\n", b_top, b_bot);
    if (random)
        fputs("unset xlabel\nset format x ''\n", g);
    else
        fprintf(g, "set xlabel '%s'\nset format x '%% g'\n", xl);
    fprintf(g, "set ylabel '{/:Italic λ}_1 {/:Italic T}'\n"
               "set yrange [%.10g:%.10g]\n"
               "set title '(b) largest Lyapunov exponent per period (> 0: chaos)' font ',11'\n"
               "plot 0 with lines lw 1 lc rgb '#555555' notitle, \\\n"
               "    data index 2 using 1:2 with linespoints pt 7 ps 0.45 lw 1.5 "
               "lc rgb '#1f4e9c' title 'swept up', \\\n"
               "    data index 3 using 1:2 with linespoints pt 6 ps 0.6 lw 1.2 dt 2 "
               "lc rgb '#d62728' title 'swept down', \\\n"
               "    data index 4 using 1:2 with points pt 2 ps 0.8 lc rgb 'black' "
               "title 'sticks (-∞)'%s\n",
            foot, hi + pad,
            random ? ", \\\n    data index 7 using 1:2:(2*$3) with yerrorlines pt 13 ps 0.6 "
                     "lw 1.2 lc rgb '#2ca02c' title 'noisy: mean ± 2 se'"
                   : "");
    int most = 1;
    for (int i = 0; random && i < b->n_values; i++)
        if (b->peaks_state[i] == GP_BIF_DONE) {
            most = b->peaks[i].n_joint > most ? b->peaks[i].n_joint : most;
            most = b->peaks[i].n_marginal > most ? b->peaks[i].n_marginal : most;
        }
    if (random)
        fprintf(g, "set tmargin at screen 0.23\nset bmargin at screen 0.07\nset xlabel '%s'\n"
                   "set format x '%% g'\nset ylabel 'peaks'\nset yrange [0:%d]\n"
                   "set ytics %d\nset format y '%%g'\n"
                   "set title '(c) peaks of the random response at t = kT (P-bifurcation: "
                   "their number changes)' font ',11'\n"
                   "plot data index 6 using 1:2 with histeps lw 1.5 lc rgb '#2ca02c' "
                   "title 'joint p(x, v)', \\\n    data index 6 using 1:3 with histeps lw 1.5 "
                   "dt 2 lc rgb '#000000' title 'marginal p(x)'\n",
                xl, most + 1, (most + 7) / 8);
    fputs("unset multiplot\n", g);
    fprintf(g, "# %ld attractor samples (%ld swept up, %ld down), %ld sticking, %ld random peaks\n",
            done, n_up, n_down, stuck, n_peaks);
    return gp_plot_files_commit(&data, &script, err);
}
