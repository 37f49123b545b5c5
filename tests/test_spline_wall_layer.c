/* Where the spline scheme's mass gain on the rattle model with s < 1 comes from
 * (docs/SPLINE.md, "Where the mass gain at s < 1 comes from"). Case C4 (SPEC 2.3: alpha
 * 0.05, f0 0.1, f1 0.3, D 0.005, s 0.9, box [-1, 1] x [-1.5, 1.5], start (0, 0.5)) on
 * 40 x 60 cells with dt = T/100, three periods, then one step taken apart:
 *  - the noise quadrature is not the cause: every row's Gauss–Hermite sum is recomputed
 *    with a 200-point midpoint rule in the normal CDF variable u = Phi(z) (which
 *    integrates the jump at an impact onset in z to O(1/200)), and the mass of the step
 *    with the accurate rule must equal the scheme's to within 5% of the step's gain;
 *  - the end cells are: the exactly transported density (the accurate rule at 16 x 240
 *    points per end cell and wall) is integrated over the two end cells x in [-1, -1 + h]
 *    and [1 - h, 1] and set against the integral of the spline through its node values
 *    there; the excess must be 80% .. 120% of the step's gain (measured on 40 x 60 at 3T:
 *    gain 1.50e-5, end cells 1.68e-5, the next cells -1e-6 between them).
 * Both are measurements of the present scheme, not targets: the gain is a known
 * limitation (docs/SPLINE.md). The test fails if the gain disappears (< 1e-6), which is
 * the moment to replace it by a conservation test. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "pi/spline_impl.h"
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

/* The step's value at (x, v) with the noise integral by an nu-point rule in u = Phi(z);
 * *ok = 0 where the first backward map has no unique past (a wall node at rest). */
static double accurate_value(const gp_spline *s, const double *c, const double *zq, int nu,
                             double t0, double dt, double x, double v, int *ok) {
    double tb = t0 + dt, tm = t0 + 0.5 * dt, sigma = sqrt(s->D * dt), y[2], S[2];
    int imp;
    *ok = back(s, tb, tm, x, v, y, &imp) && imp <= 1;
    if (!*ok)
        return 0.0;
    double ja = exp(s->damping * 0.5 * dt) * pow(s->model.restitution, -2.0 * imp), sum = 0.0;
    for (int k = 0; k < nu; k++) {
        int imp2;
        if (!back(s, tm, t0, y[0], y[1] + sigma * zq[k], S, &imp2) || imp2 > 1)
            continue; /* no unique past: dropped, as the scheme does */
        sum += exp(s->damping * 0.5 * dt) * pow(s->model.restitution, -2.0 * imp2) *
               gp_spline_value(s, c, S[0], S[1]);
    }
    return ja * sum / nu;
}

int main(void) {
    gp_model m = {0};
    m.type = GP_MODEL_RATTLE;
    m.omega = 1.0;
    m.alpha = 0.05;
    m.f0 = 0.1;
    m.f1 = 0.3;
    m.restitution = 0.9;
    gp_spline_opts o;
    gp_spline_opts_default(&o);
    o.flow.rtol = 1e-8; /* the engine's flow tolerances */
    o.flow.atol = 1e-10;
    gp_spline_box box = {-1.0, 1.0, -1.5, 1.5, 40, 60};
    gp_spline *s = NULL;
    gp_spline_plan *pl = NULL;
    gp_error err;
    const double T = 2.0 * pi, dt = T / 100;
    CHECK(gp_spline_create(&s, &m, 0.005, &box, &o, &err) == GP_OK);
    CHECK(s && gp_spline_plan_create(&pl, s, 0.0, dt, &err) == GP_OK);
    if (!s || !pl)
        return gp_test_finish("test_spline_wall_layer");
    int n = s->n, ok = 1;
    double *p = malloc((size_t)n * sizeof *p), *pg = malloc((size_t)n * sizeof *pg);
    double *pa = malloc((size_t)n * sizeof *pa);
    double *work = malloc((size_t)gp_spline_work_size(s) * sizeof *work);
    double *work2 = malloc((size_t)gp_spline_work_size(s) * sizeof *work2);
    gp_spline_gaussian(s, 0.0, 0.5, 0.01, 0.01, p);
    for (int k = 0; k < 300 && ok; k++)
        ok = gp_spline_plan_step(pl, p, &err) == GP_OK;
    CHECK(ok);
    double t0 = 3.0 * T, m0 = gp_spline_mass(s, p);
    gp_spline_op op;
    CHECK(gp_spline_op_build(s, t0, dt, &op, &err) == GP_OK);
    const double *c = gp_spline_coefficients(s, p, work);
    for (int i = 0; i < n; i++) {
        double sum = 0.0;
        for (long e = op.row_ptr[i]; e < op.row_ptr[i + 1]; e++)
            sum += op.val[e] * c[op.col[e]];
        pg[i] = sum;
    }
    double gain = gp_spline_mass(s, pg) - m0;
    enum { NU = 200 };
    double zq[NU];
    for (int k = 0; k < NU; k++)
        zq[k] = normal_quantile((k + 0.5) / NU);
    for (int i = 0; i < n; i++) {
        int good;
        pa[i] = accurate_value(s, c, zq, NU, t0, dt, s->x[i], s->v[i], &good);
        if (!good) { /* a wall node at rest: the mean of its neighbours, as the scheme */
            int a, b;
            pa[i] = 0.5 * (accurate_value(s, c, zq, NU, t0, dt, s->x[i], s->v[i - s->nx], &a) +
                           accurate_value(s, c, zq, NU, t0, dt, s->x[i], s->v[i + s->nx], &b));
        }
    }
    double gain_accurate = gp_spline_mass(s, pa) - m0;
    /* the end cells: exact transported density against the spline through pa */
    const double *ca = gp_spline_coefficients(s, pa, work2);
    double h = s->bx.h, hv = s->bv.h, excess = 0.0;
    enum { NX = 16, NV = 4, NU2 = 64 };
    double zq2[NU2];
    for (int k = 0; k < NU2; k++)
        zq2[k] = normal_quantile((k + 0.5) / NU2);
    for (int wall = 0; wall < 2; wall++) {
        double xa = wall ? 1.0 - h : -1.0, exact = 0.0, interp = 0.0;
        for (int kv = 0; kv < (s->nv - 1) * NV; kv++) {
            double v = box.v_lo + (kv + 0.5) * hv / NV;
            for (int kx = 0; kx < NX; kx++) {
                double x = xa + (kx + 0.5) * h / NX, wgt = (h / NX) * (hv / NV);
                int good;
                exact += wgt * accurate_value(s, c, zq2, NU2, t0, dt, x, v, &good);
                interp += wgt * gp_spline_value(s, ca, x, v);
            }
        }
        excess += interp - exact;
    }
    printf("C4, 40 x 60 cells, T/100, step from 3T: mass %.9f, gain of the step %.3e (with a "
           "%d-point rule in Phi(z): %.3e); spline minus exact over the two end cells %.3e "
           "(%.0f%% of the gain)\n",
           m0, gain, NU, gain_accurate, excess, 100.0 * excess / gain);
    CHECK(gain > 1e-6); /* the known gain (docs/SPLINE.md): still there */
    CHECK(fabs(gain_accurate - gain) <= 0.05 * fabs(gain)); /* not the noise quadrature */
    CHECK(excess >= 0.8 * gain && excess <= 1.2 * gain);  /* the end cells */
    gp_spline_op_free(&op);
    free(p);
    free(pg);
    free(pa);
    free(work);
    free(work2);
    gp_spline_plan_free(pl);
    gp_spline_free(s);
    return gp_test_finish("test_spline_wall_layer");
}
