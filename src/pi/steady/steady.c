/* The periodic steady state of path integration (steady.h): the eigenvector for the largest
 * eigenvalue of the one-period operator P = W_M ... W_1. First (anderson_depth > 0) as the
 * fixed point of one period of the scheme's own steps, renormalised, by Anderson
 * acceleration (Walker & Ni, "Anderson acceleration for fixed-point iterations", SIAM J.
 * Numer. Anal. 49 (2011)), which can stop after any application; the eigenvalues then are
 * Ritz values of the period map's Jacobian from the iteration's differences. If that does
 * not converge: the implicitly restarted Arnoldi method of ARPACK in its regular mode
 * (mode 1, "LM": largest magnitude; dnaupd by
 * reverse communication, then dneupd for the Ritz vectors: ARPACK Users' Guide, Lehoucq,
 * Sorensen & Yang, SIAM 1998, §3.3, §4.4). P is applied linearly, phase by phase on the
 * engine's planned operators (gp_pi_apply_phase). The Perron eigenvector of a Markov
 * operator is of one sign: it is sign-fixed by its mass, its negative interpolation
 * overshoot clipped once, and scaled to mass 1; its residual is then measured by one more
 * application. When lambda_2 comes too close to lambda_1 (a nearly coexisting solution, the
 * eigenvector ill-determined) or ARPACK fails, the density is found by stepping instead,
 * period by period with the scheme's own (clipping) steps, until its residual is below the
 * target. Method notes and measurements: docs/STEADY.md.
 *
 * First passage (the engine has an absorbing region): every step of P is followed by
 * emptying the region, as gp_pi_run does after its steps (gp_pi_absorb; the spline scheme's
 * steps also absorb the paths that visit the region inside a step, spline_op.c). P is then
 * sub-Markov, lambda_1 < 1, and its Perron vector is the quasi-stationary density (the
 * settled density of the survivors; Darroch & Seneta, "On quasi-stationary distributions
 * in absorbing discrete-time finite Markov chains", J. Appl. Prob. 2 (1965)). The survival
 * ratio of a period is measured on the density returned by one period of the scheme's own
 * steps (those of the run that follows), and the residual too; the spline's linear steps
 * lack the continuation of the survivors into the region that its own steps make
 * (spline_method.c), so there the polish by stepping does the last part.
 *
 * Steps with no linear form (the spline's continued tail: its fit to the density near the
 * box edge) refuse the first, linear, application: the start vector is then made by the
 * scheme's own steps, the acceleration iterates them as always, and its fall-back is
 * stepping instead of Arnoldi. */
#include <math.h>
#include <omp.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/reliability.h"
#include "gearpi/steady.h"
#include "pi/steady/arpack.h"
#include "pi/engine/method.h"
#include "pi/steady/steady_impl.h"

void gp_steady_opts_default(gp_steady_opts *o) {
    memset(o, 0, sizeof *o);
    o->tol = GP_STEADY_TOL_DEFAULT;
    o->nev = 2;
    o->ncv = 0;
    o->max_restarts = 300;
    o->gap_min = GP_STEADY_GAP_MIN_DEFAULT;
    o->period2_detect = 1;
    o->period2_gap = 0.05;
    o->fallback_periods = 2000;
    o->start_periods = 1;
    o->polish_periods = 300;
    o->clip_rounds = 4;
    o->anderson_depth = GP_STEADY_ANDERSON_DEPTH_DEFAULT;
    o->anderson_max = GP_STEADY_ANDERSON_MAX_DEFAULT;
}

/* The points of pi inside its absorbing region, as gp_pi_absorb finds them, into inside
 * (n); 0 if none or the region is inactive. */
static int region_points(const gp_pi *pi, unsigned char *inside) {
    return gp_pi_region_mask(pi, gp_pi_absorbing(pi), inside);
}

static void empty_region(const unsigned char *inside, double *p, int n) {
    if (inside)
        for (int i = 0; i < n; i++)
            if (inside[i])
                p[i] = 0.0;
}

/* One period from pi's phase, x -> y (distinct; s->work: 2n for the steps between), every
 * step linear or the scheme's own. A linear step with the clipping pattern in play (s->mode,
 * the scheme's step is clip(W_k x) up to a rescaling that changes only the scale): MASKED
 * zeroes the nodes of mask k (Z_k W_k, linear), WALK records the step's negative nodes as
 * mask k and zeroes them (the scheme's step, to scale). After every step the region's points
 * (s->inside, or NULL) are emptied. With integral: the trapezoidal rule over the steps of
 * the mass after each step, in time units (the survival within the period from x). */
static gp_status period_steps(const gp_steady_solve *s, const double *x, double *y, int linear,
                              double *integral, gp_error *err) {
    int n = s->n, M = s->M;
    int k0 = (int)(gp_pi_steps(s->pi) % M);
    int masked = linear && s->mode != GP_STEADY_LINEAR;
    double dt = gp_pi_step_length(s->pi), sum = 0.0;
    double prev = integral ? gp_steady_mass_of(s->w, x, n) : 0.0;
    const double *src = x;
    for (int q = 0; q < M; q++) {
        double *dst = q == M - 1 ? y : s->work + (size_t)(q % 2) * (size_t)n;
        int k = (k0 + q) % M;
        gp_status st = gp_pi_apply_phase(s->pi, k, src, dst, linear, err);
        if (st != GP_OK)
            return st;
        if (masked) {
            unsigned char *mk = s->mask + (size_t)k * (size_t)n;
            for (int i = 0; i < n; i++) {
                if (s->mode == GP_STEADY_WALK)
                    mk[i] = dst[i] < 0.0;
                if (mk[i])
                    dst[i] = 0.0;
            }
        }
        empty_region(s->inside, dst, n);
        if (integral) {
            double m = gp_steady_mass_of(s->w, dst, n);
            sum += 0.5 * (prev + m) * dt;
            prev = m;
        }
        src = dst;
    }
    if (integral)
        *integral = sum;
    return GP_OK;
}

gp_status gp_pi_apply_period(gp_pi *pi, const double *p_in, double *p_out, double *work,
                             gp_error *err) {
    int M = gp_pi_phase_count(pi);
    if (M < 1)
        return gp_error_set(err, GP_ERR_INVALID,
                            "steady state: the one-period operator needs planned phases, not "
                            "per-step operators (T/dt a whole number)");
    int n = gp_pi_n_points(pi);
    unsigned char *inside = malloc((size_t)(n > 0 ? n : 1));
    if (!inside)
        return gp_error_set(err, GP_ERR_NOMEM, "steady state: out of memory (%d points)", n);
    int any = region_points(pi, inside);
    gp_steady_solve s = {.pi = pi, .n = n, .M = M, .w = gp_pi_points_w(pi), .work = work,
                         .mode = GP_STEADY_LINEAR, .inside = any ? inside : NULL};
    gp_status st = period_steps(&s, p_in, p_out, 1, NULL, err);
    free(inside);
    return st;
}

void gp_steady_classify(const double *re, const double *im, int n, const gp_steady_opts *o,
                        double *gap, int *period2, int *fall_back) {
    *gap = NAN;
    *period2 = 0;
    *fall_back = 0;
    if (n < 2)
        return;
    double a1 = hypot(re[0], im[0]), a2 = hypot(re[1], im[1]);
    *gap = a1 > 0.0 ? 1.0 - a2 / a1 : NAN;
    *period2 = o->period2_detect && a1 > 0.0 && hypot(re[1] + a1, im[1]) <= o->period2_gap * a1;
    *fall_back = !(*gap >= o->gap_min) && !*period2;
}

/* ---- small helpers ------------------------------------------------------------------ */

static double l1_norm(const double *w, const double *p, int n) {
    double s = 0.0;
    for (int i = 0; i < n; i++)
        s += w[i] * fabs(p[i]);
    return s;
}

double gp_steady_mass_of(const double *w, const double *p, int n) {
    double s = 0.0;
    for (int i = 0; i < n; i++)
        s += w[i] * p[i];
    return s;
}

/* ||y - lambda p||_1 / ||p||_1 */
double gp_steady_residual_of(const double *w, const double *y, const double *p, double lambda,
                             int n) {
    double s = 0.0;
    for (int i = 0; i < n; i++)
        s += w[i] * fabs(y[i] - lambda * p[i]);
    double d = l1_norm(w, p, n);
    return d > 0.0 ? s / d : INFINITY;
}

void gp_steady_say(char *message, size_t size, const char *fmt, ...) {
    size_t len = strlen(message);
    if (len > 0 && len + 2 < size) {
        strcpy(message + len, "; ");
        len += 2;
    }
    if (len + 1 >= size)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(message + len, size - len, fmt, ap);
    va_end(ap);
}

#define say(info, ...) gp_steady_say((info)->message, sizeof (info)->message, __VA_ARGS__)

typedef gp_steady_solve solve;

enum { LINEAR = GP_STEADY_LINEAR, MASKED = GP_STEADY_MASKED, WALK = GP_STEADY_WALK };

/* y = P x, counted and reported; with integral, the survival within the period integrated
 * (period_steps). */
static gp_status counted_period(solve *s, const double *x, double *y, int linear,
                                double *integral, gp_error *err) {
    gp_status st = s->map ? s->map(s->map_ctx, x, y, err)
                          : period_steps(s, x, y, linear, integral, err);
    if (st != GP_OK)
        return st;
    s->info->applications++;
    if (s->info->applications >= s->expected)
        s->expected = s->info->applications + 1;
    if (gp_progress_report(&s->o->progress, s->info->applications, s->expected,
                           s->map ? s->map_time : gp_pi_time(s->pi), NAN))
        return gp_error_set(err, GP_ERR_INTERRUPTED,
                            "steady state: stopped after %ld applications of the period operator",
                            s->info->applications);
    return GP_OK;
}

gp_status gp_steady_period(gp_steady_solve *s, const double *x, double *y, int linear,
                           gp_error *err) {
    return counted_period(s, x, y, linear, NULL, err);
}

gp_status gp_steady_measured_period(gp_steady_solve *s, const double *x, double mass_in,
                                    double *y, int linear, gp_steady_measure *m,
                                    gp_error *err) {
    gp_status st = gp_steady_period(s, x, y, linear, err);
    if (st != GP_OK)
        return st;
    m->mass_in = isnan(mass_in) ? gp_steady_mass_of(s->w, x, s->n) : mass_in;
    m->mass_out = gp_steady_mass_of(s->w, y, s->n);
    m->ratio = m->mass_out / m->mass_in;
    m->ok = m->mass_in > 0.0 && m->mass_out > 0.0 && isfinite(m->mass_out);
    m->residual = m->ok ? gp_steady_residual_of(s->w, y, x, m->ratio, s->n) : INFINITY;
    return GP_OK;
}

/* ---- the fall-back: stepping -------------------------------------------------------- */

gp_status gp_steady_step_to_steady(solve *s, double *p, double *y, long max_periods,
                                   long *periods, double *ratio, gp_error *err) {
    gp_steady_info *info = s->info;
    double res = INFINITY;
    *ratio = NAN;
    long k = 0;
    s->expected = info->applications + max_periods;
    for (k = 0; k < max_periods; k++) {
        gp_steady_measure m;
        gp_status st = gp_steady_measured_period(s, p, NAN, y, 0, &m, err);
        if (st != GP_OK)
            return st;
        if (!m.ok)
            return gp_error_set(err, GP_ERR_NUMERIC,
                                "steady state: stepping: the mass after period %ld is %g", k + 1,
                                m.mass_out);
        res = m.residual;
        *ratio = m.ratio;
        for (int i = 0; i < s->n; i++)
            p[i] = y[i] / m.mass_out;
        if (res <= s->o->tol) {
            k++;
            break;
        }
    }
    info->residual = res;
    *periods = k;
    return GP_OK;
}

/* ---- Arnoldi ------------------------------------------------------------------------ */

/* ARPACK: the nev eigenvalues of largest modulus of P and the eigenvector of the largest,
 * from the start vector start (n). On success *ok = 1, info's eigenvalue list is filled
 * (largest modulus first), lambda1 and vec (n) are set; on an ARPACK failure *ok = 0 and
 * the reason is in info's message. */
static gp_status arnoldi(solve *s, const double *start, double *vec, double *lambda1, int *ok,
                         gp_error *err) {
    const gp_steady_opts *o = s->o;
    gp_steady_info *info = s->info;
    int n = s->n;
    gp_fint N = n, nev = o->nev, ncv = o->ncv > 0 ? o->ncv : (2 * nev + 1 > 28 ? 2 * nev + 1 : 28);
    if (ncv > n)
        ncv = n;
    if (ncv < nev + 2)
        ncv = nev + 2;
    gp_fint ldv = N, lworkl = 3 * ncv * ncv + 6 * ncv, ido = 0, ainfo = 1;
    gp_fint iparam[11] = {0}, ipntr[14] = {0};
    /* ARPACK's test is ||r||_2 <= tol |theta| for unit Ritz vectors; our target is the
     * L1 residual after clipping: a tenth of it leaves room for the difference. */
    double tol = 0.1 * o->tol;
    iparam[0] = 1;               /* exact shifts */
    iparam[2] = o->max_restarts; /* restarts */
    iparam[6] = 1;               /* mode 1: A x = lambda x */
    double *resid = malloc((size_t)n * sizeof *resid);
    double *v = malloc((size_t)n * (size_t)ncv * sizeof *v);
    double *workd = malloc(3 * (size_t)n * sizeof *workd);
    double *workl = malloc((size_t)lworkl * sizeof *workl);
    double *z = malloc((size_t)n * (size_t)(nev + 1) * sizeof *z);
    double *workev = malloc(3 * (size_t)ncv * sizeof *workev);
    gp_fint *select = calloc((size_t)ncv, sizeof *select);
    double dr[GP_STEADY_MAX_EV + 1], di[GP_STEADY_MAX_EV + 1];
    gp_status st = GP_OK;
    *ok = 0;
    if (!resid || !v || !workd || !workl || !z || !workev || !select) {
        st = gp_error_set(err, GP_ERR_NOMEM, "steady state: out of memory (%d points, basis %d)",
                          n, (int)ncv);
        goto done;
    }
    memcpy(resid, start, (size_t)n * sizeof *resid);
    s->expected = info->applications + 3 * ncv;
    for (;;) {
        dnaupd_(&ido, "I", &N, "LM", &nev, &tol, resid, &ncv, v, &ldv, iparam, ipntr, workd,
                workl, &lworkl, &ainfo, 1, 2);
        if (ido != -1 && ido != 1)
            break;
        st = gp_steady_period(s, workd + ipntr[0] - 1, workd + ipntr[1] - 1, 1, err);
        if (st != GP_OK)
            goto done;
    }
    if (ainfo != 0) {
        say(info, "ARPACK dnaupd failed (info %d%s, %d of %d eigenvalues converged)", (int)ainfo,
            ainfo == 1 ? ": restarts exhausted" : ainfo == 3 ? ": no shifts could be applied" : "",
            (int)iparam[4], (int)nev);
        goto done;
    }
    gp_fint rvec = 1, einfo = 0;
    double sigmar = 0.0, sigmai = 0.0;
    dneupd_(&rvec, "A", select, dr, di, z, &ldv, &sigmar, &sigmai, workev, "I", &N, "LM", &nev,
            &tol, resid, &ncv, v, &ldv, iparam, ipntr, workd, workl, &lworkl, &einfo, 1, 1, 2);
    int nconv = (int)iparam[4];
    if (einfo != 0 || nconv < 1) {
        say(info, "ARPACK dneupd failed (info %d, %d eigenvalues converged)", (int)einfo, nconv);
        goto done;
    }
    if (nconv > nev + 1)
        nconv = nev + 1;
    /* order by modulus, largest first (a conjugate pair: positive imaginary part first) */
    int idx[GP_STEADY_MAX_EV + 1];
    for (int i = 0; i < nconv; i++)
        idx[i] = i;
    for (int i = 1; i < nconv; i++)
        for (int j = i; j > 0; j--) {
            int a = idx[j - 1], b = idx[j];
            double ma = hypot(dr[a], di[a]), mb = hypot(dr[b], di[b]);
            if (mb > ma || (mb == ma && di[b] > di[a])) {
                idx[j - 1] = b;
                idx[j] = a;
            } else
                break;
        }
    info->n_lambda = nconv < GP_STEADY_MAX_EV ? nconv : GP_STEADY_MAX_EV;
    for (int i = 0; i < info->n_lambda; i++) {
        info->lambda_re[i] = dr[idx[i]];
        info->lambda_im[i] = di[idx[i]];
    }
    int top = idx[0];
    if (di[top] != 0.0 || !(dr[top] > 0.0)) {
        say(info, "the eigenvalue of largest modulus is %.6g%+.6gi, not real and positive",
            dr[top], di[top]);
        goto done;
    }
    memcpy(vec, z + (size_t)top * (size_t)n, (size_t)n * sizeof *vec);
    *lambda1 = dr[top];
    *ok = 1;
done:
    free(resid);
    free(v);
    free(workd);
    free(workl);
    free(z);
    free(workev);
    free(select);
    return st;
}

/* ---- the solve ---------------------------------------------------------------------- */

static gp_status check_opts(const gp_steady_opts *o, int n, gp_error *err) {
    if (!(o->tol > 0.0) || !(o->tol < 1.0))
        return gp_error_set(err, GP_ERR_INVALID, "steady state: tolerance %g (need 0 < tol < 1)",
                            o->tol);
    if (o->nev < 2 || o->nev > GP_STEADY_MAX_EV - 1)
        return gp_error_set(err, GP_ERR_INVALID, "steady state: nev = %d (need 2..%d)", o->nev,
                            GP_STEADY_MAX_EV - 1);
    if (n < o->nev + 3)
        return gp_error_set(err, GP_ERR_INVALID,
                            "steady state: %d points are too few for %d eigenvalues", n, o->nev);
    if (o->ncv < 0 || o->max_restarts < 1 || o->fallback_periods < 1 || o->start_periods < 0 ||
        o->polish_periods < 0 || o->clip_rounds < 0 || o->anderson_depth < 0 ||
        (o->anderson_depth > 0 && o->anderson_max < 1) ||
        !(o->gap_min >= 0.0) || !(o->period2_gap >= 0.0))
        return gp_error_set(err, GP_ERR_INVALID,
                            "steady state: bad options (ncv %d, max_restarts %d, fallback_periods "
                            "%ld, start_periods %d, gap_min %g, period2_gap %g)",
                            o->ncv, o->max_restarts, o->fallback_periods, o->start_periods,
                            o->gap_min, o->period2_gap);
    return GP_OK;
}

/* Sign-fix, clip and scale the eigenvector vec to mass 1; the clipped mass relative to its
 * L1 norm goes to info. Returns 0 if vec has no mass of either sign. */
static int to_density(const double *w, double *vec, int n, gp_steady_info *info) {
    double m = gp_steady_mass_of(w, vec, n), norm = l1_norm(w, vec, n);
    if (!(norm > 0.0) || m == 0.0)
        return 0;
    double sign = m > 0.0 ? 1.0 : -1.0, neg = 0.0;
    for (int i = 0; i < n; i++) {
        vec[i] *= sign;
        if (vec[i] < 0.0) {
            neg -= w[i] * vec[i];
            vec[i] = 0.0;
        }
    }
    info->clipped = neg / norm;
    double kept = gp_steady_mass_of(w, vec, n);
    if (!(kept > 0.0))
        return 0;
    for (int i = 0; i < n; i++)
        vec[i] /= kept;
    return 1;
}

/* The scheme's steps clip (spline): the clipped linear eigenvector vec (mass 1) is not their
 * fixed point. Near it they are linear with a frozen clipping pattern, Z_k W_k, and the
 * fixed point is the eigenvector of that masked operator when the pattern is the one its
 * own period produces. Rounds: walk one period from vec with the scheme's steps (recording
 * the pattern; its residual, lambda the mass ratio, ends the rounds when <= tol), then
 * Arnoldi on the masked operator from vec. info->residual is finally measured by one
 * period of the scheme's own steps. The eigenvalue list of info stays that of the linear
 * operator. */
static gp_status frozen_clipping(solve *s, double *vec, double *y, double *lambda1,
                                 gp_error *err) {
    gp_steady_info *info = s->info, keep = *info;
    const gp_steady_opts *o = s->o;
    int n = s->n;
    double first = info->residual, clipped = info->clipped, walk_res = INFINITY;
    s->mask = calloc((size_t)s->M * (size_t)n, 1);
    if (!s->mask)
        return gp_error_set(err, GP_ERR_NOMEM, "steady state: out of memory (clipping pattern)");
    int round = 0, ok = 1, solves = 0;
    for (; round < o->clip_rounds; round++) {
        gp_steady_measure walk;
        s->mode = WALK;
        gp_status st = gp_steady_measured_period(s, vec, NAN, y, 1, &walk, err);
        s->mode = LINEAR;
        if (st != GP_OK)
            return st;
        walk_res = walk.residual;
        if (walk_res <= o->tol)
            break;
        double lam = NAN;
        s->mode = MASKED;
        st = arnoldi(s, vec, y, &lam, &ok, err);
        s->mode = LINEAR;
        solves++;
        if (st != GP_OK)
            return st;
        if (!ok || !to_density(s->w, y, n, info))
            break;
        memcpy(vec, y, (size_t)n * sizeof *vec);
    }
    /* the residual by the scheme's own steps */
    gp_steady_measure m;
    gp_status st = gp_steady_measured_period(s, vec, NAN, y, 0, &m, err);
    if (st != GP_OK)
        return st;
    double res = m.residual;
    *lambda1 = m.ratio; /* the mass the scheme's period keeps */
    memcpy(info->lambda_re, keep.lambda_re, sizeof info->lambda_re);
    memcpy(info->lambda_im, keep.lambda_im, sizeof info->lambda_im);
    info->n_lambda = keep.n_lambda;
    info->clipped = clipped;
    info->residual = res;
    info->clip_rounds = solves;
    say(info, "residual %.3g after clipping %.3g of negative values: %d round%s with the "
              "steps' clipping pattern frozen%s, residual %.3g",
        first, clipped, solves, solves == 1 ? "" : "s",
        ok ? "" : " (the masked eigenproblem failed)", res);
    return GP_OK;
}

/* The steady density by Anderson acceleration of the scheme's own period from the start
 * vec (the clipping of the spline's steps, the absorbing region and the renormalisation are
 * all in the map: its fixed point is what the run's steps keep). On success (*done = 1):
 * vec is the density (negative rounding clipped, mass 1), *lambda1 the mass the period keeps,
 * info's residual measured by the scheme's period on vec and its eigenvalue list lambda_1,
 * lambda_1 mu_k from the Ritz values mu_k of the period map's Jacobian (whose eigenvalues
 * are lambda_k / lambda_1, k >= 2, and 0). Ritz values of modulus above 1 cannot belong to a
 * mass-preserving nonnegative map (its spectral radius is 1): they come from a change of
 * the clipping pattern between two differences and are left out. Not converged within
 * anderson_max applications, or no Ritz value: *done = 0, vec restored, said in info. */
static gp_status accelerate(solve *s, double *vec, double *y, double *lambda1, int *done,
                            gp_error *err) {
    const gp_steady_opts *o = s->o;
    gp_steady_info *info = s->info;
    int n = s->n;
    *done = 0;
    double *start = malloc((size_t)n * sizeof *start);
    if (!start)
        return gp_error_set(err, GP_ERR_NOMEM, "steady state: out of memory (%d points)", n);
    memcpy(start, vec, (size_t)n * sizeof *start);
    double m = gp_steady_mass_of(s->w, vec, n);
    if (!(m > 0.0)) {
        free(start);
        return GP_OK;
    }
    for (int i = 0; i < n; i++)
        vec[i] /= m;
    double ratio = NAN, res = NAN, mre[GP_STEADY_MAX_EV + 2], mim[GP_STEADY_MAX_EV + 2];
    long k = 0;
    int nr = 0, want = o->nev + 2 < GP_STEADY_MAX_EV ? o->nev + 2 : GP_STEADY_MAX_EV;
    gp_status st = gp_steady_anderson(s, vec, y, o->anderson_depth, o->anderson_max, &ratio, &res, &k,
                            want, mre, mim, &nr, err);
    if (st != GP_OK) {
        free(start);
        return st;
    }
    int kept = 0, spurious = 0;
    for (int i = 0; i < nr; i++) {
        if (hypot(mre[i], mim[i]) > 1.0) {
            spurious++;
            continue;
        }
        mre[kept] = mre[i], mim[kept] = mim[i];
        kept++;
    }
    if (!(res <= o->tol) || kept < 1) {
        say(info, "Anderson: %s after %ld applications (residual %.3g): %s instead",
            res <= o->tol ? "no Ritz value of the period map" : "not converged", k, res,
            s->no_linear ? "stepping (the steps have no linear form for Arnoldi)" : "Arnoldi");
        memcpy(vec, start, (size_t)n * sizeof *vec);
        free(start);
        return GP_OK;
    }
    free(start);
    info->n_lambda = 1 + (kept < GP_STEADY_MAX_EV - 1 ? kept : GP_STEADY_MAX_EV - 1);
    info->lambda_re[0] = ratio, info->lambda_im[0] = 0.0;
    for (int i = 1; i < info->n_lambda; i++)
        info->lambda_re[i] = ratio * mre[i - 1], info->lambda_im[i] = ratio * mim[i - 1];
    info->residual = res;
    if (!to_density(s->w, vec, n, info)) {
        say(info, "Anderson acceleration: the iterate has no mass");
        return GP_OK;
    }
    if (info->clipped > 0.0) { /* rounding left negative values: measure again */
        gp_steady_measure m;
        st = gp_steady_measured_period(s, vec, 1.0, y, 0, &m, err);
        if (st != GP_OK)
            return st;
        ratio = m.ratio;
        info->residual = m.residual;
    }
    *lambda1 = ratio;
    info->accelerated = 1;
    say(info, "Anderson: %ld applications%s", k,
        spurious ? " (Ritz values above 1 left out)" : "");
    *done = 1;
    return GP_OK;
}

gp_status gp_pi_steady(gp_pi *pi, const gp_steady_opts *o, gp_steady_info *info,
                       gp_error *err) {
    double w0 = omp_get_wtime();
    gp_steady_info local;
    if (!info)
        info = &local;
    memset(info, 0, sizeof *info);
    info->gap = info->residual = info->start_residual = info->stepping_periods = NAN;
    int M = gp_pi_phase_count(pi), n = gp_pi_n_points(pi);
    if (M < 1)
        return gp_error_set(err, GP_ERR_INVALID,
                            "steady state: needs one operator per phase of the period (T/dt a "
                            "whole number), not per-step operators");
    info->phases = M;
    gp_status st = check_opts(o, n, err);
    if (st != GP_OK)
        return st;
    solve s = {.pi = pi, .o = o, .info = info, .n = n, .M = M, .w = gp_pi_points_w(pi),
               .mode = LINEAR};
    double *work = malloc(2 * (size_t)n * sizeof *work);
    double *p = malloc((size_t)n * sizeof *p), *y = malloc((size_t)n * sizeof *y);
    double *vec = malloc((size_t)n * sizeof *vec);
    unsigned char *inside = malloc((size_t)n);
    if (!work || !p || !y || !vec || !inside) {
        st = gp_error_set(err, GP_ERR_NOMEM, "steady state: out of memory (%d points)", n);
        goto done;
    }
    s.work = work;
    const gp_absorb *region = gp_pi_absorbing(pi);
    info->absorbing = region && region->active;
    info->survival_ratio = info->escape_rate = info->mean_first_passage = info->mean_periods =
        NAN;
    if (region_points(pi, inside))
        s.inside = inside;
    /* with an absorbing region: the scheme's own steps measure the final residual and the
     * survival ratio (the run that follows steps with them) */
    const int final_linear = !info->absorbing;
    double ratio = NAN; /* absorbing: the survival ratio of the density kept */
    memcpy(p, gp_pi_density(pi), (size_t)n * sizeof *p);
    empty_region(s.inside, p, n);
    double m0 = gp_steady_mass_of(s.w, p, n);
    if (!(m0 > 0.0)) {
        st = gp_error_set(err, GP_ERR_INVALID, "steady state: the density has mass %g", m0);
        goto done;
    }
    for (int i = 0; i < n; i++)
        p[i] /= m0;

    /* where stepping would start: the residual of pi's density, and the start vector, one
     * period linearly (the operator Arnoldi would see). A scheme whose steps have no linear
     * form (the spline's continued tail, which is fitted to the density) refuses that: then
     * the scheme's own steps make the start, the acceleration iterates them as always, and
     * its fall-back is stepping, not Arnoldi. */
    s.expected = 1 + o->start_periods;
    gp_steady_measure m;
    gp_error why;
    gp_error_clear(&why);
    st = gp_steady_measured_period(&s, p, 1.0, y, 1, &m, &why);
    if (st == GP_ERR_UNSUPPORTED) {
        if (o->anderson_depth == 0) {
            st = gp_error_set(err, GP_ERR_UNSUPPORTED,
                              "steady state: Arnoldi alone (anderson_depth 0, steady_method = "
                              "arnoldi) needs linear steps, which this scheme lacks (%s): "
                              "the Anderson acceleration (the default) iterates its own steps",
                              why.message);
            goto done;
        }
        st = gp_steady_measured_period(&s, p, 1.0, y, 0, &m, err);
        s.no_linear = st == GP_OK;
        if (s.no_linear)
            say(info, "the steps have no linear form: the start by the scheme's own steps, no "
                      "Arnoldi");
    } else if (st != GP_OK && err)
        *err = why;
    if (st != GP_OK)
        goto done;
    info->start_residual = m.residual;
    memcpy(vec, o->start_periods > 0 ? y : p, (size_t)n * sizeof *vec);
    for (int k = 1; k < o->start_periods; k++) {
        st = gp_steady_period(&s, vec, y, !s.no_linear, err);
        if (st != GP_OK)
            goto done;
        memcpy(vec, y, (size_t)n * sizeof *vec);
    }

    double lambda1 = NAN;
    int ok = 0;
    int accelerated = 0;
    if (o->anderson_depth > 0) {
        st = accelerate(&s, vec, y, &lambda1, &accelerated, err);
        if (st != GP_OK)
            goto done;
    }
    if (accelerated)
        ok = 1;
    else if (!s.no_linear) {
        st = arnoldi(&s, vec, vec, &lambda1, &ok, err);
        if (st != GP_OK)
            goto done;
    }
    int period2 = 0, fall_back = !ok;
    if (ok) {
        if (info->n_lambda >= 2) {
            gp_steady_classify(info->lambda_re, info->lambda_im, info->n_lambda, o, &info->gap,
                               &period2, &fall_back);
            double a2 = hypot(info->lambda_re[1], info->lambda_im[1]);
            if (a2 > 0.0 && a2 < 1.0 && info->start_residual > o->tol)
                info->stepping_periods = log(o->tol / info->start_residual) / log(a2);
            else if (info->start_residual <= o->tol)
                info->stepping_periods = 0.0;
            else
                info->stepping_periods = INFINITY;
        }
        info->period2 = period2;
        info->mass_loss = 1.0 - lambda1;
        if (fall_back)
            say(info, "gap 1 - |lambda_2|/|lambda_1| = %.3g below gap_min = %.3g (lambda_2 = "
                      "%.6g%+.6gi: a nearly coexisting solution, the eigenvector is "
                      "ill-determined)",
                info->gap, o->gap_min, info->lambda_re[1], info->lambda_im[1]);
        if (!fall_back && !accelerated && !to_density(s.w, vec, n, info)) {
            say(info, "the eigenvector has no mass");
            fall_back = 1;
        }
    }
    if (fall_back) {
        info->fell_back = 1;
        long k = 0;
        st = gp_steady_step_to_steady(&s, p, y, o->fallback_periods, &k, &ratio, err);
        if (st != GP_OK)
            goto done;
        say(info, "fell back to stepping: %ld periods to residual %.3g%s", k, info->residual,
            info->residual <= o->tol ? "" : " (not converged within fallback_periods)");
        if (info->n_lambda == 0) { /* no eigenvalues found: lambda_1 is what stepping keeps */
            info->n_lambda = 1;
            info->lambda_re[0] = ratio, info->lambda_im[0] = 0.0;
            info->mass_loss = 1.0 - ratio;
        }
        memcpy(vec, p, (size_t)n * sizeof *vec);
    } else if (accelerated) {
        ratio = lambda1; /* the residual was measured by the scheme's own period */
        if (!(info->residual <= o->tol))
            say(info, "residual %.3g above the target %.3g", info->residual, o->tol);
    } else {
        st = gp_steady_measured_period(&s, vec, 1.0, y, final_linear, &m, err);
        if (st != GP_OK)
            goto done;
        if (!final_linear)
            ratio = m.ratio; /* the mass the scheme's period keeps */
        info->residual = final_linear ? gp_steady_residual_of(s.w, y, vec, lambda1, n)
                                      : m.residual;
        if (!(info->residual <= o->tol) && o->anderson_depth > 0) {
            double before = info->residual, res = NAN, last = NAN;
            long k = 0;
            st = gp_steady_anderson(&s, vec, y, o->anderson_depth,
                          o->anderson_max, &last, &res, &k, 0, NULL, NULL, NULL, err);
            if (st != GP_OK)
                goto done;
            info->residual = res;
            lambda1 = last;
            info->mass_loss = 1.0 - lambda1;
            ratio = lambda1;
            say(info, "Anderson: %ld applications from residual %.3g to %.3g", k, before, res);
        }
        if (!(info->residual <= o->tol) && o->clip_rounds > 0) {
            st = frozen_clipping(&s, vec, y, &lambda1, err);
            if (st != GP_OK)
                goto done;
            info->mass_loss = 1.0 - lambda1;
            ratio = lambda1; /* measured by the scheme's own period */
        }
        if (!(info->residual <= o->tol) && o->polish_periods > 0) {
            /* the scheme's steps are not linear (clipping): their fixed point differs from
             * the linear eigenvector by about the clipped mass; step to it from there */
            double before = info->residual;
            long k = 0;
            info->polished = 1;
            double last = NAN;
            st = gp_steady_step_to_steady(&s, vec, y, o->polish_periods, &k, &last, err);
            if (st != GP_OK)
                goto done;
            if (k > 0)
                ratio = last;
            say(info, "polished by %ld stepped periods from residual %.3g to %.3g", k, before,
                info->residual);
        }
        if (!(info->residual <= o->tol))
            say(info, "residual %.3g above the target %.3g", info->residual, o->tol);
    }
    if (period2)
        say(info, "lambda_2 = %.6g: near period 2T (the response nearly repeats only every 2T; "
                  "a transient alternates between two densities and decays like |lambda_2|^k)",
            info->lambda_re[1]);
    if (info->absorbing) {
        double T = M * gp_pi_step_length(pi), inside = NAN;
        /* E tau = int_0^inf S dt = (int_0^T s(u) du) / (1 - lambda): from the quasi-stationary
         * state the survival repeats scaled by lambda every period */
        st = counted_period(&s, vec, y, 0, &inside, err);
        if (st != GP_OK)
            goto done;
        info->survival_ratio = ratio;
        info->mass_loss = 1.0 - ratio;
        info->escape_rate = -log(ratio) / T;
        info->mean_first_passage = inside / (1.0 - ratio);
        info->mean_periods = 1.0 / (1.0 - ratio);
        char where[64];
        gp_absorb_format(region, where, sizeof where);
        if (ratio > 0.0 && ratio < 1.0)
            say(info, "absorbing %s: quasi-stationary density (mass 1), a period keeps %.9g, "
                      "escape rate %.4g, mean first passage %.4g",
                where, ratio, info->escape_rate, info->mean_first_passage);
        else
            say(info, "absorbing region %s: a period of the scheme's steps keeps %.12g of the "
                      "quasi-stationary density (not in (0, 1): no escape rate)",
                where, ratio);
    } else if (!info->fell_back && info->mass_loss > o->tol)
        say(info, "a period keeps %.12g of the mass: the box loses %.3g of the probability "
                  "per period; the density returned is the quasi-stationary one, scaled to "
                  "mass 1",
            1.0 - info->mass_loss, info->mass_loss);
    if (!info->absorbing && !info->fell_back && info->mass_loss < -o->tol)
        say(info, "a period multiplies the mass by %.12g: the scheme creates %.3g of probability "
                  "per period (a discretisation error: refine the grid); the density returned "
                  "is scaled to mass 1",
            1.0 - info->mass_loss, -info->mass_loss);
    st = gp_pi_set_density(pi, vec, err);
done:
    free(s.mask);
    free(inside);
    free(work);
    free(p);
    free(y);
    free(vec);
    info->seconds = omp_get_wtime() - w0;
    return st;
}
