/* Cell averages of the quintic B-spline interpolant of node values (core/cell_average.h):
 * the engine's prefilter on one line with zero nodes beyond each end (6, the engine's own
 * padding, and more where another axis's bins reach further), then the 7-tap stencil of the degree-6
 * B-spline's integer values, or the closed-form integrals of B5 over another axis's bins.
 * The first pole's recursions are exact for zero-continued data; the second starts on the
 * first's output, which does not vanish beyond the box, so the coefficients at the end
 * nodes depend on the padding (3.5e-8 of the end values between 3 and 5 nodes, falling
 * like 0.043^i inwards; where a density has its tails: immaterial). */
#include "core/cell_average.h"

#include <math.h>
#include <stdlib.h>

/* The quintic B-spline's interpolation poles (the engine's, src/nd/quintic.h: the roots
 * inside the unit circle of z^4 + 26 z^3 + 66 z^2 + 26 z + 1) and the filter's gain
 * prod (1 - z)(1 - 1/z). */
#define Z1 (-0.43057534709997379)
#define Z2 (-0.043096288203264653)
#define GAIN ((1.0 - Z1) * (1.0 - 1.0 / Z1) * (1.0 - Z2) * (1.0 - 1.0 / Z2))
#define HALF 3 /* the stencil's half width */
#define PAD 6  /* coefficients kept beyond each end, as the engine's (|z1|^6 = 6e-3) */

const double gp_cell_stencil[7] = {1.0 / 46080.0,     722.0 / 46080.0,   10543.0 / 46080.0,
                                   23548.0 / 46080.0, 10543.0 / 46080.0, 722.0 / 46080.0,
                                   1.0 / 46080.0};

void gp_quintic_coeffs(const double *data, long n, long s, long pad, double *c, long cs) {
    const long np = n + 2 * pad;
    for (long k = 0; k < np; k++)
        c[k * cs] = (k >= pad && k < pad + n) ? GAIN * data[(k - pad) * s] : 0.0;
    const double z[2] = {Z1, Z2};
    for (int q = 0; q < 2; q++) {
        const double zq = z[q];
        for (long k = 1; k < np; k++)
            c[k * cs] = fma(zq, c[(k - 1) * cs], c[k * cs]);
        c[(np - 1) * cs] *= zq / (zq * zq - 1.0);
        for (long k = np - 2; k >= 0; k--)
            c[k * cs] = fma(zq, c[(k + 1) * cs], -zq * c[k * cs]);
    }
}

static void line_coeffs(const double *data, long n, long s, double *c, long cs) {
    gp_quintic_coeffs(data, n, s, PAD, c, cs);
}

/* out[i os] = sum_m A(m) c[(i + PAD - m) cs] for i < n. */
static void stencil(const double *c, long n, long cs, double *out, long os) {
    for (long i = 0; i < n; i++) {
        double s = 0.0;
        for (int m = -HALF; m <= HALF; m++)
            s += gp_cell_stencil[m + HALF] * c[(i + PAD - m) * cs];
        out[i * os] = s;
    }
}

gp_status gp_cell_averages_line(const double *p, long n, double *out, gp_error *err) {
    double *c = malloc(sizeof *c * (size_t)(n + 2 * PAD));
    if (!c)
        return gp_error_set(err, GP_ERR_NOMEM, "cell averages: out of memory (%ld values)", n);
    line_coeffs(p, n, 1, c, 1);
    stencil(c, n, 1, out, 1);
    free(c);
    return GP_OK;
}

gp_status gp_cell_averages_pair(const double *p, long na, long nb, double *out, gp_error *err) {
    const long pa = na + 2 * PAD, pb = nb + 2 * PAD;
    double *c = malloc(sizeof *c * (size_t)(pa * pb + na * pb));
    if (!c)
        return gp_error_set(err, GP_ERR_NOMEM, "cell averages: out of memory (%ld x %ld values)",
                            na, nb);
    double *t = c + pa * pb; /* na x pb: averaged along a, coefficients along b */
    for (long j = 0; j < nb; j++) /* along a for every b node: c[k + pa (j + PAD)] */
        line_coeffs(p + na * j, na, 1, c + pa * (j + PAD), 1);
    for (long k = 0; k < pa; k++) { /* then along b, column k in place (via t as scratch) */
        for (long l = 0; l < nb; l++)
            t[l] = c[k + pa * (l + PAD)];
        line_coeffs(t, nb, 1, c + k, pa);
    }
    for (long l = 0; l < pb; l++)
        stencil(c + pa * l, na, 1, t + na * l, 1);
    for (long i = 0; i < na; i++)
        stencil(t + i, nb, na, out + i, na);
    free(c);
    return GP_OK;
}

/* The centred quintic B-spline's integral from -3 to t: (1/720) sum_k (-1)^k C(6, k)
 * (t + 3 - k)_+^6, evaluated for t <= 0 (terms below 1) and by symmetry, 1 - I(-t), above. */
static double b5_integral(double t) {
    if (t > 0.0)
        return 1.0 - b5_integral(-t);
    static const double binom[7] = {1, 6, 15, 20, 15, 6, 1};
    double s = 0.0;
    for (int k = 0; k < 7; k++) {
        double u = t + 3.0 - k;
        if (u <= 0.0)
            break;
        double u2 = u * u, u6 = u2 * u2 * u2;
        s += (k & 1 ? -binom[k] : binom[k]) * u6;
    }
    return s / 720.0;
}

/* Coefficient padding that covers dst's bins: 3 nodes beyond the farthest bin edge. */
static long onto_pad(gp_cell_axis src, gp_cell_axis dst) {
    double hi = src.lo + (src.n - 1) * src.h;
    double below = src.lo - (dst.lo - dst.h / 2), above = dst.lo + (dst.n - 1) * dst.h + dst.h / 2 - hi;
    double beyond = fmax(0.0, fmax(below, above)) / src.h;
    return PAD + (long)ceil(beyond);
}

/* w[k np + j] = (h / h') int over dst bin k of B5((x - x_j) / h) dx, node j - pad. */
static void onto_weights(gp_cell_axis src, gp_cell_axis dst, long pad, double *w) {
    const long np = src.n + 2 * pad;
    for (long k = 0; k < dst.n; k++) {
        double e0 = dst.lo + (k - 0.5) * dst.h, e1 = e0 + dst.h;
        for (long j = 0; j < np; j++) {
            double xj = src.lo + (j - pad) * src.h;
            double u0 = (e0 - xj) / src.h, u1 = (e1 - xj) / src.h;
            w[k * np + j] = (u1 <= -3.0 || u0 >= 3.0)
                                ? 0.0
                                : src.h / dst.h * (b5_integral(fmin(u1, 3.0)) -
                                                   b5_integral(fmax(u0, -3.0)));
        }
    }
}

gp_status gp_cell_averages_onto_line(const double *p, gp_cell_axis src, gp_cell_axis dst,
                                     double *out, gp_error *err) {
    long pad = onto_pad(src, dst), np = src.n + 2 * pad;
    double *c = malloc(sizeof *c * (size_t)(np + np * dst.n));
    if (!c)
        return gp_error_set(err, GP_ERR_NOMEM, "cell averages: out of memory (%ld values)",
                            src.n);
    double *w = c + np;
    gp_quintic_coeffs(p, src.n, 1, pad, c, 1);
    onto_weights(src, dst, pad, w);
    for (long k = 0; k < dst.n; k++) {
        double s = 0.0;
        for (long j = 0; j < np; j++)
            s += w[k * np + j] * c[j];
        out[k] = s;
    }
    free(c);
    return GP_OK;
}

gp_status gp_cell_averages_onto_pair(const double *p, gp_cell_axis src_a, gp_cell_axis src_b,
                                     gp_cell_axis dst_a, gp_cell_axis dst_b, double *out,
                                     gp_error *err) {
    long pad_a = onto_pad(src_a, dst_a), pad_b = onto_pad(src_b, dst_b);
    long pa = src_a.n + 2 * pad_a, pb = src_b.n + 2 * pad_b;
    size_t need = (size_t)(pa * pb + (pa > pb ? pa : pb) + dst_a.n * pa + dst_b.n * pb +
                           dst_a.n * pb);
    double *c = malloc(sizeof *c * need);
    if (!c)
        return gp_error_set(err, GP_ERR_NOMEM, "cell averages: out of memory (%ld x %ld values)",
                            src_a.n, src_b.n);
    double *col = c + pa * pb, *wa = col + (pa > pb ? pa : pb), *wb = wa + dst_a.n * pa;
    double *t = wb + dst_b.n * pb; /* dst_a.n x pb */
    for (long l = 0; l < pb; l++) /* zero rows of b's padding, then along a on each b node */
        for (long k = 0; k < pa; k++)
            c[k + pa * l] = 0.0;
    for (long j = 0; j < src_b.n; j++)
        gp_quintic_coeffs(p + src_a.n * j, src_a.n, 1, pad_a, c + pa * (j + pad_b), 1);
    for (long k = 0; k < pa; k++) { /* along b, column k */
        for (long l = 0; l < src_b.n; l++)
            col[l] = c[k + pa * (l + pad_b)];
        gp_quintic_coeffs(col, src_b.n, 1, pad_b, c + k, pa);
    }
    onto_weights(src_a, dst_a, pad_a, wa);
    onto_weights(src_b, dst_b, pad_b, wb);
    for (long l = 0; l < pb; l++) /* t[i + dst_a.n l] = sum_k wa[i, k] c[k, l] */
        for (long i = 0; i < dst_a.n; i++) {
            double s = 0.0;
            for (long k = 0; k < pa; k++)
                s += wa[i * pa + k] * c[k + pa * l];
            t[i + dst_a.n * l] = s;
        }
    for (long m = 0; m < dst_b.n; m++)
        for (long i = 0; i < dst_a.n; i++) {
            double s = 0.0;
            for (long l = 0; l < pb; l++)
                s += wb[m * pb + l] * t[i + dst_a.n * l];
            out[i + dst_a.n * m] = s;
        }
    free(c);
    return GP_OK;
}
