/* The random response at one point of a sweep of a d-dimensional case (sweep.h,
 * gp_sweep_nd_eval; docs/SWEEP.md, "d-dimensional cases"): the density at phase 0 is the
 * periodic steady state of the engine's period map (nd_steady.h, method steady) or, when
 * that is not asked for, does not converge or the grid lets the period map gain mass, the
 * case's [initial] density stepped (nd_run.h) to the first phase-0 time at or after its
 * [time] end; then one period more, with an output at each of that period's M = T/dt
 * steps; the statistics of each output (moments, the 1-D marginal of x_i for the regions,
 * the 2-D marginal of (x_i, v_i) for the mesh force) are averaged over the M outputs, one
 * at each phase: the trapezoidal rule of a periodic function. The record says which
 * (stepped, residual, mass_ratio). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/case.h"
#include "gearpi/nd_run.h"
#include "gearpi/nd_steady.h"
#include "gearpi/steady.h"
#include "gearpi/sweep.h"
#include "sweep/sweep_impl.h"

#define TWO_PI 6.283185307179586476925286766559
#define SWITCH_TOL 1e-9 /* an output this close (in phase) to a stiffness switch is on it */
/* The memory the steady state's acceleration may take (its depth is cut to it; as the
 * command line's default when no limit is known). */
#define STEADY_BUDGET (1024.0 * 1024.0 * 1024.0)
/* A period map that keeps more than 1 + MASS_GAIN of the mass is not a probability map:
 * the grid is too coarse (the interpolation overshoots where the density is narrow), and
 * its eigenvector is no steady state. */
#define MASS_GAIN 1e-3

const char *const gp_sweep_nd_record_names[GP_SWEEP_ND_REC_COUNT] = {
    "mass",
    "mean_x1", "rms_x1", "sd_x1", "mean_v1", "rms_v1", "sd_v1", "mean_load1", "rms_load1",
    "p_back1", "p_separated1", "p_drive1",
    "mean_x2", "rms_x2", "sd_x2", "mean_v2", "rms_v2", "sd_v2", "mean_load2", "rms_load2",
    "p_back2", "p_separated2", "p_drive2",
    "residual", "lambda2", "stepped", "periods", "phases", "mass_ratio"};

/* Square-wave stiffness of mesh i (0, 1) of the two-stage train at t; on a switch the mean
 * of both sides. */
static double train_kappa(const gp_model *m, int i, double t) {
    double w = i ? m->train.omega2 : m->train.omega1, duty = i ? m->train.duty2 : m->train.duty1;
    double hi = i ? m->train.kappa2_hi : m->train.kappa1_hi;
    double lo = i ? m->train.kappa2_lo : m->train.kappa1_lo;
    double ph = t * w / TWO_PI;
    ph -= floor(ph);
    if (ph < SWITCH_TOL || ph > 1 - SWITCH_TOL || fabs(ph - duty) < SWITCH_TOL)
        return (hi + lo) / 2;
    return ph < duty ? hi : lo;
}

static double backlash(double x) { return x > 1 ? x - 1 : x < -1 ? x + 1 : 0.0; }

double gp_sweep_nd_mesh_force(const gp_case *c, int i, double t, double x, double v) {
    const gp_model *m = &c->model;
    if ((int)m->type == (int)GP_MODEL_TWO_STAGE) {
        double a = i ? 2 * m->train.zeta2 / m->train.nu : 2 * m->train.zeta1;
        return train_kappa(m, i, t) * backlash(x) + a * v;
    }
    if (c->nd.ou)
        return gp_sweep_mesh_force(m, t, x);
    return NAN;
}

/* Steps from the start to the first phase-0 time at or after the end (as the 2-D sweep's
 * stepping, sweep/eval.c). */
static gp_status step_count(const gp_case *c, long M, long *start_steps, long *n,
                            gp_error *err) {
    double dt = c->time.dt, k0 = c->time.start / dt;
    *start_steps = llround(k0);
    if (fabs(k0 - (double)*start_steps) > 1e-9 * (1.0 + fabs(k0)))
        return gp_error_set(err, GP_ERR_INVALID,
                            "sweep: [time] start = %g is not on the step grid of dt = %g",
                            c->time.start, dt);
    long need = (long)ceil((c->time.end - c->time.start) / dt - 1e-9);
    long r = (*start_steps + need) % M;
    *n = need + (r ? M - r : 0);
    return GP_OK;
}

/* The run's progress in periods: the sweep's callback after every M steps. */
typedef struct {
    const gp_progress *p;
    long M;
} period_progress;

static int period_report(void *ctx, long done, long total, double t, double mass) {
    const period_progress *pp = ctx;
    if (done % pp->M != 0 && done != total)
        return 0;
    return gp_progress_report(pp->p, done / pp->M, total / pp->M, t, mass);
}

/* Sums over the outputs of one mesh's statistics. */
typedef struct {
    double mx, vx, mv, vv; /* E x, Var x, E v, Var v per output, summed */
    double ml, ll;         /* E F, E F^2 */
    double reg[3];         /* back, separated, drive */
} mesh_sums;

/* One output's statistics of mesh i (axes ax, av of result r, frame f at time t). */
static void mesh_frame(const gp_case *c, const gp_nd_result *r, const gp_nd_frame *f, int i,
                       int ax, int av, double t, double out[9]) {
    int d = r->d;
    out[0] = f->mean[ax], out[1] = f->cov[ax * d + ax];
    out[2] = f->mean[av], out[3] = f->cov[av * d + av];
    const double *p1 = f->marginal1 + r->m1_offset[ax];
    double hx = (r->hi[ax] - r->lo[ax]) / (r->n[ax] - 1), reg[3] = {0, 0, 0}, mass = 0;
    for (int j = 0; j < r->n[ax]; j++) { /* a node on x = +-1 counts half to each side */
        double x = gp_nd_result_point(r, ax, j), w = p1[j] * hx;
        mass += w;
        for (int side = -1; side <= 1; side += 2) {
            double e = (x - side) / hx;
            if (fabs(e) < 1e-9)
                reg[side < 0 ? 0 : 2] += w / 2, reg[1] += w / 2;
        }
        if (fabs(fabs(x) - 1) / hx < 1e-9)
            continue;
        reg[x < -1 ? 0 : x > 1 ? 2 : 1] += w;
    }
    for (int k = 0; k < 3; k++)
        out[6 + k] = mass > 0 ? reg[k] / mass : NAN;
    const double *p2 = f->marginal2 + r->m2_offset[gp_nd_pair_index(d, ax, av)];
    double hv = (r->hi[av] - r->lo[av]) / (r->n[av] - 1), m2 = 0, s1 = 0, s2 = 0;
    for (int jv = 0; jv < r->n[av]; jv++) {
        double v = gp_nd_result_point(r, av, jv);
        for (int jx = 0; jx < r->n[ax]; jx++) {
            double w = p2[jx + (long)r->n[ax] * jv] * hx * hv;
            double F = gp_sweep_nd_mesh_force(c, i, t, gp_nd_result_point(r, ax, jx), v);
            m2 += w, s1 += w * F, s2 += w * F * F;
        }
    }
    out[4] = m2 > 0 ? s1 / m2 : NAN;
    out[5] = m2 > 0 ? s2 / m2 : NAN;
}

/* The period averages of mesh i into its record columns. */
static void mesh_record(const gp_case *c, const gp_nd_result *r, int i, int ax, int av,
                        double *col) {
    int M = r->n_frames;
    double *st = malloc((size_t)M * 9 * sizeof *st);
    if (!st)
        return; /* left NaN */
    for (int k = 0; k < M; k++)
        mesh_frame(c, r, &r->frames[k], i, ax, av, r->frames[k].t, st + 9 * k);
    double mean[3] = {0, 0, 0}; /* x, v, F */
    for (int k = 0; k < M; k++)
        mean[0] += st[9 * k], mean[1] += st[9 * k + 2], mean[2] += st[9 * k + 4];
    for (int q = 0; q < 3; q++)
        mean[q] /= M;
    double rx = 0, sx = 0, rv = 0, sv = 0, ll = 0, reg[3] = {0, 0, 0};
    for (int k = 0; k < M; k++) {
        const double *s = st + 9 * k;
        rx += s[1] + (s[0] - mean[0]) * (s[0] - mean[0]), sx += s[1];
        rv += s[3] + (s[2] - mean[1]) * (s[2] - mean[1]), sv += s[3];
        ll += s[5];
        for (int q = 0; q < 3; q++)
            reg[q] += s[6 + q];
    }
    col[GP_SWEEP_ND_MEAN_X] = mean[0], col[GP_SWEEP_ND_RMS_X] = sqrt(rx / M);
    col[GP_SWEEP_ND_SD_X] = sqrt(sx / M);
    col[GP_SWEEP_ND_MEAN_V] = mean[1], col[GP_SWEEP_ND_RMS_V] = sqrt(rv / M);
    col[GP_SWEEP_ND_SD_V] = sqrt(sv / M);
    col[GP_SWEEP_ND_MEAN_LOAD] = mean[2];
    col[GP_SWEEP_ND_RMS_LOAD] = sqrt(fmax(ll / M - mean[2] * mean[2], 0.0));
    for (int q = 0; q < 3; q++)
        col[GP_SWEEP_ND_P_BACK + q] = reg[q] / M;
    free(st);
}

static double density_mass(const gp_nd_grid *g, const double *p) {
    double m = 0;
    for (long i = 0; i < g->size; i++)
        m += p[i];
    return m * gp_nd_cell_volume(g);
}

/* Method steady: the case's start stepped n steps (its [time], to phase 0) into *p (the
 * caller frees it with gp_nd_free), with the mass ratio of the last of those periods; then,
 * unless that period gained more than MASS_GAIN of the mass (a grid too coarse for the
 * density), the periodic steady state from there (gp_nd_steady_start at t0 + n h), which
 * replaces *p when it converges. *steady says which; note why not. */
static gp_status steady_density(const gp_case *c, const gp_sweep_spec *s, const gp_nd_problem *pb,
                                double T, long M, long n, const gp_progress *progress,
                                double **p, int *steady, gp_nd_steady_info *info, char *note,
                                int n_note, gp_error *err) {
    *p = NULL;
    *steady = 0;
    double *x = gp_nd_alloc(&pb->grid, err);
    if (!x)
        return GP_ERR_NOMEM;
    gp_status st = pb->start_density
                       ? (memcpy(x, pb->start_density, (size_t)pb->grid.size * sizeof *x), GP_OK)
                       : gp_nd_gaussian(&pb->grid, pb->mean0, pb->cov0, x, pb->threads, err);
    gp_nd_stepper *stp = NULL;
    if (st == GP_OK)
        st = gp_nd_stepper_make(pb, M, &stp, err);
    double m_before = NAN, m_after = density_mass(&pb->grid, x);
    for (long k = 0; st == GP_OK && k < n; k += M) { /* n is a whole number of periods here */
        long steps = n - k < M ? n - k : M;
        m_before = m_after;
        st = gp_nd_stepper_run(stp, x, k, steps, err);
        m_after = density_mass(&pb->grid, x);
        if (st == GP_OK && gp_progress_report(progress, (k + steps) / M, n / M + 1, NAN, m_after))
            st = gp_error_set(err, GP_ERR_INTERRUPTED, "sweep: interrupted");
    }
    gp_nd_stepper_free(stp);
    if (st != GP_OK) {
        gp_nd_free(x);
        return st;
    }
    *p = x;
    const double gain = m_after / m_before;
    char why[320] = "";
    if (n < M) {
        snprintf(why, sizeof why, "the case's [time] is shorter than a period (the mass "
                 "ratio of a period is needed first)");
    } else if (!(gain <= 1.0 + MASS_GAIN)) {
        snprintf(why, sizeof why, "the last stepped period kept %.6g of the mass (more than "
                 "1 + %g): the grid is too coarse for this density (the interpolation "
                 "overshoots where it is narrow; refine its narrowest coordinate), and the "
                 "period map's eigenvector would be no steady state", gain, MASS_GAIN);
    } else {
        gp_steady_opts so;
        gp_case_steady_opts(c, &so);
        so.tol = s->steady_tol;
        so.fallback_periods = 0; /* not reached: the stepped density stays */
        if (progress)
            so.progress = *progress;
        gp_nd_problem from = *pb;
        from.start_density = x;
        from.t0 = pb->t0 + (double)n * pb->h;
        double *y = NULL;
        gp_error e;
        gp_error_clear(&e);
        st = gp_nd_steady_start(&from, T, &so, STEADY_BUDGET, &y, info, &e);
        if (st == GP_ERR_INTERRUPTED || st == GP_ERR_NOMEM) {
            if (err)
                *err = e;
            return st; /* *p is the caller's to free */
        }
        if (st != GP_OK)
            snprintf(why, sizeof why, "%.300s", e.message);
        else if (!info->converged)
            snprintf(why, sizeof why, "the Anderson acceleration (depth %d) reached the "
                     "residual %.3g in %ld periods, not steady_tol = %.3g", info->depth,
                     info->residual, info->applications, s->steady_tol);
        else if (!(info->mass_ratio <= 1.0 + MASS_GAIN))
            snprintf(why, sizeof why, "the period map keeps %.6g of the mass (more than 1 + "
                     "%g): the grid is too coarse for this density", info->mass_ratio,
                     MASS_GAIN);
        if (why[0]) {
            gp_nd_free(y);
        } else {
            gp_nd_free(x);
            *p = y;
            *steady = 1;
        }
        st = GP_OK;
    }
    if (why[0] && note && n_note > 0)
        snprintf(note, (size_t)n_note, "steady state not used: %s; the case's [time] stepped "
                 "from [initial] instead (stepped = 1)", why);
    return st;
}

gp_status gp_sweep_nd_eval(const gp_case *c, const gp_sweep_spec *s, int threads,
                           const gp_progress *progress, double *rec, char *note, int n_note,
                           gp_error *err) {
    for (int i = 0; i < GP_SWEEP_REC_COUNT; i++)
        rec[i] = NAN;
    if (note && n_note > 0)
        note[0] = '\0';
    if (!gp_case_is_nd(c))
        return gp_error_set(err, GP_ERR_INVALID, "sweep: the case is not d-dimensional");
    double T = gp_model_period(&c->model), ratio = T / c->time.dt;
    long M = llround(ratio);
    if (M < 1 || fabs(ratio - (double)M) > 1e-9 * ratio)
        return gp_error_set(err, GP_ERR_INVALID,
                            "sweep: T/dt = %.12g is not a whole number (give [time] dt as T/M)",
                            ratio);
    long start_steps = 0, n = 0;
    gp_status st = step_count(c, M, &start_steps, &n, err);
    if (st != GP_OK)
        return st;
    gp_nd_problem pb;
    if ((st = gp_case_nd_pi_setup(c, &pb, err)) != GP_OK)
        return st;
    if (pb.extrapolate)
        return gp_error_set(err, GP_ERR_INVALID, "sweep: [pi] extrapolate = richardson is not "
                            "supported by the sweep (run gearpi pi at each point, or drop it)");
    /* method steady: the start stepped n steps (to phase 0), then the steady state from
       there; the averaged period follows either, from t0 + n h */
    double *start = NULL;
    int steady = 0;
    gp_nd_steady_info si;
    memset(&si, 0, sizeof si);
    if (s && s->steady) {
        st = steady_density(c, s, &pb, T, M, n, progress, &start, &steady, &si, note, n_note,
                            err);
        if (st != GP_OK) {
            gp_nd_free(start);
            return st;
        }
        pb.start_density = start;
        pb.t0 += (double)n * pb.h;
    }
    const long before = start ? 0 : n; /* steps from pb.t0 to the averaged period */
    double *times = malloc((size_t)M * sizeof *times);
    if (!times) {
        gp_nd_free(start);
        return gp_error_set(err, GP_ERR_NOMEM, "sweep: out of memory");
    }
    for (long k = 1; k <= M; k++) /* one more period after phase 0: every phase once */
        times[k - 1] = start ? pb.t0 + (double)k * pb.h
                             : c->time.start + (double)(before + k) * c->time.dt;
    pb.times = times;
    pb.n_times = (int)M;
    pb.keep_density = 0;
    pb.threads = threads;
    period_progress pp = {progress, M};
    gp_run_control rc;
    memset(&rc, 0, sizeof rc);
    rc.progress.fn = period_report;
    rc.progress.ctx = &pp;
    gp_nd_result r;
    st = gp_nd_run(&pb, progress ? &rc : NULL, &r, err);
    free(times);
    gp_nd_free(start);
    if (st != GP_OK)
        return st;
    double mass = 0;
    for (int k = 0; k < r.n_frames; k++)
        mass += r.frames[k].mass;
    rec[GP_SWEEP_ND_MASS] = mass / r.n_frames;
    int N = c->nd.dof;
    for (int i = 0; i < GP_SWEEP_ND_MESHES && i < N; i++) {
        int ax = i, av = c->nd.ou ? 1 : N + i; /* (x, v, eta) under an OU load */
        mesh_record(c, &r, i, ax, av, rec + GP_SWEEP_ND_MESH + i * GP_SWEEP_ND_PER_MESH);
    }
    rec[GP_SWEEP_ND_PHASES] = (double)M;
    rec[GP_SWEEP_ND_STEPPED] = steady ? 0 : 1;
    rec[GP_SWEEP_ND_PERIODS] = (double)(n + M) / (double)M + (steady ? (double)si.applications : 0);
    if (steady) { /* the steady state's residual and mass ratio */
        rec[GP_SWEEP_ND_RESIDUAL] = si.residual;
        rec[GP_SWEEP_ND_MASS_RATIO] = si.mass_ratio;
    }
    gp_nd_result_free(&r);
    return GP_OK;
}
