/* The d-dimensional engine (gearpi/nd.h, docs/NDIM.md) against memory bandwidth:
 *  - each kind of 1-D pass at 64^4 nodes (a shift along every axis, an affine map, a
 *    Gaussian convolution): ns per node per pass, the bandwidth of one read and one write
 *    of the density, beside a STREAM-like triad a = b + s c (24 bytes per element, best of
 *    REPS) measured in the same process in alternation with the passes;
 *  - one step of C7 (docs/MODELS.md §8.3) at 64^4 and of the oscillator under OU load at
 *    128^3, and the cost per node per step as d and n grow.
 * The machine may be shared: the ratios to the triad measured in the same run are the
 * figures to quote. Each grid runs in its own process, so its peak memory is its own
 * (the triad's arrays, 3 x 256 MiB, are counted in the pass rows). Prints markdown. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/nd.h"
#include "timing.h"

#define REPS 5
#define ROUNDS 3
#define TRIAD_N (1L << 25)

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

static int run_passes(void *arg) {
    (void)arg;
    gp_nd_grid g;
    double *p;
    if (setup(4, 64, &g, &p))
        return 1;
    double *a = malloc(sizeof(double) * TRIAD_N), *b = malloc(sizeof(double) * TRIAD_N);
    double *c = malloc(sizeof(double) * TRIAD_N);
    if (!a || !b || !c)
        return 1;
    for (long i = 0; i < TRIAD_N; i++)
        a[i] = 0.0, b[i] = 1.0, c[i] = 2.0;
    const char *names[] = {"shift, axis 0 (rows)", "shift, axis 1", "shift, axis 2",
                           "shift, axis 3", "affine (scaling + shear), axis 2",
                           "Gaussian convolution (sd 0.3 cells), axis 3"};
    printf("| pass at 64^4 (%.2e nodes), %d threads | ns/node wall | ns/node CPU | GB/s "
           "(16 B/node) | triad GB/s | of triad |\n",
           (double)g.size, threads);
    printf("|---|---|---|---|---|---|\n");
    gp_error err;
    for (int k = 0; k < 6; k++) {
        double best = INFINITY, best_cpu = INFINITY, tri = INFINITY;
        for (int r = 0; r < ROUNDS; r++) {
            double t = triad_best(a, b, c, TRIAD_N);
            tri = t < tri ? t : tri;
            for (int q = 0; q < REPS; q++) {
                double w0 = bench_wall(), c0 = bench_cpu();
                gp_status st;
                if (k < 4)
                    st = gp_nd_pass_map(&g, p, k, 1.0, 1.0, shear_offset, NULL, threads, &err);
                else if (k == 4)
                    st = gp_nd_pass_map(&g, p, 2, 1.01, 1.01, shear_offset, NULL, threads, &err);
                else
                    st = gp_nd_pass_gauss(&g, p, 3, 0.3 * g.h[3], threads, &err);
                if (st != GP_OK) {
                    fprintf(stderr, "bench_nd: %s\n", err.message);
                    return 1;
                }
                double w = bench_wall() - w0, cp = bench_cpu() - c0;
                best = w < best ? w : best;
                best_cpu = cp < best_cpu ? cp : best_cpu;
            }
        }
        double gbs = 16.0 * g.size / best / 1e9, tgbs = 24.0 * TRIAD_N / tri / 1e9;
        printf("| %s | %.2f | %.2f | %.1f | %.1f | %.0f%% |\n", names[k], 1e9 * best / g.size,
               1e9 * best_cpu / g.size, gbs, tgbs, 100.0 * gbs / tgbs);
        fflush(stdout);
    }
    printf("\npeak RSS of the pass process %.0f MiB (density %.0f MiB, triad 768 MiB)\n\n",
           bench_maxrss_mib(), 8.0 * g.size / 1048576.0);
    free(a);
    free(b);
    free(c);
    gp_nd_free(p);
    return 0;
}

typedef struct step_case {
    const char *what;
    int d, n, model; /* model 0: C7, 1: OU oscillator, 2: 1-D oscillator */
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
    double w0 = bench_wall(), c0 = bench_cpu();
    gp_nd_step_run(&s, p, steps, threads, &err);
    double w = (bench_wall() - w0) / steps, cp = (bench_cpu() - c0) / steps;
    printf("| %s | %d^%d = %.2e | %d | %.4f | %.4f | %.2f | %.2f | %.1f | %.0f |\n", sc->what,
           sc->n, sc->d, (double)g.size, s.per_step, w, cp, 1e9 * w / g.size,
           1e9 * w / g.size / s.per_step, 8.0 * g.size / 1048576.0, bench_maxrss_mib());
    fflush(stdout);
    gp_nd_step_free(&s);
    gp_nd_free(p);
    return 0;
}

int main(int argc, char **argv) {
    if (argc > 1)
        threads = atoi(argv[1]);
    printf("## The d-dimensional engine (bench_nd): %d threads of %d cores\n\n", threads,
           omp_get_num_procs());
    int rc = bench_in_child(run_passes, NULL) != 0;
    printf("| one step | nodes | passes/step | wall s | CPU s | ns/node/step | "
           "ns/node/pass | density MiB | RSS MiB |\n");
    printf("|---|---|---|---|---|---|---|---|---|\n");
    step_case cases[] = {
        {"C7, 4-D, h 0.08", 4, 64, 0, 0.08},   {"C7, 4-D, h 0.08", 4, 48, 0, 0.08},
        {"C7, 4-D, h 0.08", 4, 32, 0, 0.08},   {"OU oscillator, 3-D, h 0.125", 3, 128, 1, 0.125},
        {"OU oscillator, 3-D, h 0.125", 3, 64, 1, 0.125},
        {"oscillator, 2-D, T/48", 2, 256, 2, 0.1309},
        {"oscillator, 2-D, T/48", 2, 81, 2, 0.1309},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        rc |= bench_in_child(run_step, &cases[i]) != 0;
    return rc;
}
