/* The sweep of a case file, as gearpi sweep and gearpi bifurcation read it. */
#ifndef GEARPI_CLI_SWEEP_READ_H
#define GEARPI_CLI_SWEEP_READ_H

#include "gearpi/sweep.h"

/* Read the case file at path (at most 16 MiB), split off its [sweep] section into spec
 * and apply the overrides sets[0 .. n_sets) ("key=value", the "sweep." already stripped),
 * then check spec. spec is initialised in every case and the caller frees it with
 * gp_sweep_spec_free. On success *rest is the case text without [sweep] (malloc'ed, the
 * caller frees it); on failure *rest is NULL and the message (file, key) is in err. */
gp_status gp_cli_sweep_read(const char *path, const char *const *sets, int n_sets,
                            gp_sweep_spec *spec, char **rest, gp_error *err);

#endif
