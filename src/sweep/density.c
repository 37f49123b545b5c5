/* What a sweep reads off one density (sweep.h): the number of peaks (local maxima of the
 * display density above a fraction of its maximum, 8-neighbourhood, plateaus counted once),
 * the probability near given states (a quadrature sum over the points within a radius),
 * and the mesh force whose moments are the dynamic load (MODELS.md §2.1, 2.2). */
#include <math.h>

#include "gearpi/sweep.h"

int gp_sweep_count_peaks(const double *p, int nx, int nv, double threshold) {
    if (!p || nx < 1 || nv < 1)
        return 0;
    double top = -INFINITY;
    for (long i = 0; i < (long)nx * nv; i++)
        if (p[i] > top)
            top = p[i];
    if (!(top > 0.0))
        return 0;
    double level = threshold * top;
    int count = 0;
    for (int iv = 0; iv < nv; iv++)
        for (int ix = 0; ix < nx; ix++) {
            double c = p[(long)iv * nx + ix];
            if (!(c > level) || (threshold <= 0.0 && !(c > 0.0)))
                continue;
            int peak = 1;
            for (int dv = -1; dv <= 1 && peak; dv++)
                for (int dx = -1; dx <= 1 && peak; dx++) {
                    int jx = ix + dx, jv = iv + dv;
                    if ((dx == 0 && dv == 0) || jx < 0 || jx >= nx || jv < 0 || jv >= nv)
                        continue;
                    double q = p[(long)jv * nx + jx];
                    int earlier = dv < 0 || (dv == 0 && dx < 0);
                    if (q > c || (earlier && q == c))
                        peak = 0;
                }
            count += peak;
        }
    return count;
}

double gp_sweep_mass_near(int n, const double *x, const double *v, const double *w,
                          const double *p, const gp_state *centres, int n_centres,
                          double radius) {
    double r2 = radius * radius, sum = 0.0;
    for (int j = 0; j < n; j++) {
        for (int k = 0; k < n_centres; k++) {
            double dx = x[j] - centres[k].x, dv = v[j] - centres[k].v;
            if (dx * dx + dv * dv <= r2) {
                sum += w[j] * p[j];
                break;
            }
        }
    }
    return sum;
}

double gp_sweep_mesh_force(const gp_model *m, double t, double x) {
    return gp_model_mesh_force(m, t, x);
}
