/* The basin map on a 2-D slice of a d-dimensional state (det_nd.h, gp_det_nd_basin): the
 * d-dimensional twin of basin.c (cell-to-cell classification by direct integration, Nusse
 * & Yorke), with the flow of det_nd.h and distances over all d coordinates. */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/det_nd.h"
#include "det/det_impl.h"

#define MAXD GP_LYAP_MAX_DIM

enum { OUT_SETTLED = 0, OUT_UNSETTLED, OUT_ESCAPED, OUT_FAILED };

typedef struct {
    int outcome, period, periods;
    double cycle[GP_DET_MAX_ORDER][MAXD]; /* settled: the last p stroboscopic states */
} nd_result;

static double dist(const double *a, const double *b, int d) {
    double s = 0.0;
    for (int i = 0; i < d; i++)
        s += (a[i] - b[i]) * (a[i] - b[i]);
    return sqrt(s);
}

static void follow(const gp_det_nd *m, const gp_basin_opts *o, const double *y0, double *buf,
                   nd_result *r) {
    const int d = m->d;
    gp_var_state s;
    gp_det_nd_state_init(m, &s, y0, 0);
    long nbuf = 0;
    r->period = 0;
    for (int k = 1; k <= o->max_periods; k++) {
        r->periods = k;
        gp_error e;
        if (gp_det_nd_flow(m, &o->flow, o->t0 + (k - 1) * m->period, o->t0 + k * m->period, &s,
                           NULL, &e) != GP_OK) {
            r->outcome = OUT_FAILED;
            return;
        }
        for (int i = 0; i < d; i++)
            if (!isfinite(s.y[i]) || (o->escape > 0 && fabs(s.y[i]) > o->escape)) {
                r->outcome = OUT_ESCAPED;
                return;
            }
        if (k < o->transient)
            continue;
        memcpy(buf + nbuf * d, s.y, sizeof(double) * (size_t)d);
        nbuf++;
        for (int p = 1; p <= o->max_order && nbuf >= 2L * p; p++) {
            int ok = 1;
            for (int j = 0; j < p && ok; j++)
                ok = dist(buf + (nbuf - 1 - j) * d, buf + (nbuf - 1 - j - p) * d, d) < o->tol;
            if (ok) {
                r->period = p;
                for (int j = 0; j < p; j++)
                    memcpy(r->cycle[j], buf + (nbuf - p + j) * d, sizeof(double) * (size_t)d);
                r->outcome = OUT_SETTLED;
                return;
            }
        }
    }
    r->outcome = OUT_UNSETTLED;
}

static int same_orbit(const double (*a)[MAXD], const double (*b)[MAXD], int p, int d,
                      double tol) {
    for (int j = 0; j < p; j++) {
        int all = 1;
        for (int i = 0; i < p && all; i++)
            all = dist(a[i], b[(i + j) % p], d) <= tol;
        if (all)
            return 1;
    }
    return 0;
}

gp_status gp_det_nd_basin(const gp_det_nd *m, const gp_basin_opts *o, int ax, int av,
                          const double *base, const gp_progress *p, gp_basin *b,
                          gp_error *err) {
    if (!m || !o || !b || !base)
        return gp_error_set(err, GP_ERR_INVALID, "basin: missing model, options or result");
    memset(b, 0, sizeof *b);
    const int d = m->d;
    if (ax < 0 || av < 0 || ax >= d || av >= d || ax == av)
        return gp_error_set(err, GP_ERR_INVALID, "basin: two different axes of the %d "
                            "coordinates (got %d, %d)", d, ax, av);
    if (o->nx < 1 || o->nv < 1 || (double)o->nx * o->nv > 1e9 || !(o->x_lo < o->x_hi) ||
        !(o->v_lo < o->v_hi) || o->max_order < 1 || o->max_order > GP_DET_MAX_ORDER ||
        o->transient < 0 || o->max_periods < o->transient + 2 || !(o->tol > 0))
        return gp_error_set(err, GP_ERR_INVALID, "basin: bad options (cells, box, periods or "
                            "tolerance)");
    const long n = (long)o->nx * o->nv, nbuf = (long)o->max_periods - o->transient + 1;
    gp_status ast = gp_basin_alloc_cells(b, o, m->period, err);
    if (ast != GP_OK)
        return ast;
    b->dim = d;
    nd_result *res = calloc((size_t)n, sizeof *res);
    if (!res) {
        gp_basin_free(b);
        return gp_error_set(err, GP_ERR_NOMEM, "basin: no memory for %ld start states", n);
    }
    int stop = 0, nomem = 0;
    long done = 0;
    const int nt = o->threads > 0 ? o->threads : omp_get_max_threads();
#pragma omp parallel num_threads(nt)
    {
        double *buf = malloc((size_t)nbuf * d * sizeof *buf);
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
            double y0[MAXD];
            memcpy(y0, base, sizeof(double) * (size_t)d);
            y0[ax] = b->x[i % o->nx];
            y0[av] = b->v[i / o->nx];
            follow(m, o, y0, buf, &res[i]);
#pragma omp critical(gp_basin_nd_progress)
            {
                done++;
                if (gp_progress_report(p, done, n, o->t0 + res[i].periods * m->period, NAN)) {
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
    const double match = o->match_tol > 0 ? o->match_tol : fmax(1e-3, 100.0 * o->tol);
    int cap = 0;
    long total = 0;
    /* representative cycles, in the attractors' order */
    double (*cycles)[GP_DET_MAX_ORDER][MAXD] = NULL;
    for (long i = 0; i < n; i++) {
        const nd_result *r = &res[i];
        total += r->periods;
        if (r->outcome != OUT_SETTLED) {
            b->unsettled += r->outcome == OUT_UNSETTLED;
            b->escaped += r->outcome == OUT_ESCAPED;
            if (r->outcome == OUT_FAILED && b->failed++ == 0)
                snprintf(b->failure, sizeof b->failure, "the integration from start state %ld "
                         "failed", i);
            continue;
        }
        int id = 0;
        for (int a = 0; a < b->n_attractors && !id; a++)
            if (b->attractors[a].period == r->period &&
                same_orbit((const double(*)[MAXD])cycles[a], (const double(*)[MAXD])r->cycle,
                           r->period, d, match))
                id = a + 1;
        if (!id) {
            if (b->n_attractors == cap) {
                const int ncap = cap ? 2 * cap : 8;
                gp_attractor *na = realloc(b->attractors, (size_t)ncap * sizeof *na);
                if (na)
                    b->attractors = na;
                void *nc = na ? realloc(cycles, (size_t)ncap * sizeof *cycles) : NULL;
                if (!na || !nc) {
                    free(cycles);
                    free(res);
                    gp_basin_free(b);
                    return gp_error_set(err, GP_ERR_NOMEM, "basin: no memory for attractors");
                }
                cycles = nc;
                cap = ncap;
            }
            id = ++b->n_attractors;
            gp_attractor *at = &b->attractors[id - 1];
            memset(at, 0, sizeof *at);
            at->id = id;
            at->period = r->period;
            int first = 0; /* the least coordinate ax of the cycle first */
            for (int j = 1; j < r->period; j++)
                if (r->cycle[j][ax] < r->cycle[first][ax] ||
                    (r->cycle[j][ax] == r->cycle[first][ax] && r->cycle[j][av] < r->cycle[first][av]))
                    first = j;
            for (int j = 0; j < r->period; j++) {
                const double *y = r->cycle[(first + j) % r->period];
                memcpy(cycles[id - 1][j], y, sizeof(double) * MAXD);
                at->cycle[j].x = y[ax];
                at->cycle[j].v = y[av];
                at->cycle[j].stuck = GP_FREE;
            }
            at->point = at->cycle[0];
        }
        b->attractors[id - 1].count++;
        b->map[i] = id;
    }
    free(res);
    b->point_nd = malloc((size_t)(b->n_attractors > 0 ? b->n_attractors : 1) * d *
                         sizeof *b->point_nd);
    if (!b->point_nd) {
        free(cycles);
        gp_basin_free(b);
        return gp_error_set(err, GP_ERR_NOMEM, "basin: no memory for attractors");
    }
    for (int a = 0; a < b->n_attractors; a++) {
        memcpy(b->point_nd + (size_t)a * d, cycles[a][0], sizeof(double) * (size_t)d);
        b->attractors[a].fraction = (double)b->attractors[a].count / (double)n;
    }
    free(cycles);
    b->mean_periods = (double)total / (double)n;
    return GP_OK;
}
