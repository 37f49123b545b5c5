/* The C extension gearpi._gearpi over the shared library libgearpi (include/gearpi/): the
 * pieces shared by its files. Results are Python objects that own their gp_result; numpy
 * arrays view its buffers with the object as their base (no copies). Errors become Python
 * exceptions with the library's message. Long runs release the GIL; their progress calls
 * back into Python only from the thread that holds the run, briefly (runs.c). */
#ifndef GEARPI_PY_EXT_H
#define GEARPI_PY_EXT_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <signal.h>
#include <pthread.h>

#ifndef GP_PY_MODULE /* module.c imports numpy's C API; the other files use it */
#define NO_IMPORT_ARRAY
#endif
#define PY_ARRAY_UNIQUE_SYMBOL gearpi_ARRAY_API
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

#include "gearpi/case.h"
#include "gearpi/error.h"
#include "gearpi/progress.h"
#include "gearpi/result.h"

#ifndef GP_VERSION
#error "GP_VERSION (the library's version) must be defined"
#endif

/* ---- errors (module.c) ---- */
/* Raise the exception class of err->status (gearpi.CaseError, gearpi.NumericError, ...)
 * with the library's message; returns NULL. */
PyObject *gp_py_raise(const gp_error *err);

/* ---- cases (module.c) ---- */
/* The case of the arguments (text, name, sets): text parsed with the sets ("section.key=value"
 * strings, a sequence) as gp_case_load does, name its file; raises and returns -1 on error.
 * On success c is the caller's: gp_case_free. */
int gp_py_case(PyObject *text, PyObject *name, PyObject *sets, gp_case *c);

/* ---- arrays (module.c) ---- */
/* A read-only numpy array of n doubles (or nd dims) at p, viewing memory owned by base
 * (whose reference the array takes). NULL p: an empty array (copy). */
PyObject *gp_py_view(PyObject *base, double *p, int nd, const npy_intp *dims);
PyObject *gp_py_view_int(PyObject *base, int *p, int nd, const npy_intp *dims);
/* A new array with a copy of n doubles. */
PyObject *gp_py_copy(const double *p, npy_intp n);

/* ---- results (result.c) ---- */
typedef struct {
    PyObject_HEAD
    gp_result r; /* owned */
} gp_py_result;
extern PyTypeObject gp_py_result_type;
/* A new Result that takes r over (r is zeroed). */
PyObject *gp_py_result_new(gp_result *r);
PyObject *gp_py_read_h5(PyObject *self, PyObject *args);

/* ---- run control (runs.c) ---- */
typedef struct gp_py_control {
    pthread_t owner;          /* the thread that holds the run */
    PyThreadState *ts;        /* its state while the GIL is released */
    PyObject *callback;       /* progress(stage, done, total, t, mass) or None (borrowed) */
    const char *stage;        /* "pi", "mc", "basin", ...: the callback's first argument */
    volatile sig_atomic_t stop; /* the run's interrupt flag (run.h) */
    PyObject *exc_type, *exc_value, *exc_tb; /* the exception that stopped the run */
    double last, interval;    /* the last call into Python, seconds between calls */
} gp_py_control;
/* Ready c for a run on this thread (GIL held): callback may be None. */
void gp_py_control_init(gp_py_control *c, PyObject *callback, const char *stage);
/* The gp_progress_fn of a run: c is a gp_py_control. */
int gp_py_control_progress(void *ctx, long done, long total, double t, double mass);
/* Release / reacquire the GIL around the run. */
void gp_py_control_release(gp_py_control *c);
void gp_py_control_acquire(gp_py_control *c);
/* After the run (GIL held): 1 and the saved exception restored if one stopped the run. */
int gp_py_control_raise(gp_py_control *c);
/* Drop a saved exception (GIL held). */
void gp_py_control_clear(gp_py_control *c);

PyObject *gp_py_pi(PyObject *self, PyObject *args, PyObject *kw);
/* pi for a d-dimensional case (nd.c; GIL held on entry and return, released inside): a dict
 * of numpy arrays, or NULL with the exception set. ctl ready (gp_py_control_init). */
PyObject *gp_py_pi_nd(gp_case *cs, int threads, int steady, int times_given,
                      gp_py_control *ctl);
PyObject *gp_py_mc(PyObject *self, PyObject *args, PyObject *kw);
PyObject *gp_py_det(PyObject *self, PyObject *args, PyObject *kw);
PyObject *gp_py_basin(PyObject *self, PyObject *args, PyObject *kw);
PyObject *gp_py_sweep(PyObject *self, PyObject *args, PyObject *kw);
PyObject *gp_py_read_sweep(PyObject *self, PyObject *args);
extern PyTypeObject gp_py_sweep_type;

#endif
