/* The d-dimensional engine (gearpi/nd.h, docs/NDIM.md) against memory bandwidth:
 *  - the yardsticks, measured in the same process in alternation with the passes, with
 *    the same threads: a STREAM-like triad a = b + s c on three arrays each as large as
 *    the density (24 bytes per element), and the in-place update x = s x + t of one array
 *    of the density's size (16 bytes per node: the access of a pass, which reads and
 *    writes each node once); a triad on three 512 MiB arrays, beyond any cache, once;
 *  - each kind of 1-D pass at 64^4 nodes (a shift along every axis, the two kinds of
 *    affine map, a Gaussian convolution): ns per node per pass, GB/s of one read and one
 *    write of the density, the fraction of the yardsticks;
 *  - the phases of a shift along axis 2 (load, prefilter, evaluation, store);
 *  - one step of C7 (docs/MODELS.md §8.3) from 32^4 to 80^4, of the oscillator under OU
 *    load in 3-D, of a 3-DOF chain in 6-D, the cost per node per step as d and n grow.
 * The machine may be shared: the ratios to the yardsticks measured in the same run are the
 * figures to quote. Each grid runs in its own process, so its peak memory is its own.
 * Prints markdown, and the whole run's wall and CPU time. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/nd.h"
#include "nd/pass_impl.h"
#include "timing.h"

#define REPS 5
#define ROUNDS 3
#define BIG_TRIAD_N (1L << 26) /* 512 MiB per array */

static int threads = 2;

static double triad_best(double *a, const double *b, const double *c, long n) {
    double best = INFINITY;
    for (int r = 0; r < REPS; r++) {
        double w0 = bench_wall();
#pragma omp parallel for schedule(static) num_threads(threads)
        for (long i = 0; i < n; i++)
            a[i] = b[i] + 3.0 * c[i];
        double w = bench_wall() - w0;
        best = w < best ? w : best;
    }
    return best;
}

/* x = 0.5 x + 1e-3 in place, best of REPS: one read and one write per element */
static double update_best(double *x, long n) {
    double best = INFINITY;
    for (int r = 0; r < REPS; r++) {
        double w0 = bench_wall();
#pragma omp parallel for schedule(static) num_threads(threads)
        for (long i = 0; i < n; i++)
            x[i] = 0.5 * x[i] + 1e-3;
        double w = bench_wall() - w0;
        best = w < best ? w : best;
    }
    return best;
}

/* first touch by the threads that use the arrays */
static double *alloc_touch(long n, double v) {
    double *a = malloc(sizeof(double) * (size_t)n);
    if (!a)
        return NULL;
#pragma omp parallel for schedule(static) num_threads(threads)
    for (long i = 0; i < n; i++)
        a[i] = v;
    return a;
}

static double shear_offset(const double *z, void *ctx) {
    (void)ctx;
    return 0.07 * z[0] - 0.05 * z[1] + 0.03 * z[2] - 0.02 * z[3] + 0.01;
}

/* C7 (state x1, x2, v1, v2) */
static void c7_model(gp_nd_linear *m) {
    double C[4] = {0.1, 0.02, 0.02, 0.08}, K[4] = {1.0, -0.3, -0.3, 0.64}, f[2] = {0.2, 0.1};
    double D[4] = {0.004, 0.001, 0.001, 0.002};
    gp_nd_linear_dof(m, 2, C, K, f, D, NULL);
}

/* x'' + 0.1 x' + x = eta, d eta = -0.5 eta dt + 0.5 sqrt(D) dW (state x, v, eta) */
static void ou3_model(gp_nd_linear *m) {
    memset(m, 0, sizeof *m);
    m->d = 3;
    double A[9] = {0, 1, 0, -1, -0.1, 1, 0, 0, -0.5};
    memcpy(m->A, A, sizeof A);
    m->B[8] = 0.25 * 6.28318530717958647692 * 0.0009;
    m->ou[1] = m->ou[2] = 1;
    m->order[0] = 1;
    m->order[1] = 0;
    m->n_order = 2;
}

/* a chain of three oscillators (state x1..x3, v1..v3): d = 6 */
static void chain3_model(gp_nd_linear *m) {
    double C[9] = {0.1, 0.02, 0, 0.02, 0.08, 0.01, 0, 0.01, 0.06};
    double K[9] = {1.0, -0.3, 0, -0.3, 0.8, -0.2, 0, -0.2, 0.64}, f[3] = {0.2, 0.1, 0.05};
    double D[9] = {0.004, 0.001, 0, 0.001, 0.002, 0, 0, 0, 0.002};
    gp_nd_linear_dof(m, 3, C, K, f, D, NULL);
}

/* 1-D oscillator x'' + 0.1 x' + x = xi, D = 0.0036 */
static void osc_model(gp_nd_linear *m) {
    double C = 0.1, K = 1.0, f = 0.0, D = 0.0036;
    gp_nd_linear_dof(m, 1, &C, &K, &f, &D, NULL);
}

static int setup(int d, int n, gp_nd_grid *g, double **p) {
    double lo[GP_ND_MAX_DIM], hi[GP_ND_MAX_DIM], mean[GP_ND_MAX_DIM] = {0};
    double cov[GP_ND_MAX_DIM * GP_ND_MAX_DIM] = {0};
    int nn[GP_ND_MAX_DIM];
    for (int a = 0; a < d; a++) {
        lo[a] = -1.0;
        hi[a] = 1.0;
        nn[a] = n;
        cov[a * d + a] = 0.02;
        mean[a] = 0.05 * a;
    }
    gp_error err;
    if (gp_nd_grid_init(g, d, lo, hi, nn, &err) != GP_OK || !(*p = gp_nd_alloc(g, &err))) {
        fprintf(stderr, "bench_nd: %s\n", err.message);
        return 1;
    }
    gp_nd_gaussian(g, mean, cov, *p, threads, &err);
    return 0;
}

static double ou_offset(const double *z, void *ctx) {
    (void)ctx;
    return -0.03 * z[3] + 0.01; /* reads another coordinate than the lanes' (the OU shears) */
}

static gp_status one_pass(int k, const gp_nd_grid *g, double *p, gp_error *err) {
    if (k < 4)
        return gp_nd_pass_map(g, p, k, 1.0, 1.0, shear_offset, NULL, threads, err);
    if (k == 4)
        return gp_nd_pass_map(g, p, 2, 1.01, 1.01, ou_offset, NULL, threads, err);
    if (k == 5)
        return gp_nd_pass_map(g, p, 2, 1.01, 1.01, shear_offset, NULL, threads, err);
    return gp_nd_pass_gauss(g, p, 3, 0.3 * g->h[3], threads, err);
}

/* The phases of a pass along `axis` over every block, best of REPS wall seconds:
 * [0] load (gather), [1] load + prefilter, [2] load + store (gather, write back). */
static void phases(const gp_nd_grid *g, double *p, int axis, double *t) {
    gp_nd_fibers f = gp_nd_fibers_of(g, axis);
    long np = f.n + 2 * GP_ND_PAD;
    for (int ph = 0; ph < 3; ph++) {
        double best = INFINITY;
        for (int r = 0; r < REPS; r++) {
            double w0 = bench_wall();
#pragma omp parallel num_threads(threads)
            {
                double *buf = aligned_alloc(64, sizeof(double) * (size_t)(np * GP_ND_LANES));
                long base[GP_ND_LANES];
                if (buf) {
#pragma omp for schedule(static)
                    for (long blk = 0; blk < f.blocks; blk++) {
                        int nb = gp_nd_gather(&f, p, blk, GP_ND_PAD, 1.0, buf, base);
                        if (ph == 1)
                            gp_nd_prefilter(buf, np);
                        if (ph == 2)
                            gp_nd_scatter(&f, p, base, nb, buf + GP_ND_PAD * GP_ND_LANES, 1);
                    }
                }
                free(buf);
            }
            double w = bench_wall() - w0;
            best = w < best ? w : best;
        }
        t[ph] = best;
    }
}

static int run_passes(void *arg) {
    (void)arg;
    gp_nd_grid g;
    double *p;
    if (setup(4, 64, &g, &p))
        return 1;
    const long N = g.size;
    double *a = alloc_touch(N, 0.0), *b = alloc_touch(N, 1.0), *c = alloc_touch(N, 2.0);
    double *x = alloc_touch(N, 1.0);
    if (!a || !b || !c || !x)
        return 1;
    const char *names[] = {"shift, axis 0 (rows)",
                           "shift, axis 1",
                           "shift, axis 2",
                           "shift, axis 3",
                           "affine, axis 2, offset from axis 3 (the OU block's scalings and shears)",
                           "affine, axis 2, offset from every axis (a general map)",
                           "Gaussian convolution (sd 0.3 cells), axis 3"};
    printf("Yardsticks with %d threads on arrays of the density's size (%.0f MiB each): the "
           "triad a = b + 3 c (24 B per element) and the in-place update x = 0.5 x + t of one "
           "array (16 B per node, a pass's access), measured before each kind of pass.\n\n",
           threads, 8.0 * N / 1048576.0);
    printf("| pass at 64^4 (%.2e nodes), %d threads | ns/node wall | ns/node CPU | GB/s "
           "(16 B/node) | triad GB/s | of triad | update GB/s | of update |\n",
           (double)N, threads);
    printf("|---|---|---|---|---|---|---|---|\n");
    gp_error err;
    for (int k = 0; k < 7; k++) {
        double best = INFINITY, best_cpu = INFINITY, tri = INFINITY, upd = INFINITY;
        for (int r = 0; r < ROUNDS; r++) {
            double t = triad_best(a, b, c, N);
            tri = t < tri ? t : tri;
            t = update_best(x, N);
            upd = t < upd ? t : upd;
            for (int q = 0; q < REPS; q++) {
                double w0 = bench_wall(), c0 = bench_cpu();
                if (one_pass(k, &g, p, &err) != GP_OK) {
                    fprintf(stderr, "bench_nd: %s\n", err.message);
                    return 1;
                }
                double w = bench_wall() - w0, cp = bench_cpu() - c0;
                best = w < best ? w : best;
                best_cpu = cp < best_cpu ? cp : best_cpu;
            }
        }
        double gbs = 16.0 * N / best / 1e9, tgbs = 24.0 * N / tri / 1e9;
        double ugbs = 16.0 * N / upd / 1e9;
        printf("| %s | %.3f | %.3f | %.1f | %.1f | %.0f%% | %.1f | %.0f%% |\n", names[k],
               1e9 * best / N, 1e9 * best_cpu / N, gbs, tgbs, 100.0 * gbs / tgbs, ugbs,
               100.0 * gbs / ugbs);
        fflush(stdout);
    }
    /* the phases of the shift along axis 2 */
    double ph[3], full = INFINITY, upd = update_best(x, N);
    phases(&g, p, 2, ph);
    for (int q = 0; q < REPS; q++) {
        double w0 = bench_wall();
        one_pass(2, &g, p, &err);
        double w = bench_wall() - w0;
        full = w < full ? w : full;
    }
    double load = ph[0], pre = ph[1] - ph[0], store = ph[2] - ph[0];
    double eval = full - ph[1] - store;
    printf("\nPhases of the shift along axis 2 at 64^4, ns per node (wall, %d threads; each "
           "phase alone over every block, best of %d): load (gather into the block) %.3f, "
           "prefilter %.3f, evaluation (the rest of the pass: offsets, the 6-tap sums) %.3f, "
           "store (write-back) %.3f; whole pass %.3f; load + store alone (a copy through the "
           "block) %.3f; the in-place update %.3f.\n",
           threads, REPS, 1e9 * load / N, 1e9 * pre / N, 1e9 * eval / N, 1e9 * store / N,
           1e9 * full / N, 1e9 * ph[2] / N, 1e9 * upd / N);
    free(a);
    free(b);
    free(c);
    free(x);
    /* beyond every cache: three arrays of 512 MiB */
    a = alloc_touch(BIG_TRIAD_N, 0.0), b = alloc_touch(BIG_TRIAD_N, 1.0);
    c = alloc_touch(BIG_TRIAD_N, 2.0);
    if (a && b && c) {
        double t = triad_best(a, b, c, BIG_TRIAD_N);
        printf("\nTriad on three 512 MiB arrays: %.1f GB/s.\n", 24.0 * BIG_TRIAD_N / t / 1e9);
    }
    free(a);
    free(b);
    free(c);
    printf("\npeak RSS of the pass process %.0f MiB (density %.0f MiB, yardsticks 4 x %.0f MiB, "
           "the large triad 1536 MiB)\n\n",
           bench_maxrss_mib(), 8.0 * N / 1048576.0, 8.0 * N / 1048576.0);
    gp_nd_free(p);
    return 0;
}

typedef struct step_case {
    const char *what;
    int d, n, model; /* model 0: C7, 1: OU oscillator, 2: 1-D oscillator, 3: 3-DOF chain */
    double h;
} step_case;

static int run_step(void *arg) {
    const step_case *sc = arg;
    gp_nd_grid g;
    double *p;
    if (setup(sc->d, sc->n, &g, &p))
        return 1;
    gp_nd_linear m;
    if (sc->model == 0)
        c7_model(&m);
    else if (sc->model == 1)
        ou3_model(&m);
    else if (sc->model == 3)
        chain3_model(&m);
    else
        osc_model(&m);
    gp_nd_step s;
    gp_error err;
    if (gp_nd_step_plan(&s, &g, &m, sc->h, &err) != GP_OK) {
        fprintf(stderr, "bench_nd: %s\n", err.message);
        return 1;
    }
    int steps = g.size > 4000000 ? 3 : (g.size > 200000 ? 10 : 100);
    gp_nd_step_run(&s, p, 2, threads, &err); /* warm up */
    double w = INFINITY, cp = INFINITY;
    for (int r = 0; r < 3; r++) { /* best of three runs of `steps` steps */
        double w0 = bench_wall(), c0 = bench_cpu();
        gp_nd_step_run(&s, p, steps, threads, &err);
        double wr = (bench_wall() - w0) / steps, cr = (bench_cpu() - c0) / steps;
        w = wr < w ? wr : w;
        cp = cr < cp ? cr : cp;
    }
    /* the yardstick in the same process: one read and one write of an array as large */
    double *x = malloc(sizeof(double) * (size_t)g.size);
    double upd = NAN;
    if (x) {
        memcpy(x, p, sizeof(double) * (size_t)g.size);
        upd = update_best(x, g.size);
        free(x);
    }
    double pass_ns = 1e9 * w / g.size / s.per_step, upd_ns = 1e9 * upd / g.size;
    printf("| %s | %d^%d = %.2e | %d | %.4f | %.4f | %.2f | %.3f | %.3f | %.0f%% | %.1f | %.0f |\n",
           sc->what, sc->n, sc->d, (double)g.size, s.per_step, w, cp, 1e9 * w / g.size, pass_ns,
           upd_ns, 100.0 * upd_ns / pass_ns, 8.0 * g.size / 1048576.0, bench_maxrss_mib());
    fflush(stdout);
    gp_nd_step_free(&s);
    gp_nd_free(p);
    return 0;
}

int main(int argc, char **argv) {
    if (argc > 1)
        threads = atoi(argv[1]);
    double w0 = bench_wall(), c0 = bench_cpu();
    printf("## The d-dimensional engine (bench_nd): %d threads of %d cores\n\n", threads,
           omp_get_num_procs());
    int rc = bench_in_child(run_passes, NULL) != 0;
    printf("Steps (best of three runs; the update: x = 0.5 x + t in place on an array of the "
           "density's size, in the same process, ns per node; of update: its time over a "
           "pass's):\n\n");
    printf("| one step | nodes | passes/step | wall s | CPU s | ns/node/step | "
           "ns/node/pass | update ns/node | of update | density MiB | RSS MiB |\n");
    printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
    step_case cases[] = {
        {"C7, 4-D, h 0.08", 4, 80, 0, 0.08},
        {"C7, 4-D, h 0.08", 4, 64, 0, 0.08},
        {"C7, 4-D, h 0.08", 4, 48, 0, 0.08},
        {"C7, 4-D, h 0.08", 4, 32, 0, 0.08},
        {"C7, 4-D, h 0.08", 4, 24, 0, 0.08},
        {"3-DOF chain, 6-D, h 0.08", 6, 16, 3, 0.08},
        {"3-DOF chain, 6-D, h 0.08", 6, 12, 3, 0.08},
        {"OU oscillator, 3-D, h 0.125", 3, 256, 1, 0.125},
        {"OU oscillator, 3-D, h 0.125", 3, 128, 1, 0.125},
        {"OU oscillator, 3-D, h 0.125", 3, 64, 1, 0.125},
        {"oscillator, 2-D, T/48", 2, 1024, 2, 0.1309},
        {"oscillator, 2-D, T/48", 2, 256, 2, 0.1309},
        {"oscillator, 2-D, T/48", 2, 81, 2, 0.1309},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        rc |= bench_in_child(run_step, &cases[i]) != 0;
    struct rusage ru;
    double cpu_children = NAN;
    if (getrusage(RUSAGE_CHILDREN, &ru) == 0)
        cpu_children = (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
                       (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
    printf("\nbench_nd: %.1f s wall, %.1f s CPU (the measuring processes)\n",
           bench_wall() - w0, cpu_children + bench_cpu() - c0);
    return rc;
}
