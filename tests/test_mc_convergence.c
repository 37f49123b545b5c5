/* Convergence in the step of the Monte Carlo scheme at reduced size (C3a, 6T, 20000
 * samples): halving the step from T/200 to T/400 must change the mean, the covariance
 * and the contact-region masses by less than their standard errors. The runs share one
 * Wiener path (gp_mc_opts.coarsen: the increments of the coarse run are sums of the fine
 * run's), so their difference is the discretization error alone; independent runs would
 * differ by about 1.4 standard errors by chance. The same comparison must see the error
 * of a coarse step: at T/12.5 some moment moves by more than 1.5 standard errors (a
 * convergence study with this set-up gives about 3 at T/12.5, 0.8 at T/25, 0.25 at T/50
 * for var x -- the factor 4 per halving of weak order 2 -- and below 0.1 at T/200). */
#include <math.h>
#include <string.h>

#include "gearpi/mc.h"
#include "testutil.h"

static int run(int coarsen, gp_result *r) {
    gp_mc_opts o;
    gp_mc_opts_default(&o);
    o.model.type = GP_MODEL_PIECEWISE;
    o.model.alpha = 0.1;
    o.model.f0 = 0.4;
    o.model.f1 = 0.1;
    o.model.omega = 0.85;
    o.model.kappa1 = 1.2;
    o.model.kappa2 = 0.8;
    o.model.duty = 0.5;
    o.D = 2.0 * 3.14159265358979323846 * 0.0009;
    o.mean[0] = 1.1;
    o.var[0] = 0.04;
    o.var[1] = 0.04;
    o.display = (gp_display){50, 36, -1.8, 3.2, -1.8, 1.8};
    const double T = gp_model_period(&o.model);
    o.dt = T / 400.0 * (double)(1 << coarsen);
    o.coarsen = coarsen;
    o.samples = 20000;
    o.seed = 5;
    double out[1] = {6.0 * T};
    o.output = out;
    o.n_output = 1;
    gp_error err;
    gp_status s = gp_mc_run(&o, NULL, r, NULL, &err);
    if (s != GP_OK)
        fprintf(stderr, "coarsen %d: %s\n", coarsen, err.message);
    return s == GP_OK;
}

/* Largest |difference| / standard error over the moments and region masses. */
static double deviation(const gp_frame *f, const gp_frame *g, int verbose) {
    double d[7], worst = 0.0;
    for (int k = 0; k < 2; k++)
        d[k] = (f->mean[k] - g->mean[k]) / g->mean_se[k];
    for (int k = 0; k < 3; k++)
        d[2 + k] = (f->cov[k] - g->cov[k]) / g->cov_se[k];
    d[5] = (f->region[GP_REGION_SEPARATED] - g->region[GP_REGION_SEPARATED]) /
           g->region_se[GP_REGION_SEPARATED];
    d[6] =
        (f->region[GP_REGION_DRIVE] - g->region[GP_REGION_DRIVE]) / g->region_se[GP_REGION_DRIVE];
    for (int k = 0; k < 7; k++)
        worst = fmax(worst, fabs(d[k]));
    if (verbose)
        printf("E x %+.3f  E v %+.3f  var x %+.3f  cov %+.3f  var v %+.3f  separated %+.3f  "
               "drive %+.3f (standard errors)\n",
               d[0], d[1], d[2], d[3], d[4], d[5], d[6]);
    return worst;
}

int main(void) {
    gp_result ref;
    CHECK(run(0, &ref));
    if (ref.n_frames != 1)
        return gp_test_finish("test_mc_convergence");
    const gp_frame *g = &ref.frames[0];
    CHECK(g->region_se[GP_REGION_DRIVE] > 0.0 && g->region_se[GP_REGION_SEPARATED] > 0.0);
    const char *label[6] = {"T/400", "T/200", "T/100", "T/50", "T/25", "T/12.5"};
    double dev[6] = {0.0};
    for (int c = 1; c <= 5; c++) {
        gp_result r;
        CHECK(run(c, &r));
        if (r.n_frames != 1)
            continue;
        printf("%-6s vs T/400: ", label[c]);
        dev[c] = deviation(&r.frames[0], g, 1);
        gp_result_free(&r);
    }
    CHECK(dev[1] < 1.0); /* halving the step: change below the standard errors */
    CHECK(dev[5] > 1.5); /* and the comparison resolves the error of a coarse step */
    CHECK(dev[5] > dev[1]);
    gp_result_free(&ref);
    return gp_test_finish("test_mc_convergence");
}
