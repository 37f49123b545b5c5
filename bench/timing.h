/* Helpers shared by the benchmarks (header only: every bench/bench_*.c is its own
 * program): wall and CPU clocks, peak resident memory, one measurement in a child
 * process (so that its ru_maxrss is its own), and the C3a case of MODELS.md §2.2 as plain
 * structs. Benchmarks are not part of the library and may print. */
#ifndef GEARPI_BENCH_TIMING_H
#define GEARPI_BENCH_TIMING_H

#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "gearpi/model.h"

static const double bench_two_pi = 6.28318530717958647692;

/* Wall time, seconds (OpenMP's clock). */
static inline double bench_wall(void) { return omp_get_wtime(); }

/* CPU time of the process summed over its threads, seconds. */
static inline double bench_cpu(void) {
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Peak resident memory of this process so far, MiB (Linux: ru_maxrss in KiB). */
static inline double bench_maxrss_mib(void) {
    struct rusage ru;
    if (getrusage(RUSAGE_SELF, &ru) != 0)
        return -1.0;
    return (double)ru.ru_maxrss / 1024.0;
}

/* Run fn(arg) in a child process and wait for it; the child prints its own row (with its
 * own peak memory) and its stdout is flushed before it exits. The parent must not have
 * started OpenMP threads (a forked child only gets the calling thread). Returns the
 * child's exit status, or -1 if it could not be run or was killed. */
static inline int bench_in_child(int (*fn)(void *), void *arg) {
    fflush(stdout);
    fflush(stderr);
    pid_t pid = fork();
    if (pid < 0)
        return -1;
    if (pid == 0) {
        int rc = fn(arg);
        fflush(stdout);
        fflush(stderr);
        _exit(rc);
    }
    int status = 0;
    if (waitpid(pid, &status, 0) != pid)
        return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/* The same, and the child's fn(arg, out) fills `size` bytes of out, passed back to the
 * parent's out through a pipe (size <= 4096, so the write never blocks). Returns as
 * bench_in_child; out is filled only if the child exits with 0. */
static inline int bench_in_child_out(int (*fn)(void *, void *), void *arg, void *out,
                                     size_t size) {
    int fd[2];
    if (size > 4096 || pipe(fd) != 0)
        return -1;
    fflush(stdout);
    fflush(stderr);
    pid_t pid = fork();
    if (pid < 0) {
        close(fd[0]);
        close(fd[1]);
        return -1;
    }
    if (pid == 0) {
        close(fd[0]);
        int rc = fn(arg, out);
        if (rc == 0 && write(fd[1], out, size) != (ssize_t)size)
            rc = 1;
        close(fd[1]);
        fflush(stdout);
        fflush(stderr);
        _exit(rc);
    }
    close(fd[1]);
    int status = 0;
    pid_t w = waitpid(pid, &status, 0);
    int rc = (w == pid && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
    if (rc == 0 && read(fd[0], out, size) != (ssize_t)size)
        rc = -1;
    close(fd[0]);
    return rc;
}

/* C3a (MODELS.md §2.2, examples/c3a.ini): Omega = 0.85, S0 = r = 0.0009 (D = 2 pi r). */
static inline gp_model bench_c3a_model(void) {
    return (gp_model){.type = GP_MODEL_PIECEWISE, .omega = 0.85, .f0 = 0.4, .f1 = 0.1,
                      .alpha = 0.1, .kappa1 = 1.2, .kappa2 = 0.8, .duty = 0.5};
}
static const double bench_c3a_D = 6.28318530717958647692 * 0.0009;

#endif
