/**
 * @file floquet.h
 * @brief Periodic orbits of the stroboscopic map and their Floquet multipliers
 *        (docs/physics.md §9.1).
 *
 * A period-N orbit is a fixed point x* of P^N, the map from the state at
 * t_k = (k + theta) T to the state N periods later. hd_floquet_model finds it by Newton's
 * method, x <- x - (M - I)^-1 (P^N(x) - x), with the monodromy matrix M = dP^N/dx from the
 * variational equations (hd_monodromy_ode: the saltation matrix at every located guard
 * crossing, the Jacobian of every hump edge's jump), after a transient from the initial
 * state that brings it near an attracting orbit. The multipliers are M's eigenvalues at
 * x*; the orbit is stable when all lie inside the unit circle, and
 * lambda1 = ln|mu1| / (N T) is its largest Lyapunov exponent. Any vehicle class of the
 * model interface (hd_vehicle.cls).
 */
#ifndef HUMPDYN_FLOQUET_H
#define HUMPDYN_FLOQUET_H

#include <stddef.h>

#include "humpdyn/chaos.h"
#include "humpdyn/sim.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Largest period N accepted. */
#define HD_FLOQUET_MAX_PERIOD 64

/** Options of hd_floquet_model. Fill with hd_floquet_opts_default(). */
typedef struct hd_floquet_opts {
  int period;     /**< N, 1 .. HD_FLOQUET_MAX_PERIOD (1) */
  long transient; /**< periods from x0 before Newton starts (500) */
  double theta;   /**< section phase in [0, 1) (0) */
  int max_iter;   /**< Newton iterations (40) */
  double tol;     /**< converged when |P^N(x) - x| <= tol in the scaled norm of the
                         Lyapunov code (hd_vehicle_class.norm_scales: displacements over
                         X = max(H, delta_u/10), velocities over X w_b) (1e-9) */
} hd_floquet_opts;

/** Defaults as documented in hd_floquet_opts. */
void hd_floquet_opts_default(hd_floquet_opts *o);

/** Outcome of hd_floquet_model. */
typedef struct hd_floquet_result {
  int status;      /**< HD_OK; HD_ENOCONV (Newton did not converge: residual says how far);
                         HD_EDIVERGED, HD_EOUTSIDE or a solver error from a run */
  int period;      /**< N */
  size_t n;        /**< state dimension */
  int iterations;  /**< Newton steps taken */
  double residual; /**< |P^N(x) - x| at x, scaled norm (see hd_floquet_opts.tol) */
  double residual_si[HD_LYAP_MAX_DIM]; /**< P^N(x) - x, m and m/s */
  double x[HD_LYAP_MAX_DIM];           /**< the fixed point (left limit at t = (k + theta) T) */
  double t0; /**< s, the section time Newton worked at, (transient + theta) T */
  double mu_re[HD_LYAP_MAX_DIM], mu_im[HD_LYAP_MAX_DIM];   /**< multipliers, by decreasing
                                                            modulus (ties: positive imaginary
                                                            part first) */
  double mu_abs[HD_LYAP_MAX_DIM], mu_arg[HD_LYAP_MAX_DIM]; /**< modulus, argument (rad) */
  int stable;                                              /**< 1: |mu1| < 1 */
  double lambda1;                                          /**< ln|mu1| / (N T), 1/s */
  double M[HD_LYAP_MAX_DIM * HD_LYAP_MAX_DIM]; /**< the monodromy matrix at x, row-major */
  long ncross;          /**< saltation crossings on the orbit (one period-N run) */
  long guard_cross[8];  /**< of them, the crossings of each guard (hd_monodromy) */
  long guard_signs[8];  /**< continue: the sign changes of each guard along the orbit,
                             sampled HD_CONT_GRAZE_SAMPLES times a period on the dense
                             output, those at the road's jumps included (0: not counted) */
  hd_validity validity; /**< of the orbit (one period-N run from x) */
  const char *why;      /**< static reason when a run failed, else NULL */
} hd_floquet_result;

/**
 * The period-N orbit of model @p m near the attractor reached from @p x0 (NULL: the
 * model's initial state) after o->transient periods, and its multipliers, with solver
 * configuration @p cfg (adaptive methods give the saltation matrices; rk4 locates no
 * crossing). @return res->status; HD_EINVAL for a bad argument (message in @p err).
 */
int hd_floquet_model(const hd_model *m, const hd_solver_config *cfg, const double *x0,
                     const hd_floquet_opts *o, hd_floquet_result *res, char *err, size_t errlen);

/**
 * The @p period section points of a period-N orbit of model @p m whose fixed point is
 * @p x at phase @p theta: pts[k] = P^k(x), k = 0 .. period - 1 (left limits at the
 * sections t = (k + theta) T), each hd_model_dim(m) values, row after row, by a plain run
 * with solver configuration @p cfg (hd_model_solver_config applied). For the figures of a
 * branch: a period-2 orbit has two points at every section.
 * @return HD_OK, a run's error, HD_ENOMEM, or HD_EINVAL (period outside [1,
 *         HD_FLOQUET_MAX_PERIOD], NULL pointers).
 */
int hd_floquet_sections(const hd_model *m, const hd_solver_config *cfg, double theta, int period,
                        const double *x, double *pts);

/**
 * Eigenvalues of the real n x n matrix @p A (row-major, n <= HD_LYAP_MAX_DIM): Householder
 * reduction to Hessenberg form, then the shifted complex QR algorithm with Givens
 * rotations. @return HD_OK or HD_ENOCONV.
 */
int hd_eigenvalues(size_t n, const double *A, double *re, double *im);

#ifdef __cplusplus
}
#endif
#endif
