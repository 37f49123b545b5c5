/* Tests of the fast kernels of the spline scheme's step (docs/PERFORMANCE.md): the closed-form cubic
 * and quintic B-spline weights against the truncated-power formula of the cardinal B-spline
 * (evaluated in long double), the run kernel of the sparse product (gp_op_row_runs)
 * against a plain sum with the rounding bound of a sum, the run index of an operator
 * (spline_runs.c) against its column indices (and the split of runs longer than 255), the
 * blocked prefilter against single-line solves, and one application of a real operator
 * against the CSR product of its entries. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pi/spline/bspline.h"
#include "pi/engine/operator.h"
#include "pi/spline/spline_impl.h"
#include "testutil.h"

/* N_k(u) = 1/k! sum_j (-1)^j C(k+1, j) (u - j)_+^k, the cardinal B-spline on [0, k + 1]. */
static long double cardinal(int k, long double u) {
    long double sum = 0.0L, binom = 1.0L, fact = 1.0L;
    for (int i = 2; i <= k; i++)
        fact *= i;
    for (int j = 0; j <= k + 1; j++) {
        if (u - j > 0.0L) {
            long double p = 1.0L;
            for (int e = 0; e < k; e++)
                p *= (u - j);
            sum += ((j & 1) ? -binom : binom) * p;
        }
        binom = binom * (k + 1 - j) / (j + 1);
    }
    return sum / fact;
}

static void test_weights(void) {
    const int degrees[2] = {3, 5};
    for (int d = 0; d < 2; d++) {
        int k = degrees[d];
        double worst = 0.0, worst_sum = 0.0;
        for (int i = 0; i <= 1000; i++) {
            double t = i / 1000.0, w[GP_BSPLINE_MAX_DEGREE + 1];
            gp_bspline_weights(k, t, w);
            double sum = 0.0;
            for (int s = 0; s <= k; s++) { /* w[s] = N_k(t + k - s) (bspline.h) */
                double exact = (double)cardinal(k, (long double)t + k - s);
                worst = fmax(worst, fabs(w[s] - exact));
                sum += w[s];
            }
            worst_sum = fmax(worst_sum, fabs(sum - 1.0));
        }
        printf("degree %d weights: largest error %.2e, largest |sum - 1| %.2e\n", k, worst,
               worst_sum);
        /* Horner with coefficients up to 66/120: a few roundings of numbers below 1 */
        CHECK(worst <= 8e-16);
        CHECK(worst_sum <= 8e-16);
    }
}

/* Deterministic pseudo-random numbers in [0, 1) (a linear congruential generator). */
static double uniform(unsigned long long *state) {
    *state = *state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*state >> 11) / 9007199254740992.0;
}

static void test_runs_kernel(void) {
    enum { NX = 4096, RUNS = 64 };
    unsigned long long rng = 7;
    double *x = malloc(NX * sizeof *x), *val = malloc(RUNS * 40 * sizeof *val);
    int run_col[RUNS];
    unsigned char run_len[RUNS];
    for (int i = 0; i < NX; i++)
        x[i] = uniform(&rng) - 0.5;
    double worst = 0.0;
    int ok = 1;
    for (int trial = 0; trial < 200; trial++) {
        int nr = 1 + trial % RUNS;
        long ne = 0;
        for (int r = 0; r < nr; r++) {
            int len = 1 + (int)(uniform(&rng) * 40); /* 1 .. 40: below, at and above 8 */
            if (trial % 7 == 0)
                len = 8 * (1 + r % 3); /* whole chunks */
            run_len[r] = (unsigned char)len;
            run_col[r] = (int)(uniform(&rng) * (NX - len));
            for (int q = 0; q < len; q++)
                val[ne++] = uniform(&rng) - 0.5;
        }
        double plain = 0.0, bound = 0.0;
        long e = 0;
        for (int r = 0; r < nr; r++)
            for (int q = 0; q < run_len[r]; q++, e++) {
                plain += val[e] * x[run_col[r] + q];
                bound += fabs(val[e] * x[run_col[r] + q]);
            }
        double got = gp_op_row_runs(val, run_col, run_len, 0, nr, x);
        /* both sums are within ne * eps * sum |terms| of the exact one (Higham 2002, 4.2) */
        double tol = 2.0 * (double)ne * 1.12e-16 * bound;
        worst = fmax(worst, fabs(got - plain) / bound);
        if (!(fabs(got - plain) <= tol))
            ok = 0;
    }
    printf("run kernel: largest difference to the plain sum %.2e of sum |terms|\n", worst);
    CHECK(ok);
    CHECK(gp_op_row_runs(val, run_col, run_len, 3, 3, x) == 0.0); /* an empty row */
    free(x);
    free(val);
}

static void test_run_index(void) {
    /* a synthetic operator: row 0 one run of 600 columns (split at 255), row 1 empty,
     * row 2 columns 5, 6, 7, 9, 20, 21 (three runs) */
    int cols[609];
    double vals[609];
    for (int e = 0; e < 600; e++)
        cols[e] = 100 + e;
    const int row2[6] = {5, 6, 7, 9, 20, 21};
    for (int e = 0; e < 6; e++)
        cols[600 + e] = row2[e];
    for (int e = 0; e < 606; e++)
        vals[e] = e;
    long row_ptr[4] = {0, 600, 600, 606};
    gp_spline_op op;
    memset(&op, 0, sizeof op);
    op.n = 3;
    op.nnz = 606;
    op.row_ptr = row_ptr;
    op.col = cols;
    op.val = vals;
    CHECK(gp_spline_op_index_runs(&op, 2, NULL) == GP_OK);
    CHECK(op.runs == 3 + 0 + 3);
    CHECK(op.run_ptr[0] == 0 && op.run_ptr[1] == 3 && op.run_ptr[2] == 3 && op.run_ptr[3] == 6);
    CHECK(op.run_len[0] == 255 && op.run_len[1] == 255 && op.run_len[2] == 90);
    CHECK(op.run_col[0] == 100 && op.run_col[1] == 355 && op.run_col[2] == 610);
    CHECK(op.run_col[3] == 5 && op.run_len[3] == 3 && op.run_col[4] == 9 && op.run_len[4] == 1 &&
          op.run_col[5] == 20 && op.run_len[5] == 2);
    free(op.run_ptr);
    free(op.run_col);
    free(op.run_len);
}

static gp_model piecewise(void) {
    gp_model m;
    memset(&m, 0, sizeof m);
    m.type = GP_MODEL_PIECEWISE;
    m.alpha = 0.1, m.f0 = 0.4, m.f1 = 0.1, m.omega = 0.85;
    m.kappa1 = 1.2, m.kappa2 = 0.8, m.duty = 0.5;
    return m;
}

/* The prefilter (blocks of 8 node rows solved together) against one solve per line along
 * x, then along v, and one real step against the CSR product of the operator's entries. */
static void test_prefilter_and_apply(void) {
    gp_model m = piecewise();
    const int threads[2] = {1, 2};
    for (int it = 0; it < 2; it++) {
        gp_spline_opts o;
        gp_spline_opts_default(&o);
        o.threads = threads[it];
        o.clip = GP_SPLINE_CLIP_OFF; /* the step alone: a linear map */
        gp_spline_box box = {-1.8, 3.2, -1.8, 1.8, 45, 29}; /* 46 x 30 nodes: not whole blocks */
        gp_spline *s = NULL;
        gp_error err;
        CHECK(gp_spline_create(&s, &m, 2 * 3.14159265358979 * 0.0009, &box, &o, &err) == GP_OK);
        if (!s)
            return;
        int n = gp_spline_n_nodes(s), nx = s->nx, nv = s->nv, mx = s->mx, mv = s->mv;
        double *p = malloc((size_t)n * sizeof *p);
        double *work = malloc((size_t)gp_spline_work_size(s) * sizeof *work);
        double *rows = malloc((size_t)nv * mx * sizeof *rows);
        double *line = malloc((size_t)(mv > nv ? mv : nv) * sizeof *line);
        double *ref = malloc((size_t)mv * mx * sizeof *ref);
        gp_spline_gaussian(s, 1.1, 0.1, 0.3, 0.1, p);
        for (int i = 0; i < n; i++) /* something not smooth as well */
            p[i] += 0.01 * sin(37.0 * i);
        for (int iv = 0; iv < nv; iv++)
            gp_bspline_coefficients(&s->bx, p + (long)iv * nx, 1, rows + (long)iv * mx, 1);
        for (int ax = 0; ax < mx; ax++) {
            for (int iv = 0; iv < nv; iv++)
                line[iv] = rows[(long)iv * mx + ax];
            double c[512];
            gp_bspline_coefficients(&s->bv, line, 1, c, 1);
            for (int av = 0; av < mv; av++)
                ref[(long)av * mx + ax] = c[av];
        }
        const double *coef = gp_spline_coefficients(s, p, work);
        double worst = 0.0, peak = 0.0;
        for (long a = 0; a < (long)mv * mx; a++) {
            worst = fmax(worst, fabs(coef[a] - ref[a]));
            peak = fmax(peak, fabs(ref[a]));
        }
        printf("prefilter (%d threads): blocked vs single-line solves differ by %.2e of the "
               "largest coefficient\n",
               threads[it], worst / peak);
        CHECK(worst <= 1e-14 * peak); /* the same operations per line: equal up to rounding */

        gp_spline_op op;
        CHECK(gp_spline_op_build(s, 0.3, gp_model_period(&m) / 12, &op, &err) == GP_OK);
        CHECK(op.run_ptr != NULL && op.runs > 0 && op.runs <= op.nnz);
        long expanded = 0;
        int same = 1;
        for (int i = 0; i < n && same; i++) {
            long e = op.row_ptr[i];
            for (long r = op.run_ptr[i]; r < op.run_ptr[i + 1]; r++)
                for (int q = 0; q < op.run_len[r]; q++, e++, expanded++)
                    same = same && op.col[e] == op.run_col[r] + q;
            same = same && e == op.row_ptr[i + 1];
        }
        CHECK(same && expanded == op.nnz);
        double *out = malloc((size_t)n * sizeof *out);
        gp_spline_apply(s, &op, p, out, work, NULL);
        coef = gp_spline_coefficients(s, p, work);
        double worst_row = 0.0;
        int ok = 1;
        for (int i = 0; i < n; i++) {
            double sum = 0.0, bound = 0.0;
            for (long e = op.row_ptr[i]; e < op.row_ptr[i + 1]; e++) {
                sum += op.val[e] * coef[op.col[e]];
                bound += fabs(op.val[e] * coef[op.col[e]]);
            }
            /* two sums of the same terms in different orders (Higham 2002, 4.2) */
            long m = op.row_ptr[i + 1] - op.row_ptr[i];
            double tol = 2.0 * (double)m * 1.12e-16 * bound;
            worst_row = fmax(worst_row, fabs(out[i] - sum));
            if (!(fabs(out[i] - sum) <= tol))
                ok = 0;
        }
        printf("apply (%d threads): largest difference to the CSR product %.2e\n", threads[it],
               worst_row);
        CHECK(ok);
        gp_spline_op_free(&op);
        free(out);
        free(p);
        free(work);
        free(rows);
        free(line);
        free(ref);
        gp_spline_free(s);
    }
}

int main(void) {
    test_weights();
    test_runs_kernel();
    test_run_index();
    test_prefilter_and_apply();
    return gp_test_finish("test_spline_kernels");
}
