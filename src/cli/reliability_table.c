/* The reliability table printed after `gearpi pi` and `gearpi mc` (cli.h): for every output
 * time and for the average over the last whole period, the region probabilities and the
 * crossing and impact rates of reliability.h (backlash models: drive contact, separation,
 * back contact, separation rate, back-impact rate, mean back-impact speed; rattle: the
 * impact rate and mean impact speed at each wall), Monte Carlo values with their standard
 * errors; and the survival at the end of a run with an absorbing region. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"
#include "gearpi/nd_result.h"
#include "gearpi/reliability.h"

/* "value" or "value±se" in a field of width w. */
static void cell(FILE *out, double x, double se, int with_se, int w) {
    char buf[64];
    if (with_se)
        snprintf(buf, sizeof buf, "%.4g±%.2g", x, se);
    else
        snprintf(buf, sizeof buf, "%.4g", x);
    fprintf(out, " %*s", w, buf);
}

/* The factors of the columns: rates (per unit time) and speeds; 1 in dimensionless units. */
typedef struct {
    double rate, speed;
} units;

static void row_cells(FILE *out, const char *label, const gp_reliability *a,
                      const gp_reliability *e, int with_se, int rattle, units u) {
    int w = with_se ? 21 : 12;
    fprintf(out, "  %-16s", label);
    if (rattle) {
        cell(out, u.rate * a->rate_wall[0], u.rate * e->rate_wall[0], with_se, w);
        cell(out, u.speed * a->mean_wall_speed[0], u.speed * e->mean_wall_speed[0], with_se, w);
        cell(out, u.rate * a->rate_wall[1], u.rate * e->rate_wall[1], with_se, w);
        cell(out, u.speed * a->mean_wall_speed[1], u.speed * e->mean_wall_speed[1], with_se, w);
    } else {
        cell(out, a->region[GP_REGION_DRIVE], e->region[GP_REGION_DRIVE], with_se, w);
        cell(out, a->region[GP_REGION_SEPARATED], e->region[GP_REGION_SEPARATED], with_se, w);
        cell(out, a->region[GP_REGION_BACK], e->region[GP_REGION_BACK], with_se, w);
        cell(out, u.rate * a->rate_separation, u.rate * e->rate_separation, with_se, w);
        cell(out, u.rate * a->rate_back_impact, u.rate * e->rate_back_impact, with_se, w);
        cell(out, u.speed * a->mean_back_speed, u.speed * e->mean_back_speed, with_se, w);
    }
}

static void row(FILE *out, const char *label, const gp_reliability *a, const gp_reliability *e,
                int with_se, int rattle, units u) {
    row_cells(out, label, a, e, with_se, rattle, u);
    fprintf(out, "\n");
}

void gp_cli_print_reliability(FILE *out, const gp_result *r, gp_model_type type, int physical) {
    if (!r->has_reliability && !r->absorb.active)
        return;
    physical = physical && r->has_physical;
    units u = {1, 1};
    double ts = physical ? r->physical.time : 0; /* time labels: in s, else in periods */
    if (physical)
        u = (units){r->physical.w0, r->physical.velocity};
    const char *per = physical ? "rates per second, speeds in m/s, t in s" : "rates per unit "
                                                                               "time";
    const gp_model_info *model = gp_model_info_at((int)type);
    int with_se = !strcmp(r->method, "mc");
    int rattle = model && (model->impact & GP_MODEL_WALLS); /* impacts on walls */
    int w = with_se ? 21 : 12;
    double T = r->period;
    if (r->has_reliability) {
        if (with_se)
            fprintf(out, "  reliability (Monte Carlo: rates counted over (t - %.4g%s, t], "
                         "value±standard error; %s):\n", physical ? r->rate_window * ts :
                    r->rate_window, physical ? " s" : "", per);
        else
            fprintf(out, "  reliability (Rice's formula on the density; %s):\n", per);
        fprintf(out, "  %-16s", physical ? "t (s)" : "t");
        if (rattle)
            fprintf(out, " %*s %*s %*s %*s\n", w, "rate x=-1", w, "speed x=-1", w, "rate x=+1",
                    w, "speed x=+1");
        else
            fprintf(out, " %*s %*s %*s %*s %*s %*s\n", w, "P(drive)", w, "P(separated)", w,
                    "P(back)", w, "separation", w, "back impact", w, "back speed");
        gp_reliability zero;
        memset(&zero, 0, sizeof zero);
        for (int i = 0; i < r->n_frames; i++) {
            const gp_frame *f = &r->frames[i];
            char label[40];
            if (physical)
                snprintf(label, sizeof label, "%.6g", f->t * ts);
            else
                snprintf(label, sizeof label, "%.6gT", f->t / T);
            row(out, label, &f->reliability, with_se ? &f->reliability_se : &zero, with_se,
                rattle, u);
        }
        if (r->has_period_reliability) {
            char label[40];
            if (physical)
                snprintf(label, sizeof label, "[%.4g,%.4g]", r->period_t0 * ts,
                         r->period_t1 * ts);
            else
                snprintf(label, sizeof label, "[%.5gT,%.5gT]", r->period_t0 / T,
                         r->period_t1 / T);
            row(out, label, &r->period_reliability,
                with_se ? &r->period_reliability_se : &zero, with_se, rattle, u);
        }
    }
    if (r->absorb.active && r->n_survival > 0) {
        char region[64];
        gp_absorb_format(&r->absorb, region, sizeof region);
        int k = r->n_survival - 1;
        fprintf(out, "  first passage into %s: survival %.6g", region, r->survival[k]);
        if (with_se && r->survival_se)
            fprintf(out, "±%.2g", r->survival_se[k]);
        if (physical)
            fprintf(out, " at t = %.6g s (%.6g at t = %.6g s); the level x = %.6g um\n",
                    r->survival_t[k] * ts, r->survival[0], r->survival_t[0] * ts,
                    r->absorb.level * r->physical.length * 1e6);
        else
            fprintf(out, " at t = %.6gT (%.6g at t = %.6gT)\n", r->survival_t[k] / T,
                    r->survival[0], r->survival_t[0] / T);
    }
}

void gp_cli_print_nd_reliability(FILE *out, const gp_nd_result *r) {
    int with_se = r->has_se, w = with_se ? 21 : 12;
    units u = {1, 1};
    for (int i = 0; i < r->n_meshes; i++) {
        const gp_nd_mesh *m = &r->mesh[i];
        if (with_se)
            fprintf(out, "  reliability of %s (%s, %s; Monte Carlo: rates counted over "
                    "(t - %.4g, t], value±standard error; rates per unit time):\n", m->name,
                    r->coord[m->x_axis], r->coord[m->v_axis], r->rate_window);
        else if (r->rate_window > 0)
            fprintf(out, "  reliability of %s (%s, %s; Rice's formula on the density at t, and "
                    "its mean over (t - %.4g, t] (W) by the trapezoid rule; rates per unit "
                    "time):\n", m->name, r->coord[m->x_axis], r->coord[m->v_axis],
                    r->rate_window);
        else
            fprintf(out, "  reliability of %s (%s, %s; Rice's formula on the density; rates per "
                    "unit time):\n", m->name, r->coord[m->x_axis], r->coord[m->v_axis]);
        fprintf(out, "  %-16s %*s %*s %*s %*s %*s %*s %*s %*s %*s %*s %*s\n", "t", w,
                "P(drive)", w, "P(separated)", w, "P(back)", w, "separation", w, "back impact", w,
                "back speed", w, "force mean", w, "force rms", w, "separation W", w,
                "re-contact W", w, "back impact W");
        for (int k = 0; k < r->n_frames; k++) {
            const gp_nd_frame *f = &r->frames[k];
            const gp_nd_mesh_rel *q = &f->mesh_rel[i];
            char label[40];
            if (r->period > 0)
                snprintf(label, sizeof label, "%.6gT", f->t / r->period);
            else
                snprintf(label, sizeof label, "%.6g", f->t);
            row_cells(out, label, &q->rel, &q->se, with_se, 0, u);
            cell(out, q->force_mean, q->force_mean_se, with_se, w);
            cell(out, q->force_rms, q->force_rms_se, with_se, w);
            cell(out, q->win.rate_separation, q->win_se.rate_separation, with_se, w);
            cell(out, q->win.rate_recontact, q->win_se.rate_recontact, with_se, w);
            cell(out, q->win.rate_back_impact, q->win_se.rate_back_impact, with_se, w);
            fprintf(out, "\n");
        }
    }
}
