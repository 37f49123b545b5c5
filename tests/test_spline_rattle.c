/* The spline scheme (MODELS.md §3.4) on the rattling model (MODELS.md §2.3) with elastic impacts
 * (s = 1), no harmonic forcing (f1 = 0) and a constant force f0: the energy
 * v^2/2 - f0 x is kept by the flight and by the impacts, so the stationary density is
 * exactly p ∝ exp(-(2 alpha / D)(v^2/2 - f0 x)) on the gap |x| < 1. Here
 * alpha = 0.5, D = 0.5, f0 = 0.5: p ∝ exp(x - v^2), largest on the wall x = 1 that the
 * force presses on. Box: the gap times [-5, 5] (the density at |v| = 5 is e^-25 of its
 * peak: no loss through the edges), 40 x 100 cells, dt = 0.02; nodes lie on both walls
 * and on v = 0, so the wall node at rest (no unique past) is exercised.
 *
 * From a Gaussian start the scheme steps until stationary (L1 change of the normalised
 * density over 1.25 time units below 3e-7; with alpha = 0.5 the slowest mode contracts by about e^-0.6 per 1.25,
 * so the distance to the fixed point is then below 1e-6) and its density, normalised by
 * its mass, is compared with the exact one: L1 <= 1e-4 and relative error <= 0.5% where
 * the exact density exceeds 1e-6 of its peak (measured: 1.1e-5 and 0.022%; the L1 is the
 * spatial floor of this grid, dt = 0.01 gives the same). The mass is conserved to
 * 2e-7 per step here (a quadrature error where the force presses trajectories against
 * the wall: zero for f0 = 0), checked at 1e-6 per step.
 * Then s = 0.8 (inelastic: chatter and sticking where the force presses on the wall) from
 * the same start: the density must stay finite and non-negative, and its mass within 10%
 * of the start's over t = 20 (measured: -4.9%, -4.6% with the former point value at rest; -3.1% on 80 x 100 cells; +0.8 .. -4.6% as the
 * speed band of the pressed wall rows changes by a factor 4 either way, docs/SPLINE.md,
 * "Pressed walls"). With the wall node's point value in every wall row the scheme gained
 * about 2% of the mass per unit time here. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "pi/spline/spline.h"
#include "spline_run.h"
#include "testutil.h"

static const double alpha = 0.5, D = 0.5, f0 = 0.5;

/* An engine with steps of 0.02 from the Gaussian (0, 0), variances (0.1, 0.3). */
static gp_pi *make(double restitution) {
    gp_model m = {0};
    m.type = GP_MODEL_RATTLE;
    m.omega = 1.0;
    m.alpha = alpha;
    m.f0 = f0;
    m.restitution = restitution;
    gp_pi_opts o;
    gp_test_spline_opts(&o, 0.02, 1);
    gp_spline_box box = {-1.0, 1.0, -5.0, 5.0, 40, 100};
    return gp_test_spline_engine(&m, D, box, &o, 0.0, 0.0, 0.0, 0.1, 0.3);
}

static double exact_unnormalised(double x, double v) {
    return exp(-(2.0 * alpha / D) * (0.5 * v * v - f0 * x));
}

static void elastic(void) {
    gp_pi *pi = make(1.0);
    CHECK(pi != NULL);
    if (!pi)
        return;
    const double dt = gp_pi_step_length(pi);
    const gp_spline *s = gp_spline_of(pi);
    gp_error err;
    int n = gp_spline_n_nodes(s);
    const double *X = gp_spline_nodes_x(s), *V = gp_spline_nodes_v(s), *W = gp_spline_nodes_w(s);
    double *prev = malloc((size_t)n * sizeof *prev);
    const double *p = gp_pi_density(pi);
    long chunk = lround(1.25 / dt), k = 0;
    double change = 1.0, mass_prev = 0.0, mass_rate = 0.0;
    while (change > 3e-7 && k * dt < 60.0) {
        mass_prev = gp_spline_mass(s, p);
        for (int i = 0; i < n; i++)
            prev[i] = p[i] / mass_prev;
        for (long j = 0; j < chunk; j++, k++)
            CHECK(gp_pi_step(pi, &err) == GP_OK);
        p = gp_pi_density(pi);
        double mk = gp_spline_mass(s, p); /* the shape: the mass drifts by 2e-7 per step */
        change = 0.0;
        for (int i = 0; i < n; i++)
            change += W[i] * fabs(p[i] / mk - prev[i]);
    }
    CHECK(change <= 3e-7);
    double mass = gp_spline_mass(s, p);
    mass_rate = fabs(mass - mass_prev) / mass / chunk; /* per step, at stationarity */
    double Z = 0.0;
    for (int i = 0; i < n; i++)
        Z += W[i] * exact_unnormalised(X[i], V[i]);
    double peak = exact_unnormalised(1.0, 0.0) / Z, l1 = 0.0, rel = 0.0;
    for (int i = 0; i < n; i++) {
        double e = exact_unnormalised(X[i], V[i]) / Z;
        l1 += W[i] * fabs(p[i] / mass - e);
        if (e > 1e-6 * peak)
            rel = fmax(rel, fabs(p[i] / mass / e - 1.0));
    }
    gp_spline_stats st;
    gp_spline_engine_stats(pi, &st);
    printf("s = 1: stationary at t = %.2f, L1 %.3e, relative error (p > 1e-6 peak) %.4f%%, "
           "mass change %.2e per step, clipped %.1e, dropped %ld, %.2f ms/step\n",
           k * dt, l1, 100 * rel, mass_rate, st.clipped_sum, st.dropped,
           1e3 * st.step_seconds / st.steps);
    CHECK(l1 <= 1e-4);
    CHECK(rel <= 5e-3);
    CHECK(mass_rate <= 1e-6);
    CHECK(st.phases == 1);
    free(prev);
    gp_pi_free(pi);
}

static void inelastic(void) {
    gp_pi *pi = make(0.8);
    CHECK(pi != NULL);
    if (!pi)
        return;
    const gp_spline *s = gp_spline_of(pi);
    gp_error err;
    int n = gp_spline_n_nodes(s);
    double m0 = gp_spline_mass(s, gp_pi_density(pi)), peak = 0.0;
    int ok = 1;
    for (long k = 0; k < 1000 && ok; k++)
        ok = gp_pi_step(pi, &err) == GP_OK;
    CHECK(ok);
    const double *p = gp_pi_density(pi);
    for (int i = 0; i < n; i++) {
        CHECK(isfinite(p[i]) && p[i] >= 0.0); /* clipped */
        peak = fmax(peak, p[i]);
    }
    gp_spline_stats st;
    gp_spline_engine_stats(pi, &st);
    double m1 = gp_spline_mass(s, p);
    printf("s = 0.8: mass %.6f -> %.6f over t = 20, most negative value %.2e of the peak, "
           "clipped %.2e, dropped pairs %ld\n",
           m0, m1, st.min_value / peak, st.clipped_sum, st.dropped);
    CHECK(peak > 0.0 && isfinite(m1));
    CHECK(fabs(m1 / m0 - 1.0) <= 0.1);
    gp_pi_free(pi);
}

int main(void) {
    elastic();
    inelastic();
    return gp_test_finish("test_spline_rattle");
}
