/* The adaptive driver of the Dormand–Prince 5(4) pair: automatic first step (Hairer,
 * Nørsett & Wanner, Solving ODEs I, II.4, "starting step size"), the PI step-size
 * controller with the DOPRI5 constants (ibid. IV.2: exponents 0.2 - 0.75 beta and beta,
 * beta = 0.04, safety 0.9, factors in [0.2, 10]; the powers as one exp of logarithms, the
 * previous error's kept from the last step), FSAL reuse of the last stage, steps cut to land
 * exactly on t1, and event location on the dense output of every accepted step (events.c).
 * Either direction of time. */
#include "gearpi/ode.h"
#include "ode/events.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#define SAFETY 0.9
#define BETA 0.04
#define EXPO (0.2 - 0.75 * BETA)
#define FAC_MIN 0.2  /* smallest change of an accepted step */
#define FAC_MAX 10.0 /* largest change of an accepted step */
#define FAC_REJECT_MIN 0.1

void gp_ode_opts_default(gp_ode_opts *o) {
    o->rtol = 1e-10;
    o->atol = 1e-12;
    o->h_init = 0.0;
    o->h_max = 0.0;
    o->event_tol = 1e-13;
    o->max_steps = 1000000;
}

static int all_finite(const double *y, int n) {
    for (int i = 0; i < n; i++)
        if (!isfinite(y[i]))
            return 0;
    return 1;
}

/* "(y0, y1, ...)" for messages. */
static void format_state(char *buf, size_t size, const double *y, int n) {
    size_t used = 0;
    used += (size_t)snprintf(buf + used, size - used, "(");
    for (int i = 0; i < n && used < size; i++)
        used += (size_t)snprintf(buf + used, size - used, "%s%.17g", i ? ", " : "", y[i]);
    if (used < size)
        snprintf(buf + used, size - used, ")");
}

/* Scaled max-norm of the error (the mixed test of ode.h); <= 1 accepts the step. */
static double error_norm(const gp_dopri5_step *st, double rtol, double atol) {
    double worst = 0.0;
    for (int i = 0; i < st->dim; i++) {
        const double sc = atol + rtol * fmax(fabs(st->y0[i]), fabs(st->y1[i]));
        const double r = fabs(st->err[i]) / sc;
        if (!(r <= worst))
            worst = r; /* also propagates NaN */
    }
    return worst;
}

/* Starting step size, first half (Hairer, Nørsett & Wanner I, II.4): the ratio of the
 * sizes of y and y' in the norm of the tolerance. Returns a magnitude. */
static double initial_step(const gp_ode_opts *o, int n, const double *y0, const double *f0,
                           double span) {
    double d0 = 0.0, d1 = 0.0;
    for (int i = 0; i < n; i++) {
        const double sc = o->atol + o->rtol * fabs(y0[i]);
        d0 += (y0[i] / sc) * (y0[i] / sc);
        d1 += (f0[i] / sc) * (f0[i] / sc);
    }
    d0 = sqrt(d0 / n);
    d1 = sqrt(d1 / n);
    double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    h0 = fmin(h0, span);
    if (o->h_max > 0.0)
        h0 = fmin(h0, o->h_max);
    return h0;
}

/* Second half: one Euler probe of (signed) size h0 estimates y'' and the step is chosen
 * so that max(|y'|, |y''|) h^5 = 0.01, at most 100 |h0|. Returns a magnitude. */
static double refine_initial_step(const gp_ode_system *sys, const gp_ode_opts *o, double t0,
                                  const double *y0, const double *f0, double h0, double span,
                                  long *evals, int *fail) {
    const int n = sys->dim;
    double y1[GP_ODE_MAX_DIM], f1[GP_ODE_MAX_DIM];
    for (int i = 0; i < n; i++)
        y1[i] = y0[i] + h0 * f0[i];
    (*evals)++;
    if (sys->rhs(t0 + h0, y1, f1, sys->params) != 0 || !all_finite(f1, n)) {
        *fail = 1;
        return fabs(h0);
    }
    double d1 = 0.0, d2 = 0.0;
    for (int i = 0; i < n; i++) {
        const double sc = o->atol + o->rtol * fabs(y0[i]);
        d1 += (f0[i] / sc) * (f0[i] / sc);
        d2 += ((f1[i] - f0[i]) / sc) * ((f1[i] - f0[i]) / sc);
    }
    d1 = sqrt(d1 / n);
    d2 = sqrt(d2 / n) / fabs(h0);
    const double dm = fmax(d1, d2);
    const double h1 = (dm <= 1e-15) ? fmax(1e-6, fabs(h0) * 1e-3) : pow(0.01 / dm, 0.2);
    double h = fmin(100.0 * fabs(h0), h1);
    h = fmin(h, span);
    if (o->h_max > 0.0)
        h = fmin(h, o->h_max);
    return h;
}

gp_status gp_ode_integrate(const gp_ode_system *sys, const gp_ode_opts *opts, double t0,
                           double t1, double *y, gp_ode_event *event, gp_ode_stats *stats,
                           gp_error *err) {
    gp_ode_opts defaults;
    if (!opts) {
        gp_ode_opts_default(&defaults);
        opts = &defaults;
    }
    if (!sys || !sys->rhs || sys->dim < 1 || sys->dim > GP_ODE_MAX_DIM || sys->n_guards < 0 ||
        sys->n_guards > GP_ODE_MAX_GUARDS || (sys->n_guards > 0 && !sys->guards) || !y)
        return gp_error_set(err, GP_ERR_INVALID, "ode: invalid system");
    if (!(opts->rtol >= 0.0 && opts->atol >= 0.0 && opts->rtol + opts->atol > 0.0) ||
        !(opts->event_tol > 0.0) || !isfinite(t0) || !isfinite(t1))
        return gp_error_set(err, GP_ERR_INVALID, "ode: invalid options or times");
    const int n = sys->dim;
    gp_ode_stats local_stats;
    gp_ode_stats *sts = stats ? stats : &local_stats;
    memset(sts, 0, sizeof *sts);
    if (event) {
        event->guard = -1;
        event->direction = 0;
        event->t = t1;
    }
    char buf[512];
    if (!all_finite(y, n)) {
        format_state(buf, sizeof buf, y, n);
        return gp_error_set(err, GP_ERR_INVALID, "ode: non-finite state at t = %.17g, y = %s",
                            t0, buf);
    }
    if (t0 == t1)
        return GP_OK;

    const double dir = (t1 > t0) ? 1.0 : -1.0;
    const double span = fabs(t1 - t0);
    gp_dopri5_step st;
    st.dim = n;
    st.t = t0;
    for (int i = 0; i < n; i++)
        st.y0[i] = y[i];
    sts->rhs_evals++;
    if (sys->rhs(t0, st.y0, st.k[0], sys->params) != 0 || !all_finite(st.k[0], n)) {
        format_state(buf, sizeof buf, y, n);
        return gp_error_set(err, GP_ERR_NUMERIC,
                            "ode: right-hand side failed at t = %.17g, y = %s", t0, buf);
    }

    double h;
    /* A hint at the round-off level of t (left by a segment a few ulp long) is no hint. */
    if (opts->h_init > 64.0 * DBL_EPSILON * fmax(fabs(t0), 1.0)) {
        h = fmin(opts->h_init, span);
        if (opts->h_max > 0.0)
            h = fmin(h, opts->h_max);
    } else {
        int fail = 0;
        const double h0 = initial_step(opts, n, st.y0, st.k[0], span);
        h = refine_initial_step(sys, opts, t0, st.y0, st.k[0], dir * h0, span, &sts->rhs_evals,
                                &fail);
        if (fail)
            h = h0;
    }

    gp_event_state es;
    gp_event_init(&es, sys, t0, st.y0);

    double t = t0;
    const double log_floor = log(1e-4);
    double log_err_prev = log_floor; /* log of max(previous error, 1e-4) */
    int rejected_last = 0;
    sts->h_last = h;
    for (;;) {
        if (sts->steps + sts->rejected >= opts->max_steps) {
            format_state(buf, sizeof buf, st.y0, n);
            return gp_error_set(err, GP_ERR_STEP,
                                "ode: %ld steps reached at t = %.17g, y = %s (towards t1 = %.17g)",
                                opts->max_steps, t, buf, t1);
        }
        if (opts->h_max > 0.0)
            h = fmin(h, opts->h_max);
        const double h_uncut = h;
        int last = 0;
        if (h >= fabs(t1 - t) * (1.0 - 4.0 * DBL_EPSILON)) {
            h = fabs(t1 - t);
            last = 1;
        }
        if (!last && h <= 8.0 * DBL_EPSILON * fmax(fabs(t), DBL_MIN / DBL_EPSILON)) {
            format_state(buf, sizeof buf, st.y0, n);
            return gp_error_set(err, GP_ERR_STEP,
                                "ode: step size underflow (h = %.3g) at t = %.17g, y = %s", h,
                                t, buf);
        }
        st.t = t;
        st.h = last ? (t1 - t) : dir * h;
        if (gp_dopri5_step_take(sys, &st) != GP_OK) {
            format_state(buf, sizeof buf, st.y0, n);
            return gp_error_set(err, GP_ERR_NUMERIC,
                                "ode: right-hand side failed in the step from t = %.17g, y = %s",
                                t, buf);
        }
        sts->rhs_evals += 6;
        const double e = error_norm(&st, opts->rtol, opts->atol);
        if (!(e <= 1.0)) {
            /* Reject (also when the trial produced NaN or Inf): shrink and retry. */
            sts->rejected++;
            const double fac = isfinite(e) ? fmax(FAC_REJECT_MIN, SAFETY * exp(-0.2 * log(e)))
                                           : FAC_REJECT_MIN;
            h *= fac;
            rejected_last = 1;
            continue;
        }
        sts->steps++;
        const double t_end = last ? t1 : t + st.h;

        int guard, edir;
        double te, ye[GP_ODE_MAX_DIM];
        if (gp_event_find(&es, sys, &st, t_end, opts->event_tol, &guard, &edir, &te, ye)) {
            for (int i = 0; i < n; i++)
                y[i] = ye[i];
            sts->h_last = fmax(h, fabs(te - t));
            if (event) {
                event->guard = guard;
                event->direction = edir;
                event->t = te;
            }
            return GP_OK;
        }

        /* PI controller (Gustafsson; the constants of Hairer's DOPRI5):
         * fac = SAFETY ec^-EXPO err_prev^BETA, as one exp of the logarithms. */
        const double log_ec = log(fmax(e, 1e-10));
        double fac = SAFETY * exp(BETA * log_err_prev - EXPO * log_ec);
        fac = fmin(FAC_MAX, fmax(FAC_MIN, fac));
        if (rejected_last)
            fac = fmin(fac, 1.0);
        log_err_prev = (e > 1e-4) ? log_ec : log_floor;
        rejected_last = 0;
        double h_next = h * fac;
        if (last)
            h_next = fmax(h_next, h_uncut);
        sts->h_last = h_next;

        t = t_end;
        for (int i = 0; i < n; i++) {
            st.y0[i] = st.y1[i];
            st.k[0][i] = st.k[6][i];
        }
        if (last) {
            for (int i = 0; i < n; i++)
                y[i] = st.y1[i];
            return GP_OK;
        }
        h = h_next;
    }
}
