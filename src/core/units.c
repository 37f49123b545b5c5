/* Physical units (see gearpi/units.h, docs/UNITS.md): the scale of each quantity and the
 * table of unit names. */
#include "gearpi/units.h"

#include <math.h>
#include <string.h>

#define TWO_PI 6.283185307179586476925286766559

double gp_physical_scale(const gp_physical_scales *s, gp_quantity q) {
    switch (q) {
    case GP_QUANTITY_NUMBER:
        return 1;
    case GP_QUANTITY_LENGTH:
        return s->length;
    case GP_QUANTITY_VELOCITY:
        return s->velocity;
    case GP_QUANTITY_TIME:
        return s->time;
    case GP_QUANTITY_RATE:
    case GP_QUANTITY_FREQUENCY:
        return s->w0;
    case GP_QUANTITY_FORCE:
        return s->force_unit;
    case GP_QUANTITY_STIFFNESS:
        return s->stiffness;
    case GP_QUANTITY_COUNT:
        break;
    }
    return NAN;
}

typedef struct {
    const char *name;
    gp_quantity quantity;
    double si;
} unit_row;

static const unit_row units[] = {
    {"1", GP_QUANTITY_NUMBER, 1},        {"", GP_QUANTITY_NUMBER, 1},
    {"m", GP_QUANTITY_LENGTH, 1},        {"mm", GP_QUANTITY_LENGTH, 1e-3},
    {"um", GP_QUANTITY_LENGTH, 1e-6},    {"\xc2\xb5m", GP_QUANTITY_LENGTH, 1e-6},
    {"nm", GP_QUANTITY_LENGTH, 1e-9},    {"m/s", GP_QUANTITY_VELOCITY, 1},
    {"m_s", GP_QUANTITY_VELOCITY, 1},    {"mm/s", GP_QUANTITY_VELOCITY, 1e-3},
    {"mm_s", GP_QUANTITY_VELOCITY, 1e-3}, {"s", GP_QUANTITY_TIME, 1},
    {"ms", GP_QUANTITY_TIME, 1e-3},      {"us", GP_QUANTITY_TIME, 1e-6},
    {"1/s", GP_QUANTITY_RATE, 1},        {"/s", GP_QUANTITY_RATE, 1},
    {"per_s", GP_QUANTITY_RATE, 1},      {"rad/s", GP_QUANTITY_FREQUENCY, 1},
    {"rad_s", GP_QUANTITY_FREQUENCY, 1}, {"Hz", GP_QUANTITY_FREQUENCY, TWO_PI},
    {"kHz", GP_QUANTITY_FREQUENCY, 1e3 * TWO_PI}, {"N", GP_QUANTITY_FORCE, 1},
    {"kN", GP_QUANTITY_FORCE, 1e3},      {"N/m", GP_QUANTITY_STIFFNESS, 1},
    {"N_per_m", GP_QUANTITY_STIFFNESS, 1}, {"N/mm", GP_QUANTITY_STIFFNESS, 1e3},
    {"N_per_mm", GP_QUANTITY_STIFFNESS, 1e3}, {"N/um", GP_QUANTITY_STIFFNESS, 1e6},
    {"N_per_um", GP_QUANTITY_STIFFNESS, 1e6},
};

gp_status gp_unit_parse(const char *name, const gp_physical_scales *s, gp_unit *u,
                        gp_error *err) {
    if (!name || !u)
        return gp_error_set(err, GP_ERR_INVALID, "unit: no name given");
    if (!strcmp(name, "rpm")) {
        /* input speed n (rev/min) -> mesh frequency z1 * 2 pi n / 60 rad/s */
        if (!s || !(s->teeth > 0) || !isfinite(s->teeth))
            return gp_error_set(err, GP_ERR_INVALID,
                                "unit rpm: needs the teeth of the input gear (physical.z1)");
        u->quantity = GP_QUANTITY_FREQUENCY;
        u->si = s->teeth * TWO_PI / 60;
        return GP_OK;
    }
    for (size_t i = 0; i < sizeof units / sizeof units[0]; i++)
        if (!strcmp(name, units[i].name)) {
            u->quantity = units[i].quantity;
            u->si = units[i].si;
            return GP_OK;
        }
    return gp_error_set(err, GP_ERR_INVALID,
                        "unknown unit '%s' (known: 1 m mm um nm m/s mm/s s ms us 1/s rad/s Hz "
                        "kHz rpm N kN N/m N/mm N/um)",
                        name);
}

/* The factor f with x~ = x f for values in unit. */
static gp_status factor(const gp_physical_scales *s, const char *unit, double *f,
                        gp_error *err) {
    gp_unit u;
    gp_status st = gp_unit_parse(unit, s, &u, err);
    if (st != GP_OK)
        return st;
    double scale = u.quantity == GP_QUANTITY_NUMBER ? 1 : s ? gp_physical_scale(s, u.quantity)
                                                            : NAN;
    if (!(scale > 0) || !isfinite(scale))
        return gp_error_set(err, GP_ERR_INVALID,
                            "unit %s: the scales do not define it (no [physical] section?)",
                            unit);
    *f = u.si / scale;
    return GP_OK;
}

gp_status gp_units_to_dimensionless(const gp_physical_scales *s, const char *unit,
                                    double *values, size_t n, gp_error *err) {
    double f = 1;
    gp_status st = factor(s, unit, &f, err);
    if (st != GP_OK)
        return st;
    for (size_t i = 0; i < n; i++)
        values[i] *= f;
    return GP_OK;
}

gp_status gp_units_from_dimensionless(const gp_physical_scales *s, const char *unit,
                                      double *values, size_t n, gp_error *err) {
    double f = 1;
    gp_status st = factor(s, unit, &f, err);
    if (st != GP_OK)
        return st;
    for (size_t i = 0; i < n; i++)
        values[i] /= f;
    return GP_OK;
}
