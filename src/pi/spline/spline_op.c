/* Step operators of the spline scheme (spline.h): the Strang-split backward path
 * integration of Naess & Moe (2000), built once per phase as a sparse matrix from
 * B-spline coefficients to node values, and applied as prefilter + sparse product.
 *
 * Row of node X: Y = Phi(tb -> tm)(X) with Jacobian J_a; for each Gauss–Hermite node z_j,
 * Z_j = Y + (0, sigma z_j) (sigma^2 = D dt), S_j = Phi(tm -> t0)(Z_j) with Jacobian J_b;
 * S_j inside the box adds g_j J_a J_b B_ax(S_j.x) B_av(S_j.v) to the entries of the
 * (k+1) x (k+1) coefficients (ax, av) around S_j. Duplicate entries of a row are summed in
 * a dense patch over the row's bounding box of coefficients, in the fixed order of j, and
 * emitted in ascending column order; rows are built in fixed blocks that are concatenated
 * in block order, so the operator is bit-identical for any number of threads.
 *
 * Jacobians. Liouville: the drift (v, a) has divergence -damping everywhere (MODELS.md §2), so a
 * smooth backward map over a time tau has det exp(damping * tau); an impact v+ = -s v-
 * has saltation determinant s^2 (di Bernardo et al. 2008), so each impact crossed
 * backwards multiplies by 1/s^2; contact and stiffness switches are continuous in the
 * state and leave the determinant alone. Differences: central differences of the map
 * (one-sided at the walls of the rattle gap).
 *
 * The rattle model's sticking (docs/SPLINE.md): a backward map with no unique past (the
 * flow reports GP_ERR_UNSUPPORTED: a wall reached at rest) or, for s < 1, crossing more
 * than one impact in a half step (sub-grid chatter, whose forward flow sticks) does not
 * come from the represented density. Such a pair (node, z_j) contributes nothing and is
 * counted as dropped: the mass that sticks leaves the density. Such a node (on a wall at
 * v ~ 0) gets the limit from the gap (s = 1) or the mean of its neighbours along the wall
 * (s < 1, where the density jumps at v = 0); see row_contribs. With opts.rest_mean (the
 * default) the node at rest on a wall that the force does not press takes that mean too
 * (wall_rest_node). For s < 1
 * the slow wall nodes of a pressed wall read the end cell's integral instead of the point value
 * (wall_row).
 *
 * First passage (opts.absorb, an open half-plane in x): the path of a pair, S_j at t0
 * flowing to Z_j at tm, the kick to Y, Y flowing to X at tb, is absorbed if it is in the
 * region at any time of the step, and then contributes 0 (the density of the survivors is
 * carried only along paths that never entered). x is C^1 along each of the two flows
 * (dx/dt = v), so the check is the end points of each sub-path and the extremum of its
 * cubic Hermite interpolant in time through the end points' x and v (error O(dt^4) in x;
 * it catches an excursion that turns within the sub-path). A node inside the region gets
 * an empty row. Without impacts only: a rattle sub-path with an impact has a velocity jump
 * and is checked at its end points alone. Rattle model with the region beyond a wall
 * (x < -1 or x > 1: the first impact on that wall, gp_absorb_wall): a pair is absorbed when
 * one of its two backward sub-paths crosses an impact on that wall. */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/reliability.h"
#include "pi/spline/spline_hermite.h"
#include "pi/spline/spline_impl.h"

#define K1 (GP_BSPLINE_MAX_DEGREE + 1)
#define ROWS_PER_BLOCK 32
#define PATCH_MAX 65536 /* largest dense patch (coefficients) of one row */

int gp_spline_hermite_auto(const gp_spline *s, double dt) {
    return gp_spline_hermite_nodes(&s->model, s->D, dt, s->bv.h); /* spline_hermite.c */
}

/* What the row builder needs, read-only. */
typedef struct step_ctx {
    const gp_spline *s;
    double t0, tm, tb; /* start, middle and end of the step */
    double sigma;      /* sqrt(D dt) */
    int nh;
    double z[GP_HERMITE_MAX], g[GP_HERMITE_MAX];
    int absorb;        /* opts.absorb active */
    double sign, level; /* the region is sign * (x - level) > 0 */
    double node_tol;   /* a node is inside when sign * (x - level) > node_tol (as gp_pi_absorb) */
    int wall;          /* rattle, the region beyond a wall (gp_absorb_wall): -1 or +1, a path
                          is absorbed at its first impact on that wall; 0 otherwise */
    double contact_v;  /* piecewise: the contact rows are the contact nodes with |v| <= this
                          (contact_row); 0: none */
} step_ctx;

/* Whether the sub-path x(0) = x0, x'(0) = v0, x(tau) = x1, x'(tau) = v1 (forward time) is in
 * the region at an end point or, by its cubic Hermite interpolant (with `turns`), inside. */
static int meets_region(const step_ctx *c, double x0, double v0, double x1, double v1,
                        double tau, int turns) {
    if (c->wall)
        return 0; /* no path is beyond a wall: the impacts decide (hits_wall) */
    double y0 = c->sign * (x0 - c->level), y1 = c->sign * (x1 - c->level);
    if (y0 > 0.0 || y1 > 0.0)
        return 1;
    if (!turns)
        return 0;
    /* y(s) = y0 + a s + (3 d - 2 a - b) s^2 + (a + b - 2 d) s^3 on s in [0, 1] */
    double a = c->sign * v0 * tau, b = c->sign * v1 * tau, d = y1 - y0;
    if (!(a > 0.0) && !(b < 0.0))
        return 0; /* y' <= 0 at the start and >= 0 at the end: the quadratic y' changes sign
                     once at most, an interior minimum only */
    double q2 = 3.0 * (a + b - 2.0 * d), q1 = 2.0 * (3.0 * d - 2.0 * a - b), q0 = a;
    double roots[2];
    int nr = 0;
    if (fabs(q2) < 1e-14 * (fabs(q1) + fabs(q0))) {
        if (q1 != 0.0)
            roots[nr++] = -q0 / q1;
    } else {
        double disc = q1 * q1 - 4.0 * q2 * q0;
        if (disc >= 0.0) {
            double r = -0.5 * (q1 + (q1 >= 0.0 ? 1.0 : -1.0) * sqrt(disc));
            if (r != 0.0) {
                roots[nr++] = r / q2;
                roots[nr++] = q0 / r;
            } else
                roots[nr++] = 0.0;
        }
    }
    for (int k = 0; k < nr; k++) {
        double t = roots[k];
        if (t > 0.0 && t < 1.0 &&
            y0 + t * (a + t * ((3.0 * d - 2.0 * a - b) + t * (a + b - 2.0 * d))) > 0.0)
            return 1;
    }
    return 0;
}

/* Rattle, first impact on a wall (c->wall): whether a sub-path with `impacts` impacts from
 * x0 to x1 hit the absorbing wall. A sub-path lasts half a step, over which |v| dt / 2 is far
 * below the gap 2 (C4: 0.05 at T/100), so its impacts are on the wall next to its ends, the
 * one on the side of x0 + x1. */
static int hits_wall(const step_ctx *c, double x0, double x1, int impacts) {
    return c->wall && impacts > 0 && (c->wall > 0 ? x0 + x1 > 0.0 : x0 + x1 < 0.0);
}

/* Backward flow of a free state from ta to tb < ta: final state and number of impacts. */
static gp_status flow_back(const gp_spline *s, double ta, double tb, double x, double v,
                           double out[2], int *impacts, gp_error *err) {
    gp_state st = {x, v, GP_FREE};
    gp_flow_record rec;
    gp_status r = gp_model_flow(&s->model, &s->opts.flow, ta, tb, &st, &rec, err);
    out[0] = st.x;
    out[1] = st.v;
    if (impacts)
        *impacts = rec.impacts;
    return r;
}

/* Map and its Jacobian determinant |det D Phi(ta -> tb)| at (x, v). */
static gp_status map_jac(const gp_spline *s, double ta, double tb, double x, double v,
                         double out[2], double *jac, int *n_impacts, gp_error *err) {
    int impacts = 0;
    gp_status r = flow_back(s, ta, tb, x, v, out, &impacts, err);
    *n_impacts = impacts;
    if (r != GP_OK)
        return r;
    if (s->opts.jacobian == GP_SPLINE_LIOUVILLE) {
        double j = exp(s->damping * (ta - tb));
        if (impacts > 0)
            j *= pow(s->model.restitution, -2.0 * impacts);
        *jac = j;
        return GP_OK;
    }
    double dx = s->opts.fd_step * s->bx.h, dv = s->opts.fd_step * s->bv.h;
    double col[2][2]; /* col[0] = d/dx, col[1] = d/dv */
    for (int a = 0; a < 2; a++) {
        double hp = a == 0 ? dx : dv;
        double xp = x + (a == 0 ? hp : 0), vp = v + (a == 1 ? hp : 0);
        double xm = x - (a == 0 ? hp : 0), vm = v - (a == 1 ? hp : 0);
        double fp[2] = {out[0], out[1]}, fm[2] = {out[0], out[1]};
        double span = 2.0 * hp;
        if (s->model.type == GP_MODEL_RATTLE && a == 0 && xp > 1.0) { /* one-sided at walls */
            xp = x;
            span = hp;
        } else if ((r = flow_back(s, ta, tb, xp, vp, fp, NULL, err)) != GP_OK)
            return r;
        if (s->model.type == GP_MODEL_RATTLE && a == 0 && xm < -1.0) {
            xm = x;
            span = hp;
            fm[0] = out[0];
            fm[1] = out[1];
        } else if ((r = flow_back(s, ta, tb, xm, vm, fm, NULL, err)) != GP_OK)
            return r;
        col[a][0] = (fp[0] - fm[0]) / span;
        col[a][1] = (fp[1] - fm[1]) / span;
    }
    *jac = fabs(col[0][0] * col[1][1] - col[1][0] * col[0][1]);
    return GP_OK;
}

/* One contribution to a row: coefficient corner (ax, av), basis weights and a factor. */
typedef struct contrib {
    int ax, av;
    double wx[K1], wv[K1];
    double f;
} contrib;

/* Points whose pairs one row may combine: a node, two for a singular node, or a pressed
 * wall node's end-cell quadrature and the other nodes of its end-cell integral (wall_row). */
#define ROW_POINTS_WALL (2 + GP_SPLINE_WALL_POINTS + GP_SPLINE_WALL_NODES)
#define ROW_POINTS_CONTACT (GP_SPLINE_CONTACT_POINTS + GP_SPLINE_CONTACT_NODES)
#define ROW_POINTS (ROW_POINTS_WALL > ROW_POINTS_CONTACT ? ROW_POINTS_WALL : ROW_POINTS_CONTACT)
#define ROW_PAIRS (ROW_POINTS * GP_HERMITE_MAX)

/* Per-thread scratch. */
typedef struct scratch {
    contrib *c;               /* ROW_PAIRS: the row's contributions */
    struct gp_spline_tail *t; /* ROW_PAIRS: the row's pairs starting outside (tail) */
    int nt;
    contrib *a; /* ROW_PAIRS: the row's absorbed pairs starting in the box */
    int na;
    double *patch; /* PATCH_MAX */
    struct ent {
        int col, seq;
        double val;
    } *list; /* GP_HERMITE_MAX * K1 * K1 */
} scratch;

/* Entries of one block of rows (concatenated in block order afterwards). */
typedef struct block {
    long count, cap;
    int *col;
    double *val;
    int rows[ROWS_PER_BLOCK]; /* entries per row */
    /* the same entries as runs of consecutive columns (the product's layout, spline.h) */
    long n_runs, cap_runs;
    int *run_col;
    unsigned char *run_len;
    int last_col, run_open;        /* the row's last column; 0 at the start of a row */
    int row_runs[ROWS_PER_BLOCK];  /* runs per row */
    int tails[ROWS_PER_BLOCK]; /* tail pairs per row */
    long n_tail, cap_tail;
    struct gp_spline_tail *tail;
    long outside, dropped, absorbed;
    long n_abs, cap_abs; /* absorbed pairs of the block's rows, weighted by the node weight */
    contrib *abs;
    gp_status st;
    gp_error err;
} block;

static int push(block *b, int col, double val) {
    if (b->count == b->cap) {
        long cap = b->cap ? 2 * b->cap : 1024;
        int *c = realloc(b->col, (size_t)cap * sizeof *c);
        if (!c)
            return 0;
        b->col = c;
        double *v = realloc(b->val, (size_t)cap * sizeof *v);
        if (!v)
            return 0;
        b->val = v;
        b->cap = cap;
    }
    b->col[b->count] = col;
    b->val[b->count] = val;
    b->count++;
    if (b->run_open && col == b->last_col + 1 &&
        b->run_len[b->n_runs - 1] < GP_SPLINE_RUN_MAX) {
        b->run_len[b->n_runs - 1]++;
    } else {
        if (b->n_runs == b->cap_runs) {
            long cap = b->cap_runs ? 2 * b->cap_runs : 256;
            int *rc = realloc(b->run_col, (size_t)cap * sizeof *rc);
            if (!rc)
                return 0;
            b->run_col = rc;
            unsigned char *rl = realloc(b->run_len, (size_t)cap);
            if (!rl)
                return 0;
            b->run_len = rl;
            b->cap_runs = cap;
        }
        b->run_col[b->n_runs] = col;
        b->run_len[b->n_runs] = 1;
        b->n_runs++;
        b->run_open = 1;
    }
    b->last_col = col;
    return 1;
}

static int push_tail(block *b, const struct gp_spline_tail *t) {
    if (b->n_tail == b->cap_tail) {
        long cap = b->cap_tail ? 2 * b->cap_tail : 64;
        struct gp_spline_tail *n = realloc(b->tail, (size_t)cap * sizeof *n);
        if (!n)
            return 0;
        b->tail = n;
        b->cap_tail = cap;
    }
    b->tail[b->n_tail++] = *t;
    return 1;
}

static int cmp_ent(const void *pa, const void *pb) {
    const struct ent *a = pa, *b = pb;
    if (a->col != b->col)
        return a->col < b->col ? -1 : 1;
    return (a->seq > b->seq) - (a->seq < b->seq);
}

/* Merge the contributions of one row and append its entries to b; returns the count or
 * -1 when out of memory. */
static long emit_row(const gp_spline *s, scratch *w, int nc, block *b) {
    b->run_open = 0; /* a row's first entry starts a run */
    if (nc == 0)
        return 0;
    int kx = s->kx, kv = s->kv, mx = s->mx;
    int ax0 = w->c[0].ax, ax1 = ax0, av0 = w->c[0].av, av1 = av0;
    for (int j = 1; j < nc; j++) {
        ax0 = w->c[j].ax < ax0 ? w->c[j].ax : ax0;
        ax1 = w->c[j].ax > ax1 ? w->c[j].ax : ax1;
        av0 = w->c[j].av < av0 ? w->c[j].av : av0;
        av1 = w->c[j].av > av1 ? w->c[j].av : av1;
    }
    int px = ax1 - ax0 + kx + 1, pv = av1 - av0 + kv + 1;
    long before = b->count;
    if ((long)px * pv <= PATCH_MAX) {
        double *patch = w->patch;
        memset(patch, 0, (size_t)px * (size_t)pv * sizeof *patch);
        for (int j = 0; j < nc; j++) {
            const contrib *c = &w->c[j];
            for (int r = 0; r <= kv; r++) {
                double fr = c->f * c->wv[r];
                double *row = patch + (long)(c->av - av0 + r) * px + (c->ax - ax0);
                for (int q = 0; q <= kx; q++)
                    row[q] += fr * c->wx[q];
            }
        }
        for (int r = 0; r < pv; r++)
            for (int q = 0; q < px; q++) {
                double val = patch[(long)r * px + q];
                if (val != 0.0 && !push(b, (av0 + r) * mx + ax0 + q, val))
                    return -1;
            }
    } else { /* a row spread far apart (rare): sort the entries, summing in order */
        int ne = 0;
        for (int j = 0; j < nc; j++) {
            const contrib *c = &w->c[j];
            for (int r = 0; r <= kv; r++)
                for (int q = 0; q <= kx; q++) {
                    w->list[ne].col = (c->av + r) * mx + c->ax + q;
                    w->list[ne].seq = ne;
                    w->list[ne].val = c->f * c->wv[r] * c->wx[q];
                    ne++;
                }
        }
        qsort(w->list, (size_t)ne, sizeof *w->list, cmp_ent);
        for (int e = 0; e < ne;) {
            int col = w->list[e].col;
            double val = 0.0;
            for (; e < ne && w->list[e].col == col; e++)
                val += w->list[e].val;
            if (val != 0.0 && !push(b, col, val))
                return -1;
        }
    }
    return b->count - before;
}

/* A backward map of the rattle model with s < 1 that crosses more than one impact within
 * a half step runs through the chatter region next to a wall, whose forward flow sticks
 * (sub-grid: the speeds are below a dt / 4): its density is not represented. */
static int chatters(const gp_spline *s, int impacts) {
    return s->model.type == GP_MODEL_RATTLE && s->model.restitution < 1.0 && impacts > 1;
}

/* GP_SPLINE_OUTSIDE_TAIL: a start point inside the box but within TAIL_ZONE node spacings
 * of an edge, where the not-a-knot spline of a steeply decaying density is least accurate,
 * takes the tail continuation of that edge (spline_apply.c) instead of the spline: t gets
 * the point's projection on the nearest edge and its signed offset from it. */
#define TAIL_ZONE 2.0
static int end_zone(const gp_spline *s, const double sj[2], struct gp_spline_tail *t) {
    const gp_spline_box *B = &s->box;
    double d[4] = {(sj[0] - B->x_lo) / s->bx.h, (B->x_hi - sj[0]) / s->bx.h,
                   (sj[1] - B->v_lo) / s->bv.h, (B->v_hi - sj[1]) / s->bv.h};
    int e = 0;
    for (int k = 1; k < 4; k++)
        if (d[k] < d[e])
            e = k;
    if (!(d[e] < TAIL_ZONE) || s->model.type == GP_MODEL_RATTLE)
        return 0;
    t->x = sj[0];
    t->v = sj[1];
    t->dx = t->dv = 0.0;
    if (e < 2) {
        t->x = e == 0 ? B->x_lo : B->x_hi;
        t->dx = sj[0] - t->x;
    } else {
        t->v = e == 2 ? B->v_lo : B->v_hi;
        t->dv = sj[1] - t->v;
    }
    return t->dx != 0.0 || t->dv != 0.0;
}

/* Append the contributions of the point (x, v), scaled by `weight`, to w->c / w->t.
 * *singular is set (and nothing appended) when the point's first backward map has no
 * unique past or runs through the chatter region. */
static gp_status point_contribs(const step_ctx *c, double x, double v, double weight,
                                scratch *w, int *nc, long *outside, long *dropped,
                                long *absorbed, int *singular, gp_error *err) {
    const gp_spline *s = c->s;
    const gp_spline_box *B = &s->box;
    double y[2], ja;
    int impacts = 0;
    *singular = 0;
    gp_status st = map_jac(s, c->tb, c->tm, x, v, y, &ja, &impacts, err);
    if (st == GP_ERR_UNSUPPORTED || (st == GP_OK && chatters(s, impacts))) {
        *singular = 1;
        return GP_OK;
    }
    if (st != GP_OK)
        return gp_error_prefix(err, "spline scheme: node (%.10g, %.10g), t = %.10g -> %.10g", x,
                               v, c->tb, c->tm);
    /* every path through Y was in the region after the kick (or the node is inside it) */
    int dead = c->absorb && (c->sign * (x - c->level) > c->node_tol ||
                             meets_region(c, y[0], y[1], x, v, c->tb - c->tm, impacts == 0) ||
                             hits_wall(c, y[0], x, impacts));
    for (int j = 0; j < c->nh; j++) {
        double z[2] = {y[0], y[1] + c->sigma * c->z[j]}, sj[2], jb;
        st = map_jac(s, c->tm, c->t0, z[0], z[1], sj, &jb, &impacts, err);
        if (st == GP_ERR_UNSUPPORTED || (st == GP_OK && chatters(s, impacts))) {
            (*dropped)++;
            continue;
        }
        if (st != GP_OK)
            return gp_error_prefix(err,
                                   "spline scheme: node (%.10g, %.10g), Hermite node %d, "
                                   "t = %.10g -> %.10g",
                                   x, v, j, c->tm, c->t0);
        if (dead ||
            (c->absorb && (meets_region(c, sj[0], sj[1], z[0], z[1], c->tm - c->t0, impacts == 0) ||
                           hits_wall(c, sj[0], z[0], impacts)))) {
            /* absorbed in the step: its mass is recorded if it started in the box (a start
             * inside the region carries the continued density there, whose mass the caller
             * takes off: spline_method.c) */
            (*absorbed)++;
            contrib *ca = &w->a[w->na];
            ca->ax = gp_bspline_basis(&s->bx, sj[0], ca->wx);
            ca->av = gp_bspline_basis(&s->bv, sj[1], ca->wv);
            if (ca->ax >= 0 && ca->av >= 0) {
                ca->f = weight * ja * c->g[j] * jb;
                w->na++;
            }
            continue;
        }
        contrib *ct = &w->c[*nc];
        ct->ax = gp_bspline_basis(&s->bx, sj[0], ct->wx);
        ct->av = gp_bspline_basis(&s->bv, sj[1], ct->wv);
        if (ct->ax < 0 || ct->av < 0) {
            (*outside)++;
            if (s->opts.outside == GP_SPLINE_OUTSIDE_TAIL) {
                struct gp_spline_tail *t = &w->t[w->nt++];
                t->x = sj[0] < B->x_lo ? B->x_lo : sj[0] > B->x_hi ? B->x_hi : sj[0];
                t->v = sj[1] < B->v_lo ? B->v_lo : sj[1] > B->v_hi ? B->v_hi : sj[1];
                t->dx = sj[0] - t->x;
                t->dv = sj[1] - t->v;
                t->f = weight * ja * c->g[j] * jb;
            }
            continue;
        }
        if (s->opts.outside == GP_SPLINE_OUTSIDE_TAIL && end_zone(s, sj, &w->t[w->nt])) {
            w->t[w->nt++].f = weight * ja * c->g[j] * jb; /* continued from the edge */
            continue;
        }
        ct->f = weight * ja * c->g[j] * jb;
        (*nc)++;
    }
    return GP_OK;
}

/* Pressed walls (rattle, s < 1; docs/SPLINE.md, "Pressed walls"). A wall node (on wall w, at
 * speed v) where the force a presses on w and the bounce of the node's energy stays inside
 * the end cell, v^2 < 2 |a| h_x: the density of the slow particles bouncing on the wall peaks
 * there like 1/E (E = v^2/2 + |a| d at a distance d from the wall), on a scale far below the
 * cell, and the node's point value, spread by the spline over the cell, makes probability.
 * Its row is set instead so that the spline's integral over the end cell along x at v,
 * sum_k om_k p_k (om_k = gp_spline.wall_om), equals that of the transported density f:
 *     p_0 = (int_cell f(x, v) dx - sum_{k >= 1} om_k f(x_k, v)) / om_0,
 * the integral by Gauss–Legendre on pieces graded geometrically towards the wall. A
 * quadrature point without a unique past (sticking) contributes nothing and is counted as
 * dropped, as a node would be. */
static int pressed_wall_node(const step_ctx *c, int i) {
    const gp_spline *s = c->s;
    int ix = i % s->nx;
    if (s->wall_k == 0 || !(s->model.restitution < 1.0) || (ix != 0 && ix != s->nx - 1))
        return 0;
    double x = s->x[i], v = s->v[i];
    if (!(fabs(fabs(x) - 1.0) < GP_SPLINE_ON_WALL))
        return 0; /* a box edge inside the gap, not a wall */
    double a = gp_model_accel(&s->model, c->tb, x, 0.0);
    int pressed = x < 0.0 ? a < 0.0 : a > 0.0;
    return pressed && v * v < 2.0 * fabs(a) * s->bx.h;
}

/* One term of an integral row (wall_row, contact_row): the pairs of point (x, v) with
 * weight wgt; a point without a unique past contributes nothing and its pairs are counted
 * as dropped. */
static gp_status row_term(const step_ctx *c, double x, double v, double wgt, scratch *w,
                          int *nc, long *outside, long *dropped, long *absorbed, gp_error *err) {
    int singular;
    gp_status st = point_contribs(c, x, v, wgt, w, nc, outside, dropped, absorbed, &singular,
                                  err);
    if (st == GP_OK && singular)
        *dropped += c->nh;
    return st;
}

static gp_status wall_row(const step_ctx *c, int i, scratch *w, int *nc, long *outside,
                          long *dropped, long *absorbed, gp_error *err) {
    const gp_spline *s = c->s;
    int ix = i % s->nx, iv = i / s->nx;
    double dir = ix == 0 ? 1.0 : -1.0, x = s->x[i], v = s->v[i];
    double inv = 1.0 / s->wall_om[0];
    gp_status st = GP_OK;
    for (int q = 0; st == GP_OK && q < GP_SPLINE_WALL_POINTS; q++)
        st = row_term(c, x + dir * s->wall_qd[q], v, s->wall_qw[q] * inv, w, nc, outside,
                      dropped, absorbed, err);
    for (int k = 1; st == GP_OK && k < s->wall_k; k++) {
        int j = iv * s->nx + (ix == 0 ? k : s->nx - 1 - k);
        st = row_term(c, s->x[j], v, -s->wall_om[k] * inv, w, nc, outside, dropped, absorbed,
                      err);
    }
    return st;
}

/* Contact lines of the piecewise model (docs/SPLINE.md, "Contact lines"). Where the backward
 * paths of a step turn at a contact line |x| = 1 (slow speeds), the flow grazes the line:
 * the restoring force has a kink there, and the transported density a sub-cell singularity
 * at the grazing points whose point values, interpolated, do not carry its mass (the spline
 * rings over several cells). The node nearest the line at such a speed, |v| <= c->contact_v,
 * gets the row that makes the integral along x at its v of phi times the spline equal that of
 * phi times the transported density f, phi the taper of gp_spline (1 near the node, a smooth
 * step to 0 over many cells):
 *     p_c = (int phi(x) f(x, v) dx - sum_{k != c} w_k phi_k f(x_k, v)) / w_c,
 * w_k the node weights along x, the integral by Gauss–Legendre per cell (gp_spline.contact_qx,
 * contact_qw; w_k phi_k is contact_om). The row's mass is int phi f + sum_k w_k (1 - phi_k) f_k:
 * exact where phi = 1, the point rows' spline quadrature where phi = 0, and in between the
 * spline quadrature of phi f, accurate because phi varies slowly on the grid (a cut window
 * put the cut of any sharp feature at its end on the node). Returns the line (0, 1) or -1. */
static int contact_node(const step_ctx *c, int i) {
    const gp_spline *s = c->s;
    if (!(c->contact_v > 0.0) || fabs(s->v[i]) > c->contact_v)
        return -1;
    int ix = i % s->nx;
    for (int l = 0; l < 2; l++)
        if (s->contact_ix[l] == ix)
            return l;
    return -1;
}

static gp_status contact_row(const step_ctx *c, int i, int l, scratch *w, int *nc,
                             long *outside, long *dropped, long *absorbed, gp_error *err) {
    const gp_spline *s = c->s;
    int ix = i % s->nx, iv = i / s->nx;
    double v = s->v[i], inv = 1.0 / s->contact_om[l][ix - s->contact_k0[l]];
    gp_status st = GP_OK;
    for (int q = 0; st == GP_OK && q < s->contact_nq[l]; q++)
        st = row_term(c, s->contact_qx[l][q], v, s->contact_qw[l][q] * inv, w, nc, outside,
                      dropped, absorbed, err);
    for (int k = 0; st == GP_OK && k < s->contact_nk[l]; k++) {
        int j = s->contact_k0[l] + k;
        if (j == ix || s->contact_om[l][k] == 0.0)
            continue;
        st = row_term(c, s->x[iv * s->nx + j], v, -s->contact_om[l][k] * inv, w, nc, outside,
                      dropped, absorbed, err);
    }
    return st;
}

/* The wall node at rest (v = 0 on a wall, s < 1) as the mean of its two neighbours along v on
 * the wall, each a point row: the two one-sided limits of the density, which jumps at v = 0
 * by the impact law (p(w, -s u) = p(w, u) / s^2). *ok = 0 (and the contributions are to be
 * discarded) if the node is at a v edge or a neighbour has no unique past. */
static gp_status wall_mean_row(const step_ctx *c, int i, scratch *w, int *nc, long *outside,
                               long *dropped, long *absorbed, int *ok, gp_error *err) {
    const gp_spline *s = c->s;
    int iv = i / s->nx, ix = i % s->nx, a = 1, b = 1;
    double x = s->x[i];
    gp_status st = GP_OK;
    *ok = 0;
    if (iv == 0 || iv == s->nv - 1)
        return GP_OK;
    st = point_contribs(c, x, s->v[(iv - 1) * s->nx + ix], 0.5, w, nc, outside, dropped,
                        absorbed, &a, err);
    if (st == GP_OK)
        st = point_contribs(c, x, s->v[(iv + 1) * s->nx + ix], 0.5, w, nc, outside, dropped,
                            absorbed, &b, err);
    *ok = st == GP_OK && !a && !b;
    return st;
}

/* The wall node at rest on a wall that the force does not press, with opts.rest_mean (rattle,
 * s < 1; docs/SPLINE.md, "Low restitution"; row_contribs asks after pressed_wall_node,
 * which takes the node at rest of a pressed wall). The node sits on the jump of the wall
 * density at v = 0, and its point value (the jump's middle after the step's noise, about
 * (1 + 1/s^2) / 2 times the incoming limit) is read back by the spline on the incoming side
 * next to v = 0 and returns through the next impact multiplied by 1/s^2: a loop whose gain
 * exceeds 1 for small s or
 * short steps (C4's box at s = 0.5, 40 x 60 cells, T/200: 1.29 per step). The node takes the
 * mean of its neighbours along the wall instead (wall_mean_row), as a pressed node without a
 * past does, which reads the jump from the two sides rather than from itself. The default
 * (opts.rest_mean = 1; 0 restores the point value, unstable at low s or short steps); it
 * moves C4 (s = 0.9) by less than 1% of its L1 distance to Monte Carlo, and at s <= 0.7 the
 * scheme, then stable, loses mass at the pulled wall (docs/SPLINE.md, "Low restitution").
 * Only where a node sits at v = 0 (an even number of v cells on a symmetric box). */
static int wall_rest_node(const step_ctx *c, int i) {
    const gp_spline *s = c->s;
    int ix = i % s->nx;
    if (!s->opts.rest_mean || s->wall_k == 0 || !(s->model.restitution < 1.0) ||
        (ix != 0 && ix != s->nx - 1))
        return 0;
    return fabs(fabs(s->x[i]) - 1.0) < GP_SPLINE_ON_WALL &&
           fabs(s->v[i]) < 1e-9 * s->bv.h;
}

/* The contributions of node i; *nc of them, outside/dropped pair counts updated.
 * A singular node (see point_contribs) occurs on a wall of the rattle model at v ~ 0:
 *  - s = 1: the node is evaluated 1e-3 of a cell inside the gap (the elastic flow has a
 *    regular past there and the density is smooth: the limit from the gap);
 *  - s < 1: the density on the wall jumps at v = 0 (p(w, -s u) = p(w, u) / s^2) and the
 *    flow next to the node sticks; the node takes the mean of its two neighbours along
 *    v on the wall (the two one-sided limits), each evaluated as a regular node.
 * If that fails too, the row is empty and its pairs are counted as dropped. */
static gp_status row_contribs(const step_ctx *c, int i, scratch *w, int *nc, long *outside,
                              long *dropped, long *absorbed, gp_error *err) {
    const gp_spline *s = c->s;
    double x = s->x[i], v = s->v[i];
    int singular;
    *nc = 0;
    w->nt = 0;
    w->na = 0;
    if (pressed_wall_node(c, i))
        return wall_row(c, i, w, nc, outside, dropped, absorbed, err);
    if (wall_rest_node(c, i)) {
        long outside0 = *outside, dropped0 = *dropped, absorbed0 = *absorbed;
        int ok;
        gp_status st = wall_mean_row(c, i, w, nc, outside, dropped, absorbed, &ok, err);
        if (st != GP_OK || ok)
            return st;
        /* a neighbour without a regular past: the node's own row below, as without the rule
         * (the neighbours' counts taken back) */
        *nc = 0;
        w->nt = 0;
        w->na = 0;
        *outside = outside0, *dropped = dropped0, *absorbed = absorbed0;
    }
    int line = contact_node(c, i);
    if (line >= 0)
        return contact_row(c, i, line, w, nc, outside, dropped, absorbed, err);
    gp_status st = point_contribs(c, x, v, 1.0, w, nc, outside, dropped, absorbed, &singular,
                                  err);
    if (st != GP_OK || !singular)
        return st;
    int ok = 0;
    if (s->model.type == GP_MODEL_RATTLE && fabs(x) == 1.0) {
        if (s->model.restitution == 1.0) {
            double xin = x - (x > 0 ? 1.0 : -1.0) * 1e-3 * s->bx.h;
            st = point_contribs(c, xin, v, 1.0, w, nc, outside, dropped, absorbed, &singular,
                                err);
            ok = (st == GP_OK && !singular);
        } else
            st = wall_mean_row(c, i, w, nc, outside, dropped, absorbed, &ok, err);
        if (st != GP_OK)
            return st;
    }
    if (!ok) {
        *nc = 0;
        w->nt = 0;
        w->na = 0;
        *dropped += c->nh;
    }
    return GP_OK;
}

void gp_spline_op_free(gp_spline_op *op) {
    if (!op)
        return;
    free(op->row_ptr);
    free(op->col);
    free(op->val);
    free(op->tail_ptr);
    free(op->tail);
    free(op->run_ptr);
    free(op->run_col);
    free(op->run_len);
    free(op->absorb_edge);
    memset(op, 0, sizeof *op);
}

gp_status gp_spline_op_build(const gp_spline *s, double t0, double dt, gp_spline_op *op,
                             gp_error *err) {
    memset(op, 0, sizeof *op);
    if (!(dt > 0.0) || !isfinite(dt) || !isfinite(t0))
        return gp_error_set(err, GP_ERR_INVALID, "spline scheme: step from t = %g of dt = %g", t0,
                            dt);
    double w0 = omp_get_wtime();
    step_ctx *c = calloc(1, sizeof *c);
    if (!c)
        return gp_error_set(err, GP_ERR_NOMEM, "spline scheme: out of memory");
    c->s = s;
    c->t0 = t0;
    c->tb = t0 + dt;
    c->tm = t0 + 0.5 * dt;
    c->sigma = sqrt(s->D * dt);
    c->nh = s->opts.hermite > 0 ? s->opts.hermite : gp_spline_hermite_auto(s, dt);
    if (s->opts.absorb.active) {
        c->absorb = 1;
        c->sign = s->opts.absorb.below ? -1.0 : 1.0;
        c->level = s->opts.absorb.level;
        c->node_tol = gp_spline_region_tol(s);
        c->wall = gp_absorb_wall(&s->opts.absorb, &s->model);
    }
    if (s->model.type == GP_MODEL_PIECEWISE) {
        /* (with opts.absorb, only the lines whose window lies outside the region have a
         * contact node: spline.c) */
        /* the speeds of the paths that can turn at a contact line within the step: the
         * largest force there at the step's ends and middle over dt, the noise of the step
         * to 4 sigma, and two node spacings */
        double a = 0.0;
        for (int k = 0; k < 3; k++)
            for (int l = -1; l <= 1; l += 2) {
                double ak = fabs(gp_model_accel(&s->model, t0 + 0.5 * k * dt,
                                                 l > 0 ? 1.0 : -gp_model_coast(&s->model), 0.0));
                a = ak > a ? ak : a;
            }
        c->contact_v = a * dt + 4.0 * c->sigma + 2.0 * s->bv.h;
    }
    gp_status st = gp_hermite_rule(c->nh, c->z, c->g, err);
    if (st != GP_OK) {
        free(c);
        return gp_error_prefix(err, "spline scheme");
    }
    int n = s->n, nb = (n + ROWS_PER_BLOCK - 1) / ROWS_PER_BLOCK;
    block *blocks = calloc((size_t)nb, sizeof *blocks);
    if (!blocks) {
        free(c);
        return gp_error_set(err, GP_ERR_NOMEM, "spline scheme: out of memory");
    }
    int nt = gp_spline_threads(s);
    int k1 = (s->kx > s->kv ? s->kx : s->kv) + 1;
#pragma omp parallel num_threads(nt)
    {
        scratch w;
        w.patch = malloc(PATCH_MAX * sizeof *w.patch);
        w.list = malloc((size_t)ROW_PAIRS * k1 * k1 * sizeof *w.list);
        w.c = malloc((size_t)ROW_PAIRS * sizeof *w.c);
        w.a = malloc((size_t)ROW_PAIRS * sizeof *w.a);
        w.t = malloc((size_t)ROW_PAIRS * sizeof *w.t);
#pragma omp for schedule(dynamic, 1)
        for (int bi = 0; bi < nb; bi++) {
            block *b = &blocks[bi];
            b->st = GP_OK;
            if (!w.patch || !w.list || !w.c || !w.a || !w.t) {
                b->st = gp_error_set(&b->err, GP_ERR_NOMEM, "spline scheme: out of memory");
                continue;
            }
            for (int r = 0; r < ROWS_PER_BLOCK; r++) {
                int i = bi * ROWS_PER_BLOCK + r;
                if (i >= n)
                    break;
                int nc = 0;
                b->st = row_contribs(c, i, &w, &nc, &b->outside, &b->dropped, &b->absorbed,
                                     &b->err);
                if (b->st != GP_OK)
                    break;
                long runs0 = b->n_runs, cnt = emit_row(s, &w, nc, b);
                if (cnt < 0) {
                    b->st = gp_error_set(&b->err, GP_ERR_NOMEM, "spline scheme: out of memory");
                    break;
                }
                b->rows[r] = (int)cnt;
                b->row_runs[r] = (int)(b->n_runs - runs0);
                for (int q = 0; q < w.nt; q++)
                    if (!push_tail(b, &w.t[q])) {
                        b->st = gp_error_set(&b->err, GP_ERR_NOMEM, "spline scheme: out of memory");
                        break;
                    }
                if (b->st != GP_OK)
                    break;
                b->tails[r] = w.nt;
                if (w.na > 0 && b->n_abs + w.na > b->cap_abs) {
                    long cap = 2 * (b->cap_abs + w.na);
                    contrib *na = realloc(b->abs, (size_t)cap * sizeof *na);
                    if (!na) {
                        b->st = gp_error_set(&b->err, GP_ERR_NOMEM, "spline scheme: out of memory");
                        break;
                    }
                    b->abs = na;
                    b->cap_abs = cap;
                }
                for (int q = 0; q < w.na; q++) {
                    b->abs[b->n_abs] = w.a[q];
                    b->abs[b->n_abs++].f *= s->w[i];
                }
            }
        }
        free(w.patch);
        free(w.list);
        free(w.c);
        free(w.a);
        free(w.t);
    }
    st = GP_OK;
    long nnz = 0, n_tail = 0, n_runs = 0;
    for (int bi = 0; bi < nb; bi++) {
        if (blocks[bi].st != GP_OK && st == GP_OK) {
            st = blocks[bi].st;
            if (err) {
                err->status = st;
                memcpy(err->message, blocks[bi].err.message, sizeof err->message);
            }
        }
        nnz += blocks[bi].count;
        n_tail += blocks[bi].n_tail;
        n_runs += blocks[bi].n_runs;
    }
    int tail = s->opts.outside == GP_SPLINE_OUTSIDE_TAIL;
    if (st == GP_OK) {
        op->row_ptr = malloc(((size_t)n + 1) * sizeof *op->row_ptr);
        op->col = malloc((size_t)(nnz ? nnz : 1) * sizeof *op->col);
        op->val = malloc((size_t)(nnz ? nnz : 1) * sizeof *op->val);
        op->run_ptr = malloc(((size_t)n + 1) * sizeof *op->run_ptr);
        op->run_col = malloc((size_t)(n_runs ? n_runs : 1) * sizeof *op->run_col);
        op->run_len = malloc((size_t)(n_runs ? n_runs : 1));
        if (tail) {
            op->tail_ptr = malloc(((size_t)n + 1) * sizeof *op->tail_ptr);
            op->tail = malloc((size_t)(n_tail ? n_tail : 1) * sizeof *op->tail);
        }
        if (!op->row_ptr || !op->col || !op->val || !op->run_ptr || !op->run_col ||
            !op->run_len || (tail && (!op->tail_ptr || !op->tail))) {
            gp_spline_op_free(op);
            st = gp_error_set(err, GP_ERR_NOMEM, "spline scheme: out of memory (%ld entries)",
                              nnz);
        }
    }
    if (st == GP_OK) {
        /* blocks' offsets in order, then their copies in parallel (fresh pages fault on
         * both threads) */
        long *off = malloc((size_t)nb * 3 * sizeof *off); /* entries, tail pairs, runs */
        if (!off) {
            gp_spline_op_free(op);
            st = gp_error_set(err, GP_ERR_NOMEM, "spline scheme: out of memory");
        } else {
            long e = 0, et = 0, er = 0;
            for (int bi = 0; bi < nb; bi++) {
                off[3 * bi] = e, off[3 * bi + 1] = et, off[3 * bi + 2] = er;
                e += blocks[bi].count, et += blocks[bi].n_tail, er += blocks[bi].n_runs;
                op->outside += blocks[bi].outside;
                op->dropped += blocks[bi].dropped;
                op->absorbed += blocks[bi].absorbed;
            }
            op->row_ptr[0] = op->run_ptr[0] = 0;
            if (tail)
                op->tail_ptr[0] = 0;
#pragma omp parallel for schedule(static) num_threads(nt)
            for (int bi = 0; bi < nb; bi++) {
                const block *b = &blocks[bi];
                long e0 = off[3 * bi], t0_ = off[3 * bi + 1], r0 = off[3 * bi + 2];
                if (b->count > 0) {
                    memcpy(op->col + e0, b->col, (size_t)b->count * sizeof *op->col);
                    memcpy(op->val + e0, b->val, (size_t)b->count * sizeof *op->val);
                }
                if (b->n_runs > 0) {
                    memcpy(op->run_col + r0, b->run_col, (size_t)b->n_runs * sizeof *op->run_col);
                    memcpy(op->run_len + r0, b->run_len, (size_t)b->n_runs);
                }
                if (tail && b->n_tail)
                    memcpy(op->tail + t0_, b->tail, (size_t)b->n_tail * sizeof *op->tail);
                for (int r = 0; r < ROWS_PER_BLOCK; r++) {
                    int i = bi * ROWS_PER_BLOCK + r;
                    if (i >= n)
                        break;
                    e0 += b->rows[r], r0 += b->row_runs[r];
                    op->row_ptr[i + 1] = e0;
                    op->run_ptr[i + 1] = r0;
                    if (tail)
                        op->tail_ptr[i + 1] = (t0_ += b->tails[r]);
                }
            }
            free(off);
        }
    }
    if (st == GP_OK && s->opts.absorb.active) {
        /* the mass the step without absorption loses through the box edges, as a linear
         * form of the coefficients: per basis function its integral less what all pairs
         * starting in the box carry (the rows' and the absorbed pairs' weighted column
         * sums), summed in a fixed order */
        long nc = (long)s->mx * s->mv;
        double *e = calloc((size_t)nc, sizeof *e);
        double *ix = calloc((size_t)s->mx, sizeof *ix), *iv = calloc((size_t)s->mv, sizeof *iv);
        if (!e || !ix || !iv) {
            free(e);
            gp_spline_op_free(op);
            st = gp_error_set(err, GP_ERR_NOMEM, "spline scheme: out of memory");
        } else {
            gp_bspline_integrals(&s->bx, s->box.x_lo, s->box.x_hi, 0, ix);
            gp_bspline_integrals(&s->bv, s->box.v_lo, s->box.v_hi, 0, iv);
            for (int bi = 0; bi < nb; bi++)
                for (long q = 0; q < blocks[bi].n_abs; q++) {
                    const contrib *ca = &blocks[bi].abs[q];
                    for (int r = 0; r <= s->kv; r++)
                        for (int k = 0; k <= s->kx; k++)
                            e[(long)(ca->av + r) * s->mx + ca->ax + k] -=
                                ca->f * ca->wv[r] * ca->wx[k];
                }
            for (int i = 0; i < n; i++)
                for (long k = op->row_ptr[i]; k < op->row_ptr[i + 1]; k++)
                    e[op->col[k]] -= s->w[i] * op->val[k];
            for (long k = 0; k < nc; k++)
                e[k] += ix[k % s->mx] * iv[k / s->mx];
            op->absorb_edge = e;
        }
        free(ix);
        free(iv);
    }
    if (st == GP_OK) {
        op->n = n;
        op->nnz = nnz;
        op->t0 = t0;
        op->dt = dt;
        op->hermite = c->nh;
        op->pairs = (long)n * c->nh;
        op->runs = n_runs;
    }
    for (int bi = 0; bi < nb; bi++) {
        free(blocks[bi].col);
        free(blocks[bi].val);
        free(blocks[bi].tail);
        free(blocks[bi].run_col);
        free(blocks[bi].run_len);
        free(blocks[bi].abs);
    }
    free(blocks);
    free(c);
    op->seconds = omp_get_wtime() - w0;
    return st;
}
