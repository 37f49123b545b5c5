/* The result of a d-dimensional run (docs/MODELS.md §8.5): path integration on the
 * d-dimensional engine (nd_run.h) or Monte Carlo of a d-dimensional model (mc_nd.h). Per
 * output time: the mass, the mean vector and covariance matrix, every 1-D marginal, the
 * 2-D marginal of every pair of coordinates and, optionally, the full density. Written and
 * read by the HDF5 layer (nd_h5.h; layout in docs/FORMAT.md). Plain data, no I/O.
 *
 * Grid: coordinate a has n[a] points lo[a] + i h[a], h[a] = (hi[a] - lo[a]) / (n[a] - 1)
 * (both ends included). Path integration gives the density at these nodes; Monte Carlo
 * gives histograms of bins of width h[a] centred on them (the box [lo - h/2, hi + h/2]),
 * so that the two are compared point by point. Integrals are sums times the cell h[a]. */
#ifndef GEARPI_ND_RESULT_H
#define GEARPI_ND_RESULT_H

#include "gearpi/compare.h"
#include "gearpi/error.h"
#include "gearpi/units.h"
#include "gearpi/export.h"
#include "gearpi/result.h"

GP_BEGIN_DECLS

/* The largest d of a result (the engine's GP_ND_MAX_DIM, nd.h). */
#define GP_ND_RESULT_MAX_DIM 16
#define GP_ND_RESULT_MAX_PAIRS (GP_ND_RESULT_MAX_DIM * (GP_ND_RESULT_MAX_DIM - 1) / 2)

/* ---- reliability per mesh (docs/TRAINS.md, "Reliability per mesh") ----------------------
 * A mesh of a d-dimensional model: the deflection x_i of one tooth contact (axis x_axis,
 * half gap 1) and its rate v_i = x_i' (axis v_axis): drive contact x_i > 1, separation
 * |x_i| <= 1 (or -coast <= x_i <= 1), back contact x_i < -coast. */
#define GP_ND_MAX_MESHES 4

/* The dynamic mesh force of mesh `which` at time t and deflection x (the model's own units:
 * kappa_i(t) g(x)); must be pure. */
typedef double (*gp_nd_mesh_force_fn)(const void *ctx, int which, double t, double x);

typedef struct gp_nd_mesh {
    char name[16];           /* "mesh1", "mesh2", or "mesh" for one */
    int x_axis, v_axis;      /* the deflection's and its rate's axes */
    double coast;            /* back contact below x = -coast (1: a symmetric gap) */
    gp_nd_mesh_force_fn force; /* NULL: no force columns (a result read from a file) */
    const void *force_ctx;   /* not owned */
    int which;               /* passed to force */
} gp_nd_mesh;

/* What a gear engineer reads per mesh at one output time (reliability.h's quantities): rel
 * holds region[] (P(back), P(separated), P(drive): probabilities in the box, summing to the
 * mass), rate_separation (down-crossings of x = 1 per unit time), rate_recontact (up-crossings
 * of x = 1), rate_back_impact (down-crossings of x = -coast) and mean_back_speed; rate_wall
 * and mean_wall_speed are 0. se: Monte Carlo standard errors (zero for PI). The force
 * moments are of the mesh force F = kappa_i(t) g(x_i) over the normalised density. The speed
 * densities integrate to 1 over [0, u_max) on GP_IMPACT_BINS bins, u_max the largest |v| of
 * the v axis's box. */
typedef struct gp_nd_mesh_rel {
    gp_reliability rel, se;
    double force_mean, force_rms, force_mean_se, force_rms_se;
    double back_speed[GP_IMPACT_BINS];      /* |v| of the back-side impacts */
    double recontact_speed[GP_IMPACT_BINS]; /* v of the drive-side re-contacts */
    /* The rates and the mean back-impact speed over the window (t - w, t] of the result's
     * rate_window w (cut at the previous output and at the start), in win (region unused)
     * with MC standard errors in win_se: PI the trapezoid mean of its instantaneous rates at
     * its steps in the window (nd_reliability.h), MC the crossings counted there (rel's
     * rates). An output with no window (at the start) has PI's instantaneous rates, MC 0. */
    gp_reliability win, win_se;
} gp_nd_mesh_rel;

/* The columns of a mesh's table (HDF5 /reliability, export --what reliability), in order:
 * p_drive, p_separated, p_back, rate_separation, rate_recontact, rate_back_impact,
 * mean_back_speed, force_mean, force_rms. */
#define GP_ND_REL_COLUMNS 9

/* Name of column i (NULL outside). */
const char *gp_nd_rel_column_name(int i);

/* The values (se = 0) or the standard errors (se = 1) of m as the columns above. */
void gp_nd_rel_columns(const gp_nd_mesh_rel *m, int se, double out[GP_ND_REL_COLUMNS]);

/* The inverse: set m's values or errors from the columns. */
void gp_nd_rel_set_columns(gp_nd_mesh_rel *m, int se, const double in[GP_ND_REL_COLUMNS]);

/* The window columns (HDF5 /reliability's window, export's columns after those above):
 * rate_separation_window, rate_recontact_window, rate_back_impact_window,
 * mean_back_speed_window: m->win (se = 0) or m->win_se (se = 1). */
#define GP_ND_REL_WINDOW_COLUMNS 4
const char *gp_nd_rel_window_column_name(int i);
void gp_nd_rel_window_columns(const gp_nd_mesh_rel *m, int se,
                              double out[GP_ND_REL_WINDOW_COLUMNS]);
void gp_nd_rel_set_window_columns(gp_nd_mesh_rel *m, int se,
                                  const double in[GP_ND_REL_WINDOW_COLUMNS]);

/* One output time; arrays owned by the result. Standard errors (_se) Monte Carlo only
 * (else NULL, mass_se 0). */
typedef struct gp_nd_frame {
    double t;
    double mass, mass_se; /* probability in the box */
    double *mean, *cov;   /* d; d x d row-major (of the density in the box, normalised) */
    double *mean_se, *cov_se;
    double *marginal1;    /* every 1-D marginal: coordinate a's n[a] values at m1_offset[a] */
    double *marginal2;    /* every pair a < b (pair index gp_nd_pair_index): n[a] n[b] values
                             at m2_offset[pair], a fastest */
    double *marginal1_se, *marginal2_se;
    double *density;      /* the full density (size values, axis 0 fastest), or NULL */
    gp_nd_mesh_rel *mesh_rel; /* n_meshes entries (gp_nd_result_alloc_meshes), or NULL */
} gp_nd_frame;

typedef struct gp_nd_result {
    char method[8];  /* "pi" or "mc" */
    char scheme[32]; /* "split" (the engine's passes) or the Monte Carlo integrator */
    char model[32];  /* the model's registry name */
    int d;
    int n[GP_ND_RESULT_MAX_DIM];
    double lo[GP_ND_RESULT_MAX_DIM], hi[GP_ND_RESULT_MAX_DIM];
    char coord[GP_ND_RESULT_MAX_DIM][8]; /* coordinate names: x1, x2, v1, v2, ... */
    long size;                           /* prod n[a] */
    long m1_size, m2_size;               /* values of all 1-D and all 2-D marginals */
    long m1_offset[GP_ND_RESULT_MAX_DIM];
    long m2_offset[GP_ND_RESULT_MAX_PAIRS];
    double period; /* T, for times written in T */
    double dt;     /* PI step or MC step */
    long samples;  /* MC */
    unsigned long long seed;
    int has_se;      /* frames carry standard errors (MC) */
    int has_density; /* frames carry the full density */
    int n_frames;
    gp_nd_frame *frames;
    int n_history; /* mass in the box after each stretch of steps (PI) or output (MC) */
    double *history_t, *history_mass;
    double wall_seconds;
    char *case_text; /* the whole case, canonical text; owned */
    char version[32];
    char *warnings;  /* one per line, or NULL; owned */
    int has_physical;            /* the case had [physical]: its scales follow */
    gp_physical_scales physical; /* length (b, m), time (s), velocity (m/s), ... (units.h);
                                    two-stage: stage 1's (docs/TRAINS.md) */
    int n_meshes;    /* reliability per mesh in every frame (mesh_rel) when > 0 */
    gp_nd_mesh mesh[GP_ND_MAX_MESHES];
    double rate_window; /* the window of the mesh rates win (time, whole steps): MC counts
                           crossings over (t - rate_window, t], PI averages its rates there;
                           0: a PI result without one (instantaneous rates only) */
    /* gearpi pi --steady: steady.on, with what the solve found (nd_steady.h): lambda1 the
     * mass ratio of a period, residual, applications (periods), fell_back, depth;
     * stepped_periods the fall-back's periods; lambda2 and gap NaN (no Ritz values) */
    gp_result_steady steady;
    long steady_stepped_periods;
} gp_nd_result;

/* Index of the pair (a, b), a != b, among the d (d - 1) / 2 pairs in the order (0,1),
 * (0,2), ..., (0,d-1), (1,2), ...; -1 for a bad pair. */
int gp_nd_pair_index(int d, int a, int b);

/* Set up r for d coordinates (names coords[a], n[a] >= 2 points from lo[a] to hi[a]) and
 * n_frames zeroed frames, with standard errors if with_se and full densities if
 * with_density. Everything else zero. Free with gp_nd_result_free. */
gp_status gp_nd_result_init(gp_nd_result *r, int d, const int *n, const double *lo,
                            const double *hi, const char *const *coords, int n_frames,
                            int with_se, int with_density, gp_error *err);

/* Give every frame of r n (1..GP_ND_MAX_MESHES) zeroed mesh_rel entries, for the meshes m
 * (copied into r->mesh). */
gp_status gp_nd_result_alloc_meshes(gp_nd_result *r, int n, const gp_nd_mesh *m, gp_error *err);

/* Release what r owns and zero it (r may be NULL). */
void gp_nd_result_free(gp_nd_result *r);

/* Point i of coordinate a: lo[a] + i (hi[a] - lo[a]) / (n[a] - 1). */
double gp_nd_result_point(const gp_nd_result *r, int a, long i);

/* The coordinate named name, or -1. */
int gp_nd_result_axis(const gp_nd_result *r, const char *name);

/* Index of the frame whose time is closest to t, or -1 if none is within tol. */
int gp_nd_result_find_frame(const gp_nd_result *r, double t, double tol);

/* Append (t, mass) to the mass history (grows as needed). */
gp_status gp_nd_result_push_history(gp_nd_result *r, double t, double mass, gp_error *err);

/* 1 if r's marginals are bin averages (method "mc": histograms on bins of width h centred
 * on the points), 0 if they are the density's values at the points (method "pi"). */
int gp_nd_result_bin_averages(const gp_nd_result *r);

/* Which side gp_nd_compare_frames turns from node values into cell averages: 1 for a, 2 for
 * b (that side holds node values, the other bin averages), 0 for neither (PI against PI,
 * MC against MC). */
int gp_nd_compare_cell_averaged(const gp_nd_result *a, const gp_nd_result *b);

/* Distances between the marginals of frame ia of a and frame ib of b (compare.h's L1,
 * Hellinger, KS and the Monte Carlo noise floor, on the points of a): every 1-D marginal
 * into dist1[a] (d entries) and every 2-D marginal into dist2[pair] (d (d - 1) / 2; KS
 * NaN). Against bin averages, node values enter as the cell averages over the same bins of
 * the engine's interpolant (the quintic B-spline of the node values, zero data beyond the
 * box; gp_nd_compare_cell_averaged says which side). A marginal of b on another grid is
 * then resampled onto a's points (compare.h's gp_resample_line, gp_resample_joint on bins
 * centred on the points; zero outside b's box) and *resampled is set. GP_ERR_INVALID for
 * bad frames or other coordinates, GP_ERR_NOMEM without scratch memory. */
gp_status gp_nd_compare_frames(const gp_nd_result *a, int ia, const gp_nd_result *b, int ib,
                               gp_distances *dist1, gp_distances *dist2, int *resampled,
                               gp_error *err);

GP_END_DECLS

#endif
