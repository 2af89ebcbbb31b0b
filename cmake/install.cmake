# cmake/install.cmake - what `cmake --install` (and `make install`) puts where, included by
# the install section of CMakeLists.txt; and the ctest entry `install` (tests/install/).
#
# Under the prefix (CMAKE_INSTALL_PREFIX, or --prefix of cmake --install; GNUInstallDirs):
#   bin/humpdyn                              the CLI (libhumpdyn linked in statically)
#   lib/libhumpdyn.so.<version>              shared core, soname libhumpdyn.so.<major>,
#   lib/libhumpdyn.so.<major>, .so             with its soname and development links
#   lib/libhumpdyn_io.so...                  shared io layer (links libhumpdyn.so.<major>)
#   lib/libhumpdyn.a, lib/libhumpdyn_io.a    the static libraries
#   include/humpdyn/*.h                      the public headers
#   lib/pkgconfig/humpdyn.pc                 pkg-config: core   (Libs.private: OpenMP, -lm)
#   lib/pkgconfig/humpdyn_io.pc              pkg-config: io     (Requires: humpdyn;
#                                              Requires.private: jansson inih plplot)
#   lib/cmake/humpdyn/humpdynConfig.cmake    find_package(humpdyn CONFIG) with the targets
#     humpdyn::humpdyn humpdyn::humpdyn_io (shared) and humpdyn::humpdyn_static
#     humpdyn::humpdyn_io_static (static), a ConfigVersion file (same major version).
# Both the .pc files (prefix from ${pcfiledir}) and the CMake package (paths from its own
# location) are relocatable: they work under any --prefix, and inside a DESTDIR staging
# tree as found there. Man pages, completion scripts and the bindings add their own rules
# (cmake/docs.cmake, cmake/python.cmake, cmake/octave.cmake).
include(CMakePackageConfigHelpers)

set(HD_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/humpdyn")
set(HD_INSTALL_PKGCONFIGDIR "${CMAKE_INSTALL_LIBDIR}/pkgconfig")

if(TARGET humpdyn_cli)
  install(TARGETS humpdyn_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# Shared libraries (export set humpdynTargets) and static ones (humpdynStaticTargets): two
# sets, so that a consumer of the shared libraries needs none of the static libraries'
# link dependencies (humpdynConfig.cmake loads the static set only when they are found).
set_target_properties(humpdyn_core PROPERTIES EXPORT_NAME humpdyn_static)
set(HD_INSTALL_SHARED humpdyn_shared)
set(HD_INSTALL_STATIC humpdyn_core)
set(HD_INSTALL_HAVE_IO 0)
if(TARGET humpdyn_io AND TARGET humpdyn_io_shared)
  set_target_properties(humpdyn_io PROPERTIES EXPORT_NAME humpdyn_io_static)
  list(APPEND HD_INSTALL_SHARED humpdyn_io_shared)
  list(APPEND HD_INSTALL_STATIC humpdyn_io)
  set(HD_INSTALL_HAVE_IO 1)
endif()
install(TARGETS ${HD_INSTALL_SHARED} EXPORT humpdynTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS ${HD_INSTALL_STATIC} EXPORT humpdynStaticTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY "${CMAKE_SOURCE_DIR}/include/humpdyn" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.h")

# CMake package
install(EXPORT humpdynTargets NAMESPACE humpdyn:: DESTINATION ${HD_INSTALL_CMAKEDIR})
install(EXPORT humpdynStaticTargets NAMESPACE humpdyn:: DESTINATION ${HD_INSTALL_CMAKEDIR})
configure_package_config_file("${CMAKE_SOURCE_DIR}/cmake/humpdynConfig.cmake.in"
  "${CMAKE_BINARY_DIR}/cmake/humpdynConfig.cmake"
  INSTALL_DESTINATION ${HD_INSTALL_CMAKEDIR})
write_basic_package_version_file("${CMAKE_BINARY_DIR}/cmake/humpdynConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES "${CMAKE_BINARY_DIR}/cmake/humpdynConfig.cmake"
              "${CMAKE_BINARY_DIR}/cmake/humpdynConfigVersion.cmake"
        DESTINATION ${HD_INSTALL_CMAKEDIR})

# pkg-config: prefix relative to the .pc file's own directory (${pcfiledir}), so that the
# files stay right under whatever prefix cmake --install is given. An absolute
# CMAKE_INSTALL_LIBDIR or INCLUDEDIR is written as it is.
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  set(HD_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
  set(HD_PC_LIBDIR "${CMAKE_INSTALL_LIBDIR}")
else()
  file(RELATIVE_PATH _hd_up "/hd-prefix/${HD_INSTALL_PKGCONFIGDIR}" "/hd-prefix")
  string(REGEX REPLACE "/+$" "" _hd_up "${_hd_up}")
  set(HD_PC_PREFIX "\${pcfiledir}/${_hd_up}")
  set(HD_PC_LIBDIR "\${prefix}/${CMAKE_INSTALL_LIBDIR}")
endif()
if(IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
  set(HD_PC_INCLUDEDIR "${CMAKE_INSTALL_INCLUDEDIR}")
else()
  set(HD_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
endif()
set(HD_PC_OPENMP "${OpenMP_C_FLAGS}")
configure_file("${CMAKE_SOURCE_DIR}/cmake/humpdyn.pc.in" "${CMAKE_BINARY_DIR}/pkgconfig/humpdyn.pc" @ONLY)
install(FILES "${CMAKE_BINARY_DIR}/pkgconfig/humpdyn.pc" DESTINATION ${HD_INSTALL_PKGCONFIGDIR})
if(HD_INSTALL_HAVE_IO)
  configure_file("${CMAKE_SOURCE_DIR}/cmake/humpdyn_io.pc.in"
                 "${CMAKE_BINARY_DIR}/pkgconfig/humpdyn_io.pc" @ONLY)
  install(FILES "${CMAKE_BINARY_DIR}/pkgconfig/humpdyn_io.pc" DESTINATION ${HD_INSTALL_PKGCONFIGDIR})
endif()

# The install test: install into a temporary DESTDIR, check the files and the sonames,
# build consumers through pkg-config and find_package (shared and static), compare their
# numbers with the CLI's, uninstall (tests/install/check.sh says what it compares).
if(BUILD_TESTING AND TARGET humpdyn_cli AND HD_INSTALL_HAVE_IO)
  find_program(BASH_PROGRAM bash REQUIRED)
  hd_add_test(install "${CMAKE_BINARY_DIR}"
              "${BASH_PROGRAM}" "${CMAKE_SOURCE_DIR}/tests/install/check.sh" "${CMAKE_BINARY_DIR}")
  string(REPLACE ";" " " _hd_san "${HD_SANITIZE_FLAGS}")
  set_property(TEST install APPEND PROPERTY ENVIRONMENT
    "HD_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
    "HD_CMAKE=${CMAKE_COMMAND}"
    "HD_CMAKE_GENERATOR=${CMAKE_GENERATOR}"
    "HD_CC=${CMAKE_C_COMPILER}"
    "HD_SANITIZE_FLAGS=${_hd_san}"
    "HD_LIBDIR=${CMAKE_INSTALL_LIBDIR}"
    "HD_INCLUDEDIR=${CMAKE_INSTALL_INCLUDEDIR}"
    "HD_BINDIR=${CMAKE_INSTALL_BINDIR}")
  set_tests_properties(install PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
