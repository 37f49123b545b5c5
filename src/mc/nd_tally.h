/* The reliability counts per mesh of the d-dimensional Monte Carlo (mc_nd.h, nd_mc.c):
 * crossings of x_i = 1 and x_i = -coast on each drift of a step (the drift is a straight
 * line at fixed velocity, so a crossing and its speed are those of the simulated path
 * itself), per sample in the window before each output, and at the output the regions and
 * the mesh-force moments of the samples. Internal to the mc layer. */
#ifndef GEARPI_MC_ND_TALLY_H
#define GEARPI_MC_ND_TALLY_H

#include "gearpi/error.h"
#include "gearpi/nd_result.h"

#define ND_TALLY_KINDS 3 /* separation (x = 1 down), re-contact (x = 1 up), back impact */

typedef struct nd_tally {
    int n_meshes;
    gp_nd_mesh mesh[GP_ND_MAX_MESHES];
    long samples;
    int threads;
    int *count;      /* samples x n_meshes x KINDS */
    double *speed;   /* samples x n_meshes: the sum of the back-impact speeds */
    long *hist;      /* threads x n_meshes x 2 x GP_IMPACT_BINS: back, re-contact speeds */
    double u_max[GP_ND_MAX_MESHES]; /* the speed bins cover [0, u_max) */
} nd_tally;

/* Set up t for n meshes (0: nothing counted) over samples samples and threads threads; the
 * speed bins from the v axes' boxes lo, hi. */
gp_status nd_tally_init(nd_tally *t, int n, const gp_nd_mesh *m, long samples, int threads,
                        const double *lo, const double *hi, gp_error *err);
void nd_tally_free(nd_tally *t);
/* Zero the counts (the start of a window). */
void nd_tally_reset(nd_tally *t);

/* The crossings of sample s between the positions a and b (states of d values; only the
 * mesh axes are read) on a drift of length h2 (time), by thread th. */
void nd_tally_drift(nd_tally *t, long s, int th, const double *a, const double *b, double h2);

/* Frame f's mesh_rel from the states z (samples x d) at time t and the counts over a window
 * of length w (time; no rates when w <= 0). */
void nd_tally_frame(const nd_tally *t, const double *z, int d, double time, double w,
                    gp_nd_frame *f);

#endif
