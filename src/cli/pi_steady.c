/* gearpi pi --steady: start the run from the periodic steady state (pi_steady.h). The
 * density at the start is the eigenvector for the largest eigenvalue of the one-period
 * operator at the start's phase (gp_pi_steady, steady.h: Anderson acceleration of the
 * scheme's period, or ARPACK's Arnoldi method); the run then steps it as usual, so every
 * frame is the steady density at its phase. With no
 * --set time.end / time.output the run covers one period after the start with outputs at
 * 0, T/4, T/2, 3T/4 and T after it. Method: docs/STEADY.md. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli/pi_steady.h"
#include "cli/signals.h"

/* does --set give section.key? */
static int set_given(const gp_cli_sets *sets, const char *key) {
    size_t len = strlen(key);
    for (int i = 0; sets && i < sets->n; i++)
        if (strncmp(sets->items[i], key, len) == 0 &&
            (sets->items[i][len] == '=' || sets->items[i][len] == ' '))
            return 1;
    return 0;
}

int gp_cli_steady_setup(gp_cli_steady *s, const gp_case *c, const gp_cli_sets *sets,
                        gp_pi_outputs *out) {
    memset(s, 0, sizeof *s);
    gp_steady_opts_default(&s->opts);
    if (c->pi.steady_tol > 0) /* [pi] steady_tol, steady_gap_min */
        s->opts.tol = c->pi.steady_tol;
    if (c->pi.steady_gap_min > 0)
        s->opts.gap_min = c->pi.steady_gap_min;
    if (c->pi.steady_anderson_depth > 0) /* [pi] steady_anderson_depth, steady_anderson_max */
        s->opts.anderson_depth = c->pi.steady_anderson_depth;
    if (c->pi.steady_anderson_max > 0)
        s->opts.anderson_max = c->pi.steady_anderson_max;
    if (c->pi.steady_arnoldi) /* [pi] steady_method = arnoldi: ARPACK straight away */
        s->opts.anderson_depth = 0;
    s->period = gp_model_period(&c->model);
    s->dt = c->time.dt;
    s->t0 = c->time.start;
    /* a periodic model needs T/dt whole (the engine says so); an autonomous one has a single
     * operator, and "one period" is then the whole number of steps nearest to T */
    double ratio = s->period / s->dt;
    s->steps_per_period = ratio >= 1.5 ? (int)lround(ratio) : 1;
    if (!(ratio < 1e6)) {
        fprintf(stderr, "gearpi pi: --steady: T/dt = %.6g steps per period is too many\n",
                ratio);
        return 1;
    }
    if (set_given(sets, "time.end") || set_given(sets, "time.output"))
        return 0;
    s->default_times = 1;
    int m = s->steps_per_period, k = 0, last = -1;
    for (int i = 0; i < GP_CLI_STEADY_PHASES; i++) {
        int step = (int)lround((double)i * m / (GP_CLI_STEADY_PHASES - 1));
        if (step == last)
            continue;
        s->times[k++] = s->t0 + step * s->dt;
        last = step;
    }
    out->t_end = s->t0 + m * s->dt;
    out->n_times = k;
    out->times = s->times;
    return 0;
}

static int stop_on_signal(void *ctx, long done, long total, double t, double mass) {
    (void)ctx, (void)done, (void)total, (void)t, (void)mass;
    return gp_cli_signal_caught() != 0;
}

gp_status gp_cli_steady_prepare(void *ctx, gp_pi *pi, gp_error *err) {
    gp_cli_steady *s = ctx;
    s->opts.progress.fn = stop_on_signal;
    s->opts.progress.ctx = NULL;
    gp_status st = gp_pi_steady(pi, &s->opts, &s->info, err);
    if (st != GP_OK)
        return st;
    s->ran = 1;
    return GP_OK;
}

void gp_cli_steady_fill(const gp_cli_steady *s, gp_result_steady *o) {
    memset(o, 0, sizeof *o);
    if (!s->ran)
        return;
    const gp_steady_info *in = &s->info;
    o->on = 1;
    o->lambda1 = in->n_lambda >= 1 ? in->lambda_re[0] : NAN;
    o->lambda2_re = in->n_lambda >= 2 ? in->lambda_re[1] : NAN;
    o->lambda2_im = in->n_lambda >= 2 ? in->lambda_im[1] : NAN;
    o->gap = in->gap;
    o->residual = in->residual;
    o->applications = in->applications;
    o->period2 = in->period2;
    o->fell_back = in->fell_back;
    o->absorbing = in->absorbing;
    o->survival_ratio = in->survival_ratio;
    o->escape_rate = in->escape_rate;
    o->mean_first_passage = in->mean_first_passage;
    o->mean_periods = in->mean_periods;
}

/* The result's warning about a steady state that is not what was asked (a fall-back, a
 * near period 2T, a residual above the target), from what the result records, so that a
 * resumed run writes the same text as one never stopped; 0 if none is due. The table gives
 * the solve's own account (its note). */
static int steady_warning(const gp_result_steady *q, double tol, char *text, size_t size) {
    if (!q->on || !(q->fell_back || q->period2 || !(q->residual <= tol)))
        return 0;
    snprintf(text, size, "steady state: %s; residual %.3g (target %.3g)",
             q->fell_back ? "found by stepping (fall-back: the gap is too small or the solve "
                            "did not converge)"
             : q->period2 ? "lambda_2 is close to -1 (a near period 2T)"
                          : "the residual is above the target",
             q->residual, tol);
    return 1;
}

gp_status gp_cli_steady_record(const gp_cli_steady *s, gp_result *r, gp_error *err) {
    if (s->ran)
        gp_cli_steady_fill(s, &r->steady);
    /* else resumed: r->steady came with the checkpoint (gp_pi_run) */
    char text[400];
    if (steady_warning(&r->steady, s->opts.tol, text, sizeof text))
        return gp_result_add_warning(r, text, err);
    return GP_OK;
}

/* The table of a resumed run, from what the checkpoint carried (r->steady). */
static void print_carried(const gp_cli_steady *s, const gp_result_steady *q, FILE *out) {
    double phase = fmod(s->t0, s->period);
    fprintf(out, "  periodic steady state at the phase t0 mod T = %.6g (%.4gT), found before the "
                 "resume%s (from the checkpoint):\n",
            phase, phase / s->period, q->fell_back ? " by stepping (fall-back)" : "");
    if (isfinite(q->lambda1))
        fprintf(out, "    lambda_1       %.12f\n", q->lambda1);
    if (q->absorbing) {
        fprintf(out, "    quasi-stationary: the survivors' settled density (absorbing region; "
                     "shown scaled to mass 1)\n");
        fprintf(out, "    survival       %.12f  per period once settled\n", q->survival_ratio);
        if (q->survival_ratio > 0.0 && q->survival_ratio < 1.0)
            fprintf(out, "    escape rate    %.6g per unit time; first passage mean time %.6g = "
                         "%.6gT; %.6g periods\n",
                    q->escape_rate, q->mean_first_passage, q->mean_first_passage / s->period,
                    q->mean_periods);
    }
    if (isfinite(q->lambda2_re))
        fprintf(out, "    |lambda_2|     %.6f  (lambda_2 = %.6g%+.6gi)\n",
                hypot(q->lambda2_re, q->lambda2_im), q->lambda2_re, q->lambda2_im);
    if (isfinite(q->gap))
        fprintf(out, "    gap            %.4g\n", q->gap);
    fprintf(out, "    residual       %.3g  (target %.3g)\n", q->residual, s->opts.tol);
    fprintf(out, "    applications   %ld of P\n", q->applications);
    if (q->period2)
        fprintf(out, "    period 2T      lambda_2 is close to -1: a near period doubling; the "
                     "density shown is the T-periodic one\n");
}

void gp_cli_steady_print(const gp_cli_steady *s, const gp_result *r, FILE *out) {
    if (!s->ran) {
        if (r && r->steady.on)
            print_carried(s, &r->steady, out);
        else
            fprintf(out, "  steady state: resumed run (the starting density was computed "
                         "before; the checkpoint does not say what the solve found)\n");
        return;
    }
    const gp_steady_info *in = &s->info;
    double phase = fmod(s->t0, s->period);
    fprintf(out, "  periodic steady state at the phase t0 mod T = %.6g (%.4gT), %s:\n", phase,
            phase / s->period,
            in->fell_back     ? "found by stepping (fall-back)"
            : in->accelerated ? "fixed point of the scheme's period P (Anderson acceleration)"
                              : "eigenvector of the one-period operator P (ARPACK)");
    if (in->n_lambda >= 1)
        fprintf(out, "    lambda_1       %.12f  (the scheme's period keeps %.12f of the mass)\n",
                in->lambda_re[0], 1.0 - in->mass_loss);
    if (in->absorbing) {
        fprintf(out, "    quasi-stationary: the survivors' settled density (absorbing region; "
                     "shown scaled to mass 1)\n");
        fprintf(out, "    survival       %.12f  per period once settled (S((n+1)T)/S(nT), the "
                     "scheme's own steps)\n",
                in->survival_ratio);
        if (in->survival_ratio > 0.0 && in->survival_ratio < 1.0) {
            fprintf(out, "    escape rate    %.6g per unit time  (-ln(survival)/T)\n",
                    in->escape_rate);
            fprintf(out, "    first passage  mean time %.6g = %.6gT from the settled state "
                         "(the survival within a period, integrated);\n"
                         "                   1/escape rate %.6g; %.6g periods counting the one "
                         "it falls in (1/(1 - survival))\n",
                    in->mean_first_passage, in->mean_first_passage / s->period,
                    1.0 / in->escape_rate, in->mean_periods);
        }
    }
    if (in->n_lambda >= 2) {
        double a2 = hypot(in->lambda_re[1], in->lambda_im[1]);
        fprintf(out, "    |lambda_2|     %.6f  (lambda_2 = %.6g%+.6gi)\n", a2, in->lambda_re[1],
                in->lambda_im[1]);
        fprintf(out, "    gap            %.4g  (1 - |lambda_2|/|lambda_1|; below %.3g: fall back "
                     "to stepping)\n",
                in->gap, s->opts.gap_min);
    }
    fprintf(out, "    residual       %.3g  (||P p - lambda_1 p||_1 / ||p||_1; target %.3g)\n",
            in->residual, s->opts.tol);
    fprintf(out, "    applications   %ld of P (%d step%s each)%s%s\n", in->applications,
            in->phases, in->phases == 1 ? "" : "s",
            in->clip_rounds > 0 ? ", including the rounds with the clipping pattern frozen" : "",
            in->polished ? ", including the polish by stepping" : "");
    fprintf(out, "    seconds        %.3f  (planning the %d phase operator%s included)\n",
            in->seconds, in->phases, in->phases == 1 ? "" : "s");
    if (isfinite(in->stepping_periods))
        fprintf(out, "    stepping       would need about %.0f periods from the initial density "
                     "(start residual %.3g, |lambda_2|^k)\n",
                ceil(in->stepping_periods), in->start_residual);
    else if (in->n_lambda >= 2)
        fprintf(out, "    stepping       would not converge (|lambda_2| >= 1)\n");
    if (in->message[0])
        fprintf(out, "    note           %s\n", in->message);
    if (in->period2)
        fprintf(out, "    period 2T      lambda_2 is close to -1: the random response nearly "
                     "repeats only every 2T (a near period doubling): from most starts the "
                     "density alternates between two shapes from one period to the next, and "
                     "that alternation fades only like |lambda_2|^k; the density shown is the "
                     "T-periodic one\n");
}
