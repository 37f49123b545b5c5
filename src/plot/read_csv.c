/* Reading the CSV outputs of `gearpi det -o DIR` (history.csv: t,x,v; poincare.csv:
 * k,t,x,v) and `gearpi basin -o DIR` (map.csv: nv lines of nx attractor numbers;
 * axes.csv: axis,index,value; attractors.csv: id,period,x,v,fraction) for the figures.
 * Every line is checked; errors name the file and the line. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plot/plot_impl.h"

/* A growing set of numeric columns. */
typedef struct table {
    int ncols;
    long n, cap;
    double *col[8];
} table;

static void table_free(table *t) {
    for (int c = 0; c < t->ncols; c++)
        free(t->col[c]);
    memset(t, 0, sizeof *t);
}

static int table_push(table *t, const double *row) {
    if (t->n == t->cap) {
        long cap = t->cap ? 2 * t->cap : 1024;
        for (int c = 0; c < t->ncols; c++) {
            double *p = realloc(t->col[c], (size_t)cap * sizeof *p);
            if (!p)
                return -1;
            t->col[c] = p;
        }
        t->cap = cap;
    }
    for (int c = 0; c < t->ncols; c++)
        t->col[c][t->n] = row[c];
    t->n++;
    return 0;
}

static void chomp(char *s) {
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == '\n' || s[n - 1] == '\r'))
        s[--n] = '\0';
}

/* Parse exactly ncols comma-separated finite numbers from s; returns 0 or -1. */
static int parse_row(const char *s, int ncols, double *row) {
    const char *p = s;
    for (int c = 0; c < ncols; c++) {
        char *end;
        errno = 0;
        row[c] = strtod(p, &end);
        if (end == p || errno == ERANGE || !isfinite(row[c]))
            return -1;
        p = end;
        while (*p == ' ')
            p++;
        if (c < ncols - 1) {
            if (*p != ',')
                return -1;
            p++;
        }
    }
    return *p == '\0' ? 0 : -1;
}

/* Read path into t (ncols numeric columns) after the header line `header`.
 * *missing is set (and GP_OK returned with an empty table) if the file does not exist
 * and missing is non-NULL. */
static gp_status read_table(const char *path, const char *header, int ncols, table *t,
                            int *missing, gp_error *err) {
    memset(t, 0, sizeof *t);
    t->ncols = ncols;
    if (missing)
        *missing = 0;
    FILE *f = fopen(path, "r");
    if (!f) {
        if (missing && errno == ENOENT) {
            *missing = 1;
            return GP_OK;
        }
        return gp_error_set(err, GP_ERR_IO, "plot: cannot read %s: %s", path, strerror(errno));
    }
    char *line = NULL;
    size_t cap = 0;
    long lineno = 0;
    gp_status st = GP_OK;
    double row[8];
    while (getline(&line, &cap, f) >= 0) {
        lineno++;
        chomp(line);
        if (lineno == 1 && header) {
            if (strcmp(line, header)) {
                st = gp_error_set(err, GP_ERR_IO, "plot: %s:1: header '%s' expected, found '%s'",
                                  path, header, line);
                break;
            }
            continue;
        }
        if (parse_row(line, ncols, row)) {
            st = gp_error_set(err, GP_ERR_IO, "plot: %s:%ld: expected %d numbers", path, lineno,
                              ncols);
            break;
        }
        if (table_push(t, row)) {
            st = gp_error_set(err, GP_ERR_NOMEM, "plot: no memory for %s", path);
            break;
        }
    }
    if (st == GP_OK && ferror(f))
        st = gp_error_set(err, GP_ERR_IO, "plot: reading %s failed", path);
    if (st == GP_OK && header && lineno == 0)
        st = gp_error_set(err, GP_ERR_IO, "plot: %s is empty", path);
    free(line);
    fclose(f);
    if (st != GP_OK)
        table_free(t);
    return st;
}

static int join(char *out, size_t n, const char *dir, const char *name) {
    int m = snprintf(out, n, "%s/%s", dir, name);
    return m < 0 || (size_t)m >= n;
}

void gp_plot_series_free(gp_plot_series *s) {
    if (!s)
        return;
    free(s->t);
    free(s->x);
    free(s->v);
    free(s->section_t);
    free(s->section_x);
    free(s->section_v);
    memset(s, 0, sizeof *s);
}

gp_status gp_plot_read_det(const char *dir, gp_plot_series *s, gp_error *err) {
    memset(s, 0, sizeof *s);
    char path[GP_PLOT_PATH_MAX];
    table h, p;
    int no_history, no_section;
    if (join(path, sizeof path, dir, "history.csv"))
        return gp_error_set(err, GP_ERR_INVALID, "plot: path too long: %s", dir);
    gp_status st = read_table(path, "t,x,v", 3, &h, &no_history, err);
    if (st != GP_OK)
        return st;
    join(path, sizeof path, dir, "poincare.csv");
    st = read_table(path, "k,t,x,v", 4, &p, &no_section, err);
    if (st != GP_OK) {
        table_free(&h);
        return st;
    }
    if (no_history && no_section)
        return gp_error_set(err, GP_ERR_IO,
                            "plot: %s has neither history.csv nor poincare.csv (gearpi det -o)",
                            dir);
    snprintf(s->label, sizeof s->label, "%s", dir);
    s->n = h.n;
    s->t = h.col[0];
    s->x = h.col[1];
    s->v = h.col[2];
    s->n_section = p.n;
    s->section_t = p.col[1];
    s->section_x = p.col[2];
    s->section_v = p.col[3];
    const double *k = p.col[0];
    if (p.n >= 2 && k[p.n - 1] != k[0])
        s->period = (s->section_t[p.n - 1] - s->section_t[0]) / (k[p.n - 1] - k[0]);
    else if (p.n == 1 && k[0] != 0)
        s->period = s->section_t[0] / k[0];
    free(p.col[0]);
    if (!(s->period > 0) || !isfinite(s->period))
        s->period = 0;
    return GP_OK;
}

/* The header line of path into buf (n bytes); 0, or -1 if the file cannot be read. */
static int first_line(const char *path, char *buf, size_t n) {
    FILE *f = fopen(path, "r");
    if (!f)
        return -1;
    const int ok = fgets(buf, (int)n, f) != NULL;
    fclose(f);
    if (!ok)
        return -1;
    chomp(buf);
    return 0;
}

/* Copy column c of t (n values) into a new array; NULL on no memory. */
static double *column_copy(const table *t, int c) {
    double *p = malloc((size_t)(t->n > 0 ? t->n : 1) * sizeof *p);
    if (p && t->n > 0)
        memcpy(p, t->col[c], (size_t)t->n * sizeof *p);
    return p;
}

gp_status gp_plot_read_det_pairs(const char *dir, gp_plot_series *s, int max, int *n,
                                 gp_error *err) {
    *n = 0;
    char path[GP_PLOT_PATH_MAX], hpath[GP_PLOT_PATH_MAX], line[1024];
    if (join(hpath, sizeof hpath, dir, "history.csv") ||
        join(path, sizeof path, dir, "poincare.csv"))
        return gp_error_set(err, GP_ERR_INVALID, "plot: path too long: %s", dir);
    const char *names;
    if (!first_line(hpath, line, sizeof line) && !strncmp(line, "t,", 2)) {
        names = line + 2;
    } else if (!first_line(path, line, sizeof line) && !strncmp(line, "k,t,", 4)) {
        names = line + 4;
    } else {
        memset(s, 0, sizeof *s);
        return gp_plot_read_det(dir, s, err); /* its own messages */
    }
    if (!strcmp(names, "x,v")) { /* the plane models */
        memset(s, 0, sizeof *s);
        gp_status st = gp_plot_read_det(dir, s, err);
        if (st == GP_OK)
            *n = 1;
        return st;
    }
    /* a d-dimensional response: the coordinates by name, a series per (x_i, v_i) */
    char coord[6][16];
    int d = 0;
    char copy[1024];
    snprintf(copy, sizeof copy, "%s", names);
    char *save = NULL;
    for (char *tok = strtok_r(copy, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        if (d >= 6 || strlen(tok) >= sizeof coord[0])
            return gp_error_set(err, GP_ERR_IO, "plot: %s: more than 6 coordinates or a long "
                                "name in '%s'", dir, line);
        snprintf(coord[d++], sizeof coord[0], "%s", tok);
    }
    char hh[1100], ph[1100];
    snprintf(hh, sizeof hh, "t,%s", names);
    snprintf(ph, sizeof ph, "k,t,%s", names);
    table h, p;
    int no_history, no_section;
    gp_status st = read_table(hpath, hh, d + 1, &h, &no_history, err);
    if (st != GP_OK)
        return st;
    st = read_table(path, ph, d + 2, &p, &no_section, err);
    if (st != GP_OK) {
        table_free(&h);
        return st;
    }
    double period = 0;
    if (p.n >= 2 && p.col[0][p.n - 1] != p.col[0][0])
        period = (p.col[1][p.n - 1] - p.col[1][0]) / (p.col[0][p.n - 1] - p.col[0][0]);
    for (int a = 0; a < d && st == GP_OK; a++) {
        if (coord[a][0] != 'x')
            continue;
        int b = -1;
        for (int q = 0; q < d; q++)
            if (coord[q][0] == 'v' && !strcmp(coord[q] + 1, coord[a] + 1))
                b = q;
        if (b < 0)
            continue;
        if (*n >= max) {
            st = gp_error_set(err, GP_ERR_INVALID, "plot: %s: more than %d (x, v) pairs", dir,
                              max);
            break;
        }
        gp_plot_series *o = &s[(*n)++];
        memset(o, 0, sizeof *o);
        snprintf(o->label, sizeof o->label, "%s, %s", coord[a], coord[b]);
        o->n = h.n;
        o->t = column_copy(&h, 0);
        o->x = column_copy(&h, 1 + a);
        o->v = column_copy(&h, 1 + b);
        o->n_section = p.n;
        o->section_t = column_copy(&p, 1);
        o->section_x = column_copy(&p, 2 + a);
        o->section_v = column_copy(&p, 2 + b);
        o->period = (period > 0 && isfinite(period)) ? period : 0;
        if (!o->t || !o->x || !o->v || !o->section_t || !o->section_x || !o->section_v)
            st = gp_error_set(err, GP_ERR_NOMEM, "plot: no memory for %s", dir);
    }
    if (st == GP_OK && *n == 0)
        st = gp_error_set(err, GP_ERR_IO, "plot: %s: no (x, v) pair of coordinates in '%s'",
                          dir, line);
    if (st != GP_OK) {
        for (int i = 0; i < *n; i++)
            gp_plot_series_free(&s[i]);
        *n = 0;
    }
    table_free(&h);
    table_free(&p);
    return st;
}

/* map.csv into b->map (b->nx, b->nv set); *top is the largest attractor number. */
static gp_status read_map(const char *path, gp_basin *b, int *top, gp_error *err) {
    long cells = (long)b->nx * b->nv;
    b->map = malloc((size_t)cells * sizeof *b->map);
    if (!b->map)
        return gp_error_set(err, GP_ERR_NOMEM, "plot: no memory for %s", path);
    FILE *f = fopen(path, "r");
    if (!f)
        return gp_error_set(err, GP_ERR_IO, "plot: cannot read %s: %s", path, strerror(errno));
    char *line = NULL;
    size_t cap = 0;
    long lineno = 0;
    gp_status st = GP_OK;
    *top = 0;
    while (st == GP_OK && getline(&line, &cap, f) >= 0) {
        chomp(line);
        if (lineno >= b->nv) {
            st = gp_error_set(err, GP_ERR_IO, "plot: %s: more than %d lines (axes.csv)", path,
                              b->nv);
            break;
        }
        const char *p = line;
        for (int ix = 0; ix < b->nx; ix++) {
            char *end;
            errno = 0;
            long a = strtol(p, &end, 10);
            if (end == p || errno || a < 0 || a > 1000000 ||
                (ix < b->nx - 1 ? *end != ',' : *end != '\0')) {
                st = gp_error_set(err, GP_ERR_IO,
                                  "plot: %s:%ld: expected %d attractor numbers (integers >= 0)",
                                  path, lineno + 1, b->nx);
                break;
            }
            b->map[lineno * b->nx + ix] = (int)a;
            if ((int)a > *top)
                *top = (int)a;
            p = end + 1;
        }
        lineno++;
    }
    if (st == GP_OK && ferror(f))
        st = gp_error_set(err, GP_ERR_IO, "plot: reading %s failed", path);
    if (st == GP_OK && lineno != b->nv)
        st = gp_error_set(err, GP_ERR_IO, "plot: %s has %ld lines, axes.csv says %d", path,
                          lineno, b->nv);
    free(line);
    fclose(f);
    return st;
}

gp_status gp_plot_read_basin(const char *dir, gp_basin *b, gp_error *err) {
    memset(b, 0, sizeof *b);
    char path[GP_PLOT_PATH_MAX];
    if (join(path, sizeof path, dir, "axes.csv"))
        return gp_error_set(err, GP_ERR_INVALID, "plot: path too long: %s", dir);

    /* axes.csv: axis,index,value with axis "x" or "v" */
    FILE *f = fopen(path, "r");
    if (!f)
        return gp_error_set(err, GP_ERR_IO, "plot: cannot read %s: %s", path, strerror(errno));
    table ax[2];
    memset(ax, 0, sizeof ax);
    ax[0].ncols = ax[1].ncols = 1;
    char *line = NULL;
    size_t cap = 0;
    long lineno = 0;
    gp_status st = GP_OK;
    while (st == GP_OK && getline(&line, &cap, f) >= 0) {
        lineno++;
        chomp(line);
        if (lineno == 1) {
            if (strcmp(line, "axis,index,value"))
                st = gp_error_set(err, GP_ERR_IO, "plot: %s:1: header 'axis,index,value' expected",
                                  path);
            continue;
        }
        int a = line[0] == 'x' ? 0 : line[0] == 'v' ? 1 : -1;
        double row[2];
        if (a < 0 || line[1] != ',' || parse_row(line + 2, 2, row) ||
            row[0] != (double)ax[a].n)
            st = gp_error_set(err, GP_ERR_IO, "plot: %s:%ld: expected x|v,index,value in order",
                              path, lineno);
        else if (table_push(&ax[a], row + 1))
            st = gp_error_set(err, GP_ERR_NOMEM, "plot: no memory for %s", path);
    }
    free(line);
    fclose(f);
    if (st == GP_OK && (ax[0].n < 1 || ax[1].n < 1 || ax[0].n > 100000 || ax[1].n > 100000))
        st = gp_error_set(err, GP_ERR_IO, "plot: %s: no x or no v coordinates", path);
    if (st != GP_OK) {
        table_free(&ax[0]);
        table_free(&ax[1]);
        return st;
    }
    b->nx = (int)ax[0].n;
    b->nv = (int)ax[1].n;
    b->x = ax[0].col[0];
    b->v = ax[1].col[0];

    /* map.csv: nv lines of nx numbers, no header */
    join(path, sizeof path, dir, "map.csv");
    long cells = (long)b->nx * b->nv;
    int top = 0;
    st = read_map(path, b, &top, err);
    if (st != GP_OK) {
        gp_basin_free(b);
        return st;
    }

    /* attractors.csv: id,period,x,v,fraction */
    join(path, sizeof path, dir, "attractors.csv");
    table at;
    st = read_table(path, "id,period,x,v,fraction", 5, &at, NULL, err);
    if (st != GP_OK) {
        gp_basin_free(b);
        return st;
    }
    if (at.n > 0) {
        b->attractors = calloc((size_t)at.n, sizeof *b->attractors);
        if (!b->attractors)
            st = gp_error_set(err, GP_ERR_NOMEM, "plot: no memory for %s", path);
    }
    for (long i = 0; i < at.n && st == GP_OK; i++) {
        gp_attractor *a = &b->attractors[i];
        a->id = (int)at.col[0][i];
        a->period = (int)at.col[1][i];
        if (a->id != at.col[0][i] || a->id < 1 || a->period < 1)
            st = gp_error_set(err, GP_ERR_IO, "plot: %s:%ld: bad id or period", path, i + 2);
        a->point.x = at.col[2][i];
        a->point.v = at.col[3][i];
        a->cycle[0] = a->point;
        a->fraction = at.col[4][i];
        a->count = lround(a->fraction * (double)cells);
    }
    if (st == GP_OK && top > at.n)
        st = gp_error_set(err, GP_ERR_IO, "plot: map.csv names attractor %d, %s lists %ld", top,
                          path, at.n);
    b->n_attractors = (int)at.n;
    table_free(&at);
    if (st != GP_OK)
        gp_basin_free(b);
    return st;
}
