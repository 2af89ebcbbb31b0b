/*
 * w3_map.c - benchmark W3: a parameter map, 200 speeds (40-70 km/h) x 200 hump widths
 * (300-800 mm, gap 500 mm: duty cycle 0.375-0.615), 500 transient + 100 recorded periods,
 * Poincare samples, PSP and lambda_1 (variational equations, batched) at every point. The
 * batched engine at its defaults with lyapunov = 1, called on blocks of 2000 points (10
 * widths: groups of one duty cycle and step count each); one timed run.
 *
 * Same run: the scalar engine's lambda_1 (hd_lyapunov_model of the chaos module: base
 * transient, then the variational system, dop853 at the default rtol 1e-10; and with rk4
 * at 200 steps per period) on 40 points spread over the map, extrapolated to 40000 (said in
 * the notes); the error of the Poincare samples against dop853 at rtol 1e-12 and of
 * lambda_1 against hd_lyapunov_model at rtol 1e-12 on the same 40 points.
 */
#include "bench_util.h"
#include "humpdyn/chaos.h"

#define NV 200
#define NW 200
#define NBLK 2000

static void map_model(hd_model *m, long i) {
  long iv = i % NV, iw = i / NV;
  bench_model(m, 40.0 + 30.0 * (double)iv / (NV - 1), 0.005, 0.3 + 0.5 * (double)iw / (NW - 1));
}

int main(void) {
  const long npts = (long)NV * NW, tr = 500, rec = 100;
  bench_header("W3 map: 200 speeds x 200 widths, 500 + 100 periods, lambda_1 everywhere");
  hd_model *m = malloc((size_t)npts * sizeof *m);
  for (long i = 0; i < npts; ++i)
    map_model(&m[i], i);
  hd_run_spec sp;
  hd_run_spec_default(&sp);
  sp.transient = tr;
  sp.record = rec;
  sp.samples_per_period = 0;
  sp.psp = 1;
  hd_batch_config bc;
  hd_batch_config_default(&bc);
  bc.lyapunov = 1;
  hd_batch_workspace *w = hd_batch_alloc(NBLK, rec);
  hd_batch_out o;
  hd_batch_stats st;
  double *lyap = malloc((size_t)npts * sizeof *lyap);
  /* the 40 check points: a 5 x 8 lattice over the map */
  enum {
    NCHK = 40
  };
  long chk[NCHK];
  double chk_sec[NCHK][4], chk_psp[NCHK];
  for (int q = 0; q < NCHK; ++q)
    chk[q] = (long)((q % 5) * 49 + 3) + NV * (long)((q / 5) * 28 + 1);
  double best = INFINITY, best_cpu = 0.0;
  long nrhs = 0, ngroups = 0, ndiv = 0;
  for (int rep = 0; rep < 1; ++rep) { /* one run: it takes a while */
    double c0 = bench_cpu(), t0 = bench_wall();
    long nr = 0, ng = 0, nd = 0;
    for (long b0 = 0; b0 < npts; b0 += NBLK) {
      size_t nb = (size_t)(npts - b0 < NBLK ? npts - b0 : NBLK);
      if (hd_batch_run(w, &bc, nb, m + b0, NULL, &sp, &o, &st) != HD_OK)
        return 1;
      nr += st.nrhs_lanes;
      ng += st.groups;
      for (size_t i = 0; i < nb; ++i) {
        lyap[b0 + (long)i] = o.lyapunov[i];
        nd += o.status[i] != HD_OK;
      }
      for (int q = 0; q < NCHK; ++q)
        if (chk[q] >= b0 && chk[q] < b0 + (long)nb) {
          size_t i = (size_t)(chk[q] - b0);
          memcpy(chk_sec[q], o.sections + (i * (size_t)rec + (size_t)(rec - 1)) * 4,
                 sizeof chk_sec[q]);
          chk_psp[q] = o.psp[i * (size_t)rec + (size_t)(rec - 1)];
        }
    }
    double dt = bench_wall() - t0, dc = bench_cpu() - c0;
    if (dt < best)
      best = dt, best_cpu = dc;
    nrhs = nr, ngroups = ng, ndiv = nd;
  }
  long nlneg = 0;
  double lmin = INFINITY, lmax = -INFINITY;
  for (long i = 0; i < npts; ++i)
    if (isfinite(lyap[i])) {
      lmin = fmin(lmin, lyap[i]);
      lmax = fmax(lmax, lyap[i]);
      nlneg += lyap[i] < 0.0;
    }

  /* scalar lambda_1 on the check points: dop853 1e-10, rk4 200, and the 1e-12 reference */
  double t_sc[2] = {0, 0}, err_l = 0.0, err_x = 0.0, err_p = 0.0;
  hd_solver_config cfgs[3] = {bench_dop853(1e-10), bench_rk4(200), bench_dop853(1e-12)};
  for (int c = 0; c < 3; ++c) {
    double t0 = bench_wall(), el = 0.0;
#ifdef _OPENMP
#pragma omp parallel reduction(max : el)
#endif
    {
      hd_lyap_workspace *lw = hd_lyap_alloc(&cfgs[c], 4, 1, NULL, 0);
#ifdef _OPENMP
#pragma omp for schedule(dynamic, 1)
#endif
      for (int q = 0; q < NCHK; ++q) {
        hd_lyap_opts lo;
        hd_lyap_opts_default(&lo);
        lo.n_record = rec;
        hd_lyap_result r;
        double x0[4];
        hd_model_initial_state(&m[chk[q]], x0);
        hd_lyapunov_model(lw, &m[chk[q]], x0, tr, 0.0, &lo, &r);
        if (c == 2)
          el = fmax(el, fabs(lyap[chk[q]] - r.lambda[0]) / fabs(r.lambda[0]));
      }
      hd_lyap_free(lw);
    }
    if (c < 2)
      t_sc[c] = (bench_wall() - t0) * (double)npts / NCHK;
    if (c == 2)
      err_l = el;
  }
  {
    hd_solver *s = hd_solver_alloc(&cfgs[2], 4, NULL, 0);
    bench_scal r;
    r.sec = malloc((size_t)rec * 4 * sizeof(double));
    r.psp = malloc((size_t)rec * sizeof(double));
    for (int q = 0; q < NCHK; ++q) {
      bench_scalar(&m[chk[q]], s, &sp, &r);
      double vs = m[chk[q]].road.period / (2.0 * BENCH_PI);
      const double *a = r.sec + 4 * (rec - 1), *b = chk_sec[q];
      err_x = fmax(err_x, fmax(fabs(a[0] - b[0]), fabs(a[2] - b[2])));
      err_x = fmax(err_x, vs * fmax(fabs(a[1] - b[1]), fabs(a[3] - b[3])));
      err_p = fmax(err_p, fabs(r.psp[rec - 1] - chk_psp[q]));
    }
    free(r.sec);
    free(r.psp);
    hd_solver_free(s);
  }
  double periods = (double)npts * (double)(tr + rec);
  bench_row_header();
  char note[200];
  snprintf(note, sizeof note, "lambda_1 rel. err %.1e", err_l);
  printf("%-4s %9.3f %9.3f %12.3e %12.3e %8.1f %10.2e %10.2e %9.1f %9.1f  %s\n", "W3", best,
         best_cpu, periods / best, (double)nrhs / best, bench_peak_rss_mb(), err_x, err_p,
         t_sc[0] / best, t_sc[1] / best, note);
  printf("# batched: %s kernel, %ld groups (duty cycles), %.1f RHS/lane-period incl. the "
         "tangent's share, %ld diverged; lambda_1 in [%.3f, %.3f] 1/s, %ld of %ld points "
         "negative; scalar lambda_1 (hd_lyapunov_model) dop853 1e-10: %.1f s, rk4 200: %.1f s, "
         "both timed on %d of %ld points and extrapolated; errors on those %d points (last "
         "Poincare sample and PSP vs dop853 1e-12; lambda_1 vs hd_lyapunov_model at 1e-12)\n",
         st.isa, ngroups, (double)nrhs / periods, ndiv, lmin, lmax, nlneg, npts, t_sc[0], t_sc[1],
         NCHK, npts, NCHK);
  free(lyap);
  hd_batch_free(w);
  free(m);
  return 0;
}
