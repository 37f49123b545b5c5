/* C5 and C6 (docs/MODELS.md §8.1, §8.2; docs/TRAINS.md) as the examples run them: gearpi
 * pi of examples/c5.ini to 30T and examples/c6.ini to 40T (their grids and steps, the
 * full density kept), and gearpi mc of examples/c6.ini ([mc] samples, dt) to 40T, through
 * gp_nd_run and gp_mc_nd_run in a child process each: wall, CPU and peak resident memory;
 * and C5's periodic steady state as gearpi pi --steady solves it (gp_nd_steady_start at h,
 * then gp_nd_steady at 2h from it: the example's Richardson pair), with its periods and
 * residuals. The targets of docs/TRAINS.md §3: C5 under 5 minutes, C5's steady state under
 * 10 minutes and C6 under 30 s on 2 cores.
 * Usage: bench_trains [threads]. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/case.h"
#include "gearpi/case_file.h"
#include "gearpi/mc_nd.h"
#include "gearpi/model.h"
#include "gearpi/nd.h"
#include "gearpi/nd_run.h"
#include "gearpi/nd_steady.h"
#include "timing.h"

static int threads = 2;

typedef struct {
    const char *name, *file;
    int mc;     /* 1: gearpi mc; 2: the periodic steady state (pi --steady's solves) */
} job;

/* C5's steady state at h, then at 2h from it (examples/c5.ini's Richardson pair; the
 * memory budget 8 GiB keeps the case's depth 30) */
static gp_status steady_pair(gp_case *c, long *size, char *what, size_t len, gp_error *err) {
    gp_nd_problem pb;
    gp_status st = gp_case_nd_pi_setup(c, &pb, err);
    if (st != GP_OK)
        return st;
    pb.threads = threads;
    *size = (long)pb.grid.size;
    double T = gp_model_period(&c->model);
    gp_steady_opts o;
    gp_case_steady_opts(c, &o);
    gp_nd_steady_info h1, h2;
    double *p = NULL;
    if ((st = gp_nd_steady_start(&pb, T, &o, 8.0 * 1024 * 1024 * 1024, &p, &h1, err)) != GP_OK)
        return st;
    if (pb.extrapolate) {
        gp_nd_problem pb2 = pb;
        pb2.h = 2.0 * pb.h;
        pb2.extrapolate = GP_ND_EXTRAPOLATE_NONE;
        st = gp_nd_steady(&pb2, T, &o, h1.depth, p, &h2, err);
    } else
        h2 = h1;
    gp_nd_free(p);
    if (st == GP_OK)
        snprintf(what, len, "h: %ld periods to %.2g; 2h: %ld to %.2g", h1.applications,
                 h1.residual, h2.applications, h2.residual);
    return st;
}

static int run(void *arg) {
    const job *j = arg;
    char path[1024];
    snprintf(path, sizeof path, "%s/examples/%s", GP_SOURCE_DIR, j->file);
    gp_case c;
    gp_error err;
    if (gp_case_load(path, 0, NULL, &c, &err) != GP_OK) {
        fprintf(stderr, "bench_trains: %s\n", err.message);
        return 1;
    }
    double rss0 = bench_maxrss_mib(), w0 = bench_wall(), c0 = bench_cpu();
    gp_nd_result r;
    gp_status st;
    long size = 0;
    if (j->mc == 2) {
        char what[128] = "";
        if ((st = steady_pair(&c, &size, what, sizeof what, &err)) != GP_OK) {
            fprintf(stderr, "bench_trains: %s\n", err.message);
            return 1;
        }
        double w = bench_wall() - w0, cp = bench_cpu() - c0, rss = bench_maxrss_mib();
        printf("| %s | nodes %.3g | %.1f | %.1f | %.1f | %.1f | %s |\n", j->name, (double)size, w,
               cp, rss, rss - rss0, what);
        gp_case_free(&c);
        return 0;
    }
    if (j->mc) {
        gp_mc_nd_problem pb;
        if ((st = gp_case_nd_mc_setup(&c, &pb, &err)) == GP_OK) {
            pb.threads = threads;
            size = pb.samples;
            st = gp_mc_nd_run(&pb, NULL, &r, &err);
        }
    } else {
        gp_nd_problem pb;
        if ((st = gp_case_nd_pi_setup(&c, &pb, &err)) == GP_OK) {
            pb.threads = threads;
            size = (long)pb.grid.size;
            st = gp_nd_run(&pb, NULL, &r, &err);
        }
    }
    if (st != GP_OK) {
        fprintf(stderr, "bench_trains: %s\n", err.message);
        return 1;
    }
    double w = bench_wall() - w0, cp = bench_cpu() - c0, rss = bench_maxrss_mib();
    const gp_nd_frame *f = &r.frames[r.n_frames - 1];
    printf("| %s | %s %.3g | %.1f | %.1f | %.1f | %.1f | %.6f |\n", j->name,
           j->mc ? "samples" : "nodes", (double)size, w, cp, rss, rss - rss0, f->mass);
    gp_nd_result_free(&r);
    gp_case_free(&c);
    return 0;
}

int main(int argc, char **argv) {
    if (argc > 1)
        threads = atoi(argv[1]);
    printf("## C5 and C6 as the examples run them (bench_trains): %d threads\n\n", threads);
    printf("| run | size | wall s | CPU s | peak RSS MiB | of which the run MiB | mass at "
           "the end |\n|---|---|---|---|---|---|---|\n");
    const job jobs[4] = {{"C5 pi, examples/c5.ini to 30T", "c5.ini", 0},
                         {"C6 pi, examples/c6.ini to 40T", "c6.ini", 0},
                         {"C6 mc, examples/c6.ini to 40T", "c6.ini", 1},
                         {"C5 steady state, examples/c5.ini (h, then 2h)", "c5.ini", 2}};
    int rc = 0;
    for (int i = 0; i < 4; i++)
        rc |= bench_in_child(run, (void *)&jobs[i]) != 0;
    printf("\nTargets (docs/TRAINS.md §3): C5 to 30T under 5 minutes, C5's steady state under 10 "
           "minutes, C6 to 40T under 30 s, on 2 cores (the steady row's last column: the "
           "solves' periods and residuals).\n");
    return rc;
}
