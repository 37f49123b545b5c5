/* Deterministic time histories (MODELS.md §4): the state at chosen instants of one
 * trajectory, obtained by advancing the hybrid flow (gp_model_flow: adaptive RK 4(5)
 * with event location) from one instant to the next. */
#include "det/det_impl.h"
#include "gearpi/det.h"

#include <math.h>
#include <stddef.h>

double gp_det_snap_time(const gp_model *m, double t) {
    const double eps = 1e-12 * (1.0 + fabs(t));
    double sw[2];
    int n = gp_model_switch_times(m, t - eps, t + eps, sw, 2);
    return n > 0 ? sw[0] : t;
}

gp_status gp_det_flow(const gp_model *m, const gp_flow_opts *o, double ta, double tb, gp_state *s,
                      gp_error *err) {
    ta = gp_det_snap_time(m, ta);
    tb = gp_det_snap_time(m, tb);
    return ta == tb ? GP_OK : gp_model_flow(m, o, ta, tb, s, NULL, err);
}

gp_status gp_det_states_at(const gp_model *m, const gp_flow_opts *o, double t0, gp_state start,
                           long n, const double *times, gp_state *out, gp_error *err) {
    if (!m || !o || n < 0 || (n > 0 && (!times || !out)))
        return gp_error_set(err, GP_ERR_INVALID, "det: missing model, options or arrays");
    if (!isfinite(t0) || !isfinite(start.x) || !isfinite(start.v))
        return gp_error_set(err, GP_ERR_INVALID, "det: start time and state must be finite");
    const double slack = 1e-12 * (1.0 + fabs(t0));
    gp_state s = start;
    double t = t0;
    for (long i = 0; i < n; i++) {
        double ti = times[i];
        if (!isfinite(ti))
            return gp_error_set(err, GP_ERR_INVALID, "det: sample time %ld is not finite", i);
        if (ti < t0 - slack)
            return gp_error_set(err, GP_ERR_INVALID,
                                "det: sample time %.17g lies before the start time %.17g", ti, t0);
        if (ti < t) {
            if (t > t0)
                return gp_error_set(err, GP_ERR_INVALID,
                                    "det: sample times must be non-decreasing (%.17g after %.17g)",
                                    ti, t);
            ti = t; /* below t0 by rounding only */
        }
        if (ti > t) {
            gp_status st = gp_det_flow(m, o, t, ti, &s, err);
            if (st != GP_OK)
                return gp_error_prefix(err, "deterministic response from t = %.17g to %.17g", t,
                                       ti);
            t = ti;
        }
        out[i] = s;
    }
    return GP_OK;
}

gp_status gp_det_trajectory(const gp_model *m, const gp_flow_opts *o, double t0, double t1,
                            gp_state start, long n, double *t, gp_state *out, gp_error *err) {
    if (n < 2 || !out)
        return gp_error_set(err, GP_ERR_INVALID, "det: a time history needs at least 2 samples");
    if (!isfinite(t0) || !isfinite(t1) || !(t1 > t0))
        return gp_error_set(err, GP_ERR_INVALID, "det: time history needs t0 < t1 (%g, %g)", t0,
                            t1);
    const double h = (t1 - t0) / (double)(n - 1);
    gp_state s = start;
    double tc = t0;
    out[0] = s;
    if (t)
        t[0] = t0;
    for (long i = 1; i < n; i++) {
        double ti = i == n - 1 ? t1 : t0 + (double)i * h;
        gp_status st = gp_det_flow(m, o, tc, ti, &s, err);
        if (st != GP_OK)
            return gp_error_prefix(err, "deterministic response from t = %.17g to %.17g", tc, ti);
        tc = ti;
        out[i] = s;
        if (t)
            t[i] = ti;
    }
    return GP_OK;
}
