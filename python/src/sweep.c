/* gearpi._gearpi.sweep: the random frequency response over one or two parameters on the
 * library calls of `gearpi sweep` in one process (sweep.h, sweep_case.h): the [sweep]
 * section of the case text and the sweep.* keys given, the deterministic branches of
 * every row up and down, then every point's record in index order. With a file (out) the
 * sweep is kept in it after every point and continues a sweep already there, as the
 * program does. SweepData owns the gp_sweep_data; its arrays are views. */
#include "ext.h"

#include <math.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "gearpi/sweep.h"
#include "gearpi/sweep_case.h"

typedef struct {
    PyObject_HEAD
    gp_sweep_data d; /* owned */
} sweep_object;

static void sweep_dealloc(sweep_object *o) {
    gp_sweep_data_free(&o->d);
    PyObject_Free(o);
}

static PyObject *sweep_new(gp_sweep_data *d) {
    sweep_object *o = PyObject_New(sweep_object, &gp_py_sweep_type);
    if (!o) {
        gp_sweep_data_free(d);
        return NULL;
    }
    o->d = *d;
    memset(d, 0, sizeof *d);
    return (PyObject *)o;
}

static PyObject *names_list(const char *const *names, int n) {
    PyObject *l = PyList_New(n);
    for (int i = 0; l && i < n; i++)
        PyList_SET_ITEM(l, i, PyUnicode_FromString(names[i]));
    return l;
}

static PyObject *sweep_info(sweep_object *o, PyObject *noargs) {
    (void)noargs;
    const gp_sweep_data *d = &o->d;
    const gp_sweep_spec *s = &d->spec;
    PyObject *params = PyList_New(s->n_params), *values = PyList_New(s->n_params);
    for (int k = 0; params && values && k < s->n_params; k++) {
        npy_intp n = s->n_values[k];
        PyList_SET_ITEM(params, k, PyUnicode_FromString(s->param[k]));
        PyList_SET_ITEM(values, k, gp_py_view((PyObject *)o, s->values[k], 1, &n));
    }
    PyObject *messages = PyList_New(d->n_points);
    for (long i = 0; messages && i < d->n_points; i++) {
        if (d->message && d->message[i])
            PyList_SET_ITEM(messages, i, PyUnicode_FromString(d->message[i]));
        else
            PyList_SET_ITEM(messages, i, Py_NewRef(Py_None));
    }
    return Py_BuildValue("{s:N,s:N,s:l,s:i,s:s,s:s,s:s,s:s,s:N,s:N,s:N}", "params", params,
                         "values", values, "n_points", d->n_points, "n_rows", d->n_rows,
                         "version", d->version, "case_name", d->case_name ? d->case_name : "",
                         "case_text", d->case_text ? d->case_text : "", "spec_text",
                         d->spec_text ? d->spec_text : "", "messages", messages,
                         "record_names", names_list(gp_sweep_record_names, GP_SWEEP_REC_COUNT),
                         "det_names", names_list(gp_sweep_det_names, GP_SWEEP_DET_COUNT));
}

static PyObject *sweep_arrays(sweep_object *o, PyObject *noargs) {
    (void)noargs;
    const gp_sweep_data *d = &o->d;
    PyObject *self = (PyObject *)o;
    npy_intp rec[2] = {d->n_points, GP_SWEEP_REC_COUNT}, n = d->n_points, rows = d->n_rows,
             det[4] = {d->n_rows, d->spec.n_values[0], GP_SWEEP_MAX_BRANCHES,
                       GP_SWEEP_DET_COUNT};
    return Py_BuildValue("{s:N,s:N,s:N,s:N,s:N,s:N,s:N,s:N}", "record",
                         gp_py_view(self, d->record, 2, rec), "done",
                         gp_py_view_int(self, d->done, 1, &n), "status",
                         gp_py_view_int(self, d->status, 1, &n), "evaluations",
                         gp_py_view_int(self, d->evaluations, 1, &n), "cost",
                         gp_py_view(self, d->cost, 1, &n), "det_done",
                         gp_py_view_int(self, d->det_done, 1, &rows), "det_up",
                         gp_py_view(self, d->det_up, 4, det), "det_down",
                         gp_py_view(self, d->det_down, 4, det));
}

static PyObject *sweep_save(sweep_object *o, PyObject *args) {
    PyObject *path;
    if (!PyArg_ParseTuple(args, "O&", PyUnicode_FSConverter, &path))
        return NULL;
    gp_error err;
    gp_error_clear(&err);
    gp_status st;
    Py_BEGIN_ALLOW_THREADS
    st = gp_sweep_write_h5(&o->d, PyBytes_AS_STRING(path), &err);
    Py_END_ALLOW_THREADS
    Py_DECREF(path);
    if (st != GP_OK)
        return gp_py_raise(&err);
    Py_RETURN_NONE;
}

PyObject *gp_py_read_sweep(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *path;
    if (!PyArg_ParseTuple(args, "O&", PyUnicode_FSConverter, &path))
        return NULL;
    gp_sweep_data d;
    gp_error err;
    gp_error_clear(&err);
    gp_status st;
    Py_BEGIN_ALLOW_THREADS
    st = gp_sweep_read_h5(PyBytes_AS_STRING(path), &d, &err);
    Py_END_ALLOW_THREADS
    Py_DECREF(path);
    if (st != GP_OK)
        return gp_py_raise(&err);
    return sweep_new(&d);
}

/* A point's poll: the run control, reporting the points done. */
typedef struct point_poll {
    gp_py_control *ctl;
    long done, total;
} point_poll;

static int point_poll_fn(void *ctx, long done, long total, double t, double mass) {
    (void)done, (void)total, (void)mass;
    point_poll *p = ctx;
    return gp_py_control_progress(p->ctl, p->done, p->total, t, NAN);
}

/* The sweep itself, GIL released: branches, then points (the program's order). */
static gp_status run_sweep(gp_sweep_problem *pb, gp_sweep_data *d, const char *out, int threads,
                           gp_py_control *ctl, gp_error *err) {
    const gp_sweep_spec *spec = pb->spec;
    const int n1 = spec->n_values[0];
    size_t row_size = (size_t)n1 * GP_SWEEP_MAX_BRANCHES * GP_SWEEP_DET_COUNT;
    gp_status st = out ? gp_sweep_write_h5(d, out, err) : GP_OK;
    ctl->stage = "branches";
    gp_progress branch_poll = {gp_py_control_progress, ctl};
    for (int row = 0; st == GP_OK && row < d->n_rows; row++) {
        if (d->det_done[row])
            continue;
        st = gp_sweep_det_row(spec, gp_sweep_problem_case, pb, row, +1, threads, &branch_poll,
                              d->det_up + row * row_size, err);
        if (st == GP_OK)
            st = gp_sweep_det_row(spec, gp_sweep_problem_case, pb, row, -1, threads,
                                  &branch_poll, d->det_down + row * row_size, err);
        if (st == GP_OK)
            d->det_done[row] = 1;
        if (st == GP_OK && out)
            st = gp_sweep_write_h5(d, out, err);
    }
    ctl->stage = "sweep";
    double tol = fmax(1e-3, 100.0 * spec->det_tol);
    long done = 0;
    for (long i = 0; i < d->n_points; i++)
        done += d->done[i];
    for (long i = 0; st == GP_OK && i < d->n_points; i++) {
        if (d->done[i])
            continue;
        long row = i / n1, i1 = i % n1;
        size_t off = ((size_t)row * (size_t)n1 + (size_t)i1) * GP_SWEEP_MAX_BRANCHES *
                     GP_SWEEP_DET_COUNT;
        gp_sweep_attractors att;
        gp_sweep_attractors_of(d->det_up + off, d->det_down + off, tol, &att);
        point_poll pp = {ctl, done, d->n_points};
        gp_progress poll = {point_poll_fn, &pp};
        double rec[GP_SWEEP_REC_COUNT];
        char note[512];
        gp_case c;
        gp_error e;
        gp_error_clear(&e);
        gp_status ps = gp_sweep_point_case(pb, i, &c, &e);
        if (ps == GP_OK) {
            ps = gp_sweep_eval(&c, spec, &att, threads, &poll, rec, note, sizeof note, &e);
            gp_case_free(&c);
        }
        if (ps == GP_ERR_INTERRUPTED) {
            *err = e;
            return ps;
        }
        if (ps == GP_OK) {
            memcpy(d->record + i * GP_SWEEP_REC_COUNT, rec, sizeof rec);
            d->done[i] = 1;
        } else if ((st = gp_sweep_data_fail(d, i, ps, e.message, err)) != GP_OK) {
            return st;
        }
        d->evaluations[i]++;
        done++;
        if (out)
            st = gp_sweep_write_h5(d, out, err);
        if (st == GP_OK && gp_py_control_progress(ctl, done, d->n_points, NAN, NAN))
            st = gp_error_set(err, GP_ERR_INTERRUPTED, "sweep: interrupted after %ld of %ld "
                              "points", done, d->n_points);
    }
    return st;
}

static int fs_or_none(PyObject *o, void *out) {
    if (o == Py_None) {
        *(PyObject **)out = NULL;
        return 1;
    }
    return PyUnicode_FSConverter(o, out);
}

/* sweep(text, name, sets, sweep_sets, threads=0, progress=None, out=None, restart=False):
 * text the case file's bytes (its [sweep] section read), sets the other overrides,
 * sweep_sets "key=value" of the sweep keys (without "sweep."). */
PyObject *gp_py_sweep(PyObject *self, PyObject *args, PyObject *kw) {
    (void)self;
    static char *names[] = {"text", "name", "sets", "sweep_sets", "threads", "progress", "out",
                            "restart", NULL};
    PyObject *text, *name, *sets, *sweep_sets, *progress = Py_None, *out = NULL;
    int threads = 0, restart = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "SUOO|iOO&p", names, &text, &name, &sets,
                                     &sweep_sets, &threads, &progress, fs_or_none,
                                     &out, &restart))
        return NULL;
    PyObject *result = NULL, *name_b = PyUnicode_EncodeFSDefault(name);
    PyObject *set_list = PySequence_List(sets), *sweep_list = PySequence_List(sweep_sets);
    const char **items = NULL;
    char *rest = NULL, *joined = NULL;
    gp_sweep_spec spec;
    gp_sweep_spec_default(&spec);
    gp_sweep_data d;
    memset(&d, 0, sizeof d);
    gp_error err;
    gp_error_clear(&err);
    if (!name_b || !set_list || !sweep_list)
        goto done;
    if ((size_t)PyBytes_GET_SIZE(text) != strlen(PyBytes_AS_STRING(text))) {
        gp_error_set(&err, GP_ERR_CASE, "%s: contains a NUL byte, not a case file",
                     PyBytes_AS_STRING(name_b));
        gp_py_raise(&err);
        goto done;
    }
    const char *path = PyBytes_AS_STRING(name_b);
    gp_status st = gp_sweep_split_text(PyBytes_AS_STRING(text), path, &spec, &rest, &err);
    for (Py_ssize_t i = 0; st == GP_OK && i < PyList_GET_SIZE(sweep_list); i++) {
        const char *kv = PyUnicode_AsUTF8(PyList_GET_ITEM(sweep_list, i));
        if (!kv)
            goto done;
        char key[GP_SWEEP_KEY_MAX];
        const char *eq = strchr(kv, '=');
        if (!eq || eq == kv || (size_t)(eq - kv) >= sizeof key) {
            st = gp_error_set(&err, GP_ERR_CASE, "sweep key '%s': expected key=value", kv);
            break;
        }
        memcpy(key, kv, (size_t)(eq - kv));
        key[eq - kv] = '\0';
        st = gp_sweep_spec_set(&spec, key, eq + 1, &err);
    }
    if (st == GP_OK)
        st = gp_sweep_spec_check(&spec, &err);
    Py_ssize_t n_set = PyList_GET_SIZE(set_list);
    items = calloc((size_t)(n_set > 0 ? n_set : 1), sizeof *items);
    size_t len = 1;
    for (Py_ssize_t i = 0; items && i < n_set; i++) {
        items[i] = PyUnicode_AsUTF8(PyList_GET_ITEM(set_list, i));
        if (!items[i])
            goto done;
        len += strlen(items[i]) + 1;
    }
    joined = items ? malloc(len) : NULL;
    if (!items || !joined) {
        PyErr_NoMemory();
        goto done;
    }
    joined[0] = '\0';
    for (Py_ssize_t i = 0; i < n_set; i++)
        strcat(strcat(joined, items[i]), "\n");
    gp_sweep_problem pb = {rest, path, (int)n_set, items, &spec};
    /* every point's case must load: try the first and the last */
    for (int k = 0; k < 2 && st == GP_OK; k++) {
        gp_case probe;
        st = gp_sweep_point_case(&pb, k ? gp_sweep_n_points(&spec) - 1 : 0, &probe, &err);
        if (st == GP_OK)
            gp_case_free(&probe);
    }
    const char *base = strrchr(path, '/');
    if (st == GP_OK)
        st = gp_sweep_data_init(&d, &spec, GP_VERSION, base ? base + 1 : path, rest, joined,
                                &err);
    const char *out_path = out ? PyBytes_AS_STRING(out) : NULL;
    if (st == GP_OK && out_path && !restart && access(out_path, F_OK) == 0) {
        gp_sweep_data old;
        char why[256];
        if (gp_sweep_read_h5(out_path, &old, &err) != GP_OK) {
            gp_error_prefix(&err, "cannot continue the sweep (restart=True starts over)");
            st = err.status;
        } else if (!gp_sweep_data_same(&old, &d, why, sizeof why)) {
            st = gp_error_set(&err, GP_ERR_INVALID,
                              "%s holds another sweep (%s): restart=True starts over",
                              out_path, why);
            gp_sweep_data_free(&old);
        } else {
            gp_sweep_data_free(&d);
            d = old;
        }
    }
    if (st != GP_OK) {
        gp_py_raise(&err);
        goto done;
    }
    gp_py_control ctl;
    gp_py_control_init(&ctl, progress, "sweep");
    gp_py_control_release(&ctl);
    st = run_sweep(&pb, &d, out_path, threads, &ctl, &err);
    gp_py_control_acquire(&ctl);
    if (st != GP_OK || ctl.exc_type) { /* a Python exception first, even at the end */
        if (!gp_py_control_raise(&ctl))
            gp_py_raise(&err);
        goto done;
    }
    result = sweep_new(&d);
done:
    gp_sweep_data_free(&d);
    gp_sweep_spec_free(&spec);
    free(rest);
    free(joined);
    free(items);
    Py_XDECREF(name_b), Py_XDECREF(set_list), Py_XDECREF(sweep_list), Py_XDECREF(out);
    return result;
}

static PyMethodDef sweep_methods[] = {
    {"info", (PyCFunction)sweep_info, METH_NOARGS, "parameters, values, names, messages"},
    {"arrays", (PyCFunction)sweep_arrays, METH_NOARGS, "records and branches (views)"},
    {"save", (PyCFunction)sweep_save, METH_VARARGS, "save(path): the sweep file (HDF5)"},
    {NULL, NULL, 0, NULL}};

PyTypeObject gp_py_sweep_type = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "gearpi._gearpi.SweepData",
    .tp_basicsize = sizeof(sweep_object),
    .tp_dealloc = (destructor)sweep_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "A gp_sweep_data (gearpi.Sweep wraps it).",
    .tp_methods = sweep_methods,
};
