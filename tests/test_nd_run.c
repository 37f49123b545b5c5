/* The d-dimensional runs end to end below the program: the linear model of
 * docs/MODELS.md §8.3 (C7) read from a case text, path integration on the d-dimensional
 * engine (gp_nd_run) and Monte Carlo (gp_mc_nd_run) against the exact Gaussian transient
 * (RK4 of m' = A m + b, P' = A P + P A^T + B, tests/nd_exact.h), the bits on 1 and 2
 * threads, a checkpoint (written and read through nd_h5.h) and the resumed run's bits,
 * the HDF5 round trip of a result, the marginal comparison. About 4 s of CPU. */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "gearpi/case.h"
#include "gearpi/case_file.h"
#include "gearpi/mc_nd.h"
#include "gearpi/nd_h5.h"
#include "gearpi/nd_run.h"
#include "nd_exact.h"
#include "testutil.h"

/* examples/c7.ini with the grid and times set by the caller */
static const char *c7_text =
    "[model]\ntype = linear\ndof = 2\nC = 0.1, 0.02, 0.02, 0.08\nK = 1.0, -0.3, -0.3, 0.64\n"
    "f = 0.2, 0.1\n[noise]\nD = 0.004, 0.001, 0.001, 0.002\n[initial]\n"
    "mean = 0.5, 0, 0, 0.1\nvar = 0.02, 0.03, 0.017, 0.016\n[grid]\n"
    "x1 = -0.8, 1.4, 23\nx2 = -1.05, 1.65, 23\nv1 = -1.1, 1.1, 23\nv2 = -1.05, 1.05, 23\n"
    "[time]\ndt = 0.08\nend = 10\noutput = 0, 10\n[mc]\nsamples = 20000\ndt = 0.08\nseed = 7\n";

static void load(gp_case *c, int n_set, const char *const *set) {
    gp_error err;
    gp_status st = gp_case_parse(c7_text, "c7.ini", n_set, set, c, &err);
    if (st != GP_OK)
        fprintf(stderr, "%s\n", err.message);
    CHECK(st == GP_OK);
}

/* The exact mean and covariance at t from the case's start. */
static void exact(const gp_nd_problem *pb, double t, double *m, double *P) {
    int d = pb->grid.d;
    memcpy(m, pb->mean0, sizeof(double) * d);
    memcpy(P, pb->cov0, sizeof(double) * d * d);
    ndx_rk4(d, pb->model.A, pb->model.b, pb->model.B, NULL, m, P, t, (long)(t * 400) + 1);
}

/* Largest covariance error by docs/NDIM.md's rule: |error| / max(|P_ij|, 0.1 sd_i sd_j). */
static double cov_error(int d, const double *c, const double *P) {
    double worst = 0.0;
    for (int i = 0; i < d; i++)
        for (int j = 0; j < d; j++) {
            double scale = fmax(fabs(P[i * d + j]), 0.1 * sqrt(P[i * d + i] * P[j * d + j]));
            worst = fmax(worst, fabs(c[i * d + j] - P[i * d + j]) / scale);
        }
    return worst;
}

static int same_frames(const gp_nd_result *a, const gp_nd_result *b) {
    if (a->n_frames != b->n_frames || a->d != b->d || a->m1_size != b->m1_size)
        return 0;
    int d = a->d;
    for (int k = 0; k < a->n_frames; k++) {
        const gp_nd_frame *x = &a->frames[k], *y = &b->frames[k];
        if (x->t != y->t || x->mass != y->mass || memcmp(x->mean, y->mean, sizeof(double) * d) ||
            memcmp(x->cov, y->cov, sizeof(double) * d * d) ||
            memcmp(x->marginal1, y->marginal1, sizeof(double) * a->m1_size) ||
            memcmp(x->marginal2, y->marginal2, sizeof(double) * a->m2_size))
            return 0;
        if ((x->density != NULL) != (y->density != NULL) ||
            (x->density && memcmp(x->density, y->density, sizeof(double) * a->size)))
            return 0;
        if (a->has_se && (memcmp(x->mean_se, y->mean_se, sizeof(double) * d) ||
                          memcmp(x->marginal2_se, y->marginal2_se, sizeof(double) * a->m2_size)))
            return 0;
    }
    return 1;
}

/* A checkpoint callback that writes the first state it gets (PI or MC) to a file. */
typedef struct {
    const char *path;
    int written;
    int mc;
} ck_ctx;

static gp_status take_first(void *ctx, const void *state, gp_error *err) {
    ck_ctx *c = ctx;
    if (c->written++)
        return GP_OK;
    gp_nd_state s;
    memset(&s, 0, sizeof s);
    const gp_nd_result *r;
    if (c->mc) {
        const gp_mc_nd_snapshot *m = state;
        snprintf(s.kind, sizeof s.kind, "mc");
        s.step = m->step, s.frames_done = m->frames_done, s.n_values = m->n_values;
        s.values = (double *)m->states;
        r = m->result;
    } else {
        const gp_nd_snapshot *p = state;
        snprintf(s.kind, sizeof s.kind, "pi");
        s.step = p->step, s.frames_done = p->frames_done, s.n_values = p->result->size;
        s.values = (double *)p->density;
        r = p->result;
    }
    gp_nd_result part = *r;
    part.n_frames = s.frames_done;
    return gp_nd_checkpoint_write(c->path, &part, &s, err);
}

static void pi_exact(void) {
    gp_case c;
    load(&c, 0, NULL);
    gp_nd_problem pb;
    gp_error err;
    CHECK(gp_case_nd_pi_setup(&c, &pb, &err) == GP_OK);
    CHECK(pb.grid.d == 4 && pb.grid.n[0] == 24 && !strcmp(pb.coord[2], "v1"));
    gp_nd_result r;
    double w0 = omp_get_wtime();
    CHECK(gp_nd_run(&pb, NULL, &r, &err) == GP_OK);
    double m[4], P[16];
    exact(&pb, 10.0, m, P);
    const gp_nd_frame *f = &r.frames[1];
    double me = 0.0;
    for (int i = 0; i < 4; i++)
        me = fmax(me, fabs(f->mean[i] - m[i]));
    double ce = cov_error(4, f->cov, P);
    printf("C7 PI 24^4, h 0.08, t = 10: mass - 1 %.2e, mean error %.2e, covariance %.2f%% "
           "(%.2f s)\n", f->mass - 1, me, 100 * ce, omp_get_wtime() - w0);
    /* docs/NDIM.md §5, §7: means within 1e-3, covariance within 2% from 24^4 at h <= 0.09 */
    CHECK(me < 1e-3);
    CHECK(ce < 0.02);
    CHECK(fabs(f->mass - 1) < 1e-4);
    /* the marginals integrate to the mass; x1's 1-D marginal is the sum of the pair's */
    double s1 = 0.0, h0 = 2.2 / 23, h2 = 2.2 / 23;
    for (int i = 0; i < 24; i++)
        s1 += f->marginal1[r.m1_offset[0] + i] * h0;
    CHECK_CLOSE(s1, f->mass, 1e-12);
    const double *pair = f->marginal2 + r.m2_offset[gp_nd_pair_index(4, 0, 2)];
    double row = 0.0;
    for (int j = 0; j < 24; j++)
        row += pair[5 + 24 * j] * h2;
    CHECK_CLOSE(row, f->marginal1[r.m1_offset[0] + 5], 1e-12 * fabs(row) + 1e-15);
    /* the frame at the start is the initial Gaussian's */
    CHECK_CLOSE(r.frames[0].mean[0], 0.5, 1e-8);
    CHECK_CLOSE(r.frames[0].cov[1 * 4 + 1], 0.03, 1e-6);
    /* HDF5 round trip, bit for bit */
    char path[64];
    snprintf(path, sizeof path, "test_nd_run.%d.h5", (int)getpid());
    CHECK(gp_nd_result_write_h5(&r, path, &err) == GP_OK);
    CHECK(gp_nd_result_probe_h5(path));
    gp_nd_result q;
    CHECK(gp_nd_result_read_h5(path, &q, &err) == GP_OK);
    CHECK(same_frames(&r, &q) && q.has_density && !strcmp(q.coord[3], "v2"));
    /* the comparison of a result with itself is 0; with the exact-free MC below it is not */
    gp_distances d1[4], d2[6];
    int resampled = 1;
    CHECK(gp_nd_compare_frames(&r, 1, &q, 1, d1, d2, &resampled, &err) == GP_OK);
    CHECK(!resampled && d1[0].l1 == 0.0 && d2[5].hellinger == 0.0);
    unlink(path);
    gp_nd_result_free(&q);
    gp_nd_result_free(&r);
    gp_case_free(&c);
}

/* 16^4, 40 steps with outputs at 8, 24 and 40 steps: threads and checkpoint/resume. */
static void pi_bits(void) {
    static const char *const set[] = {"grid.x1=-0.8,1.4,15", "grid.x2=-1.05,1.65,15",
                                      "grid.v1=-1.1,1.1,15", "grid.v2=-1.05,1.05,15",
                                      "time.end=3.2", "time.output=0.64,1.92,3.2"};
    gp_case c;
    load(&c, 6, set);
    gp_nd_problem pb;
    gp_error err;
    CHECK(gp_case_nd_pi_setup(&c, &pb, &err) == GP_OK);
    gp_nd_result r1, r2, r3;
    pb.threads = 1;
    CHECK(gp_nd_run(&pb, NULL, &r1, &err) == GP_OK);
    pb.threads = 2;
    char path[64];
    snprintf(path, sizeof path, "test_nd_run.%d.ckpt", (int)getpid());
    ck_ctx ck = {path, 0, 0};
    gp_run_control rc;
    memset(&rc, 0, sizeof rc);
    rc.checkpoint = take_first;
    rc.checkpoint_ctx = &ck;
    rc.checkpoint_every = 16; /* the first at step 16: after the first output, before the second */
    CHECK(gp_nd_run(&pb, &rc, &r2, &err) == GP_OK);
    CHECK(same_frames(&r1, &r2));
    gp_nd_result ckr;
    gp_nd_state s;
    CHECK(gp_nd_checkpoint_read(path, &ckr, &s, &err) == GP_OK);
    CHECK(s.step == 16 && s.frames_done == 1 && s.n_values == pb.grid.size && !strcmp(s.kind, "pi"));
    gp_nd_snapshot snap = {s.step, s.frames_done, s.values, &ckr};
    memset(&rc, 0, sizeof rc);
    rc.resume = &snap;
    CHECK(gp_nd_run(&pb, &rc, &r3, &err) == GP_OK);
    CHECK(same_frames(&r1, &r3));
    CHECK(r3.n_history == r1.n_history &&
          !memcmp(r3.history_mass, r1.history_mass, sizeof(double) * r1.n_history));
    /* output times off the step are refused */
    double bad_t = 0.7;
    gp_nd_problem pb2 = pb;
    pb2.times = &bad_t;
    pb2.n_times = 1;
    gp_nd_result r4;
    CHECK(gp_nd_run(&pb2, NULL, &r4, &err) == GP_ERR_INVALID && r4.frames == NULL);
    /* the estimate: 16^4 nodes, 11 passes per step, 40 steps */
    gp_nd_estimate e;
    CHECK(gp_nd_run_estimate(&pb, &e, &err) == GP_OK);
    CHECK(e.nodes == 65536 && e.passes_per_step == 11 && e.steps == 40);
    CHECK(e.density_bytes == 8.0 * 65536 && e.bytes > e.density_bytes + 3 * e.density_bytes);
    unlink(path);
    free(s.values);
    gp_nd_result_free(&ckr);
    gp_nd_result_free(&r1);
    gp_nd_result_free(&r2);
    gp_nd_result_free(&r3);
    gp_case_free(&c);
}

static void mc(void) {
    static const char *const set[] = {"grid.x1=-0.8,1.4,15", "grid.x2=-1.05,1.65,15",
                                      "grid.v1=-1.1,1.1,15", "grid.v2=-1.05,1.05,15"};
    gp_case c;
    load(&c, 4, set);
    gp_mc_nd_problem pb;
    gp_nd_problem pp;
    gp_error err;
    CHECK(gp_case_nd_mc_setup(&c, &pb, &err) == GP_OK);
    CHECK(gp_case_nd_pi_setup(&c, &pp, &err) == GP_OK);
    gp_nd_result r1, r2, r3;
    pb.threads = 1;
    double w0 = omp_get_wtime();
    CHECK(gp_mc_nd_run(&pb, NULL, &r1, &err) == GP_OK);
    double wall = omp_get_wtime() - w0;
    double m[4], P[16];
    exact(&pp, 10.0, m, P);
    const gp_nd_frame *f = &r1.frames[1];
    /* within 4 standard errors plus the split's own bias at h = 0.08 (docs/NDIM.md §5:
     * means 0.1 (w_max h)^2 = 7.5e-4, covariance 0.7 (w_max h)^2 = 0.5% of the scale) */
    double zm = 0.0, zc = 0.0;
    for (int i = 0; i < 4; i++) {
        double z = (fabs(f->mean[i] - m[i]) - 7.5e-4) / f->mean_se[i];
        zm = fmax(zm, z);
        for (int j = 0; j < 4; j++) {
            double scale = fmax(fabs(P[i * 4 + j]), 0.1 * sqrt(P[i * 4 + i] * P[j * 4 + j]));
            z = (fabs(f->cov[i * 4 + j] - P[i * 4 + j]) - 0.005 * scale) / f->cov_se[i * 4 + j];
            zc = fmax(zc, z);
        }
    }
    printf("C7 MC 2e4 samples, dt 0.08, t = 10: worst mean z %.2f, covariance z %.2f (beyond "
           "the split's bias), mass in box %.4f (%.2f s)\n", zm, zc, f->mass, wall);
    CHECK(zm < 4.0 && zc < 4.0);
    CHECK(f->mass > 0.99 && f->mass <= 1.0);
    /* a histogram integrates to the samples whose coordinate falls in its bins */
    double s1 = 0.0;
    for (int i = 0; i < 16; i++)
        s1 += f->marginal1[r1.m1_offset[3] + i] * (2.1 / 15);
    CHECK(s1 > 0.99 && s1 <= 1.0 + 1e-12);
    /* bits on 2 threads and after a resume */
    pb.threads = 2;
    char path[64];
    snprintf(path, sizeof path, "test_nd_run.%d.mc.ckpt", (int)getpid());
    ck_ctx ck = {path, 0, 1};
    gp_run_control rc;
    memset(&rc, 0, sizeof rc);
    rc.checkpoint = take_first;
    rc.checkpoint_ctx = &ck;
    rc.checkpoint_every = 64;
    CHECK(gp_mc_nd_run(&pb, &rc, &r2, &err) == GP_OK);
    CHECK(same_frames(&r1, &r2));
    gp_nd_result ckr;
    gp_nd_state s;
    CHECK(gp_nd_checkpoint_read(path, &ckr, &s, &err) == GP_OK);
    CHECK(s.step == 64 && s.frames_done == 1 && s.n_values == 4 * 20000);
    gp_mc_nd_snapshot snap = {s.step, s.frames_done, s.n_values, s.values, &ckr};
    memset(&rc, 0, sizeof rc);
    rc.resume = &snap;
    CHECK(gp_mc_nd_run(&pb, &rc, &r3, &err) == GP_OK);
    CHECK(same_frames(&r1, &r3));
    unlink(path);
    free(s.values);
    gp_nd_result_free(&ckr);
    gp_nd_result_free(&r1);
    gp_nd_result_free(&r2);
    gp_nd_result_free(&r3);
    gp_case_free(&c);
}

int main(void) {
    pi_exact();
    pi_bits();
    mc();
    return gp_test_finish("test_nd_run");
}
