/*
 * poincare_map.c - a Poincare map of the quarter car, computed through libhumpdyn's C API.
 *
 *   example_poincare_map [SPEED_KMH [TRANSIENT [RECORD]]]      defaults: 58.6 500 100
 *
 * Builds the paper's vehicle and hump road (5 mm high, 500 mm wide, 500 mm apart) at the
 * given speed, integrates TRANSIENT excitation periods T (discarded) and RECORD periods,
 * and prints one stroboscopic sample per recorded period, at t_k = (TRANSIENT + k) T,
 * k = 0 .. RECORD-1, as CSV: k,t,x_s,v_s,x_u,v_u (s, m, m/s), 17 significant digits
 * (%.17g reads back to the same double).
 *
 * Build: see README.md ("C"), e.g. cc poincare_map.c $(pkg-config --cflags --libs humpdyn).
 *
 * Test (ctest -R example_poincare_map): tests/run_example.sh runs this program with the
 * arguments in poincare_map.cli and, independently, the CLI command written there,
 *   humpdyn poincare --speed 61.2 --transient 400 --record 30 --out - --quiet
 * and requires the two outputs to be identical byte for byte. Both sides use the same
 * solver settings (the library's defaults, which are the CLI's: dop853, rtol 1e-10,
 * atol 1e-12) and both print with %.17g, so any difference in how this program sets up the
 * model or the run (units, initial state, sample times) shows up as a mismatch.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>

#include <humpdyn/humpdyn.h>

/* The section sink: called once per recorded period with the state at t_k. */
static int print_sample(void *ctx, long k, double t, const double x[4]) {
  FILE *out = ctx;
  /* a negative return stops the run with HD_ESINK (here: stdout failed) */
  return fprintf(out, "%ld,%.17g,%.17g,%.17g,%.17g,%.17g\n", k, t, x[0], x[1], x[2], x[3]) < 0 ? -1
                                                                                               : 0;
}

/* Parse argument @p s as a number; exit 2 with a one-line message if it is not one. */
static double arg_double(const char *name, const char *s) {
  char *end;
  double v;
  errno = 0;
  v = strtod(s, &end);
  if (end == s || *end != '\0' || errno == ERANGE) {
    fprintf(stderr, "poincare_map: %s: not a number: '%s'\n", name, s);
    exit(2);
  }
  return v;
}

static long arg_long(const char *name, const char *s, long min, long max) {
  char *end;
  long v;
  errno = 0;
  v = strtol(s, &end, 10);
  if (end == s || *end != '\0' || errno == ERANGE || v < min || v > max) {
    fprintf(stderr, "poincare_map: %s must be an integer in [%ld, %ld], not '%s'\n", name, min, max,
            s);
    exit(2);
  }
  return v;
}

int main(int argc, char **argv) {
  hd_vehicle_params vp;
  hd_road_params rp;
  hd_model model;
  hd_solver_config sc;
  hd_solver *solver;
  hd_run_spec spec;
  hd_sinks sinks = {0};
  hd_run_result res;
  double x0[4], speed_kmh = 58.6;
  char err[256];
  int rc;

  if (argc > 4) {
    fprintf(stderr, "usage: %s [SPEED_KMH [TRANSIENT [RECORD]]]\n", argv[0]);
    return 2;
  }
  hd_run_spec_default(&spec); /* transient 500, record 100, section phase theta = 0 */
  if (argc > 1)
    speed_kmh = arg_double("SPEED_KMH", argv[1]);
  if (argc > 2)
    spec.transient = arg_long("TRANSIENT", argv[2], 0, 10000000);
  if (argc > 3)
    spec.record = arg_long("RECORD", argv[3], 1, 10000000);
  spec.samples_per_period = 0; /* no time grid: only the Poincare samples */

  /* The vehicle and the road, SI units. Start from the paper's values and change what you
   * study; hd_model_init checks every parameter and names the bad one. Lengths given in mm
   * are divided by 1000 and speeds in km/h by 3.6, as the CLI converts them. */
  hd_vehicle_params_default(&vp); /* e.g. vp.ms = 300.0; */
  hd_road_params_default(&rp);
  rp.height = 5.0 / 1000.0;  /* H, m */
  rp.width = 500.0 / 1000.0; /* S, m */
  rp.gap = 500.0 / 1000.0;   /* S0, m */
  rp.speed = hd_kmh_to_ms(speed_kmh);
  if (hd_model_init(&model, &vp, &rp, err, sizeof err) != HD_OK) {
    fprintf(stderr, "poincare_map: %s\n", err);
    return 2;
  }

  /* The integrator: dop853 with rtol 1e-10, atol 1e-12 (the defaults); its reference
   * period is the excitation period T = (S + S0) / V. */
  hd_solver_config_default(&sc);
  hd_model_solver_config(&model, &sc);
  solver = hd_solver_alloc(&sc, 4, err, sizeof err);
  if (!solver) {
    fprintf(stderr, "poincare_map: %s\n", err);
    return 1;
  }

  /* The paper's initial condition x0 = [-delta_s, 0, -delta_u, 0]. */
  hd_model_initial_state(&model, x0);
  sinks.ctx = stdout;
  sinks.section = print_sample;
  printf("k,t,x_s,v_s,x_u,v_u\n");
  rc = hd_trajectory_run(&model, solver, x0, &spec, &sinks, &res);
  hd_solver_free(solver);
  if (rc != HD_OK) {
    fprintf(stderr, "poincare_map: the run stopped at t = %g s: %s%s%s\n", res.t_reached,
            hd_strerror(rc), res.why ? ": " : "", res.why ? res.why : "");
    return 1;
  }
  return fflush(stdout) == 0 ? 0 : 1;
}
