/* gearpi._gearpi.Result: a gp_result owned by a Python object (ext.h). Its arrays are
 * numpy views of the result's buffers (read-only, the Result their base): no copies. */
#include "ext.h"

#include <string.h>

#include "gearpi/compare.h"
#include "gearpi/h5.h"

PyObject *gp_py_result_new(gp_result *r) {
    gp_py_result *o = PyObject_New(gp_py_result, &gp_py_result_type);
    if (!o) {
        gp_result_free(r);
        return NULL;
    }
    o->r = *r;
    memset(r, 0, sizeof *r);
    return (PyObject *)o;
}

static void result_dealloc(gp_py_result *o) {
    gp_result_free(&o->r);
    PyObject_Free(o);
}

static PyObject *reliability_dict(const gp_reliability *q) {
    return Py_BuildValue("{s:(ddd),s:d,s:d,s:d,s:d,s:(dd),s:(dd)}", "region",
                         q->region[GP_REGION_BACK], q->region[GP_REGION_SEPARATED],
                         q->region[GP_REGION_DRIVE], "rate_separation", q->rate_separation,
                         "rate_recontact", q->rate_recontact, "rate_back_impact",
                         q->rate_back_impact, "mean_back_speed", q->mean_back_speed,
                         "rate_wall", q->rate_wall[0], q->rate_wall[1], "mean_wall_speed",
                         q->mean_wall_speed[0], q->mean_wall_speed[1]);
}

static PyObject *steady_dict(const gp_result_steady *s) {
    if (!s->on)
        Py_RETURN_NONE;
    return Py_BuildValue("{s:d,s:d,s:d,s:d,s:d,s:l,s:O,s:O,s:O,s:d,s:d,s:d,s:d,s:i}", "lambda1",
                         s->lambda1, "lambda2_re", s->lambda2_re, "lambda2_im", s->lambda2_im,
                         "gap", s->gap, "residual", s->residual, "applications",
                         s->applications, "period2", s->period2 ? Py_True : Py_False,
                         "fell_back", s->fell_back ? Py_True : Py_False, "absorbing",
                         s->absorbing ? Py_True : Py_False, "survival_ratio", s->survival_ratio,
                         "escape_rate", s->escape_rate, "mean_first_passage",
                         s->mean_first_passage, "mean_periods", s->mean_periods, "depth",
                         s->depth);
}

static PyObject *result_info(gp_py_result *o, PyObject *noargs) {
    (void)noargs;
    const gp_result *r = &o->r;
    const gp_display *d = &r->display;
    PyObject *info = Py_BuildValue(
        "{s:s,s:s,s:s,s:d,s:d,s:d,s:d,s:(iidddd),s:i,s:i,s:i,s:i,s:d,s:l,s:K,s:d,s:s,s:s,s:z,"
        "s:O,s:d}",
        "method", r->method, "scheme", r->scheme, "noise_given", r->noise_given,
        "noise_given_value", r->noise_given_value, "D", r->D, "period", r->period, "dt", r->dt,
        "display", d->nx, d->nv, d->x_lo, d->x_hi, d->v_lo, d->v_hi, "n_native", r->n_native,
        "n_frames", r->n_frames, "normalized", r->normalized, "renormalized", r->renormalized,
        "truncation_loss", r->truncation_loss, "samples", r->samples, "seed", r->seed,
        "wall_seconds", r->wall_seconds, "case_text", r->case_text ? r->case_text : "",
        "version", r->version, "warnings", r->warnings, "has_reliability",
        r->has_reliability ? Py_True : Py_False, "rate_window", r->rate_window);
    if (!info)
        return NULL;
    PyObject *v;
#define PUT(key, expr)                                                                      \
    do {                                                                                    \
        v = (expr);                                                                         \
        if (!v || PyDict_SetItemString(info, key, v) < 0) {                                 \
            Py_XDECREF(v);                                                                  \
            Py_DECREF(info);                                                                \
            return NULL;                                                                    \
        }                                                                                   \
        Py_DECREF(v);                                                                       \
    } while (0)
    PUT("steady", steady_dict(&r->steady));
    if (r->has_period_reliability) {
        PUT("period_window", Py_BuildValue("(dd)", r->period_t0, r->period_t1));
        PUT("period_reliability", reliability_dict(&r->period_reliability));
        PUT("period_reliability_se", reliability_dict(&r->period_reliability_se));
    }
    if (r->absorb.active)
        PUT("absorb", Py_BuildValue("(sd)", r->absorb.below ? "<" : ">", r->absorb.level));
#undef PUT
    return info;
}

static PyObject *result_frame(gp_py_result *o, PyObject *args) {
    int i;
    if (!PyArg_ParseTuple(args, "i", &i))
        return NULL;
    const gp_result *r = &o->r;
    if (i < 0 || i >= r->n_frames) {
        PyErr_Format(PyExc_IndexError, "frame %d of %d", i, r->n_frames);
        return NULL;
    }
    gp_frame *f = &r->frames[i];
    PyObject *self = (PyObject *)o;
    npy_intp joint[2] = {r->display.nv, r->display.nx}, nx = r->display.nx,
             nv = r->display.nv, nn = r->n_native, ni = GP_IMPACT_BINS;
    int se = f->joint_se != NULL;
    return Py_BuildValue(
        "{s:d,s:d,s:(dd),s:(ddd),s:(ddd),s:d,s:(dd),s:(ddd),s:(ddd),s:N,s:N,s:N,s:N,s:N,s:N,s:N,"
        "s:N,s:N,s:N,s:N}",
        "t", f->t, "mass", f->mass, "mean", f->mean[0], f->mean[1], "cov", f->cov[0], f->cov[1],
        f->cov[2], "region", f->region[0], f->region[1], f->region[2], "mass_se", f->mass_se,
        "mean_se", f->mean_se[0], f->mean_se[1], "cov_se", f->cov_se[0], f->cov_se[1],
        f->cov_se[2], "region_se", f->region_se[0], f->region_se[1], f->region_se[2], "joint",
        gp_py_view(self, f->joint, 2, joint), "marginal_x", gp_py_view(self, f->marginal_x, 1, &nx),
        "marginal_v", gp_py_view(self, f->marginal_v, 1, &nv), "native",
        f->native ? gp_py_view(self, f->native, 1, &nn) : Py_NewRef(Py_None), "joint_se",
        se ? gp_py_view(self, f->joint_se, 2, joint) : Py_NewRef(Py_None), "marginal_x_se",
        se ? gp_py_view(self, f->marginal_x_se, 1, &nx) : Py_NewRef(Py_None), "marginal_v_se",
        se ? gp_py_view(self, f->marginal_v_se, 1, &nv) : Py_NewRef(Py_None), "reliability",
        r->has_reliability ? reliability_dict(&f->reliability) : Py_NewRef(Py_None),
        "reliability_se",
        r->has_reliability ? reliability_dict(&f->reliability_se) : Py_NewRef(Py_None),
        "impact_speed",
        f->impact_speed ? gp_py_view(self, f->impact_speed, 1, &ni) : Py_NewRef(Py_None),
        "impact_speed_hi",
        f->impact_speed_hi ? gp_py_view(self, f->impact_speed_hi, 1, &ni) : Py_NewRef(Py_None));
}

static PyObject *result_times(gp_py_result *o, PyObject *noargs) {
    (void)noargs;
    npy_intp n = o->r.n_frames;
    PyObject *a = PyArray_SimpleNew(1, &n, NPY_DOUBLE);
    if (a)
        for (npy_intp i = 0; i < n; i++)
            ((double *)PyArray_DATA((PyArrayObject *)a))[i] = o->r.frames[i].t;
    return a;
}

static PyObject *result_native(gp_py_result *o, PyObject *noargs) {
    (void)noargs;
    npy_intp n = o->r.n_native;
    PyObject *self = (PyObject *)o;
    return Py_BuildValue("(NNN)", gp_py_view(self, o->r.native_x, 1, &n),
                         gp_py_view(self, o->r.native_v, 1, &n),
                         gp_py_view(self, o->r.native_w, 1, &n));
}

static PyObject *result_history(gp_py_result *o, PyObject *noargs) {
    (void)noargs;
    npy_intp n = o->r.n_history;
    PyObject *self = (PyObject *)o;
    return Py_BuildValue("(NN)", gp_py_view(self, o->r.history_t, 1, &n),
                         gp_py_view(self, o->r.history_mass, 1, &n));
}

static PyObject *result_survival(gp_py_result *o, PyObject *noargs) {
    (void)noargs;
    const gp_result *r = &o->r;
    if (!r->absorb.active || r->n_survival <= 0)
        Py_RETURN_NONE;
    npy_intp n = r->n_survival;
    PyObject *self = (PyObject *)o;
    return Py_BuildValue(
        "{s:N,s:N,s:N,s:N,s:N}", "t", gp_py_view(self, r->survival_t, 1, &n), "survival",
        gp_py_view(self, r->survival, 1, &n), "first_passage",
        gp_py_view(self, r->first_passage, 1, &n), "survival_se",
        r->survival_se ? gp_py_view(self, r->survival_se, 1, &n) : Py_NewRef(Py_None),
        "first_passage_se",
        r->first_passage_se ? gp_py_view(self, r->first_passage_se, 1, &n) : Py_NewRef(Py_None));
}

static PyObject *result_save(gp_py_result *o, PyObject *args) {
    PyObject *path;
    if (!PyArg_ParseTuple(args, "O&", PyUnicode_FSConverter, &path))
        return NULL;
    gp_error err;
    gp_error_clear(&err);
    gp_status st;
    Py_BEGIN_ALLOW_THREADS
    st = gp_result_write_h5(&o->r, PyBytes_AS_STRING(path), &err);
    Py_END_ALLOW_THREADS
    Py_DECREF(path);
    if (st != GP_OK)
        return gp_py_raise(&err);
    Py_RETURN_NONE;
}

static PyObject *distances(const gp_distances *d) {
    return Py_BuildValue("{s:d,s:d,s:d,s:d}", "l1", d->l1, "hellinger", d->hellinger, "ks", d->ks,
                         "l1_noise", d->l1_noise);
}

/* compare(ia, other, ib): gp_compare_frames, the numbers of gearpi compare. */
static PyObject *result_compare(gp_py_result *o, PyObject *args) {
    int ia, ib;
    gp_py_result *b;
    if (!PyArg_ParseTuple(args, "iO!i", &ia, &gp_py_result_type, &b, &ib))
        return NULL;
    gp_comparison c;
    gp_error err;
    gp_error_clear(&err);
    if (gp_compare_frames(&o->r, ia, &b->r, ib, &c, &err) != GP_OK)
        return gp_py_raise(&err);
    PyObject *qa = PyDict_New(), *qb = PyDict_New(), *sa = PyDict_New(), *sb = PyDict_New();
    for (int q = 0; qa && qb && sa && sb && q < GP_N_QUANTITIES; q++) {
        const char *n = gp_quantity_name(q);
        PyObject *v[4] = {PyFloat_FromDouble(c.a[q]), PyFloat_FromDouble(c.b[q]),
                          PyFloat_FromDouble(c.se_a[q]), PyFloat_FromDouble(c.se_b[q])};
        PyObject *dst[4] = {qa, qb, sa, sb};
        for (int k = 0; k < 4; k++) {
            if (v[k])
                PyDict_SetItemString(dst[k], n, v[k]);
            Py_XDECREF(v[k]);
        }
    }
    if (!qa || !qb || !sa || !sb) {
        Py_XDECREF(qa), Py_XDECREF(qb), Py_XDECREF(sa), Py_XDECREF(sb);
        return NULL;
    }
    return Py_BuildValue("{s:d,s:d,s:O,s:O,s:O,s:N,s:N,s:N,s:N,s:N,s:N,s:N}", "t_a", c.t_a,
                         "t_b", c.t_b, "resampled", c.resampled ? Py_True : Py_False,
                         "has_se_a", c.has_se_a ? Py_True : Py_False, "has_se_b",
                         c.has_se_b ? Py_True : Py_False, "joint", distances(&c.joint), "x",
                         distances(&c.x), "v", distances(&c.v), "a", qa, "b", qb, "se_a", sa,
                         "se_b", sb);
}

static PyObject *result_find_frame(gp_py_result *o, PyObject *args) {
    double t, tol;
    if (!PyArg_ParseTuple(args, "dd", &t, &tol))
        return NULL;
    return PyLong_FromLong(gp_result_find_frame(&o->r, t, tol));
}

PyObject *gp_py_read_h5(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *path;
    if (!PyArg_ParseTuple(args, "O&", PyUnicode_FSConverter, &path))
        return NULL;
    gp_result r;
    gp_error err;
    gp_error_clear(&err);
    gp_status st;
    Py_BEGIN_ALLOW_THREADS
    st = gp_result_read_h5(PyBytes_AS_STRING(path), &r, &err);
    Py_END_ALLOW_THREADS
    Py_DECREF(path);
    if (st != GP_OK)
        return gp_py_raise(&err);
    return gp_py_result_new(&r);
}

static PyMethodDef result_methods[] = {
    {"info", (PyCFunction)result_info, METH_NOARGS, "the result's scalars and texts"},
    {"frame", (PyCFunction)result_frame, METH_VARARGS, "frame(i): output time i"},
    {"times", (PyCFunction)result_times, METH_NOARGS, "the output times"},
    {"native", (PyCFunction)result_native, METH_NOARGS, "native points x, v, weights"},
    {"history", (PyCFunction)result_history, METH_NOARGS, "mass history t, mass"},
    {"survival", (PyCFunction)result_survival, METH_NOARGS, "first passage (or None)"},
    {"save", (PyCFunction)result_save, METH_VARARGS, "save(path): write HDF5"},
    {"compare", (PyCFunction)result_compare, METH_VARARGS, "compare(ia, other, ib)"},
    {"find_frame", (PyCFunction)result_find_frame, METH_VARARGS, "find_frame(t, tol)"},
    {NULL, NULL, 0, NULL}};

PyTypeObject gp_py_result_type = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "gearpi._gearpi.Result",
    .tp_basicsize = sizeof(gp_py_result),
    .tp_dealloc = (destructor)result_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "A gp_result (gearpi.Result wraps it).",
    .tp_methods = result_methods,
};
