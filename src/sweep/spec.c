/* The sweep specification (sweep.h): parameter names and values ("a:b:step" or a list),
 * the options of the evaluation, and the [sweep] section of a case file split off from the
 * rest (the case of one point is read a layer up: src/io/sweep_case.c). */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/sweep.h"

void gp_sweep_spec_default(gp_sweep_spec *s) {
    memset(s, 0, sizeof *s);
    s->steady = 1;
    s->steady_tol = 1e-9;
    s->peak_threshold = 0.05;
    s->radius = 0.25;
    s->rice_points = 64;
    s->search_nx = 16;
    s->search_nv = 12;
    s->search_all = 0;
    s->transient = 100;
    s->max_periods = 400;
    s->det_tol = 1e-7;
}

void gp_sweep_spec_free(gp_sweep_spec *s) {
    if (!s)
        return;
    for (int k = 0; k < GP_SWEEP_MAX_PARAMS; k++) {
        free(s->values[k]);
        s->values[k] = NULL;
        s->n_values[k] = 0;
    }
}

static int parse_double(const char *b, const char *e, double *out) {
    while (b < e && isspace((unsigned char)*b))
        b++;
    while (e > b && isspace((unsigned char)e[-1]))
        e--;
    if (b == e || e - b > 63)
        return -1;
    char buf[64];
    memcpy(buf, b, (size_t)(e - b));
    buf[e - b] = '\0';
    char *end;
    errno = 0;
    double v = strtod(buf, &end);
    if (*end || errno || !isfinite(v))
        return -1;
    *out = v;
    return 0;
}

gp_status gp_sweep_parse_values(const char *text, double **values, int *n, gp_error *err) {
    *values = NULL;
    *n = 0;
    if (!text)
        return gp_error_set(err, GP_ERR_CASE, "sweep values: none given");
    const char *c1 = strchr(text, ':');
    if (c1) {
        const char *c2 = strchr(c1 + 1, ':');
        double a, b, step;
        if (!c2 || strchr(c2 + 1, ':') || parse_double(text, c1, &a) ||
            parse_double(c1 + 1, c2, &b) || parse_double(c2 + 1, text + strlen(text), &step))
            return gp_error_set(err, GP_ERR_CASE,
                                "sweep values '%s': expected FIRST:LAST:STEP (e.g. 0.5:1.5:0.01) "
                                "or a list (0.5, 0.75, 1)",
                                text);
        if (step == 0.0 || (b - a) / step < 0.0)
            return gp_error_set(err, GP_ERR_CASE,
                                "sweep values '%s': the step must be nonzero and lead from %g "
                                "to %g",
                                text, a, b);
        double count = floor((b - a) / step + 1e-9) + 1.0;
        if (!(count <= GP_SWEEP_MAX_VALUES))
            return gp_error_set(err, GP_ERR_CASE, "sweep values '%s': %.0f values, at most %d",
                                text, count, GP_SWEEP_MAX_VALUES);
        int m = (int)count;
        double *v = malloc((size_t)m * sizeof *v);
        if (!v)
            return gp_error_set(err, GP_ERR_NOMEM, "sweep values: out of memory");
        for (int i = 0; i < m; i++)
            v[i] = a + (double)i * step; /* no accumulated rounding */
        *values = v;
        *n = m;
        return GP_OK;
    }
    int m = 1;
    for (const char *p = text; *p; p++)
        m += *p == ',';
    if (m > GP_SWEEP_MAX_VALUES)
        return gp_error_set(err, GP_ERR_CASE, "sweep values: %d values, at most %d", m,
                            GP_SWEEP_MAX_VALUES);
    double *v = malloc((size_t)m * sizeof *v);
    if (!v)
        return gp_error_set(err, GP_ERR_NOMEM, "sweep values: out of memory");
    const char *b = text;
    for (int i = 0; i < m; i++) {
        const char *e = strchr(b, ',');
        if (!e)
            e = b + strlen(b);
        if (parse_double(b, e, &v[i])) {
            free(v);
            return gp_error_set(err, GP_ERR_CASE,
                                "sweep values '%s': item %d is not a number (expected a list "
                                "0.5, 0.75, 1 or FIRST:LAST:STEP)",
                                text, i + 1);
        }
        b = e + 1;
    }
    *values = v;
    *n = m;
    return GP_OK;
}

static gp_status set_param(gp_sweep_spec *s, int k, const char *value, gp_error *err) {
    const char *b = value;
    while (isspace((unsigned char)*b))
        b++;
    size_t n = strlen(b);
    while (n && isspace((unsigned char)b[n - 1]))
        n--;
    const char *dot = memchr(b, '.', n);
    if (n == 0 || n >= GP_SWEEP_KEY_MAX || !dot || dot == b || dot == b + n - 1)
        return gp_error_set(err, GP_ERR_CASE,
                            "sweep.param%s = '%s': expected a case key SECTION.KEY, e.g. "
                            "model.omega or noise.S0",
                            k ? "2" : "", value);
    for (size_t i = 0; i < n; i++) {
        unsigned char ch = (unsigned char)b[i];
        if (!(isalnum(ch) || ch == '_' || ch == '.'))
            return gp_error_set(err, GP_ERR_CASE, "sweep.param%s = '%s': not a case key",
                                k ? "2" : "", value);
        s->param[k][i] = (char)tolower(ch);
    }
    s->param[k][n] = '\0';
    if (!strncmp(s->param[k], "sweep.", 6))
        return gp_error_set(err, GP_ERR_CASE, "sweep.param%s = '%s': a sweep key cannot be swept",
                            k ? "2" : "", value);
    return GP_OK;
}

static gp_status get_number(const char *key, const char *value, double lo, double hi,
                            double *out, gp_error *err) {
    double v;
    if (parse_double(value, value + strlen(value), &v) || !(v >= lo && v <= hi))
        return gp_error_set(err, GP_ERR_CASE, "sweep.%s = '%s': need a number in [%g, %g]", key,
                            value, lo, hi);
    *out = v;
    return GP_OK;
}

static gp_status get_int(const char *key, const char *value, int lo, int hi, int *out,
                         gp_error *err) {
    double v;
    if (parse_double(value, value + strlen(value), &v) || v != floor(v) || v < lo || v > hi)
        return gp_error_set(err, GP_ERR_CASE, "sweep.%s = '%s': need a whole number %d..%d", key,
                            value, lo, hi);
    *out = (int)v;
    return GP_OK;
}

gp_status gp_sweep_spec_set(gp_sweep_spec *s, const char *key, const char *value,
                            gp_error *err) {
    char k[GP_SWEEP_KEY_MAX];
    size_t n = strlen(key);
    if (n >= sizeof k)
        return gp_error_set(err, GP_ERR_CASE, "sweep.%s: unknown sweep key", key);
    for (size_t i = 0; i <= n; i++)
        k[i] = (char)tolower((unsigned char)key[i]);
    if (!strcmp(k, "param") || !strcmp(k, "param2")) {
        int idx = k[5] == '2';
        gp_status st = set_param(s, idx, value, err);
        if (st == GP_OK && s->n_params < idx + 1)
            s->n_params = idx + 1;
        return st;
    }
    if (!strcmp(k, "values") || !strcmp(k, "values2")) {
        int idx = k[6] == '2';
        double *v;
        int m;
        gp_status st = gp_sweep_parse_values(value, &v, &m, err);
        if (st != GP_OK) {
            if (err)
                gp_error_prefix(err, "sweep.%s", k);
            return st;
        }
        free(s->values[idx]);
        s->values[idx] = v;
        s->n_values[idx] = m;
        return GP_OK;
    }
    if (!strcmp(k, "method")) {
        char m[32];
        snprintf(m, sizeof m, "%s", value);
        for (char *p = m; *p; p++)
            *p = (char)tolower((unsigned char)*p);
        if (!strcmp(m, "steady"))
            s->steady = 1;
        else if (!strcmp(m, "stepping"))
            s->steady = 0;
        else
            return gp_error_set(err, GP_ERR_CASE,
                                "sweep.method = '%s': steady (the periodic steady state, "
                                "stepping if it fails) or stepping (the case's [time])",
                                value);
        return GP_OK;
    }
    if (!strcmp(k, "steady_tol"))
        return get_number(k, value, 1e-15, 1e-2, &s->steady_tol, err);
    if (!strcmp(k, "peak_threshold"))
        return get_number(k, value, 0.0, 1.0, &s->peak_threshold, err);
    if (!strcmp(k, "radius"))
        return get_number(k, value, 1e-12, 1e6, &s->radius, err);
    if (!strcmp(k, "rice_points"))
        return get_int(k, value, 16, 4096, &s->rice_points, err);
    if (!strcmp(k, "search")) {
        const char *comma = strchr(value, ',');
        double a, b;
        if (!comma || parse_double(value, comma, &a) ||
            parse_double(comma + 1, value + strlen(value), &b) || a != floor(a) ||
            b != floor(b) || a < 1 || b < 1 || a > 1000 || b > 1000)
            return gp_error_set(err, GP_ERR_CASE,
                                "sweep.search = '%s': start states per axis NX, NV (1..1000)",
                                value);
        s->search_nx = (int)a;
        s->search_nv = (int)b;
        return GP_OK;
    }
    if (!strcmp(k, "search_all"))
        return get_int(k, value, 0, 1, &s->search_all, err);
    if (!strcmp(k, "transient"))
        return get_int(k, value, 0, 1000000, &s->transient, err);
    if (!strcmp(k, "max_periods"))
        return get_int(k, value, 2 * GP_DET_MAX_ORDER, 1000000, &s->max_periods, err);
    if (!strcmp(k, "det_tol"))
        return get_number(k, value, 1e-14, 1.0, &s->det_tol, err);
    return gp_error_set(err, GP_ERR_CASE,
                        "sweep.%s: unknown sweep key (known: param values param2 values2 method "
                        "steady_tol peak_threshold radius rice_points search search_all "
                        "transient max_periods det_tol)",
                        key);
}

gp_status gp_sweep_spec_check(const gp_sweep_spec *s, gp_error *err) {
    if (s->n_params < 1 || !s->param[0][0])
        return gp_error_set(err, GP_ERR_CASE,
                            "no sweep parameter: give sweep.param (e.g. --set "
                            "sweep.param=model.omega --set sweep.values=0.5:1.5:0.01)");
    for (int k = 0; k < s->n_params; k++) {
        if (!s->param[k][0])
            return gp_error_set(err, GP_ERR_CASE, "sweep.values2 given without sweep.param2");
        if (s->n_values[k] < 1)
            return gp_error_set(err, GP_ERR_CASE, "sweep.%s (%s): no values given",
                                k ? "values2" : "values", s->param[k]);
    }
    if (s->n_params < 2 && s->n_values[1] > 0)
        return gp_error_set(err, GP_ERR_CASE, "sweep.values2 given without sweep.param2");
    if (s->n_params == 2 && !strcmp(s->param[0], s->param[1]))
        return gp_error_set(err, GP_ERR_CASE, "sweep.param and sweep.param2 are both %s",
                            s->param[0]);
    if (gp_sweep_n_points(s) > GP_SWEEP_MAX_POINTS)
        return gp_error_set(err, GP_ERR_CASE, "sweep of %ld points: at most %ld",
                            gp_sweep_n_points(s), GP_SWEEP_MAX_POINTS);
    return GP_OK;
}

char *gp_sweep_spec_format(const gp_sweep_spec *s) {
    size_t cap = 2048;
    char *t = malloc(cap);
    if (!t)
        return NULL;
    int n = snprintf(t, cap,
                     "param = %s\nparam2 = %s\nmethod = %s\nsteady_tol = %.17g\n"
                     "peak_threshold = %.17g\nradius = %.17g\nrice_points = %d\n"
                     "search = %d, %d\nsearch_all = %d\ntransient = %d\nmax_periods = %d\n"
                     "det_tol = %.17g\n",
                     s->param[0], s->n_params > 1 ? s->param[1] : "", s->steady ? "steady" : "stepping",
                     s->steady_tol, s->peak_threshold, s->radius, s->rice_points, s->search_nx,
                     s->search_nv, s->search_all, s->transient, s->max_periods, s->det_tol);
    if (n < 0 || (size_t)n >= cap) {
        free(t);
        return NULL;
    }
    return t;
}

long gp_sweep_n_points(const gp_sweep_spec *s) {
    long n1 = s->n_values[0];
    long n2 = s->n_params > 1 ? s->n_values[1] : 1;
    return n1 * n2;
}

void gp_sweep_point_values(const gp_sweep_spec *s, long index, double v[2]) {
    long n1 = s->n_values[0];
    v[0] = s->values[0][index % n1];
    v[1] = s->n_params > 1 ? s->values[1][index / n1] : 0.0;
}

/* ---- [sweep] in a case file ----------------------------------------------------- */

/* The section name of a "[name]" line (trimmed, lower case) into out, or -1. */
static int section_of(const char *b, const char *e, char *out, size_t n) {
    while (b < e && isspace((unsigned char)*b))
        b++;
    if (b == e || *b != '[')
        return -1;
    const char *close = memchr(b, ']', (size_t)(e - b));
    if (!close)
        return -1;
    b++;
    while (b < close && isspace((unsigned char)*b))
        b++;
    const char *c = close;
    while (c > b && isspace((unsigned char)c[-1]))
        c--;
    size_t len = (size_t)(c - b);
    if (len >= n)
        len = n - 1;
    for (size_t i = 0; i < len; i++)
        out[i] = (char)tolower((unsigned char)b[i]);
    out[len] = '\0';
    return 0;
}

gp_status gp_sweep_split_text(const char *text, const char *name, gp_sweep_spec *s,
                              char **rest, gp_error *err) {
    *rest = NULL;
    size_t len = strlen(text);
    char *out = malloc(len + 1);
    if (!out)
        return gp_error_set(err, GP_ERR_NOMEM, "out of memory");
    size_t o = 0;
    int in_sweep = 0, line = 0;
    for (const char *b = text; *b;) {
        const char *e = strchr(b, '\n');
        const char *end = e ? e : b + strlen(b);
        line++;
        char sec[64];
        if (section_of(b, end, sec, sizeof sec) == 0)
            in_sweep = !strcmp(sec, "sweep");
        if (!in_sweep) {
            memcpy(out + o, b, (size_t)(end - b));
            o += (size_t)(end - b);
        } else {
            /* a key = value line of [sweep]; comments and blank lines pass */
            const char *p = b;
            while (p < end && isspace((unsigned char)*p))
                p++;
            if (p < end && *p != ';' && *p != '#' && *p != '[') {
                const char *eq = memchr(p, '=', (size_t)(end - p));
                const char *vb = eq ? eq + 1 : NULL, *ve = end;
                if (eq) { /* an inline comment: " ;" or " #" */
                    for (const char *q = vb; q < end; q++)
                        if ((*q == ';' || *q == '#') && q > vb && isspace((unsigned char)q[-1])) {
                            ve = q;
                            break;
                        }
                }
                char key[GP_SWEEP_KEY_MAX], val[1024];
                const char *kb = p, *ke = eq ? eq : end;
                while (ke > kb && isspace((unsigned char)ke[-1]))
                    ke--;
                while (vb && vb < ve && isspace((unsigned char)*vb))
                    vb++;
                while (vb && ve > vb && isspace((unsigned char)ve[-1]))
                    ve--;
                if (!eq || ke == kb || (size_t)(ke - kb) >= sizeof key ||
                    (size_t)(ve - vb) >= sizeof val) {
                    free(out);
                    return gp_error_set(err, GP_ERR_CASE,
                                        "%s:%d: [sweep]: expected key = value", name, line);
                }
                memcpy(key, kb, (size_t)(ke - kb));
                key[ke - kb] = '\0';
                memcpy(val, vb, (size_t)(ve - vb));
                val[ve - vb] = '\0';
                gp_status st = gp_sweep_spec_set(s, key, val, err);
                if (st != GP_OK) {
                    free(out);
                    if (err)
                        gp_error_prefix(err, "%s:%d", name, line);
                    return st;
                }
            }
        }
        if (e)
            out[o++] = '\n';
        b = e ? e + 1 : end;
    }
    out[o] = '\0';
    *rest = out;
    return GP_OK;
}
