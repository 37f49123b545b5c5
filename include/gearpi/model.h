/* The three gear models of MODELS.md §2 as data, and their deterministic flow.
 * A gp_model is a plain struct of dimensionless parameters; the hybrid flow
 * (contact crossings, stiffness switches, impacts with restitution, sticking)
 * is computed by gp_model_flow: in closed form on the linear pieces (piecewise model,
 * rattle flights), with the event-located integrator of ode.h otherwise. */
#ifndef GEARPI_MODEL_H
#define GEARPI_MODEL_H

#include <stddef.h>

#include "gearpi/case_key.h"
#include "gearpi/error.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

/* The registered models (gp_model_info below; the list: src/model/models.def). A type is
 * an index into the registry; the first three are these. */
typedef enum {
    GP_MODEL_SMOOTH = 0, /* MODELS.md §2.1: cubic (smoothed) backlash, harmonic stiffness */
    GP_MODEL_PIECEWISE,  /* MODELS.md §2.2: piecewise-linear backlash, square-wave stiffness */
    GP_MODEL_RATTLE      /* MODELS.md §2.3: rigid impacts with restitution, sticking */
} gp_model_type;

/* The d-dimensional models (gp_model_info.dim, below) are registered after the plane ones;
 * their types are not gp_model_type's values, so that the plane models' switches need not
 * name them. */
enum {
    GP_MODEL_LINEAR = 3,   /* MODELS.md §8.3: x'' + C x' + K x = f + xi, any dof (d = 2 dof) */
    GP_MODEL_TWO_STAGE = 4 /* MODELS.md §8.1: the two-stage gear train, d = 4 */
};

#define GP_MODEL_DUTY_DEFAULT 0.5 /* piecewise: Th / T when not given */

#define GP_HARMONICS_MAX 64    /* harmonics of a Fourier series of the excitation */
#define GP_TABLE_POINTS_MAX 512 /* points of a table over the mesh period */

/* Stiffness of the smooth and piecewise models (gp_model.stiffness_kind, MODELS.md §8.4). */
enum {
    GP_STIFFNESS_OWN = 0, /* the model's own: 1 + eps cos wt (smooth), the square wave */
    GP_STIFFNESS_FOURIER, /* mean + sum of harmonics of the mesh frequency */
    GP_STIFFNESS_TABLE    /* a table over one mesh period */
};

/* Harmonics k = 1 .. n of a base frequency W: sum_k cos_k cos(k W t) + sin_k sin(k W t).
 * Plain data inside gp_model (copied by value with it). */
typedef struct gp_harmonics {
    int n; /* 0 .. GP_HARMONICS_MAX */
    double cos[GP_HARMONICS_MAX], sin[GP_HARMONICS_MAX];
} gp_harmonics;

/* How a table is read between its points (gp_mesh_table.interp). */
enum { GP_INTERP_LINEAR = 0, GP_INTERP_STEP = 1 };

/* A periodic table over one mesh period: values at the phases 0 <= phase[0] < ... <
 * phase[n-1] < 1 (fractions of the period), continued periodically; linear: straight lines
 * between neighbours (the last to the first point of the next period); step: value[i] on
 * [phase[i], phase[i+1]) (and value[n-1] up to phase[0] of the next period). Plain data. */
typedef struct gp_mesh_table {
    int n;      /* 0 (none), 1 .. GP_TABLE_POINTS_MAX */
    int interp; /* GP_INTERP_LINEAR or GP_INTERP_STEP */
    double phase[GP_TABLE_POINTS_MAX], value[GP_TABLE_POINTS_MAX];
} gp_mesh_table;

/* Dimensionless parameters. Fields not used by a model type are ignored. */
typedef struct gp_model {
    gp_model_type type;
    double omega;  /* excitation frequency, period T = 2 pi / omega (rattle: omega = 1) */
    double f0, f1; /* static and harmonic load as written in MODELS.md §2 (smooth: before -a0) */
    /* smooth: x'' + 2 zeta x' + (1 + eps cos wt)(a0 + a1 x + a3 x^3) = f0 + f1 cos wt + xi */
    double zeta, eps, a0, a1, a3;
    /* piecewise: u'' + alpha u' + kappa(t) g(u) = f0 + f1 cos(Omega t) + xi;
     * rattle: x'' + alpha x' = f0 + f1 (sin t - alpha cos t) + xi */
    double alpha;
    double kappa1, kappa2; /* square-wave stiffness, kappa1 on [0, duty*T) */
    double duty;           /* Th / T */
    double restitution;    /* rattle: v+ = -s v- at |x| = 1, 0 < s <= 1 */
    /* ---- MODELS.md §8.4, smooth and piecewise models (docs/EXCITATION.md). All zero (as a
     * model written before these fields has them) is the model's own excitation above. */
    int stiffness_kind;          /* GP_STIFFNESS_OWN (0), _FOURIER or _TABLE */
    double stiffness_mean;       /* fourier: kappa(t) = mean + sum_k c_k cos(k w t) + s_k sin */
    gp_harmonics stiffness_harm; /* fourier: its harmonics k = 1 .. n of the mesh frequency */
    gp_mesh_table stiffness_table; /* table: kappa over one mesh period 2 pi / omega */
    gp_harmonics te_harm;        /* static transmission error e(t) (units of the half gap):
                                    harmonics of the mesh frequency (no constant term) */
    gp_mesh_table te_table;      /* ... or a table over the mesh period (linear; n = 0: none) */
    int load_base;               /* 0 or 1: the load harmonics are of omega; k > 1: of omega/k,
                                    and the period of the case is k 2 pi / omega */
    gp_harmonics load_harm;      /* load harmonics j = 1 .. n of omega / load_base, added to
                                    f0 + f1 cos(omega t) */
    double gap_coast;            /* piecewise: back-side clearance over the drive side's
                                    (g = u + c below u = -c); 0 means 1 (symmetric) */
    /* two-stage (MODELS.md §8.1): the dimensionless train; d-dimensional, run by nd_train.h */
    struct {
        double zeta1, zeta2, nu, mu1, mu2, f1, f2, omega1, omega2;
        double kappa1_hi, kappa1_lo, duty1, kappa2_hi, kappa2_lo, duty2;
    } train;
} gp_model;

/* The model's excitation features (gp_model_excitation; a PI scheme's capability mask,
 * gp_pi_scheme_info.excitation). 0: the model's own excitation of MODELS.md §2. */
enum {
    GP_EXCITATION_FOURIER = 1u << 0,     /* stiffness as a Fourier series */
    GP_EXCITATION_TABLE_STEP = 1u << 1,  /* stiffness table, piecewise constant */
    GP_EXCITATION_TABLE_LINEAR = 1u << 2,/* stiffness table, linear between its points */
    GP_EXCITATION_TE = 1u << 3,          /* static transmission error e(t) */
    GP_EXCITATION_LOAD = 1u << 4,        /* load harmonics (of omega or of omega / k) */
    GP_EXCITATION_COAST = 1u << 5,       /* asymmetric backlash, gap.coast != 1 */
    GP_EXCITATION_ALL = (1u << 6) - 1u
};

/* The features of m's excitation beyond its own (GP_EXCITATION_*; 0 for an existing case). */
unsigned gp_model_excitation(const gp_model *m);

/* The names of the features in mask, ", " between them, into buf (size bytes); returns buf. */
const char *gp_excitation_names(unsigned mask, char *buf, size_t size);

/* The coast-side clearance c (back-side contact below u = -c): gap_coast, or 1 when 0. */
double gp_model_coast(const gp_model *m);

/* The mesh period 2 pi / omega (the stiffness and transmission error repeat over it; the
 * case's period gp_model_period is load_base times longer). Rattle: 2 pi. */
double gp_model_mesh_period(const gp_model *m);

/* Static transmission error e(t) and its rate e'(t) (units of the half gap; 0 without). */
double gp_model_te(const gp_model *m, double t, double *rate);

/* External load at time t: f0 + f1 cos(omega t) + the load harmonics (smooth: before a0). */
double gp_model_load(const gp_model *m, double t);

/* Period T of the deterministic excitation (dimensionless time): 2 pi / omega, times
 * load_base when that is above 1 (MODELS.md §8.4). */
double gp_model_period(const gp_model *m);

/* "smooth" | "piecewise" | "rattle"; NULL for an unknown type. */
const char *gp_model_type_name(gp_model_type type);
/* Parse a type name; returns 0 on success, -1 if unknown. */
int gp_model_type_parse(const char *name, gp_model_type *type);

/* Check the parameters (damping > 0, restitution in (0,1], finite values, ...). */
gp_status gp_model_validate(const gp_model *m, gp_error *err);

/* Time-varying mesh stiffness kappa(t) (smooth: 1 + eps cos wt; piecewise: square wave;
 * rattle: 0; the Fourier series or table of stiffness_kind, MODELS.md §8.4). At a switch
 * instant of the square wave (or a step table's point) the phase that starts there is used. */
double gp_model_stiffness(const gp_model *m, double t);

/* Dimensionless mesh force at time t and displacement x: smooth kappa(t) (a0 + a1 x + a3 x^3),
 * piecewise kappa(t) g(x - e(t)) with the dead zone g of MODELS.md §2.2 (§8.4's coast);
 * rattle: NaN (no mesh stiffness). At a stiffness switch the mean of the two sides (so that
 * period averages of samples on the step grid are trapezoid rules). No damping term. */
double gp_model_mesh_force(const gp_model *m, double t, double x);

/* Acceleration a(x, v, t) of the noise-free equation in free motion (no impact law), with
 * the excitation of MODELS.md §8.4: F(t) - c v - kappa(t) g(x - e(t)). */
double gp_model_accel(const gp_model *m, double t, double x, double v);

/* Times where the vector field switches (square-wave stiffness: k T and k T + duty T; the
 * points of a stiffness or transmission-error table, MODELS.md §8.4) in (t0, t1], ascending,
 * written to out; returns how many were written (at most max; 0 if t1 <= t0). Zero for the
 * rattle model and for the smooth model without tables. */
int gp_model_switch_times(const gp_model *m, double t0, double t1, double *out, int max);

/* Contact regions of MODELS.md §3.5: -1 back-side contact (x < -1), 0 separated (|x| < 1),
 * +1 drive-side contact (x > 1). */
int gp_model_region(double x);

/* Discrete state of the hybrid system besides (x, v). */
enum {
    GP_FREE = 0,         /* free motion (or any state of the smooth/piecewise model) */
    GP_STUCK_HIGH = 1,   /* rattle: resting against the wall x = +1 (v = 0) */
    GP_STUCK_LOW = -1    /* rattle: resting against the wall x = -1 (v = 0) */
};

typedef struct gp_state {
    double x, v; /* displacement, velocity */
    int stuck;   /* GP_FREE, GP_STUCK_HIGH or GP_STUCK_LOW */
} gp_state;

/* How gp_model_flow computes the motion (gp_flow_opts.method). */
typedef enum {
    GP_FLOW_AUTO = 0,  /* closed form on the linear pieces (piecewise model, rattle free
                          flights; crossings and impacts located on it to 1e-14), the RK 4(5)
                          integrator otherwise (smooth model, rattle stuck phases) */
    GP_FLOW_DOPRI5 = 1 /* the event-located RK 4(5) integrator for every model */
} gp_flow_method;

typedef struct gp_flow_opts {
    double rtol, atol;    /* local error tolerances of the RK 4(5) steps */
    double h_max;         /* largest step (0: no limit) */
    long max_steps;       /* per call, accepted + rejected (0: default) */
    double chatter_time;  /* rattle: an impact sequence that would accumulate within this time
                             is treated as chatter and the state sticks to the wall */
    gp_flow_method method; /* GP_FLOW_AUTO (0) or GP_FLOW_DOPRI5 */
} gp_flow_opts;

/* Defaults: rtol 1e-10, atol 1e-12, no step limit, 1e6 steps, chatter_time 1e-9,
 * method GP_FLOW_AUTO. */
void gp_flow_opts_default(gp_flow_opts *o);

/* The options a flow runs with, into *out: *o, or the defaults if o is NULL, with a
 * max_steps <= 0 replaced by the default budget. */
void gp_flow_opts_resolve(const gp_flow_opts *o, gp_flow_opts *out);

/* What happened during one call of gp_model_flow (all zero-initialised by the call). */
typedef struct gp_flow_record {
    double time_in_contact; /* piecewise: time with |x| >= 1 (both flanks); smooth: 0 */
    int contact_crossings;  /* piecewise: crossings of |x| = 1 */
    int switches;           /* stiffness switches passed */
    int impacts;            /* rattle: impacts with a wall */
    int stick_events;       /* rattle: chatter sequences ended by sticking */
    long steps;             /* accepted integrator steps (closed form: its sampling steps) */
} gp_flow_record;

/* Advance the hybrid state s from time t0 to t1 (t1 < t0 integrates backwards; a stuck
 * rattle state cannot be integrated backwards: GP_ERR_UNSUPPORTED). rec may be NULL,
 * o NULL means the defaults. Returns GP_ERR_STEP (with a message naming t and the state)
 * if a step fails or max_steps is used up, GP_ERR_NUMERIC if the vector field is not
 * finite; on any error s is left unchanged.
 * Rattle: a free state must lie in the gap (|x| <= 1 + 1e-9; a value just outside is put
 * on the wall); a state on a wall moving outward impacts at once. Forward, chatter ends in
 * sticking when the impact sequence would accumulate within chatter_time or the next
 * flight would leave the wall by less than atol. Backwards, reaching a wall with a velocity
 * below atol (or starting on it at rest under a force into the wall) is GP_ERR_UNSUPPORTED:
 * the past may be a sticking phase and is not unique. */
gp_status gp_model_flow(const gp_model *m, const gp_flow_opts *o, double t0, double t1,
                        gp_state *s, gp_flow_record *rec, gp_error *err);

/* ---- the model registry ------------------------------------------------------------ */

/* Impact laws of a model (gp_model_info.impact). */
enum {
    GP_MODEL_CONTACT = 1u << 0, /* backlash: the mesh force acts beyond |x| = 1 */
    GP_MODEL_WALLS = 1u << 1    /* rigid walls at x = +-1: v+ = -s v- (restitution), sticking */
};

/* One registered model: what the library and the case reader know of it. One file per
 * model defines its entry (smooth.c, piecewise.c, rattle.c), one line of
 * src/model/models.def registers it. Static data owned by the library. */
typedef struct gp_model_info {
    const char *name;          /* model.type: "smooth", "piecewise", "rattle" */
    const char *summary;       /* one line: the equation of motion */
    const char *coords[2];     /* names of the coordinates: displacement, velocity */
    double (*period)(const gp_model *m);                  /* T of the excitation */
    double (*stiffness)(const gp_model *m, double t);     /* mesh stiffness; NULL: 0 */
    double (*accel)(const gp_model *m, double t, double x, double v); /* drift, free motion */
    int (*switch_times)(const gp_model *m, double t0, double t1, double *out,
                        int max);  /* switches of the vector field in (t0, t1]; NULL: none */
    unsigned impact;           /* GP_MODEL_CONTACT | GP_MODEL_WALLS, or 0 */
    gp_status (*check)(const gp_model *m, const char **param, gp_error *err); /* validation:
                                  on failure *param names the parameter (its case key) */
    gp_status (*flow)(const gp_model *m, const gp_flow_opts *o, double t0, double t1,
                      gp_state *s, gp_flow_record *rec, gp_error *err); /* as gp_model_flow,
                                  o, s, rec non-NULL, rec zeroed */
    const gp_case_key *keys;   /* its [model] keys, sorted by key (fields: offsets in
                                  gp_model, flag GP_CASE_KEY_IN_MODEL) */
    int n_keys;
    /* The dimension of its state (docs/MODELS.md §8): 0 for the plane (x, v) of the models
     * of §2, whose parameters are gp_model's; otherwise the model is d-dimensional, keeps
     * its parameters in the case's nd description (gp_case_nd, case.h) and runs on the
     * d-dimensional engine: GP_MODEL_DIM_DOF for d = 2 dof (dof a case key: the linear
     * model), or a fixed d (a two-stage train of §8.1: 4; a pair under OU load, §8.2: 3). */
    int dim;
} gp_model_info;

/* gp_model_info.dim of a model whose d is twice its degrees of freedom (a case key). */
#define GP_MODEL_DIM_DOF (-1)

/* Nonzero if m's model is d-dimensional (its registry entry's dim is not 0): its state and
 * parameters are not gp_model's (x, v) but the case's nd description (case.h). */
int gp_model_is_nd(const gp_model *m);

/* The impact law of m's model (GP_MODEL_CONTACT, GP_MODEL_WALLS; 0 for none or an
 * unknown type). */
unsigned gp_model_impact(const gp_model *m);

/* The number of registered models. */
int gp_model_count(void);
/* The model of type (an index in [0, gp_model_count())), NULL outside. */
const gp_model_info *gp_model_info_at(int type);
/* The model named name (case-sensitive, as gp_model_type_parse), NULL if unknown; *type
 * (may be NULL) gets its index. */
const gp_model_info *gp_model_info_find(const char *name, int *type);

GP_END_DECLS

#endif
