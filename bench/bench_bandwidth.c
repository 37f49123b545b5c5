/* Benchmark 1 of docs/PERFORMANCE.md: the step application of path integration against memory
 * bandwidth. C3a (MODELS.md §2.2) with the closed-form scheme (MODELS.md §3.2) on 50 x 36 cells of
 * 2 x 2 Gauss points (the source's resolution) and on 4x and 16x as many points: the
 * assembly time per phase (flows, Gaussian columns, rows, normalisation: what the engine's
 * planning does, src/pi/source/method_source.c), the time of one application p_out = W p_in
 * (gp_op_apply), the entries, the bytes one application must move at least (values and
 * column indices of every entry, the row offsets, p_in read once, p_out written once) and
 * the bandwidth that gives, beside a STREAM-like triad a[i] = b[i] + s c[i] (McCalpin's
 * STREAM: best of several repetitions, 24 bytes per element) measured in the same process
 * in alternation with the application, over arrays far larger than the caches and over
 * arrays of the operator's own size. Each grid runs in its own process so that its peak
 * resident memory is its own. Prints markdown. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/grid.h"
#include "gearpi/pi.h"
#include "pi/engine/operator.h"
#include "pi/source/source_scheme.h"
#include "timing.h"

#define REPS 7 /* repetitions per round; the best is reported (STREAM's convention) */
#define ROUNDS 5 /* rounds alternating the large triad, the application, the small triad */
#define TRIAD_BIG (1L << 25) /* doubles per array of the large triad: 3 x 256 MiB */

typedef struct size_case {
    int cells_x, cells_v;
    int phases; /* phases assembled (their mean time is reported) */
} size_case;

/* Best time of REPS triads over n doubles (arrays a, b, c) with the given threads. */
static double triad_best(double *a, const double *b, const double *c, long n, int threads) {
    double best = INFINITY;
    for (int r = 0; r < REPS; r++) {
        double w0 = bench_wall();
#pragma omp parallel for schedule(static) num_threads(threads)
        for (long i = 0; i < n; i++)
            a[i] = b[i] + 3.0 * c[i];
        double w = bench_wall() - w0;
        if (w < best)
            best = w;
    }
    return best;
}

static double *filled(long n, double value) {
    double *p = malloc((size_t)n * sizeof *p);
    if (p) {
#pragma omp parallel for schedule(static)
        for (long i = 0; i < n; i++)
            p[i] = value + 1e-9 * (double)(i % 1000);
    }
    return p;
}

/* Assemble the step from t0 as src_plan does (method_source.c): build, then divide each
 * column by its quadrature total. */
static gp_status assemble(const gp_grid *g, const gp_model *m, const gp_flow_opts *flow,
                          double t0, double dt, int threads, gp_op *op, gp_error *err) {
    gp_source_step step = {.model = m, .D = bench_c3a_D, .grid = g, .t0 = t0, .dt = dt,
                           .truncation = GP_PI_TRUNCATION_DEFAULT, .flow = flow, .normalize = 1};
    gp_status st = gp_source_step_build(&gp_source_scheme_closed_form, &step, threads, op, err);
    if (st != GP_OK)
        return st;
    double *scale = malloc((size_t)g->n * sizeof *scale);
    if (!scale) {
        gp_op_free(op);
        return gp_error_set(err, GP_ERR_NOMEM, "out of memory");
    }
    for (int j = 0; j < g->n; j++)
        scale[j] = isfinite(op->col_total[j]) ? 1.0 / op->col_total[j] : 1.0;
    gp_op_scale_columns(op, scale, threads);
    free(scale);
    return GP_OK;
}

static int run_size(void *arg) {
    const size_case *sc = arg;
    int all = omp_get_max_threads();
    gp_model m = bench_c3a_model();
    double T = gp_model_period(&m), dt = T / 12.0;
    gp_pi_opts po;
    gp_pi_opts_default(&po); /* the engine's flow tolerances */
    gp_grid g;
    gp_error err;
    if (gp_grid_create(&g, -1.8, 3.2, sc->cells_x, -1.8, 1.8, sc->cells_v, 2, &err) != GP_OK) {
        fprintf(stderr, "bench_bandwidth: %s\n", err.message);
        return 1;
    }
    double cpu0 = bench_cpu(), assembly = 0.0;
    gp_op op;
    memset(&op, 0, sizeof op);
    long nnz = 0;
    for (int k = 0; k < sc->phases; k++) {
        gp_op_free(&op);
        double w0 = bench_wall();
        int phase = k * 12 / sc->phases; /* spread over the period */
        if (assemble(&g, &m, &po.flow, phase * dt, dt, all, &op, &err) != GP_OK) {
            fprintf(stderr, "bench_bandwidth: %s\n", err.message);
            gp_grid_free(&g);
            return 1;
        }
        assembly += bench_wall() - w0;
        nnz += op.nnz;
    }
    double assembly_cpu = bench_cpu() - cpu0;
    int n = g.n;
    double *p_in = malloc((size_t)n * sizeof *p_in), *p_out = malloc((size_t)n * sizeof *p_out);
    /* triad arrays: large, and of the operator's own footprint */
    double bytes = (double)op.nnz * (sizeof *op.val + sizeof *op.col) +
                   (double)(n + 1) * sizeof *op.row_ptr + 2.0 * n * sizeof *p_in;
    long n_small = (long)(bytes / 24.0) + 1;
    double *a = filled(TRIAD_BIG, 0.0), *b = filled(TRIAD_BIG, 1.0), *c = filled(TRIAD_BIG, 2.0);
    if (!p_in || !p_out || !a || !b || !c) {
        fprintf(stderr, "bench_bandwidth: out of memory\n");
        return 1;
    }
    for (int i = 0; i < n; i++) {
        double dx = g.x[i % g.nx] - 1.1, dv = g.v[i / g.nx];
        p_in[i] = exp(-0.5 * (dx * dx + dv * dv) / 0.04) / (bench_two_pi * 0.04);
    }
    /* alternate: triad big, apply, triad of the operator's size; best of each */
    for (int threads = 1; threads <= all; threads = threads < all ? all : all + 1) {
        double t_big = INFINITY, t_small = INFINITY, t_apply = INFINITY, apply_cpu = INFINITY;
        for (int round = 0; round < ROUNDS; round++) {
            double t = triad_best(a, b, c, TRIAD_BIG, threads);
            t_big = t < t_big ? t : t_big;
            for (int r = 0; r < REPS; r++) {
                double w0 = bench_wall(), c0 = bench_cpu();
                gp_op_apply(&op, p_in, p_out, threads);
                double w = bench_wall() - w0, cp = bench_cpu() - c0;
                if (w < t_apply)
                    t_apply = w;
                if (cp < apply_cpu)
                    apply_cpu = cp;
            }
            t = triad_best(a, b, c, n_small, threads);
            t_small = t < t_small ? t : t_small;
        }
        double gbs = bytes / t_apply / 1e9;
        double big = 24.0 * TRIAD_BIG / t_big / 1e9, small = 24.0 * n_small / t_small / 1e9;
        printf("| %d x %d | %d | %d | %.3f | %.2f | %ld | %.1f | %.3f | %.3f | %.2f | %.2f | "
               "%.2f | %.0f%% | %.0f%% | %.0f |\n",
               sc->cells_x, sc->cells_v, n, threads, assembly / sc->phases,
               assembly_cpu / sc->phases, nnz / sc->phases, bytes / 1e6, 1e3 * t_apply,
               1e3 * apply_cpu, gbs, big, small, 100.0 * gbs / big, 100.0 * gbs / small,
               bench_maxrss_mib());
        fflush(stdout);
    }
    free(a);
    free(b);
    free(c);
    free(p_in);
    free(p_out);
    gp_op_free(&op);
    gp_grid_free(&g);
    return 0;
}

int main(void) {
    printf("## Step application against memory bandwidth (bench_bandwidth): %d cores\n\n",
           omp_get_num_procs());
    printf("C3a, closed-form scheme, 2 x 2 Gauss points per cell. assembly: per phase (flows,\n"
           "Gaussian columns, rows, normalisation), wall and CPU; entries: of one phase; bytes:\n"
           "what one application moves at least (12 per entry, row offsets, p in and out);\n"
           "apply: best of %d, wall and CPU; triad: STREAM-like a = b + s c, best of %d, over\n"
           "3 x 256 MiB (memory) and over the operator's own footprint (same cache level),\n"
           "alternated with the application in the same process. RSS: peak resident memory\n"
           "of the process (the large triad arrays add 768 MiB).\n\n",
           ROUNDS * REPS, ROUNDS * REPS);
    printf("| cells | points | threads | assembly s/phase | CPU s | entries | MB/step | "
           "apply ms | CPU ms | GB/s | triad GB/s (memory) | triad GB/s (same size) | "
           "of memory triad | of same-size triad | RSS MiB |\n");
    printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    size_case cases[] = {{50, 36, 12}, {100, 72, 3}, {200, 144, 1}};
    int rc = 0;
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        if (bench_in_child(run_size, &cases[i]) != 0)
            rc = 1;
    return rc;
}
