/* The velocity kick of the split scheme at a fixed displacement (split_kick.h). */
#include <math.h>
#include <string.h>

#include "gearpi/model.h"
#include "pi/split/split_kick.h"

gp_status gp_split_kick_init(gp_split_kick *k, const gp_model *m, double x_lo, double x_hi,
                             gp_error *err) {
    memset(k, 0, sizeof *k);
    k->model = *m;
    k->period = gp_model_period(m);
    if (!(k->period > 0.0) || !isfinite(k->period))
        k->period = 1.0;
    double c = gp_model_accel(m, 0.0, 0.0, 0.0) - gp_model_accel(m, 0.0, 0.0, 1.0);
    const double ts[3] = {0.0, 0.37 * k->period, 0.81 * k->period};
    const double vs[3] = {-2.0, 0.5, 3.0};
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 5; b++) {
            double x = x_lo + (x_hi - x_lo) * (0.1 + 0.2 * b);
            double f = gp_model_accel(m, ts[a], x, 0.0);
            for (int q = 0; q < 3; q++) {
                double e = gp_model_accel(m, ts[a], x, vs[q]) - (f - c * vs[q]);
                if (!(fabs(e) <= 1e-9 * (1.0 + fabs(f) + fabs(c * vs[q]))))
                    return gp_error_set(err, GP_ERR_UNSUPPORTED,
                                        "split scheme: the drift of the %s model is not linear "
                                        "in v with a constant damping (at t = %g, x = %g)",
                                        gp_model_type_name(m->type), ts[a], x);
            }
        }
    if (!(c > 0.0))
        return gp_error_set(err, GP_ERR_UNSUPPORTED,
                            "split scheme: the damping of the %s model is %g (need > 0)",
                            gp_model_type_name(m->type), c);
    k->c = c;
    return GP_OK;
}

/* 8-point Gauss-Legendre on [-1, 1]: nodes and weights (the positive half). */
static const double gl_x[4] = {0.18343464249564980, 0.52553240991632899, 0.79666647741362674,
                               0.96028985649753623};
static const double gl_w[4] = {0.36268378337836198, 0.31370664587788729, 0.22238103445337447,
                               0.10122853629037626};

static double piece(const gp_model *m, double x, double a, double b, double max_len) {
    int cuts = (int)ceil((b - a) / max_len);
    if (cuts < 1)
        cuts = 1;
    double len = (b - a) / cuts, sum = 0.0;
    for (int c = 0; c < cuts; c++) {
        double mid = a + (c + 0.5) * len, half = 0.5 * len, s = 0.0;
        for (int q = 0; q < 4; q++)
            s += gl_w[q] * (gp_model_accel(m, mid - half * gl_x[q], x, 0.0) +
                            gp_model_accel(m, mid + half * gl_x[q], x, 0.0));
        sum += half * s;
    }
    return sum;
}

double gp_split_kick_v(const double *z, double t0, double t1, void *ctx) {
    const gp_split_kick *k = ctx;
    enum { MAX_SWITCHES = 64 };
    double sw[MAX_SWITCHES], max_len = k->period / 16.0, total = 0.0, a = t0;
    int ns = gp_model_switch_times(&k->model, t0, t1, sw, MAX_SWITCHES);
    for (int s = 0; s <= ns; s++) {
        double b = s < ns ? sw[s] : t1;
        if (b > a)
            total += piece(&k->model, z[0], a, b, max_len);
        a = b;
    }
    return total;
}
