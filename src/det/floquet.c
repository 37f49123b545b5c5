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

#include "gearpi/lyapunov.h"

#define MAX_NEWTON 50

/* P(y) and M at y: the state and tangents after p periods from t0. */
static gp_status period_map(const gp_model *m, const gp_flow_opts *o, double t0, int p,
                            const double *y, double *Py, double *M, gp_error *err) {
    const double T = gp_model_period(m);
    gp_var_state s;
    gp_var_state_init(&s, y, 2);
    for (int k = 0; k < p; k++) {
        gp_var_record rec;
        gp_status st = gp_var_flow(m, o, t0 + k * T, t0 + (k + 1) * T, &s, &rec, err);
        if (st != GP_OK)
            return st;
        if (rec.sticks > 0)
            return gp_error_set(err, GP_ERR_NUMERIC,
                                "periodic orbit: the trajectory sticks to a wall (the period "
                                "map is constant there)");
    }
    Py[0] = s.y[0];
    Py[1] = s.y[1];
    /* column j of the tangent matrix is dP/dy_j: M row-major */
    M[0] = s.tangent[0];
    M[1] = s.tangent[2];
    M[2] = s.tangent[1];
    M[3] = s.tangent[3];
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

gp_status gp_periodic_orbit(const gp_model *m, const gp_flow_opts *flow, double t0, int p,
                            const double *guess, double tol, double *orbit, double *mult_re,
                            double *mult_im, gp_error *err) {
    if (!m || !guess || !orbit || p < 1 || !isfinite(guess[0]) || !isfinite(guess[1]))
        return gp_error_set(err, GP_ERR_INVALID,
                            "periodic orbit: need a model, a finite guess and p >= 1");
    gp_status st = gp_model_validate(m, err);
    if (st != GP_OK)
        return st;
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
    double y[2] = {guess[0], guess[1]}, Py[2], M[4];
    for (int it = 0; it < MAX_NEWTON; it++) {
        st = period_map(m, &o, t0, p, y, Py, M, err);
        if (st != GP_OK)
            return gp_error_prefix(err, "periodic orbit, Newton step %d", it);
        /* (M - I) dy = -(P(y) - y) */
        const double a = M[0] - 1.0, b = M[1], c = M[2], d = M[3] - 1.0;
        const double det = a * d - b * c;
        if (!(fabs(det) > 1e-14))
            return gp_error_set(err, GP_ERR_NUMERIC,
                                "periodic orbit: a Floquet multiplier is 1 (M - I singular)");
        const double r0 = -(Py[0] - y[0]), r1 = -(Py[1] - y[1]);
        const double dy0 = (d * r0 - b * r1) / det, dy1 = (a * r1 - c * r0) / det;
        y[0] += dy0;
        y[1] += dy1;
        if (!isfinite(y[0]) || !isfinite(y[1]))
            break;
        if (hypot(dy0, dy1) < tol * (1.0 + hypot(y[0], y[1]))) {
            st = period_map(m, &o, t0, p, y, Py, M, err);
            if (st != GP_OK)
                return gp_error_prefix(err, "periodic orbit");
            orbit[0] = y[0];
            orbit[1] = y[1];
            double re[2], im[2];
            eigenvalues(M, re, im);
            for (int i = 0; i < 2; i++) {
                if (mult_re)
                    mult_re[i] = re[i];
                if (mult_im)
                    mult_im[i] = im[i];
            }
            return GP_OK;
        }
    }
    return gp_error_set(err, GP_ERR_NUMERIC,
                        "periodic orbit: Newton did not converge from (%g, %g) in %d steps",
                        guess[0], guess[1], MAX_NEWTON);
}
