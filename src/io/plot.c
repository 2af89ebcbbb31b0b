/*
 * plot.c - figures with PLplot: one x-y panel, drawn with the cairo devices.
 *
 * The device follows the file's extension: .png pngcairo, .svg svgcairo, .pdf pdfcairo.
 * PLplot writes a temporary `<path>.tmp.<pid>` that is renamed on success, like every
 * output of humpdyn. The device is looked up in PLplot's list first: PLplot would ask
 * interactively for an unknown one. The series kept for a figure is bounded
 * (hd_series): it thins itself by 2 whenever it is full.
 */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L
#endif

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <plplot/plplot.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include "humpdyn/io.h"
#include "humpdyn/status.h"

/* ---- bounded series --------------------------------------------------------------- */

int hd_series_init(hd_series *s, size_t cap) {
  memset(s, 0, sizeof *s);
  if (cap < 2)
    cap = 2;
  cap += cap % 2; /* even: thinning keeps the spacing regular */
  s->x = malloc(cap * sizeof *s->x);
  s->y = malloc(cap * sizeof *s->y);
  if (!s->x || !s->y) {
    hd_series_free(s);
    return HD_ENOMEM;
  }
  s->cap = cap;
  s->stride = 1;
  return HD_OK;
}

static void thin(hd_series *s) {
  size_t j = 0;
  for (size_t i = 0; i < s->n; i += 2, j++) {
    s->x[j] = s->x[i];
    s->y[j] = s->y[i];
  }
  s->n = j;
  s->stride *= 2;
}

void hd_series_push(hd_series *s, double x, double y) {
  if (!s->x)
    return;
  if (s->n > 0 && ++s->skip < s->stride)
    return;
  s->skip = 0;
  if (s->n == s->cap)
    thin(s);
  s->x[s->n] = x;
  s->y[s->n] = y;
  s->n++;
}

void hd_series_free(hd_series *s) {
  free(s->x);
  free(s->y);
  memset(s, 0, sizeof *s);
}

/* ---- devices ---------------------------------------------------------------------- */

static const char *device_for(const char *path) {
  static const char *const ext[] = {".png", ".svg", ".pdf"};
  static const char *const dev[] = {"pngcairo", "svgcairo", "pdfcairo"};
  size_t n = strlen(path);
  for (size_t i = 0; i < 3; i++)
    if (n > 4 && strcasecmp(path + n - 4, ext[i]) == 0)
      return dev[i];
  return NULL;
}

int hd_plot_format_ok(const char *path) { return path && device_for(path) != NULL; }

static int device_available(const char *name) {
  const char *menus[128], *devs[128];
  const char **pm = menus, **pd = devs;
  int n = 128; /* in: room in the arrays; out: number of devices */
  plgDevs(&pm, &pd, &n);
  for (int i = 0; i < n; i++)
    if (strcmp(devs[i], name) == 0)
      return 1;
  return 0;
}

/* ---- drawing ---------------------------------------------------------------------- */

static void range_of(const double *v, size_t n, double *lo, double *hi) {
  double a = v[0], b = v[0], pad;
  for (size_t i = 1; i < n; i++) {
    if (v[i] < a)
      a = v[i];
    if (v[i] > b)
      b = v[i];
  }
  pad = b > a ? 0.05 * (b - a) : (a != 0 ? 0.1 * fabs(a) : 1.0);
  *lo = a - pad;
  *hi = b + pad;
}

static void draw(const hd_figure *fig, const char *dev, const char *file) {
  const hd_series *s = fig->series;
  double x0, x1, y0, y1;
  PLINT n = (PLINT)s->n;
  range_of(s->x, s->n, &x0, &x1);
  range_of(s->y, s->n, &y0, &y1);
  plsdev(dev);
  plsfnam(file);
  plscolbg(255, 255, 255);
  plspage(0, 0, 1000, 750, 0, 0);
  plinit();
  plscol0(1, 0, 0, 0);
  plscol0(2, 20, 60, 180);
  plcol0(1);
  plenv(x0, x1, y0, y1, 0, 0);
  pllab(fig->xlabel, fig->ylabel, fig->title);
  plcol0(2);
  if (fig->style == HD_PLOT_POINTS) {
    plssym(0.0, 0.6);
    plpoin(n, s->x, s->y, 17);
  } else {
    plline(n, s->x, s->y);
  }
  plend();
}

static int can_create(const char *path) {
  FILE *fp = fopen(path, "w");
  if (!fp)
    return 0;
  fclose(fp);
  return 1;
}

static int file_nonempty(const char *path) {
  struct stat st;
  return stat(path, &st) == 0 && st.st_size > 0;
}

/* Device for @p path and a created temporary beside it (*tmp owned by the caller). */
static int prepare(const char *path, const char **dev, char **tmp, char *err, size_t errlen) {
  size_t len = strlen(path) + 32;
  *tmp = NULL;
  *dev = device_for(path);
  if (!*dev) {
    if (err)
      snprintf(err, errlen, "--plot %s: unknown format (use .png, .svg or .pdf)", path);
    return HD_EINVAL;
  }
  if (!device_available(*dev)) {
    if (err)
      snprintf(err, errlen, "--plot %s: PLplot device %s is not installed", path, *dev);
    return HD_EIO;
  }
  *tmp = malloc(len);
  if (!*tmp)
    return HD_ENOMEM;
  snprintf(*tmp, len, "%s.tmp.%ld", path, (long)getpid());
  if (!can_create(*tmp)) { /* PLplot would exit() on a file it cannot open */
    int e = errno;
    free(*tmp);
    *tmp = NULL;
    if (err)
      snprintf(err, errlen, "--plot %s: cannot create: %s", path, strerror(e));
    return HD_EIO;
  }
  return HD_OK;
}

int hd_plot_check(const char *path, char *err, size_t errlen) {
  const char *dev;
  char *tmp;
  int rc = prepare(path, &dev, &tmp, err, errlen);
  if (tmp)
    unlink(tmp);
  free(tmp);
  return rc;
}

int hd_plot_write(const hd_figure *fig, const char *path, char *err, size_t errlen) {
  const char *dev;
  char *tmp;
  int rc;
  if (!fig->series || fig->series->n == 0 || fig->series->n > (size_t)INT_MAX) {
    if (err)
      snprintf(err, errlen, "--plot %s: nothing to draw", path);
    return HD_EINVAL;
  }
  rc = prepare(path, &dev, &tmp, err, errlen);
  if (rc != HD_OK)
    return rc;
  draw(fig, dev, tmp);
  if (!file_nonempty(tmp) || rename(tmp, path) != 0) {
    int e = errno;
    unlink(tmp);
    free(tmp);
    if (err)
      snprintf(err, errlen, "--plot %s: cannot write the figure: %s", path, strerror(e));
    return HD_EIO;
  }
  free(tmp);
  return HD_OK;
}
