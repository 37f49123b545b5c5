/* A whole run of the d-dimensional engine (nd.h): from a Gaussian start, planned split
 * steps of length h to each output time, the result's outputs (docs/MODELS.md §8.5:
 * mass, mean vector, covariance matrix, every 1-D and 2-D marginal, optionally the full
 * density) at each, under the run control of run.h (progress, interrupt, checkpoints,
 * resume). Numerics only: no I/O.
 *
 * Steps run in stretches that end at every output and at every multiple of
 * GP_ND_RUN_STRETCH steps from the start; progress, checkpoints and stops happen at
 * stretch ends only. Within a stretch consecutive steps share their merged half flows
 * (gp_nd_step_run), so the stretches are fixed by the problem alone: a run resumed from
 * any of its checkpoints gives the same bits as one never stopped, for every thread
 * count. */
#ifndef GEARPI_ND_RUN_H
#define GEARPI_ND_RUN_H

#include "gearpi/error.h"
#include "gearpi/nd.h"
#include "gearpi/nd_split.h"
#include "gearpi/nd_result.h"
#include "gearpi/run.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

#define GP_ND_RUN_STRETCH 16

typedef struct gp_nd_problem {
    gp_nd_grid grid;
    gp_nd_linear model;
    char coord[GP_ND_MAX_DIM][8];  /* coordinate names, in the grid's axis order */
    double mean0[GP_ND_MAX_DIM];   /* the initial Gaussian: mean */
    double cov0[GP_ND_MAX_DIM * GP_ND_MAX_DIM]; /* and covariance, d x d */
    double t0, h;                  /* start time, step (units of time) */
    int n_times;                   /* output times, ascending, after or at t0, each */
    const double *times;           /* within 1e-6 h of a whole number of steps (not owned) */
    int keep_density;              /* the frames keep the full density */
    int threads;                   /* 0: all; the bits do not depend on it */
    /* A nonlinear model (nd_split.h), when `nonlinear` is set: it replaces `model`, and each
     * step runs with the kicks tabulated from its start time (the kick contexts are not
     * owned and must outlive the run). */
    int nonlinear;
    gp_nd_split_model split;
    /* Reliability per mesh (nd_reliability.h): n_meshes > 0 fills every frame's mesh_rel
     * (the force contexts are not owned and must outlive the run). */
    int n_meshes;
    gp_nd_mesh mesh[GP_ND_MAX_MESHES];
    /* The start density (grid.size values, not owned), or NULL: the Gaussian above. */
    const double *start_density;
    /* Richardson extrapolation in time (GP_ND_EXTRAPOLATE_*): with RICHARDSON the run steps
     * a second density with 2h beside the one with h (same start, same outputs, each a
     * multiple of 2h) and makes every frame from (4 p_h - p_2h) / 3 (docs/NDIM.md §13).
     * start_density_2h: the 2h run's own start (not owned), or NULL: the same start. */
    int extrapolate;
    const double *start_density_2h;
    /* With meshes: the window W of the mean rates per mesh (time; 0: none, the frames'
     * win are their instantaneous rates). Output t gets the trapezoid mean of the rates of
     * the densities at the steps in (t - W, t] (W rounded to whole steps, at least one, cut
     * at the previous output and at the start or resume: the MC's window, mc_nd.h) in its
     * mesh_rel[i].win (nd_reliability.h); the result's rate_window is W in whole steps. */
    double rate_window;
} gp_nd_problem;

#define GP_ND_EXTRAPOLATE_NONE 0
#define GP_ND_EXTRAPOLATE_RICHARDSON 1

/* The state of a run handed to the checkpoint callback (run.h) and taken back by resume:
 * the density after `step` steps from t0 and the result so far (the first frames_done
 * frames and the history). With Richardson extrapolation the density is 2 x grid.size
 * values: the h run's, then the 2h run's after step / 2 steps (gp_nd_state_values). Owned
 * by the run during the callback; when resuming, the caller's (read only). */
typedef struct gp_nd_snapshot {
    long step;
    int frames_done;
    const double *density;     /* grid.size values */
    const gp_nd_result *result;
} gp_nd_snapshot;

/* The values of a run's state (gp_nd_snapshot.density): grid.size, twice that with
 * Richardson extrapolation. */
long gp_nd_state_values(const gp_nd_problem *pb);

/* Run pb into *r (allocated here: free with gp_nd_result_free; method "pi", scheme
 * "split"). rc may be NULL. GP_ERR_INVALID for an output time off the step or before t0
 * (off 2h with Richardson),
 * GP_ERR_INTERRUPTED after a stop (the checkpoint, if any, written), the engine's errors
 * otherwise; on error *r is empty. */
gp_status gp_nd_run(const gp_nd_problem *pb, const gp_run_control *rc, gp_nd_result *r,
                    gp_error *err);

/* The planned steps of pb, for callers that step densities themselves (the periodic steady
 * state, nd_steady.h). Opaque; keeps what it needs of pb (the kick contexts and pb itself
 * must outlive it). */
typedef struct gp_nd_stepper gp_nd_stepper;

/* Plan pb's step. With cache_steps > 0 the kick tables of steps k and k + cache_steps are
 * the same (made once, at t0 + (k mod cache_steps) h: a periodic excitation whose period is
 * cache_steps steps); 0: made for every step at t0 + k h, as gp_nd_run does. */
gp_status gp_nd_stepper_make(const gp_nd_problem *pb, long cache_steps, gp_nd_stepper **out,
                             gp_error *err);
void gp_nd_stepper_free(gp_nd_stepper *s);

/* Steps first .. first + steps - 1 (step k from t0 + k h) on the density p in place. */
gp_status gp_nd_stepper_run(gp_nd_stepper *s, double *p, long first, long steps,
                            gp_error *err);

/* Memory and work of a run, before it starts (gearpi pi --dry-run). */
typedef struct gp_nd_estimate {
    long nodes;            /* grid nodes */
    long steps;            /* steps to the last output */
    int passes_per_step;   /* 1-D passes per step in a run (merged half flows) */
    double density_bytes;  /* the densities: 8 bytes a node each (Richardson: the h and 2h
                              runs' and, without kept densities, the combination's) */
    double buffer_bytes;   /* the passes' fiber-block buffers, all threads */
    double frames_bytes;   /* the frames: marginals, moments and the kept densities */
    double bytes;          /* all of them: the run's peak, beyond the program itself */
    double node_passes;    /* nodes x passes over the run (Richardson: both runs', 1.5 x) */
} gp_nd_estimate;

/* The estimate of pb's run for `threads` threads (0: all). */
gp_status gp_nd_run_estimate(const gp_nd_problem *pb, gp_nd_estimate *e, gp_error *err);

/* Measure the engine's cost of one pass per node on this machine: the CPU-independent
 * wall seconds per node and pass of a few planned steps of pb's model on a grid of about
 * 2e5 nodes of pb's dimension (or on pb's own grid if smaller), with `threads` threads. */
gp_status gp_nd_measure_pass_cost(const gp_nd_problem *pb, double *seconds_per_node_pass,
                                  gp_error *err);

GP_END_DECLS

#endif
