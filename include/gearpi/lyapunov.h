/* Chaos indicators of the deterministic response (docs/CHAOS.md): the Lyapunov spectrum by
 * the variational equations integrated with the hybrid state through every event (stiffness
 * switches, kinks of the backlash law, impacts with restitution, sticking), each event
 * crossed with its saltation (jump) matrix, and re-orthonormalised by QR (Benettin); and the
 * 0-1 test for chaos (Gottwald & Melbourne) on a stroboscopic series.
 * States and tangent vectors are arrays of length dim (2 for the three models of
 * docs/MODELS.md §2.1-§2.3; the d-dimensional models of §8 use the same state and result
 * through det_nd.h).
 * All quantities are dimensionless (docs/MODELS.md §5); T is gp_model_period. */
#ifndef GEARPI_LYAPUNOV_H
#define GEARPI_LYAPUNOV_H

#include <stdint.h>

#include "gearpi/error.h"
#include "gearpi/model.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

/* Largest state dimension the arrays hold. The integrator carries the state and its k
 * tangent vectors together, so dim (1 + k) <= GP_ODE_MAX_DIM (ode.h) also applies. */
#define GP_LYAP_MAX_DIM 6

/* A hybrid state with k tangent vectors: column j of the tangent matrix is
 * tangent[j * dim .. j * dim + dim - 1]. */
typedef struct gp_var_state {
    int dim;                                     /* 2 for the three models; d (det_nd.h) */
    int k;                                       /* tangent vectors carried, 0 .. dim */
    double y[GP_LYAP_MAX_DIM];                   /* state (x, v, ...) */
    int stuck;                                   /* rattle: GP_FREE, GP_STUCK_HIGH, _LOW */
    double tangent[GP_LYAP_MAX_DIM * GP_LYAP_MAX_DIM];
} gp_var_state;

/* Events crossed by one call of gp_var_flow (zeroed by the call). */
typedef struct gp_var_record {
    long switches;  /* stiffness switches (square wave; saltation matrix I) */
    long crossings; /* kinks of g at |u| = 1 (piecewise model; saltation matrix I) */
    long impacts;   /* rattle impacts (saltation matrix of det s^2) */
    long sticks;    /* rattle: chatter ended by sticking (the tangent vectors collapse to 0) */
    long steps;     /* accepted integrator steps */
} gp_var_record;

/* The state of a model at t0 as a gp_var_state with k tangent vectors, the first k unit
 * vectors (x0 holds dim = 2 numbers). */
void gp_var_state_init(gp_var_state *s, const double *x0, int k);

/* Advance state and tangent vectors from t0 to t1 >= t0: the noise-free equation and its
 * variational equation Y' = J(t, y) Y by the event-located RK 4(5) integrator of ode.h with
 * the tolerances, step limit and chatter rule of o (NULL: gp_flow_opts_default), the same
 * hybrid rules as gp_model_flow. At an event the tangent vectors are multiplied by the
 * saltation matrix; at sticking they become 0 (all nearby states stick and are released
 * together). rec may be NULL. On error s is unchanged. */
gp_status gp_var_flow(const gp_model *m, const gp_flow_opts *o, double t0, double t1,
                      gp_var_state *s, gp_var_record *rec, gp_error *err);

/* Saltation matrix (row-major dim x dim, dim = 2) of the rattle impact at time t with the
 * state x_minus = (+-1, v-) just before it (v- moving outward, nonzero):
 * S = [[-s, 0], [(1 + s) F(t) / v-, -s]], F the force at rest; det S = s^2. */
gp_status gp_rattle_impact_saltation(const gp_model *m, double t, const double *x_minus,
                                     double *S, gp_error *err);

typedef struct gp_lyap_opts {
    long transient;      /* periods integrated (and discarded) before averaging */
    long periods;        /* periods averaged over, >= 1 */
    int qr_per_period;   /* QR re-orthonormalisations per period, >= 1 */
    int blocks;          /* blocks of the averaging periods for the spread, >= 2 */
    gp_flow_opts flow;   /* tolerances and hybrid rules (gp_flow_opts_default, then tighter) */
} gp_lyap_opts;

/* Defaults: transient 200, periods 2000, 4 QR per period, 10 blocks, flow rtol 1e-11,
 * atol 1e-13 (the rest of gp_flow_opts_default). */
void gp_lyap_opts_default(gp_lyap_opts *o);

typedef struct gp_lyap_result {
    int dim;
    double per_time[GP_LYAP_MAX_DIM];   /* exponents per unit (dimensionless) time, in the
                                           order of the QR columns: largest first once
                                           converged (the two of a complex pair of Floquet
                                           multipliers differ by the convergence error) */
    double per_period[GP_LYAP_MAX_DIM]; /* the same times T */
    double spread[GP_LYAP_MAX_DIM];     /* per unit time: half the range of the running
                                           estimate at the ends of the last half of blocks */
    double block_se[GP_LYAP_MAX_DIM];   /* per unit time: standard error of the block means */
    double time;                        /* averaging time, periods * T */
    gp_var_record events;               /* events during the averaging periods */
    long periods;
    double *running;  /* periods x dim: the running estimate (per unit time) after each
                         period; owned, gp_lyap_result_free */
    double *strobe;   /* (periods + 1) x dim: the state at t0 + (transient + i) T */
} gp_lyap_result;

/* The Lyapunov spectrum of the trajectory that is start (dim = 2 numbers, a free state) at
 * t0. If sticking occurs while averaging, the exponents are -INFINITY (the tangent space
 * collapses; see docs/CHAOS.md). The caller frees r with gp_lyap_result_free. */
gp_status gp_lyapunov_spectrum(const gp_model *m, const gp_lyap_opts *o, double t0,
                               const double *start, gp_lyap_result *r, gp_error *err);

void gp_lyap_result_free(gp_lyap_result *r);

/* The 0-1 test for chaos, correlation method (Gottwald & Melbourne 2009): the median over
 * n_c frequencies c drawn uniformly in (pi/5, 4 pi/5) (seeded by seed) of the correlation
 * K_c of the modified mean-square displacement D_c(n), n <= n / 10, with n. K near 0:
 * regular, near 1: chaotic. A series whose standard deviation is below 1e-10 of its
 * largest magnitude (a period-1 response sampled once a period) gives K = 0.
 * series: n >= 100 numbers (caller's). */
gp_status gp_zero_one_test(const double *series, long n, int n_c, uint64_t seed, double *K,
                           gp_error *err);

/* The period-p orbit through a state near guess (dim = 2 numbers) of the noise-free flow of m
 * from t0, by Newton's method on the p-period map P(y) - y = 0, whose Jacobian is the
 * monodromy matrix M = dP/dy from the variational flow (gp_var_flow) with the tolerances of
 * flow (NULL: those of gp_lyap_opts_default). Stops when the Newton step is below tol
 * (1e-12 if tol <= 0); at most 50 steps. On GP_OK orbit holds the fixed point and mult_re,
 * mult_im (dim each, may be NULL) the Floquet multipliers (eigenvalues of M at the fixed
 * point), larger modulus first. GP_ERR_NUMERIC if Newton does not converge or the orbit
 * sticks to a wall. */
gp_status gp_periodic_orbit(const gp_model *m, const gp_flow_opts *flow, double t0, int p,
                            const double *guess, double tol, double *orbit, double *mult_re,
                            double *mult_im, gp_error *err);

GP_END_DECLS

#endif
