/* From gear data (SI units) to the dimensionless parameters of MODELS.md §2, by the scalings
 * of MODELS.md §5. Chapters 2 and 3: a gear pair reduced to its relative displacement along
 * the line of action, x = b x~, t = t~ / w0. Chapter 4: a rattling gear, t = t~ / w,
 * x = b x~. Only the parameters that carry units are converted; dimensionless ones
 * (eps, a0 a1 a3, restitution) stay in the model as given. */
#ifndef GEARPI_PHYSICAL_H
#define GEARPI_PHYSICAL_H

#include "gearpi/error.h"
#include "gearpi/model.h"
#include "gearpi/units.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

/* A gear pair (chapters 2 and 3). */
typedef struct gp_gear_pair {
    double J1, J2;   /* mass moments of inertia of pinion and gear, kg m^2 (> 0) */
    double r1, r2;   /* base radii, m (> 0) */
    double k0;       /* mean mesh stiffness, N/m (chapter 2, > 0) */
    double k1, k2;   /* square-wave mesh stiffness phases, N/m (chapter 3, > 0) */
    double duty;     /* Th / Tm, share of the mesh period with stiffness k1 (chapter 3) */
    double c;        /* mesh damping, N s/m (> 0) */
    double b;        /* half backlash, m (> 0) */
    double T1, T2;   /* torques on pinion and gear, N m, combined as in MODELS.md §5 */
    double wm;       /* mesh (excitation) frequency, rad/s (> 0) */
    double F1;       /* amplitude of the harmonic excitation force on the line of action, N */
    double z1;       /* teeth of the pinion (input gear), for its speed in rpm; 0: not given */
} gp_gear_pair;

/* A rattling gear (chapter 4). */
typedef struct gp_rattle_gear {
    double I1; /* mass moment of inertia of the rattling gear, kg m^2 (> 0) */
    double d1; /* viscous damping of the gear, N m s (> 0) */
    double T1; /* drag torque on the gear, N m */
    double r1; /* base radius, m (> 0) */
    double b;  /* half backlash, m (> 0) */
    double a;  /* amplitude of the driving gear's displacement along the line of action, m */
    double w;  /* frequency of the driving motion, rad/s (> 0) */
    double z1; /* teeth of the driving gear, for its speed in rpm; 0: not given */
} gp_rattle_gear;

/* The scales of a conversion: gp_physical_scales of units.h (x = length * x~,
 * t = time * t~, ...). */

/* Chapter 2: sets zeta, omega, f0, f1 of m (type, eps, a0, a1, a3 untouched) from g's
 * J1 J2 r1 r2 k0 c b T1 T2 wm F1. scales may be NULL. GP_ERR_INVALID names a bad field. */
gp_status gp_physical_smooth(const gp_gear_pair *g, gp_model *m, gp_physical_scales *scales,
                             gp_error *err);

/* Chapter 3: sets alpha, omega, f0, f1, kappa1, kappa2, duty of m from g's
 * J1 J2 r1 r2 k1 k2 duty c b T1 T2 wm F1, with the time-averaged stiffness
 * k_m = duty k1 + (1 - duty) k2 as reference (so duty kappa1 + (1 - duty) kappa2 = 1). */
gp_status gp_physical_piecewise(const gp_gear_pair *g, gp_model *m,
                                gp_physical_scales *scales, gp_error *err);

/* Chapter 4: sets alpha, f0, f1 and omega = 1 of m (restitution untouched). */
gp_status gp_physical_rattle(const gp_rattle_gear *g, gp_model *m, gp_physical_scales *scales,
                             gp_error *err);

GP_END_DECLS

#endif
