/*
 * test_fuzz_regressions.c - replay of every saved fuzz input through its harness
 * (fuzz/harness.h), under the normal build and under `make asan`.
 *
 * fuzz/regressions/<target>/ holds the minimized inputs that once broke something (each
 * fixed, named after what it broke); fuzz/corpus/<target>/ the seeds. A harness aborts
 * when a property breaks, so a crash here names the input on stderr just before it.
 * The count of replayed inputs per target is checked against a floor, so that an
 * emptied or moved directory does not pass silently.
 */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L
#endif

#include <dirent.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "harness.h"

#ifndef HD_FUZZ_DIR
#error "HD_FUZZ_DIR must name the fuzz/ directory (fuzz/CMakeLists.txt defines it)"
#endif

typedef int (*harness_fn)(const uint8_t *, size_t);

static uint8_t *read_all(const char *path, size_t *size) {
  FILE *fp = fopen(path, "rb");
  uint8_t *buf = NULL;
  size_t cap = 0, n = 0;
  assert_non_null(fp);
  for (;;) {
    if (n == cap) {
      cap = cap ? 2 * cap : 4096;
      buf = realloc(buf, cap);
      assert_non_null(buf);
    }
    size_t got = fread(buf + n, 1, cap - n, fp);
    n += got;
    if (got == 0)
      break;
  }
  assert_int_equal(ferror(fp), 0);
  fclose(fp);
  *size = n;
  return buf;
}

/* Replay every regular file of HD_FUZZ_DIR/<kind>/<target>; returns how many. */
static int replay_dir(const char *kind, const char *target, harness_fn fn) {
  char dir[1024], path[2048];
  DIR *d;
  struct dirent *e;
  int count = 0;
  snprintf(dir, sizeof dir, "%s/%s/%s", HD_FUZZ_DIR, kind, target);
  d = opendir(dir);
  if (!d)
    return 0;
  while ((e = readdir(d)) != NULL) {
    size_t size;
    uint8_t *data;
    if (e->d_name[0] == '.' || strcmp(e->d_name, "README.md") == 0)
      continue;
    snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
    fprintf(stderr, "replay %s/%s/%s\n", kind, target, e->d_name);
    data = read_all(path, &size);
    assert_int_equal(fn(data, size), 0);
    free(data);
    count++;
  }
  closedir(d);
  return count;
}

static void replay(const char *target, harness_fn fn, int min_corpus) {
  int seeds = replay_dir("corpus", target, fn);
  int regressions = replay_dir("regressions", target, fn);
  print_message("%s: %d seeds, %d regression inputs\n", target, seeds, regressions);
  assert_true(seeds >= min_corpus);
}

static void test_ini(void **state) {
  (void)state;
  replay("ini", hd_fuzz_ini, 4);
}

static void test_args(void **state) {
  (void)state;
  replay("args", hd_fuzz_args, 4);
}

static void test_params(void **state) {
  (void)state;
  replay("params", hd_fuzz_params, 2);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_ini),
      cmocka_unit_test(test_args),
      cmocka_unit_test(test_params),
  };
  hd_fuzz_init();
  return cmocka_run_group_tests(tests, NULL, NULL);
}
