/* Reliability counting of the Monte Carlo samples: what the samples do in the windows
 * (t - W, t] of the output times and over the last whole period, counted per sample.
 *
 * Each event (a crossing of x = +-1 located inside the step by events.c, a wall impact,
 * or for the smooth model a sign change of x -+ 1 between step ends) adds one to the
 * sample's count of its kind in every open window, and its speed |v| to the speed sum of
 * an impact kind and to the window's speed histogram. When a window closes the
 * per-sample counts c_i and speed sums s_i of the block are summed, with c_i^2, s_i^2 and
 * c_i s_i, into the chunk's sums (blocks of a chunk in order, chunks merged in order: the
 * result does not depend on the thread count). Rate = sum c_i / (N W); its standard error
 * is the per-sample one, sqrt(var(c_i) / N) / W: the counts of one sample at different
 * times are correlated, but the samples are independent and identically distributed, so
 * the c_i are i.i.d. and the central limit theorem applies to their mean whatever the
 * correlation inside a path. The mean impact speed is the ratio sum s_i / sum c_i, its
 * error by the delta method, sqrt(sum (s_i - m c_i)^2) / sum c_i. The period window
 * also accumulates the occupancy of each region at its step ends (the rectangle rule for
 * the time average), per sample, with the same kind of error. Integer counts (histograms,
 * survival) are added atomically: exact whatever the order. */
#include "mc/tally.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/mc.h"

void gp_mc_tally_free(gp_mc_tally *t) {
    if (!t)
        return;
    free(t->win);
    free(t->chunks);
    free(t->speed_hist);
    free(t->rec_step);
    free(t->alive);
    free(t->absorbed);
    memset(t, 0, sizeof *t);
}

gp_status gp_mc_tally_create(gp_mc_tally *t, int n_out, const long *out_step, long len_steps,
                             long period_steps, long n_steps, int n_chunks, double v_max,
                             int absorb, long rec_every, gp_error *err) {
    memset(t, 0, sizeof *t);
    const int period = period_steps > 0 && period_steps <= n_steps;
    t->n_out = n_out;
    t->len_steps = len_steps;
    t->n_win = n_out + (period ? 1 : 0);
    t->n_chunks = n_chunks;
    t->v_max = v_max;
    t->absorb = absorb;
    t->back = -1.0;
    t->win = calloc((size_t)t->n_win, sizeof *t->win);
    t->chunks = calloc((size_t)t->n_win * (size_t)n_chunks, sizeof *t->chunks);
    t->speed_hist =
        calloc((size_t)t->n_win * GP_MC_N_SPEED * GP_IMPACT_BINS, sizeof *t->speed_hist);
    int ok = t->win && t->chunks && t->speed_hist;
    if (ok && absorb) {
        const long every = rec_every > 0 ? rec_every : 1;
        long n = n_steps / every + 1 + (n_steps % every ? 1 : 0);
        t->n_rec = (int)n;
        t->rec_step = malloc((size_t)n * sizeof *t->rec_step);
        t->alive = calloc((size_t)n, sizeof *t->alive);
        t->absorbed = calloc((size_t)n, sizeof *t->absorbed);
        ok = t->rec_step && t->alive && t->absorbed;
        for (long r = 0; ok && r < n; r++)
            t->rec_step[r] = (r * every < n_steps) ? r * every : n_steps;
    }
    if (!ok) {
        gp_mc_tally_free(t);
        return gp_error_set(err, GP_ERR_NOMEM, "mc: out of memory for the reliability counts");
    }
    for (int i = 0; i < n_out; i++) {
        t->win[i].end = out_step[i];
        t->win[i].begin = out_step[i] > len_steps ? out_step[i] - len_steps : 0;
    }
    if (period) {
        t->win[n_out].end = n_steps;
        t->win[n_out].begin = n_steps - period_steps;
        t->win[n_out].occupancy = 1;
        /* the rectangle rule on a whole period of a periodic function converges
         * exponentially: some 50 to 100 equally spaced points suffice (a stride that divides
         * the period's steps), every step if no such stride exists */
        long stride = 1;
        for (long d = period_steps / 100 > 1 ? period_steps / 100 : 1; d <= period_steps / 40; d++)
            if (period_steps % d == 0) {
                stride = d;
                break;
            }
        t->win[n_out].stride = stride;
    }
    /* most windows open at once: the overlap at the start of some window */
    t->max_open = 0;
    for (int w = 0; w < t->n_win; w++) {
        int open = 0;
        for (int u = 0; u < t->n_win; u++)
            if (t->win[u].begin <= t->win[w].begin && t->win[w].begin < t->win[u].end)
                open++;
        if (open > t->max_open)
            t->max_open = open;
    }
    if (t->max_open < 1)
        t->max_open = 1;
    return GP_OK;
}

void gp_mc_tally_block_free(gp_mc_tally_block *b) {
    if (!b)
        return;
    free(b->q);
    free(b->slot_of);
    free(b->open);
    free(b->order);
    free(b->free_slot);
    memset(b, 0, sizeof *b);
}

int gp_mc_tally_block_alloc(gp_mc_tally_block *b, const gp_mc_tally *t) {
    memset(b, 0, sizeof *b);
    b->t = t;
    const size_t nw = (size_t)(t->n_win > 0 ? t->n_win : 1);
    b->q = malloc((size_t)t->max_open * GP_MC_TQ * GP_MC_BLOCK * sizeof *b->q);
    b->slot_of = malloc(nw * sizeof *b->slot_of);
    b->open = malloc(nw * sizeof *b->open);
    b->order = malloc(nw * sizeof *b->order);
    b->free_slot = malloc((size_t)t->max_open * sizeof *b->free_slot);
    if (!b->q || !b->slot_of || !b->open || !b->order || !b->free_slot) {
        gp_mc_tally_block_free(b);
        return 0;
    }
    /* windows by begin step: insertion sort (few windows, no global state) */
    for (int i = 0; i < t->n_win; i++) {
        int k = i;
        while (k > 0 && t->win[b->order[k - 1]].begin > t->win[i].begin) {
            b->order[k] = b->order[k - 1];
            k--;
        }
        b->order[k] = i;
    }
    return 1;
}

void gp_mc_tally_block_start(gp_mc_tally_block *b, int n) {
    const gp_mc_tally *t = b->t;
    b->n = n;
    b->n_open = 0;
    b->next_begin = 0;
    for (int w = 0; w < t->n_win; w++)
        b->slot_of[w] = -1;
    b->n_free = t->max_open;
    for (int s = 0; s < t->max_open; s++)
        b->free_slot[s] = t->max_open - 1 - s;
}

static inline double *slot_q(const gp_mc_tally_block *b, int slot, int q) {
    return b->q + ((size_t)slot * GP_MC_TQ + (size_t)q) * GP_MC_BLOCK;
}

void gp_mc_tally_step_begin(gp_mc_tally_block *b, long k) {
    const gp_mc_tally *t = b->t;
    while (b->next_begin < t->n_win && t->win[b->order[b->next_begin]].begin == k) {
        const int w = b->order[b->next_begin++];
        if (t->win[w].end <= k || b->n_free == 0)
            continue; /* empty window (an output at the start) */
        const int s = b->free_slot[--b->n_free];
        b->slot_of[w] = s;
        b->open[b->n_open++] = w;
        for (int q = 0; q < GP_MC_TQ; q++)
            memset(slot_q(b, s, q), 0, (size_t)b->n * sizeof(double));
    }
}

/* The speed slot of an event kind (-1: none) and the kind of a speed slot. */
static int speed_index(int kind) {
    switch (kind) {
    case GP_MC_EV_BACK:
        return 0;
    case GP_MC_EV_WALL_LO:
        return 1;
    case GP_MC_EV_WALL_HI:
        return 2;
    case GP_MC_EV_RECONTACT:
        return 3;
    }
    return -1;
}

static int speed_kind(int i) {
    static const int kinds[GP_MC_N_SPEED] = {GP_MC_EV_BACK, GP_MC_EV_WALL_LO, GP_MC_EV_WALL_HI,
                                             GP_MC_EV_RECONTACT};
    return kinds[i];
}

void gp_mc_tally_event(gp_mc_tally_block *b, gp_mc_tally *t, int j, int kind, double speed) {
    const int si = speed_index(kind);
    int bin = -1;
    if (si >= 0 && speed >= 0.0 && speed < t->v_max) {
        bin = (int)(speed / t->v_max * GP_IMPACT_BINS);
        if (bin >= GP_IMPACT_BINS)
            bin = GP_IMPACT_BINS - 1;
    }
    for (int i = 0; i < b->n_open; i++) {
        const int w = b->open[i], s = b->slot_of[w];
        slot_q(b, s, kind)[j] += 1.0;
        if (si < 0)
            continue;
        slot_q(b, s, GP_MC_N_EV + si)[j] += speed;
        if (bin >= 0) {
            uint64_t *h = t->speed_hist + ((size_t)w * GP_MC_N_SPEED + (size_t)si) * GP_IMPACT_BINS;
#pragma omp atomic update
            h[bin]++;
        }
    }
}

static void fold(const gp_mc_tally_block *b, gp_mc_tally_chunk *ch, int s) {
    const int n = b->n;
    for (int q = 0; q < GP_MC_TQ; q++) {
        const double *a = slot_q(b, s, q);
        double sum = 0.0, sq = 0.0;
        for (int j = 0; j < n; j++) {
            sum += a[j];
            sq += a[j] * a[j];
        }
        ch->sum[q] += sum;
        ch->sq[q] += sq;
    }
    for (int i = 0; i < GP_MC_N_SPEED; i++) {
        const int kind = speed_kind(i);
        const double *c = slot_q(b, s, kind), *sp = slot_q(b, s, GP_MC_N_EV + i);
        double cross = 0.0;
        for (int j = 0; j < n; j++)
            cross += c[j] * sp[j];
        ch->cross[i] += cross;
    }
}

void gp_mc_tally_step_end(gp_mc_tally_block *b, gp_mc_tally *t, long k, int chunk,
                          const gp_display *box, const double *x, const double *v,
                          const int8_t *skip) {
    for (int i = 0; i < b->n_open; i++) {
        const int w = b->open[i];
        if (!t->win[w].occupancy || (k + 1 - t->win[w].begin) % t->win[w].stride != 0)
            continue;
        const int s = b->slot_of[w];
        double *qb = slot_q(b, s, GP_MC_N_EV + GP_MC_N_SPEED + GP_REGION_BACK);
        double *qs = slot_q(b, s, GP_MC_N_EV + GP_MC_N_SPEED + GP_REGION_SEPARATED);
        double *qd = slot_q(b, s, GP_MC_N_EV + GP_MC_N_SPEED + GP_REGION_DRIVE);
        const double xl = box->x_lo, xh = box->x_hi, vl = box->v_lo, vh = box->v_hi;
        for (int j = 0; j < b->n; j++) { /* branch-free, vectorised */
            const double X = x[j], V = v[j];
            const double in = (double)((X >= xl) & (X <= xh) & (V >= vl) & (V <= vh) &
                                       (skip ? skip[j] == 0 : 1));
            const double lo = (double)(X < t->back), hi = (double)(X > 1.0);
            qb[j] += in * lo;
            qd[j] += in * hi;
            qs[j] += in * (1.0 - lo - hi);
        }
    }
    for (int i = 0; i < b->n_open;) {
        const int w = b->open[i];
        if (t->win[w].end != k + 1) {
            i++;
            continue;
        }
        const int s = b->slot_of[w];
        if (t->win[w].occupancy) { /* occupancy as a fraction of the window's step ends */
            const double inv =
                (double)t->win[w].stride / (double)(t->win[w].end - t->win[w].begin);
            for (int r = 0; r < GP_N_REGIONS; r++) {
                double *q = slot_q(b, s, GP_MC_N_EV + GP_MC_N_SPEED + r);
                for (int j = 0; j < b->n; j++)
                    q[j] *= inv;
            }
        }
        fold(b, &t->chunks[(size_t)w * (size_t)t->n_chunks + (size_t)chunk], s);
        b->slot_of[w] = -1;
        b->free_slot[b->n_free++] = s;
        b->open[i] = b->open[--b->n_open];
    }
}

/* Mean and its standard error of a per-sample quantity over N samples. */
static void mean_se(double sum, double sq, double N, double *mean, double *se) {
    *mean = sum / N;
    const double var = (N > 1.0) ? fmax(sq - sum * sum / N, 0.0) / (N - 1.0) : 0.0;
    *se = sqrt(var / N);
}

void gp_mc_tally_fill(const gp_mc_tally *t, int w, long samples, double h, int rattle,
                      gp_reliability *r, gp_reliability *se, double *lo, double *hi) {
    gp_mc_tally_chunk a;
    memset(&a, 0, sizeof a);
    for (int c = 0; c < t->n_chunks; c++) {
        const gp_mc_tally_chunk *ch = &t->chunks[(size_t)w * (size_t)t->n_chunks + (size_t)c];
        for (int q = 0; q < GP_MC_TQ; q++) {
            a.sum[q] += ch->sum[q];
            a.sq[q] += ch->sq[q];
        }
        for (int i = 0; i < GP_MC_N_SPEED; i++)
            a.cross[i] += ch->cross[i];
    }
    const double N = (double)samples;
    const double len = (double)(t->win[w].end - t->win[w].begin) * h;
    double rate[GP_MC_N_EV], rate_se[GP_MC_N_EV];
    for (int q = 0; q < GP_MC_N_EV; q++) {
        double m, e;
        mean_se(a.sum[q], a.sq[q], N, &m, &e);
        rate[q] = len > 0.0 ? m / len : 0.0;
        rate_se[q] = len > 0.0 ? e / len : 0.0;
    }
    double speed[GP_MC_N_SPEED], speed_se[GP_MC_N_SPEED];
    for (int i = 0; i < GP_MC_N_SPEED; i++) {
        const int kind = speed_kind(i);
        const double C = a.sum[kind], S = a.sum[GP_MC_N_EV + i];
        if (C > 0.0) {
            const double m = S / C;
            const double dev = a.sq[GP_MC_N_EV + i] - 2.0 * m * a.cross[i] + m * m * a.sq[kind];
            speed[i] = m;
            speed_se[i] = sqrt(fmax(dev, 0.0)) / C;
        } else {
            speed[i] = speed_se[i] = 0.0;
        }
    }
    if (rattle) {
        r->rate_separation = r->rate_recontact = r->rate_back_impact = r->mean_back_speed = 0.0;
        se->rate_separation = se->rate_recontact = se->rate_back_impact = 0.0;
        se->mean_back_speed = 0.0;
        for (int k = 0; k < 2; k++) {
            r->rate_wall[k] = rate[GP_MC_EV_WALL_LO + k];
            se->rate_wall[k] = rate_se[GP_MC_EV_WALL_LO + k];
            r->mean_wall_speed[k] = speed[1 + k];
            se->mean_wall_speed[k] = speed_se[1 + k];
        }
    } else {
        r->rate_separation = rate[GP_MC_EV_SEPARATION];
        r->rate_recontact = rate[GP_MC_EV_RECONTACT];
        r->rate_back_impact = rate[GP_MC_EV_BACK];
        r->mean_back_speed = speed[0];
        se->rate_separation = rate_se[GP_MC_EV_SEPARATION];
        se->rate_recontact = rate_se[GP_MC_EV_RECONTACT];
        se->rate_back_impact = rate_se[GP_MC_EV_BACK];
        se->mean_back_speed = speed_se[0];
        for (int k = 0; k < 2; k++)
            r->rate_wall[k] = r->mean_wall_speed[k] = se->rate_wall[k] = se->mean_wall_speed[k] =
                0.0;
    }
    if (t->win[w].occupancy)
        for (int g = 0; g < GP_N_REGIONS; g++) {
            const int q = GP_MC_N_EV + GP_MC_N_SPEED + g;
            mean_se(a.sum[q], a.sq[q], N, &r->region[g], &se->region[g]);
        }
    for (int side = 0; side < 2; side++) {
        double *out = side == 0 ? lo : hi;
        if (!out)
            continue;
        const int si = rattle ? 1 + side : (side == 0 ? 0 : 3);
        for (int b = 0; b < GP_IMPACT_BINS; b++)
            out[b] = 0.0;
        const uint64_t *hist =
            t->speed_hist + ((size_t)w * GP_MC_N_SPEED + (size_t)si) * GP_IMPACT_BINS;
        uint64_t total = 0;
        for (int b = 0; b < GP_IMPACT_BINS; b++)
            total += hist[b];
        if (total == 0)
            continue;
        const double width = t->v_max / GP_IMPACT_BINS;
        for (int b = 0; b < GP_IMPACT_BINS; b++)
            out[b] = (double)hist[b] / ((double)total * width);
    }
}

/* ---- checkpoints --------------------------------------------------------------------- */

#define CHUNK_DOUBLES (2 * GP_MC_TQ + GP_MC_N_SPEED)

void gp_mc_tally_sizes(const gp_mc_tally *t, long *n_sums, long *n_counts) {
    *n_sums = (long)t->n_win * t->n_chunks * CHUNK_DOUBLES;
    *n_counts = (long)t->n_win * GP_MC_N_SPEED * GP_IMPACT_BINS + 2L * t->n_rec;
}

void gp_mc_tally_save(const gp_mc_tally *t, double *sums, unsigned long long *counts) {
    long n = (long)t->n_win * t->n_chunks;
    for (long i = 0; i < n; i++) {
        const gp_mc_tally_chunk *c = &t->chunks[i];
        double *d = sums + i * CHUNK_DOUBLES;
        memcpy(d, c->sum, sizeof c->sum);
        memcpy(d + GP_MC_TQ, c->sq, sizeof c->sq);
        memcpy(d + 2 * GP_MC_TQ, c->cross, sizeof c->cross);
    }
    long nh = (long)t->n_win * GP_MC_N_SPEED * GP_IMPACT_BINS;
    for (long i = 0; i < nh; i++)
        counts[i] = t->speed_hist[i];
    for (int r = 0; r < t->n_rec; r++) {
        counts[nh + r] = t->alive[r];
        counts[nh + t->n_rec + r] = t->absorbed[r];
    }
}

gp_status gp_mc_tally_load(gp_mc_tally *t, long samples, long n_sums, const double *sums,
                           long n_counts, const unsigned long long *counts, gp_error *err) {
    long want_sums, want_counts;
    gp_mc_tally_sizes(t, &want_sums, &want_counts);
    if (n_sums != want_sums || n_counts != want_counts || (want_sums && !sums) ||
        (want_counts && !counts))
        return gp_error_set(err, GP_ERR_INVALID,
                            "mc: cannot resume: the reliability counts hold %ld sums and %ld "
                            "counters; this run has %ld and %ld (a checkpoint of a run with other "
                            "outputs, records or absorbing region)",
                            n_sums, n_counts, want_sums, want_counts);
    for (long i = 0; i < n_sums; i++)
        if (!isfinite(sums[i]))
            return gp_error_set(err, GP_ERR_INVALID,
                                "mc: cannot resume: reliability sum %ld is not finite", i);
    long nh = (long)t->n_win * GP_MC_N_SPEED * GP_IMPACT_BINS;
    for (long i = nh; i < n_counts; i++)
        if (counts[i] > (unsigned long long)samples)
            return gp_error_set(err, GP_ERR_INVALID,
                                "mc: cannot resume: survival count %ld is %llu, above the %ld "
                                "samples",
                                i - nh, counts[i], samples);
    long n = (long)t->n_win * t->n_chunks;
    for (long i = 0; i < n; i++) {
        gp_mc_tally_chunk *c = &t->chunks[i];
        const double *d = sums + i * CHUNK_DOUBLES;
        memcpy(c->sum, d, sizeof c->sum);
        memcpy(c->sq, d + GP_MC_TQ, sizeof c->sq);
        memcpy(c->cross, d + 2 * GP_MC_TQ, sizeof c->cross);
    }
    for (long i = 0; i < nh; i++)
        t->speed_hist[i] = counts[i];
    for (int r = 0; r < t->n_rec; r++) {
        t->alive[r] = counts[nh + r];
        t->absorbed[r] = counts[nh + t->n_rec + r];
    }
    return GP_OK;
}
