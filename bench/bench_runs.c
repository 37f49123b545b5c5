/* Benchmark 2 and 6 of docs/PERFORMANCE.md: whole path-integration runs of C3a (MODELS.md §2.2)
 * from the initial Gaussian to 40T (480 steps of T/12) through gp_pi_run, planning included, for the
 * source scheme (closed-form, MODELS.md §3.2) and the default scheme (spline, MODELS.md §3.4): at
 * 100 x 72 points (50 x 36 cells of 2 x 2 Gauss points; 99 x 71 cells = 100 x 72 nodes for
 * the spline) with one thread and all threads, at 256 x 256 spline nodes, and each scheme
 * at three sizes for the peak resident memory: refining C3a's box, and at C3a's resolution
 * on boxes 2x and 4x as wide per axis. Every run is its own process (its
 * ru_maxrss is its own). Prints markdown. bench_runs --quick leaves out the largest runs. */
#include <stdio.h>
#include <string.h>

#include "gearpi/pi.h"
#include "timing.h"

typedef struct run_case {
    const char *scheme;
    int cells_x, cells_v;
    int threads; /* 0: all */
    int grow;    /* > 0: C3a's cells (0.1 x 0.1) on a box grow times as wide per axis, about
                    the same centre (fixed resolution); 0: C3a's box */
} run_case;

static int run(void *arg) {
    const run_case *rc = arg;
    gp_pi_problem pb;
    memset(&pb, 0, sizeof pb);
    pb.model = bench_c3a_model();
    pb.D = bench_c3a_D;
    pb.x_lo = -1.8, pb.x_hi = 3.2, pb.cells_x = rc->cells_x;
    pb.v_lo = -1.8, pb.v_hi = 1.8, pb.cells_v = rc->cells_v;
    if (rc->grow > 0) {
        pb.x_lo = 0.7 - 2.5 * rc->grow, pb.x_hi = 0.7 + 2.5 * rc->grow;
        pb.v_lo = -1.8 * rc->grow, pb.v_hi = 1.8 * rc->grow;
    }
    pb.points = 2;
    pb.mean_x = 1.1, pb.var_x = 0.04, pb.var_v = 0.04;
    gp_pi_opts o;
    gp_pi_opts_default(&o);
    snprintf(o.scheme, sizeof o.scheme, "%s", rc->scheme);
    double T = gp_model_period(&pb.model);
    o.dt = T / 12.0;
    o.threads = rc->threads; /* 0: automatic, as gearpi pi without --threads */
    double times[1] = {40.0 * T};
    gp_pi_outputs out;
    memset(&out, 0, sizeof out);
    out.t0 = 0.0;
    out.t_end = 40.0 * T;
    out.n_times = 1;
    out.times = times;
    out.display_nx = 100, out.display_nv = 72;
    gp_result r;
    gp_pi_stats st;
    gp_error err;
    double w0 = bench_wall(), c0 = bench_cpu();
    if (gp_pi_run(&pb, &o, &out, NULL, &r, &st, &err) != GP_OK) {
        fprintf(stderr, "bench_runs: %s %d x %d: %s\n", rc->scheme, rc->cells_x, rc->cells_v,
                err.message);
        return 1;
    }
    double wall = bench_wall() - w0, cpu = bench_cpu() - c0, rss = bench_maxrss_mib();
    char box[64] = "C3a";
    if (rc->grow > 0)
        snprintf(box, sizeof box, "%gx wider", (double)rc->grow);
    char threads[32];
    if (rc->threads > 0)
        snprintf(threads, sizeof threads, "%d", rc->threads);
    else
        snprintf(threads, sizeof threads, "auto (%d)", omp_get_max_threads());
    printf("| %s | %s | %d x %d | %d | %s | %ld | %.2f | %.2f | %.2f | %.2f | %.0f | %.1f | "
           "%.6f |\n",
           rc->scheme, box, rc->cells_x, rc->cells_v, r.n_native, threads, st.nnz, st.plan_seconds,
           st.step_seconds, wall, cpu, rss, rss * 1048576.0 / (double)st.nnz,
           r.frames[0].mass);
    gp_result_free(&r);
    return 0;
}

int main(int argc, char **argv) {
    int quick = argc > 1 && strcmp(argv[1], "--quick") == 0;
    printf("## Whole runs (bench_runs): %d cores\n\n", omp_get_num_procs());
    printf("C3a to 40T (480 steps of T/12) by gp_pi_run, output at 40T on 100 x 72 display bins.\n"
           "plan: building the 12 phase operators; step: applying them 480 times; wall and\n"
           "CPU: the whole run (set-up, planning, stepping, the frame); RSS: peak resident\n"
           "memory of the run's process; bytes/entry: RSS per stored operator entry. Targets:\n"
           "100 x 72 points under 1 s wall on 2 cores for both schemes, 256 x 256\n"
           "spline nodes under 20 s. Box: C3a's, or the cells of its 50 x 36 (49 x 35) row on a box\n"
           "2x or 4x as wide per axis (the same resolution: memory per point stays the same).\n"
           "threads: 1, or automatic as gearpi pi without --threads (all threads, but products\n"
           "under 1 M entries of the source schemes on one).\n\n");
    printf("| scheme | box | cells | points | threads | entries | plan s | step s | wall s | "
           "CPU s | RSS MiB | RSS bytes/entry | mass at 40T |\n");
    printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    run_case cases[] = {
        {"closed-form", 50, 36, 1, 0},  {"closed-form", 50, 36, 0, 0},
        {"spline", 99, 71, 1, 0},       {"spline", 99, 71, 0, 0},
        {"closed-form", 25, 18, 0, 0},  {"closed-form", 100, 72, 0, 0},
        {"spline", 49, 35, 0, 0},       {"spline", 255, 255, 0, 0},
        {"closed-form", 100, 72, 0, 2}, {"closed-form", 200, 144, 0, 4},
        {"spline", 98, 70, 0, 2},       {"spline", 196, 140, 0, 4},
    };
    int n_cases = (int)(sizeof cases / sizeof cases[0]);
    int status = 0;
    for (int i = 0; i < n_cases; i++) {
        if (quick && cases[i].cells_x * cases[i].cells_v > 100 * 72)
            continue;
        if (omp_get_max_threads() == 1 && cases[i].threads == 0 && i < 4)
            continue; /* the same as the one-thread row */
        if (bench_in_child(run, &cases[i]) != 0)
            status = 1;
    }
    return status;
}
