/* The executor of the nonlinear split step (gearpi/nd_split.h): the planned passes
 * (split.c) one after the other inside one parallel region, each over blocks of fibers
 * (the block helpers of pass.c: gather, prefilter, evaluation, write-back), with the
 * kernels and the threads' buffers made once by the planner. A map's offset per fiber is
 * its constant, its linear terms in the fiber's coordinates and its kick terms read from
 * the phase's tables. A fiber's arithmetic does not depend on its block or thread: the
 * bits do not depend on the thread count. One thread runs without a parallel region. */
#include <math.h>
#include <omp.h>
#include <string.h>
#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include "gearpi/nd_split.h"
#include "nd/pass_impl.h"
#include "nd/split_impl.h"

#define LANES GP_ND_LANES
#define PAD GP_ND_PAD

/* The quintic prefilter: pass.c's (its running values in registers where AVX-512 is
 * there, the same recursions and roundings as the plain loops). */
static void prefilter(double *c, long np) { gp_nd_prefilter(c, np); }

/* The offset off of pass ps for the fiber at flat index base (axis units). */
static double fiber_offset(const gp_nd_grid *g, const split_pass *ps, const split_slot *slots,
                           const gp_nd_split_phase *ph, long base) {
    long idx[GP_ND_MAX_DIM];
    unsigned used = ps->reads;
    for (int a = 0; a < g->d; a++)
        idx[a] = used >> a & 1u ? (base / g->stride[a]) % g->n[a] : 0;
    double off = ps->beta0;
    for (int a = 0; a < g->d; a++)
        if (ps->coef[a] != 0.0)
            off += ps->coef[a] * gp_nd_coord(g, a, idx[a]);
    for (int t = 0; t < ps->nk; t++) {
        const split_slot *sl = &slots[ps->slot[t]];
        long k = 0;
        for (int a = 0; a < g->d; a++)
            k += idx[a] * sl->tstride[a];
        off += ps->kw[t] * ph->table[ps->slot[t]][k];
    }
    return off;
}

static void map_block(const gp_nd_split *s, const split_pass *ps, const gp_nd_split_phase *ph,
                      const gp_nd_fibers *f, double *p, long blk, double *buf, double *tr,
                      double *out) {
    const gp_nd_grid *g = &s->grid;
    long n = f->n, np = n + 2 * PAD, base[LANES];
    double beta[LANES], sum_in[LANES];
    double h = g->h[ps->axis], lo = g->lo[ps->axis], alpha = ps->alpha;
    int nb;
    /* the block into buf[(j + PAD) LANES + b], unscaled (the prefilter's gain goes into the
     * evaluation's), zeros in the pads and the unused lanes */
    if (f->rows) {
        long k0 = blk * LANES;
        nb = (int)(f->count - k0 < LANES ? f->count - k0 : LANES);
        for (int b = 0; b < nb; b++)
            base[b] = (k0 + b) * n;
        memset(buf, 0, sizeof(double) * (size_t)(PAD * LANES));
        memset(buf + (PAD + n) * LANES, 0, sizeof(double) * (size_t)(PAD * LANES));
        if (nb < LANES)
            for (long j = 0; j < n; j++)
                memset(buf + (j + PAD) * LANES + nb, 0, sizeof(double) * (size_t)(LANES - nb));
        gp_nd_transpose(p + base[0], n, buf + PAD * LANES, LANES, nb, n);
    } else
        nb = gp_nd_gather(f, p, blk, PAD, 1.0, buf, base);
    for (int b = 0; b < nb; b++)
        beta[b] = (alpha * lo + fiber_offset(g, ps, s->slot, ph, base[b]) - lo) / h;
    int keep_sum = alpha != 1.0;
    if (keep_sum) {
        for (int b = 0; b < LANES; b++)
            sum_in[b] = 0.0;
        for (long j = 0; j < n; j++) {
            const double *r = buf + (j + PAD) * LANES;
#pragma omp simd
            for (int b = 0; b < LANES; b++)
                sum_in[b] += r[b];
        }
    }
    prefilter(buf, np);
    gp_nd_transpose(buf, LANES, tr, np, np, nb);
    const double gain = ps->gain * GP_ND_PREFILTER_GAIN;
    for (int b = 0; b < nb; b++) {
        double *o = out + b * n;
        gp_nd_eval_lane(tr + b * np, n, alpha, beta[b], gain, o);
        double u0 = beta[b], u1 = alpha * (double)(n - 1) + beta[b];
        if (keep_sum && fmin(u0, u1) <= 0.0 && fmax(u0, u1) >= (double)(n - 1)) {
            /* no mass leaves: the node sum is set back to the input's (pass.c) */
            double sm = 0.0, sa = 0.0;
            for (long j = 0; j < n; j++)
                sm += o[j], sa += fabs(o[j]);
            double r = gp_nd_sum_factor(sum_in[b], sm, sa);
            if (r != 1.0)
                for (long j = 0; j < n; j++)
                    o[j] *= r;
        }
    }
    if (f->rows)
        memcpy(p + base[0], out, sizeof(double) * (size_t)(nb * n));
    else
        gp_nd_transpose(out, n, p + base[0], f->stride, nb, n);
}

/* out[j][b] = sum_m G(m) c[j - m][b], |m| <= K: four outputs per sweep over the source
 * rows they share (each row loaded once for four outputs), G continued by zeros (Gz). */
static void convolve(const double *c, int pad, const double *Gz, int K, long n, double *out) {
    long j = 0;
#if defined(__AVX512F__) && GP_ND_LANES == 32
    for (; j + 4 <= n; j += 4) {
        __m512d a[4][4];
        for (int q = 0; q < 4; q++)
            for (int v = 0; v < 4; v++)
                a[q][v] = _mm512_setzero_pd();
        /* source row r = j + 3 - m' for m' = -K .. K + 3 feeds output j + q with G(q - 3 + m') */
        for (int r = -K; r <= K + 3; r++) {
            const double *row = c + (j + 3 - r + pad) * LANES;
            __m512d y0 = _mm512_load_pd(row), y1 = _mm512_load_pd(row + 8);
            __m512d y2 = _mm512_load_pd(row + 16), y3 = _mm512_load_pd(row + 24);
            for (int q = 0; q < 4; q++) {
                __m512d g = _mm512_set1_pd(Gz[q - 3 + r + K + 3]);
                a[q][0] = _mm512_fmadd_pd(g, y0, a[q][0]);
                a[q][1] = _mm512_fmadd_pd(g, y1, a[q][1]);
                a[q][2] = _mm512_fmadd_pd(g, y2, a[q][2]);
                a[q][3] = _mm512_fmadd_pd(g, y3, a[q][3]);
            }
        }
        for (int q = 0; q < 4; q++)
            for (int v = 0; v < 4; v++)
                _mm512_store_pd(out + (j + q) * LANES + 8 * v, a[q][v]);
    }
#endif
    for (; j < n; j++) {
        double acc[LANES];
#pragma omp simd
        for (int b = 0; b < LANES; b++)
            acc[b] = 0.0;
        for (int m = -K; m <= K; m++) {
            const double gm = Gz[m + K + 3], *cm = c + (j - m + pad) * LANES;
#pragma omp simd
            for (int b = 0; b < LANES; b++)
                acc[b] += gm * cm[b];
        }
        double *o = out + j * LANES;
#pragma omp simd
        for (int b = 0; b < LANES; b++)
            o[b] = acc[b];
    }
}

static void gauss_block(const split_pass *ps, const gp_nd_fibers *f, double *p, long blk,
                        double *buf, double *out) {
    long n = f->n, base[LANES];
    int K = ps->K, pad = K > PAD ? K : PAD;
    long np = n + 2 * pad;
    int nb;
    if (f->rows) {
        long k0 = blk * LANES;
        nb = (int)(f->count - k0 < LANES ? f->count - k0 : LANES);
        for (int b = 0; b < nb; b++)
            base[b] = (k0 + b) * n;
        memset(buf, 0, sizeof(double) * (size_t)(pad * LANES));
        memset(buf + (pad + n) * LANES, 0, sizeof(double) * (size_t)(pad * LANES));
        if (nb < LANES)
            for (long j = 0; j < n; j++)
                memset(buf + (j + pad) * LANES + nb, 0, sizeof(double) * (size_t)(LANES - nb));
        gp_nd_transpose(p + base[0], n, buf + pad * LANES, LANES, nb, n);
    } else
        nb = gp_nd_gather(f, p, blk, pad, 1.0, buf, base);
    prefilter(buf, np);
    convolve(buf, pad, ps->G, K, n, out);
    if (f->rows)
        gp_nd_transpose(out, LANES, p + base[0], n, n, nb);
    else
        gp_nd_scatter(f, p, base, nb, out, 1);
}

gp_status gp_nd_split_step(const gp_nd_split *s, const gp_nd_split_phase *ph, double *p,
                           gp_error *err) {
    if (!s || !p || (s->n_slot > 0 && (!ph || ph->n_slot != s->n_slot)))
        return gp_error_set(err, GP_ERR_INVALID, "nd split: no plan, density or phase");
    gp_nd_fibers fib[7 * GP_ND_MAX_DIM + 1];
    for (int k = 0; k < s->n_pass; k++)
        fib[k] = gp_nd_fibers_of(&s->grid, s->pass[k].axis);
    const long chunk = s->np_max * LANES;
    const int nt = s->threads;
#pragma omp parallel num_threads(nt) if (nt > 1)
    {
        double *buf = s->buf[omp_get_thread_num()];
        double *tr = buf + chunk, *out = buf + 2 * chunk;
        for (int k = 0; k < s->n_pass; k++) {
            const split_pass *ps = &s->pass[k];
            const gp_nd_fibers *f = &fib[k];
#pragma omp for schedule(static)
            for (long blk = 0; blk < f->blocks; blk++) {
                if (ps->kind == SPLIT_GAUSS)
                    gauss_block(ps, f, p, blk, buf, out);
                else
                    map_block(s, ps, ph, f, p, blk, buf, tr, out);
            }
        }
    }
    return GP_OK;
}
