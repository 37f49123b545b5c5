/* The Lyapunov exponents of the noisy system (bifurcation.h, gp_lyapunov_noisy): sample paths
 * of the model with additive white noise, each carrying its tangent vectors. With additive
 * noise the variational equation of the path is the deterministic one, J(t, y(t)) along the
 * noisy y(t), and the events keep their saltation matrices: the noise kick is the same for
 * every nearby state, so it moves the state but not the tangents. The largest exponent
 * averaged over paths, and its sign change with the noise level or a parameter, is the
 * dynamical (D-) bifurcation of random dynamical systems (L. Arnold, Random Dynamical
 * Systems, Springer 1998, ch. 9). Paths in parallel; each path's normals come from the Monte
 * Carlo engine's counter-based Philox streams keyed by (seed, step, path), so the result
 * does not depend on the threads. */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "det/det_impl.h"
#include "gearpi/bifurcation.h"
#include "mc/normal.h"

void gp_noisy_lyap_opts_default(gp_noisy_lyap_opts *o) {
    memset(o, 0, sizeof *o);
    o->samples = 64;
    o->seed = 1;
    o->transient = 50;
    o->periods = 200;
    o->steps_per_period = 50;
    gp_flow_opts_default(&o->flow);
    o->flow.rtol = 1e-10;
    o->flow.atol = 1e-12;
}

void gp_noisy_lyap_result_free(gp_noisy_lyap_result *r) {
    if (!r)
        return;
    free(r->per_sample);
    r->per_sample = NULL;
}

/* The kick of step j into the velocity of s (a state on a wall is released by a kick into
 * the gap; one into the wall leaves it resting). */
static void kick(gp_var_state *s, double dv) {
    if (s->stuck == GP_STUCK_HIGH) {
        if (dv < 0) {
            s->stuck = GP_FREE;
            s->y[1] = dv;
        }
    } else if (s->stuck == GP_STUCK_LOW) {
        if (dv > 0) {
            s->stuck = GP_FREE;
            s->y[1] = dv;
        }
    } else {
        s->y[1] += dv;
    }
}

/* One path: the exponents per unit time into lambda[dim], impacts and sticking counts. */
static gp_status one_path(const gp_model *m, double D, const gp_noisy_lyap_opts *o, double t0,
                          const double *start, const gp_mc_rng *rng, long k, double *lambda,
                          long *impacts, int *stuck, gp_error *err) {
    const int d = 2, M = o->steps_per_period;
    const double T = gp_model_period(m), h = T / M, sigma = sqrt(D * h);
    gp_var_state s;
    gp_var_state_init(&s, start, d);
    double sum[GP_LYAP_MAX_DIM] = {0}, z[4] = {0};
    *impacts = 0;
    *stuck = 0;
    const long total = o->transient + o->periods;
    uint64_t j = 0; /* step index from t0 */
    for (long i = 0; i < total; i++) {
        const int averaging = i >= o->transient;
        for (int q = 0; q < M; q++, j++) {
            const double ta = t0 + (double)i * T + (double)q * h;
            const double tb = q + 1 == M ? t0 + (double)(i + 1) * T : ta + h;
            gp_var_record rec;
            gp_status st = gp_var_flow(m, &o->flow, ta, tb, &s, &rec, err);
            if (st != GP_OK)
                return gp_error_prefix(err, "noisy Lyapunov exponents, path %ld, period %ld", k, i);
            if (j % 4 == 0)
                gp_mc_normal4(rng, (uint32_t)(j / 4), GP_MC_STREAM_STEP, (uint64_t)k, z);
            if (D > 0)
                kick(&s, sigma * z[j % 4]);
            double logr[GP_LYAP_MAX_DIM];
            gp_lyap_qr_step(&s, logr);
            if (averaging) {
                *impacts += rec.impacts;
                *stuck |= rec.sticks > 0;
                for (int e = 0; e < d; e++)
                    sum[e] += logr[e];
            }
        }
    }
    for (int e = 0; e < d; e++)
        lambda[e] = sum[e] / ((double)o->periods * T);
    return GP_OK;
}

gp_status gp_lyapunov_noisy(const gp_model *m, double D, const gp_noisy_lyap_opts *o, double t0,
                            const double *start, gp_noisy_lyap_result *r, gp_error *err) {
    memset(r, 0, sizeof *r);
    if (!m || !o || !start || !(D >= 0) || !isfinite(D) || o->samples < 2 || o->periods < 1 ||
        o->transient < 0 || o->steps_per_period < 1 || (o->transient + o->periods) >
        (long)(4294967295.0 / o->steps_per_period))
        return gp_error_set(err, GP_ERR_INVALID,
                            "noisy Lyapunov exponents: need a model, a start, D >= 0, samples >= "
                            "2, periods >= 1, transient >= 0, steps_per_period >= 1 (and fewer "
                            "than 2^32 steps)");
    gp_status st = gp_model_validate(m, err);
    if (st != GP_OK)
        return st;
    const int d = 2;
    const long N = o->samples;
    r->dim = d;
    r->samples = N;
    r->time = (double)o->periods * gp_model_period(m);
    r->per_sample = malloc((size_t)N * d * sizeof *r->per_sample);
    long *impacts = calloc((size_t)N, sizeof *impacts);
    int *stuck = calloc((size_t)N, sizeof *stuck);
    gp_status *status = calloc((size_t)N, sizeof *status);
    gp_error *errors = calloc((size_t)N, sizeof *errors);
    if (!r->per_sample || !impacts || !stuck || !status || !errors) {
        free(impacts), free(stuck), free(status), free(errors);
        gp_noisy_lyap_result_free(r);
        return gp_error_set(err, GP_ERR_NOMEM, "noisy Lyapunov exponents: out of memory");
    }
    gp_mc_rng rng;
    gp_mc_rng_init(&rng, o->seed);
    const int nt = o->threads > 0 ? o->threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 1) num_threads(nt)
    for (long k = 0; k < N; k++) {
        gp_error_clear(&errors[k]);
        status[k] = one_path(m, D, o, t0, start, &rng, k, r->per_sample + k * d, &impacts[k],
                             &stuck[k], &errors[k]);
    }
    st = GP_OK;
    for (long k = 0; k < N && st == GP_OK; k++)
        if (status[k] != GP_OK) {
            st = status[k];
            if (err)
                *err = errors[k];
        }
    if (st == GP_OK) {
        for (long k = 0; k < N; k++) {
            r->impacts += impacts[k];
            r->stuck_paths += stuck[k];
        }
        for (int e = 0; e < d; e++) {
            double mean = 0, var = 0;
            for (long k = 0; k < N; k++)
                mean += r->per_sample[k * d + e];
            mean /= (double)N;
            for (long k = 0; k < N; k++) {
                const double dev = r->per_sample[k * d + e] - mean;
                var += dev * dev;
            }
            r->mean[e] = mean;
            r->se[e] = isfinite(mean) ? sqrt(var / (double)(N - 1) / (double)N) : NAN;
        }
    } else {
        gp_noisy_lyap_result_free(r);
    }
    free(impacts), free(stuck), free(status), free(errors);
    return st;
}
