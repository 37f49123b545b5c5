/* One pass of a planned linear step (gp_nd_step, linear.c), for the files that build on
 * its passes (split.c takes the Ornstein-Uhlenbeck block's from it). Internal. */
#ifndef GEARPI_ND_LINEAR_IMPL_H
#define GEARPI_ND_LINEAR_IMPL_H

#include "gearpi/nd.h"

typedef enum { PASS_MAP, PASS_GAUSS } pass_kind;

struct gp_nd_pass {
    pass_kind kind;
    int axis;
    double alpha, gain;              /* map: departure alpha z + beta0 + sum coef_j z_j */
    double beta0;
    double coef[GP_ND_MAX_DIM];      /* coef[axis] = 0 */
    double sigma;                    /* gauss */
};

#endif
