/*
 * paper.c - `humpdyn paper`: every figure of the source paper from its parameters, the
 * motion classified at every point from numbers (period, lambda1, 0-1 test), the paper's
 * claims judged one by one, and report.md / report.html.
 *
 * Stages: Fig. 3 (bifurcation 40-70 km/h), Figs. 4-6 (phase plane, Poincare map, PSP at
 * 50.60, 58.60, 66.98 km/h), Fig. 7 (S = 650 mm, 50-80 km/h), Fig. 8 (duty 42.4 %, both
 * readings of docs/physics.md §2.5), Fig. 9 (PSP bifurcation of the configurations overlaid),
 * Fig. 10 (vibration strength overlaid), the `ignore` road-rate treatment, what a short
 * transient or a loose tolerance would show, and (optionally) the design search.
 * Every verdict is computed from the results with the rule printed beside it; nothing
 * is tuned to agree with the paper. The rules are the judges of paper_claims.c: the
 * stages below fill their evidence (fill_evidence) and walk the table (stage_report).
 */
#include "paper.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "humpdyn/chaos.h"
#include "humpdyn/design.h"
#include "humpdyn/figure.h"
#include "humpdyn/io.h"
#include "humpdyn/regions.h"
#include "humpdyn/report.h"
#include "design_out.h"
#include "paper_claims.h"
#include "run.h"
#include "sweep_run.h"

/* ---- small utilities ----------------------------------------------------------------- */

typedef struct paper {
  const paper_opts *o;
  hd_report *rep;
  hd_run_spec spec;
  hd_classify_opts copts; /* classification of sweep points (from their final state) */
  char *err;
  size_t errlen;
  double t0;
  int stage, nstages;
} paper;

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void stage(paper *p, const char *fmt, ...) {
  if (p->o->quiet) return;
  va_list ap;
  va_start(ap, fmt);
  fprintf(stderr, "humpdyn paper: [%d/%d %5.1f s] ", ++p->stage, p->nstages, now() - p->t0);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
}

static int fail(paper *p, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(p->err, p->errlen, fmt, ap);
  va_end(ap);
  return 1;
}

static char *path_in(const paper *p, const char *name, char *buf, size_t len) {
  snprintf(buf, len, "%s/%s", p->o->out_dir, name);
  return buf;
}

/* "%.6g" or "-" for a non-finite value */
static const char *num(char *buf, size_t len, const char *fmt, double v) {
  if (!isfinite(v)) snprintf(buf, len, "-");
  else snprintf(buf, len, fmt, v);
  return buf;
}

/* ---- one sweep's data ------------------------------------------------------------------ */

typedef struct sweep_data {
  const char *name;      /* file stem, e.g. "fig03" */
  const char *label;     /* legend / report label */
  hd_road_params rp;
  long n;                /* points */
  double *v;             /* km/h */
  double *pv, *px;       /* Poincare pairs (value, x_s) */
  size_t npx;
  double *qv, *qpsp;     /* PSP pairs (value, PSP_k) */
  size_t npsp;
  double *psp_mean, *psp_spread, *xs_spread, *arms, *aw, *lyap, *k01;
  hd_motion *motion;
  int *period, *status;
  int *valid;            /* 1: the point's motion stayed inside the physical range */
  unsigned *why;         /* else its reasons (hd_outside bits) */
  double *ofrac;         /* and the fraction of its record outside */
  hd_outfile csv;
  long record;
} sweep_data;

static void sweep_data_free(sweep_data *d) {
  free(d->v);
  free(d->pv);
  free(d->px);
  free(d->qv);
  free(d->qpsp);
  free(d->psp_mean);
  free(d->psp_spread);
  free(d->xs_spread);
  free(d->arms);
  free(d->aw);
  free(d->lyap);
  free(d->k01);
  free(d->motion);
  free(d->period);
  free(d->status);
  free(d->valid);
  free(d->why);
  free(d->ofrac);
  memset(d, 0, sizeof *d);
}

static int sweep_data_alloc(sweep_data *d, long n, long record) {
  size_t N = (size_t)n, R = (size_t)record;
  d->n = n;
  d->record = record;
  d->v = calloc(N, sizeof *d->v);
  d->pv = calloc(N * R, sizeof *d->pv);
  d->px = calloc(N * R, sizeof *d->px);
  d->qv = calloc(N * R, sizeof *d->qv);
  d->qpsp = calloc(N * R, sizeof *d->qpsp);
  d->psp_mean = calloc(N, sizeof(double));
  d->psp_spread = calloc(N, sizeof(double));
  d->xs_spread = calloc(N, sizeof(double));
  d->arms = calloc(N, sizeof(double));
  d->aw = calloc(N, sizeof(double));
  d->lyap = calloc(N, sizeof(double));
  d->k01 = calloc(N, sizeof(double));
  d->motion = calloc(N, sizeof *d->motion);
  d->period = calloc(N, sizeof(int));
  d->status = calloc(N, sizeof(int));
  d->valid = calloc(N, sizeof(int));
  d->why = calloc(N, sizeof(unsigned));
  d->ofrac = calloc(N, sizeof(double));
  return d->v && d->pv && d->px && d->qv && d->qpsp && d->psp_mean && d->psp_spread &&
                 d->xs_spread && d->arms && d->aw && d->lyap && d->k01 && d->motion &&
                 d->period && d->status && d->valid && d->why && d->ofrac
             ? 0
             : -1;
}

static int on_point(void *ctx, const hd_point_result *r) {
  sweep_data *d = ctx;
  long i = r->index;
  d->v[i] = r->value;
  d->status[i] = r->status;
  d->valid[i] = r->validity.valid;
  d->why[i] = r->validity.why;
  d->ofrac[i] = r->validity.valid ? 0.0 : r->validity.fraction;
  d->motion[i] = r->summary.motion;
  d->period[i] = r->summary.period;
  d->lyap[i] = r->summary.lyapunov;
  d->k01[i] = r->summary.k01;
  d->psp_mean[i] = r->psp_mean;
  d->arms[i] = r->comfort.a_rms;
  d->aw[i] = r->comfort.a_w;
  double lo = INFINITY, hi = -INFINITY, plo = INFINITY, phi = -INFINITY;
  for (long k = 0; k < r->nsec; ++k) {
    double xs = r->poincare[4 * k];
    d->pv[d->npx] = r->value;
    d->px[d->npx++] = xs;
    lo = fmin(lo, xs);
    hi = fmax(hi, xs);
    double row[6] = {r->value, (double)k, xs, r->poincare[4 * k + 1], r->poincare[4 * k + 2],
                     r->poincare[4 * k + 3]};
    if (hd_csv_row(d->csv.fp, row, 6) != HD_OK) return -1;
  }
  for (long k = 0; k < r->npsp; ++k) {
    d->qv[d->npsp] = r->value;
    d->qpsp[d->npsp++] = r->psp[k];
    plo = fmin(plo, r->psp[k]);
    phi = fmax(phi, r->psp[k]);
  }
  d->xs_spread[i] = r->nsec ? hi - lo : NAN;
  d->psp_spread[i] = r->npsp ? phi - plo : NAN;
  return 0;
}

/* Run a speed sweep with classification; write <name>.csv and <name>_summary.csv. */
static int run_sweep(paper *p, sweep_data *d, const char *name, const char *label,
                     const hd_road_params *rp, double from, double to, long points,
                     const hd_run_spec *spec, const hd_solver_config *sc, int classify) {
  char path[1024], fn[256];
  memset(d, 0, sizeof *d);
  d->name = name;
  d->label = label;
  d->rp = *rp;
  if (sweep_data_alloc(d, points, spec->record)) return fail(p, "paper: out of memory");
  hd_sweep_config cfg;
  hd_sweep_config_default(&cfg);
  cfg.param = HD_PARAM_SPEED;
  cfg.unit_div = hd_param_info_get(HD_PARAM_SPEED)->user_div;
  cfg.from = from;
  cfg.to = to;
  cfg.points = points;
  cfg.threads = p->o->threads;
  hd_sweep *sw = hd_sweep_alloc(&cfg, &p->o->vp, rp, sc, spec, p->err, p->errlen);
  if (!sw) return 1;
  hd_classify_hook_ctx hctx;
  hd_sweep_hook hook;
  if (classify) {
    hd_classify_hook_init(&hook, &hctx, sc, &p->copts, 0);
    hd_sweep_set_hook(sw, &hook);
  }
  snprintf(fn, sizeof fn, "%s.csv", name);
  if (hd_outfile_open(&d->csv, path_in(p, fn, path, sizeof path), "paper", p->err,
                      p->errlen) != HD_OK) {
    hd_sweep_free(sw);
    return 1;
  }
  static const char *const cols[] = {"value", "k", "x_s", "v_s", "x_u", "v_u"};
  hd_csv_header(d->csv.fp, cols, 6);
  hd_sweep_sinks sinks = {d, on_point, NULL};
  int rc = hd_sweep_run(sw, &sinks, NULL);
  hd_sweep_free(sw);
  if (rc != HD_OK) {
    hd_outfile_abort(&d->csv);
    return fail(p, "paper: sweep %s failed: %s", name, hd_strerror(rc));
  }
  if (hd_outfile_commit(&d->csv, "paper", p->err, p->errlen) != HD_OK) return 1;

  /* summary: value,motion,period,lyapunov,psp_mean,vs_rms (empty field: not known) */
  hd_outfile s;
  snprintf(fn, sizeof fn, "%s_summary.csv", name);
  if (hd_outfile_open(&s, path_in(p, fn, path, sizeof path), "paper", p->err, p->errlen))
    return 1;
  static const char *const scols[] = {"value",    "motion",    "period", "lyapunov",
                                       "psp_mean", "vs_rms",    "k01",    "xs_spread",
                                       "valid",    "valid_reason", "outside_fraction"};
  hd_csv_header(s.fp, scols, sizeof scols / sizeof scols[0]);
  for (long i = 0; i < d->n; ++i) {
    hd_csv_writer w;
    hd_csv_begin(&w, s.fp, NULL);
    hd_csv_num(&w, d->v[i]);
    hd_csv_text(&w, hd_motion_name(d->motion[i]));
    hd_csv_long(&w, d->period[i]);
    hd_csv_num(&w, d->lyap[i]);
    hd_csv_num(&w, d->psp_mean[i]);
    hd_csv_num(&w, d->arms[i]);
    hd_csv_num(&w, d->k01[i]);
    hd_csv_num(&w, d->xs_spread[i]);
    hd_csv_bool(&w, d->valid[i]);
    hd_csv_text(&w, hd_outside_name(d->why[i]));
    hd_csv_num(&w, d->ofrac[i]);
    hd_csv_end(&w);
  }
  return hd_outfile_commit(&s, "paper", p->err, p->errlen) == HD_OK ? 0 : 1;
}

/* ---- figures ------------------------------------------------------------------------ */

static int both_formats(paper *p, const char *stem,
                        int (*draw)(paper *, const char *, void *), void *ctx) {
  char path[1024], fn[256];
  snprintf(fn, sizeof fn, "%s.png", stem);
  if (draw(p, path_in(p, fn, path, sizeof path), ctx)) return 1;
  snprintf(fn, sizeof fn, "%s.svg", stem);
  return draw(p, path_in(p, fn, path, sizeof path), ctx);
}

typedef struct bif_fig {
  const sweep_data *d;
  const char *title;
} bif_fig;

static void fig_opts(const paper *p, hd_fig_opts *fo, const char *title, const hd_road_params *rp,
                     char *sub, size_t sublen) {
  hd_fig_opts_default(fo);
  fo->title = title;
  fo->subtitle = hd_fig_describe(sub, sublen, rp, 0, &p->o->sc, &p->spec);
}

/* The points of @p d whose motion left the physical range, as x bands half a grid step
 * either side, into @p fo (and a note naming them): caller frees *band. 0, or 1 when out
 * of memory. */
static int outside_bands(const sweep_data *d, hd_fig_opts *fo, double **band, char *note,
                         size_t len) {
  size_t n = 0;
  *band = NULL;
  unsigned why = 0;
  for (long i = 0; i < d->n; ++i)
    if (!d->valid[i]) {
      n++;
      why |= d->why[i];
    }
  if (!n) return 0;
  double half = cli_half_step(d->v[0], d->v[d->n - 1], d->n);
  *band = malloc(2 * n * sizeof **band);
  if (!*band) return 1;
  size_t k = 0;
  for (long i = 0; i < d->n; ++i)
    if (!d->valid[i]) k = cli_bands_add(*band, k, &d->v[i], 1, half);
  fo->xhatch = *band;
  fo->nxhatch = n;
  snprintf(note, len, "hatched: %zu of %ld points outside the model (%s)", n, d->n,
           hd_outside_name(why));
  fo->note = note;
  return 0;
}

static int draw_bif(paper *p, const char *path, void *vctx) {
  bif_fig *b = vctx;
  hd_fig_opts fo;
  char sub[512], note[160];
  double *band;
  fig_opts(p, &fo, b->title, &b->d->rp, sub, sizeof sub);
  fo.xlabel = "speed V (km/h)";
  if (outside_bands(b->d, &fo, &band, note, sizeof note)) return fail(p, "paper: out of memory");
  int rc = hd_fig_bifurcation(path, &fo, b->d->pv, b->d->px, b->d->npx, 0, p->err, p->errlen);
  free(band);
  return rc != HD_OK;
}

/* ---- regions --------------------------------------------------------------------------- */

/* a maximal interval of one (motion, period) (cli/paper/paper_claims.h) */
typedef paper_region region;

/* Classify one speed like a sweep point: a 1-point sweep with the hook, the class from
 * the point's settled state (its final state), as the grid's (docs/physics.md §4.8). */
static int on_one(void *ctx, const hd_point_result *r) {
  hd_region_class *o = ctx;
  o->motion = r->summary.motion;
  o->period = r->summary.period;
  o->outside = !r->validity.valid;
  return 0;
}

static int classify_speed(paper *p, const hd_road_params *rp, double kmh, hd_region_class *out) {
  hd_sweep_config cfg;
  hd_sweep_config_default(&cfg);
  cfg.param = HD_PARAM_SPEED;
  cfg.unit_div = hd_param_info_get(HD_PARAM_SPEED)->user_div;
  cfg.from = cfg.to = kmh;
  cfg.points = 1;
  cfg.psp = 0;
  cfg.comfort = 0;
  cfg.threads = 1;
  hd_sweep *sw = hd_sweep_alloc(&cfg, &p->o->vp, rp, &p->o->sc, &p->spec, p->err, p->errlen);
  if (!sw) return 1;
  hd_classify_hook_ctx hctx;
  hd_sweep_hook hook;
  hd_classify_hook_init(&hook, &hctx, &p->o->sc, &p->copts, 0);
  hd_sweep_set_hook(sw, &hook);
  hd_sweep_sinks sinks = {out, on_one, NULL};
  int rc = hd_sweep_run(sw, &sinks, NULL);
  hd_sweep_free(sw);
  return rc != HD_OK ? fail(p, "paper: classification at %g km/h failed", kmh) : 0;
}

/* hd_regions_find's callback: the midpoints of a bisection round, one after the other */
typedef struct bisect_ctx {
  paper *p;
  const hd_road_params *rp;
} bisect_ctx;

static int classify_round(void *ctx, size_t n, const double *kmh, hd_region_class *out) {
  bisect_ctx *b = ctx;
  for (size_t i = 0; i < n; ++i)
    if (classify_speed(b->p, b->rp, kmh[i], &out[i])) return 1;
  return 0;
}

/* The sweep's regions (the library's finder, hd_regions_find): maximal intervals of one
 * (motion, period), each boundary bisected to p->o->resolution; an interval runs from its
 * first to its last classified speed (the ends of the boundaries' brackets). */
static int find_regions(paper *p, const sweep_data *d, region *out, int *nout, int max) {
  hd_region_class *cls = malloc((size_t)(d->n > 0 ? d->n : 1) * sizeof *cls);
  hd_regions rg;
  if (!cls) return fail(p, "paper: out of memory");
  for (long i = 0; i < d->n; ++i) {
    cls[i].motion = d->motion[i];
    cls[i].period = d->period[i];
    cls[i].outside = !d->valid[i];
  }
  bisect_ctx b = {p, &d->rp};
  p->err[0] = 0;
  int rc = hd_regions_find(d->v, cls, (size_t)d->n, p->o->resolution, classify_round, &b, &rg);
  free(cls);
  if (rc != HD_OK) {
    if (rc < 0 || !p->err[0]) fail(p, "paper: regions of %s: %s", d->name, hd_strerror(rc));
    return 1;
  }
  int n = 0;
  for (size_t i = 0; i < rg.niv && n < max; ++i, ++n) {
    out[n].from = rg.iv[i].from;
    out[n].to = rg.iv[i].to;
    out[n].motion = hd_motion_name(rg.iv[i].cls.motion);
    out[n].period = rg.iv[i].cls.period;
  }
  hd_regions_free(&rg);
  *nout = n;
  return 0;
}

/* counts of motion classes among points with v in [lo, hi] */
typedef paper_counts counts;

static counts count_in(const sweep_data *d, double lo, double hi) {
  counts c;
  memset(&c, 0, sizeof c);
  for (long i = 0; i < d->n; ++i) {
    if (d->v[i] < lo - 1e-9 || d->v[i] > hi + 1e-9) continue;
    const hd_motion m = d->motion[i];
    c.total++;
    /* a motion outside the physical range confirms nothing: counted apart */
    if (!d->valid[i]) c.outside++;
    else if (d->status[i] != HD_OK || m == HD_MOTION_DIVERGED) c.diverged++;
    else if (m == HD_MOTION_PERIODIC) {
      c.periodic++;
      if (d->period[i] == 1) c.p1++;
      if (d->period[i] > c.maxper) c.maxper = d->period[i];
    } else if (m == HD_MOTION_CHAOTIC) c.chaotic++;
    else if (m == HD_MOTION_QUASIPERIODIC) c.quasi++;
    else if (m == HD_MOTION_UNSETTLED) c.unsettled++;
    else c.other++;
  }
  return c;
}

static double mean_in(const sweep_data *d, const double *a, double lo, double hi) {
  double s = 0.0;
  long n = 0;
  for (long i = 0; i < d->n; ++i)
    if (d->v[i] >= lo - 1e-9 && d->v[i] <= hi + 1e-9 && isfinite(a[i])) s += a[i], ++n;
  return n ? s / (double)n : NAN;
}

static double value_at(const sweep_data *d, const double *a, double v) {
  long best = 0;
  for (long i = 1; i < d->n; ++i)
    if (fabs(d->v[i] - v) < fabs(d->v[best] - v)) best = i;
  return a[best];
}

/* ---- the speeds of Figs. 4-6 ----------------------------------------------------------- */

typedef struct speed_run {
  double kmh;
  double *grid; /* record window, rows of 4 */
  size_t ngrid, capgrid;
  double sec[4 * 4096];
  long nsec;
  double psp[4096];
  long npsp;
} speed_run;

static int sr_grid(void *ctx, double t, const double x[4], double xr, double a) {
  speed_run *s = ctx;
  (void)t;
  (void)xr;
  (void)a;
  if (s->ngrid < s->capgrid) memcpy(s->grid + 4 * s->ngrid++, x, 4 * sizeof *x);
  return 0;
}
static int sr_sec(void *ctx, long k, double t, const double x[4]) {
  speed_run *s = ctx;
  (void)t;
  if (k < 4096) memcpy(s->sec + 4 * k, x, 4 * sizeof *x), s->nsec = k + 1;
  return 0;
}
static int sr_psp(void *ctx, long k, double t0, double lo, double hi) {
  speed_run *s = ctx;
  (void)t0;
  if (k < 4096) s->psp[k] = hi - lo, s->npsp = k + 1;
  return 0;
}

typedef struct speed_verdict {
  hd_classify_result res[2]; /* [impulse, ignore] */
} speed_verdict;

static const char *motion_text(const hd_classify_result *r, char *buf, size_t len) {
  if (r->motion == HD_MOTION_PERIODIC)
    snprintf(buf, len, "period-%d", r->period);
  else
    snprintf(buf, len, "%s", hd_motion_name(r->motion));
  return buf;
}

static int draw_speed_figs(paper *p, speed_run *s, const char *stem, int fignum) {
  char path[1024], fn[256], sub[512], title[256];
  hd_road_params rp = p->o->rp;
  rp.speed = s->kmh / 3.6;
  for (int fmt = 0; fmt < 2; ++fmt) {
    const char *ext = fmt ? "svg" : "png";
    hd_fig_opts fo;
    hd_fig_opts_default(&fo);
    fo.subtitle = hd_fig_describe(sub, sizeof sub, &rp, 1, &p->o->sc, &p->spec);
    /* the Poincare and PSP axes' accuracy floor and period label, as the commands draw them */
    fo.solver = &p->o->sc;
    fo.period = (rp.width + rp.gap) / rp.speed;
    snprintf(title, sizeof title, "Fig. %d(a): phase plane at V = %.2f km/h", fignum, s->kmh);
    fo.title = title;
    snprintf(fn, sizeof fn, "%s_phase.%s", stem, ext);
    if (hd_fig_phase(path_in(p, fn, path, sizeof path), &fo, s->grid, s->ngrid, 1, p->err,
                     p->errlen))
      return 1;
    snprintf(title, sizeof title, "Fig. %d(b): Poincare map at V = %.2f km/h", fignum, s->kmh);
    snprintf(fn, sizeof fn, "%s_poincare.%s", stem, ext);
    if (hd_fig_poincare(path_in(p, fn, path, sizeof path), &fo, s->sec, (size_t)s->nsec, p->err,
                        p->errlen))
      return 1;
    snprintf(title, sizeof title, "Fig. %d(c): PSP diagram at V = %.2f km/h", fignum, s->kmh);
    snprintf(fn, sizeof fn, "%s_psp.%s", stem, ext);
    if (hd_fig_psp(path_in(p, fn, path, sizeof path), &fo, s->psp, (size_t)s->npsp, p->err,
                   p->errlen))
      return 1;
  }
  return 0;
}

static int write_speed_csv(paper *p, const speed_run *s, const char *stem) {
  char path[1024], fn[256];
  hd_outfile f;
  snprintf(fn, sizeof fn, "%s_poincare.csv", stem);
  if (hd_outfile_open(&f, path_in(p, fn, path, sizeof path), "paper", p->err, p->errlen))
    return 1;
  static const char *const cols[] = {"k", "x_s", "v_s", "x_u", "v_u", "psp"};
  hd_csv_header(f.fp, cols, 6);
  for (long k = 0; k < s->nsec; ++k) {
    double row[6] = {(double)k, s->sec[4 * k], s->sec[4 * k + 1], s->sec[4 * k + 2],
                     s->sec[4 * k + 3], k < s->npsp ? s->psp[k] : 0.0};
    hd_csv_row(f.fp, row, 6);
  }
  if (hd_outfile_commit(&f, "paper", p->err, p->errlen)) return 1;
  snprintf(fn, sizeof fn, "%s_phase.csv", stem);
  if (hd_outfile_open(&f, path_in(p, fn, path, sizeof path), "paper", p->err, p->errlen))
    return 1;
  static const char *const pc[] = {"x_s", "v_s", "x_u", "v_u"};
  hd_csv_header(f.fp, pc, 4);
  for (size_t i = 0; i < s->ngrid; ++i) hd_csv_row(f.fp, s->grid + 4 * i, 4);
  return hd_outfile_commit(&f, "paper", p->err, p->errlen) ? 1 : 0;
}

static int run_speed(paper *p, speed_run *s, speed_verdict *sv, const char *stem, int fignum) {
  hd_model m;
  hd_road_params rp = p->o->rp;
  rp.speed = s->kmh / 3.6;
  if (hd_model_init(&m, &p->o->vp, &rp, p->err, p->errlen)) return 1;
  hd_solver_config sc = p->o->sc;
  hd_model_solver_config(&m, &sc);
  hd_solver *solver = hd_solver_alloc(&sc, 4, p->err, p->errlen);
  if (!solver) return 1;
  hd_run_spec spec = p->spec;
  spec.samples_per_period = 200;
  spec.psp = 1;
  s->capgrid = (size_t)(spec.record * spec.samples_per_period + 1);
  s->grid = malloc(4 * s->capgrid * sizeof *s->grid);
  if (!s->grid) {
    hd_solver_free(solver);
    return fail(p, "paper: out of memory");
  }
  hd_sinks sk = {0};
  sk.ctx = s;
  sk.grid = sr_grid;
  sk.section = sr_sec;
  sk.psp = sr_psp;
  double x0[4];
  hd_model_initial_state(&m, x0);
  hd_run_result res;
  int rc = hd_trajectory_run(&m, solver, x0, &spec, &sk, &res);
  hd_solver_free(solver);
  if (rc != HD_OK) return fail(p, "paper: run at %.2f km/h: %s", s->kmh, hd_strerror(rc));
  if (write_speed_csv(p, s, stem) || draw_speed_figs(p, s, stem, fignum)) return 1;
  /* classification with the convergence check, from the paper's initial condition, for
   * both road-rate treatments */
  hd_classify_opts co;
  hd_classify_opts_default(&co);
  co.transient = p->o->transient;
  for (int t = 0; t < 2; ++t) {
    hd_road_params r2 = rp;
    r2.xr_rate = t ? HD_XR_IGNORE : HD_XR_IMPULSE;
    hd_model m2;
    if (hd_model_init(&m2, &p->o->vp, &r2, p->err, p->errlen)) return 1;
    hd_classify_model(&m2, &p->o->sc, &co, NULL, 1, &sv->res[t]);
  }
  return 0;
}

/* ---- overlays (Figs. 9, 10) -------------------------------------------------------------- */

typedef struct overlay {
  const sweep_data *d[4];
  int n;
  int vs; /* 0: PSP, 1: VS */
} overlay;

static int draw_overlay(paper *p, const char *path, void *vctx) {
  overlay *ov = vctx;
  hd_fig_series s[8];
  double *scaled[4] = {0};
  size_t ns = 0;
  static const char *const psp_names[] = {"PSP_0 (paper: S = 500, S0 = 500 mm)",
                                          "PSP_1 (S = 650 mm)", "PSP_2 (phi 42.4 %, S kept)",
                                          "PSP_2' (phi 42.4 %, L kept)"};
  static const char *const vs_names[] = {"VS_0 (paper: S = 500, S0 = 500 mm)", "VS_1 (S = 650 mm)",
                                         "VS_2 (phi 42.4 %, S kept)",
                                         "VS_2' (phi 42.4 %, L kept)"};
  for (int i = 0; i < ov->n; ++i) {
    const sweep_data *d = ov->d[i];
    scaled[i] = malloc((size_t)d->n * sizeof(double));
    if (!scaled[i]) break;
    for (long j = 0; j < d->n; ++j)
      scaled[i][j] = ov->vs ? d->arms[j] : 1e3 * d->psp_mean[j];
    memset(&s[ns], 0, sizeof s[ns]);
    s[ns].name = ov->vs ? vs_names[i] : psp_names[i];
    s[ns].x = d->v;
    s[ns].y = scaled[i];
    s[ns].n = (size_t)d->n;
    s[ns].style = HD_FIG_LINE;
    s[ns].color = i;
    s[ns].dashed = i == 3;
    ++ns;
  }
  hd_fig_opts fo;
  hd_fig_opts_default(&fo);
  char sub[256];
  snprintf(sub, sizeof sub, "H = %g mm; %s rtol %g, transient %ld, record %ld; legend: hump geometry",
           p->o->rp.height * 1e3, hd_step_type_name(p->o->sc.method), p->o->sc.rtol,
           p->spec.transient, p->spec.record);
  fo.title = ov->vs ? "Fig. 10: vibration strength VS (RMS body acceleration) against speed"
                    : "Fig. 9: PSP (mean over the recorded periods) against speed";
  fo.subtitle = sub;
  fo.xlabel = "speed V (km/h)";
  fo.ylabel = ov->vs ? "VS = a_rms (m/s#u2#d)" : "PSP (mm)";
  int rc = hd_fig_xy(path, &fo, s, ns, p->err, p->errlen);
  for (int i = 0; i < 4; ++i) free(scaled[i]);
  return rc != HD_OK;
}

/* ---- stability of the period-1 orbit ----------------------------------------------------- */

/* The branch of the period-1 orbit over 40-70 km/h by continuation (continuation.h):
 * |mu1| at every point, the events and the points' stability. */
typedef struct branch {
  paper *p;
  hd_outfile csv;
  double *v, *mu; /* speed (km/h) and |mu1| of the regular points */
  int *per;       /* and their period */
  long n, cap;
  long unstable, events, outside;
  double mu_max, v_max, mu_min, v_min;
  int status;
  long switches;
  const hd_road_params *rp; /* the road of the figure's subtitle (NULL: the base road) */
  /* the located events: speed, kind, period of the branch */
  double ev_v[16];
  int ev_kind[16], ev_per[16], nev;
} branch;

static int on_orbit(void *ctx, const hd_cont_point *q) {
  branch *b = ctx;
  const hd_floquet_result *f = &q->orbit;
  if (cli_cont_row(b->csv.fp, NULL, q, 0)) return 1;
  if (q->event != HD_CONT_NONE) {
    if (b->nev < 16) {
      b->ev_v[b->nev] = q->value;
      b->ev_kind[b->nev] = q->event;
      b->ev_per[b->nev++] = f->period;
    }
    b->events++;
    return 0;
  }
  if (b->n == b->cap) {
    long cap = b->cap ? 2 * b->cap : 256;
    double *nv = realloc(b->v, (size_t)cap * sizeof *nv);
    if (nv) b->v = nv;
    double *nm = nv ? realloc(b->mu, (size_t)cap * sizeof *nm) : NULL;
    if (nm) b->mu = nm;
    int *np = nm ? realloc(b->per, (size_t)cap * sizeof *np) : NULL;
    if (!np) return 1;
    b->per = np;
    b->cap = cap;
  }
  b->v[b->n] = q->value;
  b->mu[b->n] = f->mu_abs[0];
  b->per[b->n] = f->period;
  if (b->n == 0 || f->mu_abs[0] > b->mu_max) b->mu_max = f->mu_abs[0], b->v_max = q->value;
  if (b->n == 0 || f->mu_abs[0] < b->mu_min) b->mu_min = f->mu_abs[0], b->v_min = q->value;
  b->unstable += !f->stable;
  b->outside += !f->validity.valid;
  b->n++;
  return 0;
}

static int draw_branch(paper *p, const char *path, void *vctx) {
  const branch *b = vctx;
  hd_fig_series s[4];
  memset(s, 0, sizeof s);
  double lo = b->v[0], hi = b->v[0];
  for (long i = 0; i < b->n; ++i) lo = fmin(lo, b->v[i]), hi = fmax(hi, b->v[i]);
  const double ones[2] = {1.0, 1.0}, ends[2] = {lo, hi};
  /* one series per period (1, 2, 4), NaN where a point has another */
  double *y = malloc(3 * (size_t)b->n * sizeof *y);
  if (!y) return fail(p, "paper: out of memory");
  static const char *const names[3] = {"|mu1| of the period-1 orbit", "|mu1| of the period-2 orbit",
                                       "|mu1| of the period-4 orbit"};
  size_t ns = 0;
  for (int k = 0; k < 3; ++k) {
    long used = 0;
    for (long i = 0; i < b->n; ++i) {
      const int mine = b->per[i] == (1 << k);
      /* a break where the branch of this period restarts (after a switch) */
      const int restart = mine && i > 0 && b->per[i - 1] != b->per[i];
      y[k * b->n + i] = mine && !restart ? b->mu[i] : NAN;
      used += mine;
    }
    if (!used) continue;
    s[ns].name = names[k];
    s[ns].x = b->v;
    s[ns].y = y + k * b->n;
    s[ns].n = (size_t)b->n;
    s[ns].style = HD_FIG_LINE;
    s[ns].color = k == 0 ? 0 : 1 + k;
    ++ns;
  }
  s[ns].name = "1: the stability limit";
  s[ns].x = ends;
  s[ns].y = ones;
  s[ns].n = 2;
  s[ns].style = HD_FIG_LINE;
  s[ns].color = 1;
  s[ns].dashed = 1;
  ++ns;
  hd_fig_opts fo;
  char sub[512], solver[128];
  hd_fig_opts_default(&fo);
  fo.title = b->switches ? "Largest Floquet multiplier of the period-1 orbit and of the "
                           "period-2 orbit born at its doubling (symmetric damper, lift-off)"
                         : "The period-1 orbit's largest Floquet multiplier against speed";
  hd_fig_describe(sub, sizeof sub, b->rp ? b->rp : &p->o->rp, 0, NULL, NULL);
  size_t used = strlen(sub);
  snprintf(sub + used, sizeof sub - used, "; %s, Newton after %ld transient periods",
           hd_fig_solver_text(&p->o->sc, solver, sizeof solver), p->spec.transient);
  fo.subtitle = sub;
  fo.xlabel = "speed V (km/h)";
  fo.ylabel = "|#gm#d1#u|";
  const int rc = hd_fig_xy(path, &fo, s, ns, p->err, p->errlen) != HD_OK;
  free(y);
  return rc;
}

/* ---- design ------------------------------------------------------------------------------ */

typedef struct design_acc {
  paper *p;
  hd_outfile csv;
  hd_design_candidate *c;
  long n, cap;
} design_acc;

static int on_candidate(void *ctx, const hd_design_candidate *c, const hd_point_result *w) {
  design_acc *a = ctx;
  (void)w;
  if (a->n < a->cap) a->c[a->n++] = *c;
  design_csv_row(a->csv.fp, c);
  if (!a->p->o->quiet && isatty(fileno(stderr)))
    fprintf(stderr, "humpdyn paper:   design candidate %ld/%ld\r", a->n, a->cap);
  return 0;
}

static int run_design(paper *p, hd_design_config *dc, design_acc *acc) {
  char path[1024];
  hd_design_config_default(dc);
  dc->s_points = dc->duty_points = p->o->design_points;
  dc->threads = p->o->threads;
  acc->p = p;
  acc->cap = hd_design_count(dc);
  acc->c = calloc((size_t)acc->cap, sizeof *acc->c);
  if (!acc->c) return fail(p, "paper: out of memory");
  if (hd_outfile_open(&acc->csv, path_in(p, "design.csv", path, sizeof path), "paper", p->err,
                      p->errlen))
    return 1;
  design_csv_header(acc->csv.fp);
  int rc = hd_design_run(dc, &p->o->vp, &p->o->rp, &p->o->sc, &p->spec, &p->copts, on_candidate,
                         acc, p->err, p->errlen);
  if (!p->o->quiet && isatty(fileno(stderr))) fputc('\n', stderr);
  if (rc != HD_OK) {
    hd_outfile_abort(&acc->csv);
    return 1;
  }
  if (hd_outfile_commit(&acc->csv, "paper", p->err, p->errlen)) return 1;
  static const char *const exts[] = {"png", "svg"};
  return design_maps(path_in(p, "design", path, sizeof path), exts, 2, dc, acc->c, p->err,
                     p->errlen)
             ? 1
             : 0;
}

/* ---- the report ---------------------------------------------------------------------------- */

static void add_claims_table(hd_report *r, const paper_claim *c, const char (*verdict)[128],
                             int n) {
  const char *h[] = {"claim", "the paper says", "humpdyn computes", "verdict"};
  hd_report_table(r, 4, h);
  for (int i = 0; i < n; ++i) {
    const char *row[] = {c[i].id, c[i].paper, c[i].computed, verdict[i]};
    hd_report_row(r, row);
  }
}

static void add_sweep_table(hd_report *r, const char *label, const region *rg, int nr) {
  const char *h[] = {"from (km/h)", "to (km/h)", "motion", "period"};
  hd_report_para(r, "%s", label);
  hd_report_table(r, 4, h);
  for (int i = 0; i < nr; ++i) {
    char a[32], b[32], c[32];
    snprintf(a, sizeof a, "%.2f", rg[i].from);
    snprintf(b, sizeof b, "%.2f", rg[i].to);
    snprintf(c, sizeof c, "%d", rg[i].period);
    const char *row[] = {a, b, rg[i].motion, c};
    hd_report_row(r, row);
  }
}

/* ---- main flow --------------------------------------------------------------------------- */

void paper_opts_default(paper_opts *o) {
  memset(o, 0, sizeof *o);
  o->out_dir = "results/paper";
  o->points = 301;
  o->transient = 500;
  o->record = 100;
  o->resolution = 0.05;
  o->design = 1;
  o->design_points = 5;
  hd_solver_config_default(&o->sc);
  hd_vehicle_params_default(&o->vp);
  hd_road_params_default(&o->rp);
}

static int mkdir_p(const char *dir) {
  char buf[1024];
  size_t n = strlen(dir);
  if (n == 0 || n >= sizeof buf) return -1;
  memcpy(buf, dir, n + 1);
  for (size_t i = 1; i <= n; ++i) {
    if (buf[i] == '/' || buf[i] == 0) {
      char c = buf[i];
      buf[i] = 0;
      if (mkdir(buf, 0777) != 0 && errno != EEXIST) return -1;
      buf[i] = c;
    }
  }
  struct stat st;
  return stat(dir, &st) == 0 && S_ISDIR(st.st_mode) ? 0 : -1;
}

/* the speeds of Figs. 4-6 and the stems of their files */
static const double speed_kmh[3] = {50.60, 58.60, 66.98};
static const char *const speed_stem[3] = {"fig04_50.60", "fig05_58.60", "fig06_66.98"};

#define MAX_REGIONS 256

/* one classified bifurcation sweep and its regions */
typedef struct fig_sweep {
  sweep_data d;
  region rg[MAX_REGIONS];
  int nrg;
} fig_sweep;

/* A locus of an event in speed x height (continue --locus): its rows into <stem>.csv, its
 * points kept for the figure and the report. */
typedef struct locus {
  hd_outfile csv;
  double *v, *h; /* km/h, mm, in order along the locus */
  long n, cap;
  int status;
} locus;

static int on_locus(void *ctx, const hd_cont_point *q) {
  locus *l = ctx;
  if (cli_cont_row(l->csv.fp, NULL, q, 1)) return 1;
  if (l->n == l->cap) {
    long cap = l->cap ? 2 * l->cap : 128;
    double *nv = realloc(l->v, (size_t)cap * sizeof *nv);
    if (nv) l->v = nv;
    double *nh = nv ? realloc(l->h, (size_t)cap * sizeof *nh) : NULL;
    if (!nh) return 1;
    l->h = nh;
    l->cap = cap;
  }
  l->v[l->n] = q->value;
  l->h[l->n++] = q->value2;
  return 0;
}

/* The locus of the first event @p kind of the period-N branch over 15-18 km/h at 80 mm, in
 * speed x height over [h_lo, h_hi] mm, into <stem>.csv. */
static int locus_into(paper *p, locus *l, const char *stem, const hd_vehicle_params *vp,
                      const hd_road_params *rp, int period, int kind, double h_lo, double h_hi) {
  char path[1024], fn[256];
  snprintf(fn, sizeof fn, "%s.csv", stem);
  if (hd_outfile_open(&l->csv, path_in(p, fn, path, sizeof path), "paper", p->err, p->errlen))
    return 1;
  hd_csv_header(l->csv.fp, cli_locus_cols, CLI_CONT_NCOLS + 1); /* as continue --locus */
  hd_cont_opts co;
  hd_cont_opts_default(&co);
  co.from = 15.0;
  co.to = 18.0;
  co.period = period;
  co.transient = p->o->transient;
  co.curve = kind;
  co.param2 = HD_PARAM_HEIGHT;
  co.from2 = h_lo;
  co.to2 = h_hi;
  hd_cont_result cr;
  char err[256];
  l->status = hd_continue(vp, rp, &p->o->sc, &co, on_locus, l, &cr, err, sizeof err);
  return hd_outfile_commit(&l->csv, "paper", p->err, p->errlen);
}

typedef struct loci_fig {
  const locus *pd, *fold;
} loci_fig;

static int draw_loci(paper *p, const char *path, void *vctx) {
  const loci_fig *lf = vctx;
  hd_fig_series s[2];
  memset(s, 0, sizeof s);
  s[0].name = "period doubling of the period-1 orbit";
  s[0].x = lf->pd->v, s[0].y = lf->pd->h, s[0].n = (size_t)lf->pd->n, s[0].style = HD_FIG_LINE;
  s[0].color = 0;
  s[1].name = "fold of the period-2 orbit";
  s[1].x = lf->fold->v, s[1].y = lf->fold->h, s[1].n = (size_t)lf->fold->n;
  s[1].style = HD_FIG_LINE, s[1].color = 1, s[1].dashed = 1;
  hd_fig_panel pn;
  memset(&pn, 0, sizeof pn);
  pn.s = s;
  pn.ns = lf->fold->n > 1 ? 2 : 1;
  pn.ylabel = "hump height H (mm)";
  pn.ylo = pn.yhi = NAN;
  pn.legend = 1;
  hd_fig_opts fo;
  hd_fig_opts_default(&fo);
  fo.title = "Where the period doubling lies in speed and height (symmetric damper, lift-off)";
  char sub[512];
  snprintf(sub, sizeof sub,
           "S = %g mm, S#d0#u = %g mm; each event found at 80 mm on the branch from 15 km/h, "
           "then followed in speed and height",
           1e3 * p->o->rp.width, 1e3 * p->o->rp.gap);
  fo.subtitle = sub;
  fo.xlabel = "speed V (km/h)";
  return hd_fig_stack(path, &fo, &pn, 1, p->err, p->errlen) != HD_OK;
}

/* everything paper_run computes (on the heap: the three speed runs alone take 0.5 MB) */
typedef struct results {
  hd_road_params base, wide, dutyw, dutyp, ign; /* Figs. 3; 7; 8 (S kept, L kept); ignore */
  fig_sweep f3, f3i, f7, f8w, f8p;              /* the classified sweeps */
  sweep_data f0, f3s, f3l; /* original 50-80 km/h; short transient; loose tolerance */
  speed_run sr[3];
  speed_verdict sv[3];
  design_acc dacc;
  branch br;   /* the period-1 orbit's branch over 40-70 km/h (continuation) */
  branch pd80; /* and, beyond the paper, the symmetric damper with lift-off over 80 mm:
                  its period doubling and the period-2 branch born there */
  hd_road_params r80;
  locus lpd, lfold; /* the doubling's locus in speed x height; the period-2 fold's */
  branch c86;        /* 86 mm, 18 -> 14 km/h with the switches (not in a quick run) */
  hd_road_params r86;
  hd_cont_result cr86;
  hd_design_config dc;
  paper_claim cl[20];
  char verdict[20][128]; /* the verdict column: paper_verdict_text, or undecided (quick) */
  int ncl;
} results;

static void results_free(results *R) {
  fig_sweep *fs[5] = {&R->f3, &R->f3i, &R->f7, &R->f8w, &R->f8p};
  for (int i = 0; i < 5; ++i) sweep_data_free(&fs[i]->d);
  sweep_data_free(&R->f0);
  sweep_data_free(&R->f3s);
  sweep_data_free(&R->f3l);
  for (int i = 0; i < 3; ++i) free(R->sr[i].grid);
  free(R->dacc.c);
  free(R->br.v);
  free(R->br.mu);
  free(R->br.per);
  free(R->pd80.v);
  free(R->pd80.mu);
  free(R->pd80.per);
  free(R->c86.v);
  free(R->c86.mu);
  free(R->c86.per);
  free(R->lpd.v);
  free(R->lpd.h);
  free(R->lfold.v);
  free(R->lfold.h);
  free(R);
}

/* the base road and the adjusted ones */
static void make_roads(results *R, const hd_road_params *rp) {
  R->base = *rp;
  R->wide = R->dutyw = R->dutyp = R->ign = R->base;
  R->wide.width = 0.650;
  R->dutyw.gap = R->dutyw.width / 0.424 - R->dutyw.width; /* S kept: S0 = S/phi - S */
  double L = R->base.width + R->base.gap;                  /* L kept: S = phi L */
  R->dutyp.width = 0.424 * L;
  R->dutyp.gap = L - R->dutyp.width;
  R->ign.xr_rate = HD_XR_IGNORE;
}

/* a classified sweep of o->points speeds, its regions, and its bifurcation figure */
static int classified_sweep(paper *p, fig_sweep *f, const char *name, const char *label,
                            const hd_road_params *rp, double from, double to, const char *title) {
  if (run_sweep(p, &f->d, name, label, rp, from, to, p->o->points, &p->spec, &p->o->sc, 1))
    return 1;
  if (find_regions(p, &f->d, f->rg, &f->nrg, MAX_REGIONS)) return 1;
  bif_fig b = {&f->d, title};
  return both_formats(p, name, draw_bif, &b);
}

/* ---- the stages ---------------------------------------------------------------------------- */

static int stage_fig3(paper *p, results *R) {
  stage(p, "Fig. 3: bifurcation 40-70 km/h, %ld speeds, classified", p->o->points);
  return classified_sweep(p, &R->f3, "fig03_bifurcation", "paper", &R->base, 40, 70,
                          "Fig. 3: bifurcation diagram of x_s against V (paper's parameters)");
}

static int stage_speeds(paper *p, results *R) {
  stage(p, "Figs. 4-6: phase plane, Poincare map and PSP at 50.60, 58.60, 66.98 km/h");
  for (int i = 0; i < 3; ++i) {
    R->sr[i].kmh = speed_kmh[i];
    if (run_speed(p, &R->sr[i], &R->sv[i], speed_stem[i], 4 + i)) return 1;
  }
  return 0;
}

static int stage_fig7(paper *p, results *R) {
  stage(p, "Fig. 7: S = 650 mm, bifurcation 50-80 km/h");
  return classified_sweep(p, &R->f7, "fig07_width650", "S = 650 mm", &R->wide, 50, 80,
                          "Fig. 7: bifurcation of x_s against V, S = 650 mm");
}

static int stage_fig8(paper *p, results *R) {
  stage(p, "Fig. 8: duty 42.4 %%, both readings (S kept; L kept), 50-80 km/h");
  if (classified_sweep(p, &R->f8w, "fig08a_duty42.4_keepwidth", "phi = 42.4 %, S kept",
                       &R->dutyw, 50, 80,
                       "Fig. 8 (reading 1): phi = 42.4 %, S = 500 mm kept, S0 = 679.2 mm"))
    return 1;
  return classified_sweep(p, &R->f8p, "fig08b_duty42.4_keepperiod", "phi = 42.4 %, L kept",
                          &R->dutyp, 50, 80,
                          "Fig. 8 (reading 2): phi = 42.4 %, L = 1000 mm kept, S = 424 mm");
}

static int stage_overlays(paper *p, results *R) {
  stage(p, "Figs. 9-10: PSP and vibration strength of the configurations, 50-80 km/h");
  /* the original configuration over 50-80 km/h (Figs. 9, 10 span 50-80) */
  if (run_sweep(p, &R->f0, "fig09_10_original_50_80", "paper", &R->base, 50, 80, p->o->points,
                &p->spec, &p->o->sc, 0))
    return 1;
  overlay ov = {{&R->f0, &R->f7.d, &R->f8w.d, &R->f8p.d}, 4, 0};
  if (both_formats(p, "fig09_psp", draw_overlay, &ov)) return 1;
  ov.vs = 1;
  return both_formats(p, "fig10_vs", draw_overlay, &ov);
}

static int stage_ignore(paper *p, results *R) {
  stage(p, "Road-rate treatment 'ignore': Fig. 3 again");
  return classified_sweep(p, &R->f3i, "fig03_ignore", "ignore", &R->ign, 40, 70,
                          "Fig. 3 with the road rate ignored at the edges (xr-rate ignore)");
}

static int stage_scatter(paper *p, results *R) {
  char path[1024];
  stage(p, "What would produce a scattered Fig. 3: a short transient, a loose tolerance");
  hd_run_spec short_spec = p->spec;
  short_spec.transient = 5;
  if (run_sweep(p, &R->f3s, "figS1_short_transient", "transient 5", &R->base, 40, 70,
                p->o->points, &short_spec, &p->o->sc, 0))
    return 1;
  hd_run_spec keep = p->spec;
  p->spec = short_spec; /* for the subtitle */
  bif_fig bs = {&R->f3s, "NOT THE PAPER'S MODEL SETTINGS: Fig. 3 with only 5 transient periods"};
  int rc = both_formats(p, "figS1_short_transient", draw_bif, &bs);
  p->spec = keep;
  if (rc) return 1;
  hd_solver_config loose;
  hd_solver_config_default(&loose);
  loose.method = hd_step_dopri5;
  loose.rtol = 1e-3; /* MATLAB ode45's default tolerances */
  loose.atol = 1e-6;
  if (run_sweep(p, &R->f3l, "figS2_loose_tolerance", "rtol 1e-3", &R->base, 40, 70,
                p->o->points, &p->spec, &loose, 0))
    return 1;
  hd_fig_opts fo;
  char sub[512];
  fig_opts(p, &fo, "NOT CONVERGED: Fig. 3 with dopri5 at rtol 1e-3, atol 1e-6 (ode45's defaults)",
           &R->base, sub, sizeof sub);
  hd_fig_describe(sub, sizeof sub, &R->base, 0, &loose, &p->spec);
  fo.xlabel = "speed V (km/h)";
  for (int fmt = 0; fmt < 2 && !rc; ++fmt)
    rc = hd_fig_bifurcation(
             path_in(p, fmt ? "figS2_loose_tolerance.svg" : "figS2_loose_tolerance.png", path,
                     sizeof path),
             &fo, R->f3l.pv, R->f3l.px, R->f3l.npx, 0, p->err, p->errlen) != HD_OK;
  return rc;
}

/* One continuation into branch b: CSV <stem>.csv, figure <stem>.png/.svg (@p cr: NULL, or
 * the result, without the figure). */
static int continue_into(paper *p, branch *b, const char *stem, const hd_vehicle_params *vp,
                         const hd_road_params *rp, double from, double to, int switch_pd,
                         hd_cont_result *out) {
  b->p = p;
  b->rp = rp;
  char path[1024], fn[256];
  snprintf(fn, sizeof fn, "%s.csv", stem);
  if (hd_outfile_open(&b->csv, path_in(p, fn, path, sizeof path), "paper", p->err, p->errlen))
    return 1;
  hd_csv_header(b->csv.fp, cli_cont_cols, CLI_CONT_NCOLS); /* as `continue` writes them */
  hd_cont_opts co;
  hd_cont_opts_default(&co);
  co.from = from;
  co.to = to;
  co.transient = p->o->transient;
  co.switch_pd = switch_pd;
  if (out) { /* the steps of `humpdyn continue` with its default --points 31 */
    co.ds = 1.0 / 30.0;
    co.ds_max = 4.0 / 30.0;
  }
  hd_cont_result cr;
  char err[256];
  b->status = hd_continue(vp, rp, &p->o->sc, &co, on_orbit, b, &cr, err, sizeof err);
  b->switches = cr.switches;
  if (hd_outfile_commit(&b->csv, "paper", p->err, p->errlen)) return 1;
  if (out) {
    *out = cr;
    return 0;
  }
  if (b->n < 2) return 0; /* reported as not found */
  return both_formats(p, stem, draw_branch, b);
}

static int stage_stability(paper *p, results *R) {
  stage(p, "Continuing the period-1 orbit (Floquet multipliers, period doublings)");
  if (continue_into(p, &R->br, "stability_period1", &p->o->vp, &R->base, 40.0, 70.0, 0, NULL))
    return 1;
  hd_vehicle_params v80 = p->o->vp;
  v80.symmetric_damper = 1;
  v80.tire_liftoff = 1;
  R->r80 = R->base;
  R->r80.height = 0.080;
  if (continue_into(p, &R->pd80, "stability_pd80", &v80, &R->r80, 15.0, 18.0, 1, NULL)) return 1;
  if (!p->o->quick) { /* 86 mm, 18 -> 14 km/h, with the switches: the cascade */
    R->r86 = R->base;
    R->r86.height = 0.086;
    if (continue_into(p, &R->c86, "stability_cascade86", &v80, &R->r86, 18.0, 14.0, 1,
                      &R->cr86))
      return 1;
  }
  if (locus_into(p, &R->lpd, "stability_pd_locus", &v80, &R->r80, 1, HD_CONT_PD, 60.0, 100.0) ||
      locus_into(p, &R->lfold, "stability_fold_locus", &v80, &R->r80, 2, HD_CONT_FOLD, 70.0,
                 90.0))
    return 1;
  if (R->lpd.n < 2) return 0; /* reported as not found */
  loci_fig lf = {&R->lpd, &R->lfold};
  return both_formats(p, "stability_loci", draw_loci, &lf);
}

static int stage_design(paper *p, results *R) {
  if (!p->o->design) return 0;
  stage(p, "Design: %ld candidates (S x duty x H), window 50-70 km/h",
        p->o->design_points * p->o->design_points * 3);
  return run_design(p, &R->dc, &R->dacc);
}

/* ---- the claims ---------------------------------------------------------------------------- */

static paper_motion motion_of(const hd_classify_result *r) {
  paper_motion m = {r->motion, r->period,    r->ev.lambda1,     r->ev.lambda1_benettin,
                    r->ev.k01, r->converged, r->validity.valid};
  return m;
}

/* the evidence of every claim, from the sweeps and the speed runs */
static void fill_evidence(const results *R, paper_evidence *ev) {
  const sweep_data *f3 = &R->f3.d, *f3i = &R->f3i.d, *f7 = &R->f7.d, *f8w = &R->f8w.d,
                   *f8p = &R->f8p.d, *f0 = &R->f0;
  memset(ev, 0, sizeof *ev);
  ev->c1.a = count_in(f3, 40, 54.6);
  ev->c1.b = count_in(f3, 54.6, 63.8);
  ev->c1.c = count_in(f3, 63.8, 70);
  ev->c1.regions = R->f3.rg;
  ev->c1.nregions = R->f3.nrg;
  for (int i = 0; i < 3; ++i) {
    ev->speed[i].kmh = speed_kmh[i];
    ev->speed[i].impulse = motion_of(&R->sv[i].res[0]);
    ev->speed[i].ignore = motion_of(&R->sv[i].res[1]);
  }
  ev->c5.impulse = count_in(f3, 50, 70);
  ev->c5.ignore = count_in(f3i, 50, 70);
  ev->c6a.window = count_in(f7, 50, 70);
  ev->c6a.regions = R->f7.rg;
  ev->c6a.nregions = R->f7.nrg;
  ev->c6b.above = count_in(f7, 70, 80);
  ev->c7.keep_width = count_in(f8w, 50, 70);
  ev->c7.keep_period = count_in(f8p, 50, 70);
  ev->c8.original = mean_in(f0, f0->psp_spread, 50, 70);
  ev->c8.wide = mean_in(f7, f7->psp_spread, 50, 70);
  ev->c8.keep_width = mean_in(f8w, f8w->psp_spread, 50, 70);
  ev->c8.keep_period = mean_in(f8p, f8p->psp_spread, 50, 70);
  ev->c9.original = mean_in(f0, f0->arms, 50, 70);
  ev->c9.wide = mean_in(f7, f7->arms, 50, 70);
  ev->c9.keep_width = mean_in(f8w, f8w->arms, 50, 70);
  ev->c9.keep_period = mean_in(f8p, f8p->arms, 50, 70);
  const sweep_data *cfg[4] = {f0, f7, f8w, f8p}; /* the order of paper_c10_in */
  for (int i = 0; i < 4; ++i) {
    ev->c10.cfg[i].a50 = value_at(cfg[i], cfg[i]->arms, 50);
    ev->c10.cfg[i].a70 = value_at(cfg[i], cfg[i]->arms, 70);
    ev->c10.cfg[i].a80 = value_at(cfg[i], cfg[i]->arms, 80);
  }
  ev->c11.original = count_in(f3, 50, 70);
  ev->c11.wide = count_in(f7, 50, 70);
  ev->c11.keep_width = count_in(f8w, 50, 70);
  ev->c11.keep_period = count_in(f8p, 50, 70);
}

/* ---- the report's sections ------------------------------------------------------------------ */

/* source, the overall finding, the verdicts, the numerical settings */
static void report_intro(paper *p, const results *R) {
  const paper_opts *o = p->o;
  hd_report *r = p->rep;
  hd_report_para(r, "Source: \"The influence of parameters of consecutive speed control humps "
                    "on the chaotic vibration of a 2-DOF nonlinear vehicle model\". Every number "
                    "below was computed by humpdyn %s from the paper's equations (1)-(8) with its "
                    "parameters (corrected eq. 7: delta_s = 0.0800438 m). The paper's claims are "
                    "hypotheses: each verdict follows from the rule stated beside it.",
                 hd_version());
  /* the overall finding, from all classified sweeps */
  const sweep_data *all[5] = {&R->f3.d, &R->f3i.d, &R->f7.d, &R->f8w.d, &R->f8p.d};
  long npts = 0, nper = 0, np1 = 0, nch = 0, nqp = 0, nun = 0, ndv = 0;
  double lmin = INFINITY, lmax = -INFINITY;
  char m8[64];
  for (int i = 0; i < 5; ++i) {
    counts c = count_in(all[i], -1e300, 1e300);
    npts += c.total, nper += c.periodic, np1 += c.p1, nch += c.chaotic, nqp += c.quasi;
    nun += c.unsettled, ndv += c.diverged;
    for (long j = 0; j < all[i]->n; ++j)
      if (isfinite(all[i]->lyap[j])) {
        lmin = fmin(lmin, all[i]->lyap[j]);
        lmax = fmax(lmax, all[i]->lyap[j]);
      }
  }
  hd_report_heading(r, 2, "In short");
  hd_report_para(r,
                 "Over the %ld classified points of Figs. 3, 7 and 8 (both road-rate "
                 "treatments for Fig. 3): %ld periodic (%ld of them period-1), %ld chaotic, %ld "
                 "quasi-periodic, %ld unsettled, %ld diverged. The largest Lyapunov exponent "
                 "lies between %.4g and %.4g 1/s. With the paper's own equations and parameters "
                 "its chaotic region is %s, and the motion at 66.98 km/h is %s (the paper: "
                 "period-8). A bifurcation diagram that keeps the decaying transient of the "
                 "initial condition (Fig. S1) looks scattered.",
                 npts, nper, np1, nch, nqp, nun, ndv, lmin, lmax,
                 nch == 0 ? "not reproduced" : "reproduced in part (see the verdicts)",
                 motion_text(&R->sv[2].res[0], m8, sizeof m8));
  hd_report_heading(r, 2, "Verdicts");
  add_claims_table(r, R->cl, R->verdict, R->ncl);
  hd_report_heading(r, 2, "Numerical evidence");
  hd_report_para(r,
                 "Integrator %s, rtol %g, atol %g (rk4: %d steps per period), exact stops at "
                 "every hump edge, guard crossings (tire damper switch, tire contact) located. "
                 "Every sweep point: %ld transient + %ld recorded excitation periods from the "
                 "paper's initial condition [-delta_s, 0, -delta_u, 0]; then the classifier "
                 "continues from the point's final state: %ld more periods, %ld recorded for "
                 "the period test, the variational Lyapunov exponent (saltation at every "
                 "switching, Gram-Schmidt every period) and the 0-1 test; at the three speeds "
                 "of Figs. 4-6 also a Benettin two-trajectory estimate. The three speeds of Figs. 4-6 were also checked with rtol/100 "
                 "(converged = the same verdict). Region boundaries were located by bisection to "
                 "%.3g km/h. Road rate: impulse (docs/physics.md §2.3) unless stated; the ignore treatment is "
                 "reported beside it.",
                 hd_step_type_name(o->sc.method), o->sc.rtol, o->sc.atol, o->sc.steps_per_period,
                 o->transient, o->record, p->copts.transient, p->copts.record, o->resolution);
  hd_report_para(r, "Command: %s", o->command ? o->command : "humpdyn paper");
}

/* Figs. 4-6: one subsection per speed */
static void report_speeds(paper *p, const results *R) {
  hd_report *r = p->rep;
  hd_report_heading(r, 2, "Figs. 4-6: the three speeds");
  for (int i = 0; i < 3; ++i) {
    char a[256], b[256], c[256], ma[64];
    snprintf(a, sizeof a, "%s_phase.png", speed_stem[i]);
    snprintf(b, sizeof b, "%s_poincare.png", speed_stem[i]);
    snprintf(c, sizeof c, "%s_psp.png", speed_stem[i]);
    const hd_classify_result *res = &R->sv[i].res[0];
    hd_report_heading(r, 3, "V = %.2f km/h: %s (the paper: %s)", speed_kmh[i],
                      motion_text(res, ma, sizeof ma), paper_speed_statement(i));
    hd_report_para(r,
                   "lambda1 = %.5g 1/s (%.4g per period; Benettin %.5g 1/s), K = %.3g, period "
                   "residual %.3g, settled = %d, transient used %ld periods, converged = %s "
                   "(refined verdict: %s, period %d). Reason: %s.",
                   res->ev.lambda1, res->ev.lambda1_per_period, res->ev.lambda1_benettin,
                   res->ev.k01, res->ev.period_residual, res->ev.settled, res->ev.transient_used,
                   res->converged == 1 ? "true" : "false", hd_motion_name(res->refined_motion),
                   res->refined_period, res->ev.reason ? res->ev.reason : "-");
    char sa[512], sb[512], sc2[512];
    snprintf(sa, sizeof sa, "%s_phase.svg", speed_stem[i]);
    snprintf(sb, sizeof sb, "%s_poincare.svg", speed_stem[i]);
    snprintf(sc2, sizeof sc2, "%s_psp.svg", speed_stem[i]);
    hd_report_figure(r, a, sa, "phase plane of the recorded window (body, wheel)");
    hd_report_figure(r, b, sb, "Poincare map (one sample per excitation period)");
    hd_report_figure(r, c, sc2, "PSP diagram (peak-to-peak of x_s per period)");
  }
}

/* Figs. 3 and 7-10, and what would make Fig. 3 look scattered */
static void report_figures(paper *p, const results *R) {
  hd_report *r = p->rep;
  hd_report_heading(r, 2, "Fig. 3: bifurcation diagram, 40-70 km/h");
  hd_report_figure(r, "fig03_bifurcation.png", "fig03_bifurcation.svg",
                   "Fig. 3: Poincare samples of x_s against the speed (impulse road rate)");
  add_sweep_table(r, "Regions (impulse):", R->f3.rg, R->f3.nrg);
  hd_report_figure(r, "fig03_ignore.png", "fig03_ignore.svg",
                   "Fig. 3 with the road rate ignored at the edges");
  add_sweep_table(r, "Regions (ignore):", R->f3i.rg, R->f3i.nrg);
  report_speeds(p, R);
  hd_report_heading(r, 2, "Fig. 7: hump width S = 650 mm");
  hd_report_figure(r, "fig07_width650.png", "fig07_width650.svg",
                   "Fig. 7: bifurcation of x_s, S = 650 mm, S0 = 500 mm");
  add_sweep_table(r, "Regions:", R->f7.rg, R->f7.nrg);
  hd_report_heading(r, 2, "Fig. 8: duty cycle 42.4 %%, both readings");
  hd_report_para(r, "The paper does not say what is kept when the duty cycle changes. Reading 1 "
                    "keeps the width S = 500 mm (S0 = S/phi - S = 679.2 mm, L = 1179.2 mm); "
                    "reading 2 keeps the period L = 1000 mm (S = 424 mm, S0 = 576 mm).");
  hd_report_figure(r, "fig08a_duty42.4_keepwidth.png", "fig08a_duty42.4_keepwidth.svg",
                   "Fig. 8, reading 1 (S kept)");
  add_sweep_table(r, "Regions (S kept):", R->f8w.rg, R->f8w.nrg);
  hd_report_figure(r, "fig08b_duty42.4_keepperiod.png", "fig08b_duty42.4_keepperiod.svg",
                   "Fig. 8, reading 2 (L kept)");
  add_sweep_table(r, "Regions (L kept):", R->f8p.rg, R->f8p.nrg);
  hd_report_heading(r, 2, "Figs. 9 and 10: PSP and vibration strength");
  hd_report_para(r, "VS is not defined in the paper; here it is the RMS body acceleration over "
                    "the recorded window (m/s^2); vs_rms in the *_summary.csv files. The ISO 2631-1 "
                    "Wk-weighted a_w enters the design search below.");
  hd_report_figure(r, "fig09_psp.png", "fig09_psp.svg", "Fig. 9: PSP against speed, overlaid");
  hd_report_figure(r, "fig10_vs.png", "fig10_vs.svg", "Fig. 10: VS against speed, overlaid");

  hd_report_heading(r, 2, "What would make Fig. 3 look scattered");
  double m_short = mean_in(&R->f3s, R->f3s.xs_spread, 40, 70),
         m_loose = mean_in(&R->f3l, R->f3l.xs_spread, 40, 70),
         m_ok = mean_in(&R->f3.d, R->f3.d.xs_spread, 40, 70);
  hd_report_para(r,
                 "These figures are NOT the model's answer. Mean spread of the recorded x_s "
                 "samples per speed: converged settings %.3g m; with only 5 transient periods "
                 "%.3g m; with dopri5 at rtol 1e-3 (MATLAB ode45's default) %.3g m. A spread "
                 "well above the converged one means the picture shows a transient or solver "
                 "error, not an attractor.",
                 m_ok, m_short, m_loose);
  hd_report_figure(r, "figS1_short_transient.png", "figS1_short_transient.svg",
                   "NOT CONVERGED: 5 transient periods only (the initial condition's transient)");
  hd_report_figure(r, "figS2_loose_tolerance.png", "figS2_loose_tolerance.svg",
                   "NOT CONVERGED: loose tolerance rtol 1e-3");
}

/* the ten best candidates of the design search */
static void report_design_top(hd_report *r, const design_acc *dacc) {
  hd_design_candidate *sorted = malloc((size_t)dacc->n * sizeof *sorted);
  if (!sorted) return;
  memcpy(sorted, dacc->c, (size_t)dacc->n * sizeof *sorted);
  qsort(sorted, (size_t)dacc->n, sizeof *sorted, design_rank_cmp);
  const char *h[] = {"rank",     "S (mm)",           "duty (%)", "S0 (mm)",   "H (mm)",
                     "feasible", "worst a_w (m/s^2)", "control",  "objective", "verdict"};
  hd_report_table(r, 10, h);
  for (long i = 0; i < dacc->n && i < 10; ++i) {
    char c0[32], c1[32], c2[32], c3[32], c4[32], c6[32], c7[32], c8[32];
    snprintf(c0, sizeof c0, "%ld", i + 1);
    snprintf(c1, 32, "%g", sorted[i].width_mm);
    snprintf(c2, 32, "%g", sorted[i].duty_pct);
    snprintf(c3, 32, "%.1f", sorted[i].gap_mm);
    snprintf(c4, 32, "%g", sorted[i].height_mm);
    const char *row[] = {c0, c1, c2, c3, c4, sorted[i].feasible ? "yes" : "no",
                         num(c6, 32, "%.4g", sorted[i].aw_worst),
                         num(c7, 32, "%.4g", sorted[i].control),
                         num(c8, 32, "%.4g", sorted[i].objective),
                         hd_design_verdict_name(sorted[i].verdict)};
    hd_report_row(r, row);
  }
  free(sorted);
}

/* The loci of the doubling and of the period-2 fold in speed x height. */
static void report_loci(hd_report *r, const results *R) {
  const locus *a = &R->lpd, *b = &R->lfold;
  if (a->n < 2) {
    hd_report_para(r, "The period doubling's locus in speed and height could not be followed "
                      "(%s).",
                   hd_strerror(a->status));
    return;
  }
  long imin = 0, itop = 0;
  for (long i = 1; i < a->n; ++i)
    if (a->v[i] < a->v[imin]) imin = i;
  for (long i = 1; i < b->n; ++i)
    if (b->h[i] > b->h[itop]) itop = i;
  /* the doubling's locus at the height where the fold locus turns, by linear interpolation
   * between its points on either side of that height */
  double vat = NAN;
  for (long i = 1; b->n > 0 && i < a->n; ++i)
    if ((a->h[i - 1] - b->h[itop]) * (a->h[i] - b->h[itop]) <= 0.0 && a->h[i] != a->h[i - 1])
      vat = a->v[i - 1] + (a->v[i] - a->v[i - 1]) * (b->h[itop] - a->h[i - 1]) /
                              (a->h[i] - a->h[i - 1]);
  char fold[768];
  const int turns = b->n > 2 && itop > 0 && itop < b->n - 1 && b->h[itop] < 90.0 - 1e-6;
  if (b->n < 2)
    snprintf(fold, sizeof fold,
             "The fold of the period-2 orbit could not be followed in speed and height (%s).",
             hd_strerror(b->status));
  else if (turns && isfinite(vat))
    snprintf(fold, sizeof fold,
             "The fold of the period-2 orbit (humpdyn continue --period 2 --locus fold, "
             "70-90 mm; stability_fold_locus.csv) rises to %.2f mm at %.4f km/h and turns back "
             "there on the other phase of the same orbit; the doubling's locus is at %.4f km/h "
             "at that height. Below it the two loci bound the speeds where period 1 and "
             "period 2 coexist; where they meet the doubling turns from subcritical to "
             "supercritical (docs/physics.md 9.2a).",
             b->h[itop], b->v[itop], vat);
  else
    snprintf(fold, sizeof fold,
             "The fold of the period-2 orbit (humpdyn continue --period 2 --locus fold, "
             "70-90 mm; stability_fold_locus.csv) reaches %.2f mm at %.4f km/h without turning "
             "back inside the range followed%s.",
             b->h[itop], b->v[itop], b->status == HD_OK ? "" : " (it could not be followed to the end)");
  hd_report_para(r,
                 "Where in speed and height? The period doubling followed in both (humpdyn "
                 "continue --locus pd --param2 height, 60-100 mm; stability_pd_locus.csv) "
                 "has its least speed, %.4f km/h, at %.2f mm: a higher or a lower hump "
                 "doubles the period only at a higher speed. %s",
                 a->v[imin], a->h[imin], fold);
  hd_report_figure(r, "stability_loci.png", "stability_loci.svg",
                   "the period doubling's locus and the period-2 fold's, speed against height");
}

/* The cascade at 86 mm: the chain of doublings and the ratios of its intervals. */
static void report_cascade(paper *p, hd_report *r, const results *R) {
  if (p->o->quick) {
    hd_report_para(r, "Above the meeting point, at 86 mm, the doublings go on (a cascade, "
                      "stability_cascade86.csv): not computed in a quick run.");
    return;
  }
  const hd_cont_result *c = &R->cr86;
  char chain[768] = "", ratios[256] = "";
  size_t used = 0;
  for (int k = 0; k < c->ncascade && used + 1 < sizeof chain; ++k) {
    int n = snprintf(chain + used, sizeof chain - used, "%s%.4f km/h (period %d to %d)",
                     k ? ", " : "", c->cascade[k], c->cascade_period[k], 2 * c->cascade_period[k]);
    if (n < 0) break;
    used += (size_t)n;
  }
  double d[HD_CONT_MAX_CASCADE], e[HD_CONT_MAX_CASCADE];
  const int nd = hd_cont_cascade_ratios(c->cascade, c->ncascade, c->locate_width, d, e);
  used = 0;
  for (int k = 0; k < nd && used + 1 < sizeof ratios; ++k) {
    int n = snprintf(ratios + used, sizeof ratios - used, "%s%.3f +- %.3f", k ? ", " : "", d[k],
                     e[k]);
    if (n < 0) break;
    used += (size_t)n;
  }
  int up = 0, down = 0;
  for (int k = 1; k < c->ncascade; ++k)
    up |= c->cascade[k] > c->cascade[k - 1], down |= c->cascade[k] < c->cascade[k - 1];
  hd_report_para(r,
                 "Above the meeting point the doublings go on. At 86 mm, continued from 18 down "
                 "to 14 km/h with the switches (stability_cascade86.csv, %ld switches), the "
                 "longest chain of doublings, each on the branch born at the one before, is: "
                 "%s; it is %s in speed. The ratios of successive intervals, signed, with the "
                 "bound their location gives: %s. Feigenbaum's 4.669 is the limit of a long, "
                 "regular cascade, which a chain of this length cannot show (docs/physics.md "
                 "9.2a, where a sweep from the paper's initial condition also finds chaotic "
                 "motion at the lower speeds).",
                 R->c86.switches, c->ncascade ? chain : "none",
                 up && down ? "not monotone" : "monotone", nd ? ratios : "none (too few)");
}

static void report_stability(paper *p, const results *R) {
  const branch *b = &R->br;
  hd_report *r = p->rep;
  hd_report_heading(r, 2, "How far the period-1 motion is from instability, 40-70 km/h");
  if (b->n < 2) {
    hd_report_para(r, "The period-1 orbit could not be continued over 40-70 km/h (%s): no "
                      "multipliers are reported.", hd_strerror(b->status));
    return;
  }
  hd_report_para(r,
                 "The paper's regions B and C (quasiperiodic and chaotic motion) would need the "
                 "period-1 orbit to lose its stability somewhere in 40-70 km/h: a Floquet "
                 "multiplier reaching the unit circle. Continued by pseudo-arclength from 40 to "
                 "70 km/h (humpdyn continue, docs/physics.md 9.2), the orbit has %ld points, %ld "
                 "of them unstable, and %ld events (fold, period doubling, Neimark-Sacker or a "
                 "change of validity); %ld points are outside the physical range. The largest "
                 "multiplier's modulus |mu1| goes from %.4f (at %.2f km/h) to %.4f (at %.2f "
                 "km/h): the margin to instability is %.1f %% at its smallest.",
                 b->n, b->unstable, b->events, b->outside, b->mu_min, b->v_min, b->mu_max,
                 b->v_max, 100.0 * (1.0 - b->mu_max));
  hd_report_figure(r, "stability_period1.png", "stability_period1.svg",
                   "|mu1| of the period-1 orbit against speed, with the stability limit 1 "
                   "(stability_period1.csv: every point and event)");
  const branch *c = &R->pd80;
  hd_report_heading(r, 3, "Beyond the paper: a period doubling, with the symmetric damper and "
                          "tire lift-off over 80 mm humps");
  if (c->n < 2) {
    hd_report_para(r, "The period-1 orbit could not be continued over 15-18 km/h (%s).",
                   hd_strerror(c->status));
    return;
  }
  char evs[1024] = "";
  size_t used = 0;
  long ngraze = 0;
  for (int i = 0; i < c->nev && used + 1 < sizeof evs; ++i) {
    if (c->ev_kind[i] == HD_CONT_GRAZE) { /* counted, not listed */
      ngraze++;
      continue;
    }
    int k = snprintf(evs + used, sizeof evs - used, "%s%s of the period-%d orbit at %.5f km/h",
                     used ? "; " : "", c->ev_kind[i] == HD_CONT_PD     ? "period doubling"
                                       : c->ev_kind[i] == HD_CONT_FOLD ? "fold"
                                       : c->ev_kind[i] == HD_CONT_NS   ? "Neimark-Sacker point"
                                                                       : "change of validity",
                     c->ev_per[i], c->ev_v[i]);
    if (k < 0) break;
    used += (size_t)k;
  }
  if (ngraze > 0 && used + 1 < sizeof evs)
    snprintf(evs + used, sizeof evs - used,
             "%s%ld grazes (an orbit starts or stops touching a switching surface: tire "
             "lift-off, a damper's switch; listed in stability_pd80.csv)",
             used ? "; and " : "", ngraze);
  hd_report_para(r,
                 "Does a variant of the paper's model double its period, the road to chaos "
                 "that regions B and C would suggest? With the symmetric damper (c1 w + c2 "
                 "w|w|) and tire lift-off over 80 mm humps, the period-1 orbit continued over "
                 "15-18 km/h, with a switch onto the period-2 branch at each period doubling "
                 "(humpdyn continue --switch-pd; %ld switch), meets: %s. A period-2 branch "
                 "that leaves "
                 "its period doubling unstable and turns stable at a fold is a subcritical "
                 "doubling: between the two, period 1 and period 2 coexist, and which one a run "
                 "reaches depends on its start, not on the speed alone (docs/physics.md 9.2).",
                 c->switches, c->nev ? evs : "no event");
  hd_report_figure(r, "stability_pd80.png", "stability_pd80.svg",
                   "|mu1| of the period-1 orbit and of the period-2 orbit born at its period "
                   "doubling (stability_pd80.csv)");
  report_loci(r, R);
  report_cascade(p, r, R);
}

static void report_design(paper *p, const results *R) {
  if (!p->o->design) return;
  hd_report *r = p->rep;
  const hd_design_config *dc = &R->dc;
  hd_report_heading(r, 2, "Hump design: no chaos inside 50-70 km/h");
  long nf = 0, ng = 0;
  for (long i = 0; i < R->dacc.n; ++i) {
    nf += R->dacc.c[i].feasible;
    ng += R->dacc.c[i].verdict == HD_DESIGN_GOOD;
  }
  hd_report_para(r,
                 "Grid: S %g-%g mm x duty %g-%g %% x H %g-%g mm (%ld x %ld x %ld), classified "
                 "at %ld speeds in %g-%g km/h; the speed-control effect is a_rms at %g km/h over "
                 "the mean a_rms inside. Feasible (every window speed periodic): %ld of %ld. "
                 "Objective = control / worst a_w inside. Good (feasible and control > 1: the "
                 "humps shake a speeding car more than a compliant one): %ld; the ranking puts "
                 "them first, then the feasible designs that do not control speed "
                 "(no_speed_control), whatever their objective. All candidates: design.csv.",
                 dc->s_from, dc->s_to, dc->duty_from, dc->duty_to, dc->h_from, dc->h_to,
                 dc->s_points, dc->duty_points, dc->h_points, dc->v_points, dc->v_lo, dc->v_hi,
                 dc->v_above, nf, R->dacc.n, ng);
  report_design_top(r, &R->dacc);
  for (long ih = 0; ih < dc->h_points; ++ih) {
    double hmm = dc->h_points > 1 ? dc->h_from + (double)ih * (dc->h_to - dc->h_from) /
                                                     (double)(dc->h_points - 1)
                                  : dc->h_from;
    char a[64], b[64], c[128];
    snprintf(a, sizeof a, "design_H%g.png", hmm);
    snprintf(b, sizeof b, "design_H%g.svg", hmm);
    snprintf(c, sizeof c, "Design map at H = %g mm", hmm);
    hd_report_figure(r, a, b, c);
  }
}

/* ---- what a quick run cannot decide -------------------------------------------------------- */

static int unsettled_in(const sweep_data *d, double lo, double hi) {
  return count_in(d, lo, hi).unsettled;
}

static int motion_unsettled(const paper_motion *m) { return m->motion == HD_MOTION_UNSETTLED; }

/* Unsettled points among the evidence of claim @p name (a judge of paper_claims.c): the
 * classified points of its speed windows, or its classifications at one speed. C8-C10 rest
 * on means of unclassified columns too; their count is that of the classified sweeps of
 * the same configurations and windows (Fig. 3's for the original humps). */
static int claim_unsettled(const char *name, const paper_evidence *ev, const results *R) {
  const sweep_data *f3 = &R->f3.d, *f7 = &R->f7.d, *f8w = &R->f8w.d, *f8p = &R->f8p.d;
  if (strcmp(name, "C1") == 0) return ev->c1.a.unsettled + ev->c1.b.unsettled + ev->c1.c.unsettled;
  for (int i = 0; i < 3; ++i) {
    static const char *const speed[3] = {"C2", "C3", "C4"};
    if (strcmp(name, speed[i]) == 0)
      return motion_unsettled(&ev->speed[i].impulse) + motion_unsettled(&ev->speed[i].ignore);
  }
  if (strcmp(name, "C5") == 0) return ev->c5.impulse.unsettled + ev->c5.ignore.unsettled;
  if (strcmp(name, "C6a") == 0) return ev->c6a.window.unsettled;
  if (strcmp(name, "C6b") == 0) return ev->c6b.above.unsettled;
  if (strcmp(name, "C7") == 0) return ev->c7.keep_width.unsettled + ev->c7.keep_period.unsettled;
  if (strcmp(name, "C11") == 0)
    return ev->c11.original.unsettled + ev->c11.wide.unsettled + ev->c11.keep_width.unsettled +
           ev->c11.keep_period.unsettled;
  double hi = strcmp(name, "C10") == 0 ? 80 : 70; /* C8, C9: 50-70 km/h; C10: 50-80 */
  return unsettled_in(f3, 50, 70) + unsettled_in(f7, 50, hi) + unsettled_in(f8w, 50, hi) +
         unsettled_in(f8p, 50, hi);
}

/* The verdict column: the judge's verdict; in a quick run, a verdict other than confirmed
 * whose evidence holds unsettled points is undecided (more transient could change it). A
 * full run's verdicts are the judges' as they are. */
static void verdict_texts(const paper *p, const paper_evidence *ev, results *R) {
  for (int i = 0; i < R->ncl; ++i) {
    int nu = claim_unsettled(paper_judges[i].name, ev, R);
    if (p->o->quick && nu > 0 && R->cl[i].verdict != PAPER_CONFIRMED)
      snprintf(R->verdict[i], sizeof R->verdict[i],
               "undecided (quick run: %d unsettled classification%s in its evidence)", nu,
               nu == 1 ? "" : "s");
    else
      snprintf(R->verdict[i], sizeof R->verdict[i], "%s", paper_verdict_text(R->cl[i].verdict));
  }
}

/* Unsettled points over the classified sweeps of Figs. 3, 7, 8 (*total: their points). */
static long sweeps_unsettled(const results *R, long *total) {
  const sweep_data *all[5] = {&R->f3.d, &R->f3i.d, &R->f7.d, &R->f8w.d, &R->f8p.d};
  long nu = 0;
  *total = 0;
  for (int i = 0; i < 5; ++i) {
    counts c = count_in(all[i], -1e300, 1e300);
    nu += c.unsettled;
    *total += c.total;
  }
  return nu;
}

/* The quick run's banner, first in the report, and its one stderr warning line; a full run
 * with more than a tenth of its points unsettled gets the warning only. */
static void quick_banner(paper *p, const results *R) {
  long total, nu = sweeps_unsettled(R, &total);
  int nspeed = 0;
  for (int i = 0; i < 3; ++i)
    for (int t = 0; t < 2; ++t) nspeed += R->sv[i].res[t].motion == HD_MOTION_UNSETTLED;
  if (p->o->quick) {
    hd_report_banner(p->rep,
                     "Quick run (--quick): this report cannot decide the paper's claims. %ld of "
                     "%ld classified sweep points and %d of the 6 classifications at the speeds "
                     "of Figs. 4-6 did not settle within the short transient (%ld periods); a "
                     "claim whose evidence holds unsettled points is marked undecided. For the "
                     "verdicts run the full report: humpdyn paper (301 speeds per sweep, "
                     "transient 500, record 100; make run).",
                     nu, total, nspeed, p->o->transient);
    fprintf(stderr,
            "humpdyn: warning: %ld of %ld points did not settle within the transient (%ld "
            "periods): the quick run cannot decide the claims; run humpdyn paper without "
            "--quick\n",
            nu, total, p->o->transient);
  } else if (nu * 10 > total) {
    fprintf(stderr,
            "humpdyn: warning: %ld of %ld points did not settle within the transient (%ld "
            "periods): give a larger --transient\n",
            nu, total, p->o->transient);
  }
}

/* judge the claims, build the report and write report.md and report.html */
static int stage_report(paper *p, results *R) {
  stage(p, "Judging the claims and writing the report");
  paper_evidence ev;
  fill_evidence(R, &ev);
  R->ncl = paper_judge_all(&ev, R->cl, (int)(sizeof R->cl / sizeof R->cl[0]));
  verdict_texts(p, &ev, R);
  p->rep = hd_report_alloc("humpdyn: the paper's claims against the equations");
  if (!p->rep) return fail(p, "paper: out of memory");
  quick_banner(p, R);
  report_intro(p, R);
  report_figures(p, R);
  report_stability(p, R);
  report_design(p, R);
  hd_report_heading(p->rep, 2, "Files");
  hd_report_para(p->rep, "Each figure is written as PNG and SVG with its CSV data beside it: "
                         "<stem>.csv (value,k,x_s,v_s,x_u,v_u), <stem>_summary.csv "
                         "(value,motion,period,lyapunov,psp_mean,vs_rms,k01,xs_spread,valid,"
                         "valid_reason,outside_fraction: whether the point's motion stayed "
                         "inside the model's physical range). stability_period1.csv holds the "
                         "continued period-1 orbit in the columns of humpdyn continue (value,period,"
                         "stable,mu1_abs,...,event,valid,...), stability_pd80.csv the same for the "
                         "symmetric damper with lift-off over 80 mm humps, with the period-2 "
                         "branch; stability_pd_locus.csv and stability_fold_locus.csv the "
                         "loci of its period doubling and of the period-2 fold in speed and "
                         "height, in the columns of humpdyn continue --locus (value,value2,"
                         "period,...).");
  const char *dir = p->o->out_dir;
  if (hd_report_write(p->rep, dir, "report.md", "report.html", p->err, p->errlen)) return 1;
  if (!p->o->quiet)
    fprintf(stderr, "humpdyn paper: done in %.1f s; report: %s/report.md and %s/report.html\n",
            now() - p->t0, dir, dir);
  return 0;
}

typedef int (*stage_fn)(paper *p, results *R);

int paper_run(const paper_opts *o, char *err, size_t errlen) {
  static const stage_fn stages[] = {stage_fig3,    stage_speeds,    stage_fig7,
                                    stage_fig8,    stage_overlays,  stage_ignore,
                                    stage_scatter, stage_stability, stage_design,
                                    stage_report};
  paper P;
  memset(&P, 0, sizeof P);
  paper *p = &P;
  p->o = o;
  p->err = err;
  p->errlen = errlen;
  p->t0 = now();
  p->nstages = o->design ? 10 : 9;
  if (mkdir_p(o->out_dir))
    return fail(p, "paper: --out-dir %s: cannot create the directory: %s", o->out_dir,
                strerror(errno));
  hd_run_spec_default(&p->spec);
  p->spec.transient = o->transient;
  p->spec.record = o->record;
  hd_classify_opts_default(&p->copts);
  /* Sweep points are classified from their final state, after the sweep's transient:
   * a further 100 periods of settling, then the record of the classifier. */
  p->copts.transient = 100;
  /* 200 recorded periods are what the 0-1 test needs; the two-trajectory cross-check of
   * lambda1 is done at the three speeds of Figs. 4-6, not at every sweep point. */
  p->copts.record = 200;
  p->copts.benettin = 0;

  results *R = calloc(1, sizeof *R);
  if (!R) return fail(p, "paper: out of memory");
  make_roads(R, &o->rp);
  int rc = 0;
  for (size_t i = 0; i < sizeof stages / sizeof stages[0] && !rc; ++i) rc = stages[i](p, R);
  hd_report_free(p->rep);
  results_free(R);
  return rc;
}
