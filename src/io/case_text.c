/* The canonical text of a case: every section and key with its effective value
 * (numbers in the shortest of %.15g, %.16g, %.17g that reads back as the same double),
 * in the order of the key table (gp_case_keys: sections sorted by name). It is dimensionless and loadable: a case read from it is the
 * same case. Results keep it as an attribute; `gearpi convert` prints it. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/reliability.h"
#include "io/case_excitation.h"
#include "io/case_impl.h"

typedef struct {
    char *s;
    size_t n, cap;
    int failed;
} text_buf;

static void put(text_buf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

static void put(text_buf *b, const char *fmt, ...) {
    if (b->failed)
        return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int m = vsnprintf(b->s + b->n, b->cap - b->n, fmt, ap);
        va_end(ap);
        if (m < 0) {
            b->failed = 1;
            return;
        }
        if ((size_t)m < b->cap - b->n) {
            b->n += (size_t)m;
            return;
        }
        size_t cap = 2 * b->cap + (size_t)m + 1;
        char *s = realloc(b->s, cap);
        if (!s) {
            b->failed = 1;
            return;
        }
        b->s = s;
        b->cap = cap;
    }
}

/* The shortest of %.15g, %.16g, %.17g that reads back as the same double. */
static void num(text_buf *b, double x) {
    char buf[40];
    for (int digits = 15; digits <= 17; digits++) {
        snprintf(buf, sizeof buf, "%.*g", digits, x);
        if (strtod(buf, NULL) == x)
            break;
    }
    put(b, "%s", buf);
}

static void key_num(text_buf *b, const char *key, double x) {
    put(b, "%s = ", key);
    num(b, x);
    put(b, "\n");
}

/* [noise]: the intensity as given; an S0 shows the D it means as a comment. */
static void write_noise(text_buf *b, const gp_case *c) {
    if (gp_model_is_nd(&c->model)) { /* the N x N intensity of a d-dimensional model */
        put(b, "D = ");
        for (int i = 0; i < c->nd.dof * c->nd.dof; i++) {
            put(b, "%s", i ? ", " : "");
            num(b, c->nd.D[i]);
        }
        put(b, "\n");
        return;
    }
    if (c->noise.given == GP_NOISE_GIVEN_S0) {
        put(b, "; D = 2 pi S0 = ");
        num(b, c->noise.D);
        put(b, "\n");
        key_num(b, "S0", c->noise.given_value);
    } else {
        key_num(b, "D", c->noise.D);
    }    if (c->nd.ou) {
        put(b, "type = ou\n");
        key_num(b, "lambda", c->nd.lambda);
    }
}

/* time.output: 4 a line, so that lines stay short for the reader. */
static void write_outputs(text_buf *b, const gp_case *c) {
    put(b, "output = ");
    for (int i = 0; i < c->time.n_output; i++) {
        put(b, "%s", i == 0 ? "" : (i % 4 ? ", " : ",\n    "));
        num(b, c->time.output[i]);
    }
    put(b, "\n");
}

/* Choice i of a row: its registry's name, or the i-th of its '|' list. */
static void put_choice(text_buf *b, const gp_case_key *k, int i) {
    if (k->registry) {
        const char *name = k->registry(i);
        put(b, "%s", name ? name : "?");
        return;
    }
    const char *p = k->choices;
    for (int j = 0; p && j < i; j++)
        if ((p = strchr(p, '|')) != NULL)
            p++;
    put(b, "%.*s", p ? (int)strcspn(p, "|") : 1, p ? p : "?");
}

/* Is the value of a GP_CASE_KEY_WRITE_SET key unset (0, inactive)? */
static int unset(const gp_case_key *k, const void *field) {
    switch (k->type) {
    case GP_CASE_KEY_NUMBER:
    case GP_CASE_KEY_TIME:
        return *(const double *)field == 0;
    case GP_CASE_KEY_COUNT:
        return (k->flags & GP_CASE_KEY_LONG) ? *(const long *)field == 0
                                             : *(const int *)field == 0;
    case GP_CASE_KEY_FLAG:
    case GP_CASE_KEY_CHOICE:
        return *(const int *)field == 0;
    case GP_CASE_KEY_REGION:
        return !((const gp_absorb *)field)->active;
    case GP_CASE_KEY_AXIS:
        return ((const gp_axis *)field)->cells == 0;
    default:
        return 0;
    }
}

/* "key = value" of one row from its field of c. */
static void write_key(text_buf *b, const gp_case_key *k, const gp_case *c) {
    const void *f = (k->flags & GP_CASE_KEY_IN_MODEL) ? (const char *)&c->model + k->field
                                                      : (const char *)c + k->field;
    if (!strcmp(k->section, "noise")) { /* D or S0, as given: the D row writes it */
        if (!strcmp(k->key, "D"))
            write_noise(b, c);
        return;
    }
    if (k->type == GP_CASE_KEY_TIMES) {
        write_outputs(b, c);
        return;
    }
    if ((k->flags & GP_CASE_KEY_WRITE_SET) && unset(k, f))
        return; /* only when set: other cases keep their text */
    put(b, "%s = ", k->key);
    switch (k->type) {
    case GP_CASE_KEY_NUMBER:
    case GP_CASE_KEY_TIME:
        num(b, *(const double *)f);
        break;
    case GP_CASE_KEY_COUNT:
        put(b, "%ld", (k->flags & GP_CASE_KEY_LONG) ? *(const long *)f : (long)*(const int *)f);
        break;
    case GP_CASE_KEY_FLAG:
        put(b, "%s", *(const int *)f ? "on" : "off");
        break;
    case GP_CASE_KEY_CHOICE:
        if (k->flags & GP_CASE_KEY_NAME)
            put(b, "%s", (const char *)f);
        else
            put_choice(b, k, *(const int *)f);
        break;
    case GP_CASE_KEY_NUMBERS:
        if (gp_case_is_nd(c) && !strcmp(k->section, "initial"))
            f = !strcmp(k->key, "mean") ? (const void *)c->nd.mean : (const void *)c->nd.var;
        for (int i = 0; i < gp_case_list_items(c, k); i++) {
            put(b, "%s", i ? ", " : "");
            num(b, ((const double *)f)[i]);
        }
        break;
    case GP_CASE_KEY_AXIS: {
        const gp_axis *a = f;
        num(b, a->lo);
        put(b, ", ");
        num(b, a->hi);
        put(b, ", %d", a->cells);
        break;
    }
    case GP_CASE_KEY_REGION: {
        char region[64];
        gp_absorb_format(f, region, sizeof region);
        put(b, "%s", region);
        break;
    }
    case GP_CASE_KEY_SEED:
        put(b, "%llu", *(const unsigned long long *)f);
        break;
    case GP_CASE_KEY_TIMES:
    case GP_CASE_KEY_FILE:
        break;
    }
    put(b, "\n");
}

/* [model]: the model's own rows (sorted by key) with the type among them in its place. */
static void write_model(text_buf *b, const gp_case_key *type, const gp_case *c) {
    const gp_model_info *m = gp_model_info_at((int)c->model.type);
    int i = 0;
    for (; m && i < m->n_keys && strcmp(m->keys[i].key, "type") < 0; i++)
        if (m->keys[i].field >= 0 && !(m->keys[i].flags & GP_CASE_KEY_NOT_WRITTEN) &&
            !gp_case_excitation_unwritten(&c->model, &m->keys[i]))
            write_key(b, &m->keys[i], c);
    write_key(b, type, c);
    for (; m && i < m->n_keys; i++)
        if (m->keys[i].field >= 0 && !(m->keys[i].flags & GP_CASE_KEY_NOT_WRITTEN) &&
            !gp_case_excitation_unwritten(&c->model, &m->keys[i]))
            write_key(b, &m->keys[i], c);
    char *exc = gp_case_excitation_text(&c->model); /* lists and tables (docs/MODELS.md §8.4) */
    if (!exc)
        b->failed = 1;
    else
        put(b, "%s", exc);
    free(exc);
}

gp_status gp_case_format(const gp_case *c, const char *comments, char **out, gp_error *err) {
    text_buf b = {malloc(4096), 0, 4096, 0};
    if (!b.s)
        return gp_error_set(err, GP_ERR_NOMEM, "out of memory for the case text");
    b.s[0] = '\0';
    if (comments)
        put(&b, "%s", comments);
    int n;
    const gp_case_key *keys = gp_case_keys(&n); /* in the order of the text */
    const char *section = NULL;                 /* the header written last */
    for (int i = 0; i < n; i++) {
        const gp_case_key *k = &keys[i];
        if ((k->flags & GP_CASE_KEY_NOT_WRITTEN) || k->field < 0 ||
            !(k->models & (1u << c->model.type)))
            continue;
        size_t before = b.n;
        int header = !section || strcmp(section, k->section);
        if (header)
            put(&b, "\n[%s]\n", k->section);
        size_t after_header = b.n;
        if (!strcmp(k->section, "model") && !strcmp(k->key, "type"))
            write_model(&b, k, c);
        else
            write_key(&b, k, c);
        if (header && b.n == after_header)
            b.n = before, b.s[b.n] = '\0'; /* nothing written: no header (a section of
                                              keys written only when set) */
        else if (header)
            section = k->section;
    }
    if (b.failed) {
        free(b.s);
        return gp_error_set(err, GP_ERR_NOMEM, "out of memory for the case text");
    }
    *out = b.s;
    return GP_OK;
}
