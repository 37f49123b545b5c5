/* Statistics of the Monte Carlo samples at the output times, accumulated block by block:
 * a shared histogram of integer counts on the display grid (exact, so the order of the
 * additions does not matter), and per chunk of blocks the in-box count, region counts and
 * the power sums S_ij = sum dx^i dv^j (i + j <= 4) about a shift (the mean of the chunk's
 * first block). The chunks are merged in a fixed order, each recentred on the global mean
 * by the binomial theorem, which gives central moments to fourth order without
 * cancellation; the standard errors of the mean (sqrt(var / n)) and of the covariance
 * entries (sqrt((m4 - m2^2) / n), m4 the matching fourth central moment) follow. The
 * densities are counts / (N * bin area) with binomial errors sqrt(p (1 - p) / N). */
#include "mc/accumulate.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

gp_status gp_mc_acc_create(gp_mc_acc *a, const gp_display *box, int n_out, int n_chunks,
                           gp_error *err) {
    memset(a, 0, sizeof *a);
    a->back = -1.0;
    a->box = *box;
    a->n_out = n_out;
    a->n_chunks = n_chunks;
    a->n_bins = (size_t)box->nx * (size_t)box->nv;
    a->hist = calloc((size_t)n_out * a->n_bins, sizeof *a->hist);
    a->chunks = calloc((size_t)n_out * (size_t)n_chunks, sizeof *a->chunks);
    if (!a->hist || !a->chunks) {
        gp_mc_acc_free(a);
        return gp_error_set(err, GP_ERR_NOMEM,
                            "mc: out of memory for the histograms (%d outputs of %d x %d bins)",
                            n_out, box->nx, box->nv);
    }
    return GP_OK;
}

void gp_mc_acc_free(gp_mc_acc *a) {
    if (!a)
        return;
    free(a->hist);
    free(a->chunks);
    memset(a, 0, sizeof *a);
}

static inline int in_box(const gp_display *b, double x, double v) {
    return x >= b->x_lo && x <= b->x_hi && v >= b->v_lo && v <= b->v_hi;
}

void gp_mc_acc_block(gp_mc_acc *a, int out, int chunk, const double *x, const double *v,
                     const int8_t *skip, int n) {
    const gp_display *b = &a->box;
    gp_mc_chunk_acc *ch = &a->chunks[(size_t)out * (size_t)a->n_chunks + (size_t)chunk];
    if (!ch->have_shift) {
        double sx = 0.0, sv = 0.0;
        long m = 0;
        for (int j = 0; j < n; j++)
            if ((!skip || !skip[j]) && in_box(b, x[j], v[j])) {
                sx += x[j];
                sv += v[j];
                m++;
            }
        ch->shift[0] = m ? sx / (double)m : 0.5 * (b->x_lo + b->x_hi);
        ch->shift[1] = m ? sv / (double)m : 0.5 * (b->v_lo + b->v_hi);
        ch->have_shift = 1;
    }
    double s[5][5];
    memset(s, 0, sizeof s);
    const double dxb = (b->x_hi - b->x_lo) / b->nx, dvb = (b->v_hi - b->v_lo) / b->nv;
    uint64_t *hist = a->hist + (size_t)out * a->n_bins;
    long m = 0, reg[GP_N_REGIONS] = {0, 0, 0};
    for (int j = 0; j < n; j++) {
        const double X = x[j], V = v[j];
        if ((skip && skip[j]) || !in_box(b, X, V))
            continue;
        m++;
        reg[(X < a->back) ? GP_REGION_BACK : (X > 1.0) ? GP_REGION_DRIVE : GP_REGION_SEPARATED]++;
        int ix = (int)((X - b->x_lo) / dxb), iv = (int)((V - b->v_lo) / dvb);
        if (ix >= b->nx)
            ix = b->nx - 1;
        if (iv >= b->nv)
            iv = b->nv - 1;
        size_t bin = (size_t)iv * (size_t)b->nx + (size_t)ix;
#pragma omp atomic update
        hist[bin]++;
        const double dx = X - ch->shift[0], dv = V - ch->shift[1];
        double px[5] = {1.0, dx, dx * dx, dx * dx * dx, dx * dx * dx * dx};
        double pv[5] = {1.0, dv, dv * dv, dv * dv * dv, dv * dv * dv * dv};
        for (int i = 0; i <= 4; i++)
            for (int k = 0; i + k <= 4; k++)
                s[i][k] += px[i] * pv[k];
    }
    ch->n_in += m;
    for (int r = 0; r < GP_N_REGIONS; r++)
        ch->region[r] += reg[r];
    for (int i = 0; i <= 4; i++)
        for (int k = 0; i + k <= 4; k++)
            ch->s[i][k] += s[i][k];
}

static double binom(int n, int k) {
    static const double c[5][5] = {
        {1, 0, 0, 0, 0}, {1, 1, 0, 0, 0}, {1, 2, 1, 0, 0}, {1, 3, 3, 1, 0}, {1, 4, 6, 4, 1}};
    return c[n][k];
}

void gp_mc_acc_frame(const gp_mc_acc *a, int out, long samples, gp_frame *f) {
    const gp_display *b = &a->box;
    const double N = (double)samples;
    const gp_mc_chunk_acc *ch = &a->chunks[(size_t)out * (size_t)a->n_chunks];
    long n_in = 0, reg[GP_N_REGIONS] = {0, 0, 0};
    double mean[2] = {0.0, 0.0};
    for (int c = 0; c < a->n_chunks; c++) {
        n_in += ch[c].n_in;
        for (int r = 0; r < GP_N_REGIONS; r++)
            reg[r] += ch[c].region[r];
        mean[0] += (double)ch[c].n_in * ch[c].shift[0] + ch[c].s[1][0];
        mean[1] += (double)ch[c].n_in * ch[c].shift[1] + ch[c].s[0][1];
    }
    const double p_in = (double)n_in / N;
    f->mass = p_in;
    f->mass_se = sqrt(p_in * (1.0 - p_in) / N);
    for (int r = 0; r < GP_N_REGIONS; r++) {
        const double p = (double)reg[r] / N;
        f->region[r] = p;
        f->region_se[r] = sqrt(p * (1.0 - p) / N);
    }
    if (n_in == 0) {
        for (int i = 0; i < 2; i++)
            f->mean[i] = f->mean_se[i] = NAN;
        for (int i = 0; i < 3; i++)
            f->cov[i] = f->cov_se[i] = NAN;
    } else {
        const double n = (double)n_in;
        mean[0] /= n;
        mean[1] /= n;
        double t[5][5];
        memset(t, 0, sizeof t);
        for (int c = 0; c < a->n_chunks; c++) {
            if (ch[c].n_in == 0)
                continue;
            const double da = -(mean[0] - ch[c].shift[0]), db = -(mean[1] - ch[c].shift[1]);
            double pa[5] = {1.0, da, da * da, da * da * da, da * da * da * da};
            double pb[5] = {1.0, db, db * db, db * db * db, db * db * db * db};
            for (int i = 0; i <= 4; i++)
                for (int k = 0; i + k <= 4; k++) {
                    double sum = 0.0;
                    for (int p = 0; p <= i; p++)
                        for (int q = 0; q <= k; q++)
                            sum +=
                                binom(i, p) * binom(k, q) * pa[i - p] * pb[k - q] * ch[c].s[p][q];
                    t[i][k] += sum;
                }
        }
        /* t: sums of powers of the deviations from mean (t[1][0], t[0][1] ~ roundoff) */
        const double ex = t[1][0] / n, ev = t[0][1] / n;
        f->mean[0] = mean[0] + ex;
        f->mean[1] = mean[1] + ev;
        const double dof = (n_in > 1) ? n - 1.0 : NAN;
        const double c20 = (t[2][0] - n * ex * ex) / dof, c11 = (t[1][1] - n * ex * ev) / dof,
                     c02 = (t[0][2] - n * ev * ev) / dof;
        f->cov[0] = c20;
        f->cov[1] = c11;
        f->cov[2] = c02;
        const double m20 = t[2][0] / n, m11 = t[1][1] / n, m02 = t[0][2] / n;
        const double m40 = t[4][0] / n, m22 = t[2][2] / n, m04 = t[0][4] / n;
        f->mean_se[0] = sqrt(fmax(m20, 0.0) / n);
        f->mean_se[1] = sqrt(fmax(m02, 0.0) / n);
        f->cov_se[0] = sqrt(fmax(m40 - m20 * m20, 0.0) / n);
        f->cov_se[1] = sqrt(fmax(m22 - m11 * m11, 0.0) / n);
        f->cov_se[2] = sqrt(fmax(m04 - m02 * m02, 0.0) / n);
    }
    const double dxb = (b->x_hi - b->x_lo) / b->nx, dvb = (b->v_hi - b->v_lo) / b->nv;
    const uint64_t *hist = a->hist + (size_t)out * a->n_bins;
    for (int ix = 0; ix < b->nx; ix++)
        f->marginal_x[ix] = 0.0;
    for (int iv = 0; iv < b->nv; iv++) {
        uint64_t row = 0;
        for (int ix = 0; ix < b->nx; ix++) {
            const uint64_t cnt = hist[(size_t)iv * (size_t)b->nx + (size_t)ix];
            const double p = (double)cnt / N;
            f->joint[(size_t)iv * (size_t)b->nx + (size_t)ix] = p / (dxb * dvb);
            f->joint_se[(size_t)iv * (size_t)b->nx + (size_t)ix] =
                sqrt(p * (1.0 - p) / N) / (dxb * dvb);
            row += cnt;
        }
        const double p = (double)row / N;
        f->marginal_v[iv] = p / dvb;
        f->marginal_v_se[iv] = sqrt(p * (1.0 - p) / N) / dvb;
    }
    for (int ix = 0; ix < b->nx; ix++) {
        uint64_t col = 0;
        for (int iv = 0; iv < b->nv; iv++)
            col += hist[(size_t)iv * (size_t)b->nx + (size_t)ix];
        const double p = (double)col / N;
        f->marginal_x[ix] = p / dxb;
        f->marginal_x_se[ix] = sqrt(p * (1.0 - p) / N) / dxb;
    }
}
