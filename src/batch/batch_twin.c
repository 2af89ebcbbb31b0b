/*
 * batch_twin.c - the scalar reference twin of the batched engine (docs/design.md "Twins"): the
 * batched methods as ordinary hd_solver stepper types, so that hd_trajectory_run runs
 * one lane with the same fixed-step method, the same steps and the same kink treatment
 * through the plain code path (hd_vehicle_rhs, libm pow, the driver's event location).
 *
 * One step with the tableau (a, b) of batch_kernel.c, f0 = f(t, x) given:
 *   k_0 = f0,  k_s = f(x + h sum_{j<s} a_sj k_j),  x1 = x + h sum_s b_s k_s,  f1 = f(x1).
 * The methods are autonomous here (the coupled model is, between stops), so the stage
 * times are passed as t (the model ignores them). Dense output: the cubic Hermite
 * interpolant of (x0, f0, x1, f1), the same one the batched engine uses to locate a
 * guard crossing inside a step; the driver's segment_fixed places the steps (round(d/h)
 * equal steps per smooth segment) and, with locate_events, splits a step at a located
 * crossing, as the batched engine does lane by lane.
 */
#include <string.h>

#include "batch_internal.h"
#include "humpdyn/batch.h"
#include "humpdyn/status.h"
#include "solver/solver_internal.h"

static double twin_step(hd_solver *s, int method, double t, double h, const double *x,
                        const double *f0, double *x1, double *f1) {
  const hd_bk_tableau *tb = hd_bk_tableau_get(method);
  const size_t n = s->dim;
  double *y = s->ytmp;
  memcpy(s->k[0], f0, n * sizeof *f0);
  for (int st = 1; st < tb->stages; ++st) {
    double c = 0.0; /* the stage's node c = sum_j a[st][j]: its time t + c h */
    for (int j = 0; j < st; ++j)
      c += tb->a[st][j];
    for (size_t i = 0; i < n; ++i) {
      double acc = 0.0;
      for (int j = 0; j < st; ++j)
        acc += tb->a[st][j] * s->k[j][i];
      y[i] = x[i] + h * acc;
    }
    hd_solver_rhs(s, t + c * h, y, s->k[st]);
  }
  for (size_t i = 0; i < n; ++i) {
    double acc = 0.0;
    for (int j = 0; j < tb->stages; ++j)
      acc += tb->b[j] * s->k[j][i];
    x1[i] = x[i] + h * acc;
  }
  hd_solver_rhs(s, t + h, x1, f1);
  return 0.0;
}

/* Cubic Hermite on [t0, t0 + h] (as rk4.c). */
static void twin_dense(hd_solver *s, double th, double *out) {
  const double h = s->st_h, u = 1.0 - th;
  const double h00 = u * u * (1.0 + 2.0 * th), h01 = th * th * (3.0 - 2.0 * th);
  const double h10 = th * u * u, h11 = -th * th * u;
  for (size_t i = 0; i < s->dim; ++i)
    out[i] = h00 * s->st_x0[i] + h01 * s->st_x1[i] + h * (h10 * s->st_f0[i] + h11 * s->st_f1[i]);
}

static double step_dp8(hd_solver *s, double t, double h, const double *x, const double *f0,
                       double *x1, double *f1) {
  return twin_step(s, HD_BATCH_DP8, t, h, x, f0, x1, f1);
}
static double step_rk4(hd_solver *s, double t, double h, const double *x, const double *f0,
                       double *x1, double *f1) {
  return twin_step(s, HD_BATCH_RK4, t, h, x, f0, x1, f1);
}
static double step_rk6(hd_solver *s, double t, double h, const double *x, const double *f0,
                       double *x1, double *f1) {
  return twin_step(s, HD_BATCH_RK6, t, h, x, f0, x1, f1);
}
static double step_cv8(hd_solver *s, double t, double h, const double *x, const double *f0,
                       double *x1, double *f1) {
  return twin_step(s, HD_BATCH_CV8, t, h, x, f0, x1, f1);
}

static const hd_step_type twin_types[HD_BATCH_NMETHODS] = {
    {"batch-dp8", 8, 0, 0, step_dp8, twin_dense},
    {"batch-rk4", 4, 0, 0, step_rk4, twin_dense},
    {"batch-rk6", 6, 0, 0, step_rk6, twin_dense},
    {"batch-cv8", 8, 0, 0, step_cv8, twin_dense},
};

const hd_step_type *hd_batch_twin_method(int method) {
  if (method < 0 || method >= HD_BATCH_NMETHODS)
    return NULL;
  return &twin_types[method];
}

int hd_batch_twin_config(const hd_batch_config *cfg, hd_solver_config *sc) {
  if (!cfg || !sc || !hd_batch_twin_method(cfg->method) || cfg->steps_per_period < 1)
    return HD_EINVAL;
  hd_solver_config_default(sc);
  sc->method = hd_batch_twin_method(cfg->method);
  sc->steps_per_period = cfg->steps_per_period;
  sc->locate_events = cfg->locate_kinks ? 1 : 0;
  return HD_OK;
}

int hd_batch_twin_config_lane(const hd_batch_config *cfg, const hd_model *m, hd_solver_config *sc) {
  int rc = hd_batch_twin_config(cfg, sc);
  if (rc != HD_OK)
    return rc;
  int n = m ? hd_batch_lane_steps(cfg, m) : 0;
  if (n < 1)
    return HD_EINVAL;
  sc->steps_per_period = n;
  return HD_OK;
}

const char *hd_batch_method_name(int method, int *stages) {
  const hd_bk_tableau *tb = hd_bk_tableau_get(method);
  if (!tb)
    return NULL;
  if (stages)
    *stages = tb->stages;
  return tb->name;
}
