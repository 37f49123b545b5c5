/* Set-up of the spline scheme (spline.h): options, the node grid with the tensor-product
 * B-splines of bspline.h and their node quadrature weights (and, for the rattle model, the
 * end-cell weights of the pressed wall rows, spline_op.c), spline coefficients of node
 * values (prefilter: one banded solve per line along x, then along v), point values, the
 * initial Gaussian and the mass. */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/grid.h"
#include "pi/spline/spline_impl.h"

void gp_spline_opts_default(gp_spline_opts *o) {
    memset(o, 0, sizeof *o);
    o->degree_x = o->degree_v = 0;
    o->hermite = 0;
    o->jacobian = GP_SPLINE_LIOUVILLE;
    o->clip = GP_SPLINE_CLIP_CONSERVE;
    o->threads = 0;
    o->fd_step = 1e-3;
    gp_flow_opts_default(&o->flow);
    o->absorb.active = 0; /* no absorbing region: the operator of the free process */
    o->rest_mean = 1;     /* stable at any restitution (docs/SPLINE.md, "Low restitution") */
}

void gp_spline_degrees(const gp_spline_opts *o, const gp_model *m, int *kx, int *kv) {
    *kx = o->degree_x ? o->degree_x : (m->type == GP_MODEL_RATTLE ? 3 : 5);
    *kv = o->degree_v ? o->degree_v : 5;
}

double gp_spline_damping(const gp_model *m) {
    switch (m->type) {
    case GP_MODEL_SMOOTH:
        return 2.0 * m->zeta;
    case GP_MODEL_PIECEWISE:
    case GP_MODEL_RATTLE:
        return m->alpha;
    }
    return NAN;
}

/* The rattle model's end-cell weights of the pressed wall rows (spline_impl.h): the spline
 * along x through the unit value at node k, integrated over the first cell. */
static gp_status wall_weights(gp_spline *s, gp_error *err) {
    int k = s->nx / 2 < GP_SPLINE_WALL_NODES ? s->nx / 2 : GP_SPLINE_WALL_NODES;
    double *e = calloc((size_t)s->nx, sizeof *e), *c = calloc((size_t)s->mx, sizeof *c);
    double *in = calloc((size_t)s->mx, sizeof *in);
    double glx[GP_SPLINE_WALL_GL], glw[GP_SPLINE_WALL_GL];
    gp_status st = GP_OK;
    if (!e || !c || !in)
        st = gp_error_set(err, GP_ERR_NOMEM, "out of memory (wall weights)");
    else
        st = gp_gauss_legendre(GP_SPLINE_WALL_GL, glx, glw, err);
    if (st == GP_OK) {
        const double h = s->bx.h;
        for (int q = 0; q < GP_SPLINE_WALL_POINTS; q++) {
            int piece = q / GP_SPLINE_WALL_GL, g = q % GP_SPLINE_WALL_GL;
            double hi = h * pow(GP_SPLINE_WALL_GRADING, piece + 1 - GP_SPLINE_WALL_PIECES);
            double lo = piece == 0 ? 0.0 : hi / GP_SPLINE_WALL_GRADING;
            s->wall_qd[q] = 0.5 * (lo + hi) + 0.5 * (hi - lo) * glx[g];
            s->wall_qw[q] = 0.5 * (hi - lo) * glw[g];
        }
        gp_bspline_integrals(&s->bx, s->box.x_lo, s->box.x_lo + s->bx.h, 0, in);
        for (int j = 0; j < k; j++) {
            e[j] = 1.0;
            gp_bspline_coefficients(&s->bx, e, 1, c, 1);
            e[j] = 0.0;
            double sum = 0.0;
            for (int a = 0; a < s->mx; a++)
                sum += in[a] * c[a];
            s->wall_om[j] = sum;
        }
        s->wall_k = k;
    }
    free(e);
    free(c);
    free(in);
    return st;
}

/* The contact rows' taper (spline_impl.h) at a distance d from the node, in cells: 1 up to
 * GP_SPLINE_CONTACT_FLAT, then the C-infinity step 1 - e(t) / (e(t) + e(1 - t)),
 * e(t) = exp(-1/t), over GP_SPLINE_CONTACT_TAPER cells, then 0. */
static double contact_taper(double d) {
    double t = (fabs(d) - GP_SPLINE_CONTACT_FLAT) / GP_SPLINE_CONTACT_TAPER;
    if (t <= 0.0)
        return 1.0;
    if (t >= 1.0)
        return 0.0;
    double a = exp(-1.0 / t), b = exp(-1.0 / (1.0 - t));
    return b / (a + b);
}

#define REGION_REL_TOL 1e-9 /* of the box width */
double gp_spline_region_tol(const gp_spline *s) {
    double width = s->box.x_hi - s->box.x_lo;
    return REGION_REL_TOL * (width > 0.0 ? width : 1.0);
}

int gp_spline_in_region(const gp_spline *s, double x) {
    const gp_absorb *r = &s->opts.absorb;
    double sign = r->below ? -1.0 : 1.0;
    return r->active && sign * (x - r->level) > gp_spline_region_tol(s);
}

/* Whether the x-interval [a, b] lies outside the open absorbing region of opts.absorb
 * (an end on its boundary counts as outside; the region is a half-plane). */
static int outside_region(const gp_spline *s, double a, double b) {
    return !gp_spline_in_region(s, a) && !gp_spline_in_region(s, b);
}

/* The piecewise model's contact row weights (spline_impl.h): for each contact line inside the
 * box, the nearest node, its window (cut at the box), the tapered node weights along x and
 * the tapered Gauss–Legendre points of the window's cells. With a first-passage region
 * (opts.absorb) a line gets rows only if its whole window lies outside the region: the
 * survivors' density jumps at the region's boundary, and the spline quadrature of the
 * tapered density across that jump would land on the contact node, as a cut window does
 * (docs/SPLINE.md, "Contact rows with an absorbing region"). */
static gp_status contact_weights(gp_spline *s, gp_error *err) {
    s->contact_ix[0] = s->contact_ix[1] = -1;
    if (s->model.type != GP_MODEL_PIECEWISE)
        return GP_OK;
    double gx[GP_SPLINE_CONTACT_GL], gw[GP_SPLINE_CONTACT_GL], h = s->bx.h;
    /* a transmission error moves the contact lines x = e(t) + 1, e(t) - coast (MODELS.md
     * §8.4): the rows stay at the nodes nearest the mean lines while e(t) keeps within two
     * cells of its mean (inside the rows' flat part); beyond, no rows */
    double e_mean = 0.0, e_spread = 0.0;
    if (gp_model_excitation(&s->model) & GP_EXCITATION_TE) {
        const double Tm = gp_model_mesh_period(&s->model);
        double lo = INFINITY, hi = -INFINITY, sum = 0.0;
        for (int i = 0; i < 1024; i++) {
            const double e = gp_model_te(&s->model, Tm * i / 1024.0, NULL);
            lo = fmin(lo, e), hi = fmax(hi, e), sum += e;
        }
        e_mean = sum / 1024.0;
        e_spread = fmax(hi - e_mean, e_mean - lo);
        if (!(e_spread <= 2.0 * h))
            return GP_OK;
    }
    gp_status st = gp_gauss_legendre(GP_SPLINE_CONTACT_GL, gx, gw, err);
    for (int l = 0; l < 2 && st == GP_OK; l++) {
        double line = e_mean + (l == 0 ? -gp_model_coast(&s->model) : 1.0);
        long ic = lround((line - s->box.x_lo) / h);
        if (!(line > s->box.x_lo && line < s->box.x_hi) || ic < 1 || ic > s->nx - 2)
            continue;
        int lo = ic - GP_SPLINE_CONTACT_HALF < 0 ? 0 : (int)ic - GP_SPLINE_CONTACT_HALF;
        int hi = ic + GP_SPLINE_CONTACT_HALF > s->nx - 1 ? s->nx - 1
                                                         : (int)ic + GP_SPLINE_CONTACT_HALF;
        if (!outside_region(s, s->box.x_lo + lo * h, s->box.x_lo + hi * h))
            continue;
        s->contact_ix[l] = (int)ic;
        s->contact_k0[l] = lo;
        s->contact_nk[l] = hi - lo + 1;
        for (int k = lo; k <= hi; k++)
            s->contact_om[l][k - lo] = s->wx[k] * contact_taper(k - ic);
        int nq = 0;
        for (int cell = lo; cell < hi; cell++)
            for (int g = 0; g < GP_SPLINE_CONTACT_GL; g++) {
                double u = cell + 0.5 + 0.5 * gx[g]; /* in cells from x_lo */
                s->contact_qx[l][nq] = s->box.x_lo + u * h;
                s->contact_qw[l][nq] = 0.5 * h * gw[g] * contact_taper(u - ic);
                nq++;
            }
        s->contact_nq[l] = nq;
    }
    return st;
}

void gp_spline_free(gp_spline *s) {
    if (!s)
        return;
    gp_bspline_free(&s->bx);
    gp_bspline_free(&s->bv);
    free(s->x);
    free(s->v);
    free(s->w);
    free(s->wx);
    free(s->wv);
    free(s);
}

gp_status gp_spline_create(gp_spline **out, const gp_model *m, double D, const gp_spline_box *b,
                           const gp_spline_opts *o, gp_error *err) {
    *out = NULL;
    gp_spline_opts def;
    if (!o) {
        gp_spline_opts_default(&def);
        o = &def;
    }
    gp_status st = gp_model_validate(m, err);
    if (st != GP_OK)
        return gp_error_prefix(err, "spline scheme");
    if (!(D > 0.0) || !isfinite(D))
        return gp_error_set(err, GP_ERR_INVALID, "spline scheme: noise intensity D = %g (need > 0)",
                            D);
    int kx, kv;
    gp_spline_degrees(o, m, &kx, &kv);
    if ((kx != 3 && kx != 5) || (kv != 3 && kv != 5))
        return gp_error_set(err, GP_ERR_INVALID, "spline scheme: degrees %d, %d (3 or 5)", kx, kv);
    if (o->hermite < 0 || o->hermite > 64)
        return gp_error_set(err, GP_ERR_INVALID,
                            "spline scheme: %d Gauss-Hermite nodes (0 = automatic, up to 64)",
                            o->hermite);
    if (o->clip != GP_SPLINE_CLIP_CONSERVE && o->clip != GP_SPLINE_CLIP_ZERO &&
        o->clip != GP_SPLINE_CLIP_OFF)
        return gp_error_set(err, GP_ERR_INVALID, "spline scheme: unknown clip rule %d",
                            (int)o->clip);
    if (o->outside != GP_SPLINE_OUTSIDE_ZERO && o->outside != GP_SPLINE_OUTSIDE_TAIL)
        return gp_error_set(err, GP_ERR_INVALID, "spline scheme: unknown outside rule %d",
                            (int)o->outside);
    if (o->jacobian != GP_SPLINE_LIOUVILLE && o->jacobian != GP_SPLINE_DIFFERENCES)
        return gp_error_set(err, GP_ERR_INVALID, "spline scheme: unknown Jacobian method %d",
                            (int)o->jacobian);
    if (o->jacobian == GP_SPLINE_DIFFERENCES && !(o->fd_step > 0.0 && o->fd_step < 0.5))
        return gp_error_set(err, GP_ERR_INVALID, "spline scheme: difference step %g (0 .. 0.5)",
                            o->fd_step);
    if (!(b->x_hi > b->x_lo) || !(b->v_hi > b->v_lo) || !isfinite(b->x_lo) ||
        !isfinite(b->x_hi) || !isfinite(b->v_lo) || !isfinite(b->v_hi))
        return gp_error_set(err, GP_ERR_INVALID, "spline scheme: bad box [%g, %g] x [%g, %g]",
                            b->x_lo, b->x_hi, b->v_lo, b->v_hi);
    int min_cells = (kx > kv ? kx : kv) + 2;
    if (b->cells_x < min_cells || b->cells_v < min_cells || b->cells_x > 100000 ||
        b->cells_v > 100000 || (long)(b->cells_x + 1) * (b->cells_v + 1) > 100000000L)
        return gp_error_set(err, GP_ERR_INVALID,
                            "spline scheme: %d x %d cells (at least %d per axis for degree %d)",
                            b->cells_x, b->cells_v, min_cells, kx > kv ? kx : kv);
    if (m->type == GP_MODEL_RATTLE && (b->x_lo < -1.0 - 1e-12 || b->x_hi > 1.0 + 1e-12))
        return gp_error_set(err, GP_ERR_INVALID,
                            "spline scheme: the rattle box [%g, %g] in x must lie in the gap "
                            "[-1, 1]",
                            b->x_lo, b->x_hi);

    gp_spline *s = calloc(1, sizeof *s);
    if (!s)
        return gp_error_set(err, GP_ERR_NOMEM, "spline scheme: out of memory");
    s->model = *m;
    s->D = D;
    s->opts = *o;
    s->box = *b;
    s->damping = gp_spline_damping(m);
    s->nx = b->cells_x + 1;
    s->nv = b->cells_v + 1;
    s->n = s->nx * s->nv;
    s->kx = kx;
    s->kv = kv;
    st = gp_bspline_create(&s->bx, kx, s->nx, b->x_lo, b->x_hi, err);
    if (st == GP_OK)
        st = gp_bspline_create(&s->bv, kv, s->nv, b->v_lo, b->v_hi, err);
    if (st != GP_OK) {
        gp_spline_free(s);
        return gp_error_prefix(err, "spline scheme");
    }
    s->mx = s->bx.m;
    s->mv = s->bv.m;
    size_t n = (size_t)s->n;
    s->x = malloc(n * sizeof *s->x);
    s->v = malloc(n * sizeof *s->v);
    s->w = malloc(n * sizeof *s->w);
    s->wx = malloc((size_t)s->nx * sizeof *s->wx);
    s->wv = malloc((size_t)s->nv * sizeof *s->wv);
    if (!s->x || !s->v || !s->w || !s->wx || !s->wv) {
        gp_spline_free(s);
        return gp_error_set(err, GP_ERR_NOMEM, "spline scheme: out of memory (%d nodes)", s->n);
    }
    st = gp_bspline_node_weights(&s->bx, s->wx, err);
    if (st == GP_OK)
        st = gp_bspline_node_weights(&s->bv, s->wv, err);
    if (st != GP_OK) {
        gp_spline_free(s);
        return gp_error_prefix(err, "spline scheme");
    }
    if ((m->type == GP_MODEL_RATTLE && (st = wall_weights(s, err)) != GP_OK) ||
        (st = contact_weights(s, err)) != GP_OK) {
        gp_spline_free(s);
        return gp_error_prefix(err, "spline scheme");
    }
    for (int iv = 0; iv < s->nv; iv++)
        for (int ix = 0; ix < s->nx; ix++) {
            int i = iv * s->nx + ix;
            /* the last node exactly on the box edge */
            s->x[i] = (ix == s->nx - 1) ? b->x_hi : b->x_lo + ix * s->bx.h;
            s->v[i] = (iv == s->nv - 1) ? b->v_hi : b->v_lo + iv * s->bv.h;
            s->w[i] = s->wx[ix] * s->wv[iv];
        }
    *out = s;
    return GP_OK;
}

int gp_spline_n_nodes(const gp_spline *s) { return s->n; }
const double *gp_spline_nodes_x(const gp_spline *s) { return s->x; }
const double *gp_spline_nodes_v(const gp_spline *s) { return s->v; }
const double *gp_spline_nodes_w(const gp_spline *s) { return s->w; }

long gp_spline_work_size(const gp_spline *s) {
    /* coefficients, the rows of the first pass of the prefilter, one value per node */
    return (long)s->mv * s->mx + (long)s->nv * s->mx + s->n;
}

void gp_spline_prefilter(const gp_spline *s, const double *p, double *work) {
    double *coef = work, *rows = work + (long)s->mv * s->mx;
    /* along x: node rows iv -> rows[iv * mx + ax], XB rows at a time interleaved (so that the
     * banded solve runs in vector lanes across rows rather than as one chain of dependent
     * operations per row; the same operations per line as a single-line solve), in scratch
     * taken from the coefficient array, which is written only by the pass along v */
    enum { XB = 8 };
    int nx = s->nx, mx = s->mx, half = (s->kx - 1) / 2;
    int xblocks = (s->nv + XB - 1) / XB;
#pragma omp for schedule(static)
    for (int blk = 0; blk < xblocks; blk++) {
        int r0 = blk * XB, cnt = s->nv - r0 < XB ? s->nv - r0 : XB;
        double *y = coef + (long)r0 * mx; /* cnt * mx doubles, disjoint across blocks */
        const double *f = p + (long)r0 * nx;
        for (int a = 0; a < half * cnt; a++)
            y[a] = 0.0;
        for (int ix = 0; ix < nx; ix++)
            for (int l = 0; l < cnt; l++)
                y[(long)(half + ix) * cnt + l] = f[(long)l * nx + ix];
        for (long a = (long)(half + nx) * cnt; a < (long)mx * cnt; a++)
            y[a] = 0.0;
        gp_bspline_solve_lines(&s->bx, cnt, y, cnt);
        for (int l = 0; l < cnt; l++) {
            double *out = rows + (long)(r0 + l) * mx;
            for (int ax = 0; ax < mx; ax++)
                out[ax] = y[(long)ax * cnt + l];
        }
    }
    /* along v: blocks of columns ax at once -> coef[av * mx + ax] */
    enum { BLOCK = 32 };
    int nblocks = (s->mx + BLOCK - 1) / BLOCK;
#pragma omp for schedule(static)
    for (int blk = 0; blk < nblocks; blk++) {
        int a0 = blk * BLOCK, cnt = s->mx - a0 < BLOCK ? s->mx - a0 : BLOCK;
        gp_bspline_coefficients_lines(&s->bv, cnt, rows + a0, s->mx, coef + a0, s->mx);
    }
}

int gp_spline_threads(const gp_spline *s) {
    return s->opts.threads > 0 ? s->opts.threads : omp_get_max_threads();
}

const double *gp_spline_coefficients(const gp_spline *s, const double *p, double *work) {
#pragma omp parallel num_threads(gp_spline_threads(s))
    gp_spline_prefilter(s, p, work);
    return work;
}

double gp_spline_value(const gp_spline *s, const double *c, double x, double v) {
    double wx[GP_BSPLINE_MAX_DEGREE + 1], wv[GP_BSPLINE_MAX_DEGREE + 1];
    int ax = gp_bspline_basis(&s->bx, x, wx), av = gp_bspline_basis(&s->bv, v, wv);
    if (ax < 0 || av < 0)
        return 0.0;
    double sum = 0.0;
    for (int r = 0; r <= s->kv; r++) {
        const double *row = c + (long)(av + r) * s->mx + ax;
        double t = 0.0;
        for (int q = 0; q <= s->kx; q++)
            t += wx[q] * row[q];
        sum += wv[r] * t;
    }
    return sum;
}

void gp_spline_gaussian(const gp_spline *s, double mean_x, double mean_v, double var_x,
                        double var_v, double *p) {
    const double two_pi = 6.28318530717958647692;
    double c = 1.0 / (two_pi * sqrt(var_x * var_v));
    for (int i = 0; i < s->n; i++) {
        double dx = s->x[i] - mean_x, dv = s->v[i] - mean_v;
        p[i] = c * exp(-0.5 * (dx * dx / var_x + dv * dv / var_v));
    }
}

double gp_spline_mass(const gp_spline *s, const double *p) {
    double m = 0.0;
    for (int i = 0; i < s->n; i++)
        m += s->w[i] * p[i];
    return m;
}
