# cmake/bind.cmake - the binding core: bindings/core/hd_bind.c, one humpdyn command run in
# process into a table (hd_bind.h), for the Python and Octave bindings.
#
# humpdyn_bind (static, PIC) = hd_bind.c + every CLI source, compiled here a second time with
# bindings/core/hd_bind_shim.h force-included (it sends the CLI's --out, --summary and stderr
# to the calling thread's memory streams and makes sigaction a no-op) and main renamed; the
# humpdyn executable's objects are untouched. No MPI: HD_HAVE_MPI stays undefined here.
# Test: bind_core (bindings/core/test_bind.c) compares every number with the CLI's output.

if(NOT TARGET humpdyn_io_pic OR NOT HD_CLI_SOURCES)
  message(STATUS "humpdyn: no io layer or CLI: binding core not built")
  return()
endif()

set(HD_BIND_DIR "${CMAKE_SOURCE_DIR}/bindings/core")
add_library(humpdyn_bind STATIC "${HD_BIND_DIR}/hd_bind.c" ${HD_CLI_SOURCES})
set_target_properties(humpdyn_bind PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(humpdyn_bind
  PUBLIC "${HD_BIND_DIR}"
  PRIVATE ${HD_CLI_INCLUDE_DIRS})
# a target-level definition (not a source property: those are per directory and would
# reach the humpdyn executable's compilation of the same files)
target_compile_definitions(humpdyn_bind PRIVATE main=humpdyn_bind_cli_main)
target_compile_options(humpdyn_bind PRIVATE "SHELL:-include ${HD_BIND_DIR}/hd_bind_shim.h")
target_link_libraries(humpdyn_bind PUBLIC humpdyn_io_pic humpdyn_core_pic OpenMP::OpenMP_C
                                          ${MATH_LIBRARY})
hd_target_defaults(humpdyn_bind POSIX)

if(BUILD_TESTING AND TARGET humpdyn_cli)
  find_package(Threads REQUIRED)
  add_executable(test_bind_core "${HD_BIND_DIR}/test_bind.c")
  set_target_properties(test_bind_core PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/tests")
  target_link_libraries(test_bind_core PRIVATE humpdyn_bind Threads::Threads)
  target_compile_definitions(test_bind_core PRIVATE
                             HD_BIND_EXAMPLES="${CMAKE_SOURCE_DIR}/examples")
  hd_target_defaults(test_bind_core POSIX)
  add_dependencies(test_bind_core humpdyn_cli)
  hd_add_test(bind_core "${CMAKE_BINARY_DIR}" $<TARGET_FILE:test_bind_core>)
endif()
