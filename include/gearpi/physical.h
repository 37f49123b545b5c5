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

/* A two-stage gear train (docs/MODELS.md §8.1): gear 1 (input) drives gear 2; gear 3, on
 * the rigid intermediate shaft with gear 2, drives gear 4 (output). */
typedef struct gp_gear_train {
    double J1, J23, J4;     /* inertias of gear 1, of gears 2 and 3 together, of gear 4,
                               kg m^2 (> 0) */
    double r1, r2, r3, r4;  /* base radii, m (> 0; r2 / r1 = z2 / z1, r4 / r3 = z4 / z3) */
    double k1_hi, k1_lo, duty1; /* mesh 1 stiffness, N/m: k1_hi for the first duty1 of each
                                   mesh period, k1_lo for the rest (a constant k: both k) */
    double k2_hi, k2_lo, duty2; /* mesh 2 likewise */
    double c1, c2;          /* mesh damping, N s/m (> 0) */
    double b;               /* half backlash of both meshes, m (> 0) */
    double T_in, T_out;     /* input torque on gear 1, load torque on gear 4, N m */
    double z1, z2, z3, z4;  /* teeth (whole numbers >= 1) */
    double speed;           /* input (gear 1) speed, rev/min (> 0) */
    double S_in, S_out, S_io; /* torque fluctuation intensities, N^2 m^2 s:
                                 E[dT_in(t) dT_in(t+s)] = S_in delta(s), likewise S_out, and
                                 the cross intensity S_io (all 0: no noise from the data) */
} gp_gear_train;

/* The two-stage train (docs/MODELS.md §8.1): sets m->train (zeta1 zeta2 nu mu1 mu2 f1 f2
 * omega1 omega2 kappa*_hi kappa*_lo duty1 duty2) from g, with w_i^2 = mean(k_i) / m_i, time
 * tau = w1 t, x_i = d_i / b, omega1 = z1 (2 pi speed / 60) / w1, omega2 = omega1 z3 / z2.
 * D (may be NULL) gets D11, D22, D12 of the dimensionless noises from S_in, S_out, S_io.
 * scales (may be NULL): those of stage 1 (mass m1, stiffness mean(k1), force unit
 * mean(k1) b, w0 = w1, mesh frequency of mesh 1, teeth z1, static force r1 T_in m1 / J1);
 * scales2 (may be NULL): stage 2's (mass m2, mean(k2), mean(k2) b, mesh 2's frequency,
 * teeth z3, static force r4 T_out m2 / J4) on the same length, time and velocity.
 * GP_ERR_INVALID names a bad field: non-positive inertias, radii, stiffnesses, damping,
 * b or speed, teeth that are not whole, radii not in the teeth's ratio (to 1e-3), a mesh
 * frequency ratio z3 / z2 whose reduced denominator exceeds 1000. */
gp_status gp_physical_two_stage(const gp_gear_train *g, gp_model *m, double D[3],
                                gp_physical_scales *scales, gp_physical_scales *scales2,
                                gp_error *err);

GP_END_DECLS

#endif
