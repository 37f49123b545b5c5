/* The point loop of gearpi sweep, on one process or shared among MPI ranks (sweep_mpi.c):
 * rank 0 hands out point indices one at a time from a work queue (dynamic balancing: points
 * differ in cost), computes points itself between serving the others (through the
 * progress callback of its own point), receives the records and stores them; with one
 * process, or without MPI, the same loop runs every point in order. */
#ifndef GEARPI_CLI_SWEEP_MPI_H
#define GEARPI_CLI_SWEEP_MPI_H

#include "gearpi/error.h"
#include "gearpi/progress.h"
#include "gearpi/sweep.h"

typedef struct gp_sweep_runner {
    void *ctx;
    /* any rank: compute point index with the attractors att; poll is the progress to hand
     * to the computation (it serves the other ranks and asks to stop on a signal); *cost
     * gets the wall seconds */
    gp_status (*compute)(void *ctx, long index, const gp_sweep_attractors *att,
                         const gp_progress *poll, double *record, double *cost, gp_error *err);
    /* rank 0: the attractors of point index */
    void (*attractors)(void *ctx, long index, gp_sweep_attractors *att);
    /* rank 0: a finished point (computed by rank): status GP_OK with its record, or the
     * status and message of its failure (record then unused) */
    gp_status (*store)(void *ctx, long index, gp_status status, const char *message,
                       const double *record, double cost, int rank, gp_error *err);
    /* any rank: nonzero once the run should stop (a signal) */
    int (*stop)(void *ctx);
} gp_sweep_runner;

/* Start MPI if this process was launched by mpirun (the environment says so); *rank and
 * *size are 0 and 1 otherwise (and without MPI in the build). Returns 0, or -1 with a
 * message on stderr. */
int gp_sweep_mpi_begin(int *argc, char ***argv, int *rank, int *size);

/* Run the points todo[0..n_todo-1] (rank 0's list; ignored on the others), at most
 * max_points of them (<= 0: all): every rank must call it. master_computes: rank 0 also
 * computes points (serving the others between the periods of its own point); 0: it only
 * hands out and stores (for many ranks, where its own points would delay its answers). A
 * point whose computation fails (other than by a stop) is stored as failed and the run
 * goes on. Returns GP_OK when every handed out point was stored, GP_ERR_INTERRUPTED after a
 * stop, or the first error of a store (the other ranks finish their point and stop).
 * *computed (rank 0) counts the points stored, failed ones included. */
gp_status gp_sweep_mpi_run(const gp_sweep_runner *r, const long *todo, long n_todo,
                           long max_points, int master_computes, int rank, int size,
                           long *computed, gp_error *err);

/* Finish MPI if it was started. */
void gp_sweep_mpi_end(void);

/* 1 if the build has MPI. */
int gp_sweep_mpi_available(void);

#endif
