/* Allocation and lookup for gp_nd_result (gearpi/nd_result.h). */
#include "gearpi/nd_result.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int gp_nd_pair_index(int d, int a, int b) {
    if (a > b) {
        int t = a;
        a = b;
        b = t;
    }
    if (a < 0 || b >= d || a == b)
        return -1;
    return a * (2 * d - a - 1) / 2 + (b - a - 1);
}

static double *zeros(size_t n, int *ok) {
    double *p = calloc(n ? n : 1, sizeof *p);
    if (!p)
        *ok = 0;
    return p;
}

gp_status gp_nd_result_init(gp_nd_result *r, int d, const int *n, const double *lo,
                            const double *hi, const char *const *coords, int n_frames,
                            int with_se, int with_density, gp_error *err) {
    memset(r, 0, sizeof *r);
    if (d < 1 || d > GP_ND_RESULT_MAX_DIM || n_frames < 0)
        return gp_error_set(err, GP_ERR_INVALID, "nd result: bad sizes (d = %d, %d frames)", d,
                            n_frames);
    r->d = d;
    r->size = 1;
    for (int a = 0; a < d; a++) {
        if (n[a] < 2 || !(lo[a] < hi[a]))
            return gp_error_set(err, GP_ERR_INVALID, "nd result: axis %d: %d points on "
                                "[%g, %g]", a, n[a], lo[a], hi[a]);
        r->n[a] = n[a];
        r->lo[a] = lo[a];
        r->hi[a] = hi[a];
        snprintf(r->coord[a], sizeof r->coord[a], "%s", coords && coords[a] ? coords[a] : "z");
        r->m1_offset[a] = r->m1_size;
        r->m1_size += n[a];
        r->size *= n[a];
    }
    for (int a = 0; a < d; a++)
        for (int b = a + 1; b < d; b++) {
            r->m2_offset[gp_nd_pair_index(d, a, b)] = r->m2_size;
            r->m2_size += (long)n[a] * n[b];
        }
    r->has_se = with_se != 0;
    r->has_density = with_density != 0;
    r->n_frames = n_frames;
    r->frames = calloc(n_frames ? (size_t)n_frames : 1, sizeof *r->frames);
    int ok = r->frames != NULL;
    for (int k = 0; ok && k < n_frames; k++) {
        gp_nd_frame *f = &r->frames[k];
        f->mean = zeros((size_t)d, &ok);
        f->cov = zeros((size_t)d * d, &ok);
        f->marginal1 = zeros((size_t)r->m1_size, &ok);
        f->marginal2 = zeros((size_t)r->m2_size, &ok);
        if (with_se) {
            f->mean_se = zeros((size_t)d, &ok);
            f->cov_se = zeros((size_t)d * d, &ok);
            f->marginal1_se = zeros((size_t)r->m1_size, &ok);
            f->marginal2_se = zeros((size_t)r->m2_size, &ok);
        }
        if (with_density)
            f->density = zeros((size_t)r->size, &ok);
    }
    if (!ok) {
        gp_nd_result_free(r);
        return gp_error_set(err, GP_ERR_NOMEM, "nd result: out of memory");
    }
    return GP_OK;
}

void gp_nd_result_free(gp_nd_result *r) {
    if (!r)
        return;
    for (int k = 0; r->frames && k < r->n_frames; k++) {
        gp_nd_frame *f = &r->frames[k];
        free(f->mean);
        free(f->cov);
        free(f->mean_se);
        free(f->cov_se);
        free(f->marginal1);
        free(f->marginal2);
        free(f->marginal1_se);
        free(f->marginal2_se);
        free(f->density);
    }
    free(r->frames);
    free(r->history_t);
    free(r->history_mass);
    free(r->case_text);
    free(r->warnings);
    memset(r, 0, sizeof *r);
}

double gp_nd_result_point(const gp_nd_result *r, int a, long i) {
    return r->lo[a] + (double)i * ((r->hi[a] - r->lo[a]) / (r->n[a] - 1));
}

int gp_nd_result_axis(const gp_nd_result *r, const char *name) {
    for (int a = 0; r && name && a < r->d; a++)
        if (!strcmp(r->coord[a], name))
            return a;
    return -1;
}

int gp_nd_result_find_frame(const gp_nd_result *r, double t, double tol) {
    int best = -1;
    double bd = INFINITY;
    for (int k = 0; k < r->n_frames; k++) {
        double dd = fabs(r->frames[k].t - t);
        if (dd < bd) {
            bd = dd;
            best = k;
        }
    }
    return best >= 0 && bd <= tol ? best : -1;
}

gp_status gp_nd_result_push_history(gp_nd_result *r, double t, double mass, gp_error *err) {
    int n = r->n_history;
    if ((n & (n - 1)) == 0) { /* grow at powers of two */
        size_t cap = n ? 2 * (size_t)n : 16;
        double *a = realloc(r->history_t, cap * sizeof *a);
        if (a)
            r->history_t = a;
        double *b = a ? realloc(r->history_mass, cap * sizeof *b) : NULL;
        if (b)
            r->history_mass = b;
        if (!a || !b)
            return gp_error_set(err, GP_ERR_NOMEM, "nd result: out of memory for the history");
    }
    r->history_t[n] = t;
    r->history_mass[n] = mass;
    r->n_history = n + 1;
    return GP_OK;
}
