/* Status codes and error messages of the gearpi library.
 * Every fallible function returns a gp_status and, if given a non-NULL
 * gp_error, leaves a human-readable message there. The library never prints
 * or exits. Codes and their texts come from one list (GP_STATUS_LIST). */
#ifndef GEARPI_ERROR_H
#define GEARPI_ERROR_H

#include "gearpi/export.h"

GP_BEGIN_DECLS

#define GP_STATUS_LIST(X)                                                      \
    X(GP_OK, "success")                                                        \
    X(GP_ERR_INVALID, "invalid argument")                                      \
    X(GP_ERR_NOMEM, "out of memory")                                           \
    X(GP_ERR_IO, "input/output error")                                         \
    X(GP_ERR_CASE, "error in case file")                                       \
    X(GP_ERR_NUMERIC, "numerical failure")                                     \
    X(GP_ERR_STEP, "integrator could not complete a step")                     \
    X(GP_ERR_UNSUPPORTED, "not supported")                                     \
    X(GP_ERR_INTERRUPTED, "interrupted")

typedef enum {
#define GP_STATUS_ENUM(name, text) name,
    GP_STATUS_LIST(GP_STATUS_ENUM)
#undef GP_STATUS_ENUM
        GP_STATUS_COUNT
} gp_status;

#define GP_ERROR_MESSAGE_MAX 1024

/* The last error of an operation: its status and a message naming what failed. */
typedef struct gp_error {
    gp_status status;
    char message[GP_ERROR_MESSAGE_MAX];
} gp_error;

/* Record status and a printf-style message in err (err may be NULL); returns status. */
gp_status gp_error_set(gp_error *err, gp_status status, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Prefix the message already in err with more context ("while ...: "); returns err->status. */
gp_status gp_error_prefix(gp_error *err, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Reset err to GP_OK with an empty message (err may be NULL). */
void gp_error_clear(gp_error *err);

/* Static text for a status code. */
const char *gp_status_string(gp_status status);

GP_END_DECLS

#endif
