/* The Gaussian-closure scheme of the smooth (cubic) model (MODELS.md §3.1, source chapter 2):
 * q(. | X_j) is Gaussian with the mean and covariance of the moment equations closed with
 * Gaussian closure, integrated over one step from the point X_j (gp_closure_transition).
 * Exact for a linear system (a3 = 0). */
#include <stddef.h>

#include "pi/source/gauss_column.h"
#include "pi/source/source_scheme.h"

static long closure_items(const gp_source_step *s, const void *state) {
    (void)state;
    return s->grid->n;
}

static gp_status closure_item(const gp_source_step *s, const void *state, long item,
                              gp_op_sink *sink, gp_error *err) {
    (void)state;
    const gp_grid *g = s->grid;
    int j = (int)item;
    gp_gauss2 q;
    gp_status st = gp_closure_transition(s->model, s->D, s->t0, s->dt, g->x[j % g->nx],
                                         g->v[j / g->nx], &q, err);
    if (st != GP_OK)
        return st;
    return gp_gauss_column(s, j, &q, sink, err);
}

const gp_source_scheme gp_source_scheme_closure = {
    .info = {.name = "closure",
             .summary = "smooth model: Gaussian q from Gaussian-closure moments (MODELS.md 3.1)",
             .models = 1u << GP_MODEL_SMOOTH,
             .normalize_default = 1,
             /* the moment equations take any kappa(t), F(t) and e(t) (closure.c) */
             .excitation = GP_EXCITATION_ALL},
    .prepare = NULL,
    .n_items = closure_items,
    .item = closure_item,
    .release = NULL,
};
