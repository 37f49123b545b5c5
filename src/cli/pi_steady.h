/* gearpi pi --steady (pi_steady.c): the run starts from the periodic steady state of the
 * case's operator at the phase of its start time, computed by gp_pi_steady (steady.h) on
 * the run's own engine, so that its frames are steady-state densities at their phases. */
#ifndef GEARPI_CLI_PI_STEADY_H
#define GEARPI_CLI_PI_STEADY_H

#include <stdio.h>

#include "cli/cli.h"
#include "gearpi/case.h"
#include "gearpi/pi.h"
#include "gearpi/steady.h"

#define GP_CLI_STEADY_PHASES 5 /* default outputs: 0, T/4, T/2, 3T/4, T after the start */

typedef struct gp_cli_steady {
    gp_steady_opts opts;
    gp_steady_info info;
    int ran;                  /* the solve was made (the run did not resume) */
    int default_times;        /* the run was set to one period with outputs at its phases */
    double period, dt, t0;
    int steps_per_period;
    double times[GP_CLI_STEADY_PHASES];
} gp_cli_steady;

/* Prepare --steady for the run out of case c: unless --set gave time.end or time.output
 * (sets), the run goes from the start to one period later with outputs at 0, T/4, T/2,
 * 3T/4 and T after it (rounded to the step grid); s keeps the times. Returns 0, or nonzero
 * after a message on stderr. */
int gp_cli_steady_setup(gp_cli_steady *s, const gp_case *c, const gp_cli_sets *sets,
                        gp_pi_outputs *out);

/* The run's start (gp_pi_start_fn): gp_pi_steady on its engine (ctx: the gp_cli_steady). */
gp_status gp_cli_steady_prepare(void *ctx, gp_pi *pi, gp_error *err);

/* What the solve found, as a result keeps it (*o zeroed, on = 0, if no solve was made): for
 * the result and for the checkpoints of the run, so that a resumed run carries it too. */
void gp_cli_steady_fill(const gp_cli_steady *s, gp_result_steady *o);

/* Put what the solve found into the result (r->steady, and a warning line for a fall-back,
 * a near-period-2T response or a residual above the target). A resumed run made no solve:
 * r->steady is what the checkpoint carried (gp_pi_run), and the warning is made
 * from it. */
gp_status gp_cli_steady_record(const gp_cli_steady *s, gp_result *r, gp_error *err);

/* The short table of the solve (to out): lambda_1, |lambda_2|, gap, residual, applications,
 * seconds, what stepping would need, and what a near-period-2T response means; for a
 * resumed run the figures r->steady carried from the checkpoint (r may be NULL). */
void gp_cli_steady_print(const gp_cli_steady *s, const gp_result *r, FILE *out);

#endif
