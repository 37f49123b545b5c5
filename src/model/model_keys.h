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

#endif
