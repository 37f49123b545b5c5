/* Write a gp_result as an HDF5 file in the layout of docs/FORMAT.md, atomically:
 * the file is built in memory (HDF5 core driver), written to "PATH.tmp.<pid>",
 * flushed to disk and renamed onto PATH only when complete; on any error the
 * temporary is removed. (Building in memory keeps I/O errors away from HDF5 1.10,
 * which crashes at exit after a failed write to disk.) HDF5 C API 1.10: H5Fcreate,
 * H5Acreate2, H5Dcreate2 (deflate when available), H5Fget_file_image. */
#include "gearpi/h5.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "io/h5_impl.h"
#include "io/h5_physical.h"
#include "io/h5_reliability.h"

/* Datasets with at least this many elements are stored chunked and compressed. */
#define COMPRESS_MIN_ELEMENTS 4096
#define DEFLATE_LEVEL 4

typedef struct writer {
    const char *path; /* the target, for messages */
    gp_error *err;
    int failed;
    gp_status status; /* of the first failure */
    int deflate;      /* the deflate filter is available */
} writer;

static void nomem(writer *w) {
    if (w->failed)
        return;
    w->status = gp_error_set(w->err, GP_ERR_NOMEM, "cannot write '%s': out of memory", w->path);
    w->failed = 1;
}

/* Record the first failure: "cannot write 'PATH': WHAT (HDF5: ...)". */
static void fail(writer *w, const char *fmt, const char *a, const char *b) {
    if (w->failed)
        return;
    char what[512], h5[512];
    snprintf(what, sizeof what, fmt, a, b);
    gp_h5_take_message(h5, sizeof h5);
    w->status = gp_error_set(w->err, GP_ERR_IO, "cannot write '%s': %s%s%s%s", w->path, what,
                 h5[0] ? " (HDF5: " : "", h5, h5[0] ? ")" : "");
    w->failed = 1;
}

static void attr_raw(writer *w, hid_t loc, const char *where, const char *name, hid_t ftype,
                     hid_t mtype, int rank, const hsize_t *dims, const void *value) {
    if (w->failed)
        return;
    if (gp_h5_put_attr(loc, name, ftype, mtype, rank, dims, value) < 0)
        fail(w, "attribute '%s' of %s", name, where);
}

static void attr_double(writer *w, hid_t loc, const char *where, const char *name, double v) {
    attr_raw(w, loc, where, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 0, NULL, &v);
}

static void attr_int(writer *w, hid_t loc, const char *where, const char *name, int v) {
    attr_raw(w, loc, where, name, H5T_STD_I32LE, H5T_NATIVE_INT, 0, NULL, &v);
}

static void attr_long(writer *w, hid_t loc, const char *where, const char *name, long v) {
    long long x = v;
    attr_raw(w, loc, where, name, H5T_STD_I64LE, H5T_NATIVE_LLONG, 0, NULL, &x);
}

static void attr_u64(writer *w, hid_t loc, const char *where, const char *name,
                     unsigned long long v) {
    attr_raw(w, loc, where, name, H5T_STD_U64LE, H5T_NATIVE_ULLONG, 0, NULL, &v);
}

static void attr_string(writer *w, hid_t loc, const char *where, const char *name,
                        const char *s) {
    if (w->failed)
        return;
    hid_t t = gp_h5_string_type(strlen(s) + 1, H5T_CSET_UTF8);
    if (t < 0) {
        fail(w, "string type of attribute '%s' of %s", name, where);
        return;
    }
    attr_raw(w, loc, where, name, t, t, 0, NULL, s);
    H5Tclose(t);
}

/* A scalar string dataset (for text too long for an attribute). */
static void dset_string(writer *w, hid_t loc, const char *where, const char *name,
                        const char *s) {
    if (w->failed)
        return;
    hid_t t = gp_h5_string_type(strlen(s) + 1, H5T_CSET_UTF8);
    herr_t st = t < 0 ? -1 : gp_h5_put_dset(loc, name, t, t, 0, NULL, H5P_DEFAULT, s);
    if (t >= 0)
        H5Tclose(t);
    if (st < 0)
        fail(w, "dataset '%s' of %s", name, where);
}

/* A one-dimensional attribute of n strings. */
static void attr_strings(writer *w, hid_t loc, const char *where, const char *name, size_t n,
                         const char *const *s) {
    if (w->failed || n == 0)
        return;
    size_t size;
    char *buf = gp_h5_pack_strings(s, n, &size);
    if (!buf) {
        nomem(w);
        return;
    }
    hid_t t = gp_h5_string_type(size, H5T_CSET_UTF8);
    if (t < 0)
        fail(w, "string type of attribute '%s' of %s", name, where);
    hsize_t dims[1] = {(hsize_t)n};
    attr_raw(w, loc, where, name, t, t, 1, dims, buf);
    if (t >= 0)
        H5Tclose(t);
    free(buf);
}

/* A dataset of doubles (rank 0 = scalar), compressed when large. data may be NULL
 * only when the dataset has no elements. */
static void dset(writer *w, hid_t loc, const char *where, const char *name, int rank,
                 const hsize_t *dims, const double *data) {
    if (w->failed)
        return;
    hsize_t n = 1;
    for (int i = 0; i < rank; i++)
        n *= dims[i];
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    herr_t st = dcpl < 0 ? -1 : 0;
    if (st == 0 && w->deflate && n >= COMPRESS_MIN_ELEMENTS) {
        if (H5Pset_chunk(dcpl, rank, dims) < 0 || H5Pset_shuffle(dcpl) < 0 ||
            H5Pset_deflate(dcpl, DEFLATE_LEVEL) < 0)
            st = -1;
    }
    if (st == 0)
        st = gp_h5_put_dset(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, rank, dims, dcpl, data);
    if (dcpl >= 0)
        H5Pclose(dcpl);
    if (st < 0)
        fail(w, "dataset '%s' of %s", name, where);
}

static void dset1(writer *w, hid_t loc, const char *where, const char *name, hsize_t n,
                  const double *data) {
    hsize_t dims[1] = {n};
    dset(w, loc, where, name, 1, dims, data);
}

static hid_t group(writer *w, hid_t loc, const char *name, const char *where) {
    if (w->failed)
        return -1;
    hid_t g = H5Gcreate2(loc, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g < 0)
        fail(w, "group %s%s", where, "");
    return g;
}

static void close_group(writer *w, hid_t g, const char *where) {
    if (g >= 0 && H5Gclose(g) < 0)
        fail(w, "group %s (closing)%s", where, "");
}

static int has_nul(const char *s, size_t n) { return memchr(s, '\0', n) != NULL; }

/* Check what the writer relies on; the reader checks the same on the way back. */
static gp_status validate(const gp_result *r, const char *path, gp_error *err) {
    const gp_display *d = &r->display;
#define BAD(...) return gp_error_set(err, GP_ERR_INVALID, __VA_ARGS__)
    if (!has_nul(r->method, sizeof r->method) || !has_nul(r->scheme, sizeof r->scheme) ||
        !has_nul(r->noise_given, sizeof r->noise_given) || !has_nul(r->version, sizeof r->version))
        BAD("cannot write '%s': a name field of the result is not terminated", path);
    if (d->nx < 1 || d->nv < 1)
        BAD("cannot write '%s': display grid of %d x %d bins", path, d->nx, d->nv);
    if (!isfinite(d->x_lo) || !isfinite(d->x_hi) || !(d->x_lo < d->x_hi) ||
        !isfinite(d->v_lo) || !isfinite(d->v_hi) || !(d->v_lo < d->v_hi))
        BAD("cannot write '%s': display box [%g, %g] x [%g, %g] is not a box", path, d->x_lo,
            d->x_hi, d->v_lo, d->v_hi);
    if (r->in_physical)
        BAD("cannot write '%s': the result is converted to physical units (only the "
            "dimensionless result is stored)", path);
    if (!(isfinite(r->period) && r->period > 0))
        BAD("cannot write '%s': period %g is not positive", path, r->period);
    if (r->n_frames < 0 || (r->n_frames > 0 && !r->frames))
        BAD("cannot write '%s': %d frames without storage", path, r->n_frames);
    if (r->n_native < 0 || (r->n_native > 0 && (!r->native_x || !r->native_v || !r->native_w)))
        BAD("cannot write '%s': %d native points without coordinates", path, r->n_native);
    if (r->n_history < 0 || (r->n_history > 0 && (!r->history_t || !r->history_mass)))
        BAD("cannot write '%s': mass history of %d entries without storage", path, r->n_history);
    int with_se = r->n_frames > 0 && r->frames[0].joint_se;
    for (int i = 0; i < r->n_frames; i++) {
        const gp_frame *f = &r->frames[i];
        if (!isfinite(f->t))
            BAD("cannot write '%s': frame %d has time %g", path, i, f->t);
        if (!f->joint || !f->marginal_x || !f->marginal_v || (r->n_native > 0 && !f->native))
            BAD("cannot write '%s': frame %d lacks a density", path, i);
        int se = f->joint_se && f->marginal_x_se && f->marginal_v_se;
        int any_se = f->joint_se || f->marginal_x_se || f->marginal_v_se;
        if (se != any_se || se != with_se)
            BAD("cannot write '%s': frame %d has standard errors unlike frame 0", path, i);
    }
#undef BAD
    return GP_OK;
}

static void write_root(writer *w, hid_t file, const gp_result *r) {
    attr_string(w, file, "/", "format", GP_H5_FORMAT_NAME);
    attr_int(w, file, "/", "format_version", GP_H5_FORMAT_VERSION);
    attr_string(w, file, "/", "method", r->method);
    attr_string(w, file, "/", "scheme", r->scheme);
    attr_string(w, file, "/", "noise_given", r->noise_given);
    attr_double(w, file, "/", "noise_given_value", r->noise_given_value);
    attr_double(w, file, "/", "D", r->D);
    attr_double(w, file, "/", "period", r->period);
    attr_double(w, file, "/", "dt", r->dt);
    attr_int(w, file, "/", "normalized", r->normalized);
    attr_int(w, file, "/", "renormalized", r->renormalized);
    attr_double(w, file, "/", "truncation_loss", r->truncation_loss);
    attr_long(w, file, "/", "samples", r->samples);
    attr_u64(w, file, "/", "seed", r->seed);
    attr_double(w, file, "/", "wall_seconds", r->wall_seconds);
    attr_string(w, file, "/", "version", r->version);
    if (r->warnings && r->warnings[0]) /* warnings of the run, one per line (absent: none) */
        attr_string(w, file, "/", "warnings", r->warnings);
    if (r->steady.on) { /* periodic steady state (steady.h; absent: the run did not use it) */
        const gp_result_steady *s = &r->steady;
        attr_int(w, file, "/", "steady", 1);
        attr_double(w, file, "/", "steady_lambda1", s->lambda1);
        attr_double(w, file, "/", "steady_lambda2_re", s->lambda2_re);
        attr_double(w, file, "/", "steady_lambda2_im", s->lambda2_im);
        attr_double(w, file, "/", "steady_gap", s->gap);
        attr_double(w, file, "/", "steady_residual", s->residual);
        attr_long(w, file, "/", "steady_applications", s->applications);
        attr_int(w, file, "/", "steady_period2", s->period2);
        attr_int(w, file, "/", "steady_fell_back", s->fell_back);
        attr_int(w, file, "/", "steady_depth", s->depth);
    }
    if (r->case_text && strlen(r->case_text) < GP_H5_CASE_ATTR_MAX)
        attr_string(w, file, "/", "case", r->case_text);
    else if (r->case_text)
        dset_string(w, file, "/", "case", r->case_text);
}

static void write_grid(writer *w, hid_t file, const gp_result *r) {
    const gp_display *d = &r->display;
    hid_t g = group(w, file, "grid", "/grid");
    attr_int(w, g, "/grid", "nx", d->nx);
    attr_int(w, g, "/grid", "nv", d->nv);
    attr_double(w, g, "/grid", "x_lo", d->x_lo);
    attr_double(w, g, "/grid", "x_hi", d->x_hi);
    attr_double(w, g, "/grid", "v_lo", d->v_lo);
    attr_double(w, g, "/grid", "v_hi", d->v_hi);
    double *cx = malloc((size_t)d->nx * sizeof *cx), *cv = malloc((size_t)d->nv * sizeof *cv);
    if (!cx || !cv) {
        nomem(w);
    } else {
        for (int i = 0; i < d->nx; i++)
            cx[i] = gp_display_x(d, i);
        for (int i = 0; i < d->nv; i++)
            cv[i] = gp_display_v(d, i);
        dset1(w, g, "/grid", "x", (hsize_t)d->nx, cx);
        dset1(w, g, "/grid", "v", (hsize_t)d->nv, cv);
    }
    free(cx);
    free(cv);
    if (r->n_native > 0) {
        dset1(w, g, "/grid", "native_x", (hsize_t)r->n_native, r->native_x);
        dset1(w, g, "/grid", "native_v", (hsize_t)r->n_native, r->native_v);
        dset1(w, g, "/grid", "native_w", (hsize_t)r->n_native, r->native_w);
    }
    close_group(w, g, "/grid");
}

static void write_history(writer *w, hid_t file, const gp_result *r) {
    hid_t g = group(w, file, "mass_history", "/mass_history");
    dset1(w, g, "/mass_history", "t", (hsize_t)r->n_history, r->history_t);
    dset1(w, g, "/mass_history", "mass", (hsize_t)r->n_history, r->history_mass);
    close_group(w, g, "/mass_history");
}

/* /times, and the /moments table (with /moments_se when there are standard errors). */
static void write_tables(writer *w, hid_t file, const gp_result *r, int with_se) {
    int n = r->n_frames;
    double *t = malloc((size_t)(n ? n : 1) * sizeof *t);
    double *m = malloc((size_t)(n ? n : 1) * GP_H5_MOMENT_COLUMNS * sizeof *m);
    double *s = malloc((size_t)(n ? n : 1) * GP_H5_MOMENT_COLUMNS * sizeof *s);
    if (!t || !m || !s) {
        nomem(w);
    } else {
        for (int i = 0; i < n; i++) {
            const gp_frame *f = &r->frames[i];
            double row[GP_H5_MOMENT_COLUMNS] = {f->t, f->mass, f->mean[0], f->mean[1],
                                                f->cov[0], f->cov[1], f->cov[2],
                                                f->region[0], f->region[1], f->region[2]};
            double se[GP_H5_MOMENT_COLUMNS] = {0.0, f->mass_se, f->mean_se[0], f->mean_se[1],
                                               f->cov_se[0], f->cov_se[1], f->cov_se[2],
                                               f->region_se[0], f->region_se[1], f->region_se[2]};
            t[i] = f->t;
            memcpy(m + (size_t)i * GP_H5_MOMENT_COLUMNS, row, sizeof row);
            memcpy(s + (size_t)i * GP_H5_MOMENT_COLUMNS, se, sizeof se);
        }
        dset1(w, file, "/", "times", (hsize_t)n, t);
        hsize_t dims[2] = {(hsize_t)n, GP_H5_MOMENT_COLUMNS};
        dset(w, file, "/", "moments", 2, dims, m);
        hid_t d = w->failed ? -1 : H5Dopen2(file, "moments", H5P_DEFAULT);
        attr_strings(w, d, "/moments", "columns", GP_H5_MOMENT_COLUMNS, gp_h5_moment_columns);
        if (d >= 0)
            H5Dclose(d);
        if (with_se) {
            dset(w, file, "/", "moments_se", 2, dims, s);
            d = w->failed ? -1 : H5Dopen2(file, "moments_se", H5P_DEFAULT);
            attr_strings(w, d, "/moments_se", "columns", GP_H5_MOMENT_COLUMNS,
                         gp_h5_moment_columns);
            if (d >= 0)
                H5Dclose(d);
        }
    }
    free(t);
    free(m);
    free(s);
}

static void write_frame(writer *w, hid_t frames, int i, const gp_result *r, int with_se) {
    const gp_frame *f = &r->frames[i];
    const gp_display *d = &r->display;
    char name[32], where[48];
    snprintf(name, sizeof name, "%04d", i);
    snprintf(where, sizeof where, "/frames/%s", name);
    hid_t g = group(w, frames, name, where);
    attr_double(w, g, where, "t", f->t);
    hsize_t jd[2] = {(hsize_t)d->nv, (hsize_t)d->nx};
    const char *names[GP_N_REGIONS];
    for (int k = 0; k < GP_N_REGIONS; k++)
        names[k] = gp_region_name(k);
    dset(w, g, where, "joint", 2, jd, f->joint);
    dset1(w, g, where, "marginal_x", (hsize_t)d->nx, f->marginal_x);
    dset1(w, g, where, "marginal_v", (hsize_t)d->nv, f->marginal_v);
    if (r->n_native > 0)
        dset1(w, g, where, "native", (hsize_t)r->n_native, f->native);
    dset(w, g, where, "mass", 0, NULL, &f->mass);
    dset1(w, g, where, "mean", 2, f->mean);
    dset1(w, g, where, "cov", 3, f->cov);
    dset1(w, g, where, "region", GP_N_REGIONS, f->region);
    hid_t reg = w->failed ? -1 : H5Dopen2(g, "region", H5P_DEFAULT);
    attr_strings(w, reg, where, "names", GP_N_REGIONS, names);
    if (reg >= 0)
        H5Dclose(reg);
    if (with_se) {
        dset(w, g, where, "joint_se", 2, jd, f->joint_se);
        dset1(w, g, where, "marginal_x_se", (hsize_t)d->nx, f->marginal_x_se);
        dset1(w, g, where, "marginal_v_se", (hsize_t)d->nv, f->marginal_v_se);
        dset(w, g, where, "mass_se", 0, NULL, &f->mass_se);
        dset1(w, g, where, "mean_se", 2, f->mean_se);
        dset1(w, g, where, "cov_se", 3, f->cov_se);
        dset1(w, g, where, "region_se", GP_N_REGIONS, f->region_se);
    }
    close_group(w, g, where);
}

/* Build the whole file in memory (HDF5 core driver, no backing store) and return its
 * image (malloc'ed) in *image, *size. HDF5 never touches the disk, so an I/O error
 * (disk full, size limit) happens in gp_h5_write_file, where it is handled cleanly. */
static void build_image(writer *w, const gp_result *r, const char *name, unsigned char **image,
                        size_t *size) {
    int with_se = r->n_frames > 0 && r->frames[0].joint_se;
    hid_t file = gp_h5_create_image(name);
    if (file < 0)
        fail(w, "cannot create the file in memory%s%s", "", "");
    write_root(w, file, r);
    write_grid(w, file, r);
    write_tables(w, file, r, with_se);
    write_history(w, file, r);
    hid_t frames = group(w, file, "frames", "/frames");
    for (int i = 0; !w->failed && i < r->n_frames; i++)
        write_frame(w, frames, i, r, with_se);
    close_group(w, frames, "/frames");
    char rel[512];
    if (!w->failed && gp_h5_write_reliability(file, r, rel, sizeof rel) < 0)
        fail(w, "%s%s", rel, "");
    if (!w->failed && gp_h5_write_physical(file, r, rel, sizeof rel) < 0)
        fail(w, "%s%s", rel, "");
    if (!w->failed && H5Fflush(file, H5F_SCOPE_GLOBAL) < 0)
        fail(w, "cannot flush the file in memory%s%s", "", "");
    ssize_t n = w->failed ? -1 : H5Fget_file_image(file, NULL, 0);
    if (!w->failed && n <= 0)
        fail(w, "cannot take the file image%s%s", "", "");
    *image = w->failed ? NULL : malloc((size_t)n);
    if (!w->failed && !*image)
        nomem(w);
    if (!w->failed && H5Fget_file_image(file, *image, (size_t)n) != n)
        fail(w, "cannot take the file image%s%s", "", "");
    *size = w->failed ? 0 : (size_t)n;
    if (file >= 0 && H5Fclose(file) < 0)
        fail(w, "closing the file in memory%s%s", "", "");
    if (w->failed) {
        free(*image);
        *image = NULL;
    }
}

gp_status gp_result_write_h5(const gp_result *r, const char *path, gp_error *err) {
    if (!r || !path || !path[0])
        return gp_error_set(err, GP_ERR_INVALID, "write result: no result or no path");
    gp_status st = validate(r, path, err);
    if (st != GP_OK)
        return st;
    char *tmp = gp_h5_temp_name(path);
    if (!tmp)
        return gp_error_set(err, GP_ERR_NOMEM, "cannot write '%s': out of memory", path);

    writer w = {path, err, 0, GP_OK, 0};
    unsigned char *image = NULL;
    size_t size = 0;
    gp_h5_quiet quiet;
    gp_h5_quiet_begin(&quiet);
    w.deflate = H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0;
    build_image(&w, r, tmp, &image, &size);
    gp_h5_quiet_end(&quiet);

    if (!w.failed)
        w.status = gp_h5_put_image(path, tmp, "", image, size, err);
    free(image);
    free(tmp);
    return w.status;
}
