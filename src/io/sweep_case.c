/* The case of a sweep point (sweep_case.h): the point's parameter values applied as the
 * last --set overrides of the case text, so that every key the case reader knows can be
 * swept and times given in periods follow the period. The two-stage train (docs/MODELS.md
 * §8.1) keeps its mesh frequencies in the case's ratio omega2 / omega1 = z3 / z2: sweeping
 * model.omega1 sets model.omega2 to the value times that ratio, and the other way round
 * (docs/SWEEP.md, "d-dimensional cases"). */
#include <stdio.h>
#include <stdlib.h>
#include <strings.h>

#include "gearpi/case_file.h"
#include "gearpi/sweep_case.h"

gp_status gp_sweep_point_case(const gp_sweep_problem *pb, long index, gp_case *c,
                              gp_error *err) {
    const gp_sweep_spec *s = pb->spec;
    if (index < 0 || index >= gp_sweep_n_points(s))
        return gp_error_set(err, GP_ERR_INVALID, "sweep: point %ld of %ld", index,
                            gp_sweep_n_points(s));
    int n = pb->n_set + s->n_params;
    const char **set = malloc((size_t)(n + GP_SWEEP_MAX_PARAMS) * sizeof *set);
    char items[2 * GP_SWEEP_MAX_PARAMS][GP_SWEEP_KEY_MAX + 40];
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
    gp_status st = GP_OK;
    int follow = 0; /* the other mesh frequency of a two-stage train, at the case's ratio */
    for (int k = 0; k < s->n_params; k++) /* (not when both are swept) */
        follow += !strcasecmp(s->param[k], "model.omega1") ||
                  !strcasecmp(s->param[k], "model.omega2");
    if (follow == 1) {
        gp_case base; /* the case without the point's values: its ratio */
        st = gp_case_parse(pb->case_text, pb->case_name, pb->n_set, pb->set, &base, err);
        if (st == GP_OK && (int)base.model.type == (int)GP_MODEL_TWO_STAGE) {
            double w1 = base.model.train.omega1, w2 = base.model.train.omega2;
            for (int k = 0; k < s->n_params; k++) {
                int one = !strcasecmp(s->param[k], "model.omega1");
                if (!one && strcasecmp(s->param[k], "model.omega2"))
                    continue;
                snprintf(items[GP_SWEEP_MAX_PARAMS + k], sizeof items[0], "model.omega%d=%.17g",
                         one ? 2 : 1, one ? v[k] * (w2 / w1) : v[k] * (w1 / w2));
                set[n++] = items[GP_SWEEP_MAX_PARAMS + k];
            }
        }
        if (st == GP_OK)
            gp_case_free(&base);
    }
    if (st == GP_OK)
        st = gp_case_parse(pb->case_text, pb->case_name, n, set, c, err);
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
