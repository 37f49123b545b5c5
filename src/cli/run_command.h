/* The shape `gearpi pi` and `gearpi mc` share: their common options (-o, -q, --set,
 * --threads, --checkpoint, --checkpoint-every, --resume, --max-memory, --dry-run, --units), the
 * checks of the command line, the resume from a checkpoint file and the end of an
 * interruptible run (progress line, signals, the report of a stop). */
#ifndef GEARPI_CLI_RUN_COMMAND_H
#define GEARPI_CLI_RUN_COMMAND_H

#include <getopt.h>
#include <stdio.h>

#include "cli/checkpointer.h"
#include "cli/cli.h"
#include "cli/progress.h"
#include "gearpi/checkpoint.h"
#include "gearpi/run.h"

/* The usage text of --resume and --max-memory, the same for both commands. */
#define GP_CLI_RUN_RESUME_HELP                                                             \
    "      --resume FILE\n"                                                                 \
    "                   continue the run saved in FILE (same case and --set options,\n"    \
    "                   same program version; refused otherwise) and keep checkpointing\n" \
    "                   into FILE unless --checkpoint names another; the result is\n"      \
    "                   bit for bit that of a run never stopped\n"                         \
    "      --max-memory SIZE\n"                                                             \
    "                   refuse a run whose estimated memory exceeds SIZE (e.g. 2G)\n"      \
    "                   or the available memory (MemAvailable), whichever is less\n"

/* The usage text of --units, the same for both commands. */
#define GP_CLI_RUN_UNITS_HELP                                                              \
    "      --units U    dimensionless (default) or physical: the printed reliability\n"    \
    "                   table in physical units, for a case with [physical] (times in s,\n"\
    "                   rates per second, impact speeds in m/s; docs/UNITS.md). The\n"     \
    "                   result file is the same either way\n"

/* The common options, as given (strings point into argv). */
typedef struct gp_cli_run_args {
    const char *outpath, *ckpath, *resume;
    gp_cli_sets sets;
    long threads, every;  /* 0: not given */
    double max_memory;    /* bytes, 0: not given */
    int quiet, dry;
    int physical;         /* --units physical: the printed reliability table in SI units */
} gp_cli_run_args;

/* The option values the common options use beyond -o, -q and -h (getopt_long codes). */
enum { GP_CLI_OPT_SET = 256, GP_CLI_OPT_THREADS, GP_CLI_OPT_CKPT, GP_CLI_OPT_EVERY,
       GP_CLI_OPT_RESUME, GP_CLI_OPT_MAXMEM, GP_CLI_OPT_DRY, GP_CLI_OPT_UNITS, GP_CLI_OPT_NEXT };

/* Take option c (with optarg) into a if it is a common one: returns 1 if taken, 0 if not
 * one of them, -1 on a bad value (message "gearpi CMD: ..." printed; exit status 2). */
int gp_cli_run_option(const char *cmd, int c, const char *optarg_text, gp_cli_run_args *a);

/* The whole command line: the common options, and --EXTRA (a flag setting *extra to 1)
 * when extra is not NULL, then gp_cli_run_check, then the case CASE loaded with the --set
 * overrides into cs (gp_cli_load_case). Returns -1 to go on (cs is the caller's:
 * gp_case_free), else the exit status (0 after --help, 2 on bad usage, 1 for a case that
 * does not load; the message printed, nothing to free). */
int gp_cli_run_start(const char *cmd, int argc, char **argv, void (*usage)(FILE *),
                     const char *extra, int *extra_flag, gp_cli_run_args *a, gp_case *cs);

/* After the options: one CASE operand (at argv[optind]) and -o unless --dry-run, and
 * --checkpoint-every only with a checkpoint file; a resumed run checkpoints into its file
 * unless --checkpoint names another. Returns 0, or 2 after the message (and the usage). */
int gp_cli_run_check(const char *cmd, int argc, int optind_now, gp_cli_run_args *a,
                     void (*usage)(FILE *));

/* Read the checkpoint file path (NULL: nothing to resume, ck zeroed) into ck and check it
 * is of kind ("pi", "mc"), this version and case_text. Returns 0, or 1 after printing
 * "gearpi CMD: message" (ck freed). ck is the caller's: gp_checkpoint_free. */
int gp_cli_run_resume(const char *cmd, const char *path, const char *kind,
                      const char *case_text, gp_checkpoint *ck);

/* Before the engine runs: the progress line (times in period) and the interrupt flag into
 * rc, and the signal handlers installed. */
void gp_cli_run_begin(gp_cli_progress *prog, const char *cmd, double period,
                      gp_run_control *rc);

/* After the engine returned st (err): the progress line erased and the handlers restored;
 * *wall the run's wall time in seconds (always set). Returns 0 if st is GP_OK, else the exit status
 * after the message: 128 + the signal for a stop by SIGINT or SIGTERM (with what was saved,
 * what as for gp_cli_checkpointer_report_stop), 1 for an error. */
int gp_cli_run_end(gp_cli_progress *prog, const gp_cli_checkpointer *cp, const char *what,
                   gp_status st, const gp_error *err, double *wall);

#endif
