/* Tests of the conversion from gear data to dimensionless parameters (MODELS.md §5,
 * physical.h) on examples worked by hand, with numbers chosen so the arithmetic is exact
 * enough to follow; and the checks of bad data. */
#include <math.h>
#include <string.h>

#include "gearpi/physical.h"
#include "testutil.h"

static void test_smooth(void) {
    /* Gear pair, chapter 2, by hand:
     *   J1 = 1, J2 = 4 kg m^2, r1 = 1, r2 = 2 m:
     *     J1 r2^2 + J2 r1^2 = 1*4 + 4*1 = 8;  m = J1 J2 / 8 = 4/8 = 0.5 kg
     *   T1 = 1, T2 = 2 N m:  F = (J2 T1 r1 + J1 T2 r2) / 8 = (4*1*1 + 1*2*2) / 8 = 1 N
     *   k0 = 2 N/m:  w0 = sqrt(k0/m) = sqrt(4) = 2 rad/s, time unit 1/w0 = 0.5 s
     *   c = 0.2 N s/m:  zeta = c / (2 sqrt(m k0)) = 0.2 / (2 sqrt(1)) = 0.1
     *   b = 0.5 m:  f0 = F / (b w0^2 m) = 1 / (0.5 * 4 * 0.5) = 1
     *   wm = 3 rad/s:  omega = wm / w0 = 1.5
     *   F1 = 0.25 N:  f1 = F1 / (b w0^2 m) = 0.25
     * (Swapping J1 and J2 would give 17 in place of 8: the test tells them apart.) */
    gp_gear_pair g = {.J1 = 1, .J2 = 4, .r1 = 1, .r2 = 2, .k0 = 2, .c = 0.2, .b = 0.5,
                      .T1 = 1, .T2 = 2, .wm = 3, .F1 = 0.25};
    gp_model m;
    memset(&m, 0, sizeof m);
    m.type = GP_MODEL_SMOOTH;
    m.eps = 0.065;
    gp_physical_scales s;
    CHECK(gp_physical_smooth(&g, &m, &s, NULL) == GP_OK);
    CHECK_CLOSE(s.mass, 0.5, 1e-15);
    CHECK_CLOSE(s.force, 1.0, 1e-15);
    CHECK_CLOSE(s.w0, 2.0, 1e-15);
    CHECK_CLOSE(s.time, 0.5, 1e-15);
    CHECK(s.length == 0.5);
    CHECK_CLOSE(m.zeta, 0.1, 1e-15);
    CHECK_CLOSE(m.f0, 1.0, 1e-15);
    CHECK_CLOSE(m.f1, 0.25, 1e-15);
    CHECK_CLOSE(m.omega, 1.5, 1e-15);
    CHECK(m.eps == 0.065 && m.type == GP_MODEL_SMOOTH); /* untouched */
}

static void test_piecewise(void) {
    /* Gear pair, chapter 3 (square-wave stiffness), by hand, the same pair with
     *   k1 = 3, k2 = 1 N/m, duty 0.5:  k_m = 0.5*3 + 0.5*1 = 2 N/m
     *   kappa1 = 3/2 = 1.5, kappa2 = 1/2 = 0.5
     *   w0 = sqrt(k_m / m) = 2;  alpha = c / sqrt(m k_m) = 0.2 / 1 = 0.2
     *   (MODELS.md §5: c_bar = c (r1^2/J1 + r2^2/J2) = 0.2 (1 + 1) = 0.4 and the stiffness per
     *    unit mass k_m (1 + 1) = 4, so c_bar / sqrt(4) = 0.2 too)
     *   f0 = 1, omega = 1.5, f1 = 0.25 as above.
     * And with duty 0.25: k_m = 0.25*3 + 0.75*1 = 1.5, kappa1 = 2, kappa2 = 2/3,
     *   w0 = sqrt(3), alpha = 0.2 / sqrt(0.75), f0 = 1 / (0.5 * 3 * 0.5) = 4/3. */
    gp_gear_pair g = {.J1 = 1, .J2 = 4, .r1 = 1, .r2 = 2, .k1 = 3, .k2 = 1, .duty = 0.5,
                      .c = 0.2, .b = 0.5, .T1 = 1, .T2 = 2, .wm = 3, .F1 = 0.25};
    gp_model m;
    memset(&m, 0, sizeof m);
    gp_physical_scales s;
    CHECK(gp_physical_piecewise(&g, &m, &s, NULL) == GP_OK);
    CHECK_CLOSE(m.kappa1, 1.5, 1e-15);
    CHECK_CLOSE(m.kappa2, 0.5, 1e-15);
    CHECK(m.duty == 0.5);
    CHECK_CLOSE(s.w0, 2.0, 1e-15);
    CHECK_CLOSE(m.alpha, 0.2, 1e-15);
    CHECK_CLOSE(m.f0, 1.0, 1e-15);
    CHECK_CLOSE(m.f1, 0.25, 1e-15);
    CHECK_CLOSE(m.omega, 1.5, 1e-15);
    g.duty = 0.25;
    CHECK(gp_physical_piecewise(&g, &m, &s, NULL) == GP_OK);
    CHECK_CLOSE(m.kappa1, 2.0, 1e-15);
    CHECK_CLOSE(m.kappa2, 2.0 / 3.0, 1e-15);
    CHECK_CLOSE(m.duty * m.kappa1 + (1 - m.duty) * m.kappa2, 1.0, 1e-15);
    CHECK_CLOSE(s.w0, sqrt(3.0), 1e-15);
    CHECK_CLOSE(m.alpha, 0.2 / sqrt(0.75), 1e-15);
    CHECK_CLOSE(m.f0, 4.0 / 3.0, 1e-15);
    CHECK_CLOSE(m.omega, 3 / sqrt(3.0), 1e-15);
}

static void test_rattle(void) {
    /* Rattling gear, chapter 4, by hand:
     *   I1 = 2 kg m^2, d1 = 0.4 N m s, w = 2 rad/s:  alpha = d1 / (I1 w) = 0.4 / 4 = 0.1
     *   T1 = 1 N m, r1 = 0.5 m, b = 0.25 m:  f0 = T1 r1 / (I1 b w^2) = 0.5 / (2*0.25*4) = 0.25
     *   a = 0.1 m:  f1 = a / b = 0.4;  omega = 1, time unit 1/w = 0.5 s */
    gp_rattle_gear g = {.I1 = 2, .d1 = 0.4, .T1 = 1, .r1 = 0.5, .b = 0.25, .a = 0.1, .w = 2};
    gp_model m;
    memset(&m, 0, sizeof m);
    m.type = GP_MODEL_RATTLE;
    m.restitution = 0.9;
    gp_physical_scales s;
    CHECK(gp_physical_rattle(&g, &m, &s, NULL) == GP_OK);
    CHECK_CLOSE(m.alpha, 0.1, 1e-15);
    CHECK_CLOSE(m.f0, 0.25, 1e-15);
    CHECK_CLOSE(m.f1, 0.4, 1e-15);
    CHECK(m.omega == 1 && m.restitution == 0.9);
    CHECK_CLOSE(s.time, 0.5, 1e-15);
    CHECK(s.length == 0.25);
}

static void test_bad_data(void) {
    gp_gear_pair g = {.J1 = 1, .J2 = 4, .r1 = 1, .r2 = 2, .k0 = 2, .c = 0.2, .b = 0.5,
                      .T1 = 1, .T2 = 2, .wm = 3, .F1 = 0.25, .k1 = 3, .k2 = 1, .duty = 0.5};
    gp_model m;
    gp_error err;
    struct { double *field; double value; const char *name; } bad[] = {
        {&g.J1, 0, "J1"},     {&g.J2, -1, "J2"},  {&g.r1, 0, "r1"},   {&g.c, 0, "c"},
        {&g.c, -0.1, "c"},    {&g.b, 0, "b"},     {&g.wm, 0, "wm"},   {&g.T1, NAN, "T1"},
        {&g.F1, INFINITY, "F1"}, {&g.k0, 0, "k0"}};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        double keep = *bad[i].field;
        *bad[i].field = bad[i].value;
        gp_error_clear(&err);
        CHECK(gp_physical_smooth(&g, &m, NULL, &err) == GP_ERR_INVALID);
        CHECK(strncmp(err.message, bad[i].name, strlen(bad[i].name)) == 0);
        *bad[i].field = keep;
    }
    CHECK(gp_physical_smooth(&g, &m, NULL, &err) == GP_OK);
    g.duty = 1;
    CHECK(gp_physical_piecewise(&g, &m, NULL, &err) == GP_ERR_INVALID);
    g.duty = 0;
    CHECK(gp_physical_piecewise(&g, &m, NULL, &err) == GP_ERR_INVALID);
    g.duty = 0.5;
    g.k2 = 0;
    CHECK(gp_physical_piecewise(&g, &m, NULL, &err) == GP_ERR_INVALID);
    gp_rattle_gear r = {.I1 = 2, .d1 = 0, .T1 = 1, .r1 = 0.5, .b = 0.25, .a = 0.1, .w = 2};
    CHECK(gp_physical_rattle(&r, &m, NULL, &err) == GP_ERR_INVALID);
    r.d1 = 0.4;
    r.w = -2;
    CHECK(gp_physical_rattle(&r, &m, NULL, &err) == GP_ERR_INVALID);
}

int main(void) {
    test_smooth();
    test_piecewise();
    test_rattle();
    test_bad_data();
    return gp_test_finish("test_physical");
}
