/* The row type of the case keys (docs/MODELS.md §7): what the key table (gp_case_keys,
 * case.h) and each model's own keys (gp_model_info, model.h) are made of. Plain data. */
#ifndef GEARPI_CASE_KEY_H
#define GEARPI_CASE_KEY_H

#include <stddef.h>
#include "gearpi/export.h"

GP_BEGIN_DECLS

/* What a key's value is. */
typedef enum gp_case_key_type {
    GP_CASE_KEY_NUMBER = 0, /* a finite number */
    GP_CASE_KEY_COUNT,      /* a whole number (also written 1e6) */
    GP_CASE_KEY_FLAG,       /* on | off (yes no true false 1 0) */
    GP_CASE_KEY_TIME,       /* a number or a multiple of the period: 0.5, 40T, T/12, 3T/4 */
    GP_CASE_KEY_TIMES,      /* a comma list of times */
    GP_CASE_KEY_NUMBERS,    /* a comma list of numbers (items of them; 0: any count) */
    GP_CASE_KEY_AXIS,       /* lo, hi, cells */
    GP_CASE_KEY_CHOICE,     /* one name of a list (choices) or of a registry (registry) */
    GP_CASE_KEY_REGION,     /* an absorbing half-plane: x<-1, x>1, v>0.5, none */
    GP_CASE_KEY_SEED,       /* a whole number 0 .. 2^64-1 */
    GP_CASE_KEY_FILE        /* a file name (relative: to the case file's folder) */
} gp_case_key_type;

/* Flags of a key row. */
enum {
    GP_CASE_KEY_REQUIRED = 1u << 0,      /* no default: the case must give it */
    GP_CASE_KEY_FROM_PHYSICAL = 1u << 1, /* [model] key computed when [physical] is given */
    GP_CASE_KEY_CUSTOM = 1u << 2,        /* read by a hand-written function of the reader
                                            (cross-key logic); the row still checks it */
    GP_CASE_KEY_WRITE_SET = 1u << 3,     /* in the canonical text only when set (not 0) */
    GP_CASE_KEY_NOT_WRITTEN = 1u << 4,   /* folded into other keys ([fit], [physical]) */
    GP_CASE_KEY_LONG = 1u << 5,          /* count stored as a long (else an int) */
    GP_CASE_KEY_LO_OPEN = 1u << 6,       /* number range: lo itself is outside */
    GP_CASE_KEY_HI_OPEN = 1u << 7,       /* number range: hi itself is outside */
    GP_CASE_KEY_NAME = 1u << 8,          /* choice stored as its name (char array) */
    GP_CASE_KEY_IN_MODEL = 1u << 9       /* a model's own row (gp_model_info.keys): field is
                                            an offset in gp_model, models unused */
};

/* The model types a key applies to: bit (1u << gp_model_type); every model, also one
 * registered later (model.h). */
#define GP_CASE_MODELS_ALL 0xffffffffu

/* One key of a case file: the row of the table that drives the reader, its checks, the
 * canonical writer and the reference (`gearpi case --keys`). Static data. */
typedef struct gp_case_key {
    const char *section;    /* lower case */
    const char *key;        /* as the canonical text spells it (matched ignoring case) */
    gp_case_key_type type;
    const char *def;        /* the default as the reference shows it; NULL if required */
    double def_value;       /* the default the reader stores (count, flag, choice index
                               as numbers), when the key is absent */
    double lo, hi;          /* number and count: the range (flags say which ends are open);
                               unused when lo > hi */
    const char *range;      /* the range or the choices as the reference shows them */
    unsigned models;        /* model types it applies to (GP_CASE_MODELS_ALL: every one) */
    unsigned flags;         /* GP_CASE_KEY_* */
    const char *choices;    /* choice: the names, '|' between them; index 0 first */
    const char *(*registry)(int i); /* choice from a registry: name i, NULL past the end */
    int items;              /* numbers: how many (0: any count) */
    ptrdiff_t field;        /* offset of the value in gp_case, or in gp_model for a model's
                               own row (-1: none, hand-written) */
    const char *out_of_range; /* number: the reader's message for a value out of range */
    const char *help;       /* one line */
} gp_case_key;

GP_END_DECLS

#endif
