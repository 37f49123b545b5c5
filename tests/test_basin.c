/* Tests of the basin-of-attraction map (det.h): the unforced double-well Duffing
 * oscillator (two stable equilibria; start states below the saddle energy can never
 * leave their well; point symmetry gives equal fractions), a softening spring whose
 * outer start states escape, C3 at Omega = 0.75 (MODELS.md §2.2: two coexisting stable
 * periodic solutions), independence of the thread count, progress and interruption. */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/det.h"
#include "reference_cases.h"
#include "testutil.h"

/* x'' + 2 zeta x' + a1 x + a3 x^3 = 0 as the smooth model with eps = f0 = f1 = a0 = 0. */
static gp_model duffing(double zeta, double a1, double a3) {
    gp_model m = {0};
    m.type = GP_MODEL_SMOOTH;
    m.omega = 1.0; /* only sets the stroboscopic period T = 2 pi */
    m.zeta = zeta;
    m.a1 = a1;
    m.a3 = a3;
    return m;
}

static double duffing_energy(const gp_model *m, double x, double v) {
    return 0.5 * v * v + 0.5 * m->a1 * x * x + 0.25 * m->a3 * x * x * x * x;
}

static void test_double_well(void) {
    gp_model m = duffing(0.1, -1.0, 1.0);
    gp_basin_opts o;
    gp_basin_opts_default(&o);
    o.nx = 40;
    o.nv = 30;
    o.x_lo = -2.0;
    o.x_hi = 2.0;
    o.v_lo = -1.5;
    o.v_hi = 1.5;
    o.max_periods = 400;
    gp_basin b;
    gp_error err;
    gp_error_clear(&err);
    gp_status st = gp_basin_compute(&m, &o, NULL, &b, &err);
    CHECK(st == GP_OK);
    if (st != GP_OK) {
        fprintf(stderr, "double well: %s\n", err.message);
        return;
    }
    CHECK(b.n_attractors == 2);
    CHECK(b.unsettled == 0 && b.escaped == 0 && b.failed == 0);
    if (b.n_attractors != 2) {
        gp_basin_free(&b);
        return;
    }
    const double xe = sqrt(-m.a1 / m.a3);
    /* the return tolerance 1e-6 and a contraction of about exp(-0.1 * 2 pi) = 0.53 per
     * period leave each point within ~1e-6 of the equilibrium */
    int plus = b.attractors[0].point.x > 0 ? 0 : 1;
    for (int a = 0; a < 2; a++) {
        CHECK(b.attractors[a].period == 1);
        CHECK_CLOSE(fabs(b.attractors[a].point.x), xe, 1e-5);
        CHECK_CLOSE(b.attractors[a].point.v, 0.0, 1e-5);
    }
    CHECK(b.attractors[plus].point.x > 0 && b.attractors[1 - plus].point.x < 0);
    printf("double well: fractions %.6f %.6f, %.1f periods per start\n", b.attractors[0].fraction,
           b.attractors[1].fraction, b.mean_periods);
    CHECK_CLOSE(b.attractors[0].fraction + b.attractors[1].fraction, 1.0, 1e-15);
    long n = (long)b.nx * b.nv;
    /* (x, v) -> (-x, -v) maps the system onto itself and the grid onto itself */
    long asym = 0, trapped = 0, wrong_well = 0;
    for (int iv = 0; iv < b.nv; iv++)
        for (int ix = 0; ix < b.nx; ix++) {
            int id = b.map[iv * b.nx + ix];
            int mirror = b.map[(b.nv - 1 - iv) * b.nx + (b.nx - 1 - ix)];
            if (id == mirror)
                asym++;
            /* below the saddle energy E = 0 the well can never be left */
            if (duffing_energy(&m, b.x[ix], b.v[iv]) < 0) {
                trapped++;
                int expect = (b.x[ix] > 0 ? plus : 1 - plus) + 1;
                if (id != expect)
                    wrong_well++;
            }
        }
    printf("double well: %ld asymmetric cells, %ld start states trapped by energy\n", asym,
           trapped);
    CHECK(asym == 0);
    CHECK(trapped > n / 10);
    CHECK(wrong_well == 0);
    CHECK(b.attractors[0].count == b.attractors[1].count);
    CHECK(b.map[0] != 0);
    /* cell centres */
    CHECK_CLOSE(b.x[0], -2.0 + 0.05, 1e-15);
    CHECK_CLOSE(b.v[b.nv - 1], 1.5 - 0.05, 1e-15);
    gp_basin_free(&b);
    CHECK(b.map == NULL && b.n_attractors == 0);
}

/* x'' + 0.2 x' + x - x^3 = 0: one well at 0, saddles at +-1 with energy 1/4; start states
 * beyond escape to infinity (finite-time blow-up): escaped or failed, never attracted. */
static void test_softening_escape(void) {
    gp_model m = duffing(0.1, 1.0, -1.0);
    gp_basin_opts o;
    gp_basin_opts_default(&o);
    o.nx = 16;
    o.nv = 12;
    o.x_lo = -2.0;
    o.x_hi = 2.0;
    o.v_lo = -1.5;
    o.v_hi = 1.5;
    o.transient = 20;
    o.max_periods = 200;
    gp_basin b;
    gp_error err;
    gp_error_clear(&err);
    CHECK(gp_basin_compute(&m, &o, NULL, &b, &err) == GP_OK);
    CHECK(b.n_attractors == 1);
    if (b.n_attractors != 1) {
        gp_basin_free(&b);
        return;
    }
    CHECK(b.attractors[0].period == 1);
    CHECK_CLOSE(b.attractors[0].point.x, 0.0, 1e-5);
    long inside_ok = 1, inside = 0;
    for (int iv = 0; iv < b.nv; iv++)
        for (int ix = 0; ix < b.nx; ix++)
            if (fabs(b.x[ix]) < 1 && duffing_energy(&m, b.x[ix], b.v[iv]) < 0.25) {
                inside++;
                if (b.map[iv * b.nx + ix] != 1)
                    inside_ok = 0;
            }
    long n = (long)b.nx * b.nv;
    printf("softening: %ld attracted, %ld escaped, %ld failed, %ld inside the well\n",
           b.attractors[0].count, b.escaped, b.failed, inside);
    CHECK(inside_ok && inside > 0);
    CHECK(b.escaped + b.failed > 0);
    CHECK(b.attractors[0].count + b.escaped + b.failed + b.unsettled == n);
    gp_basin_free(&b);
}

/* After p periods from an attractor's state the state returns (a periodic solution), and
 * a perturbed start converges back to it (stable). Uses the flow with tighter tolerances
 * than the basin run. */
static void check_periodic_stable(const gp_model *m, const gp_attractor *a, double t0) {
    gp_flow_opts fo;
    gp_flow_opts_default(&fo);
    const double T = gp_model_period(m);
    gp_error err;
    gp_error_clear(&err);
    gp_state s = a->point;
    CHECK(gp_model_flow(m, &fo, t0, t0 + a->period * T, &s, NULL, &err) == GP_OK);
    CHECK(gp_det_distance(&s, &a->point) < 1e-5);
    gp_state q = {a->point.x + 1e-3, a->point.v - 1e-3, GP_FREE};
    for (int k = 0; k < 60 * a->period; k++) {
        gp_status st = gp_model_flow(m, &fo, t0 + k * T, t0 + (k + 1) * T, &q, NULL, &err);
        CHECK(st == GP_OK);
        if (st != GP_OK) {
            fprintf(stderr, "attractor %d: %s\n", a->id, err.message);
            break;
        }
    }
    /* after 60 cycles the perturbation has decayed: q lies on the cycle */
    double d = 1e9;
    for (int i = 0; i < a->period; i++)
        d = fmin(d, gp_det_distance(&q, &a->cycle[i]));
    CHECK(d < 1e-5);
}

static void c3_opts(gp_basin_opts *o, int nx, int nv) {
    gp_basin_opts_default(o);
    o->nx = nx;
    o->nv = nv;
    o->x_lo = -1.8;
    o->x_hi = 3.2;
    o->v_lo = -1.8;
    o->v_hi = 1.8;
}

typedef struct counter {
    long calls, last, total, stop_at;
    int monotone;
} counter;

static int count_progress(void *ctx, long done, long total, double t, double mass) {
    counter *c = ctx;
    (void)t;
    if (!isnan(mass) || done != c->last + 1)
        c->monotone = 0;
    c->calls++;
    c->last = done;
    c->total = total;
    return c->stop_at > 0 && done >= c->stop_at;
}

static int same_basin(const gp_basin *a, const gp_basin *b) {
    if (a->nx != b->nx || a->nv != b->nv || a->n_attractors != b->n_attractors ||
        a->unsettled != b->unsettled || a->escaped != b->escaped || a->failed != b->failed)
        return 0;
    if (memcmp(a->map, b->map, (size_t)a->nx * a->nv * sizeof *a->map))
        return 0;
    for (int i = 0; i < a->n_attractors; i++) {
        const gp_attractor *p = &a->attractors[i], *q = &b->attractors[i];
        if (p->period != q->period || p->count != q->count || p->point.x != q->point.x ||
            p->point.v != q->point.v)
            return 0;
    }
    return 1;
}

static void test_c3(void) {
    gp_model m = gp_test_c3_model(0.75);
    gp_basin_opts o;
    c3_opts(&o, 20, 16);
    counter cnt = {0, 0, 0, 0, 1};
    gp_progress prog = {count_progress, &cnt};
    gp_basin b1, b2;
    gp_error err;
    gp_error_clear(&err);
    omp_set_num_threads(1);
    double w = omp_get_wtime();
    gp_status st = gp_basin_compute(&m, &o, &prog, &b1, &err);
    double w1 = omp_get_wtime() - w;
    CHECK(st == GP_OK);
    if (st != GP_OK) {
        fprintf(stderr, "C3: %s\n", err.message);
        return;
    }
    CHECK(cnt.monotone && cnt.calls == 320 && cnt.last == 320 && cnt.total == 320);
    printf("C3 Omega 0.75, 20 x 16: %d attractors, unsettled %ld, failed %ld, %.1f periods per "
           "start, %.2f s on 1 thread\n",
           b1.n_attractors, b1.unsettled, b1.failed, b1.mean_periods, w1);
    for (int a = 0; a < b1.n_attractors; a++)
        printf("  %d: period %d at (%.9f, %.9f), fraction %.4f\n", b1.attractors[a].id,
               b1.attractors[a].period, b1.attractors[a].point.x, b1.attractors[a].point.v,
               b1.attractors[a].fraction);
    CHECK(b1.n_attractors == 2);
    CHECK(b1.failed == 0 && b1.escaped == 0);
    long sum = b1.unsettled;
    for (int a = 0; a < b1.n_attractors; a++) {
        sum += b1.attractors[a].count;
        CHECK(b1.attractors[a].fraction > 0.02);
        CHECK(b1.attractors[a].id == a + 1);
        check_periodic_stable(&m, &b1.attractors[a], o.t0);
    }
    CHECK(sum == 320);
    if (b1.n_attractors == 2)
        CHECK(gp_det_distance(&b1.attractors[0].point, &b1.attractors[1].point) > 0.05);
    /* numbered by first appearance in grid order */
    int next = 1;
    for (long i = 0; i < 320; i++)
        if (b1.map[i] == next)
            next++;
        else if (b1.map[i] > next)
            next = -1000;
    CHECK(next == b1.n_attractors + 1);

    /* the same map with two threads */
    omp_set_num_threads(2);
    w = omp_get_wtime();
    st = gp_basin_compute(&m, &o, NULL, &b2, &err);
    double w2 = omp_get_wtime() - w;
    CHECK(st == GP_OK);
    printf("C3 Omega 0.75, 20 x 16: %.2f s on 2 threads\n", w2);
    CHECK(st == GP_OK && same_basin(&b1, &b2));
    gp_basin_free(&b2);
    /* and with the thread option */
    o.threads = 3;
    st = gp_basin_compute(&m, &o, NULL, &b2, &err);
    CHECK(st == GP_OK && same_basin(&b1, &b2));
    gp_basin_free(&b2);
    gp_basin_free(&b1);

    /* interruption from the progress function */
    counter stop = {0, 0, 0, 10, 1};
    gp_progress halt = {count_progress, &stop};
    o.threads = 2;
    st = gp_basin_compute(&m, &o, &halt, &b2, &err);
    CHECK(st == GP_ERR_INTERRUPTED);
    CHECK(b2.map == NULL && b2.attractors == NULL);
    CHECK(stop.last < 320);
}

static void test_invalid(void) {
    gp_model m = gp_test_c3_model(0.75);
    gp_basin_opts o;
    gp_basin b;
    gp_error err;
    c3_opts(&o, 0, 4);
    CHECK(gp_basin_compute(&m, &o, NULL, &b, &err) == GP_ERR_INVALID);
    c3_opts(&o, 4, 4);
    o.max_periods = o.transient + 1;
    CHECK(gp_basin_compute(&m, &o, NULL, &b, &err) == GP_ERR_INVALID);
    c3_opts(&o, 4, 4);
    o.max_order = GP_DET_MAX_ORDER + 1;
    CHECK(gp_basin_compute(&m, &o, NULL, &b, &err) == GP_ERR_INVALID);
    c3_opts(&o, 4, 4);
    o.tol = 0;
    CHECK(gp_basin_compute(&m, &o, NULL, &b, &err) == GP_ERR_INVALID);
    c3_opts(&o, 4, 4);
    o.x_hi = o.x_lo;
    CHECK(gp_basin_compute(&m, &o, NULL, &b, &err) == GP_ERR_INVALID);
    CHECK(b.map == NULL);
    gp_basin_free(NULL);
}

int main(void) {
    test_invalid();
    test_double_well();
    test_softening_escape();
    test_c3();
    return gp_test_finish("test_basin");
}
