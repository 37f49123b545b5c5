/* Conversion of gear data to the dimensionless models (MODELS.md §5).
 * Gear pair: m x'' + c x' + k(t) b g(x/b) = F + F1 cos(wm t) along the line of action, with
 * m = J1 J2 / (J1 r2^2 + J2 r1^2) and F = (J2 T1 r1 + J1 T2 r2) / (J1 r2^2 + J2 r1^2).
 * With x = b x~ and t = t~ / w0, w0 = sqrt(k_ref / m), dividing by m b w0^2 gives
 * x~'' + (c / sqrt(m k_ref)) x~' + (k / k_ref) g = F / (m b w0^2) + F1 / (m b w0^2) cos(...),
 * so 2 zeta = alpha = c / sqrt(m k_ref), omega = wm / w0, f0 = F / (b w0^2 m). MODELS.md §5's
 * alpha = c_bar / sqrt(k_m) is the same number when both c and k_m are taken per unit
 * equivalent mass (c_bar = c / m, since 1/m = r1^2/J1 + r2^2/J2, and k_m / m).
 * Rattle: t~ = w t (x = r1 theta: equivalent mass I1 / r1^2, force T1 / r1), alpha = d1 / (I1 w), f0 = T1 r1 / (I1 b w^2), f1 = a / b. */
#include "gearpi/physical.h"

#include <math.h>

#define TWO_PI 6.283185307179586476925286766559

typedef struct {
    const char *name;
    double value;
    int positive; /* must be > 0 (else only finite) */
} field;

static gp_status check_fields(const field *f, int n, gp_error *err) {
    for (int i = 0; i < n; i++) {
        if (!isfinite(f[i].value))
            return gp_error_set(err, GP_ERR_INVALID, "%s = %g: must be a finite number",
                                f[i].name, f[i].value);
        if (f[i].positive && !(f[i].value > 0))
            return gp_error_set(err, GP_ERR_INVALID, "%s = %.15g: must be positive", f[i].name,
                                f[i].value);
    }
    return GP_OK;
}

/* The common part of chapters 2 and 3 with reference stiffness k_ref. */
static void pair_scales(const gp_gear_pair *g, double k_ref, gp_physical_scales *s) {
    double den = g->J1 * g->r2 * g->r2 + g->J2 * g->r1 * g->r1;
    s->mass = g->J1 * g->J2 / den;
    s->force = (g->J2 * g->T1 * g->r1 + g->J1 * g->T2 * g->r2) / den;
    s->w0 = sqrt(k_ref / s->mass);
    s->length = g->b;
    s->time = 1 / s->w0;
    s->velocity = g->b * s->w0;
    s->force_unit = s->mass * g->b * s->w0 * s->w0;
    s->stiffness = k_ref;
    s->mesh_frequency = g->wm;
    s->teeth = g->z1;
}

/* z1 = 0 (not given) or a count of teeth >= 1. */
static gp_status check_teeth(double z1, gp_error *err) {
    if (z1 != 0 && !(z1 >= 1 && z1 <= 1e6))
        return gp_error_set(err, GP_ERR_INVALID, "z1 = %.15g: teeth of the input gear, >= 1",
                            z1);
    return GP_OK;
}

static gp_status check_pair(const gp_gear_pair *g, gp_error *err) {
    field f[] = {{"J1", g->J1, 1}, {"J2", g->J2, 1}, {"r1", g->r1, 1}, {"r2", g->r2, 1},
                 {"c", g->c, 1},   {"b", g->b, 1},   {"T1", g->T1, 0}, {"T2", g->T2, 0},
                 {"wm", g->wm, 1}, {"F1", g->F1, 0}, {"z1", g->z1, 0}};
    gp_status st = check_fields(f, (int)(sizeof f / sizeof f[0]), err);
    return st != GP_OK ? st : check_teeth(g->z1, err);
}

gp_status gp_physical_smooth(const gp_gear_pair *g, gp_model *m, gp_physical_scales *scales,
                             gp_error *err) {
    gp_status st = check_pair(g, err);
    if (st != GP_OK)
        return st;
    field f[] = {{"k0", g->k0, 1}};
    if ((st = check_fields(f, 1, err)) != GP_OK)
        return st;
    gp_physical_scales s;
    pair_scales(g, g->k0, &s);
    double unit_force = s.mass * g->b * s.w0 * s.w0;
    m->zeta = g->c / (2 * sqrt(s.mass * g->k0));
    m->omega = g->wm / s.w0;
    m->f0 = s.force / unit_force;
    m->f1 = g->F1 / unit_force;
    if (scales)
        *scales = s;
    return GP_OK;
}

gp_status gp_physical_piecewise(const gp_gear_pair *g, gp_model *m,
                                gp_physical_scales *scales, gp_error *err) {
    gp_status st = check_pair(g, err);
    if (st != GP_OK)
        return st;
    field f[] = {{"k1", g->k1, 1}, {"k2", g->k2, 1}, {"duty", g->duty, 1}};
    if ((st = check_fields(f, 3, err)) != GP_OK)
        return st;
    if (!(g->duty < 1))
        return gp_error_set(err, GP_ERR_INVALID, "duty = %.15g: must lie in (0, 1)", g->duty);
    double km = g->duty * g->k1 + (1 - g->duty) * g->k2;
    gp_physical_scales s;
    pair_scales(g, km, &s);
    double unit_force = s.mass * g->b * s.w0 * s.w0;
    m->alpha = g->c / sqrt(s.mass * km);
    m->omega = g->wm / s.w0;
    m->f0 = s.force / unit_force;
    m->f1 = g->F1 / unit_force;
    m->kappa1 = g->k1 / km;
    m->kappa2 = g->k2 / km;
    m->duty = g->duty;
    if (scales)
        *scales = s;
    return GP_OK;
}

gp_status gp_physical_rattle(const gp_rattle_gear *g, gp_model *m, gp_physical_scales *scales,
                             gp_error *err) {
    field f[] = {{"I1", g->I1, 1}, {"d1", g->d1, 1}, {"T1", g->T1, 0}, {"r1", g->r1, 1},
                 {"b", g->b, 1},   {"a", g->a, 0},   {"w", g->w, 1}, {"z1", g->z1, 0}};
    gp_status st = check_fields(f, (int)(sizeof f / sizeof f[0]), err);
    if (st == GP_OK)
        st = check_teeth(g->z1, err);
    if (st != GP_OK)
        return st;
    m->alpha = g->d1 / (g->I1 * g->w);
    m->f0 = g->T1 * g->r1 / (g->I1 * g->b * g->w * g->w);
    m->f1 = g->a / g->b;
    m->omega = 1;
    if (scales) { /* x = r1 theta: equivalent mass I1 / r1^2, force T1 / r1 */
        scales->mass = g->I1 / (g->r1 * g->r1);
        scales->force = g->T1 / g->r1;
        scales->w0 = g->w;
        scales->length = g->b;
        scales->time = 1 / g->w;
        scales->velocity = g->b * g->w;
        scales->force_unit = scales->mass * g->b * g->w * g->w;
        scales->stiffness = scales->mass * g->w * g->w;
        scales->mesh_frequency = g->w;
        scales->teeth = g->z1;
    }
    return GP_OK;
}

/* Two-stage train (MODELS.md §8.1). With d1 = r1 th1 - r2 th23, d2 = r3 th23 - r4 th4 the
 * torsional equations give m1 d1'' + F1 = m1 r1 T_in / J1 + (m1 / m12) F2 and
 * m2 d2'' + F2 = m2 r4 T_out / J4 + (m2 / m12) F1 (1/m1 = r1^2/J1 + r2^2/J23,
 * 1/m2 = r3^2/J23 + r4^2/J4, 1/m12 = r2 r3/J23); dividing by m_i b w1^2 with tau = w1 t
 * gives §8.1's model. A torque fluctuation dT_in enters as r1 dT_in / (J1 b w1^2), and
 * delta(t) = w1 delta(tau): D11 = S_in r1^2 / (J1^2 b^2 w1^3), likewise D22 and D12. */

#define TEETH_TOL 1e-9  /* a count of teeth is a whole number to this (relative) */
#define RATIO_TOL 1e-3  /* r2 / r1 = z2 / z1 and r4 / r3 = z4 / z3 to this (relative) */
#define MAX_DENOMINATOR 1000 /* the mesh frequencies' ratio p / q: q at most this */

static long gcd_long(long a, long b) {
    while (b) {
        long t = a % b;
        a = b;
        b = t;
    }
    return a;
}

static gp_status check_train(const gp_gear_train *g, gp_error *err) {
    field f[] = {{"J1", g->J1, 1},       {"J23", g->J23, 1},     {"J4", g->J4, 1},
                 {"r1", g->r1, 1},       {"r2", g->r2, 1},       {"r3", g->r3, 1},
                 {"r4", g->r4, 1},       {"k1_hi", g->k1_hi, 1}, {"k1_lo", g->k1_lo, 1},
                 {"duty1", g->duty1, 1}, {"k2_hi", g->k2_hi, 1}, {"k2_lo", g->k2_lo, 1},
                 {"duty2", g->duty2, 1}, {"c1", g->c1, 1},       {"c2", g->c2, 1},
                 {"b", g->b, 1},         {"T_in", g->T_in, 0},   {"T_out", g->T_out, 0},
                 {"z1", g->z1, 1},       {"z2", g->z2, 1},       {"z3", g->z3, 1},
                 {"z4", g->z4, 1},       {"speed", g->speed, 1}, {"S_in", g->S_in, 0},
                 {"S_out", g->S_out, 0}, {"S_io", g->S_io, 0}};
    gp_status st = check_fields(f, (int)(sizeof f / sizeof f[0]), err);
    if (st != GP_OK)
        return st;
    if (!(g->duty1 < 1) || !(g->duty2 < 1))
        return gp_error_set(err, GP_ERR_INVALID, "%s = %.15g: must lie in (0, 1)",
                            g->duty1 < 1 ? "duty2" : "duty1", g->duty1 < 1 ? g->duty2 : g->duty1);
    const double z[4] = {g->z1, g->z2, g->z3, g->z4};
    for (int i = 0; i < 4; i++)
        if (!(z[i] >= 1 && z[i] <= 1e6) || fabs(z[i] - nearbyint(z[i])) > TEETH_TOL * z[i])
            return gp_error_set(err, GP_ERR_INVALID,
                                "z%d = %.15g: a count of teeth, a whole number >= 1", i + 1,
                                z[i]);
    const struct { const char *name; double r, z; } ratio[2] = {
        {"r2", g->r2 / g->r1, z[1] / z[0]}, {"r4", g->r4 / g->r3, z[3] / z[2]}};
    for (int i = 0; i < 2; i++)
        if (fabs(ratio[i].r - ratio[i].z) > RATIO_TOL * ratio[i].z)
            return gp_error_set(err, GP_ERR_INVALID,
                                "%s: the base radii of mesh %d are in the ratio %.10g, its "
                                "teeth in %.10g: they must agree (to %g)", ratio[i].name,
                                i + 1, ratio[i].r, ratio[i].z, RATIO_TOL);
    long p = (long)nearbyint(z[1]), q = (long)nearbyint(z[2]), c = gcd_long(p, q);
    if (q / c > MAX_DENOMINATOR) /* omega1 / omega2 = z2 / z3 = (p/c) / (q/c) */
        return gp_error_set(err, GP_ERR_INVALID,
                            "z3 = %.15g: the mesh frequencies' ratio z2 / z3 = %ld / %ld has a "
                            "denominator above %d (the case's period would be that many mesh "
                            "periods of mesh 2)", z[2], p / c, q / c, MAX_DENOMINATOR);
    double S = g->S_in * g->S_out - g->S_io * g->S_io;
    if (g->S_in < 0 || g->S_out < 0 || S < -1e-12 * fabs(g->S_in * g->S_out))
        return gp_error_set(err, GP_ERR_INVALID,
                            "S_in = %.15g, S_out = %.15g, S_io = %.15g: the torque intensities "
                            "must be >= 0 with S_io^2 <= S_in S_out", g->S_in, g->S_out,
                            g->S_io);
    return GP_OK;
}

gp_status gp_physical_two_stage(const gp_gear_train *g, gp_model *m, double D[3],
                                gp_physical_scales *scales, gp_physical_scales *scales2,
                                gp_error *err) {
    gp_status st = check_train(g, err);
    if (st != GP_OK)
        return st;
    double m1 = 1 / (g->r1 * g->r1 / g->J1 + g->r2 * g->r2 / g->J23);
    double m2 = 1 / (g->r3 * g->r3 / g->J23 + g->r4 * g->r4 / g->J4);
    double m12 = g->J23 / (g->r2 * g->r3);
    double k1 = g->duty1 * g->k1_hi + (1 - g->duty1) * g->k1_lo;
    double k2 = g->duty2 * g->k2_hi + (1 - g->duty2) * g->k2_lo;
    double w1 = sqrt(k1 / m1), w2 = sqrt(k2 / m2);
    double wm1 = g->z1 * (TWO_PI * g->speed / 60);
    m->train.nu = w2 / w1;
    m->train.zeta1 = g->c1 / (2 * m1 * w1);
    m->train.zeta2 = g->c2 / (2 * m2 * w2);
    m->train.mu1 = m2 / m12;
    m->train.mu2 = m1 / m12;
    m->train.f1 = g->r1 * g->T_in / (g->J1 * w1 * w1 * g->b);
    m->train.f2 = g->r4 * g->T_out / (g->J4 * w1 * w1 * g->b);
    m->train.omega1 = wm1 / w1;
    m->train.omega2 = m->train.omega1 * g->z3 / g->z2;
    m->train.kappa1_hi = g->k1_hi / k1;
    m->train.kappa1_lo = g->k1_lo / k1;
    m->train.duty1 = g->duty1;
    m->train.kappa2_hi = g->k2_hi / k2;
    m->train.kappa2_lo = g->k2_lo / k2;
    m->train.duty2 = g->duty2;
    if (D) {
        double u = g->b * g->b * w1 * w1 * w1;
        D[0] = g->S_in * g->r1 * g->r1 / (g->J1 * g->J1 * u);
        D[1] = g->S_out * g->r4 * g->r4 / (g->J4 * g->J4 * u);
        D[2] = g->S_io * g->r1 * g->r4 / (g->J1 * g->J4 * u);
    }
    gp_physical_scales s = {.mass = m1, .force = m1 * g->r1 * g->T_in / g->J1, .w0 = w1,
                            .length = g->b, .time = 1 / w1, .velocity = g->b * w1,
                            .force_unit = k1 * g->b, .stiffness = k1, .mesh_frequency = wm1,
                            .teeth = g->z1};
    if (scales)
        *scales = s;
    if (scales2) {
        s.mass = m2, s.force = m2 * g->r4 * g->T_out / g->J4;
        s.force_unit = k2 * g->b, s.stiffness = k2, s.mesh_frequency = wm1 * g->z3 / g->z2, s.teeth = g->z3;
        *scales2 = s;
    }
    return GP_OK;
}
