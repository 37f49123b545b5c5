/* The case reader (MODELS.md §7): collect the entries of the INI file (case_collect.c),
 * apply the --set overrides, then interpret and validate them section by section into
 * a gp_case, with messages that name the file, the line (or the override) and the key.
 * [fit] computes a0 a1 a3 (MODELS.md §2.1, fit.h); [physical] converts gear data (MODELS.md §5,
 * physical.h). The key list is documented in docs/CASEFILE.md. */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "gearpi/fit.h"
#include "gearpi/physical.h"
#include "gearpi/reliability.h"
#include "io/case_impl.h"
#include "model/validate.h"

#define TWO_PI 6.283185307179586476925286766559

/* Defaults named by MODELS.md §7 and docs/CASEFILE.md. */
#define DEFAULT_DUTY 0.5
#define DEFAULT_POINTS 2
#define DEFAULT_MC_SAMPLES 1000000L
#define DEFAULT_MC_STEPS_PER_PERIOD 1000.0
#define DEFAULT_MC_SEED 1ULL
#define DEFAULT_BASIN_NX 100
#define DEFAULT_BASIN_NV 72
#define DEFAULT_BASIN_MAX_PERIODS 300
#define DEFAULT_BASIN_TOL 1e-6
#define DEFAULT_TRUNCATION 6.0
#define DEFAULT_MASS_WARNING 1e-3 /* as GP_PI_MASS_WARNING_DEFAULT (pi.h) */
#define DEFAULT_FIT_POINTS 261 /* the source's fit of C2 */
#define MAX_GL_POINTS 8        /* Gauss–Legendre points per cell and axis */
#define KAPPA_MEAN_TOL 1e-6    /* |duty kappa1 + (1 - duty) kappa2 - 1| allowed */

/* Which model types a key applies to. */
enum { SM = 1 << GP_MODEL_SMOOTH, PW = 1 << GP_MODEL_PIECEWISE, RA = 1 << GP_MODEL_RATTLE,
       ALL = SM | PW | RA };
/* flags */
enum { FROM_PHYSICAL = 1 /* [model] key computed when [physical] is given */ };

typedef struct {
    const char *section, *key;
    int types, flags;
} known_key;

static const known_key known[] = {
    {"model", "type", ALL, 0},
    {"model", "zeta", SM, FROM_PHYSICAL},
    {"model", "eps", SM, 0},
    {"model", "omega", SM | PW, FROM_PHYSICAL},
    {"model", "f0", ALL, FROM_PHYSICAL},
    {"model", "f1", ALL, FROM_PHYSICAL},
    {"model", "a0", SM, 0},
    {"model", "a1", SM, 0},
    {"model", "a3", SM, 0},
    {"model", "alpha", PW | RA, FROM_PHYSICAL},
    {"model", "kappa1", PW, FROM_PHYSICAL},
    {"model", "kappa2", PW, FROM_PHYSICAL},
    {"model", "duty", PW, FROM_PHYSICAL},
    {"model", "restitution", RA, 0},
    {"fit", "lo", SM, 0},
    {"fit", "hi", SM, 0},
    {"fit", "contact", SM, 0},
    {"fit", "points", SM, 0},
    {"physical", "j1", SM | PW, 0},
    {"physical", "j2", SM | PW, 0},
    {"physical", "r1", ALL, 0},
    {"physical", "r2", SM | PW, 0},
    {"physical", "k0", SM, 0},
    {"physical", "k1", PW, 0},
    {"physical", "k2", PW, 0},
    {"physical", "duty", PW, 0},
    {"physical", "c", SM | PW, 0},
    {"physical", "b", ALL, 0},
    {"physical", "t1", ALL, 0},
    {"physical", "t2", SM | PW, 0},
    {"physical", "wm", SM | PW, 0},
    {"physical", "f1", SM | PW, 0},
    {"physical", "i1", RA, 0},
    {"physical", "d1", RA, 0},
    {"physical", "a", RA, 0},
    {"physical", "w", RA, 0},
    {"noise", "d", ALL, 0},
    {"noise", "s0", ALL, 0},
    {"initial", "mean", ALL, 0},
    {"initial", "var", ALL, 0},
    {"grid", "x", ALL, 0},
    {"grid", "v", ALL, 0},
    {"grid", "points", ALL, 0},
    {"time", "dt", ALL, 0},
    {"time", "start", ALL, 0},
    {"time", "end", ALL, 0},
    {"time", "output", ALL, 0},
    {"pi", "scheme", ALL, 0},
    {"pi", "normalize", ALL, 0},
    {"pi", "renormalize", ALL, 0},
    {"pi", "truncation", ALL, 0},
    {"pi", "mass_warning", ALL, 0},
    {"pi", "spline.outside", ALL, 0},
    {"pi", "spline.degree_x", ALL, 0},
    {"pi", "spline.degree_v", ALL, 0},
    {"pi", "spline.hermite", ALL, 0},
    {"pi", "spline.wall_rest", ALL, 0},
    {"pi", "steady_tol", ALL, 0},
    {"pi", "steady_gap_min", ALL, 0},
    {"pi", "steady_method", ALL, 0},
    {"pi", "steady_anderson_depth", ALL, 0},
    {"pi", "steady_anderson_max", ALL, 0},
    {"mc", "samples", ALL, 0},
    {"mc", "dt", ALL, 0},
    {"mc", "seed", ALL, 0},
    {"mc", "rate_window", ALL, 0},
    {"basin", "nx", ALL, 0},
    {"basin", "nv", ALL, 0},
    {"basin", "max_periods", ALL, 0},
    {"basin", "tol", ALL, 0},
    {"display", "nx", ALL, 0},
    {"display", "nv", ALL, 0},
    {"reliability", "absorb", ALL, 0},
};
#define N_KNOWN ((int)(sizeof known / sizeof known[0]))

/* The interpretation context. */
typedef struct {
    gp_case_entries es;
    gp_error *err;
    gp_model_type type;
    int physical; /* a [physical] section is present */
} reader;

/* ---- messages ---------------------------------------------------------------------- */

static gp_status bad(reader *r, const gp_case_entry *e, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* "where: section.key: message" */
static gp_status bad(reader *r, const gp_case_entry *e, const char *fmt, ...) {
    char where[1200], msg[GP_ERROR_MESSAGE_MAX];
    gp_case_where(&r->es, e, where, sizeof where);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return gp_error_set(r->err, GP_ERR_CASE, "%s: %s.%s: %s", where, e->section, e->spelled, msg);
}

static gp_status missing(reader *r, const char *section, const char *key, const char *why) {
    return gp_error_set(r->err, GP_ERR_CASE, "%s: %s.%s: missing (%s)", r->es.file, section, key,
                        why);
}

/* ---- lookup and values ------------------------------------------------------------- */

static gp_case_entry *find(reader *r, const char *section, const char *key) {
    for (int i = 0; i < r->es.n; i++) {
        gp_case_entry *e = &r->es.e[i];
        if (!strcmp(e->section, section) && !strcmp(e->key, key)) {
            e->used = 1;
            return e;
        }
    }
    return NULL;
}

static int has_section(const reader *r, const char *section) {
    for (int i = 0; i < r->es.n; i++)
        if (!strcmp(r->es.e[i].section, section))
            return 1;
    return 0;
}

static const gp_case_entry *first_in_section(const reader *r, const char *section) {
    for (int i = 0; i < r->es.n; i++)
        if (!strcmp(r->es.e[i].section, section))
            return &r->es.e[i];
    return NULL;
}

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

/* Split a comma list into at most max items (copies into buf); returns the count or -1
 * if there are more than max. */
static int split_list(const char *value, char *buf, size_t bufsize, char **items, int max) {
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

static gp_status value_number(reader *r, const gp_case_entry *e, const char *text, double *x) {
    int rc = parse_number(text, x);
    if (rc == 1)
        return bad(r, e, "'%s' is not a number", text);
    if (rc == 2)
        return bad(r, e, "'%s' is not a finite number (NaN and Inf are not allowed)", text);
    return GP_OK;
}

/* A number key; required keys without default get `why` in the message. */
static gp_status get_number(reader *r, const char *section, const char *key, const char *why,
                            double def, double *x) {
    gp_case_entry *e = find(r, section, key);
    if (!e) {
        if (why)
            return missing(r, section, key, why);
        *x = def;
        return GP_OK;
    }
    return value_number(r, e, e->value, x);
}

/* An integer in [lo, hi] (written as an integer or in exponent form, 1e6). */
static gp_status value_int(reader *r, const gp_case_entry *e, const char *text, long lo,
                           long hi, long *out) {
    double x;
    gp_status st = value_number(r, e, text, &x);
    if (st != GP_OK)
        return st;
    if (x != floor(x))
        return bad(r, e, "'%s' is not a whole number", text);
    if (x < (double)lo || x > (double)hi)
        return bad(r, e, "%s is out of range [%ld, %ld]", text, lo, hi);
    *out = (long)x;
    return GP_OK;
}

static gp_status get_int(reader *r, const char *section, const char *key, long def, long lo,
                         long hi, long *out) {
    gp_case_entry *e = find(r, section, key);
    if (!e) {
        *out = def;
        return GP_OK;
    }
    return value_int(r, e, e->value, lo, hi, out);
}

static gp_status get_flag(reader *r, const char *section, const char *key, int def, int *out) {
    gp_case_entry *e = find(r, section, key);
    if (!e) {
        *out = def;
        return GP_OK;
    }
    static const char *const yes[] = {"on", "yes", "true", "1"}, *const no[] = {"off", "no", "false", "0"};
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
    return bad(r, e, "'%s' is not on or off", e->value);
}

/* A list of exactly n numbers ("x, v"). */
static gp_status get_pair(reader *r, const char *section, const char *key, const char *why,
                          double *a, double *b) {
    gp_case_entry *e = find(r, section, key);
    if (!e)
        return missing(r, section, key, why);
    char buf[1024], *items[3];
    int n = split_list(e->value, buf, sizeof buf, items, 3);
    if (n != 2)
        return bad(r, e, "expected two numbers separated by a comma, got '%s'", e->value);
    gp_status st = value_number(r, e, items[0], a);
    if (st == GP_OK)
        st = value_number(r, e, items[1], b);
    return st;
}

/* A time (number or multiple of T). */
static gp_status value_time(reader *r, const gp_case_entry *e, const char *text, double period,
                            double *t) {
    gp_error terr;
    if (gp_parse_time(text, period, t, &terr) != GP_OK)
        return bad(r, e, "%s", terr.message);
    return GP_OK;
}

static gp_status get_time(reader *r, const char *section, const char *key, const char *why,
                          double def, double period, double *t) {
    gp_case_entry *e = find(r, section, key);
    if (!e) {
        if (why)
            return missing(r, section, key, why);
        *t = def;
        return GP_OK;
    }
    return value_time(r, e, e->value, period, t);
}

/* ---- sections ---------------------------------------------------------------------- */

/* Every entry must be a known key of a known section that applies to the model type. */
static gp_status check_known(reader *r, int typed) {
    for (int i = 0; i < r->es.n; i++) {
        if (!strcmp(r->es.e[i].section, "sweep")) { /* read by gearpi sweep (sweep.h) only */
            r->es.e[i].used = 1;
            continue;
        }
        const gp_case_entry *e = &r->es.e[i];
        int section_known = 0, k;
        for (k = 0; k < N_KNOWN; k++) {
            if (!strcmp(known[k].section, e->section)) {
                section_known = 1;
                if (!strcmp(known[k].key, e->key))
                    break;
            }
        }
        if (!section_known) {
            char where[1200];
            gp_case_where(&r->es, e, where, sizeof where);
            return gp_error_set(r->err, GP_ERR_CASE,
                                "%s: unknown section [%s] (of key %s; known: model fit physical "
                                "noise initial grid time pi mc basin display reliability)",
                                where, e->section, e->spelled);
        }
        if (k == N_KNOWN)
            return bad(r, e, "unknown key");
        if (!typed)
            continue;
        if (!(known[k].types & (1 << r->type)))
            return bad(r, e, "does not apply to model type %s", gp_model_type_name(r->type));
        if (r->physical && (known[k].flags & FROM_PHYSICAL))
            return bad(r, e, "is computed from [physical]; give one or the other");
    }
    return GP_OK;
}

static gp_status read_type(reader *r) {
    gp_case_entry *e = find(r, "model", "type");
    if (!e)
        return missing(r, "model", "type", "smooth, piecewise or rattle");
    char name[16];
    size_t n = strlen(e->value);
    if (n < sizeof name) {
        for (size_t i = 0; i <= n; i++)
            name[i] = (char)tolower((unsigned char)e->value[i]);
        if (gp_model_type_parse(name, &r->type) == 0)
            return GP_OK;
    }
    return bad(r, e, "unknown model type '%s' (known: smooth, piecewise, rattle)", e->value);
}

/* [physical]: fills the dimensionless parameters it determines; the scales go to text. */
static gp_status read_physical(reader *r, gp_model *m, gp_physical_scales *sc) {
    static const char *const why = "needed by [physical] for this model type";
    gp_error perr;
    gp_status st;
    if (r->type == GP_MODEL_RATTLE) {
        gp_rattle_gear g;
        struct { const char *key; double *x; } f[] = {
            {"i1", &g.I1}, {"d1", &g.d1}, {"t1", &g.T1}, {"r1", &g.r1},
            {"b", &g.b},   {"a", &g.a},   {"w", &g.w}};
        for (size_t i = 0; i < sizeof f / sizeof f[0]; i++)
            if ((st = get_number(r, "physical", f[i].key, why, 0, f[i].x)) != GP_OK)
                return st;
        st = gp_physical_rattle(&g, m, sc, &perr);
    } else {
        gp_gear_pair g = {0};
        struct { const char *key; double *x; } f[] = {
            {"j1", &g.J1}, {"j2", &g.J2}, {"r1", &g.r1}, {"r2", &g.r2}, {"c", &g.c},
            {"b", &g.b},   {"t1", &g.T1}, {"t2", &g.T2}, {"wm", &g.wm}, {"f1", &g.F1}};
        for (size_t i = 0; i < sizeof f / sizeof f[0]; i++)
            if ((st = get_number(r, "physical", f[i].key, why, 0, f[i].x)) != GP_OK)
                return st;
        if (r->type == GP_MODEL_SMOOTH) {
            if ((st = get_number(r, "physical", "k0", why, 0, &g.k0)) != GP_OK)
                return st;
            st = gp_physical_smooth(&g, m, sc, &perr);
        } else {
            if ((st = get_number(r, "physical", "k1", why, 0, &g.k1)) != GP_OK ||
                (st = get_number(r, "physical", "k2", why, 0, &g.k2)) != GP_OK ||
                (st = get_number(r, "physical", "duty", NULL, DEFAULT_DUTY, &g.duty)) != GP_OK)
                return st;
            st = gp_physical_piecewise(&g, m, sc, &perr);
        }
    }
    if (st != GP_OK) {
        /* the message starts with the field name: find its entry for the line */
        char name[16] = "";
        sscanf(perr.message, "%15[A-Za-z0-9]", name);
        for (char *p = name; *p; p++)
            *p = (char)tolower((unsigned char)*p);
        gp_case_entry *e = find(r, "physical", name);
        if (e)
            return bad(r, e, "%s", perr.message);
        return gp_error_set(r->err, GP_ERR_CASE, "%s: [physical]: %s", r->es.file, perr.message);
    }
    return GP_OK;
}

/* [fit]: computes a0, a1, a3 of the smooth model. */
static gp_status read_fit(reader *r, gp_case *c) {
    static const char *const why = "needed by [fit]";
    gp_status st;
    const gp_case_entry *first = first_in_section(r, "fit");
    if ((st = get_number(r, "fit", "lo", why, 0, &c->fit.lo)) != GP_OK ||
        (st = get_number(r, "fit", "hi", why, 0, &c->fit.hi)) != GP_OK ||
        (st = get_number(r, "fit", "contact", why, 0, &c->fit.contact)) != GP_OK)
        return st;
    long n = 0;
    if ((st = get_int(r, "fit", "points", DEFAULT_FIT_POINTS, 3, 10000000, &n)) != GP_OK)
        return st;
    c->fit.points = (int)n;
    static const char *const coef[] = {"a0", "a1", "a3"};
    for (int i = 0; i < 3; i++) {
        gp_case_entry *e = find(r, "model", coef[i]);
        if (e)
            return bad(r, e, "is computed by [fit]; give one or the other");
    }
    if (!(c->fit.lo < c->fit.hi)) {
        gp_case_entry *e = find(r, "fit", "hi");
        return bad(r, e, "lo = %.15g must be below hi = %.15g", c->fit.lo, c->fit.hi);
    }
    gp_fit f;
    gp_error ferr;
    if (gp_fit_backlash(c->fit.lo, c->fit.hi, c->fit.contact, c->fit.points, &f, &ferr) != GP_OK)
        return bad(r, first, "%s", ferr.message);
    c->model.a0 = f.a0;
    c->model.a1 = f.a1;
    c->model.a3 = f.a3;
    c->fit.residual = f.residual;
    c->fit.given = 1;
    return GP_OK;
}

static gp_status read_model(reader *r, gp_case *c, gp_physical_scales *sc) {
    gp_model *m = &c->model;
    gp_status st;
    m->type = r->type;
    char why[64];
    snprintf(why, sizeof why, "required for model type %s", gp_model_type_name(r->type));
    if (r->physical && (st = read_physical(r, m, sc)) != GP_OK)
        return st;
    struct { const char *key; double *x; int types, from_physical; double def; int required; } p[] = {
        {"zeta", &m->zeta, SM, 1, 0, 1},
        {"eps", &m->eps, SM, 0, 0, 1},
        {"omega", &m->omega, SM | PW, 1, 0, 1},
        {"f0", &m->f0, ALL, 1, 0, 1},
        {"f1", &m->f1, ALL, 1, 0, 1},
        {"alpha", &m->alpha, PW | RA, 1, 0, 1},
        {"kappa1", &m->kappa1, PW, 1, 0, 1},
        {"kappa2", &m->kappa2, PW, 1, 0, 1},
        {"duty", &m->duty, PW, 1, DEFAULT_DUTY, 0},
        {"restitution", &m->restitution, RA, 0, 0, 1},
    };
    for (size_t i = 0; i < sizeof p / sizeof p[0]; i++) {
        if (!(p[i].types & (1 << r->type)) || (r->physical && p[i].from_physical))
            continue;
        if ((st = get_number(r, "model", p[i].key, p[i].required ? why : NULL, p[i].def,
                             p[i].x)) != GP_OK)
            return st;
    }
    if (r->type == GP_MODEL_RATTLE)
        m->omega = 1;
    if (r->type == GP_MODEL_SMOOTH) {
        if (has_section(r, "fit")) {
            if ((st = read_fit(r, c)) != GP_OK)
                return st;
        } else {
            static const char *const coef[] = {"a0", "a1", "a3"};
            double *x[] = {&m->a0, &m->a1, &m->a3};
            for (int i = 0; i < 3; i++)
                if ((st = get_number(r, "model", coef[i],
                                     "give a0 a1 a3, or a [fit] section that computes them", 0,
                                     x[i])) != GP_OK)
                    return st;
        }
    }
    const char *param;
    gp_error merr;
    if (gp_model_check(m, &param, &merr) != GP_OK) {
        gp_case_entry *e = param ? find(r, "model", param) : NULL;
        const char *why = strstr(merr.message, ": "); /* after "name = value: " */
        if (e && why)
            return bad(r, e, "%s (%s = %s)", why + 2, e->spelled, e->value);
        if (e)
            return bad(r, e, "%s", merr.message);
        return gp_error_set(r->err, GP_ERR_CASE, "%s: [%s]: %s", r->es.file,
                            r->physical ? "physical" : "model", merr.message);
    }
    if (r->type == GP_MODEL_PIECEWISE) {
        double mean = m->duty * m->kappa1 + (1 - m->duty) * m->kappa2;
        if (fabs(mean - 1) > KAPPA_MEAN_TOL) {
            gp_case_entry *e = find(r, "model", "kappa2");
            if (!e)
                e = find(r, "model", "kappa1");
            if (e)
                return bad(r, e,
                           "the stiffness must average to 1 (docs/MODELS.md §2.2): duty kappa1 + "
                           "(1 - duty) kappa2 = %.15g; with kappa1 = %.15g use kappa2 = %.15g",
                           mean, m->kappa1, (1 - m->duty * m->kappa1) / (1 - m->duty));
        }
    }
    return GP_OK;
}

static gp_status read_noise(reader *r, gp_case *c) {
    gp_case_entry *d = find(r, "noise", "d"), *s0 = find(r, "noise", "s0");
    if (d && s0)
        return bad(r, s0, "give either D or S0, not both (D = 2 pi S0; line of D: %d)", d->line);
    if (!d && !s0)
        return missing(r, "noise", "D", "give D (delta intensity) or S0 (spectral density)");
    gp_case_entry *e = d ? d : s0;
    double x;
    gp_status st = value_number(r, e, e->value, &x);
    if (st != GP_OK)
        return st;
    if (!(x > 0))
        return bad(r, e, "the noise intensity must be positive (got %.15g)", x);
    c->noise.given = d ? GP_NOISE_GIVEN_D : GP_NOISE_GIVEN_S0;
    c->noise.given_value = x;
    c->noise.D = d ? x : TWO_PI * x;
    return GP_OK;
}

static gp_status read_initial(reader *r, gp_case *c) {
    gp_status st;
    if ((st = get_pair(r, "initial", "mean", "x, v of the initial Gaussian", &c->initial.mean_x,
                       &c->initial.mean_v)) != GP_OK ||
        (st = get_pair(r, "initial", "var", "var_x, var_v of the initial Gaussian",
                       &c->initial.var_x, &c->initial.var_v)) != GP_OK)
        return st;
    if (!(c->initial.var_x > 0 && c->initial.var_v > 0))
        return bad(r, find(r, "initial", "var"), "variances must be positive (got %.15g, %.15g)",
                   c->initial.var_x, c->initial.var_v);
    return GP_OK;
}

static gp_status read_axis(reader *r, const char *key, gp_axis *a) {
    gp_case_entry *e = find(r, "grid", key);
    if (!e)
        return missing(r, "grid", key, "lo, hi, cells");
    char buf[1024], *items[4];
    int n = split_list(e->value, buf, sizeof buf, items, 4);
    if (n != 3)
        return bad(r, e, "expected lo, hi, cells, got '%s'", e->value);
    gp_status st;
    long cells = 0;
    if ((st = value_number(r, e, items[0], &a->lo)) != GP_OK ||
        (st = value_number(r, e, items[1], &a->hi)) != GP_OK)
        return st;
    if ((st = value_int(r, e, items[2], 1, 1000000, &cells)) != GP_OK)
        return st;
    if (!(a->lo < a->hi))
        return bad(r, e, "lo = %.15g must be below hi = %.15g", a->lo, a->hi);
    a->cells = (int)cells;
    return GP_OK;
}

static gp_status read_grid(reader *r, gp_case *c) {
    gp_status st;
    long points = 0;
    if ((st = read_axis(r, "x", &c->grid.x)) != GP_OK ||
        (st = read_axis(r, "v", &c->grid.v)) != GP_OK ||
        (st = get_int(r, "grid", "points", DEFAULT_POINTS, 1, MAX_GL_POINTS, &points)) != GP_OK)
        return st;
    c->grid.points = (int)points;
    return GP_OK;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static gp_status read_time(reader *r, gp_case *c, double period) {
    gp_status st;
    if ((st = get_time(r, "time", "dt", "the path-integration step, e.g. T/12", 0, period,
                       &c->time.dt)) != GP_OK ||
        (st = get_time(r, "time", "start", NULL, 0, period, &c->time.start)) != GP_OK ||
        (st = get_time(r, "time", "end", "the last time, e.g. 40T", 0, period, &c->time.end)) !=
            GP_OK)
        return st;
    if (!(c->time.dt > 0))
        return bad(r, find(r, "time", "dt"), "the time step must be positive (got %.15g)",
                   c->time.dt);
    if (!(c->time.end > c->time.start)) {
        gp_case_entry *e = find(r, "time", "end");
        return bad(r, e, "end = %.15g must be after start = %.15g", c->time.end, c->time.start);
    }
    gp_case_entry *e = find(r, "time", "output");
    if (!e) { /* default: the end */
        c->time.n_output = 1;
        c->time.output[0] = c->time.end;
        return GP_OK;
    }
    char *buf = malloc(strlen(e->value) + 1), *items[GP_CASE_MAX_OUTPUTS];
    if (!buf)
        return gp_error_set(r->err, GP_ERR_NOMEM, "out of memory");
    int n = split_list(e->value, buf, strlen(e->value) + 1, items, GP_CASE_MAX_OUTPUTS);
    if (n < 0) {
        free(buf);
        return bad(r, e, "more than %d output times", GP_CASE_MAX_OUTPUTS);
    }
    /* a little slack for times written differently ("40T" vs 251.327...) */
    double slack = 1e-9 * fmax(fabs(c->time.end), fabs(c->time.start)) + 1e-12;
    for (int i = 0; i < n; i++) {
        double t;
        if ((st = value_time(r, e, items[i], period, &t)) != GP_OK) {
            free(buf);
            return st;
        }
        if (t < c->time.start - slack || t > c->time.end + slack) {
            st = bad(r, e, "output time %s = %.15g lies outside [start, end] = [%.15g, %.15g]",
                     items[i], t, c->time.start, c->time.end);
            free(buf);
            return st;
        }
        c->time.output[i] = fmin(fmax(t, c->time.start), c->time.end);
    }
    free(buf);
    c->time.n_output = n;
    qsort(c->time.output, (size_t)n, sizeof(double), cmp_double);
    for (int i = 1; i < n; i++)
        if (c->time.output[i] == c->time.output[i - 1])
            return bad(r, e, "output time %.15g is listed twice", c->time.output[i]);
    return GP_OK;
}

static gp_status read_pi(reader *r, gp_case *c) {
    gp_status st;
    gp_case_entry *e = find(r, "pi", "scheme");
    c->pi.scheme = GP_SCHEME_SPLINE;
    if (e && gp_scheme_parse(e->value, &c->pi.scheme) != 0)
        return bad(r, e, "unknown scheme '%s' (known: spline, closed-form, closure, degenerate)",
                   e->value);
    static const gp_model_type needs[] = {0, GP_MODEL_PIECEWISE, GP_MODEL_SMOOTH,
                                          GP_MODEL_RATTLE};
    if (c->pi.scheme != GP_SCHEME_SPLINE && needs[c->pi.scheme] != r->type)
        return bad(r, e, "scheme %s is for model type %s only (spline serves every model)",
                   gp_scheme_name(c->pi.scheme), gp_model_type_name(needs[c->pi.scheme]));
    if ((st = get_flag(r, "pi", "normalize", c->pi.scheme != GP_SCHEME_SPLINE,
                       &c->pi.normalize)) != GP_OK ||
        (st = get_flag(r, "pi", "renormalize", 0, &c->pi.renormalize)) != GP_OK ||
        (st = get_number(r, "pi", "truncation", NULL, DEFAULT_TRUNCATION, &c->pi.truncation)) !=
            GP_OK ||
        (st = get_number(r, "pi", "mass_warning", NULL, DEFAULT_MASS_WARNING,
                         &c->pi.mass_warning)) != GP_OK)
        return st;
    if (!(c->pi.truncation > 0))
        return bad(r, find(r, "pi", "truncation"), "must be positive (standard deviations)");
    if (!(c->pi.mass_warning >= 0))
        return bad(r, find(r, "pi", "mass_warning"),
                   "must be >= 0 (probability lost from the box before a warning; 1: never)");
    /* the periodic steady state of gearpi pi --steady (0: its defaults, steady.h) */
    if ((st = get_number(r, "pi", "steady_tol", NULL, 0.0, &c->pi.steady_tol)) != GP_OK ||
        (st = get_number(r, "pi", "steady_gap_min", NULL, 0.0, &c->pi.steady_gap_min)) != GP_OK)
        return st;
    if (find(r, "pi", "steady_tol") && !(c->pi.steady_tol > 0 && c->pi.steady_tol < 1))
        return bad(r, find(r, "pi", "steady_tol"),
                   "must lie in (0, 1): the residual asked of the steady density (default 1e-10)");
    if (find(r, "pi", "steady_gap_min") &&
        !(c->pi.steady_gap_min > 0 && c->pi.steady_gap_min <= 1))
        return bad(r, find(r, "pi", "steady_gap_min"),
                   "must lie in (0, 1]: below this gap 1 - |lambda_2|/|lambda_1| the steady "
                   "state is found by stepping (default 1e-3)");
    gp_case_entry *sm = find(r, "pi", "steady_method");
    c->pi.steady_arnoldi = 0;
    if (sm) {
        if (!strcasecmp(sm->value, "arnoldi"))
            c->pi.steady_arnoldi = 1;
        else if (strcasecmp(sm->value, "anderson") != 0)
            return bad(r, sm, "'%s' is not anderson (the default: Anderson acceleration of the "
                              "scheme's period) or arnoldi (ARPACK alone)", sm->value);
    }
    /* the acceleration's depth and budget; depth 0 is Arnoldi at once, the same as
     * steady_method = arnoldi, and a method that says otherwise is refused */
    gp_case_entry *sd = find(r, "pi", "steady_anderson_depth");
    gp_case_entry *sx = find(r, "pi", "steady_anderson_max");
    long depth, max_apps;
    if ((st = get_int(r, "pi", "steady_anderson_depth", 0, 0, 100, &depth)) != GP_OK ||
        (st = get_int(r, "pi", "steady_anderson_max", 0, 1, 100000, &max_apps)) != GP_OK)
        return st;
    if (sd && depth > 0 && c->pi.steady_arnoldi)
        return bad(r, sd, "%ld differences for the Anderson acceleration, but steady_method = "
                          "arnoldi asks for ARPACK alone (depth 0)", depth);
    if (sd && depth == 0 && sm && !c->pi.steady_arnoldi)
        return bad(r, sd, "0 is Arnoldi at once (steady_method = arnoldi), but steady_method = "
                          "anderson asks for the acceleration (depth 1..100, default 30)");
    if (sd && depth == 0)
        c->pi.steady_arnoldi = 1;
    if (sx && c->pi.steady_arnoldi)
        return bad(r, sx, "the Anderson acceleration's budget, but the steady state is by "
                          "Arnoldi alone (steady_method = arnoldi or steady_anderson_depth = 0)");
    c->pi.steady_anderson_depth = (int)depth;
    c->pi.steady_anderson_max = max_apps;
    /* spline scheme options (docs/SPLINE.md) */
    gp_case_entry *so = find(r, "pi", "spline.outside");
    c->pi.spline_outside = 0;
    if (so) {
        if (!strcasecmp(so->value, "tail"))
            c->pi.spline_outside = 1;
        else if (strcasecmp(so->value, "zero") != 0)
            return bad(r, so, "'%s' is not zero or tail", so->value);
    }
    gp_case_entry *wr = find(r, "pi", "spline.wall_rest");
    c->pi.spline_wall_rest_point = 0;
    if (wr) {
        if (!strcasecmp(wr->value, "point"))
            c->pi.spline_wall_rest_point = 1;
        else if (strcasecmp(wr->value, "mean") != 0)
            return bad(r, wr, "'%s' is not mean or point", wr->value);
    }
    long dx, dv, nh;
    if ((st = get_int(r, "pi", "spline.degree_x", 0, 0, 5, &dx)) != GP_OK ||
        (st = get_int(r, "pi", "spline.degree_v", 0, 0, 5, &dv)) != GP_OK ||
        (st = get_int(r, "pi", "spline.hermite", 0, 0, 64, &nh)) != GP_OK)
        return st;
    if (dx != 0 && dx != 3 && dx != 5)
        return bad(r, find(r, "pi", "spline.degree_x"), "must be 3 or 5 (0: automatic)");
    if (dv != 0 && dv != 3 && dv != 5)
        return bad(r, find(r, "pi", "spline.degree_v"), "must be 3 or 5 (0: automatic)");
    c->pi.spline_degree_x = (int)dx;
    c->pi.spline_degree_v = (int)dv;
    c->pi.spline_hermite = (int)nh;
    return GP_OK;
}

static gp_status read_mc(reader *r, gp_case *c, double period) {
    gp_status st;
    if ((st = get_int(r, "mc", "samples", DEFAULT_MC_SAMPLES, 1, 1000000000000L,
                      &c->mc.samples)) != GP_OK ||
        (st = get_time(r, "mc", "dt", NULL, period / DEFAULT_MC_STEPS_PER_PERIOD, period,
                       &c->mc.dt)) != GP_OK)
        return st;
    if (!(c->mc.dt > 0))
        return bad(r, find(r, "mc", "dt"), "the time step must be positive (got %.17g)", c->mc.dt);
    if ((st = get_time(r, "mc", "rate_window", NULL, 0.0, period, &c->mc.rate_window)) != GP_OK)
        return st;
    if (!(c->mc.rate_window >= 0) || !isfinite(c->mc.rate_window))
        return bad(r, find(r, "mc", "rate_window"),
                   "the counting window must be >= 0 (0: T/100; got %.17g)",
                   c->mc.rate_window);
    c->mc.seed = DEFAULT_MC_SEED;
    gp_case_entry *e = find(r, "mc", "seed");
    if (e) {
        const char *s = e->value;
        char *end;
        errno = 0;
        unsigned long long seed = strtoull(s, &end, 10);
        while (isspace((unsigned char)*end))
            end++;
        if (!isdigit((unsigned char)s[0]) || *end || errno == ERANGE)
            return bad(r, e, "'%s' is not a seed (a whole number 0 .. 2^64-1)", s);
        c->mc.seed = seed;
    }
    return GP_OK;
}

static gp_status read_basin(reader *r, gp_case *c) {
    gp_status st;
    long nx = 0, nv = 0, maxp = 0;
    if ((st = get_int(r, "basin", "nx", DEFAULT_BASIN_NX, 1, 100000, &nx)) != GP_OK ||
        (st = get_int(r, "basin", "nv", DEFAULT_BASIN_NV, 1, 100000, &nv)) != GP_OK ||
        (st = get_int(r, "basin", "max_periods", DEFAULT_BASIN_MAX_PERIODS, 1, 100000000,
                      &maxp)) != GP_OK ||
        (st = get_number(r, "basin", "tol", NULL, DEFAULT_BASIN_TOL, &c->basin.tol)) != GP_OK)
        return st;
    if (!(c->basin.tol > 0))
        return bad(r, find(r, "basin", "tol"), "must be positive");
    c->basin.nx = (int)nx;
    c->basin.nv = (int)nv;
    c->basin.max_periods = (int)maxp;
    return GP_OK;
}

static gp_status read_display(reader *r, gp_case *c) {
    gp_status st;
    long nx = 0, nv = 0;
    if ((st = get_int(r, "display", "nx", (long)c->grid.x.cells * c->grid.points, 1, 100000,
                      &nx)) != GP_OK ||
        (st = get_int(r, "display", "nv", (long)c->grid.v.cells * c->grid.points, 1, 100000,
                      &nv)) != GP_OK)
        return st;
    c->display.nx = (int)nx;
    c->display.nv = (int)nv;
    return GP_OK;
}

/* [reliability] absorb: an absorbing half-plane (gp_absorb_parse). */
static gp_status read_reliability(reader *r, gp_case *c) {
    gp_case_entry *e = find(r, "reliability", "absorb");
    memset(&c->reliability, 0, sizeof c->reliability);
    if (!e)
        return GP_OK;
    gp_error pe;
    gp_error_clear(&pe);
    if (gp_absorb_parse(e->value, &c->reliability.absorb, &pe) != GP_OK)
        return bad(r, e, "%s", pe.message);
    return GP_OK;
}

/* Comment lines recording what [fit] and [physical] gave (the canonical text itself is
 * dimensionless). */
static char *provenance(const reader *r, const gp_case *c, const gp_physical_scales *sc) {
    size_t cap = 4096, n = 0;
    char *s = malloc(cap);
    if (!s)
        return NULL;
    n += (size_t)snprintf(s + n, cap - n,
                          "; gearpi case '%s', canonical form: every key with its effective "
                          "value\n; (dimensionless; period T = %.17g)\n",
                          c->name, gp_model_period(&c->model));
    if (c->fit.given)
        n += (size_t)snprintf(s + n, cap - n,
                              "; a0 a1 a3 from [fit]: lo = %.17g, hi = %.17g, contact = %.17g, "
                              "points = %d\n;   rms residual %.6g\n",
                              c->fit.lo, c->fit.hi, c->fit.contact, c->fit.points,
                              c->fit.residual);
    if (r->physical) {
        n += (size_t)snprintf(s + n, cap - n, "; converted from [physical] (docs/MODELS.md §5):\n");
        for (int i = 0; i < r->es.n && n < cap - 200; i++)
            if (!strcmp(r->es.e[i].section, "physical"))
                n += (size_t)snprintf(s + n, cap - n, ";   %s = %s\n", r->es.e[i].spelled,
                                      r->es.e[i].value);
        if (c->model.type == GP_MODEL_RATTLE)
            n += (size_t)snprintf(s + n, cap - n,
                                  "; scales: length b = %.6g m, time 1/w = %.6g s\n", sc->length,
                                  sc->time);
        else
            n += (size_t)snprintf(s + n, cap - n,
                                  "; scales: equivalent mass %.6g kg, static force %.6g N,\n;   "
                                  "w0 = %.6g rad/s, length b = %.6g m, time 1/w0 = %.6g s\n",
                                  sc->mass, sc->force, sc->w0, sc->length, sc->time);
    }
    return s;
}

static void base_name(const char *path, char *out, size_t n) {
    const char *b = strrchr(path, '/');
    b = b ? b + 1 : path;
    snprintf(out, n, "%s", b);
    char *dot = strrchr(out, '.');
    if (dot && dot != out)
        *dot = '\0';
}

static gp_status interpret(const char *text, const char *name, int n_set,
                           const char *const *set, gp_case *c, gp_error *err) {
    reader r = {{NULL, 0, 0, name, set}, err, GP_MODEL_SMOOTH, 0};
    gp_physical_scales sc = {0};
    gp_status st;
    if ((st = gp_case_collect(text, &r.es, err)) != GP_OK ||
        (st = gp_case_apply_sets(&r.es, n_set, set, err)) != GP_OK ||
        (st = check_known(&r, 0)) != GP_OK || (st = read_type(&r)) != GP_OK)
        goto done;
    r.physical = has_section(&r, "physical");
    if ((st = check_known(&r, 1)) != GP_OK || (st = read_model(&r, c, &sc)) != GP_OK)
        goto done;
    double period = gp_model_period(&c->model);
    if ((st = read_noise(&r, c)) != GP_OK || (st = read_initial(&r, c)) != GP_OK ||
        (st = read_grid(&r, c)) != GP_OK || (st = read_time(&r, c, period)) != GP_OK ||
        (st = read_pi(&r, c)) != GP_OK || (st = read_mc(&r, c, period)) != GP_OK ||
        (st = read_basin(&r, c)) != GP_OK || (st = read_display(&r, c)) != GP_OK ||
        (st = read_reliability(&r, c)) != GP_OK)
        goto done;
    for (int i = 0; i < r.es.n; i++) /* keys of the table not read for this case */
        if (!r.es.e[i].used) {
            st = bad(&r, &r.es.e[i], "is not used by this case");
            goto done;
        }
    char *comments = provenance(&r, c, &sc);
    if (!comments) {
        st = gp_error_set(err, GP_ERR_NOMEM, "out of memory");
        goto done;
    }
    st = gp_case_format(c, comments, &c->text, err);
    free(comments);
done:
    gp_case_entries_free(&r.es);
    return st;
}

gp_status gp_case_parse(const char *text, const char *name, int n_set, const char *const *set,
                        gp_case *c, gp_error *err) {
    if (!c)
        return gp_error_set(err, GP_ERR_INVALID, "gp_case_parse: no case given");
    memset(c, 0, sizeof *c);
    if (!text)
        return gp_error_set(err, GP_ERR_INVALID, "gp_case_parse: no text given");
    if (!name)
        name = "(case)";
    base_name(name, c->name, sizeof c->name);
    gp_status st = interpret(text, name, n_set, set, c, err);
    if (st != GP_OK) {
        free(c->text);
        memset(c, 0, sizeof *c);
    }
    return st;
}

gp_status gp_case_load(const char *path, int n_set, const char *const *set, gp_case *c,
                       gp_error *err) {
    if (!c)
        return gp_error_set(err, GP_ERR_INVALID, "gp_case_load: no case given");
    memset(c, 0, sizeof *c);
    if (!path)
        return gp_error_set(err, GP_ERR_INVALID, "gp_case_load: no path given");
    FILE *f = fopen(path, "rb");
    if (!f)
        return gp_error_set(err, GP_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    size_t cap = 8192, n = 0;
    char *text = malloc(cap);
    gp_status st = GP_OK;
    errno = 0;
    while (text) {
        n += fread(text + n, 1, cap - n - 1, f);
        if (n < cap - 1)
            break;
        if (cap >= ((size_t)16 << 20)) {
            st = gp_error_set(err, GP_ERR_CASE, "%s: larger than 16 MiB, not a case file", path);
            break;
        }
        char *t = realloc(text, 2 * cap);
        if (!t) {
            free(text);
            text = NULL;
            break;
        }
        text = t;
        cap *= 2;
    }
    int read_error = ferror(f) ? (errno ? errno : EIO) : 0; /* EISDIR for a directory */
    fclose(f);
    if (!text)
        return gp_error_set(err, GP_ERR_NOMEM, "%s: out of memory", path);
    if (st == GP_OK && read_error)
        st = gp_error_set(err, GP_ERR_IO, "%s: cannot read: %s", path, strerror(read_error));
    if (st == GP_OK) {
        text[n] = '\0';
        if (strlen(text) != n)
            st = gp_error_set(err, GP_ERR_CASE, "%s: contains a NUL byte, not a case file", path);
    }
    if (st == GP_OK)
        st = gp_case_parse(text, path, n_set, set, c, err);
    free(text);
    if (st == GP_OK)
        snprintf(c->path, sizeof c->path, "%s", path);
    return st;
}

void gp_case_free(gp_case *c) {
    if (!c)
        return;
    free(c->text);
    c->text = NULL;
}
