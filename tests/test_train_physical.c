/* The two-stage gear train in physical units (docs/MODELS.md §8.1 and §5,
 * gp_physical_two_stage of physical.h, the case reader's [physical] of type two-stage):
 *  - THE CHECK: the torsional equations J1 th1'' = T_in - r1 F1, J23 th23'' = r2 F1 - r3 F2,
 *    J4 th4'' = r4 F2 - T_out with F_i = c_i d_i' + k_i(t) h(d_i) (h the backlash of half
 *    gap b) integrated here in SI units by RK4 on the 6-dimensional angle system, from a
 *    state that crosses the kinks of both meshes; their deflections d_i(t) / b and rates
 *    d_i' / (b w1) against an RK4 of §8.1's dimensionless equations (written here too) with
 *    the converted parameters, on other steps. Both integrators step exactly onto the
 *    square waves' switches, so each is fourth order between them; the tolerance is the
 *    sum of their errors estimated by halving the step (Richardson), times 10;
 *  - the library's d-dimensional Monte Carlo of the case text with [physical], the noise
 *    off and a start of variance 1e-16: the mean is the deterministic path of its split
 *    (weak order 2); at dt and dt/2 its error against the RK4 path is measured and must
 *    fall by more than 3 and stay below the Richardson estimate of the split's error;
 *  - the case reader: the converted model equals gp_physical_two_stage's, bit for bit; the
 *    noise from S_in, S_out, S_io; D11 D22 D12 as separate keys equal the matrix D; the
 *    errors (an inertia 0, teeth that are not whole, radii against teeth, a ratio whose
 *    denominator is too large, k1 with k1_hi, D with S_in); a d-dimensional result keeps
 *    the /physical scales through its file.
 * About 0.3 s of CPU. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "gearpi/case.h"
#include "gearpi/case_file.h"
#include "gearpi/mc_nd.h"
#include "gearpi/nd_h5.h"
#include "gearpi/physical.h"
#include "model/validate.h"
#include "testutil.h"

#define TWO_PI 6.283185307179586476925286766559
#define COS20 0.93969262078590838405 /* cos 20 degrees: base over pitch radius */

/* A deliberately unsymmetric reducer: module 4 mm (stage 1), 5 mm (stage 2), teeth
 * 19 / 40 and 20 / 47, so that every ratio of the conversion matters. */
static gp_gear_train train(void) {
    gp_gear_train g = {
        .J1 = 0.031, .J23 = 0.052, .J4 = 0.067,
        .r1 = 0.002 * 19 * COS20, .r2 = 0.002 * 40 * COS20,
        .r3 = 0.0025 * 20 * COS20, .r4 = 0.0025 * 47 * COS20,
        .k1_hi = 1.25e9, .k1_lo = 0.85e9, .duty1 = 0.6,
        .k2_hi = 6.1e8, .k2_lo = 4.3e8, .duty2 = 0.45,
        .c1 = 6100, .c2 = 3900, .b = 20e-6, .T_in = 500, .T_out = 900,
        .z1 = 19, .z2 = 40, .z3 = 20, .z4 = 47, .speed = 9000};
    return g;
}

static double h_backlash(double d, double b) { return d > b ? d - b : d < -b ? d + b : 0.0; }

/* kappa of a square wave at time t: hi in the first duty of each period 2 pi / w. */
static double square(double t, double w, double duty, double hi, double lo) {
    double ph = t * w / TWO_PI;
    return ph - floor(ph) < duty ? hi : lo;
}

typedef struct {
    gp_gear_train g;
    double wm1, wm2; /* mesh frequencies, rad/s */
} phys_sys;

/* y = (th1, th23, th4, w1, w23, w4): angles in rad, speeds in rad/s. The stiffness is read
 * at ts, a time inside the current RK4 stretch (the stretches end at the switches). */
static void phys_rhs(const phys_sys *s, double ts, const double *y, double *dy) {
    const gp_gear_train *g = &s->g;
    double d1 = g->r1 * y[0] - g->r2 * y[1], d2 = g->r3 * y[1] - g->r4 * y[2];
    double e1 = g->r1 * y[3] - g->r2 * y[4], e2 = g->r3 * y[4] - g->r4 * y[5];
    double k1 = square(ts, s->wm1, g->duty1, g->k1_hi, g->k1_lo);
    double k2 = square(ts, s->wm2, g->duty2, g->k2_hi, g->k2_lo);
    double F1 = g->c1 * e1 + k1 * h_backlash(d1, g->b);
    double F2 = g->c2 * e2 + k2 * h_backlash(d2, g->b);
    dy[0] = y[3], dy[1] = y[4], dy[2] = y[5];
    dy[3] = (g->T_in - g->r1 * F1) / g->J1;
    dy[4] = (g->r2 * F1 - g->r3 * F2) / g->J23;
    dy[5] = (g->r4 * F2 - g->T_out) / g->J4;
}

/* z = (x1, x2, v1, v2) of §8.1 in tau. */
static void dim_rhs(const gp_model *m, double ts, const double *z, double *dz) {
    const double nu = m->train.nu, z1 = m->train.zeta1, z2 = m->train.zeta2;
    double k1 = square(ts, m->train.omega1, m->train.duty1, m->train.kappa1_hi,
                       m->train.kappa1_lo);
    double k2 = square(ts, m->train.omega2, m->train.duty2, m->train.kappa2_hi,
                       m->train.kappa2_lo);
    double G1 = 2 * z1 * z[2] + k1 * h_backlash(z[0], 1);          /* stage 1's force */
    double G2 = 2 * z2 * nu * z[3] + nu * nu * k2 * h_backlash(z[1], 1); /* stage 2's */
    dz[0] = z[2], dz[1] = z[3];
    dz[2] = m->train.f1 + m->train.mu1 * G2 - G1;
    dz[3] = m->train.f2 + m->train.mu2 * G1 - G2;
}

typedef void (*rhs_fn)(const void *ctx, double ts, const double *y, double *dy);

static void phys_rhs_v(const void *c, double ts, const double *y, double *dy) {
    phys_rhs(c, ts, y, dy);
}
static void dim_rhs_v(const void *c, double ts, const double *y, double *dy) {
    dim_rhs(c, ts, y, dy);
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* RK4 of y (n coordinates) from t0 to t1, stepping onto every switch of two square waves
 * (frequencies w[0], w[1], duties duty[0], duty[1]): each stretch between switches in
 * ceil(len / h) equal steps, the stiffness read at the stretch's midpoint. */
static void rk4(rhs_fn f, const void *ctx, int n, double *y, double t0, double t1, double h,
                const double w[2], const double duty[2]) {
    double sw[4096];
    int ns = 0;
    sw[ns++] = t0;
    for (int i = 0; i < 2; i++) {
        double P = TWO_PI / w[i];
        for (long k = (long)floor(t0 / P); k * P <= t1 && ns < 4090; k++) {
            const double at[2] = {k * P, (k + duty[i]) * P};
            for (int j = 0; j < 2; j++)
                if (at[j] > t0 && at[j] < t1)
                    sw[ns++] = at[j];
        }
    }
    sw[ns++] = t1;
    qsort(sw, (size_t)ns, sizeof sw[0], cmp_double);
    for (int s = 0; s + 1 < ns; s++) {
        double a = sw[s], len = sw[s + 1] - a;
        if (len <= 0)
            continue;
        long m = (long)ceil(len / h);
        double dt = len / m, mid = a + len / 2;
        for (long i = 0; i < m; i++) {
            double k1[8], k2[8], k3[8], k4[8], tmp[8];
            f(ctx, mid, y, k1);
            for (int j = 0; j < n; j++)
                tmp[j] = y[j] + dt / 2 * k1[j];
            f(ctx, mid, tmp, k2);
            for (int j = 0; j < n; j++)
                tmp[j] = y[j] + dt / 2 * k2[j];
            f(ctx, mid, tmp, k3);
            for (int j = 0; j < n; j++)
                tmp[j] = y[j] + dt * k3[j];
            f(ctx, mid, tmp, k4);
            for (int j = 0; j < n; j++)
                y[j] += dt / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
        }
    }
}

#define N_OUT 6
static const double start[4] = {2.0, -0.5, 0.0, 0.6}; /* x1, x2, v1, v2 */

/* The physical path: deflections over b and rates over b w1 at tau_k = out[k]. */
static void phys_path(const gp_gear_train *g, double w1, const double *out, double h_tau,
                      double res[N_OUT][4]) {
    phys_sys s = {*g, g->z1 * TWO_PI * g->speed / 60, 0};
    s.wm2 = s.wm1 * g->z3 / g->z2;
    double W23 = TWO_PI * g->speed / 60 * g->z1 / g->z2; /* the rigid speeds */
    double y[6];
    y[1] = 0.3; /* any angles: the deflections are what matters */
    y[0] = (start[0] * g->b + g->r2 * y[1]) / g->r1;
    y[2] = (g->r3 * y[1] - start[1] * g->b) / g->r4;
    y[4] = W23;
    y[3] = (start[2] * g->b * w1 + g->r2 * y[4]) / g->r1;
    y[5] = (g->r3 * y[4] - start[3] * g->b * w1) / g->r4;
    const double w[2] = {s.wm1, s.wm2}, duty[2] = {g->duty1, g->duty2};
    double t = 0;
    for (int k = 0; k < N_OUT; k++) {
        rk4(phys_rhs_v, &s, 6, y, t, out[k] / w1, h_tau / w1, w, duty);
        t = out[k] / w1;
        res[k][0] = (g->r1 * y[0] - g->r2 * y[1]) / g->b;
        res[k][1] = (g->r3 * y[1] - g->r4 * y[2]) / g->b;
        res[k][2] = (g->r1 * y[3] - g->r2 * y[4]) / (g->b * w1);
        res[k][3] = (g->r3 * y[4] - g->r4 * y[5]) / (g->b * w1);
    }
}

static void dim_path(const gp_model *m, const double *out, double h, double res[N_OUT][4]) {
    double z[4];
    memcpy(z, start, sizeof z);
    const double w[2] = {m->train.omega1, m->train.omega2};
    const double duty[2] = {m->train.duty1, m->train.duty2};
    double t = 0;
    for (int k = 0; k < N_OUT; k++) {
        rk4(dim_rhs_v, m, 4, z, t, out[k], h, w, duty);
        t = out[k];
        memcpy(res[k], z, sizeof z);
    }
}

static double max_diff(double a[N_OUT][4], double b[N_OUT][4]) {
    double e = 0;
    for (int k = 0; k < N_OUT; k++)
        for (int j = 0; j < 4; j++)
            e = fmax(e, fabs(a[k][j] - b[k][j]));
    return e;
}

/* The case text of g with the given [noise] and [physical] extras. */
static void case_text(const gp_gear_train *g, const char *physical_extra, const char *noise,
                      const char *mc, char *buf, size_t n) {
    snprintf(buf, n,
             "[model]\ntype = two-stage\n[physical]\nJ1 = %.17g\nJ23 = %.17g\nJ4 = %.17g\n"
             "r1 = %.17g\nr2 = %.17g\nr3 = %.17g\nr4 = %.17g\nz1 = %.17g\nz2 = %.17g\n"
             "z3 = %.17g\nz4 = %.17g\nk1_hi = %.17g\nk1_lo = %.17g\nduty1 = %.17g\n"
             "k2_hi = %.17g\nk2_lo = %.17g\nduty2 = %.17g\nc1 = %.17g\nc2 = %.17g\n"
             "b = %.17g\nT_in = %.17g\nT_out = %.17g\nspeed = %.17g\n%s"
             "%s[initial]\nmean = %.17g, %.17g, %.17g, %.17g\nvar = 1e-16, 1e-16, 1e-16, "
             "1e-16\n[grid]\nx1 = -2, 4, 12\nx2 = -3, 4, 12\nv1 = -3, 3, 12\nv2 = -3, 3, 12\n"
             "[time]\ndt = T/64\nend = 3T\n%s",
             g->J1, g->J23, g->J4, g->r1, g->r2, g->r3, g->r4, g->z1, g->z2, g->z3, g->z4,
             g->k1_hi, g->k1_lo, g->duty1, g->k2_hi, g->k2_lo, g->duty2, g->c1, g->c2, g->b,
             g->T_in, g->T_out, g->speed, physical_extra, noise, start[0], start[1], start[2],
             start[3], mc);
}

static void test_torsional(void) {
    gp_gear_train g = train();
    gp_model m;
    memset(&m, 0, sizeof m);
    m.type = (gp_model_type)GP_MODEL_TWO_STAGE;
    gp_physical_scales s1, s2;
    gp_error err;
    CHECK(gp_physical_two_stage(&g, &m, NULL, &s1, &s2, &err) == GP_OK);
    double w1 = s1.w0;
    CHECK(gp_model_check(&m, NULL, &err) == GP_OK);
    double T = gp_model_period(&m);
    CHECK_CLOSE(T, TWO_PI / m.train.omega2, 1e-12 * T); /* z3 / z2 = 1 / 2 */
    double out[N_OUT];
    for (int k = 0; k < N_OUT; k++)
        out[k] = (k + 1) * 0.5 * T;
    /* the physical path (the RK4 step h in tau) against the dimensionless one on steps
     * 0.7 as long: the conversion's error would show as O(1e-2) of b */
    double p1[N_OUT][4], p2[N_OUT][4], q1[N_OUT][4], q2[N_OUT][4];
    double h = 0.002;
    phys_path(&g, w1, out, h, p1);
    phys_path(&g, w1, out, h / 2, p2);
    dim_path(&m, out, 0.7 * h, q1);
    dim_path(&m, out, 0.35 * h, q2);
    double e_phys = max_diff(p1, p2) * 16 / 15, e_dim = max_diff(q1, q2) * 16 / 15;
    double tol = 10 * (e_phys + e_dim) + 1e-11;
    double diff = max_diff(p2, q2);
    printf("physical vs dimensionless RK4: max |diff| %.3g (of b, b w1), Richardson "
           "estimates %.3g and %.3g, tolerance %.3g\n", diff, e_phys, e_dim, tol);
    CHECK(diff <= tol);
    CHECK(tol < 2e-5); /* accurate enough that a wrong ratio (mu, nu, f: 1e-4) would show */
    /* the path crosses the kinks: both meshes leave contact at some output */
    int sep1 = 0; /* stage 1 separated at an output; stage 2 starts in its gap, x2 = -0.5 */
    for (int k = 0; k < N_OUT; k++)
        sep1 |= fabs(q2[k][0]) <= 1;
    CHECK(sep1 && q2[0][1] > 1);
    printf("x1, x2 at the outputs:");
    for (int k = 0; k < N_OUT; k++)
        printf(" (%.4f, %.4f)", q2[k][0], q2[k][1]);
    printf("\n");
    CHECK(fabs(q2[N_OUT - 1][0] - start[0]) > 0.1);

    /* the library's Monte Carlo, noise off, of the case text with [physical] */
    double err_lib[2] = {0}, lib[2][N_OUT][4];
    for (int i = 0; i < 2; i++) {
        char text[4096], mc[256], noise[64];
        snprintf(mc, sizeof mc,
                 "output = 0.5T, 1T, 1.5T, 2T, 2.5T, 3T\n[mc]\nsamples = 8\ndt = T/%d\n"
                 "seed = 5\n", i ? 128 : 64);
        snprintf(noise, sizeof noise, "S_in = 0\nS_out = 0\n");
        case_text(&g, noise, "", mc, text, sizeof text);
        gp_case c;
        gp_status st = gp_case_parse(text, "train.ini", 0, NULL, &c, &err);
        if (st != GP_OK)
            fprintf(stderr, "%s\n", err.message);
        CHECK(st == GP_OK);
        if (st != GP_OK)
            return;
        CHECK(memcmp(&c.model.train, &m.train, sizeof m.train) == 0);
        CHECK(c.physical.given && c.physical.noise_given);
        CHECK(memcmp(&c.physical.scales, &s1, sizeof s1) == 0);
        CHECK(memcmp(&c.physical.scales2, &s2, sizeof s2) == 0);
        CHECK(c.nd.D[0] == 0 && c.nd.D[3] == 0);
        gp_mc_nd_problem pb;
        CHECK(gp_case_nd_mc_setup(&c, &pb, &err) == GP_OK);
        pb.threads = 1;
        gp_nd_result r;
        CHECK(gp_mc_nd_run(&pb, NULL, &r, &err) == GP_OK);
        CHECK(r.n_frames == N_OUT);
        const int idx[4] = {0, 1, 2, 3}; /* (x1, x2, v1, v2) in both */
        for (int k = 0; k < N_OUT && k < r.n_frames; k++)
            for (int j = 0; j < 4; j++)
                lib[i][k][j] = r.frames[k].mean[idx[j]];
        err_lib[i] = max_diff(lib[i], q2);
        gp_nd_result_free(&r);
        gp_case_free(&c);
    }
    double rich = max_diff(lib[0], lib[1]) * 4 / 3;
    printf("library MC (noise off) against the RK4 path: max error %.3g at T/64, %.3g at "
           "T/128 (ratio %.2f), Richardson estimate at T/128 %.3g\n", err_lib[0], err_lib[1],
           err_lib[0] / err_lib[1], rich / 4);
    CHECK(err_lib[0] / err_lib[1] > 3);
    CHECK(err_lib[1] <= 2 * rich / 4 + 1e-9);
}

/* Two canonical texts without their comment lines (the provenance of [physical]). */
static int same_keys(const char *a, const char *b) {
    for (;;) {
        while (*a == ';')
            a += strcspn(a, "\n") + (a[strcspn(a, "\n")] == '\n');
        while (*b == ';')
            b += strcspn(b, "\n") + (b[strcspn(b, "\n")] == '\n');
        if (!*a || !*b)
            return !*a && !*b;
        size_t la = strcspn(a, "\n"), lb = strcspn(b, "\n");
        if (la != lb || strncmp(a, b, la))
            return 0;
        a += la + (a[la] == '\n');
        b += lb + (b[lb] == '\n');
    }
}

static gp_status parse(const char *text, gp_case *c, gp_error *err) {
    return gp_case_parse(text, "train.ini", 0, NULL, c, err);
}

static void test_reader(void) {
    gp_gear_train g = train();
    const char *mc = "output = 3T\n[mc]\nsamples = 8\ndt = T/64\n";
    char text[4096];
    gp_case c, d;
    gp_error err;
    /* the noise from the torque intensities: D11 = S_in r1^2 / (J1^2 b^2 w1^3) ... */
    case_text(&g, "S_in = 2.5\nS_out = 4\nS_io = -1.2\n", "", mc, text, sizeof text);
    CHECK(parse(text, &c, &err) == GP_OK);
    double w1 = c.physical.scales.w0, u = g.b * g.b * w1 * w1 * w1;
    CHECK_CLOSE(c.nd.D[0], 2.5 * g.r1 * g.r1 / (g.J1 * g.J1 * u), 1e-15 * c.nd.D[0]);
    CHECK_CLOSE(c.nd.D[3], 4 * g.r4 * g.r4 / (g.J4 * g.J4 * u), 1e-15 * c.nd.D[3]);
    CHECK_CLOSE(c.nd.D[1], -1.2 * g.r1 * g.r4 / (g.J1 * g.J4 * u), 1e-15 * fabs(c.nd.D[1]));
    CHECK(c.nd.D[1] == c.nd.D[2] && c.nd.train.D12 == c.nd.D[1]);
    /* the same noise as separate keys D11, D22, D12, and as the matrix D: the same case */
    char noise[512];
    snprintf(noise, sizeof noise, "[noise]\nD11 = %.17g\nD22 = %.17g\nD12 = %.17g\n", c.nd.D[0],
             c.nd.D[3], c.nd.D[1]);
    case_text(&g, "", noise, mc, text, sizeof text);
    CHECK(parse(text, &d, &err) == GP_OK);
    CHECK(memcmp(d.nd.D, c.nd.D, 4 * sizeof(double)) == 0);
    CHECK(same_keys(d.text, c.text)); /* the canonical text (noise as the matrix D) */
    gp_case_free(&d);
    snprintf(noise, sizeof noise, "[noise]\nD = %.17g, %.17g, %.17g, %.17g\n", c.nd.D[0],
             c.nd.D[1], c.nd.D[2], c.nd.D[3]);
    case_text(&g, "", noise, mc, text, sizeof text);
    CHECK(parse(text, &d, &err) == GP_OK);
    CHECK(same_keys(d.text, c.text));
    /* a result keeps the scales through its file */
    gp_mc_nd_problem pb;
    gp_nd_result r, back;
    CHECK(gp_case_nd_mc_setup(&d, &pb, &err) == GP_OK);
    CHECK(gp_mc_nd_run(&pb, NULL, &r, &err) == GP_OK);
    r.has_physical = 1;
    r.physical = d.physical.scales;
    char path[64];
    snprintf(path, sizeof path, "test_train_physical_%ld.h5", (long)getpid());
    CHECK(gp_nd_result_write_h5(&r, path, &err) == GP_OK);
    CHECK(gp_nd_result_read_h5(path, &back, &err) == GP_OK);
    CHECK(back.has_physical && memcmp(&back.physical, &r.physical, sizeof r.physical) == 0);
    remove(path);
    gp_nd_result_free(&r);
    gp_nd_result_free(&back);
    gp_case_free(&d);
    gp_case_free(&c);

    /* errors, each naming its key */
    struct { const char *set, *word; } bad[] = {
        {"physical.J23=0", "J23"},       {"physical.z2=40.5", "z2"},
        {"physical.r2=0.09", "r2"},      {"physical.z3=1013", "r4"},
        {"physical.speed=-1", "speed"},  {"physical.k1=1e9", "k1"},
        {"physical.S_out=-1", "S_out"},  {"noise.D11=0.001", "noise"},
        {"physical.duty2=1", "duty2"},
    };
    case_text(&g, "S_in = 1\n", "", mc, text, sizeof text);
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        const char *set[2] = {bad[i].set, NULL};
        gp_case e;
        gp_status st = gp_case_parse(text, "train.ini", 1, set, &e, &err);
        CHECK(st != GP_OK);
        if (st == GP_OK) {
            gp_case_free(&e);
            continue;
        }
        if (!strstr(err.message, bad[i].word))
            fprintf(stderr, "--set %s: '%s' lacks '%s'\n", bad[i].set, err.message,
                    bad[i].word);
        CHECK(strstr(err.message, bad[i].word) != NULL);
    }
    /* a 1009 / 1013 train: the denominator of z2 / z3 exceeds 1000 */
    gp_gear_train h = train();
    h.z2 = 1009, h.r2 = h.r1 * 1009 / 19, h.z3 = 1013, h.r3 = h.r4 * 1013 / 47;
    gp_model m;
    memset(&m, 0, sizeof m);
    CHECK(gp_physical_two_stage(&h, &m, NULL, NULL, NULL, &err) == GP_ERR_INVALID);
    CHECK(strstr(err.message, "1009 / 1013") != NULL);
}

int main(void) {
    test_torsional();
    test_reader();
    return gp_test_finish("test_train_physical");
}
