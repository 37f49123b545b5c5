/* A whole sweep in memory (sweep.h, gp_sweep_data): the identity of the sweep (case text,
 * overrides, options, values) and, per point, its record, flags, status (a failed point's
 * message) and cost; per row the
 * deterministic branches in both directions. The HDF5 file holds exactly this. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/sweep.h"

static char *dup_text(const char *s) {
    if (!s)
        s = "";
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d)
        memcpy(d, s, n);
    return d;
}

gp_status gp_sweep_data_init(gp_sweep_data *d, const gp_sweep_spec *spec, const char *version,
                             const char *case_name, const char *case_text, const char *sets,
                             gp_error *err) {
    memset(d, 0, sizeof *d);
    snprintf(d->version, sizeof d->version, "%s", version ? version : "");
    d->spec = *spec;
    d->spec.values[0] = d->spec.values[1] = NULL;
    d->spec.n_values[0] = d->spec.n_values[1] = 0;
    int ok = 1;
    for (int k = 0; k < GP_SWEEP_MAX_PARAMS && ok; k++) {
        if (spec->n_values[k] < 1)
            continue;
        d->spec.values[k] = malloc((size_t)spec->n_values[k] * sizeof(double));
        ok = d->spec.values[k] != NULL;
        if (ok) {
            memcpy(d->spec.values[k], spec->values[k], (size_t)spec->n_values[k] * sizeof(double));
            d->spec.n_values[k] = spec->n_values[k];
        }
    }
    d->case_name = dup_text(case_name);
    d->case_text = dup_text(case_text);
    d->sets = dup_text(sets);
    d->spec_text = gp_sweep_spec_format(spec);
    d->n_points = gp_sweep_n_points(spec);
    d->n_rows = spec->n_params > 1 ? spec->n_values[1] : 1;
    long n = d->n_points > 0 ? d->n_points : 1;
    size_t det = (size_t)d->n_rows * (size_t)(spec->n_values[0] > 0 ? spec->n_values[0] : 1) *
                 GP_SWEEP_MAX_BRANCHES * GP_SWEEP_DET_COUNT;
    d->record = malloc((size_t)n * GP_SWEEP_REC_COUNT * sizeof *d->record);
    d->done = calloc((size_t)n, sizeof *d->done);
    d->status = calloc((size_t)n, sizeof *d->status);
    d->message = calloc((size_t)n, sizeof *d->message);
    d->evaluations = calloc((size_t)n, sizeof *d->evaluations);
    d->rank = calloc((size_t)n, sizeof *d->rank);
    d->cost = calloc((size_t)n, sizeof *d->cost);
    d->det_done = calloc((size_t)d->n_rows, sizeof *d->det_done);
    d->det_up = calloc(det, sizeof *d->det_up);
    d->det_down = calloc(det, sizeof *d->det_down);
    if (!ok || !d->case_name || !d->case_text || !d->sets || !d->spec_text || !d->record ||
        !d->done || !d->status || !d->message || !d->evaluations || !d->rank || !d->cost || !d->det_done || !d->det_up ||
        !d->det_down) {
        gp_sweep_data_free(d);
        return gp_error_set(err, GP_ERR_NOMEM, "sweep of %ld points: out of memory", n);
    }
    for (size_t i = 0; i < (size_t)n * GP_SWEEP_REC_COUNT; i++)
        d->record[i] = NAN;
    return GP_OK;
}

void gp_sweep_data_free(gp_sweep_data *d) {
    if (!d)
        return;
    gp_sweep_spec_free(&d->spec);
    free(d->case_name);
    free(d->case_text);
    free(d->sets);
    free(d->spec_text);
    free(d->record);
    free(d->done);
    free(d->status);
    for (long i = 0; d->message && i < d->n_points; i++)
        free(d->message[i]);
    free(d->message);
    free(d->evaluations);
    free(d->rank);
    free(d->cost);
    free(d->det_done);
    free(d->det_up);
    free(d->det_down);
    memset(d, 0, sizeof *d);
}

gp_status gp_sweep_data_fail(gp_sweep_data *d, long index, gp_status status,
                             const char *message, gp_error *err) {
    if (index < 0 || index >= d->n_points || status == GP_OK)
        return gp_error_set(err, GP_ERR_INVALID, "sweep: cannot mark point %ld of %ld failed",
                            index, d->n_points);
    char *m = dup_text(message);
    if (!m)
        return gp_error_set(err, GP_ERR_NOMEM, "sweep: out of memory");
    free(d->message[index]);
    d->message[index] = m;
    d->done[index] = 1;
    d->status[index] = (int)status;
    for (int k = 0; k < GP_SWEEP_REC_COUNT; k++)
        d->record[index * GP_SWEEP_REC_COUNT + k] = NAN;
    return GP_OK;
}

long gp_sweep_data_failed(const gp_sweep_data *d, long *first) {
    long n = 0;
    if (first)
        *first = -1;
    for (long i = 0; i < d->n_points; i++)
        if (d->done[i] && d->status[i] != GP_OK) {
            if (n++ == 0 && first)
                *first = i;
        }
    return n;
}

int gp_sweep_data_same(const gp_sweep_data *a, const gp_sweep_data *b, char *why, int n_why) {
    const char *what = NULL;
    if (strcmp(a->case_text, b->case_text))
        what = "the case differs";
    else if (strcmp(a->sets, b->sets))
        what = "the --set overrides differ";
    else if (strcmp(a->spec_text, b->spec_text))
        what = "the sweep options differ";
    else if (a->spec.n_params != b->spec.n_params)
        what = "the number of parameters differs";
    else
        for (int k = 0; k < a->spec.n_params && !what; k++) {
            if (a->spec.n_values[k] != b->spec.n_values[k] ||
                memcmp(a->spec.values[k], b->spec.values[k],
                       (size_t)a->spec.n_values[k] * sizeof(double)))
                what = "the parameter values differ";
        }
    if (!what && strcmp(a->version, b->version))
        what = "it was started by another program version";
    if (what && why && n_why > 0)
        snprintf(why, (size_t)n_why, "%s", what);
    return what == NULL;
}
