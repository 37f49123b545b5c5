/* Snapshots of a Monte Carlo run (snapshot.h): the chunk accumulators, histograms, event
 * counts and reliability tally of the finished blocks as flat arrays, and back. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "mc/snapshot.h"

/* A record of chunk accumulator a (accumulate.h) as GP_MC_SNAPSHOT_RECORD doubles:
 * have_shift, n_in, region[3], shift[2], s[5][5] (counts are exact in a double below 2^53
 * samples). */
static void record_put(const gp_mc_chunk_acc *a, double *rec) {
    memset(rec, 0, GP_MC_SNAPSHOT_RECORD * sizeof *rec);
    rec[0] = a->have_shift;
    rec[1] = (double)a->n_in;
    for (int k = 0; k < GP_N_REGIONS; k++)
        rec[2 + k] = (double)a->region[k];
    rec[5] = a->shift[0];
    rec[6] = a->shift[1];
    memcpy(rec + 7, a->s, sizeof a->s);
}

static int record_get(const double *rec, long samples, gp_mc_chunk_acc *a) {
    memset(a, 0, sizeof *a);
    if (!(rec[0] == 0.0 || rec[0] == 1.0) || !(rec[1] >= 0.0 && rec[1] <= (double)samples) ||
        rec[1] != floor(rec[1]))
        return 0;
    a->have_shift = (int)rec[0];
    a->n_in = (long)rec[1];
    for (int k = 0; k < GP_N_REGIONS; k++) {
        if (!(rec[2 + k] >= 0.0 && rec[2 + k] <= rec[1]) || rec[2 + k] != floor(rec[2 + k]))
            return 0;
        a->region[k] = (long)rec[2 + k];
    }
    a->shift[0] = rec[5];
    a->shift[1] = rec[6];
    memcpy(a->s, rec + 7, sizeof a->s);
    for (int i = 5; i < 7 + 25; i++)
        if (!isfinite(rec[i]))
            return 0;
    return 1;
}

static void counts_put(const gp_mc_counts *a, long *out) {
    const long v[GP_MC_SNAPSHOT_COUNTS] = {a->event_steps, a->crossings, a->switches, a->impacts,
                                           a->sticks,      a->releases,  a->capped,   a->escaped};
    memcpy(out, v, sizeof v);
}

static void counts_get(const long *in, gp_mc_counts *a) {
    a->event_steps = in[0], a->crossings = in[1], a->switches = in[2], a->impacts = in[3];
    a->sticks = in[4], a->releases = in[5], a->capped = in[6], a->escaped = in[7];
}

/* First block of chunk ch: chunks split the blocks evenly, fixed by N alone. */
long gp_mc_chunk_begin(long ch, long nblocks, int nchunks) { return ch * nblocks / nchunks; }

/* Load a snapshot into the accumulators, next[] and *done (checking that it is this run's). */
gp_status gp_mc_resume_from(const gp_mc_snapshot *s, const gp_mc_opts *o, long nblocks,
                            int nchunks, gp_mc_acc *acc, gp_mc_tally *tally, long *next,
                            long *done, gp_mc_counts *counts, gp_error *err) {
    if (s->samples != o->samples || s->n_output != o->n_output || s->n_chunks != nchunks ||
        s->nx != o->display.nx || s->nv != o->display.nv || !s->next_block || !s->hist ||
        !s->sums)
        return gp_error_set(err, GP_ERR_INVALID,
                            "mc: cannot resume: the state is of %ld samples, %d outputs, %d chunks "
                            "and %d x %d bins; this run has %ld, %d, %d and %d x %d",
                            s->samples, s->n_output, s->n_chunks, s->nx, s->nv, o->samples,
                            o->n_output, nchunks, o->display.nx, o->display.nv);
    long sum = 0;
    for (int ch = 0; ch < nchunks; ch++) {
        long b0 = gp_mc_chunk_begin(ch, nblocks, nchunks), b1 = gp_mc_chunk_begin(ch + 1, nblocks, nchunks);
        if (s->next_block[ch] < b0 || s->next_block[ch] > b1)
            return gp_error_set(err, GP_ERR_INVALID,
                                "mc: cannot resume: chunk %d would continue at block %ld, outside "
                                "its blocks %ld .. %ld",
                                ch, s->next_block[ch], b0, b1);
        next[ch] = s->next_block[ch];
        sum += next[ch] - b0;
    }
    if (sum != s->blocks_done)
        return gp_error_set(err, GP_ERR_INVALID,
                            "mc: cannot resume: %ld blocks recorded done, the chunks hold %ld",
                            s->blocks_done, sum);
    *done = sum;
    size_t n_hist = (size_t)o->n_output * acc->n_bins;
    for (size_t i = 0; i < n_hist; i++)
        acc->hist[i] = (uint64_t)s->hist[i];
    for (size_t i = 0; i < (size_t)o->n_output * (size_t)nchunks; i++)
        if (!record_get(s->sums + i * GP_MC_SNAPSHOT_RECORD, o->samples, &acc->chunks[i]))
            return gp_error_set(err, GP_ERR_INVALID,
                                "mc: cannot resume: accumulator %zu (output %zu, chunk %zu) is "
                                "not valid",
                                i, i / (size_t)nchunks, i % (size_t)nchunks);
    for (int k = 0; k < GP_MC_SNAPSHOT_COUNTS; k++)
        if (s->counts[k] < 0)
            return gp_error_set(err, GP_ERR_INVALID, "mc: cannot resume: event count %d is %ld",
                                k, s->counts[k]);
    counts_get(s->counts, counts);
    if (tally) /* reliability counts and survival (tally.c) */
        return gp_mc_tally_load(tally, o->samples, s->n_tally_sums, s->tally_sums,
                                s->n_tally_counts, s->tally_counts, err);
    if (s->n_tally_sums || s->n_tally_counts)
        return gp_error_set(err, GP_ERR_INVALID,
                            "mc: cannot resume: the state has reliability counts, this run "
                            "counts none");
    return GP_OK;
}

/* Hand the state of the finished blocks to the caller's checkpoint function (run.h). */
gp_status gp_mc_take_snapshot(const gp_mc_opts *o, const gp_run_control *rc,
                              const gp_mc_acc *acc,
                              const gp_mc_tally *tally, int nchunks, long *next, long done,
                              const gp_mc_counts *total, gp_error *err) {
    size_t n_hist = (size_t)o->n_output * acc->n_bins;
    size_t n_rec = (size_t)o->n_output * (size_t)nchunks;
    gp_mc_snapshot s;
    memset(&s, 0, sizeof s);
    s.samples = o->samples;
    s.n_output = o->n_output;
    s.n_chunks = nchunks;
    s.nx = o->display.nx;
    s.nv = o->display.nv;
    s.blocks_done = done;
    s.next_block = next;
    s.hist = malloc((n_hist ? n_hist : 1) * sizeof *s.hist);
    s.sums = malloc(n_rec * GP_MC_SNAPSHOT_RECORD * sizeof *s.sums);
    if (tally) {
        gp_mc_tally_sizes(tally, &s.n_tally_sums, &s.n_tally_counts);
        s.tally_sums = malloc((size_t)(s.n_tally_sums ? s.n_tally_sums : 1) * sizeof *s.tally_sums);
        s.tally_counts =
            malloc((size_t)(s.n_tally_counts ? s.n_tally_counts : 1) * sizeof *s.tally_counts);
    }
    if (!s.hist || !s.sums || (tally && (!s.tally_sums || !s.tally_counts))) {
        free(s.hist);
        free(s.sums);
        free(s.tally_sums);
        free(s.tally_counts);
        return gp_error_set(err, GP_ERR_NOMEM, "mc: out of memory for a snapshot");
    }
    if (tally)
        gp_mc_tally_save(tally, s.tally_sums, s.tally_counts);
    for (size_t i = 0; i < n_hist; i++)
        s.hist[i] = (unsigned long long)acc->hist[i];
    for (size_t i = 0; i < n_rec; i++)
        record_put(&acc->chunks[i], s.sums + i * GP_MC_SNAPSHOT_RECORD);
    counts_put(total, s.counts);
    gp_status st = rc->checkpoint(rc->checkpoint_ctx, &s, err);
    free(s.hist);
    free(s.sums);
    free(s.tally_sums);
    free(s.tally_counts);
    return st;
}

