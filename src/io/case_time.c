/* Times of a case (MODELS.md §7): a number, or a multiple of the period T written as
 * "T", "25.25T", "2*T", "T/12", "3T/4", "-T/4" (spaces allowed between the parts);
 * and the names of the path-integration schemes. */
#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "gearpi/case.h"

static const char *skip_space(const char *s) {
    while (isspace((unsigned char)*s))
        s++;
    return s;
}

/* A decimal number at s (no sign handling beyond strtod's); NULL if none. */
static const char *number(const char *s, double *x) {
    if (!(isdigit((unsigned char)*s) || *s == '.' || *s == '+' || *s == '-'))
        return NULL;
    char *end;
    *x = strtod(s, &end);
    if (end == s)
        return NULL;
    return end;
}

gp_status gp_parse_time(const char *text, double period, double *out, gp_error *err) {
    if (!text)
        return gp_error_set(err, GP_ERR_INVALID, "no time given");
    const char *s = skip_space(text);
    double coef = 1, sign = 1, divisor = 1;
    int have_coef = 0, have_t = 0;
    if ((*s == '-' || *s == '+') && (s[1] == 'T' || s[1] == 't' || isspace((unsigned char)s[1]))) {
        sign = *s == '-' ? -1 : 1; /* "-T/4" */
        s = skip_space(s + 1);
    }
    const char *p = number(s, &coef);
    if (p) {
        have_coef = 1;
        s = skip_space(p);
        if (*s == '*')
            s = skip_space(s + 1);
    } else {
        coef = 1;
    }
    if (*s == 'T' || *s == 't') {
        have_t = 1;
        s = skip_space(s + 1);
    } else if (!have_coef) {
        return gp_error_set(err, GP_ERR_INVALID,
                            "'%s' is not a time (a number or a multiple of the period: "
                            "0.5, 25.25T, T/12, 3T/4)",
                            text);
    }
    if (*s == '/') {
        s = skip_space(s + 1);
        p = number(s, &divisor);
        if (!p)
            return gp_error_set(err, GP_ERR_INVALID, "'%s': expected a number after '/'", text);
        s = skip_space(p);
        if (divisor == 0)
            return gp_error_set(err, GP_ERR_INVALID, "'%s': division by zero", text);
    }
    if (*s)
        return gp_error_set(err, GP_ERR_INVALID,
                            "'%s' is not a time (a number or a multiple of the period: "
                            "0.5, 25.25T, T/12, 3T/4)",
                            text);
    if (have_t && !(isfinite(period) && period > 0))
        return gp_error_set(err, GP_ERR_INVALID, "'%s': the period T is not known", text);
    double t = sign * coef * (have_t ? period : 1.0) / divisor;
    if (!isfinite(coef) || !isfinite(divisor) || !isfinite(t))
        return gp_error_set(err, GP_ERR_INVALID, "'%s' is not a finite time", text);
    *out = t;
    return GP_OK;
}

static const char *const scheme_names[] = {"spline", "closed-form", "closure", "degenerate"};

const char *gp_scheme_name(gp_scheme s) {
    if ((int)s < 0 || (int)s >= (int)(sizeof scheme_names / sizeof scheme_names[0]))
        return NULL;
    return scheme_names[s];
}

int gp_scheme_parse(const char *name, gp_scheme *s) {
    if (!name)
        return -1;
    for (int i = 0; i < (int)(sizeof scheme_names / sizeof scheme_names[0]); i++) {
        if (!strcasecmp(name, scheme_names[i])) {
            *s = (gp_scheme)i;
            return 0;
        }
    }
    return -1;
}
