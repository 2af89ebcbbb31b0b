/* readme_c.c - the C example of README.md: the peak-to-peak body travel PSP_k of each of
 * the 100 recorded periods at the paper's defaults (50 km/h, 500 periods of transient).
 * Test (ctest -R example_readme_c): its output must equal `humpdyn psp --out -` exactly
 * (tests/run_example.sh with readme_c.cli). */
#include <stdio.h>
#include <humpdyn/humpdyn.h>

static int row(void *ctx, long k, double t0, double xmin, double xmax) {
  (void)ctx;
  (void)t0;
  return printf("%ld,%.17g\n", k, xmax - xmin) < 0 ? -1 : 0;
}

int main(void) {
  hd_vehicle_params vp;
  hd_road_params rp;
  hd_model m;
  hd_solver_config sc;
  hd_run_spec spec;
  hd_sinks sinks = {.psp = row};
  hd_run_result res;
  double x0[4];
  hd_vehicle_params_default(&vp); /* the paper's quarter car */
  hd_road_params_default(&rp);    /* humps 5 mm high, 500 mm wide and apart; 50 km/h */
  if (hd_model_init(&m, &vp, &rp, NULL, 0) != HD_OK)
    return 2;
  hd_solver_config_default(&sc); /* dop853, rtol 1e-10, atol 1e-12 */
  hd_model_solver_config(&m, &sc);
  hd_solver *s = hd_solver_alloc(&sc, 4, NULL, 0);
  if (!s)
    return 1;
  hd_run_spec_default(&spec);     /* transient 500, record 100 periods */
  spec.samples_per_period = 0;    /* no time grid */
  spec.psp = 1;                   /* the PSP sink */
  hd_model_initial_state(&m, x0); /* [-delta_s, 0, -delta_u, 0] */
  puts("k,psp");
  int rc = hd_trajectory_run(&m, s, x0, &spec, &sinks, &res);
  hd_solver_free(s);
  return rc == HD_OK ? 0 : 1;
}
