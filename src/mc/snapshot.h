/* Snapshots of a Monte Carlo run (mc.h, gp_mc_snapshot): what gp_mc_run hands to the
 * caller's snapshot function after a round of blocks, and loads again to resume bit for bit.
 * Private to src/mc. */
#ifndef GEARPI_MC_SNAPSHOT_H
#define GEARPI_MC_SNAPSHOT_H

#include "gearpi/mc.h"
#include "mc/accumulate.h"
#include "mc/mc_impl.h"

/* First block of chunk ch: chunks split the blocks evenly, fixed by the sample count alone. */
long gp_mc_chunk_begin(long ch, long nblocks, int nchunks);

/* Load snapshot s into the accumulators acc, the tally (NULL: the run counts no reliability),
 * next[nchunks] (each chunk's next block), *done (blocks done) and *counts, after checking
 * that s is a state of this run (sample count, outputs, chunks, bins, block ranges). */
gp_status gp_mc_resume_from(const gp_mc_snapshot *s, const gp_mc_opts *o, long nblocks,
                            int nchunks, gp_mc_acc *acc, gp_mc_tally *tally, long *next,
                            long *done, gp_mc_counts *counts, gp_error *err);

/* Hand the state of the finished blocks to o->snapshot (the arrays it sees live only during
 * the call). */
gp_status gp_mc_take_snapshot(const gp_mc_opts *o, const gp_run_control *rc,
                              const gp_mc_acc *acc,
                              const gp_mc_tally *tally, int nchunks, long *next, long done,
                              const gp_mc_counts *total, gp_error *err);

#endif
