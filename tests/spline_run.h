/* The spline scheme through the path-integration engine, as the spline tests drive it:
 * gp_pi_create with scheme "spline" on the spline's box and cells, the flow tolerances of
 * gp_spline_opts_default (gp_flow_opts_default) unless the test changes them, the start
 * density the Gaussian of gp_spline_gaussian on the nodes. The spline itself and its record
 * come from spline_engine.h. */
#ifndef GEARPI_TEST_SPLINE_RUN_H
#define GEARPI_TEST_SPLINE_RUN_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/pi.h"
#include "pi/spline/spline_engine.h"

/* Options of the spline scheme with step dt and threads (0: OpenMP default). */
static inline void gp_test_spline_opts(gp_pi_opts *o, double dt, int threads) {
    gp_pi_opts_default(o);
    snprintf(o->scheme, sizeof o->scheme, "spline");
    o->dt = dt;
    o->threads = threads;
    gp_flow_opts_default(&o->flow);
}

/* An engine for model m with noise intensity D on box b with options o at time t0, its
 * density the independent Gaussians (mean_x, mean_v; var_x, var_v) on the nodes. NULL on
 * error (printed). Free with gp_pi_free. */
static inline gp_pi *gp_test_spline_engine(const gp_model *m, double D, gp_spline_box b,
                                           const gp_pi_opts *o, double t0, double mean_x,
                                           double mean_v, double var_x, double var_v) {
    gp_pi_problem pb;
    memset(&pb, 0, sizeof pb);
    pb.model = *m;
    pb.D = D;
    pb.x_lo = b.x_lo, pb.x_hi = b.x_hi, pb.v_lo = b.v_lo, pb.v_hi = b.v_hi;
    pb.cells_x = b.cells_x, pb.cells_v = b.cells_v;
    pb.mean_x = mean_x, pb.mean_v = mean_v, pb.var_x = var_x, pb.var_v = var_v;
    gp_pi *pi = NULL;
    gp_error err;
    if (gp_pi_create(&pi, &pb, o, t0, &err) != GP_OK) {
        fprintf(stderr, "spline engine: %s\n", err.message);
        return NULL;
    }
    const gp_spline *s = gp_spline_of(pi);
    double *p = s ? malloc((size_t)gp_spline_n_nodes(s) * sizeof *p) : NULL;
    if (!p) {
        fprintf(stderr, "spline engine: %s\n", s ? "out of memory" : "not the spline scheme");
        gp_pi_free(pi);
        return NULL;
    }
    gp_spline_gaussian(s, mean_x, mean_v, var_x, var_v, p);
    gp_status st = gp_pi_set_density(pi, p, &err);
    free(p);
    if (st != GP_OK) {
        fprintf(stderr, "spline engine: %s\n", err.message);
        gp_pi_free(pi);
        return NULL;
    }
    return pi;
}

/* Copy the engine's density into p (gp_pi_n_points values). */
static inline void gp_test_spline_density(const gp_pi *pi, double *p) {
    memcpy(p, gp_pi_density(pi), (size_t)gp_pi_n_points(pi) * sizeof *p);
}

#endif
