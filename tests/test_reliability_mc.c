/* Monte Carlo reliability quantities (docs/RELIABILITY.md): counting crossings and impacts.
 *
 * (a) The stationary linear oscillator x'' + 2 zeta x' + x = xi (smooth model, eps = a0 =
 * a3 = f0 = f1 = 0), started from its exact stationary Gaussian (var x = var v =
 * D / (4 zeta), x and v independent). Rice's formula gives the rate of up-crossings (and of
 * down-crossings) of x = c, nu = (1 / 2 pi) (sigma_v / sigma_x) exp(-c^2 / 2 sigma_x^2),
 * the same at c = -1 by symmetry, the mean speed at a crossing sigma_v sqrt(pi / 2) and the
 * Rayleigh density of that speed. The MC counts of the smooth model are sign changes of
 * x -+ 1 between step ends of its linear Gaussian chain X_{n+1} = M X_n + g z (M the RK4
 * matrix, g = sqrt(D h) (h/2, 1 - zeta h): mc.c), so their expectation is known exactly:
 * sum over the steps of P(x_n >= 1 > x_{n+1}), a bivariate normal probability of the
 * chain's covariance (iterated from the start) computed here by Simpson's rule. The MC rate
 * must lie within 4 standard errors of that exact expectation; against Rice's rate the
 * tolerance is 4 standard errors plus the step bias |exact chain - Rice| (printed: it is
 * the O(h) effect of crossings missed inside a step and of the chain's variance).
 * (b) Counting does not change the paths: with and without it the densities, moments and
 * regions are bit for bit the same, and the counts are the same for 1 and 3 threads
 * (C3-like piecewise case and the rattle model C4).
 * (c) Path integration against Monte Carlo on a C3-like case at a short time: C3a's model
 * and noise started in the gap moving towards the back flank (mean (0, -0.6)), so that
 * back-side impacts, separations and re-contacts all happen in 3T. The regions at 3T and the
 * rates counted over the last period (2T, 3T] against the spline PI's (Rice's formula at
 * every PI step, trapezoidal rule over the period); tolerance 4 MC standard errors plus the
 * PI error, estimated by the change from the PI step T/12 to T/24 (time quadrature and
 * scheme together, the T/24 value being the one compared).
 * (d) First passage of the zero-stiffness model: the piecewise model in its gap is
 * u'' + alpha u' = f0 + f1 cos(Omega t) + xi, the zero-stiffness system (a Gaussian process,
 * MODELS.md §3.2's separated formulas are exact for it). With the back flank absorbing
 * (x < -1) and the mean load pushing away from the drive flank (f0 < 0), a sample meets no
 * stiffness before it is absorbed (the samples that reach x = +1 are counted: a bound on
 * the difference it makes). kappa1 = kappa2 = 0 is refused by the model's validation, and
 * the rattle model's walls bound its box, so this is the zero-stiffness model here. The
 * MC is run with absorption checked at the PI's steps (absorb_discrete; the spline PI now
 * also absorbs paths that visit the region inside a step; in this case the MC survival is
 * the same whether absorption is checked at the steps or continuously). The spline PI's
 * survival converges at first order in the grid spacing here (the density is cut at the
 * absorbing line: measured at 0.5T, 0.7557, 0.7683, 0.7736, 0.7762 for spacings 0.06, 0.03,
 * 0.015, 0.0075, successive changes falling by 2.4, 2.0), so it is run on three grids
 * (spacing 0.06, 0.03, 0.015), the order p is estimated from them and the survival
 * extrapolated (Richardson: S_4 + (S_4 - S_2) / (2^p - 1)); the MC must match the
 * extrapolated value within 4 standard errors plus the last refinement change |S_4 - S_2|
 * (a bound on the remaining error of the extrapolation for any order >= 1), and the
 * observed order must lie in [0.5, 2.5] wherever the survival is between 0.05 and 0.95. The
 * MC with absorption checked after every step and inside it must survive no more at any
 * record (each sample is absorbed no later), and survival plus absorbed probability is 1. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gearpi/mc.h"
#include "gearpi/pi.h"
#include "testutil.h"

static const double two_pi = 6.28318530717958647692;

static double Phi(double z) { return 0.5 * erfc(-z / sqrt(2.0)); }

/* ---- (a) linear oscillator ---------------------------------------------------------- */

static const double zeta = 0.1, D_lin = 0.144; /* sigma_x^2 = sigma_v^2 = D / (4 zeta) = 0.36 */

/* P(X >= 1, X + d < 1) (down) or P(X < 1, X + d >= 1) (up) for (X, d) jointly Gaussian with
 * var X = vx, var d = vd, cov = cxd, by Simpson's rule over d (the integrand is smooth on
 * the scale sqrt(vd); 4000 intervals over 10 standard deviations). */
static double cross_prob(double vx, double vd, double cxd, int up) {
    const double sd = sqrt(vd), beta = cxd / vd, s = sqrt(vx - cxd * cxd / vd);
    const int n = 4000;
    const double L = 10.0 * sd, hs = L / n;
    double sum = 0.0;
    for (int i = 0; i <= n; i++) {
        const double d = (up ? 1.0 : -1.0) * hs * i;
        const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
        const double phi = exp(-0.5 * d * d / vd) / (sd * sqrt(two_pi));
        const double a = Phi((1.0 - d - beta * d) / s), b = Phi((1.0 - beta * d) / s);
        sum += w * phi * (up ? b - a : a - b);
    }
    return sum * hs / 3.0;
}

static void test_linear_oscillator(void) {
    const double sx2 = D_lin / (4.0 * zeta), sx = sqrt(sx2), sv = sx;
    const double T = two_pi, h = T / 200.0;
    const long steps = 600; /* 3T: the window of the rates is the whole run */
    gp_mc_opts o;
    gp_mc_opts_default(&o);
    o.model = (gp_model){.type = GP_MODEL_SMOOTH, .zeta = zeta, .omega = 1.0, .a1 = 1.0};
    o.D = D_lin;
    o.var[0] = o.var[1] = sx2;
    o.samples = 1L << 17;
    o.dt = h;
    const double out[1] = {steps * h};
    o.output = out;
    o.n_output = 1;
    o.display = (gp_display){60, 60, -3.0, 3.0, -3.0, 3.0};
    o.reliability = 1;
    o.rate_window = steps * h;
    gp_result r;
    gp_error err;
    gp_status st = gp_mc_run(&o, NULL, &r, NULL, &err);
    CHECK(st == GP_OK);
    if (st != GP_OK) {
        fprintf(stderr, "%s\n", err.message);
        return;
    }
    CHECK(r.has_reliability && r.frames[0].impact_speed && r.frames[0].impact_speed_hi);
    CHECK_CLOSE(r.rate_window, steps * h, 1e-12);

    /* exact expectation of the chain's counts: covariance P_n from the stationary start */
    const double c = 2.0 * zeta;
    const double A[2][2] = {{0.0, 1.0}, {-1.0, -c}};
    double M[2][2] = {{1, 0}, {0, 1}}, term[2][2] = {{1, 0}, {0, 1}};
    for (int k = 1; k <= 4; k++) { /* RK4 of a linear system: sum (hA)^k / k!, k <= 4 */
        double t2[2][2];
        for (int i = 0; i < 2; i++)
            for (int j = 0; j < 2; j++)
                t2[i][j] = (term[i][0] * A[0][j] + term[i][1] * A[1][j]) * h / k;
        memcpy(term, t2, sizeof term);
        for (int i = 0; i < 2; i++)
            for (int j = 0; j < 2; j++)
                M[i][j] += term[i][j];
    }
    const double g[2] = {sqrt(D_lin * h) * 0.5 * h, sqrt(D_lin * h) * (1.0 - 0.5 * c * h)};
    double P[2][2] = {{sx2, 0.0}, {0.0, sx2}};
    double e_down = 0.0, e_up = 0.0, occ_dev = 0.0;
    for (long n = 0; n < steps; n++) {
        double MP[2][2], Q[2][2];
        for (int i = 0; i < 2; i++)
            for (int j = 0; j < 2; j++)
                MP[i][j] = M[i][0] * P[0][j] + M[i][1] * P[1][j];
        for (int i = 0; i < 2; i++)
            for (int j = 0; j < 2; j++)
                Q[i][j] = MP[i][0] * M[j][0] + MP[i][1] * M[j][1] + g[i] * g[j];
        const double vx = P[0][0], cxy = MP[0][0], vy = Q[0][0];
        const double vd = vy - 2.0 * cxy + vx, cxd = cxy - vx;
        e_down += cross_prob(vx, vd, cxd, 0);
        e_up += cross_prob(vx, vd, cxd, 1);
        memcpy(P, Q, sizeof P);
        if (n >= steps - 200)
            occ_dev = fmax(occ_dev, fabs(Phi(-1.0 / sqrt(P[0][0])) - Phi(-1.0 / sx)));
    }
    const double len = steps * h;
    const double chain_down = e_down / len, chain_up = e_up / len;
    const double rice = exp(-1.0 / (2.0 * sx2)) * (sv / sx) / two_pi;
    const gp_reliability *q = &r.frames[0].reliability, *e = &r.frames[0].reliability_se;
    printf("linear oscillator, %ld samples, h = T/200, window 3T: Rice rate %.6g; exact chain "
           "down %.6g up %.6g (step bias %.2g, %.2g%%)\n",
           o.samples, rice, chain_down, chain_up, chain_down - rice,
           100.0 * (chain_down - rice) / rice);
    printf("  MC separation %.6g +- %.2g, recontact %.6g +- %.2g, back %.6g +- %.2g\n",
           q->rate_separation, e->rate_separation, q->rate_recontact, e->rate_recontact,
           q->rate_back_impact, e->rate_back_impact);
    /* down-crossings of +1; up-crossings of +1; down-crossings of -1 = up-crossings of +1 of
     * the symmetric chain */
    CHECK_CLOSE(q->rate_separation, chain_down, 4.0 * e->rate_separation);
    CHECK_CLOSE(q->rate_recontact, chain_up, 4.0 * e->rate_recontact);
    CHECK_CLOSE(q->rate_back_impact, chain_up, 4.0 * e->rate_back_impact);
    CHECK_CLOSE(q->rate_separation, rice, 4.0 * e->rate_separation + fabs(chain_down - rice));
    CHECK_CLOSE(q->rate_recontact, rice, 4.0 * e->rate_recontact + fabs(chain_up - rice));
    CHECK_CLOSE(q->rate_back_impact, rice, 4.0 * e->rate_back_impact + fabs(chain_up - rice));
    CHECK(e->rate_separation > 0.0 && e->rate_separation < 0.01 * rice);

    /* mean speed at a crossing: sigma_v sqrt(pi / 2); the linear interpolation of v at the
     * crossing errs by the Brownian bridge (zero mean, variance <= D h / 4 = 1.1e-3: a bias
     * of |v| below 0.2%) and the drift (h^2/8 |v''| ~ 1e-4): 1% covers both */
    const double mean_speed = sv * sqrt(two_pi / 4.0);
    printf("  MC mean back speed %.6g +- %.2g (Rice %.6g)\n", q->mean_back_speed,
           e->mean_back_speed, mean_speed);
    CHECK_CLOSE(q->mean_back_speed, mean_speed, 4.0 * e->mean_back_speed + 0.01 * mean_speed);

    /* the speed density: Rayleigh, chi-square over the bins with >= 20 expected events */
    const double *hist = r.frames[0].impact_speed;
    const double vmax = 3.0, width = vmax / GP_IMPACT_BINS;
    const double events = q->rate_back_impact * o.samples * len;
    const double Fmax = 1.0 - exp(-vmax * vmax / (2.0 * sv * sv));
    double chi2 = 0.0, total = 0.0;
    int dof = 0;
    for (int b = 0; b < GP_IMPACT_BINS; b++) {
        const double u0 = b * width, u1 = u0 + width;
        const double pb = (exp(-u0 * u0 / (2.0 * sv * sv)) - exp(-u1 * u1 / (2.0 * sv * sv))) / Fmax;
        total += hist[b] * width;
        const double ex = events * pb, ob = hist[b] * width * events;
        if (ex >= 20.0) {
            chi2 += (ob - ex) * (ob - ex) / ex;
            dof++;
        }
    }
    printf("  speed density: integral %.12g, chi-square %.1f on %d bins\n", total, chi2, dof);
    CHECK_CLOSE(total, 1.0, 1e-9);
    CHECK(dof >= 20 && chi2 < dof + 6.0 * sqrt(2.0 * dof));

    /* the last period: the same rates, and the time average of P(x < -1) */
    CHECK(r.has_period_reliability);
    CHECK_CLOSE(r.period_t1 - r.period_t0, 200 * h, 1e-9);
    const gp_reliability *p = &r.period_reliability, *pe = &r.period_reliability_se;
    printf("  last period: separation %.6g +- %.2g, P(x < -1) %.6g +- %.2g (exact %.6g)\n",
           p->rate_separation, pe->rate_separation, p->region[0], pe->region[0],
           Phi(-1.0 / sx));
    CHECK_CLOSE(p->rate_separation, rice, 4.0 * pe->rate_separation + fabs(chain_down - rice));
    CHECK_CLOSE(p->region[0], Phi(-1.0 / sx), 4.0 * pe->region[0] + occ_dev);
    CHECK_CLOSE(p->region[0] + p->region[1] + p->region[2], r.frames[0].mass, 0.01);
    gp_result_free(&r);
}

/* ---- (b) counting leaves the paths alone ----------------------------------------------- */

static void c3_like(gp_mc_opts *o) {
    gp_mc_opts_default(o);
    o->model = (gp_model){.type = GP_MODEL_PIECEWISE, .omega = 0.85, .f0 = 0.4, .f1 = 0.1,
                          .alpha = 0.1, .kappa1 = 1.2, .kappa2 = 0.8, .duty = 0.5};
    o->D = two_pi * 0.0009 * 20.0; /* noisier than C3a: back-side impacts within 3T */
    o->mean[0] = 1.1;
    o->var[0] = o->var[1] = 0.04;
    o->display = (gp_display){50, 36, -1.8, 3.2, -1.8, 1.8};
    o->dt = two_pi / 0.85 / 240.0;
}

static void c4_like(gp_mc_opts *o) {
    gp_mc_opts_default(o);
    o->model = (gp_model){.type = GP_MODEL_RATTLE, .omega = 1.0, .f0 = 0.1, .f1 = 0.3,
                          .alpha = 0.05, .restitution = 0.9};
    o->D = 0.005;
    o->mean[1] = 0.5;
    o->var[0] = o->var[1] = 0.01;
    o->display = (gp_display){40, 60, -1.0, 1.0, -1.5, 1.5};
    o->dt = two_pi / 400.0;
}

static int same_frames(const gp_result *a, const gp_result *b) {
    if (a->n_frames != b->n_frames)
        return 0;
    const size_t nj = (size_t)a->display.nx * (size_t)a->display.nv;
    for (int k = 0; k < a->n_frames; k++) {
        const gp_frame *f = &a->frames[k], *g = &b->frames[k];
        if (memcmp(f->joint, g->joint, nj * sizeof *f->joint) ||
            memcmp(f->marginal_x, g->marginal_x, (size_t)a->display.nx * sizeof(double)) ||
            memcmp(f->mean, g->mean, sizeof f->mean) || memcmp(f->cov, g->cov, sizeof f->cov) ||
            memcmp(f->region, g->region, sizeof f->region) || f->mass != g->mass)
            return 0;
    }
    return 1;
}

static void test_paths_unchanged(const char *name, void (*make)(gp_mc_opts *)) {
    gp_mc_opts o;
    make(&o);
    const double T = gp_model_period(&o.model);
    const double out[2] = {2.0 * T, 3.0 * T};
    o.output = out;
    o.n_output = 2;
    o.samples = 3000; /* three blocks, the last one partial */
    o.threads = 1;
    gp_result plain, counted, threads3;
    gp_error err;
    CHECK(gp_mc_run(&o, NULL, &plain, NULL, &err) == GP_OK);
    o.reliability = 1;
    CHECK(gp_mc_run(&o, NULL, &counted, NULL, &err) == GP_OK);
    o.threads = 3;
    CHECK(gp_mc_run(&o, NULL, &threads3, NULL, &err) == GP_OK);
    CHECK(!plain.has_reliability && counted.has_reliability);
    CHECK(same_frames(&plain, &counted));
    int same = 1;
    double events = 0.0;
    for (int k = 0; k < 2; k++) {
        const gp_frame *f = &counted.frames[k], *g = &threads3.frames[k];
        same &= !memcmp(&f->reliability, &g->reliability, sizeof f->reliability) &&
                !memcmp(&f->reliability_se, &g->reliability_se, sizeof f->reliability_se) &&
                !memcmp(f->impact_speed, g->impact_speed, GP_IMPACT_BINS * sizeof(double));
        events += f->reliability.rate_separation + f->reliability.rate_back_impact +
                  f->reliability.rate_wall[0] + f->reliability.rate_wall[1];
    }
    same &= !memcmp(&counted.period_reliability, &threads3.period_reliability,
                    sizeof counted.period_reliability);
    printf("%s: densities with and without counting %s, counts on 1 and 3 threads %s "
           "(rates at 2T + 3T sum to %.4g)\n",
           name, same_frames(&plain, &counted) ? "bit-identical" : "DIFFERENT",
           same ? "bit-identical" : "DIFFERENT", events);
    CHECK(same);
    CHECK(events > 0.0); /* something was counted */
    gp_result_free(&plain);
    gp_result_free(&counted);
    gp_result_free(&threads3);
}

/* ---- (c) PI against MC: regions and rates -------------------------------------------- */

static const gp_model c3_model = {.type = GP_MODEL_PIECEWISE, .omega = 0.85, .f0 = 0.4,
                                  .f1 = 0.1, .alpha = 0.1, .kappa1 = 1.2, .kappa2 = 0.8,
                                  .duty = 0.5};

/* Spline PI of the C3-like case with step T/M, outputs at every step of (2T, 3T]: the
 * trapezoidal period means of the rates (separation, re-contact, back impact, and the
 * rate-weighted mean back speed) into rate[4], the regions at 3T into region[3]. */
static int pi_c3(int M, double rate[4], double region[3]) {
    const double T = two_pi / c3_model.omega;
    gp_pi_problem pb = {.model = c3_model, .D = two_pi * 0.0009, .x_lo = -1.8, .x_hi = 3.2,
                        .v_lo = -1.8, .v_hi = 1.8, .cells_x = 60, .cells_v = 43, .points = 2,
                        .mean_x = 0.0, .mean_v = -0.6, .var_x = 0.04, .var_v = 0.04};
    gp_pi_opts po;
    gp_pi_opts_default(&po);
    snprintf(po.scheme, sizeof po.scheme, "spline");
    po.dt = T / M;
    double times[64];
    for (int i = 0; i <= M; i++)
        times[i] = 2.0 * T + i * T / M;
    gp_pi_outputs out = {.t0 = 0.0, .t_end = 3.0 * T, .n_times = M + 1, .times = times,
                         .display_nx = 50, .display_nv = 36};
    gp_result r;
    gp_error err;
    if (gp_pi_run(&pb, &po, &out, NULL, &r, NULL, &err) != GP_OK) {
        fprintf(stderr, "pi: %s\n", err.message);
        return 0;
    }
    double sb = 0.0;
    for (int k = 0; k < 4; k++)
        rate[k] = 0.0;
    for (int i = 0; i <= M; i++) {
        const gp_reliability *q = &r.frames[i].reliability;
        const double w = ((i == 0 || i == M) ? 0.5 : 1.0) / M;
        rate[0] += w * q->rate_separation;
        rate[1] += w * q->rate_recontact;
        rate[2] += w * q->rate_back_impact;
        sb += w * q->rate_back_impact * q->mean_back_speed;
    }
    rate[3] = rate[2] > 0.0 ? sb / rate[2] : 0.0;
    for (int g = 0; g < GP_N_REGIONS; g++)
        region[g] = r.frames[M].region[g];
    gp_result_free(&r);
    return 1;
}

static void test_pi_c3(void) {
    const double T = two_pi / c3_model.omega;
    double r24[4], g24[3], r12[4], g12[3];
    if (!pi_c3(24, r24, g24) || !pi_c3(12, r12, g12)) {
        CHECK(0);
        return;
    }
    gp_mc_opts o;
    gp_mc_opts_default(&o);
    o.model = c3_model;
    o.D = two_pi * 0.0009;
    o.mean[1] = -0.6;
    o.var[0] = o.var[1] = 0.04;
    o.display = (gp_display){50, 36, -1.8, 3.2, -1.8, 1.8};
    o.dt = T / 480.0;
    o.samples = 200000; /* rates to 0.1% (separation) .. 2% (back impact), regions to 3e-4 */
    const double out[1] = {3.0 * T};
    o.output = out;
    o.n_output = 1;
    o.reliability = 1;
    o.rate_window = T;
    gp_result r;
    gp_error err;
    if (gp_mc_run(&o, NULL, &r, NULL, &err) != GP_OK) {
        fprintf(stderr, "mc: %s\n", err.message);
        CHECK(0);
        return;
    }
    const gp_reliability *q = &r.frames[0].reliability, *e = &r.frames[0].reliability_se;
    const double mc[4] = {q->rate_separation, q->rate_recontact, q->rate_back_impact,
                          q->mean_back_speed};
    const double se[4] = {e->rate_separation, e->rate_recontact, e->rate_back_impact,
                          e->mean_back_speed};
    static const char *const names[4] = {"separation rate", "re-contact rate", "back impact rate",
                                         "mean back speed"};
    printf("C3-like from (0, -0.6), %ld MC samples at T/480, spline PI 60 x 43 cells:\n",
           o.samples);
    for (int k = 0; k < 4; k++) {
        const double tol = 4.0 * se[k] + fabs(r24[k] - r12[k]);
        printf("  %s over (2T, 3T]: MC %.6g +- %.2g, PI %.6g (T/24) %.6g (T/12): diff %.2g, "
               "tolerance %.2g\n",
               names[k], mc[k], se[k], r24[k], r12[k], mc[k] - r24[k], tol);
        CHECK_CLOSE(mc[k], r24[k], tol);
        CHECK(se[k] > 0.0);
    }
    for (int g = 0; g < GP_N_REGIONS; g++) {
        const double tol = 4.0 * r.frames[0].region_se[g] + fabs(g24[g] - g12[g]);
        printf("  %s at 3T: MC %.6g +- %.2g, PI %.6g (T/24) %.6g (T/12): tolerance %.2g\n",
               gp_region_name(g), r.frames[0].region[g], r.frames[0].region_se[g], g24[g], g12[g],
               tol);
        CHECK_CLOSE(r.frames[0].region[g], g24[g], tol);
    }
    gp_result_free(&r);
}

/* ---- (d) first passage of the zero-stiffness model ------------------------------------- */

static const gp_model free_model = {.type = GP_MODEL_PIECEWISE, .omega = 0.85, .f0 = -0.15,
                                    .f1 = 0.1, .alpha = 0.1, .kappa1 = 1.2, .kappa2 = 0.8,
                                    .duty = 0.5};
#define FREE_M 12 /* PI steps per period */

/* Spline PI with the back flank absorbing on a grid of spacing 0.06 / refine; survival at
 * every PI step up to 2T into S (2 FREE_M + 1 values). */
static int pi_free(int refine, double *S) {
    const double T = two_pi / free_model.omega;
    gp_pi_problem pb = {.model = free_model, .D = two_pi * 0.0009, .x_lo = -1.3, .x_hi = 1.2,
                        .v_lo = -1.4, .v_hi = 0.8, .cells_x = 42 * refine,
                        .cells_v = 37 * refine, .points = 2, .mean_x = 0.0, .mean_v = 0.0,
                        .var_x = 0.01, .var_v = 0.01};
    gp_pi_opts po;
    gp_pi_opts_default(&po);
    snprintf(po.scheme, sizeof po.scheme, "spline");
    po.dt = T / FREE_M;
    po.absorb = (gp_absorb){1, 1, -1.0};
    const double times[1] = {2.0 * T};
    gp_pi_outputs out = {.t0 = 0.0, .t_end = 2.0 * T, .n_times = 1, .times = times,
                         .display_nx = 25, .display_nv = 22};
    gp_result r;
    gp_error err;
    if (gp_pi_run(&pb, &po, &out, NULL, &r, NULL, &err) != GP_OK || r.n_survival != 2 * FREE_M + 1) {
        fprintf(stderr, "pi: %s\n", err.message);
        return 0;
    }
    memcpy(S, r.survival, (2 * FREE_M + 1) * sizeof *S);
    gp_result_free(&r);
    return 1;
}

static void test_first_passage(void) {
    const double T = two_pi / free_model.omega;
    double S1[2 * FREE_M + 1], S2[2 * FREE_M + 1], S4[2 * FREE_M + 1];
    if (!pi_free(1, S1) || !pi_free(2, S2) || !pi_free(4, S4)) {
        CHECK(0);
        return;
    }
    gp_mc_opts o;
    gp_mc_opts_default(&o);
    o.model = free_model;
    o.D = two_pi * 0.0009;
    o.var[0] = o.var[1] = 0.01;
    o.display = (gp_display){25, 22, -1.3, 1.2, -1.4, 0.8};
    o.dt = T / 480.0;
    o.samples = 400000; /* survival to sqrt(S (1 - S) / N) <= 7.9e-4 */
    const double out[1] = {2.0 * T};
    o.output = out;
    o.n_output = 1;
    o.reliability = 1;
    o.rate_window = 2.0 * T;
    o.absorb = (gp_absorb){1, 1, -1.0};
    o.record_dt = T / FREE_M;
    o.absorb_discrete = 1;
    gp_result d, c;
    gp_error err;
    if (gp_mc_run(&o, NULL, &d, NULL, &err) != GP_OK) {
        fprintf(stderr, "mc: %s\n", err.message);
        CHECK(0);
        return;
    }
    o.absorb_discrete = 0;
    CHECK(gp_mc_run(&o, NULL, &c, NULL, &err) == GP_OK);
    CHECK(d.n_survival == 2 * FREE_M + 1 && c.n_survival == d.n_survival);
    /* samples that met the drive flank's stiffness: at most this many re-contacts */
    const double drive = d.frames[0].reliability.rate_recontact * o.rate_window;
    printf("first passage into x < -1 of the zero-stiffness model (f0 = %g), %ld samples; "
           "fraction of samples that reached x = +1 <= %.2g\n",
           free_model.f0, o.samples, drive);
    CHECK(drive < 1e-3);
    double worst = 0.0, worst_fine = 0.0, absorbed = 0.0;
    int below = 1, mass_ok = 1, checked = 0, order_ok = 1, orders = 0;
    for (int k = 0; k < d.n_survival; k++) {
        const double c1 = S2[k] - S1[k], c2 = S4[k] - S2[k];
        /* observed order where both changes are resolved; first order otherwise */
        double p = 1.0;
        if (fabs(c2) > 1e-6 && c1 / c2 > 1.0)
            p = log2(c1 / c2);
        const double extrapolated = S4[k] + c2 / (pow(2.0, p) - 1.0);
        const double tol = 4.0 * d.survival_se[k] + fabs(c2) + drive;
        if (d.survival[k] > 0.05 && d.survival[k] < 0.95) {
            orders++;
            order_ok &= fabs(c2) > 1e-6 && c1 / c2 > pow(2.0, 0.5) && c1 / c2 < pow(2.0, 2.5);
        }
        if (k % 3 == 0)
            printf("  t = %.3fT: MC %.5f +- %.2g, PI %.5f %.5f %.5f (spacing 0.06, 0.03, 0.015), "
                   "order %.2f, extrapolated %.5f; continuous MC %.5f\n",
                   d.survival_t[k] / T, d.survival[k], d.survival_se[k], S1[k], S2[k], S4[k],
                   p, extrapolated, c.survival[k]);
        CHECK_CLOSE(d.survival[k], extrapolated, tol);
        worst = fmax(worst, fabs(d.survival[k] - extrapolated) / tol);
        worst_fine = fmax(worst_fine, fabs(d.survival[k] - S4[k]) / tol);
        if (d.survival[k] > 0.01 && d.survival[k] < 0.99)
            checked++;
        below &= c.survival[k] <= d.survival[k];
        if (k > 0)
            absorbed += d.first_passage[k] * (d.survival_t[k] - d.survival_t[k - 1]);
        mass_ok &= fabs(d.survival[k] + absorbed - 1.0) < 1e-3;
    }
    printf("  largest |MC - PI extrapolated| / tolerance %.2f (finest grid alone %.2f) over %d "
           "records with 0.01 < S < 0.99; order in [0.5, 2.5] at %d records: %s; continuous <= "
           "discrete: %s\n",
           worst, worst_fine, checked, orders, order_ok ? "yes" : "NO", below ? "yes" : "NO");
    CHECK(checked >= 6);
    CHECK(orders >= 2 && order_ok);
    CHECK(below);
    CHECK(mass_ok);
    gp_result_free(&d);
    gp_result_free(&c);
}

/* Absorption seen inside the steps: the stationary linear oscillator of (a) with x > 1
 * absorbing. At the start the samples already in the region are absorbed, survival[0] =
 * 1 - Phi(-1 / sigma_x) exactly in expectation; its excursions above 1 are short, so the
 * absorption checked after every step (continuous) takes strictly more samples by the end
 * than the one checked every T/12 only, and never fewer. */
static void test_continuous_absorption(void) {
    const double sx2 = D_lin / (4.0 * zeta), T = two_pi;
    gp_mc_opts o;
    gp_mc_opts_default(&o);
    o.model = (gp_model){.type = GP_MODEL_SMOOTH, .zeta = zeta, .omega = 1.0, .a1 = 1.0};
    o.D = D_lin;
    o.var[0] = o.var[1] = sx2;
    o.samples = 1L << 15;
    o.dt = T / 240.0;
    const double out[1] = {T};
    o.output = out;
    o.n_output = 1;
    o.display = (gp_display){30, 30, -3.0, 3.0, -3.0, 3.0};
    o.absorb = (gp_absorb){1, 0, 1.0};
    o.record_dt = T / 12.0;
    o.absorb_discrete = 1;
    gp_result d, c;
    gp_error err;
    CHECK(gp_mc_run(&o, NULL, &d, NULL, &err) == GP_OK);
    o.absorb_discrete = 0;
    CHECK(gp_mc_run(&o, NULL, &c, NULL, &err) == GP_OK);
    CHECK(d.n_survival == 13 && c.n_survival == 13);
    const double S0 = 1.0 - Phi(-1.0 / sqrt(sx2));
    CHECK_CLOSE(c.survival[0], S0, 4.0 * c.survival_se[0]);
    CHECK(c.survival[0] == d.survival[0]);
    int never_more = 1;
    for (int k = 0; k < c.n_survival; k++)
        never_more &= c.survival[k] <= d.survival[k];
    CHECK(never_more);
    const int last = c.n_survival - 1;
    printf("absorbing x > 1 from the stationary oscillator: S(0) %.5f +- %.2g (exact %.5f), "
           "S(T) checked every step %.5f, every T/12 %.5f\n",
           c.survival[0], c.survival_se[0], S0, c.survival[last], d.survival[last]);
    CHECK(c.survival[last] < d.survival[last] - 4.0 * c.survival_se[last]);
    gp_result_free(&d);
    gp_result_free(&c);
}

int main(void) {
    test_linear_oscillator();
    test_paths_unchanged("C3-like piecewise", c3_like);
    test_paths_unchanged("C4 rattle", c4_like);
    test_continuous_absorption();
    test_pi_c3();
    test_first_passage();
    return gp_test_finish("test_reliability_mc");
}
