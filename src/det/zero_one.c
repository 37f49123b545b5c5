/* The 0-1 test for chaos, correlation method (Gottwald & Melbourne, "On the implementation
 * of the 0-1 test for chaos", SIAM J. Appl. Dyn. Syst. 8, 129-145, 2009): for a frequency c
 * the translation variables p_c(n) = sum_{j<=n} phi_j cos(j c), q_c(n) = sum phi_j sin(j c)
 * of the series phi grow like sqrt(n) (a diffusion) for a chaotic series and stay bounded
 * for a regular one. The mean-square displacement M_c(n), n <= N / 10, averaged over the
 * N - n available starts, less its oscillatory term (E phi)^2 (1 - cos n c) / (1 - cos c),
 * is D_c(n); K_c is the correlation coefficient of D_c(n) with n, and K the median of K_c
 * over random c in (pi/5, 4 pi/5), which discards the resonant c of a periodic series. */
#include "gearpi/lyapunov.h"

#include <math.h>
#include <stdlib.h>

static uint64_t splitmix64(uint64_t *x) {
    uint64_t z = (*x += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

static int by_value(const void *a, const void *b) {
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* K_c for one c; p, q scratch of n + 1 numbers, D of ncut. */
static double k_of_c(const double *phi, long n, long ncut, double mean, double c, double *p,
                     double *q, double *D) {
    p[0] = q[0] = 0.0;
    for (long j = 1; j <= n; j++) {
        p[j] = p[j - 1] + phi[j - 1] * cos((double)j * c);
        q[j] = q[j - 1] + phi[j - 1] * sin((double)j * c);
    }
    for (long k = 1; k <= ncut; k++) {
        double acc = 0.0;
        for (long j = 1; j + k <= n; j++) {
            const double dp = p[j + k] - p[j], dq = q[j + k] - q[j];
            acc += dp * dp + dq * dq;
        }
        const double M = acc / (double)(n - k);
        D[k - 1] = M - mean * mean * (1.0 - cos((double)k * c)) / (1.0 - cos(c));
    }
    /* correlation of D with 1..ncut */
    const double xm = 0.5 * (double)(ncut + 1);
    double dm = 0.0;
    for (long k = 0; k < ncut; k++)
        dm += D[k];
    dm /= (double)ncut;
    double sxy = 0.0, sxx = 0.0, syy = 0.0;
    for (long k = 0; k < ncut; k++) {
        const double dx = (double)(k + 1) - xm, dy = D[k] - dm;
        sxy += dx * dy;
        sxx += dx * dx;
        syy += dy * dy;
    }
    return (syy > 0.0) ? sxy / sqrt(sxx * syy) : 0.0;
}

gp_status gp_zero_one_test(const double *series, long n, int n_c, uint64_t seed, double *K,
                           gp_error *err) {
    if (!series || !K || n < 100 || n_c < 1)
        return gp_error_set(err, GP_ERR_INVALID,
                            "0-1 test: need a series of at least 100 numbers and n_c >= 1 "
                            "(got %ld, %d)",
                            n, n_c);
    double mean = 0.0, big = 0.0;
    for (long j = 0; j < n; j++) {
        if (!isfinite(series[j]))
            return gp_error_set(err, GP_ERR_INVALID, "0-1 test: value %ld is not finite", j);
        mean += series[j];
        big = fmax(big, fabs(series[j]));
    }
    mean /= (double)n;
    double var = 0.0;
    for (long j = 0; j < n; j++)
        var += (series[j] - mean) * (series[j] - mean);
    if (sqrt(var / (double)n) <= 1e-10 * big) {
        *K = 0.0; /* no variation: p_c, q_c are exact oscillations, nothing grows */
        return GP_OK;
    }
    const long ncut = n / 10;
    double *p = malloc((size_t)(n + 1) * sizeof *p);
    double *q = malloc((size_t)(n + 1) * sizeof *q);
    double *D = malloc((size_t)ncut * sizeof *D);
    double *kc = malloc((size_t)n_c * sizeof *kc);
    if (!p || !q || !D || !kc) {
        free(p);
        free(q);
        free(D);
        free(kc);
        return gp_error_set(err, GP_ERR_NOMEM, "0-1 test: out of memory");
    }
    const double pi = 3.14159265358979323846;
    uint64_t state = seed;
    for (int i = 0; i < n_c; i++) {
        const double u = (double)(splitmix64(&state) >> 11) * 0x1.0p-53;
        const double c = pi / 5.0 + u * (3.0 * pi / 5.0);
        kc[i] = k_of_c(series, n, ncut, mean, c, p, q, D);
    }
    qsort(kc, (size_t)n_c, sizeof *kc, by_value);
    *K = (n_c % 2) ? kc[n_c / 2] : 0.5 * (kc[n_c / 2 - 1] + kc[n_c / 2]);
    free(p);
    free(q);
    free(D);
    free(kc);
    return GP_OK;
}
