/* The table of the case keys (case.h): one row per key with its type, default, range,
 * the models it applies to and a line of help. It drives the case reader (its checks and
 * the generic reading of plain keys, src/io/case_ini.c), the canonical writer
 * (src/io/case_text.c) and the reference (`gearpi case --keys`, docs/CASEFILE.md).
 * Defaults are the library's named constants (mc.h, det.h, pi.h, steady.h, fit.h,
 * model.h). The rows are in the order of the canonical text: sections sorted by name,
 * and within a section the order in which the text lists the keys. A model's own
 * parameters are its rows in its registry entry (gp_model_info.keys, model.h). */
#include <math.h>
#include <stddef.h>
#include <strings.h>

#include "gearpi/case.h"
#include "gearpi/det.h"
#include "gearpi/fit.h"
#include "gearpi/mc.h"
#include "gearpi/model.h"
#include "gearpi/pi.h"
#include "gearpi/steady.h"

#define STR_(x) #x
#define STR(x) STR_(x)
#define FIELD(member) ((ptrdiff_t)offsetof(gp_case, member))
#define NONE ((ptrdiff_t)-1)

#define SM (1u << GP_MODEL_SMOOTH)
#define PW (1u << GP_MODEL_PIECEWISE)
#define RA (1u << GP_MODEL_RATTLE)
#define LIN (1u << GP_MODEL_LINEAR)
#define TS (1u << GP_MODEL_TWO_STAGE)
#define ALL GP_CASE_MODELS_ALL
#define PLANE (ALL & ~LIN & ~TS) /* the models of the plane (x, v) (gp_model_info.dim 0) */

enum { REQ = GP_CASE_KEY_REQUIRED, PHYS = GP_CASE_KEY_FROM_PHYSICAL,
       CUSTOM = GP_CASE_KEY_CUSTOM, SET = GP_CASE_KEY_WRITE_SET,
       FOLDED = GP_CASE_KEY_NOT_WRITTEN, LONG = GP_CASE_KEY_LONG,
       LO_OPEN = GP_CASE_KEY_LO_OPEN, HI_OPEN = GP_CASE_KEY_HI_OPEN,
       NAME = GP_CASE_KEY_NAME };

/* The registries a choice can come from: the model types and the PI schemes. */
static const char *model_type_at(int i) {
    const gp_model_info *m = gp_model_info_at(i);
    return m ? m->name : NULL;
}

static const char *scheme_at(int i) {
    const gp_pi_scheme_info *s = gp_pi_scheme_at(i);
    return s ? s->name : NULL;
}

/* [grid] x1 .. x8, v1 .. v8: an axis of a d-dimensional model's state (read by hand: the
 * first dof of each are required). */
#define ND_AXIS(k, member, i, what)                                                          \
    {.section = "grid", .key = k, .type = GP_CASE_KEY_AXIS, .range = "lo, hi, cells",     \
     .models = LIN | TS, .flags = CUSTOM | SET, .field = FIELD(nd.member[i]),             \
     .help = what " range and cells (cells + 1 grid nodes, both ends included)"}

/* A [physical] number: read with the conversion (src/io/case_ini.c), folded into [model]. */
#define PHYSICAL(k, types, unit_help)                                                        \
    {.section = "physical", .key = k, .type = GP_CASE_KEY_NUMBER, .models = types,        \
     .flags = REQ | CUSTOM | FOLDED, .field = NONE, .help = unit_help}

/* A [physical] number that is optional or one of alternatives (the reader says which). */
#define PHYSICAL_OPT(k, types, d, unit_help)                                                 \
    {.section = "physical", .key = k, .type = GP_CASE_KEY_NUMBER, .def = d, .models = types, \
     .flags = CUSTOM | FOLDED, .field = NONE, .help = unit_help}

static const gp_case_key keys[] = {
    /* [basin] */
    {.section = "basin", .key = "max_periods", .type = GP_CASE_KEY_COUNT,
     .def_value = GP_BASIN_MAX_PERIODS_DEFAULT, .lo = 1, .hi = 100000000, .range = "1 .. 1e8",
     .models = ALL, .field = FIELD(basin.max_periods),
     .help = "give up (unsettled) after this many periods"},
    {.section = "basin", .key = "nv", .type = GP_CASE_KEY_COUNT,
     .def_value = GP_BASIN_NV_DEFAULT, .lo = 1, .hi = 100000, .range = "1 .. 100000",
     .models = ALL, .field = FIELD(basin.nv), .help = "start states along v (d > 2: the second basin --axes) over the box"},
    {.section = "basin", .key = "nx", .type = GP_CASE_KEY_COUNT,
     .def_value = GP_BASIN_NX_DEFAULT, .lo = 1, .hi = 100000, .range = "1 .. 100000",
     .models = ALL, .field = FIELD(basin.nx), .help = "start states along x (d > 2: the first basin --axes) over the box"},
    {.section = "basin", .key = "tol", .type = GP_CASE_KEY_NUMBER,
     .def_value = GP_BASIN_TOL_DEFAULT, .lo = 0, .hi = INFINITY, .range = "> 0",
     .models = ALL, .flags = LO_OPEN, .field = FIELD(basin.tol),
     .out_of_range = "must be positive",
     .help = "stroboscopic states closer than this are the same"},

    /* [display] */
    {.section = "display", .key = "nv", .type = GP_CASE_KEY_COUNT, .def = "v cells x points",
     .lo = 1, .hi = 100000, .range = "1 .. 100000", .models = PLANE, .flags = CUSTOM,
     .field = FIELD(display.nv), .help = "bins of the uniform display grid along v"},
    {.section = "display", .key = "nx", .type = GP_CASE_KEY_COUNT, .def = "x cells x points",
     .lo = 1, .hi = 100000, .range = "1 .. 100000", .models = PLANE, .flags = CUSTOM,
     .field = FIELD(display.nx), .help = "bins of the uniform display grid along x"},

    /* [fit]: a0 a1 a3 of the smooth model by least squares (fit.h) */
    {.section = "fit", .key = "lo", .type = GP_CASE_KEY_NUMBER, .range = "< hi", .models = SM,
     .flags = REQ | CUSTOM | FOLDED, .field = FIELD(fit.lo),
     .help = "fitting interval: its lower end"},
    {.section = "fit", .key = "hi", .type = GP_CASE_KEY_NUMBER, .range = "> lo", .models = SM,
     .flags = REQ | CUSTOM | FOLDED, .field = FIELD(fit.hi),
     .help = "fitting interval: its upper end"},
    {.section = "fit", .key = "contact", .type = GP_CASE_KEY_NUMBER, .models = SM,
     .flags = REQ | CUSTOM | FOLDED, .field = FIELD(fit.contact),
     .help = "contact point x_c: g = 0 for x <= x_c, g = x - x_c above"},
    {.section = "fit", .key = "points", .type = GP_CASE_KEY_COUNT,
     .def_value = GP_FIT_POINTS_DEFAULT, .lo = 3, .hi = 10000000, .range = "3 .. 1e7",
     .models = SM, .flags = CUSTOM | FOLDED, .field = FIELD(fit.points),
     .help = "evenly spaced points of the fit (the source's: 261)"},

    /* [grid] */
    {.section = "grid", .key = "eta", .type = GP_CASE_KEY_AXIS, .range = "lo, hi, cells",
     .models = SM | PW, .flags = CUSTOM | SET, .field = FIELD(nd.eta),
     .help = "noise.type = ou: the load eta's range and cells (cells + 1 grid nodes)"},
    {.section = "grid", .key = "points", .type = GP_CASE_KEY_COUNT,
     .def_value = GP_PI_POINTS_DEFAULT, .lo = 1, .hi = 8, .range = "1 .. 8", .models = PLANE,
     .field = FIELD(grid.points),
     .help = "Gauss–Legendre points per cell and axis (source schemes)"},
    {.section = "grid", .key = "v", .type = GP_CASE_KEY_AXIS, .range = "lo, hi, cells",
     .models = PLANE, .flags = REQ, .field = FIELD(grid.v),
     .help = "velocity range and cell count (lo < hi, 1 .. 1e6 cells)"},
    ND_AXIS("v1", v, 0, "linear: velocity v1:"),
    ND_AXIS("v2", v, 1, "linear: velocity v2:"),
    ND_AXIS("v3", v, 2, "linear: velocity v3:"),
    ND_AXIS("v4", v, 3, "linear: velocity v4:"),
    ND_AXIS("v5", v, 4, "linear: velocity v5:"),
    ND_AXIS("v6", v, 5, "linear: velocity v6:"),
    ND_AXIS("v7", v, 6, "linear: velocity v7:"),
    ND_AXIS("v8", v, 7, "linear: velocity v8:"),
    {.section = "grid", .key = "x", .type = GP_CASE_KEY_AXIS, .range = "lo, hi, cells",
     .models = PLANE, .flags = REQ, .field = FIELD(grid.x),
     .help = "displacement range and cell count (lo < hi, 1 .. 1e6 cells)"},
    ND_AXIS("x1", x, 0, "linear: displacement x1:"),
    ND_AXIS("x2", x, 1, "linear: displacement x2:"),
    ND_AXIS("x3", x, 2, "linear: displacement x3:"),
    ND_AXIS("x4", x, 3, "linear: displacement x4:"),
    ND_AXIS("x5", x, 4, "linear: displacement x5:"),
    ND_AXIS("x6", x, 5, "linear: displacement x6:"),
    ND_AXIS("x7", x, 6, "linear: displacement x7:"),
    ND_AXIS("x8", x, 7, "linear: displacement x8:"),

    /* [initial] */
    {.section = "initial", .key = "mean", .type = GP_CASE_KEY_NUMBERS, .items = 2,
     .range = "x, v of the initial Gaussian (linear: d numbers)", .models = ALL,
     .flags = REQ | CUSTOM, .field = FIELD(initial.mean_x),
     .help = "x, v: mean of the independent initial Gaussians (linear: one per coordinate, "
             "x1..xN, v1..vN)"},
    {.section = "initial", .key = "var", .type = GP_CASE_KEY_NUMBERS, .items = 2,
     .range = "var_x, var_v of the initial Gaussian (linear: d numbers)", .models = ALL,
     .flags = REQ | CUSTOM, .field = FIELD(initial.var_x),
     .help = "var_x, var_v: their variances, > 0 (linear: one per coordinate)"},

    /* [mc] */
    {.section = "mc", .key = "dt", .type = GP_CASE_KEY_TIME,
     .def = "T/" STR(GP_MC_STEPS_PER_PERIOD_DEFAULT), .range = "> 0", .models = ALL,
     .flags = CUSTOM, .field = FIELD(mc.dt), .help = "Monte Carlo time step"},
    {.section = "mc", .key = "rate_window", .type = GP_CASE_KEY_TIME,
     .def = "T/" STR(GP_MC_RATE_WINDOW_PARTS_DEFAULT), .range = ">= 0 (0: the default)",
     .models = PLANE | TS, .flags = CUSTOM | SET, .field = FIELD(mc.rate_window),
     .help = "window (t - W, t] of the crossing and impact rates at output t, rounded to "
             "whole steps (docs/RELIABILITY.md); d-dimensional cases: of the PI's and the "
             "MC's rates per mesh alike (docs/TRAINS.md)"},
    {.section = "mc", .key = "samples", .type = GP_CASE_KEY_COUNT,
     .def_value = GP_MC_SAMPLES_DEFAULT, .lo = 1, .hi = 1e12, .range = "1 .. 1e12",
     .models = ALL, .flags = LONG, .field = FIELD(mc.samples), .help = "sample paths"},
    {.section = "mc", .key = "seed", .type = GP_CASE_KEY_SEED,
     .def_value = (double)GP_MC_SEED_DEFAULT, .range = "0 .. 2^64-1", .models = ALL,
     .field = FIELD(mc.seed), .help = "seed of the random numbers"},

    /* [model]: the type; each model's parameters are its own rows (gp_model_info.keys,
     * in its file), which the writer puts in sorted order around this one */
    {.section = "model", .key = "type", .type = GP_CASE_KEY_CHOICE, .range = "a model",
     .models = ALL, .flags = REQ | CUSTOM, .registry = model_type_at,
     .field = FIELD(model.type), .help = "the model (docs/MODELS.md §2, §8.3)"},
    /* the linear model of §8.3: x'' + C x' + K x = f + xi (its matrices are the case's nd
     * description, gp_case_nd; lists read by hand, N x N row-major) */
    {.section = "model", .key = "dof", .type = GP_CASE_KEY_COUNT, .lo = 1,
     .hi = GP_CASE_ND_MAX_DOF, .range = "1 .. " STR(GP_CASE_ND_MAX_DOF), .models = LIN,
     .flags = REQ | CUSTOM, .field = FIELD(nd.dof),
     .help = "linear: degrees of freedom N (state x1..xN, v1..vN, d = 2 N)"},
    {.section = "model", .key = "C", .type = GP_CASE_KEY_NUMBERS, .range = "N x N numbers",
     .models = LIN, .flags = REQ | CUSTOM, .field = FIELD(nd.C),
     .help = "linear: damping matrix C, row by row"},
    {.section = "model", .key = "K", .type = GP_CASE_KEY_NUMBERS, .range = "N x N numbers",
     .models = LIN, .flags = REQ | CUSTOM, .field = FIELD(nd.K),
     .help = "linear: stiffness matrix K, row by row"},
    {.section = "model", .key = "f", .type = GP_CASE_KEY_NUMBERS, .range = "N numbers",
     .models = LIN, .flags = REQ | CUSTOM, .field = FIELD(nd.f),
     .help = "linear: static load f"},

    /* [noise]: exactly one of D and S0 */
    {.section = "noise", .key = "D", .type = GP_CASE_KEY_NUMBER, .def = "(or S0)",
     .range = "> 0", .models = ALL, .flags = CUSTOM, .field = FIELD(noise.D),
     .help = "delta intensity: E[xi(t) xi(t+tau)] = D delta(tau) (linear: the N x N matrix, "
             "row by row, symmetric positive semidefinite)"},
    {.section = "noise", .key = "D11", .type = GP_CASE_KEY_NUMBER, .def = "(or D)",
     .range = ">= 0", .models = TS, .flags = CUSTOM, .field = NONE,
     .help = "two-stage: E[xi1 xi1] intensity (D11, D22, D12 together in place of D)"},
    {.section = "noise", .key = "D22", .type = GP_CASE_KEY_NUMBER, .def = "(or D)",
     .range = ">= 0", .models = TS, .flags = CUSTOM, .field = NONE,
     .help = "two-stage: E[xi2 xi2] intensity"},
    {.section = "noise", .key = "D12", .type = GP_CASE_KEY_NUMBER, .def = "0",
     .range = "D12^2 <= D11 D22", .models = TS, .flags = CUSTOM, .field = NONE,
     .help = "two-stage: E[xi1 xi2] intensity"},
    {.section = "noise", .key = "S0", .type = GP_CASE_KEY_NUMBER, .def = "(or D)",
     .range = "> 0", .models = PLANE, .flags = CUSTOM, .field = NONE,
     .help = "two-sided power spectral density; D = 2 pi S0"},
    {.section = "noise", .key = "type", .type = GP_CASE_KEY_CHOICE, .def_value = 0,
     .range = "white | ou", .models = SM | PW, .flags = CUSTOM, .choices = "white|ou",
     .field = FIELD(nd.ou),
     .help = "white noise on the velocity, or an Ornstein-Uhlenbeck load eta of the same "
             "zero-frequency intensity D: the state gains eta, d = 3 (docs/MODELS.md §8.2)"},
    {.section = "noise", .key = "lambda", .type = GP_CASE_KEY_NUMBER, .def = "(with type = ou)",
     .lo = 0, .hi = INFINITY,
     .range = "> 0", .models = SM | PW, .flags = CUSTOM | LO_OPEN, .field = FIELD(nd.lambda),
     .out_of_range = "must be positive",
     .help = "type = ou: the load's rate, 1/time (d eta = -lambda eta dt + lambda sqrt(D) dW; "
             "stationary variance lambda D / 2)"},

    /* [physical]: gear data in SI units (docs/MODELS.md §5, physical.h) */
    PHYSICAL("J1", SM | PW | TS, "kg m^2: mass moment of inertia of the pinion (two-stage: gear 1)"),
    PHYSICAL("J2", SM | PW, "kg m^2: mass moment of inertia of the gear"),
    PHYSICAL("r1", SM | PW | RA | TS, "m: base radius of the pinion (rattle: of the rattling gear)"),
    PHYSICAL("r2", SM | PW | TS, "m: base radius of the gear (two-stage: gear 2)"),
    PHYSICAL("k0", SM, "N/m: mean mesh stiffness"),
    PHYSICAL("k1", PW | TS, "N/m: mesh stiffness on the first share of the mesh period "
             "(two-stage: mesh 1's constant stiffness, or give k1_hi, k1_lo)"),
    PHYSICAL("k2", PW | TS, "N/m: mesh stiffness on the rest of it (two-stage: mesh 2's "
             "constant stiffness, or give k2_hi, k2_lo)"),
    {.section = "physical", .key = "duty", .type = GP_CASE_KEY_NUMBER,
     .def_value = GP_MODEL_DUTY_DEFAULT, .range = "(0, 1)", .models = PW,
     .flags = CUSTOM | FOLDED, .field = NONE, .help = "Th/Tm: the share with k1"},
    PHYSICAL("c", SM | PW, "N s/m: mesh damping, > 0"),
    PHYSICAL("b", SM | PW | RA | TS, "m: half backlash, > 0 (two-stage: of both meshes)"),
    PHYSICAL("T1", SM | PW | RA, "N m: torque on the pinion (rattle: drag torque)"),
    PHYSICAL("T2", SM | PW, "N m: torque on the gear"),
    PHYSICAL("wm", SM | PW, "rad/s: mesh (excitation) frequency"),
    PHYSICAL("F1", SM | PW, "N: harmonic excitation force on the line of action"),
    {.section = "physical", .key = "z1", .type = GP_CASE_KEY_NUMBER, .def = "none",
     .range = ">= 1", .models = ALL, .flags = CUSTOM | FOLDED, .field = NONE,
     .help = "teeth of the pinion (rattle: of the driving gear): input speed 60 wm / (2 pi z1) rpm"},
    /* the two-stage train (docs/MODELS.md §8.1, physical.h's gp_gear_train) */
    PHYSICAL("J23", TS, "kg m^2: inertia of gears 2 and 3 on the intermediate shaft"),
    PHYSICAL("J4", TS, "kg m^2: inertia of gear 4 (the output)"),
    PHYSICAL("r3", TS, "m: base radius of gear 3"),
    PHYSICAL("r4", TS, "m: base radius of gear 4"),
    PHYSICAL_OPT("k1_hi", TS, "k1", "N/m: mesh 1 stiffness for the first duty1 of its period"),
    PHYSICAL_OPT("k1_lo", TS, "k1", "N/m: mesh 1 stiffness for the rest"),
    {.section = "physical", .key = "duty1", .type = GP_CASE_KEY_NUMBER,
     .def_value = GP_MODEL_DUTY_DEFAULT, .range = "(0, 1)", .models = TS,
     .flags = CUSTOM | FOLDED, .field = NONE, .help = "the share of mesh 1's period with k1_hi"},
    PHYSICAL_OPT("k2_hi", TS, "k2", "N/m: mesh 2 stiffness for the first duty2 of its period"),
    PHYSICAL_OPT("k2_lo", TS, "k2", "N/m: mesh 2 stiffness for the rest"),
    {.section = "physical", .key = "duty2", .type = GP_CASE_KEY_NUMBER,
     .def_value = GP_MODEL_DUTY_DEFAULT, .range = "(0, 1)", .models = TS,
     .flags = CUSTOM | FOLDED, .field = NONE, .help = "the share of mesh 2's period with k2_hi"},
    PHYSICAL("c1", TS, "N s/m: mesh 1 damping, > 0"),
    PHYSICAL("c2", TS, "N s/m: mesh 2 damping, > 0"),
    PHYSICAL("T_in", TS, "N m: input torque on gear 1"),
    PHYSICAL("T_out", TS, "N m: load torque on gear 4"),
    PHYSICAL("z2", TS, "teeth of gear 2 (z1: of gear 1, required here)"),
    PHYSICAL("z3", TS, "teeth of gear 3: mesh 2's frequency is mesh 1's times z3 / z2"),
    PHYSICAL("z4", TS, "teeth of gear 4"),
    PHYSICAL("speed", TS, "rev/min: input speed; mesh 1 frequency z1 2 pi speed / 60 rad/s"),
    PHYSICAL_OPT("S_in", TS, "0 (the [noise] D)",
                 "N^2 m^2 s: input torque fluctuation, E[dT(t) dT(t+s)] = S_in delta(s)"),
    PHYSICAL_OPT("S_out", TS, "0", "N^2 m^2 s: load torque fluctuation intensity"),
    PHYSICAL_OPT("S_io", TS, "0", "N^2 m^2 s: their cross intensity"),
    PHYSICAL("I1", RA, "kg m^2: inertia of the rattling gear"),
    PHYSICAL("d1", RA, "N m s: its viscous damping, > 0"),
    PHYSICAL("a", RA, "m: amplitude of the driving gear's motion on the line of action"),
    PHYSICAL("w", RA, "rad/s: its frequency"),

    /* [pi] */
    {.section = "pi", .key = "normalize", .type = GP_CASE_KEY_FLAG,
     .def = "the scheme's (on for source schemes)", .models = ALL, .flags = CUSTOM,
     .field = FIELD(pi.normalize),
     .help = "normalise q over the target points per source point"},
    {.section = "pi", .key = "density", .type = GP_CASE_KEY_CHOICE, .def_value = 0,
     .range = "full | marginals", .models = LIN, .flags = SET, .choices = "full|marginals",
     .field = FIELD(nd.marginals_only),
     .help = "d-dimensional result: keep the full density (chunked, compressed) or only its "
             "1-D and 2-D marginals and moments"},
    {.section = "pi", .key = "extrapolate", .type = GP_CASE_KEY_CHOICE, .def_value = 0,
     .range = "none | richardson", .models = LIN | TS | SM | PW, .flags = SET,
     .choices = "none|richardson", .field = FIELD(pi.extrapolate),
     .out_of_range = "none (the default) or richardson (the d-dimensional engine with h and 2h "
                     "side by side, each output from (4 p_h - p_2h) / 3)",
     .help = "d-dimensional engine: Richardson extrapolation in time, the runs with h and 2h "
             "combined into (4 p_h - p_2h) / 3 at every output (fourth order; outputs on "
             "multiples of 2h; 1.5 times the work; docs/NDIM.md §13)"},
    {.section = "pi", .key = "renormalize", .type = GP_CASE_KEY_FLAG, .def_value = 0,
     .models = ALL, .field = FIELD(pi.renormalize),
     .help = "rescale the density to mass 1 after each step (recorded when on)"},
    {.section = "pi", .key = "scheme", .type = GP_CASE_KEY_CHOICE, .range = "a scheme",
     .models = ALL, .flags = CUSTOM | NAME, .registry = scheme_at, .field = FIELD(pi.scheme),
     .help = "the path-integration scheme (docs/MODELS.md §3; each serves its models)"},
    {.section = "pi", .key = "mass_warning", .type = GP_CASE_KEY_NUMBER,
     .def_value = GP_PI_MASS_WARNING_DEFAULT, .lo = 0, .hi = INFINITY, .range = ">= 0",
     .models = ALL, .field = FIELD(pi.mass_warning),
     .out_of_range = "must be >= 0 (probability lost from the box before a warning; 1: never)",
     .help = "warn when the mass in the box has fallen by more than this (1: never)"},
    {.section = "pi", .key = "truncation", .type = GP_CASE_KEY_NUMBER,
     .def_value = GP_PI_TRUNCATION_DEFAULT, .lo = 0, .hi = INFINITY, .range = "> 0",
     .models = ALL, .flags = LO_OPEN, .field = FIELD(pi.truncation),
     .out_of_range = "must be positive (standard deviations)",
     .help = "q is cut beyond this many standard deviations"},
    {.section = "pi", .key = "spline.outside", .type = GP_CASE_KEY_CHOICE, .def_value = 0,
     .range = "zero | tail", .models = ALL, .flags = SET, .choices = "zero|tail",
     .field = FIELD(pi.spline_outside),
     .help = "spline: zero beyond the box (absorbing) or the tail continued from the edges"},
    {.section = "pi", .key = "spline.wall_rest", .type = GP_CASE_KEY_CHOICE, .def_value = 0,
     .range = "mean | point", .models = ALL, .flags = SET, .choices = "mean|point",
     .field = FIELD(pi.spline_wall_rest_point),
     .help = "spline, rattle at s < 1: the wall node at rest by its neighbours' mean or its "
             "point value (docs/SPLINE.md)"},
    {.section = "pi", .key = "spline.degree_x", .type = GP_CASE_KEY_COUNT,
     .def = "0 (automatic)", .lo = 0, .hi = 5, .range = "3 or 5 (0: automatic)",
     .models = ALL, .flags = CUSTOM | SET, .field = FIELD(pi.spline_degree_x),
     .help = "spline: B-spline degree along x (automatic: 5, rattle 3)"},
    {.section = "pi", .key = "spline.degree_v", .type = GP_CASE_KEY_COUNT,
     .def = "0 (automatic)", .lo = 0, .hi = 5, .range = "3 or 5 (0: automatic)",
     .models = ALL, .flags = CUSTOM | SET, .field = FIELD(pi.spline_degree_v),
     .help = "spline: B-spline degree along v (automatic: 5)"},
    {.section = "pi", .key = "spline.hermite", .type = GP_CASE_KEY_COUNT,
     .def = "0 (automatic)", .lo = 0, .hi = 64, .range = "0 .. 64", .models = ALL,
     .flags = SET, .field = FIELD(pi.spline_hermite),
     .help = "spline: Gauss–Hermite nodes of the noise integral"},
    {.section = "pi", .key = "steady_gap_min", .type = GP_CASE_KEY_NUMBER,
     .def = STR(GP_STEADY_GAP_MIN_DEFAULT), .lo = 0, .hi = 1, .range = "(0, 1]",
     .models = ALL, .flags = SET | LO_OPEN, .field = FIELD(pi.steady_gap_min),
     .out_of_range = "must lie in (0, 1]: below this gap 1 - |lambda_2|/|lambda_1| the steady "
                     "state is found by stepping (default " STR(GP_STEADY_GAP_MIN_DEFAULT) ")",
     .help = "--steady: below this gap 1 - |lambda_2|/|lambda_1| the steady state is found "
             "by stepping"},
    {.section = "pi", .key = "steady_tol", .type = GP_CASE_KEY_NUMBER,
     .def = STR(GP_STEADY_TOL_DEFAULT), .lo = 0, .hi = 1, .range = "(0, 1)", .models = ALL,
     .flags = SET | LO_OPEN | HI_OPEN, .field = FIELD(pi.steady_tol),
     .out_of_range = "must lie in (0, 1): the residual asked of the steady density (default "
                     STR(GP_STEADY_TOL_DEFAULT) ")",
     .help = "--steady: the residual asked of the periodic steady density (docs/STEADY.md)"},
    {.section = "pi", .key = "steady_method", .type = GP_CASE_KEY_CHOICE, .def_value = 0,
     .range = "anderson | arnoldi", .models = ALL, .flags = SET, .choices = "anderson|arnoldi",
     .field = FIELD(pi.steady_arnoldi),
     .out_of_range = "anderson (the default: Anderson acceleration of the scheme's period) or "
                     "arnoldi (ARPACK alone)",
     .help = "--steady: Anderson acceleration of the scheme's periods, or ARPACK's Arnoldi "
             "method alone"},
    {.section = "pi", .key = "steady_anderson_depth", .type = GP_CASE_KEY_COUNT,
     .def = STR(GP_STEADY_ANDERSON_DEPTH_DEFAULT), .lo = 0, .hi = 100, .range = "0 .. 100",
     .models = ALL, .flags = SET, .field = FIELD(pi.steady_anderson_depth),
     .help = "--steady: differences kept by the Anderson acceleration (0: Arnoldi at once)"},
    {.section = "pi", .key = "steady_anderson_max", .type = GP_CASE_KEY_COUNT,
     .def = STR(GP_STEADY_ANDERSON_MAX_DEFAULT), .lo = 1, .hi = 100000,
     .range = "1 .. 100000", .models = ALL, .flags = SET | LONG,
     .field = FIELD(pi.steady_anderson_max),
     .help = "--steady: applications of the acceleration at most before Arnoldi takes over"},

    /* [reliability] */
    {.section = "reliability", .key = "absorb", .type = GP_CASE_KEY_REGION, .def = "none",
     .range = "x<LEVEL | x>LEVEL (u for x)", .models = PLANE, .flags = SET,
     .field = FIELD(reliability.absorb),
     .help = "absorbing half-plane for first passage (docs/RELIABILITY.md)"},

    /* [time]: times are numbers or multiples of the period (gp_parse_time) */
    {.section = "time", .key = "dt", .type = GP_CASE_KEY_TIME,
     .range = "the path-integration step, e.g. T/12", .models = ALL, .flags = REQ | CUSTOM,
     .field = FIELD(time.dt), .help = "path-integration step, > 0"},
    {.section = "time", .key = "end", .type = GP_CASE_KEY_TIME,
     .range = "the last time, e.g. 40T", .models = ALL, .flags = REQ | CUSTOM,
     .field = FIELD(time.end), .help = "end time, > start"},
    {.section = "time", .key = "output", .type = GP_CASE_KEY_TIMES, .def = "end",
     .range = "within [start, end], at most " STR(GP_CASE_MAX_OUTPUTS), .models = ALL,
     .flags = CUSTOM, .field = FIELD(time.output),
     .help = "output times (sorted on reading)"},
    {.section = "time", .key = "start", .type = GP_CASE_KEY_TIME, .def_value = 0,
     .models = ALL, .flags = CUSTOM, .field = FIELD(time.start), .help = "start time"},
};

#define N_KEYS ((int)(sizeof keys / sizeof keys[0]))

const gp_case_key *gp_case_keys(int *n) {
    if (n)
        *n = N_KEYS;
    return keys;
}

const gp_case_key *gp_case_model_key(int type, const char *key) {
    const gp_model_info *m = gp_model_info_at(type);
    for (int i = 0; m && key && i < m->n_keys; i++)
        if (!strcasecmp(m->keys[i].key, key))
            return &m->keys[i];
    return NULL;
}

const gp_case_key *gp_case_key_find(const char *section, const char *key) {
    if (!section || !key)
        return NULL;
    for (int i = 0; i < N_KEYS; i++)
        if (!strcasecmp(keys[i].section, section) && !strcasecmp(keys[i].key, key))
            return &keys[i];
    if (strcasecmp(section, "model") != 0)
        return NULL;
    for (int t = 0; t < gp_model_count(); t++) { /* a model's own key */
        const gp_case_key *k = gp_case_model_key(t, key);
        if (k)
            return k;
    }
    return NULL;
}

unsigned gp_case_key_models(const gp_case_key *k) {
    if (!k || !(k->flags & GP_CASE_KEY_IN_MODEL))
        return k ? k->models : 0;
    unsigned models = 0;
    for (int t = 0; t < gp_model_count() && t < 32; t++)
        if (gp_case_model_key(t, k->key))
            models |= 1u << t;
    return models;
}

int gp_case_section_known(const char *section) {
    if (!section)
        return 0;
    for (int i = 0; i < N_KEYS; i++)
        if (!strcasecmp(keys[i].section, section))
            return 1;
    return 0;
}

const char *gp_case_key_type_name(gp_case_key_type type) {
    static const char *const names[] = {"number", "count", "flag",   "time",   "times",
                                        "numbers", "axis", "choice", "region", "seed",
                                        "file"};
    return (int)type >= 0 && (size_t)type < sizeof names / sizeof names[0] ? names[type] : NULL;
}
