/* The periodic steady state of a d-dimensional path-integration problem (docs/TRAINS.md,
 * "Periodic steady state"; docs/STEADY.md): the density p with P p = lambda p for the
 * period map P of the d-dimensional engine (one period T of its steps from the phase
 * pb->t0 mod T), found by the Anderson acceleration of the 2-D solver (steady.h; Walker &
 * Ni, SIAM J. Numer. Anal. 49, 2011) applied to P itself, with its stop rule (the residual
 * ||P p - lambda p||_1 / ||p||_1 <= tol, lambda the mass ratio of the period, 1 less what
 * leaves the box) and, when it does not get there within anderson_max periods, stepping
 * period by period as the fall-back. No Arnoldi and no Ritz values here (their basis would
 * take tens of densities more). Memory: the acceleration keeps 2 m densities (m
 * differences and their images), and 9 more for the iterate, its image, the start and the
 * solver's work: (2 m + 9) x 8 bytes a node (gp_nd_steady_depth chooses m for a budget).
 * Units: dimensionless time. Numerics only. */
#ifndef GEARPI_ND_STEADY_H
#define GEARPI_ND_STEADY_H

#include "gearpi/error.h"
#include "gearpi/export.h"
#include "gearpi/nd_run.h"
#include "gearpi/steady.h"

GP_BEGIN_DECLS

typedef struct gp_nd_steady_info {
    long applications;     /* periods applied (the acceleration's and the fall-back's) */
    int depth;             /* differences the acceleration kept (0: stepping only) */
    double residual;       /* ||P p - lambda p||_1 / ||p||_1 of the density returned's last
                              period (for the acceleration: of its last iterate) */
    double start_residual; /* the same of the start density */
    double mass_ratio;     /* lambda: the mass one period keeps */
    int accelerated;       /* 1: the acceleration reached tol */
    int fell_back;         /* 1: it did not: stepped instead (fallback_periods at most) */
    long stepped_periods;  /* periods of the fall-back */
    int converged;         /* residual <= tol */
    double seconds;        /* wall time */
    double bytes;          /* the solve's memory, (2 depth + 9) 8 bytes a node */
    char message[256];     /* what happened, one line ("" if nothing to say) */
    int resumed;           /* 1: the solve went on from a checkpointed state */
    long resumed_at;       /* the periods that state had applied */
} gp_nd_steady_info;

/* The state of a solve at a period boundary, for a checkpoint of a long solve (gearpi pi
 * --steady --checkpoint) and its resume: the iterate the next period starts from, the
 * period counts and, when it is kept, the acceleration's history (m differences: the QR
 * factor Q of their weighted residual differences and their images dG, n x m each, R, and
 * the last residual fp and image gp), with which a resumed solve repeats the bits of a solve
 * never stopped; without it the acceleration starts afresh from the iterate (more periods,
 * the same stop rule). Arrays: views into the solver's buffers during a checkpoint call;
 * owned by whoever read them for a resume (gp_nd_steady_state_free). */
typedef struct gp_nd_steady_state {
    int stage;             /* 1: the acceleration, 2: the fall-back's stepping; 3: done, x
                              the steady density (a caller's checkpoint between the solve
                              and what follows: gp_nd_steady_resumable refuses it) */
    long applications;     /* periods applied so far (both stages) */
    long accel_periods;    /* the acceleration's periods so far (stage 2: all it made) */
    long stepped_periods;  /* the fall-back's periods so far */
    double start_residual; /* the start density's residual */
    double accel_residual; /* stage 2: the acceleration's last residual */
    int depth;             /* the acceleration's depth */
    int m;                 /* differences in the history (0 with have_prev 0: none kept) */
    int have_prev;         /* 1: the history (fp, gp and m differences) is kept */
    long n;                /* values of a density */
    double *x;             /* n: the iterate (mass 1) */
    double *fp, *gp;       /* n each, or NULL (no history) */
    double *Q, *dG;        /* n x m each, or NULL */
    double *R;             /* depth x depth row-major, or NULL */
} gp_nd_steady_state;

/* Release the arrays of a state that owns them (s may be NULL) and zero it. */
void gp_nd_steady_state_free(gp_nd_steady_state *s);

/* Checkpoints and resume of a solve (gp_nd_steady_resumable). */
typedef struct gp_nd_steady_control {
    /* called at the end of every `every`-th period (every < 1: each period) with the
     * state; a status other than GP_OK stops the solve with it. NULL: no checkpoints. */
    gp_status (*checkpoint)(void *ctx, const gp_nd_steady_state *s, gp_error *err);
    void *ctx;
    long every;
    /* the history goes with the state when its (2 m + 2) densities take at most this many
     * bytes (0: never, < 0: always) */
    double history_bytes;
    const gp_nd_steady_state *resume; /* NULL, or the state to go on from (its n must be the
                                         grid's; its history used when its depth is the
                                         solve's) */
} gp_nd_steady_control;

/* The history's limit of gearpi pi --steady --checkpoint: 256 MiB (examples/c6.ini's
 * 4.93e5 nodes keep it at depth 30, 233 MiB; C5's 1.28e6 nodes do not, 604 MiB). */
#define GP_ND_STEADY_HISTORY_BYTES (256.0 * 1024.0 * 1024.0)

/* The acceleration's depth for a grid of `nodes` nodes: want (the case's anderson_depth),
 * cut so that the solve's memory stays within budget_bytes (<= 0: no cut) but at least 2
 * (then the memory may exceed the budget; 0 if want is 0). *bytes (may be NULL): that
 * memory. */
int gp_nd_steady_depth(long nodes, int want, double budget_bytes, double *bytes);

/* Replace p (pb->grid.size values: the start, mass > 0) by the periodic steady density at
 * the phase of pb->t0, scaled to mass 1, for period T (a whole number of steps pb->h,
 * within 1e-6 h). o: tol, anderson_max, fallback_periods and progress are used (progress
 * after every period: done, expected; a nonzero return stops with GP_ERR_INTERRUPTED);
 * depth from gp_nd_steady_depth. A fall-back that does not reach tol is not an error
 * (info->converged = 0, said in info->message). GP_ERR_INVALID for a period off the step. */
gp_status gp_nd_steady(const gp_nd_problem *pb, double period, const gp_steady_opts *o,
                       int depth, double *p, gp_nd_steady_info *info, gp_error *err);

/* gp_nd_steady with checkpoints at period boundaries and a resume (ctl may be NULL: then
 * exactly gp_nd_steady). p is the start density as for gp_nd_steady (the fall-back may go
 * back to it), also when resuming; the state's iterate replaces it. info->applications and
 * info->stepped_periods count the periods before the resume too. */
gp_status gp_nd_steady_resumable(const gp_nd_problem *pb, double period, const gp_steady_opts *o,
                                 int depth, const gp_nd_steady_control *ctl, double *p,
                                 gp_nd_steady_info *info, gp_error *err);

/* The steady density of pb from its own start (its Gaussian, or pb->start_density), into a
 * new density *out (gp_nd_free): for a caller that then runs gp_nd_run with
 * pb->start_density = *out (a sweep point: its frames are then steady densities at their
 * phases). budget_bytes as in gp_nd_steady_depth. */
gp_status gp_nd_steady_start(const gp_nd_problem *pb, double period, const gp_steady_opts *o,
                             double budget_bytes, double **out, gp_nd_steady_info *info,
                             gp_error *err);

GP_END_DECLS

#endif
