/* The case of a sweep point from a case file's text (I/O layer, over sweep.h): the case
 * text without [sweep], the --set overrides, and the point's parameter values applied as
 * the last overrides, read by the case reader. gp_sweep_problem_case is the
 * gp_sweep_case_fn that the numerics of a sweep (gp_sweep_det_row) are given. */
#ifndef GEARPI_SWEEP_CASE_H
#define GEARPI_SWEEP_CASE_H

#include "gearpi/case.h"
#include "gearpi/error.h"
#include "gearpi/sweep.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

/* What a sweep evaluates: the case text without [sweep], its name for messages, and the
 * --set overrides that are not sweep.* (all only read, owned by the caller). */
typedef struct gp_sweep_problem {
    const char *case_text;
    const char *case_name;
    int n_set;
    const char *const *set;
    const gp_sweep_spec *spec;
} gp_sweep_problem;

/* The case at point index (the parameter values applied as the last overrides, printed
 * with %.17g), validated by gp_case_parse: free with gp_case_free. A case the reader
 * refuses is named with the point and its values. */
gp_status gp_sweep_point_case(const gp_sweep_problem *pb, long index, gp_case *c,
                              gp_error *err);

/* gp_sweep_point_case as a gp_sweep_case_fn: ctx is a const gp_sweep_problem *. */
gp_status gp_sweep_problem_case(void *ctx, long index, gp_case *c, gp_error *err);

GP_END_DECLS

#endif
