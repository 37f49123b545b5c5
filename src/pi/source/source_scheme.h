/* The interface of a source path-integration scheme (MODELS.md §3.1–3.3): a scheme that
 * lives on the Gauss–Legendre grid of grid.h and builds one step's sparse operator
 * (operator.h) item by item. The engine (src/pi/engine/engine.c) plans one operator per phase
 * of the period with it, normalises and applies it. A scheme is one const table of
 * functions in its own file and one line GP_SCHEME_SOURCE(name) in scheme_list.h; the
 * engine finds it by name in the registry (schemes.c).
 * Private to the path-integration engine. */
#ifndef GEARPI_PI_SOURCE_SCHEME_H
#define GEARPI_PI_SOURCE_SCHEME_H

#include "gearpi/error.h"
#include "gearpi/grid.h"
#include "gearpi/model.h"
#include "gearpi/pi.h"
#include "pi/engine/operator.h"

/* Everything one step t0 -> t0 + dt needs (read-only during the build). */
typedef struct gp_source_step {
    const gp_model *model;
    double D;                  /* delta intensity of the white noise (MODELS.md §1) */
    const gp_grid *grid;       /* source and target points */
    double t0, dt;             /* start of the step and its length */
    double truncation;         /* keep q within this many standard deviations (Mahalanobis) */
    const gp_flow_opts *flow;  /* tolerances of the deterministic flow (means) */
    int normalize;             /* normalisation requested (gp_pi_opts.normalize resolved). The
                                  Gaussian schemes ignore it (the engine divides their columns by
                                  their totals); the degenerate scheme builds its normalised form
                                  (degenerate_normalized.c) instead of the literal one */
    int absorb_wall;           /* rattle, first impact (gp_absorb_wall of gp_pi_opts.absorb): -1
                                  or +1, a start point whose deterministic step impacts that wall
                                  is absorbed (the degenerate scheme leaves it out, so its column
                                  keeps less than 1); 0: none. Other schemes ignore it */
    double *absorbed;          /* with absorb_wall (may be NULL): grid->n values, zeroed by the
                                  caller; the degenerate scheme writes the fraction of each
                                  source point's probability it absorbs (the column mass the
                                  left-out start points would carry: degenerate.c) */
} gp_source_step;

typedef struct gp_source_scheme {
    gp_pi_scheme_info info;     /* name (as in gp_pi_opts.scheme), summary,
                                   supported model types, normalize default (pi.h) */
    /* Optional (may be NULL): per-step precomputation shared by all items, e.g. the
     * deterministic step map of every grid point. *state is passed to items and freed
     * with release. Runs on the calling thread (it may use OpenMP itself). */
    gp_status (*prepare)(const gp_source_step *s, void **state, gp_error *err);
    /* Number of work items of the step (e.g. s->grid->n: one per source point). */
    long (*n_items)(const gp_source_step *s, const void *state);
    /* Contribute item `item`'s entries W_ij (operator.h). Called concurrently. */
    gp_status (*item)(const gp_source_step *s, const void *state, long item, gp_op_sink *sink,
                      gp_error *err);
    void (*release)(void *state); /* may be NULL */
    /* Optional (NULL: the Gaussian estimate, method_source.c): the expected entries of one
     * row of the step operator for pb (gp_pi_estimate), hx, hv the point spacings. */
    double (*row_entries)(const gp_pi_problem *pb, const gp_pi_opts *o, double hx, double hv);
} gp_source_scheme;

/* The schemes of this tree (defined in their own files). */
extern const gp_source_scheme gp_source_scheme_closed_form; /* src/pi/source/scheme_closed_form.c */
extern const gp_source_scheme gp_source_scheme_closure;     /* src/pi/source/scheme_closure.c */
/* MODELS.md §3.3, rattle model: src/pi/source/degenerate.c (literal) and degenerate_normalized.c. */
extern const gp_source_scheme gp_source_scheme_degenerate;

/* Scheme by name, NULL if unknown (src/pi/engine/schemes.c). */
const gp_source_scheme *gp_source_scheme_find(const char *name);

/* Build the operator of one step with scheme sc (threads <= 0: OpenMP default). */
gp_status gp_source_step_build(const gp_source_scheme *sc, const gp_source_step *s,
                               int threads, gp_op *op, gp_error *err);

#endif
