/* The spline scheme (spline.h, MODELS.md §3.4) as a method of the path-integration engine
 * (method.h): native points = the node grid with the spline's quadrature weights, one
 * operator per planned step, apply = prefilter + sparse product + clipping.
 * The display hook gives the exact bin averages of the spline (gp_spline_display).
 * The engine's interpolate(state, p, x, v) gets node values, not coefficients: the
 * coefficients of the last p seen are cached (with a copy of p to detect any change,
 * under a lock), so a batch of calls on one density costs one prefilter plus a
 * comparison per call. */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/reliability.h"
#include "pi/engine/method.h"
#include "pi/spline/spline_engine.h"
#include "pi/spline/spline_hermite.h"
#include "pi/spline/spline_impl.h"

typedef struct interp_cache {
    omp_lock_t lock;
    int valid;
    double *p;    /* copy of the node values the coefficients belong to */
    double *work; /* gp_spline_work_size: coefficients first */
} interp_cache;

typedef struct method_state {
    gp_spline *s;
    interp_cache *cache;      /* mutable behind the engine's const state */
    gp_spline_stats *stats;   /* the scheme's record (spline_engine.h; mutable likewise) */
    int near_lo, near_hi;     /* first impact on a wall at a box edge: the coefficients
                                 along x outside (near_lo, near_hi) are next to it (step) */
    double *scratch;          /* a step's work (gp_spline_work_size), then with an absorbing
                                 region the continued values (max(work, n)); mutable
                                 likewise: the engine applies one step at a time */
} method_state;

/* The doubles of a step's scratch: the prefilter's work, and with an absorbing region room for
 * the continued values after it. */
static long work_doubles(const gp_spline *s) { return gp_spline_work_size(s); }
static long scratch_doubles(const gp_spline *s) {
    long w = work_doubles(s);
    return s->opts.absorb.active ? w + (w > s->n ? w : s->n) : w;
}

static void m_destroy(void *state) {
    method_state *ms = state;
    if (!ms)
        return;
    if (ms->cache) {
        omp_destroy_lock(&ms->cache->lock);
        free(ms->cache->p);
        free(ms->cache->work);
        free(ms->cache);
    }
    free(ms->stats);
    free(ms->scratch);
    gp_spline_free(ms->s);
    free(ms);
}

/* The coefficients along x next to an absorbing wall on which the box ends, for a step of
 * dt: those within (k + 1) cells plus a step's travel at the box's largest speed (step). */
static void wall_window(const gp_spline *s, double dt, int *near_lo, int *near_hi) {
    *near_lo = -1, *near_hi = s->mx;
    int wall = s->opts.absorb.active && gp_absorb_wall(&s->opts.absorb, &s->model);
    double edge_x = s->opts.absorb.below ? s->box.x_lo : s->box.x_hi;
    if (!wall || !(fabs(fabs(edge_x) - 1.0) < GP_SPLINE_ON_WALL))
        return;
    double vmax = fmax(fabs(s->box.v_lo), fabs(s->box.v_hi));
    int reach = s->kx + 1 + (int)ceil(vmax * dt / s->bx.h);
    if (s->opts.absorb.below)
        *near_lo = reach;
    else
        *near_hi = s->mx - 1 - reach;
}

static gp_status m_create(const gp_pi_problem *pb, const gp_pi_opts *o, int normalize,
                          void **state, gp_pi_points *pts, gp_error *err) {
    (void)normalize; /* the scheme conserves mass by construction: nothing to normalise */
    gp_spline_opts so;
    gp_spline_opts_default(&so);
    so.threads = o->threads;
    so.flow = o->flow;
    so.outside = o->spline_outside ? GP_SPLINE_OUTSIDE_TAIL : GP_SPLINE_OUTSIDE_ZERO;
    so.degree_x = o->spline_degree_x;
    so.degree_v = o->spline_degree_v;
    so.hermite = o->spline_hermite;
    so.rest_mean = !o->spline_wall_rest_point;
    if (o->spline_clip < 0 || o->spline_clip > 2)
        return gp_error_set(err, GP_ERR_INVALID,
                            "spline scheme: clip rule %d (0 conserve, 1 zero, 2 off)",
                            o->spline_clip);
    so.clip = o->spline_clip == 2   ? GP_SPLINE_CLIP_OFF
              : o->spline_clip == 1 ? GP_SPLINE_CLIP_ZERO
                                    : GP_SPLINE_CLIP_CONSERVE;
    so.absorb = o->absorb; /* first passage inside the steps (spline_op.c) */
    gp_spline_box box = {pb->x_lo, pb->x_hi, pb->v_lo, pb->v_hi, pb->cells_x, pb->cells_v};
    method_state *ms = calloc(1, sizeof *ms);
    if (!ms)
        return gp_error_set(err, GP_ERR_NOMEM, "spline scheme: out of memory");
    gp_status st = gp_spline_create(&ms->s, &pb->model, pb->D, &box, &so, err);
    if (st != GP_OK) {
        free(ms);
        return st;
    }
    ms->cache = calloc(1, sizeof *ms->cache);
    ms->stats = calloc(1, sizeof *ms->stats);
    ms->scratch = malloc((size_t)scratch_doubles(ms->s) * sizeof *ms->scratch);
    wall_window(ms->s, o->dt, &ms->near_lo, &ms->near_hi);
    if (ms->cache) {
        omp_init_lock(&ms->cache->lock);
        ms->cache->p = malloc((size_t)ms->s->n * sizeof *ms->cache->p);
        ms->cache->work = malloc((size_t)gp_spline_work_size(ms->s) * sizeof *ms->cache->work);
    }
    if (!ms->cache || !ms->stats || !ms->scratch || !ms->cache->p || !ms->cache->work) {
        m_destroy(ms);
        return gp_error_set(err, GP_ERR_NOMEM, "spline scheme: out of memory");
    }
    pts->n = ms->s->n;
    pts->x = ms->s->x;
    pts->v = ms->s->v;
    pts->w = ms->s->w;
    *state = ms;
    return GP_OK;
}

static gp_status m_plan(void *state, double t0, double dt, void **phase, gp_pi_phase_info *info,
                        gp_error *err) {
    method_state *ms = state;
    gp_spline_op *op = calloc(1, sizeof *op);
    if (!op)
        return gp_error_set(err, GP_ERR_NOMEM, "spline scheme: out of memory");
    gp_status st = gp_spline_op_build(ms->s, t0, dt, op, err);
    if (st != GP_OK) {
        free(op);
        return st;
    }
    info->nnz = op->nnz;
    info->loss = NULL;
    info->source_loss_max = 0.0;
    ms->stats->built++;
    ms->stats->hermite = op->hermite;
    ms->stats->nnz += op->nnz;
    ms->stats->outside += op->outside;
    ms->stats->dropped += op->dropped;
    *phase = op;
    return GP_OK;
}

static void m_free_phase(void *phase) {
    gp_spline_op_free(phase);
    free(phase);
}

/* First passage: the density of the survivors, continued into the absorbing region for
 * the spline through it. With the region's node values 0 the density jumps at the
 * boundary (for velocities leaving the safe side), and the spline's ringing there puts
 * mass into the region that the next step loses (every path through the region is
 * absorbed, spline_op.c). Along each line of constant v, the first k + 1 region nodes
 * (k the degree along x: the support of a basis function) take the quadratic through the 3
 * safe nodes next to the boundary, extrapolated (Lagrange on the uniform grid), tapered by
 * cos^2 from the third node on so that the continuation ends smoothly and stays small; the
 * rest stay 0. Only the interpolant's values on the safe side use them. Measured on the
 * oscillator of tests/test_reliability.c (absorbing x > 1 by 2T): without it the absorbed
 * probability grows as dt falls on a fixed grid (0.273 / 0.288 / 0.297 for T/16 / T/32 /
 * T/64 on 56 cells), with it 0.270 / 0.271 / 0.266; an untapered continuation over twice
 * the support makes the edge-loss bookkeeping fail on coarse grids (docs/RELIABILITY.md). */
#define GHOST_FIT 3 /* a quadratic */
static int continue_survivors(const gp_spline *s, const double *p_in, double *q) {
    const gp_absorb *a = &s->opts.absorb;
    int nx = s->nx, nv = s->nv, fit = GHOST_FIT, depth = s->kx + 1;
    memcpy(q, p_in, (size_t)s->n * sizeof *q);
    /* the last safe node along x, walking into the region: ib, direction dir */
    int dir = a->below ? -1 : 1, ib = -1;
    for (int ix = 0; ix < nx; ix++) {
        int jx = a->below ? nx - 1 - ix : ix;
        if (!gp_spline_in_region(s, s->x[jx]))
            ib = jx;
        else
            break;
    }
    if (ib < 0 || fit > nx || ib == (a->below ? 0 : nx - 1))
        return 0; /* no safe node, or none in the region: q is p_in */
    for (int m = 1; m <= depth; m++) {
        int jx = ib + dir * m;
        if (jx < 0 || jx >= nx)
            break;
        /* Lagrange weights at offset m of the nodes at offsets 0, -1, .., -(fit - 1) */
        double wl[GHOST_FIT];
        for (int k = 0; k < fit; k++) {
            double l = 1.0;
            for (int r = 0; r < fit; r++)
                if (r != k)
                    l *= (double)(m + r) / (double)(r - k);
            wl[k] = l;
        }
        double taper = 1.0;
        if (m > 2) {
            const double half_pi = 1.5707963267948966;
            double c = cos(half_pi * (m - 2) / (double)(depth - 1));
            taper = c * c;
        }
        for (int iv = 0; iv < nv; iv++) {
            double val = 0.0;
            for (int k = 0; k < fit; k++) {
                int kx = ib - dir * k;
                if (kx >= 0 && kx < nx)
                    val += wl[k] * p_in[iv * nx + kx];
            }
            q[iv * nx + jx] = val * taper;
        }
    }
    return 1;
}

/* A step. With an absorbing region: the probability absorbed inside the step is the step's
 * loss of mass less its other losses, sum_k e_k c_k over the coefficients c of the density
 * as given (the continued values carry no probability) with e = op->absorb_edge, each basis
 * function's integral less what all its pairs starting in the box carry (spline_op.c): what
 * the step without absorption would lose through the box edges, drop where the flow sticks,
 * or lose or gain by quadrature. Half-plane region: all coefficients. First impact on a
 * rattle wall: only the coefficients whose support lies farther from that wall than
 * (k + 1) cells plus a step's travel at the box's largest speed, because next to the wall
 * e_k carries the node quadrature of the thin strip of just-impacted states (a cell wide or
 * less), which is O(1) wrong: on C4 (40 x 60, T/100, first impact on -1) the absorbed pairs'
 * own form sum_k a_k c_k gives 0.559 by 2.5T where the step losses give 0.830 and Monte
 * Carlo 0.834 +- 0.002, and the rest, 0.27, shows in e_k next to the wall. (That exclusion
 * only where the box ends on the wall: a box edge inside the gap is an ordinary edge, and
 * its losses are not absorbed.) Next to the wall every loss is counted as absorbed (a corner of the velocity edges, a drop on that wall,
 * which needs an impact there). Survival + absorbed + other losses is the start mass. The
 * absorbed probability goes to *absorbed (the engine's count, apply_counted); with absorbed
 * NULL (apply: the steady solve's steps, which empty the region after each step and count
 * only what survives) it is not computed. */
static gp_status step(const void *state, const void *phase, const double *p_in, double *p_out,
                      double *absorbed, gp_error *err) {
    (void)err;
    const method_state *ms = state;
    double *work = ms->scratch;
    gp_spline_apply_info info;
    if (ms->s->opts.absorb.active) {
        const gp_spline *s = ms->s;
        double *q = work + work_doubles(s); /* the continued values, then scratch */
        int continued = continue_survivors(s, p_in, q);
        gp_spline_apply(s, phase, continued ? q : p_in, p_out, work, &info);
        if (absorbed) {
            const gp_spline_op *op = phase;
            /* the coefficients of p_in: the step's own (work) unless it stepped q */
            const double *c0 = continued ? gp_spline_coefficients(s, p_in, q) : work;
            double edge = 0.0, before = 0.0, after = 0.0;
            for (long k = 0; op->absorb_edge && k < (long)s->mx * s->mv; k++) {
                int ax = (int)(k % s->mx);
                if (ax > ms->near_lo && ax < ms->near_hi)
                    edge += op->absorb_edge[k] * c0[k];
            }
            for (int i = 0; i < s->n; i++) {
                before += s->w[i] * p_in[i];
                after += s->w[i] * p_out[i];
            }
            *absorbed = before - after - edge;
        }
    } else
        gp_spline_apply(ms->s, phase, p_in, p_out, work, &info);
    gp_spline_stats *st = ms->stats;
    st->steps++;
    st->clipped_sum += info.clipped;
    st->inflow_sum += info.inflow;
    if (info.clipped > st->clipped_max)
        st->clipped_max = info.clipped;
    if (info.min_value < st->min_value)
        st->min_value = info.min_value;
    return GP_OK;
}

static gp_status m_apply(const void *state, const void *phase, const double *p_in, double *p_out,
                         gp_error *err) {
    return step(state, phase, p_in, p_out, NULL, err);
}

static gp_status m_apply_counted(const void *state, const void *phase, const double *p_in,
                                 double *p_out, double *absorbed, gp_error *err) {
    *absorbed = 0.0;
    return step(state, phase, p_in, p_out, absorbed, err);
}

/* The linear part of a step (steady.h): prefilter + sparse product, no clipping (a view of
 * the scheme with clipping off). The continued tail (GP_SPLINE_OUTSIDE_TAIL) is not linear
 * and is refused; the engine's scheme never builds one. */
static gp_status m_apply_linear(const void *state, const void *phase, const double *p_in,
                                double *p_out, gp_error *err) {
    const method_state *ms = state;
    const gp_spline_op *op = phase;
    if (op->tail_ptr)
        return gp_error_set(err, GP_ERR_UNSUPPORTED,
                            "spline scheme: the continued outside tail is not linear");
    gp_spline view = *ms->s; /* read-only copy sharing the arrays */
    view.opts.clip = GP_SPLINE_CLIP_OFF;
    gp_spline_apply(&view, op, p_in, p_out, ms->scratch, NULL);
    return GP_OK;
}

static double m_interpolate(const void *state, const double *p, double x, double v) {
    const method_state *ms = state;
    interp_cache *c = ms->cache;
    size_t bytes = (size_t)ms->s->n * sizeof *p;
    omp_set_lock(&c->lock);
    if (!c->valid || memcmp(c->p, p, bytes) != 0) {
        memcpy(c->p, p, bytes);
        gp_spline_coefficients(ms->s, c->p, c->work);
        c->valid = 1;
    }
    double value = gp_spline_value(ms->s, c->work, x, v);
    omp_unset_lock(&c->lock);
    return value;
}

/* The display density: exact bin averages of the spline (spline_frame.c). */
static gp_status m_display(const void *state, const double *p, const gp_display *d,
                           double *joint, gp_error *err) {
    const method_state *ms = state;
    return gp_spline_display(ms->s, p, d, joint, err);
}

/* Moments and region masses: exact integrals of the spline (spline_frame.c), so the node
 * columns on x = +-1 are split between the regions as the interpolant is. */
static gp_status m_moments(const void *state, const double *p, double *mass, double mean[2],
                           double cov[3], double region[3], gp_error *err) {
    const method_state *ms = state;
    const gp_spline_box *B = &ms->s->box;
    gp_display one = {.nx = 1, .nv = 1, .x_lo = B->x_lo, .x_hi = B->x_hi, .v_lo = B->v_lo,
                      .v_hi = B->v_hi};
    double joint = 0.0, mx = 0.0, mv = 0.0;
    gp_frame f = {.joint = &joint, .marginal_x = &mx, .marginal_v = &mv};
    gp_status st = gp_spline_fill_frame(ms->s, p, 0.0, &one, &f, err);
    if (st != GP_OK)
        return st;
    *mass = f.mass;
    mean[0] = f.mean[0], mean[1] = f.mean[1];
    cov[0] = f.cov[0], cov[1] = f.cov[1], cov[2] = f.cov[2];
    region[0] = f.region[0], region[1] = f.region[1], region[2] = f.region[2];
    return GP_OK;
}

/* Resources (gp_pi_estimate): n = the cell-corner nodes; row i sums the (kx + 1)(kv + 1)
 * B-spline patches of its Gauss–Hermite start points, which lie along a curve spanning
 * Lv = 2 z_max sigma_v / hv cells in v (z_max the largest node) and Lx = Lv hv dt / (2 hx)
 * in x (half a step's drift); the union of patches along a curve covers about
 * (kx + 1)(kv + 1) + (kx + 1) Lv + (kv + 1) Lx coefficients, at most n_h whole patches. */
static gp_status m_estimate(const gp_pi_problem *pb, const gp_pi_opts *o, gp_pi_size *size,
                            gp_error *err) {
    (void)err;
    int kx = pb->model.type == GP_MODEL_RATTLE ? 3 : 5, kv = 5; /* gp_spline_degrees */
    if (o->spline_degree_x > 0)
        kx = o->spline_degree_x;
    if (o->spline_degree_v > 0)
        kv = o->spline_degree_v;
    double hx = (pb->x_hi - pb->x_lo) / pb->cells_x, hv = (pb->v_hi - pb->v_lo) / pb->cells_v;
    double sv = sqrt(pb->D * o->dt);
    int nh = o->spline_hermite > 0 ? o->spline_hermite
                                   : gp_spline_hermite_nodes(&pb->model, pb->D, o->dt, hv);
    if (nh > GP_HERMITE_MAX)
        nh = GP_HERMITE_MAX;
    double z[GP_HERMITE_MAX], g[GP_HERMITE_MAX];
    double zmax = gp_hermite_rule(nh, z, g, NULL) == GP_OK ? z[nh - 1] : sqrt(4.0 * nh + 2.0);
    double span_v = 2.0 * zmax * sv / hv, span_x = 0.5 * o->dt * span_v * hv / hx; /* cells */
    double row = (kx + 1.0) * (kv + 1.0) + (kx + 1.0) * span_v + (kv + 1.0) * span_x;
    double whole = (double)nh * (kx + 1) * (kv + 1);
    size->points = (pb->cells_x + 1.0) * (pb->cells_v + 1.0);
    size->row_entries = row < whole ? row : whole;
    size->phase_bytes_per_point = 16.0; /* 8-byte row and tail offsets */
    return GP_OK;
}

/* The mass warnings' note: the walls at low restitution change the mass (docs/SPLINE.md). */
static void m_mass_note(const gp_pi_problem *pb, const gp_pi_opts *o, char *buf, size_t size) {
    if (size)
        buf[0] = '\0';
    if (pb->model.type == GP_MODEL_RATTLE && pb->model.restitution < 1.0)
        snprintf(buf, size,
                 "; at restitution s = %g < 1 the spline scheme's walls also change the mass "
                 "(docs/SPLINE.md, \"Low restitution\")%s: pi.scheme = degenerate conserves it",
                 pb->model.restitution,
                 o->spline_wall_rest_point ? ", and pi.spline.wall_rest = point is unstable there"
                                           : "");
}

extern const gp_pi_method gp_pi_method_spline;

static const method_state *spline_state(const gp_pi *pi) {
    return pi && gp_pi_method_of(pi) == &gp_pi_method_spline ? gp_pi_method_state(pi) : NULL;
}

const gp_spline *gp_spline_of(const gp_pi *pi) {
    const method_state *ms = spline_state(pi);
    return ms ? ms->s : NULL;
}

int gp_spline_engine_stats(const gp_pi *pi, gp_spline_stats *st) {
    const method_state *ms = spline_state(pi);
    memset(st, 0, sizeof *st);
    if (!ms)
        return 0;
    *st = *ms->stats;
    gp_pi_stats es;
    gp_pi_get_stats(pi, &es);
    st->phases = es.phases;
    st->steps = es.steps;
    st->plan_seconds = es.plan_seconds;
    st->step_seconds = es.step_seconds;
    if (!st->hermite) /* nothing planned yet: what the first phase will use */
        st->hermite = ms->s->opts.hermite > 0 ? ms->s->opts.hermite
                                              : gp_spline_hermite_auto(ms->s, gp_pi_step_length(pi));
    return 1;
}

const gp_pi_method gp_pi_method_spline = {
    .info = {.name = "spline",
             .summary = "every model (the default): backward path integration with B-spline "
                        "interpolation on the cell-corner nodes (MODELS.md 3.4)",
             .models = (1u << GP_MODEL_SMOOTH) | (1u << GP_MODEL_PIECEWISE) |
                       (1u << GP_MODEL_RATTLE),
             .normalize_default = 0,
             .excitation = GP_EXCITATION_ALL, /* its transport is the model's flow */
             .first_impact = 1},
    .create = m_create,
    .destroy = m_destroy,
    .estimate = m_estimate,
    .plan = m_plan,
    .free_phase = m_free_phase,
    .apply = m_apply,
    .apply_counted = m_apply_counted,
    .apply_linear = m_apply_linear,
    .interpolate = m_interpolate,
    .display = m_display,
    .moments = m_moments,
    .mass_above_advice = "the grid does not resolve the density; refine the grid",
    .mass_note = m_mass_note,
};
