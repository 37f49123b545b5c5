/* The deterministic (noise-free) response of the d-dimensional models of docs/MODELS.md §8
 * (docs/CHAOS.md, "d-dimensional models"): the linear model of §8.3 (any dof with
 * d = 2 dof <= GP_LYAP_MAX_DIM), the two-stage gear train of §8.1 (d = 4) and a plane model
 * under the Ornstein-Uhlenbeck load of §8.2 (d = 3). Their vector fields are those of the
 * d-dimensional engine's split models (nd_train.h, nd_ou.h, the linear model) without the
 * noise. The flow carries the state and k tangent vectors (gp_var_state, lyapunov.h) with
 * the event-located RK 4(5) integrator of ode.h: guards at the backlash kinks |x_i| = 1 of
 * each mesh, pieces between each mesh's stiffness switches; every event has the saltation
 * matrix I (the fields are continuous across the kinks, the switches are at fixed
 * instants). On it: Lyapunov spectra (Benettin, as gp_lyapunov_spectrum) and periodic
 * orbits by Newton on the period map with their Floquet multipliers (as
 * gp_periodic_orbit). All quantities dimensionless (docs/MODELS.md §5). Numerics only. */
#ifndef GEARPI_DET_ND_H
#define GEARPI_DET_ND_H

#include "gearpi/det.h"
#include "gearpi/error.h"
#include "gearpi/export.h"
#include "gearpi/lyapunov.h"
#include "gearpi/model.h"
#include "gearpi/nd_train.h"

GP_BEGIN_DECLS

/* Which d-dimensional model (gp_det_nd.kind). */
typedef enum {
    GP_DET_ND_LINEAR = 1, /* §8.3: z' = A z + b, A = [[0, I], [-K, -C]], b = (0, f) */
    GP_DET_ND_TRAIN = 2,  /* §8.1: the two-stage train, state (x1, x2, v1, v2) */
    GP_DET_ND_OU = 3      /* §8.2: a plane model under OU load, state (x, v, eta) */
} gp_det_nd_kind;

/* A d-dimensional noise-free model. Plain value (it holds a gp_model: pass it by
 * pointer). The state's order is the engine's: x1 .. xN, v1 .. vN (linear, train);
 * x, v, eta (OU). */
typedef struct gp_det_nd {
    gp_det_nd_kind kind;
    int d;                              /* state dimension, 2 .. GP_LYAP_MAX_DIM */
    double period;                      /* T of the excitation (linear: 2 pi) */
    char coord[GP_LYAP_MAX_DIM][8];     /* coordinate names: x1, x2, v1, v2; x, v, eta */
    double A[GP_LYAP_MAX_DIM * GP_LYAP_MAX_DIM], b[GP_LYAP_MAX_DIM]; /* linear, row-major */
    gp_nd_train train;                  /* train: the parameters of §8.1 (its D unused) */
    gp_model plane;                     /* ou: the plane model (smooth or piecewise) */
    double lambda;                      /* ou: the load's rate, 1/time */
} gp_det_nd;

/* The linear model x'' + C x' + K x = f of dof degrees of freedom (C, K: dof x dof
 * row-major, f: dof), d = 2 dof <= GP_LYAP_MAX_DIM; the period 2 pi (the model has no
 * excitation: the period only sets the stroboscopic sampling). GP_ERR_INVALID for a
 * dof out of range or non-finite numbers. */
gp_status gp_det_nd_linear(gp_det_nd *m, int dof, const double *C, const double *K,
                           const double *f, gp_error *err);

/* The two-stage train of §8.1 with the parameters p (copied); the period is the meshes'
 * least common period (gp_nd_train_period). GP_ERR_INVALID for omega_i <= 0, a duty
 * outside [0, 1] or frequencies without a rational ratio. */
gp_status gp_det_nd_train(gp_det_nd *m, const gp_nd_train *p, gp_error *err);

/* The plane model pm (smooth or piecewise, copied) under the OU load eta of §8.2:
 * x' = v, v' = accel(t, x, v) + eta, eta' = -lambda eta (the noise-free part). Period
 * gp_model_period(pm). GP_ERR_UNSUPPORTED for the rattle model, GP_ERR_INVALID for
 * lambda <= 0 or an invalid plane model. */
gp_status gp_det_nd_ou(gp_det_nd *m, const gp_model *pm, double lambda, gp_error *err);

/* The vector field f (d numbers) and its Jacobian J (d x d row-major; may be NULL) at
 * (t, y), with the contact region of each mesh taken from y (on a kink |x_i| = 1 exactly:
 * the separated side) and the stiffness of each mesh at t (at a switch: the phase that
 * starts there). */
void gp_det_nd_field(const gp_det_nd *m, double t, const double *y, double *f, double *J);

/* A state of m at y0 (d numbers) with the first k <= d unit vectors as tangents. */
void gp_det_nd_state_init(const gp_det_nd *m, gp_var_state *s, const double *y0, int k);

/* Advance state and tangent vectors of s (from gp_det_nd_state_init) from t0 to t1 >= t0
 * by the hybrid flow of m and its variational equation, with the tolerances and step
 * budget of o (NULL: gp_flow_opts_default). rec (may be NULL) counts the switches, kink
 * crossings (of all meshes) and steps. On error s is unchanged. */
gp_status gp_det_nd_flow(const gp_det_nd *m, const gp_flow_opts *o, double t0, double t1,
                         gp_var_state *s, gp_var_record *rec, gp_error *err);

/* The states at the instants times[0..n-1] (non-decreasing, >= t0; a time below t0 by
 * rounding only counts as t0) of the trajectory that is y0 (d numbers) at t0: out gets
 * n x d numbers (the caller's). The stroboscopic section is the instants k T. */
gp_status gp_det_nd_states_at(const gp_det_nd *m, const gp_flow_opts *o, double t0,
                              const double *y0, long n, const double *times, double *out,
                              gp_error *err);

/* The Lyapunov spectrum (d exponents) of the trajectory that is start (d numbers) at t0,
 * exactly as gp_lyapunov_spectrum (the same Benettin loop, blocks and spreads); r->strobe
 * holds (periods + 1) x d states. Free r with gp_lyap_result_free. */
gp_status gp_det_nd_lyapunov(const gp_det_nd *m, const gp_lyap_opts *o, double t0,
                             const double *start, gp_lyap_result *r, gp_error *err);

/* The period-p orbit of m near guess (d numbers) by Newton on the p-period map from t0,
 * as gp_periodic_orbit (the same Newton loop): orbit gets d numbers, mult_re and mult_im
 * (may be NULL) the d Floquet multipliers, larger modulus first. GP_ERR_NUMERIC if Newton
 * does not converge or a multiplier is 1. */
gp_status gp_det_nd_periodic_orbit(const gp_det_nd *m, const gp_flow_opts *flow, double t0,
                                   int p, const double *guess, double tol, double *orbit,
                                   double *mult_re, double *mult_im, gp_error *err);

/* The basin map of m on a 2-D slice of its state: start states base (d numbers) with
 * coordinate ax set to the cell centres of [o->x_lo, o->x_hi] (o->nx of them) and
 * coordinate av to those of [o->v_lo, o->v_hi] (o->nv), all at t = o->t0, each followed one
 * period at a time until its stroboscopic states repeat (period p <= o->max_order within
 * o->tol, d-dimensional distance) as gp_basin_compute does in the plane; orbits match
 * within o->match_tol (0: max(1e-3, 100 tol)), numbered in grid order (the same for any
 * thread count). b->x, b->v hold the axes' centres, the attractors' point and cycle their
 * projections on (ax, av), b->point_nd the whole representative state (least coordinate
 * ax of the cycle), b->dim = d. Free b with gp_basin_free. */
gp_status gp_det_nd_basin(const gp_det_nd *m, const gp_basin_opts *o, int ax, int av,
                          const double *base, const gp_progress *p, gp_basin *b,
                          gp_error *err);

/* The eigenvalues of the real n x n matrix A (row-major, n <= GP_LYAP_MAX_DIM), larger
 * modulus first, by Hessenberg reduction and the shifted QR algorithm. GP_ERR_NUMERIC if
 * the QR iteration does not converge. */
gp_status gp_det_eigenvalues(int n, const double *A, double *re, double *im, gp_error *err);

GP_END_DECLS

#endif
