/* A toy path-integration scheme, compiled into the registry by this file and one line of
 * its list (scheme_list.h here) and nothing else: the identity step p_n = p_{n-1} on the
 * cell midpoints of the box (a system at rest), with the midpoint rule as quadrature and
 * the nearest cell's value as interpolant. Trivial, but a whole gp_pi_method (method.h):
 * points, estimate, plan, apply, interpolate, and the advice of the mass warnings. */
#include <stdlib.h>

#include "pi/engine/method.h"

typedef struct toy_state {
    int nx, nv;
    double x_lo, v_lo, hx, hv;
    double *x, *v, *w;
} toy_state;

static void toy_destroy(void *state) {
    toy_state *s = state;
    if (!s)
        return;
    free(s->x);
    free(s->v);
    free(s->w);
    free(s);
}

static gp_status toy_create(const gp_pi_problem *pb, const gp_pi_opts *o, int normalize,
                            void **out, gp_pi_points *pts, gp_error *err) {
    (void)o, (void)normalize;
    toy_state *s = calloc(1, sizeof *s);
    size_t n = (size_t)pb->cells_x * (size_t)pb->cells_v;
    if (s) {
        s->x = malloc(n * sizeof *s->x);
        s->v = malloc(n * sizeof *s->v);
        s->w = malloc(n * sizeof *s->w);
    }
    if (!s || !s->x || !s->v || !s->w) {
        toy_destroy(s);
        return gp_error_set(err, GP_ERR_NOMEM, "toy scheme: out of memory");
    }
    s->nx = pb->cells_x, s->nv = pb->cells_v;
    s->x_lo = pb->x_lo, s->v_lo = pb->v_lo;
    s->hx = (pb->x_hi - pb->x_lo) / s->nx, s->hv = (pb->v_hi - pb->v_lo) / s->nv;
    for (int iv = 0; iv < s->nv; iv++)
        for (int ix = 0; ix < s->nx; ix++) {
            int i = iv * s->nx + ix;
            s->x[i] = s->x_lo + (ix + 0.5) * s->hx;
            s->v[i] = s->v_lo + (iv + 0.5) * s->hv;
            s->w[i] = s->hx * s->hv;
        }
    pts->n = (int)n, pts->x = s->x, pts->v = s->v, pts->w = s->w;
    *out = s;
    return GP_OK;
}

static gp_status toy_estimate(const gp_pi_problem *pb, const gp_pi_opts *o, gp_pi_size *size,
                              gp_error *err) {
    (void)o, (void)err;
    size->points = (double)pb->cells_x * pb->cells_v;
    size->row_entries = 1.0; /* the identity: one entry per row */
    size->phase_bytes_per_point = 0.0;
    return GP_OK;
}

static gp_status toy_plan(void *state, double t0, double dt, void **phase, gp_pi_phase_info *info,
                          gp_error *err) {
    (void)t0, (void)dt, (void)err;
    const toy_state *s = state;
    *phase = state; /* nothing to plan: any non-NULL marks the phase planned */
    info->nnz = (long)s->nx * s->nv;
    return GP_OK;
}

static void toy_free_phase(void *phase) { (void)phase; }

static gp_status toy_apply(const void *state, const void *phase, const double *p_in,
                           double *p_out, gp_error *err) {
    (void)phase, (void)err;
    const toy_state *s = state;
    for (int i = 0; i < s->nx * s->nv; i++)
        p_out[i] = p_in[i];
    return GP_OK;
}

static double toy_interpolate(const void *state, const double *p, double x, double v) {
    const toy_state *s = state;
    int ix = (int)((x - s->x_lo) / s->hx), iv = (int)((v - s->v_lo) / s->hv);
    if (!(x >= s->x_lo) || !(v >= s->v_lo) || ix >= s->nx || iv >= s->nv)
        return 0.0;
    return p[iv * s->nx + ix];
}

const gp_pi_method gp_pi_method_toy = {
    .info = {.name = "toy",
             .summary = "a test's toy: the identity step on the cell midpoints",
             .models = (1u << GP_MODEL_SMOOTH) | (1u << GP_MODEL_PIECEWISE) |
                       (1u << GP_MODEL_RATTLE),
             .normalize_default = 0,
             .first_impact = 0},
    .create = toy_create,
    .destroy = toy_destroy,
    .estimate = toy_estimate,
    .plan = toy_plan,
    .free_phase = toy_free_phase,
    .apply = toy_apply,
    .interpolate = toy_interpolate,
    .mass_above_advice = "the toy never gains mass",
};
