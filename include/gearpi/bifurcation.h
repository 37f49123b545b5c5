/* Bifurcation diagrams of the deterministic response (docs/CHAOS.md §5): over the values of
 * one swept case key (a gp_sweep_spec, as for gearpi sweep), the attractors are followed in
 * both sweep directions as the sweep's deterministic branches are (gp_sweep_det_row: an
 * attractor search at the first value, then each branch integrated on from its state at the
 * previous value), and at each value each branch's attractor is sampled stroboscopically
 * (t = kT) over many periods while its Lyapunov spectrum is averaged (lyapunov.h). The
 * numerics only: the caller builds the cases (gp_sweep_case_fn) and writes the files.
 * A task is one (direction, value, branch); its result depends only on its case and the
 * branch's start state, so any split over threads or processes gives the same bits.
 * All quantities are dimensionless (docs/MODELS.md §5); exponents per period T. */
#ifndef GEARPI_BIFURCATION_H
#define GEARPI_BIFURCATION_H

#include "gearpi/error.h"
#include "gearpi/lyapunov.h"
#include "gearpi/progress.h"
#include "gearpi/sweep.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

typedef struct gp_bif_opts {
    gp_lyap_opts lyap; /* transient: periods after the branch's state before averaging (the
                          tangent vectors align); periods: averaging periods of the exponents
                          and of the stroboscopic samples; qr, blocks, flow as lyapunov.h */
    long points;       /* stroboscopic states kept per task: the last `points` of the
                          averaging periods, 1 .. lyap.periods + 1 */
    double return_tol; /* the kept states have period p if each returns within this
                          distance after p periods */
} gp_bif_opts;

/* Defaults: transient 50, periods 400, 4 QR per period, 10 blocks, flow rtol 1e-10 and
 * atol 1e-12, points 100, return_tol 1e-6. */
void gp_bif_opts_default(gp_bif_opts *o);

/* A task's outcome (gp_bifurcation.state). */
enum {
    GP_BIF_NONE = 0,  /* no attractor on this branch at this value (or not computed here) */
    GP_BIF_DONE = 1,  /* computed */
    GP_BIF_FAILED = 2 /* the integration failed (the message: gp_bifurcation_task) */
};

/* A bifurcation diagram in memory. Task t = (direction * n_values + i) * GP_SWEEP_MAX_BRANCHES
 * + branch, direction 0 swept up (increasing index), 1 down. Arrays owned
 * (gp_bifurcation_free). */
typedef struct gp_bifurcation {
    int n_values;
    double *values; /* the swept values, a copy of spec->values[0] */
    int dim;        /* state dimension (2 for the models of docs/MODELS.md §2.1-§2.3) */
    long points;    /* stroboscopic states per task */
    long n_tasks;   /* 2 n_values GP_SWEEP_MAX_BRANCHES */
    double *det;    /* per direction n_values x GP_SWEEP_MAX_BRANCHES x GP_SWEEP_DET_COUNT:
                       the branch records of gp_sweep_det_row (up, then down) */
    int *state;     /* per task: GP_BIF_NONE, _DONE or _FAILED */
    double *lambda; /* per task dim: the exponents per period (QR column order, largest
                       first once converged); -inf after sticking; NaN unless done */
    double *spread; /* per task: spread of the largest exponent per period (lyapunov.h) */
    int *period;    /* per task: the period p <= GP_DET_MAX_ORDER of the attractor: for
                       lambda1 < 0 the least p whose p-period map has a stable fixed point
                       (all Floquet multipliers inside the unit circle; gp_periodic_orbit)
                       within 0.05 of the last kept state; else, or if there is none, the
                       period with which the kept states repeat within return_tol; 0: none */
    double *strobe; /* per task points x dim: the states at t = (transient + periods -
                       points + 1 + j) T, j < points, from the branch's state at t = 0 */
    struct gp_density_peaks *peaks; /* per value: the random response's density peaks
                                       (gp_bifurcation_random); NULL until asked for */
    int *peaks_state;               /* per value: GP_BIF_NONE, _DONE or _FAILED */
    double *noisy;                  /* per value 2: the noisy system's largest exponent per
                                       period (mean over paths) and its standard error
                                       (gp_bifurcation_random with noisy options; NaN if
                                       not asked for or failed) */
} gp_bifurcation;

/* Allocate b for the values of spec (one parameter) with o->points: det zero, states
 * GP_BIF_NONE, the rest NaN. Free with gp_bifurcation_free. */
gp_status gp_bifurcation_init(gp_bifurcation *b, const gp_sweep_spec *spec, const gp_bif_opts *o,
                              gp_error *err);
void gp_bifurcation_free(gp_bifurcation *b);

/* The branches of both directions (gp_sweep_det_row with index2 = 0) into b->det, and at
 * the first value of each direction also a branch from each of the start states
 * seeds[0..n_seeds-1] (at t = 0; may be NULL, 0) that does not settle on an attractor the
 * search found: so a chaotic attractor, which the search (periodic returns) cannot report,
 * is followed too. threads: of the attractor searches (the result does not depend on it).
 * progress: one unit per value and direction. */
gp_status gp_bifurcation_branches(gp_bifurcation *b, const gp_sweep_spec *spec,
                                  gp_sweep_case_fn point_case, void *ctx, const gp_state *seeds,
                                  int n_seeds, int threads, const gp_progress *progress,
                                  gp_error *err);

/* 1 if task t has an attractor to sample: its branch record is periodic (status 1) or
 * unsettled (status -1, a chaotic or slowly settling response) and did not merge into an
 * earlier branch there (same attractor), else 0. */
int gp_bifurcation_task_live(const gp_bifurcation *b, long t);

/* Compute task t of b from model m (the case of its value): the Lyapunov spectrum
 * (gp_lyapunov_spectrum with o->lyap) of the trajectory that is the branch's state (x, v)
 * at t = 0, and its last o->points stroboscopic states, into b's arrays at t. Sets
 * b->state[t]. A failed integration gives GP_BIF_FAILED and its status (message in err). */
gp_status gp_bifurcation_task(gp_bifurcation *b, long t, const gp_model *m, const gp_bif_opts *o,
                              gp_error *err);

/* Every live task t with t % n_parts == part (0 <= part < n_parts: a share of an MPI run;
 * 0, 1 for all), in parallel over threads OpenMP threads (0: the default); the cases are
 * built first, one per value, in order. A failed task is recorded (GP_BIF_FAILED) and the
 * others go on; *n_failed (may be NULL) counts them and err holds the first failure's
 * message. Returns GP_OK unless a case cannot be built, memory runs out, or progress (one
 * unit per task; called from one thread at a time) asks to stop (GP_ERR_INTERRUPTED). */
gp_status gp_bifurcation_compute(gp_bifurcation *b, const gp_sweep_spec *spec,
                                 gp_sweep_case_fn point_case, void *ctx, const gp_bif_opts *o,
                                 int part, int n_parts, int threads, const gp_progress *progress,
                                 long *n_failed, gp_error *err);

/* The diagram of a d-dimensional case (det_nd.h; docs/CHAOS.md, "d-dimensional models"):
 * one branch (branch 0) per direction by natural-parameter continuation from the start
 * state seed (d numbers, at t = 0 of the first value of each direction): at each value one
 * Lyapunov run (gp_det_nd_lyapunov with o->lyap) from the branch's stroboscopic state at the
 * previous value, whose last o->points stroboscopic states are the points (d numbers each)
 * and whose largest exponent, spread and period (the least p <= 8 whose p-period map has a
 * stable fixed point within 0.05 of the last state, gp_det_nd_periodic_orbit, when
 * lambda1 < 0; else the return test) fill task (direction, value, 0). No attractor search
 * (the 2-D basin maps have no d-dimensional twin here). b comes from gp_bifurcation_init;
 * its per-task arrays are resized for d (b->dim). The cases are built first, in order; the
 * two directions then run on up to two OpenMP threads, each in value order, so the bits
 * do not depend on threads. A failed value is recorded (GP_BIF_FAILED, *n_failed, the
 * first message in err) and the branch goes on from its last state. progress: one unit
 * per value and direction. */
gp_status gp_bifurcation_nd(gp_bifurcation *b, const gp_sweep_spec *spec,
                            gp_sweep_case_fn point_case, void *ctx, const double *seed,
                            const gp_bif_opts *o, int threads, const gp_progress *progress,
                            long *n_failed, gp_error *err);

/* ---- the random side: the largest Lyapunov exponent of the noisy system -------------- */

/* The exponents of sample paths of the noisy model x'' + ... = ... + xi(t), E xi xi = D delta
 * (docs/MODELS.md §2), each path with its own variational equation: for additive noise the
 * tangent vectors obey the deterministic variational equation along the noisy path, with
 * the same saltation matrices at its events (docs/CHAOS.md §6). A path advances by steps of
 * h = T / steps_per_period: the noise-free hybrid flow with its tangents over the step
 * (gp_var_flow), then the velocity kick v += sqrt(D h) z_j (a Lie-Trotter splitting; a state
 * resting on a wall is released by a kick into the gap and kept by one into the wall), then
 * QR. z_j, step j = 0, 1, ... from t0 (transient included), of sample k is the normal of the
 * Monte Carlo engine's streams: Philox4x32-10 keyed by seed, counter (j / 4, 0, k), variate
 * j % 4 (src/mc/normal.h), so the bits depend on neither threads nor order. */
typedef struct gp_noisy_lyap_opts {
    long samples;          /* sample paths, >= 2 */
    unsigned long long seed;
    long transient;        /* periods integrated and discarded per path */
    long periods;          /* averaging periods per path, >= 1 */
    int steps_per_period;  /* noise steps per period, >= 1 */
    int threads;           /* OpenMP threads over the paths (0: the default) */
    gp_flow_opts flow;     /* tolerances of the deterministic part */
} gp_noisy_lyap_opts;

/* Defaults: 64 samples, seed 1, transient 50, periods 200, 50 steps a period, threads 0,
 * flow rtol 1e-10, atol 1e-12. */
void gp_noisy_lyap_opts_default(gp_noisy_lyap_opts *o);

typedef struct gp_noisy_lyap_result {
    int dim;
    long samples;
    double mean[GP_LYAP_MAX_DIM]; /* per unit time: the mean over the paths (QR column order) */
    double se[GP_LYAP_MAX_DIM];   /* its standard error, sd / sqrt(samples) (NaN if a path
                                     stuck: its exponents are -inf) */
    long stuck_paths;             /* paths that stuck to a wall while averaging */
    long impacts;                 /* rattle impacts while averaging, all paths */
    double time;                  /* averaging time per path, periods T */
    double *per_sample;           /* samples x dim, per unit time; owned
                                     (gp_noisy_lyap_result_free) */
} gp_noisy_lyap_result;

/* The exponents of o->samples paths of m with noise intensity D >= 0 that all start at
 * start (dim = 2 numbers, a free state) at t0. The caller frees r. */
gp_status gp_lyapunov_noisy(const gp_model *m, double D, const gp_noisy_lyap_opts *o, double t0,
                            const double *start, gp_noisy_lyap_result *r, gp_error *err);
void gp_noisy_lyap_result_free(gp_noisy_lyap_result *r);

/* ---- the random side: peaks of the steady density (P-bifurcation) ------------------- */

#define GP_PEAKS_MAX 16

/* The peaks of the periodic steady density at phase 0 (t = kT) of one parameter value: a
 * change in their number as the parameter moves is a phenomenological (P-) bifurcation
 * (Arnold 1998, ch. 9), e.g. a unimodal density becoming bimodal where two periodic
 * solutions coexist. */
typedef struct gp_density_peaks {
    int n_joint;                 /* local maxima of p(x, v) on the case's display grid above
                                    peak_threshold x its maximum (gp_sweep_count_peaks) */
    double joint_x[GP_PEAKS_MAX], joint_v[GP_PEAKS_MAX], joint_p[GP_PEAKS_MAX];
                                 /* the highest min(n_joint, GP_PEAKS_MAX), highest first: bin
                                    centre and density */
    int n_marginal;              /* local maxima of the displacement marginal p(x) above
                                    peak_threshold x its maximum (a plateau counts once) */
    double marginal_x[GP_PEAKS_MAX], marginal_p[GP_PEAKS_MAX]; /* highest first */
    double mass;                 /* probability in the box */
    int stepped;                 /* 1: the density came from stepping (steady state failed) */
} gp_density_peaks;

/* The peaks of the steady density of the point whose case is c, computed as gp_sweep_eval
 * computes its density (gp_pi_steady with s->steady_tol, stepping as the fall-back), with
 * s->peak_threshold. threads: of the path integration (the result does not depend on it). */
gp_status gp_density_peaks_compute(const gp_case *c, const gp_sweep_spec *s, int threads,
                                   const gp_progress *progress, gp_density_peaks *out,
                                   gp_error *err);


/* The random response at every value i with i % n_parts == part (0, 1: all): the density
 * peaks into b->peaks, and with noisy (may be NULL: not) the largest exponent of the noisy
 * system (gp_lyapunov_noisy from the case's [initial] mean, the case's D) into b->noisy;
 * the arrays are allocated here and freed by gp_bifurcation_free. One value after the other,
 * each with threads OpenMP threads. A failed value is recorded (GP_BIF_FAILED; *n_failed,
 * err holds the first message) and the others go on. progress: one unit per value; a
 * nonzero answer stops with GP_ERR_INTERRUPTED. */
gp_status gp_bifurcation_random(gp_bifurcation *b, const gp_sweep_spec *spec,
                                gp_sweep_case_fn point_case, void *ctx,
                                const gp_noisy_lyap_opts *noisy, int part, int n_parts,
                                int threads, const gp_progress *progress, long *n_failed,
                                gp_error *err);

GP_END_DECLS

#endif
