/* The cubic Hermite interpolant of a coordinate over a piece of a Monte Carlo step and
 * the location of its first crossing of a level (events.c, excited.c): Newton's method kept
 * inside the bracket of its monotone pieces. Private to src/mc. */
#ifndef GEARPI_MC_HERMITE_H
#define GEARPI_MC_HERMITE_H

#include <math.h>

/* phi(s) = n (H(s) - b) for the cubic Hermite interpolant H on s in [0, 1]. */
typedef struct {
    double c0, c1, c2, c3;
} cubic;

static inline double cubic_at(const cubic *p, double s) {
    return p->c0 + s * (p->c1 + s * (p->c2 + s * p->c3));
}

/* The root of phi in [lo, hi] where phi is increasing, phi(lo) <= 0 < phi(hi) = fhi:
 * Newton's method kept inside the bracket (a bisection step whenever it would leave). */
static inline double monotone_root(const cubic *p, double lo, double hi, double fhi) {
    double flo = cubic_at(p, lo);
    double s = (flo < fhi) ? lo - flo * (hi - lo) / (fhi - flo) : 0.5 * (lo + hi);
    for (int it = 0; it < 60; it++) {
        const double f = cubic_at(p, s);
        if (f > 0.0)
            hi = s;
        else
            lo = s;
        if (f == 0.0 || hi - lo <= 1e-15)
            break;
        const double df = p->c1 + s * (2.0 * p->c2 + 3.0 * s * p->c3);
        double next = (df > 0.0) ? s - f / df : 0.5 * (lo + hi);
        if (!(next > lo && next < hi))
            next = 0.5 * (lo + hi);
        if (fabs(next - s) <= 1e-16)
            break;
        s = next;
    }
    return s;
}

/* The cubic Hermite interpolant H of x over a piece (s in [0, 1]) through (x0, v0 tau) and
 * (x1, v1 tau), with the ends of its monotone pieces (0, its critical points, 1). */
typedef struct {
    cubic h;
    double cut[4];
    int nc;
} hermite;

static inline void hermite_init(hermite *H, double x0, double v0, double x1, double v1, double tau) {
    const double d0 = tau * v0, d1 = tau * v1;
    H->h = (cubic){x0, d0, 3.0 * (x1 - x0) - 2.0 * d0 - d1, 2.0 * (x0 - x1) + d0 + d1};
    /* critical points: roots of 3 c3 s^2 + 2 c2 s + c1 in (0, 1) */
    const double qa = 3.0 * H->h.c3, qb = 2.0 * H->h.c2, qc = H->h.c1;
    double r[2];
    int nr = 0;
    if (qa != 0.0) {
        const double disc = qb * qb - 4.0 * qa * qc;
        if (disc > 0.0) {
            const double q = -0.5 * (qb + copysign(sqrt(disc), qb));
            r[nr++] = q / qa;
            if (q != 0.0)
                r[nr++] = qc / q;
        }
    } else if (qb != 0.0) {
        r[nr++] = -qc / qb;
    }
    if (nr == 2 && r[0] > r[1]) {
        const double tmp = r[0];
        r[0] = r[1];
        r[1] = tmp;
    }
    H->cut[0] = 0.0;
    H->nc = 1;
    for (int i = 0; i < nr; i++)
        if (r[i] > 0.0 && r[i] < 1.0)
            H->cut[H->nc++] = r[i];
    H->cut[H->nc++] = 1.0;
}

/* First s in (0, 1] where phi = n (H - b) rises from <= 0 to > 0, counting only after phi
 * has been <= 0 (a piece may start just outside its region after a located crossing);
 * -1 if none. */
static inline double hermite_crossing(const hermite *H, double b, double n) {
    const cubic p = {n * (H->h.c0 - b), n * H->h.c1, n * H->h.c2, n * H->h.c3};
    int armed = (p.c0 <= 0.0);
    for (int i = 0; i + 1 < H->nc; i++) {
        const double fb = cubic_at(&p, H->cut[i + 1]);
        if (armed && fb > 0.0)
            return monotone_root(&p, H->cut[i], H->cut[i + 1], fb);
        if (!armed && fb <= 0.0)
            armed = 1;
    }
    return -1.0;
}

#endif
