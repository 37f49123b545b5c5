/* Writing a checkpoint (checkpoint.h) in the layout of docs/FORMAT.md ("Checkpoints"),
 * atomically: as the result writer (h5_write.c) the file is built in memory with HDF5's
 * core driver, written to "PATH.tmp.<pid>", flushed to disk (fsync) and renamed onto PATH
 * only when complete; on any error the temporary is removed and an existing checkpoint is
 * kept. Arrays are stored one-dimensional, in the order of the snapshot types, with
 * their exact bits (IEEE doubles, 64-bit integers). HDF5 C API 1.10. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "io/checkpoint_impl.h"
#include "io/h5_impl.h"
#include "io/h5_reliability.h"

typedef struct writer {
    const char *path;
    gp_error *err;
    int failed;
    gp_status status;
} writer;

static void fail(writer *w, gp_status st, const char *what, const char *name) {
    if (w->failed)
        return;
    char h5[512];
    gp_h5_take_message(h5, sizeof h5);
    w->status = gp_error_set(w->err, st, "cannot write checkpoint '%s': %s %s%s%s%s", w->path,
                             what, name, h5[0] ? " (HDF5: " : "", h5, h5[0] ? ")" : "");
    w->failed = 1;
}

static void attr(writer *w, hid_t loc, const char *name, hid_t ftype, hid_t mtype,
                 const void *value) {
    if (w->failed)
        return;
    if (gp_h5_put_attr(loc, name, ftype, mtype, 0, NULL, value) < 0)
        fail(w, GP_ERR_IO, "attribute", name);
}

static void attr_f64(writer *w, hid_t loc, const char *name, double v) {
    attr(w, loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v);
}

static void attr_i64(writer *w, hid_t loc, const char *name, long v) {
    long long x = v;
    attr(w, loc, name, H5T_STD_I64LE, H5T_NATIVE_LLONG, &x);
}

static void attr_u64(writer *w, hid_t loc, const char *name, unsigned long long v) {
    attr(w, loc, name, H5T_STD_U64LE, H5T_NATIVE_ULLONG, &v);
}

/* A fixed-length NUL-terminated string of strlen(s) + 1 bytes: attribute, or (as_dataset)
 * scalar dataset for texts of any length. */
static void string(writer *w, hid_t loc, const char *name, const char *s, int as_dataset) {
    if (w->failed)
        return;
    hid_t t = gp_h5_string_type(strlen(s) + 1, H5T_CSET_ASCII);
    herr_t st = t < 0 ? -1 : 0;
    if (st >= 0 && as_dataset)
        st = gp_h5_put_dset(loc, name, t, t, 0, NULL, H5P_DEFAULT, s);
    else if (st >= 0)
        st = gp_h5_put_attr(loc, name, t, t, 0, NULL, s);
    if (t >= 0)
        H5Tclose(t);
    if (st < 0)
        fail(w, GP_ERR_IO, as_dataset ? "dataset" : "attribute", name);
}

/* A one-dimensional dataset of n elements (data may be NULL when n is 0). */
static void dset(writer *w, hid_t loc, const char *name, hid_t ftype, hid_t mtype, size_t n,
                 const void *data) {
    if (w->failed)
        return;
    hsize_t dims[1] = {(hsize_t)n};
    if (gp_h5_put_dset(loc, name, ftype, mtype, 1, dims, H5P_DEFAULT, data) < 0)
        fail(w, GP_ERR_IO, "dataset", name);
}

static void dset_f64(writer *w, hid_t loc, const char *name, size_t n, const double *data) {
    dset(w, loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, n, data);
}

static void dset_i64(writer *w, hid_t loc, const char *name, size_t n, const long *data) {
    long long *x = malloc((n ? n : 1) * sizeof *x);
    if (!x) {
        fail(w, GP_ERR_NOMEM, "out of memory for", name);
        return;
    }
    for (size_t i = 0; i < n; i++)
        x[i] = data[i];
    dset(w, loc, name, H5T_STD_I64LE, H5T_NATIVE_LLONG, n, x);
    free(x);
}

static hid_t group(writer *w, hid_t loc, const char *name) {
    if (w->failed)
        return -1;
    hid_t g = H5Gcreate2(loc, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g < 0)
        fail(w, GP_ERR_IO, "group", name);
    return g;
}

static gp_status check_pi(const gp_pi_snapshot *s, const char *path, gp_error *err) {
    const gp_result *r = &s->result;
    if (s->steps < 0 || r->n_native < 1 || !s->density || !r->native_x || !r->native_v ||
        !r->native_w || r->display.nx < 1 || r->display.nv < 1 || r->n_frames < 0 ||
        (r->n_frames > 0 && !r->frames) || r->n_history != s->steps + 1 || !r->history_t ||
        !r->history_mass)
        return gp_error_set(err, GP_ERR_INVALID,
                            "cannot write checkpoint '%s': inconsistent path-integration state "
                            "(step %ld, %d points, %d frames, %d mass values)",
                            path, s->steps, r->n_native, r->n_frames, r->n_history);
    for (int i = 0; i < r->n_frames; i++)
        if (!r->frames[i].joint || !r->frames[i].marginal_x || !r->frames[i].marginal_v ||
            !r->frames[i].native)
            return gp_error_set(err, GP_ERR_INVALID,
                                "cannot write checkpoint '%s': frame %d lacks a density", path, i);
    return GP_OK;
}

static gp_status check_mc(const gp_mc_snapshot *s, const char *path, gp_error *err) {
    if (s->samples < 1 || s->n_output < 1 || s->n_chunks < 1 || s->nx < 1 || s->nv < 1 ||
        s->blocks_done < 0 || !s->next_block || !s->hist || !s->sums || s->n_tally_sums < 0 ||
        s->n_tally_counts < 0 || (s->n_tally_sums > 0 && !s->tally_sums) ||
        (s->n_tally_counts > 0 && !s->tally_counts))
        return gp_error_set(err, GP_ERR_INVALID,
                            "cannot write checkpoint '%s': inconsistent Monte Carlo state "
                            "(%ld samples, %d outputs, %d chunks)",
                            path, s->samples, s->n_output, s->n_chunks);
    return GP_OK;
}

/* /pi: the path-integration snapshot, frames stacked along one axis. */
static void write_pi(writer *w, hid_t file, const gp_pi_snapshot *s) {
    const gp_result *r = &s->result;
    const gp_display *d = &r->display;
    hid_t g = group(w, file, "pi");
    attr_i64(w, g, "steps", s->steps);
    attr_i64(w, g, "n_native", r->n_native);
    attr_i64(w, g, "n_frames", r->n_frames);
    attr_i64(w, g, "nx", d->nx);
    attr_i64(w, g, "nv", d->nv);
    attr_f64(w, g, "x_lo", d->x_lo);
    attr_f64(w, g, "x_hi", d->x_hi);
    attr_f64(w, g, "v_lo", d->v_lo);
    attr_f64(w, g, "v_hi", d->v_hi);
    attr_f64(w, g, "step_loss_max", s->stats.step_loss_max);
    attr_f64(w, g, "step_loss_sum", s->stats.step_loss_sum);
    attr_f64(w, g, "step_loss_net", s->stats.step_loss_net);
    attr_f64(w, g, "source_loss_max", s->stats.source_loss_max);
    attr_f64(w, g, "renorm_kept", s->stats.renorm_kept);
    attr_i64(w, g, "normalized", s->stats.normalized);
    size_t n = (size_t)r->n_native, nf = (size_t)r->n_frames, nj = (size_t)d->nx * (size_t)d->nv;
    dset_f64(w, g, "density", n, s->density);
    dset_f64(w, g, "native_x", n, r->native_x);
    dset_f64(w, g, "native_v", n, r->native_v);
    dset_f64(w, g, "native_w", n, r->native_w);
    dset_f64(w, g, "history_t", (size_t)r->n_history, r->history_t);
    dset_f64(w, g, "history_mass", (size_t)r->n_history, r->history_mass);
    double *sc = malloc((nf ? nf : 1) * GP_CHECKPOINT_FRAME_SCALARS * sizeof *sc);
    double *joint = malloc((nf ? nf : 1) * nj * sizeof *joint);
    double *mx = malloc((nf ? nf : 1) * (size_t)d->nx * sizeof *mx);
    double *mv = malloc((nf ? nf : 1) * (size_t)d->nv * sizeof *mv);
    double *nat = malloc((nf ? nf : 1) * n * sizeof *nat);
    if (!sc || !joint || !mx || !mv || !nat) {
        fail(w, GP_ERR_NOMEM, "out of memory for", "the frames");
    } else {
        for (size_t i = 0; i < nf; i++) {
            const gp_frame *f = &r->frames[i];
            gp_checkpoint_frame_put(f, sc + i * GP_CHECKPOINT_FRAME_SCALARS);
            memcpy(joint + i * nj, f->joint, nj * sizeof *joint);
            memcpy(mx + i * (size_t)d->nx, f->marginal_x, (size_t)d->nx * sizeof *mx);
            memcpy(mv + i * (size_t)d->nv, f->marginal_v, (size_t)d->nv * sizeof *mv);
            memcpy(nat + i * n, f->native, n * sizeof *nat);
        }
        dset_f64(w, g, "frame_scalars", nf * GP_CHECKPOINT_FRAME_SCALARS, sc);
        dset_f64(w, g, "frame_joint", nf * nj, joint);
        dset_f64(w, g, "frame_marginal_x", nf * (size_t)d->nx, mx);
        dset_f64(w, g, "frame_marginal_v", nf * (size_t)d->nv, mv);
        dset_f64(w, g, "frame_native", nf * n, nat);
    }
    free(sc);
    free(joint);
    free(mx);
    free(mv);
    free(nat);
    if (r->steady.on) { /* what the steady-state solve found (optional: absent, steady.on 0) */
        const gp_result_steady *q = &r->steady;
        attr_i64(w, g, "steady", 1);
        attr_f64(w, g, "steady_lambda1", q->lambda1);
        attr_f64(w, g, "steady_lambda2_re", q->lambda2_re);
        attr_f64(w, g, "steady_lambda2_im", q->lambda2_im);
        attr_f64(w, g, "steady_gap", q->gap);
        attr_f64(w, g, "steady_residual", q->residual);
        attr_i64(w, g, "steady_applications", q->applications);
        attr_i64(w, g, "steady_period2", q->period2);
        attr_i64(w, g, "steady_fell_back", q->fell_back);
        attr_i64(w, g, "steady_absorbing", q->absorbing);
        attr_i64(w, g, "steady_depth", q->depth);
        attr_f64(w, g, "qs_survival_ratio", q->survival_ratio);
        attr_f64(w, g, "qs_escape_rate", q->escape_rate);
        attr_f64(w, g, "qs_mean_first_passage", q->mean_first_passage);
        attr_f64(w, g, "qs_mean_periods", q->mean_periods);
    }
    char rel[512]; /* survival and the running period sum (h5_reliability.h) */
    if (!w->failed && g >= 0 && gp_h5_write_pi_reliability_state(g, r, s->steps, rel, sizeof rel))
        fail(w, GP_ERR_IO, "reliability state:", rel);
    if (g >= 0 && H5Gclose(g) < 0)
        fail(w, GP_ERR_IO, "group", "pi (closing)");
}

/* /mc: the Monte Carlo snapshot. */
static void write_mc(writer *w, hid_t file, const gp_mc_snapshot *s) {
    hid_t g = group(w, file, "mc");
    attr_i64(w, g, "samples", s->samples);
    attr_i64(w, g, "n_output", s->n_output);
    attr_i64(w, g, "n_chunks", s->n_chunks);
    attr_i64(w, g, "nx", s->nx);
    attr_i64(w, g, "nv", s->nv);
    attr_i64(w, g, "blocks_done", s->blocks_done);
    size_t n_hist = (size_t)s->n_output * (size_t)s->nx * (size_t)s->nv;
    size_t n_sums = (size_t)s->n_output * (size_t)s->n_chunks * GP_MC_SNAPSHOT_RECORD;
    dset_i64(w, g, "next_block", (size_t)s->n_chunks, s->next_block);
    dset(w, g, "hist", H5T_STD_U64LE, H5T_NATIVE_ULLONG, n_hist, s->hist);
    dset_f64(w, g, "sums", n_sums, s->sums);
    dset_i64(w, g, "counts", GP_MC_SNAPSHOT_COUNTS, s->counts);
    if (s->n_tally_sums > 0 || s->n_tally_counts > 0) { /* reliability counts (optional) */
        attr_i64(w, g, "n_tally_sums", s->n_tally_sums);
        attr_i64(w, g, "n_tally_counts", s->n_tally_counts);
        dset_f64(w, g, "tally_sums", (size_t)s->n_tally_sums, s->tally_sums);
        dset(w, g, "tally_counts", H5T_STD_U64LE, H5T_NATIVE_ULLONG, (size_t)s->n_tally_counts,
             s->tally_counts);
    }
    if (g >= 0 && H5Gclose(g) < 0)
        fail(w, GP_ERR_IO, "group", "mc (closing)");
}

/* The whole file as an image in memory (malloc'ed into *image, *size). */
static void build_image(writer *w, const gp_checkpoint *ck, const char *name,
                        unsigned char **image, size_t *size) {
    *image = NULL;
    *size = 0;
    hid_t file = gp_h5_create_image(name);
    if (file < 0)
        fail(w, GP_ERR_IO, "cannot create the file in memory", "");
    string(w, file, "format", GP_CHECKPOINT_FORMAT_NAME, 0);
    attr_i64(w, file, "format_version", GP_CHECKPOINT_FORMAT_VERSION);
    string(w, file, "kind", ck->kind, 0);
    string(w, file, "version", ck->version, 0);
    attr_u64(w, file, "case_hash", gp_checkpoint_hash(ck->case_text));
    string(w, file, "case", ck->case_text ? ck->case_text : "", 1);
    if (!strcmp(ck->kind, "pi"))
        write_pi(w, file, &ck->pi);
    else
        write_mc(w, file, &ck->mc);
    if (!w->failed && H5Fflush(file, H5F_SCOPE_GLOBAL) < 0)
        fail(w, GP_ERR_IO, "cannot flush the file in memory", "");
    ssize_t n = w->failed ? -1 : H5Fget_file_image(file, NULL, 0);
    if (!w->failed && n <= 0)
        fail(w, GP_ERR_IO, "cannot take the file image", "");
    if (!w->failed) {
        *image = malloc((size_t)n);
        if (!*image)
            fail(w, GP_ERR_NOMEM, "out of memory for the file image", "");
        else if (H5Fget_file_image(file, *image, (size_t)n) != n)
            fail(w, GP_ERR_IO, "cannot take the file image", "");
        else
            *size = (size_t)n;
    }
    if (file >= 0 && H5Fclose(file) < 0)
        fail(w, GP_ERR_IO, "closing the file in memory", "");
    if (w->failed) {
        free(*image);
        *image = NULL;
        *size = 0;
    }
}

gp_status gp_checkpoint_write(const char *path, const gp_checkpoint *ck, gp_error *err) {
    if (!path || !path[0] || !ck)
        return gp_error_set(err, GP_ERR_INVALID, "write checkpoint: no checkpoint or no path");
    int is_pi = !strcmp(ck->kind, "pi");
    if (!is_pi && strcmp(ck->kind, "mc"))
        return gp_error_set(err, GP_ERR_INVALID, "cannot write checkpoint '%s': kind '%.7s'",
                            path, ck->kind);
    if (!memchr(ck->version, '\0', sizeof ck->version))
        return gp_error_set(err, GP_ERR_INVALID,
                            "cannot write checkpoint '%s': version is not terminated", path);
    gp_status st = is_pi ? check_pi(&ck->pi, path, err) : check_mc(&ck->mc, path, err);
    if (st != GP_OK)
        return st;
    char *tmp = gp_h5_temp_name(path);
    if (!tmp)
        return gp_error_set(err, GP_ERR_NOMEM, "cannot write checkpoint '%s': out of memory", path);
    writer w = {path, err, 0, GP_OK};
    unsigned char *image = NULL;
    size_t size = 0;
    gp_h5_quiet quiet;
    gp_h5_quiet_begin(&quiet);
    build_image(&w, ck, tmp, &image, &size);
    gp_h5_quiet_end(&quiet);
    if (!w.failed)
        w.status = gp_h5_put_image(path, tmp, "checkpoint ", image, size, err);
    free(image);
    free(tmp);
    return w.status;
}
