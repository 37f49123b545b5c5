/* From a case to the inputs of the other engines and drivers (case.h): Monte Carlo
 * (mc.h), basins (det.h), the path-integration driver's output times (pi.h) and the
 * periodic steady-state solve (steady.h). The one place where those case keys become
 * engine fields, shared by the gearpi program and the library's other clients (the Python
 * package), so that both give the same bits. */
#include <math.h>
#include <string.h>

#include "gearpi/case.h"
#include "gearpi/det.h"
#include "gearpi/mc.h"
#include "gearpi/pi.h"
#include "gearpi/steady.h"

void gp_case_pi_outputs(const gp_case *c, gp_pi_outputs *out) {
    memset(out, 0, sizeof *out);
    out->t0 = c->time.start;
    out->t_end = c->time.end;
    out->n_times = c->time.n_output;
    out->times = c->time.output;
    out->display_nx = c->display.nx;
    out->display_nv = c->display.nv;
}

void gp_case_mc_setup(const gp_case *c, gp_mc_opts *o) {
    gp_mc_opts_default(o);
    o->model = c->model;
    o->D = c->noise.D;
    o->mean[0] = c->initial.mean_x;
    o->mean[1] = c->initial.mean_v;
    o->var[0] = c->initial.var_x;
    o->var[1] = c->initial.var_v;
    o->samples = c->mc.samples;
    o->dt = c->mc.dt;
    o->seed = c->mc.seed;
    o->t_start = c->time.start;
    o->n_output = c->time.n_output;
    o->output = c->time.output;
    o->display.nx = c->display.nx;
    o->display.nv = c->display.nv;
    o->display.x_lo = c->grid.x.lo;
    o->display.x_hi = c->grid.x.hi;
    o->display.v_lo = c->grid.v.lo;
    o->display.v_hi = c->grid.v.hi;
    const double reach = fmax(fmax(fabs(c->grid.x.lo), fabs(c->grid.x.hi)),
                              fmax(fabs(c->grid.v.lo), fabs(c->grid.v.hi)));
    if (o->escape <= 10.0 * reach)
        o->escape = 10.0 * reach;
    /* reliability counts in the window of [mc] rate_window (0: the library's default T/100,
     * mc.h: short against the period over which the rates change with the phase, so that
     * the count estimates the instantaneous rate that path integration gives at t, shifted
     * by W/2 at most); first passage with [reliability] absorb, recorded every PI step */
    o->reliability = 1;
    o->rate_window = c->mc.rate_window;
    o->absorb = c->reliability.absorb;
    o->record_dt = c->time.dt;
}

void gp_case_basin_setup(const gp_case *c, gp_basin_opts *o) {
    gp_basin_opts_default(o);
    o->nx = c->basin.nx;
    o->nv = c->basin.nv;
    o->max_periods = c->basin.max_periods;
    o->tol = c->basin.tol;
    o->x_lo = c->grid.x.lo;
    o->x_hi = c->grid.x.hi;
    o->v_lo = c->grid.v.lo;
    o->v_hi = c->grid.v.hi;
    o->t0 = c->time.start;
    if (o->transient > o->max_periods / 2)
        o->transient = o->max_periods / 2;
}

void gp_case_steady_opts(const gp_case *c, gp_steady_opts *o) {
    gp_steady_opts_default(o);
    if (c->pi.steady_tol > 0) /* [pi] steady_tol, steady_gap_min */
        o->tol = c->pi.steady_tol;
    if (c->pi.steady_gap_min > 0)
        o->gap_min = c->pi.steady_gap_min;
    if (c->pi.steady_anderson_depth > 0) /* [pi] steady_anderson_depth, steady_anderson_max */
        o->anderson_depth = c->pi.steady_anderson_depth;
    if (c->pi.steady_anderson_max > 0)
        o->anderson_max = c->pi.steady_anderson_max;
    if (c->pi.steady_arnoldi) /* [pi] steady_method = arnoldi: ARPACK straight away */
        o->anderson_depth = 0;
}
