/* The point loop of gearpi sweep (sweep_mpi.h): a master-worker work queue over MPI
 * (MPI-3.1 standard, point-to-point: MPI_Isend/Irecv/Iprobe; Gropp, Lusk & Skjellum,
 * "Using MPI", ch. 3, the self-scheduling pattern). Rank 0 keeps the queue, computes
 * points itself and serves the workers from its computation's progress callback; workers
 * ask for a point, compute it, send its record (or its failure: status and message) and ask
 * again. Waiting is by polling with a 1 ms sleep, so that idle ranks leave the cores to the
 * working ones (the machine may be oversubscribed). Without GP_HAVE_MPI, or with one process, the loop is serial. A record
 * depends only on the point's case and attractors, so any distribution gives the same
 * bits. */
#include "cli/sweep_mpi.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifdef GP_HAVE_MPI
#include <mpi.h>
#endif

/* the task message: index, number of attractors, then per attractor period, x[8], v[8] */
#define TASK_LEN (2 + GP_SWEEP_MAX_ATTRACTORS * (1 + 2 * GP_DET_MAX_ORDER))
/* the result message: index, code (0 ok, 1 failed, 2 interrupted), cost, the gp_status of
 * a failure (its message follows with TAG_ERROR), record */
#define RESULT_LEN (4 + GP_SWEEP_REC_COUNT)
enum { TAG_RESULT = 1, TAG_TASK = 2, TAG_ERROR = 3 };

int gp_sweep_mpi_available(void) {
#ifdef GP_HAVE_MPI
    return 1;
#else
    return 0;
#endif
}

int gp_sweep_mpi_begin(int *argc, char ***argv, int *rank, int *size) {
    *rank = 0;
    *size = 1;
#ifdef GP_HAVE_MPI
    const char *ws = getenv("OMPI_COMM_WORLD_SIZE");
    if (!ws)
        ws = getenv("PMI_SIZE");
    if (!ws || atoi(ws) < 2)
        return 0; /* not launched by mpirun with several processes: no MPI at all */
    if (MPI_Init(argc, argv) != MPI_SUCCESS) {
        fprintf(stderr, "gearpi sweep: MPI_Init failed\n");
        return -1;
    }
    MPI_Comm_rank(MPI_COMM_WORLD, rank);
    MPI_Comm_size(MPI_COMM_WORLD, size);
#else
    (void)argc;
    (void)argv;
#endif
    return 0;
}

void gp_sweep_mpi_end(void) {
#ifdef GP_HAVE_MPI
    int started = 0, finished = 0;
    MPI_Initialized(&started);
    MPI_Finalized(&finished);
    if (started && !finished)
        MPI_Finalize();
#endif
}

#ifdef GP_HAVE_MPI
static void nap(void) {
    struct timespec ts = {0, 1000000L};
    nanosleep(&ts, NULL);
}

static void pack_task(double *m, long index, const gp_sweep_attractors *att) {
    memset(m, 0, TASK_LEN * sizeof *m);
    m[0] = (double)index;
    m[1] = att ? att->n : 0;
    for (int k = 0; att && k < att->n; k++) {
        double *a = m + 2 + k * (1 + 2 * GP_DET_MAX_ORDER);
        a[0] = att->a[k].period;
        for (int i = 0; i < GP_DET_MAX_ORDER; i++) {
            a[1 + i] = att->a[k].cycle[i].x;
            a[1 + GP_DET_MAX_ORDER + i] = att->a[k].cycle[i].v;
        }
    }
}

static void unpack_task(const double *m, long *index, gp_sweep_attractors *att) {
    memset(att, 0, sizeof *att);
    *index = (long)m[0];
    att->n = (int)m[1];
    for (int k = 0; k < att->n && k < GP_SWEEP_MAX_ATTRACTORS; k++) {
        const double *a = m + 2 + k * (1 + 2 * GP_DET_MAX_ORDER);
        att->a[k].period = (int)a[0];
        for (int i = 0; i < GP_DET_MAX_ORDER; i++) {
            att->a[k].cycle[i].x = a[1 + i];
            att->a[k].cycle[i].v = a[1 + GP_DET_MAX_ORDER + i];
            att->a[k].cycle[i].stuck = 0;
        }
    }
}

/* Blocking receive that sleeps instead of spinning. */
static void recv_polled(void *buf, int count, MPI_Datatype type, int source, int tag,
                        MPI_Status *status) {
    MPI_Request req;
    MPI_Irecv(buf, count, type, source, tag, MPI_COMM_WORLD, &req);
    int done = 0;
    for (;;) {
        MPI_Test(&req, &done, status);
        if (done)
            return;
        nap();
    }
}

static void send_polled(const void *buf, int count, MPI_Datatype type, int dest, int tag) {
    MPI_Request req;
    MPI_Isend(buf, count, type, dest, tag, MPI_COMM_WORLD, &req);
    int done = 0;
    while (MPI_Test(&req, &done, MPI_STATUS_IGNORE), !done)
        nap();
}
#endif

/* The state of rank 0's queue. */
typedef struct master {
    const gp_sweep_runner *r;
    const long *todo;
    long n_todo, next, limit;
    int size, active;  /* workers not yet stopped */
    int stopping;      /* no more tasks (signal, error or limit) */
    long stored;
    gp_status first;   /* first failure */
    gp_error *err;
} master;

static int take(master *m, long *index) {
    if (m->stopping || m->next >= m->n_todo || (m->limit > 0 && m->next >= m->limit))
        return 0;
    *index = m->todo[m->next++];
    return 1;
}

static void failed(master *m, gp_status st, const gp_error *e) {
    if (m->first == GP_OK) {
        m->first = st;
        if (m->err && e && e != m->err)
            *m->err = *e;
    }
    m->stopping = 1;
}

/* Serve the workers that have sent something (rank 0). */
static void serve(master *m) {
#ifdef GP_HAVE_MPI
    if (m->size < 2)
        return;
    if (m->r->stop(m->r->ctx))
        m->stopping = 1;
    for (;;) {
        int flag = 0;
        MPI_Status status;
        MPI_Iprobe(MPI_ANY_SOURCE, TAG_RESULT, MPI_COMM_WORLD, &flag, &status);
        if (!flag)
            return;
        int src = status.MPI_SOURCE;
        double res[RESULT_LEN];
        MPI_Recv(res, RESULT_LEN, MPI_DOUBLE, src, TAG_RESULT, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        long index = (long)res[0];
        int code = (int)res[1];
        if (index >= 0 && (code == 0 || code == 1)) {
            char message[GP_ERROR_MESSAGE_MAX] = "";
            gp_status pst = GP_OK;
            if (code == 1) {
                MPI_Recv(message, GP_ERROR_MESSAGE_MAX, MPI_CHAR, src, TAG_ERROR,
                         MPI_COMM_WORLD, MPI_STATUS_IGNORE);
                message[GP_ERROR_MESSAGE_MAX - 1] = '\0';
                int c = (int)res[3];
                pst = c > GP_OK && c < GP_STATUS_COUNT ? (gp_status)c : GP_ERR_NUMERIC;
            }
            gp_error e;
            gp_error_clear(&e);
            gp_status st = m->r->store(m->r->ctx, index, pst, message, res + 4, res[2], src, &e);
            if (st != GP_OK)
                failed(m, st, &e);
            else
                m->stored++;
        } else if (index >= 0) {
            m->stopping = 1; /* the worker was interrupted */
            if (m->first == GP_OK)
                m->first = GP_ERR_INTERRUPTED;
        }
        double task[TASK_LEN];
        long next;
        if (take(m, &next)) {
            gp_sweep_attractors att;
            m->r->attractors(m->r->ctx, next, &att);
            pack_task(task, next, &att);
        } else {
            pack_task(task, -1, NULL);
            m->active--;
        }
        MPI_Send(task, TASK_LEN, MPI_DOUBLE, src, TAG_TASK, MPI_COMM_WORLD);
    }
#else
    (void)m;
#endif
}

static int poll_master(void *ctx, long done, long total, double t, double mass) {
    (void)done, (void)total, (void)t, (void)mass;
    master *m = ctx;
    serve(m);
    return m->r->stop(m->r->ctx);
}

#ifdef GP_HAVE_MPI
static int poll_worker(void *ctx, long done, long total, double t, double mass) {
    (void)done, (void)total, (void)t, (void)mass;
    const gp_sweep_runner *r = ctx;
    return r->stop(r->ctx);
}

static void worker(const gp_sweep_runner *r) {
    double res[RESULT_LEN], task[TASK_LEN];
    memset(res, 0, sizeof res);
    res[0] = -1; /* the first message only asks for a point */
    gp_progress poll = {poll_worker, (void *)r};
    gp_error e;
    gp_error_clear(&e);
    for (;;) {
        send_polled(res, RESULT_LEN, MPI_DOUBLE, 0, TAG_RESULT);
        if (res[0] >= 0 && res[1] == 1) /* the error text follows its result */
            send_polled(e.message, GP_ERROR_MESSAGE_MAX, MPI_CHAR, 0, TAG_ERROR);
        recv_polled(task, TASK_LEN, MPI_DOUBLE, 0, TAG_TASK, MPI_STATUS_IGNORE);
        long index;
        gp_sweep_attractors att;
        unpack_task(task, &index, &att);
        if (index < 0)
            return;
        gp_error_clear(&e);
        double cost = 0;
        gp_status st = r->compute(r->ctx, index, &att, &poll, res + 4, &cost, &e);
        res[0] = (double)index;
        res[1] = st == GP_OK ? 0 : (st == GP_ERR_INTERRUPTED ? 2 : 1);
        res[2] = cost;
        res[3] = (double)st;
    }
}
#endif

gp_status gp_sweep_mpi_run(const gp_sweep_runner *r, const long *todo, long n_todo,
                           long max_points, int master_computes, int rank, int size,
                           long *computed, gp_error *err) {
    if (computed)
        *computed = 0;
#ifdef GP_HAVE_MPI
    if (rank != 0) {
        worker(r);
        return GP_OK;
    }
#else
    (void)rank;
#endif
    master m = {r, todo, n_todo, 0, max_points, size, size - 1, 0, 0, GP_OK, err};
    gp_progress poll = {poll_master, &m};
    long index;
    while ((master_computes || size < 2) && take(&m, &index)) {
        if (r->stop(r->ctx)) {
            m.stopping = 1;
            m.first = m.first == GP_OK ? GP_ERR_INTERRUPTED : m.first;
            break;
        }
        gp_sweep_attractors att;
        r->attractors(r->ctx, index, &att);
        double rec[GP_SWEEP_REC_COUNT], cost = 0;
        gp_error e;
        gp_error_clear(&e);
        gp_status st = r->compute(r->ctx, index, &att, &poll, rec, &cost, &e);
        if (st != GP_ERR_INTERRUPTED) {
            gp_error se;
            gp_error_clear(&se);
            st = r->store(r->ctx, index, st, st == GP_OK ? "" : e.message, rec, cost, 0, &se);
            if (st != GP_OK)
                e = se;
        }
        if (st == GP_OK)
            m.stored++;
        else
            failed(&m, st, &e);
        serve(&m);
    }
    if (r->stop(r->ctx) && m.first == GP_OK && m.next < n_todo)
        m.first = GP_ERR_INTERRUPTED;
#ifdef GP_HAVE_MPI
    while (m.active > 0) { /* also the whole queue when rank 0 does not compute */
        serve(&m);
        if (m.active > 0)
            nap();
    }
#endif
    if (computed)
        *computed = m.stored;
    if (m.first == GP_ERR_INTERRUPTED && err && err->status == GP_OK)
        gp_error_set(err, GP_ERR_INTERRUPTED, "sweep interrupted");
    return m.first;
}
