/* moments: a client of the installed gearpi library. It loads a case file, runs its path
 * integration through the public API and prints the moments of the density at each of the
 * case's output times, as CSV in the columns of `gearpi export RESULT --what moments`.
 *
 * usage: moments CASE.ini [section.key=value ...]   (the overrides of gearpi's --set)
 * build: cc moments.c -o moments $(pkg-config --cflags --libs gearpi)
 * Exit status 0 on success, 1 on an error (the library's message on stderr), 2 on bad usage. */
#include <stdio.h>

#include "gearpi/gearpi.h"

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: moments CASE.ini [section.key=value ...]\n");
        return 2;
    }
    gp_error err = {0};
    gp_case c;
    /* the case: model, noise, initial density, grid and times, validated */
    if (gp_case_load(argv[1], argc - 2, (const char *const *)argv + 2, &c, &err) != GP_OK) {
        fprintf(stderr, "moments: %s\n", err.message);
        return 1;
    }

    /* the engine's inputs and the run's outputs, from the case */
    gp_pi_problem pb;
    gp_pi_opts o;
    gp_case_pi_setup(&c, &pb, &o);
    gp_pi_outputs out = {0};
    out.t0 = c.time.start;
    out.t_end = c.time.end;
    out.n_times = c.time.n_output;
    out.times = c.time.output;
    out.display_nx = c.display.nx;
    out.display_nv = c.display.nv;

    gp_result r;
    gp_status st = gp_pi_run(&pb, &o, &out, NULL, &r, NULL, &err);
    if (st != GP_OK) {
        fprintf(stderr, "moments: %s: %s\n", c.path, err.message);
        gp_case_free(&c);
        return 1;
    }

    /* one row per output time: t, mass in the box, mean (x, v), covariance (x, v) */
    printf("t,mass,mean_x,mean_v,var_x,cov_xv,var_v\n");
    for (int i = 0; i < r.n_frames; i++) {
        const gp_frame *f = &r.frames[i];
        printf("%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", f->t, f->mass, f->mean[0],
               f->mean[1], f->cov[0], f->cov[1], f->cov[2]);
    }
    gp_result_free(&r);
    gp_case_free(&c);
    return 0;
}
