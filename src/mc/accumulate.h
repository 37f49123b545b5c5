/* On-the-fly statistics of the Monte Carlo samples at the output times (accumulate.c):
 * memory proportional to outputs x (bins + chunks), independent of the sample count, and
 * results independent of the thread count. Private to src/mc. */
#ifndef GEARPI_MC_ACCUMULATE_H
#define GEARPI_MC_ACCUMULATE_H

#include <stddef.h>
#include <stdint.h>

#include "gearpi/error.h"
#include "gearpi/result.h"

typedef struct gp_mc_chunk_acc {
    int have_shift;
    double shift[2]; /* (x, v) the power sums are taken about */
    long n_in;       /* samples inside the box */
    long region[GP_N_REGIONS];
    double s[5][5]; /* s[i][k] = sum (x - shift_x)^i (v - shift_v)^k, i + k <= 4 */
} gp_mc_chunk_acc;

typedef struct gp_mc_acc {
    gp_display box;
    double back; /* back-side contact below x = back (-1 by gp_mc_acc_create; -coast) */
    int n_out, n_chunks;
    size_t n_bins;
    uint64_t *hist;          /* n_out x n_bins counts, updated atomically */
    gp_mc_chunk_acc *chunks; /* n_out x n_chunks */
} gp_mc_acc;

/* Allocate zeroed accumulators. */
gp_status gp_mc_acc_create(gp_mc_acc *a, const gp_display *box, int n_out, int n_chunks,
                           gp_error *err);
void gp_mc_acc_free(gp_mc_acc *a);

/* Add the n samples (x, v) of one block to output out of chunk `chunk`, leaving out those
 * with skip[j] != 0 (skip may be NULL). The blocks of a chunk must be added in their order
 * by one thread; different chunks may run in parallel. */
void gp_mc_acc_block(gp_mc_acc *a, int out, int chunk, const double *x, const double *v,
                     const int8_t *skip, int n);

/* Merge the chunks in order and fill frame f (arrays allocated, with standard errors) for
 * a run of `samples` samples. */
void gp_mc_acc_frame(const gp_mc_acc *a, int out, long samples, gp_frame *f);

#endif
