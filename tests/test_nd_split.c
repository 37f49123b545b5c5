/* The nonlinear split step of the d-dimensional engine (gearpi/nd_split.h) in d = 4, on
 * the shape of the two-stage train of docs/MODELS.md §8.1: state (x1, x2, v1, v2), shifts
 * x_i += v_i h/2, kicks on both velocities that read both positions, a coupled damping
 * and noise in the OU block (v1, v2). With a kick that is linear in the positions, the
 * step must be the linear one:
 *  - the kicks given as callbacks and the same terms given as linear coefficients of the
 *    model give the same passes and the same density to rounding (1e-13 of the peak);
 *  - against the exact Gaussian of the split (the composition of exact affine sub-flows
 *    applied to a Gaussian: covariance recursion C <- M C M^T + Q over the sub-flows,
 *    docs/NDIM.md §5): means within 1e-6, covariance within 2e-4 of sd_i sd_j (32^4
 *    nodes, 2.4 to 3.3 nodes per sd: interpolation), for ABOBA (shift first) and BAOAB (kick
 *    first);
 *  - composed neighbours: ABOBA needs fewer passes than BAOAB;
 *  - the bits do not depend on the thread count; a kick that reads its own row, or a row of
 *    the OU block from inside it, is refused.
 * About 1.5 s of CPU. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/nd.h"
#include "gearpi/nd_split.h"
#include "testutil.h"

enum { D = 4 };

/* The train's linear part: damping C (2 x 2) on (v1, v2), stiffness K (2 x 2) on (x1, x2),
 * load f; noise on v1 and v2. */
static const double Cm[4] = {0.1, -0.024, -0.04, 0.08};
static const double Km[4] = {1.0, -0.19, -0.4, 0.64};
static const double fv[2] = {0.2, -0.1};
static const double Dm[4] = {0.004, 0.0, 0.0, 0.002};

typedef struct kick_ctx {
    int row; /* 0: v1, 1: v2 */
} kick_ctx;

/* int (f_r - K_r . x) dt over [t0, t1]: linear in x, constant in time */
static double kick(const double *z, double t0, double t1, void *ctx) {
    const kick_ctx *k = ctx;
    int r = k->row;
    return (t1 - t0) * (fv[r] - Km[2 * r] * z[0] - Km[2 * r + 1] * z[1]);
}

static void model(gp_nd_split_model *m, int callbacks, int kick_first, kick_ctx *kc) {
    memset(m, 0, sizeof *m);
    gp_nd_linear *l = &m->lin;
    l->d = D;
    for (int i = 0; i < 2; i++) {
        l->A[i * D + 2 + i] = 1.0; /* x_i' = v_i */
        for (int j = 0; j < 2; j++) {
            l->A[(2 + i) * D + 2 + j] = -Cm[2 * i + j];
            l->B[(2 + i) * D + 2 + j] = Dm[2 * i + j];
            if (!callbacks)
                l->A[(2 + i) * D + j] = -Km[2 * i + j];
        }
        if (!callbacks)
            l->b[2 + i] = fv[i];
        l->ou[2 + i] = 1;
        if (callbacks) {
            kc[i].row = i;
            m->kick[2 + i] = kick;
            m->kick_ctx[2 + i] = &kc[i];
            m->kick_reads[2 + i] = 0x3u;
        }
    }
    l->n_order = 4;
    int shifts_first[4] = {0, 1, 2, 3}, kicks_first[4] = {2, 3, 0, 1};
    for (int k = 0; k < 4; k++)
        l->order[k] = kick_first ? kicks_first[k] : shifts_first[k];
}

/* The split's exact Gaussian: each sub-flow is z -> E z + c (+ noise Q), in the order of
 * the composition (rows over h/2, the OU step over h, the rows back). */
static void affine(double E[D * D], const double c[D], const double Q[D * D], double *mean,
                   double *cov) {
    double m2[D] = {0}, t[D * D] = {0}, c2[D * D] = {0};
    for (int i = 0; i < D; i++) {
        m2[i] = c[i];
        for (int j = 0; j < D; j++)
            m2[i] += E[i * D + j] * mean[j];
    }
    for (int i = 0; i < D; i++)
        for (int j = 0; j < D; j++)
            for (int k = 0; k < D; k++)
                t[i * D + j] += E[i * D + k] * cov[k * D + j];
    for (int i = 0; i < D; i++)
        for (int j = 0; j < D; j++) {
            for (int k = 0; k < D; k++)
                c2[i * D + j] += t[i * D + k] * E[j * D + k];
            c2[i * D + j] += Q ? Q[i * D + j] : 0.0;
        }
    memcpy(mean, m2, sizeof m2);
    memcpy(cov, c2, sizeof c2);
}

/* exp of the 2 x 2 damping block and the OU covariance over h (fine midpoint sums of the
 * exact integrals, 1e-12). */
static void ou_step(double h, double E[D * D], double Q[D * D]) {
    /* E_vv = exp(-C h) by scaling and squaring of a Taylor series */
    double a[4] = {-Cm[0] * h / 1024, -Cm[1] * h / 1024, -Cm[2] * h / 1024, -Cm[3] * h / 1024};
    double e[4] = {1, 0, 0, 1}, term[4] = {1, 0, 0, 1};
    for (int k = 1; k < 20; k++) {
        double t2[4] = {term[0] * a[0] + term[1] * a[2], term[0] * a[1] + term[1] * a[3],
                        term[2] * a[0] + term[3] * a[2], term[2] * a[1] + term[3] * a[3]};
        for (int q = 0; q < 4; q++)
            term[q] = t2[q] / k, e[q] += term[q];
    }
    for (int s = 0; s < 10; s++) {
        double e2[4] = {e[0] * e[0] + e[1] * e[2], e[0] * e[1] + e[1] * e[3],
                        e[2] * e[0] + e[3] * e[2], e[2] * e[1] + e[3] * e[3]};
        memcpy(e, e2, sizeof e);
    }
    memset(E, 0, sizeof(double) * D * D);
    E[0] = E[5] = 1.0;
    E[10] = e[0], E[11] = e[1], E[14] = e[2], E[15] = e[3];
    /* Q = int_0^h e^{-C u} Dm e^{-C^T u} du: Q' = -C Q - Q C^T + Dm, RK4 in 400 steps */
    double q[4] = {0, 0, 0, 0}, dt = h / 400;
    for (int s = 0; s < 400; s++) {
        double k1[4], k2[4], k3[4], k4[4], y[4];
#define RHS(out, Y)                                                                        \
    for (int i = 0; i < 2; i++)                                                            \
        for (int j = 0; j < 2; j++) {                                                      \
            double v = Dm[2 * i + j];                                                      \
            for (int k = 0; k < 2; k++)                                                    \
                v -= Cm[2 * i + k] * Y[2 * k + j] + Y[2 * i + k] * Cm[2 * j + k];          \
            out[2 * i + j] = v;                                                            \
        }
        RHS(k1, q);
        for (int i = 0; i < 4; i++)
            y[i] = q[i] + 0.5 * dt * k1[i];
        RHS(k2, y);
        for (int i = 0; i < 4; i++)
            y[i] = q[i] + 0.5 * dt * k2[i];
        RHS(k3, y);
        for (int i = 0; i < 4; i++)
            y[i] = q[i] + dt * k3[i];
        RHS(k4, y);
        for (int i = 0; i < 4; i++)
            q[i] += dt / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
#undef RHS
    }
    memset(Q, 0, sizeof(double) * D * D);
    Q[10] = q[0], Q[11] = q[1], Q[14] = q[2], Q[15] = q[3];
}

static void exact_step(double h, int kick_first, double *mean, double *cov) {
    double S[D * D] = {0}, cs[D] = {0}, K[D * D] = {0}, ck[D] = {0}, E[D * D], Q[D * D],
           z[D] = {0};
    for (int i = 0; i < D; i++)
        S[i * D + i] = K[i * D + i] = 1.0;
    S[0 * D + 2] = S[1 * D + 3] = 0.5 * h; /* x += v h/2 */
    for (int i = 0; i < 2; i++) {
        for (int j = 0; j < 2; j++)
            K[(2 + i) * D + j] = -0.5 * h * Km[2 * i + j]; /* v += (f - K x) h/2 */
        ck[2 + i] = 0.5 * h * fv[i];
    }
    ou_step(h, E, Q);
    if (kick_first) {
        affine(K, ck, NULL, mean, cov);
        affine(S, cs, NULL, mean, cov);
        affine(E, z, Q, mean, cov);
        affine(S, cs, NULL, mean, cov);
        affine(K, ck, NULL, mean, cov);
    } else {
        affine(S, cs, NULL, mean, cov);
        affine(K, ck, NULL, mean, cov);
        affine(E, z, Q, mean, cov);
        affine(K, ck, NULL, mean, cov);
        affine(S, cs, NULL, mean, cov);
    }
}

static gp_nd_grid grid_of(int n) {
    gp_nd_grid g;
    gp_error err;
    double lo[D] = {-0.45, -0.65, -0.7, -0.7}, hi[D] = {0.85, 0.65, 0.7, 0.7};
    int nn[D] = {n, n, n, n};
    gp_nd_grid_init(&g, D, lo, hi, nn, &err);
    return g;
}

static double *run(const gp_nd_grid *g, int callbacks, int kick_first, double h, int steps,
                   int threads, int *passes) {
    gp_nd_split_model m;
    kick_ctx kc[2];
    model(&m, callbacks, kick_first, kc);
    gp_nd_split *s = NULL;
    gp_nd_split_phase *ph = NULL;
    gp_error err;
    if (gp_nd_split_plan(&s, g, &m, h, threads, &err) != GP_OK ||
        gp_nd_split_phase_make(s, 0.0, &ph, &err) != GP_OK) {
        fprintf(stderr, "%s\n", err.message);
        return NULL;
    }
    *passes = gp_nd_split_passes(s, NULL);
    double *p = gp_nd_alloc(g, &err), mean[D] = {0.25, 0.05, 0.0, 0.0}, cov[D * D] = {0};
    for (int i = 0; i < D; i++)
        cov[i * D + i] = 0.01;
    gp_nd_gaussian(g, mean, cov, p, threads, &err);
    for (int k = 0; k < steps; k++)
        if (gp_nd_split_step(s, ph, p, &err) != GP_OK) {
            fprintf(stderr, "%s\n", err.message);
            return NULL;
        }
    gp_nd_split_phase_free(ph);
    gp_nd_split_free(s);
    return p;
}

static void test_against_linear_and_exact(int kick_first) {
    gp_nd_grid g = grid_of(32);
    double h = 0.2;
    int steps = 10, pa, pb;
    double *a = run(&g, 1, kick_first, h, steps, 1, &pa);
    double *b = run(&g, 0, kick_first, h, steps, 1, &pb);
    CHECK(a && b);
    if (!a || !b)
        return;
    CHECK(pa == pb);
    double peak = 0.0, diff = 0.0;
    for (long i = 0; i < g.size; i++) {
        peak = fmax(peak, fabs(b[i]));
        diff = fmax(diff, fabs(a[i] - b[i]));
    }
    CHECK(diff <= 1e-13 * peak);
    double mass, mean[D], cov[D * D], em[D] = {0.25, 0.05, 0.0, 0.0}, ec[D * D] = {0};
    gp_error err;
    gp_nd_moments(&g, a, &mass, mean, cov, 1, &err);
    for (int i = 0; i < D; i++)
        ec[i * D + i] = 0.01;
    for (int k = 0; k < steps; k++)
        exact_step(h, kick_first, em, ec);
    double me = 0.0, ce = 0.0;
    for (int i = 0; i < D; i++) {
        me = fmax(me, fabs(mean[i] - em[i]));
        for (int j = 0; j < D; j++)
            ce = fmax(ce, fabs(cov[i * D + j] - ec[i * D + j]) /
                              sqrt(ec[i * D + i] * ec[j * D + j]));
    }
    printf("d = 4, %s, %d passes: callbacks against coefficients %.1e of the peak; against the "
           "split's exact Gaussian: mass - 1 %.1e, means %.1e, covariance %.1e\n",
           kick_first ? "BAOAB" : "ABOBA", pa, diff / peak, mass - 1.0, me, ce);
    CHECK_CLOSE(mass, 1.0, 1e-5); /* what the tails beyond 4.5 sd take out of the box */
    CHECK(me <= 1e-6);
    CHECK(ce <= 2e-4);
    gp_nd_free(a);
    gp_nd_free(b);
}

int main(void) {
    test_against_linear_and_exact(0);
    test_against_linear_and_exact(1);
    gp_nd_grid g = grid_of(16);
    int pa, pb, p1;
    double *a = run(&g, 1, 0, 0.2, 3, 1, &pa), *b = run(&g, 1, 0, 0.2, 3, 2, &p1);
    double *c = run(&g, 1, 1, 0.2, 1, 1, &pb);
    CHECK(a && b && c && memcmp(a, b, sizeof(double) * (size_t)g.size) == 0);
    CHECK(pa < pb);
    gp_nd_free(a);
    gp_nd_free(b);
    gp_nd_free(c);
    /* refused: a kick reading its own row; a kick in the OU block reading the block */
    gp_nd_split_model m;
    kick_ctx kc[2];
    model(&m, 1, 0, kc);
    gp_nd_split *s = NULL;
    gp_error err;
    m.kick_reads[2] = 0x7u;
    CHECK(gp_nd_split_plan(&s, &g, &m, 0.2, 1, &err) == GP_ERR_INVALID && s == NULL);
    m.kick_reads[2] = 0x3u | 0x8u;
    CHECK(gp_nd_split_plan(&s, &g, &m, 0.2, 1, &err) == GP_ERR_INVALID && s == NULL);
    return gp_test_finish("test_nd_split");
}
