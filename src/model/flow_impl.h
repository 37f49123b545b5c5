/* Private pieces shared by the model files: the backlash law, the rattle force, the
 * square-wave switch instants, and the per-model flows that gp_model_flow dispatches to.
 * Private to src/model. */
#ifndef GEARPI_MODEL_FLOW_IMPL_H
#define GEARPI_MODEL_FLOW_IMPL_H

#include "gearpi/model.h"
#include "gearpi/ode.h"

/* Dead-zone law g(u) of MODELS.md §2.2: u - 1 (u >= 1), 0 (|u| < 1), u + 1 (u <= -1). */
double gp_backlash(double u);

/* Rattle: f0 + f1 (sin t - alpha cos t), the acceleration at rest (v = 0). */
double gp_rattle_force(const gp_model *m, double t);

/* 1 if the model has square-wave stiffness switches (piecewise, 0 < duty < 1). */
int gp_square_wave_switches(const gp_model *m);

/* The switch instant k T (second = 0) or k T + duty T (second = 1). */
double gp_switch_time(const gp_model *m, double period, long k, int second);

/* Index k of the period [k T, (k + 1) T) that holds t, with the rounding of
 * gp_switch_time. */
long gp_period_index(double t, double period);

/* The square-wave stiffness: kappa1 on [k T, k T + duty T), kappa2 after (piecewise). */
double gp_square_wave_stiffness(const gp_model *m, double t);

/* The square wave's switch instants in (t0, t1] (as gp_model_switch_times). */
int gp_square_wave_switch_times(const gp_model *m, double t0, double t1, double *out,
                                int max);

/* Dead-zone law with the coast-side clearance c (MODELS.md §8.4): u - 1 (u >= 1), 0
 * (-c < u < 1), u + c (u <= -c). c = 1 is gp_backlash. */
double gp_backlash_coast(double u, double c);

/* ---- the excitation of MODELS.md §8.4 (excitation.c) ---- */

/* The period of the case: load_base (at least 1) mesh periods 2 pi / omega. */
double gp_model_case_period(const gp_model *m);

/* The Fourier or table stiffness at t (stiffness_kind != GP_STIFFNESS_OWN). */
double gp_excited_stiffness(const gp_model *m, double t);

/* 1 if the stiffness or the transmission error is a table (its points are switch times). */
int gp_excited_has_breaks(const gp_model *m);

/* The first table breakpoint strictly after (dir > 0) or before (dir < 0) t. */
double gp_excited_next_break(const gp_model *m, double t, int dir);

/* The checks of the excitation fields shared by the smooth and piecewise models (as
 * gp_model_info.check). */
gp_status gp_excitation_check(const gp_model *m, const char **param, gp_error *err);

/* A flow without events: the system sys (dimension 2, y = (x, v)) integrated by the
 * Dormand–Prince pair from t0 to t1 with o's tolerances and budget, into s (free); on
 * failure s is unchanged and the message is prefixed "<model> model flow from t = ...". */
gp_status gp_flow_integrate(const gp_model *m, const gp_ode_system *sys, const gp_flow_opts *o,
                            double t0, double t1, gp_state *s, gp_flow_record *rec,
                            gp_error *err);

/* The flow of a smooth vector field: gp_model_accel integrated by the Dormand–Prince
 * pair without events (a model without guards, e.g. a plug-in's; arguments as
 * gp_model_flow). */
gp_status gp_flow_free(const gp_model *m, const gp_flow_opts *o, double t0, double t1,
                       gp_state *s, gp_flow_record *rec, gp_error *err);

/* The first switch instant strictly after t (dir > 0) or strictly before t (dir < 0);
 * +-INFINITY if the model has none. */
double gp_next_switch(const gp_model *m, double t, int dir);

/* Integrator options for one piece of a flow: tolerances and step limit from o, at most
 * budget steps, h_init as given (0: automatic). */
void gp_flow_ode_opts(const gp_flow_opts *o, long budget, double h_init, gp_ode_opts *out);

/* The flows of the three models (arguments as gp_model_flow; o, s and rec non-NULL,
 * rec zeroed, o->max_steps > 0). */
gp_status gp_flow_smooth(const gp_model *m, const gp_flow_opts *o, double t0, double t1,
                         gp_state *s, gp_flow_record *rec, gp_error *err);
gp_status gp_flow_piecewise(const gp_model *m, const gp_flow_opts *o, double t0, double t1,
                            gp_state *s, gp_flow_record *rec, gp_error *err);
gp_status gp_flow_rattle(const gp_model *m, const gp_flow_opts *o, double t0, double t1,
                         gp_state *s, gp_flow_record *rec, gp_error *err);

/* GP_ERR_STEP "<what>: step budget of N used up at t = .., (x, v) = (..)". */
gp_status gp_flow_budget_error(const char *what, long max_steps, double t, double x, double v,
                               gp_error *err);

#endif
