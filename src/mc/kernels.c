/* The per-step constants and the vectorised Monte Carlo step of many samples at once for
 * steps that meet no event. A step is the deterministic part plus the noise of the
 * simplified order-2.0 weak Taylor scheme for additive noise (see mc.c):
 *   X(t + h) = Phi_h(X(t)) + sigma dW (h/2, 1 - c h/2),   dW = sqrt(h) z,
 * Phi_h exact for the linear pieces (piecewise, rattle: propagator.c) and the classical
 * fourth-order Runge–Kutta step for the smooth model.
 * A piecewise or rattle sample is sent to the event path (events.c) when its step could
 * touch |x| = 1: the cubic Hermite interpolant of x over the step (the curve on which the
 * event path locates crossings) stays within [min(x0, x1) - m, max(x0, x1) + m] with
 * m = (4/27) h (|v0| + |v1|), since the Hermite basis functions of the slopes are bounded
 * by 4/27; a sample whose interval reaches a boundary takes the event path. The AVX-512
 * and the portable code perform the same operations and give the same bits. */
#include "mc/mc_impl.h"

#include <math.h>
#include <string.h>

#if defined(__AVX512F__) && defined(__AVX512DQ__)
#include <immintrin.h>
#define GP_MC_AVX512 1
#endif

void gp_mc_step_prepare(const gp_mc_ctx *c, long k, gp_mc_step *st) {
    const gp_model *m = &c->m;
    const double h = c->h;
    st->k = k;
    st->t = c->t0 + (double)k * h;
    st->split = 0;
    st->t_switch = 0.0;
    st->phase = 0;
    st->breaks = 0;
    for (int i = 0; i < 3; i++)
        st->E[i] = st->Er[i] = 0.0;
    const double om = (m->type == GP_MODEL_RATTLE) ? 1.0 : m->omega;
    st->co = cos(om * st->t);
    st->si = sin(om * st->t);
    if (c->general) { /* MODELS.md §8.4: excited.c */
        gp_mc_excited_prepare(c, st);
        return;
    }
    switch (m->type) {
    case GP_MODEL_SMOOTH:
        for (int i = 0; i < 3; i++) {
            const double co = cos(m->omega * (st->t + 0.5 * h * i));
            st->K[i] = 1.0 + m->eps * co;
            st->A[i] = m->f0 + m->f1 * co - st->K[i] * m->a0;
        }
        break;
    case GP_MODEL_PIECEWISE: {
        double sw[4];
        const int ns = gp_model_switch_times(m, st->t, st->t + h, sw, 4);
        const double tol = 1e-9 * h;
        for (int i = 0; i < ns; i++)
            if (sw[i] > st->t + tol && sw[i] < st->t + h - tol) {
                st->split = 1;
                st->t_switch = sw[i];
            }
        if (st->split) {
            st->kappa = gp_model_stiffness(m, 0.5 * (st->t + st->t_switch));
            st->kappa_after = gp_model_stiffness(m, 0.5 * (st->t_switch + st->t + h));
            break;
        }
        st->kappa = st->kappa_after = gp_model_stiffness(m, st->t + 0.5 * h);
        st->phase = (st->kappa == c->kappa[0]) ? 0 : 1;
        const double co = st->co, si = st->si;
        const gp_mc_lin *lc = &c->lin_contact[st->phase];
        gp_mc_lin_offset(lc, m->f0 - st->kappa * c->coast, m->f1, 0.0, co, si, st->b[0]);
        gp_mc_lin_offset(&c->lin_free, m->f0, m->f1, 0.0, co, si, st->b[1]);
        gp_mc_lin_offset(lc, m->f0 + st->kappa, m->f1, 0.0, co, si, st->b[2]);
        break;
    }
    case GP_MODEL_RATTLE: {
        const double co = st->co, si = st->si;
        gp_mc_lin_offset(&c->lin_free, m->f0, -m->alpha * m->f1, m->f1, co, si, st->b[1]);
        break;
    }
    }
}

#ifdef GP_MC_AVX512

typedef struct {
    __m512d p00, p01, p10, p11, bx, bv;
} lin8;

static inline __mmask8 lin_step8(lin8 L, __m512d nx, __m512d nv, __m512d margin, __m512d mone,
                                 __m512d X, __m512d V, __m512d Z, __m512d *xn, __m512d *vn) {
    const __m512d one = _mm512_set1_pd(1.0); /* mone: the back-side level -coast */
    __m512d x1 = _mm512_fmadd_pd(L.p00, X, _mm512_fmadd_pd(L.p01, V, _mm512_fmadd_pd(nx, Z, L.bx)));
    __m512d v1 = _mm512_fmadd_pd(L.p10, X, _mm512_fmadd_pd(L.p11, V, _mm512_fmadd_pd(nv, Z, L.bv)));
    __m512d sa = _mm512_add_pd(_mm512_abs_pd(V), _mm512_abs_pd(v1));
    __m512d mg = _mm512_fmadd_pd(sa, margin, _mm512_set1_pd(1e-12));
    __m512d lo = _mm512_sub_pd(_mm512_min_pd(X, x1), mg);
    __m512d hi = _mm512_add_pd(_mm512_max_pd(X, x1), mg);
    __mmask8 up = _mm512_cmp_pd_mask(lo, one, _CMP_LT_OQ) & _mm512_cmp_pd_mask(hi, one, _CMP_GE_OQ);
    __mmask8 dn =
        _mm512_cmp_pd_mask(lo, mone, _CMP_LE_OQ) & _mm512_cmp_pd_mask(hi, mone, _CMP_GT_OQ);
    *xn = x1;
    *vn = v1;
    return up | dn;
}

static inline lin8 lin8_of(const double P[2][2], const double b[2]) {
    lin8 L = {_mm512_set1_pd(P[0][0]), _mm512_set1_pd(P[0][1]), _mm512_set1_pd(P[1][0]),
              _mm512_set1_pd(P[1][1]), _mm512_set1_pd(b[0]),    _mm512_set1_pd(b[1])};
    return L;
}

static inline lin8 lin8_select(__mmask8 k, lin8 a, lin8 b) { /* b where k */
    lin8 L = {_mm512_mask_blend_pd(k, a.p00, b.p00), _mm512_mask_blend_pd(k, a.p01, b.p01),
              _mm512_mask_blend_pd(k, a.p10, b.p10), _mm512_mask_blend_pd(k, a.p11, b.p11),
              _mm512_mask_blend_pd(k, a.bx, b.bx),   _mm512_mask_blend_pd(k, a.bv, b.bv)};
    return L;
}

static inline __mmask8 tail_mask(int left) {
    return (left >= 8) ? (__mmask8)0xff : (__mmask8)((1u << left) - 1u);
}

int gp_mc_fast_piecewise(const gp_mc_ctx *c, const gp_mc_step *st, int n, double *x, double *v,
                         const double *z, int *list) {
    if (st->split) {
        for (int j = 0; j < n; j++)
            list[j] = j;
        return n;
    }
    const gp_mc_lin *lc = &c->lin_contact[st->phase];
    const lin8 back = lin8_of(lc->P, st->b[0]), sep = lin8_of(c->lin_free.P, st->b[1]),
               drive = lin8_of(lc->P, st->b[2]);
    const __m512d nx = _mm512_set1_pd(c->noise_x), nv = _mm512_set1_pd(c->noise_v);
    const __m512d margin = _mm512_set1_pd(4.0 / 27.0 * c->h);
    const __m512d one = _mm512_set1_pd(1.0), mone = _mm512_set1_pd(-c->coast);
    const __m512i lane = _mm512_set_epi32(0, 0, 0, 0, 0, 0, 0, 0, 7, 6, 5, 4, 3, 2, 1, 0);
    int count = 0;
    for (int j = 0; j < n; j += 8) {
        const __mmask8 t = tail_mask(n - j);
        __m512d X = _mm512_maskz_loadu_pd(t, x + j), V = _mm512_maskz_loadu_pd(t, v + j);
        __m512d Z = _mm512_maskz_loadu_pd(t, z + j);
        __mmask8 ge = _mm512_cmp_pd_mask(X, one, _CMP_GE_OQ);
        __mmask8 le = _mm512_cmp_pd_mask(X, mone, _CMP_LE_OQ); /* x <= -coast */
        lin8 L = lin8_select(ge, lin8_select(le, sep, back), drive);
        __m512d xn, vn;
        __mmask8 flag = lin_step8(L, nx, nv, margin, mone, X, V, Z, &xn, &vn) & t;
        _mm512_mask_storeu_pd(x + j, t & (__mmask8)~flag, xn);
        _mm512_mask_storeu_pd(v + j, t & (__mmask8)~flag, vn);
        if (flag) {
            __m512i idx = _mm512_add_epi32(lane, _mm512_set1_epi32(j));
            _mm512_mask_compressstoreu_epi32(list + count, (__mmask16)flag, idx);
            count += __builtin_popcount((unsigned)flag);
        }
    }
    return count;
}

int gp_mc_fast_rattle(const gp_mc_ctx *c, const gp_mc_step *st, int n, double *x, double *v,
                      const double *z, const int8_t *stuck, int *list) {
    const lin8 L = lin8_of(c->lin_free.P, st->b[1]);
    const __m512d nx = _mm512_set1_pd(c->noise_x), nv = _mm512_set1_pd(c->noise_v);
    const __m512d margin = _mm512_set1_pd(4.0 / 27.0 * c->h), mone = _mm512_set1_pd(-1.0);
    const __m512i lane = _mm512_set_epi32(0, 0, 0, 0, 0, 0, 0, 0, 7, 6, 5, 4, 3, 2, 1, 0);
    int count = 0;
    for (int j = 0; j < n; j += 8) {
        const __mmask8 t = tail_mask(n - j);
        __m512d X = _mm512_maskz_loadu_pd(t, x + j), V = _mm512_maskz_loadu_pd(t, v + j);
        __m512d Z = _mm512_maskz_loadu_pd(t, z + j);
        int64_t s8;
        memcpy(&s8, stuck + j, sizeof s8);
        __mmask8 is_stuck = _mm512_test_epi64_mask(_mm512_cvtepi8_epi64(_mm_cvtsi64_si128(s8)),
                                                   _mm512_set1_epi64(-1));
        __m512d xn, vn;
        __mmask8 flag = (lin_step8(L, nx, nv, margin, mone, X, V, Z, &xn, &vn) | is_stuck) & t;
        _mm512_mask_storeu_pd(x + j, t & (__mmask8)~flag, xn);
        _mm512_mask_storeu_pd(v + j, t & (__mmask8)~flag, vn);
        if (flag) {
            __m512i idx = _mm512_add_epi32(lane, _mm512_set1_epi32(j));
            _mm512_mask_compressstoreu_epi32(list + count, (__mmask16)flag, idx);
            count += __builtin_popcount((unsigned)flag);
        }
    }
    return count;
}

#else

/* One linear step of one sample; writes the candidate and returns nonzero if the step
 * may touch a boundary (piecewise: x = +-1 between regions; rattle: a wall). */
static inline int lin_step(const double P[2][2], const double b[2], double nx, double nv,
                           double margin, double lo_level, double x, double v, double z,
                           double *xn, double *vn) {
    const double x1 = fma(P[0][0], x, fma(P[0][1], v, fma(nx, z, b[0])));
    const double v1 = fma(P[1][0], x, fma(P[1][1], v, fma(nv, z, b[1])));
    const double mg = fma(fabs(v) + fabs(v1), margin, 1e-12);
    const double lo = fmin(x, x1) - mg, hi = fmax(x, x1) + mg;
    *xn = x1;
    *vn = v1;
    return (lo < 1.0 && hi >= 1.0) || (lo <= lo_level && hi > lo_level);
}

int gp_mc_fast_piecewise(const gp_mc_ctx *c, const gp_mc_step *st, int n, double *x, double *v,
                         const double *z, int *list) {
    int count = 0;
    const gp_mc_lin *lc = &c->lin_contact[st->phase];
    const double margin = 4.0 / 27.0 * c->h;
    for (int j = 0; j < n; j++) {
        if (st->split) {
            list[count++] = j;
            continue;
        }
        const int r = (x[j] >= 1.0) ? 2 : (x[j] <= -c->coast) ? 0 : 1;
        const double(*P)[2] = (r == 1) ? c->lin_free.P : lc->P;
        double xn, vn;
        if (lin_step(P, st->b[r], c->noise_x, c->noise_v, margin, -c->coast, x[j], v[j], z[j],
                     &xn, &vn)) {
            list[count++] = j;
            continue;
        }
        x[j] = xn;
        v[j] = vn;
    }
    return count;
}

int gp_mc_fast_rattle(const gp_mc_ctx *c, const gp_mc_step *st, int n, double *x, double *v,
                      const double *z, const int8_t *stuck, int *list) {
    int count = 0;
    const double margin = 4.0 / 27.0 * c->h;
    for (int j = 0; j < n; j++) {
        double xn, vn;
        if (stuck[j] || lin_step(c->lin_free.P, st->b[1], c->noise_x, c->noise_v, margin, -1.0,
                                 x[j], v[j], z[j], &xn, &vn)) {
            list[count++] = j;
            continue;
        }
        x[j] = xn;
        v[j] = vn;
    }
    return count;
}

#endif

void gp_mc_fast_smooth(const gp_mc_ctx *c, const gp_mc_step *st, int n, double *x, double *v,
                       const double *z) {
    const gp_model *m = &c->m;
    const double h = c->h, h2 = 0.5 * c->h, h6 = c->h / 6.0;
    const double cd = c->damping, a1 = m->a1, a3 = m->a3, esc = c->escape;
    const double A0 = st->A[0], A1 = st->A[1], A2 = st->A[2];
    const double K0 = st->K[0], K1 = st->K[1], K2 = st->K[2];
    const double E0 = st->E[0], E1 = st->E[1], E2 = st->E[2]; /* transmission error (or 0:
                                                                   X - 0 is X, bit for bit) */
    const double nx = c->noise_x, nv = c->noise_v;
#pragma omp simd simdlen(8)
    for (int j = 0; j < n; j++) {
        const double X = x[j], V = v[j];
        const double k1x = V;
        const double y1 = X - E0;
        const double k1v = A0 - cd * V - K0 * (a1 * y1 + a3 * y1 * y1 * y1);
        const double x2 = X + h2 * k1x, v2 = V + h2 * k1v;
        const double k2x = v2, y2 = x2 - E1;
        const double k2v = A1 - cd * v2 - K1 * (a1 * y2 + a3 * y2 * y2 * y2);
        const double x3 = X + h2 * k2x, v3 = V + h2 * k2v;
        const double k3x = v3, y3 = x3 - E1;
        const double k3v = A1 - cd * v3 - K1 * (a1 * y3 + a3 * y3 * y3 * y3);
        const double x4 = X + h * k3x, v4 = V + h * k3v;
        const double k4x = v4, y4 = x4 - E2;
        const double k4v = A2 - cd * v4 - K2 * (a1 * y4 + a3 * y4 * y4 * y4);
        const double xn = X + h6 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x) + nx * z[j];
        const double vn = V + h6 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v) + nv * z[j];
        const int alive = fabs(X) <= esc && fabs(V) <= esc;
        x[j] = alive ? xn : X;
        v[j] = alive ? vn : V;
    }
}
