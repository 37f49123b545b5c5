/* Reliability per mesh of a d-dimensional path-integration result (docs/TRAINS.md,
 * "Reliability per mesh"): for a mesh with deflection x_i and rate v_i (nd_result.h,
 * gp_nd_mesh), the probabilities of drive contact (x_i > 1), separation and back contact
 * (x_i < -coast), the Rice rates of tooth separation (down-crossings of x_i = 1), re-contact
 * (up-crossings of x_i = 1) and back-side impact (down-crossings of x_i = -coast), the
 * densities of the impact speeds and the mean and RMS of the mesh force. The flux |v_i| p
 * integrated over all the other coordinates is the flux of the 2-D marginal of (x_i, v_i),
 * so the quantities are those of reliability.h (gp_reliability_rice, the 2-D code) on the
 * quintic B-spline interpolant of that marginal (the engine's interpolant, docs/NDIM.md),
 * with the 2-D code's velocity rule (8 Gauss-Legendre points per cell, at least 64). Units:
 * dimensionless time; rates per unit time. Numerics only. */
#ifndef GEARPI_ND_RELIABILITY_H
#define GEARPI_ND_RELIABILITY_H

#include "gearpi/error.h"
#include "gearpi/export.h"
#include "gearpi/nd.h"
#include "gearpi/nd_result.h"

GP_BEGIN_DECLS

/* The quantities of mesh m from the marginals of frame f of r (a PI frame: densities at the
 * nodes) at the frame's time f->t, into *out (se zero). Regions: integrals of the quintic
 * interpolant of the x_i marginal, in the box (they sum to the mass); force moments over the
 * density normalised to its mass (zero when m->force is NULL). GP_ERR_INVALID for axes
 * outside r. */
gp_status gp_nd_mesh_reliability(const gp_nd_result *r, const gp_nd_frame *f,
                                 const gp_nd_mesh *m, gp_nd_mesh_rel *out, gp_error *err);

/* Every mesh of r (r->n_meshes, r->mesh) in every frame (r->frames[k].mesh_rel). */
gp_status gp_nd_result_reliability(gp_nd_result *r, gp_error *err);

/* ---- the mean rates over a window (t - W, t] (docs/TRAINS.md, "Reliability per mesh") ----
 * Rice's rates are linear in the density, so the weighted sum over the steps t_k of the
 * window of the rates of the densities p_k, sum_k w_k rate(p_k), is the rate of the weighted
 * sum of their (x_i, v_i) marginals: the accumulator keeps that sum per mesh. The trapezoid
 * rule over the n steps of a window has w_k = gp_nd_trapezoid_weight(k, n), k = 0 .. n
 * (t_k = t - W + k h; error (h^2 / 12) [r'(t) - r'(t - W)] / W + O(h^4) for the mean of a
 * smooth rate r, (h^2 / 12) r'' for one step: Euler-Maclaurin). Any linear combination of densities
 * accumulates the same way, e.g. Richardson's (4 p_h - p_2h) / 3 over two runs: add each
 * run's densities at its own steps with its weights times 4/3 and -1/3. */
typedef struct gp_nd_rate_window {
    int n_meshes;
    gp_nd_mesh mesh[GP_ND_MAX_MESHES];
    long offset[GP_ND_MAX_MESHES + 1]; /* mesh i's n[x] n[v] values at sum + offset[i] */
    double *sum;   /* the weighted (x_i, v_i) marginals, x fastest; owned */
    double *work;  /* one marginal; owned */
    double weight; /* the sum of the weights added (1 for a whole trapezoid) */
    long added;    /* densities added since the last reset */
} gp_nd_rate_window;

/* Set up w, empty, for the meshes and the grid of r (r->n_meshes > 0). Free with
 * gp_nd_rate_window_free. */
gp_status gp_nd_rate_window_init(gp_nd_rate_window *w, const gp_nd_result *r, gp_error *err);
void gp_nd_rate_window_free(gp_nd_rate_window *w);
/* Empty w (the start of a window). */
void gp_nd_rate_window_reset(gp_nd_rate_window *w);

/* Add weight times the (x_i, v_i) marginals of the density p on g (r's grid) for every mesh
 * (a reduction over p: about the cost of one 1-D pass per mesh; threads as gp_nd_marginal2). */
gp_status gp_nd_rate_window_add(gp_nd_rate_window *w, const gp_nd_grid *g, const double *p,
                                double weight, int threads, gp_error *err);

/* The rates and mean back-impact speed of the accumulated sum (not divided by w->weight)
 * into f->mesh_rel[i].win of every mesh (win_se zero). GP_ERR_INVALID when nothing was
 * added or the meshes are not r's. */
gp_status gp_nd_rate_window_rates(const gp_nd_rate_window *w, const gp_nd_result *r,
                                  gp_nd_frame *f, gp_error *err);

/* The trapezoid weight of step k of a window of n steps, k = 0 .. n: 1 / (2 n) at the ends,
 * 1 / n inside (they sum to 1); n = 0: 1 (the instant). */
double gp_nd_trapezoid_weight(long k, long n);

GP_END_DECLS

#endif
