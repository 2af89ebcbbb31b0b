/*
 * harness.h - the fuzz harnesses of humpdyn, shared by the libFuzzer targets
 * (fuzz_*.c through entry.c, `make fuzz`) and by the replay of fuzz/regressions and
 * fuzz/corpus under ctest (tests/test_fuzz_regressions.c, any compiler).
 *
 * Each harness takes one input of any bytes, returns 0, and calls hd_fuzz_fail() (which
 * prints the broken property and aborts) when the code under test breaks its contract:
 * a value accepted that is not finite or not in its range, HD_OK with a NaN result, a
 * message that is not one line. Crashes, leaks and undefined behaviour are the
 * sanitizers' to report. No harness writes a file other than its own temporary, removed
 * before it returns.
 */
#ifndef HUMPDYN_FUZZ_HARNESS_H
#define HUMPDYN_FUZZ_HARNESS_H

#include <stddef.h>
#include <stdint.h>

/** Once per process: stdin from /dev/null (a `--config /dev/stdin` must not block). */
void hd_fuzz_init(void);

/** INI file text, then after a line "@@set" one --set assignment per line (fuzz_ini). */
int hd_fuzz_ini(const uint8_t *data, size_t size);

/** A command line, one word per line, the first the command (fuzz_args). */
int hd_fuzz_args(const uint8_t *data, size_t size);

/** Bytes decoded into library parameters and a very short run (fuzz_params). */
int hd_fuzz_params(const uint8_t *data, size_t size);

/** Report a broken property and abort (a crash for libFuzzer, a failure for ctest). */
_Noreturn void hd_fuzz_fail(const char *what, const char *detail);

/** Check that an error message is one non-empty line (no newline, NUL-terminated). */
void hd_fuzz_check_message(const char *msg, size_t cap);

#endif
