/* gearpi._gearpi: the module, its exceptions, cases and array views (ext.h). */
#define GP_PY_MODULE
#include "ext.h"

#include <stdlib.h>
#include <string.h>

#include "gearpi/case_file.h"
#include "gearpi/model.h"
#include "gearpi/pi.h"

/* ---- exceptions ----------------------------------------------------------------------- */

static PyObject *exc_error, *exc_case, *exc_invalid, *exc_file, *exc_numeric, *exc_memory,
    *exc_unsupported, *exc_interrupted;

static PyObject *exception_of(gp_status st) {
    switch (st) {
    case GP_ERR_CASE: return exc_case;
    case GP_ERR_INVALID: return exc_invalid;
    case GP_ERR_IO: return exc_file;
    case GP_ERR_NUMERIC:
    case GP_ERR_STEP: return exc_numeric;
    case GP_ERR_NOMEM: return exc_memory;
    case GP_ERR_UNSUPPORTED: return exc_unsupported;
    case GP_ERR_INTERRUPTED: return exc_interrupted;
    default: return exc_error;
    }
}

static const char *status_name(gp_status st) {
    switch (st) {
#define GP_PY_NAME(name, text) case name: return #name;
        GP_STATUS_LIST(GP_PY_NAME)
#undef GP_PY_NAME
    default: return "GP_ERR_UNKNOWN";
    }
}

/* "FILE:LINE: KEY: text" (the case reader's form, case_file.h): file, line and key into the
 * exception's attributes (None where the message has no such part). */
static void case_location(PyObject *e, const char *m) {
    PyObject *file = Py_None, *line = Py_None, *key = Py_None;
    Py_INCREF(file), Py_INCREF(line), Py_INCREF(key);
    for (const char *c = strchr(m, ':'); c; c = strchr(c + 1, ':')) {
        const char *d = c + 1;
        while (*d >= '0' && *d <= '9')
            d++;
        if (d == c + 1 || d[0] != ':' || d[1] != ' ')
            continue;
        Py_SETREF(file, PyUnicode_DecodeFSDefaultAndSize(m, c - m));
        Py_SETREF(line, PyLong_FromLong(strtol(c + 1, NULL, 10)));
        const char *k = d + 2, *k_end = strstr(k, ": ");
        size_t len = k_end ? (size_t)(k_end - k) : 0;
        /* a key is section.key (letters, digits, dots, underscores), nothing else */
        int is_key = len > 0 && memchr(k, '.', len) != NULL;
        for (size_t i = 0; is_key && i < len; i++)
            is_key = (k[i] >= 'a' && k[i] <= 'z') || (k[i] >= 'A' && k[i] <= 'Z') ||
                     (k[i] >= '0' && k[i] <= '9') || k[i] == '.' || k[i] == '_';
        if (is_key)
            Py_SETREF(key, PyUnicode_FromStringAndSize(k, (Py_ssize_t)len));
        break;
    }
    if (file && line && key) {
        PyObject_SetAttrString(e, "file", file);
        PyObject_SetAttrString(e, "line", line);
        PyObject_SetAttrString(e, "key", key);
    }
    Py_XDECREF(file), Py_XDECREF(line), Py_XDECREF(key);
}

PyObject *gp_py_raise(const gp_error *err) {
    gp_status st = err ? err->status : GP_ERR_INVALID;
    const char *m = err && err->message[0] ? err->message : gp_status_string(st);
    PyObject *cls = exception_of(st);
    /* a message may quote bytes of a bad file: never fail on them */
    PyObject *text = PyUnicode_DecodeUTF8(m, (Py_ssize_t)strlen(m), "backslashreplace");
    PyObject *e = text ? PyObject_CallOneArg(cls, text) : NULL;
    Py_XDECREF(text);
    if (!e)
        return NULL;
    PyObject *name = PyUnicode_FromString(status_name(st));
    if (name)
        PyObject_SetAttrString(e, "status", name);
    Py_XDECREF(name);
    if (st == GP_ERR_CASE || st == GP_ERR_IO)
        case_location(e, m);
    PyErr_Clear();
    PyErr_SetObject(cls, e);
    Py_DECREF(e);
    return NULL;
}

/* ---- cases ---------------------------------------------------------------------------- */

/* The sets sequence as strings (kept alive by *keep, a list of bytes); *items malloc'ed. */
static int sets_of(PyObject *sets, const char ***items, int *n, PyObject **keep) {
    *items = NULL;
    *n = 0;
    *keep = PySequence_List(sets);
    if (!*keep)
        return -1;
    Py_ssize_t m = PyList_GET_SIZE(*keep);
    *items = calloc((size_t)(m > 0 ? m : 1), sizeof **items);
    if (!*items) {
        PyErr_NoMemory();
        return -1;
    }
    for (Py_ssize_t i = 0; i < m; i++) {
        PyObject *b = PyUnicode_EncodeFSDefault(PyList_GET_ITEM(*keep, i));
        if (!b)
            return -1;
        (*items)[i] = PyBytes_AS_STRING(b);
        if (PyList_SetItem(*keep, i, b) < 0) /* the list keeps the bytes, drops the str */
            return -1;
    }
    *n = (int)m;
    return 0;
}

int gp_py_case(PyObject *text, PyObject *name, PyObject *sets, gp_case *c) {
    memset(c, 0, sizeof *c);
    const char **items;
    int n;
    PyObject *keep = NULL, *name_b = NULL;
    int rc = -1;
    if (sets_of(sets, &items, &n, &keep))
        goto done;
    if (!PyBytes_Check(text)) {
        PyErr_SetString(PyExc_TypeError, "the case text must be bytes");
        goto done;
    }
    name_b = PyUnicode_EncodeFSDefault(name);
    if (!name_b)
        goto done;
    if ((size_t)PyBytes_GET_SIZE(text) != strlen(PyBytes_AS_STRING(text))) {
        gp_error e;
        gp_error_set(&e, GP_ERR_CASE, "%s: contains a NUL byte, not a case file",
                     PyBytes_AS_STRING(name_b));
        gp_py_raise(&e);
        goto done;
    }
    gp_error err;
    gp_error_clear(&err);
    if (gp_case_parse(PyBytes_AS_STRING(text), PyBytes_AS_STRING(name_b), n, items, c, &err) !=
        GP_OK) {
        gp_py_raise(&err);
        goto done;
    }
    snprintf(c->path, sizeof c->path, "%s", PyBytes_AS_STRING(name_b));
    rc = 0;
done:
    free(items);
    Py_XDECREF(keep);
    Py_XDECREF(name_b);
    return rc;
}

/* What a Python Case shows of a loaded case. */
static PyObject *case_info(const gp_case *c) {
    PyObject *outputs = PyList_New(c->time.n_output);
    for (int i = 0; outputs && i < c->time.n_output; i++)
        PyList_SET_ITEM(outputs, i, PyFloat_FromDouble(c->time.output[i]));
    if (!outputs)
        return NULL;
    return Py_BuildValue(
        "{s:s,s:s,s:s,s:d,s:d,s:d,s:d,s:d,s:N,s:(ddi),s:(ddi),s:(ii),s:s,s:l,s:d,s:K,s:d}",
        "name", c->name, "text", c->text ? c->text : "", "model",
        gp_model_type_name(c->model.type), "period", gp_model_period(&c->model), "D",
        c->noise.D, "start", c->time.start, "end", c->time.end, "dt", c->time.dt, "outputs",
        outputs, "grid_x", c->grid.x.lo, c->grid.x.hi, c->grid.x.cells, "grid_v", c->grid.v.lo,
        c->grid.v.hi, c->grid.v.cells, "display", c->display.nx, c->display.nv, "scheme",
        c->pi.scheme, "mc_samples", c->mc.samples, "mc_dt", c->mc.dt, "mc_seed",
        (unsigned long long)c->mc.seed, "omega", c->model.omega);
}

/* case_load(path, sets): gp_case_load, as the program reads a case file. */
static PyObject *py_case_load(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *path, *sets;
    if (!PyArg_ParseTuple(args, "O&O", PyUnicode_FSConverter, &path, &sets))
        return NULL;
    const char **items;
    int n;
    PyObject *keep = NULL, *info = NULL;
    if (sets_of(sets, &items, &n, &keep) == 0) {
        gp_case c;
        gp_error err;
        gp_error_clear(&err);
        if (gp_case_load(PyBytes_AS_STRING(path), n, items, &c, &err) != GP_OK) {
            gp_py_raise(&err);
        } else {
            info = case_info(&c);
            gp_case_free(&c);
        }
    }
    free(items);
    Py_XDECREF(keep);
    Py_DECREF(path);
    return info;
}

/* case_parse(text, name, sets): gp_case_parse of bytes. */
static PyObject *py_case_parse(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *text, *name, *sets;
    if (!PyArg_ParseTuple(args, "SUO", &text, &name, &sets))
        return NULL;
    gp_case c;
    if (gp_py_case(text, name, sets, &c))
        return NULL;
    PyObject *info = case_info(&c);
    gp_case_free(&c);
    return info;
}

/* parse_time(text, period): "40T", "T/12", "0.5" as a time. */
static PyObject *py_parse_time(PyObject *self, PyObject *args) {
    (void)self;
    const char *text;
    double period, t;
    if (!PyArg_ParseTuple(args, "sd", &text, &period))
        return NULL;
    gp_error err;
    gp_error_clear(&err);
    if (gp_parse_time(text, period, &t, &err) != GP_OK)
        return gp_py_raise(&err);
    return PyFloat_FromDouble(t);
}

/* ---- arrays --------------------------------------------------------------------------- */

static PyObject *view_of(PyObject *base, void *p, int type, int nd, const npy_intp *dims) {
    if (!p) {
        npy_intp zero[4] = {0, 0, 0, 0};
        return PyArray_ZEROS(nd, zero, type, 0);
    }
    PyObject *a = PyArray_SimpleNewFromData(nd, (npy_intp *)dims, type, p);
    if (!a)
        return NULL;
    Py_INCREF(base);
    if (PyArray_SetBaseObject((PyArrayObject *)a, base) < 0) {
        Py_DECREF(a);
        return NULL;
    }
    PyArray_CLEARFLAGS((PyArrayObject *)a, NPY_ARRAY_WRITEABLE);
    return a;
}

PyObject *gp_py_view(PyObject *base, double *p, int nd, const npy_intp *dims) {
    return view_of(base, p, NPY_DOUBLE, nd, dims);
}

PyObject *gp_py_view_int(PyObject *base, int *p, int nd, const npy_intp *dims) {
    return view_of(base, p, NPY_INT, nd, dims);
}

PyObject *gp_py_copy(const double *p, npy_intp n) {
    PyObject *a = PyArray_SimpleNew(1, &n, NPY_DOUBLE);
    if (a && n > 0)
        memcpy(PyArray_DATA((PyArrayObject *)a), p, (size_t)n * sizeof *p);
    return a;
}

/* ---- the module ----------------------------------------------------------------------- */

static PyObject *py_scheme_names(PyObject *self, PyObject *noargs) {
    (void)self, (void)noargs;
    PyObject *l = PyList_New(0);
    for (int i = 0; l && i < gp_pi_scheme_count(); i++) {
        PyObject *s = PyUnicode_FromString(gp_pi_scheme_at(i)->name);
        if (!s || PyList_Append(l, s)) {
            Py_XDECREF(s);
            Py_CLEAR(l);
            break;
        }
        Py_DECREF(s);
    }
    return l;
}

static PyMethodDef methods[] = {
    {"case_load", py_case_load, METH_VARARGS, "case_load(path, sets): read and check a case file"},
    {"case_parse", py_case_parse, METH_VARARGS, "case_parse(text, name, sets): a case from bytes"},
    {"parse_time", py_parse_time, METH_VARARGS, "parse_time(text, period): '40T' as a time"},
    {"schemes", py_scheme_names, METH_NOARGS, "the registered path-integration schemes"},
    {"pi", (PyCFunction)(void (*)(void))gp_py_pi, METH_VARARGS | METH_KEYWORDS, "path integration"},
    {"mc", (PyCFunction)(void (*)(void))gp_py_mc, METH_VARARGS | METH_KEYWORDS, "Monte Carlo"},
    {"det", (PyCFunction)(void (*)(void))gp_py_det, METH_VARARGS | METH_KEYWORDS,
     "deterministic response"},
    {"basin", (PyCFunction)(void (*)(void))gp_py_basin, METH_VARARGS | METH_KEYWORDS,
     "basins of attraction"},
    {"sweep", (PyCFunction)(void (*)(void))gp_py_sweep, METH_VARARGS | METH_KEYWORDS,
     "parameter sweep"},
    {"read_h5", gp_py_read_h5, METH_VARARGS, "read_h5(path): a result file"},
    {"read_sweep", gp_py_read_sweep, METH_VARARGS, "read_sweep(path): a sweep file"},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_gearpi",
                                    "The C extension of the gearpi package (libgearpi).", -1,
                                    methods, NULL, NULL, NULL, NULL};

static PyObject *new_exception(PyObject *m, const char *name, PyObject *bases, const char *doc) {
    char full[64];
    snprintf(full, sizeof full, "gearpi.%s", name);
    PyObject *e = PyErr_NewExceptionWithDoc(full, doc, bases, NULL);
    if (e && PyModule_AddObjectRef(m, name, e) < 0)
        Py_CLEAR(e);
    return e;
}

PyMODINIT_FUNC PyInit__gearpi(void) {
    import_array();
    PyObject *m = PyModule_Create(&module);
    if (!m)
        return NULL;
    if (PyType_Ready(&gp_py_result_type) < 0 || PyType_Ready(&gp_py_sweep_type) < 0)
        goto fail;
    if (PyModule_AddObjectRef(m, "Result", (PyObject *)&gp_py_result_type) < 0 ||
        PyModule_AddObjectRef(m, "SweepData", (PyObject *)&gp_py_sweep_type) < 0)
        goto fail;
    exc_error = new_exception(m, "Error", PyExc_RuntimeError,
                              "An error of the gearpi library (status: its gp_status name).");
    if (!exc_error)
        goto fail;
#define SUB(var, name, other, doc)                                                          \
    do {                                                                                    \
        PyObject *b = PyTuple_Pack(2, exc_error, other);                                   \
        var = b ? new_exception(m, name, b, doc) : NULL;                                    \
        Py_XDECREF(b);                                                                      \
        if (!var)                                                                           \
            goto fail;                                                                      \
    } while (0)
    SUB(exc_case, "CaseError", PyExc_ValueError,
        "A case that does not read: file, line and key name where (None if not known).");
    SUB(exc_invalid, "InvalidError", PyExc_ValueError, "An invalid argument or option.");
    SUB(exc_file, "FileError", PyExc_OSError, "A file that cannot be read or written.");
    SUB(exc_numeric, "NumericError", PyExc_ArithmeticError,
        "A numerical fault: the step, the time and the point named.");
    SUB(exc_memory, "OutOfMemory", PyExc_MemoryError, "Not enough memory.");
    SUB(exc_unsupported, "UnsupportedError", PyExc_NotImplementedError,
        "A combination the library does not support.");
    SUB(exc_interrupted, "Interrupted", PyExc_RuntimeError,
        "A run stopped at the request of its progress callback.");
#undef SUB
    if (PyModule_AddStringConstant(m, "version", GP_VERSION) < 0)
        goto fail;
    return m;
fail:
    Py_DECREF(m);
    return NULL;
}
