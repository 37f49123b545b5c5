/* `gearpi pi` and `gearpi mc` for a d-dimensional model (gp_model_is_nd; docs/MODELS.md §8,
 * docs/NDIM.md), and export, compare and plot of d-dimensional results (nd_h5.h): the
 * commands hand over to these when the case or the result file is d-dimensional. */
#ifndef GEARPI_CLI_ND_COMMANDS_H
#define GEARPI_CLI_ND_COMMANDS_H

#include "cli/run_command.h"
#include "gearpi/case.h"
#include "gearpi/nd_h5.h"
#include "gearpi/nd_result.h"

/* The run of case cs (loaded, options in a) by path integration on the d-dimensional
 * engine / by Monte Carlo; returns the exit status. cs stays the caller's. */
int gp_cli_nd_pi(const gp_cli_run_args *a, gp_case *cs, int steady);
int gp_cli_nd_mc(const gp_cli_run_args *a, gp_case *cs);

/* The index of the first operand of argv that is a d-dimensional result file, or 0. */
int gp_cli_nd_operand(int argc, char **argv);

/* The d-dimensional paragraph of the --help of gearpi pi, mc, compare or plot (cmd). */
void gp_cli_nd_usage(FILE *out, const char *cmd);

/* The d-dimensional part of gearpi export's --help. */
void gp_cli_nd_export_usage(FILE *out);

/* gearpi export / compare / plot of d-dimensional results (their own --help). */
int gp_cmd_export_nd(int argc, char **argv);
int gp_cmd_compare_nd(int argc, char **argv);
int gp_cmd_plot_nd(int argc, char **argv);

/* Print the resume hint and so on: the shared helpers of the d-dimensional runs. */
typedef struct gp_cli_nd_ckpt {
    gp_cli_checkpointer cp; /* path, messages, what was written */
    const gp_case *cs;
    const gp_result_steady *steady; /* pi --steady: the solve's figures, written with every
                                       checkpoint (NULL: none) */
    long steady_stepped;            /* with them: the fall-back's periods */
} gp_cli_nd_ckpt;

/* Write the checkpoint of r (its first frames_done frames) and state s; a failure is a
 * warning, printed once (gp_cli_checkpointer's rules). Always GP_OK. */
gp_status gp_cli_nd_checkpoint(gp_cli_nd_ckpt *c, const gp_nd_result *r, int frames_done,
                               const char *kind, long step, long n_values,
                               const double *values);

/* The same for a whole state (kind, step, frames_done, values; kind "steady": the
 * steady-state solve's state too). */
gp_status gp_cli_nd_checkpoint_state(gp_cli_nd_ckpt *c, const gp_nd_result *r,
                                     const gp_nd_state *s);

/* Set up c for the checkpoints of case cs at a->ckpath and, when that is given, rc's
 * checkpoint callback fn (ctx c) every a->every steps or, without --every, every period
 * (its steps of length dt, at least 1). Returns the case's period. */
double gp_cli_nd_checkpoints(gp_cli_nd_ckpt *c, gp_run_control *rc, const char *cmd,
                             const gp_cli_run_args *a, const gp_case *cs, double dt,
                             gp_run_checkpoint_fn fn);

/* A note on stderr (cmd's) when the window of the rates per mesh, [mc] rate_window or T/100,
 * rounds to different lengths in the PI's steps ([time] dt) and the MC's ([mc] dt): the
 * windowed rates of the two then average over different windows (docs/TRAINS.md). */
void gp_cli_nd_window_note(const char *cmd, const gp_case *cs);

/* The end of a d-dimensional run with status st: the resumed copies ckr and cks freed, the
 * run's end reported (gp_cli_run_end: interrupt, failure, checkpoint note), then r (its
 * wall time set into *wall and r) written to a->outpath. Returns 0 when r was written and
 * should be summarised, else the exit status. */
int gp_cli_nd_finish(const char *cmd, gp_cli_progress *prog, gp_cli_nd_ckpt *c, gp_status st,
                     gp_error *err, gp_nd_result *r, const gp_cli_run_args *a,
                     const gp_case *cs, gp_nd_result *ckr, gp_nd_state *cks, double *wall);

/* Read the checkpoint path (kind "pi" or "mc", or a list "pi|steady") of case cs into r and s and check it
 * belongs to this case and program version. Returns 0, or 1 after the message. */
int gp_cli_nd_resume(const char *cmd, const char *path, const char *kind, const gp_case *cs,
                     gp_nd_result *r, gp_nd_state *s);

/* Write the result (case text and version set here) to path and remove the checkpoint
 * ckpath (may be NULL); returns 0 or the exit status after the message. */
int gp_cli_nd_write(const char *cmd, gp_nd_result *r, const gp_case *cs, const char *path,
                    const char *ckpath);

#endif
