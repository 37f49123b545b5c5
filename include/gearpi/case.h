/* A case: everything one run needs (MODELS.md §7), read from an INI file with
 * `--set section.key=value` overrides, validated, with errors that name the
 * file, the line and the key. This is the I/O layer: the numerics take the
 * parts of a case they need (model, noise intensity, grid, times). */
#ifndef GEARPI_CASE_H
#define GEARPI_CASE_H

#include "gearpi/error.h"
#include "gearpi/model.h"
#include "gearpi/result.h" /* gp_absorb */

#define GP_CASE_MAX_OUTPUTS 256

typedef enum { GP_NOISE_GIVEN_D = 0, GP_NOISE_GIVEN_S0 } gp_noise_given;

typedef enum {
    GP_SCHEME_SPLINE = 0,    /* MODELS.md §3.4, the default */
    GP_SCHEME_CLOSED_FORM,   /* MODELS.md §3.2 (piecewise) */
    GP_SCHEME_CLOSURE,       /* MODELS.md §3.1 (smooth) */
    GP_SCHEME_DEGENERATE     /* MODELS.md §3.3 (rattle) */
} gp_scheme;

/* One axis of the state-space box: [lo, hi] split into `cells` equal cells. */
typedef struct gp_axis {
    double lo, hi;
    int cells;
} gp_axis;

typedef struct gp_case {
    char name[256];  /* file name without directory and extension */
    char path[1024]; /* as given */
    gp_model model;  /* dimensionless (converted from [physical] if given) */
    struct {
        gp_noise_given given; /* which of D and S0 the user gave */
        double given_value;   /* the value given */
        double D;             /* delta intensity used everywhere: D, or 2 pi S0 */
    } noise;
    struct {
        double mean_x, mean_v, var_x, var_v; /* independent Gaussians */
    } initial;
    struct {
        gp_axis x, v;
        int points; /* Gauss–Legendre points per cell and axis (source schemes) */
    } grid;
    struct {
        double dt, start, end;                /* dimensionless times */
        int n_output;
        double output[GP_CASE_MAX_OUTPUTS];   /* ascending, within [start, end] */
    } time;
    struct {
        gp_scheme scheme;
        int normalize;        /* normalise q over target points per source point */
        int renormalize;      /* rescale the density to mass 1 after each step (off) */
        double truncation;    /* q truncated beyond this many standard deviations */
        double mass_warning;  /* warn when the mass in box falls by more than this (1e-3) */
        /* spline scheme (pi.spline.*; 0: the scheme's defaults, docs/SPLINE.md) */
        int spline_outside;   /* beyond the box: 0 zero (absorbing), 1 tail continuation */
        int spline_degree_x, spline_degree_v; /* B-spline degrees, 3 or 5 (0: automatic) */
        int spline_hermite;   /* Gauss–Hermite nodes, 1..64 (0: automatic) */
        int spline_wall_rest_point; /* rattle: the wall node at rest by its point value (1) or
                                       by its wall neighbours' mean (0, default) */
        /* gearpi pi --steady (steady.h; 0: its defaults) */
        double steady_tol;     /* target residual (default 1e-10) */
        double steady_gap_min; /* fall back to stepping below this eigenvalue gap (1e-3) */
        int steady_arnoldi;    /* 1: ARPACK's Arnoldi method alone (steady_method = arnoldi,
                                  or steady_anderson_depth = 0) */
        int steady_anderson_depth; /* differences kept by the Anderson acceleration, 1..100
                                      (0: the default, 30) */
        long steady_anderson_max;  /* its applications at most before Arnoldi (or, without
                                      linear steps, stepping) takes over (0: default 200) */
    } pi;
    struct {
        long samples;
        double dt;
        unsigned long long seed;
        double rate_window; /* [mc] rate_window: window of the MC crossing and impact rates
                               (0, the default: T/100) */
    } mc;
    struct {
        int nx, nv;        /* start states per axis over the box */
        int max_periods;   /* give up (unsettled) after this many periods */
        double tol;        /* stroboscopic states closer than this are the same */
    } basin;
    struct {
        int nx, nv; /* uniform display grid (bins) over the box */
    } display;
    struct {
        gp_absorb absorb; /* [reliability] absorb: absorbing half-plane for first passage
                             ("x<-1"; default none: inactive) */
    } reliability;
    struct {
        int given;                 /* [fit] section present: a0 a1 a3 were computed */
        double lo, hi, contact;
        int points;
        double residual;           /* root-mean-square residual of the fit */
    } fit;
    char *text; /* canonical case text after overrides ("[section]\nkey = value\n..."); owned */
} gp_case;

/* Read, override and validate a case file. set holds n_set strings "section.key=value".
 * On error c is left empty (nothing to free) and err names file:line: key. */
gp_status gp_case_load(const char *path, int n_set, const char *const *set, gp_case *c,
                       gp_error *err);

/* The same from a string in memory; name is used in messages in place of a file name. */
gp_status gp_case_parse(const char *text, const char *name, int n_set, const char *const *set,
                        gp_case *c, gp_error *err);

/* Release what a loaded case owns (c may be NULL). */
void gp_case_free(gp_case *c);

/* Parse a time: a number ("0.5"), a multiple of the period ("25.25T", "T", "T/12",
 * "3T/4"). period is T. Returns GP_ERR_INVALID with a message on malformed input. */
gp_status gp_parse_time(const char *text, double period, double *out, gp_error *err);

struct gp_pi_problem;
struct gp_pi_opts;
/* The path-integration problem and options of a case (pi.h): model, D, box, cells,
 * points, initial Gaussian; scheme, dt, truncation, normalisation, mass warning, the
 * pi.spline.* options and the absorbing region. Everything else at its default
 * (gp_pi_opts_default); threads 0. Writes only the caller's structs. */
void gp_case_pi_setup(const gp_case *c, struct gp_pi_problem *pb, struct gp_pi_opts *o);

/* "spline" | "closed-form" | "closure" | "degenerate". */
const char *gp_scheme_name(gp_scheme s);
int gp_scheme_parse(const char *name, gp_scheme *s);

#endif
