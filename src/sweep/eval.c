/* The random response at one point of a sweep (sweep.h, gp_sweep_eval): the periodic
 * steady density of path integration at phase 0 (steady.h: the eigenvector of the
 * one-period operator by Arnoldi; stepping the case's [time] when that fails or is not
 * asked for), then one more period stepped, with the moments, the mesh-force moments, the
 * region probabilities and the Rice rates (reliability.h; Rice, Bell Syst. Tech. J. 23
 * (1944)) at each of its M = T/dt steps. The plain mean over those M steps, one at each
 * phase, is the trapezoidal rule of a periodic function over one period (the mesh force
 * takes the mean of both sides at a stiffness switch for it). All expectations are
 * conditional on the probability inside the box. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/pi.h"
#include "gearpi/reliability.h"
#include "gearpi/steady.h"
#include "gearpi/sweep.h"
#include "sweep/sweep_impl.h"

const char *const gp_sweep_record_names[GP_SWEEP_REC_COUNT] = {
    "mass", "mean_x", "rms_x", "sd_x", "mean_v", "rms_v", "mean_load", "rms_load", "p_back",
    "p_separated", "p_drive", "rate_separation", "rate_recontact", "rate_back_impact",
    "rate_wall_lo", "rate_wall_hi", "peaks", "n_attractors", "near_0", "near_1", "near_2",
    "near_3", "near_4", "near_5", "near_6", "near_7", "residual", "lambda2", "stepped",
    "periods"};

/* The case's engine inputs (gp_case_pi_setup), without an absorbing region: a sweep point
 * is the steady response, which an absorbing region would drain. */
static void problem_of(const gp_case *c, int threads, gp_pi_problem *pb, gp_pi_opts *o) {
    gp_case_pi_setup(c, pb, o);
    o->absorb.active = 0;
    o->threads = threads;
}

static double density_at(const void *ctx, double x, double v) {
    return gp_pi_interpolate((const gp_pi *)ctx, x, v);
}

/* Step from the case's start to the first phase-0 time at or after its end. */
static gp_status step_to_end(gp_pi *pi, const gp_case *c, long M, const gp_progress *progress,
                             double *periods, gp_error *err) {
    double dt = c->time.dt;
    double k0 = c->time.start / dt;
    long start_steps = llround(k0);
    if (fabs(k0 - (double)start_steps) > 1e-9 * (1.0 + fabs(k0)))
        return gp_error_set(err, GP_ERR_INVALID,
                            "sweep: [time] start = %g is not on the step grid of dt = %g",
                            c->time.start, dt);
    long need = (long)ceil((c->time.end - c->time.start) / dt - 1e-9);
    long n = 0;
    while (n < need || (start_steps + n) % M != 0) {
        gp_status st = gp_pi_step(pi, err);
        if (st != GP_OK)
            return st;
        n++;
        if ((start_steps + n) % M == 0 &&
            gp_progress_report(progress, n, need, gp_pi_time(pi), NAN))
            return gp_error_set(err, GP_ERR_INTERRUPTED, "sweep point: interrupted");
    }
    *periods = (double)n / (double)M;
    return GP_OK;
}

/* The densities' part of the record at phase 0: peaks and attractor masses. */
static gp_status phase0(const gp_pi *pi, const gp_case *c, const gp_sweep_spec *s,
                        const gp_sweep_attractors *att, double *rec, gp_error *err) {
    gp_display d = {c->display.nx, c->display.nv, c->grid.x.lo, c->grid.x.hi, c->grid.v.lo,
                    c->grid.v.hi};
    double *joint = malloc((size_t)d.nx * (size_t)d.nv * sizeof *joint);
    if (!joint)
        return gp_error_set(err, GP_ERR_NOMEM, "sweep: out of memory");
    gp_status st = gp_pi_display(pi, &d, joint, err);
    if (st == GP_OK)
        rec[GP_SWEEP_PEAKS] = gp_sweep_count_peaks(joint, d.nx, d.nv, s->peak_threshold);
    free(joint);
    int n_att = att ? att->n : 0;
    rec[GP_SWEEP_N_ATTRACTORS] = n_att;
    double mass, mean[2], cov[3], region[3];
    gp_pi_moments(pi, &mass, mean, cov, region);
    for (int k = 0; k < n_att && k < GP_SWEEP_MAX_ATTRACTORS; k++) {
        double near = gp_sweep_mass_near(gp_pi_n_points(pi), gp_pi_points_x(pi),
                                         gp_pi_points_v(pi), gp_pi_points_w(pi),
                                         gp_pi_density(pi), att->a[k].cycle, att->a[k].period,
                                         s->radius);
        rec[GP_SWEEP_NEAR + k] = mass > 0 ? near / mass : NAN;
    }
    return st;
}

/* One period of steps from phase 0 with the period averages. */
static gp_status period_averages(gp_pi *pi, const gp_case *c, const gp_sweep_spec *s, long M,
                                 double *rec, gp_error *err) {
    const gp_model *m = &c->model;
    const int n = gp_pi_n_points(pi);
    const double *px = gp_pi_points_x(pi), *pw = gp_pi_points_w(pi);
    double sum_mass = 0, sx = 0, sxx = 0, svar = 0, sv = 0, svv = 0, sl = 0, sll = 0;
    double sreg[GP_N_REGIONS] = {0}, srate[5] = {0};
    for (long k = 0; k < M; k++) {
        gp_status st = gp_pi_step(pi, err);
        if (st != GP_OK)
            return st;
        double mass, mean[2], cov[3], region[3];
        gp_pi_moments(pi, &mass, mean, cov, region);
        if (!(mass > 0))
            return gp_error_set(err, GP_ERR_NUMERIC,
                                "sweep: no probability left in the box at t = %g",
                                gp_pi_time(pi));
        double t = gp_pi_time(pi);
        const double *p = gp_pi_density(pi);
        double l = 0, ll = 0;
        for (int j = 0; j < n; j++) {
            double f = gp_sweep_mesh_force(m, t, px[j]), wp = pw[j] * p[j];
            l += wp * f;
            ll += wp * f * f;
        }
        l /= mass;
        ll /= mass;
        sum_mass += mass;
        sx += mean[0];
        sxx += cov[0] + mean[0] * mean[0];
        svar += cov[0];
        sv += mean[1];
        svv += cov[2] + mean[1] * mean[1];
        sl += l;
        sll += ll;
        for (int r = 0; r < GP_N_REGIONS; r++)
            sreg[r] += region[r] / mass;
        gp_reliability rel;
        memset(&rel, 0, sizeof rel);
        st = gp_reliability_rice(density_at, pi, m, c->grid.v.lo, c->grid.v.hi, s->rice_points,
                                 &rel, NULL, NULL, err);
        if (st != GP_OK)
            return st;
        srate[0] += rel.rate_separation / mass;
        srate[1] += rel.rate_recontact / mass;
        srate[2] += rel.rate_back_impact / mass;
        srate[3] += rel.rate_wall[0] / mass;
        srate[4] += rel.rate_wall[1] / mass;
    }
    double k = (double)M;
    double mx = sx / k, mv = sv / k, ml = sl / k;
    rec[GP_SWEEP_MASS] = sum_mass / k;
    rec[GP_SWEEP_MEAN_X] = mx;
    rec[GP_SWEEP_RMS_X] = sqrt(fmax(sxx / k - mx * mx, 0.0));
    rec[GP_SWEEP_SD_X] = sqrt(fmax(svar / k, 0.0));
    rec[GP_SWEEP_MEAN_V] = mv;
    rec[GP_SWEEP_RMS_V] = sqrt(fmax(svv / k - mv * mv, 0.0));
    rec[GP_SWEEP_MEAN_LOAD] = ml;
    rec[GP_SWEEP_RMS_LOAD] = m->type == GP_MODEL_RATTLE ? NAN : sqrt(fmax(sll / k - ml * ml, 0.0));
    for (int r = 0; r < GP_N_REGIONS; r++)
        rec[GP_SWEEP_P_BACK + r] = sreg[r] / k;
    int rattle = m->type == GP_MODEL_RATTLE;
    rec[GP_SWEEP_RATE_SEPARATION] = rattle ? NAN : srate[0] / k;
    rec[GP_SWEEP_RATE_RECONTACT] = rattle ? NAN : srate[1] / k;
    rec[GP_SWEEP_RATE_BACK_IMPACT] = rattle ? NAN : srate[2] / k;
    rec[GP_SWEEP_RATE_WALL_LO] = rattle ? srate[3] / k : NAN;
    rec[GP_SWEEP_RATE_WALL_HI] = rattle ? srate[4] / k : NAN;
    return GP_OK;
}

/* The steady density at phase 0 of the point whose case is c: gp_pi_steady, or stepping the
 * case's [time] when that fails or is not asked for. *pi_out (gp_pi_free) on GP_OK; rec's
 * RESIDUAL, LAMBDA2, PERIODS and STEPPED columns are set (rec may hold only those). */
gp_status gp_sweep_steady_density(const gp_case *c, const gp_sweep_spec *s, int threads,
                                  const gp_progress *progress, gp_pi **pi_out, long *M_out,
                                  double *rec, char *note, int n_note, gp_error *err) {
    *pi_out = NULL;
    gp_pi_problem pb;
    gp_pi_opts o;
    problem_of(c, threads, &pb, &o);
    double T = gp_model_period(&c->model);
    double ratio = T / o.dt;
    long M = llround(ratio);
    if (M < 1 || fabs(ratio - (double)M) > 1e-9 * ratio)
        return gp_error_set(err, GP_ERR_INVALID,
                            "sweep: T/dt = %.12g is not a whole number (give [time] dt as T/M)",
                            ratio);
    *M_out = M;
    gp_pi *pi = NULL;
    gp_status st = GP_OK;
    int stepped = 1;
    rec[GP_SWEEP_RESIDUAL] = NAN;
    rec[GP_SWEEP_LAMBDA2] = NAN;
    if (s->steady) {
        st = gp_pi_create(&pi, &pb, &o, 0.0, err);
        if (st != GP_OK)
            return st;
        gp_steady_opts so;
        gp_steady_opts_default(&so);
        so.tol = s->steady_tol;
        if (progress)
            so.progress = *progress;
        gp_steady_info info;
        memset(&info, 0, sizeof info);
        st = gp_pi_steady(pi, &so, &info, err);
        if (st == GP_OK) {
            stepped = info.fell_back;
            rec[GP_SWEEP_RESIDUAL] = info.residual;
            if (info.n_lambda >= 2)
                rec[GP_SWEEP_LAMBDA2] = hypot(info.lambda_re[1], info.lambda_im[1]);
            rec[GP_SWEEP_PERIODS] = (double)info.applications;
            if (note && n_note > 0)
                snprintf(note, (size_t)n_note, "%s", info.message);
        } else if (st == GP_ERR_INTERRUPTED) {
            gp_pi_free(pi);
            return st;
        } else { /* fall back to stepping the case's [time] */
            if (note && n_note > 0)
                snprintf(note, (size_t)n_note, "steady state failed (%s): stepped instead",
                         err ? err->message : "");
            gp_error_clear(err);
            gp_pi_free(pi);
            pi = NULL;
        }
    }
    if (!pi) {
        st = gp_pi_create(&pi, &pb, &o, c->time.start, err);
        if (st != GP_OK)
            return st;
        double periods = 0;
        st = step_to_end(pi, c, M, progress, &periods, err);
        rec[GP_SWEEP_PERIODS] = periods;
        stepped = 1;
    }
    rec[GP_SWEEP_STEPPED] = stepped;
    if (st != GP_OK) {
        gp_pi_free(pi);
        return st;
    }
    *pi_out = pi;
    return GP_OK;
}

gp_status gp_sweep_eval(const gp_case *c, const gp_sweep_spec *s, const gp_sweep_attractors *att,
                        int threads, const gp_progress *progress, double *rec, char *note,
                        int n_note, gp_error *err) {
    for (int i = 0; i < GP_SWEEP_REC_COUNT; i++)
        rec[i] = NAN;
    if (note && n_note > 0)
        note[0] = '\0';
    gp_pi *pi = NULL;
    long M = 0;
    gp_status st =
        gp_sweep_steady_density(c, s, threads, progress, &pi, &M, rec, note, n_note, err);
    if (st != GP_OK)
        return st;
    st = phase0(pi, c, s, att, rec, err);
    if (st == GP_OK)
        st = period_averages(pi, c, s, M, rec, err);
    gp_pi_free(pi);
    return st;
}
