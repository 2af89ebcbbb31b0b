# cmake/python.cmake - the Python package `humpdyn` (bindings/python), included by the
# top-level CMakeLists.txt after cmake/bind.cmake.
#
# Builds the extension module _humpdyn (bindings/python/humpdyn/_humpdyn.c over the binding
# core humpdyn_bind) into ${CMAKE_BINARY_DIR}/python/humpdyn/ beside a copy of the package's
# Python files, so that
#   PYTHONPATH=build/python /usr/bin/python3 -c "import humpdyn"
# works from the source tree. Target: humpdyn_python (part of `all`; `make python`).
#
# Interpreter: Debian's /usr/bin/python3 (with python3-dev, python3-numpy) unless
# -DPython3_EXECUTABLE=... names another one. Without an interpreter, its headers or numpy
# (or without the binding core) the package is skipped with a STATUS message and the rest
# of the build goes on. -DHUMPDYN_PYTHON=OFF skips it on purpose.
#
# Install: into HUMPDYN_PYTHON_INSTALL_DIR under the prefix, by default Debian's layouts:
# lib/python3/dist-packages for the prefix /usr, lib/python3.X/dist-packages otherwise
# (/usr/local/lib/python3.X/dist-packages is on Debian's sys.path); install component
# `python`: cmake --install BUILD --component python.
#
# Tests (BUILD_TESTING): every bindings/python/tests/test_*.py is one ctest entry
# python_<name>, run with `python3 -m pytest` (python3-pytest), PYTHONPATH set to
# ${CMAKE_BINARY_DIR}/python.

option(HUMPDYN_PYTHON "Build the Python package humpdyn (needs python3-dev, python3-numpy)" ON)

set(HD_PY_SRC "${CMAKE_SOURCE_DIR}/bindings/python")

if(NOT HUMPDYN_PYTHON)
  message(STATUS "humpdyn: Python package not built (HUMPDYN_PYTHON=OFF)")
  return()
endif()
if(NOT TARGET humpdyn_bind)
  message(STATUS "humpdyn: Python package not built: no binding core (cmake/bind.cmake, "
                 "target humpdyn_bind)")
  return()
endif()

if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH
      "Python interpreter of the humpdyn package (Debian's by default)")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
if(NOT Python3_FOUND OR NOT Python3_Development.Module_FOUND OR NOT Python3_NumPy_FOUND)
  message(STATUS "humpdyn: Python package not built: no Python 3 with headers and numpy at "
                 "'${Python3_EXECUTABLE}' (apt-get install python3-dev python3-numpy)")
  return()
endif()

set(HD_PY_OUT "${CMAKE_BINARY_DIR}/python/humpdyn")
Python3_add_library(humpdyn_python MODULE WITH_SOABI "${HD_PY_SRC}/humpdyn/_humpdyn.c")
set_target_properties(humpdyn_python PROPERTIES
  OUTPUT_NAME _humpdyn
  LIBRARY_OUTPUT_DIRECTORY "${HD_PY_OUT}"
  C_VISIBILITY_PRESET hidden)
# The interpreter's and numpy's headers are not ours to keep warning-free.
target_include_directories(humpdyn_python SYSTEM PRIVATE
  ${Python3_INCLUDE_DIRS} ${Python3_NumPy_INCLUDE_DIRS})
target_include_directories(humpdyn_python PRIVATE
  "${CMAKE_SOURCE_DIR}/bindings/core" "${CMAKE_SOURCE_DIR}/include")
target_link_libraries(humpdyn_python PRIVATE humpdyn_bind)
# export PyInit__humpdyn only, not the library's symbols from the static archives
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  target_link_options(humpdyn_python PRIVATE "LINKER:--exclude-libs,ALL")
endif()
hd_target_defaults(humpdyn_python)

# The package's Python files beside the module (copied again whenever they change).
file(GLOB HD_PY_FILES CONFIGURE_DEPENDS "${HD_PY_SRC}/humpdyn/*.py")
set(HD_PY_COPIES "")
foreach(f IN LISTS HD_PY_FILES)
  get_filename_component(n "${f}" NAME)
  add_custom_command(OUTPUT "${HD_PY_OUT}/${n}"
    COMMAND "${CMAKE_COMMAND}" -E copy_if_different "${f}" "${HD_PY_OUT}/${n}"
    DEPENDS "${f}"
    COMMENT "humpdyn python: ${n}"
    VERBATIM)
  list(APPEND HD_PY_COPIES "${HD_PY_OUT}/${n}")
endforeach()
add_custom_target(humpdyn_python_files ALL DEPENDS ${HD_PY_COPIES})
add_dependencies(humpdyn_python humpdyn_python_files)

if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(_hd_py_default "lib/python3/dist-packages")
else()
  set(_hd_py_default "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages")
endif()
set(HUMPDYN_PYTHON_INSTALL_DIR "${_hd_py_default}" CACHE STRING
    "Where the humpdyn Python package is installed, relative to the prefix")
install(TARGETS humpdyn_python LIBRARY DESTINATION "${HUMPDYN_PYTHON_INSTALL_DIR}/humpdyn"
        COMPONENT python)
install(FILES ${HD_PY_FILES} DESTINATION "${HUMPDYN_PYTHON_INSTALL_DIR}/humpdyn"
        COMPONENT python)
message(STATUS "humpdyn: Python package with ${Python3_EXECUTABLE} (${Python3_VERSION}, numpy "
               "${Python3_NumPy_VERSION}), installed into "
               "${CMAKE_INSTALL_PREFIX}/${HUMPDYN_PYTHON_INSTALL_DIR}/humpdyn")

if(BUILD_TESTING)
  execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import pytest"
                  RESULT_VARIABLE _hd_no_pytest OUTPUT_QUIET ERROR_QUIET)
  if(_hd_no_pytest)
    message(STATUS "humpdyn: Python tests not registered: no pytest for ${Python3_EXECUTABLE} "
                   "(apt-get install python3-pytest)")
  else()
    set(HD_PY_TEST_ENV ${HD_TEST_ENV} "PYTHONPATH=${CMAKE_BINARY_DIR}/python"
        "PYTHONDONTWRITEBYTECODE=1" "MPLBACKEND=Agg")
    if(HUMPDYN_SANITIZE)
      # the module carries the sanitizer runtime's references, the interpreter does not:
      # preload the runtime; CPython's own allocations outlive it by design (no leak check)
      execute_process(COMMAND "${CMAKE_C_COMPILER}" -print-file-name=libasan.so
                      OUTPUT_VARIABLE _hd_asan OUTPUT_STRIP_TRAILING_WHITESPACE)
      if(HUMPDYN_SANITIZE MATCHES "address")
        list(APPEND HD_PY_TEST_ENV "LD_PRELOAD=${_hd_asan}" "ASAN_OPTIONS=detect_leaks=0")
      endif()
    endif()
    file(GLOB HD_PY_TESTS CONFIGURE_DEPENDS "${HD_PY_SRC}/tests/test_*.py")
    foreach(t IN LISTS HD_PY_TESTS)
      get_filename_component(name "${t}" NAME_WE)
      string(REGEX REPLACE "^test_" "" name "${name}")
      hd_add_test(python_${name} "${HD_PY_SRC}/tests"
                  "${Python3_EXECUTABLE}" -m pytest -q -p no:cacheprovider "${t}")
      set_tests_properties(python_${name} PROPERTIES ENVIRONMENT "${HD_PY_TEST_ENV}")
    endforeach()
  endif()
endif()
