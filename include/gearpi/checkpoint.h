/* Checkpoints of long runs (gearpi pi / mc --checkpoint, --resume): the state of a path
 * integration (gp_pi_snapshot) or of a Monte Carlo run (gp_mc_snapshot) in an HDF5 file,
 * with the program version and the canonical case text it belongs to, so that a resumed
 * run can refuse a checkpoint of another case or another version. Written atomically
 * (built in memory, written to "PATH.tmp.<pid>", flushed, renamed); read back bit for bit.
 * Layout: docs/FORMAT.md, section "Checkpoints". */
#ifndef GEARPI_CHECKPOINT_H
#define GEARPI_CHECKPOINT_H

#include "gearpi/error.h"
#include "gearpi/mc.h"
#include "gearpi/pi.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

/* Version of the checkpoint layout (root attribute format_version). */
#define GP_CHECKPOINT_FORMAT_VERSION 1

typedef struct gp_checkpoint {
    char kind[8];     /* "pi" or "mc" */
    char version[32]; /* version of the program that wrote it */
    char *case_text;  /* the run's canonical case text (gp_case.text) */
    gp_pi_snapshot pi; /* kind "pi" */
    gp_mc_snapshot mc; /* kind "mc" */
} gp_checkpoint;

/* FNV-1a 64-bit hash of a text (the case text's fingerprint stored with a checkpoint). */
unsigned long long gp_checkpoint_hash(const char *text);

/* Write ck (kind, version, case_text and the snapshot of its kind; nothing is taken over)
 * to path atomically: an existing file is replaced only when the new one is complete.
 * GP_ERR_INVALID for an inconsistent snapshot, GP_ERR_IO / GP_ERR_NOMEM otherwise. */
gp_status gp_checkpoint_write(const char *path, const gp_checkpoint *ck, gp_error *err);

/* Read a checkpoint into *ck (everything allocated here: free with gp_checkpoint_free).
 * Every item is checked (presence, type, sizes that agree with each other); on error *ck is
 * left empty and err names the file and the item. */
gp_status gp_checkpoint_read(const char *path, gp_checkpoint *ck, gp_error *err);

/* Release what a checkpoint read by gp_checkpoint_read owns (ck may be NULL). */
void gp_checkpoint_free(gp_checkpoint *ck);

/* Refuse (GP_ERR_INVALID, with a message naming path and what differs) a checkpoint that is
 * not of this kind ("pi" or "mc"), was written by another program version, or belongs to
 * another case (hash and text of the canonical case text; the first differing line is
 * quoted). */
gp_status gp_checkpoint_check(const gp_checkpoint *ck, const char *path, const char *kind,
                              const char *version, const char *case_text, gp_error *err);

GP_END_DECLS

#endif
