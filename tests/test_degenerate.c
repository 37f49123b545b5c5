/* Degenerate transition of the rattle model (MODELS.md §3.3) as a step operator.
 *
 * 1. Free flight (f1 = 0): the step map is affine,
 *        mu1 = y1 + phi y2 + b1,  mu2 = e^{-alpha dt} y2 + b2,  phi = (1 - e^{-alpha dt})/alpha,
 *    so one step applied to a Gaussian p0 must give the exact pushed-forward density
 *    N(A m + b, A S A^T + diag(0, D dt)). Targets with |x1| <= 0.75 are compared: no start
 *    point that meets a wall within the step can reach them (nearer the walls the true map
 *    has impacts, the affine one not). The operator differs from the exact density by
 *    (i) the interpolation of p0 at the off-grid start points y1* = x1 - phi y2 - b1 (per-cell
 *        Lagrange of degree k-1: |p - Pi p| <= max|d^k p/dy1^k| / k! * max_cell |prod (y - y_a)|)
 *    (ii) the Gauss–Legendre quadrature over y2.
 *    The test computes, with the roots in closed form (independent of the scheme), the
 *    semi-discrete value: the same y2 quadrature with the exact p0 at the roots. Checks:
 *    - operator = semi-discrete value with p0 interpolated by gp_grid_interpolate at the
 *      roots, within 1e-5 of the peak (the scheme's slope comes from central differences of
 *      a flow with local tolerance 1e-10 over a step 2e-5: ~5e-6; its roots to 2e-9);
 *    - |operator - semi-discrete| <= B(X) = sum_iv wv N(x2; mu2, D dt) C_k h^k M_k(iv),
 *      C_k h^k the node polynomial's maximum over a cell divided by k!, M_k(iv) a bound of
 *      |d^k p0/dy1^k| on line iv (Hermite-function maximum of the Gaussian): the
 *      interpolation-order tolerance, at two cell sizes, for k = 2 (the source's) and 3.
 *      (The worst error is not a clean multiple of h^k: it depends on where the start points
 *      fall in their cells, and errors of neighbouring lines partly cancel; measured ratios
 *      between grids halving h were 4.2, 22, 4.1, 1.8 for k = 2 — so the bound, not a ratio,
 *      is what is asserted.)
 *    - |semi-discrete - exact| (the quadrature error) below 2 % of the bound, so that
 *      |operator - exact| <= B + quadrature error holds against the exact density.
 * 2. Impacts (f1 = 0.3, restitution 0.9, a Gaussian driven into the wall, 40 % of its start
 *    points impact within the step): the map folds near the wall and each target there has two
 *    start points. (b) is also run with the normalised form (degenerate_normalized.c; its
 *    mass conservation is tested in test_degenerate_normalized.c). (a) On the lines carrying mass, the operator must equal a brute-force line
 *    integral (map scanned at 2000 points per line, every sign change bisected, slope by
 *    central differences with tight flow tolerances), within 1e-4 of the peak.
 *    (b) Mass, mean and covariance after the step must match the moments of the pushed-
 *    forward density computed with no root finding at all: composite Gauss–Legendre nodes of
 *    p0 mapped by gp_model_flow, plus the noise variance D dt. */
#include "pi/source/source_scheme.h"
#include "pi/source/transition.h"
#include "reference_cases.h"
#include "degenerate_step.h"
#include "testutil.h"

#include "gearpi/grid.h"
#include "gearpi/model.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const double PI = 3.14159265358979323846;

typedef struct gauss2d {
    double m[2], S[3]; /* mean, covariance (xx, xv, vv) */
} gauss2d;

static double gauss2d_pdf(const gauss2d *g, double x, double v) {
    double a = g->S[0], b = g->S[1], c = g->S[2], det = a * c - b * b;
    double dx = x - g->m[0], dv = v - g->m[1];
    double q = (c * dx * dx - 2 * b * dx * dv + a * dv * dv) / det;
    return exp(-0.5 * q) / (2 * PI * sqrt(det));
}

static double normal_pdf(double u, double var) {
    return exp(-0.5 * u * u / var) / sqrt(2 * PI * var);
}

/* max over z of |He_k(z)| e^{-z^2/2} (probabilists' Hermite polynomials), by a fine scan. */
static double hermite_function_max(int k) {
    double best = 0;
    for (int i = 0; i <= 200000; i++) {
        double z = -10 + 20.0 * i / 200000, h0 = 1, h1 = z;
        for (int n = 1; n < k; n++) {
            double h2 = z * h1 - n * h0;
            h0 = h1;
            h1 = h2;
        }
        double hk = k == 0 ? 1 : h1;
        double f = fabs(hk) * exp(-0.5 * z * z);
        if (f > best)
            best = f;
    }
    return best * 1.0001; /* the scan's grid error is far below this margin */
}

/* max over a cell of width 1 of |prod_a (y - y_a)| / k! with the k Gauss nodes. */
static double node_polynomial_max(const gp_grid *g) {
    double best = 0, fact = 1;
    for (int a = 2; a <= g->k; a++)
        fact *= a;
    for (int i = 0; i <= 100000; i++) {
        double xi = -1 + 2.0 * i / 100000, p = 1;
        for (int a = 0; a < g->k; a++)
            p *= 0.5 * (xi - g->node[a]); /* (y - y_a) / h */
        if (fabs(p) > best)
            best = fabs(p);
    }
    return best * 1.0001 / fact;
}

/* One step of the operator from the grid values of p0. Returns p1 (malloc'ed) or NULL. */
static double *apply_step(const gp_model *m, double D, double t0, double dt, const gp_grid *g,
                          const double *p0, int normalize) {
    gp_flow_opts fo;
    gp_flow_opts_default(&fo);
    gp_source_step step = {.model = m, .D = D, .grid = g, .t0 = t0, .dt = dt, .truncation = 8.0,
                           .flow = &fo, .normalize = normalize};
    return gp_test_degenerate_apply(&step, 0, p0);
}

typedef struct free_errors {
    double op_vs_semi;   /* max |operator - semi-discrete| */
    double op_vs_semi_interp; /* the same with p0 interpolated from the grid at the roots */
    double bound_ratio;  /* max |operator - semi-discrete| / B */
    double quad;         /* max |semi-discrete - exact| */
    double bound_max;    /* max B */
    double op_vs_exact_excess; /* max (|operator - exact| - B - quad), <= 0 expected */
    double peak;         /* max exact density */
} free_errors;

static free_errors free_flight_case(int cells_x, int k) {
    free_errors r = {0, 0, 0, 0, 0, -1e300, 0};
    const double alpha = 0.05, f0 = 0.1, D = 0.4, dt = 2 * PI / 50, t0 = 0.3;
    gp_model m = gp_test_rattle_model(alpha, f0, 0.0, 0.9);
    gp_grid g;
    gp_error err;
    CHECK(gp_grid_create(&g, -1.0, 1.0, cells_x, -1.6, 1.6, 32, k, &err) == GP_OK);
    gauss2d p0 = {{0.05, 0.2}, {0.12 * 0.12, 0.3 * 0.12 * 0.25, 0.25 * 0.25}};
    double *p = malloc((size_t)g.n * sizeof *p);
    for (int iv = 0; iv < g.nv; iv++)
        for (int ix = 0; ix < g.nx; ix++)
            p[gp_grid_index(&g, ix, iv)] = gauss2d_pdf(&p0, g.x[ix], g.v[iv]);
    double *p1 = apply_step(&m, D, t0, dt, &g, p, 0);
    if (!p1) {
        free(p);
        gp_grid_free(&g);
        return r;
    }
    /* the affine map and the exact pushed-forward Gaussian */
    double e = exp(-alpha * dt), phi = (1 - e) / alpha;
    double b1 = f0 * (dt - phi) / alpha, b2 = f0 * phi;
    gauss2d p1x;
    p1x.m[0] = p0.m[0] + phi * p0.m[1] + b1;
    p1x.m[1] = e * p0.m[1] + b2;
    p1x.S[0] = p0.S[0] + 2 * phi * p0.S[1] + phi * phi * p0.S[2];
    p1x.S[1] = e * (p0.S[1] + phi * p0.S[2]);
    p1x.S[2] = e * e * p0.S[2] + D * dt;
    /* p0 along a line y2 = v: p_v(v) N(y1; m_c(v), s_c^2) */
    double rho2 = p0.S[1] * p0.S[1] / (p0.S[0] * p0.S[2]);
    double s_c = sqrt(p0.S[0] * (1 - rho2));
    double Ck = node_polynomial_max(&g) * pow(g.hx, k), Hk = hermite_function_max(k);
    for (int jv = 0; jv < g.nv; jv++)
        for (int ix = 0; ix < g.nx; ix++) {
            double x1 = g.x[ix], x2 = g.v[jv];
            /* A start point that meets a wall within the step ends within s |v|max dt
             * (< 0.19 here) of it: targets with |x1| <= 0.75 receive only free flights. */
            if (fabs(x1) > 0.75)
                continue;
            double semi = 0, semi_interp = 0, bound = 0;
            for (int iv = 0; iv < g.nv; iv++) {
                double y2 = g.v[iv], y1 = x1 - phi * y2 - b1;
                if (y1 < g.x_lo || y1 > g.x_hi)
                    continue;
                double wq = g.wv[iv] * normal_pdf(x2 - (e * y2 + b2), D * dt); /* |J| = 1 */
                double p_line = normal_pdf(y2 - p0.m[1], p0.S[2]) / (sqrt(2 * PI) * s_c);
                semi += wq * gauss2d_pdf(&p0, y1, y2);
                semi_interp += wq * gp_grid_interpolate(&g, p, y1, y2);
                bound += wq * Ck * Hk * p_line / pow(s_c, k);
            }
            double got = p1[gp_grid_index(&g, ix, jv)], exact = gauss2d_pdf(&p1x, x1, x2);
            double d_semi = fabs(got - semi);
            r.op_vs_semi = fmax(r.op_vs_semi, d_semi);
            r.op_vs_semi_interp = fmax(r.op_vs_semi_interp, fabs(got - semi_interp));
            if (bound > 0)
                r.bound_ratio = fmax(r.bound_ratio, d_semi / bound);
            else
                r.bound_ratio = fmax(r.bound_ratio, d_semi > 0 ? 1e300 : 0);
            double q = fabs(semi - exact);
            r.quad = fmax(r.quad, q);
            r.bound_max = fmax(r.bound_max, bound);
            r.op_vs_exact_excess = fmax(r.op_vs_exact_excess, fabs(got - exact) - bound - q);
            r.peak = fmax(r.peak, exact);
        }
    free(p);
    free(p1);
    gp_grid_free(&g);
    return r;
}

/* ---- 2. impacts ---- */

typedef struct impact_setup {
    gp_model m;
    double D, t0, dt;
    gauss2d p0;
    gp_grid g;
} impact_setup;

/* The deterministic step from (y1, y2); counts failures in *failures. */
static void flow_to(const impact_setup *c, const gp_flow_opts *fo, double y1, double y2,
                    double mu[2], int *failures) {
    gp_state st = {y1, y2, GP_FREE};
    gp_error err;
    if (gp_model_flow(&c->m, fo, c->t0, c->t0 + c->dt, &st, NULL, &err) != GP_OK)
        (*failures)++;
    mu[0] = st.x;
    mu[1] = st.v;
}

/* Brute force on one line y2: the map sampled every (hi - lo) / n_scan, each sign change of
 * mu1 - x1 refined by bisection, the slope by central differences (tight flow tolerance).
 * Returns sum over roots of N(x2; mu2, D dt) p0_interp(root) / |slope| for each x2 of
 * column ix, added into out[jv] times wv. */
static void brute_force_line(const impact_setup *c, const double *p, int iv, int ix,
                             const double *scan_mu1, double lo, double hi, int n_scan,
                             double *out, int *failures) {
    const gp_grid *g = &c->g;
    gp_flow_opts fo;
    gp_flow_opts_default(&fo);
    fo.rtol = 1e-12;
    fo.atol = 1e-14;
    double x1 = g->x[ix], y2 = g->v[iv], step = (hi - lo) / n_scan;
    for (int i = 0; i < n_scan; i++) {
        double fa = scan_mu1[i] - x1, fb = scan_mu1[i + 1] - x1;
        if (!((fa <= 0 && fb > 0) || (fa >= 0 && fb < 0)))
            continue;
        double a = lo + i * step, b = a + step, mu[2];
        for (int it = 0; it < 60 && b - a > 1e-13; it++) {
            double mid = 0.5 * (a + b);
            flow_to(c, &fo, mid, y2, mu, failures);
            if ((mu[0] - x1 < 0) == (fa < 0))
                a = mid;
            else
                b = mid;
        }
        double r = 0.5 * (a + b), h = 1e-6, mp[2], mm[2];
        flow_to(c, &fo, r, y2, mu, failures);
        flow_to(c, &fo, r + h, y2, mp, failures);
        flow_to(c, &fo, r - h, y2, mm, failures);
        double slope = (mp[0] - mm[0]) / (2 * h);
        double pr = gp_grid_interpolate(g, p, r, y2);
        for (int jv = 0; jv < g->nv; jv++)
            out[jv] += g->wv[iv] * normal_pdf(g->v[jv] - mu[1], c->D * c->dt) * pr / fabs(slope);
    }
}

static void impact_case(int cells_x, int cells_v, int normalize, double out[6], double ref_out[6]) {
    impact_setup c;
    c.m = gp_test_rattle_model(0.05, 0.1, 0.3, 0.9);
    c.D = 0.05;
    c.t0 = 0.7;
    c.dt = 2 * PI / 20;
    gauss2d p0 = {{0.7, 0.9}, {0.04 * 0.04, 0.0, 0.1 * 0.1}};
    c.p0 = p0;
    gp_error err;
    CHECK(gp_grid_create(&c.g, 0.3, 1.0, cells_x, -2.2, 2.2, cells_v, 2, &err) == GP_OK);
    const gp_grid *g = &c.g;
    double *p = malloc((size_t)g->n * sizeof *p);
    for (int iv = 0; iv < g->nv; iv++)
        for (int ix = 0; ix < g->nx; ix++)
            p[gp_grid_index(g, ix, iv)] = gauss2d_pdf(&c.p0, g->x[ix], g->v[iv]);
    double *p1 = apply_step(&c.m, c.D, c.t0, c.dt, g, p, normalize);
    if (!p1) {
        free(p);
        gp_grid_free(&c.g);
        return;
    }
    /* (a) the literal operator against the brute-force line integral, on the lines that
     * carry mass (the normalised form is another discretisation: (b) only) */
    gp_flow_opts fo;
    gp_flow_opts_default(&fo);
    fo.rtol = 1e-12;
    fo.atol = 1e-14;
    const int n_scan = 2000;
    const double lo = g->x_lo + 1e-9, hi = g->x_hi - 1e-9;
    double *scan = malloc((n_scan + 1) * sizeof *scan), *col = malloc((size_t)g->nv * sizeof *col);
    double *brute = calloc((size_t)g->n, sizeof *brute);
    double peak = 0, worst = 0, mu[2];
    int impacted = 0, lines = 0, failures = 0;
    for (int iv = 0; !normalize && iv < g->nv; iv++) {
        if (fabs(g->v[iv] - c.p0.m[1]) > 6 * sqrt(c.p0.S[2]))
            continue; /* p0 < e^{-18} of its peak on this line: no visible contribution */
        lines++;
        for (int i = 0; i <= n_scan; i++) {
            gp_state st = {lo + (hi - lo) * i / n_scan, g->v[iv], GP_FREE};
            gp_flow_record rec;
            if (gp_model_flow(&c.m, &fo, c.t0, c.t0 + c.dt, &st, &rec, &err) != GP_OK)
                failures++;
            scan[i] = st.x;
            impacted += rec.impacts > 0;
        }
        for (int ix = 0; ix < g->nx; ix++) {
            memset(col, 0, (size_t)g->nv * sizeof *col);
            brute_force_line(&c, p, iv, ix, scan, lo, hi, n_scan, col, &failures);
            for (int jv = 0; jv < g->nv; jv++)
                brute[gp_grid_index(g, ix, jv)] += col[jv];
        }
    }
    /* the operator restricted to the same lines: apply it to p cut to those lines */
    double *pcut = malloc((size_t)g->n * sizeof *pcut), *p1cut = NULL;
    for (int iv = 0; iv < g->nv; iv++)
        for (int ix = 0; ix < g->nx; ix++)
            pcut[gp_grid_index(g, ix, iv)] =
                fabs(g->v[iv] - c.p0.m[1]) > 6 * sqrt(c.p0.S[2]) ? 0.0 : p[gp_grid_index(g, ix, iv)];
    if (!normalize) {
        p1cut = apply_step(&c.m, c.D, c.t0, c.dt, g, pcut, 0);
        for (int i = 0; p1cut && i < g->n; i++) {
            peak = fmax(peak, brute[i]);
            worst = fmax(worst, fabs(p1cut[i] - brute[i]));
        }
        printf("  impacts: %d lines, %d of %d scanned start points impact; |op - brute force| = "
               "%.2e of peak %.3f\n",
               lines, impacted, lines * (n_scan + 1), worst, peak);
        CHECK(impacted > lines * (n_scan + 1) / 20); /* the case does exercise impacts */
        CHECK(worst <= 1e-4 * peak);
    }
    /* (b) moments after the step against mapped Gauss–Legendre nodes of p0 (no root finding) */
    enum { PANELS = 60, KQ = 3 };
    double node[KQ], wq[KQ];
    CHECK(gp_gauss_legendre(KQ, node, wq, &err) == GP_OK);
    double sx = sqrt(c.p0.S[0]), sv = sqrt(c.p0.S[2]), s[6] = {0, 0, 0, 0, 0, 0};
    double ax = fmax(c.p0.m[0] - 8 * sx, g->x_lo), bx = fmin(c.p0.m[0] + 8 * sx, g->x_hi);
    double av = c.p0.m[1] - 8 * sv, bv = c.p0.m[1] + 8 * sv;
    gp_flow_opts_default(&fo);
    for (int i = 0; i < PANELS * KQ; i++)
        for (int j = 0; j < PANELS * KQ; j++) {
            double hx = (bx - ax) / PANELS, hv = (bv - av) / PANELS;
            double y1 = ax + hx * (i / KQ + 0.5 * (1 + node[i % KQ]));
            double y2 = av + hv * (j / KQ + 0.5 * (1 + node[j % KQ]));
            double w = 0.25 * hx * hv * wq[i % KQ] * wq[j % KQ] * gauss2d_pdf(&c.p0, y1, y2);
            flow_to(&c, &fo, y1, y2, mu, &failures);
            s[0] += w;
            s[1] += w * mu[0];
            s[2] += w * mu[1];
            s[3] += w * mu[0] * mu[0];
            s[4] += w * mu[0] * mu[1];
            s[5] += w * (mu[1] * mu[1] + c.D * c.dt);
        }
    CHECK(failures == 0); /* every reference flow succeeded */
    double ref[6] = {s[0], s[1] / s[0], s[2] / s[0]}, mass, mean[2], cov[3];
    ref[3] = s[3] / s[0] - ref[1] * ref[1];
    ref[4] = s[4] / s[0] - ref[1] * ref[2];
    ref[5] = s[5] / s[0] - ref[2] * ref[2];
    gp_grid_moments(g, p1, &mass, mean, cov);
    double got[6] = {mass, mean[0], mean[1], cov[0], cov[1], cov[2]};
    memcpy(out, got, sizeof got);
    memcpy(ref_out, ref, sizeof ref);
    printf("  impacts, %s, %d x %d cells: mass %.6f (ref %.6f), mean (%.6f, %.6f) (ref %.6f, %.6f),\n"
           "           cov (%.4e, %.4e, %.4e) (ref %.4e, %.4e, %.4e)\n",
           normalize ? "normalised" : "literal", cells_x, cells_v, mass, ref[0], mean[0], mean[1],
           ref[1], ref[2], cov[0], cov[1], cov[2], ref[3], ref[4],
           ref[5]);
    free(scan);
    free(col);
    free(brute);
    free(pcut);
    free(p1cut);
    free(p);
    free(p1);
    gp_grid_free(&c.g);
}

int main(void) {
    /* 1. Free flight, k = 2 (the source's) and k = 3, two cell sizes each. */
    for (int k = 2; k <= 3; k++) {
        free_errors a = free_flight_case(20, k), b = free_flight_case(40, k);
        printf("  free flight k = %d, 20 / 40 cells: |op - semi| = %.3e / %.3e, worst / bound = "
               "%.3f / %.3f, |op - interpolated semi| = %.1e / %.1e; quadrature error %.2e "
               "(bound %.2e)\n",
               k, a.op_vs_semi, b.op_vs_semi, a.bound_ratio, b.bound_ratio, a.op_vs_semi_interp,
               b.op_vs_semi_interp, b.quad, b.bound_max);
        CHECK(a.bound_ratio <= 1.0);
        CHECK(b.bound_ratio <= 1.0);
        CHECK(a.op_vs_semi_interp <= 1e-5 * a.peak);
        CHECK(b.op_vs_semi_interp <= 1e-5 * b.peak);
        CHECK(a.quad <= 0.02 * a.bound_max);
        CHECK(b.quad <= 0.02 * b.bound_max);
        CHECK(a.op_vs_exact_excess <= 0.0);
        CHECK(b.op_vs_exact_excess <= 0.0);
        /* the comparison means something: the error is a visible fraction of the density */
        CHECK(b.op_vs_semi > 1e-6 * b.peak);
    }
    /* Moments after the impact step; tolerances from a convergence study (x cells 35, 70, 140
     * by v cells 44, 88): |mass - 1| <= 1.3e-4, |mean error| <= 3.7e-4, covariance errors
     * <= 1.5e-3 of its scale, shrinking irregularly with h (the reference itself integrates
     * the velocity jump at the grazing impact with 60 panels). A lost or doubled branch of
     * the fold moves the mass by about 0.3. */
    double got[6], ref[6];
    impact_case(35, 44, 0, got, ref);
    CHECK_CLOSE(got[0], ref[0], 1e-3);
    CHECK_CLOSE(got[1], ref[1], 1e-3);
    CHECK_CLOSE(got[2], ref[2], 1e-3);
    CHECK_CLOSE(got[3], ref[3], 5e-3 * ref[3]);
    CHECK_CLOSE(got[4], ref[4], 5e-3 * sqrt(ref[3] * ref[5]));
    CHECK_CLOSE(got[5], ref[5], 5e-3 * ref[5]);
    /* The normalised form (degenerate_normalized.c) on the same case. Convergence study
     * (x cells 35, 70, 140 by v cells 44, 88; this reference and one with 240 panels): the
     * mass is the grid mass of p0, conserved (1 + 1.3e-9 here); mean errors <= 2.8e-4, of
     * which 1.3e-4 is the 60-panel reference's own (mean_v); var_x is low by 1.0e-2 of itself
     * at 35 cells, falling as h^2 (3.0e-3 at 70, 8.3e-4 at 140: the mass between the last
     * grid point and the wall is put on that point); the other covariances within 2.2e-4 of
     * their scale. */
    impact_case(35, 44, 1, got, ref);
    CHECK_CLOSE(got[0], ref[0], 1e-8);
    CHECK_CLOSE(got[1], ref[1], 5e-4);
    CHECK_CLOSE(got[2], ref[2], 5e-4);
    CHECK_CLOSE(got[3], ref[3], 1.5e-2 * ref[3]);
    CHECK_CLOSE(got[4], ref[4], 1e-3 * sqrt(ref[3] * ref[5]));
    CHECK_CLOSE(got[5], ref[5], 1e-3 * ref[5]);
    return gp_test_finish("test_degenerate");
}
