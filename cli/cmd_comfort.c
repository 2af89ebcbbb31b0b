/*
 * cmd_comfort.c - `humpdyn comfort`: the vibration strength of the body acceleration over
 * the recorded window (docs/physics.md §4.6 "VS", comfort.h): a_rms, vs_db, a_w (ISO 2631-1 Wk), vdv,
 * crest, sampled at M f >= HD_COMFORT_FS_MIN with M = hd_comfort_samples_per_period().
 *
 * One point: key,value rows. With --param/--from/--to/--points a sweep (the same engine
 * as bifurcation, so a swept value gives the same bits as the one-point run there):
 * `value,a_rms,vs_db,a_w,vdv,crest` (+ direction for follow + both, + config with
 * --compare), empty fields for a diverged point. Figure (sweep): a_rms against the value,
 * one curve per configuration (the paper's Fig. 10).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "humpdyn/figure.h"
#include "sweep_run.h"

typedef struct curve {
  double *x, *y;
  size_t n, cap;
} curve;

typedef struct comfort_state {
  cli_sweep_cmd *c;
  int k, both, compare;
  long points, diverged;
  double first_diverged;
  hd_point_result one; /* the one-point result */
  int have_one;
  curve cv[1 + HD_SETTINGS_MAX_COMPARE][2]; /* per configuration: up, down */
  int oom;
} comfort_state;

static void curve_push(comfort_state *st, curve *cv, double x, double y) {
  if (cv->n == cv->cap) {
    size_t cap = cv->cap ? 2 * cv->cap : 256;
    double *nx = realloc(cv->x, cap * sizeof *nx), *ny;
    if (!nx) {
      st->oom = 1;
      return;
    }
    cv->x = nx;
    ny = realloc(cv->y, cap * sizeof *ny);
    if (!ny) {
      st->oom = 1;
      return;
    }
    cv->y = ny;
    cv->cap = cap;
  }
  cv->x[cv->n] = x;
  cv->y[cv->n] = y;
  cv->n++;
}

static int on_point(void *ctx, const hd_point_result *p) {
  comfort_state *st = ctx;
  cli_run *r = &st->c->r;
  const hd_comfort *f = &p->comfort;
  int ok = p->status == HD_OK;
  cli_csv csv;
  st->points++;
  if (!ok && st->diverged++ == 0)
    st->first_diverged = p->value;
  if (!st->c->sweeping) {
    st->one.status = p->status;
    st->one.t_reached = p->t_reached;
    st->one.why = p->why;
    st->one.comfort = p->comfort;
    st->one.freq = p->freq;
    st->have_one = 1;
    return 0;
  }
  cli_csv_begin(&csv, r->out.fp);
  cli_csv_value(&csv, p->value);
  cli_csv_num(&csv, ok ? f->a_rms : NAN);
  cli_csv_num(&csv, ok ? f->vs_db : NAN);
  cli_csv_num(&csv, ok ? f->a_w : NAN);
  cli_csv_num(&csv, ok ? f->vdv : NAN);
  cli_csv_num(&csv, ok ? f->crest : NAN);
  if (st->both)
    cli_csv_text(&csv, p->direction == HD_DIR_DOWN ? "down" : "up");
  if (st->compare)
    cli_csv_long(&csv, st->k);
  if (cli_csv_end(&csv) != 0)
    return cli_write_failed(r, "--out", r->set.out_path);
  if (r->set.plot_path)
    curve_push(st, &st->cv[st->k][p->direction == HD_DIR_DOWN], p->value, ok ? f->a_rms : NAN);
  return 0;
}

static int write_one(comfort_state *st) {
  cli_run *r = &st->c->r;
  const hd_comfort *f = &st->one.comfort;
  FILE *fp = r->out.fp;
  if (st->one.status != HD_OK) {
    cli_error("the state diverged at t = %.9g s (%s); no output written (the model is not "
              "valid there: try a lower --height or --speed)",
              st->one.t_reached, st->one.why ? st->one.why : "left the valid region");
    return CLI_EXIT_FAIL;
  }
  if (cli_kv_num(fp, "a_rms", f->a_rms) || cli_kv_num(fp, "vs_db", f->vs_db) ||
      cli_kv_num(fp, "a_w", f->a_w) || cli_kv_num(fp, "vdv", f->vdv) ||
      cli_kv_num(fp, "crest", f->crest) || cli_kv_num(fp, "peak_w", f->peak) ||
      cli_kv_num(fp, "a_mean", f->a_mean) || cli_kv_num(fp, "fs_hz", f->fs) ||
      cli_kv_num(fp, "samples", (double)f->n) || cli_kv_num(fp, "duration_s", f->duration))
    return cli_write_failed(r, "--out", r->set.out_path);
  return CLI_CONTINUE;
}

static int add_results(hd_summary *j, void *ctx) {
  const comfort_state *st = ctx;
  const cli_sweep_cmd *c = st->c;
  int rc = HD_OK;
  if (!c->sweeping) {
    const hd_comfort *f = &st->one.comfort;
    rc = hd_summary_result_double(j, "a_rms", f->a_rms);
    if (rc == HD_OK)
      rc = hd_summary_result_double(j, "vs_db", f->vs_db);
    if (rc == HD_OK)
      rc = hd_summary_result_double(j, "a_w", f->a_w);
    if (rc == HD_OK)
      rc = hd_summary_result_double(j, "vdv", f->vdv);
    if (rc == HD_OK)
      rc = hd_summary_result_double(j, "crest", f->crest);
    if (rc == HD_OK)
      rc = hd_summary_result_double(j, "fs_hz", f->fs);
    return rc;
  }
  rc = hd_summary_result_text(j, "param", c->info->name);
  if (rc == HD_OK)
    rc = hd_summary_result_text(j, "value_unit", c->info->user_unit);
  if (rc == HD_OK)
    rc = hd_summary_result_long(j, "points", st->points);
  if (rc == HD_OK)
    rc = hd_summary_result_long(j, "diverged_points", st->diverged);
  for (int k = 1; rc == HD_OK && k < c->nconfig; k++) {
    char key[32];
    snprintf(key, sizeof key, "config_%d", k);
    rc = hd_summary_result_text(j, key, c->cfg[k].compare);
  }
  return rc;
}

static int draw(comfort_state *st) {
  cli_sweep_cmd *c = st->c;
  cli_run *r = &c->r;
  hd_fig_opts o;
  hd_fig_series s[2 * (1 + HD_SETTINGS_MAX_COMPARE)];
  char sub[512], title[160], names[1 + HD_SETTINGS_MAX_COMPARE][2][160], err[1024];
  size_t ns = 0;
  if (st->oom) {
    cli_error("--plot %s: out of memory", r->set.plot_path);
    return CLI_EXIT_FAIL;
  }
  hd_fig_opts_default(&o);
  snprintf(title, sizeof title, "humpdyn comfort: vibration strength against %s", c->info->name);
  o.title = title;
  o.subtitle = cli_sweep_describe(c, 0, sub, sizeof sub);
  o.xlabel = c->info->label;
  o.ylabel = "VS = RMS a#ds#u (m/s#u2#d)";
  for (int k = 0; k < c->nconfig; k++)
    for (int d = 0; d < 2; d++) {
      curve *cv = &st->cv[k][d];
      if (!cv->n)
        continue;
      memset(&s[ns], 0, sizeof s[ns]);
      snprintf(names[k][d], sizeof names[k][d], "%s%s", c->cfg[k].label,
               st->both ? (d ? ", down" : ", up") : "");
      s[ns].name = c->nconfig > 1 || st->both ? names[k][d] : NULL;
      s[ns].x = cv->x;
      s[ns].y = cv->y;
      s[ns].n = cv->n;
      s[ns].style = cv->n > 60 ? HD_FIG_LINE : HD_FIG_LINE_MARKERS;
      s[ns].color = k;
      s[ns].dashed = d;
      ns++;
    }
  if (hd_fig_xy(r->set.plot_path, &o, s, ns, err, sizeof err) != HD_OK) {
    cli_error("%s", err);
    return CLI_EXIT_FAIL;
  }
  return CLI_CONTINUE;
}

int cmd_comfort(const cli_command *cmd, int argc, char **argv) {
  static const char *const kv_cols[] = {"key", "value"};
  static const char *const base_cols[] = {"value", "a_rms", "vs_db",     "a_w",
                                          "vdv",   "crest", "direction", "config"};
  cli_sweep_cmd *c = calloc(1, sizeof *c);
  comfort_state st;
  cli_sweeper sp;
  const char *cols[8];
  size_t ncols = 0;
  int rc;
  if (!c) {
    cli_error("out of memory");
    return CLI_EXIT_FAIL;
  }
  memset(&st, 0, sizeof st);
  st.c = c;
  rc = cli_sweep_setup(c, cmd, argc, argv, 0);
  if (rc == CLI_CONTINUE && !c->sweeping && c->nconfig > 1) {
    cli_error("--compare: only with a sweep (give --param, --from, --to, --points)");
    rc = CLI_EXIT_USAGE;
  }
  if (rc == CLI_CONTINUE && !c->sweeping && c->r.set.plot_path) {
    cli_error("--plot: comfort draws VS against a parameter: give a sweep (--param, --from, "
              "--to, --points)");
    rc = CLI_EXIT_USAGE;
  }
  if (rc == CLI_CONTINUE) {
    const hd_settings *s = &c->r.set;
    st.both = c->sweeping && s->sweep.mode == HD_SWEEP_USER_FOLLOW &&
              s->sweep.direction == HD_SWEEP_USER_BOTH;
    st.compare = c->nconfig > 1;
    if (c->sweeping) {
      for (size_t i = 0; i < 6; i++)
        cols[ncols++] = base_cols[i];
      if (st.both)
        cols[ncols++] = base_cols[6];
      if (st.compare)
        cols[ncols++] = base_cols[7];
      rc = cli_open_out(&c->r, cols, ncols);
    } else {
      rc = cli_open_out(&c->r, kv_cols, 2);
    }
  }
  if (rc == CLI_CONTINUE) {
    long per = c->sweeping ? c->r.set.sweep.points * (st.both ? 2 : 1) : 1;
    cli_sweeper_start(&sp, &c->r, per * c->nconfig);
    for (int k = 0; k < c->nconfig && rc == CLI_CONTINUE; k++) {
      hd_sweep *sw = cli_sweep_make(c, k, 0, 1, 0.0);
      if (!sw) {
        rc = CLI_EXIT_FAIL;
        break;
      }
      st.k = k;
      rc = cli_sweep_execute(&sp, sw, on_point, &st);
      hd_sweep_free(sw);
    }
    cli_sweeper_finish(&sp);
  }
  if (rc == CLI_CONTINUE && !c->sweeping)
    rc = st.have_one ? write_one(&st) : CLI_EXIT_FAIL;
  if (rc == CLI_CONTINUE && c->sweeping && st.diverged)
    fprintf(stderr,
            "humpdyn: warning: %ld of %ld points diverged (the first at %s = %.6g %s): their "
            "fields are empty\n",
            st.diverged, st.points, c->info->name, st.first_diverged, c->info->user_unit);
  if (rc == CLI_CONTINUE && c->r.set.plot_path)
    rc = draw(&st);
  if (rc == CLI_CONTINUE)
    rc = cli_finish(&c->r, NULL, add_results, &st, NULL);
  for (int k = 0; k <= HD_SETTINGS_MAX_COMPARE; k++)
    for (int d = 0; d < 2; d++) {
      free(st.cv[k][d].x);
      free(st.cv[k][d].y);
    }
  cli_sweep_cleanup(c);
  free(c);
  return rc;
}
