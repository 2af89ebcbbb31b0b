/*
 * cmd_regions.c - `humpdyn regions`: a sweep merged into maximal intervals of one class
 * (motion type and period), the paper's regions A/B/C, with the boundaries located.
 *
 *  1. The grid: --points values of --param, each classified from the initial condition
 *     (hd_classify_run with the run's transient and record, as `classify` without the
 *     convergence rerun), driven by the sweep engine (cli_sweep_execute).
 *  2. Bisection: while two neighbouring values of different class are more than
 *     --resolution apart, the midpoint is classified (cli_points_execute, all open
 *     brackets of a round in parallel) and inserted. A third class met at a midpoint opens
 *     two brackets; a class narrower than the grid spacing is found only if a midpoint
 *     lands in it.
 *  3. Intervals: runs of one class in increasing value; a boundary is the middle of its
 *     final bracket, so the intervals are contiguous and cover [min(from,to), max(from,to)].
 * Rows `from,to,motion,period` (period 0 unless periodic). Figure: the intervals as
 * coloured bars in a strip, above them the largest Lyapunov exponent of every classified
 * value, coloured by class. --json: the rows in results.data (cli_json_table),
 * unsettled_points (grid and midpoints); more than a tenth of the classified values
 * unsettled is a warning (cli_warn_unsettled).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "humpdyn/figure.h"
#include "sweep_run.h"

typedef struct sample {
  double v;           /* value, user unit */
  const char *motion; /* static */
  int period;
  double lyap; /* 1/s, NaN if none */
} sample;

typedef struct interval {
  double from, to;
  const char *motion;
  int period;
} interval;

typedef struct regions_state {
  cli_sweep_cmd *c;
  cli_classify_hook hook;
  sample *s;
  size_t n, cap;
  sample *mid; /* a round's midpoints */
  size_t nmid;
  interval *iv; /* the result */
  size_t niv;
  long classified, undecided, unsettled;
  hd_summary_table *tab; /* --json: the rows of --out */
  cli_fig_text fig;      /* --json: what the figure says */
  int failed; /* a midpoint's model could not be built */
  char why[600];
} regions_state;

static int same_class(const sample *a, const sample *b) {
  return strcmp(a->motion, b->motion) == 0 && a->period == b->period;
}

static int on_grid(void *ctx, const hd_point_result *p) {
  regions_state *st = ctx;
  sample *x;
  if (st->n == st->cap) {
    size_t cap = st->cap ? 2 * st->cap : 64;
    sample *ns = realloc(st->s, cap * sizeof *ns);
    if (!ns) {
      cli_error("out of memory");
      return CLI_EXIT_FAIL;
    }
    st->s = ns;
    st->cap = cap;
  }
  x = &st->s[st->n++];
  x->v = p->value;
  x->motion = p->status == HD_OK ? p->summary.motion : "diverged";
  x->period = p->status == HD_OK ? p->summary.period : 0;
  x->lyap = p->status == HD_OK ? p->summary.lyapunov : NAN;
  st->classified++;
  st->undecided += p->status == HD_OK && cli_summary_undecided(&p->summary);
  st->unsettled += p->status == HD_OK && cli_summary_unsettled(&p->summary);
  return 0;
}

static void *mid_alloc(void *ctx) {
  regions_state *st = ctx;
  return hd_classify_alloc(&st->hook.sc, &st->hook.opts, NULL, 0);
}

static void mid_free(void *ctx, void *ws) {
  (void)ctx;
  hd_classify_free(ws);
}

static int mid_compute(void *ctx, void *ws, long i) {
  regions_state *st = ctx;
  sample *x = &st->mid[i];
  hd_model m;
  hd_classify_result res;
  hd_point_summary sum;
  char err[512];
  if (cli_sweep_point_model(st->c, 0, x->v, &m, err, sizeof err) != HD_OK) {
#ifdef _OPENMP
#pragma omp critical(regions_fail)
#endif
    {
      if (!st->failed)
        snprintf(st->why, sizeof st->why, "%s = %.9g %s: %s", st->c->info->name, x->v,
                 st->c->info->user_unit, err);
      st->failed = 1;
    }
    x->motion = "invalid";
    return HD_OK;
  }
  /* the engine of the grid's points: the batched classification (one lane; a lane's result
   * does not depend on the others), or the scalar one where it cannot classify */
  int brc = HD_EINVAL;
  if (st->hook.batched) {
    hd_batch_config bc = st->hook.batch;
    bc.threads = 1;
    brc = hd_classify_batch(&bc, &st->hook.opts, 0, 1, &m, NULL, &res);
    if (brc == HD_OK && res.status == HD_EINVAL)
      brc = HD_EINVAL;
  }
  if (brc != HD_OK)
    hd_classify_run(ws, &m, NULL, &res);
  cli_summary_from(&sum, &res);
  x->motion = sum.motion;
  x->period = sum.period;
  x->lyap = sum.lyapunov;
  if (cli_summary_undecided(&sum))
    x->period = -1; /* counted in mid_done */
  else if (cli_summary_unsettled(&sum))
    x->period = -2; /* counted in mid_done */
  return HD_OK;
}

static int mid_done(void *ctx, long i) {
  regions_state *st = ctx;
  st->classified++;
  if (st->mid[i].period < 0) {
    if (st->mid[i].period == -1)
      st->undecided++;
    else
      st->unsettled++;
    st->mid[i].period = 0;
  }
  return 0;
}

/* One bisection round: midpoints of the open brackets. @return CLI_CONTINUE when nothing
 * was left to refine (*more = 0) or the round went well. */
static int refine_round(regions_state *st, cli_sweeper *sp, double res, int *more) {
  size_t k = 0;
  *more = 0;
  free(st->mid);
  st->mid = malloc((st->n ? st->n : 1) * sizeof *st->mid);
  if (!st->mid) {
    cli_error("out of memory");
    return CLI_EXIT_FAIL;
  }
  for (size_t i = 0; i + 1 < st->n; i++) {
    double a = st->s[i].v, b = st->s[i + 1].v, m = 0.5 * (a + b);
    if (same_class(&st->s[i], &st->s[i + 1]) || !(b - a > res) || !(m > a && m < b))
      continue;
    st->mid[k].v = m;
    st->mid[k].period = 0;
    st->mid[k].lyap = NAN;
    st->mid[k].motion = "unknown";
    k++;
  }
  st->nmid = k;
  if (!k)
    return CLI_CONTINUE;
  *more = 1;
  sp->total += (long)k;
  int rc = cli_points_execute(sp, (long)k, (int)st->c->r.set.run.threads, st, mid_alloc, mid_free,
                              mid_compute, mid_done);
  if (rc != CLI_CONTINUE)
    return rc;
  if (st->failed) {
    cli_error("%s", st->why);
    return CLI_EXIT_FAIL;
  }
  /* merge the midpoints (sorted, each inside its bracket) into the samples */
  sample *merged = malloc((st->n + k) * sizeof *merged);
  if (!merged) {
    cli_error("out of memory");
    return CLI_EXIT_FAIL;
  }
  size_t a = 0, b = 0, n = 0;
  while (a < st->n || b < k)
    merged[n++] = (b >= k || (a < st->n && st->s[a].v < st->mid[b].v)) ? st->s[a++] : st->mid[b++];
  free(st->s);
  st->s = merged;
  st->n = n;
  st->cap = n;
  return CLI_CONTINUE;
}

static int cmp_sample(const void *a, const void *b) {
  double x = ((const sample *)a)->v, y = ((const sample *)b)->v;
  return x < y ? -1 : x > y;
}

/* The maximal runs of one class as intervals [from, to] (st->iv). */
static int make_intervals(regions_state *st) {
  const hd_settings *s = &st->c->r.set;
  double lo = fmin(s->sweep.from, s->sweep.to), hi = fmax(s->sweep.from, s->sweep.to);
  size_t i0 = 0;
  st->niv = 0;
  st->iv = malloc((st->n ? st->n : 1) * sizeof *st->iv);
  if (!st->iv) {
    cli_error("out of memory");
    return CLI_EXIT_FAIL;
  }
  for (size_t i = 1; i <= st->n; i++) {
    if (i < st->n && same_class(&st->s[i], &st->s[i0]))
      continue;
    interval *v = &st->iv[st->niv++];
    v->from = i0 == 0 ? lo : 0.5 * (st->s[i0 - 1].v + st->s[i0].v);
    v->to = i == st->n ? hi : 0.5 * (st->s[i - 1].v + st->s[i].v);
    v->motion = st->s[i0].motion;
    v->period = st->s[i0].period;
    i0 = i;
  }
  return CLI_CONTINUE;
}

static int write_rows(regions_state *st) {
  cli_run *r = &st->c->r;
  for (size_t i = 0; i < st->niv; i++) {
    cli_csv csv;
    cli_csv_begin_table(&csv, r->out.fp, st->tab);
    cli_csv_value(&csv, st->iv[i].from);
    cli_csv_value(&csv, st->iv[i].to);
    cli_csv_text(&csv, st->iv[i].motion);
    cli_csv_long(&csv, st->iv[i].period);
    if (cli_csv_end(&csv) != 0)
      return cli_write_failed(r, "--out", r->set.out_path);
  }
  return CLI_CONTINUE;
}

static int add_results(hd_summary *j, void *ctx) {
  const regions_state *st = ctx;
  int rc = hd_summary_result_text(j, "param", st->c->info->name);
  if (rc == HD_OK)
    rc = hd_summary_result_text(j, "value_unit", st->c->info->user_unit);
  if (rc == HD_OK)
    rc = hd_summary_result_long(j, "intervals", (long)st->niv);
  if (rc == HD_OK)
    rc = hd_summary_result_long(j, "classified_points", st->classified);
  if (rc == HD_OK)
    rc = hd_summary_result_long(j, "unsettled_points", st->unsettled);
  if (rc == HD_OK)
    rc = hd_summary_result_double(j, "resolution", st->c->r.set.sweep.resolution);
  if (rc == HD_OK)
    rc = cli_json_table_add(j, "data", st->tab, st->c->r.set.out_path);
  if (rc == HD_OK)
    rc = cli_json_figure(j, &st->fig);
  return rc;
}

/* Figure: per class, the largest Lyapunov exponent of its classified values (markers) and
 * its intervals as a thick bar in a strip below the data (named in the legend); a class
 * without exponents (diverged) shows only as its bar. */
static int draw(regions_state *st) {
  cli_sweep_cmd *c = st->c;
  cli_run *r = &c->r;
  char labels[HD_FIG_MAX_SERIES / 2][32], sub[512], title[160], err[1024];
  size_t ncls = 0, ns = 0;
  int color[HD_FIG_MAX_SERIES / 2];
  hd_fig_series s[HD_FIG_MAX_SERIES];
  hd_fig_opts o;
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  int rc = CLI_CONTINUE;
  /* room: every sample once (markers), every interval as 3 values (from, to, NaN) */
  double *mx = malloc((st->n + 1) * sizeof *mx), *my = malloc((st->n + 1) * sizeof *my);
  double *bx = malloc((3 * st->niv + 1) * sizeof *bx), *by = malloc((3 * st->niv + 1) * sizeof *by);
  size_t mused = 0, bused = 0;
  if (!mx || !my || !bx || !by) {
    rc = CLI_EXIT_FAIL;
    cli_error("--plot %s: out of memory", r->set.plot_path);
  }
  for (size_t i = 0; rc == CLI_CONTINUE && i < st->n; i++)
    if (isfinite(st->s[i].lyap)) {
      lo = fmin(lo, st->s[i].lyap);
      hi = fmax(hi, st->s[i].lyap);
    }
  if (!(lo <= hi))
    lo = hi = 0.0;
  double span = fmax(hi - lo, fmax(0.2 * fabs(hi), 1e-3));
  double ybar = lo - 0.12 * span;
  /* the classes, in order of first appearance along the axis (at most 8) */
  for (size_t i = 0; rc == CLI_CONTINUE && i < st->niv && ncls < HD_FIG_MAX_SERIES / 2; i++) {
    char lab[32];
    size_t k;
    cli_class_label(st->iv[i].motion, st->iv[i].period, lab, sizeof lab);
    for (k = 0; k < ncls && strcmp(labels[k], lab) != 0; k++)
      ;
    if (k < ncls)
      continue;
    snprintf(labels[ncls], sizeof labels[ncls], "%s", lab);
    color[ncls++] = cli_class_color(st->iv[i].motion, st->iv[i].period);
  }
  for (size_t k = 0; rc == CLI_CONTINUE && k < ncls; k++) {
    size_t m0 = mused, b0 = bused;
    for (size_t i = 0; i < st->n; i++) {
      char lab[32];
      if (strcmp(cli_class_label(st->s[i].motion, st->s[i].period, lab, sizeof lab), labels[k]) ==
              0 &&
          isfinite(st->s[i].lyap)) {
        mx[mused] = st->s[i].v;
        my[mused++] = st->s[i].lyap;
      }
    }
    for (size_t i = 0; i < st->niv; i++) {
      char lab[32];
      if (strcmp(cli_class_label(st->iv[i].motion, st->iv[i].period, lab, sizeof lab), labels[k]) !=
          0)
        continue;
      bx[bused] = st->iv[i].from;
      by[bused++] = ybar;
      bx[bused] = st->iv[i].to;
      by[bused++] = ybar;
      bx[bused] = st->iv[i].to;
      by[bused++] = NAN;
    }
    memset(&s[ns], 0, sizeof s[ns]);
    s[ns].name = labels[k];
    s[ns].x = bx + b0;
    s[ns].y = by + b0;
    s[ns].n = bused - b0;
    s[ns].style = HD_FIG_LINE;
    s[ns].color = color[k];
    s[ns].size = 8.0;
    ns++;
    if (mused > m0) {
      memset(&s[ns], 0, sizeof s[ns]);
      s[ns].x = mx + m0;
      s[ns].y = my + m0;
      s[ns].n = mused - m0;
      s[ns].style = HD_FIG_MARKERS;
      s[ns].color = color[k];
      s[ns].size = st->n > 300 ? 1.0 : 2.0;
      ns++;
    }
  }
  if (rc == CLI_CONTINUE) {
    hd_fig_opts_default(&o);
    snprintf(title, sizeof title, "humpdyn regions: motion against %s", c->info->name);
    o.title = title;
    o.subtitle = cli_sweep_describe(c, 0, sub, sizeof sub);
    o.xlabel = c->info->label;
    o.ylabel = "largest Lyapunov exponent #gl#d1#u (1/s)";
    o.ymin = lo - 0.2 * span;
    o.ymax = hi + 0.1 * span;
    if (hd_fig_xy(r->set.plot_path, &o, s, ns, err, sizeof err) != HD_OK) {
      cli_error("%s", err);
      rc = CLI_EXIT_FAIL;
    } else {
      st->fig.drawn = 1;
      snprintf(st->fig.subtitle, sizeof st->fig.subtitle, "%s", sub);
    }
  }
  free(mx);
  free(my);
  free(bx);
  free(by);
  return rc;
}

int cmd_regions(const cli_command *cmd, int argc, char **argv) {
  static const char *const cols[] = {"from", "to", "motion", "period"};
  cli_sweep_cmd *c = calloc(1, sizeof *c);
  regions_state st;
  cli_sweeper sp;
  int rc;
  if (!c) {
    cli_error("out of memory");
    return CLI_EXIT_FAIL;
  }
  memset(&st, 0, sizeof st);
  st.c = c;
  rc = cli_sweep_setup(c, cmd, argc, argv, CLI_SW_REQUIRED | CLI_SW_MIN2);
  if (rc == CLI_CONTINUE)
    rc = cli_open_out(&c->r, cols, 4);
  if (rc == CLI_CONTINUE)
    rc = cli_json_table(&c->r, cols, 4, &st.tab);
  if (rc == CLI_CONTINUE) {
    hd_sweep *sw;
    cli_classify_hook_init(&st.hook, &c->cfg[0], 0, 0);
    /* the sweep's own run is a formality: the hook classifies from the initial condition */
    c->cfg[0].spec.transient = 0;
    c->cfg[0].spec.record = 1;
    sw = cli_sweep_make(c, 0, 0, 0, 0.0);
    if (!sw) {
      rc = CLI_EXIT_FAIL;
    } else {
      cli_classify_hook_install(&st.hook, sw);
      cli_sweeper_start(&sp, &c->r, c->r.set.sweep.points);
      rc = cli_sweep_execute(&sp, sw, on_grid, &st);
      hd_sweep_free(sw);
      if (rc == CLI_CONTINUE)
        qsort(st.s, st.n, sizeof *st.s, cmp_sample);
      for (int more = 1; rc == CLI_CONTINUE && more;)
        rc = refine_round(&st, &sp, c->r.set.sweep.resolution, &more);
      cli_sweeper_finish(&sp);
    }
  }
  if (rc == CLI_CONTINUE && st.undecided)
    fprintf(stderr,
            "humpdyn: warning: the classification of %ld values hit a solver error: "
            "counted as unsettled\n",
            st.undecided);
  if (rc == CLI_CONTINUE)
    cli_warn_unsettled(c, st.unsettled, st.classified);
  if (rc == CLI_CONTINUE)
    rc = make_intervals(&st);
  if (rc == CLI_CONTINUE)
    rc = write_rows(&st);
  if (rc == CLI_CONTINUE && c->r.set.plot_path)
    rc = draw(&st);
  if (rc == CLI_CONTINUE)
    rc = cli_finish(&c->r, NULL, add_results, &st, NULL);
  free(st.iv);
  free(st.s);
  free(st.mid);
  hd_summary_table_free(st.tab);
  cli_sweep_cleanup(c);
  free(c);
  return rc;
}
