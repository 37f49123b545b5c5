/* gearpi._gearpi.pi and .mc: the runs of `gearpi pi` and `gearpi mc` on the same library
 * calls (case -> engine options, gp_pi_run / gp_mc_run, the steady start, checkpoints), so
 * that the results are the program's bit for bit. The GIL is released during the run; the
 * run control (run.h) calls gp_py_control_progress after every unit of work, which
 * reacquires the GIL only on the thread that holds the run, at most every `interval`
 * seconds, to deliver signals (Ctrl-C: KeyboardInterrupt stops the run through the
 * interrupt flag, after a checkpoint if one was asked for) and the Python progress
 * callback. OpenMP's other threads never call into Python. */
#include "ext.h"

#include <math.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "gearpi/checkpoint.h"
#include "gearpi/mc.h"
#include "gearpi/pi.h"
#include "gearpi/steady.h"

/* ---- the run control ------------------------------------------------------------------- */

static double wall_now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void gp_py_control_init(gp_py_control *c, PyObject *callback, const char *stage) {
    memset(c, 0, sizeof *c);
    c->stage = stage;
    c->owner = pthread_self();
    c->callback = callback == Py_None ? NULL : callback;
    c->interval = 0.1;
    c->last = wall_now();
}

void gp_py_control_release(gp_py_control *c) { c->ts = PyEval_SaveThread(); }

void gp_py_control_acquire(gp_py_control *c) {
    PyEval_RestoreThread(c->ts);
    c->ts = NULL;
}

static int report(gp_py_control *c, const char *stage, long done, long total, double t,
                  double mass) {
    if (!pthread_equal(pthread_self(), c->owner) || c->stop)
        return c->stop;
    double now = wall_now();
    if (now - c->last < c->interval && done != total)
        return 0;
    c->last = now;
    PyEval_RestoreThread(c->ts); /* the GIL, briefly */
    if (PyErr_CheckSignals() < 0) { /* Ctrl-C: KeyboardInterrupt, kept for after the run */
        PyErr_Fetch(&c->exc_type, &c->exc_value, &c->exc_tb);
        c->stop = 1;
    } else if (c->callback) {
        PyObject *r = PyObject_CallFunction(c->callback, "slldd", stage, done, total, t, mass);
        if (!r) {
            PyErr_Fetch(&c->exc_type, &c->exc_value, &c->exc_tb);
            c->stop = 1;
        } else {
            int truth = PyObject_IsTrue(r);
            Py_DECREF(r);
            if (truth < 0)
                PyErr_Fetch(&c->exc_type, &c->exc_value, &c->exc_tb);
            if (truth != 0)
                c->stop = 1;
        }
    }
    c->ts = PyEval_SaveThread();
    return c->stop;
}

int gp_py_control_progress(void *ctx, long done, long total, double t, double mass) {
    gp_py_control *c = ctx;
    return report(c, c->stage, done, total, t, mass);
}

/* the steady-state solve before a run: its own stage */
static int steady_progress(void *ctx, long done, long total, double t, double mass) {
    return report(ctx, "steady", done, total, t, mass);
}

int gp_py_control_raise(gp_py_control *c) {
    if (!c->exc_type)
        return 0;
    PyErr_Restore(c->exc_type, c->exc_value, c->exc_tb);
    c->exc_type = c->exc_value = c->exc_tb = NULL;
    return 1;
}

void gp_py_control_clear(gp_py_control *c) {
    Py_CLEAR(c->exc_type);
    Py_CLEAR(c->exc_value);
    Py_CLEAR(c->exc_tb);
}

/* ---- checkpoints ------------------------------------------------------------------------ */

typedef struct checkpointer {
    const char *path;      /* NULL: none */
    const char *case_text; /* the run's canonical case */
    const gp_steady_start *steady; /* pi --steady: what the solve found goes along */
    long written;          /* progress of the last checkpoint written, -1 none */
    int failed;            /* the last write failed */
    gp_error err;          /* its message */
} checkpointer;

static gp_status write_checkpoint(checkpointer *c, gp_checkpoint *ck, long progress) {
    snprintf(ck->version, sizeof ck->version, "%s", GP_VERSION);
    ck->case_text = (char *)c->case_text; /* read only */
    gp_error e;
    gp_error_clear(&e);
    if (gp_checkpoint_write(c->path, ck, &e) != GP_OK) {
        c->failed = 1; /* as the program: the run goes on, the caller is warned */
        c->err = e;
        return GP_OK;
    }
    c->failed = 0;
    c->written = progress;
    return GP_OK;
}

static gp_status pi_checkpoint(void *ctx, const void *state, gp_error *err) {
    (void)err;
    checkpointer *c = ctx;
    const gp_pi_snapshot *s = state;
    gp_checkpoint ck;
    memset(&ck, 0, sizeof ck);
    snprintf(ck.kind, sizeof ck.kind, "pi");
    ck.pi = *s;
    if (c->steady && c->steady->ran)
        gp_steady_start_fill(c->steady, &ck.pi.result.steady);
    return write_checkpoint(c, &ck, s->steps);
}

static gp_status mc_checkpoint(void *ctx, const void *state, gp_error *err) {
    (void)err;
    const gp_mc_snapshot *s = state;
    gp_checkpoint ck;
    memset(&ck, 0, sizeof ck);
    snprintf(ck.kind, sizeof ck.kind, "mc");
    ck.mc = *s;
    return write_checkpoint(ctx, &ck, s->blocks_done);
}

/* ---- the shared arguments --------------------------------------------------------------- */

typedef struct run_args {
    PyObject *text, *name, *sets, *progress;
    PyObject *checkpoint, *resume; /* bytes paths or NULL */
    int threads, steady, times_given;
    long every;
    double interval; /* seconds between calls into Python at most (default 0.1) */
} run_args;

static int fs_or_none(PyObject *o, void *out) {
    if (o == Py_None) {
        *(PyObject **)out = NULL;
        return 1;
    }
    return PyUnicode_FSConverter(o, out);
}

static int parse_run(PyObject *args, PyObject *kw, run_args *a) {
    static char *names[] = {"text", "name", "sets", "progress", "threads", "checkpoint",
                            "checkpoint_every", "resume", "steady", "times_given", "interval",
                            NULL};
    memset(a, 0, sizeof *a);
    a->progress = Py_None;
    a->interval = 0.1;
    return PyArg_ParseTupleAndKeywords(args, kw, "SUO|OiO&lO&ppd", names, &a->text, &a->name,
                                       &a->sets, &a->progress, &a->threads, fs_or_none,
                                       &a->checkpoint, &a->every, fs_or_none, &a->resume,
                                       &a->steady, &a->times_given, &a->interval);
}

static void free_run(run_args *a) {
    Py_XDECREF(a->checkpoint);
    Py_XDECREF(a->resume);
}

/* The checkpoint in a->resume, checked against kind and the case (the program's checks). */
static int read_resume(const run_args *a, const char *kind, const char *case_text,
                       gp_checkpoint *ck) {
    memset(ck, 0, sizeof *ck);
    if (!a->resume)
        return 0;
    const char *path = PyBytes_AS_STRING(a->resume);
    gp_error err;
    gp_error_clear(&err);
    if (gp_checkpoint_read(path, ck, &err) != GP_OK ||
        gp_checkpoint_check(ck, path, kind, GP_VERSION, case_text, &err) != GP_OK) {
        gp_checkpoint_free(ck);
        gp_py_raise(&err);
        return -1;
    }
    return 0;
}

/* The end of a run, GIL held: the result as a Result, or the exception (a Python one that
 * stopped it first, or came at its last report: Ctrl-C at the end is not lost). What the checkpointer saved is told on a stop; the checkpoint file is
 * removed after a complete run, as the program does once it has written the result. */
static PyObject *run_end(gp_py_control *ctl, const checkpointer *cp, gp_status st,
                         const gp_error *err, gp_result *r, const gp_case *cs) {
    if (cp->path && cp->failed)
        PyErr_WarnFormat(PyExc_RuntimeWarning, 1, "gearpi: %s; the run went on without it",
                         cp->err.message);
    if (st == GP_OK && ctl->exc_type) { /* raised at the last report: it still counts */
        gp_result_free(r);
        gp_py_control_raise(ctl);
        return NULL;
    }
    if (st != GP_OK) {
        if (st == GP_ERR_INTERRUPTED && cp->path && cp->written >= 0 && !cp->failed)
            PySys_WriteStderr("gearpi: %s; checkpoint written to %s: resume=\"%s\" continues it\n",
                              err->message, cp->path, cp->path);
        if (gp_py_control_raise(ctl))
            return NULL;
        return gp_py_raise(err);
    }
    gp_py_control_clear(ctl);
    snprintf(r->version, sizeof r->version, "%s", GP_VERSION);
    snprintf(r->noise_given, sizeof r->noise_given, "%s",
             cs->noise.given == GP_NOISE_GIVEN_S0 ? "S0" : "D");
    r->noise_given_value = cs->noise.given_value;
    r->case_text = cs->text ? strdup(cs->text) : NULL;
    if (cs->text && !r->case_text) {
        gp_result_free(r);
        return PyErr_NoMemory();
    }
    if (cp->path && access(cp->path, F_OK) == 0 && unlink(cp->path) != 0)
        PyErr_WarnFormat(PyExc_RuntimeWarning, 1, "gearpi: cannot remove the checkpoint %s",
                         cp->path);
    return gp_py_result_new(r);
}

/* ---- pi --------------------------------------------------------------------------------- */

#define STAGE "pi"
PyObject *gp_py_pi(PyObject *self, PyObject *args, PyObject *kw) {
    (void)self;
    run_args a;
    if (!parse_run(args, kw, &a))
        return NULL;
    gp_case cs;
    if (gp_py_case(a.text, a.name, a.sets, &cs)) {
        free_run(&a);
        return NULL;
    }
    PyObject *out_obj = NULL;
    if (gp_case_is_nd(&cs)) { /* the d-dimensional engine (nd.c) */
        if (a.checkpoint || a.resume) {
            PyErr_SetString(PyExc_NotImplementedError, "checkpoint and resume of a "
                            "d-dimensional run: use the program (gearpi pi --checkpoint)");
        } else {
            gp_py_control ctl;
            gp_py_control_init(&ctl, a.progress, STAGE);
            ctl.interval = a.interval;
            out_obj = gp_py_pi_nd(&cs, a.threads, a.steady, a.times_given, &ctl);
            gp_py_control_clear(&ctl);
        }
        gp_case_free(&cs);
        free_run(&a);
        return out_obj;
    }
    gp_pi_problem pb;
    gp_pi_opts o;
    gp_pi_outputs out;
    gp_case_pi_setup(&cs, &pb, &o);
    gp_case_pi_outputs(&cs, &out);
    o.threads = a.threads;
    const double period = gp_model_period(&cs.model);
    gp_error err;
    gp_error_clear(&err);
    gp_py_control ctl;
    gp_py_control_init(&ctl, a.progress, STAGE);
    ctl.interval = a.interval;
    gp_steady_start *sd = NULL; /* large: on the heap */
    if (a.steady) {
        sd = calloc(1, sizeof *sd);
        if (!sd) {
            PyErr_NoMemory();
            goto done;
        }
        gp_steady_opts so;
        gp_case_steady_opts(&cs, &so);
        if (gp_steady_start_setup(sd, &so, period, o.dt, a.times_given, &out, &err) != GP_OK) {
            gp_py_raise(&err);
            goto done;
        }
        sd->opts.progress = (gp_progress){steady_progress, &ctl};
    }
    gp_checkpoint ck;
    if (read_resume(&a, "pi", cs.text, &ck))
        goto done;
    gp_run_control rc;
    memset(&rc, 0, sizeof rc);
    rc.progress = (gp_progress){gp_py_control_progress, &ctl};
    rc.interrupt = &ctl.stop;
    if (a.resume)
        rc.resume = &ck.pi;
    checkpointer cp = {a.checkpoint ? PyBytes_AS_STRING(a.checkpoint)
                                    : (a.resume ? PyBytes_AS_STRING(a.resume) : NULL),
                       cs.text, sd, -1, 0, {0}};
    if (cp.path) {
        rc.checkpoint = pi_checkpoint;
        rc.checkpoint_ctx = &cp;
        long per_period = (long)llround(period / o.dt);
        rc.checkpoint_every = a.every > 0 ? a.every : (per_period >= 1 ? per_period : 1);
    }
    gp_result r;
    memset(&r, 0, sizeof r);
    double t0 = wall_now();
    gp_py_control_release(&ctl);
    gp_status st = gp_pi_run(&pb, &o, &out, &rc, &r, NULL, &err);
    if (st == GP_OK && sd)
        st = gp_steady_start_record(sd, &r, &err);
    gp_py_control_acquire(&ctl);
    gp_checkpoint_free(&ck);
    if (st != GP_OK)
        gp_result_free(&r);
    else
        r.wall_seconds = wall_now() - t0;
    out_obj = run_end(&ctl, &cp, st, &err, &r, &cs);
done:
    gp_py_control_clear(&ctl);
    free(sd);
    gp_case_free(&cs);
    free_run(&a);
    return out_obj;
}

/* ---- mc --------------------------------------------------------------------------------- */

#undef STAGE
#define STAGE "mc"
PyObject *gp_py_mc(PyObject *self, PyObject *args, PyObject *kw) {
    (void)self;
    run_args a;
    if (!parse_run(args, kw, &a))
        return NULL;
    gp_case cs;
    if (gp_py_case(a.text, a.name, a.sets, &cs)) {
        free_run(&a);
        return NULL;
    }
    PyObject *out_obj = NULL;
    gp_mc_opts o;
    gp_case_mc_setup(&cs, &o);
    o.threads = a.threads;
    gp_error err;
    gp_error_clear(&err);
    gp_py_control ctl;
    gp_py_control_init(&ctl, a.progress, STAGE);
    ctl.interval = a.interval;
    gp_checkpoint ck;
    if (read_resume(&a, "mc", cs.text, &ck))
        goto done;
    gp_run_control rc;
    memset(&rc, 0, sizeof rc);
    rc.progress = (gp_progress){gp_py_control_progress, &ctl};
    rc.interrupt = &ctl.stop;
    if (a.resume)
        rc.resume = &ck.mc;
    checkpointer cp = {a.checkpoint ? PyBytes_AS_STRING(a.checkpoint)
                                    : (a.resume ? PyBytes_AS_STRING(a.resume) : NULL),
                       cs.text, NULL, -1, 0, {0}};
    if (cp.path) { /* the checkpoint holds the reliability counts and survival too (mc.h) */
        rc.checkpoint = mc_checkpoint;
        rc.checkpoint_ctx = &cp;
        rc.checkpoint_every = a.every > 0 ? a.every : 16;
    }
    gp_result r;
    memset(&r, 0, sizeof r);
    double t0 = wall_now();
    gp_py_control_release(&ctl);
    gp_status st = gp_mc_run(&o, &rc, &r, NULL, &err);
    gp_py_control_acquire(&ctl);
    gp_checkpoint_free(&ck);
    if (st == GP_OK)
        r.wall_seconds = wall_now() - t0;
    out_obj = run_end(&ctl, &cp, st, &err, &r, &cs);
done:
    gp_py_control_clear(&ctl);
    gp_case_free(&cs);
    free_run(&a);
    return out_obj;
}
