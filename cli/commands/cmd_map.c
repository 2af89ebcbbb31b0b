/*
 * cmd_map.c - `humpdyn map`: the motion class over a grid of two parameters. Each row of
 * the grid (one value of --param2) is a sweep of --param driven by cli_sweep_execute,
 * every point classified from the initial condition (as `classify` does, without its
 * convergence rerun; `regions` classifies from the settled state instead). Rows
 * `value1,value2,motion,period,lyapunov`, value1 fastest (lyapunov 1/s, empty when there
 * is none). Figure: the categorical map of the classes (hd_fig_map), one colour each.
 * --json: the rows in results.data (cli_json_table), unsettled_points; more than a tenth
 * unsettled is a warning (cli_warn_unsettled).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "humpdyn/figure.h"
#include "sweep_run.h"

typedef struct map_state {
  cli_sweep_cmd *c;
  double value2;
  long nx, ny, j, i; /* grid size, current row and column */
  int *cat;          /* nx * ny class indices (figure) */
  unsigned char *mark; /* nx * ny: 1 where the motion left the physical range (figure) */
  long outside;        /* such points */
  unsigned out_why;    /* their reasons */
  char names[HD_FIG_MAX_SERIES][32];
  size_t ncat;
  long undecided, diverged, unsettled;
  hd_summary_table *tab; /* --json: the rows of --out */
  cli_fig_text fig;      /* --json: what the figure says */
} map_state;

static int category(map_state *st, hd_motion motion, int period) {
  char lab[32];
  cli_class_label(motion, period, lab, sizeof lab);
  for (size_t k = 0; k < st->ncat; k++)
    if (strcmp(st->names[k], lab) == 0)
      return (int)k;
  if (st->ncat == HD_FIG_MAX_SERIES)
    return -1;
  snprintf(st->names[st->ncat], sizeof st->names[0], "%s", lab);
  return (int)st->ncat++;
}

static int on_point(void *ctx, const hd_point_result *p) {
  map_state *st = ctx;
  cli_run *r = &st->c->r;
  int ok = p->status == HD_OK;
  const hd_motion motion = cli_point_motion(p);
  int period = ok ? p->summary.period : 0;
  hd_csv_writer csv;
  hd_csv_begin(&csv, r->out.fp, st->tab);
  hd_csv_value(&csv, p->value);
  hd_csv_value(&csv, st->value2);
  hd_csv_text(&csv, hd_motion_name(motion));
  hd_csv_long(&csv, period);
  hd_csv_num(&csv, ok ? p->summary.lyapunov : NAN);
  cli_csv_validity(&csv, &p->validity);
  if (hd_csv_end(&csv) != 0)
    return cli_write_failed(r, "--out", r->set.out_path);
  st->undecided += ok && cli_summary_undecided(&p->summary);
  st->unsettled += ok && cli_summary_unsettled(&p->summary);
  st->diverged += motion == HD_MOTION_DIVERGED;
  if (!p->validity.valid) {
    st->outside++;
    st->out_why |= p->validity.why;
  }
  if (st->cat && p->index >= 0 && p->index < st->nx) {
    st->cat[st->j * st->nx + p->index] = category(st, motion, period);
    if (st->mark)
      st->mark[st->j * st->nx + p->index] = !p->validity.valid;
  }
  return 0;
}

static int add_results(hd_summary *j, void *ctx) {
  const map_state *st = ctx;
  int rc = hd_summary_result_text(j, "param", st->c->info->name);
  if (rc == HD_OK)
    rc = hd_summary_result_text(j, "param2", st->c->info2->name);
  if (rc == HD_OK)
    rc = hd_summary_result_long(j, "points", st->nx * st->ny);
  if (rc == HD_OK)
    rc = hd_summary_result_text(j, "value1_unit", st->c->info->user_unit);
  if (rc == HD_OK)
    rc = hd_summary_result_text(j, "value2_unit", st->c->info2->user_unit);
  if (rc == HD_OK)
    rc = hd_summary_result_long(j, "diverged_points", st->diverged);
  if (rc == HD_OK)
    rc = hd_summary_result_long(j, "outside_points", st->outside);
  if (rc == HD_OK)
    rc = hd_summary_result_long(j, "unsettled_points", st->unsettled);
  if (rc == HD_OK)
    rc = cli_json_table_add(j, "data", st->tab, st->c->r.set.out_path);
  if (rc == HD_OK)
    rc = cli_json_figure(j, &st->fig);
  return rc;
}

static int draw(map_state *st) {
  cli_sweep_cmd *c = st->c;
  const hd_settings *s = &c->r.set;
  double *x = malloc((size_t)st->nx * sizeof *x), *y = malloc((size_t)st->ny * sizeof *y);
  const char *names[HD_FIG_MAX_SERIES];
  char sub[512], title[200], err[1024];
  hd_fig_opts o;
  int rc = CLI_CONTINUE;
  if (!x || !y) {
    free(x);
    free(y);
    cli_error("--plot %s: out of memory", s->plot_path);
    return CLI_EXIT_FAIL;
  }
  for (long i = 0; i < st->nx; i++)
    x[i] = cli_axis_value(s->sweep.from, s->sweep.to, st->nx, i);
  for (long j = 0; j < st->ny; j++)
    y[j] = cli_axis_value(s->sweep.from2, s->sweep.to2, st->ny, j);
  for (size_t k = 0; k < st->ncat; k++)
    names[k] = st->names[k];
  hd_fig_opts_default(&o);
  snprintf(title, sizeof title, "humpdyn map: motion over %s and %s", c->info->name,
           c->info2->name);
  o.title = title;
  o.subtitle = cli_sweep_describe(c, 0, sub, sizeof sub);
  o.xlabel = c->info->label;
  o.ylabel = c->info2->label;
  if (st->outside) { /* hatched: outside the physical range */
    o.cell_mark = st->mark;
    snprintf(title + strlen(title), sizeof title - strlen(title),
             "; hatched: outside the model (%s)", hd_outside_name(st->out_why));
  }
  if (hd_fig_map(s->plot_path, &o, x, (size_t)st->nx, y, (size_t)st->ny, st->cat, names,
                 st->ncat ? st->ncat : 1, err, sizeof err) != HD_OK) {
    cli_error("%s", err);
    rc = CLI_EXIT_FAIL;
  } else {
    st->fig.drawn = 1;
    snprintf(st->fig.subtitle, sizeof st->fig.subtitle, "%s", sub);
  }
  free(x);
  free(y);
  return rc;
}

int cmd_map(const cli_command *cmd, int argc, char **argv) {
  static const char *const cols[] = {"value1", "value2",       "motion",          "period",
                                     "lyapunov", "valid",       "valid_reason",    "outside_fraction"};
  cli_sweep_cmd *c = calloc(1, sizeof *c);
  map_state st;
  cli_sweeper sp;
  cli_classify_hook hook;
  int rc;
  if (!c) {
    cli_error("out of memory");
    return CLI_EXIT_FAIL;
  }
  memset(&st, 0, sizeof st);
  st.c = c;
  rc = cli_sweep_setup(c, cmd, argc, argv, CLI_SW_REQUIRED | CLI_SW_MAP);
  if (rc == CLI_CONTINUE) {
    st.nx = c->r.set.sweep.points;
    st.ny = c->r.set.sweep.points2;
    if (c->r.set.plot_path && (st.nx > 100000 || st.nx * st.ny > 4000000L)) {
      cli_error("--plot: a map of %ld x %ld points is too large to draw (at most 100000 per "
                "axis and 4e6 in all)",
                st.nx, st.ny);
      rc = CLI_EXIT_USAGE;
    }
  }
  if (rc == CLI_CONTINUE && c->r.set.plot_path) {
    st.cat = malloc((size_t)(st.nx * st.ny) * sizeof *st.cat);
    st.mark = calloc((size_t)(st.nx * st.ny), 1);
    if (!st.cat || !st.mark) {
      cli_error("--plot: out of memory");
      rc = CLI_EXIT_FAIL;
    }
    for (long k = 0; st.cat && k < st.nx * st.ny; k++)
      st.cat[k] = -1;
  }
  if (rc == CLI_CONTINUE)
    rc = cli_open_out(&c->r, cols, 8);
  if (rc == CLI_CONTINUE)
    rc = cli_json_table(&c->r, cols, 8, &st.tab);
  if (rc == CLI_CONTINUE) {
    const hd_settings *s = &c->r.set;
    cli_classify_hook_init(&hook, &c->cfg[0], 0, 0);
    /* the sweep's own run is a formality: the hook classifies from the initial condition */
    c->cfg[0].spec.transient = 0;
    c->cfg[0].spec.record = 1;
    cli_sweeper_start(&sp, &c->r, st.nx * st.ny);
    for (long j = 0; j < st.ny && rc == CLI_CONTINUE; j++) {
      st.j = j;
      st.value2 = cli_axis_value(s->sweep.from2, s->sweep.to2, st.ny, j);
      hd_sweep *sw = cli_sweep_make(c, 0, 0, 0, st.value2);
      if (!sw) {
        rc = CLI_EXIT_FAIL;
        break;
      }
      cli_classify_hook_install(&hook, sw);
      rc = cli_sweep_execute(&sp, sw, on_point, &st);
      hd_sweep_free(sw);
    }
    cli_sweeper_finish(&sp);
  }
  if (rc == CLI_CONTINUE && st.undecided)
    fprintf(stderr,
            "humpdyn: warning: the classification of %ld points hit a solver error: "
            "motion unsettled\n",
            st.undecided);
  if (rc == CLI_CONTINUE)
    cli_warn_unsettled(c, st.unsettled, st.nx * st.ny);
  if (rc == CLI_CONTINUE)
    cli_warn_outside_points(&c->r.set, st.outside, st.nx * st.ny, st.out_why);
  if (rc == CLI_CONTINUE && c->r.set.plot_path)
    rc = draw(&st);
  if (rc == CLI_CONTINUE)
    rc = cli_finish(&c->r, NULL, add_results, &st, NULL);
  free(st.cat);
  free(st.mark);
  hd_summary_table_free(st.tab);
  cli_sweep_cleanup(c);
  free(c);
  return rc;
}
