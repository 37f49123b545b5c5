/* Reliability quantities of the random response: what a gear engineer reads off the
 * density (docs/RELIABILITY.md). For the backlash
 * models (smooth, piecewise) with half gap 1: probability of drive-side contact (x > 1),
 * separation (|x| <= 1) and back-side contact (x < -1); mean rates of crossing the
 * contact boundaries by Rice's formula, the probability flux through x = c,
 *     nu_down(c) = int_{v<0} |v| p(c, v) dv,   nu_up(c) = int_{v>0} v p(c, v) dv,
 * (Rice, "Mathematical analysis of random noise", Bell Syst. Tech. J. 23 (1944));
 * tooth separation is a down-crossing of x = 1, a back-side impact a down-crossing of
 * x = -1. For the rattle model the walls x = -1 and x = +1 take the impacts: the rate at a
 * wall is the flux of incoming velocity (v < 0 at x = -1, v > 0 at x = +1), its mean
 * impact speed int |v|^2 p dv / rate. Units: dimensionless time (MODELS.md §2): rates are per
 * unit time, speeds in units of the dimensionless velocity. */
#ifndef GEARPI_RELIABILITY_H
#define GEARPI_RELIABILITY_H

#include "gearpi/error.h"
#include "gearpi/model.h"
#include "gearpi/result.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

/* gp_reliability, gp_absorb and GP_IMPACT_BINS are defined in result.h (a result carries
 * them). */

/* The density of a run as a function, for the quantities below: p(x, v) per unit area,
 * 0 outside the box. */
typedef double (*gp_density_fn)(const void *ctx, double x, double v);

/* Rice-formula quantities of the density p on the box [v_lo, v_hi] in v, for model m
 * (its type decides contact boundaries or walls). region[] is not computed here (the
 * caller has it from its own quadrature) and is left as given in *r; every other field is
 * set (those of the other model family to 0: rate_wall and mean_wall_speed for the
 * backlash models, the separation, re-contact and back-impact fields for rattle). The v
 * integrals use about nv_quad >= 16 points of a composite 4-point Gauss–Legendre rule,
 * split at v = 0. impact_speed (GP_IMPACT_BINS bin averages, or NULL) receives the density
 * of the impact speed |v| at the back flank x = -1 (incoming v < 0; rattle: the wall
 * x = -1), normalised to integrate to 1 over [0, max(|v_lo|, |v_hi|)) (all zero if the
 * rate is 0); impact_speed_hi (or NULL) the same at x = +1 for incoming v > 0 (rattle: the
 * wall x = +1; backlash models: the drive flanks meeting again, the re-contact speed).
 * Rattle: the density is not continuous at a wall (the impact law maps incoming v- to
 * outgoing -s v-, and flux conservation gives p(-1, v+) = p(-1, -v+/s) / s^2), so p(wall, v)
 * means the density next to the wall, the one-sided limit from inside the gap, and only its
 * incoming half enters the rates. p is evaluated at x = -1 and x = +1 exactly and must give
 * that limit there (the PI interpolants do: for rattle the box in x is the gap, the walls are
 * its edges). Probability stuck at a wall (v = 0) carries no flux and makes no impacts.
 * GP_ERR_INVALID for a bad range or nv_quad < 16. */
gp_status gp_reliability_rice(gp_density_fn p, const void *ctx, const gp_model *m, double v_lo,
                              double v_hi, int nv_quad, gp_reliability *r, double *impact_speed,
                              double *impact_speed_hi, gp_error *err);

/* Parse "x<-1", "u < -1", "x>1.5" (u is the displacement's name in the piecewise model):
 * GP_ERR_INVALID with the reason on anything else (also "x<=-1": the region is open, its
 * boundary x = level does not belong to it). "", NULL or "none" gives active = 0. */
gp_status gp_absorb_parse(const char *text, gp_absorb *a, gp_error *err);

/* Whether x lies in the open absorbing region, x < level or x > level (0 when not active). */
int gp_absorb_contains(const gp_absorb *a, double x);

/* Rattle model (m->type GP_MODEL_RATTLE): the region beyond a wall, x < -1 or x > 1 (level
 * exactly -1 below, or +1 above), means the first impact on that wall (a path is absorbed at
 * its first impact there: the first back-side impact); returns that wall, -1 or +1. 0 for
 * any other region or model (a level strictly inside the gap keeps its meaning, a region
 * inside the gap). */
int gp_absorb_wall(const gp_absorb *a, const gp_model *m);

/* Whether a suits model m: GP_ERR_INVALID, with the reason, for a rattle region that
 * begins beyond a wall (x < level < -1 or x > level > 1: no path ever gets there). GP_OK
 * for an inactive region. */
gp_status gp_absorb_check(const gp_absorb *a, const gp_model *m, gp_error *err);

/* Canonical text of a ("x<-1", or "none"), into buf of size n. */
void gp_absorb_format(const gp_absorb *a, char *buf, int n);

GP_END_DECLS

#endif
