/*
 * cmd_continue.c - `humpdyn continue`: a branch of period-N orbits in --param from --from
 * to --to by pseudo-arclength continuation, with their stability and the located events
 * (continuation.h: hd_continue; docs/cli.md §7.8b). One row per point along the branch.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "humpdyn/continuation.h"
#include "sweep_run.h"

static const char *const cols[] = {
    "value", "period", "stable", "mu1_abs", "mu1_arg", "lambda1",      "x_s",
    "v_s",   "x_u",    "v_u",    "event",   "valid",   "valid_reason", "outside_fraction"};
#define NCOLS (sizeof cols / sizeof cols[0])

typedef struct cont_out {
  cli_run *r;
  hd_summary_table *tab;
  long events[HD_CONT_VALID + 1];
  long unstable;
  int failed;
} cont_out;

static int on_point(void *ctx, const hd_cont_point *p) {
  cont_out *o = ctx;
  const hd_floquet_result *f = &p->orbit;
  hd_csv_writer w;
  hd_csv_begin(&w, o->r->out.fp, o->tab);
  hd_csv_value(&w, p->value);
  hd_csv_long(&w, f->period);
  hd_csv_bool(&w, f->stable);
  hd_csv_num(&w, f->mu_abs[0]);
  hd_csv_num(&w, f->mu_arg[0]);
  hd_csv_num(&w, f->lambda1);
  for (size_t i = 0; i < 4; i++)
    hd_csv_num(&w, i < f->n ? f->x[i] : NAN);
  hd_csv_text(&w, hd_cont_event_name(p->event));
  cli_csv_validity(&w, &f->validity);
  if (hd_csv_end(&w)) {
    o->failed = 1;
    return 1;
  }
  o->events[p->event]++;
  o->unstable += !f->stable && p->event == HD_CONT_NONE;
  return cli_interrupted() ? 1 : 0;
}

typedef struct json_ctx {
  const cont_out *o;
  const hd_cont_result *res;
  const char *path;
} json_ctx;

static int add_results(hd_summary *j, void *ctx) {
  const json_ctx *c = ctx;
  int rc = hd_summary_result_long(j, "points", c->res->points);
  if (rc == HD_OK)
    rc = hd_summary_result_long(j, "events", c->res->events);
  for (int e = HD_CONT_FOLD; rc == HD_OK && e <= HD_CONT_VALID; e++) {
    char key[32];
    snprintf(key, sizeof key, "%s_events", hd_cont_event_name((hd_cont_event)e));
    rc = hd_summary_result_long(j, key, c->o->events[e]);
  }
  if (rc == HD_OK)
    rc = hd_summary_result_long(j, "unstable_points", c->o->unstable);
  if (rc == HD_OK)
    rc = hd_summary_result_bool(j, "complete", c->res->status == HD_OK);
  if (rc == HD_OK)
    rc = hd_summary_result_double(j, "stopped_at", c->res->stopped_at);
  if (rc == HD_OK)
    rc = cli_json_table_add(j, "data", c->o->tab, c->path);
  return rc;
}

int cmd_continue(const cli_command *cmd, int argc, char **argv) {
  cli_run r;
  hd_vehicle_params vp;
  hd_road_params rp;
  hd_solver_config sc;
  hd_cont_opts o;
  hd_cont_result res;
  cont_out out;
  memset(&out, 0, sizeof out);
  memset(&res, 0, sizeof res);
  int rc = cli_setup_run(&r, cmd, argc, argv);
  if (rc == CLI_CONTINUE) {
    hd_settings_to_params(&r.set, &vp, &rp, &sc, NULL);
    hd_cont_opts_default(&o);
    o.param = r.set.sweep.param;
    o.keep = r.set.road.keep;
    o.from = r.set.sweep.from;
    o.to = r.set.sweep.to;
    o.period = (int)r.set.stability.period;
    o.transient = r.spec.transient;
    o.theta = r.spec.theta;
    o.tol = r.set.stability.newton_tol;
    if (r.set.sweep.points < 2 || o.from == o.to) {
      cli_error("continue: --from %g, --to %g, --points %ld: need two different ends and at "
                "least 2 points (the first step is a sweep's spacing)",
                o.from, o.to, r.set.sweep.points);
      rc = CLI_EXIT_USAGE;
    } else {
      /* the spacing of a --points sweep, at most a quarter of the range; up to four of
       * them, and at most a quarter too */
      o.ds = fmin(1.0 / (double)(r.set.sweep.points - 1), 0.25);
      o.ds_max = fmax(o.ds, fmin(4.0 * o.ds, 0.25));
    }
  }
  if (rc == CLI_CONTINUE) {
    rc = cli_open_out(&r, cols, NCOLS);
    out.r = &r;
    if (rc == CLI_CONTINUE)
      rc = cli_json_table(&r, cols, NCOLS, &out.tab);
  }
  if (rc == CLI_CONTINUE) {
    cli_install_signals();
    int st = hd_continue(&vp, &rp, &sc, &o, on_point, &out, &res, r.err, sizeof r.err);
    if (out.failed) {
      rc = cli_write_failed(&r, "--out", r.set.out_path);
    } else if (cli_interrupted()) {
      cli_error("interrupted; no output written");
      rc = cli_interrupt_exit();
    } else if (st == HD_EINVAL) {
      cli_error("%s", r.err);
      rc = CLI_EXIT_USAGE;
    } else if (st != HD_OK && res.points == 0) {
      cli_error("continue: no period-%d orbit at --from %g: %s (residual %.3g after %d "
                "iterations); no output written (try a longer --transient or another --period)",
                o.period, o.from, res.start.why ? res.start.why : hd_strerror(st),
                res.start.residual, res.start.iterations);
      rc = CLI_EXIT_FAIL;
    } else if (st != HD_OK) {
      fprintf(stderr,
              "humpdyn: warning: continue: the branch could not be continued past %s = %.6g "
              "(%s at the smallest step); the rows end there\n",
              hd_param_info_get(o.param)->name, res.stopped_at, hd_strerror(st));
    }
  }
  json_ctx jc = {&out, &res, r.set.out_path};
  if (rc == CLI_CONTINUE)
    rc = cli_finish(&r, NULL, add_results, &jc, NULL);
  hd_summary_table_free(out.tab);
  cli_cleanup(&r);
  return rc;
}
