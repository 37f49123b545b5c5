/* A path-integration method as the engine (engine.c) sees it: a discretisation of the
 * density on native points with quadrature weights, step operators planned per phase, an
 * interpolant, and what the rest of the tree asks of it (the resources of a run, the advice
 * of the mass warnings; the scheme's name, models and absorbing regions are in its
 * gp_pi_scheme_info). The source schemes (MODELS.md 3.1–3.3) share one method over the
 * Gauss–Legendre grid (method_source.c); a method with its own discretisation, such as the
 * interpolation scheme of MODELS.md 3.4 (uniform nodes, B-splines, backward integration),
 * is one more file defining a gp_pi_method and one line GP_SCHEME_METHOD(name) in
 * scheme_list.h (tests/toy shows one). Private to the path-integration engine. */
#ifndef GEARPI_PI_METHOD_H
#define GEARPI_PI_METHOD_H

#include "gearpi/error.h"
#include "gearpi/pi.h"

/* The native points of a method (arrays owned by the method's state). */
typedef struct gp_pi_points {
    int n;
    const double *x, *v; /* coordinates of point i */
    const double *w;     /* quadrature weight of point i: integral ~ sum w[i] p[i] */
} gp_pi_points;

/* What planning one phase produced, besides the method's own operator. */
typedef struct gp_pi_phase_info {
    long nnz;              /* stored entries (cost measure) */
    double *loss;          /* n: truncation loss of each source point (pi.h, gp_pi_stats),
                              malloc'ed by the method, freed by the engine; may be NULL */
    double source_loss_max; /* largest |loss| */
    long normalized;        /* source points whose q was normalised */
    double *absorbed;       /* n: the fraction of each source point's probability that the
                               step absorbed inside it (first impact on a wall: the degenerate
                               scheme's start points left out), malloc'ed by the method, freed by
                               the engine, which takes sum_j w_j p_j absorbed_j as the step's
                               absorbed probability; NULL: none */
} gp_pi_phase_info;

/* A method's share of the resources of a run (gp_pi_estimate, pi.h), from the problem
 * alone: the native points, the estimated entries per row of one step operator, and the
 * bytes per point a planned phase keeps besides its entries. */
typedef struct gp_pi_size {
    double points;
    double row_entries;
    double phase_bytes_per_point;
    double passes_per_step; /* matrix-free methods: 1-D passes over every point per step (the
                               engine sets 0 before calling estimate) */
} gp_pi_size;

typedef struct gp_pi_method {
    gp_pi_scheme_info info; /* the scheme's name as in gp_pi_opts.scheme ("source": the
                               source-scheme table's), summary, models, normalize default */
    /* Set up: validate, build the points. *state is freed with destroy. */
    gp_status (*create)(const gp_pi_problem *pb, const gp_pi_opts *o, int normalize,
                        void **state, gp_pi_points *pts, gp_error *err);
    void (*destroy)(void *state);
    /* The size of the discretisation of pb before anything is allocated (the box and the
     * step are checked by the engine); GP_ERR_INVALID, naming the box, for a grid the
     * method cannot build. */
    gp_status (*estimate)(const gp_pi_problem *pb, const gp_pi_opts *o, gp_pi_size *size,
                          gp_error *err);
    /* Plan the step t0 -> t0 + dt: *phase freed with free_phase; info->loss allocated
     * by the method (malloc) and freed by the engine. */
    gp_status (*plan)(void *state, double t0, double dt, void **phase, gp_pi_phase_info *info,
                      gp_error *err);
    void (*free_phase)(void *phase);
    /* p_out = W p_in over the native points. */
    gp_status (*apply)(const void *state, const void *phase, const double *p_in, double *p_out,
                       gp_error *err);
    /* Optional (NULL: the engine steps with apply): apply, and *absorbed = the probability
     * the step absorbed inside it and left out of p_out (first passage, gp_pi_opts.absorb:
     * the spline's pairs whose paths meet the region or impact the absorbing wall). The
     * engine steps with it when present; apply does not count it (its callers, the
     * steady solve's steps, empty the region and keep only what survives). */
    gp_status (*apply_counted)(const void *state, const void *phase, const double *p_in,
                               double *p_out, double *absorbed, gp_error *err);
    /* Optional (NULL: apply is linear): p_out = W p_in without the method's nonlinear
     * corrections (the spline scheme's clipping of negative values), for the eigenvector
     * of the one-period operator (steady.h). GP_ERR_UNSUPPORTED when the phase's step
     * has no linear form (the steady solve then iterates the method's own steps). */
    gp_status (*apply_linear)(const void *state, const void *phase, const double *p_in,
                              double *p_out, gp_error *err);
    /* The method's interpolant of p at (x, v); 0 outside the box. */
    double (*interpolate)(const void *state, const double *p, double x, double v);
    /* Optional (NULL: the engine averages interpolate over 4 x 4 midpoints of each bin):
     * the display density of p on d's bins, joint[iv * nx + ix], as the method sees fit
     * (say how in the method's file). */
    gp_status (*display)(const void *state, const double *p, const gp_display *d, double *joint,
                         gp_error *err);
    /* Optional (NULL: the native quadrature, each point wholly in the region of its x):
     * mass, mean, covariance and region masses of p as the method integrates its own
     * interpolant (needed where native points sit on the region boundaries x = +-1). */
    gp_status (*moments)(const void *state, const double *p, double *mass, double mean[2],
                         double cov[3], double region[3], gp_error *err);
    /* The advice of the driver's "mass above 1" warning (run.c): what to change. */
    const char *mass_above_advice;
    /* Optional (NULL: none): a note appended to the driver's mass warnings, where the
     * method itself changes the mass of pb (buf gets "" when it does not), size bytes. */
    void (*mass_note)(const gp_pi_problem *pb, const gp_pi_opts *o, char *buf, size_t size);
} gp_pi_method;

/* The source method (method_source.c) serves every scheme of the source-scheme table
 * (source_scheme.h). The other methods are declared by the registry's list
 * (scheme_list.h), each defined in its own file. */
extern const gp_pi_method gp_pi_method_source;

/* Engine internals for the periodic steady state (steady.c, engine.c): the phases M of
 * the period (0: per-step operators), and p_out = W_k p_in for phase k in [0, M) (planned
 * on first use), linear (apply_linear where the method has one) or as a step applies it;
 * the density and step count of pi are left alone. */
int gp_pi_phase_count(const gp_pi *pi);
gp_status gp_pi_apply_phase(gp_pi *pi, int k, const double *p_in, double *p_out, int linear,
                            gp_error *err);

/* The method of engine pi and its state (the method's own accessors check the method
 * first: spline_engine.h). */
const gp_pi_method *gp_pi_method_of(const gp_pi *pi);
void *gp_pi_method_state(const gp_pi *pi);

/* Method by scheme name (a source scheme's name gives the source method); NULL if unknown. */
const gp_pi_method *gp_pi_method_find(const char *name);

/* GP_ERR_INVALID naming pb's box, cells and points per cell (for a method's estimate). */
gp_status gp_pi_box_error(const gp_pi_problem *pb, gp_error *err);

#endif
