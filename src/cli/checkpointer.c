/* The checkpoint writer of the long-running commands (checkpointer.h). */
#include "cli/checkpointer.h"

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
