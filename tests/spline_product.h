/* The linear part of a spline step for the tests that take a step apart (header only). */
#ifndef GEARPI_TEST_SPLINE_PRODUCT_H
#define GEARPI_TEST_SPLINE_PRODUCT_H

#include "pi/spline/spline.h"

/* out[i] = sum over row i of op of the entries times the coefficients c: the step's node
 * values without clipping (n rows; out is the caller's). */
static inline void gp_test_spline_product(const gp_spline_op *op, const double *c, int n,
                                          double *out) {
    for (int i = 0; i < n; i++) {
        double sum = 0.0;
        for (long e = op->row_ptr[i]; e < op->row_ptr[i + 1]; e++)
            sum += op->val[e] * c[op->col[e]];
        out[i] = sum;
    }
}

#endif
