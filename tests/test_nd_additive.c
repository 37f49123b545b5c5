/* The d-dimensional engine's period map is linear in the density, and its periodic steady
 * state converges, on C5 (examples/c5.ini) on a coarse grid (31 x 31 x 23 x 23 nodes,
 * T/16, no Richardson), where the per-fiber mass fix of the contracting passes used to
 * divide by the near-zero node sums of fibers of both signs (docs/TRAINS.md, "Periodic
 * steady state"):
 *  - additivity: with q a zero-sum perturbation of both signs (the start's difference
 *    along the grid's fastest axis), P(p + eps q) - P p - eps P q is what the fibers'
 *    factors (1 + O(1e-4) on this grid) leave: below 1e-2 eps ||P q||_1 at eps = 1e-5
 *    and 1e-6 (measured 5.2e-4; before the guard of gp_nd_sum_factor 4.3e2 and 1.2e5);
 *    ||P q||_1 within 1.5 ||q||_1 (a Markov operator keeps ||P q||_1 <= ||q||_1, the
 *    spline's negative lobes may add a little; measured 0.94);
 *  - stepping contracts at the slowest Floquet modulus of the noise-free orbit (0.7996 a
 *    period, docs/TRAINS.md "Deterministic response"): after 40 periods the residual is
 *    below 10 times the first one's 0.8^39 (measured 9.2e-5 against 3.4e-3), and the
 *    period keeps less than all the mass (before: 4.6e-3, and the period gained 2.4e-5);
 *  - the Anderson acceleration (depth 10) reaches the residual 1e-10 within 60 periods
 *    (measured 44; before: 2.1e-3 after 60), at the density that stepping to 1e-8 reaches
 *    (to 1e-7 in L1; measured 6.5e-9, before 1.1e-3).
 * About 33 s of CPU (17 s on 2 threads). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/case.h"
#include "gearpi/case_file.h"
#include "gearpi/model.h"
#include "gearpi/nd.h"
#include "gearpi/nd_run.h"
#include "gearpi/nd_steady.h"
#include "testutil.h"

static const char *const coarse[] = {"pi.extrapolate=none", "time.dt=T/16", "grid.x1=-0.7,2.9,30",
                                     "grid.x2=-1.1,3.8,30", "grid.v1=-1.4,1.3,22",
                                     "grid.v2=-1.7,1.7,22"};

static double l1(const double *a, long n) {
    double s = 0;
    for (long i = 0; i < n; i++)
        s += fabs(a[i]);
    return s;
}

typedef struct {
    gp_case cs;
    gp_nd_problem pb;
    double T;
    long M, n;
    double *p; /* the case's start, mass 1 */
} c5_case;

static int setup(c5_case *c) {
    gp_error err;
    gp_error_clear(&err);
    if (gp_case_load(GP_SOURCE_DIR "/examples/c5.ini", 6, coarse, &c->cs, &err) != GP_OK ||
        gp_case_nd_pi_setup(&c->cs, &c->pb, &err) != GP_OK) {
        fprintf(stderr, "%s\n", err.message);
        return 0;
    }
    c->T = gp_model_period(&c->cs.model);
    c->M = llround(c->T / c->pb.h);
    c->n = c->pb.grid.size;
    c->p = gp_nd_alloc(&c->pb.grid, &err);
    if (!c->p || gp_nd_gaussian(&c->pb.grid, c->pb.mean0, c->pb.cov0, c->p, 0, &err) != GP_OK) {
        fprintf(stderr, "%s\n", err.message);
        return 0;
    }
    double m = 0;
    for (long i = 0; i < c->n; i++)
        m += c->p[i];
    m *= gp_nd_cell_volume(&c->pb.grid);
    for (long i = 0; i < c->n; i++)
        c->p[i] /= m;
    return 1;
}

static void test_additive(c5_case *c) {
    gp_error err;
    gp_nd_stepper *st = NULL;
    CHECK(gp_nd_stepper_make(&c->pb, c->M, &st, &err) == GP_OK);
    long n = c->n;
    double *q = malloc(n * sizeof *q), *Pp = malloc(n * sizeof *Pp);
    double *Pq = malloc(n * sizeof *Pq), *Pa = malloc(n * sizeof *Pa);
    CHECK(st && q && Pp && Pq && Pa);
    if (!st || !q || !Pp || !Pq || !Pa) {
        free(q), free(Pp), free(Pq), free(Pa);
        gp_nd_stepper_free(st);
        return;
    }
    for (long i = 0; i < n; i++)
        q[i] = (i + 1 < n ? c->p[i + 1] : 0.0) - c->p[i];
    memcpy(Pp, c->p, n * sizeof *Pp);
    memcpy(Pq, q, n * sizeof *Pq);
    CHECK(gp_nd_stepper_run(st, Pp, 0, c->M, &err) == GP_OK);
    CHECK(gp_nd_stepper_run(st, Pq, 0, c->M, &err) == GP_OK);
    double nq = l1(q, n), nPq = l1(Pq, n);
    printf("||q|| %.4e  ||P q|| %.4e\n", nq, nPq);
    CHECK(nPq <= 1.5 * nq);
    for (int e = 5; e <= 6; e++) {
        double eps = pow(10.0, -e);
        for (long i = 0; i < n; i++)
            Pa[i] = c->p[i] + eps * q[i];
        CHECK(gp_nd_stepper_run(st, Pa, 0, c->M, &err) == GP_OK);
        for (long i = 0; i < n; i++)
            Pa[i] = (Pa[i] - Pp[i]) - eps * Pq[i];
        double rel = l1(Pa, n) / (eps * nPq);
        printf("eps %g: ||P(p + eps q) - P p - eps P q|| / (eps ||P q||) = %.3e\n", eps, rel);
        CHECK(rel <= 1e-2);
    }
    free(q), free(Pp), free(Pq), free(Pa);
    gp_nd_stepper_free(st);
}

static void test_steady(c5_case *c) {
    gp_error err;
    gp_steady_opts o;
    gp_steady_opts_default(&o);
    /* stepping: 40 periods, no acceleration */
    o.fallback_periods = 40;
    gp_nd_steady_info forty, acc;
    double *s40 = malloc(c->n * sizeof *s40), *sa = malloc(c->n * sizeof *sa);
    CHECK(s40 && sa);
    if (!s40 || !sa) {
        free(s40), free(sa);
        return;
    }
    memcpy(s40, c->p, c->n * sizeof *s40);
    CHECK(gp_nd_steady(&c->pb, c->T, &o, 0, s40, &forty, &err) == GP_OK);
    double bound = 10.0 * forty.start_residual * pow(0.8, 39);
    printf("stepping: residual %.3e after 1 period, %.3e after 40 (bound %.3e); mass ratio "
           "%.12f\n", forty.start_residual, forty.residual, bound, forty.mass_ratio);
    CHECK(forty.residual <= bound);
    CHECK(forty.mass_ratio <= 1.0);
    /* the acceleration */
    o.anderson_max = 60;
    o.fallback_periods = 0;
    memcpy(sa, c->p, c->n * sizeof *sa);
    CHECK(gp_nd_steady(&c->pb, c->T, &o, 10, sa, &acc, &err) == GP_OK);
    printf("Anderson (depth 10): %ld periods, residual %.3e, accelerated %d\n",
           acc.applications, acc.residual, acc.accelerated);
    CHECK(acc.accelerated == 1);
    CHECK(acc.residual <= 1e-10);
    /* stepping on to 1e-8 from the 40 periods, then the two densities (mass 1 each) */
    o.fallback_periods = 200;
    o.tol = 1e-8;
    CHECK(gp_nd_steady(&c->pb, c->T, &o, 0, s40, &forty, &err) == GP_OK);
    CHECK(forty.converged == 1);
    double cell = gp_nd_cell_volume(&c->pb.grid), d = 0;
    for (long i = 0; i < c->n; i++)
        d += fabs(sa[i] - s40[i]);
    d *= cell;
    printf("stepped to residual %.3e; L1 between the two densities %.3e\n", forty.residual, d);
    CHECK(d <= 1e-7);
    free(s40), free(sa);
}

int main(void) {
    c5_case c;
    memset(&c, 0, sizeof c);
    int ready = setup(&c);
    CHECK(ready);
    if (ready) {
        test_additive(&c);
        test_steady(&c);
    }
    gp_nd_free(c.p);
    gp_case_free(&c.cs);
    return gp_test_finish("test_nd_additive");
}
