/*
 * run.c - the shared frame of the trajectory commands (see run.h).
 *
 * Interrupts: SIGINT and SIGTERM set a flag (the only global here: a signal cannot
 * reach anything else) that the step sink checks; the run then stops, the --out
 * temporary is unlinked and the exit status is 130. A second signal kills at once
 * (SA_RESETHAND).
 */
#include "run.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "options.h"
#include "humpdyn/journal.h"

/* Room kept for a figure: enough for a smooth curve, bounded whatever the run length. */
#define CLI_PLOT_POINTS 200000

static volatile sig_atomic_t interrupted = 0;

static void on_signal(int sig) { interrupted = sig; }

int cli_interrupted(void) { return interrupted; }

int cli_interrupt_exit(void) { return interrupted ? 128 + interrupted : CLI_EXIT_INTERRUPTED; }

void cli_install_signals(void) {
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sa.sa_flags = (int)SA_RESETHAND;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
}

int cli_batch_by_default(const cli_command *cmd) {
  static const char *const names[] = {"bifurcation", "regions", "map", "design"};
  for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i)
    if (strcmp(cmd->name, names[i]) == 0)
      return 1;
  return 0;
}

int cli_setup_model(cli_run *r, const cli_command *cmd, int argc, char **argv) {
  hd_vehicle_params vp;
  hd_road_params rp;
  int help = 0, rc;
  memset(r, 0, sizeof *r);
  r->cmd = cmd;
  rc = cli_parse_options(cmd, argc, argv, &r->set, &help, r->err, sizeof r->err);
  if (rc != CLI_CONTINUE) {
    cli_error("%s", r->err);
    return rc;
  }
  if (help) {
    cli_print_command_help(cmd, stdout);
    return fflush(stdout) == 0 ? CLI_EXIT_OK : CLI_EXIT_FAIL;
  }
  if (hd_settings_resolve(&r->set, r->err, sizeof r->err) != HD_OK) {
    cli_error("%s", r->err);
    return CLI_EXIT_USAGE;
  }
  r->engine_given = r->set.solver.engine;
  if (hd_settings_engine_resolve(&r->set, cli_batch_by_default(cmd), r->err, sizeof r->err) !=
      HD_OK) {
    cli_error("%s", r->err);
    return CLI_EXIT_USAGE;
  }
  /* an engine asked for on the command line where there is no choice (a config file's key
   * serves every command and is ignored there) */
  const hd_key *ek = hd_settings_find_key("solver", "engine");
  if (r->engine_given == HD_ENGINE_BATCH && !cli_batch_by_default(cmd) &&
      strcmp(cmd->name, "comfort") != 0 &&
      r->set.source[hd_settings_key_index(ek)] >= HD_SRC_SET) {
    cli_error("--engine batch: '%s' runs one point on the scalar solver; the batched engine "
              "serves bifurcation, regions, map, design and comfort sweeps",
              cmd->name);
    return CLI_EXIT_USAGE;
  }
  hd_settings_to_params(&r->set, &vp, &rp, NULL, &r->spec);
  r->err[0] = '\0';
  rc = hd_model_init(&r->model, &vp, &rp, r->err, sizeof r->err);
  if (rc != HD_OK) {
    cli_error("%s", r->err[0] ? r->err : hd_strerror(rc));
    return CLI_EXIT_USAGE;
  }
  return CLI_CONTINUE;
}

/* Characters one number takes in a CSV row: "%.17g" gives at most 24, with the sign and
 * the comma about 22 is typical of the state values. */
#define CLI_BYTES_PER_NUMBER 22.0

/* The --out size a command will write, estimated from the settings before the run
 * (bytes; 0: not estimated). poincare and psp write one short row per recorded period,
 * at most 1e7 rows: they stay below the limit and are not listed. */
static double out_estimate(const cli_run *r, double *rows, int *cols) {
  const hd_run_user *u = &r->set.run;
  double spp = (double)u->samples_per_period;
  *rows = 0;
  *cols = 0;
  if (strcmp(r->cmd->name, "simulate") == 0) {
    *rows = (double)(u->transient + u->record) * spp + 1;
    *cols = 7;
  } else if (strcmp(r->cmd->name, "phase") == 0) {
    *rows = (double)u->record * spp + 1;
    *cols = 5;
  }
  return *rows * *cols * CLI_BYTES_PER_NUMBER;
}

/* Refuse (exit 2) a run whose --out would exceed CLI_MAX_OUT_BYTES, unless --force. */
static int check_out_size(const cli_run *r) {
  double rows;
  int cols;
  double bytes = out_estimate(r, &rows, &cols);
  if (r->set.force || !(bytes > CLI_MAX_OUT_BYTES))
    return CLI_CONTINUE;
  cli_error("%s would write about %.3g GB to --out (%.0f rows of %d columns), more than the "
            "limit of %s: lower --transient, --record or --samples-per-period, or give --force",
            r->cmd->name, bytes / 1e9, rows, cols, CLI_MAX_OUT_TEXT);
  return CLI_EXIT_USAGE;
}

int cli_setup_run(cli_run *r, const cli_command *cmd, int argc, char **argv) {
  hd_solver_config sc;
  int rc = cli_setup_model(r, cmd, argc, argv);
  if (rc != CLI_CONTINUE)
    return rc;
  hd_settings_to_params(&r->set, NULL, NULL, &sc, NULL);
  hd_model_solver_config(&r->model, &sc);
  r->err[0] = '\0';
  r->solver = hd_solver_alloc(&sc, 4, r->err, sizeof r->err);
  if (!r->solver) {
    cli_error("%s", r->err[0] ? r->err : "cannot set up the solver");
    return CLI_EXIT_USAGE;
  }
  return check_out_size(r);
}

int cli_check_only(const cli_command *cmd, int argc, char **argv) {
  cli_run r;
  int rc = cmd->main == cmd_info ? cli_setup_model(&r, cmd, argc, argv)
                                 : cli_setup_run(&r, cmd, argc, argv);
  cli_cleanup(&r);
  return rc == CLI_CONTINUE ? CLI_EXIT_OK : rc;
}

static void abort_outputs(cli_run *r) {
  if (r->out_open)
    hd_outfile_abort(&r->out);
  if (r->json_open)
    hd_outfile_abort(&r->json);
  r->out_open = r->json_open = 0;
}

void cli_discard_outputs(cli_run *r) {
  hd_outfile *f[3] = {r->out_open ? &r->out : NULL, r->json_open ? &r->json : NULL, r->also};
  for (int i = 0; i < 3; i++)
    if (f[i] && !f[i]->is_stdout && f[i]->tmp)
      (void)unlink(f[i]->tmp); /* hd_outfile_abort unlinks it again later: harmless */
}

int cli_open_out(cli_run *r, const char *const *cols, size_t n) {
  char *e = r->err;
  size_t len = sizeof r->err;
  if (r->set.plot_path && hd_plot_check(r->set.plot_path, e, len) != HD_OK) {
    cli_error("%s", e);
    return CLI_EXIT_FAIL;
  }
  if (r->set.json_path) {
    if (hd_outfile_open(&r->json, r->set.json_path, "--json", e, len) != HD_OK) {
      cli_error("%s", e);
      return CLI_EXIT_FAIL;
    }
    r->json_open = 1;
  }
  if (hd_outfile_open(&r->out, r->set.out_path, "--out", e, len) != HD_OK) {
    cli_error("%s", e);
    abort_outputs(r);
    return CLI_EXIT_FAIL;
  }
  r->out_open = 1;
  if (hd_csv_header(r->out.fp, cols, n) != HD_OK) {
    cli_error("--out %s: write failed: %s", r->set.out_path ? r->set.out_path : "-",
              strerror(errno));
    abort_outputs(r);
    return CLI_EXIT_FAIL;
  }
  return CLI_CONTINUE;
}

int cli_row(cli_run *r, double t, const double *v, size_t n) {
  int rc = hd_csv_row(r->out.fp, v, n);
  if (rc == HD_OK) {
    r->rows++;
    return 0;
  }
  r->sink_failure = rc;
  r->sink_errno = errno;
  r->sink_t = t;
  return -1;
}

int cli_step_sink(void *ctx, const hd_step_info *s) {
  cli_run *r = *(cli_run **)ctx;
  if (interrupted) {
    r->sink_failure = HD_EINTERRUPTED;
    return -1;
  }
  cli_progress_update(&r->prog, s->t1 / r->model.road.period);
  return 0;
}

int cli_plot_begin(cli_run *r) {
  if (!r->set.plot_path)
    return CLI_CONTINUE;
  if (hd_series_init(&r->series, CLI_PLOT_POINTS) != HD_OK) {
    cli_error("--plot %s: out of memory", r->set.plot_path);
    return CLI_EXIT_FAIL;
  }
  return CLI_CONTINUE;
}

static int sink_failed(cli_run *r) {
  const char *path = r->set.out_path ? r->set.out_path : "-";
  switch (r->sink_failure) {
  case HD_EINTERRUPTED:
    cli_error("interrupted; no output written");
    return cli_interrupt_exit();
  case HD_EINVAL:
    cli_error("a non-finite value at t = %.9g s; no output written", r->sink_t);
    return CLI_EXIT_FAIL;
  default:
    cli_error("--out %s: write failed: %s", path, strerror(r->sink_errno));
    return CLI_EXIT_FAIL;
  }
}

static int run_failed(cli_run *r, const hd_run_result *res) {
  const char *what = r->out.is_stdout ? "the output on stdout is incomplete" : "no output written";
  double T = r->model.road.period;
  long total = r->spec.transient + r->spec.record;
  if (res->status == HD_EDIVERGED) {
    cli_error("the state diverged at t = %.9g s, in period %ld of %ld (%s); %s (the model is "
              "not valid there: try a lower --height or --speed)",
              res->t_reached, (long)floor(res->t_reached / T), total,
              res->why ? res->why : "left the valid region", what);
    return CLI_EXIT_FAIL;
  }
  if (res->status == HD_ESINK || res->status == HD_STOPPED)
    return sink_failed(r);
  cli_error("the solver failed at t = %.9g s: %s; %s (try --method or a looser --rtol/--atol)",
            res->t_reached, hd_strerror(res->status), what);
  return CLI_EXIT_FAIL;
}

int cli_execute(cli_run *r, hd_sinks *sinks, hd_run_result *res) {
  double x0[4];
  int rc;
  cli_install_signals();
  cli_progress_start(&r->prog, r->set.quiet, (double)(r->spec.transient + r->spec.record),
                     "periods");
  hd_model_initial_state(&r->model, x0);
  rc = hd_trajectory_run(&r->model, r->solver, x0, &r->spec, sinks, res);
  cli_progress_finish(&r->prog);
  if (rc == HD_OK && r->sink_failure == HD_OK)
    return CLI_CONTINUE;
  if (rc == HD_OK)
    res->status = HD_ESINK;
  rc = run_failed(r, res);
  abort_outputs(r);
  return rc;
}

static int write_json(cli_run *r, const hd_run_result *res, cli_add_results add, void *ctx) {
  hd_summary *j = hd_summary_alloc(r->cmd->name, &r->set, &r->model);
  int rc = j ? HD_OK : HD_ENOMEM;
  if (rc == HD_OK && res)
    rc = hd_summary_set_run(j, res);
  if (rc == HD_OK && res)
    rc = hd_summary_result_long(j, "rows", r->rows);
  if (rc == HD_OK && add)
    rc = add(j, ctx);
  if (rc != HD_OK) {
    hd_summary_free(j);
    cli_error("--json %s: out of memory", r->set.json_path);
    return CLI_EXIT_FAIL;
  }
  rc = hd_summary_dump(j, r->json.fp);
  hd_summary_free(j);
  r->json_open = 0;
  if (rc != HD_OK) {
    hd_outfile_abort(&r->json);
    cli_error("--json %s: write failed: %s", r->set.json_path, strerror(errno));
    return CLI_EXIT_FAIL;
  }
  if (hd_outfile_commit(&r->json, "--json", r->err, sizeof r->err) != HD_OK) {
    cli_error("%s", r->err);
    return CLI_EXIT_FAIL;
  }
  return CLI_CONTINUE;
}

int cli_finish(cli_run *r, const hd_run_result *res, cli_add_results add, void *ctx,
               const hd_figure *fig) {
  if (r->set.plot_path && fig &&
      hd_plot_write(fig, r->set.plot_path, r->err, sizeof r->err) != HD_OK) {
    cli_error("%s", r->err);
    abort_outputs(r);
    return CLI_EXIT_FAIL;
  }
  if (r->json_open && write_json(r, res, add, ctx) != CLI_CONTINUE) {
    abort_outputs(r);
    return CLI_EXIT_FAIL;
  }
  if (r->out_open) {
    r->out_open = 0;
    if (hd_outfile_commit(&r->out, "--out", r->err, sizeof r->err) != HD_OK) {
      cli_error("%s", r->err);
      return CLI_EXIT_FAIL;
    }
  }
  /* the run is complete: its checkpoint journal has served */
  hd_journal_remove(r->journal);
  r->journal = NULL;
  return CLI_EXIT_OK;
}

void cli_cleanup(cli_run *r) {
  abort_outputs(r);
  hd_journal_close(r->journal); /* kept for --resume */
  r->journal = NULL;
  hd_solver_free(r->solver);
  r->solver = NULL;
  hd_series_free(&r->series);
}
