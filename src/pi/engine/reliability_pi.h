/* Reliability quantities of a path-integration run (reliability.h) from the engine's current
 * density: Rice's formula on the scheme's interpolant (gp_pi_interpolate), region masses
 * from gp_pi_moments, and the average over the last whole period of a run. Private to the
 * driver (run.c). */
#ifndef GEARPI_PI_RELIABILITY_PI_H
#define GEARPI_PI_RELIABILITY_PI_H

#include "gearpi/pi.h"
#include "gearpi/reliability.h"

/* Rice quantities of pi's current density for the model and box of pb into *rel, with
 * rel->region set from region[] (x < -1, |x| <= 1, x > 1); speed and speed_hi
 * (GP_IMPACT_BINS each, or NULL) get the impact-speed densities. */
gp_status gp_pi_reliability(const gp_pi *pi, const gp_pi_problem *pb, const double region[3],
                            gp_reliability *rel, double *speed, double *speed_hi,
                            gp_error *err);

/* Average of the reliability quantities over the last whole period of a run: the M = T/dt
 * steps first .. last = n_steps (one at each phase of the step grid, so that the plain mean
 * is the trapezoidal rule of a periodic function over one period: spectrally accurate for a
 * smooth periodic steady state). Not formed (first = -1) when T/dt is not a whole number
 * or the run is shorter than a period. */
typedef struct gp_pi_period_acc {
    long first, last; /* steps averaged */
    long count;       /* steps added so far */
    gp_reliability sum;
} gp_pi_period_acc;

void gp_pi_period_begin(gp_pi_period_acc *acc, const gp_pi_problem *pb, double dt,
                        long n_steps);

/* Add step `step` (the engine's current density, its region masses region[]) if it is one of
 * the period's steps, and keep the running sum in r (period_reliability, with
 * has_period_reliability = 2: partial), where a snapshot of the run finds it. */
gp_status gp_pi_period_add(gp_pi_period_acc *acc, const gp_pi *pi, const gp_pi_problem *pb,
                           long step, const double region[3], gp_result *r, gp_error *err);

/* A run resumed after step `steps` from a snapshot whose result is snap: take over the running
 * sum. Returns 0 if the resume lies inside the period and snap has no running sum (the
 * average cannot be formed), else 1. */
int gp_pi_period_resume(gp_pi_period_acc *acc, const gp_result *snap, long steps,
                        gp_result *r);

/* Set r's period fields (has_period_reliability, period_t0/t1, period_reliability) if every
 * step of the period was added, else clear them; t0 and dt are the run's start and step. */
void gp_pi_period_finish(const gp_pi_period_acc *acc, double t0, double dt, gp_result *r);

#endif
