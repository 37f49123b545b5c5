/* Applying a step operator of the spline scheme (spline.h): prefilter of the node values
 * to B-spline coefficients, the sparse product of the operator's rows, the continued tail
 * of pairs starting beyond the box (GP_SPLINE_OUTSIDE_TAIL), and the clipping of negative
 * node values. One parallel region; every sum has a fixed order, so the result is
 * bit-identical for any number of threads. Operators are built in spline_op.c. */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "pi/operator.h"
#include "pi/spline_impl.h"

/* The continued tail at a pair starting outside. Along each axis it crosses, log s is
 * sampled at the box edge and one and two node spacings inside (on the line through the
 * nearest box point B), and continued by the parabola through the three samples, with its
 * curvature capped at zero (never a slower than exponential decay): exact for Gaussian
 * and exponential tails. Zero where a sample is not positive or the density does not
 * decay outward. A corner multiplies the two continuations. */
static double tail_value(const gp_spline *s, const double *c, const struct gp_spline_tail *t) {
    const gp_spline_box *B = &s->box;
    double f0 = gp_spline_value(s, c, t->x, t->v);
    if (!(f0 > 0.0))
        return 0.0;
    double expo = 0.0;
    for (int axis = 0; axis < 2; axis++) {
        double d = axis == 0 ? t->dx : t->dv;
        if (d == 0.0)
            continue;
        double h = axis == 0 ? s->bx.h : s->bv.h, dir = d > 0 ? 1.0 : -1.0;
        double x1 = t->x, v1 = t->v, x2 = t->x, v2 = t->v;
        if (axis == 0) {
            x1 = (dir > 0 ? B->x_hi : B->x_lo) - dir * h;
            x2 = x1 - dir * h;
        } else {
            v1 = (dir > 0 ? B->v_hi : B->v_lo) - dir * h;
            v2 = v1 - dir * h;
        }
        double f1 = gp_spline_value(s, c, x1, v1), f2 = gp_spline_value(s, c, x2, v2);
        if (!(f1 > 0.0) || !(f2 > 0.0))
            return 0.0;
        double l0 = log(f0), l1 = log(f1), l2 = log(f2);
        double slope = 0.5 * (3.0 * l0 - 4.0 * l1 + l2), curv = 0.5 * (l0 - 2.0 * l1 + l2);
        if (!(slope < 0.0))
            return 0.0;
        if (curv > 0.0)
            curv = 0.0;
        double u = fabs(d) / h;
        expo += slope * u + curv * u * u;
    }
    return f0 * exp(expo);
}

void gp_spline_apply(const gp_spline *s, const gp_spline_op *op, const double *p_in,
                     double *p_out, double *work, gp_spline_apply_info *info) {
    const double *coef = work;
    const long *rp = op->row_ptr;
    const int *col = op->col;
    const double *val = op->val;
    double *tail_sum = work + gp_spline_work_size(s) - op->n; /* kept for the inflow sum */
    /* one parallel region: prefilter, product and tail share its threads */
#pragma omp parallel num_threads(gp_spline_threads(s))
    {
        gp_spline_prefilter(s, p_in, work);
        /* rows as runs of consecutive columns (spline_runs.c): the kernel of operator.c */
#pragma omp for schedule(static)
        for (int i = 0; i < op->n; i++)
            p_out[i] = op->run_ptr ? gp_op_row_runs(val + rp[i], op->run_col, op->run_len,
                                                    op->run_ptr[i], op->run_ptr[i + 1], coef)
                                   : gp_op_row_gather(val, col, rp[i], rp[i + 1], coef);
        if (op->tail_ptr) {
#pragma omp for schedule(static)
            for (int i = 0; i < op->n; i++) {
                double sum = 0.0;
                for (long e = op->tail_ptr[i]; e < op->tail_ptr[i + 1]; e++)
                    sum += op->tail[e].f * tail_value(s, coef, &op->tail[e]);
                p_out[i] += sum;
                tail_sum[i] = sum;
            }
        }
    }
    double inflow = 0.0;
    if (op->tail_ptr) {
        for (int i = 0; i < op->n; i++)
            inflow += s->w[i] * tail_sum[i];
    }
    /* Negative overshoot: clip to zero; with GP_SPLINE_CLIP_CONSERVE take that (negative)
     * mass back from the positive values in proportion, so that clipping neither creates
     * nor destroys probability. */
    double clipped = 0.0, min_value = 0.0, positive = 0.0;
    for (int i = 0; i < op->n; i++) {
        if (p_out[i] < 0.0) {
            if (p_out[i] < min_value)
                min_value = p_out[i];
            if (s->opts.clip != GP_SPLINE_CLIP_OFF) {
                clipped -= s->w[i] * p_out[i];
                p_out[i] = 0.0;
            }
        } else
            positive += s->w[i] * p_out[i];
    }
    if (s->opts.clip == GP_SPLINE_CLIP_CONSERVE && clipped > 0.0 && positive > clipped) {
        double scale = (positive - clipped) / positive;
        for (int i = 0; i < op->n; i++)
            p_out[i] *= scale;
    }
    if (info) {
        info->inflow = inflow;
        info->clipped = clipped;
        info->min_value = min_value;
    }
}
