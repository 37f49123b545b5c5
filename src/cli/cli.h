/* Helpers shared by the subcommands: --set collection, case loading with a
 * printed error, and atomic output paths. */
#ifndef GEARPI_CLI_H
#define GEARPI_CLI_H

#include <stdio.h>

#include "gearpi/case.h"
#include "gearpi/error.h"
#include "gearpi/result.h"

#define GP_CLI_MAX_SET 128

/* The "section.key=value" overrides collected from --set options. */
typedef struct gp_cli_sets {
    int n;
    const char *items[GP_CLI_MAX_SET];
} gp_cli_sets;

/* Add one --set value; returns 0, or -1 (with a message on stderr) if there are too many. */
int gp_cli_add_set(gp_cli_sets *sets, const char *item);

/* Load and validate a case with the overrides; on error print "gearpi CMD: message" to
 * stderr and return nonzero. */
int gp_cli_load_case(const char *cmd, const char *path, const gp_cli_sets *sets, gp_case *c);

/* Print "gearpi CMD: message" for err to stderr; returns the exit status to use (1). */
int gp_cli_fail(const char *cmd, const gp_error *err);

/* mkdir -p: create dir and its missing parents. Returns 0, or -1 with errno set. */
int gp_cli_make_dirs(const char *dir);

/* An output file written under a temporary name (PATH.tmp) and renamed when complete,
 * so an interrupted command leaves no half-written file. */
typedef struct gp_cli_out_file {
    FILE *f;
    char path[4200], tmp[4210];
} gp_cli_out_file;

/* Open dir/name for writing (as dir/name.tmp); on failure print "WHO: cannot write ..."
 * to stderr and return -1. */
int gp_cli_out_open(const char *who, gp_cli_out_file *o, const char *dir, const char *name);

/* Close and rename into place; on a write error print it, remove the temporary, return -1. */
int gp_cli_out_commit(const char *who, gp_cli_out_file *o);

/* The reliability table of a result (reliability_table.c): per output time and for the
 * last-period average, the region probabilities, rates and mean impact speeds (rattle: at
 * each wall), with standard errors for Monte Carlo, and the final survival of an absorbing
 * run; prints nothing for a result without them. */
void gp_cli_print_reliability(FILE *out, const gp_result *r, gp_model_type type);

/* Nonzero if stderr is a terminal (progress lines are shown only then). */
int gp_cli_stderr_is_tty(void);

#endif
