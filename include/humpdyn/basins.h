/**
 * @file basins.h
 * @brief Basins of attraction: a grid of initial states in a plane of the state, each run
 *        to its attractor on the batched engine, the attractors told apart and their basin
 *        fractions counted (docs/physics.md §9.4).
 *
 * Grid. Two state components (the axes, hd_basins_grid.ix and .iy: 0 x_s, 1 v_s, 2 x_u,
 * 3 v_u) take nx x ny evenly spaced values, from and to included; the other two stay at
 * base[]. Point (i, j) has index j nx + i (x fastest).
 *
 * Run. The points go in blocks of at most hd_basins_opts.block lanes through hd_batch_run
 * (transient = co->transient periods, then co->record recorded periods at phase co->theta)
 * from their initial states. Each lane's record window gets the rule of hd_classify_batch
 * on the same samples (period tolerance the floor alone, co->tol_floor m and
 * co->tol_floor 2 pi / T m/s; hd_detect_period, then hd_contraction_estimate): unsettled
 * when the window still contracts, else periodic(N) when it repeats with period N. A lane
 * that blew up is diverged, one stopped by stop_outside outside. A settled lane without a
 * period is classified again from its initial state by hd_classify_batch (lambda_1 and the
 * 0-1 test: quasiperiodic, chaotic or unsettled) or, where that cannot (tire lift-off: no
 * batched lambda_1), by hd_classify_run with the scalar twin of the batched method
 * (hd_batch_twin_config_lane).
 *
 * Attractors. Two periodic lanes are on one attractor when they have the same period N
 * and their last N Poincare points coincide as sets: for some cyclic shift s, every
 * component of every point of one is within match_tol (m; match_tol 2 pi / T for a
 * velocity) of the shifted point of the other. Lanes are taken in grid order and each
 * joins the first attractor it matches (compared with that attractor's first lane), else
 * starts one. Non-periodic lanes are grouped by motion alone (one group per motion type:
 * quasiperiodic, chaotic, unsettled, diverged, outside, unknown): a grouping by the
 * verdict, not a proof that such lanes share one attractor. Groups are numbered 1, 2, ...
 * by decreasing count, ties by the smaller index of their first point; nothing depends on
 * the thread count, the block size or the lane order within the engine (hd_batch_run is
 * bit-identical for all of them).
 *
 * Units: SI (m, m/s).
 */
#ifndef HUMPDYN_BASINS_H
#define HUMPDYN_BASINS_H

#include <stddef.h>

#include "humpdyn/batch.h"
#include "humpdyn/chaos.h"
#include "humpdyn/motion.h"
#include "humpdyn/sim.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Most groups (attractors and motion groups) a result holds. */
#define HD_BASINS_MAX_GROUPS 256
/** Largest --max-period (co->max_period) accepted: the points a group keeps. */
#define HD_BASINS_MAX_PERIOD 64

/** The grid of initial states. */
typedef struct hd_basins_grid {
  int ix, iy;          /**< state components of the axes, 0..3, different */
  double x_from, x_to; /**< range of component ix (SI), x_from < x_to */
  double y_from, y_to; /**< range of component iy (SI), y_from < y_to */
  long nx, ny;         /**< points per axis, >= 2 */
  double base[4];      /**< the state the other two components are taken from */
} hd_basins_grid;

/** Options. Fill with hd_basins_opts_default(). */
typedef struct hd_basins_opts {
  double match_tol; /**< m: two periodic lanes' points coincide within this (velocities:
                         match_tol 2 pi / T) (1e-6) */
  long block;       /**< lanes per hd_batch_run, >= 8 (1024): bounds the memory */
  /** Called after every block with the lanes done and in all (NULL: none); a non-zero
   *  return stops the run (HD_EINTERRUPTED). */
  int (*progress)(void *ctx, long done, long total);
  void *ctx;
} hd_basins_opts;

/** match_tol 1e-6 m, block 1024. */
void hd_basins_opts_default(hd_basins_opts *o);

/** One group of grid points: an attractor (periodic) or the lanes of one motion type. */
typedef struct hd_basins_group {
  int label;                              /**< 1, 2, ... (the order of hd_basins_result.group) */
  hd_motion motion;                       /**< periodic, or the motion type the group collects */
  int period;                             /**< N for periodic, else 0 */
  long count;                             /**< grid points in the group */
  double fraction;                        /**< count / (nx ny) */
  long first;                             /**< index of the group's first grid point */
  int npoints;                            /**< points in @ref points: N for periodic, else 1 */
  double points[HD_BASINS_MAX_PERIOD][4]; /**< periodic: the first lane's last N Poincare
                         points (x_s, v_s, x_u, v_u), cyclically shifted to start at the
                         smallest x_s; else the first lane's final state */
  unsigned outside_why; /**< union of the hd_outside reasons of its lanes' windows */
  long outside;         /**< its lanes whose record window left the physical range */
} hd_basins_group;

/** Outcome of hd_basins_run. Free with hd_basins_result_free(). */
typedef struct hd_basins_result {
  long n;                /**< nx ny */
  int *label;            /**< [n]: the group label of each grid point */
  hd_validity *validity; /**< [n]: each lane's record window (batch.h) */
  size_t ngroups;
  hd_basins_group *group; /**< [ngroups], label i + 1 at i */
  long scalar_lanes;      /**< lanes classified again by hd_classify_run (tire lift-off) */
  long batch_lanes;       /**< lanes classified again by hd_classify_batch */
} hd_basins_result;

/** Value @p i of @p n evenly spaced from @p from to @p to (both included). */
double hd_basins_axis(double from, double to, long n, long i);

/**
 * Bytes hd_basins_run holds at most for @p g, @p co, @p o: the result (per point an int
 * and an hd_validity; HD_BASINS_MAX_GROUPS groups), per block the initial states, the
 * models and the lanes' verdicts, hd_batch_workspace_bytes(block, record) of the run and
 * hd_batch_workspace_bytes(block, tangent_transient + record) and block
 * hd_classify_result of hd_classify_batch. Not counted: per-thread blocks of the engine
 * and the scalar fallback's solver. 0 when a size overflows or an argument is invalid.
 */
double hd_basins_bytes(const hd_basins_grid *g, const hd_classify_opts *co,
                       const hd_basins_opts *o);

/**
 * Check @p g, @p co and @p o before a run: the axes (0..3, different), the ranges (finite,
 * from < to), nx and ny in [2, 1e6], nx ny <= 1e12, base finite, co->max_period in
 * [1, HD_BASINS_MAX_PERIOD], no transient_auto, transient >= 0, record >= 20 (as
 * hd_classify_run; a period N is tried only when the record holds it twice), match_tol
 * finite and > 0,
 * block >= 8. @return HD_OK or HD_EINVAL (message in @p err).
 */
int hd_basins_check(const hd_basins_grid *g, const hd_classify_opts *co, const hd_basins_opts *o,
                    char *err, size_t errlen);

/**
 * Run the grid @p g of model @p m on the batched engine @p bc (its threads), classify and
 * group the lanes (above), into @p res (allocated here).
 * @return HD_OK; HD_EINVAL (hd_basins_check fails, a bad model or configuration, or more
 *         than HD_BASINS_MAX_GROUPS groups: message in @p err); HD_EINTERRUPTED (the
 *         progress callback said stop); HD_ENOMEM.
 *         On error @p res holds nothing to free.
 */
int hd_basins_run(const hd_model *m, const hd_batch_config *bc, const hd_classify_opts *co,
                  const hd_basins_grid *g, const hd_basins_opts *o, hd_basins_result *res,
                  char *err, size_t errlen);

/** Free the arrays of @p res; NULL is a no-op. */
void hd_basins_result_free(hd_basins_result *res);

#ifdef __cplusplus
}
#endif
#endif
