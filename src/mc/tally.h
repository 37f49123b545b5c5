/* Reliability counting of the Monte Carlo samples (tally.c): crossings of the contact
 * boundaries and wall impacts counted per sample in the windows of the output times and of
 * the last whole period, the region occupancy of that period, the impact-speed
 * histograms, and the survival counts of an absorbing region. Private to src/mc. */
#ifndef GEARPI_MC_TALLY_H
#define GEARPI_MC_TALLY_H

#include <stddef.h>
#include <stdint.h>

#include "gearpi/error.h"
#include "gearpi/result.h"

/* Kinds of event met by a sample (logged by events.c and the smooth driver). */
enum {
    GP_MC_EV_SEPARATION = 0, /* down-crossing of x = +1 */
    GP_MC_EV_RECONTACT,      /* up-crossing of x = +1 */
    GP_MC_EV_BACK,           /* down-crossing of x = -1 (back-side impact) */
    GP_MC_EV_WALL_LO,        /* rattle: impact at the wall x = -1 */
    GP_MC_EV_WALL_HI,        /* rattle: impact at the wall x = +1 */
    GP_MC_N_EV
};
/* Kinds with a speed (sum and histogram): back, wall lo, wall hi, re-contact (the drive
 * flank's impact speed: impact_speed_hi of the backlash models). */
#define GP_MC_N_SPEED 4
/* Per-sample quantities of one window: counts of each kind, speed sums of the impact kinds,
 * step-end occupancy of each region (period window only). */
#define GP_MC_TQ (GP_MC_N_EV + GP_MC_N_SPEED + GP_N_REGIONS)

/* Events of one sample in one step (events.c appends, the driver dispatches). */
#define GP_MC_LOG_CAP 160
typedef struct gp_mc_log {
    int n;
    int kind[GP_MC_LOG_CAP];
    double speed[GP_MC_LOG_CAP];
} gp_mc_log;

static inline void gp_mc_log_add(gp_mc_log *log, int kind, double speed) {
    if (log && log->n < GP_MC_LOG_CAP) {
        log->kind[log->n] = kind;
        log->speed[log->n] = speed;
        log->n++;
    }
}

/* Per-chunk sums over the samples of a window: sum and sum of squares of each per-sample
 * quantity, and sum of count x speed sum of each impact kind (for the ratio's error). */
typedef struct gp_mc_tally_chunk {
    double sum[GP_MC_TQ], sq[GP_MC_TQ], cross[GP_MC_N_SPEED];
} gp_mc_tally_chunk;

/* A counting window: steps begin .. end - 1, i.e. the times (t_begin, t_end]. */
typedef struct gp_mc_window {
    long begin, end;
    int occupancy; /* accumulate the region occupancy at the step ends begin + i stride */
    long stride;   /* (i = 1 .. (end - begin) / stride; stride divides end - begin) */
} gp_mc_window;

typedef struct gp_mc_tally {
    int n_win, n_out;    /* windows: one per output, then the period (if any) */
    long len_steps;      /* steps of an output window (before clamping at the start) */
    gp_mc_window *win;   /* n_win */
    int max_open;        /* most windows open at once */
    int n_chunks;
    gp_mc_tally_chunk *chunks; /* n_win x n_chunks */
    double v_max;              /* histogram range [0, v_max) */
    uint64_t *speed_hist;      /* n_win x GP_MC_N_SPEED x GP_IMPACT_BINS, updated atomically */
    /* survival: records at steps rec_step[0 .. n_rec - 1] (rec_step[0] = 0) */
    int absorb;
    int n_rec;
    long *rec_step;
    uint64_t *alive;    /* n_rec: not absorbed and in the box at the record */
    uint64_t *absorbed; /* n_rec: absorbed in (rec_{r-1}, rec_r] (r = 0: at the start) */
    double back;        /* back-side contact below x = back (-1; -coast, MODELS.md §8.4) */
} gp_mc_tally;

/* Windows of length len_steps ending at out_step[0 .. n_out - 1] (clamped at step 0), and
 * when period_steps > 0 and the run is that long, the window of the last period_steps
 * steps before n_steps with occupancy. Survival records every rec_every steps and at
 * n_steps when absorb. */
gp_status gp_mc_tally_create(gp_mc_tally *t, int n_out, const long *out_step, long len_steps,
                             long period_steps, long n_steps, int n_chunks, double v_max,
                             int absorb, long rec_every, gp_error *err);
void gp_mc_tally_free(gp_mc_tally *t);

/* The per-thread state of one block: the per-sample quantities of the open windows. */
typedef struct gp_mc_tally_block {
    const gp_mc_tally *t;
    int n;            /* samples of the block */
    double *q;        /* max_open x GP_MC_TQ x GP_MC_BLOCK */
    int *slot_of;     /* n_win: slot of an open window, -1 otherwise */
    int *open;        /* windows open, n_open of them */
    int n_open;
    int next_begin;   /* index (in begin order) of the next window to open */
    int *order;       /* n_win: windows by begin step */
    int *free_slot;   /* stack of free slots */
    int n_free;
} gp_mc_tally_block;

/* Allocate the block state (returns 0 if out of memory); free accepts a zeroed one. */
int gp_mc_tally_block_alloc(gp_mc_tally_block *b, const gp_mc_tally *t);
void gp_mc_tally_block_free(gp_mc_tally_block *b);

/* Start a block of n samples. */
void gp_mc_tally_block_start(gp_mc_tally_block *b, int n);
/* Before step k (from t_k to t_{k+1}): open the windows beginning there. */
void gp_mc_tally_step_begin(gp_mc_tally_block *b, long k);
/* An event of sample j in the current step. */
void gp_mc_tally_event(gp_mc_tally_block *b, gp_mc_tally *t, int j, int kind, double speed);
/* After step k, with the states at t_{k+1}: occupancy of the open windows that want it
 * (samples with skip[j] != 0, or outside box, count in no region), then the windows ending
 * at k + 1 are folded into chunk `chunk` (blocks of a chunk in order by one thread). */
void gp_mc_tally_step_end(gp_mc_tally_block *b, gp_mc_tally *t, long k, int chunk,
                          const gp_display *box, const double *x, const double *v,
                          const int8_t *skip);

/* Fill the reliability of window w (rates per unit time of length len_steps * h, with
 * per-sample standard errors; region[] is not touched unless the window has occupancy)
 * and, if not NULL, the impact-speed densities (GP_IMPACT_BINS each): back flank (rattle:
 * wall x = -1) into lo, drive-flank re-contacts (rattle: wall x = +1) into hi. */
void gp_mc_tally_fill(const gp_mc_tally *t, int w, long samples, double h, int rattle,
                      gp_reliability *r, gp_reliability *se, double *lo, double *hi);

/* Checkpoints: the state of the finished blocks, as doubles (the chunk sums, window by
 * window) and integers (the speed histograms, then alive and absorbed of the survival
 * records): gp_mc_tally_sizes gives their counts, save copies them out (arrays of those
 * sizes), load puts them back into a tally made alike (GP_ERR_INVALID, with the reason, for
 * other sizes, a sum that is not finite or a survival count above samples). */
void gp_mc_tally_sizes(const gp_mc_tally *t, long *n_sums, long *n_counts);
void gp_mc_tally_save(const gp_mc_tally *t, double *sums, unsigned long long *counts);
gp_status gp_mc_tally_load(gp_mc_tally *t, long samples, long n_sums, const double *sums,
                           long n_counts, const unsigned long long *counts, gp_error *err);

#endif
