/* From a case to the inputs of the path-integration engine (case.h, pi.h): the one place
 * where case keys become gp_pi_problem and gp_pi_opts fields, used by `gearpi pi` and by
 * the sweep's points. */
#include <stdio.h>
#include <string.h>

#include "gearpi/case.h"
#include "gearpi/pi.h"

void gp_case_pi_setup(const gp_case *c, gp_pi_problem *pb, gp_pi_opts *o) {
    memset(pb, 0, sizeof *pb);
    pb->model = c->model;
    pb->D = c->noise.D;
    pb->x_lo = c->grid.x.lo, pb->x_hi = c->grid.x.hi, pb->cells_x = c->grid.x.cells;
    pb->v_lo = c->grid.v.lo, pb->v_hi = c->grid.v.hi, pb->cells_v = c->grid.v.cells;
    pb->points = c->grid.points;
    pb->mean_x = c->initial.mean_x, pb->mean_v = c->initial.mean_v;
    pb->var_x = c->initial.var_x, pb->var_v = c->initial.var_v;
    gp_pi_opts_default(o);
    snprintf(o->scheme, sizeof o->scheme, "%s", c->pi.scheme);
    o->dt = c->time.dt;
    o->truncation = c->pi.truncation;
    o->normalize = c->pi.normalize;
    o->renormalize = c->pi.renormalize;
    o->mass_warning = c->pi.mass_warning;
    o->spline_outside = c->pi.spline_outside; /* pi.spline.* */
    o->spline_wall_rest_point = c->pi.spline_wall_rest_point;
    o->spline_degree_x = c->pi.spline_degree_x;
    o->spline_degree_v = c->pi.spline_degree_v;
    o->spline_hermite = c->pi.spline_hermite;
    o->absorb = c->reliability.absorb;
}
