/* Anderson acceleration of one period of the path-integration scheme (Walker & Ni,
 * "Anderson acceleration for fixed-point iterations", SIAM J. Numer. Anal. 49 (2011)), for
 * the periodic steady state of steady.c, and the Ritz values of the period map's Jacobian
 * from the iteration's differences (Rayleigh-Ritz on their span), whose eigenvalues of a
 * small dense matrix ARPACK computes. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pi/steady/arpack.h"
#include "pi/steady/steady_impl.h"

/* The sweeps over a density's values go over blocks of BLOCK values (a block of each of the
 * m columns stays in cache while it is used); elementwise ones on the threads when a
 * density has more than PARALLEL_MIN values. Every value's arithmetic and every sum's order
 * are those of one plain loop per column: the bits depend neither on the blocks nor on the
 * threads. */
#define BLOCK 2048
#define PARALLEL_MIN 65536


/* ---- eigenvalues of a small dense matrix ------------------------------------------- */

/* The eigenvalues of largest modulus of the dense m x m matrix B (column-major), by ARPACK
 * with the basis the whole space (ncv = m: the Arnoldi factorisation is then a similarity
 * transformation and its Ritz values are B's eigenvalues), from a fixed start vector (the
 * values' last bits do not depend on earlier ARPACK calls). At most want (<= m - 2) of them
 * into re, im, largest modulus first; returns how many (0 if ARPACK failed). */
static int dense_eigenvalues(const double *B, int m, int want, double *re, double *im) {
    gp_fint N = m, nev = want, ncv = m, ldv = m, lworkl = 3 * m * m + 6 * m, ido = 0, ainfo = 1;
    gp_fint iparam[11] = {0}, ipntr[14] = {0};
    if (want < 1 || want > m - 2)
        return 0;
    double tol = 0.0;
    iparam[0] = 1, iparam[2] = 300, iparam[6] = 1;
    double *resid = malloc((size_t)m * sizeof *resid), *v = malloc((size_t)m * m * sizeof *v);
    double *workd = malloc(3 * (size_t)m * sizeof *workd);
    double *workl = malloc((size_t)lworkl * sizeof *workl);
    double *workev = malloc(3 * (size_t)m * sizeof *workev), z[1];
    gp_fint *select = calloc((size_t)m, sizeof *select);
    double dr[GP_STEADY_MAX_EV + 2], di[GP_STEADY_MAX_EV + 2];
    int got = 0;
    if (!resid || !v || !workd || !workl || !workev || !select || want > GP_STEADY_MAX_EV)
        goto done;
    gp_arpack_start(resid, m); /* info = 1: our start vector, not ARPACK's random state */
    for (;;) {
        dnaupd_(&ido, "I", &N, "LM", &nev, &tol, resid, &ncv, v, &ldv, iparam, ipntr, workd,
                workl, &lworkl, &ainfo, 1, 2);
        if (ido != -1 && ido != 1)
            break;
        const double *x = workd + ipntr[0] - 1;
        double *y = workd + ipntr[1] - 1;
        for (int i = 0; i < m; i++) {
            double a = 0.0;
            for (int j = 0; j < m; j++)
                a += B[(size_t)j * m + i] * x[j];
            y[i] = a;
        }
    }
    if (ainfo != 0)
        goto done;
    gp_fint rvec = 0, einfo = 0, ldz = 1;
    double sigmar = 0.0, sigmai = 0.0;
    dneupd_(&rvec, "A", select, dr, di, z, &ldz, &sigmar, &sigmai, workev, "I", &N, "LM", &nev,
            &tol, resid, &ncv, v, &ldv, iparam, ipntr, workd, workl, &lworkl, &einfo, 1, 1, 2);
    if (einfo != 0)
        goto done;
    got = (int)iparam[4];
    if (got > want + 1)
        got = want + 1;
    /* largest modulus first (a conjugate pair: positive imaginary part first) */
    for (int i = 1; i < got; i++)
        for (int j = i; j > 0; j--) {
            double ma = hypot(dr[j - 1], di[j - 1]), mb = hypot(dr[j], di[j]);
            if (mb > ma || (mb == ma && di[j] > di[j - 1])) {
                double t = dr[j - 1];
                dr[j - 1] = dr[j], dr[j] = t;
                t = di[j - 1];
                di[j - 1] = di[j], di[j] = t;
            } else
                break;
        }
    for (int i = 0; i < got; i++)
        re[i] = dr[i], im[i] = di[i];
done:
    free(resid);
    free(v);
    free(workd);
    free(workl);
    free(workev);
    free(select);
    return got;
}

/* The least-squares coefficients of sqrt(w) v on the factored columns sqrt(w) dX = Q R
 * (Q n x m, R m x m row-major, leading dimension ld; sw = sqrt(w)): out = R^-1 Q^T (sw v),
 * m values. */
static void qr_least_squares(const double *Q, const double *R, int ld, int n, int m,
                             const double *sw, const double *v, double *out) {
    /* the m dot products in one sweep over blocks of the columns (each summed in the order
     * i = 0, 1, ... as by a loop of its own: the same bits, a third of the memory traffic) */
    for (int l = 0; l < m; l++)
        out[l] = 0.0;
    for (int i0 = 0; i0 < n; i0 += BLOCK) {
        int i1 = i0 + BLOCK < n ? i0 + BLOCK : n;
        for (int l = 0; l < m; l++) {
            const double *ql = Q + (size_t)l * n;
            double d = out[l];
            for (int i = i0; i < i1; i++)
                d += ql[i] * sw[i] * v[i];
            out[l] = d;
        }
    }
    for (int l = m - 1; l >= 0; l--) {
        double r = out[l];
        for (int k = l + 1; k < m; k++)
            r -= R[(size_t)l * ld + k] * out[k];
        out[l] = r / R[(size_t)l * ld + l];
    }
}

/* Ritz values of the period map's Jacobian J from the iteration's differences: the columns
 * dX_j of the iterates and dG_j = J dX_j (to first order) of their images;
 * B = argmin || sqrt(w) (dG - dX B) ||, i.e. B = R^-1 Q^T sqrt(w) dG with sqrt(w) dX = Q R,
 * represents J on span dX (Rayleigh-Ritz); sw = sqrt(w) of the point weights. cols: the m
 * stored columns' indices; Q, R scratch (n x m, m x m, leading dimension ld). Up to want
 * eigenvalues of B into re, im. */
static int ritz_from_differences(const double *sw, int n, const double *dX, const double *dG,
                                 const int *cols, int m, double *Q, double *R, int ld,
                                 int want, double *re, double *im) {
    int kept = 0, idx[64];
    if (m > 64)
        m = 64;
    for (int j = 0; j < m; j++) {
        const double *dx = dX + (size_t)cols[j] * n;
        double *q = Q + (size_t)kept * n, norm0 = 0.0;
        for (int i = 0; i < n; i++) {
            q[i] = sw[i] * dx[i];
            norm0 += q[i] * q[i];
        }
        for (int l = 0; l < kept; l++) {
            const double *ql = Q + (size_t)l * n;
            double d = 0.0;
            for (int i = 0; i < n; i++)
                d += ql[i] * q[i];
            R[(size_t)l * ld + kept] = d;
            for (int i = 0; i < n; i++)
                q[i] -= d * ql[i];
        }
        double nq = 0.0;
        for (int i = 0; i < n; i++)
            nq += q[i] * q[i];
        if (!(nq > 1e-16 * norm0) || !(nq > 0.0))
            continue;
        nq = sqrt(nq);
        for (int i = 0; i < n; i++)
            q[i] /= nq;
        R[(size_t)kept * ld + kept] = nq;
        idx[kept++] = cols[j];
    }
    if (kept < 3)
        return 0;
    double *B = malloc((size_t)kept * kept * sizeof *B);
    int got = 0;
    if (B) {
        for (int j = 0; j < kept; j++) /* column j of B: R^-1 Q^T sqrt(w) dG_j */
            qr_least_squares(Q, R, ld, n, kept, sw, dG + (size_t)idx[j] * n,
                             B + (size_t)j * kept);
        got = dense_eigenvalues(B, kept, want < kept - 2 ? want : kept - 2, re, im);
    }
    free(B);
    return got;
}

/* ---- Anderson acceleration of the scheme's own period ------------------------------- */


/* sqrt(w) dF = Q R with the columns oldest first (m of them; Q n x m, R m x m row-major
 * with leading dimension ld) and their images dG (n x m). Delete the oldest: R without its
 * first column is upper Hessenberg; Givens rotations of rows j, j+1 make it triangular
 * again and the same rotations combine columns j, j+1 of Q (Q R is unchanged); the last row
 * of R and column of Q are then zero and dropped, and dG shifts down by one. O(m n). */
static void qr_drop_oldest(double *Q, double *R, double *dG, int n, int m, int ld) {
    for (int i = 0; i < m; i++)
        for (int j = 0; j + 1 < m; j++)
            R[(size_t)i * ld + j] = R[(size_t)i * ld + j + 1];
    for (int j = 0; j + 1 < m; j++) {
        double a = R[(size_t)j * ld + j], b = R[(size_t)(j + 1) * ld + j], r = hypot(a, b);
        double c = r > 0.0 ? a / r : 1.0, sn = r > 0.0 ? b / r : 0.0;
        for (int l = j; l + 1 < m; l++) {
            double u = R[(size_t)j * ld + l], v = R[(size_t)(j + 1) * ld + l];
            R[(size_t)j * ld + l] = c * u + sn * v;
            R[(size_t)(j + 1) * ld + l] = -sn * u + c * v;
        }
        double *qa = Q + (size_t)j * n, *qb = Q + (size_t)(j + 1) * n;
#pragma omp parallel for schedule(static) if (n > PARALLEL_MIN)
        for (int i = 0; i < n; i++) {
            double u = qa[i], v = qb[i];
            qa[i] = c * u + sn * v;
            qb[i] = -sn * u + c * v;
        }
    }
    memmove(dG, dG + n, (size_t)(m - 1) * (size_t)n * sizeof *dG);
}

/* Append sw df (sw = sqrt(w)) as the newest column m of Q R (Gram-Schmidt, twice: Giraud et al.,
 * Numer. Math. 101 (2005)); 0 (nothing appended) if it is nearly in the span of the others
 * (its orthogonal part below 1e-8 of its norm). O(m n). */
static int qr_append(double *Q, double *R, int n, int m, int ld, const double *sw,
                     const double *df) {
    double *q = Q + (size_t)m * n, norm0 = 0.0;
    for (int i = 0; i < n; i++) {
        q[i] = sw[i] * df[i];
        norm0 += q[i] * q[i];
    }
    for (int j = 0; j < m; j++)
        R[(size_t)j * ld + m] = 0.0;
    for (int pass = 0; pass < 2; pass++)
        for (int j = 0; j < m; j++) {
            const double *qj = Q + (size_t)j * n;
            double d = 0.0;
            for (int i = 0; i < n; i++)
                d += qj[i] * q[i];
            R[(size_t)j * ld + m] += d;
#pragma omp parallel for schedule(static) if (n > PARALLEL_MIN)
            for (int i = 0; i < n; i++)
                q[i] -= d * qj[i];
        }
    double nq = 0.0;
    for (int i = 0; i < n; i++)
        nq += q[i] * q[i];
    if (!(nq > 1e-16 * norm0) || !(nq > 0.0))
        return 0;
    nq = sqrt(nq);
    for (int i = 0; i < n; i++)
        q[i] /= nq;
    R[(size_t)m * ld + m] = nq;
    return 1;
}

/* The fixed point of G(x) = S x / mass(S x), S one period of the scheme's own steps (the
 * spline's clipping included, the region emptied), by Anderson acceleration (Anderson, J.
 * ACM 12 (1965); the form of Walker & Ni, SIAM J. Numer. Anal. 49 (2011), mixing 1):
 * f_k = G(x_k) - x_k, and x_{k+1} = G(x_k) - sum_j gamma_j dG_j with gamma the least-squares
 * fit of f_k by the last `depth` differences dF_j = f_j - f_{j-1} (dG_j likewise), in the
 * quadrature-weighted 2-norm. For a linear G it is GMRES on the residual equation in all
 * but name (Walker & Ni, Theorem 2.2), so it can stop after any application, unlike a
 * restarted Arnoldi cycle. The least squares is solved by a QR factorisation of the
 * differences updated as they come and go (Walker & Ni §3): a difference nearly in the
 * span of the older ones is left out, and the oldest are dropped while the factor's
 * diagonal spans more than 1e8 (their conditioning safeguard). x (n, mass 1) is the start
 * and the last iterate on return; y receives S x of it; *res its residual ||S x - lambda
 * x||_1 / ||x||_1 (lambda = mass ratio, *ratio); stops at tol or after max_apps
 * applications. With n_ritz: up to want Ritz values of G's Jacobian (ritz_from_differences)
 * from the first GP_STEADY_RITZ_MAX differences of the iterates. */
gp_status gp_steady_anderson(gp_steady_solve *s, double *x, double *y, int depth, long max_apps,
                             double *ratio, double *res, long *apps, int want, double *ritz_re,
                             double *ritz_im, int *n_ritz, gp_error *err) {
    int n = s->n;
    const double *w = s->w;
    size_t nd = (size_t)n * (size_t)depth;
    double *dG = malloc(nd * sizeof *dG), *Q = malloc(nd * sizeof *Q);
    double *fp = malloc((size_t)n * sizeof *fp), *gp = malloc((size_t)n * sizeof *gp);
    double *f = malloc((size_t)n * sizeof *f), *df = malloc((size_t)n * sizeof *df);
    double *R = malloc((size_t)depth * (size_t)depth * sizeof *R);
    double *gam = malloc((size_t)depth * sizeof *gam);
    double *sw = malloc((size_t)n * sizeof *sw); /* sqrt(w), once */
    double *recX = NULL, *recG = NULL, *recQ = NULL, *recR = NULL;
    gp_status st = GP_OK;
    *res = INFINITY;
    *ratio = NAN;
    *apps = 0;
    if (!dG || !Q || !fp || !gp || !f || !df || !R || !gam || !sw) {
        st = gp_error_set(err, GP_ERR_NOMEM, "steady state: out of memory (Anderson, %d x %d)",
                          n, depth);
        goto done;
    }
    for (int i = 0; i < n; i++)
        sw[i] = sqrt(w[i]);
    int m = 0; /* differences in the factorisation, oldest first */
    int nrec = 0;
    double first_dx = 0.0;
    if (n_ritz) {
        *n_ritz = 0;
        size_t nr = (size_t)n * GP_STEADY_RITZ_MAX;
        recX = malloc(nr * sizeof *recX), recG = malloc(nr * sizeof *recG);
        recQ = malloc(nr * sizeof *recQ);
        recR = malloc((size_t)GP_STEADY_RITZ_MAX * GP_STEADY_RITZ_MAX * sizeof *recR);
        if (!recX || !recG || !recQ || !recR) {
            st = gp_error_set(err, GP_ERR_NOMEM, "steady state: out of memory (Ritz record)");
            goto done;
        }
    }
    int have_prev = 0; /* fp, gp hold the last residual and image */
    long k0 = 0;
    const gp_steady_anderson_state *rs = s->anderson_resume;
    if (rs) { /* a resumed solve: the iterate, and the history when it was kept */
        k0 = rs->k;
        if (rs->x != x)
            memcpy(x, rs->x, (size_t)n * sizeof *x);
        if (rs->have_prev && rs->depth == depth && rs->m <= depth && rs->n == n) {
            size_t nm = (size_t)n * (size_t)rs->m;
            memcpy(fp, rs->fp, (size_t)n * sizeof *fp);
            memcpy(gp, rs->gp, (size_t)n * sizeof *gp);
            if (rs->m > 0) {
                memcpy(Q, rs->Q, nm * sizeof *Q);
                memcpy(dG, rs->dG, nm * sizeof *dG);
                memcpy(R, rs->R, (size_t)depth * (size_t)depth * sizeof *R);
            }
            m = rs->m;
            have_prev = 1;
        }
        *apps = k0;
    }
    s->expected = s->info->applications + (max_apps - k0);
    for (long k = k0; k < max_apps; k++) {
        gp_steady_measure mp;
        st = gp_steady_measured_period(s, x, NAN, y, 0, &mp, err);
        if (st != GP_OK)
            goto done;
        (*apps)++;
        if (!mp.ok) {
            st = gp_error_set(err, GP_ERR_NUMERIC,
                              "steady state: Anderson: the mass after application %ld is %g",
                              k + 1, mp.mass_out);
            goto done;
        }
        *ratio = mp.ratio;
        *res = mp.residual;
        if (*res <= s->o->tol || k + 1 == max_apps)
            break;
        for (int i = 0; i < n; i++) { /* g = y / mass (in y), f = g - x */
            y[i] /= mp.mass_out;
            f[i] = y[i] - x[i];
        }
        if (have_prev) {
            /* the record for the Ritz values: the first GP_STEADY_RITZ_MAX differences of the iterates
             * down to 1e-6 of the first (below that, rounding and the last changes of the
             * clipping pattern would enter) */
            double nx = 0.0;
            for (int i = 0; i < n; i++) {
                df[i] = f[i] - fp[i];
                double d = (y[i] - gp[i]) - df[i];
                nx += w[i] * d * d;
            }
            nx = sqrt(nx);
            if (n_ritz && nrec == 0)
                first_dx = nx;
            if (n_ritz && nrec < GP_STEADY_RITZ_MAX && nx >= 1e-6 * first_dx) {
                double *rx = recX + (size_t)nrec * n, *rg = recG + (size_t)nrec * n;
                for (int i = 0; i < n; i++) {
                    rg[i] = y[i] - gp[i];
                    rx[i] = rg[i] - df[i];
                }
                nrec++;
            }
            if (m == depth) {
                qr_drop_oldest(Q, R, dG, n, m, depth);
                m--;
            }
            if (qr_append(Q, R, n, m, depth, sw, df)) {
                double *dg = dG + (size_t)m * n;
                for (int i = 0; i < n; i++)
                    dg[i] = y[i] - gp[i];
                m++;
            }
            for (;;) { /* conditioning: the diagonal of R within 1e8 */
                double lo = INFINITY, hi = 0.0;
                for (int j = 0; j < m; j++) {
                    double d = fabs(R[(size_t)j * depth + j]);
                    lo = fmin(lo, d), hi = fmax(hi, d);
                }
                if (m <= 1 || hi <= 1e8 * lo)
                    break;
                qr_drop_oldest(Q, R, dG, n, m, depth);
                m--;
            }
        }
        memcpy(fp, f, (size_t)n * sizeof *fp);
        memcpy(gp, y, (size_t)n * sizeof *gp);
        have_prev = 1;
        qr_least_squares(Q, R, depth, n, m, sw, f, gam); /* gamma = R^-1 Q^T sqrt(w) f */
        /* x = g - sum gamma_l dG_l, at mass 1 */
        /* element by element in the order l = 0, 1, ... (the same bits as a sweep per
         * difference), on blocks of elements in parallel */
#pragma omp parallel for schedule(static) if (n > PARALLEL_MIN)
        for (int i0 = 0; i0 < n; i0 += BLOCK) {
            int i1 = i0 + BLOCK < n ? i0 + BLOCK : n;
            memcpy(x + i0, y + i0, (size_t)(i1 - i0) * sizeof *x);
            for (int l = 0; l < m; l++) {
                const double *dg = dG + (size_t)l * n;
                for (int i = i0; i < i1; i++)
                    x[i] -= gam[l] * dg[i];
            }
        }
        double mx = gp_steady_mass_of(w, x, n);
        if (!(mx > 0.0)) {
            st = gp_error_set(err, GP_ERR_NUMERIC, "steady state: Anderson: iterate of mass %g",
                              mx);
            goto done;
        }
        for (int i = 0; i < n; i++)
            x[i] /= mx;
        if (s->anderson_hook) { /* a period boundary: the state for a checkpoint */
            gp_steady_anderson_state a = {k + 1, m, depth, n, x, fp, gp, Q, dG, R, 1};
            if ((st = s->anderson_hook(s->anderson_hook_ctx, &a, err)) != GP_OK)
                goto done;
        }
    }
    if (n_ritz && nrec >= 3) {
        int cols[GP_STEADY_RITZ_MAX];
        for (int j = 0; j < nrec; j++)
            cols[j] = j;
        *n_ritz = ritz_from_differences(sw, n, recX, recG, cols, nrec, recQ, recR,
                                        GP_STEADY_RITZ_MAX, want, ritz_re, ritz_im);
    }
done:
    free(dG);
    free(Q);
    free(fp);
    free(gp);
    free(f);
    free(df);
    free(R);
    free(gam);
    free(sw);
    free(recX);
    free(recG);
    free(recQ);
    free(recR);
    return st;
}

