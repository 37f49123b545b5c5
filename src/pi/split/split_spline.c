/* The interpolant of the split scheme's density (split_spline.h). */
#include <math.h>

#include "nd/quintic.h"
#include "pi/split/split_spline.h"

#define PAD GP_SPLIT_PAD

long gp_split_coefficient_count(const gp_nd_grid *g) {
    return (long)(g->n[0] + 2 * PAD) * (g->n[1] + 2 * PAD);
}

/* Quintic coefficients of one line of n values (stride), continued by zeros, into
 * c[0 .. n + 2 PAD) (coefficient k of the line at c[k + PAD]): the recursions of the
 * engine's passes with their exact starts for zero-continued data. */
void gp_split_line_coefficients(const double *src, long stride, int n, double *c) {
    const double gain = (1.0 - GP_ND_Z1) * (1.0 - 1.0 / GP_ND_Z1) * (1.0 - GP_ND_Z2) *
                        (1.0 - 1.0 / GP_ND_Z2);
    const double z[2] = {GP_ND_Z1, GP_ND_Z2};
    int np = n + 2 * PAD;
    for (int k = 0; k < np; k++)
        c[k] = k >= PAD && k < PAD + n ? gain * src[(long)(k - PAD) * stride] : 0.0;
    for (int q = 0; q < 2; q++) {
        double zq = z[q];
        for (int k = 1; k < np; k++)
            c[k] = fma(zq, c[k - 1], c[k]);
        c[np - 1] *= zq / (zq * zq - 1.0);
        for (int k = np - 2; k >= 0; k--)
            c[k] = fma(zq, c[k + 1], -zq * c[k]);
    }
}

void gp_split_coefficients(const gp_nd_grid *g, const double *p, double *coef) {
    int nx = g->n[0], nv = g->n[1], mx = nx + 2 * PAD, mv = nv + 2 * PAD;
    for (long a = 0; a < (long)mx * mv; a++)
        coef[a] = 0.0;
    for (int iv = 0; iv < nv; iv++)
        gp_split_line_coefficients(p + (long)iv * nx, 1, nx, coef + (long)(iv + PAD) * mx);
    /* along v, column by column in place: the column's nv data rows are PAD .. PAD + nv */
    for (int ix = 0; ix < mx; ix++) {
        double *col = coef + ix;
        double c[4096 + 2 * PAD], d[4096];
        if (nv > 4096)
            return; /* refused by the scheme (cells_v < 4096) */
        for (int iv = 0; iv < nv; iv++)
            d[iv] = col[(long)(iv + PAD) * mx];
        gp_split_line_coefficients(d, 1, nv, c);
        for (int iv = 0; iv < mv; iv++)
            col[(long)iv * mx] = c[iv];
    }
}

double gp_split_value(const gp_nd_grid *g, const double *coef, double x, double v) {
    if (!(x >= g->lo[0] && x <= g->hi[0] && v >= g->lo[1] && v <= g->hi[1]))
        return 0.0;
    int mx = g->n[0] + 2 * PAD, mv = g->n[1] + 2 * PAD;
    double ux = (x - g->lo[0]) / g->h[0], uv = (v - g->lo[1]) / g->h[1];
    double fx = floor(ux), fv = floor(uv), wx[6], wv[6];
    gp_nd_weights5(ux - fx, wx);
    gp_nd_weights5(uv - fv, wv);
    int ix = (int)fx - 2 + PAD, iv = (int)fv - 2 + PAD;
    double sum = 0.0;
    for (int b = 0; b < 6; b++) {
        int jv = iv + b;
        if (jv < 0 || jv >= mv)
            continue;
        double row = 0.0;
        for (int a = 0; a < 6; a++) {
            int jx = ix + a;
            if (jx >= 0 && jx < mx)
                row += wx[a] * coef[(long)jv * mx + jx];
        }
        sum += wv[b] * row;
    }
    return sum;
}

/* The spline at u (node units) from the line's coefficients. */
static double line_value(const double *c, int n, double u) {
    double fu = floor(u), w[6];
    gp_nd_weights5(u - fu, w);
    int i0 = (int)fu - 2 + PAD;
    double sum = 0.0;
    for (int t = 0; t < 6; t++)
        if (i0 + t >= 0 && i0 + t < n + 2 * PAD)
            sum += w[t] * c[i0 + t];
    return sum;
}

double gp_split_line_integral(const double *c, int n, double lo, double h, double a, double b) {
    /* 3-point Gauss-Legendre on every knot interval met: exact for the quintic pieces */
    static const double gx[3] = {-0.77459666924148338, 0.0, 0.77459666924148338};
    static const double gw[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
    double ua = (a - lo) / h, ub = (b - lo) / h, first = -PAD - 3.0, last = n - 1 + PAD + 3.0;
    if (ua < first)
        ua = first;
    if (ub > last)
        ub = last;
    double sum = 0.0;
    for (double k = floor(ua); k < ub; k += 1.0) {
        double x0 = fmax(k, ua), x1 = fmin(k + 1.0, ub);
        if (!(x1 > x0))
            continue;
        double mid = 0.5 * (x0 + x1), half = 0.5 * (x1 - x0);
        for (int q = 0; q < 3; q++)
            sum += half * gw[q] * line_value(c, n, mid + half * gx[q]);
    }
    return h * sum;
}
