/* The HDF5 file of a d-dimensional result and of its checkpoint (gearpi/nd_h5.h). Layout
 * (docs/FORMAT.md): root attributes format, format_version, method, scheme, model, version,
 * d, period, dt, samples, seed, wall_seconds, has_se, has_density, case (and warnings);
 * /grid: coords, n, lo, hi; /history: t, mass; /frames: t, mass, mean [frames][d],
 * cov [frames][d][d] (and mass_se, mean_se, cov_se); /marginal1/C [frames][n_C];
 * /marginal2/A_B [frames][n_B][n_A] (and _se); /density [frames][n_{d-1}]...[n_0],
 * chunked, shuffled and deflated; a checkpoint adds /state: kind, step, frames_done,
 * values. */
#include "gearpi/nd_h5.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "io/h5_impl.h"
#include "io/h5_physical.h"

#define ND_FORMAT_NAME "gearpi-nd-result"
#define MAX_ELEMENTS ((hsize_t)1 << 33)

/* ---- writing ---- */

typedef struct {
    int failed;
    char what[256];
} writer;

static void wfail(writer *w, const char *what) {
    if (!w->failed)
        snprintf(w->what, sizeof w->what, "%s", what);
    w->failed = 1;
}

static void put_string(writer *w, hid_t loc, const char *name, const char *s) {
    size_t n = strlen(s) + 1;
    hid_t t = gp_h5_string_type(n, H5T_CSET_UTF8);
    if (t < 0 || gp_h5_put_attr(loc, name, t, t, 0, NULL, s) < 0)
        wfail(w, name);
    if (t >= 0)
        H5Tclose(t);
}

static void put_scalar(writer *w, hid_t loc, const char *name, hid_t ft, hid_t mt,
                       const void *v) {
    if (gp_h5_put_attr(loc, name, ft, mt, 0, NULL, v) < 0)
        wfail(w, name);
}

static void put_doubles(writer *w, hid_t loc, const char *name, int rank, const hsize_t *dims,
                        const double *v) {
    if (gp_h5_put_dset(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, rank, dims, H5P_DEFAULT,
                       v) < 0)
        wfail(w, name);
}

/* [frames][m] from the frames' arrays at offset off (member: which array). */
static void put_per_frame(writer *w, hid_t loc, const char *name, const gp_nd_result *r,
                          size_t member, long off, long m, int rank, const hsize_t *inner) {
    size_t nf = (size_t)r->n_frames;
    double *buf = malloc((nf ? nf : 1) * (size_t)m * sizeof *buf);
    if (!buf) {
        wfail(w, "out of memory");
        return;
    }
    for (size_t k = 0; k < nf; k++) {
        const double *src = *(double *const *)((const char *)&r->frames[k] + member);
        memcpy(buf + k * (size_t)m, src + off, (size_t)m * sizeof *buf);
    }
    hsize_t dims[4] = {nf, 0, 0, 0};
    for (int i = 0; i < rank - 1; i++)
        dims[1 + i] = inner[i];
    put_doubles(w, loc, name, rank, dims, buf);
    free(buf);
}

static void write_density(writer *w, hid_t file, const gp_nd_result *r) {
    int d = r->d, rank = d + 1;
    hsize_t dims[GP_ND_RESULT_MAX_DIM + 1], chunk[GP_ND_RESULT_MAX_DIM + 1];
    dims[0] = (hsize_t)r->n_frames;
    chunk[0] = 1;
    hsize_t prod = 1;
    for (int a = 0; a < d; a++) { /* dims[1 + i] is axis d - 1 - i: axis 0 fastest */
        int ax = d - 1 - a;
        dims[1 + a] = (hsize_t)r->n[ax];
    }
    for (int a = d - 1; a >= 0; a--) { /* whole fast axes up to about 64 Ki values */
        int ax = d - 1 - a;
        hsize_t c = prod * r->n[ax] <= 65536 ? (hsize_t)r->n[ax] : 1;
        chunk[1 + a] = c;
        prod *= c;
    }
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    hid_t sp = H5Screate_simple(rank, dims, NULL);
    herr_t ok = (dcpl < 0 || sp < 0) ? -1 : H5Pset_chunk(dcpl, rank, chunk);
    if (ok >= 0)
        ok = H5Pset_shuffle(dcpl);
    if (ok >= 0)
        ok = H5Pset_deflate(dcpl, 4);
    hid_t ds = ok < 0 ? -1
                      : H5Dcreate2(file, "density", H5T_IEEE_F64LE, sp, H5P_DEFAULT, dcpl,
                                   H5P_DEFAULT);
    for (int k = 0; ds >= 0 && ok >= 0 && k < r->n_frames; k++) {
        hsize_t start[GP_ND_RESULT_MAX_DIM + 1] = {0}, count[GP_ND_RESULT_MAX_DIM + 1];
        start[0] = (hsize_t)k;
        count[0] = 1;
        for (int a = 1; a < rank; a++)
            count[a] = dims[a];
        hid_t fs = H5Dget_space(ds), ms = H5Screate_simple(rank, count, NULL);
        ok = (fs < 0 || ms < 0) ? -1
                                : H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, count, NULL);
        if (ok >= 0)
            ok = H5Dwrite(ds, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, r->frames[k].density);
        if (fs >= 0)
            H5Sclose(fs);
        if (ms >= 0)
            H5Sclose(ms);
    }
    if (ds < 0 || ok < 0)
        wfail(w, "density");
    hid_t ids[] = {ds, sp, dcpl};
    gp_h5_close_ids(ids, 3);
}

/* /reliability (docs/FORMAT.md): attributes n_meshes, rate_window; per mesh a group with
 * attributes x_axis, v_axis (coordinate indices), coast, has_force and the datasets table
 * [frames][GP_ND_REL_COLUMNS] (columns attribute), table_se (with has_se), window
 * [frames][GP_ND_REL_WINDOW_COLUMNS] (window_columns attribute), window_se (with has_se),
 * back_speed and recontact_speed [frames][GP_IMPACT_BINS]. */
static void write_reliability(writer *w, hid_t file, const gp_nd_result *r) {
    hid_t g = H5Gcreate2(file, "reliability", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g < 0) {
        wfail(w, "reliability");
        return;
    }
    put_scalar(w, g, "n_meshes", H5T_STD_I32LE, H5T_NATIVE_INT, &r->n_meshes);
    put_scalar(w, g, "rate_window", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &r->rate_window);
    size_t nf = (size_t)r->n_frames;
    double *buf = malloc((nf ? nf : 1) * GP_IMPACT_BINS * sizeof *buf);
    char cols[256] = "";
    for (int c = 0; c < GP_ND_REL_COLUMNS; c++)
        snprintf(cols + strlen(cols), sizeof cols - strlen(cols), "%s%s", c ? "," : "",
                 gp_nd_rel_column_name(c));
    char wcols[256] = "";
    for (int c = 0; c < GP_ND_REL_WINDOW_COLUMNS; c++)
        snprintf(wcols + strlen(wcols), sizeof wcols - strlen(wcols), "%s%s", c ? "," : "",
                 gp_nd_rel_window_column_name(c));
    for (int i = 0; buf && i < r->n_meshes; i++) {
        const gp_nd_mesh *m = &r->mesh[i];
        hid_t mg = H5Gcreate2(g, m->name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        if (mg < 0) {
            wfail(w, "reliability mesh");
            break;
        }
        int has_force = m->force != NULL || (nf > 0 && r->frames[0].mesh_rel[i].force_rms > 0);
        put_scalar(w, mg, "x_axis", H5T_STD_I32LE, H5T_NATIVE_INT, &m->x_axis);
        put_scalar(w, mg, "v_axis", H5T_STD_I32LE, H5T_NATIVE_INT, &m->v_axis);
        put_scalar(w, mg, "coast", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &m->coast);
        put_scalar(w, mg, "has_force", H5T_STD_I32LE, H5T_NATIVE_INT, &has_force);
        put_string(w, mg, "columns", cols);
        hsize_t dims[2] = {nf, GP_ND_REL_COLUMNS};
        for (int se = 0; se <= r->has_se; se++) {
            for (size_t k = 0; k < nf; k++)
                gp_nd_rel_columns(&r->frames[k].mesh_rel[i], se, buf + k * GP_ND_REL_COLUMNS);
            put_doubles(w, mg, se ? "table_se" : "table", 2, dims, buf);
        }
        put_string(w, mg, "window_columns", wcols);
        dims[1] = GP_ND_REL_WINDOW_COLUMNS;
        for (int se = 0; se <= r->has_se; se++) {
            for (size_t k = 0; k < nf; k++)
                gp_nd_rel_window_columns(&r->frames[k].mesh_rel[i], se,
                                         buf + k * GP_ND_REL_WINDOW_COLUMNS);
            put_doubles(w, mg, se ? "window_se" : "window", 2, dims, buf);
        }
        dims[1] = GP_IMPACT_BINS;
        for (int which = 0; which < 2; which++) {
            for (size_t k = 0; k < nf; k++)
                memcpy(buf + k * GP_IMPACT_BINS,
                       which ? r->frames[k].mesh_rel[i].recontact_speed
                             : r->frames[k].mesh_rel[i].back_speed,
                       GP_IMPACT_BINS * sizeof *buf);
            put_doubles(w, mg, which ? "recontact_speed" : "back_speed", 2, dims, buf);
        }
        H5Gclose(mg);
    }
    if (!buf)
        wfail(w, "out of memory");
    free(buf);
    H5Gclose(g);
}

/* the root attributes of the steady-state figures (the 2-D result's names) */
static void write_steady_figures(writer *w, hid_t file, const gp_nd_result *r) {
    const gp_result_steady *q = &r->steady;
    int one = 1;
    put_scalar(w, file, "steady", H5T_STD_I32LE, H5T_NATIVE_INT, &one);
    put_scalar(w, file, "steady_lambda1", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &q->lambda1);
    put_scalar(w, file, "steady_residual", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &q->residual);
    put_scalar(w, file, "steady_applications", H5T_STD_I64LE, H5T_NATIVE_LONG, &q->applications);
    put_scalar(w, file, "steady_stepped_periods", H5T_STD_I64LE, H5T_NATIVE_LONG,
               &r->steady_stepped_periods);
    put_scalar(w, file, "steady_fell_back", H5T_STD_I32LE, H5T_NATIVE_INT, &q->fell_back);
    put_scalar(w, file, "steady_depth", H5T_STD_I32LE, H5T_NATIVE_INT, &q->depth);
}

/* /state/steady: the steady-state solve's state (kind "steady"; its iterate is /state/values) */
static void write_steady_state(writer *w, hid_t sg, const gp_nd_steady_state *q) {
    hid_t g = H5Gcreate2(sg, "steady", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g < 0) {
        wfail(w, "state/steady");
        return;
    }
    put_scalar(w, g, "stage", H5T_STD_I32LE, H5T_NATIVE_INT, &q->stage);
    put_scalar(w, g, "applications", H5T_STD_I64LE, H5T_NATIVE_LONG, &q->applications);
    put_scalar(w, g, "accel_periods", H5T_STD_I64LE, H5T_NATIVE_LONG, &q->accel_periods);
    put_scalar(w, g, "stepped_periods", H5T_STD_I64LE, H5T_NATIVE_LONG, &q->stepped_periods);
    put_scalar(w, g, "start_residual", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &q->start_residual);
    put_scalar(w, g, "accel_residual", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &q->accel_residual);
    put_scalar(w, g, "depth", H5T_STD_I32LE, H5T_NATIVE_INT, &q->depth);
    put_scalar(w, g, "m", H5T_STD_I32LE, H5T_NATIVE_INT, &q->m);
    put_scalar(w, g, "have_prev", H5T_STD_I32LE, H5T_NATIVE_INT, &q->have_prev);
    if (q->have_prev) {
        hsize_t n = (hsize_t)q->n, nm[2] = {(hsize_t)q->m, (hsize_t)q->n};
        hsize_t rr[2] = {(hsize_t)q->depth, (hsize_t)q->depth};
        put_doubles(w, g, "fp", 1, &n, q->fp);
        put_doubles(w, g, "gp", 1, &n, q->gp);
        if (q->m > 0) {
            put_doubles(w, g, "Q", 2, nm, q->Q);
            put_doubles(w, g, "dG", 2, nm, q->dG);
            put_doubles(w, g, "R", 2, rr, q->R);
        }
    }
    H5Gclose(g);
}

static void write_all(writer *w, hid_t file, const gp_nd_result *r, const gp_nd_state *s) {
    int d = r->d, one = GP_ND_H5_FORMAT_VERSION;
    put_string(w, file, "format", ND_FORMAT_NAME);
    put_scalar(w, file, "format_version", H5T_STD_I32LE, H5T_NATIVE_INT, &one);
    put_string(w, file, "method", r->method);
    put_string(w, file, "scheme", r->scheme);
    put_string(w, file, "model", r->model);
    put_string(w, file, "version", r->version);
    put_string(w, file, "case", r->case_text ? r->case_text : "");
    if (r->warnings)
        put_string(w, file, "warnings", r->warnings);
    put_scalar(w, file, "d", H5T_STD_I32LE, H5T_NATIVE_INT, &d);
    put_scalar(w, file, "has_se", H5T_STD_I32LE, H5T_NATIVE_INT, &r->has_se);
    put_scalar(w, file, "has_density", H5T_STD_I32LE, H5T_NATIVE_INT, &r->has_density);
    put_scalar(w, file, "period", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &r->period);
    put_scalar(w, file, "dt", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &r->dt);
    put_scalar(w, file, "wall_seconds", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &r->wall_seconds);
    put_scalar(w, file, "samples", H5T_STD_I64LE, H5T_NATIVE_LONG, &r->samples);
    put_scalar(w, file, "seed", H5T_STD_U64LE, H5T_NATIVE_ULLONG, &r->seed);
    if (r->steady.on) /* gearpi pi --steady: what the solve found (absent: no solve) */
        write_steady_figures(w, file, r);
    char pmsg[160];
    if (r->has_physical && gp_h5_write_scales(file, &r->physical, pmsg, sizeof pmsg) < 0)
        wfail(w, pmsg); /* the scales of a [physical] case (docs/UNITS.md) */
    /* grid */
    hid_t g = H5Gcreate2(file, "grid", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g < 0) {
        wfail(w, "grid");
        return;
    }
    const char *names[GP_ND_RESULT_MAX_DIM];
    for (int a = 0; a < d; a++)
        names[a] = r->coord[a];
    size_t sz;
    char *packed = gp_h5_pack_strings(names, (size_t)d, &sz);
    hid_t st = packed ? gp_h5_string_type(sz, H5T_CSET_UTF8) : -1;
    hsize_t nd = (hsize_t)d;
    if (st < 0 || gp_h5_put_dset(g, "coords", st, st, 1, &nd, H5P_DEFAULT, packed) < 0)
        wfail(w, "grid/coords");
    if (st >= 0)
        H5Tclose(st);
    free(packed);
    if (gp_h5_put_dset(g, "n", H5T_STD_I32LE, H5T_NATIVE_INT, 1, &nd, H5P_DEFAULT, r->n) < 0)
        wfail(w, "grid/n");
    put_doubles(w, g, "lo", 1, &nd, r->lo);
    put_doubles(w, g, "hi", 1, &nd, r->hi);
    H5Gclose(g);
    /* history */
    hid_t h = H5Gcreate2(file, "history", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    hsize_t nh = (hsize_t)r->n_history;
    if (h < 0) {
        wfail(w, "history");
        return;
    }
    put_doubles(w, h, "t", 1, &nh, r->history_t);
    put_doubles(w, h, "mass", 1, &nh, r->history_mass);
    H5Gclose(h);
    /* frames: times, moments */
    hid_t f = H5Gcreate2(file, "frames", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (f < 0) {
        wfail(w, "frames");
        return;
    }
    int nf = r->n_frames;
    double *col = malloc((size_t)(nf ? nf : 1) * 2 * sizeof *col);
    hsize_t hnf = (hsize_t)nf;
    if (!col) {
        wfail(w, "out of memory");
        H5Gclose(f);
        return;
    }
    for (int k = 0; k < nf; k++) {
        col[k] = r->frames[k].t;
        col[nf + k] = r->frames[k].mass;
    }
    put_doubles(w, f, "t", 1, &hnf, col);
    put_doubles(w, f, "mass", 1, &hnf, col + nf);
    hsize_t dd[2] = {(hsize_t)d, (hsize_t)d};
    put_per_frame(w, f, "mean", r, offsetof(gp_nd_frame, mean), 0, d, 2, dd);
    put_per_frame(w, f, "cov", r, offsetof(gp_nd_frame, cov), 0, (long)d * d, 3, dd);
    if (r->has_se) {
        for (int k = 0; k < nf; k++)
            col[k] = r->frames[k].mass_se;
        put_doubles(w, f, "mass_se", 1, &hnf, col);
        put_per_frame(w, f, "mean_se", r, offsetof(gp_nd_frame, mean_se), 0, d, 2, dd);
        put_per_frame(w, f, "cov_se", r, offsetof(gp_nd_frame, cov_se), 0, (long)d * d, 3, dd);
    }
    free(col);
    H5Gclose(f);
    /* marginals */
    hid_t m1 = H5Gcreate2(file, "marginal1", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    hid_t m2 = H5Gcreate2(file, "marginal2", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    for (int a = 0; m1 >= 0 && a < d; a++) {
        char name[32];
        hsize_t in[1] = {(hsize_t)r->n[a]};
        put_per_frame(w, m1, r->coord[a], r, offsetof(gp_nd_frame, marginal1), r->m1_offset[a],
                      r->n[a], 2, in);
        if (r->has_se) {
            snprintf(name, sizeof name, "%s_se", r->coord[a]);
            put_per_frame(w, m1, name, r, offsetof(gp_nd_frame, marginal1_se), r->m1_offset[a],
                          r->n[a], 2, in);
        }
    }
    for (int a = 0; m2 >= 0 && a < d; a++)
        for (int b = a + 1; b < d; b++) {
            char name[40];
            int p = gp_nd_pair_index(d, a, b);
            hsize_t in[2] = {(hsize_t)r->n[b], (hsize_t)r->n[a]};
            long m = (long)r->n[a] * r->n[b];
            snprintf(name, sizeof name, "%s_%s", r->coord[a], r->coord[b]);
            put_per_frame(w, m2, name, r, offsetof(gp_nd_frame, marginal2), r->m2_offset[p], m,
                          3, in);
            if (r->has_se) {
                snprintf(name, sizeof name, "%s_%s_se", r->coord[a], r->coord[b]);
                put_per_frame(w, m2, name, r, offsetof(gp_nd_frame, marginal2_se),
                              r->m2_offset[p], m, 3, in);
            }
        }
    if (m1 < 0 || m2 < 0)
        wfail(w, "marginals");
    if (m1 >= 0)
        H5Gclose(m1);
    if (m2 >= 0)
        H5Gclose(m2);
    if (r->has_density)
        write_density(w, file, r);
    if (r->n_meshes > 0)
        write_reliability(w, file, r);
    if (s) {
        hid_t sg = H5Gcreate2(file, "state", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        if (sg < 0) {
            wfail(w, "state");
            return;
        }
        put_string(w, sg, "kind", s->kind);
        put_scalar(w, sg, "step", H5T_STD_I64LE, H5T_NATIVE_LONG, &s->step);
        put_scalar(w, sg, "frames_done", H5T_STD_I32LE, H5T_NATIVE_INT, &s->frames_done);
        hsize_t nv = (hsize_t)s->n_values;
        put_doubles(w, sg, "values", 1, &nv, s->values);
        if (!strcmp(s->kind, "steady"))
            write_steady_state(w, sg, &s->steady);
        H5Gclose(sg);
    }
}

static gp_status write_file(const char *path, const gp_nd_result *r, const gp_nd_state *s,
                            const char *what, gp_error *err) {
    if (!r || !path || r->d < 1 || r->d > GP_ND_RESULT_MAX_DIM || (r->n_frames > 0 && !r->frames))
        return gp_error_set(err, GP_ERR_INVALID, "cannot write %s'%s': inconsistent result",
                            what, path ? path : "");
    char *tmp = gp_h5_temp_name(path);
    if (!tmp)
        return gp_error_set(err, GP_ERR_NOMEM, "cannot write %s'%s': out of memory", what, path);
    gp_h5_quiet q;
    gp_h5_quiet_begin(&q);
    writer w = {0, ""};
    hid_t fapl = gp_h5_file_access();
    hid_t file = fapl < 0 ? -1 : H5Fcreate(tmp, H5F_ACC_EXCL, H5P_DEFAULT, fapl);
    if (file < 0)
        wfail(&w, "creating the file");
    else
        write_all(&w, file, r, s);
    if (file >= 0 && H5Fclose(file) < 0)
        wfail(&w, "closing the file");
    if (fapl >= 0)
        H5Pclose(fapl);
    char h5[256];
    gp_h5_take_message(h5, sizeof h5);
    gp_h5_quiet_end(&q);
    gp_status st = GP_OK;
    if (w.failed) {
        st = gp_error_set(err, GP_ERR_IO, "cannot write %s'%s': %s%s%s%s", what, path, w.what,
                          h5[0] ? " (HDF5: " : "", h5, h5[0] ? ")" : "");
        unlink(tmp);
    } else if (rename(tmp, path) < 0) {
        st = gp_error_set(err, GP_ERR_IO, "cannot write %s'%s': renaming '%s' onto it: %s", what,
                          path, tmp, strerror(errno));
        unlink(tmp);
    }
    free(tmp);
    return st;
}

gp_status gp_nd_result_write_h5(const gp_nd_result *r, const char *path, gp_error *err) {
    return write_file(path, r, NULL, "", err);
}

gp_status gp_nd_checkpoint_write(const char *path, const gp_nd_result *r, const gp_nd_state *s,
                                 gp_error *err) {
    if (!s)
        return gp_error_set(err, GP_ERR_INVALID, "checkpoint: no state");
    return write_file(path, r, s, "checkpoint ", err);
}

/* ---- reading ---- */

typedef struct {
    gp_nd_result r;
    gp_nd_state s;
    int want_state;
} read_ctx;

static hid_t open_attr(gp_h5_reader *rd, hid_t loc, const char *name) {
    if (rd->failed)
        return -1;
    if (H5Aexists(loc, name) <= 0) {
        gp_h5_fail(rd, GP_ERR_IO, "attribute '%s' is missing", name);
        return -1;
    }
    hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
    if (a < 0)
        gp_h5_fail(rd, GP_ERR_IO, "cannot open attribute '%s'", name);
    return a;
}

static void get_scalar(gp_h5_reader *rd, hid_t loc, const char *name, hid_t mt, void *out) {
    hid_t a = open_attr(rd, loc, name);
    if (a < 0)
        return;
    hid_t sp = H5Aget_space(a);
    if (sp < 0 || H5Sget_simple_extent_npoints(sp) != 1 || H5Aread(a, mt, out) < 0)
        gp_h5_fail(rd, GP_ERR_IO, "attribute '%s' is not one number", name);
    if (sp >= 0)
        H5Sclose(sp);
    H5Aclose(a);
}

static char *get_string(gp_h5_reader *rd, hid_t loc, const char *name) {
    hid_t a = open_attr(rd, loc, name);
    if (a < 0)
        return NULL;
    hid_t t = H5Aget_type(a);
    char *s = NULL;
    int nomem = 0;
    if (t >= 0 && H5Tget_class(t) == H5T_STRING && !H5Tis_variable_str(t)) {
        hid_t mt = H5Tcopy(t); /* the file's character set */
        s = gp_h5_read_fixed_string(a, -1, mt, H5Tget_size(t), &nomem);
        if (mt >= 0)
            H5Tclose(mt);
    }
    if (!s)
        gp_h5_fail(rd, nomem ? GP_ERR_NOMEM : GP_ERR_IO, "attribute '%s' is not a string", name);
    if (t >= 0)
        H5Tclose(t);
    H5Aclose(a);
    return s;
}

static void get_string_into(gp_h5_reader *rd, hid_t loc, const char *name, char *out, size_t n) {
    char *s = get_string(rd, loc, name);
    if (s)
        snprintf(out, n, "%s", s);
    free(s);
}

/* Read dataset name of loc, which must hold exactly n doubles, into out. */
static void get_doubles(gp_h5_reader *rd, hid_t loc, const char *name, hsize_t n, double *out) {
    if (rd->failed)
        return;
    if (H5Lexists(loc, name, H5P_DEFAULT) <= 0) {
        gp_h5_fail(rd, GP_ERR_IO, "dataset '%s' is missing", name);
        return;
    }
    hid_t ds = H5Dopen2(loc, name, H5P_DEFAULT);
    hid_t sp = ds < 0 ? -1 : H5Dget_space(ds);
    hid_t t = ds < 0 ? -1 : H5Dget_type(ds);
    if (sp < 0 || t < 0 || H5Tget_class(t) != H5T_FLOAT ||
        (hsize_t)H5Sget_simple_extent_npoints(sp) != n)
        gp_h5_fail(rd, GP_ERR_IO, "dataset '%s' is not %llu numbers", name,
                   (unsigned long long)n);
    else if (n > 0 && H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0)
        gp_h5_fail(rd, GP_ERR_IO, "cannot read dataset '%s'", name);
    hid_t ids[] = {t, sp, ds};
    gp_h5_close_ids(ids, 3);
}

/* The [frames][m] dataset name into each frame's array at offset off. */
static void get_per_frame(gp_h5_reader *rd, hid_t loc, const char *name, gp_nd_result *r,
                          size_t member, long off, long m) {
    size_t nf = (size_t)r->n_frames;
    double *buf = malloc((nf ? nf : 1) * (size_t)m * sizeof *buf);
    if (!buf) {
        gp_h5_fail(rd, GP_ERR_NOMEM, "out of memory for '%s'", name);
        return;
    }
    get_doubles(rd, loc, name, nf * (hsize_t)m, buf);
    for (size_t k = 0; !rd->failed && k < nf; k++) {
        double *dst = *(double **)((char *)&r->frames[k] + member);
        memcpy(dst + off, buf + k * (size_t)m, (size_t)m * sizeof *buf);
    }
    free(buf);
}

static void read_density(gp_h5_reader *rd, hid_t file, gp_nd_result *r) {
    hid_t ds = H5Dopen2(file, "density", H5P_DEFAULT);
    hid_t fs = ds < 0 ? -1 : H5Dget_space(ds);
    int rank = r->d + 1;
    if (fs < 0 || H5Sget_simple_extent_ndims(fs) != rank ||
        (hsize_t)H5Sget_simple_extent_npoints(fs) != (hsize_t)r->n_frames * (hsize_t)r->size) {
        gp_h5_fail(rd, GP_ERR_IO, "dataset 'density' does not fit the grid");
    } else {
        for (int k = 0; !rd->failed && k < r->n_frames; k++) {
            hsize_t start[GP_ND_RESULT_MAX_DIM + 1] = {0}, count[GP_ND_RESULT_MAX_DIM + 1];
            start[0] = (hsize_t)k;
            count[0] = 1;
            for (int a = 0; a < r->d; a++)
                count[1 + a] = (hsize_t)r->n[r->d - 1 - a];
            hid_t ms = H5Screate_simple(rank, count, NULL);
            if (ms < 0 || H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, count, NULL) < 0 ||
                H5Dread(ds, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, r->frames[k].density) < 0)
                gp_h5_fail(rd, GP_ERR_IO, "cannot read frame %d of 'density'", k);
            if (ms >= 0)
                H5Sclose(ms);
        }
    }
    hid_t ids[] = {fs, ds};
    gp_h5_close_ids(ids, 2);
}

static void get_int_attr(gp_h5_reader *rd, hid_t loc, const char *name, int *out);

/* /reliability, when the file has it (write_reliability). */
static void read_reliability(gp_h5_reader *rd, hid_t file, gp_nd_result *r) {
    if (rd->failed || H5Lexists(file, "reliability", H5P_DEFAULT) <= 0)
        return;
    hid_t g = gp_h5_open_group(rd, file, "reliability", "/reliability");
    if (g < 0)
        return;
    int n = 0;
    get_int_attr(rd, g, "n_meshes", &n);
    get_scalar(rd, g, "rate_window", H5T_NATIVE_DOUBLE, &r->rate_window);
    if (!rd->failed && (n < 1 || n > GP_ND_MAX_MESHES))
        gp_h5_fail(rd, GP_ERR_IO, "/reliability: n_meshes %d", n);
    /* the meshes by their names' order (mesh1, mesh2, ...) */
    gp_nd_mesh m[GP_ND_MAX_MESHES];
    memset(m, 0, sizeof m);
    for (int i = 0; !rd->failed && i < n; i++) {
        char name[64];
        ssize_t len = H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, (hsize_t)i, name,
                                         sizeof name, H5P_DEFAULT);
        if (len <= 0 || len >= (ssize_t)sizeof m[i].name) {
            gp_h5_fail(rd, GP_ERR_IO, "/reliability: mesh %d has no name", i);
            break;
        }
        memcpy(m[i].name, name, (size_t)len + 1);
        hid_t mg = gp_h5_open_group(rd, g, name, "/reliability mesh");
        if (mg < 0)
            break;
        get_int_attr(rd, mg, "x_axis", &m[i].x_axis);
        get_int_attr(rd, mg, "v_axis", &m[i].v_axis);
        get_scalar(rd, mg, "coast", H5T_NATIVE_DOUBLE, &m[i].coast);
        H5Gclose(mg);
    }
    gp_error ierr;
    if (!rd->failed && gp_nd_result_alloc_meshes(r, n, m, &ierr) != GP_OK)
        gp_h5_fail(rd, GP_ERR_IO, "/reliability: %s", ierr.message);
    size_t nf = (size_t)r->n_frames;
    double *buf = rd->failed ? NULL : malloc((nf ? nf : 1) * GP_IMPACT_BINS * sizeof *buf);
    for (int i = 0; buf && !rd->failed && i < n; i++) {
        hid_t mg = gp_h5_open_group(rd, g, m[i].name, "/reliability mesh");
        for (int se = 0; mg >= 0 && se <= r->has_se; se++) {
            get_doubles(rd, mg, se ? "table_se" : "table", nf * GP_ND_REL_COLUMNS, buf);
            for (size_t k = 0; !rd->failed && k < nf; k++)
                gp_nd_rel_set_columns(&r->frames[k].mesh_rel[i], se,
                                      buf + k * GP_ND_REL_COLUMNS);
        }
        /* the window's rates; a file from before them: the counts' (MC) or the instant's */
        int has_window = mg >= 0 && H5Lexists(mg, "window", H5P_DEFAULT) > 0;
        for (int se = 0; mg >= 0 && se <= r->has_se; se++) {
            if (has_window)
                get_doubles(rd, mg, se ? "window_se" : "window", nf * GP_ND_REL_WINDOW_COLUMNS,
                            buf);
            for (size_t k = 0; !rd->failed && k < nf; k++) {
                gp_nd_mesh_rel *q = &r->frames[k].mesh_rel[i];
                double v[GP_ND_REL_COLUMNS], wv[GP_ND_REL_WINDOW_COLUMNS];
                gp_nd_rel_columns(q, se, v);
                for (int c = 0; c < GP_ND_REL_WINDOW_COLUMNS; c++)
                    wv[c] = v[3 + c]; /* rate_separation .. mean_back_speed */
                gp_nd_rel_set_window_columns(q, se, has_window
                                                        ? buf + k * GP_ND_REL_WINDOW_COLUMNS
                                                        : wv);
            }
        }
        for (int which = 0; mg >= 0 && which < 2; which++) {
            get_doubles(rd, mg, which ? "recontact_speed" : "back_speed", nf * GP_IMPACT_BINS,
                        buf);
            for (size_t k = 0; !rd->failed && k < nf; k++)
                memcpy(which ? r->frames[k].mesh_rel[i].recontact_speed
                             : r->frames[k].mesh_rel[i].back_speed,
                       buf + k * GP_IMPACT_BINS, GP_IMPACT_BINS * sizeof *buf);
        }
        if (mg >= 0)
            H5Gclose(mg);
    }
    free(buf);
    H5Gclose(g);
}

static void get_int_attr(gp_h5_reader *rd, hid_t loc, const char *name, int *out) {
    get_scalar(rd, loc, name, H5T_NATIVE_INT, out);
}

/* an array of exactly n doubles, allocated */
static double *get_array(gp_h5_reader *rd, hid_t loc, const char *name, size_t n) {
    if (rd->failed)
        return NULL;
    double *a = malloc((n ? n : 1) * sizeof *a);
    if (!a) {
        gp_h5_fail(rd, GP_ERR_NOMEM, "out of memory for /state/steady/%s", name);
        return NULL;
    }
    get_doubles(rd, loc, name, (hsize_t)n, a);
    return a;
}

static void read_steady_state(gp_h5_reader *rd, hid_t sg, gp_nd_state *s) {
    hid_t g = gp_h5_open_group(rd, sg, "steady", "/state/steady");
    if (g < 0)
        return;
    gp_nd_steady_state *q = &s->steady;
    get_scalar(rd, g, "stage", H5T_NATIVE_INT, &q->stage);
    get_scalar(rd, g, "applications", H5T_NATIVE_LONG, &q->applications);
    get_scalar(rd, g, "accel_periods", H5T_NATIVE_LONG, &q->accel_periods);
    get_scalar(rd, g, "stepped_periods", H5T_NATIVE_LONG, &q->stepped_periods);
    get_scalar(rd, g, "start_residual", H5T_NATIVE_DOUBLE, &q->start_residual);
    get_scalar(rd, g, "accel_residual", H5T_NATIVE_DOUBLE, &q->accel_residual);
    get_scalar(rd, g, "depth", H5T_NATIVE_INT, &q->depth);
    get_scalar(rd, g, "m", H5T_NATIVE_INT, &q->m);
    get_scalar(rd, g, "have_prev", H5T_NATIVE_INT, &q->have_prev);
    q->n = s->n_values;
    q->x = s->values;
    if (!rd->failed && (q->stage < 1 || q->stage > 3 || q->applications < 0 ||
                        q->depth < 0 || q->depth > 100000 || q->m < 0 || q->m > q->depth ||
                        (q->have_prev != 0 && q->have_prev != 1)))
        gp_h5_fail(rd, GP_ERR_IO, "/state/steady: stage %d, depth %d, m %d do not fit",
                   q->stage, q->depth, q->m);
    if (!rd->failed && q->have_prev) {
        size_t n = (size_t)q->n, nm = n * (size_t)q->m;
        q->fp = get_array(rd, g, "fp", n);
        q->gp = get_array(rd, g, "gp", n);
        if (q->m > 0) {
            q->Q = get_array(rd, g, "Q", nm);
            q->dG = get_array(rd, g, "dG", nm);
            q->R = get_array(rd, g, "R", (size_t)q->depth * (size_t)q->depth);
        }
    }
    H5Gclose(g);
}

/* the optional root attributes of the steady-state figures */
static void read_steady_figures(gp_h5_reader *rd, hid_t file, gp_nd_result *r) {
    if (rd->failed || H5Aexists(file, "steady") <= 0)
        return;
    gp_result_steady *q = &r->steady;
    get_scalar(rd, file, "steady", H5T_NATIVE_INT, &q->on);
    get_scalar(rd, file, "steady_lambda1", H5T_NATIVE_DOUBLE, &q->lambda1);
    get_scalar(rd, file, "steady_residual", H5T_NATIVE_DOUBLE, &q->residual);
    get_scalar(rd, file, "steady_applications", H5T_NATIVE_LONG, &q->applications);
    get_scalar(rd, file, "steady_stepped_periods", H5T_NATIVE_LONG, &r->steady_stepped_periods);
    get_scalar(rd, file, "steady_fell_back", H5T_NATIVE_INT, &q->fell_back);
    get_scalar(rd, file, "steady_depth", H5T_NATIVE_INT, &q->depth);
    q->lambda2_re = q->lambda2_im = q->gap = NAN;
    q->survival_ratio = q->escape_rate = q->mean_first_passage = q->mean_periods = NAN;
}

static void read_all(gp_h5_reader *rd, hid_t file, read_ctx *c) {
    char *format = get_string(rd, file, "format");
    if (!rd->failed && strcmp(format, ND_FORMAT_NAME))
        gp_h5_fail(rd, GP_ERR_IO, "not a d-dimensional result (format '%s')", format);
    free(format);
    int version = 0, d = 0, has_se = 0, has_density = 0;
    get_scalar(rd, file, "format_version", H5T_NATIVE_INT, &version);
    if (!rd->failed && version != GP_ND_H5_FORMAT_VERSION)
        gp_h5_fail(rd, GP_ERR_IO, "format_version %d (this program reads %d)", version,
                   GP_ND_H5_FORMAT_VERSION);
    get_scalar(rd, file, "d", H5T_NATIVE_INT, &d);
    get_scalar(rd, file, "has_se", H5T_NATIVE_INT, &has_se);
    get_scalar(rd, file, "has_density", H5T_NATIVE_INT, &has_density);
    if (!rd->failed && (d < 1 || d > GP_ND_RESULT_MAX_DIM))
        gp_h5_fail(rd, GP_ERR_IO, "attribute 'd' is %d", d);
    if (rd->failed)
        return;
    hid_t g = gp_h5_open_group(rd, file, "grid", "/grid");
    int n[GP_ND_RESULT_MAX_DIM] = {0};
    double lo[GP_ND_RESULT_MAX_DIM], hi[GP_ND_RESULT_MAX_DIM];
    char names[GP_ND_RESULT_MAX_DIM][8];
    const char *np[GP_ND_RESULT_MAX_DIM];
    if (g >= 0) {
        hid_t ds = H5Dopen2(g, "n", H5P_DEFAULT);
        if (ds < 0 || H5Dread(ds, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, n) < 0)
            gp_h5_fail(rd, GP_ERR_IO, "cannot read /grid/n");
        if (ds >= 0)
            H5Dclose(ds);
        get_doubles(rd, g, "lo", (hsize_t)d, lo);
        get_doubles(rd, g, "hi", (hsize_t)d, hi);
        ds = rd->failed ? -1 : H5Dopen2(g, "coords", H5P_DEFAULT);
        hid_t t = ds < 0 ? -1 : H5Dget_type(ds);
        size_t sz = t < 0 ? 0 : H5Tget_size(t);
        char *buf = sz ? calloc((size_t)d, sz + 1) : NULL;
        hid_t mt = buf ? H5Tcopy(t) : -1;
        if (mt < 0 || H5Tset_size(mt, sz) < 0 ||
            H5Dread(ds, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0)
            gp_h5_fail(rd, GP_ERR_IO, "cannot read /grid/coords");
        for (int a = 0; !rd->failed && a < d; a++) {
            snprintf(names[a], sizeof names[a], "%.*s", (int)sz, buf + (size_t)a * sz);
            np[a] = names[a];
        }
        free(buf);
        hid_t ids[] = {mt, t, ds, g};
        gp_h5_close_ids(ids, 4);
    }
    if (rd->failed)
        return;
    /* the frame count from /frames/t */
    hid_t f = gp_h5_open_group(rd, file, "frames", "/frames");
    hid_t ts = f < 0 ? -1 : H5Dopen2(f, "t", H5P_DEFAULT);
    hid_t tsp = ts < 0 ? -1 : H5Dget_space(ts);
    hssize_t nf = tsp < 0 ? -1 : H5Sget_simple_extent_npoints(tsp);
    hid_t ids0[] = {tsp, ts};
    gp_h5_close_ids(ids0, 2);
    if (!rd->failed && (nf < 0 || nf > 100000))
        gp_h5_fail(rd, GP_ERR_IO, "cannot read /frames/t");
    gp_error ierr;
    if (!rd->failed && gp_nd_result_init(&c->r, d, n, lo, hi, np, (int)nf, has_se, has_density,
                                         &ierr) != GP_OK)
        gp_h5_fail(rd, ierr.status, "%s", ierr.message);
    if (rd->failed) {
        if (f >= 0)
            H5Gclose(f);
        return;
    }
    gp_nd_result *r = &c->r;
    get_string_into(rd, file, "method", r->method, sizeof r->method);
    get_string_into(rd, file, "scheme", r->scheme, sizeof r->scheme);
    get_string_into(rd, file, "model", r->model, sizeof r->model);
    get_string_into(rd, file, "version", r->version, sizeof r->version);
    r->case_text = get_string(rd, file, "case");
    if (!rd->failed && H5Aexists(file, "warnings") > 0)
        r->warnings = get_string(rd, file, "warnings");
    get_scalar(rd, file, "period", H5T_NATIVE_DOUBLE, &r->period);
    get_scalar(rd, file, "dt", H5T_NATIVE_DOUBLE, &r->dt);
    get_scalar(rd, file, "wall_seconds", H5T_NATIVE_DOUBLE, &r->wall_seconds);
    get_scalar(rd, file, "samples", H5T_NATIVE_LONG, &r->samples);
    get_scalar(rd, file, "seed", H5T_NATIVE_ULLONG, &r->seed);
    char pmsg[200];
    if (!rd->failed &&
        gp_h5_read_scales(file, &r->physical, &r->has_physical, pmsg, sizeof pmsg) < 0)
        gp_h5_fail(rd, GP_ERR_IO, "%s", pmsg);
    double *col = malloc((size_t)(nf ? nf : 1) * sizeof *col);
    if (!col)
        gp_h5_fail(rd, GP_ERR_NOMEM, "out of memory");
    get_doubles(rd, f, "t", (hsize_t)nf, col);
    for (int k = 0; !rd->failed && k < nf; k++)
        r->frames[k].t = col[k];
    get_doubles(rd, f, "mass", (hsize_t)nf, col);
    for (int k = 0; !rd->failed && k < nf; k++)
        r->frames[k].mass = col[k];
    get_per_frame(rd, f, "mean", r, offsetof(gp_nd_frame, mean), 0, d);
    get_per_frame(rd, f, "cov", r, offsetof(gp_nd_frame, cov), 0, (long)d * d);
    if (has_se) {
        get_doubles(rd, f, "mass_se", (hsize_t)nf, col);
        for (int k = 0; !rd->failed && k < nf; k++)
            r->frames[k].mass_se = col[k];
        get_per_frame(rd, f, "mean_se", r, offsetof(gp_nd_frame, mean_se), 0, d);
        get_per_frame(rd, f, "cov_se", r, offsetof(gp_nd_frame, cov_se), 0, (long)d * d);
    }
    free(col);
    if (f >= 0)
        H5Gclose(f);
    hid_t m1 = gp_h5_open_group(rd, file, "marginal1", "/marginal1");
    for (int a = 0; m1 >= 0 && a < d; a++) {
        char name[32];
        get_per_frame(rd, m1, r->coord[a], r, offsetof(gp_nd_frame, marginal1), r->m1_offset[a],
                      r->n[a]);
        snprintf(name, sizeof name, "%s_se", r->coord[a]);
        if (has_se)
            get_per_frame(rd, m1, name, r, offsetof(gp_nd_frame, marginal1_se), r->m1_offset[a],
                          r->n[a]);
    }
    if (m1 >= 0)
        H5Gclose(m1);
    hid_t m2 = gp_h5_open_group(rd, file, "marginal2", "/marginal2");
    for (int a = 0; m2 >= 0 && a < d; a++)
        for (int b = a + 1; b < d; b++) {
            char name[40];
            int p = gp_nd_pair_index(d, a, b);
            long m = (long)r->n[a] * r->n[b];
            snprintf(name, sizeof name, "%s_%s", r->coord[a], r->coord[b]);
            get_per_frame(rd, m2, name, r, offsetof(gp_nd_frame, marginal2), r->m2_offset[p], m);
            snprintf(name, sizeof name, "%s_%s_se", r->coord[a], r->coord[b]);
            if (has_se)
                get_per_frame(rd, m2, name, r, offsetof(gp_nd_frame, marginal2_se),
                              r->m2_offset[p], m);
        }
    if (m2 >= 0)
        H5Gclose(m2);
    if (!rd->failed && has_density)
        read_density(rd, file, r);
    read_reliability(rd, file, r);
    read_steady_figures(rd, file, r);
    hid_t h = gp_h5_open_group(rd, file, "history", "/history");
    if (h >= 0) {
        hid_t ds = H5Dopen2(h, "t", H5P_DEFAULT);
        hid_t sp = ds < 0 ? -1 : H5Dget_space(ds);
        hssize_t nh = sp < 0 ? -1 : H5Sget_simple_extent_npoints(sp);
        hid_t ids[] = {sp, ds};
        gp_h5_close_ids(ids, 2);
        double *ht = nh > 0 ? malloc((size_t)nh * sizeof *ht) : NULL;
        double *hm = nh > 0 ? malloc((size_t)nh * sizeof *hm) : NULL;
        if (nh < 0 || (nh > 0 && (!ht || !hm)))
            gp_h5_fail(rd, GP_ERR_IO, "cannot read /history");
        get_doubles(rd, h, "t", (hsize_t)(nh > 0 ? nh : 0), ht);
        get_doubles(rd, h, "mass", (hsize_t)(nh > 0 ? nh : 0), hm);
        for (hssize_t i = 0; !rd->failed && i < nh; i++)
            if (gp_nd_result_push_history(r, ht[i], hm[i], &ierr) != GP_OK)
                gp_h5_fail(rd, GP_ERR_NOMEM, "out of memory for the history");
        free(ht);
        free(hm);
        H5Gclose(h);
    }
    if (!c->want_state || rd->failed)
        return;
    hid_t sg = gp_h5_open_group(rd, file, "state", "/state (not a checkpoint)");
    if (sg < 0)
        return;
    get_string_into(rd, sg, "kind", c->s.kind, sizeof c->s.kind);
    get_scalar(rd, sg, "step", H5T_NATIVE_LONG, &c->s.step);
    get_scalar(rd, sg, "frames_done", H5T_NATIVE_INT, &c->s.frames_done);
    hid_t ds = rd->failed ? -1 : H5Dopen2(sg, "values", H5P_DEFAULT);
    hid_t sp = ds < 0 ? -1 : H5Dget_space(ds);
    hssize_t nv = sp < 0 ? -1 : H5Sget_simple_extent_npoints(sp);
    hid_t ids[] = {sp, ds};
    gp_h5_close_ids(ids, 2);
    if (!rd->failed && (nv < 0 || (hsize_t)nv > MAX_ELEMENTS))
        gp_h5_fail(rd, GP_ERR_IO, "cannot read /state/values");
    c->s.values = rd->failed ? NULL : malloc((size_t)(nv ? nv : 1) * sizeof(double));
    if (!rd->failed && !c->s.values)
        gp_h5_fail(rd, GP_ERR_NOMEM, "out of memory for /state/values");
    c->s.n_values = nv;
    get_doubles(rd, sg, "values", (hsize_t)nv, c->s.values);
    if (!rd->failed && (c->s.frames_done < 0 || c->s.frames_done > r->n_frames || c->s.step < 0))
        gp_h5_fail(rd, GP_ERR_IO, "/state: step %ld, frames_done %d do not fit", c->s.step,
                   c->s.frames_done);
    if (!rd->failed && !strcmp(c->s.kind, "steady"))
        read_steady_state(rd, sg, &c->s);
    H5Gclose(sg);
}

static void read_result(gp_h5_reader *rd, hid_t file, void *vctx) {
    read_ctx *c = vctx;
    c->want_state = 0;
    read_all(rd, file, c);
}

static void read_checkpoint(gp_h5_reader *rd, hid_t file, void *vctx) {
    read_ctx *c = vctx;
    c->want_state = 1;
    read_all(rd, file, c);
}

void gp_nd_state_free(gp_nd_state *s) {
    if (!s)
        return;
    free(s->values);
    s->steady.x = NULL; /* the same buffer as values */
    gp_nd_steady_state_free(&s->steady);
    memset(s, 0, sizeof *s);
}

static void release(void *vctx) {
    read_ctx *c = vctx;
    gp_nd_result_free(&c->r);
    gp_nd_state_free(&c->s);
}

gp_status gp_nd_result_read_h5(const char *path, gp_nd_result *r, gp_error *err) {
    read_ctx c;
    gp_status st = gp_h5_read_file(path, "", read_result, &c, sizeof c, release, err);
    *r = c.r;
    if (st != GP_OK)
        memset(r, 0, sizeof *r);
    return st;
}

gp_status gp_nd_checkpoint_read(const char *path, gp_nd_result *r, gp_nd_state *s,
                                gp_error *err) {
    read_ctx c;
    gp_status st = gp_h5_read_file(path, "checkpoint ", read_checkpoint, &c, sizeof c, release,
                                   err);
    *r = c.r;
    *s = c.s;
    if (st != GP_OK) {
        memset(r, 0, sizeof *r);
        memset(s, 0, sizeof *s);
    }
    return st;
}

int gp_nd_result_probe_h5(const char *path) {
    if (!path || access(path, R_OK) != 0)
        return 0;
    gp_h5_quiet q;
    gp_h5_quiet_begin(&q);
    int yes = 0;
    if (H5Fis_hdf5(path) > 0) {
        hid_t fapl = gp_h5_file_access();
        hid_t file = fapl < 0 ? -1 : H5Fopen(path, H5F_ACC_RDONLY, fapl);
        if (file >= 0 && H5Aexists(file, "format") > 0) {
            gp_error e;
            gp_h5_reader rd = {path, "", &e, 0, GP_OK};
            char *s = get_string(&rd, file, "format");
            yes = s && !strcmp(s, ND_FORMAT_NAME);
            free(s);
        }
        if (file >= 0)
            H5Fclose(file);
        if (fapl >= 0)
            H5Pclose(fapl);
    }
    H5Eclear2(H5E_DEFAULT);
    gp_h5_quiet_end(&q);
    return yes;
}
