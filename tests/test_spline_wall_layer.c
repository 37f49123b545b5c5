/* The spline scheme at the pressed walls of the rattle model with s < 1 (docs/SPLINE.md,
 * "Walls of the rattle model", "Pressed walls"). Case C4 (MODELS.md §2.3: alpha 0.05, f0 0.1,
 * f1 0.3, D 0.005, s 0.9, box [-1, 1] x [-1.5, 1.5], start (0, 0.5)), dt = T/100.
 *
 * 1. One step taken apart (40 x 60 and 40 x 240 cells, from 3T, when the force presses on
 *    the wall x = +1): for every wall node of that wall whose row is the end-cell integral
 *    (v^2 < 2 |a| h_x), the integral over the end cell [1 - h_x, 1] at its v of the spline
 *    through the step's node values is set against an independent computation of the
 *    transported density's integral there: 64 Gauss–Legendre points graded towards the wall
 *    (8 pieces, each a quarter of the next) and a 200-point midpoint rule in the normal CDF
 *    variable u = Phi(z) for the noise (which integrates the jump at an impact onset in z to
 *    O(1/200)), against the scheme's 16 points and Gauss–Hermite rule. They must agree within
 *    0.5% (measured: at most 0.03%). The wall node's point value, which the scheme took before,
 *    gives end-cell integrals up to 1.02 (40 x 60) and 1.07 (40 x 240) times the transported
 *    one in this step (measured); checked to exceed the new rows' error tenfold. A few
 *    percent per step is enough: the slow particles in the end cell bounce back onto the
 *    wall within a few steps, so the excess feeds itself and grew exponentially (40 x 240:
 *    mass 2.27 at 10T, 25.7 at 30T).
 * 2. Conservation where the point-value rows made the scheme unstable: on 40 x 240 cells
 *    (h_v = h_x / 4) the mass must stay within 0.5% of 1 up to 10T (measured: 1.0029) and
 *    change by less than 4e-4 over the tenth period (measured 1.5e-4; the 40 x 60 grid of C4
 *    gains 1.65e-4 per period in its periodic regime, 80 x 120 loses 1.1e-4, 160 x 240 loses
 *    5.7e-5: docs/SPLINE.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "gearpi/grid.h"
#include "pi/spline/spline_impl.h"
#include "reference_cases.h"
#include "spline_product.h"
#include "spline_run.h"
#include "testutil.h"

static const double pi = 3.14159265358979323846;

/* Inverse of the standard normal distribution function by Newton's method on erfc. */
static double normal_quantile(double u) {
    double z = 0.0;
    for (int k = 0; k < 100; k++) {
        double F = 0.5 * erfc(-z / sqrt(2.0)), f = exp(-0.5 * z * z) / sqrt(2.0 * pi);
        double dz = (F - u) / f;
        dz = dz > 2.0 ? 2.0 : dz < -2.0 ? -2.0 : dz;
        z -= dz;
        if (fabs(dz) < 1e-14)
            break;
    }
    return z;
}

static int back(const gp_spline *s, double ta, double tb, double x, double v, double out[2],
                int *impacts) {
    gp_state st = {x, v, GP_FREE};
    gp_flow_record rec;
    gp_error err;
    gp_status r = gp_model_flow(&s->model, &s->opts.flow, ta, tb, &st, &rec, &err);
    out[0] = st.x;
    out[1] = st.v;
    *impacts = rec.impacts;
    return r == GP_OK;
}

/* The step's transported density at (x, v) (Strang: half flow back, noise, half flow back,
 * Liouville Jacobians with 1/s^2 per impact) with the noise integral by an nu-point rule in
 * u = Phi(z); paths without a unique past or with more than one impact in a half step
 * contribute 0, as in the scheme. */
static double transported(const gp_spline *s, const double *c, const double *zq, int nu,
                          double t0, double dt, double x, double v) {
    double tb = t0 + dt, tm = t0 + 0.5 * dt, sigma = sqrt(s->D * dt), y[2], S[2];
    int imp;
    if (!back(s, tb, tm, x, v, y, &imp) || imp > 1)
        return 0.0;
    double ja = exp(s->damping * 0.5 * dt) * pow(s->model.restitution, -2.0 * imp), sum = 0.0;
    for (int k = 0; k < nu; k++) {
        int imp2;
        if (!back(s, tm, t0, y[0], y[1] + sigma * zq[k], S, &imp2) || imp2 > 1)
            continue;
        sum += exp(s->damping * 0.5 * dt) * pow(s->model.restitution, -2.0 * imp2) *
               gp_spline_value(s, c, S[0], S[1]);
    }
    return ja * sum / nu;
}

/* C4's spline engine with steps of T/100 from the C4 start, the engine's flow tolerances. */
static gp_pi *c4(int cells_x, int cells_v) {
    gp_model m = gp_test_rattle_model(0.05, 0.1, 0.3, 0.9);
    gp_pi_opts o;
    gp_test_spline_opts(&o, 2.0 * pi / 100, 0);
    o.flow.rtol = 1e-8;
    o.flow.atol = 1e-10;
    gp_spline_box box = {-1.0, 1.0, -1.5, 1.5, cells_x, cells_v};
    return gp_test_spline_engine(&m, 0.005, box, &o, 0.0, 0.0, 0.5, 0.01, 0.01);
}

static void end_cell_rows(int cells_v) {
    gp_pi *run = c4(40, cells_v);
    gp_error err;
    const double T = 2.0 * pi, dt = T / 100;
    CHECK(run != NULL);
    if (!run)
        return;
    const gp_spline *s = gp_spline_of(run);
    int n = s->n, ok = 1;
    double *pg = malloc((size_t)n * sizeof *pg);
    double *work = malloc((size_t)gp_spline_work_size(s) * sizeof *work);
    double *work2 = malloc((size_t)gp_spline_work_size(s) * sizeof *work2);
    for (int k = 0; k < 300 && ok; k++)
        ok = gp_pi_step(run, &err) == GP_OK;
    CHECK(ok);
    const double *p = gp_pi_density(run);
    double t0 = 3.0 * T, h = s->bx.h;
    double a = gp_model_accel(&s->model, t0 + dt, 1.0, 0.0);
    CHECK(a > 0.0); /* the force presses on x = +1 */
    gp_spline_op op;
    CHECK(gp_spline_op_build(s, t0, dt, &op, &err) == GP_OK);
    const double *c = gp_spline_coefficients(s, p, work);
    gp_test_spline_product(&op, c, n, pg);
    const double *cg = gp_spline_coefficients(s, pg, work2);
    enum { NU = 200, PIECES = 8, NG = 8 };
    double zq[NU], gx[NG], gw[NG], g4x[4], g4w[4];
    for (int k = 0; k < NU; k++)
        zq[k] = normal_quantile((k + 0.5) / NU);
    CHECK(gp_gauss_legendre(NG, gx, gw, &err) == GP_OK);
    CHECK(gp_gauss_legendre(4, g4x, g4w, &err) == GP_OK); /* exact on the cubic end piece */
    int rows = 0;
    double worst = 0.0, point_min = INFINITY, point_max = 0.0;
    for (int iv = 0; iv < s->nv; iv++) {
        double v = s->v[iv * s->nx];
        if (!(v * v < 2.0 * a * h))
            continue;
        double exact = 0.0, spline = 0.0;
        for (int q = 0; q < PIECES; q++) { /* d from the wall in [h 4^(q-8), h 4^(q-7)] */
            double hi = h * pow(4.0, q + 1 - PIECES), lo = q == 0 ? 0.0 : hi / 4.0;
            for (int g = 0; g < NG; g++) {
                double d = 0.5 * (lo + hi) + 0.5 * (hi - lo) * gx[g];
                exact += 0.5 * (hi - lo) * gw[g] * transported(s, c, zq, NU, t0, dt, 1.0 - d, v);
            }
        }
        for (int g = 0; g < 4; g++)
            spline += 0.5 * h * g4w[g] * gp_spline_value(s, cg, 1.0 - 0.5 * h * (1.0 + g4x[g]), v);
        int iw = iv * s->nx + s->nx - 1;
        /* the wall node's point value instead (nodes at rest: the mean of the neighbours') */
        double pv = v == 0.0 ? 0.5 * (transported(s, c, zq, NU, t0, dt, 1.0, -s->bv.h) +
                                      transported(s, c, zq, NU, t0, dt, 1.0, s->bv.h))
                             : transported(s, c, zq, NU, t0, dt, 1.0, v);
        double point = spline + s->wall_om[0] * (pv - pg[iw]);
        printf("  v = %+.3f: end cell, transported %.6e, spline %.6e (%+.2f%%); with the "
               "point value %.6e (x %.2f)\n",
               v, exact, spline, 100.0 * (spline / exact - 1.0), point, point / exact);
        worst = fmax(worst, fabs(spline / exact - 1.0));
        point_min = fmin(point_min, point / exact);
        point_max = fmax(point_max, point / exact);
        rows++;
    }
    printf("C4, 40 x %d cells, step from 3T (a = %.4f at x = 1): %d pressed wall rows, largest "
           "end-cell error %.2f%%, point values %.2f .. %.2f times the transported integral\n",
           cells_v, a, rows, 100.0 * worst, point_min, point_max);
    CHECK(rows >= 3);
    CHECK(worst <= 5e-3);
    CHECK(point_max - 1.0 > 10.0 * worst);
    gp_spline_op_free(&op);
    free(pg);
    free(work);
    free(work2);
    gp_pi_free(run);
}

static void conservation(void) {
    gp_pi *run = c4(40, 240);
    gp_error err;
    CHECK(run != NULL);
    if (!run)
        return;
    const gp_spline *s = gp_spline_of(run);
    double m9 = 0.0;
    double m0 = gp_spline_mass(s, gp_pi_density(run)), worst = 0.0;
    int ok = 1;
    for (int k = 1; k <= 1000 && ok; k++) {
        ok = gp_pi_step(run, &err) == GP_OK;
        double m = gp_spline_mass(s, gp_pi_density(run)) / m0;
        worst = fmax(worst, fabs(m - 1.0));
        if (k == 900)
            m9 = m;
    }
    CHECK(ok);
    double m10 = gp_spline_mass(s, gp_pi_density(run)) / m0;
    gp_spline_stats st;
    gp_spline_engine_stats(run, &st);
    printf("C4, 40 x 240 cells, T/100: mass %.6f at 9T, %.6f at 10T (largest |m - 1| %.2e), "
           "clipped %.2e, dropped pairs %ld\n",
           m9, m10, worst, st.clipped_sum, st.dropped);
    CHECK(worst <= 5e-3);
    CHECK(fabs(m10 - m9) <= 4e-4);
    gp_pi_free(run);
}

int main(void) {
    end_cell_rows(60);
    end_cell_rows(240);
    conservation();
    return gp_test_finish("test_spline_wall_layer");
}
