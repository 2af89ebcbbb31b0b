/* solver_internal.h - the pieces of the solver: stepper type table, workspace, control. */
#ifndef HUMPDYN_SOLVER_INTERNAL_H
#define HUMPDYN_SOLVER_INTERNAL_H

#include <stddef.h>

#include "humpdyn/solver.h"

#define HD_MAX_STAGES 16 /* dop853 with its three dense-output stages */
#define HD_MAX_DENSE 8   /* dense-output coefficient vectors */

/* A stepper: one explicit Runge-Kutta method. */
struct hd_step_type {
  const char *name;
  int order;     /* order of the propagated solution */
  int err_order; /* step-size exponent 1/(err_order+1) */
  int adaptive;  /* has an embedded error estimate */
  /* One step (t, x) -> (t+h, x1) with f0 = f(t, x) given; writes f1 = f(t+h, x1).
   * Returns the weighted RMS error norm (0 for fixed-step methods). Leaves the stage
   * data in the workspace for dense(). */
  double (*step)(hd_solver *s, double t, double h, const double *x, const double *f0,
                 double *x1, double *f1);
  /* Dense output at t0 + theta h of the last step taken. */
  void (*dense)(hd_solver *s, double theta, double *xout);
};

struct hd_solver {
  hd_solver_config cfg;
  const hd_step_type *type;
  size_t dim;
  double *mem;               /* one allocation for everything below */
  double *k[HD_MAX_STAGES];  /* stage derivatives */
  double *rc[HD_MAX_DENSE];  /* dense-output coefficients */
  double *ytmp;              /* stage argument */
  double *xa, *xb, *fa, *fb; /* driver: state/derivative at step start and end */
  double *xs, *fs;           /* driver: saved copies for event re-steps */
  double *ev;                /* driver: event-location scratch */
  /* last step, for dense output */
  double st_t0, st_h;
  const double *st_x0, *st_x1, *st_f0, *st_f1;
  int dense_ready;
  /* current problem */
  const hd_ode *ode;
  unsigned mode;  /* frozen mode of the current step */
  int true_mode;  /* 1: evaluate the mode from the guards at each stage (rk4) */
  double h;       /* adaptive step proposal, 0 = none yet */
  hd_solver_stats stats;
};

/* f = rhs(t, x) in the current mode (or the true mode at x when s->true_mode). */
void hd_solver_rhs(hd_solver *s, double t, const double *x, double *f);

/* Mode bits of the guards at (t, x): bit i set iff g_i < 0. */
unsigned hd_solver_mode_at(const hd_solver *s, double t, const double *x);

/* Weighted RMS norm of e with scale atol + rtol max(|a|, |b|). */
double hd_solver_err_norm(const hd_solver *s, const double *e, const double *a, const double *b);

/* The cubic Hermite interpolant through (x0, f0) and (x1, f1) over a step of length h, at
 * the fraction th in [0, 1]: n values into out. */
static inline void hd_hermite3(size_t n, double h, const double *x0, const double *f0,
                               const double *x1, const double *f1, double th, double *out) {
  const double u = 1.0 - th;
  const double h00 = u * u * (1.0 + 2.0 * th), h01 = th * th * (3.0 - 2.0 * th);
  const double h10 = th * u * u, h11 = -th * th * u;
  for (size_t i = 0; i < n; ++i)
    out[i] = h00 * x0[i] + h01 * x1[i] + h * (h10 * f0[i] + h11 * f1[i]);
}

extern const hd_step_type hd_rk4_type;
extern const hd_step_type hd_dopri5_type;
extern const hd_step_type hd_dop853_type;

#endif
