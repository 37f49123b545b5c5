/* Peaks of the periodic steady density (bifurcation.h, gp_density_peaks_compute): the
 * density at phase 0 by the sweep's route (src/sweep/eval.c), put on the case's display grid,
 * and its local maxima, in the joint density (8-neighbourhood, the rule of
 * gp_sweep_count_peaks) and in the displacement marginal (2 neighbours). Their number and
 * positions over a parameter are the P-bifurcation map (docs/CHAOS.md §6). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/bifurcation.h"
#include "sweep/sweep_impl.h"

/* Insert (a, b, p) into the list of at most GP_PEAKS_MAX entries kept highest first. */
static void keep(double *xs, double *vs, double *ps, int *n, double x, double v, double p) {
    int k = *n < GP_PEAKS_MAX ? *n : GP_PEAKS_MAX;
    if (k == GP_PEAKS_MAX && !(p > ps[k - 1]))
        return;
    int at = k == GP_PEAKS_MAX ? k - 1 : k;
    while (at > 0 && ps[at - 1] < p) {
        xs[at] = xs[at - 1];
        if (vs)
            vs[at] = vs[at - 1];
        ps[at] = ps[at - 1];
        at--;
    }
    xs[at] = x;
    if (vs)
        vs[at] = v;
    ps[at] = p;
    if (*n < GP_PEAKS_MAX)
        (*n)++;
}

gp_status gp_density_peaks_compute(const gp_case *c, const gp_sweep_spec *s, int threads,
                                   const gp_progress *progress, gp_density_peaks *out,
                                   gp_error *err) {
    memset(out, 0, sizeof *out);
    double rec[GP_SWEEP_REC_COUNT];
    gp_pi *pi = NULL;
    long M = 0;
    gp_status st = gp_sweep_steady_density(c, s, threads, progress, &pi, &M, rec, NULL, 0, err);
    if (st != GP_OK)
        return st;
    out->stepped = rec[GP_SWEEP_STEPPED] != 0;
    gp_display d = {c->display.nx, c->display.nv, c->grid.x.lo, c->grid.x.hi, c->grid.v.lo,
                    c->grid.v.hi};
    const int nx = d.nx, nv = d.nv;
    double *p = malloc((size_t)nx * (size_t)nv * sizeof *p);
    double *marg = calloc((size_t)nx, sizeof *marg);
    if (!p || !marg) {
        free(p);
        free(marg);
        gp_pi_free(pi);
        return gp_error_set(err, GP_ERR_NOMEM, "density peaks: out of memory");
    }
    st = gp_pi_display(pi, &d, p, err);
    double mass, mean[2], cov[3], region[3];
    gp_pi_moments(pi, &mass, mean, cov, region);
    out->mass = mass;
    gp_pi_free(pi);
    if (st == GP_OK) {
        const double hx = (d.x_hi - d.x_lo) / nx, hv = (d.v_hi - d.v_lo) / nv;
        const double thr = s->peak_threshold;
        double top = -INFINITY;
        for (long i = 0; i < (long)nx * nv; i++)
            top = p[i] > top ? p[i] : top;
        out->n_joint = gp_sweep_count_peaks(p, nx, nv, thr);
        int kept = 0;
        for (int iv = 0; iv < nv && top > 0; iv++)
            for (int ix = 0; ix < nx; ix++) {
                const double q = p[(long)iv * nx + ix];
                if (!(q > thr * top))
                    continue;
                int peak = 1;
                for (int dv = -1; dv <= 1 && peak; dv++)
                    for (int dx = -1; dx <= 1 && peak; dx++) {
                        const int jx = ix + dx, jv = iv + dv;
                        if ((dx == 0 && dv == 0) || jx < 0 || jx >= nx || jv < 0 || jv >= nv)
                            continue;
                        const double r = p[(long)jv * nx + jx];
                        const int earlier = dv < 0 || (dv == 0 && dx < 0);
                        if (r > q || (earlier && r == q))
                            peak = 0;
                    }
                if (peak)
                    keep(out->joint_x, out->joint_v, out->joint_p, &kept, d.x_lo + (ix + 0.5) * hx,
                         d.v_lo + (iv + 0.5) * hv, q);
            }
        /* the displacement marginal: p(x) = sum over v of p(x, v) hv */
        double mtop = -INFINITY;
        for (int ix = 0; ix < nx; ix++) {
            for (int iv = 0; iv < nv; iv++)
                marg[ix] += p[(long)iv * nx + ix] * hv;
            mtop = marg[ix] > mtop ? marg[ix] : mtop;
        }
        int mk = 0, count = 0;
        for (int ix = 0; ix < nx && mtop > 0; ix++) {
            const double q = marg[ix];
            if (!(q > thr * mtop))
                continue;
            /* a peak: not below either neighbour, above the left one (a plateau once) */
            if ((ix > 0 && !(q > marg[ix - 1])) || (ix + 1 < nx && marg[ix + 1] > q))
                continue;
            count++;
            keep(out->marginal_x, NULL, out->marginal_p, &mk, d.x_lo + (ix + 0.5) * hx, 0.0, q);
        }
        out->n_marginal = count;
    }
    free(p);
    free(marg);
    return st;
}
