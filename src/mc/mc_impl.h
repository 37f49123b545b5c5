/* Private parts of the Monte Carlo engine shared by its files: the run context (model,
 * step, noise coefficients, linear propagators, generator), the constants of one step,
 * the vectorised kernels of the steps without events and the event path of one sample.
 * Units: dimensionless time and state as in MODELS.md §2. */
#ifndef GEARPI_MC_IMPL_H
#define GEARPI_MC_IMPL_H

#include <math.h>
#include <stdint.h>

#include "gearpi/mc.h"
#include "mc/normal.h"
#include "mc/tally.h"

/* Exact propagator over a step h of the linear system x' = v, v' = -kappa x - c v + f(t)
 * (f = c0 + cc cos(Omega t) + cs sin(Omega t)): X(t + h) = P X(t) + offset(t). */
typedef struct gp_mc_lin {
    double P[2][2];
    double g0[2]; /* response to f = 1 over [0, h] from rest */
    double gc[2]; /* ... to f = cos(Omega s) */
    double gs[2]; /* ... to f = sin(Omega s) */
} gp_mc_lin;

/* Fill L for stiffness kappa >= 0, damping c, forcing frequency omega, step h > 0 (the
 * closed-form propagator of the linear piece, src/model/linear_piece.c). */
void gp_mc_lin_init(gp_mc_lin *L, double kappa, double c, double omega, double h);

/* Offset b of the step that starts at time t, for f = c0 + cc cos(omega t) + cs sin(omega t),
 * given cos(omega t) and sin(omega t). */
static inline void gp_mc_lin_offset(const gp_mc_lin *L, double c0, double cc, double cs,
                                    double cos_t, double sin_t, double b[2]) {
    const double fc = cc * cos_t + cs * sin_t; /* coefficient of cos(omega s) */
    const double fs = cs * cos_t - cc * sin_t; /* coefficient of sin(omega s) */
    for (int i = 0; i < 2; i++)
        b[i] = c0 * L->g0[i] + fc * L->gc[i] + fs * L->gs[i];
}

typedef struct gp_mc_ctx {
    gp_model m;
    double sigma;   /* sqrt(D) */
    double h;       /* step */
    double damping; /* c in a(x, v, t) = ... - c v: 2 zeta (smooth) or alpha */
    double t0;      /* start time */
    long n_steps;
    int n_out;
    const double *out_t; /* output times (not owned) */
    long *out_step;      /* step index of each output (owned by the driver) */
    double mean[2], sd[2];
    double chatter_time, stick_speed, escape;
    double noise_x, noise_v; /* per unit normal over a whole step: sigma sqrt(h) (h/2, 1 - c h/2) */
    gp_mc_rng rng;
    /* piecewise: contact with kappa1 and kappa2, and separated; rattle: free flight in lin_free */
    gp_mc_lin lin_contact[2], lin_free;
    double kappa[2];
    gp_display box;
    int coarsen; /* the Wiener path is that of the step h / 2^coarsen */
    /* the excitation of MODELS.md §8.4 (excited.c) */
    double coast; /* piecewise: back-side contact below x - e = -coast (1: symmetric) */
    int general;  /* piecewise: the RK4 path of excited.c (the linear propagators do not
                     hold: a stiffness that varies, a table, transmission error, load
                     harmonics); smooth: the excitation is evaluated by the model */
} gp_mc_ctx;

/* Constants of step k (shared by all samples). */
typedef struct gp_mc_step {
    long k;
    double t;      /* start of the step */
    double co, si; /* cos and sin of omega t (rattle: of t) */
    int split;     /* piecewise: a stiffness switch inside the step, at t_switch */
    double t_switch;
    double kappa, kappa_after; /* stiffness of the step (before / after the switch) */
    int phase;                 /* piecewise: index into lin_contact of kappa (no split) */
    double b[3][2];    /* piecewise offsets: back contact, separated, drive contact; rattle b[1] */
    double A[3], K[3]; /* smooth: load and stiffness factor at t, t + h/2, t + h;
                          general piecewise: load and stiffness there */
    double E[3], Er[3]; /* transmission error and its rate there (0 without) */
    int breaks;         /* general: table breakpoints inside the step (every sample then
                           takes the event path, which cuts the step at them) */
} gp_mc_step;

/* Event counters (per thread; summed at the end). */
typedef struct gp_mc_counts {
    long event_steps, crossings, switches, impacts, sticks, releases, capped, escaped;
} gp_mc_counts;

/* Fill st for step k. */
void gp_mc_step_prepare(const gp_mc_ctx *c, long k, gp_mc_step *st);

/* Fast step of samples 0 .. n-1 (x, v, normals z) without events. Samples whose step may
 * meet an event are left unchanged and their indices written to list; returns how many.
 * piecewise: contact crossings; rattle: walls or stuck (stuck[j] != 0). */
int gp_mc_fast_piecewise(const gp_mc_ctx *c, const gp_mc_step *st, int n, double *x, double *v,
                         const double *z, int *list);
int gp_mc_fast_rattle(const gp_mc_ctx *c, const gp_mc_step *st, int n, double *x, double *v,
                      const double *z, const int8_t *stuck, int *list);
/* general piecewise (excited.c): RK4 in the region of x - e(t) at the start, for the
 * samples whose step stays in it (the margin test of kernels.c on x - e); the others are
 * listed as by gp_mc_fast_piecewise. */
int gp_mc_fast_excited(const gp_mc_ctx *c, const gp_mc_step *st, int n, double *x, double *v,
                       const double *z, int *list);
/* The event step of the general path (excited.c): the step cut at the table breakpoints,
 * crossings of x - e(t) = 1 and = -coast located (piecewise); as gp_mc_event_step. */
void gp_mc_excited_step(const gp_mc_ctx *c, const gp_mc_step *st, uint64_t sample, double z,
                        gp_state *s, gp_mc_counts *cnt, gp_mc_log *log);
/* Fill the general path's constants of st (K, A, E, Er, breaks) for step st->k at st->t. */
void gp_mc_excited_prepare(const gp_mc_ctx *c, gp_mc_step *st);
/* A fresh standard normal for split j of step k of a sample (the Brownian bridge). */
double gp_mc_bridge_normal(const gp_mc_ctx *c, long k, int j, uint64_t sample);

/* smooth: RK4 deterministic part, no events; escaped samples stay frozen. */
void gp_mc_fast_smooth(const gp_mc_ctx *c, const gp_mc_step *st, int n, double *x, double *v,
                       const double *z);

/* The step of one sample with its events located inside the step (see events.c):
 * z is the sample's normal of the step, s its state, updated in place; the crossings and
 * impacts met are appended to log (NULL: not logged). */
void gp_mc_event_step(const gp_mc_ctx *c, const gp_mc_step *st, uint64_t sample, double z,
                      gp_state *s, gp_mc_counts *cnt, gp_mc_log *log);

/* Brownian bridge: W(theta) given W(tau) = w for a path from 0, with a standard normal xi
 * (0 < theta < tau). */
static inline double gp_mc_bridge(double w, double theta, double tau, double xi) {
    const double f = theta / tau;
    const double var = theta * (1.0 - f);
    return f * w + sqrt(var > 0.0 ? var : 0.0) * xi;
}

#endif
