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

#include "gearpi/nd_split.h"
#include "nd/pass_impl.h"
#include "nd/split_impl.h"

#define LANES GP_ND_LANES
#define PAD GP_ND_PAD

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
    int nb = gp_nd_gather(f, p, blk, PAD, GP_ND_PREFILTER_GAIN, buf, base);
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
    gp_nd_prefilter(buf, np);
    for (long k = 0; k < np; k++) {
        const double *r = buf + k * LANES;
        for (int b = 0; b < nb; b++)
            tr[b * np + k] = r[b];
    }
    for (int b = 0; b < nb; b++) {
        double *o = out + b * n;
        gp_nd_eval_lane(tr + b * np, n, alpha, beta[b], ps->gain, o);
        double u0 = beta[b], u1 = alpha * (double)(n - 1) + beta[b];
        if (keep_sum && fmin(u0, u1) <= 0.0 && fmax(u0, u1) >= (double)(n - 1)) {
            /* no mass leaves: the node sum is set back to the input's (pass.c) */
            double sm = 0.0, si = sum_in[b] / GP_ND_PREFILTER_GAIN;
            for (long j = 0; j < n; j++)
                sm += o[j];
            if (sm > 0.0 && si > 0.0) {
                double r = si / sm;
                for (long j = 0; j < n; j++)
                    o[j] *= r;
            }
        }
    }
    gp_nd_scatter(f, p, base, nb, out, 0);
}

static void gauss_block(const split_pass *ps, const gp_nd_fibers *f, double *p, long blk,
                        double *buf, double *out) {
    long n = f->n, base[LANES];
    int K = ps->K, pad = K > PAD ? K : PAD;
    long np = n + 2 * pad;
    int nb = gp_nd_gather(f, p, blk, pad, GP_ND_PREFILTER_GAIN, buf, base);
    gp_nd_prefilter(buf, np);
    const double *G = ps->G;
    for (long j = 0; j < n; j++) {
        double acc[LANES];
#pragma omp simd
        for (int b = 0; b < LANES; b++)
            acc[b] = 0.0;
        for (int m = -K; m <= K; m++) {
            const double gm = G[m + K], *c = buf + (j - m + pad) * LANES;
#pragma omp simd
            for (int b = 0; b < LANES; b++)
                acc[b] += gm * c[b];
        }
        double *o = out + j * LANES;
#pragma omp simd
        for (int b = 0; b < LANES; b++)
            o[b] = acc[b];
    }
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
