/* Distances between the densities of two results at one output time, and their
 * moments and region masses side by side (PI vs MC, MC vs MC, PI vs PI). Pure
 * numerics on gp_result (no I/O). Densities are integrated with the midpoint rule
 * on the display bins; if the display grids differ, B is resampled onto A's bins
 * by bilinear interpolation of its bin-centre values (zero outside B's box).
 *   L1        = integral |pA - pB|                       (0 .. 2)
 *   Hellinger = sqrt(1/2 integral (sqrt pA - sqrt pB)^2) (0 .. 1); for unit-mass
 *               densities H^2 = 1 - integral sqrt(pA pB). Negative values (spline
 *               undershoot) count as zero. Densities are used as stored: not
 *               renormalised, so a mass lost from the box shows in the distances.
 *   KS        = max over bin edges |F_A - F_B|, F the cumulative sum of a binned
 *               marginal from the box's lower edge. */
#ifndef GEARPI_COMPARE_H
#define GEARPI_COMPARE_H

#include <stddef.h>

#include "gearpi/error.h"
#include "gearpi/result.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

/* Scalar quantities of a frame, compared side by side. */
enum {
    GP_Q_MASS = 0, GP_Q_MEAN_X, GP_Q_MEAN_V, GP_Q_VAR_X, GP_Q_COV_XV, GP_Q_VAR_V,
    GP_Q_BACK, GP_Q_SEPARATED, GP_Q_DRIVE,
    GP_N_QUANTITIES
};

/* "mass", "mean_x", "mean_v", "var_x", "cov_xv", "var_v", "back_contact",
 * "separated", "drive_contact"; NULL out of range. */
const char *gp_quantity_name(int q);

typedef struct gp_distances {
    double l1, hellinger;
    double ks;       /* marginals only; NaN for the joint density */
    double l1_noise; /* L1 expected from the standard errors alone, sqrt(2/pi) integral
                        sqrt(seA^2 + seB^2): the floor for MC; 0 without standard errors */
} gp_distances;

typedef struct gp_comparison {
    double t_a, t_b;       /* times of the two frames compared */
    int resampled;         /* B was resampled onto A's display grid */
    int has_se_a, has_se_b; /* the result carries standard errors (Monte Carlo) */
    gp_distances joint, x, v;
    double a[GP_N_QUANTITIES], b[GP_N_QUANTITIES];       /* each result's own values */
    double se_a[GP_N_QUANTITIES], se_b[GP_N_QUANTITIES]; /* standard errors (0 for PI) */
} gp_comparison;

/* Compare frame ia of a with frame ib of b. GP_ERR_INVALID for a bad index;
 * GP_ERR_NOMEM if resampling needs memory that is not there. */
gp_status gp_compare_frames(const gp_result *a, int ia, const gp_result *b, int ib,
                            gp_comparison *c, gp_error *err);

/* Midpoint-rule distances of two binned densities of n bins of size cell (area or
 * length). */
double gp_density_l1(const double *pa, const double *pb, size_t n, double cell);
double gp_density_hellinger(const double *pa, const double *pb, size_t n, double cell);
/* max_i |sum_{j<i} (pa_j - pb_j) h| over the n + 1 bin edges. */
double gp_density_ks(const double *pa, const double *pb, size_t n, double h);
/* sqrt(2/pi) sum sqrt(sa^2 + sb^2) cell; sa or sb may be NULL (zero). */
double gp_density_l1_noise(const double *sa, const double *sb, size_t n, double cell);

/* Nonzero if the two display grids are identical. */
int gp_display_same(const gp_display *a, const gp_display *b);

/* Resample a density p on display `from` onto the bin centres of display `to` (out
 * has to->nx * to->nv values, x fastest): bilinear in the bin-centre values, the edge
 * value between the last centre and the box edge, zero outside from's box. */
void gp_resample_joint(const gp_display *from, const double *p, const gp_display *to,
                       double *out);

/* The same along one axis: n bins on [lo, hi] onto m bins on [to_lo, to_hi]. */
void gp_resample_line(double lo, double hi, int n, const double *p, double to_lo, double to_hi,
                      int m, double *out);

GP_END_DECLS

#endif
