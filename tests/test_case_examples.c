/* Every case file in examples/ loads and validates, and the reference cases carry the numbers
 * MODELS.md §2 gives for them (model, noise convention, box, step, scheme). */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gearpi/case_file.h"
#include "testutil.h"

#define TWO_PI 6.283185307179586476925286766559

static int load(const char *name, gp_case *c) {
    char path[1024];
    snprintf(path, sizeof path, "%s/examples/%s", GP_SOURCE_DIR, name);
    gp_error err;
    gp_error_clear(&err);
    gp_status st = gp_case_load(path, 0, NULL, c, &err);
    if (st != GP_OK)
        fprintf(stderr, "  %s: %s\n", name, err.message);
    return st == GP_OK;
}

static void check_c3(const char *name, double omega, int s0, double r, double end_periods) {
    gp_case c;
    CHECK(load(name, &c));
    double T = TWO_PI / omega;
    CHECK(c.model.type == GP_MODEL_PIECEWISE);
    CHECK(c.model.alpha == 0.1 && c.model.f0 == 0.4 && c.model.f1 == 0.1);
    CHECK(c.model.kappa1 == 1.2 && c.model.kappa2 == 0.8 && c.model.duty == 0.5);
    CHECK(c.model.omega == omega);
    CHECK(c.noise.given == (s0 ? GP_NOISE_GIVEN_S0 : GP_NOISE_GIVEN_D));
    CHECK(c.noise.given_value == r);
    CHECK_CLOSE(c.noise.D, s0 ? TWO_PI * r : r, 1e-18);
    CHECK(c.initial.mean_x == 1.1 && c.initial.mean_v == 0);
    CHECK(c.initial.var_x == 0.04 && c.initial.var_v == 0.04);
    CHECK(c.grid.x.lo == -1.8 && c.grid.x.hi == 3.2 && c.grid.x.cells == 50);
    CHECK(c.grid.v.lo == -1.8 && c.grid.v.hi == 1.8 && c.grid.v.cells == 36);
    CHECK(c.grid.points == 2);
    CHECK_CLOSE(c.time.dt, T / 12, 1e-15);
    CHECK_CLOSE(c.time.end, end_periods * T, 1e-12);
    CHECK_CLOSE(c.time.output[c.time.n_output - 1], end_periods * T, 1e-12);
    CHECK(strcmp(c.pi.scheme, "closed-form") == 0);
    gp_case_free(&c);
}

static void check_c4(const char *name, double s) {
    gp_case c;
    CHECK(load(name, &c));
    CHECK(c.model.type == GP_MODEL_RATTLE);
    CHECK(c.model.alpha == 0.05 && c.model.f0 == 0.1 && c.model.f1 == 0.3);
    CHECK(c.model.restitution == s);
    CHECK(c.noise.given == GP_NOISE_GIVEN_D && c.noise.D == 0.005);
    CHECK(c.initial.mean_x == 0 && c.initial.mean_v == 0.5);
    CHECK(c.grid.x.lo == -1 && c.grid.x.hi == 1);
    CHECK(c.grid.v.lo == -1.5 && c.grid.v.hi == 1.5);
    CHECK_CLOSE(c.time.dt, TWO_PI / 100, 1e-15);
    /* MODELS.md §2.3's output times: 188.496 (30T) and 246.615 .. 251.327 (39.25T .. 40T) */
    const double want[] = {188.496, 246.615, 248.186, 249.757, 251.327};
    for (int k = 0; k < 5; k++) {
        int found = 0;
        for (int i = 0; i < c.time.n_output; i++)
            found |= fabs(c.time.output[i] - want[k]) < 5e-4;
        CHECK(found);
    }
    CHECK(strcmp(c.pi.scheme, "degenerate") == 0);
    gp_case_free(&c);
}

int main(void) {
    /* every example loads */
    char dir[1024];
    snprintf(dir, sizeof dir, "%s/examples", GP_SOURCE_DIR);
    DIR *d = opendir(dir);
    CHECK(d != NULL);
    int n = 0;
    struct dirent *e;
    while (d && (e = readdir(d))) {
        size_t len = strlen(e->d_name);
        if (len < 5 || strcmp(e->d_name + len - 4, ".ini"))
            continue;
        gp_case c;
        CHECK(load(e->d_name, &c));
        CHECK(c.text != NULL);
        gp_case_free(&c);
        n++;
    }
    if (d)
        closedir(d);
    printf("%d example cases load\n", n);
    CHECK(n >= 9);

    /* C2 (MODELS.md §2.1) */
    gp_case c;
    CHECK(load("c2.ini", &c));
    double T = TWO_PI / 1.1;
    CHECK(c.model.type == GP_MODEL_SMOOTH);
    CHECK(c.model.zeta == 0.05 && c.model.eps == 0.065 && c.model.omega == 1.1);
    CHECK(c.model.f0 == 0.15 && c.model.f1 == 0.1);
    CHECK(c.model.a0 == 0.9076 && c.model.a1 == 1.096 && c.model.a3 == -0.2035);
    CHECK(c.noise.given == GP_NOISE_GIVEN_D); /* D = r^2 with r = 0.06 */
    CHECK_CLOSE(c.noise.D, 0.0036, 1e-18);
    CHECK(c.initial.mean_x == -0.9 && c.initial.var_x == 0.02 && c.initial.var_v == 0.02);
    CHECK(c.grid.x.lo == -1.8 && c.grid.x.hi == 0.29 && c.grid.x.cells == 32);
    CHECK(c.grid.v.lo == -1.2 && c.grid.v.hi == 1.4 && c.grid.v.cells == 35);
    CHECK(c.grid.x.cells * c.grid.points == 64 && c.grid.v.cells * c.grid.points == 70);
    CHECK_CLOSE(c.time.dt, T / 4, 1e-15);
    CHECK(strcmp(c.pi.scheme, "closure") == 0);
    const double want[] = {0, 5, 15, 25, 25.25, 25.5, 25.75, 26};
    CHECK(c.time.n_output == 8);
    for (int i = 0; i < 8 && i < c.time.n_output; i++)
        CHECK_CLOSE(c.time.output[i], want[i] * T, 1e-12);
    gp_case_free(&c);

    /* C3 (MODELS.md §2.2) */
    check_c3("c3a.ini", 0.85, 1, 0.0009, 40);
    check_c3("c3b.ini", 0.75, 1, 0.0004, 30);
    check_c3("c3a-D.ini", 0.85, 0, 0.0009, 40);
    check_c3("c3b-D.ini", 0.75, 0, 0.0004, 30);
    check_c3("c3-basin.ini", 0.75, 1, 0.0004, 40);
    CHECK(load("c3-basin.ini", &c));
    CHECK(c.basin.nx == 100 && c.basin.nv == 72);
    gp_case_free(&c);

    /* C4 (MODELS.md §2.3) */
    check_c4("c4.ini", 0.9);
    check_c4("c4-s08.ini", 0.8);

    /* the gear-data version of C3a converts to C3a's numbers within the data's rounding */
    CHECK(load("c3a-physical.ini", &c));
    CHECK_CLOSE(c.model.alpha, 0.1, 1e-7);
    CHECK_CLOSE(c.model.f0, 0.4, 1e-12);
    CHECK_CLOSE(c.model.f1, 0.1, 1e-12);
    CHECK_CLOSE(c.model.kappa1, 1.2, 1e-12);
    CHECK_CLOSE(c.model.kappa2, 0.8, 1e-12);
    CHECK_CLOSE(c.model.omega, 0.85, 1e-6);
    CHECK_CLOSE(c.noise.D, TWO_PI * 0.0009, 1e-18);
    gp_case_free(&c);
    return gp_test_finish("test_case_examples");
}
