/* Monte Carlo simulation of the three gear models (MODELS.md §4): N sample paths of
 * dX = A(X, t) dt + B dW from an initial Gaussian, with a weak order-2 scheme for
 * additive noise and the discontinuities (stiffness switches, contact crossings, impacts,
 * sticking) located inside the steps; histograms, moments and region masses with standard
 * errors, accumulated on the fly (memory independent of N). A sample path depends only on
 * (seed, sample index), so the result is bit-identical for any number of threads.
 * The method and its conventions are described in src/mc/mc.c. */
#ifndef GEARPI_MC_H
#define GEARPI_MC_H

#include "gearpi/error.h"
#include "gearpi/model.h"
#include "gearpi/run.h"
#include "gearpi/result.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

/* Samples per block: the unit of work of a thread and of the vectorised kernels. */
#define GP_MC_BLOCK 1024
/* Blocks are grouped into at most this many chunks whose moment sums are merged in a
 * fixed order (bit-identical results for any thread count). */
#define GP_MC_CHUNKS 64
/* Most events (crossings, impacts, splits) resolved inside one step of one sample. */
#define GP_MC_EVENT_CAP 64

/* Doubles of one accumulator record of a snapshot (gp_mc_snapshot.sums). */
#define GP_MC_SNAPSHOT_RECORD 32
/* Event counters kept in a snapshot, in the order of gp_mc_stats: event_steps, crossings,
 * switches, impacts, sticks, releases, capped, escaped. */
#define GP_MC_SNAPSHOT_COUNTS 8

/* The state of a gp_mc_run between two rounds of blocks: the statistics of the finished
 * blocks, enough to continue the run bit for bit (checkpoint.h keeps it in a file). Blocks
 * are grouped in chunks summed in block order; a snapshot holds, per chunk, the first block
 * not yet done and the chunk's sums so far. */
typedef struct gp_mc_snapshot {
    long samples;             /* the run's N */
    int n_output, n_chunks;   /* outputs and chunks of the run */
    int nx, nv;               /* display bins */
    long blocks_done;         /* blocks finished */
    long *next_block;         /* n_chunks: the first block of each chunk not yet done */
    unsigned long long *hist; /* n_output x nv x nx bin counts (x fastest) */
    double *sums;             /* n_output x n_chunks records of GP_MC_SNAPSHOT_RECORD doubles:
                                 the chunk's counts, shift and power sums (accumulate.h);
                                 written and read back as they are */
    long counts[GP_MC_SNAPSHOT_COUNTS]; /* event counters so far */
    /* Reliability counts and survival (gp_mc_opts.reliability or absorb; src/mc/tally.c) of
     * the finished blocks: the per-chunk sums and the integer counters (impact-speed
     * histograms, survival records), as they are; 0 and NULL in a run without them. */
    long n_tally_sums;
    double *tally_sums;
    long n_tally_counts;
    unsigned long long *tally_counts;
} gp_mc_snapshot;

/* Defaults (gp_mc_opts_default and the case keys of [mc]). */
#define GP_MC_SAMPLES_DEFAULT 1000000L    /* samples N */
#define GP_MC_SEED_DEFAULT 1ULL
#define GP_MC_STEPS_PER_PERIOD_DEFAULT 1000 /* the case's mc.dt: T / this */
#define GP_MC_RATE_WINDOW_PARTS_DEFAULT 100 /* rate_window 0: the window is T / this */

/* Plain options of a run. Times are dimensionless; output times must lie on the step
 * grid t_start + k dt (k integer), and so must the stiffness switches of the piecewise
 * model, or they are located inside their step. */
typedef struct gp_mc_opts {
    gp_model model;
    double D;               /* delta intensity of the white noise (MODELS.md §1), >= 0 */
    double mean[2], var[2]; /* initial Gaussian: independent x and v (var >= 0) */
    long samples;           /* N >= 1 */
    double dt;              /* step > 0 */
    double t_start;         /* time of the initial density */
    int n_output;           /* 1 .. GP_MC_MAX_OUTPUT output times ... */
    const double *output;   /* ... ascending, >= t_start (not owned) */
    gp_display display;     /* histogram bins; its bounds are the box of mass and moments */
    unsigned long long seed;
    int threads;          /* 0: the OpenMP default */
    double chatter_time;  /* rattle: an impact sequence accumulating within this time
                             sticks (as gp_flow_opts.chatter_time) */
    double stick_speed;   /* rattle: a rebound slower than this against a pressing
                             force sticks (as gp_flow_opts.atol) */
    double escape;        /* |x| or |v| beyond this: the sample has escaped and is
                             frozen (the smooth model's softening spring diverges) */
    int coarsen;          /* 0 .. GP_MC_MAX_COARSEN: drive the samples with the Wiener path of
                             a run with step dt / 2^coarsen (same seed), each increment the sum
                             of 2^coarsen finer ones: common random numbers for step studies */
    /* Reliability (reliability.h; counting in src/mc/tally.c). reliability = 1: count per
     * sample the crossings of x = +-1 (backlash models) or the wall impacts (rattle) in the
     * window (t - rate_window, t] of every output time t and over the last whole period of
     * the run (T rounded to whole steps), and fill gp_frame.reliability, impact_speed(_hi)
     * and gp_result.period_reliability, with per-sample standard errors. Counting does not
     * change the paths. Snapshots hold the counts (and the survival): a resumed run counts
     * the same bits as one never stopped. */
    int reliability;
    double rate_window; /* > 0, rounded to whole steps (at least one); 0: T/100
                           (T / GP_MC_RATE_WINDOW_PARTS_DEFAULT) */
    /* First passage: a sample entering absorb's region is absorbed (no statistic counts it
     * from then on); gp_result gets the survival and the first-passage-time density at the
     * records: every record_dt (rounded to whole steps; 0: every step) and at the end. */
    gp_absorb absorb;
    double record_dt;
    int absorb_discrete; /* 1: the region is checked at the records only (as a PI run at its
                            steps); 0: after every step and inside it (the crossing located
                            by the event path, or the Hermite interpolant of x). Rattle model,
                            absorb x < -1 or x > 1: the first impact on that wall
                            (gp_absorb_wall), located by the event path in both modes */
} gp_mc_opts;

#define GP_MC_MAX_COARSEN 10

#define GP_MC_MAX_OUTPUT 4096

/* Defaults: D 0, mean 0, var 0, 1e6 samples (GP_MC_SAMPLES_DEFAULT), dt 0 (must be set), t_start 0, no outputs,
 * seed 1, threads 0, chatter_time 1e-9, stick_speed 1e-12, escape 1e3, display 64 x 64 on
 * [-2, 2]^2, coarsen 0, no reliability counting, rate_window 0 (T/100), no
 * absorption, record_dt 0, absorb_discrete 0. The model is zeroed (must be set). */
void gp_mc_opts_default(gp_mc_opts *o);

/* Counts of what happened in a run (or a gp_mc_paths call), summed over all samples. */
typedef struct gp_mc_stats {
    double sample_steps; /* samples x steps */
    long event_steps;    /* steps that needed the event (non-vectorised) path */
    long crossings;      /* piecewise: crossings of |x| = 1 */
    long switches;       /* stiffness switches inside a step (split there) */
    long impacts;        /* rattle: impacts with a wall */
    long sticks;         /* rattle: chatter ended by sticking */
    long releases;       /* rattle: stuck states released */
    long capped;         /* steps whose event count reached the cap (state stuck/accepted) */
    long escaped;        /* samples escaped by the end */
    double seconds;      /* wall time of the run */
    int threads;         /* threads used */
} gp_mc_stats;

/* Run the simulation and fill r (allocated here: free with gp_result_free) with method
 * "mc", one frame per output time (joint density on the display grid, marginals, mean and
 * covariance of the samples inside the box, region masses, mass in box, all with standard
 * errors) and the mass history at the output times. stats may be NULL.
 * GP_ERR_INVALID for bad options, GP_ERR_NOMEM, GP_ERR_INTERRUPTED if progress asked to
 * stop, GP_ERR_NUMERIC naming the sample, the step and the state if a sample's state is
 * not finite at an output or at the end (r is then empty). rc (NULL: none; run.h) is told
 * of every block done and may stop the run; the blocks run in rounds of
 * rc->checkpoint_every blocks (0: one round), rc->checkpoint gets a gp_mc_snapshot after
 * every round but the last and at a stop; a run resumed from one (rc->resume, a const
 * gp_mc_snapshot *) gives the same bits as one never stopped. */
gp_status gp_mc_run(const gp_mc_opts *o, const gp_run_control *rc, gp_result *r,
                    gp_mc_stats *stats, gp_error *err);

/* The states of samples first .. first + count - 1 at every output time, exactly as a run
 * with the same options computes them: states[i * n_output + k] is sample first + i at
 * output k. Single-threaded. stats may be NULL. GP_ERR_NUMERIC as gp_mc_run for a state
 * that is not finite. */
gp_status gp_mc_paths(const gp_mc_opts *o, long first, long count, gp_state *states,
                      gp_mc_stats *stats, gp_error *err);

/* Resources of a run, estimated from the options before anything large is allocated. */
typedef struct gp_mc_resources {
    long blocks;            /* blocks of GP_MC_BLOCK samples */
    int chunks, threads;    /* chunks of blocks, threads that would run */
    long steps;             /* steps per sample */
    double sample_steps;    /* samples x steps */
    double normals;         /* normal variates drawn: sample_steps x 2^coarsen */
    double histogram_bytes; /* bin counts and per-chunk sums of every output */
    double thread_bytes;    /* per-thread block arrays */
    double result_bytes;    /* frames with standard errors */
    double bytes;           /* estimated peak memory, in bytes */
} gp_mc_resources;

/* Check o and estimate its run's resources into *res (GP_ERR_INVALID as gp_mc_run). */
gp_status gp_mc_estimate(const gp_mc_opts *o, const gp_run_control *rc, gp_mc_resources *res,
                         gp_error *err);

/* Name of the integrator, as stored in gp_result.scheme. */
const char *gp_mc_scheme_name(void);

GP_END_DECLS

#endif
