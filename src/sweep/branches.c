/* Deterministic branches of a sweep (sweep.h, gp_sweep_det_row): natural-parameter
 * continuation of the periodic attractors by integration. At the first value of a
 * direction the attractors are found by a basin map over the case's box (det.h); at each
 * next value every branch is integrated from the stroboscopic state it had at the previous
 * value (a transient, then returns are looked for), so a branch stays on its solution until
 * that solution disappears, and then jumps: the jump-up/jump-down hysteresis of
 * frequency-response curves (Kahraman & Singh, J. Sound Vib. 142 (1990) 49-75, and
 * Blankenship & Kahraman, J. Sound Vib. 185 (1995) 743-765, swept Omega the same way).
 * A branch that lands on the attractor of another branch ends there (merged). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/sweep.h"
#include "sweep/sweep_impl.h"

#define SAMPLES_PER_PERIOD 64
#define ESCAPE 1e3

const char *const gp_sweep_det_names[GP_SWEEP_DET_COUNT] = {
    "status", "period", "x", "v", "x_min", "x_max", "x_mean", "x_rms", "load_rms", "merged",
    "cycle_x0", "cycle_x1", "cycle_x2", "cycle_x3", "cycle_x4", "cycle_x5", "cycle_x6",
    "cycle_x7", "cycle_v0", "cycle_v1", "cycle_v2", "cycle_v3", "cycle_v4", "cycle_v5",
    "cycle_v6", "cycle_v7"};

static void flow_opts(gp_flow_opts *o) {
    gp_flow_opts_default(o);
    o->rtol = 1e-9;
    o->atol = 1e-11;
}

static double match_tol(const gp_sweep_spec *s) {
    double t = 100.0 * s->det_tol;
    return t > 1e-3 ? t : 1e-3;
}

/* x range, mean, RMS and load RMS over `periods` periods of the trajectory from s at t = 0. */
static gp_status describe(const gp_model *m, const gp_flow_opts *o, gp_state s, int periods,
                          double *rec, gp_error *err) {
    double T = gp_model_period(m);
    long n = (long)periods * SAMPLES_PER_PERIOD + 1;
    double *t = malloc((size_t)n * sizeof *t);
    gp_state *x = malloc((size_t)n * sizeof *x);
    if (!t || !x) {
        free(t);
        free(x);
        return gp_error_set(err, GP_ERR_NOMEM, "sweep: out of memory");
    }
    gp_status st = gp_det_trajectory(m, o, 0.0, periods * T, s, n, t, x, err);
    if (st == GP_OK) {
        double lo = INFINITY, hi = -INFINITY, sx = 0, sxx = 0, sl = 0, sll = 0;
        for (long i = 0; i < n - 1; i++) { /* the last sample repeats the first */
            double xi = x[i].x, li = gp_sweep_mesh_force(m, t[i], xi);
            lo = xi < lo ? xi : lo;
            hi = xi > hi ? xi : hi;
            sx += xi;
            sxx += xi * xi;
            sl += li;
            sll += li * li;
        }
        double k = (double)(n - 1), mean = sx / k, ml = sl / k;
        rec[GP_SWEEP_DET_X_MIN] = lo;
        rec[GP_SWEEP_DET_X_MAX] = hi;
        rec[GP_SWEEP_DET_X_MEAN] = mean;
        rec[GP_SWEEP_DET_X_RMS] = sqrt(fmax(sxx / k - mean * mean, 0.0));
        rec[GP_SWEEP_DET_LOAD_RMS] = sqrt(fmax(sll / k - ml * ml, 0.0)); /* NaN for rattle */
    }
    free(t);
    free(x);
    return st;
}

/* Fill a record from a periodic cycle (states in time order, any start). */
static gp_status record_cycle(const gp_model *m, const gp_flow_opts *o, const gp_state *cyc,
                              int p, double *rec, gp_error *err) {
    int first = 0;
    for (int i = 1; i < p; i++)
        if (cyc[i].x < cyc[first].x)
            first = i;
    rec[GP_SWEEP_DET_STATUS] = 1;
    rec[GP_SWEEP_DET_PERIOD] = p;
    for (int i = 0; i < GP_DET_MAX_ORDER; i++) {
        const gp_state *c = i < p ? &cyc[(first + i) % p] : NULL;
        rec[GP_SWEEP_DET_CYCLE_X + i] = c ? c->x : 0.0;
        rec[GP_SWEEP_DET_CYCLE_V + i] = c ? c->v : 0.0;
    }
    rec[GP_SWEEP_DET_X] = cyc[first].x;
    rec[GP_SWEEP_DET_V] = cyc[first].v;
    gp_state s = cyc[first];
    s.stuck = GP_FREE;
    return describe(m, o, s, p, rec, err);
}

/* Integrate from s at phase 0 until the stroboscopic states repeat; fill rec. A failure of
 * the flow or an escape gives status -2 (and GP_OK): the branch ends there. */
static gp_status follow(const gp_model *m, const gp_sweep_spec *sp, gp_state s, double *rec,
                        gp_error *err) {
    gp_flow_opts o;
    flow_opts(&o);
    double T = gp_model_period(m);
    gp_error e;
    gp_error_clear(&e);
    rec[GP_SWEEP_DET_X] = s.x;
    rec[GP_SWEEP_DET_V] = s.v;
    for (int k = 0; k < sp->transient; k++) {
        if (gp_model_flow(m, &o, 0.0, T, &s, NULL, &e) != GP_OK || fabs(s.x) > ESCAPE ||
            fabs(s.v) > ESCAPE) {
            rec[GP_SWEEP_DET_STATUS] = -2;
            return GP_OK;
        }
    }
    gp_state *pts = malloc((size_t)sp->max_periods * sizeof *pts);
    if (!pts)
        return gp_error_set(err, GP_ERR_NOMEM, "sweep: out of memory");
    int p = 0;
    long n = 0;
    while (n < sp->max_periods) {
        if (gp_model_flow(m, &o, 0.0, T, &s, NULL, &e) != GP_OK || fabs(s.x) > ESCAPE ||
            fabs(s.v) > ESCAPE) {
            free(pts);
            rec[GP_SWEEP_DET_STATUS] = -2;
            return GP_OK;
        }
        pts[n++] = s;
        if (n >= 2 * GP_DET_MAX_ORDER &&
            (p = gp_det_cycle_period(pts, n, GP_DET_MAX_ORDER, sp->det_tol)) > 0)
            break;
    }
    gp_status st;
    if (p > 0) {
        st = record_cycle(m, &o, pts + n - p, p, rec, err);
    } else { /* unsettled: statistics of the last periods, the last state to go on from */
        rec[GP_SWEEP_DET_STATUS] = -1;
        rec[GP_SWEEP_DET_PERIOD] = 0;
        rec[GP_SWEEP_DET_X] = s.x;
        rec[GP_SWEEP_DET_V] = s.v;
        gp_state f = s;
        f.stuck = GP_FREE;
        (void)describe(m, &o, f, GP_DET_MAX_ORDER, rec, &e); /* a failure leaves zeros */
        st = GP_OK;
    }
    free(pts);
    if (st != GP_OK) { /* the description failed: count as a failed branch */
        rec[GP_SWEEP_DET_STATUS] = -2;
        gp_error_clear(err);
        st = GP_OK;
    }
    return st;
}

/* Does branch record b lie on the attractor of record a (both periodic, same period)? */
static int same_attractor(const double *a, const double *b, double tol) {
    if (a[GP_SWEEP_DET_STATUS] != 1 || b[GP_SWEEP_DET_STATUS] != 1 ||
        a[GP_SWEEP_DET_PERIOD] != b[GP_SWEEP_DET_PERIOD])
        return 0;
    int p = (int)a[GP_SWEEP_DET_PERIOD];
    for (int i = 0; i < p; i++) {
        double dx = a[GP_SWEEP_DET_CYCLE_X + i] - b[GP_SWEEP_DET_X];
        double dv = a[GP_SWEEP_DET_CYCLE_V + i] - b[GP_SWEEP_DET_V];
        if (sqrt(dx * dx + dv * dv) < tol)
            return 1;
    }
    return 0;
}

/* The attractors of a basin map over the case's box, as branch records (at most max). */
static gp_status search(const gp_case *c, const gp_sweep_spec *sp, int threads, double *recs,
                        int max, int *n_found, gp_error *err) {
    gp_basin_opts bo;
    gp_basin_opts_default(&bo);
    bo.nx = sp->search_nx;
    bo.nv = sp->search_nv;
    bo.x_lo = c->grid.x.lo, bo.x_hi = c->grid.x.hi;
    bo.v_lo = c->grid.v.lo, bo.v_hi = c->grid.v.hi;
    bo.t0 = 0.0;
    bo.max_periods = sp->transient + sp->max_periods;
    bo.tol = sp->det_tol;
    bo.threads = threads;
    gp_basin b;
    gp_status st = gp_basin_compute(&c->model, &bo, NULL, &b, err);
    if (st != GP_OK) {
        if (err)
            gp_error_prefix(err, "attractor search");
        return st;
    }
    gp_flow_opts o;
    flow_opts(&o);
    *n_found = 0;
    for (int i = 0; i < b.n_attractors && *n_found < max && st == GP_OK; i++) {
        double *r = recs + (size_t)*n_found * GP_SWEEP_DET_COUNT;
        memset(r, 0, GP_SWEEP_DET_COUNT * sizeof *r);
        r[GP_SWEEP_DET_MERGED] = -1;
        st = record_cycle(&c->model, &o, b.attractors[i].cycle, b.attractors[i].period, r, err);
        (*n_found)++;
    }
    gp_basin_free(&b);
    return st;
}

gp_status gp_sweep_det_row(const gp_sweep_spec *sp, gp_sweep_case_fn point_case, void *ctx,
                           int index2, int direction, int threads, const gp_progress *progress,
                           double *out, gp_error *err) {
    return gp_sweep_det_row_seeded(sp, point_case, ctx, index2, direction, threads, progress,
                                   NULL, 0, out, err);
}

gp_status gp_sweep_det_row_seeded(const gp_sweep_spec *sp, gp_sweep_case_fn point_case,
                                  void *ctx, int index2, int direction, int threads,
                                  const gp_progress *progress, const gp_state *seeds,
                                  int n_seeds, double *out, gp_error *err) {
    const int n1 = sp->n_values[0], B = GP_SWEEP_MAX_BRANCHES, C = GP_SWEEP_DET_COUNT;
    const double tol = match_tol(sp);
    int live[GP_SWEEP_MAX_BRANCHES] = {0}, used = 0;
    gp_state prev[GP_SWEEP_MAX_BRANCHES];
    double found[GP_SWEEP_MAX_BRANCHES * GP_SWEEP_DET_COUNT];
    gp_status st = GP_OK;
    for (int j = 0; j < n1 && st == GP_OK; j++) {
        int i1 = direction > 0 ? j : n1 - 1 - j;
        double *row = out + (size_t)i1 * B * C;
        memset(row, 0, (size_t)B * C * sizeof *row);
        for (int b = 0; b < B; b++)
            row[(size_t)b * C + GP_SWEEP_DET_MERGED] = -1;
        gp_case c;
        st = point_case(ctx, (long)index2 * n1 + i1, &c, err);
        if (st != GP_OK)
            break;
        for (int b = 0; b < used && st == GP_OK; b++) {
            if (!live[b])
                continue;
            double *r = row + (size_t)b * C;
            st = follow(&c.model, sp, prev[b], r, err);
            if (r[GP_SWEEP_DET_STATUS] == -2)
                live[b] = 0;
        }
        int n_found = 0;
        if (st == GP_OK && (j == 0 || sp->search_all))
            st = search(&c, sp, threads, found, B, &n_found, err);
        for (int k = 0; k < n_found && used < B; k++) {
            const double *f = found + (size_t)k * C;
            int known = 0;
            for (int b = 0; b < used && !known; b++)
                known = live[b] && same_attractor(row + (size_t)b * C, f, tol);
            if (known)
                continue;
            memcpy(row + (size_t)used * C, f, (size_t)C * sizeof *f);
            live[used++] = 1;
        }
        /* the seeds at the first value: a branch from each that does not settle on a
           known attractor (a chaotic attractor, which the search cannot find, included) */
        for (int k = 0; j == 0 && st == GP_OK && k < n_seeds && used < B; k++) {
            double *r = row + (size_t)used * C;
            r[GP_SWEEP_DET_MERGED] = -1;
            st = follow(&c.model, sp, seeds[k], r, err);
            int known = r[GP_SWEEP_DET_STATUS] == -2;
            for (int b = 0; b < used && !known; b++)
                known = live[b] && same_attractor(row + (size_t)b * C, r, tol);
            if (known) {
                memset(r, 0, (size_t)C * sizeof *r);
                r[GP_SWEEP_DET_MERGED] = -1;
                continue;
            }
            live[used++] = 1;
        }
        /* a branch on the attractor of an earlier live branch ends there */
        for (int b = 0; b < used; b++) {
            double *r = row + (size_t)b * C;
            if (!live[b])
                continue;
            for (int a = 0; a < b; a++)
                if (live[a] && same_attractor(row + (size_t)a * C, r, tol)) {
                    r[GP_SWEEP_DET_MERGED] = a;
                    live[b] = 0;
                    break;
                }
            prev[b].x = r[GP_SWEEP_DET_X];
            prev[b].v = r[GP_SWEEP_DET_V];
            prev[b].stuck = GP_FREE;
        }
        gp_case_free(&c);
        if (st == GP_OK && gp_progress_report(progress, j + 1, n1, NAN, NAN))
            st = gp_error_set(err, GP_ERR_INTERRUPTED, "deterministic branches: interrupted");
    }
    return st;
}

void gp_sweep_attractors_of(const double *up, const double *down, double match_tol,
                            gp_sweep_attractors *out) {
    memset(out, 0, sizeof *out);
    const double *sides[2] = {up, down};
    for (int s = 0; s < 2; s++) {
        if (!sides[s])
            continue;
        for (int b = 0; b < GP_SWEEP_MAX_BRANCHES && out->n < GP_SWEEP_MAX_ATTRACTORS; b++) {
            const double *r = sides[s] + (size_t)b * GP_SWEEP_DET_COUNT;
            if (r[GP_SWEEP_DET_STATUS] != 1)
                continue;
            int p = (int)r[GP_SWEEP_DET_PERIOD], known = 0;
            if (p < 1 || p > GP_DET_MAX_ORDER)
                continue;
            for (int k = 0; k < out->n && !known; k++) {
                const gp_sweep_attractor *a = &out->a[k];
                if (a->period != p)
                    continue;
                for (int i = 0; i < p && !known; i++)
                    known = hypot(a->cycle[i].x - r[GP_SWEEP_DET_X],
                                  a->cycle[i].v - r[GP_SWEEP_DET_V]) < match_tol;
            }
            if (known)
                continue;
            gp_sweep_attractor *a = &out->a[out->n++];
            a->period = p;
            for (int i = 0; i < p; i++) {
                a->cycle[i].x = r[GP_SWEEP_DET_CYCLE_X + i];
                a->cycle[i].v = r[GP_SWEEP_DET_CYCLE_V + i];
                a->cycle[i].stuck = GP_FREE;
            }
        }
    }
}
