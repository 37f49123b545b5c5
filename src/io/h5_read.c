/* Read a gp_result from an HDF5 file in the layout of docs/FORMAT.md, validating
 * every item: presence, type class, shape against the grid and the number of output
 * times, finite box bounds and times. Errors name the file and the item.
 * HDF5 C API 1.10 (H5Fopen, H5Aread, H5Dread). */
#include "gearpi/h5.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/h5_impl.h"
#include "io/h5_physical.h"
#include "io/h5_reliability.h"

/* Largest number of elements accepted along one axis or in one density array. */
#define MAX_ELEMENTS ((hsize_t)1 << 30)
/* Largest floating-point element (bytes) and fixed-length string (the case text, like a
 * case file, is at most 16 MiB) accepted: HDF5 allocates what the file's type claims. */
#define MAX_FLOAT_SIZE 16
#define MAX_STRING_SIZE ((size_t)16 << 20)

static int exists(hid_t loc, const char *name) { return H5Lexists(loc, name, H5P_DEFAULT) > 0; }

/* Open a one-element attribute of the given type class. */
static hid_t open_attr(gp_h5_reader *rd, hid_t loc, const char *where, const char *name,
                       H5T_class_t cls) {
    if (rd->failed)
        return -1;
    if (H5Aexists(loc, name) <= 0) {
        gp_h5_fail(rd, GP_ERR_IO, "attribute '%s' of %s is missing", name, where);
        return -1;
    }
    hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
    if (a < 0) {
        gp_h5_fail(rd, GP_ERR_IO, "cannot open attribute '%s' of %s", name, where);
        return -1;
    }
    hid_t t = H5Aget_type(a), sp = H5Aget_space(a);
    H5T_class_t c = t < 0 ? H5T_NO_CLASS : H5Tget_class(t);
    hssize_t n = sp < 0 ? -1 : H5Sget_simple_extent_npoints(sp);
    if (t >= 0)
        H5Tclose(t);
    if (sp >= 0)
        H5Sclose(sp);
    const char *want = cls == H5T_FLOAT ? "a floating-point number"
                       : cls == H5T_INTEGER ? "an integer" : "a string";
    if (c != cls || n != 1) {
        gp_h5_fail(rd, GP_ERR_IO, "attribute '%s' of %s is not %s", name, where, want);
        H5Aclose(a);
        return -1;
    }
    return a;
}

static void attr_read(gp_h5_reader *rd, hid_t loc, const char *where, const char *name,
                      H5T_class_t cls, hid_t mtype, void *out) {
    hid_t a = open_attr(rd, loc, where, name, cls);
    if (a < 0)
        return;
    if (H5Aread(a, mtype, out) < 0)
        gp_h5_fail(rd, GP_ERR_IO, "cannot read attribute '%s' of %s", name, where);
    H5Aclose(a);
}

static double attr_double(gp_h5_reader *rd, hid_t loc, const char *where, const char *name) {
    double v = 0.0;
    attr_read(rd, loc, where, name, H5T_FLOAT, H5T_NATIVE_DOUBLE, &v);
    return v;
}

static long long attr_integer(gp_h5_reader *rd, hid_t loc, const char *where, const char *name,
                              long long lo, long long hi) {
    long long v = 0;
    attr_read(rd, loc, where, name, H5T_INTEGER, H5T_NATIVE_LLONG, &v);
    if (!rd->failed && (v < lo || v > hi))
        gp_h5_fail(rd, GP_ERR_IO, "attribute '%s' of %s is %lld, outside [%lld, %lld]", name, where,
                   v, lo, hi);
    return rd->failed ? 0 : v;
}

static unsigned long long attr_u64(gp_h5_reader *rd, hid_t loc, const char *where,
                                   const char *name) {
    unsigned long long v = 0;
    attr_read(rd, loc, where, name, H5T_INTEGER, H5T_NATIVE_ULLONG, &v);
    return v;
}

/* Read a scalar string (fixed or variable length) from attribute a or, if a < 0,
 * dataset d, as a new malloc'ed string; NULL after an error. */
static char *read_string(gp_h5_reader *rd, hid_t a, hid_t d, const char *item) {
    char *s = NULL;
    hid_t ft = a >= 0 ? H5Aget_type(a) : H5Dget_type(d);
    htri_t vlen = ft < 0 || H5Tget_class(ft) != H5T_STRING ? -1 : H5Tis_variable_str(ft);
    hid_t mt = vlen < 0 ? -1 : H5Tcopy(H5T_C_S1);
    if (mt < 0 || H5Tset_cset(mt, H5Tget_cset(ft)) < 0) {
        gp_h5_fail(rd, GP_ERR_IO, "%s is not a string", item);
    } else if (vlen) {
        char *v = NULL;
        herr_t st = H5Tset_size(mt, H5T_VARIABLE);
        if (st >= 0)
            st = a >= 0 ? H5Aread(a, mt, &v) : H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v);
        if (st < 0) {
            gp_h5_fail(rd, GP_ERR_IO, "cannot read %s", item);
        } else {
            s = strdup(v ? v : "");
            if (!s)
                gp_h5_fail(rd, GP_ERR_NOMEM, "out of memory for %s", item);
        }
        if (v)
            H5free_memory(v);
    } else if (H5Tget_size(ft) > MAX_STRING_SIZE) {
        gp_h5_fail(rd, GP_ERR_IO, "%s is a string of %zu bytes, longer than %zu", item,
                   H5Tget_size(ft), MAX_STRING_SIZE);
    } else {
        int nomem;
        s = gp_h5_read_fixed_string(a, d, mt, H5Tget_size(ft), &nomem);
        if (nomem)
            gp_h5_fail(rd, GP_ERR_NOMEM, "out of memory for %s", item);
        else if (!s)
            gp_h5_fail(rd, GP_ERR_IO, "cannot read %s", item);
    }
    if (mt >= 0)
        H5Tclose(mt);
    if (ft >= 0)
        H5Tclose(ft);
    return s;
}

/* A string attribute as a new malloc'ed string, or NULL. */
static char *attr_string(gp_h5_reader *rd, hid_t loc, const char *where, const char *name) {
    hid_t a = open_attr(rd, loc, where, name, H5T_STRING);
    if (a < 0)
        return NULL;
    char item[256];
    snprintf(item, sizeof item, "attribute '%s' of %s", name, where);
    char *s = read_string(rd, a, -1, item);
    H5Aclose(a);
    return s;
}

/* The case text: root attribute "case", or dataset /case when it is too long for one. */
static char *case_text(gp_h5_reader *rd, hid_t file) {
    if (rd->failed)
        return NULL;
    if (H5Aexists(file, "case") > 0)
        return attr_string(rd, file, "/", "case");
    if (!exists(file, "case"))
        return NULL;
    hid_t d = H5Dopen2(file, "case", H5P_DEFAULT);
    if (d < 0) {
        gp_h5_fail(rd, GP_ERR_IO, "cannot open dataset /case");
        return NULL;
    }
    char *s = read_string(rd, -1, d, "dataset /case");
    H5Dclose(d);
    return s;
}

/* A string attribute into a fixed buffer of cap bytes (error if it does not fit). */
static void attr_string_into(gp_h5_reader *rd, hid_t loc, const char *where, const char *name,
                             char *buf, size_t cap) {
    char *s = attr_string(rd, loc, where, name);
    if (s && strlen(s) >= cap)
        gp_h5_fail(rd, GP_ERR_IO, "attribute '%s' of %s is longer than %zu characters", name, where,
                   cap - 1);
    else if (s)
        memcpy(buf, s, strlen(s) + 1);
    free(s);
}

/* Open a floating-point dataset of the given rank and return its shape in dims. */
static hid_t open_dset(gp_h5_reader *rd, hid_t loc, const char *where, const char *name, int rank,
                       hsize_t *dims) {
    if (rd->failed)
        return -1;
    if (!exists(loc, name)) {
        gp_h5_fail(rd, GP_ERR_IO, "dataset %s/%s is missing", where, name);
        return -1;
    }
    hid_t d = H5Dopen2(loc, name, H5P_DEFAULT);
    if (d < 0) {
        gp_h5_fail(rd, GP_ERR_IO, "cannot open dataset %s/%s", where, name);
        return -1;
    }
    hid_t t = H5Dget_type(d), sp = H5Dget_space(d);
    H5T_class_t c = t < 0 ? H5T_NO_CLASS : H5Tget_class(t);
    size_t size = t < 0 ? 0 : H5Tget_size(t);
    int r = sp < 0 ? -1 : H5Sget_simple_extent_ndims(sp);
    if (c != H5T_FLOAT)
        gp_h5_fail(rd, GP_ERR_IO, "dataset %s/%s is not floating-point", where, name);
    else if (size < 2 || size > MAX_FLOAT_SIZE) /* HDF5 would allocate n * size to convert */
        gp_h5_fail(rd, GP_ERR_IO, "dataset %s/%s has floating-point elements of %zu bytes", where,
                   name, size);
    else if (r != rank)
        gp_h5_fail(rd, GP_ERR_IO, "dataset %s/%s has rank %d, expected %d", where, name, r, rank);
    else if (rank > 0 && H5Sget_simple_extent_dims(sp, dims, NULL) < 0)
        gp_h5_fail(rd, GP_ERR_IO, "cannot read the shape of dataset %s/%s", where, name);
    if (t >= 0)
        H5Tclose(t);
    if (sp >= 0)
        H5Sclose(sp);
    for (int i = 0; !rd->failed && i < rank; i++)
        if (dims[i] > MAX_ELEMENTS)
            gp_h5_fail(rd, GP_ERR_IO, "dataset %s/%s is implausibly large", where, name);
    if (rd->failed) {
        H5Dclose(d);
        return -1;
    }
    return d;
}

/* Length of a one-dimensional floating-point dataset (0 after an error). */
static hsize_t dset_length(gp_h5_reader *rd, hid_t loc, const char *where, const char *name) {
    hsize_t n = 0;
    hid_t d = open_dset(rd, loc, where, name, 1, &n);
    if (d < 0)
        return 0;
    H5Dclose(d);
    return n;
}

/* Read a dataset whose shape must be exactly expect[0..rank-1] (rank 0: scalar). */
static void dset_read(gp_h5_reader *rd, hid_t loc, const char *where, const char *name, int rank,
                      const hsize_t *expect, double *out) {
    hsize_t dims[2] = {0, 0};
    hid_t d = open_dset(rd, loc, where, name, rank, dims);
    if (d < 0)
        return;
    for (int i = 0; i < rank; i++)
        if (dims[i] != expect[i]) {
            if (rank == 1)
                gp_h5_fail(rd, GP_ERR_IO, "dataset %s/%s has %llu elements, expected %llu", where,
                           name, (unsigned long long)dims[0], (unsigned long long)expect[0]);
            else
                gp_h5_fail(rd, GP_ERR_IO,
                           "dataset %s/%s has shape %llu x %llu, expected %llu x %llu", where, name,
                           (unsigned long long)dims[0], (unsigned long long)dims[1],
                           (unsigned long long)expect[0], (unsigned long long)expect[1]);
            break;
        }
    hsize_t n = 1;
    for (int i = 0; i < rank; i++)
        n *= expect[i];
    if (!rd->failed && n > 0 && H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0)
        gp_h5_fail(rd, GP_ERR_IO, "cannot read dataset %s/%s", where, name);
    H5Dclose(d);
}

static void dset_read1(gp_h5_reader *rd, hid_t loc, const char *where, const char *name, hsize_t n,
                       double *out) {
    hsize_t e[1] = {n};
    dset_read(rd, loc, where, name, 1, e, out);
}

/* The display grid from /grid: counts, finite bounds, and centres that match them. */
static void read_display(gp_h5_reader *rd, hid_t grid, gp_display *d) {
    d->nx = (int)attr_integer(rd, grid, "/grid", "nx", 1, INT_MAX);
    d->nv = (int)attr_integer(rd, grid, "/grid", "nv", 1, INT_MAX);
    d->x_lo = attr_double(rd, grid, "/grid", "x_lo");
    d->x_hi = attr_double(rd, grid, "/grid", "x_hi");
    d->v_lo = attr_double(rd, grid, "/grid", "v_lo");
    d->v_hi = attr_double(rd, grid, "/grid", "v_hi");
    if (rd->failed)
        return;
    if (!isfinite(d->x_lo) || !isfinite(d->x_hi) || !(d->x_lo < d->x_hi) ||
        !isfinite(d->v_lo) || !isfinite(d->v_hi) || !(d->v_lo < d->v_hi)) {
        gp_h5_fail(rd, GP_ERR_IO, "/grid bounds [%g, %g] x [%g, %g] are not a box", d->x_lo,
                   d->x_hi, d->v_lo, d->v_hi);
        return;
    }
    if ((hsize_t)d->nx * (hsize_t)d->nv > MAX_ELEMENTS) {
        gp_h5_fail(rd, GP_ERR_IO, "/grid of %d x %d bins is implausibly large", d->nx, d->nv);
        return;
    }
    int n[2] = {d->nx, d->nv};
    const char *axis[2] = {"x", "v"};
    for (int k = 0; k < 2 && !rd->failed; k++) {
        double *c = malloc((size_t)n[k] * sizeof *c);
        if (!c) {
            gp_h5_fail(rd, GP_ERR_NOMEM, "out of memory for /grid/%s", axis[k]);
            return;
        }
        dset_read1(rd, grid, "/grid", axis[k], (hsize_t)n[k], c);
        double h = k == 0 ? (d->x_hi - d->x_lo) / d->nx : (d->v_hi - d->v_lo) / d->nv;
        for (int i = 0; !rd->failed && i < n[k]; i++) {
            double want = k == 0 ? gp_display_x(d, i) : gp_display_v(d, i);
            if (!(fabs(c[i] - want) <= 1e-9 * h))
                gp_h5_fail(rd, GP_ERR_IO,
                           "/grid/%s[%d] = %g is not the bin centre %g of the bounds", axis[k], i,
                           c[i], want);
        }
        free(c);
    }
}

static void read_root(gp_h5_reader *rd, hid_t file, gp_result *r) {
    attr_string_into(rd, file, "/", "method", r->method, sizeof r->method);
    attr_string_into(rd, file, "/", "scheme", r->scheme, sizeof r->scheme);
    attr_string_into(rd, file, "/", "noise_given", r->noise_given, sizeof r->noise_given);
    r->noise_given_value = attr_double(rd, file, "/", "noise_given_value");
    r->D = attr_double(rd, file, "/", "D");
    r->period = attr_double(rd, file, "/", "period");
    r->dt = attr_double(rd, file, "/", "dt");
    r->normalized = (int)attr_integer(rd, file, "/", "normalized", INT_MIN, INT_MAX);
    r->renormalized = (int)attr_integer(rd, file, "/", "renormalized", INT_MIN, INT_MAX);
    r->truncation_loss = attr_double(rd, file, "/", "truncation_loss");
    r->samples = (long)attr_integer(rd, file, "/", "samples", LONG_MIN, LONG_MAX);
    r->seed = attr_u64(rd, file, "/", "seed");
    r->wall_seconds = attr_double(rd, file, "/", "wall_seconds");
    attr_string_into(rd, file, "/", "version", r->version, sizeof r->version);
    r->case_text = case_text(rd, file);
    if (!rd->failed && H5Aexists(file, "warnings") > 0) /* optional: absent when none */
        r->warnings = attr_string(rd, file, "/", "warnings");
    if (!rd->failed && H5Aexists(file, "steady") > 0) { /* optional: periodic steady state */
        gp_result_steady *s = &r->steady;
        s->on = (int)attr_integer(rd, file, "/", "steady", 0, 1);
        s->lambda1 = attr_double(rd, file, "/", "steady_lambda1");
        s->lambda2_re = attr_double(rd, file, "/", "steady_lambda2_re");
        s->lambda2_im = attr_double(rd, file, "/", "steady_lambda2_im");
        s->gap = attr_double(rd, file, "/", "steady_gap");
        s->residual = attr_double(rd, file, "/", "steady_residual");
        s->applications = (long)attr_integer(rd, file, "/", "steady_applications", 0, LONG_MAX);
        s->period2 = (int)attr_integer(rd, file, "/", "steady_period2", 0, 1);
        s->fell_back = (int)attr_integer(rd, file, "/", "steady_fell_back", 0, 1);
        if (!rd->failed && H5Aexists(file, "steady_depth") > 0) /* optional: older files */
            s->depth = (int)attr_integer(rd, file, "/", "steady_depth", 0, 1000000);
    }
    if (!rd->failed && !(isfinite(r->period) && r->period > 0))
        gp_h5_fail(rd, GP_ERR_IO, "attribute 'period' of / is %g, not a positive number",
                   r->period);
}

static void read_history(gp_h5_reader *rd, hid_t file, gp_result *r) {
    hid_t g = gp_h5_open_group(rd, file, "mass_history", "/mass_history");
    hsize_t n = dset_length(rd, g, "/mass_history", "t");
    if (!rd->failed && n > INT_MAX)
        gp_h5_fail(rd, GP_ERR_IO, "/mass_history is implausibly long");
    double *t = rd->failed ? NULL : malloc((size_t)(n ? n : 1) * sizeof *t);
    double *m = rd->failed ? NULL : malloc((size_t)(n ? n : 1) * sizeof *m);
    if (!rd->failed && (!t || !m))
        gp_h5_fail(rd, GP_ERR_NOMEM, "out of memory for /mass_history");
    dset_read1(rd, g, "/mass_history", "t", n, t);
    dset_read1(rd, g, "/mass_history", "mass", n, m);
    for (hsize_t i = 0; !rd->failed && i < n; i++) {
        gp_error e;
        if (gp_result_push_history(r, t[i], m[i], &e) != GP_OK)
            gp_h5_fail(rd, e.status, "/mass_history: %s", e.message);
    }
    free(t);
    free(m);
    if (g >= 0)
        H5Gclose(g);
}

/* The region dataset must carry the names of gearpi/result.h, in order. */
static void check_region_names(gp_h5_reader *rd, hid_t g, const char *where) {
    if (rd->failed)
        return;
    hid_t d = H5Dopen2(g, "region", H5P_DEFAULT);
    hid_t a = d < 0 || H5Aexists(d, "names") <= 0 ? -1 : H5Aopen(d, "names", H5P_DEFAULT);
    hid_t ft = a < 0 ? -1 : H5Aget_type(a);
    hid_t sp = a < 0 ? -1 : H5Aget_space(a);
    int ok = ft >= 0 && sp >= 0 && H5Tget_class(ft) == H5T_STRING && H5Tis_variable_str(ft) == 0 &&
             H5Sget_simple_extent_npoints(sp) == GP_N_REGIONS;
    size_t size = ok ? H5Tget_size(ft) : 0;
    char *buf = ok ? calloc(GP_N_REGIONS, size + 1) : NULL;
    hid_t mt = -1;
    if (buf) {
        mt = H5Tcopy(H5T_C_S1);
        ok = mt >= 0 && H5Tset_size(mt, size + 1) >= 0 && H5Tset_strpad(mt, H5T_STR_NULLTERM) >= 0 &&
             H5Tset_cset(mt, H5Tget_cset(ft)) >= 0 && H5Aread(a, mt, buf) >= 0;
        for (int k = 0; ok && k < GP_N_REGIONS; k++)
            ok = !strcmp(buf + (size_t)k * (size + 1), gp_region_name(k));
    } else {
        ok = 0;
    }
    free(buf);
    gp_h5_close_ids((hid_t[]){mt, sp, ft, a, d}, 5);
    if (!ok)
        gp_h5_fail(rd, GP_ERR_IO,
                   "attribute 'names' of %s/region is missing or is not "
                   "back_contact, separated, drive_contact",
                   where);
}

static void read_frame(gp_h5_reader *rd, hid_t frames, int i, const double *times, gp_result *r,
                       int with_se) {
    gp_frame *f = &r->frames[i];
    const gp_display *d = &r->display;
    char name[32], where[48];
    snprintf(name, sizeof name, "%04d", i);
    snprintf(where, sizeof where, "/frames/%s", name);
    hid_t g = gp_h5_open_group(rd, frames, name, where);
    f->t = attr_double(rd, g, where, "t");
    if (!rd->failed && !(f->t == times[i]))
        gp_h5_fail(rd, GP_ERR_IO, "attribute 't' of %s is %.17g but /times[%d] is %.17g", where,
                   f->t, i, times[i]);
    hsize_t jd[2] = {(hsize_t)d->nv, (hsize_t)d->nx};
    dset_read(rd, g, where, "joint", 2, jd, f->joint);
    dset_read1(rd, g, where, "marginal_x", jd[1], f->marginal_x);
    dset_read1(rd, g, where, "marginal_v", jd[0], f->marginal_v);
    if (r->n_native > 0)
        dset_read1(rd, g, where, "native", (hsize_t)r->n_native, f->native);
    dset_read(rd, g, where, "mass", 0, NULL, &f->mass);
    dset_read1(rd, g, where, "mean", 2, f->mean);
    dset_read1(rd, g, where, "cov", 3, f->cov);
    dset_read1(rd, g, where, "region", GP_N_REGIONS, f->region);
    check_region_names(rd, g, where);
    if (with_se) {
        dset_read(rd, g, where, "joint_se", 2, jd, f->joint_se);
        dset_read1(rd, g, where, "marginal_x_se", jd[1], f->marginal_x_se);
        dset_read1(rd, g, where, "marginal_v_se", jd[0], f->marginal_v_se);
        dset_read(rd, g, where, "mass_se", 0, NULL, &f->mass_se);
        dset_read1(rd, g, where, "mean_se", 2, f->mean_se);
        dset_read1(rd, g, where, "cov_se", 3, f->cov_se);
        dset_read1(rd, g, where, "region_se", GP_N_REGIONS, f->region_se);
    }
    if (g >= 0)
        H5Gclose(g);
}

static void read_file(gp_h5_reader *rd, hid_t file, void *ctx) {
    gp_result *r = ctx;
    char *format = attr_string(rd, file, "/", "format");
    if (format && strcmp(format, GP_H5_FORMAT_NAME))
        gp_h5_fail(rd, GP_ERR_IO, "not a gearpi result (attribute 'format' is '%s')", format);
    free(format);
    long long version = attr_integer(rd, file, "/", "format_version", 1, INT_MAX);
    if (!rd->failed && version > GP_H5_FORMAT_VERSION)
        gp_h5_fail(rd, GP_ERR_UNSUPPORTED,
                   "format version %lld is newer than this program reads (%d)", version,
                   GP_H5_FORMAT_VERSION);

    gp_display d;
    memset(&d, 0, sizeof d);
    hid_t grid = gp_h5_open_group(rd, file, "grid", "/grid");
    read_display(rd, grid, &d);
    hsize_t n_native = 0;
    if (!rd->failed && exists(grid, "native_x"))
        n_native = dset_length(rd, grid, "/grid", "native_x");
    if (!rd->failed && n_native > INT_MAX)
        gp_h5_fail(rd, GP_ERR_IO, "/grid/native_x is implausibly long");
    hsize_t n_frames = dset_length(rd, file, "", "times");
    if (!rd->failed && n_frames > INT_MAX)
        gp_h5_fail(rd, GP_ERR_IO, "/times is implausibly long");
    hid_t frames = gp_h5_open_group(rd, file, "frames", "/frames");
    int with_se = 0;
    if (!rd->failed && n_frames > 0) {
        hid_t f0 = gp_h5_open_group(rd, frames, "0000", "/frames/0000");
        with_se = f0 >= 0 && exists(f0, "joint_se");
        if (f0 >= 0)
            H5Gclose(f0);
    }
    if (!rd->failed) {
        gp_error e;
        if (gp_result_alloc(r, &d, (int)n_frames, (int)n_native, with_se, &e) != GP_OK)
            gp_h5_fail(rd, e.status, "%s", e.message);
    }
    read_root(rd, file, r);
    if (n_native > 0) {
        dset_read1(rd, grid, "/grid", "native_x", n_native, r->native_x);
        dset_read1(rd, grid, "/grid", "native_v", n_native, r->native_v);
        dset_read1(rd, grid, "/grid", "native_w", n_native, r->native_w);
    }
    double *times = rd->failed ? NULL : malloc((size_t)(n_frames ? n_frames : 1) * sizeof *times);
    if (!rd->failed && !times)
        gp_h5_fail(rd, GP_ERR_NOMEM, "out of memory for /times");
    dset_read1(rd, file, "", "times", n_frames, times);
    for (hsize_t i = 0; !rd->failed && i < n_frames; i++)
        if (!isfinite(times[i]))
            gp_h5_fail(rd, GP_ERR_IO, "/times[%llu] is not finite", (unsigned long long)i);
    read_history(rd, file, r);
    for (int i = 0; !rd->failed && i < (int)n_frames; i++)
        read_frame(rd, frames, i, times, r, with_se);
    char rel[512];
    if (!rd->failed && gp_h5_read_reliability(file, r, rel, sizeof rel) < 0)
        gp_h5_fail(rd, GP_ERR_IO, "%s", rel);
    if (!rd->failed && gp_h5_read_physical(file, r, rel, sizeof rel) < 0)
        gp_h5_fail(rd, GP_ERR_IO, "%s", rel);
    free(times);
    if (frames >= 0)
        H5Gclose(frames);
    if (grid >= 0)
        H5Gclose(grid);
}

static void release(void *ctx) {
    gp_result_free(ctx);
}

gp_status gp_result_read_h5(const char *path, gp_result *r, gp_error *err) {
    if (!r || !path)
        return gp_error_set(err, GP_ERR_INVALID, "read result: no result or no path");
    return gp_h5_read_file(path, "", read_file, r, sizeof *r, release, err);
}
