/* gearpi._gearpi.det and .basin: the deterministic response and the basins of attraction
 * on the library calls of `gearpi det` and `gearpi basin` (det.h, gp_case_basin_setup), so
 * that the numbers are the program's. The basin map's arrays are views of the library's
 * buffers, owned by a capsule (their base). */
#include "ext.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/det.h"

typedef struct instant {
    double t;
    long index;
} instant;

static int by_time(const void *a, const void *b) {
    double ta = ((const instant *)a)->t, tb = ((const instant *)b)->t;
    return (ta > tb) - (ta < tb);
}

/* Three new arrays t, x, v of n states (copies: gp_state is x, v and a flag). */
static PyObject *states_tuple(const double *t, const gp_state *s, long n, const long *k) {
    npy_intp m = n;
    PyArrayObject *at = (PyArrayObject *)PyArray_SimpleNew(1, &m, NPY_DOUBLE);
    PyArrayObject *ax = (PyArrayObject *)PyArray_SimpleNew(1, &m, NPY_DOUBLE);
    PyArrayObject *av = (PyArrayObject *)PyArray_SimpleNew(1, &m, NPY_DOUBLE);
    PyArrayObject *ak = k ? (PyArrayObject *)PyArray_SimpleNew(1, &m, NPY_LONG) : NULL;
    if (!at || !ax || !av || (k && !ak)) {
        Py_XDECREF(at), Py_XDECREF(ax), Py_XDECREF(av), Py_XDECREF(ak);
        return NULL;
    }
    for (long i = 0; i < n; i++) {
        ((double *)PyArray_DATA(at))[i] = t[i];
        ((double *)PyArray_DATA(ax))[i] = s[i].x;
        ((double *)PyArray_DATA(av))[i] = s[i].v;
        if (k)
            ((long *)PyArray_DATA(ak))[i] = k[i];
    }
    if (k)
        return Py_BuildValue("(NNNN)", ak, at, ax, av);
    return Py_BuildValue("(NNN)", at, ax, av);
}

/* det(text, name, sets, start=None, end=None, samples=100, times=None): the history over
 * [start, end] (samples per period), the Poincaré section and the states at times. */
PyObject *gp_py_det(PyObject *self, PyObject *args, PyObject *kw) {
    (void)self;
    static char *names[] = {"text", "name", "sets", "start", "end", "samples", "times", NULL};
    PyObject *text, *name, *sets, *start = Py_None, *times = Py_None;
    const char *end_text = NULL;
    long samples = 100;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "SUO|OzlO", names, &text, &name, &sets, &start,
                                     &end_text, &samples, &times))
        return NULL;
    if (samples < 1 || samples > 1000000) {
        PyErr_SetString(PyExc_ValueError, "samples must be a whole number in 1..1000000");
        return NULL;
    }
    gp_state s0 = {0, 0, GP_FREE};
    if (start != Py_None && !PyArg_ParseTuple(start, "dd", &s0.x, &s0.v))
        return NULL;
    gp_case cs;
    if (gp_py_case(text, name, sets, &cs))
        return NULL;
    PyObject *result = NULL, *hist = NULL, *sect = NULL, *at = NULL;
    double *tb = NULL;
    gp_state *sb = NULL;
    long *kb = NULL;
    instant *inst = NULL;
    const gp_model *m = &cs.model;
    const double T = gp_model_period(m), t0 = cs.time.start;
    double t1 = cs.time.end;
    if (start == Py_None)
        s0.x = cs.initial.mean_x, s0.v = cs.initial.mean_v;
    gp_error err;
    gp_error_clear(&err);
    if (end_text && gp_parse_time(end_text, T, &t1, &err) != GP_OK) {
        gp_error_prefix(&err, "end");
        gp_py_raise(&err);
        goto done;
    }
    gp_flow_opts fo;
    gp_flow_opts_default(&fo);
    gp_status st = GP_OK;
    if (times != Py_None) { /* the states at the instants, in the order given */
        PyObject *seq = PySequence_Fast(times, "times must be a sequence");
        if (!seq)
            goto done;
        long n = (long)PySequence_Fast_GET_SIZE(seq);
        inst = malloc((size_t)(n > 0 ? n : 1) * sizeof *inst);
        tb = malloc((size_t)(n > 0 ? n : 1) * sizeof *tb);
        sb = malloc((size_t)(n > 0 ? n : 1) * sizeof *sb);
        gp_state *given = malloc((size_t)(n > 0 ? n : 1) * sizeof *given);
        double *tg = malloc((size_t)(n > 0 ? n : 1) * sizeof *tg);
        int ok = inst && tb && sb && given && tg;
        if (!ok)
            PyErr_NoMemory();
        for (long i = 0; ok && i < n; i++) {
            const char *s = PyUnicode_AsUTF8(PySequence_Fast_GET_ITEM(seq, i));
            if (!s || gp_parse_time(s, T, &inst[i].t, &err) != GP_OK) {
                if (s) {
                    gp_error_prefix(&err, "times");
                    gp_py_raise(&err);
                }
                ok = 0;
            }
            inst[i].index = i;
        }
        Py_DECREF(seq);
        if (ok) {
            qsort(inst, (size_t)n, sizeof *inst, by_time);
            for (long i = 0; i < n; i++)
                tb[i] = inst[i].t;
            Py_BEGIN_ALLOW_THREADS
            st = gp_det_states_at(m, &fo, t0, s0, n, tb, sb, &err);
            Py_END_ALLOW_THREADS
            if (st != GP_OK) {
                gp_py_raise(&err);
                ok = 0;
            }
        }
        if (ok) {
            for (long i = 0; i < n; i++) {
                given[inst[i].index] = sb[i];
                tg[inst[i].index] = inst[i].t;
            }
            at = states_tuple(tg, given, n, NULL);
        }
        free(given);
        free(tg);
        free(tb), tb = NULL;
        free(sb), sb = NULL;
        if (!ok || !at)
            goto done;
    }
    if (!(t1 > t0)) {
        gp_error_set(&err, GP_ERR_INVALID, "the end time %.17g must lie after the start %.17g",
                     t1, t0);
        gp_py_raise(&err);
        goto done;
    }
    /* the history: samples per period over [t0, t1], at least 2 */
    double per = (t1 - t0) / T * (double)samples;
    if (!(per < 1e8)) {
        gp_error_set(&err, GP_ERR_INVALID, "%.3g samples are too many", per);
        gp_py_raise(&err);
        goto done;
    }
    long n = (long)llround(per) + 1;
    n = n < 2 ? 2 : n;
    long k0;
    long np = gp_det_poincare_range(T, t0, t1, &k0);
    long nmax = n > np ? n : np;
    tb = malloc((size_t)(nmax > 0 ? nmax : 1) * sizeof *tb);
    sb = malloc((size_t)(nmax > 0 ? nmax : 1) * sizeof *sb);
    kb = malloc((size_t)(np > 0 ? np : 1) * sizeof *kb);
    if (!tb || !sb || !kb) {
        PyErr_NoMemory();
        goto done;
    }
    Py_BEGIN_ALLOW_THREADS
    st = gp_det_trajectory(m, &fo, t0, t1, s0, n, tb, sb, &err);
    Py_END_ALLOW_THREADS
    if (st != GP_OK || !(hist = states_tuple(tb, sb, n, NULL))) {
        if (st != GP_OK)
            gp_py_raise(&err);
        goto done;
    }
    Py_BEGIN_ALLOW_THREADS
    st = gp_det_poincare(m, &fo, t0, s0, k0, np, tb, sb, &err);
    Py_END_ALLOW_THREADS
    for (long i = 0; i < np; i++)
        kb[i] = k0 + i;
    if (st != GP_OK || !(sect = states_tuple(tb, sb, np, kb))) {
        if (st != GP_OK)
            gp_py_raise(&err);
        goto done;
    }
    result = Py_BuildValue("{s:O,s:O,s:O,s:d,s:d,s:d}", "history", hist, "poincare", sect,
                           "states", at ? at : Py_None, "t0", t0, "t1", t1, "period", T);
done:
    Py_XDECREF(hist), Py_XDECREF(sect), Py_XDECREF(at);
    free(tb), free(sb), free(kb), free(inst);
    gp_case_free(&cs);
    return result;
}

/* ---- basin ------------------------------------------------------------------------------ */

static void basin_capsule_free(PyObject *cap) {
    gp_basin *b = PyCapsule_GetPointer(cap, "gearpi.basin");
    gp_basin_free(b);
    free(b);
}

/* basin(text, name, sets, threads=0, transient=-1, progress=None) */
PyObject *gp_py_basin(PyObject *self, PyObject *args, PyObject *kw) {
    (void)self;
    static char *names[] = {"text", "name", "sets", "threads", "transient", "progress", NULL};
    PyObject *text, *name, *sets, *progress = Py_None;
    int threads = 0, transient = -1;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "SUO|iiO", names, &text, &name, &sets, &threads,
                                     &transient, &progress))
        return NULL;
    gp_case cs;
    if (gp_py_case(text, name, sets, &cs))
        return NULL;
    gp_basin_opts o;
    gp_case_basin_setup(&cs, &o);
    o.threads = threads;
    if (transient >= 0)
        o.transient = transient;
    gp_basin *b = calloc(1, sizeof *b);
    if (!b) {
        gp_case_free(&cs);
        return PyErr_NoMemory();
    }
    gp_py_control ctl;
    gp_py_control_init(&ctl, progress, "basin");
    gp_progress prog = {gp_py_control_progress, &ctl};
    gp_error err;
    gp_error_clear(&err);
    gp_py_control_release(&ctl);
    gp_status st = gp_basin_compute(&cs.model, &o, &prog, b, &err);
    gp_py_control_acquire(&ctl);
    gp_case_free(&cs);
    if (st != GP_OK || ctl.exc_type) { /* a Python exception first, even at the end */
        if (st == GP_OK)
            gp_basin_free(b);
        free(b);
        if (gp_py_control_raise(&ctl))
            return NULL;
        return gp_py_raise(&err);
    }
    PyObject *cap = PyCapsule_New(b, "gearpi.basin", basin_capsule_free);
    if (!cap) {
        gp_basin_free(b);
        free(b);
        return NULL;
    }
    PyObject *att = PyList_New(b->n_attractors);
    for (int i = 0; att && i < b->n_attractors; i++) {
        const gp_attractor *a = &b->attractors[i];
        PyObject *cyc = PyList_New(a->period);
        for (int k = 0; cyc && k < a->period; k++)
            PyList_SET_ITEM(cyc, k, Py_BuildValue("(dd)", a->cycle[k].x, a->cycle[k].v));
        PyList_SET_ITEM(att, i,
                        Py_BuildValue("{s:i,s:i,s:(dd),s:N,s:l,s:d}", "id", a->id, "period",
                                      a->period, "point", a->point.x, a->point.v, "cycle", cyc,
                                      "count", a->count, "fraction", a->fraction));
    }
    npy_intp nx = b->nx, nv = b->nv, map[2] = {b->nv, b->nx};
    PyObject *r = att ? Py_BuildValue("{s:N,s:N,s:N,s:N,s:d,s:d,s:l,s:l,s:l,s:s,s:d}", "x",
                                      gp_py_view(cap, b->x, 1, &nx), "v",
                                      gp_py_view(cap, b->v, 1, &nv), "map",
                                      gp_py_view_int(cap, b->map, 2, map), "attractors", att,
                                      "t0", b->t0, "period", b->period, "unsettled",
                                      b->unsettled, "escaped", b->escaped, "failed", b->failed,
                                      "failure", b->failure, "mean_periods", b->mean_periods)
                      : NULL;
    Py_DECREF(cap);
    return r;
}
