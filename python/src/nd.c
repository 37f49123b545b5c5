/* gearpi._gearpi.pi for a d-dimensional case (gp_case_is_nd; docs/MODELS.md §8): the calls
 * of `gearpi pi` on the d-dimensional engine (the case's problem, --steady's solve and its
 * default times, gp_nd_run), the GIL released during the solve and the run. The result
 * comes back as a dict of numpy arrays (copies): the moments, every 1-D and 2-D marginal,
 * the reliability per mesh and the steady-state solve's figures (python/gearpi/_result.py
 * wraps it as NdResult). */
#include "ext.h"

#include <math.h>
#include <string.h>

#include "gearpi/nd_run.h"
#include "gearpi/nd_steady.h"

/* the solve's memory budget: the program's when it knows no memory limit (1 GiB) */
#define STEADY_BUDGET (1024.0 * 1024.0 * 1024.0)

/* [frames][m] of the frames' arrays at offset off (member: which array), or NULL on
 * allocation failure */
static PyObject *per_frame(const gp_nd_result *r, size_t member, long off, int nd,
                           const npy_intp *inner) {
    npy_intp dims[4] = {r->n_frames, 0, 0, 0};
    long m = 1;
    for (int i = 0; i < nd; i++) {
        dims[1 + i] = inner[i];
        m *= (long)inner[i];
    }
    PyObject *a = PyArray_SimpleNew(nd + 1, dims, NPY_DOUBLE);
    if (!a)
        return NULL;
    double *out = PyArray_DATA((PyArrayObject *)a);
    for (int k = 0; k < r->n_frames; k++) {
        const double *src = *(double *const *)((const char *)&r->frames[k] + member);
        memcpy(out + (size_t)k * (size_t)m, src + off, (size_t)m * sizeof *out);
    }
    return a;
}

static int put(PyObject *d, const char *key, PyObject *v) {
    if (!v)
        return -1;
    int st = PyDict_SetItemString(d, key, v);
    Py_DECREF(v);
    return st;
}

static PyObject *steady_figures(const gp_nd_result *r) {
    const gp_result_steady *q = &r->steady;
    if (!q->on)
        Py_RETURN_NONE;
    return Py_BuildValue("{s:l,s:d,s:d,s:i,s:O,s:l}", "periods", q->applications, "residual",
                         q->residual, "lambda1", q->lambda1, "depth", q->depth, "fell_back",
                         q->fell_back ? Py_True : Py_False, "stepped_periods",
                         r->steady_stepped_periods);
}

static PyObject *reliability(const gp_nd_result *r) {
    PyObject *all = PyDict_New();
    for (int m = 0; all && m < r->n_meshes; m++) {
        PyObject *mesh = PyDict_New();
        if (!mesh || PyDict_SetItemString(all, r->mesh[m].name, mesh) < 0) {
            Py_XDECREF(mesh);
            Py_DECREF(all);
            return NULL;
        }
        Py_DECREF(mesh); /* all holds it */
        npy_intp nf = r->n_frames;
        /* the table's columns, then the means over the rate window (export's order) */
        for (int c = 0; c < GP_ND_REL_COLUMNS + GP_ND_REL_WINDOW_COLUMNS; c++) {
            PyObject *a = PyArray_SimpleNew(1, &nf, NPY_DOUBLE);
            if (!a) {
                Py_DECREF(all);
                return NULL;
            }
            double *v = PyArray_DATA((PyArrayObject *)a);
            int w = c >= GP_ND_REL_COLUMNS;
            for (int k = 0; k < r->n_frames; k++) {
                double row[GP_ND_REL_COLUMNS], wrow[GP_ND_REL_WINDOW_COLUMNS];
                if (w) {
                    gp_nd_rel_window_columns(&r->frames[k].mesh_rel[m], 0, wrow);
                    v[k] = wrow[c - GP_ND_REL_COLUMNS];
                } else {
                    gp_nd_rel_columns(&r->frames[k].mesh_rel[m], 0, row);
                    v[k] = row[c];
                }
            }
            const char *name = w ? gp_nd_rel_window_column_name(c - GP_ND_REL_COLUMNS)
                                 : gp_nd_rel_column_name(c);
            if (put(mesh, name, a) < 0) {
                Py_DECREF(all);
                return NULL;
            }
        }
    }
    return all;
}

static PyObject *result_dict(const gp_nd_result *r, const gp_case *cs) {
    PyObject *d = Py_BuildValue("{s:i,s:s,s:s,s:s,s:d,s:d,s:d,s:s}", "d", r->d, "method",
                                r->method, "scheme", r->scheme, "model", r->model, "period",
                                r->period, "dt", r->dt, "wall_seconds", r->wall_seconds,
                                "case_text", cs->text ? cs->text : "");
    if (!d)
        return NULL;
    int dd = r->d;
    PyObject *coords = PyList_New(dd), *points = PyDict_New();
    for (int a = 0; coords && points && a < dd; a++) {
        PyList_SET_ITEM(coords, a, PyUnicode_FromString(r->coord[a]));
        npy_intp n = r->n[a];
        PyObject *x = PyArray_SimpleNew(1, &n, NPY_DOUBLE);
        if (!x || put(points, r->coord[a], x) < 0)
            goto fail;
        double *xv = PyArray_DATA((PyArrayObject *)x);
        for (long i = 0; i < r->n[a]; i++)
            xv[i] = gp_nd_result_point(r, a, i);
    }
    if (put(d, "coords", coords) < 0 || put(d, "points", points) < 0)
        goto fail;
    npy_intp nf = r->n_frames, dims[2] = {dd, dd};
    PyObject *t = PyArray_SimpleNew(1, &nf, NPY_DOUBLE), *mass = PyArray_SimpleNew(1, &nf,
                                                                                    NPY_DOUBLE);
    if (t && mass)
        for (int k = 0; k < r->n_frames; k++) {
            ((double *)PyArray_DATA((PyArrayObject *)t))[k] = r->frames[k].t;
            ((double *)PyArray_DATA((PyArrayObject *)mass))[k] = r->frames[k].mass;
        }
    if (put(d, "times", t) < 0 || put(d, "mass", mass) < 0 ||
        put(d, "mean", per_frame(r, offsetof(gp_nd_frame, mean), 0, 1, dims)) < 0 ||
        put(d, "cov", per_frame(r, offsetof(gp_nd_frame, cov), 0, 2, dims)) < 0)
        goto fail;
    PyObject *m1 = PyDict_New(), *m2 = PyDict_New();
    if (put(d, "marginal1", m1) < 0 || put(d, "marginal2", m2) < 0)
        goto fail;
    for (int a = 0; a < dd; a++) {
        npy_intp in[1] = {r->n[a]};
        if (put(m1, r->coord[a], per_frame(r, offsetof(gp_nd_frame, marginal1),
                                           r->m1_offset[a], 1, in)) < 0)
            goto fail;
        for (int b = a + 1; b < dd; b++) {
            char name[40];
            snprintf(name, sizeof name, "%s,%s", r->coord[a], r->coord[b]);
            npy_intp in2[2] = {r->n[b], r->n[a]}; /* p[ib, ia]: a fastest */
            if (put(m2, name, per_frame(r, offsetof(gp_nd_frame, marginal2),
                                        r->m2_offset[gp_nd_pair_index(dd, a, b)], 2, in2)) < 0)
                goto fail;
        }
    }
    if (put(d, "reliability", reliability(r)) < 0 || put(d, "steady", steady_figures(r)) < 0)
        goto fail;
    return d;
fail:
    Py_DECREF(d);
    return NULL;
}

PyObject *gp_py_pi_nd(gp_case *cs, int threads, int steady, int times_given,
                      gp_py_control *ctl) {
    gp_error err;
    gp_error_clear(&err);
    gp_nd_problem pb;
    if (gp_case_nd_pi_setup(cs, &pb, &err) != GP_OK)
        return gp_py_raise(&err);
    pb.threads = threads;
    const double period = gp_model_period(&cs->model);
    double times[GP_STEADY_START_PHASES];
    gp_steady_opts so;
    gp_case_steady_opts(cs, &so);
    if (steady && !times_given) { /* one period with outputs at 0, T/4, T/2, 3T/4, T */
        long m = llround(period / pb.h);
        for (int i = 0; i < GP_STEADY_START_PHASES; i++)
            times[i] = pb.t0 +
                       (double)llround((double)i * m / (GP_STEADY_START_PHASES - 1)) * pb.h;
        pb.times = times;
        pb.n_times = GP_STEADY_START_PHASES;
    }
    gp_nd_steady_info si;
    memset(&si, 0, sizeof si);
    double *p = NULL;
    gp_status st = GP_OK;
    gp_nd_result r;
    memset(&r, 0, sizeof r);
    gp_py_control_release(ctl);
    if (steady) {
        so.progress = (gp_progress){gp_py_control_progress, ctl};
        ctl->stage = "steady";
        int depth = gp_nd_steady_depth(pb.grid.size, so.anderson_depth, STEADY_BUDGET, NULL);
        p = gp_nd_alloc(&pb.grid, &err);
        st = p ? gp_nd_gaussian(&pb.grid, pb.mean0, pb.cov0, p, pb.threads, &err) : GP_ERR_NOMEM;
        if (st == GP_OK)
            st = gp_nd_steady(&pb, period, &so, depth, p, &si, &err);
        ctl->stage = "pi";
        pb.start_density = p;
    }
    gp_run_control rc;
    memset(&rc, 0, sizeof rc);
    rc.progress = (gp_progress){gp_py_control_progress, ctl};
    rc.interrupt = &ctl->stop;
    if (st == GP_OK)
        st = gp_nd_run(&pb, &rc, &r, &err);
    gp_py_control_acquire(ctl);
    gp_nd_free(p);
    if (st != GP_OK) {
        gp_nd_result_free(&r);
        if (gp_py_control_raise(ctl))
            return NULL;
        return gp_py_raise(&err);
    }
    if (ctl->exc_type) { /* raised at the last report: it still counts */
        gp_nd_result_free(&r);
        gp_py_control_raise(ctl);
        return NULL;
    }
    if (steady) {
        gp_result_steady *q = &r.steady;
        q->on = 1;
        q->lambda1 = si.mass_ratio;
        q->residual = si.residual;
        q->applications = si.applications;
        q->fell_back = si.fell_back;
        q->depth = si.depth;
        r.steady_stepped_periods = si.stepped_periods;
    }
    snprintf(r.model, sizeof r.model, "%s", gp_model_type_name(cs->model.type));
    r.period = period;
    PyObject *out = result_dict(&r, cs);
    gp_nd_result_free(&r);
    return out;
}
