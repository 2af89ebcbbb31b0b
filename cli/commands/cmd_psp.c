/*
 * cmd_psp.c - `humpdyn psp`: the period-sampled peak-to-peak of x_s, `k,psp` with
 * PSP_k = max x_s - min x_s over [t_k, t_k+1) of recorded period k, from the dense
 * solution (docs/physics.md §4.5). The JSON summary adds psp_mean, psp_min, psp_max.
 * Figure: PSP_k (mm) against k, the axis at least the accuracy floor wide, a periodic PSP
 * sequence labelled with its period (hd_fig_psp, from the first CMD_PSP_KEEP values).
 */
#include <math.h>
#include <stdlib.h>

#include "cli.h"
#include "run.h"

/* PSP values kept whole for the figure's period label (1.6 MB). */
#define CMD_PSP_KEEP 200000

typedef struct psp_state {
  cli_run *run; /* first: cli_step_sink reads it */
  long n;
  double sum, min, max;
  double *keep; /* the first CMD_PSP_KEEP values (with --plot) */
  size_t nkeep;
} psp_state;

static int on_psp(void *ctx, long k, double t0, double xmin, double xmax) {
  psp_state *st = ctx;
  double psp = xmax - xmin, row[2] = {(double)k, psp};
  if (st->n == 0 || psp < st->min)
    st->min = psp;
  if (st->n == 0 || psp > st->max)
    st->max = psp;
  st->sum += psp;
  st->n++;
  hd_series_push(&st->run->series, (double)k, psp);
  if (st->keep && st->nkeep < CMD_PSP_KEEP)
    st->keep[st->nkeep++] = psp;
  return cli_row(st->run, t0, row, 2);
}

static int add_results(hd_summary *j, void *ctx) {
  const psp_state *st = ctx;
  int rc = hd_summary_result_long(j, "psp_count", st->n);
  if (rc == HD_OK)
    rc = hd_summary_result_double(j, "psp_mean_m", st->n ? st->sum / (double)st->n : NAN);
  if (rc == HD_OK)
    rc = hd_summary_result_double(j, "psp_min_m", st->n ? st->min : NAN);
  if (rc == HD_OK)
    rc = hd_summary_result_double(j, "psp_max_m", st->n ? st->max : NAN);
  return rc;
}

int cmd_psp(const cli_command *cmd, int argc, char **argv) {
  static const char *const cols[] = {"k", "psp"};
  cli_run r;
  psp_state st = {0};
  hd_sinks sinks = {0};
  hd_run_result res;
  hd_solver_config sc;
  char sub[512], title[160];
  hd_figure fig = {0};
  int rc = cli_setup_run(&r, cmd, argc, argv);
  st.run = &r;
  sinks.ctx = &st;
  sinks.psp = on_psp;
  sinks.step = cli_step_sink;
  if (rc == CLI_CONTINUE) {
    r.spec.samples_per_period = 0;
    r.spec.psp = 1;
    rc = cli_plot_begin(&r);
  }
  if (rc == CLI_CONTINUE && r.set.plot_path) {
    long rec = r.spec.record > 0 ? r.spec.record : 1;
    st.keep = malloc((rec < CMD_PSP_KEEP ? (size_t)rec : CMD_PSP_KEEP) * sizeof *st.keep);
    if (!st.keep) {
      cli_error("--plot %s: out of memory", r.set.plot_path);
      rc = CLI_EXIT_FAIL;
    }
  }
  if (rc == CLI_CONTINUE) {
    cli_figure_init(&r, &fig, HD_PLOT_PSP, &sc, sub, sizeof sub);
    snprintf(title, sizeof title,
             "humpdyn psp: peak-to-peak body displacement per period at V = %.4g km/h",
             hd_ms_to_kmh(r.model.road.p.speed));
    fig.title = title;
    rc = cli_open_out(&r, cols, 2);
  }
  if (rc == CLI_CONTINUE)
    rc = cli_execute(&r, &sinks, &res);
  if (rc == CLI_CONTINUE) {
    fig.samples = st.keep;
    fig.nsamples = st.nkeep;
    fig.total = st.n;
    rc = cli_finish(&r, &res, add_results, &st, &fig);
  }
  free(st.keep);
  cli_cleanup(&r);
  return rc;
}
