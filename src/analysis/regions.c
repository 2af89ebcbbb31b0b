/*
 * regions.c - the region finder (include/humpdyn/regions.h, docs/physics.md §4.8): a
 * classified grid, bisection of every change of class, maximal intervals of one class.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "humpdyn/regions.h"
#include "humpdyn/status.h"

int hd_region_class_same(const hd_region_class *a, const hd_region_class *b) {
  return a->motion == b->motion && a->period == b->period && a->outside == b->outside;
}

void hd_regions_free(hd_regions *r) {
  if (!r)
    return;
  free(r->iv);
  free(r->bd);
  free(r->s);
  memset(r, 0, sizeof *r);
}

/* by value, then by id (unique): a total order, so the sort is deterministic */
static int cmp_sample(const void *a, const void *b) {
  const hd_region_sample *x = a, *y = b;
  if (x->value != y->value)
    return x->value < y->value ? -1 : 1;
  return x->id < y->id ? -1 : x->id > y->id;
}

/* the brackets still open: differing neighbours more than res apart, with a midpoint
 * strictly inside */
static size_t open_brackets(const hd_region_sample *s, size_t n, double res, double *mid) {
  size_t k = 0;
  for (size_t i = 0; i + 1 < n; i++) {
    double a = s[i].value, b = s[i + 1].value, m = 0.5 * (a + b);
    if (hd_region_class_same(&s[i].cls, &s[i + 1].cls) || !(b - a > res) || !(m > a && m < b))
      continue;
    if (mid)
      mid[k] = m;
    k++;
  }
  return k;
}

static int make_intervals(hd_regions *r) {
  size_t i0 = 0;
  r->iv = malloc(r->ns * sizeof *r->iv);
  if (!r->iv)
    return HD_ENOMEM;
  for (size_t i = 1; i <= r->ns; i++) {
    if (i < r->ns && hd_region_class_same(&r->s[i].cls, &r->s[i0].cls))
      continue;
    hd_region_interval *v = &r->iv[r->niv++];
    v->from = r->s[i0].value;
    v->to = r->s[i - 1].value;
    v->cls = r->s[i0].cls;
    i0 = i;
  }
  if (r->niv > 1) {
    r->bd = malloc((r->niv - 1) * sizeof *r->bd);
    if (!r->bd)
      return HD_ENOMEM;
    for (size_t i = 0; i + 1 < r->niv; i++) {
      r->bd[i].lo = r->iv[i].to;
      r->bd[i].hi = r->iv[i + 1].from;
    }
    r->nbd = r->niv - 1;
  }
  return HD_OK;
}

int hd_regions_find(const double *values, const hd_region_class *cls, size_t n, double resolution,
                    hd_region_classify_fn classify, void *ctx, hd_regions *out) {
  double *mid = NULL;
  hd_region_class *mcls = NULL;
  int rc = HD_OK;
  if (!out)
    return HD_EINVAL;
  memset(out, 0, sizeof *out);
  if (!values || !cls || n == 0 || !(resolution > 0.0) || !isfinite(resolution))
    return HD_EINVAL;
  for (size_t i = 0; i < n; i++)
    if (!isfinite(values[i]) || (int)cls[i].motion < 0 || (int)cls[i].motion >= HD_MOTION_COUNT)
      return HD_EINVAL;
  out->s = malloc(n * sizeof *out->s);
  if (!out->s)
    return HD_ENOMEM;
  for (size_t i = 0; i < n; i++) {
    out->s[i].value = values[i];
    out->s[i].cls = cls[i];
    out->s[i].id = (long)i;
  }
  out->ns = n;
  qsort(out->s, n, sizeof *out->s, cmp_sample);

  /* bisection rounds; each round at most ns - 1 midpoints */
  while (classify && rc == HD_OK) {
    size_t k = open_brackets(out->s, out->ns, resolution, NULL);
    if (!k)
      break;
    double *nm = realloc(mid, k * sizeof *mid);
    hd_region_class *nc = nm ? realloc(mcls, k * sizeof *mcls) : NULL;
    if (nm)
      mid = nm;
    if (nc)
      mcls = nc;
    hd_region_sample *merged = nc ? malloc((out->ns + k) * sizeof *merged) : NULL;
    if (!merged) {
      rc = HD_ENOMEM;
      break;
    }
    open_brackets(out->s, out->ns, resolution, mid);
    for (size_t j = 0; j < k; j++) {
      mcls[j].motion = HD_MOTION_UNKNOWN; /* what a callback leaves unset */
      mcls[j].period = 0;
      mcls[j].outside = 0;
    }
    out->rounds++;
    int crc = classify(ctx, k, mid, mcls);
    if (crc != 0) {
      free(merged);
      rc = crc;
      break;
    }
    for (size_t j = 0; j < k; j++)
      if ((int)mcls[j].motion < 0 || (int)mcls[j].motion >= HD_MOTION_COUNT)
        mcls[j].motion = HD_MOTION_UNKNOWN;
    /* merge: each midpoint lies strictly inside its bracket, in increasing order */
    size_t a = 0, b = 0, m = 0;
    while (a < out->ns || b < k) {
      if (b >= k || (a < out->ns && out->s[a].value < mid[b])) {
        merged[m++] = out->s[a++];
      } else {
        merged[m].value = mid[b];
        merged[m].cls = mcls[b];
        merged[m].id = (long)n + out->steps + (long)b;
        m++;
        b++;
      }
    }
    free(out->s);
    out->s = merged;
    out->ns = m;
    out->steps += (long)k;
  }
  free(mid);
  free(mcls);
  if (rc == HD_OK)
    rc = make_intervals(out);
  if (rc != HD_OK)
    hd_regions_free(out);
  return rc;
}
