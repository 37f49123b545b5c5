/* A scheme is one file plus one line of the registry's list: this test is built with the
 * toy scheme (toy_scheme.c, the identity step) compiled into the registry through
 * -DGP_SCHEME_LIST="toy/scheme_list.h" (the standard list and one line), and nothing
 * else of the tree changed. It checks that the toy is then a scheme like the others:
 *  - the registry lists it after the standard schemes, and finds it by name;
 *  - the case reader takes pi.scheme = toy (and names it among the known schemes when a
 *    case names an unknown one), and gp_case_pi_setup hands it to the engine;
 *  - gp_pi_estimate uses its estimate (one entry per row);
 *  - gp_pi_create / gp_pi_step / gp_pi_run run it: the identity keeps the initial density
 *    bit for bit, in every frame and in the mass history (and the run control's interrupt
 *    flag stops it);
 *  - the driver refuses a first impact on a wall with it (its table says it does not
 *    absorb there), naming the schemes that do. */
#include <stdio.h>
#include <string.h>

#include "gearpi/case.h"
#include "gearpi/case_file.h"
#include "gearpi/pi.h"
#include "testutil.h"

static void test_registry(void) {
    int n = gp_pi_scheme_count();
    CHECK(n >= 2);
    const gp_pi_scheme_info *toy = gp_pi_scheme_find("toy");
    CHECK(toy != NULL);
    CHECK(gp_pi_scheme_at(n - 1) == toy);
    CHECK(gp_pi_scheme_find("TOY") == toy);
    CHECK(gp_pi_scheme_at(0) != toy); /* the default scheme stays the standard list's */
    char names[256];
    gp_pi_scheme_names(names, sizeof names, " ");
    CHECK(strstr(names, " toy") != NULL);
}

static int load(const char *scheme, gp_case *c, gp_error *err) {
    char path[1024], set[64];
    snprintf(path, sizeof path, "%s/examples/c4.ini", GP_SOURCE_DIR);
    snprintf(set, sizeof set, "pi.scheme=%s", scheme);
    const char *sets[] = {set};
    return gp_case_load(path, 1, sets, c, err);
}

static void test_case_and_run(void) {
    gp_case c;
    gp_error err;
    gp_error_clear(&err);
    CHECK(load("nope", &c, &err) != GP_OK);
    CHECK(strstr(err.message, "toy") != NULL);
    gp_status st = load("toy", &c, &err);
    CHECK(st == GP_OK);
    if (st != GP_OK) {
        fprintf(stderr, "  %s\n", err.message);
        return;
    }
    CHECK(strcmp(c.pi.scheme, "toy") == 0);
    gp_pi_problem pb;
    gp_pi_opts o;
    gp_case_pi_setup(&c, &pb, &o);
    gp_case_free(&c);
    CHECK(strcmp(o.scheme, "toy") == 0);

    double times[3] = {0.0, 2 * o.dt, 5 * o.dt};
    gp_pi_outputs out = {0.0, times[2], 3, times, 8, 8, {NULL, NULL}};
    gp_pi_resources res;
    CHECK(gp_pi_estimate(&pb, &o, &out, &res, &err) == GP_OK);
    CHECK(res.points == (long)pb.cells_x * pb.cells_v);
    CHECK(res.nnz_phase == (double)res.points);
    CHECK(res.steps == 5);

    gp_pi *pi = NULL;
    st = gp_pi_create(&pi, &pb, &o, 0.0, &err);
    CHECK(st == GP_OK);
    if (st != GP_OK)
        return;
    int n = gp_pi_n_points(pi);
    CHECK(n == pb.cells_x * pb.cells_v);
    double first = gp_pi_density(pi)[n / 2];
    CHECK(first > 0.0);
    for (int s = 0; s < 3; s++)
        CHECK(gp_pi_step(pi, &err) == GP_OK);
    CHECK(gp_pi_steps(pi) == 3);
    CHECK(gp_pi_density(pi)[n / 2] == first);
    gp_pi_free(pi);

    gp_result r;
    st = gp_pi_run(&pb, &o, &out, NULL, &r, NULL, &err);
    CHECK(st == GP_OK);
    if (st != GP_OK) {
        fprintf(stderr, "  %s\n", err.message);
        return;
    }
    CHECK(strcmp(r.scheme, "toy") == 0);
    CHECK(r.n_frames == 3 && r.n_native == n && r.n_history == 6);
    for (int f = 1; f < r.n_frames; f++) {
        CHECK(memcmp(r.frames[f].native, r.frames[0].native, (size_t)n * sizeof(double)) == 0);
        CHECK(r.frames[f].mass == r.frames[0].mass);
    }
    for (int i = 1; i < r.n_history; i++)
        CHECK(r.history_mass[i] == r.history_mass[0]);
    gp_result_free(&r);

    /* the run control's interrupt flag stops the run after the step that saw it */
    volatile sig_atomic_t flag = 1;
    gp_run_control rc = {{NULL, NULL}, &flag, NULL, NULL, 0, NULL};
    CHECK(gp_pi_run(&pb, &o, &out, &rc, &r, NULL, &err) == GP_ERR_INTERRUPTED);
    CHECK(strstr(err.message, "step 1 of 5") != NULL && r.n_frames == 0);

    /* c4 is the rattle model: a first impact on the wall x = -1 is not the toy's */
    o.absorb = (gp_absorb){1, 1, -1.0};
    CHECK(gp_pi_run(&pb, &o, &out, NULL, &r, NULL, &err) == GP_ERR_INVALID);
    CHECK(strstr(err.message, "not by 'toy'") != NULL);
    CHECK(strstr(err.message, "spline and degenerate") != NULL);
}

int main(void) {
    test_registry();
    test_case_and_run();
    return gp_test_finish("test_toy_scheme");
}
