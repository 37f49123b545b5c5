/* Internals shared by the two forms of the degenerate transition of the rattle model
 * (MODELS.md §3.3): the step map sampled along each source line y2 = v of the grid, with the
 * boundaries between behaviours (impacts, sticking) located (degenerate.c), used by the
 * literal source scheme (degenerate.c) and by its normalised form (degenerate_normalized.c).
 * Private to the path-integration engine. */
#ifndef GEARPI_PI_DEGENERATE_H
#define GEARPI_PI_DEGENERATE_H

#include "gearpi/grid.h"
#include "pi/source/source_scheme.h"

/* What the deterministic step did from a start point. */
typedef struct gp_deg_behaviour {
    int impacts, stick_events, stuck;
} gp_deg_behaviour;

/* A sample of the step map along a line y2 = const. */
typedef struct gp_deg_node {
    double y, mu1, mu2;
    gp_deg_behaviour b;
    double piece_lo, piece_hi; /* the run of samples with the same behaviour around this one */
} gp_deg_node;

/* The samples of one line, ascending in y: the cell edges (the box edges inset by
 * 1e-9 of the box width), the grid points, and both sides of every behaviour boundary. */
typedef struct gp_deg_line {
    int n, cap;
    gp_deg_node *node;
} gp_deg_line;

typedef struct gp_deg_state {
    int nv;
    gp_deg_line *line;    /* nv lines, one per grid v point */
    double delta, tol;    /* finite-difference step and root tolerance (x units) */
    double sigma;         /* sqrt(D dt): standard deviation of q in v */
    int m;                /* normalised form: Gauss–Legendre points per piece of a cell */
    double gl_node[GP_GL_MAX], gl_w[GP_GL_MAX]; /* that rule on [-1, 1] */
} gp_deg_state;

int gp_deg_same_behaviour(gp_deg_behaviour a, gp_deg_behaviour b);

/* The deterministic step from (y1, y2) over s's step: end state (mu1, mu2) and, if b is not
 * NULL, what happened. The flow's status, with the start point in the message. */
gp_status gp_deg_step_map(const gp_source_step *s, double y1, double y2, double *mu1,
                          double *mu2, gp_deg_behaviour *b, gp_error *err);

/* Rattle, first impact (s->absorb_wall): whether the deterministic step from (y1, .), which
 * did b, impacted the absorbing wall, so that the start point's probability is absorbed.
 * The step travels less than half the gap (deg_prepare checks it), so its impacts are on the
 * wall on the side of y1. 0 when s->absorb_wall is 0. */
int gp_deg_absorbed(const gp_source_step *s, double y1, gp_deg_behaviour b);

/* Item of the normalised form: source line iv = item / cells_x, source cell
 * c = item % cells_x (degenerate_normalized.c). */
long gp_deg_normalized_items(const gp_source_step *s);
gp_status gp_deg_normalized_item(const gp_source_step *s, const gp_deg_state *d, long item,
                                 gp_op_sink *sink, gp_error *err);

#endif
