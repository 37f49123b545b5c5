/* Assembly and application of the sparse step operator (see operator.h).
 * Work items run in fixed chunks of CHUNK items (OpenMP, dynamic schedule); each chunk
 * collects its (target, source, weight) triples in item order. Rows are then filled by
 * a serial counting pass in chunk order, sorted stably by source and duplicates summed
 * in that order, each row by one thread: the operator does not depend on the number of
 * threads or on the schedule. Application is a row-parallel CSR product (compressed
 * sparse rows: Saad, Iterative Methods for Sparse Linear Systems, 2nd ed., 2003, 3.4). */
#include "pi/engine/operator.h"

#if defined(__AVX512F__)
#include <immintrin.h>
#endif
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#define CHUNK 256 /* items per chunk: fixed, so the assembly order never depends on threads */
/* With threads <= 0 (automatic), products over fewer entries run on one thread: waking a
 * team costs more than it saves (much more on a loaded machine). */
#define PARALLEL_MIN_NNZ 1000000L

struct gp_op_sink {
    int n;          /* valid indices are [0, n) */
    size_t len, cap;
    int *target, *source;
    double *weight;
    size_t n_totals, cap_totals; /* (source, total) pairs of gp_op_set_column_total */
    int *total_source;
    double *total;
};

static int sink_reserve(gp_op_sink *s, size_t extra) {
    if (s->len + extra <= s->cap)
        return 0;
    size_t cap = s->cap ? s->cap : 1024;
    while (cap < s->len + extra)
        cap *= 2;
    int *t = realloc(s->target, cap * sizeof *t);
    if (!t)
        return -1;
    s->target = t;
    int *src = realloc(s->source, cap * sizeof *src);
    if (!src)
        return -1;
    s->source = src;
    double *w = realloc(s->weight, cap * sizeof *w);
    if (!w)
        return -1;
    s->weight = w;
    s->cap = cap;
    return 0;
}

static void sink_free(gp_op_sink *s) {
    free(s->total_source);
    free(s->total);
    free(s->target);
    free(s->source);
    free(s->weight);
    memset(s, 0, sizeof *s);
}

gp_status gp_op_set_column_total(gp_op_sink *sink, int source, double total) {
    if (source < 0 || source >= sink->n || !isfinite(total) || !(total > 0.0))
        return GP_ERR_INVALID;
    if (sink->n_totals == sink->cap_totals) {
        size_t cap = sink->cap_totals ? 2 * sink->cap_totals : 256;
        int *ts = realloc(sink->total_source, cap * sizeof *ts);
        if (!ts)
            return GP_ERR_NOMEM;
        sink->total_source = ts;
        double *t = realloc(sink->total, cap * sizeof *t);
        if (!t)
            return GP_ERR_NOMEM;
        sink->total = t;
        sink->cap_totals = cap;
    }
    sink->total_source[sink->n_totals] = source;
    sink->total[sink->n_totals] = total;
    sink->n_totals++;
    return GP_OK;
}

gp_status gp_op_add(gp_op_sink *sink, int target, int source, double weight) {
    if (source < 0 || source >= sink->n || target < 0 || target >= sink->n || !isfinite(weight))
        return GP_ERR_INVALID;
    if (sink->len == sink->cap && sink_reserve(sink, 1))
        return GP_ERR_NOMEM;
    sink->target[sink->len] = target;
    sink->source[sink->len] = source;
    sink->weight[sink->len] = weight;
    sink->len++;
    return GP_OK;
}

gp_status gp_op_add_column(gp_op_sink *sink, int source, int count, const int *target,
                           const double *weight) {
    if (source < 0 || source >= sink->n)
        return GP_ERR_INVALID;
    for (int s = 0; s < count; s++)
        if (target[s] < 0 || target[s] >= sink->n || !isfinite(weight[s]))
            return GP_ERR_INVALID;
    if (count <= 0)
        return GP_OK;
    if (sink_reserve(sink, (size_t)count))
        return GP_ERR_NOMEM;
    for (int s = 0; s < count; s++) {
        sink->target[sink->len] = target[s];
        sink->source[sink->len] = source;
        sink->weight[sink->len] = weight[s];
        sink->len++;
    }
    return GP_OK;
}

void gp_op_free(gp_op *op) {
    if (!op)
        return;
    free(op->row_ptr);
    free(op->col);
    free(op->val);
    free(op->col_total);
    memset(op, 0, sizeof *op);
}

static int n_threads(int threads) { return threads > 0 ? threads : omp_get_max_threads(); }

/* Stable merge sort of (col, val) pairs by col, with scratch of the same length. */
static void sort_row(int *col, double *val, size_t len, int *tc, double *tv) {
    int sorted = 1;
    for (size_t i = 1; i < len && sorted; i++)
        sorted = col[i - 1] <= col[i];
    if (sorted)
        return;
    for (size_t width = 1; width < len; width *= 2) {
        for (size_t lo = 0; lo < len; lo += 2 * width) {
            size_t mid = lo + width < len ? lo + width : len;
            size_t hi = lo + 2 * width < len ? lo + 2 * width : len;
            size_t a = lo, b = mid, o = lo;
            while (a < mid && b < hi) {
                if (col[b] < col[a])
                    tc[o] = col[b], tv[o++] = val[b++];
                else
                    tc[o] = col[a], tv[o++] = val[a++];
            }
            while (a < mid)
                tc[o] = col[a], tv[o++] = val[a++];
            while (b < hi)
                tc[o] = col[b], tv[o++] = val[b++];
        }
        memcpy(col, tc, len * sizeof *col);
        memcpy(val, tv, len * sizeof *val);
    }
}

gp_status gp_op_build(gp_op *op, int n, long n_items, gp_op_item_fn fn, const void *ctx,
                      int threads, gp_error *err) {
    memset(op, 0, sizeof *op);
    if (n < 1 || n_items < 0 || !fn)
        return gp_error_set(err, GP_ERR_INVALID, "step operator: bad sizes (%d points, %ld items)",
                            n, n_items);
    long n_chunks = (n_items + CHUNK - 1) / CHUNK;
    gp_op_sink *sinks = calloc(n_chunks ? (size_t)n_chunks : 1, sizeof *sinks);
    gp_error *errs = calloc(n_chunks ? (size_t)n_chunks : 1, sizeof *errs);
    long *row_ptr = calloc((size_t)n + 1, sizeof *row_ptr);
    if (!sinks || !errs || !row_ptr) {
        free(sinks);
        free(errs);
        free(row_ptr);
        return gp_error_set(err, GP_ERR_NOMEM, "step operator: out of memory");
    }
    for (long c = 0; c < n_chunks; c++) {
        sinks[c].n = n;
        gp_error_clear(&errs[c]);
    }

    int nt = n_threads(threads);
#pragma omp parallel for schedule(dynamic, 1) num_threads(nt)
    for (long c = 0; c < n_chunks; c++) {
        long end = (c + 1) * CHUNK < n_items ? (c + 1) * CHUNK : n_items;
        for (long item = c * CHUNK; item < end; item++) {
            gp_status st = fn(ctx, item, &sinks[c], &errs[c]);
            if (st != GP_OK) {
                if (errs[c].status == GP_OK || errs[c].message[0] == '\0')
                    gp_error_set(&errs[c], st, "step operator: item %ld failed (%s)", item,
                                 gp_status_string(st));
                errs[c].status = st;
                break;
            }
        }
    }

    gp_status st = GP_OK;
    for (long c = 0; c < n_chunks; c++)
        if (errs[c].status != GP_OK) {
            if (err)
                *err = errs[c];
            st = errs[c].status;
            break;
        }

    /* rows: count, offsets, then fill in chunk order (serial, so entries keep item order) */
    int *col = NULL;
    double *val = NULL;
    size_t total = 0;
    double *col_total = NULL;
    if (st == GP_OK) {
        col_total = malloc((size_t)n * sizeof *col_total);
        if (!col_total)
            st = gp_error_set(err, GP_ERR_NOMEM, "step operator: out of memory");
    }
    if (st == GP_OK) {
        for (int j = 0; j < n; j++)
            col_total[j] = NAN;
        for (long c = 0; c < n_chunks; c++)
            for (size_t e = 0; e < sinks[c].n_totals; e++)
                col_total[sinks[c].total_source[e]] = sinks[c].total[e];
        for (long c = 0; c < n_chunks; c++) {
            total += sinks[c].len;
            for (size_t e = 0; e < sinks[c].len; e++)
                row_ptr[sinks[c].target[e] + 1]++;
        }
        for (int i = 0; i < n; i++)
            row_ptr[i + 1] += row_ptr[i];
        col = malloc((total ? total : 1) * sizeof *col);
        val = malloc((total ? total : 1) * sizeof *val);
        if (!col || !val)
            st = gp_error_set(err, GP_ERR_NOMEM, "step operator: out of memory (%zu entries)", total);
    }
    if (st == GP_OK) {
        long *fill = malloc((size_t)n * sizeof *fill);
        if (!fill) {
            st = gp_error_set(err, GP_ERR_NOMEM, "step operator: out of memory");
        } else {
            memcpy(fill, row_ptr, (size_t)n * sizeof *fill);
            for (long c = 0; c < n_chunks; c++) {
                const gp_op_sink *s = &sinks[c];
                for (size_t e = 0; e < s->len; e++) {
                    long at = fill[s->target[e]]++;
                    col[at] = s->source[e];
                    val[at] = s->weight[e];
                }
            }
            free(fill);
        }
    }
    for (long c = 0; c < n_chunks; c++)
        sink_free(&sinks[c]);
    free(sinks);
    free(errs);

    /* sort each row by source (stable) and sum duplicates in order: one thread per row */
    long *len = NULL;
    if (st == GP_OK) {
        len = malloc((size_t)n * sizeof *len);
        if (!len)
            st = gp_error_set(err, GP_ERR_NOMEM, "step operator: out of memory");
    }
    if (st == GP_OK) {
        long longest = 0;
        for (int i = 0; i < n; i++)
            if (row_ptr[i + 1] - row_ptr[i] > longest)
                longest = row_ptr[i + 1] - row_ptr[i];
        int failed = 0;
#pragma omp parallel num_threads(nt)
        {
            int *tc = malloc((size_t)(longest ? longest : 1) * sizeof *tc);
            double *tv = malloc((size_t)(longest ? longest : 1) * sizeof *tv);
            if (!tc || !tv) {
#pragma omp atomic write
                failed = 1;
            }
#pragma omp for schedule(static)
            for (int i = 0; i < n; i++) {
                if (!tc || !tv)
                    continue;
                long b = row_ptr[i];
                size_t m = (size_t)(row_ptr[i + 1] - b);
                sort_row(col + b, val + b, m, tc, tv);
                long out = 0;
                for (size_t e = 0; e < m; e++) {
                    if (out > 0 && col[b + out - 1] == col[b + (long)e])
                        val[b + out - 1] += val[b + (long)e];
                    else {
                        col[b + out] = col[b + (long)e];
                        val[b + out] = val[b + (long)e];
                        out++;
                    }
                }
                len[i] = out;
            }
            free(tc);
            free(tv);
        }
        if (failed)
            st = gp_error_set(err, GP_ERR_NOMEM, "step operator: out of memory while sorting rows");
    }
    if (st == GP_OK) {
        /* compact the rows in place (each moves left or stays) */
        long out = 0;
        for (int i = 0; i < n; i++) {
            long b = row_ptr[i];
            if (out != b) {
                memmove(col + out, col + b, (size_t)len[i] * sizeof *col);
                memmove(val + out, val + b, (size_t)len[i] * sizeof *val);
            }
            row_ptr[i] = out;
            out += len[i];
        }
        row_ptr[n] = out;
        int *c2 = realloc(col, (out ? (size_t)out : 1) * sizeof *c2);
        if (c2)
            col = c2;
        double *v2 = realloc(val, (out ? (size_t)out : 1) * sizeof *v2);
        if (v2)
            val = v2;
        op->n = n;
        op->nnz = out;
        op->row_ptr = row_ptr;
        op->col = col;
        op->val = val;
        op->col_total = col_total;
        free(len);
        return GP_OK;
    }
    free(col_total);
    free(len);
    free(col);
    free(val);
    free(row_ptr);
    return st;
}

void gp_op_column_mass(const gp_op *op, const double *w, double *out) {
    for (int j = 0; j < op->n; j++)
        out[j] = 0.0;
    for (int i = 0; i < op->n; i++)
        for (long e = op->row_ptr[i]; e < op->row_ptr[i + 1]; e++)
            out[op->col[e]] += w[i] * op->val[e];
    for (int j = 0; j < op->n; j++)
        out[j] /= w[j];
}

void gp_op_scale_columns(gp_op *op, const double *s, int threads) {
    int nt = n_threads(threads);
#pragma omp parallel for schedule(static) num_threads(nt) if (threads > 0 || op->nnz >= PARALLEL_MIN_NNZ)
    for (int i = 0; i < op->n; i++)
        for (long e = op->row_ptr[i]; e < op->row_ptr[i + 1]; e++)
            op->val[e] *= s[op->col[e]];
}

/* Rows are summed by a SIMD reduction (vector gathers of p_in, partial sums combined in an
 * order fixed at compile time): each row by one thread, so the result does not depend on
 * the number of threads. In cache this is about 1.5x faster than one scalar sum, whose
 * floating-point adds form a chain; from memory both move the same bytes
 * (docs/PERFORMANCE.md). */
static inline double row_gather(const double *val, const int *col, long begin, long end,
                                const double *x) {
    double s = 0.0;
#pragma omp simd reduction(+ : s)
    for (long e = begin; e < end; e++)
        s += val[e] * x[col[e]];
    return s;
}

double gp_op_row_gather(const double *val, const int *col, long begin, long end,
                        const double *x) {
    return row_gather(val, col, begin, end, x);
}

void gp_op_apply(const gp_op *op, const double *p_in, double *p_out, int threads) {
    int nt = n_threads(threads);
    const long *row_ptr = op->row_ptr;
    const int *col = op->col;
    const double *val = op->val;
#pragma omp parallel for schedule(static) num_threads(nt) if (threads > 0 || op->nnz >= PARALLEL_MIN_NNZ)
    for (int i = 0; i < op->n; i++)
        p_out[i] = row_gather(val, col, row_ptr[i], row_ptr[i + 1], p_in);
}

/* Runs of consecutive columns (the spline scheme's rows: unions of B-spline tensor
 * patches, runs of about k + 1 columns). Each run is taken in chunks of 8: lane q of a
 * chunk accumulates val * x at position q, and the 8 lanes are added at the end in a
 * fixed tree. Masked loads read nothing beyond a run (no fault, no dependence on what
 * lies there). */
double gp_op_row_runs(const double *val, const int *run_col, const unsigned char *run_len,
                      long begin, long end, const double *x) {
#if defined(__AVX512F__)
    __m512d acc = _mm512_setzero_pd();
    for (long r = begin; r < end; r++) {
        const double *xr = x + run_col[r];
        int len = run_len[r];
        for (; len >= 8; len -= 8, val += 8, xr += 8)
            acc = _mm512_fmadd_pd(_mm512_loadu_pd(val), _mm512_loadu_pd(xr), acc);
        if (len > 0) {
            __mmask8 m = (__mmask8)((1u << len) - 1u);
            acc = _mm512_fmadd_pd(_mm512_maskz_loadu_pd(m, val), _mm512_maskz_loadu_pd(m, xr), acc);
            val += len;
        }
    }
    return _mm512_reduce_add_pd(acc);
#else
    double acc[8] = {0.0};
    for (long r = begin; r < end; r++) {
        const double *xr = x + run_col[r];
        int len = run_len[r];
        for (int q = 0; q < len; q++)
            acc[q & 7] += val[q] * xr[q];
        val += len;
    }
    return ((acc[0] + acc[4]) + (acc[2] + acc[6])) + ((acc[1] + acc[5]) + (acc[3] + acc[7]));
#endif
}
