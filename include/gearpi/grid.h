/* The state-space grid of the source path-integration schemes (MODELS.md §3.5): the box
 * [x_lo, x_hi] x [v_lo, v_hi] split into cells_x x cells_v equal cells, each carrying
 * k x k Gauss–Legendre points. The density lives on those points and integrals over
 * the box are sums with the product Gauss weights.
 *
 * Index convention: along x, point ix = cell * k + a (a = 0..k-1, ascending x), so the
 * nx = cells_x * k coordinates grid->x[] are ascending; the same along v. The point
 * (ix, iv) has the flat index i = iv * nx + ix (x fastest, as the display grid of
 * result.h) and the weight w[i] = wx[ix] * wv[iv] (units of area in the (x, v) plane).
 * Nodes and weights on [-1, 1] come from quadrature.h. */
#ifndef GEARPI_GRID_H
#define GEARPI_GRID_H

#include "gearpi/error.h"
#include "gearpi/quadrature.h" /* the rules in each cell (gp_gauss_legendre) */
#include "gearpi/export.h"

GP_BEGIN_DECLS

typedef struct gp_grid {
    double x_lo, x_hi, v_lo, v_hi; /* the box */
    int cells_x, cells_v;          /* cells per axis */
    int k;                         /* Gauss–Legendre points per cell and axis */
    int nx, nv;                    /* points per axis: cells * k */
    int n;                         /* nx * nv */
    double hx, hv;                 /* cell widths */
    double *x, *wx;                /* nx coordinates and 1-D weights along x (owned) */
    double *v, *wv;                /* nv coordinates and 1-D weights along v (owned) */
    double *w;                     /* n product weights w[iv * nx + ix] (owned) */
    double *node, *node_w;         /* the k reference nodes and weights on [-1, 1] (owned) */
} gp_grid;

/* Build a grid over [x_lo, x_hi] x [v_lo, v_hi] with the given cells and k points per cell
 * and axis. On error g is left zeroed. Free with gp_grid_free. */
gp_status gp_grid_create(gp_grid *g, double x_lo, double x_hi, int cells_x, double v_lo,
                         double v_hi, int cells_v, int k, gp_error *err);

/* Release what g owns and zero it (g may be NULL). */
void gp_grid_free(gp_grid *g);

/* Flat index of point (ix, iv). */
static inline int gp_grid_index(const gp_grid *g, int ix, int iv) { return iv * g->nx + ix; }

/* Integral over the box of the density given on the points: sum_i w[i] p[i]. */
double gp_grid_integrate(const gp_grid *g, const double *p);

/* Integral of f(x, v) * p over the box for f = 1, x, v, x^2, xv, v^2: writes mass,
 * mean[2] (E x, E v divided by the mass) and cov[3] (var x, cov xv, var v about that
 * mean). mean and cov are NaN when the mass is not positive. */
void gp_grid_moments(const gp_grid *g, const double *p, double *mass, double mean[2],
                     double cov[3]);

/* Integral of p over the points with x < a (region < 0), a <= x <= b (0) or x > b (> 0)
 * for the regions of MODELS.md §3.5 (a = -1, b = 1): writes out[3] = (x < -1, |x| <= 1, x > 1).
 * The split is by quadrature point, so it is exact only where -1 and 1 are cell edges. */
void gp_grid_region_masses(const gp_grid *g, const double *p, double out[3]);

/* Value at (x, v) of the per-cell tensor Lagrange interpolant (degree k-1 per axis) of the
 * density given on the points; 0 outside the box. */
double gp_grid_interpolate(const gp_grid *g, const double *p, double x, double v);

/* The Lagrange basis of the grid's k Gauss-Legendre reference nodes (g->node) at xi in
 * [-1, 1] (a cell mapped onto the reference interval): ell[a], a < k. */
void gp_grid_lagrange(const gp_grid *g, double xi, double *ell);

/* The cell of coordinate y along an axis (from lo, cell width h, `cells` cells), clamped to
 * [0, cells), and the Lagrange weights ell[a] of its k points at y; returns the cell. */
int gp_grid_axis_cell(const gp_grid *g, double y, double lo, double h, int cells, double *ell);

/* Interpolation stencil of (x, v): the k x k point indices of the cell containing it and
 * their Lagrange weights, so that the interpolant is sum_s weight[s] p[index[s]].
 * Arrays hold at least k*k entries. Returns the stencil size (k*k), or 0 outside the box.
 * For schemes that evaluate the density at off-grid points (MODELS.md §3.3). */
int gp_grid_stencil(const gp_grid *g, double x, double v, int *index, double *weight);

GP_END_DECLS

#endif
