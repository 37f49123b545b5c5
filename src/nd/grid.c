/* The tensor grid and the density array of the d-dimensional engine (gearpi/nd.h). */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/nd.h"
#include "nd/dense.h"

gp_status gp_nd_grid_init(gp_nd_grid *g, int d, const double *lo, const double *hi,
                          const int *n, gp_error *err) {
    if (!g || !lo || !hi || !n || d < 1 || d > GP_ND_MAX_DIM)
        return gp_error_set(err, GP_ERR_INVALID, "nd grid: dimension %d outside 1..%d", d,
                            GP_ND_MAX_DIM);
    memset(g, 0, sizeof *g);
    g->d = d;
    long size = 1;
    for (int a = 0; a < d; a++) {
        if (n[a] < 8 || !(lo[a] < hi[a]) || !isfinite(lo[a]) || !isfinite(hi[a]))
            return gp_error_set(err, GP_ERR_INVALID,
                                "nd grid: axis %d needs n >= 8 and lo < hi (n %d, %g .. %g)", a,
                                n[a], lo[a], hi[a]);
        if (size > (1L << 40) / n[a])
            return gp_error_set(err, GP_ERR_INVALID, "nd grid: more than 2^40 nodes");
        g->n[a] = n[a];
        g->lo[a] = lo[a];
        g->hi[a] = hi[a];
        g->h[a] = (hi[a] - lo[a]) / (n[a] - 1);
        g->stride[a] = size;
        size *= n[a];
    }
    g->size = size;
    return GP_OK;
}

double gp_nd_cell_volume(const gp_nd_grid *g) {
    double v = 1.0;
    for (int a = 0; a < g->d; a++)
        v *= g->h[a];
    return v;
}

double *gp_nd_alloc(const gp_nd_grid *g, gp_error *err) {
    size_t bytes = sizeof(double) * (size_t)g->size;
    bytes = (bytes + 63) / 64 * 64;
    double *p = aligned_alloc(64, bytes);
    if (!p) {
        gp_error_set(err, GP_ERR_NOMEM, "nd density: out of memory for %ld nodes", g->size);
        return NULL;
    }
    memset(p, 0, bytes);
    return p;
}

void gp_nd_free(double *p) { free(p); }

gp_status gp_nd_gaussian(const gp_nd_grid *g, const double *mean, const double *cov,
                         double *p, int threads, gp_error *err) {
    int d = g->d;
    double l[GP_ND_MAX_DIM * GP_ND_MAX_DIM];
    if (gp_nd_cholesky(d, cov, l) != 0)
        return gp_error_set(err, GP_ERR_INVALID, "nd Gaussian: covariance not positive definite");
    double logdet = 0.0;
    for (int a = 0; a < d; a++)
        logdet += 2.0 * log(l[a * d + a]);
    double norm = exp(-0.5 * (d * log(2.0 * 3.14159265358979323846) + logdet));
    long rows = g->size / g->n[0];
#pragma omp parallel for schedule(static) num_threads(threads > 0 ? threads : omp_get_max_threads())
    for (long r = 0; r < rows; r++) {
        double dz[GP_ND_MAX_DIM], y[GP_ND_MAX_DIM];
        long base = r * g->n[0];
        for (int a = 1; a < d; a++)
            dz[a] = gp_nd_coord(g, a, (base / g->stride[a]) % g->n[a]) - mean[a];
        for (long i = 0; i < g->n[0]; i++) {
            dz[0] = gp_nd_coord(g, 0, i) - mean[0];
            double q = 0.0;
            for (int a = 0; a < d; a++) { /* y = L^-1 dz */
                double s = dz[a];
                for (int k = 0; k < a; k++)
                    s -= l[a * d + k] * y[k];
                y[a] = s / l[a * d + a];
                q += y[a] * y[a];
            }
            p[base + i] = norm * exp(-0.5 * q);
        }
    }
    return GP_OK;
}
