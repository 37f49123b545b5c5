/* The reference cases of MODELS.md §2 as the C tests set them up (header only). */
#ifndef GEARPI_TEST_REFERENCE_CASES_H
#define GEARPI_TEST_REFERENCE_CASES_H

#include <string.h>

#include "gearpi/mc.h"
#include "gearpi/pi.h"

/* The piecewise-linear backlash model (MODELS.md §2.2) with these parameters. */
static inline gp_model gp_test_piecewise_model(double alpha, double f0, double f1, double omega,
                                               double kappa1, double kappa2, double duty) {
    gp_model m;
    memset(&m, 0, sizeof m);
    m.type = GP_MODEL_PIECEWISE;
    m.alpha = alpha, m.f0 = f0, m.f1 = f1, m.omega = omega;
    m.kappa1 = kappa1, m.kappa2 = kappa2, m.duty = duty;
    return m;
}

/* C3's gear pair (MODELS.md §2.2): alpha 0.1, f0 0.4, f1 0.1, kappa 1.2 / 0.8, duty 0.5, at the
 * mesh frequency omega (C3a 0.85, C3b 0.75). */
static inline gp_model gp_test_c3_model(double omega) {
    return gp_test_piecewise_model(0.1, 0.4, 0.1, omega, 1.2, 0.8, 0.5);
}

/* C3's path-integration problem: the model at omega, D = 2 pi S0 (C3a: 0.85, 0.0009; C3b:
 * 0.75, 0.0004), the box [-1.8, 3.2] x [-1.8, 1.8] on cx x cv cells (2 x 2 points per cell
 * for the source schemes), the initial Gaussian at (1.1, 0) with variances 0.04. */
static inline gp_pi_problem gp_test_c3_problem(double omega, double S0, int cx, int cv) {
    gp_pi_problem pb;
    memset(&pb, 0, sizeof pb);
    pb.model = gp_test_c3_model(omega);
    pb.D = 2.0 * 3.14159265358979323846 * S0;
    pb.x_lo = -1.8, pb.x_hi = 3.2, pb.v_lo = -1.8, pb.v_hi = 1.8;
    pb.cells_x = cx, pb.cells_v = cv;
    pb.points = 2;
    pb.mean_x = 1.1, pb.mean_v = 0.0, pb.var_x = 0.04, pb.var_v = 0.04;
    return pb;
}

/* The rattle model (MODELS.md §2.3) with these parameters (omega 1: its period is 2 pi). */
static inline gp_model gp_test_rattle_model(double alpha, double f0, double f1,
                                            double restitution) {
    gp_model m;
    memset(&m, 0, sizeof m);
    m.type = GP_MODEL_RATTLE;
    m.alpha = alpha, m.f0 = f0, m.f1 = f1, m.omega = 1.0, m.restitution = restitution;
    return m;
}

/* C4's rattle model (MODELS.md §2.3): alpha 0.05, f0 0.1, f1 0.3, restitution 0.9. */
static inline gp_model gp_test_c4_model(void) {
    gp_model m;
    memset(&m, 0, sizeof m);
    m.type = GP_MODEL_RATTLE;
    m.alpha = 0.05, m.f0 = 0.1, m.f1 = 0.3, m.restitution = 0.9;
    return m;
}

/* C4's path-integration problem: D = 0.005, the gap [-1, 1] x [-1.5, 1.5] on cx x cv cells
 * (2 x 2 points per cell for the source schemes), the initial Gaussian at (0, 0.5) with
 * variances 0.01. */
static inline gp_pi_problem gp_test_c4_problem(int cx, int cv) {
    gp_pi_problem pb;
    memset(&pb, 0, sizeof pb);
    pb.model = gp_test_c4_model();
    pb.D = 0.005;
    pb.x_lo = -1.0, pb.x_hi = 1.0, pb.v_lo = -1.5, pb.v_hi = 1.5;
    pb.cells_x = cx, pb.cells_v = cv;
    pb.points = 2;
    pb.mean_x = 0.0, pb.mean_v = 0.5, pb.var_x = 0.01, pb.var_v = 0.01;
    return pb;
}

/* C4's Monte Carlo run as the PI problem above sets it (gp_mc_opts_default, then the model,
 * noise and initial Gaussian), with samples, step dt, one output at *t_out (it must outlive
 * o) on 20 x 30 display bins over the gap, and seed. */
static inline void gp_test_c4_mc(gp_mc_opts *o, long samples, double dt, const double *t_out,
                                 unsigned long long seed) {
    gp_mc_opts_default(o);
    o->model = gp_test_c4_model();
    o->D = 0.005;
    o->mean[0] = 0.0, o->mean[1] = 0.5, o->var[0] = o->var[1] = 0.01;
    o->samples = samples;
    o->dt = dt;
    o->n_output = 1;
    o->output = t_out;
    o->display = (gp_display){20, 30, -1.0, 1.0, -1.5, 1.5};
    o->seed = seed;
}

#endif
