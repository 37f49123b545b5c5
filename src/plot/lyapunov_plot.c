/* The convergence figure of gearpi lyapunov (docs/CHAOS.md §1, "Convergence"): the running
 * estimate of each exponent, the cumulative sum of log R_jj over the elapsed time, against
 * the averaging periods on a logarithmic axis, with the final values and the line 0. A
 * converged run settles onto its final value; a chaotic one wanders about it with a spread
 * that shrinks like 1/sqrt(t). Formatting only. */
#include <math.h>
#include <stdio.h>

#include "gearpi/lyapunov.h"
#include "plot/plot_impl.h"

gp_status gp_plot_lyapunov(const struct gp_lyap_result *r, long first_period, const gp_plot_opts *o,
                           const char *base, gp_error *err) {
    if (!r || !r->running || r->periods < 1 || r->dim < 1)
        return gp_error_set(err, GP_ERR_INVALID, "plot: no running Lyapunov estimate to draw");
    gp_plot_file data, script;
    gp_status st = gp_plot_files_open(&data, &script, base, err);
    if (st != GP_OK)
        return st;
    FILE *f = data.f;
    const int d = r->dim;
    fprintf(f, "# gearpi plot: running Lyapunov estimates per unit time after each of %ld "
               "averaging periods (after %ld transient periods)\n# data set 0: columns period",
            r->periods, first_period);
    for (int e = 0; e < d; e++)
        fprintf(f, " lambda%d", e + 1);
    fputs(" sum\n", f);
    long kept = 0;
    for (long i = 0; i < r->periods; i++) {
        double sum = 0;
        int finite = 1;
        for (int e = 0; e < d; e++) {
            const double l = r->running[i * d + e];
            finite &= isfinite(l);
            sum += l;
        }
        if (!finite)
            continue;
        fprintf(f, "%ld", i + 1);
        for (int e = 0; e < d; e++)
            fprintf(f, " %.10g", r->running[i * d + e]);
        fprintf(f, " %.10g\n", sum);
        kept++;
    }
    if (!kept)
        fputs("NaN NaN NaN NaN\n", f);
    FILE *g = script.f;
    char what[256], title[1024];
    snprintf(what, sizeof what, "convergence of the Lyapunov exponents over %ld periods",
             r->periods);
    gp_plot_title(title, sizeof title, o, what);
    gp_plot_script_head(g, "Lyapunov convergence (gearpi lyapunov --figure)", o, base, 900, 620);
    fputs("set tics out\nset grid lc rgb '#cccccc' lw 0.5 dt 3\nset key outside right top "
          "samplen 2.5 font ',10'\nset logscale x\nset format x '10^{%L}'\nset autoscale xfix\n"
          "set xlabel 'averaging periods'\nset ylabel 'running estimate (per unit time)'\n"
          "set title ",
          g);
    gp_plot_put_string(g, title);
    fputs(" noenhanced\nplot 0 with lines lw 1 lc rgb '#555555' notitle", g);
    for (int e = 0; e < d; e++) {
        fprintf(g, ", \\\n    data index 0 using 1:%d with lines lw 1.6 lc rgb '%s' title "
                   "'{/:Italic λ}_%d'",
                e + 2, gp_plot_colour(e), e + 1);
        if (isfinite(r->per_time[e]))
            fprintf(g, ", \\\n    %.12g with lines lw 1 dt 2 lc rgb '%s' title 'final %.4g'",
                    r->per_time[e], gp_plot_colour(e), r->per_time[e]);
    }
    fprintf(g, ", \\\n    data index 0 using 1:%d with lines lw 1.2 dt 3 lc rgb 'black' "
               "title 'sum'\n",
            d + 2);
    fprintf(g, "# %ld periods drawn\n", kept);
    return gp_plot_files_commit(&data, &script, err);
}
