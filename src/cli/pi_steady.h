/* gearpi pi --steady (pi_steady.c): the run starts from the periodic steady state of the
 * case's operator at the phase of its start time, computed by gp_pi_steady (steady.h) on
 * the run's own engine (gp_steady_start, steady.h), so that its frames are steady-state
 * densities at their phases. */
#ifndef GEARPI_CLI_PI_STEADY_H
#define GEARPI_CLI_PI_STEADY_H

#include <stdio.h>

#include "cli/cli.h"
#include "gearpi/case.h"
#include "gearpi/pi.h"
#include "gearpi/steady.h"

/* The library's steady-state start (steady.h) under the program's name. */
typedef gp_steady_start gp_cli_steady;

/* Prepare --steady for the run out of case c (gp_steady_start_setup with the case's
 * [pi] steady_* options, gp_case_steady_opts): unless --set gave time.end or time.output
 * (sets), the run goes from the start to one period later with outputs at 0, T/4, T/2,
 * 3T/4 and T after it; the solve stops on SIGINT or SIGTERM. Returns 0, or nonzero after
 * a message on stderr. */
int gp_cli_steady_setup(gp_cli_steady *s, const gp_case *c, const gp_cli_sets *sets,
                        gp_pi_outputs *out);

/* Does --set (sets) give time.end or time.output? (then --steady keeps the case's times) */
int gp_cli_steady_times_given(const gp_cli_sets *sets);

/* The short table of the solve (to out): lambda_1, |lambda_2|, gap, residual, applications,
 * seconds, what stepping would need, and what a near-period-2T response means; for a
 * resumed run the figures r->steady carried from the checkpoint (r may be NULL). */
void gp_cli_steady_print(const gp_cli_steady *s, const gp_result *r, FILE *out);

#endif
