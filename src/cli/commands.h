/* The subcommands of the gearpi program; each is a small client of the library. */
#ifndef GEARPI_CLI_COMMANDS_H
#define GEARPI_CLI_COMMANDS_H

int gp_cmd_fit(int argc, char **argv);
int gp_cmd_convert(int argc, char **argv);
int gp_cmd_det(int argc, char **argv);
int gp_cmd_basin(int argc, char **argv);
int gp_cmd_pi(int argc, char **argv);
int gp_cmd_mc(int argc, char **argv);
int gp_cmd_export(int argc, char **argv);
int gp_cmd_compare(int argc, char **argv);
int gp_cmd_plot(int argc, char **argv);
int gp_cmd_sweep(int argc, char **argv);

#endif
