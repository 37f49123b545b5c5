/* The excitation vocabulary of docs/MODELS.md §8.4 (docs/EXCITATION.md).
 *
 * (a) Evaluation: a Fourier stiffness and transmission error against their sums written
 *     out, a table's linear and step interpolation at and between its points and across the
 *     period's end, the breakpoints as switch times, the case period k T of load.base = k.
 * (b) Reproduction of the source models: a one-harmonic Fourier stiffness is C2's
 *     1 + eps cos wt (closure and spline schemes, 3T), a two-level step table is C3a's square
 *     wave (closed-form and spline, 3T), on half the example grids: the densities agree to
 *     1e-12 of their peak. Zero
 *     transmission error and load harmonics and gap.coast = 1 leave C3a bit for bit (PI and
 *     MC).
 * (c) The flow with a transmission error and load harmonics against an independent
 *     classical RK4 with 2^16 steps per period (smooth model: a smooth vector field, so the
 *     RK4's error is ~1e-13), and the piecewise flow in contact throughout against the same;
 *     the closure's moments with a constant transmission error against the shifted model.
 * (d) The case reader: inline tables, a CSV table file with a header and units, the
 *     canonical text read back to the same model; the schemes' refusal (closed-form takes no
 *     Fourier stiffness and names the schemes that do).
 * MC against PI with this excitation: test_excitation_mc.c.
 * Cost: about 3 s on one core (the closure scheme's planning for C2 dominates).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "gearpi/case.h"
#include "gearpi/case_file.h"
#include "gearpi/mc.h"
#include "gearpi/pi.h"
#include "pi/source/transition.h"
#include "testutil.h"

static const double two_pi = 6.28318530717958647692;

/* ---- (a) evaluation --------------------------------------------------------------------- */

static void test_evaluation(void) {
    gp_model m = {.type = GP_MODEL_PIECEWISE, .omega = 0.85, .alpha = 0.1, .f0 = 0.4, .f1 = 0.1};
    m.stiffness_kind = GP_STIFFNESS_FOURIER;
    m.stiffness_mean = 1.0;
    m.stiffness_harm = (gp_harmonics){.n = 3, .cos = {0.2, 0.0, 0.03}, .sin = {0.0, 0.05, -0.01}};
    m.te_harm = (gp_harmonics){.n = 2, .cos = {0.05, 0.01}, .sin = {0.02, 0.0}};
    double worst = 0.0, worst_rate = 0.0;
    for (int i = 0; i < 200; i++) {
        const double t = -20.0 + 0.37 * i, th = m.omega * t;
        const double k = 1.0 + 0.2 * cos(th) + 0.05 * sin(2 * th) + 0.03 * cos(3 * th) -
                         0.01 * sin(3 * th);
        const double e = 0.05 * cos(th) + 0.02 * sin(th) + 0.01 * cos(2 * th);
        const double er = m.omega * (-0.05 * sin(th) + 0.02 * cos(th) - 0.02 * sin(2 * th));
        double rate;
        worst = fmax(worst, fabs(gp_model_stiffness(&m, t) - k));
        worst = fmax(worst, fabs(gp_model_te(&m, t, &rate) - e));
        worst_rate = fmax(worst_rate, fabs(rate - er));
    }
    CHECK(worst < 1e-14);
    CHECK(worst_rate < 1e-14);
    CHECK(gp_model_excitation(&m) == (GP_EXCITATION_FOURIER | GP_EXCITATION_TE));
    CHECK(gp_model_validate(&m, NULL) == GP_OK);

    /* a table: linear, three points, over the mesh period Tm */
    gp_model t = {.type = GP_MODEL_PIECEWISE, .omega = 2.0, .alpha = 0.1};
    const double Tm = two_pi / t.omega;
    t.stiffness_kind = GP_STIFFNESS_TABLE;
    t.stiffness_table = (gp_mesh_table){.n = 3, .interp = GP_INTERP_LINEAR,
                                        .phase = {0.1, 0.4, 0.8}, .value = {1.0, 2.0, 0.5}};
    CHECK_CLOSE(gp_model_stiffness(&t, 0.1 * Tm), 1.0, 1e-14);
    CHECK_CLOSE(gp_model_stiffness(&t, 0.25 * Tm + 3 * Tm), 1.5, 1e-13);
    /* across the end of the period: from 0.5 at 0.8 to 1.0 at 1.1 */
    CHECK_CLOSE(gp_model_stiffness(&t, 0.95 * Tm), 0.75, 1e-13);
    CHECK_CLOSE(gp_model_stiffness(&t, 0.0 - 2 * Tm), 0.5 + 0.5 * (0.2 / 0.3), 1e-13);
    t.stiffness_table.interp = GP_INTERP_STEP;
    CHECK(gp_model_stiffness(&t, 0.05 * Tm) == 0.5);
    CHECK(gp_model_stiffness(&t, 0.4 * Tm) == 2.0); /* at a point: the step that starts */
    CHECK(gp_model_stiffness(&t, 0.39 * Tm) == 1.0);
    double sw[8];
    const int n = gp_model_switch_times(&t, 0.0, 2 * Tm, sw, 8);
    CHECK(n == 6);
    if (n == 6) {
        CHECK(sw[0] == 0.1 * Tm && sw[3] == Tm + 0.1 * Tm && sw[5] == Tm + 0.8 * Tm);
    }
    /* load.base = 3: the case's period is 3 mesh periods; the load has omega / 3 */
    gp_model l = {.type = GP_MODEL_SMOOTH, .omega = 1.5, .zeta = 0.05, .a1 = 1.0, .f0 = 0.1};
    l.load_base = 3;
    l.load_harm = (gp_harmonics){.n = 1, .cos = {0.2}};
    CHECK_CLOSE(gp_model_period(&l), 3.0 * two_pi / 1.5, 1e-14);
    CHECK_CLOSE(gp_model_mesh_period(&l), two_pi / 1.5, 1e-14);
    CHECK_CLOSE(gp_model_load(&l, 1.0), 0.1 + 0.2 * cos(0.5), 1e-15);
    /* zero harmonics are no excitation */
    gp_model z = {.type = GP_MODEL_PIECEWISE, .omega = 1.0};
    z.te_harm.n = 2;
    z.load_harm.n = 1;
    z.gap_coast = 1.0;
    CHECK(gp_model_excitation(&z) == 0u);
    z.gap_coast = 1.5;
    CHECK(gp_model_excitation(&z) == GP_EXCITATION_COAST);
    CHECK(gp_model_coast(&z) == 1.5);
}

/* ---- helpers ---------------------------------------------------------------------------- */

static int load_case(const char *name, int n_set, const char *const *set, gp_case *c) {
    char path[1024];
    snprintf(path, sizeof path, "%s/examples/%s", GP_SOURCE_DIR, name);
    gp_error err;
    if (gp_case_load(path, n_set, set, c, &err) != GP_OK) {
        fprintf(stderr, "%s: %s\n", name, err.message);
        return 0;
    }
    return 1;
}

/* PI of pb with scheme to t_end (one output): the display density into *r. */
static int run_pi(const gp_pi_problem *pb, const char *scheme, double dt, double t_end,
                  gp_result *r) {
    gp_pi_opts po;
    gp_pi_opts_default(&po);
    snprintf(po.scheme, sizeof po.scheme, "%s", scheme);
    po.dt = dt;
    gp_pi_outputs out = {.t0 = 0.0, .t_end = t_end, .n_times = 1, .times = &t_end,
                         .display_nx = 50, .display_nv = 36};
    gp_error err;
    if (gp_pi_run(pb, &po, &out, NULL, r, NULL, &err) != GP_OK) {
        fprintf(stderr, "pi %s: %s\n", scheme, err.message);
        return 0;
    }
    return 1;
}

/* max |a - b| over the display densities, over max a. */
static double density_diff(const gp_result *a, const gp_result *b) {
    const int n = a->display.nx * a->display.nv;
    double d = 0.0, top = 0.0;
    for (int i = 0; i < n; i++) {
        d = fmax(d, fabs(a->frames[0].joint[i] - b->frames[0].joint[i]));
        top = fmax(top, a->frames[0].joint[i]);
    }
    return d / top;
}

static int same_bits(const gp_result *a, const gp_result *b) {
    const int n = a->display.nx * a->display.nv;
    return memcmp(a->frames[0].joint, b->frames[0].joint, (size_t)n * sizeof(double)) == 0 &&
           memcmp(a->frames[0].mean, b->frames[0].mean, sizeof a->frames[0].mean) == 0 &&
           memcmp(a->frames[0].cov, b->frames[0].cov, sizeof a->frames[0].cov) == 0;
}

/* ---- (b) the source models reproduced ----------------------------------------------------- */

static void compare_schemes(const gp_pi_problem *a, const gp_pi_problem *b, const char *what,
                            const char *const *schemes, int n, double dt, double t_end,
                            int bits) {
    for (int s = 0; s < n; s++) {
        gp_result ra, rb;
        if (!run_pi(a, schemes[s], dt, t_end, &ra)) {
            CHECK(0);
            continue;
        }
        if (!run_pi(b, schemes[s], dt, t_end, &rb)) {
            CHECK(0);
            gp_result_free(&ra);
            continue;
        }
        const double d = density_diff(&ra, &rb);
        printf("  %s, %s: max density difference %.3g of the peak%s\n", what, schemes[s], d,
               bits ? (same_bits(&ra, &rb) ? " (bit for bit)" : " (NOT bit for bit)") : "");
        CHECK(d <= 1e-12);
        if (bits)
            CHECK(same_bits(&ra, &rb));
        gp_result_free(&ra);
        gp_result_free(&rb);
    }
}

static void test_reproduce(void) {
    gp_case c2, c3;
    if (!load_case("c2.ini", 0, NULL, &c2) || !load_case("c3a.ini", 0, NULL, &c3)) {
        CHECK(0);
        return;
    }
    gp_pi_problem a, b;
    gp_pi_opts o;
    /* C2: eps cos wt as stiffness.cos = eps (on half the cells per axis: the comparison
     * holds on any grid) */
    gp_case_pi_setup(&c2, &a, &o);
    a.cells_x /= 2, a.cells_v /= 2;
    b = a;
    b.model.stiffness_kind = GP_STIFFNESS_FOURIER;
    b.model.stiffness_mean = 1.0;
    b.model.stiffness_harm.n = 1;
    b.model.stiffness_harm.cos[0] = a.model.eps;
    b.model.eps = 0.0;
    CHECK(gp_model_validate(&b.model, NULL) == GP_OK);
    const double T2 = gp_model_period(&a.model);
    static const char *const smooth_schemes[] = {"closure", "spline"};
    compare_schemes(&a, &b, "C2, one-harmonic Fourier stiffness", smooth_schemes, 2, T2 / 4,
                    3 * T2, 0);
    /* C3a: the square wave as a two-level step table */
    gp_case_pi_setup(&c3, &a, &o);
    a.cells_x /= 2, a.cells_v /= 2;
    b = a;
    b.model.stiffness_kind = GP_STIFFNESS_TABLE;
    b.model.stiffness_table = (gp_mesh_table){.n = 2, .interp = GP_INTERP_STEP,
                                              .phase = {0.0, a.model.duty},
                                              .value = {a.model.kappa1, a.model.kappa2}};
    b.model.kappa1 = b.model.kappa2 = b.model.duty = 0.0;
    const double T3 = gp_model_period(&a.model);
    static const char *const pw_schemes[] = {"closed-form", "spline"};
    compare_schemes(&a, &b, "C3a, two-level step table", pw_schemes, 2, T3 / 12, 3 * T3, 0);
    /* zero transmission error and load harmonics, gap.coast = 1: bit for bit */
    b = a;
    b.model.te_harm.n = 3;
    b.model.load_harm.n = 2;
    b.model.gap_coast = 1.0;
    compare_schemes(&a, &b, "C3a, zero te and load harmonics, gap.coast = 1", pw_schemes, 2,
                    T3 / 12, 3 * T3, 1);
    gp_mc_opts mo;
    gp_mc_opts_default(&mo);
    mo.model = a.model;
    mo.D = a.D;
    mo.mean[0] = a.mean_x, mo.mean[1] = a.mean_v, mo.var[0] = a.var_x, mo.var[1] = a.var_v;
    mo.display = (gp_display){50, 36, a.x_lo, a.x_hi, a.v_lo, a.v_hi};
    mo.dt = T3 / 200;
    mo.samples = 4000;
    const double out = 2 * T3;
    mo.output = &out;
    mo.n_output = 1;
    gp_result ra, rb;
    gp_error err;
    if (gp_mc_run(&mo, NULL, &ra, NULL, &err) == GP_OK) {
        mo.model = b.model;
        if (gp_mc_run(&mo, NULL, &rb, NULL, &err) == GP_OK) {
            CHECK(same_bits(&ra, &rb));
            gp_result_free(&rb);
        } else {
            CHECK(0);
        }
        gp_result_free(&ra);
    } else {
        CHECK(0);
    }
    gp_case_free(&c2);
    gp_case_free(&c3);
}

/* ---- (c) the flow against an independent RK4 ------------------------------------------------ */

static void rk4(const gp_model *m, double t0, double t1, int n, double *x, double *v) {
    const double h = (t1 - t0) / n;
    for (int i = 0; i < n; i++) {
        const double t = t0 + i * h, X = *x, V = *v;
        const double a1 = gp_model_accel(m, t, X, V);
        const double a2 = gp_model_accel(m, t + h / 2, X + h / 2 * V, V + h / 2 * a1);
        const double a3 =
            gp_model_accel(m, t + h / 2, X + h / 2 * (V + h / 2 * a1), V + h / 2 * a2);
        const double a4 = gp_model_accel(m, t + h, X + h * (V + h / 2 * a2), V + h * a3);
        *x = X + h / 6 * (V + 2 * (V + h / 2 * a1) + 2 * (V + h / 2 * a2) + (V + h * a3));
        *v = V + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
    }
}

static void test_flow(void) {
    gp_model s = {.type = GP_MODEL_SMOOTH, .omega = 1.1, .zeta = 0.05, .f0 = 0.15, .f1 = 0.1,
                  .a0 = 0.9076, .a1 = 1.096, .a3 = -0.2035};
    s.stiffness_kind = GP_STIFFNESS_FOURIER;
    s.stiffness_mean = 1.0;
    s.stiffness_harm = (gp_harmonics){.n = 3, .cos = {0.06, 0.02, 0.0}, .sin = {0.0, 0.01, 0.01}};
    s.te_harm = (gp_harmonics){.n = 2, .cos = {0.03, 0.0}, .sin = {0.0, 0.01}};
    s.load_base = 2;
    s.load_harm = (gp_harmonics){.n = 2, .cos = {0.02, 0.0}, .sin = {0.0, 0.01}};
    gp_flow_opts fo;
    gp_flow_opts_default(&fo);
    const double T = gp_model_period(&s);
    gp_state st = {-0.9, 0.1, GP_FREE};
    double x = st.x, v = st.v;
    gp_error err;
    CHECK(gp_model_flow(&s, &fo, 0.0, 2 * T, &st, NULL, &err) == GP_OK);
    rk4(&s, 0.0, 2 * T, 1 << 17, &x, &v);
    printf("  smooth flow with 3 stiffness, 2 te, 2 load harmonics over 2T: |dx| %.2g, "
           "|dv| %.2g\n",
           fabs(st.x - x), fabs(st.v - v));
    CHECK(fabs(st.x - x) < 1e-8 && fabs(st.v - v) < 1e-8);
    /* piecewise in drive contact throughout (a large static load): a smooth vector field */
    gp_model p = {.type = GP_MODEL_PIECEWISE, .omega = 0.85, .alpha = 0.1, .f0 = 2.0, .f1 = 0.1};
    p.stiffness_kind = GP_STIFFNESS_FOURIER;
    p.stiffness_mean = 1.0;
    p.stiffness_harm = s.stiffness_harm;
    p.te_harm = s.te_harm;
    p.gap_coast = 1.5;
    gp_state q = {3.0, 0.0, GP_FREE};
    x = q.x, v = q.v;
    gp_flow_record rec;
    const double Tp = gp_model_period(&p);
    CHECK(gp_model_flow(&p, &fo, 0.0, 2 * Tp, &q, &rec, &err) == GP_OK);
    rk4(&p, 0.0, 2 * Tp, 1 << 17, &x, &v);
    printf("  piecewise flow in contact: |dx| %.2g, |dv| %.2g, %d crossings\n", fabs(q.x - x),
           fabs(q.v - v), rec.contact_crossings);
    CHECK(rec.contact_crossings == 0);
    CHECK(fabs(q.x - x) < 1e-8 && fabs(q.v - v) < 1e-8);
    /* backwards and forwards again */
    gp_state back = q;
    CHECK(gp_model_flow(&p, &fo, 2 * Tp, 0.0, &back, NULL, &err) == GP_OK);
    CHECK(fabs(back.x - 3.0) < 1e-7 && fabs(back.v) < 1e-7);
}

/* The closure's moment equations with a transmission error: a constant e0 (a one-point
 * table) is the model without it shifted by e0, so from the start (x0 + e0, v0) the closure
 * gives the mean shifted by e0 and the same covariance (every term of the y-moments,
 * the cubic's included, takes part). */
static void test_closure_te(void) {
    gp_model a = {.type = GP_MODEL_SMOOTH, .omega = 1.1, .zeta = 0.05, .f0 = 0.15, .f1 = 0.1,
                  .a0 = 0.9076, .a1 = 1.096, .a3 = -0.2035};
    a.stiffness_kind = GP_STIFFNESS_FOURIER;
    a.stiffness_mean = 1.0;
    a.stiffness_harm = (gp_harmonics){.n = 2, .cos = {0.065, 0.02}, .sin = {0.0, 0.01}};
    gp_model b = a;
    b.te_table = (gp_mesh_table){.n = 1, .phase = {0.0}, .value = {0.3}};
    const double T = gp_model_period(&a);
    double worst = 0.0;
    for (int i = 0; i < 5; i++) {
        gp_gauss2 qa, qb;
        gp_error err;
        const double x = -1.2 + 0.3 * i, v = 0.2 - 0.1 * i;
        if (gp_closure_transition(&a, 0.0036, 0.3 * i, T / 4, x, v, &qa, &err) != GP_OK ||
            gp_closure_transition(&b, 0.0036, 0.3 * i, T / 4, x + 0.3, v, &qb, &err) != GP_OK) {
            CHECK(0);
            return;
        }
        worst = fmax(worst, fabs(qb.mean[0] - 0.3 - qa.mean[0]));
        worst = fmax(worst, fabs(qb.mean[1] - qa.mean[1]));
        for (int k = 0; k < 3; k++)
            worst = fmax(worst, fabs(qb.cov[k] - qa.cov[k]) / fabs(qa.cov[0]));
    }
    printf("  closure with a constant transmission error against the shifted model: %.2g\n",
           worst);
    CHECK(worst < 1e-8);
}

/* ---- (d) the case reader and the schemes ---------------------------------------------------- */

static const char *const base_case =
    "[model]\ntype = piecewise\nalpha = 0.1\nf0 = 0.4\nf1 = 0.1\nomega = 0.85\n%s\n"
    "[noise]\nS0 = 0.0009\n[initial]\nmean = 1.1, 0\nvar = 0.04, 0.04\n"
    "[grid]\nx = -1.8, 3.2, 50\nv = -1.8, 1.8, 36\n[time]\ndt = T/12\nend = 3T\n";

static int parse(const char *model_lines, const char *name, gp_case *c, gp_error *err) {
    char text[4096];
    snprintf(text, sizeof text, base_case, model_lines);
    return gp_case_parse(text, name, 0, NULL, c, err) == GP_OK;
}

static void test_reader(void) {
    gp_case c, d;
    gp_error err;
    CHECK(parse("stiffness = table\nstiffness.interp = step\n"
                "stiffness.points = 0.5, 0.8, 0, 1.2\ngap.coast = 1.5\n"
                "te.cos = 0.05,\n    0.01\nload.base = 2\nload.sin = 0, 0.03",
                "inline.ini", &c, &err));
    if (gp_test_failures) {
        fprintf(stderr, "%s\n", err.message);
        return;
    }
    const gp_model *m = &c.model;
    CHECK(m->stiffness_kind == GP_STIFFNESS_TABLE && m->stiffness_table.n == 2);
    CHECK(m->stiffness_table.phase[0] == 0.0 && m->stiffness_table.value[0] == 1.2); /* sorted */
    CHECK(m->stiffness_table.interp == GP_INTERP_STEP);
    CHECK(m->gap_coast == 1.5 && m->load_base == 2);
    CHECK(m->te_harm.n == 2 && m->te_harm.cos[1] == 0.01 && m->te_harm.sin[1] == 0.0);
    CHECK(m->load_harm.n == 2 && m->load_harm.sin[1] == 0.03);
    CHECK_CLOSE(gp_model_period(m), 2 * two_pi / 0.85, 1e-14);
    /* the canonical text reads back to the same model */
    CHECK(gp_case_parse(c.text, "canonical", 0, NULL, &d, &err) == GP_OK);
    CHECK(memcmp(&c.model, &d.model, sizeof c.model) == 0);
    gp_case_free(&d);
    gp_case_free(&c);
    /* a CSV file with a header (dimensionless: phase, kappa), relative to the case */
    char dir[] = "/tmp/gp_excitation_XXXXXX";
    if (!mkdtemp(dir)) {
        CHECK(0);
        return;
    }
    char path[256], cpath[256];
    snprintf(path, sizeof path, "%s/k.csv", dir);
    FILE *f = fopen(path, "w");
    fprintf(f, "# a stiffness table\nphase,kappa\n0,1.2\n0.25,1.0\n0.5,0.8\n0.75,1.0\n");
    fclose(f);
    snprintf(cpath, sizeof cpath, "%s/case.ini", dir);
    CHECK(parse("stiffness = table\nstiffness.table = k.csv", cpath, &c, &err));
    CHECK(c.model.stiffness_table.n == 4 && c.model.stiffness_table.value[2] == 0.8 &&
          c.model.stiffness_table.interp == GP_INTERP_LINEAR);
    CHECK(strstr(c.text, "stiffness.points = 0, 1.2, 0.25, 1") != NULL);
    gp_case_free(&c);
    /* time in the mesh period (dimensionless) */
    f = fopen(path, "w");
    fprintf(f, "time,e\n0,0.1\n%.17g,-0.1\n", 0.5 * two_pi / 0.85);
    fclose(f);
    CHECK(parse("kappa1 = 1.2\nkappa2 = 0.8\nte.table = k.csv", cpath, &c, &err));
    CHECK(c.model.te_table.n == 2 && fabs(c.model.te_table.phase[1] - 0.5) < 1e-15);
    gp_case_free(&c);
    /* physical units without [physical]: refused with the reason */
    f = fopen(path, "w");
    fprintf(f, "phase,e [um]\n0,1\n0.5,-1\n");
    fclose(f);
    CHECK(!parse("kappa1 = 1.2\nkappa2 = 0.8\nte.table = k.csv", cpath, &c, &err));
    CHECK(strstr(err.message, "[physical]") != NULL);
    remove(path);
    remove(dir);
    /* errors: phases outside [0, 1), keys of another stiffness */
    CHECK(!parse("stiffness = table\nstiffness.points = 0, 1, 1.0, 1", "bad.ini", &c, &err));
    CHECK(!parse("kappa1 = 1.2\nkappa2 = 0.8\nstiffness.cos = 0.1", "bad.ini", &c, &err));
    CHECK(strstr(err.message, "fourier") != NULL);

    /* the schemes: closed-form refuses a Fourier stiffness and names the schemes that take it */
    gp_model fm = {.type = GP_MODEL_PIECEWISE, .omega = 0.85, .alpha = 0.1};
    fm.stiffness_kind = GP_STIFFNESS_FOURIER;
    fm.stiffness_mean = 1.0;
    fm.stiffness_harm.n = 1;
    fm.stiffness_harm.cos[0] = 0.2;
    CHECK(gp_pi_scheme_check(gp_pi_scheme_find("closed-form"), &fm, &err) == GP_ERR_UNSUPPORTED);
    CHECK(strstr(err.message, "Fourier stiffness") && strstr(err.message, "use spline"));
    printf("  closed-form with a Fourier stiffness: %s\n", err.message);
    CHECK(gp_pi_scheme_check(gp_pi_scheme_find("spline"), &fm, &err) == GP_OK);
    fm.stiffness_kind = GP_STIFFNESS_TABLE;
    fm.stiffness_table = (gp_mesh_table){.n = 2, .interp = GP_INTERP_STEP, .phase = {0, 0.5},
                                         .value = {1.2, 0.8}};
    fm.te_harm.n = 1;
    fm.te_harm.cos[0] = 0.05;
    fm.gap_coast = 1.5;
    CHECK(gp_pi_scheme_check(gp_pi_scheme_find("closed-form"), &fm, &err) == GP_OK);
    gp_model sm = {.type = GP_MODEL_SMOOTH, .omega = 1.1, .zeta = 0.05, .a1 = 1.0};
    sm.stiffness_kind = GP_STIFFNESS_FOURIER;
    sm.stiffness_mean = 1.0;
    CHECK(gp_pi_scheme_check(gp_pi_scheme_find("closure"), &sm, &err) == GP_OK);
}

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(void) {
    void (*parts[])(void) = {test_evaluation, test_reader, test_flow, test_closure_te,
                             test_reproduce};
    static const char *const names[] = {"evaluation", "reader", "flow", "closure",
                                        "reproduce"};
    for (int i = 0; i < 5; i++) {
        const double t0 = now();
        parts[i]();
        printf("(%s: %.2f s)\n", names[i], now() - t0);
    }
    return gp_test_finish("test_excitation");
}
