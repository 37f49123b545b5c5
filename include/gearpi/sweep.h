/* Parameter sweeps: the random frequency response of a gear pair (docs/SWEEP.md). A sweep runs
 * one case at many values of one or two numeric case keys (model.omega, noise.s0, ...):
 * at each value the periodic steady density by path integration (steady.h, with stepping
 * as the fall-back) gives a fixed-size record of period-averaged statistics, and the
 * deterministic attractors are followed in both sweep directions by continuation from
 * the previous value's attractors, so that jump hysteresis shows (Kahraman & Singh,
 * "Non-linear dynamics of a spur gear pair", J. Sound Vib. 142 (1990): frequency-response
 * curves by sweeping Omega up and down). The numerics know nothing of files or MPI: a point
 * is computed from its gp_case (built by the caller: gp_sweep_case_fn), and its record
 * depends only on that case and the attractors given (not on the rank or the threads that
 * computed it, nor on what the process computed before). The HDF5 file
 * of a whole sweep (gp_sweep_data) is written by src/io/h5_sweep.c (docs/SWEEP.md).
 * Units: dimensionless (MODELS.md §2); rates per unit dimensionless time. */
#ifndef GEARPI_SWEEP_H
#define GEARPI_SWEEP_H

#include "gearpi/case.h"
#include "gearpi/det.h"
#include "gearpi/error.h"
#include "gearpi/progress.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

#define GP_SWEEP_MAX_PARAMS 2
#define GP_SWEEP_MAX_VALUES 100000    /* per parameter */
#define GP_SWEEP_MAX_POINTS 10000000L /* in all */
#define GP_SWEEP_KEY_MAX 64
#define GP_SWEEP_MAX_ATTRACTORS 8 /* distinct deterministic attractors per point */
#define GP_SWEEP_MAX_BRANCHES 8   /* deterministic branches followed per direction */

/* ---- the sweep specification ----------------------------------------------------- */

typedef struct gp_sweep_spec {
    int n_params;                                 /* 1 or 2 (0: not yet given) */
    char param[GP_SWEEP_MAX_PARAMS][GP_SWEEP_KEY_MAX]; /* "model.omega": section.key */
    int n_values[GP_SWEEP_MAX_PARAMS];
    double *values[GP_SWEEP_MAX_PARAMS];          /* owned (gp_sweep_spec_free) */
    /* path integration at each point */
    int steady;            /* 1: periodic steady state by gp_pi_steady, stepping the case's
                              [time] start..end if it fails; 0: stepping only (default 1) */
    double steady_tol;     /* residual asked of gp_pi_steady (default 1e-9) */
    double peak_threshold; /* a density peak counts if above this fraction of the highest
                              display value (default 0.05) */
    double radius;         /* mass near an attractor: within this distance in (x, v) of
                              one of its stroboscopic states (default 0.25) */
    int rice_points;       /* Gauss-Legendre points of the Rice integrals (default 64) */
    /* deterministic attractors */
    int search_nx, search_nv; /* start states of the attractor search (a basin map over
                                 the box) at the first value of each direction (16 x 12) */
    int search_all;        /* 1: search at every value, new attractors start new branches */
    int transient;         /* periods integrated from the previous state before a return
                              is looked for (default 100) */
    int max_periods;       /* give up (unsettled) after this many more (default 400) */
    double det_tol;        /* return tolerance of stroboscopic states (default 1e-7) */
} gp_sweep_spec;

/* Defaults as documented above, no parameters. */
void gp_sweep_spec_default(gp_sweep_spec *s);

/* Release the value arrays of s (s may be NULL); s keeps its options. */
void gp_sweep_spec_free(gp_sweep_spec *s);

/* Parse values: "a:b:step" (a, a + step, ... up to b within 1e-9 step; step may be
 * negative when b < a) or a comma-separated list "0.5, 0.6, 0.8". *values is malloc'ed
 * (caller frees), *n >= 1. GP_ERR_CASE with the reason otherwise. */
gp_status gp_sweep_parse_values(const char *text, double **values, int *n, gp_error *err);

/* Apply one sweep key (without "sweep."): param, values, param2, values2, method
 * (steady | stepping), steady_tol, peak_threshold, radius, rice_points, search (NX,NV),
 * search_all, transient, max_periods, det_tol. GP_ERR_CASE naming key and value. */
gp_status gp_sweep_spec_set(gp_sweep_spec *s, const char *key, const char *value,
                            gp_error *err);

/* Check a complete spec: one or two parameters with values, distinct, not sweep.* keys. */
gp_status gp_sweep_spec_check(const gp_sweep_spec *s, gp_error *err);

/* The options (everything but the values) as canonical "key = value\n" lines; malloc'ed. */
char *gp_sweep_spec_format(const gp_sweep_spec *s);

/* Points: n_values[0] x n_values[1] (x 1 for one parameter), index = i2 * n1 + i1. */
long gp_sweep_n_points(const gp_sweep_spec *s);

/* ---- the case of one point ---------------------------------------------------------- */

/* Split a case file's text: the [sweep] section's "key = value" entries go to the spec (as
 * gp_sweep_spec_set), the rest is returned in *rest (malloc'ed, same line count: the
 * [sweep] lines are blanked, so the case reader's line numbers stay right). */
gp_status gp_sweep_split_text(const char *text, const char *name, gp_sweep_spec *s,
                              char **rest, gp_error *err);

/* The case of point index (0 .. gp_sweep_n_points - 1) of a sweep, built by the caller:
 * the numerics do not read case files (the case-file builder is gp_sweep_problem_case of
 * sweep_case.h, in the I/O layer). On GP_OK *c is filled and its taker frees it with
 * gp_case_free; otherwise the reason is in err. */
typedef gp_status (*gp_sweep_case_fn)(void *ctx, long index, gp_case *c, gp_error *err);

/* The parameter values of point index into v[0], v[1] (v[1] = 0 for one parameter). */
void gp_sweep_point_values(const gp_sweep_spec *s, long index, double v[2]);

/* ---- deterministic attractors and branches ----------------------------------------- */

/* A periodic attractor by its stroboscopic states at t = kT (phase 0). */
typedef struct gp_sweep_attractor {
    int period;                       /* p (1..GP_DET_MAX_ORDER) */
    gp_state cycle[GP_DET_MAX_ORDER]; /* the p states, from the one of least x */
} gp_sweep_attractor;

typedef struct gp_sweep_attractors {
    int n;
    gp_sweep_attractor a[GP_SWEEP_MAX_ATTRACTORS];
} gp_sweep_attractors;

/* Columns of a branch record (one branch at one value). status: 1 periodic (settled),
 * -1 unsettled (no return within max_periods: the statistics are over the last
 * GP_DET_MAX_ORDER periods), -2 escaped or the integration failed, 0 absent (not yet
 * started or ended by merging). merged: the branch's state at this value coincided with
 * branch k's (then it ends: a jump onto k), else -1. x_min .. load_rms: over one cycle of
 * p periods, 64 samples per period; load = the mesh force (gp_sweep_mesh_force). The
 * cycle's stroboscopic states follow as x0..x7, v0..v7 (unused: 0). */
enum {
    GP_SWEEP_DET_STATUS = 0,
    GP_SWEEP_DET_PERIOD,
    GP_SWEEP_DET_X,     /* stroboscopic state of least x */
    GP_SWEEP_DET_V,
    GP_SWEEP_DET_X_MIN,
    GP_SWEEP_DET_X_MAX,
    GP_SWEEP_DET_X_MEAN,
    GP_SWEEP_DET_X_RMS, /* about x_mean */
    GP_SWEEP_DET_LOAD_RMS,
    GP_SWEEP_DET_MERGED,
    GP_SWEEP_DET_CYCLE_X, /* GP_DET_MAX_ORDER values */
    GP_SWEEP_DET_CYCLE_V = GP_SWEEP_DET_CYCLE_X + GP_DET_MAX_ORDER,
    GP_SWEEP_DET_COUNT = GP_SWEEP_DET_CYCLE_V + GP_DET_MAX_ORDER
};
/* Column names (GP_SWEEP_DET_COUNT entries). */
extern const char *const gp_sweep_det_names[GP_SWEEP_DET_COUNT];

/* Follow the deterministic branches along one row of the sweep spec (index2 fixed: the
 * points index2 * n1 + i1, their cases from point_case(ctx, ...)) in one direction (+1:
 * i1 = 0, 1, ...; -1: from the last value down): at the first value an attractor search (a
 * basin map of search_nx x search_nv start states over the case's box), then at each next
 * value every live branch is integrated from its previous stroboscopic state. out: n1 x
 * GP_SWEEP_MAX_BRANCHES x GP_SWEEP_DET_COUNT doubles, indexed by i1 (not by the order of
 * the walk). threads: of the searches (results do not depend on it). progress: one unit
 * per value. */
gp_status gp_sweep_det_row(const gp_sweep_spec *spec, gp_sweep_case_fn point_case, void *ctx,
                           int index2, int direction, int threads, const gp_progress *progress,
                           double *out, gp_error *err);

/* Columns of a branch record of a d-dimensional case (gp_sweep_det_nd_row; the same
 * GP_SWEEP_DET_COUNT doubles per branch and value as the plane's, in /det/up and /det/down):
 * status and period as above (1 periodic: the p-period map has a fixed point near the
 * branch's last state, Newton's, with every Floquet multiplier inside the unit circle, or
 * its states return within det_tol; -1 unsettled, -2 failed); the stroboscopic state at
 * t = kT in the engine's order (x1 .. xN, v1 .. vN; x, v, eta), Newton's fixed point when
 * periodic (the cycle's state of least first coordinate), 0 beyond d; per mesh i = 1, 2
 * (as the random record's: x_i the i-th coordinate) x_min, x_max, x_mean, x_rms (about
 * x_mean) and load_rms (gp_sweep_nd_mesh_force) over one cycle, 64 samples per period (NaN
 * beyond the case's meshes); merged (-1: one branch per direction); lambda1, the largest
 * Lyapunov exponent per period (gp_bifurcation_nd); multiplier, the largest modulus of the
 * Floquet multipliers of Newton's orbit (NaN if none). The rest 0. */
#define GP_SWEEP_DET_ND_MAX_DIM 6 /* = GP_LYAP_MAX_DIM */
enum {
    GP_SWEEP_DET_ND_STATUS = GP_SWEEP_DET_STATUS,
    GP_SWEEP_DET_ND_PERIOD = GP_SWEEP_DET_PERIOD,
    GP_SWEEP_DET_ND_STATE, /* GP_SWEEP_DET_ND_MAX_DIM values */
    GP_SWEEP_DET_ND_MESH = GP_SWEEP_DET_ND_STATE + GP_SWEEP_DET_ND_MAX_DIM, /* mesh i at
                              GP_SWEEP_DET_ND_MESH + i * GP_SWEEP_DET_ND_PER_MESH */
    GP_SWEEP_DET_ND_X_MIN = 0, /* offsets within a mesh's columns */
    GP_SWEEP_DET_ND_X_MAX,
    GP_SWEEP_DET_ND_X_MEAN,
    GP_SWEEP_DET_ND_X_RMS,
    GP_SWEEP_DET_ND_LOAD_RMS,
    GP_SWEEP_DET_ND_PER_MESH,
    GP_SWEEP_DET_ND_MERGED = GP_SWEEP_DET_ND_MESH + 2 * GP_SWEEP_DET_ND_PER_MESH,
    GP_SWEEP_DET_ND_LAMBDA1,
    GP_SWEEP_DET_ND_MULTIPLIER,
    GP_SWEEP_DET_ND_USED /* <= GP_SWEEP_DET_COUNT */
};
#define GP_SWEEP_DET_NAME_MAX 24

/* The column names of a d-dimensional branch record for the coordinates coord[0..d-1]
 * (det_nd.h's names: x1, x2, v1, v2; x, v, eta): status, period, the coordinates by name,
 * then x1_min .. load1_rms per mesh (named by its displacement), merged, lambda1,
 * multiplier, "unused" for the rest. names: GP_SWEEP_DET_COUNT strings of the caller. */
void gp_sweep_det_nd_names(int d, const char (*coord)[8],
                           char (*names)[GP_SWEEP_DET_NAME_MAX]);

/* The deterministic branches of one row (index2) of a sweep of a d-dimensional case, both
 * directions: one branch (branch 0) per direction continued from the start state seed (d
 * numbers at t = 0 of the first value of each direction), by gp_bifurcation_nd with
 * sweep.transient periods before and sweep.max_periods periods of its Lyapunov run at each
 * value, then Newton on the period map (gp_det_nd_periodic_orbit) from its last state and
 * one cycle sampled: the records above into up and down (n1 x GP_SWEEP_MAX_BRANCHES x
 * GP_SWEEP_DET_COUNT each, indexed by i1). *coord (may be NULL) gets the coordinate names,
 * *dim the dimension d. threads: at most 2 are used (one per direction; the bits do not
 * depend on it). progress: one unit per value and direction. */
gp_status gp_sweep_det_nd_row(const gp_sweep_spec *spec, gp_sweep_case_fn point_case, void *ctx,
                              int index2, const double *seed, int threads,
                              const gp_progress *progress, double *up, double *down,
                              char (*coord)[8], int *dim, gp_error *err);

/* The distinct periodic attractors of the branch records of one value in both directions
 * (up, down: GP_SWEEP_MAX_BRANCHES x GP_SWEEP_DET_COUNT each; either may be NULL): states
 * closer than match_tol (same period) are the same attractor. At most
 * GP_SWEEP_MAX_ATTRACTORS, in order of appearance (up first). */
void gp_sweep_attractors_of(const double *up, const double *down, double match_tol,
                            gp_sweep_attractors *out);

/* Dimensionless mesh force of model m at time t and displacement x: smooth
 * kappa(t) (a0 + a1 x + a3 x^3), piecewise kappa(t) g(x) with the dead zone g of MODELS.md §2.2;
 * rattle: NaN (no mesh stiffness). At a stiffness switch the mean of the two sides (so that
 * period averages of samples on the step grid are trapezoid rules). */
double gp_sweep_mesh_force(const gp_model *m, double t, double x);

/* ---- the random response at one point ----------------------------------------------- */

/* Columns of a point record: period averages over the M steps of one period of the
 * periodic steady density (E taken over the probability inside the box), and the
 * density at phase 0 (t = kT) for the peaks and the attractor masses.
 *   mass         mean probability in the box
 *   mean_x       <E x>;  rms_x = sqrt(<E (x - mean_x)^2>) (periodic and random part);
 *   sd_x         sqrt(<Var x>) (random part alone); likewise mean_v, rms_v
 *   mean_load, rms_load   the mesh force (gp_sweep_mesh_force); NaN for rattle
 *   p_back, p_separated, p_drive   region probabilities x < -1, |x| <= 1, x > 1
 *   rate_*       Rice rates (reliability.h): separation, recontact, back impact (NaN for
 *                rattle), rattle walls (NaN for the others)
 *   peaks        local maxima of the display density above peak_threshold x its maximum
 *   n_attractors deterministic attractors given; near_0..7: probability within radius of
 *                attractor k (NaN for k >= n_attractors)
 *   residual, lambda2  steady state: residual and |lambda_2| (NaN when stepped)
 *   stepped      1 if the density came from stepping (method stepping or fall-back)
 *   periods      periods of P applied or stepped to reach the density */
enum {
    GP_SWEEP_MASS = 0,
    GP_SWEEP_MEAN_X,
    GP_SWEEP_RMS_X,
    GP_SWEEP_SD_X,
    GP_SWEEP_MEAN_V,
    GP_SWEEP_RMS_V,
    GP_SWEEP_MEAN_LOAD,
    GP_SWEEP_RMS_LOAD,
    GP_SWEEP_P_BACK,
    GP_SWEEP_P_SEPARATED,
    GP_SWEEP_P_DRIVE,
    GP_SWEEP_RATE_SEPARATION,
    GP_SWEEP_RATE_RECONTACT,
    GP_SWEEP_RATE_BACK_IMPACT,
    GP_SWEEP_RATE_WALL_LO,
    GP_SWEEP_RATE_WALL_HI,
    GP_SWEEP_PEAKS,
    GP_SWEEP_N_ATTRACTORS,
    GP_SWEEP_NEAR,
    GP_SWEEP_RESIDUAL = GP_SWEEP_NEAR + GP_SWEEP_MAX_ATTRACTORS,
    GP_SWEEP_LAMBDA2,
    GP_SWEEP_STEPPED,
    GP_SWEEP_PERIODS,
    GP_SWEEP_REC_COUNT
};
/* Column names (GP_SWEEP_REC_COUNT entries). */
extern const char *const gp_sweep_record_names[GP_SWEEP_REC_COUNT];

/* Compute the record of the point whose case is c (gp_sweep_case_fn), with the
 * deterministic attractors att at that value (may be NULL: none). threads: OpenMP threads
 * of the path integration (0: default; the record does not depend on it). progress is
 * called after every period applied or stepped (a nonzero answer stops with
 * GP_ERR_INTERRUPTED). note (may be NULL, size n_note) receives a one-line remark (the
 * steady state's fall-back reason), "" if none. */
gp_status gp_sweep_eval(const gp_case *c, const gp_sweep_spec *s, const gp_sweep_attractors *att,
                        int threads, const gp_progress *progress, double *record, char *note,
                        int n_note, gp_error *err);

/* ---- the random response of a d-dimensional case (docs/SWEEP.md, "d-dimensional cases")
 * The record of a point whose case runs on the d-dimensional engine (gp_case_is_nd): the
 * case's [initial] density stepped by the engine (nd_run.h) to the first phase-0 time kT at
 * or after its [time] end (method steady: then the periodic steady state from there, when
 * it is reached and the period map does not gain mass), then one more period with the
 * statistics at each of its M = T/dt steps (one at each phase), averaged over them (E over
 * the probability in the box):
 *   mass                 mean probability in the box
 * per mesh i = 1, 2 (the first two degrees of freedom; NaN beyond the case's dof):
 *   mean_x_i, rms_x_i, sd_x_i    <E x_i>; sqrt(<Var x_i + (E x_i - mean_x_i)^2>) (periodic and
 *                                random part); sqrt(<Var x_i>); likewise v_i
 *   mean_load_i, rms_load_i      the dynamic mesh force of mesh i with its damping, in
 *                                units of mean(k_i) b: two-stage (docs/MODELS.md §8.1)
 *                                kappa_i(t) g(x_i) + 2 zeta_i v_i / s_i (s_1 = 1, s_2 = nu);
 *                                a plane model under an OU load: gp_sweep_mesh_force (the
 *                                2-D sweep's load, no damping); NaN for the linear model.
 *                                At a stiffness switch the mean of both sides
 *   p_back_i, p_separated_i, p_drive_i   x_i < -1, |x_i| <= 1, x_i > 1 (1-D marginals)
 *   residual             the steady state's ||P p - lambda p||_1 / ||p||_1 (NaN when stepped)
 *   lambda2              NaN (the d-dimensional steady state has no Ritz values)
 *   stepped              0: the density at phase 0 is the periodic steady state of the
 *                        engine's period map (nd_steady.h; method steady); 1: the case's
 *                        [initial] stepped over its [time] (method stepping, or the steady
 *                        state not reached, or rejected because the period map gains more
 *                        than 1e-3 of the mass a period: a grid too coarse; note says so)
 *   periods              periods applied (steady) or stepped, the averaged one included
 *   phases               M, the outputs averaged
 *   mass_ratio           the mass the period map keeps (steady; NaN when stepped) */
enum {
    GP_SWEEP_ND_MASS = 0,
    GP_SWEEP_ND_MESH, /* the columns of mesh i (0, 1) from GP_SWEEP_ND_MESH + i * PER_MESH */
    GP_SWEEP_ND_MEAN_X = 0, /* offsets within a mesh's columns */
    GP_SWEEP_ND_RMS_X,
    GP_SWEEP_ND_SD_X,
    GP_SWEEP_ND_MEAN_V,
    GP_SWEEP_ND_RMS_V,
    GP_SWEEP_ND_SD_V,
    GP_SWEEP_ND_MEAN_LOAD,
    GP_SWEEP_ND_RMS_LOAD,
    GP_SWEEP_ND_P_BACK,
    GP_SWEEP_ND_P_SEPARATED,
    GP_SWEEP_ND_P_DRIVE,
    GP_SWEEP_ND_PER_MESH,
    GP_SWEEP_ND_MESHES = 2,
    GP_SWEEP_ND_RESIDUAL = GP_SWEEP_ND_MESH + GP_SWEEP_ND_MESHES * GP_SWEEP_ND_PER_MESH,
    GP_SWEEP_ND_LAMBDA2,
    GP_SWEEP_ND_STEPPED,
    GP_SWEEP_ND_PERIODS,
    GP_SWEEP_ND_PHASES,
    GP_SWEEP_ND_MASS_RATIO,
    GP_SWEEP_ND_REC_COUNT /* <= GP_SWEEP_REC_COUNT: stored in a record's first columns */
};
/* Column names (GP_SWEEP_ND_REC_COUNT entries: mass, mean_x1, ..., p_drive2, residual,
 * lambda2, stepped, periods, phases, mass_ratio). */
extern const char *const gp_sweep_nd_record_names[GP_SWEEP_ND_REC_COUNT];

/* The dynamic mesh force of mesh i (0, 1) of the d-dimensional case c at time t, mesh
 * state (x, v) (x_i, v_i), in units of mean(k_i) b as in the record above (NaN for the
 * linear model). */
double gp_sweep_nd_mesh_force(const gp_case *c, int i, double t, double x, double v);

/* The record of a d-dimensional point (above) into rec (GP_SWEEP_REC_COUNT doubles, the
 * columns past GP_SWEEP_ND_REC_COUNT NaN). s->steady: the steady state to s->steady_tol by
 * the case's [pi] steady_anderson_* (gp_nd_steady_start, depth cut to 1 GiB), no stepping
 * fall-back of its own; threads: of the engine (the record does not depend on it);
 * progress after every period (nonzero: GP_ERR_INTERRUPTED); note as gp_sweep_eval's (why
 * the steady state was not used). GP_ERR_INVALID if T/dt is not whole or the case is not
 * d-dimensional. */
gp_status gp_sweep_nd_eval(const gp_case *c, const gp_sweep_spec *s, int threads,
                           const gp_progress *progress, double *rec, char *note, int n_note,
                           gp_error *err);

/* Local maxima of a density p[iv * nx + ix] on a grid of nx x nv bins that exceed
 * threshold x max(p): a bin counts if no neighbour (8-neighbourhood) is higher and no
 * earlier neighbour in storage order is equal (a plateau counts once). */
int gp_sweep_count_peaks(const double *p, int nx, int nv, double threshold);

/* Sum of w[j] p[j] over the n points (x[j], v[j]) within distance radius of any of the
 * n_centres states (each point counted once): the probability near those states. */
double gp_sweep_mass_near(int n, const double *x, const double *v, const double *w,
                          const double *p, const gp_state *centres, int n_centres,
                          double radius);

/* ---- a whole sweep in memory (the HDF5 file's content) ------------------------------ */

typedef struct gp_sweep_data {
    char version[32];        /* program version that started the sweep */
    char *case_name;         /* owned */
    char *case_text;         /* the case without [sweep]; owned */
    char *sets;              /* the non-sweep --set overrides, one per line; owned ("" none) */
    char *spec_text;         /* gp_sweep_spec_format of spec; owned */
    gp_sweep_spec spec;      /* with its values (owned) */
    long n_points;
    double *record;          /* n_points x GP_SWEEP_REC_COUNT */
    int *done;               /* 1: the point is final (computed, or failed: status) */
    int *status;             /* gp_status of a done point: GP_OK, or why it failed (its
                                record then NaN); GP_OK for points not done */
    char **message;          /* per point: the failure's message (owned), NULL if none */
    int *evaluations;        /* how many times the point was computed (1 normally) */
    int *rank;               /* MPI rank that computed it (0 without MPI) */
    double *cost;            /* wall seconds of the point (not part of the result proper) */
    int n_rows;              /* n_values[1] (1 for one parameter) */
    int *det_done;           /* per row: the branches are computed */
    double *det_up, *det_down; /* n_rows x n1 x GP_SWEEP_MAX_BRANCHES x GP_SWEEP_DET_COUNT
                                (d-dimensional: the columns of gp_sweep_det_nd_names) */
    int nd;                  /* 1: a d-dimensional case; each record holds the columns of
                                gp_sweep_nd_record_names first (the rest NaN). Set by the
                                caller after gp_sweep_data_init; 0 by default */
    int det_dim;             /* d-dimensional: the state dimension of the branch records
                                (gp_sweep_det_nd_row), 0 until they are computed */
    char det_coord[GP_SWEEP_DET_ND_MAX_DIM][8]; /* their coordinate names */
} gp_sweep_data;

/* Allocate the arrays of d for spec (copied, values too), records NaN, flags 0; the texts
 * are copied (sets may be NULL). Free with gp_sweep_data_free. */
gp_status gp_sweep_data_init(gp_sweep_data *d, const gp_sweep_spec *spec, const char *version,
                             const char *case_name, const char *case_text, const char *sets,
                             gp_error *err);
void gp_sweep_data_free(gp_sweep_data *d);

/* Record point index as failed: done, status (not GP_OK), record NaN, a copy of message.
 * GP_ERR_NOMEM if the message cannot be copied (the point is then left as it was). */
gp_status gp_sweep_data_fail(gp_sweep_data *d, long index, gp_status status,
                             const char *message, gp_error *err);

/* Points that are done with a status other than GP_OK; *first (may be NULL) gets the
 * lowest such index (-1 if none). */
long gp_sweep_data_failed(const gp_sweep_data *d, long *first);

/* Same sweep (case text, sets, spec text and values bit for bit)? 1 yes; else 0 and why
 * (why may be NULL). */
int gp_sweep_data_same(const gp_sweep_data *a, const gp_sweep_data *b, char *why, int n_why);

/* The HDF5 file of a sweep (src/io/h5_sweep.c; layout in docs/SWEEP.md), written
 * atomically (a temporary beside the target, renamed when complete). */
gp_status gp_sweep_write_h5(const gp_sweep_data *d, const char *path, gp_error *err);
/* Read it back into d (allocated here: gp_sweep_data_free). */
gp_status gp_sweep_read_h5(const char *path, gp_sweep_data *d, gp_error *err);
/* 1 if path is an HDF5 file with the root attribute format = "gearpi-sweep". */
int gp_sweep_is_h5(const char *path);

GP_END_DECLS

#endif
