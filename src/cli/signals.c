/* Signal handling of the long-running commands (see signals.h). The handler touches only
 * a volatile sig_atomic_t (the one piece of global state of the program: a signal handler
 * has no other way to talk to the run) and, on a second signal, restores the default
 * action and raises the signal again (both async-signal-safe, POSIX.1-2008 2.4.3). */
#include "cli/signals.h"

#include <signal.h>
#include <string.h>

static volatile sig_atomic_t caught = 0;

static void on_signal(int sig) {
    if (caught) {
        signal(sig, SIG_DFL);
        raise(sig);
        return;
    }
    caught = sig;
}

static void set_action(void (*handler)(int)) {
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = handler;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART; /* file writes in progress carry on */
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

void gp_cli_signals_install(void) {
    caught = 0;
    set_action(on_signal);
}

void gp_cli_signals_restore(void) { set_action(SIG_DFL); }

int gp_cli_signal_caught(void) { return (int)caught; }
const volatile sig_atomic_t *gp_cli_interrupt_flag(void) { return &caught; }

static int stoppable(void *ctx, long done, long total, double t, double mass) {
    const gp_progress *inner = ctx;
    int stop = gp_progress_report(inner, done, total, t, mass);
    return stop || caught != 0;
}

gp_progress gp_cli_progress_stoppable(gp_progress *inner) {
    gp_progress p = {stoppable, inner};
    return p;
}
