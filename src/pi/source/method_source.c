/* The source method: path integration on the Gauss–Legendre cell grid (MODELS.md §3.5) with
 * the step operator assembled by a source scheme (MODELS.md §3.1–3.3, source_scheme.h) and
 * optionally normalised per source point (operator.h: by the quadrature mass of q on the
 * point pattern continued beyond the box, so that mass leaving the box stays lost; only
 * the columns whose scheme gives that total: the Gaussian schemes, and the degenerate one,
 * which builds its normalised form itself when step.normalize is set and gives total 1). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/grid.h"
#include "gearpi/reliability.h"
#include "pi/engine/method.h"
#include "pi/source/source_scheme.h"

typedef struct source_state {
    gp_grid grid;
    const gp_source_scheme *scheme;
    gp_model model;
    double D, truncation;
    gp_flow_opts flow;
    int threads, normalize;
    int absorb_wall; /* gp_source_step.absorb_wall */
    double *px, *pv; /* coordinates of each point (flat index) */
} source_state;

/* operator.h's item function over a source scheme's */
typedef struct item_ctx {
    const gp_source_scheme *sc;
    const gp_source_step *s;
    const void *state;
} item_ctx;

static gp_status item_adapter(const void *ctx, long item, gp_op_sink *sink, gp_error *err) {
    const item_ctx *c = ctx;
    return c->sc->item(c->s, c->state, item, sink, err);
}

gp_status gp_source_step_build(const gp_source_scheme *sc, const gp_source_step *s, int threads,
                               gp_op *op, gp_error *err) {
    void *state = NULL;
    memset(op, 0, sizeof *op);
    if (sc->prepare) {
        gp_status st = sc->prepare(s, &state, err);
        if (st != GP_OK)
            return st;
    }
    item_ctx ctx = {sc, s, state};
    long n_items = sc->n_items(s, state);
    gp_status st = gp_op_build(op, s->grid->n, n_items, item_adapter, &ctx, threads, err);
    if (sc->release)
        sc->release(state);
    return st;
}

static gp_status src_create(const gp_pi_problem *pb, const gp_pi_opts *o, int normalize,
                            void **out, gp_pi_points *pts, gp_error *err) {
    const gp_source_scheme *sc = gp_source_scheme_find(o->scheme);
    if (!sc)
        return gp_error_set(err, GP_ERR_INVALID, "path integration: unknown scheme '%s'", o->scheme);
    if (!(sc->info.models & (1u << pb->model.type)))
        return gp_error_set(err, GP_ERR_UNSUPPORTED,
                            "path integration: scheme '%s' does not serve the %s model", sc->info.name,
                            gp_model_type_name(pb->model.type) ? gp_model_type_name(pb->model.type)
                                                               : "unknown");
    source_state *s = calloc(1, sizeof *s);
    if (!s)
        return gp_error_set(err, GP_ERR_NOMEM, "path integration: out of memory");
    gp_status st = gp_grid_create(&s->grid, pb->x_lo, pb->x_hi, pb->cells_x, pb->v_lo, pb->v_hi,
                                  pb->cells_v, pb->points, err);
    if (st != GP_OK) {
        free(s);
        return st;
    }
    s->scheme = sc;
    s->model = pb->model;
    s->D = pb->D;
    s->truncation = o->truncation;
    s->flow = o->flow;
    s->threads = o->threads;
    s->normalize = normalize;
    s->absorb_wall = gp_absorb_wall(&o->absorb, &pb->model);
    /* per-point coordinates for the engine */
    double *px = malloc((size_t)s->grid.n * sizeof *px), *pv = malloc((size_t)s->grid.n * sizeof *pv);
    if (!px || !pv) {
        free(px);
        free(pv);
        gp_grid_free(&s->grid);
        free(s);
        return gp_error_set(err, GP_ERR_NOMEM, "path integration: out of memory");
    }
    for (int iv = 0; iv < s->grid.nv; iv++)
        for (int ix = 0; ix < s->grid.nx; ix++) {
            px[iv * s->grid.nx + ix] = s->grid.x[ix];
            pv[iv * s->grid.nx + ix] = s->grid.v[iv];
        }
    s->px = px;
    s->pv = pv;
    pts->n = s->grid.n;
    pts->x = px;
    pts->v = pv;
    pts->w = s->grid.w;
    *out = s;
    return GP_OK;
}

static void src_destroy(void *state) {
    source_state *s = state;
    if (!s)
        return;
    gp_grid_free(&s->grid);
    free(s->px);
    free(s->pv);
    free(s);
}

static gp_status src_plan(void *state, double t0, double dt, void **phase, gp_pi_phase_info *info,
                          gp_error *err) {
    source_state *s = state;
    const gp_grid *g = &s->grid;
    gp_source_step step = {.model = &s->model, .D = s->D, .grid = g, .t0 = t0, .dt = dt,
                           .truncation = s->truncation, .flow = &s->flow,
                           .normalize = s->normalize, .absorb_wall = s->absorb_wall};
    gp_op *op = calloc(1, sizeof *op);
    double *loss = malloc((size_t)g->n * sizeof *loss);
    double *scale = malloc((size_t)g->n * sizeof *scale);
    /* first impact on a wall: the scheme reports the fraction it absorbs per source point */
    double *absorbed = s->absorb_wall ? calloc((size_t)g->n, sizeof *absorbed) : NULL;
    if (!op || !loss || !scale || (s->absorb_wall && !absorbed)) {
        free(op);
        free(loss);
        free(scale);
        free(absorbed);
        return gp_error_set(err, GP_ERR_NOMEM, "path integration: out of memory");
    }
    step.absorbed = absorbed;
    gp_status st = gp_source_step_build(s->scheme, &step, s->threads, op, err);
    if (st != GP_OK) {
        free(op);
        free(loss);
        free(scale);
        free(absorbed);
        return st;
    }
    /* loss_j from the continued-pattern total; where a scheme gives none, from the mass in
     * box, less the fraction absorbed at a wall (that is not a truncation loss) */
    gp_op_column_mass(op, g->w, loss);
    double worst = 0.0;
    long n_normalized = 0;
    for (int j = 0; j < g->n; j++) {
        double tot = op->col_total[j];
        int known = isfinite(tot);
        double kept = known ? tot : loss[j] + (absorbed ? absorbed[j] : 0.0);
        loss[j] = 1.0 - kept;
        if (fabs(loss[j]) > worst)
            worst = fabs(loss[j]);
        /* normalise by the continued-pattern total; a column without one (a scheme that
         * gives none, e.g. the literal degenerate one) is left as it is (operator.h) */
        scale[j] = (s->normalize && known) ? 1.0 / tot : 1.0;
        n_normalized += s->normalize && known;
    }
    if (n_normalized > 0)
        gp_op_scale_columns(op, scale, s->threads);
    free(scale);
    info->nnz = op->nnz;
    info->loss = loss;
    info->source_loss_max = worst;
    info->normalized = n_normalized;
    info->absorbed = absorbed;
    *phase = op;
    return GP_OK;
}

static void src_free_phase(void *phase) {
    gp_op_free(phase);
    free(phase);
}

static gp_status src_apply(const void *state, const void *phase, const double *p_in,
                           double *p_out, gp_error *err) {
    (void)err;
    const source_state *s = state;
    gp_op_apply(phase, p_in, p_out, s->threads);
    return GP_OK;
}

static double src_interpolate(const void *state, const double *p, double x, double v) {
    const source_state *s = state;
    return gp_grid_interpolate(&s->grid, p, x, v);
}

/* Resources: n = cells x points per axis. A Gaussian scheme's column j holds the grid points
 * within the Mahalanobis radius r of q(. | X_j); q is taken as the transition of free
 * flight over dt (variances D dt^3/3 and D dt, correlation sqrt(3)/2), whose ellipse has
 * area pi r^2 sigma_x sigma_v / 2; with point spacings hx, hv the expected count of grid
 * points inside it (over its position relative to the grid) is that area over hx hv. A
 * scheme with another transition gives its own count (gp_source_scheme.row_entries). */
static double gaussian_row_entries(const gp_pi_problem *pb, const gp_pi_opts *o, double hx,
                                   double hv) {
    double r = o->truncation, sv = sqrt(pb->D * o->dt), sx = sv * o->dt / sqrt(3.0);
    const double pi_ = 3.14159265358979323846;
    return 0.5 * pi_ * r * r * sx * sv / (hx * hv);
}

static gp_status src_estimate(const gp_pi_problem *pb, const gp_pi_opts *o, gp_pi_size *size,
                              gp_error *err) {
    const gp_source_scheme *sc = gp_source_scheme_find(o->scheme);
    if (!sc)
        return gp_error_set(err, GP_ERR_INVALID, "path integration: unknown scheme '%s'", o->scheme);
    int k = pb->points;
    if (k < 1 || k > GP_GL_MAX)
        return gp_pi_box_error(pb, err);
    double hx = (pb->x_hi - pb->x_lo) / ((double)pb->cells_x * k);
    double hv = (pb->v_hi - pb->v_lo) / ((double)pb->cells_v * k);
    size->points = (double)pb->cells_x * pb->points * pb->cells_v * pb->points;
    size->row_entries = sc->row_entries ? sc->row_entries(pb, o, hx, hv)
                                        : gaussian_row_entries(pb, o, hx, hv);
    /* 8-byte row offsets, n doubles of loss and of column totals per phase */
    size->phase_bytes_per_point = 24.0;
    return GP_OK;
}

const gp_pi_method gp_pi_method_source = {
    .info = {.name = "source",
             .summary = "the source schemes on the Gauss-Legendre grid",
             .models = (1u << GP_MODEL_SMOOTH) | (1u << GP_MODEL_PIECEWISE) |
                       (1u << GP_MODEL_RATTLE),
             .normalize_default = 1,
             .excitation = GP_EXCITATION_ALL}, /* the schemes' own masks decide */
    .create = src_create,
    .destroy = src_destroy,
    .estimate = src_estimate,
    .plan = src_plan,
    .free_phase = src_free_phase,
    .apply = src_apply,
    .interpolate = src_interpolate,
    .mass_above_advice = "q is narrower than the grid resolves; refine the grid, normalise q "
                         "or use the spline scheme",
};
