/* Closed-form motion on a linear piece of the piecewise and rattling models:
 * x'' + c x' + k x = c0 + cc cos(W s) + cs sin(W s) in the piece's local time s (either sign),
 * k >= 0, c > 0. Used by the closed-form flows (piecewise.c, rattle.c) and by the Monte Carlo
 * step propagators (src/mc/propagator.c). Private to the library (src/). */
#ifndef GEARPI_MODEL_LINEAR_PIECE_H
#define GEARPI_MODEL_LINEAR_PIECE_H

/* The coefficients of one piece and what its solutions need, set by gp_lin_piece_init. */
typedef struct gp_lin_piece {
    double k, c, W; /* stiffness >= 0, damping > 0, forcing frequency >= 0 */
    double a;       /* c / 2 */
    double w;       /* sqrt|k - a^2|: damped frequency (kind +1) or root spread (kind -1) */
    double l1;      /* kind -1: the slower root -k / (a + w) of l^2 + c l + k (0 when k = 0) */
    int kind;       /* +1: k > a^2 (oscillatory), -1: k < a^2 (two real roots), 0: double */
    double pa, pb;  /* periodic response to cos(W s): pa cos(W s) + pb sin(W s) */
    double step;    /* sampling step of the crossing search: 0.75 rad of the fastest phase */
} gp_lin_piece;

/* 1 if the closed form applies: c > 0, k = 0 or k >= 1e-6 (a^2 + W^2) (below, c0 / k loses
 * precision), all finite; else 0. */
int gp_lin_piece_applies(double k, double c, double W);

/* Set up the piece. Returns 0, or -1 if the closed form does not apply. */
int gp_lin_piece_init(gp_lin_piece *L, double k, double c, double W);

/* State transition of the homogeneous equation over local time s: (x, v)(s) = P (x, v)(0). */
void gp_lin_piece_transition(const gp_lin_piece *L, double s, double P[2][2]);

/* Exact propagator over a step h (for the Monte Carlo kernels): P as above and the state at
 * h from rest at s = 0 under the forcing 1 (g0), cos(W s) (gc) and sin(W s) (gs). The
 * responses are differences of particular and free solutions: absolute error a few 1e-16
 * times the size of the particular solution (1/k, h/c, 1/|k - W^2 + i c W|). */
void gp_lin_piece_propagator(const gp_lin_piece *L, double h, double P[2][2], double g0[2],
                             double gc[2], double gs[2]);

/* One motion on a piece: from (x0, v0) at s = 0 under the forcing c0 + cc cos + cs sin. */
typedef struct gp_lin_motion {
    const gp_lin_piece *L; /* not owned */
    double c0, cc, cs;
    double A, B;   /* periodic particular solution A cos(W s) + B sin(W s) */
    double p0, p1; /* k > 0: constant particular c0 / k; k = 0: c0 s / c, so p1 = c0 / c */
    double dx, dv; /* the free part: (x, v)(0) minus the particular solution at 0 */
    double x0, v0;
} gp_lin_motion;

void gp_lin_motion_init(gp_lin_motion *M, const gp_lin_piece *L, double c0, double cc, double cs,
                        double x0, double v0);

/* x, v and the acceleration x'' at local time s (acc may be NULL). */
void gp_lin_motion_eval(const gp_lin_motion *M, double s, double *x, double *v, double *acc);

/* A wall of the crossing search: the motion is inside while side (x - level) > 0. */
typedef struct gp_lin_wall {
    double level;
    int side; /* +1 or -1 */
} gp_lin_wall;

/* First exit through one of the n walls (n <= 2) along s = dir sigma, 0 < sigma <= span:
 * the walls' functions e = side (x - level) are sampled every L->step, and just beyond a
 * predicted extremum of x when it is nearer (1.5 |x' / x''|); a sign change is
 * bracketed, and so is a minimum of e between samples (a grazing excursion: the zero of e'
 * found by Newton's method, then e there); the crossing is solved by safeguarded Newton
 * steps to a bracket of 1e-14 (or 4 ulp). Only e < -eps counts as outside, eps = 8 ulp of the
 * terms that make up x at that time (near the crossing that starts a piece the sign of e is
 * rounding noise). Returns the index of the wall crossed first, its local time *s_exit (signed) and
 * the state there (outside, e < -eps); or -1, with
 * *s_exit = dir span and the state there (or the first non-finite state met). *steps counts
 * the sampling steps (as an integrator's accepted steps: the root finding's few evaluations
 * per crossing are not counted). Missed: a dip below a wall between two samples at which e'
 * has the same sign (two extrema of e within one sampling interval, which the steps beyond
 * predicted extrema make unlikely but do not exclude). */
int gp_lin_motion_exit(const gp_lin_motion *M, int dir, double span, int n,
                       const gp_lin_wall *walls, double *s_exit, double state[2], long *steps);

#endif
