/* Allocation and lookup for gp_result (see gearpi/result.h), including the optional
 * reliability arrays (impact-speed densities per frame, survival and first passage). */
#include "gearpi/result.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

const char *gp_region_name(int region) {
    static const char *const names[GP_N_REGIONS] = {"back_contact", "separated", "drive_contact"};
    return (region >= 0 && region < GP_N_REGIONS) ? names[region] : NULL;
}

double gp_display_x(const gp_display *d, int ix) {
    return d->x_lo + (ix + 0.5) * (d->x_hi - d->x_lo) / d->nx;
}

double gp_display_v(const gp_display *d, int iv) {
    return d->v_lo + (iv + 0.5) * (d->v_hi - d->v_lo) / d->nv;
}

static double *zeros(size_t n, int *ok) {
    double *p = calloc(n ? n : 1, sizeof *p);
    if (!p)
        *ok = 0;
    return p;
}

gp_status gp_result_alloc(gp_result *r, const gp_display *d, int n_frames, int n_native,
                          int with_se, gp_error *err) {
    memset(r, 0, sizeof *r);
    if (d->nx < 1 || d->nv < 1 || n_frames < 0 || n_native < 0)
        return gp_error_set(err, GP_ERR_INVALID, "result: bad sizes (%d x %d display, %d frames)",
                            d->nx, d->nv, n_frames);
    r->display = *d;
    r->n_frames = n_frames;
    r->n_native = n_native;
    int ok = 1;
    size_t nj = (size_t)d->nx * (size_t)d->nv;
    r->frames = calloc(n_frames ? (size_t)n_frames : 1, sizeof *r->frames);
    if (!r->frames)
        ok = 0;
    if (ok && n_native > 0) {
        r->native_x = zeros((size_t)n_native, &ok);
        r->native_v = zeros((size_t)n_native, &ok);
        r->native_w = zeros((size_t)n_native, &ok);
    }
    for (int i = 0; ok && i < n_frames; i++) {
        gp_frame *f = &r->frames[i];
        f->joint = zeros(nj, &ok);
        f->marginal_x = zeros((size_t)d->nx, &ok);
        f->marginal_v = zeros((size_t)d->nv, &ok);
        if (n_native > 0)
            f->native = zeros((size_t)n_native, &ok);
        if (with_se) {
            f->joint_se = zeros(nj, &ok);
            f->marginal_x_se = zeros((size_t)d->nx, &ok);
            f->marginal_v_se = zeros((size_t)d->nv, &ok);
        }
    }
    if (!ok) {
        gp_result_free(r);
        return gp_error_set(err, GP_ERR_NOMEM, "result: out of memory (%d frames of %d x %d)",
                            n_frames, d->nx, d->nv);
    }
    return GP_OK;
}

gp_status gp_result_alloc_reliability(gp_result *r, gp_error *err) {
    int ok = 1;
    for (int i = 0; ok && i < r->n_frames; i++) {
        gp_frame *f = &r->frames[i];
        if (!f->impact_speed)
            f->impact_speed = zeros(GP_IMPACT_BINS, &ok);
        if (ok && !f->impact_speed_hi)
            f->impact_speed_hi = zeros(GP_IMPACT_BINS, &ok);
    }
    if (!ok)
        return gp_error_set(err, GP_ERR_NOMEM,
                            "result: out of memory for the impact-speed densities of %d frames",
                            r->n_frames);
    r->has_reliability = 1;
    return GP_OK;
}

static void free_survival(gp_result *r) {
    free(r->survival_t);
    free(r->survival);
    free(r->first_passage);
    free(r->survival_se);
    free(r->first_passage_se);
    r->survival_t = r->survival = r->first_passage = r->survival_se = r->first_passage_se = NULL;
    r->n_survival = 0;
}

gp_status gp_result_alloc_survival(gp_result *r, int n, int with_se, gp_error *err) {
    free_survival(r);
    if (n < 0)
        return gp_error_set(err, GP_ERR_INVALID, "result: %d survival entries", n);
    int ok = 1;
    r->survival_t = zeros((size_t)n, &ok);
    r->survival = zeros((size_t)n, &ok);
    r->first_passage = zeros((size_t)n, &ok);
    if (with_se) {
        r->survival_se = zeros((size_t)n, &ok);
        r->first_passage_se = zeros((size_t)n, &ok);
    }
    if (!ok) {
        free_survival(r);
        return gp_error_set(err, GP_ERR_NOMEM, "result: out of memory for %d survival entries",
                            n);
    }
    r->n_survival = n;
    return GP_OK;
}

gp_status gp_result_push_history(gp_result *r, double t, double mass, gp_error *err) {
    int n = r->n_history;
    if ((n & (n - 1)) == 0) { /* grow at powers of two */
        size_t cap = n ? 2 * (size_t)n : 16;
        double *ht = realloc(r->history_t, cap * sizeof *ht);
        if (!ht)
            return gp_error_set(err, GP_ERR_NOMEM, "result: out of memory for mass history");
        r->history_t = ht;
        double *hm = realloc(r->history_mass, cap * sizeof *hm);
        if (!hm)
            return gp_error_set(err, GP_ERR_NOMEM, "result: out of memory for mass history");
        r->history_mass = hm;
    }
    r->history_t[n] = t;
    r->history_mass[n] = mass;
    r->n_history = n + 1;
    return GP_OK;
}

gp_status gp_result_add_warning(gp_result *r, const char *text, gp_error *err) {
    size_t old = r->warnings ? strlen(r->warnings) : 0, add = strlen(text);
    char *w = realloc(r->warnings, old + add + 2);
    if (!w)
        return gp_error_set(err, GP_ERR_NOMEM, "result: out of memory for a warning");
    if (old > 0)
        w[old++] = '\n';
    memcpy(w + old, text, add + 1);
    r->warnings = w;
    return GP_OK;
}

void gp_result_free(gp_result *r) {
    if (!r)
        return;
    for (int i = 0; r->frames && i < r->n_frames; i++) {
        gp_frame *f = &r->frames[i];
        free(f->joint);
        free(f->marginal_x);
        free(f->marginal_v);
        free(f->native);
        free(f->joint_se);
        free(f->marginal_x_se);
        free(f->marginal_v_se);
        free(f->impact_speed);
        free(f->impact_speed_hi);
    }
    free(r->frames);
    free(r->native_x);
    free(r->native_v);
    free(r->native_w);
    free(r->history_t);
    free(r->history_mass);
    free(r->case_text);
    free(r->warnings);
    free_survival(r);
    memset(r, 0, sizeof *r);
}

int gp_result_find_frame(const gp_result *r, double t, double tol) {
    int best = -1;
    double dbest = tol;
    for (int i = 0; i < r->n_frames; i++) {
        double d = fabs(r->frames[i].t - t);
        if (d <= dbest) {
            dbest = d;
            best = i;
        }
    }
    return best;
}
