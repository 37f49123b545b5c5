/* The table of path-integration schemes: the source schemes on the Gauss–Legendre grid
 * (MODELS.md §3.1–3.3, source_scheme.h) and the methods with their own discretisation
 * (method.h). Adding a scheme is adding its file and one line here. */
#include <string.h>

#include "pi/method.h"
#include "pi/source_scheme.h"

static const gp_source_scheme *const source_schemes[] = {
    &gp_source_scheme_closed_form,
    &gp_source_scheme_closure,
    &gp_source_scheme_degenerate,
};

/* Methods with their own discretisation, e.g. the interpolation scheme of MODELS.md §3.4. */
static const gp_pi_method *const other_methods[] = {&gp_pi_method_spline};

const gp_source_scheme *gp_source_scheme_find(const char *name) {
    if (!name)
        return NULL;
    for (size_t i = 0; i < sizeof source_schemes / sizeof source_schemes[0]; i++)
        if (!strcmp(source_schemes[i]->name, name))
            return source_schemes[i];
    return NULL;
}

const gp_pi_method *gp_pi_method_find(const char *name) {
    if (gp_source_scheme_find(name))
        return &gp_pi_method_source;
    for (size_t i = 0; i < sizeof other_methods / sizeof other_methods[0]; i++)
        if (other_methods[i] && name && !strcmp(other_methods[i]->name, name))
            return other_methods[i];
    return NULL;
}

const char *gp_pi_method_names(void) { return "spline closed-form closure degenerate"; }
