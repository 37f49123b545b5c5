/* The periodic steady state (steady.h) of the spline scheme with the continued outside tail
 * (pi.spline.outside = tail, docs/SPLINE.md). Its steps fit the tail to the density, so they
 * have no linear form: the solve makes its start vector by the scheme's own steps, the
 * Anderson acceleration iterates them as always, and its fall-back is stepping, not Arnoldi.
 * C3a (MODELS.md §2.2) on 35 x 25 cells, dt = T/12, against long stepping with the same tail from
 * the case's initial density, stopped when its period residual r_K is below 1e-11: the
 * stepped density is then within about r_K / (1 - |lambda_2|) of the fixed point, and the
 * test allows 10 times that plus 1e-9 (as test_steady (b)). Checked:
 * (a) the default solve: accelerated, residual <= 1e-10, again by one period of the engine's
 *     own steps; lambda_1 the stepped mass ratio; fewer applications than stepping periods;
 *     the message says there is no linear form;
 * (b) the acceleration stopped after 3 applications (anderson_max): stepping takes over (not
 *     Arnoldi), with the message; its density within the same bound, residual <= 1e-10;
 * (c) Arnoldi alone (anderson_depth 0) is refused with the reason, and gp_pi_apply_period
 *     (linear) too.
 * Grid: on 25 x 18 cells (the box loses 7% a period there) the tail's own steps do not
 * settle (period residual 3.4e-4 after 2000 periods); on 30 x 22 the acceleration stalls at
 * 1e-7 within its 200 applications and stepping takes over (66 periods). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/steady.h"
#include "steady_cases.h"
#include "testutil.h"

enum { M = 12 };

static double l1_between(const double *w, const double *a, const double *b, int n) {
    double s = 0.0;
    for (int i = 0; i < n; i++)
        s += w[i] * fabs(a[i] - b[i]);
    return s;
}

static double mass(const double *w, const double *p, int n) {
    double s = 0.0;
    for (int i = 0; i < n; i++)
        s += w[i] * p[i];
    return s;
}

/* The residual of p by one period of pi's own steps (pi's density set to p, stepped M
 * times; the step count returns to the same phase). */
static double own_residual(gp_pi *pi, const double *p, int n) {
    gp_error err;
    const double *w = gp_pi_points_w(pi);
    if (gp_pi_set_density(pi, p, &err) != GP_OK)
        return NAN;
    for (int k = 0; k < M; k++)
        if (gp_pi_step(pi, &err) != GP_OK)
            return NAN;
    const double *y = gp_pi_density(pi);
    double ratio = mass(w, y, n) / mass(w, p, n), d = 0.0, l = 0.0;
    for (int i = 0; i < n; i++)
        d += w[i] * fabs(y[i] - ratio * p[i]), l += w[i] * fabs(p[i]);
    return d / l;
}

int main(void) {
    gp_pi_problem pb = c3a_problem(35, 25);
    gp_pi_opts o;
    gp_pi_opts_default(&o);
    snprintf(o.scheme, sizeof o.scheme, "spline");
    o.spline_outside = 1; /* the continued tail */
    o.dt = gp_model_period(&pb.model) / M;
    gp_error err;
    gp_error_clear(&err);
    gp_pi *pi = NULL;
    CHECK(gp_pi_create(&pi, &pb, &o, 0.0, &err) == GP_OK);
    if (!pi) {
        fprintf(stderr, "%s\n", err.message);
        return gp_test_finish("test_steady_tail");
    }
    int n = gp_pi_n_points(pi);
    const double *w = gp_pi_points_w(pi);
    double *p0 = malloc((size_t)n * sizeof *p0), *acc = malloc((size_t)n * sizeof *acc);
    double *stepped = malloc((size_t)n * sizeof *stepped), *ref = malloc((size_t)n * sizeof *ref);
    double *y = malloc((size_t)n * sizeof *y), *work = malloc(2 * (size_t)n * sizeof *work);
    memcpy(p0, gp_pi_density(pi), (size_t)n * sizeof *p0);

    /* (c) the linear forms are refused */
    gp_steady_opts so;
    gp_steady_opts_default(&so);
    so.anderson_depth = 0;
    CHECK(gp_pi_apply_period(pi, p0, y, work, &err) == GP_ERR_UNSUPPORTED);
    gp_error_clear(&err);
    CHECK(gp_pi_steady(pi, &so, NULL, &err) == GP_ERR_UNSUPPORTED);
    CHECK(strstr(err.message, "tail is not linear") != NULL);
    printf("(c) Arnoldi alone: %s\n", err.message);

    /* (a) the default solve */
    gp_steady_opts_default(&so);
    gp_steady_info ia, ib;
    CHECK(gp_pi_set_density(pi, p0, &err) == GP_OK);
    CHECK(gp_pi_steady(pi, &so, &ia, &err) == GP_OK);
    memcpy(acc, gp_pi_density(pi), (size_t)n * sizeof *acc);
    double res_a = own_residual(pi, acc, n);

    /* (b) the acceleration stopped early: stepping */
    so.anderson_max = 3;
    CHECK(gp_pi_set_density(pi, p0, &err) == GP_OK);
    CHECK(gp_pi_steady(pi, &so, &ib, &err) == GP_OK);
    memcpy(stepped, gp_pi_density(pi), (size_t)n * sizeof *stepped);
    double res_b = own_residual(pi, stepped, n);

    /* the reference: long stepping with the tail from the initial density */
    CHECK(gp_pi_set_density(pi, p0, &err) == GP_OK);
    int periods = 0;
    double ratio = NAN, r_k = step_until(pi, 1e-11, 2000, M, &periods, &ratio);
    double mr = mass(w, gp_pi_density(pi), n);
    for (int i = 0; i < n; i++)
        ref[i] = gp_pi_density(pi)[i] / mr;
    double a2 = ia.n_lambda >= 2 ? hypot(ia.lambda_re[1], ia.lambda_im[1]) : NAN;
    double bound = 10.0 * r_k / (1.0 - a2) + 1e-9;
    double da = l1_between(w, acc, ref, n), db = l1_between(w, stepped, ref, n);

    printf("(a) C3a 35 x 25 spline, tail: lambda_1 %.12f |lambda_2| %.6f residual %.3g (own "
           "steps again %.3g), %ld applications, %.2f s; long stepping %d periods to %.3g, "
           "mass ratio %.12f; L1 to it %.3g (bound %.3g); message: %s\n",
           ia.lambda_re[0], a2, ia.residual, res_a, ia.applications, ia.seconds, periods, r_k,
           ratio, da, bound, ia.message);
    printf("(b) anderson_max = 3: residual %.3g (own steps again %.3g), %ld applications, "
           "%.2f s; L1 to long stepping %.3g (bound %.3g); message: %s\n",
           ib.residual, res_b, ib.applications, ib.seconds, db, bound, ib.message);
    CHECK(r_k <= 1e-11);
    CHECK(ia.accelerated && !ia.fell_back);
    CHECK(ia.residual <= 1e-10);
    CHECK(res_a <= 1e-10);
    CHECK(strstr(ia.message, "no linear form") != NULL);
    CHECK_CLOSE(ia.lambda_re[0], ratio, 1e-9);
    CHECK(a2 < 1.0 && ia.gap > 1e-3);
    CHECK(ia.applications < periods);
    CHECK(da <= bound);
    CHECK(!ib.accelerated && ib.fell_back);
    CHECK(strstr(ib.message, "not converged after 3 applications") != NULL);
    CHECK(strstr(ib.message, "stepping (the steps have no linear form") != NULL);
    CHECK(strstr(ib.message, "fell back to stepping") != NULL);
    CHECK(ib.residual <= 1e-10);
    CHECK(res_b <= 1e-10);
    /* a fall-back reports lambda_1 as the mass ratio of its last stepped period */
    CHECK(ib.n_lambda >= 1);
    CHECK_CLOSE(ib.lambda_re[0], ratio, 1e-9);
    CHECK(db <= bound);

    free(p0);
    free(acc);
    free(stepped);
    free(ref);
    free(y);
    free(work);
    gp_pi_free(pi);
    return gp_test_finish("test_steady_tail");
}
