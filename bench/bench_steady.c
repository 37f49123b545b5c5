/* Benchmark of the periodic steady state (docs/STEADY.md; steady.h): C3a (MODELS.md §2.2) at
 * its case grid and step (examples/c3a.ini: closed-form scheme, 50 x 36 cells of 2 x 2
 * Gauss points, dt = T/12), the steady density by gp_pi_steady against plain stepping from
 * the case's initial density until the same residual ||P p - lambda p||_1 / ||p||_1 <= 1e-10
 * (lambda: the period's mass ratio for stepping, lambda_1 for the solver; the box loses a
 * little probability every period, so lambda = 1 could never be reached), the stepping
 * residual checked after every period from the density one period before (no extra
 * application). Applications of P (one period each), wall and CPU time of the solve alone
 * (operators planned beforehand: both methods use the same ones) and with the planning,
 * the ratio stepping / solver. Variants: the defaults (Anderson acceleration of the
 * scheme's own period, depth 30, one stepped period as the start vector), other depths, a
 * start after ten stepped periods, and Arnoldi alone (anderson_depth 0: ARPACK, nev 2,
 * ncv 28 or 24, nev 4; for the spline with the rounds of frozen clipping after it).
 * `bench_steady K` runs the K-th case alone. Cases: C3a with the closed-form and the spline
 * scheme on the same cells, C3b (Omega = 0.75, two coexisting periodic solutions) with
 * both. Prints markdown. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/steady.h"
#include "timing.h"

typedef struct bcase {
    const char *name;
    const char *scheme;
    double omega, S0;
    int step; /* 1: measure plain stepping; 0: too long (thousands of periods): the Arnoldi
                 defaults only, with stepping's periods estimated from |lambda_2| */
} bcase;

typedef struct variant {
    const char *name;
    int nev, ncv, start, anderson; /* anderson: gp_steady_opts.anderson_depth (0: Arnoldi) */
} variant;

static gp_pi *make(const bcase *bc, double *T, gp_error *err) {
    gp_pi_problem pb;
    memset(&pb, 0, sizeof pb);
    pb.model = bench_c3a_model();
    pb.model.omega = bc->omega;
    pb.D = bench_two_pi * bc->S0;
    pb.x_lo = -1.8, pb.x_hi = 3.2, pb.cells_x = 50;
    pb.v_lo = -1.8, pb.v_hi = 1.8, pb.cells_v = 36;
    pb.points = 2;
    pb.mean_x = 1.1, pb.var_x = 0.04, pb.var_v = 0.04;
    gp_pi_opts o;
    gp_pi_opts_default(&o);
    snprintf(o.scheme, sizeof o.scheme, "%s", bc->scheme);
    *T = gp_model_period(&pb.model);
    o.dt = *T / 12.0;
    gp_pi *pi = NULL;
    if (gp_pi_create(&pi, &pb, &o, 0.0, err) != GP_OK)
        return NULL;
    return pi;
}

/* Plain stepping until the period residual is <= tol: periods, residual, wall and CPU
 * seconds of the solve */
static int stepping(gp_pi *pi, double tol, long *periods, double *res, double *wall, double *cpu,
                    gp_error *err) {
    int n = gp_pi_n_points(pi);
    const double *w = gp_pi_points_w(pi);
    double *prev = malloc((size_t)n * sizeof *prev);
    if (!prev)
        return 1;
    double w0 = bench_wall(), c0 = bench_cpu();
    *res = INFINITY;
    long k = 0;
    for (; k < 5000 && *res > tol; k++) {
        memcpy(prev, gp_pi_density(pi), (size_t)n * sizeof *prev);
        for (int s = 0; s < 12; s++)
            if (gp_pi_step(pi, err) != GP_OK) {
                free(prev);
                return 1;
            }
        const double *p = gp_pi_density(pi);
        double m0 = 0.0, m1 = 0.0, d = 0.0, l = 0.0;
        for (int i = 0; i < n; i++)
            m0 += w[i] * prev[i], m1 += w[i] * p[i];
        for (int i = 0; i < n; i++)
            d += w[i] * fabs(p[i] - m1 / m0 * prev[i]), l += w[i] * fabs(prev[i]);
        *res = d / l;
    }
    *wall = bench_wall() - w0;
    *cpu = bench_cpu() - c0;
    *periods = k;
    free(prev);
    return 0;
}

/* The Arnoldi defaults alone; stepping's periods from the start residual and |lambda_2|. */
static int run_estimated(const bcase *bc, double tol) {
    gp_error err;
    gp_error_clear(&err);
    double T;
    gp_pi *pa = make(bc, &T, &err);
    gp_steady_opts so;
    gp_steady_opts_default(&so);
    so.tol = tol;
    gp_steady_info info, alone;
    int n = pa ? gp_pi_n_points(pa) : 0;
    double *p0 = malloc((size_t)(n > 0 ? n : 1) * sizeof *p0);
    if (pa && p0)
        memcpy(p0, gp_pi_density(pa), (size_t)n * sizeof *p0);
    /* Arnoldi alone first (it plans the phases: both rows then exclude the planning) */
    gp_steady_opts sa = so;
    sa.anderson_depth = 0;
    if (!pa || !p0 || gp_pi_steady(pa, &sa, &alone, &err) != GP_OK ||
        gp_pi_set_density(pa, p0, &err) != GP_OK || gp_pi_steady(pa, &so, &info, &err) != GP_OK) {
        fprintf(stderr, "bench_steady: %s %s: %s\n", bc->name, bc->scheme, err.message);
        free(p0);
        gp_pi_free(pa);
        return 1;
    }
    gp_pi_stats st;
    gp_pi_get_stats(pa, &st);
    double a2 = info.n_lambda >= 2 ? hypot(info.lambda_re[1], info.lambda_im[1]) : NAN;
    printf("| %s, %s, %d points | plain stepping (estimated, not run) | about %.0f | | | | | | "
           "start residual %.3g, |lambda_2|^k |\n",
           bc->name, bc->scheme, gp_pi_n_points(pa), ceil(info.stepping_periods),
           info.start_residual);
    printf("| | defaults: Anderson, depth 30 | %ld | %.2g | %.3f | | | (%.1f in applications) | "
           "lambda_1 = %.9f, |lambda_2| = %.4f, gap %.3g |\n",
           info.applications, info.residual, info.seconds,
           ceil(info.stepping_periods) / (double)info.applications, info.lambda_re[0], a2,
           info.gap);
    double b2 = alone.n_lambda >= 2 ? hypot(alone.lambda_re[1], alone.lambda_im[1]) : NAN;
    printf("| | Arnoldi alone (anderson_depth 0) | %ld | %.2g | %.3f | | %.3f | (%.1f in "
           "applications) | lambda_1 = %.9f, |lambda_2| = %.4f, gap %.3g, %d rounds with the "
           "clipping pattern frozen%s |\n",
           alone.applications, alone.residual, alone.seconds - st.plan_seconds, alone.seconds,
           ceil(info.stepping_periods) / (double)alone.applications, alone.lambda_re[0], b2,
           alone.gap, alone.clip_rounds, alone.polished ? ", polished" : "");
    free(p0);
    gp_pi_free(pa);
    return 0;
}

static int run_case(const bcase *bc) {
    static const variant variants[] = {
        {"defaults: Anderson, depth 30 (start: 1 period)", 2, 0, 1, 30},
        {"Anderson, depth 10", 2, 0, 1, 10},
        {"Anderson, depth 20", 2, 0, 1, 20},
        {"Anderson, depth 30, start: 10 periods", 2, 0, 10, 30},
        {"Arnoldi alone (anderson_depth 0), nev 2, ncv 28", 2, 0, 1, 0},
        {"Arnoldi alone, nev 2, ncv 24", 2, 24, 1, 0},
        {"Arnoldi alone, nev 4, ncv 28", 4, 28, 1, 0},
    };
    const double tol = 1e-10;
    gp_error err;
    gp_error_clear(&err);
    double T;
    if (!bc->step)
        return run_estimated(bc, tol);
    /* stepping on its own engine, its phases planned first (one period on a scratch copy) */
    gp_pi *ps = make(bc, &T, &err);
    if (!ps) {
        fprintf(stderr, "bench_steady: %s: %s\n", bc->name, err.message);
        return 1;
    }
    int n = gp_pi_n_points(ps);
    double *p0 = malloc((size_t)n * sizeof *p0), *y = malloc((size_t)n * sizeof *y);
    double *work = malloc(2 * (size_t)n * sizeof *work);
    double w0 = bench_wall();
    if (gp_pi_apply_period(ps, gp_pi_density(ps), y, work, &err) != GP_OK) {
        fprintf(stderr, "bench_steady: %s: %s\n", bc->name, err.message);
        return 1;
    }
    double plan_s = bench_wall() - w0;
    long periods = 0;
    double res = NAN, solve_step = NAN, cpu_step = NAN;
    if (stepping(ps, tol, &periods, &res, &solve_step, &cpu_step, &err)) {
        fprintf(stderr, "bench_steady: %s stepping: %s\n", bc->name, err.message);
        gp_pi_free(ps);
        return 1;
    }
    printf("| %s, %s, %d points | plain stepping | %ld | %.2g | %.3f | %.3f | %.3f | 1 | |\n",
           bc->name, bc->scheme, n, periods, res, solve_step, cpu_step, solve_step + plan_s);
    gp_pi_free(ps);

    gp_pi *pa = make(bc, &T, &err);
    if (!pa) {
        fprintf(stderr, "bench_steady: %s: %s\n", bc->name, err.message);
        return 1;
    }
    memcpy(p0, gp_pi_density(pa), (size_t)n * sizeof *p0);
    /* plan every phase first (one period on a scratch copy): the variants share them */
    w0 = bench_wall();
    if (gp_pi_apply_period(pa, p0, y, work, &err) != GP_OK) {
        fprintf(stderr, "bench_steady: %s: %s\n", bc->name, err.message);
        return 1;
    }
    double plan_a = bench_wall() - w0;
    for (size_t v = 0; v < sizeof variants / sizeof variants[0]; v++) {
        gp_steady_opts so;
        gp_steady_opts_default(&so);
        so.tol = tol;
        so.nev = variants[v].nev;
        so.ncv = variants[v].ncv;
        so.start_periods = variants[v].start;
        so.anderson_depth = variants[v].anderson;
        gp_steady_info info;
        double c0 = bench_cpu();
        if (gp_pi_set_density(pa, p0, &err) != GP_OK || gp_pi_steady(pa, &so, &info, &err) != GP_OK) {
            fprintf(stderr, "bench_steady: %s %s: %s\n", bc->name, variants[v].name, err.message);
            continue;
        }
        double cpu = bench_cpu() - c0;
        double a2 = info.n_lambda >= 2 ? hypot(info.lambda_re[1], info.lambda_im[1]) : NAN;
        printf("| | %s | %ld | %.2g | %.3f | %.3f | %.3f | %.2f (%.2f in applications) | "
               "lambda_1 = %.9f, |lambda_2| = %.4f, gap %.3g%s%s%s |\n",
               variants[v].name, info.applications, info.residual, info.seconds, cpu,
               info.seconds + plan_a, cpu_step / cpu,
               (double)periods / (double)info.applications, info.lambda_re[0], a2, info.gap,
               info.fell_back ? ", fell back" : "", info.period2 ? ", period 2T" : "",
               info.accelerated ? "" : info.clip_rounds ? ", rounds with the clipping pattern frozen" : "");
    }
    free(p0);
    free(y);
    free(work);
    gp_pi_free(pa);
    return 0;
}

int main(int argc, char **argv) {
    int only = argc > 1 ? atoi(argv[1]) : 0; /* bench_steady K: the K-th case alone (1..4) */
    static const bcase cases[] = {
        {"C3a", "closed-form", 0.85, 0.0009, 1},
        {"C3a", "spline", 0.85, 0.0009, 1},
        {"C3b", "closed-form", 0.75, 0.0004, 1},
        {"C3b", "spline", 0.75, 0.0004, 1},
    };
    printf("### Periodic steady state: Anderson acceleration and Arnoldi (ARPACK) vs plain stepping to residual 1e-10\n\n");
    printf("50 x 36 cells, dt = T/12; threads: OpenMP default. Applications: of the one-period "
           "operator P (12 steps each); solve: wall seconds with the operators already planned; "
           "solve CPU: the same in processor time over all threads; + planning: wall seconds with "
           "the planning of the 12 phase operators (the same for both); ratio: stepping's solve "
           "CPU time / this one (and stepping's periods / applications).\n\n");
    printf("| case | method | applications | residual | solve s | solve CPU s | + planning s | "
           "ratio | notes |\n");
    printf("|---|---|---|---|---|---|---|---|---|\n");
    int rc = 0;
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++)
        if (only <= 0 || (size_t)only == c + 1)
            rc |= run_case(&cases[c]);
    printf("\n");
    return rc;
}
