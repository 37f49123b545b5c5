/* gearpi export: print one table of a result file (HDF5) as CSV on stdout.
 * A client of h5.h (reading), csv.h (the tables) and case.h (times in periods). */
#include <getopt.h>
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"
#include "cli/commands.h"
#include "cli/nd_commands.h"
#include "gearpi/case.h"
#include "gearpi/csv.h"
#include "gearpi/h5.h"
#include "gearpi/result.h"

#define CMD "export"
/* An output time matches --time if it lies within this many periods. */
#define TIME_TOL_PERIODS 1e-6

static void usage(FILE *out) {
    fprintf(out,
            "usage: gearpi export RESULT.h5 --what TABLE [--time TIME] [--se]\n"
            "                     [--units dimensionless|physical]\n"
            "\n"
            "Print one table of a result (written by gearpi pi or gearpi mc) as CSV on\n"
            "stdout: a header line, then one row per bin, point or output time, numbers\n"
            "with 17 significant digits.\n"
            "\n"
            "tables (--what):\n"
            "  joint        x,v,p       density on the display grid (bin centres, x fastest)\n"
            "  marginal-x   x,p         marginal density of the displacement\n"
            "  marginal-v   v,p         marginal density of the velocity\n"
            "  moments      t,mass,mean_x,mean_v,var_x,cov_xv,var_v\n"
            "  regions      t,back_contact,separated,drive_contact   (x < -1, |x| < 1, x > 1)\n"
            "  native       x,v,w,p     density on the native points with their weights (PI)\n"
            "  reliability  t,back_contact,separated,drive_contact,rate_separation,\n"
            "               rate_recontact,rate_back_impact,mean_back_speed,rate_wall_lo,\n"
            "               rate_wall_hi,mean_wall_speed_lo,mean_wall_speed_hi   (per output time)\n"
            "  reliability-period  t0,t1 and the same, averaged over the last period of the run\n"
            "  impact-speed speed,p_back,p_high   impact-speed densities at x = -1 and x = +1\n"
            "  survival     t,survival,first_passage   (a run with reliability.absorb)\n"
            "  steady       periods,residual,lambda1,depth,fell_back,lambda2_re,lambda2_im,\n"
            "               gap,period2   what the steady-state solve found (gearpi pi\n"
            "               --steady): periods of the one-period operator applied, the\n"
            "               residual ||P p - lambda_1 p||_1 / ||p||_1, the differences the\n"
            "               Anderson acceleration kept (0: none), 1 if it fell back to\n"
            "               stepping; one row\n"
            "\n"
            "options:\n"
            "  -w, --what TABLE   the table to print (required)\n"
            "  -t, --time TIME    output time: a number or a multiple of the period (40T,\n"
            "                     39.25T, 3T/4); the closest output time within 1e-6 T is\n"
            "                     used. moments and regions print every output time without\n"
            "                     it; the densities need it unless there is only one.\n"
            "      --se           add the Monte Carlo standard errors (p_se, mass_se, ...)\n"
            "  -u, --units U      dimensionless (the default: the numbers of the model) or\n"
            "                     physical, for a case with [physical] (docs/UNITS.md): the\n"
            "                     displacement (dynamic transmission error) in um, velocities\n"
            "                     in m/s, times in s, rates per second, densities per unit of\n"
            "                     their variables (joint p in 1/(um m/s): they still integrate\n"
            "                     to the probability); joint, marginal-x and native gain the\n"
            "                     dynamic mesh force F_N = kappa(t) g(x) times the force unit\n"
            "                     m b w0^2, in N, at the output time. Column names carry the\n"
            "                     unit: x_um, v_m_s, F_N, p_per_um_m_s, t_s, rate_..._per_s\n"
            "  -h, --help         this text\n"
            "\n"
            "examples:\n"
            "    gearpi export c3a.h5 --what moments\n"
            "    gearpi export c3a.h5 --what joint --time 40T > joint.csv\n"
            "    gearpi export c3a-physical.h5 --what marginal-x --time 40T --units physical\n");
    gp_cli_nd_export_usage(out);
}

/* Print the output times of r as multiples of the period, for messages. */
static void list_times(const gp_result *r) {
    fprintf(stderr, "the result's output times:");
    for (int i = 0; i < r->n_frames; i++)
        fprintf(stderr, "%s %.10gT", i ? "," : "", r->frames[i].t / r->period);
    fprintf(stderr, "%s\n", r->n_frames ? "" : " none");
}

/* The table in physical units: the result converted in place, the mesh force from the
 * model of the result's case. Returns the exit status. */
static int export_physical(const char *path, gp_result *r, gp_csv_table what, int frame,
                           int with_se) {
    gp_error err;
    gp_error_clear(&err);
    if (gp_result_to_physical(r, &err) != GP_OK) {
        gp_error_prefix(&err, "%s: --units physical", path);
        return gp_cli_fail(CMD, &err);
    }
    gp_case c;
    int have_model = r->case_text &&
                     gp_case_parse(r->case_text, path, 0, NULL, &c, &err) == GP_OK;
    if (!have_model && (what == GP_CSV_JOINT || what == GP_CSV_MARGINAL_X ||
                        what == GP_CSV_NATIVE)) {
        fprintf(stderr, "gearpi %s: %s: --units physical: the mesh force needs the result's "
                        "case, which does not read: %s\n", CMD, path,
                r->case_text ? err.message : "the result has none");
        return 1;
    }
    gp_status st = gp_result_write_csv_physical(r, have_model ? &c.model : NULL, what, frame,
                                                with_se, stdout, &err);
    if (have_model)
        gp_case_free(&c);
    if (st != GP_OK) {
        gp_error_prefix(&err, "%s", path);
        return gp_cli_fail(CMD, &err);
    }
    return 0;
}

int gp_cmd_export(int argc, char **argv) {
    if (gp_cli_nd_operand(argc, argv)) /* a d-dimensional result (nd_export.c) */
        return gp_cmd_export_nd(argc, argv);
    static const struct option longopts[] = {
        {"what", required_argument, NULL, 'w'}, {"time", required_argument, NULL, 't'},
        {"se", no_argument, NULL, 'e'},         {"units", required_argument, NULL, 'u'},
        {"help", no_argument, NULL, 'h'},       {NULL, 0, NULL, 0}};
    const char *what_text = NULL, *time_text = NULL;
    int with_se = 0, physical = 0, opt;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "w:t:u:h", longopts, NULL)) != -1) {
        switch (opt) {
        case 'w':
            what_text = optarg;
            break;
        case 't':
            time_text = optarg;
            break;
        case 'e':
            with_se = 1;
            break;
        case 'u':
            if ((physical = gp_cli_parse_units(CMD, optarg)) < 0)
                return 2;
            break;
        default:
            return gp_cli_usage_exit(opt, usage);
        }
    }
    if (gp_cli_operands(CMD, argc - optind, 1, "one result file", usage))
        return 2;
    gp_csv_table what;
    if (!what_text || gp_csv_table_parse(what_text, &what)) {
        fprintf(stderr,
                "gearpi %s: %s%s%s: choose --what joint, marginal-x, marginal-v, moments, "
                "regions, native, reliability, reliability-period, impact-speed, survival or "
                "steady\n",
                CMD, what_text ? "unknown table '" : "no table given", what_text ? what_text : "",
                what_text ? "'" : "");
        return 2;
    }
    const char *path = argv[optind];
    gp_result r;
    gp_error err;
    gp_error_clear(&err);
    if (gp_result_read_h5(path, &r, &err) != GP_OK)
        return gp_cli_fail(CMD, &err);
    int frame = -1, status = 0;
    if (time_text) {
        double t;
        if (gp_parse_time(time_text, r.period, &t, &err) != GP_OK) {
            status = gp_cli_fail(CMD, &err);
        } else if ((frame = gp_result_find_frame(&r, t, TIME_TOL_PERIODS * r.period)) < 0) {
            fprintf(stderr, "gearpi %s: %s: no output time at %s (t = %.10g, within %g T); ", CMD,
                    path, time_text, t, TIME_TOL_PERIODS);
            list_times(&r);
            status = 1;
        }
    } else if (!gp_csv_table_per_time(what)) {
        if (r.n_frames == 1) {
            frame = 0;
        } else {
            fprintf(stderr, "gearpi %s: %s: --what %s needs --time; ", CMD, path, what_text);
            list_times(&r);
            status = 2;
        }
    }
    if (!status && physical)
        status = export_physical(path, &r, what, frame, with_se);
    else if (!status && gp_result_write_csv(&r, what, frame, with_se, stdout, &err) != GP_OK) {
        gp_error_prefix(&err, "%s", path);
        status = gp_cli_fail(CMD, &err);
    }
    gp_result_free(&r);
    return status;
}
