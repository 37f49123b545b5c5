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
