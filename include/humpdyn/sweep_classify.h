/**
 * @file sweep_classify.h
 * @brief The classification hook of sweeps: every point of a sweep classified (chaos.h)
 *        from its final state, its verdict in the point's summary and the verdict's window
 *        joined to the point's validity. Used by the design search, the paper runner and
 *        the CLI's classifying sweeps.
 */
#ifndef HUMPDYN_SWEEP_CLASSIFY_H
#define HUMPDYN_SWEEP_CLASSIFY_H

#include "humpdyn/chaos.h"
#include "humpdyn/sweep.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * Fill @p hook with a sweep hook that classifies every point with hd_classify_run
 * (one hd_classify_workspace per worker), starting from the point's final state, and
 * writes motion, period, lyapunov (1/s), k01 into the point's summary. @p ctx is caller
 * storage that must outlive the sweep; it keeps copies of @p cfg and @p opts.
 */
typedef struct hd_classify_hook_ctx {
  hd_solver_config cfg;
  hd_classify_opts opts;
  int check; /**< 1: hd_classify_check (convergence check, twice the cost) */
  hd_batch_config batch; /**< hd_classify_hook_batch: the batched classification's engine */
} hd_classify_hook_ctx;

void hd_classify_hook_init(hd_sweep_hook *hook, hd_classify_hook_ctx *ctx,
                           const hd_solver_config *cfg, const hd_classify_opts *opts, int check);

/**
 * Let @p hook (made by hd_classify_hook_init) classify the points of a batched sweep block
 * by block with hd_classify_batch (engine @p bc; the sweep's threads), from each point's
 * final state; points it cannot classify (tire lift-off, a solver error) fall back to the
 * per-point hd_classify_run. Nothing changes with opts.transient_auto (not batched).
 */
void hd_classify_hook_batch(hd_sweep_hook *hook, hd_classify_hook_ctx *ctx,
                            const hd_batch_config *bc);

/**
 * The batched summaries of @p n sweep points: hd_classify_batch (or, @p check,
 * with its convergence check) from each point's final state (@p from_final) or from the
 * initial condition, @p threads threads; fills r[i]->summary (motion, period, lyapunov, k01,
 * converged) for every point with a verdict and leaves "unknown" the others.
 * @return HD_OK, HD_ENOMEM, or HD_EINVAL (bad options, transient_auto).
 */
int hd_classify_summaries(const hd_batch_config *bc, const hd_classify_opts *opts, int check,
                          int from_final, size_t n, const hd_model *models,
                          hd_point_result *const *r, int threads);

#ifdef __cplusplus
}
#endif
#endif
