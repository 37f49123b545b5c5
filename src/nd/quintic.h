/* The quintic B-spline of the d-dimensional engine (docs/NDIM.md): the six weights of
 * an evaluation point and the two poles of the interpolation prefilter. Internal. */
#ifndef GEARPI_ND_QUINTIC_H
#define GEARPI_ND_QUINTIC_H

/* Poles of the quintic B-spline's interpolation filter (Unser 1999, Thevenaz et al. 2000):
 * the roots inside the unit circle of z^4 + 26 z^3 + 66 z^2 + 26 z + 1 (times z^-2). */
#define GP_ND_Z1 (-0.43057534709997379)
#define GP_ND_Z2 (-0.043096288203264653)

/* Weights at u = i + t (0 <= t < 1) of the coefficients i-2 .. i+3: w[s] is the centred
 * quintic B-spline at t + 2 - s (Horner forms of its polynomial pieces). */
static inline void gp_nd_weights5(double t, double *w) {
    double s = 1.0 - t, c = 1.0 / 120.0, s2 = s * s, t2 = t * t;
    w[0] = c * s2 * s2 * s;
    w[1] = c * (26.0 + t * (-50.0 + t * (20.0 + t * (20.0 + t * (-20.0 + t * 5.0)))));
    w[2] = c * (66.0 + t2 * (-60.0 + t2 * (30.0 - t * 10.0)));
    w[3] = c * (66.0 + s2 * (-60.0 + s2 * (30.0 - s * 10.0)));
    w[4] = c * (26.0 + s * (-50.0 + s * (20.0 + s * (20.0 + s * (-20.0 + s * 5.0)))));
    w[5] = c * t2 * t2 * t;
}

#endif
