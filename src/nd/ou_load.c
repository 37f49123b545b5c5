/* The velocity kick of a plane model, and a gear pair under an Ornstein-Uhlenbeck load as
 * a split model (gearpi/nd_ou.h). */
#include <math.h>
#include <string.h>

#include "gearpi/nd_ou.h"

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

double gp_nd_pair_kick_v(const double *z, double t0, double t1, void *ctx) {
    const gp_nd_pair_kick *k = ctx;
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

/* int of kappa (which = 0) or of the load (1) over [a, b] by the rule of piece(). */
static double time_piece(const gp_model *m, int which, double a, double b, double max_len) {
    int cuts = (int)ceil((b - a) / max_len);
    if (cuts < 1)
        cuts = 1;
    double len = (b - a) / cuts, sum = 0.0;
    for (int c = 0; c < cuts; c++) {
        double mid = a + (c + 0.5) * len, half = 0.5 * len, s = 0.0;
        for (int q = 0; q < 4; q++) {
            double ta = mid - half * gl_x[q], tb = mid + half * gl_x[q];
            s += gl_w[q] * (which ? gp_model_load(m, ta) + gp_model_load(m, tb)
                                  : gp_model_stiffness(m, ta) + gp_model_stiffness(m, tb));
        }
        sum += half * s;
    }
    return sum;
}

double gp_nd_pair_integral(int j, double t0, double t1, void *ctx) {
    const gp_nd_pair_kick *k = ctx;
    const gp_model *m = &k->model;
    if ((gp_model_excitation(m) & ~(unsigned)GP_EXCITATION_COAST) == 0) {
        if (j > 0) /* f0 + f1 cos(omega t): closed form */
            return m->f0 * (t1 - t0) + m->f1 * 2.0 * cos(0.5 * m->omega * (t0 + t1)) *
                                           sin(0.5 * m->omega * (t1 - t0)) / m->omega;
        if (m->type == GP_MODEL_PIECEWISE) { /* the square wave: constant between switches */
            enum { MAX_PIECES = 64 };
            double sw[MAX_PIECES], total = 0.0, a = t0;
            int ns = gp_model_switch_times(m, t0, t1, sw, MAX_PIECES);
            for (int s = 0; s <= ns; s++) {
                double b = s < ns ? sw[s] : t1;
                if (b > a)
                    total += gp_model_stiffness(m, 0.5 * (a + b)) * (b - a);
                a = b;
            }
            return total;
        }
    }
    enum { MAX_SWITCHES = 64 };
    double sw[MAX_SWITCHES], max_len = k->period / 16.0, total = 0.0, a = t0;
    int ns = gp_model_switch_times(&k->model, t0, t1, sw, MAX_SWITCHES);
    for (int s = 0; s <= ns; s++) {
        double b = s < ns ? sw[s] : t1;
        if (b > a)
            total += time_piece(&k->model, j > 0, a, b, max_len);
        a = b;
    }
    return total;
}

int gp_nd_pair_has_meshes(const gp_nd_pair_kick *k) {
    return k->model.type == GP_MODEL_PIECEWISE &&
           !(gp_model_excitation(&k->model) & GP_EXCITATION_TE);
}

gp_status gp_nd_pair_kick_init(gp_nd_pair_kick *k, const gp_model *pm, double x_lo,
                               double x_hi, gp_error *err) {
    memset(k, 0, sizeof *k);
    k->model = *pm;
    k->period = gp_model_period(pm);
    if (!(k->period > 0.0) || !isfinite(k->period))
        k->period = 1.0;
    double c = gp_model_accel(pm, 0.0, 0.0, 0.0) - gp_model_accel(pm, 0.0, 0.0, 1.0);
    const double ts[3] = {0.0, 0.37 * k->period, 0.81 * k->period};
    const double vs[3] = {-2.0, 0.5, 3.0};
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 5; b++) {
            double x = x_lo + (x_hi - x_lo) * (0.1 + 0.2 * b);
            double f = gp_model_accel(pm, ts[a], x, 0.0);
            for (int q = 0; q < 3; q++) {
                double e = gp_model_accel(pm, ts[a], x, vs[q]) - (f - c * vs[q]);
                if (!(fabs(e) <= 1e-9 * (1.0 + fabs(f) + fabs(c * vs[q]))))
                    return gp_error_set(err, GP_ERR_UNSUPPORTED,
                                        "the drift of the %s model is not linear in v with a "
                                        "constant damping (at t = %g, x = %g)",
                                        gp_model_type_name(pm->type), ts[a], x);
            }
        }
    if (!(c > 0.0))
        return gp_error_set(err, GP_ERR_UNSUPPORTED, "the damping of the %s model is %g "
                            "(need > 0)", gp_model_type_name(pm->type), c);
    k->c = c;
    return GP_OK;
}

gp_status gp_nd_ou_load_model(gp_nd_split_model *m, gp_nd_ou_load *k, const gp_model *pm,
                              double x_lo, double x_hi, double lambda, double D, gp_error *err) {
    memset(m, 0, sizeof *m);
    memset(k, 0, sizeof *k);
    if (!(lambda > 0.0) || !(D >= 0.0) || !isfinite(lambda) || !isfinite(D))
        return gp_error_set(err, GP_ERR_INVALID, "OU load: lambda = %g (need > 0), D = %g "
                            "(need >= 0)", lambda, D);
    if (gp_nd_pair_kick_init(&k->kick, pm, x_lo, x_hi, err) != GP_OK)
        return gp_error_prefix(err, "OU load");
    double c = k->kick.c;
    k->lambda = lambda;
    k->D = D;
    /* x' = v; v' = -c v + eta - F(t, x); eta' = -lambda eta + xi: OU block {v, eta} */
    gp_nd_linear *l = &m->lin;
    l->d = 3;
    l->A[0 * 3 + 1] = 1.0;
    l->A[1 * 3 + 1] = -c;
    l->A[1 * 3 + 2] = 1.0;
    l->A[2 * 3 + 2] = -lambda;
    l->B[2 * 3 + 2] = lambda * lambda * D;
    l->ou[1] = l->ou[2] = 1;
    l->order[0] = 0;
    l->order[1] = 1;
    l->n_order = 2;
    m->kick[1] = gp_nd_pair_kick_v;
    m->kick_ctx[1] = &k->kick;
    m->kick_reads[1] = 1u << 0;
    return GP_OK;
}
