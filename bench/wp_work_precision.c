/*
 * wp_work_precision.c - the work-precision study behind the batched engine's default:
 * error of the Poincare samples against dop853 at rtol 1e-12 versus right-hand-side
 * evaluations per period, for fixed-step methods aligned to the hump edges (batched dp8
 * and rk4, kinks located or not; the scalar twins of Butcher's rk6 and Cooper-Verner cv8
 * with kinks located) and, for comparison, the adaptive scalar engine (dop853, dopri5) at
 * several tolerances. 16 speeds 40-70 km/h, 500 transient + 100 recorded periods.
 *
 * Columns: method, kinks (located / true mode at every stage), N (steps per period) or
 * rtol, RHS evaluations per period (per lane, crossings included), error (m; displacements,
 * velocities x T/2pi), and for batched rows the CPU time per lane-period (one thread).
 */
#include "bench_util.h"

#define NS 16

static hd_model models[NS];
static hd_run_spec spec;
static bench_scal refs[NS];

static double err_of(const hd_batch_out *o, size_t i) {
  return bench_lane_err(o, i, &refs[i], models[i].road.period, NULL);
}

static void row_batched(int method, int locate, int n) {
  hd_batch_config bc;
  hd_batch_config_default(&bc);
  bc.method = method;
  bc.locate_kinks = locate;
  bc.steps_per_period = n;
  bc.steps_per_wheel = 0.0; /* exactly n everywhere */
  bc.threads = 1;
  hd_batch_workspace *w = hd_batch_alloc(NS, spec.record);
  hd_batch_out o;
  hd_batch_stats st;
  double c0 = bench_cpu();
  hd_batch_run(w, &bc, NS, models, NULL, &spec, &o, &st);
  double dc = bench_cpu() - c0;
  double e = 0.0;
  for (size_t i = 0; i < NS; ++i)
    e = fmax(e, o.status[i] == HD_OK ? err_of(&o, i) : INFINITY);
  double per = (double)NS * (double)(spec.transient + spec.record);
  printf("%-8s %-8s %8d %10.1f %10.2e %10.3f\n", hd_batch_method_name(method, NULL),
         locate ? "located" : "true", n, (double)st.nrhs_lanes / per, e, 1e6 * dc / per);
  hd_batch_free(w);
}

static void row_scalar(const char *name, const hd_solver_config *cfg, const char *kinks,
                       const char *param) {
  double e = 0.0, nrhs = 0.0;
  bench_scal r;
  r.sec = malloc((size_t)spec.record * 4 * sizeof(double));
  r.psp = NULL;
  hd_run_spec sp = spec;
  sp.psp = 0;
  hd_solver *s = hd_solver_alloc(cfg, 4, NULL, 0);
  for (int i = 0; i < NS; ++i) {
    bench_scalar(&models[i], s, &sp, &r);
    nrhs += (double)r.res.stats.nrhs;
    double vs = models[i].road.period / (2.0 * BENCH_PI);
    for (long k = 0; k < spec.record; ++k) {
      const double *a = r.sec + 4 * k, *b = refs[i].sec + 4 * k;
      e = fmax(e, fmax(fabs(a[0] - b[0]), fabs(a[2] - b[2])));
      e = fmax(e, vs * fmax(fabs(a[1] - b[1]), fabs(a[3] - b[3])));
    }
  }
  hd_solver_free(s);
  free(r.sec);
  double per = (double)NS * (double)(spec.transient + spec.record);
  printf("%-8s %-8s %8s %10.1f %10.2e %10s\n", name, kinks, param, nrhs / per, e, "-");
}

int main(void) {
  bench_header("work-precision: 16 speeds 40-70 km/h, 500 + 100 periods, vs dop853 1e-12");
  hd_run_spec_default(&spec);
  spec.transient = 500;
  spec.record = 100;
  spec.samples_per_period = 0;
  spec.psp = 0;
  hd_solver_config cref = bench_dop853(1e-12);
  hd_solver *s = hd_solver_alloc(&cref, 4, NULL, 0);
  for (int i = 0; i < NS; ++i) {
    bench_model(&models[i], 40.0 + 30.0 * i / (NS - 1), 0.005, 0.5);
    refs[i].sec = malloc((size_t)spec.record * 4 * sizeof(double));
    refs[i].psp = NULL;
    bench_scalar(&models[i], s, &spec, &refs[i]);
  }
  hd_solver_free(s);
  printf("%-8s %-8s %8s %10s %10s %10s\n", "method", "kinks", "N|rtol", "rhs/period", "max_err_m",
         "us/lane-per");
  const int dp8_n[] = {4, 5, 6, 7, 8, 10, 12, 16, 24};
  for (size_t q = 0; q < sizeof dp8_n / sizeof dp8_n[0]; ++q)
    row_batched(HD_BATCH_DP8, 1, dp8_n[q]);
  const int dp8_t[] = {8, 12, 16, 24, 32};
  for (size_t q = 0; q < sizeof dp8_t / sizeof dp8_t[0]; ++q)
    row_batched(HD_BATCH_DP8, 0, dp8_t[q]);
  const int rk4_n[] = {32, 48, 64, 96, 128, 200};
  for (size_t q = 0; q < sizeof rk4_n / sizeof rk4_n[0]; ++q)
    row_batched(HD_BATCH_RK4, 1, rk4_n[q]);
  for (size_t q = 0; q < 3; ++q)
    row_batched(HD_BATCH_RK4, 0, rk4_n[2 * q + 1]);
  /* twins only: rk6, cv8 (kinks located as the scalar driver does) */
  const int tw_n[2][5] = {{12, 16, 24, 32, 48}, {6, 8, 10, 12, 16}};
  for (int m = 0; m < 2; ++m)
    for (int q = 0; q < 5; ++q) {
      hd_batch_config bc;
      hd_batch_config_default(&bc);
      bc.method = m == 0 ? HD_BATCH_RK6 : HD_BATCH_CV8;
      bc.steps_per_period = tw_n[m][q];
      hd_solver_config sc;
      hd_batch_twin_config(&bc, &sc);
      char par[16];
      snprintf(par, sizeof par, "%d", tw_n[m][q]);
      row_scalar(hd_batch_method_name(bc.method, NULL), &sc, "located", par);
    }
  const double tols[] = {1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11};
  for (int m = 0; m < 2; ++m)
    for (size_t q = 0; q < sizeof tols / sizeof tols[0]; ++q) {
      hd_solver_config c = bench_dop853(tols[q]);
      if (m == 1)
        c.method = hd_step_dopri5;
      char par[16];
      snprintf(par, sizeof par, "%.0e", tols[q]);
      row_scalar(m == 0 ? "dop853" : "dopri5", &c, "adaptive", par);
    }
  hd_solver_config r200 = bench_rk4(200);
  row_scalar("rk4", &r200, "located", "200");
  for (int i = 0; i < NS; ++i)
    free(refs[i].sec);
  return 0;
}
