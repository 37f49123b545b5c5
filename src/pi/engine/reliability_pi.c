/* Reliability quantities of a path-integration run (reliability_pi.h): Rice's formula
 * (gp_reliability_rice, src/model/reliability.c) on the scheme's interpolant of the current
 * density, and their mean over the steps of the last whole period. The velocity rule has
 * 8 points per cell of the v axis (at least 64): for the spline scheme two 4-point
 * Gauss–Legendre panels per quintic piece, for the source schemes' per-cell Lagrange
 * interpolants (degree points - 1 <= 3 for the usual 2 x 2 points) exact within a cell;
 * the rule error is then far below the interpolation error of the density itself. */
#include "pi/engine/reliability_pi.h"

#include <math.h>
#include <string.h>

static double density_at(const void *ctx, double x, double v) {
    return gp_pi_interpolate((const gp_pi *)ctx, x, v);
}

gp_status gp_pi_reliability(const gp_pi *pi, const gp_pi_problem *pb, const double region[3],
                            gp_reliability *rel, double *speed, double *speed_hi,
                            gp_error *err) {
    int nv = 8 * pb->cells_v;
    if (nv < 64)
        nv = 64;
    memcpy(rel->region, region, sizeof rel->region);
    return gp_reliability_rice(density_at, pi, &pb->model, pb->v_lo, pb->v_hi, nv, rel, speed,
                               speed_hi, err);
}

void gp_pi_period_begin(gp_pi_period_acc *acc, const gp_pi_problem *pb, double dt,
                        long n_steps) {
    memset(acc, 0, sizeof *acc);
    acc->first = -1;
    double ratio = gp_model_period(&pb->model) / dt, M = nearbyint(ratio);
    if (!(M >= 1.0) || fabs(ratio - M) > 1e-9 * ratio || M > (double)n_steps)
        return;
    acc->first = n_steps - (long)M + 1;
    acc->last = n_steps;
}

static void add_to(gp_reliability *s, const gp_reliability *a, double w) {
    for (int i = 0; i < GP_N_REGIONS; i++)
        s->region[i] += w * a->region[i];
    s->rate_separation += w * a->rate_separation;
    s->rate_recontact += w * a->rate_recontact;
    s->rate_back_impact += w * a->rate_back_impact;
    s->mean_back_speed += w * a->mean_back_speed;
    for (int i = 0; i < 2; i++) {
        s->rate_wall[i] += w * a->rate_wall[i];
        s->mean_wall_speed[i] += w * a->mean_wall_speed[i];
    }
}

gp_status gp_pi_period_add(gp_pi_period_acc *acc, const gp_pi *pi, const gp_pi_problem *pb,
                           long step, const double region[3], gp_result *r, gp_error *err) {
    if (acc->first < 0 || step < acc->first || step > acc->last)
        return GP_OK;
    gp_reliability rel;
    gp_status st = gp_pi_reliability(pi, pb, region, &rel, NULL, NULL, err);
    if (st != GP_OK)
        return st;
    /* the mean speeds are weighted by their rates (impacts per period), the rest plainly */
    double back = rel.mean_back_speed, wall[2] = {rel.mean_wall_speed[0], rel.mean_wall_speed[1]};
    rel.mean_back_speed = back * rel.rate_back_impact;
    rel.mean_wall_speed[0] = wall[0] * rel.rate_wall[0];
    rel.mean_wall_speed[1] = wall[1] * rel.rate_wall[1];
    add_to(&acc->sum, &rel, 1.0);
    acc->count++;
    r->period_reliability = acc->sum;
    r->has_period_reliability = 2;
    return GP_OK;
}

int gp_pi_period_resume(gp_pi_period_acc *acc, const gp_result *snap, long steps,
                        gp_result *r) {
    if (acc->first < 0 || steps < acc->first)
        return 1;
    if (snap->has_period_reliability != 2)
        return 0;
    acc->sum = snap->period_reliability;
    acc->count = steps - acc->first + 1;
    r->period_reliability = acc->sum;
    r->has_period_reliability = 2;
    return 1;
}

void gp_pi_period_finish(const gp_pi_period_acc *acc, double t0, double dt, gp_result *r) {
    long M = acc->last - acc->first + 1;
    if (acc->first < 0 || acc->count != M) {
        r->has_period_reliability = 0;
        memset(&r->period_reliability, 0, sizeof r->period_reliability);
        return;
    }
    gp_reliability a;
    memset(&a, 0, sizeof a);
    add_to(&a, &acc->sum, 1.0 / (double)M);
    /* back to mean speeds: sum of rate * speed over sum of rates */
    a.mean_back_speed = a.rate_back_impact > 0.0 ? a.mean_back_speed / a.rate_back_impact : 0.0;
    for (int i = 0; i < 2; i++)
        a.mean_wall_speed[i] = a.rate_wall[i] > 0.0 ? a.mean_wall_speed[i] / a.rate_wall[i] : 0.0;
    r->period_reliability = a;
    memset(&r->period_reliability_se, 0, sizeof r->period_reliability_se);
    r->has_period_reliability = 1;
    r->period_t0 = t0 + (double)(acc->first - 1) * dt;
    r->period_t1 = t0 + (double)acc->last * dt;
}
