/* The result of a path-integration or Monte Carlo run: densities at the output
 * times, marginals, moments and region masses. The same type for both methods, so
 * any two results can be compared; written and read by the HDF5 layer (io/h5.c,
 * layout in docs/FORMAT.md). Densities on the display grid are stored with x
 * fastest: p[iv * nx + ix]. */
#ifndef GEARPI_RESULT_H
#define GEARPI_RESULT_H

#include "gearpi/error.h"
#include "gearpi/export.h"
#include "gearpi/units.h"

GP_BEGIN_DECLS

/* Named regions of MODELS.md §3.5, by displacement: */
#define GP_N_REGIONS 3
enum { GP_REGION_BACK = 0 /* x < -1 */, GP_REGION_SEPARATED = 1 /* |x| < 1 */,
       GP_REGION_DRIVE = 2 /* x > 1 */ };
/* "back_contact", "separated", "drive_contact" */
const char *gp_region_name(int region);

/* Bins of the impact-speed density at the back flank (rattle: at each wall): speeds
 * |v| in [0, v_max) with v_max the box's largest |v|, GP_IMPACT_BINS equal bins. */
#define GP_IMPACT_BINS 64

typedef struct gp_reliability {
    double region[GP_N_REGIONS]; /* back contact x < -1, separated |x| <= 1, drive x > 1 */
    double rate_separation;      /* down-crossings of x = +1 per unit time (teeth separate) */
    double rate_recontact;       /* up-crossings of x = +1 (drive flanks meet again) */
    double rate_back_impact;     /* down-crossings of x = -1 (back flanks hit) */
    double mean_back_speed;      /* mean |v| of back-side impacts (0 if the rate is 0) */
    /* rattle model: impacts at the walls x = -1 (index 0) and x = +1 (index 1) */
    double rate_wall[2];         /* impacts per unit time */
    double mean_wall_speed[2];   /* mean incoming speed |v| of those impacts */
} gp_reliability;

/* An absorbing half-plane in x for first passage: the region x < level (below = 1) or
 * x > level (below = 0). active = 0: none. */
typedef struct gp_absorb {
    int active;
    int below;
    double level;
} gp_absorb;

/* What the periodic steady state (steady.h) found, for a run started from it. */
typedef struct gp_result_steady {
    int on;                 /* 1: the density at the start is the periodic steady state */
    double lambda1;         /* largest eigenvalue of the one-period operator P (1 - the mass
                               lost per period) */
    double lambda2_re, lambda2_im; /* the next eigenvalue (NaN if unknown) */
    double gap;             /* 1 - |lambda_2| / |lambda_1| */
    double residual;        /* ||P p - lambda_1 p||_1 / ||p||_1 of the starting density */
    long applications;      /* applications of P (one period each) */
    int period2;            /* 1: near-period-2T response (lambda_2 near -lambda_1) */
    int fell_back;          /* 1: found by stepping (gap below gap_min, or ARPACK failed) */
    int depth;              /* the Anderson acceleration's depth (differences kept; 0: none
                               used, or not recorded by an older file) */
    /* Quasi-stationary first passage (steady.h, gp_steady_info): absorbing = 1 when the
     * operator emptied the absorbing region r->absorb after every step; then the starting
     * density is the survivors' settled density (mass 1) and: */
    int absorbing;
    double survival_ratio;     /* S((n+1)T) / S(nT) once settled (the scheme's steps) */
    double escape_rate;        /* -ln(survival_ratio) / T, per unit time */
    double mean_first_passage; /* E tau from the settled state (time; steady.h) */
    double mean_periods;       /* 1 / (1 - survival_ratio) (whole periods) */
} gp_result_steady;

/* Uniform display grid of nx x nv bins over the box; bin centres lo + (i + 1/2) h. */
typedef struct gp_display {
    int nx, nv;
    double x_lo, x_hi, v_lo, v_hi;
} gp_display;

/* Centre of bin i along x or v. */
double gp_display_x(const gp_display *d, int ix);
double gp_display_v(const gp_display *d, int iv);

/* One output time. Arrays are owned by the result. Standard errors (_se) are set by
 * Monte Carlo and are zero for path integration. */
typedef struct gp_frame {
    double t;
    double mass;                 /* probability inside the box */
    double mean[2];              /* E x, E v */
    double cov[3];               /* var x, cov(x, v), var v */
    double region[GP_N_REGIONS]; /* probability of each region (inside the box) */
    double *joint;               /* nx * nv density on the display grid */
    double *marginal_x;          /* nx */
    double *marginal_v;          /* nv */
    double *native;              /* PI: density on the native points (n_native); else NULL */
    double mass_se, mean_se[2], cov_se[3], region_se[GP_N_REGIONS];
    double *joint_se, *marginal_x_se, *marginal_v_se; /* MC only; else NULL */
    /* Reliability quantities at this time (gp_result.has_reliability): PI by Rice's formula
     * on the density; MC by counting the crossings and impacts of the samples in the window
     * (t - gp_result.rate_window, t], with standard errors in reliability_se. */
    gp_reliability reliability, reliability_se;
    double *impact_speed, *impact_speed_hi; /* GP_IMPACT_BINS each (has_reliability), or NULL:
                                               impact-speed density at the back flank (rattle:
                                               wall x = -1) and at the wall x = +1 (rattle) */
} gp_frame;

typedef struct gp_result {
    char method[8];           /* "pi" or "mc" */
    char scheme[32];          /* PI scheme name, or the MC integrator */
    char noise_given[4];      /* "D" or "S0": what the user gave */
    double noise_given_value; /* the value given */
    double D;                 /* the delta intensity used */
    double period;            /* T */
    double dt;                /* PI step or MC step */
    gp_display display;
    int n_native;                           /* PI native points, 0 for MC */
    double *native_x, *native_v, *native_w; /* coordinates and quadrature weights */
    int n_frames;
    gp_frame *frames;
    int n_history;                 /* mass in box after every step (PI) or output (MC) */
    double *history_t, *history_mass;
    int normalized;           /* PI source schemes: q normalised per source point */
    int renormalized;         /* density rescaled to mass 1 each step */
    double truncation_loss;   /* PI: largest per-step mass dropped by truncating q */
    long samples;             /* MC */
    unsigned long long seed;  /* MC */
    double wall_seconds;
    char *case_text;          /* the whole case, canonical text; owned */
    char version[32];         /* program version */
    char *warnings;           /* warnings of the run, one per line, or NULL; owned */
    /* Reliability (reliability.h). */
    int has_reliability;          /* frames carry reliability quantities */
    double rate_window;           /* MC: the counting window of the rates (0 for PI) */
    int has_period_reliability;   /* period_reliability is set: the quantities averaged over
                                     the last whole period of the run (PI: over its steps;
                                     MC: counts over the period). 2 only in the snapshot of a
                                     running PI (pi.h): period_reliability is then the running
                                     sum over the period's steps so far */
    double period_t0, period_t1;  /* that period */
    gp_reliability period_reliability, period_reliability_se;
    /* First passage: with absorb.active the region is absorbing; survival[k] is the
     * probability not yet absorbed (and still in the box) at survival_t[k], and
     * first_passage[k] the first-passage-time density there (per unit time: -dS/dt;
     * MC: absorbed in (t_{k-1}, t_k] / (N (t_k - t_{k-1}))). Arrays owned, n_survival each;
     * survival_se and first_passage_se MC only (else NULL). */
    gp_absorb absorb;
    int n_survival;
    double *survival_t, *survival, *first_passage, *survival_se, *first_passage_se;
    /* Periodic steady state (steady.h): steady.on when the run started from it (gearpi pi
     * --steady), with what the eigenvalue solve found. */
    gp_result_steady steady;
    /* Physical units (units.h, docs/UNITS.md): has_physical when the case gave [physical],
     * with its scales (stored in the file's /physical group). in_physical: the numbers of
     * this result have been converted to physical units by gp_result_to_physical (a result
     * in memory only; it is never written). */
    int has_physical;
    gp_physical_scales physical;
    int in_physical;
} gp_result;

/* Allocate the arrays of a result: n_frames frames on display d, each with joint and
 * marginals (and native densities if n_native > 0, standard errors if with_se).
 * Everything else is zeroed. Free with gp_result_free. */
gp_status gp_result_alloc(gp_result *r, const gp_display *d, int n_frames, int n_native,
                          int with_se, gp_error *err);

/* Give every frame its impact-speed arrays (impact_speed and impact_speed_hi, GP_IMPACT_BINS
 * zeros each, owned by r) and set has_reliability = 1; for a result made by gp_result_alloc.
 * Callers that do not call it are unchanged (the pointers stay NULL). */
gp_status gp_result_alloc_reliability(gp_result *r, gp_error *err);

/* Allocate the first-passage arrays: n entries each of survival_t, survival and
 * first_passage (zeros), and survival_se, first_passage_se if with_se; sets n_survival = n.
 * Arrays already there are released first. The absorbing region (r->absorb) is the caller's. */
gp_status gp_result_alloc_survival(gp_result *r, int n, int with_se, gp_error *err);

/* Append (t, mass) to the mass history (grows as needed). */
gp_status gp_result_push_history(gp_result *r, double t, double mass, gp_error *err);

/* Append one line of warning text to r->warnings (grows as needed). */
gp_status gp_result_add_warning(gp_result *r, const char *text, gp_error *err);

/* Release everything r owns and zero it (r may be NULL). */
void gp_result_free(gp_result *r);

/* Convert every number of r with a unit to physical units, in place, by r->physical:
 * displacements (the dynamic transmission error) in um, velocities and impact speeds in m/s,
 * times in s, rates and the first-passage density per second; densities divided by the
 * Jacobian of the change of variables (joint in 1/(um m/s), p(x) in 1/um, p(v) and the
 * impact-speed densities in s/m, native weights in um m/s), so that they integrate to the
 * same probabilities; moments in um, m/s, um^2, um m/s, m^2/s^2; the absorbing level in um.
 * Probabilities, masses, eigenvalues and the noise (as given) stay. Sets in_physical.
 * GP_ERR_INVALID if r has no scales or is converted already. */
gp_status gp_result_to_physical(gp_result *r, gp_error *err);

/* Index of the frame whose time is closest to t, or -1 if none is within tol. */
int gp_result_find_frame(const gp_result *r, double t, double tol);

GP_END_DECLS

#endif
