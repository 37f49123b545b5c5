/* The planned split step of a nonlinear model (gearpi/nd_split.h): its passes and the
 * kick tables of a phase, shared by the planner (split.c) and the executor (split_run.c).
 * Internal. */
#ifndef GEARPI_ND_SPLIT_IMPL_H
#define GEARPI_ND_SPLIT_IMPL_H

#include "gearpi/nd_split.h"

#define SPLIT_TERMS 8 /* kick terms one composed pass may carry */

typedef enum { SPLIT_MAP, SPLIT_GAUSS } split_kind;

/* A pass: map p_new(z) = gain P(alpha z_a + off) along axis a, where
 * off = beta0 + sum_j coef[j] z_j + sum_t kw[t] table_{slot[t]}(z) (axis units), or the
 * convolution along a with the kernel G[0 .. 2K] (node units, sd sigma). */
typedef struct split_pass {
    split_kind kind;
    int axis;
    double alpha, gain, beta0;
    double coef[GP_ND_MAX_DIM];
    int nk;
    int slot[SPLIT_TERMS];
    double kw[SPLIT_TERMS];
    unsigned reads; /* coordinates the offset reads */
    double sigma;
    int K;
    double *G; /* owned */
} split_pass;

/* A kick slot: row `row`'s displacement over the first (half 0) or second (half 1) half
 * of the step, tabulated over the nodes of its mask: index sum_a i_a tstride[a] (0 for the
 * coordinates outside the mask). */
typedef struct split_slot {
    int row, half;
    unsigned reads;
    long tstride[GP_ND_MAX_DIM];
    long size;
} split_slot;

struct gp_nd_split {
    gp_nd_grid grid;
    gp_nd_split_model model;
    double h;
    int threads;
    int n_pass;
    split_pass pass[7 * GP_ND_MAX_DIM + 1];
    int n_slot;
    split_slot slot[2 * GP_ND_MAX_DIM];
    long np_max;  /* padded fiber length of the widest pass */
    double **buf; /* per thread: 3 buffers of np_max x GP_ND_LANES doubles */
};

struct gp_nd_split_phase {
    double t0;
    int n_slot;
    double *table[2 * GP_ND_MAX_DIM]; /* owned */
};

#endif
