/* The registry of path-integration schemes: one line per scheme. The source schemes on the
 * Gauss–Legendre grid (MODELS.md 3.1–3.3, source_scheme.h) share the source method; the
 * methods with their own discretisation (method.h) are their own scheme. The first line is
 * the default scheme. Adding a scheme is adding its file and one line here. */
#include <stddef.h>
#include <stdio.h>
#include <strings.h>

#include "pi/method.h"
#include "pi/source_scheme.h"

typedef struct scheme_entry {
    const gp_pi_scheme_info *info;
    const gp_pi_method *method;    /* the engine's method */
    const gp_source_scheme *source; /* the source scheme (NULL for other methods) */
} scheme_entry;

static const scheme_entry registry[] = {
    {&gp_pi_method_spline.info, &gp_pi_method_spline, NULL},
    {&gp_source_scheme_closed_form.info, &gp_pi_method_source, &gp_source_scheme_closed_form},
    {&gp_source_scheme_closure.info, &gp_pi_method_source, &gp_source_scheme_closure},
    {&gp_source_scheme_degenerate.info, &gp_pi_method_source, &gp_source_scheme_degenerate},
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
