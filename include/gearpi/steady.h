/* Periodic steady state of path integration: the density that repeats every period T,
 * computed directly as the eigenvector for eigenvalue 1 of the one-period operator
 * P = W_M ... W_2 W_1 (the product of the M phase operators, pi.h) by the implicitly
 * restarted Arnoldi method of ARPACK (Lehoucq, Sorensen & Yang, ARPACK Users' Guide,
 * SIAM 1998), not by stepping through the transient. P is a Markov operator: its largest
 * eigenvalue is 1 (less what leaves the box), and the next one, lambda_2, sets how fast
 * stepping would converge (|lambda_2|^k after k periods). lambda_2 near -1 is a response
 * close to period 2T (a period doubling of the random response); |lambda_2| near 1 with
 * lambda_2 near +1 is a nearly coexisting solution, for which the eigenvector is
 * ill-determined: then the steady state falls back to stepping. Method and measurements:
 * docs/STEADY.md.
 *
 * First, by default, the fixed point of one period of the scheme's own steps (clipping
 * included) by Anderson acceleration (Walker & Ni, SIAM J. Numer. Anal. 49, 2011), with the
 * eigenvalues as Ritz values from its differences; ARPACK when that does not converge.
 * For ARPACK P is applied linearly: the spline scheme's clipping of negative node values
 * after each step is left out (the method's apply_linear); the eigenvector is clipped once
 * at the end. Steps with no linear form (the spline's continued tail, pi.spline.outside =
 * tail) are iterated by the acceleration alone, with stepping as its fall-back.
 * Norms are the quadrature L1 norm of the native points, ||p||_1 = sum_i w_i |p_i|.
 * Units: dimensionless time (MODELS.md §2). */
#ifndef GEARPI_STEADY_H
#define GEARPI_STEADY_H

#include "gearpi/error.h"
#include "gearpi/pi.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

#define GP_STEADY_MAX_EV 8

typedef struct gp_steady_opts {
    double tol;          /* target residual ||P p - lambda_1 p||_1 / ||p||_1 (default 1e-10) */
    int nev;             /* eigenvalues wanted, largest modulus first (default 2, 2..7; a
                            complex pair at the end may add one) */
    int ncv;             /* Arnoldi basis size (0: automatic, max(2 nev + 1, 28), at most n;
                            ARPACK tests convergence once per restart cycle, so the basis
                            size sets the granularity: docs/STEADY.md) */
    int max_restarts;    /* ARPACK restarts (default 300) */
    double gap_min;      /* fall back to stepping when 1 - |lambda_2| / |lambda_1| is below
                            this (default 1e-3), unless lambda_2 is the near-period-2T kind
                            (then lambda_2 is far from lambda_1 and the eigenvector is well
                            determined, while stepping would hardly converge) */
    int period2_detect;  /* report a near-period-2T response when lambda_2 lies within
                            period2_gap |lambda_1| of -|lambda_1| (default on) */
    double period2_gap;  /* default 0.05 */
    long fallback_periods; /* stepping fallback: at most this many periods (default 2000) */
    int start_periods;   /* periods stepped (linearly) from pi's density to make the Arnoldi
                            start vector (default 1; 0: pi's density itself) */
    int clip_rounds;     /* when the clipped eigenvector's residual is above tol (the spline
                            scheme's clipping makes its steps nonlinear): at most this many
                            rounds of Arnoldi on the steps with their clipping pattern frozen
                            (default 4; 0: none; docs/STEADY.md) */
    long polish_periods; /* if the residual is still above tol: step at most this many
                            periods with the scheme's own steps (default 300; 0: never) */
    gp_progress progress;  /* called after every application of P (done, total estimate) */
    int anderson_depth;  /* the steady density first by Anderson acceleration of one period
                            of the scheme's own steps, with this many differences kept
                            (default 30; 0: Arnoldi at once); if it does not converge within
                            anderson_max applications: Arnoldi, and after Arnoldi the same
                            acceleration before the rounds of clip_rounds; for steps with no
                            linear form: stepping instead of Arnoldi (docs/STEADY.md) */
    long anderson_max;   /* applications of the acceleration at most (default 200) */
} gp_steady_opts;

/* The defaults above that a case can change ([pi] steady_*). */
#define GP_STEADY_TOL_DEFAULT 1e-10
#define GP_STEADY_GAP_MIN_DEFAULT 1e-3
#define GP_STEADY_ANDERSON_DEPTH_DEFAULT 30
#define GP_STEADY_ANDERSON_MAX_DEFAULT 200

/* The defaults above. */
void gp_steady_opts_default(gp_steady_opts *o);

typedef struct gp_steady_info {
    double lambda_re[GP_STEADY_MAX_EV], lambda_im[GP_STEADY_MAX_EV]; /* the eigenvalues
                                                      found, largest modulus first */
    int n_lambda;
    double gap;          /* 1 - |lambda_2| / |lambda_1| (NaN if lambda_2 is unknown) */
    double residual;     /* ||P p - lambda_1 p||_1 / ||p||_1 of the density returned (computed
                            after the solve, by one more application of P); after a fall-back
                            or a polish: of the last stepped period, lambda_1 its mass ratio */
    double start_residual; /* the same of pi's density before the solve (where stepping
                              would start) */
    double stepping_periods; /* periods of plain stepping the same residual would need, from
                                |lambda_2| (start_residual |lambda_2|^k = tol); informative */
    long applications;   /* applications of P (one period of steps each), all included */
    int phases;          /* steps in one application of P (1 for an autonomous system) */
    int period2;         /* 1: near-period-2T response detected (lambda_2 ~ -|lambda_1|) */
    int fell_back;       /* 1: the gap was too small (or ARPACK failed): stepped instead */
    int clip_rounds;     /* rounds with the clipping pattern frozen (clip_rounds) made */
    int polished;        /* 1: the density was stepped on at the end (polish_periods) */
    int accelerated;     /* 1: found by Anderson acceleration (anderson_depth); the eigenvalue
                            list is then lambda_1 (the mass ratio of the scheme's period) and
                            Ritz values of the period map from the iteration's differences */
    double mass_loss;    /* 1 - lambda_1: probability leaving the box per period */
    double clipped;      /* mass of the negative values clipped from the eigenvector (before
                            scaling to mass 1, relative to its L1 norm) */
    char message[256];   /* what happened, one line (the fall-back reason, the period-2T
                            report, the mass loss), "" if nothing to say */
    double seconds;      /* wall time (including planning the phases) */
    /* First passage (the engine has an absorbing region, gp_pi_absorbing): every step of P
     * is followed by emptying the region (as gp_pi_run does), lambda_1 < 1 and the density
     * returned is the quasi-stationary one, the settled density of the survivors. */
    int absorbing;       /* 1: P empties the absorbing region after every step */
    double survival_ratio; /* mass kept by one period of the scheme's own steps from the density
                              returned (mass 1): the probability of surviving one more period
                              once settled, the ratio S((n+1)T) / S(nT) that stepping tends to
                              (box-edge losses included); NaN when not absorbing */
    double escape_rate;  /* -ln(survival_ratio) / T per unit time (T: the time of one
                            application of P, the period) */
    double mean_first_passage; /* the mean time to first passage from the quasi-stationary
                                  state at pi's phase, E tau = (int_0^T s(u) du) / (1 -
                                  survival_ratio), s the survival within one period of the
                                  scheme's steps (trapezoidal rule over them); between
                                  T survival_ratio / (1 - survival_ratio) and T / (1 -
                                  survival_ratio) (docs/STEADY.md) */
    double mean_periods; /* 1 / (1 - survival_ratio): the mean number of the period in which the
                            first passage happens (geometric law of whole periods) */
} gp_steady_info;

/* Replace the density of pi by the periodic steady density at pi's current phase
 * (gp_pi_time(pi) mod T): the eigenvector of P, nonnegative, scaled to mass 1 (when
 * lambda_1 < 1 the box loses 1 - lambda_1 per period: the quasi-stationary density, said
 * in info.message), with negative values clipped once at the end. The step count of pi is
 * left where it was (the density of the next gp_pi_step is the steady one at the next
 * phase). An autonomous system (one phase) uses P = W. GP_ERR_INVALID for a non-periodic
 * setting (per_step); GP_ERR_INTERRUPTED if the progress function asks to stop;
 * GP_ERR_UNSUPPORTED for Arnoldi alone (anderson_depth 0) on steps with no linear form (the
 * spline's continued tail). A fall-back to stepping is not an error (info.fell_back). info
 * may be NULL. */
gp_status gp_pi_steady(gp_pi *pi, const gp_steady_opts *o, gp_steady_info *info,
                       gp_error *err);

/* Apply the one-period operator to p_in (gp_pi_n_points values) into p_out, linearly:
 * the phase operators from pi's current phase on, without clipping or renormalisation,
 * each followed by emptying pi's absorbing region when it has one (gp_pi_absorbing), and
 * without changing pi's density or step count. work: 2 * gp_pi_n_points doubles. The
 * scheme's error when its steps have no linear form (the spline's continued tail). */
gp_status gp_pi_apply_period(gp_pi *pi, const double *p_in, double *p_out, double *work,
                             gp_error *err);

/* The decision made on an eigenvalue list re, im (n >= 2, largest modulus first): the gap
 * 1 - |l_2| / |l_1|, whether l_2 is the near-period-2T kind (|l_2 + |l_1|| <=
 * o->period2_gap |l_1|: close to -|l_1|; only with o->period2_detect), and whether to fall
 * back to stepping (gap < o->gap_min and not period-2T). */
void gp_steady_classify(const double *re, const double *im, int n, const gp_steady_opts *o,
                        double *gap, int *period2, int *fall_back);

/* ---- a run started from the steady state (gearpi pi --steady) ------------------------ */

#define GP_STEADY_START_PHASES 5 /* default outputs: 0, T/4, T/2, 3T/4 and T after the start */

/* A gp_pi_run whose start density is the periodic steady state at the phase of its start
 * time: its frames are steady densities at their phases. Filled by gp_steady_start_setup;
 * the caller keeps it alive during the run (the run's start function points to it). */
typedef struct gp_steady_start {
    gp_steady_opts opts;   /* the solve's options (the caller may set opts.progress, e.g. to
                              stop the solve on a signal, after the setup) */
    gp_steady_info info;   /* what the solve found, once ran */
    int ran;               /* the solve was made (not when the run resumed from a snapshot) */
    int default_times;     /* the run was set to one period with outputs at its phases */
    double period, dt, t0; /* T, the step, the start time */
    int steps_per_period;
    double times[GP_STEADY_START_PHASES];
} gp_steady_start;

/* Prepare s for the run of out (out->t0 the start; period T and step dt): out->start
 * becomes the steady-state start (gp_steady_start_fn, s), and unless times_given the run goes
 * from the start to one period later with outputs at 0, T/4, T/2, 3T/4 and T after it
 * (rounded to the step grid; out->times then points into s). o: the solve's options
 * (gp_case_steady_opts). GP_ERR_INVALID for more than 1e6 steps per period. */
gp_status gp_steady_start_setup(gp_steady_start *s, const gp_steady_opts *o, double period,
                                double dt, int times_given, gp_pi_outputs *out,
                                gp_error *err);

/* The run's start (a gp_pi_start_fn): gp_pi_steady on its engine (ctx: the gp_steady_start). */
gp_status gp_steady_start_fn(void *ctx, gp_pi *pi, gp_error *err);

/* What the solve found, as a result keeps it (*o zeroed, on = 0, if no solve was made): for
 * the result and for the checkpoints of the run, so that a resumed run carries it too. */
void gp_steady_start_fill(const gp_steady_start *s, gp_result_steady *o);

/* Put what the solve found into the result (r->steady, and a warning line for a fall-back,
 * a near-period-2T response or a residual above the target). A resumed run made no solve:
 * r->steady is what the checkpoint carried (gp_pi_run), and the warning is made from it. */
gp_status gp_steady_start_record(const gp_steady_start *s, gp_result *r, gp_error *err);

GP_END_DECLS

#endif
