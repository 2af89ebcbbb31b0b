/*
 * design_out.c - CSV rows, ranking and feasibility maps of hump design candidates.
 */
#include "design_out.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "humpdyn/figure.h"

void design_csv_header(FILE *fp) {
  fputs("width_mm,duty_pct,gap_mm,height_mm,feasible,n_periodic,n_chaotic,n_quasiperiodic,"
        "n_unsettled,n_diverged,max_period,aw_worst,arms_inside,arms_above,control,objective,"
        "lambda_max,verdict,n_outside\n",
        fp);
}

static void field(FILE *fp, double v) {
  if (isfinite(v)) fprintf(fp, ",%.17g", v);
  else fputc(',', fp);
}

void design_csv_row(FILE *fp, const hd_design_candidate *c) {
  fprintf(fp, "%.17g,%.17g,%.17g,%.17g,%d,%d,%d,%d,%d,%d,%d", c->width_mm, c->duty_pct, c->gap_mm,
          c->height_mm, c->feasible, c->n_periodic, c->n_chaotic, c->n_quasi, c->n_unsettled,
          c->n_diverged, c->max_period);
  field(fp, c->aw_worst);
  field(fp, c->arms_inside);
  field(fp, c->arms_above);
  field(fp, c->control);
  field(fp, c->objective);
  field(fp, c->lambda_max);
  const char *v = hd_design_verdict_name(c->verdict);
  fprintf(fp, ",%s,%d\n", v ? v : "", c->n_outside);
}

int design_rank_cmp(const void *x, const void *y) {
  const hd_design_candidate *a = x, *b = y;
  if (a->verdict != b->verdict) return a->verdict < b->verdict ? -1 : 1;
  double oa = isfinite(a->objective) ? a->objective : -1.0;
  double ob = isfinite(b->objective) ? b->objective : -1.0;
  if (oa != ob) return oa < ob ? 1 : -1;
  return (a->index > b->index) - (a->index < b->index);
}

char *design_map_path(char *buf, size_t len, const char *prefix, double height_mm,
                      const char *ext) {
  snprintf(buf, len, "%s_H%g.%s", prefix, height_mm, ext);
  return buf;
}

int design_maps(const char *prefix, const char *const *exts, size_t next,
                const hd_design_config *dc, const hd_design_candidate *c, char *err,
                size_t errlen) {
  long ns = dc->s_points, nd = dc->duty_points, nh = dc->h_points;
  double *xs = malloc((size_t)ns * sizeof *xs), *ys = malloc((size_t)nd * sizeof *ys);
  double *z = malloc((size_t)(ns * nd) * sizeof *z);
  unsigned char *mark = malloc((size_t)(ns * nd));
  int rc = 0;
  if (!xs || !ys || !z || !mark) {
    snprintf(err, errlen, "design: out of memory");
    rc = -1;
  }
  for (long ih = 0; ih < nh && rc == 0; ++ih) {
    double hmm = 0.0;
    for (long j = 0; j < nd; ++j)
      for (long i = 0; i < ns; ++i) {
        const hd_design_candidate *k = &c[ih * ns * nd + j * ns + i];
        xs[i] = k->width_mm;
        ys[j] = k->duty_pct;
        z[j * ns + i] = k->feasible ? k->objective : NAN;
        mark[j * ns + i] = k->feasible && k->verdict != HD_DESIGN_GOOD;
        hmm = k->height_mm;
      }
    for (size_t fmt = 0; fmt < next && rc == 0; ++fmt) {
      char path[1024], title[160];
      design_map_path(path, sizeof path, prefix, hmm, exts[fmt]);
      snprintf(title, sizeof title, "Hump designs at H = %g mm; hatched: not periodic at some "
                                    "speed in %g-%g km/h, or outside the model",
               hmm, dc->v_lo, dc->v_hi);
      char sub[256];
      snprintf(sub, sizeof sub, "colour: objective = (a_rms at %g km/h / mean a_rms inside) / "
                                "worst a_w inside; cross: feasible but not good (control <= 1%s)",
               dc->v_above, isfinite(dc->aw_limit) ? " or a_w above --aw-max" : "");
      hd_fig_opts fo;
      hd_fig_opts_default(&fo);
      fo.title = title;
      fo.subtitle = sub;
      fo.xlabel = "hump width S (mm)";
      fo.ylabel = "duty cycle phi (%)";
      fo.cell_mark = mark;
      if (hd_fig_map_values(path, &fo, xs, (size_t)ns, ys, (size_t)nd, z,
                            "objective (s#u2#d/m)", err, errlen) != 0)
        rc = -1;
    }
  }
  free(xs);
  free(ys);
  free(z);
  free(mark);
  return rc;
}
