/* gp_nd_compare_frames of a PI result (node values) against an MC result (bin averages):
 * the PI's marginals enter as the cell averages of the engine's quintic spline over the
 * MC's bins (core/cell_average.h).
 *   - the stencil: A(m) = int_{m-1/2}^{m+1/2} B5 by Gauss-Legendre on the engine's own B5
 *     pieces (nd/quintic.h), sum 1;
 *   - cell averages of x^k (k <= 5, 1-D) and x^k y^l (k, l <= 5, 2-D) on a line of zero-
 *     continued data equal the exact averages away from the ends (the interpolant
 *     reproduces degree 5; the ends' influence decays as |z1|^distance);
 *   - a correlated Gaussian on a d = 3 grid as a PI result against a "MC" result holding
 *     the exact bin averages (erf differences; 2-D by Gauss-Legendre in each bin) at h/sd =
 *     1/2 and 1/4: the node-value L1 (PI against PI) is 0.0403 (h/sd)^2 (the midpoint
 *     rule's h^2/24 integral |p''|), the cell-average L1 falls like h^6 (the quintic
 *     interpolant's order), far below it.
 * About 0.03 s of CPU. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/cell_average.h"
#include "gearpi/compare.h"
#include "gearpi/nd_result.h"
#include "gearpi/quadrature.h"
#include "nd/quintic.h"
#include "testutil.h"

#define PI_ 3.14159265358979323846

/* The engine's centred quintic B-spline at x: weight 2 - floor(x) of the point t. */
static double b5(double x) {
    if (!(x > -3.0 && x < 3.0))
        return 0.0;
    double fl = floor(x), w[6];
    gp_nd_weights5(x - fl, w);
    return w[2 - (int)fl];
}

static void test_stencil(void) {
    double gx[8], gw[8];
    gp_error err;
    CHECK(gp_gauss_legendre(8, gx, gw, &err) == GP_OK);
    double sum = 0.0;
    for (int m = -3; m <= 3; m++) {
        double a = 0.0; /* two half cells: B5 is one polynomial on each */
        for (int half = 0; half < 2; half++) {
            double lo = m - 0.5 + 0.5 * half, hi = lo + 0.5;
            for (int g = 0; g < 8; g++)
                a += 0.5 * (hi - lo) * gw[g] * b5(0.5 * (lo + hi) + 0.5 * (hi - lo) * gx[g]);
        }
        CHECK_CLOSE(gp_cell_stencil[m + 3], a, 1e-15);
        sum += gp_cell_stencil[m + 3];
    }
    CHECK_CLOSE(sum, 1.0, 1e-15);
}

/* Exact average of x^k over [x - h/2, x + h/2]. */
static double avg_pow(double x, double h, int k) {
    return (pow(x + h / 2, k + 1) - pow(x - h / 2, k + 1)) / ((k + 1) * h);
}

#define NP 60 /* nodes -NP .. NP at spacing 1 / NP */
#define NEAR 12 /* checked: |j| <= NEAR, 48 nodes from the ends (|z1|^48 = 3e-18) */

static void test_polynomials(void) {
    const long n = 2 * NP + 1;
    const double h = 1.0 / NP;
    double *p = malloc(sizeof *p * (size_t)(n * n)), *q = malloc(sizeof *q * (size_t)(n * n));
    gp_error err;
    for (int k = 0; k <= 6; k++) {
        for (long j = 0; j < n; j++)
            p[j] = pow((j - NP) * h, k);
        CHECK(gp_cell_averages_line(p, n, q, &err) == GP_OK);
        double e = 0.0, node = 0.0;
        for (long j = NP - NEAR; j <= NP + NEAR; j++) {
            double ex = avg_pow((j - NP) * h, h, k);
            e = fmax(e, fabs(q[j] - ex));
            node = fmax(node, fabs(p[j] - ex));
        }
        if (k <= 5)
            CHECK(e < 1e-14);
        if (k >= 2) /* the node values are not the averages: at x = NEAR h they differ by
                       k (k - 1) / 24 h^2 x^(k-2) and more (the further terms add) */
            CHECK(node >= 0.99 * k * (k - 1) / 24.0 * h * h * pow(NEAR * h, k - 2));
        if (k == 6) /* degree 6 is not reproduced, but its error is h^6 small */
            CHECK(e > 0.0 && e < 1e-9);
        printf("x^%d: cell-average error %.3g, node-value error %.3g\n", k, e, node);
    }
    double worst = 0.0;
    for (int k = 0; k <= 5; k++)
        for (int l = 0; l <= 5; l++) {
            for (long j = 0; j < n; j++)
                for (long i = 0; i < n; i++)
                    p[i + n * j] = pow((i - NP) * h, k) * pow((j - NP) * h, l);
            CHECK(gp_cell_averages_pair(p, n, n, q, &err) == GP_OK);
            for (long j = NP - NEAR; j <= NP + NEAR; j++)
                for (long i = NP - NEAR; i <= NP + NEAR; i++) {
                    double ex = avg_pow((i - NP) * h, h, k) * avg_pow((j - NP) * h, h, l);
                    worst = fmax(worst, fabs(q[i + n * j] - ex));
                }
        }
    CHECK(worst < 1e-14);
    printf("x^k y^l, k, l <= 5: worst cell-average error %.3g\n", worst);
    /* in place, and a non-square pair: the same values */
    for (long j = 0; j < 30; j++)
        for (long i = 0; i < n; i++)
            p[i + n * j] = exp(-0.5 * pow((i - NP) * h / 0.2, 2) - 0.5 * pow((j - 15) / 4.0, 2));
    CHECK(gp_cell_averages_pair(p, n, 30, q, &err) == GP_OK);
    CHECK(gp_cell_averages_pair(p, n, 30, p, &err) == GP_OK);
    CHECK(!memcmp(p, q, sizeof *p * (size_t)(n * 30)));
    free(p);
    free(q);
}

/* ---- a correlated Gaussian on a 3-D grid ---- */

#define D 3
static const double MU[D] = {0.3, -0.2, 0.05};
static const double SD[D] = {1.0, 0.5, 0.8};
static const double RHO[D][D] = {{1, 0.6, -0.3}, {0.6, 1, 0.2}, {-0.3, 0.2, 1}};

static double cov(int a, int b) { return RHO[a][b] * SD[a] * SD[b]; }

/* The density of N(MU, cov) at z (the inverse covariance by cofactors). */
static double density3(const double *z) {
    double c[3][3], inv[3][3];
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++)
            c[a][b] = cov(a, b);
    double det = c[0][0] * (c[1][1] * c[2][2] - c[1][2] * c[2][1]) -
                 c[0][1] * (c[1][0] * c[2][2] - c[1][2] * c[2][0]) +
                 c[0][2] * (c[1][0] * c[2][1] - c[1][1] * c[2][0]);
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) {
            int a1 = (b + 1) % 3, a2 = (b + 2) % 3, b1 = (a + 1) % 3, b2 = (a + 2) % 3;
            inv[a][b] = (c[a1][b1] * c[a2][b2] - c[a1][b2] * c[a2][b1]) / det;
        }
    double q = 0.0;
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++)
            q += (z[a] - MU[a]) * inv[a][b] * (z[b] - MU[b]);
    return exp(-0.5 * q) / sqrt(pow(2 * PI_, 3) * det);
}

/* The bivariate density of coordinates (a, b) at (x, y). */
static double density2(int a, int b, double x, double y) {
    double sa = SD[a], sb = SD[b], r = RHO[a][b];
    double u = (x - MU[a]) / sa, v = (y - MU[b]) / sb;
    return exp(-(u * u - 2 * r * u * v + v * v) / (2 * (1 - r * r))) /
           (2 * PI_ * sa * sb * sqrt(1 - r * r));
}

static double Phi(double z) { return 0.5 * erfc(-z / sqrt(2.0)); }

typedef struct {
    double l1_node[D + 3], l1_cell[D + 3]; /* the 1-D marginals, then the pairs */
} gauss_l1;

/* PI and "MC" results of the Gaussian on nodes spaced r sd over MU +- 6 sd (the MC's
 * bins rmc sd wide over the same span, rounded to whole bins); their L1. */
static void gaussian_case(double r, double rmc, gauss_l1 *out) {
    int n[D], nm[D];
    double lo[D], hi[D], h[D], hm[D], him[D];
    const char *coords[D] = {"x", "v", "eta"};
    for (int a = 0; a < D; a++) {
        int cells = (int)lround(12.0 / r), cm = (int)lround(12.0 / rmc);
        h[a] = r * SD[a];
        hm[a] = rmc * SD[a];
        lo[a] = MU[a] - 6.0 * SD[a];
        hi[a] = lo[a] + cells * h[a];
        him[a] = lo[a] + cm * hm[a];
        n[a] = cells + 1;
        nm[a] = cm + 1;
    }
    gp_nd_result pi, mc, node;
    gp_error err;
    CHECK(gp_nd_result_init(&pi, D, n, lo, hi, coords, 1, 0, 0, &err) == GP_OK);
    CHECK(gp_nd_result_init(&mc, D, nm, lo, him, coords, 1, 0, 0, &err) == GP_OK);
    CHECK(gp_nd_result_init(&node, D, nm, lo, him, coords, 1, 0, 0, &err) == GP_OK);
    memcpy(pi.method, "pi", 3);
    memcpy(mc.method, "mc", 3);
    memcpy(node.method, "pi", 3); /* the bin averages labelled as node values */
    /* PI: the marginals of the node values, as the engine sums them */
    gp_nd_frame *f = &pi.frames[0];
    double cell = h[0] * h[1] * h[2];
    for (int k = 0; k < n[2]; k++)
        for (int j = 0; j < n[1]; j++)
            for (int i = 0; i < n[0]; i++) {
                double z[3] = {lo[0] + i * h[0], lo[1] + j * h[1], lo[2] + k * h[2]};
                double p = density3(z) * cell;
                int ix[3] = {i, j, k};
                for (int a = 0; a < D; a++)
                    f->marginal1[pi.m1_offset[a] + ix[a]] += p / h[a];
                for (int a = 0; a < D; a++)
                    for (int b = a + 1; b < D; b++)
                        f->marginal2[pi.m2_offset[gp_nd_pair_index(D, a, b)] + ix[a] +
                                     (long)n[a] * ix[b]] += p / (h[a] * h[b]);
            }
    /* MC: the exact bin averages */
    double gx[8], gw[8];
    CHECK(gp_gauss_legendre(8, gx, gw, &err) == GP_OK);
    gp_nd_frame *g = &mc.frames[0];
    for (int a = 0; a < D; a++)
        for (int i = 0; i < nm[a]; i++) {
            double x = lo[a] + i * hm[a];
            g->marginal1[mc.m1_offset[a] + i] =
                (Phi((x + hm[a] / 2 - MU[a]) / SD[a]) - Phi((x - hm[a] / 2 - MU[a]) / SD[a])) / hm[a];
        }
    for (int a = 0; a < D; a++)
        for (int b = a + 1; b < D; b++) {
            double *m2 = g->marginal2 + mc.m2_offset[gp_nd_pair_index(D, a, b)];
            for (int j = 0; j < nm[b]; j++)
                for (int i = 0; i < nm[a]; i++) {
                    double x = lo[a] + i * hm[a], y = lo[b] + j * hm[b], s = 0.0;
                    for (int p = 0; p < 8; p++)
                        for (int q = 0; q < 8; q++)
                            s += gw[p] * gw[q] *
                                 density2(a, b, x + 0.5 * hm[a] * gx[p], y + 0.5 * hm[b] * gx[q]);
                    m2[i + (long)nm[a] * j] = s / 4.0;
                }
        }
    memcpy(node.frames[0].marginal1, g->marginal1, sizeof(double) * (size_t)mc.m1_size);
    memcpy(node.frames[0].marginal2, g->marginal2, sizeof(double) * (size_t)mc.m2_size);

    CHECK(gp_nd_compare_cell_averaged(&pi, &mc) == 1);
    CHECK(gp_nd_compare_cell_averaged(&mc, &pi) == 2);
    CHECK(gp_nd_compare_cell_averaged(&pi, &node) == 0);
    CHECK(gp_nd_compare_cell_averaged(&mc, &mc) == 0);
    gp_distances c1[D], c2[D], n1[D], n2[D], s1[D], s2[D];
    int res = 1;
    CHECK(gp_nd_compare_frames(&pi, 0, &mc, 0, c1, c2, &res, &err) == GP_OK && !res);
    CHECK(gp_nd_compare_frames(&mc, 0, &pi, 0, s1, s2, &res, &err) == GP_OK && !res);
    int same = r == rmc;
    if (same)
        CHECK(gp_nd_compare_frames(&pi, 0, &node, 0, n1, n2, &res, &err) == GP_OK && !res);
    for (int a = 0; a < D; a++) {
        /* PI against PI as before: the plain L1 of the node values against the averages */
        double l1 = 0.0;
        for (int i = 0; same && i < n[a]; i++)
            l1 += fabs(f->marginal1[pi.m1_offset[a] + i] - g->marginal1[mc.m1_offset[a] + i]);
        if (same)
            CHECK_CLOSE(n1[a].l1, l1 * h[a], 1e-15);
        CHECK_CLOSE(s1[a].l1, c1[a].l1, 1e-16); /* either order converts the PI side */
        CHECK_CLOSE(s2[a].l1, c2[a].l1, 1e-16);
        out->l1_node[a] = same ? n1[a].l1 : NAN;
        out->l1_cell[a] = c1[a].l1;
        out->l1_node[D + a] = same ? n2[a].l1 : NAN;
        out->l1_cell[D + a] = c2[a].l1;
    }
    gp_nd_result_free(&pi);
    gp_nd_result_free(&mc);
    gp_nd_result_free(&node);
}

static void test_gaussian(void) {
    static const char *names[D + 3] = {"x", "v", "eta", "x,v", "x,eta", "v,eta"};
    gauss_l1 coarse, fine;
    gaussian_case(0.5, 0.5, &coarse);
    gaussian_case(0.25, 0.25, &fine);
    for (int m = 0; m < D + 3; m++) {
        double order = log2(coarse.l1_cell[m] / fine.l1_cell[m]);
        printf("%-6s node L1 %.4g, %.4g (0.0403 (h/sd)^2: %.4g, %.4g); cell-average L1 %.3g, "
               "%.3g: order %.2f\n", names[m], coarse.l1_node[m], fine.l1_node[m],
               0.0403 * 0.25, 0.0403 * 0.0625, coarse.l1_cell[m], fine.l1_cell[m], order);
        if (m < D) { /* 1-D: the midpoint rule's leading term (next: (h/sd)^4, 1/50 of it) */
            CHECK(fabs(coarse.l1_node[m] / (0.0403 * 0.25) - 1) < 0.05);
            CHECK(fabs(fine.l1_node[m] / (0.0403 * 0.0625) - 1) < 0.02);
        } else { /* 2-D: second order as well, of its own constant */
            CHECK(fabs(log2(coarse.l1_node[m] / fine.l1_node[m]) - 2) < 0.1);
        }
        CHECK(order > 5.5 && order < 7.0); /* the interpolant's h^6 */
        CHECK(coarse.l1_cell[m] < 0.02 * coarse.l1_node[m]);
        CHECK(fine.l1_cell[m] < 0.002 * fine.l1_node[m]);
    }
    /* MC bins on another grid (0.3 sd against the PI's 0.25 and 0.5 sd): the PI's spline
     * integrated over the MC's bins, no resampling; the error is the interpolant's, below
     * the same-grid error of the coarser spacing and near that of the finer */
    gauss_l1 other_f, other_c;
    gaussian_case(0.25, 0.3, &other_f);
    gaussian_case(0.5, 0.3, &other_c);
    for (int m = 0; m < D + 3; m++) {
        printf("%-6s PI at 0.25 / 0.5 sd against MC bins of 0.3 sd: cell-average L1 %.3g, %.3g\n",
               names[m], other_f.l1_cell[m], other_c.l1_cell[m]);
        CHECK(other_f.l1_cell[m] < 3.0 * fine.l1_cell[m]);
        CHECK(other_c.l1_cell[m] < 3.0 * coarse.l1_cell[m]);
        CHECK(other_f.l1_cell[m] < 0.05 * other_c.l1_cell[m]); /* h^6: 64 times smaller */
    }
}

/* The averages over another axis equal the same-grid stencil when the axes agree, and a
 * pair's tensor averages equal the product of the lines' for a product of node values. */
static void test_onto(void) {
    enum { NA = 23, NB = 17 };
    double p[NA], q[NB], pq[NA * NB], s1[NA], s2[NA], t[NB], u[NA * NB], w[NA * NB];
    gp_error err;
    for (int i = 0; i < NA; i++)
        p[i] = exp(-0.02 * (i - 11) * (i - 11)) + 0.1 * sin(i);
    for (int j = 0; j < NB; j++)
        q[j] = exp(-0.05 * (j - 8) * (j - 8));
    for (int j = 0; j < NB; j++)
        for (int i = 0; i < NA; i++)
            pq[i + NA * j] = p[i] * q[j];
    gp_cell_axis a = {NA, -1.0, 0.1}, b = {NB, 2.0, 0.25};
    CHECK(gp_cell_averages_line(p, NA, s1, &err) == GP_OK);
    CHECK(gp_cell_averages_onto_line(p, a, a, s2, &err) == GP_OK);
    double worst = 0.0;
    for (int i = 0; i < NA; i++)
        worst = fmax(worst, fabs(s1[i] - s2[i]));
    printf("onto the same axis against the stencil: %.2g (line)", worst);
    /* both pad the engine's 6 nodes or more: equal to the B5 integrals' rounding */
    CHECK(worst < 1e-12);
    CHECK(gp_cell_averages_pair(pq, NA, NB, u, &err) == GP_OK);
    CHECK(gp_cell_averages_onto_pair(pq, a, b, a, b, w, &err) == GP_OK);
    worst = 0.0;
    for (int k = 0; k < NA * NB; k++)
        worst = fmax(worst, fabs(u[k] - w[k]));
    printf(", %.2g (pair)\n", worst);
    CHECK(worst < 1e-12);
    gp_cell_axis a2 = {31, -1.3, 0.083}, b2 = {11, 2.1, 0.4}; /* wider and narrower bins */
    double la[31], lb[11], pair[31 * 11];
    CHECK(gp_cell_averages_onto_line(p, a, a2, la, &err) == GP_OK);
    CHECK(gp_cell_averages_onto_line(q, b, b2, lb, &err) == GP_OK);
    CHECK(gp_cell_averages_onto_pair(pq, a, b, a2, b2, pair, &err) == GP_OK);
    worst = 0.0;
    for (int j = 0; j < 11; j++)
        for (int i = 0; i < 31; i++)
            worst = fmax(worst, fabs(pair[i + 31 * j] - la[i] * lb[j]));
    CHECK(worst < 1e-14);
    (void)t;
}

int main(void) {
    test_stencil();
    test_polynomials();
    test_gaussian();
    test_onto();
    return gp_test_finish("test_nd_compare");
}
