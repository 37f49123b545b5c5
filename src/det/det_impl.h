/* Private helpers of the deterministic-response files (src/det). */
#ifndef GEARPI_DET_IMPL_H
#define GEARPI_DET_IMPL_H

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

#endif
