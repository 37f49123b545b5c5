/* The inside of the spline scheme (spline.h), shared by its files: spline.c (set-up,
 * grid, coefficients), spline_op.c (building step operators), spline_runs.c (their
 * product layout), spline_apply.c (applying them), spline_hermite.c (the noise
 * quadrature), spline_frame.c (integrals for result frames). */
#ifndef GEARPI_PI_SPLINE_IMPL_H
#define GEARPI_PI_SPLINE_IMPL_H

#include "pi/spline/bspline.h"
#include "pi/spline/spline.h"

/* The end-cell integral of a pressed wall node's row (spline_op.c, wall_row): Gauss–Legendre
 * of GP_SPLINE_WALL_GL points on each of GP_SPLINE_WALL_PIECES pieces of the end cell of
 * width h, [0, h g^(1-P)], [h g^(1-P), h g^(2-P)], .., [h / g, h] from the wall (g: the
 * grading), and the end cell's integral weights of the first GP_SPLINE_WALL_NODES nodes. */
#define GP_SPLINE_WALL_GL 4
#define GP_SPLINE_WALL_PIECES 4
#define GP_SPLINE_WALL_GRADING 4.0 /* first piece h/64: matches a 400-point rule (SPLINE.md) */
#define GP_SPLINE_WALL_POINTS (GP_SPLINE_WALL_GL * GP_SPLINE_WALL_PIECES)
#define GP_SPLINE_WALL_NODES 12 /* the cubic's om_k fall by 3.7 per node: |om_11| < 1e-5 h */
/* a node this close to x = +-1 lies on a wall of the rattle model */
#define GP_SPLINE_ON_WALL 1e-12
/* column runs of the operator (spline_runs.c): run_len is one byte, longer runs are split */
#define GP_SPLINE_RUN_MAX 255

/* The contact rows of the piecewise model (spline_op.c, contact_row): at the node nearest to
 * a contact line x = -1 or +1 and the slow speeds, the row sets the integral along x of
 * phi times the spline to that of phi times the transported density, phi a taper that is 1
 * within GP_SPLINE_CONTACT_FLAT cells of the node and falls smoothly to 0 over the next
 * GP_SPLINE_CONTACT_TAPER cells (window: GP_SPLINE_CONTACT_HALF cells on each side; the
 * integral by Gauss–Legendre of GP_SPLINE_CONTACT_GL points per cell). */
/* FLAT and TAPER chosen from the measured table of windows and tapers in docs/SPLINE.md,
 * "Contact lines of the piecewise model" (not derived) */
#define GP_SPLINE_CONTACT_FLAT 4
#define GP_SPLINE_CONTACT_TAPER 20
#define GP_SPLINE_CONTACT_HALF (GP_SPLINE_CONTACT_FLAT + GP_SPLINE_CONTACT_TAPER)
#define GP_SPLINE_CONTACT_GL 6
#define GP_SPLINE_CONTACT_POINTS (2 * GP_SPLINE_CONTACT_HALF * GP_SPLINE_CONTACT_GL)
#define GP_SPLINE_CONTACT_NODES (2 * GP_SPLINE_CONTACT_HALF + 1)

struct gp_spline {
    gp_model model;
    double D;
    gp_spline_opts opts;
    gp_spline_box box;
    gp_bspline bx, bv; /* along x and v */
    int kx, kv;        /* their degrees */
    int nx, nv, n;     /* nodes */
    int mx, mv;        /* coefficients per axis; coefficient (ax, av) at av * mx + ax */
    double damping;    /* -div of the drift (constant for all three models) */
    double *x, *v, *w; /* n node coordinates and weights (flat) */
    double *wx, *wv;   /* 1-D node weights */
    /* rattle model: wall_om[k] = integral over the end cell [x_lo, x_lo + h] of the spline
     * through the unit value at node k, k < wall_k (mirrored at x_hi), and the graded rule
     * of the end cell: points at distances wall_qd from the wall, weights wall_qw; wall_k =
     * 0 for the other models */
    int wall_k;
    double wall_om[GP_SPLINE_WALL_NODES];
    double wall_qd[GP_SPLINE_WALL_POINTS], wall_qw[GP_SPLINE_WALL_POINTS];
    /* piecewise model, contact line l (0: x = -1, 1: x = +1): contact_ix[l] = the node nearest
     * to it (-1: the line is not inside the box); contact_om[l][k] = w_x phi at node
     * contact_k0[l] + k, k < contact_nk[l] (the nodes of the window, w_x their weights along
     * x); the window's quadrature points contact_qx[l][q] with weights contact_qw[l][q]
     * (phi included), q < contact_nq[l] */
    int contact_ix[2], contact_k0[2], contact_nk[2], contact_nq[2];
    double contact_om[2][GP_SPLINE_CONTACT_NODES];
    double contact_qx[2][GP_SPLINE_CONTACT_POINTS], contact_qw[2][GP_SPLINE_CONTACT_POINTS];
};

/* The prefilter's loops as orphaned `omp for`s (coefficients first in work): call inside
 * a parallel region (gp_spline_coefficients makes one). */
void gp_spline_prefilter(const gp_spline *s, const double *p, double *work);

/* Index the entries of op (rows in ascending columns) as runs of consecutive columns, the
 * layout of the product (spline_runs.c): sets op->run_ptr, run_col, run_len, runs (owned
 * by op; replaced if present). Fails only for lack of memory (op's entries unchanged). */
gp_status gp_spline_op_index_runs(gp_spline_op *op, int threads, gp_error *err);

/* The absorbing region of opts.absorb: a point nearer its level than gp_spline_region_tol
 * (1e-9 of the box width, the rule of gp_pi_absorb) is on the boundary, which does not belong
 * to the open region; gp_spline_in_region(s, x): x lies inside it (0 without a region). */
double gp_spline_region_tol(const gp_spline *s);
int gp_spline_in_region(const gp_spline *s, double x);

/* Threads of the parallel regions: opts.threads, or the OpenMP default. */
int gp_spline_threads(const gp_spline *s);

/* The drift's divergence is -damping: 2 zeta (smooth), alpha (piecewise, rattle). */
double gp_spline_damping(const gp_model *m);

#endif
