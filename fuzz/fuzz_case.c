/* libFuzzer target for the case-file reader and the parameter validation
 * (gp_case_parse, include/gearpi/case_file.h; gp_model_validate, model.h; gp_parse_time).
 *
 * Input layout: the bytes up to the first NUL are the case text; every further
 * NUL-terminated piece (at most MAX_SETS) is one "--set section.key=value" override,
 * and is also parsed as a time on its own. Besides "no crash, no leak, no undefined
 * behaviour" (libFuzzer with ASan + UBSan), a case that loads must keep the reader's
 * contract (docs/CASEFILE.md): a model that passes gp_model_validate, finite positive
 * steps and a box, sorted output times inside [start, end] -- and its canonical text
 * must load again as the same case with the same canonical text. A broken property
 * aborts, so libFuzzer keeps the input. Reference: LLVM libFuzzer documentation,
 * "Fuzz target" (LLVMFuzzerTestOneInput). */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/case_file.h"
#include "gearpi/model.h"

#define MAX_SETS 8

/* Stop with a message: libFuzzer records the input that got here. */
static void broken(const char *what, const char *text) {
    fprintf(stderr, "fuzz_case: property broken: %s\n--- case text ---\n%s\n", what,
            text ? text : "(none)");
    abort();
}

/* The promises of a loaded case (case.h, docs/CASEFILE.md). */
static void check_contract(const gp_case *c) {
    gp_error err;
    if (gp_model_validate(&c->model, &err) != GP_OK)
        broken(err.message, c->text);
    double T = gp_model_period(&c->model);
    if (!(isfinite(T) && T > 0))
        broken("period not finite and positive", c->text);
    if (!(isfinite(c->noise.D) && c->noise.D > 0 && isfinite(c->noise.given_value)))
        broken("noise intensity not finite and positive", c->text);
    if (!(isfinite(c->initial.mean_x) && isfinite(c->initial.mean_v) &&
          isfinite(c->initial.var_x) && c->initial.var_x > 0 && isfinite(c->initial.var_v) &&
          c->initial.var_v > 0))
        broken("initial Gaussian not finite with positive variances", c->text);
    const gp_axis *ax[2] = {&c->grid.x, &c->grid.v};
    for (int k = 0; k < 2; k++)
        if (!(isfinite(ax[k]->lo) && isfinite(ax[k]->hi) && ax[k]->lo < ax[k]->hi &&
              ax[k]->cells >= 1))
            broken("grid axis not a finite interval with cells", c->text);
    if (c->grid.points < 1)
        broken("grid points < 1", c->text);
    if (!(isfinite(c->time.dt) && c->time.dt > 0 && isfinite(c->time.start) &&
          isfinite(c->time.end) && c->time.end > c->time.start))
        broken("time step or interval not finite and positive", c->text);
    if (c->time.n_output < 1 || c->time.n_output > GP_CASE_MAX_OUTPUTS)
        broken("number of output times out of range", c->text);
    for (int i = 0; i < c->time.n_output; i++) {
        double t = c->time.output[i];
        if (!(t >= c->time.start && t <= c->time.end))
            broken("output time outside [start, end]", c->text);
        if (i > 0 && !(t > c->time.output[i - 1]))
            broken("output times not strictly ascending", c->text);
    }
    if (!(isfinite(c->pi.truncation) && c->pi.truncation > 0))
        broken("truncation not finite and positive", c->text);
    if (!(c->mc.samples >= 1 && isfinite(c->mc.dt) && c->mc.dt > 0))
        broken("Monte Carlo samples or step", c->text);
    if (!(c->basin.nx >= 1 && c->basin.nv >= 1 && c->basin.max_periods >= 1 &&
          isfinite(c->basin.tol) && c->basin.tol > 0))
        broken("basin settings", c->text);
    if (!(c->display.nx >= 1 && c->display.nv >= 1))
        broken("display grid", c->text);
    if (!c->text)
        broken("no canonical text", NULL);
}

/* The canonical text reads back as the same case (fit provenance aside). */
static void check_round_trip(const gp_case *a) {
    gp_case b;
    gp_error err;
    gp_error_clear(&err);
    if (gp_case_parse(a->text, "fuzz.ini", 0, NULL, &b, &err) != GP_OK) {
        fprintf(stderr, "fuzz_case: canonical text refused: %s\n", err.message);
        broken("canonical text does not load", a->text);
    }
    int same = !memcmp(&a->model, &b.model, sizeof a->model) &&
               !memcmp(&a->noise, &b.noise, sizeof a->noise) &&
               !memcmp(&a->initial, &b.initial, sizeof a->initial) &&
               !memcmp(&a->grid, &b.grid, sizeof a->grid) &&
               !memcmp(&a->time, &b.time, sizeof a->time) &&
               !memcmp(&a->pi, &b.pi, sizeof a->pi) && !memcmp(&a->mc, &b.mc, sizeof a->mc) &&
               !memcmp(&a->basin, &b.basin, sizeof a->basin) &&
               !memcmp(&a->display, &b.display, sizeof a->display);
    if (!same)
        broken("canonical text loads as a different case", a->text);
    /* The keys and values (after the comment lines) are a fixed point. */
    const char *ka = strstr(a->text, "\n["), *kb = strstr(b.text, "\n[");
    if (!ka || !kb || strcmp(ka, kb))
        broken("canonical text is not a fixed point", a->text);
    gp_case_free(&b);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    /* A NUL-terminated copy: the pieces are then plain strings. */
    char *buf = malloc(size + 1);
    if (!buf)
        return 0;
    memcpy(buf, data, size);
    buf[size] = '\0';
    const char *set[MAX_SETS];
    int n_set = 0, set_newline = 0;
    size_t pos = strlen(buf) + 1;
    while (pos <= size && n_set < MAX_SETS) {
        set[n_set++] = buf + pos;
        set_newline |= strchr(buf + pos, '\n') != NULL;
        pos += strlen(buf + pos) + 1;
    }

    for (int i = 0; i < n_set; i++) {
        double t = NAN;
        gp_error err;
        gp_status st = gp_parse_time(set[i], 2.5, &t, &err);
        if (st == GP_OK && !isfinite(t))
            broken("gp_parse_time accepted a time that is not finite", set[i]);
        if (st != GP_OK && (st != GP_ERR_INVALID || !err.message[0]))
            broken("gp_parse_time failed without a message", set[i]);
    }

    gp_case c;
    gp_error err;
    gp_error_clear(&err);
    gp_status st = gp_case_parse(buf, "fuzz.ini", n_set, set, &c, &err);
    if (st == GP_OK) {
        check_contract(&c);
        check_round_trip(&c);
        gp_case_free(&c);
    } else {
        if (st != GP_ERR_CASE && st != GP_ERR_NOMEM)
            broken("a bad case gave a status other than GP_ERR_CASE", buf);
        if (!err.message[0])
            broken("a bad case gave no message", buf);
        /* one line, unless an override itself spans lines (it is quoted in the message) */
        if (!set_newline && strchr(err.message, '\n'))
            broken("a bad case gave a message of several lines", buf);
        if (c.text != NULL)
            broken("a refused case keeps a canonical text", buf);
    }
    free(buf);
    return 0;
}
