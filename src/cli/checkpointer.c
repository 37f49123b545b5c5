/* The checkpoint writer of the long-running commands (checkpointer.h). */
#include "cli/checkpointer.h"

#include <signal.h>
#include <stdio.h>

void gp_cli_checkpointer_init(gp_cli_checkpointer *c, const char *cmd, const char *path,
                              const char *case_text) {
    c->cmd = cmd;
    c->path = path;
    c->case_text = case_text;
    c->written = -1;
    c->failures = 0;
    c->last_failed = 0;
}

gp_status gp_cli_checkpointer_write(gp_cli_checkpointer *c, gp_checkpoint *ck, long progress) {
    snprintf(ck->version, sizeof ck->version, "%s", GP_VERSION);
    ck->case_text = (char *)c->case_text; /* read only */
    gp_error e;
    gp_error_clear(&e);
    if (gp_checkpoint_write(c->path, ck, &e) != GP_OK) {
        /* the run itself is not harmed: say so and go on */
        if (c->failures++ == 0)
            fprintf(stderr, "gearpi %s: warning: %s; the run goes on without it\n", c->cmd,
                    e.message);
        c->last_failed = 1;
        return GP_OK;
    }
    c->last_failed = 0;
    c->written = progress;
    return GP_OK;
}

void gp_cli_checkpointer_report_stop(const gp_cli_checkpointer *c, int sig, const char *message,
                                     const char *what) {
    fprintf(stderr, "gearpi %s: %s by %s; ", c->cmd, message,
            sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal");
    if (c->path && c->written >= 0 && !c->last_failed) {
        fprintf(stderr, what, c->written);
        fprintf(stderr, " written to %s: continue with --resume %s\n", c->path, c->path);
    } else if (c->path) {
        fprintf(stderr, "the checkpoint could not be written: nothing saved\n");
    } else {
        fprintf(stderr, "nothing saved (--checkpoint FILE would have kept the state)\n");
    }
}
