/* Periodic steady state of path integration: the density that repeats every period T,
 * computed directly as the eigenvector for eigenvalue 1 of the one-period operator
 * P = W_M ... W_2 W_1 (the product of the M phase operators, pi.h) by the implicitly
 * restarted Arnoldi method of ARPACK (Lehoucq, Sorensen & Yang, ARPACK Users' Guide,
 * SIAM 1998), not by stepping through the transient. P is a Markov operator: its largest
 * eigenvalue is 1 (less what leaves the box), and the next one, lambda_2, sets how fast
 * stepping would converge (|lambda_2|^k after k periods). lambda_2 near -1 is a response
 * close to period 2T (a period doubling of the random response); |lambda_2| near 1 with
 * lambda_2 near +1 is a nearly coexisting solution, for which the eigenvector is
 * ill-determined: then the steady state falls back to stepping.
 * Units: dimensionless time (SPEC 2). */
#ifndef GEARPI_STEADY_H
#define GEARPI_STEADY_H

#include "gearpi/error.h"
#include "gearpi/pi.h"

typedef struct gp_steady_opts {
    double tol;          /* target residual ||P p - lambda_1 p||_1 / ||p||_1 (default 1e-10) */
    int nev;             /* eigenvalues wanted, largest modulus first (default 4, >= 2) */
    int ncv;             /* Arnoldi basis size (0: automatic, max(2 nev + 1, 20)) */
    int max_restarts;    /* ARPACK restarts (default 300) */
    double gap_min;      /* fall back to stepping when 1 - |lambda_2| / |lambda_1| is below
                            this (default 1e-3) */
    int period2_detect;  /* report a near-period-2T response when lambda_2 is real, negative and
                            |lambda_2| >= 1 - period2_gap (default on) */
    double period2_gap;  /* default 0.05 */
    long fallback_periods; /* stepping fallback: at most this many periods (default 2000) */
    gp_progress progress;  /* called after every application of P (done, total estimate) */
} gp_steady_opts;

void gp_steady_opts_default(gp_steady_opts *o);

typedef struct gp_steady_info {
    double lambda_re[8], lambda_im[8]; /* the nev (<= 8) eigenvalues found, largest first */
    int n_lambda;
    double gap;          /* 1 - |lambda_2| / |lambda_1| */
    double residual;     /* ||P p - lambda_1 p||_1 / ||p||_1 of the density returned (computed
                            after the solve, by one more application of P) */
    double stepping_periods; /* periods of plain stepping the same residual would need, from
                                |lambda_2| (residual_0 |lambda_2|^k = tol); informative */
    long applications;   /* applications of P (one period of steps each) */
    int period2;         /* 1: near-period-2T response detected (lambda_2 ~ -|lambda_1|) */
    int fell_back;       /* 1: the gap was too small (or ARPACK failed): stepped instead */
    char message[256];   /* what happened, one line (the fall-back reason, the period-2T
                            report), "" if nothing to say */
    double seconds;      /* wall time (including planning the phases) */
} gp_steady_info;

/* Replace the density of pi by the periodic steady density at pi's current phase
 * (gp_pi_time(pi) mod T): the eigenvector of P, nonnegative, scaled to the mass lambda_1
 * would keep (mass 1 when nothing leaves the box: see the message otherwise), with the
 * scheme's clipping of negative values applied once at the end. The step count of pi is
 * left where it was (the density of the next gp_pi_step is the steady one at the next
 * phase). An autonomous system (one phase) uses P = W. GP_ERR_INVALID for a non-periodic
 * setting (per_step). info may be NULL. */
gp_status gp_pi_steady(gp_pi *pi, const gp_steady_opts *o, gp_steady_info *info,
                       gp_error *err);

/* Apply the one-period operator to p_in (gp_pi_n_points values) into p_out, linearly:
 * the phase operators from pi's current phase on, without clipping or renormalisation,
 * and without changing pi's density or step count. work: 2 * gp_pi_n_points doubles. */
gp_status gp_pi_apply_period(gp_pi *pi, const double *p_in, double *p_out, double *work,
                             gp_error *err);

#endif
