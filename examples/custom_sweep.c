/*
 * custom_sweep.c - a speed sweep through libhumpdyn's sweep API, with a callback of your own
 * that receives every point's results.
 *
 *   example_custom_sweep [FROM_KMH TO_KMH POINTS]              defaults: 50 60 11
 *
 * Runs the paper's vehicle over the paper's humps (5 mm high, 500 mm wide, 500 mm apart) at
 * POINTS speeds spaced evenly from FROM_KMH to TO_KMH. Every point starts from the paper's
 * initial condition, runs 500 excitation periods of transient and records 100 (the
 * defaults). The points are computed in parallel (OpenMP, all cores) and handed to the
 * callback on_point() one at a time, in speed order; the results are bit-identical for any
 * number of threads. The callback prints, per speed,
 *   value     the speed, km/h (shortest of %.15g/%.16g/%.17g that reads back exactly)
 *   psp_mean  the mean over the recorded periods of PSP_k = max x_s - min x_s, m
 *   vs_rms    the RMS body acceleration over the recorded window (sampled at >= 2 kHz), m/s^2
 * and tells on stderr about a point that diverged (a result, not a failure of the sweep).
 * Everything else a point has (its Poincare samples, the per-period PSP, all comfort
 * figures, the final state, solver counters) is in hd_point_result: see humpdyn/sweep.h.
 *
 * Build: see README.md ("C"), e.g. cc custom_sweep.c $(pkg-config --cflags --libs humpdyn).
 *
 * Test (ctest -R example_custom_sweep): tests/run_example.sh runs this program with the
 * arguments in custom_sweep.cli and, independently, the CLI command written there,
 *   humpdyn bifurcation --engine scalar --from 56 --to 60 --points 9 --summary - ...
 * and requires this program's CSV to equal the columns value,psp_mean,vs_rms of the CLI's
 * --summary, character for character. The engines are the same on both sides: this program
 * uses the sweep's default scalar engine (hd_solver, dop853, rtol 1e-10, atol 1e-12, the
 * defaults of hd_solver_config_default and of the CLI), and --engine scalar makes the CLI
 * use it too (the CLI's bifurcation defaults to the batched SIMD engine, whose numbers
 * differ in the last digits). The classification columns of --summary (motion, period,
 * lyapunov) come from an extra analysis the CLI runs after each point; they are not
 * compared.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include <humpdyn/humpdyn.h>

/* What the callback needs besides the result: here only where to print and a counter. */
typedef struct sweep_out {
  FILE *fp;
  long diverged;
} sweep_out;

/* The shortest of %.15g, %.16g, %.17g that reads back as the same double. */
static void print_value(FILE *fp, double v) {
  char buf[40];
  for (int prec = 15; prec <= 17; prec++) {
    snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (strtod(buf, NULL) == v)
      break;
  }
  fputs(buf, fp);
}

/* The callback: one call per point, in index order, from one thread at a time. The result
 * and its arrays belong to the sweep and are reused: copy what you want to keep. */
static int on_point(void *ctx, const hd_point_result *r) {
  sweep_out *o = ctx;
  if (r->status != HD_OK) {
    /* diverged (r->why says how) or invalid parameters (r->msg says which) */
    fprintf(stderr, "custom_sweep: %g km/h: %s %s\n", r->value, hd_strerror(r->status),
            r->why ? r->why : r->msg);
    o->diverged++;
    return 0; /* go on with the next point; a positive return would stop the sweep */
  }
  print_value(o->fp, r->value);
  /* r->psp[0 .. npsp-1] holds PSP_k; r->psp_mean is their mean. Poincare samples:
   * r->poincare[4 k + j], k < r->nsec, j = 0..3 for x_s, v_s, x_u, v_u. */
  fprintf(o->fp, ",%.17g,%.17g\n", r->psp_mean, r->comfort.a_rms);
  return ferror(o->fp) ? -1 : 0; /* negative: the sweep stops with HD_ESINK */
}

static double arg_double(const char *name, const char *s) {
  char *end;
  double v;
  errno = 0;
  v = strtod(s, &end);
  if (end == s || *end != '\0' || errno == ERANGE || !isfinite(v)) {
    fprintf(stderr, "custom_sweep: %s: not a finite number: '%s'\n", name, s);
    exit(2);
  }
  return v;
}

int main(int argc, char **argv) {
  hd_vehicle_params vp;
  hd_road_params rp;
  hd_solver_config sc;
  hd_run_spec spec;
  hd_sweep_config cfg;
  hd_sweep *sw;
  sweep_out out = {stdout, 0};
  hd_sweep_sinks sinks = {0};
  hd_sweep_stats st;
  char err[512];
  int rc;

  if (argc != 1 && argc != 4) {
    fprintf(stderr, "usage: %s [FROM_KMH TO_KMH POINTS]\n", argv[0]);
    return 2;
  }

  /* The base vehicle and road; the swept parameter (the speed) is replaced per point. */
  hd_vehicle_params_default(&vp);
  hd_road_params_default(&rp);   /* H = 5 mm, S = S0 = 500 mm */
  hd_solver_config_default(&sc); /* dop853, rtol 1e-10, atol 1e-12 */
  hd_run_spec_default(&spec);    /* transient 500, record 100, theta 0 */

  hd_sweep_config_default(&cfg); /* fresh starts, scalar engine, psp and comfort on */
  cfg.param = HD_PARAM_SPEED;
  /* from/to in km/h: SI value = value / unit_div, the same division as the CLI's */
  cfg.unit_div = hd_param_info_get(HD_PARAM_SPEED)->user_div;
  cfg.from = 50.0;
  cfg.to = 60.0;
  cfg.points = 11;
  if (argc == 4) {
    char *end;
    cfg.from = arg_double("FROM_KMH", argv[1]);
    cfg.to = arg_double("TO_KMH", argv[2]);
    errno = 0;
    cfg.points = strtol(argv[3], &end, 10);
    if (end == argv[3] || *end != '\0' || errno == ERANGE || cfg.points < 1) {
      fprintf(stderr, "custom_sweep: POINTS must be a positive integer, not '%s'\n", argv[3]);
      return 2;
    }
  }

  /* hd_sweep_alloc checks the configuration; a point whose own parameters are invalid
   * (a speed <= 0, say) comes back as a result with status HD_EINVAL. */
  sw = hd_sweep_alloc(&cfg, &vp, &rp, &sc, &spec, err, sizeof err);
  if (!sw) {
    fprintf(stderr, "custom_sweep: %s\n", err);
    return 2;
  }
  sinks.ctx = &out;
  sinks.point = on_point;
  printf("value,psp_mean,vs_rms\n");
  rc = hd_sweep_run(sw, &sinks, &st);
  hd_sweep_free(sw);
  if (rc != HD_OK) {
    fprintf(stderr, "custom_sweep: the sweep stopped: %s\n", hd_strerror(rc));
    return 1;
  }
  if (out.diverged)
    fprintf(stderr, "custom_sweep: %ld of %ld points diverged or were invalid\n", out.diverged,
            st.emitted);
  return fflush(stdout) == 0 ? 0 : 1;
}
