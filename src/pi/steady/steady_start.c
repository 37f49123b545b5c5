/* A run of gp_pi_run that starts from the periodic steady state (steady.h,
 * gp_steady_start): the default output times (one period after the start at 0, T/4, T/2,
 * 3T/4 and T, rounded to the step grid), the start function that replaces the initial
 * density by gp_pi_steady's, and what the solve found, as a result and its checkpoints
 * keep it. The gearpi program's `pi --steady` and the library's other clients share it,
 * so that both give the same bits. Method: docs/STEADY.md. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gearpi/steady.h"

gp_status gp_steady_start_setup(gp_steady_start *s, const gp_steady_opts *o, double period,
                                double dt, int times_given, gp_pi_outputs *out,
                                gp_error *err) {
    memset(s, 0, sizeof *s);
    s->opts = *o;
    s->period = period;
    s->dt = dt;
    s->t0 = out->t0;
    /* a periodic model needs T/dt whole (the engine says so); an autonomous one has a single
     * operator, and "one period" is then the whole number of steps nearest to T */
    double ratio = period / dt;
    s->steps_per_period = ratio >= 1.5 ? (int)lround(ratio) : 1;
    if (!(ratio < 1e6))
        return gp_error_set(err, GP_ERR_INVALID, "T/dt = %.6g steps per period is too many",
                            ratio);
    out->start = (gp_pi_start){gp_steady_start_fn, s};
    if (times_given)
        return GP_OK;
    s->default_times = 1;
    int m = s->steps_per_period, k = 0, last = -1;
    for (int i = 0; i < GP_STEADY_START_PHASES; i++) {
        int step = (int)lround((double)i * m / (GP_STEADY_START_PHASES - 1));
        if (step == last)
            continue;
        s->times[k++] = s->t0 + step * s->dt;
        last = step;
    }
    out->t_end = s->t0 + m * s->dt;
    out->n_times = k;
    out->times = s->times;
    return GP_OK;
}

gp_status gp_steady_start_fn(void *ctx, gp_pi *pi, gp_error *err) {
    gp_steady_start *s = ctx;
    gp_status st = gp_pi_steady(pi, &s->opts, &s->info, err);
    if (st != GP_OK)
        return st;
    s->ran = 1;
    return GP_OK;
}

void gp_steady_start_fill(const gp_steady_start *s, gp_result_steady *o) {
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
    o->depth = in->accelerated ? s->opts.anderson_depth : 0;
    o->absorbing = in->absorbing;
    o->survival_ratio = in->survival_ratio;
    o->escape_rate = in->escape_rate;
    o->mean_first_passage = in->mean_first_passage;
    o->mean_periods = in->mean_periods;
}

/* The result's warning about a steady state that is not what was asked (a fall-back, a
 * near period 2T, a residual above the target), from what the result records, so that a
 * resumed run writes the same text as one never stopped; 0 if none is due. */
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

gp_status gp_steady_start_record(const gp_steady_start *s, gp_result *r, gp_error *err) {
    if (s->ran)
        gp_steady_start_fill(s, &r->steady);
    /* else resumed: r->steady came with the checkpoint (gp_pi_run) */
    char text[400];
    if (steady_warning(&r->steady, s->opts.tol, text, sizeof text))
        return gp_result_add_warning(r, text, err);
    return GP_OK;
}
