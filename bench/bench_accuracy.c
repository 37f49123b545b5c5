/* Benchmark 5 of docs/PERFORMANCE.md: path integration against Monte Carlo at equal accuracy for
 * C3a (MODELS.md §2.2) at 40T. The reference is a high-sample Monte Carlo density, cached (130 s of
 * CPU per 1e6 samples): K runs of gearpi mc with 1e6 samples each and seeds 1..K
 * (REF_DIR/c3a_seed<k>.h5, made by `bash bench/run.sh --reference BUILD_DIR`). The run of
 * seed 1 is "Monte Carlo with 1e6 samples"; the mean of the joint histograms of seeds
 * 2..K (independent Philox keys) is the reference with (K - 1) 1e6 samples. Target: the
 * L1 distance of seed 1 to the reference. Then path integration (both schemes) runs on a
 * sequence of grids, each to 40T with all threads, and its L1 distance to the same
 * reference on the same 100 x 72 display bins is measured; the first (cheapest) grid whose
 * distance is no larger than Monte Carlo's gives the PI time. Monte Carlo's time for 1e6
 * samples is measured here, in the same run: a run of 2e4 samples to 40T, scaled by 50
 * (its cost is linear in the samples). Every run is its own process (peak memory).
 * usage: bench_accuracy [REF_DIR] (default out/bench/mcref). Prints markdown. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/compare.h"
#include "gearpi/h5.h"
#include "gearpi/mc.h"
#include "gearpi/pi.h"
#include "timing.h"

#define MAX_SEEDS 20
#define NX 100
#define NV 72
#define MC_TIMING_SAMPLES 20000L

typedef struct reference {
    double *joint;    /* mean of seeds 2..K */
    double *mc1e6;    /* seed 1 */
    int seeds;        /* K */
    double l1_target; /* L1(seed 1, reference) */
    double l1_floor;  /* of that, what the standard errors alone give */
    gp_display d;
} reference;

typedef struct pi_case {
    const char *scheme;
    int cells_x, cells_v;
    const reference *ref;
} pi_case;

typedef struct measured {
    double wall, cpu, l1, rss;
    int points;
} measured;

static int load_reference(const char *dir, reference *ref) {
    memset(ref, 0, sizeof *ref);
    size_t nb = (size_t)NX * NV;
    ref->joint = calloc(nb, sizeof *ref->joint);
    ref->mc1e6 = calloc(nb, sizeof *ref->mc1e6);
    double *se2 = calloc(nb, sizeof *se2), *se1 = calloc(nb, sizeof *se1);
    if (!ref->joint || !ref->mc1e6 || !se2 || !se1)
        return -1;
    for (int k = 1; k <= MAX_SEEDS; k++) {
        char path[2048];
        snprintf(path, sizeof path, "%s/c3a_seed%d.h5", dir, k);
        gp_result r;
        gp_error err;
        if (gp_result_read_h5(path, &r, &err) != GP_OK)
            break;
        int f = gp_result_find_frame(&r, r.frames[r.n_frames - 1].t, 1e-9);
        if (r.display.nx != NX || r.display.nv != NV || r.samples != 1000000 || f < 0 ||
            !r.frames[f].joint_se) {
            fprintf(stderr, "bench_accuracy: %s is not a 1e6-sample run on %d x %d bins\n", path,
                    NX, NV);
            gp_result_free(&r);
            break;
        }
        ref->d = r.display;
        const gp_frame *fr = &r.frames[f];
        for (size_t b = 0; b < nb; b++) {
            if (k == 1) {
                ref->mc1e6[b] = fr->joint[b];
                se1[b] = fr->joint_se[b];
            } else {
                ref->joint[b] += fr->joint[b];
                se2[b] += fr->joint_se[b] * fr->joint_se[b];
            }
        }
        ref->seeds = k;
        gp_result_free(&r);
    }
    if (ref->seeds < 2) {
        free(se1);
        free(se2);
        return -1;
    }
    double cell = (ref->d.x_hi - ref->d.x_lo) / NX * (ref->d.v_hi - ref->d.v_lo) / NV;
    int m = ref->seeds - 1;
    for (size_t b = 0; b < nb; b++) {
        ref->joint[b] /= m;
        se2[b] = sqrt(se2[b]) / m;
    }
    ref->l1_target = gp_density_l1(ref->mc1e6, ref->joint, nb, cell);
    ref->l1_floor = gp_density_l1_noise(se1, se2, nb, cell);
    free(se1);
    free(se2);
    return 0;
}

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

static int run_pi(void *arg, void *out) {
    const pi_case *pc = arg;
    measured *m = out;
    gp_pi_problem pb = c3a_problem(pc->cells_x, pc->cells_v);
    gp_pi_opts o;
    gp_pi_opts_default(&o);
    snprintf(o.scheme, sizeof o.scheme, "%s", pc->scheme);
    double T = gp_model_period(&pb.model);
    o.dt = T / 12.0;
    double times[1] = {40.0 * T};
    gp_pi_outputs po;
    memset(&po, 0, sizeof po);
    po.t_end = 40.0 * T;
    po.n_times = 1;
    po.times = times;
    po.display_nx = NX, po.display_nv = NV;
    gp_result r;
    gp_error err;
    double w0 = bench_wall(), c0 = bench_cpu();
    if (gp_pi_run(&pb, &o, &po, NULL, &r, NULL, &err) != GP_OK) {
        fprintf(stderr, "bench_accuracy: %s: %s\n", pc->scheme, err.message);
        return 1;
    }
    m->wall = bench_wall() - w0;
    m->cpu = bench_cpu() - c0;
    const gp_display *d = &pc->ref->d;
    double cell = (d->x_hi - d->x_lo) / NX * (d->v_hi - d->v_lo) / NV;
    m->l1 = gp_density_l1(r.frames[0].joint, pc->ref->joint, (size_t)NX * NV, cell);
    m->points = r.n_native;
    m->rss = bench_maxrss_mib();
    gp_result_free(&r);
    return 0;
}

static int run_mc(void *arg, void *out) {
    (void)arg;
    measured *m = out;
    gp_mc_opts o;
    gp_mc_opts_default(&o);
    o.model = bench_c3a_model();
    o.D = bench_c3a_D;
    o.mean[0] = 1.1;
    o.var[0] = o.var[1] = 0.04;
    o.display = (gp_display){NX, NV, -1.8, 3.2, -1.8, 1.8};
    double T = gp_model_period(&o.model);
    o.dt = T / 1000.0;
    o.samples = MC_TIMING_SAMPLES;
    double out_t[1] = {40.0 * T};
    o.output = out_t;
    o.n_output = 1;
    gp_result r;
    gp_error err;
    double w0 = bench_wall(), c0 = bench_cpu();
    if (gp_mc_run(&o, NULL, &r, NULL, &err) != GP_OK) {
        fprintf(stderr, "bench_accuracy: mc: %s\n", err.message);
        return 1;
    }
    double scale = 1e6 / (double)MC_TIMING_SAMPLES;
    m->wall = scale * (bench_wall() - w0);
    m->cpu = scale * (bench_cpu() - c0);
    m->rss = bench_maxrss_mib();
    gp_result_free(&r);
    return 0;
}

int main(int argc, char **argv) {
    const char *dir = argc > 1 ? argv[1] : "out/bench/mcref";
    printf("## Equal accuracy, PI against Monte Carlo (bench_accuracy): %d cores\n\n",
           omp_get_num_procs());
    reference ref;
    if (load_reference(dir, &ref) != 0) {
        printf("No Monte Carlo reference in %s (needs c3a_seed1.h5 and c3a_seed2.h5 ...):\n"
               "make it once with `bash bench/run.sh --reference BUILD_DIR` (130 s of CPU per seed).\n",
               dir);
        return 0;
    }
    measured mc;
    if (bench_in_child_out(run_mc, NULL, &mc, sizeof mc) != 0)
        return 1;
    printf("C3a at 40T, joint density on 100 x 72 bins. Reference: Monte Carlo with %d x 1e6\n"
           "samples (seeds 2..%d, cached in %s; the target is 1e7: what fits here).\n"
           "Monte Carlo with 1e6 samples (seed 1): L1 = %.4f to the reference (%.4f of it\n"
           "expected from the standard errors of both alone), %.0f s wall, %.0f s CPU\n"
           "(a run of %ld samples here, times %.0f; peak memory %.0f MiB).\n\n",
           ref.seeds - 1, ref.seeds, dir, ref.l1_target, ref.l1_floor, mc.wall, mc.cpu,
           MC_TIMING_SAMPLES, 1e6 / MC_TIMING_SAMPLES, mc.rss);
    printf("| scheme | cells | points | L1 to reference | reaches MC 1e6 | wall s | CPU s | "
           "MC wall / PI wall | MC CPU / PI CPU | RSS MiB |\n");
    printf("|---|---|---|---|---|---|---|---|---|---|\n");
    pi_case cases[] = {
        {"spline", 24, 17, &ref},      {"spline", 34, 24, &ref},      {"spline", 39, 28, &ref},
        {"spline", 44, 31, &ref},      {"spline", 49, 35, &ref},      {"spline", 74, 53, &ref},
        {"spline", 99, 71, &ref},      {"closed-form", 25, 18, &ref}, {"closed-form", 50, 36, &ref},
        {"closed-form", 60, 43, &ref}, {"closed-form", 70, 50, &ref}, {"closed-form", 75, 54, &ref},
        {"closed-form", 100, 72, &ref},
    };
    int n_cases = (int)(sizeof cases / sizeof cases[0]);
    int status = 0;
    const char *best_scheme = NULL;
    double best_wall = INFINITY, best_cpu = INFINITY;
    int done_scheme = 0;
    for (int i = 0; i < n_cases; i++) {
        if (i > 0 && strcmp(cases[i].scheme, cases[i - 1].scheme) != 0)
            done_scheme = 0;
        if (done_scheme)
            continue; /* finer grids of a scheme that has reached the target */
        measured m;
        if (bench_in_child_out(run_pi, &cases[i], &m, sizeof m) != 0) {
            status = 1;
            continue;
        }
        int reaches = m.l1 <= ref.l1_target;
        printf("| %s | %d x %d | %d | %.4f | %s | %.2f | %.2f | %.0f | %.0f | %.0f |\n",
               cases[i].scheme, cases[i].cells_x, cases[i].cells_v, m.points, m.l1,
               reaches ? "yes" : "no", m.wall, m.cpu, mc.wall / m.wall, mc.cpu / m.cpu, m.rss);
        fflush(stdout);
        if (reaches) {
            done_scheme = 1;
            if (m.wall < best_wall) {
                best_wall = m.wall;
                best_cpu = m.cpu;
                best_scheme = cases[i].scheme;
            }
        }
    }
    if (best_scheme)
        printf("\nEqual accuracy: PI (%s) is %.0fx faster than Monte Carlo by wall time, %.0fx by "
               "CPU time (target 100x).\n",
               best_scheme, mc.wall / best_wall, mc.cpu / best_cpu);
    else
        printf("\nNo PI grid tried reached the L1 distance of Monte Carlo with 1e6 samples.\n");
    free(ref.joint);
    free(ref.mc1e6);
    return status;
}
