/* CSV export of a result (docs/FORMAT.md, "CSV export"): one table per call, a
 * header line, then one row per bin, native point or output time; numbers in
 * %.17g so that they read back exactly. Writes to a stream the caller opened. */
#ifndef GEARPI_CSV_H
#define GEARPI_CSV_H

#include <stdio.h>

#include "gearpi/error.h"
#include "gearpi/model.h"
#include "gearpi/result.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

typedef enum {
    GP_CSV_JOINT = 0,  /* x,v,p on the display grid (x fastest) */
    GP_CSV_MARGINAL_X, /* x,p */
    GP_CSV_MARGINAL_V, /* v,p */
    GP_CSV_MOMENTS,    /* t,mass,mean_x,mean_v,var_x,cov_xv,var_v */
    GP_CSV_REGIONS,    /* t,back_contact,separated,drive_contact */
    GP_CSV_NATIVE,     /* x,v,w,p on the native points (path integration) */
    GP_CSV_RELIABILITY,        /* t, the region probabilities, rates and mean impact speeds
                                  (docs/FORMAT.md), one row per output time */
    GP_CSV_RELIABILITY_PERIOD, /* t0,t1 and the same columns averaged over the last period */
    GP_CSV_IMPACT_SPEED,       /* speed,p_back,p_high: impact-speed densities of one frame */
    GP_CSV_SURVIVAL,           /* t,survival,first_passage: first passage (absorbing run) */
    GP_CSV_STEADY              /* periods,residual,lambda1,depth,fell_back,lambda2_re,
                                  lambda2_im,gap,period2: what the --steady solve found, one row */
} gp_csv_table;

/* "joint" | "marginal-x" | "marginal-v" | "moments" | "regions" | "native" | "reliability" |
 * "reliability-period" | "impact-speed" | "survival" | "steady";
 * parse returns 0, or -1 for an unknown name. */
const char *gp_csv_table_name(gp_csv_table t);
int gp_csv_table_parse(const char *name, gp_csv_table *t);

/* Nonzero if the table needs no output time (moments, regions, reliability: a row per output
 * time; reliability-period, survival, steady: not tied to one). */
int gp_csv_table_per_time(gp_csv_table t);

/* Print table `what` of frame `frame` of r to out. frame = -1 means every output time
 * (tables with one row per time only). with_se appends standard-error columns
 * (p_se; mass_se, mean_x_se, ...): the result must carry them (Monte Carlo). The
 * reliability tables need a result with reliability quantities, survival one with an
 * absorbing region, steady a run started from the steady state (GP_ERR_INVALID otherwise).
 * GP_ERR_INVALID for a bad request, GP_ERR_IO if the stream fails. */
gp_status gp_result_write_csv(const gp_result *r, gp_csv_table what, int frame, int with_se,
                              FILE *out, gp_error *err);

/* The same table of a result converted to physical units (gp_result_to_physical, result.h),
 * with the unit in every column name (docs/UNITS.md): x_um, v_m_s, t_s, rate_..._per_s,
 * mean_back_speed_m_s, p_per_um_m_s (joint: 1/(um m/s)), p_per_um, p_per_m_s, var_x_um2, ...;
 * standard errors NAME_se_UNIT. model, the case's dimensionless model (may be NULL), adds the
 * dynamic mesh force F_N = force_unit kappa(t) g(x) (gp_sweep_mesh_force, sweep.h) at the
 * frame's time to joint, marginal-x and native, for the models with a mesh force (not the
 * rattle model). GP_ERR_INVALID for a result not converted, else as gp_result_write_csv. */
gp_status gp_result_write_csv_physical(const gp_result *r, const gp_model *model,
                                       gp_csv_table what, int frame, int with_se, FILE *out,
                                       gp_error *err);

GP_END_DECLS

#endif
