/* SIGINT and SIGTERM for long runs: the handler only records the signal; the run is asked
 * to stop through its run control's interrupt flag (gp_cli_interrupt_flag, run.h) or its
 * progress callback (gp_cli_progress_stoppable), writes its checkpoint
 * and returns GP_ERR_INTERRUPTED. A second signal while the first is being handled ends
 * the program at once with the default action. */
#ifndef GEARPI_CLI_SIGNALS_H
#define GEARPI_CLI_SIGNALS_H

#include <signal.h>

#include "gearpi/progress.h"

/* Install the handlers (SIGINT, SIGTERM). */
void gp_cli_signals_install(void);

/* Restore the default actions. */
void gp_cli_signals_restore(void);

/* The signal received since gp_cli_signals_install (0: none). */
int gp_cli_signal_caught(void);

/* The flag the handler sets (nonzero: the signal), for gp_run_control.interrupt. */
const volatile sig_atomic_t *gp_cli_interrupt_flag(void);

/* A progress callback that calls *inner (which must outlive it) and asks the engine to
 * stop once a signal has been received. */
gp_progress gp_cli_progress_stoppable(gp_progress *inner);

#endif
