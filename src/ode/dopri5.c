/* One Dormand–Prince 5(4) step with its error estimate and its 4th-order continuous
 * extension (Dormand & Prince 1980; Hairer, Nørsett & Wanner, Solving ODEs I, II.5
 * Table 5.2 for the tableau, II.6 for the dense output in the form
 * y(t0 + th h) = y0 + th (dy + (1 - th)(B + th (dy - h k7 - B + (1 - th) h sum d_i k_i))),
 * dy = y1 - y0, B = h k1 - dy). The coefficients are data; tests check them. */
#include "gearpi/ode.h"
#include "ode/dopri5_tableau.h"

#include <math.h>

static const gp_dopri5_tableau tableau = {
    .c = {0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0},
    .a =
        {
            {0},
            {1.0 / 5.0},
            {3.0 / 40.0, 9.0 / 40.0},
            {44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0},
            {19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0},
            {9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0},
            {35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0},
        },
    .b = {35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0},
    .bhat = {5179.0 / 57600.0, 0.0, 7571.0 / 16695.0, 393.0 / 640.0, -92097.0 / 339200.0,
             187.0 / 2100.0, 1.0 / 40.0},
    .d = {-12715105075.0 / 11282082432.0, 0.0, 87487479700.0 / 32700410799.0,
          -10690763975.0 / 1880347072.0, 701980252875.0 / 199316789632.0,
          -1453857185.0 / 822651844.0, 69997945.0 / 29380423.0},
};

const gp_dopri5_tableau *gp_dopri5_coefficients(void) { return &tableau; }

/* The stages written out with constant indices into the static tableau, so that the
 * compiler folds the coefficients and skips the zero ones (a[6][1], b[1]). */
#define A_(s, j) (tableau.a[s][j])
gp_status gp_dopri5_step_take(const gp_ode_system *sys, gp_dopri5_step *st) {
    const int n = sys->dim;
    const double h = st->h, t = st->t;
    double ys[GP_ODE_MAX_DIM] = {0.0};
    double(*k)[GP_ODE_MAX_DIM] = st->k;
    const double *y0 = st->y0;
    st->dim = n;
    for (int i = 0; i < n; i++)
        ys[i] = y0[i] + h * (A_(1, 0) * k[0][i]);
    if (sys->rhs(t + tableau.c[1] * h, ys, k[1], sys->params) != 0)
        return GP_ERR_NUMERIC;
    for (int i = 0; i < n; i++)
        ys[i] = y0[i] + h * (A_(2, 0) * k[0][i] + A_(2, 1) * k[1][i]);
    if (sys->rhs(t + tableau.c[2] * h, ys, k[2], sys->params) != 0)
        return GP_ERR_NUMERIC;
    for (int i = 0; i < n; i++)
        ys[i] = y0[i] + h * (A_(3, 0) * k[0][i] + A_(3, 1) * k[1][i] + A_(3, 2) * k[2][i]);
    if (sys->rhs(t + tableau.c[3] * h, ys, k[3], sys->params) != 0)
        return GP_ERR_NUMERIC;
    for (int i = 0; i < n; i++)
        ys[i] = y0[i] + h * (A_(4, 0) * k[0][i] + A_(4, 1) * k[1][i] + A_(4, 2) * k[2][i] +
                             A_(4, 3) * k[3][i]);
    if (sys->rhs(t + tableau.c[4] * h, ys, k[4], sys->params) != 0)
        return GP_ERR_NUMERIC;
    for (int i = 0; i < n; i++)
        ys[i] = y0[i] + h * (A_(5, 0) * k[0][i] + A_(5, 1) * k[1][i] + A_(5, 2) * k[2][i] +
                             A_(5, 3) * k[3][i] + A_(5, 4) * k[4][i]);
    if (sys->rhs(t + tableau.c[5] * h, ys, k[5], sys->params) != 0)
        return GP_ERR_NUMERIC;
    /* The last stage is evaluated at y1 itself (FSAL), at t + h exactly as the next step's
     * start: keep both bit-identical. */
    for (int i = 0; i < n; i++)
        st->y1[i] = y0[i] + h * (A_(6, 0) * k[0][i] + A_(6, 2) * k[2][i] + A_(6, 3) * k[3][i] +
                                 A_(6, 4) * k[4][i] + A_(6, 5) * k[5][i]);
    if (sys->rhs(t + h, st->y1, k[6], sys->params) != 0)
        return GP_ERR_NUMERIC;
#define E_(j) (tableau.b[j] - tableau.bhat[j])
    for (int i = 0; i < n; i++)
        st->err[i] = h * (E_(0) * k[0][i] + E_(2) * k[2][i] + E_(3) * k[3][i] +
                          E_(4) * k[4][i] + E_(5) * k[5][i] + E_(6) * k[6][i]);
#undef E_
    return GP_OK;
}
#undef A_

void gp_dopri5_dense(const gp_dopri5_step *st, double t, double *y) {
    const gp_dopri5_tableau *tb = &tableau;
    const double h = st->h;
    const double th = (h != 0.0) ? (t - st->t) / h : 0.0;
    const double th1 = 1.0 - th;
    for (int i = 0; i < st->dim; i++) {
        const double dy = st->y1[i] - st->y0[i];
        const double bspl = h * st->k[0][i] - dy;
        double dsum = 0.0;
        for (int j = 0; j < GP_DOPRI5_STAGES; j++)
            dsum += tb->d[j] * st->k[j][i];
        const double r4 = dy - h * st->k[6][i] - bspl;
        y[i] = st->y0[i] + th * (dy + th1 * (bspl + th * (r4 + th1 * h * dsum)));
    }
}
