/* The checkpoint writer that `gearpi pi` and `gearpi mc` hand to their engines: writes a
 * checkpoint file (checkpoint.h) from the engine's snapshot; a failed write is a warning,
 * printed once, and the run goes on without it. */
#ifndef GEARPI_CLI_CHECKPOINTER_H
#define GEARPI_CLI_CHECKPOINTER_H

#include "gearpi/checkpoint.h"

typedef struct gp_cli_checkpointer {
    const char *cmd;       /* "pi" or "mc", for messages */
    const char *path;      /* the checkpoint file */
    const char *case_text; /* the case's canonical text (not owned) */
    long written;          /* progress (steps, blocks) of the last checkpoint written, -1: none */
    int failures;          /* writes that failed */
    int last_failed;       /* the last write failed */
} gp_cli_checkpointer;

/* Nothing written yet; the strings must outlive c. */
void gp_cli_checkpointer_init(gp_cli_checkpointer *c, const char *cmd, const char *path,
                              const char *case_text);

/* Write ck (kind and snapshot filled by the caller; version and case text set here) to
 * c->path; on success record progress in c->written. Always GP_OK: a failure is reported
 * on stderr the first time and in c->last_failed. */
gp_status gp_cli_checkpointer_write(gp_cli_checkpointer *c, gp_checkpoint *ck, long progress);

/* After a run stopped by signal sig: print "gearpi CMD: MESSAGE by SIGNAME; " and what was
 * saved (the last checkpoint, described as printf(what, c->written), e.g. "checkpoint of
 * step %ld", with the --resume hint; or why nothing was). */
void gp_cli_checkpointer_report_stop(const gp_cli_checkpointer *c, int sig, const char *message,
                                     const char *what);

#endif
