/* Applying a step operator of the spline scheme (spline.h): prefilter of the node values
 * to B-spline coefficients, the sparse product of the operator's rows, the continued tail
 * of pairs starting beyond the box (GP_SPLINE_OUTSIDE_TAIL), and the clipping of negative
 * node values. One parallel region; every sum has a fixed order, so the result is
 * bit-identical for any number of threads. Operators are built in spline_op.c. */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "pi/engine/operator.h"
#include "pi/spline/spline_impl.h"

/* The continued tail at a pair starting outside the box, or (end zone) inside it within
 * TAIL_ZONE node spacings of an edge. Along the axis of the edge, log s is sampled at the
 * edge and TAIL_FIT - 1 node spacings inside (on the line through the pair's tangential
 * coordinate) and fitted by a parabola in least squares, its curvature capped at zero
 * (never a slower than exponential decay): exact for Gaussian and exponential tails, and
 * not thrown off by the interpolation error of any one sample (docs/SPLINE.md, "The box
 * edges"). Where the density does not decay outward the pair gets 0 outside and the
 * spline's value inside. A corner adds the two continuations' exponents. */
#define TAIL_FIT 6
static double tail_value(const gp_spline *s, const double *c, const struct gp_spline_tail *t) {
    const gp_spline_box *B = &s->box;
    double expo = 0.0, base = 0.0;
    int fitted = 0;
    for (int axis = 0; axis < 2; axis++) {
        double d = axis == 0 ? t->dx : t->dv;
        if (d == 0.0)
            continue;
        double h = axis == 0 ? s->bx.h : s->bv.h;
        double at = axis == 0 ? t->x : t->v, hi = axis == 0 ? B->x_hi : B->v_hi;
        double dir = at == hi ? 1.0 : -1.0, edge = at, u = dir * d / h; /* u < 0: inside */
        double m[5] = {0}, y[3] = {0};
        int used = 0;
        for (int k = 0; k < TAIL_FIT; k++) {
            double q = edge - dir * k * h;
            double f = axis == 0 ? gp_spline_value(s, c, q, t->v) : gp_spline_value(s, c, t->x, q);
            if (!(f > 0.0))
                continue;
            double r = -k, ly = log(f), rp = 1.0;
            for (int e = 0; e < 5; e++, rp *= r)
                m[e] += rp;
            y[0] += ly, y[1] += r * ly, y[2] += r * r * ly;
            used++;
        }
        double a0 = 0.0, a1 = 0.0, a2 = 0.0;
        if (used >= 3) { /* normal equations of a0 + a1 r + a2 r^2 (Cramer) */
            double A[3][3] = {{m[0], m[1], m[2]}, {m[1], m[2], m[3]}, {m[2], m[3], m[4]}};
            double det = A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
                         A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
                         A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
            double sol[3];
            for (int col = 0; col < 3; col++) {
                double M[3][3];
                for (int i = 0; i < 3; i++)
                    for (int j = 0; j < 3; j++)
                        M[i][j] = j == col ? y[i] : A[i][j];
                sol[col] = (M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
                            M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                            M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0])) /
                           det;
            }
            a0 = sol[0], a1 = sol[1], a2 = sol[2];
        }
        if (used >= 2 && !(used >= 3 && a2 <= 0.0)) { /* capped: the best exponential */
            double dn = m[0] * m[2] - m[1] * m[1];
            a2 = 0.0;
            a0 = (y[0] * m[2] - y[1] * m[1]) / dn;
            a1 = (m[0] * y[1] - m[1] * y[0]) / dn;
        }
        if (used < 2 || !(a1 < 0.0)) { /* no outward decay */
            if (u > 0.0)
                return 0.0;
            return gp_spline_value(s, c, axis == 0 ? t->x + t->dx : t->x,
                                   axis == 0 ? t->v : t->v + t->dv);
        }
        if (!fitted)
            base = a0;
        fitted = 1;
        expo += a1 * u + a2 * u * u;
    }
    return fitted ? exp(base + expo) : 0.0;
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
    double clipped = 0.0, min_value = 0.0, inflow = 0.0;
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
        /* every thread combines the blocks' sums, in block order (the same numbers on each:
         * no further barrier), and scales its share */
        double c_all = 0.0, low_all = 0.0, pos_all = 0.0, in_all = 0.0, f = 1.0;
        for (int b = 0; b < nblocks; b++) {
            c_all += part[4 * b];
            low_all = part[4 * b + 1] < low_all ? part[4 * b + 1] : low_all;
            pos_all += part[4 * b + 2];
            in_all += part[4 * b + 3];
        }
        if (s->opts.clip == GP_SPLINE_CLIP_CONSERVE && c_all > 0.0 && pos_all > c_all)
            f = (pos_all - c_all) / pos_all;
        if (f != 1.0) {
#pragma omp for schedule(static) nowait
            for (int i = 0; i < op->n; i++)
                p_out[i] *= f;
        }
#pragma omp master
        {
            clipped = c_all, min_value = low_all, inflow = in_all;
        }
    }
    if (info) {
        info->inflow = inflow;
        info->clipped = clipped;
        info->min_value = min_value;
    }
}
