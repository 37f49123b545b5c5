/* Reliability per mesh of a d-dimensional path-integration result (docs/TRAINS.md,
 * "Reliability per mesh"): for a mesh with deflection x_i and rate v_i (nd_result.h,
 * gp_nd_mesh), the probabilities of drive contact (x_i > 1), separation and back contact
 * (x_i < -coast), the Rice rates of tooth separation (down-crossings of x_i = 1), re-contact
 * (up-crossings of x_i = 1) and back-side impact (down-crossings of x_i = -coast), the
 * densities of the impact speeds and the mean and RMS of the mesh force. The flux |v_i| p
 * integrated over all the other coordinates is the flux of the 2-D marginal of (x_i, v_i),
 * so the quantities are those of reliability.h (gp_reliability_rice, the 2-D code) on the
 * quintic B-spline interpolant of that marginal (the engine's interpolant, docs/NDIM.md),
 * with the 2-D code's velocity rule (8 Gauss-Legendre points per cell, at least 64). Units:
 * dimensionless time; rates per unit time. Numerics only. */
#ifndef GEARPI_ND_RELIABILITY_H
#define GEARPI_ND_RELIABILITY_H

#include "gearpi/error.h"
#include "gearpi/export.h"
#include "gearpi/nd_result.h"

GP_BEGIN_DECLS

/* The quantities of mesh m from the marginals of frame f of r (a PI frame: densities at the
 * nodes) at the frame's time f->t, into *out (se zero). Regions: integrals of the quintic
 * interpolant of the x_i marginal, in the box (they sum to the mass); force moments over the
 * density normalised to its mass (zero when m->force is NULL). GP_ERR_INVALID for axes
 * outside r. */
gp_status gp_nd_mesh_reliability(const gp_nd_result *r, const gp_nd_frame *f,
                                 const gp_nd_mesh *m, gp_nd_mesh_rel *out, gp_error *err);

/* Every mesh of r (r->n_meshes, r->mesh) in every frame (r->frames[k].mesh_rel). */
gp_status gp_nd_result_reliability(gp_nd_result *r, gp_error *err);

GP_END_DECLS

#endif
