/* Degenerate transition of the rattling model (MODELS.md §3.3, the source's chapter 4):
 *     q(x1, x2 | y) = delta(x1 - mu1(y)) N(x2; mu2(y), D dt),
 * mu(y) the deterministic state after the step (gp_model_flow: impacts, chatter and
 * sticking located as events). The delta turns the step into a line integral:
 *     p_n(x1, x2) = int dy2 sum_{y1: mu1(y1, y2) = x1} N(x2; mu2(y), D dt) p(y) / |d mu1/d y1|,
 * evaluated at the Gauss–Legendre points of the grid: y2 runs over the grid's v points
 * with their 1-D weights, the start points y1 on each such line are the roots of
 * mu1(., y2) = x1 inside the box (Newton on the step map, derivatives by central
 * differences), and p at an off-grid y1 is the per-cell Lagrange interpolant of degree
 * k - 1 through the k points of its cell on that line (the interpolant of gp_grid_interpolate;
 * exact at nodes, error O(h^k)).
 *
 * Roots. Along each line the step map is sampled at the cell edges and the grid points; where
 * two neighbouring samples differ in what the trajectory did (impacts, sticking), the
 * boundary between the two behaviours (a grazing impact, where the map has a kink, or the
 * onset of sticking) is located by bisection. Between consecutive samples of one behaviour
 * the map is smooth and taken to be monotone, so a sign change of mu1 - x1 brackets exactly
 * one root; a fold of the map (two roots for x1 near a wall: one start point that reaches
 * the wall and one that does not) is split at its kink and found as two brackets.
 * Limitation: two behaviour changes between neighbouring samples that cancel (a narrow
 * extra impact) are not seen. Sticking pieces map onto x1 = +-1 and give no interior roots.
 *
 * Operator entries (operator.h): W[(ix, jv)][(c k + a, iv)] += wv[iv] N(v_jv; mu2, D dt)
 * l_a(y1) / |d mu1/d y1| for each root y1 on line iv of target column x_ix, the Gaussian
 * cut at s->truncation standard deviations. Work items: one per (source line, target column).
 *
 * That is the literal source scheme, built when s->normalize is 0. Its column masses are not
 * 1 (they range over 0..2.4 on C4's grid, and the mass grows without bound on coarse grids),
 * so with normalisation requested (the default) the items are instead those of the
 * normalised form, degenerate_normalized.c, on the same line samples.
 *
 * First impact on a wall (s->absorb_wall, reliability.absorb = x<-1 or x>1): a start point
 * whose deterministic step impacts that wall (or sticks on it) is absorbed, and both forms
 * leave it out: its probability leaves the density in that step. The probability left out
 * is reported per source point (s->absorbed: the column mass its left-out roots would have
 * carried in the box, computed per line in deg_prepare; the normalised form's share of the
 * column total), and the engine counts sum_j w_j p_j absorbed_j as the step's absorbed
 * probability, apart from what leaves the box and the literal form's own mass error. Which
 * wall a step impacted is read from its start: the step is checked to travel less than half
 * the gap, |x(t) - y1| < 1 (a bound from |v'| <= alpha |v| + |f0| + |f1| sqrt(1 + alpha^2),
 * impacts only slowing the motion), so it cannot reach the wall on the far side of x = 0.
 * Within a step the path is the deterministic one (the noise enters at the step's end), so
 * the survival carries the scheme's O(dt) step error
 * (measured on C4 in docs/RELIABILITY.md). */
#include "pi/source/degenerate.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define BISECT_REL_TOL 1e-12    /* behaviour boundaries, relative to the box width */
#define MAX_BOUNDARIES 64       /* per line: beyond this the line is left as sampled */
#define DIFF_REL_STEP 1e-5      /* finite-difference step, relative to the box width */
#define NEWTON_REL_TOL 1e-9     /* root accuracy, relative to the box width */
#define NEWTON_MAX_ITER 40
#define EDGE_REL_INSET 1e-9     /* samples at the box edges sit this far inside */

static const double sqrt_two_pi = 2.50662827463100050242;

int gp_deg_same_behaviour(gp_deg_behaviour a, gp_deg_behaviour b) {
    return a.impacts == b.impacts && a.stick_events == b.stick_events && a.stuck == b.stuck;
}

int gp_deg_absorbed(const gp_source_step *s, double y1, gp_deg_behaviour b) {
    if (s->absorb_wall == 0)
        return 0;
    if (b.stuck != GP_FREE)
        return b.stuck == (s->absorb_wall > 0 ? GP_STUCK_HIGH : GP_STUCK_LOW);
    return (b.impacts > 0 || b.stick_events > 0) && (s->absorb_wall > 0 ? y1 > 0.0 : y1 < 0.0);
}

/* Bound on the distance a step of the rattle model travels from a start point in the box:
 * |v'| <= alpha |v| + F in flight, F = |f0| + |f1| sqrt(1 + alpha^2), and an impact does not
 * raise |v| (s <= 1), so |v(t)| <= (V + F / alpha) e^{alpha t} - F / alpha. */
static double step_travel_bound(const gp_source_step *s) {
    const gp_model *m = s->model;
    const gp_grid *g = s->grid;
    double V = fmax(fabs(g->v_lo), fabs(g->v_hi));
    double F = fabs(m->f0) + fabs(m->f1) * sqrt(1.0 + m->alpha * m->alpha);
    double a = m->alpha, t = s->dt;
    if (a * t < 1e-8) /* no damping to speak of: the linear bound */
        return t * (V + F * t);
    /* int_0^dt |v| <= (V + F/a)(e^{a dt} - 1)/a - F dt / a */
    return (V + F / a) * expm1(a * t) / a - F * t / a;
}

gp_status gp_deg_step_map(const gp_source_step *s, double y1, double y2, double *mu1, double *mu2,
                          gp_deg_behaviour *b, gp_error *err) {
    gp_state st = {y1, y2, GP_FREE};
    gp_flow_record rec;
    gp_status status = gp_model_flow(s->model, s->flow, s->t0, s->t0 + s->dt, &st, &rec, err);
    if (status != GP_OK) {
        if (err)
            gp_error_prefix(err, "degenerate transition: step map at (%.17g, %.17g), t = %.17g",
                            y1, y2, s->t0);
        return status;
    }
    *mu1 = st.x;
    *mu2 = st.v;
    if (b) {
        b->impacts = rec.impacts;
        b->stick_events = rec.stick_events;
        b->stuck = st.stuck;
    }
    return GP_OK;
}

static gp_status push_node(gp_deg_line *L, const gp_deg_node *nd, gp_error *err) {
    if (L->n == L->cap) {
        int cap = L->cap ? 2 * L->cap : 64;
        gp_deg_node *p = realloc(L->node, (size_t)cap * sizeof *p);
        if (!p)
            return gp_error_set(err, GP_ERR_NOMEM, "degenerate transition: out of memory");
        L->node = p;
        L->cap = cap;
    }
    L->node[L->n++] = *nd;
    return GP_OK;
}

/* Sample line y2 = v at the cell edges and grid points; locate behaviour boundaries. */
static gp_status build_line(const gp_source_step *s, double v, gp_deg_line *L, gp_error *err) {
    const gp_grid *g = s->grid;
    double width = g->x_hi - g->x_lo, inset = EDGE_REL_INSET * width;
    int n_samples = g->cells_x * (g->k + 1) + 1, boundaries = 0;
    gp_deg_node prev = {0};
    for (int i = 0; i < n_samples; i++) {
        int c = i / (g->k + 1), a = i % (g->k + 1);
        double y;
        if (i == n_samples - 1)
            y = g->x_hi - inset;
        else if (a == 0)
            y = c == 0 ? g->x_lo + inset : g->x_lo + c * g->hx;
        else
            y = g->x[c * g->k + a - 1];
        gp_deg_node cur = {.y = y};
        gp_status st = gp_deg_step_map(s, y, v, &cur.mu1, &cur.mu2, &cur.b, err);
        if (st != GP_OK)
            return st;
        /* behaviour boundaries between prev and cur: bisect, then continue to the right */
        while (i > 0 && !gp_deg_same_behaviour(prev.b, cur.b) && boundaries < MAX_BOUNDARIES) {
            gp_deg_node lo = prev, hi = cur;
            while (hi.y - lo.y > BISECT_REL_TOL * width) {
                gp_deg_node mid = {.y = 0.5 * (lo.y + hi.y)};
                if (mid.y <= lo.y || mid.y >= hi.y)
                    break;
                st = gp_deg_step_map(s, mid.y, v, &mid.mu1, &mid.mu2, &mid.b, err);
                if (st != GP_OK)
                    return st;
                if (gp_deg_same_behaviour(mid.b, lo.b))
                    lo = mid;
                else
                    hi = mid;
            }
            boundaries++;
            if (lo.y != prev.y && (st = push_node(L, &lo, err)) != GP_OK)
                return st;
            if (hi.y == cur.y)
                break;
            if ((st = push_node(L, &hi, err)) != GP_OK)
                return st;
            prev = hi;
        }
        if ((st = push_node(L, &cur, err)) != GP_OK)
            return st;
        prev = cur;
    }
    /* the extent of each run of one behaviour */
    for (int i = 0; i < L->n;) {
        int j = i;
        while (j + 1 < L->n && gp_deg_same_behaviour(L->node[j + 1].b, L->node[i].b))
            j++;
        for (int m = i; m <= j; m++) {
            L->node[m].piece_lo = L->node[i].y;
            L->node[m].piece_hi = L->node[j].y;
        }
        i = j + 1;
    }
    return GP_OK;
}

static void free_state(void *p) {
    gp_deg_state *d = p;
    if (!d)
        return;
    if (d->line)
        for (int i = 0; i < d->nv; i++)
            free(d->line[i].node);
    free(d->line);
    free(d);
}

static gp_status literal_absorbed_line(const gp_source_step *s, const gp_deg_state *d, int iv,
                                       gp_error *err);

static gp_status deg_prepare(const gp_source_step *s, void **state, gp_error *err) {
    const gp_grid *g = s->grid;
    if (s->model->type != GP_MODEL_RATTLE)
        return gp_error_set(err, GP_ERR_UNSUPPORTED,
                            "degenerate transition: serves the rattle model only");
    if (g->x_lo < -1.0 || g->x_hi > 1.0)
        return gp_error_set(err, GP_ERR_INVALID,
                            "degenerate transition: the box [%g, %g] in x must lie in the gap "
                            "[-1, 1] of the rattle model",
                            g->x_lo, g->x_hi);
    if (!(s->D > 0.0) || !(s->dt > 0.0) || !isfinite(s->D) || !isfinite(s->dt))
        return gp_error_set(err, GP_ERR_INVALID,
                            "degenerate transition: need D > 0 and dt > 0 (D = %g, dt = %g)",
                            s->D, s->dt);
    if (s->absorb_wall != 0 && !(step_travel_bound(s) < 1.0))
        return gp_error_set(err, GP_ERR_INVALID,
                            "degenerate transition: the first impact on a wall needs steps that "
                            "travel less than half the gap (at most %g with dt = %g and |v| <= "
                            "%g): take a shorter step",
                            step_travel_bound(s), s->dt, fmax(fabs(g->v_lo), fabs(g->v_hi)));
    gp_deg_state *d = calloc(1, sizeof *d);
    gp_error *errs = calloc((size_t)g->nv, sizeof *errs);
    gp_status *status = calloc((size_t)g->nv, sizeof *status);
    if (d)
        d->line = calloc((size_t)g->nv, sizeof *d->line);
    if (!d || !d->line || !errs || !status) {
        free_state(d);
        free(errs);
        free(status);
        return gp_error_set(err, GP_ERR_NOMEM, "degenerate transition: out of memory");
    }
    d->nv = g->nv;
    double width = g->x_hi - g->x_lo;
    d->delta = DIFF_REL_STEP * width;
    d->tol = NEWTON_REL_TOL * width;
    d->sigma = sqrt(s->D * s->dt);
    d->m = g->k + 1 < GP_GL_MAX ? g->k + 1 : GP_GL_MAX;
    gp_status st = gp_gauss_legendre(d->m, d->gl_node, d->gl_w, err);
    if (st != GP_OK) {
        free_state(d);
        free(errs);
        free(status);
        return st;
    }
#pragma omp parallel for schedule(dynamic)
    for (int iv = 0; iv < g->nv; iv++) {
        status[iv] = build_line(s, g->v[iv], &d->line[iv], &errs[iv]);
        /* the literal form's absorbed fractions (the normalised items write their own) */
        if (status[iv] == GP_OK && s->absorbed && s->absorb_wall && !s->normalize)
            status[iv] = literal_absorbed_line(s, d, iv, &errs[iv]);
    }
    for (int iv = 0; iv < g->nv && st == GP_OK; iv++)
        if (status[iv] != GP_OK) {
            st = status[iv];
            if (err)
                *err = errs[iv];
        }
    free(errs);
    free(status);
    if (st != GP_OK) {
        free_state(d);
        return st;
    }
    *state = d;
    return GP_OK;
}

static long deg_items(const gp_source_step *s, const void *state) {
    (void)state;
    if (s->normalize)
        return gp_deg_normalized_items(s);
    return (long)s->grid->nv * s->grid->nx;
}

/* mu and d mu / d y1 at y, differences kept inside [lo, hi] (one behaviour). */
static gp_status map_with_slope(const gp_source_step *s, const gp_deg_state *d, double y, double v,
                                double lo, double hi, double mu[2], double dmu[2], gp_error *err) {
    double h = d->delta;
    if (hi - lo < 4.0 * h)
        h = 0.25 * (hi - lo);
    double c1, c2, p1, p2, q1, q2;
    gp_status st = gp_deg_step_map(s, y, v, &c1, &c2, NULL, err);
    if (st != GP_OK)
        return st;
    mu[0] = c1;
    mu[1] = c2;
    if (!(h > 0.0)) { /* a piece of zero width: no slope to speak of */
        dmu[0] = dmu[1] = 0.0;
        return GP_OK;
    }
    if (y - h >= lo && y + h <= hi) {
        if ((st = gp_deg_step_map(s, y + h, v, &p1, &p2, NULL, err)) != GP_OK ||
            (st = gp_deg_step_map(s, y - h, v, &q1, &q2, NULL, err)) != GP_OK)
            return st;
        dmu[0] = (p1 - q1) / (2.0 * h);
        dmu[1] = (p2 - q2) / (2.0 * h);
    } else {
        double sgn = (y + 2.0 * h <= hi) ? 1.0 : -1.0; /* one-sided, second order */
        if ((st = gp_deg_step_map(s, y + sgn * h, v, &p1, &p2, NULL, err)) != GP_OK ||
            (st = gp_deg_step_map(s, y + 2.0 * sgn * h, v, &q1, &q2, NULL, err)) != GP_OK)
            return st;
        dmu[0] = sgn * (-3.0 * c1 + 4.0 * p1 - q1) / (2.0 * h);
        dmu[1] = sgn * (-3.0 * c2 + 4.0 * p2 - q2) / (2.0 * h);
    }
    return GP_OK;
}

/* The root of mu1(., v) = x1 bracketed by nodes A, B (one behaviour): Newton safeguarded
 * by the bracket. Writes the root, mu2 there and d mu1 / d y1. */
static gp_status find_root(const gp_source_step *s, const gp_deg_state *d, const gp_deg_node *A,
                           const gp_deg_node *B, double v, double x1, double *root, double *mu2,
                           double *slope, gp_error *err) {
    double a = A->y, fa = A->mu1 - x1, b = B->y, fb = B->mu1 - x1;
    double lo = A->piece_lo, hi = A->piece_hi;
    double y = fa == fb ? 0.5 * (a + b) : a + (b - a) * fa / (fa - fb);
    if (!(y >= a && y <= b))
        y = 0.5 * (a + b);
    double mu[2], dmu[2];
    for (int it = 0; it < NEWTON_MAX_ITER; it++) {
        gp_status st = map_with_slope(s, d, y, v, lo, hi, mu, dmu, err);
        if (st != GP_OK)
            return st;
        double f = mu[0] - x1;
        if ((f < 0.0) == (fa < 0.0)) {
            a = y;
            fa = f;
        } else {
            b = y;
            fb = f;
        }
        double next = dmu[0] != 0.0 ? y - f / dmu[0] : NAN;
        if (!(next >= a && next <= b) && !(next <= a && next >= b))
            next = fa == fb ? 0.5 * (a + b) : a + (b - a) * fa / (fa - fb);
        if (f == 0.0 || fabs(next - y) <= d->tol) {
            *root = next;
            *mu2 = mu[1] + dmu[1] * (next - y);
            *slope = dmu[0];
            return GP_OK;
        }
        y = next;
    }
    /* no convergence within the iterations: the last iterate, as accurate as the flow allows */
    *root = y;
    *mu2 = mu[1];
    *slope = dmu[0];
    return GP_OK;
}

/* Lagrange weights ell[a] of the k points of the cell holding y1 on a line; returns the cell. */
static int cell_lagrange(const gp_grid *g, double y1, double *ell) {
    return gp_grid_axis_cell(g, y1, g->x_lo, g->hx, g->cells_x, ell);
}

/* A start point y1 on line iv whose step ends at x1 = x_ix: mu2 its end speed, slope
 * d mu1 / d y1 there, b what its step did. */
typedef struct deg_root {
    double y1, mu2, slope;
    gp_deg_behaviour b;
} deg_root;

typedef gp_status (*deg_root_fn)(const gp_source_step *s, const gp_deg_state *d, int iv, int ix,
                                 const deg_root *r, void *ctx, gp_error *err);

/* Every root of mu1(., v_iv) = x_ix between samples of one behaviour (with impacted set: only
 * those whose steps impact), in the order of the samples, with a finite nonzero slope and a
 * finite end speed, handed to fn. */
static gp_status for_each_root(const gp_source_step *s, const gp_deg_state *d, int iv, int ix,
                               int impacted, deg_root_fn fn, void *ctx, gp_error *err) {
    const gp_deg_line *L = &d->line[iv];
    double v = s->grid->v[iv], x1 = s->grid->x[ix];
    for (int i = 0; i + 1 < L->n; i++) {
        const gp_deg_node *A = &L->node[i], *B = &L->node[i + 1];
        deg_root r = {.b = A->b};
        if (!gp_deg_same_behaviour(r.b, B->b) ||
            (impacted && r.b.stuck == GP_FREE && r.b.impacts == 0 && r.b.stick_events == 0))
            continue;
        double fa = A->mu1 - x1, fb = B->mu1 - x1;
        if (!((fa <= 0.0 && fb > 0.0) || (fa >= 0.0 && fb < 0.0)))
            continue;
        gp_status st = find_root(s, d, A, B, v, x1, &r.y1, &r.mu2, &r.slope, err);
        if (st != GP_OK)
            return st;
        if (!(fabs(r.slope) > 0.0) || !isfinite(r.slope) || !isfinite(r.mu2))
            continue;
        if ((st = fn(s, d, iv, ix, &r, ctx, err)) != GP_OK)
            return st;
    }
    return GP_OK;
}

/* The target speeds of the Gaussian N(mu2, sigma^2) cut at reach: v points jv in [*lo, *hi). */
static void speed_window(const gp_grid *g, double mu2, double reach, int *lo, int *hi) {
    int jv = 0;
    while (jv < g->nv && g->v[jv] - mu2 < -reach)
        jv++;
    *lo = jv;
    while (jv < g->nv && !(g->v[jv] - mu2 > reach))
        jv++;
    *hi = jv;
}

/* One root of the literal form's absorbed fractions (s->absorbed): for a root that deg_item
 * leaves out as absorbed, the column mass its entries would have carried in the box,
 * sum_jv wx_ix wv_jv W / (wx_source wv_iv), added to its k source points. */
static gp_status absorbed_root(const gp_source_step *s, const gp_deg_state *d, int iv, int ix,
                               const deg_root *r, void *ctx, gp_error *err) {
    (void)ctx, (void)err;
    const gp_grid *g = s->grid;
    if (!gp_deg_absorbed(s, r->y1, r->b))
        return GP_OK;
    double ell[GP_GL_MAX];
    int c = cell_lagrange(g, r->y1, ell);
    double base = g->wv[iv] / (fabs(r->slope) * sqrt_two_pi * d->sigma);
    double carried = 0.0;
    int lo, hi;
    speed_window(g, r->mu2, s->truncation * d->sigma, &lo, &hi);
    for (int jv = lo; jv < hi; jv++) {
        double z = (g->v[jv] - r->mu2) / d->sigma;
        carried += g->wx[ix] * g->wv[jv] * base * exp(-0.5 * z * z);
    }
    for (int a = 0; a < g->k; a++)
        s->absorbed[gp_grid_index(g, c * g->k + a, iv)] +=
            carried * ell[a] / (g->wx[c * g->k + a] * g->wv[iv]);
    return GP_OK;
}

/* The literal form's absorbed fractions on line iv. Lines are independent (their source
 * points are their own), the targets taken in a fixed order. */
static gp_status literal_absorbed_line(const gp_source_step *s, const gp_deg_state *d, int iv,
                                       gp_error *err) {
    for (int ix = 0; ix < s->grid->nx; ix++) {
        gp_status st = for_each_root(s, d, iv, ix, 1, absorbed_root, NULL, err);
        if (st != GP_OK)
            return st;
    }
    return GP_OK;
}

/* One root of the literal form's item: its entries W[(ix, jv)][(c k + a, iv)] (unless the
 * step impacted the absorbing wall: absorbed, left out). */
static gp_status literal_root(const gp_source_step *s, const gp_deg_state *d, int iv, int ix,
                              const deg_root *r, void *sink_ctx, gp_error *err) {
    gp_op_sink *sink = sink_ctx;
    const gp_grid *g = s->grid;
    int k = g->k;
    if (gp_deg_absorbed(s, r->y1, r->b)) /* impacted the absorbing wall: absorbed */
        return GP_OK;
    /* Lagrange weights of the cell's k points on this line at y1 */
    double ell[GP_GL_MAX];
    int c = cell_lagrange(g, r->y1, ell);
    /* the Gaussian in x2 at the target points of column ix */
    double base = g->wv[iv] / (fabs(r->slope) * sqrt_two_pi * d->sigma);
    int lo, hi;
    speed_window(g, r->mu2, s->truncation * d->sigma, &lo, &hi);
    for (int jv = lo; jv < hi; jv++) {
        double z = (g->v[jv] - r->mu2) / d->sigma;
        double w = base * exp(-0.5 * z * z);
        int target = gp_grid_index(g, ix, jv);
        for (int a = 0; a < k; a++) {
            if (ell[a] == 0.0)
                continue;
            gp_status st = gp_op_add(sink, target, gp_grid_index(g, c * k + a, iv), w * ell[a]);
            if (st != GP_OK)
                return gp_error_set(err, st,
                                    "degenerate transition: cannot store an entry "
                                    "(target %d, source %d, weight %g)",
                                    target, gp_grid_index(g, c * k + a, iv), w * ell[a]);
        }
    }
    return GP_OK;
}

static gp_status deg_item(const gp_source_step *s, const void *state, long item, gp_op_sink *sink,
                          gp_error *err) {
    const gp_deg_state *d = state;
    if (s->normalize)
        return gp_deg_normalized_item(s, d, item, sink, err);
    const gp_grid *g = s->grid;
    return for_each_root(s, d, (int)(item / g->nx), (int)(item % g->nx), 0, literal_root, sink,
                         err);
}

/* Resources (gp_pi_estimate): row i meets the 2 r sigma_v / hv + 1 source lines within
 * r sigma_v of it, with k x k Lagrange entries on each (the k points of the target's and of
 * the root's cell). */
static double deg_row_entries(const gp_pi_problem *pb, const gp_pi_opts *o, double hx,
                              double hv) {
    (void)hx;
    int k = pb->points;
    double r = o->truncation, sv = sqrt(pb->D * o->dt);
    return (double)k * k * (2.0 * r * sv / hv + 1.0);
}

const gp_source_scheme gp_source_scheme_degenerate = {
    .info = {.name = "degenerate",
             .summary = "rattle model: delta in x, Gaussian in v (MODELS.md 3.3)",
             .models = 1u << GP_MODEL_RATTLE,
             .normalize_default = 1,
             .first_impact = 1},
    .prepare = deg_prepare,
    .n_items = deg_items,
    .item = deg_item,
    .release = free_state,
    .row_entries = deg_row_entries,
};
