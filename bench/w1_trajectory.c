/*
 * w1_trajectory.c - benchmark W1: one trajectory of 10^4 excitation periods at 58.6 km/h
 * (the paper's Fig. 5 speed) from the paper's initial condition, every period recorded
 * (Poincare sample and PSP), with the batched engine at its defaults on one lane.
 *
 * Same run, same thread: the scalar engine with dop853 at rtol 1e-10 and with rk4 at 200
 * steps per period over the whole trajectory; the error against dop853 at rtol 1e-12 over
 * all 10^4 samples, and separately over the samples after the first 100 periods (the
 * transient from the initial condition is where a coarse fixed step can miss a double
 * crossing of a kink). A single trajectory cannot use more than one thread.
 */
#include "bench_util.h"

int main(void) {
  const long rec = 10000;
  bench_header("W1 trajectory: 10^4 periods at 58.6 km/h, one lane");
  hd_model m;
  bench_model(&m, 58.6, 0.005, 0.5);
  hd_run_spec sp;
  hd_run_spec_default(&sp);
  sp.transient = 0;
  sp.record = rec;
  sp.samples_per_period = 0;
  sp.psp = 1;
  hd_batch_config bc;
  hd_batch_config_default(&bc);
  bc.threads = 1;
  hd_batch_workspace *w = hd_batch_alloc(1, rec);
  hd_batch_out o;
  hd_batch_stats st;
  double best = INFINITY, best_cpu = 0.0;
  for (int rep = 0; rep < 3; ++rep) {
    double c0 = bench_cpu(), t0 = bench_wall();
    if (hd_batch_run(w, &bc, 1, &m, NULL, &sp, &o, &st) != HD_OK)
      return 1;
    double dt = bench_wall() - t0, dc = bench_cpu() - c0;
    if (dt < best)
      best = dt, best_cpu = dc;
  }
  bench_scal r;
  r.sec = malloc((size_t)rec * 4 * sizeof(double));
  r.psp = malloc((size_t)rec * sizeof(double));
  double tsc[2];
  long nr[2];
  for (int q = 0; q < 2; ++q) {
    hd_solver_config c = q == 0 ? bench_dop853(1e-10) : bench_rk4(200);
    hd_solver *s = hd_solver_alloc(&c, 4, NULL, 0);
    double t0 = bench_wall();
    bench_scalar(&m, s, &sp, &r);
    tsc[q] = bench_wall() - t0;
    nr[q] = r.res.stats.nrhs;
    hd_solver_free(s);
  }
  hd_solver_config cref = bench_dop853(1e-12);
  hd_solver *s = hd_solver_alloc(&cref, 4, NULL, 0);
  bench_scal ref;
  ref.sec = malloc((size_t)rec * 4 * sizeof(double));
  ref.psp = malloc((size_t)rec * sizeof(double));
  bench_scalar(&m, s, &sp, &ref);
  double perr;
  double err = bench_lane_err(&o, 0, &ref, m.road.period, &perr);
  /* the same after the first 100 periods */
  double err_late = 0.0, vs = m.road.period / (2.0 * BENCH_PI);
  for (long k = 100; k < rec; ++k) {
    const double *b = o.sections + 4 * (size_t)k, *a = ref.sec + 4 * k;
    err_late = fmax(err_late, fmax(fabs(b[0] - a[0]), fabs(b[2] - a[2])));
    err_late = fmax(err_late, vs * fmax(fabs(b[1] - a[1]), fabs(b[3] - a[3])));
  }
  bench_row_header();
  char note[160];
  snprintf(note, sizeof note, "err after 100 periods %.2e m", err_late);
  printf("%-4s %9.4f %9.4f %12.3e %12.3e %8.1f %10.2e %10.2e %9.1f %9.1f  %s\n", "W1", best,
         best_cpu, (double)rec / best, (double)st.nrhs_lanes / best, bench_peak_rss_mb(), err, perr,
         tsc[0] / best, tsc[1] / best, note);
  printf("# batched: %s kernel, 1 lane (one 8-lane vector, 7 slots padding), %.1f RHS/period, "
         "%ld crossings located; scalar dop853 1e-10: %.3f s (%.0f RHS/period), rk4 200: "
         "%.3f s (%.0f RHS/period), whole trajectory, same thread\n",
         st.isa, (double)st.nrhs_lanes / (double)rec, o.ncross[0], tsc[0],
         (double)nr[0] / (double)rec, tsc[1], (double)nr[1] / (double)rec);
  free(r.sec);
  free(r.psp);
  free(ref.sec);
  free(ref.psp);
  hd_solver_free(s);
  hd_batch_free(w);
  return 0;
}
