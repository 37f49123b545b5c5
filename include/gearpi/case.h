/* A case: everything one run needs (docs/MODELS.md §7) as plain data: the model, the
 * noise, the initial density, the grid, the times and the options of each method, with
 * the table of its keys (gp_case_keys: section, key, type, default, range, models, help)
 * and the adapter to the path-integration engine. Numerics level: reading a case file
 * is case_file.h (the I/O layer). */
#ifndef GEARPI_CASE_H
#define GEARPI_CASE_H

#include <stddef.h>

#include "gearpi/error.h"
#include "gearpi/model.h"
#include "gearpi/result.h" /* gp_absorb */

#define GP_CASE_MAX_OUTPUTS 256

typedef enum { GP_NOISE_GIVEN_D = 0, GP_NOISE_GIVEN_S0 } gp_noise_given;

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
        char scheme[32];      /* the registered scheme's name (gp_pi_scheme_find, pi.h) */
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

/* ---- the case keys ------------------------------------------------------------------ */

/* What a key's value is. */
typedef enum gp_case_key_type {
    GP_CASE_KEY_NUMBER = 0, /* a finite number */
    GP_CASE_KEY_COUNT,      /* a whole number (also written 1e6) */
    GP_CASE_KEY_FLAG,       /* on | off (yes no true false 1 0) */
    GP_CASE_KEY_TIME,       /* a number or a multiple of the period: 0.5, 40T, T/12, 3T/4 */
    GP_CASE_KEY_TIMES,      /* a comma list of times */
    GP_CASE_KEY_NUMBERS,    /* a comma list of numbers (items of them; 0: any count) */
    GP_CASE_KEY_AXIS,       /* lo, hi, cells */
    GP_CASE_KEY_CHOICE,     /* one name of a list (choices) or of a registry (registry) */
    GP_CASE_KEY_REGION,     /* an absorbing half-plane: x<-1, x>1, v>0.5, none */
    GP_CASE_KEY_SEED        /* a whole number 0 .. 2^64-1 */
} gp_case_key_type;

/* Flags of a key row. */
enum {
    GP_CASE_KEY_REQUIRED = 1u << 0,      /* no default: the case must give it */
    GP_CASE_KEY_FROM_PHYSICAL = 1u << 1, /* [model] key computed when [physical] is given */
    GP_CASE_KEY_CUSTOM = 1u << 2,        /* read by a hand-written function of the reader
                                            (cross-key logic); the row still checks it */
    GP_CASE_KEY_WRITE_SET = 1u << 3,     /* in the canonical text only when set (not 0) */
    GP_CASE_KEY_NOT_WRITTEN = 1u << 4,   /* folded into other keys ([fit], [physical]) */
    GP_CASE_KEY_LONG = 1u << 5,          /* count stored as a long (else an int) */
    GP_CASE_KEY_LO_OPEN = 1u << 6,       /* number range: lo itself is outside */
    GP_CASE_KEY_HI_OPEN = 1u << 7,       /* number range: hi itself is outside */
    GP_CASE_KEY_NAME = 1u << 8           /* choice stored as its name (char array) */
};

/* The model types a key applies to: bit (1u << gp_model_type). */
#define GP_CASE_MODELS_ALL                                                                 \
    ((1u << GP_MODEL_SMOOTH) | (1u << GP_MODEL_PIECEWISE) | (1u << GP_MODEL_RATTLE))

/* One key of a case file: the row of the table that drives the reader, its checks, the
 * canonical writer and the reference (`gearpi case --keys`). Static data. */
typedef struct gp_case_key {
    const char *section;    /* lower case */
    const char *key;        /* as the canonical text spells it (matched ignoring case) */
    gp_case_key_type type;
    const char *def;        /* the default as the reference shows it; NULL if required */
    double def_value;       /* the default the reader stores (count, flag, choice index
                               as numbers), when the key is absent */
    double lo, hi;          /* number and count: the range (flags say which ends are open);
                               unused when lo > hi */
    const char *range;      /* the range or the choices as the reference shows them */
    unsigned models;        /* model types it applies to (GP_CASE_MODELS_ALL: every one) */
    unsigned flags;         /* GP_CASE_KEY_* */
    const char *choices;    /* choice: the names, '|' between them; index 0 first */
    const char *(*registry)(int i); /* choice from a registry: name i, NULL past the end */
    int items;              /* numbers: how many (0: any count) */
    ptrdiff_t field;        /* offset of the value in gp_case (-1: none, hand-written) */
    const char *out_of_range; /* number: the reader's message for a value out of range */
    const char *help;       /* one line */
} gp_case_key;

/* The table of every case key, in the order of the canonical text (sections sorted by
 * name); *n gets the count. Static data owned by the library. */
const gp_case_key *gp_case_keys(int *n);

/* The row of section.key (case-insensitive), NULL if there is none. */
const gp_case_key *gp_case_key_find(const char *section, const char *key);

/* "number", "count", "flag", "time", "times", "numbers", "axis", "choice", "region",
 * "seed"; NULL for an unknown type. */
const char *gp_case_key_type_name(gp_case_key_type type);

/* Nonzero if some row has this section (case-insensitive). */
int gp_case_section_known(const char *section);

#endif
