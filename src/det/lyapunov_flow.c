/* The variational flow of the three models (docs/CHAOS.md): the state and its tangent
 * vectors integrated together, Y' = J(t, y) Y, by the event-located RK 4(5) integrator of
 * ode.h, with the hybrid rules of gp_model_flow (docs/MODELS.md §2.1-§2.3) and the saltation
 * matrix of each event:
 * - stiffness switches of the square wave at fixed instants: the switching surface
 *   t = t_s does not depend on the state, so S = I (the vector field jumps, the flow's
 *   derivative does not);
 * - the kinks of g at |u| = 1: the field is continuous across the surface, f+ = f-, so
 *   S = I + (f+ - f-) n^T / (n^T f-) = I (only the Jacobian jumps, which the next piece's
 *   variational equation takes up); with the excitation of MODELS.md §8.4 the kinks are at
 *   u = x - e(t) = 1 and u = -coast, surfaces that move with t, and S = I + (f+ - f-) n^T /
 *   (n^T f- + n_t) = I all the same; the stiffness tables' breakpoints are switches;
 * - rattle impacts at x = w = +-1 with v+ = -s v-: S = [[-s, 0], [(1+s) F / v-, -s]]
 *   (gp_rattle_impact_saltation), det S = s^2;
 * - sticking (chatter ended): every nearby state sticks too and is released at the same
 *   instant in the same state (w, 0), so the tangent vectors become 0.
 * Under the OU load of docs/MODELS.md §8.2 (gp_var_flow_plane with lambda > 0) the state is
 * (x, v, eta): v' gains + eta, eta' = -lambda eta, the same events (eta enters no guard).
 * Forward in time only. */
#include "gearpi/lyapunov.h"
#include "gearpi/ode.h"
#include "det/det_impl.h"

#include <math.h>
#include <string.h>

typedef struct {
    const gp_model *m;
    int dim, k;
    double kappa; /* piecewise: stiffness of the current segment */
    int region;   /* piecewise: -1, 0, +1 */
    int excited;  /* piecewise: the excitation of MODELS.md §8.4 (gp_model_excitation) */
    int kappa_varies; /* excited: the stiffness varies within a segment (Fourier, linear
                         table): kappa(t) at each stage, not the segment's constant */
    double coast; /* excited: back-side contact below u = -coast */
    double lambda; /* OU load (dim 3): eta' = -lambda eta, v' += eta; 0: the plane (dim 2) */
} var_ctx;

/* Vector field f and its Jacobian J (row-major dim x dim) in the current mode: the model's
 * own drift (gp_model_accel) where it holds in every mode (smooth, rattle); the piecewise
 * model in the mode of the piece (kappa of the segment, g of the region), which the
 * integrator's trial stages beyond a guard must keep. */
static void field(const var_ctx *c, double t, const double *y, double *f, double *J) {
    const gp_model *m = c->m;
    const double x = y[0], v = y[1];
    f[0] = v;
    J[0] = 0.0;
    J[1] = 1.0;
    switch (m->type) {
    case GP_MODEL_SMOOTH: { /* g of u = x - e(t) (e = 0 without a transmission error) */
        const double u = x - gp_model_te(m, t, NULL);
        f[1] = gp_model_accel(m, t, x, v);
        J[2] = -gp_model_stiffness(m, t) * (m->a1 + 3.0 * m->a3 * u * u);
        J[3] = -2.0 * m->zeta;
        break;
    }
    case GP_MODEL_PIECEWISE: {
        if (!c->excited) {
            const double g = (c->region > 0) ? x - 1.0 : (c->region < 0) ? x + 1.0 : 0.0;
            f[1] = m->f0 + m->f1 * cos(m->omega * t) - m->alpha * v - c->kappa * g;
            J[2] = (c->region != 0) ? -c->kappa : 0.0;
        } else { /* MODELS.md §8.4: kappa(t) g(u), u = x - e(t), back contact below -coast */
            const double u = x - gp_model_te(m, t, NULL);
            const double g = (c->region > 0) ? u - 1.0 : (c->region < 0) ? u + c->coast : 0.0;
            const double kappa = c->kappa_varies ? gp_model_stiffness(m, t) : c->kappa;
            f[1] = gp_model_load(m, t) - m->alpha * v - kappa * g;
            J[2] = (c->region != 0) ? -kappa : 0.0;
        }
        J[3] = -m->alpha;
        break;
    }
    case GP_MODEL_RATTLE:
        f[1] = gp_model_accel(m, t, x, v);
        J[2] = 0.0;
        J[3] = -m->alpha;
        break;
    }
}

static int var_rhs(double t, const double *y, double *dydt, void *params) {
    const var_ctx *c = params;
    const int d = c->dim;
    double J[GP_LYAP_MAX_DIM * GP_LYAP_MAX_DIM];
    if (d == 2) {
        field(c, t, y, dydt, J);
    } else { /* (x, v, eta): the plane's block, the load's column and row */
        double J2[4] = {0.0, 0.0, 0.0, 0.0}; /* field sets them all for the three models */
        field(c, t, y, dydt, J2);
        dydt[1] += y[2];
        dydt[2] = -c->lambda * y[2];
        const double J3[9] = {J2[0], J2[1], 0.0, J2[2], J2[3], 1.0, 0.0, 0.0, -c->lambda};
        memcpy(J, J3, sizeof J3);
    }
    return gp_var_tangent_rhs(d, c->k, J, y, dydt);
}

/* Piecewise: separated, guard 0 is u - 1 (rising), guard 1 is u + 1 (falling); in contact,
 * guard 0 is u -+ 1 towards separation. Rattle: guard 0 x - 1 (rising), guard 1 x + 1
 * (falling). */
static void var_guards(double t, const double *y, double *g, void *params) {
    const var_ctx *c = params;
    if (c->excited) { /* the kinks at u = 1 and u = -coast, u = x - e(t) */
        const double u = y[0] - gp_model_te(c->m, t, NULL);
        if (c->region != 0) {
            g[0] = (c->region > 0) ? u - 1.0 : u + c->coast;
            return;
        }
        g[0] = u - 1.0;
        g[1] = u + c->coast;
        return;
    }
    if (c->m->type == GP_MODEL_PIECEWISE && c->region != 0) {
        g[0] = (c->region > 0) ? y[0] - 1.0 : y[0] + 1.0;
        return;
    }
    g[0] = y[0] - 1.0;
    g[1] = y[0] + 1.0;
}

void gp_var_state_init(gp_var_state *s, const double *x0, int k) {
    memset(s, 0, sizeof *s);
    s->dim = 2;
    s->k = k;
    s->stuck = GP_FREE;
    for (int i = 0; i < s->dim; i++)
        s->y[i] = x0[i];
    for (int j = 0; j < k; j++)
        s->tangent[j * s->dim + j] = 1.0;
}

/* The force at rest of the rattle model, F(t) = f0 + f1 (sin t - alpha cos t). */
static double rattle_force(const gp_model *m, double t) { return gp_model_accel(m, t, 0.0, 0.0); }

gp_status gp_rattle_impact_saltation(const gp_model *m, double t, const double *x_minus,
                                     double *S, gp_error *err) {
    if (!m || m->type != GP_MODEL_RATTLE)
        return gp_error_set(err, GP_ERR_INVALID, "impact saltation: not a rattle model");
    const double vm = x_minus[1];
    if (!(vm != 0.0) || !isfinite(vm))
        return gp_error_set(err, GP_ERR_INVALID,
                            "impact saltation: the impact velocity must be nonzero (v- = %g)",
                            vm);
    const double s = m->restitution;
    S[0] = -s;
    S[1] = 0.0;
    S[2] = (1.0 + s) * rattle_force(m, t) / vm;
    S[3] = -s;
    return GP_OK;
}

/* Y <- S Y for the k tangent vectors (S row-major d x d). */
static void apply_saltation(gp_var_state *s, const double *S) {
    const int d = s->dim;
    for (int j = 0; j < s->k; j++) {
        double *Y = s->tangent + j * d, out[GP_LYAP_MAX_DIM];
        for (int r = 0; r < d; r++) {
            double acc = 0.0;
            for (int q = 0; q < d; q++)
                acc += S[r * d + q] * Y[q];
            out[r] = acc;
        }
        memcpy(Y, out, (size_t)d * sizeof *Y);
    }
}

static void collapse(gp_var_state *s) {
    memset(s->tangent, 0, sizeof s->tangent);
}

typedef struct {
    const gp_model *m;
    gp_var_pieces p; /* the options, the budget, the step hint and the record */
} flow_ctx;

/* Integrate state and tangents from *t towards te within the mode c, stopping at the first
 * guard crossing; returns the guard that fired or -1, with *t advanced. */
static gp_status piece(flow_ctx *fc, var_ctx *c, int n_guards, const int *direction,
                       double *t, double te, gp_var_state *s, int *fired, gp_error *err) {
    gp_ode_system sys = {.rhs = var_rhs, .n_guards = n_guards, .guards = var_guards,
                         .params = c};
    for (int i = 0; i < n_guards; i++)
        sys.direction[i] = direction[i];
    return gp_var_piece(&fc->p, &sys, t, te, s, fired, "variational flow", 1, err);
}

/* ---- piecewise and smooth models ------------------------------------------------------ */

/* Region of a start state (forward in time); on a boundary, by the velocity, then by the
 * acceleration (as the piecewise flow). */
static int start_region(const gp_model *m, double t, const double *y, int dim) {
    const double x = y[0], v = y[1];
    const double load = (dim > 2) ? y[2] : 0.0; /* the OU load adds to the acceleration */
    if (gp_model_excitation(m)) { /* of u = x - e(t), by u' = v - e'(t) on a kink */
        double rate;
        const double u = x - gp_model_te(m, t, &rate), c = gp_model_coast(m);
        if (u != 1.0 && u != -c)
            return u > 1.0 ? 1 : (u < -c ? -1 : 0);
        const double w = (u > 0.0) ? 1.0 : -1.0;
        double side = (v - rate) * w;
        if (side == 0.0)
            side = (gp_model_accel(m, t, x, v) + load) * w;
        return side > 0.0 ? (int)w : 0;
    }
    if (fabs(x) != 1.0)
        return gp_model_region(x);
    const double w = (x > 0.0) ? 1.0 : -1.0;
    double side = v * w;
    if (side == 0.0)
        side = (gp_model_accel(m, t, x, v) + load) * w;
    return side > 0.0 ? (int)w : 0;
}

static gp_status flow_smooth_piecewise(flow_ctx *fc, double t0, double t1, gp_var_state *s,
                                       double lambda, gp_error *err) {
    const gp_model *m = fc->m;
    var_ctx c = {.m = m, .dim = s->dim, .k = s->k, .kappa = 0.0, .region = 0,
                 .lambda = lambda};
    const int pw = (m->type == GP_MODEL_PIECEWISE);
    /* pieces between the switches: the square wave's, and the tables' breakpoints of an
     * excited smooth model (where its field jumps or kinks in t) */
    const int segmented = pw || (m->type == GP_MODEL_SMOOTH && gp_model_excitation(m));
    if (pw && gp_model_excitation(m)) {
        c.excited = 1;
        c.kappa_varies = (gp_model_excitation(m) &
                          (GP_EXCITATION_FOURIER | GP_EXCITATION_TABLE_LINEAR)) != 0;
        c.coast = gp_model_coast(m);
    }
    if (pw)
        c.region = start_region(m, t0, s->y, s->dim);
    double t = t0;
    while (t < t1) {
        double ts;
        const int at_switch = segmented && gp_model_switch_times(m, t, t1, &ts, 1) == 1;
        const double te = at_switch ? ts : t1;
        if (pw)
            c.kappa = gp_model_stiffness(m, 0.5 * (t + te));
        while (t < te) {
            int fired = -1;
            gp_status st;
            if (!pw) {
                st = piece(fc, &c, 0, NULL, &t, te, s, &fired, err);
            } else if (c.region == 0) {
                static const int dir2[2] = {+1, -1};
                st = piece(fc, &c, 2, dir2, &t, te, s, &fired, err);
            } else {
                const int dir1[1] = {-c.region};
                st = piece(fc, &c, 1, dir1, &t, te, s, &fired, err);
            }
            if (st != GP_OK)
                return st;
            if (fired >= 0) { /* a kink of g: saltation matrix I */
                fc->p.rec->crossings++;
                c.region = (c.region == 0) ? ((fired == 0) ? 1 : -1) : 0;
            }
        }
        if (at_switch) /* a stiffness switch at a fixed instant: saltation matrix I */
            fc->p.rec->switches++;
    }
    return GP_OK;
}

/* ---- rattle model ---------------------------------------------------------------------- */

/* Sign of the force pressing on wall w at t (> 0: into the wall), as the rattle flow. */
static int pressing(const gp_model *m, double t, int w) {
    double f = w * rattle_force(m, t);
    if (f == 0.0)
        f = w * rattle_force(m, t + 1e-7 * gp_model_period(m));
    return (f > 0.0) - (f < 0.0);
}

/* The state is on wall w: the impact law with its saltation matrix if it moves outward,
 * then sticking (tangents collapse) or a new flight, by the chatter rule of the rattle flow
 * (docs/MODELS.md §2.3). */
static void wall_forward(flow_ctx *fc, double t, gp_var_state *s, int w) {
    const gp_model *m = fc->m;
    s->y[0] = w;
    if (w * s->y[1] > 0.0) {
        double S[4];
        const double xm[2] = {(double)w, s->y[1]};
        gp_rattle_impact_saltation(m, t, xm, S, NULL);
        apply_saltation(s, S);
        s->y[1] = -m->restitution * s->y[1];
        fc->p.rec->impacts++;
    }
    const double speed = fabs(s->y[1]);
    const int press = pressing(m, t, w);
    if (speed <= fc->p.o->atol) {
        if (press >= 0) {
            s->y[1] = 0.0;
            s->stuck = w;
            collapse(s);
            fc->p.rec->sticks++;
        }
        return;
    }
    const double a = w * gp_model_accel(m, t, s->y[0], s->y[1]);
    if (press > 0 && a > 0.0) {
        const double tau = 2.0 * speed / a;
        const double sr = m->restitution;
        const double total = (sr < 1.0) ? tau / (1.0 - sr) : tau;
        const double depth = 0.5 * speed * speed / a;
        if (total <= fc->p.o->chatter_time || depth <= fc->p.o->atol) {
            s->y[1] = 0.0;
            s->stuck = w;
            collapse(s);
            fc->p.rec->sticks++;
            return;
        }
        if (fc->p.h_hint <= 0.0 || fc->p.h_hint > 0.25 * tau)
            fc->p.h_hint = 0.25 * tau;
    }
}

typedef struct {
    const gp_model *m;
    int wall;
} stuck_params;

static int stuck_rhs(double t, const double *y, double *dydt, void *params) {
    (void)t;
    (void)y;
    (void)params;
    dydt[0] = 0.0;
    return 0;
}

static void stuck_guard(double t, const double *y, double *g, void *params) {
    (void)y;
    const stuck_params *p = params;
    g[0] = p->wall * rattle_force(p->m, t);
}

static gp_status flow_rattle(flow_ctx *fc, double t0, double t1, gp_var_state *s,
                             gp_error *err) {
    const gp_model *m = fc->m;
    const double T = gp_model_period(m);
    var_ctx c = {.m = m, .dim = s->dim, .k = s->k};
    if (s->stuck != GP_FREE) {
        if (s->stuck != GP_STUCK_HIGH && s->stuck != GP_STUCK_LOW)
            return gp_error_set(err, GP_ERR_INVALID, "variational flow: unknown stuck flag %d",
                                s->stuck);
        s->y[0] = s->stuck;
        s->y[1] = 0.0;
    } else if (fabs(s->y[0]) > 1.0) {
        if (fabs(s->y[0]) > 1.0 + 1e-9)
            return gp_error_set(err, GP_ERR_INVALID,
                                "variational flow: state (x, v) = (%.17g, %.17g) lies outside "
                                "the gap [-1, 1]",
                                s->y[0], s->y[1]);
        s->y[0] = (s->y[0] > 0.0) ? 1.0 : -1.0;
    }
    double t = t0;
    while (t < t1) {
        if (s->stuck != GP_FREE) {
            const int w = s->stuck;
            if (pressing(m, t, w) < 0) {
                s->stuck = GP_FREE;
                continue;
            }
            stuck_params sp = {.m = m, .wall = w};
            gp_ode_system sys = {.dim = 1, .rhs = stuck_rhs, .n_guards = 1,
                                 .guards = stuck_guard, .direction = {-1}, .params = &sp};
            gp_ode_opts oo;
            gp_ode_opts_default(&oo);
            oo.h_init = T / 64.0;
            oo.h_max = (fc->p.o->h_max > 0.0) ? fmin(fc->p.o->h_max, T / 16.0) : T / 16.0;
            oo.max_steps = fc->p.o->max_steps - fc->p.used;
            double y = 0.0;
            gp_ode_event ev;
            gp_ode_stats stats;
            gp_status st = gp_ode_integrate(&sys, &oo, t, t1, &y, &ev, &stats, err);
            fc->p.used += stats.steps + stats.rejected;
            if (st != GP_OK)
                return gp_error_prefix(err, "variational flow stuck at x = %d from t = %.17g", w,
                                       t);
            if (ev.guard < 0)
                break;
            t = ev.t;
            s->stuck = GP_FREE; /* released at (w, 0); the tangents stay 0 */
            fc->p.h_hint = 0.0;
            continue;
        }
        if (fabs(s->y[0]) == 1.0) {
            wall_forward(fc, t, s, s->y[0] > 0.0 ? 1 : -1);
            if (s->stuck != GP_FREE)
                continue;
        }
        static const int dir2[2] = {+1, -1};
        int fired = -1;
        gp_status st = piece(fc, &c, 2, dir2, &t, t1, s, &fired, err);
        if (st != GP_OK)
            return st;
        if (fabs(s->y[0]) > 1.0 + 1e-6)
            return gp_error_set(err, GP_ERR_NUMERIC,
                                "variational flow: an impact was missed near t = %.17g, "
                                "(x, v) = (%.17g, %.17g)",
                                t, s->y[0], s->y[1]);
        if (fired < 0) {
            if (fabs(s->y[0]) > 1.0)
                s->y[0] = (s->y[0] > 0.0) ? 1.0 : -1.0;
            break;
        }
        s->y[0] = (fired == 0) ? 1.0 : -1.0;
        if (t >= t1)
            wall_forward(fc, t, s, (int)s->y[0]);
    }
    return GP_OK;
}

gp_status gp_var_flow(const gp_model *m, const gp_flow_opts *o, double t0, double t1,
                      gp_var_state *s, gp_var_record *rec, gp_error *err) {
    return gp_var_flow_plane(m, 0.0, o, t0, t1, s, rec, err);
}

gp_status gp_var_flow_plane(const gp_model *m, double lambda, const gp_flow_opts *o, double t0,
                            double t1, gp_var_state *s, gp_var_record *rec, gp_error *err) {
    gp_var_record local;
    if (!rec)
        rec = &local;
    memset(rec, 0, sizeof *rec);
    if (!m || !s)
        return gp_error_set(err, GP_ERR_INVALID, "variational flow: no model or no state");
    const int want = (lambda > 0.0) ? 3 : 2;
    if (s->dim != want || s->k < 0 || s->k > s->dim || s->dim * (1 + s->k) > GP_ODE_MAX_DIM)
        return gp_error_set(err, GP_ERR_UNSUPPORTED,
                            "variational flow: dimension %d with %d tangent vectors (the "
                            "model has dimension %d; state and tangents at most %d numbers)",
                            s->dim, s->k, want, GP_ODE_MAX_DIM);
    if (want == 3 && m->type == GP_MODEL_RATTLE)
        return gp_error_set(err, GP_ERR_UNSUPPORTED,
                            "variational flow: the rattle model under an OU load");
    gp_flow_opts opts;
    gp_flow_opts_resolve(o, &opts);
    if (!(t1 >= t0) || !isfinite(t0) || !isfinite(t1))
        return gp_error_set(err, GP_ERR_INVALID,
                            "variational flow: forward in time only (t0 = %g, t1 = %g)", t0, t1);
    for (int i = 0; i < s->dim; i++)
        if (!isfinite(s->y[i]))
            return gp_error_set(err, GP_ERR_INVALID, "variational flow: non-finite state");
    gp_var_state work = *s;
    flow_ctx fc = {.m = m, .p = {.o = &opts, .rec = rec, .used = 0, .h_hint = 0.0}};
    gp_status st = (m->type == GP_MODEL_RATTLE) ? flow_rattle(&fc, t0, t1, &work, err)
                                                : flow_smooth_piecewise(&fc, t0, t1, &work,
                                                                        lambda, err);
    if (st == GP_OK)
        *s = work;
    return st;
}
