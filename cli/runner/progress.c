/*
 * progress.c - the stderr progress bar: "[#####.....] 123/600 periods  20%  61.5/s  ETA 0:07"
 * (done, total, percent, rate). The ETA is the elapsed time scaled by the work left over the
 * work done.
 */
#include "progress.h"

#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#define PROGRESS_DELAY_S 1.0    /* show nothing for work shorter than this */
#define PROGRESS_INTERVAL_S 0.1 /* at most 10 redraws a second */
#define PROGRESS_WIDTH 30       /* characters of the bar */

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void cli_progress_start(cli_progress *p, int quiet, double total, const char *unit) {
  memset(p, 0, sizeof *p);
  p->enabled = !quiet && isatty(fileno(stderr)) && total > 0;
  p->start = p->last = now_s();
  p->total = total;
  p->unit = unit;
}

static void draw(const cli_progress *p, double done, double elapsed) {
  char bar[PROGRESS_WIDTH + 1];
  double frac = done / p->total;
  long eta = done > 0 ? (long)(elapsed * (p->total - done) / done + 0.5) : 0;
  int fill;
  if (frac < 0)
    frac = 0;
  if (frac > 1)
    frac = 1;
  fill = (int)(frac * PROGRESS_WIDTH);
  for (int i = 0; i < PROGRESS_WIDTH; i++)
    bar[i] = i < fill ? '#' : '.';
  bar[PROGRESS_WIDTH] = '\0';
  fprintf(stderr, "\r[%s] %.0f/%.0f %s %3d%%  %.3g/s  ETA %ld:%02ld ", bar, done, p->total, p->unit,
          (int)(100 * frac), elapsed > 0 ? done / elapsed : 0.0, eta / 60, eta % 60);
  fflush(stderr);
}

void cli_progress_update(cli_progress *p, double done) {
  double t;
  if (!p->enabled)
    return;
  t = now_s();
  if (t - p->start < PROGRESS_DELAY_S || t - p->last < PROGRESS_INTERVAL_S)
    return;
  p->last = t;
  p->shown = 1;
  draw(p, done, t - p->start);
}

void cli_progress_finish(cli_progress *p) {
  if (p->shown) {
    fprintf(stderr, "\r%*s\r", PROGRESS_WIDTH + 60, "");
    fflush(stderr);
  }
  p->shown = 0;
}
