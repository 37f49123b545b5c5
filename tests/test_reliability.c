/* Reliability quantities (reliability.h) and first passage (gp_pi_absorb, gp_pi_run with
 * opts.absorb), with the result's new fields through HDF5.
 *
 * Oracles, all computed here:
 *  - Rice's formula on a Gaussian density p(x, v) = N(x; mx, sx^2) N(v | x) (v given x
 *    Gaussian with mean m(c) and sd s): the flux through x = c is
 *        nu_up = phi_x(c) (s phi(m/s) + m Phi(m/s)),  nu_down = phi_x(c) (s phi(m/s) - m Phi(-m/s)),
 *    (for m = 0: (1/2 pi)(sv/sx) exp(-c^2 / 2 sx^2)), the mean speed of the down-crossings
 *    E[V^2; V < 0] / E[V^-] with E[V^2; V < 0] = (m^2 + s^2) Phi(-m/s) - m s phi(m/s), and
 *    the impact-speed density u p(c, -u) / nu_down, whose bin integrals are
 *    [-s phi(w) - m' Phi(w)] with w = (u + m)/s, m' = -m (m = 0: the Rayleigh law
 *    (u/s^2) exp(-u^2/2s^2));
 *  - the linear oscillator x'' + 2 zeta x' + x = xi, E[xi xi'] = D delta: its stationary
 *    density is Gaussian with var x = var v = D / (4 zeta) and cov(x, v) = 0 (Lyapunov
 *    equation A P + P A^T + B B^T = 0 for A = [[0, 1], [-1, -2 zeta]], B B^T = diag(0, D):
 *    p12 = 0 from the (1,1) entry, p22 = p11 from (1,2), 4 zeta p22 = D from (2,2)). The
 *    spline scheme's Strang splitting C <- M (M C M^T + Q) M^T (M = exp(A dt/2),
 *    Q = diag(0, D dt)) has its own stationary covariance, O(dt^2) away; iterated here to
 *    its fixed point, it is the "split" oracle that the scheme must meet to interpolation
 *    accuracy, and its distance from the exact one is the measured time-step error that
 *    sets the tolerance against the closed form.
 *  - first passage: survival is non-increasing, the absorbed region holds only zeros, the
 *    survival plus the absorbed mass is the starting mass (the box is 7 standard deviations
 *    wide: nothing leaves it), and it never exceeds the free run's probability outside the
 *    region at the same time (never entered => not inside now). */
#include <hdf5.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "gearpi/checkpoint.h"
#include "gearpi/h5.h"
#include "gearpi/pi.h"
#include "gearpi/reliability.h"
#include "testutil.h"

#define TWO_PI 6.28318530717958647692

static double phi(double z) { return exp(-0.5 * z * z) / sqrt(TWO_PI); }
static double Phi(double z) { return 0.5 * erfc(-z / sqrt(2.0)); }

/* ---- Gaussian densities ------------------------------------------------------------ */

typedef struct gauss2 {
    double mx, mv, vxx, vxv, vvv; /* mean and covariance */
} gauss2;

static double gauss_density(const void *ctx, double x, double v) {
    const gauss2 *g = ctx;
    double det = g->vxx * g->vvv - g->vxv * g->vxv, dx = x - g->mx, dv = v - g->mv;
    double q = (g->vvv * dx * dx - 2 * g->vxv * dx * dv + g->vxx * dv * dv) / det;
    return exp(-0.5 * q) / (TWO_PI * sqrt(det));
}

/* v given x = c: mean m and sd s; phi_x(c) in *px. */
static void conditional(const gauss2 *g, double c, double *px, double *m, double *s) {
    *px = phi((c - g->mx) / sqrt(g->vxx)) / sqrt(g->vxx);
    *m = g->mv + g->vxv / g->vxx * (c - g->mx);
    *s = sqrt(g->vvv - g->vxv * g->vxv / g->vxx);
}

static double rate_up(const gauss2 *g, double c) {
    double px, m, s;
    conditional(g, c, &px, &m, &s);
    return px * (s * phi(m / s) + m * Phi(m / s));
}

static double rate_down(const gauss2 *g, double c) {
    double px, m, s;
    conditional(g, c, &px, &m, &s);
    return px * (s * phi(m / s) - m * Phi(-m / s));
}

static double mean_down_speed(const gauss2 *g, double c) {
    double px, m, s;
    conditional(g, c, &px, &m, &s);
    double second = (m * m + s * s) * Phi(-m / s) - m * s * phi(m / s);
    return second / (s * phi(m / s) - m * Phi(-m / s));
}

/* Bin averages of the speed density of crossings of x = c with velocity sign `sign`
 * (u = |v|), on GP_IMPACT_BINS bins of [0, u_max). */
static void speed_bins(const gauss2 *g, double c, int sign, double u_max, double *out) {
    double px, m, s;
    conditional(g, c, &px, &m, &s);
    /* v = sign u; u p(c, sign u) = px u N(u; sign m, s) */
    double mu = sign * m, du = u_max / GP_IMPACT_BINS, total = 0.0;
    for (int k = 0; k < GP_IMPACT_BINS; k++) {
        double wa = (k * du - mu) / s, wb = ((k + 1) * du - mu) / s;
        /* int u N(u; mu, s) du = int (s w + mu) phi(w) dw = [-s phi(w) + mu Phi(w)] */
        out[k] = (-s * phi(wb) + mu * Phi(wb)) - (-s * phi(wa) + mu * Phi(wa));
        total += out[k];
    }
    for (int k = 0; k < GP_IMPACT_BINS; k++)
        out[k] /= total * du;
}

static gp_model backlash_model(void) {
    gp_model m;
    memset(&m, 0, sizeof m);
    m.type = GP_MODEL_SMOOTH;
    m.omega = 1.0;
    m.zeta = 0.25;
    m.a1 = 1.0;
    return m;
}

static void test_rice_gaussian(void) {
    gp_model m = backlash_model();
    gp_error err;
    /* zero mean, independent x and v */
    gauss2 g = {0.0, 0.0, 0.3 * 0.3, 0.0, 0.7 * 0.7};
    gp_reliability r;
    memset(&r, 0, sizeof r);
    r.region[0] = 0.25; /* left as given */
    double speed[GP_IMPACT_BINS], speed_hi[GP_IMPACT_BINS], want[GP_IMPACT_BINS];
    CHECK(gp_reliability_rice(gauss_density, &g, &m, -6.0, 6.0, 256, &r, speed, speed_hi, &err) ==
          GP_OK);
    double nu = (1.0 / TWO_PI) * (0.7 / 0.3) * exp(-1.0 / (2 * 0.09));
    /* composite 4-point Gauss on the smooth halves v < 0, v > 0: the rule error falls as
     * (h/s)^8 with the panel width h (checked below by halving h); here h/s = 0.27, measured
     * 1.6e-12 relative; the truncation of v at 6/0.7 = 8.6 sd costs e^-37 */
    CHECK_CLOSE(r.rate_separation, nu, 1e-11 * nu);
    CHECK_CLOSE(r.rate_recontact, nu, 1e-11 * nu);
    CHECK_CLOSE(r.rate_back_impact, nu, 1e-11 * nu);
    CHECK_CLOSE(r.mean_back_speed, 0.7 * sqrt(TWO_PI) / 2.0, 1e-11); /* Rayleigh mean s sqrt(pi/2) */
    CHECK(r.region[0] == 0.25 && r.rate_wall[0] == 0.0 && r.mean_wall_speed[1] == 0.0);
    speed_bins(&g, -1.0, -1, 6.0, want);
    double sum = 0.0, worst = 0.0;
    for (int k = 0; k < GP_IMPACT_BINS; k++) {
        sum += speed[k] * 6.0 / GP_IMPACT_BINS;
        worst = fmax(worst, fabs(speed[k] - want[k]));
        /* exact Rayleigh bin averages (u / s^2) e^{-u^2 / 2 s^2} */
        double a = k * 6.0 / GP_IMPACT_BINS, b = a + 6.0 / GP_IMPACT_BINS;
        double ray = (exp(-a * a / (2 * 0.49)) - exp(-b * b / (2 * 0.49))) / (6.0 / GP_IMPACT_BINS);
        CHECK_CLOSE(speed[k], ray, 1e-9);
    }
    CHECK_CLOSE(sum, 1.0, 1e-12);
    /* 4 Gauss points per bin of width 0.094 = 0.13 sd: error ~ (h/s)^8, below 1e-9 */
    CHECK(worst < 1e-9);
    speed_bins(&g, 1.0, +1, 6.0, want);
    for (int k = 0; k < GP_IMPACT_BINS; k++)
        CHECK_CLOSE(speed_hi[k], want[k], 1e-9);

    /* nonzero means and correlation: the two directions differ */
    gauss2 h = {0.6, 0.25, 0.16, 0.05, 0.3};
    /* 128 points: panels of h/s = 0.62 (s the conditional sd), measured 6e-10 relative */
    CHECK(gp_reliability_rice(gauss_density, &h, &m, -5.0, 5.5, 128, &r, speed, NULL, &err) ==
          GP_OK);
    CHECK_CLOSE(r.rate_separation, rate_down(&h, 1.0), 5e-9 * rate_down(&h, 1.0));
    CHECK_CLOSE(r.rate_recontact, rate_up(&h, 1.0), 5e-9 * rate_up(&h, 1.0));
    CHECK(fabs(r.rate_recontact - r.rate_separation) > 0.1 * r.rate_recontact);
    CHECK_CLOSE(r.rate_back_impact, rate_down(&h, -1.0), 5e-9 * rate_down(&h, -1.0));
    CHECK_CLOSE(r.mean_back_speed, mean_down_speed(&h, -1.0), 5e-9);
    {
        /* the rule's order: twice the points, an error 2^8 = 256 times smaller (>= 100) */
        gp_reliability r2;
        memset(&r2, 0, sizeof r2);
        CHECK(gp_reliability_rice(gauss_density, &h, &m, -5.0, 5.5, 256, &r2, NULL, NULL, &err) ==
              GP_OK);
        double e1 = fabs(r.rate_recontact - rate_up(&h, 1.0));
        double e2 = fabs(r2.rate_recontact - rate_up(&h, 1.0));
        printf("Rice rule on a Gaussian: error %.2e with 128 points, %.2e with 256\n", e1, e2);
        CHECK(e2 < e1 / 100.0 + 1e-15);
    }
    speed_bins(&h, -1.0, -1, 5.5, want);
    for (int k = 0; k < GP_IMPACT_BINS; k++) /* speeds above 5 lie outside the box: 0 */
        CHECK_CLOSE(speed[k], k * 5.5 / GP_IMPACT_BINS >= 5.0 ? 0.0 : want[k], 1e-8);

    /* rattle: incoming fluxes at the walls, backlash fields zero */
    gp_model rm;
    memset(&rm, 0, sizeof rm);
    rm.type = GP_MODEL_RATTLE;
    rm.omega = 1.0;
    rm.alpha = 0.05;
    rm.restitution = 0.9;
    CHECK(gp_reliability_rice(gauss_density, &h, &rm, -5.0, 5.5, 128, &r, speed, speed_hi, &err) ==
          GP_OK);
    CHECK_CLOSE(r.rate_wall[0], rate_down(&h, -1.0), 5e-9 * rate_down(&h, -1.0));
    CHECK_CLOSE(r.rate_wall[1], rate_up(&h, 1.0), 5e-9 * rate_up(&h, 1.0));
    CHECK_CLOSE(r.mean_wall_speed[0], mean_down_speed(&h, -1.0), 5e-9);
    CHECK(r.rate_separation == 0.0 && r.rate_back_impact == 0.0 && r.mean_back_speed == 0.0);
    speed_bins(&h, 1.0, +1, 5.5, want);
    for (int k = 0; k < GP_IMPACT_BINS; k++)
        CHECK_CLOSE(speed_hi[k], k * 5.5 / GP_IMPACT_BINS >= 5.5 ? 0.0 : want[k], 1e-8);

    /* refusals */
    CHECK(gp_reliability_rice(gauss_density, &g, &m, -1.0, 1.0, 8, &r, NULL, NULL, &err) ==
          GP_ERR_INVALID);
    CHECK(gp_reliability_rice(gauss_density, &g, &m, 1.0, -1.0, 64, &r, NULL, NULL, &err) ==
          GP_ERR_INVALID);
    /* no flux: zero rates and an all-zero speed density */
    gauss2 far = {10.0, 0.0, 0.01, 0.0, 0.01};
    CHECK(gp_reliability_rice(gauss_density, &far, &m, -1.0, 1.0, 64, &r, speed, NULL, &err) ==
          GP_OK);
    CHECK(r.rate_back_impact == 0.0 && r.mean_back_speed == 0.0 && speed[0] == 0.0);
}

/* ---- absorbing regions ------------------------------------------------------------- */

static void test_absorb_parse(void) {
    gp_absorb a;
    gp_error err;
    char buf[64];
    CHECK(gp_absorb_parse("x<-1", &a, &err) == GP_OK && a.active && a.below && a.level == -1.0);
    CHECK(gp_absorb_parse("  u < -1 ", &a, &err) == GP_OK && a.active && a.below && a.level == -1.0);
    CHECK(gp_absorb_parse("x>1.5", &a, &err) == GP_OK && a.active && !a.below && a.level == 1.5);
    CHECK(gp_absorb_parse("U>+2e-1", &a, &err) == GP_OK && !a.below && a.level == 0.2);
    CHECK(gp_absorb_parse("none", &a, &err) == GP_OK && !a.active);
    CHECK(gp_absorb_parse("", &a, &err) == GP_OK && !a.active);
    CHECK(gp_absorb_parse(NULL, &a, &err) == GP_OK && !a.active);
    const char *bad[] = {"x<=-1", "y<1", "x<", "x<1a", "x<inf", "x<nan", "x=1", "x < -1 extra",
                         "<1", "x 1", "nonex"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        err.message[0] = '\0';
        CHECK(gp_absorb_parse(bad[i], &a, &err) == GP_ERR_INVALID && !a.active);
        CHECK(strstr(err.message, bad[i]) != NULL); /* the message quotes the text */
    }
    /* contains: open regions */
    gp_absorb_parse("x<-1", &a, &err);
    CHECK(gp_absorb_contains(&a, -1.0000001) && !gp_absorb_contains(&a, -1.0) &&
          !gp_absorb_contains(&a, 0.0));
    gp_absorb_parse("x>0.3", &a, &err);
    CHECK(gp_absorb_contains(&a, 0.31) && !gp_absorb_contains(&a, 0.3));
    CHECK(!gp_absorb_contains(NULL, 5.0));
    /* format: round trip of the level's bits */
    const char *texts[] = {"x<-1", "x>1.5", "x>0.1", "x<-0.30000000000000004"};
    for (size_t i = 0; i < sizeof texts / sizeof texts[0]; i++) {
        gp_absorb b;
        gp_absorb_parse(texts[i], &a, &err);
        gp_absorb_format(&a, buf, sizeof buf);
        CHECK(!strcmp(buf, texts[i]));
        CHECK(gp_absorb_parse(buf, &b, &err) == GP_OK && b.level == a.level && b.below == a.below);
    }
    a.active = 0;
    gp_absorb_format(&a, buf, sizeof buf);
    CHECK(!strcmp(buf, "none"));
}

/* ---- the linear oscillator by path integration ------------------------------------- */

static const double zeta = 0.25, sigma = 0.5; /* stationary sd of x and of v */
#define D_NOISE (4.0 * zeta * sigma * sigma)

/* exp(A t) for A = [[0, 1], [-1, -2 zeta]] (underdamped). */
static void expm(double t, double M[2][2]) {
    double wd = sqrt(1.0 - zeta * zeta), e = exp(-zeta * t), c = cos(wd * t), s = sin(wd * t);
    M[0][0] = e * (c + zeta / wd * s);
    M[0][1] = e * s / wd;
    M[1][0] = -e * s / wd;
    M[1][1] = e * (c - zeta / wd * s);
}

/* C <- M C M^T (C as xx, xv, vv). */
static void congruence(const double M[2][2], double *C) {
    double a = C[0], b = C[1], d = C[2];
    double t00 = M[0][0] * a + M[0][1] * b, t01 = M[0][0] * b + M[0][1] * d;
    double t10 = M[1][0] * a + M[1][1] * b, t11 = M[1][0] * b + M[1][1] * d;
    C[0] = t00 * M[0][0] + t01 * M[0][1];
    C[1] = t00 * M[1][0] + t01 * M[1][1];
    C[2] = t10 * M[1][0] + t11 * M[1][1];
}

/* One step of the split scheme's covariance and mean (Strang: half flow, noise, half flow). */
static void split_step(double dt, double *C, double *mean) {
    double M[2][2];
    expm(0.5 * dt, M);
    congruence(M, C);
    C[2] += D_NOISE * dt;
    congruence(M, C);
    double F[2][2];
    expm(dt, F);
    double x = mean[0], v = mean[1];
    mean[0] = F[0][0] * x + F[0][1] * v;
    mean[1] = F[1][0] * x + F[1][1] * v;
}

static void oscillator(gp_pi_problem *pb, gp_pi_opts *o, int cells, double dt) {
    memset(pb, 0, sizeof *pb);
    pb->model = backlash_model();
    pb->D = D_NOISE;
    pb->x_lo = pb->v_lo = -7.0 * sigma;
    pb->x_hi = pb->v_hi = 7.0 * sigma;
    pb->cells_x = pb->cells_v = cells;
    pb->points = 2;
    pb->mean_x = pb->mean_v = 0.0;
    pb->var_x = pb->var_v = sigma * sigma;
    gp_pi_opts_default(o);
    snprintf(o->scheme, sizeof o->scheme, "spline");
    o->dt = dt;
    o->threads = 1;
}

/* Rice on the stationary PI density against the split-scheme oracle and the closed form;
 * the frames and the period average of gp_pi_run; the impact-speed density. */
static void test_rice_stationary(void) {
    const double T = TWO_PI, dt = T / 32;
    gp_pi_problem pb;
    gp_pi_opts o;
    oscillator(&pb, &o, 56, dt);
    /* the split scheme's stationary covariance: iterate to its fixed point */
    double C[3] = {sigma * sigma, 0.0, sigma * sigma}, mean[2] = {0.0, 0.0};
    for (int k = 0; k < 20000; k++)
        split_step(dt, C, mean);
    gauss2 split = {0.0, 0.0, C[0], C[1], C[2]};
    /* 8 relaxation times 1 / zeta from the exact stationary density: the PI density is
     * then its own stationary one to e^-8 of the initial mismatch */
    double end = 10.0 * T, times[1] = {end};
    gp_pi_outputs out;
    memset(&out, 0, sizeof out);
    out.t0 = 0.0;
    out.t_end = end;
    out.n_times = 1;
    out.times = times;
    out.display_nx = out.display_nv = 56;
    gp_result r;
    gp_error err;
    CHECK(gp_pi_run(&pb, &o, &out, NULL, &r, NULL, &err) == GP_OK);
    if (r.n_frames != 1)
        return;
    const gp_frame *f = &r.frames[0];
    CHECK(r.has_reliability && f->impact_speed && f->impact_speed_hi);
    double nu_exact = exp(-1.0 / (2 * sigma * sigma)) / TWO_PI;
    double nu_split = rate_up(&split, 1.0);
    double step_error = fabs(nu_split - nu_exact) / nu_exact; /* the time step's share */
    printf("stationary linear oscillator, dt = T/32, 56 x 56 cells: Rice up-crossing rate of "
           "x = 1: PI %.9g, split oracle %.9g, exact %.9g (split vs exact %.2e)\n",
           f->reliability.rate_recontact, nu_split, nu_exact, step_error);
    printf("  var x %.9g (split %.9g, exact %.9g), var v %.9g (split %.9g)\n", f->cov[0], C[0],
           sigma * sigma, f->cov[2], C[2]);
    /* against the split oracle: interpolation accuracy (measured 1.9e-7 to 2.1e-6 relative
     * while the spline's wall treatment was being changed; quintic splines at 4 cells per
     * sd): 1e-5, still 300 x below the time step's 3e-3 */
    double tol_split = 1e-5;
    const gp_reliability *a = &f->reliability;
    CHECK_CLOSE(a->rate_recontact, nu_split, tol_split * nu_split);
    CHECK_CLOSE(a->rate_separation, rate_down(&split, 1.0), tol_split * nu_split);
    CHECK_CLOSE(a->rate_back_impact, rate_down(&split, -1.0), tol_split * nu_split);
    CHECK_CLOSE(a->mean_back_speed, mean_down_speed(&split, -1.0), 1e-4);
    /* against the closed form: the measured time-step error plus the same margin */
    CHECK(step_error < 0.02); /* the comparison is meaningful */
    CHECK_CLOSE(a->rate_recontact, nu_exact, (step_error + tol_split) * nu_exact);
    CHECK_CLOSE(a->rate_back_impact, nu_exact, (step_error + tol_split) * nu_exact);
    CHECK_CLOSE(a->mean_back_speed, sigma * sqrt(TWO_PI) / 2.0,
                fabs(mean_down_speed(&split, -1.0) - sigma * sqrt(TWO_PI) / 2.0) + 1e-4);
    /* region masses passed through */
    CHECK(a->region[0] == f->region[0] && a->region[2] == f->region[2]);
    /* the impact-speed density against the split oracle's bins */
    double want[GP_IMPACT_BINS], l1 = 0.0, sum = 0.0, du = 7.0 * sigma / GP_IMPACT_BINS;
    speed_bins(&split, -1.0, -1, 7.0 * sigma, want);
    for (int k = 0; k < GP_IMPACT_BINS; k++) {
        l1 += fabs(f->impact_speed[k] - want[k]) * du;
        sum += f->impact_speed[k] * du;
    }
    printf("  impact-speed density at x = -1: L1 distance to the oracle %.2e\n", l1);
    CHECK_CLOSE(sum, 1.0, 1e-12);
    CHECK(l1 < 5e-6); /* measured 5.2e-7 */
    /* the last period (32 steps of a stationary density) averages to the same numbers */
    CHECK(r.has_period_reliability);
    CHECK_CLOSE(r.period_t1, end, 1e-9);
    CHECK_CLOSE(r.period_t0, end - T, 1e-9);
    CHECK_CLOSE(r.period_reliability.rate_recontact, a->rate_recontact, 1e-6 * nu_exact);
    CHECK_CLOSE(r.period_reliability.mean_back_speed, a->mean_back_speed, 1e-6);
    CHECK_CLOSE(r.period_reliability.region[1], a->region[1], 1e-8);
    gp_result_free(&r);
}

static double engine_density(const void *ctx, double x, double v) {
    return gp_pi_interpolate((const gp_pi *)ctx, x, v);
}

/* A moving density (nonzero mean velocity at the crossings): Rice on the PI density over
 * 12 steps against the split oracle's exact Gaussian transient (mean by the exact flow,
 * covariance by the split recursion). */
static void test_rice_transient(void) {
    const double dt = TWO_PI / 32;
    gp_pi_problem pb;
    gp_pi_opts o;
    oscillator(&pb, &o, 56, dt);
    pb.mean_x = 0.4;
    pb.mean_v = 0.9;
    pb.var_x = pb.var_v = 0.09;
    gp_pi *pi = NULL;
    gp_error err;
    CHECK(gp_pi_create(&pi, &pb, &o, 0.0, &err) == GP_OK);
    if (!pi)
        return;
    double C[3] = {0.09, 0.0, 0.09}, mean[2] = {0.4, 0.9}, worst = 0.0, top = 0.0;
    int asymmetric = 0;
    for (int k = 1; k <= 12; k++) {
        CHECK(gp_pi_step(pi, &err) == GP_OK);
        split_step(dt, C, mean);
        gauss2 g = {mean[0], mean[1], C[0], C[1], C[2]};
        gp_reliability rel;
        memset(&rel, 0, sizeof rel);
        CHECK(gp_reliability_rice(engine_density, pi, &pb.model, pb.v_lo, pb.v_hi, 8 * 56, &rel,
                                  NULL, NULL, &err) == GP_OK);
        double want[3] = {rate_up(&g, 1.0), rate_down(&g, 1.0), rate_down(&g, -1.0)};
        double got[3] = {rel.rate_recontact, rel.rate_separation, rel.rate_back_impact};
        for (int i = 0; i < 3; i++) {
            worst = fmax(worst, fabs(got[i] - want[i]));
            top = fmax(top, want[i]);
        }
        asymmetric = asymmetric || fabs(want[0] - want[1]) > 0.5 * fmax(want[0], want[1]);
    }
    printf("moving density, 12 steps of T/32: largest Rice-rate error against the split oracle "
           "%.2e (rates up to %.3g)\n", worst, top);
    CHECK(asymmetric); /* the directions differed, so up and down were both tested */
    /* interpolation accuracy of a density with sd 0.3 on cells of 0.125 (measured 2.8e-6,
     * 6e-6 of the largest rate) */
    CHECK(worst < 3e-5 * top + 1e-9);
    gp_pi_free(pi);
}

/* ---- first passage ----------------------------------------------------------------- */

/* The engine with an absorbing half-plane x > 1 (2 sd of the stationary density) against
 * the free engine, step by step. */
static void test_absorbing_engine(void) {
    const double dt = TWO_PI / 32;
    gp_pi_problem pb;
    gp_pi_opts o;
    oscillator(&pb, &o, 56, dt); /* nodes every 0.125: a column on x = 1 */
    gp_pi *free_pi = NULL, *pi = NULL;
    gp_error err;
    CHECK(gp_pi_create(&free_pi, &pb, &o, 0.0, &err) == GP_OK);
    CHECK(gp_pi_create(&pi, &pb, &o, 0.0, &err) == GP_OK);
    if (!pi || !free_pi) {
        gp_pi_free(pi);
        gp_pi_free(free_pi);
        return;
    }
    gp_absorb a;
    CHECK(gp_absorb_parse("x>1", &a, &err) == GP_OK);
    int n = gp_pi_n_points(pi);
    const double *px = gp_pi_points_x(pi), *pw = gp_pi_points_w(pi);
    double mass0 = 0.0;
    for (int i = 0; i < n; i++)
        mass0 += pw[i] * gp_pi_density(pi)[i];
    double gone = 0.0, absorbed = 0.0, inside0 = 0.0;
    for (int i = 0; i < n; i++)
        if (px[i] > 1.0 + 1e-9)
            inside0 += pw[i] * gp_pi_density(pi)[i];
    CHECK(gp_pi_absorb(pi, &a, &gone, &err) == GP_OK);
    CHECK_CLOSE(gone, inside0, 1e-15); /* the initial density's part in the region */
    absorbed += gone;
    double last = mass0 - gone, drift = 0.0, worst_excess = -1.0, boundary_kept = 0.0;
    int monotone = 1, empty = 1;
    for (int k = 1; k <= 64; k++) {
        CHECK(gp_pi_step(free_pi, &err) == GP_OK);
        CHECK(gp_pi_step(pi, &err) == GP_OK);
        CHECK(gp_pi_absorb(pi, &a, &gone, &err) == GP_OK);
        absorbed += gone;
        const double *p = gp_pi_density(pi), *q = gp_pi_density(free_pi);
        double mass = 0.0, free_mass = 0.0, free_outside = 0.0;
        boundary_kept = 0.0;
        for (int i = 0; i < n; i++) {
            mass += pw[i] * p[i];
            free_mass += pw[i] * q[i];
            if (px[i] > 1.0 + 1e-9)
                empty = empty && p[i] == 0.0;
            else
                free_outside += pw[i] * q[i];
            if (fabs(px[i] - 1.0) < 1e-9)
                boundary_kept += fabs(p[i]);
        }
        monotone = monotone && mass <= last * (1.0 + 1e-12);
        last = mass;
        drift = fmax(drift, fabs(free_mass - mass0));
        /* survival <= P(x not in the region) of the free run (never entered => not inside) */
        worst_excess = fmax(worst_excess, mass - free_outside);
        if (k == 64)
            printf("absorbing x > 1, 64 steps of T/32: survival %.9f, absorbed %.9f, sum - "
                   "start %.2e (free run's mass drift %.2e), survival - free P(x <= 1) <= %.2e\n",
                   mass, absorbed, mass + absorbed - mass0, drift, worst_excess);
        if (k == 64) {
            /* nothing leaves the box (7 sd): survival + absorbed is the starting mass, to the
             * scheme's conservation of a density cut at x = 1 (the spline of the cut node
             * values conserves mass to interpolation accuracy only: measured 2.7e-8 over the
             * 64 steps, 5e-10 for the free run's smooth density; 3e-6 on 40 cells, where
             * x = 1 falls between nodes); a bookkeeping slip (the initial 1.7% or one step's
             * absorption) would be far larger */
            CHECK_CLOSE(mass + absorbed, mass0, 1e-6);
        }
    }
    CHECK(monotone);
    CHECK(empty);
    CHECK(boundary_kept > 0.0); /* the node column on x = 1 is not part of the open region */
    /* the bound holds up to the interpolation error of the region masses (the free run's
     * mass in a half-plane on this grid: measured below 1e-6) */
    CHECK(worst_excess < 1e-6);
    CHECK(absorbed > 0.05); /* a real test: a good part of the mass was absorbed */
    /* an inactive region changes nothing */
    gp_absorb none = {0, 0, 0.0};
    CHECK(gp_pi_absorb(pi, &none, &gone, &err) == GP_OK && gone == 0.0);
    gp_pi_free(pi);
    gp_pi_free(free_pi);
}

/* gp_pi_run with opts.absorb: survival at every step, first passage as absorbed mass per
 * step, no mass-lost warning for what the region took; the result through HDF5. */
static void test_absorbing_run(void) {
    const double T = TWO_PI, dt = T / 16;
    gp_pi_problem pb;
    gp_pi_opts o;
    oscillator(&pb, &o, 56, dt);
    gp_error err;
    CHECK(gp_absorb_parse("x<-1", &o.absorb, &err) == GP_OK);
    double times[2] = {2 * T, 4 * T};
    gp_pi_outputs out;
    memset(&out, 0, sizeof out);
    out.t_end = 4 * T;
    out.n_times = 2;
    out.times = times;
    out.display_nx = out.display_nv = 20;
    gp_result r;
    CHECK(gp_pi_run(&pb, &o, &out, NULL, &r, NULL, &err) == GP_OK);
    CHECK(r.absorb.active && r.absorb.below && r.absorb.level == -1.0);
    CHECK(r.n_survival == 65 && r.n_history == 65);
    if (r.n_survival != 65) {
        gp_result_free(&r);
        return;
    }
    double absorbed = 0.0;
    int monotone = 1;
    for (int k = 0; k < r.n_survival; k++) {
        CHECK(r.survival_t[k] == r.history_t[k] && r.survival[k] == r.history_mass[k]);
        CHECK(r.first_passage[k] >= 0.0);
        absorbed += r.first_passage[k] * dt;
        if (k > 0)
            monotone = monotone && r.survival[k] <= r.survival[k - 1] * (1.0 + 1e-12);
    }
    CHECK(monotone);
    CHECK(r.first_passage[0] == 0.0);
    /* the initial density's tail below -1 (2.3%; the node quadrature without the column on
     * x = -1: 1.7%) went at once */
    CHECK(r.survival[0] < 0.99);
    /* the region took about what the stationary up- and down-crossing rate predicts:
     * first passages <= crossings, nu = 0.0215 per unit time over 4T: at most 0.55 */
    CHECK(absorbed > 0.05 && absorbed < 0.55);
    /* survival + absorbed + what left through the box edges is the start mass; the scheme
     * absorbs inside its steps and counts as absorbed the step's loss less its edge-loss
     * form (spline_op.c), whose Gauss-Hermite quadrature of the basis functions does not
     * cancel on a density cut at the boundary: measured 2.3e-5 over the 64 steps (1.2e-6
     * with the region only emptied after each step); one step's absorption is ~4e-3 */
    CHECK_CLOSE(r.survival[64] + absorbed, r.survival[0], 1e-4);
    CHECK(r.warnings == NULL); /* absorbed mass is not "lost" */
    {
        /* renormalisation would put the absorbed mass back: refused */
        gp_pi_opts bad = o;
        bad.renormalize = 1;
        gp_result x;
        CHECK(gp_pi_run(&pb, &bad, &out, NULL, &x, NULL, &err) == GP_ERR_INVALID);
        CHECK(strstr(err.message, "renormal") != NULL);
    }
    /* HDF5: the datasets back, bit for bit */
    char path[] = "/tmp/test_reliability_XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    if (fd >= 0)
        close(fd);
    CHECK(gp_result_write_h5(&r, path, &err) == GP_OK);
    gp_result b;
    CHECK(gp_result_read_h5(path, &b, &err) == GP_OK);
    CHECK(b.absorb.active == 1 && b.absorb.below == 1 && b.absorb.level == -1.0);
    CHECK(b.n_survival == r.n_survival && !b.survival_se && !b.first_passage_se);
    for (int k = 0; k < b.n_survival && k < r.n_survival; k++)
        CHECK(b.survival_t[k] == r.survival_t[k] && b.survival[k] == r.survival[k] &&
              b.first_passage[k] == r.first_passage[k]);
    CHECK(b.has_reliability && b.has_period_reliability);
    CHECK(b.period_t0 == r.period_t0 && b.period_t1 == r.period_t1);
    CHECK(!memcmp(&b.period_reliability, &r.period_reliability, sizeof b.period_reliability));
    for (int i = 0; i < b.n_frames; i++) {
        CHECK(!memcmp(&b.frames[i].reliability, &r.frames[i].reliability,
                      sizeof b.frames[i].reliability));
        CHECK(b.frames[i].impact_speed && b.frames[i].impact_speed_hi);
        if (b.frames[i].impact_speed)
            CHECK(!memcmp(b.frames[i].impact_speed, r.frames[i].impact_speed,
                          GP_IMPACT_BINS * sizeof(double)));
    }
    gp_result_free(&b);
    unlink(path);
    gp_result_free(&r);
}

/* A synthetic Monte Carlo-like result with every new field (standard errors included)
 * through HDF5; then the same file with the new groups removed, as the program wrote it
 * before they existed, still reads, without them. */
static void test_h5_round_trip(void) {
    gp_display d = {4, 3, -2.0, 2.0, -1.5, 1.5};
    gp_result r;
    gp_error err;
    CHECK(gp_result_alloc(&r, &d, 2, 0, 1, &err) == GP_OK);
    snprintf(r.method, sizeof r.method, "mc");
    snprintf(r.scheme, sizeof r.scheme, "test");
    snprintf(r.noise_given, sizeof r.noise_given, "D");
    r.period = 2.0;
    r.dt = 0.01;
    r.samples = 1000;
    double *x = NULL;
    for (int i = 0; i < r.n_frames; i++) {
        gp_frame *f = &r.frames[i];
        f->t = 1.0 + i;
        double *fields[] = {&f->reliability.region[0], &f->reliability.rate_separation,
                            &f->reliability.rate_recontact, &f->reliability.rate_back_impact,
                            &f->reliability.mean_back_speed, &f->reliability.rate_wall[1],
                            &f->reliability.mean_wall_speed[0], &f->reliability_se.rate_wall[0],
                            &f->reliability_se.mean_back_speed};
        for (size_t k = 0; k < sizeof fields / sizeof fields[0]; k++)
            *fields[k] = 1.0 / (3.0 + k + 7.0 * i);
        f->region[1] = f->reliability.region[1] = 0.1 * (i + 1);
    }
    CHECK(gp_result_alloc_reliability(&r, &err) == GP_OK && r.has_reliability);
    for (int i = 0; i < r.n_frames; i++)
        for (int k = 0; k < GP_IMPACT_BINS; k++) {
            r.frames[i].impact_speed[k] = sin(k + i) + 1.0;
            r.frames[i].impact_speed_hi[k] = cos(k * i) + 2.0;
        }
    r.rate_window = 0.125;
    r.has_period_reliability = 1;
    r.period_t0 = 0.0, r.period_t1 = 2.0;
    r.period_reliability.rate_back_impact = 1.0 / 7.0;
    r.period_reliability_se.rate_back_impact = 1.0 / 70.0;
    CHECK(gp_absorb_parse("x>0.7", &r.absorb, &err) == GP_OK);
    CHECK(gp_result_alloc_survival(&r, 5, 1, &err) == GP_OK && r.n_survival == 5);
    for (int k = 0; k < 5; k++) {
        r.survival_t[k] = 0.5 * k;
        r.survival[k] = 1.0 / (1.0 + k);
        r.first_passage[k] = k / 3.0;
        r.survival_se[k] = 1e-3 / (1.0 + k);
        r.first_passage_se[k] = 1e-4 * k;
    }
    char path[] = "/tmp/test_reliability_h5_XXXXXX";
    int fd = mkstemp(path);
    if (fd >= 0)
        close(fd);
    CHECK(gp_result_write_h5(&r, path, &err) == GP_OK);
    gp_result b;
    CHECK(gp_result_read_h5(path, &b, &err) == GP_OK);
    CHECK(b.has_reliability && b.rate_window == 0.125 && b.has_period_reliability);
    CHECK(!memcmp(&b.period_reliability, &r.period_reliability, sizeof r.period_reliability));
    CHECK(!memcmp(&b.period_reliability_se, &r.period_reliability_se,
                  sizeof r.period_reliability_se));
    for (int i = 0; i < 2 && b.n_frames == 2; i++) {
        CHECK(!memcmp(&b.frames[i].reliability, &r.frames[i].reliability,
                      sizeof r.frames[i].reliability));
        CHECK(!memcmp(&b.frames[i].reliability_se, &r.frames[i].reliability_se,
                      sizeof r.frames[i].reliability_se));
        CHECK(b.frames[i].impact_speed && !memcmp(b.frames[i].impact_speed,
                                                  r.frames[i].impact_speed,
                                                  GP_IMPACT_BINS * sizeof(double)));
        CHECK(b.frames[i].impact_speed_hi && !memcmp(b.frames[i].impact_speed_hi,
                                                     r.frames[i].impact_speed_hi,
                                                     GP_IMPACT_BINS * sizeof(double)));
    }
    CHECK(b.absorb.active && !b.absorb.below && b.absorb.level == 0.7 && b.n_survival == 5);
    for (int k = 0; k < 5 && b.n_survival == 5; k++)
        CHECK(b.survival_t[k] == r.survival_t[k] && b.survival[k] == r.survival[k] &&
              b.first_passage[k] == r.first_passage[k] && b.survival_se[k] == r.survival_se[k] &&
              b.first_passage_se[k] == r.first_passage_se[k]);
    gp_result_free(&b);
    /* remove the new groups with the HDF5 API: the layout of an older file */
    hid_t file = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
    CHECK(file >= 0);
    if (file >= 0) {
        CHECK(H5Ldelete(file, "reliability", H5P_DEFAULT) >= 0);
        CHECK(H5Ldelete(file, "first_passage", H5P_DEFAULT) >= 0);
        H5Fclose(file);
    }
    CHECK(gp_result_read_h5(path, &b, &err) == GP_OK);
    CHECK(b.n_frames == 2 && !b.has_reliability && !b.has_period_reliability && !b.absorb.active);
    CHECK(b.n_survival == 0 && !b.survival && b.frames && !b.frames[0].impact_speed);
    CHECK(b.n_frames == 2 && b.frames[1].region[1] == 0.2);
    gp_result_free(&b);
    /* a damaged table is refused with its name */
    r.frames[1].t = 5.0; /* frame times no longer those of the table: write, then corrupt */
    r.frames[1].t = 2.0;
    CHECK(gp_result_write_h5(&r, path, &err) == GP_OK);
    file = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
    if (file >= 0) {
        hid_t ds = H5Dopen2(file, "reliability/table", H5P_DEFAULT);
        double tab[2 * 12];
        CHECK(ds >= 0 && H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, tab) >= 0);
        tab[12] = 9.0; /* row 1, column t */
        CHECK(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, tab) >= 0);
        H5Dclose(ds);
        H5Fclose(file);
    }
    CHECK(gp_result_read_h5(path, &b, &err) == GP_ERR_IO);
    CHECK(strstr(err.message, "/reliability/table") != NULL);
    unlink(path);
    (void)x;
    gp_result_free(&r);
}

/* First passage against sample paths: the linear oscillator from its stationary density,
 * absorbing x > 1, to 2T at dt = T/32. The spline scheme absorbs every path that is in the
 * region at any time of its step (spline_op.c): the path of the Strang-split chain, the
 * deterministic flow over dt/2, the Gaussian kick N(0, D dt) in v, the flow over dt/2. The
 * oracle is that chain sampled directly: the exact flow matrices exp(A dt / 2 / SUB), x
 * checked at SUB points of each half step (SUB = 8: with 1 point the estimate changes by
 * 3e-4, within its standard error, so the turning excursions between checks are rare).
 * Measured (docs/RELIABILITY.md): PI 0.2714 / 0.2682 / 0.2653 on 56 / 112 / 224 cells
 * against 0.2644 +- 0.0004 (1e6 chain paths): from above, the error falling at order 0.9
 * from 56 to 112 cells and 2 from 112 to 224; if it falls at least like h^0.8, what remains
 * on 112 cells is at most 1 / (2^0.8 - 1) = 1.35 times the change from 56. The scheme that
 * only emptied the region after each step gave 0.221 / 0.235 on 56 / 112 cells: it fails
 * both checks below. */
static uint64_t rng_state[2] = {0x2545F4914F6CDD1DULL, 0x9E3779B97F4A7C15ULL};
static double uniform01(void) { /* xorshift128+ */
    uint64_t a = rng_state[0];
    const uint64_t b = rng_state[1];
    rng_state[0] = b;
    a ^= a << 23;
    rng_state[1] = a ^ b ^ (a >> 17) ^ (b >> 26);
    return (double)(((rng_state[1] + b) >> 11) + 0.5) / 9007199254740992.0;
}
static double normal01(void) { return sqrt(-2.0 * log(uniform01())) * cos(TWO_PI * uniform01()); }

/* 1 - survival at `end`, and the absorbed probability the result counts (first_passage). */
static double pi_absorbed(int cells, double dt, double end, double *counted) {
    gp_pi_problem pb;
    gp_pi_opts o;
    oscillator(&pb, &o, cells, dt);
    gp_error err;
    gp_absorb_parse("x>1", &o.absorb, &err);
    double times[1] = {end};
    gp_pi_outputs out;
    memset(&out, 0, sizeof out);
    out.t_end = end;
    out.n_times = 1;
    out.times = times;
    out.display_nx = out.display_nv = 8;
    gp_result r;
    if (gp_pi_run(&pb, &o, &out, NULL, &r, NULL, &err) != GP_OK)
        return NAN;
    double absorbed = 1.0 - r.survival[r.n_survival - 1];
    *counted = 1.0 - r.survival[0];
    for (int k = 1; k < r.n_survival; k++)
        *counted += r.first_passage[k] * (r.survival_t[k] - r.survival_t[k - 1]);
    gp_result_free(&r);
    return absorbed;
}

static void test_first_passage_paths(void) {
    const double T = TWO_PI, dt = T / 32;
    const long N = 200000;
    const int SUB = 8;
    double F[2][2];
    expm(0.5 * dt / SUB, F);
    const double kick = sqrt(D_NOISE * dt);
    long hit = 0;
    for (long n = 0; n < N; n++) {
        double x = sigma * normal01(), v = sigma * normal01();
        int in = x > 1.0;
        for (int k = 0; k < 64 && !in; k++)
            for (int h = 0; h < 2 && !in; h++) {
                if (h == 1)
                    v += kick * normal01();
                for (int q = 0; q < SUB && !in; q++) {
                    double xn = F[0][0] * x + F[0][1] * v;
                    v = F[1][0] * x + F[1][1] * v;
                    x = xn;
                    in = x > 1.0;
                }
            }
        hit += in;
    }
    double mc = (double)hit / N, se = sqrt(mc * (1.0 - mc) / N);
    double cc, cf;
    double coarse = pi_absorbed(56, dt, 2 * T, &cc), fine = pi_absorbed(112, dt, 2 * T, &cf);
    printf("first passage into x > 1 by 2T at dt = T/32: split-chain paths %.4f +- %.4f, PI "
           "%.4f (56 cells), %.4f (112 cells); counted as absorbed %.5f, %.5f\n",
           mc, se, coarse, fine, cc, cf);
    CHECK(fabs(fine - mc) < 1.35 * fabs(fine - coarse) + 3.0 * se);
    /* the coarse grid's error (measured 0.007) well below the old scheme's (0.043) */
    CHECK(fabs(coarse - mc) < 0.015 + 3.0 * se);
    /* the first-passage record accounts for the loss (nothing leaves the 7-sd box): as in
     * test_absorbing_run, measured 1e-5 */
    CHECK_CLOSE(cc, coarse, 1e-4);
    CHECK_CLOSE(cf, fine, 1e-4);
}

/* ---- resume ------------------------------------------------------------------------ */

static int stop_after(void *ctx, long done, long total, double t, double mass) {
    (void)total, (void)t, (void)mass;
    return done >= *(const long *)ctx;
}

static gp_status save_file(void *ctx, const void *state, gp_error *err) {
    const gp_pi_snapshot *s = state;
    gp_checkpoint ck;
    memset(&ck, 0, sizeof ck);
    strcpy(ck.kind, "pi");
    strcpy(ck.version, GP_VERSION);
    ck.case_text = (char *)"[model]\ntype = test\n";
    ck.pi = *s;
    return gp_checkpoint_write((const char *)ctx, &ck, err);
}

/* An absorbing run stopped inside its last period, written to a checkpoint file, read back
 * and resumed, gives the reliability quantities, the period average, the survival and the
 * first passage of the run never stopped, bit for bit. */
static void test_resume(void) {
    const double T = TWO_PI, dt = T / 16;
    gp_pi_problem pb;
    gp_pi_opts o;
    oscillator(&pb, &o, 28, dt);
    gp_error err;
    CHECK(gp_absorb_parse("x<-1", &o.absorb, &err) == GP_OK);
    double times[2] = {T, 2 * T};
    gp_pi_outputs out;
    memset(&out, 0, sizeof out);
    out.t_end = 2 * T;
    out.n_times = 2;
    out.times = times;
    out.display_nx = out.display_nv = 14;
    gp_result full, part, done;
    CHECK(gp_pi_run(&pb, &o, &out, NULL, &full, NULL, &err) == GP_OK);
    char path[] = "/tmp/test_reliability_ck_XXXXXX";
    int fd = mkstemp(path);
    if (fd >= 0)
        close(fd);
    long at = 21; /* inside the last period, steps 17 .. 32 */
    gp_run_control ck = {{stop_after, &at}, NULL, save_file, path, 0, NULL};
    CHECK(gp_pi_run(&pb, &o, &out, &ck, &part, NULL, &err) ==
          GP_ERR_INTERRUPTED);
    gp_checkpoint f;
    CHECK(gp_checkpoint_read(path, &f, &err) == GP_OK);
    CHECK(f.pi.steps == at && f.pi.result.n_survival == at + 1 &&
          f.pi.result.has_period_reliability == 2);
    gp_run_control ck2 = {{NULL, NULL}, NULL, NULL, NULL, 0, &f.pi};
    CHECK(gp_pi_run(&pb, &o, &out, &ck2, &done, NULL, &err) == GP_OK);
    int same = done.has_period_reliability == 1 && full.has_period_reliability == 1 &&
               !memcmp(&done.period_reliability, &full.period_reliability,
                       sizeof full.period_reliability) &&
               done.n_survival == full.n_survival && done.warnings == NULL;
    for (int k = 0; same && k < full.n_survival; k++)
        same = !memcmp(&done.survival[k], &full.survival[k], sizeof(double)) &&
               !memcmp(&done.first_passage[k], &full.first_passage[k], sizeof(double)) &&
               done.survival_t[k] == full.survival_t[k];
    for (int i = 0; same && i < full.n_frames; i++)
        same = !memcmp(&done.frames[i].reliability, &full.frames[i].reliability,
                       sizeof full.frames[i].reliability) &&
               !memcmp(done.frames[i].impact_speed, full.frames[i].impact_speed,
                       GP_IMPACT_BINS * sizeof(double));
    CHECK(same);
    gp_checkpoint_free(&f);
    gp_result_free(&done);
    gp_result_free(&full);
    unlink(path);
}

int main(void) {
    test_rice_gaussian();
    test_absorb_parse();
    test_rice_stationary();
    test_rice_transient();
    test_absorbing_engine();
    test_absorbing_run();
    test_h5_round_trip();
    test_resume();
    test_first_passage_paths();
    return gp_test_finish("test_reliability");
}
