/* The Monte Carlo standard errors that set test tolerances, against the spread of
 * independent replicates: R = 40 runs of N = 4096 samples with seeds 1..R. For a quantity q
 * with stated standard error s_r in run r, V = sum_r (q_r - mean q)^2 / (R - 1) is the
 * replicate variance and S2 = mean_r s_r^2 the stated one. If the stated error is right
 * (and q_r nearly normal: a mean over 4096 samples), X = (R - 1) V / S2 follows the
 * chi-square law with R - 1 = 39 degrees of freedom; the test asks X within its two-sided
 * 1e-3 quantiles (Wilson-Hilferty approximation, accurate to a few tenths of a per cent at
 * this size): 16.2 <= X <= 74.8, i.e. a ratio of stated to replicate error
 * sqrt(S2 / V) within [0.72, 1.55]. An error inflated or deflated by a factor 1.6 fails.
 * Where one run gives many comparable quantities (the bins of the joint density and of the
 * marginals, the first-passage density at the records), their X are summed (about
 * chi-square with (R - 1) x bins degrees of freedom: bins with at least 25 expected samples,
 * whose weak correlation and count kurtosis change the spread by about 1 %), which pins the
 * ratio within a few per cent. Checked:
 *  (a) the piecewise model of C3a started in the gap towards the back flank (mean (0,
 *      -0.6)), counting crossings: region_se at 3T, the rates' standard errors
 *      (separation, re-contact, back impact and the mean back-impact speed) in the window
 *      (2.75T, 3T] and over the last period, joint_se, marginal_x_se and marginal_v_se;
 *  (b) the rattle model C4 (s = 0.9): the wall impact rates and mean speeds;
 *  (c) first passage: (a) with x > 1 absorbing (drive contact; the mean load pushes the
 *      pair there within about a period): survival_se at every other record (every T/20)
 *      where the survival is between 0.1 and 0.9, and first_passage_se at the records. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/mc.h"
#include "testutil.h"

#define R 40
#define N 4096
#define Z_TWO_SIDED_1E3 3.2905 /* the standard normal's 0.9995 quantile */

static const double two_pi = 6.28318530717958647692;

/* The p quantile of the chi-square law with k degrees of freedom, by Wilson-Hilferty:
 * k (1 - 2/(9k) + z sqrt(2/(9k)))^3 with z the normal quantile. */
static double chi2_quantile(double k, double z) {
    double c = 2.0 / (9.0 * k), b = 1.0 - c + z * sqrt(c);
    return k * b * b * b;
}

/* Accumulates (q, se) over the replicates of one quantity, or of a pool of them. */
typedef struct pool {
    double x;   /* sum of X over the pooled items */
    double dof; /* their degrees of freedom */
    double s2, v; /* sums of S2 and V, for the printed ratio */
    int items;
} pool;

/* One quantity: values q[0..R-1], stated errors se[0..R-1]; into p. */
static void add_item(pool *p, const double *q, const double *se) {
    double m = 0.0, s2 = 0.0, v = 0.0;
    for (int r = 0; r < R; r++)
        m += q[r] / R, s2 += se[r] * se[r] / R;
    for (int r = 0; r < R; r++)
        v += (q[r] - m) * (q[r] - m) / (R - 1);
    if (!(s2 > 0.0))
        return;
    p->x += (R - 1) * v / s2;
    p->dof += R - 1;
    p->s2 += s2;
    p->v += v;
    p->items++;
}

static void check_pool(const char *name, const pool *p) {
    CHECK(p->items > 0);
    if (p->items == 0) {
        fprintf(stderr, "%s: no quantity with a positive standard error\n", name);
        return;
    }
    double lo = chi2_quantile(p->dof, -Z_TWO_SIDED_1E3), hi = chi2_quantile(p->dof, Z_TWO_SIDED_1E3);
    int ok = p->x >= lo && p->x <= hi;
    CHECK(ok);
    printf("%-34s %4d item%s: stated / replicate SE %.3f (accepted %.3f .. %.3f), "
           "chi2 %.1f on %.0f dof%s\n",
           name, p->items, p->items > 1 ? "s" : " ", sqrt(p->s2 / p->v), sqrt(p->dof / hi),
           sqrt(p->dof / lo), p->x, p->dof, ok ? "" : "  FAIL");
}

static void check_one(const char *name, const double *q, const double *se) {
    pool p = {0};
    add_item(&p, q, se);
    check_pool(name, &p);
}

/* ---- the runs ---------------------------------------------------------------------- */

static gp_mc_opts piecewise_opts(double *out, int n_out) {
    gp_mc_opts o;
    gp_mc_opts_default(&o);
    o.model = (gp_model){.type = GP_MODEL_PIECEWISE, .omega = 0.85, .f0 = 0.4, .f1 = 0.1,
                         .alpha = 0.1, .kappa1 = 1.2, .kappa2 = 0.8, .duty = 0.5};
    o.D = two_pi * 0.0009;
    o.mean[0] = 0.0, o.mean[1] = -0.6;
    o.var[0] = o.var[1] = 0.04;
    o.display = (gp_display){25, 18, -1.8, 3.2, -1.8, 1.8};
    const double T = gp_model_period(&o.model);
    o.dt = T / 100.0;
    for (int k = 0; k < n_out; k++)
        out[k] = 3.0 * T * (k + 1) / n_out;
    o.output = out;
    o.n_output = n_out;
    o.samples = N;
    o.threads = 0;
    return o;
}

static int run(gp_mc_opts *o, unsigned long long seed, gp_result *res) {
    o->seed = seed;
    gp_error err;
    gp_error_clear(&err);
    gp_status st = gp_mc_run(o, NULL, res, NULL, &err);
    CHECK(st == GP_OK);
    if (st != GP_OK)
        fprintf(stderr, "seed %llu: %s\n", seed, err.message);
    return st == GP_OK;
}

/* Bins of a density (n values per run) with at least 25 expected samples, pooled. */
static void pool_bins(pool *p, double *const *val, double *const *se, int n, double bin_area) {
    double q[R], s[R];
    for (int i = 0; i < n; i++) {
        double m = 0.0;
        for (int r = 0; r < R; r++) {
            q[r] = val[r][i];
            s[r] = se[r][i];
            m += q[r] / R;
        }
        if (m * bin_area * N >= 25.0)
            add_item(p, q, s);
    }
}

static void test_piecewise(int absorbing) {
    double out[1];
    gp_mc_opts o = piecewise_opts(out, 1);
    const double T = gp_model_period(&o.model);
    o.reliability = !absorbing;
    o.rate_window = T / 4.0;
    if (absorbing) {
        o.absorb = (gp_absorb){1, 0, 1.0};
        o.record_dt = T / 20.0;
    }
    static gp_result res[R];
    int ok = 1;
    for (int r = 0; r < R && ok; r++)
        ok = run(&o, (unsigned long long)r + 1, &res[r]);
    if (!ok) {
        for (int r = 0; r < R; r++)
            gp_result_free(&res[r]);
        return;
    }
    double q[R], s[R];
    if (!absorbing) {
        static const char *const region[GP_N_REGIONS] = {"region_se back_contact",
                                                         "region_se separated",
                                                         "region_se drive_contact"};
        for (int g = 0; g < GP_N_REGIONS; g++) {
            for (int r = 0; r < R; r++)
                q[r] = res[r].frames[0].region[g], s[r] = res[r].frames[0].region_se[g];
            check_one(region[g], q, s);
        }
        /* the rates in the window at 3T and over the last period */
        for (int w = 0; w < 2; w++) {
            const char *what[4] = {"rate_separation", "rate_recontact", "rate_back_impact",
                                   "mean_back_speed"};
            for (int k = 0; k < 4; k++) {
                for (int r = 0; r < R; r++) {
                    const gp_reliability *v = w ? &res[r].period_reliability
                                                : &res[r].frames[0].reliability;
                    const gp_reliability *e = w ? &res[r].period_reliability_se
                                                : &res[r].frames[0].reliability_se;
                    const double *vv[4] = {&v->rate_separation, &v->rate_recontact,
                                           &v->rate_back_impact, &v->mean_back_speed};
                    const double *ee[4] = {&e->rate_separation, &e->rate_recontact,
                                           &e->rate_back_impact, &e->mean_back_speed};
                    q[r] = *vv[k], s[r] = *ee[k];
                }
                char name[64];
                snprintf(name, sizeof name, "%s (%s)", what[k], w ? "period" : "window");
                check_one(name, q, s);
            }
        }
        const gp_display *d = &o.display;
        double dx = (d->x_hi - d->x_lo) / d->nx, dv = (d->v_hi - d->v_lo) / d->nv;
        double *val[R], *se[R];
        pool p = {0};
        for (int r = 0; r < R; r++)
            val[r] = res[r].frames[0].joint, se[r] = res[r].frames[0].joint_se;
        pool_bins(&p, val, se, d->nx * d->nv, dx * dv);
        check_pool("joint_se (bins)", &p);
        pool px = {0}, pv = {0};
        for (int r = 0; r < R; r++)
            val[r] = res[r].frames[0].marginal_x, se[r] = res[r].frames[0].marginal_x_se;
        pool_bins(&px, val, se, d->nx, dx);
        check_pool("marginal_x_se (bins)", &px);
        for (int r = 0; r < R; r++)
            val[r] = res[r].frames[0].marginal_v, se[r] = res[r].frames[0].marginal_v_se;
        pool_bins(&pv, val, se, d->nv, dv);
        check_pool("marginal_v_se (bins)", &pv);
    } else {
        int n = res[0].n_survival;
        CHECK(n >= 60);
        for (int r = 0; r < R; r++)
            CHECK(res[r].n_survival == n && res[r].survival_se && res[r].first_passage_se);
        int tested = 0;
        for (int k = 0; k < n; k++) {
            double m = 0.0;
            for (int r = 0; r < R; r++)
                q[r] = res[r].survival[k], s[r] = res[r].survival_se[k], m += q[r] / R;
            if (m < 0.1 || m > 0.9 || k % 2)
                continue;
            char name[64];
            snprintf(name, sizeof name, "survival_se at %.2fT (S = %.3f)",
                     res[0].survival_t[k] / T, m);
            check_one(name, q, s);
            tested++;
        }
        CHECK(tested >= 3);
        /* the first-passage density at the records (from the second: the first interval
         * starts at 0), those with at least 25 absorbed samples expected */
        double dt = res[0].survival_t[1] - res[0].survival_t[0];
        double *val[R], *se[R];
        pool p = {0};
        for (int r = 0; r < R; r++)
            val[r] = res[r].first_passage + 1, se[r] = res[r].first_passage_se + 1;
        pool_bins(&p, val, se, n - 1, dt);
        check_pool("first_passage_se (records)", &p);
    }
    for (int r = 0; r < R; r++)
        gp_result_free(&res[r]);
}

static void test_rattle(void) {
    gp_mc_opts o;
    gp_mc_opts_default(&o);
    o.model = (gp_model){.type = GP_MODEL_RATTLE, .omega = 1.0, .f0 = 0.1, .f1 = 0.3,
                         .alpha = 0.05, .restitution = 0.9};
    o.D = 0.005;
    o.mean[1] = 0.5;
    o.var[0] = o.var[1] = 0.01;
    o.display = (gp_display){20, 30, -1.0, 1.0, -1.5, 1.5};
    const double T = gp_model_period(&o.model);
    o.dt = T / 200.0;
    double out[1] = {2.0 * T};
    o.output = out;
    o.n_output = 1;
    o.samples = N;
    o.reliability = 1;
    o.rate_window = T / 2.0;
    static gp_result res[R];
    int ok = 1;
    for (int r = 0; r < R && ok; r++)
        ok = run(&o, (unsigned long long)r + 101, &res[r]);
    if (ok) {
        double q[R], s[R];
        for (int w = 0; w < 2; w++)
            for (int k = 0; k < 2; k++)
                for (int speed = 0; speed < 2; speed++) {
                    for (int r = 0; r < R; r++) {
                        const gp_reliability *v = w ? &res[r].period_reliability
                                                    : &res[r].frames[0].reliability;
                        const gp_reliability *e = w ? &res[r].period_reliability_se
                                                    : &res[r].frames[0].reliability_se;
                        q[r] = speed ? v->mean_wall_speed[k] : v->rate_wall[k];
                        s[r] = speed ? e->mean_wall_speed[k] : e->rate_wall[k];
                    }
                    char name[64];
                    snprintf(name, sizeof name, "%s[%s] (%s)",
                             speed ? "mean_wall_speed" : "rate_wall", k ? "hi" : "lo",
                             w ? "period" : "window");
                    check_one(name, q, s);
                }
    }
    for (int r = 0; r < R; r++)
        gp_result_free(&res[r]);
}

int main(void) {
    printf("%d replicates of %d samples each\n", R, N);
    test_piecewise(0);
    test_piecewise(1);
    test_rattle();
    return gp_test_finish("test_mc_se");
}
