/* Path integration (MODELS.md §3): the joint density p(x, v, t) of a gear model advanced step
 * by step, p_n = W_n p_{n-1}, with W_n the sparse step operator of the chosen scheme.
 * For a periodic system the operator depends only on the phase n mod M (M = T/dt):
 * each phase is planned once and reused every period (FFTW's plan/execute).
 *
 * Two levels, as in NLopt/FFTW: a handle (gp_pi_create / gp_pi_step / gp_pi_free) that
 * advances a density one step at a time, and a driver (gp_pi_run) that runs from the
 * initial Gaussian to the end time and fills a gp_result. Inputs are plain structs (the
 * model, the noise intensity, the grid, the times), never a case file. Units: all
 * dimensionless (MODELS.md §2); D is the delta intensity of MODELS.md §1. */
#ifndef GEARPI_PI_H
#define GEARPI_PI_H

#include <stddef.h>

#include "gearpi/error.h"
#include "gearpi/model.h"
#include "gearpi/result.h"
#include "gearpi/run.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

#define GP_PI_TRUNCATION_DEFAULT 6.0 /* standard deviations (Mahalanobis radius) */
#define GP_PI_POINTS_DEFAULT 2       /* Gauss–Legendre points per cell and axis (a case's) */

/* The problem: model, noise, box and grid, initial density. */
typedef struct gp_pi_problem {
    gp_model model;
    double D;                         /* delta intensity, D > 0 */
    double x_lo, x_hi, v_lo, v_hi;    /* the box */
    int cells_x, cells_v;             /* cells per axis */
    int points;                       /* source schemes: Gauss–Legendre points per cell and axis */
    double mean_x, mean_v;            /* initial density: independent Gaussians ... */
    double var_x, var_v;              /* ... with these variances (> 0) */
} gp_pi_problem;

/* Options of the numerics. Set with gp_pi_opts_default, then change fields. */
typedef struct gp_pi_opts {
    char scheme[32];     /* a registered scheme (gp_pi_scheme_names): "spline" (default),
                            "closed-form", "closure", "degenerate" */
    double dt;           /* step (> 0). Periodic systems need T/dt integer (to 1e-9) */
    double truncation;   /* q kept within this Mahalanobis radius (default 6: tail e^-18) */
    int normalize;       /* -1: scheme default (on for source schemes); 0 off; 1 rescale each
                            source point's Gaussian q so that its quadrature mass over the
                            grid pattern (continued beyond the box) is 1; the degenerate
                            scheme instead uses its conservative form, in which each source
                            point's total over the grid is exactly 1 (0: the literal scheme) */
    int renormalize;     /* 1: rescale the density to mass 1 after every step (default 0) */
    int per_step;        /* 1: rebuild the operator every step instead of planning phases
                            (for T/dt not an integer); default 0 */
    int threads;         /* OpenMP threads (0: OpenMP default); results do not depend on it */
    gp_flow_opts flow;   /* tolerances of the deterministic flow (the means of q) */
    double mass_warning; /* gp_pi_run: warn (gp_result.warnings) when the mass in box has fallen
                            by more than this since the start; >= 1: never */
    /* spline scheme options (0: its defaults; docs/SPLINE.md): spline_outside 0 zero beyond
     * the box (absorbing), 1 the tail continuation; B-spline degrees 3 or 5 per axis;
     * Gauss–Hermite nodes 1..64 */
    int spline_outside, spline_degree_x, spline_degree_v, spline_hermite;
    /* rattle model, s < 1: the spline's wall node at rest (v = 0) on a wall that the force does
     * not press: 0 the mean of its two wall neighbours (default), 1 its own point value
     * (unstable at low restitution: docs/SPLINE.md, "Low restitution") */
    int spline_wall_rest_point;
    /* spline and split schemes: negative node values after a step (interpolation overshoot):
     * 0 set to 0 and the mass this adds taken back from the positive values in proportion
     * (default), 1 set to 0, 2 kept (no clipping: the step is then linear) */
    int spline_clip;
    gp_absorb absorb;    /* gp_pi_run: first passage into this region (inactive by default):
                            the density there is set to 0 at the start and after every step
                            (gp_pi_absorb), the result gets survival and first passage.
                            Rattle model, x < -1 or x > 1: the first impact on that wall
                            (gp_absorb_wall; spline and degenerate schemes, inside their steps) */
} gp_pi_opts;

#define GP_PI_MASS_WARNING_DEFAULT 1e-3

/* A registered path-integration scheme as the case reader, the CLI and messages see it
 * (the registry: src/pi/engine/schemes.c). Static data owned by the library. */
typedef struct gp_pi_scheme_info {
    const char *name;      /* its pi.scheme name: "spline", "closed-form", ... */
    const char *summary;   /* one line for --help and messages */
    unsigned models;       /* the model types it serves: bit (1u << gp_model_type) */
    int normalize_default; /* pi.normalize when the case does not set it */
    int first_impact;      /* 1: absorbs a path at its first impact on a wall of the rattle
                              model inside its steps (gp_absorb_wall); 0: refuses that region
                              (every scheme serves the levels that gp_pi_absorb empties) */
    unsigned excitation;   /* the excitation features of MODELS.md §8.4 it takes
                              (GP_EXCITATION_*, model.h; 0: the models' own excitation only) */
} gp_pi_scheme_info;

/* The number of registered schemes; entry 0 is the default scheme. */
int gp_pi_scheme_count(void);
/* Scheme i in [0, gp_pi_scheme_count()), NULL outside. */
const gp_pi_scheme_info *gp_pi_scheme_at(int i);
/* Scheme by name (case-insensitive), NULL if unknown. */
const gp_pi_scheme_info *gp_pi_scheme_find(const char *name);
/* Whether scheme s takes the excitation of m (gp_model_excitation): GP_OK, or
 * GP_ERR_UNSUPPORTED with a message that names what it does not take and the schemes that
 * serve m's model and take all of it. The one place this is decided (engine and case
 * reader). */
gp_status gp_pi_scheme_check(const gp_pi_scheme_info *s, const gp_model *m, gp_error *err);

/* The registered names joined by sep, in registry order, into buf (size bytes, truncated
 * if short); returns buf. */
const char *gp_pi_scheme_names(char *buf, size_t size, const char *sep);

/* Defaults: scheme the registry's first entry ("spline", as in the case file), dt 0 (must be set), truncation 6, normalize -1,
 * renormalize 0, per_step 0, threads 0, flow from gp_flow_opts_default but with rtol 1e-8
 * and atol 1e-10 (far below the width of q: engine.c), mass_warning 1e-3. */
void gp_pi_opts_default(gp_pi_opts *o);

/* What a run measured (filled by gp_pi_get_stats). */
typedef struct gp_pi_stats {
    int phases;              /* operators planned per period (1 for autonomous systems) */
    long planned;            /* operators built so far (phases, or steps when per_step) */
    long steps;              /* steps taken */
    long nnz;                /* entries of all planned operators */
    double plan_seconds;     /* wall time spent building operators */
    double step_seconds;     /* wall time spent applying them */
    int normalized;          /* q normalised per source point (requested, and the scheme
                                gives the totals: the Gaussian schemes; before the first
                                step: as requested) */
    /* Truncation loss of source point j: 1 - (quadrature mass of the kept part of the
     * untruncated q(. | X_j) on the grid's point pattern, continued beyond the box), i.e.
     * the mass the truncation at opts.truncation standard deviations and the quadrature
     * drop (negative if the quadrature overshoots); mass leaving the box is not counted. */
    double source_loss_max;  /* largest |loss_j| over source points of all planned phases */
    /* Per step: sum_j w_j p_j loss_j, the mass the unnormalised q drops in that step
     * (normalisation puts it back). */
    double step_loss_max;    /* largest |step loss| */
    double step_loss_sum;    /* sum over steps of |step loss| */
    double step_loss_net;    /* sum over steps of the signed step loss */
    double renorm_kept;      /* renormalize: product over the steps of the mass in box before
                                the rescaling (the probability the steps kept); 1 otherwise */
} gp_pi_stats;

typedef struct gp_pi gp_pi; /* opaque: grid, planned phases, current density */

/* Create an engine for pb with options o, with the initial Gaussian of pb at time t0
 * (evaluated on the points, not rescaled). Checks the model, scheme, grid and step.
 * *out is owned by the caller: free with gp_pi_free. */
gp_status gp_pi_create(gp_pi **out, const gp_pi_problem *pb, const gp_pi_opts *o, double t0,
                       gp_error *err);

/* Release the engine (pi may be NULL). */
void gp_pi_free(gp_pi *pi);

/* Advance the density one step, t -> t + dt (planning the phase if not yet planned). */
gp_status gp_pi_step(gp_pi *pi, gp_error *err);

/* Current time t0 + n dt, and the number of steps n taken. */
double gp_pi_time(const gp_pi *pi);
long gp_pi_steps(const gp_pi *pi);

/* The native points: count, coordinates, quadrature weights (owned by pi). */
int gp_pi_n_points(const gp_pi *pi);
const double *gp_pi_points_x(const gp_pi *pi);
const double *gp_pi_points_v(const gp_pi *pi);
const double *gp_pi_points_w(const gp_pi *pi);

/* The current density on the native points (owned by pi; valid until the next step). */
const double *gp_pi_density(const gp_pi *pi);

/* The probability the last step absorbed inside it (o->absorb: the spline's pairs whose
 * paths meet the region or impact the absorbing wall, the degenerate scheme's start points
 * whose step impacts it), left out of the density: the step's loss of mass less what it
 * lost through the box edges, dropped where the flow sticks or lost to truncation. 0 before
 * the first step, after gp_pi_restore and without an absorbing region. */
double gp_pi_step_absorbed(const gp_pi *pi);

/* Replace the current density (n = gp_pi_n_points values, copied); what the last step
 * absorbed is forgotten (gp_pi_step_absorbed and the next gp_pi_absorb count from here).
 * GP_ERR_INVALID, naming the point, for a value that is not finite. */
gp_status gp_pi_set_density(gp_pi *pi, const double *p, gp_error *err);

/* Continue a run: set the step count to steps (time t0 + steps dt), the density to p
 * (n values, copied) and the accumulated loss statistics (step_loss_*, source_loss_max,
 * normalized, renorm_kept) to those of carried, as an engine that took those steps would
 * have them; the next gp_pi_step then gives the same bits as in that engine. */
gp_status gp_pi_restore(gp_pi *pi, long steps, const double *p, const gp_pi_stats *carried,
                        gp_error *err);

/* First passage: set the current density to 0 at the native points inside the open
 * region a (x < level or x > level; points on x = level, to 1e-9 of the box width, keep
 * their value: see engine.c); *removed (may be NULL) gets the probability absorbed: the
 * native-quadrature mass taken, sum w_i p_i over those points (for the spline scheme the
 * integral of the interpolant it removes), plus what the steps since the last call absorbed
 * inside them (gp_pi_step_absorbed; with o->absorb the spline's paths through the region,
 * and on the rattle model the first impacts on the wall, where no point lies beyond it).
 * Does nothing when a is NULL or inactive. Always GP_OK. */
gp_status gp_pi_absorb(gp_pi *pi, const gp_absorb *a, double *removed, gp_error *err);
/* The native points that gp_pi_absorb empties for region a: inside[i] = 1 or 0 (n bytes,
 * caller's); returns 1 if any point is inside, 0 if none or a is NULL or inactive. */
int gp_pi_region_mask(const gp_pi *pi, const gp_absorb *a, unsigned char *inside);

/* The absorbing region of the engine's options (o->absorb, active or not; owned by pi), and
 * the step length dt: what the one-period operator of steady.h needs to know of a first-
 * passage run. */
const gp_absorb *gp_pi_absorbing(const gp_pi *pi);
double gp_pi_step_length(const gp_pi *pi);

/* Value at (x, v) of the scheme's interpolant of the current density (0 outside the box). */
double gp_pi_interpolate(const gp_pi *pi, double x, double v);

/* The current density on the bins of d (joint[iv * d->nx + ix], caller's array of nx * nv):
 * the method's own resampling where it has one, else the bin average of the interpolant
 * estimated with a 4 x 4 midpoint rule in each bin (source schemes). */
gp_status gp_pi_display(const gp_pi *pi, const gp_display *d, double *joint, gp_error *err);

/* Mass, mean and covariance (var x, cov xv, var v) and region masses (x < -1, |x| <= 1,
 * x > 1) of the current density by the native quadrature. */
void gp_pi_moments(const gp_pi *pi, double *mass, double mean[2], double cov[3],
                   double region[3]);

/* Statistics so far. */
void gp_pi_get_stats(const gp_pi *pi, gp_pi_stats *s);

/* The state of a gp_pi_run between two steps: enough to continue it bit for bit
 * (checkpoint.h keeps it in a file). */
typedef struct gp_pi_snapshot {
    long steps;        /* steps taken since out->t0 */
    double *density;   /* result.n_native values after those steps */
    gp_result result;  /* what the run has produced so far: native points, the frames of the
                          output times passed (result.n_frames of them) and the mass history
                          (steps + 1 entries); display grid as the run's. result.steady: what
                          the run's result carries (0 from gp_pi_run, unless the run was
                          itself resumed from a snapshot that had it; the caller may fill it:
                          gearpi pi --steady); a run resumed from the snapshot copies it into
                          its result */
    gp_pi_stats stats; /* the engine's statistics (gp_pi_restore takes the losses from it) */
} gp_pi_snapshot;

/* The start density of gp_pi_run: fn (NULL: none) is called once on the run's engine,
 * after it is created at out->t0 with the initial Gaussian and before the first frame and
 * step (not when resuming); it may replace the density, e.g. by the periodic steady state
 * (steady.h, gp_pi_steady), and must leave the step count at 0. A status other than GP_OK
 * stops the run with it. */
typedef gp_status (*gp_pi_start_fn)(void *ctx, gp_pi *pi, gp_error *err);
typedef struct gp_pi_start {
    gp_pi_start_fn fn;
    void *ctx;
} gp_pi_start;

/* What the driver produces. */
typedef struct gp_pi_outputs {
    double t0, t_end;          /* start and end (t_end - t0 a whole number of steps) */
    int n_times;               /* output times, ascending, each on the step grid */
    const double *times;
    int display_nx, display_nv; /* display grid (bins) over the box */
    gp_pi_start start;         /* the start density (fn NULL: pb's initial Gaussian) */
} gp_pi_outputs;

/* Run from the initial density at out->t0 (or out->start's) to out->t_end and fill r
 * (allocated here: free with gp_result_free). r gets method "pi", the scheme, D, period,
 * dt, native points, one frame per output time (native density, display density of
 * gp_pi_display, marginals integrated from the display density, mean, covariance, mass and
 * region masses by the native quadrature), the mass after every step,
 * normalized / renormalized and truncation_loss (= stats.step_loss_max), and warnings
 * (mass lost beyond o->mass_warning, mass above 1, a step too long for the system's time
 * scales: see run.c). noise_given, case_text, version and wall_seconds are left for the
 * caller. stats may be NULL. Numerical faults (a density that is not finite, a negative
 * total mass, a transition that cannot be computed) fail with GP_ERR_NUMERIC or
 * GP_ERR_STEP naming the step and the point; r is then empty.
 * rc (NULL: none; run.h) reports every step, stops on request (GP_ERR_INTERRUPTED, after a
 * checkpoint), hands a gp_pi_snapshot to rc->checkpoint every rc->checkpoint_every steps,
 * and resumes from rc->resume (a const gp_pi_snapshot *): a run resumed from a snapshot
 * takes the same steps on the same operators and gives the same bits as one never
 * stopped. */
gp_status gp_pi_run(const gp_pi_problem *pb, const gp_pi_opts *o, const gp_pi_outputs *out,
                    const gp_run_control *rc, gp_result *r, gp_pi_stats *stats, gp_error *err);

/* Resources of a run, estimated from the problem alone before anything is allocated. */
typedef struct gp_pi_resources {
    long points;           /* native points */
    int phases;            /* operators kept (one per phase of the period; 1 with per_step) */
    long steps;            /* steps from out->t0 to out->t_end */
    double nnz_phase;      /* estimated entries of one step operator */
    double nnz;            /* ... of all operators kept (phases x nnz_phase) */
    double operator_bytes; /* the operators kept, plus one being built */
    double result_bytes;   /* frames and mass history */
    double bytes;          /* estimated peak memory of the run, in bytes */
    double multiply_adds;  /* work of the steps: steps x nnz_phase */
    double passes_per_step; /* matrix-free schemes (split): 1-D passes per step; 0 otherwise */
    double node_passes;    /* ... their work: steps x passes_per_step x points */
} gp_pi_resources;

/* Estimate the resources of gp_pi_run(pb, o, out): checks what can be checked without
 * allocating (model, scheme, step, T/dt, end and output times) and fills *res. The
 * estimate of the operator entries counts the grid points within the truncation radius
 * of a free-flight transition (Gaussian schemes) or the B-spline patches met by the
 * Gauss–Hermite start points (spline); it aims at a factor of 2 of the real count. */
gp_status gp_pi_estimate(const gp_pi_problem *pb, const gp_pi_opts *o, const gp_pi_outputs *out,
                         gp_pi_resources *res, gp_error *err);

GP_END_DECLS

#endif
