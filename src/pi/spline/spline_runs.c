/* The product layout of the spline scheme's step operators (spline_impl.h): a row of the
 * operator is the union of the (kx + 1) x (kv + 1) B-spline coefficient patches of its
 * Gauss–Hermite start points, so its ascending columns av * mx + ax fall into runs of
 * consecutive indices (about kx + 1 long: one per coefficient row of a patch). Storing a
 * row as its runs (first column and length) besides the values lets the product load the
 * coefficients with unit stride, and it streams 5 bytes of index per run instead of 4 per
 * entry (gp_op_row_runs in operator.c; docs/PERFORMANCE.md). gp_spline_op_build records
 * the runs as it emits the rows; this rebuilds them from the column indices, for code that
 * changes an operator's pattern (and checks the builder in test_spline_kernels). */
#include <stdlib.h>

#include "pi/spline/spline_impl.h"


/* The runs of row i: counted, and written from index r when run_col is not NULL. A run
 * starts where a column does not follow the previous one or the run is full; written
 * without branches (the starts come every k + 1 entries or so, a branch per entry would be
 * mispredicted at each). */
static long row_runs(const gp_spline_op *op, int i, int *run_col, unsigned char *run_len,
                     long r) {
    long begin = op->row_ptr[i], end = op->row_ptr[i + 1];
    if (end == begin)
        return 0;
    const int *col = op->col;
    long count = 0;
    int len = 0, prev = col[begin] - 2; /* the first entry starts a run */
    for (long e = begin; e < end; e++) {
        int c = col[e], start = (c != prev + 1) | (len == GP_SPLINE_RUN_MAX);
        count += start;
        len = start ? 1 : len + 1;
        prev = c;
        if (run_col) {
            long at = r + count - 1;
            if (start)
                run_col[at] = c;
            run_len[at] = (unsigned char)len;
        }
    }
    return count;
}

gp_status gp_spline_op_index_runs(gp_spline_op *op, int threads, gp_error *err) {
    int n = op->n;
    long *ptr = malloc(((size_t)n + 1) * sizeof *ptr);
    if (!ptr)
        return gp_error_set(err, GP_ERR_NOMEM, "spline scheme: out of memory (runs)");
    ptr[0] = 0;
#pragma omp parallel for schedule(static) num_threads(threads)
    for (int i = 0; i < n; i++)
        ptr[i + 1] = row_runs(op, i, NULL, NULL, 0);
    for (int i = 0; i < n; i++)
        ptr[i + 1] += ptr[i];
    long runs = ptr[n];
    int *run_col = malloc((size_t)(runs ? runs : 1) * sizeof *run_col);
    unsigned char *run_len = malloc((size_t)(runs ? runs : 1));
    if (!run_col || !run_len) {
        free(ptr);
        free(run_col);
        free(run_len);
        return gp_error_set(err, GP_ERR_NOMEM, "spline scheme: out of memory (%ld runs)", runs);
    }
#pragma omp parallel for schedule(static) num_threads(threads)
    for (int i = 0; i < n; i++)
        row_runs(op, i, run_col, run_len, ptr[i]);
    free(op->run_ptr);
    free(op->run_col);
    free(op->run_len);
    op->run_ptr = ptr;
    op->run_col = run_col;
    op->run_len = run_len;
    op->runs = runs;
    return GP_OK;
}
