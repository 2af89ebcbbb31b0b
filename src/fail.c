/* fail.c - the single error-message funnel of the library (no I/O: formats only). */
#include <stdio.h>

#include "internal.h"

int hd_fail(char *err, size_t errlen, int status, const char *fmt, ...) {
  if (err && errlen > 0) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
  }
  return status;
}
