/* Internal interfaces of the sweep layer (not exported). */
#ifndef GEARPI_SWEEP_IMPL_H
#define GEARPI_SWEEP_IMPL_H

#include "gearpi/det_nd.h"
#include "gearpi/pi.h"
#include "gearpi/sweep.h"

/* gp_sweep_det_row, with start states seeds[0..n_seeds-1] (phase 0) followed at the first
 * value besides the attractor search: each seed whose trajectory does not settle on a
 * branch already found starts a branch of its own, unsettled ones (chaotic attractors,
 * which the search, looking for periodic returns, never reports) included. n_seeds = 0 is
 * gp_sweep_det_row. */
gp_status gp_sweep_det_row_seeded(const gp_sweep_spec *sp, gp_sweep_case_fn point_case,
                                  void *ctx, int index2, int direction, int threads,
                                  const gp_progress *progress, const gp_state *seeds,
                                  int n_seeds, double *out, gp_error *err);

/* The periodic steady density at phase 0 of the point whose case is c, as gp_sweep_eval
 * computes it (gp_pi_steady with s->steady_tol, or stepping the case's [time] when that
 * fails or s->steady is 0): *pi on GP_OK (the caller frees it with gp_pi_free), *M the
 * steps of a period; the RESIDUAL, LAMBDA2, PERIODS and STEPPED entries of rec (a record of
 * GP_SWEEP_REC_COUNT) are set; note (may be NULL) as gp_sweep_eval's. */
gp_status gp_sweep_steady_density(const gp_case *c, const gp_sweep_spec *s, int threads,
                                  const gp_progress *progress, gp_pi **pi, long *M,
                                  double *rec, char *note, int n_note, gp_error *err);

/* The least p <= GP_DET_MAX_ORDER whose p-period map of m (from t = 0) has a fixed point
 * (gp_det_nd_periodic_orbit, Newton to 1e-11) within 0.05 of y with every Floquet
 * multiplier inside the unit circle; fallback if none. orbit (d numbers) and modulus (the
 * largest multiplier modulus) are set when one is found (either may be NULL). The period
 * test of gp_bifurcation_nd, shared with the sweep's branches. */
int gp_bif_nd_newton_period(const gp_det_nd *m, const gp_flow_opts *flow, const double *y,
                            int fallback, double *orbit, double *modulus);

#endif
