/* The canonical text of a case: every section and key with its effective value
 * (numbers in the shortest of %.15g, %.16g, %.17g that reads back as the same double),
 * sections and keys sorted by name. It is dimensionless and loadable: a case read from it is the
 * same case. Results keep it as an attribute; `gearpi convert` prints it. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/reliability.h"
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

static const char *on_off(int x) { return x ? "on" : "off"; }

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

static void key_int(text_buf *b, const char *key, long x) { put(b, "%s = %ld\n", key, x); }

static void key_axis(text_buf *b, const char *key, const gp_axis *a) {
    put(b, "%s = ", key);
    num(b, a->lo);
    put(b, ", ");
    num(b, a->hi);
    put(b, ", %d\n", a->cells);
}

static void key_pair(text_buf *b, const char *key, double x, double y) {
    put(b, "%s = ", key);
    num(b, x);
    put(b, ", ");
    num(b, y);
    put(b, "\n");
}

gp_status gp_case_format(const gp_case *c, const char *comments, char **out, gp_error *err) {
    text_buf b = {malloc(4096), 0, 4096, 0};
    if (!b.s)
        return gp_error_set(err, GP_ERR_NOMEM, "out of memory for the case text");
    b.s[0] = '\0';
    const gp_model *m = &c->model;
    if (comments)
        put(&b, "%s", comments);

    put(&b, "\n[basin]\n");
    key_int(&b, "max_periods", c->basin.max_periods);
    key_int(&b, "nv", c->basin.nv);
    key_int(&b, "nx", c->basin.nx);
    key_num(&b, "tol", c->basin.tol);

    put(&b, "\n[display]\n");
    key_int(&b, "nv", c->display.nv);
    key_int(&b, "nx", c->display.nx);

    put(&b, "\n[grid]\n");
    key_int(&b, "points", c->grid.points);
    key_axis(&b, "v", &c->grid.v);
    key_axis(&b, "x", &c->grid.x);

    put(&b, "\n[initial]\n");
    key_pair(&b, "mean", c->initial.mean_x, c->initial.mean_v);
    key_pair(&b, "var", c->initial.var_x, c->initial.var_v);

    put(&b, "\n[mc]\n");
    key_num(&b, "dt", c->mc.dt);
    if (c->mc.rate_window > 0) /* only when set: other cases keep their text */
        key_num(&b, "rate_window", c->mc.rate_window);
    key_int(&b, "samples", c->mc.samples);
    put(&b, "seed = %llu\n", c->mc.seed);

    put(&b, "\n[model]\n");
    switch (m->type) {
    case GP_MODEL_SMOOTH:
        key_num(&b, "a0", m->a0);
        key_num(&b, "a1", m->a1);
        key_num(&b, "a3", m->a3);
        key_num(&b, "eps", m->eps);
        key_num(&b, "f0", m->f0);
        key_num(&b, "f1", m->f1);
        key_num(&b, "omega", m->omega);
        put(&b, "type = smooth\n");
        key_num(&b, "zeta", m->zeta);
        break;
    case GP_MODEL_PIECEWISE:
        key_num(&b, "alpha", m->alpha);
        key_num(&b, "duty", m->duty);
        key_num(&b, "f0", m->f0);
        key_num(&b, "f1", m->f1);
        key_num(&b, "kappa1", m->kappa1);
        key_num(&b, "kappa2", m->kappa2);
        key_num(&b, "omega", m->omega);
        put(&b, "type = piecewise\n");
        break;
    case GP_MODEL_RATTLE:
        key_num(&b, "alpha", m->alpha);
        key_num(&b, "f0", m->f0);
        key_num(&b, "f1", m->f1);
        key_num(&b, "restitution", m->restitution);
        put(&b, "type = rattle\n");
        break;
    }

    put(&b, "\n[noise]\n");
    if (c->noise.given == GP_NOISE_GIVEN_S0) {
        put(&b, "; D = 2 pi S0 = ");
        num(&b, c->noise.D);
        put(&b, "\n");
        key_num(&b, "S0", c->noise.given_value);
    } else {
        key_num(&b, "D", c->noise.D);
    }

    put(&b, "\n[pi]\nnormalize = %s\nrenormalize = %s\nscheme = %s\n", on_off(c->pi.normalize),
        on_off(c->pi.renormalize), c->pi.scheme);
    key_num(&b, "mass_warning", c->pi.mass_warning);
    key_num(&b, "truncation", c->pi.truncation);
    if (c->pi.spline_outside) /* spline options only when set: other cases keep their text */
        put(&b, "spline.outside = tail\n");
    if (c->pi.spline_wall_rest_point)
        put(&b, "spline.wall_rest = point\n");
    if (c->pi.spline_degree_x)
        put(&b, "spline.degree_x = %d\n", c->pi.spline_degree_x);
    if (c->pi.spline_degree_v)
        put(&b, "spline.degree_v = %d\n", c->pi.spline_degree_v);
    if (c->pi.spline_hermite)
        put(&b, "spline.hermite = %d\n", c->pi.spline_hermite);
    if (c->pi.steady_gap_min > 0) /* steady options only when set, as the spline's */
        key_num(&b, "steady_gap_min", c->pi.steady_gap_min);
    if (c->pi.steady_tol > 0)
        key_num(&b, "steady_tol", c->pi.steady_tol);
    if (c->pi.steady_arnoldi)
        put(&b, "steady_method = arnoldi\n");
    if (c->pi.steady_anderson_depth)
        put(&b, "steady_anderson_depth = %d\n", c->pi.steady_anderson_depth);
    if (c->pi.steady_anderson_max)
        put(&b, "steady_anderson_max = %ld\n", c->pi.steady_anderson_max);

    if (c->reliability.absorb.active) { /* only when set: other cases keep their text */
        char region[64];
        gp_absorb_format(&c->reliability.absorb, region, sizeof region);
        put(&b, "\n[reliability]\nabsorb = %s\n", region);
    }

    put(&b, "\n[time]\n");
    key_num(&b, "dt", c->time.dt);
    key_num(&b, "end", c->time.end);
    put(&b, "output = ");
    for (int i = 0; i < c->time.n_output; i++) { /* 4 a line: lines stay short for the reader */
        put(&b, "%s", i == 0 ? "" : (i % 4 ? ", " : ",\n    "));
        num(&b, c->time.output[i]);
    }
    put(&b, "\n");
    key_num(&b, "start", c->time.start);
    if (b.failed) {
        free(b.s);
        return gp_error_set(err, GP_ERR_NOMEM, "out of memory for the case text");
    }
    *out = b.s;
    return GP_OK;
}
