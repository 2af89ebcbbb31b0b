# cmake/docs.cmake - man pages and shell completion, included by the top-level
# CMakeLists.txt after the CLI target humpdyn_cli.
#
# Both are generated at build time by the freshly built binary from the same tables that
# print `humpdyn --help`, `humpdyn COMMAND --help` and `humpdyn help config`
# (cli/docgen.c), so the pages cannot say other things than the help:
#   humpdyn --man              > ${CMAKE_BINARY_DIR}/man/humpdyn.1
#   humpdyn --man COMMAND      > ${CMAKE_BINARY_DIR}/man/humpdyn-COMMAND.1 (one per command)
#   humpdyn --man config       > ${CMAKE_BINARY_DIR}/man/humpdyn-config.1 (the config keys)
#   humpdyn --completion bash  > ${CMAKE_BINARY_DIR}/completion/humpdyn
#   humpdyn --completion zsh   > ${CMAKE_BINARY_DIR}/completion/_humpdyn
# Target: humpdyn_docs (part of `all`). Read a page before installing with
#   man -l build/man/humpdyn-simulate.1
#
# Install: the pages into ${CMAKE_INSTALL_MANDIR}/man1, the bash script into
# share/bash-completion/completions/humpdyn (loaded on demand by bash-completion), the
# zsh function into share/zsh/site-functions/_humpdyn (on zsh's default $fpath for the
# prefixes /usr and /usr/local). -DHUMPDYN_DOCS=OFF builds and installs neither.
#
# The list of commands is read from the command table in cli/humpdyn.c at configure
# time (the file is a configure dependency, so a new command regenerates the build).
#
# Tests (tests/cli/man.sh, tests/cli/completion.sh) find the files beside the binary,
# in $(dirname $HUMPDYN)/man and $(dirname $HUMPDYN)/completion.

option(HUMPDYN_DOCS "Generate and install man pages and bash/zsh completion" ON)

if(NOT HUMPDYN_DOCS)
  message(STATUS "humpdyn: man pages and shell completion not built (HUMPDYN_DOCS=OFF)")
  return()
endif()
if(NOT TARGET humpdyn_cli)
  message(STATUS "humpdyn: man pages and shell completion not built: no CLI (cli/*.c)")
  return()
endif()
if(CMAKE_CROSSCOMPILING AND NOT CMAKE_CROSSCOMPILING_EMULATOR)
  message(STATUS "humpdyn: man pages and shell completion not built: the CLI cannot run "
                 "on the build machine (cross compiling without an emulator)")
  return()
endif()

# The command names: the first string of each entry {"NAME", "summary", ... of the
# commands[] table.
set(_hd_cli_main "${CMAKE_SOURCE_DIR}/cli/humpdyn.c")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_hd_cli_main}")
file(READ "${_hd_cli_main}" _hd_main_src)
string(FIND "${_hd_main_src}" "commands[] = {" _hd_at)
if(_hd_at LESS 0)
  message(FATAL_ERROR "humpdyn: cmake/docs.cmake: no 'commands[] = {' table in cli/humpdyn.c")
endif()
string(SUBSTRING "${_hd_main_src}" ${_hd_at} -1 _hd_table)
string(FIND "${_hd_table}" "\n};" _hd_end)
string(SUBSTRING "${_hd_table}" 0 ${_hd_end} _hd_table)
string(REGEX MATCHALL "\n    {\"[a-z0-9_-]+\"" _hd_entries "${_hd_table}")
set(HD_DOC_COMMANDS "")
foreach(_e IN LISTS _hd_entries)
  string(REGEX REPLACE "^\n    {\"([a-z0-9_-]+)\"$" "\\1" _name "${_e}")
  list(APPEND HD_DOC_COMMANDS "${_name}")
endforeach()
if(NOT HD_DOC_COMMANDS)
  message(FATAL_ERROR "humpdyn: cmake/docs.cmake: no command names found in cli/humpdyn.c")
endif()

set(HD_MAN_DIR "${CMAKE_BINARY_DIR}/man")
set(HD_COMPLETION_DIR "${CMAKE_BINARY_DIR}/completion")
set(_hd_cli "$<TARGET_FILE:humpdyn_cli>")
set(_hd_emu ${CMAKE_CROSSCOMPILING_EMULATOR})
# under -DHUMPDYN_SANITIZE: the suppressions the tests use (tests/cli/lsan.supp)
set(_hd_env "")
if(HUMPDYN_SANITIZE)
  set(_hd_env ${CMAKE_COMMAND} -E env
      "LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/tests/cli/lsan.supp")
endif()

# Each file is written to a temporary first and renamed, so that a failed run leaves no
# half-written page that a later build would take as up to date.
set(_hd_outputs "")
set(_hd_commands "")
macro(_hd_generate out)
  list(APPEND _hd_outputs "${out}")
  add_custom_command(
    OUTPUT "${out}"
    COMMAND ${CMAKE_COMMAND} -E make_directory "${HD_MAN_DIR}" "${HD_COMPLETION_DIR}"
    COMMAND ${_hd_env} sh -c "\"$0\" \"$@\" > \"${out}.tmp\" && mv -f \"${out}.tmp\" \"${out}\""
            ${_hd_emu} ${_hd_cli} ${ARGN}
    DEPENDS humpdyn_cli
    COMMENT "Generating ${out}"
    VERBATIM)
endmacro()

_hd_generate("${HD_MAN_DIR}/humpdyn.1" --man)
set(HD_MAN_PAGES "${HD_MAN_DIR}/humpdyn.1")
foreach(_c IN LISTS HD_DOC_COMMANDS)
  _hd_generate("${HD_MAN_DIR}/humpdyn-${_c}.1" --man ${_c})
  list(APPEND HD_MAN_PAGES "${HD_MAN_DIR}/humpdyn-${_c}.1")
endforeach()
# the config keys (`humpdyn help config`)
_hd_generate("${HD_MAN_DIR}/humpdyn-config.1" --man config)
list(APPEND HD_MAN_PAGES "${HD_MAN_DIR}/humpdyn-config.1")
_hd_generate("${HD_COMPLETION_DIR}/humpdyn" --completion bash)
_hd_generate("${HD_COMPLETION_DIR}/_humpdyn" --completion zsh)

add_custom_target(humpdyn_docs ALL DEPENDS ${_hd_outputs})

install(FILES ${HD_MAN_PAGES} DESTINATION "${CMAKE_INSTALL_MANDIR}/man1")
install(FILES "${HD_COMPLETION_DIR}/humpdyn"
        DESTINATION "${CMAKE_INSTALL_DATADIR}/bash-completion/completions")
install(FILES "${HD_COMPLETION_DIR}/_humpdyn"
        DESTINATION "${CMAKE_INSTALL_DATADIR}/zsh/site-functions")

message(STATUS "humpdyn: man pages (${HD_MAN_DIR}) and bash/zsh completion "
               "(${HD_COMPLETION_DIR}) for: ${HD_DOC_COMMANDS}")
