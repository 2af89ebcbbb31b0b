/*
 * continuation.c - pseudo-arclength continuation of periodic orbits in one parameter,
 * with fold, period-doubling, Neimark-Sacker and validity events located by bisection
 * along the arc (continuation.h, docs/physics.md §9.2).
 *
 * Unknowns y = (xi, pi), xi_i = x_i / s_i (s the Lyapunov norm scales of the start),
 * pi = (p - from) / (to - from). G(y) = (P^N(x; p) - x) / s. A step from a point y_a with
 * unit tangent t_a: predictor y* = y_a + ds t_a; corrector Newton on
 *   G(y) = 0,  t_a . (y - y*) = 0
 * with the Jacobian [[S^-1 (M - I) S, dG/dpi], [t_a]]. The tangent at the new point
 * solves [[dG/dy], [t_a]] t = [0, 1], normalised.
 */
#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "floquet_internal.h"
#include "humpdyn/continuation.h"
#include "humpdyn/status.h"
#include "internal.h"

#define NMAX HD_LYAP_MAX_DIM

const char *hd_cont_event_name(hd_cont_event e) {
  static const char *const names[] = {"", "fold", "pd", "ns", "valid"};
  return (int)e >= 0 && (int)e <= HD_CONT_VALID ? names[e] : "?";
}

void hd_cont_opts_default(hd_cont_opts *o) {
  memset(o, 0, sizeof *o);
  o->param = HD_PARAM_SPEED;
  o->from = 40.0;
  o->to = 70.0;
  o->period = 1;
  o->transient = 500;
  o->ds = 0.01;
  o->ds_max = 0.05;
  o->ds_min = 1e-7;
  o->max_steps = 10000;
  o->tol = 1e-9;
  o->max_iter = 12;
}

typedef struct cont {
  const hd_vehicle_params *vp;
  const hd_road_params *rp;
  const hd_cont_opts *o;
  const hd_param_info *info;
  hd_solver_config cfg;
  hd_lyap_workspace *w;
  hd_solver *base;
  size_t n;
  int N;          /* the period of the branch being followed (o->period, doubled by a switch) */
  double s[NMAX]; /* scales of x */
  double range;   /* to - from, user unit */
} cont;

/* A point on the arc: the unknowns, the orbit there, the tangent. */
typedef struct node {
  double y[NMAX + 1];
  double t[NMAX + 1];
  double J[NMAX * (NMAX + 1)]; /* dG/dy at y (n rows of n + 1) */
  hd_floquet_result orbit;
} node;

static double value_of(const cont *c, const double *y) { return c->o->from + y[c->n] * c->range; }

static int model_at(const cont *c, double value, hd_model *m) {
  hd_vehicle_params vp = *c->vp;
  hd_road_params rp = *c->rp;
  hd_param_apply(c->o->param, value / c->info->user_div, c->o->keep, &vp, &rp);
  return hd_model_init(m, &vp, &rp, NULL, 0) == HD_OK ? HD_OK : HD_EINVAL;
}

/* The section times of model m: (theta) T and (N + theta) T, as the stops are computed. */
static void times(const cont *c, const hd_model *m, double *t0, double *t1) {
  *t0 = c->o->theta * m->road.period;
  *t1 = ((double)c->N + c->o->theta) * m->road.period;
}

/* P^N(x) at parameter value v by a plain run. */
static int map_plain(const cont *c, double v, const double *x, double *px) {
  hd_model m;
  if (model_at(c, v, &m) != HD_OK)
    return HD_EINVAL;
  double t0, t1, t;
  times(c, &m, &t0, &t1);
  hd_model_ode_ctx mc;
  hd_ode ode;
  hd_model_ode(&m, &mc, t0, &ode);
  hd_solver_reset(c->base);
  hd_solver_set_ref_period(c->base, m.road.period);
  memcpy(px, x, c->n * sizeof *px);
  t = t0;
  return hd_solver_run(c->base, &ode, &t, px, t1);
}

/* G, dG/dxi (scaled M - I) and dG/dpi at y; the orbit's data (M, x, validity) into *orb. */
static int eval(const cont *c, const double *y, double *G, double *J, hd_floquet_result *orb) {
  const size_t n = c->n;
  const double v = value_of(c, y);
  double x[NMAX];
  for (size_t i = 0; i < n; ++i)
    x[i] = y[i] * c->s[i];
  hd_model m;
  if (model_at(c, v, &m) != HD_OK)
    return HD_EINVAL;
  double t0, t1;
  times(c, &m, &t0, &t1);
  hd_model_lyap ml;
  hd_model_lyap_system(&m, t0, &ml);
  hd_monodromy md;
  int rc = hd_monodromy_ode(c->w, &ml.sys, t0, t1, 1, x, &md);
  if (rc != HD_OK)
    return rc;
  /* dP/dp by a central difference of the parameter's user value */
  const double h = 1e-6 * fmax(fabs(v), fabs(c->range));
  double pp[NMAX], pm[NMAX];
  rc = map_plain(c, v + h, x, pp);
  if (rc == HD_OK)
    rc = map_plain(c, v - h, x, pm);
  if (rc != HD_OK)
    return rc;
  const size_t w = n + 1;
  for (size_t i = 0; i < n; ++i) {
    G[i] = (md.x_end[i] - x[i]) / c->s[i];
    for (size_t j = 0; j < n; ++j)
      J[i * w + j] = (md.M[i * n + j] - (i == j ? 1.0 : 0.0)) * c->s[j] / c->s[i];
    J[i * w + n] = (pp[i] - pm[i]) / (2.0 * h) * c->range / c->s[i];
  }
  memset(orb, 0, sizeof *orb);
  orb->status = HD_OK;
  orb->period = c->N;
  orb->n = n;
  memcpy(orb->x, x, n * sizeof *x);
  memcpy(orb->M, md.M, n * n * sizeof *md.M);
  orb->ncross = md.ncross;
  orb->validity = md.validity;
  orb->t0 = t0;
  for (size_t i = 0; i < n; ++i)
    orb->residual_si[i] = md.x_end[i] - x[i];
  return hd_floquet_multipliers(orb, (double)c->N * m.road.period);
}

static double norm(size_t n, const double *v) {
  double a = 0.0;
  for (size_t i = 0; i < n; ++i)
    a += v[i] * v[i];
  return sqrt(a);
}

/* Newton from y* on G = 0 and row . (y - y*) = rhs_shift (row: the constraint's gradient).
 * On success b->y, b->orbit. */
static int correct(const cont *c, const double *ystar, const double *row, node *b) {
  const size_t n = c->n, w = n + 1;
  double y[NMAX + 1];
  memcpy(y, ystar, w * sizeof *y);
  for (int it = 0; it <= c->o->max_iter; ++it) {
    double G[NMAX + 1], J[(NMAX + 1) * (NMAX + 1)];
    int rc = eval(c, y, G, J, &b->orbit);
    if (rc != HD_OK)
      return rc;
    double con = 0.0;
    for (size_t i = 0; i < w; ++i)
      con += row[i] * (y[i] - ystar[i]);
    const double gn = norm(n, G);
    b->orbit.residual = gn;
    b->orbit.iterations = it;
    if (gn <= c->o->tol && fabs(con) <= c->o->tol) {
      memcpy(b->y, y, w * sizeof *y);
      memcpy(b->J, J, n * w * sizeof *J);
      return HD_OK;
    }
    for (size_t j = 0; j < w; ++j)
      J[n * w + j] = row[j];
    G[n] = con;
    for (size_t i = 0; i < w; ++i)
      G[i] = -G[i];
    if (!hd_linsolve(w, J, G))
      return HD_ENOCONV;
    for (size_t i = 0; i < w; ++i)
      y[i] += G[i];
    if (!hd_isfinite(norm(w, y)))
      return HD_ENOCONV;
  }
  return HD_ENOCONV;
}

/* The unit tangent at b (its Jacobian b->J), oriented along @p prev. */
static int tangent(const cont *c, node *b, const double *prev) {
  const size_t n = c->n, w = n + 1;
  double J[(NMAX + 1) * (NMAX + 1)], z[NMAX + 1];
  memcpy(J, b->J, n * w * sizeof *J);
  for (size_t j = 0; j < w; ++j)
    J[n * w + j] = prev[j];
  memset(z, 0, sizeof z);
  z[n] = 1.0;
  if (!hd_linsolve(w, J, z))
    return HD_ENOCONV;
  const double nz = norm(w, z);
  double dot = 0.0;
  for (size_t i = 0; i < w; ++i)
    dot += z[i] * prev[i];
  for (size_t i = 0; i < w; ++i)
    b->t[i] = (dot < 0.0 ? -z[i] : z[i]) / nz;
  return HD_OK;
}

/* Test functions of the events at an orbit: det(M - I), det(M + I) (from the multipliers),
 * the complex pairs outside the unit circle and their number, the validity. */
typedef struct tests {
  double fold, pd;
  int ns_out, npairs, valid;
} tests;

static tests tests_of(const hd_floquet_result *r) {
  tests t = {1.0, 1.0, 0, 0, r->validity.valid};
  double complex pf = 1.0, pp = 1.0;
  for (size_t i = 0; i < r->n; ++i) {
    const double complex mu = r->mu_re[i] + I * r->mu_im[i];
    pf *= mu - 1.0;
    pp *= mu + 1.0;
    if (r->mu_im[i] > 0.0) {
      t.npairs++;
      t.ns_out += r->mu_abs[i] > 1.0;
    }
  }
  t.fold = creal(pf);
  t.pd = creal(pp);
  return t;
}

static int changed(hd_cont_event e, const tests *a, const tests *b) {
  switch (e) {
  case HD_CONT_FOLD:
    return (a->fold < 0.0) != (b->fold < 0.0);
  case HD_CONT_PD:
    return (a->pd < 0.0) != (b->pd < 0.0);
  case HD_CONT_NS:
    return a->npairs == b->npairs && a->ns_out != b->ns_out;
  case HD_CONT_VALID:
    return a->valid != b->valid;
  default:
    return 0;
  }
}

/* Locate event e between a and b (at arclength ds from a along t_a) by bisection on the
 * arclength, into *out. */
static int locate(const cont *c, const node *a, double ds, hd_cont_event e, node *out) {
  const size_t w = c->n + 1;
  const tests ta = tests_of(&a->orbit);
  double lo = 0.0, hi = ds;
  node mid = *a;
  int have = 0;
  for (int it = 0; it < 60; ++it) {
    const double sm = 0.5 * (lo + hi);
    double ystar[NMAX + 1];
    for (size_t i = 0; i < w; ++i)
      ystar[i] = a->y[i] + sm * a->t[i];
    int rc = correct(c, ystar, a->t, &mid);
    if (rc != HD_OK)
      break;
    have = 1;
    *out = mid;
    const tests tm = tests_of(&mid.orbit);
    if (changed(e, &ta, &tm))
      hi = sm;
    else
      lo = sm;
    if (fabs(hi - lo) * fabs(c->range) <=
        (c->o->locate > 0.0 ? c->o->locate : 1e-6 * fabs(c->range)))
      break;
  }
  return have ? HD_OK : HD_ENOCONV;
}

static int emit(const cont *c, hd_cont_sink sink, void *ctx, const node *b, hd_cont_event e,
                hd_cont_result *res) {
  hd_cont_point p;
  p.value = value_of(c, b->y);
  p.event = e;
  p.orbit = b->orbit;
  res->points++;
  res->stopped_at = p.value;
  if (e != HD_CONT_NONE)
    res->events++;
  return sink && sink(ctx, &p) ? HD_STOPPED : HD_OK;
}

/* The start: the orbit at `from` (hd_floquet_model), its scales, tangent along +pi. */
static int start(cont *c, node *a, hd_cont_result *res, char *err, size_t errlen) {
  hd_model m;
  if (model_at(c, c->o->from, &m) != HD_OK)
    return hd_fail(err, errlen, HD_EINVAL, "continue: the model at the start is invalid");
  hd_floquet_opts fo;
  hd_floquet_opts_default(&fo);
  fo.period = c->o->period;
  fo.transient = c->o->transient;
  fo.theta = c->o->theta;
  fo.tol = c->o->tol;
  int rc = hd_floquet_model(&m, &c->cfg, NULL, &fo, &res->start, err, errlen);
  if (rc != HD_OK)
    return rc;
  hd_model_lyap ml;
  hd_model_lyap_system(&m, 0.0, &ml);
  const size_t n = c->n;
  memcpy(c->s, ml.scale, n * sizeof *c->s);
  memset(a, 0, sizeof *a);
  for (size_t i = 0; i < n; ++i)
    a->y[i] = res->start.x[i] / c->s[i];
  a->y[n] = 0.0;
  double G[NMAX + 1];
  int er = eval(c, a->y, G, a->J, &a->orbit);
  if (er != HD_OK)
    return er;
  a->orbit.residual = res->start.residual;
  a->orbit.iterations = res->start.iterations;
  double prev[NMAX + 1] = {0};
  prev[n] = 1.0;
  return tangent(c, a, prev);
}

static int check(const hd_cont_opts *o, char *err, size_t errlen) {
  const hd_param_info *pi = o ? hd_param_info_get(o->param) : NULL;
  if (!pi)
    return hd_fail(err, errlen, HD_EINVAL, "continue: not a sweepable parameter");
  if (!hd_isfinite(o->from) || !hd_isfinite(o->to) || o->from == o->to)
    return hd_fail(err, errlen, HD_EINVAL, "continue: --from %g and --to %g must differ", o->from,
                   o->to);
  if (o->period < 1 || o->period > HD_FLOQUET_MAX_PERIOD)
    return hd_fail(err, errlen, HD_EINVAL, "continue: period %d: must be in [1, %d]", o->period,
                   HD_FLOQUET_MAX_PERIOD);
  if (!(o->ds > 0.0) || !(o->ds_max >= o->ds) || !(o->ds_min > 0.0) || !(o->ds_min <= o->ds) ||
      o->max_steps < 1 || !(o->tol > 0.0) || o->max_iter < 1 || !(o->locate >= 0.0))
    return hd_fail(err, errlen, HD_EINVAL, "continue: bad step, tolerance or iteration options");
  return HD_OK;
}

/* The end: the orbit at pi = 1 (or 0 after a fold), by the corrector with pi fixed. */
static int finish(const cont *c, const node *a, double target, node *b) {
  const size_t n = c->n, w = n + 1;
  double row[NMAX + 1] = {0}, ystar[NMAX + 1];
  row[n] = 1.0;
  const double f = (target - a->y[n]) / a->t[n];
  for (size_t i = 0; i < w; ++i)
    ystar[i] = a->y[i] + f * a->t[i];
  ystar[n] = target;
  return correct(c, ystar, row, b);
}

/* Follow the branch from a (tangent a->t) to the end of the range; with @p npd, keep the
 * located period doublings (up to @p maxpd) in pd[] (*npd of them). */
static int follow(cont *c, node *a0, int switched, hd_cont_sink sink, void *ctx,
                  hd_cont_result *res, node *pd, int maxpd, int *npd) {
  const hd_cont_opts *o = c->o;
  const size_t n = c->n, w = n + 1;
  node a = *a0, b;
  int rc = HD_OK;
  double ds = o->ds;
  for (long k = 1; rc == HD_OK && res->points < o->max_steps; ++k) {
    double ystar[NMAX + 1];
    for (size_t i = 0; i < w; ++i)
      ystar[i] = a.y[i] + ds * a.t[i];
    const int last = ystar[n] >= 1.0 || ystar[n] <= 0.0;
    int cr = last ? finish(c, &a, ystar[n] >= 1.0 ? 1.0 : 0.0, &b) : correct(c, ystar, a.t, &b);
    if (cr != HD_OK) {
      if (cr != HD_ENOCONV && cr != HD_ESTEPSIZE && cr != HD_EMAXSTEPS && cr != HD_EDIVERGED)
        return cr;
      ds *= 0.5;
      if (ds < o->ds_min)
        return HD_ENOCONV;
      continue;
    }
    rc = tangent(c, &b, a.t);
    if (rc != HD_OK)
      return rc;
    /* events between a and b, in order of their place on the arc */
    const tests ta = tests_of(&a.orbit), tb = tests_of(&b.orbit);
    node ev[4];
    hd_cont_event kind[4];
    int ne = 0;
    double dist = 0.0;
    for (size_t i = 0; i < w; ++i)
      dist += (b.y[i] - a.y[i]) * a.t[i];
    for (int e = HD_CONT_FOLD; e <= HD_CONT_VALID; ++e)
      /* the first step of a branch born at a period doubling leaves its branch point,
       * where the period-2N map has the multiplier +1: not a fold */
      if (!(switched && k == 1 && e == HD_CONT_FOLD) && changed((hd_cont_event)e, &ta, &tb) &&
          locate(c, &a, dist, (hd_cont_event)e, &ev[ne]) == HD_OK)
        kind[ne++] = (hd_cont_event)e;
    for (int i = 1; i < ne; ++i) /* insertion sort by arc position from a */
      for (int j = i; j > 0; --j) {
        double dj = 0.0, dk = 0.0;
        for (size_t q = 0; q < w; ++q) {
          dj += (ev[j].y[q] - a.y[q]) * a.t[q];
          dk += (ev[j - 1].y[q] - a.y[q]) * a.t[q];
        }
        if (dj >= dk)
          break;
        node tn = ev[j];
        ev[j] = ev[j - 1];
        ev[j - 1] = tn;
        hd_cont_event te = kind[j];
        kind[j] = kind[j - 1];
        kind[j - 1] = te;
      }
    for (int i = 0; rc == HD_OK && i < ne; ++i) {
      rc = emit(c, sink, ctx, &ev[i], kind[i], res);
      if (rc == HD_OK && npd && kind[i] == HD_CONT_PD && *npd < maxpd)
        pd[(*npd)++] = ev[i];
    }
    if (rc == HD_OK)
      rc = emit(c, sink, ctx, &b, HD_CONT_NONE, res);
    if (rc != HD_OK || last)
      return rc;
    if (b.orbit.iterations <= 2)
      ds = fmin(1.5 * ds, o->ds_max);
    else if (b.orbit.iterations > 5)
      ds *= 0.7;
    a = b;
  }
  return rc;
}

/* The eigenvector of M for the multiplier -1 at a period doubling, by inverse iteration
 * on M + (1 + 1e-7) I, in the scaled coordinates, unit norm. */
static int pd_vector(const cont *c, const node *pd, double *v) {
  const size_t n = c->n;
  for (size_t i = 0; i < n; ++i)
    v[i] = 1.0 / sqrt((double)n);
  for (int it = 0; it < 8; ++it) {
    double A[NMAX * NMAX], z[NMAX];
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = 0; j < n; ++j)
        A[i * n + j] = pd->orbit.M[i * n + j] * c->s[j] / c->s[i] + (i == j ? 1.0 + 1e-7 : 0.0);
      z[i] = v[i];
    }
    if (!hd_linsolve(n, A, z))
      return HD_ENOCONV;
    const double nz = norm(n, z);
    if (!(nz > 0.0) || !hd_isfinite(nz))
      return HD_ENOCONV;
    for (size_t i = 0; i < n; ++i)
      v[i] = z[i] / nz;
  }
  return HD_OK;
}

/* The period-2N branch from the period doubling pd: the point itself, tangent along the
 * critical eigenvector with the parameter held. */
static int switch_branch(cont *c, const node *pd, node *a) {
  const size_t n = c->n;
  double v[NMAX];
  int rc = pd_vector(c, pd, v);
  if (rc != HD_OK)
    return rc;
  c->N *= 2;
  memset(a, 0, sizeof *a);
  memcpy(a->y, pd->y, (n + 1) * sizeof *a->y);
  double G[NMAX + 1];
  rc = eval(c, a->y, G, a->J, &a->orbit);
  if (rc != HD_OK)
    return rc;
  memcpy(a->t, v, n * sizeof *v);
  a->t[n] = 0.0;
  return HD_OK;
}

#define MAX_SWITCHES 16

static int run(cont *c, hd_cont_sink sink, void *ctx, hd_cont_result *res, char *err,
               size_t errlen) {
  /* the branch from the start, then (switch_pd) the period-2N branch of each period
   * doubling found, breadth first: each level's branches in the order their doublings were
   * met, at most MAX_SWITCHES in all */
  node *queue = malloc(MAX_SWITCHES * sizeof *queue);
  int qn[MAX_SWITCHES]; /* the period of the branch each doubling lies on */
  int head = 0, tail = 0;
  node a;
  if (!queue)
    return HD_ENOMEM;
  int rc = start(c, &a, res, err, errlen);
  if (rc == HD_OK)
    rc = emit(c, sink, ctx, &a, HD_CONT_NONE, res);
  int np = 0;
  if (rc == HD_OK)
    rc = follow(c, &a, 0, sink, ctx, res, queue, c->o->switch_pd ? MAX_SWITCHES : 0, &np);
  for (int i = 0; i < np; ++i)
    qn[i] = c->N;
  tail = np;
  while (rc == HD_OK && head < tail) {
    const node pd = queue[head];
    c->N = qn[head++];
    if (2 * c->N > HD_FLOQUET_MAX_PERIOD)
      continue;
    rc = switch_branch(c, &pd, &a);
    if (rc != HD_OK)
      break;
    res->switches++;
    rc = emit(c, sink, ctx, &a, HD_CONT_NONE, res);
    int found = 0;
    if (rc == HD_OK)
      rc = follow(c, &a, 1, sink, ctx, res, queue + tail, MAX_SWITCHES - tail, &found);
    for (int i = 0; i < found; ++i)
      qn[tail + i] = c->N;
    tail += found;
  }
  free(queue);
  return rc;
}

int hd_continue(const hd_vehicle_params *vp, const hd_road_params *rp, const hd_solver_config *cfg,
                const hd_cont_opts *o, hd_cont_sink sink, void *ctx, hd_cont_result *res, char *err,
                size_t errlen) {
  if (!res)
    return hd_fail(err, errlen, HD_EINVAL, "continue: missing result");
  memset(res, 0, sizeof *res);
  res->stopped_at = NAN;
  if (!vp || !rp || !cfg)
    return res->status = hd_fail(err, errlen, HD_EINVAL, "continue: missing argument");
  res->status = check(o, err, errlen);
  if (res->status != HD_OK)
    return res->status;
  cont c;
  memset(&c, 0, sizeof c);
  c.vp = vp;
  c.rp = rp;
  c.o = o;
  c.info = hd_param_info_get(o->param);
  c.range = o->to - o->from;
  hd_model m;
  int rc = model_at(&c, o->from, &m);
  if (rc != HD_OK)
    return res->status = hd_fail(err, errlen, HD_EINVAL,
                                 "continue: the model at --from %g is "
                                 "invalid",
                                 o->from);
  c.n = hd_model_dim(&m);
  c.N = o->period;
  c.cfg = *cfg;
  hd_model_solver_config(&m, &c.cfg);
  c.w = hd_lyap_alloc(&c.cfg, c.n, (int)c.n, err, errlen);
  c.base = c.w ? hd_solver_alloc(&c.cfg, c.n, err, errlen) : NULL;
  rc = c.base ? run(&c, sink, ctx, res, err, errlen) : HD_ENOMEM;
  hd_solver_free(c.base);
  hd_lyap_free(c.w);
  res->status = rc;
  return rc;
}
