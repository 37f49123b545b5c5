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

int gp_cli_steady_times_given(const gp_cli_sets *sets) {
    return set_given(sets, "time.end") || set_given(sets, "time.output");
}

static int stop_on_signal(void *ctx, long done, long total, double t, double mass) {
    (void)ctx, (void)done, (void)total, (void)t, (void)mass;
    return gp_cli_signal_caught() != 0;
}

int gp_cli_steady_setup(gp_cli_steady *s, const gp_case *c, const gp_cli_sets *sets,
                        gp_pi_outputs *out) {
    gp_steady_opts o;
    gp_case_steady_opts(c, &o);
    gp_error err;
    gp_error_clear(&err);
    int given = gp_cli_steady_times_given(sets);
    if (gp_steady_start_setup(s, &o, gp_model_period(&c->model), c->time.dt, given, out, &err) !=
        GP_OK) {
        fprintf(stderr, "gearpi pi: --steady: %s\n", err.message);
        return 1;
    }
    s->opts.progress.fn = stop_on_signal;
    s->opts.progress.ctx = NULL;
    return 0;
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
