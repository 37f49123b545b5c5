/* Properties of the spline scheme's machinery (src/pi/spline*.c) that need no density
 * oracle:
 *  - results are bit-identical for 1 and 2 threads (operator build and steps);
 *  - an engine (gp_pi_create with the spline scheme) on a periodic system builds each of
 *    its M phases once, and its steps agree with operators built afresh for every step (to
 *    rounding: the times differ in the last bit);
 *  - the Liouville Jacobians (exp(damping t), 1/s^2 per impact) agree with central
 *    differences of the backward maps, for the smooth model, the piecewise model (contact
 *    and stiffness switches) and the rattle model (impacts with s = 0.9);
 *  - frame integrals are exact for a polynomial density, which the spline reproduces:
 *    mass, mean, covariance, region masses, bin averages and marginals against their
 *    closed forms;
 *  - the engine adapter (gp_pi_method_spline) plans, applies and interpolates like the
 *    direct API, and is the library's default scheme;
 *  - invalid options and boxes are refused with a message. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pi/engine/method.h"
#include "pi/spline/spline.h"
#include "reference_cases.h"
#include "spline_run.h"
#include "testutil.h"

extern const gp_pi_method gp_pi_method_spline;

static gp_model smooth_forced(void) {
    gp_model m = {0};
    m.type = GP_MODEL_SMOOTH;
    m.omega = 1.1;
    m.zeta = 0.1;
    m.eps = 0.1;
    m.a1 = 1.0;
    m.a3 = 0.2;
    m.f0 = 0.1;
    m.f1 = 0.3;
    return m;
}

static gp_spline *make(const gp_model *m, double D, gp_spline_box box, gp_spline_opts *o) {
    gp_spline *s = NULL;
    gp_error err;
    if (gp_spline_create(&s, m, D, &box, o, &err) != GP_OK)
        fprintf(stderr, "create: %s\n", err.message);
    return s;
}

static void test_threads(void) {
    gp_model m = smooth_forced();
    gp_spline_box box = {-2.5, 2.5, -2.5, 2.5, 30, 30};
    double *p[2];
    gp_spline_op op[2];
    for (int t = 0; t < 2; t++) {
        gp_spline_opts o;
        gp_spline_opts_default(&o);
        o.threads = t + 1;
        gp_spline *s = make(&m, 0.02, box, &o);
        CHECK(s != NULL);
        if (!s)
            return;
        CHECK(gp_spline_op_build(s, 0.3, 0.2, &op[t], NULL) == GP_OK);
        gp_pi_opts po;
        gp_test_spline_opts(&po, gp_model_period(&m) / 8, t + 1);
        gp_pi *pi = gp_test_spline_engine(&m, 0.02, box, &po, 0.0, 0.5, 0.0, 0.05, 0.05);
        CHECK(pi != NULL);
        int n = gp_spline_n_nodes(s);
        p[t] = calloc((size_t)n, sizeof *p[t]);
        for (int k = 0; pi && k < 12; k++)
            CHECK(gp_pi_step(pi, NULL) == GP_OK);
        if (pi)
            gp_test_spline_density(pi, p[t]);
        gp_pi_free(pi);
        gp_spline_free(s);
    }
    CHECK(op[0].nnz == op[1].nnz && op[0].nnz > 0);
    int same = op[0].nnz == op[1].nnz &&
               !memcmp(op[0].col, op[1].col, (size_t)op[0].nnz * sizeof *op[0].col) &&
               !memcmp(op[0].val, op[1].val, (size_t)op[0].nnz * sizeof *op[0].val) &&
               !memcmp(op[0].row_ptr, op[1].row_ptr, ((size_t)op[0].n + 1) * sizeof(long));
    CHECK(same);
    CHECK(!memcmp(p[0], p[1], 31 * 31 * sizeof(double)));
    for (int t = 0; t < 2; t++) {
        gp_spline_op_free(&op[t]);
        free(p[t]);
    }
}

static void test_phases(void) {
    gp_model m = gp_test_c3_model(0.85);
    gp_spline_opts o;
    gp_spline_opts_default(&o);
    o.threads = 1;
    gp_spline_box box = {-1.8, 3.2, -1.8, 1.8, 40, 30};
    gp_spline *s = make(&m, 2 * 3.14159265358979 * 0.0009, box, &o);
    int M = 8;
    double dt = gp_model_period(&m) / M;
    gp_pi_opts po;
    gp_test_spline_opts(&po, dt, 1);
    gp_pi *pi = gp_test_spline_engine(&m, 2 * 3.14159265358979 * 0.0009, box, &po, 0.0, 1.1, 0.0,
                                      0.04, 0.04);
    CHECK(s != NULL && pi != NULL);
    if (!s || !pi) {
        gp_spline_free(s);
        gp_pi_free(pi);
        return;
    }
    int n = gp_spline_n_nodes(s);
    double *p = malloc((size_t)n * sizeof *p), *q = malloc((size_t)n * sizeof *q),
           *r = malloc((size_t)n * sizeof *r);
    double *work = malloc((size_t)gp_spline_work_size(s) * sizeof *work);
    gp_spline_gaussian(s, 1.1, 0.0, 0.04, 0.04, q);
    for (int k = 0; k < 3 * M; k++) {
        CHECK(gp_pi_step(pi, NULL) == GP_OK);
        gp_spline_op op;
        CHECK(gp_spline_op_build(s, k * dt, dt, &op, NULL) == GP_OK);
        gp_spline_apply(s, &op, q, r, work, NULL);
        memcpy(q, r, (size_t)n * sizeof *q);
        gp_spline_op_free(&op);
    }
    gp_test_spline_density(pi, p);
    gp_spline_stats st;
    CHECK(gp_spline_engine_stats(pi, &st));
    CHECK(st.phases == M && st.built == M && st.steps == 3 * M);
    double worst = 0.0, peak = 0.0;
    for (int i = 0; i < n; i++) {
        worst = fmax(worst, fabs(p[i] - q[i]));
        peak = fmax(peak, fabs(q[i]));
    }
    printf("phases: %ld built for %ld steps; cached vs fresh operators differ by %.2e of the "
           "peak\n",
           st.built, st.steps, worst / peak);
    CHECK(worst <= 1e-9 * peak);
    CHECK(fabs(gp_pi_time(pi) - 3 * gp_model_period(&m)) < 1e-12);
    free(p);
    free(q);
    free(r);
    free(work);
    gp_pi_free(pi);
    gp_spline_free(s);
}

/* Build the operator with both Jacobians; return the largest relative difference of the
 * rows (entries differ only through the Jacobian factors) among rows away from walls. */
static void compare_jacobians(const char *name, gp_model m, double D, gp_spline_box box,
                              double t0, double dt, double tol, double min_fraction) {
    gp_spline_op op[2];
    gp_spline *s[2];
    for (int j = 0; j < 2; j++) {
        gp_spline_opts o;
        gp_spline_opts_default(&o);
        o.jacobian = j ? GP_SPLINE_DIFFERENCES : GP_SPLINE_LIOUVILLE;
        o.flow.rtol = 1e-12;
        o.flow.atol = 1e-14;
        s[j] = make(&m, D, box, &o);
        CHECK(s[j] != NULL);
        if (!s[j])
            return;
        CHECK(gp_spline_op_build(s[j], t0, dt, &op[j], NULL) == GP_OK);
    }
    int n = op[0].n, agree = 0, rows = 0;
    double worst = 0.0;
    for (int i = 0; i < n; i++) {
        if (op[0].row_ptr[i + 1] - op[0].row_ptr[i] != op[1].row_ptr[i + 1] - op[1].row_ptr[i])
            continue;
        double a = 0.0, b = 0.0;
        for (long e = op[0].row_ptr[i]; e < op[0].row_ptr[i + 1]; e++) {
            a += fabs(op[0].val[e]);
            b += fabs(op[1].val[e]);
        }
        if (a == 0.0)
            continue;
        rows++;
        double d = fabs(b / a - 1.0);
        if (d <= tol)
            agree++;
        worst = fmax(worst, d);
    }
    printf("%s: Liouville vs differences agree to %.0e on %d of %d rows (largest difference "
           "%.2e)\n",
           name, tol, agree, rows, worst);
    CHECK(rows > 0 && agree >= min_fraction * rows);
    for (int j = 0; j < 2; j++) {
        gp_spline_op_free(&op[j]);
        gp_spline_free(s[j]);
    }
}

static void test_jacobians(void) {
    compare_jacobians("smooth", smooth_forced(), 0.02, (gp_spline_box){-2.5, 2.5, -2.5, 2.5, 20, 20},
                      0.4, 0.3, 1e-6, 1.0);
    /* the piecewise flow is C1 only across |x| = 1: differences there are less accurate */
    compare_jacobians("piecewise", gp_test_c3_model(0.85), 0.02, (gp_spline_box){-1.8, 3.2, -1.8, 1.8, 24, 20},
                      1.0, 0.6, 1e-6, 0.95);
    /* impacts: rows whose difference stencil straddles a grazing or an impact differ */
    compare_jacobians("rattle s = 0.9", gp_test_rattle_model(0.05, 0.1, 0.3, 0.9), 0.005, (gp_spline_box){-1, 1, -1.5, 1.5, 30, 30},
                      0.0, 0.3, 1e-6, 0.9);
}

static void test_frame(void) {
    /* p(x, v) = (1 + 0.3 x)(1 - 0.2 v + 0.1 v^2) on [-1.5, 2] x [-1, 1.5]: quadratic per axis,
     * reproduced exactly by the spline (cubic along x, quintic along v) */
    gp_model m = gp_test_c3_model(0.85);
    gp_spline_opts o;
    gp_spline_opts_default(&o);
    o.degree_x = 3;
    gp_spline *s = make(&m, 0.01, (gp_spline_box){-1.5, 2.0, -1.0, 1.5, 14, 10}, &o);
    CHECK(s != NULL);
    if (!s)
        return;
    int n = gp_spline_n_nodes(s);
    const double *X = gp_spline_nodes_x(s), *V = gp_spline_nodes_v(s);
    double *p = malloc((size_t)n * sizeof *p);
    for (int i = 0; i < n; i++)
        p[i] = (1 + 0.3 * X[i]) * (1 - 0.2 * V[i] + 0.1 * V[i] * V[i]);
    gp_display d = {7, 5, -1.5, 2.0, -1.0, 1.5};
    gp_result r;
    CHECK(gp_result_alloc(&r, &d, 1, n, 0, NULL) == GP_OK);
    gp_frame *f = &r.frames[0];
    CHECK(gp_spline_fill_frame(s, p, 2.5, &d, f, NULL) == GP_OK);
    /* closed forms: F_q(a, b) = int_a^b x^q (1 + 0.3 x) dx, G_q = int v^q (1 - 0.2 v + 0.1 v^2) dv */
#define PX(q, a, b) ((pow(b, q + 1) - pow(a, q + 1)) / (q + 1) + 0.3 * (pow(b, q + 2) - pow(a, q + 2)) / (q + 2))
#define PV(q, a, b)                                                                          \
    ((pow(b, q + 1) - pow(a, q + 1)) / (q + 1) - 0.2 * (pow(b, q + 2) - pow(a, q + 2)) / (q + 2) + \
     0.1 * (pow(b, q + 3) - pow(a, q + 3)) / (q + 3))
    double mass = PX(0, -1.5, 2.0) * PV(0, -1.0, 1.5);
    double ex = PX(1, -1.5, 2.0) * PV(0, -1.0, 1.5) / mass, ev = PX(0, -1.5, 2.0) * PV(1, -1.0, 1.5) / mass;
    double exx = PX(2, -1.5, 2.0) * PV(0, -1.0, 1.5) / mass, evv = PX(0, -1.5, 2.0) * PV(2, -1.0, 1.5) / mass;
    double exv = PX(1, -1.5, 2.0) * PV(1, -1.0, 1.5) / mass;
    CHECK_CLOSE(f->t, 2.5, 0.0);
    CHECK_CLOSE(f->mass, mass, 1e-12);
    CHECK_CLOSE(f->mean[0], ex, 1e-12);
    CHECK_CLOSE(f->mean[1], ev, 1e-12);
    CHECK_CLOSE(f->cov[0], exx - ex * ex, 1e-12);
    CHECK_CLOSE(f->cov[1], exv - ex * ev, 1e-12);
    CHECK_CLOSE(f->cov[2], evv - ev * ev, 1e-12);
    CHECK_CLOSE(f->region[GP_REGION_BACK], PX(0, -1.5, -1.0) * PV(0, -1.0, 1.5), 1e-12);
    CHECK_CLOSE(f->region[GP_REGION_SEPARATED], PX(0, -1.0, 1.0) * PV(0, -1.0, 1.5), 1e-12);
    CHECK_CLOSE(f->region[GP_REGION_DRIVE], PX(0, 1.0, 2.0) * PV(0, -1.0, 1.5), 1e-12);
    CHECK_CLOSE(gp_spline_mass(s, p), mass, 1e-12);
    double hx = 3.5 / 7, hv = 2.5 / 5;
    for (int iv = 0; iv < d.nv; iv++)
        for (int ix = 0; ix < d.nx; ix++) {
            double a = -1.5 + ix * hx, c = -1.0 + iv * hv;
            double avg = PX(0, a, a + hx) * PV(0, c, c + hv) / (hx * hv);
            CHECK_CLOSE(f->joint[iv * d.nx + ix], avg, 1e-12);
        }
    for (int ix = 0; ix < d.nx; ix++) {
        double a = -1.5 + ix * hx;
        CHECK_CLOSE(f->marginal_x[ix], PX(0, a, a + hx) / hx * PV(0, -1.0, 1.5), 1e-12);
    }
    for (int iv = 0; iv < d.nv; iv++) {
        double c = -1.0 + iv * hv;
        CHECK_CLOSE(f->marginal_v[iv], PV(0, c, c + hv) / hv * PX(0, -1.5, 2.0), 1e-12);
    }
    CHECK(!memcmp(f->native, p, (size_t)n * sizeof *p));
#undef PX
#undef PV
    gp_result_free(&r);
    free(p);
    gp_spline_free(s);
}

static void test_adapter(void) {
    gp_pi_problem pb;
    memset(&pb, 0, sizeof pb);
    pb.model = smooth_forced();
    pb.D = 0.02;
    pb.x_lo = pb.v_lo = -2.5;
    pb.x_hi = pb.v_hi = 2.5;
    pb.cells_x = pb.cells_v = 30;
    pb.mean_x = 0.5;
    pb.var_x = pb.var_v = 0.05;
    gp_pi_opts o;
    memset(&o, 0, sizeof o);
    strcpy(o.scheme, "spline");
    o.dt = 0.2;
    o.threads = 1;
    gp_flow_opts_default(&o.flow);
    const gp_pi_method *m = &gp_pi_method_spline;
    CHECK(!strcmp(m->info.name, "spline"));
    /* the library's default scheme is the registry's first entry, the case file's default */
    gp_pi_opts dflt;
    gp_pi_opts_default(&dflt);
    CHECK(!strcmp(dflt.scheme, gp_pi_scheme_at(0)->name) && !strcmp(dflt.scheme, "spline"));
    void *state = NULL, *phase = NULL;
    gp_pi_points pts;
    gp_error err;
    CHECK(m->create(&pb, &o, 0, &state, &pts, &err) == GP_OK);
    CHECK(pts.n == 31 * 31);
    gp_pi_phase_info info;
    memset(&info, 0, sizeof info);
    CHECK(m->plan(state, 0.0, 0.2, &phase, &info, &err) == GP_OK);
    CHECK(info.nnz > 0 && info.loss == NULL);
    double *p = malloc((size_t)pts.n * sizeof *p), *q = malloc((size_t)pts.n * sizeof *q);
    for (int i = 0; i < pts.n; i++)
        p[i] = exp(-((pts.x[i] - 0.5) * (pts.x[i] - 0.5) + pts.v[i] * pts.v[i]) / 0.1);
    CHECK(m->apply(state, phase, p, q, &err) == GP_OK);
    /* the same with the direct API */
    gp_spline_opts so;
    gp_spline_opts_default(&so);
    so.threads = 1;
    gp_spline *s = make(&pb.model, pb.D, (gp_spline_box){-2.5, 2.5, -2.5, 2.5, 30, 30}, &so);
    gp_spline_op op;
    double *r = malloc((size_t)pts.n * sizeof *r), *work = malloc((size_t)gp_spline_work_size(s) * sizeof *work);
    CHECK(gp_spline_op_build(s, 0.0, 0.2, &op, NULL) == GP_OK);
    gp_spline_apply(s, &op, p, r, work, NULL);
    CHECK(!memcmp(q, r, (size_t)pts.n * sizeof *q));
    const double *c = gp_spline_coefficients(s, q, work);
    double x = 0.123, v = -0.456;
    CHECK_CLOSE(m->interpolate(state, q, x, v), gp_spline_value(s, c, x, v), 1e-15);
    q[100] += 1.0; /* a changed density must not be served from the cache */
    c = gp_spline_coefficients(s, q, work);
    CHECK_CLOSE(m->interpolate(state, q, x, v), gp_spline_value(s, c, x, v), 1e-15);
    CHECK(m->interpolate(state, q, 3.0, 0.0) == 0.0);
    /* the display hook: exact bin averages, as in gp_spline_fill_frame */
    gp_display d = {9, 8, -2.5, 2.5, -2.5, 2.5};
    gp_result res;
    CHECK(gp_result_alloc(&res, &d, 1, 0, 0, NULL) == GP_OK);
    double joint[72];
    CHECK(m->display != NULL && m->display(state, q, &d, joint, &err) == GP_OK);
    CHECK(gp_spline_fill_frame(s, q, 0.0, &d, &res.frames[0], NULL) == GP_OK);
    CHECK(!memcmp(joint, res.frames[0].joint, sizeof joint));
    gp_result_free(&res);
    gp_spline_op_free(&op);
    gp_spline_free(s);
    m->free_phase(phase);
    m->destroy(state);
    free(p);
    free(q);
    free(r);
    free(work);
}

static void test_errors(void) {
    gp_model m = smooth_forced();
    gp_spline_box box = {-2, 2, -2, 2, 20, 20};
    gp_spline_opts o;
    gp_spline *s = NULL;
    gp_error err;
    gp_spline_opts_default(&o);
    o.degree_v = 4;
    CHECK(gp_spline_create(&s, &m, 0.1, &box, &o, &err) == GP_ERR_INVALID && !s);
    CHECK(strstr(err.message, "degree") != NULL);
    gp_spline_opts_default(&o);
    o.hermite = 65;
    CHECK(gp_spline_create(&s, &m, 0.1, &box, &o, &err) == GP_ERR_INVALID);
    gp_spline_opts_default(&o);
    CHECK(gp_spline_create(&s, &m, 0.0, &box, &o, &err) == GP_ERR_INVALID);
    CHECK(strstr(err.message, "D = 0") != NULL);
    gp_spline_box small = {-2, 2, -2, 2, 5, 20};
    CHECK(gp_spline_create(&s, &m, 0.1, &small, &o, &err) == GP_ERR_INVALID);
    CHECK(strstr(err.message, "cells") != NULL);
    gp_model r = gp_test_rattle_model(0.05, 0.1, 0.3, 0.9);
    gp_spline_box wide = {-1.2, 1.2, -1, 1, 20, 20};
    CHECK(gp_spline_create(&s, &r, 0.1, &wide, &o, &err) == GP_ERR_INVALID);
    CHECK(strstr(err.message, "gap") != NULL);
    gp_model bad = m;
    bad.zeta = -1.0;
    CHECK(gp_spline_create(&s, &bad, 0.1, &box, &o, &err) != GP_OK);
    CHECK(gp_spline_create(&s, &m, 0.1, &box, &o, &err) == GP_OK);
    gp_spline_op op;
    CHECK(gp_spline_op_build(s, 0.0, -1.0, &op, &err) == GP_ERR_INVALID);
    CHECK(op.row_ptr == NULL);
    gp_spline_free(s);
    gp_spline_free(NULL);
    /* through the engine: a bad clip rule, a step of 0 */
    gp_pi_opts po;
    double T8 = gp_model_period(&m) / 8;
    gp_test_spline_opts(&po, T8, 1);
    po.spline_clip = 3;
    CHECK(gp_test_spline_engine(&m, 0.1, box, &po, 0.0, 0.0, 0.0, 0.1, 0.1) == NULL);
    gp_pi *pi = NULL;
    gp_pi_problem pb = {.model = m, .D = 0.1, .x_lo = -2, .x_hi = 2, .v_lo = -2, .v_hi = 2,
                        .cells_x = 20, .cells_v = 20, .var_x = 0.1, .var_v = 0.1};
    CHECK(gp_pi_create(&pi, &pb, &po, 0.0, &err) == GP_ERR_INVALID && !pi);
    CHECK(strstr(err.message, "clip rule 3") != NULL);
    po.spline_clip = 0;
    po.dt = 0.0;
    CHECK(gp_pi_create(&pi, &pb, &po, 0.0, &err) == GP_ERR_INVALID && !pi);
    po.dt = T8;
    CHECK(gp_pi_create(&pi, &pb, &po, 0.0, &err) == GP_OK && gp_spline_of(pi) != NULL);
    gp_pi_free(pi);
    snprintf(po.scheme, sizeof po.scheme, "closure");
    pb.points = 2;
    if (gp_pi_create(&pi, &pb, &po, 0.0, &err) != GP_OK)
        fprintf(stderr, "%s\n", err.message);
    CHECK(pi && gp_spline_of(pi) == NULL);
    gp_spline_stats st;
    CHECK(pi && !gp_spline_engine_stats(pi, &st) && st.built == 0);
    gp_pi_free(pi);
    gp_spline_op_free(NULL);
}

int main(void) {
    test_threads();
    test_phases();
    test_jacobians();
    test_frame();
    test_adapter();
    test_errors();
    return gp_test_finish("test_spline_plan");
}
