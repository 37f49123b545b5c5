/* Monte Carlo on the linear oscillator (smooth model with eps = 0, a0 = 0, a3 = 0):
 * x'' + 2 zeta x' + a1 x = f0 + f1 cos(omega t) + xi, E xi xi = D delta, from a Gaussian.
 * The exact moments: the mean is the periodic particular solution plus the free response,
 * mean(t) = p(t) + Phi(t) (mean0 - p(0)), Phi(t) = e^{-zeta t} [cos(wd t) I + sin(wd t) /
 * wd (M + zeta I)]; the covariance is Phi P0 Phi^T + D int_0^t Phi e2 e2^T Phi^T ds, the
 * integral by composite Simpson (2000 panels, error < 1e-12). The MC mean and covariance
 * must lie within 4 of their standard errors of these; the histograms of x and v must pass
 * a chi-square test (tail 1e-6) against the exact Gaussian bin probabilities; and the
 * densities must integrate to the mass in the box. */
#include <math.h>
#include <string.h>

#include "gearpi/mc.h"
#include "testutil.h"

static const double zeta = 0.1, a1 = 1.0, omega = 1.2, f0 = 0.2, f1 = 0.3, D = 0.05;
static const double m0[2] = {0.5, -0.2}, var0[2] = {0.02, 0.03};

/* Phi(t) of x' = v, v' = -a1 x - 2 zeta v (underdamped). */
static void transition(double t, double P[2][2]) {
    const double wd = sqrt(a1 - zeta * zeta), e = exp(-zeta * t);
    const double c = cos(wd * t), s = sin(wd * t) / wd;
    P[0][0] = e * (c + zeta * s);
    P[0][1] = e * s;
    P[1][0] = e * (-a1 * s);
    P[1][1] = e * (c - zeta * s);
}

static void particular(double t, double p[2]) {
    const double k = a1 - omega * omega, c = 2.0 * zeta * omega, den = k * k + c * c;
    const double A = f1 * k / den, B = f1 * c / den;
    p[0] = f0 / a1 + A * cos(omega * t) + B * sin(omega * t);
    p[1] = omega * (-A * sin(omega * t) + B * cos(omega * t));
}

static void exact_moments(double t, double mean[2], double cov[3]) {
    double P[2][2], p0[2], pt[2];
    transition(t, P);
    particular(0.0, p0);
    particular(t, pt);
    const double d0 = m0[0] - p0[0], d1 = m0[1] - p0[1];
    mean[0] = pt[0] + P[0][0] * d0 + P[0][1] * d1;
    mean[1] = pt[1] + P[1][0] * d0 + P[1][1] * d1;
    /* Phi P0 Phi^T with P0 diagonal */
    double c00 = P[0][0] * P[0][0] * var0[0] + P[0][1] * P[0][1] * var0[1];
    double c01 = P[0][0] * P[1][0] * var0[0] + P[0][1] * P[1][1] * var0[1];
    double c11 = P[1][0] * P[1][0] * var0[0] + P[1][1] * P[1][1] * var0[1];
    const int n = 2000; /* Simpson panels */
    double q[3] = {0.0, 0.0, 0.0};
    for (int i = 0; i <= 2 * n; i++) {
        const double s = t * i / (2.0 * n);
        const double w = (i == 0 || i == 2 * n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
        double Q[2][2];
        transition(s, Q);
        q[0] += w * Q[0][1] * Q[0][1];
        q[1] += w * Q[0][1] * Q[1][1];
        q[2] += w * Q[1][1] * Q[1][1];
    }
    const double hs = t / (2.0 * n) / 3.0 * D;
    cov[0] = c00 + hs * q[0];
    cov[1] = c01 + hs * q[1];
    cov[2] = c11 + hs * q[2];
}

static double normal_cdf(double z) {
    return 0.5 * erfc(-z / sqrt(2.0));
}

/* Chi-square of a marginal histogram against the Gaussian N(m, s2) over its bins (bins
 * expected to hold fewer than 10 samples are pooled with the rest of the line). */
static int marginal_chi_square(const double *p, int nb, double lo, double hi, double m, double s2,
                               long N, double *chi, int *dof) {
    const double h = (hi - lo) / nb, s = sqrt(s2);
    double pooled_obs = 0.0, pooled_exp = 0.0, c = 0.0;
    int k = 0;
    for (int i = 0; i < nb; i++) {
        const double a = lo + i * h, b = a + h;
        const double e = N * (normal_cdf((b - m) / s) - normal_cdf((a - m) / s));
        const double o = p[i] * h * N;
        if (e < 10.0) {
            pooled_obs += o;
            pooled_exp += e;
            continue;
        }
        c += (o - e) * (o - e) / e;
        k++;
    }
    /* the outside of the box and the pooled bins form one more cell */
    const double e_out = N - (N * (normal_cdf((hi - m) / s) - normal_cdf((lo - m) / s)));
    pooled_exp += e_out;
    double total_obs = 0.0;
    for (int i = 0; i < nb; i++)
        total_obs += p[i] * h * N;
    pooled_obs += N - total_obs;
    if (pooled_exp > 0.0) {
        c += (pooled_obs - pooled_exp) * (pooled_obs - pooled_exp) / pooled_exp;
        k++;
    }
    *chi = c;
    *dof = k - 1;
    return k;
}

int main(void) {
    gp_mc_opts o;
    gp_mc_opts_default(&o);
    o.model.type = GP_MODEL_SMOOTH;
    o.model.zeta = zeta;
    o.model.eps = 0.0;
    o.model.omega = omega;
    o.model.f0 = f0;
    o.model.f1 = f1;
    o.model.a0 = 0.0;
    o.model.a1 = a1;
    o.model.a3 = 0.0;
    o.D = D;
    o.mean[0] = m0[0];
    o.mean[1] = m0[1];
    o.var[0] = var0[0];
    o.var[1] = var0[1];
#if defined(__OPTIMIZE__) && !defined(__SANITIZE_ADDRESS__)
    o.samples = 200000;
#else
    o.samples = 50000; /* unoptimised or sanitised build: the checks are in standard errors */
#endif
    const double T = gp_model_period(&o.model);
    o.dt = T / 500.0;
    double out[3] = {0.0, T, 4.0 * T};
    o.output = out;
    o.n_output = 3;
    o.display = (gp_display){60, 60, -3.0, 3.0, -3.0, 3.0};
    o.seed = 11;
    gp_result r;
    gp_mc_stats st;
    gp_error err;
    gp_error_clear(&err);
    gp_status s = gp_mc_run(&o, NULL, &r, &st, &err);
    CHECK(s == GP_OK);
    if (s != GP_OK) {
        fprintf(stderr, "%s\n", err.message);
        return gp_test_finish("test_mc_linear");
    }
    printf("%.3g sample-steps in %.2f s on %d threads\n", st.sample_steps, st.seconds, st.threads);
    CHECK(strcmp(r.method, "mc") == 0);
    CHECK(r.samples == o.samples && r.seed == o.seed && r.dt == o.dt);
    CHECK(r.n_history == 3);
    for (int i = 0; i < r.n_frames; i++) {
        const gp_frame *f = &r.frames[i];
        double mean[2], cov[3];
        exact_moments(f->t, mean, cov);
        printf("t = %.2fT: mass %.7f\n", f->t / T, f->mass);
        CHECK(f->mass > 1.0 - 1e-5);
        CHECK(r.history_t[i] == f->t && r.history_mass[i] == f->mass);
        const char *mn[2] = {"E x", "E v"}, *cn[3] = {"var x", "cov xv", "var v"};
        for (int k = 0; k < 2; k++) {
            printf("  %-6s mc %.6f +- %.6f  exact %.6f  (%.2f se)\n", mn[k], f->mean[k],
                   f->mean_se[k], mean[k], (f->mean[k] - mean[k]) / f->mean_se[k]);
            CHECK(fabs(f->mean[k] - mean[k]) <= 4.0 * f->mean_se[k]);
        }
        for (int k = 0; k < 3; k++) {
            printf("  %-6s mc %.6f +- %.6f  exact %.6f  (%.2f se)\n", cn[k], f->cov[k],
                   f->cov_se[k], cov[k], (f->cov[k] - cov[k]) / f->cov_se[k]);
            CHECK(fabs(f->cov[k] - cov[k]) <= 4.0 * f->cov_se[k]);
        }
        /* the standard error of a variance of a Gaussian is var sqrt(2 / N) */
        CHECK_CLOSE(f->cov_se[0], cov[0] * sqrt(2.0 / o.samples), 0.05 * f->cov_se[0]);
        /* densities integrate to the mass in the box */
        const gp_display *d = &r.display;
        const double hx = (d->x_hi - d->x_lo) / d->nx, hv = (d->v_hi - d->v_lo) / d->nv;
        double sj = 0.0, sx = 0.0, sv = 0.0;
        for (int k = 0; k < d->nx * d->nv; k++)
            sj += f->joint[k] * hx * hv;
        for (int k = 0; k < d->nx; k++)
            sx += f->marginal_x[k] * hx;
        for (int k = 0; k < d->nv; k++)
            sv += f->marginal_v[k] * hv;
        CHECK_CLOSE(sj, f->mass, 1e-12);
        CHECK_CLOSE(sx, f->mass, 1e-12);
        CHECK_CLOSE(sv, f->mass, 1e-12);
        if (f->t > 0.0) {
            double lo, hi, chi;
            int dof;
            for (int axis = 0; axis < 2; axis++) {
                const double *p = axis ? f->marginal_v : f->marginal_x;
                const int nb = axis ? d->nv : d->nx;
                marginal_chi_square(p, nb, axis ? d->v_lo : d->x_lo, axis ? d->v_hi : d->x_hi,
                                    mean[axis], axis ? cov[2] : cov[0], o.samples, &chi, &dof);
                const double a = 2.0 / (9.0 * dof), z = 4.753;
                hi = dof * pow(1.0 - a + z * sqrt(a), 3.0);
                lo = dof * pow(1.0 - a - z * sqrt(a), 3.0);
                printf("  marginal %c: chi-square %.1f on %d dof (accept %.1f .. %.1f)\n",
                       axis ? 'v' : 'x', chi, dof, lo, hi);
                CHECK(chi > lo && chi < hi);
            }
        }
    }
    gp_result_free(&r);
    return gp_test_finish("test_mc_linear");
}
