/* The spline scheme inside a path-integration engine (pi.h) that runs it: its gp_spline
 * (spline.h) and its own record of the steps, for the tests and benches that look inside
 * the scheme. Private to the library, like method.h; defined in spline_method.c. */
#ifndef GEARPI_PI_SPLINE_ENGINE_H
#define GEARPI_PI_SPLINE_ENGINE_H

#include "gearpi/pi.h"
#include "pi/spline/spline.h"

/* The spline of engine pi (owned by pi, valid while it lives); NULL when pi does not run
 * the spline scheme. */
const gp_spline *gp_spline_of(const gp_pi *pi);

/* The scheme's record of engine pi into *st (phases, steps and seconds from the engine's
 * gp_pi_stats, the rest counted by the scheme); returns 1, or 0 with *st zeroed when pi
 * does not run the spline scheme. */
int gp_spline_engine_stats(const gp_pi *pi, gp_spline_stats *st);

#endif
