/* Flow of the rattling (vibro-impact) model (MODELS.md §2.3): free flight
 * x'' + alpha x' = f0 + f1 (sin t - alpha cos t) in the gap -1 < x < 1, impacts at
 * x = +1 moving outward and x = -1 moving outward as events, v+ = -s v-.
 * Chatter (s < 1 with the force pushing into the wall): after an impact with speed |v+|
 * under the local acceleration a (pointing into the wall) the next flight lasts about
 * tau = 2 |v+| / |a|, and the whole impact sequence accumulates within tau / (1 - s)
 * (a geometric series: each impact multiplies the speed, and so the flight time, by s;
 * Budd & Dux, "Chattering and related behaviour in impact oscillators", Phil. Trans. R.
 * Soc. A 347, 1994). When that sum is below chatter_time, or the flight would leave the
 * wall by less than atol (a / 2 (tau / 2)^2, below what the guard x -+ 1 resolves), or
 * |v+| is negligible (below atol), the state sticks to the wall (x = +-1, v = 0) until the force at rest points back
 * into the gap: an event on the force, then release. Backwards in time the free flight
 * runs with impacts inverted (v- = -v+ / s); a stuck state, or a wall reached with a
 * negligible velocity (the past may be a sticking phase), cannot be traced back.
 * The free flight is linear: by default (GP_FLOW_AUTO) it is its closed form
 * (linear_piece.c) with the impacts located on it; with GP_FLOW_DOPRI5 the event-located
 * integrator, whose guards are checked at 4 points per step, so that a grazing excursion
 * past a wall shorter than a quarter step goes unseen (its depth is then below a h^2 / 128).
 * The stuck phase (a constant state until the force turns) always uses the integrator. */
#include "gearpi/model.h"
#include "model/flow_impl.h"
#include "model/linear_piece.h"
#include "model/model_keys.h"
#include "model/validate.h"

#include <math.h>
#include <stddef.h>

/* Free-flight right-hand side. */
static int free_rhs(double t, const double *y, double *dydt, void *params) {
    const gp_model *m = params;
    dydt[0] = y[1];
    dydt[1] = gp_rattle_force(m, t) - m->alpha * y[1];
    return 0;
}

/* Guard 0: x - 1 (rising along the integration: reaching the upper wall); guard 1: x + 1
 * (falling: reaching the lower wall). The same directions hold backwards in time. */
static void free_guards(double t, const double *y, double *g, void *params) {
    (void)t;
    (void)params;
    g[0] = y[0] - 1.0;
    g[1] = y[0] + 1.0;
}

typedef struct {
    const gp_model *m;
    int wall; /* +1 or -1 */
} stuck_params;

static int stuck_rhs(double t, const double *y, double *dydt, void *params) {
    (void)t;
    (void)y;
    (void)params;
    dydt[0] = 0.0;
    dydt[1] = 0.0;
    return 0;
}

/* The force at rest, signed so that it is positive while it presses into the wall. */
static void stuck_guard(double t, const double *y, double *g, void *params) {
    (void)y;
    const stuck_params *p = params;
    g[0] = p->wall * gp_rattle_force(p->m, t);
}

/* Sign of the force pressing on wall w at t (> 0: into the wall); an exact zero is
 * resolved by the sign a little later, along the direction of time. */
static int pressing(const gp_model *m, double t, int w) {
    double f = w * gp_rattle_force(m, t);
    if (f == 0.0)
        f = w * gp_rattle_force(m, t + 1e-7 * gp_model_period(m));
    return (f > 0.0) - (f < 0.0);
}

/* A flight that would leave the wall by less than this many atol is not resolved by the
 * guard x -+ 1 (x is stored near 1 with a resolution of about 2e-16) and counts as chatter. */
#define GP_RATTLE_DEPTH_FACTOR 1.0

/* A free flight that ends further than this outside the gap has missed an impact. */
#define GP_RATTLE_MISSED 1e-6

typedef struct {
    const gp_model *m;
    const gp_flow_opts *o;
    gp_flow_record *rec;
    double h_hint; /* first step of the next free flight (0: automatic) */
} rattle_ctx;

/* Forward: the state is on wall w (x = w exactly). Applies the impact law if it moves
 * outward, then decides between sticking and a new flight (with a first step that resolves
 * the predicted flight time). */
static void wall_forward(rattle_ctx *c, double t, gp_state *s, int w) {
    const gp_model *m = c->m;
    s->x = w;
    if (w * s->v > 0.0) {
        s->v = -m->restitution * s->v;
        c->rec->impacts++;
    }
    const double speed = fabs(s->v);
    const int press = pressing(m, t, w);
    if (speed <= c->o->atol) {
        if (press >= 0) {
            s->x = w;
            s->v = 0.0;
            s->stuck = w;
            c->rec->stick_events++;
        }
        return;
    }
    const double a = w * gp_model_accel(m, t, s->x, s->v); /* > 0: back to the wall */
    if (press > 0 && a > 0.0) {
        const double tau = 2.0 * speed / a;
        const double s_ = m->restitution;
        const double total = (s_ < 1.0) ? tau / (1.0 - s_) : tau;
        const double depth = 0.5 * speed * speed / a; /* how far the flight leaves the wall */
        if (total <= c->o->chatter_time || depth <= GP_RATTLE_DEPTH_FACTOR * c->o->atol) {
            s->v = 0.0;
            s->stuck = w;
            c->rec->stick_events++;
            return;
        }
        if (c->h_hint <= 0.0 || c->h_hint > 0.25 * tau)
            c->h_hint = 0.25 * tau;
    }
}

/* Backward: the state is on wall w moving inward (as after an impact): invert the law. */
static gp_status wall_backward(rattle_ctx *c, double t, gp_state *s, int w, gp_error *err) {
    const gp_model *m = c->m;
    s->x = w;
    if (w * s->v < 0.0) {
        if (fabs(s->v) <= c->o->atol)
            goto ambiguous;
        s->v = -s->v / m->restitution;
        c->rec->impacts++;
        return GP_OK;
    }
    if (s->v == 0.0 && pressing(m, t, w) >= 0)
        goto ambiguous;
    return GP_OK;
ambiguous:
    return gp_error_set(err, GP_ERR_UNSUPPORTED,
                        "rattle model flow backwards: the wall x = %d is reached at t = %.17g "
                        "with a negligible velocity v = %.3g; the past may be a sticking "
                        "phase and is not unique",
                        w, t, s->v);
}

/* Free flight in closed form (flight: the piece k = 0, c = alpha, W = 1) from (t, y) to t_to
 * or to the first wall: returns 0 (x = 1), 1 (x = -1) or -1, with *t_reached and y there. */
static int flight_closed(const gp_model *m, const gp_lin_piece *flight, double t, double t_to,
                         double y[2], double *t_reached, long *nsteps) {
    const int dir = (t_to >= t) ? 1 : -1;
    /* f1 (sin(t + s) - alpha cos(t + s)) = cc cos s + cs sin s */
    const double ct = cos(t), st = sin(t);
    const double cc = m->f1 * (st - m->alpha * ct), cs = m->f1 * (ct + m->alpha * st);
    gp_lin_motion mo;
    gp_lin_motion_init(&mo, flight, m->f0, cc, cs, y[0], y[1]);
    static const gp_lin_wall walls[2] = {{.level = 1.0, .side = -1}, {.level = -1.0, .side = 1}};
    double s_end;
    const int hit = gp_lin_motion_exit(&mo, dir, fabs(t_to - t), 2, walls, &s_end, y, nsteps);
    *t_reached = t_to;
    if (hit >= 0) {
        const double te = t + s_end;
        if ((dir > 0) ? (te < t_to) : (te > t_to))
            *t_reached = te;
    }
    return hit;
}

/* The flow on a working copy of the state (see gp_flow_rattle); flight NULL: the free
 * flights by the integrator. */
static gp_status rattle_flow(const gp_model *m, const gp_flow_opts *o, const gp_lin_piece *flight,
                             double t0, double t1, gp_state *s, gp_flow_record *rec,
                             gp_error *err) {
    const int dir = (t1 >= t0) ? 1 : -1;
    const double T = gp_model_period(m);
    rattle_ctx c = {.m = m, .o = o, .rec = rec, .h_hint = 0.0};
    if (s->stuck != GP_FREE) {
        if (s->stuck != GP_STUCK_HIGH && s->stuck != GP_STUCK_LOW)
            return gp_error_set(err, GP_ERR_INVALID, "rattle model flow: unknown stuck flag %d",
                                s->stuck);
        if (dir < 0 && t1 != t0)
            return gp_error_set(err, GP_ERR_UNSUPPORTED,
                                "rattle model flow: a state stuck to the wall x = %d at "
                                "t = %.17g cannot be integrated backwards",
                                s->stuck, t0);
        s->x = s->stuck;
        s->v = 0.0;
    } else if (fabs(s->x) > 1.0) {
        if (fabs(s->x) > 1.0 + 1e-9)
            return gp_error_set(err, GP_ERR_INVALID,
                                "rattle model flow: state (x, v) = (%.17g, %.17g) at t = %.17g "
                                "lies outside the gap [-1, 1]",
                                s->x, s->v, t0);
        s->x = (s->x > 0.0) ? 1.0 : -1.0;
    }

    double t = t0;
    long used = 0;
    while (t != t1) {
        if (used >= o->max_steps)
            return gp_flow_budget_error("rattle model flow", o->max_steps, t, s->x, s->v, err);
        gp_ode_opts oo;
        gp_ode_event ev;
        gp_ode_stats stats;
        double y[2] = {s->x, s->v};
        if (s->stuck != GP_FREE) {
            const int w = s->stuck;
            if (pressing(m, t, w) < 0) {
                s->stuck = GP_FREE; /* the force already points into the gap */
                continue;
            }
            stuck_params sp = {.m = m, .wall = w};
            gp_ode_system sys = {.dim = 2, .rhs = stuck_rhs, .n_guards = 1,
                                 .guards = stuck_guard, .direction = {-1}, .params = &sp};
            gp_flow_ode_opts(o, o->max_steps - used, T / 64.0, &oo);
            /* The state is constant; the step only limits how finely the force is sampled. */
            oo.h_max = (o->h_max > 0.0) ? fmin(o->h_max, T / 16.0) : T / 16.0;
            gp_status st = gp_ode_integrate(&sys, &oo, t, t1, y, &ev, &stats, err);
            used += stats.steps + stats.rejected;
            rec->steps += stats.steps;
            if (st != GP_OK)
                return gp_error_prefix(err, "rattle model flow stuck at x = %d from t = %.17g", w,
                                       t);
            if (ev.guard < 0) {
                t = t1;
                break;
            }
            t = ev.t;
            s->x = w;
            s->v = 0.0;
            s->stuck = GP_FREE;
            c.h_hint = 0.0;
            continue;
        }

        /* Free flight, possibly starting on a wall. */
        if (fabs(s->x) == 1.0) {
            const int w = (s->x > 0.0) ? 1 : -1;
            if (dir > 0) {
                wall_forward(&c, t, s, w);
                if (s->stuck != GP_FREE)
                    continue;
            } else {
                gp_status st = wall_backward(&c, t, s, w, err);
                if (st != GP_OK)
                    return st;
            }
            y[0] = s->x;
            y[1] = s->v;
        }
        int guard;        /* wall reached: 0 (x = 1), 1 (x = -1), or -1 */
        double t_reached; /* its time, or the end of the flight computed */
        if (flight) {
            const double t_to = (fabs(t1 - t) > 16.0 * flight->step)
                                    ? t + dir * 16.0 * flight->step
                                    : t1; /* short pieces keep the closed form's terms small */
            long nsteps = 0;
            guard = flight_closed(m, flight, t, t_to, y, &t_reached, &nsteps);
            used += nsteps;
            rec->steps += nsteps;
            if (!isfinite(y[0]) || !isfinite(y[1]))
                return gp_error_set(err, GP_ERR_NUMERIC,
                                    "rattle model flow, free flight from t = %.17g, (x, v) = "
                                    "(%.17g, %.17g): the state is not finite near t = %.17g",
                                    t, s->x, s->v, t_reached);
            if (guard < 0 && t_reached != t1) {
                s->x = y[0];
                s->v = y[1];
                if (fabs(s->x) > 1.0) /* within rounding of the wall: on it */
                    s->x = (s->x > 0.0) ? 1.0 : -1.0;
                t = t_reached;
                continue;
            }
        } else {
            gp_ode_system sys = {.dim = 2, .rhs = free_rhs, .n_guards = 2,
                                 .guards = free_guards, .direction = {+1, -1},
                                 .params = (void *)m};
            gp_flow_ode_opts(o, o->max_steps - used, c.h_hint, &oo);
            gp_status st = gp_ode_integrate(&sys, &oo, t, t1, y, &ev, &stats, err);
            used += stats.steps + stats.rejected;
            rec->steps += stats.steps;
            if (st != GP_OK)
                return gp_error_prefix(err,
                                       "rattle model flow, free flight from t = %.17g, (x, v) = "
                                       "(%.17g, %.17g)",
                                       t, s->x, s->v);
            c.h_hint = stats.h_last;
            guard = ev.guard;
            t_reached = ev.t;
        }
        s->x = y[0];
        s->v = y[1];
        if (fabs(s->x) > 1.0 + GP_RATTLE_MISSED)
            return gp_error_set(err, GP_ERR_NUMERIC,
                                "rattle model flow: an impact was missed, the free flight from "
                                "t = %.17g ended outside the gap at (x, v) = (%.17g, %.17g)",
                                t, s->x, s->v);
        if (guard < 0) {
            if (fabs(s->x) > 1.0)
                s->x = (s->x > 0.0) ? 1.0 : -1.0; /* the returned state lies in the gap */
            t = t1;
            break;
        }
        t = t_reached;
        s->x = (guard == 0) ? 1.0 : -1.0; /* on the wall; the wall step applies the law */
        if (t == t1 && dir > 0)
            wall_forward(&c, t, s, (int)s->x);
        else if (t == t1) {
            gp_status stb = wall_backward(&c, t, s, (int)s->x, err);
            if (stb != GP_OK)
                return stb;
        }
    }
    return GP_OK;
}

gp_status gp_flow_rattle(const gp_model *m, const gp_flow_opts *o, double t0, double t1,
                         gp_state *s, gp_flow_record *rec, gp_error *err) {
    gp_state work = *s; /* s changes only on success */
    gp_lin_piece piece;
    const int closed = o->method != GP_FLOW_DOPRI5 && isfinite(m->f0) && isfinite(m->f1) &&
                       gp_lin_piece_init(&piece, 0.0, m->alpha, 1.0) == 0;
    gp_status st = rattle_flow(m, o, closed ? &piece : NULL, t0, t1, &work, rec, err);
    if (st == GP_OK)
        *s = work;
    return st;
}

/* ---- the model's entry (model.h, src/model/models.def) ------------------------------ */

static const double two_pi = 6.283185307179586476925286766559;

static double rattle_period(const gp_model *m) {
    (void)m;
    return two_pi; /* omega = 1 */
}

static double rattle_accel(const gp_model *m, double t, double x, double v) {
    (void)x;
    return gp_rattle_force(m, t) - m->alpha * v;
}

/* Finite values, damping > 0, restitution in (0, 1]. */
static gp_status rattle_check(const gp_model *m, const char **param, gp_error *err) {
    gp_model_named p[] = {{"alpha", m->alpha},
                          {"f0", m->f0},
                          {"f1", m->f1},
                          {"restitution", m->restitution}};
    gp_status st = gp_model_check_finite(p, (int)(sizeof p / sizeof p[0]), param, err);
    if (st != GP_OK)
        return st;
    if (!(m->alpha > 0))
        return gp_model_fail(param, "alpha", err, "damping must be positive", m->alpha);
    if (!(m->restitution > 0 && m->restitution <= 1))
        return gp_model_fail(param, "restitution", err, "restitution must lie in (0, 1]",
                             m->restitution);
    return GP_OK;
}

static const gp_case_key rattle_keys[] = {
    GP_MODEL_KEY("alpha", GP_CASE_KEY_FROM_PHYSICAL, alpha, "damping, > 0"),
    GP_MODEL_KEY("f0", GP_CASE_KEY_FROM_PHYSICAL, f0, "static load (smooth: before subtracting a0)"),
    GP_MODEL_KEY("f1", GP_CASE_KEY_FROM_PHYSICAL, f1, "harmonic load (rattle: excitation amplitude)"),
    GP_MODEL_KEY("restitution", 0, restitution, "s in (0, 1]: v+ = -s v- at an impact"),
};

const gp_model_info gp_model_rattle = {
    .name = "rattle",
    .summary = "x'' + alpha x' = f0 + f1 (sin t - alpha cos t) + xi, impacts at x = +-1",
    .coords = {"x", "v"},
    .period = rattle_period,
    .accel = rattle_accel,
    .impact = GP_MODEL_WALLS,
    .check = rattle_check,
    .flow = gp_flow_rattle,
    .keys = rattle_keys,
    .n_keys = GP_MODEL_N_KEYS(rattle_keys),
};
