/* The split scheme (MODELS.md §3.6, docs/NDIM.md §11) as a method of the path-integration
 * engine (method.h): a thin adapter of the d-dimensional engine's nonlinear split
 * (gearpi/nd_split.h) to the 2-D models x'' + c x' + F(t, x) = xi. Native points = the
 * node grid (x fastest), weights hx hv (the node sum is the integral of the quintic
 * interpolant continued by zeros). The step, ABOBA: the shift x += v h/2, the kick
 * v += int F dt at fixed x over [t0, t0 + h/2], the exact Ornstein-Uhlenbeck step of the
 * damping and the noise, the kick over [t0 + h/2, t0 + h], the shift; the kicks, the
 * damping's scaling and the noise along v compose into one affine pass and one
 * convolution: 4 one-dimensional passes per step, no stored operator. A phase is the
 * kick table of its step (2 x nx values). After a step the negative node values are
 * clipped as the spline scheme's (gp_pi_opts.spline_clip); apply_linear is the step
 * without it (linear but for the node-sum correction of the affine pass, which is
 * positively homogeneous and O(1e-8)).
 * The rattle model's walls are no sub-flow of the split: refused, naming the schemes that
 * serve it. */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/nd_ou.h"
#include "gearpi/nd_split.h"
#include "gearpi/reliability.h"
#include "pi/engine/method.h"
#include "pi/split/split_engine.h"
#include "pi/split/split_spline.h"

typedef struct split_state {
    gp_nd_grid grid;
    gp_nd_split *plan;
    gp_nd_pair_kick kick;
    int nx, nv;
    int clip; /* negative node values after a step: 0 set to 0, the mass taken back from the
                 positive ones in proportion; 1 set to 0; 2 kept (gp_pi_opts.spline_clip) */
    double *x, *v, *w;
    /* the interpolant of the last density seen (interpolate), under a lock */
    omp_lock_t lock;
    int lock_ok, valid;
    double *last, *coef; /* n values; (nx + 2 PAD)(nv + 2 PAD) coefficients */
} split_state;

static void m_destroy(void *state) {
    split_state *s = state;
    if (!s)
        return;
    if (s->lock_ok)
        omp_destroy_lock(&s->lock);
    gp_nd_split_free(s->plan);
    free(s->x);
    free(s->v);
    free(s->w);
    free(s->last);
    free(s->coef);
    free(s);
}

/* The schemes of the registry that serve model type t, into buf. */
static const char *schemes_for(int t, char *buf, size_t size) {
    buf[0] = '\0';
    for (int i = 0; i < gp_pi_scheme_count(); i++) {
        const gp_pi_scheme_info *si = gp_pi_scheme_at(i);
        if (si->models & (1u << t)) {
            size_t u = strlen(buf);
            snprintf(buf + u, size - u, "%s%s", u ? ", " : "", si->name);
        }
    }
    return buf;
}

static gp_status m_create(const gp_pi_problem *pb, const gp_pi_opts *o, int normalize,
                          void **state, gp_pi_points *pts, gp_error *err) {
    (void)normalize; /* the passes keep the node sum but for what leaves the box */
    if (gp_model_impact(&pb->model) & GP_MODEL_WALLS) {
        char names[128];
        return gp_error_set(err, GP_ERR_UNSUPPORTED,
                            "split scheme: the %s model's walls (impacts with restitution) are "
                            "not a flow of the split; use pi.scheme = %s",
                            gp_model_type_name(pb->model.type),
                            schemes_for(pb->model.type, names, sizeof names));
    }
    if (o->absorb.active && gp_absorb_wall(&o->absorb, &pb->model))
        return gp_error_set(err, GP_ERR_UNSUPPORTED,
                            "split scheme: no first impact on a wall inside its steps");
    if (pb->cells_v >= 4095 || pb->cells_x >= 4095)
        return gp_error_set(err, GP_ERR_INVALID, "split scheme: %d x %d cells (at most 4094 "
                                                 "per axis)", pb->cells_x, pb->cells_v);
    split_state *s = calloc(1, sizeof *s);
    if (!s)
        return gp_error_set(err, GP_ERR_NOMEM, "split scheme: out of memory");
    gp_status st = gp_nd_pair_kick_init(&s->kick, &pb->model, pb->x_lo, pb->x_hi, err);
    double lo[2] = {pb->x_lo, pb->v_lo}, hi[2] = {pb->x_hi, pb->v_hi};
    int n[2] = {pb->cells_x + 1, pb->cells_v + 1};
    if (st == GP_OK)
        st = gp_nd_grid_init(&s->grid, 2, lo, hi, n, err);
    if (st != GP_OK) {
        m_destroy(s);
        return gp_error_prefix(err, "split scheme");
    }
    /* x' = v; v' = -c v + F(t, x) + xi: the OU block {v}, order shift then kick (ABOBA) */
    gp_nd_split_model md;
    memset(&md, 0, sizeof md);
    md.lin.d = 2;
    md.lin.A[0 * 2 + 1] = 1.0;
    md.lin.A[1 * 2 + 1] = -s->kick.c;
    md.lin.B[1 * 2 + 1] = pb->D;
    md.lin.ou[1] = 1;
    md.lin.order[0] = 0;
    md.lin.order[1] = 1;
    md.lin.n_order = 2;
    md.kick[1] = gp_nd_pair_kick_v;
    md.kick_ctx[1] = &s->kick;
    md.kick_reads[1] = 1u << 0;
    st = gp_nd_split_plan(&s->plan, &s->grid, &md, o->dt, o->threads, err);
    if (st != GP_OK) {
        m_destroy(s);
        return gp_error_prefix(err, "split scheme");
    }
    s->nx = n[0], s->nv = n[1];
    if (o->spline_clip < 0 || o->spline_clip > 2) {
        m_destroy(s);
        return gp_error_set(err, GP_ERR_INVALID,
                            "split scheme: clip rule %d (0 conserve, 1 zero, 2 off)",
                            o->spline_clip);
    }
    s->clip = o->spline_clip;
    long np = (long)s->nx * s->nv, nc = gp_split_coefficient_count(&s->grid);
    s->x = malloc(sizeof(double) * (size_t)np);
    s->v = malloc(sizeof(double) * (size_t)np);
    s->w = malloc(sizeof(double) * (size_t)np);
    s->last = malloc(sizeof(double) * (size_t)np);
    s->coef = malloc(sizeof(double) * (size_t)nc);
    if (!s->x || !s->v || !s->w || !s->last || !s->coef) {
        m_destroy(s);
        return gp_error_set(err, GP_ERR_NOMEM, "split scheme: out of memory");
    }
    omp_init_lock(&s->lock);
    s->lock_ok = 1;
    double cell = s->grid.h[0] * s->grid.h[1];
    for (int iv = 0; iv < s->nv; iv++)
        for (int ix = 0; ix < s->nx; ix++) {
            long i = (long)iv * s->nx + ix;
            s->x[i] = gp_nd_coord(&s->grid, 0, ix);
            s->v[i] = gp_nd_coord(&s->grid, 1, iv);
            s->w[i] = cell;
        }
    pts->n = (int)np;
    pts->x = s->x;
    pts->v = s->v;
    pts->w = s->w;
    *state = s;
    return GP_OK;
}

static gp_status m_plan(void *state, double t0, double dt, void **phase, gp_pi_phase_info *info,
                        gp_error *err) {
    (void)dt; /* the plan's own step, o->dt */
    split_state *s = state;
    gp_nd_split_phase *ph = NULL;
    gp_status st = gp_nd_split_phase_make(s->plan, t0, &ph, err);
    if (st != GP_OK)
        return gp_error_prefix(err, "split scheme");
    info->nnz = 0;
    info->loss = NULL;
    info->source_loss_max = 0.0;
    *phase = ph;
    return GP_OK;
}

static void m_free_phase(void *phase) { gp_nd_split_phase_free(phase); }

/* The interpolation's overshoot, negative node values in the far tails and next to the
 * kinks of a piecewise force (about 1e-6 of the peak, 4e-8 of the mass on C3a), set to 0
 * as the spline scheme does; with the conserving rule the node sum is kept. */
static void clip_negative(const split_state *s, double *p) {
    long n = s->grid.size;
    double neg = 0.0, pos = 0.0;
#pragma omp simd reduction(+ : neg, pos)
    for (long i = 0; i < n; i++) {
        double q = p[i], c = q < 0.0 ? q : 0.0;
        neg += c;
        pos += q - c;
        p[i] = q - c;
    }
    if (s->clip == 0 && neg < 0.0 && pos > 0.0) {
        double r = (pos + neg) / pos;
#pragma omp simd
        for (long i = 0; i < n; i++)
            p[i] *= r;
    }
}

static gp_status m_apply_linear(const void *state, const void *phase, const double *p_in,
                                double *p_out, gp_error *err) {
    const split_state *s = state;
    memcpy(p_out, p_in, sizeof(double) * (size_t)s->grid.size);
    return gp_nd_split_step(s->plan, phase, p_out, err);
}

static gp_status m_apply(const void *state, const void *phase, const double *p_in, double *p_out,
                         gp_error *err) {
    const split_state *s = state;
    gp_status st = m_apply_linear(state, phase, p_in, p_out, err);
    if (st == GP_OK && s->clip != 2)
        clip_negative(s, p_out);
    return st;
}

static double m_interpolate(const void *state, const double *p, double x, double v) {
    split_state *s = (split_state *)state; /* the cache is mutable behind the const state */
    size_t bytes = sizeof(double) * (size_t)s->grid.size;
    omp_set_lock(&s->lock);
    if (!s->valid || memcmp(s->last, p, bytes) != 0) {
        memcpy(s->last, p, bytes);
        gp_split_coefficients(&s->grid, s->last, s->coef);
        s->valid = 1;
    }
    double r = gp_split_value(&s->grid, s->coef, x, v);
    omp_unset_lock(&s->lock);
    return r;
}

/* The display density: the interpolant's bin averages by the 4 x 4 midpoint rule. */
static gp_status m_display(const void *state, const double *p, const gp_display *d,
                           double *joint, gp_error *err) {
    const split_state *s = state;
    long nc = gp_split_coefficient_count(&s->grid);
    double *coef = malloc(sizeof(double) * (size_t)nc);
    if (!coef)
        return gp_error_set(err, GP_ERR_NOMEM, "split scheme: out of memory");
    gp_split_coefficients(&s->grid, p, coef);
    double bx = (d->x_hi - d->x_lo) / d->nx, bv = (d->v_hi - d->v_lo) / d->nv;
    for (int jv = 0; jv < d->nv; jv++)
        for (int jx = 0; jx < d->nx; jx++) {
            double sum = 0.0;
            for (int b = 0; b < 4; b++)
                for (int a = 0; a < 4; a++)
                    sum += gp_split_value(&s->grid, coef, d->x_lo + (jx + (a + 0.5) / 4.0) * bx,
                                 d->v_lo + (jv + (b + 0.5) / 4.0) * bv);
            joint[(long)jv * d->nx + jx] = sum / 16.0;
        }
    free(coef);
    return GP_OK;
}

/* Moments: node sums (the exact moments of the interpolant up to the second: the discrete
 * moments of the quintic B-spline equal its continuous ones); region masses: the exact
 * integrals of the x-marginal's spline over x < -c, -c <= x <= 1, x > 1 (c = gap.coast,
 * 1 unless set, MODELS.md §8.4; the node columns on the levels are split as the interpolant
 * is). */
static gp_status m_moments(const void *state, const double *p, double *mass, double mean[2],
                           double cov[3], double region[3], gp_error *err) {
    const split_state *s = state;
    const gp_nd_grid *g = &s->grid;
    int nx = s->nx, nv = s->nv;
    double *mx = calloc((size_t)(2 * nx + 2 * GP_SPLIT_PAD), sizeof(double));
    if (!mx)
        return gp_error_set(err, GP_ERR_NOMEM, "split scheme: out of memory");
    double *c = mx + nx, m = 0.0, sx = 0.0, sv = 0.0, cell = g->h[0] * g->h[1];
    for (int iv = 0; iv < nv; iv++)
        for (int ix = 0; ix < nx; ix++) {
            double wp = cell * p[(long)iv * nx + ix];
            m += wp;
            sx += wp * s->x[ix];
            sv += wp * s->v[(long)iv * nx];
            mx[ix] += wp / g->h[0];
        }
    *mass = m;
    gp_split_line_coefficients(mx, 1, nx, c);
    region[0] = gp_split_line_integral(c, nx, g->lo[0], g->h[0], -INFINITY,
                                       -gp_model_coast(&s->kick.model));
    region[2] = gp_split_line_integral(c, nx, g->lo[0], g->h[0], 1.0, INFINITY);
    region[1] = m - region[0] - region[2];
    free(mx);
    if (!(m > 0.0)) {
        mean[0] = mean[1] = NAN;
        cov[0] = cov[1] = cov[2] = NAN;
        return GP_OK;
    }
    double ex = sx / m, ev = sv / m, cxx = 0.0, cxv = 0.0, cvv = 0.0;
    for (int iv = 0; iv < nv; iv++)
        for (int ix = 0; ix < nx; ix++) {
            double wp = cell * p[(long)iv * nx + ix], dx = s->x[ix] - ex,
                   dv = s->v[(long)iv * nx] - ev;
            cxx += wp * dx * dx;
            cxv += wp * dx * dv;
            cvv += wp * dv * dv;
        }
    mean[0] = ex, mean[1] = ev;
    cov[0] = cxx / m, cov[1] = cxv / m, cov[2] = cvv / m;
    return GP_OK;
}

/* Resources: the node grid, no stored operator; a phase keeps 2 kick values per x node;
 * the work is 4 passes over the nodes per step. */
static gp_status m_estimate(const gp_pi_problem *pb, const gp_pi_opts *o, gp_pi_size *size,
                            gp_error *err) {
    (void)o, (void)err;
    size->points = (pb->cells_x + 1.0) * (pb->cells_v + 1.0);
    size->row_entries = 0.0;
    size->phase_bytes_per_point = 16.0 / (pb->cells_v + 1.0);
    size->passes_per_step = 4.0; /* ABOBA with its composed passes (m_create) */
    return GP_OK;
}

const gp_pi_method gp_pi_method_split = {
    .info = {.name = "split",
             .summary = "smooth and piecewise models: exact sub-flows (shift, kick, "
                        "Ornstein-Uhlenbeck) as 1-D quintic passes, no stored operator "
                        "(MODELS.md 3.6)",
             .models = (1u << GP_MODEL_SMOOTH) | (1u << GP_MODEL_PIECEWISE),
             .normalize_default = 0,
             .first_impact = 0,
             /* the kick integrates the model's own acceleration in time (gp_nd_pair_kick_v, nd_ou.h),
              * so every excitation of MODELS.md §8.4 is taken */
             .excitation = GP_EXCITATION_ALL},
    .create = m_create,
    .destroy = m_destroy,
    .estimate = m_estimate,
    .plan = m_plan,
    .free_phase = m_free_phase,
    .apply = m_apply,
    .apply_linear = m_apply_linear,
    .interpolate = m_interpolate,
    .display = m_display,
    .moments = m_moments,
    .mass_above_advice = "the grid does not resolve the density; refine the grid",
};

extern const gp_pi_method gp_pi_method_split;

const gp_nd_grid *gp_split_grid_of(const gp_pi *pi) {
    if (!pi || gp_pi_method_of(pi) != &gp_pi_method_split)
        return NULL;
    const split_state *s = gp_pi_method_state(pi);
    return &s->grid;
}

int gp_split_passes_of(const gp_pi *pi) {
    if (!gp_split_grid_of(pi))
        return 0;
    const split_state *s = gp_pi_method_state(pi);
    return gp_nd_split_passes(s->plan, NULL);
}
