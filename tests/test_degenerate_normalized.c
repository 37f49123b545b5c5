/* The normalised form of the degenerate transition (MODELS.md §3.3;
 * src/pi/source/degenerate_normalized.c): each source point's q sums to 1 over the grid pattern,
 * so one step changes the mass only by what leaves the box.
 *
 * 1. Free flight (f1 = 0: the step map is affine, mu1 = y1 + phi y2 + b1,
 *    mu2 = e y2 + b2, e = e^{-alpha dt}, phi = (1 - e)/alpha), a Gaussian well inside the
 *    box, noise sd sqrt(D dt) = 0.02 below the v spacing 0.033 (as in C4): the mass after a
 *    step equals the mass before to 1e-11, while the literal scheme's differs by more than
 *    1e-3. The weak form reproduces x (k >= 2) and x^2 (k >= 3) at the targets and its rules
 *    integrate l_a mu1^2 exactly, so mean_x and var_x after the step are the affine images of
 *    the grid density's moments: mean_x0 + phi mean_v0 + b1 and
 *    var_x0 + 2 phi cov0 + phi^2 var_v0, to the flow's tolerance (1e-9 asserted).
 * 2. Exit through the v edge (free flight, noise sd 0.2 resolved by the v cells, k = 3,
 *    q kept to 9 sd): the mass change equals the exiting mass computed independently with
 *    the exact normal distribution function at the closed-form mu2 of each source line,
 *    within the composite Gauss–Legendre error bound for a Gaussian
 *    (L h^{2k} (k!)^4 / ((2k+1) ((2k)!)^3) max|f^{(2k)}|, for the in-box and the whole sums).
 * 3. Impacts and sticking (restitution 0.2, step T/10, a Gaussian pushed against the wall
 *    x = 1 while the force points into it): start points carrying more than 5 % of the mass
 *    end the step stuck; the normalised step keeps the mass to 1e-9 and the points nearest
 *    the wall hold at least the stuck mass, the literal one loses more than 1e-3. Its
 *    operator is the same bit for bit on 1 and 2 threads.
 * 4. C4 (examples/c4.ini) on 20 x 30 cells for 10T through the engine: the result is
 *    recorded as normalised, the density stays finite, and the mass in box after every step
 *    lies in [0.9, m0 + 1e-9], m0 the grid mass of the initial Gaussian. Why: the box in x is
 *    the whole gap and every start point's step ends in it (impacts reverse the velocity at
 *    the walls, sticking mass is put on the wall-adjacent points), so only |v| > 1.5 can
 *    take mass out, and the columns' masses are 1 apart from that exit. The upper bound
 *    holds up to the signed Lagrange weights within a source cell (column masses above 1
 *    only on the two outermost v lines, where the density is ~1e-12); the lower bound is
 *    loose (the measured loss is ~1e-5). The literal scheme leaves the bound after one step.
 * 5. First impact on a wall (gp_source_step.absorb_wall; wall +1 with f0 = 0.1, and its
 *    mirror image on -1, k = 2 and 3, a long step dt = 0.5): in free flight v' = e^{-alpha t}
 *    (f0 - alpha v) > 0 for v < f0 / alpha = 2, x is convex and its largest value over the
 *    step is at an end, so the start points that impact the wall are those whose free end
 *    state lies beyond it, y1 > 1 - phi v - b1 on each source line. The mass the wall takes from one
 *    normalised step equals the integral of the grid interpolant over that set (4-point
 *    Gauss–Legendre on each cell's part: exact for the interpolant), to 1e-10 (the boundary
 *    is bisected to 1e-12 of the box; measured 5e-14); the step without the wall keeps the
 *    mass to 1e-11 (as in 1). The literal form with the wall equals the sum over the
 *    free-flight roots alone, x1 - phi v - b1, to 1e-7 of its largest value (measured 2e-12),
 *    while the wall changed it by more than 10 % of that value. */
#include "pi/source/source_scheme.h"
#include "reference_cases.h"
#include "degenerate_step.h"
#include "testutil.h"

#include "gearpi/grid.h"
#include "gearpi/model.h"
#include "gearpi/pi.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const double PI = 3.14159265358979323846;

/* p on the grid: independent Gaussians (mean mx, mv; sd sx, sv; correlation rho). */
static double *gaussian_on_grid(const gp_grid *g, double mx, double mv, double sx, double sv,
                                double rho) {
    double *p = malloc((size_t)g->n * sizeof *p);
    double det = 1 - rho * rho;
    for (int iv = 0; iv < g->nv; iv++)
        for (int ix = 0; ix < g->nx; ix++) {
            double a = (g->x[ix] - mx) / sx, b = (g->v[iv] - mv) / sv;
            p[gp_grid_index(g, ix, iv)] = exp(-0.5 * (a * a - 2 * rho * a * b + b * b) / det) /
                                           (2 * PI * sx * sv * sqrt(det));
        }
    return p;
}

/* One step of the degenerate operator (normalised or literal); p1 malloc'ed, NULL on error. */
static double *step_wall(const gp_model *m, double D, double t0, double dt, double truncation,
                         const gp_grid *g, const double *p0, int normalize, int threads,
                         int absorb_wall) {
    gp_flow_opts fo;
    gp_flow_opts_default(&fo);
    gp_source_step s = {.model = m, .D = D, .grid = g, .t0 = t0, .dt = dt,
                        .truncation = truncation, .flow = &fo, .normalize = normalize,
                        .absorb_wall = absorb_wall};
    return gp_test_degenerate_apply(&s, threads, p0);
}

static double *step_threads(const gp_model *m, double D, double t0, double dt, double truncation,
                            const gp_grid *g, const double *p0, int normalize, int threads) {
    return step_wall(m, D, t0, dt, truncation, g, p0, normalize, threads, 0);
}

static double *step(const gp_model *m, double D, double t0, double dt, double truncation,
                    const gp_grid *g, const double *p0, int normalize) {
    return step_threads(m, D, t0, dt, truncation, g, p0, normalize, 0);
}

/* ---- 1. free flight: mass and x moments ---- */

static void free_flight(int k) {
    const double alpha = 0.05, f0 = 0.1, dt = 2 * PI / 50, t0 = 0.3, sigma = 0.02;
    const double D = sigma * sigma / dt;
    gp_model m = gp_test_rattle_model(alpha, f0, 0.0, 0.9);
    gp_grid g;
    gp_error err;
    CHECK(gp_grid_create(&g, -1.0, 1.0, 20, -1.6, 1.6, 32 * 3 / k, k, &err) == GP_OK);
    double *p0 = gaussian_on_grid(&g, 0.0, 0.2, 0.1, 0.2, 0.3);
    double *p1 = step(&m, D, t0, dt, 8.0, &g, p0, 1), *p1_lit = step(&m, D, t0, dt, 8.0, &g, p0, 0);
    if (!p1 || !p1_lit) {
        free(p0);
        free(p1);
        free(p1_lit);
        gp_grid_free(&g);
        return;
    }
    double e = exp(-alpha * dt), phi = (1 - e) / alpha, b1 = f0 * (dt - phi) / alpha;
    double m0, mean0[2], cov0[3], m1, mean1[2], cov1[3], ml, meanl[2], covl[3];
    gp_grid_moments(&g, p0, &m0, mean0, cov0);
    gp_grid_moments(&g, p1, &m1, mean1, cov1);
    gp_grid_moments(&g, p1_lit, &ml, meanl, covl);
    double mean_x = mean0[0] + phi * mean0[1] + b1;
    double var_x = cov0[0] + 2 * phi * cov0[1] + phi * phi * cov0[2];
    printf("  free flight k = %d: mass %.15f -> %.15f (literal %.6f); mean_x %.12f (affine image "
           "%.12f), var_x %.12f (%.12f)\n",
           k, m0, m1, ml, mean1[0], mean_x, cov1[0], var_x);
    CHECK_CLOSE(m1, m0, 1e-11);
    CHECK(fabs(ml - m0) > 1e-3); /* the literal scheme does not conserve it on this grid */
    CHECK_CLOSE(mean1[0], mean_x, 1e-9);
    if (k >= 3)
        CHECK_CLOSE(cov1[0], var_x, 1e-9);
    free(p0);
    free(p1);
    free(p1_lit);
    gp_grid_free(&g);
}

/* ---- 2. exit through the v edge ---- */

static double normal_cdf(double z) { return 0.5 * erfc(-z / sqrt(2.0)); }

/* max over z of |He_n(z)| e^{-z^2/2} (probabilists' Hermite), by a fine scan (+0.01 %). */
static double hermite_function_max(int n) {
    double best = 0;
    for (int i = 0; i <= 200000; i++) {
        double z = -12 + 24.0 * i / 200000, h0 = 1, h1 = z;
        for (int j = 1; j < n; j++) {
            double h2 = z * h1 - j * h0;
            h0 = h1;
            h1 = h2;
        }
        best = fmax(best, fabs(n == 0 ? 1 : h1) * exp(-0.5 * z * z));
    }
    return best * 1.0001;
}

static void v_exit(void) {
    const int k = 3;
    const double alpha = 0.05, f0 = 0.1, dt = 2 * PI / 50, t0 = 0.3, sigma = 0.2, r = 9.0;
    const double D = sigma * sigma / dt;
    gp_model m = gp_test_rattle_model(alpha, f0, 0.0, 0.9);
    gp_grid g;
    gp_error err;
    CHECK(gp_grid_create(&g, -1.0, 1.0, 10, -1.0, 1.0, 20, k, &err) == GP_OK);
    double *p0 = gaussian_on_grid(&g, 0.0, 0.6, 0.1, 0.1, 0.0);
    double *p1 = step(&m, D, t0, dt, r, &g, p0, 1);
    if (!p1) {
        free(p0);
        gp_grid_free(&g);
        return;
    }
    double e = exp(-alpha * dt), b2 = f0 * (1 - e) / alpha;
    /* composite k-point Gauss–Legendre error for N(mu, sigma^2) over length L, cells hv */
    double fact = 1, fact2 = 1;
    for (int i = 2; i <= k; i++)
        fact *= i;
    for (int i = 2; i <= 2 * k; i++)
        fact2 *= i;
    double ck = pow(fact, 4) / ((2 * k + 1) * pow(fact2, 3));
    double f2k = hermite_function_max(2 * k) / (pow(sigma, 2 * k + 1) * sqrt(2 * PI));
    double e_whole = (2 * r * sigma + 2 * g.hv) * pow(g.hv, 2 * k) * ck * f2k;
    double e_box = (g.v_hi - g.v_lo) * pow(g.hv, 2 * k) * ck * f2k;
    double tail = erfc(r / sqrt(2.0)); /* mass beyond the truncation radius: dropped */
    double m0 = gp_grid_integrate(&g, p0), m1 = gp_grid_integrate(&g, p1);
    double exit = 0, bound = 0;
    for (int iv = 0; iv < g.nv; iv++) {
        double line = 0;
        for (int ix = 0; ix < g.nx; ix++)
            line += g.w[gp_grid_index(&g, ix, iv)] * p0[gp_grid_index(&g, ix, iv)];
        double mu2 = e * g.v[iv] + b2;
        double kept = normal_cdf((g.v_hi - mu2) / sigma) - normal_cdf((g.v_lo - mu2) / sigma);
        exit += line * (1 - kept);
        bound += fabs(line) * ((e_box + e_whole + 2 * tail) / (1 - e_whole - tail));
    }
    printf("  v exit: mass %.12f -> %.12f, change %.6e, exiting mass %.6e (bound on the "
           "difference %.1e)\n",
           m0, m1, m0 - m1, exit, bound);
    CHECK(exit > 0.01);              /* the case does send mass out */
    CHECK(bound < 1e-3 * exit);      /* and the comparison is sharp */
    CHECK_CLOSE(m0 - m1, exit, bound);
    free(p0);
    free(p1);
    gp_grid_free(&g);
}

/* ---- 3. impacts and sticking ---- */

static void sticking(void) {
    const double D = 0.05, dt = 2 * PI / 10, t0 = 1.0;
    gp_model m = gp_test_rattle_model(0.05, 0.1, 0.3, 0.2);
    gp_grid g;
    gp_error err;
    CHECK(gp_grid_create(&g, -1.0, 1.0, 40, -1.5, 1.5, 60, 2, &err) == GP_OK);
    double *p0 = gaussian_on_grid(&g, 0.93, 0.05, 0.03, 0.08, 0.0);
    /* mass of the start points whose step ends stuck (grid quadrature) */
    gp_flow_opts fo;
    gp_flow_opts_default(&fo);
    double m0 = 0, stuck = 0;
    int failures = 0;
    for (int iv = 0; iv < g.nv; iv++)
        for (int ix = 0; ix < g.nx; ix++) {
            int i = gp_grid_index(&g, ix, iv);
            double mass = g.w[i] * p0[i];
            m0 += mass;
            if (mass < 1e-14)
                continue;
            gp_state s = {g.x[ix], g.v[iv], GP_FREE};
            if (gp_model_flow(&m, &fo, t0, t0 + dt, &s, NULL, &err) != GP_OK)
                failures++;
            if (s.stuck)
                stuck += mass;
        }
    double *p1 = step(&m, D, t0, dt, 6.0, &g, p0, 1), *p1_lit = step(&m, D, t0, dt, 6.0, &g, p0, 0);
    if (p1 && p1_lit) {
        double m1 = gp_grid_integrate(&g, p1), ml = gp_grid_integrate(&g, p1_lit);
        printf("  sticking: %.1f %% of the mass sticks; mass %.12f -> %.12f (literal %.6f)\n",
               100 * stuck / m0, m0, m1, ml);
        CHECK(failures == 0);
        CHECK(stuck > 0.05 * m0);
        CHECK_CLOSE(m1, m0, 1e-9);
        CHECK(fabs(ml - m0) > 1e-3);
        double wall = 0; /* mass on the points nearest the wall x = 1 */
        for (int iv = 0; iv < g.nv; iv++)
            wall += g.w[gp_grid_index(&g, g.nx - 1, iv)] * p1[gp_grid_index(&g, g.nx - 1, iv)];
        printf("  sticking: mass on the points nearest the wall %.6f (stuck %.6f)\n", wall, stuck);
        CHECK(wall >= stuck);
        /* the same operator on 1 and 2 threads, bit for bit */
        double *a = step_threads(&m, D, t0, dt, 6.0, &g, p0, 1, 1);
        double *b = step_threads(&m, D, t0, dt, 6.0, &g, p0, 1, 2);
        CHECK(a && b && memcmp(a, b, (size_t)g.n * sizeof *a) == 0);
        free(a);
        free(b);
    }
    free(p0);
    free(p1);
    free(p1_lit);
    gp_grid_free(&g);
}

/* ---- 4. C4 on a coarse grid through the engine ---- */

static void c4_coarse(void) {
    gp_pi_problem pb;
    memset(&pb, 0, sizeof pb);
    pb.model = gp_test_rattle_model(0.05, 0.1, 0.3, 0.9);
    pb.D = 0.005;
    pb.x_lo = -1, pb.x_hi = 1, pb.v_lo = -1.5, pb.v_hi = 1.5;
    pb.cells_x = 20, pb.cells_v = 30, pb.points = 2;
    pb.mean_x = 0, pb.mean_v = 0.5, pb.var_x = 0.01, pb.var_v = 0.01;
    for (int normalize = 1; normalize >= 0; normalize--) {
        gp_pi_opts o;
        gp_pi_opts_default(&o);
        strcpy(o.scheme, "degenerate");
        o.dt = 2 * PI / 100;
        o.normalize = normalize ? -1 : 0; /* the default must be the normalised form */
        gp_pi *pi = NULL;
        gp_error err;
        gp_status st = gp_pi_create(&pi, &pb, &o, 0.0, &err);
        CHECK(st == GP_OK);
        if (st != GP_OK) {
            fprintf(stderr, "  %s\n", err.message);
            return;
        }
        double mass, mean[2], cov[3], reg[3], m0, lo = INFINITY, hi = -INFINITY;
        gp_pi_moments(pi, &m0, mean, cov, reg);
        long steps = normalize ? 1000 : 1; /* 10T; the literal form fails at once */
        for (long n = 0; n < steps && st == GP_OK; n++) {
            st = gp_pi_step(pi, &err);
            gp_pi_moments(pi, &mass, mean, cov, reg);
            lo = fmin(lo, mass);
            hi = fmax(hi, mass);
        }
        gp_pi_stats ps;
        gp_pi_get_stats(pi, &ps);
        if (normalize) {
            printf("  C4 20 x 30 cells, 10T: initial grid mass %.12f, mass in [%.12f, %.12f], "
                   "at 10T mean (%.4f, %.4f), cov (%.4f, %.4f, %.4f)\n",
                   m0, lo, hi, mean[0], mean[1], cov[0], cov[1], cov[2]);
            CHECK(st == GP_OK);
            CHECK(ps.normalized == 1);
            CHECK(lo >= 0.9);
            CHECK(hi <= m0 + 1e-9);
            CHECK(isfinite(cov[0]) && isfinite(cov[2]));
        } else {
            printf("  C4 20 x 30 cells, literal: mass %.6f after one step\n", mass);
            CHECK(ps.normalized == 0);
            CHECK(!(mass >= 0.9 && mass <= m0 + 1e-9)); /* the bound can fail */
        }
        gp_pi_free(pi);
    }
}

/* ---- 5. first impact on a wall ---- */

/* wall = +1 (f0 = 0.1, the density near x = 1 moving up) or -1 (the mirror image). */
static void first_impact(int wall, int k) {
    const double alpha = 0.05, f0 = 0.1 * wall, dt = 0.5, t0 = 0.3, sigma = 0.05;
    const double D = sigma * sigma / dt;
    gp_model m = gp_test_rattle_model(alpha, f0, 0.0, 0.9);
    gp_grid g;
    gp_error err;
    CHECK(gp_grid_create(&g, -1.0, 1.0, 16, -1.5, 1.5, 30, k, &err) == GP_OK);
    double *p0 = gaussian_on_grid(&g, 0.6 * wall, 0.3 * wall, 0.2, 0.15, 0.0);
    double *kept = step_wall(&m, D, t0, dt, 8.0, &g, p0, 1, 0, 0);
    double *survivors = step_wall(&m, D, t0, dt, 8.0, &g, p0, 1, 0, wall);
    /* the start points that impact the wall: in free flight wall * x is convex (the force
     * points towards the wall, |v| < |f0| / alpha), so they are those whose free end state
     * lies beyond it, wall * (y1 + phi v + b1) > 1 */
    double e = exp(-alpha * dt), phi = (1 - e) / alpha, b1 = f0 * (dt - phi) / alpha;
    double gl_x[4], gl_w[4], expected = 0.0;
    CHECK(gp_gauss_legendre(4, gl_x, gl_w, &err) == GP_OK);
    for (int iv = 0; iv < g.nv; iv++) {
        double v = g.v[iv], cut = wall * (1.0 - wall * (phi * v + b1)); /* y1 = cut */
        double lo = wall > 0 ? fmax(cut, g.x_lo) : g.x_lo, hi = wall > 0 ? g.x_hi : fmin(cut, g.x_hi);
        for (int c = 0; c < g.cells_x; c++) { /* the interpolant on each cell's part */
            double a = fmax(lo, g.x_lo + c * g.hx), b = fmin(hi, g.x_lo + (c + 1) * g.hx);
            for (int q = 0; q < 4 && b > a; q++)
                expected += g.wv[iv] * 0.5 * (b - a) * gl_w[q] *
                            gp_grid_interpolate(&g, p0, 0.5 * (a + b) + 0.5 * (b - a) * gl_x[q], v);
        }
    }
    if (kept && survivors) {
        double m0, m1, m2, mean[2], cov[3];
        gp_grid_moments(&g, p0, &m0, mean, cov);
        gp_grid_moments(&g, kept, &m1, mean, cov);
        gp_grid_moments(&g, survivors, &m2, mean, cov);
        printf("  first impact on %+d, k = %d: mass %.12f, after a step %.12f, survivors %.12f: "
               "absorbed %.12f, the impacting start points hold %.12f (difference %.2g)\n",
               wall, k, m0, m1, m2, m1 - m2, expected, m1 - m2 - expected);
        CHECK(expected > 0.05); /* a real test: a good part impacts */
        CHECK_CLOSE(m1, m0, 1e-11);
        CHECK_CLOSE(m1 - m2, expected, 1e-10);
    }
    /* The literal form: with the wall only the free-flight root y1 = x1 - phi v - b1 of each
     * source line is left (every other root is a start point that impacts), so
     * p1(x1, x2) = sum_iv wv N(x2; e v + b2, sigma^2) p(y1, v), in the box */
    double *lit = step_wall(&m, D, t0, dt, 8.0, &g, p0, 0, 0, 0);
    double *lit_wall = step_wall(&m, D, t0, dt, 8.0, &g, p0, 0, 0, wall);
    if (lit && lit_wall) {
        double b2 = f0 * (1 - e) / alpha, worst = 0.0, changed = 0.0, top = 0.0;
        for (int jv = 0; jv < g.nv; jv++)
            for (int ix = 0; ix < g.nx; ix++) {
                double sum = 0.0;
                for (int iv = 0; iv < g.nv; iv++) {
                    double y1 = g.x[ix] - phi * g.v[iv] - b1, u = (g.v[jv] - e * g.v[iv] - b2) / sigma;
                    if (y1 >= g.x_lo && y1 <= g.x_hi && fabs(u) <= 8.0)
                        sum += g.wv[iv] * exp(-0.5 * u * u) / (sqrt(2 * PI) * sigma) *
                               gp_grid_interpolate(&g, p0, y1, g.v[iv]);
                }
                int i = gp_grid_index(&g, ix, jv);
                worst = fmax(worst, fabs(lit_wall[i] - sum));
                changed = fmax(changed, fabs(lit[i] - lit_wall[i]));
                top = fmax(top, fabs(sum));
            }
        printf("  literal form: largest |p1 - free-flight sum| %.2g (largest value %.3g), the "
               "wall changed p1 by up to %.3g\n",
               worst, top, changed);
        CHECK(changed > 0.1 * top); /* the impacting roots carried a real part */
        /* the roots to 1e-9 of the box width (Newton), times |dp/dx| <= 3 top (sd 0.2 in x):
         * below 1e-8 top */
        CHECK(worst <= 1e-7 * top);
    }
    free(lit);
    free(lit_wall);
    free(p0);
    free(kept);
    free(survivors);
    gp_grid_free(&g);
}

int main(void) {
    free_flight(2);
    free_flight(3);
    v_exit();
    sticking();
    c4_coarse();
    first_impact(1, 2);
    first_impact(-1, 3);
    return gp_test_finish("test_degenerate_normalized");
}
