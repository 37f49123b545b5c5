/* The reliability and first-passage parts of a result file (h5_reliability.h; layout in
 * docs/FORMAT.md): the table of reliability quantities per output time (and its standard
 * errors for Monte Carlo), the impact-speed densities, the average over the last period,
 * and the survival and first-passage-time density of an absorbing run. Both groups are
 * optional, so files written before them still read. HDF5 C API 1.10. */
#include "io/h5_reliability.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/reliability.h"
#include "io/h5_impl.h"

static const char *const columns[GP_H5_RELIABILITY_COLUMNS] = {
    "t",                "back_contact",       "separated",       "drive_contact",
    "rate_separation",  "rate_recontact",     "rate_back_impact", "mean_back_speed",
    "rate_wall_lo",     "rate_wall_hi",       "mean_wall_speed_lo", "mean_wall_speed_hi"};

typedef struct io {
    char *msg;
    size_t n;
    int failed;
} io;

static void failf(io *s, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void failf(io *s, const char *fmt, ...) {
    if (s->failed)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(s->msg, s->n, fmt, ap);
    va_end(ap);
    s->failed = 1;
}

static void to_row(double t, const gp_reliability *a, double *row) {
    double v[GP_H5_RELIABILITY_COLUMNS] = {
        t, a->region[0], a->region[1], a->region[2], a->rate_separation, a->rate_recontact,
        a->rate_back_impact, a->mean_back_speed, a->rate_wall[0], a->rate_wall[1],
        a->mean_wall_speed[0], a->mean_wall_speed[1]};
    memcpy(row, v, sizeof v);
}

static void from_row(const double *row, gp_reliability *a) {
    a->region[0] = row[1], a->region[1] = row[2], a->region[2] = row[3];
    a->rate_separation = row[4], a->rate_recontact = row[5];
    a->rate_back_impact = row[6], a->mean_back_speed = row[7];
    a->rate_wall[0] = row[8], a->rate_wall[1] = row[9];
    a->mean_wall_speed[0] = row[10], a->mean_wall_speed[1] = row[11];
}

/* ---- writing ----------------------------------------------------------------------- */

static void w_dset(io *s, hid_t loc, const char *name, int rank, const hsize_t *dims,
                   const double *data) {
    if (s->failed)
        return;
    if (gp_h5_put_dset(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, rank, dims, H5P_DEFAULT,
                       data) < 0)
        failf(s, "dataset %s", name);
}

static void w_attr(io *s, hid_t loc, const char *name, hid_t ftype, hid_t mtype,
                   const void *value) {
    if (s->failed)
        return;
    if (gp_h5_put_attr(loc, name, ftype, mtype, 0, NULL, value) < 0)
        failf(s, "attribute %s", name);
}

static void w_attr_string(io *s, hid_t loc, const char *name, const char *text) {
    hid_t t = gp_h5_string_type(strlen(text) + 1, H5T_CSET_UTF8);
    if (t < 0) {
        failf(s, "string type of attribute %s", name);
        return;
    }
    w_attr(s, loc, name, t, t, text);
    H5Tclose(t);
}

/* The column names as a string array attribute of dataset name in loc. */
static void w_columns(io *s, hid_t loc, const char *name) {
    if (s->failed)
        return;
    size_t size;
    char *buf = gp_h5_pack_strings(columns, GP_H5_RELIABILITY_COLUMNS, &size);
    hid_t d = H5Dopen2(loc, name, H5P_DEFAULT), t = gp_h5_string_type(size, H5T_CSET_UTF8);
    hsize_t dims[1] = {GP_H5_RELIABILITY_COLUMNS};
    hid_t sp = H5Screate_simple(1, dims, NULL);
    hid_t a = (!buf || d < 0 || t < 0 || sp < 0)
                  ? -1
                  : H5Acreate2(d, "columns", t, sp, H5P_DEFAULT, H5P_DEFAULT);
    herr_t st = -1;
    if (a >= 0) {
        st = H5Awrite(a, t, buf);
        if (H5Aclose(a) < 0)
            st = -1;
    }
    gp_h5_close_ids((hid_t[]){sp, t, d}, 3);
    free(buf);
    if (st < 0)
        failf(s, "attribute columns of %s", name);
}

static void write_reliability(io *s, hid_t file, const gp_result *r) {
    int nf = r->n_frames;
    int with_se = nf > 0 && r->frames[0].joint_se; /* Monte Carlo */
    int speeds = 1;
    for (int i = 0; i < nf; i++)
        speeds = speeds && r->frames[i].impact_speed && r->frames[i].impact_speed_hi;
    hid_t g = H5Gcreate2(file, "reliability", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g < 0) {
        failf(s, "group /reliability");
        return;
    }
    w_attr(s, g, "rate_window", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &r->rate_window);
    size_t cells = (size_t)(nf ? nf : 1) * GP_H5_RELIABILITY_COLUMNS;
    double *tab = malloc(cells * sizeof *tab), *se = malloc(cells * sizeof *se);
    double *sp = malloc((size_t)(nf ? nf : 1) * GP_IMPACT_BINS * sizeof *sp);
    double *sh = malloc((size_t)(nf ? nf : 1) * GP_IMPACT_BINS * sizeof *sh);
    if (!tab || !se || !sp || !sh) {
        failf(s, "out of memory for /reliability");
    } else {
        for (int i = 0; i < nf; i++) {
            const gp_frame *f = &r->frames[i];
            to_row(f->t, &f->reliability, tab + (size_t)i * GP_H5_RELIABILITY_COLUMNS);
            to_row(0.0, &f->reliability_se, se + (size_t)i * GP_H5_RELIABILITY_COLUMNS);
            if (speeds) {
                memcpy(sp + (size_t)i * GP_IMPACT_BINS, f->impact_speed,
                       GP_IMPACT_BINS * sizeof *sp);
                memcpy(sh + (size_t)i * GP_IMPACT_BINS, f->impact_speed_hi,
                       GP_IMPACT_BINS * sizeof *sh);
            }
        }
        hsize_t dims[2] = {(hsize_t)nf, GP_H5_RELIABILITY_COLUMNS};
        w_dset(s, g, "table", 2, dims, tab);
        w_columns(s, g, "table");
        if (with_se) {
            w_dset(s, g, "table_se", 2, dims, se);
            w_columns(s, g, "table_se");
        }
        if (speeds) {
            double u_max = fmax(fabs(r->display.v_lo), fabs(r->display.v_hi));
            double centre[GP_IMPACT_BINS];
            for (int k = 0; k < GP_IMPACT_BINS; k++)
                centre[k] = (k + 0.5) * u_max / GP_IMPACT_BINS;
            hsize_t one[1] = {GP_IMPACT_BINS}, two[2] = {(hsize_t)nf, GP_IMPACT_BINS};
            w_dset(s, g, "speed", 1, one, centre);
            w_dset(s, g, "impact_speed", 2, two, sp);
            w_dset(s, g, "impact_speed_hi", 2, two, sh);
        }
        if (r->has_period_reliability) {
            double row[GP_H5_RELIABILITY_COLUMNS], row_se[GP_H5_RELIABILITY_COLUMNS];
            to_row(r->period_t1, &r->period_reliability, row);
            to_row(0.0, &r->period_reliability_se, row_se);
            w_attr(s, g, "period_t0", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &r->period_t0);
            w_attr(s, g, "period_t1", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &r->period_t1);
            hsize_t one[1] = {GP_H5_RELIABILITY_COLUMNS};
            w_dset(s, g, "period", 1, one, row);
            w_columns(s, g, "period");
            if (with_se) {
                w_dset(s, g, "period_se", 1, one, row_se);
                w_columns(s, g, "period_se");
            }
        }
    }
    free(tab);
    free(se);
    free(sp);
    free(sh);
    if (H5Gclose(g) < 0)
        failf(s, "group /reliability (closing)");
}

static void write_first_passage(io *s, hid_t file, const gp_result *r) {
    if (r->n_survival > 0 && (!r->survival_t || !r->survival || !r->first_passage)) {
        failf(s, "/first_passage: %d entries without storage", r->n_survival);
        return;
    }
    hid_t g = H5Gcreate2(file, "first_passage", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g < 0) {
        failf(s, "group /first_passage");
        return;
    }
    char region[64];
    gp_absorb_format(&r->absorb, region, sizeof region);
    w_attr_string(s, g, "absorb", region);
    hsize_t n[1] = {(hsize_t)r->n_survival};
    w_dset(s, g, "t", 1, n, r->survival_t);
    w_dset(s, g, "survival", 1, n, r->survival);
    w_dset(s, g, "density", 1, n, r->first_passage);
    if (r->survival_se && r->first_passage_se) {
        w_dset(s, g, "survival_se", 1, n, r->survival_se);
        w_dset(s, g, "density_se", 1, n, r->first_passage_se);
    }
    if (r->steady.on && r->steady.absorbing) { /* started from the quasi-stationary density */
        const gp_result_steady *q = &r->steady;
        int one = 1;
        w_attr(s, g, "quasi_stationary", H5T_STD_I32LE, H5T_NATIVE_INT, &one);
        w_attr(s, g, "qs_survival_ratio", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &q->survival_ratio);
        w_attr(s, g, "qs_escape_rate", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &q->escape_rate);
        w_attr(s, g, "qs_mean_first_passage", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
               &q->mean_first_passage);
        w_attr(s, g, "qs_mean_periods", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &q->mean_periods);
    }
    if (H5Gclose(g) < 0)
        failf(s, "group /first_passage (closing)");
}

int gp_h5_write_reliability(hid_t file, const gp_result *r, char *msg, size_t n) {
    io s = {msg, n, 0};
    if (n > 0)
        msg[0] = '\0';
    if (r->has_reliability)
        write_reliability(&s, file, r);
    if (r->absorb.active)
        write_first_passage(&s, file, r);
    return s.failed ? -1 : 0;
}

/* ---- reading ----------------------------------------------------------------------- */

static int has(hid_t loc, const char *name) { return H5Lexists(loc, name, H5P_DEFAULT) > 0; }

/* Read dataset where/name, floating-point, of exactly rank and dims, into out. */
static void r_dset(io *s, hid_t loc, const char *where, const char *name, int rank,
                   const hsize_t *want, double *out) {
    if (s->failed)
        return;
    if (!has(loc, name)) {
        failf(s, "dataset %s/%s is missing", where, name);
        return;
    }
    hid_t d = H5Dopen2(loc, name, H5P_DEFAULT);
    hid_t t = d < 0 ? -1 : H5Dget_type(d), sp = d < 0 ? -1 : H5Dget_space(d);
    int ok = t >= 0 && sp >= 0 && H5Tget_class(t) == H5T_FLOAT && H5Tget_size(t) >= 2 &&
             H5Tget_size(t) <= 16 && H5Sget_simple_extent_ndims(sp) == rank;
    hsize_t dims[2] = {0, 0}, count = 1;
    if (ok && H5Sget_simple_extent_dims(sp, dims, NULL) < 0)
        ok = 0;
    for (int i = 0; ok && i < rank; i++) {
        ok = dims[i] == want[i];
        count *= want[i];
    }
    if (!ok)
        failf(s, "dataset %s/%s is not a floating-point array of the expected shape", where,
              name);
    else if (count > 0 && H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0)
        failf(s, "cannot read dataset %s/%s", where, name);
    for (hsize_t i = 0; !s->failed && i < count; i++)
        if (isnan(out[i]))
            failf(s, "dataset %s/%s has NaN at element %llu", where, name,
                  (unsigned long long)i);
    gp_h5_close_ids((hid_t[]){t, sp, d}, 3);
}

static double r_attr_double(io *s, hid_t loc, const char *where, const char *name) {
    double v = 0.0;
    if (s->failed)
        return v;
    hid_t a = H5Aexists(loc, name) > 0 ? H5Aopen(loc, name, H5P_DEFAULT) : -1;
    hid_t t = a < 0 ? -1 : H5Aget_type(a);
    if (a < 0 || t < 0 || H5Tget_class(t) != H5T_FLOAT || H5Aread(a, H5T_NATIVE_DOUBLE, &v) < 0)
        failf(s, "attribute '%s' of %s is missing or not a number", name, where);
    if (t >= 0)
        H5Tclose(t);
    if (a >= 0)
        H5Aclose(a);
    return v;
}

/* A fixed-length string attribute into buf (n bytes). */
static void r_attr_string(io *s, hid_t loc, const char *where, const char *name, char *buf,
                          size_t n) {
    if (s->failed)
        return;
    hid_t a = H5Aexists(loc, name) > 0 ? H5Aopen(loc, name, H5P_DEFAULT) : -1;
    hid_t ft = a < 0 ? -1 : H5Aget_type(a);
    int ok = ft >= 0 && H5Tget_class(ft) == H5T_STRING && H5Tis_variable_str(ft) == 0 &&
             H5Tget_size(ft) < n;
    hid_t mt = ok ? H5Tcopy(H5T_C_S1) : -1;
    memset(buf, 0, n);
    if (!ok || mt < 0 || H5Tset_size(mt, n) < 0 || H5Tset_strpad(mt, H5T_STR_NULLTERM) < 0 ||
        H5Tset_cset(mt, H5Tget_cset(ft)) < 0 || H5Aread(a, mt, buf) < 0)
        failf(s, "attribute '%s' of %s is missing or not a short string", name, where);
    buf[n - 1] = '\0';
    gp_h5_close_ids((hid_t[]){mt, ft, a}, 3);
}

static void read_reliability(io *s, hid_t file, gp_result *r) {
    hid_t g = H5Gopen2(file, "reliability", H5P_DEFAULT);
    if (g < 0) {
        failf(s, "cannot open group /reliability");
        return;
    }
    int nf = r->n_frames;
    r->rate_window = r_attr_double(s, g, "/reliability", "rate_window");
    size_t cells = (size_t)(nf ? nf : 1) * GP_H5_RELIABILITY_COLUMNS;
    double *tab = malloc(cells * sizeof *tab);
    double *sp = malloc((size_t)(nf ? nf : 1) * GP_IMPACT_BINS * sizeof *sp);
    double *sh = malloc((size_t)(nf ? nf : 1) * GP_IMPACT_BINS * sizeof *sh);
    if (!tab || !sp || !sh)
        failf(s, "out of memory for /reliability");
    hsize_t dims[2] = {(hsize_t)nf, GP_H5_RELIABILITY_COLUMNS};
    r_dset(s, g, "/reliability", "table", 2, dims, tab);
    for (int i = 0; !s->failed && i < nf; i++) {
        const double *row = tab + (size_t)i * GP_H5_RELIABILITY_COLUMNS;
        if (row[0] != r->frames[i].t)
            failf(s, "/reliability/table row %d has t = %.17g, frame %d is at %.17g", i, row[0],
                  i, r->frames[i].t);
        from_row(row, &r->frames[i].reliability);
    }
    if (!s->failed && has(g, "table_se")) {
        r_dset(s, g, "/reliability", "table_se", 2, dims, tab);
        for (int i = 0; !s->failed && i < nf; i++)
            from_row(tab + (size_t)i * GP_H5_RELIABILITY_COLUMNS, &r->frames[i].reliability_se);
    }
    if (!s->failed && has(g, "impact_speed")) {
        hsize_t two[2] = {(hsize_t)nf, GP_IMPACT_BINS};
        r_dset(s, g, "/reliability", "impact_speed", 2, two, sp);
        r_dset(s, g, "/reliability", "impact_speed_hi", 2, two, sh);
        gp_error e;
        if (!s->failed && gp_result_alloc_reliability(r, &e) != GP_OK)
            failf(s, "%s", e.message);
        for (int i = 0; !s->failed && i < nf; i++) {
            memcpy(r->frames[i].impact_speed, sp + (size_t)i * GP_IMPACT_BINS,
                   GP_IMPACT_BINS * sizeof *sp);
            memcpy(r->frames[i].impact_speed_hi, sh + (size_t)i * GP_IMPACT_BINS,
                   GP_IMPACT_BINS * sizeof *sh);
        }
    }
    if (!s->failed && has(g, "period")) {
        double row[GP_H5_RELIABILITY_COLUMNS];
        hsize_t one[1] = {GP_H5_RELIABILITY_COLUMNS};
        r->period_t0 = r_attr_double(s, g, "/reliability", "period_t0");
        r->period_t1 = r_attr_double(s, g, "/reliability", "period_t1");
        r_dset(s, g, "/reliability", "period", 1, one, row);
        from_row(row, &r->period_reliability);
        if (!s->failed && has(g, "period_se")) {
            r_dset(s, g, "/reliability", "period_se", 1, one, row);
            from_row(row, &r->period_reliability_se);
        }
        if (!s->failed && !(r->period_t0 < r->period_t1))
            failf(s, "/reliability: period [%g, %g] is empty", r->period_t0, r->period_t1);
        r->has_period_reliability = !s->failed;
    }
    free(tab);
    free(sp);
    free(sh);
    H5Gclose(g);
    if (!s->failed)
        r->has_reliability = 1;
}

static void read_first_passage(io *s, hid_t file, gp_result *r) {
    hid_t g = H5Gopen2(file, "first_passage", H5P_DEFAULT);
    if (g < 0) {
        failf(s, "cannot open group /first_passage");
        return;
    }
    char text[64];
    r_attr_string(s, g, "/first_passage", "absorb", text, sizeof text);
    gp_error e;
    if (!s->failed && (gp_absorb_parse(text, &r->absorb, &e) != GP_OK || !r->absorb.active))
        failf(s, "attribute 'absorb' of /first_passage: '%s' is not an absorbing region", text);
    hid_t d = s->failed ? -1 : H5Dopen2(g, "t", H5P_DEFAULT);
    hid_t sp = d < 0 ? -1 : H5Dget_space(d);
    hsize_t n = 0;
    if (!s->failed && (sp < 0 || H5Sget_simple_extent_ndims(sp) != 1 ||
                       H5Sget_simple_extent_dims(sp, &n, NULL) < 0 || n > (1u << 30)))
        failf(s, "dataset /first_passage/t is missing or not one-dimensional");
    if (sp >= 0)
        H5Sclose(sp);
    if (d >= 0)
        H5Dclose(d);
    int with_se = has(g, "survival_se");
    if (!s->failed && gp_result_alloc_survival(r, (int)n, with_se, &e) != GP_OK)
        failf(s, "%s", e.message);
    hsize_t dims[1] = {n};
    r_dset(s, g, "/first_passage", "t", 1, dims, r->survival_t);
    r_dset(s, g, "/first_passage", "survival", 1, dims, r->survival);
    r_dset(s, g, "/first_passage", "density", 1, dims, r->first_passage);
    if (with_se) {
        r_dset(s, g, "/first_passage", "survival_se", 1, dims, r->survival_se);
        r_dset(s, g, "/first_passage", "density_se", 1, dims, r->first_passage_se);
    }
    if (!s->failed && H5Aexists(g, "quasi_stationary") > 0) { /* optional */
        gp_result_steady *q = &r->steady;
        q->absorbing = 1;
        q->survival_ratio = r_attr_double(s, g, "/first_passage", "qs_survival_ratio");
        q->escape_rate = r_attr_double(s, g, "/first_passage", "qs_escape_rate");
        q->mean_first_passage = r_attr_double(s, g, "/first_passage", "qs_mean_first_passage");
        q->mean_periods = r_attr_double(s, g, "/first_passage", "qs_mean_periods");
    }
    H5Gclose(g);
}

int gp_h5_read_reliability(hid_t file, gp_result *r, char *msg, size_t n) {
    io s = {msg, n, 0};
    if (n > 0)
        msg[0] = '\0';
    if (has(file, "reliability"))
        read_reliability(&s, file, r);
    if (!s.failed && has(file, "first_passage"))
        read_first_passage(&s, file, r);
    return s.failed ? -1 : 0;
}

/* ---- checkpoints ------------------------------------------------------------------- */

int gp_h5_write_pi_reliability_state(hid_t g, const gp_result *r, long steps, char *msg,
                                     size_t n) {
    io s = {msg, n, 0};
    if (n > 0)
        msg[0] = '\0';
    if (r->n_survival > 0) {
        if (steps + 1 > r->n_survival || !r->survival_t || !r->survival || !r->first_passage) {
            failf(&s, "survival of %d entries at step %ld", r->n_survival, steps);
            return -1;
        }
        hsize_t len[1] = {(hsize_t)steps + 1};
        w_dset(&s, g, "survival_t", 1, len, r->survival_t);
        w_dset(&s, g, "survival", 1, len, r->survival);
        w_dset(&s, g, "first_passage", 1, len, r->first_passage);
    }
    if (r->has_period_reliability == 2) {
        double row[GP_H5_RELIABILITY_COLUMNS];
        to_row(0.0, &r->period_reliability, row);
        hsize_t len[1] = {GP_H5_RELIABILITY_COLUMNS};
        w_dset(&s, g, "period_sum", 1, len, row);
    }
    return s.failed ? -1 : 0;
}

int gp_h5_read_pi_reliability_state(hid_t g, gp_result *r, long steps, char *msg, size_t n) {
    io s = {msg, n, 0};
    if (n > 0)
        msg[0] = '\0';
    if (has(g, "survival")) {
        gp_error e;
        if (steps + 1 > (1L << 30) || gp_result_alloc_survival(r, (int)(steps + 1), 0, &e) != GP_OK)
            failf(&s, "no room for %ld survival entries", steps + 1);
        hsize_t len[1] = {(hsize_t)steps + 1};
        r_dset(&s, g, "checkpoint", "survival_t", 1, len, r->survival_t);
        r_dset(&s, g, "checkpoint", "survival", 1, len, r->survival);
        r_dset(&s, g, "checkpoint", "first_passage", 1, len, r->first_passage);
    }
    if (!s.failed && has(g, "period_sum")) {
        double row[GP_H5_RELIABILITY_COLUMNS];
        hsize_t len[1] = {GP_H5_RELIABILITY_COLUMNS};
        r_dset(&s, g, "checkpoint", "period_sum", 1, len, row);
        from_row(row, &r->period_reliability);
        r->has_period_reliability = s.failed ? 0 : 2;
    }
    return s.failed ? -1 : 0;
}
