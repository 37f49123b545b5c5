/* The subcommands of the gearpi program; each is a small client of the library. */
#ifndef GEARPI_CLI_COMMANDS_H
#define GEARPI_CLI_COMMANDS_H

int gp_cmd_fit(int argc, char **argv);
int gp_cmd_convert(int argc, char **argv);
int gp_cmd_case(int argc, char **argv);
int gp_cmd_det(int argc, char **argv);
int gp_cmd_basin(int argc, char **argv);
int gp_cmd_pi(int argc, char **argv);
int gp_cmd_mc(int argc, char **argv);
int gp_cmd_export(int argc, char **argv);
int gp_cmd_compare(int argc, char **argv);
int gp_cmd_plot(int argc, char **argv);
int gp_cmd_sweep(int argc, char **argv);
int gp_cmd_lyapunov(int argc, char **argv);
int gp_cmd_bifurcation(int argc, char **argv);

/* gearpi plot SWEEP.h5 (cmd_sweep.c): the figure of a sweep file with the plot options
 * given (out: BASE or BASE.EXT, NULL: beside the file; format: a gp_plot_format; width,
 * height 0: default; title, name NULL: built; no_run: write the script only; physical:
 * displacements in um and the mesh force in N, by the scales of the sweep's case, which
 * must be the same at every point). */
int gp_cli_plot_sweep(const char *path, const char *out, int format, int format_given,
                      int width, int height, const char *title, const char *name, int no_run,
                      int physical);

#endif
