/* Region masses (MODELS.md §3.5: x < -1, |x| < 1, x > 1) of a Gaussian density straddling the
 * boundary x = 1, for every path-integration scheme: spline and closed-form (piecewise
 * model), closure (smooth model) on the box [-1.8, 3.2], and degenerate (rattle model),
 * whose box is the gap [-1, 1], so that x = 1 is its edge (the wall) and all the mass in
 * the box is in the gap. The spline scheme has a node column exactly on x = 1, which must
 * be split between the regions as its interpolant is, not assigned wholly to one side; the
 * degenerate scheme has nodes on the walls, which belong to the gap. Exact values from the
 * normal CDF. */
#include <math.h>
#include <string.h>

#include "gearpi/pi.h"
#include "testutil.h"

static double normal_cdf(double z) { return 0.5 * erfc(-z / sqrt(2.0)); }

static void check_scheme(const char *scheme, gp_model_type type, double tol) {
    const int rattle = type == GP_MODEL_RATTLE;
    gp_pi_problem pb = {.D = 0.01, .x_lo = rattle ? -1.0 : -1.8, .x_hi = rattle ? 1.0 : 3.2,
                        .v_lo = -1.8, .v_hi = 1.8, .cells_x = rattle ? 40 : 50,
                        .cells_v = 36, .points = 2, .mean_x = 1.0, .mean_v = 0.0,
                        .var_x = 0.04, .var_v = 0.04};
    pb.model.type = type;
    pb.model.omega = 0.85;
    pb.model.alpha = 0.1;
    pb.model.zeta = 0.05;
    pb.model.a1 = 1.0;
    pb.model.kappa1 = 1.2;
    pb.model.kappa2 = 0.8;
    pb.model.duty = 0.5;
    pb.model.f0 = rattle ? 0.1 : 0.0;
    pb.model.restitution = 0.9;
    gp_pi_opts o;
    gp_pi_opts_default(&o);
    snprintf(o.scheme, sizeof o.scheme, "%s", scheme);
    o.dt = 2.0 * 3.14159265358979323846 / 0.85 / 12.0;
    gp_pi *pi = NULL;
    gp_error err;
    gp_error_clear(&err);
    gp_status st = gp_pi_create(&pi, &pb, &o, 0.0, &err);
    CHECK(st == GP_OK);
    if (st != GP_OK) {
        fprintf(stderr, "%s: %s\n", scheme, err.message);
        return;
    }
    double mass, mean[2], cov[3], region[3];
    gp_pi_moments(pi, &mass, mean, cov, region);
    const double sd = 0.2; /* the v box holds all but 1e-18 of the v marginal */
    const double drive = normal_cdf((pb.x_hi - 1.0) / sd) - 0.5;
    const double separated = 0.5 - normal_cdf((-1.0 - 1.0) / sd);
    printf("%-12s drive %.9f (exact %.9f)  separated %.9f (exact %.9f)  back %.3g\n", scheme,
           region[2], drive, region[1], separated, region[0]);
    CHECK_CLOSE(region[2], drive, tol);
    CHECK_CLOSE(region[1], separated, tol);
    CHECK_CLOSE(region[0], 0.0, 1e-12);
    CHECK_CLOSE(region[0] + region[1] + region[2], mass, 1e-12);
    gp_pi_free(pi);
}

int main(void) {
    /* Spline: quintic interpolation of a Gaussian with sd = 2 node spacings; the region
     * integral's error is of the interpolation error's size, well below 1e-3 (a native
     * point wrongly counted on one side would move 0.1 * p(1) = 0.2 of mass). */
    check_scheme("spline", GP_MODEL_PIECEWISE, 1e-3);
    /* Gauss points never lie on x = +-1 (cell edges do): the quadrature is exact to its order. */
    check_scheme("closed-form", GP_MODEL_PIECEWISE, 1e-3);
    /* Closure: the same grid and Gauss points as closed-form, on the smooth model. */
    check_scheme("closure", GP_MODEL_SMOOTH, 1e-3);
    /* Degenerate: Gauss points in the cells of the gap; x = 1 is the box's edge, nothing is
     * drive contact (drive = 0 from x_hi = 1) and the separated region holds half of the
     * Gaussian, to the quadrature's accuracy. */
    check_scheme("degenerate", GP_MODEL_RATTLE, 1e-3);
    return gp_test_finish("test_pi_regions");
}
