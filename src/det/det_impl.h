/* Private helpers of the deterministic-response files (src/det). */
#ifndef GEARPI_DET_IMPL_H
#define GEARPI_DET_IMPL_H

#include "gearpi/det.h"
#include "gearpi/model.h"

/* t, or the stiffness switch of m within rounding (1e-12 (1 + |t|)) of t: sample instants
 * that coincide with a switch in exact arithmetic are put exactly on it, so that no flow
 * call starts or ends a few ulp away from a switch (a degenerate segment). */
double gp_det_snap_time(const gp_model *m, double t);

/* gp_model_flow from ta to tb, both snapped with gp_det_snap_time. */
gp_status gp_det_flow(const gp_model *m, const gp_flow_opts *o, double ta, double tb, gp_state *s,
                      gp_error *err);

/* The QR step of Benettin's method (lyapunov.c): the tangent columns of s become orthonormal
 * (modified Gram-Schmidt, twice), logr[j] = log R_jj (-INFINITY for a column that vanished,
 * replaced by a unit vector orthogonal to the ones before). */
struct gp_var_state;
void gp_lyap_qr_step(struct gp_var_state *s, double *logr);

/* gp_var_flow of the plane model m, or (lambda > 0) of m under the OU load of
 * docs/MODELS.md §8.2 with the state (x, v, eta) (s->dim 3): v' += eta, eta' = -lambda eta. */
struct gp_var_record;
gp_status gp_var_flow_plane(const gp_model *m, double lambda, const gp_flow_opts *o, double t0,
                            double t1, struct gp_var_state *s, struct gp_var_record *rec,
                            gp_error *err);

/* ---- the pieces of a variational flow between its events (lyapunov_flow.c, det_nd.c) ---- */

/* One flow call's integrator budget and step hint, shared by its pieces. */
typedef struct gp_var_pieces {
    const gp_flow_opts *o;     /* rtol, atol, h_max and the budget max_steps */
    struct gp_var_record *rec; /* the accepted steps are added to rec->steps */
    long used;                 /* integrator steps of this call, accepted + rejected */
    double h_hint;             /* first step of the next piece (0: automatic) */
} gp_var_pieces;

/* Integrate s (state and tangents) from *t towards te under sys (rhs, guards, params,
 * n_guards and direction set; its dim is set here), stopping at the first guard crossing:
 * *fired the guard or -1, *t advanced, s updated. On an error s and *t are as they were;
 * the message names `what` ("variational flow") and, with plane, the start (x, v). */
struct gp_ode_system;
gp_status gp_var_piece(gp_var_pieces *p, struct gp_ode_system *sys, double *t, double te,
                       struct gp_var_state *s, int *fired, const char *what, int plane,
                       gp_error *err);

/* The tangents' part of a variational right-hand side: dY_j = J Y_j (J row-major d x d) for
 * the k tangent vectors stored after the d state values of y and dydt; 1 if any of the
 * d (1 + k) values of dydt is not finite (the integrator's failure flag), else 0. */
int gp_var_tangent_rhs(int d, int k, const double *J, const double *y, double *dydt);

/* A variational flow: advance s (state and tangents) from t0 to t1 (gp_var_flow's contract). */
typedef gp_status (*gp_var_flow_fn)(const void *ctx, const gp_flow_opts *o, double t0,
                                    double t1, struct gp_var_state *s,
                                    struct gp_var_record *rec, gp_error *err);

/* Benettin's loop of gp_lyapunov_spectrum for any flow: d-dimensional start (a state made
 * by init for d, with d tangents), period T. */
struct gp_lyap_opts;
struct gp_lyap_result;
gp_status gp_lyap_run(gp_var_flow_fn flow, const void *ctx, const struct gp_var_state *s0,
                      double T, const struct gp_lyap_opts *o, double t0,
                      struct gp_lyap_result *r, gp_error *err);

/* Newton's loop of gp_periodic_orbit for any flow: s0 holds the state layout (dim) and
 * guess; orbit, mult_re, mult_im get dim numbers. */
gp_status gp_periodic_orbit_run(gp_var_flow_fn flow, const void *ctx,
                                const struct gp_var_state *s0, double T,
                                const gp_flow_opts *o, double t0, int p, double tol,
                                double *orbit, double *mult_re, double *mult_im,
                                gp_error *err);

/* The cells of a basin map (basin.c): b's nx, nv, t0, period (the given one), the cell
 * centres x, v (the box of o) and a zeroed map, all owned by b; GP_ERR_NOMEM (b freed). */
gp_status gp_basin_alloc_cells(gp_basin *b, const gp_basin_opts *o, double period,
                               gp_error *err);

#endif
