/* One step of the degenerate scheme (MODELS.md §3.3) applied to grid values, for the tests of
 * that scheme (header only). */
#ifndef GEARPI_TEST_DEGENERATE_STEP_H
#define GEARPI_TEST_DEGENERATE_STEP_H

#include <stdio.h>
#include <stdlib.h>

#include "pi/source/source_scheme.h"
#include "testutil.h"

/* The operator of step (built on `threads` threads, 0: the default) applied to the values p0
 * on step->grid: p1, malloc'ed (the caller frees it), or NULL when the build fails (a
 * failed check, with the message on stderr). */
static inline double *gp_test_degenerate_apply(const gp_source_step *step, int threads,
                                               const double *p0) {
    gp_op op;
    gp_error err;
    gp_status st = gp_source_step_build(&gp_source_scheme_degenerate, step, threads, &op, &err);
    CHECK(st == GP_OK);
    if (st != GP_OK) {
        fprintf(stderr, "  build failed: %s\n", err.message);
        return NULL;
    }
    double *p1 = malloc((size_t)step->grid->n * sizeof *p1);
    gp_op_apply(&op, p0, p1, 1);
    gp_op_free(&op);
    return p1;
}

#endif
