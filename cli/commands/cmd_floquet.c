/*
 * cmd_floquet.c - `humpdyn floquet`: the period-N orbit at one point and its Floquet
 * multipliers (floquet.h: hd_floquet_model, Newton on the stroboscopic map with the
 * monodromy matrix of the variational equations). Rows key,value (docs/cli.md §7).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "humpdyn/figure.h"
#include "humpdyn/floquet.h"
#include "sweep_run.h"

static int write_rows(cli_run *r, const hd_floquet_result *o, double T) {
  FILE *fp = r->out.fp;
  const hd_vehicle_class *cls = r->model.veh.cls;
  char key[32];
  int bad = cli_kv_num(fp, "period", (double)o->period) ||
            cli_kv_text(fp, "stable", o->stable ? "true" : "false") ||
            cli_kv_num(fp, "lambda1", o->lambda1) || cli_kv_num(fp, "residual", o->residual) ||
            cli_kv_num(fp, "iterations", (double)o->iterations) || cli_kv_num(fp, "T_s", T);
  for (size_t i = 0; !bad && i < o->n; i++)
    bad = cli_kv_num(fp, cls->state_names[i], o->x[i]);
  for (size_t i = 0; !bad && i < o->n; i++) {
    const char *part[4] = {"re", "im", "abs", "arg"};
    const double v[4] = {o->mu_re[i], o->mu_im[i], o->mu_abs[i], o->mu_arg[i]};
    for (int q = 0; !bad && q < 4; q++) {
      snprintf(key, sizeof key, "mu%zu_%s", i + 1, part[q]);
      bad = cli_kv_num(fp, key, v[q]);
    }
  }
  if (!bad)
    bad = cli_kv_num(fp, "saltation_crossings", (double)o->ncross);
  if (!bad)
    bad = cli_kv_validity(fp, &o->validity);
  if (!bad)
    cli_warn_outside(&r->set, &o->validity);
  return bad ? cli_write_failed(r, "--out", r->set.out_path) : CLI_CONTINUE;
}

typedef struct json_ctx {
  const hd_floquet_result *o;
  const hd_vehicle_class *cls;
} json_ctx;

static int add_results(hd_summary *j, void *ctx) {
  const json_ctx *c = ctx;
  const hd_floquet_result *o = c->o;
  char key[32];
  int rc = hd_summary_result_long(j, "period", o->period);
  if (rc == HD_OK)
    rc = hd_summary_result_bool(j, "stable", o->stable);
  if (rc == HD_OK)
    rc = hd_summary_result_double(j, "lambda1", o->lambda1);
  if (rc == HD_OK)
    rc = hd_summary_result_double(j, "residual", o->residual);
  if (rc == HD_OK)
    rc = hd_summary_result_long(j, "iterations", o->iterations);
  for (size_t i = 0; rc == HD_OK && i < o->n; i++)
    rc = hd_summary_result_double(j, c->cls->state_names[i], o->x[i]);
  for (size_t i = 0; rc == HD_OK && i < o->n; i++) {
    const char *part[4] = {"re", "im", "abs", "arg"};
    const double v[4] = {o->mu_re[i], o->mu_im[i], o->mu_abs[i], o->mu_arg[i]};
    for (int q = 0; rc == HD_OK && q < 4; q++) {
      snprintf(key, sizeof key, "mu%zu_%s", i + 1, part[q]);
      rc = hd_summary_result_double(j, key, v[q]);
    }
  }
  if (rc == HD_OK)
    rc = hd_summary_result_long(j, "saltation_crossings", o->ncross);
  if (rc == HD_OK)
    rc = cli_json_validity(j, &o->validity);
  return rc;
}

/* --plot: the multipliers in the complex plane with the unit circle. */
static int draw(const cli_run *r, const hd_floquet_result *o, const hd_solver_config *sc) {
  enum {
    NC = 361
  };
  double cx[NC], cy[NC], re[HD_LYAP_MAX_DIM], im[HD_LYAP_MAX_DIM], lim = 1.15;
  for (int i = 0; i < NC; i++) {
    cx[i] = cos(2.0 * 3.14159265358979323846 * i / (NC - 1));
    cy[i] = sin(2.0 * 3.14159265358979323846 * i / (NC - 1));
  }
  for (size_t i = 0; i < o->n; i++) {
    re[i] = o->mu_re[i];
    im[i] = o->mu_im[i];
    lim = fmax(lim, 1.1 * o->mu_abs[i]);
  }
  hd_fig_series s[2];
  memset(s, 0, sizeof s);
  char name[96];
  snprintf(name, sizeof name, "Floquet multipliers (%s)", o->stable ? "stable" : "unstable");
  hd_fig_opts fo;
  hd_fig_opts_default(&fo);
  s[0].name = "the unit circle";
  s[0].x = cx, s[0].y = cy, s[0].n = NC, s[0].style = HD_FIG_LINE, s[0].color = 1;
  s[0].dashed = 1;
  s[1].name = name;
  s[1].x = re, s[1].y = im, s[1].n = o->n, s[1].style = HD_FIG_MARKERS, s[1].color = 0;
  s[1].size = 3.0;
  char title[256], sub[512], solver[128];
  char note[160];
  snprintf(title, sizeof title,
           "humpdyn floquet: the period-%d orbit's multipliers (dots), unit circle (dashed)",
           o->period);
  snprintf(note, sizeof note, "|#gm#d1#u| = %.4g, #gl#d1#u = %.4g 1/s: %s", o->mu_abs[0],
           o->lambda1, o->stable ? "stable" : "unstable");
  fo.note = note;
  hd_road_params rp;
  hd_settings_to_params(&r->set, NULL, &rp, NULL, NULL);
  hd_fig_describe(sub, sizeof sub, &rp, 1, NULL, NULL);
  size_t used = strlen(sub);
  snprintf(sub + used, sizeof sub - used, "; %s", hd_fig_solver_text(sc, solver, sizeof solver));
  fo.title = title;
  fo.subtitle = sub;
  fo.xlabel = "Re #gm";
  fo.ylabel = "Im #gm";
  fo.xmin = fo.ymin = -lim;
  fo.xmax = lim;
  fo.ymax = lim + 0.25 * lim; /* room for the note above the circle */
  fo.width = 1000;
  fo.legend = 0; /* the title says what is drawn: a legend would sit on the circle */
  fo.height = 900;
  char err[512];
  if (hd_fig_xy(r->set.plot_path, &fo, s, 2, err, sizeof err) != HD_OK) {
    cli_error("%s", err);
    return CLI_EXIT_FAIL;
  }
  return CLI_CONTINUE;
}

static int failed(const hd_settings *s, const hd_floquet_result *res, double tol) {
  if (res->status != HD_ENOCONV)
    return cli_point_failed(s, "floquet", res->status, NAN, res->why, &res->validity);
  cli_error("floquet: Newton on the period-%d map did not converge in %d iterations: residual "
            "%.3g (tolerance %.3g); no output written (try a longer --transient, another "
            "--period, or --set stability.newton_max_iter)",
            res->period, res->iterations, res->residual, tol);
  return CLI_EXIT_FAIL;
}

int cmd_floquet(const cli_command *cmd, int argc, char **argv) {
  static const char *const cols[] = {"key", "value"};
  cli_run r;
  hd_solver_config sc;
  hd_floquet_opts o;
  hd_floquet_result res;
  memset(&res, 0, sizeof res);
  int rc = cli_setup_run(&r, cmd, argc, argv);
  if (rc == CLI_CONTINUE) {
    hd_settings_to_params(&r.set, NULL, NULL, &sc, NULL);
    hd_floquet_opts_default(&o);
    o.period = (int)r.set.stability.period;
    o.transient = r.spec.transient;
    o.theta = r.spec.theta;
    o.tol = r.set.stability.newton_tol;
    o.max_iter = (int)r.set.stability.newton_max_iter;
  }
  if (rc == CLI_CONTINUE) {
    cli_install_signals();
    int st = hd_floquet_model(&r.model, &sc, NULL, &o, &res, r.err, sizeof r.err);
    if (st == HD_EINVAL) {
      cli_error("%s", r.err);
      rc = CLI_EXIT_USAGE;
    } else if (st != HD_OK) {
      rc = failed(&r.set, &res, o.tol);
    } else if (cli_interrupted()) {
      cli_error("interrupted; no output written");
      rc = cli_interrupt_exit();
    }
  }
  if (rc == CLI_CONTINUE) /* opened only now: nothing is written when the orbit is not found */
    rc = cli_open_out(&r, cols, 2);
  if (rc == CLI_CONTINUE)
    rc = write_rows(&r, &res, r.model.road.period);
  if (rc == CLI_CONTINUE && r.set.plot_path)
    rc = draw(&r, &res, &sc);
  json_ctx jc = {&res, r.model.veh.cls};
  if (rc == CLI_CONTINUE)
    rc = cli_finish(&r, NULL, add_results, &jc, NULL);
  cli_cleanup(&r);
  return rc;
}
