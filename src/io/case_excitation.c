/* The excitation keys of the case file (docs/MODELS.md §8.4, docs/EXCITATION.md) for the
 * smooth and piecewise models: the stiffness (the model's own, a Fourier series or a
 * table), the transmission error, the load harmonics. Lists of numbers of any length
 * (written on continuation lines), tables inline (`stiffness.points`, `te.points`) or in a
 * CSV file (`stiffness.table`, `te.table`: the io layer reads it here, the model holds the
 * numbers). load.base and gap.coast are plain rows (their model entries). */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "io/case_excitation.h"

#define TWO_PI 6.283185307179586476925286766559

/* The stiffness kind the case asks for: GP_STIFFNESS_* or -1 for a name that is not one. */
static int stiffness_kind(gp_case_reader *r) {
    gp_case_entry *e = gp_case_find(r, "model", "stiffness");
    if (!e)
        return GP_STIFFNESS_OWN;
    const char *own = (r->type == GP_MODEL_SMOOTH) ? "harmonic" : "square";
    if (!strcasecmp(e->value, own))
        return GP_STIFFNESS_OWN;
    if (!strcasecmp(e->value, "fourier"))
        return GP_STIFFNESS_FOURIER;
    if (!strcasecmp(e->value, "table"))
        return GP_STIFFNESS_TABLE;
    return -1;
}

static int own_stiffness_key(const char *key) {
    static const char *const own[] = {"eps", "kappa1", "kappa2", "duty"};
    for (int i = 0; i < 4; i++)
        if (!strcasecmp(key, own[i]))
            return 1;
    return 0;
}

int gp_case_excitation_skips(gp_case_reader *r, const gp_case_key *k) {
    if (r->type != GP_MODEL_SMOOTH && r->type != GP_MODEL_PIECEWISE)
        return 0;
    return stiffness_kind(r) != GP_STIFFNESS_OWN && own_stiffness_key(k->key);
}

int gp_case_excitation_unwritten(const gp_model *m, const gp_case_key *k) {
    return (m->type == GP_MODEL_SMOOTH || m->type == GP_MODEL_PIECEWISE) &&
           m->stiffness_kind != GP_STIFFNESS_OWN && own_stiffness_key(k->key);
}

/* A comma list of numbers of any length into x (at most max; *n the count). */
static gp_status numbers(gp_case_reader *r, const gp_case_entry *e, double *x, int max, int *n) {
    const char *p = e->value;
    *n = 0;
    while (*p) {
        const char *comma = strchr(p, ',');
        size_t len = comma ? (size_t)(comma - p) : strlen(p);
        char item[64];
        if (len >= sizeof item)
            return gp_case_bad(r, e, "item '%.20s...' is not a number", p);
        memcpy(item, p, len);
        item[len] = '\0';
        if (*n >= max)
            return gp_case_bad(r, e, "more than %d numbers", max);
        gp_status st = gp_case_value_number(r, e, item, &x[*n]);
        if (st != GP_OK)
            return st;
        (*n)++;
        if (!comma)
            break;
        p = comma + 1;
    }
    if (*n == 0)
        return gp_case_bad(r, e, "expected numbers separated by commas");
    return GP_OK;
}

/* cos and sin lists of one Fourier series (either may be absent; the shorter is padded
 * with zeros). Returns GP_OK; *given says whether one was there. */
static gp_status harmonics(gp_case_reader *r, const char *prefix, gp_harmonics *h, int *given) {
    char kc[32], ks[32];
    snprintf(kc, sizeof kc, "%s.cos", prefix);
    snprintf(ks, sizeof ks, "%s.sin", prefix);
    gp_case_entry *ec = gp_case_find(r, "model", kc), *es = gp_case_find(r, "model", ks);
    memset(h, 0, sizeof *h);
    *given = ec || es;
    int nc = 0, ns = 0;
    gp_status st;
    if (ec && (st = numbers(r, ec, h->cos, GP_HARMONICS_MAX, &nc)) != GP_OK)
        return st;
    if (es && (st = numbers(r, es, h->sin, GP_HARMONICS_MAX, &ns)) != GP_OK)
        return st;
    h->n = nc > ns ? nc : ns;
    return GP_OK;
}

/* ---- tables ---------------------------------------------------------------------------- */

/* Sort the points by phase (insertion sort: tables are short) and check them. */
static gp_status table_finish(gp_case_reader *r, const gp_case_entry *e, gp_mesh_table *tb,
                              const char *what) {
    for (int i = 1; i < tb->n; i++)
        for (int j = i; j > 0 && tb->phase[j] < tb->phase[j - 1]; j--) {
            double p = tb->phase[j], v = tb->value[j];
            tb->phase[j] = tb->phase[j - 1], tb->value[j] = tb->value[j - 1];
            tb->phase[j - 1] = p, tb->value[j - 1] = v;
        }
    for (int i = 0; i < tb->n; i++) {
        if (!(tb->phase[i] >= 0.0 && tb->phase[i] < 1.0))
            return gp_case_bad(r, e, "%s: phase %.15g lies outside [0, 1) of the mesh period",
                               what, tb->phase[i]);
        if (i > 0 && tb->phase[i] == tb->phase[i - 1])
            return gp_case_bad(r, e, "%s: phase %.15g is given twice", what, tb->phase[i]);
    }
    if (tb->n < 1)
        return gp_case_bad(r, e, "%s: no points", what);
    return GP_OK;
}

/* Inline pairs "phase, value, phase, value, ...". */
static gp_status table_inline(gp_case_reader *r, const gp_case_entry *e, gp_mesh_table *tb) {
    double *buf = malloc(2 * GP_TABLE_POINTS_MAX * sizeof *buf);
    if (!buf)
        return gp_error_set(r->err, GP_ERR_NOMEM, "out of memory");
    int n = 0;
    gp_status st = numbers(r, e, buf, 2 * GP_TABLE_POINTS_MAX, &n);
    if (st == GP_OK && n % 2)
        st = gp_case_bad(r, e, "expected pairs phase, value (got %d numbers)", n);
    if (st == GP_OK) {
        tb->n = n / 2;
        for (int i = 0; i < tb->n; i++) {
            tb->phase[i] = buf[2 * i];
            tb->value[i] = buf[2 * i + 1];
        }
        st = table_finish(r, e, tb, e->spelled);
    }
    free(buf);
    return st;
}

/* A column's unit: "name" or "name [unit]" (or "name (unit)"); unit "" if none. */
static void column(const char *text, char *name, size_t nn, char *unit, size_t nu) {
    while (isspace((unsigned char)*text))
        text++;
    size_t i = 0;
    while (*text && *text != '[' && *text != '(' && !isspace((unsigned char)*text) && i + 1 < nn)
        name[i++] = (char)tolower((unsigned char)*text++);
    name[i] = '\0';
    unit[0] = '\0';
    const char *o = strpbrk(text, "[(");
    if (o) {
        const char *c = strpbrk(o + 1, "])");
        size_t len = c ? (size_t)(c - o - 1) : strlen(o + 1);
        if (len >= nu)
            len = nu - 1;
        memcpy(unit, o + 1, len);
        unit[len] = '\0';
    }
}

/* Scale of a column to the model's units: the phase (1), the dimensionless time over the
 * mesh period, or seconds (with [physical]); kappa (1) or N/m over the mean stiffness;
 * e in half gaps (1) or a length over the half gap b. 0: not understood (*why says). */
typedef struct {
    const gp_physical_scales *sc; /* NULL without [physical] */
    double Tm;                    /* the mesh period, dimensionless */
} unit_ctx;

static double time_scale(const unit_ctx *u, const char *name, const char *unit,
                         const char **why) {
    if (!strcmp(name, "phase") && !unit[0])
        return 1.0;
    if (strcmp(name, "time") && strcmp(name, "t")) {
        *why = "the first column must be phase (in [0, 1) of the mesh period) or time";
        return 0.0;
    }
    if (!unit[0])
        return 1.0 / u->Tm;
    double s = !strcmp(unit, "s") ? 1.0 : !strcmp(unit, "ms") ? 1e-3 : !strcmp(unit, "us") ? 1e-6 : 0.0;
    if (s == 0.0) {
        *why = "time units: s, ms or us";
        return 0.0;
    }
    if (!u->sc) {
        *why = "a time in seconds needs the case's [physical] section for its scale";
        return 0.0;
    }
    return s / u->sc->time / u->Tm;
}

static double value_scale(const unit_ctx *u, int te, const char *name, const char *unit,
                          const char **why) {
    if (!unit[0])
        return 1.0;
    if (!u->sc) {
        *why = "a value in physical units needs the case's [physical] section for its scale";
        return 0.0;
    }
    if (te) {
        double s = !strcmp(unit, "m") ? 1.0 : !strcmp(unit, "mm") ? 1e-3
                 : (!strcmp(unit, "um") || !strcmp(unit, "\xc2\xb5m")) ? 1e-6 : 0.0;
        if (s == 0.0)
            *why = "transmission error units: m, mm, um";
        return s / u->sc->length;
    }
    (void)name;
    double s = !strcmp(unit, "N/m") ? 1.0 : !strcmp(unit, "N/mm") ? 1e3
             : (!strcmp(unit, "N/um") || !strcmp(unit, "N/\xc2\xb5m")) ? 1e6 : 0.0;
    if (s == 0.0) {
        *why = "stiffness units: N/m, N/mm, N/um";
        return 0.0;
    }
    /* the mean mesh stiffness of the conversion: k_m = m w0^2 (docs/MODELS.md §5) */
    return s / (u->sc->mass * u->sc->w0 * u->sc->w0);
}

/* The path of a table named in the case: relative to the case file's folder. */
static void table_path(const gp_case_reader *r, const char *name, char *out, size_t n) {
    const char *file = r->es.file, *slash = file ? strrchr(file, '/') : NULL;
    if (name[0] == '/' || !slash)
        snprintf(out, n, "%s", name);
    else
        snprintf(out, n, "%.*s/%s", (int)(slash - file), file, name);
}

/* A CSV table: '#' comment lines, an optional header "phase,kappa" (units in brackets),
 * then "phase,value" lines. */
static gp_status table_file(gp_case_reader *r, const gp_case_entry *e, gp_mesh_table *tb,
                            int te, const unit_ctx *u) {
    char path[2048];
    table_path(r, e->value, path, sizeof path);
    FILE *f = fopen(path, "r");
    if (!f)
        return gp_case_bad(r, e, "cannot open the table '%s': %s", path, strerror(errno));
    char line[512];
    int lineno = 0, header = 0;
    double ts = 1.0, vs = 1.0;
    gp_status st = GP_OK;
    tb->n = 0;
    while (st == GP_OK && fgets(line, sizeof line, f)) {
        lineno++;
        char *p = line;
        while (isspace((unsigned char)*p))
            p++;
        if (!*p || *p == '#' || *p == ';')
            continue;
        char *comma = strchr(p, ',');
        if (!comma) {
            st = gp_case_bad(r, e, "%s:%d: expected two columns separated by a comma", path,
                             lineno);
            break;
        }
        *comma = '\0';
        char *end0, *end1;
        double a = strtod(p, &end0), b = strtod(comma + 1, &end1);
        while (isspace((unsigned char)*end0))
            end0++;
        while (isspace((unsigned char)*end1))
            end1++;
        if (end0 == p || *end0 || end1 == comma + 1 || *end1) {
            if (header || tb->n > 0) {
                st = gp_case_bad(r, e, "%s:%d: not two numbers", path, lineno);
                break;
            }
            char n0[32], u0[32], n1[32], u1[32];
            const char *why = NULL;
            column(p, n0, sizeof n0, u0, sizeof u0);
            column(comma + 1, n1, sizeof n1, u1, sizeof u1);
            ts = time_scale(u, n0, u0, &why);
            if (ts != 0.0)
                vs = value_scale(u, te, n1, u1, &why);
            if (ts == 0.0 || vs == 0.0) {
                st = gp_case_bad(r, e, "%s:%d: header: %s", path, lineno, why ? why : "?");
                break;
            }
            header = 1;
            continue;
        }
        if (!isfinite(a) || !isfinite(b)) {
            st = gp_case_bad(r, e, "%s:%d: not finite", path, lineno);
            break;
        }
        if (tb->n >= GP_TABLE_POINTS_MAX) {
            st = gp_case_bad(r, e, "%s: more than %d points", path, GP_TABLE_POINTS_MAX);
            break;
        }
        tb->phase[tb->n] = a * ts;
        tb->value[tb->n] = b * vs;
        tb->n++;
    }
    fclose(f);
    if (st != GP_OK)
        return st;
    return table_finish(r, e, tb, path);
}

/* A table given inline (points) or as a file (table); both is an error. */
static gp_status table(gp_case_reader *r, const char *prefix, gp_mesh_table *tb, int te,
                       const unit_ctx *u, int *given) {
    char kp[32], kt[32];
    snprintf(kp, sizeof kp, "%s.points", prefix);
    snprintf(kt, sizeof kt, "%s.table", prefix);
    gp_case_entry *ep = gp_case_find(r, "model", kp), *et = gp_case_find(r, "model", kt);
    const int interp = tb->interp;
    memset(tb, 0, sizeof *tb);
    tb->interp = interp;
    *given = ep || et;
    if (ep && et)
        return gp_case_bad(r, et, "give the table inline (%s) or as a file, not both", kp);
    if (ep)
        return table_inline(r, ep, tb);
    if (et)
        return table_file(r, et, tb, te, u);
    return GP_OK;
}

/* An entry that does not belong to the stiffness kind asked for. */
static gp_status stray(gp_case_reader *r, const char *key, const char *why) {
    gp_case_entry *e = gp_case_find(r, "model", key);
    return e ? gp_case_bad(r, e, "%s", why) : GP_OK;
}

gp_status gp_case_read_excitation(gp_case_reader *r, gp_case *c, const gp_physical_scales *sc) {
    gp_model *m = &c->model;
    if (r->type != GP_MODEL_SMOOTH && r->type != GP_MODEL_PIECEWISE)
        return GP_OK;
    gp_status st;
    const int kind = stiffness_kind(r);
    if (kind < 0) {
        gp_case_entry *e = gp_case_find(r, "model", "stiffness");
        return gp_case_bad(r, e, "'%s' is not %s, fourier or table", e->value,
                           r->type == GP_MODEL_SMOOTH ? "harmonic" : "square");
    }
    m->stiffness_kind = kind;
    unit_ctx u = {r->physical ? sc : NULL, TWO_PI / m->omega};
    int given = 0;
    /* Fourier stiffness */
    gp_case_entry *em = gp_case_find(r, "model", "stiffness.mean");
    if (kind == GP_STIFFNESS_FOURIER) {
        m->stiffness_mean = 1.0;
        if (em && (st = gp_case_value_number(r, em, em->value, &m->stiffness_mean)) != GP_OK)
            return st;
        if ((st = harmonics(r, "stiffness", &m->stiffness_harm, &given)) != GP_OK)
            return st;
    } else {
        static const char *const fk[] = {"stiffness.mean", "stiffness.cos", "stiffness.sin"};
        for (int i = 0; i < 3; i++)
            if ((st = stray(r, fk[i], "belongs to stiffness = fourier")) != GP_OK)
                return st;
    }
    /* table stiffness */
    gp_case_entry *ei = gp_case_find(r, "model", "stiffness.interp");
    if (kind == GP_STIFFNESS_TABLE) {
        m->stiffness_table.interp = GP_INTERP_LINEAR;
        if (ei) {
            if (!strcasecmp(ei->value, "step"))
                m->stiffness_table.interp = GP_INTERP_STEP;
            else if (strcasecmp(ei->value, "linear"))
                return gp_case_bad(r, ei, "'%s' is not linear or step", ei->value);
        }
        if ((st = table(r, "stiffness", &m->stiffness_table, 0, &u, &given)) != GP_OK)
            return st;
        if (!given)
            return gp_case_missing(r, "model", "stiffness.table",
                                   "stiffness = table: give stiffness.table or stiffness.points");
    } else {
        static const char *const tk[] = {"stiffness.interp", "stiffness.points",
                                         "stiffness.table"};
        for (int i = 0; i < 3; i++)
            if ((st = stray(r, tk[i], "belongs to stiffness = table")) != GP_OK)
                return st;
    }
    /* transmission error */
    if ((st = harmonics(r, "te", &m->te_harm, &given)) != GP_OK)
        return st;
    const int te_harm = given;
    m->te_table.interp = GP_INTERP_LINEAR;
    if ((st = table(r, "te", &m->te_table, 1, &u, &given)) != GP_OK)
        return st;
    if (te_harm && given) {
        gp_case_entry *e = gp_case_find(r, "model", "te.table");
        if (!e)
            e = gp_case_find(r, "model", "te.points");
        return gp_case_bad(r, e, "give the transmission error as harmonics (te.cos, te.sin) "
                                 "or as a table, not both");
    }
    /* load harmonics */
    if ((st = harmonics(r, "load", &m->load_harm, &given)) != GP_OK)
        return st;
    return GP_OK;
}

/* ---- the canonical text ----------------------------------------------------------------- */

/* The shortest of %.15g .. %.17g that reads back as x. */
static int num(char *buf, size_t n, double x) {
    for (int digits = 15; digits <= 17; digits++) {
        snprintf(buf, n, "%.*g", digits, x);
        if (strtod(buf, NULL) == x)
            break;
    }
    return (int)strlen(buf);
}

typedef struct {
    char *s;
    size_t n, cap;
    int failed;
} sbuf;

static void add(sbuf *b, const char *text) {
    size_t len = strlen(text);
    if (b->failed)
        return;
    if (b->n + len + 1 > b->cap) {
        size_t cap = 2 * (b->n + len + 1) + 256;
        char *s = realloc(b->s, cap);
        if (!s) {
            b->failed = 1;
            return;
        }
        b->s = s;
        b->cap = cap;
    }
    memcpy(b->s + b->n, text, len + 1);
    b->n += len;
}

static void list(sbuf *b, const char *key, const double *x, int n, int stride, int per_line) {
    char item[48];
    add(b, key);
    add(b, " = ");
    for (int i = 0; i < n; i++) {
        if (i)
            add(b, (i % per_line) ? ", " : ",\n    ");
        num(item, sizeof item, x[i * stride]);
        add(b, item);
    }
    add(b, "\n");
}

static void harm_text(sbuf *b, const char *prefix, const gp_harmonics *h) {
    char key[32];
    if (h->n <= 0)
        return;
    snprintf(key, sizeof key, "%s.cos", prefix);
    list(b, key, h->cos, h->n, 1, 6);
    snprintf(key, sizeof key, "%s.sin", prefix);
    list(b, key, h->sin, h->n, 1, 6);
}

static void table_text(sbuf *b, const char *key, const gp_mesh_table *tb) {
    double *pairs = malloc(2 * (size_t)tb->n * sizeof *pairs);
    if (!pairs) {
        b->failed = 1;
        return;
    }
    for (int i = 0; i < tb->n; i++) {
        pairs[2 * i] = tb->phase[i];
        pairs[2 * i + 1] = tb->value[i];
    }
    list(b, key, pairs, 2 * tb->n, 1, 6);
    free(pairs);
}

char *gp_case_excitation_text(const gp_model *m) {
    sbuf b = {NULL, 0, 0, 0};
    add(&b, "");
    if (m->type == GP_MODEL_SMOOTH || m->type == GP_MODEL_PIECEWISE) {
        harm_text(&b, "load", &m->load_harm);
        char item[48];
        if (m->stiffness_kind == GP_STIFFNESS_FOURIER) {
            add(&b, "stiffness = fourier\nstiffness.mean = ");
            num(item, sizeof item, m->stiffness_mean);
            add(&b, item);
            add(&b, "\n");
            harm_text(&b, "stiffness", &m->stiffness_harm);
        } else if (m->stiffness_kind == GP_STIFFNESS_TABLE) {
            add(&b, "stiffness = table\nstiffness.interp = ");
            add(&b, m->stiffness_table.interp == GP_INTERP_STEP ? "step\n" : "linear\n");
            table_text(&b, "stiffness.points", &m->stiffness_table);
        }
        harm_text(&b, "te", &m->te_harm);
        if (m->te_table.n > 0)
            table_text(&b, "te.points", &m->te_table);
    }
    if (b.failed) {
        free(b.s);
        return NULL;
    }
    return b.s;
}
