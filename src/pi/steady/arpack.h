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
#include <stdint.h>

typedef int gp_fint; /* Fortran INTEGER and LOGICAL of libarpack2 */

/* A start vector for dnaupd with info = 1 that is a function of n alone: resid[i] uniform
 * in [-1, 1) from a counter-based hash of i (the finaliser of SplitMix64, Steele, Lea &
 * Flood, OOPSLA 2014). With info = 0 ARPACK draws the start vector from its own random
 * state (dgetv0's saved seed), which depends on every earlier call in the process, so the
 * results would depend on what ran before (another sweep point, another rank). */
static inline void gp_arpack_start(double *resid, int n) {
    for (int i = 0; i < n; i++) {
        uint64_t z = (uint64_t)i + 0x9E3779B97F4A7C15u * (uint64_t)(i + 1);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
        z ^= z >> 31;
        resid[i] = (double)(z >> 11) * 0x1.0p-52 - 1.0;
    }
}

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
