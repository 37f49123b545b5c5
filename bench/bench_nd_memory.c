/* The memory of a whole d-dimensional run (docs/NDIM.md §12): C7 (docs/MODELS.md §8.3) from
 * its case text on n^4 nodes, two steps of h = 0.08 with outputs at the start and after
 * them (full densities kept), through gp_nd_run as gearpi pi runs it; the peak resident
 * memory of the child process against the estimate of --dry-run (gp_nd_run_estimate),
 * with the wall and CPU time. The 80^4 row is the memory target: within 24 GiB, the
 * estimate within 10% of the peak. Usage: bench_nd_memory [threads] [n ...]. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/case.h"
#include "gearpi/case_file.h"
#include "gearpi/nd_run.h"
#include "timing.h"

static int threads = 2;

static const char *c7 =
    "[model]\ntype = linear\ndof = 2\nC = 0.1, 0.02, 0.02, 0.08\nK = 1.0, -0.3, -0.3, 0.64\n"
    "f = 0.2, 0.1\n[noise]\nD = 0.004, 0.001, 0.001, 0.002\n[initial]\n"
    "mean = 0.5, 0, 0, 0.1\nvar = 0.02, 0.03, 0.017, 0.016\n[grid]\n"
    "x1 = -0.8, 1.4, 31\nx2 = -1.05, 1.65, 31\nv1 = -1.1, 1.1, 31\nv2 = -1.05, 1.05, 31\n"
    "[time]\ndt = 0.08\nend = 0.16\noutput = 0, 0.16\n";

static int run(void *arg) {
    int n = *(const int *)arg;
    char set[4][64];
    const char *sets[4];
    const char *axis[4] = {"x1=-0.8,1.4", "x2=-1.05,1.65", "v1=-1.1,1.1", "v2=-1.05,1.05"};
    for (int a = 0; a < 4; a++) {
        snprintf(set[a], sizeof set[a], "grid.%s,%d", axis[a], n - 1);
        sets[a] = set[a];
    }
    gp_case c;
    gp_error err;
    gp_nd_problem pb;
    if (gp_case_parse(c7, "c7.ini", 4, sets, &c, &err) != GP_OK ||
        gp_case_nd_pi_setup(&c, &pb, &err) != GP_OK) {
        fprintf(stderr, "bench_nd_memory: %s\n", err.message);
        return 1;
    }
    pb.threads = threads;
    gp_nd_estimate e;
    if (gp_nd_run_estimate(&pb, &e, &err) != GP_OK)
        return 1;
    double rss0 = bench_maxrss_mib();
    double w0 = bench_wall(), c0 = bench_cpu();
    gp_nd_result r;
    if (gp_nd_run(&pb, NULL, &r, &err) != GP_OK) {
        fprintf(stderr, "bench_nd_memory: %s\n", err.message);
        return 1;
    }
    double w = bench_wall() - w0, cp = bench_cpu() - c0, rss = bench_maxrss_mib();
    double est = e.bytes / 1048576.0;
    printf("| C7, %d^4 = %.2e nodes, 2 steps, 2 frames kept | %.1f | %.1f | %.1f | %+.1f%% | "
           "%.2f | %.2f |\n", n, (double)e.nodes, est, rss, rss - rss0,
           100.0 * (est - rss) / rss, w, cp);
    gp_nd_result_free(&r);
    gp_case_free(&c);
    return 0;
}

int main(int argc, char **argv) {
    if (argc > 1)
        threads = atoi(argv[1]);
    printf("## Memory of a d-dimensional run (bench_nd_memory): %d threads\n\n", threads);
    printf("| run | --dry-run estimate MiB | peak RSS MiB | of which the run MiB | estimate - "
           "peak | wall s | CPU s |\n|---|---|---|---|---|---|---|\n");
    int sizes[8] = {32, 80}, n_sizes = 2, rc = 0;
    if (argc > 2) {
        n_sizes = 0;
        for (int i = 2; i < argc && n_sizes < 8; i++)
            sizes[n_sizes++] = atoi(argv[i]);
    }
    for (int i = 0; i < n_sizes; i++)
        rc |= bench_in_child(run, &sizes[i]) != 0;
    printf("\nThe estimate counts the density, the pass buffers and the frames (docs/NDIM.md "
           "§10); the peak adds the program (libraries, the case) and the Gaussian start's "
           "work.\n");
    return rc;
}
