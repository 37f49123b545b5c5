/* Flow of the piecewise-linear backlash model with square-wave mesh stiffness (MODELS.md §2.2):
 * u'' + alpha u' + kappa(t) g(u) = f0 + f1 cos(Omega t).
 * The flow is a hybrid system (as in SUNDIALS-style event handling, cf. Hairer, Nørsett &
 * Wanner I, II.6): the time axis is cut at the stiffness switches k T and k T + duty T
 * (the stiffness of a segment is the one of its interior); inside a segment the motion
 * follows the linear law of the current contact region (drive side u >= 1, separated
 * |u| < 1, back side u <= -1) and the crossings of u = +-1 out of that region are events,
 * so no piece ever straddles a kink of g. On each piece the law is linear with constant
 * coefficients: by default (GP_FLOW_AUTO) the motion is its closed form (linear_piece.c)
 * and the crossings are located on it; with GP_FLOW_DOPRI5 the event-located Dormand–Prince
 * integrator of ode.h. Works in either direction of time.
 * With the excitation of MODELS.md §8.4 the regions are those of u - e(t), the back side
 * begins at -gap.coast, the segments are cut at the table points, and the closed form is
 * kept only where it holds (closed_form_holds): a stiffness constant on each segment, the
 * load f0 + f1 cos(Omega t) alone, no transmission error. */
#include "gearpi/model.h"
#include "model/flow_impl.h"
#include "model/linear_piece.h"
#include "model/model_keys.h"
#include "model/validate.h"

#include <math.h>
#include <stddef.h>

typedef struct {
    const gp_model *m;
    double kappa; /* stiffness of the current segment (piecewise constant stiffness) */
    int region;   /* -1, 0, +1 */
    int excited;  /* MODELS.md §8.4: load(t), e(t), the coast clearance; kappa(t) if vary */
    int vary;     /* the stiffness varies inside a segment (Fourier, linear table) */
    double coast; /* back-side contact below u - e = -coast */
} pw_params;

static int pw_rhs(double t, const double *y, double *dydt, void *params) {
    const pw_params *p = params;
    const gp_model *m = p->m;
    double g = 0.0;
    if (p->excited) {
        const double u = y[0] - gp_model_te(m, t, NULL);
        const double kappa = p->vary ? gp_model_stiffness(m, t) : p->kappa;
        if (p->region > 0)
            g = u - 1.0;
        else if (p->region < 0)
            g = u + p->coast;
        dydt[0] = y[1];
        dydt[1] = gp_model_load(m, t) - m->alpha * y[1] - kappa * g;
        return isfinite(dydt[1]) ? 0 : -1;
    }
    if (p->region > 0)
        g = y[0] - 1.0;
    else if (p->region < 0)
        g = y[0] + 1.0;
    dydt[0] = y[1];
    dydt[1] = m->f0 + m->f1 * cos(m->omega * t) - m->alpha * y[1] - p->kappa * g;
    return 0;
}

/* Separated: guard 0 is u - 1 (rising: into drive-side contact), guard 1 is u + 1
 * (falling: into back-side contact). In contact: guard 0 is u -+ 1 towards separation.
 * Excited: u - e(t) in place of u, and -coast in place of -1. */
static void pw_guards(double t, const double *y, double *g, void *params) {
    const pw_params *p = params;
    if (p->excited) {
        const double u = y[0] - gp_model_te(p->m, t, NULL);
        if (p->region == 0) {
            g[0] = u - 1.0;
            g[1] = u + p->coast;
        } else {
            g[0] = (p->region > 0) ? u - 1.0 : u + p->coast;
        }
        return;
    }
    if (p->region == 0) {
        g[0] = y[0] - 1.0;
        g[1] = y[0] + 1.0;
    } else {
        g[0] = (p->region > 0) ? y[0] - 1.0 : y[0] + 1.0;
    }
}

/* Region of a start state; on a boundary the side the motion goes to (in the direction
 * of integration dir), by the velocity, then by the acceleration. Excited: of u - e(t),
 * with the boundaries 1 and -coast. */
static int start_region(const gp_model *m, double t, double x, double v, int dir) {
    if (gp_model_excitation(m)) {
        double rate;
        const double u = x - gp_model_te(m, t, &rate), c = gp_model_coast(m);
        if (u > 1.0)
            return 1;
        if (u < -c)
            return -1;
        if (u > -c && u < 1.0)
            return 0;
        const double w = (u > 0.0) ? 1.0 : -1.0;
        double side = dir * (v - rate) * w;
        if (side == 0.0)
            side = gp_model_accel(m, t, x, v) * w;
        return side > 0.0 ? (int)w : 0;
    }
    if (x > 1.0)
        return 1;
    if (x < -1.0)
        return -1;
    if (fabs(x) < 1.0)
        return 0;
    const double w = (x > 0.0) ? 1.0 : -1.0; /* the boundary u = w */
    double side = dir * v * w;               /* > 0: moving into contact */
    if (side == 0.0)
        side = gp_model_accel(m, t, x, v) * w;
    return side > 0.0 ? (int)w : 0;
}

static gp_status flow_dopri(const gp_model *m, const gp_flow_opts *o, double t0, double t1,
                            gp_state *s, gp_flow_record *rec, gp_error *err) {
    const int dir = (t1 >= t0) ? 1 : -1;
    double y[2] = {s->x, s->v};
    double t = t0;
    double h_hint = 0.0;
    long used = 0;
    const unsigned exc = gp_model_excitation(m);
    pw_params p = {.m = m,
                   .kappa = 0.0,
                   .region = start_region(m, t0, s->x, s->v, dir),
                   .excited = exc != 0u,
                   .vary = (exc & (GP_EXCITATION_FOURIER | GP_EXCITATION_TABLE_LINEAR)) != 0u,
                   .coast = gp_model_coast(m)};
    gp_ode_system sys = {.dim = 2, .rhs = pw_rhs, .guards = pw_guards, .params = &p};

    while (t != t1) {
        const double ts = gp_next_switch(m, t, dir);
        const int at_switch = (dir > 0) ? (ts <= t1) : (ts >= t1);
        const double te = at_switch ? ts : t1;
        p.kappa = gp_model_stiffness(m, 0.5 * (t + te));
        while (t != te) {
            if (used >= o->max_steps)
                return gp_flow_budget_error("piecewise model flow", o->max_steps, t, y[0],
                                            y[1], err);
            if (p.region == 0) {
                sys.n_guards = 2;
                sys.direction[0] = +1;
                sys.direction[1] = -1;
            } else {
                sys.n_guards = 1;
                sys.direction[0] = -p.region;
            }
            gp_ode_opts oo;
            gp_flow_ode_opts(o, o->max_steps - used, h_hint, &oo);
            gp_ode_event ev;
            gp_ode_stats stats;
            gp_status st = gp_ode_integrate(&sys, &oo, t, te, y, &ev, &stats, err);
            used += stats.steps + stats.rejected;
            rec->steps += stats.steps;
            if (st != GP_OK)
                return gp_error_prefix(err,
                                       "piecewise model flow from t = %.17g, (x, v) = (%.17g, "
                                       "%.17g) (region %d, kappa %g)",
                                       t0, s->x, s->v, p.region, p.kappa);
            if (stats.h_last > 0.0)
                h_hint = stats.h_last;
            const double t_reached = (ev.guard >= 0) ? ev.t : te;
            if (p.region != 0)
                rec->time_in_contact += fabs(t_reached - t);
            t = t_reached;
            if (ev.guard >= 0) {
                rec->contact_crossings++;
                if (p.region == 0)
                    p.region = (ev.guard == 0) ? 1 : -1;
                else
                    p.region = 0;
            }
        }
        if (at_switch)
            rec->switches++;
    }
    s->x = y[0];
    s->v = y[1];
    s->stuck = GP_FREE;
    return GP_OK;
}

#define CLOSED_LEVELS 16 /* stiffness levels of the closed-form flow (a step table's) */

/* The contact law with stiffness kappa among the pieces set up so far (the square wave's
 * kappa1 and kappa2, a step table's levels), set up when first needed; pieces[0] is the
 * separated law. */
static const gp_lin_piece *contact_piece(gp_lin_piece *pieces, int *n, double kappa,
                                         const gp_model *m) {
    for (int i = 1; i < *n; i++)
        if (pieces[i].k == kappa)
            return &pieces[i];
    gp_lin_piece *L = &pieces[*n < CLOSED_LEVELS + 1 ? (*n)++ : CLOSED_LEVELS];
    gp_lin_piece_init(L, kappa, m->alpha, m->omega); /* applies: checked by gp_flow_piecewise */
    return L;
}

/* The closed-form flow: the separated law and the contact law of each stiffness level,
 * each set up when first needed. Back-side contact below u = -coast (MODELS.md §8.4). */
static gp_status flow_closed(const gp_model *m, const gp_flow_opts *o, double t0, double t1,
                             gp_state *s, gp_flow_record *rec, gp_error *err) {
    gp_lin_piece pieces[CLOSED_LEVELS + 1];
    int n_pieces = 1;
    gp_lin_piece_init(&pieces[0], 0.0, m->alpha, m->omega);
    const double coast = gp_model_coast(m);
    const int dir = (t1 >= t0) ? 1 : -1;
    double x = s->x, v = s->v;
    double t = t0;
    long used = 0;
    int region = start_region(m, t0, x, v, dir);
    while (t != t1) {
        const double ts = gp_next_switch(m, t, dir);
        const int at_switch = (dir > 0) ? (ts <= t1) : (ts >= t1);
        const double te = at_switch ? ts : t1;
        const double kappa = gp_model_stiffness(m, 0.5 * (t + te));
        const gp_lin_piece *contact = contact_piece(pieces, &n_pieces, kappa, m);
        while (t != te) {
            if (used >= o->max_steps)
                return gp_flow_budget_error("piecewise model flow", o->max_steps, t, x, v, err);
            const double ph = m->omega * t;
            const double cc = m->f1 * cos(ph), cs = -m->f1 * sin(ph);
            gp_lin_motion mo;
            gp_lin_wall walls[2];
            int n_walls;
            if (region == 0) {
                gp_lin_motion_init(&mo, &pieces[0], m->f0, cc, cs, x, v);
                walls[0] = (gp_lin_wall){.level = 1.0, .side = -1};
                walls[1] = (gp_lin_wall){.level = -coast, .side = +1};
                n_walls = 2;
            } else {
                const double level = (region > 0) ? 1.0 : -coast;
                gp_lin_motion_init(&mo, contact, m->f0 + level * kappa, cc, cs, x, v);
                walls[0] = (gp_lin_wall){.level = level, .side = region};
                n_walls = 1;
            }
            /* pieces of at most 16 sampling steps, so that the terms of the closed form (the
             * drift c0 s / c of a separated piece, the growth of its free part backwards)
             * stay of the size of the state */
            const double chunk = 16.0 * mo.L->step;
            const double tt = (fabs(te - t) > chunk) ? t + dir * chunk : te;
            double s_end, y[2];
            long nsteps = 0;
            const int hit = gp_lin_motion_exit(&mo, dir, fabs(tt - t), n_walls, walls, &s_end, y,
                                               &nsteps);
            used += nsteps;
            rec->steps += nsteps;
            if (!isfinite(y[0]) || !isfinite(y[1]))
                return gp_error_set(err, GP_ERR_NUMERIC,
                                    "piecewise model flow from t = %.17g, (x, v) = (%.17g, "
                                    "%.17g): the state is not finite near t = %.17g (region %d, "
                                    "kappa %g)",
                                    t0, s->x, s->v, t + s_end, region, kappa);
            double t_reached = tt;
            if (hit >= 0) {
                t_reached = t + s_end;
                if ((dir > 0) ? (t_reached > tt) : (t_reached < tt))
                    t_reached = tt;
            }
            if (region != 0)
                rec->time_in_contact += fabs(t_reached - t);
            t = t_reached;
            x = y[0];
            v = y[1];
            if (hit >= 0) {
                rec->contact_crossings++;
                region = (region == 0) ? ((hit == 0) ? 1 : -1) : 0;
            }
        }
        if (at_switch)
            rec->switches++;
    }
    s->x = x;
    s->v = v;
    s->stuck = GP_FREE;
    return GP_OK;
}

/* Whether the closed form holds: constant stiffness between switches (the square wave, a
 * step table of at most CLOSED_LEVELS levels), the load f0 + f1 cos(omega t) alone, no
 * transmission error; the coast clearance is only a wall's level. */
static int closed_form_holds(const gp_model *m) {
    const unsigned exc = gp_model_excitation(m);
    if (exc & ~(unsigned)(GP_EXCITATION_COAST | GP_EXCITATION_TABLE_STEP))
        return 0;
    if (!isfinite(m->f0) || !isfinite(m->f1) || !gp_lin_piece_applies(0.0, m->alpha, m->omega))
        return 0;
    if (m->stiffness_kind == GP_STIFFNESS_OWN)
        return gp_lin_piece_applies(m->kappa1, m->alpha, m->omega) &&
               gp_lin_piece_applies(m->kappa2, m->alpha, m->omega);
    const gp_mesh_table *tb = &m->stiffness_table;
    int levels = 0;
    for (int i = 0; i < tb->n; i++) {
        if (!gp_lin_piece_applies(tb->value[i], m->alpha, m->omega))
            return 0;
        int seen = 0;
        for (int j = 0; j < i && !seen; j++)
            seen = tb->value[j] == tb->value[i];
        levels += !seen;
    }
    return levels <= CLOSED_LEVELS;
}

gp_status gp_flow_piecewise(const gp_model *m, const gp_flow_opts *o, double t0, double t1,
                            gp_state *s, gp_flow_record *rec, gp_error *err) {
    if (o->method != GP_FLOW_DOPRI5 && closed_form_holds(m))
        return flow_closed(m, o, t0, t1, s, rec, err);
    return flow_dopri(m, o, t0, t1, s, rec, err);
}

/* ---- the model's entry (model.h, src/model/models.def) ------------------------------ */

static const double two_pi = 6.283185307179586476925286766559;

static double pw_period(const gp_model *m) {
    return m->load_base > 1 ? gp_model_case_period(m) : two_pi / m->omega;
}

static double pw_stiffness(const gp_model *m, double t) {
    if (m->stiffness_kind != GP_STIFFNESS_OWN)
        return gp_excited_stiffness(m, t);
    return gp_square_wave_stiffness(m, t);
}

static double pw_accel(const gp_model *m, double t, double x, double v) {
    if (gp_model_excitation(m))
        return gp_model_load(m, t) - m->alpha * v -
               gp_model_stiffness(m, t) *
                   gp_backlash_coast(x - gp_model_te(m, t, NULL), gp_model_coast(m));
    return m->f0 + m->f1 * cos(m->omega * t) - m->alpha * v -
           gp_model_stiffness(m, t) * gp_backlash(x);
}

/* Finite values, damping, frequency and stiffness phases > 0, duty in (0, 1). (That the
 * stiffness averages to 1 is the case reader's check.) */
static gp_status pw_check(const gp_model *m, const char **param, gp_error *err) {
    gp_model_named p[] = {{"alpha", m->alpha}, {"f0", m->f0},         {"f1", m->f1},
                          {"omega", m->omega}, {"kappa1", m->kappa1}, {"kappa2", m->kappa2},
                          {"duty", m->duty}};
    gp_status st = gp_model_check_finite(p, (int)(sizeof p / sizeof p[0]), param, err);
    if (st != GP_OK)
        return st;
    if (!(m->alpha > 0))
        return gp_model_fail(param, "alpha", err, "damping must be positive", m->alpha);
    if (!(m->omega > 0))
        return gp_model_fail(param, "omega", err, "frequency must be positive", m->omega);
    const int own = m->stiffness_kind == GP_STIFFNESS_OWN;
    if (own && !(m->kappa1 > 0))
        return gp_model_fail(param, "kappa1", err, "stiffness must be positive", m->kappa1);
    if (own && !(m->kappa2 > 0))
        return gp_model_fail(param, "kappa2", err, "stiffness must be positive", m->kappa2);
    if (own && !(m->duty > 0 && m->duty < 1))
        return gp_model_fail(param, "duty", err, "duty ratio Th/T must lie in (0, 1)", m->duty);
    return gp_excitation_check(m, param, err);
}

static const gp_case_key pw_keys[] = {
    GP_MODEL_KEY("alpha", GP_CASE_KEY_FROM_PHYSICAL, alpha, "damping, > 0"),
    {.section = "model", .key = "duty", .type = GP_CASE_KEY_NUMBER,
     .def_value = GP_MODEL_DUTY_DEFAULT, .range = "(0, 1)",
     .flags = GP_CASE_KEY_IN_MODEL | GP_CASE_KEY_FROM_PHYSICAL,
     .field = (ptrdiff_t)offsetof(gp_model, duty),
     .help = "Th/T: the share of the period with kappa1"},
    GP_MODEL_KEY("f0", GP_CASE_KEY_FROM_PHYSICAL, f0, "static load (smooth: before subtracting a0)"),
    GP_MODEL_KEY("f1", GP_CASE_KEY_FROM_PHYSICAL, f1, "harmonic load (rattle: excitation amplitude)"),
    GP_EXCITATION_GAP_KEY,
    GP_MODEL_KEY("kappa1", GP_CASE_KEY_FROM_PHYSICAL, kappa1,
                 "stiffness on [0, duty T), > 0; duty kappa1 + (1 - duty) kappa2 = 1"),
    GP_MODEL_KEY("kappa2", GP_CASE_KEY_FROM_PHYSICAL, kappa2, "stiffness on [duty T, T), > 0"),
    GP_EXCITATION_LOAD_KEYS,
    GP_MODEL_KEY("omega", GP_CASE_KEY_FROM_PHYSICAL, omega,
                 "excitation frequency over natural frequency, > 0"),
    GP_EXCITATION_STIFFNESS_KEYS,
    GP_EXCITATION_TE_KEYS,
};

const gp_model_info gp_model_piecewise = {
    .name = "piecewise",
    .summary = "u'' + alpha u' + kappa(t) g(u) = f0 + f1 cos(Omega t) + xi",
    .coords = {"u", "v"},
    .period = pw_period,
    .stiffness = pw_stiffness,
    .accel = pw_accel,
    .switch_times = gp_square_wave_switch_times,
    .impact = GP_MODEL_CONTACT,
    .check = pw_check,
    .flow = gp_flow_piecewise,
    .keys = pw_keys,
    .n_keys = GP_MODEL_N_KEYS(pw_keys),
};
