/* The planner of the nonlinear split step (gearpi/nd_split.h, docs/NDIM.md §10).
 *
 * Sub-flows, each exact:
 *   R_i(tau) over [ta, tb], row i with the other coordinates frozen:
 *     z_i' = a z_i + g_lin(others) + k_i(others, t): one map pass along axis i, departure
 *     e^{-a tau} z_i - e^{-a tau} phi g_lin (phi = (e^{a tau} - 1)/a, tau if a = 0) minus
 *     the kick's displacement int_{ta}^{tb} k_i dt (a = 0 where there is a kick);
 *   O(h), the Ornstein-Uhlenbeck block, exactly as gp_nd_step plans it (linear.c): the
 *     planner takes its passes from a linear step of the block alone.
 * The step R_{o_0}(h/2) .. R_{o_{m-1}}(h/2) O(h) R_{o_{m-1}}(h/2) .. R_{o_0}(h/2) has its
 * rows before O over [t0, t0 + h/2] and after it over [t0 + h/2, t0 + h].
 *
 * Composition of neighbours: two map passes along one axis whose offsets do not read that
 * axis compose into one, p2(z) = g2 g1 p0(a1 a2 z + a1 b2 + b1); a pass moves left past
 * the passes it commutes with to meet such a neighbour (different axes, neither reading
 * the other's; a shift and a convolution along one axis). Nothing else is reordered, so
 * the step is the same composition of exact flows: only fewer interpolations. */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/nd_split.h"
#include "nd/linear_impl.h"
#include "nd/pass_impl.h"
#include "nd/split_impl.h"

static unsigned coef_mask(const double *coef) {
    unsigned m = 0;
    for (int j = 0; j < GP_ND_MAX_DIM; j++)
        if (coef[j] != 0.0)
            m |= 1u << j;
    return m;
}

static int slot_of(gp_nd_split *s, int row, int half) {
    for (int k = 0; k < s->n_slot; k++)
        if (s->slot[k].row == row && s->slot[k].half == half)
            return k;
    split_slot *sl = &s->slot[s->n_slot];
    memset(sl, 0, sizeof *sl);
    sl->row = row;
    sl->half = half;
    sl->reads = s->model.kick_reads[row];
    long size = 1;
    for (int a = 0; a < s->grid.d; a++)
        if (sl->reads >> a & 1u) {
            sl->tstride[a] = size;
            size *= s->grid.n[a];
        }
    sl->size = size;
    return s->n_slot++;
}

/* Row i's flow over half `half` of the step as a map pass; returns 0 if the row has no
 * drift of its own. */
static int row_pass(gp_nd_split *s, int i, int half, split_pass *ps) {
    const gp_nd_linear *m = &s->model.lin;
    int d = m->d, any = 0;
    double tau = 0.5 * s->h;
    memset(ps, 0, sizeof *ps);
    ps->kind = SPLIT_MAP;
    ps->axis = i;
    double a = m->ou[i] ? 0.0 : m->A[i * d + i], g0 = m->b[i], gc[GP_ND_MAX_DIM] = {0};
    for (int j = 0; j < d; j++) {
        if (j == i || (m->ou[i] && m->ou[j]))
            continue;
        gc[j] = m->A[i * d + j];
        any |= gc[j] != 0.0;
    }
    any |= g0 != 0.0 || a != 0.0;
    double ea = exp(-a * tau), phi = a != 0.0 ? expm1(a * tau) / a : tau;
    ps->alpha = ea;
    ps->gain = ea;
    ps->beta0 = -ea * phi * g0;
    for (int j = 0; j < d; j++)
        ps->coef[j] = -ea * phi * gc[j];
    ps->reads = coef_mask(ps->coef);
    if (s->model.kick[i]) {
        ps->nk = 1;
        ps->slot[0] = slot_of(s, i, half);
        ps->kw[0] = -1.0; /* departure z_i - displacement (a = 0 here) */
        ps->reads |= s->model.kick_reads[i];
        any = 1;
    }
    return any;
}

static int commute(const split_pass *p, const split_pass *q) {
    if (p->axis != q->axis)
        return !(p->reads >> q->axis & 1u) && !(q->reads >> p->axis & 1u);
    if (p->kind == SPLIT_GAUSS && q->kind == SPLIT_GAUSS)
        return 1;
    if (p->kind == SPLIT_GAUSS)
        return q->alpha == 1.0;
    if (q->kind == SPLIT_GAUSS)
        return p->alpha == 1.0;
    return 0;
}

/* q applied first, then p (same axis, both maps): q becomes their composition. Returns 0
 * (q unchanged) if the kick terms do not fit. */
static int compose(split_pass *q, const split_pass *p) {
    split_pass r = *q;
    double a1 = q->alpha;
    r.alpha = a1 * p->alpha;
    r.gain = q->gain * p->gain;
    r.beta0 = q->beta0 + a1 * p->beta0;
    for (int j = 0; j < GP_ND_MAX_DIM; j++)
        r.coef[j] = q->coef[j] + a1 * p->coef[j];
    for (int t = 0; t < p->nk; t++) {
        int u = 0;
        while (u < r.nk && r.slot[u] != p->slot[t])
            u++;
        if (u == r.nk) {
            if (r.nk == SPLIT_TERMS)
                return 0;
            r.slot[r.nk] = p->slot[t];
            r.kw[r.nk++] = 0.0;
        }
        r.kw[u] += a1 * p->kw[t];
    }
    r.reads = q->reads | p->reads;
    *q = r;
    return 1;
}

static void compose_neighbours(gp_nd_split *s) {
    int changed = 1;
    while (changed) {
        changed = 0;
        for (int k = 1; k < s->n_pass && !changed; k++) {
            split_pass *p = &s->pass[k];
            if (p->kind != SPLIT_MAP)
                continue;
            for (int q = k - 1; q >= 0; q--) {
                split_pass *o = &s->pass[q];
                if (o->kind == SPLIT_MAP && o->axis == p->axis) {
                    if (compose(o, p)) {
                        memmove(p, p + 1, sizeof *p * (size_t)(s->n_pass - k - 1));
                        s->n_pass--;
                        changed = 1;
                    }
                    break;
                }
                if (!commute(o, p))
                    break;
            }
        }
    }
}

/* The OU block's passes: those of a linear step of the block alone (linear.c). */
static gp_status ou_passes(gp_nd_split *s, gp_error *err) {
    gp_nd_linear ou = s->model.lin;
    int d = ou.d;
    for (int i = 0; i < d; i++) {
        ou.b[i] = 0.0;
        for (int j = 0; j < d; j++)
            if (!(ou.ou[i] && ou.ou[j]))
                ou.A[i * d + j] = 0.0;
    }
    ou.n_order = 0;
    gp_nd_step st;
    gp_status rc = gp_nd_step_plan(&st, &s->grid, &ou, s->h, err);
    if (rc != GP_OK)
        return rc;
    for (int k = 0; k < st.n_pass; k++) {
        const struct gp_nd_pass *lp = &st.pass[k];
        split_pass *ps = &s->pass[s->n_pass++];
        memset(ps, 0, sizeof *ps);
        ps->axis = lp->axis;
        if (lp->kind == PASS_GAUSS) {
            ps->kind = SPLIT_GAUSS;
            ps->sigma = lp->sigma;
        } else {
            ps->kind = SPLIT_MAP;
            ps->alpha = lp->alpha;
            ps->gain = lp->gain;
            ps->beta0 = lp->beta0;
            memcpy(ps->coef, lp->coef, sizeof ps->coef);
            ps->reads = coef_mask(ps->coef);
        }
    }
    gp_nd_step_free(&st);
    return GP_OK;
}

static gp_status check_model(const gp_nd_grid *g, const gp_nd_split_model *m, double h,
                             gp_error *err) {
    const gp_nd_linear *l = &m->lin;
    if (!g || l->d != g->d || !(h > 0.0) || !isfinite(h) || l->n_order < 0 ||
        l->n_order > l->d)
        return gp_error_set(err, GP_ERR_INVALID, "nd split: needs a grid and a model of the "
                                                 "same dimension and h > 0");
    int d = l->d, seen[GP_ND_MAX_DIM] = {0};
    for (int k = 0; k < l->n_order; k++) {
        int i = l->order[k];
        if (i < 0 || i >= d || seen[i]++)
            return gp_error_set(err, GP_ERR_INVALID, "nd split: order lists row %d twice or "
                                                     "outside 0..d-1", i);
    }
    for (int i = 0; i < d; i++) {
        int drift = l->b[i] != 0.0 || m->kick[i] != NULL;
        for (int j = 0; j < d; j++)
            drift |= l->A[i * d + j] != 0.0 && !(l->ou[i] && l->ou[j]);
        if (drift && !seen[i])
            return gp_error_set(err, GP_ERR_INVALID, "nd split: row %d has a drift outside "
                                                     "the OU block but is not in the order", i);
        if (!m->kick[i])
            continue;
        unsigned r = m->kick_reads[i];
        if (r >> i & 1u)
            return gp_error_set(err, GP_ERR_INVALID,
                                "nd split: the kick of row %d reads its own coordinate", i);
        if (r >> d)
            return gp_error_set(err, GP_ERR_INVALID,
                                "nd split: the kick of row %d reads a coordinate beyond d", i);
        if (!l->ou[i] && l->A[i * d + i] != 0.0)
            return gp_error_set(err, GP_ERR_INVALID,
                                "nd split: row %d has a kick and a decay of its own", i);
        for (int j = 0; j < d; j++)
            if (l->ou[i] && l->ou[j] && (r >> j & 1u))
                return gp_error_set(err, GP_ERR_INVALID,
                                    "nd split: the kick of row %d (in the OU block) reads "
                                    "coordinate %d of the block",
                                    i, j);
    }
    return GP_OK;
}

void gp_nd_split_free(gp_nd_split *s) {
    if (!s)
        return;
    for (int k = 0; k < s->n_pass; k++)
        free(s->pass[k].G);
    if (s->buf)
        for (int t = 0; t < s->threads; t++)
            free(s->buf[t]);
    free(s->buf);
    free(s);
}

gp_status gp_nd_split_plan(gp_nd_split **out, const gp_nd_grid *g, const gp_nd_split_model *m,
                           double h, int threads, gp_error *err) {
    if (!out || !m)
        return gp_error_set(err, GP_ERR_INVALID, "nd split: no model");
    *out = NULL;
    gp_status st = check_model(g, m, h, err);
    if (st != GP_OK)
        return st;
    gp_nd_split *s = calloc(1, sizeof *s);
    if (!s)
        return gp_error_set(err, GP_ERR_NOMEM, "nd split: out of memory");
    s->grid = *g;
    s->model = *m;
    s->h = h;
    s->threads = threads > 0 ? threads : omp_get_max_threads();
    const gp_nd_linear *l = &m->lin;
    split_pass ps;
    for (int k = 0; k < l->n_order; k++)
        if (row_pass(s, l->order[k], 0, &ps))
            s->pass[s->n_pass++] = ps;
    if ((st = ou_passes(s, err)) != GP_OK) {
        gp_nd_split_free(s);
        return st;
    }
    for (int k = l->n_order - 1; k >= 0; k--)
        if (row_pass(s, l->order[k], 1, &ps))
            s->pass[s->n_pass++] = ps;
    compose_neighbours(s);
    s->np_max = 0;
    for (int k = 0; k < s->n_pass; k++) {
        split_pass *p = &s->pass[k];
        long n = g->n[p->axis], pad = GP_ND_PAD;
        if (p->kind == SPLIT_GAUSS) {
            double sg = p->sigma / g->h[p->axis];
            p->K = (int)ceil(3.0 + 8.5 * sg);
            if (p->K > 4 * n) {
                double sd = p->sigma;
                int axis = p->axis;
                gp_nd_split_free(s);
                return gp_error_set(err, GP_ERR_INVALID,
                                    "nd split: the noise of a step (sd %g) is wider than "
                                    "axis %d", sd, axis);
            }
            /* G(m) at G[m + K + 3], with 3 zeros at each end (the executor's blocks of
             * four outputs read them), times the prefilter's gain (the gather's is 1) */
            p->G = calloc((size_t)(2 * p->K + 7), sizeof(double));
            if (!p->G) {
                gp_nd_split_free(s);
                return gp_error_set(err, GP_ERR_NOMEM, "nd split: out of memory");
            }
            gp_nd_gauss_kernel(sg, p->K, p->G + 3);
            for (int m = 0; m <= 2 * p->K; m++)
                p->G[m + 3] *= GP_ND_PREFILTER_GAIN;
            if (p->K > pad)
                pad = p->K;
        }
        if (n + 2 * pad > s->np_max)
            s->np_max = n + 2 * pad;
    }
    s->buf = calloc((size_t)s->threads, sizeof *s->buf);
    for (int t = 0; s->buf && t < s->threads; t++) {
        s->buf[t] = aligned_alloc(64, sizeof(double) * (size_t)(3 * s->np_max * GP_ND_LANES));
        if (!s->buf[t])
            break;
    }
    if (!s->buf || !s->buf[s->threads - 1]) {
        gp_nd_split_free(s);
        return gp_error_set(err, GP_ERR_NOMEM, "nd split: out of memory for fiber buffers");
    }
    *out = s;
    return GP_OK;
}

int gp_nd_split_passes(const gp_nd_split *s, int *gauss) {
    int ng = 0;
    for (int k = 0; k < s->n_pass; k++)
        ng += s->pass[k].kind == SPLIT_GAUSS;
    if (gauss)
        *gauss = ng;
    return s->n_pass;
}

void gp_nd_split_phase_free(gp_nd_split_phase *ph) {
    if (!ph)
        return;
    for (int k = 0; k < ph->n_slot; k++)
        free(ph->table[k]);
    free(ph);
}

gp_status gp_nd_split_phase_make(const gp_nd_split *s, double t0, gp_nd_split_phase **out,
                                 gp_error *err) {
    *out = NULL;
    if (!isfinite(t0))
        return gp_error_set(err, GP_ERR_INVALID, "nd split: phase at t0 = %g", t0);
    gp_nd_split_phase *ph = calloc(1, sizeof *ph);
    if (!ph)
        return gp_error_set(err, GP_ERR_NOMEM, "nd split: out of memory");
    ph->t0 = t0;
    ph->n_slot = s->n_slot;
    const gp_nd_grid *g = &s->grid;
    for (int k = 0; k < s->n_slot; k++) {
        const split_slot *sl = &s->slot[k];
        double ta = sl->half ? t0 + 0.5 * s->h : t0, tb = sl->half ? t0 + s->h : t0 + 0.5 * s->h;
        double *tab = malloc(sizeof(double) * (size_t)sl->size);
        if (!tab) {
            gp_nd_split_phase_free(ph);
            return gp_error_set(err, GP_ERR_NOMEM, "nd split: out of memory for a kick table");
        }
        ph->table[k] = tab;
        gp_nd_kick_fn fn = s->model.kick[sl->row];
        void *ctx = s->model.kick_ctx[sl->row];
        long size = sl->size;
#pragma omp parallel for schedule(static) num_threads(s->threads) if (size > 4096)
        for (long idx = 0; idx < size; idx++) {
            double z[GP_ND_MAX_DIM] = {0};
            for (int a = 0; a < g->d; a++)
                if (sl->reads >> a & 1u)
                    z[a] = gp_nd_coord(g, a, (idx / sl->tstride[a]) % g->n[a]);
            tab[idx] = fn(z, ta, tb, ctx);
        }
        for (long idx = 0; idx < size; idx++)
            if (!isfinite(tab[idx])) {
                gp_nd_split_phase_free(ph);
                return gp_error_set(err, GP_ERR_NUMERIC,
                                    "nd split: the kick of row %d over [%g, %g] is not finite",
                                    sl->row, ta, tb);
            }
    }
    *out = ph;
    return GP_OK;
}
