/* The Monte Carlo step of one sample whose step meets an event: a stiffness switch inside
 * the step, a crossing of a contact boundary x = +-1 (piecewise), an impact with a wall or
 * a stuck state (rattle). The step is cut at each event and the pieces are advanced with
 * the scheme of kernels.c (RK4 deterministic part, the simplified weak order-2 noise), the
 * Wiener increment of a piece being split by the Brownian bridge
 * W(theta) | W(tau) = w ~ N(w theta / tau, theta (tau - theta) / tau), with a fresh normal
 * from counter (step, GP_MC_STREAM_BRIDGE + j, sample) for the j-th split of the step.
 * A crossing is located on the cubic Hermite interpolant of x through the ends of the
 * piece advanced with the region held fixed (its error is O(h^4) for D = 0), by Newton's
 * method kept inside the bracket of its monotone pieces. Piecewise model: after a crossing the
 * piece continues in the region entered (the vector field is continuous there). Rattle model
 * (MODELS.md §2.3): at an impact x is set to the wall and v+ = -s v-; as in the deterministic flow
 * (model/rattle.c), a rebound slower than stick_speed, or an impact sequence that would accumulate
 * (a geometric series of flight times 2 |v| / a) within chatter_time, sticks to the wall (x = +-1,
 * v = 0). A stuck sample stays while the force at rest presses into the wall; it is released at the
 * instant that force turns into the gap (located by bisection), the noise of the stuck part being
 * absorbed by the wall. At most GP_MC_EVENT_CAP events per step: beyond, the sample sticks if it is
 * on a wall, and otherwise keeps the state. The crossings of x = +-1 and the impacts are logged
 * with their speed |v| at the located instant, for the reliability counts (tally.c). */
#include "mc/hermite.h"
#include "mc/mc_impl.h"

#include <math.h>

typedef struct {
    const gp_mc_ctx *c;
    const gp_mc_step *st;
    uint64_t sample;
    int draws;
    gp_mc_counts *cnt;
    gp_mc_log *log; /* the events met, for the reliability counts (or NULL) */
} event_ctx;

double gp_mc_bridge_normal(const gp_mc_ctx *c, long k, int j, uint64_t sample) {
    uint32_t w[4];
    gp_mc_philox(&c->rng, (uint32_t)k, GP_MC_STREAM_BRIDGE + (uint32_t)j, sample, w);
    double z0, z1;
    gp_mc_box_muller(&c->rng, w[0], w[1], &z0, &z1);
    return z0;
}

/* A fresh standard normal for the next split of this step. */
static double draw(event_ctx *e) {
    return gp_mc_bridge_normal(e->c, e->st->k, e->draws++, e->sample);
}

/* cos and sin of a (for the small phase advances inside a step: Taylor to degree 11,
 * error below 1e-20 for |a| < 0.1; the C library beyond). */
static inline void cos_sin(double a, double *c, double *s) {
    static const double cc[6] = {1.0, -1.0 / 2, 1.0 / 24, -1.0 / 720, 1.0 / 40320, -1.0 / 3628800};
    static const double sc[6] = {1.0,         -1.0 / 6,     1.0 / 120,
                                 -1.0 / 5040, 1.0 / 362880, -1.0 / 39916800};
    if (fabs(a) < 0.1) {
        const double a2 = a * a;
        double pc = cc[5], ps = sc[5];
        for (int k = 4; k >= 0; k--) {
            pc = pc * a2 + cc[k];
            ps = ps * a2 + sc[k];
        }
        *c = pc;
        *s = a * ps;
    } else {
        *c = cos(a);
        *s = sin(a);
    }
}

/* Load of the velocity equation that does not depend on the state, at offset s from the
 * start of the step (smooth: also the stiffness factor, returned in *kfac), from the
 * step's cos and sin of omega t by the addition theorems. */
static double load(const gp_mc_ctx *c, const gp_mc_step *st, double s, double *kfac) {
    const gp_model *m = &c->m;
    const double om = (m->type == GP_MODEL_RATTLE) ? 1.0 : m->omega;
    double cs, sn;
    cos_sin(om * s, &cs, &sn);
    const double co = st->co * cs - st->si * sn; /* cos(omega (t + s)) */
    const double si = st->si * cs + st->co * sn; /* sin(omega (t + s)) */
    switch (m->type) {
    case GP_MODEL_SMOOTH:
        *kfac = 1.0 + m->eps * co;
        return m->f0 + m->f1 * co - *kfac * m->a0;
    case GP_MODEL_PIECEWISE:
        *kfac = 0.0;
        return m->f0 + m->f1 * co;
    case GP_MODEL_RATTLE:
        *kfac = 0.0;
        return m->f0 + m->f1 * (si - m->alpha * co);
    }
    *kfac = 0.0;
    return 0.0;
}

/* Acceleration with the region held fixed: region -1 back contact, 0 separated (or free
 * flight), +1 drive contact; kappa the square-wave stiffness of the piece. */
static inline double accel(const gp_mc_ctx *c, int region, double kappa, double f, double kfac,
                           double x, double v) {
    const gp_model *m = &c->m;
    switch (m->type) {
    case GP_MODEL_SMOOTH:
        return f - c->damping * v - kfac * x * (m->a1 + m->a3 * x * x);
    case GP_MODEL_PIECEWISE: {
        const double g = (region > 0) ? x - 1.0 : (region < 0) ? x + c->coast : 0.0;
        return f - c->damping * v - kappa * g;
    }
    case GP_MODEL_RATTLE:
        return f - c->damping * v;
    }
    return 0.0;
}

/* A piece of length tau from offset s in the step: RK4 in the fixed region, then the
 * noise of the increment w of the Wiener process over the piece. */
static void piece(const gp_mc_ctx *c, const gp_mc_step *st, int region, double kappa, double s,
                  double tau, double w, double *x, double *v) {
    double k0, k1, k2;
    const double f0 = load(c, st, s, &k0), f1 = load(c, st, s + 0.5 * tau, &k1),
                 f2 = load(c, st, s + tau, &k2);
    const double X = *x, V = *v;
    const double a1 = accel(c, region, kappa, f0, k0, X, V);
    const double x2 = X + 0.5 * tau * V, v2 = V + 0.5 * tau * a1;
    const double a2 = accel(c, region, kappa, f1, k1, x2, v2);
    const double x3 = X + 0.5 * tau * v2, v3 = V + 0.5 * tau * a2;
    const double a3 = accel(c, region, kappa, f1, k1, x3, v3);
    const double x4 = X + tau * v3, v4 = V + tau * a3;
    const double a4 = accel(c, region, kappa, f2, k2, x4, v4);
    *x = X + tau / 6.0 * (V + 2.0 * v2 + 2.0 * v3 + v4) + c->sigma * w * 0.5 * tau;
    *v = V + tau / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4) +
         c->sigma * w * (1.0 - 0.5 * c->damping * tau);
}

/* Region of a state (piecewise; back side below -lo); on a boundary, the side the velocity
 * points to. */
static int region_of(double x, double v, double lo) {
    if (x > 1.0 || (x == 1.0 && v >= 0.0))
        return 1;
    if (x < -lo || (x == -lo && v <= 0.0))
        return -1;
    return 0;
}

/* Piecewise model over the offsets [a, b] of the step with Wiener increment w and
 * stiffness kappa. */
static void piecewise_advance(event_ctx *e, double kappa, double a, double b, double w,
                              gp_state *s) {
    const gp_mc_ctx *c = e->c;
    int forced = 2; /* no region forced */
    for (int it = 0;; it++) {
        const double tau = b - a;
        if (!(tau > 0.0))
            return;
        const int r = (forced != 2) ? forced : region_of(s->x, s->v, c->coast);
        double x1 = s->x, v1 = s->v;
        piece(c, e->st, r, kappa, a, tau, w, &x1, &v1);
        if (it >= GP_MC_EVENT_CAP) {
            s->x = x1;
            s->v = v1;
            e->cnt->capped++;
            return;
        }
        double best = -1.0;
        int to = r;
        hermite H;
        hermite_init(&H, s->x, s->v, x1, v1, tau);
        if (r == 0) {
            const double su = hermite_crossing(&H, 1.0, 1.0);
            const double sd = hermite_crossing(&H, -c->coast, -1.0);
            if (su >= 0.0 && (sd < 0.0 || su <= sd)) {
                best = su;
                to = 1;
            } else if (sd >= 0.0) {
                best = sd;
                to = -1;
            }
        } else {
            /* leaving drive contact downwards through 1, back contact upwards through -1 */
            best = hermite_crossing(&H, r > 0 ? 1.0 : -c->coast, -(double)r);
            to = 0;
        }
        if (best < 0.0 || best >= 1.0) {
            s->x = x1;
            s->v = v1;
            return;
        }
        const double theta = best * tau;
        const double w1 = gp_mc_bridge(w, theta, tau, draw(e));
        double xt = s->x, vt = s->v;
        piece(c, e->st, r, kappa, a, theta, w1, &xt, &vt);
        s->x = xt;
        s->v = vt;
        a += theta;
        w -= w1;
        forced = to;
        e->cnt->crossings++;
        if (r == 1)
            gp_mc_log_add(e->log, GP_MC_EV_SEPARATION, fabs(vt));
        else if (r == 0)
            gp_mc_log_add(e->log, to == 1 ? GP_MC_EV_RECONTACT : GP_MC_EV_BACK, fabs(vt));
    }
}

/* Rattle: the force at rest pressing on wall w at offset s (> 0: into the wall). */
static double pressing(const gp_mc_ctx *c, const gp_mc_step *st, int w, double s) {
    double k;
    return w * load(c, st, s, &k);
}

/* First offset in [a, b] at which the force at rest stops pressing on wall w; 0 if it
 * presses throughout. */
static int release_time(const gp_mc_ctx *c, const gp_mc_step *st, int w, double a, double b,
                        double *tr) {
    if (pressing(c, st, w, a) <= 0.0) {
        *tr = a;
        return 1;
    }
    if (pressing(c, st, w, b) > 0.0)
        return 0;
    double lo = a, hi = b;
    for (int it = 0; it < 100 && hi - lo > 1e-16 * c->h; it++) {
        const double mid = 0.5 * (lo + hi);
        if (pressing(c, st, w, mid) > 0.0)
            lo = mid;
        else
            hi = mid;
    }
    *tr = hi;
    return 1;
}

/* The impact law and the chatter test at wall w, offset t in the step (as model/rattle.c). */
static void wall_contact(event_ctx *e, double t, int w, gp_state *s) {
    const gp_mc_ctx *c = e->c;
    s->x = (double)w;
    if (w * s->v > 0.0) {
        gp_mc_log_add(e->log, w < 0 ? GP_MC_EV_WALL_LO : GP_MC_EV_WALL_HI, fabs(s->v));
        s->v = -c->m.restitution * s->v;
        e->cnt->impacts++;
    }
    const double speed = fabs(s->v);
    const double press = pressing(c, e->st, w, t);
    int stick = 0;
    if (speed <= c->stick_speed) {
        stick = (press >= 0.0);
    } else if (press > 0.0) {
        const double a = w * (press * w - c->damping * s->v); /* > 0: back to the wall */
        if (a > 0.0) {
            const double tau = 2.0 * speed / a;
            const double sr = c->m.restitution;
            const double total = (sr < 1.0) ? tau / (1.0 - sr) : tau;
            stick = (total <= c->chatter_time);
        }
    }
    if (stick) {
        s->v = 0.0;
        s->stuck = w;
        e->cnt->sticks++;
    }
}

/* Rattle model over the offsets [a, b] of the step with Wiener increment w. */
static void rattle_advance(event_ctx *e, double a, double b, double w, gp_state *s) {
    const gp_mc_ctx *c = e->c;
    for (int it = 0;; it++) {
        const double tau = b - a;
        if (!(tau > 0.0))
            return;
        if (s->stuck != GP_FREE) {
            const int wall = s->stuck;
            double tr;
            if (!release_time(c, e->st, wall, a, b, &tr))
                return; /* stays on the wall; the noise is absorbed */
            if (tr > a) {
                if (tr >= b)
                    return;
                const double w1 = gp_mc_bridge(w, tr - a, tau, draw(e));
                w -= w1;
                a = tr;
            }
            s->stuck = GP_FREE;
            s->x = wall;
            s->v = 0.0;
            e->cnt->releases++;
            continue;
        }
        double x1 = s->x, v1 = s->v;
        piece(c, e->st, 0, 0.0, a, tau, w, &x1, &v1);
        if (it >= GP_MC_EVENT_CAP) {
            e->cnt->capped++;
            if (fabs(s->x) == 1.0) {
                s->stuck = (s->x > 0.0) ? GP_STUCK_HIGH : GP_STUCK_LOW;
                s->v = 0.0;
            } else {
                s->x = fmin(1.0, fmax(-1.0, x1));
                s->v = v1;
            }
            return;
        }
        hermite H;
        hermite_init(&H, s->x, s->v, x1, v1, tau);
        const double su = hermite_crossing(&H, 1.0, 1.0);
        const double sd = hermite_crossing(&H, -1.0, -1.0);
        double best;
        int wall;
        if (su >= 0.0 && (sd < 0.0 || su <= sd)) {
            best = su;
            wall = 1;
        } else if (sd >= 0.0) {
            best = sd;
            wall = -1;
        } else {
            s->x = fmin(1.0, fmax(-1.0, x1));
            s->v = v1;
            return;
        }
        double xt = s->x, vt = s->v;
        if (best >= 1.0) {
            xt = x1;
            vt = v1;
            a = b;
        } else {
            const double theta = best * tau;
            const double w1 = gp_mc_bridge(w, theta, tau, draw(e));
            piece(c, e->st, 0, 0.0, a, theta, w1, &xt, &vt);
            a += theta;
            w -= w1;
        }
        s->x = xt;
        s->v = vt;
        wall_contact(e, a, wall, s);
    }
}

void gp_mc_event_step(const gp_mc_ctx *c, const gp_mc_step *st, uint64_t sample, double z,
                      gp_state *s, gp_mc_counts *cnt, gp_mc_log *log) {
    event_ctx e = {.c = c, .st = st, .sample = sample, .draws = 0, .cnt = cnt, .log = log};
    if (c->general) { /* MODELS.md §8.4: excited.c */
        gp_mc_excited_step(c, st, sample, z, s, cnt, log);
        return;
    }
    const double h = c->h;
    const double w = sqrt(h) * z;
    cnt->event_steps++;
    switch (c->m.type) {
    case GP_MODEL_PIECEWISE:
        if (st->split) {
            const double ts = st->t_switch - st->t;
            const double w1 = gp_mc_bridge(w, ts, h, draw(&e));
            piecewise_advance(&e, st->kappa, 0.0, ts, w1, s);
            piecewise_advance(&e, st->kappa_after, ts, h, w - w1, s);
            cnt->switches++;
        } else {
            piecewise_advance(&e, st->kappa, 0.0, h, w, s);
        }
        break;
    case GP_MODEL_RATTLE:
        rattle_advance(&e, 0.0, h, w, s);
        break;
    case GP_MODEL_SMOOTH: {
        double x = s->x, v = s->v;
        piece(c, st, 0, 0.0, 0.0, h, w, &x, &v);
        s->x = x;
        s->v = v;
        break;
    }
    }
}
