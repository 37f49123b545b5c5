/* Outputs of the d-dimensional engine as reductions over the density (gearpi/nd.h):
 * mass, mean, covariance, 1-D and 2-D marginals. The rows (fibers of axis 0) are cut
 * into CHUNKS fixed chunks, each summed in order into its own partial result, and the
 * partials are added in chunk order: the bits do not depend on the thread count. */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/nd.h"

#define CHUNKS 64

static int threads_of(int threads) { return threads > 0 ? threads : omp_get_max_threads(); }

static long chunk_start(long rows, int nch, int c) { return (long)((double)rows * c / nch); }

gp_status gp_nd_moments(const gp_nd_grid *g, const double *p, double *mass, double *mean,
                        double *cov, int threads, gp_error *err) {
    if (!g || !p)
        return gp_error_set(err, GP_ERR_INVALID, "nd moments: no grid or density");
    int d = g->d, dd = d * d;
    long n0 = g->n[0], rows = g->size / n0;
    int nch = rows < CHUNKS ? (int)rows : CHUNKS;
    int width = 1 + d + dd;
    double *part = calloc((size_t)(nch * width), sizeof *part);
    if (!part)
        return gp_error_set(err, GP_ERR_NOMEM, "nd moments: out of memory");
    double centre[GP_ND_MAX_DIM];
    for (int a = 0; a < d; a++)
        centre[a] = 0.5 * (g->lo[a] + g->hi[a]);
#pragma omp parallel for schedule(static) num_threads(threads_of(threads))
    for (int c = 0; c < nch; c++) {
        double *s0 = part + (size_t)c * width, *s1 = s0 + 1, *s2 = s1 + d, y[GP_ND_MAX_DIM];
        for (long r = chunk_start(rows, nch, c); r < chunk_start(rows, nch, c + 1); r++) {
            long base = r * n0;
            const double *row = p + base;
            double r0 = 0.0, r1 = 0.0, r2 = 0.0;
            for (long i = 0; i < n0; i++) {
                double y0 = gp_nd_coord(g, 0, i) - centre[0], w = row[i];
                r0 += w;
                r1 += w * y0;
                r2 += w * y0 * y0;
            }
            for (int a = 1; a < d; a++)
                y[a] = gp_nd_coord(g, a, (base / g->stride[a]) % g->n[a]) - centre[a];
            s0[0] += r0;
            s1[0] += r1;
            s2[0] += r2;
            for (int a = 1; a < d; a++) {
                s1[a] += r0 * y[a];
                s2[a] += r1 * y[a]; /* (0, a) */
                for (int b = 1; b <= a; b++)
                    s2[a * d + b] += r0 * y[a] * y[b];
            }
        }
    }
    double tot[1 + GP_ND_MAX_DIM + GP_ND_MAX_DIM * GP_ND_MAX_DIM] = {0};
    for (int c = 0; c < nch; c++)
        for (int k = 0; k < width; k++)
            tot[k] += part[(size_t)c * width + k];
    free(part);
    double vol = gp_nd_cell_volume(g), m0 = tot[0];
    if (mass)
        *mass = m0 * vol;
    double mu[GP_ND_MAX_DIM];
    for (int a = 0; a < d; a++)
        mu[a] = m0 != 0.0 ? tot[1 + a] / m0 : 0.0;
    if (mean)
        for (int a = 0; a < d; a++)
            mean[a] = mu[a] + centre[a];
    if (cov) {
        const double *s2 = tot + 1 + d;
        for (int a = 0; a < d; a++)
            for (int b = 0; b <= a; b++) {
                /* s2 holds (a, 0) at [a] for a >= 1, (0, 0) at [0], (a, b >= 1) at [a d + b] */
                double raw = b == 0 ? s2[a] : s2[a * d + b];
                double v = m0 != 0.0 ? raw / m0 - mu[a] * mu[b] : 0.0;
                cov[a * d + b] = cov[b * d + a] = v;
            }
    }
    return GP_OK;
}

/* Shared by both marginals: out[ia + na ib] over axes a, b (b = -1: 1-D). */
static gp_status marginal(const gp_nd_grid *g, const double *p, int a, int b, double *out,
                          int threads, gp_error *err) {
    long n0 = g->n[0], rows = g->size / n0;
    long na = g->n[a], nb = b >= 0 ? g->n[b] : 1, m = na * nb;
    int nch = rows < CHUNKS ? (int)rows : CHUNKS;
    double *part = calloc((size_t)nch * (size_t)m, sizeof *part);
    if (!part)
        return gp_error_set(err, GP_ERR_NOMEM, "nd marginal: out of memory");
#pragma omp parallel for schedule(static) num_threads(threads_of(threads))
    for (int c = 0; c < nch; c++) {
        double *o = part + (size_t)c * m;
        for (long r = chunk_start(rows, nch, c); r < chunk_start(rows, nch, c + 1); r++) {
            long base = r * n0;
            const double *row = p + base;
            long ia = a == 0 ? 0 : (base / g->stride[a]) % na;
            long ib = b <= 0 ? 0 : (base / g->stride[b]) % nb;
            if (a == 0) {
                double *dst = o + ib * na;
                for (long i = 0; i < n0; i++)
                    dst[i] += row[i];
            } else if (b == 0) {
                for (long i = 0; i < n0; i++)
                    o[ia + na * i] += row[i];
            } else {
                double s = 0.0;
                for (long i = 0; i < n0; i++)
                    s += row[i];
                o[ia + na * ib] += s;
            }
        }
    }
    double scale = gp_nd_cell_volume(g) / g->h[a] / (b >= 0 ? g->h[b] : 1.0);
    for (long k = 0; k < m; k++) {
        double s = 0.0;
        for (int c = 0; c < nch; c++)
            s += part[(size_t)c * m + k];
        out[k] = s * scale;
    }
    free(part);
    return GP_OK;
}

gp_status gp_nd_marginal1(const gp_nd_grid *g, const double *p, int a, double *out, int threads,
                          gp_error *err) {
    if (!g || !p || !out || a < 0 || a >= g->d)
        return gp_error_set(err, GP_ERR_INVALID, "nd marginal: axis %d outside 0..d-1", a);
    return marginal(g, p, a, -1, out, threads, err);
}

gp_status gp_nd_marginal2(const gp_nd_grid *g, const double *p, int a, int b, double *out,
                          int threads, gp_error *err) {
    if (!g || !p || !out || a < 0 || a >= g->d || b < 0 || b >= g->d || a == b)
        return gp_error_set(err, GP_ERR_INVALID, "nd marginal: axes %d, %d not two of 0..d-1", a,
                            b);
    return marginal(g, p, a, b, out, threads, err);
}
