/* cos and sin of a small phase |p| <= 0.8 by their Taylor series to p^16 and p^17
 * (remainders below 3e-18, under the rounding of the result): cheaper than the C library
 * where a flow needs the phase of many nearby instants (the smooth model's stages, the
 * closed-form pieces' sampling steps). Private to src/model. */
#ifndef GEARPI_MODEL_TRIG_SMALL_H
#define GEARPI_MODEL_TRIG_SMALL_H

/* *c = cos p, *s = sin p, for |p| <= 0.8 (callers use the C library beyond). */
static inline void gp_taylor_cos_sin(double p, double *c, double *s) {
    static const double cos_taylor[9] = {1.0,
                                         -1.0 / 2.0,
                                         1.0 / 24.0,
                                         -1.0 / 720.0,
                                         1.0 / 40320.0,
                                         -1.0 / 3628800.0,
                                         1.0 / 479001600.0,
                                         -1.0 / 87178291200.0,
                                         1.0 / 20922789888000.0};
    static const double sin_taylor[9] = {1.0,
                                         -1.0 / 6.0,
                                         1.0 / 120.0,
                                         -1.0 / 5040.0,
                                         1.0 / 362880.0,
                                         -1.0 / 39916800.0,
                                         1.0 / 6227020800.0,
                                         -1.0 / 1307674368000.0,
                                         1.0 / 355687428096000.0};
    const double p2 = p * p;
    double pc = cos_taylor[8], ps = sin_taylor[8];
    for (int k = 7; k >= 0; k--) {
        pc = pc * p2 + cos_taylor[k];
        ps = ps * p2 + sin_taylor[k];
    }
    *c = pc;
    *s = p * ps;
}

#endif
