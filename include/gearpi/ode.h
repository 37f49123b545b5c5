/* Dormand–Prince 5(4) integration with adaptive steps, dense output and event
 * location (Dormand & Prince 1980; Hairer, Nørsett & Wanner, Solving ODEs I, II.5–6).
 * Layered as in GSL: a single step (gp_dopri5_step) with its dense output, and a
 * driver (gp_ode_integrate) that adapts the step and stops exactly on the first
 * guard crossing (as SUNDIALS' root finding does). */
#ifndef GEARPI_ODE_H
#define GEARPI_ODE_H

#include "gearpi/error.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

/* d (1 + d) numbers: a state of dimension d <= 6 with d tangent vectors (lyapunov.h) */
#define GP_ODE_MAX_DIM 42
#define GP_ODE_MAX_GUARDS 4

/* dy/dt = f(t, y). Returns 0 on success, nonzero if f cannot be evaluated. */
typedef int (*gp_ode_rhs_fn)(double t, const double *y, double *dydt, void *params);
/* Guard values g_i(t, y), i < n_guards; an event is a sign change of one of them. */
typedef void (*gp_ode_guard_fn)(double t, const double *y, double *g, void *params);

typedef struct gp_ode_system {
    int dim;                            /* 1 .. GP_ODE_MAX_DIM */
    gp_ode_rhs_fn rhs;
    int n_guards;                       /* 0 .. GP_ODE_MAX_GUARDS */
    gp_ode_guard_fn guards;             /* may be NULL when n_guards == 0 */
    int direction[GP_ODE_MAX_GUARDS];   /* +1: only rising crossings, -1: falling, 0: both;
                                           counted along the integration (backwards in time,
                                           "rising" means g grows as t decreases) */
    void *params;                       /* passed to rhs and guards */
} gp_ode_system;

typedef struct gp_ode_opts {
    double rtol, atol; /* mixed error test: |err_i| <= atol + rtol * max(|y_i|, |y_new_i|) */
    double h_init;     /* first step size (0: chosen automatically) */
    double h_max;      /* largest |step| (0: no limit) */
    double event_tol;  /* absolute tolerance on an event time */
    long max_steps;    /* accepted + rejected steps per call */
} gp_ode_opts;

/* Defaults: rtol 1e-10, atol 1e-12, automatic h_init, no h_max, event_tol 1e-13, 1e6 steps. */
void gp_ode_opts_default(gp_ode_opts *o);

/* One Dormand–Prince step of size h from (t, y0), with what dense output needs. */
typedef struct gp_dopri5_step {
    int dim;
    double t, h;
    double y0[GP_ODE_MAX_DIM], y1[GP_ODE_MAX_DIM], err[GP_ODE_MAX_DIM];
    double k[7][GP_ODE_MAX_DIM]; /* stage derivatives; k[0] = f(t, y0) must be set on entry */
} gp_dopri5_step;

/* Take the step st (st->t, st->h, st->y0, st->k[0] set by the caller): fills y1, err and k.
 * Returns GP_ERR_NUMERIC if rhs fails. */
gp_status gp_dopri5_step_take(const gp_ode_system *sys, gp_dopri5_step *st);

/* Dense output (4th order) of a taken step at time t in [st->t, st->t + st->h]. */
void gp_dopri5_dense(const gp_dopri5_step *st, double t, double *y);

typedef struct gp_ode_event {
    int guard;     /* index of the guard that fired, -1 if the integration reached t1 */
    int direction; /* +1 rising, -1 falling */
    double t;      /* time of the event (or t1) */
} gp_ode_event;

typedef struct gp_ode_stats {
    long steps, rejected, rhs_evals;
    double h_last; /* size of the next step the controller proposed (the step of the event
                      if one fired): a good h_init for a continuation */
} gp_ode_stats;

/* Integrate y from t0 towards t1 (either direction). Stops at t1, or at the first
 * crossing of a guard in its direction, located to event_tol; on return y holds the
 * state at event->t (the dense-output state on the far side of the crossing, or on it, so
 * a restart from there does not fire the same crossing again). A guard that is exactly
 * zero at t0 does not fire at t0: it takes its side from its first nonzero value. Guards
 * are checked at 4 points per step, so a guard that leaves and re-enters its side within
 * a quarter of a step can go unseen. opts NULL: the defaults.
 * event and stats may be NULL. Returns GP_ERR_STEP if the step size underflows or
 * max_steps is reached, GP_ERR_NUMERIC if rhs fails. */
gp_status gp_ode_integrate(const gp_ode_system *sys, const gp_ode_opts *opts, double t0,
                           double t1, double *y, gp_ode_event *event, gp_ode_stats *stats,
                           gp_error *err);

GP_END_DECLS

#endif
