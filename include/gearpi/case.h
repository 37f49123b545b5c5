/* A case: everything one run needs (docs/MODELS.md §7) as plain data: the model, the
 * noise, the initial density, the grid, the times and the options of each method, with
 * the table of its keys (gp_case_keys: section, key, type, default, range, models, help)
 * and the adapter to the path-integration engine. Numerics level: reading a case file
 * is case_file.h (the I/O layer). */
#ifndef GEARPI_CASE_H
#define GEARPI_CASE_H

#include <stddef.h>

#include "gearpi/case_key.h"
#include "gearpi/error.h"
#include "gearpi/model.h"
#include "gearpi/nd_ou.h"
#include "gearpi/nd_result.h"
#include "gearpi/nd_train.h"
#include "gearpi/result.h" /* gp_absorb */
#include "gearpi/units.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

#define GP_CASE_MAX_OUTPUTS 256

typedef enum { GP_NOISE_GIVEN_D = 0, GP_NOISE_GIVEN_S0 } gp_noise_given;

/* One axis of the state-space box: [lo, hi] split into `cells` equal cells. */
typedef struct gp_axis {
    double lo, hi;
    int cells;
} gp_axis;

/* The largest dof and state dimension a case file describes (the d-dimensional engine's
 * own bound is GP_ND_MAX_DIM, nd.h). */
#define GP_CASE_ND_MAX_DOF 8
#define GP_CASE_ND_MAX_DIM (2 * GP_CASE_ND_MAX_DOF)

/* A d-dimensional model's description (gp_model_is_nd, model.h; docs/MODELS.md §8), kept
 * apart from gp_model: its parameters, grid and initial Gaussian. Zero for the plane
 * models. Coordinates in the state's order: x_1..x_N, v_1..v_N (axis a < N is x_{a+1},
 * axis N + i is v_{i+1}). */
typedef struct gp_case_nd {
    int d;   /* state dimension: 2 dof for the linear model */
    int dof; /* [model] dof: N */
    /* linear (§8.3): x'' + C x' + K x = f + xi, E[xi xi^T] = D delta; N x N row-major */
    double C[GP_CASE_ND_MAX_DOF * GP_CASE_ND_MAX_DOF], K[GP_CASE_ND_MAX_DOF * GP_CASE_ND_MAX_DOF];
    double D[GP_CASE_ND_MAX_DOF * GP_CASE_ND_MAX_DOF]; /* [noise] D: N x N, symmetric */
    double f[GP_CASE_ND_MAX_DOF];
    /* [grid] x1 .. xN, v1 .. vN: axis over [lo, hi] with cells + 1 grid nodes (both ends) */
    gp_axis x[GP_CASE_ND_MAX_DOF], v[GP_CASE_ND_MAX_DOF];
    /* [initial] mean, var: d numbers each (independent Gaussians), in the state's order */
    double mean[GP_CASE_ND_MAX_DIM], var[GP_CASE_ND_MAX_DIM];
    int marginals_only; /* [pi] density = marginals: the result keeps no full density */
    /* [noise] type = ou (docs/MODELS.md §8.2): a plane model (smooth, piecewise) under an
     * Ornstein-Uhlenbeck load, d = 3, state (x, v, eta) on [grid] x, v and eta */
    int ou;
    double lambda; /* [noise] lambda, 1/time */
    gp_axis eta;   /* [grid] eta */
    gp_nd_ou_load ou_load; /* the kick's context of the runs (made by the reader) */
    gp_nd_train train;     /* two-stage (§8.1): the kicks' context (made by the reader) */
} gp_case_nd;

typedef struct gp_case {
    char name[256];  /* file name without directory and extension */
    char path[1024]; /* as given */
    gp_model model;  /* dimensionless (converted from [physical] if given) */
    struct {
        gp_noise_given given; /* which of D and S0 the user gave */
        double given_value;   /* the value given */
        double D;             /* delta intensity used everywhere: D, or 2 pi S0 */
    } noise;
    struct {
        double mean_x, mean_v, var_x, var_v; /* independent Gaussians */
    } initial;
    struct {
        gp_axis x, v;
        int points; /* Gauss–Legendre points per cell and axis (source schemes) */
    } grid;
    struct {
        double dt, start, end;                /* dimensionless times */
        int n_output;
        double output[GP_CASE_MAX_OUTPUTS];   /* ascending, within [start, end] */
    } time;
    struct {
        char scheme[32];      /* the registered scheme's name (gp_pi_scheme_find, pi.h) */
        int normalize;        /* normalise q over target points per source point */
        int renormalize;      /* rescale the density to mass 1 after each step (off) */
        double truncation;    /* q truncated beyond this many standard deviations */
        double mass_warning;  /* warn when the mass in box falls by more than this (1e-3) */
        /* spline scheme (pi.spline.*; 0: the scheme's defaults, docs/SPLINE.md) */
        int spline_outside;   /* beyond the box: 0 zero (absorbing), 1 tail continuation */
        int spline_degree_x, spline_degree_v; /* B-spline degrees, 3 or 5 (0: automatic) */
        int spline_hermite;   /* Gauss–Hermite nodes, 1..64 (0: automatic) */
        int spline_wall_rest_point; /* rattle: the wall node at rest by its point value (1) or
                                       by its wall neighbours' mean (0, default) */
        /* gearpi pi --steady (steady.h; 0: its defaults) */
        double steady_tol;     /* target residual (default 1e-10) */
        double steady_gap_min; /* fall back to stepping below this eigenvalue gap (1e-3) */
        int steady_arnoldi;    /* 1: ARPACK's Arnoldi method alone (steady_method = arnoldi,
                                  or steady_anderson_depth = 0) */
        int steady_anderson_depth; /* differences kept by the Anderson acceleration, 1..100
                                      (0: the default, 30) */
        long steady_anderson_max;  /* its applications at most before Arnoldi (or, without
                                      linear steps, stepping) takes over (0: default 200) */
        int extrapolate; /* d-dimensional engine: GP_ND_EXTRAPOLATE_* (nd_run.h; [pi]
                            extrapolate = none | richardson) */
    } pi;
    struct {
        long samples;
        double dt;
        unsigned long long seed;
        double rate_window; /* [mc] rate_window: window of the MC crossing and impact rates
                               (0, the default: T/100) */
    } mc;
    struct {
        int nx, nv;        /* start states per axis over the box */
        int max_periods;   /* give up (unsettled) after this many periods */
        double tol;        /* stroboscopic states closer than this are the same */
    } basin;
    struct {
        int nx, nv; /* uniform display grid (bins) over the box */
    } display;
    struct {
        gp_absorb absorb; /* [reliability] absorb: absorbing half-plane for first passage
                             ("x<-1"; default none: inactive) */
    } reliability;
    struct {
        int given;                 /* [fit] section present: a0 a1 a3 were computed */
        double lo, hi, contact;
        int points;
        double residual;           /* root-mean-square residual of the fit */
    } fit;
    gp_case_nd nd; /* a d-dimensional model (gp_model_is_nd); zero otherwise */
    struct {
        int given;                 /* [physical] section present: the model was converted */
        gp_physical_scales scales; /* its scales (units.h); zero without [physical]
                                      (two-stage: stage 1's, gp_physical_two_stage) */
        gp_physical_scales scales2; /* two-stage: stage 2's (mass m2, mean k2, force unit
                                       mean(k2) b, mesh 2's frequency); zero otherwise */
        int noise_given; /* two-stage: the noise came from S_in, S_out, S_io */
        double D[3];     /* two-stage: D11, D22, D12 from them */
    } physical;
    char *text; /* canonical case text after overrides ("[section]\nkey = value\n..."); owned */
} gp_case;

/* Release what a loaded case owns (c may be NULL). */
void gp_case_free(gp_case *c);

/* Parse a time: a number ("0.5"), a multiple of the period ("25.25T", "T", "T/12",
 * "3T/4"). period is T. Returns GP_ERR_INVALID with a message on malformed input. */
gp_status gp_parse_time(const char *text, double period, double *out, gp_error *err);

struct gp_pi_problem;
struct gp_pi_opts;
/* The path-integration problem and options of a case (pi.h): model, D, box, cells,
 * points, initial Gaussian; scheme, dt, truncation, normalisation, mass warning, the
 * pi.spline.* options and the absorbing region. Everything else at its default
 * (gp_pi_opts_default); threads 0. Writes only the caller's structs. */
void gp_case_pi_setup(const gp_case *c, struct gp_pi_problem *pb, struct gp_pi_opts *o);

struct gp_pi_outputs;
struct gp_mc_opts;
struct gp_basin_opts;
struct gp_steady_opts;
/* The driver's outputs of a case (pi.h, gp_pi_run): start and end time, the output times
 * (pointing into c: c must outlive *out), the display bins; no start function. */
void gp_case_pi_outputs(const gp_case *c, struct gp_pi_outputs *out);

/* The Monte Carlo options of a case (mc.h): model, D, initial Gaussian, samples, step,
 * seed, output times (pointing into c), display bins over the grid box, escape at 10 times
 * the box's reach at least, reliability counts in [mc] rate_window, the absorbing region
 * recorded every [time] dt. Everything else at its default (gp_mc_opts_default); threads 0. */
void gp_case_mc_setup(const gp_case *c, struct gp_mc_opts *o);

/* The basin options of a case (det.h): [basin] start states, periods and tolerance over
 * the grid box, phase [time] start, the default transient but at most half of max_periods;
 * threads 0. */
void gp_case_basin_setup(const gp_case *c, struct gp_basin_opts *o);

/* The periodic steady-state options of a case (steady.h): the defaults, changed by the
 * [pi] steady_* keys that are set. */
void gp_case_steady_opts(const gp_case *c, struct gp_steady_opts *o);

/* The grid axis of state coordinate a of a d-dimensional case (x_{a+1} for a < dof, else
 * v_{a-dof+1}), and its name ("x1", "v2", ...) into buf (n bytes); NULL for a outside. */
const gp_axis *gp_case_nd_axis(const gp_case *c, int a);
/* Does c run on the d-dimensional engine: a d-dimensional model (gp_model_is_nd) or a plane
 * model under an OU load ([noise] type = ou)? */
int gp_case_is_nd(const gp_case *c);
const char *gp_case_nd_coord(const gp_case *c, int a, char *buf, size_t n);
/* The meshes of a d-dimensional case for the reliability per mesh (nd_result.h): C5's two
 * (mesh1 on x1, v1; mesh2 on x2, v2), a plane model under an OU load's one (x, v, its
 * coast side); 0 for the linear model. m: GP_ND_MAX_MESHES entries; the force contexts
 * point into c. Returns how many. */
int gp_case_nd_meshes(const gp_case *c, gp_nd_mesh *m);

/* How many numbers a list key k holds in case c: its items, or for the d-dimensional
 * lists (model.C, model.K, noise.D: dof^2, model.f: dof, initial.mean and var of a
 * d-dimensional case: d) their count. */
int gp_case_list_items(const gp_case *c, const gp_case_key *k);

/* The window W of the rates per mesh of a d-dimensional case, (t - W, t] before each output
 * (time): [mc] rate_window, or T/100 when it is 0; the same for the PI's mean rates and the
 * MC's counts, each rounding it to its own whole steps (docs/TRAINS.md). */
double gp_case_nd_rate_window(const gp_case *c);

struct gp_nd_problem;
/* The d-dimensional path-integration problem of a case whose model is d-dimensional
 * (nd_run.h): the model (the linear model's x'' + C x' + K x = f + xi as gp_nd_linear_dof),
 * the grid (cells + 1 nodes per axis), the initial Gaussian, the step, the start and the
 * output times (pointing into c), the kept density; threads 0. GP_ERR_INVALID for a plane
 * model or a model the engine refuses. */
gp_status gp_case_nd_pi_setup(const gp_case *c, struct gp_nd_problem *pb, gp_error *err);

struct gp_mc_nd_problem;
/* The Monte Carlo problem of a d-dimensional case (mc_nd.h): the model, the start, the
 * histograms on the grid's points, [mc] dt, samples and seed, the start and the output
 * times (pointing into c); threads 0. */
gp_status gp_case_nd_mc_setup(const gp_case *c, struct gp_mc_nd_problem *pb, gp_error *err);

struct gp_det_nd;
/* The noise-free d-dimensional model of a d-dimensional case (det_nd.h; docs/CHAOS.md,
 * "d-dimensional models"): the linear model's C, K, f, the two-stage train's parameters,
 * or the plane model and lambda of an OU load. GP_ERR_INVALID for a plane case,
 * GP_ERR_UNSUPPORTED for a d above GP_LYAP_MAX_DIM. */
gp_status gp_case_det_nd(const gp_case *c, struct gp_det_nd *m, gp_error *err);

/* ---- the case keys (the row type: case_key.h) ----------------------------------- */

/* The table of the case keys, in the order of the canonical text (sections sorted by
 * name); *n gets the count. The [model] parameters are each model's own rows
 * (gp_model_info.keys, model.h); the table has model.type. Static data owned by the
 * library. */
const gp_case_key *gp_case_keys(int *n);

/* The row of section.key (case-insensitive), NULL if there is none; a [model] key that is
 * no row of the table is looked up among the models' own keys (the first model that has
 * it). */
const gp_case_key *gp_case_key_find(const char *section, const char *key);

/* The [model] row key of the model of type (its entry's keys, model.h), NULL if that model
 * has no such key. */
const gp_case_key *gp_case_model_key(int type, const char *key);

/* The models a row applies to, bit (1u << type): its models field, or for a model's own
 * key every registered model that has that key. */
unsigned gp_case_key_models(const gp_case_key *k);

/* "number", "count", "flag", "time", "times", "numbers", "axis", "choice", "region",
 * "seed"; NULL for an unknown type. */
const char *gp_case_key_type_name(gp_case_key_type type);

/* Nonzero if some row has this section (case-insensitive). */
int gp_case_section_known(const char *section);

GP_END_DECLS

#endif
