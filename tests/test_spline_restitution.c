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
 *     0.1679). rest_mean = 1 is the default (gp_spline_opts_default) because it is stable.
 *     What is not fixed: with it the mass keeps falling, 0.76 at 5T and 0.54 at 10T on
 *     40 x 60 (docs/SPLINE.md), which the run's mass warning reports. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "gearpi/mc.h"
#include "pi/spline.h"
#include "reference_cases.h"
#include "testutil.h"

#define TWO_PI 6.28318530717958647692

static gp_spline *make(int cx, int cv, int rest_mean, int clip_off) {
    gp_model m = gp_test_c4_model();
    m.omega = 1.0;
    m.restitution = 0.5;
    gp_spline_opts o;
    gp_spline_opts_default(&o);
    o.threads = 1;
    o.rest_mean = rest_mean;
    if (clip_off)
        o.clip = GP_SPLINE_CLIP_OFF;
    gp_spline_box box = {-1.0, 1.0, -1.5, 1.5, cx, cv};
    gp_spline *s = NULL;
    gp_error err;
    if (gp_spline_create(&s, &m, 0.005, &box, &o, &err) != GP_OK)
        fprintf(stderr, "%s\n", err.message);
    return s;
}

/* (a): growth per step of the frozen operator's iterates (its largest eigenvalue in modulus) */
static double frozen_growth(int rest_mean) {
    gp_spline *s = make(40, 60, rest_mean, 1);
    CHECK(s != NULL);
    if (!s)
        return NAN;
    gp_spline_op op;
    gp_error err;
    double lam = NAN;
    if (gp_spline_op_build(s, 0.0, TWO_PI / 200, &op, &err) != GP_OK) {
        fprintf(stderr, "%s\n", err.message);
        CHECK(0);
        gp_spline_free(s);
        return NAN;
    }
    int n = gp_spline_n_nodes(s);
    const double *X = gp_spline_nodes_x(s), *V = gp_spline_nodes_v(s);
    double *p = malloc((size_t)n * sizeof *p), *q = malloc((size_t)n * sizeof *q);
    double *work = malloc((size_t)gp_spline_work_size(s) * sizeof *work);
    for (int i = 0; i < n; i++)
        p[i] = exp(-((X[i] - 1.0) * (X[i] - 1.0) + V[i] * V[i]) / 0.02);
    for (int k = 0; k < 1500; k++) {
        gp_spline_apply(s, &op, p, q, work, NULL);
        double a = 0.0, b = 0.0;
        for (int i = 0; i < n; i++)
            a += q[i] * q[i], b += p[i] * p[i];
        lam = sqrt(a / b);
        for (int i = 0; i < n; i++)
            p[i] = q[i] / sqrt(a);
    }
    free(p);
    free(q);
    free(work);
    gp_spline_op_free(&op);
    gp_spline_free(s);
    return lam;
}

/* (b): mass and P(x > 0.9) at t_end from the C4 start, T/100 */
static int stepped(int cx, int cv, int rest_mean, double t_end, double *mass, double *p_end) {
    gp_spline *s = make(cx, cv, rest_mean, 0);
    CHECK(s != NULL);
    if (!s)
        return 0;
    gp_spline_plan *pl = NULL;
    gp_error err;
    int ok = gp_spline_plan_create(&pl, s, 0.0, TWO_PI / 100, &err) == GP_OK;
    int n = gp_spline_n_nodes(s);
    double *p = malloc((size_t)n * sizeof *p);
    gp_spline_gaussian(s, 0.0, 0.5, 0.01, 0.01, p);
    double m0 = gp_spline_mass(s, p);
    long steps = lround(t_end / (TWO_PI / 100));
    for (long k = 0; ok && k < steps; k++)
        ok = gp_spline_plan_step(pl, p, &err) == GP_OK;
    CHECK(ok);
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
    free(p);
    gp_spline_plan_free(pl);
    gp_spline_free(s);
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
    if (gp_mc_run(&o, &r, NULL, &err) != GP_OK) {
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
