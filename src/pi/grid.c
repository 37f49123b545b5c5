/* Gauss–Legendre rules and the cell grid of the source path-integration schemes
 * (MODELS.md §3.5; see grid.h). Nodes and weights for k <= GP_GL_TABLE_MAX are data (computed
 * to 40 digits from the roots of the Legendre polynomial P_k, w = 2 / ((1 - x^2) P_k'(x)^2));
 * beyond, Newton iteration on P_k from the starting guesses cos(pi (i - 1/4) / (k + 1/2))
 * (Abramowitz & Stegun 22.16.6 and 25.4.29). Interpolation is the tensor Lagrange
 * interpolant through a cell's k x k points. */
#include "gearpi/grid.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const double pi = 3.14159265358979323846;

/* For k = 1..GP_GL_TABLE_MAX: k nodes (ascending) then k weights, at offset k (k - 1). */
static const double gl_table[] = {
    /* k = 1 */
    0.0,
    2.0,
    /* k = 2 */
    -0.577350269189625764509, 0.577350269189625764509,
    1.0, 1.0,
    /* k = 3 */
    -0.774596669241483377036, 0.0, 0.774596669241483377036,
    0.555555555555555555556, 0.888888888888888888889, 0.555555555555555555556,
    /* k = 4 */
    -0.861136311594052575224, -0.339981043584856264803, 0.339981043584856264803, 0.861136311594052575224,
    0.347854845137453857373, 0.652145154862546142627, 0.652145154862546142627, 0.347854845137453857373,
    /* k = 5 */
    -0.906179845938663992798, -0.538469310105683091036, 0.0, 0.538469310105683091036, 0.906179845938663992798,
    0.236926885056189087514, 0.478628670499366468041, 0.568888888888888888889, 0.478628670499366468041, 0.236926885056189087514,
    /* k = 6 */
    -0.932469514203152027812, -0.661209386466264513661, -0.238619186083196908631, 0.238619186083196908631, 0.661209386466264513661, 0.932469514203152027812,
    0.17132449237917034504, 0.36076157304813860757, 0.46791393457269104739, 0.46791393457269104739, 0.36076157304813860757, 0.17132449237917034504,
    /* k = 7 */
    -0.949107912342758524526, -0.741531185599394439864, -0.405845151377397166907, 0.0, 0.405845151377397166907, 0.741531185599394439864, 0.949107912342758524526,
    0.129484966168869693271, 0.279705391489276667901, 0.38183005050511894495, 0.417959183673469387755, 0.38183005050511894495, 0.279705391489276667901, 0.129484966168869693271,
    /* k = 8 */
    -0.960289856497536231684, -0.796666477413626739592, -0.525532409916328985818, -0.183434642495649804939, 0.183434642495649804939, 0.525532409916328985818, 0.796666477413626739592, 0.960289856497536231684,
    0.101228536290376259153, 0.222381034453374470544, 0.313706645877887287338, 0.362683783378361982965, 0.362683783378361982965, 0.313706645877887287338, 0.222381034453374470544, 0.101228536290376259153,
    /* k = 9 */
    -0.968160239507626089836, -0.836031107326635794299, -0.613371432700590397309, -0.324253423403808929039, 0.0, 0.324253423403808929039, 0.613371432700590397309, 0.836031107326635794299, 0.968160239507626089836,
    0.0812743883615744119719, 0.180648160694857404058, 0.260610696402935462319, 0.312347077040002840069, 0.330239355001259763165, 0.312347077040002840069, 0.260610696402935462319, 0.180648160694857404058, 0.0812743883615744119719,
    /* k = 10 */
    -0.973906528517171720078, -0.865063366688984510732, -0.679409568299024406234, -0.433395394129247190799, -0.148874338981631210885, 0.148874338981631210885, 0.433395394129247190799, 0.679409568299024406234, 0.865063366688984510732, 0.973906528517171720078,
    0.0666713443086881375936, 0.149451349150580593146, 0.219086362515982043996, 0.269266719309996355091, 0.295524224714752870174, 0.295524224714752870174, 0.269266719309996355091, 0.219086362515982043996, 0.149451349150580593146, 0.0666713443086881375936,
};

gp_status gp_gauss_legendre_newton(int k, double *nodes, double *weights, gp_error *err) {
    if (k < 1 || k > GP_GL_MAX)
        return gp_error_set(err, GP_ERR_INVALID,
                            "Gauss-Legendre: %d points per cell (need 1..%d)", k, GP_GL_MAX);
    for (int i = 0; i < k; i++) {
        /* i-th root from the top, then stored ascending at k - 1 - i */
        double x = cos(pi * (i + 0.75) / (k + 0.5));
        double dp = 1.0;
        for (int it = 0; it < 100; it++) {
            double p0 = 1.0, p1 = x; /* P_0, P_1; recurrence (m+1) P_{m+1} = (2m+1) x P_m - m P_{m-1} */
            for (int m = 1; m < k; m++) {
                double p2 = ((2 * m + 1) * x * p1 - m * p0) / (m + 1);
                p0 = p1;
                p1 = p2;
            }
            /* p1 = P_k(x), p0 = P_{k-1}(x); P_k' = k (x P_k - P_{k-1}) / (x^2 - 1) */
            dp = k * (x * p1 - p0) / (x * x - 1.0);
            double dx = p1 / dp;
            x -= dx;
            if (fabs(dx) <= 1e-16 * fmax(1.0, fabs(x)))
                break;
        }
        /* one more evaluation of P_k' at the converged root for the weight */
        double p0 = 1.0, p1 = x;
        for (int m = 1; m < k; m++) {
            double p2 = ((2 * m + 1) * x * p1 - m * p0) / (m + 1);
            p0 = p1;
            p1 = p2;
        }
        dp = k * (x * p1 - p0) / (x * x - 1.0);
        nodes[k - 1 - i] = x;
        weights[k - 1 - i] = 2.0 / ((1.0 - x * x) * dp * dp);
    }
    if (k % 2 == 1)
        nodes[k / 2] = 0.0; /* the middle root is exactly zero */
    return GP_OK;
}

gp_status gp_gauss_legendre(int k, double *nodes, double *weights, gp_error *err) {
    if (k < 1 || k > GP_GL_MAX)
        return gp_error_set(err, GP_ERR_INVALID,
                            "Gauss-Legendre: %d points per cell (need 1..%d)", k, GP_GL_MAX);
    if (k > GP_GL_TABLE_MAX)
        return gp_gauss_legendre_newton(k, nodes, weights, err);
    const double *t = gl_table + (size_t)k * (size_t)(k - 1);
    memcpy(nodes, t, (size_t)k * sizeof *nodes);
    memcpy(weights, t + k, (size_t)k * sizeof *weights);
    return GP_OK;
}

void gp_grid_free(gp_grid *g) {
    if (!g)
        return;
    free(g->x);
    free(g->wx);
    free(g->v);
    free(g->wv);
    free(g->w);
    free(g->node);
    free(g->node_w);
    memset(g, 0, sizeof *g);
}

/* Points and weights along one axis: cell c's points lo + (c + (1 + node_a)/2) h. */
static void fill_axis(double lo, double h, int cells, int k, const double *node,
                      const double *node_w, double *x, double *w) {
    for (int c = 0; c < cells; c++)
        for (int a = 0; a < k; a++) {
            x[c * k + a] = lo + (c + 0.5 * (1.0 + node[a])) * h;
            w[c * k + a] = 0.5 * h * node_w[a];
        }
}

gp_status gp_grid_create(gp_grid *g, double x_lo, double x_hi, int cells_x, double v_lo,
                         double v_hi, int cells_v, int k, gp_error *err) {
    memset(g, 0, sizeof *g);
    if (!(x_lo < x_hi) || !(v_lo < v_hi) || !isfinite(x_lo) || !isfinite(x_hi) ||
        !isfinite(v_lo) || !isfinite(v_hi))
        return gp_error_set(err, GP_ERR_INVALID, "grid: empty or non-finite box [%g, %g] x [%g, %g]",
                            x_lo, x_hi, v_lo, v_hi);
    if (cells_x < 1 || cells_v < 1)
        return gp_error_set(err, GP_ERR_INVALID, "grid: %d x %d cells (need at least 1 per axis)",
                            cells_x, cells_v);
    if (k < 1 || k > GP_GL_MAX)
        return gp_error_set(err, GP_ERR_INVALID, "grid: %d points per cell (need 1..%d)", k,
                            GP_GL_MAX);
    if ((long long)cells_x * k * (long long)cells_v * k > 100000000LL)
        return gp_error_set(err, GP_ERR_INVALID, "grid: %d x %d cells with %d x %d points is too large",
                            cells_x, cells_v, k, k);
    g->x_lo = x_lo, g->x_hi = x_hi, g->v_lo = v_lo, g->v_hi = v_hi;
    g->cells_x = cells_x, g->cells_v = cells_v, g->k = k;
    g->nx = cells_x * k, g->nv = cells_v * k, g->n = g->nx * g->nv;
    g->hx = (x_hi - x_lo) / cells_x, g->hv = (v_hi - v_lo) / cells_v;
    g->x = malloc((size_t)g->nx * sizeof *g->x);
    g->wx = malloc((size_t)g->nx * sizeof *g->wx);
    g->v = malloc((size_t)g->nv * sizeof *g->v);
    g->wv = malloc((size_t)g->nv * sizeof *g->wv);
    g->w = malloc((size_t)g->n * sizeof *g->w);
    g->node = malloc((size_t)k * sizeof *g->node);
    g->node_w = malloc((size_t)k * sizeof *g->node_w);
    if (!g->x || !g->wx || !g->v || !g->wv || !g->w || !g->node || !g->node_w) {
        gp_grid_free(g);
        return gp_error_set(err, GP_ERR_NOMEM, "grid: out of memory (%d x %d points)",
                            cells_x * k, cells_v * k);
    }
    gp_status st = gp_gauss_legendre(k, g->node, g->node_w, err);
    if (st != GP_OK) {
        gp_grid_free(g);
        return st;
    }
    fill_axis(x_lo, g->hx, cells_x, k, g->node, g->node_w, g->x, g->wx);
    fill_axis(v_lo, g->hv, cells_v, k, g->node, g->node_w, g->v, g->wv);
    for (int iv = 0; iv < g->nv; iv++)
        for (int ix = 0; ix < g->nx; ix++)
            g->w[iv * g->nx + ix] = g->wx[ix] * g->wv[iv];
    return GP_OK;
}

double gp_grid_integrate(const gp_grid *g, const double *p) {
    double s = 0.0;
    for (int i = 0; i < g->n; i++)
        s += g->w[i] * p[i];
    return s;
}

void gp_grid_moments(const gp_grid *g, const double *p, double *mass, double mean[2],
                     double cov[3]) {
    double m = 0.0, sx = 0.0, sv = 0.0;
    for (int iv = 0; iv < g->nv; iv++)
        for (int ix = 0; ix < g->nx; ix++) {
            double wp = g->w[iv * g->nx + ix] * p[iv * g->nx + ix];
            m += wp;
            sx += wp * g->x[ix];
            sv += wp * g->v[iv];
        }
    *mass = m;
    if (!(m > 0.0)) {
        mean[0] = mean[1] = NAN;
        cov[0] = cov[1] = cov[2] = NAN;
        return;
    }
    double mx = sx / m, mv = sv / m, cxx = 0.0, cxv = 0.0, cvv = 0.0;
    for (int iv = 0; iv < g->nv; iv++)
        for (int ix = 0; ix < g->nx; ix++) {
            double wp = g->w[iv * g->nx + ix] * p[iv * g->nx + ix];
            double dx = g->x[ix] - mx, dv = g->v[iv] - mv;
            cxx += wp * dx * dx;
            cxv += wp * dx * dv;
            cvv += wp * dv * dv;
        }
    mean[0] = mx, mean[1] = mv;
    cov[0] = cxx / m, cov[1] = cxv / m, cov[2] = cvv / m;
}

void gp_grid_region_masses(const gp_grid *g, const double *p, double out[3]) {
    out[0] = out[1] = out[2] = 0.0;
    for (int iv = 0; iv < g->nv; iv++)
        for (int ix = 0; ix < g->nx; ix++) {
            double wp = g->w[iv * g->nx + ix] * p[iv * g->nx + ix];
            double x = g->x[ix];
            out[x < -1.0 ? 0 : (x > 1.0 ? 2 : 1)] += wp;
        }
}

void gp_grid_lagrange(const gp_grid *g, double xi, double *ell) {
    for (int a = 0; a < g->k; a++) {
        double l = 1.0;
        for (int b = 0; b < g->k; b++)
            if (b != a)
                l *= (xi - g->node[b]) / (g->node[a] - g->node[b]);
        ell[a] = l;
    }
}

int gp_grid_axis_cell(const gp_grid *g, double y, double lo, double h, int cells, double *ell) {
    int c = (int)floor((y - lo) / h);
    if (c >= cells)
        c = cells - 1;
    if (c < 0)
        c = 0;
    gp_grid_lagrange(g, 2.0 * (y - lo - c * h) / h - 1.0, ell);
    return c;
}

/* Cell of coordinate y along an axis and the Lagrange weights of its k points at y;
 * returns the cell, or -1 outside [lo, hi]. */
static int axis_basis(const gp_grid *g, double y, double lo, double hi, double h, int cells,
                      double *L) {
    if (!(y >= lo && y <= hi))
        return -1;
    return gp_grid_axis_cell(g, y, lo, h, cells, L);
}

int gp_grid_stencil(const gp_grid *g, double x, double v, int *index, double *weight) {
    double Lx[GP_GL_MAX], Lv[GP_GL_MAX];
    int k = g->k;
    int cx = axis_basis(g, x, g->x_lo, g->x_hi, g->hx, g->cells_x, Lx);
    int cv = axis_basis(g, v, g->v_lo, g->v_hi, g->hv, g->cells_v, Lv);
    if (cx < 0 || cv < 0)
        return 0;
    int s = 0;
    for (int b = 0; b < k; b++)
        for (int a = 0; a < k; a++, s++) {
            index[s] = (cv * k + b) * g->nx + cx * k + a;
            weight[s] = Lx[a] * Lv[b];
        }
    return s;
}

double gp_grid_interpolate(const gp_grid *g, const double *p, double x, double v) {
    double Lx[GP_GL_MAX], Lv[GP_GL_MAX];
    int k = g->k;
    int cx = axis_basis(g, x, g->x_lo, g->x_hi, g->hx, g->cells_x, Lx);
    int cv = axis_basis(g, v, g->v_lo, g->v_hi, g->hv, g->cells_v, Lv);
    if (cx < 0 || cv < 0)
        return 0.0;
    double s = 0.0;
    for (int b = 0; b < k; b++) {
        const double *row = p + (size_t)(cv * k + b) * g->nx + cx * k;
        double r = 0.0;
        for (int a = 0; a < k; a++)
            r += Lx[a] * row[a];
        s += Lv[b] * r;
    }
    return s;
}
