/* Periodic orbits and their Floquet multipliers (lyapunov.h, gp_periodic_orbit): Newton's
 * method on F(y) = P(y) - y, P the p-period map of the noise-free hybrid flow; its Jacobian
 * dF = M - I, with the monodromy matrix M = dP/dy carried by the variational flow
 * (lyapunov_flow.c, saltation matrices included). The multipliers are the eigenvalues of M
 * at the fixed point (for d = 2 the roots of mu^2 - tr M mu + det M). A multiplier that
 * crosses -1 as a parameter moves is a period-doubling bifurcation (Guckenheimer & Holmes,
 * Nonlinear Oscillations, Dynamical Systems and Bifurcations of Vector Fields, Springer
 * 1983, §3.5). */
#include <math.h>
#include <string.h>

#include "gearpi/det_nd.h"
#include "gearpi/lyapunov.h"
#include "det/det_impl.h"

#define MAX_NEWTON 50

/* P(y) and M at y (row-major d x d): the state and tangents after p periods from t0. */
static gp_status period_map(gp_var_flow_fn flow, const void *ctx, const gp_var_state *s0,
                            double T, const gp_flow_opts *o, double t0, int p, const double *y,
                            double *Py, double *M, gp_error *err) {
    const int d = s0->dim;
    gp_var_state s = *s0;
    s.k = d;
    memset(s.tangent, 0, sizeof s.tangent);
    for (int i = 0; i < d; i++) {
        s.y[i] = y[i];
        s.tangent[i * d + i] = 1.0;
    }
    for (int k = 0; k < p; k++) {
        gp_var_record rec;
        gp_status st = flow(ctx, o, t0 + k * T, t0 + (k + 1) * T, &s, &rec, err);
        if (st != GP_OK)
            return st;
        if (rec.sticks > 0)
            return gp_error_set(err, GP_ERR_NUMERIC,
                                "periodic orbit: the trajectory sticks to a wall (the period "
                                "map is constant there)");
    }
    /* column j of the tangent matrix is dP/dy_j: M row-major */
    for (int i = 0; i < d; i++) {
        Py[i] = s.y[i];
        for (int j = 0; j < d; j++)
            M[i * d + j] = s.tangent[j * d + i];
    }
    return GP_OK;
}

static void eigenvalues(const double *M, double *re, double *im) {
    const double tr = M[0] + M[3], det = M[0] * M[3] - M[1] * M[2];
    const double disc = 0.25 * tr * tr - det;
    if (disc >= 0) {
        const double r = sqrt(disc), h = 0.5 * tr;
        /* the root of larger modulus without cancellation, the other from the product */
        const double big = h >= 0 ? h + r : h - r;
        re[0] = big;
        re[1] = big != 0 ? det / big : 0.0;
        im[0] = im[1] = 0.0;
    } else {
        re[0] = re[1] = 0.5 * tr;
        im[0] = sqrt(-disc);
        im[1] = -im[0];
    }
}

/* Solve (M - I) dy = r for d > 2 by Gaussian elimination with partial pivoting; nonzero if
 * a pivot is below 1e-14 of the largest entry (a multiplier 1). */
static int solve_shifted(int d, const double *M, const double *r, double *dy) {
    double a[GP_LYAP_MAX_DIM][GP_LYAP_MAX_DIM + 1], big = 0.0;
    for (int i = 0; i < d; i++) {
        for (int j = 0; j < d; j++) {
            a[i][j] = M[i * d + j] - (i == j ? 1.0 : 0.0);
            big = fmax(big, fabs(a[i][j]));
        }
        a[i][d] = r[i];
    }
    for (int c = 0; c < d; c++) {
        int piv = c;
        for (int i = c + 1; i < d; i++)
            if (fabs(a[i][c]) > fabs(a[piv][c]))
                piv = i;
        if (!(fabs(a[piv][c]) > 1e-14 * big))
            return 1;
        if (piv != c)
            for (int j = 0; j <= d; j++) {
                const double tmp = a[c][j];
                a[c][j] = a[piv][j];
                a[piv][j] = tmp;
            }
        for (int i = c + 1; i < d; i++) {
            const double f = a[i][c] / a[c][c];
            for (int j = c; j <= d; j++)
                a[i][j] -= f * a[c][j];
        }
    }
    for (int i = d - 1; i >= 0; i--) {
        double acc = a[i][d];
        for (int j = i + 1; j < d; j++)
            acc -= a[i][j] * dy[j];
        dy[i] = acc / a[i][i];
    }
    return 0;
}

static gp_status plane_flow(const void *ctx, const gp_flow_opts *o, double t0, double t1,
                            gp_var_state *s, gp_var_record *rec, gp_error *err) {
    return gp_var_flow(ctx, o, t0, t1, s, rec, err);
}

gp_status gp_periodic_orbit(const gp_model *m, const gp_flow_opts *flow, double t0, int p,
                            const double *guess, double tol, double *orbit, double *mult_re,
                            double *mult_im, gp_error *err) {
    if (!m || !guess || !orbit || p < 1 || !isfinite(guess[0]) || !isfinite(guess[1]))
        return gp_error_set(err, GP_ERR_INVALID,
                            "periodic orbit: need a model, a finite guess and p >= 1");
    gp_status st = gp_model_validate(m, err);
    if (st != GP_OK)
        return st;
    gp_var_state s0;
    gp_var_state_init(&s0, guess, 2);
    return gp_periodic_orbit_run(plane_flow, m, &s0, gp_model_period(m), flow, t0, p, tol,
                                 orbit, mult_re, mult_im, err);
}

gp_status gp_periodic_orbit_run(gp_var_flow_fn flowfn, const void *ctx, const gp_var_state *s0,
                                double T, const gp_flow_opts *flow, double t0, int p,
                                double tol, double *orbit, double *mult_re, double *mult_im,
                                gp_error *err) {
    const int n = s0->dim;
    if (!orbit || p < 1 || n < 2 || n > GP_LYAP_MAX_DIM)
        return gp_error_set(err, GP_ERR_INVALID, "periodic orbit: need an orbit, p >= 1");
    for (int i = 0; i < n; i++)
        if (!isfinite(s0->y[i]))
            return gp_error_set(err, GP_ERR_INVALID, "periodic orbit: a non-finite guess");
    gp_status st;
    gp_flow_opts o;
    if (flow) {
        o = *flow;
    } else {
        gp_lyap_opts lo;
        gp_lyap_opts_default(&lo);
        o = lo.flow;
    }
    if (!(tol > 0))
        tol = 1e-12;
    double y[GP_LYAP_MAX_DIM], Py[GP_LYAP_MAX_DIM], M[GP_LYAP_MAX_DIM * GP_LYAP_MAX_DIM];
    for (int i = 0; i < n; i++)
        y[i] = s0->y[i];
    for (int it = 0; it < MAX_NEWTON; it++) {
        st = period_map(flowfn, ctx, s0, T, &o, t0, p, y, Py, M, err);
        if (st != GP_OK)
            return gp_error_prefix(err, "periodic orbit, Newton step %d", it);
        double step, size;
        if (n == 2) { /* (M - I) dy = -(P(y) - y) by Cramer's rule */
            const double a = M[0] - 1.0, b = M[1], c = M[2], d = M[3] - 1.0;
            const double det = a * d - b * c;
            if (!(fabs(det) > 1e-14))
                return gp_error_set(err, GP_ERR_NUMERIC,
                                    "periodic orbit: a Floquet multiplier is 1 (M - I singular)");
            const double r0 = -(Py[0] - y[0]), r1 = -(Py[1] - y[1]);
            const double dy0 = (d * r0 - b * r1) / det, dy1 = (a * r1 - c * r0) / det;
            y[0] += dy0;
            y[1] += dy1;
            step = hypot(dy0, dy1);
            size = hypot(y[0], y[1]);
        } else {
            double r[GP_LYAP_MAX_DIM], dy[GP_LYAP_MAX_DIM];
            for (int i = 0; i < n; i++)
                r[i] = -(Py[i] - y[i]);
            if (solve_shifted(n, M, r, dy))
                return gp_error_set(err, GP_ERR_NUMERIC,
                                    "periodic orbit: a Floquet multiplier is 1 (M - I singular)");
            double s2 = 0.0, y2 = 0.0;
            for (int i = 0; i < n; i++) {
                y[i] += dy[i];
                s2 += dy[i] * dy[i];
                y2 += y[i] * y[i];
            }
            step = sqrt(s2);
            size = sqrt(y2);
        }
        int finite = 1;
        for (int i = 0; i < n; i++)
            finite = finite && isfinite(y[i]);
        if (!finite)
            break;
        if (step < tol * (1.0 + size)) {
            st = period_map(flowfn, ctx, s0, T, &o, t0, p, y, Py, M, err);
            if (st != GP_OK)
                return gp_error_prefix(err, "periodic orbit");
            double re[GP_LYAP_MAX_DIM], im[GP_LYAP_MAX_DIM];
            if (n == 2) {
                eigenvalues(M, re, im);
            } else {
                st = gp_det_eigenvalues(n, M, re, im, err);
                if (st != GP_OK)
                    return gp_error_prefix(err, "periodic orbit, Floquet multipliers");
            }
            for (int i = 0; i < n; i++) {
                orbit[i] = y[i];
                if (mult_re)
                    mult_re[i] = re[i];
                if (mult_im)
                    mult_im[i] = im[i];
            }
            return GP_OK;
        }
    }
    return gp_error_set(err, GP_ERR_NUMERIC,
                        "periodic orbit: Newton did not converge from (%g, %g, ...) in %d steps",
                        s0->y[0], s0->y[1], MAX_NEWTON);
}
