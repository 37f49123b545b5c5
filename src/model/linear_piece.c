/* Closed-form motion on a linear piece x'' + c x' + k x = c0 + cc cos(W s) + cs sin(W s):
 * particular solution (c0 / k, or c0 s / c for k = 0, plus the periodic response to the
 * harmonic forcing) plus the free motion of the damped oscillator, whose transition matrix is
 * e^{-a s} [[C + a S, S], [-k S, C - a S]], a = c / 2, with C = cos(w s), S = sin(w s) / w
 * (w^2 = k - a^2 > 0) or C = cosh(w s), S = sinh(w s) / w (w^2 = a^2 - k > 0), written with
 * the two real exponentials and expm1 so that neither cancels (any textbook on linear ODEs,
 * e.g. Boyce & DiPrima, ch. 3). Exits through walls x = level are bracketed by sampling the
 * closed form (with a check for a minimum between samples, i.e. a grazing excursion) and
 * solved by Newton's method kept inside the bracket (safeguarded as in Press et al.,
 * Numerical Recipes, 9.4, "Newton-Raphson using derivative" with bisection). */
#include "model/linear_piece.h"
#include "model/trig_small.h"

#include <float.h>
#include <math.h>
#include <stddef.h>

int gp_lin_piece_applies(double k, double c, double W) {
    if (!isfinite(k) || !isfinite(c) || !isfinite(W) || !(c > 0.0) || k < 0.0)
        return 0;
    const double a = 0.5 * c;
    return !(k > 0.0 && k < 1e-6 * (a * a + W * W));
}

int gp_lin_piece_init(gp_lin_piece *L, double k, double c, double W) {
    if (!gp_lin_piece_applies(k, c, W))
        return -1;
    W = fabs(W);
    const double a = 0.5 * c;
    L->k = k;
    L->c = c;
    L->W = W;
    L->a = a;
    const double d = k - a * a;
    double rate;
    if (d > 0.0) {
        L->kind = 1;
        L->w = sqrt(d);
        L->l1 = 0.0;
        rate = fmax(L->w, a);
    } else if (d < 0.0) {
        L->kind = -1;
        L->w = sqrt(-d);
        L->l1 = (k > 0.0) ? -k / (a + L->w) : 0.0;
        rate = a + L->w;
    } else {
        L->kind = 0;
        L->w = 0.0;
        L->l1 = -a;
        rate = a;
    }
    rate = fmax(rate, W);
    L->step = 0.75 / rate;
    if (W > 0.0) {
        const double p = k - W * W, q = c * W, den = p * p + q * q;
        L->pa = p / den;
        L->pb = q / den;
    } else {
        L->pa = L->pb = 0.0; /* cos(0 s) = 1 joins the constant (gp_lin_motion_init) */
    }
    return 0;
}

/* cos and sin of a phase: for |p| <= 0.8 (the sampling steps' phases) by their Taylor
 * series (trig_small.h), else by the C library. */
static inline void cos_sin(double p, double *c, double *s) {
    if (!(fabs(p) <= 0.8)) {
        *c = cos(p);
        *s = sin(p);
        return;
    }
    gp_taylor_cos_sin(p, c, s);
}

/* e^{-a s} C and e^{-a s} S of the file's comment. */
static inline void free_parts(const gp_lin_piece *L, double s, double *ec, double *es) {
    if (L->kind > 0) {
        const double e = exp(-L->a * s);
        double c, sn;
        cos_sin(L->w * s, &c, &sn);
        *ec = e * c;
        *es = e * sn / L->w;
    } else if (L->kind < 0) {
        /* roots l1 = w - a and l2 = l1 - 2 w: e^{l2 s} = e^{l1 s} (1 + q) */
        const double q = expm1(-2.0 * L->w * s);
        const double e1 = (L->l1 == 0.0) ? 1.0 : exp(L->l1 * s);
        *ec = e1 * (1.0 + 0.5 * q);
        *es = -e1 * q / (2.0 * L->w);
    } else {
        const double e = exp(-L->a * s);
        *ec = e;
        *es = e * s;
    }
}

void gp_lin_piece_transition(const gp_lin_piece *L, double s, double P[2][2]) {
    double ec, es;
    free_parts(L, s, &ec, &es);
    P[0][0] = ec + L->a * es;
    P[0][1] = es;
    P[1][0] = -L->k * es;
    P[1][1] = ec - L->a * es;
}

void gp_lin_motion_init(gp_lin_motion *M, const gp_lin_piece *L, double c0, double cc, double cs,
                        double x0, double v0) {
    if (L->W == 0.0) {
        c0 += cc;
        cc = cs = 0.0;
    }
    M->L = L;
    M->c0 = c0;
    M->cc = cc;
    M->cs = cs;
    M->A = cc * L->pa - cs * L->pb;
    M->B = cc * L->pb + cs * L->pa;
    if (L->k > 0.0) {
        M->p0 = c0 / L->k;
        M->p1 = 0.0;
    } else {
        M->p0 = 0.0;
        M->p1 = c0 / L->c;
    }
    M->x0 = x0;
    M->v0 = v0;
    M->dx = x0 - (M->p0 + M->A);
    M->dv = v0 - (M->p1 + L->W * M->B);
}

void gp_lin_motion_eval(const gp_lin_motion *M, double s, double *x, double *v, double *acc) {
    const gp_lin_piece *L = M->L;
    double ec, es;
    free_parts(L, s, &ec, &es);
    double cw = 1.0, sw = 0.0;
    if (L->W != 0.0) {
        cos_sin(L->W * s, &cw, &sw);
    }
    const double xp = M->p0 + M->p1 * s + M->A * cw + M->B * sw;
    const double vp = M->p1 + L->W * (M->B * cw - M->A * sw);
    const double xx = xp + (ec + L->a * es) * M->dx + es * M->dv;
    const double vv = vp - L->k * es * M->dx + (ec - L->a * es) * M->dv;
    *x = xx;
    *v = vv;
    if (acc)
        *acc = M->c0 + M->cc * cw + M->cs * sw - L->c * vv - L->k * xx;
}

void gp_lin_piece_propagator(const gp_lin_piece *L, double h, double P[2][2], double g0[2],
                             double gc[2], double gs[2]) {
    gp_lin_piece_transition(L, h, P);
    gp_lin_motion M;
    gp_lin_motion_init(&M, L, 1.0, 0.0, 0.0, 0.0, 0.0);
    gp_lin_motion_eval(&M, h, &g0[0], &g0[1], NULL);
    if (L->W == 0.0) {
        gc[0] = g0[0]; /* cos(0 s) = 1 */
        gc[1] = g0[1];
        gs[0] = gs[1] = 0.0;
        return;
    }
    gp_lin_motion_init(&M, L, 0.0, 1.0, 0.0, 0.0, 0.0);
    gp_lin_motion_eval(&M, h, &gc[0], &gc[1], NULL);
    gp_lin_motion_init(&M, L, 0.0, 0.0, 1.0, 0.0, 0.0);
    gp_lin_motion_eval(&M, h, &gs[0], &gs[1], NULL);
}

/* ---- exits through walls ---------------------------------------------------------------- */

/* The search along sigma >= 0 (s = dir sigma) for one wall. */
typedef struct {
    const gp_lin_motion *M;
    int dir;
    double level;
    int side;
    double eps0, eps1; /* rounding level of e at sigma, eps0 + eps1 sigma: only e < -eps
                          counts as outside */
} wall_search;

static inline double band(const wall_search *w, double sigma) { return w->eps0 + w->eps1 * sigma; }

/* e = side (x - level), its derivative along sigma and the second derivative; the state. */
static void wall_eval(const wall_search *w, double sigma, double *e, double *de, double *dde,
                      double state[2]) {
    double x, v, acc;
    gp_lin_motion_eval(w->M, w->dir * sigma, &x, &v, &acc);
    *e = w->side * (x - w->level);
    *de = w->dir * w->side * v;
    *dde = w->side * acc;
    state[0] = x;
    state[1] = v;
}

/* de <= 0 at lo and > 0 at hi: e has a minimum inside. Newton's method on de (bisection when
 * it leaves the bracket) until the step is below 1e-11; returns 1 with *s_neg and its state as
 * soon as a point with e < -eps is seen (the minimum is then below the wall), else 0. */
static int dips_below(const wall_search *w, double lo, double dlo, double hi, double dhi,
                      double *s_neg, double *e_neg, double *d_neg, double state[2]) {
    double s = lo - dlo * (hi - lo) / (dhi - dlo);
    for (int it = 0; it < 60; it++) {
        if (!(s > lo && s < hi))
            s = 0.5 * (lo + hi);
        if (s <= lo || s >= hi)
            return 0;
        double e, de, dde, st[2];
        wall_eval(w, s, &e, &de, &dde, st);
        if (e < -band(w, s)) {
            *s_neg = s;
            *e_neg = e;
            *d_neg = de;
            state[0] = st[0];
            state[1] = st[1];
            return 1;
        }
        if (de <= 0.0)
            lo = s;
        else
            hi = s;
        if (!(dde > 0.0)) {
            s = 0.5 * (lo + hi);
            continue;
        }
        const double step = -de / dde;
        if (fabs(step) <= 1e-11 * fmax(1.0, fabs(s)))
            return 0; /* the minimum: e >= 0 there up to dde step^2 / 2 */
        s += step;
    }
    return 0;
}

/* e >= -eps at lo, e < -eps at hi (with e' = dhi there): the crossing, to a bracket of
 * max(1e-14, 4 ulp); returns the far end (e < -eps) and its state (state holds the state at
 * hi on entry). The first try is Newton's step from hi (it stays on the far side for a
 * concave e, as after a start on the wall), else the secant. Arguments e are shifted by eps. */
static double solve_exit(const wall_search *w, double lo, double elo, double hi, double ehi,
                         double dhi, double state[2]) {
    const double tol = fmax(1e-14, 4.0 * (nextafter(hi, INFINITY) - hi));
    double s = (dhi < 0.0) ? hi - ehi / dhi : lo - 1.0;
    if (!(s > lo && s < hi))
        s = (elo != ehi) ? lo + elo * (hi - lo) / (elo - ehi) : 0.5 * (lo + hi);
    double width_ref = hi - lo;
    for (int it = 0; it < 200; it++) {
        if (hi - lo <= tol)
            break;
        if (it % 4 == 3) {
            if (hi - lo > 0.5 * width_ref)
                s = 0.5 * (lo + hi); /* safeguard: Newton did not halve the bracket */
            width_ref = hi - lo;
        }
        if (!(s > lo && s < hi))
            s = 0.5 * (lo + hi);
        if (s <= lo || s >= hi)
            break;
        double e, de, dde, st[2];
        wall_eval(w, s, &e, &de, &dde, st);
        e += band(w, s); /* the root of e + eps: the far side of the rounding band */
        if (e < 0.0) {
            hi = s;
            state[0] = st[0];
            state[1] = st[1];
        } else {
            lo = s;
        }
        if (de == 0.0 || !isfinite(de)) {
            s = 0.5 * (lo + hi);
            continue;
        }
        double d = -e / de;
        if (fabs(d) < 0.5 * tol)
            d = copysign(0.5 * tol, d); /* step across the root to close the bracket */
        s += d;
    }
    return hi;
}

int gp_lin_motion_exit(const gp_lin_motion *M, int dir, double span, int n,
                       const gp_lin_wall *walls, double *s_exit, double state[2], long *steps) {
    if (n > 2)
        n = 2;
    const gp_lin_piece *L = M->L;
    const double step = L->step;
    /* Rounding of x: a few ulp of the terms that make it up at sigma (the constant ones, and
     * the drift c0 s / c and the free part's S dv, which grow at most like sigma), the free
     * part grown by up to e^{a span} backwards in time. Near a crossing that starts the
     * piece, e is of that size and its sign is noise: only e < -eps counts as outside. */
    const double as = L->a * span; /* e^as <= 1 + as + as^2 for as <= 1 */
    const double grow = (dir > 0) ? 1.0 : (as <= 1.0) ? 1.0 + as * (1.0 + as) : exp(fmin(as, 700.0));
    const double eps0 = 8.0 * DBL_EPSILON *
                        (1.0 + fabs(M->p0) + fabs(M->A) + fabs(M->B) + fabs(M->dx) * grow);
    const double eps1 = 8.0 * DBL_EPSILON * (fabs(M->p1) + fabs(M->dv) * grow);
    wall_search ws[2];
    double ea[2], da[2];
    for (int j = 0; j < n; j++) {
        ws[j] = (wall_search){.M = M, .dir = dir, .level = walls[j].level,
                              .side = walls[j].side, .eps0 = eps0, .eps1 = eps1};
        ea[j] = walls[j].side * (M->x0 - walls[j].level);
        da[j] = dir * walls[j].side * M->v0;
    }
    double sa = 0.0;
    *s_exit = 0.0;
    state[0] = M->x0;
    state[1] = M->v0;
    /* x' x'' along the integration: < 0 while x heads for an extremum, about |x' / x''| away */
    double va = M->v0, acc_a = M->c0 + M->cc - L->c * M->v0 - L->k * M->x0;
    while (sa < span) {
        /* A sampling interval must not hold two extrema of x (a rise and fall back and a dip
         * through a wall, as in the short flight after a slow impact): heading for one, the
         * next sample is taken 1.5 times its predicted distance away, just beyond it. */
        double h = step;
        if (dir * va * acc_a < 0.0)
            h = fmin(step, fmax(1.5 * fabs(va / acc_a), 1e-6 * step));
        double sb = sa + h;
        if (sb >= span * (1.0 - 1e-12))
            sb = span;
        double x, v, acc;
        gp_lin_motion_eval(M, dir * sb, &x, &v, &acc);
        (*steps)++;
        int best = -1;
        double best_s = INFINITY, best_state[2] = {x, v};
        double eb[2], db[2];
        for (int j = 0; j < n; j++) {
            eb[j] = walls[j].side * (x - walls[j].level);
            db[j] = dir * walls[j].side * v;
            double hi = -1.0, ehi = 0.0, dhi = 0.0, st[2] = {x, v};
            if (eb[j] < -(eps0 + eps1 * sb)) {
                hi = sb;
                ehi = eb[j];
                dhi = db[j];
            } else if (da[j] <= 0.0 && db[j] > 0.0) {
                double sn, en, dn;
                if (dips_below(&ws[j], sa, da[j], sb, db[j], &sn, &en, &dn, st)) {
                    hi = sn;
                    ehi = en;
                    dhi = dn;
                }
            }
            if (hi < 0.0)
                continue;
            const double r = solve_exit(&ws[j], sa, ea[j] + band(&ws[j], sa), hi,
                                        ehi + band(&ws[j], hi), dhi, st);
            if (r < best_s) {
                best_s = r;
                best = j;
                best_state[0] = st[0];
                best_state[1] = st[1];
            }
        }
        if (best >= 0) {
            *s_exit = dir * best_s;
            state[0] = best_state[0];
            state[1] = best_state[1];
            return best;
        }
        *s_exit = dir * sb;
        state[0] = x;
        state[1] = v;
        if (!isfinite(x) || !isfinite(v))
            return -1; /* the caller sees the state is not finite */
        sa = sb;
        va = v;
        acc_a = acc;
        for (int j = 0; j < n; j++) {
            ea[j] = eb[j];
            da[j] = db[j];
        }
    }
    return -1;
}
