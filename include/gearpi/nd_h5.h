/* The HDF5 file of a d-dimensional result (nd_result.h; layout in docs/FORMAT.md,
 * "d-dimensional results"): the root attribute format is "gearpi-nd-result", so that
 * export, compare and plot tell it from a 2-D result (h5.h). The full density is stored
 * chunked and compressed (deflate with shuffle). The same file with a /state group is
 * the checkpoint of a d-dimensional run: the density (PI) or the samples' states (MC) and
 * the step they belong to. Written atomically (a temporary "PATH.tmp.<pid>" beside the
 * target, renamed when complete); read back validated, bit for bit. */
#ifndef GEARPI_ND_H5_H
#define GEARPI_ND_H5_H

#include "gearpi/error.h"
#include "gearpi/nd_result.h"
#include "gearpi/nd_steady.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

#define GP_ND_H5_FORMAT_VERSION 1

/* Nonzero if path is an HDF5 file of a d-dimensional result (or its checkpoint). */
int gp_nd_result_probe_h5(const char *path);

/* Write r to path (atomically). GP_ERR_INVALID for an inconsistent result, GP_ERR_IO. */
gp_status gp_nd_result_write_h5(const gp_nd_result *r, const char *path, gp_error *err);

/* Read a d-dimensional result into *r (allocated here: gp_nd_result_free). On error *r
 * is empty and err names the file and the item. */
gp_status gp_nd_result_read_h5(const char *path, gp_nd_result *r, gp_error *err);

/* The state of a d-dimensional run in its checkpoint. */
typedef struct gp_nd_state {
    char kind[8];      /* "pi" or "mc" */
    long step;         /* steps done from the start */
    int frames_done;   /* frames of the result complete */
    long n_values;
    double *values;    /* PI: the density; MC: the samples' states; kind "steady": the
                          solve's iterate (owned when read) */
    /* kind "steady" (gearpi pi --steady stopped during its solve): the solve's state, its
     * x = values when read; step = its applications, frames_done 0 */
    gp_nd_steady_state steady;
} gp_nd_state;

/* Release what a state read by gp_nd_checkpoint_read owns (values, the steady arrays). */
void gp_nd_state_free(gp_nd_state *s);

/* Write the checkpoint: the result so far (r, whose case_text and version identify the
 * run) and the state s, atomically. */
gp_status gp_nd_checkpoint_write(const char *path, const gp_nd_result *r, const gp_nd_state *s,
                                 gp_error *err);

/* Read a checkpoint into *r and *s (allocated here: gp_nd_result_free, free(s->values)). */
gp_status gp_nd_checkpoint_read(const char *path, gp_nd_result *r, gp_nd_state *s,
                                gp_error *err);

GP_END_DECLS

#endif
