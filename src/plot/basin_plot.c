/* Figure of a basin-of-attraction map (MODELS.md §4, C3c): every start state of the grid is
 * a pixel coloured by the attractor it settles on (gnuplot "with rgbimage", colours
 * written into the data so that they are exact), grey where none was found; the
 * attractors' stroboscopic states are marked "+" with their numbers. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plot/plot_impl.h"

#define NONE_COLOUR "#d0d0d0"

static void rgb(const char *hex, int *r, int *g, int *b) {
    unsigned long c = strtoul(hex + 1, NULL, 16);
    *r = (int)((c >> 16) & 255);
    *g = (int)((c >> 8) & 255);
    *b = (int)(c & 255);
}

/* A lighter shade of a series colour for the basin area (mixed with white), so that
 * the black marks and the labels stand out. */
static void basin_rgb(int id, int *r, int *g, int *b) {
    if (id <= 0) {
        rgb(NONE_COLOUR, r, g, b);
        return;
    }
    rgb(gp_plot_colour(id - 1), r, g, b);
    *r = (int)lround(0.45 * *r + 0.55 * 255);
    *g = (int)lround(0.45 * *g + 0.55 * 255);
    *b = (int)lround(0.45 * *b + 0.55 * 255);
}

gp_status gp_plot_basin(const gp_basin *bs, const gp_plot_opts *o, const char *base,
                        gp_error *err) {
    if (!bs || bs->nx < 2 || bs->nv < 2 || !bs->x || !bs->v || !bs->map)
        return gp_error_set(err, GP_ERR_INVALID, "plot: a basin map needs at least 2 x 2 states");
    if (bs->n_attractors > 0 && !bs->attractors)
        return gp_error_set(err, GP_ERR_INVALID, "plot: basin without its attractors");
    gp_plot_file data, script;
    gp_status st = gp_plot_files_open(&data, &script, base, err);
    if (st != GP_OK)
        return st;

    FILE *d = data.f;
    long none = 0;
    fputs("# gearpi plot: basins of attraction (gearpi basin)\n"
          "# data set 0: start states, columns x v attractor red green blue (0: none), one\n"
          "#   block per v\n"
          "# data set 1: attractors, columns x v id period: a stroboscopic state of each\n",
          d);
    for (int iv = 0; iv < bs->nv; iv++) {
        for (int ix = 0; ix < bs->nx; ix++) {
            int id = bs->map[(long)iv * bs->nx + ix], r, g, b;
            basin_rgb(id, &r, &g, &b);
            none += id <= 0;
            fprintf(d, "%.10g %.10g %d %d %d %d\n", bs->x[ix], bs->v[iv], id, r, g, b);
        }
        fputc('\n', d);
    }
    fputs("\n\n", d);
    for (int a = 0; a < bs->n_attractors; a++) {
        const gp_attractor *at = &bs->attractors[a];
        int np = at->period >= 1 && at->period <= GP_DET_MAX_ORDER ? at->period : 1;
        for (int k = 0; k < np; k++) {
            gp_state s = k == 0 ? at->point : at->cycle[k];
            if (k > 0 && at->cycle[k].x == 0 && at->cycle[k].v == 0)
                continue; /* unknown: attractors.csv holds one state per attractor */
            fprintf(d, "%.12g %.12g %d %d\n", s.x, s.v, at->id, at->period);
        }
    }
    if (bs->n_attractors == 0)
        fputs("NaN NaN 0 0\n", d);

    FILE *f = script.f;
    char what[512], title[1024], t0[64];
    gp_plot_time_text(t0, sizeof t0, bs->t0, bs->period > 0 ? bs->period : o->period);
    snprintf(what, sizeof what, "basins of attraction, %d x %d start states at t = %s", bs->nx,
             bs->nv, t0);
    gp_plot_title(title, sizeof title, o, what);
    gp_plot_script_head(f, "basins of attraction", o, base, 820, 760);
    double hx = (bs->x[bs->nx - 1] - bs->x[0]) / (bs->nx - 1);
    double hv = (bs->v[bs->nv - 1] - bs->v[0]) / (bs->nv - 1);
    fprintf(f, "set xrange [%.10g:%.10g]\nset yrange [%.10g:%.10g]\n", bs->x[0] - hx / 2,
            bs->x[bs->nx - 1] + hx / 2, bs->v[0] - hv / 2, bs->v[bs->nv - 1] + hv / 2);
    fputs("set xlabel '{/:Italic x}(0)'\nset ylabel '{/:Italic v}(0)'\nset tics out\n"
          "set bmargin at screen 0.14\n"
          "set key at screen 0.5,0.012 center bottom horizontal samplen 1.5\nset title ",
          f);
    gp_plot_put_string(f, title);
    fputs(" noenhanced\n", f);
    fputs("plot data index 0 using 1:2:4:5:6 with rgbimage notitle", f);
    for (int a = 0; a < bs->n_attractors; a++) {
        const gp_attractor *at = &bs->attractors[a];
        int r, g, b;
        basin_rgb(at->id, &r, &g, &b);
        char entry[160];
        snprintf(entry, sizeof entry, "%d: period %d, %.1f %%", at->id, at->period,
                 100 * at->fraction);
        fprintf(f, ", \\\n     keyentry with boxes fill solid border lc rgb 'black' "
                   "fc rgb '#%02x%02x%02x' title ",
                r, g, b);
        gp_plot_put_string(f, entry);
    }
    if (none > 0) {
        char entry[160];
        snprintf(entry, sizeof entry, "none: %.1f %%", 100.0 * none / ((double)bs->nx * bs->nv));
        fputs(", \\\n     keyentry with boxes fill solid border lc rgb 'black' fc rgb '" NONE_COLOUR
              "' title ",
              f);
        gp_plot_put_string(f, entry);
    }
    if (bs->n_attractors > 0)
        fputs(", \\\n     data index 1 using 1:2 with points pt 1 ps 3.2 lw 6 lc rgb 'white' "
              "notitle"
              ", \\\n     data index 1 using 1:2 with points pt 1 ps 3 lw 2.5 lc rgb 'black' "
              "title 'attractor at t = kT'"
              ", \\\n     data index 1 using 1:2:(sprintf('%d', $3)) with labels offset 1.6,1.2 "
              "font ',14' tc rgb 'black' notitle",
              f);
    fputc('\n', f);
    return gp_plot_files_commit(&data, &script, err);
}
