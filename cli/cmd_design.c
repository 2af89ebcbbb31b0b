/*
 * cmd_design.c - `humpdyn design`: hump designs with no chaos inside a speed window
 * (SPEC §4; design.h says how a candidate is judged). Options of its own:
 *   --window-from KMH --window-to KMH --window-points N   speed-limit window (50, 70, 11)
 *   --above KMH                                            speed just above it (window-to + 10)
 *   --width-from MM --width-to MM --width-points N        hump width S (300, 900, 5)
 *   --duty-from PCT --duty-to PCT --duty-points N         duty cycle; S0 = S/phi - S (30, 70, 5)
 *   --height-from MM --height-to MM --height-points N     hump height H (3, 15, 3)
 *   --shortlist FILE   feasible candidates, best first (CSV); --top N of them (10; 0: all)
 *   --plot FILE        one map per height: FILE with _H<h> before the extension
 * --out gets every candidate, one row each, in grid order (S fastest, then duty, then H).
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "design_out.h"
#include "humpdyn/figure.h"
#include "humpdyn/humpdyn.h"
#include "humpdyn/io.h"
#include "options.h"

typedef struct dopt {
  const char *name;
  double *d; /* a number, or */
  long *l;   /* an integer */
  double lo, hi;
} dopt;

static int set_opt(const dopt *o, const char *v) {
  char *end;
  errno = 0;
  if (o->d) {
    double x = strtod(v, &end);
    if (errno || end == v || *end || !(x >= o->lo && x <= o->hi)) {
      cli_error("%s '%s': must be a number in [%g, %g]", o->name, v, o->lo, o->hi);
      return -1;
    }
    *o->d = x;
  } else {
    long x = strtol(v, &end, 10);
    if (errno || end == v || *end || x < (long)o->lo || x > (long)o->hi) {
      cli_error("%s '%s': must be an integer in [%ld, %ld]", o->name, v, (long)o->lo, (long)o->hi);
      return -1;
    }
    *o->l = x;
  }
  return 0;
}

typedef struct acc {
  hd_design_candidate *c;
  long n, cap;
  FILE *out;
  int progress;
} acc;

static int on_cand(void *ctx, const hd_design_candidate *c, const hd_point_result *w) {
  acc *a = ctx;
  (void)w;
  if (a->n < a->cap) a->c[a->n++] = *c;
  design_csv_row(a->out, c);
  if (a->progress) fprintf(stderr, "\rhumpdyn design: candidate %ld of %ld", a->n, a->cap);
  return 0;
}

static void help_own(void) {
  printf("\nOptions of design:\n"
         "  --window-from KMH --window-to KMH   speed-limit window (default 50 70)\n"
         "  --window-points N                   speeds classified inside it (default 11)\n"
         "  --above KMH                         speed just above the window for the "
         "speed-control effect (default window-to + 10)\n"
         "  --width-from MM --width-to MM --width-points N     hump width S (default 300 900 5)\n"
         "  --duty-from PCT --duty-to PCT --duty-points N      duty cycle, S0 = S/phi - S "
         "(default 30 70 5)\n"
         "  --height-from MM --height-to MM --height-points N  hump height H (default 3 15 3)\n"
         "  --shortlist FILE                    feasible candidates ranked by the objective (CSV)\n"
         "  --top N                             rows of the short list (default 10; 0: all "
         "feasible)\n"
         "--out columns: width_mm,duty_pct,gap_mm,height_mm,feasible,n_periodic,n_chaotic,\n"
         "n_quasiperiodic,n_unsettled,n_diverged,max_period,aw_worst,arms_inside,arms_above,\n"
         "control,objective,lambda_max. feasible: every window speed periodic. control: a_rms\n"
         "above the window over the mean a_rms inside. objective: control / worst a_w inside.\n"
         "--plot FILE.png draws one feasibility map per height (FILE_H<h>.png).\n");
}

int cmd_design(const cli_command *cmd, int argc, char **argv) {
  hd_design_config dc;
  hd_design_config_default(&dc);
  double above = NAN;
  long top = 10;
  const char *shortlist = NULL, *plot = NULL;
  const dopt opts[] = {
      {"--window-from", &dc.v_lo, NULL, 1e-3, 400},   {"--window-to", &dc.v_hi, NULL, 1e-3, 400},
      {"--window-points", NULL, &dc.v_points, 1, 1000}, {"--above", &above, NULL, 1e-3, 400},
      {"--width-from", &dc.s_from, NULL, 1e-3, 1e5},  {"--width-to", &dc.s_to, NULL, 1e-3, 1e5},
      {"--width-points", NULL, &dc.s_points, 1, 1000}, {"--duty-from", &dc.duty_from, NULL, 1e-6, 99.999},
      {"--duty-to", &dc.duty_to, NULL, 1e-6, 99.999}, {"--duty-points", NULL, &dc.duty_points, 1, 1000},
      {"--height-from", &dc.h_from, NULL, 1e-6, 200}, {"--height-to", &dc.h_to, NULL, 1e-6, 200},
      {"--height-points", NULL, &dc.h_points, 1, 1000}, {"--top", NULL, &top, 0, 1000000},
  };
  const size_t nopts = sizeof opts / sizeof opts[0];
  char **rest = calloc((size_t)argc + 1, sizeof *rest);
  if (!rest) return CLI_EXIT_FAIL;
  int nrest = 0, rc = CLI_EXIT_USAGE;
  rest[nrest++] = argv[0];
  for (int i = 1; i < argc; ++i) {
    const char *a = argv[i], *eq = strchr(a, '=');
    size_t len = eq ? (size_t)(eq - a) : strlen(a);
    const dopt *hit = NULL;
    for (size_t k = 0; k < nopts; ++k)
      if (strlen(opts[k].name) == len && strncmp(opts[k].name, a, len) == 0) hit = &opts[k];
    int is_sl = len == 11 && strncmp(a, "--shortlist", 11) == 0;
    int is_plot = len == 6 && strncmp(a, "--plot", 6) == 0;
    if (!hit && !is_sl && !is_plot) {
      rest[nrest++] = argv[i];
      continue;
    }
    const char *v = eq ? eq + 1 : (i + 1 < argc ? argv[++i] : NULL);
    if (!v) {
      cli_error("%.*s needs a value (try 'humpdyn design --help')", (int)len, a);
      goto out;
    }
    if (is_sl) shortlist = v;
    else if (is_plot) plot = v;
    else if (set_opt(hit, v)) goto out;
  }
  hd_settings s;
  int help = 0;
  char err[1024];
  if (cli_parse_options(cmd, nrest, rest, &s, &help, err, sizeof err) != CLI_CONTINUE) {
    cli_error("%s", err);
    goto out;
  }
  if (help) {
    cli_print_command_help(cmd, stdout);
    help_own();
    rc = CLI_EXIT_OK;
    goto out;
  }
  if (hd_settings_resolve(&s, err, sizeof err) != HD_OK ||
      hd_settings_engine_resolve(&s, 1, err, sizeof err) != HD_OK) {
    cli_error("%s", err);
    goto out;
  }
  dc.v_above = isfinite(above) ? above : dc.v_hi + 10.0;
  if (plot && hd_fig_format_of(plot) < 0) {
    cli_error("--plot %s: the extension must be .png, .svg or .pdf", plot);
    goto out;
  }
  hd_vehicle_params vp;
  hd_road_params rp;
  hd_solver_config sc;
  hd_run_spec spec;
  hd_settings_to_params(&s, &vp, &rp, &sc, &spec);
  dc.threads = (int)s.run.threads;
  if (s.solver.engine == HD_ENGINE_BATCH) {
    dc.engine = HD_SWEEP_ENGINE_BATCH;
    hd_settings_batch_config(&s, &dc.batch);
  }
  {
    hd_model m;
    if (hd_model_init(&m, &vp, &rp, err, sizeof err) != HD_OK) {
      cli_error("%s", err);
      goto out;
    }
  }
  hd_classify_opts co;
  hd_classify_opts_default(&co);
  co.transient = 100; /* after the comfort run's own transient (design.h) */
  acc a = {0};
  a.cap = hd_design_count(&dc);
  if (a.cap > 1000000) {
    cli_error("design: %ld candidates: at most 1000000", a.cap);
    goto out;
  }
  a.c = calloc((size_t)a.cap, sizeof *a.c);
  hd_outfile of, sl;
  memset(&sl, 0, sizeof sl);
  if (!a.c) {
    cli_error("out of memory");
    rc = CLI_EXIT_FAIL;
    goto out;
  }
  if (hd_outfile_open(&of, s.out_path, "--out", err, sizeof err) != HD_OK ||
      (shortlist && hd_outfile_open(&sl, shortlist, "--shortlist", err, sizeof err) != HD_OK)) {
    if (of.fp) hd_outfile_abort(&of);
    cli_error("%s", err);
    free(a.c);
    rc = CLI_EXIT_FAIL;
    goto out;
  }
  a.out = of.fp;
  a.progress = !s.quiet && isatty(fileno(stderr));
  design_csv_header(of.fp);
  int drc = hd_design_run(&dc, &vp, &rp, &sc, &spec, &co, on_cand, &a, err, sizeof err);
  if (a.progress) fputc('\n', stderr);
  if (drc != HD_OK) {
    hd_outfile_abort(&of);
    if (shortlist) hd_outfile_abort(&sl);
    cli_error("%s", err[0] ? err : hd_strerror(drc));
    free(a.c);
    rc = drc == HD_EINVAL ? CLI_EXIT_USAGE : CLI_EXIT_FAIL;
    goto out;
  }
  rc = CLI_EXIT_OK;
  if (shortlist) {
    hd_design_candidate *sorted = malloc((size_t)a.n * sizeof *sorted);
    if (sorted) {
      memcpy(sorted, a.c, (size_t)a.n * sizeof *sorted);
      qsort(sorted, (size_t)a.n, sizeof *sorted, design_rank_cmp);
      design_csv_header(sl.fp);
      for (long i = 0; i < a.n && sorted[i].feasible && (top == 0 || i < top); ++i)
        design_csv_row(sl.fp, &sorted[i]);
      free(sorted);
    }
    if (!sorted || hd_outfile_commit(&sl, "--shortlist", err, sizeof err) != HD_OK) {
      if (!sorted) hd_outfile_abort(&sl);
      cli_error("%s", sorted ? err : "out of memory");
      rc = CLI_EXIT_FAIL;
    }
  }
  if (rc == CLI_EXIT_OK && plot) {
    char prefix[1024];
    const char *dot = strrchr(plot, '.');
    snprintf(prefix, sizeof prefix, "%.*s", (int)(dot - plot), plot);
    const char *ext[1] = {dot + 1};
    if (design_maps(prefix, ext, 1, &dc, a.c, err, sizeof err)) {
      cli_error("%s", err);
      rc = CLI_EXIT_FAIL;
    }
  }
  if (rc == CLI_EXIT_OK) {
    if (hd_outfile_commit(&of, "--out", err, sizeof err) != HD_OK) {
      cli_error("%s", err);
      rc = CLI_EXIT_FAIL;
    }
  } else {
    hd_outfile_abort(&of);
  }
  free(a.c);
out:
  free(rest);
  return rc;
}
