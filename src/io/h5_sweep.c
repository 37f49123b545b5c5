/* The HDF5 file of a parameter sweep (sweep.h, gp_sweep_data; layout in docs/SWEEP.md):
 * the sweep's identity as root attributes (the case text as the dataset /case), the
 * parameter values, one record row per point with its done flag, status, evaluation
 * counter, rank and cost, the messages of the failed points, and the deterministic branches
 * of both directions. Written like the results
 * (h5_write.c): built in memory with the core driver, written to PATH.tmp.<pid>, fsynced
 * and renamed onto PATH, so an interruption at any moment leaves either the old or the new
 * file. HDF5 C API 1.10. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "gearpi/sweep.h"
#include "io/h5_impl.h"

#define SWEEP_FORMAT "gearpi-sweep"
/* 2: /points/status and /points/message (failed points); 1 (read too): every done point ok */
#define SWEEP_FORMAT_VERSION 2

typedef struct sw {
    const char *path;
    gp_error *err;
    int failed;
} sw;

static void fail(sw *w, const char *what, const char *name) {
    if (w->failed)
        return;
    char h5[512];
    gp_h5_take_message(h5, sizeof h5);
    gp_error_set(w->err, GP_ERR_IO, "%s '%s': %s %s%s%s%s", w->path ? "sweep file" : "sweep",
                 w->path ? w->path : "", what, name, h5[0] ? " (HDF5: " : "", h5, h5[0] ? ")" : "");
    w->failed = 1;
}

/* A fixed-length NUL-terminated ASCII string type of size bytes. */
static hid_t str_type(size_t size) {
    return gp_h5_string_type(size, H5T_CSET_ASCII);
}

static void put_attr(sw *w, hid_t loc, const char *name, hid_t ft, hid_t mt, const void *v) {
    if (w->failed)
        return;
    if (gp_h5_put_attr(loc, name, ft, mt, 0, NULL, v) < 0)
        fail(w, "cannot write attribute", name);
}

static void put_attr_str(sw *w, hid_t loc, const char *name, const char *s) {
    hid_t t = str_type(strlen(s) + 1);
    if (t < 0)
        fail(w, "cannot make a string type for", name);
    put_attr(w, loc, name, t, t, s);
    if (t >= 0)
        H5Tclose(t);
}

static void put_attr_int(sw *w, hid_t loc, const char *name, int v) {
    put_attr(w, loc, name, H5T_STD_I32LE, H5T_NATIVE_INT, &v);
}

/* A one-line-per-entry string list attribute "columns". */
static void put_columns(sw *w, hid_t d, const char *const *names, int n) {
    size_t len = 1;
    for (int i = 0; i < n; i++)
        len += strlen(names[i]) + 1;
    char *s = malloc(len);
    if (!s) {
        fail(w, "out of memory for", "columns");
        return;
    }
    s[0] = '\0';
    for (int i = 0; i < n; i++) {
        strcat(s, names[i]);
        if (i + 1 < n)
            strcat(s, ",");
    }
    put_attr_str(w, d, "columns", s);
    free(s);
}

static hid_t put_dset(sw *w, hid_t loc, const char *name, hid_t ft, hid_t mt, int rank,
                      const hsize_t *dims, const void *data) {
    if (w->failed)
        return -1;
    hid_t sp = H5Screate_simple(rank, dims, NULL);
    hid_t d = sp < 0 ? -1 : H5Dcreate2(loc, name, ft, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    hsize_t n = 1;
    for (int i = 0; i < rank; i++)
        n *= dims[i];
    if (d < 0 || (n > 0 && H5Dwrite(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0))
        fail(w, "cannot write dataset", name);
    if (sp >= 0)
        H5Sclose(sp);
    return d;
}

static void put_doubles(sw *w, hid_t loc, const char *name, int rank, const hsize_t *dims,
                        const double *data, const char *const *columns, int n_columns) {
    hid_t d = put_dset(w, loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, rank, dims, data);
    if (d >= 0 && columns)
        put_columns(w, d, columns, n_columns);
    if (d >= 0)
        H5Dclose(d);
}

static void put_ints(sw *w, hid_t loc, const char *name, hsize_t n, const int *data) {
    hid_t d = put_dset(w, loc, name, H5T_STD_I32LE, H5T_NATIVE_INT, 1, &n, data);
    if (d >= 0)
        H5Dclose(d);
}

static void put_text(sw *w, hid_t loc, const char *name, const char *s) {
    if (w->failed)
        return;
    hid_t t = str_type(strlen(s) + 1), sp = H5Screate(H5S_SCALAR);
    hid_t d = t < 0 || sp < 0 ? -1 : H5Dcreate2(loc, name, t, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (d < 0 || H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, s) < 0)
        fail(w, "cannot write dataset", name);
    gp_h5_close_ids((hid_t[]){d, sp, t}, 3);
}

/* The messages of the failed points (done, status not GP_OK) in point order, as a 1-D
 * dataset of fixed-length strings (as long as the longest; no entries if none failed). */
static void put_messages(sw *w, hid_t loc, const gp_sweep_data *d) {
    if (w->failed)
        return;
    size_t len = 1;
    hsize_t n = 0;
    for (long i = 0; i < d->n_points; i++)
        if (d->done[i] && d->status[i] != GP_OK) {
            size_t l = d->message[i] ? strlen(d->message[i]) + 1 : 1;
            len = l > len ? l : len;
            n++;
        }
    char *buf = calloc(n > 0 ? (size_t)n : 1, len);
    if (!buf) {
        fail(w, "out of memory for", "/points/message");
        return;
    }
    size_t k = 0;
    for (long i = 0; i < d->n_points; i++)
        if (d->done[i] && d->status[i] != GP_OK) {
            if (d->message[i])
                memcpy(buf + k * len, d->message[i], strlen(d->message[i]));
            k++;
        }
    hid_t t = str_type(len);
    if (t < 0)
        fail(w, "cannot make a string type for", "message");
    hid_t ds = put_dset(w, loc, "message", t, t, 1, &n, buf);
    if (ds >= 0)
        H5Dclose(ds);
    if (t >= 0)
        H5Tclose(t);
    free(buf);
}

static void build(sw *w, hid_t f, const gp_sweep_data *d) {
    const gp_sweep_spec *s = &d->spec;
    put_attr_str(w, f, "format", SWEEP_FORMAT);
    put_attr_int(w, f, "format_version", SWEEP_FORMAT_VERSION);
    put_attr_str(w, f, "version", d->version);
    put_attr_str(w, f, "case_name", d->case_name);
    put_attr_str(w, f, "sets", d->sets);
    put_attr_str(w, f, "sweep", d->spec_text);
    put_attr_int(w, f, "n_params", s->n_params);
    put_attr_str(w, f, "param", s->param[0]);
    put_attr_str(w, f, "param2", s->n_params > 1 ? s->param[1] : "");
    put_text(w, f, "case", d->case_text);
    hsize_t n1 = (hsize_t)s->n_values[0], n2 = (hsize_t)d->n_rows, N = (hsize_t)d->n_points;
    put_doubles(w, f, "values1", 1, &n1, s->values[0], NULL, 0);
    if (s->n_params > 1)
        put_doubles(w, f, "values2", 1, &n2, s->values[1], NULL, 0);
    hid_t g = w->failed ? -1 : H5Gcreate2(f, "points", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (!w->failed && g < 0)
        fail(w, "cannot create group", "/points");
    hsize_t rd[2] = {N, GP_SWEEP_REC_COUNT};
    const char *nd_names[GP_SWEEP_REC_COUNT]; /* a d-dimensional record: its columns first */
    for (int k = 0; k < GP_SWEEP_REC_COUNT; k++)
        nd_names[k] = k < GP_SWEEP_ND_REC_COUNT ? gp_sweep_nd_record_names[k] : "unused";
    if (d->nd)
        put_attr_str(w, f, "record_kind", "nd");
    put_doubles(w, g, "record", 2, rd, d->record, d->nd ? nd_names : gp_sweep_record_names,
                GP_SWEEP_REC_COUNT);
    put_ints(w, g, "done", N, d->done);
    put_ints(w, g, "status", N, d->status);
    put_messages(w, g, d);
    put_ints(w, g, "evaluations", N, d->evaluations);
    put_ints(w, g, "rank", N, d->rank);
    put_doubles(w, g, "cost", 1, &N, d->cost, NULL, 0);
    if (g >= 0)
        H5Gclose(g);
    g = w->failed ? -1 : H5Gcreate2(f, "det", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (!w->failed && g < 0)
        fail(w, "cannot create group", "/det");
    hsize_t dd[4] = {n2, n1, GP_SWEEP_MAX_BRANCHES, GP_SWEEP_DET_COUNT};
    /* a d-dimensional sweep's branches: their columns named by the coordinates, which the
       attribute coordinates of /det keeps (comma-separated) */
    char nd_det[GP_SWEEP_DET_COUNT][GP_SWEEP_DET_NAME_MAX], coords[GP_SWEEP_DET_ND_MAX_DIM * 8];
    const char *det_names[GP_SWEEP_DET_COUNT];
    coords[0] = '\0';
    if (d->nd) {
        gp_sweep_det_nd_names(d->det_dim, (const char(*)[8])d->det_coord, nd_det);
        for (int a = 0; a < d->det_dim && a < GP_SWEEP_DET_ND_MAX_DIM; a++)
            snprintf(coords + strlen(coords), sizeof coords - strlen(coords), "%s%.7s",
                     a ? "," : "", d->det_coord[a]);
    }
    for (int k = 0; k < GP_SWEEP_DET_COUNT; k++)
        det_names[k] = d->nd ? nd_det[k] : gp_sweep_det_names[k];
    if (d->nd && g >= 0)
        put_attr_str(w, g, "coordinates", coords);
    put_ints(w, g, "done", n2, d->det_done);
    put_doubles(w, g, "up", 4, dd, d->det_up, det_names, GP_SWEEP_DET_COUNT);
    put_doubles(w, g, "down", 4, dd, d->det_down, det_names, GP_SWEEP_DET_COUNT);
    if (g >= 0)
        H5Gclose(g);
}

gp_status gp_sweep_write_h5(const gp_sweep_data *d, const char *path, gp_error *err) {
    if (!d || !path || !path[0])
        return gp_error_set(err, GP_ERR_INVALID, "write sweep: no data or no path");
    size_t len = strlen(path) + 32;
    char *tmp = malloc(len);
    if (!tmp)
        return gp_error_set(err, GP_ERR_NOMEM, "write sweep: out of memory");
    snprintf(tmp, len, "%s.tmp.%ld", path, (long)getpid());
    sw w = {path, err, 0};
    gp_h5_quiet q;
    gp_h5_quiet_begin(&q);
    hid_t fapl = gp_h5_file_access();
    if (fapl < 0 || H5Pset_fapl_core(fapl, (size_t)1 << 20, 0) < 0)
        fail(&w, "cannot set up", "the file in memory");
    hid_t f = w.failed ? -1 : H5Fcreate(tmp, H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    if (!w.failed && f < 0)
        fail(&w, "cannot create", "the file in memory");
    build(&w, f, d);
    unsigned char *image = NULL;
    ssize_t size = 0;
    if (!w.failed && H5Fflush(f, H5F_SCOPE_GLOBAL) < 0)
        fail(&w, "cannot flush", "the file in memory");
    if (!w.failed && (size = H5Fget_file_image(f, NULL, 0)) <= 0)
        fail(&w, "cannot take", "the file image");
    if (!w.failed && !(image = malloc((size_t)size)))
        fail(&w, "out of memory for", "the file image");
    if (!w.failed && H5Fget_file_image(f, image, (size_t)size) != size)
        fail(&w, "cannot take", "the file image");
    if (f >= 0)
        H5Fclose(f);
    if (fapl >= 0)
        H5Pclose(fapl);
    gp_h5_quiet_end(&q);
    if (!w.failed) {
        int e = gp_h5_write_file(tmp, image, (size_t)size, 1);
        if (e)
            w.failed = 1, gp_error_set(err, GP_ERR_IO, "cannot write '%s': %s", tmp, strerror(e));
        else if (rename(tmp, path) < 0) {
            w.failed = 1;
            gp_error_set(err, GP_ERR_IO, "cannot rename '%s' onto '%s': %s", tmp, path,
                         strerror(errno));
            unlink(tmp);
        }
    }
    free(image);
    free(tmp);
    return w.failed ? (err ? err->status : GP_ERR_IO) : GP_OK;
}

/* ---- reading ------------------------------------------------------------------------ */

/* A fixed-length string: the attribute (attr 1) or the dataset (attr 0) name of loc, as a
 * malloc'ed C string (NULL, recorded as the failure, when it cannot be read). */
static char *get_string(sw *w, hid_t loc, const char *name, int attr) {
    if (w->failed)
        return NULL;
    hid_t o = attr ? H5Aopen(loc, name, H5P_DEFAULT) : H5Dopen2(loc, name, H5P_DEFAULT);
    hid_t t = o < 0 ? -1 : attr ? H5Aget_type(o) : H5Dget_type(o);
    char *s = NULL;
    if (t >= 0 && H5Tget_class(t) == H5T_STRING && !H5Tis_variable_str(t)) {
        size_t n = H5Tget_size(t);
        hid_t mt = str_type(n + 1);
        s = mt < 0 ? NULL : calloc(n + 1, 1);
        herr_t rd = !s    ? 0
                    : attr ? H5Aread(o, mt, s)
                           : H5Dread(o, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, s);
        if (rd < 0) {
            free(s);
            s = NULL;
        }
        if (mt >= 0)
            H5Tclose(mt);
    }
    if (t >= 0)
        H5Tclose(t);
    if (o >= 0)
        attr ? H5Aclose(o) : H5Dclose(o);
    if (!s)
        fail(w, attr ? "cannot read the string attribute" : "cannot read the text", name);
    return s;
}

static char *get_attr_str(sw *w, hid_t loc, const char *name) {
    return get_string(w, loc, name, 1);
}

static int get_attr_int(sw *w, hid_t loc, const char *name) {
    int v = 0;
    if (w->failed)
        return 0;
    hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
    if (a < 0 || H5Aread(a, H5T_NATIVE_INT, &v) < 0)
        fail(w, "cannot read the attribute", name);
    if (a >= 0)
        H5Aclose(a);
    return v;
}

/* Read a dataset of exactly n elements (any shape) into buf. */
static void get_data(sw *w, hid_t loc, const char *name, hid_t mt, hsize_t n, void *buf) {
    if (w->failed)
        return;
    hid_t d = H5Dopen2(loc, name, H5P_DEFAULT);
    hid_t sp = d < 0 ? -1 : H5Dget_space(d);
    hssize_t m = sp < 0 ? -1 : H5Sget_simple_extent_npoints(sp);
    if (m < 0 || (hsize_t)m != n)
        fail(w, "wrong size or missing dataset", name);
    else if (n > 0 && H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0)
        fail(w, "cannot read dataset", name);
    if (sp >= 0)
        H5Sclose(sp);
    if (d >= 0)
        H5Dclose(d);
}

static hsize_t dset_size(hid_t loc, const char *name) {
    hid_t d = H5Dopen2(loc, name, H5P_DEFAULT);
    hid_t sp = d < 0 ? -1 : H5Dget_space(d);
    hssize_t m = sp < 0 ? -1 : H5Sget_simple_extent_npoints(sp);
    if (sp >= 0)
        H5Sclose(sp);
    if (d >= 0)
        H5Dclose(d);
    return m < 0 ? 0 : (hsize_t)m;
}

/* /points/message into the failed points' messages (after /points/done and status). */
static void get_messages(sw *w, hid_t f, gp_sweep_data *d) {
    if (w->failed)
        return;
    long n_failed = 0;
    for (long i = 0; i < d->n_points; i++) {
        if (d->status[i] < 0 || d->status[i] >= GP_STATUS_COUNT ||
            (d->status[i] != GP_OK && !d->done[i])) {
            fail(w, "bad entry of dataset", "points/status");
            return;
        }
        n_failed += d->status[i] != GP_OK;
    }
    hid_t ds = H5Dopen2(f, "points/message", H5P_DEFAULT);
    hid_t t = ds < 0 ? -1 : H5Dget_type(ds);
    size_t len = t >= 0 && H5Tget_class(t) == H5T_STRING && !H5Tis_variable_str(t)
                     ? H5Tget_size(t)
                     : 0;
    if (t >= 0)
        H5Tclose(t);
    if (ds >= 0)
        H5Dclose(ds);
    if (len == 0 || len > GP_ERROR_MESSAGE_MAX) {
        fail(w, "missing or bad dataset", "points/message");
        return;
    }
    hid_t mt = str_type(len + 1);
    char *buf = mt < 0 ? NULL : calloc((size_t)(n_failed > 0 ? n_failed : 1), len + 1);
    if (!buf)
        fail(w, "out of memory for", "points/message");
    else
        get_data(w, f, "points/message", mt, (hsize_t)n_failed, buf);
    long k = 0;
    for (long i = 0; !w->failed && i < d->n_points; i++) {
        if (d->status[i] == GP_OK)
            continue;
        const char *m = buf + (size_t)k++ * (len + 1);
        size_t l = strnlen(m, len);
        d->message[i] = malloc(l + 1);
        if (!d->message[i]) {
            fail(w, "out of memory for", "points/message");
            break;
        }
        memcpy(d->message[i], m, l);
        d->message[i][l] = '\0';
    }
    free(buf);
    if (mt >= 0)
        H5Tclose(mt);
}

/* Rebuild the options from the canonical "key = value" lines. */
static gp_status parse_spec_text(const char *text, gp_sweep_spec *s, gp_error *err) {
    for (const char *b = text; *b;) {
        const char *e = strchr(b, '\n');
        size_t n = e ? (size_t)(e - b) : strlen(b);
        char line[1024];
        if (n >= sizeof line)
            return gp_error_set(err, GP_ERR_IO, "sweep options: line too long");
        memcpy(line, b, n);
        line[n] = '\0';
        char *eq = strstr(line, " = ");
        if (eq) {
            *eq = '\0';
            const char *v = eq + 3;
            if (*v) {
                gp_status st = gp_sweep_spec_set(s, line, v, err);
                if (st != GP_OK)
                    return st;
            }
        }
        b = e ? e + 1 : b + n;
    }
    return GP_OK;
}

gp_status gp_sweep_read_h5(const char *path, gp_sweep_data *d, gp_error *err) {
    memset(d, 0, sizeof *d);
    sw w = {path, err, 0};
    gp_h5_quiet q;
    gp_h5_quiet_begin(&q);
    hid_t fapl = gp_h5_file_access();
    hid_t f = fapl < 0 ? -1 : H5Fopen(path, H5F_ACC_RDONLY, fapl);
    if (fapl >= 0)
        H5Pclose(fapl);
    if (f < 0) {
        fail(&w, "cannot open", "as HDF5");
        gp_h5_quiet_end(&q);
        return GP_ERR_IO;
    }
    char *format = get_attr_str(&w, f, "format");
    if (!w.failed && strcmp(format, SWEEP_FORMAT))
        fail(&w, "not a sweep file: format is", format);
    int fv = get_attr_int(&w, f, "format_version");
    if (!w.failed && fv != SWEEP_FORMAT_VERSION && fv != 1)
        fail(&w, "unknown format_version of", "the sweep layout");
    char *version = get_attr_str(&w, f, "version");
    char *name = get_attr_str(&w, f, "case_name");
    char *sets = get_attr_str(&w, f, "sets");
    char *spec_text = get_attr_str(&w, f, "sweep");
    int n_params = get_attr_int(&w, f, "n_params");
    char *case_text = get_string(&w, f, "case", 0);
    gp_sweep_spec spec;
    gp_sweep_spec_default(&spec);
    gp_status st = GP_OK;
    if (!w.failed && (n_params < 1 || n_params > 2))
        fail(&w, "bad n_params in", "the root attributes");
    if (!w.failed && (st = parse_spec_text(spec_text, &spec, err)) != GP_OK)
        w.failed = 1;
    for (int k = 0; k < n_params && !w.failed; k++) {
        const char *vn = k ? "values2" : "values1";
        hsize_t n = dset_size(f, vn);
        if (n < 1 || n > GP_SWEEP_MAX_VALUES) {
            fail(&w, "missing or bad dataset", vn);
            break;
        }
        spec.values[k] = malloc((size_t)n * sizeof(double));
        if (!spec.values[k]) {
            fail(&w, "out of memory for", vn);
            break;
        }
        spec.n_values[k] = (int)n;
        get_data(&w, f, vn, H5T_NATIVE_DOUBLE, n, spec.values[k]);
    }
    spec.n_params = n_params;
    if (!w.failed && gp_sweep_spec_check(&spec, err) != GP_OK)
        w.failed = 1;
    if (!w.failed && gp_sweep_data_init(d, &spec, version, name, case_text, sets, err) != GP_OK)
        w.failed = 1;
    if (!w.failed && H5Aexists(f, "record_kind") > 0) { /* "nd": a d-dimensional sweep */
        char *kind = get_attr_str(&w, f, "record_kind");
        if (!w.failed && strcmp(kind, "nd"))
            fail(&w, "unknown record_kind", kind);
        d->nd = 1;
        free(kind);
    }
    if (!w.failed) {
        hsize_t N = (hsize_t)d->n_points, n1 = (hsize_t)spec.n_values[0];
        hsize_t det = (hsize_t)d->n_rows * n1 * GP_SWEEP_MAX_BRANCHES * GP_SWEEP_DET_COUNT;
        get_data(&w, f, "points/record", H5T_NATIVE_DOUBLE, N * GP_SWEEP_REC_COUNT, d->record);
        get_data(&w, f, "points/done", H5T_NATIVE_INT, N, d->done);
        if (fv >= 2) {
            get_data(&w, f, "points/status", H5T_NATIVE_INT, N, d->status);
            get_messages(&w, f, d);
        }
        get_data(&w, f, "points/evaluations", H5T_NATIVE_INT, N, d->evaluations);
        get_data(&w, f, "points/rank", H5T_NATIVE_INT, N, d->rank);
        get_data(&w, f, "points/cost", H5T_NATIVE_DOUBLE, N, d->cost);
        get_data(&w, f, "det/done", H5T_NATIVE_INT, (hsize_t)d->n_rows, d->det_done);
        get_data(&w, f, "det/up", H5T_NATIVE_DOUBLE, det, d->det_up);
        get_data(&w, f, "det/down", H5T_NATIVE_DOUBLE, det, d->det_down);
        if (!w.failed && d->nd && H5Aexists_by_name(f, "det", "coordinates", H5P_DEFAULT) > 0) {
            hid_t g = H5Gopen2(f, "det", H5P_DEFAULT);
            char *coords = g >= 0 ? get_attr_str(&w, g, "coordinates") : NULL;
            if (g >= 0)
                H5Gclose(g);
            d->det_dim = 0;
            for (char *save = NULL, *c = coords ? strtok_r(coords, ",", &save) : NULL;
                 c && d->det_dim < GP_SWEEP_DET_ND_MAX_DIM; c = strtok_r(NULL, ",", &save))
                snprintf(d->det_coord[d->det_dim++], 8, "%.7s", c);
            free(coords);
        }
        if (!w.failed && strcmp(d->spec_text, spec_text))
            fail(&w, "the stored options do not read back:", spec_text);
    }
    H5Fclose(f);
    gp_h5_quiet_end(&q);
    gp_sweep_spec_free(&spec);
    free(format);
    free(version);
    free(name);
    free(sets);
    free(spec_text);
    free(case_text);
    if (w.failed) {
        gp_sweep_data_free(d);
        return err && err->status != GP_OK ? err->status : GP_ERR_IO;
    }
    (void)st;
    return GP_OK;
}

int gp_sweep_is_h5(const char *path) {
    gp_h5_quiet q;
    gp_h5_quiet_begin(&q);
    int yes = 0;
    if (H5Fis_hdf5(path) > 0) {
        hid_t fapl = gp_h5_file_access();
        hid_t f = fapl < 0 ? -1 : H5Fopen(path, H5F_ACC_RDONLY, fapl);
        if (fapl >= 0)
            H5Pclose(fapl);
        if (f >= 0) {
            sw w = {path, NULL, 0};
            if (H5Aexists(f, "format") > 0) {
                char *fmt = get_attr_str(&w, f, "format");
                yes = fmt && !strcmp(fmt, SWEEP_FORMAT);
                free(fmt);
            }
            H5Fclose(f);
        }
    }
    H5Eclear2(H5E_DEFAULT);
    gp_h5_quiet_end(&q);
    return yes;
}
