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

static const char *const rel_names[GP_ND_REL_COLUMNS] = {
    "p_drive", "p_separated", "p_back", "rate_separation", "rate_recontact",
    "rate_back_impact", "mean_back_speed", "force_mean", "force_rms"};

const char *gp_nd_rel_column_name(int i) {
    return i >= 0 && i < GP_ND_REL_COLUMNS ? rel_names[i] : NULL;
}

void gp_nd_rel_columns(const gp_nd_mesh_rel *m, int se, double out[GP_ND_REL_COLUMNS]) {
    const gp_reliability *r = se ? &m->se : &m->rel;
    out[0] = r->region[GP_REGION_DRIVE];
    out[1] = r->region[GP_REGION_SEPARATED];
    out[2] = r->region[GP_REGION_BACK];
    out[3] = r->rate_separation;
    out[4] = r->rate_recontact;
    out[5] = r->rate_back_impact;
    out[6] = r->mean_back_speed;
    out[7] = se ? m->force_mean_se : m->force_mean;
    out[8] = se ? m->force_rms_se : m->force_rms;
}

void gp_nd_rel_set_columns(gp_nd_mesh_rel *m, int se, const double in[GP_ND_REL_COLUMNS]) {
    gp_reliability *r = se ? &m->se : &m->rel;
    r->region[GP_REGION_DRIVE] = in[0];
    r->region[GP_REGION_SEPARATED] = in[1];
    r->region[GP_REGION_BACK] = in[2];
    r->rate_separation = in[3];
    r->rate_recontact = in[4];
    r->rate_back_impact = in[5];
    r->mean_back_speed = in[6];
    *(se ? &m->force_mean_se : &m->force_mean) = in[7];
    *(se ? &m->force_rms_se : &m->force_rms) = in[8];
}

static const char *const win_names[GP_ND_REL_WINDOW_COLUMNS] = {
    "rate_separation_window", "rate_recontact_window", "rate_back_impact_window",
    "mean_back_speed_window"};

const char *gp_nd_rel_window_column_name(int i) {
    return i >= 0 && i < GP_ND_REL_WINDOW_COLUMNS ? win_names[i] : NULL;
}

void gp_nd_rel_window_columns(const gp_nd_mesh_rel *m, int se,
                              double out[GP_ND_REL_WINDOW_COLUMNS]) {
    const gp_reliability *r = se ? &m->win_se : &m->win;
    out[0] = r->rate_separation;
    out[1] = r->rate_recontact;
    out[2] = r->rate_back_impact;
    out[3] = r->mean_back_speed;
}

void gp_nd_rel_set_window_columns(gp_nd_mesh_rel *m, int se,
                                  const double in[GP_ND_REL_WINDOW_COLUMNS]) {
    gp_reliability *r = se ? &m->win_se : &m->win;
    r->rate_separation = in[0];
    r->rate_recontact = in[1];
    r->rate_back_impact = in[2];
    r->mean_back_speed = in[3];
}

gp_status gp_nd_result_alloc_meshes(gp_nd_result *r, int n, const gp_nd_mesh *m, gp_error *err) {
    if (!r || n < 1 || n > GP_ND_MAX_MESHES || !m)
        return gp_error_set(err, GP_ERR_INVALID, "nd result: %d meshes (1 to %d)", n,
                            GP_ND_MAX_MESHES);
    for (int i = 0; i < n; i++)
        if (m[i].x_axis < 0 || m[i].x_axis >= r->d || m[i].v_axis < 0 || m[i].v_axis >= r->d ||
            m[i].x_axis == m[i].v_axis || !(m[i].coast > 0))
            return gp_error_set(err, GP_ERR_INVALID, "nd result: mesh %d: axes %d, %d, coast %g",
                                i + 1, m[i].x_axis, m[i].v_axis, m[i].coast);
    for (int k = 0; k < r->n_frames; k++) {
        free(r->frames[k].mesh_rel);
        r->frames[k].mesh_rel = calloc((size_t)n, sizeof(gp_nd_mesh_rel));
        if (!r->frames[k].mesh_rel) {
            for (int j = 0; j <= k; j++) {
                free(r->frames[j].mesh_rel);
                r->frames[j].mesh_rel = NULL;
            }
            r->n_meshes = 0;
            return gp_error_set(err, GP_ERR_NOMEM, "nd result: out of memory");
        }
    }
    r->n_meshes = n;
    memcpy(r->mesh, m, (size_t)n * sizeof *m);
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
        free(f->mesh_rel);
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
