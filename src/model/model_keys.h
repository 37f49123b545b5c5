/* Private to the model files: a model's own case keys (gp_model_info.keys), numbers in
 * gp_model, required unless they carry a default. */
#ifndef GEARPI_MODEL_KEYS_H
#define GEARPI_MODEL_KEYS_H

#include <stddef.h>

#include "gearpi/case_key.h"
#include "gearpi/model.h"

/* A required [model] number: key k, extra flags (GP_CASE_KEY_FROM_PHYSICAL, ...), the
 * gp_model member, one line of help. */
#define GP_MODEL_KEY(k, extra, member, text)                                                 \
    {.section = "model", .key = k, .type = GP_CASE_KEY_NUMBER,                            \
     .flags = GP_CASE_KEY_REQUIRED | GP_CASE_KEY_IN_MODEL | (extra),                      \
     .field = (ptrdiff_t)offsetof(gp_model, member), .help = text}

#define GP_MODEL_N_KEYS(keys) ((int)(sizeof keys / sizeof keys[0]))

/* ---- the excitation keys of MODELS.md §8.4 (docs/EXCITATION.md), smooth and piecewise --
 * A list or a table is read by the case reader's excitation part (src/io/case_excitation.c:
 * field -1); the scalars load.base and gap.coast by their rows (sweepable). */
#define GP_EXCITATION_ROW(k, t, d, r, text)                                                  \
    {.section = "model", .key = k, .type = t, .def = d, .range = r,                        \
     .flags = GP_CASE_KEY_IN_MODEL | GP_CASE_KEY_CUSTOM, .field = -1, .help = text}

#define GP_EXCITATION_GAP_KEY                                                                \
    {.section = "model", .key = "gap.coast", .type = GP_CASE_KEY_NUMBER, .def = "1",       \
     .def_value = 0, .lo = 0, .hi = 1e300, .range = "> 0",                                 \
     .flags = GP_CASE_KEY_IN_MODEL | GP_CASE_KEY_WRITE_SET | GP_CASE_KEY_LO_OPEN,          \
     .field = (ptrdiff_t)offsetof(gp_model, gap_coast),                                    \
     .help = "back-side clearance over the drive side's: contact below u = -gap.coast"}

#define GP_EXCITATION_LOAD_KEYS                                                              \
    {.section = "model", .key = "load.base", .type = GP_CASE_KEY_COUNT, .def = "1",        \
     .def_value = 0, .lo = 1, .hi = 1000, .range = "1 .. 1000",                            \
     .flags = GP_CASE_KEY_IN_MODEL | GP_CASE_KEY_WRITE_SET,                                \
     .field = (ptrdiff_t)offsetof(gp_model, load_base),                                    \
     .help = "k: the load harmonics are of omega / k, and the case's period is k T"},      \
    GP_EXCITATION_ROW("load.cos", GP_CASE_KEY_NUMBERS, "none", "c1, c2, ...",               \
                      "load harmonics j = 1, 2, ... of omega / load.base: cos coefficients"), \
    GP_EXCITATION_ROW("load.sin", GP_CASE_KEY_NUMBERS, "none", "s1, s2, ...",               \
                      "load harmonics: sin coefficients")

#define GP_EXCITATION_STIFFNESS_KEYS                                                         \
    {.section = "model", .key = "stiffness", .type = GP_CASE_KEY_CHOICE,                    \
     .def = "the model's own", .range = "harmonic | square | fourier | table",             \
     .choices = "harmonic|square|fourier|table",                                            \
     .flags = GP_CASE_KEY_IN_MODEL | GP_CASE_KEY_CUSTOM, .field = -1,                      \
     .help = "mesh stiffness: the model's own (smooth: harmonic, piecewise: square), a "   \
             "Fourier series or a table over the mesh period"},                            \
    GP_EXCITATION_ROW("stiffness.cos", GP_CASE_KEY_NUMBERS, "none", "c1, c2, ...",          \
                      "fourier: harmonics k = 1, 2, ... of omega, cos coefficients"),      \
    {.section = "model", .key = "stiffness.interp", .type = GP_CASE_KEY_CHOICE,             \
     .def = "linear", .range = "linear | step", .choices = "linear|step",                  \
     .flags = GP_CASE_KEY_IN_MODEL | GP_CASE_KEY_CUSTOM, .field = -1,                      \
     .help = "table: straight lines between the points, or steps"},                        \
    GP_EXCITATION_ROW("stiffness.mean", GP_CASE_KEY_NUMBER, "1", "> 0",                     \
                      "fourier: the constant term"),                                       \
    GP_EXCITATION_ROW("stiffness.points", GP_CASE_KEY_NUMBERS, "none",                      \
                      "phase, kappa, phase, kappa, ...",                                    \
                      "table inline: pairs of phase in [0, 1) of the mesh period and kappa"), \
    GP_EXCITATION_ROW("stiffness.sin", GP_CASE_KEY_NUMBERS, "none", "s1, s2, ...",          \
                      "fourier: sin coefficients"),                                        \
    GP_EXCITATION_ROW("stiffness.table", GP_CASE_KEY_FILE, "none", "FILE.csv",              \
                      "table: CSV of phase in [0, 1) (or time) of the mesh period, kappa")

#define GP_EXCITATION_TE_KEYS                                                                \
    GP_EXCITATION_ROW("te.cos", GP_CASE_KEY_NUMBERS, "none", "c1, c2, ...",                 \
                      "transmission error e(t) (half gaps): harmonics of omega, cos"),     \
    GP_EXCITATION_ROW("te.points", GP_CASE_KEY_NUMBERS, "none", "phase, e, phase, e, ...",  \
                      "transmission error table inline (linear between the points)"),      \
    GP_EXCITATION_ROW("te.sin", GP_CASE_KEY_NUMBERS, "none", "s1, s2, ...",                 \
                      "transmission error: sin coefficients"),                             \
    GP_EXCITATION_ROW("te.table", GP_CASE_KEY_FILE, "none", "FILE.csv",                     \
                      "transmission error table: CSV of phase (or time), e")

#endif
