# Makefile - thin wrapper around CMake; the build itself lives in CMakeLists.txt.
#
#   make run        install the Debian packages, build, reproduce the paper into results/paper
#   make test       install, build (Release), run ctest
#   make asan       ASan+UBSan Debug build in build-asan and its ctest; make ubsan likewise
#   make bench      build and run bench/*.c
#   make python     the Python package humpdyn into build/python (PYTHONPATH=build/python)
#   make octave     the Octave function humpdyn into build/octave/humpdyn.mex (addpath there)
#   make fuzz       libFuzzer targets (clang, ASan+UBSan) in build-fuzz, each run FUZZ_SECONDS
#                   (default 60; FUZZ_PARALLEL=1 runs them at once)
#   make format | lint | leakcheck | clean
#   make install    install the build in $(BUILD) (make build first) under PREFIX (default
#                   /usr/local; DESTDIR=DIR stages it under DIR): the CLI, the shared and
#                   static libraries, headers, humpdyn.pc / humpdyn_io.pc, the CMake package
#                   (find_package(humpdyn)), man pages, completion, bindings
#   make uninstall  remove exactly the files that install put there ($(BUILD)/install_manifest.txt;
#                   give the same DESTDIR as to make install)
#
# Extra CMake options go in CMAKE_FLAGS, e.g. make test CMAKE_FLAGS=-DHUMPDYN_WERROR=ON

MAKEFLAGS += --no-print-directory
CMAKE_FLAGS ?=
CTEST_JOBS ?= 2
NPROC := $(shell nproc 2>/dev/null || echo 2)
BUILD := build
# Sanitizer builds: -O1 keeps them fast enough to run every test (ASan's advice), -g for
# readable reports.
SAN_C_FLAGS := -g -O1
CTEST := ctest --output-on-failure -j$(CTEST_JOBS)
SRC_DIRS := $(wildcard include src cli tests bench examples)

.PHONY: all deps build test run bench python octave asan ubsan fuzz format lint leakcheck clean install uninstall
all: build

deps:
	bash scripts/install-deps

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)
	cmake --build $(BUILD) -j$(NPROC)

test: build
	$(CTEST) --test-dir $(BUILD)

run: build
	mkdir -p results/paper
	./$(BUILD)/humpdyn paper --out-dir results/paper

bench: build
	cmake --build $(BUILD) --target bench

# bindings/python over the binding core, with Debian's /usr/bin/python3 (cmake/python.cmake)
python: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)
	cmake --build $(BUILD) -j$(NPROC) --target humpdyn_python

# bindings/octave: a MEX file built with mkoctfile over the binding core (cmake/octave.cmake)
octave: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)
	cmake --build $(BUILD) -j$(NPROC) --target humpdyn_octave

# OpenMPI's MPI_Init leaks by design and LeakSanitizer cannot suppress it (the leaks come from
# plugins it has unloaded), so the ASan build leaves MPI out; ubsan keeps it.
asan: deps
	cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_C_FLAGS_DEBUG="$(SAN_C_FLAGS)" \
	  -DHUMPDYN_SANITIZE=address,undefined -DHUMPDYN_MPI=OFF $(CMAKE_FLAGS)
	cmake --build build-asan -j$(NPROC)
	$(CTEST) --test-dir build-asan

ubsan: deps
	cmake -S . -B build-ubsan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_C_FLAGS_DEBUG="$(SAN_C_FLAGS)" \
	  -DHUMPDYN_SANITIZE=undefined $(CMAKE_FLAGS)
	cmake --build build-ubsan -j$(NPROC)
	$(CTEST) --test-dir build-ubsan

# Fuzzing (fuzz/README.md): the libraries get coverage instrumentation (fuzzer-no-link), the
# targets libFuzzer's main; fuzz/run.sh runs each for FUZZ_SECONDS with -timeout=5 and
# -rss_limit_mb=2048 and fails on the first crash, leak, hang or UB report.
FUZZ_SECONDS ?= 60
FUZZ_PARALLEL ?= 0
fuzz: deps
	cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang -DCMAKE_BUILD_TYPE=Debug \
	  -DCMAKE_C_FLAGS_DEBUG="$(SAN_C_FLAGS) -fsanitize=fuzzer-no-link" \
	  -DHUMPDYN_SANITIZE=address,undefined -DHUMPDYN_FUZZ=ON -DHUMPDYN_MPI=OFF \
	  -DBUILD_TESTING=OFF $(CMAKE_FLAGS)
	cmake --build build-fuzz -j$(NPROC) --target fuzz_ini fuzz_args fuzz_params
	FUZZ_PARALLEL=$(FUZZ_PARALLEL) bash fuzz/run.sh $(FUZZ_SECONDS)

format:
	@files=$$(find $(SRC_DIRS) -name '*.[ch]' 2>/dev/null | sort); \
	if [ -n "$$files" ]; then clang-format -i $$files; fi

lint:
	@files=$$(find $(SRC_DIRS) -name '*.[ch]' 2>/dev/null | sort); \
	if [ -n "$$files" ]; then clang-format --dry-run --Werror $$files; fi
	cppcheck --error-exitcode=1 --enable=warning,portability -q --std=c11 --inline-suppr \
	  -I include -I src $(wildcard src cli)

leakcheck: build
	valgrind --error-exitcode=1 --leak-check=full ./$(BUILD)/humpdyn info

# install does not build (under sudo that would leave root-owned files in $(BUILD)): it
# installs what `make build` made. cmake --install takes the prefix at install time; the
# .pc files and the CMake package are relocatable. DESTDIR (make variable or environment)
# stages the install under a directory.
PREFIX ?= /usr/local
install:
	@test -f $(BUILD)/cmake_install.cmake || \
	  { echo "make install: no build in $(BUILD)/; run 'make build' first" >&2; exit 2; }
	DESTDIR="$(DESTDIR)" cmake --install $(BUILD) --prefix "$(PREFIX)"
	@echo "installed under $(DESTDIR)$(PREFIX); files listed in $(BUILD)/install_manifest.txt" \
	  "(make uninstall removes them; run ldconfig after installing into a system prefix)"

# The manifest's paths hold the prefix of that install; give the same DESTDIR as to install.
uninstall:
	@cmake -DHD_MANIFEST="$(abspath $(BUILD))/install_manifest.txt" -DHD_DESTDIR="$(DESTDIR)" \
	  -P cmake/install_uninstall.cmake

clean:
	rm -rf $(BUILD) build-asan build-ubsan build-fuzz
