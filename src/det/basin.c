/* Basins of attraction (MODELS.md §4, source chapter 3, C3c): every start state of a grid
 * over the box (cell centres) is followed stroboscopically, one period T at a time
 * (gp_model_flow), until its sequence of states at t0 + kT settles onto a period-p
 * orbit (gp_det_cycle_period, looked for after a transient) or max_periods pass.
 * The orbits found are then identified serially in grid order, so the numbering and
 * the map do not depend on the number of OpenMP threads: each start state's integration
 * is independent and deterministic. Method: cell-to-cell classification by direct
 * integration, as in Nusse & Yorke, "Dynamics: Numerical Explorations" (basin maps). */
#include "det/det_impl.h"
#include "gearpi/det.h"

#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

enum { OUT_SETTLED = 0, OUT_UNSETTLED, OUT_ESCAPED, OUT_FAILED };

/* What became of one start state. */
typedef struct start_result {
    int outcome;
    int period;                       /* settled: p */
    int periods;                      /* periods integrated */
    gp_state cycle[GP_DET_MAX_ORDER]; /* settled: the last p stroboscopic states, in time order */
} start_result;

void gp_basin_opts_default(gp_basin_opts *o) {
    memset(o, 0, sizeof *o);
    o->nx = GP_BASIN_NX_DEFAULT;
    o->nv = GP_BASIN_NV_DEFAULT;
    o->x_lo = -1.0;
    o->x_hi = 1.0;
    o->v_lo = -1.0;
    o->v_hi = 1.0;
    o->t0 = 0.0;
    o->transient = 50;
    o->max_periods = GP_BASIN_MAX_PERIODS_DEFAULT;
    o->max_order = GP_DET_MAX_ORDER;
    o->tol = GP_BASIN_TOL_DEFAULT;
    o->match_tol = 0.0;
    o->escape = 1e3;
    o->threads = 0;
    gp_flow_opts_default(&o->flow);
    o->flow.rtol = 1e-9;
    o->flow.atol = 1e-11;
}

void gp_basin_free(gp_basin *b) {
    if (!b)
        return;
    free(b->x);
    free(b->v);
    free(b->map);
    free(b->attractors);
    free(b->point_nd);
    memset(b, 0, sizeof *b);
}

static gp_status check_opts(const gp_basin_opts *o, gp_error *err) {
    if (o->nx < 1 || o->nv < 1)
        return gp_error_set(err, GP_ERR_INVALID, "basin: nx and nv must be positive (%d, %d)",
                            o->nx, o->nv);
    if ((double)o->nx * (double)o->nv > 1e9)
        return gp_error_set(err, GP_ERR_INVALID, "basin: %d x %d start states are too many", o->nx,
                            o->nv);
    if (!isfinite(o->x_lo) || !isfinite(o->x_hi) || !(o->x_lo < o->x_hi) || !isfinite(o->v_lo) ||
        !isfinite(o->v_hi) || !(o->v_lo < o->v_hi))
        return gp_error_set(err, GP_ERR_INVALID, "basin: the box [%g, %g] x [%g, %g] is empty",
                            o->x_lo, o->x_hi, o->v_lo, o->v_hi);
    if (!isfinite(o->t0))
        return gp_error_set(err, GP_ERR_INVALID, "basin: start time must be finite");
    if (o->max_order < 1 || o->max_order > GP_DET_MAX_ORDER)
        return gp_error_set(err, GP_ERR_INVALID, "basin: max_order must be in 1..%d (got %d)",
                            GP_DET_MAX_ORDER, o->max_order);
    if (o->transient < 0 || o->max_periods < o->transient + 2)
        return gp_error_set(err, GP_ERR_INVALID,
                            "basin: max_periods (%d) must exceed the transient (%d) by 2 or more",
                            o->max_periods, o->transient);
    if (!(o->tol > 0) || !isfinite(o->tol))
        return gp_error_set(err, GP_ERR_INVALID, "basin: tol must be positive (got %g)", o->tol);
    if (!(o->match_tol >= 0) || !isfinite(o->match_tol) || !(o->escape >= 0))
        return gp_error_set(err, GP_ERR_INVALID, "basin: match_tol and escape must be >= 0");
    if (o->threads < 0)
        return gp_error_set(err, GP_ERR_INVALID, "basin: threads must be >= 0");
    return GP_OK;
}

/* Follow one start state; buf holds room for max_periods - transient + 1 states. */
static void follow(const gp_model *m, const gp_basin_opts *o, double T, gp_state s, gp_state *buf,
                   start_result *r, gp_error *err) {
    const gp_state s0 = s;
    long nbuf = 0;
    double t = o->t0;
    r->period = 0;
    for (int k = 1; k <= o->max_periods; k++) {
        double t1 = o->t0 + (double)k * T;
        r->periods = k;
        if (gp_det_flow(m, &o->flow, t, t1, &s, err) != GP_OK) {
            gp_error_prefix(err, "start state (%.17g, %.17g), period %d", s0.x, s0.v, k);
            r->outcome = OUT_FAILED;
            return;
        }
        t = t1;
        if (!isfinite(s.x) || !isfinite(s.v) ||
            (o->escape > 0 && (fabs(s.x) > o->escape || fabs(s.v) > o->escape))) {
            r->outcome = OUT_ESCAPED;
            return;
        }
        if (k < o->transient)
            continue;
        buf[nbuf++] = s;
        int p = gp_det_cycle_period(buf, nbuf, o->max_order, o->tol);
        if (p) {
            r->period = p;
            memcpy(r->cycle, buf + nbuf - p, (size_t)p * sizeof *buf);
            r->outcome = OUT_SETTLED;
            return;
        }
    }
    r->outcome = OUT_UNSETTLED;
}

/* Same orbit: equal periods and, for some phase shift, every point within tol. */
static int same_orbit(const gp_state *a, const gp_state *b, int p, double tol) {
    for (int j = 0; j < p; j++) {
        int all = 1;
        for (int i = 0; i < p && all; i++)
            all = gp_det_distance(&a[i], &b[(i + j) % p]) <= tol;
        if (all)
            return 1;
    }
    return 0;
}

/* Start a new attractor from a settled cycle, rotated to begin at its least-x point. */
static void new_attractor(gp_attractor *a, int id, const start_result *r) {
    int p = r->period, first = 0;
    for (int i = 1; i < p; i++)
        if (r->cycle[i].x < r->cycle[first].x ||
            (r->cycle[i].x == r->cycle[first].x && r->cycle[i].v < r->cycle[first].v))
            first = i;
    memset(a, 0, sizeof *a);
    a->id = id;
    a->period = p;
    for (int i = 0; i < p; i++)
        a->cycle[i] = r->cycle[(first + i) % p];
    a->point = a->cycle[0];
}

static double centre(double lo, double hi, int n, int i) {
    return lo + ((double)i + 0.5) * (hi - lo) / (double)n;
}

gp_status gp_basin_alloc_cells(gp_basin *b, const gp_basin_opts *o, double period,
                               gp_error *err) {
    const long n = (long)o->nx * o->nv;
    b->nx = o->nx;
    b->nv = o->nv;
    b->t0 = o->t0;
    b->period = period;
    b->x = malloc((size_t)o->nx * sizeof *b->x);
    b->v = malloc((size_t)o->nv * sizeof *b->v);
    b->map = calloc((size_t)n, sizeof *b->map);
    if (!b->x || !b->v || !b->map) {
        gp_basin_free(b);
        return gp_error_set(err, GP_ERR_NOMEM, "basin: no memory for %ld start states", n);
    }
    for (int i = 0; i < o->nx; i++)
        b->x[i] = centre(o->x_lo, o->x_hi, o->nx, i);
    for (int i = 0; i < o->nv; i++)
        b->v[i] = centre(o->v_lo, o->v_hi, o->nv, i);
    return GP_OK;
}

gp_status gp_basin_compute(const gp_model *m, const gp_basin_opts *o, const gp_progress *p,
                           gp_basin *b, gp_error *err) {
    if (!m || !o || !b)
        return gp_error_set(err, GP_ERR_INVALID, "basin: missing model, options or result");
    memset(b, 0, sizeof *b);
    gp_status st = gp_model_validate(m, err);
    if (st != GP_OK)
        return gp_error_prefix(err, "basin");
    if ((st = check_opts(o, err)) != GP_OK)
        return st;
    const double T = gp_model_period(m);
    if (!(T > 0) || !isfinite(T))
        return gp_error_set(err, GP_ERR_INVALID, "basin: the model has no finite period");

    const long n = (long)o->nx * o->nv;
    const long nbuf = (long)o->max_periods - o->transient + 1;
    gp_status ast = gp_basin_alloc_cells(b, o, T, err);
    if (ast != GP_OK)
        return ast;
    start_result *res = calloc((size_t)n, sizeof *res);
    if (!res) {
        gp_basin_free(b);
        return gp_error_set(err, GP_ERR_NOMEM, "basin: no memory for %ld start states", n);
    }

    int stop = 0, nomem = 0;
    long done = 0;
    const int nt = o->threads > 0 ? o->threads : omp_get_max_threads();
#pragma omp parallel num_threads(nt)
    {
        gp_state *buf = malloc((size_t)nbuf * sizeof *buf);
        if (!buf) {
#pragma omp atomic write
            nomem = 1;
        }
#pragma omp for schedule(dynamic, 4)
        for (long i = 0; i < n; i++) {
            int halt;
#pragma omp atomic read
            halt = stop;
            if (halt || !buf)
                continue;
            gp_state s0 = {b->x[i % o->nx], b->v[i / o->nx], GP_FREE};
            follow(m, o, T, s0, buf, &res[i], NULL);
#pragma omp critical(gp_basin_progress)
            {
                done++;
                if (gp_progress_report(p, done, n, o->t0 + res[i].periods * T, NAN)) {
#pragma omp atomic write
                    stop = 1;
                }
            }
        }
        free(buf);
    }
    if (nomem || stop) {
        free(res);
        gp_basin_free(b);
        return nomem ? gp_error_set(err, GP_ERR_NOMEM, "basin: no memory for a work buffer")
                     : gp_error_set(err, GP_ERR_INTERRUPTED,
                                    "basin: interrupted after %ld of %ld start states", done, n);
    }

    /* Identify the orbits in grid order: the same numbering for any thread count. */
    int cap = 0;
    double match = o->match_tol > 0 ? o->match_tol : fmax(1e-3, 100.0 * o->tol);
    long total_periods = 0;
    for (long i = 0; i < n; i++) {
        const start_result *r = &res[i];
        total_periods += r->periods;
        if (r->outcome == OUT_UNSETTLED) {
            b->unsettled++;
            continue;
        }
        if (r->outcome == OUT_ESCAPED) {
            b->escaped++;
            continue;
        }
        if (r->outcome == OUT_FAILED) {
            if (b->failed++ == 0) {
                /* Repeat the first failure serially for its message (deterministic). */
                gp_error e;
                gp_error_clear(&e);
                gp_state s0 = {b->x[i % o->nx], b->v[i / o->nx], GP_FREE};
                gp_state *buf = malloc((size_t)nbuf * sizeof *buf);
                start_result again;
                if (buf) {
                    follow(m, o, T, s0, buf, &again, &e);
                    free(buf);
                }
                memcpy(b->failure, e.message, sizeof b->failure);
            }
            continue;
        }
        int id = 0;
        for (int a = 0; a < b->n_attractors && !id; a++)
            if (b->attractors[a].period == r->period &&
                same_orbit(b->attractors[a].cycle, r->cycle, r->period, match))
                id = a + 1;
        if (!id) {
            if (b->n_attractors == cap) {
                int ncap = cap ? 2 * cap : 8;
                gp_attractor *na = realloc(b->attractors, (size_t)ncap * sizeof *na);
                if (!na) {
                    free(res);
                    gp_basin_free(b);
                    return gp_error_set(err, GP_ERR_NOMEM, "basin: no memory for attractors");
                }
                b->attractors = na;
                cap = ncap;
            }
            id = ++b->n_attractors;
            new_attractor(&b->attractors[id - 1], id, r);
        }
        b->attractors[id - 1].count++;
        b->map[i] = id;
    }
    for (int a = 0; a < b->n_attractors; a++)
        b->attractors[a].fraction = (double)b->attractors[a].count / (double)n;
    b->mean_periods = (double)total_periods / (double)n;
    free(res);
    return GP_OK;
}
