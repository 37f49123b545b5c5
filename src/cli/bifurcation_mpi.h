/* The MPI side of gearpi bifurcation (bifurcation_mpi.c): rank 0 follows the branches and
 * sends their records to every rank; each rank computes the tasks t with t % size == rank
 * (gp_bifurcation_compute's part); rank 0 collects the results. Tasks are independent, so
 * the split does not change a bit. Without MPI (or on one process) these do nothing. MPI
 * itself is started and ended by gp_sweep_mpi_begin / _end (sweep_mpi.h). */
#ifndef GEARPI_CLI_BIFURCATION_MPI_H
#define GEARPI_CLI_BIFURCATION_MPI_H

#include "gearpi/bifurcation.h"

/* Rank 0's status and branch records (b->det) to every rank; every rank calls it. On the
 * other ranks *status becomes rank 0's. */
void gp_bif_mpi_share_branches(gp_bifurcation *b, int *status, int size);

/* The results of the other ranks' tasks into rank 0's b (their states, exponents, spreads
 * and stroboscopic states); every rank calls it. *n_failed and *status (each rank's counts
 * and first nonzero status) are combined on rank 0. */
void gp_bif_mpi_collect(gp_bifurcation *b, long *n_failed, int *status, int rank, int size);

/* The density peaks and noisy exponents (b->peaks, b->peaks_state, b->noisy) of the values i % size == rank of the other
 * ranks into rank 0's b; every rank calls it; counts and status combined as above. */
void gp_bif_mpi_collect_peaks(gp_bifurcation *b, long *n_failed, int *status, int rank,
                              int size);

#endif
