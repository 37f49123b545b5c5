/* Shared parts of the figure writers: format and kind names, default options, the
 * output files (temporary, then renamed), gnuplot string literals, the script head
 * with its cairo terminal (gnuplot 5.4 manual: "pngcairo", "svg", "pdfcairo"), and
 * titles that carry the case, the method and scheme, and the time in periods. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "plot/plot_impl.h"

static const char *const format_names[] = {"png", "svg", "pdf"};

const char *gp_plot_format_name(gp_plot_format f) {
    return (unsigned)f < 3 ? format_names[f] : NULL;
}

int gp_plot_format_parse(const char *name, gp_plot_format *f) {
    for (int i = 0; i < 3; i++)
        if (name && !strcmp(name, format_names[i])) {
            *f = (gp_plot_format)i;
            return 0;
        }
    return -1;
}

static const char *const kind_names[GP_PLOT_KIND_COUNT] = {
    "map", "surface", "marginals", "marginal-x", "marginal-v",
    "history", "phase", "poincare", "basin", "survival"};

const char *gp_plot_kind_name(gp_plot_kind k) {
    return (unsigned)k < GP_PLOT_KIND_COUNT ? kind_names[k] : NULL;
}

int gp_plot_kind_parse(const char *name, gp_plot_kind *k) {
    for (int i = 0; i < GP_PLOT_KIND_COUNT; i++)
        if (name && !strcmp(name, kind_names[i])) {
            *k = (gp_plot_kind)i;
            return 0;
        }
    return -1;
}

void gp_plot_opts_default(gp_plot_opts *o) {
    memset(o, 0, sizeof *o);
    o->format = GP_PLOT_PNG;
    o->after = -INFINITY;
}

gp_status gp_plot_figure_path(const char *base, gp_plot_format f, char *out, size_t size,
                              gp_error *err) {
    const char *ext = gp_plot_format_name(f);
    if (!base || !*base || !ext)
        return gp_error_set(err, GP_ERR_INVALID, "plot: no figure name or unknown format");
    int m = snprintf(out, size, "%s.%s", base, ext);
    if (m < 0 || (size_t)m >= size)
        return gp_error_set(err, GP_ERR_INVALID, "plot: figure name too long: %s", base);
    return GP_OK;
}

gp_status gp_plot_file_open(gp_plot_file *pf, const char *base, const char *ext, gp_error *err) {
    pf->f = NULL;
    int m = snprintf(pf->path, sizeof pf->path, "%s.%s", base, ext);
    if (m < 0 || (size_t)m >= sizeof pf->path)
        return gp_error_set(err, GP_ERR_INVALID, "plot: file name too long: %s", base);
    snprintf(pf->tmp, sizeof pf->tmp, "%s.tmp", pf->path);
    pf->f = fopen(pf->tmp, "w");
    if (!pf->f)
        return gp_error_set(err, GP_ERR_IO, "plot: cannot write %s: %s", pf->tmp, strerror(errno));
    return GP_OK;
}

gp_status gp_plot_file_commit(gp_plot_file *pf, gp_error *err) {
    int bad = ferror(pf->f) != 0;
    if (fclose(pf->f) != 0)
        bad = 1;
    pf->f = NULL;
    if (bad || rename(pf->tmp, pf->path) != 0) {
        int e = errno;
        remove(pf->tmp);
        return gp_error_set(err, GP_ERR_IO, "plot: cannot write %s: %s", pf->path,
                            bad ? "write error" : strerror(e));
    }
    return GP_OK;
}

void gp_plot_file_abandon(gp_plot_file *pf) {
    if (pf->f) {
        fclose(pf->f);
        pf->f = NULL;
        remove(pf->tmp);
    }
}

gp_status gp_plot_files_open(gp_plot_file *data, gp_plot_file *script, const char *base,
                             gp_error *err) {
    script->f = NULL;
    gp_status st = gp_plot_file_open(data, base, "dat", err);
    if (st != GP_OK)
        return st;
    st = gp_plot_file_open(script, base, "gp", err);
    if (st != GP_OK)
        gp_plot_file_abandon(data);
    return st;
}

gp_status gp_plot_files_commit(gp_plot_file *data, gp_plot_file *script, gp_error *err) {
    gp_status st = gp_plot_file_commit(data, err);
    if (st != GP_OK) {
        gp_plot_file_abandon(script);
        return st;
    }
    st = gp_plot_file_commit(script, err);
    if (st != GP_OK)
        remove(data->path);
    return st;
}

const char *gp_plot_basename(const char *path) {
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

void gp_plot_put_string(FILE *f, const char *s) {
    fputc('\'', f);
    for (; *s; s++) {
        if (*s == '\'')
            fputs("''", f);
        else if (*s == '\n' || *s == '\r')
            fputc(' ', f);
        else
            fputc(*s, f);
    }
    fputc('\'', f);
}

void gp_plot_script_names(const char *base, const gp_plot_opts *o, char *data, size_t nd,
                          char *figure, size_t nf) {
    const char *b = gp_plot_basename(base);
    snprintf(data, nd, "%s.dat", b);
    snprintf(figure, nf, "%s.%s", b, gp_plot_format_name(o->format));
}

void gp_plot_script_head(FILE *f, const char *what, const gp_plot_opts *o, const char *base,
                         int width, int height) {
    char data[GP_PLOT_PATH_MAX], figure[GP_PLOT_PATH_MAX];
    gp_plot_script_names(base, o, data, sizeof data, figure, sizeof figure);
    int w = o->width > 0 ? o->width : width, h = o->height > 0 ? o->height : height;
    fprintf(f, "# gearpi plot: %s\n", what);
    fprintf(f, "# The data are in %s (its header describes the data sets). The file names\n"
               "# are relative: rerun in this directory with  gnuplot %s.gp\n",
            data, gp_plot_basename(base));
    fputc('\n', f);
    switch (o->format) {
    case GP_PLOT_SVG:
        fprintf(f, "set terminal svg size %d,%d dynamic enhanced font 'Sans,13' "
                   "background rgb 'white'\n",
                w, h);
        break;
    case GP_PLOT_PDF:
        fprintf(f, "set terminal pdfcairo size %.3fin,%.3fin enhanced font 'Sans,9'\n", w / 96.0,
                h / 96.0);
        break;
    default:
        fprintf(f, "set terminal pngcairo size %d,%d enhanced font 'Sans,12'\n", w, h);
        break;
    }
    fputs("set output ", f);
    gp_plot_put_string(f, figure);
    fputs("\ndata = ", f);
    gp_plot_put_string(f, data);
    fputs("\nset encoding utf8\n", f);
}

void gp_plot_time_text(char *buf, size_t n, double t, double period) {
    if (period > 0 && isfinite(period)) {
        double k = t / period;
        if (fabs(k) < 1e-9)
            snprintf(buf, n, "0");
        else if (fabs(k - 1) < 1e-9)
            snprintf(buf, n, "T");
        else
            snprintf(buf, n, "%.6gT", k);
    } else {
        snprintf(buf, n, "%.6g", t);
    }
}

void gp_plot_result_label(const gp_result *r, char *buf, size_t n) {
    if (!strcmp(r->method, "mc")) {
        char count[64];
        long s = r->samples;
        int k = 0;
        while (s >= 10 && s % 10 == 0) {
            s /= 10;
            k++;
        }
        if (r->samples > 0 && k >= 3)
            snprintf(count, sizeof count, "%lde%d", s, k);
        else
            snprintf(count, sizeof count, "%ld", r->samples);
        if (r->scheme[0])
            snprintf(buf, n, "MC (%s, %s samples)", r->scheme, count);
        else
            snprintf(buf, n, "MC (%s samples)", count);
    } else if (!strcmp(r->method, "pi")) {
        snprintf(buf, n, "PI (%s)", r->scheme[0] ? r->scheme : "?");
    } else {
        snprintf(buf, n, "%s (%s)", r->method, r->scheme);
    }
}

void gp_plot_input_label(const gp_plot_opts *o, int i, const gp_result *r, char *buf, size_t n) {
    if (o->labels && o->labels[i])
        snprintf(buf, n, "%s", o->labels[i]);
    else
        gp_plot_result_label(r, buf, n);
}

void gp_plot_title(char *buf, size_t n, const gp_plot_opts *o, const char *what) {
    if (o->title)
        snprintf(buf, n, "%s", o->title);
    else if (o->name && *o->name)
        snprintf(buf, n, "%s: %s", o->name, what);
    else
        snprintf(buf, n, "%s", what);
}

const char *gp_plot_colour(int i) {
    /* distinguishable on white and in grey print (a qualitative 8-colour list) */
    static const char *const c[] = {"#1f5fa8", "#d95f02", "#1b9e77", "#a6228c",
                                    "#8c6d1f", "#e7298a", "#4d4d4d", "#66a61e"};
    return c[(i % 8 + 8) % 8];
}

const char *gp_plot_axis(const gp_plot_opts *o, int axis) {
    const char *name = o ? (axis ? o->axis_v : o->axis_x) : NULL;
    return name ? name : (axis ? "v" : "x");
}

gp_plot_label gp_plot_axis_label(const gp_plot_opts *o, char which) {
    int ph = o && o->physical;
    const char *x = gp_plot_axis(o, 0), *v = gp_plot_axis(o, 1);
    gp_plot_label l = {{0}};
    switch (which) {
    case 'x':
        snprintf(l.s, sizeof l.s, "{/:Italic %s}%s", x, ph ? " (µm)" : "");
        break;
    case 'v':
        snprintf(l.s, sizeof l.s, "{/:Italic %s}%s", v, ph ? " (m/s)" : "");
        break;
    case 'X':
        snprintf(l.s, sizeof l.s, "{/:Italic p}({/:Italic %s})%s", x, ph ? " (1/µm)" : "");
        break;
    case 'V':
        snprintf(l.s, sizeof l.s, "{/:Italic p}({/:Italic %s})%s", v, ph ? " (s/m)" : "");
        break;
    case 'J':
        snprintf(l.s, sizeof l.s, "{/:Italic p}({/:Italic %s}, {/:Italic %s})%s", x, v,
                 ph ? " (1/(µm m/s))" : "");
        break;
    case 'f':
        snprintf(l.s, sizeof l.s, "first-passage density {/:Italic f}({/:Italic t})%s",
                 ph ? " (1/s)" : "");
        break;
    default:
        break;
    }
    return l;
}
