/* The sweep of a case file for gearpi sweep and gearpi bifurcation (sweep_read.h). */
#include "cli/sweep_read.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CASE_TEXT_MAX ((size_t)16 << 20)

/* The whole text of a file (malloc'ed), or NULL with the reason in err. */
static char *read_text(const char *path, gp_error *err) {
    FILE *f = fopen(path, "rb");
    if (!f) {
        gp_error_set(err, GP_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
        return NULL;
    }
    size_t cap = 8192, n = 0;
    char *t = malloc(cap);
    while (t) {
        n += fread(t + n, 1, cap - n - 1, f);
        if (n < cap - 1)
            break;
        if (cap >= CASE_TEXT_MAX) {
            gp_error_set(err, GP_ERR_IO, "%s: larger than 16 MiB, not a case file", path);
            free(t);
            fclose(f);
            return NULL;
        }
        char *m = realloc(t, 2 * cap);
        if (!m) {
            free(t);
            t = NULL;
            break;
        }
        t = m;
        cap *= 2;
    }
    int bad = ferror(f);
    fclose(f);
    if (!t) {
        gp_error_set(err, GP_ERR_NOMEM, "%s: out of memory reading the file", path);
        return NULL;
    }
    if (bad) {
        gp_error_set(err, GP_ERR_IO, "%s: cannot read", path);
        free(t);
        return NULL;
    }
    t[n] = '\0';
    return t;
}

gp_status gp_cli_sweep_read(const char *path, const char *const *sets, int n_sets,
                            gp_sweep_spec *spec, char **rest, gp_error *err) {
    *rest = NULL;
    gp_sweep_spec_default(spec);
    char *text = read_text(path, err);
    if (!text)
        return err->status;
    gp_status st = gp_sweep_split_text(text, path, spec, rest, err);
    free(text);
    for (int i = 0; st == GP_OK && i < n_sets; i++) {
        char key[GP_SWEEP_KEY_MAX];
        const char *eq = strchr(sets[i], '=');
        if (!eq || eq == sets[i] || (size_t)(eq - sets[i]) >= sizeof key) {
            st = gp_error_set(err, GP_ERR_CASE, "--set 'sweep.%s': expected sweep.key=value",
                              sets[i]);
            break;
        }
        memcpy(key, sets[i], (size_t)(eq - sets[i]));
        key[eq - sets[i]] = '\0';
        st = gp_sweep_spec_set(spec, key, eq + 1, err);
        if (st != GP_OK)
            gp_error_prefix(err, "--set");
    }
    if (st == GP_OK)
        st = gp_sweep_spec_check(spec, err);
    if (st != GP_OK) {
        free(*rest);
        *rest = NULL;
    }
    return st;
}
