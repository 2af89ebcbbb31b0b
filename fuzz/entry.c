/*
 * entry.c - the libFuzzer entry points of one fuzz target: compiled once per target
 * with -DHD_FUZZ_HARNESS=hd_fuzz_<target> (fuzz/CMakeLists.txt).
 */
#include <stddef.h>
#include <stdint.h>

#include "harness.h"

#ifndef HD_FUZZ_HARNESS
#error "define HD_FUZZ_HARNESS to the harness function, e.g. hd_fuzz_ini"
#endif

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerInitialize(int *argc, char ***argv) {
  (void)argc;
  (void)argv;
  hd_fuzz_init();
  return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  return HD_FUZZ_HARNESS(data, size);
}
