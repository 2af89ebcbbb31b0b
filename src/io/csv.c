/*
 * csv.c - CSV rows: a header of column names, then numbers printed as "%.17g" does
 * (hd_format_g17, g17.c), which round-trips every double exactly. Non-finite values are
 * refused (the CSV never holds NaN or inf: a diverged run stops before, docs/physics.md §8).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "humpdyn/io.h"
#include "humpdyn/status.h"

int hd_csv_header(FILE *fp, const char *const *cols, size_t n) {
  for (size_t i = 0; i < n; i++)
    if (fprintf(fp, "%s%s", i ? "," : "", cols[i]) < 0)
      return HD_EIO;
  return fputc('\n', fp) == EOF ? HD_EIO : HD_OK;
}

int hd_csv_row(FILE *fp, const double *v, size_t n) {
  for (size_t i = 0; i < n; i++)
    if (!isfinite(v[i]))
      return HD_EINVAL;
  char buf[HD_G17_BUF + 1];
  for (size_t i = 0; i < n; i++) {
    size_t len = 0;
    if (i)
      buf[len++] = ',';
    len += hd_format_g17(buf + len, v[i]);
    if (fwrite(buf, 1, len, fp) != len)
      return HD_EIO;
  }
  return fputc('\n', fp) == EOF ? HD_EIO : HD_OK;
}

int hd_csv_kv_double(FILE *fp, const char *key, double v) {
  if (!isfinite(v))
    return HD_EINVAL;
  return fprintf(fp, "%s,%.17g\n", key, v) < 0 ? HD_EIO : HD_OK;
}

static int put_quoted(FILE *fp, const char *v) {
  if (fputc('"', fp) == EOF)
    return HD_EIO;
  for (const char *p = v; *p; p++) {
    if (*p == '"' && fputc('"', fp) == EOF)
      return HD_EIO;
    if (fputc(*p, fp) == EOF)
      return HD_EIO;
  }
  return fputc('"', fp) == EOF ? HD_EIO : HD_OK;
}

int hd_csv_kv_text(FILE *fp, const char *key, const char *v) {
  if (fprintf(fp, "%s,", key) < 0)
    return HD_EIO;
  if (strpbrk(v, ",\"\n\r")) {
    if (put_quoted(fp, v) != HD_OK)
      return HD_EIO;
  } else if (fputs(v, fp) == EOF) {
    return HD_EIO;
  }
  return fputc('\n', fp) == EOF ? HD_EIO : HD_OK;
}
