/* The split scheme inside a path-integration engine (pi.h) that runs it, for the tests and
 * benches that look inside: its node grid (the density's layout, split_spline.h reads it)
 * and its passes per step. Private to the library; defined in split_method.c. */
#ifndef GEARPI_PI_SPLIT_ENGINE_H
#define GEARPI_PI_SPLIT_ENGINE_H

#include "gearpi/nd.h"
#include "gearpi/pi.h"

/* The grid of engine pi (valid while it lives); NULL when pi does not run split. */
const gp_nd_grid *gp_split_grid_of(const gp_pi *pi);

/* One-dimensional passes per step of engine pi; 0 when pi does not run split. */
int gp_split_passes_of(const gp_pi *pi);

#endif
