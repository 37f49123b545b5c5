/* Reliability quantities of a density (reliability.h): crossing and impact rates by Rice's
 * formula, the flux of probability through a line x = c,
 *     nu(c, direction) = int_{direction} |v| p(c, v) dv
 * (S. O. Rice, "Mathematical analysis of random noise", Bell Syst. Tech. J. 23 (1944),
 * section 3.3; for a Markov density, the probability current of the Fokker–Planck equation
 * across x = c: its x-component is v p because the noise enters only the velocity), the
 * mean speed of the crossings int v^2 p dv / nu and the density of the crossing speed
 * u = |v|, u p(c, +-u) / nu. The v integrals are composite 4-point Gauss–Legendre rules
 * split at v = 0, where |v| p has its kink; the speed density is the bin average over
 * GP_IMPACT_BINS equal bins, each integrated with 4 Gauss points.
 * Also the absorbing half-planes of first passage ("x<-1"). */
#include "gearpi/reliability.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/quadrature.h"

#define PANEL_POINTS 4 /* Gauss–Legendre points per panel and per speed bin */

typedef struct {
    gp_density_fn p;
    const void *ctx;
    double gx[PANEL_POINTS], gw[PANEL_POINTS]; /* the rule on [-1, 1] */
} rice_ctx;

/* int_a^b |v|^k p(c, v) dv for k = 1 and 2 over panels equal panels (a < b, one sign). */
static void flux(const rice_ctx *q, double c, double a, double b, int panels, double *m1,
                 double *m2) {
    double h = (b - a) / panels, s1 = 0.0, s2 = 0.0;
    for (int i = 0; i < panels; i++) {
        double mid = a + (i + 0.5) * h;
        for (int j = 0; j < PANEL_POINTS; j++) {
            double v = mid + 0.5 * h * q->gx[j], w = 0.5 * h * q->gw[j];
            double pv = q->p(q->ctx, c, v), u = fabs(v);
            s1 += w * u * pv;
            s2 += w * u * u * pv;
        }
    }
    *m1 = s1;
    *m2 = s2;
}

/* Rate and mean speed of the crossings of x = c with velocity sign `sign` (-1: v < 0,
 * +1: v > 0) over the v range [v_lo, v_hi]; panels_neg / panels_pos panels on each side. */
static void crossing(const rice_ctx *q, double c, int sign, double v_lo, double v_hi,
                     int panels_neg, int panels_pos, double *rate, double *mean_speed) {
    double a = sign < 0 ? v_lo : 0.0, b = sign < 0 ? 0.0 : v_hi;
    if (sign < 0 && b > v_hi)
        b = v_hi;
    if (sign > 0 && a < v_lo)
        a = v_lo;
    double m1 = 0.0, m2 = 0.0;
    if (b > a)
        flux(q, c, a, b, sign < 0 ? panels_neg : panels_pos, &m1, &m2);
    *rate = m1 > 0.0 ? m1 : 0.0;
    *mean_speed = m1 > 0.0 ? m2 / m1 : 0.0;
}

/* The density of the crossing speed u = |v| at x = c, direction sign, as bin averages over
 * [0, u_max) (out: GP_IMPACT_BINS values), normalised so that sum out[k] du = 1 (all zero if
 * the flux is not positive). Only velocities within [v_lo, v_hi] contribute. */
static void speed_density(const rice_ctx *q, double c, int sign, double v_lo, double v_hi,
                          double *out) {
    double u_max = fmax(fabs(v_lo), fabs(v_hi)), du = u_max / GP_IMPACT_BINS;
    /* the speeds the box holds in this direction: u in [u_a, u_b] */
    double u_a = sign < 0 ? fmax(0.0, -v_hi) : fmax(0.0, v_lo);
    double u_b = sign < 0 ? -v_lo : v_hi;
    double total = 0.0;
    for (int k = 0; k < GP_IMPACT_BINS; k++) {
        double a = fmax(k * du, u_a), b = fmin((k + 1) * du, u_b), s = 0.0;
        if (b > a)
            for (int j = 0; j < PANEL_POINTS; j++) {
                double u = 0.5 * (a + b) + 0.5 * (b - a) * q->gx[j];
                s += 0.5 * (b - a) * q->gw[j] * u * q->p(q->ctx, c, sign * u);
            }
        out[k] = s;
        total += s;
    }
    for (int k = 0; k < GP_IMPACT_BINS; k++)
        out[k] = total > 0.0 ? out[k] / (total * du) : 0.0;
}

gp_status gp_reliability_rice(gp_density_fn p, const void *ctx, const gp_model *m, double v_lo,
                              double v_hi, int nv_quad, gp_reliability *r, double *impact_speed,
                              double *impact_speed_hi, gp_error *err) {
    if (!p || !m || !r)
        return gp_error_set(err, GP_ERR_INVALID, "reliability: no density, model or output");
    if (!(v_lo < v_hi) || !isfinite(v_lo) || !isfinite(v_hi))
        return gp_error_set(err, GP_ERR_INVALID, "reliability: velocity range [%g, %g]", v_lo,
                            v_hi);
    if (nv_quad < 16)
        return gp_error_set(err, GP_ERR_INVALID,
                            "reliability: %d velocity quadrature points (need >= 16)", nv_quad);
    rice_ctx q = {p, ctx, {0}, {0}};
    gp_status st = gp_gauss_legendre(PANEL_POINTS, q.gx, q.gw, err);
    if (st != GP_OK)
        return st;
    /* panels on each side of v = 0 in proportion to its length, at least one each */
    int panels = nv_quad / PANEL_POINTS;
    double neg = fmax(0.0, fmin(v_hi, 0.0) - v_lo), pos = fmax(0.0, v_hi - fmax(v_lo, 0.0));
    int pn = (int)ceil(panels * neg / (neg + pos)), pp = (int)ceil(panels * pos / (neg + pos));
    if (pn < 1)
        pn = 1;
    if (pp < 1)
        pp = 1;

    double region[GP_N_REGIONS];
    memcpy(region, r->region, sizeof region);
    memset(r, 0, sizeof *r);
    memcpy(r->region, region, sizeof region);
    if (gp_model_impact(m) & GP_MODEL_WALLS) { /* impacts on the walls x = -1, +1 */
        crossing(&q, -1.0, -1, v_lo, v_hi, pn, pp, &r->rate_wall[0], &r->mean_wall_speed[0]);
        crossing(&q, 1.0, +1, v_lo, v_hi, pn, pp, &r->rate_wall[1], &r->mean_wall_speed[1]);
    } else {
        double unused;
        crossing(&q, 1.0, -1, v_lo, v_hi, pn, pp, &r->rate_separation, &unused);
        crossing(&q, 1.0, +1, v_lo, v_hi, pn, pp, &r->rate_recontact, &unused);
        crossing(&q, -gp_model_coast(m), -1, v_lo, v_hi, pn, pp, &r->rate_back_impact,
                 &r->mean_back_speed); /* back-side contact below -coast (MODELS.md §8.4) */
    }
    if (impact_speed)
        speed_density(&q, (gp_model_impact(m) & GP_MODEL_WALLS) ? -1.0 : -gp_model_coast(m), -1,
                      v_lo, v_hi, impact_speed);
    if (impact_speed_hi)
        speed_density(&q, 1.0, +1, v_lo, v_hi, impact_speed_hi);
    return GP_OK;
}

/* ---- absorbing regions ------------------------------------------------------------- */

static const char *skip_space(const char *s) {
    while (isspace((unsigned char)*s))
        s++;
    return s;
}

gp_status gp_absorb_parse(const char *text, gp_absorb *a, gp_error *err) {
    memset(a, 0, sizeof *a);
    if (!text)
        return GP_OK;
    const char *s = skip_space(text);
    if (*s == '\0' || !strcmp(s, "none") ||
        (!strncmp(s, "none", 4) && *skip_space(s + 4) == '\0'))
        return GP_OK;
    if (*s != 'x' && *s != 'u' && *s != 'X' && *s != 'U')
        return gp_error_set(err, GP_ERR_INVALID,
                            "absorbing region '%s': need x<LEVEL or x>LEVEL (u for x), or none",
                            text);
    s = skip_space(s + 1);
    int below;
    if (*s == '<')
        below = 1;
    else if (*s == '>')
        below = 0;
    else
        return gp_error_set(err, GP_ERR_INVALID,
                            "absorbing region '%s': need '<' or '>' after the displacement",
                            text);
    s++;
    if (*s == '=')
        return gp_error_set(err, GP_ERR_INVALID,
                            "absorbing region '%s': write '%c' (the region is open; its "
                            "boundary is not absorbing)",
                            text, below ? '<' : '>');
    s = skip_space(s);
    char *end;
    double level = strtod(s, &end);
    if (end == s || !isfinite(level))
        return gp_error_set(err, GP_ERR_INVALID,
                            "absorbing region '%s': the level is not a finite number", text);
    if (*skip_space(end) != '\0')
        return gp_error_set(err, GP_ERR_INVALID,
                            "absorbing region '%s': unexpected '%s' after the level", text,
                            skip_space(end));
    a->active = 1;
    a->below = below;
    a->level = level;
    return GP_OK;
}

int gp_absorb_contains(const gp_absorb *a, double x) {
    if (!a || !a->active)
        return 0;
    return a->below ? x < a->level : x > a->level;
}

void gp_absorb_format(const gp_absorb *a, char *buf, int n) {
    if (n <= 0)
        return;
    if (!a || !a->active) {
        snprintf(buf, (size_t)n, "none");
        return;
    }
    /* the shortest %g that reads back as the same level */
    char num[40];
    for (int digits = 15; digits <= 17; digits++) {
        snprintf(num, sizeof num, "%.*g", digits, a->level);
        if (strtod(num, NULL) == a->level)
            break;
    }
    snprintf(buf, (size_t)n, "x%c%s", a->below ? '<' : '>', num);
}

int gp_absorb_wall(const gp_absorb *a, const gp_model *m) {
    if (!a || !a->active || !(gp_model_impact(m) & GP_MODEL_WALLS))
        return 0;
    if (a->below && a->level == -1.0)
        return -1;
    if (!a->below && a->level == 1.0)
        return 1;
    return 0;
}

gp_status gp_absorb_check(const gp_absorb *a, const gp_model *m, gp_error *err) {
    if (!a || !a->active || !(gp_model_impact(m) & GP_MODEL_WALLS))
        return GP_OK;
    if ((a->below && a->level < -1.0) || (!a->below && a->level > 1.0)) {
        char text[64];
        gp_absorb_format(a, text, sizeof text);
        return gp_error_set(err, GP_ERR_INVALID,
                            "absorbing region %s: the rattle model's paths stay in the gap "
                            "-1 <= x <= 1, so none would ever be absorbed; write %s for the "
                            "first impact on that wall, or a level inside the gap",
                            text, a->below ? "x<-1" : "x>1");
    }
    return GP_OK;
}
