/* The noise-free flow of the d-dimensional models (det_nd.h; docs/CHAOS.md, "d-dimensional
 * models"), with the variational equation Y' = J(t, y) Y:
 * - linear (docs/MODELS.md §8.3): z' = A z + b, no events;
 * - two-stage train (§8.1), state (x1, x2, v1, v2): each mesh i in its contact region
 *   (g(x_i) = x_i -+ 1 or 0) and at its segment's stiffness; guards at |x_i| = 1 (as the
 *   plane piecewise model, for both meshes at once, at most 4), pieces between the switches
 *   of both square waves. The field is continuous across a kink (g = 0 there) and a switch
 *   is at a fixed instant, so every event has the saltation matrix I (docs/CHAOS.md §1);
 * - OU load (§8.2): the plane model's variational flow with the load (lyapunov_flow.c).
 * Forward in time only. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gearpi/det_nd.h"
#include "gearpi/ode.h"
#include "det/det_impl.h"

#define TWO_PI 6.283185307179586476925286766559

/* ---- the models ------------------------------------------------------------------------ */

gp_status gp_det_nd_linear(gp_det_nd *m, int dof, const double *C, const double *K,
                           const double *f, gp_error *err) {
    memset(m, 0, sizeof *m);
    const int d = 2 * dof;
    if (dof < 1 || d > GP_LYAP_MAX_DIM || !C || !K || !f)
        return gp_error_set(err, GP_ERR_INVALID,
                            "deterministic flow: the linear model with dof = %d (d = 2 dof is "
                            "at most %d here)", dof, GP_LYAP_MAX_DIM);
    m->kind = GP_DET_ND_LINEAR;
    m->d = d;
    m->period = TWO_PI;
    for (int i = 0; i < dof; i++) {
        snprintf(m->coord[i], sizeof m->coord[i], "x%d", (i + 1) % 100);
        snprintf(m->coord[dof + i], sizeof m->coord[i], "v%d", (i + 1) % 100);
        m->A[i * d + dof + i] = 1.0;
        m->b[dof + i] = f[i];
        for (int j = 0; j < dof; j++) {
            m->A[(dof + i) * d + j] = -K[i * dof + j];
            m->A[(dof + i) * d + dof + j] = -C[i * dof + j];
        }
    }
    for (int i = 0; i < d * d; i++)
        if (!isfinite(m->A[i]) || (i < d && !isfinite(m->b[i])))
            return gp_error_set(err, GP_ERR_INVALID, "deterministic flow: non-finite C, K or f");
    return GP_OK;
}

gp_status gp_det_nd_train(gp_det_nd *m, const gp_nd_train *p, gp_error *err) {
    memset(m, 0, sizeof *m);
    if (!p || !(p->omega1 > 0 && p->omega2 > 0) || !(p->duty1 >= 0 && p->duty1 <= 1) ||
        !(p->duty2 >= 0 && p->duty2 <= 1))
        return gp_error_set(err, GP_ERR_INVALID, "deterministic flow: the two-stage train needs "
                            "omega_i > 0 and duties in [0, 1]");
    m->kind = GP_DET_ND_TRAIN;
    m->d = 4;
    m->train = *p;
    m->period = gp_nd_train_period(p);
    if (!(m->period > 0))
        return gp_error_set(err, GP_ERR_INVALID, "deterministic flow: omega1 / omega2 = %.15g "
                            "is not a rational ratio", p->omega1 / p->omega2);
    static const char *names[4] = {"x1", "x2", "v1", "v2"};
    for (int a = 0; a < 4; a++)
        snprintf(m->coord[a], sizeof m->coord[a], "%s", names[a]);
    return GP_OK;
}

gp_status gp_det_nd_ou(gp_det_nd *m, const gp_model *pm, double lambda, gp_error *err) {
    memset(m, 0, sizeof *m);
    if (!pm || pm->type == GP_MODEL_RATTLE || gp_model_is_nd(pm))
        return gp_error_set(err, GP_ERR_UNSUPPORTED, "deterministic flow: the OU load applies "
                            "to the smooth and the piecewise models");
    if (!(lambda > 0) || !isfinite(lambda))
        return gp_error_set(err, GP_ERR_INVALID, "deterministic flow: OU lambda = %g must be "
                            "positive", lambda);
    gp_status st = gp_model_validate(pm, err);
    if (st != GP_OK)
        return st;
    m->kind = GP_DET_ND_OU;
    m->d = 3;
    m->plane = *pm;
    m->lambda = lambda;
    m->period = gp_model_period(pm);
    static const char *names[3] = {"x", "v", "eta"};
    for (int a = 0; a < 3; a++)
        snprintf(m->coord[a], sizeof m->coord[a], "%s", names[a]);
    return GP_OK;
}

/* ---- the two-stage train's modes ------------------------------------------------------- */

/* The square wave of mesh i at t: hi in the first duty of each period (at a switch, the
 * phase that starts there). */
static double square_wave(double hi, double lo, double duty, double omega, double t) {
    const double P = TWO_PI / omega, r = t - floor(t / P) * P;
    return r < duty * P ? hi : lo;
}

static double train_kappa(const gp_nd_train *p, int mesh, double t) {
    return mesh == 0 ? square_wave(p->kappa1_hi, p->kappa1_lo, p->duty1, p->omega1, t)
                     : square_wave(p->kappa2_hi, p->kappa2_lo, p->duty2, p->omega2, t);
}

/* The rounding slack of the switch instants near t: 1e-12 of the shorter mesh period. */
static double switch_slack(const gp_nd_train *p, double t) {
    const double P = TWO_PI / fmax(p->omega1, p->omega2);
    return 1e-12 * P * (1.0 + fabs(t / P));
}

/* The first switch of a square wave (k P or k P + duty P) after t + eps. */
static double next_switch(double omega, double duty, double t, double eps) {
    const double P = TWO_PI / omega, n = floor(t / P) - 1.0;
    for (int j = 0; j < 4; j++) {
        const double a = (n + j) * P, b = a + duty * P;
        if (a > t + eps)
            return a;
        if (b > t + eps)
            return b;
    }
    return t + P;
}

typedef struct {
    const gp_det_nd *m;
    int d, k;
    int region[2];   /* train: -1, 0, +1 of each mesh */
    double kappa[2]; /* train: each mesh's stiffness on the piece */
    int n_guards;
    int guard_mesh[GP_ODE_MAX_GUARDS], guard_side[GP_ODE_MAX_GUARDS]; /* +1: x = 1, -1: x = -1 */
} nd_ctx;

static double g_of(int region, double x) {
    return region > 0 ? x - 1.0 : region < 0 ? x + 1.0 : 0.0;
}

/* Field and Jacobian in the mode of c. */
static void field_mode(const nd_ctx *c, double t, const double *y, double *f, double *J) {
    const gp_det_nd *m = c->m;
    const int d = m->d;
    if (m->kind == GP_DET_ND_LINEAR) {
        for (int i = 0; i < d; i++) {
            double acc = m->b[i];
            for (int j = 0; j < d; j++)
                acc += m->A[i * d + j] * y[j];
            f[i] = acc;
        }
        if (J)
            memcpy(J, m->A, sizeof(double) * (size_t)(d * d));
        return;
    }
    (void)t;
    const gp_nd_train *p = &m->train;
    const double n2 = p->nu * p->nu, k1 = c->kappa[0], k2 = c->kappa[1];
    const double g1 = g_of(c->region[0], y[0]), g2 = g_of(c->region[1], y[1]);
    const double v1 = y[2], v2 = y[3];
    const double c11 = 2.0 * p->zeta1, c12 = -2.0 * p->mu1 * p->zeta2 * p->nu;
    const double c21 = -2.0 * p->mu2 * p->zeta1, c22 = 2.0 * p->zeta2 * p->nu;
    f[0] = v1;
    f[1] = v2;
    f[2] = -c11 * v1 - c12 * v2 + p->f1 - k1 * g1 + p->mu1 * n2 * k2 * g2;
    f[3] = -c21 * v1 - c22 * v2 + p->f2 - n2 * k2 * g2 + p->mu2 * k1 * g1;
    if (!J)
        return;
    const double d1 = c->region[0] != 0 ? 1.0 : 0.0, d2 = c->region[1] != 0 ? 1.0 : 0.0;
    const double Jt[16] = {0, 0, 1, 0,
                           0, 0, 0, 1,
                           -k1 * d1, p->mu1 * n2 * k2 * d2, -c11, -c12,
                           p->mu2 * k1 * d1, -n2 * k2 * d2, -c21, -c22};
    memcpy(J, Jt, sizeof Jt);
}

void gp_det_nd_field(const gp_det_nd *m, double t, const double *y, double *f, double *J) {
    if (m->kind == GP_DET_ND_OU) { /* the plane model's drift (its own modes) plus the load */
        f[0] = y[1];
        f[1] = gp_model_accel(&m->plane, t, y[0], y[1]) + y[2];
        f[2] = -m->lambda * y[2];
        if (J) { /* d accel / dx by a central difference of the plane's acceleration (the
                  * flow itself uses the exact Jacobian of each mode, lyapunov_flow.c) */
            const double h = 1e-6 * (1.0 + fabs(y[0]));
            const double ax = (gp_model_accel(&m->plane, t, y[0] + h, y[1]) -
                               gp_model_accel(&m->plane, t, y[0] - h, y[1])) / (2.0 * h);
            const double av = gp_model_accel(&m->plane, t, y[0], 1.0) -
                              gp_model_accel(&m->plane, t, y[0], 0.0);
            const double Jt[9] = {0, 1, 0, ax, av, 1, 0, 0, -m->lambda};
            memcpy(J, Jt, sizeof Jt);
        }
        return;
    }
    nd_ctx c = {.m = m, .d = m->d};
    if (m->kind == GP_DET_ND_TRAIN)
        for (int i = 0; i < 2; i++) {
            c.region[i] = gp_model_region(y[i]);
            c.kappa[i] = train_kappa(&m->train, i, t);
        }
    field_mode(&c, t, y, f, J);
}

void gp_det_nd_state_init(const gp_det_nd *m, gp_var_state *s, const double *y0, int k) {
    memset(s, 0, sizeof *s);
    s->dim = m->d;
    s->k = k;
    s->stuck = GP_FREE;
    for (int i = 0; i < s->dim; i++)
        s->y[i] = y0[i];
    for (int j = 0; j < k; j++)
        s->tangent[j * s->dim + j] = 1.0;
}

/* ---- the integration ------------------------------------------------------------------- */

static int nd_rhs(double t, const double *y, double *dydt, void *params) {
    const nd_ctx *c = params;
    const int d = c->d;
    double J[GP_LYAP_MAX_DIM * GP_LYAP_MAX_DIM];
    field_mode(c, t, y, dydt, J);
    return gp_var_tangent_rhs(d, c->k, J, y, dydt);
}

static void nd_guards(double t, const double *y, double *g, void *params) {
    (void)t;
    const nd_ctx *c = params;
    for (int i = 0; i < c->n_guards; i++)
        g[i] = y[c->guard_mesh[i]] - (double)c->guard_side[i];
}

/* The guards of the current regions: a separated mesh has both kinks (x = 1 rising,
 * x = -1 falling), a mesh in contact the kink towards separation. */
static void set_guards(nd_ctx *c, gp_ode_system *sys) {
    c->n_guards = 0;
    if (c->m->kind == GP_DET_ND_TRAIN)
        for (int i = 0; i < 2; i++) {
            const int sides[2] = {c->region[i] == 0 ? 1 : c->region[i],
                                  c->region[i] == 0 ? -1 : 0};
            for (int q = 0; q < 2; q++) {
                if (!sides[q])
                    continue;
                const int n = c->n_guards++;
                c->guard_mesh[n] = i;
                c->guard_side[n] = sides[q];
                /* separated: rising through +1, falling through -1; in contact: away */
                sys->direction[n] = (c->region[i] == 0) ? sides[q] : -c->region[i];
            }
        }
    sys->n_guards = c->n_guards;
}

/* Region of mesh i at the start (forward in time): on a kink by the velocity, then by the
 * acceleration (the field there does not depend on the side: g = 0). */
static int start_region(const gp_det_nd *m, double t, const double *y, int i) {
    const double x = y[i];
    if (fabs(x) != 1.0)
        return gp_model_region(x);
    const double w = x > 0.0 ? 1.0 : -1.0;
    double side = y[2 + i] * w;
    if (side == 0.0) {
        double f[GP_LYAP_MAX_DIM];
        gp_det_nd_field(m, t, y, f, NULL);
        side = f[2 + i] * w;
    }
    return side > 0.0 ? (int)w : 0;
}

static gp_status nd_flow(const gp_det_nd *m, const gp_flow_opts *o, double t0, double t1,
                         gp_var_state *s, gp_var_record *rec, gp_error *err) {
    const int d = m->d;
    nd_ctx c = {.m = m, .d = d, .k = s->k};
    const int train = (m->kind == GP_DET_ND_TRAIN);
    if (train)
        for (int i = 0; i < 2; i++)
            c.region[i] = start_region(m, t0, s->y, i);
    gp_var_pieces pc = {.o = o, .rec = rec};
    double t = t0;
    while (t < t1) {
        double te = t1;
        int at_switch = 0;
        if (train) {
            const double eps = switch_slack(&m->train, t);
            const double ts = fmin(next_switch(m->train.omega1, m->train.duty1, t, eps),
                                   next_switch(m->train.omega2, m->train.duty2, t, eps));
            /* the switches in (t, t1] (as gp_var_flow counts them), one within rounding
             * after t1 too: the next call starts beyond it */
            at_switch = ts <= t1 + switch_slack(&m->train, t1);
            te = fmin(te, ts);
            for (int i = 0; i < 2; i++)
                c.kappa[i] = train_kappa(&m->train, i, 0.5 * (t + te));
        }
        while (t < te) {
            gp_ode_system sys = {.rhs = nd_rhs, .guards = nd_guards, .params = &c};
            set_guards(&c, &sys);
            int fired = -1;
            gp_status st = gp_var_piece(&pc, &sys, &t, te, s, &fired, "deterministic flow", 0,
                                        err);
            if (st != GP_OK)
                return st;
            if (fired < 0)
                break;
            /* a kink of mesh i: saltation matrix I, the region changes */
            const int i = c.guard_mesh[fired];
            c.region[i] = (c.region[i] == 0) ? c.guard_side[fired] : 0;
            rec->crossings++;
        }
        if (at_switch)
            rec->switches++; /* a stiffness switch at a fixed instant: saltation matrix I */
    }
    return GP_OK;
}

gp_status gp_det_nd_flow(const gp_det_nd *m, const gp_flow_opts *o, double t0, double t1,
                         gp_var_state *s, gp_var_record *rec, gp_error *err) {
    gp_var_record local;
    if (!rec)
        rec = &local;
    memset(rec, 0, sizeof *rec);
    if (!m || !s)
        return gp_error_set(err, GP_ERR_INVALID, "deterministic flow: no model or no state");
    if (m->kind == GP_DET_ND_OU)
        return gp_var_flow_plane(&m->plane, m->lambda, o, t0, t1, s, rec, err);
    if (s->dim != m->d || s->k < 0 || s->k > s->dim || s->dim * (1 + s->k) > GP_ODE_MAX_DIM ||
        (m->kind != GP_DET_ND_LINEAR && m->kind != GP_DET_ND_TRAIN))
        return gp_error_set(err, GP_ERR_INVALID, "deterministic flow: a state of dimension %d "
                            "with %d tangents for a model of dimension %d", s->dim, s->k, m->d);
    if (!(t1 >= t0) || !isfinite(t0) || !isfinite(t1))
        return gp_error_set(err, GP_ERR_INVALID,
                            "deterministic flow: forward in time only (t0 = %g, t1 = %g)", t0, t1);
    for (int i = 0; i < s->dim; i++)
        if (!isfinite(s->y[i]))
            return gp_error_set(err, GP_ERR_INVALID, "deterministic flow: non-finite state");
    gp_flow_opts opts;
    gp_flow_opts_resolve(o, &opts);
    gp_var_state work = *s;
    gp_status st = nd_flow(m, &opts, t0, t1, &work, rec, err);
    if (st == GP_OK)
        *s = work;
    return st;
}

gp_status gp_det_nd_states_at(const gp_det_nd *m, const gp_flow_opts *o, double t0,
                              const double *y0, long n, const double *times, double *out,
                              gp_error *err) {
    if (!m || !y0 || (n > 0 && (!times || !out)) || n < 0)
        return gp_error_set(err, GP_ERR_INVALID, "deterministic states: bad arguments");
    gp_var_state s;
    gp_det_nd_state_init(m, &s, y0, 0);
    double t = t0;
    for (long i = 0; i < n; i++) {
        double ti = times[i];
        if (ti < t) {
            if (ti < t - 1e-12 * (1.0 + fabs(t)))
                return gp_error_set(err, GP_ERR_INVALID, "deterministic states: the times "
                                    "must be ascending from t0 (%.17g after %.17g)", ti, t);
            ti = t;
        }
        if (ti > t) {
            gp_status st = gp_det_nd_flow(m, o, t, ti, &s, NULL, err);
            if (st != GP_OK)
                return st;
            t = ti;
        }
        memcpy(out + i * m->d, s.y, sizeof(double) * (size_t)m->d);
    }
    return GP_OK;
}

/* ---- spectra and orbits: the shared loops of lyapunov.c and floquet.c ------------------ */

static gp_status flow_cb(const void *ctx, const gp_flow_opts *o, double t0, double t1,
                         gp_var_state *s, gp_var_record *rec, gp_error *err) {
    return gp_det_nd_flow(ctx, o, t0, t1, s, rec, err);
}

gp_status gp_det_nd_lyapunov(const gp_det_nd *m, const gp_lyap_opts *o, double t0,
                             const double *start, gp_lyap_result *r, gp_error *err) {
    memset(r, 0, sizeof *r);
    if (!m || !start)
        return gp_error_set(err, GP_ERR_INVALID, "Lyapunov spectrum: need a model and a start");
    gp_lyap_opts opts;
    if (o)
        opts = *o;
    else
        gp_lyap_opts_default(&opts);
    gp_var_state s;
    gp_det_nd_state_init(m, &s, start, m->d);
    return gp_lyap_run(flow_cb, m, &s, m->period, &opts, t0, r, err);
}

gp_status gp_det_nd_periodic_orbit(const gp_det_nd *m, const gp_flow_opts *flow, double t0,
                                   int p, const double *guess, double tol, double *orbit,
                                   double *mult_re, double *mult_im, gp_error *err) {
    if (!m || !guess)
        return gp_error_set(err, GP_ERR_INVALID, "periodic orbit: need a model and a guess");
    gp_var_state s;
    gp_det_nd_state_init(m, &s, guess, 0);
    return gp_periodic_orbit_run(flow_cb, m, &s, m->period, flow, t0, p, tol, orbit, mult_re,
                                 mult_im, err);
}
