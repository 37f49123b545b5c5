/* The reliability and first-passage parts of a result file (docs/FORMAT.md, "Reliability"
 * and "First passage"): written by h5_write.c, read by h5_read.c through these two calls.
 * Private to src/io. */
#ifndef GEARPI_IO_H5_RELIABILITY_H
#define GEARPI_IO_H5_RELIABILITY_H

#include <stddef.h>

#include <hdf5.h>

#include "gearpi/result.h"

/* Columns of /reliability/table, in order. */
#define GP_H5_RELIABILITY_COLUMNS 12

/* Write /reliability (if r->has_reliability) and /first_passage (if r->absorb.active) into
 * file. Returns 0, or -1 with a description of what failed in msg (n bytes). */
int gp_h5_write_reliability(hid_t file, const gp_result *r, char *msg, size_t n);

/* Read them back into r (frames allocated, n_frames set) when present; a file without them
 * leaves r's reliability fields zero. Returns 0, or -1 with the reason in msg. */
int gp_h5_read_reliability(hid_t file, gp_result *r, char *msg, size_t n);

/* Checkpoints (checkpoint_write.c, checkpoint_read.c): the part of a running path
 * integration's reliability state that its snapshot carries, in the checkpoint's group g:
 * "survival_t", "survival", "first_passage" (the first steps + 1 entries, when r has an
 * absorbing region) and "period_sum" (the running sum of the last-period average, when
 * r->has_period_reliability == 2: partial). Returns 0, or -1 with the reason in msg. */
int gp_h5_write_pi_reliability_state(hid_t g, const gp_result *r, long steps, char *msg,
                                     size_t n);

/* Read them back when present (older checkpoints have none): survival arrays of steps + 1
 * entries, period_sum into r->period_reliability with has_period_reliability = 2. */
int gp_h5_read_pi_reliability_state(hid_t g, gp_result *r, long steps, char *msg, size_t n);

#endif
