/* CSV tables of a result (see gearpi/csv.h): densities on the display grid or the
 * native points, marginals, per-time moments and region masses, and the reliability
 * quantities (per time, last-period average, impact-speed densities, survival). */
#include "gearpi/csv.h"

#include <math.h>
#include <string.h>

static const char *const table_names[] = {"joint",       "marginal-x",         "marginal-v",
                                          "moments",     "regions",            "native",
                                          "reliability", "reliability-period", "impact-speed",
                                          "survival"};
#define N_TABLES (sizeof table_names / sizeof table_names[0])

const char *gp_csv_table_name(gp_csv_table t) {
    return (unsigned)t < N_TABLES ? table_names[t] : NULL;
}

int gp_csv_table_parse(const char *name, gp_csv_table *t) {
    for (unsigned i = 0; i < N_TABLES; i++)
        if (!strcmp(name, table_names[i])) {
            *t = (gp_csv_table)i;
            return 0;
        }
    return -1;
}

int gp_csv_table_per_time(gp_csv_table t) {
    return t == GP_CSV_MOMENTS || t == GP_CSV_REGIONS || t == GP_CSV_RELIABILITY ||
           t == GP_CSV_RELIABILITY_PERIOD || t == GP_CSV_SURVIVAL;
}

#define RELIABILITY_HEADER                                                                  \
    "back_contact,separated,drive_contact,rate_separation,rate_recontact,rate_back_impact," \
    "mean_back_speed,rate_wall_lo,rate_wall_hi,mean_wall_speed_lo,mean_wall_speed_hi"

static void reliability_values(FILE *out, const gp_reliability *a) {
    fprintf(out, ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g",
            a->region[0], a->region[1], a->region[2], a->rate_separation, a->rate_recontact,
            a->rate_back_impact, a->mean_back_speed, a->rate_wall[0], a->rate_wall[1],
            a->mean_wall_speed[0], a->mean_wall_speed[1]);
}

/* The header's names with "_se" appended, comma first. */
static void reliability_se_header(FILE *out) {
    const char *h = RELIABILITY_HEADER;
    while (*h) {
        size_t n = strcspn(h, ",");
        fprintf(out, ",%.*s_se", (int)n, h);
        h += n + (h[n] == ',');
    }
}

/* The reliability tables (what >= GP_CSV_RELIABILITY). */
static gp_status reliability_csv(const gp_result *r, gp_csv_table what, int frame, int with_se,
                                 FILE *out, gp_error *err) {
    if (what == GP_CSV_SURVIVAL) {
        if (!r->absorb.active || r->n_survival < 1)
            return gp_error_set(err, GP_ERR_INVALID,
                                "csv: the result has no survival (a run with reliability.absorb "
                                "has)");
        if (with_se && !(r->survival_se && r->first_passage_se))
            return gp_error_set(err, GP_ERR_INVALID,
                                "csv: the survival has no standard errors (Monte Carlo only)");
        fputs(with_se ? "t,survival,first_passage,survival_se,first_passage_se\n"
                      : "t,survival,first_passage\n", out);
        for (int k = 0; k < r->n_survival; k++) {
            fprintf(out, "%.17g,%.17g,%.17g", r->survival_t[k], r->survival[k],
                    r->first_passage[k]);
            if (with_se)
                fprintf(out, ",%.17g,%.17g", r->survival_se[k], r->first_passage_se[k]);
            fputc('\n', out);
        }
        return GP_OK;
    }
    if (!r->has_reliability)
        return gp_error_set(err, GP_ERR_INVALID, "csv: the result has no reliability quantities");
    if (what == GP_CSV_IMPACT_SPEED) {
        const gp_frame *f = &r->frames[frame];
        if (!f->impact_speed || !f->impact_speed_hi)
            return gp_error_set(err, GP_ERR_INVALID,
                                "csv: the result has no impact-speed densities");
        double u_max = fmax(fabs(r->display.v_lo), fabs(r->display.v_hi));
        fputs("speed,p_back,p_high\n", out);
        for (int k = 0; k < GP_IMPACT_BINS; k++)
            fprintf(out, "%.17g,%.17g,%.17g\n", (k + 0.5) * u_max / GP_IMPACT_BINS,
                    f->impact_speed[k], f->impact_speed_hi[k]);
        return GP_OK;
    }
    if (what == GP_CSV_RELIABILITY_PERIOD) {
        if (!r->has_period_reliability)
            return gp_error_set(err, GP_ERR_INVALID,
                                "csv: the result has no average over a period (the run was "
                                "shorter than one, or T/dt is not whole)");
        fputs("t0,t1," RELIABILITY_HEADER, out);
        if (with_se)
            reliability_se_header(out);
        fprintf(out, "\n%.17g,%.17g", r->period_t0, r->period_t1);
        reliability_values(out, &r->period_reliability);
        if (with_se)
            reliability_values(out, &r->period_reliability_se);
        fputc('\n', out);
        return GP_OK;
    }
    fputs("t," RELIABILITY_HEADER, out);
    if (with_se)
        reliability_se_header(out);
    fputc('\n', out);
    for (int i = frame >= 0 ? frame : 0; i < (frame >= 0 ? frame + 1 : r->n_frames); i++) {
        fprintf(out, "%.17g", r->frames[i].t);
        reliability_values(out, &r->frames[i].reliability);
        if (with_se)
            reliability_values(out, &r->frames[i].reliability_se);
        fputc('\n', out);
    }
    return GP_OK;
}

static void moments_row(FILE *out, const gp_frame *f, int with_se) {
    fprintf(out, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", f->t, f->mass, f->mean[0],
            f->mean[1], f->cov[0], f->cov[1], f->cov[2]);
    if (with_se)
        fprintf(out, ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", f->mass_se, f->mean_se[0],
                f->mean_se[1], f->cov_se[0], f->cov_se[1], f->cov_se[2]);
    fputc('\n', out);
}

static void regions_row(FILE *out, const gp_frame *f, int with_se) {
    fprintf(out, "%.17g", f->t);
    for (int k = 0; k < GP_N_REGIONS; k++)
        fprintf(out, ",%.17g", f->region[k]);
    for (int k = 0; with_se && k < GP_N_REGIONS; k++)
        fprintf(out, ",%.17g", f->region_se[k]);
    fputc('\n', out);
}

gp_status gp_result_write_csv(const gp_result *r, gp_csv_table what, int frame, int with_se,
                              FILE *out, gp_error *err) {
    if (!gp_csv_table_name(what))
        return gp_error_set(err, GP_ERR_INVALID, "csv: unknown table %d", (int)what);
    if (frame == -1 ? !gp_csv_table_per_time(what) : (frame < 0 || frame >= r->n_frames))
        return gp_error_set(err, GP_ERR_INVALID, "csv: %s needs one output time (%d of %d)",
                            gp_csv_table_name(what), frame, r->n_frames);
    int has_se = r->n_frames > 0 && r->frames[0].joint_se;
    if (with_se && !has_se && what != GP_CSV_SURVIVAL)
        return gp_error_set(err, GP_ERR_INVALID,
                            "csv: the result has no standard errors (only Monte Carlo has them)");
    if (what == GP_CSV_NATIVE && r->n_native == 0)
        return gp_error_set(err, GP_ERR_INVALID, "csv: the result has no native points "
                                                 "(only path integration has them)");
    const gp_display *d = &r->display;
    const gp_frame *f = frame >= 0 ? &r->frames[frame] : NULL;
    if (what >= GP_CSV_RELIABILITY) {
        gp_status st = reliability_csv(r, what, frame, with_se, out, err);
        if (st != GP_OK)
            return st;
    }
    switch (what) {
    case GP_CSV_JOINT:
        fputs(with_se ? "x,v,p,p_se\n" : "x,v,p\n", out);
        for (int iv = 0; iv < d->nv; iv++)
            for (int ix = 0; ix < d->nx; ix++) {
                size_t k = (size_t)iv * d->nx + ix;
                fprintf(out, "%.17g,%.17g,%.17g", gp_display_x(d, ix), gp_display_v(d, iv),
                        f->joint[k]);
                if (with_se)
                    fprintf(out, ",%.17g", f->joint_se[k]);
                fputc('\n', out);
            }
        break;
    case GP_CSV_MARGINAL_X:
    case GP_CSV_MARGINAL_V: {
        int is_x = what == GP_CSV_MARGINAL_X;
        int n = is_x ? d->nx : d->nv;
        const double *p = is_x ? f->marginal_x : f->marginal_v;
        const double *s = is_x ? f->marginal_x_se : f->marginal_v_se;
        fprintf(out, "%s,p%s\n", is_x ? "x" : "v", with_se ? ",p_se" : "");
        for (int i = 0; i < n; i++) {
            fprintf(out, "%.17g,%.17g", is_x ? gp_display_x(d, i) : gp_display_v(d, i), p[i]);
            if (with_se)
                fprintf(out, ",%.17g", s[i]);
            fputc('\n', out);
        }
        break;
    }
    case GP_CSV_MOMENTS:
        fputs("t,mass,mean_x,mean_v,var_x,cov_xv,var_v", out);
        if (with_se)
            fputs(",mass_se,mean_x_se,mean_v_se,var_x_se,cov_xv_se,var_v_se", out);
        fputc('\n', out);
        for (int i = frame >= 0 ? frame : 0; i < (frame >= 0 ? frame + 1 : r->n_frames); i++)
            moments_row(out, &r->frames[i], with_se);
        break;
    case GP_CSV_REGIONS:
        fputs("t", out);
        for (int k = 0; k < GP_N_REGIONS; k++)
            fprintf(out, ",%s", gp_region_name(k));
        for (int k = 0; with_se && k < GP_N_REGIONS; k++)
            fprintf(out, ",%s_se", gp_region_name(k));
        fputc('\n', out);
        for (int i = frame >= 0 ? frame : 0; i < (frame >= 0 ? frame + 1 : r->n_frames); i++)
            regions_row(out, &r->frames[i], with_se);
        break;
    case GP_CSV_NATIVE:
        fputs("x,v,w,p\n", out);
        for (int i = 0; i < r->n_native; i++)
            fprintf(out, "%.17g,%.17g,%.17g,%.17g\n", r->native_x[i], r->native_v[i],
                    r->native_w[i], f->native[i]);
        break;
    case GP_CSV_RELIABILITY:
    case GP_CSV_RELIABILITY_PERIOD:
    case GP_CSV_IMPACT_SPEED:
    case GP_CSV_SURVIVAL:
        break; /* above */
    }
    if (fflush(out) != 0 || ferror(out))
        return gp_error_set(err, GP_ERR_IO, "csv: writing the %s table failed",
                            gp_csv_table_name(what));
    return GP_OK;
}
