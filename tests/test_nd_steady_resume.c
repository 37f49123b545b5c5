/* Checkpoints and resume of the d-dimensional periodic steady-state solve
 * (gp_nd_steady_resumable, gearpi/nd_steady.h) on the linear oscillator x'' + 0.2 x' + x = xi
 * (D = 0.144, d = 2, 48 x 48 nodes over +-7 sd, h = T/32) from an off-centre start:
 *  - a solve stopped by its checkpoint callback (GP_ERR_INTERRUPTED) after 5 periods of the
 *    acceleration and resumed from the state with its history gives the bits of the solve
 *    never stopped (density, periods, residual);
 *  - resumed without the history (history_bytes 0: the acceleration starts afresh from the
 *    iterate) it reaches the same stop rule, and its density is the uninterrupted one within
 *    the fixed point's error bound, 2 tol / (1 - |lambda_2|) for each of the two
 *    (|lambda_2| = e^{-c T / 2}, the oscillator's decay over a period), so 4 tol / (1 -
 *    |lambda_2|) between them;
 *  - the fall-back (anderson_max 3, so that stepping takes over) stopped during its stepping
 *    and resumed gives the bits of the solve never stopped;
 *  - every = 3 calls the checkpoint at periods 3, 6, 9, ... only; a state of another grid is
 *    refused.
 * About 1 s of CPU. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/nd_steady.h"
#include "testutil.h"

#define PI_ 3.141592653589793238462643383279
#define C_DAMP 0.2

/* A deep copy of the state at a chosen checkpoint, then a stop. */
typedef struct {
    long stop_at;     /* stop at the first checkpoint with applications >= this */
    long calls;
    long seen[64];    /* applications of every checkpoint */
    gp_nd_steady_state kept;
} catcher;

static double *copy(const double *a, size_t n) {
    if (!a)
        return NULL;
    double *b = malloc(n * sizeof *b);
    CHECK(b != NULL);
    memcpy(b, a, n * sizeof *b);
    return b;
}

static gp_status catch_state(void *ctx, const gp_nd_steady_state *s, gp_error *err) {
    catcher *c = ctx;
    if (c->calls < 64)
        c->seen[c->calls] = s->applications;
    c->calls++;
    if (s->applications < c->stop_at)
        return GP_OK;
    gp_nd_steady_state *k = &c->kept;
    *k = *s;
    size_t n = (size_t)s->n, nm = n * (size_t)s->m;
    k->x = copy(s->x, n);
    k->fp = copy(s->fp, n);
    k->gp = copy(s->gp, n);
    k->Q = s->m > 0 ? copy(s->Q, nm) : NULL;
    k->dG = s->m > 0 ? copy(s->dG, nm) : NULL;
    k->R = s->m > 0 ? copy(s->R, (size_t)s->depth * (size_t)s->depth) : NULL;
    return gp_error_set(err, GP_ERR_INTERRUPTED, "stopped at period %ld", s->applications);
}

static void setup(gp_nd_problem *pb) {
    const double c = C_DAMP, k = 1.0, D = 0.144, s = 0.6, T = 2 * PI_;
    memset(pb, 0, sizeof *pb);
    gp_error err;
    CHECK(gp_nd_linear_dof(&pb->model, 1, &c, &k, (double[]){0.0}, &D, &err) == GP_OK);
    double lo[2] = {-7 * s, -7 * s}, hi[2] = {7 * s, 7 * s};
    int n[2] = {48, 48};
    CHECK(gp_nd_grid_init(&pb->grid, 2, lo, hi, n, &err) == GP_OK);
    pb->mean0[0] = 0.8;
    pb->mean0[1] = -0.3;
    pb->cov0[0] = 0.1;
    pb->cov0[3] = 0.2;
    pb->h = T / 32;
    pb->threads = 1;
}

static double *start(const gp_nd_problem *pb) {
    gp_error err;
    double *p = gp_nd_alloc(&pb->grid, &err);
    CHECK(p != NULL);
    CHECK(gp_nd_gaussian(&pb->grid, pb->mean0, pb->cov0, p, 0, &err) == GP_OK);
    return p;
}

static double l1(const gp_nd_problem *pb, const double *a, const double *b) {
    double s = 0, cell = gp_nd_cell_volume(&pb->grid);
    for (long i = 0; i < pb->grid.size; i++)
        s += fabs(a[i] - b[i]) * cell;
    return s;
}

/* the solve stopped at period stop_at and resumed (with the history unless drop) against the
 * solve never stopped (ref, info ref_info) */
static void stop_and_resume(const gp_nd_problem *pb, const gp_steady_opts *o, int depth,
                            long stop_at, int drop, const double *ref,
                            const gp_nd_steady_info *ref_info, const char *what) {
    const double T = 2 * PI_;
    gp_error err;
    catcher c;
    memset(&c, 0, sizeof c);
    c.stop_at = stop_at;
    gp_nd_steady_control ctl = {catch_state, &c, 1, drop ? 0.0 : -1.0, NULL};
    double *p = start(pb);
    gp_nd_steady_info si;
    CHECK(gp_nd_steady_resumable(pb, T, o, depth, &ctl, p, &si, &err) == GP_ERR_INTERRUPTED);
    CHECK(c.kept.applications == stop_at);
    CHECK(drop ? !c.kept.have_prev && !c.kept.Q : c.kept.stage == 2 || c.kept.have_prev);
    /* resumed, from the start density as the caller has it */
    gp_nd_free(p);
    p = start(pb);
    gp_nd_steady_control again = {NULL, NULL, 1, 0.0, &c.kept};
    CHECK(gp_nd_steady_resumable(pb, T, o, depth, &again, p, &si, &err) == GP_OK);
    double dist = l1(pb, p, ref);
    printf("%s: stopped at period %ld (stage %d, %d differences kept), resumed: %ld periods "
           "(%ld stepped), residual %.3g; uninterrupted %ld periods, residual %.3g; L1 %.3g\n",
           what, stop_at, c.kept.stage, c.kept.m, si.applications, si.stepped_periods,
           si.residual, ref_info->applications, ref_info->residual, dist);
    CHECK(si.resumed && si.resumed_at == stop_at);
    CHECK(si.converged && si.residual <= o->tol);
    if (!drop) {
        CHECK(si.applications == ref_info->applications);
        CHECK(si.stepped_periods == ref_info->stepped_periods);
        CHECK(si.residual == ref_info->residual);
        CHECK(si.fell_back == ref_info->fell_back && si.accelerated == ref_info->accelerated);
        CHECK(memcmp(p, ref, (size_t)pb->grid.size * sizeof *p) == 0);
        CHECK(strcmp(si.message, ref_info->message) == 0);
    } else {
        double lambda2 = exp(-0.5 * C_DAMP * T);
        CHECK(dist <= 4.0 * o->tol / (1.0 - lambda2));
    }
    gp_nd_steady_state_free(&c.kept);
    gp_nd_free(p);
}

int main(void) {
    const double T = 2 * PI_;
    gp_nd_problem pb;
    setup(&pb);
    gp_error err;
    gp_steady_opts o;
    gp_steady_opts_default(&o);
    /* the acceleration */
    double *ref = start(&pb);
    gp_nd_steady_info ri;
    CHECK(gp_nd_steady(&pb, T, &o, 30, ref, &ri, &err) == GP_OK);
    CHECK(ri.converged && ri.accelerated && ri.applications > 6);
    stop_and_resume(&pb, &o, 30, 5, 0, ref, &ri, "acceleration, history kept");
    stop_and_resume(&pb, &o, 30, 5, 1, ref, &ri, "acceleration, history dropped");
    /* every = 3 */
    catcher c;
    memset(&c, 0, sizeof c);
    c.stop_at = 1000000;
    gp_nd_steady_control ctl = {catch_state, &c, 3, 0.0, NULL};
    double *p = start(&pb);
    gp_nd_steady_info si;
    CHECK(gp_nd_steady_resumable(&pb, T, &o, 30, &ctl, p, &si, &err) == GP_OK);
    CHECK(memcmp(p, ref, (size_t)pb.grid.size * sizeof *p) == 0);
    CHECK(c.calls >= 1 && c.calls == (ri.applications - 1) / 3);
    for (long k = 0; k < c.calls && k < 64; k++)
        CHECK(c.seen[k] == 3 * (k + 1));
    gp_nd_free(p);
    gp_nd_free(ref);
    /* the fall-back's stepping */
    gp_steady_opts of = o;
    of.anderson_max = 3;
    ref = start(&pb);
    CHECK(gp_nd_steady(&pb, T, &of, 30, ref, &ri, &err) == GP_OK);
    CHECK(ri.fell_back && ri.converged && ri.stepped_periods > 10);
    stop_and_resume(&pb, &of, 30, 9, 0, ref, &ri, "fall-back");
    /* a state of another grid */
    gp_nd_steady_state bad;
    memset(&bad, 0, sizeof bad);
    bad.stage = 1;
    bad.n = pb.grid.size - 1;
    bad.x = ref;
    gp_nd_steady_control bc = {NULL, NULL, 1, 0.0, &bad};
    p = start(&pb);
    CHECK(gp_nd_steady_resumable(&pb, T, &o, 30, &bc, p, &si, &err) == GP_ERR_INVALID);
    gp_nd_free(p);
    gp_nd_free(ref);
    return gp_test_finish("test_nd_steady_resume");
}
