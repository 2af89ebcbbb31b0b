# cmake/octave.cmake - the Octave function `humpdyn` (bindings/octave), a MEX file built
# with `mkoctfile --mex` from bindings/octave/humpdyn_mex.c and the binding core
# (humpdyn_bind, cmake/bind.cmake). Included by the top-level CMakeLists.txt.
#
# Target:  humpdyn_octave (part of `all`) -> ${CMAKE_BINARY_DIR}/octave/humpdyn.mex
# Test:    octave_humpdyn (bindings/octave/test_humpdyn.m against the CLI)
# Install: ${HUMPDYN_OCTAVE_INSTALL_DIR} (default share/octave/site/m/humpdyn: with the
#          prefix /usr, a directory Octave puts on its path at start-up)
#
# Skipped, with a STATUS message, when mkoctfile (Debian: liboctave-dev) or the binding
# core is missing. Sanitizer builds (HUMPDYN_SANITIZE=address and/or undefined, with gcc)
# build the MEX file with the same sanitizers and run the test with their runtimes in
# LD_PRELOAD (an uninstrumented octave refuses to load an ASan-instrumented MEX file
# otherwise) and ASan's leak check off (octave's own allocations outlive the process);
# other sanitizers or compilers skip the Octave function.

set(HUMPDYN_OCTAVE_INSTALL_DIR "${CMAKE_INSTALL_DATADIR}/octave/site/m/humpdyn"
    CACHE STRING "Where `install` puts humpdyn.mex (relative to CMAKE_INSTALL_PREFIX)")

find_program(HD_MKOCTFILE mkoctfile)
if(NOT HD_MKOCTFILE)
  message(STATUS "humpdyn: mkoctfile not found, the Octave function is not built "
                 "(apt-get install liboctave-dev)")
  return()
endif()
if(NOT TARGET humpdyn_bind)
  message(STATUS "humpdyn: no binding core (target humpdyn_bind), the Octave function is not built")
  return()
endif()
# sanitizers: the runtimes to preload into octave, and the MEX file's own flags
set(HD_OCT_TEST_ENV "")
set(HD_OCT_ENV "")
if(HUMPDYN_SANITIZE)
  string(REPLACE "," ";" _hd_oct_san "${HUMPDYN_SANITIZE}")
  set(_hd_oct_other ${_hd_oct_san})
  list(REMOVE_ITEM _hd_oct_other address undefined)
  if(_hd_oct_other OR NOT CMAKE_C_COMPILER_ID STREQUAL "GNU")
    message(STATUS "humpdyn: the Octave function is not built with HUMPDYN_SANITIZE="
                   "${HUMPDYN_SANITIZE} and ${CMAKE_C_COMPILER_ID} (address and undefined, "
                   "with gcc, only)")
    return()
  endif()
  set(_hd_oct_preload "")
  foreach(_pair IN ITEMS "address=libasan.so" "undefined=libubsan.so")
    string(REPLACE "=" ";" _pair "${_pair}")
    list(GET _pair 0 _san)
    list(GET _pair 1 _rt)
    if(_san IN_LIST _hd_oct_san)
      execute_process(COMMAND "${CMAKE_C_COMPILER}" -print-file-name=${_rt}
                      OUTPUT_VARIABLE _path OUTPUT_STRIP_TRAILING_WHITESPACE)
      if(NOT IS_ABSOLUTE "${_path}" OR NOT EXISTS "${_path}")
        message(STATUS "humpdyn: no ${_rt} from ${CMAKE_C_COMPILER}: the Octave function is "
                       "not built with HUMPDYN_SANITIZE")
        return()
      endif()
      list(APPEND _hd_oct_preload "${_path}")
    endif()
  endforeach()
  list(JOIN _hd_oct_preload ":" _hd_oct_preload)
  list(JOIN HD_SANITIZE_FLAGS " " _hd_oct_sflags)
  # CFLAGS and LDFLAGS in the environment replace mkoctfile's own (-g -O2 ...)
  set(HD_OCT_ENV "${CMAKE_COMMAND}" -E env "CFLAGS=-g -O1 ${_hd_oct_sflags}"
                 "LDFLAGS=${_hd_oct_sflags}")
  set(HD_OCT_TEST_ENV "LD_PRELOAD=${_hd_oct_preload}" "ASAN_OPTIONS=detect_leaks=0")
endif()

set(HD_OCT_DIR "${CMAKE_BINARY_DIR}/octave")
set(HD_OCT_MEX "${HD_OCT_DIR}/humpdyn.mex")
set(HD_OCT_SRC "${CMAKE_SOURCE_DIR}/bindings/octave/humpdyn_mex.c")

# mkoctfile compiles with Octave's own CFLAGS (gcc, -fPIC, -fopenmp); the project's
# warnings go through its -W... pass-through.
set(HD_OCT_CFLAGS -std=c11 ${HD_WARNINGS})
if(HUMPDYN_WERROR)
  list(APPEND HD_OCT_CFLAGS -Werror)
endif()

# What humpdyn_bind needs at link time: the libraries behind its pkg-config modules
# (jansson, inih, plplot) as -L/-l, OpenMP's runtime and libm. mkoctfile links with
# -fopenmp already; -lgomp stays for a mkoctfile that does not.
set(HD_OCT_LIBS "")
foreach(mod JANSSON INIH PLPLOT)
  foreach(dir IN LISTS ${mod}_LIBRARY_DIRS)
    list(APPEND HD_OCT_LIBS "-L${dir}")
  endforeach()
  foreach(lib IN LISTS ${mod}_LIBRARIES)
    list(APPEND HD_OCT_LIBS "-l${lib}")
  endforeach()
endforeach()
foreach(lib IN LISTS OpenMP_C_LIB_NAMES)
  list(APPEND HD_OCT_LIBS "-l${lib}")
endforeach()
list(APPEND HD_OCT_LIBS -lm)
list(REMOVE_DUPLICATES HD_OCT_LIBS)

file(MAKE_DIRECTORY "${HD_OCT_DIR}")
add_custom_command(
  OUTPUT "${HD_OCT_MEX}"
  COMMAND ${HD_OCT_ENV} "${HD_MKOCTFILE}" --mex ${HD_OCT_CFLAGS}
          "-I${CMAKE_SOURCE_DIR}/bindings/core" "-I${CMAKE_SOURCE_DIR}/include"
          -o "${HD_OCT_MEX}" "${HD_OCT_SRC}"
          $<TARGET_FILE:humpdyn_bind> ${HD_OCT_LIBS}
  # humpdyn_bind as a target: rebuilt first, and a new archive relinks the MEX file
  DEPENDS "${HD_OCT_SRC}" "${CMAKE_SOURCE_DIR}/bindings/core/hd_bind.h"
          "${CMAKE_SOURCE_DIR}/include/humpdyn/humpdyn.h" humpdyn_bind
  WORKING_DIRECTORY "${HD_OCT_DIR}"
  COMMENT "Building the Octave function octave/humpdyn.mex (mkoctfile --mex)"
  VERBATIM)
# humpdyn.m beside it: the help text (help humpdyn); the .mex wins over the .m there
add_custom_command(
  OUTPUT "${HD_OCT_DIR}/humpdyn.m"
  COMMAND "${CMAKE_COMMAND}" -E copy "${CMAKE_SOURCE_DIR}/bindings/octave/humpdyn.m"
          "${HD_OCT_DIR}/humpdyn.m"
  DEPENDS "${CMAKE_SOURCE_DIR}/bindings/octave/humpdyn.m"
  VERBATIM)
add_custom_target(humpdyn_octave ALL DEPENDS "${HD_OCT_MEX}" "${HD_OCT_DIR}/humpdyn.m")

install(FILES "${HD_OCT_MEX}" "${HD_OCT_DIR}/humpdyn.m"
        DESTINATION "${HUMPDYN_OCTAVE_INSTALL_DIR}" OPTIONAL)

if(BUILD_TESTING)
  find_program(HD_OCTAVE octave)
  if(HD_OCTAVE AND TARGET humpdyn_cli)
    # One octave process for the whole suite, run in the build's octave/ (the current
    # folder comes first: bindings/octave/humpdyn.m, the help text, must not hide the
    # MEX file). --no-history: octave would otherwise write ~/.local/share/octave/history
    # at exit (and complain where it cannot). Commas, not semicolons, in the code: a
    # semicolon would split the CMake list.
    hd_add_test(octave_humpdyn "${HD_OCT_DIR}"
      "${HD_OCTAVE}" --no-gui --no-window-system --quiet --no-history --no-init-file
      --eval "addpath('${CMAKE_SOURCE_DIR}/bindings/octave'), addpath('${HD_OCT_DIR}'), exit(test_humpdyn())")
    if(HD_OCT_TEST_ENV)
      set_property(TEST octave_humpdyn APPEND PROPERTY ENVIRONMENT ${HD_OCT_TEST_ENV})
    endif()
  else()
    message(STATUS "humpdyn: no octave or no CLI, the Octave function is built but not tested")
  endif()
endif()
