/* Prototypes of the two ARPACK routines the steady state uses (arpack-ng, Debian's
 * libarpack2: Fortran 77, 32-bit integers, every argument by reference, and the hidden
 * lengths of the character arguments appended at the end, as gfortran passes them).
 * dnaupd: implicitly restarted Arnoldi iteration for a real nonsymmetric operator by
 * reverse communication; dneupd: Ritz values and vectors after it converged. Meaning of
 * every argument: the comments at the top of dnaupd.f and dneupd.f (ARPACK Users' Guide,
 * Lehoucq, Sorensen & Yang, SIAM 1998, chapter 3 and appendix). Private to src/pi. */
#ifndef GEARPI_PI_ARPACK_H
#define GEARPI_PI_ARPACK_H

#include <stddef.h>

typedef int gp_fint; /* Fortran INTEGER and LOGICAL of libarpack2 */

void dnaupd_(gp_fint *ido, const char *bmat, const gp_fint *n, const char *which,
             const gp_fint *nev, const double *tol, double *resid, const gp_fint *ncv,
             double *v, const gp_fint *ldv, gp_fint *iparam, gp_fint *ipntr, double *workd,
             double *workl, const gp_fint *lworkl, gp_fint *info, size_t bmat_len,
             size_t which_len);

void dneupd_(const gp_fint *rvec, const char *howmny, gp_fint *select, double *dr, double *di,
             double *z, const gp_fint *ldz, const double *sigmar, const double *sigmai,
             double *workev, const char *bmat, const gp_fint *n, const char *which,
             const gp_fint *nev, const double *tol, double *resid, const gp_fint *ncv,
             double *v, const gp_fint *ldv, gp_fint *iparam, gp_fint *ipntr, double *workd,
             double *workl, const gp_fint *lworkl, gp_fint *info, size_t howmny_len,
             size_t bmat_len, size_t which_len);

#endif
