/*
 * consumer.c - a program outside the project, built against an installed humpdyn by
 * tests/install/check.sh (through pkg-config and through find_package(humpdyn), shared
 * and static). Public headers only: <humpdyn/humpdyn.h> and <humpdyn/io.h>.
 *
 *   consumer SPEED_KMH TRANSIENT RECORD
 *
 * Settings come from the io layer (defaults, three --set style overrides, the road
 * derived as the CLI derives it), the numbers from the core: the static deflections
 * delta_s, delta_u of the model and the Poincare samples of a trajectory from the paper's
 * initial condition. Printed with printf's "%.17g" (not the library's formatter):
 *   version,<hd_version()>
 *   delta_s_m,<value>
 *   delta_u_m,<value>
 *   k,t,x_s,v_s,x_u,v_u
 *   <one row per recorded period>
 * which check.sh compares with `humpdyn info` and `humpdyn poincare` at the same settings.
 * Exit status 0, or 1 with one line on stderr naming what failed.
 */
#include <stdio.h>
#include <stdlib.h>

#include <humpdyn/humpdyn.h>
#include <humpdyn/io.h>

typedef struct rows {
  long n;
} rows;

static int on_section(void *ctx, long k, double t, const double x[4]) {
  rows *r = ctx;
  r->n++;
  return printf("%ld,%.17g,%.17g,%.17g,%.17g,%.17g\n", k, t, x[0], x[1], x[2], x[3]) < 0 ? -1
                                                                                          : 0;
}

static int fail(const char *what, const char *err) {
  fprintf(stderr, "consumer: %s: %s\n", what, err);
  return 1;
}

int main(int argc, char **argv) {
  static const char *const keys[] = {"run.speed_kmh", "run.transient", "run.record"};
  char err[256] = "";
  char set[128];
  hd_settings s;
  hd_vehicle_params vp;
  hd_road_params rp;
  hd_solver_config sc;
  hd_run_spec spec;
  hd_model m;
  hd_solver *solver;
  hd_sinks sinks = {0};
  hd_run_result res;
  rows r = {0};
  double x0[4];
  int rc;

  if (argc != 4)
    return fail("usage", "consumer SPEED_KMH TRANSIENT RECORD");
  hd_settings_default(&s);
  for (int i = 0; i < 3; ++i) {
    snprintf(set, sizeof set, "%s=%s", keys[i], argv[i + 1]);
    if (hd_settings_apply_set(&s, set, err, sizeof err) != HD_OK)
      return fail(set, err);
  }
  if (hd_settings_resolve(&s, err, sizeof err) != HD_OK)
    return fail("settings", err);
  if (hd_settings_engine_resolve(&s, 0, err, sizeof err) != HD_OK)
    return fail("engine", err);
  hd_settings_to_params(&s, &vp, &rp, &sc, &spec);
  if (hd_model_init(&m, &vp, &rp, err, sizeof err) != HD_OK)
    return fail("model", err);
  hd_model_solver_config(&m, &sc);
  solver = hd_solver_alloc(&sc, 4, err, sizeof err);
  if (!solver)
    return fail("solver", err);

  printf("version,%s\n", hd_version());
  printf("delta_s_m,%.17g\n", m.veh.delta_s);
  printf("delta_u_m,%.17g\n", m.veh.delta_u);
  printf("k,t,x_s,v_s,x_u,v_u\n");
  spec.samples_per_period = 0;
  sinks.ctx = &r;
  sinks.section = on_section;
  hd_model_initial_state(&m, x0);
  rc = hd_trajectory_run(&m, solver, x0, &spec, &sinks, &res);
  hd_solver_free(solver);
  if (rc != HD_OK)
    return fail("run", res.why ? res.why : hd_strerror(rc));
  if (r.n != spec.record)
    return fail("run", "wrong number of Poincare samples");
  return fflush(stdout) == 0 ? 0 : fail("stdout", "write error");
}
