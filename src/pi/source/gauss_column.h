/* One column of a Gaussian source scheme's step operator (MODELS.md §3.1, 3.2): the entries
 * W_ij = q(X_i | X_j) w_j for a bivariate Gaussian q, truncated at a Mahalanobis radius.
 * Private to the path-integration engine. */
#ifndef GEARPI_PI_GAUSS_COLUMN_H
#define GEARPI_PI_GAUSS_COLUMN_H

#include "pi/source/source_scheme.h"
#include "pi/source/transition.h"

/* Contribute source point j's column for the Gaussian q (mean, covariance) to sink, and its
 * quadrature total over the grid pattern continued beyond the box (operator.h). Returns
 * GP_ERR_NUMERIC if the covariance is not positive definite or not finite. */
gp_status gp_gauss_column(const gp_source_step *s, int j, const gp_gauss2 *q, gp_op_sink *sink,
                          gp_error *err);

#endif
