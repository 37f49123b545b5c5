/* Tests of the physical units (units.h, gp_result_to_physical, the /physical group of a
 * result file; docs/UNITS.md, docs/MODELS.md §5): the unit names, the round trips
 * physical -> dimensionless -> physical (and back) to 1e-12, the scales of C3a's gear data
 * against the formulas of §5 evaluated here, the gear data recovered from the converted
 * model, the densities of a converted result integrating to the same probabilities, and the
 * scales written and read back (a file without them still reads). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "gearpi/h5.h"
#include "gearpi/physical.h"
#include "gearpi/result.h"
#include "gearpi/units.h"
#include "testutil.h"

#define CHECK_OK(x) CHECK((x) == GP_OK)
#define TWO_PI 6.283185307179586476925286766559

/* |a - b| <= tol |b| */
#define CHECK_REL(a, b, tol) CHECK_CLOSE((a), (b), (tol) * fabs((double)(b)))

/* C3a's gear data (examples/c3a-physical.ini), with a pinion of 25 teeth. */
static gp_gear_pair c3a_pair(void) {
    gp_gear_pair g = {.J1 = 0.002, .J2 = 0.008, .r1 = 0.03, .r2 = 0.06, .k1 = 2.4e8,
                      .k2 = 1.6e8, .duty = 0.5, .c = 1490.712, .b = 50e-6, .T1 = 240,
                      .T2 = 0, .wm = 11403.95, .F1 = 1000, .z1 = 25};
    return g;
}

static void test_names(void) {
    gp_physical_scales s = {0};
    s.teeth = 20;
    gp_unit u;
    gp_error err;
    CHECK_OK(gp_unit_parse("um", NULL, &u, &err));
    CHECK(u.quantity == GP_QUANTITY_LENGTH && u.si == 1e-6);
    CHECK_OK(gp_unit_parse("\xc2\xb5m", NULL, &u, &err));
    CHECK(u.quantity == GP_QUANTITY_LENGTH && u.si == 1e-6);
    CHECK_OK(gp_unit_parse("m_s", NULL, &u, &err));
    CHECK(u.quantity == GP_QUANTITY_VELOCITY && u.si == 1);
    CHECK_OK(gp_unit_parse("Hz", NULL, &u, &err));
    CHECK(u.quantity == GP_QUANTITY_FREQUENCY && u.si == TWO_PI);
    CHECK_OK(gp_unit_parse("per_s", NULL, &u, &err));
    CHECK(u.quantity == GP_QUANTITY_RATE && u.si == 1);
    CHECK_OK(gp_unit_parse("N/um", NULL, &u, &err));
    CHECK(u.quantity == GP_QUANTITY_STIFFNESS && u.si == 1e6);
    CHECK_OK(gp_unit_parse("1", NULL, &u, &err));
    CHECK(u.quantity == GP_QUANTITY_NUMBER && u.si == 1);
    /* rpm: 60 rpm of a 20-tooth gear is a mesh frequency of 20 rev/s = 40 pi rad/s */
    CHECK_OK(gp_unit_parse("rpm", &s, &u, &err));
    CHECK(u.quantity == GP_QUANTITY_FREQUENCY);
    CHECK_REL(60 * u.si, 20 * TWO_PI, 1e-15);
    CHECK(gp_unit_parse("rpm", NULL, &u, &err) == GP_ERR_INVALID);
    CHECK(strstr(err.message, "z1") != NULL);
    CHECK(gp_unit_parse("furlong", NULL, &u, &err) == GP_ERR_INVALID);
    CHECK(strstr(err.message, "furlong") != NULL);
    /* no scales: a unit with a quantity cannot be converted */
    double x = 1;
    gp_physical_scales none = {0};
    CHECK(gp_units_to_dimensionless(&none, "um", &x, 1, &err) == GP_ERR_INVALID);
    CHECK(gp_units_to_dimensionless(NULL, "um", &x, 1, &err) == GP_ERR_INVALID);
    CHECK_OK(gp_units_to_dimensionless(NULL, "1", &x, 1, &err));
    CHECK(x == 1);
}

/* The scales of C3a's gear data, by the formulas of MODELS.md §5 written out here. */
static void test_c3a_scales(void) {
    gp_gear_pair g = c3a_pair();
    gp_model m;
    memset(&m, 0, sizeof m);
    m.type = GP_MODEL_PIECEWISE;
    gp_physical_scales s;
    CHECK_OK(gp_physical_piecewise(&g, &m, &s, NULL));
    double mass = 0.002 * 0.008 / (0.002 * 0.06 * 0.06 + 0.008 * 0.03 * 0.03); /* 10/9 kg */
    double km = 0.5 * 2.4e8 + 0.5 * 1.6e8;                                     /* 2e8 N/m */
    double w0 = sqrt(km / mass);
    CHECK_REL(mass, 10.0 / 9.0, 1e-15);
    CHECK_REL(s.mass, mass, 1e-15);
    CHECK_REL(s.w0, w0, 1e-15);
    CHECK_REL(s.time, 1 / w0, 1e-15);
    CHECK(s.length == 50e-6);
    CHECK_REL(s.velocity, 50e-6 * w0, 1e-15);
    CHECK_REL(s.force_unit, km * 50e-6, 1e-15); /* m b w0^2 = k_m b = 10 kN */
    CHECK_REL(s.force_unit, 1e4, 1e-15);
    CHECK_REL(s.stiffness, km, 1e-15);
    CHECK_REL(s.force, 0.008 * 240 * 0.03 / (0.002 * 0.0036 + 0.008 * 0.0009), 1e-15);
    CHECK(s.mesh_frequency == 11403.95 && s.teeth == 25);
    /* the conversions by name against the same numbers */
    double x[4] = {1.1, -1.8, 3.2, 0};
    CHECK_OK(gp_units_from_dimensionless(&s, "um", x, 4, NULL));
    CHECK_REL(x[0], 55, 1e-15);
    CHECK_REL(x[1], -90, 1e-15);
    CHECK_REL(x[2], 160, 1e-15);
    CHECK(x[3] == 0);
    double w = m.omega;
    CHECK_OK(gp_units_from_dimensionless(&s, "Hz", &w, 1, NULL));
    CHECK_REL(w, 11403.95 / TWO_PI, 1e-14);
    double n = m.omega;
    CHECK_OK(gp_units_from_dimensionless(&s, "rpm", &n, 1, NULL));
    CHECK_REL(n, 60 * 11403.95 / (TWO_PI * 25), 1e-14); /* the pinion's speed */
    double t = TWO_PI / m.omega;                        /* the period: one mesh period */
    CHECK_OK(gp_units_from_dimensionless(&s, "ms", &t, 1, NULL));
    CHECK_REL(t, 1e3 * TWO_PI / 11403.95, 1e-14);
    double rate = 2;
    CHECK_OK(gp_units_from_dimensionless(&s, "1/s", &rate, 1, NULL));
    CHECK_REL(rate, 2 * w0, 1e-15);
    double f = m.f0;
    CHECK_OK(gp_units_from_dimensionless(&s, "kN", &f, 1, NULL));
    CHECK_REL(f, 4.0, 1e-13); /* F = 4000 N */
}

/* Physical -> dimensionless -> physical, and the reverse, for every unit, to 1e-12. */
static void test_round_trip(void) {
    gp_gear_pair g = c3a_pair();
    gp_model m;
    memset(&m, 0, sizeof m);
    gp_physical_scales s;
    CHECK_OK(gp_physical_piecewise(&g, &m, &s, NULL));
    static const char *const names[] = {"1",  "m",     "mm",  "um",  "nm",  "m/s", "mm/s",
                                        "s",  "ms",    "us",  "1/s", "rad/s", "Hz", "kHz",
                                        "rpm", "N",    "kN",  "N/m", "N/mm", "N/um"};
    uint64_t seed = 7;
    double worst = 0;
    for (size_t k = 0; k < sizeof names / sizeof names[0]; k++) {
        double a[64], b[64];
        for (int i = 0; i < 64; i++) {
            seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
            double u = (double)(seed >> 11) / 9007199254740992.0;
            a[i] = (u - 0.4) * pow(10.0, (double)(i % 13) - 6);
        }
        memcpy(b, a, sizeof a);
        CHECK_OK(gp_units_to_dimensionless(&s, names[k], b, 64, NULL));
        CHECK_OK(gp_units_from_dimensionless(&s, names[k], b, 64, NULL));
        for (int i = 0; i < 64; i++)
            worst = fmax(worst, fabs(b[i] - a[i]) / fabs(a[i]));
        memcpy(b, a, sizeof a);
        CHECK_OK(gp_units_from_dimensionless(&s, names[k], b, 64, NULL));
        CHECK_OK(gp_units_to_dimensionless(&s, names[k], b, 64, NULL));
        for (int i = 0; i < 64; i++)
            worst = fmax(worst, fabs(b[i] - a[i]) / fabs(a[i]));
    }
    CHECK(worst <= 1e-12);
    printf("  unit round trips: largest relative error %.3g\n", worst);
}

/* The gear data come back from the dimensionless model and the scales (to 1e-12). */
static void test_model_round_trip(void) {
    gp_gear_pair g = c3a_pair();
    gp_model m;
    memset(&m, 0, sizeof m);
    gp_physical_scales s;
    CHECK_OK(gp_physical_piecewise(&g, &m, &s, NULL));
    double wm = m.omega, F1 = m.f1, F = m.f0, k1 = m.kappa1, k2 = m.kappa2;
    CHECK_OK(gp_units_from_dimensionless(&s, "rad/s", &wm, 1, NULL));
    CHECK_OK(gp_units_from_dimensionless(&s, "N", &F1, 1, NULL));
    CHECK_OK(gp_units_from_dimensionless(&s, "N", &F, 1, NULL));
    CHECK_OK(gp_units_from_dimensionless(&s, "N/m", &k1, 1, NULL));
    CHECK_OK(gp_units_from_dimensionless(&s, "N/m", &k2, 1, NULL));
    CHECK_REL(wm, g.wm, 1e-12);
    CHECK_REL(F1, g.F1, 1e-12);
    CHECK_REL(F, s.force, 1e-12);
    CHECK_REL(k1, g.k1, 1e-12);
    CHECK_REL(k2, g.k2, 1e-12);
    CHECK_REL(m.alpha * s.mass * s.w0, g.c, 1e-12); /* alpha = c / (m w0) */
    /* smooth: zeta = c / (2 m w0) */
    gp_gear_pair h = g;
    h.k0 = 2e8;
    memset(&m, 0, sizeof m);
    CHECK_OK(gp_physical_smooth(&h, &m, &s, NULL));
    CHECK_REL(2 * m.zeta * s.mass * s.w0, h.c, 1e-12);
    CHECK_REL(m.omega * s.w0, h.wm, 1e-12);
    CHECK_REL(s.force_unit, h.k0 * h.b, 1e-12);
    /* rattle: x = r1 theta, mass I1 / r1^2, t~ = w t */
    gp_rattle_gear rg = {.I1 = 3e-4, .d1 = 0.02, .T1 = 0.5, .r1 = 0.04, .b = 1e-4, .a = 2e-5,
                         .w = 900, .z1 = 0};
    memset(&m, 0, sizeof m);
    CHECK_OK(gp_physical_rattle(&rg, &m, &s, NULL));
    CHECK_REL(s.mass, 3e-4 / (0.04 * 0.04), 1e-15);
    CHECK_REL(m.f0 * s.force_unit, rg.T1 / rg.r1, 1e-12);  /* the drag force */
    CHECK_REL(m.alpha * s.mass * s.w0 * rg.r1 * rg.r1, rg.d1, 1e-12);
    CHECK_REL(m.f1 * s.length, rg.a, 1e-12);
    CHECK(s.teeth == 0);
    double n = 1;
    CHECK(gp_units_from_dimensionless(&s, "rpm", &n, 1, NULL) == GP_ERR_INVALID);
    rg.z1 = 0.5; /* not a count of teeth */
    CHECK(gp_physical_rattle(&rg, &m, &s, NULL) == GP_ERR_INVALID);
}

/* A result with Gaussian densities on its display grid, reliability and first passage. */
static void synthetic(gp_result *r) {
    gp_display d = {60, 50, -1.8, 3.2, -1.8, 1.8};
    gp_error err;
    CHECK_OK(gp_result_alloc(r, &d, 2, 0, 1, &err));
    CHECK_OK(gp_result_alloc_reliability(r, &err));
    strcpy(r->method, "mc");
    r->period = TWO_PI / 0.85;
    r->dt = r->period / 1000;
    r->rate_window = r->period / 100;
    double hx = (d.x_hi - d.x_lo) / d.nx, hv = (d.v_hi - d.v_lo) / d.nv;
    for (int i = 0; i < r->n_frames; i++) {
        gp_frame *f = &r->frames[i];
        f->t = (39 + i) * r->period;
        double mx = 1.1 + 0.2 * i, sx = 0.4, sv = 0.3;
        f->mean[0] = mx;
        f->mean[1] = 0.05;
        f->cov[0] = sx * sx, f->cov[1] = 0.01, f->cov[2] = sv * sv;
        for (int iv = 0; iv < d.nv; iv++)
            for (int ix = 0; ix < d.nx; ix++) {
                double zx = (gp_display_x(&d, ix) - mx) / sx, zv = gp_display_v(&d, iv) / sv;
                f->joint[iv * d.nx + ix] = exp(-0.5 * (zx * zx + zv * zv)) / (TWO_PI * sx * sv);
                f->joint_se[iv * d.nx + ix] = 1e-3 * f->joint[iv * d.nx + ix];
            }
        for (int ix = 0; ix < d.nx; ix++) {
            double s = 0;
            for (int iv = 0; iv < d.nv; iv++)
                s += f->joint[iv * d.nx + ix] * hv;
            f->marginal_x[ix] = s;
        }
        for (int iv = 0; iv < d.nv; iv++) {
            double s = 0;
            for (int ix = 0; ix < d.nx; ix++)
                s += f->joint[iv * d.nx + ix] * hx;
            f->marginal_v[iv] = s;
        }
        f->reliability.rate_back_impact = 0.0125;
        f->reliability.mean_back_speed = 0.3;
        f->reliability.region[0] = 0.02;
        for (int k = 0; k < GP_IMPACT_BINS; k++)
            f->impact_speed[k] = k < 32 ? 1.0 / (32 * 1.8 / GP_IMPACT_BINS) : 0;
    }
    r->absorb = (gp_absorb){1, 1, -1};
    CHECK_OK(gp_result_alloc_survival(r, 11, 0, &err));
    for (int k = 0; k < 11; k++) {
        r->survival_t[k] = k * r->period;
        r->survival[k] = exp(-0.01 * r->survival_t[k]);
        r->first_passage[k] = 0.01 * r->survival[k];
    }
}

static double area(const gp_display *d) {
    return (d->x_hi - d->x_lo) / d->nx * ((d->v_hi - d->v_lo) / d->nv);
}

/* The densities of a converted result integrate to the same probabilities. */
static void test_result_to_physical(void) {
    gp_gear_pair g = c3a_pair();
    gp_model m;
    memset(&m, 0, sizeof m);
    gp_physical_scales s;
    CHECK_OK(gp_physical_piecewise(&g, &m, &s, NULL));
    gp_result a, b;
    synthetic(&a);
    synthetic(&b);
    gp_error err;
    CHECK(gp_result_to_physical(&b, &err) == GP_ERR_INVALID); /* no scales */
    CHECK(strstr(err.message, "[physical]") != NULL);
    b.has_physical = 1;
    b.physical = s;
    CHECK_OK(gp_result_to_physical(&b, &err));
    CHECK(b.in_physical);
    CHECK(gp_result_to_physical(&b, &err) == GP_ERR_INVALID); /* twice */
    double L = 50e-6 * 1e6, V = s.velocity, T = s.time;
    CHECK_REL(b.display.x_lo, -1.8 * L, 1e-15);
    CHECK_REL(b.period, a.period * T, 1e-15);
    double worst = 0;
    for (int i = 0; i < a.n_frames; i++) {
        const gp_frame *fa = &a.frames[i], *fb = &b.frames[i];
        size_t nj = (size_t)a.display.nx * a.display.nv;
        double ma = 0, mb = 0, xa = 0, xb = 0, va = 0, vb = 0;
        for (size_t k = 0; k < nj; k++) {
            ma += fa->joint[k] * area(&a.display);
            mb += fb->joint[k] * area(&b.display);
        }
        for (int k = 0; k < a.display.nx; k++) {
            xa += fa->marginal_x[k] * (a.display.x_hi - a.display.x_lo) / a.display.nx;
            xb += fb->marginal_x[k] * (b.display.x_hi - b.display.x_lo) / b.display.nx;
        }
        for (int k = 0; k < a.display.nv; k++) {
            va += fa->marginal_v[k] * (a.display.v_hi - a.display.v_lo) / a.display.nv;
            vb += fb->marginal_v[k] * (b.display.v_hi - b.display.v_lo) / b.display.nv;
        }
        CHECK(ma > 0.98 && ma < 1.0 + 1e-9); /* the Gaussians fit the box */
        worst = fmax(worst, fmax(fabs(mb - ma) / ma, fmax(fabs(xb - xa) / xa,
                                                           fabs(vb - va) / va)));
        double ia = 0, ib = 0; /* impact-speed densities: bins over [0, v_max) */
        for (int k = 0; k < GP_IMPACT_BINS; k++) {
            ia += fa->impact_speed[k] * 1.8 / GP_IMPACT_BINS;
            ib += fb->impact_speed[k] * (1.8 * V) / GP_IMPACT_BINS;
        }
        worst = fmax(worst, fabs(ib - ia) / ia);
        CHECK_REL(fb->t, fa->t * T, 1e-15);
        CHECK_REL(fb->mean[0], fa->mean[0] * L, 1e-15);
        CHECK_REL(fb->cov[0], fa->cov[0] * L * L, 1e-15);
        CHECK_REL(fb->cov[1], fa->cov[1] * L * V, 1e-15);
        CHECK(fb->mass == fa->mass && fb->region[0] == fa->region[0]);
        CHECK(fb->reliability.region[0] == fa->reliability.region[0]);
        CHECK_REL(fb->reliability.rate_back_impact, fa->reliability.rate_back_impact / T,
                  1e-15);
        CHECK_REL(fb->reliability.mean_back_speed, fa->reliability.mean_back_speed * V, 1e-15);
        CHECK_REL(fb->joint_se[7], fa->joint_se[7] / (L * V), 1e-15);
    }
    /* the first-passage density: the same probability per time interval */
    for (int k = 1; k < a.n_survival; k++) {
        double pa = a.first_passage[k] * (a.survival_t[k] - a.survival_t[k - 1]);
        double pb = b.first_passage[k] * (b.survival_t[k] - b.survival_t[k - 1]);
        worst = fmax(worst, fabs(pb - pa) / pa);
        CHECK(b.survival[k] == a.survival[k]);
    }
    CHECK_REL(b.absorb.level, -L, 1e-15);
    CHECK(worst <= 1e-12);
    printf("  densities in physical units: largest relative change of a probability %.3g\n",
           worst);
    /* a converted result is not written */
    char path[64];
    snprintf(path, sizeof path, "test_units_%ld.h5", (long)getpid());
    CHECK(gp_result_write_h5(&b, path, &err) == GP_ERR_INVALID);
    gp_result_free(&a);
    gp_result_free(&b);
}

/* The scales survive the file; a file without them reads with has_physical 0. */
static void test_h5(void) {
    gp_gear_pair g = c3a_pair();
    gp_model m;
    memset(&m, 0, sizeof m);
    gp_physical_scales s;
    CHECK_OK(gp_physical_piecewise(&g, &m, &s, NULL));
    gp_result a, b;
    synthetic(&a);
    gp_error err;
    char path[64];
    snprintf(path, sizeof path, "test_units_%ld.h5", (long)getpid());
    CHECK_OK(gp_result_write_h5(&a, path, &err));
    CHECK_OK(gp_result_read_h5(path, &b, &err));
    CHECK(b.has_physical == 0);
    gp_result_free(&b);
    a.has_physical = 1;
    a.physical = s;
    CHECK_OK(gp_result_write_h5(&a, path, &err));
    CHECK_OK(gp_result_read_h5(path, &b, &err));
    CHECK(b.has_physical == 1 && !b.in_physical);
    CHECK(memcmp(&b.physical, &s, sizeof s) == 0);
    gp_result_free(&b);
    remove(path);
    gp_result_free(&a);
}

int main(void) {
    test_names();
    test_c3a_scales();
    test_round_trip();
    test_model_round_trip();
    test_result_to_physical();
    test_h5();
    return gp_test_finish("test_units");
}
