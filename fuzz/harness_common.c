/*
 * harness_common.c - what the fuzz harnesses share: the failure report, message checks
 * and the one-time set-up.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"

void hd_fuzz_init(void) {
  if (!freopen("/dev/null", "r", stdin))
    hd_fuzz_fail("init", "cannot reopen stdin on /dev/null");
}

/* Under a sanitizer, its report channel: still open when libFuzzer's -close_fd_mask has
 * closed stderr. */
#if defined(__GNUC__)
extern void __sanitizer_report_error_summary(const char *summary) __attribute__((weak));
#endif

_Noreturn void hd_fuzz_fail(const char *what, const char *detail) {
  char line[1024];
  snprintf(line, sizeof line, "hd_fuzz: property broken: %s: %s", what, detail ? detail : "");
  fprintf(stderr, "%s\n", line);
  fflush(stderr);
#if defined(__GNUC__)
  if (__sanitizer_report_error_summary)
    __sanitizer_report_error_summary(line);
#endif
  abort();
}

void hd_fuzz_check_message(const char *msg, size_t cap) {
  size_t n = strnlen(msg, cap);
  if (n == cap)
    hd_fuzz_fail("message", "not NUL-terminated inside its buffer");
  if (n == 0)
    hd_fuzz_fail("message", "empty error message");
  if (memchr(msg, '\n', n))
    hd_fuzz_fail("message has a newline (must be one line)", msg);
}
