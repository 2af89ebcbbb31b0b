/*
 * csv.c - the one CSV writer (hd_csv_writer, io.h): a row built field by field, numbers as
 * "%.17g" prints them (hd_format_g17, g17.c, which round-trips every double exactly),
 * parameter values as their shortest exact text, texts quoted where they need it, an
 * empty field for a non-finite number, each field also into a JSON table when one is
 * given. The row functions below it (hd_csv_header, hd_csv_row, hd_csv_kv_*) write
 * through it; hd_csv_row and hd_csv_kv_double refuse non-finite values before writing
 * (a trajectory's CSV never holds NaN or inf: a diverged run stops before,
 * docs/physics.md §8).
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "humpdyn/io.h"
#include "humpdyn/status.h"

void hd_csv_begin(hd_csv_writer *c, FILE *fp, hd_summary_table *tab) {
  c->fp = fp;
  c->tab = tab;
  c->n = 0;
  c->bad = 0;
  c->len = 0;
}

/* The row so far to the file. */
static void flush(hd_csv_writer *c) {
  if (c->len && fwrite(c->buf, 1, c->len, c->fp) != c->len)
    c->bad = 1;
  c->len = 0;
}

static void put(hd_csv_writer *c, const char *p, size_t n) {
  if (c->len + n > sizeof c->buf) {
    flush(c);
    if (n > sizeof c->buf) {
      if (fwrite(p, 1, n, c->fp) != n)
        c->bad = 1;
      return;
    }
  }
  memcpy(c->buf + c->len, p, n);
  c->len += n;
}

static void put1(hd_csv_writer *c, char ch) {
  if (c->len == sizeof c->buf)
    flush(c);
  c->buf[c->len++] = ch;
}

static void sep(hd_csv_writer *c) {
  if (c->n++)
    put1(c, ',');
}

void hd_csv_num(hd_csv_writer *c, double v) {
  char buf[HD_G17_BUF];
  if (c->tab)
    hd_summary_table_num(c->tab, v);
  sep(c);
  if (isfinite(v))
    put(c, buf, hd_format_g17(buf, v));
}

size_t hd_format_shortest(char *buf, size_t len, double v) {
  for (int prec = 15; prec <= 17; prec++) {
    snprintf(buf, len, "%.*g", prec, v);
    if (strtod(buf, NULL) == v)
      break;
  }
  return strlen(buf);
}

void hd_csv_value(hd_csv_writer *c, double v) {
  /* the same value on every row of a point (a bifurcation point has --record rows): its
   * shortest text (snprintf and strtod) once per point */
  static _Thread_local double last = NAN;
  static _Thread_local char buf[40];
  static _Thread_local size_t blen;
  if (c->tab)
    hd_summary_table_num(c->tab, v);
  sep(c);
  if (!isfinite(v))
    return;
  if (memcmp(&v, &last, sizeof v) != 0) {
    blen = hd_format_shortest(buf, sizeof buf, v);
    last = v;
  }
  put(c, buf, blen);
}

void hd_csv_long(hd_csv_writer *c, long v) {
  char buf[24], *p = buf + sizeof buf;
  unsigned long u = v < 0 ? 0UL - (unsigned long)v : (unsigned long)v;
  if (c->tab)
    hd_summary_table_long(c->tab, v);
  sep(c);
  do {
    *--p = (char)('0' + u % 10);
    u /= 10;
  } while (u);
  if (v < 0)
    *--p = '-';
  put(c, p, (size_t)(buf + sizeof buf - p));
}

void hd_csv_text(hd_csv_writer *c, const char *s) {
  if (c->tab)
    hd_summary_table_text(c->tab, s);
  sep(c);
  if (!strpbrk(s, ",\"\n\r")) {
    put(c, s, strlen(s));
    return;
  }
  put1(c, '"');
  for (const char *p = s; *p; p++) {
    if (*p == '"')
      put1(c, '"');
    put1(c, *p);
  }
  put1(c, '"');
}

void hd_csv_bool(hd_csv_writer *c, int v) {
  hd_summary_table *t = c->tab;
  if (t)
    hd_summary_table_bool(t, v);
  c->tab = NULL; /* the text below goes to the CSV only */
  hd_csv_text(c, v ? "true" : "false");
  c->tab = t;
}

int hd_csv_end(hd_csv_writer *c) {
  put1(c, '\n');
  flush(c);
  c->n = 0;
  if (c->tab && hd_summary_table_end_row(c->tab) != HD_OK) {
    errno = ENOMEM;
    return -1;
  }
  return c->bad ? -1 : 0;
}

/* ---- whole rows, through the writer ------------------------------------------------- */

int hd_csv_header(FILE *fp, const char *const *cols, size_t n) {
  hd_csv_writer c;
  hd_csv_begin(&c, fp, NULL);
  for (size_t i = 0; i < n; i++)
    hd_csv_text(&c, cols[i]);
  return hd_csv_end(&c) ? HD_EIO : HD_OK;
}

int hd_csv_row(FILE *fp, const double *v, size_t n) {
  for (size_t i = 0; i < n; i++)
    if (!isfinite(v[i]))
      return HD_EINVAL;
  hd_csv_writer c;
  hd_csv_begin(&c, fp, NULL);
  for (size_t i = 0; i < n; i++)
    hd_csv_num(&c, v[i]);
  return hd_csv_end(&c) ? HD_EIO : HD_OK;
}

int hd_csv_kv_double(FILE *fp, const char *key, double v) {
  if (!isfinite(v))
    return HD_EINVAL;
  hd_csv_writer c;
  hd_csv_begin(&c, fp, NULL);
  hd_csv_text(&c, key);
  hd_csv_num(&c, v);
  return hd_csv_end(&c) ? HD_EIO : HD_OK;
}

int hd_csv_kv_text(FILE *fp, const char *key, const char *v) {
  hd_csv_writer c;
  hd_csv_begin(&c, fp, NULL);
  hd_csv_text(&c, key);
  hd_csv_text(&c, v);
  return hd_csv_end(&c) ? HD_EIO : HD_OK;
}
