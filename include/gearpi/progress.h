/* Progress reporting from long computations to whoever called them. The library
 * never prints: an engine calls the caller's function, which may draw a progress
 * line, log, or ask the engine to stop. */
#ifndef GEARPI_PROGRESS_H
#define GEARPI_PROGRESS_H

#include "gearpi/export.h"

GP_BEGIN_DECLS

/* Called after each unit of work: done of total units, simulated time t, and the
 * probability mass in the box (NaN where not meaningful). Return nonzero to ask the
 * engine to stop early (it then returns GP_ERR_INTERRUPTED). */
typedef int (*gp_progress_fn)(void *ctx, long done, long total, double t, double mass);

typedef struct gp_progress {
    gp_progress_fn fn; /* NULL: no reporting */
    void *ctx;
} gp_progress;

/* Call p's function if there is one; returns its answer (0 if none). */
static inline int gp_progress_report(const gp_progress *p, long done, long total, double t,
                                     double mass) {
    return (p && p->fn) ? p->fn(p->ctx, done, total, t, mass) : 0;
}

GP_END_DECLS

#endif
