/* The two-stage gear train as a split model (gearpi/nd_train.h). */
#include <math.h>
#include <string.h>

#include "gearpi/nd_train.h"

#define TWO_PI 6.283185307179586476925286766559

double gp_nd_train_g(double x) { return x > 1.0 ? x - 1.0 : (x < -1.0 ? x + 1.0 : 0.0); }

/* int_0^t of the square wave: hi for phase < duty of each period P = 2 pi / omega. */
static double square_integral(double hi, double lo, double duty, double omega, double t) {
    double P = TWO_PI / omega, n = floor(t / P), r = t - n * P, on = duty * P;
    double part = r < on ? hi * r : hi * on + lo * (r - on);
    return n * (hi * on + lo * (P - on)) + part;
}

double gp_nd_train_kappa_integral(const gp_nd_train *p, int mesh, double t0, double t1) {
    if (mesh == 1)
        return square_integral(p->kappa1_hi, p->kappa1_lo, p->duty1, p->omega1, t1) -
               square_integral(p->kappa1_hi, p->kappa1_lo, p->duty1, p->omega1, t0);
    return square_integral(p->kappa2_hi, p->kappa2_lo, p->duty2, p->omega2, t1) -
           square_integral(p->kappa2_hi, p->kappa2_lo, p->duty2, p->omega2, t0);
}

/* The square wave's value at t, the mean of the two sides within 1e-9 of a period of a switch. */
static double square_value(double hi, double lo, double duty, double omega, double t) {
    double P = TWO_PI / omega, r = t - floor(t / P) * P, on = duty * P, eps = 1e-9 * P;
    if (duty > 0.0 && duty < 1.0 && (r < eps || P - r < eps || fabs(r - on) < eps))
        return 0.5 * (hi + lo);
    return r < on ? hi : lo;
}

double gp_nd_train_kappa(const gp_nd_train *p, int mesh, double t) {
    return mesh == 1 ? square_value(p->kappa1_hi, p->kappa1_lo, p->duty1, p->omega1, t)
                     : square_value(p->kappa2_hi, p->kappa2_lo, p->duty2, p->omega2, t);
}

double gp_nd_train_mesh_force(const void *ctx, int mesh, double t, double x) {
    return gp_nd_train_kappa(ctx, mesh, t) * gp_nd_train_g(x);
}

double gp_nd_train_kick_v1(const double *z, double t0, double t1, void *ctx) {
    const gp_nd_train *p = ctx;
    double k1 = gp_nd_train_kappa_integral(p, 1, t0, t1);
    double k2 = gp_nd_train_kappa_integral(p, 2, t0, t1);
    return p->f1 * (t1 - t0) - k1 * gp_nd_train_g(z[0]) +
           p->mu1 * p->nu * p->nu * k2 * gp_nd_train_g(z[1]);
}

double gp_nd_train_kick_v2(const double *z, double t0, double t1, void *ctx) {
    const gp_nd_train *p = ctx;
    double k1 = gp_nd_train_kappa_integral(p, 1, t0, t1);
    double k2 = gp_nd_train_kappa_integral(p, 2, t0, t1);
    return p->f2 * (t1 - t0) - p->nu * p->nu * k2 * gp_nd_train_g(z[1]) +
           p->mu2 * k1 * gp_nd_train_g(z[0]);
}

double gp_nd_train_integral(int j, double t0, double t1, void *ctx) {
    const gp_nd_train *p = ctx;
    if (j < 2)
        return gp_nd_train_kappa_integral(p, j + 1, t0, t1);
    return (j == 2 ? p->f1 : p->f2) * (t1 - t0);
}

double gp_nd_train_period(const gp_nd_train *p) {
    double ratio = p->omega1 / p->omega2;
    for (int q = 1; q <= 1000; q++) {
        double a = ratio * q;
        if (fabs(a - nearbyint(a)) <= 1e-9 * fmax(1.0, a) && nearbyint(a) >= 1.0)
            return TWO_PI * q / p->omega2;
    }
    return 0.0;
}

gp_status gp_nd_train_model(gp_nd_split_model *m, double C[4], const gp_nd_train *p,
                            gp_error *err) {
    memset(m, 0, sizeof *m);
    if (!(p->omega1 > 0 && p->omega2 > 0) || !(p->duty1 >= 0 && p->duty1 <= 1) ||
        !(p->duty2 >= 0 && p->duty2 <= 1))
        return gp_error_set(err, GP_ERR_INVALID, "two-stage train: omega1 = %g, omega2 = %g "
                            "(need > 0), duty1 = %g, duty2 = %g (need in [0, 1])", p->omega1,
                            p->omega2, p->duty1, p->duty2);
    if (!(p->D11 >= 0 && p->D22 >= 0) || p->D12 * p->D12 > p->D11 * p->D22 * (1 + 1e-12))
        return gp_error_set(err, GP_ERR_INVALID, "two-stage train: the noise D11 = %g, "
                            "D22 = %g, D12 = %g is not positive semidefinite", p->D11, p->D22,
                            p->D12);
    /* v' = -Cv: row v1: -2 zeta1 v1 + 2 mu1 zeta2 nu v2; row v2: -2 zeta2 nu v2 + 2 mu2 zeta1 v1 */
    double c[4] = {2 * p->zeta1, -2 * p->mu1 * p->zeta2 * p->nu, -2 * p->mu2 * p->zeta1,
                   2 * p->zeta2 * p->nu};
    if (C)
        memcpy(C, c, sizeof c);
    gp_nd_linear *l = &m->lin;
    l->d = 4;
    l->A[0 * 4 + 2] = 1.0;
    l->A[1 * 4 + 3] = 1.0;
    l->A[2 * 4 + 2] = -c[0];
    l->A[2 * 4 + 3] = -c[1];
    l->A[3 * 4 + 2] = -c[2];
    l->A[3 * 4 + 3] = -c[3];
    l->B[2 * 4 + 2] = p->D11;
    l->B[2 * 4 + 3] = l->B[3 * 4 + 2] = p->D12;
    l->B[3 * 4 + 3] = p->D22;
    l->ou[2] = l->ou[3] = 1;
    const int order[4] = {0, 1, 2, 3}; /* shifts first: ABOBA */
    memcpy(l->order, order, sizeof order);
    l->n_order = 4;
    m->kick[2] = gp_nd_train_kick_v1;
    m->kick[3] = gp_nd_train_kick_v2;
    m->kick_ctx[2] = m->kick_ctx[3] = (void *)p;
    m->kick_reads[2] = m->kick_reads[3] = 0x3u;
    return GP_OK;
}
