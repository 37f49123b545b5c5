/* Private to the periodic steady-state solver (steady.c, steady_anderson.c): the state of
 * one solve and what both files use. Not part of the library's interface. */
#ifndef GEARPI_PI_STEADY_IMPL_H
#define GEARPI_PI_STEADY_IMPL_H

#include <stddef.h>

#include "gearpi/pi.h"
#include "gearpi/steady.h"

struct gp_steady_anderson_state;

/* The state of one solve. */
typedef struct gp_steady_solve {
    gp_pi *pi;
    const gp_steady_opts *o;
    gp_steady_info *info;
    int n, M;
    const double *w;
    double *work;   /* 2n: the period's intermediate steps */
    long expected;  /* applications expected, for the progress function */
    unsigned char *mask; /* M x n: the nodes each step clips (frozen clipping), or NULL */
    int mode;       /* what period() applies with linear = 1: LINEAR, MASKED or WALK */
    const unsigned char *inside; /* n: the points of the absorbing region, emptied after
                                    every step; NULL: no absorbing region */
    int no_linear;  /* 1: the scheme's steps have no linear form (the spline's continued
                       tail): the scheme's own steps only, no Arnoldi */
    /* Another period map than pi's (the d-dimensional engine's, nd_steady.c): y = P x over
     * one period, n values each; pi is then NULL and only the scheme's own steps
     * (linear = 0) are asked for. NULL: pi's steps. */
    gp_status (*map)(void *ctx, const double *x, double *y, gp_error *err);
    void *map_ctx;
    double map_time; /* the time reported to the progress function with map */
    /* The acceleration's state at a period boundary, for the checkpoints of a long solve
     * (nd_steady.c; NULL for the 2-D solves): hook is called after every new iterate (a
     * status other than GP_OK stops the acceleration with it); resume, when set, is the state
     * the acceleration starts from instead of x alone (its history copied in when resume->m
     * > 0, else started afresh from resume->x's iterate). */
    gp_status (*anderson_hook)(void *ctx, const struct gp_steady_anderson_state *a,
                               gp_error *err);
    void *anderson_hook_ctx;
    const struct gp_steady_anderson_state *anderson_resume;
} gp_steady_solve;

/* The acceleration's state between two applications of the period map (views into its
 * buffers while hooked; owned by the caller when resumed from). */
typedef struct gp_steady_anderson_state {
    long k;          /* applications of the acceleration so far */
    int m;           /* differences kept (0: no history: the next iterate starts afresh) */
    int depth;       /* their most (leading dimension of R) */
    int n;           /* values of a density */
    const double *x;         /* n: the next iterate (mass 1) */
    const double *fp, *gp;   /* n each: the last residual and image (with m > 0 or k > 0) */
    const double *Q, *dG;    /* n x m each: the factor of sqrt(w) dF and the images' dG */
    const double *R;         /* depth x depth row-major: the triangular factor */
    int have_prev;           /* fp, gp hold the last residual and image */
} gp_steady_anderson_state;

/* what gp_steady_period applies with linear = 1 (solve.mode) */
enum { GP_STEADY_LINEAR = 0, GP_STEADY_MASKED, GP_STEADY_WALK };
enum { GP_STEADY_RITZ_MAX = 30 }; /* differences kept for the Ritz values of the period map */

/* Append one clause to a solve's message of `size` bytes ("; " between clauses; what does
 * not fit is dropped). steady.c; nd_steady.c uses it too. */
void gp_steady_say(char *message, size_t size, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* int w p over the n points of weights w (probability). */
double gp_steady_mass_of(const double *w, const double *p, int n);
/* ||y - lambda p||_1 / ||p||_1 with the point weights w (INFINITY if p is 0). */
double gp_steady_residual_of(const double *w, const double *y, const double *p, double lambda,
                             int n);
/* y = P x over one period from the engine's phase: linearly (linear = 1, as s->mode says)
 * or by the scheme's own steps; counted in s->info->applications and reported to the
 * progress function (GP_ERR_INTERRUPTED when it asks to stop). x, y: n values, distinct. */
gp_status gp_steady_period(gp_steady_solve *s, const double *x, double *y, int linear,
                           gp_error *err);
/* What one period did to x: the masses of x and of its image y, their ratio (the mass the
 * period keeps), ok = 1 when both masses are positive (and finite), and the residual
 * ||y - ratio x||_1 / ||x||_1 (INFINITY unless ok). */
typedef struct gp_steady_measure {
    double mass_in, mass_out, ratio, residual;
    int ok;
} gp_steady_measure;
/* y = P x as gp_steady_period, and its measure into *m; mass_in: the mass of x when the
 * caller has scaled it (1.0), NAN to compute it. */
gp_status gp_steady_measured_period(gp_steady_solve *s, const double *x, double mass_in,
                                    double *y, int linear, gp_steady_measure *m, gp_error *err);
/* The stop rule of stepping (steady.c, nd_steady.c): step p (n values, mass > 0) period by
 * period with the scheme's own steps until its residual ||P p - lambda p||_1 / ||p||_1
 * (lambda the period's mass ratio) is at most s->o->tol or max_periods have passed; p is
 * rescaled to mass 1 every period (the steps are positively homogeneous: this changes
 * nothing but the scale). *periods the periods stepped, *ratio the last mass ratio (NAN
 * for none), s->info->residual the last residual; y: n values of work. */
gp_status gp_steady_step_to_steady(gp_steady_solve *s, double *p, double *y, long max_periods,
                                   long *periods, double *ratio, gp_error *err);
/* Anderson acceleration of the scheme's own period, renormalised to mass 1, from x (n, mass
 * 1; the last iterate on return, y its image): stops at s->o->tol or after max_apps
 * applications; *ratio the mass ratio of the last period, *res its residual, *apps the
 * applications; with want > 0 up to want Ritz values of the period map's Jacobian into
 * ritz_re, ritz_im (*n_ritz of them). steady_anderson.c. */
gp_status gp_steady_anderson(gp_steady_solve *s, double *x, double *y, int depth, long max_apps,
                             double *ratio, double *res, long *apps, int want, double *ritz_re,
                             double *ritz_im, int *n_ritz, gp_error *err);

#endif
