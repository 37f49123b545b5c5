/* The three gear models of MODELS.md §2 as functions of time and state: period, names,
 * mesh stiffness (harmonic, MODELS.md §2.1; square wave, MODELS.md §2.2), free-motion acceleration,
 * stiffness switch instants and contact regions, and the flow options' defaults.
 * The square wave's switch instants are k T and k T + duty T, always computed by the
 * one expression of switch_time() so that the stiffness and the switch list agree. */
#include "gearpi/model.h"
#include "model/flow_impl.h"

#include <math.h>
#include <string.h>

static const double two_pi = 6.283185307179586476925286766559;

double gp_model_period(const gp_model *m) {
    if (m->type == GP_MODEL_RATTLE)
        return two_pi;
    return two_pi / m->omega;
}

const char *gp_model_type_name(gp_model_type type) {
    switch (type) {
    case GP_MODEL_SMOOTH:
        return "smooth";
    case GP_MODEL_PIECEWISE:
        return "piecewise";
    case GP_MODEL_RATTLE:
        return "rattle";
    }
    return NULL;
}

int gp_model_type_parse(const char *name, gp_model_type *type) {
    static const gp_model_type all[] = {GP_MODEL_SMOOTH, GP_MODEL_PIECEWISE, GP_MODEL_RATTLE};
    if (!name)
        return -1;
    for (size_t i = 0; i < sizeof all / sizeof all[0]; i++)
        if (strcmp(name, gp_model_type_name(all[i])) == 0) {
            if (type)
                *type = all[i];
            return 0;
        }
    return -1;
}

int gp_square_wave_switches(const gp_model *m) {
    return m->type == GP_MODEL_PIECEWISE && m->duty > 0.0 && m->duty < 1.0;
}

double gp_switch_time(const gp_model *m, double period, long k, int second) {
    return second ? (double)k * period + m->duty * period : (double)k * period;
}

/* Index k of the period [k T, (k + 1) T) that holds t, with the same rounding as
 * gp_switch_time. */
static long period_index(double t, double period) {
    long k = (long)floor(t / period);
    while ((double)k * period > t)
        k--;
    while ((double)(k + 1) * period <= t)
        k++;
    return k;
}

double gp_model_stiffness(const gp_model *m, double t) {
    switch (m->type) {
    case GP_MODEL_SMOOTH:
        return 1.0 + m->eps * cos(m->omega * t);
    case GP_MODEL_PIECEWISE: {
        if (m->duty >= 1.0)
            return m->kappa1;
        if (m->duty <= 0.0)
            return m->kappa2;
        const double T = gp_model_period(m);
        const long k = period_index(t, T);
        return (t < gp_switch_time(m, T, k, 1)) ? m->kappa1 : m->kappa2;
    }
    case GP_MODEL_RATTLE:
        return 0.0;
    }
    return 0.0;
}

double gp_backlash(double u) {
    if (u >= 1.0)
        return u - 1.0;
    if (u <= -1.0)
        return u + 1.0;
    return 0.0;
}

double gp_model_accel(const gp_model *m, double t, double x, double v) {
    switch (m->type) {
    case GP_MODEL_SMOOTH: {
        const double c = cos(m->omega * t);
        const double g = m->a0 + x * (m->a1 + m->a3 * x * x);
        return m->f0 + m->f1 * c - 2.0 * m->zeta * v - (1.0 + m->eps * c) * g;
    }
    case GP_MODEL_PIECEWISE:
        return m->f0 + m->f1 * cos(m->omega * t) - m->alpha * v -
               gp_model_stiffness(m, t) * gp_backlash(x);
    case GP_MODEL_RATTLE:
        return gp_rattle_force(m, t) - m->alpha * v;
    }
    return 0.0;
}

double gp_rattle_force(const gp_model *m, double t) {
    return m->f0 + m->f1 * (sin(t) - m->alpha * cos(t));
}

double gp_next_switch(const gp_model *m, double t, int dir) {
    if (!gp_square_wave_switches(m))
        return dir > 0 ? INFINITY : -INFINITY;
    const double T = gp_model_period(m);
    const long k = period_index(t, T);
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
