/* Closed-form covariance of the source's Gaussian transition (MODELS.md §3.2): the covariance
 * after dt of x'' + alpha x' + kappa x = xi, E[xi(t) xi(t+s)] = D delta(s), started from a
 * point. With g the impulse response (g(0) = 0, g'(0) = 1) it is
 *     var_x = D int_0^dt g^2,  cov_xv = D g(dt)^2 / 2,  var_v = D int_0^dt g'^2
 * (Lyapunov equation P' = A P + P A^T + B B^T, P(0) = 0), which is what the source's
 * formulas (its chapter 3; MODELS.md §3.2) write out for the under-damped case.
 *
 * Method. With lambda_{1,2} = (-alpha +- d)/2 the roots of l^2 + alpha l + kappa and
 * d^2 = alpha^2 - 4 kappa (negative when under-damped: d = 2 i w_d), g = (e^{l1 s} - e^{l2 s})/d,
 *     int g^2 = [psi(c+d) + psi(c-d) - 2 psi(c)] / d^2,  c = -alpha,  psi(m) = int_0^dt e^{ms} ds,
 * a centred second difference. In the scaled variables x = alpha dt, w = d dt (w^2 = e real)
 * this is evaluated in one of two ways, chosen so that neither cancels:
 *  - directly, with phi(z) = expm1(z)/z (complex for the under-damped case) when |w| > 1 and
 *    |w| > x/2: then the second difference is of the order of its terms;
 *  - otherwise by its Taylor series in w^2 about the critically damped case,
 *        int g^2 = dt^3 sum_k 2 e^{k-1} m_{2k}(x)/(2k)!,  m_n(x) = int_0^1 u^n e^{-xu} du,
 *    whose terms shrink at least by min(|e|/x^2, |e|/((2k+1)(2k+2))) <= 1/4; the m_n come from
 *    a positive series and a downward recurrence (for x > 1 as regularised incomplete gamma
 *    functions P(n+1, x) = x^{n+1} m_n / n!), so every step adds positive numbers.
 * This covers under-, critically and over-damped steps, alpha dt -> 0 and kappa -> 0 with
 * no 0/0 and no loss of digits beyond a small constant factor (about one digit at worst).
 * The zero-stiffness case has its own short form with expm1 and a series for small alpha dt.
 * The mean is not computed here: it is the deterministic step (gp_model_flow). */
#include "pi/source/transition.h"

#include <math.h>

/* Highest index of m_n kept in the series branch; 2 * SERIES_TERMS + 1 <= N_MOMENTS. */
#define N_MOMENTS 61
#define SERIES_TERMS 30

/* expm1(z)/z for real z, exact limit 1 at 0. */
static double phi_real(double z) {
    return z == 0.0 ? 1.0 : expm1(z) / z;
}

/* expm1(a + i b) without cancellation in the real part: (re, im). */
static void expm1_complex(double a, double b, double *re, double *im) {
    double sh = sin(0.5 * b);
    *re = expm1(a) * cos(b) - 2.0 * sh * sh;
    *im = exp(a) * sin(b);
}

/* b[n], n = 0 .. N_MOMENTS: for x <= 1, m_n(x)/n!; for x > 1, P(n+1, x) = x^{n+1} m_n(x)/n!.
 * Both are computed from the top index down, adding positive terms only. */
static void scaled_moments(double x, double b[N_MOMENTS + 1]) {
    const int N = N_MOMENTS;
    double ex = exp(-x);
    if (x <= 1.0) {
        /* b_N = e^{-x} sum_j x^j / (N+j+1)!;  b_{n-1} = x b_n + e^{-x}/n!. */
        double inv_fact = 1.0; /* 1/N! */
        for (int k = 2; k <= N; k++)
            inv_fact /= k;
        double term = inv_fact / (N + 1), sum = 0.0;
        for (int j = 0; j < 60 && term > 1e-300; j++) {
            sum += term;
            if (term < 1e-18 * sum)
                break;
            term *= x / (N + j + 2);
        }
        b[N] = ex * sum;
        for (int n = N; n >= 1; n--) {
            b[n - 1] = x * b[n] + ex * inv_fact; /* inv_fact = 1/n! here */
            inv_fact *= n;
        }
        return;
    }
    /* Poisson terms p_n = e^{-x} x^n / n! (never overflow: they are probabilities). */
    double log_fact = 0.0;
    for (int k = 2; k <= N; k++)
        log_fact += log((double)k);
    double log_x = log(x);
    double p_top = exp(-x + N * log_x - log_fact); /* p_N */
    double P;
    if (x <= N + 40.0) {
        /* Tail P(N+1, x) = sum_{j > N} p_j: positive terms, decreasing once j > x. */
        double term = p_top * x / (N + 1), sum = 0.0;
        for (int j = N + 1; j < N + 400; j++) {
            sum += term;
            if (j > x && term < 1e-18 * sum)
                break;
            term *= x / (j + 1);
        }
        P = sum;
    } else {
        /* 1 - P(N+1, x) = sum_{j <= N} p_j is small here (x exceeds N by 40 or more). */
        double term = p_top, q = 0.0;
        for (int j = N; j >= 0 && term > 0.0; j--) {
            q += term;
            if (term < 1e-18 * q)
                break;
            term *= j / x;
        }
        P = 1.0 - q;
    }
    b[N] = P;
    double p = p_top;
    for (int n = N; n >= 1; n--) {
        b[n - 1] = b[n] + p; /* P(n, x) = P(n+1, x) + p_n */
        p *= n / x;
    }
}

/* Series branch: int g^2 / dt^3 and int g'^2 / dt from the scaled moments (x, e = w^2). */
static void series_integrals(double x, double e, double *Ix, double *Iv) {
    double b[N_MOMENTS + 1];
    scaled_moments(x, b);
    double X = x > 1.0 ? x : 1.0; /* b_n = a_n X^{n+1}, a_n = m_n / n! */
    double eps = e / (X * X);
    double c_even = (x * x + e) / (2.0 * X * X), c_odd = x / X;
    /* int g^2  = dt^3 / X^3 * sum_{k>=1} 2 eps^{k-1} b_{2k}
     * int g'^2 = dt / X * [b_0 + sum_{k>=1} eps^{k-1} c_even b_{2k} - c_odd sum_{k>=0} eps^k b_{2k+1}] */
    double sx = 0.0, sv = b[0] - c_odd * b[1], pw = 1.0;
    for (int k = 1; k <= SERIES_TERMS; k++) {
        double tx = 2.0 * pw * b[2 * k];
        double tv = pw * (c_even * b[2 * k] - c_odd * eps * b[2 * k + 1]);
        sx += tx;
        sv += tv;
        if (fabs(tx) <= 1e-17 * fabs(sx) && fabs(tv) <= 1e-17 * fabs(sv))
            break;
        pw *= eps;
    }
    *Ix = sx / (X * X * X);
    *Iv = sv / X;
}

/* Direct branch (|w| > 1 and |w| > x/2): int g^2 / dt^3 and int g'^2 / dt. */
static void direct_integrals(double x, double e, double *Ix, double *Iv) {
    double phi_c = phi_real(-x);
    if (e >= 0.0) { /* over-damped: w real, 0 < w <= x */
        double w = sqrt(e);
        double ap = w - x, am = -w - x; /* (c +- d) dt */
        *Ix = (phi_real(ap) + phi_real(am) - 2.0 * phi_c) / e;
        /* (w-x)^2 phi(w-x) = (w-x) expm1(w-x); (w+x)^2 phi(-w-x) = -(w+x) expm1(-w-x) */
        *Iv = (ap * expm1(ap) + am * expm1(am) - 2.0 * (x * x - e) * phi_c) / (4.0 * e);
    } else { /* under-damped: w = i v, the two terms are complex conjugates */
        double v = sqrt(-e);
        double re, im;
        expm1_complex(-x, v, &re, &im); /* expm1(z), z = -x + i v */
        double r2 = x * x + v * v;
        double re_phi = (-x * re + v * im) / r2; /* Re(expm1(z)/z) */
        double re_zexpm1 = -x * re - v * im;     /* Re(z expm1(z)) = Re(z^2 phi(z)) */
        *Ix = 2.0 * (phi_c - re_phi) / (v * v);
        *Iv = (r2 * phi_c - re_zexpm1) / (2.0 * v * v);
    }
}

/* g(dt)/dt = e^{-x/2} sinh(w/2)/(w/2), smooth through w = 0 (sin for w = i v). */
static double impulse_response(double x, double e) {
    if (fabs(e) < 4.0) { /* |w/2| < 1: series of sinh(s)/s in s^2 = e/4 */
        double y = 0.25 * e, term = 1.0, sum = 0.0;
        for (int k = 1; k < 30; k++) {
            sum += term;
            if (fabs(term) < 1e-18 * sum)
                break;
            term *= y / ((2.0 * k) * (2.0 * k + 1.0));
        }
        return exp(-0.5 * x) * sum;
    }
    if (e > 0.0) {
        double w = sqrt(e);
        return exp(0.5 * (w - x)) * (-expm1(-w)) / w;
    }
    double v = sqrt(-e);
    return exp(-0.5 * x) * sin(0.5 * v) / (0.5 * v);
}

static int bad_arguments(double a, double b, double D, double dt) {
    return !(a >= 0.0) || !(b >= 0.0) || !(D >= 0.0) || !(dt >= 0.0) || !isfinite(a) ||
           !isfinite(b) || !isfinite(D) || !isfinite(dt);
}

void gp_cf_covariance_contact(double kappa, double alpha, double D, double dt, double cov[3]) {
    if (bad_arguments(kappa, alpha, D, dt)) {
        cov[0] = cov[1] = cov[2] = NAN;
        return;
    }
    if (dt == 0.0) {
        cov[0] = cov[1] = cov[2] = 0.0;
        return;
    }
    double x = alpha * dt;
    double e = x * x - 4.0 * kappa * dt * dt; /* (d dt)^2 */
    double u = sqrt(fabs(e));
    double Ix, Iv;
    if (u <= 1.0 || u <= 0.5 * x)
        series_integrals(x, e, &Ix, &Iv);
    else
        direct_integrals(x, e, &Ix, &Iv);
    double g = impulse_response(x, e) * dt;
    cov[0] = D * Ix * dt * dt * dt;
    cov[1] = 0.5 * D * g * g;
    cov[2] = D * Iv * dt;
}

/* int_0^1 ((1 - e^{-xu})/x)^2 du = [1 - 2 phi(-x) + phi(-2x)] / x^2
 *   = sum_{m>=0} (-x)^m (2^{m+2} - 2) / (m+3)!   (the series for x <= 1). */
static double free_position_integral(double x) {
    if (x > 1.0)
        return (1.0 - 2.0 * phi_real(-x) + phi_real(-2.0 * x)) / (x * x);
    double sum = 0.0, pw = 1.0, two = 4.0, inv_fact = 1.0 / 6.0; /* (-x)^m, 2^{m+2}, 1/(m+3)! */
    for (int m = 0; m < 60; m++) {
        double term = pw * (two - 2.0) * inv_fact;
        sum += term;
        if (fabs(term) < 1e-18 * sum)
            break;
        pw *= -x;
        two *= 2.0;
        inv_fact /= (m + 4);
    }
    return sum;
}

void gp_cf_covariance_free(double alpha, double D, double dt, double cov[3]) {
    if (bad_arguments(alpha, 0.0, D, dt)) {
        cov[0] = cov[1] = cov[2] = NAN;
        return;
    }
    double x = alpha * dt;
    double g = dt * phi_real(-x); /* (1 - e^{-alpha dt}) / alpha */
    cov[0] = D * dt * dt * dt * free_position_integral(x);
    cov[1] = 0.5 * D * g * g;
    cov[2] = D * dt * phi_real(-2.0 * x); /* (1 - e^{-2 alpha dt}) / (2 alpha) */
}
