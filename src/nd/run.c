/* A whole run of the d-dimensional engine (gearpi/nd_run.h): stretches of planned steps
 * between outputs, the outputs of each frame, checkpoints and resume, the estimate of
 * memory and work, and the measured cost of a pass. */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/nd_reliability.h"
#include "gearpi/nd_run.h"

static int threads_of(int threads) { return threads > 0 ? threads : omp_get_max_threads(); }

/* The steps from t0 to output k (GP_ERR_INVALID off the step or before t0; with Richardson
 * extrapolation off the 2h run's step). */
static gp_status output_steps(const gp_nd_problem *pb, int k, long *steps, gp_error *err) {
    double s = (pb->times[k] - pb->t0) / pb->h;
    long n = (long)llround(s);
    if (!(s > -1e-6) || fabs(s - (double)n) > 1e-6 || (k > 0 && pb->times[k] <= pb->times[k - 1]))
        return gp_error_set(err, GP_ERR_INVALID,
                            "nd run: output time %.15g is not a whole number of steps h = %.15g "
                            "after the start %.15g (or the times are not ascending)",
                            pb->times[k], pb->h, pb->t0);
    if (pb->extrapolate && n % 2 != 0)
        return gp_error_set(err, GP_ERR_INVALID,
                            "nd run: Richardson extrapolation steps with h and 2h = %.15g: the "
                            "output time %.15g is %ld steps h after the start %.15g, not a "
                            "whole number of steps 2h (give outputs on multiples of 2h)",
                            2.0 * pb->h, pb->times[k], n, pb->t0);
    *steps = n;
    return GP_OK;
}

long gp_nd_state_values(const gp_nd_problem *pb) {
    return pb->extrapolate ? 2 * pb->grid.size : pb->grid.size;
}

/* The outputs of frame f from the density p. */
static gp_status fill_frame(const gp_nd_problem *pb, const double *p, gp_nd_result *r,
                            gp_nd_frame *f, gp_error *err) {
    const gp_nd_grid *g = &pb->grid;
    int d = g->d, th = pb->threads;
    gp_status st = gp_nd_moments(g, p, &f->mass, f->mean, f->cov, th, err);
    for (int a = 0; st == GP_OK && a < d; a++)
        st = gp_nd_marginal1(g, p, a, f->marginal1 + r->m1_offset[a], th, err);
    for (int a = 0; st == GP_OK && a < d; a++)
        for (int b = a + 1; st == GP_OK && b < d; b++)
            st = gp_nd_marginal2(g, p, a, b, f->marginal2 + r->m2_offset[gp_nd_pair_index(d, a, b)],
                                 th, err);
    for (int i = 0; st == GP_OK && i < r->n_meshes; i++)
        st = gp_nd_mesh_reliability(r, f, &r->mesh[i], &f->mesh_rel[i], err);
    if (st == GP_OK && f->density && f->density != p)
        memcpy(f->density, p, (size_t)g->size * sizeof *p);
    return st;
}

static gp_status init_result(const gp_nd_problem *pb, gp_nd_result *r, gp_error *err) {
    const gp_nd_grid *g = &pb->grid;
    const char *names[GP_ND_MAX_DIM];
    for (int a = 0; a < g->d; a++)
        names[a] = pb->coord[a];
    gp_status st = gp_nd_result_init(r, g->d, g->n, g->lo, g->hi, names, pb->n_times, 0,
                                     pb->keep_density, err);
    if (st != GP_OK)
        return st;
    memcpy(r->method, "pi", 3);
    memcpy(r->scheme, "split", 6);
    r->dt = pb->h;
    if (pb->n_meshes > 0 && (st = gp_nd_result_alloc_meshes(r, pb->n_meshes, pb->mesh, err)) !=
                                GP_OK)
        gp_nd_result_free(r);
    return st;
}

/* Take the frames and history of a snapshot into r (resume). */
static gp_status take_snapshot(const gp_nd_snapshot *s, gp_nd_result *r, double *p,
                               long values, const gp_nd_grid *g, gp_error *err) {
    const gp_nd_result *q = s->result;
    if (!q || !s->density || q->d != g->d || q->size != g->size || s->frames_done < 0 ||
        s->frames_done > r->n_frames || q->n_frames < s->frames_done ||
        (r->has_density && s->frames_done > 0 && !q->frames[0].density))
        return gp_error_set(err, GP_ERR_INVALID, "nd run: the state to resume from does not fit "
                            "this problem");
    memcpy(p, s->density, (size_t)values * sizeof *p);
    for (int k = 0; k < s->frames_done; k++) {
        gp_nd_frame *f = &r->frames[k];
        const gp_nd_frame *e = &q->frames[k];
        f->t = e->t;
        f->mass = e->mass;
        memcpy(f->mean, e->mean, (size_t)g->d * sizeof(double));
        memcpy(f->cov, e->cov, (size_t)g->d * g->d * sizeof(double));
        memcpy(f->marginal1, e->marginal1, (size_t)r->m1_size * sizeof(double));
        memcpy(f->marginal2, e->marginal2, (size_t)r->m2_size * sizeof(double));
        if (f->density)
            memcpy(f->density, e->density, (size_t)g->size * sizeof(double));
        if (f->mesh_rel && e->mesh_rel && q->n_meshes == r->n_meshes)
            memcpy(f->mesh_rel, e->mesh_rel, (size_t)r->n_meshes * sizeof *f->mesh_rel);
    }
    for (int i = 0; i < q->n_history; i++) {
        gp_status st = gp_nd_result_push_history(r, q->history_t[i], q->history_mass[i], err);
        if (st != GP_OK)
            return st;
    }
    return GP_OK;
}

/* The planned step of pb: the linear engine's or the nonlinear split's. */
typedef struct stepper {
    gp_nd_step lin;
    gp_nd_split *split;
    int per_step;
} stepper;

static gp_status stepper_plan(stepper *s, const gp_nd_grid *g, const gp_nd_problem *pb,
                              gp_error *err) {
    memset(s, 0, sizeof *s);
    if (!pb->nonlinear) {
        gp_status st = gp_nd_step_plan(&s->lin, g, &pb->model, pb->h, err);
        s->per_step = s->lin.per_step;
        return st;
    }
    gp_status st = gp_nd_split_plan(&s->split, g, &pb->split, pb->h, pb->threads, err);
    if (st == GP_OK)
        s->per_step = gp_nd_split_passes(s->split, NULL);
    return st;
}

static void stepper_free(stepper *s) {
    if (s->split)
        gp_nd_split_free(s->split);
    else
        gp_nd_step_free(&s->lin);
    memset(s, 0, sizeof *s);
}

/* Steps first .. first + steps - 1 from pb->t0 on p. */
static gp_status stepper_run(const stepper *s, const gp_nd_problem *pb, double *p, long first,
                             long steps, gp_error *err) {
    if (!s->split)
        return gp_nd_step_run(&s->lin, p, steps, pb->threads, err);
    for (long k = first; k < first + steps; k++) {
        gp_nd_split_phase *ph = NULL;
        gp_status st = gp_nd_split_phase_make(s->split, pb->t0 + (double)k * pb->h, &ph, err);
        if (st == GP_OK)
            st = gp_nd_split_step(s->split, ph, p, err);
        gp_nd_split_phase_free(ph);
        if (st != GP_OK)
            return st;
    }
    return GP_OK;
}

/* ---- the window of the mean rates per mesh (nd_run.h, rate_window) ---- */

/* The window in steps: rate_window rounded, at least one. */
static long window_steps(const gp_nd_problem *pb) {
    long w = (long)llround(pb->rate_window / pb->h);
    return w < 1 ? 1 : w;
}

/* The first step of output k's window: window_steps before its step `target`, cut at the
 * previous output's step and at `first` (the start or the resume), as the MC's (nd_mc.c). */
static long window_start(const gp_nd_problem *pb, int k, long target, long first) {
    long prev = 0;
    if (k > 0)
        output_steps(pb, k - 1, &prev, NULL);
    long ws = target - window_steps(pb);
    ws = ws > prev ? ws : prev;
    return ws > first ? ws : first;
}

/* Steps from .. to - 1, adding the density at every step end j in [ws, target] to win with
 * its trapezoid weight (win NULL or ws >= target: the steps alone). The nonlinear split runs
 * step by step anyway, so the densities are the same bits as without the window; the linear
 * engine merges the half flows of consecutive steps only outside the window. */
static gp_status run_window(const stepper *s, const gp_nd_problem *pb, double *p, long from,
                            long to, long ws, long target, gp_nd_rate_window *win,
                            gp_error *err) {
    if (!win || ws >= target)
        return stepper_run(s, pb, p, from, to - from, err);
    for (long j = from; j < to;) {
        long stop = ws < to ? (j < ws ? ws : j + 1) : to;
        gp_status st = stepper_run(s, pb, p, j, stop - j, err);
        if (st != GP_OK)
            return st;
        j = stop;
        if (j >= ws && j <= target &&
            (st = gp_nd_rate_window_add(win, &pb->grid, p, gp_nd_trapezoid_weight(j - ws,
                                        target - ws), pb->threads, err)) != GP_OK)
            return st;
    }
    return GP_OK;
}

struct gp_nd_stepper {
    stepper s;
    gp_nd_problem pb;
    long cache_steps;
    gp_nd_split_phase **phase; /* cache_steps entries, made when first used */
};

gp_status gp_nd_stepper_make(const gp_nd_problem *pb, long cache_steps, gp_nd_stepper **out,
                             gp_error *err) {
    *out = NULL;
    gp_nd_stepper *t = calloc(1, sizeof *t);
    if (!t)
        return gp_error_set(err, GP_ERR_NOMEM, "nd stepper: out of memory");
    t->pb = *pb;
    t->pb.times = NULL;
    t->pb.n_times = 0;
    t->pb.start_density = NULL;
    gp_status st = stepper_plan(&t->s, &pb->grid, pb, err);
    if (st != GP_OK) {
        free(t);
        return st;
    }
    if (cache_steps > 0 && t->s.split) {
        t->phase = calloc((size_t)cache_steps, sizeof *t->phase);
        if (!t->phase) {
            stepper_free(&t->s);
            free(t);
            return gp_error_set(err, GP_ERR_NOMEM, "nd stepper: out of memory");
        }
    }
    t->cache_steps = cache_steps > 0 ? cache_steps : 0;
    *out = t;
    return GP_OK;
}

void gp_nd_stepper_free(gp_nd_stepper *t) {
    if (!t)
        return;
    for (long k = 0; t->phase && k < t->cache_steps; k++)
        gp_nd_split_phase_free(t->phase[k]);
    free(t->phase);
    stepper_free(&t->s);
    free(t);
}

gp_status gp_nd_stepper_run(gp_nd_stepper *t, double *p, long first, long steps,
                            gp_error *err) {
    if (!t->phase)
        return stepper_run(&t->s, &t->pb, p, first, steps, err);
    for (long k = first; k < first + steps; k++) {
        long c = k % t->cache_steps;
        if (c < 0)
            c += t->cache_steps;
        gp_status st = GP_OK;
        if (!t->phase[c])
            st = gp_nd_split_phase_make(t->s.split, t->pb.t0 + (double)c * t->pb.h,
                                        &t->phase[c], err);
        if (st == GP_OK)
            st = gp_nd_split_step(t->s.split, t->phase[c], p, err);
        if (st != GP_OK)
            return st;
    }
    return GP_OK;
}

/* A run's state: n values (one density, or the h and 2h runs' densities one after the
 * other), zeroed. Free with free(). */
static double *alloc_values(long n, gp_error *err) {
    size_t bytes = ((size_t)n * sizeof(double) + 63) / 64 * 64;
    double *p = aligned_alloc(64, bytes);
    if (!p) {
        gp_error_set(err, GP_ERR_NOMEM, "nd run: out of memory for %ld values", n);
        return NULL;
    }
    memset(p, 0, bytes);
    return p;
}

/* Richardson extrapolation in time (docs/NDIM.md §13): the 2h run beside the h run, and the
 * combination (4 p_h - p_2h) / 3 of which each frame is made. Both runs are second order in
 * h with an error expansion in h^2, so everything linear in the density (mass, marginals,
 * the first and second raw moments) is fourth order; the normalised moments and the
 * reliability follow from them. */
typedef struct coarse {
    gp_nd_problem pb; /* pb with the step 2h */
    stepper s;
    double *q;        /* the combination (frames without a kept density; else the frame's) */
} coarse;

static gp_status coarse_make(coarse *c, const gp_nd_problem *pb, int buffer, gp_error *err) {
    memset(c, 0, sizeof *c);
    if (!pb->extrapolate)
        return GP_OK;
    if (pb->extrapolate != GP_ND_EXTRAPOLATE_RICHARDSON)
        return gp_error_set(err, GP_ERR_INVALID, "nd run: unknown extrapolation %d",
                            pb->extrapolate);
    c->pb = *pb;
    c->pb.h = 2.0 * pb->h;
    c->pb.extrapolate = GP_ND_EXTRAPOLATE_NONE;
    gp_status st = stepper_plan(&c->s, &pb->grid, &c->pb, err);
    if (st == GP_OK && buffer && !pb->keep_density && !(c->q = gp_nd_alloc(&pb->grid, err)))
        st = GP_ERR_NOMEM;
    return st;
}

static void coarse_free(coarse *c) {
    if (c->pb.h > 0)
        stepper_free(&c->s);
    gp_nd_free(c->q);
    memset(c, 0, sizeof *c);
}

/* Frame f from the density p, or with Richardson extrapolation (p2 the 2h run's) from the
 * combination, by the same code as any frame. Elementwise: the same bits for any thread
 * count. */
static gp_status output_frame(const gp_nd_problem *pb, coarse *c, const double *p,
                              const double *p2, gp_nd_result *r, gp_nd_frame *f, gp_error *err) {
    if (!p2)
        return fill_frame(pb, p, r, f, err);
    double *q = f->density ? f->density : c->q;
    const long n = pb->grid.size;
#pragma omp parallel for schedule(static) num_threads(threads_of(pb->threads))
    for (long i = 0; i < n; i++)
        q[i] = (4.0 * p[i] - p2[i]) / 3.0;
    return fill_frame(pb, q, r, f, err);
}

gp_status gp_nd_run(const gp_nd_problem *pb, const gp_run_control *rc, gp_nd_result *r,
                    gp_error *err) {
    memset(r, 0, sizeof *r);
    if (!pb || pb->n_times < 1 || !pb->times || !(pb->h > 0))
        return gp_error_set(err, GP_ERR_INVALID, "nd run: no output times or step");
    const gp_nd_grid *g = &pb->grid;
    long total = 0;
    gp_status st = GP_OK;
    for (int k = 0; k < pb->n_times && st == GP_OK; k++)
        st = output_steps(pb, k, &total, err);
    if (st != GP_OK)
        return st;
    if ((st = init_result(pb, r, err)) != GP_OK)
        return st;
    double t_start = omp_get_wtime();
    stepper s;
    coarse c;
    memset(&c, 0, sizeof c);
    double *p = NULL;
    gp_nd_rate_window win;
    memset(&win, 0, sizeof win);
    if ((st = stepper_plan(&s, g, pb, err)) != GP_OK)
        goto fail;
    if ((st = coarse_make(&c, pb, 1, err)) != GP_OK)
        goto fail;
    if (!(p = alloc_values(gp_nd_state_values(pb), err))) {
        st = GP_ERR_NOMEM;
        goto fail;
    }
    double *p2 = pb->extrapolate ? p + g->size : NULL; /* the 2h run's density */
    long step = 0;
    int done = 0;
    const gp_nd_snapshot *resume = rc ? rc->resume : NULL;
    if (resume) {
        if ((st = take_snapshot(resume, r, p, gp_nd_state_values(pb), g, err)) != GP_OK)
            goto fail;
        step = resume->step;
        done = resume->frames_done;
    } else if (pb->start_density) {
        memcpy(p, pb->start_density, (size_t)g->size * sizeof *p);
    } else if ((st = gp_nd_gaussian(g, pb->mean0, pb->cov0, p, pb->threads, err)) != GP_OK) {
        goto fail;
    }
    if (p2 && !resume)
        memcpy(p2, pb->start_density_2h ? pb->start_density_2h : p, (size_t)g->size * sizeof *p);
    long last_ck = step, first_step = step;
    gp_nd_rate_window *wp = NULL;
    if (pb->n_meshes > 0 && pb->rate_window > 0) {
        if ((st = gp_nd_rate_window_init(&win, r, err)) != GP_OK)
            goto fail;
        wp = &win;
        r->rate_window = (double)window_steps(pb) * pb->h;
    }
    for (int k = done; k < pb->n_times; k++) {
        long target = 0;
        output_steps(pb, k, &target, err);
        long ws = wp ? window_start(pb, k, target, first_step) : target;
        if (wp) {
            gp_nd_rate_window_reset(wp);
            if (step == ws && ws < target &&
                (st = gp_nd_rate_window_add(wp, g, p, gp_nd_trapezoid_weight(0, target - ws),
                                            pb->threads, err)) != GP_OK)
                goto fail;
        }
        while (step < target) {
            long next = (step / GP_ND_RUN_STRETCH + 1) * GP_ND_RUN_STRETCH;
            if (next > target)
                next = target;
            if ((st = run_window(&s, pb, p, step, next, ws, target, wp, err)) != GP_OK)
                goto fail;
            if (p2 && (st = stepper_run(&c.s, &c.pb, p2, step / 2, (next - step) / 2, err)) !=
                          GP_OK) /* step and next are even: multiples of 16 or outputs */
                goto fail;
            step = next;
            double mass, mass2 = 0;
            if ((st = gp_nd_moments(g, p, &mass, NULL, NULL, pb->threads, err)) != GP_OK ||
                (p2 && (st = gp_nd_moments(g, p2, &mass2, NULL, NULL, pb->threads, err)) != GP_OK))
                goto fail;
            if (p2)
                mass = (4.0 * mass - mass2) / 3.0;
            if (!isfinite(mass)) {
                st = gp_error_set(err, GP_ERR_NUMERIC, "nd run: the density is not finite at "
                                  "step %ld (t = %.9g)", step, pb->t0 + step * pb->h);
                goto fail;
            }
            if ((st = gp_nd_result_push_history(r, pb->t0 + step * pb->h, mass, err)) != GP_OK)
                goto fail;
            if (step == target) { /* the frame first, so that a checkpoint here holds it */
                r->frames[k].t = pb->times[k];
                if ((st = output_frame(pb, &c, p, p2, r, &r->frames[k], err)) != GP_OK)
                    goto fail;
                if (ws < target && (st = gp_nd_rate_window_rates(wp, r, &r->frames[k], err)) !=
                                       GP_OK)
                    goto fail;
                done = k + 1;
            }
            int stop = gp_run_report(rc, step, total, pb->t0 + step * pb->h, mass);
            int last = step == total;
            /* a periodic checkpoint waits for the end of a window (a resume cuts it) */
            int in_window = ws < step && step < target;
            if (rc && rc->checkpoint && !last &&
                (stop || (!in_window && rc->checkpoint_every > 0 &&
                          step - last_ck >= rc->checkpoint_every))) {
                gp_nd_snapshot snap = {step, done, p, r};
                if ((st = rc->checkpoint(rc->checkpoint_ctx, &snap, err)) != GP_OK)
                    goto fail;
                last_ck = step;
            }
            if (stop && !last) {
                st = gp_error_set(err, GP_ERR_INTERRUPTED, "nd run: stopped at step %ld of %ld",
                                  step, total);
                goto fail;
            }
        }
        if (done == k) { /* an output at the start (or at a resumed step) */
            r->frames[k].t = pb->times[k];
            if ((st = output_frame(pb, &c, p, p2, r, &r->frames[k], err)) != GP_OK)
                goto fail;
            done = k + 1;
        }
    }
    r->wall_seconds = omp_get_wtime() - t_start;
    gp_nd_rate_window_free(&win);
    free(p);
    stepper_free(&s);
    coarse_free(&c);
    return GP_OK;
fail:
    gp_nd_rate_window_free(&win);
    free(p);
    stepper_free(&s);
    coarse_free(&c);
    gp_nd_result_free(r);
    return st;
}

gp_status gp_nd_run_estimate(const gp_nd_problem *pb, gp_nd_estimate *e, gp_error *err) {
    memset(e, 0, sizeof *e);
    if (!pb || pb->n_times < 1 || !pb->times)
        return gp_error_set(err, GP_ERR_INVALID, "nd estimate: no output times");
    const gp_nd_grid *g = &pb->grid;
    stepper s;
    gp_status st = stepper_plan(&s, g, pb, err);
    if (st != GP_OK)
        return st;
    e->passes_per_step = s.per_step;
    stepper_free(&s);
    coarse c;
    if ((st = coarse_make(&c, pb, 0, err)) != GP_OK) /* plans the 2h step only */
        return st;
    int per_step_2h = c.s.per_step;
    coarse_free(&c);
    for (int k = 0; k < pb->n_times && st == GP_OK; k++)
        st = output_steps(pb, k, &e->steps, err);
    if (st != GP_OK)
        return st;
    int nmax = 0, d = g->d;
    double m1 = 0, m2 = 0;
    for (int a = 0; a < d; a++) {
        nmax = g->n[a] > nmax ? g->n[a] : nmax;
        m1 += g->n[a];
        for (int b = a + 1; b < d; b++)
            m2 += (double)g->n[a] * g->n[b];
    }
    e->nodes = g->size;
    e->density_bytes = 8.0 * (double)g->size *
                       (pb->extrapolate ? (pb->keep_density ? 2.0 : 3.0) : 1.0);
    e->buffer_bytes = threads_of(pb->threads) * 3.0 * 32 * (nmax + 12) * 8.0;
    double per_frame = 8.0 * (1 + d + d * d + m1 + m2) +
                       (pb->keep_density ? 8.0 * (double)g->size : 0.0);
    e->frames_bytes = per_frame * pb->n_times;
    e->bytes = e->density_bytes + e->buffer_bytes + e->frames_bytes;
    e->node_passes = (double)g->size * ((double)e->passes_per_step * (double)e->steps +
                                        (double)per_step_2h * (double)(e->steps / 2));
    return GP_OK;
}

gp_status gp_nd_measure_pass_cost(const gp_nd_problem *pb, double *seconds, gp_error *err) {
    const gp_nd_grid *g0 = &pb->grid;
    int d = g0->d, n[GP_ND_MAX_DIM];
    int side = (int)floor(pow(2e5, 1.0 / d));
    if (side < 8)
        side = 8;
    for (int a = 0; a < d; a++)
        n[a] = g0->n[a] < side ? g0->n[a] : side;
    gp_nd_grid g;
    gp_status st = gp_nd_grid_init(&g, d, g0->lo, g0->hi, n, err);
    if (st != GP_OK)
        return st;
    stepper s;
    if ((st = stepper_plan(&s, &g, pb, err)) != GP_OK)
        return st;
    double *p = gp_nd_alloc(&g, err);
    if (!p) {
        stepper_free(&s);
        return GP_ERR_NOMEM;
    }
    st = gp_nd_gaussian(&g, pb->mean0, pb->cov0, p, pb->threads, err);
    const long steps = 4;
    double w0 = omp_get_wtime();
    if (st == GP_OK)
        st = stepper_run(&s, pb, p, 0, steps, err);
    double w = omp_get_wtime() - w0;
    if (st == GP_OK)
        *seconds = w / ((double)g.size * (double)(s.per_step * steps));
    gp_nd_free(p);
    stepper_free(&s);
    return st;
}
