/* Reliability per mesh of a d-dimensional result (gearpi/nd_reliability.h): the quintic
 * B-spline interpolant of the (x_i, v_i) marginal and of the x_i marginal (the engine's
 * prefilter recursion, GP_ND_PAD zero coefficients beyond each end, zero data outside the
 * box), Rice's formula by the 2-D code (gp_reliability_rice) on it, the regions and the
 * force moments by 4-point Gauss-Legendre on two panels per cell, split at the kinks. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/cell_average.h"
#include "gearpi/model.h"
#include "gearpi/nd_reliability.h"
#include "gearpi/quadrature.h"
#include "gearpi/reliability.h"
#include "nd/pass_impl.h"

#define PAD GP_ND_PAD

/* Quintic interpolation coefficients of n values (stride s in data) into c[PAD + j]
 * (np = n + 2 PAD values, stride cs): the engine's recursion on one line. */
static void line_coeffs(const double *data, long n, long s, double *c, long cs) {
    gp_quintic_coeffs(data, n, s, PAD, c, cs);
}

/* The weights of the coefficients k0 .. k0 + 5 (indices into c, PAD included) at u nodes
 * from the first; 0 if u is beyond the coefficients kept. */
static int weights_at(double u, long n, long *k0, double w[6]) {
    double fl = floor(u);
    if (!(fl > -(double)PAD) || !(fl < (double)(n + PAD)))
        return 0;
    gp_nd_weights5(u - fl, w);
    *k0 = (long)fl - 2 + PAD;
    return 1;
}

typedef struct {
    const double *c; /* (nx + 2 PAD) x (nv + 2 PAD), x fastest */
    long nx, nv;
    double xlo, hx, vlo, hv;
} interp2;

static double eval2(const void *ctx, double x, double v) {
    const interp2 *q = ctx;
    double wx[6], wv[6];
    long kx, kv, npx = q->nx + 2 * PAD, npv = q->nv + 2 * PAD;
    if (!weights_at((x - q->xlo) / q->hx, q->nx, &kx, wx) ||
        !weights_at((v - q->vlo) / q->hv, q->nv, &kv, wv))
        return 0.0;
    double s = 0.0;
    for (int b = 0; b < 6; b++) {
        long j = kv + b;
        if (j < 0 || j >= npv)
            continue;
        double row = 0.0;
        for (int a = 0; a < 6; a++) {
            long i = kx + a;
            if (i >= 0 && i < npx)
                row += wx[a] * q->c[i + npx * j];
        }
        s += wv[b] * row;
    }
    return s;
}

/* The 1-D interpolant at x (c: n + 2 PAD coefficients). */
static double eval1(const double *c, long n, double lo, double h, double x) {
    double w[6];
    long k;
    if (!weights_at((x - lo) / h, n, &k, w))
        return 0.0;
    double s = 0.0;
    for (int a = 0; a < 6; a++)
        if (k + a >= 0 && k + a < n + 2 * PAD)
            s += w[a] * c[k + a];
    return s;
}

/* int_a^b F(x)^k P(x) dx for k = 0, 1, 2 (F NULL: k = 0 only): two 4-point panels per cell,
 * cells of the grid cut at a and b. */
static void integrals(const double *c, long n, double lo, double h, double a, double b,
                      const gp_nd_mesh *m, double t, const double gx[4], const double gw[4],
                      double out[3]) {
    out[0] = out[1] = out[2] = 0.0;
    if (!(b > a))
        return;
    long j0 = (long)floor((a - lo) / h), j1 = (long)ceil((b - lo) / h);
    for (long j = j0; j < j1; j++) {
        double ca = fmax(a, lo + (double)j * h), cb = fmin(b, lo + (double)(j + 1) * h);
        for (int half = 0; half < 2 && cb > ca; half++) {
            double pa = ca + 0.5 * half * (cb - ca), pb = pa + 0.5 * (cb - ca);
            for (int g = 0; g < 4; g++) {
                double x = 0.5 * (pa + pb) + 0.5 * (pb - pa) * gx[g];
                double wp = 0.5 * (pb - pa) * gw[g] * eval1(c, n, lo, h, x);
                out[0] += wp;
                if (m && m->force) {
                    double F = m->force(m->force_ctx, m->which, t, x);
                    out[1] += wp * F;
                    out[2] += wp * F * F;
                }
            }
        }
    }
}

/* Rice's formula (gp_reliability_rice) for mesh m on the quintic interpolant of the pair's
 * marginal m2 (n[x] n[v] values, strides sx along x and sv along v) into *rel and the speed
 * densities (rel's regions untouched). */
static gp_status rice_pair(const gp_nd_result *r, const double *m2, long sx, long sv,
                           const gp_nd_mesh *m, gp_reliability *rel, double *back_speed,
                           double *recontact_speed, gp_error *err) {
    int ax = m->x_axis, av = m->v_axis;
    long nx = r->n[ax], nv = r->n[av], npx = nx + 2 * PAD, npv = nv + 2 * PAD;
    double hx = (r->hi[ax] - r->lo[ax]) / (double)(nx - 1);
    double hv = (r->hi[av] - r->lo[av]) / (double)(nv - 1);
    double *c2 = malloc(sizeof(double) * (size_t)(npx * npv));
    double *tmp = malloc(sizeof(double) * (size_t)(npx * nv));
    if (!c2 || !tmp) {
        free(c2);
        free(tmp);
        return gp_error_set(err, GP_ERR_NOMEM, "nd reliability: out of memory");
    }
    for (long j = 0; j < nv; j++) /* along x for every v node: tmp[i + npx j] */
        line_coeffs(m2 + j * sv, nx, sx, tmp + npx * j, 1);
    for (long i = 0; i < npx; i++) /* then along v */
        line_coeffs(tmp + i, nv, npx, c2 + i, npx);
    free(tmp);
    interp2 q = {c2, nx, nv, r->lo[ax], hx, r->lo[av], hv};
    gp_model pm; /* the 2-D code's model: a backlash with this mesh's coast side */
    memset(&pm, 0, sizeof pm);
    pm.type = GP_MODEL_PIECEWISE;
    pm.gap_coast = m->coast;
    int nq = 8 * (int)(nv - 1);
    gp_reliability out;
    gp_status st = gp_reliability_rice(eval2, &q, &pm, r->lo[av], r->hi[av], nq < 64 ? 64 : nq,
                                       &out, back_speed, recontact_speed, err);
    if (st == GP_OK) {
        rel->rate_separation = out.rate_separation;
        rel->rate_recontact = out.rate_recontact;
        rel->rate_back_impact = out.rate_back_impact;
        rel->mean_back_speed = out.mean_back_speed;
        rel->rate_wall[0] = out.rate_wall[0];
        rel->rate_wall[1] = out.rate_wall[1];
        rel->mean_wall_speed[0] = out.mean_wall_speed[0];
        rel->mean_wall_speed[1] = out.mean_wall_speed[1];
    }
    free(c2);
    return st;
}

static gp_status check_mesh(const gp_nd_result *r, const gp_nd_mesh *m, gp_error *err) {
    int d = r->d, ax = m->x_axis, av = m->v_axis;
    if (ax < 0 || ax >= d || av < 0 || av >= d || ax == av || !(m->coast > 0))
        return gp_error_set(err, GP_ERR_INVALID, "nd reliability: mesh %s: axes %d, %d of %d, "
                            "coast %g", m->name, ax, av, d, m->coast);
    return GP_OK;
}

gp_status gp_nd_mesh_reliability(const gp_nd_result *r, const gp_nd_frame *f,
                                 const gp_nd_mesh *m, gp_nd_mesh_rel *out, gp_error *err) {
    memset(out, 0, sizeof *out);
    int d = r->d, ax = m->x_axis, av = m->v_axis;
    gp_status st = check_mesh(r, m, err);
    if (st != GP_OK)
        return st;
    if (!f->marginal1 || !f->marginal2)
        return gp_error_set(err, GP_ERR_INVALID, "nd reliability: mesh %s: the frame has no "
                            "marginals", m->name);
    long nx = r->n[ax], nv = r->n[av], npx = nx + 2 * PAD;
    double hx = (r->hi[ax] - r->lo[ax]) / (double)(nx - 1);
    const double *m2 = f->marginal2 + r->m2_offset[gp_nd_pair_index(d, ax, av)];
    long sx = ax < av ? 1 : nv, sv = ax < av ? nx : 1; /* the pair's layout: a fastest */
    st = rice_pair(r, m2, sx, sv, m, &out->rel, out->back_speed, out->recontact_speed, err);
    double *c1 = malloc(sizeof(double) * (size_t)npx);
    if (st == GP_OK && !c1)
        st = gp_error_set(err, GP_ERR_NOMEM, "nd reliability: out of memory");
    if (st == GP_OK)
        line_coeffs(f->marginal1 + r->m1_offset[ax], nx, 1, c1, 1);
    double gx[4], gw[4];
    if (st == GP_OK)
        st = gp_gauss_legendre(4, gx, gw, err);
    if (st == GP_OK) {
        double lo = r->lo[ax] - (PAD + 3) * hx, hi = r->hi[ax] + (PAD + 3) * hx;
        double cuts[4] = {lo, -m->coast, 1.0, hi}, sum[3] = {0, 0, 0};
        for (int k = 0; k < 3; k++) {
            double part[3];
            integrals(c1, nx, r->lo[ax], hx, fmax(lo, cuts[k]), fmin(hi, cuts[k + 1]), m, f->t,
                      gx, gw, part);
            out->rel.region[k] = part[0]; /* GP_REGION_BACK, _SEPARATED, _DRIVE */
            for (int i = 0; i < 3; i++)
                sum[i] += part[i];
        }
        if (m->force && sum[0] > 0.0) {
            out->force_mean = sum[1] / sum[0];
            out->force_rms = sqrt(fmax(sum[2], 0.0) / sum[0]);
        }
    }
    free(c1);
    /* the window's rates: the instant's until a window gives its own (nd_run.c) */
    out->win = out->rel;
    for (int k = 0; k < GP_N_REGIONS; k++)
        out->win.region[k] = 0.0;
    return st;
}

gp_status gp_nd_result_reliability(gp_nd_result *r, gp_error *err) {
    for (int k = 0; k < r->n_frames; k++)
        for (int i = 0; i < r->n_meshes; i++) {
            if (!r->frames[k].mesh_rel)
                return gp_error_set(err, GP_ERR_INVALID, "nd reliability: frame %d has no "
                                    "mesh entries", k);
            gp_status st = gp_nd_mesh_reliability(r, &r->frames[k], &r->mesh[i],
                                                  &r->frames[k].mesh_rel[i], err);
            if (st != GP_OK)
                return st;
        }
    return GP_OK;
}

/* ---- the mean rates over a window (nd_reliability.h) ---- */

gp_status gp_nd_rate_window_init(gp_nd_rate_window *w, const gp_nd_result *r, gp_error *err) {
    memset(w, 0, sizeof *w);
    if (r->n_meshes < 1 || r->n_meshes > GP_ND_MAX_MESHES)
        return gp_error_set(err, GP_ERR_INVALID, "nd rate window: %d meshes", r->n_meshes);
    long most = 0;
    for (int i = 0; i < r->n_meshes; i++) {
        gp_status st = check_mesh(r, &r->mesh[i], err);
        if (st != GP_OK)
            return st;
        long n = (long)r->n[r->mesh[i].x_axis] * r->n[r->mesh[i].v_axis];
        w->offset[i + 1] = w->offset[i] + n;
        most = n > most ? n : most;
    }
    w->n_meshes = r->n_meshes;
    memcpy(w->mesh, r->mesh, sizeof w->mesh);
    w->sum = calloc((size_t)w->offset[w->n_meshes], sizeof *w->sum);
    w->work = malloc((size_t)most * sizeof *w->work);
    if (!w->sum || !w->work) {
        gp_nd_rate_window_free(w);
        return gp_error_set(err, GP_ERR_NOMEM, "nd rate window: out of memory");
    }
    return GP_OK;
}

void gp_nd_rate_window_free(gp_nd_rate_window *w) {
    if (!w)
        return;
    free(w->sum);
    free(w->work);
    memset(w, 0, sizeof *w);
}

void gp_nd_rate_window_reset(gp_nd_rate_window *w) {
    if (w->sum)
        memset(w->sum, 0, (size_t)w->offset[w->n_meshes] * sizeof *w->sum);
    w->weight = 0.0;
    w->added = 0;
}

gp_status gp_nd_rate_window_add(gp_nd_rate_window *w, const gp_nd_grid *g, const double *p,
                                double weight, int threads, gp_error *err) {
    for (int i = 0; i < w->n_meshes; i++) {
        int ax = w->mesh[i].x_axis, av = w->mesh[i].v_axis;
        if (ax >= g->d || av >= g->d ||
            (long)g->n[ax] * g->n[av] != w->offset[i + 1] - w->offset[i])
            return gp_error_set(err, GP_ERR_INVALID, "nd rate window: the grid is not the "
                                "result's");
        gp_status st = gp_nd_marginal2(g, p, ax, av, w->work, threads, err);
        if (st != GP_OK)
            return st;
        double *s = w->sum + w->offset[i];
        for (long j = 0, n = w->offset[i + 1] - w->offset[i]; j < n; j++)
            s[j] = fma(weight, w->work[j], s[j]);
    }
    w->weight += weight;
    w->added++;
    return GP_OK;
}

gp_status gp_nd_rate_window_rates(const gp_nd_rate_window *w, const gp_nd_result *r,
                                  gp_nd_frame *f, gp_error *err) {
    if (w->added < 1 || w->n_meshes != r->n_meshes || !f->mesh_rel)
        return gp_error_set(err, GP_ERR_INVALID, "nd rate window: %ld densities added, %d "
                            "meshes against the result's %d", w->added, w->n_meshes,
                            r->n_meshes);
    double speed[2][GP_IMPACT_BINS];
    for (int i = 0; i < w->n_meshes; i++) {
        const gp_nd_mesh *m = &w->mesh[i];
        if (m->x_axis != r->mesh[i].x_axis || m->v_axis != r->mesh[i].v_axis)
            return gp_error_set(err, GP_ERR_INVALID, "nd rate window: mesh %d is not the "
                                "result's", i + 1);
        gp_reliability *o = &f->mesh_rel[i].win;
        memset(o, 0, sizeof *o);
        memset(&f->mesh_rel[i].win_se, 0, sizeof f->mesh_rel[i].win_se);
        gp_status st = rice_pair(r, w->sum + w->offset[i], 1, r->n[m->x_axis], m, o, speed[0],
                                 speed[1], err);
        if (st != GP_OK)
            return st;
    }
    return GP_OK;
}

double gp_nd_trapezoid_weight(long k, long n) {
    if (n <= 0)
        return 1.0;
    return (k == 0 || k == n) ? 0.5 / (double)n : 1.0 / (double)n;
}
