/* Cell averages of the quintic B-spline interpolant of node values (core/cell_average.h):
 * the engine's prefilter on one line with 3 zero nodes beyond each end (the recursions'
 * initial values for zero-continued data are exact, so the coefficients of the nodes
 * -3 .. n + 2, all the stencil reads, are those of the whole line), then the 7-tap stencil
 * of the degree-6 B-spline's integer values. */
#include "core/cell_average.h"

#include <math.h>
#include <stdlib.h>

/* The quintic B-spline's interpolation poles (the engine's, src/nd/quintic.h: the roots
 * inside the unit circle of z^4 + 26 z^3 + 66 z^2 + 26 z + 1) and the filter's gain
 * prod (1 - z)(1 - 1/z). */
#define Z1 (-0.43057534709997379)
#define Z2 (-0.043096288203264653)
#define GAIN ((1.0 - Z1) * (1.0 - 1.0 / Z1) * (1.0 - Z2) * (1.0 - 1.0 / Z2))
#define PAD 3 /* the stencil's half width */

const double gp_cell_stencil[7] = {1.0 / 46080.0,     722.0 / 46080.0,   10543.0 / 46080.0,
                                   23548.0 / 46080.0, 10543.0 / 46080.0, 722.0 / 46080.0,
                                   1.0 / 46080.0};

/* Coefficients of n values (stride s) into c[k cs], k = 0 .. n + 2 PAD - 1, node k - PAD. */
static void line_coeffs(const double *data, long n, long s, double *c, long cs) {
    const long np = n + 2 * PAD;
    for (long k = 0; k < np; k++)
        c[k * cs] = (k >= PAD && k < PAD + n) ? GAIN * data[(k - PAD) * s] : 0.0;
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

/* out[i os] = sum_m A(m) c[(i + PAD - m) cs] for i < n. */
static void stencil(const double *c, long n, long cs, double *out, long os) {
    for (long i = 0; i < n; i++) {
        double s = 0.0;
        for (int m = -PAD; m <= PAD; m++)
            s += gp_cell_stencil[m + PAD] * c[(i + PAD - m) * cs];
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
