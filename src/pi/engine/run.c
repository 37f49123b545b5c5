/* The path-integration driver (gp_pi_run, pi.h, with the run control of run.h): from the initial Gaussian to the end
 * time, a gp_result frame at each output time and the mass in box after every step.
 * The display density is gp_pi_display's (for the source schemes the bin average of the
 * per-cell Lagrange interpolant of the Gauss points, by a 4 x 4 midpoint rule in each
 * bin); the marginals integrate the display density over the other axis, and mass,
 * moments and region masses use the native quadrature.
 *
 * Checkpoints: the state between two steps (density, step count, frames done, mass
 * history, loss statistics) is handed to the caller's checkpoint function every K steps and
 * when the run is asked to stop; a run resumed from such a snapshot takes the
 * same steps on the same operators and gives the same bits as one that was never stopped.
 * The snapshot's result.steady (what the caller's steady-state solve found, which the caller
 * puts into the snapshot it keeps) goes into the resumed result's steady.
 *
 * Reliability (reliability_pi.h): every frame gets the Rice-formula rates, mean impact speeds
 * and impact-speed densities of its density and its region masses; the quantities are also
 * averaged over the steps of the last whole period of the run. With o->absorb the region is
 * emptied at the start and after every step (gp_pi_absorb); survival[k] is the mass in box
 * after step k and first_passage[k] the mass absorbed in step k over dt: the mean of the
 * first-passage-time density over (t_{k-1}, t_k] (as point value at mid-step O(dt^2), at
 * t_k O(dt)); mass leaving through the box edges is not counted as absorbed. Rattle model
 * with the region beyond a wall (gp_absorb_wall): a path is absorbed at its first impact on
 * that wall, inside the steps of the rattle model's schemes (spline_op.c: the backward
 * sub-paths; degenerate.c: the start points whose deterministic step impacts it; the
 * Gaussian schemes, which do not serve the rattle model, refuse it). In either case the
 * absorbed mass of a step is what the method reports it absorbed inside the step
 * (gp_pi_step_absorbed) plus what gp_pi_absorb empties from the region, which gp_pi_absorb
 * returns: the step's other losses (through the velocity edges of the box, the mass the
 * spline drops where the flow sticks, truncation) are not counted as absorbed, so survival
 * + absorbed falls short of the start mass by them (docs/RELIABILITY.md).
 *
 * Warnings (gp_result.warnings), found from the finished history so that a resumed run
 * finds the same ones:
 * - mass lost: the mass in box fell by more than o->mass_warning below its initial value
 *   (with renormalize: the product of the per-step masses before rescaling fell below
 *   1 - mass_warning), with the amount and the time it first happened;
 * - mass above 1.01 without renormalisation (q narrower than the grid resolves);
 * - a step too long for the system's own time scales. The transitions (Gaussian q, the
 *   spline scheme's Strang splitting) treat the drift as linear along one step, with errors
 *   that grow like (omega dt)^2 and (c dt)^2; we warn when omega_n dt > 1 (more than one
 *   radian of the fastest natural oscillation a step: omega_n^2 the largest stiffness,
 *   smooth: (1 + |eps|) max |a1 + 3 a3 x^2| over the box, piecewise: max(kappa1, kappa2)),
 *   when c dt > 1 (a step longer than the damping time 1/c, c = 2 zeta or alpha) and when
 *   Omega dt > 1 (fewer than 2 pi steps per excitation period). These are rules of thumb
 *   of the local linearisation (as for any one-step method: the step must resolve the
 *   fastest rate of the linearised drift), not a proof of error. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/pi.h"
#include "gearpi/reliability.h"
#include "pi/engine/method.h"
#include "pi/engine/reliability_pi.h"

static gp_status fill_frame(const gp_pi_problem *pb, const gp_pi *pi, const gp_display *d,
                            int n_native, gp_frame *f, gp_error *err) {
    f->t = gp_pi_time(pi);
    gp_pi_moments(pi, &f->mass, f->mean, f->cov, f->region);
    memcpy(f->native, gp_pi_density(pi), (size_t)n_native * sizeof *f->native);
    gp_status st = gp_pi_display(pi, d, f->joint, err);
    if (st != GP_OK)
        return st;
    double hx = (d->x_hi - d->x_lo) / d->nx, hv = (d->v_hi - d->v_lo) / d->nv;
    for (int ix = 0; ix < d->nx; ix++) {
        double s = 0.0;
        for (int iv = 0; iv < d->nv; iv++)
            s += f->joint[iv * d->nx + ix];
        f->marginal_x[ix] = s * hv;
    }
    for (int iv = 0; iv < d->nv; iv++) {
        double s = 0.0;
        for (int ix = 0; ix < d->nx; ix++)
            s += f->joint[iv * d->nx + ix];
        f->marginal_v[iv] = s * hx;
    }
    return gp_pi_reliability(pi, pb, f->region, &f->reliability, f->impact_speed,
                             f->impact_speed_hi, err);
}

/* Index of time t on the step grid t0 + m dt, or -1 if it is not on it (to 1e-6 dt). */
static long step_index(double t, double t0, double dt) {
    double m = nearbyint((t - t0) / dt);
    if (!(m >= 0.0) || fabs(t0 + m * dt - t) > 1e-6 * dt)
        return -1;
    return (long)m;
}

/* ---- checkpoints ------------------------------------------------------------------- */

static gp_status call_snapshot(const gp_run_control *rc, const gp_pi *pi,
                               const gp_result *r, int frames_done, gp_error *err) {
    gp_pi_snapshot s;
    s.steps = gp_pi_steps(pi);
    s.density = (double *)gp_pi_density(pi); /* read only, as the snapshot type says */
    s.result = *r;                          /* a view: the frames done so far */
    s.result.n_frames = frames_done;
    gp_pi_get_stats(pi, &s.stats);
    return rc->checkpoint(rc->checkpoint_ctx, &s, err);
}

static int same_display(const gp_display *a, const gp_display *b) {
    return a->nx == b->nx && a->nv == b->nv && a->x_lo == b->x_lo && a->x_hi == b->x_hi &&
           a->v_lo == b->v_lo && a->v_hi == b->v_hi;
}

/* Check that snapshot s belongs to this run (r: its native points and display grid). */
static gp_status check_resume(const gp_pi_snapshot *s, const gp_pi_outputs *out, double dt,
                              long n_steps, const gp_result *r, gp_error *err) {
    const gp_result *a = &s->result;
    if (s->steps < 0 || s->steps > n_steps || !s->density)
        return gp_error_set(err, GP_ERR_INVALID,
                            "path integration: cannot resume at step %ld of a run of %ld steps",
                            s->steps, n_steps);
    if (a->n_native != r->n_native || !same_display(&a->display, &r->display))
        return gp_error_set(err, GP_ERR_INVALID,
                            "path integration: cannot resume: the state has %d native points and "
                            "%d x %d display bins, this run %d and %d x %d",
                            a->n_native, a->display.nx, a->display.nv, r->n_native,
                            r->display.nx, r->display.nv);
    for (int i = 0; i < r->n_native; i++)
        if (a->native_x[i] != r->native_x[i] || a->native_v[i] != r->native_v[i])
            return gp_error_set(err, GP_ERR_INVALID,
                                "path integration: cannot resume: native point %d differs "
                                "(another grid)",
                                i);
    int due = 0;
    while (due < out->n_times && step_index(out->times[due], out->t0, dt) <= s->steps)
        due++;
    if (a->n_frames != due || a->n_history != s->steps + 1)
        return gp_error_set(err, GP_ERR_INVALID,
                            "path integration: cannot resume: the state at step %ld has %d frames "
                            "and %d mass values, this run would have %d and %ld",
                            s->steps, a->n_frames, a->n_history, due, s->steps + 1);
    for (int i = 0; i < due; i++)
        if (a->frames[i].t != out->t0 + (double)step_index(out->times[i], out->t0, dt) * dt)
            return gp_error_set(err, GP_ERR_INVALID,
                                "path integration: cannot resume: frame %d of the state is at "
                                "t = %.17g, not at the output time %.17g",
                                i, a->frames[i].t, out->times[i]);
    return GP_OK;
}

static void copy_frame(gp_frame *to, const gp_frame *from, const gp_display *d, int n_native) {
    size_t nj = (size_t)d->nx * (size_t)d->nv;
    double *joint = to->joint, *mx = to->marginal_x, *mv = to->marginal_v, *nat = to->native;
    double *speed = to->impact_speed, *speed_hi = to->impact_speed_hi;
    if (speed && from->impact_speed)
        memcpy(speed, from->impact_speed, GP_IMPACT_BINS * sizeof *speed);
    if (speed_hi && from->impact_speed_hi)
        memcpy(speed_hi, from->impact_speed_hi, GP_IMPACT_BINS * sizeof *speed_hi);
    memcpy(joint, from->joint, nj * sizeof *joint);
    memcpy(mx, from->marginal_x, (size_t)d->nx * sizeof *mx);
    memcpy(mv, from->marginal_v, (size_t)d->nv * sizeof *mv);
    memcpy(nat, from->native, (size_t)n_native * sizeof *nat);
    *to = *from;
    to->joint = joint, to->marginal_x = mx, to->marginal_v = mv, to->native = nat;
    to->joint_se = to->marginal_x_se = to->marginal_v_se = NULL;
    to->impact_speed = speed, to->impact_speed_hi = speed_hi;
}

/* ---- warnings ---------------------------------------------------------------------- */

/* The fastest natural frequency over the box, the excitation frequency (0 if there is no
 * excitation) and the damping rate of the model (see the file comment). */
static void time_scales(const gp_pi_problem *pb, double *omega_n, double *omega_e, double *c) {
    const gp_model *m = &pb->model;
    *omega_n = *omega_e = *c = 0.0;
    switch (m->type) {
    case GP_MODEL_SMOOTH: {
        double k = fabs(m->a1);
        double ends[2] = {pb->x_lo, pb->x_hi};
        for (int i = 0; i < 2; i++)
            k = fmax(k, fabs(m->a1 + 3.0 * m->a3 * ends[i] * ends[i]));
        *omega_n = sqrt((1.0 + fabs(m->eps)) * k);
        *omega_e = (m->eps != 0.0 || m->f1 != 0.0) ? m->omega : 0.0;
        *c = 2.0 * m->zeta;
        break;
    }
    case GP_MODEL_PIECEWISE:
        *omega_n = sqrt(fmax(m->kappa1, m->kappa2));
        *omega_e = (m->f1 != 0.0 || m->kappa1 != m->kappa2) ? m->omega : 0.0;
        *c = m->alpha;
        break;
    case GP_MODEL_RATTLE:
        *omega_e = m->f1 != 0.0 ? 1.0 : 0.0;
        *c = m->alpha;
        break;
    }
}

static gp_status warn(gp_result *r, gp_error *err, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static gp_status warn(gp_result *r, gp_error *err, const char *fmt, ...) {
    char text[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    return gp_result_add_warning(r, text, err);
}

static gp_status step_warnings(const gp_pi_problem *pb, double dt, gp_result *r, gp_error *err) {
    double wn, we, c;
    time_scales(pb, &wn, &we, &c);
    gp_status st = GP_OK;
    if (wn * dt > 1.0)
        st = warn(r, err,
                  "step too long: dt = %.6g is %.3g radians of the fastest natural oscillation "
                  "(omega = %.6g, the largest stiffness over the box), more than 1 radian a step; "
                  "the transition treats the drift as linear along a step: use dt <= %.6g",
                  dt, wn * dt, wn, 1.0 / wn);
    if (st == GP_OK && c * dt > 1.0)
        st = warn(r, err,
                  "step too long: dt = %.6g is %.3g damping times (1/c = %.6g); the transition "
                  "treats the drift as linear along a step: use dt <= %.6g",
                  dt, c * dt, 1.0 / c, 1.0 / c);
    if (st == GP_OK && we * dt > 1.0)
        st = warn(r, err,
                  "step too long: dt = %.6g gives %.3g steps per excitation period T = %.6g "
                  "(fewer than 2 pi): use dt <= T/7",
                  dt, 6.28318530717958647692 / (we * dt), 6.28318530717958647692 / we);
    return st;
}

static gp_status mass_warnings(const gp_pi_problem *pb, const gp_pi_opts *o,
                               const gp_pi_stats *ps, gp_result *r, gp_error *err) {
    if (r->n_history < 1)
        return GP_OK;
    const double *m = r->history_mass, *t = r->history_t;
    /* first passage: the absorbed probability is not lost, count it back */
    double *kept = NULL;
    if (r->n_survival == r->n_history && r->first_passage) {
        kept = malloc((size_t)r->n_history * sizeof *kept);
        if (!kept)
            return gp_error_set(err, GP_ERR_NOMEM, "path integration: out of memory");
        double absorbed = 0.0;
        for (int i = 0; i < r->n_history; i++) {
            absorbed += r->first_passage[i] * r->dt;
            kept[i] = m[i] + absorbed;
        }
        m = kept;
    }
    double thr = o->mass_warning, top = m[0];
    int first = -1, worst = 0, high = 0;
    for (int i = 0; i < r->n_history; i++) {
        if (first < 0 && m[0] - m[i] > thr)
            first = i;
        if (m[i] < m[worst])
            worst = i;
        if (m[i] > top)
            top = m[i], high = i;
    }
    gp_status st = GP_OK;
    double T = r->period;
    /* the method's own note, where it changes the mass itself (method.h) */
    const gp_pi_method *method = gp_pi_method_find(o->scheme);
    char walls[320] = "";
    if (method && method->mass_note)
        method->mass_note(pb, o, walls, sizeof walls);
    if (first >= 0 && thr < 1.0)
        st = warn(r, err,
                  "mass lost: the mass in box fell by %.3g (from %.9f to %.9f) by t = %.6g "
                  "(%.6gT), more than mass_warning = %g; the lowest, %.9f, at t = %.6g "
                  "(%.6gT). Probability left the box through its edges or was dropped by the "
                  "scheme: enlarge the box if the density should stay inside%s",
                  m[0] - m[first], m[0], m[first], t[first], t[first] / T, thr, m[worst],
                  t[worst], t[worst] / T, walls);
    if (st == GP_OK && o->renormalize && 1.0 - ps->renorm_kept > thr && thr < 1.0)
        st = warn(r, err,
                  "mass lost: renormalisation rescaled the density after every step; the steps "
                  "kept %.9f of the probability by t = %.6g (%.6gT), a loss of %.3g, more than "
                  "mass_warning = %g",
                  ps->renorm_kept, t[r->n_history - 1], t[r->n_history - 1] / T,
                  1.0 - ps->renorm_kept, thr);
    if (st == GP_OK && top > 1.01 && !o->renormalize)
        st = warn(r, err,
                  "mass above 1: the mass in box rose to %.6g at t = %.6g (%.6gT); probability "
                  "cannot exceed 1: %s%s",
                  top, t[high], t[high] / T,
                  method && method->mass_above_advice ? method->mass_above_advice
                                                      : "refine the grid",
                  walls);
    free(kept);
    return st;
}

/* ---- reliability and first passage (reliability_pi.h) ------------------------------ */

/* Survival entry k: the mass in box after absorption and the first-passage density of the
 * step that ended there (absorbed mass / dt). Nothing without an absorbing region. */
static void record_survival(gp_result *r, long k, double t, double mass, double density) {
    if (k < 0 || k >= r->n_survival)
        return;
    r->survival_t[k] = t;
    r->survival[k] = mass;
    r->first_passage[k] = density;
}

/* A resumed run: the reliability of the frames done (from their native densities), the
 * survival before the resume (from the snapshot, or from the mass history, with a warning,
 * when the snapshot does not carry it), and a warning when the resume falls inside the
 * averaged period. The engine's density is put back as the snapshot has it. */
static gp_status resume_reliability(const gp_pi_problem *pb, gp_pi *pi,
                                    const gp_pi_snapshot *rs, gp_pi_period_acc *period,
                                    gp_result *r, gp_error *err) {
    gp_status st = GP_OK;
    for (int i = 0; st == GP_OK && i < rs->result.n_frames; i++) {
        gp_frame *f = &r->frames[i];
        st = gp_pi_set_density(pi, f->native, err);
        if (st == GP_OK)
            st = gp_pi_reliability(pi, pb, f->region, &f->reliability, f->impact_speed,
                                   f->impact_speed_hi, err);
    }
    if (st == GP_OK)
        st = gp_pi_set_density(pi, rs->density, err);
    const gp_result *a = &rs->result;
    long done = rs->steps + 1;
    if (st == GP_OK && r->n_survival > 0) {
        if (a->survival && a->first_passage && a->n_survival >= done) {
            for (long k = 0; k < done; k++)
                record_survival(r, k, a->survival_t[k], a->survival[k], a->first_passage[k]);
        } else {
            for (long k = 0; k < done && k < a->n_history; k++)
                record_survival(r, k, a->history_t[k], a->history_mass[k],
                                k > 0 ? (a->history_mass[k - 1] - a->history_mass[k]) / r->dt
                                      : 0.0);
            st = gp_result_add_warning(r, "first passage: resumed from a state without the "
                                          "absorbed mass per step; before the resume the "
                                          "first-passage density is the fall of the mass in box "
                                          "(probability leaving the box counted as absorbed)",
                                       err);
        }
    }
    if (st == GP_OK && !gp_pi_period_resume(period, a, rs->steps, r))
        st = gp_result_add_warning(r, "reliability: resumed inside the last period of the run "
                                      "from a state without its running sum; the average "
                                      "(period_reliability) is not formed", err);
    return st;
}

/* ---- the run ----------------------------------------------------------------------- */

/* The schemes that absorb at the first impact on a wall (gp_pi_scheme_info.first_impact),
 * in registry order, as "a, b and c", into buf (size bytes); returns buf. */
static const char *first_impact_schemes(char *buf, size_t size) {
    int count = 0, total = 0;
    for (int i = 0; i < gp_pi_scheme_count(); i++)
        total += gp_pi_scheme_at(i)->first_impact != 0;
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 0; i < gp_pi_scheme_count() && used < size; i++) {
        const gp_pi_scheme_info *s = gp_pi_scheme_at(i);
        if (!s->first_impact)
            continue;
        const char *sep = count == 0 ? "" : (count == total - 1 ? " and " : ", ");
        int n = snprintf(buf + used, size - used, "%s%s", sep, s->name);
        if (n < 0)
            break;
        used += (size_t)n;
        count++;
    }
    return buf;
}

gp_status gp_pi_run(const gp_pi_problem *pb, const gp_pi_opts *o, const gp_pi_outputs *out,
                    const gp_run_control *rc, gp_result *r, gp_pi_stats *stats, gp_error *err) {
    memset(r, 0, sizeof *r);
    const gp_run_control none = {{NULL, NULL}, NULL, NULL, NULL, 0, NULL};
    if (!rc)
        rc = &none;
    gp_pi_resources res;
    gp_status st = gp_pi_estimate(pb, o, out, &res, err); /* checks steps and output times */
    if (st != GP_OK)
        return st;
    long n_steps = res.steps;
    gp_display d = {out->display_nx, out->display_nv, pb->x_lo, pb->x_hi, pb->v_lo, pb->v_hi};
    st = gp_absorb_check(&o->absorb, &pb->model, err);
    if (st != GP_OK)
        return gp_error_prefix(err, "path integration");
    /* rattle: absorbed at the first impact on a wall, inside the steps of its schemes */
    const int wall = gp_absorb_wall(&o->absorb, &pb->model);
    const gp_pi_scheme_info *scheme = gp_pi_scheme_find(o->scheme);
    if (wall && scheme && !scheme->first_impact) {
        char which[256];
        return gp_error_set(err, GP_ERR_INVALID,
                            "path integration: the first impact on a wall (absorbing x %s) "
                            "is computed inside the steps of the rattle model's schemes, "
                            "%s, not by '%s'",
                            wall < 0 ? "< -1" : "> 1", first_impact_schemes(which, sizeof which),
                            o->scheme);
    }
    if (o->absorb.active && o->renormalize)
        return gp_error_set(err, GP_ERR_INVALID,
                            "path integration: an absorbing region with renormalisation: the "
                            "rescaling to mass 1 after every step would put the absorbed "
                            "probability back (set pi.renormalize = 0 for first passage)");

    gp_pi *pi = NULL;
    st = gp_pi_create(&pi, pb, o, out->t0, err);
    if (st != GP_OK)
        return st;
    int n = gp_pi_n_points(pi);
    st = gp_result_alloc(r, &d, out->n_times, n, 0, err);
    if (st != GP_OK) {
        gp_pi_free(pi);
        return st;
    }
    snprintf(r->method, sizeof r->method, "pi");
    snprintf(r->scheme, sizeof r->scheme, "%s", o->scheme);
    r->D = pb->D;
    r->period = gp_model_period(&pb->model);
    r->dt = o->dt;
    memcpy(r->native_x, gp_pi_points_x(pi), (size_t)n * sizeof *r->native_x);
    memcpy(r->native_v, gp_pi_points_v(pi), (size_t)n * sizeof *r->native_v);
    memcpy(r->native_w, gp_pi_points_w(pi), (size_t)n * sizeof *r->native_w);
    r->renormalized = o->renormalize != 0;
    st = gp_result_alloc_reliability(r, err);
    if (st == GP_OK && o->absorb.active) {
        r->absorb = o->absorb;
        st = n_steps < 2147483647L ? gp_result_alloc_survival(r, (int)(n_steps + 1), 0, err)
                                   : gp_error_set(err, GP_ERR_INVALID, "path integration: "
                                                  "%ld steps: too many for first passage", n_steps);
    }
    if (st != GP_OK) {
        gp_pi_free(pi);
        gp_result_free(r);
        return st;
    }
    gp_pi_period_acc period;
    gp_pi_period_begin(&period, pb, o->dt, n_steps);
    double gone = 0.0; /* mass the absorbing region took in the last step */

    int next = 0;
    long first = 1;
    double mass, mean[2], cov[3], region[3];
    const gp_pi_snapshot *rs = rc->resume;
    if (rs) {
        st = check_resume(rs, out, o->dt, n_steps, r, err);
        if (st == GP_OK)
            st = gp_pi_restore(pi, rs->steps, rs->density, &rs->stats, err);
        for (; st == GP_OK && next < rs->result.n_frames; next++)
            copy_frame(&r->frames[next], &rs->result.frames[next], &d, n);
        for (int i = 0; st == GP_OK && i < rs->result.n_history; i++)
            st = gp_result_push_history(r, rs->result.history_t[i], rs->result.history_mass[i],
                                        err);
        first = rs->steps + 1;
        r->steady = rs->result.steady; /* the start's steady state, found before the stop */
        if (st == GP_OK)
            st = resume_reliability(pb, pi, rs, &period, r, err);
    } else {
        if (out->start.fn)
            st = out->start.fn(out->start.ctx, pi, err);
        if (st == GP_OK)
            st = gp_pi_absorb(pi, &o->absorb, &gone, err);
        gp_pi_moments(pi, &mass, mean, cov, region);
        record_survival(r, 0, out->t0, mass, 0.0);
        if (st == GP_OK)
            st = gp_result_push_history(r, out->t0, mass, err);
        while (st == GP_OK && next < out->n_times &&
               step_index(out->times[next], out->t0, o->dt) == 0)
            st = fill_frame(pb, pi, &d, n, &r->frames[next++], err);
    }
    for (long s = first; st == GP_OK && s <= n_steps; s++) {
        st = gp_pi_step(pi, err);
        if (st == GP_OK) /* absorbed inside the step (reported by the method) and in the region */
            st = gp_pi_absorb(pi, &o->absorb, &gone, err);
        if (st != GP_OK)
            break;
        gp_pi_moments(pi, &mass, mean, cov, region);
        record_survival(r, s, gp_pi_time(pi), mass, gone / o->dt);
        st = gp_pi_period_add(&period, pi, pb, s, region, r, err);
        if (st == GP_OK)
            st = gp_result_push_history(r, gp_pi_time(pi), mass, err);
        if (st != GP_OK)
            break;
        while (st == GP_OK && next < out->n_times &&
               step_index(out->times[next], out->t0, o->dt) == s)
            st = fill_frame(pb, pi, &d, n, &r->frames[next++], err);
        if (st != GP_OK)
            break;
        int stop = gp_run_report(rc, s, n_steps, gp_pi_time(pi), mass);
        int due = rc->checkpoint_every > 0 && s % rc->checkpoint_every == 0 && s < n_steps;
        if (rc->checkpoint && (stop || due))
            st = call_snapshot(rc, pi, r, next, err);
        if (st == GP_OK && stop)
            st = gp_error_set(err, GP_ERR_INTERRUPTED,
                              "path integration: stopped at t = %.10g (step %ld of %ld)",
                              gp_pi_time(pi), s, n_steps);
    }
    gp_pi_stats ps;
    gp_pi_get_stats(pi, &ps);
    r->normalized = ps.normalized;
    r->truncation_loss = ps.step_loss_max;
    if (stats)
        *stats = ps;
    gp_pi_free(pi);
    if (st == GP_OK)
        gp_pi_period_finish(&period, out->t0, o->dt, r);
    if (st == GP_OK)
        st = step_warnings(pb, o->dt, r, err);
    if (st == GP_OK)
        st = mass_warnings(pb, o, &ps, r, err);
    if (st != GP_OK)
        gp_result_free(r);
    return st;
}
