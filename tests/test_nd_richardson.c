/* Richardson extrapolation in time of the d-dimensional engine (gp_nd_problem.extrapolate,
 * docs/NDIM.md §13): the linear oscillator x'' + 2 zeta x' + x = xi (d = 2, a case text of
 * type linear) from an off-centre Gaussian against the exact Gaussian transient (RK4 of the
 * moment equations, tests/nd_exact.h). The plain run's moment errors fall as h^2, the
 * extrapolated ones as h^4 (the ratio over two step sizes); the mass is conserved as well
 * as by the plain run; the same bits on 1 and 2 threads and after a resume from a checkpoint
 * (which holds both densities); an output off 2h is refused; the
 * estimate counts 1.5 times the work. The grid (161 x 161 nodes, 13 nodes per standard
 * deviation) keeps the engine's interpolation error below the h^4 term. About 2 s of CPU. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "gearpi/case.h"
#include "gearpi/case_file.h"
#include "gearpi/nd_h5.h"
#include "gearpi/nd_run.h"
#include "nd_exact.h"
#include "testutil.h"

static const char *osc_text =
    "[model]\ntype = linear\ndof = 1\nC = 0.2\nK = 1\nf = 0\n[noise]\nD = 0.04\n"
    "[initial]\nmean = 0.6, 0\nvar = 0.01, 0.01\n[grid]\nx1 = -1.6, 1.6, 160\n"
    "v1 = -1.6, 1.6, 160\n[time]\ndt = 0.2\nend = 4\noutput = 2, 4\n[pi]\n"
    "density = marginals\n";

static void setup(double h, int richardson, int threads, gp_case *c, gp_nd_problem *pb) {
    char dt[64];
    snprintf(dt, sizeof dt, "time.dt=%.17g", h);
    const char *set[2] = {dt, richardson ? "pi.extrapolate=richardson" : "pi.extrapolate=none"};
    gp_error err;
    gp_status st = gp_case_parse(osc_text, "osc.ini", 2, set, c, &err);
    if (st != GP_OK)
        fprintf(stderr, "%s\n", err.message);
    CHECK(st == GP_OK);
    st = gp_case_nd_pi_setup(c, pb, &err);
    if (st != GP_OK)
        fprintf(stderr, "%s\n", err.message);
    CHECK(st == GP_OK);
    CHECK(pb->extrapolate == (richardson ? GP_ND_EXTRAPOLATE_RICHARDSON : 0));
    pb->threads = threads;
}

/* The largest error of the mean (in sd) and of the covariance (relative to sd_i sd_j) at the
 * last output, and the mass lost by then. */
static void run(double h, int richardson, int threads, double *e_mean, double *e_cov,
                double *mass_lost, gp_nd_result *keep) {
    gp_case c;
    gp_nd_problem pb;
    setup(h, richardson, threads, &c, &pb);
    gp_nd_result r;
    gp_error err;
    gp_status st = gp_nd_run(&pb, NULL, &r, &err);
    if (st != GP_OK)
        fprintf(stderr, "%s\n", err.message);
    CHECK(st == GP_OK);
    const gp_nd_frame *f = &r.frames[r.n_frames - 1];
    double m[NDX], P[NDX * NDX];
    memcpy(m, pb.mean0, 2 * sizeof(double));
    memcpy(P, pb.cov0, 4 * sizeof(double));
    ndx_rk4(2, pb.model.A, pb.model.b, pb.model.B, NULL, m, P, f->t, 40000);
    *e_mean = *e_cov = 0;
    for (int i = 0; i < 2; i++) {
        *e_mean = fmax(*e_mean, fabs(f->mean[i] - m[i]) / sqrt(P[i * 2 + i]));
        for (int j = 0; j < 2; j++)
            *e_cov = fmax(*e_cov, fabs(f->cov[i * 2 + j] - P[i * 2 + j]) /
                                      sqrt(P[i * 2 + i] * P[j * 2 + j]));
    }
    *mass_lost = fabs(1.0 - f->mass);
    if (keep)
        *keep = r;
    else
        gp_nd_result_free(&r);
    gp_case_free(&c);
}

/* A checkpoint callback that writes the first state it gets to a file. */
typedef struct {
    const char *path;
    long values;
    int written;
} ck_ctx;

static gp_status take_first(void *ctx, const void *state, gp_error *err) {
    ck_ctx *c = ctx;
    if (c->written++)
        return GP_OK;
    const gp_nd_snapshot *p = state;
    gp_nd_state s;
    memset(&s, 0, sizeof s);
    snprintf(s.kind, sizeof s.kind, "pi");
    s.step = p->step, s.frames_done = p->frames_done, s.n_values = c->values;
    s.values = (double *)p->density;
    gp_nd_result part = *p->result;
    part.n_frames = s.frames_done;
    return gp_nd_checkpoint_write(c->path, &part, &s, err);
}

static int same_frames(const gp_nd_result *a, const gp_nd_result *b) {
    int same = a->n_frames == b->n_frames && a->n_history == b->n_history &&
               !memcmp(a->history_mass, b->history_mass, sizeof(double) * (size_t)a->n_history);
    for (int k = 0; same && k < a->n_frames; k++) {
        const gp_nd_frame *x = &a->frames[k], *y = &b->frames[k];
        same = x->mass == y->mass && !memcmp(x->mean, y->mean, 2 * sizeof(double)) &&
               !memcmp(x->cov, y->cov, 4 * sizeof(double)) &&
               !memcmp(x->marginal1, y->marginal1, sizeof(double) * (size_t)a->m1_size) &&
               !memcmp(x->marginal2, y->marginal2, sizeof(double) * (size_t)a->m2_size);
    }
    return same;
}

int main(void) {
    /* the orders: plain h^2, extrapolated h^4 (steps h = 0.2 and 0.1: ratios 4 and 16) */
    double pm[2], pc[2], pl[2], rm[2], rc[2], rl[2];
    const double h[2] = {0.2, 0.1};
    gp_nd_result r1;
    for (int k = 0; k < 2; k++) {
        run(h[k], 0, 1, &pm[k], &pc[k], &pl[k], NULL);
        run(h[k], 1, 1, &rm[k], &rc[k], &rl[k], k == 1 ? &r1 : NULL);
        printf("h = %.2f: plain mean %.3e cov %.3e mass %.2e; Richardson mean %.3e cov %.3e "
               "mass %.2e\n", h[k], pm[k], pc[k], pl[k], rm[k], rc[k], rl[k]);
    }
    double po = log2(pc[0] / pc[1]), ro = log2(rc[0] / rc[1]);
    double pmo = log2(pm[0] / pm[1]), rmo = log2(rm[0] / rm[1]);
    printf("observed order: plain cov %.2f mean %.2f; Richardson cov %.2f mean %.2f\n", po, pmo,
           ro, rmo);
    CHECK(po > 1.7 && po < 2.3);   /* second order */
    CHECK(ro > 3.5 && ro < 4.6);   /* fourth order */
    CHECK(rmo > 3.5 && rmo < 4.6);
    CHECK(rc[1] < 0.05 * pc[1]);   /* and far smaller at the same h */
    /* the mass: the box cuts the tails of the stationary density (var x 0.1) by a few 1e-7
     * at either step; the combination loses what the plain run loses, to 10% */
    CHECK(pl[1] < 1e-6 && rl[1] < 1e-6);
    CHECK(fabs(rl[0] - pl[0]) <= 0.1 * pl[0] && fabs(rl[1] - pl[1]) <= 0.1 * pl[1]);

    /* the same bits on 2 threads, and after a resume from the checkpoint at step 20 (the
     * first output, its frame done; the second at step 40) */
    {
        double a, b, l;
        gp_nd_result r2, r3, ckr;
        run(h[1], 1, 2, &a, &b, &l, &r2);
        CHECK(same_frames(&r1, &r2));
        gp_case c;
        gp_nd_problem pb;
        setup(h[1], 1, 2, &c, &pb);
        char path[64];
        snprintf(path, sizeof path, "test_nd_richardson.%d.ckpt", (int)getpid());
        ck_ctx ck = {path, gp_nd_state_values(&pb), 0};
        CHECK(ck.values == 2 * pb.grid.size);
        gp_run_control rc;
        memset(&rc, 0, sizeof rc);
        rc.checkpoint = take_first;
        rc.checkpoint_ctx = &ck;
        rc.checkpoint_every = 20;
        gp_error err;
        CHECK(gp_nd_run(&pb, &rc, &r3, &err) == GP_OK);
        CHECK(same_frames(&r1, &r3));
        gp_nd_result_free(&r3);
        gp_nd_state s;
        CHECK(gp_nd_checkpoint_read(path, &ckr, &s, &err) == GP_OK);
        CHECK(s.step == 20 && s.frames_done == 1 && s.n_values == 2 * pb.grid.size);
        gp_nd_snapshot snap = {s.step, s.frames_done, s.values, &ckr};
        memset(&rc, 0, sizeof rc);
        rc.resume = &snap;
        CHECK(gp_nd_run(&pb, &rc, &r3, &err) == GP_OK);
        CHECK(same_frames(&r1, &r3));
        remove(path);
        free(s.values);
        gp_nd_result_free(&ckr);
        gp_nd_result_free(&r2);
        gp_nd_result_free(&r3);
        gp_case_free(&c);
    }
    gp_nd_result_free(&r1);

    /* an output off 2h is refused, with a message that says why; the estimate */
    {
        gp_case c;
        gp_nd_problem pb;
        setup(0.2, 1, 1, &c, &pb);
        double t[1] = {2.2}; /* 11 steps of 0.2 */
        pb.times = t;
        pb.n_times = 1;
        gp_nd_result r;
        gp_error err;
        gp_error_clear(&err);
        CHECK(gp_nd_run(&pb, NULL, &r, &err) == GP_ERR_INVALID);
        CHECK(strstr(err.message, "2h") != NULL);
        t[0] = 2.4;
        gp_nd_estimate e, e0;
        CHECK(gp_nd_run_estimate(&pb, &e, &err) == GP_OK);
        pb.extrapolate = GP_ND_EXTRAPOLATE_NONE;
        CHECK(gp_nd_run_estimate(&pb, &e0, &err) == GP_OK);
        CHECK(fabs(e.node_passes / e0.node_passes - 1.5) < 1e-12);
        CHECK(e.density_bytes == 3 * e0.density_bytes); /* h, 2h, the combination */
        gp_case_free(&c);
    }
    /* the plane models refuse the key */
    {
        static const char *plane =
            "[model]\ntype = smooth\nzeta = 0.05\neps = 0.065\nomega = 1.1\nf0 = 0.15\n"
            "f1 = 0.1\na0 = 0.9076\na1 = 1.096\na3 = -0.2035\n[noise]\nD = 0.0036\n"
            "[initial]\nmean = -0.9, 0\nvar = 0.02, 0.02\n[grid]\nx = -1.8, 0.29, 32\n"
            "v = -1.2, 1.4, 35\n[time]\ndt = T/32\nend = T\n[pi]\nextrapolate = richardson\n";
        gp_case c;
        gp_error err;
        gp_error_clear(&err);
        CHECK(gp_case_parse(plane, "plane.ini", 0, NULL, &c, &err) != GP_OK);
        CHECK(strstr(err.message, "d-dimensional") != NULL);
    }
    return gp_test_finish("test_nd_richardson");
}
