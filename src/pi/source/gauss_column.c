/* Gaussian columns of the source schemes' step operators (see gauss_column.h): the
 * bivariate normal density q(X_i | X_j) at the grid points within the Mahalanobis radius
 * r = s->truncation of its mean (the tail beyond it holds e^{-r^2/2} of the mass), times
 * the source weight w_j. The same sum is continued over the point pattern beyond the box,
 * so that normalisation corrects only the quadrature and truncation error. */
#include "pi/source/gauss_column.h"

#include <math.h>

static const double two_pi = 6.28318530717958647692;

gp_status gp_gauss_column(const gp_source_step *s, int j, const gp_gauss2 *q, gp_op_sink *sink,
                          gp_error *err) {
    const gp_grid *g = s->grid;
    double a = q->cov[0], b = q->cov[1], c = q->cov[2];
    double det = a * c - b * b;
    if (!(a > 0.0) || !(c > 0.0) || !(det > 0.0) || !isfinite(det) || !isfinite(q->mean[0]) ||
        !isfinite(q->mean[1]))
        return gp_error_set(err, GP_ERR_NUMERIC,
                            "transition from (%g, %g) at t = %g: mean (%g, %g), covariance "
                            "(%g, %g, %g) not positive definite",
                            g->x[j % g->nx], g->v[j / g->nx], s->t0, q->mean[0], q->mean[1], a, b,
                            c);
    double r = s->truncation, r2 = r * r;
    double mx = q->mean[0], mv = q->mean[1];
    double ex = r * sqrt(a), ev = r * sqrt(c);
    int k = g->k;
    long cx0 = (long)floor((mx - ex - g->x_lo) / g->hx), cx1 = (long)floor((mx + ex - g->x_lo) / g->hx);
    long cv0 = (long)floor((mv - ev - g->v_lo) / g->hv), cv1 = (long)floor((mv + ev - g->v_lo) / g->hv);
    /* a q much wider than the box: stay inside; the cells resolve it, so its quadrature
     * total is the exact mass within the truncation radius, 1 - e^{-r^2/2} */
    int with_total = 1;
    if ((cx1 - cx0 + 1) > 3L * g->cells_x + 8 || (cv1 - cv0 + 1) > 3L * g->cells_v + 8) {
        with_total = 0;
        if (cx0 < 0)
            cx0 = 0;
        if (cx1 > g->cells_x - 1)
            cx1 = g->cells_x - 1;
        if (cv0 < 0)
            cv0 = 0;
        if (cv1 > g->cells_v - 1)
            cv1 = g->cells_v - 1;
    }
    double ia = c / det, ib = -b / det, ic = a / det; /* inverse covariance */
    double norm = 1.0 / (two_pi * sqrt(det));
    double wj = g->w[j];
    double total = 0.0;
    for (long cv = cv0; cv <= cv1; cv++) {
        int in_v = cv >= 0 && cv < g->cells_v;
        for (int bq = 0; bq < k; bq++) {
            double v = g->v_lo + ((double)cv + 0.5 * (1.0 + g->node[bq])) * g->hv;
            double wv = 0.5 * g->hv * g->node_w[bq];
            double dv = v - mv;
            if (fabs(dv) > ev)
                continue;
            int iv = (int)(cv * k + bq);
            for (long cx = cx0; cx <= cx1; cx++) {
                int in = in_v && cx >= 0 && cx < g->cells_x;
                for (int aq = 0; aq < k; aq++) {
                    double x = g->x_lo + ((double)cx + 0.5 * (1.0 + g->node[aq])) * g->hx;
                    double dx = x - mx;
                    double d2 = ia * dx * dx + 2.0 * ib * dx * dv + ic * dv * dv;
                    if (d2 > r2)
                        continue;
                    double qv = norm * exp(-0.5 * d2);
                    total += 0.5 * g->hx * g->node_w[aq] * wv * qv;
                    if (in) {
                        gp_status st = gp_op_add(sink, iv * g->nx + (int)(cx * k + aq), j, qv * wj);
                        if (st != GP_OK)
                            return gp_error_set(err, st, "transition from point %d: cannot store entry", j);
                    }
                }
            }
        }
    }
    if (!with_total)
        total = -expm1(-0.5 * r2);
    if (total > 0.0) {
        gp_status st = gp_op_set_column_total(sink, j, total);
        if (st != GP_OK)
            return gp_error_set(err, st, "transition from point %d: cannot store its total", j);
    }
    return GP_OK;
}
