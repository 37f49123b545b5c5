/* The sparse step operator (src/pi/engine/operator.h): assembly from items that contribute in any
 * order (source-oriented and target-oriented, with duplicate entries) against a dense
 * matrix built serially in this file; bit-identical operators and products for 1 and 2
 * threads; column masses and scaling; error reporting of the lowest failing item. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pi/engine/operator.h"
#include "testutil.h"

#define N 1500 /* points: several chunks of items */

/* A deterministic pseudo-random weight for (item, s). */
static double weight_of(long item, int s) {
    unsigned long long h = (unsigned long long)item * 6364136223846793005ULL + (unsigned)s * 1442695040888963407ULL;
    h ^= h >> 29;
    h *= 0xbf58476d1ce4e5b9ULL;
    h ^= h >> 32;
    return (double)(h % 1000003ULL) / 1000003.0 - 0.3;
}

/* source-oriented: item j adds a column with 9 targets, two of them equal (duplicates) */
static void col_targets(long j, int *t) {
    for (int s = 0; s < 9; s++)
        t[s] = (int)((j * 37 + s * s * 11) % N);
    t[8] = t[3];
}

static gp_status by_source(const void *ctx, long item, gp_op_sink *sink, gp_error *err) {
    (void)ctx;
    (void)err;
    int t[9];
    double w[9];
    col_targets(item, t);
    for (int s = 0; s < 9; s++)
        w[s] = weight_of(item, s);
    return gp_op_add_column(sink, (int)item, 9, t, w);
}

/* target-oriented: item i adds row entries from sources in descending, repeating order */
static gp_status by_target(const void *ctx, long item, gp_op_sink *sink, gp_error *err) {
    (void)ctx;
    (void)err;
    for (int s = 0; s < 7; s++) {
        int src = (int)((item * 13 + (7 - s) * 101) % N);
        gp_status st = gp_op_add(sink, (int)item, src, weight_of(item, s));
        if (st != GP_OK)
            return st;
        if (s == 2)
            gp_op_add(sink, (int)item, src, 0.5);
    }
    return GP_OK;
}

static gp_status failing(const void *ctx, long item, gp_op_sink *sink, gp_error *err) {
    (void)ctx;
    (void)sink;
    if (item == 700 || item == 1200)
        return gp_error_set(err, GP_ERR_NUMERIC, "item %ld fails", item);
    return GP_OK;
}

static gp_status bad_index(const void *ctx, long item, gp_op_sink *sink, gp_error *err) {
    (void)ctx;
    (void)err;
    return gp_op_add(sink, (int)item, N, 1.0);
}

static void dense_by_source(double *A) {
    memset(A, 0, sizeof(double) * N * N);
    for (long j = 0; j < N; j++) {
        int t[9];
        col_targets(j, t);
        for (int s = 0; s < 9; s++)
            A[(size_t)t[s] * N + j] += weight_of(j, s);
    }
}

static void dense_by_target(double *A) {
    memset(A, 0, sizeof(double) * N * N);
    for (long i = 0; i < N; i++)
        for (int s = 0; s < 7; s++) {
            int src = (int)((i * 13 + (7 - s) * 101) % N);
            A[(size_t)i * N + src] += weight_of(i, s);
            if (s == 2)
                A[(size_t)i * N + src] += 0.5;
        }
}

static int same_op(const gp_op *a, const gp_op *b) {
    if (a->n != b->n || a->nnz != b->nnz)
        return 0;
    return !memcmp(a->row_ptr, b->row_ptr, sizeof(long) * (size_t)(a->n + 1)) &&
           !memcmp(a->col, b->col, sizeof(int) * (size_t)a->nnz) &&
           !memcmp(a->val, b->val, sizeof(double) * (size_t)a->nnz);
}

static void check_against_dense(gp_op_item_fn fn, void (*dense)(double *)) {
    double *A = malloc(sizeof(double) * N * N);
    dense(A);
    gp_op op1, op2;
    CHECK(gp_op_build(&op1, N, N, fn, NULL, 1, NULL) == GP_OK);
    CHECK(gp_op_build(&op2, N, N, fn, NULL, 2, NULL) == GP_OK);
    CHECK(same_op(&op1, &op2));
    /* every stored entry equals the dense one; rows ascending without repeats; count of
     * nonzero dense entries equals nnz (no duplicate sums cancel to zero here) */
    long nonzero = 0;
    for (size_t e = 0; e < (size_t)N * N; e++)
        nonzero += A[e] != 0.0;
    CHECK(op1.nnz == nonzero);
    int rows_ok = 1;
    for (int i = 0; i < N; i++)
        for (long e = op1.row_ptr[i]; e < op1.row_ptr[i + 1]; e++) {
            if (e > op1.row_ptr[i] && op1.col[e - 1] >= op1.col[e])
                rows_ok = 0;
            if (fabs(op1.val[e] - A[(size_t)i * N + op1.col[e]]) > 1e-15)
                rows_ok = 0;
        }
    CHECK(rows_ok);
    /* products */
    double *p = malloc(sizeof(double) * N), *y1 = malloc(sizeof(double) * N),
           *y2 = malloc(sizeof(double) * N);
    for (int j = 0; j < N; j++)
        p[j] = 1.0 + sin(0.37 * j);
    gp_op_apply(&op1, p, y1, 1);
    gp_op_apply(&op2, p, y2, 2);
    CHECK(!memcmp(y1, y2, sizeof(double) * N));
    double worst = 0.0;
    for (int i = 0; i < N; i++) {
        double s = 0.0;
        for (int j = 0; j < N; j++)
            s += A[(size_t)i * N + j] * p[j];
        worst = fmax(worst, fabs(s - y1[i]));
    }
    CHECK(worst < 1e-13);
    /* column masses with weights, then scaling by their inverse gives columns of mass 1 */
    double *w = malloc(sizeof(double) * N), *cm = malloc(sizeof(double) * N),
           *s = malloc(sizeof(double) * N);
    for (int i = 0; i < N; i++)
        w[i] = 0.5 + 0.25 * cos(0.11 * i);
    gp_op_column_mass(&op1, w, cm);
    worst = 0.0;
    for (int j = 0; j < N; j++) {
        double ref = 0.0;
        for (int i = 0; i < N; i++)
            ref += w[i] * A[(size_t)i * N + j];
        ref /= w[j];
        worst = fmax(worst, fabs(ref - cm[j]));
        s[j] = cm[j] != 0.0 ? 1.0 / cm[j] : 1.0;
    }
    CHECK(worst < 1e-13);
    gp_op_scale_columns(&op1, s, 2);
    gp_op_column_mass(&op1, w, cm);
    worst = 0.0;
    for (int j = 0; j < N; j++)
        if (s[j] != 1.0)
            worst = fmax(worst, fabs(cm[j] - 1.0));
    CHECK(worst < 1e-12);
    free(w);
    free(cm);
    free(s);
    free(p);
    free(y1);
    free(y2);
    free(A);
    gp_op_free(&op1);
    gp_op_free(&op2);
}

static void test_errors(void) {
    gp_op op;
    gp_error err;
    gp_error_clear(&err);
    CHECK(gp_op_build(&op, N, N, failing, NULL, 2, &err) == GP_ERR_NUMERIC);
    CHECK(strstr(err.message, "item 700") != NULL);
    CHECK(op.row_ptr == NULL && op.nnz == 0);
    gp_error_clear(&err);
    CHECK(gp_op_build(&op, N, 10, bad_index, NULL, 1, &err) == GP_ERR_INVALID);
    CHECK(strstr(err.message, "item 0") != NULL);
    CHECK(gp_op_build(&op, 0, 10, bad_index, NULL, 1, &err) == GP_ERR_INVALID);
    /* an empty operator */
    CHECK(gp_op_build(&op, 5, 0, bad_index, NULL, 1, &err) == GP_OK);
    CHECK(op.nnz == 0 && op.row_ptr[5] == 0);
    gp_op_free(&op);
    gp_op_free(NULL);
}

int main(void) {
    check_against_dense(by_source, dense_by_source);
    check_against_dense(by_target, dense_by_target);
    test_errors();
    return gp_test_finish("test_pi_operator");
}
