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
 * sampled at the box edge and at TAIL_FIT - 1 node spacings inside (on the line through
 * the nearest box point B), and continued by the parabola through the edge value that
 * fits the inner samples best (least squares), its curvature capped at zero (never a
 * slower than exponential decay): exact for Gaussian and exponential tails, and, unlike
 * the parabola through three samples, not thrown off by the interpolation error of any one
 * of them (docs/SPLINE.md, "The box edges"). Zero where the density does not decay
 * outward, or where fewer than two inner samples are positive. A corner multiplies the two
 * continuations. */
#define TAIL_FIT 6
static double tail_value(const gp_spline *s, const double *c, const struct gp_spline_tail *t) {
    const gp_spline_box *B = &s->box;
    double f0 = gp_spline_value(s, c, t->x, t->v);
    if (!(f0 > 0.0))
        return 0.0;
    double l0 = log(f0), expo = 0.0;
    for (int axis = 0; axis < 2; axis++) {
        double d = axis == 0 ? t->dx : t->dv;
        if (d == 0.0)
            continue;
        double h = axis == 0 ? s->bx.h : s->bv.h, dir = d > 0 ? 1.0 : -1.0;
        double edge = axis == 0 ? (dir > 0 ? B->x_hi : B->x_lo) : (dir > 0 ? B->v_hi : B->v_lo);
        /* l(r) - l0 = S r + C r^2 in the outward coordinate r (node spacings): samples at
         * r = -1 .. -(TAIL_FIT - 1) */
        double m2 = 0.0, m3 = 0.0, m4 = 0.0, y1 = 0.0, y2 = 0.0;
        int used = 0;
        for (int k = 1; k < TAIL_FIT; k++) {
            double q = edge - dir * k * h;
            double f = axis == 0 ? gp_spline_value(s, c, q, t->v) : gp_spline_value(s, c, t->x, q);
            if (!(f > 0.0))
                continue;
            double r = -k, y = log(f) - l0;
            m2 += r * r, m3 += r * r * r, m4 += r * r * r * r;
            y1 += r * y, y2 += r * r * y;
            used++;
        }
        if (used < 2)
            return 0.0;
        double det = m2 * m4 - m3 * m3;
        double slope = (y1 * m4 - y2 * m3) / det, curv = (m2 * y2 - m3 * y1) / det;
        if (curv > 0.0) { /* capped: the best exponential through the edge value */
            curv = 0.0;
            slope = y1 / m2;
        }
        if (!(slope < 0.0))
            return 0.0;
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
    enum { SUM_BLOCK = 256 };
    int nblocks = (op->n + SUM_BLOCK - 1) / SUM_BLOCK;
    double *part = work + (long)s->mv * s->mx; /* 4 per block: nv * mx >= n doubles there */
    double clipped = 0.0, min_value = 0.0, positive = 0.0, inflow = 0.0, scale = 1.0;
    /* one parallel region: prefilter, product, tail and clipping share its threads */
#pragma omp parallel num_threads(gp_spline_threads(s))
    {
        gp_spline_prefilter(s, p_in, work);
        /* Fixed blocks of SUM_BLOCK nodes, each by one thread: the product of their rows (as
         * runs of consecutive columns, spline_runs.c: the kernel of operator.c), the tail,
         * then the clipping of negative overshoot and the block's mass sums, which are
         * combined in block order below (the same for any thread count; their scratch is
         * the prefilter's row buffer, free after the prefilter). Clipping sets negative
         * values to zero; with GP_SPLINE_CLIP_CONSERVE that (negative) mass is taken back
         * from the positive values in proportion, so that clipping neither creates nor
         * destroys probability. */
#pragma omp for schedule(static, 1)
        for (int b = 0; b < nblocks; b++) {
            int i0 = b * SUM_BLOCK, i1 = i0 + SUM_BLOCK < op->n ? i0 + SUM_BLOCK : op->n;
            double c = 0.0, low = 0.0, pos = 0.0, in = 0.0;
            for (int i = i0; i < i1; i++)
                p_out[i] = op->run_ptr ? gp_op_row_runs(val + rp[i], op->run_col, op->run_len,
                                                        op->run_ptr[i], op->run_ptr[i + 1], coef)
                                       : gp_op_row_gather(val, col, rp[i], rp[i + 1], coef);
            if (op->tail_ptr)
                for (int i = i0; i < i1; i++) {
                    double sum = 0.0;
                    for (long e = op->tail_ptr[i]; e < op->tail_ptr[i + 1]; e++)
                        sum += op->tail[e].f * tail_value(s, coef, &op->tail[e]);
                    p_out[i] += sum;
                    in += s->w[i] * sum;
                }
            for (int i = i0; i < i1; i++) {
                if (p_out[i] < 0.0) {
                    if (p_out[i] < low)
                        low = p_out[i];
                    if (s->opts.clip != GP_SPLINE_CLIP_OFF) {
                        c -= s->w[i] * p_out[i];
                        p_out[i] = 0.0;
                    }
                } else
                    pos += s->w[i] * p_out[i];
            }
            part[4 * b] = c, part[4 * b + 1] = low, part[4 * b + 2] = pos, part[4 * b + 3] = in;
        }
#pragma omp single
        {
            for (int b = 0; b < nblocks; b++) {
                clipped += part[4 * b];
                min_value = part[4 * b + 1] < min_value ? part[4 * b + 1] : min_value;
                positive += part[4 * b + 2];
                inflow += part[4 * b + 3];
            }
            if (s->opts.clip == GP_SPLINE_CLIP_CONSERVE && clipped > 0.0 && positive > clipped)
                scale = (positive - clipped) / positive;
        }
        if (scale != 1.0) {
#pragma omp for schedule(static)
            for (int i = 0; i < op->n; i++)
                p_out[i] *= scale;
        }
    }
    if (info) {
        info->inflow = inflow;
        info->clipped = clipped;
        info->min_value = min_value;
    }
}
