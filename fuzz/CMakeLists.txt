# fuzz/CMakeLists.txt - fuzz harnesses, their replay under ctest, and the libFuzzer targets.
#
# Always (any compiler): humpdyn_fuzz_harness (the ini and params harnesses of
# harness.h) and humpdyn_fuzz_cli (the args harness with a copy of the CLI sources, main renamed
# humpdyn_cli_main); the ctest program tests/test_fuzz_regressions.c links both and
# replays fuzz/regressions/ and fuzz/corpus/.
# With -DHUMPDYN_FUZZ=ON (clang, `make fuzz`): fuzz_ini, fuzz_args, fuzz_params, built
# with -fsanitize=fuzzer and whatever HUMPDYN_SANITIZE adds (make fuzz: address,undefined).

if(NOT TARGET humpdyn_io OR NOT HD_CLI_SOURCES)
  message(STATUS "humpdyn: no io layer or CLI yet: fuzz harnesses not built")
  return()
endif()

# The library-side harnesses (ini, params) and the CLI-side one (args) are separate, so
# that fuzz_ini and fuzz_params build whatever state cli/ is in.
add_library(humpdyn_fuzz_harness STATIC
            harness_common.c harness_ini.c harness_params.c)
target_include_directories(humpdyn_fuzz_harness PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(humpdyn_fuzz_harness PUBLIC ${HD_LIBS} OpenMP::OpenMP_C ${MATH_LIBRARY})
hd_target_defaults(humpdyn_fuzz_harness POSIX)

add_library(humpdyn_fuzz_cli STATIC harness_args.c ${HD_CLI_SOURCES})
target_include_directories(humpdyn_fuzz_cli PRIVATE ${HD_CLI_INCLUDE_DIRS})
target_link_libraries(humpdyn_fuzz_cli PUBLIC humpdyn_fuzz_harness)
hd_target_defaults(humpdyn_fuzz_cli POSIX)
# Only cli/humpdyn.c defines main; the fuzzer (or the replay test) brings its own.
set_source_files_properties(${HD_CLI_SOURCES} PROPERTIES COMPILE_DEFINITIONS "main=humpdyn_cli_main")

if(TARGET test_fuzz_regressions)
  target_link_libraries(test_fuzz_regressions PRIVATE humpdyn_fuzz_cli)
  target_compile_definitions(test_fuzz_regressions PRIVATE
                             HD_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endif()

option(HUMPDYN_FUZZ "Build the libFuzzer targets fuzz/fuzz_* (clang only; see make fuzz)" OFF)
if(HUMPDYN_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "humpdyn: HUMPDYN_FUZZ=ON needs clang (cmake -DCMAKE_C_COMPILER=clang)")
  endif()
  foreach(target ini args params)
    add_executable(fuzz_${target} "${CMAKE_CURRENT_SOURCE_DIR}/entry.c")
    set_target_properties(fuzz_${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/fuzz")
    target_compile_definitions(fuzz_${target} PRIVATE HD_FUZZ_HARNESS=hd_fuzz_${target})
    if(target STREQUAL "args")
      target_link_libraries(fuzz_${target} PRIVATE humpdyn_fuzz_cli)
    else()
      target_link_libraries(fuzz_${target} PRIVATE humpdyn_fuzz_harness)
    endif()
    hd_target_defaults(fuzz_${target} POSIX)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
