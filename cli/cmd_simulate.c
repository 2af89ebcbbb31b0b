/*
 * cmd_simulate.c - `humpdyn simulate`: the time history over transient + record,
 * `t,x_s,v_s,x_u,v_u,x_r,a_s` every T / samples-per-period from t = 0 to the end
 * inclusive, i.e. (transient + record) * samples_per_period + 1 rows (grid_all = 1).
 * A sample on a hump edge is the left limit. Figure: x_s against t.
 */
#include "cli.h"
#include "run.h"

typedef struct sim_state {
  cli_run *run; /* first: cli_step_sink reads it */
} sim_state;

static int on_grid(void *ctx, double t, const double x[4], double xr, double a_s) {
  sim_state *st = ctx;
  double row[7] = {t, x[0], x[1], x[2], x[3], xr, a_s};
  hd_series_push(&st->run->series, t, x[0]);
  return cli_row(st->run, t, row, 7);
}

int cmd_simulate(const cli_command *cmd, int argc, char **argv) {
  static const char *const cols[] = {"t", "x_s", "v_s", "x_u", "v_u", "x_r", "a_s"};
  cli_run r;
  sim_state st;
  hd_sinks sinks = {0};
  hd_run_result res;
  hd_figure fig = {"humpdyn simulate: body displacement", "t (s)", "x#ds#u (m)", HD_PLOT_LINE,
                   NULL};
  int rc = cli_setup_run(&r, cmd, argc, argv);
  st.run = &r;
  sinks.ctx = &st;
  sinks.grid = on_grid;
  sinks.step = cli_step_sink;
  fig.series = &r.series;
  if (rc == CLI_CONTINUE) {
    r.spec.grid_all = 1;
    rc = cli_plot_begin(&r);
  }
  if (rc == CLI_CONTINUE)
    rc = cli_open_out(&r, cols, 7);
  if (rc == CLI_CONTINUE)
    rc = cli_execute(&r, &sinks, &res);
  if (rc == CLI_CONTINUE)
    rc = cli_finish(&r, &res, NULL, NULL, &fig);
  cli_cleanup(&r);
  return rc;
}
