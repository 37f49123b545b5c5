/* The case reader (docs/MODELS.md §7): collect the entries of the INI file
 * (case_collect.c), apply the --set overrides, then interpret and validate them section by
 * section into a gp_case, with messages that name the file, the line (or the override)
 * and the key. Which keys exist, their types, defaults, ranges and models: the key table
 * (gp_case_keys, src/case/case_keys.c); plain keys are read by their rows
 * (case_values.c), the keys with cross-key logic here: [fit] computes a0 a1 a3
 * (docs/MODELS.md §2.1, fit.h), [physical] converts gear data (§5, physical.h), D or S0,
 * the times in multiples of T, the scheme and the steady-state method. */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "gearpi/fit.h"
#include "gearpi/mc.h"
#include "gearpi/physical.h"
#include "gearpi/pi.h"
#include "io/case_excitation.h"
#include "io/case_reader.h"
#include "model/validate.h"

#define TWO_PI 6.283185307179586476925286766559
#define KAPPA_MEAN_TOL 1e-6    /* |duty kappa1 + (1 - duty) kappa2 - 1| allowed */

typedef gp_case_reader reader;
#define bad gp_case_bad
#define missing gp_case_missing
#define find gp_case_find
#define value_number gp_case_value_number
#define value_time gp_case_value_time
#define split_list gp_case_split_list

/* The row of a key (the table has every key the reader reads). */
static const gp_case_key *row(const char *section, const char *key) {
    return gp_case_key_find(section, key);
}

/* A key by its row, with the default def. */
static gp_status get_key(reader *r, const char *section, const char *key, gp_case *c,
                         double period, double def, const char *why) {
    return gp_case_read_key(r, row(section, key), c, period, def, why);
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

/* ---- sections ---------------------------------------------------------------------- */

/* "model fit physical ...": the sections of the key table, for a message. */
static void section_names(char *buf, size_t n) {
    int nk;
    const gp_case_key *k = gp_case_keys(&nk);
    buf[0] = '\0';
    for (int i = 0; i < nk; i++)
        if (i == 0 || strcmp(k[i].section, k[i - 1].section))
            snprintf(buf + strlen(buf), n - strlen(buf), "%s%s", buf[0] ? " " : "",
                     k[i].section);
}

/* Every entry must be a key of the table that applies to the model type. */
static gp_status check_known(reader *r, int typed) {
    for (int i = 0; i < r->es.n; i++) {
        if (!strcmp(r->es.e[i].section, "sweep")) { /* read by gearpi sweep (sweep.h) only */
            r->es.e[i].used = 1;
            continue;
        }
        const gp_case_entry *e = &r->es.e[i];
        if (!gp_case_section_known(e->section)) {
            char where[1200], known[256];
            gp_case_where(&r->es, e, where, sizeof where);
            section_names(known, sizeof known);
            return gp_error_set(r->err, GP_ERR_CASE,
                                "%s: unknown section [%s] (of key %s; known: %s)", where,
                                e->section, e->spelled, known);
        }
        const gp_case_key *k = gp_case_key_find(e->section, e->key);
        if (!k)
            return bad(r, e, "unknown key");
        if (!typed)
            continue;
        if (k->flags & GP_CASE_KEY_IN_MODEL) /* the model's own row, if it has the key */
            k = gp_case_model_key((int)r->type, e->key);
        if (!k || !(gp_case_key_models(k) & (1u << r->type)))
            return bad(r, e, "does not apply to model type %s", gp_model_type_name(r->type));
        if (r->physical && (k->flags & GP_CASE_KEY_FROM_PHYSICAL))
            return bad(r, e, "is computed from [physical]; give one or the other");
    }
    return GP_OK;
}

/* The registered model names: "a, b, c" (sep ", ") or "a, b or c" (last " or "). */
static void model_names(char *buf, size_t size, const char *last) {
    buf[0] = '\0';
    const int n = gp_model_count();
    for (int t = 0; t < n; t++)
        snprintf(buf + strlen(buf), size - strlen(buf), "%s%s",
                 t == 0 ? "" : (t == n - 1 ? last : ", "), gp_model_info_at(t)->name);
}

static gp_status read_type(reader *r) {
    char known[256];
    gp_case_entry *e = find(r, "model", "type");
    if (!e) {
        model_names(known, sizeof known, " or ");
        return missing(r, "model", "type", known);
    }
    char name[32];
    size_t n = strlen(e->value);
    if (n < sizeof name) {
        for (size_t i = 0; i <= n; i++)
            name[i] = (char)tolower((unsigned char)e->value[i]);
        if (gp_model_type_parse(name, &r->type) == 0)
            return GP_OK;
    }
    model_names(known, sizeof known, ", ");
    return bad(r, e, "unknown model type '%s' (known: %s)", e->value, known);
}

/* [physical]: fills the dimensionless parameters it determines; the scales go to text. */
static gp_status read_physical(reader *r, gp_model *m, gp_physical_scales *sc) {
    static const char *const why = "needed by [physical] for this model type";
    gp_error perr;
    gp_status st;
    if (r->type == GP_MODEL_RATTLE) {
        gp_rattle_gear g = {0};
        struct { const char *key; double *x; } f[] = {
            {"i1", &g.I1}, {"d1", &g.d1}, {"t1", &g.T1}, {"r1", &g.r1},
            {"b", &g.b},   {"a", &g.a},   {"w", &g.w}};
        for (size_t i = 0; i < sizeof f / sizeof f[0]; i++)
            if ((st = get_number(r, "physical", f[i].key, why, 0, f[i].x)) != GP_OK)
                return st;
        if ((st = get_number(r, "physical", "z1", NULL, 0, &g.z1)) != GP_OK)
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
        if ((st = get_number(r, "physical", "z1", NULL, 0, &g.z1)) != GP_OK)
            return st;
        if (r->type == GP_MODEL_SMOOTH) {
            if ((st = get_number(r, "physical", "k0", why, 0, &g.k0)) != GP_OK)
                return st;
            st = gp_physical_smooth(&g, m, sc, &perr);
        } else {
            if ((st = get_number(r, "physical", "k1", why, 0, &g.k1)) != GP_OK ||
                (st = get_number(r, "physical", "k2", why, 0, &g.k2)) != GP_OK ||
                (st = get_number(r, "physical", "duty", NULL, row("physical", "duty")->def_value,
                                   &g.duty)) != GP_OK)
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

/* The mesh stiffness of stage i of a two-stage train: k_i (constant), or k_i_hi and
 * k_i_lo with duty_i. */
static gp_status read_train_stiffness(reader *r, int i, double *hi, double *lo, double *duty) {
    char k[8], khi[8], klo[8], kd[8];
    snprintf(k, sizeof k, "k%d", i), snprintf(khi, sizeof khi, "k%d_hi", i);
    snprintf(klo, sizeof klo, "k%d_lo", i), snprintf(kd, sizeof kd, "duty%d", i);
    gp_case_entry *e = find(r, "physical", k), *ehi = find(r, "physical", khi);
    gp_case_entry *elo = find(r, "physical", klo);
    gp_status st = get_number(r, "physical", kd, NULL, row("physical", kd)->def_value, duty);
    if (st != GP_OK)
        return st;
    if (e && (ehi || elo))
        return bad(r, ehi ? ehi : elo, "give either %s (a constant stiffness) or %s and %s, "
                   "not both", k, khi, klo);
    if (e) {
        if ((st = value_number(r, e, e->value, hi)) == GP_OK)
            *lo = *hi;
        return st;
    }
    if (!ehi && !elo)
        return missing(r, "physical", k, "mesh stiffness in N/m (or k_hi and k_lo with duty)");
    const char *why = "the square-wave stiffness needs both phases";
    if ((st = get_number(r, "physical", khi, why, 0, hi)) != GP_OK)
        return st;
    return get_number(r, "physical", klo, why, 0, lo);
}

/* [physical] of the two-stage train (docs/MODELS.md §8.1, gp_physical_two_stage): the
 * model, both stages' scales and, with S_in, S_out, S_io, the noise intensities. */
static gp_status read_physical_train(reader *r, gp_case *c, gp_physical_scales *sc) {
    static const char *const why = "needed by [physical] for the two-stage train";
    gp_gear_train g = {0};
    struct { const char *key; double *x; } f[] = {
        {"j1", &g.J1},     {"j23", &g.J23},     {"j4", &g.J4}, {"r1", &g.r1}, {"r2", &g.r2},
        {"r3", &g.r3},     {"r4", &g.r4},       {"c1", &g.c1}, {"c2", &g.c2}, {"b", &g.b},
        {"t_in", &g.T_in}, {"t_out", &g.T_out}, {"z1", &g.z1}, {"z2", &g.z2}, {"z3", &g.z3},
        {"z4", &g.z4},     {"speed", &g.speed}};
    gp_status st;
    for (size_t i = 0; i < sizeof f / sizeof f[0]; i++)
        if ((st = get_number(r, "physical", f[i].key, why, 0, f[i].x)) != GP_OK)
            return st;
    if ((st = read_train_stiffness(r, 1, &g.k1_hi, &g.k1_lo, &g.duty1)) != GP_OK ||
        (st = read_train_stiffness(r, 2, &g.k2_hi, &g.k2_lo, &g.duty2)) != GP_OK)
        return st;
    static const char *const noise[3] = {"s_in", "s_out", "s_io"};
    double *S[3] = {&g.S_in, &g.S_out, &g.S_io};
    for (int i = 0; i < 3; i++) {
        c->physical.noise_given |= find(r, "physical", noise[i]) != NULL;
        if ((st = get_number(r, "physical", noise[i], NULL, 0, S[i])) != GP_OK)
            return st;
    }
    gp_error perr;
    if ((st = gp_physical_two_stage(&g, &c->model, c->physical.D, sc, &c->physical.scales2,
                                    &perr)) == GP_OK)
        return GP_OK;
    char name[16] = ""; /* the message starts with the field name: its entry for the line */
    sscanf(perr.message, "%15[A-Za-z0-9_]", name);
    for (char *p = name; *p; p++)
        *p = (char)tolower((unsigned char)*p);
    gp_case_entry *e = find(r, "physical", name);
    if (!e && !strncmp(name, "k", 1)) /* k1_hi of a constant k1 */
        e = find(r, "physical", (name[2] = '\0', name));
    if (e)
        return bad(r, e, "%s", perr.message);
    return gp_error_set(r->err, GP_ERR_CASE, "%s: [physical]: %s", r->es.file, perr.message);
}

/* [fit]: computes a0, a1, a3 of the smooth model. */
static gp_status read_fit(reader *r, gp_case *c) {
    static const char *const why = "needed by [fit]";
    gp_status st;
    const gp_case_entry *first = first_in_section(r, "fit");
    static const char *const keys[] = {"lo", "hi", "contact", "points"};
    for (int i = 0; i < 4; i++)
        if ((st = get_key(r, "fit", keys[i], c, 0, row("fit", keys[i])->def_value, why)) !=
            GP_OK)
            return st;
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

/* A required list of exactly n numbers (a d-dimensional model's matrices and vectors). */
static gp_status read_list(reader *r, const char *section, const char *key, const char *why,
                           int n, double *out) {
    gp_case_entry *e = find(r, section, key);
    if (!e)
        return missing(r, section, key, why);
    char buf[4096], *item[GP_CASE_ND_MAX_DOF * GP_CASE_ND_MAX_DOF + 1];
    if (strlen(e->value) >= sizeof buf)
        return bad(r, e, "list too long");
    int got = split_list(e->value, buf, sizeof buf, item, n + 1);
    if (got != n)
        return bad(r, e, "expected %d numbers separated by commas, got %s", n,
                   got < 0 ? "more" : "fewer");
    for (int i = 0; i < n; i++) {
        gp_status st = value_number(r, e, item[i], &out[i]);
        if (st != GP_OK)
            return st;
    }
    return GP_OK;
}

/* [model] of the linear model (docs/MODELS.md §8.3): dof, then C, K (N x N) and f (N). */
static gp_status read_nd_model(reader *r, gp_case *c) {
    gp_status st;
    if ((int)r->type == (int)GP_MODEL_TWO_STAGE) { /* §8.1: (x1, x2, v1, v2); its keys are gp_model's */
        c->nd.dof = 2;
        c->nd.d = 4;
        return GP_OK;
    }
    static const char *const why = "required for model type linear";
    if ((st = get_key(r, "model", "dof", c, 0, 0, why)) != GP_OK)
        return st;
    int N = c->nd.dof;
    c->nd.d = 2 * N;
    if ((st = read_list(r, "model", "C", why, N * N, c->nd.C)) != GP_OK ||
        (st = read_list(r, "model", "K", why, N * N, c->nd.K)) != GP_OK ||
        (st = read_list(r, "model", "f", why, N, c->nd.f)) != GP_OK)
        return st;
    return GP_OK;
}

static gp_status read_model(reader *r, gp_case *c, gp_physical_scales *sc) {
    gp_model *m = &c->model;
    gp_status st;
    m->type = r->type;
    char why[64];
    snprintf(why, sizeof why, "required for model type %s", gp_model_type_name(r->type));
    if (r->physical && (int)r->type == (int)GP_MODEL_TWO_STAGE) {
        if ((st = read_physical_train(r, c, sc)) != GP_OK)
            return st;
    } else if (r->physical && (st = read_physical(r, m, sc)) != GP_OK)
        return st;
    if (gp_model_is_nd(m) && (st = read_nd_model(r, c)) != GP_OK)
        return st;
    const gp_model_info *info = gp_model_info_at((int)r->type);
    const gp_case_key *k = info->keys; /* the model's own parameters, by their rows */
    for (int i = 0; i < info->n_keys; i++) {
        if ((k[i].flags & GP_CASE_KEY_CUSTOM) ||
            (r->physical && (k[i].flags & GP_CASE_KEY_FROM_PHYSICAL)) ||
            gp_case_excitation_skips(r, &k[i]))
            continue;
        if ((st = gp_case_read_key(r, &k[i], c, 0, k[i].def_value, why)) != GP_OK)
            return st;
    }
    if ((st = gp_case_read_excitation(r, c, sc)) != GP_OK) /* docs/MODELS.md §8.4 */
        return st;
    if (r->type == GP_MODEL_RATTLE)
        m->omega = 1;
    if (r->type == GP_MODEL_SMOOTH) {
        if (has_section(r, "fit")) {
            if ((st = read_fit(r, c)) != GP_OK)
                return st;
        } else {
            static const char *const coef[] = {"a0", "a1", "a3"};
            for (int i = 0; i < 3; i++) {
                const gp_case_key *ck = gp_case_model_key((int)r->type, coef[i]);
                if ((st = gp_case_read_key(r, ck, c, 0, 0,
                                           "give a0 a1 a3, or a [fit] section that computes "
                                           "them")) != GP_OK)
                    return st;
            }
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
    if (r->type == GP_MODEL_PIECEWISE && m->stiffness_kind == GP_STIFFNESS_OWN) {
        double mean = m->duty * m->kappa1 + (1 - m->duty) * m->kappa2;
        if (fabs(mean - 1) > KAPPA_MEAN_TOL) {
            gp_case_entry *e = find(r, "model", "kappa2");
            if (!e)
                e = find(r, "model", "kappa1");
            if (e)
                return bad(r, e,
                           "the stiffness must average to 1 (docs/MODELS.md §2.2): duty kappa1 + (1 - duty) "
                           "kappa2 = %.15g; with kappa1 = %.15g use kappa2 = %.15g",
                           mean, m->kappa1, (1 - m->duty * m->kappa1) / (1 - m->duty));
        }
    }
    return GP_OK;
}

/* [noise] D of a d-dimensional model: the N x N intensity, symmetric, with a
 * non-negative diagonal (its semidefiniteness is the engine's check). */
/* [noise] D11, D22 (required together) and D12 (default 0) of the two-stage train, in
 * place of the matrix D. */
static gp_status read_train_noise_keys(reader *r, gp_case *c) {
    static const char *const why = "D11 and D22 go together (D12 defaults to 0)";
    double D11, D22, D12;
    gp_status st;
    if ((st = get_number(r, "noise", "d11", why, 0, &D11)) != GP_OK ||
        (st = get_number(r, "noise", "d22", why, 0, &D22)) != GP_OK ||
        (st = get_number(r, "noise", "d12", NULL, 0, &D12)) != GP_OK)
        return st;
    c->nd.D[0] = D11, c->nd.D[1] = c->nd.D[2] = D12, c->nd.D[3] = D22;
    return GP_OK;
}

static gp_status read_nd_noise(reader *r, gp_case *c) {
    int N = c->nd.dof;
    gp_status st = GP_OK;
    gp_case_entry *e = find(r, "noise", "d");
    gp_case_entry *e11 = find(r, "noise", "d11"), *e22 = find(r, "noise", "d22");
    gp_case_entry *e12 = find(r, "noise", "d12");
    gp_case_entry *esep = e11 ? e11 : e22 ? e22 : e12;
    if (c->physical.noise_given) { /* from S_in, S_out, S_io (docs/MODELS.md §8.1) */
        gp_case_entry *s = find(r, "physical", "s_in");
        if (e || esep)
            return bad(r, e ? e : esep, "the noise is computed from [physical] S_in, S_out, "
                       "S_io%s; give one or the other", s ? "" : " (given there)");
        c->nd.D[0] = c->physical.D[0], c->nd.D[3] = c->physical.D[1];
        c->nd.D[1] = c->nd.D[2] = c->physical.D[2];
        e = s ? s : (gp_case_entry *)first_in_section(r, "physical");
    } else if (esep) {
        if (e)
            return bad(r, esep, "give either the matrix D or D11, D22, D12, not both (line of "
                       "D: %d)", e->line);
        st = read_train_noise_keys(r, c);
        e = esep;
    } else {
        st = read_list(r, "noise", "D", "the N x N noise intensity, row by row", N * N,
                       c->nd.D);
    }
    if (st != GP_OK)
        return st;
    for (int i = 0; i < N; i++) {
        if (!(c->nd.D[i * N + i] >= 0))
            return bad(r, e, "the diagonal of D must be >= 0 (D%d%d = %.15g)", i + 1, i + 1,
                       c->nd.D[i * N + i]);
        for (int j = 0; j < i; j++)
            if (c->nd.D[i * N + j] != c->nd.D[j * N + i])
                return bad(r, e, "D must be symmetric (D%d%d = %.15g, D%d%d = %.15g)", i + 1,
                           j + 1, c->nd.D[i * N + j], j + 1, i + 1, c->nd.D[j * N + i]);
    }
    c->noise.given = GP_NOISE_GIVEN_D;
    c->noise.given_value = c->nd.D[0];
    c->noise.D = c->nd.D[0];
    if ((int)r->type == (int)GP_MODEL_TWO_STAGE) { /* the kicks' context of the runs */
        const gp_model *m = &c->model;
        gp_nd_train *t = &c->nd.train;
        t->zeta1 = m->train.zeta1, t->zeta2 = m->train.zeta2, t->nu = m->train.nu;
        t->mu1 = m->train.mu1, t->mu2 = m->train.mu2, t->f1 = m->train.f1;
        t->f2 = m->train.f2, t->omega1 = m->train.omega1, t->omega2 = m->train.omega2;
        t->kappa1_hi = m->train.kappa1_hi, t->kappa1_lo = m->train.kappa1_lo;
        t->duty1 = m->train.duty1, t->kappa2_hi = m->train.kappa2_hi;
        t->kappa2_lo = m->train.kappa2_lo, t->duty2 = m->train.duty2;
        t->D11 = c->nd.D[0], t->D12 = c->nd.D[1], t->D22 = c->nd.D[3];
        gp_nd_split_model sm;
        gp_error e2;
        if (gp_nd_train_model(&sm, NULL, t, &e2) != GP_OK)
            return bad(r, e, "%s", e2.message);
    }
    return GP_OK;
}

/* [noise] type = ou and lambda (docs/MODELS.md §8.2): the state (x, v, eta), d = 3. */
static gp_status read_ou(reader *r, gp_case *c) {
    if (!(row("noise", "type")->models & (1u << r->type)))
        return GP_OK; /* the key table refuses the keys for the other models */
    gp_status st = get_key(r, "noise", "type", c, 0, 0, NULL);
    if (st != GP_OK)
        return st;
    if (!c->nd.ou)
        return GP_OK; /* lambda and grid.eta are then "not used by this case" */
    if ((st = get_key(r, "noise", "lambda", c, 0, 0, "the OU load's rate, 1/time")) != GP_OK)
        return st;
    c->nd.dof = 1;
    c->nd.d = 3;
    gp_nd_split_model m;
    gp_error e;
    if (gp_nd_ou_load_model(&m, &c->nd.ou_load, &c->model, -1.0, 1.0, c->nd.lambda,
                            c->noise.D, &e) != GP_OK)
        return bad(r, find(r, "noise", "type"), "%s", e.message);
    return GP_OK;
}

static gp_status read_noise(reader *r, gp_case *c) {
    if (gp_model_is_nd(&c->model))
        return read_nd_noise(r, c);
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
    return read_ou(r, c);
}

static gp_status read_initial(reader *r, gp_case *c) {
    gp_status st;
    if (gp_case_is_nd(c)) {
        int d = c->nd.d;
        if ((st = read_list(r, "initial", "mean", "one mean per coordinate", d, c->nd.mean)) !=
                GP_OK ||
            (st = read_list(r, "initial", "var", "one variance per coordinate", d,
                            c->nd.var)) != GP_OK)
            return st;
        for (int a = 0; a < d; a++)
            if (!(c->nd.var[a] > 0))
                return bad(r, find(r, "initial", "var"),
                           "variances must be positive (item %d is %.15g)", a + 1, c->nd.var[a]);
        if (c->nd.ou) { /* the plane's (x, v) part, for what reads it */
            c->initial.mean_x = c->nd.mean[0], c->initial.mean_v = c->nd.mean[1];
            c->initial.var_x = c->nd.var[0], c->initial.var_v = c->nd.var[1];
        }
        return GP_OK;
    }
    if ((st = get_key(r, "initial", "mean", c, 0, 0, NULL)) != GP_OK ||
        (st = get_key(r, "initial", "var", c, 0, 0, NULL)) != GP_OK)
        return st;
    if (!(c->initial.var_x > 0 && c->initial.var_v > 0))
        return bad(r, find(r, "initial", "var"), "variances must be positive (got %.15g, %.15g)",
                   c->initial.var_x, c->initial.var_v);
    return GP_OK;
}

/* [grid] of a d-dimensional model: x1 .. xN and v1 .. vN, each required. */
static gp_status read_nd_grid(reader *r, gp_case *c) {
    for (int a = 0; a < c->nd.d; a++) {
        char key[16];
        gp_case_nd_coord(c, a, key, sizeof key);
        gp_status st = get_key(r, "grid", key, c, 0, 0, NULL);
        if (st != GP_OK)
            return st;
        if (gp_case_nd_axis(c, a)->cells == 0)
            return missing(r, "grid", key, "lo, hi, cells of this coordinate's axis");
    }
    return GP_OK;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static gp_status read_time(reader *r, gp_case *c, double period) {
    gp_status st;
    static const char *const keys[] = {"dt", "start", "end"};
    for (int i = 0; i < 3; i++)
        if ((st = get_key(r, "time", keys[i], c, period, row("time", keys[i])->def_value,
                          NULL)) != GP_OK)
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

/* "scheme S is for model type M only; model type R: use A or B", from the registry (the
 * schemes that serve the case's model type R). */
static gp_status scheme_model_mismatch(reader *r, const gp_case_entry *e,
                                       const gp_pi_scheme_info *scheme) {
    char types[128] = "", serving[128] = "";
    const int n_models = gp_model_count() < 32 ? gp_model_count() : 32;
    for (int t = 0; t < n_models; t++)
        if (scheme->models & (1u << t))
            snprintf(types + strlen(types), sizeof types - strlen(types), "%s%s",
                     types[0] ? " or " : "", gp_model_type_name((gp_model_type)t));
    for (int i = 0; i < gp_pi_scheme_count(); i++)
        if (gp_pi_scheme_at(i)->models & (1u << r->type))
            snprintf(serving + strlen(serving), sizeof serving - strlen(serving), "%s%s",
                     serving[0] ? " or " : "", gp_pi_scheme_at(i)->name);
    return bad(r, e, "scheme %s is for model type %s only; model type %s: use %s", scheme->name,
               types, gp_model_type_name((gp_model_type)r->type), serving);
}

/* The scheme of a d-dimensional model: the d-dimensional engine's split passes (nd.h). */
#define ND_SCHEME "split"

static gp_status read_pi(reader *r, gp_case *c) {
    gp_status st;
    gp_case_entry *e = find(r, "pi", "scheme");
    if (gp_case_is_nd(c)) {
        if (e && strcasecmp(e->value, ND_SCHEME))
            return bad(r, e, "model type %s runs on the d-dimensional engine: its scheme is "
                             ND_SCHEME " (docs/NDIM.md)", gp_model_type_name(r->type));
        snprintf(c->pi.scheme, sizeof c->pi.scheme, ND_SCHEME);
        if ((st = get_key(r, "pi", "normalize", c, 0, 0, NULL)) != GP_OK)
            return st;
        return gp_case_read_plain(r, "pi", c, 0);
    }
    const gp_pi_scheme_info *scheme = e ? gp_pi_scheme_find(e->value) : gp_pi_scheme_at(0);
    if (!scheme) {
        char known[256];
        return bad(r, e, "unknown scheme '%s' (known: %s)", e->value,
                   gp_pi_scheme_names(known, sizeof known, ", "));
    }
    int served = 0; /* a model that no scheme serves (a plug-in for deterministic and Monte
                       Carlo runs) takes any name: the engine refuses a pi run */
    for (int i = 0; i < gp_pi_scheme_count() && !served; i++)
        served = (gp_pi_scheme_at(i)->models & (1u << r->type)) != 0;
    if (served && !(scheme->models & (1u << r->type)) && !e)
        return gp_error_set(r->err, GP_ERR_CASE,
                            "%s: pi.scheme: the default scheme %s does not serve model type %s; "
                            "give pi.scheme",
                            r->es.file, scheme->name, gp_model_type_name(r->type));
    if (served && !(scheme->models & (1u << r->type)))
        return scheme_model_mismatch(r, e, scheme);
    snprintf(c->pi.scheme, sizeof c->pi.scheme, "%s", scheme->name);
    if ((st = get_key(r, "pi", "normalize", c, 0, scheme->normalize_default, NULL)) !=
            GP_OK ||
        (st = gp_case_read_plain(r, "pi", c, 0)) != GP_OK)
        return st;
    gp_case_entry *ex = find(r, "pi", "extrapolate");
    if (ex && c->pi.extrapolate && !gp_case_is_nd(c))
        return bad(r, ex, "Richardson extrapolation is for the d-dimensional engine "
                          "(docs/NDIM.md §13); the plane schemes do not extrapolate");
    /* the periodic steady state of gearpi pi --steady (0: its defaults, steady.h) */
    gp_case_entry *sm = find(r, "pi", "steady_method");
    /* the acceleration's depth and budget; depth 0 is Arnoldi at once, the same as
     * steady_method = arnoldi, and a method that says otherwise is refused */
    gp_case_entry *sd = find(r, "pi", "steady_anderson_depth");
    gp_case_entry *sx = find(r, "pi", "steady_anderson_max");
    int depth = c->pi.steady_anderson_depth;
    if (sd && depth > 0 && c->pi.steady_arnoldi)
        return bad(r, sd, "%d differences for the Anderson acceleration, but steady_method = "
                          "arnoldi asks for ARPACK alone (depth 0)", depth);
    if (sd && depth == 0 && sm && !c->pi.steady_arnoldi)
        return bad(r, sd, "0 is Arnoldi at once (steady_method = arnoldi), but steady_method = "
                          "anderson asks for the acceleration (depth 1..100, default 30)");
    if (sd && depth == 0)
        c->pi.steady_arnoldi = 1;
    if (sx && c->pi.steady_arnoldi)
        return bad(r, sx, "the Anderson acceleration's budget, but the steady state is by "
                          "Arnoldi alone (steady_method = arnoldi or steady_anderson_depth = 0)");
    /* spline degrees: 3 or 5 (docs/SPLINE.md) */
    static const char *const degree[] = {"spline.degree_x", "spline.degree_v"};
    for (int i = 0; i < 2; i++) {
        if ((st = get_key(r, "pi", degree[i], c, 0, 0, NULL)) != GP_OK)
            return st;
        int d = i == 0 ? c->pi.spline_degree_x : c->pi.spline_degree_v;
        if (d != 0 && d != 3 && d != 5)
            return bad(r, find(r, "pi", degree[i]), "must be 3 or 5 (0: automatic)");
    }
    return GP_OK;
}

static gp_status read_mc(reader *r, gp_case *c, double period) {
    gp_status st;
    if ((st = get_key(r, "mc", "dt", c, period, period / GP_MC_STEPS_PER_PERIOD_DEFAULT,
                      NULL)) != GP_OK)
        return st;
    if (!(c->mc.dt > 0))
        return bad(r, find(r, "mc", "dt"), "the time step must be positive (got %.17g)", c->mc.dt);
    if ((st = get_key(r, "mc", "rate_window", c, period, 0, NULL)) != GP_OK)
        return st;
    if (!(c->mc.rate_window >= 0) || !isfinite(c->mc.rate_window))
        return bad(r, find(r, "mc", "rate_window"),
                   "the counting window must be >= 0 (0: T/%d; got %.17g)",
                   GP_MC_RATE_WINDOW_PARTS_DEFAULT, c->mc.rate_window);
    return gp_case_read_plain(r, "mc", c, period); /* samples, seed */
}

/* [display]: the default is the grid's resolution, cells x points per axis. */
static gp_status read_display(reader *r, gp_case *c) {
    gp_status st;
    if ((st = get_key(r, "display", "nx", c, 0, (double)c->grid.x.cells * c->grid.points,
                      NULL)) != GP_OK ||
        (st = get_key(r, "display", "nv", c, 0, (double)c->grid.v.cells * c->grid.points,
                      NULL)) != GP_OK)
        return st;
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
        if ((int)c->model.type == (int)GP_MODEL_TWO_STAGE) {
            const gp_physical_scales *s2 = &c->physical.scales2;
            n += (size_t)snprintf(s + n, cap - n,
                                  "; scales: m1 = %.6g kg, m2 = %.6g kg, mean k1 = %.6g N/m, "
                                  "mean k2 = %.6g N/m,\n;   w1 = %.6g rad/s, w2 = %.6g rad/s, "
                                  "length b = %.6g m, time 1/w1 = %.6g s,\n;   mesh "
                                  "frequencies %.6g and %.6g rad/s (%.6g and %.6g Hz)\n",
                                  sc->mass, s2->mass, sc->stiffness, s2->stiffness, sc->w0,
                                  sc->w0 * c->model.train.nu, sc->length, sc->time,
                                  sc->mesh_frequency, s2->mesh_frequency,
                                  sc->mesh_frequency / TWO_PI, s2->mesh_frequency / TWO_PI);
            if (c->physical.noise_given)
                n += (size_t)snprintf(s + n, cap - n,
                                      "; noise D11 = %.6g, D22 = %.6g, D12 = %.6g from S_in, "
                                      "S_out, S_io\n", c->physical.D[0], c->physical.D[1],
                                      c->physical.D[2]);
        } else if (c->model.type == GP_MODEL_RATTLE)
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
    c->physical.given = r.physical; /* the scales, for the keys read after the model */
    if (r.physical)
        c->physical.scales = sc;
    double period = gp_model_period(&c->model);
    if ((st = read_noise(&r, c)) != GP_OK || (st = read_initial(&r, c)) != GP_OK ||
        (st = gp_case_read_plain(&r, "grid", c, period)) != GP_OK ||
        (gp_case_is_nd(c) && (st = read_nd_grid(&r, c)) != GP_OK) ||
        (st = read_time(&r, c, period)) != GP_OK || (st = read_pi(&r, c)) != GP_OK ||
        (st = read_mc(&r, c, period)) != GP_OK ||
        (st = gp_case_read_plain(&r, "basin", c, period)) != GP_OK ||
        (!gp_model_is_nd(&c->model) && (st = read_display(&r, c)) != GP_OK) ||
        (st = gp_case_read_plain(&r, "reliability", c, period)) != GP_OK)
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
