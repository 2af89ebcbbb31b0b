/*
 * cmd_poincare.c - `humpdyn poincare`: stroboscopic samples of the recorded periods,
 * `k,t,x_s,v_s,x_u,v_u` at t_k = (transient + k + phase) T, k = 0 .. record-1 (left
 * limits at hump edges, docs/physics.md §4.3). Figure: v_s against x_s.
 */
#include "cli.h"
#include "run.h"

typedef struct poincare_state {
  cli_run *run; /* first: cli_step_sink reads it */
} poincare_state;

static int on_section(void *ctx, long k, double t, const double x[4]) {
  poincare_state *st = ctx;
  double row[6] = {(double)k, t, x[0], x[1], x[2], x[3]};
  hd_series_push(&st->run->series, x[0], x[1]);
  return cli_row(st->run, t, row, 6);
}

int cmd_poincare(const cli_command *cmd, int argc, char **argv) {
  static const char *const cols[] = {"k", "t", "x_s", "v_s", "x_u", "v_u"};
  cli_run r;
  poincare_state st;
  hd_sinks sinks = {0};
  hd_run_result res;
  hd_figure fig = {"humpdyn poincare: Poincare section", "x#ds#u (m)", "v#ds#u (m/s)",
                   HD_PLOT_POINTS, NULL};
  int rc = cli_setup_run(&r, cmd, argc, argv);
  st.run = &r;
  sinks.ctx = &st;
  sinks.section = on_section;
  sinks.step = cli_step_sink;
  fig.series = &r.series;
  if (rc == CLI_CONTINUE) {
    r.spec.samples_per_period = 0;
    rc = cli_plot_begin(&r);
  }
  if (rc == CLI_CONTINUE)
    rc = cli_open_out(&r, cols, 6);
  if (rc == CLI_CONTINUE)
    rc = cli_execute(&r, &sinks, &res);
  if (rc == CLI_CONTINUE)
    rc = cli_finish(&r, &res, NULL, NULL, &fig);
  cli_cleanup(&r);
  return rc;
}
