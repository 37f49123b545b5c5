/* The normalised form of the degenerate transition of the rattle model (MODELS.md §3.3):
 * the same q = delta(x1 - mu1(y)) N(x2; mu2(y), D dt), discretised so that each
 * source point's q sums to exactly 1 over the target points of the grid pattern continued
 * beyond the box; what the step loses is then only what leaves the box.
 *
 * Why the literal scheme (degenerate.c) cannot simply be rescaled. Its column mass, for the
 * source point j = (cell c, node a, line iv), is
 *     (1/wx_a) sum_ix wx_ix sum_{roots y1 in cell c of mu1 = x_ix} l_a(y1) / |mu1'(y1)|
 *              * sum_jv wv_jv N(v_jv; mu2, D dt),
 * a Gauss quadrature over the target x of l_a(y1(x1)) / |mu1'|, a function that jumps to
 * zero at the images of the cell's edges, times one over the target v of a Gaussian that is
 * narrower than the v spacing in the reference case. Both factors are O(1) wrong per column
 * (the x factor lies in [0.65, 1.35] for k = 2 even in free flight, where mu1' = 1), and the
 * x factor can vanish or turn negative (an image shorter than the target spacing, or
 * targets where l_a < 0), so dividing by it blows columns up.
 *
 * The normalised form. Target point i = (cell c', node b) stands for the weak (Galerkin)
 * value p_n[i] = (1/wx_i) int p_n(x1) l_b(x1) dx1 over its cell, with the Lagrange basis
 * l_b of the cell's Gauss–Legendre nodes (orthogonal: int l_a l_b = wx_a delta_ab, since the
 * k-point rule integrates the degree 2k - 2 product exactly; sum_b l_b = 1). Pushing p
 * forward through the delta needs no Jacobian then:
 *     int p_n(x1) l_b(x1) dx1 = int p(y1) l_b(mu1(y1)) dy1,
 * an integral over the source line, done piecewise: each source cell is cut at its sample
 * points, at the behaviour boundaries (impacts, sticking) and at the preimages of the target
 * cell edges (roots of mu1 = edge, by bracketed false position on the sampled map), and each
 * piece gets an m = k + 1 point Gauss–Legendre rule (halved where mu2 moves by more than
 * sqrt(D dt) across it). At a rule point y with weight om the step map gives (mu1, mu2);
 * the mass om l_a(y) of source point a goes to the target nodes b of the cell holding mu1
 * with the shares l_b(mu1), and in v with N(v_jv; mu2, D dt) wv_jv / G, G that sum over the
 * v pattern continued beyond the box within the truncation radius (so the Gaussian is
 * exactly 1 over the pattern and the part beyond the box is what leaves it).
 * Column mass: sum over rule points of om l_a(y) * 1 * (in-box part of 1) / wx_a, which is 1
 * exactly when nothing leaves the box, since the rules integrate l_a exactly over the cell.
 * The same shares reproduce the first moment in x (sum_b x_b l_b(x) = x for k >= 2) and,
 * for k >= 3, the second.
 *
 * Walls and sticking: a start point that ends the step stuck on a wall (x = +-1, v = 0: a
 * point mass the interior Gauss points cannot carry), or free between the outermost grid
 * point and the box edge, gives its whole share in x to that outermost point (a stuck state
 * on a wall beyond the box has left it), with the Gaussian in v about mu2 (0 when stuck).
 * The weak shares there would be l_b(x) extrapolated beyond the last node (for k = 2:
 * 1.37 and -0.37 at the wall), so that mass piling up against a wall (impacts with small
 * restitution, chatter) would turn the inner points negative. The price: that mass moves
 * inwards by at most the distance from the edge to the last node (0.21 hx for k = 2), and
 * the first moment in x is reproduced only away from those two strips.
 *
 * First impact on a wall (s->absorb_wall): the rule points whose step impacts that wall
 * (gp_deg_absorbed) give nothing; the column total stays 1, so the engine does not scale the
 * column back up and the absorbed part stays out, as the part leaving the box does. Their
 * share of the column, sum om l_a(y) / (wx_a wv_iv) over them, is the source point's
 * absorbed fraction (s->absorbed): column mass in box + absorbed + the part leaving the box
 * is 1, to rounding. */
#include "pi/source/degenerate.h"

#include <math.h>
#include <stdlib.h>

#define EDGE_MAX_ITER 60
#define SPLIT_MAX_DEPTH 4   /* a piece is halved at most this often where mu2 varies */
#define V_CELLS_MAX 100000L /* continued v cells within the truncation radius */

static const double sqrt_two_pi = 2.50662827463100050242;

long gp_deg_normalized_items(const gp_source_step *s) {
    return (long)s->grid->nv * s->grid->cells_x;
}

/* Shares of N(mu2, sigma^2) at the in-box v points, normalised over the continued pattern
 * within reach: jv[s], share[s] (sum of all shares over the pattern: 1). Returns the count
 * (0: everything beyond the box), -1 if the reach spans absurdly many cells. A Gaussian
 * with no pattern point within reach goes whole to the in-box point nearest mu2, if any. */
static int v_shares(const gp_grid *g, double mu2, double sigma, double reach, int *jv,
                    double *share) {
    double lo = floor((mu2 - reach - g->v_lo) / g->hv), hi = floor((mu2 + reach - g->v_lo) / g->hv);
    if (!(hi - lo < (double)V_CELLS_MAX))
        return -1;
    int k = g->k, count = 0;
    double total = 0.0;
    for (long cv = (long)lo; cv <= (long)hi; cv++) {
        int in = cv >= 0 && cv < g->cells_v;
        for (int b = 0; b < k; b++) {
            double v = in ? g->v[cv * k + b] : g->v_lo + ((double)cv + 0.5 * (1.0 + g->node[b])) * g->hv;
            double wv = in ? g->wv[cv * k + b] : 0.5 * g->hv * g->node_w[b];
            double u = (v - mu2) / sigma;
            if (fabs(u) * sigma > reach)
                continue;
            double mass = wv * exp(-0.5 * u * u) / (sqrt_two_pi * sigma);
            total += mass;
            if (in) {
                jv[count] = (int)(cv * k + b);
                share[count++] = mass;
            }
        }
    }
    if (total > 0.0) {
        for (int i = 0; i < count; i++)
            share[i] /= total;
        return count;
    }
    if (!(mu2 >= g->v_lo && mu2 <= g->v_hi))
        return 0;
    int best = 0;
    for (int i = 1; i < g->nv; i++)
        if (fabs(g->v[i] - mu2) < fabs(g->v[best] - mu2))
            best = i;
    jv[0] = best;
    share[0] = 1.0;
    return 1;
}

typedef struct cell_work {
    const gp_source_step *s;
    const gp_deg_state *d;
    int iv, c;           /* source line and cell */
    double lo;           /* left edge of the source cell */
    gp_op_sink *sink;
    int *jv;             /* nv: v targets */
    double *share;       /* nv: their shares */
    double *mass;        /* k x k: mass from source node a to target node b of one group */
    double *taken;       /* k: the absorbed rule points' int l_a over the source line (x) */
} cell_work;

/* The x targets of an end state: the k nodes of the cell holding mu1 with the shares
 * l_b(mu1); between the outermost grid point and the box edge (where the walls are), and
 * for a state stuck on a wall, that grid point with share 1. Returns the count, 0 if mu1
 * lies beyond the box in x. */
static int x_shares(const gp_grid *g, double mu1, int stuck, int *tx, double *psi) {
    double slack = 1e-9 * (g->x_hi - g->x_lo);
    if (!(mu1 >= g->x_lo - slack && mu1 <= g->x_hi + slack))
        return 0;
    if (stuck || mu1 > g->x[g->nx - 1] || mu1 < g->x[0]) {
        tx[0] = mu1 > 0.5 * (g->x_lo + g->x_hi) ? g->nx - 1 : 0;
        psi[0] = 1.0;
        return 1;
    }
    int cc = gp_grid_axis_cell(g, mu1, g->x_lo, g->hx, g->cells_x, psi);
    for (int b = 0; b < g->k; b++)
        tx[b] = cc * g->k + b;
    return g->k;
}

/* Enter w->mass (source node a -> x target tx[b], b < ntx) spread in v about mu2. */
static gp_status flush(const cell_work *w, const int *tx, int ntx, double mu2, gp_error *err) {
    const gp_grid *g = w->s->grid;
    int k = g->k;
    int nvt = v_shares(g, mu2, w->d->sigma, w->s->truncation * w->d->sigma, w->jv, w->share);
    if (nvt < 0)
        return gp_error_set(err, GP_ERR_INVALID,
                            "degenerate transition: the noise sd %g spans more than %ld v cells "
                            "of width %g",
                            w->d->sigma, V_CELLS_MAX, g->hv);
    for (int a = 0; a < k; a++) {
        int source = gp_grid_index(g, w->c * k + a, w->iv);
        for (int b = 0; b < ntx; b++) {
            double mab = w->mass[a * k + b] / g->wx[tx[b]];
            for (int t = 0; t < nvt; t++) {
                int target = gp_grid_index(g, tx[b], w->jv[t]);
                double weight = mab * w->share[t] / g->wv[w->jv[t]];
                gp_status st = gp_op_add(w->sink, target, source, weight);
                if (st != GP_OK)
                    return gp_error_set(err, st,
                                        "degenerate transition: cannot store an entry "
                                        "(target %d, source %d, weight %g)",
                                        target, source, weight);
            }
        }
    }
    return GP_OK;
}

/* One piece [a, b] of the source cell: an m-point rule, halved where mu2 moves by more than
 * sigma across it (depth permitting). Rule points with the same x targets and (to 1e-6
 * sigma) the same mu2, as in free flight, are entered together. */
static gp_status piece(const cell_work *w, double a, double b, int depth, gp_error *err) {
    const gp_deg_state *d = w->d;
    const gp_grid *g = w->s->grid;
    int k = g->k;
    double y[GP_GL_MAX], mu1[GP_GL_MAX], mu2[GP_GL_MAX];
    int stuck[GP_GL_MAX], absorbed[GP_GL_MAX];
    double lo2 = INFINITY, hi2 = -INFINITY;
    for (int q = 0; q < d->m; q++) {
        gp_deg_behaviour bh;
        y[q] = 0.5 * (a + b) + 0.5 * (b - a) * d->gl_node[q];
        gp_status st = gp_deg_step_map(w->s, y[q], g->v[w->iv], &mu1[q], &mu2[q], &bh, err);
        if (st != GP_OK)
            return st;
        stuck[q] = bh.stuck;
        absorbed[q] = gp_deg_absorbed(w->s, y[q], bh);
        if (absorbed[q])
            continue; /* its end state does not matter: absorbed */
        lo2 = fmin(lo2, mu2[q]);
        hi2 = fmax(hi2, mu2[q]);
    }
    if (hi2 - lo2 > d->sigma && depth < SPLIT_MAX_DEPTH) {
        double mid = 0.5 * (a + b);
        gp_status st = piece(w, a, mid, depth + 1, err);
        return st != GP_OK ? st : piece(w, mid, b, depth + 1, err);
    }
    for (int q = 0; q < d->m; q++) /* the absorbed share of each source node (x part) */
        if (absorbed[q]) {
            double src[GP_GL_MAX];
            gp_grid_lagrange(g, 2.0 * (y[q] - w->lo) / g->hx - 1.0, src);
            for (int s = 0; s < k; s++)
                w->taken[s] += 0.5 * (b - a) * d->gl_w[q] * src[s];
        }
    int together = hi2 - lo2 <= 1e-6 * d->sigma;
    int tx[GP_GL_MAX], ntx = 0, tq[GP_GL_MAX];
    double psi[GP_GL_MAX], src[GP_GL_MAX], group_mu2 = 0.0;
    for (int q = 0; q < d->m; q++) {
        if (absorbed[q])
            continue;
        int nq = x_shares(g, mu1[q], stuck[q], tq, psi);
        if (nq == 0)
            continue; /* beyond the box in x */
        int same = ntx == nq && together;
        for (int i = 0; same && i < nq; i++)
            same = tq[i] == tx[i];
        if (!same) {
            if (ntx > 0) {
                gp_status st = flush(w, tx, ntx, group_mu2, err);
                if (st != GP_OK)
                    return st;
            }
            for (int i = 0; i < k * k; i++)
                w->mass[i] = 0.0;
            for (int i = 0; i < nq; i++)
                tx[i] = tq[i];
            ntx = nq;
            group_mu2 = mu2[q];
        }
        gp_grid_lagrange(g, 2.0 * (y[q] - w->lo) / g->hx - 1.0, src);
        double om = 0.5 * (b - a) * d->gl_w[q] * g->wv[w->iv];
        for (int s = 0; s < k; s++)
            for (int i = 0; i < nq; i++)
                w->mass[s * k + i] += om * src[s] * psi[i];
    }
    if (ntx > 0)
        return flush(w, tx, ntx, group_mu2, err);
    return GP_OK;
}

/* The root of mu1(., v) = e between samples A and B of one behaviour (mu1 - e changes sign):
 * false position with the Illinois modification, to the root tolerance. */
static gp_status edge_root(const gp_source_step *s, const gp_deg_state *d, const gp_deg_node *A,
                           const gp_deg_node *B, double v, double e, double *root,
                           gp_error *err) {
    double a = A->y, fa = A->mu1 - e, b = B->y, fb = B->mu1 - e, y = a;
    int side = 0;
    for (int it = 0; it < EDGE_MAX_ITER; it++) {
        double next = a - fa * (b - a) / (fb - fa);
        if (!(next > a && next < b))
            next = 0.5 * (a + b);
        int done = fabs(next - y) <= d->tol || b - a <= d->tol;
        y = next;
        if (done)
            break;
        double mu1, mu2;
        gp_status st = gp_deg_step_map(s, y, v, &mu1, &mu2, NULL, err);
        if (st != GP_OK)
            return st;
        double f = mu1 - e;
        if (f == 0.0)
            break;
        if ((f < 0.0) == (fb < 0.0)) {
            b = y;
            fb = f;
            if (side == -1)
                fa *= 0.5;
            side = -1;
        } else {
            a = y;
            fa = f;
            if (side == 1)
                fb *= 0.5;
            side = 1;
        }
    }
    *root = y;
    return GP_OK;
}

static int cmp_double(const void *pa, const void *pb) {
    double a = *(const double *)pa, b = *(const double *)pb;
    return (a > b) - (a < b);
}

/* Breakpoints of the source cell [lo, hi] on line L: its edges, the samples inside it, and
 * the preimages of the target cell edges. Returns them sorted in *out (malloc'ed). */
static gp_status breakpoints(const gp_source_step *s, const gp_deg_state *d, const gp_deg_line *L,
                             double v, double lo, double hi, double **out, int *count,
                             gp_error *err) {
    const gp_grid *g = s->grid;
    int cap = 64, n = 0;
    double *bp = malloc((size_t)cap * sizeof *bp);
    if (!bp)
        return gp_error_set(err, GP_ERR_NOMEM, "degenerate transition: out of memory");
    bp[n++] = lo;
    bp[n++] = hi;
    /* first sample at or after lo */
    int i0 = 0, i1 = L->n;
    while (i0 < i1) {
        int mid = (i0 + i1) / 2;
        if (L->node[mid].y < lo)
            i0 = mid + 1;
        else
            i1 = mid;
    }
    for (int i = i0; i < L->n && L->node[i].y <= hi; i++) {
        const gp_deg_node *A = &L->node[i];
        double more[1 + 2 * 64];
        int nm = 0;
        if (A->y > lo && A->y < hi)
            more[nm++] = A->y;
        if (i + 1 < L->n && L->node[i + 1].y <= hi && gp_deg_same_behaviour(A->b, L->node[i + 1].b)) {
            const gp_deg_node *B = &L->node[i + 1];
            double m0 = fmin(A->mu1, B->mu1), m1 = fmax(A->mu1, B->mu1);
            long e0 = (long)ceil((m0 - g->x_lo) / g->hx), e1 = (long)floor((m1 - g->x_lo) / g->hx);
            for (long e = e0 > 0 ? e0 : 0; e <= e1 && e <= g->cells_x && nm < 1 + 2 * 64; e++) {
                double edge = g->x_lo + (double)e * g->hx;
                if (!(edge > m0 && edge < m1))
                    continue;
                double r;
                gp_status st = edge_root(s, d, A, B, v, edge, &r, err);
                if (st != GP_OK) {
                    free(bp);
                    return st;
                }
                if (r > lo && r < hi)
                    more[nm++] = r;
            }
        }
        if (n + nm > cap) {
            cap = 2 * (n + nm);
            double *p = realloc(bp, (size_t)cap * sizeof *p);
            if (!p) {
                free(bp);
                return gp_error_set(err, GP_ERR_NOMEM, "degenerate transition: out of memory");
            }
            bp = p;
        }
        for (int j = 0; j < nm; j++)
            bp[n++] = more[j];
    }
    qsort(bp, (size_t)n, sizeof *bp, cmp_double);
    *out = bp;
    *count = n;
    return GP_OK;
}

gp_status gp_deg_normalized_item(const gp_source_step *s, const gp_deg_state *d, long item,
                                 gp_op_sink *sink, gp_error *err) {
    const gp_grid *g = s->grid;
    int iv = (int)(item / g->cells_x), c = (int)(item % g->cells_x);
    double lo = g->x_lo + c * g->hx, hi = c == g->cells_x - 1 ? g->x_hi : lo + g->hx;
    int *jv = malloc((size_t)g->nv * sizeof *jv);
    double *share = malloc((size_t)g->nv * sizeof *share), *bp = NULL;
    double *mass = malloc((size_t)g->k * g->k * sizeof *mass);
    double *taken = calloc((size_t)g->k, sizeof *taken);
    int n_bp = 0;
    gp_status st = GP_OK;
    if (!jv || !share || !mass || !taken)
        st = gp_error_set(err, GP_ERR_NOMEM, "degenerate transition: out of memory");
    if (st == GP_OK)
        st = breakpoints(s, d, &d->line[iv], g->v[iv], lo, hi, &bp, &n_bp, err);
    cell_work w = {s, d, iv, c, lo, sink, jv, share, mass, taken};
    for (int i = 0; st == GP_OK && i + 1 < n_bp; i++)
        if (bp[i + 1] > bp[i])
            st = piece(&w, bp[i], bp[i + 1], 0, err);
    /* the column is normalised by construction: its total over the continued pattern is 1 */
    for (int a = 0; st == GP_OK && a < g->k; a++)
        st = gp_op_set_column_total(sink, gp_grid_index(g, c * g->k + a, iv), 1.0);
    /* the absorbed fraction of each source node: its absorbed rule points' share of the
     * column total 1 (om l_a over wx_a wv_iv; this item alone writes these points) */
    for (int a = 0; st == GP_OK && s->absorbed && a < g->k; a++)
        s->absorbed[gp_grid_index(g, c * g->k + a, iv)] = taken[a] / g->wx[c * g->k + a];
    free(taken);
    free(jv);
    free(share);
    free(mass);
    free(bp);
    return st;
}
