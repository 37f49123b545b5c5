/* Monte Carlo of the d-dimensional linear model (gearpi/mc_nd.h): BAOAB steps with an
 * exact Ornstein-Uhlenbeck part, Philox normals keyed by (seed, step, sample), outputs by
 * reductions over fixed blocks of samples combined in block order (histograms by integer
 * counts): the bits do not depend on the thread count. */
#include <math.h>
#include <omp.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/mc_nd.h"
#include "mc/hermite.h"
#include "mc/nd_tally.h"
#include "mc/normal.h"

/* Counter word1 of the step normals (group j of four: GP_MC_ND_STREAM + j); the 2-D
 * kernels use 0 and 1 (normal.h). */
#define GP_MC_ND_STREAM 16u
#define BLOCK 4096   /* samples of one reduction block */
#define STRETCH 64   /* steps between progress reports */
#define MAXD (2 * GP_MC_ND_MAX_DOF)

typedef struct {
    int N;
    int M;                  /* the OU block: the N velocities, and eta with an OU load */
    double h2;              /* h / 2 */
    double E[MAXD * MAXD];  /* e^{-C h} on the block, M x M */
    double L[MAXD * MAXD];  /* Sigma_h = L L^T */
    double S[MAXD * MAXD];  /* Sigma_h */
    double Cb[MAXD * MAXD], Db[MAXD * MAXD]; /* the block's damping and noise, M x M */
    int nI;                 /* mesh forces: n_meshes + N integrals per half step, else 0 */
    const gp_mc_nd_problem *pb;
    gp_mc_rng rng;
} ou_step;

static int threads_of(int threads) { return threads > 0 ? threads : omp_get_max_threads(); }

static void matmul(int n, const double *a, const double *b, double *c) {
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            double s = 0.0;
            for (int k = 0; k < n; k++)
                s += a[i * n + k] * b[k * n + j];
            c[i * n + j] = s;
        }
}

/* e = exp(a), n x n, by scaling and squaring of a degree-18 Taylor polynomial (short: the
 * series stopped at the first term below 1e-18, for the bridge's short pieces). */
static void expm_terms(int n, const double *a, double *e, int shortcut) {
    double norm = 0.0;
    for (int i = 0; i < n; i++) {
        double row = 0.0;
        for (int j = 0; j < n; j++)
            row += fabs(a[i * n + j]);
        norm = fmax(norm, row);
    }
    int s = norm > 0.5 ? (int)ceil(log2(norm / 0.5)) : 0;
    double scale = ldexp(1.0, -s), as[4 * MAXD * MAXD], term[4 * MAXD * MAXD],
           tmp[4 * MAXD * MAXD];
    for (int i = 0; i < n * n; i++)
        as[i] = a[i] * scale;
    for (int i = 0; i < n * n; i++)
        e[i] = term[i] = (i % (n + 1) == 0) ? 1.0 : 0.0;
    for (int k = 1; k <= 18; k++) {
        matmul(n, term, as, tmp);
        double big = 0.0;
        for (int i = 0; i < n * n; i++) {
            term[i] = tmp[i] / k;
            e[i] += term[i];
            const double a = fabs(term[i]);
            big = a > big ? a : big;
        }
        if (shortcut && big < 1e-18)
            break;
    }
    for (int k = 0; k < s; k++) {
        matmul(n, e, e, tmp);
        memcpy(e, tmp, (size_t)(n * n) * sizeof *e);
    }
}

/* The exact OU step of the block over tau: E = e^{-C tau} and its noise covariance S
 * (Van Loan 1978: exp of [[C, D], [0, -C^T]] tau gives [[., G12], [0, G22]], E = G22^T,
 * Sigma = E G12), symmetrised. */
static void ou_exact(const ou_step *o, double tau, double *E, double *S, int shortcut) {
    const int N = o->M, M = 2 * N;
    double blk[4 * MAXD * MAXD], G[4 * MAXD * MAXD], G12[MAXD * MAXD];
    memset(blk, 0, (size_t)(M * M) * sizeof *blk);
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++) {
            blk[i * M + j] = o->Cb[i * N + j] * tau;            /* -A with A = -C */
            blk[i * M + N + j] = o->Db[i * N + j] * tau;        /* Q */
            blk[(N + i) * M + N + j] = -o->Cb[j * N + i] * tau; /* A^T */
        }
    expm_terms(M, blk, G, shortcut);
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++) {
            E[i * N + j] = G[(N + j) * M + N + i];
            G12[i * N + j] = G[i * M + N + j];
        }
    matmul(N, E, G12, S);
    for (int i = 0; i < N; i++) /* symmetrise */
        for (int j = 0; j < i; j++)
            S[i * N + j] = S[j * N + i] = 0.5 * (S[i * N + j] + S[j * N + i]);
}

/* L L^T = S (n x n) with the semidefinite pivots (below 1e-14 of the largest diagonal)
 * set to zero; returns -1 - j if pivot j is negative beyond 1e-12 of it (S not
 * semidefinite), else 0. With clamp, such a pivot is set to zero as well. */
static int cholesky_psd(int n, const double *S, double *L, int clamp) {
    double dmax = 0.0;
    for (int i = 0; i < n; i++)
        dmax = fmax(dmax, S[i * n + i]);
    memset(L, 0, (size_t)(n * n) * sizeof *L);
    for (int j = 0; j < n; j++) {
        double s = S[j * n + j];
        for (int k = 0; k < j; k++)
            s -= L[j * n + k] * L[j * n + k];
        if (s < -1e-12 * dmax && !clamp)
            return -1 - j;
        if (s <= 1e-14 * dmax)
            continue;
        double l = sqrt(s);
        L[j * n + j] = l;
        for (int i = j + 1; i < n; i++) {
            double t = S[i * n + j];
            for (int k = 0; k < j; k++)
                t -= L[i * n + k] * L[j * n + k];
            L[i * n + j] = t / l;
        }
    }
    return 0;
}

/* The block's damping and noise, E = e^{-C h} and a factor L of Sigma_h. */
static gp_status plan(ou_step *o, const gp_mc_nd_problem *pb, gp_error *err) {
    int N0 = pb->dof, ne = pb->ou_lambda > 0.0 ? 1 : 0;
    int N = N0 + ne; /* N: the size of the OU block from here on */
    memset(o, 0, sizeof *o);
    for (int i = 0; i < N0; i++)
        for (int j = 0; j < N0; j++) {
            o->Cb[i * N + j] = pb->C[i * N0 + j];
            o->Db[i * N + j] = pb->D[i * N0 + j];
        }
    if (ne) { /* v_1' = ... + eta, eta' = -lambda eta + noise lambda^2 D */
        o->Cb[0 * N + N0] = -1.0;
        o->Cb[N0 * N + N0] = pb->ou_lambda;
        o->Db[N0 * N + N0] = pb->ou_lambda * pb->ou_lambda * pb->ou_D;
    }
    o->M = N;
    ou_exact(o, pb->dt, o->E, o->S, 0);
    int bad = cholesky_psd(N, o->S, o->L, 0);
    if (bad < 0)
        return gp_error_set(err, GP_ERR_INVALID, "mc nd: the noise intensity D is not "
                            "positive semidefinite (pivot %d)", -bad);
    o->N = N0;
    o->h2 = 0.5 * pb->dt;
    o->pb = pb;
    if (pb->integral) {
        if (pb->n_meshes < 1 || pb->n_meshes > N0 || pb->n_meshes > GP_ND_MAX_MESHES)
            return gp_error_set(err, GP_ERR_INVALID, "mc nd: mesh forces with %d meshes for %d "
                                "velocities", pb->n_meshes, N0);
        for (int m = 0; m < pb->n_meshes; m++)
            if (pb->mesh[m].x_axis < 0 || pb->mesh[m].x_axis >= N0 || !(pb->mesh[m].coast >= 0))
                return gp_error_set(err, GP_ERR_INVALID, "mc nd: mesh %d: coordinate %d, "
                                    "coast %g", m + 1, pb->mesh[m].x_axis, pb->mesh[m].coast);
        o->nI = pb->n_meshes + N0;
    }
    gp_mc_rng_init(&o->rng, pb->seed);
    return GP_OK;
}

/* v += (h/2) F(x), or the nonlinear kicks over [ta, ta + h/2]. */
static void kick(const ou_step *o, const double *x, double *v, double ta) {
    const gp_mc_nd_problem *pb = o->pb;
    int N = o->N;
    for (int i = 0; i < N; i++) {
        if (pb->kick[i]) {
            v[i] += pb->kick[i](x, ta, ta + o->h2, pb->kick_ctx[i]);
            continue;
        }
        double F = pb->f[i];
        for (int j = 0; j < N; j++)
            F -= pb->K[i * N + j] * x[j];
        v[i] += o->h2 * F;
    }
}

/* The OU step of the block: w = E v + the noise n, over z[N .. N + M). */
static void ou_apply(int M, const double *E, const double *n, double *v) {
    double w[MAXD];
    for (int i = 0; i < M; i++) {
        double a = 0.0;
        for (int j = 0; j < M; j++)
            a += E[i * M + j] * v[j];
        w[i] = a + n[i];
    }
    for (int i = 0; i < M; i++)
        v[i] = w[i];
}

/* One BAOAB step of sample s (state z) at step index k; mid (d values, or NULL) receives the
 * state between the two drifts (for the crossing counts). */
static void baoab(const ou_step *o, double *z, long k, uint64_t s, double *mid) {
    int N = o->N, M = o->M;
    double *x = z, *v = z + N, xi[MAXD + 3], w[MAXD];
    double t = o->pb->t0 + (double)k * o->pb->dt;
    for (int j = 0; 4 * j < M; j++)
        gp_mc_normal4(&o->rng, (uint32_t)k, GP_MC_ND_STREAM + (uint32_t)j, s, xi + 4 * j);
    kick(o, x, v, t);
    for (int i = 0; i < N; i++)
        x[i] += o->h2 * v[i];
    if (mid)
        memcpy(mid, x, (size_t)N * sizeof *x);
    for (int i = 0; i < M; i++) { /* the block (v, eta) is contiguous: z[N .. N + M) */
        double a = 0.0;
        for (int j = 0; j < M; j++)
            a += o->E[i * M + j] * v[j];
        for (int j = 0; j <= i; j++)
            a += o->L[i * M + j] * xi[j];
        w[i] = a;
    }
    for (int i = 0; i < M; i++)
        v[i] = w[i];
    for (int i = 0; i < N; i++)
        x[i] += o->h2 * v[i];
    kick(o, x, v, t + o->h2);
}

/* ---- Mesh forces with backlash: tabulated kicks and the steps cut at the kinks ---- */

/* The backlash of mesh m in contact region r (-1 back, 0 separated, +1 drive), extended
 * linearly beyond the region. */
static inline double g_region(double x, int r, double coast) {
    return r > 0 ? x - 1.0 : (r < 0 ? x + coast : 0.0);
}

/* The region of x; on a kink, the side the velocity points to. */
static inline int region_of(double x, double v, double coast) {
    if (x > 1.0 || (x == 1.0 && v >= 0.0))
        return 1;
    if (x < -coast || (x == -coast && v <= 0.0))
        return -1;
    return 0;
}

/* The integrals of the mesh forces' time functions over [ta, tb] (nI values). */
static void integrals(const ou_step *o, double ta, double tb, double *I) {
    const gp_mc_nd_problem *pb = o->pb;
    for (int j = 0; j < o->nI; j++)
        I[j] = pb->integral(j, ta, tb, pb->integral_ctx);
}

/* The kicks at fixed positions x with the regions reg held (NULL: the regions of x): I the
 * integrals of the half. */
static void mesh_kick(const ou_step *o, const double *x, double *v, const int *reg,
                      const double *I) {
    const gp_mc_nd_problem *pb = o->pb;
    const int N = o->N, nm = pb->n_meshes;
    double g[GP_ND_MAX_MESHES];
    for (int m = 0; m < nm; m++) {
        const double xm = x[pb->mesh[m].x_axis], c = pb->mesh[m].coast;
        const int r = reg ? reg[m] : (xm > 1.0 ? 1 : (xm < -c ? -1 : 0));
        g[m] = I[m] * g_region(xm, r, c);
    }
    for (int i = 0; i < N; i++) {
        double F = I[nm + i];
        for (int m = 0; m < nm; m++)
            F -= pb->mesh_coef[i * nm + m] * g[m];
        v[i] += F;
    }
}

/* BAOAB over a piece of length tau with the regions held: kicks I1, I2 (the two halves),
 * the OU step E and its noise n; mid (NULL: not kept) receives the positions between the
 * two drifts. */
static void mesh_piece(const ou_step *o, double *z, const int *reg, const double *I1,
                       const double *I2, double tau, const double *E, const double *n,
                       double *mid) {
    const int N = o->N;
    double *x = z, *v = z + N;
    mesh_kick(o, x, v, reg, I1);
    for (int i = 0; i < N; i++)
        x[i] += 0.5 * tau * v[i];
    if (mid)
        memcpy(mid, x, (size_t)N * sizeof *x);
    ou_apply(o->M, E, n, v);
    for (int i = 0; i < N; i++)
        x[i] += 0.5 * tau * v[i];
    mesh_kick(o, x, v, reg, I2);
}

/* y = S^+ b for S = L L^T with the zero pivots of cholesky_psd left out. */
static void psd_solve(int n, const double *L, const double *b, double *y) {
    double u[MAXD];
    for (int i = 0; i < n; i++) {
        double s = b[i];
        for (int k = 0; k < i; k++)
            s -= L[i * n + k] * u[k];
        u[i] = L[i * n + i] > 0.0 ? s / L[i * n + i] : 0.0;
    }
    for (int i = n - 1; i >= 0; i--) {
        double s = u[i];
        for (int k = i + 1; k < n; k++)
            s -= L[k * n + i] * y[k];
        y[i] = L[i * n + i] > 0.0 ? s / L[i * n + i] : 0.0;
    }
}

/* The Gaussian bridge of the OU noise: the noise n of a piece of length tau (covariance
 * S, factor Lt) cut at theta into na over [0, theta] and nb over [theta, tau], with
 * n = e^{-C (tau - theta)} na + nb: na | n ~ N(P S^+ n, S_theta - P S^+ P^T),
 * P = S_theta e^{-C (tau - theta)}^T, from the fresh normals u. Writes E_theta, and E, S
 * of the rest (tau - theta). */
static void ou_bridge(const ou_step *o, const double *S, const double *Lt, double tau,
                      double theta, const double *n, const double *u, double *Ea, double *na,
                      double *Eb, double *Sb, double *nb) {
    const int M = o->M;
    double Sa[MAXD * MAXD], P[MAXD * MAXD], X[MAXD * MAXD], Lc[MAXD * MAXD], col[MAXD],
        y[MAXD];
    (void)S;
    ou_exact(o, theta, Ea, Sa, 1);
    ou_exact(o, tau - theta, Eb, Sb, 1);
    for (int i = 0; i < M; i++)
        for (int j = 0; j < M; j++) {
            double a = 0.0;
            for (int k = 0; k < M; k++)
                a += Sa[i * M + k] * Eb[j * M + k];
            P[i * M + j] = a;
        }
    for (int i = 0; i < M; i++) { /* X = S^+ P^T, column i from row i of P */
        for (int k = 0; k < M; k++)
            col[k] = P[i * M + k];
        psd_solve(M, Lt, col, y);
        for (int k = 0; k < M; k++)
            X[k * M + i] = y[k];
    }
    double Sc[MAXD * MAXD], mean[MAXD];
    psd_solve(M, Lt, n, y);
    for (int i = 0; i < M; i++) {
        double a = 0.0;
        for (int k = 0; k < M; k++)
            a += P[i * M + k] * y[k];
        mean[i] = a;
        for (int j = 0; j < M; j++) {
            double c = Sa[i * M + j];
            for (int k = 0; k < M; k++)
                c -= P[i * M + k] * X[k * M + j];
            Sc[i * M + j] = c;
        }
    }
    for (int i = 0; i < M; i++)
        for (int j = 0; j < i; j++)
            Sc[i * M + j] = Sc[j * M + i] = 0.5 * (Sc[i * M + j] + Sc[j * M + i]);
    cholesky_psd(M, Sc, Lc, 1);
    for (int i = 0; i < M; i++) {
        double a = mean[i];
        for (int j = 0; j <= i; j++)
            a += Lc[i * M + j] * u[j];
        na[i] = a;
    }
    for (int i = 0; i < M; i++) {
        double a = n[i];
        for (int j = 0; j < M; j++)
            a -= Eb[i * M + j] * na[j];
        nb[i] = a;
    }
}

/* The first kink crossed by the piece from z0 to z1 (length tau) with the regions reg:
 * its offset as a share of the piece in [0, 1) and the mesh and region entered; -1 if none. */
static double first_crossing(const ou_step *o, const double *z0, const double *z1,
                             const int *reg, double tau, int *mesh, int *to) {
    const gp_mc_nd_problem *pb = o->pb;
    const int N = o->N;
    double best = -1.0;
    for (int m = 0; m < pb->n_meshes; m++) {
        const int c = pb->mesh[m].x_axis;
        const double lo = -pb->mesh[m].coast;
        hermite H;
        hermite_init(&H, z0[c], z0[N + c], z1[c], z1[N + c], tau);
        double s = -1.0;
        int r = 0;
        if (reg[m] == 0) {
            const double su = hermite_crossing(&H, 1.0, 1.0);
            const double sd = hermite_crossing(&H, lo, -1.0);
            if (su >= 0.0 && (sd < 0.0 || su <= sd)) {
                s = su;
                r = 1;
            } else if (sd >= 0.0) {
                s = sd;
                r = -1;
            }
        } else { /* leaving drive contact downwards through 1, back contact upwards */
            s = hermite_crossing(&H, reg[m] > 0 ? 1.0 : lo, -(double)reg[m]);
        }
        if (s >= 0.0 && s < 1.0 && (best < 0.0 || s < best)) {
            best = s;
            *mesh = m;
            *to = r;
        }
    }
    return best;
}

/* At most this many crossings are located in one step; beyond, the step's rest is a plain
 * step. */
#define MESH_CROSSINGS_CAP 16
/* Counter word1 of the bridge normals of the j-th cut of a step (group g of four). */
#define GP_MC_ND_BRIDGE_STREAM 256u

/* The crossings counted on the two drifts of a piece of length tau kept: from the
 * positions a over mid to z (tl NULL: none counted). */
static void tally_piece(nd_tally *tl, long s, int th, const double *a, const double *mid,
                        const double *z, double tau) {
    if (!tl)
        return;
    nd_tally_drift(tl, s, th, a, mid, 0.5 * tau);
    nd_tally_drift(tl, s, th, mid, z, 0.5 * tau);
}

/* One BAOAB step of sample s with mesh forces: I the step's two half-step integrals; the
 * crossings on every drift kept are counted in tl (NULL: not counted) by thread th. */
static void mesh_step(const ou_step *o, double *z, long k, uint64_t s, const double *I,
                      nd_tally *tl, int th) {
    const gp_mc_nd_problem *pb = o->pb;
    const int N = o->N, M = o->M, d = N + M, nI = o->nI;
    double xi[MAXD + 3], n[MAXD];
    for (int j = 0; 4 * j < M; j++)
        gp_mc_normal4(&o->rng, (uint32_t)k, GP_MC_ND_STREAM + (uint32_t)j, s, xi + 4 * j);
    for (int i = 0; i < M; i++) {
        double a = 0.0;
        for (int j = 0; j <= i; j++)
            a += o->L[i * M + j] * xi[j];
        n[i] = a;
    }
    int reg[GP_ND_MAX_MESHES];
    for (int m = 0; m < pb->n_meshes; m++) {
        const int c = pb->mesh[m].x_axis;
        reg[m] = region_of(z[c], z[N + c], pb->mesh[m].coast);
    }
    const double t = pb->t0 + (double)k * pb->dt;
    double a = 0.0, tau = pb->dt;
    double E[MAXD * MAXD], S[MAXD * MAXD], Lt[MAXD * MAXD];
    double I1[2 * GP_MC_ND_MAX_DOF], I2[2 * GP_MC_ND_MAX_DOF];
    const double *E_now = o->E, *S_now = o->S, *L_now = o->L, *I1_now = I, *I2_now = I + nI;
    for (int cut = 0;; cut++) {
        double z0[MAXD], mid[MAXD];
        memcpy(z0, z, (size_t)d * sizeof *z0);
        if (pb->unguarded || cut >= MESH_CROSSINGS_CAP) { /* the plain step */
            mesh_piece(o, z, NULL, I1_now, I2_now, tau, E_now, n, mid);
            tally_piece(tl, (long)s, th, z0, mid, z, tau);
            return;
        }
        double y[MAXD];
        memcpy(y, z, (size_t)d * sizeof *y);
        mesh_piece(o, y, reg, I1_now, I2_now, tau, E_now, n, mid);
        int mesh = 0, to = 0;
        double sh = first_crossing(o, z, y, reg, tau, &mesh, &to);
        if (sh < 0.0) {
            memcpy(z, y, (size_t)d * sizeof *z);
            tally_piece(tl, (long)s, th, z0, mid, z, tau);
            return;
        }
        const double theta = sh * tau;
        double u[MAXD + 3], Ea[MAXD * MAXD], na[MAXD], nb[MAXD], Ia1[2 * GP_MC_ND_MAX_DOF],
            Ia2[2 * GP_MC_ND_MAX_DOF];
        for (int j = 0; 4 * j < M; j++)
            gp_mc_normal4(&o->rng, (uint32_t)k, GP_MC_ND_BRIDGE_STREAM + 4u * (uint32_t)cut +
                          (uint32_t)j, s, u + 4 * j);
        double Eb[MAXD * MAXD], Sb[MAXD * MAXD];
        ou_bridge(o, S_now, L_now, tau, theta, n, u, Ea, na, Eb, Sb, nb);
        integrals(o, t + a, t + a + 0.5 * theta, Ia1);
        integrals(o, t + a + 0.5 * theta, t + a + theta, Ia2);
        mesh_piece(o, z, reg, Ia1, Ia2, theta, Ea, na, mid);
        tally_piece(tl, (long)s, th, z0, mid, z, theta);
        reg[mesh] = to;
        a += theta;
        tau -= theta;
        memcpy(E, Eb, (size_t)(M * M) * sizeof *E);
        memcpy(S, Sb, (size_t)(M * M) * sizeof *S);
        cholesky_psd(M, S, Lt, 1);
        memcpy(n, nb, (size_t)M * sizeof *n);
        integrals(o, t + a, t + a + 0.5 * tau, I1);
        integrals(o, t + a + 0.5 * tau, t + pb->dt, I2);
        E_now = E;
        S_now = S;
        L_now = Lt;
        I1_now = I1;
        I2_now = I2;
    }
}

/* The half-step integrals of steps k0 .. k0 + count - 1 (2 nI values per step). */
static void mesh_table(const ou_step *o, long k0, long count, double *tab) {
    const gp_mc_nd_problem *pb = o->pb;
    for (long q = 0; q < count; q++) {
        const double t = pb->t0 + (double)(k0 + q) * pb->dt;
        integrals(o, t, t + o->h2, tab + (size_t)q * 2 * o->nI);
        integrals(o, t + o->h2, t + pb->dt, tab + (size_t)q * 2 * o->nI + o->nI);
    }
}

static gp_status output_steps(const gp_mc_nd_problem *pb, int k, long *steps, gp_error *err);

/* Steps first .. last - 1 of the sample s at z, its crossings counted from step ws on;
 * tab (mesh forces, NULL: none) the half-step integrals from step first on. */
static void advance(const ou_step *o, nd_tally *tl, double *z, long s, long first, long last,
                    long ws, int d, const double *tab) {
    for (long q = first; q < last; q++) {
        if (tab) {
            int count = tl->n_meshes > 0 && q >= ws;
            mesh_step(o, z, q, (uint64_t)s, tab + (size_t)(q - first) * 2 * o->nI,
                      count ? tl : NULL, count ? omp_get_thread_num() : 0);
            continue;
        }
        if (tl->n_meshes <= 0 || q < ws) {
            baoab(o, z, q, (uint64_t)s, NULL);
            continue;
        }
        double a[MAXD + 1], mid[MAXD + 1];
        memcpy(a, z, (size_t)d * sizeof *z);
        memcpy(mid, z, (size_t)d * sizeof *z);
        baoab(o, z, q, (uint64_t)s, mid);
        int th = omp_get_thread_num();
        nd_tally_drift(tl, s, th, a, mid, o->h2);
        nd_tally_drift(tl, s, th, mid, z, o->h2);
    }
}

/* The counting window in steps: rate_window rounded, at least one step. */
static long window_steps(const gp_mc_nd_problem *pb) {
    long w = pb->rate_window > 0 ? (long)llround(pb->rate_window / pb->dt) : 1;
    return w < 1 ? 1 : w;
}

/* The first step of output k's counting window (docs/TRAINS.md): rate_window before its
 * step `target`, cut at the previous output and at the run's first step. */
static long window_start(const gp_mc_nd_problem *pb, int k, long target, long first) {
    long w = window_steps(pb), prev = 0;
    if (k > 0)
        output_steps(pb, k - 1, &prev, NULL);
    long ws = target - w;
    ws = ws > prev ? ws : prev;
    return ws > first ? ws : first;
}

static double spacing(const gp_nd_result *r, int a) {
    return (r->hi[a] - r->lo[a]) / (r->n[a] - 1);
}

/* Bin of coordinate a for value z (bins of width h centred on the points), or -1. */
static long bin(const gp_nd_result *r, int a, double z) {
    double u = floor((z - r->lo[a]) / spacing(r, a) + 0.5);
    return (u >= 0 && u < r->n[a]) ? (long)u : -1;
}

/* The outputs of frame f from the states. */
static gp_status fill_frame(const gp_mc_nd_problem *pb, const double *z, gp_nd_result *r,
                            gp_nd_frame *f, gp_error *err) {
    const int d = r->d, th = threads_of(pb->threads);
    const long S = pb->samples, nb = (S + BLOCK - 1) / BLOCK;
    const int w = d + 2 * d * d;
    double *part = calloc((size_t)nb * w, sizeof *part);
    long *inside = calloc((size_t)nb, sizeof *inside);
    long *cnt = calloc((size_t)th * (r->m1_size + r->m2_size), sizeof *cnt);
    if (!part || !inside || !cnt) {
        free(part);
        free(inside);
        free(cnt);
        return gp_error_set(err, GP_ERR_NOMEM, "mc nd: out of memory for the outputs");
    }
    /* pass 1: sums for the mean, the box count and the histograms */
#pragma omp parallel num_threads(th)
    {
        long *c1 = cnt + (size_t)omp_get_thread_num() * (r->m1_size + r->m2_size);
        long *c2 = c1 + r->m1_size;
#pragma omp for schedule(static)
        for (long b = 0; b < nb; b++) {
            double *p = part + (size_t)b * w;
            for (long s = b * BLOCK; s < S && s < (b + 1) * BLOCK; s++) {
                const double *q = z + (size_t)s * d;
                long ib[MAXD];
                int in = 1;
                for (int a = 0; a < d; a++) {
                    p[a] += q[a];
                    ib[a] = bin(r, a, q[a]);
                    in = in && ib[a] >= 0;
                    if (ib[a] >= 0)
                        c1[r->m1_offset[a] + ib[a]]++;
                }
                inside[b] += in;
                for (int a = 0; a < d; a++)
                    for (int e = a + 1; e < d; e++)
                        if (ib[a] >= 0 && ib[e] >= 0)
                            c2[r->m2_offset[gp_nd_pair_index(d, a, e)] - 0 + ib[a] +
                               (long)r->n[a] * ib[e]]++;
            }
        }
    }
    double mean[MAXD] = {0};
    long in_box = 0;
    for (long b = 0; b < nb; b++) {
        for (int a = 0; a < d; a++)
            mean[a] += part[(size_t)b * w + a];
        in_box += inside[b];
    }
    for (int a = 0; a < d; a++)
        mean[a] /= (double)S;
    /* pass 2: centred products and their squares */
#pragma omp parallel for schedule(static) num_threads(th)
    for (long b = 0; b < nb; b++) {
        double *p = part + (size_t)b * w + d, *p2 = p + d * d;
        memset(p, 0, (size_t)(2 * d * d) * sizeof *p);
        for (long s = b * BLOCK; s < S && s < (b + 1) * BLOCK; s++) {
            const double *q = z + (size_t)s * d;
            for (int a = 0; a < d; a++)
                for (int e = a; e < d; e++) {
                    double y = (q[a] - mean[a]) * (q[e] - mean[e]);
                    p[a * d + e] += y;
                    p2[a * d + e] += y * y;
                }
        }
    }
    double n = (double)S;
    for (int a = 0; a < d; a++)
        for (int e = a; e < d; e++) {
            double s1 = 0.0, s2 = 0.0;
            for (long b = 0; b < nb; b++) {
                s1 += part[(size_t)b * w + d + a * d + e];
                s2 += part[(size_t)b * w + d + d * d + a * d + e];
            }
            double c = S > 1 ? s1 / (n - 1) : 0.0;
            double vq = S > 1 ? fmax(s2 - s1 * s1 / n, 0.0) / (n - 1) : 0.0;
            f->cov[a * d + e] = f->cov[e * d + a] = c;
            f->cov_se[a * d + e] = f->cov_se[e * d + a] = sqrt(vq / n);
        }
    for (int a = 0; a < d; a++) {
        f->mean[a] = mean[a];
        f->mean_se[a] = sqrt(f->cov[a * d + a] / n);
    }
    f->mass = (double)in_box / n;
    f->mass_se = sqrt(f->mass * (1.0 - f->mass) / n);
    /* histograms: integer counts, summed over the threads in any order */
    for (int t = 1; t < th; t++) {
        const long *ct = cnt + (size_t)t * (r->m1_size + r->m2_size);
        for (long i = 0; i < r->m1_size + r->m2_size; i++)
            cnt[i] += ct[i];
    }
    for (int a = 0; a < d; a++) {
        double cell = spacing(r, a);
        for (int i = 0; i < r->n[a]; i++) {
            double c = (double)cnt[r->m1_offset[a] + i];
            f->marginal1[r->m1_offset[a] + i] = c / (n * cell);
            f->marginal1_se[r->m1_offset[a] + i] = sqrt(c * (1.0 - c / n)) / (n * cell);
        }
    }
    for (int a = 0; a < d; a++)
        for (int e = a + 1; e < d; e++) {
            long off = r->m2_offset[gp_nd_pair_index(d, a, e)];
            double cell = spacing(r, a) * spacing(r, e);
            for (long i = 0; i < (long)r->n[a] * r->n[e]; i++) {
                double c = (double)cnt[r->m1_size + off + i];
                f->marginal2[off + i] = c / (n * cell);
                f->marginal2_se[off + i] = sqrt(c * (1.0 - c / n)) / (n * cell);
            }
        }
    free(part);
    free(inside);
    free(cnt);
    return GP_OK;
}

static gp_status output_steps(const gp_mc_nd_problem *pb, int k, long *steps, gp_error *err) {
    double s = (pb->times[k] - pb->t0) / pb->dt;
    long n = (long)llround(s);
    if (!(s > -1e-6) || fabs(s - (double)n) > 1e-6 || (k > 0 && pb->times[k] <= pb->times[k - 1]))
        return gp_error_set(err, GP_ERR_INVALID,
                            "mc nd: output time %.15g is not a whole number of steps dt = %.15g "
                            "after the start %.15g (or the times are not ascending)",
                            pb->times[k], pb->dt, pb->t0);
    *steps = n;
    return GP_OK;
}

static gp_status resume_from(const gp_mc_nd_snapshot *s, gp_nd_result *r, double *z, long nz,
                             gp_error *err) {
    const gp_nd_result *q = s->result;
    if (!q || !s->states || s->n_values != nz || q->d != r->d || s->frames_done < 0 ||
        s->frames_done > r->n_frames || q->n_frames < s->frames_done || !q->has_se)
        return gp_error_set(err, GP_ERR_INVALID, "mc nd: the state to resume from does not fit "
                            "this problem");
    memcpy(z, s->states, (size_t)nz * sizeof *z);
    int d = r->d;
    for (int k = 0; k < s->frames_done; k++) {
        gp_nd_frame *f = &r->frames[k];
        const gp_nd_frame *e = &q->frames[k];
        f->t = e->t;
        f->mass = e->mass;
        f->mass_se = e->mass_se;
        memcpy(f->mean, e->mean, (size_t)d * sizeof(double));
        memcpy(f->mean_se, e->mean_se, (size_t)d * sizeof(double));
        memcpy(f->cov, e->cov, (size_t)d * d * sizeof(double));
        memcpy(f->cov_se, e->cov_se, (size_t)d * d * sizeof(double));
        memcpy(f->marginal1, e->marginal1, (size_t)r->m1_size * sizeof(double));
        memcpy(f->marginal1_se, e->marginal1_se, (size_t)r->m1_size * sizeof(double));
        memcpy(f->marginal2, e->marginal2, (size_t)r->m2_size * sizeof(double));
        memcpy(f->marginal2_se, e->marginal2_se, (size_t)r->m2_size * sizeof(double));
        if (f->mesh_rel && e->mesh_rel && q->n_meshes == r->n_meshes)
            memcpy(f->mesh_rel, e->mesh_rel, (size_t)r->n_meshes * sizeof *f->mesh_rel);
    }
    for (int i = 0; i < q->n_history; i++) {
        gp_status st = gp_nd_result_push_history(r, q->history_t[i], q->history_mass[i], err);
        if (st != GP_OK)
            return st;
    }
    return GP_OK;
}

gp_status gp_mc_nd_run(const gp_mc_nd_problem *pb, const gp_run_control *rc, gp_nd_result *r,
                       gp_error *err) {
    memset(r, 0, sizeof *r);
    if (!pb || pb->dof < 1 || pb->dof > GP_MC_ND_MAX_DOF || pb->samples < 2 || !(pb->dt > 0) ||
        pb->n_times < 1 || !pb->times)
        return gp_error_set(err, GP_ERR_INVALID, "mc nd: bad problem (dof, samples, dt or "
                            "output times)");
    const int d = 2 * pb->dof + (pb->ou_lambda > 0.0 ? 1 : 0), th = threads_of(pb->threads);
    if (d > MAXD)
        return gp_error_set(err, GP_ERR_INVALID, "mc nd: d = %d is more than %d", d, MAXD);
    long total = 0;
    gp_status st = GP_OK;
    for (int k = 0; k < pb->n_times && st == GP_OK; k++)
        st = output_steps(pb, k, &total, err);
    ou_step o;
    if (st != GP_OK || (st = plan(&o, pb, err)) != GP_OK)
        return st;
    const char *names[MAXD];
    for (int a = 0; a < d; a++)
        names[a] = pb->coord[a];
    if ((st = gp_nd_result_init(r, d, pb->n, pb->lo, pb->hi, names, pb->n_times, 1, 0, err)) !=
        GP_OK)
        return st;
    nd_tally tl;
    if (pb->n_meshes > 0 &&
        ((st = gp_nd_result_alloc_meshes(r, pb->n_meshes, pb->mesh, err)) != GP_OK ||
         (st = nd_tally_init(&tl, pb->n_meshes, pb->mesh, pb->samples, th, pb->lo, pb->hi,
                             err)) != GP_OK)) {
        gp_nd_result_free(r);
        return st;
    }
    if (pb->n_meshes <= 0)
        memset(&tl, 0, sizeof tl);
    else
        r->rate_window = (double)window_steps(pb) * pb->dt;
    memcpy(r->method, "mc", 3);
    memcpy(r->scheme, "baoab", 6);
    r->dt = pb->dt;
    r->samples = pb->samples;
    r->seed = pb->seed;
    double w0 = omp_get_wtime();
    const long S = pb->samples, nz = S * d;
    double *z = malloc((size_t)nz * sizeof *z);
    double tab[STRETCH * 2 * 2 * GP_MC_ND_MAX_DOF]; /* the mesh forces' integrals */
    if (!z) {
        nd_tally_free(&tl);
        gp_nd_result_free(r);
        return gp_error_set(err, GP_ERR_NOMEM, "mc nd: out of memory for %ld samples", S);
    }
    long step = 0;
    int done = 0;
    const gp_mc_nd_snapshot *res = rc ? rc->resume : NULL;
    if (res) {
        if ((st = resume_from(res, r, z, nz, err)) != GP_OK)
            goto fail;
        step = res->step;
        done = res->frames_done;
    } else {
#pragma omp parallel for schedule(static) num_threads(th)
        for (long s = 0; s < S; s++) {
            double g[MAXD + 3];
            for (int j = 0; 4 * j < d; j++)
                gp_mc_normal4(&o.rng, (uint32_t)j, GP_MC_STREAM_INITIAL, (uint64_t)s, g + 4 * j);
            for (int a = 0; a < d; a++)
                z[(size_t)s * d + a] = pb->mean0[a] + sqrt(pb->var0[a]) * g[a];
        }
    }
    long last_ck = step, first_step = step;
    for (int k = done; k < pb->n_times; k++) {
        long target = 0;
        output_steps(pb, k, &target, err);
        long ws = window_start(pb, k, target, first_step);
        while (step < target) {
            long next = step + STRETCH < target ? step + STRETCH : target;
            if (step <= ws && ws < next)
                nd_tally_reset(&tl);
            if (o.nI > 0)
                mesh_table(&o, step, next - step, tab);
#pragma omp parallel for schedule(static) num_threads(th)
            for (long s = 0; s < S; s++)
                advance(&o, &tl, z + (size_t)s * d, s, step, next, ws, d,
                        o.nI > 0 ? tab : NULL);
            step = next;
            if (step == target) {
                r->frames[k].t = pb->times[k];
                if (tl.n_meshes > 0)
                    nd_tally_frame(&tl, z, d, pb->times[k], (double)(target - ws) * pb->dt,
                                   &r->frames[k]);
                if ((st = fill_frame(pb, z, r, &r->frames[k], err)) != GP_OK ||
                    (st = gp_nd_result_push_history(r, pb->times[k], r->frames[k].mass, err)) !=
                        GP_OK)
                    goto fail;
                done = k + 1;
            }
            int stop = gp_run_report(rc, step, total, pb->t0 + step * pb->dt, NAN);
            int last = step == total;
            if (rc && rc->checkpoint && !last &&
                (stop || (rc->checkpoint_every > 0 && step - last_ck >= rc->checkpoint_every))) {
                gp_mc_nd_snapshot snap = {step, done, nz, z, r};
                if ((st = rc->checkpoint(rc->checkpoint_ctx, &snap, err)) != GP_OK)
                    goto fail;
                last_ck = step;
            }
            if (stop && !last) {
                st = gp_error_set(err, GP_ERR_INTERRUPTED, "mc nd: stopped at step %ld of %ld",
                                  step, total);
                goto fail;
            }
        }
        if (done == k) {
            r->frames[k].t = pb->times[k];
            if (tl.n_meshes > 0) {
                nd_tally_reset(&tl);
                nd_tally_frame(&tl, z, d, pb->times[k], 0.0, &r->frames[k]);
            }
            if ((st = fill_frame(pb, z, r, &r->frames[k], err)) != GP_OK ||
                (st = gp_nd_result_push_history(r, pb->times[k], r->frames[k].mass, err)) != GP_OK)
                goto fail;
            done = k + 1;
        }
    }
    r->wall_seconds = omp_get_wtime() - w0;
    free(z);
    nd_tally_free(&tl);
    return GP_OK;
fail:
    free(z);
    nd_tally_free(&tl);
    gp_nd_result_free(r);
    return st;
}
