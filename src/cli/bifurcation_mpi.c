/* MPI for gearpi bifurcation (bifurcation_mpi.h): a static split of the tasks (t % size),
 * the branch records broadcast from rank 0, the results sent back to it (MPI-3.1
 * point-to-point and MPI_Bcast). The tasks differ in cost (chaotic ones take more steps),
 * but interleaving by t spreads the values of every direction over all ranks. */
#include "cli/bifurcation_mpi.h"

#include <stdlib.h>
#include <string.h>

#ifdef GP_HAVE_MPI
#include <mpi.h>
#endif

enum { TAG_HEAD = 11, TAG_DATA = 12 };

void gp_bif_mpi_share_branches(gp_bifurcation *b, int *status, int size) {
#ifdef GP_HAVE_MPI
    if (size < 2)
        return;
    MPI_Bcast(status, 1, MPI_INT, 0, MPI_COMM_WORLD);
    if (*status == 0)
        MPI_Bcast(b->det, 2 * b->n_values * GP_SWEEP_MAX_BRANCHES * GP_SWEEP_DET_COUNT,
                  MPI_DOUBLE, 0, MPI_COMM_WORLD);
#else
    (void)b, (void)status, (void)size;
#endif
}

void gp_bif_mpi_collect(gp_bifurcation *b, long *n_failed, int *status, int rank, int size) {
#ifdef GP_HAVE_MPI
    if (size < 2)
        return;
    const long T = b->n_tasks, P = b->points;
    const int d = b->dim;
    /* per task: index, state, d exponents, spread, period, points x d states */
    const long per = 4 + d + P * d;
    double *buf = malloc((size_t)T * per * sizeof *buf);
    if (rank != 0) {
        long head[3] = {*n_failed, *status, buf ? 1 : 0};
        MPI_Send(head, 3, MPI_LONG, 0, TAG_HEAD, MPI_COMM_WORLD);
        if (buf) {
            long n = 0;
            for (long t = rank; t < T; t += size) {
                double *m = buf + n * per;
                m[0] = (double)t;
                m[1] = (double)b->state[t];
                memcpy(m + 2, b->lambda + t * d, (size_t)d * sizeof *m);
                m[2 + d] = b->spread[t];
                m[3 + d] = (double)b->period[t];
                memcpy(m + 4 + d, b->strobe + t * P * d, (size_t)(P * d) * sizeof *m);
                n++;
            }
            MPI_Send(&n, 1, MPI_LONG, 0, TAG_DATA, MPI_COMM_WORLD);
            MPI_Send(buf, (int)(n * per), MPI_DOUBLE, 0, TAG_DATA, MPI_COMM_WORLD);
        }
        free(buf);
        return;
    }
    for (int src = 1; src < size; src++) {
        long head[3];
        MPI_Recv(head, 3, MPI_LONG, src, TAG_HEAD, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        *n_failed += head[0];
        if (*status == 0 && head[1] != 0)
            *status = (int)head[1];
        if (!head[2]) {
            if (*status == 0)
                *status = -1; /* that rank ran out of memory */
            continue;
        }
        long n = 0;
        MPI_Recv(&n, 1, MPI_LONG, src, TAG_DATA, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        double *in = buf ? buf : malloc((size_t)n * per * sizeof *in);
        MPI_Recv(in, (int)(n * per), MPI_DOUBLE, src, TAG_DATA, MPI_COMM_WORLD,
                 MPI_STATUS_IGNORE);
        for (long k = 0; k < n; k++) {
            const double *m = in + k * per;
            const long t = (long)m[0];
            if (t < 0 || t >= T)
                continue;
            b->state[t] = (int)m[1];
            memcpy(b->lambda + t * d, m + 2, (size_t)d * sizeof *m);
            b->spread[t] = m[2 + d];
            b->period[t] = (int)m[3 + d];
            memcpy(b->strobe + t * P * d, m + 4 + d, (size_t)(P * d) * sizeof *m);
        }
        if (in != buf)
            free(in);
    }
    free(buf);
#else
    (void)b, (void)n_failed, (void)status, (void)rank, (void)size;
#endif
}

void gp_bif_mpi_collect_peaks(gp_bifurcation *b, long *n_failed, int *status, int rank,
                              int size) {
#ifdef GP_HAVE_MPI
    if (size < 2)
        return;
    enum { TAG_PEAKS = 13 };
    if (rank != 0) {
        long head[2] = {*n_failed, *status};
        MPI_Send(head, 2, MPI_LONG, 0, TAG_HEAD, MPI_COMM_WORLD);
        if (*status != 0 || !b->peaks)
            return;
        for (int i = rank; i < b->n_values; i += size) {
            MPI_Send(&b->peaks_state[i], 1, MPI_INT, 0, TAG_PEAKS, MPI_COMM_WORLD);
            MPI_Send(&b->peaks[i], (int)sizeof b->peaks[i], MPI_BYTE, 0, TAG_PEAKS,
                     MPI_COMM_WORLD);
            MPI_Send(&b->noisy[2 * i], 2, MPI_DOUBLE, 0, TAG_PEAKS, MPI_COMM_WORLD);
        }
        return;
    }
    for (int src = 1; src < size; src++) {
        long head[2];
        MPI_Recv(head, 2, MPI_LONG, src, TAG_HEAD, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        *n_failed += head[0];
        if (head[1] != 0) {
            if (*status == 0)
                *status = (int)head[1];
            continue;
        }
        for (int i = src; i < b->n_values; i += size) {
            MPI_Recv(&b->peaks_state[i], 1, MPI_INT, src, TAG_PEAKS, MPI_COMM_WORLD,
                     MPI_STATUS_IGNORE);
            MPI_Recv(&b->peaks[i], (int)sizeof b->peaks[i], MPI_BYTE, src, TAG_PEAKS,
                     MPI_COMM_WORLD, MPI_STATUS_IGNORE);
            MPI_Recv(&b->noisy[2 * i], 2, MPI_DOUBLE, src, TAG_PEAKS, MPI_COMM_WORLD,
                     MPI_STATUS_IGNORE);
        }
    }
#else
    (void)b, (void)n_failed, (void)status, (void)rank, (void)size;
#endif
}
