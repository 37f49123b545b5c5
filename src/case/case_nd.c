/* The d-dimensional part of a case (gp_case_nd, case.h; docs/MODELS.md §8): the axis and
 * the name of each state coordinate, and the counts of its list keys. */
#include <stdio.h>
#include <string.h>

#include "gearpi/case.h"
#include "gearpi/det_nd.h"
#include "gearpi/nd.h"
#include "gearpi/nd_ou.h"
#include "gearpi/nd_train.h"
#include "gearpi/nd_run.h"
#include "gearpi/mc.h"
#include "gearpi/mc_nd.h"
#include "gearpi/model.h"

int gp_case_is_nd(const gp_case *c) {
    return c && (gp_model_is_nd(&c->model) || c->nd.ou);
}

const gp_axis *gp_case_nd_axis(const gp_case *c, int a) {
    if (!c || a < 0 || a >= c->nd.d)
        return NULL;
    if (c->nd.ou) /* (x, v, eta) */
        return a == 0 ? &c->grid.x : a == 1 ? &c->grid.v : &c->nd.eta;
    int N = c->nd.dof;
    return a < N ? &c->nd.x[a] : &c->nd.v[a - N];
}

const char *gp_case_nd_coord(const gp_case *c, int a, char *buf, size_t n) {
    if (!c || a < 0 || a >= c->nd.d || !buf || n == 0)
        return NULL;
    if (c->nd.ou) {
        snprintf(buf, n, "%s", a == 0 ? "x" : a == 1 ? "v" : "eta");
        return buf;
    }
    int N = c->nd.dof;
    snprintf(buf, n, "%c%d", a < N ? 'x' : 'v', ((a < N ? a : a - N) + 1) % 100);
    return buf;
}

int gp_case_list_items(const gp_case *c, const gp_case_key *k) {
    if (!c || !k)
        return 0;
    if (!gp_case_is_nd(c))
        return k->items;
    int N = c->nd.dof;
    if (!strcmp(k->section, "initial"))
        return c->nd.d;
    if (!gp_model_is_nd(&c->model))
        return k->items;
    if (!strcmp(k->key, "f"))
        return N;
    if (!strcmp(k->key, "C") || !strcmp(k->key, "K") || !strcmp(k->key, "D"))
        return N * N;
    return k->items;
}

/* The plane model's mesh force as a gp_nd_mesh_force_fn (ctx: the gp_model). */
static double plane_force(const void *ctx, int which, double t, double x) {
    (void)which;
    return gp_model_mesh_force(ctx, t, x);
}

int gp_case_nd_meshes(const gp_case *c, gp_nd_mesh *m) {
    if (!c || !gp_case_is_nd(c))
        return 0;
    if (c->nd.ou && c->model.type != GP_MODEL_RATTLE) {
        memset(m, 0, sizeof *m);
        snprintf(m->name, sizeof m->name, "mesh");
        m->x_axis = 0;
        m->v_axis = 1;
        m->coast = gp_model_coast(&c->model);
        m->force = plane_force;
        m->force_ctx = &c->model;
        return 1;
    }
    if ((int)c->model.type == (int)GP_MODEL_TWO_STAGE) {
        for (int i = 0; i < 2; i++) {
            memset(&m[i], 0, sizeof m[i]);
            snprintf(m[i].name, sizeof m[i].name, "mesh%d", i + 1);
            m[i].x_axis = i; /* (x1, x2, v1, v2) */
            m[i].v_axis = 2 + i;
            m[i].coast = 1.0;
            m[i].force = gp_nd_train_mesh_force;
            m[i].force_ctx = &c->nd.train;
            m[i].which = i + 1;
        }
        return 2;
    }
    return 0;
}

double gp_case_nd_rate_window(const gp_case *c) {
    return c->mc.rate_window > 0 ? c->mc.rate_window
                                 : gp_model_period(&c->model) / GP_MC_RATE_WINDOW_PARTS_DEFAULT;
}

gp_status gp_case_nd_pi_setup(const gp_case *c, gp_nd_problem *pb, gp_error *err) {
    memset(pb, 0, sizeof *pb);
    if (!c || !gp_case_is_nd(c))
        return gp_error_set(err, GP_ERR_INVALID, "the case's model is not d-dimensional");
    int d = c->nd.d;
    if (d > GP_ND_MAX_DIM)
        return gp_error_set(err, GP_ERR_INVALID, "d = %d is more than the engine's %d", d,
                            GP_ND_MAX_DIM);
    gp_status st;
    if (c->nd.ou) { /* the kick's context is the case's (it must outlive the run) */
        gp_nd_ou_load k;
        st = gp_nd_ou_load_model(&pb->split, &k, &c->model, c->grid.x.lo, c->grid.x.hi,
                                 c->nd.lambda, c->noise.D, err);
        pb->split.kick_ctx[1] = (void *)&c->nd.ou_load;
        pb->nonlinear = 1;
    } else if ((int)c->model.type == (int)GP_MODEL_TWO_STAGE) {
        st = gp_nd_train_model(&pb->split, NULL, &c->nd.train, err);
        pb->nonlinear = 1;
    } else {
        st = gp_nd_linear_dof(&pb->model, c->nd.dof, c->nd.C, c->nd.K, c->nd.f, c->nd.D, err);
    }
    if (st != GP_OK)
        return st;
    double lo[GP_ND_MAX_DIM], hi[GP_ND_MAX_DIM];
    int n[GP_ND_MAX_DIM];
    for (int a = 0; a < d; a++) {
        const gp_axis *ax = gp_case_nd_axis(c, a);
        lo[a] = ax->lo;
        hi[a] = ax->hi;
        n[a] = ax->cells + 1;
        gp_case_nd_coord(c, a, pb->coord[a], sizeof pb->coord[a]);
        pb->mean0[a] = c->nd.mean[a];
        pb->cov0[a * d + a] = c->nd.var[a];
    }
    if ((st = gp_nd_grid_init(&pb->grid, d, lo, hi, n, err)) != GP_OK)
        return st;
    pb->t0 = c->time.start;
    pb->h = c->time.dt;
    pb->n_times = c->time.n_output;
    pb->times = c->time.output;
    pb->keep_density = !c->nd.marginals_only;
    pb->extrapolate = c->pi.extrapolate;
    pb->n_meshes = gp_case_nd_meshes(c, pb->mesh);
    /* the window of the mean rates per mesh, the Monte Carlo's (gp_case_nd_mc_setup) */
    pb->rate_window = pb->n_meshes > 0 ? gp_case_nd_rate_window(c) : 0.0;
    return GP_OK;
}

gp_status gp_case_nd_mc_setup(const gp_case *c, gp_mc_nd_problem *pb, gp_error *err) {
    memset(pb, 0, sizeof *pb);
    if (!c || !gp_case_is_nd(c))
        return gp_error_set(err, GP_ERR_INVALID, "the case's model is not d-dimensional");
    int N = c->nd.dof, d = c->nd.d;
    if (N > GP_MC_ND_MAX_DOF)
        return gp_error_set(err, GP_ERR_INVALID, "dof = %d is more than %d", N, GP_MC_ND_MAX_DOF);
    pb->dof = N;
    if (c->nd.ou) { /* x'' + c x' + F(t, x) = eta: the kick at fixed x, eta in the OU step */
        pb->C[0] = c->nd.ou_load.kick.c;
        pb->kick[0] = gp_nd_pair_kick_v;
        pb->kick_ctx[0] = (void *)&c->nd.ou_load.kick;
        pb->ou_lambda = c->nd.lambda;
        pb->ou_D = c->noise.D;
        if (gp_nd_pair_has_meshes(&c->nd.ou_load.kick)) { /* load - kappa g(x), mesh[0] */
            pb->mesh_coef[0] = 1.0;
            pb->integral = gp_nd_pair_integral;
            pb->integral_ctx = (void *)&c->nd.ou_load.kick;
        }
    } else if ((int)c->model.type == (int)GP_MODEL_TWO_STAGE) {
        gp_nd_split_model m;
        gp_status st = gp_nd_train_model(&m, pb->C, &c->nd.train, err);
        if (st != GP_OK)
            return st;
        memcpy(pb->D, c->nd.D, sizeof(double) * 4);
        pb->kick[0] = gp_nd_train_kick_v1;
        pb->kick[1] = gp_nd_train_kick_v2;
        pb->kick_ctx[0] = pb->kick_ctx[1] = (void *)&c->nd.train;
        /* the kicks of gp_nd_train_integral on the meshes mesh[0], mesh[1] */
        const gp_nd_train *p = &c->nd.train;
        pb->mesh_coef[0 * 2 + 0] = 1.0;
        pb->mesh_coef[0 * 2 + 1] = -p->mu1 * p->nu * p->nu;
        pb->mesh_coef[1 * 2 + 0] = -p->mu2;
        pb->mesh_coef[1 * 2 + 1] = p->nu * p->nu;
        pb->integral = gp_nd_train_integral;
        pb->integral_ctx = (void *)p;
    } else {
        memcpy(pb->C, c->nd.C, sizeof(double) * (size_t)(N * N));
        memcpy(pb->K, c->nd.K, sizeof(double) * (size_t)(N * N));
        memcpy(pb->D, c->nd.D, sizeof(double) * (size_t)(N * N));
        memcpy(pb->f, c->nd.f, sizeof(double) * (size_t)N);
    }
    for (int a = 0; a < d; a++) {
        const gp_axis *ax = gp_case_nd_axis(c, a);
        pb->mean0[a] = c->nd.mean[a];
        pb->var0[a] = c->nd.var[a];
        pb->n[a] = ax->cells + 1;
        pb->lo[a] = ax->lo;
        pb->hi[a] = ax->hi;
        gp_case_nd_coord(c, a, pb->coord[a], sizeof pb->coord[a]);
    }
    pb->t0 = c->time.start;
    pb->dt = c->mc.dt;
    pb->n_times = c->time.n_output;
    pb->times = c->time.output;
    pb->samples = c->mc.samples;
    pb->seed = c->mc.seed;
    pb->n_meshes = gp_case_nd_meshes(c, pb->mesh);
    pb->rate_window = gp_case_nd_rate_window(c);
    return GP_OK;
}

gp_status gp_case_det_nd(const gp_case *c, gp_det_nd *m, gp_error *err) {
    memset(m, 0, sizeof *m);
    if (!c || !gp_case_is_nd(c))
        return gp_error_set(err, GP_ERR_INVALID, "the case's model is not d-dimensional");
    if (c->nd.d > GP_LYAP_MAX_DIM)
        return gp_error_set(err, GP_ERR_UNSUPPORTED, "the deterministic response takes d <= %d "
                            "(this case has d = %d)", GP_LYAP_MAX_DIM, c->nd.d);
    if (c->nd.ou)
        return gp_det_nd_ou(m, &c->model, c->nd.lambda, err);
    if ((int)c->model.type == (int)GP_MODEL_TWO_STAGE)
        return gp_det_nd_train(m, &c->nd.train, err);
    return gp_det_nd_linear(m, c->nd.dof, c->nd.C, c->nd.K, c->nd.f, err);
}
