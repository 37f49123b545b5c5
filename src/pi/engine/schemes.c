/* The registry of path-integration schemes: the list of scheme_list.h (GP_SCHEME_LIST names
 * another list, for a build with more schemes: tests/toy). The source schemes on the
 * Gauss–Legendre grid (MODELS.md 3.1–3.3, source_scheme.h) share the source method; the
 * methods with their own discretisation (method.h) are their own scheme. The first entry
 * is the default scheme, of the case file and of gp_pi_opts_default. Adding a scheme is adding its file and one line to
 * the list; what the rest of the tree asks about a scheme is in its table
 * (gp_pi_scheme_info, gp_pi_method, gp_source_scheme). */
#include <stddef.h>
#include <stdio.h>
#include <strings.h>

#include "gearpi/model.h"

#include "pi/engine/method.h"
#include "pi/source/source_scheme.h"

#ifndef GP_SCHEME_LIST
#define GP_SCHEME_LIST "pi/engine/scheme_list.h"
#endif

#define GP_SCHEME_METHOD(m) extern const gp_pi_method m;
#define GP_SCHEME_SOURCE(s) extern const gp_source_scheme s;
#include GP_SCHEME_LIST
#undef GP_SCHEME_METHOD
#undef GP_SCHEME_SOURCE

typedef struct scheme_entry {
    const gp_pi_scheme_info *info;
    const gp_pi_method *method;    /* the engine's method */
    const gp_source_scheme *source; /* the source scheme (NULL for other methods) */
} scheme_entry;

static const scheme_entry registry[] = {
#define GP_SCHEME_METHOD(m) {&m.info, &m, NULL},
#define GP_SCHEME_SOURCE(s) {&s.info, &gp_pi_method_source, &s},
#include GP_SCHEME_LIST
#undef GP_SCHEME_METHOD
#undef GP_SCHEME_SOURCE
};
#define N_SCHEMES ((int)(sizeof registry / sizeof registry[0]))

static const scheme_entry *entry_find(const char *name) {
    if (!name)
        return NULL;
    for (int i = 0; i < N_SCHEMES; i++)
        if (!strcasecmp(registry[i].info->name, name))
            return &registry[i];
    return NULL;
}

int gp_pi_scheme_count(void) { return N_SCHEMES; }

const gp_pi_scheme_info *gp_pi_scheme_at(int i) {
    return i >= 0 && i < N_SCHEMES ? registry[i].info : NULL;
}

const gp_pi_scheme_info *gp_pi_scheme_find(const char *name) {
    const scheme_entry *e = entry_find(name);
    return e ? e->info : NULL;
}

const gp_source_scheme *gp_source_scheme_find(const char *name) {
    const scheme_entry *e = entry_find(name);
    return e ? e->source : NULL;
}

const gp_pi_method *gp_pi_method_find(const char *name) {
    const scheme_entry *e = entry_find(name);
    return e ? e->method : NULL;
}

gp_status gp_pi_scheme_check(const gp_pi_scheme_info *s, const gp_model *m, gp_error *err) {
    if (!s || !m)
        return gp_error_set(err, GP_ERR_INVALID, "path integration: no scheme or no model");
    const unsigned need = gp_model_excitation(m), missing = need & ~s->excitation;
    if (!missing)
        return GP_OK;
    char what[256], ok[256] = "";
    size_t used = 0;
    gp_excitation_names(missing, what, sizeof what);
    for (int i = 0; i < N_SCHEMES && used < sizeof ok; i++) {
        const gp_pi_scheme_info *o = registry[i].info;
        if ((o->models & (1u << m->type)) && !(need & ~o->excitation)) {
            int n = snprintf(ok + used, sizeof ok - used, "%s%s", used ? ", " : "", o->name);
            if (n < 0)
                break;
            used += (size_t)n;
        }
    }
    return gp_error_set(err, GP_ERR_UNSUPPORTED,
                        "path integration: scheme %s does not take the %s of this case (its "
                        "transition holds for the model's own excitation only; docs/EXCITATION.md); "
                        "use %s",
                        s->name, what, used ? ok : "Monte Carlo (no scheme takes it)");
}

const char *gp_pi_scheme_names(char *buf, size_t size, const char *sep) {
    size_t used = 0;
    if (size)
        buf[0] = '\0';
    for (int i = 0; i < N_SCHEMES && used < size; i++) {
        int n = snprintf(buf + used, size - used, "%s%s", i ? sep : "", registry[i].info->name);
        if (n < 0)
            break;
        used += (size_t)n;
    }
    return buf;
}
