/* A model as a plug-in (test_model_plugin): the registry built with the standard list plus
 * the toy linear oscillator of toy_model.c (tests/toy/toy_models.def). The toy's case is read
 * with the keys its entry carries, checked by its own validation, written back in
 * canonical form, and its deterministic flow (gp_model_flow through the entry) matches the
 * closed form of the damped linear oscillator, free and forced. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gearpi/case_file.h"
#include "gearpi/model.h"
#include "testutil.h"

static const char *toy_case = "[model]\n"
                              "type = toy\n"
                              "zeta = 0.1\n"
                              "omega = 0.8\n"
                              "f0 = 0.25\n"
                              "f1 = 0.5\n"
                              "[noise]\n"
                              "D = 0.01\n"
                              "[initial]\n"
                              "mean = 1, 0\n"
                              "var = 0.01, 0.01\n"
                              "[grid]\n"
                              "x = -3, 3, 30\n"
                              "v = -3, 3, 30\n"
                              "[time]\n"
                              "dt = T/20\n"
                              "end = 4T\n"
                              "output = T, 4T\n";

static int toy_type = -1;

static void registry(void) {
    CHECK(gp_model_count() == 6);
    CHECK(!strcmp(gp_model_info_at(GP_MODEL_SMOOTH)->name, "smooth"));
    CHECK(!strcmp(gp_model_info_at(GP_MODEL_PIECEWISE)->name, "piecewise"));
    CHECK(!strcmp(gp_model_info_at(GP_MODEL_RATTLE)->name, "rattle"));
    const gp_model_info *toy = gp_model_info_find("toy", &toy_type);
    CHECK(toy != NULL && toy_type == 5);
    CHECK(gp_model_info_at(6) == NULL && gp_model_info_find("quadratic", NULL) == NULL);
    gp_model_type t;
    CHECK(gp_model_type_parse("toy", &t) == 0 && (int)t == toy_type);
    CHECK(!strcmp(gp_model_type_name(t), "toy"));
}

static gp_status parse(int n_set, const char *const *set, gp_case *c, gp_error *err) {
    gp_error_clear(err);
    return gp_case_parse(toy_case, "toy.ini", n_set, set, c, err);
}

static void case_of_the_toy(void) {
    gp_case c, d;
    gp_error err;
    gp_status st = parse(0, NULL, &c, &err);
    CHECK(st == GP_OK);
    if (st != GP_OK) {
        fprintf(stderr, "%s\n", err.message);
        return;
    }
    CHECK((int)c.model.type == toy_type);
    CHECK(c.model.zeta == 0.1 && c.model.omega == 0.8 && c.model.f0 == 0.25 && c.model.f1 == 0.5);
    const double T = 6.283185307179586476925286766559 / 0.8;
    CHECK(gp_model_period(&c.model) == T);
    CHECK(c.time.dt == T / 20 && c.time.end == 4 * T);
    CHECK(strstr(c.text, "\n[model]\nf0 = 0.25\nf1 = 0.5\nomega = 0.8\ntype = toy\nzeta = 0.1\n"));
    /* the canonical text reads back as the same case */
    gp_error_clear(&err);
    st = gp_case_parse(c.text, "toy-canonical.ini", 0, NULL, &d, &err);
    CHECK(st == GP_OK);
    if (st != GP_OK)
        fprintf(stderr, "%s\n", err.message);
    if (st == GP_OK) {
        CHECK(!strcmp(c.text + strcspn(c.text, "["), d.text + strcspn(d.text, "[")));
        CHECK(memcmp(&c.model, &d.model, sizeof c.model) == 0);
        gp_case_free(&d);
    }
    gp_case_free(&c);
    /* a key of another model, a missing key, the toy's own validation */
    const char *eps[] = {"model.eps=0.1"};
    CHECK(parse(1, eps, &c, &err) == GP_ERR_CASE);
    CHECK(strstr(err.message, "model.eps: does not apply to model type toy") != NULL);
    const char *no_zeta[] = {"model.zeta="};
    CHECK(parse(1, no_zeta, &c, &err) == GP_ERR_CASE);
    CHECK(strstr(err.message, "model.zeta: missing (required for model type toy)") != NULL);
    const char *neg[] = {"model.zeta=-0.1"};
    CHECK(parse(1, neg, &c, &err) == GP_ERR_CASE);
    CHECK(strstr(err.message, "--set 'model.zeta=-0.1': model.zeta: damping must be positive") !=
          NULL);
    const char *unknown[] = {"model.type=quadratic"};
    CHECK(parse(1, unknown, &c, &err) == GP_ERR_CASE);
    CHECK(strstr(err.message, "known: smooth, piecewise, rattle, linear, two-stage, toy") != NULL);
}

/* The flow through the entry against the closed form. */
static void flow(void) {
    gp_model m = {0};
    m.type = (gp_model_type)toy_type;
    m.zeta = 0.1, m.omega = 0.8, m.f0 = 0.25, m.f1 = 0.0;
    CHECK(gp_model_validate(&m, NULL) == GP_OK);
    CHECK(gp_model_stiffness(&m, 1.0) == 0.0);
    double sw[4];
    CHECK(gp_model_switch_times(&m, 0.0, 100.0, sw, 4) == 0);
    CHECK(gp_model_accel(&m, 0.0, 1.0, 0.5) == 0.25 - 0.1 - 1.0);
    /* free decay around the static deflection f0 */
    gp_state s = {1.0, 0.5, GP_FREE};
    gp_error err;
    gp_error_clear(&err);
    CHECK(gp_model_flow(&m, NULL, 0.0, 7.5, &s, NULL, &err) == GP_OK);
    const double wd = sqrt(1.0 - 0.01), A = 1.0 - 0.25, B = (0.5 + 0.1 * A) / wd;
    const double e = exp(-0.1 * 7.5);
    const double x = 0.25 + e * (A * cos(wd * 7.5) + B * sin(wd * 7.5));
    const double v = e * ((-0.1 * A + wd * B) * cos(wd * 7.5) + (-0.1 * B - wd * A) * sin(wd * 7.5));
    CHECK_CLOSE(s.x, x, 1e-8);
    CHECK_CLOSE(s.v, v, 1e-8);
    /* forced: after 300 time units (homogeneous part below e^-30) the harmonic response */
    m.f1 = 0.5;
    gp_state f = {1.0, 0.0, GP_FREE};
    CHECK(gp_model_flow(&m, NULL, 0.0, 300.0, &f, NULL, &err) == GP_OK);
    const double w = 0.8, X = 0.5 / sqrt((1 - w * w) * (1 - w * w) + 4 * 0.01 * w * w);
    const double phi = atan2(2 * 0.1 * w, 1 - w * w);
    CHECK_CLOSE(f.x, 0.25 + X * cos(w * 300.0 - phi), 1e-7);
    CHECK_CLOSE(f.v, -X * w * sin(w * 300.0 - phi), 1e-7);
}

int main(void) {
    registry();
    case_of_the_toy();
    flow();
    return gp_test_finish("test_model_plugin");
}
