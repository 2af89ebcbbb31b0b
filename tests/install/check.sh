#!/usr/bin/env bash
# tests/install/check.sh BUILD_DIR - the install test (ctest `install`, cmake/install.cmake).
#
# 1. `make install` of BUILD_DIR with PREFIX=/opt/humpdyn-test and DESTDIR=<temporary
#    directory>. Checks: every path of install_manifest.txt lies under the prefix and is
#    there inside the DESTDIR; the CLI, both shared libraries with their soname and
#    development links, both static libraries, every public header (identical to
#    include/humpdyn/), both .pc files and the CMake package are there; readelf: SONAME
#    libhumpdyn.so.<major> (<major> read from HD_VERSION_MAJOR in include/humpdyn/humpdyn.h),
#    libhumpdyn_io needs it, no run path into the build tree, the shared libraries export
#    hd_* names only; the installed CLI needs no libhumpdyn*.so (linked statically).
#    Where the build made them: the man pages (humpdyn(1), humpdyn-config(1) and one per
#    command of --help, man -P cat finds them with MANPATH on the staged share/man), the bash and zsh
#    completion (bash -n parses it), the Python package (imports from the staged
#    dist-packages, with the right version) and the Octave function (which() finds the
#    staged humpdyn.mex, and it answers the version).
# 2. tests/install/consumer.c, public API only, built four ways against the staged
#    install: pkg-config shared, pkg-config static (the .a files plus what
#    `pkg-config --static` adds), find_package(humpdyn) shared and static (also:
#    find_package of the next major version must fail). Each is run (shared ones with
#    LD_LIBRARY_PATH on the staged lib directory, and ldd must resolve libhumpdyn there)
#    and its output compared, as text, with the CLI of the build tree ($HUMPDYN): the
#    delta_s_m and delta_u_m lines of `humpdyn info` and the whole CSV of
#    `humpdyn poincare` at the same speed, transient and record (both print 17
#    significant digits), and its version line with HD_VERSION_STRING of the header.
# 3. `make uninstall` with the same DESTDIR: it must name every manifest entry as
#    removed, leave no file or link in the DESTDIR, remove include/humpdyn and
#    lib/cmake/humpdyn, and a second run must say there is nothing to uninstall.
# An install_manifest.txt of a real install in BUILD_DIR is kept aside and put back.
# Exit 0 pass, 1 fail, 77 skip (only when pkg-config, readelf or make is missing).
#
# Environment (set by cmake/install.cmake): HUMPDYN HD_SOURCE_DIR HD_CMAKE
# HD_CMAKE_GENERATOR HD_CC HD_SANITIZE_FLAGS HD_LIBDIR HD_INCLUDEDIR HD_BINDIR.
set -euo pipefail

build=${1:?usage: check.sh BUILD_DIR}
build=$(cd "$build" && pwd)
src=${HD_SOURCE_DIR:?}
cmake=${HD_CMAKE:-cmake}
gen=${HD_CMAKE_GENERATOR:-Unix Makefiles}
cc=${HD_CC:-cc}
read -r -a san <<<"${HD_SANITIZE_FLAGS:-}"
libdir=${HD_LIBDIR:-lib}
incdir=${HD_INCLUDEDIR:-include}
bindir=${HD_BINDIR:-bin}
cli=${HUMPDYN:?}

for tool in pkg-config readelf make; do
  command -v "$tool" >/dev/null 2>&1 || { echo "SKIP: $tool not found (needed to test the install)"; exit 77; }
done

fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
ok() { echo "ok: $*"; }

ver=$(sed -n 's/^#define HD_VERSION_STRING "\(.*\)"$/\1/p' "$src/include/humpdyn/humpdyn.h")
major=$(sed -n 's/^#define HD_VERSION_MAJOR \([0-9]*\)$/\1/p' "$src/include/humpdyn/humpdyn.h")
[ -n "$ver" ] && [ -n "$major" ] || { echo "FAIL: no version in include/humpdyn/humpdyn.h"; exit 1; }

work=$(mktemp -d "${TMPDIR:-/tmp}/humpdyn-install-test.XXXXXX")
dest=$work/stage
prefix=/opt/humpdyn-test
root=$dest$prefix
manifest=$build/install_manifest.txt
saved=$build/install_manifest.txt.saved-by-install-test
# a manifest kept aside by a run that was killed goes back first
if [ -f "$saved" ]; then mv -f "$saved" "$manifest"; fi
if [ -f "$manifest" ]; then cp -p "$manifest" "$saved"; fi
cleanup() {
  if [ -f "$saved" ]; then
    mv -f "$saved" "$manifest"
  elif [ -f "$manifest" ] && grep -q "^$prefix/" "$manifest"; then
    rm -f "$manifest"
  fi
  rm -rf "$work"
}
trap cleanup EXIT

# ------------------------------------------------------------------------- 1. install
if ! make -C "$src" install BUILD="$build" PREFIX="$prefix" DESTDIR="$dest" >"$work/install.log" 2>&1; then
  cat "$work/install.log"
  echo "FAIL: make install"
  exit 1
fi
[ -s "$manifest" ] || { echo "FAIL: make install wrote no $manifest"; exit 1; }
cp "$manifest" "$work/manifest"
n_installed=$(grep -c . "$work/manifest")
# the manifest lists paths under the prefix; each must be there inside DESTDIR
if grep -v "^$prefix/" "$work/manifest"; then
  fail "the paths above were installed outside the prefix"
fi
while read -r f; do
  [ -e "$dest$f" ] || [ -L "$dest$f" ] || fail "listed in the manifest but not in DESTDIR: $f"
done <"$work/manifest"
ok "$n_installed paths installed under the prefix inside DESTDIR"

expect_file() { # PATH: a regular file, listed in the manifest (without the DESTDIR)
  if [ -f "$1" ] && [ ! -L "$1" ] && grep -qxF "${1#"$dest"}" "$work/manifest"; then :
  else fail "missing or not in the manifest: $1"; fi
}
expect_link() { # LINK TARGET-NAME
  if [ -L "$1" ] && [ "$(readlink "$1")" = "$2" ] && grep -qxF "${1#"$dest"}" "$work/manifest"; then :
  else fail "$1 is not a link to $2 listed in the manifest"; fi
}
L=$root/$libdir
expect_file "$root/$bindir/humpdyn"
[ -x "$root/$bindir/humpdyn" ] || fail "$root/$bindir/humpdyn not executable"
for lib in humpdyn humpdyn_io; do
  expect_file "$L/lib$lib.so.$ver"
  expect_link "$L/lib$lib.so.$major" "lib$lib.so.$ver"
  expect_link "$L/lib$lib.so" "lib$lib.so.$major"
  expect_file "$L/lib$lib.a"
  expect_file "$L/pkgconfig/$lib.pc"
done
for f in humpdynConfig humpdynConfigVersion humpdynTargets humpdynStaticTargets; do
  expect_file "$L/cmake/humpdyn/$f.cmake"
done
nh=0
for h in "$src"/include/humpdyn/*.h; do
  i=$root/$incdir/humpdyn/$(basename "$h")
  expect_file "$i"
  cmp -s "$h" "$i" || fail "$i differs from $h"
  nh=$((nh + 1))
done
ok "files checked ($nh headers)"

soname() { readelf -d "$1" | sed -n 's/.*(SONAME).*\[\(.*\)\]/\1/p'; }
for lib in humpdyn humpdyn_io; do
  s=$(soname "$L/lib$lib.so.$ver")
  [ "$s" = "lib$lib.so.$major" ] && ok "SONAME of lib$lib.so.$ver is $s" ||
    fail "SONAME of lib$lib.so.$ver is '$s', not lib$lib.so.$major"
  if readelf -d "$L/lib$lib.so.$ver" | grep -E 'R(UN)?PATH' | grep -qF "$build"; then
    fail "lib$lib.so keeps a run path into the build tree"
  fi
  bad=$(readelf --dyn-syms -W "$L/lib$lib.so.$ver" |
    awk '$5 == "GLOBAL" && $7 != "UND" && $8 !~ /^hd_/ && $8 !~ /^\.gomp_critical_user_/ {print $8}')
  [ -z "$bad" ] && ok "lib$lib.so exports hd_* names only" || fail "lib$lib.so exports: $bad"
done
readelf -d "$L/libhumpdyn_io.so.$ver" | grep -qF "[libhumpdyn.so.$major]" ||
  fail "libhumpdyn_io.so does not need libhumpdyn.so.$major"
for sym in hd_version hd_trajectory_run; do
  readelf --dyn-syms -W "$L/libhumpdyn.so.$ver" | awk '$7 != "UND" {print $8}' | grep -qx "$sym" ||
    fail "libhumpdyn.so does not export $sym"
done
readelf --dyn-syms -W "$L/libhumpdyn_io.so.$ver" | awk '$7 != "UND" {print $8}' | grep -qx hd_settings_default ||
  fail "libhumpdyn_io.so does not export hd_settings_default"
if readelf -d "$root/$bindir/humpdyn" | grep NEEDED | grep -q libhumpdyn; then
  fail "the installed CLI needs a shared libhumpdyn"
fi
[ "$("$root/$bindir/humpdyn" --version 2>&1 | head -n 1)" = "$("$cli" --version 2>&1 | head -n 1)" ] ||
  fail "installed CLI --version differs from the build's"

# man pages, completion and the bindings, where this build made them (cmake/docs.cmake,
# python.cmake, octave.cmake): each installed file works from the staged install
share=$root/share
if [ -d "$build/man" ]; then
  nman=0
  for cmd in $("$cli" --help | awk '/^Commands:/ { on = 1; next } on && /^  [a-z]/ { print $1 } on && /^$/ { exit }'); do
    expect_file "$share/man/man1/humpdyn-$cmd.1"
    nman=$((nman + 1))
  done
  expect_file "$share/man/man1/humpdyn.1"
  expect_file "$share/man/man1/humpdyn-config.1" # the config keys (humpdyn help config)
  if command -v man >/dev/null 2>&1; then
    [ -n "$(MANPATH="$share/man" man -P cat humpdyn-poincare 2>/dev/null | grep -- '--speed')" ] ||
      fail "man humpdyn-poincare with MANPATH on the staged install does not show --speed"
  fi
  ok "man pages: humpdyn(1) and $nman command pages"
fi
if [ -d "$build/completion" ]; then
  expect_file "$share/bash-completion/completions/humpdyn"
  expect_file "$share/zsh/site-functions/_humpdyn"
  bash -n "$share/bash-completion/completions/humpdyn" || fail "installed bash completion does not parse"
  ok "bash and zsh completion scripts"
fi
# (a sanitizer build's bindings load only with the sanitizer runtimes preloaded: their own
# tests do that, this one leaves them out)
pyinit=$(grep -E '/humpdyn/__init__\.py$' "$work/manifest" | head -n 1 || true)
if [ ${#san[@]} -gt 0 ]; then pyinit= mex=; fi
if [ -n "$pyinit" ]; then
  pydir=$(dirname "$(dirname "$dest$pyinit")")
  got=$(cd "$work" && PYTHONPATH="$pydir" /usr/bin/python3 -c \
    'import humpdyn; print(humpdyn.__file__); print(humpdyn.__version__)' 2>&1 || true)
  case $got in
    "$pydir/humpdyn/__init__.py"$'\n'"$ver") ok "the installed Python package imports (version $ver)" ;;
    *) fail "the installed Python package does not import from $pydir: $got" ;;
  esac
fi
mex=$(grep -E '/humpdyn\.mex$' "$work/manifest" | head -n 1 || true)
if [ ${#san[@]} -gt 0 ]; then mex=; fi
if [ -n "$mex" ] && command -v octave >/dev/null 2>&1; then
  got=$(cd "$work" && octave --no-gui --no-window-system --quiet --no-history --no-init-file \
    --eval "addpath('$(dirname "$dest$mex")'), disp(which('humpdyn')), disp(humpdyn('version'))" 2>&1 || true)
  case $got in
    *"$dest$mex"*$'\n'"$ver") ok "the installed Octave function runs (version $ver)" ;;
    *) fail "the installed Octave function does not run: $got" ;;
  esac
fi

# --------------------------------------------------------------- 2. consumer programs
speed=43 transient=30 record=5
{
  echo "version,$ver"
  "$cli" info --speed "$speed" | grep -E '^delta_[su]_m,'
  "$cli" poincare --speed "$speed" --transient "$transient" --record "$record" --quiet
} >"$work/expected.csv"
# the CLI's side must be complete, or the comparisons below would prove nothing
[ "$(wc -l <"$work/expected.csv")" -eq $((3 + 1 + record)) ] || { cat "$work/expected.csv"; fail "unexpected CLI output"; }

export PKG_CONFIG_PATH="$L/pkgconfig"
[ "$(pkg-config --modversion humpdyn)" = "$ver" ] && [ "$(pkg-config --modversion humpdyn_io)" = "$ver" ] ||
  fail "pkg-config --modversion is not $ver"
cflags=(-std=c11 -Wall -Wextra -Werror "${san[@]}")
read -r -a pc_shared <<<"$(pkg-config --cflags --libs humpdyn_io)"
read -r -a pc_cflags <<<"$(pkg-config --cflags humpdyn_io)"
read -r -a pc_static <<<"$(pkg-config --static --libs humpdyn_io)"
static_deps=()
for w in "${pc_static[@]}"; do
  case $w in -lhumpdyn | -lhumpdyn_io) ;; *) static_deps+=("$w") ;; esac
done
mkdir -p "$work/bin"
"$cc" "${cflags[@]}" "$src/tests/install/consumer.c" "${pc_shared[@]}" -o "$work/bin/pc_shared" ||
  fail "consumer does not build with pkg-config --cflags --libs humpdyn_io"
"$cc" "${cflags[@]}" "${pc_cflags[@]}" "$src/tests/install/consumer.c" \
  "$L/libhumpdyn_io.a" "$L/libhumpdyn.a" "${static_deps[@]}" -o "$work/bin/pc_static" ||
  fail "consumer does not build with the static libraries and pkg-config --static --libs"

cp "$src/tests/install/consumer.c" "$work/consumer.c"
cat >"$work/CMakeLists.txt" <<EOF
cmake_minimum_required(VERSION 3.16)
project(humpdyn_consumer C)
find_package(humpdyn $((major + 1)) CONFIG QUIET)
file(WRITE "\${CMAKE_BINARY_DIR}/next_major_found.txt" "\${humpdyn_FOUND}")
unset(humpdyn_DIR CACHE)
find_package(humpdyn $major CONFIG REQUIRED COMPONENTS shared static)
file(WRITE "\${CMAKE_BINARY_DIR}/humpdyn_dir.txt" "\${humpdyn_DIR}")
add_executable(cm_shared consumer.c)
target_link_libraries(cm_shared PRIVATE humpdyn::humpdyn_io)
add_executable(cm_static consumer.c)
target_link_libraries(cm_static PRIVATE humpdyn::humpdyn_io_static)
EOF
if "$cmake" -S "$work" -B "$work/cm" -G "$gen" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_C_COMPILER="$cc" -DCMAKE_C_FLAGS="${cflags[*]}" -DCMAKE_EXE_LINKER_FLAGS="${san[*]}" \
  -DCMAKE_PREFIX_PATH="$root" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF >"$work/cm.log" 2>&1 &&
  "$cmake" --build "$work/cm" >>"$work/cm.log" 2>&1; then
  cp "$work/cm/cm_shared" "$work/cm/cm_static" "$work/bin/"
  [ "$(cat "$work/cm/humpdyn_dir.txt")" = "$L/cmake/humpdyn" ] ||
    fail "find_package found $(cat "$work/cm/humpdyn_dir.txt"), not the staged package"
  case $(cat "$work/cm/next_major_found.txt") in
    1 | ON | TRUE | YES) fail "find_package(humpdyn $((major + 1))) accepted version $ver" ;;
  esac
else
  cat "$work/cm.log"
  fail "the find_package(humpdyn) consumer does not configure or build"
fi

for exe in pc_shared pc_static cm_shared cm_static; do
  [ -x "$work/bin/$exe" ] || continue
  needs=$(readelf -d "$work/bin/$exe" | grep NEEDED | grep -o 'libhumpdyn[a-z_]*\.so[.0-9]*' | sort | tr '\n' ' ' || true)
  case $exe in
    *_shared) [ "$needs" = "libhumpdyn.so.$major libhumpdyn_io.so.$major " ] ||
                fail "$exe needs '$needs', not libhumpdyn.so.$major and libhumpdyn_io.so.$major" ;;
    *_static) [ -z "$needs" ] || fail "$exe (static) needs $needs" ;;
  esac
  if [ "${exe#*_}" = shared ] && command -v ldd >/dev/null 2>&1; then
    LD_LIBRARY_PATH="$L" ldd "$work/bin/$exe" | grep -F 'libhumpdyn' | grep -vqF "$L/" &&
      fail "$exe resolves a libhumpdyn outside the staged install"
  fi
  if LD_LIBRARY_PATH="$L" "$work/bin/$exe" "$speed" "$transient" "$record" >"$work/$exe.csv" 2>"$work/$exe.err"; then
    if cmp -s "$work/expected.csv" "$work/$exe.csv"; then
      ok "$exe: version, delta_s, delta_u and $record Poincare samples equal the CLI's"
    else
      diff "$work/expected.csv" "$work/$exe.csv" | head -n 20
      fail "$exe output differs from the CLI's"
    fi
  else
    cat "$work/$exe.err"
    fail "$exe failed"
  fi
done

# ------------------------------------------------------------------------ 3. uninstall
if make -C "$src" uninstall BUILD="$build" DESTDIR="$dest" >"$work/uninstall.log" 2>&1; then
  n_removed=$(grep -c -- '-- removed /' "$work/uninstall.log" || true)
  [ "$n_removed" -eq "$n_installed" ] && ok "make uninstall removed $n_removed files" ||
    { cat "$work/uninstall.log"; fail "make uninstall named $n_removed removed files of $n_installed"; }
else
  cat "$work/uninstall.log"
  fail "make uninstall"
fi
left=$(find "$dest" ! -type d)
[ -z "$left" ] || fail "left after uninstall: $left"
while read -r f; do
  [ -e "$dest$f" ] || [ -L "$dest$f" ] && fail "still there: $dest$f"
done <"$work/manifest"
for d in "$root/$incdir/humpdyn" "$L/cmake/humpdyn"; do
  [ ! -e "$d" ] || fail "directory left: $d"
done
[ ! -e "$manifest" ] || fail "uninstall kept $manifest"
if make -C "$src" uninstall BUILD="$build" DESTDIR="$dest" >"$work/uninstall2.log" 2>&1 &&
  grep -q 'nothing to uninstall' "$work/uninstall2.log"; then
  ok "a second make uninstall says there is nothing to uninstall"
else
  cat "$work/uninstall2.log"
  fail "a second make uninstall"
fi

if [ "$fails" -ne 0 ]; then
  echo "install test: $fails failure(s)"
  exit 1
fi
echo "install test: passed"
