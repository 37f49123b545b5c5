/* The Monte Carlo step under the excitation of MODELS.md §8.4 (docs/EXCITATION.md): a
 * stiffness that varies within a step (Fourier series, linear table) or is a table, a
 * static transmission error e(t), load harmonics of omega / k, and (with any of those) the
 * asymmetric backlash. The linear propagators of kernels.c no longer hold, so the
 * deterministic part of a step is the classical RK4 step of the model's own vector field,
 *     x'' = F(t) - c x' - kappa(t) g(x - e(t)),
 * with F, kappa and e at t, t + h/2 and t + h computed once per step for all samples, and
 * the noise of the simplified weak order-2 scheme of mc.c. The piecewise model's kinks are
 * the levels x - e(t) = 1 and = -coast: a sample whose step may reach one (the margin test
 * of kernels.c applied to y = x - e, whose Hermite interpolant has the slopes v - e') takes
 * the event path, which locates the crossing on the cubic Hermite interpolant of y through
 * the piece's ends and splits the Wiener increment by the Brownian bridge, as events.c.
 * A table breakpoint inside a step (a jump or a kink of kappa or e) sends every sample to
 * the event path, which cuts the step there. The smooth model's excitation goes through
 * kernels.c's RK4 kernel (with e subtracted) and, at a breakpoint, through the cut here. */
#include "mc/hermite.h"
#include "mc/mc_impl.h"

#include <math.h>

#define MAX_BREAKS 64 /* table breakpoints inside one step */

/* Breakpoints strictly inside the step (offsets from its start, ascending); a breakpoint
 * within 1e-9 h of an end is on that end. */
static int step_breaks(const gp_mc_ctx *c, double t, double *off) {
    double sw[MAX_BREAKS];
    const double h = c->h, tol = 1e-9 * h;
    const int n = gp_model_switch_times(&c->m, t, t + h, sw, MAX_BREAKS);
    int k = 0;
    for (int i = 0; i < n; i++)
        if (sw[i] > t + tol && sw[i] < t + h - tol)
            off[k++] = sw[i] - t;
    return k;
}

void gp_mc_excited_prepare(const gp_mc_ctx *c, gp_mc_step *st) {
    const gp_model *m = &c->m;
    const int steps = m->stiffness_kind == GP_STIFFNESS_TABLE &&
                      m->stiffness_table.interp == GP_INTERP_STEP;
    for (int i = 0; i < 3; i++) {
        const double t = st->t + 0.5 * c->h * i;
        /* a step table is constant on the step (no breakpoint inside): its middle value,
         * also when a breakpoint falls on an end */
        st->K[i] = gp_model_stiffness(m, steps ? st->t + 0.5 * c->h : t);
        st->A[i] = gp_model_load(m, t);
        if (m->type == GP_MODEL_SMOOTH)
            st->A[i] -= st->K[i] * m->a0;
        st->E[i] = gp_model_te(m, t, &st->Er[i]);
    }
    double off[MAX_BREAKS];
    st->breaks = step_breaks(c, st->t, off);
    st->kappa = st->kappa_after = st->K[1];
}

/* The restoring law of the region (piecewise: -1 back, 0 apart, +1 drive) at y = x - e. */
static inline double law(const gp_mc_ctx *c, int region, double y) {
    if (c->m.type == GP_MODEL_SMOOTH)
        return y * (c->m.a1 + c->m.a3 * y * y); /* a0 is in the load */
    return (region > 0) ? y - 1.0 : (region < 0) ? y + c->coast : 0.0;
}

int gp_mc_fast_excited(const gp_mc_ctx *c, const gp_mc_step *st, int n, double *x, double *v,
                       const double *z, int *list) {
    int count = 0;
    if (st->breaks) {
        for (int j = 0; j < n; j++)
            list[j] = j;
        return n;
    }
    const double h = c->h, h2 = 0.5 * h, h6 = h / 6.0, cd = c->damping, lo = -c->coast;
    const double margin = 4.0 / 27.0 * h;
    const double A0 = st->A[0], A1 = st->A[1], A2 = st->A[2];
    const double K0 = st->K[0], K1 = st->K[1], K2 = st->K[2];
    const double E0 = st->E[0], E1 = st->E[1], E2 = st->E[2];
    for (int j = 0; j < n; j++) {
        const double X = x[j], V = v[j], y0 = X - E0;
        const int r = (y0 >= 1.0) ? 1 : (y0 <= lo) ? -1 : 0;
        const double k1v = A0 - cd * V - K0 * law(c, r, y0);
        const double x2 = X + h2 * V, v2 = V + h2 * k1v;
        const double k2v = A1 - cd * v2 - K1 * law(c, r, x2 - E1);
        const double x3 = X + h2 * v2, v3 = V + h2 * k2v;
        const double k3v = A1 - cd * v3 - K1 * law(c, r, x3 - E1);
        const double x4 = X + h * v3, v4 = V + h * k3v;
        const double k4v = A2 - cd * v4 - K2 * law(c, r, x4 - E2);
        const double xn = X + h6 * (V + 2.0 * v2 + 2.0 * v3 + v4) + c->noise_x * z[j];
        const double vn = V + h6 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v) + c->noise_v * z[j];
        const double y1 = xn - E2;
        const double mg = fma(fabs(V - st->Er[0]) + fabs(vn - st->Er[2]), margin, 1e-12);
        const double ya = fmin(y0, y1) - mg, yb = fmax(y0, y1) + mg;
        if ((ya < 1.0 && yb >= 1.0) || (ya <= lo && yb > lo)) {
            list[count++] = j;
            continue;
        }
        x[j] = xn;
        v[j] = vn;
    }
    return count;
}

/* ---- the event path ----------------------------------------------------------------- */

typedef struct {
    const gp_mc_ctx *c;
    const gp_mc_step *st;
    uint64_t sample;
    int draws;
    gp_mc_counts *cnt;
    gp_mc_log *log;
} xctx;

static double draw(xctx *e) {
    return gp_mc_bridge_normal(e->c, e->st->k, e->draws++, e->sample);
}

/* Load, stiffness, e and e' at offset s of the step (the step's own values at 0, h/2, h). */
static void forcing(const xctx *e, double s, double *A, double *K, double *E, double *Er) {
    const gp_mc_step *st = e->st;
    const double h = e->c->h;
    for (int i = 0; i < 3; i++)
        if (s == 0.5 * h * i) {
            *A = st->A[i], *K = st->K[i], *E = st->E[i], *Er = st->Er[i];
            return;
        }
    const gp_model *m = &e->c->m;
    const double t = st->t + s;
    *K = gp_model_stiffness(m, t);
    *A = gp_model_load(m, t);
    if (m->type == GP_MODEL_SMOOTH)
        *A -= *K * m->a0;
    *E = gp_model_te(m, t, Er);
}

/* RK4 over [s, s + tau] in a fixed region, then the noise of the increment w. Inside a
 * piece between breakpoints the forcing is smooth; kappa at the piece's ends is taken from
 * inside the piece (a step table's value at the breakpoint belongs to the next piece). */
static void piece(const xctx *e, int region, double s, double tau, double w, double *x,
                  double *v) {
    const gp_mc_ctx *c = e->c;
    double A[3], K[3], E[3], Er;
    for (int i = 0; i < 3; i++)
        forcing(e, s + 0.5 * tau * i, &A[i], &K[i], &E[i], &Er);
    if (c->m.stiffness_kind == GP_STIFFNESS_TABLE &&
        c->m.stiffness_table.interp == GP_INTERP_STEP)
        K[0] = K[2] = K[1]; /* constant on the piece: its value at the middle */
    const double cd = c->damping, X = *x, V = *v;
    const double a1 = A[0] - cd * V - K[0] * law(c, region, X - E[0]);
    const double x2 = X + 0.5 * tau * V, v2 = V + 0.5 * tau * a1;
    const double a2 = A[1] - cd * v2 - K[1] * law(c, region, x2 - E[1]);
    const double x3 = X + 0.5 * tau * v2, v3 = V + 0.5 * tau * a2;
    const double a3 = A[1] - cd * v3 - K[1] * law(c, region, x3 - E[1]);
    const double x4 = X + tau * v3, v4 = V + tau * a3;
    const double a4 = A[2] - cd * v4 - K[2] * law(c, region, x4 - E[2]);
    *x = X + tau / 6.0 * (V + 2.0 * v2 + 2.0 * v3 + v4) + c->sigma * w * 0.5 * tau;
    *v = V + tau / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4) + c->sigma * w * (1.0 - 0.5 * cd * tau);
}

/* Region of y = x - e with rate yr = v - e' (on a boundary: the side it moves to). */
static int region_of(double y, double yr, double lo) {
    if (y > 1.0 || (y == 1.0 && yr >= 0.0))
        return 1;
    if (y < lo || (y == lo && yr <= 0.0))
        return -1;
    return 0;
}

/* Piecewise model over the offsets [a, b] (no breakpoint inside) with increment w. */
static void advance(xctx *e, double a, double b, double w, gp_state *s) {
    const gp_mc_ctx *c = e->c;
    const double lo = -c->coast;
    int forced = 2;
    for (int it = 0;; it++) {
        const double tau = b - a;
        if (!(tau > 0.0))
            return;
        double A, K, E0, Er0, E1, Er1;
        forcing(e, a, &A, &K, &E0, &Er0);
        forcing(e, b, &A, &K, &E1, &Er1);
        const int r = (forced != 2) ? forced : region_of(s->x - E0, s->v - Er0, lo);
        double x1 = s->x, v1 = s->v;
        piece(e, r, a, tau, w, &x1, &v1);
        if (it >= GP_MC_EVENT_CAP) {
            s->x = x1, s->v = v1;
            e->cnt->capped++;
            return;
        }
        hermite H;
        hermite_init(&H, s->x - E0, s->v - Er0, x1 - E1, v1 - Er1, tau);
        double best = -1.0;
        int to = r;
        if (r == 0) {
            const double su = hermite_crossing(&H, 1.0, 1.0);
            const double sd = hermite_crossing(&H, lo, -1.0);
            if (su >= 0.0 && (sd < 0.0 || su <= sd))
                best = su, to = 1;
            else if (sd >= 0.0)
                best = sd, to = -1;
        } else {
            best = hermite_crossing(&H, r > 0 ? 1.0 : lo, -(double)r);
            to = 0;
        }
        if (best < 0.0 || best >= 1.0) {
            s->x = x1, s->v = v1;
            return;
        }
        const double theta = best * tau;
        const double w1 = gp_mc_bridge(w, theta, tau, draw(e));
        double xt = s->x, vt = s->v;
        piece(e, r, a, theta, w1, &xt, &vt);
        s->x = xt, s->v = vt;
        a += theta;
        w -= w1;
        forced = to;
        e->cnt->crossings++;
        double ea, era;
        forcing(e, a, &A, &K, &ea, &era);
        const double speed = fabs(vt - era);
        if (gp_model_excitation(&c->m) & GP_EXCITATION_TE)
            continue; /* with a transmission error the counts are of the levels of x, by the
                         step ends (mc.c) */
        if (r == 1)
            gp_mc_log_add(e->log, GP_MC_EV_SEPARATION, speed);
        else if (r == 0)
            gp_mc_log_add(e->log, to == 1 ? GP_MC_EV_RECONTACT : GP_MC_EV_BACK, speed);
    }
}

void gp_mc_excited_step(const gp_mc_ctx *c, const gp_mc_step *st, uint64_t sample, double z,
                        gp_state *s, gp_mc_counts *cnt, gp_mc_log *log) {
    xctx e = {.c = c, .st = st, .sample = sample, .draws = 0, .cnt = cnt, .log = log};
    const double h = c->h;
    double w = sqrt(h) * z;
    cnt->event_steps++;
    double cut[MAX_BREAKS + 1];
    int n = st->breaks ? step_breaks(c, st->t, cut) : 0;
    cut[n] = h;
    double a = 0.0;
    for (int i = 0; i <= n; i++) {
        const double b = cut[i];
        double wi = w;
        if (i < n) { /* the increment over [a, b] given the rest over [a, h] */
            wi = gp_mc_bridge(w, b - a, h - a, draw(&e));
            cnt->switches++;
        }
        if (c->m.type == GP_MODEL_PIECEWISE) {
            advance(&e, a, b, wi, s);
        } else {
            double x = s->x, v = s->v;
            piece(&e, 0, a, b - a, wi, &x, &v);
            s->x = x, s->v = v;
        }
        w -= wi;
        a = b;
    }
}
