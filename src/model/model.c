/* The models as functions of time and state, through their registry entries
 * (gp_model_info, registry.c): period, mesh stiffness, free-motion acceleration and
 * switch instants; the pieces the entries share: the square wave's switch instants
 * (k T and k T + duty T, always by the one expression of gp_switch_time so that the
 * stiffness and the switch list agree), the backlash law, the rattle force; the contact
 * regions and the flow options' defaults. */
#include "gearpi/model.h"
#include "model/flow_impl.h"

#include <math.h>
#include <string.h>

static const gp_model_info *info(const gp_model *m) {
    return gp_model_info_at((int)m->type);
}

double gp_model_period(const gp_model *m) {
    const gp_model_info *i = info(m);
    return i ? i->period(m) : NAN;
}

int gp_square_wave_switches(const gp_model *m) {
    return m->type == GP_MODEL_PIECEWISE && m->stiffness_kind == GP_STIFFNESS_OWN &&
           m->duty > 0.0 && m->duty < 1.0;
}

double gp_switch_time(const gp_model *m, double period, long k, int second) {
    return second ? (double)k * period + m->duty * period : (double)k * period;
}

/* Index k of the period [k T, (k + 1) T) that holds t, with the same rounding as
 * gp_switch_time. */
long gp_period_index(double t, double period) {
    long k = (long)floor(t / period);
    while ((double)k * period > t)
        k--;
    while ((double)(k + 1) * period <= t)
        k++;
    return k;
}

unsigned gp_model_impact(const gp_model *m) {
    const gp_model_info *i = m ? info(m) : NULL;
    return i ? i->impact : 0u;
}

double gp_model_stiffness(const gp_model *m, double t) {
    const gp_model_info *i = info(m);
    return i && i->stiffness ? i->stiffness(m, t) : 0.0;
}

double gp_square_wave_stiffness(const gp_model *m, double t) {
    if (m->duty >= 1.0)
        return m->kappa1;
    if (m->duty <= 0.0)
        return m->kappa2;
    const double T = gp_model_mesh_period(m);
    const long k = gp_period_index(t, T);
    return (t < gp_switch_time(m, T, k, 1)) ? m->kappa1 : m->kappa2;
}

double gp_backlash(double u) {
    if (u >= 1.0)
        return u - 1.0;
    if (u <= -1.0)
        return u + 1.0;
    return 0.0;
}

double gp_backlash_coast(double u, double c) {
    if (u >= 1.0)
        return u - 1.0;
    if (u <= -c)
        return u + c;
    return 0.0;
}

double gp_model_accel(const gp_model *m, double t, double x, double v) {
    const gp_model_info *i = info(m);
    return i ? i->accel(m, t, x, v) : 0.0;
}

double gp_rattle_force(const gp_model *m, double t) {
    return m->f0 + m->f1 * (sin(t) - m->alpha * cos(t));
}

double gp_next_switch(const gp_model *m, double t, int dir) {
    if ((m->type == GP_MODEL_SMOOTH || m->type == GP_MODEL_PIECEWISE) &&
        gp_excited_has_breaks(m))
        return gp_excited_next_break(m, t, dir);
    if (!gp_square_wave_switches(m))
        return dir > 0 ? INFINITY : -INFINITY;
    const double T = gp_model_mesh_period(m);
    const long k = gp_period_index(t, T);
    if (dir > 0) {
        for (long j = k; j <= k + 2; j++)
            for (int second = 0; second <= 1; second++) {
                const double s = gp_switch_time(m, T, j, second);
                if (s > t)
                    return s;
            }
    } else {
        for (long j = k + 1; j >= k - 2; j--)
            for (int second = 1; second >= 0; second--) {
                const double s = gp_switch_time(m, T, j, second);
                if (s < t)
                    return s;
            }
    }
    return dir > 0 ? INFINITY : -INFINITY; /* not reached for finite t */
}

int gp_model_switch_times(const gp_model *m, double t0, double t1, double *out, int max) {
    const gp_model_info *i = info(m);
    return i && i->switch_times ? i->switch_times(m, t0, t1, out, max) : 0;
}

int gp_square_wave_switch_times(const gp_model *m, double t0, double t1, double *out,
                                int max) {
    int n = 0;
    if (!(t1 > t0) || max <= 0)
        return 0;
    double t = t0;
    while (n < max) {
        const double s = gp_next_switch(m, t, +1);
        if (!(s <= t1))
            break;
        out[n++] = s;
        t = s;
    }
    return n;
}

int gp_model_region(double x) {
    if (x > 1.0)
        return 1;
    if (x < -1.0)
        return -1;
    return 0;
}

void gp_flow_opts_default(gp_flow_opts *o) {
    o->rtol = 1e-10;
    o->atol = 1e-12;
    o->h_max = 0.0;
    o->max_steps = 1000000;
    o->chatter_time = 1e-9;
    o->method = GP_FLOW_AUTO;
}

void gp_flow_opts_resolve(const gp_flow_opts *o, gp_flow_opts *out) {
    gp_flow_opts_default(out);
    if (!o)
        return;
    const long budget = out->max_steps;
    *out = *o;
    if (out->max_steps <= 0)
        out->max_steps = budget;
}

/* The restoring law without the stiffness factor, of y = x - e(t) (MODELS.md §8.4; e = 0
 * and the back level -1 without that excitation). */
static double restoring(const gp_model *m, double t, double x) {
    const double y = x - gp_model_te(m, t, NULL);
    if (m->type == GP_MODEL_SMOOTH)
        return m->a0 + y * (m->a1 + m->a3 * y * y);
    const double c = gp_model_coast(m);
    return y > 1.0 ? y - 1.0 : (y < -c ? y + c : 0.0); /* dead zone, half gap 1 */
}

double gp_model_mesh_force(const gp_model *m, double t, double x) {
    if (m->type == GP_MODEL_RATTLE)
        return NAN;
    double kappa = gp_model_stiffness(m, t);
    if (m->type == GP_MODEL_PIECEWISE) {
        /* t on a switch (within rounding of the step grid): the mean of both sides */
        double T = gp_model_mesh_period(m), eps = 1e-9 * T;
        double before = gp_model_stiffness(m, t - eps), after = gp_model_stiffness(m, t + eps);
        if (before != after)
            kappa = 0.5 * (before + after);
    }
    return kappa * restoring(m, t, x);
}
