/*
 * cmd_classify.c - `humpdyn classify`: the motion type at one point (docs/physics.md §4.7, §5) by
 * hd_classify_check (chaos.h): period detection on the Poincare samples, the largest
 * Lyapunov exponent (variational with saltation, and Benettin), the 0-1 test, and the same
 * again at rtol/100, atol/100 (rk4: twice the steps) for `converged`.
 * Rows key,value: motion, period, lyapunov (1/s), k01, converged, then the evidence; an
 * empty value where there is none (JSON: null; booleans are JSON true/false). --json holds
 * all of it too.
 */
#include <math.h>
#include <string.h>

#include "cli.h"
#include "humpdyn/chaos.h"
#include "sweep_run.h"

typedef struct kv {
  const char *key;
  int type; /* 0 number, 1 text, 2 long, 3 bool (-1: empty) */
  double num;
  const char *text;
  long l;
} kv;

enum {
  KV_NUM,
  KV_TEXT,
  KV_LONG,
  KV_BOOL
};

#define NKV 20

static size_t collect(const hd_classify_result *res, kv *out) {
  const hd_chaos_evidence *ev = &res->ev;
  int div = res->motion == HD_MOTION_DIVERGED || res->motion == HD_MOTION_OUTSIDE;
  int checked = res->converged >= 0 && res->refined_status == HD_OK;
  size_t n = 0;
#define NUM(k, v) out[n++] = (kv){k, KV_NUM, v, NULL, 0}
#define TEXT(k, v)                                                                                 \
  out[n++] = (kv) { k, KV_TEXT, 0, v, 0 }
#define LONG(k, v)                                                                                 \
  out[n++] = (kv) { k, KV_LONG, 0, NULL, v }
#define BOOL(k, v)                                                                                 \
  out[n++] = (kv) { k, KV_BOOL, 0, NULL, v }
  TEXT("motion", hd_motion_name(res->motion));
  LONG("period", res->motion == HD_MOTION_PERIODIC ? res->period : 0);
  NUM("lyapunov", div ? NAN : ev->lambda1);
  NUM("k01", div ? NAN : ev->k01);
  BOOL("converged", res->converged);
  NUM("lyapunov_per_period", div ? NAN : ev->lambda1_per_period);
  NUM("lambda1_benettin", div ? NAN : ev->lambda1_benettin);
  NUM("lambda1_unc", div ? NAN : ev->lambda1_unc);
  BOOL("lambda_agree", div ? -1 : ev->lambda_agree);
  BOOL("settled", div ? -1 : ev->settled);
  LONG("transient_used", ev->transient_used);
  LONG("record", ev->record);
  NUM("period_residual", div ? NAN : ev->period_residual);
  LONG("best_period", div ? 0 : ev->contraction.period);
  TEXT("refined_motion", checked ? hd_motion_name(res->refined_motion) : "");
  LONG("refined_period",
       checked && res->refined_motion == HD_MOTION_PERIODIC ? res->refined_period : 0);
  NUM("refined_lyapunov", checked ? res->refined_lambda1 : NAN);
  NUM("T_s", res->T);
  TEXT("reason",
       res->motion == HD_MOTION_OUTSIDE
           ? "stopped where the motion left the model's physical range (--stop-outside)"
           : div ? (res->why ? res->why : "the state blew up") : (ev->reason ? ev->reason : ""));
#undef NUM
#undef TEXT
#undef LONG
#undef BOOL
  return n;
}

static int write_rows(cli_run *r, const kv *v, size_t n) {
  for (size_t i = 0; i < n; i++) {
    int rc;
    switch (v[i].type) {
    case KV_NUM:
      rc = cli_kv_num(r->out.fp, v[i].key, v[i].num);
      break;
    case KV_TEXT:
      rc = cli_kv_text(r->out.fp, v[i].key, v[i].text);
      break;
    case KV_LONG:
      rc = cli_kv_num(r->out.fp, v[i].key, (double)v[i].l);
      break;
    default:
      rc = cli_kv_text(r->out.fp, v[i].key, v[i].l < 0 ? "" : (v[i].l ? "true" : "false"));
      break;
    }
    if (rc)
      return cli_write_failed(r, "--out", r->set.out_path);
  }
  return CLI_CONTINUE;
}

typedef struct json_ctx {
  const kv *v;
  size_t n;
  const hd_classify_result *res;
} json_ctx;

static int add_results(hd_summary *j, void *ctx) {
  const json_ctx *c = ctx;
  int rc = HD_OK;
  for (size_t i = 0; rc == HD_OK && i < c->n; i++) {
    const kv *v = &c->v[i];
    if (v->type == KV_NUM)
      rc = hd_summary_result_double(j, v->key, v->num);
    else if (v->type == KV_TEXT)
      rc = hd_summary_result_text(j, v->key, v->text);
    else if (v->type == KV_LONG)
      rc = hd_summary_result_long(j, v->key, v->l);
    else
      rc = hd_summary_result_bool(j, v->key, v->l < 0 ? -1 : v->l != 0);
  }
  if (rc == HD_OK)
    rc = cli_json_validity(j, &c->res->validity);
  const hd_chaos_evidence *ev = &c->res->ev;
  if (rc == HD_OK)
    rc = hd_summary_result_double(j, "lambda1_spread", ev->lambda1_spread);
  if (rc == HD_OK)
    rc = hd_summary_result_double(j, "lambda1_sem", ev->lambda1_sem);
  if (rc == HD_OK)
    rc = hd_summary_result_bool(j, "k01_degenerate", ev->k01_degenerate != 0);
  if (rc == HD_OK)
    rc = hd_summary_result_double(j, "contraction_rate", ev->contraction.rate);
  if (rc == HD_OK)
    rc = hd_summary_result_long(j, "contraction_periods_needed", ev->contraction.periods_needed);
  if (rc == HD_OK)
    rc = hd_summary_result_long(j, "saltation_crossings", ev->ncross);
  if (rc == HD_OK)
    rc = hd_summary_result_double(j, "jump_dev", ev->jump_dev);
  if (rc == HD_OK)
    rc = hd_summary_result_double(j, "tol_x_s_m", ev->tol[0]);
  if (rc == HD_OK)
    rc = hd_summary_result_double(j, "t_final_s", c->res->t_final);
  if (rc == HD_OK)
    rc = hd_summary_result_long(j, "rhs_evaluations", c->res->stats.nrhs);
  return rc;
}

int cmd_classify(const cli_command *cmd, int argc, char **argv) {
  static const char *const cols[] = {"key", "value"};
  cli_run r;
  hd_classify_opts o;
  hd_solver_config sc;
  hd_classify_result res;
  hd_classify_workspace *w = NULL;
  kv v[NKV];
  json_ctx jc = {v, 0, &res};
  int rc = cli_setup_run(&r, cmd, argc, argv);
  if (rc == CLI_CONTINUE && r.set.run.record < 20) {
    cli_error("--record %ld: the classification needs at least 20 recorded periods (500 by "
              "default; the 0-1 test wants >= 200)",
              r.set.run.record);
    rc = CLI_EXIT_USAGE;
  }
  if (rc == CLI_CONTINUE) {
    cli_classify_opts(&r.set, &o);
    hd_settings_to_params(&r.set, NULL, NULL, &sc, NULL);
    hd_model_solver_config(&r.model, &sc);
    w = hd_classify_alloc(&sc, &o, r.err, sizeof r.err);
    if (!w) {
      cli_error("%s", r.err);
      rc = CLI_EXIT_FAIL;
    }
  }
  if (rc == CLI_CONTINUE)
    rc = cli_open_out(&r, cols, 2);
  if (rc == CLI_CONTINUE) {
    cli_install_signals();
    int st = hd_classify_check(w, &r.model, NULL, &res);
    if (cli_interrupted()) {
      cli_error("interrupted; no output written");
      rc = cli_interrupt_exit();
    } else if (st != HD_OK) {
      cli_error("the solver failed at t = %.9g s: %s; no output written (try --method or a "
                "looser --rtol/--atol)",
                res.t_final, hd_strerror(st));
      rc = CLI_EXIT_FAIL;
    }
  }
  if (rc == CLI_CONTINUE) {
    jc.n = collect(&res, v);
    rc = write_rows(&r, v, jc.n);
    if (rc == CLI_CONTINUE && cli_kv_validity(r.out.fp, &res.validity))
      rc = cli_write_failed(&r, "--out", r.set.out_path);
    if (rc == CLI_CONTINUE && res.motion != HD_MOTION_OUTSIDE)
      cli_warn_outside(&r.set, &res.validity);
  }
  if (rc == CLI_CONTINUE)
    rc = cli_finish(&r, NULL, add_results, &jc, NULL);
  hd_classify_free(w);
  cli_cleanup(&r);
  return rc;
}
