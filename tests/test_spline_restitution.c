/* The spline scheme (MODELS.md §3.4) on the rattle model (MODELS.md §2.3) at low restitution: C4's
 * set-up (alpha 0.05, f0 0.1, f1 0.3, D 0.005, the gap [-1, 1] x [-1.5, 1.5], the start at (0, 0.5)
 * with variances 0.01) with s = 0.5 (docs/SPLINE.md, "Low restitution").
 *
 * (a) The loop at the wall node at rest on a pulled wall. One frozen step operator (t = 0,
 *     where a = 0.085 pulls away from x = -1; 40 x 60 cells, T/200; clipping off) iterated from a
 *     bump at the corner (1, 0): the growth per step of the iterate's norm converges to the
 *     largest eigenvalue in modulus. The exact step cannot create probability (transport with
 *     its Jacobian and the convolution in v keep mass, the box edges only lose it), so an
 *     eigenvalue above 1 is the scheme's. With the node's point value (rest_mean 0, the
 *     former default) it is above 1.1 (measured 1.2873, the blow-up of docs/SPLINE.md); with opts.rest_mean at most
 *     1 + 1e-3 (measured 0.9964).
 * (b) With opts.rest_mean, stepping C4's set-up at s = 0.5 (40 x 60 cells, T/100) to 2.25T:
 *     the mass stays within 5% of the start (measured -2.4% on 40 x 60, -1.2% on 80 x 120: a
 *     first-order loss at the pulled wall; the point value gains 7.0% by then at T/100 and
 *     blows up at T/200), and P(x > 0.9), the exact integral of the spline over the end strip,
 *     agrees with Monte Carlo (gp_mc_run, 1e5 samples, T/400) within 4 binomial se plus the
 *     grid allowance |P(40 x 60) - P(80 x 120)|, and the point value's P lies outside that
 *     (measured: MC 0.1062 +- 0.0010, PI 0.1063 / 0.1042, tolerance 0.0060; the point value
 *     0.1679). rest_mean = 1 is the default (gp_pi_opts.spline_wall_rest_point = 0) because it is stable.
 *     What is not fixed: with it the mass keeps falling, 0.76 at 5T and 0.54 at 10T on
 *     40 x 60 (docs/SPLINE.md), which the run's mass warning reports. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "gearpi/mc.h"
#include "pi/engine/method.h"
#include "pi/spline/spline.h"
#include "reference_cases.h"
#include "spline_run.h"
#include "testutil.h"

#define TWO_PI 6.28318530717958647692

/* The spline engine of C4 at s = 0.5 on cx x cv cells with steps of dt from the C4 start. */
static gp_pi *make(int cx, int cv, int rest_mean, int clip_off, double dt) {
    gp_model m = gp_test_c4_model();
    m.omega = 1.0;
    m.restitution = 0.5;
    gp_pi_opts o;
    gp_test_spline_opts(&o, dt, 1);
    o.spline_wall_rest_point = !rest_mean;
    o.spline_clip = clip_off ? 2 : 0;
    gp_spline_box box = {-1.0, 1.0, -1.5, 1.5, cx, cv};
    return gp_test_spline_engine(&m, 0.005, box, &o, 0.0, 0.0, 0.5, 0.01, 0.01);
}

/* (a): growth per step of the frozen operator's iterates (its largest eigenvalue in modulus) */
static double frozen_growth(int rest_mean) {
    gp_pi *pi = make(40, 60, rest_mean, 1, TWO_PI / 200);
    CHECK(pi != NULL);
    if (!pi)
        return NAN;
    gp_error err;
    double lam = NAN;
    int n = gp_pi_n_points(pi);
    const double *X = gp_pi_points_x(pi), *V = gp_pi_points_v(pi);
    double *p = malloc((size_t)n * sizeof *p), *q = malloc((size_t)n * sizeof *q);
    for (int i = 0; i < n; i++)
        p[i] = exp(-((X[i] - 1.0) * (X[i] - 1.0) + V[i] * V[i]) / 0.02);
    for (int k = 0; k < 1500; k++) {
        /* the step from t = 0 as the scheme applies it, clipping off (spline_clip = 2) */
        if (gp_pi_apply_phase(pi, 0, p, q, 0, &err) != GP_OK) {
            fprintf(stderr, "%s\n", err.message);
            CHECK(0);
            break;
        }
        double a = 0.0, b = 0.0;
        for (int i = 0; i < n; i++)
            a += q[i] * q[i], b += p[i] * p[i];
        lam = sqrt(a / b);
        for (int i = 0; i < n; i++)
            p[i] = q[i] / sqrt(a);
    }
    free(p);
    free(q);
    gp_pi_free(pi);
    return lam;
}

/* (b): mass and P(x > 0.9) at t_end from the C4 start, T/100 */
static int stepped(int cx, int cv, int rest_mean, double t_end, double *mass, double *p_end) {
    gp_pi *pi = make(cx, cv, rest_mean, 0, TWO_PI / 100);
    CHECK(pi != NULL);
    if (!pi)
        return 0;
    const gp_spline *s = gp_spline_of(pi);
    gp_error err;
    int ok = 1;
    double m0 = gp_spline_mass(s, gp_pi_density(pi));
    long steps = lround(t_end / (TWO_PI / 100));
    for (long k = 0; ok && k < steps; k++)
        ok = gp_pi_step(pi, &err) == GP_OK;
    CHECK(ok);
    const double *p = gp_pi_density(pi);
    /* P(x > 0.9): the spline's exact bin integrals on a display whose last x bin is the strip */
    gp_display d = {20, 60, -1.0, 1.0, -1.5, 1.5};
    double *joint = malloc(20 * 60 * sizeof *joint);
    ok = ok && gp_spline_display(s, p, &d, joint, &err) == GP_OK;
    CHECK(ok);
    double strip = 0.0;
    for (int iv = 0; iv < 60; iv++)
        strip += joint[iv * 20 + 19] * 0.1 * 0.05;
    *mass = gp_spline_mass(s, p) / m0;
    *p_end = strip;
    free(joint);
    gp_pi_free(pi);
    return ok;
}

int main(void) {
    double lam_point = frozen_growth(0), lam_mean = frozen_growth(1);
    printf("(a) frozen step, s = 0.5, 40 x 60, T/200, t = 0: growth per step %.4f (point value), "
           "%.4f (rest_mean)\n", lam_point, lam_mean);
    CHECK(lam_point > 1.1);
    CHECK(lam_mean <= 1.0 + 1e-3);

    const double t_end = 2.25 * TWO_PI;
    double m40, p40, m80, p80, m40d, p40d;
    if (!stepped(40, 60, 1, t_end, &m40, &p40) || !stepped(80, 120, 1, t_end, &m80, &p80) ||
        !stepped(40, 60, 0, t_end, &m40d, &p40d))
        return gp_test_finish("test_spline_restitution");
    gp_mc_opts o;
    gp_test_c4_mc(&o, 100000, TWO_PI / 400.0, &t_end, 3);
    o.model.restitution = 0.5;
    o.display = (gp_display){20, 60, -1.0, 1.0, -1.5, 1.5};
    gp_result r;
    gp_error err;
    if (gp_mc_run(&o, NULL, &r, NULL, &err) != GP_OK) {
        fprintf(stderr, "mc: %s\n", err.message);
        CHECK(0);
        return gp_test_finish("test_spline_restitution");
    }
    double mc = 0.0;
    for (int iv = 0; iv < 60; iv++)
        mc += r.frames[0].joint[iv * 20 + 19] * 0.1 * 0.05;
    double se = sqrt(mc * (1.0 - mc) / (double)o.samples), tol = 4.0 * se + fabs(p40 - p80);
    printf("(b) s = 0.5 at 2.25T, T/100: mass %.4f (40 x 60), %.4f (80 x 120), %.4f (point value, "
           "40 x 60); P(x > 0.9) MC %.4f +- %.4f, PI %.4f / %.4f (point value %.4f), tolerance %.4f\n",
           m40, m80, m40d, mc, se, p40, p80, p40d, tol);
    CHECK(fabs(m40 - 1.0) <= 0.05);
    CHECK(fabs(m80 - 1.0) <= 0.05);
    CHECK_CLOSE(p40, mc, tol);
    CHECK(fabs(p40d - mc) > tol); /* the point value's error is outside it */
    gp_result_free(&r);
    return gp_test_finish("test_spline_restitution");
}
