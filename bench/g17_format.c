/*
 * g17_format.c - the CSV number formatter: hd_format_g17 against snprintf("%.17g"), the
 * baseline, on the same values in the same run (what the sweep commands write: Poincare
 * states of a bifurcation diagram, 1e-4 .. 1 in magnitude, and a spread of magnitudes
 * 1e-13 .. 1e18 that includes values of the snprintf fallback). Prints ns per number and
 * the ratio; checks that both wrote the same bytes.
 */
#include <stdint.h>

#include "bench_util.h"
#include "humpdyn/io.h"

#define N 2000000

static uint64_t g_s = 0x2545f4914f6cdd1dULL;
static double urand(void) {
  g_s ^= g_s >> 12;
  g_s ^= g_s << 25;
  g_s ^= g_s >> 27;
  return (double)((g_s * 2685821657736338717ULL) >> 11) / 9007199254740992.0;
}

/* ns per number of each formatter over v[0..n), and whether they agree */
static void run(const char *name, const double *v, long n) {
  static char a[HD_G17_BUF], b[64];
  volatile size_t sink = 0;
  double t0 = bench_wall();
  for (long i = 0; i < n; i++)
    sink += (size_t)snprintf(b, sizeof b, "%.17g", v[i]);
  double t1 = bench_wall();
  for (long i = 0; i < n; i++)
    sink += hd_format_g17(a, v[i]);
  double t2 = bench_wall();
  long diff = 0;
  for (long i = 0; i < n; i += 97) {
    snprintf(b, sizeof b, "%.17g", v[i]);
    hd_format_g17(a, v[i]);
    diff += strcmp(a, b) != 0;
  }
  double ns_s = 1e9 * (t1 - t0) / (double)n, ns_g = 1e9 * (t2 - t1) / (double)n;
  printf("| %s | %ld | %.0f | %.0f | %.1f | %s |\n", name, n, ns_s, ns_g, ns_s / ns_g,
         diff ? "DIFFER" : "same bytes");
  (void)sink;
}

int main(void) {
  double *v = malloc(N * sizeof *v);
  if (!v)
    return 1;
  char cpu[256];
  bench_cpu_model(cpu, sizeof cpu);
  printf("CSV number formatting, %s, one thread\n\n", cpu);
  printf("| values | numbers | snprintf %%.17g ns | hd_format_g17 ns | x | check |\n");
  printf("| --- | --- | --- | --- | --- | --- |\n");
  for (long i = 0; i < N; i++) /* states of a Poincare section: mm and m/s */
    v[i] = (urand() - 0.5) * pow(10.0, -4.0 + 4.0 * urand());
  run("Poincare states, 1e-4 .. 1", v, N);
  for (long i = 0; i < N; i++)
    v[i] = (1.0 + 9.0 * urand()) * pow(10.0, floor(-13.0 + 31.0 * urand()));
  run("magnitudes 1e-13 .. 1e18", v, N);
  free(v);
  return 0;
}
