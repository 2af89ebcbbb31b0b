/* bench_util.h - helpers shared by the benchmarks in bench/ (header only: CMake builds
 * every bench/<name>.c as its own program).
 *
 * Timing: CLOCK_MONOTONIC wall time and getrusage CPU time (user + system) of the
 * process; peak RSS from getrusage (ru_maxrss, KiB on Linux). The machine may be shared:
 * every row gives wall and CPU seconds so a loaded run can be recognised.
 */
#ifndef HUMPDYN_BENCH_UTIL_H
#define HUMPDYN_BENCH_UTIL_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "humpdyn/batch.h"
#include "humpdyn/humpdyn.h"

#define BENCH_PI 3.14159265358979323846

static inline double bench_wall(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static inline double bench_cpu(void) {
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  return (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
         (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
}

static inline double bench_peak_rss_mb(void) {
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  return (double)ru.ru_maxrss / 1024.0;
}

static inline int bench_threads(void) {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

/* CPU model name from /proc/cpuinfo (or "unknown"), and the 1-minute load average. */
static inline void bench_cpu_model(char *buf, size_t len) {
  snprintf(buf, len, "unknown");
  FILE *f = fopen("/proc/cpuinfo", "r");
  if (!f)
    return;
  char line[512];
  while (fgets(line, sizeof line, f)) {
    if (strncmp(line, "model name", 10) == 0) {
      char *p = strchr(line, ':');
      if (p) {
        p += 2;
        p[strcspn(p, "\n")] = 0;
        snprintf(buf, len, "%s", p);
      }
      break;
    }
  }
  fclose(f);
}

static inline double bench_loadavg(void) {
  double l = -1.0;
  FILE *f = fopen("/proc/loadavg", "r");
  if (f) {
    if (fscanf(f, "%lf", &l) != 1)
      l = -1.0;
    fclose(f);
  }
  return l;
}

static inline void bench_header(const char *name) {
  char cpu[256];
  bench_cpu_model(cpu, sizeof cpu);
  printf("# %s | CPU: %s | %d threads | load avg %.2f | kernel variant %s\n", name, cpu,
         bench_threads(), bench_loadavg(),
         hd_batch_isa_supported(HD_BATCH_ISA_AVX512) ? "avx512"
         : hd_batch_isa_supported(HD_BATCH_ISA_AVX2) ? "avx2"
                                                     : "generic");
}

/* The paper's model at speed kmh (km/h), height H (m), width S (m), gap S0 = 0.5 m. */
static inline void bench_model(hd_model *m, double kmh, double H, double S) {
  hd_vehicle_params vp;
  hd_road_params rp;
  hd_vehicle_params_default(&vp);
  hd_road_params_default(&rp);
  rp.speed = kmh / 3.6;
  rp.height = H;
  rp.width = S;
  if (hd_model_init(m, &vp, &rp, NULL, 0) != HD_OK) {
    fprintf(stderr, "bench: bad model at %g km/h\n", kmh);
    exit(1);
  }
}

/* ---- scalar runs ------------------------------------------------------------------------ */

typedef struct bench_scal {
  double *sec; /* record x 4 */
  double *psp; /* record */
  long nsec;
  hd_run_result res;
} bench_scal;

static int bench_on_sec(void *ctx, long k, double t, const double x[4]) {
  bench_scal *c = ctx;
  (void)t;
  memcpy(c->sec + 4 * k, x, 4 * sizeof *x);
  c->nsec = k + 1;
  return 0;
}

static int bench_on_psp(void *ctx, long k, double t0, double xmin, double xmax) {
  bench_scal *c = ctx;
  (void)t0;
  c->psp[k] = xmax - xmin;
  return 0;
}

/* One scalar run with Poincare samples (and PSP if spec->psp) into @p out (caller arrays). */
static inline int bench_scalar(const hd_model *m, hd_solver *s, const hd_run_spec *sp,
                               bench_scal *out) {
  hd_sinks sk;
  memset(&sk, 0, sizeof sk);
  sk.ctx = out;
  sk.section = bench_on_sec;
  if (sp->psp)
    sk.psp = bench_on_psp;
  double x0[4];
  hd_model_initial_state(m, x0);
  out->nsec = 0;
  return hd_trajectory_run(m, s, x0, sp, &sk, &out->res);
}

/* Solver configurations: dop853 at rtol (atol = rtol / 100), or rk4 with N steps. */
static inline hd_solver_config bench_dop853(double rtol) {
  hd_solver_config c;
  hd_solver_config_default(&c);
  c.rtol = rtol;
  c.atol = rtol * 1e-2;
  return c;
}

static inline hd_solver_config bench_rk4(int steps) {
  hd_solver_config c;
  hd_solver_config_default(&c);
  c.method = hd_step_rk4;
  c.steps_per_period = steps;
  return c;
}

/* Largest difference of batched lane i from a scalar run: displacements (m) and
 * velocities times T / (2 pi) (m) over all Poincare samples; PSP difference into *dpsp. */
static inline double bench_lane_err(const hd_batch_out *o, size_t i, const bench_scal *r, double T,
                                    double *dpsp) {
  double e = 0.0, ep = 0.0, vs = T / (2.0 * BENCH_PI);
  long n = o->nsec[i] < r->nsec ? o->nsec[i] : r->nsec;
  if (o->nsec[i] != r->nsec)
    e = INFINITY;
  for (long k = 0; k < n; ++k) {
    const double *b = o->sections + (i * (size_t)o->record + (size_t)k) * 4, *a = r->sec + 4 * k;
    e = fmax(e, fmax(fabs(b[0] - a[0]), fabs(b[2] - a[2])));
    e = fmax(e, vs * fmax(fabs(b[1] - a[1]), fabs(b[3] - a[3])));
    if (r->psp)
      ep = fmax(ep, fabs(o->psp[i * (size_t)o->record + (size_t)k] - r->psp[k]));
  }
  if (dpsp)
    *dpsp = ep;
  return e;
}

/* Wall time of the scalar engine over the points idx[0..n) (OpenMP over points, as the
 * sweep engine runs them), one solver per thread. Returns seconds; *nrhs the RHS count. */
static inline double bench_scalar_time(const hd_model *m, const long *idx, long n,
                                       const hd_solver_config *cfg, const hd_run_spec *sp,
                                       long *nrhs) {
  long total = 0;
  double t0 = bench_wall();
#ifdef _OPENMP
#pragma omp parallel reduction(+ : total)
#endif
  {
    hd_solver *s = hd_solver_alloc(cfg, 4, NULL, 0);
    bench_scal r;
    r.sec = malloc((size_t)sp->record * 4 * sizeof(double));
    r.psp = malloc((size_t)sp->record * sizeof(double));
#ifdef _OPENMP
#pragma omp for schedule(dynamic, 1)
#endif
    for (long j = 0; j < n; ++j) {
      bench_scalar(&m[idx[j]], s, sp, &r);
      total += r.res.stats.nrhs;
    }
    free(r.sec);
    free(r.psp);
    hd_solver_free(s);
  }
  if (nrhs)
    *nrhs = total;
  return bench_wall() - t0;
}

static inline void bench_row_header(void) {
  printf("%-4s %9s %9s %12s %12s %8s %10s %10s %9s %9s  %s\n", "work", "wall_s", "cpu_s",
         "periods/s", "rhs/s", "rss_MB", "max_err_m", "psp_err_m", "x_dop853", "x_rk4", "notes");
}

#endif
