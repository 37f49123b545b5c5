/* The case of a sweep point (sweep_case.h): the point's parameter values applied as the
 * last --set overrides of the case text, so that every key the case reader knows can be
 * swept and times given in periods follow the period. */
#include <stdio.h>
#include <stdlib.h>

#include "gearpi/case_file.h"
#include "gearpi/sweep_case.h"

gp_status gp_sweep_point_case(const gp_sweep_problem *pb, long index, gp_case *c,
                              gp_error *err) {
    const gp_sweep_spec *s = pb->spec;
    if (index < 0 || index >= gp_sweep_n_points(s))
        return gp_error_set(err, GP_ERR_INVALID, "sweep: point %ld of %ld", index,
                            gp_sweep_n_points(s));
    int n = pb->n_set + s->n_params;
    const char **set = malloc((size_t)n * sizeof *set);
    char items[GP_SWEEP_MAX_PARAMS][GP_SWEEP_KEY_MAX + 40];
    if (!set)
        return gp_error_set(err, GP_ERR_NOMEM, "out of memory");
    for (int i = 0; i < pb->n_set; i++)
        set[i] = pb->set[i];
    double v[2];
    gp_sweep_point_values(s, index, v);
    for (int k = 0; k < s->n_params; k++) {
        snprintf(items[k], sizeof items[k], "%s=%.17g", s->param[k], v[k]);
        set[pb->n_set + k] = items[k];
    }
    gp_status st = gp_case_parse(pb->case_text, pb->case_name, n, set, c, err);
    free(set);
    if (st != GP_OK) {
        char vals[2 * GP_SWEEP_KEY_MAX + 80];
        if (s->n_params > 1)
            snprintf(vals, sizeof vals, "%s = %.10g, %s = %.10g", s->param[0], v[0], s->param[1],
                     v[1]);
        else
            snprintf(vals, sizeof vals, "%s = %.10g", s->param[0], v[0]);
        if (err)
            gp_error_prefix(err, "sweep point %ld (%s)", index, vals);
    }
    return st;
}

gp_status gp_sweep_problem_case(void *ctx, long index, gp_case *c, gp_error *err) {
    return gp_sweep_point_case(ctx, index, c, err);
}
