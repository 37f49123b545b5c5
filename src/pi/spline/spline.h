/* The interpolation path-integration scheme "spline" (MODELS.md §3.4), the accurate default for
 * all three models. The density lives on the uniform node grid of the box (the cell
 * corners: cells + 1 nodes per axis) and is interpolated by tensor-product B-splines
 * (bspline.h). One step t0 -> t0 + dt is the Strang splitting of the Fokker–Planck operator
 * into Liouville transport by the deterministic flow and the exact Gaussian convolution in
 * v (variance D dt):
 *     p_n(X) = J_a(X) sum_j g_j J_b(Z_j) p_{n-1}(S_j),
 *     Y = Phi(t0 + dt -> t0 + dt/2)(X),  Z_j = Y + (0, sqrt(D dt) z_j),
 *     S_j = Phi(t0 + dt/2 -> t0)(Z_j),
 * with (z_j, g_j) a Gauss–Hermite rule, Phi the backward hybrid flow (gp_model_flow with
 * impacts inverted) and J the Jacobian determinants of the backward maps (Liouville:
 * exp(damping * dt/2) times 1/s^2 per impact; or central differences). p_{n-1} is the
 * spline of the node values, zero outside the box: what the step would bring in from
 * outside is lost, and shows as lost mass. The operator from spline coefficients to node
 * values is sparse and depends only on (t0 mod T); it is built once per phase (plan) and
 * applied every period (prefilter + sparse product). Method notes and accuracy study:
 * docs/SPLINE.md. References: Naess & Moe, "Efficient path integration methods for
 * nonlinear dynamic systems", Prob. Eng. Mech. 15 (2000); Strang, SIAM J. Numer. Anal. 5
 * (1968); for the saltation determinant of an impact, di Bernardo et al., Piecewise-smooth
 * Dynamical Systems (2008), §2.5 / §7.
 *
 * All quantities are dimensionless (MODELS.md §2); densities are per unit area of the (x, v)
 * plane; node values are stored x fastest: p[iv * nx + ix]. Results do not depend on the
 * number of threads. Private to the path-integration engine. */
#ifndef GEARPI_PI_SPLINE_H
#define GEARPI_PI_SPLINE_H

#include "gearpi/error.h"
#include "gearpi/model.h"
#include "gearpi/result.h"

/* What p_{n-1} is beyond the box. */
typedef enum {
    GP_SPLINE_OUTSIDE_ZERO = 0, /* zero: an absorbing boundary (what enters is lost) */
    GP_SPLINE_OUTSIDE_TAIL      /* the density's outward exponential decay at the nearest
                                   boundary point, continued (docs/SPLINE.md) */
} gp_spline_outside;

/* What happens to negative node values (interpolation overshoot) after a step. */
typedef enum {
    GP_SPLINE_CLIP_CONSERVE = 0, /* set to 0, the mass this adds taken back from the positive
                                    values in proportion: no probability created (default) */
    GP_SPLINE_CLIP_ZERO,         /* set to 0: adds the clipped mass (recorded) */
    GP_SPLINE_CLIP_OFF           /* kept */
} gp_spline_clip;

typedef enum {
    GP_SPLINE_LIOUVILLE = 0, /* det = exp(damping * time) * s^(-2 * impacts): exact */
    GP_SPLINE_DIFFERENCES    /* central differences of the backward maps (checks the above) */
} gp_spline_jacobian;

/* Options. Set with gp_spline_opts_default, then change fields. */
typedef struct gp_spline_opts {
    int degree_x, degree_v;      /* B-spline degree per axis, 3 or 5; 0 (default): 5, except 3
                                    along x for the rattle model (gp_spline_degrees) */
    int hermite;                 /* Gauss–Hermite nodes (0: automatic, gp_spline_hermite_auto) */
    gp_spline_jacobian jacobian; /* default Liouville */
    gp_spline_outside outside;   /* default zero */
    gp_spline_clip clip;         /* negative node values after a step (default: conserve) */
    int threads;                 /* OpenMP threads (<= 0: OpenMP default) */
    double fd_step;              /* differences: step as a fraction of the node spacing (1e-3) */
    gp_flow_opts flow;           /* tolerances of the backward flow (gp_flow_opts_default) */
    gp_absorb absorb;            /* first passage (default inactive): a pair (node, z_j) whose
                                    path of the step meets this open half-plane in x contributes
                                    0, a node inside it gets an empty row (docs/RELIABILITY.md) */
    int rest_mean;               /* rattle, s < 1: the wall node at rest (v = 0) on a wall that
                                    the force does not press takes the mean of its two wall
                                    neighbours instead of its point value, which cuts a loop
                                    through the impact that is unstable at low restitution or
                                    short steps (docs/SPLINE.md, "Low restitution");
                                    1 (default); 0: the point value */
} gp_spline_opts;

void gp_spline_opts_default(gp_spline_opts *o);

/* The degrees used for options o and model m: 0 means quintic, but cubic along x for the
 * rattle model, whose walls make quintic not-a-knot ends unstable (docs/SPLINE.md). */
void gp_spline_degrees(const gp_spline_opts *o, const gp_model *m, int *kx, int *kv);

/* The box and its cells: nodes at the cell corners, cells_x + 1 by cells_v + 1. */
typedef struct gp_spline_box {
    double x_lo, x_hi, v_lo, v_hi;
    int cells_x, cells_v;
} gp_spline_box;

typedef struct gp_spline gp_spline; /* opaque: model, node grid, splines, options */

/* Set up the scheme for model m (validated) with noise intensity D > 0 on box b.
 * *out is owned by the caller (gp_spline_free). */
gp_status gp_spline_create(gp_spline **out, const gp_model *m, double D, const gp_spline_box *b,
                           const gp_spline_opts *o, gp_error *err);
void gp_spline_free(gp_spline *s); /* s may be NULL */

/* The node grid: nx * nv nodes; coordinates and quadrature weights of node i = iv*nx + ix
 * (arrays of n owned by s; the weights integrate the spline of the node values exactly). */
int gp_spline_n_nodes(const gp_spline *s);
const double *gp_spline_nodes_x(const gp_spline *s);
const double *gp_spline_nodes_v(const gp_spline *s);
const double *gp_spline_nodes_w(const gp_spline *s);

/* Number of doubles of the scratch that gp_spline_coefficients and gp_spline_apply need
 * (the coefficients come first in it). */
long gp_spline_work_size(const gp_spline *s);

/* Spline coefficients of node values p into work (gp_spline_work_size doubles); returns
 * the pointer to the coefficients inside work. */
const double *gp_spline_coefficients(const gp_spline *s, const double *p, double *work);

/* Value at (x, v) of the spline with coefficients c; 0 outside the box. */
double gp_spline_value(const gp_spline *s, const double *c, double x, double v);

/* Independent Gaussians (means, variances > 0) sampled on the nodes into p. */
void gp_spline_gaussian(const gp_spline *s, double mean_x, double mean_v, double var_x,
                        double var_v, double *p);

/* Integral over the box of the spline through p: sum_i w_i p_i. */
double gp_spline_mass(const gp_spline *s, const double *p);

/* Gauss–Hermite nodes chosen when opts.hermite is 0, for a step dt (docs/SPLINE.md). */
int gp_spline_hermite_auto(const gp_spline *s, double dt);

/* The automatic rule itself, for model m, noise intensity D, step dt and node spacing h_v
 * along v (same units), with r = sqrt(D dt) / h_v: 6 + ceil(r) nodes, but 8 + ceil(2 r) for
 * the rattle model (its impacts make the integrand discontinuous); at most 48
 * (docs/SPLINE.md, "Noise quadrature"; spline_hermite.c). gp_spline_hermite_auto(s, dt) is
 * this for s. */
int gp_spline_hermite_nodes(const gp_model *m, double D, double dt, double h_v);

/* The step operator t0 -> t0 + dt: node values from spline coefficients, CSR by node. */
typedef struct gp_spline_op {
    double t0, dt;
    int n;          /* rows: nodes */
    int hermite;    /* Gauss–Hermite nodes used */
    long nnz;       /* stored entries */
    long *row_ptr;  /* n + 1 offsets */
    int *col;       /* coefficient index av * mx + ax, ascending within a row */
    double *val;
    /* the same rows as runs of consecutive columns, the layout of the product: run r
     * covers columns run_col[r] .. + run_len[r] - 1, its values next in val; row i has the
     * runs run_ptr[i] .. run_ptr[i + 1] - 1. Set by gp_spline_op_build as it emits the rows;
     * code that changes the pattern of col rebuilds them (gp_spline_op_index_runs). */
    long runs;
    long *run_ptr;
    int *run_col;
    unsigned char *run_len;
    long pairs;     /* (node, Hermite node) pairs */
    long outside;   /* pairs whose start point S_j lies outside the box: they contribute 0,
                       or with GP_SPLINE_OUTSIDE_TAIL the continued tail (tail[] below) */
    long dropped;   /* pairs with no unique past (rattle: a sticking phase); contribute 0 */
    long absorbed;  /* pairs whose path meets opts.absorb's region, nodes inside it counted
                       with all their pairs; contribute 0 */
    double *absorb_edge; /* with opts.absorb: the probability that the step without the
                            region would lose through the box edges is sum_k absorb_edge[k] c[k]
                            for coefficients c (mx * mv, owned; the rest of the step's loss is
                            the absorbed probability: spline_method.c); else NULL */
    double seconds; /* wall time of the build */
    /* GP_SPLINE_OUTSIDE_TAIL: the pairs starting outside, rows in tail_ptr (n + 1) */
    long *tail_ptr;
    struct gp_spline_tail {
        double x, v;   /* nearest point of the box */
        double dx, dv; /* S_j - (x, v): the signed distances beyond the box */
        double f;      /* weight g_j J_a J_b */
    } *tail;
} gp_spline_op;

/* Build the operator of the step t0 -> t0 + dt (dt > 0). On error op is left zeroed; the
 * error reported is that of the lowest failing node (independent of threads). */
gp_status gp_spline_op_build(const gp_spline *s, double t0, double dt, gp_spline_op *op,
                             gp_error *err);
void gp_spline_op_free(gp_spline_op *op); /* op may be NULL */

/* What one application did. */
typedef struct gp_spline_apply_info {
    double clipped;   /* mass of the negative node values clipped (0 with GP_SPLINE_CLIP_OFF) */
    double inflow;    /* mass brought in from beyond the box (GP_SPLINE_OUTSIDE_TAIL) */
    double min_value; /* most negative node value before clipping (0 if none) */
} gp_spline_apply_info;

/* p_out = op(spline of p_in), then clipping if enabled. work: gp_spline_work_size
 * doubles. p_in and p_out must differ. info may be NULL. */
void gp_spline_apply(const gp_spline *s, const gp_spline_op *op, const double *p_in,
                     double *p_out, double *work, gp_spline_apply_info *info);

/* Fill frame f (allocated by gp_result_alloc on display d, with n_native = node count or 0)
 * for node values p at time t: mass, mean, covariance and region masses (x < -1, |x| < 1,
 * x > 1) as exact integrals of the spline over the box; joint density as the exact bin
 * averages of the spline on d; marginals as exact bin averages of its integral over the
 * other axis; f->native = p if allocated. */
gp_status gp_spline_fill_frame(const gp_spline *s, const double *p, double t,
                               const gp_display *d, gp_frame *f, gp_error *err);

/* The display density alone: joint[iv * d->nx + ix] = exact bin averages of the spline
 * through p (as in gp_spline_fill_frame). */
gp_status gp_spline_display(const gp_spline *s, const double *p, const gp_display *d,
                            double *joint, gp_error *err);

/* What an engine running the scheme did (gp_spline_engine_stats, spline_engine.h). */
typedef struct gp_spline_stats {
    int phases;          /* M (0: rebuilt every step) */
    long built;          /* operators built */
    long steps;          /* steps taken */
    long nnz;            /* entries of the operators built */
    int hermite;         /* Gauss–Hermite nodes */
    double plan_seconds; /* building operators */
    double step_seconds; /* applying them */
    double clipped_sum;  /* mass of the clipped negative values, summed over steps */
    double clipped_max;  /* largest per step */
    double inflow_sum;   /* mass brought in from beyond the box, summed over steps */
    double min_value;    /* most negative node value seen before clipping */
    long outside;        /* pairs starting outside the box, over built operators */
    long dropped;        /* pairs without a unique past, over built operators */
} gp_spline_stats;

#endif
