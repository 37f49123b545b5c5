/* The values of a case's entries and the reading of one key by its row of the key table
 * (case_reader.h): numbers, whole numbers, flags, times, lists, axes, choices, regions and
 * seeds, each checked against the row's range, with messages that name the file, the line
 * (or the override) and the key. */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "gearpi/reliability.h"
#include "io/case_reader.h"

/* ---- messages and lookup ------------------------------------------------------------ */

gp_status gp_case_bad(gp_case_reader *r, const gp_case_entry *e, const char *fmt, ...) {
    char where[1200], msg[GP_ERROR_MESSAGE_MAX];
    gp_case_where(&r->es, e, where, sizeof where);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return gp_error_set(r->err, GP_ERR_CASE, "%s: %s.%s: %s", where, e->section, e->spelled, msg);
}

gp_status gp_case_missing(gp_case_reader *r, const char *section, const char *key,
                          const char *why) {
    return gp_error_set(r->err, GP_ERR_CASE, "%s: %s.%s: missing (%s)", r->es.file, section, key,
                        why);
}

gp_case_entry *gp_case_find(gp_case_reader *r, const char *section, const char *key) {
    for (int i = 0; i < r->es.n; i++) {
        gp_case_entry *e = &r->es.e[i];
        if (!strcmp(e->section, section) && !strcasecmp(e->key, key)) {
            e->used = 1;
            return e;
        }
    }
    return NULL;
}

/* ---- plain values ------------------------------------------------------------------- */

/* Parse one number (all of s, blanks around allowed); 0 ok, 1 not a number, 2 not finite. */
static int parse_number(const char *s, double *x) {
    while (isspace((unsigned char)*s))
        s++;
    if (!*s)
        return 1;
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s)
        return 1;
    while (isspace((unsigned char)*end))
        end++;
    if (*end)
        return 1;
    if (!isfinite(v))
        return 2;
    *x = v;
    return 0;
}

int gp_case_split_list(const char *value, char *buf, size_t bufsize, char **items, int max) {
    snprintf(buf, bufsize, "%s", value);
    int n = 0;
    char *p = buf;
    for (;;) {
        char *comma = strchr(p, ',');
        if (comma)
            *comma = '\0';
        if (n == max)
            return -1;
        items[n++] = p;
        if (!comma)
            break;
        p = comma + 1;
    }
    return n;
}

gp_status gp_case_value_number(gp_case_reader *r, const gp_case_entry *e, const char *text,
                               double *x) {
    int rc = parse_number(text, x);
    if (rc == 1)
        return gp_case_bad(r, e, "'%s' is not a number", text);
    if (rc == 2)
        return gp_case_bad(r, e, "'%s' is not a finite number (NaN and Inf are not allowed)",
                           text);
    return GP_OK;
}

gp_status gp_case_value_int(gp_case_reader *r, const gp_case_entry *e, const char *text,
                            long lo, long hi, long *out) {
    double x;
    gp_status st = gp_case_value_number(r, e, text, &x);
    if (st != GP_OK)
        return st;
    if (x != floor(x))
        return gp_case_bad(r, e, "'%s' is not a whole number", text);
    if (x < (double)lo || x > (double)hi)
        return gp_case_bad(r, e, "%s is out of range [%ld, %ld]", text, lo, hi);
    *out = (long)x;
    return GP_OK;
}

gp_status gp_case_value_time(gp_case_reader *r, const gp_case_entry *e, const char *text,
                             double period, double *t) {
    gp_error terr;
    if (gp_parse_time(text, period, t, &terr) != GP_OK)
        return gp_case_bad(r, e, "%s", terr.message);
    return GP_OK;
}

static gp_status value_flag(gp_case_reader *r, const gp_case_entry *e, int *out) {
    static const char *const yes[] = {"on", "yes", "true", "1"},
                             *const no[] = {"off", "no", "false", "0"};
    for (int i = 0; i < 4; i++) {
        if (!strcasecmp(e->value, yes[i])) {
            *out = 1;
            return GP_OK;
        }
        if (!strcasecmp(e->value, no[i])) {
            *out = 0;
            return GP_OK;
        }
    }
    return gp_case_bad(r, e, "'%s' is not on or off", e->value);
}

/* Choice i of a row (its list or its registry) into buf; NULL past the end. */
static const char *choice_at(const gp_case_key *k, int i, char *buf, size_t n) {
    if (k->registry)
        return k->registry(i);
    const char *p = k->choices;
    for (int j = 0; p && j < i; j++) {
        p = strchr(p, '|');
        if (p)
            p++;
    }
    if (!p || !*p)
        return NULL;
    size_t len = strcspn(p, "|");
    snprintf(buf, n, "%.*s", (int)len, p);
    return buf;
}

static gp_status value_choice(gp_case_reader *r, const gp_case_entry *e, const gp_case_key *k,
                              int *out) {
    char buf[64], names[512] = "";
    const char *name;
    int n = 0;
    for (; (name = choice_at(k, n, buf, sizeof buf)) != NULL; n++)
        if (!strcasecmp(e->value, name)) {
            *out = n;
            return GP_OK;
        }
    if (k->out_of_range)
        return gp_case_bad(r, e, "'%s' is not %s", e->value, k->out_of_range);
    for (int i = 0; i < n; i++) /* "a, b or c" */
        snprintf(names + strlen(names), sizeof names - strlen(names), "%s%s",
                 i == 0 ? "" : (i == n - 1 ? " or " : ", "), choice_at(k, i, buf, sizeof buf));
    return gp_case_bad(r, e, "'%s' is not %s", e->value, names);
}

static gp_status value_numbers(gp_case_reader *r, const gp_case_entry *e, int items,
                               double *x) {
    char buf[1024], *item[GP_CASE_MAX_OUTPUTS + 1];
    int n = gp_case_split_list(e->value, buf, sizeof buf, item, items + 1);
    if (n != items) {
        if (items == 2)
            return gp_case_bad(r, e, "expected two numbers separated by a comma, got '%s'",
                               e->value);
        return gp_case_bad(r, e, "expected %d numbers separated by commas, got '%s'", items,
                           e->value);
    }
    for (int i = 0; i < n; i++) {
        gp_status st = gp_case_value_number(r, e, item[i], &x[i]);
        if (st != GP_OK)
            return st;
    }
    return GP_OK;
}

static gp_status value_axis(gp_case_reader *r, const gp_case_entry *e, gp_axis *a) {
    char buf[1024], *items[4];
    int n = gp_case_split_list(e->value, buf, sizeof buf, items, 4);
    if (n != 3)
        return gp_case_bad(r, e, "expected lo, hi, cells, got '%s'", e->value);
    gp_status st;
    long cells = 0;
    if ((st = gp_case_value_number(r, e, items[0], &a->lo)) != GP_OK ||
        (st = gp_case_value_number(r, e, items[1], &a->hi)) != GP_OK)
        return st;
    if ((st = gp_case_value_int(r, e, items[2], 1, 1000000, &cells)) != GP_OK)
        return st;
    if (!(a->lo < a->hi))
        return gp_case_bad(r, e, "lo = %.15g must be below hi = %.15g", a->lo, a->hi);
    a->cells = (int)cells;
    return GP_OK;
}

static gp_status value_seed(gp_case_reader *r, const gp_case_entry *e, unsigned long long *out) {
    const char *s = e->value;
    char *end;
    errno = 0;
    unsigned long long seed = strtoull(s, &end, 10);
    while (isspace((unsigned char)*end))
        end++;
    if (!isdigit((unsigned char)s[0]) || *end || errno == ERANGE)
        return gp_case_bad(r, e, "'%s' is not a seed (a whole number 0 .. 2^64-1)", s);
    *out = seed;
    return GP_OK;
}

/* Outside the row's range? (no range: lo >= hi) */
static int out_of_range(const gp_case_key *k, double x) {
    if (!(k->lo < k->hi))
        return 0;
    int below = (k->flags & GP_CASE_KEY_LO_OPEN) ? !(x > k->lo) : !(x >= k->lo);
    int above = (k->flags & GP_CASE_KEY_HI_OPEN) ? !(x < k->hi) : !(x <= k->hi);
    return below || above;
}

/* ---- one key by its row ------------------------------------------------------------- */

static void store_default(const gp_case_key *k, void *field, double def) {
    switch (k->type) {
    case GP_CASE_KEY_NUMBER:
    case GP_CASE_KEY_TIME:
        *(double *)field = def;
        break;
    case GP_CASE_KEY_COUNT:
        if (k->flags & GP_CASE_KEY_LONG)
            *(long *)field = (long)def;
        else
            *(int *)field = (int)def;
        break;
    case GP_CASE_KEY_FLAG:
    case GP_CASE_KEY_CHOICE:
        *(int *)field = (int)def;
        break;
    case GP_CASE_KEY_REGION:
        memset(field, 0, sizeof(gp_absorb)); /* inactive */
        break;
    case GP_CASE_KEY_SEED:
        *(unsigned long long *)field = (unsigned long long)def;
        break;
    case GP_CASE_KEY_FILE:
        break; /* read by hand */
    case GP_CASE_KEY_NUMBERS:
    case GP_CASE_KEY_AXIS:
    case GP_CASE_KEY_TIMES:
        break; /* required, or read by hand */
    }
}

gp_status gp_case_read_key(gp_case_reader *r, const gp_case_key *k, gp_case *c,
                           double period, double def, const char *why) {
    gp_case_entry *e = gp_case_find(r, k->section, k->key);
    void *field = k->field < 0 ? NULL
                  : (k->flags & GP_CASE_KEY_IN_MODEL)
                      ? (char *)&c->model + k->field
                      : (char *)c + k->field;
    if (!e) {
        if (k->flags & GP_CASE_KEY_REQUIRED)
            return gp_case_missing(r, k->section, k->key, why ? why : k->range);
        if (field)
            store_default(k, field, def);
        return GP_OK;
    }
    if (!field)
        return GP_OK;
    gp_status st = GP_OK;
    switch (k->type) {
    case GP_CASE_KEY_NUMBER:
    case GP_CASE_KEY_TIME: {
        double x = 0;
        st = k->type == GP_CASE_KEY_TIME ? gp_case_value_time(r, e, e->value, period, &x)
                                         : gp_case_value_number(r, e, e->value, &x);
        if (st != GP_OK)
            return st;
        if (out_of_range(k, x))
            return k->out_of_range ? gp_case_bad(r, e, "%s", k->out_of_range)
                                   : gp_case_bad(r, e, "%s is out of range %s", e->value,
                                                 k->range);
        *(double *)field = x;
        break;
    }
    case GP_CASE_KEY_COUNT: {
        long x = 0;
        if ((st = gp_case_value_int(r, e, e->value, (long)k->lo, (long)k->hi, &x)) != GP_OK)
            return st;
        if (k->flags & GP_CASE_KEY_LONG)
            *(long *)field = x;
        else
            *(int *)field = (int)x;
        break;
    }
    case GP_CASE_KEY_FLAG:
        st = value_flag(r, e, (int *)field);
        break;
    case GP_CASE_KEY_CHOICE:
        st = value_choice(r, e, k, (int *)field);
        break;
    case GP_CASE_KEY_NUMBERS:
        st = value_numbers(r, e, k->items, (double *)field);
        break;
    case GP_CASE_KEY_AXIS:
        st = value_axis(r, e, (gp_axis *)field);
        break;
    case GP_CASE_KEY_REGION: {
        gp_error pe;
        gp_error_clear(&pe);
        if (gp_absorb_parse(e->value, (gp_absorb *)field, &pe) != GP_OK)
            return gp_case_bad(r, e, "%s", pe.message);
        break;
    }
    case GP_CASE_KEY_SEED:
        st = value_seed(r, e, (unsigned long long *)field);
        break;
    case GP_CASE_KEY_TIMES:
    case GP_CASE_KEY_FILE:
        break; /* time.output, the excitation's tables: read by hand */
    }
    return st;
}

gp_status gp_case_read_plain(gp_case_reader *r, const char *section, gp_case *c,
                             double period) {
    int n;
    const gp_case_key *keys = gp_case_keys(&n);
    for (int i = 0; i < n; i++) {
        const gp_case_key *k = &keys[i];
        if (strcmp(k->section, section) || (k->flags & GP_CASE_KEY_CUSTOM) ||
            !(k->models & (1u << r->type)))
            continue;
        gp_status st = gp_case_read_key(r, k, c, period, k->def_value, NULL);
        if (st != GP_OK)
            return st;
    }
    return GP_OK;
}
