/* gearpi convert --units (cli.h, gp_cli_print_units): a case in both unit systems, by the
 * scales of its [physical] section (docs/MODELS.md §5, docs/UNITS.md). Physical to
 * dimensionless: each model parameter that the gear data determine, with its formula and
 * the gear value it comes back to; dimensionless to physical: the period, the times, the
 * initial density, the box, the noise and the absorbing level of the case. The numbers are
 * converted by the library's units.h; this file only lays them out. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"
#include "gearpi/case.h"
#include "gearpi/units.h"

#define TWO_PI 6.283185307179586476925286766559

/* x (dimensionless) in unit; NaN if the unit is not defined by the scales. */
static double to(const gp_physical_scales *s, double x, const char *unit) {
    return gp_units_from_dimensionless(s, unit, &x, 1, NULL) == GP_OK ? x : NAN;
}

static void param(FILE *out, const char *name, double value, const char *formula,
                  const char *gear, double back, const char *unit) {
    char left[64];
    snprintf(left, sizeof left, "%s = %.10g", name, value);
    fprintf(out, "  %-22s %-24s <-> %s = %.10g %s\n", left, formula, gear, back, unit);
}

static void quantity(FILE *out, const char *name, double value, double back, const char *unit) {
    char left[96];
    snprintf(left, sizeof left, "%s = %.10g", name, value);
    fprintf(out, "  %-36s -> %.10g %s\n", left, back, unit);
}

static void scales(FILE *out, const gp_physical_scales *s, int rattle) {
    fprintf(out, "scales (x = b x~, t = t~ / w0%s):\n", rattle ? ", w0 = w" : "");
    fprintf(out, "  length      b          %.10g m (1 = %.10g um)\n", s->length,
            s->length * 1e6);
    fprintf(out, "  time        1/w0       %.10g s (w0 = %.10g rad/s)\n", s->time, s->w0);
    fprintf(out, "  velocity    b w0       %.10g m/s\n", s->velocity);
    fprintf(out, "  force unit  m b w0^2   %.10g N\n", s->force_unit);
    fprintf(out, "  stiffness   m w0^2     %.10g N/m\n", s->stiffness);
    fprintf(out, "  mass        m          %.10g kg (equivalent, on the line of action)\n",
            s->mass);
    fprintf(out, "  rates       w0         events per unit t~ times %.10g = per second\n",
            s->w0);
    fprintf(out, "  frequency   w0 / 2 pi  %.10g Hz per unit of omega\n", s->w0 / TWO_PI);
    if (s->teeth > 0)
        fprintf(out, "  input speed            %.10g rpm per unit of omega (z1 = %.10g)\n",
                to(s, 1, "rpm"), s->teeth);
}

/* The two-stage train (docs/MODELS.md §8.1): w0 = w1, stage 1's and stage 2's scales. */
static void train_params(FILE *out, const gp_case *c) {
    const gp_physical_scales *s = &c->physical.scales, *s2 = &c->physical.scales2;
    const gp_model *m = &c->model;
    double w1 = s->w0, w2 = m->train.nu * w1, b = s->length;
    param(out, "omega1", m->train.omega1, "z1 (2 pi speed / 60) / w1", "wm1",
          to(s, m->train.omega1, "rad/s"), "rad/s");
    fprintf(out, "  %-22s %-24s     = %.10g Hz", "", "", to(s, m->train.omega1, "Hz"));
    if (s->teeth > 0)
        fprintf(out, ", input speed %.10g rpm", to(s, m->train.omega1, "rpm"));
    fprintf(out, "\n");
    param(out, "omega2", m->train.omega2, "omega1 z3 / z2", "wm2",
          to(s, m->train.omega2, "rad/s"), "rad/s");
    param(out, "nu", m->train.nu, "w2 / w1", "w2", w2, "rad/s");
    param(out, "zeta1", m->train.zeta1, "c1 / (2 m1 w1)", "c1", 2 * m->train.zeta1 * s->mass * w1,
          "N s/m");
    param(out, "zeta2", m->train.zeta2, "c2 / (2 m2 w2)", "c2", 2 * m->train.zeta2 * s2->mass * w2,
          "N s/m");
    param(out, "mu1", m->train.mu1, "m2 / m12", "m12", s2->mass / m->train.mu1, "kg");
    param(out, "mu2", m->train.mu2, "m1 / m12", "m12", s->mass / m->train.mu2, "kg");
    param(out, "f1", m->train.f1, "r1 T_in / (J1 w1^2 b)", "m1 r1 T_in / J1",
          m->train.f1 * s->mass * b * w1 * w1, "N");
    param(out, "f2", m->train.f2, "r4 T_out / (J4 w1^2 b)", "m2 r4 T_out / J4",
          m->train.f2 * s2->mass * b * w1 * w1, "N");
    param(out, "kappa1_hi", m->train.kappa1_hi, "k1_hi / mean(k1)", "k1_hi",
          m->train.kappa1_hi * s->stiffness, "N/m");
    param(out, "kappa1_lo", m->train.kappa1_lo, "k1_lo / mean(k1)", "k1_lo",
          m->train.kappa1_lo * s->stiffness, "N/m");
    param(out, "kappa2_hi", m->train.kappa2_hi, "k2_hi / mean(k2)", "k2_hi",
          m->train.kappa2_hi * s2->stiffness, "N/m");
    param(out, "kappa2_lo", m->train.kappa2_lo, "k2_lo / mean(k2)", "k2_lo",
          m->train.kappa2_lo * s2->stiffness, "N/m");
}

/* The d-dimensional inputs of a two-stage case in physical units: the initial density and
 * the box per coordinate, and the noise as forces on each stage's line of action
 * (xi_i = (m_i b w1^2) xi~_i(w1 t): D_ij m_i m_j b^2 w1^3, in N^2 s). */
static void train_values(FILE *out, const gp_case *c) {
    const gp_physical_scales *s = &c->physical.scales;
    for (int a = 0; a < c->nd.d; a++) {
        char coord[8], name[48];
        gp_case_nd_coord(c, a, coord, sizeof coord);
        const char *unit = coord[0] == 'x' ? "um" : "m/s";
        const gp_axis *ax = gp_case_nd_axis(c, a);
        snprintf(name, sizeof name, "initial mean %s", coord);
        quantity(out, name, c->nd.mean[a], to(s, c->nd.mean[a], unit), unit);
        snprintf(name, sizeof name, "initial sd %s", coord);
        quantity(out, name, sqrt(c->nd.var[a]), to(s, sqrt(c->nd.var[a]), unit), unit);
        snprintf(name, sizeof name, "grid %s lo", coord);
        quantity(out, name, ax->lo, to(s, ax->lo, unit), unit);
        snprintf(name, sizeof name, "grid %s hi", coord);
        quantity(out, name, ax->hi, to(s, ax->hi, unit), unit);
    }
    double m[2] = {s->mass, c->physical.scales2.mass};
    double u = s->length * s->length * s->w0 * s->w0 * s->w0;
    static const char *const names[3] = {"noise D11", "noise D22", "noise D12"};
    const int ij[3][2] = {{0, 0}, {1, 1}, {0, 1}};
    for (int k = 0; k < 3; k++) {
        double D = c->nd.D[ij[k][0] * 2 + ij[k][1]];
        quantity(out, names[k], D, D * m[ij[k][0]] * m[ij[k][1]] * u, "N^2 s");
    }
}

/* The model parameters that [physical] determined, and the gear values they come back to. */
static void model_params(FILE *out, const gp_case *c) {
    const gp_physical_scales *s = &c->physical.scales;
    const gp_model *m = &c->model;
    fprintf(out, "physical -> dimensionless (the model, docs/MODELS.md §%s):\n",
            (int)m->type == (int)GP_MODEL_TWO_STAGE ? "8.1, §5" : "5");
    if ((int)m->type == (int)GP_MODEL_TWO_STAGE) {
        train_params(out, c);
        return;
    }
    if (m->type == GP_MODEL_RATTLE) {
        param(out, "alpha", m->alpha, "d1 / (I1 w)", "d1 / r1^2", m->alpha * s->mass * s->w0,
              "N s/m");
        param(out, "f0", m->f0, "T1 r1 / (I1 b w^2)", "T1 / r1", to(s, m->f0, "N"), "N");
        param(out, "f1", m->f1, "a / b", "a", to(s, m->f1, "um"), "um");
        return;
    }
    double w = to(s, m->omega, "rad/s");
    param(out, "omega", m->omega, "wm / w0", "wm", w, "rad/s");
    fprintf(out, "  %-22s %-24s     = %.10g Hz", "", "", to(s, m->omega, "Hz"));
    if (s->teeth > 0)
        fprintf(out, ", input speed %.10g rpm", to(s, m->omega, "rpm"));
    fprintf(out, "\n");
    param(out, "f0", m->f0, "F / (m b w0^2)", "F", to(s, m->f0, "N"), "N");
    param(out, "f1", m->f1, "F1 / (m b w0^2)", "F1", to(s, m->f1, "N"), "N");
    if (m->type == GP_MODEL_SMOOTH) {
        param(out, "zeta", m->zeta, "c / (2 sqrt(m k0))", "c", 2 * m->zeta * s->mass * s->w0,
              "N s/m");
    } else {
        param(out, "alpha", m->alpha, "c / sqrt(m k_m)", "c", m->alpha * s->mass * s->w0,
              "N s/m");
        param(out, "kappa1", m->kappa1, "k1 / k_m", "k1", to(s, m->kappa1, "N/m"), "N/m");
        param(out, "kappa2", m->kappa2, "k2 / k_m", "k2", to(s, m->kappa2, "N/m"), "N/m");
    }
}

/* The dimensionless inputs of the case in physical units. */
static void case_values(FILE *out, const gp_case *c) {
    const gp_physical_scales *s = &c->physical.scales;
    double T = gp_model_period(&c->model);
    fprintf(out, "dimensionless -> physical (the rest of the case):\n");
    quantity(out, "period T", T, to(s, T, "s"), "s");
    quantity(out, "time.dt", c->time.dt, to(s, c->time.dt, "s"), "s");
    quantity(out, "time.start", c->time.start, to(s, c->time.start, "s"), "s");
    quantity(out, "time.end", c->time.end, to(s, c->time.end, "s"), "s");
    for (int i = 0; i < c->time.n_output; i++) {
        char name[48];
        snprintf(name, sizeof name, "time.output[%d]", i);
        quantity(out, name, c->time.output[i], to(s, c->time.output[i], "s"), "s");
    }
    quantity(out, "mc.dt", c->mc.dt, to(s, c->mc.dt, "s"), "s");
    if ((int)c->model.type == (int)GP_MODEL_TWO_STAGE) {
        train_values(out, c);
        return;
    }
    quantity(out, "initial mean x", c->initial.mean_x, to(s, c->initial.mean_x, "um"), "um");
    quantity(out, "initial mean v", c->initial.mean_v, to(s, c->initial.mean_v, "m/s"), "m/s");
    quantity(out, "initial sd x", sqrt(c->initial.var_x), to(s, sqrt(c->initial.var_x), "um"),
             "um");
    quantity(out, "initial sd v", sqrt(c->initial.var_v),
             to(s, sqrt(c->initial.var_v), "m/s"), "m/s");
    quantity(out, "grid x lo", c->grid.x.lo, to(s, c->grid.x.lo, "um"), "um");
    quantity(out, "grid x hi", c->grid.x.hi, to(s, c->grid.x.hi, "um"), "um");
    quantity(out, "grid v lo", c->grid.v.lo, to(s, c->grid.v.lo, "m/s"), "m/s");
    quantity(out, "grid v hi", c->grid.v.hi, to(s, c->grid.v.hi, "m/s"), "m/s");
    /* xi = (m b w0^2) xi~(w0 t): E[xi(t) xi(t')] = D (m b w0^2)^2 / w0 delta(t - t') */
    double fu = s->force_unit;
    quantity(out, "noise D", c->noise.D, c->noise.D * fu * fu * s->time, "N^2 s");
    if (c->reliability.absorb.active)
        quantity(out, "reliability.absorb level", c->reliability.absorb.level,
                 to(s, c->reliability.absorb.level, "um"), "um");
}

int gp_cli_print_units(FILE *out, const gp_case *c) {
    if (!c->physical.given)
        return -1;
    fprintf(out, "gearpi convert: case '%s' in both unit systems (docs/UNITS.md)\n", c->name);
    scales(out, &c->physical.scales, c->model.type == GP_MODEL_RATTLE);
    if ((int)c->model.type == (int)GP_MODEL_TWO_STAGE) /* the scales above are stage 1's */
        fprintf(out, "  (two-stage: stage 1's scales, w0 = w1; stage 2: mass m2 = %.10g kg, "
                "mean k2 = %.10g N/m, force unit %.10g N)\n", c->physical.scales2.mass,
                c->physical.scales2.stiffness, c->physical.scales2.force_unit);
    model_params(out, c);
    case_values(out, c);
    return 0;
}
