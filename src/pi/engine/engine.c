/* The path-integration engine (pi.h): advances the density on a method's native points
 * one step at a time, p_n = W_{n mod M} p_{n-1}, planning each of the M = T/dt phase
 * operators of a periodic system once, on first use, and reusing it every period
 * (plan once, apply many times: FFTW's plan/execute). An autonomous system has one phase;
 * with opts.per_step the operator is rebuilt every step.
 *
 * Faults: after every step the density is checked (a value that is not finite, a total
 * mass that is not finite or negative) and the error names the step, the time and the
 * point. gp_pi_restore continues a run from a snapshot; gp_pi_estimate predicts memory and
 * work before anything is allocated (the estimate is described above it). */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/grid.h"
#include "gearpi/pi.h"
#include "pi/engine/method.h"

struct gp_pi {
    const gp_pi_method *method;
    void *state;
    gp_pi_points pts;
    gp_model model;
    gp_pi_opts opts;
    int normalize;
    double t0, dt;
    long n;                  /* steps taken */
    int phases;              /* M; 0 with per_step */
    void **phase;            /* M planned operators (NULL until planned); 1 slot with per_step */
    gp_pi_phase_info *info;  /* their info */
    double *p, *work;        /* current density and the next */
    double step_absorbed;    /* probability absorbed inside the last step (method.h) */
    double pending;          /* ... inside the steps since gp_pi_absorb last counted it */
    double region_tol;       /* points this near an absorbing level are on its boundary */
    gp_pi_stats stats;
};

/* Flow tolerances for the means of q (source schemes) and the backward maps (spline): the
 * maps need an error far below the transition's own width, not round-off. At rtol 1e-8,
 * atol 1e-10 a step's end state is off by about 1e-8, under 1e-6 of the narrowest
 * transition of the reference cases (sd of x over one step 0.008: C3a with D = r) and of
 * the node spacing (0.05); the C3a density at 40T moves by an L1 distance of 1e-7 against
 * rtol 1e-12, and planning is 1.5x faster than at the flow's own default 1e-10
 * (docs/PERFORMANCE.md). */
#define PI_FLOW_RTOL 1e-8
#define PI_FLOW_ATOL 1e-10

void gp_pi_opts_default(gp_pi_opts *o) {
    memset(o, 0, sizeof *o);
    /* the registry's first entry, the case file's default too */
    snprintf(o->scheme, sizeof o->scheme, "%s", gp_pi_scheme_at(0)->name);
    o->truncation = GP_PI_TRUNCATION_DEFAULT;
    o->normalize = -1;
    gp_flow_opts_default(&o->flow);
    o->flow.rtol = PI_FLOW_RTOL;
    o->flow.atol = PI_FLOW_ATOL;
    o->mass_warning = GP_PI_MASS_WARNING_DEFAULT;
}

/* A system whose vector field does not depend on time: one operator serves every step. */
static int autonomous(const gp_model *m) {
    switch (m->type) {
    case GP_MODEL_SMOOTH:
        return m->eps == 0.0 && m->f1 == 0.0 && !gp_model_excitation(m);
    case GP_MODEL_PIECEWISE:
        return m->kappa1 == m->kappa2 && m->f1 == 0.0 &&
               !(gp_model_excitation(m) & ~(unsigned)GP_EXCITATION_COAST);
    case GP_MODEL_RATTLE:
        return m->f1 == 0.0;
    }
    return 0;
}

/* x nearer an absorbing level than 1e-9 of the points' x range is on its boundary
 * (gp_pi_absorb); computed once per engine. */
#define REGION_TOL 1e-9
static double region_tol(const gp_pi_points *q) {
    double x_lo = q->n > 0 ? q->x[0] : 0.0, x_hi = x_lo;
    for (int i = 1; i < q->n; i++) {
        x_lo = fmin(x_lo, q->x[i]);
        x_hi = fmax(x_hi, q->x[i]);
    }
    return REGION_TOL * (x_hi - x_lo > 0.0 ? x_hi - x_lo : 1.0);
}

/* Operators of a run: M = T/dt for a periodic system (T/dt must be whole), 1 for an
 * autonomous one, 0 (one rebuilt every step) with per_step. */
static gp_status count_phases(const gp_model *m, const gp_pi_opts *o, int *phases, gp_error *err) {
    *phases = 1;
    if (o->per_step) {
        *phases = 0;
        return GP_OK;
    }
    if (autonomous(m))
        return GP_OK;
    double T = gp_model_period(m);
    double ratio = T / o->dt;
    double M = nearbyint(ratio);
    if (!(M >= 1.0) || fabs(ratio - M) > 1e-9 * ratio || M > 1e6)
        return gp_error_set(err, GP_ERR_INVALID,
                            "path integration: the period T = %.17g is %.12g steps of dt = %.17g; "
                            "a periodic system needs T/dt to be a whole number (dt = T/m), or "
                            "per-step operators",
                            T, ratio, o->dt);
    *phases = (int)M;
    return GP_OK;
}

void gp_pi_free(gp_pi *pi) {
    if (!pi)
        return;
    int slots = pi->phases > 0 ? pi->phases : 1;
    for (int k = 0; pi->phase && k < slots; k++) {
        if (pi->phase[k])
            pi->method->free_phase(pi->phase[k]);
        free(pi->info[k].loss);
        free(pi->info[k].absorbed);
    }
    free(pi->phase);
    free(pi->info);
    free(pi->p);
    free(pi->work);
    if (pi->state)
        pi->method->destroy(pi->state);
    free(pi);
}

/* The checks gp_pi_create and gp_pi_estimate share: the model's parameters, D > 0, the
 * step dt > 0 and the truncation radius >= 1. */
static gp_status check_model_and_step(const gp_pi_problem *pb, const gp_pi_opts *o,
                                      gp_error *err) {
    gp_status st = gp_model_validate(&pb->model, err);
    if (st != GP_OK)
        return gp_error_prefix(err, "path integration");
    if (!(pb->D > 0.0) || !isfinite(pb->D))
        return gp_error_set(err, GP_ERR_INVALID,
                            "path integration: noise intensity D = %g (need D > 0)", pb->D);
    if (!(o->dt > 0.0) || !isfinite(o->dt))
        return gp_error_set(err, GP_ERR_INVALID, "path integration: step dt = %g (need dt > 0)", o->dt);
    if (!(o->truncation >= 1.0) || !isfinite(o->truncation))
        return gp_error_set(err, GP_ERR_INVALID,
                            "path integration: truncation %g standard deviations (need >= 1)",
                            o->truncation);
    return GP_OK;
}

/* The initial Gaussian: finite means, positive variances. */
static gp_status check_initial(const gp_pi_problem *pb, gp_error *err) {
    if (!(pb->var_x > 0.0) || !(pb->var_v > 0.0) || !isfinite(pb->mean_x) || !isfinite(pb->mean_v))
        return gp_error_set(err, GP_ERR_INVALID,
                            "path integration: initial density mean (%g, %g), variances (%g, %g) "
                            "(need positive variances)",
                            pb->mean_x, pb->mean_v, pb->var_x, pb->var_v);
    return GP_OK;
}

gp_status gp_pi_create(gp_pi **out, const gp_pi_problem *pb, const gp_pi_opts *o, double t0,
                       gp_error *err) {
    *out = NULL;
    gp_status st = check_model_and_step(pb, o, err);
    if (st != GP_OK)
        return st;
    if ((st = check_initial(pb, err)) != GP_OK)
        return st;
    if (!isfinite(t0))
        return gp_error_set(err, GP_ERR_INVALID, "path integration: start time %g", t0);
    const gp_pi_method *m = gp_pi_method_find(o->scheme);
    char known[256];
    if (!m)
        return gp_error_set(err, GP_ERR_INVALID, "path integration: unknown scheme '%s' (known: %s)",
                            o->scheme, gp_pi_scheme_names(known, sizeof known, " "));
    if ((st = gp_pi_scheme_check(gp_pi_scheme_find(o->scheme), &pb->model, err)) != GP_OK)
        return st; /* the excitation of MODELS.md §8.4 */

    int phases = 1;
    st = count_phases(&pb->model, o, &phases, err);
    if (st != GP_OK)
        return st;

    gp_pi *pi = calloc(1, sizeof *pi);
    if (!pi)
        return gp_error_set(err, GP_ERR_NOMEM, "path integration: out of memory");
    pi->method = m;
    pi->model = pb->model;
    pi->opts = *o;
    pi->normalize = o->normalize < 0 ? m->info.normalize_default : (o->normalize != 0);
    pi->t0 = t0;
    pi->dt = o->dt;
    pi->phases = phases;
    int slots = phases > 0 ? phases : 1;
    pi->phase = calloc((size_t)slots, sizeof *pi->phase);
    pi->info = calloc((size_t)slots, sizeof *pi->info);
    if (!pi->phase || !pi->info) {
        gp_pi_free(pi);
        return gp_error_set(err, GP_ERR_NOMEM, "path integration: out of memory");
    }
    st = m->create(pb, &pi->opts, pi->normalize, &pi->state, &pi->pts, err);
    if (st != GP_OK) {
        pi->state = NULL;
        gp_pi_free(pi);
        return st;
    }
    int n = pi->pts.n;
    pi->p = malloc((size_t)n * sizeof *pi->p);
    pi->work = malloc((size_t)n * sizeof *pi->work);
    if (!pi->p || !pi->work) {
        gp_pi_free(pi);
        return gp_error_set(err, GP_ERR_NOMEM, "path integration: out of memory (%d points)", n);
    }
    const double two_pi = 6.28318530717958647692;
    double cx = 1.0 / sqrt(two_pi * pb->var_x), cv = 1.0 / sqrt(two_pi * pb->var_v);
    for (int i = 0; i < n; i++) {
        double dx = pi->pts.x[i] - pb->mean_x, dv = pi->pts.v[i] - pb->mean_v;
        pi->p[i] = cx * exp(-0.5 * dx * dx / pb->var_x) * cv * exp(-0.5 * dv * dv / pb->var_v);
    }
    pi->region_tol = region_tol(&pi->pts);
    pi->stats.phases = phases;
    pi->stats.normalized = pi->normalize;
    pi->stats.renorm_kept = 1.0;
    *out = pi;
    return GP_OK;
}

/* The error for density p after the step from the current time: its first value that is
 * not finite, else (a total mass that overflows or is negative) its extreme value. */
static gp_status density_fault(const gp_pi *pi, const double *p, double mass, gp_error *err) {
    const gp_pi_points *q = &pi->pts;
    long step = pi->n + 1;
    double ta = gp_pi_time(pi), tb = ta + pi->dt;
    int first = -1, count = 0;
    for (int i = 0; i < q->n; i++)
        if (!isfinite(p[i])) {
            if (first < 0)
                first = i;
            count++;
        }
    if (first >= 0)
        return gp_error_set(err, GP_ERR_NUMERIC,
                            "path integration: step %ld (t = %.10g -> %.10g): the density is %s "
                            "at point %d (x = %.10g, v = %.10g); %d of %d values are not finite",
                            step, ta, tb, isnan(p[first]) ? "NaN" : "infinite", first,
                            q->x[first], q->v[first], count, q->n);
    int ext = 0;
    for (int i = 1; i < q->n; i++)
        if (mass < 0.0 ? p[i] < p[ext] : fabs(p[i]) > fabs(p[ext]))
            ext = i;
    if (!isfinite(mass))
        return gp_error_set(err, GP_ERR_NUMERIC,
                            "path integration: step %ld (t = %.10g -> %.10g): the mass in box "
                            "overflows (%g): the density reaches %.6g at point %d (x = %.10g, "
                            "v = %.10g)",
                            step, ta, tb, mass, p[ext], ext, q->x[ext], q->v[ext]);
    return gp_error_set(err, GP_ERR_NUMERIC,
                        "path integration: step %ld (t = %.10g -> %.10g): the total mass %.6g is "
                        "negative; the most negative value is %.6g at point %d (x = %.10g, "
                        "v = %.10g)",
                        step, ta, tb, mass, p[ext], ext, q->x[ext], q->v[ext]);
}

/* Plan slot k for the step from t_start (if not yet planned) and record it in the stats. */
static gp_status plan_slot(gp_pi *pi, int k, double t_start, gp_error *err) {
    if (pi->phase[k])
        return GP_OK;
    double w0 = omp_get_wtime();
    gp_pi_phase_info info = {0, NULL, 0.0, 0, NULL};
    gp_status st = pi->method->plan(pi->state, t_start, pi->dt, &pi->phase[k], &info, err);
    if (st != GP_OK) {
        pi->phase[k] = NULL;
        return st;
    }
    pi->info[k] = info;
    /* normalised: requested, and every planned operator normalised some column */
    pi->stats.normalized = pi->stats.normalized && info.normalized > 0;
    pi->stats.planned++;
    pi->stats.nnz += info.nnz;
    if (info.source_loss_max > pi->stats.source_loss_max)
        pi->stats.source_loss_max = info.source_loss_max;
    pi->stats.plan_seconds += omp_get_wtime() - w0;
    return GP_OK;
}

gp_status gp_pi_step(gp_pi *pi, gp_error *err) {
    int k = pi->phases > 0 ? (int)(pi->n % pi->phases) : 0;
    double t_start = pi->t0 + (double)(pi->phases > 0 ? k : pi->n) * pi->dt;
    if (pi->phases == 0 && pi->phase[0]) { /* per-step operators: drop the last one */
        pi->method->free_phase(pi->phase[0]);
        pi->phase[0] = NULL;
        free(pi->info[0].loss);
        free(pi->info[0].absorbed);
        memset(&pi->info[0], 0, sizeof pi->info[0]);
    }
    if (!pi->phase[k]) {
        gp_status st = plan_slot(pi, k, t_start, err);
        if (st != GP_OK) {
            gp_error_prefix(err, "path integration: step %ld (t = %.10g -> %.10g): planning the "
                            "step from t = %.10g", pi->n + 1, gp_pi_time(pi),
                            gp_pi_time(pi) + pi->dt, t_start);
            return st;
        }
    }
    double w0 = omp_get_wtime(), absorbed = 0.0;
    gp_status st = pi->method->apply_counted
                       ? pi->method->apply_counted(pi->state, pi->phase[k], pi->p, pi->work,
                                                   &absorbed, err)
                       : pi->method->apply(pi->state, pi->phase[k], pi->p, pi->work, err);
    if (st != GP_OK) {
        gp_error_prefix(err, "path integration: step %ld (t = %.10g -> %.10g)", pi->n + 1,
                        gp_pi_time(pi), gp_pi_time(pi) + pi->dt);
        return st;
    }
    int n = pi->pts.n;
    const double *loss = pi->info[k].loss;
    if (loss) {
        double dropped = 0.0;
        for (int j = 0; j < n; j++)
            dropped += pi->pts.w[j] * pi->p[j] * loss[j];
        pi->stats.step_loss_sum += fabs(dropped);
        pi->stats.step_loss_net += dropped;
        if (fabs(dropped) > pi->stats.step_loss_max)
            pi->stats.step_loss_max = fabs(dropped);
    }
    const double *frac = pi->info[k].absorbed;
    if (frac) { /* the start points the step absorbed (method.h), in a fixed order */
        double taken = 0.0;
        for (int j = 0; j < n; j++)
            taken += pi->pts.w[j] * pi->p[j] * frac[j];
        absorbed += taken;
    }
    double mass = 0.0;
    for (int i = 0; i < n; i++)
        mass += pi->pts.w[i] * pi->work[i];
    if (!isfinite(mass) || mass < 0.0)
        return density_fault(pi, pi->work, mass, err);
    if (pi->opts.renormalize && mass > 0.0) {
        for (int i = 0; i < n; i++)
            pi->work[i] /= mass;
        pi->stats.renorm_kept *= mass;
    }
    double *t = pi->p;
    pi->p = pi->work;
    pi->work = t;
    pi->n++;
    pi->stats.steps = pi->n;
    pi->stats.step_seconds += omp_get_wtime() - w0;
    pi->step_absorbed = absorbed;
    pi->pending += absorbed;
    return GP_OK;
}

int gp_pi_phase_count(const gp_pi *pi) { return pi->phases; }
const gp_pi_method *gp_pi_method_of(const gp_pi *pi) { return pi->method; }
void *gp_pi_method_state(const gp_pi *pi) { return pi->state; }

gp_status gp_pi_apply_phase(gp_pi *pi, int k, const double *p_in, double *p_out, int linear,
                            gp_error *err) {
    if (pi->phases < 1 || k < 0 || k >= pi->phases)
        return gp_error_set(err, GP_ERR_INVALID,
                            "path integration: no planned phase %d (%d phases%s)", k, pi->phases,
                            pi->phases == 0 ? ": per-step operators" : "");
    double t_start = pi->t0 + (double)k * pi->dt;
    gp_status st = plan_slot(pi, k, t_start, err);
    if (st != GP_OK)
        return gp_error_prefix(err, "path integration: planning the step from t = %.10g",
                               t_start);
    if (linear && pi->method->apply_linear)
        st = pi->method->apply_linear(pi->state, pi->phase[k], p_in, p_out, err);
    else
        st = pi->method->apply(pi->state, pi->phase[k], p_in, p_out, err);
    if (st != GP_OK)
        return gp_error_prefix(err, "path integration: the step from t = %.10g", t_start);
    return GP_OK;
}

double gp_pi_time(const gp_pi *pi) { return pi->t0 + (double)pi->n * pi->dt; }
long gp_pi_steps(const gp_pi *pi) { return pi->n; }
int gp_pi_n_points(const gp_pi *pi) { return pi->pts.n; }
const double *gp_pi_points_x(const gp_pi *pi) { return pi->pts.x; }
const double *gp_pi_points_v(const gp_pi *pi) { return pi->pts.v; }
const double *gp_pi_points_w(const gp_pi *pi) { return pi->pts.w; }
const double *gp_pi_density(const gp_pi *pi) { return pi->p; }
double gp_pi_step_absorbed(const gp_pi *pi) { return pi->step_absorbed; }
void gp_pi_get_stats(const gp_pi *pi, gp_pi_stats *s) { *s = pi->stats; }

gp_status gp_pi_set_density(gp_pi *pi, const double *p, gp_error *err) {
    for (int i = 0; i < pi->pts.n; i++)
        if (!isfinite(p[i]))
            return gp_error_set(err, GP_ERR_INVALID,
                                "path integration: density value %d (x = %.10g, v = %.10g) is %g",
                                i, pi->pts.x[i], pi->pts.v[i], p[i]);
    memcpy(pi->p, p, (size_t)pi->pts.n * sizeof *p);
    pi->pending = 0.0; /* no step has absorbed anything of this density yet */
    pi->step_absorbed = 0.0;
    return GP_OK;
}

gp_status gp_pi_restore(gp_pi *pi, long steps, const double *p, const gp_pi_stats *carried,
                        gp_error *err) {
    if (steps < 0)
        return gp_error_set(err, GP_ERR_INVALID, "path integration: restore at step %ld", steps);
    gp_status st = gp_pi_set_density(pi, p, err);
    if (st != GP_OK)
        return st;
    pi->n = steps;
    pi->stats.steps = steps;
    pi->step_absorbed = pi->pending = 0.0; /* a snapshot is taken after gp_pi_absorb */
    if (carried) {
        pi->stats.step_loss_max = carried->step_loss_max;
        pi->stats.step_loss_sum = carried->step_loss_sum;
        pi->stats.step_loss_net = carried->step_loss_net;
        pi->stats.renorm_kept = carried->renorm_kept;
        if (carried->source_loss_max > pi->stats.source_loss_max)
            pi->stats.source_loss_max = carried->source_loss_max;
        pi->stats.normalized = pi->stats.normalized && carried->normalized;
    }
    return GP_OK;
}

/* First passage (gp_pi_absorb): the probability the steps since the last call absorbed
 * inside them (the methods report it: method.h) is counted, and the open region x < level
 * (or x > level) is emptied. Points within 1e-9 of the box width of the level count as on
 * the boundary and keep their value: the boundary does not belong to the region. For the
 * spline scheme these are the node columns on x = level, whose values the next step
 * computes itself (a node there with v > 0 comes from inside the emptied region, one with
 * v < 0 from outside it), so the interpolant approaches the one-sided density of the
 * survivors at the boundary. */
static int in_region(const gp_absorb *a, double x, double tol) {
    double d = a->below ? a->level - x : x - a->level;
    return d > tol;
}

int gp_pi_region_mask(const gp_pi *pi, const gp_absorb *a, unsigned char *inside) {
    const gp_pi_points *q = &pi->pts;
    memset(inside, 0, (size_t)q->n);
    if (!a || !a->active || q->n < 1)
        return 0;
    double tol = pi->region_tol;
    int any = 0;
    for (int i = 0; i < q->n; i++) {
        inside[i] = (unsigned char)in_region(a, q->x[i], tol);
        any |= inside[i];
    }
    return any;
}

gp_status gp_pi_absorb(gp_pi *pi, const gp_absorb *a, double *removed, gp_error *err) {
    (void)err;
    double gone = 0.0;
    if (a && a->active) {
        gone = pi->pending; /* absorbed inside the steps since the last call */
        pi->pending = 0.0;
        const gp_pi_points *q = &pi->pts;
        double tol = pi->region_tol;
        for (int i = 0; i < q->n; i++) {
            if (in_region(a, q->x[i], tol) && pi->p[i] != 0.0) {
                gone += q->w[i] * pi->p[i];
                pi->p[i] = 0.0;
            }
        }
    }
    if (removed)
        *removed = gone;
    return GP_OK;
}

const gp_absorb *gp_pi_absorbing(const gp_pi *pi) { return &pi->opts.absorb; }
double gp_pi_step_length(const gp_pi *pi) { return pi->dt; }

double gp_pi_interpolate(const gp_pi *pi, double x, double v) {
    return pi->method->interpolate(pi->state, pi->p, x, v);
}

void gp_pi_moments(const gp_pi *pi, double *mass, double mean[2], double cov[3],
                   double region[3]) {
    /* A method that integrates its own interpolant (spline) knows the region masses better
     * than the native quadrature; if it fails (no memory), fall back to the quadrature. */
    if (pi->method->moments &&
        pi->method->moments(pi->state, pi->p, mass, mean, cov, region, NULL) == GP_OK)
        return;
    const gp_pi_points *q = &pi->pts;
    const double back = -gp_model_coast(&pi->model); /* back-side contact (MODELS.md §8.4) */
    double m = 0.0, sx = 0.0, sv = 0.0;
    region[0] = region[1] = region[2] = 0.0;
    for (int i = 0; i < q->n; i++) {
        double wp = q->w[i] * pi->p[i];
        m += wp;
        sx += wp * q->x[i];
        sv += wp * q->v[i];
        region[q->x[i] < back ? 0 : (q->x[i] > 1.0 ? 2 : 1)] += wp;
    }
    *mass = m;
    if (!(m > 0.0)) {
        mean[0] = mean[1] = NAN;
        cov[0] = cov[1] = cov[2] = NAN;
        return;
    }
    double mx = sx / m, mv = sv / m, cxx = 0.0, cxv = 0.0, cvv = 0.0;
    for (int i = 0; i < q->n; i++) {
        double wp = q->w[i] * pi->p[i], dx = q->x[i] - mx, dv = q->v[i] - mv;
        cxx += wp * dx * dx;
        cxv += wp * dx * dv;
        cvv += wp * dv * dv;
    }
    mean[0] = mx, mean[1] = mv;
    cov[0] = cxx / m, cov[1] = cxv / m, cov[2] = cvv / m;
}

#define DISPLAY_SUB 4 /* midpoint samples per bin and axis */

gp_status gp_pi_display(const gp_pi *pi, const gp_display *d, double *joint, gp_error *err) {
    if (d->nx < 1 || d->nv < 1)
        return gp_error_set(err, GP_ERR_INVALID, "path integration: display grid %d x %d", d->nx,
                            d->nv);
    if (pi->method->display)
        return pi->method->display(pi->state, pi->p, d, joint, err);
    double hx = (d->x_hi - d->x_lo) / d->nx, hv = (d->v_hi - d->v_lo) / d->nv;
    int nt = pi->opts.threads > 0 ? pi->opts.threads : omp_get_max_threads();
#pragma omp parallel for schedule(static) num_threads(nt)
    for (int iv = 0; iv < d->nv; iv++)
        for (int ix = 0; ix < d->nx; ix++) {
            double s = 0.0;
            for (int b = 0; b < DISPLAY_SUB; b++) {
                double v = d->v_lo + (iv + (b + 0.5) / DISPLAY_SUB) * hv;
                for (int a = 0; a < DISPLAY_SUB; a++)
                    s += pi->method->interpolate(pi->state, pi->p,
                                                 d->x_lo + (ix + (a + 0.5) / DISPLAY_SUB) * hx, v);
            }
            joint[iv * d->nx + ix] = s / (DISPLAY_SUB * DISPLAY_SUB);
        }
    return GP_OK;
}

/* ---- resources ---------------------------------------------------------------------
 * The method estimates the native points and the entries per row of one step operator
 * (gp_pi_method.estimate: the source schemes in method_source.c and their own files, the
 * spline in spline_method.c); measured against the operators the schemes build
 * (tests/test_faults.c) the estimates lie within a factor of 2, above the true count where
 * the flow carries part of the box outside it. The rest (memory of the operators kept, of
 * the frames and of the engine, and the work) follows from them here. */

gp_status gp_pi_box_error(const gp_pi_problem *pb, gp_error *err) {
    return gp_error_set(err, GP_ERR_INVALID,
                        "path integration: box [%g, %g] x [%g, %g] with %d x %d cells and %d "
                        "points per cell",
                        pb->x_lo, pb->x_hi, pb->v_lo, pb->v_hi, pb->cells_x, pb->cells_v,
                        pb->points);
}

/* Index of time t on the step grid t0 + m dt, or -1 if it is not on it (to 1e-6 dt);
 * the rule of the driver (run.c). */
static long grid_step(double t, double t0, double dt) {
    double m = nearbyint((t - t0) / dt);
    if (!(m >= 0.0) || !(m < 9e18) || fabs(t0 + m * dt - t) > 1e-6 * dt)
        return -1;
    return (long)m;
}

gp_status gp_pi_estimate(const gp_pi_problem *pb, const gp_pi_opts *o, const gp_pi_outputs *out,
                         gp_pi_resources *res, gp_error *err) {
    memset(res, 0, sizeof *res);
    gp_status st = check_model_and_step(pb, o, err);
    if (st != GP_OK)
        return st;
    const gp_pi_method *m = gp_pi_method_find(o->scheme);
    char known[256];
    if (!m)
        return gp_error_set(err, GP_ERR_INVALID, "path integration: unknown scheme '%s' (known: %s)",
                            o->scheme, gp_pi_scheme_names(known, sizeof known, " "));
    if (!(pb->x_lo < pb->x_hi) || !(pb->v_lo < pb->v_hi) || !isfinite(pb->x_hi - pb->x_lo) ||
        !isfinite(pb->v_hi - pb->v_lo) || pb->cells_x < 1 || pb->cells_v < 1)
        return gp_pi_box_error(pb, err);
    gp_pi_size size;
    memset(&size, 0, sizeof size);
    st = m->estimate(pb, o, &size, err);
    if (st != GP_OK)
        return st;
    if ((st = check_initial(pb, err)) != GP_OK)
        return st;
    int phases;
    st = count_phases(&pb->model, o, &phases, err);
    if (st != GP_OK)
        return st;
    long n_steps = grid_step(out->t_end, out->t0, o->dt);
    if (!isfinite(out->t0) || n_steps < 0)
        return gp_error_set(err, GP_ERR_INVALID,
                            "path integration: end time %.10g is not a whole number of steps "
                            "dt = %.10g after the start %.10g",
                            out->t_end, o->dt, out->t0);
    if (out->n_times < 0 || (out->n_times > 0 && !out->times))
        return gp_error_set(err, GP_ERR_INVALID, "path integration: bad output times");
    for (int i = 0; i < out->n_times; i++) {
        long s = grid_step(out->times[i], out->t0, o->dt);
        if (s < 0 || s > n_steps)
            return gp_error_set(err, GP_ERR_INVALID,
                                "path integration: output time %.10g is not on the step grid "
                                "%.10g + m * %.10g within [start, end]",
                                out->times[i], out->t0, o->dt);
        if (i > 0 && s <= grid_step(out->times[i - 1], out->t0, o->dt))
            return gp_error_set(err, GP_ERR_INVALID,
                                "path integration: output times must be ascending and at distinct "
                                "steps (%.10g after %.10g)",
                                out->times[i], out->times[i - 1]);
    }
    if (out->display_nx < 1 || out->display_nv < 1)
        return gp_error_set(err, GP_ERR_INVALID, "path integration: display grid %d x %d",
                            out->display_nx, out->display_nv);

    double n = size.points, row = size.row_entries;
    int kept = phases > 0 ? phases : 1;
    res->points = n < 9e18 ? (long)n : -1;
    res->phases = kept;
    res->steps = n_steps;
    res->nnz_phase = row * n;
    res->nnz = res->nnz_phase * kept;
    /* CSR: 8-byte value + 4-byte index per entry, the method's bytes per point (row
     * offsets, ...); building one phase holds its entries once more with their target
     * index (16 bytes). */
    double per_phase_fixed = size.phase_bytes_per_point * n;
    res->operator_bytes = kept * (12.0 * res->nnz_phase + per_phase_fixed) + 16.0 * res->nnz_phase;
    double frame = 8.0 * ((double)out->display_nx * out->display_nv + out->display_nx +
                          out->display_nv + n);
    res->result_bytes = out->n_times * frame + 32.0 * (n_steps + 1.0) + 24.0 * n;
    /* points (x, v, w), density and its successor, the method's scratch (about 4 n) */
    double engine = 8.0 * 9.0 * n;
    res->bytes = res->operator_bytes + res->result_bytes + engine;
    res->multiply_adds = (double)n_steps * res->nnz_phase;
    res->passes_per_step = size.passes_per_step;
    res->node_passes = (double)n_steps * size.passes_per_step * n;
    return GP_OK;
}
