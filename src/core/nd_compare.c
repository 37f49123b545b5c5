/* Distances between the marginals of two d-dimensional results (nd_result.h), with the
 * distances of compare.h: each marginal is a density on bins centred on the grid points.
 *
 * Like with like: a PI marginal holds node values, an MC marginal bin averages (a
 * histogram on bins of width h centred on the nodes). When one side holds node values and
 * the other bin averages, the node values are replaced by the cell averages of the
 * interpolant the engine uses (core/cell_average.h). The marginal of the engine's tensor
 * quintic spline is the 1-D (2-D) quintic spline of the marginal's node values: integrating
 * sum c_ijk B(y - j) B(z - k) over y and z leaves sum_jk c_ijk, and the prefilter along y
 * and z keeps sums (its gain at zero frequency is 1), so sum_jk c_ijk are the coefficients
 * of the node sums along x. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/cell_average.h"
#include "gearpi/compare.h"
#include "gearpi/nd_result.h"

int gp_nd_result_bin_averages(const gp_nd_result *r) { return !strcmp(r->method, "mc"); }

int gp_nd_compare_cell_averaged(const gp_nd_result *a, const gp_nd_result *b) {
    int ma = gp_nd_result_bin_averages(a), mb = gp_nd_result_bin_averages(b);
    return ma == mb ? 0 : ma ? 2 : 1;
}

static double spacing(const gp_nd_result *r, int a) {
    return (r->hi[a] - r->lo[a]) / (r->n[a] - 1);
}

/* The bins of pair (a, b) of r as a display: x along a, v along b. */
static gp_display pair_display(const gp_nd_result *r, int a, int b) {
    double ha = spacing(r, a), hb = spacing(r, b);
    gp_display d = {r->n[a], r->n[b], r->lo[a] - ha / 2, r->hi[a] + ha / 2, r->lo[b] - hb / 2,
                    r->hi[b] + hb / 2};
    return d;
}

static int same_axis(const gp_nd_result *a, int i, const gp_nd_result *b) {
    return a->n[i] == b->n[i] && a->lo[i] == b->lo[i] && a->hi[i] == b->hi[i];
}

static gp_cell_axis axis_of(const gp_nd_result *r, int a) {
    gp_cell_axis x = {r->n[a], r->lo[a], spacing(r, a)};
    return x;
}

/* Node values against bins on another axis i: the node side's interpolant is averaged
 * over the other side's bins (exact integrals), so the histograms are never resampled.
 * Only when the node side has no standard errors (a PI result has none). */
static int onto_other_bins(const gp_nd_result *a, const gp_nd_result *b, int conv, int i) {
    if (!conv || same_axis(a, i, b))
        return 0;
    const gp_nd_result *nodes = conv == 1 ? a : b;
    return nodes->n_frames > 0 && !nodes->frames[0].marginal1_se;
}

static gp_distances distances(const double *pa, const double *pb, const double *sa,
                              const double *sb, size_t n, double cell, double h1) {
    gp_distances d;
    d.l1 = gp_density_l1(pa, pb, n, cell);
    d.hellinger = gp_density_hellinger(pa, pb, n, cell);
    d.ks = h1 > 0 ? gp_density_ks(pa, pb, n, h1) : NAN;
    d.l1_noise = (sa || sb) ? gp_density_l1_noise(sa, sb, n, cell) : 0.0;
    return d;
}

gp_status gp_nd_compare_frames(const gp_nd_result *a, int ia, const gp_nd_result *b, int ib,
                               gp_distances *dist1, gp_distances *dist2, int *resampled,
                               gp_error *err) {
    if (!a || !b || ia < 0 || ia >= a->n_frames || ib < 0 || ib >= b->n_frames)
        return gp_error_set(err, GP_ERR_INVALID, "nd compare: bad frame");
    if (a->d != b->d)
        return gp_error_set(err, GP_ERR_INVALID, "nd compare: d = %d against d = %d", a->d, b->d);
    for (int i = 0; i < a->d; i++)
        if (strcmp(a->coord[i], b->coord[i]))
            return gp_error_set(err, GP_ERR_INVALID, "nd compare: coordinate %d is %s against %s",
                                i, a->coord[i], b->coord[i]);
    const gp_nd_frame *fa = &a->frames[ia], *fb = &b->frames[ib];
    int d = a->d, nmax = 0;
    for (int i = 0; i < d; i++) { /* b's too: its cell averages before a resampling */
        nmax = a->n[i] > nmax ? a->n[i] : nmax;
        nmax = b->n[i] > nmax ? b->n[i] : nmax;
    }
    size_t cap = (size_t)nmax * (size_t)nmax;
    int conv = gp_nd_compare_cell_averaged(a, b); /* 1: a's node values, 2: b's */
    double *rb = malloc(cap * sizeof *rb), *rs = malloc(cap * sizeof *rs);
    double *ca = conv ? malloc(cap * sizeof *ca) : NULL;
    if (!rb || !rs || (conv && !ca)) {
        free(rb);
        free(rs);
        free(ca);
        return gp_error_set(err, GP_ERR_NOMEM, "nd compare: out of memory");
    }
    gp_status st = GP_OK;
    *resampled = 0;
    for (int i = 0; i < d; i++) {
        const double *pa = fa->marginal1 + a->m1_offset[i], *pb = fb->marginal1 + b->m1_offset[i];
        const double *sa = fa->marginal1_se ? fa->marginal1_se + a->m1_offset[i] : NULL;
        const double *sb = fb->marginal1_se ? fb->marginal1_se + b->m1_offset[i] : NULL;
        double h = spacing(a, i);
        if (onto_other_bins(a, b, conv, i)) { /* the node values' averages over the bins */
            int to_b = conv == 1;
            const gp_nd_result *bins = to_b ? b : a;
            st = gp_cell_averages_onto_line(to_b ? pa : pb, axis_of(to_b ? a : b, i),
                                            axis_of(bins, i), ca, err);
            if (st != GP_OK)
                break;
            if (to_b)
                pa = ca;
            else
                pb = ca;
            dist1[i] = distances(pa, pb, sa, sb, (size_t)bins->n[i], spacing(bins, i),
                                 spacing(bins, i));
            continue;
        }
        if (conv == 1 && (st = gp_cell_averages_line(pa, a->n[i], ca, err)) == GP_OK)
            pa = ca;
        if (conv == 2 && (st = gp_cell_averages_line(pb, b->n[i], ca, err)) == GP_OK)
            pb = ca;
        if (st != GP_OK)
            break;
        if (!same_axis(a, i, b)) {
            double hb = spacing(b, i);
            gp_resample_line(b->lo[i] - hb / 2, b->hi[i] + hb / 2, b->n[i], pb, a->lo[i] - h / 2,
                             a->hi[i] + h / 2, a->n[i], rb);
            if (sb)
                gp_resample_line(b->lo[i] - hb / 2, b->hi[i] + hb / 2, b->n[i], sb,
                                 a->lo[i] - h / 2, a->hi[i] + h / 2, a->n[i], rs);
            pb = rb;
            sb = sb ? rs : NULL;
            *resampled = 1;
        }
        dist1[i] = distances(pa, pb, sa, sb, (size_t)a->n[i], h, h);
    }
    for (int i = 0; st == GP_OK && i < d; i++)
        for (int j = i + 1; st == GP_OK && j < d; j++) {
            int p = gp_nd_pair_index(d, i, j);
            const double *pa = fa->marginal2 + a->m2_offset[p];
            const double *pb = fb->marginal2 + b->m2_offset[p];
            const double *sa = fa->marginal2_se ? fa->marginal2_se + a->m2_offset[p] : NULL;
            const double *sb = fb->marginal2_se ? fb->marginal2_se + b->m2_offset[p] : NULL;
            if (onto_other_bins(a, b, conv, i) || onto_other_bins(a, b, conv, j)) {
                int to_b = conv == 1;
                const gp_nd_result *nodes = to_b ? a : b, *bins = to_b ? b : a;
                st = gp_cell_averages_onto_pair(to_b ? pa : pb, axis_of(nodes, i),
                                                axis_of(nodes, j), axis_of(bins, i),
                                                axis_of(bins, j), ca, err);
                if (st != GP_OK)
                    break;
                if (to_b)
                    pa = ca;
                else
                    pb = ca;
                dist2[p] = distances(pa, pb, sa, sb, (size_t)bins->n[i] * bins->n[j],
                                     spacing(bins, i) * spacing(bins, j), 0.0);
                continue;
            }
            if (conv == 1 && (st = gp_cell_averages_pair(pa, a->n[i], a->n[j], ca, err)) == GP_OK)
                pa = ca;
            if (conv == 2 && (st = gp_cell_averages_pair(pb, b->n[i], b->n[j], ca, err)) == GP_OK)
                pb = ca;
            if (st != GP_OK)
                break;
            if (!same_axis(a, i, b) || !same_axis(a, j, b)) {
                gp_display da = pair_display(a, i, j), db = pair_display(b, i, j);
                gp_resample_joint(&db, pb, &da, rb);
                if (sb)
                    gp_resample_joint(&db, sb, &da, rs);
                pb = rb;
                sb = sb ? rs : NULL;
                *resampled = 1;
            }
            dist2[p] = distances(pa, pb, sa, sb, (size_t)a->n[i] * a->n[j],
                                 spacing(a, i) * spacing(a, j), 0.0);
        }
    free(rb);
    free(rs);
    free(ca);
    return st;
}
