/* Benchmark of the split scheme (MODELS.md §3.6, docs/NDIM.md §11) against the spline
 * scheme (MODELS.md §3.4) in the same run, on the double-well Duffing oscillator of
 * docs/SPLINE.md, "Accuracy" (x'' + x' - x + 0.25 x^3 = xi, D = 1, box [-4, 4]^2, exact
 * stationary density): from the Gaussian (0, 0), (1, 0.5) to t = 22.5 (where the spline's
 * own stationarity test stops), 1 thread. L1 = int |p - p_exact| over the box by 4 x 4
 * Gauss-Legendre points per cell on each scheme's interpolant (both normalised), as
 * bench_spline and test_spline_duffing measure it; mass = the node sum times the cell
 * (split) or the spline's integral, relative to the start's.
 * Rows: one step (wall and CPU, averaged over the run, planning excluded), the whole run
 * (planning included), and their ratios split / spline measured here.
 * `bench_split --study` adds the table of L1 and mass against the grid and the step, and
 * the composition (ABOBA as the scheme uses it, BAOAB) and the full-flow estimate of
 * docs/NDIM.md §11. Prints markdown. */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "gearpi/grid.h"
#include "gearpi/nd_split.h"
#include "gearpi/pi.h"
#include "pi/engine/method.h"
#include "pi/spline/spline_engine.h"
#include "pi/split/split_engine.h"
#include "pi/split/split_spline.h"
#include "nd/quintic.h"

static double exact_unnormalised(double x, double v) {
    return exp(-2.0 * (0.5 * v * v - 0.5 * x * x + x * x * x * x / 16.0));
}

static double cpu_seconds(void) {
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static double exact_mass(void) {
    double gx[10], gw[10], sx = 0.0;
    gp_gauss_legendre(10, gx, gw, NULL);
    for (int i = 0; i < 400; i++)
        for (int a = 0; a < 10; a++) {
            double x = -4.0 + (i + 0.5) * 0.02 + 0.01 * gx[a];
            sx += 0.01 * gw[a] * exp(x * x - x * x * x * x / 8.0);
        }
    return sx * sqrt(3.14159265358979323846) * erf(4.0);
}

typedef struct row {
    double l1, mass, mass_dev, step_wall, step_cpu, run_wall, run_cpu, t;
    long steps;
    int passes;
} row;

/* The interpolant of scheme `scheme` in engine pi: value at (x, v) from prepared data. */
typedef struct interp {
    const gp_spline *s;
    const gp_nd_grid *g;
    double *c;
} interp;

static void interp_make(gp_pi *pi, interp *it) {
    memset(it, 0, sizeof *it);
    const double *p = gp_pi_density(pi);
    if ((it->s = gp_spline_of(pi))) {
        it->c = malloc(sizeof(double) * (size_t)gp_spline_work_size(it->s));
        const double *c = gp_spline_coefficients(it->s, p, it->c);
        if (c != it->c)
            memcpy(it->c, c, sizeof(double) * (size_t)gp_spline_work_size(it->s));
    } else {
        it->g = gp_split_grid_of(pi);
        it->c = malloc(sizeof(double) * (size_t)gp_split_coefficient_count(it->g));
        gp_split_coefficients(it->g, p, it->c);
    }
}

static double interp_value(const interp *it, double x, double v) {
    return it->s ? gp_spline_value(it->s, it->c, x, v) : gp_split_value(it->g, it->c, x, v);
}

static double mass_of(gp_pi *pi) {
    double m = 0.0;
    const double *p = gp_pi_density(pi), *w = gp_pi_points_w(pi);
    for (int i = 0; i < gp_pi_n_points(pi); i++)
        m += w[i] * p[i];
    return m;
}

/* The whole run, nothing else timed: create (and plan), step to t_end; seconds. */
static int run_plain(const gp_pi_problem *pb, const gp_pi_opts *o, double t_end, double *wall,
                     double *cpu) {
    gp_pi *pi = NULL;
    gp_error err;
    double w0 = omp_get_wtime(), c0 = cpu_seconds();
    if (gp_pi_create(&pi, pb, o, 0.0, &err) != GP_OK)
        return 0;
    long steps = lround(t_end / o->dt);
    for (long k = 0; k < steps; k++)
        if (gp_pi_step(pi, &err) != GP_OK) {
            gp_pi_free(pi);
            return 0;
        }
    *wall = omp_get_wtime() - w0;
    *cpu = cpu_seconds() - c0;
    gp_pi_free(pi);
    return 1;
}

static int run(const char *scheme, int cells, double dt, double t_end, int threads, row *out) {
    gp_model m = {0};
    m.type = GP_MODEL_SMOOTH;
    m.omega = 1.0;
    m.zeta = 0.5;
    m.a1 = -1.0;
    m.a3 = 0.25;
    gp_pi_problem pb = {.model = m, .D = 1.0, .x_lo = -4, .x_hi = 4, .v_lo = -4, .v_hi = 4,
                        .cells_x = cells, .cells_v = cells, .var_x = 1.0, .var_v = 0.5};
    gp_pi_opts o;
    gp_pi_opts_default(&o);
    snprintf(o.scheme, sizeof o.scheme, "%s", scheme);
    o.dt = dt;
    o.threads = threads;
    gp_flow_opts_default(&o.flow);
    gp_pi *pi = NULL;
    gp_error err;
    if (!run_plain(&pb, &o, t_end, &out->run_wall, &out->run_cpu)) {
        fprintf(stderr, "bench_split: the run of %s failed\n", scheme);
        return 0;
    }
    if (gp_pi_create(&pi, &pb, &o, 0.0, &err) != GP_OK) {
        fprintf(stderr, "bench_split: %s\n", err.message);
        return 0;
    }
    if (gp_spline_of(pi)) { /* the spline's start as bench_spline (its node Gaussian) */
        const gp_spline *s = gp_spline_of(pi);
        double *p = malloc(sizeof(double) * (size_t)gp_spline_n_nodes(s));
        gp_spline_gaussian(s, 0.0, 0.0, 1.0, 0.5, p);
        gp_pi_set_density(pi, p, &err);
        free(p);
    }
    double m0 = mass_of(pi), dev = 0.0;
    long steps = lround(t_end / dt);
    double ws = 0.0, cs = 0.0;
    for (long k = 0; k < steps; k++) {
        double a = omp_get_wtime(), b = cpu_seconds();
        if (gp_pi_step(pi, &err) != GP_OK) {
            fprintf(stderr, "bench_split: %s\n", err.message);
            gp_pi_free(pi);
            return 0;
        }
        if (k > 0) { /* the first step plans the phase */
            ws += omp_get_wtime() - a;
            cs += cpu_seconds() - b;
        }
        double mk = mass_of(pi) / m0 - 1.0;
        if (fabs(mk) > fabs(dev))
            dev = mk;
    }
    out->step_wall = ws / (double)(steps - 1);
    out->step_cpu = cs / (double)(steps - 1);
    out->steps = steps;
    out->t = steps * dt;
    out->mass = mass_of(pi) / m0;
    out->mass_dev = dev;
    out->passes = gp_split_passes_of(pi);
    double Z = exact_mass(), mass = mass_of(pi);
    interp it;
    interp_make(pi, &it);
    double g4[4], w4[4], h = 8.0 / cells, l1 = 0.0;
    gp_gauss_legendre(4, g4, w4, NULL);
    for (int i = 0; i < cells; i++)
        for (int a = 0; a < 4; a++)
            for (int j = 0; j < cells; j++)
                for (int b = 0; b < 4; b++) {
                    double x = -4.0 + (i + 0.5) * h + 0.5 * h * g4[a];
                    double v = -4.0 + (j + 0.5) * h + 0.5 * h * g4[b];
                    l1 += 0.25 * h * h * w4[a] * w4[b] *
                          fabs(interp_value(&it, x, v) / mass - exact_unnormalised(x, v) / Z);
                }
    out->l1 = l1;
    free(it.c);
    gp_pi_free(pi);
    return 1;
}

/* ---- the full-flow step, for the comparison of docs/NDIM.md §11 ----
 * Strang between the deterministic flow and the noise: the exact flow over h/2 to each
 * node's departure point (gp_model_flow backwards, planned once: the Duffing system is
 * autonomous), the 2-D tensor quintic interpolation there (36 taps per node, times the
 * flow's Jacobian e^{c h/2}), the noise as one 1-D Gaussian convolution along v over h, the
 * flow over h/2 again. */
typedef struct stencil {
    int ix, iv;           /* first coefficient (padded indices), -1: outside */
    double wx[6], wv[6];
} stencil;

static void flow_apply(const gp_nd_grid *g, const stencil *st, const double *coef, double gain,
                       double *out) {
    int mx = g->n[0] + 2 * GP_SPLIT_PAD;
    for (long i = 0; i < g->size; i++) {
        const stencil *q = &st[i];
        if (q->ix < 0) {
            out[i] = 0.0;
            continue;
        }
        double sum = 0.0;
        for (int b = 0; b < 6; b++) {
            const double *c = coef + (long)(q->iv + b) * mx + q->ix;
            double row = q->wx[0] * c[0] + q->wx[1] * c[1] + q->wx[2] * c[2] + q->wx[3] * c[3] +
                         q->wx[4] * c[4] + q->wx[5] * c[5];
            sum += q->wv[b] * row;
        }
        out[i] = gain * sum;
    }
}

static int full_flow(int cells, double dt, double t_end, row *out) {
    gp_model m = {0};
    m.type = GP_MODEL_SMOOTH;
    m.omega = 1.0, m.zeta = 0.5, m.a1 = -1.0, m.a3 = 0.25;
    double lo[2] = {-4, -4}, hi[2] = {4, 4};
    int n[2] = {cells + 1, cells + 1};
    gp_nd_grid g;
    gp_error err;
    gp_nd_grid_init(&g, 2, lo, hi, n, &err);
    double w0 = omp_get_wtime(), c0 = cpu_seconds();
    stencil *st = malloc(sizeof *st * (size_t)g.size);
    int mx = n[0] + 2 * GP_SPLIT_PAD, mv = n[1] + 2 * GP_SPLIT_PAD;
    gp_flow_opts fo;
    gp_flow_opts_default(&fo);
    fo.rtol = 1e-10, fo.atol = 1e-12;
    for (long i = 0; i < g.size; i++) {
        gp_state z = {gp_nd_coord(&g, 0, i % n[0]), gp_nd_coord(&g, 1, i / n[0]), GP_FREE};
        gp_model_flow(&m, &fo, 0.5 * dt, 0.0, &z, NULL, &err);
        double ux = (z.x - lo[0]) / g.h[0], uv = (z.v - lo[1]) / g.h[1];
        double fx = floor(ux), fv = floor(uv);
        st[i].ix = (int)fx - 2 + GP_SPLIT_PAD, st[i].iv = (int)fv - 2 + GP_SPLIT_PAD;
        if (st[i].ix < 0 || st[i].iv < 0 || st[i].ix + 6 > mx || st[i].iv + 6 > mv)
            st[i].ix = -1; /* the departure lies beyond the kept coefficients: zero */
        gp_nd_weights5(ux - fx, st[i].wx);
        gp_nd_weights5(uv - fv, st[i].wv);
    }
    /* the noise: a plan of the OU block alone with no drift, one convolution along v */
    gp_nd_split_model nm;
    memset(&nm, 0, sizeof nm);
    nm.lin.d = 2;
    nm.lin.B[3] = 1.0;
    nm.lin.ou[1] = 1;
    gp_nd_split *noise = NULL;
    if (gp_nd_split_plan(&noise, &g, &nm, dt, 1, &err) != GP_OK) {
        fprintf(stderr, "bench_split: %s\n", err.message);
        return 0;
    }
    double *p = malloc(sizeof(double) * (size_t)g.size), *q = malloc(sizeof(double) * (size_t)g.size);
    double *coef = malloc(sizeof(double) * (size_t)gp_split_coefficient_count(&g));
    double cov[4] = {1.0, 0.0, 0.0, 0.5}, mean[2] = {0, 0};
    gp_nd_gaussian(&g, mean, cov, p, 1, &err);
    double cell = g.h[0] * g.h[1], m0 = 0.0, gain = exp(0.5 * dt * 2.0 * m.zeta), dev = 0.0;
    for (long i = 0; i < g.size; i++)
        m0 += cell * p[i];
    long steps = lround(t_end / dt);
    double ws = 0.0, cs = 0.0;
    for (long k = 0; k < steps; k++) {
        double a = omp_get_wtime(), b = cpu_seconds();
        gp_split_coefficients(&g, p, coef);
        flow_apply(&g, st, coef, gain, q);
        gp_nd_split_step(noise, NULL, q, &err);
        gp_split_coefficients(&g, q, coef);
        flow_apply(&g, st, coef, gain, p);
        ws += omp_get_wtime() - a;
        cs += cpu_seconds() - b;
        double mk = 0.0;
        for (long i = 0; i < g.size; i++)
            mk += cell * p[i];
        if (fabs(mk / m0 - 1.0) > fabs(dev))
            dev = mk / m0 - 1.0;
    }
    out->run_wall = omp_get_wtime() - w0;
    out->run_cpu = cpu_seconds() - c0;
    out->step_wall = ws / steps;
    out->step_cpu = cs / steps;
    out->steps = steps;
    double mass = 0.0;
    for (long i = 0; i < g.size; i++)
        mass += cell * p[i];
    out->mass = mass / m0;
    out->mass_dev = dev;
    gp_split_coefficients(&g, p, coef);
    double Z = exact_mass(), g4[4], w4[4], h = 8.0 / cells, l1 = 0.0;
    gp_gauss_legendre(4, g4, w4, NULL);
    for (int i = 0; i < cells; i++)
        for (int a = 0; a < 4; a++)
            for (int j = 0; j < cells; j++)
                for (int b = 0; b < 4; b++) {
                    double x = -4.0 + (i + 0.5) * h + 0.5 * h * g4[a];
                    double v = -4.0 + (j + 0.5) * h + 0.5 * h * g4[b];
                    l1 += 0.25 * h * h * w4[a] * w4[b] *
                          fabs(gp_split_value(&g, coef, x, v) / mass - exact_unnormalised(x, v) / Z);
                }
    out->l1 = l1;
    gp_nd_split_free(noise);
    free(st);
    free(p);
    free(q);
    free(coef);
    return 1;
}

static void print_row(const char *scheme, int cells, double dt, int threads, const row *r) {
    printf("| %s | %d x %d | %g | %d | %ld | %.3g | %+.2e | %+.2e | %.1f | %.1f | %.3f | %.3f |\n",
           scheme, cells + 1, cells + 1, dt, threads, r->steps, r->l1, r->mass - 1.0,
           r->mass_dev, 1e6 * r->step_wall, 1e6 * r->step_cpu, r->run_wall, r->run_cpu);
    fflush(stdout);
}

int main(int argc, char **argv) {
    int study = argc > 1 && !strcmp(argv[1], "--study");
    const double t_end = 22.5;
    printf("## Split against spline (bench_split): 2-D Duffing to t = %g, 1 thread\n\n", t_end);
    printf("Double-well Duffing of docs/SPLINE.md (box [-4, 4]^2, D = 1) from the Gaussian "
           "(0, 0), (1, 0.5). L1 against the exact stationary density (4 x 4 Gauss points per "
           "cell on the interpolant, both normalised); mass: at the end and its largest "
           "deviation over the run, relative to the start. Per step: averaged over the run "
           "(the first step, which plans, excluded). Run: the whole run, planning included, in a run of its own (nothing else timed or measured). "
           "Targets: split L1 <= 4e-5 at 81 x 81, one step <= 60 us, the run <= 1/3 of the "
           "spline's at its 6.5e-5.\n\n");
    printf("| scheme | nodes | dt | threads | steps | L1 | mass - 1 | max dev | us/step wall | "
           "us/step CPU | run s wall | run s CPU |\n");
    printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    row sp, sl;
    if (!run("spline", 80, 0.025, t_end, 1, &sp))
        return 1;
    print_row("spline", 80, 0.025, 1, &sp);
    if (!run("split", 80, 0.01125, t_end, 1, &sl))
        return 1;
    print_row("split", 80, 0.01125, 1, &sl);
    printf("\nRatios split / spline in this run: one step %.3f (CPU %.3f), the whole run %.3f "
           "(CPU %.3f); split passes per step: %d.\n",
           sl.step_wall / sp.step_wall, sl.step_cpu / sp.step_cpu, sl.run_wall / sp.run_wall,
           sl.run_cpu / sp.run_cpu, sl.passes);
    if (study) {
        printf("\n### The full-flow step (exact flow to each node's departure point, 2-D "
               "interpolation, the noise as a 1-D pass), 81 x 81, 1 thread\n\n");
        printf("| scheme | nodes | dt | threads | steps | L1 | mass - 1 | max dev | us/step wall | "
               "us/step CPU | run s wall | run s CPU |\n");
        printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
        double fdt[3] = {0.05, 0.025, 0.0125};
        for (int q = 0; q < 3; q++) {
            row r;
            if (!full_flow(80, fdt[q], t_end, &r))
                return 1;
            print_row("full flow", 80, fdt[q], 1, &r);
        }
        printf("\n### L1 and mass against the grid and the step (split, 1 thread)\n\n");
        printf("| scheme | nodes | dt | threads | steps | L1 | mass - 1 | max dev | us/step wall | "
               "us/step CPU | run s wall | run s CPU |\n");
        printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
        int cells[3] = {60, 80, 120};
        double dts[5] = {0.05, 0.025, 0.0125, 0.00625, 0.003125};
        for (int g = 0; g < 3; g++)
            for (int q = 0; q < 5; q++) {
                row r;
                if (!run("split", cells[g], dts[q], t_end, 1, &r))
                    return 1;
                print_row("split", cells[g], dts[q], 1, &r);
            }
    }
    return 0;
}
