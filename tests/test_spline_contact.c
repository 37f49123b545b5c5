/* The spline scheme at the contact lines of the piecewise model (docs/SPLINE.md, "Contact
 * lines"). Case C3b (MODELS.md §2.2: alpha 0.1, f0 0.4, f1 0.1, Omega 0.75, kappa 1.2 / 0.8,
 * Th = T/2, D = 2 pi 0.0004), 100 x 72 cells on [-1.8, 3.2] x [-1.8, 1.8], dt = T/12, from the case's
 * Gaussian start.
 *
 * 1. One step taken apart: the step from 29T + 3 dt, where the density's peak passes the line
 *    x = +1 at small speeds (with point-value rows this step gained 6.2e-5 of mass, the next
 *    lost 8.9e-5). Over the region of the line at the slow speeds, R = [1 - 16 h_x, 1 + 16 h_x]
 *    x [-0.7, 0.7], the integral of the spline through the step's node values is set against
 *    an independent computation of the transported density's integral there: 4 x 4
 *    Gauss–Legendre points per cell and, for the noise, a composite Gauss–Legendre rule in z
 *    (64 pieces of 4 points on [-8, 8]) instead of the scheme's Gauss–Hermite rule (which a
 *    kink of the integrand in z slows down). Exact transport and diffusion conserve mass, so
 *    the difference is the step's mass error in R. It must be below 2e-6 (measured -7.5e-7).
 *    The spline through the transported density's point values at the nodes (the rows before
 *    the contact rows) is checked to miss it by more than tenfold that bound (measured 6.2e-5).
 * 2. Conservation over a run without renormalisation: the mass at 30T within 1e-4 of 1
 *    (measured 0.99998; with point rows 0.99913: the loss that made the spline's KS distance
 *    to Monte Carlo on C3b larger than the closed-form scheme's), and the change over the
 *    thirtieth period below 1e-5 (measured -1.2e-6; point rows -3.0e-5).
 * 3. First passage into x < -1 (the first back-side contact; docs/SPLINE.md, "Contact rows
 *    with an absorbing region"): the window of x = -1 reaches into the region and that line
 *    has no contact rows; the window of x = +1, [-0.2, 2.2], lies outside it and keeps them.
 *    (a) The step of 1. with the region on: no backward path of the independent rule from R
 *    reaches x < -1 (so the transported density in R is the one computed there), and the
 *    absorbing operator's rows meet it within the same 2e-6 (measured -7.5e-7; point rows
 *    6.2e-5). (b) A first-passage run of gp_pi_run to 30T: survival + absorbed probability
 *    + what left otherwise is 1, and "otherwise" is the box edges plus the steps' mass error
 *    (as in 2., whose run without the region keeps 0.99998 and bounds it by 1e-4); it must
 *    be below 1e-4 (measured 2.6e-5; point rows 8.7e-4). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "gearpi/grid.h"
#include "gearpi/pi.h"
#include "pi/spline/spline_impl.h"
#include "reference_cases.h"
#include "spline_product.h"
#include "spline_run.h"
#include "testutil.h"

static const double pi = 3.14159265358979323846;

enum { NZ_PIECES = 64, NZ_GL = 4, NZ = NZ_PIECES * NZ_GL };

typedef struct exact_rule {
    const gp_spline *s;
    const double *c; /* coefficients of the step's start density */
    double t0, dt;
    double z[NZ], g[NZ];
    long in_region; /* backward points with x < -1 (the region of part 3) */
} exact_rule;

static void back(const gp_spline *s, double ta, double tb, double x, double v, double out[2]) {
    gp_state st = {x, v, GP_FREE};
    gp_error err;
    if (gp_model_flow(&s->model, &s->opts.flow, ta, tb, &st, NULL, &err) != GP_OK)
        fprintf(stderr, "flow: %s\n", err.message);
    out[0] = st.x;
    out[1] = st.v;
}

/* The step's transported density at (x, v): half flow back, the Gaussian convolution in v by
 * the composite rule, half flow back, the Liouville factor exp(alpha dt). */
static double transported(const exact_rule *r, double x, double v) {
    const gp_spline *s = r->s;
    double tb = r->t0 + r->dt, tm = r->t0 + 0.5 * r->dt, sigma = sqrt(s->D * r->dt), y[2], S[2];
    back(s, tb, tm, x, v, y);
    exact_rule *rw = (exact_rule *)r;
    rw->in_region += y[0] < -1.0;
    double sum = 0.0;
    for (int k = 0; k < NZ; k++) {
        back(s, tm, r->t0, y[0], y[1] + sigma * r->z[k], S);
        rw->in_region += S[0] < -1.0;
        sum += r->g[k] * gp_spline_value(s, r->c, S[0], S[1]);
    }
    return exp(s->damping * r->dt) * sum;
}

/* The cells [cx0, cx1) x [cv0, cv1) of the grid, integrated by NZ_GL x NZ_GL Gauss–Legendre
 * points per cell (gx, gw on [-1, 1]). */
typedef struct cells {
    int cx0, cx1, cv0, cv1;
    double gx[NZ_GL], gw[NZ_GL];
} cells;

/* The integral over R of the spline with coefficients coef, or (coef NULL) of r's
 * transported density. */
static double cells_integral(const exact_rule *r, const cells *R, const double *coef) {
    const gp_spline *s = r->s;
    double hx = s->bx.h, hv = s->bv.h, sum = 0.0;
    for (int jv = R->cv0; jv < R->cv1; jv++)
        for (int jx = R->cx0; jx < R->cx1; jx++) {
            double x0 = s->box.x_lo + jx * hx, v0 = s->box.v_lo + jv * hv;
            for (int a = 0; a < NZ_GL; a++)
                for (int b = 0; b < NZ_GL; b++) {
                    double x = x0 + 0.5 * hx * (1.0 + R->gx[a]);
                    double v = v0 + 0.5 * hv * (1.0 + R->gx[b]);
                    double w = 0.25 * hx * hv * R->gw[a] * R->gw[b];
                    sum += w * (coef ? gp_spline_value(s, coef, x, v) : transported(r, x, v));
                }
        }
    return sum;
}

/* C3b's engine on 100 x 72 cells with the spline scheme, from the Gaussian (1.1, 0),
 * variances 0.04, with steps of dt and the engine's flow tolerances. */
static gp_pi *c3b_engine(double dt) {
    gp_model m = gp_test_c3_model(0.75);
    gp_pi_opts po;
    gp_test_spline_opts(&po, dt, 0);
    po.flow.rtol = 1e-8;
    po.flow.atol = 1e-10;
    gp_spline_box box = {-1.8, 3.2, -1.8, 1.8, 100, 72};
    return gp_test_spline_engine(&m, 2.0 * pi * 0.0004, box, &po, 0.0, 1.1, 0.0, 0.04, 0.04);
}

/* C3b's spline on 100 x 72 cells, with the absorbing region x < -1 if `absorb`. */
static gp_spline *c3b(int absorb) {
    gp_model m = gp_test_c3_model(0.75);
    gp_spline_opts o;
    gp_spline_opts_default(&o);
    o.flow.rtol = 1e-8; /* the engine's flow tolerances */
    o.flow.atol = 1e-10;
    o.absorb = (gp_absorb){absorb, 1, -1.0};
    gp_spline_box box = {-1.8, 3.2, -1.8, 1.8, 100, 72};
    gp_spline *s = NULL;
    gp_error err;
    if (gp_spline_create(&s, &m, 2.0 * pi * 0.0004, &box, &o, &err) != GP_OK)
        fprintf(stderr, "%s\n", err.message);
    return s;
}

int main(void) {
    gp_spline *s = c3b(0);
    CHECK(s != NULL);
    if (!s)
        return gp_test_finish("test_spline_contact");
    const int M = 12;
    const double T = 2.0 * pi / 0.75, dt = T / M;
    gp_pi *run = c3b_engine(dt);
    gp_error err;
    CHECK(run != NULL);
    int n = s->n, ok = run != NULL;
    double *p = malloc((size_t)n * sizeof *p), *pn = malloc((size_t)n * sizeof *pn);
    double *pp = malloc((size_t)n * sizeof *pp);
    double *work = malloc((size_t)gp_spline_work_size(s) * sizeof *work);
    double *work2 = malloc((size_t)gp_spline_work_size(s) * sizeof *work2);
    exact_rule *r = malloc(sizeof *r);
    const int n0 = 29 * M + 3;
    for (int k = 0; k < n0 && ok; k++)
        ok = gp_pi_step(run, &err) == GP_OK;
    CHECK(ok);
    if (run)
        gp_test_spline_density(run, p);
    else
        gp_spline_gaussian(s, 1.1, 0.0, 0.04, 0.04, p);
    gp_pi_free(run);

    /* 1. the step from n0 dt, without clipping: pn = op(spline of p) */
    gp_spline_op op;
    CHECK(gp_spline_op_build(s, n0 * dt, dt, &op, &err) == GP_OK);
    const double *c = gp_spline_coefficients(s, p, work);
    gp_test_spline_product(&op, c, n, pn);
    r->s = s;
    r->c = c;
    r->t0 = n0 * dt;
    r->dt = dt;
    cells R;
    double *gx = R.gx, *gw = R.gw;
    CHECK(gp_gauss_legendre(NZ_GL, gx, gw, &err) == GP_OK);
    for (int q = 0; q < NZ_PIECES; q++) {
        double lo = -8.0 + 16.0 * q / NZ_PIECES, hi = lo + 16.0 / NZ_PIECES;
        for (int k = 0; k < NZ_GL; k++) {
            double z = 0.5 * (lo + hi) + 0.5 * (hi - lo) * gx[k];
            r->z[q * NZ_GL + k] = z;
            r->g[q * NZ_GL + k] = 0.5 * (hi - lo) * gw[k] * exp(-0.5 * z * z) / sqrt(2.0 * pi);
        }
    }
    /* the point values of the transported density at the nodes of R (elsewhere the step's) */
    double hx = s->bx.h, hv = s->bv.h;
    int cx0 = (int)lround((1.0 - 16 * hx - s->box.x_lo) / hx), cx1 = cx0 + 32;
    int cv0 = (int)lround((-0.7 - s->box.v_lo) / hv), cv1 = (int)lround((0.7 - s->box.v_lo) / hv);
    R.cx0 = cx0, R.cx1 = cx1, R.cv0 = cv0, R.cv1 = cv1;
    for (int i = 0; i < n; i++) {
        int ix = i % s->nx, iv = i / s->nx;
        pp[i] = (ix >= cx0 && ix <= cx1 && iv >= cv0 && iv <= cv1)
                    ? transported(r, s->x[i], s->v[i])
                    : pn[i];
    }
    const double *cn = gp_spline_coefficients(s, pn, work2);
    double exact = cells_integral(r, &R, NULL), rows = cells_integral(r, &R, cn);
    const double *cp = gp_spline_coefficients(s, pp, work2);
    double points = cells_integral(r, &R, cp);
    printf("step from 29T + 3 dt, R = [%.2f, %.2f] x [-0.7, 0.7]: transported %.9f, contact "
           "rows %+.3e, point values %+.3e\n",
           s->box.x_lo + cx0 * hx, s->box.x_lo + cx1 * hx, exact, rows - exact, points - exact);
    CHECK(exact > 0.1); /* the density's peak is in R */
    CHECK(fabs(rows - exact) < 2e-6);
    CHECK(fabs(points - exact) > 10.0 * 2e-6);
    gp_spline_op_free(&op);

    /* 3a. the same step with the region x < -1 absorbing */
    gp_spline *sa = c3b(1);
    CHECK(sa && sa->contact_ix[0] < 0 && sa->contact_ix[1] == s->contact_ix[1]);
    CHECK(r->in_region == 0);
    if (sa) {
        gp_spline_op opa;
        CHECK(gp_spline_op_build(sa, n0 * dt, dt, &opa, &err) == GP_OK);
        gp_test_spline_product(&opa, c, n, pn);
        gp_spline_op_free(&opa);
        double rows_a = cells_integral(r, &R, gp_spline_coefficients(sa, pn, work2));
        printf("the same step, x < -1 absorbing: rows %+.3e (backward points of R in the "
               "region: %ld)\n",
               rows_a - exact, r->in_region);
        CHECK(fabs(rows_a - exact) < 2e-6);
        gp_spline_free(sa);
    }

    /* 2. a run from the start to 30T, as the scheme steps (with clipping) */
    double m29 = 0.0;
    run = c3b_engine(dt);
    CHECK(run != NULL);
    ok = run != NULL;
    for (int k = 0; k < 30 * M && ok; k++) {
        ok = gp_pi_step(run, &err) == GP_OK;
        if (k + 1 == 29 * M)
            m29 = gp_spline_mass(s, gp_pi_density(run));
    }
    CHECK(ok);
    double m30 = run ? gp_spline_mass(s, gp_pi_density(run)) : 0.0;
    gp_pi_free(run);
    printf("mass at 29T %.9f, at 30T %.9f: change over the period %+.3e\n", m29, m30, m30 - m29);
    CHECK(fabs(m30 - 1.0) < 1e-4);
    CHECK(fabs(m30 - m29) < 1e-5);

    /* 3b. first passage into x < -1 by gp_pi_run */
    gp_pi_problem pb = gp_test_c3_problem(0.75, 0.0004, 100, 72);
    gp_pi_opts po;
    gp_pi_opts_default(&po);
    snprintf(po.scheme, sizeof po.scheme, "spline");
    po.dt = dt;
    po.absorb = (gp_absorb){1, 1, -1.0};
    double t_end = 30.0 * T;
    gp_pi_outputs out = {0};
    out.t_end = t_end;
    out.n_times = 1;
    out.times = &t_end;
    out.display_nx = 100, out.display_nv = 72;
    gp_result res;
    CHECK(gp_pi_run(&pb, &po, &out, NULL, &res, NULL, &err) == GP_OK);
    CHECK(res.n_survival == 30 * M + 1);
    if (res.n_survival == 30 * M + 1) {
        double absorbed = 0.0, surv = res.survival[30 * M];
        for (int k = 1; k <= 30 * M; k++)
            absorbed += res.first_passage[k] * (res.survival_t[k] - res.survival_t[k - 1]);
        printf("first passage into x < -1 by 30T: survival %.6f, absorbed %.6f, otherwise "
               "lost %+.3e\n",
               surv, absorbed, 1.0 - surv - absorbed);
        CHECK(absorbed > 0.01); /* the region is reached */
        CHECK(fabs(1.0 - surv - absorbed) < 1e-4);
    }
    gp_result_free(&res);

    gp_spline_free(s);
    free(p);
    free(pn);
    free(pp);
    free(work);
    free(work2);
    free(r);
    return gp_test_finish("test_spline_contact");
}
