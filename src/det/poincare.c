/* Stroboscopic Poincaré sections (MODELS.md §4): the states at t = kT of one trajectory of
 * the T-periodic system, one flow of a period at a time (gp_model_flow). */
#include "det/det_impl.h"
#include "gearpi/det.h"

#include <math.h>
#include <stddef.h>

long gp_det_poincare_range(double period, double t0, double t1, long *k_first) {
    if (k_first)
        *k_first = 0;
    if (!(period > 0) || !isfinite(t0) || !isfinite(t1) || t1 < t0)
        return 0;
    /* t/T carries a relative rounding error of a few ulp: allow 1e-12 periods of slack. */
    double a = t0 / period, b = t1 / period;
    long k0 = (long)ceil(a - 1e-12 * (1.0 + fabs(a)));
    long k1 = (long)floor(b + 1e-12 * (1.0 + fabs(b)));
    if (k_first)
        *k_first = k0;
    return k1 >= k0 ? k1 - k0 + 1 : 0;
}

gp_status gp_det_poincare(const gp_model *m, const gp_flow_opts *o, double t0, gp_state start,
                          long k_first, long n, double *t, gp_state *out, gp_error *err) {
    if (!m || !o || n < 0 || (n > 0 && !out))
        return gp_error_set(err, GP_ERR_INVALID, "poincare: missing model, options or arrays");
    const double T = gp_model_period(m);
    if (!(T > 0) || !isfinite(T))
        return gp_error_set(err, GP_ERR_INVALID, "poincare: the model has no finite period");
    if (n > 0 && (double)k_first * T < t0 - 1e-12 * (1.0 + fabs(t0)))
        return gp_error_set(err, GP_ERR_INVALID,
                            "poincare: first section time %ld T lies before the start %.17g",
                            k_first, t0);
    gp_state s = start;
    double tc = t0;
    for (long i = 0; i < n; i++) {
        double ti = (double)(k_first + i) * T;
        if (ti > tc) {
            gp_status st = gp_det_flow(m, o, tc, ti, &s, err);
            if (st != GP_OK)
                return gp_error_prefix(err, "Poincare section from t = %.17g to %.17g", tc, ti);
            tc = ti;
        }
        out[i] = s;
        if (t)
            t[i] = ti;
    }
    return GP_OK;
}
