/* The split step of the linear model z' = A z + b + xi on the d-dimensional engine
 * (gearpi/nd.h, docs/NDIM.md, docs/MODELS.md §8.3).
 *
 * Sub-flows, each exact:
 *   R_i(tau), row i's drift with the other coordinates frozen: z_i' = a z_i + g(others),
 *     one map pass along axis i (a shift if a = 0: departure z_i - tau g);
 *   O(h), the Ornstein-Uhlenbeck block S: z_S -> E z_S + eta, E = exp(A_SS h),
 *     eta ~ N(0, Sigma), Sigma = int_0^h e^{A_SS u} B_SS e^{A_SS^T u} du (Van Loan).
 *     With Sigma = L Lambda L^T (LDL^T, the block ordered by greedy pivoting in grid
 *     units) and M = L^-1 E = Lm D Um (LU): z -> L (M z + zeta), zeta ~ N(0, Lambda):
 *     push the density forward by M (row by row: each row's scaling and shears are one
 *     affine map along its axis, Jacobian 1/|D_i|), convolve each axis with
 *     N(0, Lambda_i), push forward by L (unit shears, each a shift constant along
 *     fiber i).
 * A step: R_{o_0}(h/2) .. R_{o_{m-1}}(h/2) O(h) R_{o_{m-1}}(h/2) .. R_{o_0}(h/2); between
 * two steps the half flows of the leading group of mutually commuting rows (the kicks of
 * x'' + C x' + K x = f) are one pass of R(h) each. O(h) is one affine pass per row of the
 * block for M (the scaling and both shears of LU), the convolutions and the shears of
 * L: 3k - 1 passes for a block of k. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/nd.h"
#include "nd/dense.h"
#include "nd/linear_impl.h"


static double linear_offset(const double *z, void *ctx) {
    const struct gp_nd_pass *ps = ctx;
    double s = ps->beta0;
    for (int j = 0; j < GP_ND_MAX_DIM; j++)
        if (ps->coef[j] != 0.0)
            s += ps->coef[j] * z[j];
    return s;
}

gp_status gp_nd_linear_dof(gp_nd_linear *m, int N, const double *C, const double *K,
                           const double *f, const double *D, gp_error *err) {
    if (!m || N < 1 || 2 * N > GP_ND_MAX_DIM || !C || !K || !f || !D)
        return gp_error_set(err, GP_ERR_INVALID, "nd linear: dof %d outside 1..%d", N,
                            GP_ND_MAX_DIM / 2);
    memset(m, 0, sizeof *m);
    int d = 2 * N;
    m->d = d;
    for (int i = 0; i < N; i++) {
        m->A[i * d + N + i] = 1.0; /* x_i' = v_i */
        for (int j = 0; j < N; j++) {
            m->A[(N + i) * d + j] = -K[i * N + j];
            m->A[(N + i) * d + N + j] = -C[i * N + j];
            m->B[(N + i) * d + N + j] = D[i * N + j];
        }
        m->b[N + i] = f[i];
        m->ou[N + i] = 1;
    }
    m->n_order = d;
    for (int i = 0; i < N; i++) {
        m->order[i] = N + i; /* kicks */
        m->order[N + i] = i; /* shifts */
    }
    return GP_OK;
}

/* Row i's flow over tau as a map pass. Returns 0 if the row has no drift of its own. */
static int row_pass(const gp_nd_linear *m, int i, double tau, struct gp_nd_pass *ps) {
    int d = m->d, any = 0;
    memset(ps, 0, sizeof *ps);
    ps->kind = PASS_MAP;
    ps->axis = i;
    double a = m->ou[i] ? 0.0 : m->A[i * d + i], g0 = m->b[i], gc[GP_ND_MAX_DIM] = {0};
    for (int j = 0; j < d; j++) {
        if (j == i || (m->ou[i] && m->ou[j]))
            continue;
        gc[j] = m->A[i * d + j];
        any |= gc[j] != 0.0;
    }
    any |= g0 != 0.0 || a != 0.0;
    /* z_new = e^{a tau} z_old + phi g, phi = (e^{a tau} - 1)/a (tau if a = 0):
     * departure z_old = e^{-a tau} z_new - e^{-a tau} phi g */
    double ea = exp(-a * tau), phi = a != 0.0 ? expm1(a * tau) / a : tau;
    ps->alpha = ea;
    ps->gain = ea;
    ps->beta0 = -ea * phi * g0;
    for (int j = 0; j < d; j++)
        ps->coef[j] = -ea * phi * gc[j];
    return any;
}

static void add_shear(struct gp_nd_pass *list, int *np, int axis, const int *idx, int k,
                      const double *c) {
    struct gp_nd_pass ps;
    memset(&ps, 0, sizeof ps);
    ps.kind = PASS_MAP;
    ps.axis = axis;
    ps.alpha = ps.gain = 1.0;
    int any = 0;
    for (int j = 0; j < k; j++) {
        ps.coef[idx[j]] = -c[j];
        any |= c[j] != 0.0;
    }
    if (any)
        list[(*np)++] = ps;
}

/* The passes of O(h) appended to list. */
static gp_status ou_passes(const gp_nd_linear *m, const double *h_axis, double h,
                           struct gp_nd_pass *list, int *np, gp_error *err) {
    int d = m->d, S[GP_ND_MAX_DIM], k = 0;
    for (int i = 0; i < d; i++)
        if (m->ou[i])
            S[k++] = i;
    if (k == 0)
        return GP_OK;
    enum { NM = GP_ND_MAX_DIM, NM2 = 2 * GP_ND_MAX_DIM };
    double vl[NM2 * NM2] = {0}, F[NM2 * NM2];
    int k2 = 2 * k;
    for (int r = 0; r < k; r++)
        for (int c = 0; c < k; c++) {
            double a = m->A[S[r] * d + S[c]] * h;
            vl[r * k2 + c] = -a;
            vl[(k + r) * k2 + k + c] = m->A[S[c] * d + S[r]] * h; /* A^T */
            vl[r * k2 + k + c] = m->B[S[r] * d + S[c]] * h;
        }
    gp_nd_expm(k2, vl, F);
    double E[NM * NM], F12[NM * NM], Sig[NM * NM];
    for (int r = 0; r < k; r++)
        for (int c = 0; c < k; c++) {
            E[r * k + c] = F[(k + c) * k2 + k + r]; /* F22^T */
            F12[r * k + c] = F[r * k2 + k + c];
        }
    gp_nd_matmul(k, E, F12, Sig);
    for (int r = 0; r < k; r++)
        for (int c = 0; c < r; c++)
            Sig[r * k + c] = Sig[c * k + r] = 0.5 * (Sig[r * k + c] + Sig[c * k + r]);
    /* Order the block so that the LDL^T factor's shears are small in cells: greedy
     * symmetric pivoting on the Schur complement of Sigma in grid units (the coordinate
     * with the widest remaining noise, in cells, first). Without it a coordinate that gets
     * noise only through a coupling (variance O(h^3)) would shear the others by O(1/h). */
    {
        double W[NM * NM], Ep[NM * NM], Sp[NM * NM];
        int perm[NM], used[NM] = {0}, Sold[NM];
        for (int r = 0; r < k; r++)
            for (int c = 0; c < k; c++)
                W[r * k + c] = Sig[r * k + c] / (h_axis[S[r]] * h_axis[S[c]]);
        for (int t = 0; t < k; t++) {
            int best = -1;
            for (int r = 0; r < k; r++)
                if (!used[r] && (best < 0 || W[r * k + r] > W[best * k + best]))
                    best = r;
            perm[t] = best;
            used[best] = 1;
            double piv = W[best * k + best];
            if (piv > 0.0)
                for (int r = 0; r < k; r++)
                    for (int c = 0; c < k; c++)
                        if (!used[r] && !used[c])
                            W[r * k + c] -= W[r * k + best] * W[best * k + c] / piv;
        }
        for (int r = 0; r < k; r++) {
            Sold[r] = S[r];
            for (int c = 0; c < k; c++) {
                Ep[r * k + c] = E[perm[r] * k + perm[c]];
                Sp[r * k + c] = Sig[perm[r] * k + perm[c]];
            }
        }
        for (int r = 0; r < k; r++)
            S[r] = Sold[perm[r]];
        memcpy(E, Ep, sizeof(double) * (size_t)(k * k));
        memcpy(Sig, Sp, sizeof(double) * (size_t)(k * k));
    }
    double L[NM * NM], lam[NM], Li[NM * NM], M[NM * NM], Lm[NM * NM], U[NM * NM];
    if (gp_nd_ldl(k, Sig, 1e-13, L, lam) != 0)
        return gp_error_set(err, GP_ERR_NUMERIC, "nd linear: noise covariance of a step is "
                                                 "not positive semidefinite");
    gp_nd_unit_lower_inverse(k, L, Li);
    gp_nd_matmul(k, Li, E, M);
    if (gp_nd_lu(k, M, Lm, U) != 0)
        return gp_error_set(err, GP_ERR_NUMERIC,
                            "nd linear: the OU block's map has a zero pivot (reorder the "
                            "coordinates)");
    /* Push forward by M = Lm D Um, one affine pass per row in increasing order: row r
     * holds w_r = D_r (z_r + sum_{j>r} Um_rj z_j) - sum_{i<r} Lmi_ri w_i, the rows j > r
     * still old and the rows i < r already new (Lmi = Lm^-1). */
    double Lmi[NM * NM];
    gp_nd_unit_lower_inverse(k, Lm, Lmi);
    for (int r = 0; r < k; r++) {
        double dr = U[r * k + r];
        struct gp_nd_pass ps;
        memset(&ps, 0, sizeof ps);
        ps.kind = PASS_MAP;
        ps.axis = S[r];
        /* departure z_r = w_r / D_r - sum_{j>r} Um_rj z_j + sum_{i<r} Lmi_ri w_i / D_r */
        ps.alpha = 1.0 / dr;
        ps.gain = 1.0 / fabs(dr);
        int any = dr != 1.0;
        for (int j = r + 1; j < k; j++) {
            ps.coef[S[j]] = -U[r * k + j] / dr;
            any |= ps.coef[S[j]] != 0.0;
        }
        for (int i = 0; i < r; i++) {
            ps.coef[S[i]] = Lmi[r * k + i] / dr;
            any |= ps.coef[S[i]] != 0.0;
        }
        if (any)
            list[(*np)++] = ps;
    }
    for (int r = 0; r < k; r++)
        if (lam[r] > 0.0) {
            struct gp_nd_pass ps;
            memset(&ps, 0, sizeof ps);
            ps.kind = PASS_GAUSS;
            ps.axis = S[r];
            ps.sigma = sqrt(lam[r]);
            list[(*np)++] = ps;
        }
    /* push forward by L: z_r += sum_{j<r} L_rj z_j, rows in decreasing order */
    double c[NM];
    for (int r = k - 1; r >= 0; r--) {
        for (int j = 0; j < k; j++)
            c[j] = j < r ? L[r * k + j] : 0.0;
        add_shear(list, np, S[r], S, k, c);
    }
    return GP_OK;
}

/* Rows i and k commute when neither's flow reads the other's coordinate. */
static int rows_commute(const gp_nd_linear *m, int i, int k) {
    int d = m->d;
    int ik = !(m->ou[i] && m->ou[k]) && m->A[i * d + k] != 0.0;
    int ki = !(m->ou[i] && m->ou[k]) && m->A[k * d + i] != 0.0;
    return !ik && !ki;
}

gp_status gp_nd_step_plan(gp_nd_step *s, const gp_nd_grid *g, const gp_nd_linear *m, double h,
                          gp_error *err) {
    if (!s || !g || !m || m->d != g->d || !(h > 0.0) || !isfinite(h) || m->n_order < 0 ||
        m->n_order > m->d)
        return gp_error_set(err, GP_ERR_INVALID,
                            "nd step: needs a grid and a model of the same dimension and h > 0");
    memset(s, 0, sizeof *s);
    int d = m->d;
    for (int i = 0; i < d; i++)
        for (int j = 0; j < d; j++)
            if (m->B[i * d + j] != 0.0 && !(m->ou[i] && m->ou[j]))
                return gp_error_set(err, GP_ERR_INVALID,
                                    "nd step: coordinate %d has noise but is not in the OU "
                                    "block",
                                    m->B[i * d + j] != 0.0 && !m->ou[i] ? i : j);
    int seen[GP_ND_MAX_DIM] = {0};
    for (int k = 0; k < m->n_order; k++) {
        int i = m->order[k];
        if (i < 0 || i >= d || seen[i]++)
            return gp_error_set(err, GP_ERR_INVALID, "nd step: order lists row %d twice or "
                                                     "outside 0..d-1", i);
    }
    for (int i = 0; i < d; i++) {
        struct gp_nd_pass probe;
        if (!seen[i] && row_pass(m, i, h, &probe))
            return gp_error_set(err, GP_ERR_INVALID,
                                "nd step: row %d has a drift outside the OU block but is not "
                                "in the order",
                                i);
    }
    memset(s, 0, sizeof *s);
    /* join, head and tail: the g rows of the leading group each; the body: the other
     * m - g rows twice and 3k - 1 for the OU block: g + 2m + 3k - 1 <= 6d - 1 in all */
    int cap = 7 * d + 1;
    s->pass = calloc((size_t)cap, sizeof *s->pass);
    if (!s->pass)
        return gp_error_set(err, GP_ERR_NOMEM, "nd step: out of memory");
    s->grid = *g;
    s->model = *m;
    s->h = h;
    /* the leading group of mutually commuting rows: between two steps its two half
     * flows R(h/2) R(h/2) of each row become one R(h) */
    int group = 0;
    while (group < m->n_order) {
        int ok = 1;
        for (int k = 0; k < group; k++)
            ok &= rows_commute(m, m->order[k], m->order[group]);
        if (!ok)
            break;
        group++;
    }
    int np = 0;
    struct gp_nd_pass ps;
    for (int k = 0; k < group; k++) /* join */
        if (row_pass(m, m->order[k], h, &ps))
            s->pass[np++] = ps;
    s->n_join = np;
    for (int k = 0; k < group; k++) /* head */
        if (row_pass(m, m->order[k], 0.5 * h, &ps))
            s->pass[np++] = ps;
    int body0 = np;
    for (int k = group; k < m->n_order; k++)
        if (row_pass(m, m->order[k], 0.5 * h, &ps))
            s->pass[np++] = ps;
    gp_status st = ou_passes(m, g->h, h, s->pass, &np, err);
    if (st != GP_OK) {
        gp_nd_step_free(s);
        return st;
    }
    for (int k = m->n_order - 1; k >= group; k--)
        if (row_pass(m, m->order[k], 0.5 * h, &ps))
            s->pass[np++] = ps;
    s->n_body = np - body0;
    for (int k = group - 1; k >= 0; k--) /* tail */
        if (row_pass(m, m->order[k], 0.5 * h, &ps))
            s->pass[np++] = ps;
    s->n_pass = np;
    s->per_step = s->n_join + s->n_body;
    return GP_OK;
}

void gp_nd_step_free(gp_nd_step *s) {
    if (!s)
        return;
    free(s->pass);
    memset(s, 0, sizeof *s);
}

static gp_status run_pass(const gp_nd_step *s, const struct gp_nd_pass *ps, double *p,
                          int threads, gp_error *err) {
    if (ps->kind == PASS_GAUSS)
        return gp_nd_pass_gauss(&s->grid, p, ps->axis, ps->sigma, threads, err);
    int any = 0;
    for (int j = 0; j < GP_ND_MAX_DIM; j++)
        any |= ps->coef[j] != 0.0;
    return gp_nd_pass_map(&s->grid, p, ps->axis, ps->alpha, ps->gain,
                          any || ps->beta0 != 0.0 ? linear_offset : NULL, (void *)ps, threads,
                          err);
}

static gp_status run_range(const gp_nd_step *s, int from, int count, double *p, int threads,
                           gp_error *err) {
    for (int k = from; k < from + count; k++) {
        gp_status st = run_pass(s, &s->pass[k], p, threads, err);
        if (st != GP_OK)
            return st;
    }
    return GP_OK;
}

gp_status gp_nd_step_run(const gp_nd_step *s, double *p, long steps, int threads,
                         gp_error *err) {
    if (!s || !s->pass || !p || steps < 0)
        return gp_error_set(err, GP_ERR_INVALID, "nd step: not planned, or steps < 0");
    if (steps == 0)
        return GP_OK;
    int nj = s->n_join, head = nj, body = 2 * nj, tail = 2 * nj + s->n_body;
    gp_status st = run_range(s, head, nj, p, threads, err);
    for (long t = 0; st == GP_OK && t < steps; t++) {
        st = run_range(s, body, s->n_body, p, threads, err);
        if (st == GP_OK)
            st = t + 1 < steps ? run_range(s, 0, nj, p, threads, err)
                               : run_range(s, tail, nj, p, threads, err);
    }
    return st;
}
