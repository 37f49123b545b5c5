/* Reading a checkpoint (checkpoint.h, layout in docs/FORMAT.md "Checkpoints"). Every item
 * is checked before use: its presence, its type class, a length that agrees with the sizes
 * recorded beside it, counts within bounds, and the stored case hash against the stored
 * case text. Nothing is allocated from a size before the size is checked against its
 * limit. HDF5 C API 1.10; its error printing is off during the call. */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/checkpoint_impl.h"
#include "io/h5_reliability.h"
#include "io/h5_impl.h"

#define MAX_ELEMENTS ((hsize_t)1 << 31) /* largest array accepted */
#define MAX_STRING ((size_t)16 << 20)   /* largest string accepted (16 MiB) */

/* Open scalar attribute name of class cls. */
static hid_t open_attr(gp_h5_reader *rd, hid_t loc, const char *name, H5T_class_t cls) {
    if (rd->failed)
        return -1;
    if (H5Aexists(loc, name) <= 0) {
        gp_h5_fail(rd, GP_ERR_IO, "attribute '%s' is missing", name);
        return -1;
    }
    hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
    hid_t t = a < 0 ? -1 : H5Aget_type(a), sp = a < 0 ? -1 : H5Aget_space(a);
    int ok = t >= 0 && sp >= 0 && H5Tget_class(t) == cls && H5Sget_simple_extent_npoints(sp) == 1 &&
             (cls != H5T_FLOAT || (H5Tget_size(t) >= 4 && H5Tget_size(t) <= 16));
    if (t >= 0)
        H5Tclose(t);
    if (sp >= 0)
        H5Sclose(sp);
    if (!ok) {
        if (a >= 0)
            H5Aclose(a);
        gp_h5_fail(rd, GP_ERR_IO, "attribute '%s' is not %s", name,
                   cls == H5T_FLOAT     ? "a number"
                   : cls == H5T_INTEGER ? "an integer"
                                        : "a string");
        return -1;
    }
    return a;
}

/* Read scalar attribute name of class cls into out (memory type mtype). */
static void attr_read(gp_h5_reader *rd, hid_t loc, const char *name, H5T_class_t cls, hid_t mtype,
                      void *out) {
    hid_t a = open_attr(rd, loc, name, cls);
    if (a >= 0 && H5Aread(a, mtype, out) < 0)
        gp_h5_fail(rd, GP_ERR_IO, "cannot read attribute '%s'", name);
    if (a >= 0)
        H5Aclose(a);
}

static double attr_f64(gp_h5_reader *rd, hid_t loc, const char *name) {
    double v = NAN;
    attr_read(rd, loc, name, H5T_FLOAT, H5T_NATIVE_DOUBLE, &v);
    return v;
}

static long attr_i64(gp_h5_reader *rd, hid_t loc, const char *name, long lo, long hi) {
    long long v = 0;
    attr_read(rd, loc, name, H5T_INTEGER, H5T_NATIVE_LLONG, &v);
    if (!rd->failed && (v < lo || v > hi))
        gp_h5_fail(rd, GP_ERR_IO, "attribute '%s' is %lld, outside [%ld, %ld]", name, v, lo, hi);
    return rd->failed ? 0 : (long)v;
}

static unsigned long long attr_u64(gp_h5_reader *rd, hid_t loc, const char *name) {
    unsigned long long v = 0;
    attr_read(rd, loc, name, H5T_INTEGER, H5T_NATIVE_ULLONG, &v);
    return v;
}

/* A fixed-length string from attribute a or (a < 0) dataset d, malloc'ed; NULL on error. */
static char *read_string(gp_h5_reader *rd, hid_t a, hid_t d, const char *name) {
    hid_t ft = a >= 0 ? H5Aget_type(a) : H5Dget_type(d);
    char *s = NULL;
    if (ft < 0 || H5Tget_class(ft) != H5T_STRING || H5Tis_variable_str(ft) != 0) {
        gp_h5_fail(rd, GP_ERR_IO, "'%s' is not a fixed-length string", name);
    } else if (H5Tget_size(ft) > MAX_STRING) {
        gp_h5_fail(rd, GP_ERR_IO, "'%s' is a string of %zu bytes (at most %zu)", name,
                   H5Tget_size(ft), MAX_STRING);
    } else {
        hid_t mt = H5Tcopy(H5T_C_S1);
        int nomem;
        s = gp_h5_read_fixed_string(a, d, mt, H5Tget_size(ft), &nomem);
        if (!s)
            gp_h5_fail(rd, nomem ? GP_ERR_NOMEM : GP_ERR_IO, "cannot read '%s'", name);
        if (mt >= 0)
            H5Tclose(mt);
    }
    if (ft >= 0)
        H5Tclose(ft);
    return s;
}

static char *attr_string(gp_h5_reader *rd, hid_t loc, const char *name) {
    hid_t a = open_attr(rd, loc, name, H5T_STRING);
    if (a < 0)
        return NULL;
    char *s = read_string(rd, a, -1, name);
    H5Aclose(a);
    return s;
}

static void attr_string_into(gp_h5_reader *rd, hid_t loc, const char *name, char *buf, size_t cap) {
    char *s = attr_string(rd, loc, name);
    if (s && strlen(s) >= cap)
        gp_h5_fail(rd, GP_ERR_IO, "attribute '%s' is longer than %zu characters", name, cap - 1);
    else if (s)
        memcpy(buf, s, strlen(s) + 1);
    free(s);
}

static char *dset_string(gp_h5_reader *rd, hid_t loc, const char *name) {
    if (rd->failed)
        return NULL;
    if (H5Lexists(loc, name, H5P_DEFAULT) <= 0) {
        gp_h5_fail(rd, GP_ERR_IO, "dataset '%s' is missing", name);
        return NULL;
    }
    hid_t d = H5Dopen2(loc, name, H5P_DEFAULT);
    if (d < 0) {
        gp_h5_fail(rd, GP_ERR_IO, "cannot open dataset '%s'", name);
        return NULL;
    }
    char *s = read_string(rd, -1, d, name);
    H5Dclose(d);
    return s;
}

/* Read one-dimensional dataset `name` of exactly n elements of class cls into a new array
 * of n elements of elem bytes (memory type mtype); NULL on error. */
static void *dset(gp_h5_reader *rd, hid_t loc, const char *name, H5T_class_t cls, hid_t mtype,
                  size_t elem, hsize_t n) {
    if (rd->failed)
        return NULL;
    if (n > MAX_ELEMENTS) {
        gp_h5_fail(rd, GP_ERR_IO, "dataset '%s' would have %llu elements", name,
                   (unsigned long long)n);
        return NULL;
    }
    if (H5Lexists(loc, name, H5P_DEFAULT) <= 0) {
        gp_h5_fail(rd, GP_ERR_IO, "dataset '%s' is missing", name);
        return NULL;
    }
    hid_t d = H5Dopen2(loc, name, H5P_DEFAULT);
    hid_t t = d < 0 ? -1 : H5Dget_type(d), sp = d < 0 ? -1 : H5Dget_space(d);
    hsize_t dims[1] = {0};
    int ok = t >= 0 && sp >= 0 && H5Tget_class(t) == cls && H5Tget_size(t) >= 4 &&
             H5Tget_size(t) <= 16 && H5Sget_simple_extent_ndims(sp) == 1 &&
             H5Sget_simple_extent_dims(sp, dims, NULL) == 1 && dims[0] == n;
    void *buf = NULL;
    if (d < 0)
        gp_h5_fail(rd, GP_ERR_IO, "cannot open dataset '%s'", name);
    else if (!ok)
        gp_h5_fail(rd, GP_ERR_IO, "dataset '%s' is not a list of %llu %s", name,
                   (unsigned long long)n, cls == H5T_FLOAT ? "numbers" : "integers");
    else if (!(buf = malloc(n ? (size_t)n * elem : 1)))
        gp_h5_fail(rd, GP_ERR_NOMEM, "out of memory for dataset '%s' (%llu elements)", name,
                   (unsigned long long)n);
    else if (n > 0 && H5Dread(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0) {
        gp_h5_fail(rd, GP_ERR_IO, "cannot read dataset '%s'", name);
        free(buf);
        buf = NULL;
    }
    gp_h5_close_ids((hid_t[]){t, sp, d}, 3);
    return buf;
}

static double *dset_f64(gp_h5_reader *rd, hid_t loc, const char *name, hsize_t n) {
    return dset(rd, loc, name, H5T_FLOAT, H5T_NATIVE_DOUBLE, sizeof(double), n);
}

/* A dataset of 64-bit integers into a new array of longs. */
static long *dset_i64(gp_h5_reader *rd, hid_t loc, const char *name, hsize_t n) {
    long long *x = dset(rd, loc, name, H5T_INTEGER, H5T_NATIVE_LLONG, sizeof(long long), n);
    long *y = x ? malloc((n ? (size_t)n : 1) * sizeof *y) : NULL;
    if (x && !y)
        gp_h5_fail(rd, GP_ERR_NOMEM, "out of memory for dataset '%s'", name);
    for (hsize_t i = 0; y && i < n; i++)
        y[i] = (long)x[i];
    free(x);
    return y;
}

static hid_t open_group(gp_h5_reader *rd, hid_t loc, const char *name) {
    char shown[64];
    snprintf(shown, sizeof shown, "'%s'", name);
    return gp_h5_open_group(rd, loc, name, shown);
}

static void read_pi(gp_h5_reader *rd, hid_t file, gp_pi_snapshot *s) {
    hid_t g = open_group(rd, file, "pi");
    s->steps = attr_i64(rd, g, "steps", 0, LONG_MAX - 1);
    long n = attr_i64(rd, g, "n_native", 1, INT_MAX);
    long nf = attr_i64(rd, g, "n_frames", 0, INT_MAX);
    gp_display d;
    d.nx = (int)attr_i64(rd, g, "nx", 1, INT_MAX);
    d.nv = (int)attr_i64(rd, g, "nv", 1, INT_MAX);
    d.x_lo = attr_f64(rd, g, "x_lo");
    d.x_hi = attr_f64(rd, g, "x_hi");
    d.v_lo = attr_f64(rd, g, "v_lo");
    d.v_hi = attr_f64(rd, g, "v_hi");
    s->stats.step_loss_max = attr_f64(rd, g, "step_loss_max");
    s->stats.step_loss_sum = attr_f64(rd, g, "step_loss_sum");
    s->stats.step_loss_net = attr_f64(rd, g, "step_loss_net");
    s->stats.source_loss_max = attr_f64(rd, g, "source_loss_max");
    s->stats.renorm_kept = attr_f64(rd, g, "renorm_kept");
    s->stats.normalized = (int)attr_i64(rd, g, "normalized", 0, 1);
    s->stats.steps = s->steps;
    if (!rd->failed && (!(d.x_lo < d.x_hi) || !(d.v_lo < d.v_hi) || !isfinite(d.x_hi - d.x_lo) ||
                        !isfinite(d.v_hi - d.v_lo)))
        gp_h5_fail(rd, GP_ERR_IO, "the display box [%g, %g] x [%g, %g] is not a box", d.x_lo,
                   d.x_hi, d.v_lo, d.v_hi);
    hsize_t nj = (hsize_t)d.nx * (hsize_t)d.nv;
    if (!rd->failed && (nj > MAX_ELEMENTS || (hsize_t)nf * (nj + (hsize_t)n) > MAX_ELEMENTS))
        gp_h5_fail(rd, GP_ERR_IO, "%ld frames of %d x %d bins and %ld points are implausibly large",
                   nf, d.nx, d.nv, n);
    if (!rd->failed) {
        gp_error e;
        if (gp_result_alloc(&s->result, &d, (int)nf, (int)n, 0, &e) != GP_OK)
            gp_h5_fail(rd, e.status, "%s", e.message);
    }
    gp_result *r = &s->result;
    s->density = dset_f64(rd, g, "density", (hsize_t)n);
    double *arr[3] = {dset_f64(rd, g, "native_x", (hsize_t)n), dset_f64(rd, g, "native_v", (hsize_t)n),
                      dset_f64(rd, g, "native_w", (hsize_t)n)};
    double *ht = dset_f64(rd, g, "history_t", (hsize_t)s->steps + 1);
    double *hm = dset_f64(rd, g, "history_mass", (hsize_t)s->steps + 1);
    double *sc = dset_f64(rd, g, "frame_scalars", (hsize_t)nf * GP_CHECKPOINT_FRAME_SCALARS);
    double *joint = dset_f64(rd, g, "frame_joint", (hsize_t)nf * nj);
    double *mx = dset_f64(rd, g, "frame_marginal_x", (hsize_t)nf * (hsize_t)d.nx);
    double *mv = dset_f64(rd, g, "frame_marginal_v", (hsize_t)nf * (hsize_t)d.nv);
    double *nat = dset_f64(rd, g, "frame_native", (hsize_t)nf * (hsize_t)n);
    if (!rd->failed) {
        memcpy(r->native_x, arr[0], (size_t)n * sizeof *arr[0]);
        memcpy(r->native_v, arr[1], (size_t)n * sizeof *arr[1]);
        memcpy(r->native_w, arr[2], (size_t)n * sizeof *arr[2]);
        for (long i = 0; !rd->failed && i <= s->steps; i++) {
            gp_error e;
            if (!isfinite(ht[i]) || !isfinite(hm[i]))
                gp_h5_fail(rd, GP_ERR_IO, "mass history entry %ld is not finite", i);
            else if (gp_result_push_history(r, ht[i], hm[i], &e) != GP_OK)
                gp_h5_fail(rd, e.status, "%s", e.message);
        }
        for (long i = 0; i < nf; i++) {
            gp_frame *f = &r->frames[i];
            gp_checkpoint_frame_get(sc + (size_t)i * GP_CHECKPOINT_FRAME_SCALARS, f);
            memcpy(f->joint, joint + (size_t)i * nj, (size_t)nj * sizeof *joint);
            memcpy(f->marginal_x, mx + (size_t)i * (size_t)d.nx, (size_t)d.nx * sizeof *mx);
            memcpy(f->marginal_v, mv + (size_t)i * (size_t)d.nv, (size_t)d.nv * sizeof *mv);
            memcpy(f->native, nat + (size_t)i * (size_t)n, (size_t)n * sizeof *nat);
            if (!rd->failed && !isfinite(f->t))
                gp_h5_fail(rd, GP_ERR_IO, "frame %ld has time %g", i, f->t);
        }
    }
    for (int k = 0; k < 3; k++)
        free(arr[k]);
    free(ht);
    free(hm);
    free(sc);
    free(joint);
    free(mx);
    free(mv);
    free(nat);
    if (!rd->failed && g >= 0 && H5Aexists(g, "steady") > 0) { /* optional: steady.on 0 */
        gp_result_steady *q = &r->steady;
        q->on = (int)attr_i64(rd, g, "steady", 1, 1);
        q->lambda1 = attr_f64(rd, g, "steady_lambda1");
        q->lambda2_re = attr_f64(rd, g, "steady_lambda2_re");
        q->lambda2_im = attr_f64(rd, g, "steady_lambda2_im");
        q->gap = attr_f64(rd, g, "steady_gap");
        q->residual = attr_f64(rd, g, "steady_residual");
        q->applications = attr_i64(rd, g, "steady_applications", 0, LONG_MAX);
        q->period2 = (int)attr_i64(rd, g, "steady_period2", 0, 1);
        q->fell_back = (int)attr_i64(rd, g, "steady_fell_back", 0, 1);
        q->absorbing = (int)attr_i64(rd, g, "steady_absorbing", 0, 1);
        if (!rd->failed && H5Aexists(g, "steady_depth") > 0) /* optional: absent in older files */
            q->depth = (int)attr_i64(rd, g, "steady_depth", 0, 1000000);
        q->survival_ratio = attr_f64(rd, g, "qs_survival_ratio");
        q->escape_rate = attr_f64(rd, g, "qs_escape_rate");
        q->mean_first_passage = attr_f64(rd, g, "qs_mean_first_passage");
        q->mean_periods = attr_f64(rd, g, "qs_mean_periods");
    }
    char rel[512]; /* survival and the running period sum, when present (h5_reliability.h) */
    if (!rd->failed && g >= 0 && gp_h5_read_pi_reliability_state(g, r, s->steps, rel, sizeof rel))
        gp_h5_fail(rd, GP_ERR_IO, "%s", rel);
    if (g >= 0)
        H5Gclose(g);
}

static void read_mc(gp_h5_reader *rd, hid_t file, gp_mc_snapshot *s) {
    hid_t g = open_group(rd, file, "mc");
    s->samples = attr_i64(rd, g, "samples", 1, LONG_MAX);
    s->n_output = (int)attr_i64(rd, g, "n_output", 1, GP_MC_MAX_OUTPUT);
    s->n_chunks = (int)attr_i64(rd, g, "n_chunks", 1, GP_MC_CHUNKS);
    s->nx = (int)attr_i64(rd, g, "nx", 1, INT_MAX);
    s->nv = (int)attr_i64(rd, g, "nv", 1, INT_MAX);
    s->blocks_done = attr_i64(rd, g, "blocks_done", 0, LONG_MAX);
    hsize_t n_hist = (hsize_t)s->n_output * (hsize_t)s->nx * (hsize_t)s->nv;
    hsize_t n_sums = (hsize_t)s->n_output * (hsize_t)s->n_chunks * GP_MC_SNAPSHOT_RECORD;
    s->next_block = dset_i64(rd, g, "next_block", (hsize_t)s->n_chunks);
    s->hist = dset(rd, g, "hist", H5T_INTEGER, H5T_NATIVE_ULLONG, sizeof *s->hist, n_hist);
    s->sums = dset_f64(rd, g, "sums", n_sums);
    long *counts = dset_i64(rd, g, "counts", GP_MC_SNAPSHOT_COUNTS);
    if (counts)
        memcpy(s->counts, counts, sizeof s->counts);
    free(counts);
    for (int k = 0; !rd->failed && k < GP_MC_SNAPSHOT_COUNTS; k++)
        if (s->counts[k] < 0)
            gp_h5_fail(rd, GP_ERR_IO, "event count %d is negative", k);
    if (!rd->failed && g >= 0 && H5Aexists(g, "n_tally_sums") > 0) { /* optional */
        s->n_tally_sums = attr_i64(rd, g, "n_tally_sums", 0, 1L << 40);
        s->n_tally_counts = attr_i64(rd, g, "n_tally_counts", 0, 1L << 40);
        if (!rd->failed && s->n_tally_sums > 0)
            s->tally_sums = dset_f64(rd, g, "tally_sums", (hsize_t)s->n_tally_sums);
        if (!rd->failed && s->n_tally_counts > 0)
            s->tally_counts = dset(rd, g, "tally_counts", H5T_INTEGER, H5T_NATIVE_ULLONG,
                                   sizeof *s->tally_counts, (hsize_t)s->n_tally_counts);
    }
    for (hsize_t i = 0; !rd->failed && i < n_hist; i++)
        if (s->hist[i] > (unsigned long long)s->samples)
            gp_h5_fail(rd, GP_ERR_IO,
                       "bin count %llu (entry %llu of 'hist') exceeds the %ld samples", s->hist[i],
                       (unsigned long long)i, s->samples);
    if (g >= 0)
        H5Gclose(g);
}

static void read_file(gp_h5_reader *rd, hid_t file, void *ctx) {
    gp_checkpoint *ck = ctx;
    char *format = attr_string(rd, file, "format");
    if (format && strcmp(format, GP_CHECKPOINT_FORMAT_NAME))
        gp_h5_fail(rd, GP_ERR_IO, "not a gearpi checkpoint (attribute 'format' is '%.100s')",
                   format);
    free(format);
    long version = attr_i64(rd, file, "format_version", 1, INT_MAX);
    if (!rd->failed && version > GP_CHECKPOINT_FORMAT_VERSION)
        gp_h5_fail(rd, GP_ERR_UNSUPPORTED,
                   "layout version %ld is newer than this program reads (%d)", version,
                   GP_CHECKPOINT_FORMAT_VERSION);
    attr_string_into(rd, file, "kind", ck->kind, sizeof ck->kind);
    attr_string_into(rd, file, "version", ck->version, sizeof ck->version);
    unsigned long long hash = attr_u64(rd, file, "case_hash");
    ck->case_text = dset_string(rd, file, "case");
    if (!rd->failed && gp_checkpoint_hash(ck->case_text) != hash)
        gp_h5_fail(rd, GP_ERR_IO, "the case text does not match its hash %016llx (damaged file)",
                   hash);
    if (!rd->failed && !strcmp(ck->kind, "pi"))
        read_pi(rd, file, &ck->pi);
    else if (!rd->failed && !strcmp(ck->kind, "mc"))
        read_mc(rd, file, &ck->mc);
    else if (!rd->failed)
        gp_h5_fail(rd, GP_ERR_IO, "unknown kind '%s' (pi or mc)", ck->kind);
}

static void release(void *ctx) {
    gp_checkpoint_free(ctx);
}

gp_status gp_checkpoint_read(const char *path, gp_checkpoint *ck, gp_error *err) {
    if (!path || !ck)
        return gp_error_set(err, GP_ERR_INVALID, "read checkpoint: no path or no checkpoint");
    return gp_h5_read_file(path, "checkpoint ", read_file, ck, sizeof *ck, release, err);
}
