/* Reliability counts per mesh of the d-dimensional Monte Carlo (nd_tally.h). Counts are
 * integers per sample, the speed sums per sample, both reduced in sample order, and the
 * speed histograms integer counts summed over the threads: the bits do not depend on the
 * thread count. Rates: sum c_i / (N w), standard error sqrt(var(c_i) / N) / w (the samples
 * are independent, docs/RELIABILITY.md); the mean back-impact speed sum s_i / sum c_i with
 * its delta-method error. */
#include "mc/nd_tally.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

gp_status nd_tally_init(nd_tally *t, int n, const gp_nd_mesh *m, long samples, int threads,
                        const double *lo, const double *hi, gp_error *err) {
    memset(t, 0, sizeof *t);
    if (n <= 0)
        return GP_OK;
    if (n > GP_ND_MAX_MESHES)
        return gp_error_set(err, GP_ERR_INVALID, "mc nd: %d meshes (at most %d)", n,
                            GP_ND_MAX_MESHES);
    t->n_meshes = n;
    memcpy(t->mesh, m, (size_t)n * sizeof *m);
    t->samples = samples;
    t->threads = threads;
    for (int i = 0; i < n; i++)
        t->u_max[i] = fmax(fabs(lo[m[i].v_axis]), fabs(hi[m[i].v_axis]));
    t->count = calloc((size_t)samples * n * ND_TALLY_KINDS, sizeof *t->count);
    t->speed = calloc((size_t)samples * n, sizeof *t->speed);
    t->hist = calloc((size_t)threads * n * 2 * GP_IMPACT_BINS, sizeof *t->hist);
    if (!t->count || !t->speed || !t->hist) {
        nd_tally_free(t);
        return gp_error_set(err, GP_ERR_NOMEM, "mc nd: out of memory for the crossing counts");
    }
    return GP_OK;
}

void nd_tally_free(nd_tally *t) {
    free(t->count);
    free(t->speed);
    free(t->hist);
    memset(t, 0, sizeof *t);
}

void nd_tally_reset(nd_tally *t) {
    if (t->n_meshes <= 0)
        return;
    size_t n = (size_t)t->n_meshes;
    memset(t->count, 0, (size_t)t->samples * n * ND_TALLY_KINDS * sizeof *t->count);
    memset(t->speed, 0, (size_t)t->samples * n * sizeof *t->speed);
    memset(t->hist, 0, (size_t)t->threads * n * 2 * GP_IMPACT_BINS * sizeof *t->hist);
}

static void bin_speed(nd_tally *t, int th, int i, int which, double u) {
    double k = floor(u / t->u_max[i] * GP_IMPACT_BINS);
    if (k >= 0 && k < GP_IMPACT_BINS)
        t->hist[(((size_t)th * t->n_meshes + i) * 2 + which) * GP_IMPACT_BINS + (long)k]++;
}

void nd_tally_drift(nd_tally *t, long s, int th, const double *a, const double *b, double h2) {
    for (int i = 0; i < t->n_meshes; i++) {
        int ax = t->mesh[i].x_axis;
        double xa = a[ax], xb = b[ax], back = -t->mesh[i].coast;
        int *c = t->count + ((size_t)s * t->n_meshes + i) * ND_TALLY_KINDS;
        double u = fabs(xb - xa) / h2; /* the drift's speed |v| */
        if (xa > 1.0 && xb <= 1.0)
            c[0]++;
        else if (xa <= 1.0 && xb > 1.0) {
            c[1]++;
            bin_speed(t, th, i, 1, u);
        }
        if (xa > back && xb <= back) {
            c[2]++;
            t->speed[(size_t)s * t->n_meshes + i] += u;
            bin_speed(t, th, i, 0, u);
        }
    }
}

void nd_tally_frame(const nd_tally *t, const double *z, int d, double time, double w,
                    gp_nd_frame *f) {
    const long S = t->samples;
    const double n = (double)S;
    for (int i = 0; i < t->n_meshes; i++) {
        const gp_nd_mesh *m = &t->mesh[i];
        gp_nd_mesh_rel *o = &f->mesh_rel[i];
        memset(o, 0, sizeof *o);
        long reg[3] = {0, 0, 0};
        double f1 = 0, f2 = 0, f4 = 0;
        double c1[ND_TALLY_KINDS] = {0}, c2[ND_TALLY_KINDS] = {0}, s1 = 0, ss = 0, sc = 0;
        for (long s = 0; s < S; s++) {
            double x = z[(size_t)s * d + m->x_axis];
            reg[x < -m->coast ? GP_REGION_BACK : (x > 1.0 ? GP_REGION_DRIVE : GP_REGION_SEPARATED)]++;
            if (m->force) {
                double F = m->force(m->force_ctx, m->which, time, x), F2 = F * F;
                f1 += F;
                f2 += F2;
                f4 += F2 * F2;
            }
            const int *c = t->count + ((size_t)s * t->n_meshes + i) * ND_TALLY_KINDS;
            for (int k = 0; k < ND_TALLY_KINDS; k++) {
                c1[k] += c[k];
                c2[k] += (double)c[k] * c[k];
            }
            double sp = t->speed[(size_t)s * t->n_meshes + i];
            s1 += sp;
            ss += sp * sp;
            sc += sp * c[2];
        }
        for (int k = 0; k < 3; k++) {
            o->rel.region[k] = (double)reg[k] / n;
            o->se.region[k] = sqrt(o->rel.region[k] * (1.0 - o->rel.region[k]) / n);
        }
        if (m->force) {
            double mf = f1 / n, m2 = f2 / n;
            double vf = S > 1 ? fmax(f2 / n - mf * mf, 0.0) * n / (n - 1) : 0.0;
            double v2 = S > 1 ? fmax(f4 / n - m2 * m2, 0.0) * n / (n - 1) : 0.0;
            o->force_mean = mf;
            o->force_mean_se = sqrt(vf / n);
            o->force_rms = sqrt(m2);
            o->force_rms_se = o->force_rms > 0.0 ? sqrt(v2 / n) / (2.0 * o->force_rms) : 0.0;
        }
        if (w > 0.0) {
            double rate[3], se[3];
            for (int k = 0; k < 3; k++) {
                double mc = c1[k] / n, vc = S > 1 ? fmax(c2[k] / n - mc * mc, 0.0) * n / (n - 1)
                                                  : 0.0;
                rate[k] = mc / w;
                se[k] = sqrt(vc / n) / w;
            }
            o->rel.rate_separation = rate[0];
            o->se.rate_separation = se[0];
            o->rel.rate_recontact = rate[1];
            o->se.rate_recontact = se[1];
            o->rel.rate_back_impact = rate[2];
            o->se.rate_back_impact = se[2];
            if (c1[2] > 0) { /* ratio estimator r = sum s / sum c, var of s_i - r c_i */
                double r = s1 / c1[2], mcb = c1[2] / n;
                double v = (ss - 2.0 * r * sc + r * r * c2[2]) / n;
                o->rel.mean_back_speed = r;
                o->se.mean_back_speed = S > 1 ? sqrt(fmax(v, 0.0) / (n - 1)) / mcb : 0.0;
            }
            o->win = o->rel; /* the window's rates are the counts' (nd_result.h) */
            o->win_se = o->se;
            memset(o->win.region, 0, sizeof o->win.region);
            memset(o->win_se.region, 0, sizeof o->win_se.region);
        }
        for (int which = 0; which < 2; which++) {
            double *out = which ? o->recontact_speed : o->back_speed, total = 0.0;
            for (int b = 0; b < GP_IMPACT_BINS; b++) {
                long c = 0;
                for (int th = 0; th < t->threads; th++)
                    c += t->hist[(((size_t)th * t->n_meshes + i) * 2 + which) * GP_IMPACT_BINS + b];
                out[b] = (double)c;
                total += (double)c;
            }
            double du = t->u_max[i] / GP_IMPACT_BINS;
            for (int b = 0; b < GP_IMPACT_BINS; b++)
                out[b] = total > 0.0 ? out[b] / (total * du) : 0.0;
        }
    }
}
