/* The spline scheme (MODELS.md §3.4) on a linear oscillator, where the density stays Gaussian
 * and everything is known exactly: x'' + 2 zeta x' + x = f0 + xi (smooth model with
 * a1 = 1, a3 = 0), from a Gaussian start, over three natural periods.
 *
 * Oracles (computed here, independently of the scheme):
 *  - the mean: the noise-free ODE (RK4 with 400 substeps per step). Strang splitting moves
 *    the mean exactly (the diffusion substep leaves it alone), so only interpolation
 *    and quadrature errors remain;
 *  - the covariance of the split scheme: C <- M (M C M^T + Q) M^T with M = exp(A dt/2)
 *    (RK4 of the linear ODE) and Q = diag(0, D dt): the exact covariance of the time
 *    discretisation, so the scheme must match it to interpolation accuracy;
 *  - the covariance of the SDE itself (Lyapunov equation P' = A P + P A^T + B B^T by RK4):
 *    the scheme converges to it at second order in dt, checked by halving dt;
 *  - the density: the Gaussian with the oracle mean and covariance (L1 distance);
 *  - mass: conserved to 1e-6 per period (the target of docs/SPLINE.md) without renormalisation,
 *    the density staying >= 7 standard deviations inside the box.
 * Tolerances: about 10 x what was measured (docs/SPLINE.md; quintic, 96 x 96 cells,
 * dt = T/64: mean 3.7e-10, covariance against the split-scheme oracle 2.4e-10, L1 1.4e-6,
 * mass change per period 1.7e-10): mean 5e-9, covariance 3e-9, L1 1.5e-5; mass 1e-6. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "pi/spline/spline.h"
#include "spline_run.h"
#include "testutil.h"

#define TWO_PI 6.28318530717958647692

static const double zeta = 0.1, D = 0.02, f0 = 0.1, L = 2.4;

static void ode(double t, const double *y, double *dy) { /* mean (x, v) and P (3) */
    (void)t;
    dy[0] = y[1];
    dy[1] = -y[0] - 2 * zeta * y[1] + f0;
    double p11 = y[2], p12 = y[3], p22 = y[4];
    dy[2] = 2 * p12;
    dy[3] = p22 - p11 - 2 * zeta * p12;
    dy[4] = -2 * p12 - 4 * zeta * p22 + D;
}

static void rk4(double *y, double t, double h, int sub) {
    double k1[5], k2[5], k3[5], k4[5], yy[5], dt = h / sub;
    for (int q = 0; q < sub; q++, t += dt) {
        ode(t, y, k1);
        for (int i = 0; i < 5; i++)
            yy[i] = y[i] + 0.5 * dt * k1[i];
        ode(t + 0.5 * dt, yy, k2);
        for (int i = 0; i < 5; i++)
            yy[i] = y[i] + 0.5 * dt * k2[i];
        ode(t + 0.5 * dt, yy, k3);
        for (int i = 0; i < 5; i++)
            yy[i] = y[i] + dt * k3[i];
        ode(t + dt, yy, k4);
        for (int i = 0; i < 5; i++)
            y[i] += dt / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    }
}

/* M = exp(A tau) for A = [[0, 1], [-1, -2 zeta]], columns by RK4 of the homogeneous ODE. */
static void propagator(double tau, double M[2][2]) {
    for (int c = 0; c < 2; c++) {
        double y[2] = {c == 0, c == 1}, h = tau / 2000;
        for (int q = 0; q < 2000; q++) {
            double k[4][2], z[2];
#define F(u, out) ((out)[0] = (u)[1], (out)[1] = -(u)[0] - 2 * zeta * (u)[1])
            F(y, k[0]);
            z[0] = y[0] + 0.5 * h * k[0][0], z[1] = y[1] + 0.5 * h * k[0][1];
            F(z, k[1]);
            z[0] = y[0] + 0.5 * h * k[1][0], z[1] = y[1] + 0.5 * h * k[1][1];
            F(z, k[2]);
            z[0] = y[0] + h * k[2][0], z[1] = y[1] + h * k[2][1];
            F(z, k[3]);
#undef F
            for (int i = 0; i < 2; i++)
                y[i] += h / 6 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
        }
        M[0][c] = y[0];
        M[1][c] = y[1];
    }
}

/* C <- M C M^T for the symmetric C = (c11, c12, c22). */
static void congruence(const double M[2][2], double *c) {
    double C[2][2] = {{c[0], c[1]}, {c[1], c[2]}}, T[2][2], R[2][2];
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++)
            T[i][j] = M[i][0] * C[0][j] + M[i][1] * C[1][j];
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++)
            R[i][j] = T[i][0] * M[j][0] + T[i][1] * M[j][1];
    c[0] = R[0][0];
    c[1] = 0.5 * (R[0][1] + R[1][0]);
    c[2] = R[1][1];
}

typedef struct run_result {
    double mass_change;         /* largest |mass change| over a period */
    double mean_err, split_err; /* largest errors against the oracles (per period) */
    double lyap_err;            /* covariance error against the SDE at the end */
    double l1;                  /* L1 distance to the oracle Gaussian at the end */
    double clipped;
} run_result;

static int run(int cells, int steps_per_period, int periods, run_result *out) {
    gp_model m = {0};
    m.type = GP_MODEL_SMOOTH;
    m.omega = 1.0;
    m.zeta = zeta;
    m.a1 = 1.0;
    m.f0 = f0;
    double dt = TWO_PI / steps_per_period;
    gp_pi_opts o;
    gp_test_spline_opts(&o, dt, 1);
    gp_spline_box box = {-L, L, -L, L, cells, cells};
    gp_error err;
    gp_pi *pi = gp_test_spline_engine(&m, D, box, &o, 0.0, 0.8, 0.0, 0.02, 0.02);
    if (!pi)
        return 0;
    const gp_spline *s = gp_spline_of(pi);
    int n = gp_spline_n_nodes(s);
    const double *p = gp_pi_density(pi);
    gp_display d = {60, 60, -L, L, -L, L};
    gp_result r;
    CHECK(gp_result_alloc(&r, &d, 1, n, 0, &err) == GP_OK);
    double y[5] = {0.8, 0.0, 0.02, 0.0, 0.02}; /* mean and SDE covariance */
    double cs[3] = {0.02, 0.0, 0.02};          /* covariance of the split scheme */
    double M[2][2];
    propagator(0.5 * dt, M);
    double mass0 = gp_spline_mass(s, p), t = 0.0;
    *out = (run_result){0};
    for (int k = 1; k <= periods; k++) {
        for (int j = 0; j < steps_per_period; j++) {
            if (gp_pi_step(pi, &err) != GP_OK) {
                fprintf(stderr, "%s\n", err.message);
                return 0;
            }
            p = gp_pi_density(pi);
            rk4(y, t, dt, 400);
            t += dt;
            congruence(M, cs);
            cs[2] += D * dt;
            congruence(M, cs);
        }
        gp_frame *f = &r.frames[0];
        CHECK(gp_spline_fill_frame(s, p, t, &d, f, &err) == GP_OK);
        double dm = fabs(f->mass - mass0);
        mass0 = f->mass;
        out->mass_change = fmax(out->mass_change, dm);
        out->mean_err = fmax(out->mean_err, fmax(fabs(f->mean[0] - y[0]), fabs(f->mean[1] - y[1])));
        for (int q = 0; q < 3; q++) {
            out->split_err = fmax(out->split_err, fabs(f->cov[q] - cs[q]));
            if (k == periods)
                out->lyap_err = fmax(out->lyap_err, fabs(f->cov[q] - y[2 + q]));
        }
    }
    /* L1 distance to the oracle Gaussian by the node quadrature */
    const double *X = gp_spline_nodes_x(s), *V = gp_spline_nodes_v(s), *W = gp_spline_nodes_w(s);
    double det = cs[0] * cs[2] - cs[1] * cs[1], l1 = 0.0;
    for (int i = 0; i < n; i++) {
        double dx = X[i] - y[0], dv = V[i] - y[1];
        double q = (cs[2] * dx * dx - 2 * cs[1] * dx * dv + cs[0] * dv * dv) / det;
        double g = exp(-0.5 * q) / (TWO_PI * sqrt(det));
        l1 += W[i] * fabs(p[i] - g);
    }
    out->l1 = l1;
    gp_spline_stats st;
    gp_spline_engine_stats(pi, &st);
    out->clipped = st.clipped_sum;
    CHECK(st.phases == 1 && st.built == 1); /* autonomous: one operator for every step */
    printf("%d cells, T/%d: mass change/period %.2e, mean %.2e, cov vs split %.2e, vs SDE "
           "%.2e, L1 %.2e, clipped %.1e, %.2f ms/step\n",
           cells, steps_per_period, out->mass_change, out->mean_err, out->split_err,
           out->lyap_err, out->l1, out->clipped, 1e3 * st.step_seconds / st.steps);
    gp_result_free(&r);
    gp_pi_free(pi);
    return 1;
}

int main(void) {
    run_result a, b;
    CHECK(run(96, 64, 3, &a));
    CHECK(a.mass_change <= 1e-6); /* docs/SPLINE.md, "Accuracy" */
    CHECK(a.mean_err <= 5e-9);
    CHECK(a.split_err <= 3e-9);
    CHECK(a.l1 <= 1.5e-5);
    /* second order in dt towards the SDE's covariance: halving dt quarters the error */
    CHECK(run(96, 32, 3, &b));
    double ratio = b.lyap_err / a.lyap_err;
    printf("covariance error ratio T/32 : T/64 = %.2f (second order: 4)\n", ratio);
    CHECK(ratio > 3.0 && ratio < 5.0);
    CHECK(b.mass_change <= 1e-6);
    return gp_test_finish("test_spline_linear");
}
