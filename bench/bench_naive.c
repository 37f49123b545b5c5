/* Benchmark 3 of docs/PERFORMANCE.md: the engine against the naive baseline (naive_pi.h: every pair
 * of points at every step, the flow of every source point at every step, no reuse across
 * periods) for C3a (MODELS.md §2.2) with the closed-form scheme (MODELS.md §3.2) to 40T, one
 * thread each. Both run unnormalised (the source describes no normalisation), the engine with its
 * default truncation at 6 standard deviations. The naive run goes the whole way on a small
 * grid; on larger grids it runs a few steps and its 40T time is that per-step time times
 * 480 (its cost per step is the same at every step: n flows and n^2 Gaussians), and the
 * densities after those steps are compared. Prints markdown. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/pi.h"
#include "naive_pi.h"
#include "timing.h"

typedef struct naive_case {
    int cells_x, cells_v;
    long naive_steps; /* steps the naive run takes (480: all of 40T) */
} naive_case;

static gp_pi_problem c3a_problem(int cells_x, int cells_v) {
    gp_pi_problem pb;
    memset(&pb, 0, sizeof pb);
    pb.model = bench_c3a_model();
    pb.D = bench_c3a_D;
    pb.x_lo = -1.8, pb.x_hi = 3.2, pb.cells_x = cells_x;
    pb.v_lo = -1.8, pb.v_hi = 1.8, pb.cells_v = cells_v;
    pb.points = 2;
    pb.mean_x = 1.1, pb.var_x = 0.04, pb.var_v = 0.04;
    return pb;
}

/* The engine from the initial Gaussian for `steps` steps; its density copied to p (if
 * not NULL); wall and CPU time of creation and stepping. */
static gp_status engine(const gp_pi_problem *pb, const gp_pi_opts *o, long steps, double *p,
                        double *wall, double *cpu, gp_error *err) {
    double w0 = bench_wall(), c0 = bench_cpu();
    gp_pi *pi = NULL;
    gp_status st = gp_pi_create(&pi, pb, o, 0.0, err);
    for (long s = 0; st == GP_OK && s < steps; s++)
        st = gp_pi_step(pi, err);
    *wall = bench_wall() - w0;
    *cpu = bench_cpu() - c0;
    if (st == GP_OK && p)
        memcpy(p, gp_pi_density(pi), (size_t)gp_pi_n_points(pi) * sizeof *p);
    gp_pi_free(pi);
    return st;
}

static int run(void *arg) {
    const naive_case *nc = arg;
    gp_pi_problem pb = c3a_problem(nc->cells_x, nc->cells_v);
    gp_pi_opts o;
    gp_pi_opts_default(&o);
    snprintf(o.scheme, sizeof o.scheme, "closed-form");
    double T = gp_model_period(&pb.model);
    o.dt = T / 12.0;
    o.normalize = 0;
    o.threads = 1;
    const long total = 480; /* 40T */
    gp_error err;
    gp_grid g;
    if (gp_grid_create(&g, pb.x_lo, pb.x_hi, pb.cells_x, pb.v_lo, pb.v_hi, pb.cells_v, pb.points,
                       &err) != GP_OK) {
        fprintf(stderr, "bench_naive: %s\n", err.message);
        return 1;
    }
    int n = g.n;
    double *p = malloc((size_t)n * sizeof *p), *work = malloc((size_t)n * sizeof *work);
    double *q = malloc((size_t)n * sizeof *q);
    if (!p || !work || !q) {
        fprintf(stderr, "bench_naive: out of memory\n");
        return 1;
    }
    /* the same start as the engine's: its initial density */
    double w, c;
    if (engine(&pb, &o, 0, p, &w, &c, &err) != GP_OK) {
        fprintf(stderr, "bench_naive: %s\n", err.message);
        return 1;
    }
    double w0 = bench_wall(), c0 = bench_cpu();
    if (naive_pi_steps(&pb.model, pb.D, &g, &o.flow, 0.0, o.dt, nc->naive_steps, p, work, &err) !=
        GP_OK) {
        fprintf(stderr, "bench_naive: %s\n", err.message);
        return 1;
    }
    double naive_wall = bench_wall() - w0, naive_cpu = bench_cpu() - c0;
    /* the engine to the same step: the densities agree up to the truncation of q */
    if (engine(&pb, &o, nc->naive_steps, q, &w, &c, &err) != GP_OK) {
        fprintf(stderr, "bench_naive: %s\n", err.message);
        return 1;
    }
    double diff = 0.0, peak = 0.0;
    for (int i = 0; i < n; i++) {
        diff = fmax(diff, fabs(p[i] - q[i]));
        peak = fmax(peak, fabs(p[i]));
    }
    /* the engine's whole run to 40T */
    double e_wall, e_cpu;
    if (engine(&pb, &o, total, NULL, &e_wall, &e_cpu, &err) != GP_OK) {
        fprintf(stderr, "bench_naive: %s\n", err.message);
        return 1;
    }
    double scale = (double)total / (double)nc->naive_steps;
    printf("| %d x %d | %d | %ld | %.3g | %.3g | %.3g%s | %.3g%s | %.3f | %.3f | %.0f | %.0f | "
           "%.1e |\n",
           nc->cells_x, nc->cells_v, n, nc->naive_steps, naive_wall / nc->naive_steps,
           naive_cpu / nc->naive_steps, naive_wall * scale, scale > 1.0 ? " (projected)" : "",
           naive_cpu * scale, scale > 1.0 ? " (projected)" : "", e_wall, e_cpu,
           naive_wall * scale / e_wall, naive_cpu * scale / e_cpu, peak > 0.0 ? diff / peak : NAN);
    free(p);
    free(work);
    free(q);
    gp_grid_free(&g);
    return 0;
}

int main(void) {
    printf("## Against the naive baseline (bench_naive): one thread each\n\n");
    printf("C3a, closed-form scheme, to 40T (480 steps of T/12), unnormalised. naive: q for\n"
           "every pair of points and the flow of every point at every step (bench/naive_pi.c);\n"
           "engine: gp_pi_create + 480 gp_pi_step (12 phase operators planned once, q\n"
           "truncated at 6 standard deviations). Speedup = naive 40T time / engine 40T time.\n"
           "difference: max |p_naive - p_engine| / max p after the naive run's steps (the\n"
           "truncated tail of q is e^-18 of its mass). Unnormalised, the source's scheme does\n"
           "not keep the mass on these grids (q is narrower than the point spacing): that is\n"
           "why the engine normalises by default; here both compute the same numbers.\n\n");
    printf("| cells | points | naive steps | naive s/step | CPU s/step | naive 40T wall s | "
           "CPU s | engine 40T wall s | CPU s | speedup (wall) | speedup (CPU) | difference |\n");
    printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    naive_case cases[] = {{30, 22, 480}, {50, 36, 2}, {100, 72, 1}};
    int status = 0;
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        if (bench_in_child(run, &cases[i]) != 0)
            status = 1;
    return status;
}
