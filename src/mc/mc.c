/* Monte Carlo simulation of the gear models (MODELS.md §4): the driver.
 *
 * Method. Each sample path of dX = A(X, t) dt + B dW, B = (0, sigma), sigma^2 = D, starts
 * from the initial Gaussian (the rattle model's is truncated to the gap) and is advanced
 * with the step h = dt by the simplified order-2.0 weak Taylor scheme for additive noise
 * (Kloeden & Platen, "Numerical Solution of Stochastic Differential Equations", 1992,
 * §14.2, with Gaussian increments): since a(x, v, t) is linear in v with a_v = -c,
 *     X(t + h) = Phi_h(X(t)) + sigma dW (h/2, 1 - c h/2),   dW ~ N(0, h),
 * where the deterministic part Phi_h agrees with the flow to O(h^5) (exact propagators for
 * the linear pieces of the piecewise and rattling models, RK4 for the cubic model), which
 * keeps the weak order 2 of the Taylor scheme. The discontinuities are treated exactly
 * (events.c): stiffness switches on the step grid, or the step split at the switch;
 * contact crossings and impacts located inside the step on the Hermite interpolant with
 * the Wiener increment split by the Brownian bridge; impacts v+ = -s v- at the wall;
 * chatter ends in sticking, released when the force at rest points into the gap.
 *
 * Random numbers: one standard normal per sample and step from Philox4x32-10 keyed by the
 * seed, counter (step / 4, 0, sample index) giving the normals of four steps (normal.c).
 * With coarsen = c > 0 the normal of step k is (z_{2^c k} + ... + z_{2^c (k+1) - 1}) / 2^{c/2}
 * from the normals z_i of the finer steps: the run follows the Wiener path of the run with
 * step dt / 2^c (common random numbers).
 *
 * Work: samples in blocks of GP_MC_BLOCK (the vectorised kernels step a whole block),
 * blocks grouped into at most GP_MC_CHUNKS chunks fixed by N alone, chunks shared out
 * to the OpenMP threads. Statistics are accumulated per block at the output times
 * (accumulate.c); memory does not grow with N, and the result is bit-identical for any
 * number of threads.
 *
 * Conventions of the result: densities are counts / (N * bin area) on the display grid,
 * whose bounds are also the box of the mass; mean and covariance are those of the samples
 * inside the box (as the path-integration moments, normalised by the mass in box), the
 * covariance with the n - 1 denominator; region masses count samples inside the box.
 *
 * Reliability (o->reliability, tally.c): the events met by each sample -- the crossings of
 * x = +-1 located inside the step by the event path (piecewise), the wall impacts (rattle),
 * the sign changes of x -+ 1 between step ends (smooth: it has no event path) -- are counted
 * per sample in the window (t - W, t] of each output and over the last whole period; the
 * fast kernels are unchanged (a step they take meets no crossing, by their margin test), so
 * the paths and every other statistic are bit for bit those of a run without counting.
 * First passage (o->absorb): a sample entering the region is absorbed: it is still advanced
 * (its path is its own) but no statistic counts it after that step; entering is seen at the
 * step end, as a crossing into the region located by the event path, or as the Hermite
 * interpolant of x over the step reaching the region (discrete mode: at the records only).
 * Rattle model with the region beyond a wall (x < -1 or x > 1, gp_absorb_wall): a sample is
 * absorbed at its first impact on that wall, located by the event path (in both modes).
 * The excitation of MODELS.md §8.4: where the linear propagators no longer hold, the RK4
 * path of excited.c (docs/EXCITATION.md); gap.coast moves the back level of the fast
 * kernels, the event path and the regions. */
#include "gearpi/mc.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/reliability.h"
#include "mc/accumulate.h"
#include "mc/mc_impl.h"
#include "mc/snapshot.h"

const char *gp_mc_scheme_name(void) {
    return "weak2-events";
}

void gp_mc_opts_default(gp_mc_opts *o) {
    memset(o, 0, sizeof *o);
    o->samples = GP_MC_SAMPLES_DEFAULT;
    o->seed = GP_MC_SEED_DEFAULT;
    o->chatter_time = 1e-9;
    o->stick_speed = 1e-12;
    o->escape = 1e3;
    o->display.nx = 64;
    o->display.nv = 64;
    o->display.x_lo = -2.0;
    o->display.x_hi = 2.0;
    o->display.v_lo = -2.0;
    o->display.v_hi = 2.0;
}

static int finite_all(const double *a, int n) {
    for (int i = 0; i < n; i++)
        if (!isfinite(a[i]))
            return 0;
    return 1;
}

/* Check the options and fill the context (c->out_step is allocated here). */
static gp_status setup(const gp_mc_opts *o, gp_mc_ctx *c, gp_error *err) {
    memset(c, 0, sizeof *c);
    if (gp_model_validate(&o->model, err) != GP_OK)
        return gp_error_prefix(err, "mc");
    const gp_model *m = &o->model;
    if (!(o->D >= 0.0) || !isfinite(o->D))
        return gp_error_set(err, GP_ERR_INVALID, "mc: noise intensity D = %g must be >= 0", o->D);
    if (!finite_all(o->mean, 2) || !finite_all(o->var, 2) || o->var[0] < 0.0 || o->var[1] < 0.0)
        return gp_error_set(err, GP_ERR_INVALID,
                            "mc: initial mean (%g, %g) and variances (%g, %g) must be finite, "
                            "variances >= 0",
                            o->mean[0], o->mean[1], o->var[0], o->var[1]);
    if (o->samples < 1)
        return gp_error_set(err, GP_ERR_INVALID, "mc: samples = %ld must be >= 1", o->samples);
    if (!(o->dt > 0.0) || !isfinite(o->dt))
        return gp_error_set(err, GP_ERR_INVALID, "mc: step dt = %g must be > 0", o->dt);
    if (!isfinite(o->t_start))
        return gp_error_set(err, GP_ERR_INVALID, "mc: start time is not finite");
    if (o->n_output < 1 || o->n_output > GP_MC_MAX_OUTPUT || !o->output)
        return gp_error_set(err, GP_ERR_INVALID, "mc: %d output times (need 1 .. %d)", o->n_output,
                            GP_MC_MAX_OUTPUT);
    const gp_display *d = &o->display;
    if (d->nx < 1 || d->nv < 1 || !isfinite(d->x_lo) || !isfinite(d->x_hi) || !isfinite(d->v_lo) ||
        !isfinite(d->v_hi) || !(d->x_lo < d->x_hi) || !(d->v_lo < d->v_hi))
        return gp_error_set(err, GP_ERR_INVALID,
                            "mc: display grid %d x %d over [%g, %g] x [%g, %g] is not valid", d->nx,
                            d->nv, d->x_lo, d->x_hi, d->v_lo, d->v_hi);
    if (o->threads < 0)
        return gp_error_set(err, GP_ERR_INVALID, "mc: threads = %d must be >= 0", o->threads);
    if (o->coarsen < 0 || o->coarsen > GP_MC_MAX_COARSEN)
        return gp_error_set(err, GP_ERR_INVALID, "mc: coarsen = %d must be in 0 .. %d", o->coarsen,
                            GP_MC_MAX_COARSEN);
    if (!(o->chatter_time >= 0.0) || !(o->stick_speed >= 0.0))
        return gp_error_set(err, GP_ERR_INVALID,
                            "mc: chatter_time %g and stick_speed %g must be >= 0", o->chatter_time,
                            o->stick_speed);
    const double reach =
        fmax(fmax(fabs(d->x_lo), fabs(d->x_hi)), fmax(fabs(d->v_lo), fabs(d->v_hi)));
    if (!(o->escape > reach))
        return gp_error_set(err, GP_ERR_INVALID,
                            "mc: escape bound %g must lie beyond the box (|bounds| up to %g)",
                            o->escape, reach);
    const double T = gp_model_period(m);
    if (m->type == GP_MODEL_PIECEWISE && m->duty > 0.0 && m->duty < 1.0 &&
        !(o->dt < fmin(m->duty, 1.0 - m->duty) * T))
        return gp_error_set(err, GP_ERR_INVALID,
                            "mc: step dt = %g must be shorter than each stiffness phase "
                            "(%g and %g)",
                            o->dt, m->duty * T, (1.0 - m->duty) * T);
    if (!(o->rate_window >= 0.0) || !isfinite(o->rate_window) || !(o->record_dt >= 0.0) ||
        !isfinite(o->record_dt))
        return gp_error_set(err, GP_ERR_INVALID,
                            "mc: rate_window %g and record_dt %g must be finite and >= 0",
                            o->rate_window, o->record_dt);
    if (o->absorb.active && !isfinite(o->absorb.level))
        return gp_error_set(err, GP_ERR_INVALID, "mc: the absorbing level is not finite");
    if (gp_absorb_check(&o->absorb, m, err) != GP_OK)
        return gp_error_prefix(err, "mc");
    if (m->type == GP_MODEL_RATTLE && !(fabs(o->mean[0]) <= 1.0))
        return gp_error_set(err, GP_ERR_INVALID,
                            "mc: rattle model: initial mean x = %g lies outside the gap [-1, 1]",
                            o->mean[0]);

    c->out_step = malloc((size_t)o->n_output * sizeof *c->out_step);
    if (!c->out_step)
        return gp_error_set(err, GP_ERR_NOMEM, "mc: out of memory");
    for (int i = 0; i < o->n_output; i++) {
        const double t = o->output[i];
        const double k = (t - o->t_start) / o->dt;
        const double kr = nearbyint(k);
        if (!isfinite(t) || t < o->t_start || (i > 0 && !(t > o->output[i - 1])) ||
            fabs(k - kr) > 1e-6 || kr > 4294967295.0) {
            free(c->out_step);
            c->out_step = NULL;
            return gp_error_set(err, GP_ERR_INVALID,
                                "mc: output time %.17g must be ascending, >= the start %g and "
                                "on the step grid start + k dt (dt = %.17g gives k = %.9g)",
                                t, o->t_start, o->dt, k);
        }
        c->out_step[i] = (long)kr;
    }
    c->m = *m;
    c->sigma = sqrt(o->D);
    c->h = o->dt;
    c->damping = (m->type == GP_MODEL_SMOOTH) ? 2.0 * m->zeta : m->alpha;
    c->t0 = o->t_start;
    c->n_out = o->n_output;
    c->out_t = o->output;
    c->n_steps = c->out_step[o->n_output - 1];
    c->mean[0] = o->mean[0];
    c->mean[1] = o->mean[1];
    c->sd[0] = sqrt(o->var[0]);
    c->sd[1] = sqrt(o->var[1]);
    c->chatter_time = o->chatter_time;
    c->stick_speed = o->stick_speed;
    c->escape = o->escape;
    const double sh = c->sigma * sqrt(c->h);
    c->noise_x = sh * 0.5 * c->h;
    c->noise_v = sh * (1.0 - 0.5 * c->damping * c->h);
    gp_mc_rng_init(&c->rng, o->seed);
    c->box = *d;
    c->coarsen = o->coarsen;
    c->coast = gp_model_coast(m);
    { /* MODELS.md §8.4: the general RK4 path of excited.c where the propagators fail */
        const unsigned exc = gp_model_excitation(m);
        c->general = (m->type == GP_MODEL_SMOOTH && exc) ||
                     (m->type == GP_MODEL_PIECEWISE && (exc & ~(unsigned)GP_EXCITATION_COAST));
    }
    if ((double)c->n_steps * ldexp(1.0, c->coarsen) > 4294967295.0 * 4.0) {
        free(c->out_step);
        c->out_step = NULL;
        return gp_error_set(err, GP_ERR_INVALID, "mc: too many steps (%ld)", c->n_steps);
    }
    if (m->type == GP_MODEL_PIECEWISE) {
        c->kappa[0] = m->kappa1;
        c->kappa[1] = m->kappa2;
        gp_mc_lin_init(&c->lin_contact[0], m->kappa1, m->alpha, m->omega, c->h);
        gp_mc_lin_init(&c->lin_contact[1], m->kappa2, m->alpha, m->omega, c->h);
        gp_mc_lin_init(&c->lin_free, 0.0, m->alpha, m->omega, c->h);
    } else if (m->type == GP_MODEL_RATTLE) {
        gp_mc_lin_init(&c->lin_free, 0.0, m->alpha, 1.0, c->h);
    }
    return GP_OK;
}

/* Per-thread arrays of one block. */
typedef struct work {
    double *x, *v, *z[4], *zc;
    int8_t *stuck;
    int *list;
    long group; /* counter group (4 steps) held in z, -1: none */
    /* reliability and first passage (reliability_alloc) */
    double *xp, *vp;     /* states before the step */
    int8_t *absorbed;    /* sample absorbed */
    int8_t *entered;     /* the event path met a crossing into the absorbing region */
    gp_mc_tally_block tb;
    gp_mc_log log;
} work;

static void work_free(work *w) {
    free(w->xp);
    free(w->vp);
    free(w->absorbed);
    free(w->entered);
    gp_mc_tally_block_free(&w->tb);
    free(w->x);
    free(w->v);
    for (int i = 0; i < 4; i++)
        free(w->z[i]);
    free(w->zc);
    free(w->stuck);
    free(w->list);
    memset(w, 0, sizeof *w);
}

static int work_alloc(work *w) {
    memset(w, 0, sizeof *w);
    const size_t bytes = GP_MC_BLOCK * sizeof(double);
    w->x = aligned_alloc(64, bytes);
    w->v = aligned_alloc(64, bytes);
    for (int i = 0; i < 4; i++)
        w->z[i] = aligned_alloc(64, bytes);
    w->zc = aligned_alloc(64, bytes);
    w->stuck = calloc(GP_MC_BLOCK, 1);
    w->list = malloc(GP_MC_BLOCK * sizeof *w->list);
    int ok =
        w->x && w->v && w->z[0] && w->z[1] && w->z[2] && w->z[3] && w->zc && w->stuck && w->list;
    if (!ok)
        work_free(w);
    return ok;
}

/* The reliability part of a work (with counting: the block state of tally t). */
static int reliability_alloc(work *w, const gp_mc_tally *t) {
    const size_t bytes = GP_MC_BLOCK * sizeof(double);
    w->xp = aligned_alloc(64, bytes);
    w->vp = aligned_alloc(64, bytes);
    w->absorbed = calloc(GP_MC_BLOCK, 1);
    w->entered = calloc(GP_MC_BLOCK, 1);
    return w->xp && w->vp && w->absorbed && w->entered && gp_mc_tally_block_alloc(&w->tb, t);
}

typedef void (*sink_fn)(void *ctx, int out, const work *w, int n);

/* Reliability counting and first passage of a run (NULL in simulate_block: neither). */
typedef struct reliability_run {
    gp_mc_tally *t;
    int counting; /* count crossings and impacts in the windows */
    gp_absorb absorb;
    int discrete; /* absorption checked at the records only */
    int chunk;    /* the chunk of the block being simulated */
    int wall;     /* rattle: absorbed at the first impact on this wall (-1, +1; 0: none) */
    int step_ends; /* count the crossings of x = 1 and x = back by the step ends (smooth;
                      piecewise with a transmission error: MODELS.md §8.4, the levels are
                      those of x, as the PI's regions and Rice rates) */
    double back;  /* the back-side level, -coast */
} reliability_run;

static inline int absorbing(const gp_absorb *a, double x) {
    return a->below ? x < a->level : x > a->level;
}

/* Whether the cubic Hermite interpolant of x over a step of length h through (x0, v0) and
 * (x1, v1) enters the absorbing half-plane (its extreme values: ends and critical points). */
static int hermite_enters(const gp_absorb *a, double x0, double v0, double x1, double v1,
                          double h) {
    if (absorbing(a, x0) || absorbing(a, x1))
        return 1;
    const double d0 = h * v0, d1 = h * v1;
    const double c2 = 3.0 * (x1 - x0) - 2.0 * d0 - d1, c3 = 2.0 * (x0 - x1) + d0 + d1;
    const double qa = 3.0 * c3, qb = 2.0 * c2, qc = d0; /* H'(s) = qa s^2 + qb s + qc */
    double r[2];
    int nr = 0;
    if (qa != 0.0) {
        const double disc = qb * qb - 4.0 * qa * qc;
        if (disc >= 0.0) {
            const double q = -0.5 * (qb + copysign(sqrt(disc), qb));
            if (q != 0.0) {
                r[nr++] = q / qa;
                r[nr++] = qc / q;
            }
        }
    } else if (qb != 0.0) {
        r[nr++] = -qc / qb;
    }
    for (int i = 0; i < nr; i++)
        if (r[i] > 0.0 && r[i] < 1.0 && absorbing(a, x0 + r[i] * (d0 + r[i] * (c2 + r[i] * c3))))
            return 1;
    return 0;
}

/* Smooth model: the crossings of x = +-1 between the step ends (linear interpolation of v
 * at the crossing), as events of the samples j0 .. j1 - 1 not absorbed. */
static void smooth_crossings_of(reliability_run *R, work *w, int j0, int j1) {
    for (int j = j0; j < j1; j++) {
        if (w->absorbed[j])
            continue;
        const double x0 = w->xp[j], x1 = w->x[j];
        if ((x0 >= 1.0) != (x1 >= 1.0)) {
            const double f = (1.0 - x0) / (x1 - x0);
            const double sp = fabs(w->vp[j] + f * (w->v[j] - w->vp[j]));
            gp_mc_tally_event(&w->tb, R->t, j, x1 < 1.0 ? GP_MC_EV_SEPARATION : GP_MC_EV_RECONTACT,
                              sp);
        }
        if (x0 > R->back && x1 <= R->back) {
            const double f = (R->back - x0) / (x1 - x0);
            gp_mc_tally_event(&w->tb, R->t, j, GP_MC_EV_BACK,
                              fabs(w->vp[j] + f * (w->v[j] - w->vp[j])));
        }
    }
}

static void smooth_crossings(reliability_run *R, work *w, int n) {
    for (int j0 = 0; j0 < n; j0 += 64) { /* a branch-free test of 64 samples, then those */
        const int j1 = (j0 + 64 < n) ? j0 + 64 : n;
        const double *restrict x0 = w->xp, *restrict x1 = w->x;
        const double back = R->back;
        int any = 0;
#pragma omp simd reduction(| : any)
        for (int j = j0; j < j1; j++)
            any |= ((x0[j] >= 1.0) ^ (x1[j] >= 1.0)) | ((x0[j] > back) & (x1[j] <= back));
        if (any)
            smooth_crossings_of(R, w, j0, j1);
    }
}

/* Absorption after step k (states at step k + 1; rec is the index of the record interval
 * that holds step k + 1), then the survival count if step k + 1 is a record. */
static void absorb_step(reliability_run *R, const gp_mc_ctx *c, work *w, int n, long k,
                        int rec) {
    gp_mc_tally *t = R->t;
    const int is_record = rec < t->n_rec && t->rec_step[rec] == k + 1;
    uint64_t newly = 0, alive = 0;
    if (!R->discrete || is_record || R->wall)
        for (int j = 0; j < n; j++) {
            if (w->absorbed[j])
                continue;
            /* rattle wall: the impact located by the event path, in either mode */
            const int in = R->wall ? w->entered[j]
                         : R->discrete ? absorbing(&R->absorb, w->x[j])
                                       : (w->entered[j] ||
                                          hermite_enters(&R->absorb, w->xp[j], w->vp[j], w->x[j],
                                                         w->v[j], c->h));
            if (in) {
                w->absorbed[j] = 1;
                newly++;
            }
        }
    if (newly) {
#pragma omp atomic update
        t->absorbed[rec] += newly;
    }
    if (!is_record)
        return;
    const gp_display *b = &c->box;
    for (int j = 0; j < n; j++)
        if (!w->absorbed[j] && w->x[j] >= b->x_lo && w->x[j] <= b->x_hi && w->v[j] >= b->v_lo &&
            w->v[j] <= b->v_hi)
            alive++;
#pragma omp atomic update
    t->alive[rec] += alive;
}

/* The events of sample j in this step (w->log): counted, and a crossing into the
 * absorbing region (x = -1 downwards for x < -1, x = +1 upwards for x > 1) noted. */
static void dispatch_log(reliability_run *R, work *w, int j) {
    const gp_mc_log *log = &w->log;
    if (w->absorbed[j])
        return;
    for (int i = 0; i < log->n; i++) {
        const int kind = log->kind[i];
        if (R->counting)
            gp_mc_tally_event(&w->tb, R->t, j, kind, log->speed[i]);
        if (R->absorb.active &&
            ((kind == GP_MC_EV_BACK && R->absorb.below && R->absorb.level == -1.0) ||
             (kind == GP_MC_EV_RECONTACT && !R->absorb.below && R->absorb.level == 1.0) ||
             (kind == GP_MC_EV_WALL_LO && R->wall == -1) ||
             (kind == GP_MC_EV_WALL_HI && R->wall == 1)))
            w->entered[j] = 1; /* rattle: the first impact on the absorbing wall */
    }
}

static void init_states(const gp_mc_ctx *c, uint64_t first, int n, work *w) {
    gp_mc_normal4_block(&c->rng, 0, GP_MC_STREAM_INITIAL, first, n, w->z[0], w->z[1], w->z[2],
                        w->z[3]);
    for (int j = 0; j < n; j++) {
        w->x[j] = c->mean[0] + c->sd[0] * w->z[0][j];
        w->v[j] = c->mean[1] + c->sd[1] * w->z[1][j];
        w->stuck[j] = GP_FREE;
    }
    if (c->m.type != GP_MODEL_RATTLE)
        return;
    for (int j = 0; j < n; j++) { /* truncate to the gap by redrawing */
        for (uint32_t attempt = 1; attempt <= 1000 && fabs(w->x[j]) > 1.0; attempt++) {
            double z[4];
            gp_mc_normal4(&c->rng, attempt, GP_MC_STREAM_INITIAL, first + (uint64_t)j, z);
            w->x[j] = c->mean[0] + c->sd[0] * z[0];
            w->v[j] = c->mean[1] + c->sd[1] * z[1];
        }
        w->x[j] = fmin(1.0, fmax(-1.0, w->x[j]));
    }
}

/* Fill w->z with the normals of counter group g (four steps) unless they are there. */
static void load_group(const gp_mc_ctx *c, long g, uint64_t first, int n, work *w) {
    if (g == w->group)
        return;
    w->group = g;
    gp_mc_normal4_block(&c->rng, (uint32_t)g, GP_MC_STREAM_STEP, first, n, w->z[0], w->z[1],
                        w->z[2], w->z[3]);
}

/* The normals of step k for the block (see the file comment for coarsen). */
static const double *step_normals(const gp_mc_ctx *c, long k, uint64_t first, int n, work *w) {
    const long f = 1L << c->coarsen;
    if (f == 1) {
        load_group(c, k >> 2, first, n, w);
        return w->z[k & 3];
    }
    for (int j = 0; j < n; j++)
        w->zc[j] = 0.0;
    for (long i = k * f; i < (k + 1) * f; i++) {
        load_group(c, i >> 2, first, n, w);
        const double *z = w->z[i & 3];
        for (int j = 0; j < n; j++)
            w->zc[j] += z[j];
    }
    const double scale = 1.0 / sqrt((double)f);
    for (int j = 0; j < n; j++)
        w->zc[j] *= scale;
    return w->zc;
}

/* A sample whose state is not finite: its index, the steps it had taken when that was
 * seen, its state then and (when located step by step) before that step. */
typedef struct fault {
    uint64_t sample;
    long step;
    double x, v, x0, v0;
} fault;

/* 1 (and *bad filled for the first such sample) if a state of the block is not finite. */
static int check_finite(const work *w, uint64_t first, int n, long step, fault *bad) {
    for (int j = 0; j < n; j++)
        if (!isfinite(w->x[j]) || !isfinite(w->v[j])) {
            bad->sample = first + (uint64_t)j;
            bad->step = step;
            bad->x = w->x[j];
            bad->v = w->v[j];
            bad->x0 = bad->v0 = NAN;
            return 1;
        }
    return 0;
}

/* Simulate samples first .. first + n - 1 (n <= GP_MC_BLOCK), calling sink at each output.
 * Returns 1 with *bad filled if a state is not finite at an output or at the end (with
 * each_step: after any step; then the state before that step is recorded too), else 0. */
static int simulate_block(const gp_mc_ctx *c, uint64_t first, int n, work *w, sink_fn sink,
                          void *sink_ctx, gp_mc_counts *cnt, int each_step, fault *bad,
                          reliability_run *R) {
    init_states(c, first, n, w);
    w->group = -1;
    int rec = 0; /* first-passage record interval of the next step end */
    if (R) {
        memset(w->absorbed, 0, (size_t)n);
        if (R->counting)
            gp_mc_tally_block_start(&w->tb, n);
        if (R->absorb.active) { /* the start: absorbed if inside, then record 0 */
            for (int j = 0; j < n; j++)
                w->xp[j] = w->x[j], w->vp[j] = w->v[j], w->entered[j] = 0;
            reliability_run at_start = *R;
            at_start.discrete = 1;
            absorb_step(&at_start, c, w, n, -1, 0);
            rec = 1;
        }
    }
    int o = 0;
    while (o < c->n_out && c->out_step[o] == 0)
        sink(sink_ctx, o++, w, n);
    gp_mc_step st;
    double x0 = NAN, v0 = NAN;
    for (long k = 0; k < c->n_steps; k++) {
        if (each_step)
            x0 = w->x[0], v0 = w->v[0];
        if (R) {
            if (R->counting)
                gp_mc_tally_step_begin(&w->tb, k);
            if ((R->counting && R->step_ends) ||
                (R->absorb.active && !R->discrete)) { /* the states before the step */
                memcpy(w->xp, w->x, (size_t)n * sizeof *w->x);
                memcpy(w->vp, w->v, (size_t)n * sizeof *w->v);
            }
            if (R->absorb.active)
                memset(w->entered, 0, (size_t)n);
        }
        const double *z = step_normals(c, k, first, n, w);
        gp_mc_step_prepare(c, k, &st);
        int nl = 0;
        switch (c->m.type) {
        case GP_MODEL_SMOOTH:
            if (st.breaks) /* a table breakpoint inside the step: cut there (excited.c) */
                nl = gp_mc_fast_excited(c, &st, n, w->x, w->v, z, w->list);
            else
                gp_mc_fast_smooth(c, &st, n, w->x, w->v, z);
            break;
        case GP_MODEL_PIECEWISE:
            nl = c->general ? gp_mc_fast_excited(c, &st, n, w->x, w->v, z, w->list)
                            : gp_mc_fast_piecewise(c, &st, n, w->x, w->v, z, w->list);
            break;
        case GP_MODEL_RATTLE:
            nl = gp_mc_fast_rattle(c, &st, n, w->x, w->v, z, w->stuck, w->list);
            break;
        }
        for (int i = 0; i < nl; i++) {
            const int j = w->list[i];
            gp_state s = {w->x[j], w->v[j], w->stuck[j]};
            w->log.n = 0;
            gp_mc_event_step(c, &st, first + (uint64_t)j, z[j], &s, cnt, R ? &w->log : NULL);
            w->x[j] = s.x;
            w->v[j] = s.v;
            w->stuck[j] = (int8_t)s.stuck;
            if (R)
                dispatch_log(R, w, j);
        }
        if (R) {
            if (R->counting && R->step_ends)
                smooth_crossings(R, w, n);
            if (R->absorb.active) {
                absorb_step(R, c, w, n, k, rec);
                if (rec < R->t->n_rec && R->t->rec_step[rec] == k + 1)
                    rec++;
            }
            if (R->counting)
                gp_mc_tally_step_end(&w->tb, R->t, k, R->chunk, &c->box, w->x, w->v,
                                     w->absorbed);
        }
        if ((each_step || (o < c->n_out && c->out_step[o] == k + 1)) &&
            check_finite(w, first, n, k + 1, bad)) {
            if (each_step && n == 1)
                bad->x0 = x0, bad->v0 = v0;
            return 1;
        }
        while (o < c->n_out && c->out_step[o] == k + 1)
            sink(sink_ctx, o++, w, n);
    }
    if (check_finite(w, first, n, c->n_steps, bad))
        return 1;
    for (int j = 0; j < n; j++)
        if (!(fabs(w->x[j]) <= c->escape && fabs(w->v[j]) <= c->escape))
            cnt->escaped++;
    return 0;
}

static void null_sink(void *ctx, int out, const work *w, int n) {
    (void)ctx, (void)out, (void)w, (void)n;
}

/* Replay the faulty sample alone, step by step, to find the step where it stopped being
 * finite (a path depends only on (seed, sample), so it is the same path). */
static void locate_fault(const gp_mc_ctx *c, fault *f) {
    work w;
    if (!work_alloc(&w))
        return;
    gp_mc_counts cnt;
    memset(&cnt, 0, sizeof cnt);
    fault g;
    if (simulate_block(c, f->sample, 1, &w, null_sink, NULL, &cnt, 1, &g, NULL))
        *f = g;
    work_free(&w);
}

static gp_status fault_error(const gp_mc_ctx *c, const fault *f, gp_error *err) {
    const double ta = c->t0 + (double)(f->step - 1) * c->h, tb = c->t0 + (double)f->step * c->h;
    char before[160] = "";
    if (isfinite(f->x0) && isfinite(f->v0))
        snprintf(before, sizeof before, " from (%.10g, %.10g)", f->x0, f->v0);
    return gp_error_set(err, GP_ERR_NUMERIC,
                        "mc: sample %llu is not finite after step %ld (t = %.10g -> %.10g): "
                        "(x, v) = (%g, %g)%s; the step dt = %g is too long for the model's "
                        "dynamics, or its parameters make the flow diverge faster than the "
                        "escape bound %g can catch",
                        (unsigned long long)f->sample, f->step, ta, tb, f->x, f->v, before, c->h,
                        c->escape);
}

static void add_counts(gp_mc_counts *sum, const gp_mc_counts *a) {
    sum->event_steps += a->event_steps;
    sum->crossings += a->crossings;
    sum->switches += a->switches;
    sum->impacts += a->impacts;
    sum->sticks += a->sticks;
    sum->releases += a->releases;
    sum->capped += a->capped;
    sum->escaped += a->escaped;
}

static void fill_stats(gp_mc_stats *s, const gp_mc_counts *a, double samples, long steps,
                       double seconds, int threads) {
    if (!s)
        return;
    memset(s, 0, sizeof *s);
    s->sample_steps = samples * (double)steps;
    s->event_steps = a->event_steps;
    s->crossings = a->crossings;
    s->switches = a->switches;
    s->impacts = a->impacts;
    s->sticks = a->sticks;
    s->releases = a->releases;
    s->capped = a->capped;
    s->escaped = a->escaped;
    s->seconds = seconds;
    s->threads = threads;
}

typedef struct {
    gp_mc_acc *acc;
    int chunk;
    int absorbing; /* leave the absorbed samples out */
} acc_sink_ctx;

static void acc_sink(void *ctx, int out, const work *w, int n) {
    acc_sink_ctx *s = ctx;
    gp_mc_acc_block(s->acc, out, s->chunk, w->x, w->v, s->absorbing ? w->absorbed : NULL, n);
}

static int threads_for(const gp_mc_opts *o, int nchunks) {
    int threads = (o->threads > 0) ? o->threads : omp_get_max_threads();
    if (threads > nchunks)
        threads = nchunks;
    return threads < 1 ? 1 : threads;
}

static gp_status tally_for(const gp_mc_opts *o, const gp_mc_ctx *c, int nchunks, gp_mc_tally *t,
                           gp_error *err);

gp_status gp_mc_estimate(const gp_mc_opts *o, const gp_run_control *rc, gp_mc_resources *res,
                         gp_error *err) {
    memset(res, 0, sizeof *res);
    gp_mc_ctx c;
    gp_status st = setup(o, &c, err);
    if (st != GP_OK)
        return st;
    free(c.out_step);
    res->blocks = (o->samples + GP_MC_BLOCK - 1) / GP_MC_BLOCK;
    res->chunks = (res->blocks < GP_MC_CHUNKS) ? (int)res->blocks : GP_MC_CHUNKS;
    res->threads = threads_for(o, res->chunks);
    res->steps = c.n_steps;
    res->sample_steps = (double)o->samples * (double)c.n_steps;
    res->normals = res->sample_steps * ldexp(1.0, o->coarsen);
    const double bins = (double)o->display.nx * o->display.nv;
    const double line = (double)o->display.nx + o->display.nv;
    /* bin counts and chunk sums (accumulate.c); a snapshot copies them once more */
    double acc = o->n_output * (8.0 * bins + (double)res->chunks * sizeof(gp_mc_chunk_acc));
    res->histogram_bytes = rc && rc->checkpoint ? 2.0 * acc : acc;
    /* per thread: x, v, four normals, a coarsened normal (doubles), stuck flags, a list */
    res->thread_bytes = res->threads * (double)GP_MC_BLOCK * (7.0 * 8.0 + 1.0 + sizeof(int));
    /* frames: joint and its errors, marginals and theirs */
    res->result_bytes = o->n_output * 8.0 * (2.0 * bins + 2.0 * line) + 32.0 * o->n_output;
    if (o->reliability || o->absorb.active) { /* counts (tally.c): the windows open at once */
        gp_mc_tally t;
        st = setup(o, &c, err);
        if (st == GP_OK)
            st = tally_for(o, &c, res->chunks, &t, err);
        free(c.out_step);
        if (st != GP_OK)
            return st;
        res->thread_bytes += res->threads * ((double)t.max_open * GP_MC_TQ * GP_MC_BLOCK * 8.0 +
                                             4.0 * GP_MC_BLOCK * 8.0);
        res->histogram_bytes += (double)t.n_win * (double)res->chunks * sizeof(gp_mc_tally_chunk) +
                                (double)t.n_win * GP_MC_N_SPEED * GP_IMPACT_BINS * 8.0 +
                                (double)t.n_rec * 24.0;
        res->result_bytes += o->n_output * 2.0 * GP_IMPACT_BINS * 8.0 + 5.0 * 8.0 * t.n_rec;
        gp_mc_tally_free(&t);
    }
    res->bytes = res->histogram_bytes + res->thread_bytes + res->result_bytes;
    return GP_OK;
}

/* Steps of a duration: rounded, at least one. */
static long whole_steps(double duration, double h) {
    const double k = nearbyint(duration / h);
    return k < 1.0 ? 1 : (long)k;
}

/* The counting windows and survival records of a run (tally.c). */
static gp_status tally_for(const gp_mc_opts *o, const gp_mc_ctx *c, int nchunks, gp_mc_tally *t,
                           gp_error *err) {
    const double T = gp_model_period(&o->model);
    const long len = o->reliability ? whole_steps(o->rate_window > 0.0 ? o->rate_window
                                                                 : T / GP_MC_RATE_WINDOW_PARTS_DEFAULT,
                                                  c->h)
                                    : 1;
    const long period = o->reliability ? whole_steps(T, c->h) : 0;
    const long every = o->record_dt > 0.0 ? whole_steps(o->record_dt, c->h) : 1;
    const double v_max = fmax(fabs(o->display.v_lo), fabs(o->display.v_hi));
    return gp_mc_tally_create(t, o->reliability ? c->n_out : 0, c->out_step, len, period,
                              c->n_steps, nchunks, v_max, o->absorb.active, every, err);
}

/* The reliability quantities and the first-passage records of a finished run into r. */
static gp_status fill_reliability(const gp_mc_opts *o, const gp_mc_ctx *c, const gp_mc_tally *t,
                                  gp_result *r, gp_error *err) {
    const int rattle = o->model.type == GP_MODEL_RATTLE;
    gp_status st = GP_OK;
    if (o->reliability) {
        st = gp_result_alloc_reliability(r, err);
        if (st != GP_OK)
            return st;
        r->rate_window = (double)t->len_steps * c->h;
        for (int i = 0; i < r->n_frames; i++) {
            gp_frame *f = &r->frames[i];
            gp_mc_tally_fill(t, i, o->samples, c->h, rattle, &f->reliability, &f->reliability_se,
                             f->impact_speed, f->impact_speed_hi);
            for (int g = 0; g < GP_N_REGIONS; g++) {
                f->reliability.region[g] = f->region[g];
                f->reliability_se.region[g] = f->region_se[g];
            }
        }
        if (t->n_win > t->n_out) {
            const gp_mc_window *w = &t->win[t->n_out];
            r->has_period_reliability = 1;
            r->period_t0 = c->t0 + (double)w->begin * c->h;
            r->period_t1 = c->t0 + (double)w->end * c->h;
            gp_mc_tally_fill(t, t->n_out, o->samples, c->h, rattle, &r->period_reliability,
                             &r->period_reliability_se, NULL, NULL);
        }
    }
    if (o->absorb.active) {
        r->absorb = o->absorb;
        st = gp_result_alloc_survival(r, t->n_rec, 1, err);
        if (st != GP_OK)
            return st;
        const double N = (double)o->samples;
        for (int k = 0; k < t->n_rec; k++) {
            const double tk = c->t0 + (double)t->rec_step[k] * c->h;
            const double S = (double)t->alive[k] / N;
            r->survival_t[k] = tk;
            r->survival[k] = S;
            r->survival_se[k] = sqrt(S * (1.0 - S) / N);
            if (k == 0) {
                r->first_passage[k] = r->first_passage_se[k] = 0.0;
                continue;
            }
            const double dt = (double)(t->rec_step[k] - t->rec_step[k - 1]) * c->h;
            const double p = (double)t->absorbed[k] / N;
            r->first_passage[k] = p / dt;
            r->first_passage_se[k] = sqrt(p * (1.0 - p) / N) / dt;
        }
    }
    return st;
}

gp_status gp_mc_run(const gp_mc_opts *o, const gp_run_control *rc, gp_result *r,
                    gp_mc_stats *stats, gp_error *err) {
    memset(r, 0, sizeof *r);
    const gp_run_control none = {{NULL, NULL}, NULL, NULL, NULL, 0, NULL};
    if (!rc)
        rc = &none;
    const double t_begin = omp_get_wtime();
    gp_mc_ctx c;
    gp_status st = setup(o, &c, err);
    if (st != GP_OK)
        return st;
    const long nblocks = (o->samples + GP_MC_BLOCK - 1) / GP_MC_BLOCK;
    const int nchunks = (nblocks < GP_MC_CHUNKS) ? (int)nblocks : GP_MC_CHUNKS;
    const int threads = threads_for(o, nchunks);

    /* crossings counted by the step ends: the smooth model (no event path) and a
     * transmission error (the event path locates x - e(t) = 1, -coast, but the counts are
     * of the levels of x, as the PI's: docs/EXCITATION.md) */
    const int step_ends = o->model.type == GP_MODEL_SMOOTH ||
                          (gp_model_excitation(&o->model) & GP_EXCITATION_TE);
    gp_mc_acc acc;
    st = gp_mc_acc_create(&acc, &o->display, o->n_output, nchunks, err);
    acc.back = -c.coast; /* MODELS.md §8.4: back-side contact below -coast */
    gp_mc_tally tally;
    memset(&tally, 0, sizeof tally);
    const int with_rel = o->reliability || o->absorb.active;
    if (st == GP_OK && with_rel)
        st = tally_for(o, &c, nchunks, &tally, err);
    tally.back = -c.coast;
    work *works = calloc((size_t)threads, sizeof *works);
    gp_mc_counts *counts = calloc((size_t)threads, sizeof *counts);
    long *next = calloc((size_t)nchunks, sizeof *next);
    int ok = (st == GP_OK) && works && counts && next;
    for (int i = 0; ok && i < threads; i++)
        ok = work_alloc(&works[i]) && (!with_rel || reliability_alloc(&works[i], &tally));
    gp_mc_counts total;
    memset(&total, 0, sizeof total);
    long done = 0;
    if (ok) {
        for (int ch = 0; ch < nchunks; ch++)
            next[ch] = gp_mc_chunk_begin(ch, nblocks, nchunks);
        if (rc->resume)
            st = gp_mc_resume_from(rc->resume, o, nblocks, nchunks, &acc, with_rel ? &tally : NULL, next,
                             &done, &total, err);
    }
    if (!ok || st != GP_OK) {
        for (int i = 0; works && i < threads; i++)
            work_free(&works[i]);
        free(works);
        free(counts);
        free(next);
        gp_mc_acc_free(&acc);
        gp_mc_tally_free(&tally);
        free(c.out_step);
        return (st != GP_OK) ? st : gp_error_set(err, GP_ERR_NOMEM, "mc: out of memory");
    }

    /* Rounds of at most `every` blocks; each chunk's blocks run in order on one thread. */
    const double t_end = o->output[o->n_output - 1];
    const long every = rc->checkpoint_every > 0 ? rc->checkpoint_every : nblocks;
    int stop = 0, failed = 0;
    fault bad = {0, 0, NAN, NAN, NAN, NAN};
    while (st == GP_OK && done < nblocks && !stop && !failed) {
        long budget = every;
#pragma omp parallel num_threads(threads)
        {
            const int tid = omp_get_thread_num();
            work *w = &works[tid];
#pragma omp for schedule(dynamic, 1)
            for (int ch = 0; ch < nchunks; ch++) {
                const long b1 = gp_mc_chunk_begin(ch + 1, nblocks, nchunks);
                while (next[ch] < b1) {
                    int halt, bad_seen;
#pragma omp atomic read
                    halt = stop;
#pragma omp atomic read
                    bad_seen = failed;
                    if (halt || bad_seen)
                        break;
                    long ticket;
#pragma omp atomic capture
                    ticket = budget--;
                    if (ticket <= 0)
                        break;
                    const long b = next[ch];
                    const uint64_t first = (uint64_t)b * GP_MC_BLOCK;
                    const long left = o->samples - (long)first;
                    const int n = (left < GP_MC_BLOCK) ? (int)left : GP_MC_BLOCK;
                    acc_sink_ctx sc = {&acc, ch, o->absorb.active};
                    reliability_run rr = {&tally, o->reliability, o->absorb, o->absorb_discrete,
                                          ch, gp_absorb_wall(&o->absorb, &o->model),
                                          step_ends, -c.coast};
                    fault f;
                    if (simulate_block(&c, first, n, w, acc_sink, &sc, &counts[tid], 0, &f,
                                       with_rel ? &rr : NULL)) {
#pragma omp critical(gp_mc_fault)
                        if (!failed || f.sample < bad.sample) {
                            bad = f;
#pragma omp atomic write
                            failed = 1;
                        }
                        break;
                    }
                    next[ch] = b + 1;
                    long d;
#pragma omp atomic capture
                    d = ++done;
                    if (tid == 0 && gp_run_report(rc, d, nblocks, t_end, NAN)) {
#pragma omp atomic write
                        stop = 1;
                    }
                }
            }
        }
        if (failed)
            break;
        gp_mc_counts sofar = total;
        for (int i = 0; i < threads; i++)
            add_counts(&sofar, &counts[i]);
        if (rc->checkpoint && (stop || (rc->checkpoint_every > 0 && done < nblocks)))
            st = gp_mc_take_snapshot(o, rc, &acc, with_rel ? &tally : NULL, nchunks, next, done, &sofar,
                               err);
    }
    for (int i = 0; i < threads; i++) {
        add_counts(&total, &counts[i]);
        work_free(&works[i]);
    }
    free(works);
    free(counts);
    free(next);
    if (failed || stop || st != GP_OK) {
        if (failed) {
            locate_fault(&c, &bad);
            st = fault_error(&c, &bad, err);
        } else if (st == GP_OK) {
            st = gp_error_set(err, GP_ERR_INTERRUPTED, "mc: interrupted after %ld of %ld blocks",
                              done, nblocks);
        }
        gp_mc_tally_free(&tally);
        gp_mc_acc_free(&acc);
        free(c.out_step);
        return st;
    }
    if (gp_run_report(rc, nblocks, nblocks, t_end, NAN)) {
        /* finished anyway: the request to stop came too late to matter */
    }

    st = gp_result_alloc(r, &o->display, o->n_output, 0, 1, err);
    for (int i = 0; st == GP_OK && i < o->n_output; i++) {
        gp_frame *f = &r->frames[i];
        f->t = o->output[i];
        gp_mc_acc_frame(&acc, i, o->samples, f);
        st = gp_result_push_history(r, f->t, f->mass, err);
    }
    if (st == GP_OK && with_rel)
        st = fill_reliability(o, &c, &tally, r, err);
    gp_mc_tally_free(&tally);
    gp_mc_acc_free(&acc);
    free(c.out_step);
    if (st != GP_OK) {
        gp_result_free(r);
        return st;
    }
    strcpy(r->method, "mc");
    snprintf(r->scheme, sizeof r->scheme, "%s", gp_mc_scheme_name());
    strcpy(r->noise_given, "D");
    r->noise_given_value = o->D;
    r->D = o->D;
    r->period = gp_model_period(&o->model);
    r->dt = o->dt;
    r->samples = o->samples;
    r->seed = o->seed;
    snprintf(r->version, sizeof r->version, "%s", GP_VERSION);
    r->wall_seconds = omp_get_wtime() - t_begin;
    fill_stats(stats, &total, (double)o->samples, c.n_steps, r->wall_seconds, threads);
    return GP_OK;
}

typedef struct {
    gp_state *states; /* of the block's first sample */
    int n_out;
} path_sink_ctx;

static void path_sink(void *ctx, int out, const work *w, int n) {
    path_sink_ctx *p = ctx;
    for (int j = 0; j < n; j++) {
        gp_state *s = &p->states[(size_t)j * (size_t)p->n_out + (size_t)out];
        s->x = w->x[j];
        s->v = w->v[j];
        s->stuck = w->stuck[j];
    }
}

gp_status gp_mc_paths(const gp_mc_opts *o, long first, long count, gp_state *states,
                      gp_mc_stats *stats, gp_error *err) {
    const double t_begin = omp_get_wtime();
    if (first < 0 || count < 0 || (count > 0 && !states))
        return gp_error_set(err, GP_ERR_INVALID, "mc paths: bad range %ld + %ld", first, count);
    gp_mc_ctx c;
    gp_status st = setup(o, &c, err);
    if (st != GP_OK)
        return st;
    work w;
    if (!work_alloc(&w)) {
        free(c.out_step);
        return gp_error_set(err, GP_ERR_NOMEM, "mc paths: out of memory");
    }
    gp_mc_counts cnt;
    memset(&cnt, 0, sizeof cnt);
    for (long i = 0; i < count; i += GP_MC_BLOCK) {
        const int n = (count - i < GP_MC_BLOCK) ? (int)(count - i) : GP_MC_BLOCK;
        path_sink_ctx p = {states + (size_t)i * (size_t)o->n_output, o->n_output};
        fault bad;
        if (simulate_block(&c, (uint64_t)(first + i), n, &w, path_sink, &p, &cnt, 0, &bad,
                           NULL)) {
            work_free(&w);
            locate_fault(&c, &bad);
            st = fault_error(&c, &bad, err);
            free(c.out_step);
            return st;
        }
    }
    work_free(&w);
    fill_stats(stats, &cnt, (double)count, c.n_steps, omp_get_wtime() - t_begin, 1);
    free(c.out_step);
    return GP_OK;
}
