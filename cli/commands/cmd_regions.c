/*
 * cmd_regions.c - `humpdyn regions`: a sweep merged into maximal intervals of one class
 * (motion type and period), the paper's regions A/B/C, with the boundaries located by the
 * library's region finder (include/humpdyn/regions.h, docs/physics.md §4.8), the one
 * `paper` uses too.
 *
 *  1. The grid: --points values of --param, driven by the sweep engine
 *     (cli_sweep_execute). Each point is classified from its settled state: the sweep runs
 *     it from the initial condition over --transient periods (and one recorded), and the
 *     hook classifies from that final state (cli_classify_hook_init with from_final: a
 *     short tangent-alignment transient, then --record periods). With --phase != 0 the
 *     final state is not at the road's phase 0, so the hook classifies from the initial
 *     condition with the full transient instead (and the sweep's own run is skipped).
 *  2. Bisection (hd_regions_find): while two neighbouring values of different class are
 *     more than --resolution apart, their midpoint is classified the same way, as a
 *     one-point sweep (cli_points_execute: all open brackets of a round in parallel) and
 *     inserted. A third class met at a midpoint opens two brackets; a class narrower than
 *     the grid spacing is found only if a midpoint lands in it.
 *  3. Intervals: runs of one class in increasing value, each from its first to its last
 *     classified value; between two intervals lies the bracket of their boundary, at most
 *     --resolution wide.
 * Rows `from,to,motion,period` (period 0 unless periodic). Figure: the intervals as
 * coloured bars in a strip (a bar ends at the middle of its boundary's bracket), above them
 * the largest Lyapunov exponent of every classified value, coloured by class. --json: the
 * rows in results.data (cli_json_table), unsettled_points (grid and midpoints); more than a
 * tenth of the classified values unsettled is a warning (cli_warn_unsettled).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "humpdyn/figure.h"
#include "humpdyn/regions.h"
#include "sweep_run.h"

typedef struct regions_state {
  cli_sweep_cmd *c;
  cli_sweeper *sp;
  cli_classify_hook hook;
  double *v;            /* the grid's values (user unit), in the order they came */
  hd_region_class *cls; /* and their classes */
  size_t n, cap;
  double *lyap; /* 1/s (NaN if none), by sample id: the grid, then the midpoints */
  size_t nlyap, caplyap;
  /* a round's midpoints */
  const double *mv;
  hd_region_class *mcls;
  double *mlyap;
  int *mflag;    /* 1 undecided, 2 unsettled */
  hd_regions rg; /* the result */
  long classified, undecided, unsettled;
  long outside;     /* classified values whose motion left the physical range */
  unsigned out_why; /* their reasons */
  hd_summary_table *tab; /* --json: the rows of --out */
  cli_fig_text fig;      /* --json: what the figure says */
  int failed;            /* a midpoint's model could not be built or run */
  char why[600];
} regions_state;

/* the class of a sweep result: its summary, "diverged" for a failed run */
static hd_region_class class_of(const hd_point_result *p) {
  hd_region_class k;
  k.motion = p->status == HD_OK ? p->summary.motion : HD_MOTION_DIVERGED;
  k.period = p->status == HD_OK ? p->summary.period : 0;
  k.outside = !p->validity.valid;
  return k;
}

static int push_lyap(regions_state *st, double l) {
  if (st->nlyap == st->caplyap) {
    size_t cap = st->caplyap ? 2 * st->caplyap : 64;
    double *nl = realloc(st->lyap, cap * sizeof *nl);
    if (!nl)
      return -1;
    st->lyap = nl;
    st->caplyap = cap;
  }
  st->lyap[st->nlyap++] = l;
  return 0;
}

static int on_grid(void *ctx, const hd_point_result *p) {
  regions_state *st = ctx;
  if (st->n == st->cap) {
    size_t cap = st->cap ? 2 * st->cap : 64;
    double *nv = realloc(st->v, cap * sizeof *nv);
    if (nv)
      st->v = nv;
    hd_region_class *nc = nv ? realloc(st->cls, cap * sizeof *nc) : NULL;
    if (nc)
      st->cls = nc;
    if (!nc) {
      cli_error("out of memory");
      return CLI_EXIT_FAIL;
    }
    st->cap = cap;
  }
  st->v[st->n] = p->value;
  st->cls[st->n] = class_of(p);
  st->n++;
  if (push_lyap(st, p->status == HD_OK ? p->summary.lyapunov : NAN)) {
    cli_error("out of memory");
    return CLI_EXIT_FAIL;
  }
  st->classified++;
  st->undecided += p->status == HD_OK && cli_summary_undecided(&p->summary);
  st->unsettled += p->status == HD_OK && cli_summary_unsettled(&p->summary);
  if (!p->validity.valid) {
    st->outside++;
    st->out_why |= p->validity.why;
  }
  return 0;
}

/* ---- the midpoints: each a one-point sweep of the same configuration ------------------ */

typedef struct mid_worker {
  cli_sweep_cmd cmd; /* a copy of the command, read-only but for its sweep range */
  hd_point_result res;
  int got;
} mid_worker;

static void *mid_alloc(void *ctx) {
  regions_state *st = ctx;
  mid_worker *w = malloc(sizeof *w);
  if (!w)
    return NULL;
  memcpy(&w->cmd, st->c, sizeof w->cmd);
  hd_settings *s = &w->cmd.cfg[0].set;
  s->sweep.points = 1;
  s->sweep.mode = HD_SWEEP_FRESH;
  s->run.threads = 1;
  return w;
}

static void mid_free(void *ctx, void *ws) {
  (void)ctx;
  free(ws);
}

static int on_mid(void *ctx, const hd_point_result *p) {
  mid_worker *w = ctx;
  w->res.status = p->status;
  w->res.summary = p->summary;
  w->res.validity = p->validity;
  memcpy(w->res.msg, p->msg, sizeof w->res.msg);
  w->got = 1;
  return 0;
}

static void mid_fail(regions_state *st, double v, const char *err) {
#ifdef _OPENMP
#pragma omp critical(regions_fail)
#endif
  {
    if (!st->failed)
      snprintf(st->why, sizeof st->why, "%s = %.9g %s: %s", st->c->info->name, v,
               st->c->info->user_unit, err);
    st->failed = 1;
  }
}

static int mid_compute(void *ctx, void *ws, long i) {
  regions_state *st = ctx;
  mid_worker *w = ws;
  double v = st->mv[i];
  hd_settings *s = &w->cmd.cfg[0].set;
  hd_model m;
  char err[512];
  st->mcls[i].motion = HD_MOTION_INVALID;
  st->mcls[i].period = 0;
  st->mlyap[i] = NAN;
  st->mflag[i] = 0;
  /* a model that cannot be built is an error (the grid's neighbours could be built) */
  if (cli_sweep_point_model(st->c, 0, v, &m, err, sizeof err) != HD_OK) {
    mid_fail(st, v, err);
    return HD_OK;
  }
  s->sweep.from = s->sweep.to = v;
  hd_sweep *sw = cli_sweep_make(&w->cmd, 0, 0, 0, 0.0);
  if (!sw) {
    mid_fail(st, v, "cannot set up its sweep");
    return HD_OK;
  }
  cli_classify_hook_install(&st->hook, sw);
  hd_sweep_sinks sinks = {w, on_mid, NULL};
  w->got = 0;
  int rc = hd_sweep_run(sw, &sinks, NULL);
  hd_sweep_free(sw);
  if (rc != HD_OK || !w->got) {
    mid_fail(st, v, rc == HD_ENOMEM ? "out of memory" : hd_strerror(rc));
    return HD_OK;
  }
  st->mcls[i] = class_of(&w->res);
  {
    const unsigned why = w->res.validity.why;
#ifdef _OPENMP
#pragma omp atomic
#endif
    st->out_why |= why;
  }
  if (w->res.status == HD_OK) {
    st->mlyap[i] = w->res.summary.lyapunov;
    st->mflag[i] = cli_summary_undecided(&w->res.summary)   ? 1
                   : cli_summary_unsettled(&w->res.summary) ? 2
                                                            : 0;
  }
  return HD_OK;
}

static int mid_done(void *ctx, long i) {
  regions_state *st = ctx;
  st->classified++;
  st->undecided += st->mflag[i] == 1;
  st->unsettled += st->mflag[i] == 2;
  st->outside += st->mcls[i].outside;
  if (push_lyap(st, st->mlyap[i])) {
    cli_error("out of memory");
    return CLI_EXIT_FAIL;
  }
  return 0;
}

/* hd_regions_find's callback: one bisection round */
static int classify_round(void *ctx, size_t n, const double *values, hd_region_class *out) {
  regions_state *st = ctx;
  int rc = CLI_EXIT_FAIL;
  st->mv = values;
  st->mcls = out;
  st->mlyap = malloc(n * sizeof *st->mlyap);
  st->mflag = malloc(n * sizeof *st->mflag);
  if (!st->mlyap || !st->mflag) {
    cli_error("out of memory");
  } else {
    st->sp->total += (long)n;
    rc = cli_points_execute(st->sp, (long)n, (int)st->c->r.set.run.threads, st, mid_alloc, mid_free,
                            mid_compute, mid_done);
    if (rc == CLI_CONTINUE && st->failed) {
      cli_error("%s", st->why);
      rc = CLI_EXIT_FAIL;
    }
  }
  free(st->mlyap);
  free(st->mflag);
  st->mlyap = NULL;
  st->mflag = NULL;
  return rc == CLI_CONTINUE ? 0 : rc;
}

/* the finder over the grid; on an MPI worker (no grid: rank 0 has it) nothing */
static int find(regions_state *st) {
  if (st->n == 0)
    return CLI_CONTINUE;
  int rc = hd_regions_find(st->v, st->cls, st->n, st->c->r.set.sweep.resolution, classify_round, st,
                           &st->rg);
  if (rc == HD_OK)
    return CLI_CONTINUE;
  if (rc == HD_ENOMEM || rc == HD_EINVAL) {
    cli_error("regions: %s", rc == HD_ENOMEM ? "out of memory" : "bad grid or --resolution");
    return CLI_EXIT_FAIL;
  }
  return rc; /* the exit code of a round (printed) */
}

static int write_rows(regions_state *st) {
  cli_run *r = &st->c->r;
  for (size_t i = 0; i < st->rg.niv; i++) {
    const hd_region_interval *iv = &st->rg.iv[i];
    hd_csv_writer csv;
    hd_csv_begin(&csv, r->out.fp, st->tab);
    hd_csv_value(&csv, iv->from);
    hd_csv_value(&csv, iv->to);
    hd_csv_text(&csv, hd_motion_name(iv->cls.motion));
    hd_csv_long(&csv, iv->cls.period);
    hd_csv_bool(&csv, !iv->cls.outside);
    if (hd_csv_end(&csv) != 0)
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
    rc = hd_summary_result_long(j, "intervals", (long)st->rg.niv);
  if (rc == HD_OK)
    rc = hd_summary_result_long(j, "classified_points", st->classified);
  if (rc == HD_OK)
    rc = hd_summary_result_long(j, "outside_points", st->outside);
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

/* where interval i's bar starts and ends: the middles of its boundaries' brackets (the
 * strip is contiguous), the range's ends at the ends */
static double bar_from(const hd_regions *g, size_t i) {
  return i == 0 ? g->iv[0].from : 0.5 * (g->bd[i - 1].lo + g->bd[i - 1].hi);
}
static double bar_to(const hd_regions *g, size_t i) {
  return i + 1 == g->niv ? g->iv[i].to : 0.5 * (g->bd[i].lo + g->bd[i].hi);
}

/* Figure: per class, the largest Lyapunov exponent of its classified values (markers) and
 * its intervals as a thick bar in a strip below the data (named in the legend); a class
 * without exponents (diverged) shows only as its bar. */
static int draw(regions_state *st) {
  cli_sweep_cmd *c = st->c;
  cli_run *r = &c->r;
  const hd_regions *g = &st->rg;
  char labels[HD_FIG_MAX_SERIES / 2][32], sub[512], title[160], err[1024];
  size_t ncls = 0, ns = 0;
  int color[HD_FIG_MAX_SERIES / 2];
  hd_fig_series s[HD_FIG_MAX_SERIES];
  hd_fig_opts o;
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  int rc = CLI_CONTINUE;
  /* room: every sample once (markers), every interval as 3 values (from, to, NaN) */
  double *mx = malloc((g->ns + 1) * sizeof *mx), *my = malloc((g->ns + 1) * sizeof *my);
  double *bx = malloc((3 * g->niv + 1) * sizeof *bx), *by = malloc((3 * g->niv + 1) * sizeof *by);
  size_t mused = 0, bused = 0;
  if (!mx || !my || !bx || !by) {
    rc = CLI_EXIT_FAIL;
    cli_error("--plot %s: out of memory", r->set.plot_path);
  }
#define LYAP(i) ((size_t)g->s[i].id < st->nlyap ? st->lyap[g->s[i].id] : NAN)
  for (size_t i = 0; rc == CLI_CONTINUE && i < g->ns; i++)
    if (isfinite(LYAP(i))) {
      lo = fmin(lo, LYAP(i));
      hi = fmax(hi, LYAP(i));
    }
  if (!(lo <= hi))
    lo = hi = 0.0;
  double span = fmax(hi - lo, fmax(0.2 * fabs(hi), 1e-3));
  double ybar = lo - 0.12 * span;
  /* the classes, in order of first appearance along the axis (at most 8) */
  for (size_t i = 0; rc == CLI_CONTINUE && i < g->niv && ncls < HD_FIG_MAX_SERIES / 2; i++) {
    char lab[32];
    size_t k;
    cli_class_label(g->iv[i].cls.motion, g->iv[i].cls.period, lab, sizeof lab);
    for (k = 0; k < ncls && strcmp(labels[k], lab) != 0; k++)
      ;
    if (k < ncls)
      continue;
    snprintf(labels[ncls], sizeof labels[ncls], "%s", lab);
    color[ncls++] = cli_class_color(g->iv[i].cls.motion, g->iv[i].cls.period);
  }
  for (size_t k = 0; rc == CLI_CONTINUE && k < ncls; k++) {
    size_t m0 = mused, b0 = bused;
    for (size_t i = 0; i < g->ns; i++) {
      char lab[32];
      if (strcmp(cli_class_label(g->s[i].cls.motion, g->s[i].cls.period, lab, sizeof lab),
                 labels[k]) == 0 &&
          isfinite(LYAP(i))) {
        mx[mused] = g->s[i].value;
        my[mused++] = LYAP(i);
      }
    }
    for (size_t i = 0; i < g->niv; i++) {
      char lab[32];
      if (strcmp(cli_class_label(g->iv[i].cls.motion, g->iv[i].cls.period, lab, sizeof lab),
                 labels[k]) != 0)
        continue;
      bx[bused] = bar_from(g, i);
      by[bused++] = ybar;
      bx[bused] = bar_to(g, i);
      by[bused++] = ybar;
      bx[bused] = bar_to(g, i);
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
      s[ns].size = g->ns > 300 ? 1.0 : 2.0;
      ns++;
    }
  }
#undef LYAP
  if (rc == CLI_CONTINUE) {
    hd_fig_opts_default(&o);
    snprintf(title, sizeof title, "humpdyn regions: motion against %s", c->info->name);
    o.title = title;
    o.subtitle = cli_sweep_describe(c, 0, sub, sizeof sub);
    o.xlabel = c->info->label;
    o.ylabel = "largest Lyapunov exponent #gl#d1#u (1/s)";
    o.ymin = lo - 0.2 * span;
    o.ymax = hi + 0.1 * span;
    /* the intervals whose motion left the physical range: hatched, named in a note */
    double hb[2 * 64];
    size_t nh = 0;
    for (size_t i = 0; i < g->niv && nh < 64; i++)
      if (g->iv[i].cls.outside) {
        hb[2 * nh] = bar_from(g, i);
        hb[2 * nh + 1] = bar_to(g, i);
        nh++;
      }
    if (nh) {
      o.xhatch = hb;
      o.nxhatch = nh;
      snprintf(title + strlen(title), sizeof title - strlen(title),
               "; hatched: outside the model");
    }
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
  static const char *const cols[] = {"from", "to", "motion", "period", "valid"};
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
  st.sp = &sp;
  rc = cli_sweep_setup(c, cmd, argc, argv, CLI_SW_REQUIRED | CLI_SW_MIN2);
  if (rc == CLI_CONTINUE)
    rc = cli_open_out(&c->r, cols, 5);
  if (rc == CLI_CONTINUE)
    rc = cli_json_table(&c->r, cols, 5, &st.tab);
  if (rc == CLI_CONTINUE) {
    hd_sweep *sw;
    /* each point from its settled state: the sweep's transient and one recorded period,
     * then the classification from the final state (docs/physics.md §4.8) */
    cli_classify_hook_init(&st.hook, &c->cfg[0], 1, 0);
    c->cfg[0].spec.record = 1;
    if (!st.hook.from_final) /* --phase != 0: from the initial condition (the hook's rule) */
      c->cfg[0].spec.transient = 0;
    sw = cli_sweep_make(c, 0, 0, 0, 0.0);
    if (!sw) {
      rc = CLI_EXIT_FAIL;
    } else {
      cli_classify_hook_install(&st.hook, sw);
      cli_sweeper_start(&sp, &c->r, c->r.set.sweep.points);
      rc = cli_sweep_execute(&sp, sw, on_grid, &st);
      hd_sweep_free(sw);
      if (rc == CLI_CONTINUE)
        rc = find(&st);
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
    cli_warn_outside_points(&c->r.set, st.outside, st.classified, st.out_why);
  if (rc == CLI_CONTINUE)
    rc = write_rows(&st);
  if (rc == CLI_CONTINUE && c->r.set.plot_path && st.rg.niv)
    rc = draw(&st);
  if (rc == CLI_CONTINUE)
    rc = cli_finish(&c->r, NULL, add_results, &st, NULL);
  hd_regions_free(&st.rg);
  free(st.v);
  free(st.cls);
  free(st.lyap);
  hd_summary_table_free(st.tab);
  cli_sweep_cleanup(c);
  free(c);
  return rc;
}
