/* The sparse step operator of path integration: one step t_{n-1} -> t_n is
 *     p_n[i] = sum_j W[i][j] p_{n-1}[j]
 * over the grid points (MODELS.md §3), stored in compressed sparse rows (row i = target point).
 * A scheme builds W by contributing entries (target i, source j, weight W_ij) from
 * independent work items (a source point, a target point, anything the scheme likes);
 * gp_op_build runs the items in parallel (OpenMP) and assembles the rows so that the
 * result is bit-identical for any thread count: items are grouped in fixed chunks, each
 * chunk's entries are kept in item order, and each row is summed by one thread in that
 * order (no atomics on floats). Duplicate (i, j) entries are summed.
 *
 * For a Gaussian source scheme (MODELS.md §3.1, 3.2) with source weights w_j the entry is
 * W_ij = q(X_i | X_j) w_j. Private to the path-integration engine. */
#ifndef GEARPI_PI_OPERATOR_H
#define GEARPI_PI_OPERATOR_H

#include "gearpi/error.h"

/* Where the entries of one chunk of work items go (opaque; owned by gp_op_build). */
typedef struct gp_op_sink gp_op_sink;

/* Add W[target][source] += weight. Indices are grid point indices in [0, n).
 * Returns GP_ERR_INVALID for an index out of range or a non-finite weight, GP_ERR_NOMEM
 * if the entry cannot be stored. Only called from within an item function. */
gp_status gp_op_add(gp_op_sink *sink, int target, int source, double weight);

/* Several entries with one source (e.g. a Gaussian column): W[target[s]][source] += weight[s]. */
gp_status gp_op_add_column(gp_op_sink *sink, int source, int count, const int *target,
                           const double *weight);

/* Record the quadrature mass of source's whole (untruncated-by-the-box) transition density
 * over the grid's point pattern continued beyond the box: sum over the pattern of
 * w_i q(X_i | X_source) within the truncation radius. Normalisation divides the column by
 * it, which corrects the quadrature and truncation error without putting back the mass
 * that leaves the box. Returns GP_ERR_INVALID for a bad index or a value that is not
 * finite and positive. Optional: columns without it are not normalised. */
gp_status gp_op_set_column_total(gp_op_sink *sink, int source, double total);

/* A scheme's work item: contribute the entries of item `item` (0 <= item < n_items) to sink.
 * Called concurrently from several threads with different items: it may only read ctx.
 * On failure it returns a status with a message in err (a per-chunk error). */
typedef gp_status (*gp_op_item_fn)(const void *ctx, long item, gp_op_sink *sink, gp_error *err);

/* W in compressed sparse rows; within a row, entries are in ascending source index. */
typedef struct gp_op {
    int n;          /* points: W is n x n */
    long nnz;       /* stored entries */
    long *row_ptr;  /* n + 1 offsets into col/val */
    int *col;       /* source index of each entry */
    double *val;    /* weight of each entry */
    double *col_total; /* n: value of gp_op_set_column_total per source, NaN where not set */
} gp_op;

/* Build W over n points from n_items items of fn (threads <= 0: the OpenMP default).
 * Entries whose accumulated weight is exactly zero are kept (they cost nothing to drop
 * later, and dropping them would make the pattern depend on rounding). On error the
 * error of the lowest failing item is returned (deterministic) and op is left zeroed. */
gp_status gp_op_build(gp_op *op, int n, long n_items, gp_op_item_fn fn, const void *ctx,
                      int threads, gp_error *err);

/* Fraction of the mass at each source point that W delivers to the grid:
 * out[j] = (sum_i w[i] W_ij) / w[j], with w the quadrature weights of the points (n each).
 * 1 - out[j] is the mass dropped from source j (truncation of q, exit from the box,
 * quadrature error). Serial, fixed order. */
void gp_op_column_mass(const gp_op *op, const double *w, double *out);

/* Scale column j by s[j] (s has n entries): W_ij *= s[j]. Used to normalise q per source
 * point (s[j] = 1 / out[j] of gp_op_column_mass). */
void gp_op_scale_columns(gp_op *op, const double *s, int threads);

/* p_out = W p_in (n each, distinct arrays); rows in parallel, each summed in a fixed order
 * (threads > 0: that many; <= 0: the OpenMP default, one thread for small operators). */
void gp_op_apply(const gp_op *op, const double *p_in, double *p_out, int threads);

/* The row kernels of the sparse products, shared by gp_op_apply and the spline scheme's
 * product (spline_apply.c). Each sums in an order fixed at compile time, so a row's value
 * does not depend on the thread that computes it. */

/* sum over e in [begin, end) of val[e] * x[col[e]] (an OpenMP SIMD reduction: gathers of x). */
double gp_op_row_gather(const double *val, const int *col, long begin, long end,
                        const double *x);

/* One row stored as runs of consecutive columns: run r in [begin, end) covers the columns
 * run_col[r] .. run_col[r] + run_len[r] - 1, with its values next in val (the first run's
 * at val[0]). Returns the row's sum of val * x: unit-stride loads of x instead of gathers
 * and no column index per entry (AVX-512 masked loads and fused multiply-adds in 8 lanes
 * when compiled for it, else the same 8 lanes in C). */
double gp_op_row_runs(const double *val, const int *run_col, const unsigned char *run_len,
                      long begin, long end, const double *x);

/* Release what op owns and zero it (op may be NULL). */
void gp_op_free(gp_op *op);

#endif
