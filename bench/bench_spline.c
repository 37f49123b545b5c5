/* Benchmark of the spline path-integration scheme (MODELS.md §3.4) on the double-well Duffing
 * oscillator of docs/SPLINE.md, "Accuracy" (x'' + x' - x + 0.25 x^3 = xi, D = 1, box [-4, 4]^2):
 * the stationary density from a Gaussian start on 81 x 81 and 121 x 121 nodes, its L1 error
 * against the exact density and the largest relative error where the exact density
 * exceeds 1e-6 of its peak, for both rules beyond the box, and the wall and CPU time per
 * step with 1 and with all threads (the results are identical). Prints markdown.
 * `bench_spline --study` adds the dt convergence study of docs/SPLINE.md. */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <string.h>
#include <stdlib.h>
#include <time.h>

#include "gearpi/grid.h"
#include "gearpi/pi.h"
#include "pi/engine/method.h"
#include "pi/spline/spline_engine.h"

static double exact_unnormalised(double x, double v) {
    return exp(-2.0 * (0.5 * v * v - 0.5 * x * x + x * x * x * x / 16.0));
}

static double cpu_seconds(void) {
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

typedef struct row {
    double l1, rel, t, plan_s, wall_per_step, cpu_per_step;
    long nnz;
    int hermite;
} row;

static int run(int cells, double dt, gp_spline_outside outside, int threads, row *out) {
    gp_model m = {0};
    m.type = GP_MODEL_SMOOTH;
    m.omega = 1.0;
    m.zeta = 0.5;
    m.a1 = -1.0;
    m.a3 = 0.25;
    /* the spline scheme through the engine, with the spline's own flow tolerances */
    gp_pi_problem pb = {.model = m, .D = 1.0, .x_lo = -4, .x_hi = 4, .v_lo = -4, .v_hi = 4,
                        .cells_x = cells, .cells_v = cells, .var_x = 1.0, .var_v = 0.5};
    gp_pi_opts o;
    gp_pi_opts_default(&o);
    snprintf(o.scheme, sizeof o.scheme, "spline");
    o.dt = dt;
    o.threads = threads;
    o.spline_outside = outside == GP_SPLINE_OUTSIDE_TAIL;
    gp_flow_opts_default(&o.flow);
    gp_pi *pi = NULL;
    gp_error err;
    if (gp_pi_create(&pi, &pb, &o, 0.0, &err) != GP_OK) {
        fprintf(stderr, "bench_spline: %s\n", err.message);
        return 0;
    }
    const gp_spline *s = gp_spline_of(pi);
    int n = gp_spline_n_nodes(s);
    double *p = malloc((size_t)n * sizeof *p), *prev = malloc((size_t)n * sizeof *prev);
    const double *X = gp_spline_nodes_x(s), *V = gp_spline_nodes_v(s), *W = gp_spline_nodes_w(s);
    gp_spline_gaussian(s, 0.0, 0.0, 1.0, 0.5, p);
    if (gp_pi_set_density(pi, p, &err) != GP_OK) {
        fprintf(stderr, "bench_spline: %s\n", err.message);
        return 0;
    }
    /* plan the one phase before the timed steps: the step of p into prev (discarded) */
    if (gp_pi_apply_phase(pi, 0, p, prev, 0, &err) != GP_OK) {
        fprintf(stderr, "bench_spline: %s\n", err.message);
        return 0;
    }
    gp_pi_stats es;
    gp_pi_get_stats(pi, &es);
    out->plan_s = es.plan_seconds;
    long chunk = lround(1.25 / dt), k = 0;
    double change = 1.0, c0 = cpu_seconds();
    double w0 = omp_get_wtime();
    while (change > 3e-7 && k * dt < 40.0) {
        double m0 = gp_spline_mass(s, p);
        for (int i = 0; i < n; i++)
            prev[i] = p[i] / m0;
        for (long j = 0; j < chunk; j++, k++)
            gp_pi_step(pi, &err);
        memcpy(p, gp_pi_density(pi), (size_t)n * sizeof *p);
        double m1 = gp_spline_mass(s, p); /* the shape: the absorbing box leaks */
        change = 0.0;
        for (int i = 0; i < n; i++)
            change += W[i] * fabs(p[i] / m1 - prev[i]);
    }
    out->wall_per_step = (omp_get_wtime() - w0) / k;
    out->cpu_per_step = (cpu_seconds() - c0) / k;
    out->t = k * dt;
    /* exact normalisation (erf in v, Gauss–Legendre in x) and the errors */
    double gx[10], gw[10], sx = 0.0;
    gp_gauss_legendre(10, gx, gw, NULL);
    for (int i = 0; i < 400; i++)
        for (int a = 0; a < 10; a++) {
            double x = -4.0 + (i + 0.5) * 0.02 + 0.01 * gx[a];
            sx += 0.01 * gw[a] * exp(x * x - x * x * x * x / 8.0);
        }
    double Z = sx * sqrt(3.14159265358979323846) * erf(4.0);
    double mass = gp_spline_mass(s, p), peak = exact_unnormalised(2.0, 0.0) / Z;
    double *work = malloc((size_t)gp_spline_work_size(s) * sizeof *work);
    const double *c = gp_spline_coefficients(s, p, work);
    double g4[4], w4[4], h = 8.0 / cells, l1 = 0.0, rel = 0.0;
    gp_gauss_legendre(4, g4, w4, NULL);
    for (int i = 0; i < cells; i++)
        for (int a = 0; a < 4; a++)
            for (int j = 0; j < cells; j++)
                for (int b = 0; b < 4; b++) {
                    double x = -4.0 + (i + 0.5) * h + 0.5 * h * g4[a];
                    double v = -4.0 + (j + 0.5) * h + 0.5 * h * g4[b];
                    l1 += 0.25 * h * h * w4[a] * w4[b] *
                          fabs(gp_spline_value(s, c, x, v) / mass - exact_unnormalised(x, v) / Z);
                }
    for (int i = 0; i < n; i++) {
        double e = exact_unnormalised(X[i], V[i]) / Z;
        if (e > 1e-6 * peak)
            rel = fmax(rel, fabs(p[i] / mass / e - 1.0));
    }
    gp_spline_stats st;
    gp_spline_engine_stats(pi, &st);
    out->l1 = l1;
    out->rel = rel;
    out->nnz = st.nnz;
    out->hermite = st.hermite;
    free(work);
    free(p);
    free(prev);
    gp_pi_free(pi);
    return 1;
}

int main(int argc, char **argv) {
    int study = argc > 1 && !strcmp(argv[1], "--study");
    int all = omp_get_num_procs();
    printf("## Spline path integration (bench_spline): Duffing stationary density, %d cores\n\n",
           all);
    printf("Quintic B-splines, automatic Gauss–Hermite nodes, from the Gaussian (0, 0), (1, 0.5) "
           "until the L1 change of the normalised density per 1.25 time units is below 3e-7. L1: int |p - p_exact| over "
           "the box (both normalised); rel: largest relative error at the nodes where p_exact > "
           "1e-6 of its peak. Targets: L1 <= 1e-4 (81^2), <= 2e-5 (121^2), rel <= 5%%. "
           "Per step: wall and CPU time of one step (prefilter + sparse product).\n\n");
    printf("| nodes | dt | beyond box | threads | L1 | rel | t stationary | plan s | Hermite nodes "
           "| entries | ms/step wall | ms/step CPU |\n");
    printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    int cells[2] = {80, 120};
    double dts[2] = {0.025, 0.0125};
    for (int g = 0; g < 2; g++)
        for (int rule = 0; rule < 2; rule++)
            for (int t = 0; t < 2; t++) {
                int threads = t == 0 ? 1 : all;
                if (t == 1 && all == 1)
                    continue;
                row r;
                if (!run(cells[g], dts[g], rule ? GP_SPLINE_OUTSIDE_TAIL : GP_SPLINE_OUTSIDE_ZERO,
                         threads, &r))
                    return 1;
                printf("| %d x %d | %g | %s | %d | %.3g | %.2f%% | %.1f | %.2f | %d | %ld | %.3f | "
                       "%.3f |\n",
                       cells[g] + 1, cells[g] + 1, dts[g], rule ? "tail" : "zero", threads, r.l1,
                       100 * r.rel, r.t, r.plan_s, r.hermite, r.nnz, 1e3 * r.wall_per_step,
                       1e3 * r.cpu_per_step);
                fflush(stdout);
            }
    if (study) {
        printf("\n### dt study (121 x 121, zero beyond the box, %d threads)\n\n", all);
        printf("| dt | L1 | rel |\n|---|---|---|\n");
        double steps[] = {0.05, 0.025, 0.0125, 0.00625};
        for (int q = 0; q < 4; q++) {
            row r;
            if (!run(120, steps[q], GP_SPLINE_OUTSIDE_ZERO, all, &r))
                return 1;
            printf("| %g | %.3g | %.2f%% |\n", steps[q], r.l1, 100 * r.rel);
            fflush(stdout);
        }
    }
    return 0;
}
