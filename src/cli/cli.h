/* Helpers shared by the subcommands: --set collection, case loading with a
 * printed error, and atomic output paths. */
#ifndef GEARPI_CLI_H
#define GEARPI_CLI_H

#include <stdio.h>

#include "gearpi/case_file.h"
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

/* The end of a subcommand's option loop, for -h / --help and for an option it does not
 * know (getopt's '?'): usage on stdout and status 0 for 'h', on stderr and 2 otherwise.
 * Returns the exit status. */
int gp_cli_usage_exit(int opt, void (*usage)(FILE *));

/* The end of a case command's option switch: option opt == set_code (--set) adds arg to
 * sets and returns 0; any other opt ends the loop as gp_cli_usage_exit, *status its exit
 * status, and returns 1 (so does a --set too many, *status 2). */
int gp_cli_set_or_exit(int opt, int set_code, const char *arg, gp_cli_sets *sets,
                       void (*usage)(FILE *), int *status);

/* The whole number of option --name (text, from lo to hi) into *out; on error prints
 * "gearpi CMD: --NAME TEXT: need a whole number LO..HI" to stderr and returns -1. */
int gp_cli_parse_whole(const char *cmd, const char *name, const char *text, long lo, long hi,
                       long *out);

/* A state "X,V" (displacement, velocity: two finite numbers, as --start and --from take)
 * into *x and *v; returns 0, or -1 without a message (the caller names the option). */
int gp_cli_parse_state(const char *text, double *x, double *v);

/* n finite numbers "a,b,c,..." (a d-dimensional --start) into out; returns 0, or -1 without
 * a message. */
int gp_cli_parse_numbers(const char *text, int n, double *out);

/* Check the count of operands: got == want, else prints "gearpi CMD: expected WHAT (got
 * GOT arguments)" and the usage to stderr and returns 2 (0 when they match). */
int gp_cli_operands(const char *cmd, int got, int want, const char *what,
                    void (*usage)(FILE *));

/* The end of a run command (mc, pi): record the case in r (its text, the noise as given),
 * write r to path (HDF5) and remove the checkpoint file ckpath (may be NULL) if it exists.
 * Prints a failure as "gearpi CMD: message"; returns the exit status (0, or 1 when nothing
 * was written). r stays the caller's. */
int gp_cli_write_result(const char *cmd, gp_result *r, const gp_case *cs, const char *path,
                        const char *ckpath);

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

/* Close and remove the temporary of an output not committed (nothing if none is open). */
void gp_cli_out_abandon(gp_cli_out_file *o);

/* The reliability table of a result (reliability_table.c): per output time and for the
 * last-period average, the region probabilities, rates and mean impact speeds (rattle: at
 * each wall), with standard errors for Monte Carlo, and the final survival of an absorbing
 * run; prints nothing for a result without them. physical: in physical units by r's scales
 * (times in s, rates per second, speeds in m/s; the result must have them). */
void gp_cli_print_reliability(FILE *out, const gp_result *r, gp_model_type type, int physical);

/* The same table per mesh of a d-dimensional result (r->n_meshes > 0; nd_result.h), with the
 * mean and RMS of the mesh force; nothing without meshes. */
struct gp_nd_result;
void gp_cli_print_nd_reliability(FILE *out, const struct gp_nd_result *r);

/* gearpi convert --units (units_table.c): the scales of c's [physical] section and the case
 * in both unit systems (the model parameters from the gear data and back, the times, the
 * initial density, the box and the noise in physical units). Returns 0, or -1 (nothing
 * printed) when c has no [physical] section. */
int gp_cli_print_units(FILE *out, const gp_case *c);

/* The value of --units: 0 for "dimensionless", 1 for "physical"; otherwise prints
 * "gearpi CMD: --units TEXT: ..." and returns -1 (exit status 2). */
int gp_cli_parse_units(const char *cmd, const char *text);

/* Nonzero if stderr is a terminal (progress lines are shown only then). */
int gp_cli_stderr_is_tty(void);

#endif
