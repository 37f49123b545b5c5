/* Physical units (docs/MODELS.md §5, docs/UNITS.md): the scales that turn the dimensionless
 * quantities of a case into SI units, and the conversion of values between the two systems
 * by quantity and unit name. A dimensionless value q~ of a quantity is q = q~ * scale in SI,
 * with the scale of gp_physical_scale (length: the half backlash b in m; time: 1/w0 in s;
 * ...). Numerics layer: no I/O, no state. */
#ifndef GEARPI_UNITS_H
#define GEARPI_UNITS_H

#include <stddef.h>

#include "gearpi/error.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

/* The scales of a case given in gear data ([physical]). Gear pair (chapters 2 and 3):
 * x = b x~, t = t~ / w0, w0 = sqrt(k_ref / m); rattling gear (chapter 4): t = t~ / w,
 * with the equivalent mass I1 / r1^2 on the line of action. */
typedef struct gp_physical_scales {
    double mass;     /* equivalent mass m, kg: J1 J2 / (J1 r2^2 + J2 r1^2) (rattle: I1 / r1^2) */
    double force;    /* static force F on the line of action, N (rattle: T1 / r1) */
    double w0;       /* natural frequency used as time scale, rad/s (rattle: w) */
    double length;   /* b, m */
    double time;     /* 1 / w0, s */
    double velocity; /* b w0, m/s */
    double force_unit; /* m b w0^2 = k_ref b, N: the force of one dimensionless unit */
    double stiffness;  /* k_ref = m w0^2, N/m: the reference mesh stiffness (k0, or the mean
                          k_m of the square wave; rattle: m w^2) */
    double mesh_frequency; /* wm, rad/s: the mesh (excitation) frequency (rattle: w) */
    double teeth;          /* z1, teeth of the input gear (0: not given; then no rpm) */
} gp_physical_scales;

/* The quantities that carry units. */
typedef enum gp_quantity {
    GP_QUANTITY_NUMBER = 0, /* the same number in both systems (probability, ratio) */
    GP_QUANTITY_LENGTH,     /* displacement, transmission error: scale b, m */
    GP_QUANTITY_VELOCITY,   /* scale b w0, m/s */
    GP_QUANTITY_TIME,       /* scale 1 / w0, s */
    GP_QUANTITY_RATE,       /* events per unit time: scale w0, 1/s */
    GP_QUANTITY_FREQUENCY,  /* angular frequency: scale w0, rad/s */
    GP_QUANTITY_FORCE,      /* scale m b w0^2, N */
    GP_QUANTITY_STIFFNESS,  /* scale k_ref, N/m (kappa = k / k_ref) */
    GP_QUANTITY_COUNT
} gp_quantity;

/* The SI value of one dimensionless unit of q (1 for GP_QUANTITY_NUMBER; NaN for an unknown
 * q). */
double gp_physical_scale(const gp_physical_scales *s, gp_quantity q);

/* A unit: its quantity and its size in SI units (um: length, 1e-6 m). */
typedef struct gp_unit {
    gp_quantity quantity;
    double si;
} gp_unit;

/* The unit called name: "1" or "" (a number); m mm um (or µm) nm; m/s mm/s (also m_s,
 * mm_s); s ms us; 1/s (also /s, per_s); rad/s (also rad_s) Hz kHz rpm; N kN; N/m N/mm N/um
 * (also N_per_m, N_per_mm, N_per_um). rpm is the speed of the input gear, whose mesh
 * frequency is z1 times its shaft frequency: it needs s with s->teeth > 0 (s may be NULL for
 * the other units). GP_ERR_INVALID names an unknown unit. */
gp_status gp_unit_parse(const char *name, const gp_physical_scales *s, gp_unit *u,
                        gp_error *err);

/* Convert n values in place: from the unit called unit to dimensionless
 * (x~ = x * u.si / scale), or back (x = x~ * scale / u.si). GP_ERR_INVALID for an unknown
 * unit or scales that do not define the quantity (a zero or non-finite scale). */
gp_status gp_units_to_dimensionless(const gp_physical_scales *s, const char *unit,
                                    double *values, size_t n, gp_error *err);
gp_status gp_units_from_dimensionless(const gp_physical_scales *s, const char *unit,
                                      double *values, size_t n, gp_error *err);

GP_END_DECLS

#endif
