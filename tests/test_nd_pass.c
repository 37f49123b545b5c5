/* The one-dimensional passes of the d-dimensional engine (gearpi/nd.h) against exact
 * Gaussians: a shear x += tau v (a shift constant along each fiber), a kick along a
 * non-contiguous and along a contiguous axis in 3-D, a scaling with its Jacobian, a
 * Gaussian convolution; the quintic order under refinement; mass; the reductions (mass,
 * mean, covariance, marginals) of a Gaussian; bits equal on 1 and 2 threads and in the
 * two block layouts. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/nd.h"
#include "testutil.h"

static const double pi = 3.14159265358979323846;

/* max |p - N(mean, cov)| over the nodes, relative to the exact peak */
static double max_rel_error(const gp_nd_grid *g, const double *p, const double *mean,
                            const double *cov) {
    gp_error err;
    double *q = gp_nd_alloc(g, &err);
    CHECK(gp_nd_gaussian(g, mean, cov, q, 0, &err) == GP_OK);
    double peak = 0.0, e = 0.0;
    for (long i = 0; i < g->size; i++) {
        peak = fmax(peak, q[i]);
        e = fmax(e, fabs(p[i] - q[i]));
    }
    gp_nd_free(q);
    return e / peak;
}

typedef struct lin_ctx {
    double coef[GP_ND_MAX_DIM];
    double c0;
} lin_ctx;

static double lin_offset(const double *z, void *ctx) {
    const lin_ctx *c = ctx;
    double s = c->c0;
    for (int j = 0; j < GP_ND_MAX_DIM; j++)
        s += c->coef[j] * z[j];
    return s;
}

/* cov' = M cov M^T, mean' = M mean + s for M = I + tau e_i e_j^T */
static void shear_moments(int d, int i, int j, double tau, double shift, double *mean,
                          double *cov) {
    double M[GP_ND_MAX_DIM * GP_ND_MAX_DIM] = {0}, t[GP_ND_MAX_DIM * GP_ND_MAX_DIM];
    for (int k = 0; k < d; k++)
        M[k * d + k] = 1.0;
    M[i * d + j] = tau;
    mean[i] += tau * mean[j] + shift;
    for (int r = 0; r < d; r++)
        for (int c = 0; c < d; c++) {
            double s = 0.0;
            for (int k = 0; k < d; k++)
                s += M[r * d + k] * cov[k * d + c];
            t[r * d + c] = s;
        }
    for (int r = 0; r < d; r++)
        for (int c = 0; c < d; c++) {
            double s = 0.0;
            for (int k = 0; k < d; k++)
                s += t[r * d + k] * M[c * d + k];
            cov[r * d + c] = s;
        }
}

/* 2-D shear x += tau v on an n x (3n/4) grid: the relative error */
static double shear2(int n, int threads, double *mass_change, double **keep) {
    gp_error err;
    gp_nd_grid g;
    double lo[2] = {-4.5, -3.5}, hi[2] = {4.5, 3.5};
    int nn[2] = {n, 3 * n / 4};
    CHECK(gp_nd_grid_init(&g, 2, lo, hi, nn, &err) == GP_OK);
    double mean[2] = {0.3, -0.2}, cov[4] = {0.25, 0.05, 0.05, 0.16}, tau = 0.7;
    double *p = gp_nd_alloc(&g, &err);
    CHECK(gp_nd_gaussian(&g, mean, cov, p, threads, &err) == GP_OK);
    double m0, m1;
    gp_nd_moments(&g, p, &m0, NULL, NULL, threads, &err);
    lin_ctx c = {.coef = {0.0, -tau}, .c0 = -0.1}; /* departure x - tau v - 0.1 */
    CHECK(gp_nd_pass_map(&g, p, 0, 1.0, 1.0, lin_offset, &c, threads, &err) == GP_OK);
    gp_nd_moments(&g, p, &m1, NULL, NULL, threads, &err);
    *mass_change = m1 - m0;
    shear_moments(2, 0, 1, tau, 0.1, mean, cov);
    double e = max_rel_error(&g, p, mean, cov);
    if (keep)
        *keep = p;
    else
        gp_nd_free(p);
    return e;
}

static void test_shear_2d(void) {
    double dm, e1, e2, e3;
    double *p1, *p2;
    e1 = shear2(32, 1, &dm, NULL);
    e2 = shear2(64, 1, &dm, &p1);
    CHECK_CLOSE(dm, 0.0, 1e-10); /* a shift keeps the node sum: sum c = sum p */
    e3 = shear2(128, 1, &dm, NULL);
    printf("shear 2-D: rel. max error %.3g (32), %.3g (64), %.3g (128); orders %.2f %.2f\n", e1,
           e2, e3, log2(e1 / e2), log2(e2 / e3));
    CHECK(e2 < 2e-3);
    CHECK(e3 < 5e-5);
    CHECK(log2(e2 / e3) > 4.5); /* quintic interpolation: order 6 in the node spacing */
    shear2(64, 2, &dm, &p2);
    gp_nd_grid g;
    double lo[2] = {-4.5, -3.5}, hi[2] = {4.5, 3.5};
    int nn[2] = {64, 48};
    gp_nd_grid_init(&g, 2, lo, hi, nn, NULL);
    CHECK(memcmp(p1, p2, sizeof(double) * (size_t)g.size) == 0);
    gp_nd_free(p1);
    gp_nd_free(p2);
}

/* 3-D: axis 1 (stride 20: not a multiple of the block, the generic gather), axis 2
 * (stride 480: contiguous blocks), a scaling of axis 1, a Gaussian along axis 2. */
static void run3(int threads, double *out_err, double **keep) {
    gp_error err;
    gp_nd_grid g;
    double lo[3] = {-3.5, -4.0, -4.5}, hi[3] = {3.5, 4.0, 4.5};
    int n[3] = {40, 48, 56};
    CHECK(gp_nd_grid_init(&g, 3, lo, hi, n, &err) == GP_OK);
    double mean[3] = {0.1, 0.2, -0.3};
    double cov[9] = {0.16, 0.02, 0.01, 0.02, 0.2, -0.03, 0.01, -0.03, 0.25};
    double *p = gp_nd_alloc(&g, &err);
    gp_nd_gaussian(&g, mean, cov, p, threads, &err);
    double m0, m1;
    gp_nd_moments(&g, p, &m0, NULL, NULL, threads, &err);
    /* kick z1 += 0.5 z0 - 0.05 */
    lin_ctx c1 = {.coef = {-0.5, 0.0, 0.0}, .c0 = 0.05};
    CHECK(gp_nd_pass_map(&g, p, 1, 1.0, 1.0, lin_offset, &c1, threads, &err) == GP_OK);
    shear_moments(3, 1, 0, 0.5, -0.05, mean, cov);
    /* kick z2 += -0.4 z0 + 0.3 z1 */
    lin_ctx c2 = {.coef = {0.4, -0.3, 0.0}, .c0 = 0.0};
    CHECK(gp_nd_pass_map(&g, p, 2, 1.0, 1.0, lin_offset, &c2, threads, &err) == GP_OK);
    shear_moments(3, 2, 0, -0.4, 0.0, mean, cov);
    shear_moments(3, 2, 1, 0.3, 0.0, mean, cov);
    /* scaling z1 -> 0.8 z1 (departure z1 / 0.8, density / 0.8) */
    CHECK(gp_nd_pass_map(&g, p, 1, 1.0 / 0.8, 1.0 / 0.8, NULL, NULL, threads, &err) == GP_OK);
    mean[1] *= 0.8;
    for (int k = 0; k < 3; k++) {
        cov[1 * 3 + k] *= 0.8;
        cov[k * 3 + 1] *= 0.8;
    }
    /* Gaussian convolution along axis 2, sd 0.15 */
    CHECK(gp_nd_pass_gauss(&g, p, 2, 0.15, threads, &err) == GP_OK);
    cov[8] += 0.15 * 0.15;
    /* ... and along axis 0 (stride 1), sd 0.1 */
    CHECK(gp_nd_pass_gauss(&g, p, 0, 0.1, threads, &err) == GP_OK);
    cov[0] += 0.01;
    gp_nd_moments(&g, p, &m1, NULL, NULL, threads, &err);
    /* shifts and convolutions keep the node sum to rounding; the scaling's node sum is a
     * quadrature of the interpolant (4e-8 here) */
    CHECK_CLOSE(m1, m0, 2e-7);
    *out_err = max_rel_error(&g, p, mean, cov);
    double mm[3], cc[9];
    gp_nd_moments(&g, p, NULL, mm, cc, threads, &err);
    for (int k = 0; k < 3; k++)
        CHECK_CLOSE(mm[k], mean[k], 1e-6);
    for (int k = 0; k < 9; k++)
        CHECK_CLOSE(cc[k], cov[k], 1e-5);
    *keep = p;
}

static void test_passes_3d(void) {
    double e1, e2, *p1, *p2;
    run3(1, &e1, &p1);
    run3(2, &e2, &p2);
    printf("3-D kicks, scaling, convolutions: rel. max error %.3g\n", e1);
    CHECK(e1 < 2e-3);
    CHECK(e1 == e2);
    CHECK(memcmp(p1, p2, sizeof(double) * 40 * 48 * 56) == 0);
    gp_nd_free(p1);
    gp_nd_free(p2);
}

/* The reductions of a Gaussian in 4-D: mass, mean, covariance, a 1-D and a 2-D
 * marginal against their closed forms. */
static void test_reductions(void) {
    gp_error err;
    gp_nd_grid g;
    double lo[4] = {-3.5, -3.5, -4.0, -4.0}, hi[4] = {3.5, 4.0, 4.0, 3.5};
    int n[4] = {24, 26, 28, 30};
    CHECK(gp_nd_grid_init(&g, 4, lo, hi, n, &err) == GP_OK);
    double mean[4] = {0.1, 0.2, -0.1, 0.05};
    double cov[16] = {0.2, 0.05, 0.0, 0.01, 0.05, 0.25, 0.02, 0.0,
                      0.0, 0.02, 0.3, -0.04, 0.01, 0.0, -0.04, 0.22};
    double *p = gp_nd_alloc(&g, &err);
    gp_nd_gaussian(&g, mean, cov, p, 2, &err);
    double mass, mm[4], cc[16];
    CHECK(gp_nd_moments(&g, p, &mass, mm, cc, 2, &err) == GP_OK);
    CHECK_CLOSE(mass, 1.0, 1e-6);
    for (int k = 0; k < 4; k++)
        CHECK_CLOSE(mm[k], mean[k], 1e-6);
    for (int k = 0; k < 16; k++)
        CHECK_CLOSE(cc[k], cov[k], 1e-5);
    double m1[30], m2[28 * 26];
    CHECK(gp_nd_marginal1(&g, p, 3, m1, 1, &err) == GP_OK);
    double e = 0.0;
    for (int i = 0; i < 30; i++) {
        double z = gp_nd_coord(&g, 3, i) - mean[3];
        e = fmax(e, fabs(m1[i] - exp(-0.5 * z * z / cov[15]) / sqrt(2 * pi * cov[15])));
    }
    CHECK(e < 1e-6);
    /* axes 2 and 1: out[i2 + 28 i1] */
    CHECK(gp_nd_marginal2(&g, p, 2, 1, m2, 2, &err) == GP_OK);
    double s11 = cov[5], s22 = cov[10], s12 = cov[6], det = s11 * s22 - s12 * s12;
    e = 0.0;
    for (int i1 = 0; i1 < 26; i1++)
        for (int i2 = 0; i2 < 28; i2++) {
            double a = gp_nd_coord(&g, 1, i1) - mean[1], b = gp_nd_coord(&g, 2, i2) - mean[2];
            double q = (s22 * a * a - 2 * s12 * a * b + s11 * b * b) / det;
            e = fmax(e, fabs(m2[i2 + 28 * i1] - exp(-0.5 * q) / (2 * pi * sqrt(det))));
        }
    CHECK(e < 1e-5);
    double m2b[24 * 28];
    CHECK(gp_nd_marginal2(&g, p, 0, 2, m2b, 2, &err) == GP_OK);
    double tot = 0.0;
    for (int k = 0; k < 24 * 28; k++)
        tot += m2b[k] * g.h[0] * g.h[2];
    CHECK_CLOSE(tot, mass, 1e-12);
    CHECK(gp_nd_marginal2(&g, p, 1, 1, m2b, 2, &err) == GP_ERR_INVALID);
    gp_nd_free(p);
}

/* d = 5 (nothing assumes d <= 4): kicks along the last and the first axis, moments
 * against the exact sheared Gaussian, bits on 1 and 2 threads */
static void test_five_dims(void) {
    gp_error err;
    gp_nd_grid g;
    double lo[5], hi[5], mean[5] = {0.1, -0.1, 0.2, 0.0, -0.2}, cov[25] = {0};
    int n[5];
    for (int a = 0; a < 5; a++) {
        lo[a] = -4.0;
        hi[a] = 4.0;
        n[a] = 14 + a % 2;
        cov[a * 5 + a] = 0.64;
    }
    cov[1] = cov[5] = 0.1;
    CHECK(gp_nd_grid_init(&g, 5, lo, hi, n, &err) == GP_OK);
    double *p[2];
    for (int k = 0; k < 2; k++) {
        p[k] = gp_nd_alloc(&g, &err);
        gp_nd_gaussian(&g, mean, cov, p[k], k + 1, &err);
        lin_ctx c4 = {.coef = {-0.3, 0.0, 0.2}, .c0 = 0.0}; /* z4 += 0.3 z0 - 0.2 z2 */
        CHECK(gp_nd_pass_map(&g, p[k], 4, 1.0, 1.0, lin_offset, &c4, k + 1, &err) == GP_OK);
        lin_ctx c0 = {.coef = {0.0, 0.0, 0.0, 0.0, 0.25}, .c0 = 0.1}; /* z0 += -0.25 z4 - 0.1 */
        CHECK(gp_nd_pass_map(&g, p[k], 0, 1.0, 1.0, lin_offset, &c0, k + 1, &err) == GP_OK);
    }
    CHECK(memcmp(p[0], p[1], sizeof(double) * (size_t)g.size) == 0);
    shear_moments(5, 4, 0, 0.3, 0.0, mean, cov);
    shear_moments(5, 4, 2, -0.2, 0.0, mean, cov);
    shear_moments(5, 0, 4, -0.25, -0.1, mean, cov);
    double mass, mm[5], cc[25];
    CHECK(gp_nd_moments(&g, p[0], &mass, mm, cc, 2, &err) == GP_OK);
    double em = 0.0, ec = 0.0;
    for (int a = 0; a < 5; a++)
        em = fmax(em, fabs(mm[a] - mean[a]));
    for (int k = 0; k < 25; k++)
        ec = fmax(ec, fabs(cc[k] - cov[k]));
    printf("5-D kicks at %ld nodes (spacing 0.77 sd): mass - 1 %.1e, mean error %.1e, "
           "covariance error %.1e\n",
           g.size, mass - 1.0, em, ec);
    CHECK_CLOSE(mass, 1.0, 1e-5); /* measured -1.1e-6, 1.3e-6, 1.2e-5 */
    CHECK(em < 2e-5);
    CHECK(ec < 1e-4);
    gp_nd_free(p[0]);
    gp_nd_free(p[1]);
}

/* The same fibers through two block layouts: a pass along axis 2 of a 3-D grid (blocks of
 * 32 neighbouring fibers in [j][lane], evaluated there for the shifts and the affine maps
 * whose offset is the same across the lanes) against the pass along axis 0 of the grid
 * with axes 0 and 2 swapped (rows, transposed to [lane][j] and evaluated fiber by fiber).
 * Every node's value is the same operations in the same order, so the bits must agree:
 * shifts whose integer parts vary across the lanes, far offsets, both kinds of affine map
 * (with the node sum set back), a convolution; 40 fibers per outer index leave a narrow
 * block of 8. */
static void test_layouts(void) {
    const int n[3] = {40, 10, 23}, m[3] = {23, 10, 40};
    const double lo[3] = {-1.0, -0.8, -1.2}, hi[3] = {1.1, 0.9, 1.0};
    const double mlo[3] = {lo[2], lo[1], lo[0]}, mhi[3] = {hi[2], hi[1], hi[0]};
    gp_nd_grid g, t;
    gp_error err;
    CHECK(gp_nd_grid_init(&g, 3, lo, hi, n, &err) == GP_OK);
    CHECK(gp_nd_grid_init(&t, 3, mlo, mhi, m, &err) == GP_OK);
    double *p = gp_nd_alloc(&g, &err), *q = gp_nd_alloc(&t, &err);
    double mean[3] = {0.1, -0.05, 0.2}, cov[9] = {0.09, 0.02, 0.01, 0.02, 0.06, 0, 0.01, 0, 0.1};
    int bad = 0;
    for (int kind = 0; kind < 7; kind++) {
        CHECK(gp_nd_gaussian(&g, mean, cov, p, 2, &err) == GP_OK);
        for (long k = 0; k < n[2]; k++) /* q(i2, i1, i0) = p(i0, i1, i2) */
            for (long j = 0; j < n[1]; j++)
                for (long i = 0; i < n[0]; i++)
                    q[(i * n[1] + j) * n[2] + k] = p[(k * n[1] + j) * n[0] + i];
        /* offsets in the original coordinates z: the swapped grid's z'[0] = z[2], z'[2] = z[0] */
        lin_ctx c = {{0}, 0.0}, ct;
        double alpha = 1.0;
        /* one coefficient each, so that both offsets are the same sum (lin_offset adds
         * its terms in the order of the axes) */
        if (kind == 0) /* a kick varying across the lanes (they run along axis 0) */
            c.coef[0] = 0.23, c.c0 = 0.01;
        else if (kind == 1) /* a shift constant across the lanes */
            c.coef[1] = 0.4, c.c0 = -0.03;
        else if (kind == 2) /* departures far outside for part of the block */
            c.coef[0] = 1.9, c.c0 = 1.5;
        else if (kind == 3) /* the OU block's affine map: the offset reads axis 1 only */
            alpha = 1.06, c.coef[1] = 0.2;
        else if (kind == 4) /* an affine map with no offset: every lane's node sum set back */
            alpha = 1.1;
        else if (kind == 5) /* an affine map whose offset varies across the lanes */
            alpha = 0.95, c.coef[0] = -0.15, c.c0 = 0.02;
        ct = c;
        ct.coef[0] = c.coef[2], ct.coef[2] = c.coef[0];
        if (kind == 6) {
            CHECK(gp_nd_pass_gauss(&g, p, 2, 0.07, 2, &err) == GP_OK);
            CHECK(gp_nd_pass_gauss(&t, q, 0, 0.07, 2, &err) == GP_OK);
        } else {
            CHECK(gp_nd_pass_map(&g, p, 2, alpha, alpha, lin_offset, &c, 2, &err) == GP_OK);
            CHECK(gp_nd_pass_map(&t, q, 0, alpha, alpha, lin_offset, &ct, 2, &err) == GP_OK);
        }
        long diff = 0;
        for (long k = 0; k < n[2]; k++)
            for (long j = 0; j < n[1]; j++)
                for (long i = 0; i < n[0]; i++)
                    diff += memcmp(&q[(i * n[1] + j) * n[2] + k], &p[(k * n[1] + j) * n[0] + i],
                                   sizeof(double)) != 0;
        if (diff)
            printf("layouts: kind %d, %ld nodes differ\n", kind, diff);
        bad += diff != 0;
    }
    printf("the two block layouts: %d of 7 kinds of pass differ\n", bad);
    CHECK(bad == 0);
    gp_nd_free(p);
    gp_nd_free(q);
}

int main(void) {
    test_layouts();
    test_five_dims();
    test_shear_2d();
    test_passes_3d();
    test_reductions();
    return gp_test_finish("test_nd_pass");
}
