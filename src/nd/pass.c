/* One-dimensional passes of the d-dimensional engine (gearpi/nd.h, docs/NDIM.md).
 *
 * A pass along axis a visits every fiber (grid line along a) once. Fibers are taken in
 * blocks of LANES neighbours: for a > 0 the block is LANES consecutive fibers of the
 * same outer index, whose element j is LANES contiguous doubles in memory (one 128-byte
 * load per j, never a strided element-by-element read); for a = 0 the block is LANES
 * rows, each contiguous. The block is gathered into a buffer laid out [j][lane] with
 * `pad` zeros at both ends, prefiltered there (the recursions run along j, the
 * arithmetic across the lanes: SIMD), then
 *   - map pass: transposed to [lane][j] and evaluated per lane with the fiber's six
 *     weights (constant along the fiber for a shift: a 6-tap FIR vectorised along j);
 *   - Gaussian pass: convolved in place of [j][lane] with one kernel for all fibers.
 * The result is written back in place. A fiber's arithmetic does not depend on its
 * block, its lane or the thread, so the bits do not depend on the thread count.
 *
 * Boundary: the data are continued by zeros outside the box, and the coefficients are
 * those of the interpolant on the whole line (the prefilter's initial values for
 * zero-continued data are exact: causal c+[0] = x[0], anticausal c[N-1] = z/(z^2-1)
 * c+[N-1]) over the box and `pad` nodes beyond; coefficients farther out (|z1|^pad of
 * the edge values and smaller) are dropped. */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/nd.h"
#include "nd/pass_impl.h"
#include "nd/quintic.h"

#if defined(__AVX512F__) && GP_ND_LANES == 32
#define PASS_AVX512 1
#include <immintrin.h>
#else
#define PASS_AVX512 0
#endif

#define LANES GP_ND_LANES
#define PAD GP_ND_PAD

/* Blocks of a pass along one axis: the fibers struct of pass_impl.h. */
typedef gp_nd_fibers fibers;

static fibers fibers_of(const gp_nd_grid *g, int axis) {
    fibers f;
    f.n = g->n[axis];
    f.stride = g->stride[axis];
    f.inner = f.stride;
    f.count = g->size / f.n;
    f.rows = f.stride == 1;
    if (f.rows) {
        f.chunks = 0;
        f.blocks = (f.count + LANES - 1) / LANES;
    } else {
        f.chunks = (f.inner + LANES - 1) / LANES;
        f.blocks = (f.count / f.inner) * f.chunks;
    }
    return f;
}

static int threads_of(int threads) { return threads > 0 ? threads : omp_get_max_threads(); }

/* dst[c ds + r] = src[r ss + c] for r < rows, c < cols (an exact copy): 8 x 8 tiles in
 * registers where AVX-512 is there, 8 x 8 blocks of plain loops otherwise. */
static void transpose(const double *src, long ss, double *dst, long ds, long rows, long cols) {
    long r0 = 0;
#if PASS_AVX512
    const __m512i ia = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0);
    const __m512i ib = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
    const __m512i ic = _mm512_set_epi64(11, 10, 9, 8, 3, 2, 1, 0);
    const __m512i id = _mm512_set_epi64(15, 14, 13, 12, 7, 6, 5, 4);
    const long c8 = cols / 8 * 8;
    for (; r0 + 8 <= rows; r0 += 8) {
        for (long c0 = 0; c0 < c8; c0 += 8) {
            const double *s = src + r0 * ss + c0;
            double *d = dst + c0 * ds + r0;
            __m512d x0 = _mm512_loadu_pd(s), x1 = _mm512_loadu_pd(s + ss);
            __m512d x2 = _mm512_loadu_pd(s + 2 * ss), x3 = _mm512_loadu_pd(s + 3 * ss);
            __m512d x4 = _mm512_loadu_pd(s + 4 * ss), x5 = _mm512_loadu_pd(s + 5 * ss);
            __m512d x6 = _mm512_loadu_pd(s + 6 * ss), x7 = _mm512_loadu_pd(s + 7 * ss);
            __m512d t0 = _mm512_unpacklo_pd(x0, x1), t1 = _mm512_unpackhi_pd(x0, x1);
            __m512d t2 = _mm512_unpacklo_pd(x2, x3), t3 = _mm512_unpackhi_pd(x2, x3);
            __m512d t4 = _mm512_unpacklo_pd(x4, x5), t5 = _mm512_unpackhi_pd(x4, x5);
            __m512d t6 = _mm512_unpacklo_pd(x6, x7), t7 = _mm512_unpackhi_pd(x6, x7);
            __m512d u0 = _mm512_permutex2var_pd(t0, ia, t2);
            __m512d u2 = _mm512_permutex2var_pd(t0, ib, t2);
            __m512d u1 = _mm512_permutex2var_pd(t1, ia, t3);
            __m512d u3 = _mm512_permutex2var_pd(t1, ib, t3);
            __m512d u4 = _mm512_permutex2var_pd(t4, ia, t6);
            __m512d u6 = _mm512_permutex2var_pd(t4, ib, t6);
            __m512d u5 = _mm512_permutex2var_pd(t5, ia, t7);
            __m512d u7 = _mm512_permutex2var_pd(t5, ib, t7);
            _mm512_storeu_pd(d, _mm512_permutex2var_pd(u0, ic, u4));
            _mm512_storeu_pd(d + ds, _mm512_permutex2var_pd(u1, ic, u5));
            _mm512_storeu_pd(d + 2 * ds, _mm512_permutex2var_pd(u2, ic, u6));
            _mm512_storeu_pd(d + 3 * ds, _mm512_permutex2var_pd(u3, ic, u7));
            _mm512_storeu_pd(d + 4 * ds, _mm512_permutex2var_pd(u0, id, u4));
            _mm512_storeu_pd(d + 5 * ds, _mm512_permutex2var_pd(u1, id, u5));
            _mm512_storeu_pd(d + 6 * ds, _mm512_permutex2var_pd(u2, id, u6));
            _mm512_storeu_pd(d + 7 * ds, _mm512_permutex2var_pd(u3, id, u7));
        }
        for (long r = r0; r < r0 + 8; r++)
            for (long c = c8; c < cols; c++)
                dst[c * ds + r] = src[r * ss + c];
    }
#else
    for (; r0 + 8 <= rows; r0 += 8)
        for (long c0 = 0; c0 < cols; c0 += 8) {
            long c1 = c0 + 8 < cols ? c0 + 8 : cols;
            for (long c = c0; c < c1; c++)
                for (long r = r0; r < r0 + 8; r++)
                    dst[c * ds + r] = src[r * ss + c];
        }
#endif
    for (long r = r0; r < rows; r++)
        for (long c = 0; c < cols; c++)
            dst[c * ds + r] = src[r * ss + c];
}

/* Gather block `blk` into buf[(j + pad) * LANES + b], times `scale`, zeros in the pads
 * and the unused lanes; base[] receives the lanes' bases, the return value the lanes in
 * use. Rows (axis 0) are transposed in tiles; the other axes copy LANES contiguous
 * doubles per j. */
static int gather(const fibers *f, const double *p, long blk, int pad, double scale,
                  double *buf, long *base) {
    long n = f->n, s = f->stride;
    int nb;
    {
        double *tail = buf + (pad + n) * LANES;
        const long m = (long)pad * LANES;
#pragma omp simd
        for (long i = 0; i < m; i++)
            buf[i] = 0.0;
#pragma omp simd
        for (long i = 0; i < m; i++)
            tail[i] = 0.0;
    }
    if (f->rows) {
        long k0 = blk * LANES;
        nb = (int)(f->count - k0 < LANES ? f->count - k0 : LANES);
        for (int b = 0; b < nb; b++)
            base[b] = (k0 + b) * n;
        double *dst = buf + pad * LANES;
        if (nb < LANES)
            for (long j = 0; j < n; j++)
                for (int b = nb; b < LANES; b++)
                    dst[j * LANES + b] = 0.0;
        transpose(p + k0 * n, n, dst, LANES, nb, n);
        if (scale != 1.0) {
            const long m = n * LANES;
#pragma omp simd
            for (long i = 0; i < m; i++)
                dst[i] = scale * dst[i];
        }
        return nb;
    }
    long o = blk / f->chunks, c = blk % f->chunks;
    long base0 = o * n * f->inner + c * LANES;
    nb = (int)(f->inner - c * LANES < LANES ? f->inner - c * LANES : LANES);
    for (int b = 0; b < nb; b++)
        base[b] = base0 + b;
#if defined(__GNUC__)
    /* the next block's rows, one line in eight doubles, while this one is worked on: the
     * rows of a strided axis lie in different pages, where the hardware does not look
     * ahead */
    if (blk + 1 < f->blocks) {
        long o1 = (blk + 1) / f->chunks, c1 = (blk + 1) % f->chunks;
        const double *nx = p + o1 * n * f->inner + c1 * LANES;
        for (long j = 0; j < n; j++)
            for (int q = 0; q < LANES; q += 8)
                __builtin_prefetch(nx + j * s + q, 0, 2);
    }
#endif
    if (nb == LANES) {
        for (long j = 0; j < n; j++) {
            const double *src = p + base0 + j * s;
            double *dst = buf + (j + pad) * LANES;
#pragma omp simd
            for (int b = 0; b < LANES; b++)
                dst[b] = scale * src[b];
        }
    } else {
        for (long j = 0; j < n; j++) {
            const double *src = p + base0 + j * s;
            double *dst = buf + (j + pad) * LANES;
            for (int b = 0; b < nb; b++)
                dst[b] = scale * src[b];
            for (int b = nb; b < LANES; b++)
                dst[b] = 0.0;
        }
    }
    return nb;
}

/* lambda of the quintic prefilter: prod over the poles of (1 - z)(1 - 1/z) */
#define PREFILTER_GAIN                                                                     \
    ((1.0 - GP_ND_Z1) * (1.0 - 1.0 / GP_ND_Z1) * (1.0 - GP_ND_Z2) * (1.0 - 1.0 / GP_ND_Z2))

/* Quintic interpolation coefficients of np points per lane, in place on c[k][lane]; the
 * data were multiplied by PREFILTER_GAIN when gathered. The recursions are written with
 * fma so that each step's dependency chain is one operation:
 *   causal c[k] = fma(z, c[k-1], c[k]), c[np-1] *= z/(z^2 - 1),
 *   anticausal c[k] = fma(z, c[k+1], -z c[k]).
 * With AVX-512 the running values stay in registers from one node to the next (the same
 * operations, the same roundings). */
static void prefilter(double *c, long np) {
    const double z[2] = {GP_ND_Z1, GP_ND_Z2};
#if PASS_AVX512
    for (int q = 0; q < 2; q++) {
        const __m512d vz = _mm512_set1_pd(z[q]), vn = _mm512_set1_pd(-z[q]);
        const __m512d ve = _mm512_set1_pd(z[q] / (z[q] * z[q] - 1.0));
        __m512d x0 = _mm512_load_pd(c), x1 = _mm512_load_pd(c + 8);
        __m512d x2 = _mm512_load_pd(c + 16), x3 = _mm512_load_pd(c + 24);
        for (long k = 1; k < np; k++) {
            double *ck = c + k * LANES;
            x0 = _mm512_fmadd_pd(vz, x0, _mm512_load_pd(ck));
            x1 = _mm512_fmadd_pd(vz, x1, _mm512_load_pd(ck + 8));
            x2 = _mm512_fmadd_pd(vz, x2, _mm512_load_pd(ck + 16));
            x3 = _mm512_fmadd_pd(vz, x3, _mm512_load_pd(ck + 24));
            _mm512_store_pd(ck, x0);
            _mm512_store_pd(ck + 8, x1);
            _mm512_store_pd(ck + 16, x2);
            _mm512_store_pd(ck + 24, x3);
        }
        double *cl = c + (np - 1) * LANES;
        x0 = _mm512_mul_pd(x0, ve), x1 = _mm512_mul_pd(x1, ve);
        x2 = _mm512_mul_pd(x2, ve), x3 = _mm512_mul_pd(x3, ve);
        _mm512_store_pd(cl, x0);
        _mm512_store_pd(cl + 8, x1);
        _mm512_store_pd(cl + 16, x2);
        _mm512_store_pd(cl + 24, x3);
        for (long k = np - 2; k >= 0; k--) {
            double *ck = c + k * LANES;
            x0 = _mm512_fmadd_pd(vz, x0, _mm512_mul_pd(vn, _mm512_load_pd(ck)));
            x1 = _mm512_fmadd_pd(vz, x1, _mm512_mul_pd(vn, _mm512_load_pd(ck + 8)));
            x2 = _mm512_fmadd_pd(vz, x2, _mm512_mul_pd(vn, _mm512_load_pd(ck + 16)));
            x3 = _mm512_fmadd_pd(vz, x3, _mm512_mul_pd(vn, _mm512_load_pd(ck + 24)));
            _mm512_store_pd(ck, x0);
            _mm512_store_pd(ck + 8, x1);
            _mm512_store_pd(ck + 16, x2);
            _mm512_store_pd(ck + 24, x3);
        }
    }
#else
    for (int q = 0; q < 2; q++) {
        const double zq = z[q], end = zq / (zq * zq - 1.0);
        for (long k = 1; k < np; k++) {
            double *ck = c + k * LANES;
            const double *cp = ck - LANES;
#pragma omp simd
            for (int b = 0; b < LANES; b++)
                ck[b] = fma(zq, cp[b], ck[b]);
        }
        double *cl = c + (np - 1) * LANES;
#pragma omp simd
        for (int b = 0; b < LANES; b++)
            cl[b] *= end;
        for (long k = np - 2; k >= 0; k--) {
            double *ck = c + k * LANES;
            const double *cn = ck + LANES;
#pragma omp simd
            for (int b = 0; b < LANES; b++)
                ck[b] = fma(zq, cn[b], -zq * ck[b]);
        }
    }
#endif
}

/* Write out[j][lane] (jb = 1) or out[lane][j] (jb = 0) back to the block's fibers. */
static void scatter(const fibers *f, double *p, const long *base, int nb, const double *out,
                    int jb) {
    long n = f->n, s = f->stride;
    if (f->rows) {
        if (jb)
            transpose(out, LANES, p + base[0], n, n, nb);
        else
            memcpy(p + base[0], out, sizeof(double) * (size_t)(nb * n));
        return;
    }
    if (!jb) {
        transpose(out, n, p + base[0], s, nb, n);
        return;
    }
    for (long j = 0; j < n; j++) {
        double *dst = p + base[0] + j * s;
        const double *src = out + j * LANES;
        if (nb == LANES) {
#pragma omp simd
            for (int b = 0; b < LANES; b++)
                dst[b] = src[b];
        } else {
            for (int b = 0; b < nb; b++)
                dst[b] = src[b];
        }
    }
}

/* The grid indices of the fiber at flat base index `base` (idx[axis] = 0). */
static void fiber_index(const gp_nd_grid *g, int axis, long base, long *idx) {
    for (int a = 0; a < g->d; a++)
        idx[a] = a == axis ? 0 : (base / g->stride[a]) % g->n[a];
}

/* The next fiber's indices in the order of the flat base index (the fibers of a block
 * are consecutive in that order): an odometer over the axes other than `axis`. */
static void fiber_next(const gp_nd_grid *g, int axis, long *idx) {
    for (int a = 0; a < g->d; a++) {
        if (a == axis)
            continue;
        if (++idx[a] < g->n[a])
            return;
        idx[a] = 0;
    }
}

/* Coordinates of the fiber of indices idx (z[axis] = 0; z beyond d was zeroed by the
 * caller). */
static void fiber_coords(const gp_nd_grid *g, int axis, const long *idx, double *z) {
    for (int a = 0; a < g->d; a++)
        z[a] = a == axis ? 0.0 : gp_nd_coord(g, a, idx[a]);
}

/* One evaluation with taps partly outside the kept coefficients [0, np). */
static double eval_checked(const double *c, long np, long q, const double *w) {
    double sum = 0.0;
    for (int t = 0; t < 6; t++)
        if (q + t >= 0 && q + t < np)
            sum += w[t] * c[q + t];
    return sum;
}

/* Evaluate one lane: out[j] = gain P(alpha j + beta), indices in node units, c the
 * lane's np = n + 2 PAD coefficients (coefficient k of the fiber at c[k + PAD]). */
static void eval_lane(const double *c, long n, double alpha, double beta, double gain,
                      double *out) {
    long np = n + 2 * PAD;
    if (alpha == 1.0) {
        double fl = floor(beta), w[6];
        if (!(fabs(fl) < (double)(4 * n))) { /* departures all far outside */
            memset(out, 0, sizeof(double) * (size_t)n);
            return;
        }
        long i0 = (long)fl;
        gp_nd_weights5(beta - fl, w);
        for (int t = 0; t < 6; t++)
            w[t] *= gain;
        /* node j reads c[q .. q + 5], q = j + i0 - 2 + PAD */
        long jlo = 2 - PAD - i0, jhi = np - 6 - i0 + 2 - PAD;
        if (jlo < 0)
            jlo = 0;
        if (jhi > n - 1)
            jhi = n - 1;
        if (jlo > jhi) {
            jlo = n;
            jhi = n - 1;
        }
        for (long j = 0; j < jlo && j < n; j++)
            out[j] = eval_checked(c, np, j + i0 - 2 + PAD, w);
        const long q0 = i0 - 2 + PAD;
        const double w0 = w[0], w1 = w[1], w2 = w[2], w3 = w[3], w4 = w[4], w5 = w[5];
#pragma omp simd
        for (long j = jlo; j <= jhi; j++) {
            const long q = q0 + j;
            out[j] = w0 * c[q] + w1 * c[q + 1] + w2 * c[q + 2] + w3 * c[q + 3] + w4 * c[q + 4] +
                     w5 * c[q + 5];
        }
        for (long j = jhi + 1 > jlo ? jhi + 1 : jlo; j < n; j++)
            out[j] = eval_checked(c, np, j + i0 - 2 + PAD, w);
        return;
    }
    /* a general map: node j departs from u = alpha j + beta = (j + m_j) + t_j with
     * m_j = floor((alpha - 1) j + beta) (t_j within rounding of [0, 1): the polynomial
     * pieces continue smoothly). m_j is constant on runs of about 1 / |alpha - 1| nodes;
     * on a run the taps are contiguous and the weights are computed in SIMD. Runs whose
     * taps leave the kept coefficients go node by node. */
    const double lim = (double)(4 * n);
    long j = 0;
    while (j < n) {
        double e0 = (alpha - 1.0) * (double)j + beta;
        e0 = e0 < -lim ? -lim : (e0 > lim ? lim : e0);
        long m = (long)floor(e0), j1;
        /* the run ends where (alpha - 1) j + beta leaves [m, m + 1) */
        double da = alpha - 1.0;
        double jc = da > 0.0 ? ceil(((double)(m + 1) - beta) / da)
                             : floor(((double)m - beta) / da) + 1.0;
        j1 = jc > (double)n ? n : (long)jc;
        if (j1 <= j)
            j1 = j + 1;
        long q0 = m - 2 + PAD; /* node j reads c[q0 + j .. q0 + j + 5] */
        if (q0 + j >= 0 && q0 + j1 - 1 <= np - 6) {
            const double *cq = c + q0;
            const double k120 = gain / 120.0;
#pragma omp simd
            for (long i = j; i < j1; i++) {
                double t = alpha * (double)i + beta - (double)(i + m), r = 1.0 - t;
                double t2 = t * t, r2 = r * r;
                double w0 = r2 * r2 * r;
                double w1 = 26.0 + t * (-50.0 + t * (20.0 + t * (20.0 + t * (-20.0 + t * 5.0))));
                double w2 = 66.0 + t2 * (-60.0 + t2 * (30.0 - t * 10.0));
                double w3 = 66.0 + r2 * (-60.0 + r2 * (30.0 - r * 10.0));
                double w4 = 26.0 + r * (-50.0 + r * (20.0 + r * (20.0 + r * (-20.0 + r * 5.0))));
                double w5 = t2 * t2 * t;
                out[i] = k120 * (w0 * cq[i] + w1 * cq[i + 1] + w2 * cq[i + 2] + w3 * cq[i + 3] +
                                 w4 * cq[i + 4] + w5 * cq[i + 5]);
            }
        } else {
            for (long i = j; i < j1; i++) {
                double t = alpha * (double)i + beta - (double)(i + m), w[6];
                gp_nd_weights5(t, w);
                out[i] = gain * eval_checked(c, np, q0 + i, w);
            }
        }
        j = j1;
    }
}

/* eval_checked on lane data of stride `ld` (c[k ld] is coefficient k): the same sum. */
static double eval_checked_strided(const double *c, long ld, long np, long q, const double *w) {
    double sum = 0.0;
    for (int t = 0; t < 6; t++)
        if (q + t >= 0 && q + t < np)
            sum += w[t] * c[(q + t) * ld];
    return sum;
}

/* The shift (alpha = 1) of every lane b < nb evaluated on the block's own layout:
 * out[j][b] = gain P(j + beta[b]) from the coefficients c[k][lane] (np = n + 2 PAD rows),
 * with no transpose. The lanes of a group of 8 whose departures share their integer part
 * are evaluated together, each node with the products and sums of eval_lane in the same
 * order (so the same bits); the nodes whose taps leave the kept coefficients go through
 * the same checked sum. */
static void eval_shift_block(const double *c, long n, const double *beta, int nb, double gain,
                             double *out) {
    const long np = n + 2 * PAD;
    double W[6][LANES], wl[LANES][6];
    long i0[LANES];
    int far[LANES];
    for (int b = 0; b < nb; b++) {
        double fl = floor(beta[b]), w[6];
        far[b] = !(fabs(fl) < (double)(4 * n)); /* departures all far outside */
        i0[b] = 0;
        for (int t = 0; t < 6; t++)
            W[t][b] = 0.0;
        if (far[b])
            continue;
        i0[b] = (long)fl;
        gp_nd_weights5(beta[b] - fl, w);
        for (int t = 0; t < 6; t++) {
            wl[b][t] = w[t] * gain;
            W[t][b] = wl[b][t];
        }
    }
    for (int b = nb; b < LANES; b++)
        for (int t = 0; t < 6; t++)
            W[t][b] = 0.0;
    for (int g0 = 0; g0 < nb; g0 += 8) {
        const int ge = nb - g0 < 8 ? nb - g0 : 8;
        unsigned done = 0;
        for (int k = 0; k < ge; k++) {
            const int b = g0 + k;
            if (done >> k & 1u)
                continue;
            if (far[b]) {
                for (long j = 0; j < n; j++)
                    out[j * LANES + b] = 0.0;
                done |= 1u << k;
                continue;
            }
            const long m = i0[b];
            unsigned mask = 0;
            for (int k2 = k; k2 < ge; k2++)
                if (!(done >> k2 & 1u) && !far[g0 + k2] && i0[g0 + k2] == m)
                    mask |= 1u << k2;
            done |= mask;
            /* node j reads c[q .. q + 5], q = j + m - 2 + PAD (eval_lane's ranges) */
            long jlo = 2 - PAD - m, jhi = np - 6 - m + 2 - PAD;
            if (jlo < 0)
                jlo = 0;
            if (jhi > n - 1)
                jhi = n - 1;
            if (jlo > jhi) {
                jlo = n;
                jhi = n - 1;
            }
            for (int k2 = 0; k2 < ge; k2++) {
                if (!(mask >> k2 & 1u))
                    continue;
                const int b2 = g0 + k2;
                for (long j = 0; j < jlo && j < n; j++)
                    out[j * LANES + b2] =
                        eval_checked_strided(c + b2, LANES, np, j + m - 2 + PAD, wl[b2]);
                for (long j = jhi + 1 > jlo ? jhi + 1 : jlo; j < n; j++)
                    out[j * LANES + b2] =
                        eval_checked_strided(c + b2, LANES, np, j + m - 2 + PAD, wl[b2]);
            }
            const long q0 = m - 2 + PAD;
            const double *w0 = W[0] + g0, *w1 = W[1] + g0, *w2 = W[2] + g0, *w3 = W[3] + g0;
            const double *w4 = W[4] + g0, *w5 = W[5] + g0;
            if (mask == 0xffu) {
                for (long j = jlo; j <= jhi; j++) {
                    const double *r = c + (q0 + j) * LANES + g0;
                    double *o = out + j * LANES + g0;
#pragma omp simd
                    for (int v = 0; v < 8; v++)
                        o[v] = w0[v] * r[v] + w1[v] * r[v + LANES] + w2[v] * r[v + 2 * LANES] +
                               w3[v] * r[v + 3 * LANES] + w4[v] * r[v + 4 * LANES] +
                               w5[v] * r[v + 5 * LANES];
                }
            } else {
                /* every lane of the group computed (its rows are inside the buffer), the
                 * lanes of this integer part kept */
                long sel[8];
                for (int v = 0; v < 8; v++)
                    sel[v] = v < ge && (mask >> v & 1u);
                for (long j = jlo; j <= jhi; j++) {
                    const double *r = c + (q0 + j) * LANES + g0;
                    double *o = out + j * LANES + g0;
#pragma omp simd
                    for (int v = 0; v < 8; v++) {
                        double s = w0[v] * r[v] + w1[v] * r[v + LANES] + w2[v] * r[v + 2 * LANES] +
                                   w3[v] * r[v + 3 * LANES] + w4[v] * r[v + 4 * LANES] +
                                   w5[v] * r[v + 5 * LANES];
                        o[v] = sel[v] ? s : o[v];
                    }
                }
            }
        }
    }
}

/* An affine map (alpha != 1) whose departure offset beta is the same for every lane (an
 * offset that does not read the lanes' coordinates), evaluated on the block's own layout:
 * out[j][b] = gain P(alpha j + beta) from c[k][lane]. eval_lane's runs and weights, made
 * once for the block, each node's sum in eval_lane's order (the same bits). */
static void eval_affine_block(const double *c, long n, double alpha, double beta, double gain,
                              double *out) {
    const long np = n + 2 * PAD;
    const double lim = (double)(4 * n);
    long j = 0;
    while (j < n) {
        double e0 = (alpha - 1.0) * (double)j + beta;
        e0 = e0 < -lim ? -lim : (e0 > lim ? lim : e0);
        long m = (long)floor(e0), j1;
        double da = alpha - 1.0;
        double jc = da > 0.0 ? ceil(((double)(m + 1) - beta) / da)
                             : floor(((double)m - beta) / da) + 1.0;
        j1 = jc > (double)n ? n : (long)jc;
        if (j1 <= j)
            j1 = j + 1;
        long q0 = m - 2 + PAD;
        if (q0 + j >= 0 && q0 + j1 - 1 <= np - 6) {
            const double k120 = gain / 120.0;
            for (long i = j; i < j1; i++) {
                double t = alpha * (double)i + beta - (double)(i + m), r = 1.0 - t;
                double t2 = t * t, r2 = r * r;
                double w0 = r2 * r2 * r;
                double w1 = 26.0 + t * (-50.0 + t * (20.0 + t * (20.0 + t * (-20.0 + t * 5.0))));
                double w2 = 66.0 + t2 * (-60.0 + t2 * (30.0 - t * 10.0));
                double w3 = 66.0 + r2 * (-60.0 + r2 * (30.0 - r * 10.0));
                double w4 = 26.0 + r * (-50.0 + r * (20.0 + r * (20.0 + r * (-20.0 + r * 5.0))));
                double w5 = t2 * t2 * t;
                const double *x = c + (q0 + i) * LANES;
                double *o = out + i * LANES;
#pragma omp simd
                for (int b = 0; b < LANES; b++)
                    o[b] = k120 * (w0 * x[b] + w1 * x[b + LANES] + w2 * x[b + 2 * LANES] +
                                   w3 * x[b + 3 * LANES] + w4 * x[b + 4 * LANES] +
                                   w5 * x[b + 5 * LANES]);
            }
        } else {
            for (long i = j; i < j1; i++) {
                double t = alpha * (double)i + beta - (double)(i + m), w[6];
                gp_nd_weights5(t, w);
                for (int b = 0; b < LANES; b++)
                    out[i * LANES + b] = gain * eval_checked_strided(c + b, LANES, np, q0 + i, w);
            }
        }
        j = j1;
    }
}

/* One thread's buffers of a pass: the gathered block [j][lane] with its padding (buf),
 * its transpose [lane][j] (tr, map pass only; NULL otherwise) and the result (out). */
typedef struct lane_buffers {
    double *buf, *tr, *out;
} lane_buffers;

/* Allocates the calling thread's buffers for fibers of n nodes padded to np; if one is
 * missing, sets the pass's *failed (shared by the threads; the buffers that were
 * allocated are freed by lane_buffers_free all the same). */
static void lane_buffers_alloc(lane_buffers *w, long np, long n, int transposed,
                               int *failed) {
    w->buf = aligned_alloc(64, sizeof(double) * (size_t)(np * LANES));
    w->tr = transposed ? aligned_alloc(64, sizeof(double) * (size_t)(np * LANES)) : NULL;
    w->out = aligned_alloc(64, sizeof(double) * (size_t)(n * LANES));
    if (!w->buf || (transposed && !w->tr) || !w->out) {
#pragma omp atomic write
        *failed = 1;
    }
}

static void lane_buffers_free(lane_buffers *w) {
    free(w->buf);
    free(w->tr);
    free(w->out);
}

/* The status of a pass whose threads set failed when their buffers were missing. */
static gp_status pass_status(int failed, gp_error *err) {
    if (failed)
        return gp_error_set(err, GP_ERR_NOMEM, "nd pass: out of memory for fiber buffers");
    return GP_OK;
}

static gp_status check_axis(const gp_nd_grid *g, const double *p, int axis, gp_error *err) {
    if (!g || !p || axis < 0 || axis >= g->d)
        return gp_error_set(err, GP_ERR_INVALID, "nd pass: no grid or density, or axis %d "
                                                 "outside 0..d-1", axis);
    return GP_OK;
}

/* One block of a map pass: gather, prefilter across the lanes, transpose to [lane][j],
 * evaluate each lane along j (rows: straight into the density), write back. */
static void map_block(const gp_nd_grid *g, const fibers *f, double *p, long blk, int axis,
                      double alpha, double gain, gp_nd_offset_fn offset, void *ctx,
                      int keep_sum, double *buf, double *tr, double *out) {
    const long n = f->n, np = n + 2 * PAD;
    const double h = g->h[axis], lo = g->lo[axis];
    long base[LANES];
    double beta[LANES], sum_in[LANES];
    base[0] = 0;
    int nb = gather(f, p, blk, PAD, PREFILTER_GAIN, buf, base);
    if (offset) {
        long idx[GP_ND_MAX_DIM];
        double z[GP_ND_MAX_DIM];
        for (int a = g->d; a < GP_ND_MAX_DIM; a++)
            z[a] = 0.0;
        fiber_index(g, axis, base[0], idx);
        for (int b = 0; b < nb; b++) {
            if (b > 0)
                fiber_next(g, axis, idx);
            fiber_coords(g, axis, idx, z);
            /* departure alpha z + off in node units: z = lo + j h */
            beta[b] = (alpha * lo + offset(z, ctx) - lo) / h;
        }
    } else
        for (int b = 0; b < nb; b++)
            beta[b] = (alpha * lo + 0.0 - lo) / h;
    if (keep_sum) {
        /* each lane's node sum in the order j = 0, 1, ..., then unscaled */
#pragma omp simd
        for (int b = 0; b < LANES; b++)
            sum_in[b] = 0.0;
        for (long j = 0; j < n; j++) {
            const double *r = buf + (j + PAD) * LANES;
#pragma omp simd
            for (int b = 0; b < LANES; b++)
                sum_in[b] += r[b];
        }
#pragma omp simd
        for (int b = 0; b < LANES; b++)
            sum_in[b] = sum_in[b] / PREFILTER_GAIN;
    }
    prefilter(buf, np);
    if (alpha == 1.0 && !f->rows) {
        eval_shift_block(buf, n, beta, nb, gain, out);
        scatter(f, p, base, nb, out, 1);
        return;
    }
    if (!f->rows) {
        int shared = 1; /* one departure offset for every lane */
        for (int b = 1; b < nb; b++)
            shared &= memcmp(&beta[b], &beta[0], sizeof(double)) == 0;
        if (shared) {
            eval_affine_block(buf, n, alpha, beta[0], gain, out);
            double u0 = beta[0], u1 = alpha * (double)(n - 1) + beta[0];
            if (keep_sum && fmin(u0, u1) <= 0.0 && fmax(u0, u1) >= (double)(n - 1)) {
                double sm[LANES], sa[LANES], r[LANES];
                long ok[LANES];
#pragma omp simd
                for (int b = 0; b < LANES; b++)
                    sm[b] = 0.0, sa[b] = 0.0;
                for (long j = 0; j < n; j++) {
                    const double *o = out + j * LANES;
#pragma omp simd
                    for (int b = 0; b < LANES; b++)
                        sm[b] += o[b], sa[b] += fabs(o[b]);
                }
                for (int b = 0; b < LANES; b++) {
                    r[b] = b < nb ? gp_nd_sum_factor(sum_in[b], sm[b], sa[b]) : 1.0;
                    ok[b] = r[b] != 1.0;
                }
                for (long j = 0; j < n; j++) {
                    double *o = out + j * LANES;
#pragma omp simd
                    for (int b = 0; b < LANES; b++)
                        o[b] = ok[b] ? o[b] * r[b] : o[b];
                }
            }
            scatter(f, p, base, nb, out, 1);
            return;
        }
    }
    transpose(buf, LANES, tr, np, np, nb);
    for (int b = 0; b < nb; b++) {
        double *o = f->rows ? p + base[b] : out + b * n;
        eval_lane(tr + b * np, n, alpha, beta[b], gain, o);
        double u0 = beta[b], u1 = alpha * (double)(n - 1) + beta[b];
        if (keep_sum && fmin(u0, u1) <= 0.0 && fmax(u0, u1) >= (double)(n - 1)) {
            double sm = 0.0, sa = 0.0;
            for (long j = 0; j < n; j++)
                sm += o[j], sa += fabs(o[j]);
            double r = gp_nd_sum_factor(sum_in[b], sm, sa);
            if (r != 1.0)
                for (long j = 0; j < n; j++)
                    o[j] *= r;
        }
    }
    if (!f->rows)
        scatter(f, p, base, nb, out, 0);
}

gp_status gp_nd_pass_map(const gp_nd_grid *g, double *p, int axis, double alpha, double gain,
                         gp_nd_offset_fn offset, void *ctx, int threads, gp_error *err) {
    gp_status st = check_axis(g, p, axis, err);
    if (st != GP_OK)
        return st;
    if (!isfinite(alpha) || alpha == 0.0 || !isfinite(gain))
        return gp_error_set(err, GP_ERR_INVALID, "nd pass: map with alpha %g, gain %g", alpha,
                            gain);
    fibers f = fibers_of(g, axis);
    long n = f.n, np = n + 2 * PAD;
    /* a map with alpha != 1 whose departures from the box's ends cover the whole box keeps
     * the fiber's mass inside: its node sum (a quadrature of the interpolant, off by
     * O(1e-8) per pass at 2-3 cells per sd) is set back to the input's. A shift keeps the
     * node sum by itself (sum of the coefficients). */
    int keep_sum = alpha != 1.0;
    int failed = 0;
#pragma omp parallel num_threads(threads_of(threads))
    {
        lane_buffers w;
        lane_buffers_alloc(&w, np, n, 1, &failed);
#pragma omp barrier
        if (!failed) {
#pragma omp for schedule(static)
            for (long blk = 0; blk < f.blocks; blk++)
                map_block(g, &f, p, blk, axis, alpha, gain, offset, ctx, keep_sum, w.buf, w.tr,
                          w.out);
        }
        lane_buffers_free(&w);
    }
    return pass_status(failed, err);
}

/* The Gaussian convolution of the spline: G(m) = int beta5(m - y) phi(y) dy, sigma in
 * node units, for |m| <= K; composite 8-point Gauss-Legendre over each unit piece of
 * beta5, sub-divided to resolve phi, then normalised to sum 1 (the exact sum). */
static void gauss_kernel(double sigma, int K, double *G) {
    static const double xg[4] = {0.18343464249564980, 0.52553240991632899, 0.79666647741362674,
                                 0.96028985649753623};
    static const double wg[4] = {0.36268378337836198, 0.31370664587788729, 0.22238103445337447,
                                 0.10122853629037626};
    int sub = (int)ceil(2.0 / sigma);
    if (sub < 1)
        sub = 1;
    if (sub > 4000)
        sub = 4000;
    double total = 0.0;
    for (int m = -K; m <= K; m++) {
        double sum = 0.0;
        for (int piece = -3; piece < 3; piece++) { /* x in [piece, piece + 1) */
            int s = 2 - piece;
            for (int k = 0; k < sub; k++) {
                double a = piece + (double)k / sub, half = 0.5 / sub;
                for (int q = 0; q < 8; q++) {
                    double xi = q < 4 ? -xg[3 - q] : xg[q - 4], wq = q < 4 ? wg[3 - q] : wg[q - 4];
                    double x = a + half * (1.0 + xi), w[6], y = (m - x) / sigma;
                    gp_nd_weights5(x - piece, w);
                    sum += half * wq * w[s] * exp(-0.5 * y * y);
                }
            }
        }
        G[m + K] = sum / (sigma * 2.5066282746310002);
        total += G[m + K];
    }
    for (int m = 0; m <= 2 * K; m++)
        G[m] /= total;
}

/* out[j][b] = sum_m G(m) c[j - m][b] for |m| <= K, summed in the order m = -K .. K from
 * 0 (a multiply and an add per term). With AVX-512 four outputs share one sweep over their
 * source rows (each row loaded once for four outputs), each output's terms still added
 * in the order m = -K .. K. */
static void convolve(const double *c, int pad, const double *G, int K, long n, double *out) {
    long j = 0;
#if PASS_AVX512
    for (; j + 4 <= n; j += 4) {
        __m512d a[4][4];
        for (int q = 0; q < 4; q++)
            for (int v = 0; v < 4; v++)
                a[q][v] = _mm512_setzero_pd();
        /* source row j + 3 - r (r = -K .. K + 3) is term m = q - 3 + r of output j + q */
        for (int r = -K; r <= K + 3; r++) {
            const double *row = c + (j + 3 - r + pad) * LANES;
            __m512d y0 = _mm512_load_pd(row), y1 = _mm512_load_pd(row + 8);
            __m512d y2 = _mm512_load_pd(row + 16), y3 = _mm512_load_pd(row + 24);
            for (int q = 0; q < 4; q++) {
                int m = q - 3 + r;
                if (m < -K || m > K)
                    continue;
                __m512d gm = _mm512_set1_pd(G[m + K]);
                a[q][0] = _mm512_add_pd(a[q][0], _mm512_mul_pd(gm, y0));
                a[q][1] = _mm512_add_pd(a[q][1], _mm512_mul_pd(gm, y1));
                a[q][2] = _mm512_add_pd(a[q][2], _mm512_mul_pd(gm, y2));
                a[q][3] = _mm512_add_pd(a[q][3], _mm512_mul_pd(gm, y3));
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
            const double gm = G[m + K], *cm = c + (j - m + pad) * LANES;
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

gp_status gp_nd_pass_gauss(const gp_nd_grid *g, double *p, int axis, double sigma, int threads,
                           gp_error *err) {
    gp_status st = check_axis(g, p, axis, err);
    if (st != GP_OK)
        return st;
    if (!(sigma >= 0.0) || !isfinite(sigma))
        return gp_error_set(err, GP_ERR_INVALID, "nd pass: Gaussian with sigma %g", sigma);
    if (sigma == 0.0)
        return GP_OK;
    double s = sigma / g->h[axis];
    int K = (int)ceil(3.0 + 8.5 * s);
    if (K > 4 * g->n[axis])
        return gp_error_set(err, GP_ERR_INVALID,
                            "nd pass: Gaussian of sd %g is wider than the axis", sigma);
    double *G = malloc(sizeof(double) * (size_t)(2 * K + 1));
    if (!G)
        return gp_error_set(err, GP_ERR_NOMEM, "nd pass: out of memory");
    gauss_kernel(s, K, G);
    fibers f = fibers_of(g, axis);
    long n = f.n;
    int pad = K > PAD ? K : PAD;
    long np = n + 2 * pad;
    int failed = 0;
#pragma omp parallel num_threads(threads_of(threads))
    {
        lane_buffers w;
        lane_buffers_alloc(&w, np, n, 0, &failed);
#pragma omp barrier
        if (!failed) {
            double *buf = w.buf, *out = w.out;
#pragma omp for schedule(static)
            for (long blk = 0; blk < f.blocks; blk++) {
                long base[LANES];
                int nb = gather(&f, p, blk, pad, PREFILTER_GAIN, buf, base);
                prefilter(buf, np);
                convolve(buf, pad, G, K, n, out);
                scatter(&f, p, base, nb, out, 1);
            }
        }
        lane_buffers_free(&w);
    }
    free(G);
    return pass_status(failed, err);
}

/* ---- the block helpers for the planned passes of other files (pass_impl.h) ---- */

gp_nd_fibers gp_nd_fibers_of(const gp_nd_grid *g, int axis) { return fibers_of(g, axis); }

int gp_nd_gather(const gp_nd_fibers *f, const double *p, long blk, int pad, double scale,
                 double *buf, long *base) {
    return gather(f, p, blk, pad, scale, buf, base);
}

void gp_nd_prefilter(double *c, long np) { prefilter(c, np); }

void gp_nd_transpose(const double *src, long ss, double *dst, long ds, long rows, long cols) {
    transpose(src, ss, dst, ds, rows, cols);
}

void gp_nd_scatter(const gp_nd_fibers *f, double *p, const long *base, int nb, const double *out,
                   int jb) {
    scatter(f, p, base, nb, out, jb);
}

void gp_nd_eval_lane(const double *c, long n, double alpha, double beta, double gain,
                     double *out) {
    eval_lane(c, n, alpha, beta, gain, out);
}

void gp_nd_gauss_kernel(double sigma, int K, double *G) { gauss_kernel(sigma, K, G); }
