/* Deterministic branches of a sweep of a d-dimensional case (sweep.h, gp_sweep_det_nd_row):
 * the continuation of gp_bifurcation_nd (one branch per direction from a start state, each
 * value's Lyapunov run from the last state of the value before) gives each value's last
 * stroboscopic state and the period test; Newton on the period map from that state
 * (gp_bif_nd_newton_period, the test the diagram uses) makes it the periodic solution
 * itself, the one `gearpi det` reports there, and one cycle from it sampled 64 times a
 * period gives each mesh's range, mean, RMS and mesh-force RMS, in the plane sweep's
 * layout (/det/up, /det/down) with the columns named by the coordinates. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/bifurcation.h"
#include "gearpi/det_nd.h"
#include "gearpi/sweep.h"
#include "sweep/sweep_impl.h"

#define SAMPLES_PER_PERIOD 64
#define B GP_SWEEP_MAX_BRANCHES
#define C GP_SWEEP_DET_COUNT

_Static_assert(GP_SWEEP_DET_ND_MAX_DIM == GP_LYAP_MAX_DIM, "a branch state holds d numbers");
_Static_assert((int)GP_SWEEP_DET_ND_USED <= (int)GP_SWEEP_DET_COUNT, "the plane record's size");

/* The meshes of a state by its names: the displacements come first (x1, x2, ...; x). */
static int n_meshes(int d, const char (*coord)[8]) {
    int n = 0;
    while (n < d && n < 2 && coord[n][0] == 'x')
        n++;
    return n;
}

void gp_sweep_det_nd_names(int d, const char (*coord)[8],
                           char (*names)[GP_SWEEP_DET_NAME_MAX]) {
    for (int k = 0; k < C; k++)
        snprintf(names[k], GP_SWEEP_DET_NAME_MAX, "unused");
    snprintf(names[GP_SWEEP_DET_ND_STATUS], GP_SWEEP_DET_NAME_MAX, "status");
    snprintf(names[GP_SWEEP_DET_ND_PERIOD], GP_SWEEP_DET_NAME_MAX, "period");
    for (int a = 0; a < d && a < GP_SWEEP_DET_ND_MAX_DIM; a++)
        snprintf(names[GP_SWEEP_DET_ND_STATE + a], GP_SWEEP_DET_NAME_MAX, "%.7s", coord[a]);
    static const char *const what[GP_SWEEP_DET_ND_PER_MESH] = {"min", "max", "mean", "rms",
                                                               NULL};
    for (int i = 0; i < n_meshes(d, coord); i++) {
        char(*m)[GP_SWEEP_DET_NAME_MAX] =
            names + GP_SWEEP_DET_ND_MESH + i * GP_SWEEP_DET_ND_PER_MESH;
        for (int q = 0; q < GP_SWEEP_DET_ND_LOAD_RMS; q++)
            snprintf(m[q], GP_SWEEP_DET_NAME_MAX, "%.7s_%s", coord[i], what[q]);
        snprintf(m[GP_SWEEP_DET_ND_LOAD_RMS], GP_SWEEP_DET_NAME_MAX, "load%.6s_rms",
                 coord[i] + 1);
    }
    snprintf(names[GP_SWEEP_DET_ND_MERGED], GP_SWEEP_DET_NAME_MAX, "merged");
    snprintf(names[GP_SWEEP_DET_ND_LAMBDA1], GP_SWEEP_DET_NAME_MAX, "lambda1");
    snprintf(names[GP_SWEEP_DET_ND_MULTIPLIER], GP_SWEEP_DET_NAME_MAX, "multiplier");
}

/* Point i of the row: the sweep's point index2 * n1 + i. */
typedef struct {
    gp_sweep_case_fn fn;
    void *ctx;
    long first;
} row_ctx;

static gp_status row_case(void *vctx, long i, gp_case *c, gp_error *err) {
    const row_ctx *r = vctx;
    return r->fn(r->ctx, r->first + i, c, err);
}

/* The record of one value from the continuation's last state y (period p, exponent l1):
 * Newton's orbit, the cycle's state of least first coordinate, the meshes over one cycle. */
static void describe(const gp_case *c, const gp_det_nd *m, const gp_flow_opts *flow,
                     const double *y, int p, double l1, double *rec) {
    const int d = m->d, N = c->nd.dof;
    double start[GP_LYAP_MAX_DIM], mod = NAN;
    memcpy(start, y, sizeof(double) * (size_t)d);
    int status = p > 0 ? 1 : -1;
    if (p > 0) {
        int pn = gp_bif_nd_newton_period(m, flow, y, 0, start, &mod);
        if (pn > 0)
            p = pn;
        else
            memcpy(start, y, sizeof(double) * (size_t)d), mod = NAN;
    }
    const int periods = p > 0 ? p : GP_DET_MAX_ORDER; /* unsettled: the last 8 periods */
    const long n = (long)periods * SAMPLES_PER_PERIOD;
    double *t = malloc((size_t)n * sizeof *t), *s = malloc((size_t)n * d * sizeof *s);
    gp_error e;
    gp_error_clear(&e);
    if (!t || !s) {
        rec[GP_SWEEP_DET_ND_STATUS] = -2;
        free(t);
        free(s);
        return;
    }
    for (long j = 0; j < n; j++)
        t[j] = m->period * (double)j / SAMPLES_PER_PERIOD;
    if (gp_det_nd_states_at(m, flow, 0.0, start, n, t, s, &e) != GP_OK) {
        rec[GP_SWEEP_DET_ND_STATUS] = -2;
        free(t);
        free(s);
        return;
    }
    int first = 0; /* the stroboscopic state of least first coordinate */
    for (int k = 1; p > 0 && k < p; k++)
        if (s[(size_t)k * SAMPLES_PER_PERIOD * d] < s[(size_t)first * SAMPLES_PER_PERIOD * d])
            first = k;
    rec[GP_SWEEP_DET_ND_STATUS] = status;
    rec[GP_SWEEP_DET_ND_PERIOD] = p > 0 ? p : 0;
    for (int a = 0; a < d; a++)
        rec[GP_SWEEP_DET_ND_STATE + a] = p > 0 ? s[(size_t)first * SAMPLES_PER_PERIOD * d + a]
                                               : y[a];
    rec[GP_SWEEP_DET_ND_LAMBDA1] = l1;
    rec[GP_SWEEP_DET_ND_MULTIPLIER] = mod;
    for (int i = 0; i < 2; i++) {
        double *r = rec + GP_SWEEP_DET_ND_MESH + i * GP_SWEEP_DET_ND_PER_MESH;
        if (i >= N) {
            for (int q = 0; q < GP_SWEEP_DET_ND_PER_MESH; q++)
                r[q] = NAN;
            continue;
        }
        const int ax = i, av = c->nd.ou ? 1 : N + i;
        double lo = INFINITY, hi = -INFINITY, sx = 0, sxx = 0, sl = 0, sll = 0;
        for (long j = 0; j < n; j++) {
            double x = s[(size_t)j * d + ax], v = s[(size_t)j * d + av];
            double f = gp_sweep_nd_mesh_force(c, i, t[j], x, v);
            lo = fmin(lo, x), hi = fmax(hi, x);
            sx += x, sxx += x * x, sl += f, sll += f * f;
        }
        double mean = sx / (double)n, ml = sl / (double)n;
        r[GP_SWEEP_DET_ND_X_MIN] = lo;
        r[GP_SWEEP_DET_ND_X_MAX] = hi;
        r[GP_SWEEP_DET_ND_X_MEAN] = mean;
        r[GP_SWEEP_DET_ND_X_RMS] = sqrt(fmax(sxx / (double)n - mean * mean, 0.0));
        r[GP_SWEEP_DET_ND_LOAD_RMS] = sqrt(fmax(sll / (double)n - ml * ml, 0.0)); /* NaN: none */
    }
    free(t);
    free(s);
}

gp_status gp_sweep_det_nd_row(const gp_sweep_spec *spec, gp_sweep_case_fn point_case, void *ctx,
                              int index2, const double *seed, int threads,
                              const gp_progress *progress, double *up, double *down,
                              char (*coord)[8], int *dim, gp_error *err) {
    if (!spec || !point_case || !seed || !up || !down || spec->n_params < 1)
        return gp_error_set(err, GP_ERR_INVALID, "deterministic branches: no sweep");
    const int n1 = spec->n_values[0];
    gp_sweep_spec one = *spec; /* the row as a one-parameter sweep (its values shared) */
    one.n_params = 1;
    row_ctx rc = {point_case, ctx, (long)index2 * n1};
    gp_bif_opts bo;
    gp_bif_opts_default(&bo);
    bo.lyap.transient = spec->transient;
    bo.lyap.periods = spec->max_periods > 2 * GP_DET_MAX_ORDER ? spec->max_periods
                                                               : 2 * GP_DET_MAX_ORDER;
    bo.points = 2 * GP_DET_MAX_ORDER;
    bo.return_tol = spec->det_tol;
    gp_bifurcation b;
    gp_status st = gp_bifurcation_init(&b, &one, &bo, err);
    if (st != GP_OK)
        return st;
    long n_failed = 0;
    st = gp_bifurcation_nd(&b, &one, row_case, &rc, seed, &bo, threads, progress, &n_failed,
                           err);
    if (st != GP_OK) {
        gp_bifurcation_free(&b);
        return gp_error_prefix(err, "deterministic branches");
    }
    if (n_failed > 0 && err) /* recorded per value (status -2): not an error of the row */
        gp_error_clear(err);
    const int d = b.dim;
    for (int i = 0; i < n1 && st == GP_OK; i++) {
        gp_case c;
        gp_det_nd m;
        if ((st = row_case(&rc, i, &c, err)) != GP_OK)
            break;
        if ((st = gp_case_det_nd(&c, &m, err)) != GP_OK) {
            gp_case_free(&c);
            break;
        }
        if (i == 0) {
            if (coord)
                for (int a = 0; a < GP_SWEEP_DET_ND_MAX_DIM; a++)
                    snprintf(coord[a], 8, "%.7s", a < d ? m.coord[a] : "");
            if (dim)
                *dim = d;
        }
        for (int dir = 0; dir < 2; dir++) {
            double *row = (dir ? down : up) + (size_t)i * B * C;
            memset(row, 0, (size_t)B * C * sizeof *row);
            for (int k = 0; k < B; k++)
                row[(size_t)k * C + GP_SWEEP_DET_ND_MERGED] = -1;
            const long t = ((long)dir * n1 + i) * B;
            if (b.state[t] == GP_BIF_FAILED) {
                row[GP_SWEEP_DET_ND_STATUS] = -2;
                continue;
            }
            if (b.state[t] != GP_BIF_DONE)
                continue;
            const double *last = b.strobe + ((size_t)t * b.points + (size_t)b.points - 1) * d;
            describe(&c, &m, &bo.lyap.flow, last, b.period[t], b.lambda[(size_t)t * d], row);
        }
        gp_case_free(&c);
    }
    gp_bifurcation_free(&b);
    return st;
}
