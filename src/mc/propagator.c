/* Exact one-step propagator of a linear piece of the piecewise and rattling models:
 * x' = v, v' = -kappa x - c v + c0 + cc cos(Omega t) + cs sin(Omega t), from the closed-form
 * motion of model/linear_piece.c (the same that the deterministic flows use): the transition
 * matrix of the damped oscillator and the responses from rest to the three forcing terms. */
#include "mc/mc_impl.h"
#include "model/linear_piece.h"

#include <math.h>

void gp_mc_lin_init(gp_mc_lin *L, double kappa, double c, double omega, double h) {
    gp_lin_piece lp;
    if (gp_lin_piece_init(&lp, kappa, c, omega) != 0) {
        /* c <= 0 (excluded by the model's validation): a propagator that shows as a fault */
        for (int i = 0; i < 2; i++)
            L->P[i][0] = L->P[i][1] = L->g0[i] = L->gc[i] = L->gs[i] = NAN;
        return;
    }
    gp_lin_piece_propagator(&lp, h, L->P, L->g0, L->gc, L->gs);
}
