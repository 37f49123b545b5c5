/* CSV tables of a result (see gearpi/csv.h): densities on the display grid or the
 * native points, marginals, per-time moments and region masses, and the reliability
 * quantities (per time, last-period average, impact-speed densities, survival). In
 * physical units (gp_result_write_csv_physical, docs/UNITS.md) the same tables carry the
 * unit in every column name and, where a table has the displacement, the dynamic mesh
 * force in N; the result is converted already (gp_result_to_physical): this file only
 * names and prints. */
#include "gearpi/csv.h"

#include <math.h>
#include <string.h>

#include "gearpi/sweep.h" /* gp_sweep_mesh_force */

static const char *const table_names[] = {"joint",       "marginal-x",         "marginal-v",
                                          "moments",     "regions",            "native",
                                          "reliability", "reliability-period", "impact-speed",
                                          "survival",    "steady"};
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
           t == GP_CSV_RELIABILITY_PERIOD || t == GP_CSV_SURVIVAL || t == GP_CSV_STEADY;
}

#define UM_PER_M 1e6

/* A column: its name and unit ("" for a number); the standard error's column is
 * NAME_se_UNIT in physical units, NAME_se in dimensionless ones. */
typedef struct {
    const char *name, *unit;
} column;

/* Where a table goes and in which units (1: physical, the unit in every name). */
typedef struct {
    FILE *out;
    int physical;
} sink;

static void put_name(const sink *o, const column *c, int se, int first) {
    const char *unit = o->physical ? c->unit : "";
    fprintf(o->out, "%s%s%s%s%s", first ? "" : ",", c->name, se ? "_se" : "", unit[0] ? "_" : "",
            unit);
}

/* The columns of cols (n), then with with_se their standard errors from se_from on. */
static void header(const sink *o, const column *cols, int n, int with_se, int se_from) {
    for (int i = 0; i < n; i++)
        put_name(o, &cols[i], 0, i == 0);
    for (int i = se_from; with_se && i < n; i++)
        put_name(o, &cols[i], 1, 0);
    fputc('\n', o->out);
}

static const column reliability_cols[] = {
    {"back_contact", ""},          {"separated", ""},
    {"drive_contact", ""},         {"rate_separation", "per_s"},
    {"rate_recontact", "per_s"},   {"rate_back_impact", "per_s"},
    {"mean_back_speed", "m_s"},    {"rate_wall_lo", "per_s"},
    {"rate_wall_hi", "per_s"},     {"mean_wall_speed_lo", "m_s"},
    {"mean_wall_speed_hi", "m_s"}};
#define N_REL (int)(sizeof reliability_cols / sizeof reliability_cols[0])

static void reliability_header(const sink *o, const column *lead, int n_lead, int with_se) {
    column cols[2 + N_REL];
    memcpy(cols, lead, (size_t)n_lead * sizeof *lead);
    memcpy(cols + n_lead, reliability_cols, sizeof reliability_cols);
    for (int i = 0; i < n_lead + N_REL; i++)
        put_name(o, &cols[i], 0, i == 0);
    for (int i = n_lead; with_se && i < n_lead + N_REL; i++)
        put_name(o, &cols[i], 1, 0);
    fputc('\n', o->out);
}

static void reliability_values(FILE *out, const gp_reliability *a) {
    fprintf(out, ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g",
            a->region[0], a->region[1], a->region[2], a->rate_separation, a->rate_recontact,
            a->rate_back_impact, a->mean_back_speed, a->rate_wall[0], a->rate_wall[1],
            a->mean_wall_speed[0], a->mean_wall_speed[1]);
}

/* The dynamic mesh force in N at physical time t (s) and displacement x (um). */
static double force(const gp_result *r, const gp_model *m, double t, double x) {
    const gp_physical_scales *s = &r->physical;
    return s->force_unit * gp_sweep_mesh_force(m, t / s->time, x / (s->length * UM_PER_M));
}

static gp_status reliability_csv(const gp_result *r, gp_csv_table what, int frame, int with_se,
                                 const sink *o, gp_error *err) {
    FILE *out = o->out;
    if (what == GP_CSV_SURVIVAL) {
        if (!r->absorb.active || r->n_survival < 1)
            return gp_error_set(err, GP_ERR_INVALID,
                                "csv: the result has no survival (a run with reliability.absorb "
                                "has)");
        if (with_se && !(r->survival_se && r->first_passage_se))
            return gp_error_set(err, GP_ERR_INVALID,
                                "csv: the survival has no standard errors (Monte Carlo only)");
        static const column cols[] = {{"t", "s"}, {"survival", ""}, {"first_passage", "per_s"}};
        header(o, cols, 3, with_se, 1);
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
        static const column cols[] = {{"speed", "m_s"}, {"p_back", "per_m_s"}, {"p_high", "per_m_s"}};
        header(o, cols, 3, 0, 3);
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
        static const column lead[] = {{"t0", "s"}, {"t1", "s"}};
        reliability_header(o, lead, 2, with_se);
        fprintf(out, "%.17g,%.17g", r->period_t0, r->period_t1);
        reliability_values(out, &r->period_reliability);
        if (with_se)
            reliability_values(out, &r->period_reliability_se);
        fputc('\n', out);
        return GP_OK;
    }
    static const column lead[] = {{"t", "s"}};
    reliability_header(o, lead, 1, with_se);
    for (int i = frame >= 0 ? frame : 0; i < (frame >= 0 ? frame + 1 : r->n_frames); i++) {
        fprintf(out, "%.17g", r->frames[i].t);
        reliability_values(out, &r->frames[i].reliability);
        if (with_se)
            reliability_values(out, &r->frames[i].reliability_se);
        fputc('\n', out);
    }
    return GP_OK;
}

static void densities(const gp_result *r, const gp_model *m, gp_csv_table what,
                      const gp_frame *f, int with_se, const sink *o) {
    FILE *out = o->out;
    const gp_display *d = &r->display;
    int F = m != NULL;
    if (what == GP_CSV_JOINT) {
        column c[] = {{"x", "um"}, {"v", "m_s"}, {"F", "N"}, {"p", "per_um_m_s"}};
        column cols[4];
        int n = 0;
        for (int i = 0; i < 4; i++)
            if (F || i != 2)
                cols[n++] = c[i];
        header(o, cols, n, with_se, n - 1);
        for (int iv = 0; iv < d->nv; iv++)
            for (int ix = 0; ix < d->nx; ix++) {
                size_t k = (size_t)iv * d->nx + ix;
                double x = gp_display_x(d, ix);
                fprintf(out, "%.17g,%.17g", x, gp_display_v(d, iv));
                if (F)
                    fprintf(out, ",%.17g", force(r, m, f->t, x));
                fprintf(out, ",%.17g", f->joint[k]);
                if (with_se)
                    fprintf(out, ",%.17g", f->joint_se[k]);
                fputc('\n', out);
            }
    } else if (what == GP_CSV_MARGINAL_X) {
        column cols[] = {{"x", "um"}, {"F", "N"}, {"p", "per_um"}};
        if (!F)
            cols[1] = cols[2];
        header(o, cols, F ? 3 : 2, with_se, F ? 2 : 1);
        for (int i = 0; i < d->nx; i++) {
            double x = gp_display_x(d, i);
            fprintf(out, "%.17g", x);
            if (F)
                fprintf(out, ",%.17g", force(r, m, f->t, x));
            fprintf(out, ",%.17g", f->marginal_x[i]);
            if (with_se)
                fprintf(out, ",%.17g", f->marginal_x_se[i]);
            fputc('\n', out);
        }
    } else if (what == GP_CSV_MARGINAL_V) {
        static const column cols[] = {{"v", "m_s"}, {"p", "per_m_s"}};
        header(o, cols, 2, with_se, 1);
        for (int i = 0; i < d->nv; i++) {
            fprintf(out, "%.17g,%.17g", gp_display_v(d, i), f->marginal_v[i]);
            if (with_se)
                fprintf(out, ",%.17g", f->marginal_v_se[i]);
            fputc('\n', out);
        }
    } else { /* native */
        column cols[] = {{"x", "um"}, {"v", "m_s"}, {"w", "um_m_s"}, {"F", "N"}, {"p", "per_um_m_s"}};
        if (!F)
            cols[3] = cols[4];
        header(o, cols, F ? 5 : 4, 0, 0);
        for (int i = 0; i < r->n_native; i++) {
            fprintf(out, "%.17g,%.17g,%.17g", r->native_x[i], r->native_v[i], r->native_w[i]);
            if (F)
                fprintf(out, ",%.17g", force(r, m, f->t, r->native_x[i]));
            fprintf(out, ",%.17g\n", f->native[i]);
        }
    }
}

static void per_time(const gp_result *r, gp_csv_table what, int frame, int with_se,
                     const sink *o) {
    FILE *out = o->out;
    if (what == GP_CSV_MOMENTS) {
        static const column cols[] = {{"t", "s"},        {"mass", ""},
                                      {"mean_x", "um"},  {"mean_v", "m_s"},
                                      {"var_x", "um2"},  {"cov_xv", "um_m_s"},
                                      {"var_v", "m2_s2"}};
        header(o, cols, 7, with_se, 1);
    } else {
        static const column cols[] = {{"t", "s"},
                                      {"back_contact", ""},
                                      {"separated", ""},
                                      {"drive_contact", ""}};
        header(o, cols, 4, with_se, 1);
    }
    for (int i = frame >= 0 ? frame : 0; i < (frame >= 0 ? frame + 1 : r->n_frames); i++) {
        const gp_frame *f = &r->frames[i];
        if (what == GP_CSV_MOMENTS) {
            fprintf(out, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", f->t, f->mass, f->mean[0],
                    f->mean[1], f->cov[0], f->cov[1], f->cov[2]);
            if (with_se)
                fprintf(out, ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", f->mass_se, f->mean_se[0],
                        f->mean_se[1], f->cov_se[0], f->cov_se[1], f->cov_se[2]);
        } else {
            fprintf(out, "%.17g", f->t);
            for (int k = 0; k < GP_N_REGIONS; k++)
                fprintf(out, ",%.17g", f->region[k]);
            for (int k = 0; with_se && k < GP_N_REGIONS; k++)
                fprintf(out, ",%.17g", f->region_se[k]);
        }
        fputc('\n', out);
    }
}

/* Either table writer: model non-NULL only in physical units (the mesh force column). */
static gp_status write_table(const gp_result *r, const gp_model *model, gp_csv_table what,
                             int frame, int with_se, const sink *o, gp_error *err) {
    if (!gp_csv_table_name(what))
        return gp_error_set(err, GP_ERR_INVALID, "csv: unknown table %d", (int)what);
    if (frame == -1 ? !gp_csv_table_per_time(what) : (frame < 0 || frame >= r->n_frames))
        return gp_error_set(err, GP_ERR_INVALID, "csv: %s needs one output time (%d of %d)",
                            gp_csv_table_name(what), frame, r->n_frames);
    int has_se = r->n_frames > 0 && r->frames[0].joint_se;
    if (what == GP_CSV_STEADY) { /* the solve's figures: dimensionless in either units */
        const gp_result_steady *q = &r->steady;
        if (!q->on)
            return gp_error_set(err, GP_ERR_INVALID, "csv: the run did not start from the "
                                                     "periodic steady state (gearpi pi --steady)");
        fprintf(o->out, "periods,residual,lambda1,depth,fell_back,lambda2_re,lambda2_im,gap,"
                        "period2\n%ld,%.17g,%.17g,%d,%d,%.17g,%.17g,%.17g,%d\n",
                q->applications, q->residual, q->lambda1, q->depth, q->fell_back, q->lambda2_re,
                q->lambda2_im, q->gap, q->period2);
        if (fflush(o->out) != 0 || ferror(o->out))
            return gp_error_set(err, GP_ERR_IO, "csv: writing the steady table failed");
        return GP_OK;
    }
    if (with_se && !has_se && what != GP_CSV_SURVIVAL)
        return gp_error_set(err, GP_ERR_INVALID,
                            "csv: the result has no standard errors (only Monte Carlo has them)");
    if (what == GP_CSV_NATIVE && r->n_native == 0)
        return gp_error_set(err, GP_ERR_INVALID, "csv: the result has no native points "
                                                 "(only path integration has them)");
    if (model && !(gp_model_impact(model) & GP_MODEL_CONTACT))
        model = NULL; /* no mesh force (rattle) */
    gp_status st = GP_OK;
    switch (what) {
    case GP_CSV_JOINT:
    case GP_CSV_MARGINAL_X:
    case GP_CSV_MARGINAL_V:
    case GP_CSV_NATIVE:
        densities(r, model, what, &r->frames[frame], with_se, o);
        break;
    case GP_CSV_MOMENTS:
    case GP_CSV_REGIONS:
        per_time(r, what, frame, with_se, o);
        break;
    default:
        st = reliability_csv(r, what, frame, with_se, o, err);
    }
    if (st != GP_OK)
        return st;
    if (fflush(o->out) != 0 || ferror(o->out))
        return gp_error_set(err, GP_ERR_IO, "csv: writing the %s table failed",
                            gp_csv_table_name(what));
    return GP_OK;
}

gp_status gp_result_write_csv(const gp_result *r, gp_csv_table what, int frame, int with_se,
                              FILE *out, gp_error *err) {
    sink o = {out, 0};
    return write_table(r, NULL, what, frame, with_se, &o, err);
}

gp_status gp_result_write_csv_physical(const gp_result *r, const gp_model *model,
                                       gp_csv_table what, int frame, int with_se, FILE *out,
                                       gp_error *err) {
    if (!r->in_physical)
        return gp_error_set(err, GP_ERR_INVALID,
                            "csv: the result is not in physical units (gp_result_to_physical)");
    sink o = {out, 1};
    return write_table(r, model, what, frame, with_se, &o, err);
}
