/* Result frames of the spline scheme (spline.h): every quantity is an exact integral of
 * the tensor-product spline s(x, v) = sum c[av][ax] B_ax(x) B_av(v) over the box, so it
 * factors into 1-D integrals of the basis (bspline.c, Gauss–Legendre per knot interval):
 * mass, moments and region masses from int x^p B_ax dx and int v^q B_av dv, the display
 * density from the integrals over each bin divided by the bin area, the marginals from
 * the integrals over a bin times the integral over the whole other axis. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pi/spline/spline_impl.h"

/* bins[i * m + a] = (1 / width) int over bin i of B_a, for n bins of [lo, hi]. */
static void bin_averages(const gp_bspline *b, int n, double lo, double hi, double *bins) {
    int m = b->m;
    double h = (hi - lo) / n;
    memset(bins, 0, (size_t)n * (size_t)m * sizeof *bins);
    for (int i = 0; i < n; i++) {
        double *row = bins + (long)i * m;
        gp_bspline_integrals(b, lo + i * h, lo + (i + 1) * h, 0, row);
        for (int a = 0; a < m; a++)
            row[a] /= h;
    }
}

/* joint[iv][ix] = sum_av bv[iv][av] tx[av][ix], tx[av][ix] = sum_ax c[av][ax] bx[ix][ax]. */
static void joint_density(const gp_spline *s, const double *c, const gp_display *d,
                          const double *bx, const double *bv, double *tx, double *joint) {
    int mx = s->mx, mv = s->mv;
    for (int av = 0; av < mv; av++) {
        const double *row = c + (long)av * mx;
        for (int ix = 0; ix < d->nx; ix++) {
            const double *b = bx + (long)ix * mx;
            double sum = 0.0;
            for (int ax = 0; ax < mx; ax++)
                if (b[ax] != 0.0)
                    sum += b[ax] * row[ax];
            tx[(long)av * d->nx + ix] = sum;
        }
    }
    for (int iv = 0; iv < d->nv; iv++) {
        const double *b = bv + (long)iv * mv;
        double *out = joint + (long)iv * d->nx;
        for (int ix = 0; ix < d->nx; ix++)
            out[ix] = 0.0;
        for (int av = 0; av < mv; av++)
            if (b[av] != 0.0)
                for (int ix = 0; ix < d->nx; ix++)
                    out[ix] += b[av] * tx[(long)av * d->nx + ix];
    }
}

gp_status gp_spline_display(const gp_spline *s, const double *p, const gp_display *d,
                            double *joint, gp_error *err) {
    double *work = malloc((size_t)gp_spline_work_size(s) * sizeof *work);
    double *bx = malloc((size_t)d->nx * s->mx * sizeof *bx);
    double *bv = malloc((size_t)d->nv * s->mv * sizeof *bv);
    double *tx = malloc((size_t)s->mv * d->nx * sizeof *tx);
    gp_status st = GP_OK;
    if (!work || !bx || !bv || !tx)
        st = gp_error_set(err, GP_ERR_NOMEM, "spline display: out of memory");
    else {
        const double *c = gp_spline_coefficients(s, p, work);
        bin_averages(&s->bx, d->nx, d->x_lo, d->x_hi, bx);
        bin_averages(&s->bv, d->nv, d->v_lo, d->v_hi, bv);
        joint_density(s, c, d, bx, bv, tx, joint);
    }
    free(work);
    free(bx);
    free(bv);
    free(tx);
    return st;
}

gp_status gp_spline_fill_frame(const gp_spline *s, const double *p, double t,
                               const gp_display *d, gp_frame *f, gp_error *err) {
    int mx = s->mx, mv = s->mv;
    size_t nw = (size_t)gp_spline_work_size(s);
    size_t n_int = 9 * (size_t)(mx > mv ? mx : mv);
    double *work = malloc(nw * sizeof *work);
    double *in = calloc(n_int, sizeof *in);
    double *bx = malloc((size_t)d->nx * mx * sizeof *bx);
    double *bv = malloc((size_t)d->nv * mv * sizeof *bv);
    double *tx = malloc((size_t)mv * d->nx * sizeof *tx); /* tx[av * nx + ix] */
    double *rowsum = calloc(6 * (size_t)mv, sizeof *rowsum);
    gp_status st = GP_OK;
    if (!work || !in || !bx || !bv || !tx || !rowsum) {
        st = gp_error_set(err, GP_ERR_NOMEM, "spline frame: out of memory");
        goto done;
    }
    const double *c = gp_spline_coefficients(s, p, work);
    const gp_spline_box *B = &s->box;
    /* 1-D integrals: x^0, x^1, x^2 and the three regions along x; v^0, v^1, v^2 along v */
    double *ix0 = in, *ix1 = in + mx, *ix2 = in + 2 * mx;
    double *reg[3] = {in + 3 * mx, in + 4 * mx, in + 5 * mx};
    double *iv0 = in + 6 * mx, *iv1 = iv0 + mv, *iv2 = iv1 + mv;
    gp_bspline_integrals(&s->bx, B->x_lo, B->x_hi, 0, ix0);
    gp_bspline_integrals(&s->bx, B->x_lo, B->x_hi, 1, ix1);
    gp_bspline_integrals(&s->bx, B->x_lo, B->x_hi, 2, ix2);
    const double back = -gp_model_coast(&s->model); /* back-side contact (MODELS.md §8.4) */
    gp_bspline_integrals(&s->bx, -INFINITY, back, 0, reg[GP_REGION_BACK]);
    gp_bspline_integrals(&s->bx, back, 1.0, 0, reg[GP_REGION_SEPARATED]);
    gp_bspline_integrals(&s->bx, 1.0, INFINITY, 0, reg[GP_REGION_DRIVE]);
    gp_bspline_integrals(&s->bv, B->v_lo, B->v_hi, 0, iv0);
    gp_bspline_integrals(&s->bv, B->v_lo, B->v_hi, 1, iv1);
    gp_bspline_integrals(&s->bv, B->v_lo, B->v_hi, 2, iv2);
    /* rowsum[q][av] = sum_ax c[av][ax] * (ix0, ix1, ix2, reg0, reg1, reg2)[q][ax] */
    const double *xw[6] = {ix0, ix1, ix2, reg[0], reg[1], reg[2]};
    for (int av = 0; av < mv; av++) {
        const double *row = c + (long)av * mx;
        for (int q = 0; q < 6; q++) {
            double sum = 0.0;
            for (int ax = 0; ax < mx; ax++)
                sum += row[ax] * xw[q][ax];
            rowsum[q * mv + av] = sum;
        }
    }
    double m00 = 0, m10 = 0, m20 = 0, m01 = 0, m02 = 0, m11 = 0, r[3] = {0, 0, 0};
    for (int av = 0; av < mv; av++) {
        m00 += iv0[av] * rowsum[0 * mv + av];
        m10 += iv0[av] * rowsum[1 * mv + av];
        m20 += iv0[av] * rowsum[2 * mv + av];
        m01 += iv1[av] * rowsum[0 * mv + av];
        m02 += iv2[av] * rowsum[0 * mv + av];
        m11 += iv1[av] * rowsum[1 * mv + av];
        for (int q = 0; q < 3; q++)
            r[q] += iv0[av] * rowsum[(3 + q) * mv + av];
    }
    f->t = t;
    f->mass = m00;
    for (int q = 0; q < 3; q++)
        f->region[q] = r[q];
    if (m00 > 0.0) {
        double ex = m10 / m00, ev = m01 / m00;
        f->mean[0] = ex;
        f->mean[1] = ev;
        f->cov[0] = m20 / m00 - ex * ex;
        f->cov[1] = m11 / m00 - ex * ev;
        f->cov[2] = m02 / m00 - ev * ev;
    } else {
        f->mean[0] = f->mean[1] = NAN;
        f->cov[0] = f->cov[1] = f->cov[2] = NAN;
    }
    bin_averages(&s->bx, d->nx, d->x_lo, d->x_hi, bx);
    bin_averages(&s->bv, d->nv, d->v_lo, d->v_hi, bv);
    joint_density(s, c, d, bx, bv, tx, f->joint);
    for (int ix = 0; ix < d->nx; ix++) {
        double sum = 0.0;
        for (int av = 0; av < mv; av++)
            sum += iv0[av] * tx[(long)av * d->nx + ix];
        f->marginal_x[ix] = sum;
    }
    for (int iv = 0; iv < d->nv; iv++) {
        const double *b = bv + (long)iv * mv;
        double sum = 0.0;
        for (int av = 0; av < mv; av++)
            sum += b[av] * rowsum[0 * mv + av];
        f->marginal_v[iv] = sum;
    }
    if (f->native)
        memcpy(f->native, p, (size_t)s->n * sizeof *p);
done:
    free(work);
    free(in);
    free(bx);
    free(bv);
    free(tx);
    free(rowsum);
    return st;
}
