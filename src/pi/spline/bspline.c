/* Interpolating uniform B-splines with not-a-knot ends (see bspline.h).
 *
 * The basis values come from the Cox–de Boor recurrence specialised to uniform knots
 * (de Boor 2001, ch. IX): with N_d the cardinal B-spline of degree d on [0, d+1],
 *     N_d(u) = (u N_{d-1}(u) + (d + 1 - u) N_{d-1}(u - 1)) / d.
 * The system for the coefficients has n interpolation rows s(x_i) = f_i and k-1 end rows
 * "jump of s^(k) at knot j is zero" (a (k+1)-th difference of the coefficients) for the
 * (k-1)/2 knots next to each end (de Boor 2001, ch. XIII). It is banded with kl = ku =
 * k + 1 and is factored like LINPACK's dgbfa: elimination with partial pivoting inside
 * the band, multipliers kept in place and interchanges applied in order. */
#include "pi/spline/bspline.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/grid.h"

/* Element (r, c) of the band, |c - r| within the stored width. */
#define BAND(b, r, c) ((b)->lu[(size_t)(r) * (size_t)(b)->width + (size_t)((c) - (r) + (b)->kl)])

/* Cubic and quintic weights in closed form: the polynomial pieces of the cardinal
 * B-spline, N_k(u) = (1/k!) sum_j (-1)^j C(k+1, j) (u - j)_+^k on the interval of u = t + k - s
 * (de Boor 2001, ch. IX), in Horner form; the weights of coefficients s and k - s are
 * mirror images (t -> 1 - t). They agree with the recurrence to rounding (test_bspline)
 * and cost a fifth of it (the recurrence divides in its inner loop); the spline scheme
 * evaluates them twice for every (node, Hermite node) pair of its operators. */
static void weights3(double t, double *w) {
    double s = 1.0 - t, c = 1.0 / 6.0;
    w[0] = c * s * s * s;
    w[1] = c * (4.0 + t * t * (3.0 * t - 6.0));
    w[2] = c * (4.0 + s * s * (3.0 * s - 6.0));
    w[3] = c * t * t * t;
}

static double quintic1(double t) { /* 120 N_5 on the second interval from the end */
    return 26.0 + t * (-50.0 + t * (20.0 + t * (20.0 + t * (-20.0 + t * 5.0))));
}

static double quintic2(double t) { /* 120 N_5 on the third interval from the end */
    return 66.0 + t * t * (-60.0 + t * t * (30.0 - t * 10.0));
}

static void weights5(double t, double *w) {
    double s = 1.0 - t, c = 1.0 / 120.0, s2 = s * s, t2 = t * t;
    w[0] = c * s2 * s2 * s;
    w[1] = c * quintic1(t);
    w[2] = c * quintic2(t);
    w[3] = c * quintic2(s);
    w[4] = c * quintic1(s);
    w[5] = c * t2 * t2 * t;
}

void gp_bspline_weights(int degree, double t, double *w) {
    if (degree == 3) {
        weights3(t, w);
        return;
    }
    if (degree == 5) {
        weights5(t, w);
        return;
    }
    /* w[r] holds N_d(t + r) during the recurrence; the coefficient s of the interval
     * belongs to the cardinal spline started at knot (first + s - k), i.e. argument
     * t + k - s. */
    double b[GP_BSPLINE_MAX_DEGREE + 1];
    b[0] = 1.0;
    for (int d = 1; d <= degree; d++) {
        b[d] = 0.0;
        for (int r = d; r >= 0; r--) {
            double left = (r > 0) ? b[r - 1] : 0.0;
            b[r] = ((t + r) * b[r] + (d + 1 - t - r) * left) / d;
        }
    }
    for (int s = 0; s <= degree; s++)
        w[s] = b[degree - s];
}

void gp_bspline_derivative_weights(int degree, double t, double *w) {
    /* d/du N_k(u) = N_{k-1}(u) - N_{k-1}(u - 1): in terms of the weights of degree k-1,
     * w'[s] = w_{k-1}[s - 1] - w_{k-1}[s] (zero beyond 0 .. k-1). */
    double low[GP_BSPLINE_MAX_DEGREE + 1];
    if (degree == 0) {
        w[0] = 0.0;
        return;
    }
    gp_bspline_weights(degree - 1, t, low);
    for (int s = 0; s <= degree; s++)
        w[s] = (s > 0 ? low[s - 1] : 0.0) - (s < degree ? low[s] : 0.0);
}

static double binomial(int n, int k) {
    double c = 1.0;
    for (int i = 1; i <= k; i++)
        c = c * (n - k + i) / i;
    return c;
}

/* Row r of the system: interpolation or end condition. */
static void fill_rows(gp_bspline *b) {
    int k = b->degree, half = (k - 1) / 2, n = b->n;
    double node[GP_BSPLINE_MAX_DEGREE + 1];
    gp_bspline_weights(k, 0.0, node);
    for (int i = 0; i < n; i++) { /* s(x_i): interval i at t = 0, coefficients i .. i+k */
        int r = half + i;
        for (int s = 0; s <= k; s++)
            if (node[s] != 0.0 && i + s < b->m)
                BAND(b, r, i + s) = node[s];
    }
    /* s^(k) continuous at knot j: sum_q (-1)^q C(k+1, q) c[j - 1 + q] = 0. */
    for (int q = 0; q < half; q++) {
        int left = q + 1;          /* knots 1 .. half */
        int right = n - 1 - half + q; /* knots n-1-half .. n-2 */
        int r_left = q, r_right = half + n + q;
        for (int e = 0; e <= k + 1; e++) {
            double c = ((e & 1) ? -1.0 : 1.0) * binomial(k + 1, e);
            BAND(b, r_left, left - 1 + e) = c;
            BAND(b, r_right, right - 1 + e) = c;
        }
    }
}

static gp_status factor(gp_bspline *b, gp_error *err) {
    int m = b->m, kl = b->kl, ku = b->ku;
    for (int j = 0; j < m; j++) {
        int last = j + kl < m ? j + kl : m - 1;
        int p = j;
        for (int i = j + 1; i <= last; i++)
            if (fabs(BAND(b, i, j)) > fabs(BAND(b, p, j)))
                p = i;
        b->piv[j] = p;
        if (BAND(b, p, j) == 0.0)
            return gp_error_set(err, GP_ERR_NUMERIC, "bspline: singular system at column %d", j);
        int cmax = j + kl + ku < m ? j + kl + ku : m - 1;
        if (p != j)
            for (int c = j; c <= cmax; c++) {
                double tmp = BAND(b, j, c);
                BAND(b, j, c) = BAND(b, p, c);
                BAND(b, p, c) = tmp;
            }
        double pivot = BAND(b, j, j);
        for (int i = j + 1; i <= last; i++) {
            double l = BAND(b, i, j) / pivot;
            BAND(b, i, j) = l;
            if (l != 0.0)
                for (int c = j + 1; c <= cmax; c++)
                    BAND(b, i, c) -= l * BAND(b, j, c);
        }
    }
    return GP_OK;
}

gp_status gp_bspline_create(gp_bspline *b, int degree, int n, double lo, double hi,
                            gp_error *err) {
    memset(b, 0, sizeof *b);
    if (degree < 1 || degree > GP_BSPLINE_MAX_DEGREE || degree % 2 == 0)
        return gp_error_set(err, GP_ERR_INVALID, "bspline: degree %d (1, 3, 5 or 7)", degree);
    if (n < degree + 3)
        return gp_error_set(err, GP_ERR_INVALID, "bspline: %d nodes, degree %d needs >= %d",
                            n, degree, degree + 3);
    if (!(hi > lo) || !isfinite(lo) || !isfinite(hi))
        return gp_error_set(err, GP_ERR_INVALID, "bspline: bad interval [%g, %g]", lo, hi);
    b->degree = degree;
    b->n = n;
    b->m = n + degree - 1;
    b->lo = lo;
    b->h = (hi - lo) / (n - 1);
    b->kl = b->ku = degree + 1;
    b->width = 2 * b->kl + b->ku + 1;
    b->lu = calloc((size_t)b->m * (size_t)b->width, sizeof *b->lu);
    b->piv = calloc((size_t)b->m, sizeof *b->piv);
    if (!b->lu || !b->piv) {
        gp_bspline_free(b);
        return gp_error_set(err, GP_ERR_NOMEM, "bspline: out of memory (%d nodes)", n);
    }
    fill_rows(b);
    gp_status st = factor(b, err);
    if (st != GP_OK)
        gp_bspline_free(b);
    return st;
}

void gp_bspline_free(gp_bspline *b) {
    if (!b)
        return;
    free(b->lu);
    free(b->piv);
    memset(b, 0, sizeof *b);
}

/* Solve in place for `count` interleaved right-hand sides: entry r of line l at y[r*ys + l]. */
void gp_bspline_solve_lines(const gp_bspline *b, int count, double *y, ptrdiff_t ys) {
    int m = b->m, kl = b->kl, ku = b->ku;
    for (int j = 0; j < m; j++) {
        double *yj = y + (ptrdiff_t)j * ys;
        int p = b->piv[j];
        if (p != j) {
            double *yp = y + (ptrdiff_t)p * ys;
            for (int l = 0; l < count; l++) {
                double tmp = yj[l];
                yj[l] = yp[l];
                yp[l] = tmp;
            }
        }
        int last = j + kl < m ? j + kl : m - 1;
        for (int i = j + 1; i <= last; i++) {
            double lij = BAND(b, i, j);
            if (lij == 0.0)
                continue;
            double *yi = y + (ptrdiff_t)i * ys;
            for (int l = 0; l < count; l++)
                yi[l] -= lij * yj[l];
        }
    }
    for (int j = m - 1; j >= 0; j--) {
        double *yj = y + (ptrdiff_t)j * ys;
        int cmax = j + kl + ku < m ? j + kl + ku : m - 1;
        for (int c = j + 1; c <= cmax; c++) {
            double u = BAND(b, j, c);
            if (u == 0.0)
                continue;
            const double *yc = y + (ptrdiff_t)c * ys;
            for (int l = 0; l < count; l++)
                yj[l] -= u * yc[l];
        }
        double inv = 1.0 / BAND(b, j, j);
        for (int l = 0; l < count; l++)
            yj[l] *= inv;
    }
}

void gp_bspline_coefficients_lines(const gp_bspline *b, int count, const double *f,
                                   ptrdiff_t fs, double *c, ptrdiff_t cs) {
    int half = (b->degree - 1) / 2;
    for (int r = 0; r < b->m; r++) {
        double *cr = c + (ptrdiff_t)r * cs;
        int i = r - half;
        if (i >= 0 && i < b->n)
            memcpy(cr, f + (ptrdiff_t)i * fs, (size_t)count * sizeof *cr);
        else
            memset(cr, 0, (size_t)count * sizeof *cr);
    }
    gp_bspline_solve_lines(b, count, c, cs);
}

void gp_bspline_coefficients(const gp_bspline *b, const double *f, ptrdiff_t fs, double *c,
                             ptrdiff_t cs) {
    int half = (b->degree - 1) / 2;
    for (int r = 0; r < b->m; r++) {
        int i = r - half;
        c[(ptrdiff_t)r * cs] = (i >= 0 && i < b->n) ? f[(ptrdiff_t)i * fs] : 0.0;
    }
    gp_bspline_solve_lines(b, 1, c, cs);
}

int gp_bspline_basis(const gp_bspline *b, double x, double *w) {
    double u = (x - b->lo) / b->h;
    double tol = 1e-9; /* in units of h: rounding of points computed on the box edge */
    if (!(u >= -tol && u <= (b->n - 1) + tol))
        return -1;
    int i = (int)floor(u);
    if (i < 0)
        i = 0;
    if (i > b->n - 2)
        i = b->n - 2;
    double t = u - i;
    if (t < 0.0)
        t = 0.0;
    if (t > 1.0)
        t = 1.0;
    gp_bspline_weights(b->degree, t, w);
    return i;
}

double gp_bspline_eval(const gp_bspline *b, const double *c, double x) {
    double w[GP_BSPLINE_MAX_DEGREE + 1];
    int a = gp_bspline_basis(b, x, w);
    if (a < 0)
        return 0.0;
    double s = 0.0;
    for (int q = 0; q <= b->degree; q++)
        s += w[q] * c[a + q];
    return s;
}

void gp_bspline_integrals(const gp_bspline *b, double x0, double x1, int p, double *out) {
    enum { NG = 5 }; /* exact for degree <= 9 = k + p at most */
    double gx[NG], gw[NG];
    if (gp_gauss_legendre(NG, gx, gw, NULL) != GP_OK)
        return;
    double hi = b->lo + (b->n - 1) * b->h;
    double a = x0 > b->lo ? x0 : b->lo, e = x1 < hi ? x1 : hi;
    if (!(e > a))
        return;
    int first = (int)floor((a - b->lo) / b->h), last = (int)floor((e - b->lo) / b->h);
    if (first < 0)
        first = 0;
    if (last > b->n - 2)
        last = b->n - 2;
    double w[GP_BSPLINE_MAX_DEGREE + 1];
    for (int i = first; i <= last; i++) {
        double xi = b->lo + i * b->h;
        double s0 = a > xi ? a : xi, s1 = e < xi + b->h ? e : xi + b->h;
        if (!(s1 > s0))
            continue;
        double mid = 0.5 * (s0 + s1), rad = 0.5 * (s1 - s0);
        for (int g = 0; g < NG; g++) {
            double x = mid + rad * gx[g];
            double t = (x - xi) / b->h;
            gp_bspline_weights(b->degree, t, w);
            double f = rad * gw[g] * (p == 0 ? 1.0 : p == 1 ? x : x * x);
            for (int q = 0; q <= b->degree; q++)
                out[i + q] += f * w[q];
        }
    }
}

gp_status gp_bspline_node_weights(const gp_bspline *b, double *w, gp_error *err) {
    double *integral = calloc((size_t)b->m, sizeof *integral);
    double *c = calloc((size_t)b->m, sizeof *c);
    double *e = calloc((size_t)b->n, sizeof *e);
    if (!integral || !c || !e) {
        free(integral);
        free(c);
        free(e);
        return gp_error_set(err, GP_ERR_NOMEM, "bspline: out of memory (node weights)");
    }
    gp_bspline_integrals(b, b->lo, b->lo + (b->n - 1) * b->h, 0, integral);
    for (int i = 0; i < b->n; i++) { /* the spline through the unit vector e_i */
        e[i] = 1.0;
        gp_bspline_coefficients(b, e, 1, c, 1);
        e[i] = 0.0;
        double s = 0.0;
        for (int a = 0; a < b->m; a++)
            s += integral[a] * c[a];
        w[i] = s;
    }
    free(integral);
    free(c);
    free(e);
    return GP_OK;
}
