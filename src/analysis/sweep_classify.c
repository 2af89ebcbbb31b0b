/*
 * sweep_classify.c - the classification hook of sweeps (humpdyn/sweep_classify.h): every
 * point of a sweep classified from its final state, one hd_classify_workspace per worker,
 * or block by block with the batched classification.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "humpdyn/status.h"
#include "humpdyn/sweep_classify.h"
#include "internal.h"

static void *hook_worker_alloc(void *vctx) {
  hd_classify_hook_ctx *c = vctx;
  return hd_classify_alloc(&c->cfg, &c->opts, NULL, 0);
}

static void hook_worker_free(void *vctx, void *ws) {
  (void)vctx;
  hd_classify_free(ws);
}

static int hook_summary(void *vctx, void *ws, const hd_model *m, hd_solver *s,
                        const hd_run_spec *spec, hd_point_result *r) {
  hd_classify_hook_ctx *c = vctx;
  (void)s;
  (void)spec;
  hd_classify_result res;
  /* Start from the point's final state: it has already been through the sweep's
   * transient, so the classifier's own transient continues the settling. */
  int rc = c->check ? hd_classify_check(ws, m, r->x_final, &res)
                    : hd_classify_run(ws, m, r->x_final, &res);
  if (rc != HD_OK && res.motion != HD_MOTION_DIVERGED) {
    r->summary.motion = HD_MOTION_UNSETTLED; /* the classifier's solver failed: no verdict */
    r->summary.flags = HD_SUMMARY_UNDECIDED;
    r->summary.period = 0;
    r->summary.lyapunov = NAN;
    r->summary.k01 = NAN;
    r->summary.converged = 0;
    return HD_OK;
  }
  r->summary.motion = res.motion;
  r->summary.flags = 0;
  r->summary.period = res.period;
  r->summary.lyapunov = res.ev.lambda1;
  r->summary.k01 = res.ev.k01;
  r->summary.converged = res.converged;
  hd_validity_merge(&r->validity, &res.validity); /* the verdict's window too */
  return HD_OK;
}

void hd_classify_hook_init(hd_sweep_hook *hook, hd_classify_hook_ctx *ctx,
                           const hd_solver_config *cfg, const hd_classify_opts *opts, int check) {
  ctx->cfg = *cfg;
  if (opts)
    ctx->opts = *opts;
  else
    hd_classify_opts_default(&ctx->opts);
  ctx->check = check;
  memset(hook, 0, sizeof *hook);
  hook->ctx = ctx;
  hook->worker_alloc = hook_worker_alloc;
  hook->worker_free = hook_worker_free;
  hook->summary = hook_summary;
}

int hd_classify_summaries(const hd_batch_config *bc, const hd_classify_opts *opts, int check,
                          int from_final, size_t n, const hd_model *models,
                          hd_point_result *const *r, int threads) {
  if (n == 0)
    return HD_OK;
  double *x0 = from_final ? calloc(n * 4, sizeof *x0) : NULL;
  hd_classify_result *res = malloc(n * sizeof *res);
  if ((from_final && !x0) || !res) {
    free(x0);
    free(res);
    return HD_ENOMEM;
  }
  for (size_t i = 0; x0 && i < n; ++i)
    memcpy(x0 + 4 * i, r[i]->x_final, 4 * sizeof *x0);
  hd_batch_config c = *bc;
  c.threads = threads;
  int rc = hd_classify_batch(&c, opts, check, n, models, x0, res);
  for (size_t i = 0; rc == HD_OK && i < n; ++i) {
    if (res[i].status != HD_OK)
      continue; /* no verdict here: the per-point classification */
    hd_point_summary *sm = &r[i]->summary;
    int div = res[i].motion == HD_MOTION_DIVERGED;
    sm->motion = res[i].motion;
    sm->flags = 0;
    sm->period = res[i].motion == HD_MOTION_PERIODIC ? res[i].period : 0;
    sm->lyapunov = div ? NAN : res[i].ev.lambda1;
    sm->k01 = div ? NAN : res[i].ev.k01;
    sm->converged = res[i].converged;
    /* the verdict's window too (from the initial condition it alone counts: the sweep's
     * own run was then a formality) */
    if (from_final)
      hd_validity_merge(&r[i]->validity, &res[i].validity);
    else
      r[i]->validity = res[i].validity;
  }
  free(x0);
  free(res);
  return rc;
}

static int hook_many(void *vctx, size_t n, const hd_model *models, hd_point_result *const *r,
                     int threads) {
  hd_classify_hook_ctx *c = vctx;
  return hd_classify_summaries(&c->batch, &c->opts, c->check, 1, n, models, r, threads);
}

void hd_classify_hook_batch(hd_sweep_hook *hook, hd_classify_hook_ctx *ctx,
                            const hd_batch_config *bc) {
  ctx->batch = *bc;
  if (!ctx->opts.transient_auto)
    hook->summary_many = hook_many;
}
