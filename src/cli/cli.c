/* Shared helpers of the subcommands (see cli.h). */
#include "cli/cli.h"

#include "gearpi/h5.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int gp_cli_add_set(gp_cli_sets *sets, const char *item) {
    if (sets->n >= GP_CLI_MAX_SET) {
        fprintf(stderr, "gearpi: too many --set options (at most %d)\n", GP_CLI_MAX_SET);
        return -1;
    }
    sets->items[sets->n++] = item;
    return 0;
}

int gp_cli_load_case(const char *cmd, const char *path, const gp_cli_sets *sets, gp_case *c) {
    gp_error err;
    gp_error_clear(&err);
    if (gp_case_load(path, sets->n, sets->items, c, &err) != GP_OK)
        return gp_cli_fail(cmd, &err);
    /* a d-dimensional model (docs/MODELS.md §8) has no (x, v) plane: only the runs and the
     * case's own commands take it */
    if (gp_case_is_nd(c) && strcmp(cmd, "pi") && strcmp(cmd, "mc") &&
        strcmp(cmd, "case") && strcmp(cmd, "convert") && strcmp(cmd, "lyapunov") &&
        strcmp(cmd, "det") && strcmp(cmd, "bifurcation") &&
        strcmp(cmd, "basin")) {
        fprintf(stderr, "gearpi %s: %s: model type %s has a state of dimension %d, not (x, v): "
                "gearpi pi and gearpi mc run it (docs/NDIM.md)\n", cmd, path,
                gp_model_type_name(c->model.type), c->nd.d);
        gp_case_free(c);
        return 1;
    }
    return 0;
}

int gp_cli_fail(const char *cmd, const gp_error *err) {
    fprintf(stderr, "gearpi %s: %s\n", cmd, err->message[0] ? err->message : gp_status_string(err->status));
    return 1;
}

int gp_cli_write_result(const char *cmd, gp_result *r, const gp_case *cs, const char *path,
                        const char *ckpath) {
    gp_error err;
    gp_error_clear(&err);
    snprintf(r->noise_given, sizeof r->noise_given, "%s",
             cs->noise.given == GP_NOISE_GIVEN_S0 ? "S0" : "D");
    r->noise_given_value = cs->noise.given_value;
    r->has_physical = cs->physical.given;
    if (cs->physical.given)
        r->physical = cs->physical.scales;
    r->case_text = cs->text ? strdup(cs->text) : NULL;
    if (cs->text && !r->case_text) {
        gp_error_set(&err, GP_ERR_NOMEM, "out of memory");
        return gp_cli_fail(cmd, &err);
    }
    if (gp_result_write_h5(r, path, &err) != GP_OK)
        return gp_cli_fail(cmd, &err);
    if (ckpath && access(ckpath, F_OK) == 0 && unlink(ckpath) != 0)
        fprintf(stderr, "gearpi %s: warning: cannot remove the checkpoint %s: %s\n", cmd, ckpath,
                strerror(errno));
    return 0;
}

int gp_cli_parse_units(const char *cmd, const char *text) {
    if (!strcmp(text, "dimensionless"))
        return 0;
    if (!strcmp(text, "physical"))
        return 1;
    fprintf(stderr, "gearpi %s: --units %s: choose dimensionless or physical\n", cmd, text);
    return -1;
}

int gp_cli_usage_exit(int opt, void (*usage)(FILE *)) {
    usage(opt == 'h' ? stdout : stderr);
    return opt == 'h' ? 0 : 2;
}

int gp_cli_set_or_exit(int opt, int set_code, const char *arg, gp_cli_sets *sets,
                       void (*usage)(FILE *), int *status) {
    if (opt != set_code) {
        *status = gp_cli_usage_exit(opt, usage);
        return 1;
    }
    *status = gp_cli_add_set(sets, arg) ? 2 : 0;
    return *status != 0;
}

int gp_cli_parse_whole(const char *cmd, const char *name, const char *text, long lo, long hi,
                       long *out) {
    char *e;
    errno = 0;
    long v = strtol(text, &e, 10);
    if (e == text || *e || errno || v < lo || v > hi) {
        fprintf(stderr, "gearpi %s: --%s %s: need a whole number %ld..%ld\n", cmd, name, text, lo,
                hi);
        return -1;
    }
    *out = v;
    return 0;
}

int gp_cli_parse_numbers(const char *text, int n, double *out) {
    const char *p = text;
    for (int i = 0; i < n; i++) {
        char *end;
        errno = 0;
        out[i] = strtod(p, &end);
        if (end == p || errno || !isfinite(out[i]))
            return -1;
        p = end;
        while (*p == ' ')
            p++;
        if (i + 1 < n) {
            if (*p != ',')
                return -1;
            p++;
        }
    }
    return *p ? -1 : 0;
}

int gp_cli_parse_state(const char *text, double *x, double *v) {
    char *end;
    errno = 0;
    *x = strtod(text, &end);
    if (end == text || *end != ',' || errno)
        return -1;
    const char *second = end + 1;
    *v = strtod(second, &end);
    if (end == second || *end != '\0' || errno || !isfinite(*x) || !isfinite(*v))
        return -1;
    return 0;
}

int gp_cli_operands(const char *cmd, int got, int want, const char *what,
                    void (*usage)(FILE *)) {
    if (got == want)
        return 0;
    fprintf(stderr, "gearpi %s: expected %s (got %d arguments)\n", cmd, what, got);
    usage(stderr);
    return 2;
}

int gp_cli_stderr_is_tty(void) { return isatty(STDERR_FILENO); }

int gp_cli_make_dirs(const char *dir) {
    char path[4096];
    size_t len = strlen(dir);
    if (len == 0 || len >= sizeof path) {
        errno = ENAMETOOLONG;
        return -1;
    }
    memcpy(path, dir, len + 1);
    for (size_t i = 1; i <= len; i++) {
        if (path[i] == '/' || path[i] == '\0') {
            char c = path[i];
            path[i] = '\0';
            if (mkdir(path, 0777) != 0 && errno != EEXIST)
                return -1;
            path[i] = c;
        }
    }
    struct stat sb;
    if (stat(dir, &sb) != 0)
        return -1;
    if (!S_ISDIR(sb.st_mode)) {
        errno = ENOTDIR;
        return -1;
    }
    return 0;
}

int gp_cli_out_open(const char *who, gp_cli_out_file *o, const char *dir, const char *name) {
    snprintf(o->path, sizeof o->path, "%s/%s", dir, name);
    snprintf(o->tmp, sizeof o->tmp, "%s.tmp", o->path);
    o->f = fopen(o->tmp, "w");
    if (!o->f) {
        fprintf(stderr, "%s: cannot write %s: %s\n", who, o->tmp, strerror(errno));
        return -1;
    }
    return 0;
}

int gp_cli_out_commit(const char *who, gp_cli_out_file *o) {
    int bad = ferror(o->f);
    if (fclose(o->f) != 0)
        bad = 1;
    o->f = NULL;
    if (bad || rename(o->tmp, o->path) != 0) {
        fprintf(stderr, "%s: cannot write %s: %s\n", who, o->path, strerror(errno));
        remove(o->tmp);
        return -1;
    }
    return 0;
}

void gp_cli_out_abandon(gp_cli_out_file *o) {
    if (o->f) {
        fclose(o->f);
        o->f = NULL;
        remove(o->tmp);
    }
}
