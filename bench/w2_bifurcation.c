/*
 * w2_bifurcation.c - benchmark W2: a bifurcation diagram, 1000 speeds 40-70 km/h, 500
 * transient + 100 recorded periods, Poincare samples and PSP at every speed (the paper's
 * Fig. 3 at 1000 points), with the batched engine at its defaults (dp8, N = 8, kinks
 * located, all threads).
 *
 * Same run: the scalar engine (hd_trajectory_run, OpenMP over points as the sweep engine
 * does) with dop853 at the default rtol 1e-10 and with rk4 at 200 steps per period, on every
 * 10th speed, extrapolated to 1000 (said in the notes); the error against dop853 at rtol
 * 1e-12 on every 4th speed. The batched time is the best of 3 runs (after a warm-up that
 * starts the OpenMP threads).
 */
#include "bench_util.h"

int main(void) {
  const long npts = 1000, tr = 500, rec = 100;
  bench_header("W2 bifurcation: 1000 speeds 40-70 km/h, 500 + 100 periods");
  hd_model *m = malloc((size_t)npts * sizeof *m);
  for (long i = 0; i < npts; ++i)
    bench_model(&m[i], 40.0 + 30.0 * (double)i / (double)(npts - 1), 0.005, 0.5);
  hd_run_spec sp;
  hd_run_spec_default(&sp);
  sp.transient = tr;
  sp.record = rec;
  sp.samples_per_period = 0;
  sp.psp = 1;
  hd_batch_config bc;
  hd_batch_config_default(&bc);
  hd_batch_workspace *w = hd_batch_alloc((size_t)npts, rec);
  hd_batch_out o;
  hd_batch_stats st;
  { /* warm-up: threads, pages */
    hd_run_spec s2 = sp;
    s2.transient = 5;
    s2.record = 5;
    hd_batch_run(w, &bc, 64, m, NULL, &s2, &o, NULL);
  }
  double best = INFINITY, best_cpu = 0.0;
  for (int rep = 0; rep < 3; ++rep) {
    double c0 = bench_cpu(), t0 = bench_wall();
    if (hd_batch_run(w, &bc, (size_t)npts, m, NULL, &sp, &o, &st) != HD_OK)
      return 1;
    double dt = bench_wall() - t0, dc = bench_cpu() - c0;
    if (dt < best)
      best = dt, best_cpu = dc;
  }
  long ndiv = 0;
  for (long i = 0; i < npts; ++i)
    ndiv += o.status[i] != HD_OK;

  /* scalar engine on every 10th point */
  long nsub = npts / 10, *sub = malloc((size_t)nsub * sizeof *sub);
  for (long j = 0; j < nsub; ++j)
    sub[j] = 10 * j;
  hd_solver_config cd = bench_dop853(1e-10), cr = bench_rk4(200);
  long nr_d = 0, nr_r = 0;
  double t_d = bench_scalar_time(m, sub, nsub, &cd, &sp, &nr_d) * (double)npts / (double)nsub;
  double t_r = bench_scalar_time(m, sub, nsub, &cr, &sp, &nr_r) * (double)npts / (double)nsub;

  /* error against dop853 at 1e-12 on every 4th point */
  hd_solver_config cref = bench_dop853(1e-12);
  double err = 0.0, perr = 0.0;
#ifdef _OPENMP
#pragma omp parallel
#endif
  {
    hd_solver *s = hd_solver_alloc(&cref, 4, NULL, 0);
    bench_scal r;
    r.sec = malloc((size_t)rec * 4 * sizeof(double));
    r.psp = malloc((size_t)rec * sizeof(double));
    double e = 0.0, pe = 0.0;
#ifdef _OPENMP
#pragma omp for schedule(dynamic, 1)
#endif
    for (long i = 0; i < npts; i += 4) {
      bench_scalar(&m[i], s, &sp, &r);
      double dp;
      e = fmax(e, bench_lane_err(&o, (size_t)i, &r, m[i].road.period, &dp));
      pe = fmax(pe, dp);
    }
#ifdef _OPENMP
#pragma omp critical
#endif
    {
      err = fmax(err, e);
      perr = fmax(perr, pe);
    }
    free(r.sec);
    free(r.psp);
    hd_solver_free(s);
  }
  double periods = (double)npts * (double)(tr + rec);
  bench_row_header();
  printf("%-4s %9.3f %9.3f %12.3e %12.3e %8.1f %10.2e %10.2e %9.1f %9.1f  %s\n", "W2", best,
         best_cpu, periods / best, (double)st.nrhs_lanes / best, bench_peak_rss_mb(), err, perr,
         t_d / best, t_r / best, "");
  printf("# batched: %s kernel, %ld RHS/lane-period (%.3f slot overhead), %ld diverged; "
         "scalar dop853 1e-10: %.2f s (%.0f RHS/period), rk4 200: %.2f s (%.0f RHS/period), "
         "both timed on %ld of %ld speeds and extrapolated; error vs dop853 1e-12 on every "
         "4th speed (Poincare samples: displacements in m, velocities x T/2pi)\n",
         st.isa, st.nrhs_lanes / (long)periods, (double)st.nrhs_slots / (double)st.nrhs_lanes, ndiv,
         t_d, (double)nr_d / ((double)nsub * (double)(tr + rec)), t_r,
         (double)nr_r / ((double)nsub * (double)(tr + rec)), nsub, npts);
  free(sub);
  hd_batch_free(w);
  free(m);
  return 0;
}
