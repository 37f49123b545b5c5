/* Control of a long run, shared by path integration (gp_pi_run, pi.h) and Monte Carlo
 * (gp_mc_run, mc.h): a progress callback, an interrupt flag, checkpoints handed to the
 * caller's function every K units of work and at a stop, and the state to resume from.
 * The numerics never open files: a checkpoint is the caller's to keep (the gearpi program
 * writes it with checkpoint.h). A run resumed from one of its checkpoints takes the same
 * steps and gives the same bits as one never stopped. */
#ifndef GEARPI_RUN_H
#define GEARPI_RUN_H

#include <signal.h>

#include "gearpi/error.h"
#include "gearpi/progress.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

/* Called with the run's state: a const gp_pi_snapshot * from gp_pi_run, a const
 * gp_mc_snapshot * from gp_mc_run; the state belongs to the run and is valid during the
 * call only. A status other than GP_OK stops the run with it. */
typedef gp_status (*gp_run_checkpoint_fn)(void *ctx, const void *state, gp_error *err);

typedef struct gp_run_control {
    /* after every unit of work (PI: a step, done / total steps, with t and the mass in box;
     * MC: a block of samples, t the end time, mass NaN); nonzero asks the run to stop */
    gp_progress progress;
    /* NULL, or a flag that asks the run to stop, as progress does, when nonzero (read after
     * every unit of work; e.g. set by a signal handler) */
    const volatile sig_atomic_t *interrupt;
    /* checkpoint (NULL: none) is called every checkpoint_every units (PI: steps, 0 never;
     * MC: blocks per round, 0 one round) before the end, and at a stop (before the run
     * returns GP_ERR_INTERRUPTED) */
    gp_run_checkpoint_fn checkpoint;
    void *checkpoint_ctx;
    long checkpoint_every;
    /* continue from this state (a gp_pi_snapshot or a gp_mc_snapshot of a run with the
     * same problem and options; not owned, read during the call); NULL: from the start */
    const void *resume;
} gp_run_control;

/* Report unit done of total to c (NULL: nothing) and return nonzero if the run is to stop:
 * its progress function asked it, or its interrupt flag is set. */
static inline int gp_run_report(const gp_run_control *c, long done, long total, double t,
                                double mass) {
    if (!c)
        return 0;
    int stop = gp_progress_report(&c->progress, done, total, t, mass);
    return stop || (c->interrupt && *c->interrupt);
}

GP_END_DECLS

#endif
