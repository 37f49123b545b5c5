/* The options, checks, resume and run end that `gearpi pi` and `gearpi mc` share. */
#include "cli/run_command.h"

#include <string.h>

#include "cli/resources.h"
#include "cli/signals.h"

int gp_cli_run_option(const char *cmd, int c, const char *optarg_text, gp_cli_run_args *a) {
    switch (c) {
    case 'o': a->outpath = optarg_text; return 1;
    case 'q': a->quiet = 1; return 1;
    case GP_CLI_OPT_SET: return gp_cli_add_set(&a->sets, optarg_text) ? -1 : 1;
    case GP_CLI_OPT_THREADS:
        return gp_cli_parse_whole(cmd, "threads", optarg_text, 1, 1024, &a->threads) ? -1 : 1;
    case GP_CLI_OPT_EVERY:
        return gp_cli_parse_whole(cmd, "checkpoint-every", optarg_text, 1, 1000000000L,
                                  &a->every) ? -1 : 1;
    case GP_CLI_OPT_CKPT: a->ckpath = optarg_text; return 1;
    case GP_CLI_OPT_RESUME: a->resume = optarg_text; return 1;
    case GP_CLI_OPT_MAXMEM:
        if (gp_cli_parse_bytes(optarg_text, &a->max_memory)) {
            fprintf(stderr, "gearpi %s: --max-memory %s: need a size such as 512M or 2G\n", cmd,
                    optarg_text);
            return -1;
        }
        return 1;
    case GP_CLI_OPT_DRY: a->dry = 1; return 1;
    case GP_CLI_OPT_UNITS: return (a->physical = gp_cli_parse_units(cmd, optarg_text)) < 0 ? -1 : 1;
    default: return 0;
    }
}

int gp_cli_run_start(const char *cmd, int argc, char **argv, void (*usage)(FILE *),
                     const char *extra, int *extra_flag, gp_cli_run_args *a, gp_case *cs) {
    enum { OPT_EXTRA = GP_CLI_OPT_NEXT };
    /* --EXTRA stands before --help, where the commands have always listed it (getopt names
     * the possibilities of an ambiguous abbreviation in this order) */
    struct option longopts[] = {
        {"out", required_argument, NULL, 'o'},
        {"set", required_argument, NULL, GP_CLI_OPT_SET},
        {"threads", required_argument, NULL, GP_CLI_OPT_THREADS},
        {"checkpoint", required_argument, NULL, GP_CLI_OPT_CKPT},
        {"checkpoint-every", required_argument, NULL, GP_CLI_OPT_EVERY},
        {"resume", required_argument, NULL, GP_CLI_OPT_RESUME},
        {"max-memory", required_argument, NULL, GP_CLI_OPT_MAXMEM},
        {"dry-run", no_argument, NULL, GP_CLI_OPT_DRY},
        {"units", required_argument, NULL, GP_CLI_OPT_UNITS},
        {"quiet", no_argument, NULL, 'q'},
        {extra, no_argument, NULL, OPT_EXTRA},
        {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0}};
    if (!extra) /* --help and the end move up one */
        memmove(&longopts[10], &longopts[11], 2 * sizeof longopts[0]);
    int c, taken;
    optind = 1;
    while ((c = getopt_long(argc, argv, "o:qh", longopts, NULL)) != -1) {
        if (c == OPT_EXTRA) {
            *extra_flag = 1;
            continue;
        }
        if ((taken = gp_cli_run_option(cmd, c, optarg, a)) < 0)
            return 2;
        if (!taken)
            return gp_cli_usage_exit(c, usage);
    }
    if (gp_cli_run_check(cmd, argc, optind, a, usage))
        return 2;
    if (gp_cli_load_case(cmd, argv[optind], &a->sets, cs))
        return 1;
    if (a->physical && !cs->physical.given) {
        fprintf(stderr, "gearpi %s: --units physical: the case %s has no [physical] section, so "
                        "no scales (docs/UNITS.md)\n", cmd, argv[optind]);
        gp_case_free(cs);
        return 2;
    }
    return -1;
}

int gp_cli_run_check(const char *cmd, int argc, int optind_now, gp_cli_run_args *a,
                     void (*usage)(FILE *)) {
    if (optind_now != argc - 1 || (!a->outpath && !a->dry)) {
        fprintf(stderr, "gearpi %s: %s\n\n", cmd,
                optind_now > argc - 1
                    ? "missing CASE"
                    : (optind_now < argc - 1 ? "one CASE only" : "missing -o RESULT.h5"));
        usage(stderr);
        return 2;
    }
    if (a->every && !a->ckpath && !a->resume) {
        fprintf(stderr, "gearpi %s: --checkpoint-every needs --checkpoint FILE\n", cmd);
        return 2;
    }
    if (!a->ckpath)
        a->ckpath = a->resume; /* a resumed run goes on checkpointing into its file */
    return 0;
}

int gp_cli_run_resume(const char *cmd, const char *path, const char *kind,
                      const char *case_text, gp_checkpoint *ck) {
    memset(ck, 0, sizeof *ck);
    if (!path)
        return 0;
    gp_error err;
    gp_error_clear(&err);
    if (gp_checkpoint_read(path, ck, &err) != GP_OK ||
        gp_checkpoint_check(ck, path, kind, GP_VERSION, case_text, &err) != GP_OK) {
        gp_checkpoint_free(ck);
        return gp_cli_fail(cmd, &err);
    }
    return 0;
}

void gp_cli_run_begin(gp_cli_progress *prog, const char *cmd, double period,
                      gp_run_control *rc) {
    rc->progress = gp_cli_progress_start(prog, cmd, period);
    rc->interrupt = gp_cli_interrupt_flag();
    gp_cli_signals_install();
}

int gp_cli_run_end(gp_cli_progress *prog, const gp_cli_checkpointer *cp, const char *what,
                   gp_status st, const gp_error *err, double *wall) {
    *wall = gp_cli_progress_finish(prog);
    int sig = gp_cli_signal_caught();
    gp_cli_signals_restore();
    if (st == GP_ERR_INTERRUPTED && sig) {
        gp_cli_checkpointer_report_stop(cp, sig, err->message, what);
        return 128 + sig;
    }
    if (st != GP_OK)
        return gp_cli_fail(cp->cmd, err);
    return 0;
}
