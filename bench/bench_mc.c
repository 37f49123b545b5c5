/* Benchmark of the Monte Carlo engine: sample-steps per second for the source cases C3a
 * (piecewise, S0 = r), C3b (piecewise, two attractors) and C4 (rattle, s = 0.9) at the step
 * T/1000, with one thread and with all threads, and the wall time that 1e6 samples over
 * the case's whole horizon (40T, 30T, 30T) take at the measured speed. Prints a markdown
 * table. bench_mc --full runs the 1e6-sample cases themselves (minutes).
 * bench_mc --numpy SAMPLES,STEPS,WALL_S,CPU_S (a run of bench/numpy_euler.py on C3a,
 * measured by bench/run.sh in the same run) adds that row and the ratios to it. Last, the
 * speed of one deterministic rattle trajectory (gp_model_flow). */
#include <omp.h>
#include <stdio.h>
#include <string.h>

#include "gearpi/mc.h"
#include "gearpi/model.h"
#include "timing.h"

static const double two_pi = 6.28318530717958647692;

typedef struct bench_case {
    const char *name;
    gp_mc_opts o;
    double horizon; /* periods of the reference experiment */
} bench_case;

/* numpy Euler on C3a: sample-steps per wall and per CPU second (0: not measured) */
static double numpy_samples, numpy_steps, numpy_wall = 0.0, numpy_cpu = 0.0;

/* One run, in its own process (bench_in_child_out): the case, samples, periods and
 * threads in, the rates out. */
typedef struct mc_run {
    const bench_case *bc;
    long samples;
    double periods;
    int threads;
} mc_run;
typedef struct mc_rates {
    double wall_rate, cpu_rate;
    int threads;
} mc_rates;

static int run_child(void *arg, void *result) {
    const mc_run *a = arg;
    const bench_case *bc = a->bc;
    long samples = a->samples;
    double periods = a->periods;
    int threads = a->threads;
    gp_mc_opts o = bc->o;
    o.samples = samples;
    o.threads = threads;
    const double T = gp_model_period(&o.model);
    double out[1] = {periods * T};
    o.output = out;
    o.n_output = 1;
    gp_result r;
    gp_mc_stats st;
    gp_error err;
    const double cpu0 = bench_cpu();
    const gp_status status = gp_mc_run(&o, NULL, &r, &st, &err);
    const double cpu = bench_cpu() - cpu0;
    if (status != GP_OK) {
        fprintf(stderr, "bench_mc: %s: %s\n", bc->name, err.message);
        return 1;
    }
    const double rate = st.sample_steps / st.seconds;
    const double full = 1e6 * bc->horizon * (T / o.dt) / rate;
    mc_rates *res = result;
    res->wall_rate = rate;
    res->cpu_rate = st.sample_steps / cpu;
    res->threads = st.threads;
    char ratio[64] = "";
    if (numpy_wall > 0.0 && numpy_cpu > 0.0 && strcmp(bc->name, "C3a") == 0)
        snprintf(ratio, sizeof ratio, "%.1f | %.1f", rate / numpy_wall,
                 st.sample_steps / cpu / numpy_cpu);
    else
        snprintf(ratio, sizeof ratio, " | ");
    printf("| %s | %s | %ld | %.0f | %d | %.2f | %.3g | %.2f | %.3g | %.2f | %.0f (%gT) | %s | "
           "%.0f |\n",
           bc->name, gp_model_type_name(o.model.type), samples, periods * T / o.dt, st.threads,
           st.seconds, rate, cpu, st.sample_steps / cpu,
           100.0 * (double)st.event_steps / st.sample_steps, full, bc->horizon, ratio,
           bench_maxrss_mib());
    fflush(stdout);
    gp_result_free(&r);
    return 0;
}

static double c3a_wall_rate, c3a_cpu_rate; /* C3a with all threads (for the target line) */
static int c3a_threads;

static void run(const bench_case *bc, long samples, double periods, int threads) {
    mc_run a = {bc, samples, periods, threads};
    mc_rates res;
    if (bench_in_child_out(run_child, &a, &res, sizeof res) != 0)
        return;
    if (strcmp(bc->name, "C3a") == 0 && res.threads >= c3a_threads) {
        c3a_threads = res.threads;
        c3a_wall_rate = res.wall_rate;
        c3a_cpu_rate = res.cpu_rate;
    }
}

/* One deterministic C4 trajectory (rattle, alpha 0.05, f0 0.1, f1 0.3) from (0, 0.5) to
 * t = 300 in 3000 calls of gp_model_flow, for restitution 0.9 and 0.8 (0.8: chatter and
 * sticking): the wall time of the event-driven flow (formerly a bound of 1 s in
 * tests/test_flow.c, which now checks only its correctness). Best of 3. */
static void flow_rows(void) {
    printf("\nDeterministic flow (gp_model_flow, one thread): C4 from (0, 0.5) to t = 300 in\n"
           "3000 calls, best of 3.\n\n");
    printf("| restitution | wall s | steps | impacts | stick events |\n|---|---|---|---|---|\n");
    for (int k = 0; k < 2; k++) {
        const double r = k == 0 ? 0.9 : 0.8;
        gp_model m = {.type = GP_MODEL_RATTLE, .omega = 1.0, .alpha = 0.05, .f0 = 0.1,
                      .f1 = 0.3, .restitution = r};
        gp_flow_opts o;
        gp_flow_opts_default(&o);
        double best = 1e300;
        long steps = 0;
        int impacts = 0, sticks = 0, ok = 1;
        for (int rep = 0; rep < 3; rep++) {
            gp_state s = {.x = 0.0, .v = 0.5};
            steps = 0, impacts = 0, sticks = 0;
            double t0 = bench_wall();
            for (int i = 0; i < 3000 && ok; i++) {
                gp_flow_record rec;
                ok = gp_model_flow(&m, &o, 0.1 * i, 0.1 * (i + 1), &s, &rec, NULL) == GP_OK;
                steps += rec.steps;
                impacts += rec.impacts;
                sticks += rec.stick_events;
            }
            double el = bench_wall() - t0;
            best = el < best ? el : best;
        }
        if (ok)
            printf("| %.1f | %.4f | %ld | %d | %d |\n", r, best, steps, impacts, sticks);
        else
            printf("| %.1f | failed | | | |\n", r);
    }
}

int main(int argc, char **argv) {
    int full = 0;
    for (int a = 1; a < argc; a++) {
        if (strcmp(argv[a], "--full") == 0)
            full = 1;
        else if (strcmp(argv[a], "--numpy") == 0 && a + 1 < argc &&
                 sscanf(argv[a + 1], "%lf,%lf,%lf,%lf", &numpy_samples, &numpy_steps,
                        &numpy_wall, &numpy_cpu) == 4 &&
                 numpy_wall > 0.0 && numpy_cpu > 0.0)
            a++;
        else {
            fprintf(stderr, "usage: bench_mc [--full] [--numpy SAMPLES,STEPS,WALL_S,CPU_S]\n");
            return 2;
        }
    }
    double numpy_n = numpy_samples * numpy_steps;
    if (numpy_cpu > 0.0) { /* from seconds to rates */
        numpy_wall = numpy_n / numpy_wall;
        numpy_cpu = numpy_n / numpy_cpu;
    }
    bench_case c3a = {.name = "C3a", .horizon = 40};
    gp_mc_opts_default(&c3a.o);
    c3a.o.model = (gp_model){.type = GP_MODEL_PIECEWISE,
                             .omega = 0.85,
                             .f0 = 0.4,
                             .f1 = 0.1,
                             .alpha = 0.1,
                             .kappa1 = 1.2,
                             .kappa2 = 0.8,
                             .duty = 0.5};
    c3a.o.D = two_pi * 0.0009;
    c3a.o.mean[0] = 1.1;
    c3a.o.var[0] = c3a.o.var[1] = 0.04;
    c3a.o.display = (gp_display){100, 72, -1.8, 3.2, -1.8, 1.8};
    c3a.o.dt = two_pi / 0.85 / 1000.0;

    bench_case c3b = c3a;
    c3b.name = "C3b";
    c3b.horizon = 30;
    c3b.o.model.omega = 0.75;
    c3b.o.D = two_pi * 0.0004;
    c3b.o.dt = two_pi / 0.75 / 1000.0;

    bench_case c4 = {.name = "C4", .horizon = 30};
    gp_mc_opts_default(&c4.o);
    c4.o.model = (gp_model){.type = GP_MODEL_RATTLE,
                            .omega = 1.0,
                            .f0 = 0.1,
                            .f1 = 0.3,
                            .alpha = 0.05,
                            .restitution = 0.9};
    c4.o.D = 0.005;
    c4.o.mean[1] = 0.5;
    c4.o.var[0] = c4.o.var[1] = 0.01;
    c4.o.display = (gp_display){80, 120, -1.0, 1.0, -1.5, 1.5};
    c4.o.dt = two_pi / 1000.0;

    const int all = omp_get_max_threads();
    printf("## Monte Carlo (bench_mc): %d cores\n\n", omp_get_num_procs());
    printf("Step T/1000. sample-steps/s: samples x steps / wall time; per CPU s: the same per\n"
           "second of CPU time summed over the threads (what one free core does; on a shared\n"
           "machine the wall-time figure is lower); events: share of the sample-steps that took\n"
           "the event path (crossings, impacts); 1e6 samples: the wall time of the reference\n"
           "experiment (1e6 samples over its horizon) at the measured wall-time speed; vs numpy:\n"
           "the ratio to a vectorised numpy Euler loop on C3a (bench/numpy_euler.py, same case,\n"
           "step and sample count, one thread, measured just before), by wall and by CPU time;\n"
           "RSS: peak resident memory of the run (each run is its own process).\n\n");
    printf("| case | model | samples | steps | threads | wall s | sample-steps/s | CPU s | "
           "per CPU s | events %% | 1e6 samples, s | vs numpy (wall) | vs numpy (CPU) | RSS MiB |\n");
    printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    if (numpy_wall > 0.0)
        printf("| C3a | numpy Euler | %.0f | %.0f | 1 | %.2f | %.3g | %.2f | %.3g | | | 1 | 1 | |\n",
               numpy_samples, numpy_steps, numpy_n / numpy_wall, numpy_wall, numpy_n / numpy_cpu,
               numpy_cpu);
    const bench_case *cases[] = {&c3a, &c3b, &c4};
    for (int i = 0; i < 3; i++) {
        if (full) {
            run(cases[i], 1000000, cases[i]->horizon, all);
            continue;
        }
        run(cases[i], 50000, 5.0, 1);
        if (all > 1)
            run(cases[i], 100000, 5.0, all);
    }
    flow_rows();
    if (c3a_threads > 0)
        printf("\nTarget: 5e8 sample-steps/s on 2 cores for the piecewise model. C3a on %d\n"
               "threads: %.3g by wall time here; %.3g per CPU second, i.e. %.3g on %d free cores.\n",
               c3a_threads, c3a_wall_rate, c3a_cpu_rate, c3a_cpu_rate * omp_get_num_procs(),
               omp_get_num_procs());
    return 0;
}
